"""The synthetic corpus's speaking arms against one real motion-capture take, and the importer's joint-limit clipping.

    python -m s2m.eval.mocap_compare BVH [--sessions data/sessions] [--out FILE]

BVH: one speaker's take (any rig s2m.data.bvh.to_layout reads), imported as the importer does (retargeted, angles
unwrapped along time, clipped to the layout's joint limits), resampled to 30 fps, and treated as interlocutor 0
speaking throughout. The corpus: every session folder under --sessions, each interlocutor over the frames where
only they speak. Measures over those frames, on the 18 arm channels (26–43 of each interlocutor's 44):

* speed²: median squared arm velocity summed over the channels, (deg/frame)² (s2m.eval.arms.speaking_arms);
* pose std: standard deviation of each channel, mean over channels, degrees (s2m.eval.arms.speaking_arms);
* strokes/s: kinematic beats (s2m.eval.metrics.kinematic_beats, threshold the 75th percentile of the speaking frames'
  speed²) on speaking frames, per second of speech;
* hold share: share of speaking frames whose arm speed² is below HOLD_SPEED2;
* per joint (both upper arms, both forearms, both hands): the same median speed² and pose std over that joint's 6
  channels, and the median squared geodesic angle per frame (deg/frame)², summed over the two sides — independent
  of the Euler representation, so it shows what gimbal-lock flips add to the channels' speed².

The clipping table: per joint of the layout, the share of the take's values outside the joint limits (what the
importer clips), the channels that clip with their median and largest overshoot, and the share that would clip
had the angles been wrapped to ±180° instead of unwrapped. Prints Markdown; --out writes it to FILE as well.
"""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path
from unittest import mock

import numpy as np
from scipy.spatial.transform import Rotation

from s2m import paths
from s2m.data.bvh import JointLimitWarning, read_bvh, retarget
from s2m.data.importer import _resample_motion
from s2m.data.sessions import list_sessions, load_session
from s2m.eval import arms, metrics
from s2m.shared import contracts

REPO = paths.repo()
FPS = contracts.FPS
C = contracts.CHANNELS
HOLD_SPEED2 = 0.5  # (deg/frame)²: below this an arm counts as held still
BEAT_PERCENTILE = 75  # kinematic beats follow motion faster than this percentile of the speaking frames' speed²
NAMES = contracts.channel_names()
JOINTS = {"upper arm": "UpperArm", "lower arm": "LowerArm", "hand": "Hand"}
MEASURES = ["frames", "speed2", "pose_std", "strokes_s", "hold_share"] + [
    f"{j} {m}" for m in ("speed2", "std") for j in JOINTS
]
GEODESIC = [f"{j} geodesic" for j in JOINTS]


def _limits() -> np.ndarray:
    """[44, 2] joint limits (degrees) of the layout, per channel."""
    return np.array([ab for j in contracts.load("motion-layout")["joints"] for ab in j["limitsDeg"]], np.float64)


def _channels(joint: str, side: str | None = None) -> list[int]:
    """Channel indices (within 44) of one arm joint kind ('UpperArm', 'LowerArm', 'Hand'), both sides or one."""
    sides = ("left", "right") if side is None else (side,)
    return [i for i, n in enumerate(NAMES) if n.split(".")[0] in {s + joint for s in sides}]


def import_take(path: Path) -> tuple[np.ndarray, np.ndarray, float]:
    """(imported [F, 44] as the importer writes it, the same before clipping [F, 44], fps of the file)."""
    bvh = read_bvh(path)
    seen: dict[str, np.ndarray] = {}
    clip = retarget.clip_to_limits

    def keep(m44: np.ndarray, p: Path) -> np.ndarray:
        seen["raw"] = m44.copy()
        return clip(m44, p)

    with warnings.catch_warnings(), mock.patch.object(retarget, "clip_to_limits", keep):
        warnings.simplefilter("ignore", JointLimitWarning)  # reported in the clipping table instead
        imported = retarget.to_layout(bvh, path)
    return imported, seen["raw"].astype(np.float32), 1.0 / bvh.frame_time


def as_session(m44: np.ndarray, fps: float) -> tuple[np.ndarray, np.ndarray]:
    """One speaker's [F, 44] at fps → (motion [F', 132] at 30 fps with them as interlocutor 0, marking [F', 3])."""
    frames = int(round(m44.shape[0] * FPS / fps))
    m = m44 if abs(fps - FPS) < 1e-6 else _resample_motion(m44, fps, frames)
    motion = np.zeros((m.shape[0], contracts.MOTION_DIM), np.float32)
    motion[:, :C] = m
    marking = np.zeros((m.shape[0], contracts.PEOPLE), np.float32)
    marking[:, 0] = 1.0
    return motion, marking


def _geodesic2(motion: np.ndarray, p: int, joint: str) -> np.ndarray:
    """[F−1] squared per-frame rotation angle (deg/frame)² of p's joint, summed over the two sides."""
    out = 0.0
    for side in ("left", "right"):
        x, y, z = (C * p + i for i in _channels(joint, side))
        r = Rotation.from_euler("YXZ", motion[:, [y, x, z]].astype(np.float64), degrees=True)
        out = out + np.degrees((r[:-1].inv() * r[1:]).magnitude()) ** 2
    return out


def speaker_measures(motion: np.ndarray, marking: np.ndarray, p: int) -> dict | None:
    """MEASURES and GEODESIC of interlocutor p over the frames where only p speaks; None when too few."""
    row = arms.speaking_arms(motion, marking)[p]
    if row["speed2"] is None:
        return None
    k = metrics.single_speaker(marking) == p
    sp2 = metrics.arm_speed2(motion, p)
    ks = k[1:] & k[:-1]  # velocities between two speaking frames
    beats = metrics.kinematic_beats(motion, p, float(np.percentile(sp2[ks], BEAT_PERCENTILE)))
    out = {
        "frames": row["frames"],
        "speed2": row["speed2"],
        "pose_std": row["pose_std"],
        "strokes_s": float(k[beats].sum() / (k.sum() / FPS)),
        "hold_share": float((sp2[ks] < HOLD_SPEED2).mean()),
    }
    for name, joint in JOINTS.items():
        cols = [C * p + i for i in _channels(joint)]
        out[f"{name} speed2"] = float(np.median((np.diff(motion[:, cols], axis=0) ** 2).sum(axis=1)[ks]))
        out[f"{name} std"] = float(motion[k][:, cols].std(axis=0).mean())
        out[f"{name} geodesic"] = float(np.median(_geodesic2(motion, p, joint)[ks]))
    return out


def corpus_rows(root: Path) -> list[tuple[str, dict]]:
    """(label, measures) per session and speaking interlocutor, then a frame-weighted mean row over all."""
    rows = []
    for folder in list_sessions(root):
        s = load_session(folder)
        for p in range(contracts.PEOPLE):
            r = speaker_measures(s.motion, s.marking, p)
            if r is not None:
                rows.append((f"{s.name} P{p + 1}", r))
    w = np.array([r["frames"] for _, r in rows], np.float64)
    mean = {k: float(np.average([r[k] for _, r in rows], weights=w)) for k in MEASURES[1:] + GEODESIC}
    mean["frames"] = int(w.sum())
    return rows + [("corpus, all speakers (frame-weighted mean)", mean)]


def clip_rows(raw: np.ndarray) -> list[list[str]]:
    """Per joint with any value outside the limits: [joint, share clipped, channels (median / max overshoot),
    share clipped had the angles been wrapped to ±180° instead]."""
    lim = _limits()
    wrapped = (raw + 180.0) % 360.0 - 180.0
    slack = retarget.LIMIT_SLACK_DEG
    over = np.maximum(lim[:, 0] - raw, raw - lim[:, 1])  # [F, 44] > 0 outside
    out_w = (wrapped < lim[:, 0] - slack) | (wrapped > lim[:, 1] + slack)
    rows, col = [], 0
    for j in contracts.load("motion-layout")["joints"]:
        cols = list(range(col, col + len(j["axes"])))
        col += len(j["axes"])
        bad = over[:, cols] > slack
        if not bad.any():
            continue
        parts = []
        for c in cols:
            o = over[:, c][over[:, c] > slack]
            if o.size:
                lo = (raw[:, c] < lim[c, 0] - slack).mean()
                hi = (raw[:, c] > lim[c, 1] + slack).mean()
                parts.append(
                    f"{NAMES[c]} [{lim[c, 0]:g}, {lim[c, 1]:g}]: {100 * o.size / raw.shape[0]:.1f} % "
                    f"(below {100 * lo:.1f} %, above {100 * hi:.1f} %), overshoot {np.median(o):.0f}° / {o.max():.0f}°"
                )
        rows.append([j["name"], f"{100 * bad.mean():.1f} %", "; ".join(parts), f"{100 * out_w[:, cols].mean():.1f} %"])
    return rows


def _fmt(v) -> str:
    if v is None:
        return "—"
    if isinstance(v, int | np.integer):
        return str(int(v))
    return f"{v:.3g}" if abs(v) < 1000 else f"{v:.0f}"


def _table(head: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    return "\n".join(lines + ["| " + " | ".join(r) + " |" for r in rows])


def report(bvh: Path, sessions: Path) -> str:
    """The Markdown tables: measures, ratios real/corpus, clipping."""
    imported, raw, fps = import_take(bvh)
    real = [("real take, imported (clipped)", imported), ("real take, before clipping", raw)]
    reals = [(label, speaker_measures(*as_session(m, fps), 0)) for label, m in real]
    corpus = corpus_rows(sessions)
    keys = MEASURES + GEODESIC
    head = ["", *keys]
    measures = _table(head, [[label, *(_fmt(r[k]) for k in keys)] for label, r in reals + corpus])
    speakers = [r for _, r in corpus[:-1]]
    ratio_rows = []
    for label, r in reals:
        mean = corpus[-1][1]
        ratio_rows.append([f"{label} / corpus mean", *(_fmt(r[k] / mean[k]) for k in keys[1:])])
        lo = [r[k] / max(s[k] for s in speakers) for k in keys[1:]]
        hi = [r[k] / min(s[k] for s in speakers) if min(s[k] for s in speakers) > 0 else None for k in keys[1:]]
        ratio_rows.append(
            [f"{label} / corpus speakers (range)", *(f"{_fmt(a)}–{_fmt(b)}" for a, b in zip(lo, hi, strict=True))]
        )
    ratios = _table(["ratio", *keys[1:]], ratio_rows)
    clips = _table(
        ["joint", "values clipped", "channels: share (below/above), median / max overshoot", "if wrapped to ±180°"],
        clip_rows(raw),
    )
    total = 100 * ((raw < _limits()[:, 0] - 0.01) | (raw > _limits()[:, 1] + 0.01)).mean()
    return (
        f"Take: {bvh.name}, {raw.shape[0]} frames at {fps:.3g} fps ({raw.shape[0] / fps:.1f} s), interlocutor 0 "
        f"speaking throughout. Corpus: {len(speakers)} speaking interlocutors in {sessions}.\n\n"
        f"Measures (speaking frames, 18 arm channels; speed² in (deg/frame)², pose std in degrees):\n\n{measures}\n\n"
        f"Ratios real / corpus:\n\n{ratios}\n\n"
        f"Joint-limit clipping of the take ({total:.1f} % of its 44-channel values):\n\n{clips}\n"
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m s2m.eval.mocap_compare",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("bvh", type=Path)
    ap.add_argument("--sessions", type=Path, default=REPO / "data" / "sessions")
    ap.add_argument("--out", type=Path)
    a = ap.parse_args(argv)
    text = report(a.bvh, a.sessions)
    print(text)
    if a.out:
        a.out.write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
