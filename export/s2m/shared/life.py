"""Face and idle life (contracts/life.json): mouths from the speech, blinks, breathing, gaze micro-saccades.

The TypeScript twin is src/motion/life.ts; tests/vectors/life.json pins both. Causal and frame by frame, so live mode
runs the same steps as a whole recording. Nothing here changes the generator's output: `apply` adds the breathing and
the saccades to a pose, and the face weights are new channels.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from s2m.shared import contracts

FACE = contracts.load("life")["faceChannels"]
FEATURES = ("mouths", "blinks", "breathing")


def cfg() -> dict:
    return contracts.load("life")


def mulberry32(seed: int):
    """The shared 32-bit generator: a function returning floats in [0, 1), the same sequence as the TypeScript one."""
    state = seed & 0xFFFFFFFF

    def rnd() -> float:
        nonlocal state
        state = (state + 0x6D2B79F5) & 0xFFFFFFFF
        t = state
        t = ((t ^ (t >> 15)) * (t | 1)) & 0xFFFFFFFF
        t = (t ^ (t + (((t ^ (t >> 7)) * (t | 61)) & 0xFFFFFFFF))) & 0xFFFFFFFF
        return ((t ^ (t >> 14)) & 0xFFFFFFFF) / 4294967296.0

    return rnd


def stream(seed: int, person: int, name: str):
    s = cfg()["seedStreams"][name]
    return mulberry32((seed * 1000003 + person * 7919 + s) % 4294967296)


def breath_value(phase: float, inhale: float) -> float:
    """One breath as a raised cosine: 0 at the start, 1 at full inhale (phase = inhale), back to 0 at phase 1."""
    if phase < inhale:
        return 0.5 - 0.5 * math.cos(math.pi * phase / inhale)
    return 0.5 + 0.5 * math.cos(math.pi * (phase - inhale) / (1 - inhale))


@dataclass
class Mouth:
    """One person's mouth: level normalisation, smoothing and the vowel shape."""

    floor: float | None = None
    peak: float = 0.0
    y: float = 0.0
    mean: float | None = None
    var: float = 0.0
    r: float = 0.0

    def step(self, level: float, tilt: float, voiced: bool, speaking: bool) -> list[float]:
        m = cfg()["mouth"]
        if self.floor is None:
            self.floor, self.peak = level, level + m["minRange"]
        self.floor = min(level, self.floor + m["floorRisePerFrame"])
        self.peak = max(level, self.peak - m["peakFallPerFrame"], self.floor + m["minRange"])
        x = (level - self.floor - m["gate"]) / (self.peak - self.floor - m["gate"])
        target = min(1.0, max(0.0, x)) if speaking else 0.0
        self.y += (m["attack"] if target > self.y else m["release"]) * (target - self.y)
        if voiced:
            if self.mean is None:
                self.mean, self.var = tilt, m["tiltInitStd"] ** 2
            z = (tilt - self.mean) / math.sqrt(self.var) / m["tiltScale"]
            self.r = min(1.0, max(-1.0, z))
            a = 1.0 / m["tiltFrames"]
            d = tilt - self.mean
            self.mean += a * d
            self.var = (1 - a) * (self.var + a * d * d)
        y, r = self.y, self.r
        rnd, spread, neutral = max(0.0, r), max(0.0, -r), 1.0 - abs(r)
        # mouthOpen, aa, ih, ou, ee, oh
        return [y, y * neutral, y * spread * (1 - y), y * rnd * (1 - y), y * spread * y, y * rnd * y]


@dataclass
class Person:
    """One person's life state: mouth, blink, breath, saccade."""

    seed: int
    who: int
    mouth: Mouth = field(default_factory=Mouth)
    blink_at: int = -1  # index into the blink shape, -1 when the eyes are open
    since: int = 10**9  # frames since the last blink started
    was_speaking: bool = False
    gaze: tuple[float, float] | None = None

    def __post_init__(self):
        self.r_blink = stream(self.seed, self.who, "blink")
        self.r_breath = stream(self.seed, self.who, "breathing")
        self.r_sacc = stream(self.seed, self.who, "saccades")
        self.phase = self.r_breath()
        self.hold = 0
        self.sacc = (0.0, 0.0)

    def _blink(self, speaking: bool, gaze: tuple[float, float]) -> float:
        b = cfg()["blink"]
        fps = contracts.FPS
        p = (b["perMinuteSpeaking"] if speaking else b["perMinuteListening"]) / 60.0 / fps
        if (
            self.gaze is not None
            and math.hypot(gaze[0] - self.gaze[0], gaze[1] - self.gaze[1]) > b["gazeShiftDegPerFrame"]
        ):
            p = max(p, b["gazeShiftProbability"])
        if self.was_speaking and not speaking:
            p = max(p, b["turnEndProbability"])
        self.gaze, self.was_speaking = gaze, speaking
        u = self.r_blink()  # one draw every frame
        self.since += 1
        if self.blink_at < 0 and self.since > b["refractoryFrames"] and u < p:
            self.blink_at, self.since = 0, 0
        if self.blink_at < 0:
            return 0.0
        w = b["shape"][self.blink_at]
        self.blink_at = self.blink_at + 1 if self.blink_at + 1 < len(b["shape"]) else -1
        return w

    def _breath(self, speaking: bool) -> float:
        br = cfg()["breathing"]
        v = breath_value(self.phase, br["inhaleShare"])
        rate = br["perMinuteSpeaking"] if speaking else br["perMinuteListening"]
        self.phase = (self.phase + rate / 60.0 / contracts.FPS) % 1.0
        return v

    def _saccade(self) -> tuple[float, float]:
        s = cfg()["saccades"]
        if self.hold <= 0:
            lo, hi = s["holdFrames"]
            self.hold = lo + math.floor(self.r_sacc() * (hi - lo + 1))
            self.sacc = ((self.r_sacc() * 2 - 1) * s["yawDeg"], (self.r_sacc() * 2 - 1) * s["pitchDeg"])
        self.hold -= 1
        return self.sacc

    def step(self, level, tilt, voiced, speaking, gaze) -> tuple[list[float], float, tuple[float, float]]:
        face = self.mouth.step(level, tilt, voiced, speaking)
        face.append(self._blink(speaking, gaze))
        return face, self._breath(speaking), self._saccade()


def compute(levels, tilts, voiced, marking, gaze, seed: int = 0) -> dict[str, np.ndarray]:
    """Life for F frames: levels/tilts/voiced [F × 3] (each person's audio; a mix repeats it), marking [F × 3],
    the model's gaze [F × 3 × 2] (yaw, pitch degrees). Returns face [F × 3 × 7], breath [F × 3] in [0, 1],
    saccade [F × 3 × 2] degrees."""
    f = len(marking)
    people = [Person(seed, p) for p in range(3)]
    face = np.zeros((f, 3, len(FACE)), np.float32)
    breath = np.zeros((f, 3), np.float32)
    sacc = np.zeros((f, 3, 2), np.float32)
    for k in range(f):
        for p, person in enumerate(people):
            g = (float(gaze[k][p][0]), float(gaze[k][p][1]))
            fc, b, s = person.step(
                float(levels[k][p]), float(tilts[k][p]), bool(voiced[k][p]), bool(marking[k][p] > 0.5), g
            )
            face[k, p], breath[k, p], sacc[k, p] = fc, b, s
    return {"face": face, "breath": breath, "saccade": sacc}


def mix_inputs(feats: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every person's level, tilt and voicing [F × 3] from one mix's features [F × 33] (a mix repeats them)."""
    names = contracts.load("features")["names"]
    m = cfg()["mouth"]
    col = lambda c: np.repeat(feats[:, names.index(c)][:, None], 3, 1)  # noqa: E731
    return col(m["levelFeature"]), col(m["tiltFeature"]), col("f0") > 0


def from_features(feats: np.ndarray, marking: np.ndarray, motion: np.ndarray, seed: int = 0) -> dict[str, np.ndarray]:
    """Life from one recording's features [F × 33] (the mix: every person's mouth follows it while they are marked),
    its marking [F × 3] and the generated motion [F × 132] (degrees)."""
    f = min(len(feats), len(marking), len(motion))
    lv, tl, vo = mix_inputs(feats[:f])
    gz = motion[:f].reshape(f, 3, -1)[:, :, :2]
    return compute(lv, tl, vo, marking[:f], gz, seed)


def apply(pose44: np.ndarray, breath: float, saccade, on: dict[str, bool]) -> np.ndarray:
    """One person's 44 channels with the breathing and the saccades added (where turned on)."""
    out = np.array(pose44, np.float64)
    names = contracts.channel_names()
    if on.get("breathing", True):
        for ch, amp in cfg()["breathing"]["amplitudeDeg"].items():
            out[names.index(ch)] += amp * breath
    if on.get("blinks", True):
        out[names.index("gaze.yaw")] += saccade[0]
        out[names.index("gaze.pitch")] += saccade[1]
    return out
