"""The corpus's cast: which voices a session's three interlocutors speak with, and speaking with them.

Voices come from four engines (eSpeak NG's formant voices, Flite, Festival's diphone and HTS voices, Piper's neural
voice); a session is all male, all female or mixed. On top of its engine, every interlocutor gets their own pitch
shift and tempo (s2m.data.augment.voice_change) and level, so the same engine voice is a different person in each
session. eSpeak's voices keep their own pitch and rate controls as before.
"""

from __future__ import annotations

import numpy as np

from s2m.data import augment, engines
from s2m.shared.audio import below_clipping, resample
from s2m.shared.features import SR

# eSpeak NG's voices and each one's base pitch (also the espeak recipe's, s2m.data.synth)
ESPEAK_MALE = [("en-us+m1", 38), ("en-us+m3", 48), ("en+m4", 42), ("en-us+m7", 34), ("en+m2", 52)]
ESPEAK_FEMALE = [("en-us+f1", 62), ("en-us+f3", 70), ("en+f2", 66), ("en-us+f4", 76), ("en+f5", 58)]
ESPEAK_PITCH = dict(ESPEAK_MALE + ESPEAK_FEMALE)

# (engine, voice, gender, weight). The weights make the engines besides eSpeak about two thirds of the voices picked.
CATALOGUE = [
    *[("espeak", v, "male", 1.0) for v, _ in ESPEAK_MALE],
    *[("espeak", v, "female", 1.0) for v, _ in ESPEAK_FEMALE],
    *[("flite", v, "male", 1.5) for v in ("kal16", "awb", "rms")],
    ("flite", "slt", "female", 3.0),
    *[("festival", v, "male", 1.5) for v in ("kal_diphone", "ked_diphone")],
    ("festival", "cmu_us_slt_arctic_hts", "female", 4.0),
    ("piper", "en_US-joe-medium", "male", 3.0),
]
CASTS = ("male", "female", "mixed")


def _genders(rng: np.random.Generator, cast: str) -> list[str]:
    if cast == "mixed":
        one = "female" if rng.random() < 0.5 else "male"
        other = "male" if one == "female" else "female"
        seats = [other] * 3
        seats[int(rng.integers(3))] = one
        return seats
    if cast not in CASTS:
        raise ValueError(f"cast must be one of {', '.join(CASTS)}, not {cast!r}")
    return [cast] * 3


def pick(rng: np.random.Generator, cast: str) -> list[dict]:
    """Three distinct voices for a session of this cast, each with its speaker's own pitch, tempo and level."""
    out, used = [], set()
    for g in _genders(rng, cast):
        pool = [i for i, c in enumerate(CATALOGUE) if c[2] == g and i not in used]
        w = np.array([CATALOGUE[i][3] for i in pool])
        i = pool[int(rng.choice(len(pool), p=w / w.sum()))]
        used.add(i)
        engine, name, gender, _ = CATALOGUE[i]
        spec = {
            "engine": engine,
            "voice": name,
            "gender": gender,
            "semitones": round(float(rng.uniform(-2.0, 2.0)), 2),
            "tempo": round(float(rng.uniform(0.9, 1.12)), 3),
            "gain_db": round(float(rng.uniform(-9.0, 3.0)), 1),
        }
        if engine == "espeak":
            spec.update(
                pitch=int(ESPEAK_PITCH[name] + rng.integers(-4, 5)),
                rate=int(rng.integers(150, 186)),
                range=int(rng.integers(40, 75)),
                semitones=0.0,  # eSpeak sets its own pitch and rate
                tempo=1.0,
            )
        out.append(spec)
    return out


class Speakers:
    """Speaks a session's lines with its cast; a Piper helper lives as long as the session needs it."""

    def __init__(self, cast: list[dict], seed: int):
        self.cast = cast
        self._piper = engines.Piper(seed) if any(v.get("engine") == "piper" for v in cast) else None

    def say(self, who: int, text: str) -> np.ndarray:
        """One sentence by interlocutor `who`: 16 kHz float32, trimmed to its first and last audible sample."""
        from s2m.data import tts

        v = self.cast[who]
        e = v.get("engine", "espeak")
        if e == "espeak":
            y, sr = tts.synthesize_isolated(text, v["voice"], v["rate"], v["pitch"], v["range"])
        elif e == "flite":
            y, sr = engines.flite(text, v["voice"])
        elif e == "festival":
            y, sr = engines.festival(text, v["voice"])
        elif e == "piper":
            y, sr = self._piper.speak(text)
        else:
            raise ValueError(f"unknown speech engine {e!r}")
        y = resample(y, sr, SR)
        if v.get("semitones", 0.0) or v.get("tempo", 1.0) != 1.0:
            y = below_clipping(augment.voice_change(y, v["semitones"], v["tempo"]))  # resampling can overshoot
        nz = np.nonzero(np.abs(y) > 1e-4)[0]
        return (y[nz[0] : nz[-1] + 1] if nz.size else y).astype(np.float32)

    def close(self) -> None:
        if self._piper is not None:
            self._piper.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
