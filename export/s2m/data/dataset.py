"""Training samples as built by s2m.data.build: memory-mapped frames + window starts."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from s2m.shared import contracts

if TYPE_CHECKING:
    import torch

T = contracts.WINDOW


def data_summary(stats: dict) -> dict:
    """What a corpus was, from its stats.json, for a checkpoint: split sizes, sessions, recipes, source, digest."""
    out = {k: stats.get(k) for k in ("counts", "hop", "window", "source", "digest", "recipes")}
    out["sessions"] = len(stats.get("sessions", []))
    out["imported_sessions"] = stats.get("imported_sessions")
    return out


class Windows:
    """One split: windows of T frames drawn from memory-mapped frame arrays."""

    def __init__(self, root: Path, split: str):
        d = Path(root) / split
        if not (d / "starts.npy").exists():
            raise FileNotFoundError(f"{d}: no samples; run python -m s2m.data.build first")
        self.speech = np.load(d / "speech.npy", mmap_mode="r")
        self.marking = np.load(d / "marking.npy", mmap_mode="r")
        self.motion = np.load(d / "motion.npy", mmap_mode="r")
        self.starts = np.load(d / "starts.npy")
        self.stats = json.loads((Path(root) / "stats.json").read_text())

    def __len__(self) -> int:
        return int(self.starts.size)

    def batch(self, idx: np.ndarray) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Windows idx → speech [B, T, 33], marking [B, T, 3], motion [B, T, 132] (torch: training only)."""
        import torch

        rows = self.starts[idx][:, None] + np.arange(T)[None, :]  # [B, T]
        return (
            torch.from_numpy(np.ascontiguousarray(self.speech[rows])),
            torch.from_numpy(np.ascontiguousarray(self.marking[rows])),
            torch.from_numpy(np.ascontiguousarray(self.motion[rows])),
        )

    def successor_pairs(self, hop: int) -> tuple[np.ndarray, np.ndarray]:
        """(i, j): window j starts `hop` frames after window i in the same block (as the app places windows)."""
        nxt = np.searchsorted(self.starts, self.starts + hop)
        ok = (nxt < len(self)) & (self.starts[np.minimum(nxt, len(self) - 1)] == self.starts + hop)
        return np.nonzero(ok)[0], nxt[ok]
