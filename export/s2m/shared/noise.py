"""A take's noise: the third generator input of models with sizes.noise > 0 (contracts/generator-io.json `noise`).

Twin of src/inference/noise.ts, pinned by tests/vectors/noise.json. Channel c at absolute frame t of a recording, for
the take's seed s: knots g(j) every `knotFrames` frames, linear between, each knot the sum of four hashed uniforms
scaled to unit variance. Integer hashing and float64 arithmetic give the same bits in both languages, and a frame's
noise depends on its absolute frame only, so overlapping windows (and live mode's windows) see the same noise.
"""

from __future__ import annotations

import numpy as np

from s2m.shared import contracts

SPEC = contracts.load("generator-io")["noise"]
KNOT = int(SPEC["knotFrames"])
_H = {k: np.uint32(v) for k, v in SPEC["hash"].items() if not k.startswith("$")}


def _fmix32(h: np.ndarray) -> np.ndarray:
    h = h ^ (h >> np.uint32(16))
    h = h * np.uint32(0x85EBCA6B)
    h = h ^ (h >> np.uint32(13))
    h = h * np.uint32(0xC2B2AE35)
    return h ^ (h >> np.uint32(16))


def knots(seed: int, channels: int, j0: int, j1: int) -> np.ndarray:
    """Knot values g(j) for j in [j0, j1) of each channel → [j1 − j0, channels] float64."""
    with np.errstate(over="ignore"):
        s = np.uint32(seed % 2**32) * _H["seed"]
        c = np.arange(channels, dtype=np.uint32)[None, :, None] * _H["channel"]
        j = np.arange(j0, j1, dtype=np.uint32)[:, None, None] * _H["knot"]
        r = np.arange(4, dtype=np.uint32)[None, None, :] * _H["draw"]
        u = _fmix32(s ^ c ^ j ^ r).astype(np.float64) / 2.0**32  # [J, C, 4]
    return (u.sum(-1) - 2.0) * np.sqrt(3.0)


def frames(seed: int, channels: int, first: int, count: int) -> np.ndarray:
    """Noise of absolute frames [first, first + count) → [count, channels] float32."""
    if channels <= 0 or count <= 0:
        return np.zeros((max(count, 0), max(channels, 0)), np.float32)
    if first < 0:
        raise ValueError(f"noise frames start at {first}: frames are counted from 0")
    t = np.arange(first, first + count)
    j0 = first // KNOT
    g = knots(seed, channels, j0, (first + count - 1) // KNOT + 2)
    k = t // KNOT - j0
    f = ((t % KNOT) / KNOT)[:, None]
    return ((1.0 - f) * g[k] + f * g[k + 1]).astype(np.float32)


def windows(seed: int, channels: int, starts, length: int) -> np.ndarray:
    """Noise of windows starting at absolute frames `starts` → [len(starts), length, channels] float32."""
    return (
        np.stack([frames(seed, channels, int(s), length) for s in starts])
        if len(starts)
        else np.zeros((0, length, channels), np.float32)
    )
