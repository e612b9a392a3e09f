import json

import numpy as np
import onnx
import onnxruntime as ort
import torch

from s2m import contracts, export, meta
from s2m.config import PRESETS
from s2m.model import Generator


def test_export_parity_at_other_batch_sizes(tmp_path):
    torch.manual_seed(3)
    g = Generator(PRESETS["tiny"]).eval()
    path = tmp_path / "g.onnx"
    export.export_onnx(g, path)
    ops = {n.op_type for n in onnx.load(str(path)).graph.node}
    assert "LSTM" in ops
    err = export.check_parity(g, path, batch_sizes=(1, 4, 7))
    print(f"export parity max |ort − torch| = {err:.2e}")
    assert err <= 1e-5


def test_cli_writes_model_and_valid_metadata(tmp_path):
    assert export.main(["--preset", "tiny", "--out", str(tmp_path), "--name", "t"]) == 0
    md = json.loads((tmp_path / "t.json").read_text())
    meta.validate(md)
    assert md["trained"] is False and "untrained" in md["training"]["data"]
    sess = ort.InferenceSession(str(tmp_path / "t.onnx"))
    assert [i.name for i in sess.get_inputs()] == ["speech", "marking"]
    y = sess.run(None, {"speech": np.zeros((2, 120, 33), np.float32), "marking": np.zeros((2, 120, 3), np.float32)})[0]
    assert y.shape == (2, 120, 132)


def test_bundled_model_metadata_is_valid():
    manifest = json.loads((export.REPO / "public/models/manifest.json").read_text())
    md = json.loads((export.REPO / "public/models" / f"{manifest['default']}.json").read_text())
    meta.validate(md)
    assert md["features"] == contracts.load("features"), "bundled model was exported with another feature configuration"


def test_metadata_validation_names_the_problem():
    md = json.loads((export.REPO / "public/models/manifest.json").read_text())
    md = json.loads((export.REPO / "public/models" / f"{md['default']}.json").read_text())
    import pytest
    with pytest.raises(meta.MetadataError, match="unknown model format"):
        meta.validate({**md, "format": "x"})
    with pytest.raises(meta.MetadataError, match="lacks post"):
        meta.validate({k: v for k, v in md.items() if k != "post"})
    with pytest.raises(meta.MetadataError, match="motion layout differs"):
        meta.validate({**md, "layout": {**md["layout"], "channels": md["layout"]["channels"][::-1]}})
