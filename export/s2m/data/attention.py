"""Where each interlocutor looks (s2m.data.behavior's gaze targets): who speaks when, listener attention with lag,
anticipation, aversions and glances, the speaker's aversion, alternation and yielding gaze, micro-saccades.

Every function draws from the one generator it is given, in the order s2m.data.behavior.generate calls them;
cfg is a BehaviorConfig.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from s2m.shared import contracts
from s2m.shared.geometry import seat_yaw_table
from s2m.shared.marking import frame_runs

FPS = contracts.FPS


@dataclass(frozen=True)
class Timeline:
    """Who speaks when, per frame, shared by every interlocutor's steps."""

    F: int  # frames
    t: np.ndarray  # [F] seconds
    turns: list  # (first, end, who) frame runs of the marking (backchannels left out)
    spk: np.ndarray  # [F] who holds the floor (in an overlap, the one who started last), −1 in gaps
    last: np.ndarray  # [F] the current or last speaker (−1 before the first turn)
    nxt: np.ndarray  # [F] the current or next speaker (−1 after the last turn)
    turn_starts: np.ndarray  # first frames of the turns
    yaw_to: np.ndarray  # [n, n] seat_yaw_table(n)
    n: int = 3  # people


def timeline(marking: np.ndarray) -> Timeline:
    """marking [F, n]: who speaks when, backchannels left out (they do not take the floor)."""
    F, n = marking.shape
    turns = frame_runs(marking)
    spk = np.full(F, -1)
    for a, b, p in turns:
        spk[a:b] = p
    last = spk.copy()
    for k in range(1, F):
        if last[k] < 0:
            last[k] = last[k - 1]
    nxt = spk.copy()
    for k in range(F - 2, -1, -1):
        if nxt[k] < 0:
            nxt[k] = nxt[k + 1]
    starts = np.array([a for a, _, _ in turns], int)
    return Timeline(F, np.arange(F) / FPS, turns, spk, last, nxt, starts, seat_yaw_table(n), n)


def listener_gaze(p: int, tl: Timeline, rng, cfg) -> tuple[np.ndarray, np.ndarray]:
    """Gaze targets (yaw, pitch) [F] as a listener: the current (or last) speaker after a lag or by anticipation,
    with aversions and glances at the other listener that a change of speaker cuts short. In the gap after their
    own turn, the one who speaks next (speaker_gaze's yielding gaze, held)."""
    F, yaw_to = tl.F, tl.yaw_to
    others = [q for q in range(tl.n) if q != p]
    tgt_yaw, tgt_pitch = np.zeros(F), np.zeros(F)
    attend = np.where(tl.last >= 0, tl.last, others[0])
    attend = np.where(attend == p, -1, attend)
    # after their own turn, in the gap, they keep looking at whoever speaks next (the yielding gaze, speaker_gaze)
    yielded = (tl.last == p) & (tl.spk < 0) & (tl.nxt >= 0) & (tl.nxt != p)
    attend = np.where(yielded, tl.nxt, attend)
    # lag: shift every change of attended speaker by a random delay (or an anticipation)
    shifted = attend.copy()
    changes = np.nonzero(np.diff(attend) != 0)[0] + 1
    for c in changes:
        if attend[c] < 0 or attend[c - 1] < 0:
            continue  # their own turn starts, or ends looking at the next speaker already: no reaction to wait for
        if rng.random() < cfg.anticipate_prob:
            d = -int(rng.uniform(0.1, 0.35) * FPS)
        else:
            d = int(rng.uniform(*cfg.listener_lag_s) * FPS)
        a, b = (c, min(F, c + d)) if d > 0 else (max(0, c + d), c)
        shifted[a:b] = attend[c - 1] if d > 0 else attend[c]
    for q in others:
        tgt_yaw[shifted == q] = yaw_to[p, q]
    listening = tl.spk != p
    # a new speaker's voice ends an aversion or a glance: the gaze goes to them after the same lag
    until = _next_change(shifted)
    k = 0
    while k < F:  # aversions
        k += int(rng.exponential(1.0 / cfg.aversion_rate_hz) * FPS) + 1
        if k >= F or not listening[k] or tl.spk[k] < 0:
            continue  # while someone speaks: a change of speaker then ends it
        e = min(k + int(rng.uniform(*cfg.aversion_dur_s) * FPS), until[k])
        tgt_yaw[k:e] = tgt_yaw[k] + rng.choice([-1, 1]) * rng.uniform(12, 25)
        tgt_pitch[k:e] = rng.uniform(4, 12)
    k = 0
    while k < F:  # glances at the other listener
        k += int(rng.exponential(1.0 / cfg.other_listener_rate_hz) * FPS) + 1
        if k >= F or not listening[k] or tl.spk[k] < 0:
            continue
        other = [q for q in others if q != tl.spk[k]]
        if not other:
            continue  # two people: no other listener to glance at
        e = min(k + int(rng.uniform(0.5, 1.4) * FPS), until[k])
        tgt_yaw[k:e] = yaw_to[p, other[0] if len(other) == 1 else other[int(rng.integers(len(other)))]]
    return tgt_yaw, tgt_pitch


def _next_change(x: np.ndarray) -> np.ndarray:
    """[F] for each frame k, the first frame after k where x differs from x[k] (F if none)."""
    starts = np.flatnonzero(np.diff(x)) + 1  # the first frame of each new value
    return np.append(starts, x.size)[np.searchsorted(starts, np.arange(x.size), side="right")]


def speaker_gaze(p: int, tl: Timeline, tgt_yaw: np.ndarray, tgt_pitch: np.ndarray, rng, cfg):
    """Overwrite the targets in p's own turns: avert at the start, alternate between the listeners, look at the next
    speaker at the end."""
    F, yaw_to = tl.F, tl.yaw_to
    others = [q for q in range(tl.n) if q != p]
    centre = float(np.mean([yaw_to[p, q] for q in others]))
    for a, b in [(a, b) for a, b, q in tl.turns if q == p]:
        k = a
        if rng.random() < cfg.speaker_avert_prob:
            n = int(rng.uniform(*cfg.speaker_avert_s) * FPS)
            tgt_yaw[a : min(b, a + n)] = centre + rng.choice([-1, 1]) * rng.uniform(14, 26)
            tgt_pitch[a : min(b, a + n)] = rng.uniform(5, 12)
            k = a + n
        who = int(rng.integers(len(others)))
        while k < b:
            n = int(rng.uniform(*cfg.speaker_dwell_s) * FPS)
            tgt_yaw[k : min(b, k + n)] = yaw_to[p, others[who]]
            tgt_pitch[k : min(b, k + n)] = rng.uniform(-2, 3)
            who = _next_listener(rng, who, len(others))
            k += n
        nx = tl.nxt[min(F - 1, b)] if b < F else -1
        if nx >= 0 and nx != p:
            y0 = max(a, b - int(cfg.yield_gaze_s * FPS))
            tgt_yaw[y0:b] = yaw_to[p, nx]
            tgt_pitch[y0:b] = 0.0


def _next_listener(rng, who: int, listeners: int) -> int:
    """The speaker's gaze moves on to another listener: the other one of two, a random other one of more."""
    if listeners <= 2:
        return (listeners - 1) - who
    return (who + 1 + int(rng.integers(listeners - 1))) % listeners


def micro_saccades(F: int, rng) -> np.ndarray:
    """[F, 2] small eye-only offsets (yaw, pitch), held for 0.3–0.9 s each."""
    micro = np.zeros((F, 2))
    k = 0
    while k < F:
        n = int(rng.uniform(0.3, 0.9) * FPS)
        micro[k : k + n] = rng.normal(0, 1.2, 2)
        k += n
    return micro
