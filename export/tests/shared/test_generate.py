"""The Python reference pipeline (s2m.shared.generate) reproduces the committed pipeline vector."""

import json

import numpy as np
import soundfile as sf

from s2m import paths
from s2m.shared import contracts, features, marking


def test_python_reference_reproduces_the_committed_pipeline_case():
    from s2m.shared.generate import generate
    from s2m.shared.labels import read_labels

    d = paths.vectors() / "pipeline"
    case = json.loads((d / "case.json").read_text())
    x, _ = sf.read(d / "audio.wav", dtype="float32")
    segs = read_labels(d / "labels.txt")
    assert [list(s) for s in segs] == [[round(a, 6), round(b, 6), w] for a, b, w in case["segments"]]
    got = generate(
        x, marking.rasterize(segs, features.frame_count(x.size)), paths.repo() / "public/models" / case["model"]
    )
    want = np.fromfile(d / "expected.f32", dtype="<f4").reshape(got.shape)
    assert np.abs(got - want).max() < contracts.tolerance("pipeline")["pythonDegAbsolute"]
