"""Post-processing (paper §8), the Python twin of src/post/: windows → one motion.

Algorithm 1 per interlocutor (our reading is documented in src/post/concat.ts:
offset = max(floor(minFrame − minDis/ε), 0); the blend keeps every frame at its
time, so n windows give (n − 1)·90 + 120 frames), then Savitzky–Golay per
channel (scipy.signal.savgol_filter, mode 'interp').
"""

from __future__ import annotations

import math

import numpy as np
from scipy.signal import savgol_filter

from s2m.shared import contracts

C = contracts.CHANNELS  # channels per interlocutor (44)


def plan_windows(frames: int, window: int, hop: int) -> list[int]:
    """Window starts covering `frames` (the last window may run past the end); refuses nothing to cover, as
    planWindows does (tests/vectors/contracts.json "windowPlans")."""
    if frames <= 0:
        raise ValueError("plan_windows: no frames")
    starts = [0]
    while starts[-1] + window < frames:
        starts.append(starts[-1] + hop)
    return starts


def join_into(out: np.ndarray, start: int, win: np.ndarray, overlap: int, eps: float) -> tuple[int, int, float]:
    """Join win [W, C] into out [*, C] at frame `start` (out valid up to start + overlap)."""
    d = ((out[start : start + overlap].astype(np.float64) - win[:overlap]) ** 2).mean(axis=1)
    min_frame = int(np.argmin(d))
    min_dis = float(d[min_frame])
    offset = max(math.floor(min_frame - min_dis / eps), 0)
    con = start + offset
    mid = min_frame - offset
    a = out[con].astype(np.float64)
    b = win[min_frame].astype(np.float64)
    for j in range(1, mid):
        out[con + j] = a + (b - a) * (j / mid)
    out[start + min_frame : start + win.shape[0]] = win[min_frame:]
    return min_frame, offset, min_dis


def crossfade_into(out: np.ndarray, start: int, win: np.ndarray, overlap: int) -> None:
    """The crossfade join (metadata post.join 'crossfade'; twin of src/post/concat.ts crossfadeInto):
    out[start + j] = a + (b − a)·(j + 1)/(overlap + 1) over the shared frames, then the window's own."""
    u = (np.arange(overlap, dtype=np.float64) + 1) / (overlap + 1)
    a = out[start : start + overlap].astype(np.float64)
    out[start : start + overlap] = (a + (win[:overlap].astype(np.float64) - a) * u[:, None]).astype(np.float32)
    out[start + overlap : start + win.shape[0]] = win[overlap:]


def concatenate(windows: np.ndarray, overlap: int, eps: float, join: str = "algorithm1") -> np.ndarray:
    """windows [n, W, C] (consecutive windows overlap by `overlap`) → [(n−1)(W−overlap)+W, C]."""
    if join not in ("algorithm1", "crossfade"):
        raise ValueError(f"unknown join {join!r}; known: 'algorithm1', 'crossfade'")
    n, W, C = windows.shape
    out = np.zeros(((n - 1) * (W - overlap) + W, C), np.float32)
    out[:W] = windows[0]
    for i in range(1, n):
        if join == "crossfade":
            crossfade_into(out, i * (W - overlap), windows[i], overlap)
        else:
            join_into(out, i * (W - overlap), windows[i], overlap, eps)
    return out


def assemble(windows: np.ndarray, frames: int, post: dict, channels_per: int | None = None) -> np.ndarray:
    """Normalised generator windows [n, 120, 132] → normalised motion [frames, 132]."""
    n, W, K = windows.shape
    channels_per = channels_per or contracts.CHANNELS
    parts = []
    for p in range(K // channels_per):
        j = concatenate(
            windows[:, :, p * channels_per : (p + 1) * channels_per],
            post["overlap"],
            post["concatEpsilon"],
            post.get("join", "algorithm1"),
        )
        if j.shape[0] >= post["savgolWindow"]:
            j = savgol_filter(
                j.astype(np.float64), post["savgolWindow"], post["savgolOrder"], axis=0, mode="interp"
            ).astype(np.float32)
        parts.append(j)
    return np.concatenate(parts, axis=1)[:frames]


def seam_mse(windows: np.ndarray, overlap: int) -> float:
    """Mean, over joins and interlocutors, of Algorithm 1's minimal MSE at the concatenation point."""
    vals = []
    n, W, K = windows.shape
    for i in range(1, n):
        for p in range(K // C):
            a = windows[i - 1, W - overlap :, p * C : (p + 1) * C]
            b = windows[i, :overlap, p * C : (p + 1) * C]
            vals.append(((a - b) ** 2).mean(axis=1).min())
    return float(np.mean(vals)) if vals else 0.0
