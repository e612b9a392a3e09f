"""The rule-based behavior model that animates the synthetic corpus, for groups of 2 to 8 (three in the paper's).

Input: who speaks when (turns, at 30 fps; overlaps allowed) and each interlocutor's own speech
(energy envelope). Output: the 44 channels of every interlocutor per frame, in
the layout of contracts/motion-layout.json (degrees, Euler YXZ on the T-pose;
x > 0 bends forward / looks down, y > 0 turns to the character's left).

Rules, and where they come from:

* Listeners orient gaze, head and (a little) torso to the speaker, computed
  from the seat geometry; they react to a new speaker after a short lag
  (0.1–0.3 s: an orienting saccade to a voice), some anticipate the turn
  change (Vertegaal et al. 2001: listeners look at the speaker most of the
  time; Jokinen et al. 2009: gaze at turn transitions). A new voice ends a
  listener's glance away; a speaker who yields keeps looking at the one who
  takes the turn (s2m.data.attention).
* Gaze is shared between eyes and head: the head takes about 2/3 of a shift
  and lags; the eyes lead and counter-rotate (Freedman & Sparks 1997; Ma &
  Deng 2009). Saccades are fast, with micro-saccades in fixations (Lee,
  Badler & Badler 2002, "Eyes Alive").
* Listeners glance away now and then and occasionally at the other listener
  (Argyle & Cook 1976: listeners look more than speakers but not constantly).
* Back-channel nods at the speaker's pauses (Ward & Tsukahara 2000; Duncan 1972).
* The speaker averts gaze at utterance starts and looks at a listener near the
  end of the turn, at the one who speaks next (Kendon 1967); in between the
  gaze alternates between the two listeners.
* Arms and hands (s2m.data.gesture_rules, with its sources): the speaker's gesture
  phrases (beats on the energy peaks of their own speech, post-stroke holds,
  deictic/interactive gestures toward the addressee), everyone's rest postures
  and posture shifts, listeners' self-adaptors; the head nods lightly on
  emphasised peaks (Graf et al. 2002; Busso et al. 2007).
* Back-channel nods carry into the shoulders and chest.
* Everyone sways and breathes (postural sway ~0.1–0.3 Hz; breathing 12–18/min).
* Overlaps (s2m.data.groups): everyone who holds a turn gestures, overlapping or not; listeners attend to the one
  who started last; a backchannel ("mm-hm") does not take the floor: its speaker nods and stays a listener
  (Duncan 1972; Ward & Tsukahara 2000).

All joint values are clipped to the layout's joint limits.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import find_peaks

from s2m.shared import contracts
from s2m.shared.marking import true_runs
from s2m.data import gesture_rules
from s2m.data.attention import Timeline, listener_gaze, micro_saccades, speaker_gaze, timeline
from s2m.data.smoothing import smooth

FPS = contracts.FPS
CHANNELS = contracts.CHANNELS


@dataclass(frozen=True)
class BehaviorConfig:
    listener_lag_s: tuple[float, float] = (0.1, 0.3)  # reaction to a new speaker
    anticipate_prob: float = 0.3  # listener looks at the next speaker before they start
    aversion_rate_hz: float = 0.06  # listener glances away, per second of listening
    aversion_dur_s: tuple[float, float] = (0.4, 1.1)
    other_listener_rate_hz: float = 0.03  # listener glances at the other listener
    nod_prob: float = 0.5  # a listener nods at a speaker pause
    pause_min_s: float = 0.2  # a silence this long inside a turn is a pause
    speaker_avert_prob: float = 0.75  # speaker averts at an utterance start
    speaker_avert_s: tuple[float, float] = (0.5, 1.2)
    speaker_dwell_s: tuple[float, float] = (1.2, 3.5)  # speaker's gaze dwell on one listener
    yield_gaze_s: float = 0.9  # speaker looks at the next speaker before yielding
    head_share: float = 0.62  # share of a gaze shift taken by head + neck
    body_share: float = 0.12  # share taken by the torso
    beat_prominence_db: float = 6.0  # energy peak prominence that makes a beat
    beat_min_gap_s: float = 0.28
    gestures: gesture_rules.GestureConfig = gesture_rules.GestureConfig()  # arms and hands (s2m.data.gesture_rules)


def _limits() -> tuple[np.ndarray, np.ndarray]:
    lim = np.array([ab for j in contracts.load("motion-layout")["joints"] for ab in j["limitsDeg"]], np.float64)
    return lim[:, 0], lim[:, 1]


class _Channels:
    """Index helper: C['head.y'] → channel index within 44."""

    def __init__(self):
        self.names = contracts.channel_names()
        self.idx = {n: i for i, n in enumerate(self.names)}

    def __getitem__(self, k: str) -> int:
        return self.idx[k]


CH = _Channels()


def energy_db(x16k: np.ndarray, frames: int) -> np.ndarray:
    """Per-frame RMS (dB) of one interlocutor's own track over 1024-sample windows."""
    from s2m.shared.features import _frames, frame_centres

    fr = _frames(np.asarray(x16k, np.float32), frame_centres(frames), 1024).astype(np.float64)
    rms = np.sqrt((fr * fr).mean(axis=1))
    return 20 * np.log10(rms + 1e-5)


def find_beats(edb: np.ndarray, speaking: np.ndarray, cfg: BehaviorConfig) -> np.ndarray:
    """Frames of beat apexes: prominent peaks of the smoothed energy while speaking."""
    e = smooth(edb, 0.025)
    peaks, _ = find_peaks(e, prominence=cfg.beat_prominence_db, distance=max(1, int(cfg.beat_min_gap_s * FPS)))
    return peaks[speaking[peaks] > 0.5]


def _gaze_chain(m: np.ndarray, tgt_yaw, tgt_pitch, micro, cfg: BehaviorConfig) -> None:
    """Eyes lead, head + neck follow, the torso a little (adds to m [F, 44])."""
    eye_t = smooth(tgt_yaw, 0.03)
    head_chain = smooth(tgt_yaw * cfg.head_share, 0.2)
    body = smooth(tgt_yaw * cfg.body_share, 0.6)
    m[:, CH["head.y"]] = head_chain * 0.65
    m[:, CH["neck.y"]] = head_chain * 0.35
    m[:, CH["upperChest.y"]] = body * 0.4
    m[:, CH["chest.y"]] = body * 0.35
    m[:, CH["spine.y"]] = body * 0.25
    m[:, CH["gaze.yaw"]] = eye_t - head_chain - body + micro[:, 0]
    pitch_eye = smooth(tgt_pitch, 0.03)
    pitch_head = smooth(tgt_pitch * 0.5, 0.2)
    m[:, CH["head.x"]] += pitch_head * 0.7
    m[:, CH["neck.x"]] += pitch_head * 0.3
    m[:, CH["gaze.pitch"]] = pitch_eye - pitch_head + micro[:, 1]


def _sway_and_breath(m: np.ndarray, tl: Timeline, rng) -> None:
    """Postural sway, breathing and a slow head drift (everyone)."""
    t = tl.t
    ph = rng.uniform(0, 2 * np.pi, 6)
    fr = rng.uniform(0.1, 0.28, 3)
    breath = rng.uniform(0.22, 0.3)
    m[:, CH["spine.x"]] += 1.2 * np.sin(2 * np.pi * fr[0] * t + ph[0]) + 0.8
    m[:, CH["spine.z"]] += 1.0 * np.sin(2 * np.pi * fr[1] * t + ph[1])
    m[:, CH["hips.z"]] += 0.6 * np.sin(2 * np.pi * fr[2] * t + ph[2])
    m[:, CH["chest.x"]] += -0.9 * np.sin(2 * np.pi * breath * t + ph[3])
    for side, s in (("left", 1), ("right", -1)):
        m[:, CH[f"{side}Shoulder.z"]] += s * 0.7 * np.sin(2 * np.pi * breath * t + ph[3])
    drift = smooth(rng.normal(0, 1, (tl.F, 3)), 0.8) * np.array([3.0, 3.0, 2.5])
    m[:, CH["head.x"]] += drift[:, 0]
    m[:, CH["head.y"]] += drift[:, 1]
    m[:, CH["head.z"]] += drift[:, 2]


def _arms(m, p: int, tl: Timeline, floor, energy, tgt_yaw, rng, events: dict, cfg: BehaviorConfig) -> None:
    """Arms and hands (s2m.data.gesture_rules): rest postures, shifts, self-adaptors, gesture phrases in p's own turns
    (overlapping ones too; backchannels are not turns); the speaker leans in a little."""
    speaking = (floor[:, p] > 0.5).astype(float)
    beats = find_beats(energy, speaking, cfg)
    pose, pulses = gesture_rules.arms(
        p, tl.F, speaking, beats, smooth(tgt_yaw, 0.3), tl.turn_starts, rng, events, CH, cfg.gestures
    )
    arm_cols = gesture_rules.arm_columns()
    m[:, arm_cols] += pose[:, arm_cols]
    m += pulses
    m[:, CH["spine.x"]] += smooth(speaking * 2.0, 0.6)


def _nods(m, p: int, pauses: list[tuple[int, int]], F: int, rng, events: dict, cfg: BehaviorConfig) -> None:
    """Back-channel nods at the speakers' pauses (as a listener), carried into the shoulders and chest."""
    for a, _b in pauses:
        if rng.random() < cfg.nod_prob:
            k0 = a + int(rng.uniform(0.05, 0.3) * FPS)
            amp = rng.uniform(5, 11)
            n_nods = 1 + int(rng.random() < 0.35)
            period = rng.uniform(0.38, 0.55) * FPS
            kk = np.arange(F) - k0
            shape = np.where((kk >= 0) & (kk < n_nods * period), 0.5 * (1 - np.cos(2 * np.pi * kk / period)), 0.0)
            m[:, CH["head.x"]] += amp * shape
            m[:, CH["neck.x"]] += 0.3 * amp * shape
            # the nod carries into the upper body: shoulders lift and the chest follows a little
            lift = smooth(shape, 0.08) * rng.uniform(0.25, 0.45) * amp
            for side, sgn in (("left", 1), ("right", -1)):
                m[:, CH[f"{side}Shoulder.z"]] += sgn * lift
            m[:, CH["upperChest.x"]] += 0.25 * amp * smooth(shape, 0.1)
            events["nods"].append([p, k0 / FPS])


def _backchannel_nods(m, p: int, backchannels, F: int, rng, events: dict) -> None:
    """p nods as they say their backchannel (a listener's "mm-hm"), a little after its onset."""
    for q, a, _b in backchannels:
        if q != p:
            continue
        k0 = a + int(rng.uniform(0.0, 0.15) * FPS)
        amp, period = rng.uniform(5, 10), rng.uniform(0.38, 0.55) * FPS
        kk = np.arange(F) - k0
        shape = np.where((kk >= 0) & (kk < period), 0.5 * (1 - np.cos(2 * np.pi * kk / period)), 0.0)
        m[:, CH["head.x"]] += amp * shape
        m[:, CH["neck.x"]] += 0.3 * amp * shape
        events["nods"].append([p, k0 / FPS])


def generate(
    marking: np.ndarray,
    energies: list[np.ndarray],
    seed: int,
    cfg: BehaviorConfig = BehaviorConfig(),
    turn_pauses: list[list[tuple[int, int]]] | None = None,
    backchannels: list[tuple[int, int, int]] = (),
) -> tuple[np.ndarray, dict]:
    """marking [F, n] (overlaps allowed); energies: per-interlocutor energy (dB) [F]; → motion [F, 44·n] degrees,
    events.

    turn_pauses: for each interlocutor, (start, end) frames of the pauses inside
    their turns (silences between sentences); derived from energy if omitted.
    backchannels: (who, start, end) frames of the marked runs that are backchannels, not turns.
    The steps draw from one generator in a fixed order (per interlocutor: listener
    gaze, speaker gaze, micro-saccades, sway, arms, nods), so a seed gives one motion.
    """
    rng = np.random.default_rng(seed)
    n = marking.shape[1]
    floor = np.array(marking, copy=True)
    for q, a, b in backchannels:
        floor[a:b, q] = 0.0
    tl = timeline(floor)
    lo, hi = _limits()
    motion = np.zeros((tl.F, n, CHANNELS))
    events = {"beats": [], "nods": [], "phrases": []}
    for p in range(n):
        tgt_yaw, tgt_pitch = listener_gaze(p, tl, rng, cfg)
        speaker_gaze(p, tl, tgt_yaw, tgt_pitch, rng, cfg)
        micro = micro_saccades(tl.F, rng)
        m = motion[:, p, :]  # a view: the steps write into motion
        _gaze_chain(m, tgt_yaw, tgt_pitch, micro, cfg)
        _sway_and_breath(m, tl, rng)
        _arms(m, p, tl, floor, energies[p], tgt_yaw, rng, events, cfg)
        pauses = []
        for q in (q for q in range(n) if q != p):
            pauses += (
                turn_pauses[q] if turn_pauses is not None else _pauses_from_energy(energies[q], marking[:, q], cfg)
            )
        _nods(m, p, pauses, tl.F, rng, events, cfg)
        _backchannel_nods(m, p, backchannels, tl.F, rng, events)
        np.clip(m, lo, hi, out=m)
    return motion.reshape(tl.F, n * CHANNELS).astype(np.float32), events


def _pauses_from_energy(edb: np.ndarray, marked: np.ndarray, cfg: BehaviorConfig) -> list[tuple[int, int]]:
    """(start, end) frames of silences ≥ pause_min inside the marked speech of one interlocutor."""
    quiet = (edb < edb.max() - 35) & (marked > 0.5)
    return [(a, b) for a, b in true_runs(quiet) if b - a >= cfg.pause_min_s * FPS]
