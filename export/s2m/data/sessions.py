"""Reading session folders (synthetic or imported): audio, marking, motion."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from s2m.shared import contracts, features
from s2m.shared.audio import load as load_audio
from s2m.shared.labels import read_labels
from s2m.shared.marking import rasterize


class SessionError(ValueError):
    pass


@dataclass
class Session:
    name: str
    audio: np.ndarray  # mono 16 kHz
    marking: np.ndarray  # [F, 3]
    motion: np.ndarray  # [F, 132] degrees
    segments: list


def check_no_overlap(segs, path: Path) -> None:
    """Refuse two different speakers at once: a sweep by start time against the latest end seen so far."""
    reach = None  # (end, speaker) of the segment that reaches furthest among those started so far
    for a, b, w in sorted(segs):
        if reach is not None and a < reach[0] - 1e-6 and w != reach[1]:
            raise SessionError(
                f"{path}: speakers {reach[1]} and {w} overlap at {a:.2f}–{min(reach[0], b):.2f} s; "
                "the model assumes one speaker at a time — fix the marking"
            )
        if reach is None or b > reach[0]:
            reach = (b, w)


def load_session(folder: Path) -> Session:
    folder = Path(folder)
    for f in ("mix.wav", "marking.csv", "motion.npy"):
        if not (folder / f).exists():
            raise SessionError(f"{folder}: missing {f}")
    audio = load_audio(folder / "mix.wav")
    frames = features.frame_count(audio.size)
    motion = np.load(folder / "motion.npy")
    if motion.ndim == 2 and motion.shape[1] != contracts.MOTION_DIM and motion.shape[1] % contracts.CHANNELS == 0:
        n = motion.shape[1] // contracts.CHANNELS
        raise SessionError(
            f"{folder} is a conversation of {n} people (python -m s2m.data.synth --recipe groups); the samples and "
            f"the generator take three-person sessions for now: build them from another --sessions folder"
        )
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
    segs = read_labels(folder / "marking.csv")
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
