"""The app's sample conversation (public/samples) is the project's own output and reproducible."""

import json
from itertools import pairwise

import pytest
import soundfile as sf

from s2m import paths
from s2m.data import sample
from s2m.shared.labels import read_labels

pytestmark = pytest.mark.heavy  # left out of `npm run test:fast`

SAMPLES = paths.repo() / "public" / "samples"


def test_committed_sample_is_consistent():
    info = json.loads((SAMPLES / "sample.json").read_text())
    segs = read_labels(SAMPLES / "conversation.txt")
    assert {w for _, _, w in segs} == {0, 1, 2}
    assert all(b > a for a, b, _ in segs)
    assert all(s1[0] >= s0[1] for s0, s1 in pairwise(segs)), "turns overlap"
    assert segs[-1][1] <= info["seconds"]
    mix, sr = sf.read(SAMPLES / "conversation.ogg", dtype="float32")
    assert abs(len(mix) / sr - info["seconds"]) < 0.05
    for q in range(3):
        y, sr_q = sf.read(SAMPLES / f"P{q + 1}.ogg", dtype="float32")
        assert abs(len(y) / sr_q - info["seconds"]) < 0.05


def test_sample_regenerates_identically(tmp_path):
    assert sample.main(["--out", str(tmp_path)]) == 0
    assert (tmp_path / "conversation.txt").read_text() == (SAMPLES / "conversation.txt").read_text()
    assert json.loads((tmp_path / "sample.json").read_text()) == json.loads((SAMPLES / "sample.json").read_text())
