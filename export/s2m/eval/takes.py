"""Takes of a generator with a noise input: how much they differ, and whether each one scores like the first.

    python -m s2m.eval.takes [--model public/models/<name>.onnx] [--split test] [--takes 3] [--json out.json]

For each take (noise seed) the app's pipeline on the split's blocks, then the validation criterion's scores
(s2m.eval.selection) per take, and between takes 0 and k the mean |Δ| (degrees) of the arms of whoever speaks and
of the listeners, over frames with one speaker. A generator without noise gives the same motion for every take (Δ 0).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from s2m import jsonfile, paths
from s2m.data.dataset import Windows
from s2m.data.splits import load_blocks
from s2m.eval import metrics, selection
from s2m.eval.methods import onnx_method
from s2m.model.conv_gan import arm_index

ROW = ("fd_pose", "fd_vel", "arm_speed_ratio", "arm_std_ratio", "arm_corr", "energy_ratio", "gaze_p95", "criterion")


def take_delta(a: list[np.ndarray], b: list[np.ndarray], blocks, span: np.ndarray) -> dict:
    """Mean |Δ| (degrees) of the speaking and the listening arms between two generations of the same blocks."""
    sp, li = [], []
    for x, y, blk in zip(a, b, blocks, strict=True):
        who = metrics.single_speaker(blk.marking)
        d = np.abs((x - y) * span)
        for p in range(3):
            ch = arm_index(p)
            sp.append(d[who == p][:, ch].ravel())
            li.append(d[(who >= 0) & (who != p)][:, ch].ravel())
    return {"speaking": float(np.concatenate(sp).mean()), "listening": float(np.concatenate(li).mean())}


def run(model: Path, split: str, takes: int, data: Path, sessions: Path) -> dict:
    blocks, stats = load_blocks(data, split, sessions if sessions.exists() else None)
    lo, hi = np.asarray(stats["motion_min"], np.float32), np.asarray(stats["motion_max"], np.float32)
    ref = selection.mean_pose_reference(blocks, np.asarray(Windows(data, "train").motion).mean(0), lo, hi)
    gen, md = onnx_method(model, stats)
    outs, rows = [], []
    for t in range(takes):
        outs.append(selection.generate_blocks(gen, blocks, md["post"], take=t, io=md["io"]))
        sc = selection.scores(outs[-1], blocks, lo, hi)
        sc["criterion"] = selection.criterion(sc, ref)
        row = {"take": t, **{k: sc[k] for k in ROW}}
        if t:
            row["delta_deg"] = take_delta(outs[0], outs[-1], blocks, hi - lo)
        rows.append(row)
    return {"model": _shown(model), "noise": int(getattr(gen, "noise", 0)), "split": split, "takes": rows}


def _shown(path: Path) -> str:
    """The model's path as the report shows it: relative to the repository when it is inside it."""
    p = Path(path).resolve()
    return str(p.relative_to(paths.repo())) if p.is_relative_to(paths.repo()) else str(path)


def table(res: dict) -> str:
    head = "| take | Fréchet poses / velocities | speaking arms speed² / std ratio | correlation | speaker/listener | "
    head += "criterion | arms vs take 0, speaking / listening (deg) |\n|---|---|---|---|---|---|---|\n"
    lines = []
    for r in res["takes"]:
        d = r.get("delta_deg")
        lines.append(
            f"| {r['take']} | {r['fd_pose']:.0f} / {r['fd_vel']:.1f} | {r['arm_speed_ratio']:.2f} / "
            f"{r['arm_std_ratio']:.2f} | {r['arm_corr']:.3f} | {r['energy_ratio']:.1f} | {r['criterion']:.3f} | "
            + (f"{d['speaking']:.2f} / {d['listening']:.2f} |" if d else "— |")
        )
    return head + "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m s2m.eval.takes", description=__doc__)
    ap.add_argument("--model", type=Path, help="an exported .onnx (default: the app's model)")
    ap.add_argument("--split", default="test", choices=["val", "test"])
    ap.add_argument("--takes", type=int, default=3)
    ap.add_argument("--data", type=Path, default=paths.repo() / "data/samples")
    ap.add_argument("--sessions", type=Path, default=paths.repo() / "data/sessions")
    ap.add_argument("--json", type=Path)
    a = ap.parse_args(argv)
    model = a.model
    if model is None:
        model = paths.models() / f"{json.loads((paths.models() / 'manifest.json').read_text())['default']}.onnx"
    if a.takes < 1:
        print("error: --takes must be at least 1", file=sys.stderr)
        return 2
    res = run(model, a.split, a.takes, a.data, a.sessions)
    print(f"{res['model']} ({res['noise']} noise channels), {a.split} split\n\n{table(res)}")
    if a.json:
        a.json.write_text(jsonfile.dumps(res, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
