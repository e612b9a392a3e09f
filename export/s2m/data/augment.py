"""Augmentation for the synthetic corpus, so that recorded speech is not out of distribution: each voice's pitch and
tempo (per interlocutor), level differences between the interlocutors, and the room and channel of a session (room
reverberation per seat, background noise, a telephone codec). Everything is float64 numpy on a seeded generator,
the same bytes on every x86-64 machine under s2m.data.portable's pins.

The behaviour model sees each interlocutor's speech after pitch and tempo (what they said and when) but before the
room and the channel (what a microphone made of it): gestures follow the talker, not the room.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy.signal import fftconvolve, resample_poly

from s2m.shared.features import SR


# ---- voice: pitch and tempo (WSOLA) ---------------------------------------------------------------------------
def wsola(x: np.ndarray, speed: float, frame: int = 512, tolerance: int = 160) -> np.ndarray:
    """Time-scale x by `speed` (> 1 shorter) keeping its pitch: waveform-similarity overlap-add. Output frames of
    `frame` samples at half-frame hops; each is taken from within ±tolerance of its nominal input position where it
    best continues the previous frame (cross-correlation over the candidate's energy), then Hann-windowed and
    added."""
    x = np.asarray(x, np.float64)
    if abs(speed - 1.0) < 1e-9 or x.size < 2 * frame:
        return x.copy()
    hop = frame // 2
    n_out = int(round(x.size / speed))
    steps = max(1, -(-(n_out - frame) // hop) + 1)  # frames enough to cover every output sample
    pad = np.concatenate([np.zeros(tolerance), x, np.zeros(frame + tolerance + int(speed * hop * 2))])
    # The search in integers (16-bit steps): exact sums, the same choice on every CPU and BLAS kernel.
    q = np.round(pad * 32768.0).astype(np.int64)
    win = np.hanning(frame + 1)[:frame]  # periodic Hann: shifted copies at half-frame hops sum to 1
    out, wsum = np.zeros(steps * hop + frame), np.zeros(steps * hop + frame)
    prev = 0  # input position (in x) of the last frame taken
    for k in range(steps):
        nominal = int(round(k * hop * speed))
        if k == 0:
            pos = nominal
        else:
            natural = q[prev + hop + tolerance : prev + hop + tolerance + frame]
            region = q[nominal : nominal + frame + 2 * tolerance]  # candidates from -tolerance to +tolerance
            score = np.correlate(region, natural, "valid")
            energy = np.convolve(region * region, np.ones(frame, np.int64), "valid")
            pos = max(0, nominal - tolerance + int(np.argmax(score / np.sqrt(energy + 1.0))))
        out[k * hop : k * hop + frame] += win * pad[pos + tolerance : pos + tolerance + frame]
        wsum[k * hop : k * hop + frame] += win
        prev = pos
    # the windows sum to 1 except in the first and last half frame: divide there, so the ends are not faded
    out = np.where(wsum > 1e-3, out / np.maximum(wsum, 1e-3), out)
    return out[:n_out]


def voice_change(y: np.ndarray, semitones: float, tempo: float) -> np.ndarray:
    """Shift pitch (and with it the formants, as a different vocal tract would) by `semitones`, and speak `tempo`×
    faster: resample by 2^(semitones/12) (pitch and speed together), then WSOLA to the wanted length."""
    r = 2.0 ** (semitones / 12.0)
    up, down = 1000, int(round(1000 * r))
    z = resample_poly(np.asarray(y, np.float64), up, down, window=("kaiser", 5.0)) if up != down else y
    return wsola(z, tempo * up / down).astype(np.float32)


# ---- room: reverberation per seat, noise ----------------------------------------------------------------------
def room_response(rng: np.random.Generator, rt60: float, drr_db: float) -> np.ndarray:
    """A synthetic room impulse response: the direct sound, then exponentially decaying noise (−60 dB at rt60 s)
    after a short pre-delay, scaled so that the direct sound is drr_db above the reverberant energy."""
    n = int(rt60 * 1.1 * SR)
    t = np.arange(n) / SR
    tail = rng.standard_normal(n) * np.exp(-6.9078 * t / rt60)
    tail[: int(0.004 * SR)] = 0.0  # the first reflections arrive a few ms after the direct sound
    tail *= 10.0 ** (-drr_db / 20.0) / np.sqrt(np.sum(tail * tail))
    tail[0] = 1.0
    return tail


NOISE_LOW_HZ = 50.0  # below it a microphone's and a codec's high-pass leave nothing


def colored_noise(rng: np.random.Generator, n: int, slope_db_per_octave: float) -> np.ndarray:
    """Noise of unit RMS whose spectrum falls by slope dB per octave (−3 pink, −6 brown, 0 white) from
    NOISE_LOW_HZ up (nothing below it: a 1/f slope taken down to DC would put most of the power in an offset)."""
    spec = np.fft.rfft(rng.standard_normal(n))
    f = np.fft.rfftfreq(n, 1.0 / SR)
    band = f >= NOISE_LOW_HZ
    spec[~band] = 0.0
    spec[band] *= (f[band] / 1000.0) ** (slope_db_per_octave / (20.0 * np.log10(2.0)))
    y = np.fft.irfft(spec, n)
    return y / (np.sqrt(np.mean(y * y)) + 1e-12)


def active_rms(x: np.ndarray) -> float:
    """RMS over the 20 ms blocks within 30 dB of the loudest (the speech, not the pauses)."""
    b = x[: x.size // 320 * 320].reshape(-1, 320)
    e = np.mean(b * b, axis=1)
    if e.size == 0 or e.max() <= 0:
        return 0.0
    return float(np.sqrt(np.mean(e[e > e.max() * 1e-3])))


# ---- channel: G.711 µ-law at 8 kHz (Sun g711.c convention, as CPython audioop implements it) ----------------
_SEG = np.array([int(v).bit_length() for v in range(128)], np.int64)  # segment of a 14-bit magnitude + 33, by >> 6


def mulaw_encode(pcm16: np.ndarray) -> np.ndarray:
    """16-bit linear → 8-bit µ-law codes (G.711's eight segments of 16 steps) on the top 14 bits of the sample,
    negatives rounded towards −∞ as Sun's g711.c does (ITU-T G.191's reference takes the one's complement there and
    differs on some negative inputs)."""
    x = np.asarray(pcm16, np.int64) >> 2
    mask = np.where(x < 0, 0x7F, 0xFF)
    mag = np.minimum(np.abs(x), 8158) + 33  # the reference clips at 8159, whose code 8158 gives too
    seg = _SEG[mag >> 6]
    return ((seg << 4) | ((mag >> (seg + 1)) & 0x0F)) ^ mask


def mulaw_decode(codes: np.ndarray) -> np.ndarray:
    """8-bit µ-law codes → 16-bit linear (the middle of each step)."""
    c = ~np.asarray(codes, np.int64) & 0xFF
    seg, mant = (c >> 4) & 0x07, c & 0x0F
    mag = (((mant << 3) + 0x84) << seg) - 0x84
    return np.where(c & 0x80, -mag, mag)


def telephone(x: np.ndarray) -> np.ndarray:
    """The channel of a phone call: down to 8 kHz, G.711 µ-law, back up to 16 kHz (nothing above 4 kHz)."""
    y8 = resample_poly(np.asarray(x, np.float64), 1, 2, window=("kaiser", 5.0))
    pcm = np.clip(np.round(y8 * 32768.0), -32768, 32767)
    back = mulaw_decode(mulaw_encode(pcm)).astype(np.float64) / 32768.0
    return resample_poly(back, 2, 1, window=("kaiser", 5.0))[: x.size]


# ---- a session's draw -----------------------------------------------------------------------------------------
@dataclass
class Room:
    rt60: float | None  # None: no reverberation (a close microphone)
    drr_db: float
    noise_slope: float | None  # None: no background noise
    snr_db: float
    telephone: bool

    def as_dict(self) -> dict:
        return {k: (round(v, 3) if isinstance(v, float) else v) for k, v in asdict(self).items()}


def draw_room(rng: np.random.Generator, index: int) -> Room:
    """The room and channel of session `index`, by a fixed pattern crossed with the casts (s2m.data.voices.CASTS by
    index % 3): of the default ten sessions, five are reverberant (the even ones), six noisy (0, 1, 4, 5, 8, 9) and
    two telephone lines (4, 9); 3 and 7 are dry and quiet. The amounts are drawn."""
    reverb, noisy, phone = index % 2 == 0, (index // 2) % 2 == 0, index % 5 == 4
    rt60, drr = float(rng.uniform(0.2, 0.7)), float(rng.uniform(0.0, 10.0))
    slope, snr = float(rng.choice([0.0, -3.0, -6.0])), float(rng.uniform(10.0, 35.0))
    return Room(rt60 if reverb else None, drr, slope if noisy else None, snr, phone)


def apply_room(tracks: list[np.ndarray], room: Room, rng: np.random.Generator) -> np.ndarray:
    """Per-seat reverberation, summed, with background noise at snr_db below the speech and the channel: the mix a
    microphone in that room would record (before the level contract's normalisation)."""
    n = max(t.size for t in tracks)
    mix = np.zeros(n)
    for t in tracks:
        y = np.asarray(t, np.float64)
        if room.rt60 is not None:
            y = fftconvolve(y, room_response(rng, room.rt60, room.drr_db))[: y.size]
        mix[: y.size] += y
    if room.noise_slope is not None:
        mix += colored_noise(rng, n, room.noise_slope) * active_rms(mix) * 10.0 ** (-room.snr_db / 20.0)
    if room.telephone:
        mix = telephone(mix)
    return mix.astype(np.float32)
