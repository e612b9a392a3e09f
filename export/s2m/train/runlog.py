"""A training run's metrics.csv: rows appended as they come, the header written once (also when resuming)."""

from __future__ import annotations

import csv
from pathlib import Path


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


def wall_at(log: Path, step: int) -> float | None:
    """A run's wall time (s) up to `step`: the last `wall_s` logged at or before it in metrics.csv; None without a
    log, its column or such a row."""
    if not Path(log).exists():
        return None
    with open(log, newline="") as fh:
        done = [float(r["wall_s"]) for r in csv.DictReader(fh) if r.get("wall_s") and int(float(r["step"])) <= step]
    return done[-1] if done else None
