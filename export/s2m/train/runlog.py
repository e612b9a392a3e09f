"""A training run's logs: metrics.csv (rows appended as they come, the header written once, also when resuming) and a
gesture run's val.csv."""

from __future__ import annotations

import csv


class RowLog:
    """Appends dict rows to an open CSV file; the first row's keys are the columns."""

    def __init__(self, fh):
        self.fh, self.writer = fh, None

    def write(self, row: dict) -> None:
        if self.writer is None:
            self.writer = csv.DictWriter(self.fh, fieldnames=list(row))
            if self.fh.tell() == 0:
                self.writer.writeheader()
        self.writer.writerow(row)
        self.fh.flush()


VAL_FIELDS = ["step", "l2", "fd_pose", "fd_vel", "energy_ratio", "arm_speed_ratio", "arm_std_ratio", "arm_corr"]
GAZE_FIELDS = ["gaze_p95", "gaze_p95_truth"]


def _ms(v: float | None) -> str:
    return "–" if v is None else f"{v:.0f} ms"


def log_validation(run) -> None:
    """Validate a gesture run (s2m.train.conv_gan), append the scores to <out>/val.csv and say them."""
    v = run.validate()
    path = run.out / "val.csv"
    new = not path.exists()
    with open(path, "a", newline="") as fh:
        fields = [*VAL_FIELDS, "arm_corr_truth", *GAZE_FIELDS, "criterion"]
        w = csv.DictWriter(fh, fieldnames=fields, extrasaction="ignore")
        if new:
            w.writeheader()
        w.writerow(v)
    ref = run.val_ref["l2"]
    print(
        f"val @{run.step}: L2 {v['l2']:.4f} (mean pose {ref:.4f}), FD {v['fd_pose']:.0f} / {v['fd_vel']:.1f}, "
        f"speaking arms speed² ×{v['arm_speed_ratio'] or 0:.2f} std ×{v['arm_std_ratio'] or 0:.2f} "
        f"corr {v.get('arm_corr', float('nan')):.3f} (truth {v.get('arm_corr_truth', float('nan')):.3f}), "
        f"listeners' gaze p95 {_ms(v.get('gaze_p95'))} (truth {_ms(v.get('gaze_p95_truth'))}), "
        f"criterion {v['criterion']:.3f}" + (" *best*" if v["criterion"] <= run.best else ""),
        flush=True,
    )
