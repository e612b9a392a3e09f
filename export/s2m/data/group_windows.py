"""Training windows from conversations of any size (the groups recipe's sessions, and the three-person ones).

Each session is split by time like s2m.data.build (train, then validation, then test: the last part of every
session, so every group size is in every split), its speech features are the mix's (s2m.shared.features, cached
beside the session as build does), and its motion is normalised per channel of one person's 44 with ranges over
every person of every training block (one person's channels mean the same in any group). A batch holds windows of
one size.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from s2m.data.build import _feature_cache, split_bounds
from s2m.data.sessions import list_sessions
from s2m.shared import contracts
from s2m.shared.audio import load as load_audio
from s2m.shared.geometry import seat_yaw_table
from s2m.shared.labels import read_labels
from s2m.shared.marking import rasterize

T = contracts.WINDOW
CH = contracts.CHANNELS


@dataclass
class Block:
    """One session's part of a split: features [F, 33], marking [F, n], turns [F, n] (backchannels left out),
    motion [F, 44·n] (degrees)."""

    name: str
    n: int
    features: np.ndarray
    marking: np.ndarray
    turns: np.ndarray
    motion: np.ndarray
    folder: Path | None = None  # the session it is cut from
    first: int = 0  # its first frame in the session


def _session(folder: Path) -> tuple[int, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    info = json.loads((folder / "session.json").read_text())
    n = int(info.get("people", 3))
    audio = load_audio(folder / "mix.wav")
    f = _feature_cache(folder, audio)
    frames = f.shape[0]
    motion = np.load(folder / "motion.npy")[:frames]
    utts = json.loads((folder / "events.json").read_text()).get("utterances")
    if utts is None:  # a three-person session: its marking, no backchannels
        marking = rasterize(read_labels(folder / "marking.csv"), frames, n)
        return n, f, marking, marking, motion
    marking = rasterize([(a, b, w) for w, a, b, _k in utts], frames, n)
    turns = rasterize([(a, b, w) for w, a, b, k in utts if k != "backchannel"], frames, n)
    return n, f, marking, turns, motion


def load_blocks(roots: list[Path], test_fraction: float = 0.15, val_fraction: float = 0.1) -> dict[str, list[Block]]:
    """Every session under `roots`, split by time into train, val and test blocks."""
    out = {"train": [], "val": [], "test": []}
    for root in roots:
        for folder in list_sessions(Path(root)):
            n, f, mk, tu, mo = _session(folder)
            for split, (a, b) in split_bounds(f.shape[0], test_fraction, val_fraction).items():
                if b - a >= T:
                    name = f"{root.name}/{folder.name}"
                    out[split].append(Block(name, n, f[a:b], mk[a:b], tu[a:b], mo[a:b], folder, a))
    return out


@dataclass
class Stats:
    fmean: np.ndarray  # [33]
    fstd: np.ndarray  # [33]
    mmin: np.ndarray  # [44] degrees
    mmax: np.ndarray  # [44]

    @staticmethod
    def of(blocks: list[Block]) -> Stats:
        f = np.concatenate([b.features for b in blocks])
        m = np.concatenate([b.motion.reshape(-1, CH) for b in blocks])
        lo, hi = m.min(0), m.max(0)
        flat = hi - lo <= 1e-6
        return Stats(f.mean(0), np.where(f.std(0) > 1e-6, f.std(0), 1.0), np.where(flat, lo - 0.5, lo), np.where(flat, hi + 0.5, hi))

    def norm_motion(self, m: np.ndarray, n: int) -> np.ndarray:
        return ((m.reshape(-1, n, CH) - self.mmin) / (self.mmax - self.mmin)).reshape(m.shape)

    def denorm_motion(self, y: np.ndarray, n: int) -> np.ndarray:
        return (y.reshape(-1, n, CH) * (self.mmax - self.mmin) + self.mmin).reshape(y.shape)


class GroupBatches:
    """Random windows of one group size at a time: speech [B, T, 33] (normalised), marking [B, T, n], motion
    [B, T, 44·n] (normalised), the seat table [n, n]."""

    def __init__(self, blocks: list[Block], stats: Stats, seed: int = 0):
        self.stats = stats
        self.by_n: dict[int, list[Block]] = {}
        for b in blocks:
            self.by_n.setdefault(b.n, []).append(b)
        self.sizes = sorted(self.by_n)
        self.rng = np.random.default_rng(seed)

    def batch(self, n: int, size: int):
        blocks = self.by_n[n]
        weights = np.array([b.features.shape[0] - T + 1 for b in blocks], np.float64)
        pick = self.rng.choice(len(blocks), size, p=weights / weights.sum())
        sp, mk, mo = [], [], []
        for i in pick:
            b = blocks[i]
            k = int(self.rng.integers(0, b.features.shape[0] - T + 1))
            sp.append((b.features[k : k + T] - self.stats.fmean) / self.stats.fstd)
            mk.append(b.marking[k : k + T])
            mo.append(self.stats.norm_motion(b.motion[k : k + T], n))
        yaw = seat_yaw_table(n)
        return (np.stack(sp).astype(np.float32), np.stack(mk).astype(np.float32), np.stack(mo).astype(np.float32), yaw.astype(np.float32))
