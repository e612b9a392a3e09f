"""Speaking-arm measures: how much, how widely and how in time with their own speech a speaker's arms
move, per interlocutor. They need no ground truth, so they apply to any recording and its marking.

All take motion [F, 132] in degrees, marking [F, 3] and, where given, each interlocutor's own speech energy
[F, 3] in dB (for a single mixed recording: the mix's energy in every column; the marking picks the speaker).

* ``speed2``: median over the frames where p is the only speaker of p's squared arm velocity, summed over the 18
  arm channels, (deg/frame)². Median, not mean: a few fast strokes would otherwise stand for the whole turn.
* ``pose_std``: standard deviation of each arm channel over those frames, mean over channels (degrees): the
  gesture space used, which a model that drifts around a rest pose fails even where it moves fast.
* ``corr``: best-lag Pearson correlation (lags 0…15 frames, motion after speech) of p's arm acceleration with
  p's speech energy over p's speaking frames (s2m.eval.metrics.speech_motion_correlation, one interlocutor).
"""

from __future__ import annotations

import numpy as np

from s2m.eval import metrics

MAX_LAG = 15
MIN_FRAMES = 30  # fewer speaking frames than this (1 s) and an interlocutor's measures are not computed


def speaking_arms(motion: np.ndarray, marking: np.ndarray, energy: np.ndarray | None = None) -> list[dict]:
    """Per interlocutor p: {'frames', 'speed2', 'pose_std', 'corr', 'lag'} over the frames where only p speaks;
    None for the measures when p speaks for fewer than MIN_FRAMES frames (or has no energy for corr)."""
    s = metrics.single_speaker(marking)
    out = []
    for p in range(3):
        k = s == p
        row = {"frames": int(k.sum()), "speed2": None, "pose_std": None, "corr": None, "lag": None}
        if row["frames"] >= MIN_FRAMES:
            sp2 = metrics.arm_speed2(motion, p)
            row["speed2"] = float(np.median(sp2[k[1:]]))
            arm = motion[k][:, metrics.CHANNELS * p + metrics.ARM]
            row["pose_std"] = float(arm.std(axis=0).mean())
            if energy is not None:
                only = np.zeros_like(marking)
                only[:, p] = k
                r, lag = metrics.speech_motion_correlation(motion, only, energy, MAX_LAG)
                row["corr"], row["lag"] = (None if np.isnan(r) else r), lag
        out.append(row)
    return out


def pooled(rows: list[list[dict]], key: str) -> list[float | None]:
    """Frame-weighted mean of one measure per interlocutor over several blocks' speaking_arms rows."""
    out = []
    for p in range(3):
        vals = [(r[p][key], r[p]["frames"]) for r in rows if r[p][key] is not None]
        w = sum(f for _, f in vals)
        out.append(sum(v * f for v, f in vals) / w if w else None)
    return out


def ratio_to(model: list[float | None], truth: list[float | None]) -> list[float | None]:
    """Per interlocutor model / truth (None where either is missing or the truth is 0)."""
    return [None if m is None or t is None or t == 0 else m / t for m, t in zip(model, truth, strict=True)]


def listener_ratio(motion: np.ndarray, marking: np.ndarray) -> list[float]:
    """Per interlocutor: mean arm energy while speaking / while listening (s2m.eval.metrics.per_interlocutor_ratio)."""
    return metrics.per_interlocutor_ratio(motion, marking)
