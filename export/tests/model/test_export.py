import json

import numpy as np
import onnx
import onnxruntime as ort
import pytest
import torch

from s2m.model import export, training_info
from s2m.model.config import PRESETS, preset
from s2m.model.factory import make_generator
from s2m.model.s2mnet import Generator
from s2m.shared import contracts, meta

pytestmark = pytest.mark.heavy  # left out of `npm run test:fast`

TINY = dict(fc_hidden=32, fc_out=16, enc_hidden=32, transform_hidden=32, disc_hidden=16, dropout=0.1)


@pytest.mark.parametrize("variant", ["paper-decoder", "frames", "jin2019"])
def test_export_parity_of_each_architecture(tmp_path, variant):
    """The variants (per-frame context with lookahead, separate speaker/listener models) export as plain LSTM graphs
    with the app's inputs and outputs, equal to torch at batch sizes other than the export's."""
    cfg = {
        "paper-decoder": preset("tiny", dec_context=False),
        "frames": preset("tiny", frame_context=8, lookahead=6, disc_speech=True),
        "jin2019": preset("jin2019", **TINY),
    }[variant]
    torch.manual_seed(5)
    g = make_generator(cfg).eval()
    path = tmp_path / "g.onnx"
    export.export_onnx(g, path)
    graph = onnx.load(str(path)).graph
    assert "LSTM" in {n.op_type for n in graph.node} and "Loop" not in {n.op_type for n in graph.node}
    assert [i.name for i in graph.input] == ["speech", "marking"]
    assert export.check_parity(g, path, batch_sizes=(1, 4)) <= 1e-5


def test_frame_context_sees_the_speech_ahead():
    """With frame_context, the speech at frame k reaches the decoder input of step k − lookahead directly."""
    torch.manual_seed(1)
    g = make_generator(preset("tiny", frame_context=8, lookahead=6)).eval()
    s, m = torch.randn(1, 120, 33), torch.zeros(1, 120, 3)
    x = g.fc(torch.cat([s, m], -1).reshape(120, -1)).reshape(1, 120, -1)
    enc, _ = g.encoder(x)
    f = g.frame_proj(enc.index_select(1, g.ahead))
    assert torch.allclose(f[0, 10], g.frame_proj(enc[0, 16]), atol=1e-6)
    assert torch.allclose(f[0, 119], g.frame_proj(enc[0, 119]), atol=1e-6)
    assert not torch.allclose(f[0, 10], g.frame_proj(enc[0, 10]), atol=1e-3)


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
    # the shipped structure (the paper's seq2seq is exported and checked in test_export_parity_of_each_architecture)
    assert export.main(["--preset", "conv-gan", "--out", str(tmp_path), "--name", "t"]) == 0
    md = json.loads((tmp_path / "t.json").read_text())
    meta.validate(md)
    meta.check_model_file(md, tmp_path / "t.onnx")  # the metadata describes the file written beside it
    assert md["trained"] is False and "untrained" in md["training"]["data"] and md["variant"] == "float32"
    sess = ort.InferenceSession(str(tmp_path / "t.onnx"))
    assert [i.name for i in sess.get_inputs()] == ["speech", "marking"]
    y = sess.run(None, {"speech": np.zeros((2, 120, 33), np.float32), "marking": np.zeros((2, 120, 3), np.float32)})[0]
    assert y.shape == (2, 120, 132)


def test_manifest_roles_are_kept_and_live_mode_takes_only_a_causal_generator(tmp_path, capsys):
    out = ["--out", str(tmp_path)]
    assert export.main(["--preset", "conv-gan", *out, "--name", "offline", "--make-default"]) == 0
    assert export.main(["--preset", "conv-gan-live", *out, "--name", "live", "--make-live"]) == 0
    assert json.loads((tmp_path / "manifest.json").read_text()) == {"default": "offline", "live": "live"}
    md = json.loads((tmp_path / "live.json").read_text())
    assert md["sizes"]["causal"] is True and md["sizes"]["lookahead"] == 0
    capsys.readouterr()
    assert export.main(["--preset", "conv-gan", *out, "--name", "other", "--make-live"]) == 1
    assert "preset 'conv-gan' is not causal" in capsys.readouterr().err
    assert not (tmp_path / "other.onnx").exists()
    assert json.loads((tmp_path / "manifest.json").read_text())["live"] == "live"


def test_bundled_model_metadata_is_valid():
    manifest = json.loads((export.REPO / "public/models/manifest.json").read_text())
    for role in ("default", "live"):
        md = json.loads((export.REPO / "public/models" / f"{manifest[role]}.json").read_text())
        meta.validate(md)
        assert md["features"] == contracts.load("features"), f"the {role} model has another feature configuration"
    live = json.loads((export.REPO / "public/models" / f"{manifest['live']}.json").read_text())
    assert live["sizes"]["causal"] is True, "live mode's model must be causal"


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


def test_a_model_file_other_than_its_metadata_describes_is_refused_by_name(tmp_path):
    """The twin of checkModelFile (src/model/meta.ts): truncated, another variant under the name, missing."""
    name = json.loads((export.REPO / "public/models/manifest.json").read_text())["default"]
    src = export.REPO / "public/models" / f"{name}.onnx"
    md = json.loads(src.with_suffix(".json").read_text())
    meta.check_model_file(md, src)
    data = src.read_bytes()
    (tmp_path / "cut.onnx").write_bytes(data[:100_000])
    with pytest.raises(meta.MetadataError, match="is 100000 bytes but its metadata describes a float32 model"):
        meta.check_model_file(md, tmp_path / "cut.onnx")
    (tmp_path / "other.onnx").write_bytes(data[:-1] + bytes([data[-1] ^ 1]))
    with pytest.raises(meta.MetadataError, match="not the float32 model its metadata describes"):
        meta.check_model_file(md, tmp_path / "other.onnx")
    with pytest.raises(meta.MetadataError, match="missing: the int8 model"):
        meta.check_model_file({**md, "variant": "int8"}, tmp_path / "absent.onnx")
    with pytest.raises(meta.MetadataError, match="unknown model variant 'int4'"):
        meta.validate({**md, "variant": "int4"})
    with pytest.raises(meta.MetadataError, match="onnxSha256 must be"):
        meta.validate({**md, "onnxSha256": "abc"})


def test_generate_cli_refuses_a_mismatched_model_with_exit_code_2(tmp_path, capsys):
    from s2m.shared import generate

    name = json.loads((export.REPO / "public/models/manifest.json").read_text())["default"]
    src = export.REPO / "public/models" / name
    (tmp_path / "m.json").write_text(src.with_suffix(".json").read_text())
    (tmp_path / "m.onnx").write_bytes(src.with_suffix(".onnx").read_bytes()[:5000])
    import soundfile as sf

    sf.write(tmp_path / "a.wav", np.zeros(16000, np.float32), 16000)
    (tmp_path / "l.txt").write_text("0\t0.5\tP1\n")
    rc = generate.main(
        [
            str(tmp_path / "a.wav"),
            "--marking",
            str(tmp_path / "l.txt"),
            "--model",
            str(tmp_path / "m"),
            "-o",
            str(tmp_path / "o.npy"),
        ]
    )
    assert rc == 2 and "is 5000 bytes but its metadata describes" in capsys.readouterr().err
    assert not (tmp_path / "o.npy").exists()


def test_trained_metadata_comes_from_the_checkpoint_and_its_corpus(quick_corpus, tmp_path, gesture_config):
    """Not '2 CPU cores' and '10 sessions, 92 min' whatever trained it: the machine the checkpoint records, and the
    sessions, minutes and digest of the corpus it was trained on."""
    from s2m.train.conv_gan import train

    samples = quick_corpus / "samples"
    cfg = gesture_config(quick_corpus, tmp_path / "run")
    ck_path = train(cfg)
    ck = torch.load(ck_path, weights_only=False)
    st = json.loads((samples / "stats.json").read_text())
    assert ck["machine"]["cpus"] == __import__("os").cpu_count() and ck["machine"]["processes"] == 1
    assert ck["data_summary"]["sessions"] == len(st["sessions"]) == 2
    args = ["--checkpoint", str(ck_path), "--data", str(samples), "--out", str(tmp_path / "m"), "--name", "t"]
    assert export.main(args) == 0
    tr = json.loads((tmp_path / "m/t.json").read_text())["training"]
    minutes = sum(c["frames"] for c in st["counts"].values()) / contracts.FPS / 60
    assert tr["machine"] == training_info.describe_machine(ck["machine"])
    assert f"{__import__('os').cpu_count()} CPU cores" in tr["machine"]
    assert "2 sessions" in tr["data"] and f"{minutes:.0f} min in all" in tr["data"], tr["data"]
    assert st["digest"][:12] in tr["data"] and tr["samples"]["digest"] == st["digest"]
    assert "92 min" not in tr["data"] and "10 sessions" not in tr["data"]
    assert tr["steps"] == 2 and tr["wallMinutes"] is not None
    given = training_info.training_info(ck, ck_path, samples, None, "a lab machine")  # what --machine passes on
    assert given["machine"] == "a lab machine" and given["data"] == tr["data"]
    assert not list((tmp_path / "m").glob("*.part"))


def test_old_checkpoint_without_records_says_so():
    assert "unstated" in training_info.describe_machine(None)
    m = {"cpus": 16, "threads": 16, "processes": 1, "device": "cuda", "gpu": "NVIDIA H100"}
    assert training_info.describe_machine(m) == "16 CPU cores (16 torch threads per process), 1 × NVIDIA H100"
    summ = {"counts": {"train": {"frames": 1800}, "test": {"frames": 1800}}, "sessions": 3, "imported_sessions": 1}
    described = training_info.describe_corpus(summ)
    assert described.startswith("1 imported recordings and 2 synthetic sessions; 2 min in all")
