"""Audio loading for the Python side: any rate and channel count → mono 16 kHz.

Mono is the mean of the channels (the contract). Resampling is polyphase
(scipy.signal.resample_poly, Kaiser window β = 5.0, the rate ratio reduced by
gcd), the documented counterpart of the browser's OfflineAudioContext.
"""

from __future__ import annotations

from math import gcd
from pathlib import Path

import numpy as np
import soundfile as sf
from scipy.signal import resample_poly

from s2m.shared.features import SR, AudioError


def to_mono(x: np.ndarray) -> np.ndarray:
    x = np.asarray(x, np.float64)
    return x if x.ndim == 1 else x.mean(axis=1)


def resample(x: np.ndarray, sr_from: int, sr_to: int = SR) -> np.ndarray:
    if sr_from <= 0:
        raise AudioError(f"invalid sample rate {sr_from}")
    if sr_from == sr_to:
        return np.asarray(x, np.float32)
    g = gcd(int(sr_from), int(sr_to))
    y = resample_poly(np.asarray(x, np.float64), sr_to // g, sr_from // g, window=("kaiser", 5.0))
    return y.astype(np.float32)


def load(path: str | Path) -> np.ndarray:
    """An audio file → mono float32 samples at 16 kHz. Raises AudioError naming the file."""
    path = Path(path)
    try:
        x, sr = sf.read(str(path), dtype="float64", always_2d=False)
    except Exception as e:  # soundfile raises several types
        raise AudioError(f"{path}: cannot read audio ({e}); use WAV, FLAC or OGG") from e
    if np.asarray(x).size == 0:
        raise AudioError(f"{path}: the file has no samples")
    return resample(to_mono(x), sr)


def below_clipping(x: np.ndarray) -> np.ndarray:
    """x as float32, divided by its peak if that is over 1 (keeps the waveform's shape, where clipping would not)."""
    x = np.asarray(x, np.float32)
    peak = float(np.abs(x).max()) if x.size else 0.0
    return x / np.float32(peak) if peak > 1 else x


def mix_tracks(tracks: list[np.ndarray]) -> np.ndarray:
    """Sum of per-person tracks (zero-padded to the longest), scaled down only if it would clip (peak > 1).

    The rule of src/audio/wav.ts mixTracks, in the same float32 arithmetic (tests/vectors/mix.json): scaling keeps
    the waveform's shape, where clipping at ±1 would distort the loud passages the features are computed from."""
    n = max((t.size for t in tracks), default=0)
    out = np.zeros(n, np.float32)
    for t in tracks:
        out[: t.size] += np.asarray(t, np.float32)
    return below_clipping(out)
