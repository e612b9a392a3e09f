"""The benchmark tools run the bundled generator with every input it takes (its take's noise included): the native
timing (s2m.tools.bench) and the int8 quantization with its accuracy check (s2m.tools.quantize)."""

import json

import pytest

from s2m import paths
from s2m.tools import bench, quantize


def _stem():
    return paths.models() / json.loads((paths.models() / "manifest.json").read_text())["default"]


def test_native_bench_times_the_bundled_generator(capsys):
    assert bench.main(["--model", str(_stem()), "--seconds", "5", "--threads", "1"]) == 0
    (row,) = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert row["windows"] == 2 and row["inference_ms"] > 0


def test_quantized_copy_runs_and_keeps_its_accuracy(quick_corpus, tmp_path, capsys):
    out = tmp_path / "q"
    assert quantize.main(["--model", str(_stem()), "--data", str(quick_corpus / "samples"), "--out", str(out)]) == 0
    res = json.loads((out / "quantization.json").read_text())
    assert res["int8"]["bytes"] < res["float32"]["bytes"] / 2
    assert abs(res["l2_change"]) < 0.05  # int8 weights barely move the output
    md = json.loads(next(out.glob("*-int8.json")).read_text())
    assert md["variant"] == "int8" and md["sizes"].get("noise", 0) == json.loads(
        (_stem().with_suffix(".json")).read_text()
    )["sizes"].get("noise", 0)


@pytest.mark.train_extra  # the quantization tool needs onnx
def test_model_only_needs_no_corpus(tmp_path, capsys):
    """npm run bench quantizes on a fresh clone, where no corpus was built: --model-only writes the model alone."""
    out = tmp_path / "q"
    missing = tmp_path / "no-corpus"
    assert quantize.main(["--model", str(_stem()), "--data", str(missing), "--out", str(out), "--model-only"]) == 0
    assert next(out.glob("*-int8.onnx")).stat().st_size > 0
    assert not (out / "quantization.json").exists()
    assert "--model-only" in capsys.readouterr().out
