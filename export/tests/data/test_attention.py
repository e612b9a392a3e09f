"""The behaviour model's listener gaze at changes of speaker (s2m.data.attention), on a constructed conversation:
no speech synthesis, so it runs in the fast suite."""

import dataclasses

import numpy as np

from s2m.data import behavior
from s2m.data.attention import listener_gaze, speaker_gaze, timeline
from s2m.eval.metrics import gaze_latency_ms, turn_changes
from s2m.shared import contracts
from s2m.shared.geometry import looked_at
from s2m.shared.marking import rasterize

FPS = contracts.FPS


def _conversation(seconds=600, seed=1):
    """Turns of 1.5–6 s by a random next speaker, with gaps of 0–0.8 s."""
    rng = np.random.default_rng(seed)
    segs, t, who = [], 0.5, 0
    while t < seconds - 7:
        d = rng.uniform(1.5, 6)
        segs.append((t, t + d, who))
        t += d + rng.uniform(0, 0.8)
        who = (who + 1 + int(rng.integers(2))) % 3
    return segs, rasterize(segs, int(seconds * FPS))


def _motion(cfg, seed=3):
    segs, mk = _conversation()
    energies = [np.where(mk[:, p] > 0, -20.0, -80.0) for p in range(3)]
    motion, _ = behavior.generate(mk, energies, seed=seed, cfg=cfg)
    return segs, motion


def _latencies(**kw):
    cfg = dataclasses.replace(behavior.BehaviorConfig(), **kw)
    segs, motion = _motion(cfg)
    ms, never = gaze_latency_ms(motion, turn_changes(segs))
    assert never == 0
    assert len(ms) > 50
    return cfg, np.asarray(ms)


def test_both_listeners_look_at_a_new_speaker_within_the_lag_and_a_saccade():
    # the slowest reactions are the longest lag plus the eye and head movement; an aversion or a glance that starts
    # just after the reaction is the rest (before they ended at a change of speaker: p95 837 ms here)
    cfg, ms = _latencies()
    lag = cfg.listener_lag_s[1] * 1000
    assert np.percentile(ms, 90) <= lag + 100
    assert np.percentile(ms, 95) <= lag + 250


def test_a_new_speaker_ends_an_aversion():
    # listeners who look away often (0.5 Hz, 0.4–1.1 s each) still turn to a new speaker within the lag in three
    # turns of four: a change of speaker ends the aversion (before: p75 650 ms with the same lag)
    cfg, ms = _latencies(aversion_rate_hz=0.5)
    assert np.percentile(ms, 75) <= cfg.listener_lag_s[1] * 1000 + 150


def test_a_yielding_speaker_keeps_looking_at_the_next_speaker_through_the_gap():
    segs = [(1.0, 4.0, 0), (4.6, 8.0, 1), (8.3, 11.0, 2)]
    mk = rasterize(segs, 12 * FPS)
    tl = timeline(mk)
    cfg = dataclasses.replace(behavior.BehaviorConfig(), aversion_rate_hz=1e-9, other_listener_rate_hz=1e-9)
    yaw, pitch = listener_gaze(0, tl, np.random.default_rng(0), cfg)
    speaker_gaze(0, tl, yaw, pitch, np.random.default_rng(0), cfg)
    gap = slice(int(4.0 * FPS), int(4.6 * FPS))
    assert np.all(yaw[gap] == tl.yaw_to[0, 1])  # from the end of their turn to the next one's start and on
    assert np.all(yaw[int(4.6 * FPS) : int(5.0 * FPS)] == tl.yaw_to[0, 1])


def test_the_corpus_listeners_looks_are_the_speakers_in_a_turn():
    # the whole chain (targets, eyes, head, torso): during a long turn both listeners mostly look at the speaker
    segs, motion = _motion(behavior.BehaviorConfig())
    looks = [looked_at(motion, q) for q in range(3)]
    shares = []
    for a, b, who in segs:
        f = np.arange(int((a + 1) * FPS), int(b * FPS))
        if f.size:
            shares += [np.mean(looks[q][f] == who) for q in range(3) if q != who]
    assert np.mean(shares) > 0.75
