"""python -m s2m.eval.evaluate on exported models: reproducible numbers, and bad input refused with the fix named."""

import json
import shutil

import pytest

from s2m.eval.evaluate import main as evaluate
from s2m.model import export
from s2m.train.paper import TrainConfig, train

pytestmark = pytest.mark.heavy  # left out of `npm run test:fast`


@pytest.fixture(scope="module")
def model(quick_corpus, tmp_path_factory):
    """A tiny model trained a few steps on the quick corpus, exported with its evaluation in the metadata."""
    d = tmp_path_factory.mktemp("model")
    train(
        TrainConfig(
            preset="tiny",
            data=str(quick_corpus / "samples"),
            out=str(d / "run"),
            batch=16,
            max_steps=4,
            threads=1,
            val_every=2,
            log_every=1,
        )
    )
    args = ["--data", str(quick_corpus / "samples"), "--sessions", str(quick_corpus / "sessions")]

    def export_model(*extra: str) -> int:
        return export.main(
            ["--checkpoint", str(d / "run/best.pt"), "--out", str(d), "--name", "m", *extra]
            + ["--data", str(quick_corpus / "samples")]
        )

    assert export_model() == 0
    assert evaluate(["--model", str(d / "m.onnx"), "--out", str(d / "ev"), *args]) == 0
    assert export_model("--metrics", str(d / "ev/metrics.json")) == 0
    return d / "m.onnx", args


def test_shipped_numbers_reproduce_from_the_onnx_model_alone(model, tmp_path):
    onnx, args = model
    md = json.loads(onnx.with_suffix(".json").read_text())
    assert md["metrics"]["test"]["l2"] > 0 and "groundTruth" in md["metrics"]
    assert md["training"]["samples"]["digest"]
    assert evaluate(["--model", str(onnx), "--out", str(tmp_path), "--check", *args]) == 0


def test_check_fails_when_the_numbers_differ(model, quick_corpus, tmp_path, capsys):
    onnx, args = model
    md = json.loads(onnx.with_suffix(".json").read_text())
    md["metrics"]["test"]["l2"] *= 1.2  # as if the corpus (or the model) were another
    md["training"]["samples"]["digest"] = "0" * 64
    other = tmp_path / "m"
    shutil.copy(onnx, other.with_suffix(".onnx"))
    other.with_suffix(".json").write_text(json.dumps(md))
    assert evaluate(["--model", str(other.with_suffix(".onnx")), "--out", str(tmp_path / "ev"), "--check", *args]) == 1
    cap = capsys.readouterr()
    assert "is not the one" in cap.err and "check FAILED" in cap.out and "l2:" in cap.out


def test_bad_inputs_name_the_fix(model, quick_corpus, tmp_path, capsys):
    onnx, args = model
    assert evaluate(["--model", str(onnx), "--data", str(tmp_path / "nothing"), "--out", str(tmp_path / "o")]) == 2
    assert "python -m s2m.data.synth && python -m s2m.data.build" in capsys.readouterr().err
    md = json.loads(onnx.with_suffix(".json").read_text())
    bad = tmp_path / "bad"
    shutil.copy(onnx, bad.with_suffix(".onnx"))
    bad.with_suffix(".json").write_text(
        json.dumps({**md, "layout": {**md["layout"], "channels": md["layout"]["channels"][::-1]}})
    )
    assert evaluate(["--model", str(bad.with_suffix(".onnx")), "--out", str(tmp_path / "o"), *args]) == 2
    assert "motion layout differs" in capsys.readouterr().err
    bad.with_suffix(".json").write_text(json.dumps({**md, "features": {**md["features"], "melBands": 26}}))
    assert evaluate(["--model", str(bad.with_suffix(".onnx")), "--out", str(tmp_path / "o"), *args]) == 2
    assert "feature configuration differs from the corpus's in ['melBands']" in capsys.readouterr().err
    assert evaluate(["--model", str(tmp_path / "missing.onnx"), "--out", str(tmp_path / "o"), *args]) == 2
    assert "must both exist" in capsys.readouterr().err
    data = tmp_path / "samples"
    shutil.copytree(quick_corpus / "samples", data)
    st = json.loads((data / "stats.json").read_text())
    st["blocks"]["test"] = []
    (data / "stats.json").write_text(json.dumps(st))
    assert evaluate(["--model", str(onnx), "--data", str(data), "--out", str(tmp_path / "o")]) == 2
    assert "the test split is empty" in capsys.readouterr().err


def test_generation_follows_the_models_own_windowing():
    """An exported model's `io` (its hop) is what the evaluation generates with, as the app does."""
    from types import SimpleNamespace

    import numpy as np

    from s2m.eval.selection import NORM_MD, generate_blocks
    from s2m.shared.generate import run_windows

    rng = np.random.default_rng(0)
    speech = rng.standard_normal((400, 33)).astype(np.float32)
    block = SimpleNamespace(speech=speech, marking=np.zeros((400, 3), np.float32))

    def gen(s, m):  # each window's motion a function of its own speech: the windowing shows in the output
        return np.broadcast_to(s.mean(axis=(1, 2))[:, None, None] + 0.5, (s.shape[0], 120, 132)).astype(np.float32)

    io = {"windowFrames": 120, "inferenceHop": 100}
    post = {**NORM_MD["post"], "join": "crossfade", "overlap": 20}
    got = generate_blocks(gen, [block], post, io=io)[0]
    assert np.array_equal(got, run_windows(gen, speech, block.marking, {**NORM_MD, "post": post, "io": io}))
    contract = generate_blocks(gen, [block], {**post, "overlap": 30})[0]
    assert not np.array_equal(got, contract)
