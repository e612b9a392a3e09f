"""Speech features: F0 + 32 MFCC per frame at 30 fps (the training pipeline's only feature code).

The numpy twin of src/features/. Definitions (contracts/features.json):

* Input is mono (mean of channels) at 16 kHz. Frame k is centred at sample
  c_k = floor((2·k·sr + 30) / 60); a recording of n samples has floor(n·30/sr)+1
  frames; samples outside the signal are zeros.
* MFCC 0–31 exactly as meyda 5.6.3 computes them on the 512 samples
  [c_k − 256, c_k + 256): symmetric Hann window (float32), FFT, magnitudes of
  the first 256 bins (float32), power = magnitude² (float32), 40 triangular
  mel filters (mel = 1125·ln(1 + f/700), 0 … sr/2, band edges
  floor((N+1)·f/sr), peaks 1, edge frequencies in float32), band sums
  accumulated sequentially in float32, ln(sum + 1) stored in float32, DCT-II
  with factor 2 (no normalisation), first 32 coefficients.
* F0 by YIN on the 1024 samples [c_k − 512, c_k + 512): difference function
  over an integration window of 512 samples, cumulative mean normalisation,
  the first lag in [sr/fmax, sr/fmin] below the threshold, then descend to the
  local minimum, parabolic interpolation; 0 (unvoiced) when no lag passes the
  threshold or the window's RMS is below the gate.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from s2m.shared import contracts

CFG = contracts.load("features")
SR: int = CFG["sampleRate"]
FPS: int = CFG["fps"]
DIM: int = len(CFG["names"])


class AudioError(ValueError):
    """Audio that cannot be turned into features, with what to do about it."""


# ---------------------------------------------------------------- framing


def frame_count(n_samples: int, sr: int = SR) -> int:
    return (n_samples * FPS) // sr + 1


def frame_centres(n_frames: int, sr: int = SR) -> np.ndarray:
    k = np.arange(n_frames, dtype=np.int64)
    return (2 * k * sr + FPS) // (2 * FPS)


def _frames(x: np.ndarray, centres: np.ndarray, size: int) -> np.ndarray:
    """[F, size] windows [c − size/2, c + size/2) with zeros outside x."""
    half = size // 2
    pad = np.concatenate([np.zeros(half, x.dtype), x, np.zeros(half, x.dtype)])
    idx = centres[:, None] + np.arange(size)[None, :]  # shifted by +half for the padding
    return pad[idx]


# ---------------------------------------------------------------- MFCC (meyda 5.6.3)


@lru_cache(maxsize=4)
def mel_filterbank(n_filters: int, sr: int, n: int) -> np.ndarray:
    """[n_filters, n/2] filter weights, as meyda's createMelFilterBank (float32 edges)."""
    lo, hi = 1125.0 * math.log(1.0), 1125.0 * math.log(1.0 + (sr / 2) / 700.0)
    step = (hi - lo) / (n_filters + 1)
    mel = np.array([i * step for i in range(n_filters + 2)], dtype=np.float64).astype(np.float32)
    freq = (700.0 * (np.exp(mel.astype(np.float64) / 1125.0) - 1.0)).astype(np.float32)
    bins = np.floor((n + 1) * freq.astype(np.float64) / sr).astype(np.int64)
    fb = np.zeros((n_filters, n // 2 + 1), dtype=np.float64)
    for j in range(n_filters):
        a, b, c = bins[j], bins[j + 1], bins[j + 2]
        for i in range(a, b):
            fb[j, i] = (i - a) / (b - a)
        for i in range(b, c):
            fb[j, i] = (c - i) / (c - b)
    return fb[:, : n // 2]


@lru_cache(maxsize=4)
def _hann32(n: int) -> np.ndarray:
    i = np.arange(n, dtype=np.float64)
    return (0.5 - 0.5 * np.cos(2 * np.pi * i / (n - 1))).astype(np.float32)


@lru_cache(maxsize=4)
def _dct_matrix(n: int) -> np.ndarray:
    k = np.arange(n)[:, None]
    j = np.arange(n)[None, :]
    return np.cos(np.pi / n * (j + 0.5) * k)


def mfcc_frames(frames: np.ndarray) -> np.ndarray:
    """[F, N] float32 windows → [F, n_mfcc] float64 MFCC, as meyda.extract('mfcc')."""
    c = CFG["mfcc"]
    n, bands, n_mfcc = c["bufferSize"], max(c["melBands"], c["numberOfMFCCCoefficients"]), c["numberOfMFCCCoefficients"]
    windowed = frames.astype(np.float32).astype(np.float64) * _hann32(n).astype(np.float64)
    spec = np.fft.fft(windowed, axis=1)[:, : n // 2]
    amp = np.abs(spec).astype(np.float32)
    power = (amp.astype(np.float64) ** 2).astype(np.float32)  # [F, N/2]
    fb = mel_filterbank(bands, SR, n)  # [bands, N/2]
    filtered = (fb[None, :, :] * power.astype(np.float64)[:, None, :]).astype(np.float32)  # [F, bands, N/2]
    sums = np.cumsum(filtered, axis=2, dtype=np.float32)[:, :, -1]  # sequential float32 sum
    logged = np.log(sums.astype(np.float64) + 1.0).astype(np.float32).astype(np.float64)
    # meyda's dct: scale 2 · Σ_n x_n cos(π/N (n + ½) k), summed left to right in float64
    return 2.0 * (logged @ _dct_matrix(bands).T)[:, :n_mfcc]


# ---------------------------------------------------------------- F0 (YIN)


def _yin_lags() -> tuple[int, int]:
    c = CFG["f0"]
    w = c["bufferSize"] // 2
    return max(2, int(math.floor(SR / c["fmaxHz"]))), min(w - 2, int(math.ceil(SR / c["fminHz"])))


def yin_difference(frames: np.ndarray) -> np.ndarray:
    """[F, N] float64 windows → [F, τmax+1] YIN difference d(τ) for τ = 1 … τmax+1.

    d(τ) = Σ_{j<W} (x_j − x_{j+τ})², W = N/2, summed directly (as the TypeScript
    twin) so that a constant signal gives exactly 0 on both sides.
    """
    n = frames.shape[1]
    w = n // 2
    _, tau_max = _yin_lags()
    a = frames[:, :w]
    d = np.empty((frames.shape[0], tau_max + 1))
    for t in range(1, tau_max + 2):
        diff = a - frames[:, t : t + w]
        d[:, t - 1] = np.einsum("ij,ij->i", diff, diff)
    return d


def yin_pick(d: np.ndarray) -> float:
    """F0 from one frame's difference function d(τ), τ = 1 … τmax+1; 0 if unvoiced."""
    c = CFG["f0"]
    tau_min, tau_max = _yin_lags()
    taus = np.arange(1, d.shape[0] + 1)
    cm = np.cumsum(d)
    dn = np.where(cm > 0, d * taus / np.where(cm > 0, cm, 1.0), 1.0)  # d'(τ) = dn[τ − 1]
    below = np.nonzero(dn[tau_min - 1 : tau_max] < c["threshold"])[0]
    if below.size == 0:
        return 0.0
    tau = tau_min + int(below[0])
    while tau + 1 <= tau_max and dn[tau] < dn[tau - 1]:
        tau += 1
    y0, y1, y2 = dn[tau - 2], dn[tau - 1], dn[tau]
    den = y0 - 2.0 * y1 + y2
    shift = 0.5 * (y0 - y2) / den if den > 0 else 0.0
    return SR / (tau + max(-0.5, min(0.5, shift)))


def f0_frames(frames: np.ndarray) -> np.ndarray:
    """[F, 1024] windows → [F] F0 in Hz (0 = unvoiced)."""
    x = frames.astype(np.float32).astype(np.float64)
    rms = np.sqrt(np.mean(x * x, axis=1))
    out = np.zeros(x.shape[0])
    voiced = np.nonzero(rms >= CFG["f0"]["rmsGate"])[0]
    for lo in range(0, voiced.size, 2048):  # bounded memory on long recordings
        idx = voiced[lo : lo + 2048]
        d = yin_difference(x[idx])
        out[idx] = [yin_pick(row) for row in d]
    return out


# ---------------------------------------------------------------- whole signal


def check_signal(x: np.ndarray) -> np.ndarray:
    x = np.asarray(x)
    if x.ndim != 1:
        raise AudioError(f"expected mono samples (1-D), got shape {x.shape}; mix down with to_mono() first")
    if x.size == 0:
        raise AudioError("the audio is empty (0 samples); record or choose a file with sound in it")
    if not np.all(np.isfinite(x)):
        bad = int(np.count_nonzero(~np.isfinite(x)))
        raise AudioError(f"the audio has {bad} NaN or infinite samples; re-export it from your editor")
    return x.astype(np.float32)


def extract(x: np.ndarray) -> np.ndarray:
    """[n] float samples at 16 kHz → [frames, 33] float32 features (F0, MFCC 0–31)."""
    x = check_signal(x)
    f = frame_count(x.shape[0])
    centres = frame_centres(f)
    out = np.empty((f, DIM), dtype=np.float32)
    # in blocks of frames: the MFCC's [frames × bands × N/2] intermediate is ~80 KB per frame, 0.5 GB for 214 s
    # whole (which made a 214 s file take 14 s, most of it page faults); per frame the numbers are the same
    for k in range(0, f, EXTRACT_BLOCK):
        c = centres[k : k + EXTRACT_BLOCK]
        out[k : k + c.size, 0] = f0_frames(_frames(x, c, CFG["f0"]["bufferSize"]))
        out[k : k + c.size, 1:] = mfcc_frames(_frames(x, c, CFG["mfcc"]["bufferSize"]))
    return out


EXTRACT_BLOCK = 512  # frames per block in extract()


def normalize(feats: np.ndarray, mean, std) -> np.ndarray:
    return ((feats - np.asarray(mean, np.float32)) / np.asarray(std, np.float32)).astype(np.float32)
