"""The speech features (s2m.shared.features) against the committed vectors and on every kind of input."""

import json

import numpy as np
import pytest
import soundfile as sf

from s2m import paths
from s2m.shared import audio, contracts, features
from s2m.tools.vector_files import differences
from s2m.tools.vectors import freshness

VEC = paths.vectors()


@pytest.mark.train_extra  # the vectors include eSpeak NG utterances
def test_committed_vectors_reproduce():
    """Every committed vector file is what the code computes, within contracts/tolerances.json."""
    assert len(json.loads((VEC / "features" / "index.json").read_text())) >= 10
    diffs = freshness()
    assert not any(diffs.values()), "run npm run vectors: " + "; ".join(d for v in diffs.values() for d in v[:5])


def test_vector_comparison_tolerates_last_bits_only():
    t = contracts.tolerance("contracts")
    close = lambda a, b: differences(a, b, t["relative"], t["absolute"])  # noqa: E731
    assert not close({"x": [1.0, 2.0]}, {"x": [1.0 + 1e-13, 2.0]})
    assert close({"x": [1.0]}, {"x": [1.001]}) and close({"x": 1}, {"y": 1}) and close(["a"], ["b"])
    assert close([None], [0.0]) and not close([None, True], [None, True])


def test_f0_of_tones():
    t = np.arange(features.SR) / features.SR
    for f in (80, 150, 220, 440):
        f0 = features.extract(0.5 * np.sin(2 * np.pi * f * t))[:, 0]
        assert np.all(np.abs(f0[2:-2] - f) < 1.0), f


def test_mfcc_matches_meyda_definition_by_hand():
    """One frame computed step by step in float64 agrees with the float32-faithful path within 1e-3."""
    rng = np.random.default_rng(0)
    x = rng.standard_normal(512).astype(np.float32) * 0.1
    n = 512
    w = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(n) / (n - 1))
    p = np.abs(np.fft.fft(x * w))[: n // 2] ** 2
    fb = features.mel_filterbank(40, features.SR, 512)
    e = np.log(fb @ p + 1)
    k, j = np.arange(40)[:, None], np.arange(40)[None, :]
    ref = 2 * (np.cos(np.pi / 40 * (j + 0.5) * k) @ e)[:32]
    got = features.mfcc_frames(x[None, :])[0]
    assert np.abs(got - ref).max() < 1e-3


@pytest.mark.parametrize("bad", [np.array([np.nan, 0.1]), np.array([0.0, np.inf])])
def test_nan_inf_rejected(bad):
    with pytest.raises(features.AudioError, match="NaN or infinite"):
        features.extract(np.concatenate([np.zeros(1000), bad]))


def test_empty_rejected_and_one_sample_defined():
    with pytest.raises(features.AudioError, match="empty"):
        features.extract(np.zeros(0))
    f = features.extract(np.array([0.5]))
    assert f.shape == (1, 33) and np.all(np.isfinite(f))


def test_all_zero_clipping_and_dc_are_defined():
    z = features.extract(np.zeros(features.SR))
    assert np.all(z[:, 0] == 0) and np.all(np.isfinite(z))
    t = np.arange(features.SR) / features.SR
    tone = 0.5 * np.sin(2 * np.pi * 150 * t)
    clipped = features.extract(np.clip(tone * 10, -1, 1))
    assert np.all(np.abs(clipped[2:-2, 0] - 150) < 1.0)  # clipping keeps the period
    dc = features.extract(np.full(features.SR, 0.4))
    assert np.all(dc[:, 0] == 0)  # a constant is not voiced


@pytest.mark.parametrize("sr,channels", [(8000, 1), (96000, 1), (44100, 2), (48000, 6)])
def test_any_rate_and_channel_count(tmp_path, sr, channels):
    t = np.arange(int(sr * 1.0)) / sr
    x = np.stack([0.3 * np.sin(2 * np.pi * 200 * t)] * channels, axis=1)
    p = tmp_path / "a.wav"
    sf.write(p, x, sr)
    y = audio.load(p)
    assert abs(y.size - features.SR) <= 1
    f0 = features.extract(y)[:, 0]
    assert np.all(np.abs(f0[2:-2] - 200) < 1.0)


def test_unreadable_audio_names_the_file(tmp_path):
    p = tmp_path / "notes.wav"
    p.write_text("not audio")
    with pytest.raises(features.AudioError, match="notes.wav"):
        audio.load(p)
