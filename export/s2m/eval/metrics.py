"""Motion metrics shared by the corpus tests and the evaluation report.

All take motion [F, 132] in degrees and marking [F, 3].
"""

from __future__ import annotations

import numpy as np
from scipy import linalg

from s2m.shared import contracts, geometry

CHANNELS = contracts.load("motion-layout")["channelsPerInterlocutor"]  # 44
ARM = np.arange(
    contracts.load("motion-layout")["armChannels"]["start"], contracts.load("motion-layout")["armChannels"]["end"]
)


def single_speaker(marking: np.ndarray) -> np.ndarray:
    """[F] index of the only marked speaker, −1 where none or several are marked."""
    one = marking.sum(axis=1) == 1
    return np.where(one, marking.argmax(axis=1), -1)


def gaze_at_speaker_rate(
    motion: np.ndarray, marking: np.ndarray, tol_deg: float = geometry.LOOK_AT_TOLERANCE_DEG
) -> float:
    """Share of (listener, frame) pairs, over frames with one speaker, where the listener looks at the speaker.

    Looks at: the listener's gaze ray (s2m.shared.geometry: forward kinematics, the stage's definition) is within tol
    degrees of the line to the speaker's eyes.
    """
    s = single_speaker(marking)
    hits, n = 0, 0
    for q in range(3):
        k = s == q
        if not k.any():
            continue
        for p in range(3):
            if p != q:
                hits += int(geometry.looks_at(motion[k], p, q, tol_deg).sum())
                n += int(k.sum())
    return hits / max(1, n)


def arm_speed2(motion: np.ndarray, p: int) -> np.ndarray:
    """[F−1] squared arm velocity (deg/frame)² of interlocutor p."""
    return (np.diff(motion[:, CHANNELS * p + ARM], axis=0) ** 2).sum(axis=1)


def speaker_listener_energy_ratio(motion: np.ndarray, marking: np.ndarray) -> float:
    """Mean arm motion energy of whoever speaks / mean of the listeners, over frames with one speaker."""
    s = single_speaker(marking)[1:]
    sp, li = [], []
    for p in range(3):
        e = arm_speed2(motion, p)
        sp.append(e[s == p])
        li.append(e[(s >= 0) & (s != p)])
    return float(np.concatenate(sp).mean() / max(1e-12, np.concatenate(li).mean()))


def kinematic_beats(motion: np.ndarray, p: int, min_speed2: float | None = None) -> np.ndarray:
    """Frames of local minima of p's arm speed that follow real motion (the apex/stop of a stroke)."""
    v = arm_speed2(motion, p)
    thr = np.percentile(v, 75) if min_speed2 is None else min_speed2
    k = np.arange(2, v.size - 2)
    is_min = (v[k] < v[k - 1]) & (v[k] <= v[k + 1])
    strong = np.maximum(v[k - 2], v[k + 2]) > thr
    return k[is_min & strong] + 1


def beat_alignment(
    motion: np.ndarray,
    marking: np.ndarray,
    audio_beats: list[tuple[int, int]],
    sigma: float = 3.0,
    shuffles: int = 20,
    seed: int = 0,
) -> tuple[float, float]:
    """BeatAlign-style score (Li et al. 2021): mean over audio beats (p, frame) of exp(−d²/2σ²), d the distance to
    p's nearest kinematic beat. Returns (score, chance), chance from kinematic beats shifted by random offsets."""
    rng = np.random.default_rng(seed)
    kb = [kinematic_beats(motion, p) for p in range(3)]
    F = motion.shape[0]

    def score(beats):
        vals = []
        for p, f in audio_beats:
            if beats[p].size:
                vals.append(np.exp(-(np.min(np.abs(beats[p] - f)) ** 2) / (2 * sigma**2)))
        return float(np.mean(vals)) if vals else 0.0

    real = score(kb)
    chance = np.mean([score([(b + rng.integers(15, 60)) % F for b in kb]) for _ in range(shuffles)])
    return real, float(chance)


def frechet(a: np.ndarray, b: np.ndarray) -> float:
    """Fréchet distance between Gaussians fitted to two sets of vectors [N, D]."""
    mu1, mu2 = a.mean(0), b.mean(0)
    eye = np.eye(a.shape[1]) * 1e-6  # keeps sqrtm defined for degenerate sets (a constant pose)
    s1, s2 = np.cov(a, rowvar=False) + eye, np.cov(b, rowvar=False) + eye
    covmean = np.asarray(linalg.sqrtm(s1 @ s2)).real
    return float(((mu1 - mu2) ** 2).sum() + np.trace(s1 + s2 - 2 * covmean))


def per_interlocutor_ratio(motion: np.ndarray, marking: np.ndarray) -> list[float]:
    """For each p: p's mean arm energy while p speaks / while p listens (frames with one speaker).

    nan where either is absent."""
    s = single_speaker(marking)[1:]
    out = []
    for p in range(3):
        e = arm_speed2(motion, p)
        sp, li = e[s == p], e[(s >= 0) & (s != p)]
        out.append(float(sp.mean() / max(1e-12, li.mean())) if sp.size and li.size else float("nan"))
    return out


def seam_energy_share(motion: np.ndarray, starts, radius: int = 5) -> tuple[float, float]:
    """(share of all arm energy within ±radius frames of a window seam, share of frames there); seams: starts > 0."""
    F = motion.shape[0]
    near = np.zeros(F - 1, bool)
    for s in starts:
        if s > 0:
            near[max(0, s - radius - 1) : min(F - 1, s + radius)] = True
    e = sum(arm_speed2(motion, p) for p in range(3))
    if e.sum() < 1e-9:  # arms that never move have no energy to share out
        return float("nan"), float(near.mean())
    return float(e[near].sum() / e.sum()), float(near.mean())


def arm_acceleration(motion: np.ndarray, p: int) -> np.ndarray:
    """[F] magnitude of p's arm acceleration (deg/frame²), smoothed with a Gaussian of σ = 2 frames."""
    from scipy.ndimage import gaussian_filter1d

    x = motion[:, CHANNELS * p + ARM].astype(np.float64)
    return gaussian_filter1d(np.sqrt((np.gradient(np.gradient(x, axis=0), axis=0) ** 2).sum(axis=1)), 2.0)


def speech_motion_correlation(
    motion: np.ndarray, marking: np.ndarray, energy: np.ndarray, max_lag: int = 15, shift: int = 0
) -> tuple[float, int]:
    """Best-lag Pearson correlation (lags 0…max_lag, motion after speech) of the speaker's arm acceleration with
    their own speech energy (dB, Gaussian σ = 1.5 frames), pooled over interlocutors, over frames where they speak.

    Why acceleration: a stroke's apex, which the behaviour model (and McNeill's beats) put on the energy peak, is
    where the arm reverses — speed is lowest there and acceleration highest — so speed correlates with energy only
    weakly even on the ground truth (about 0.1), acceleration clearly (about 0.3). shift > 0 rolls the motion by
    that many frames first (the chance level). Returns (correlation, lag).
    """
    from scipy.ndimage import gaussian_filter1d

    F = motion.shape[0]
    accs = [np.roll(arm_acceleration(motion, p), shift) for p in range(3)]
    energies = [gaussian_filter1d(energy[:, p].astype(np.float64), 1.5) for p in range(3)]
    speaking = [marking[:, p] > 0.5 for p in range(3)]
    best, best_lag = -1.0, 0
    for lag in range(max_lag + 1):
        xs, ys = [], []
        for acc, e, sp in zip(accs, energies, speaking, strict=True):
            m = sp[: F - lag] & sp[lag:]
            xs.append(e[: F - lag][m])
            ys.append(acc[lag:][m])
        x, y = np.concatenate(xs), np.concatenate(ys)
        if x.size > 2 and x.std() > 0 and y.std() > 0:
            r = float(np.corrcoef(x, y)[0, 1])
            if r > best:
                best, best_lag = r, lag
    return (best, best_lag) if best > -1.0 else (float("nan"), 0)  # nan: no motion (or no speech) to correlate


def _both_look(looks: list[np.ndarray], who: int, f: int) -> bool:
    return all(looks[q][f] == who for q in range(3) if q != who)


def gaze_latency_ms(motion: np.ndarray, segs) -> tuple[list[float], int]:
    """For each turn (start, end, who): milliseconds until both listeners look at the new speaker (none for a
    turn they were already looking at), and how many turns they never looked within 5 s."""
    fps = contracts.FPS
    looks = [geometry.looked_at(motion, q) for q in range(3)]
    out: list[float] = []
    never = 0
    for start, _end, who in segs:
        k = int(round(start * fps))
        if k > 0 and _both_look(looks, who, k - 1):
            continue  # already looking at them
        f = next((f for f in range(k, min(len(motion), k + 5 * fps)) if _both_look(looks, who, f)), None)
        if f is None:
            never += 1
        else:
            out.append((f - k) * 1000 / fps)
    return out, never


def turn_changes(segs) -> list:
    """The segments where the speaker changes (a pause within one speaker's talk is not a turn)."""
    return [s for i, s in enumerate(segs) if i == 0 or segs[i - 1][2] != s[2]]
