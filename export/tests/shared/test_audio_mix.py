"""s2m.shared.audio.mix_tracks against tests/vectors/mix.json (tests/unit/mix-vector.test.ts runs the same cases on
mixTracks)."""

import json

import numpy as np
import pytest

from s2m import paths
from s2m.shared.audio import mix_tracks
from s2m.shared.contracts import SR

VECTOR = json.loads((paths.vectors() / "mix.json").read_text())


@pytest.mark.parametrize("case", VECTOR["cases"], ids=[c["name"] for c in VECTOR["cases"]])
def test_mix_vector(case):
    got = mix_tracks([np.array(t, np.float32) for t in case["tracks"]])
    assert got.dtype == np.float32
    assert got.tolist() == case["mix"]  # bit for bit


def test_importer_mixes_per_person_tracks_like_the_app(tmp_path):
    """Loud overlapping tracks are scaled, not clipped: the mix keeps its shape (the importer used to clip)."""
    t = np.arange(SR) / SR
    a = (0.8 * np.sin(2 * np.pi * 220 * t)).astype(np.float32)
    m = mix_tracks([a, a, np.zeros(8000, np.float32)])
    assert np.abs(m).max() == pytest.approx(1.0)
    assert np.allclose(m, a / np.abs(a).max(), atol=1e-6)
