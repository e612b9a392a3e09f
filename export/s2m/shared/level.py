"""Speech level normalisation before features (contracts/speech-level.json; the twin of src/features/level.ts).

The features are level-dependent, so a recording is scaled to the training corpus's level first: its 95th-percentile
block level is brought to the contract's target, within the contract's gain limits.
"""

from __future__ import annotations

import math

import numpy as np

from s2m.shared import contracts

CFG = contracts.load("speech-level")


def block_levels(x: np.ndarray) -> np.ndarray:
    """Mono samples → the level (dB) of each whole block of CFG['blockSamples'] samples, float64."""
    n = CFG["blockSamples"]
    b = np.asarray(x, np.float64)[: (len(x) // n) * n].reshape(-1, n)
    return 10.0 * np.log10((b * b).mean(axis=1) + 1e-12)


def level_db(levels: np.ndarray) -> float | None:
    """The contract's percentile of block levels; None without a whole block."""
    if len(levels) == 0:
        return None
    s = np.sort(levels)
    return float(s[int(math.floor(CFG["percentile"] / 100 * (len(s) - 1)))])


def gain_db(level: float | None) -> float:
    """The gain (dB) that brings `level` to the target: 0 for no level or silence, else clamped."""
    if level is None or level < CFG["silenceDb"]:
        return 0.0
    return float(min(CFG["maxGainDb"], max(CFG["minGainDb"], CFG["targetDb"] - level)))


def normalize(x: np.ndarray) -> tuple[np.ndarray, float]:
    """Mono 16 kHz samples → (the samples at the target level, float32; the gain applied in dB)."""
    g = gain_db(level_db(block_levels(x)))
    return (np.asarray(x, np.float32) * np.float32(10.0 ** (g / 20.0))).astype(np.float32), g


__all__ = ["CFG", "block_levels", "level_db", "gain_db", "normalize"]
