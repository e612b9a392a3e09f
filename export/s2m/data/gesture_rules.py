"""Arms and hands of the behavior model (s2m.data.behavior): rest postures and
posture shifts, listeners' self-adaptors, and the speaker's gesture phrases.

Repertoire, and where it comes from (rates marked "ours" are our choice, tuned
so that the corpus's speaker/listener arm energy lies in the 3–20 range of real
conversations; the literature gives the behaviours, not these numbers):

* Rest postures (arms hanging, forearms crossed in front, hands loosely
  together) and **posture shifts** between them, more often at the speaker's
  turn boundaries (Scheflen 1964; Cassell, Nakano, Bickmore, Sidner & Rich
  2001: posture shifts mark discourse-segment and turn boundaries). Rate: ours.
* **Self-adaptors** while listening: touching the face or chin, rubbing the
  hands, touching the other arm, held for seconds with small repetitive motion
  (Ekman & Friesen 1969, "adaptors"; Freedman 1972: self-touching is more
  frequent while listening than while speaking). Rate: ours.
* The speaker's **gesture phrases** (McNeill 1992; Kendon 2004): preparation,
  strokes whose apex lands on the energy peaks of their own speech (beats;
  Leonard & Cummins 2011 on beat/prosody alignment), a **post-stroke hold**
  before retraction (Kita, van Gijn & van der Hulst 1998 on gesture phases),
  and retraction to rest in pauses.
* **Deictic and interactive gestures** toward the addressed listener: the
  phrase's arm points or opens toward the listener the speaker looks at
  (McNeill 1992 on deictics; Bavelas, Chovil, Lawrie & Wade 1992 on
  interactive gestures addressed to the listener). Probability: ours.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from s2m.shared import contracts
from s2m.data.smoothing import smooth, FPS

C = contracts.CHANNELS  # channels per interlocutor (44)

SIDES = (("left", 1), ("right", -1))


@dataclass(frozen=True)
class GestureConfig:
    posture_shift_rate_hz: float = 1 / 22  # listeners' posture shifts (ours)
    posture_shift_at_turn_prob: float = 0.35  # a listener shifts posture when the floor changes
    adaptor_rate_hz: float = 1 / 20  # self-adaptors per second of listening (ours)
    adaptor_dur_s: tuple[float, float] = (1.5, 5.0)
    beat_phrase_gap_s: float = 0.9  # beats closer than this belong to one gesture phrase
    deictic_prob: float = 0.3  # a phrase opens toward the addressee (ours)
    hold_prob: float = 0.4  # a post-stroke hold before retraction
    hold_s: tuple[float, float] = (0.3, 0.9)
    fidget_deg: float = 2.5  # everyone's small hand/forearm drift


def _rest_poses(F: int, rng: np.random.Generator, cfg: GestureConfig, turn_changes: np.ndarray, CH) -> np.ndarray:
    """[F, 44] rest posture with posture shifts (three kinds), shifts partly at turn changes."""
    kind_at = np.zeros(F, int)
    shifts = set()
    k = int(rng.exponential(1.0 / cfg.posture_shift_rate_hz) * FPS)
    while k < F:
        shifts.add(k)
        k += int(rng.exponential(1.0 / cfg.posture_shift_rate_hz) * FPS) + 3 * FPS
    for c in turn_changes:
        if rng.random() < cfg.posture_shift_at_turn_prob:
            shifts.add(int(c + rng.uniform(0.2, 1.0) * FPS))
    kind = int(rng.integers(3))
    last = 0
    for s in sorted(x for x in shifts if x < F):
        if s - last < FPS:  # at most one shift a second
            continue
        kind_at[last:s] = kind
        kind = (kind + 1 + int(rng.integers(2))) % 3
        last = s
    kind_at[last:] = kind
    rest = np.zeros((F, C))
    for side, s in SIDES:
        rest[:, CH[f"{side}UpperArm.z"]] = -s * np.select([kind_at == 1, kind_at == 2], [66.0, 70.0], 76.0)
        rest[:, CH[f"{side}UpperArm.x"]] = np.select([kind_at == 1, kind_at == 2], [-18.0, -10.0], -3.0)
        rest[:, CH[f"{side}LowerArm.y"]] = -s * np.select([kind_at == 1, kind_at == 2], [95.0, 50.0], 12.0)
        rest[:, CH[f"{side}UpperArm.y"]] = s * np.select([kind_at == 1], [14.0], 0.0)
        rest[:, CH[f"{side}Hand.z"]] = s * np.select([kind_at == 1], [15.0], 3.0)
    return rest


def _adaptors(
    rest: np.ndarray, listening: np.ndarray, rng: np.random.Generator, cfg: GestureConfig, CH, events: list, p: int
):
    """Self-adaptor poses [F, 44] (rest elsewhere), their weight [F] and a repetitive-motion overlay [F, 44]."""
    F = rest.shape[0]
    tgt = rest.copy()
    on = np.zeros(F)
    rub = np.zeros((F, C))
    t = np.arange(F) / FPS
    k = int(rng.exponential(1.0 / cfg.adaptor_rate_hz) * FPS)
    while k < F:
        n = int(rng.uniform(*cfg.adaptor_dur_s) * FPS)
        b = min(F, k + n)
        if listening[k:b].mean() > 0.9:
            kind = rng.choice(["face", "hands", "arm"], p=[0.4, 0.35, 0.25])
            side, s = SIDES[int(rng.integers(2))]
            other = "right" if side == "left" else "left"
            sl = slice(k, b)
            on[sl] = 1.0
            f_hz, amp = rng.uniform(1.0, 2.2), rng.uniform(3.0, 7.0)
            osc = amp * np.sin(2 * np.pi * f_hz * t[sl] + rng.uniform(0, 2 * np.pi))
            if kind == "face":  # hand to chin / cheek, small rubbing of the fingers
                tgt[sl, CH[f"{side}UpperArm.x"]] = -rng.uniform(40, 55)
                tgt[sl, CH[f"{side}UpperArm.z"]] = -s * rng.uniform(40, 55)
                tgt[sl, CH[f"{side}LowerArm.y"]] = -s * rng.uniform(120, 140)
                tgt[sl, CH[f"{side}Hand.x"]] = -rng.uniform(10, 25)
                rub[sl, CH[f"{side}Hand.z"]] = s * osc
            elif kind == "hands":  # hands together in front, rubbing
                for sd, ss in SIDES:
                    tgt[sl, CH[f"{sd}UpperArm.x"]] = -rng.uniform(15, 25)
                    tgt[sl, CH[f"{sd}UpperArm.z"]] = -ss * rng.uniform(62, 70)
                    tgt[sl, CH[f"{sd}LowerArm.y"]] = -ss * rng.uniform(75, 90)
                    rub[sl, CH[f"{sd}LowerArm.x"]] = ss * osc
            else:  # touch / scratch the other upper arm
                tgt[sl, CH[f"{side}UpperArm.x"]] = -rng.uniform(20, 30)
                tgt[sl, CH[f"{side}UpperArm.z"]] = -s * rng.uniform(60, 68)
                tgt[sl, CH[f"{side}UpperArm.y"]] = s * rng.uniform(30, 45)
                tgt[sl, CH[f"{side}LowerArm.y"]] = -s * rng.uniform(110, 130)
                tgt[sl, CH[f"{other}LowerArm.y"]] = s * rng.uniform(60, 80)  # the other forearm comes up to be touched
                rub[sl, CH[f"{side}Hand.x"]] = osc
            events.append([p, k / FPS, b / FPS, str(kind)])
        k = b + int(rng.exponential(1.0 / cfg.adaptor_rate_hz) * FPS) + FPS
    return tgt, on, rub


def _phrases(beats: np.ndarray, gap: float) -> list[list[int]]:
    out: list[list[int]] = []
    for bt in beats:
        if out and bt - out[-1][-1] < gap * FPS:
            out[-1].append(int(bt))
        else:
            out.append([int(bt)])
    return out


def _phrase_pose(gest, a: int, b: int, sides, deictic: bool, yaw: float, amp: float, rng, CH) -> None:
    """The arms' held pose over a phrase [a, b): open toward the addressee (deictic) or raised to beat."""
    for side, s in sides:
        if deictic:
            gest[a:b, CH[f"{side}UpperArm.x"]] = -rng.uniform(35, 50)
            gest[a:b, CH[f"{side}UpperArm.z"]] = -s * rng.uniform(45, 55)
            gest[a:b, CH[f"{side}UpperArm.y"]] = np.clip(0.8 * yaw, -60, 60)
            gest[a:b, CH[f"{side}LowerArm.y"]] = -s * rng.uniform(15, 35)
            gest[a:b, CH[f"{side}Hand.z"]] = s * rng.uniform(-20, 0)
        else:
            gest[a:b, CH[f"{side}UpperArm.x"]] = -rng.uniform(18, 38) * amp
            gest[a:b, CH[f"{side}UpperArm.z"]] = -s * rng.uniform(52, 64)
            gest[a:b, CH[f"{side}UpperArm.y"]] = s * rng.uniform(-8, 14)
            gest[a:b, CH[f"{side}LowerArm.y"]] = -s * rng.uniform(55, 90) * amp
            gest[a:b, CH[f"{side}LowerArm.x"]] = s * rng.uniform(-20, 10)
            gest[a:b, CH[f"{side}Hand.x"]] = rng.uniform(-15, 10)
            gest[a:b, CH[f"{side}Hand.z"]] = s * rng.uniform(-10, 20)


def _beat_pulses(pulses, ph_beats, sides, amp: float, rng, frames, CH, events: dict, p: int) -> None:
    """One stroke per beat: forearm and hand drop to the apex at the beat, then rebound (with a head nod at half).
    Strokes of 13.5–24° with the upper arm's share 0.6 put the speaking arms' median speed² within 3× of a real
    motion-capture speaker's (docs/results/corpus-vs-mocap.md)."""
    for bt in ph_beats:
        events["beats"].append([p, bt / FPS])
        sig = rng.uniform(0.06, 0.09) * FPS
        g = np.exp(-0.5 * ((frames - bt) / sig) ** 2)
        a_st = rng.uniform(13.5, 24) * amp
        for side, s in sides:
            pulses[:, CH[f"{side}LowerArm.y"]] += s * a_st * g
            pulses[:, CH[f"{side}Hand.x"]] += 0.8 * a_st * g
            pulses[:, CH[f"{side}UpperArm.x"]] += 0.6 * a_st * g
        if rng.random() < 0.5:
            pulses[:, CH["head.x"]] += rng.uniform(2.5, 5.0) * g


def arms(
    p: int,
    F: int,
    speaking: np.ndarray,
    beats: np.ndarray,
    addressee_yaw: np.ndarray,
    turn_changes: np.ndarray,
    rng: np.random.Generator,
    events: dict,
    CH,
    cfg: GestureConfig = GestureConfig(),
) -> tuple[np.ndarray, np.ndarray]:
    """Arm channels of interlocutor p: (absolute arm pose [F, 44] on arm columns, additive pulses [F, 44]).

    speaking [F] 0/1; beats: apex frames of p's beats; addressee_yaw [F]: yaw (deg, p's frame) of whom p looks at.
    """
    rest = _rest_poses(F, rng, cfg, turn_changes, CH)
    listening = 1.0 - speaking
    ad_tgt, ad_on, rub = _adaptors(rest, listening, rng, cfg, CH, events.setdefault("adaptors", []), p)
    gest = rest.copy()
    in_phrase = np.zeros(F)
    pulses = np.zeros((F, C))
    frames = np.arange(F)
    for ph_beats in _phrases(beats, cfg.beat_phrase_gap_s):
        a = max(0, ph_beats[0] - int(0.4 * FPS))
        hold = rng.uniform(*cfg.hold_s) if rng.random() < cfg.hold_prob else 0.0
        b = min(F, ph_beats[-1] + int((0.35 + hold) * FPS))
        deictic = rng.random() < cfg.deictic_prob
        yaw = float(np.median(addressee_yaw[a:b])) if b > a else 0.0
        if deictic:  # the arm on the addressee's side opens toward them
            hands = "left" if yaw > 0 else "right"
        else:
            hands = str(rng.choice(["right", "both", "left"], p=[0.5, 0.3, 0.2]))
        sides = {"right": [SIDES[1]], "left": [SIDES[0]], "both": list(SIDES)}[hands]
        amp = rng.uniform(0.7, 1.2)
        in_phrase[a:b] = 1
        events["phrases"].append([p, a / FPS, b / FPS, hands, "deictic" if deictic else "beat", round(hold, 2)])
        _phrase_pose(gest, a, b, sides, deictic, yaw, amp, rng, CH)
        _beat_pulses(pulses, ph_beats, sides, amp, rng, frames, CH, events, p)
    w_ph = smooth(in_phrase, 0.16)[:, None]
    w_ad = smooth(ad_on, 0.22)[:, None]
    base = (1 - w_ad) * smooth(rest, 0.35) + w_ad * smooth(ad_tgt, 0.22)
    pose = (1 - w_ph) * base + w_ph * smooth(gest, 0.12) + w_ad * smooth(rub, 0.05)
    pose += smooth(rng.normal(0, 1, (F, C)), 0.35) * cfg.fidget_deg
    return pose, pulses


def arm_columns() -> list[int]:
    names = contracts.channel_names()
    return [i for i, n in enumerate(names) if n.split(".")[0].endswith(("UpperArm", "LowerArm", "Hand"))]
