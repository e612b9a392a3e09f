"""The contiguous blocks of a split (one per session) as s2m.data.build wrote them, and their speech energy."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from s2m.data.dataset import Windows


@dataclass
class Block:
    session: str
    first: int  # first frame of the block within its session
    speech: np.ndarray  # [F, 33] normalised features
    marking: np.ndarray  # [F, 3]
    motion: np.ndarray  # [F, 132] normalised kinematics
    energy: np.ndarray | None  # [F, 3] each interlocutor's own speech energy (dB), None without the session's audio


class SplitError(ValueError):
    pass


def load_blocks(data: Path, split: str, sessions: Path | None = None) -> tuple[list[Block], dict]:
    """Blocks of `split` ('val' or 'test') and the corpus statistics; energies from <sessions>/<name>/p*.wav."""
    from s2m.shared.audio import load as load_audio
    from s2m.data.behavior import energy_db

    data = Path(data)
    if not (data / "stats.json").exists():
        raise SplitError(
            f"{data}: no corpus samples here (stats.json missing); build them with "
            "python -m s2m.data.synth && python -m s2m.data.build, or pass --data"
        )
    stats = json.loads((data / "stats.json").read_text())
    if "blocks" not in stats:
        raise SplitError(
            f"{data}: built by an older s2m.data.build without validation blocks; rebuild it (python -m s2m.data.build)"
        )
    if split not in stats["blocks"]:
        raise SplitError(f"{data}: no split {split!r}; it has {sorted(stats['blocks'])}")
    w = Windows(data, split)
    out = []
    for b in stats["blocks"][split]:
        if b["frames"] <= 0:
            continue
        rows = slice(b["row"], b["row"] + b["frames"])
        e = None
        if sessions is not None:
            folder = Path(sessions) / b["session"]
            tracks = [folder / f"p{q}.wav" for q in range(3)]
            if all(t.exists() for t in tracks):
                n = b["first"] + b["frames"]
                total = next(s["frames"] for s in stats["sessions"] if s["session"] == b["session"])
                e = np.stack([energy_db(load_audio(t), total)[b["first"] : n] for t in tracks], axis=1)
        out.append(
            Block(
                b["session"],
                b["first"],
                np.asarray(w.speech[rows]),
                np.asarray(w.marking[rows]),
                np.asarray(w.motion[rows]),
                e,
            )
        )
    if not out or sum(b.speech.shape[0] for b in out) < 120:
        raise SplitError(
            f"{data}: the {split} split is empty or shorter than one window; rebuild with a larger "
            f"--{split}-fraction (python -m s2m.data.build)"
        )
    return out, stats
