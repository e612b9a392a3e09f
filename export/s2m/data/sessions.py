"""Reading session folders (synthetic or imported): audio, marking, motion."""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import contracts, features
from ..audio import load as load_audio
from ..marking import rasterize


class SessionError(ValueError):
    pass


@dataclass
class Session:
    name: str
    audio: np.ndarray  # mono 16 kHz
    marking: np.ndarray  # [F, 3]
    motion: np.ndarray  # [F, 132] degrees
    segments: list


def read_marking_csv(path: Path) -> list[tuple[float, float, int]]:
    segs = []
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    if not rows or [c.strip().lower() for c in rows[0]] != ["start", "end", "speaker"]:
        raise SessionError(f"{path}:1: expected the header 'start,end,speaker'")
    for i, row in enumerate(rows[1:], start=2):
        if not row or not "".join(row).strip():
            continue
        try:
            a, b, w = float(row[0]), float(row[1]), int(row[2])
        except (ValueError, IndexError):
            raise SessionError(
                f"{path}:{i}: expected 'start,end,speaker' with numbers, got {','.join(row)!r}"
            ) from None
        if not (0 <= a < b) or w not in (0, 1, 2):
            raise SessionError(f"{path}:{i}: need 0 ≤ start < end and speaker 0, 1 or 2")
        segs.append((a, b, w))
    return segs


def write_marking_csv(path: Path, segs) -> None:
    """Segments (start, end, speaker) → CSV 'start,end,speaker' (the format read_marking_csv reads)."""
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["start", "end", "speaker"])
        for a, b, q in segs:
            w.writerow([f"{a:.4f}", f"{b:.4f}", q])


def check_no_overlap(segs, path: Path) -> None:
    s = sorted(segs)
    for (a0, b0, w0), (a1, b1, w1) in zip(s, s[1:]):
        if a1 < b0 - 1e-6 and w0 != w1:
            raise SessionError(
                f"{path}: speakers {w0} and {w1} overlap at {a1:.2f}–{min(b0, b1):.2f} s; "
                "the model assumes one speaker at a time — fix the marking"
            )


def load_session(folder: Path) -> Session:
    folder = Path(folder)
    for f in ("mix.wav", "marking.csv", "motion.npy"):
        if not (folder / f).exists():
            raise SessionError(f"{folder}: missing {f}")
    audio = load_audio(folder / "mix.wav")
    frames = features.frame_count(audio.size)
    motion = np.load(folder / "motion.npy")
    if motion.ndim != 2 or motion.shape[1] != contracts.MOTION_DIM:
        raise SessionError(
            f"{folder / 'motion.npy'}: expected [frames, {contracts.MOTION_DIM}], got {list(motion.shape)}"
        )
    if abs(motion.shape[0] - frames) > 2:
        raise SessionError(
            f"{folder}: motion has {motion.shape[0]} frames but the audio has {frames} "
            f"({audio.size / features.SR:.2f} s); they must cover the same time"
        )
    if motion.shape[0] < frames:
        motion = np.concatenate([motion, np.repeat(motion[-1:], frames - motion.shape[0], 0)])
    motion = motion[:frames]
    segs = read_marking_csv(folder / "marking.csv")
    check_no_overlap(segs, folder / "marking.csv")
    if segs and max(b for _, b, _ in segs) > audio.size / features.SR + 0.5:
        raise SessionError(
            f"{folder / 'marking.csv'}: a segment ends after the audio ({audio.size / features.SR:.2f} s)"
        )
    return Session(folder.name, audio, rasterize(segs, frames), motion.astype(np.float32), segs)


def list_sessions(root: Path) -> list[Path]:
    root = Path(root)
    out = sorted(
        p for p in root.iterdir() if p.is_dir() and not p.name.endswith(".part") and (p / "motion.npy").exists()
    )
    if not out:
        raise SessionError(f"{root}: no session folders (run python -m s2m.data.synth, or import recordings)")
    return out
