import json
from pathlib import Path

import numpy as np
import pytest
import soundfile as sf

from s2m import audio, contracts, features, marking
from s2m.vectors import contracts_vector

VEC = Path(__file__).resolve().parents[2] / "tests" / "vectors"


def test_committed_vectors_reproduce():
    index = json.loads((VEC / "features" / "index.json").read_text())
    assert len(index) >= 10
    for name in index:
        x, sr = sf.read(VEC / "features" / f"{name}.wav", dtype="float32")
        assert sr == features.SR
        want = np.fromfile(VEC / "features" / f"{name}.f32", dtype="<f4").reshape(-1, 33)
        got = features.extract(x)
        assert got.shape == want.shape, name
        assert np.abs(got[:, 1:] - want[:, 1:]).max() <= 1e-4, name
        assert np.array_equal(got[:, 0] > 0, want[:, 0] > 0), name


def _close(a, b, path="") -> list[str]:
    """Where two JSON trees differ: structure and non-numbers exactly, numbers within 1e-9 relative + 1e-12.
    Floats computed through LAPACK (scipy's savgol_filter) differ in the last bits between CPU families (an Intel
    Xeon and an AMD EPYC: 4e-15 to 1.7e-13), so an exact comparison fails on one of them."""
    if isinstance(a, bool) or isinstance(b, bool) or not (isinstance(a, (int, float)) and isinstance(b, (int, float))):
        if isinstance(a, dict) and isinstance(b, dict):
            if a.keys() != b.keys():
                return [f"{path}: keys {sorted(a)} vs {sorted(b)}"]
            return [d for k in a for d in _close(a[k], b[k], f"{path}.{k}")]
        if isinstance(a, list) and isinstance(b, list):
            if len(a) != len(b):
                return [f"{path}: {len(a)} vs {len(b)} items"]
            return [d for i, (x, y) in enumerate(zip(a, b, strict=True)) for d in _close(x, y, f"{path}[{i}]")]
        return [] if a == b else [f"{path}: {a!r} vs {b!r}"]
    return [] if abs(a - b) <= 1e-12 + 1e-9 * abs(b) else [f"{path}: {a!r} vs {b!r}"]


def test_contract_vector_is_current():
    committed = json.loads((VEC / "contracts.json").read_text())
    diffs = _close(committed, json.loads(json.dumps(contracts_vector())))
    assert not diffs, "run python -m s2m.vectors: " + "; ".join(diffs[:5])


def test_vector_comparison_tolerates_last_bits_only():
    assert not _close({"x": [1.0, 2.0]}, {"x": [1.0 + 1e-13, 2.0]})
    assert _close({"x": [1.0]}, {"x": [1.001]}) and _close({"x": 1}, {"y": 1}) and _close(["a"], ["b"])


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


def test_marking_raster():
    m = marking.rasterize([(0.0, 1.0, 0), (1.0, 1.5, 2)], 60)
    assert m[:30, 0].all() and not m[30:, 0].any()
    assert m[30:45, 2].all() and not m[45:, 2].any()
    assert marking.segments_from_frames(m) == [(0.0, 1.0, 0), (1.0, 1.5, 2)]


def test_layout():
    names = contracts.channel_names()
    assert len(names) == 44 and names[:2] == ["gaze.yaw", "gaze.pitch"] and names[26] == "leftUpperArm.x"
    assert contracts.MOTION_DIM == 132


def test_python_reference_reproduces_the_committed_pipeline_case():
    from s2m import export
    from s2m.generate import generate
    from s2m.labels import read_labels

    d = VEC / "pipeline"
    case = json.loads((d / "case.json").read_text())
    x, _ = sf.read(d / "audio.wav", dtype="float32")
    segs = read_labels(d / "labels.txt")
    assert [list(s) for s in segs] == [[round(a, 6), round(b, 6), w] for a, b, w in case["segments"]]
    got = generate(
        x, marking.rasterize(segs, features.frame_count(x.size)), export.REPO / "public/models" / case["model"]
    )
    want = np.fromfile(d / "expected.f32", dtype="<f4").reshape(got.shape)
    assert np.abs(got - want).max() < 1e-3
