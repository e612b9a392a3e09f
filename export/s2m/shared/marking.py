"""Speaker marking: segments → 3 flags per 30 fps frame (twin of src/motion/marking.ts).

Frame k (time k/30 s) is marked for interlocutor p when a segment of p has
start ≤ k/30 < end.
"""

from __future__ import annotations

import math

import numpy as np

from s2m.shared import contracts


class MarkingError(ValueError):
    pass


def check_people(segments, people: int, who: str) -> None:
    """Raises MarkingError when a segment names a person beyond the `people` that `who` (a model, a session)
    animates, naming both numbers and the fix."""
    most = max((int(w) for _, _, w in segments), default=-1) + 1
    if most > people:
        raise MarkingError(
            f"the marking names {most} people (up to P{most}), but {who} animates {people} "
            f"(P1 … P{people}): mark at most {people}, or use a model made for {most}"
        )


def rasterize(segments, frames: int, people: int = contracts.MARKING_DIM) -> np.ndarray:
    """segments: iterable of (start_s, end_s, who) → [frames, people] float32 (overlapping segments both marked)."""
    out = np.zeros((frames, people), np.float32)
    for start, end, who in segments:
        k0 = max(0, math.ceil(start * contracts.FPS - 1e-9))
        k1 = min(frames, math.ceil(end * contracts.FPS - 1e-9))
        if k1 > k0:
            out[k0:k1, int(who)] = 1.0
    return out


def true_runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(start, end) index ranges where a boolean array is true."""
    d = np.diff(np.concatenate([[0], np.asarray(mask, bool).astype(np.int8), [0]]))
    return [(int(a), int(b)) for a, b in zip(np.nonzero(d == 1)[0], np.nonzero(d == -1)[0], strict=True)]


def frame_runs(marking: np.ndarray) -> list[tuple[int, int, int]]:
    """[frames, 3] flags → (start, end, who) frame ranges of every marked run, in time order."""
    return sorted((a, b, p) for p in range(marking.shape[1]) for a, b in true_runs(marking[:, p] > 0.5))


def segments_from_frames(marking: np.ndarray) -> list[tuple[float, float, int]]:
    """[frames, 3] flags → segments (start, end, who) in seconds, in time order."""
    return [(a / contracts.FPS, b / contracts.FPS, p) for a, b, p in frame_runs(marking)]
