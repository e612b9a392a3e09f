"""Speaker marking: segments → 3 flags per 30 fps frame (twin of src/motion/marking.ts).

Frame k (time k/30 s) is marked for interlocutor p when a segment of p has
start ≤ k/30 < end.
"""
from __future__ import annotations

import math

import numpy as np

from . import contracts


class MarkingError(ValueError):
    pass


def rasterize(segments, frames: int) -> np.ndarray:
    """segments: iterable of (start_s, end_s, who) → [frames, 3] float32."""
    out = np.zeros((frames, contracts.MARKING_DIM), np.float32)
    for start, end, who in segments:
        k0 = max(0, math.ceil(start * contracts.FPS - 1e-9))
        k1 = min(frames, math.ceil(end * contracts.FPS - 1e-9))
        if k1 > k0:
            out[k0:k1, int(who)] = 1.0
    return out


def segments_from_frames(marking: np.ndarray) -> list[tuple[float, float, int]]:
    """[frames, 3] flags → segments (start, end, who) in seconds, in time order."""
    segs = []
    for p in range(marking.shape[1]):
        m = np.concatenate([[0], (marking[:, p] > 0.5).astype(np.int8), [0]])
        d = np.diff(m)
        for a, b in zip(np.nonzero(d == 1)[0], np.nonzero(d == -1)[0]):
            segs.append((a / contracts.FPS, b / contracts.FPS, p))
    return sorted(segs)
