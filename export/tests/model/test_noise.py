"""A take's noise (s2m.shared.noise) and the generator that takes it: export, widening from a model without noise,
the pipeline's takes."""

import numpy as np
import pytest
import torch

from s2m.eval.selection import NORM_MD
from s2m.model import export
from s2m.model.config import expected_generator_params, preset
from s2m.model.factory import make_generator
from s2m.model.onnx_init import generator_state
from s2m.shared import contracts, noise
from s2m.shared.generate import onnx_generator, run_windows

SMALL = {"conv_width": 16, "conv_layers": 2, "disc_hidden": 8}


def test_a_frame_depends_on_its_absolute_frame_and_the_take_only():
    whole = noise.frames(5, 3, 0, 400)
    w = noise.windows(5, 3, [0, 90, 180], 120)
    for i, s in enumerate((0, 90, 180)):
        assert np.array_equal(w[i], whole[s : s + 120])
    assert not np.array_equal(noise.frames(6, 3, 0, 400), whole)
    k = noise.knots(9, 4, 0, 5000)
    assert abs(k.mean()) < 0.03 and abs(k.var() - 1) < 0.04
    with pytest.raises(ValueError, match="counted from 0"):
        noise.frames(0, 1, -3, 10)


def test_noise_generator_exports_with_its_third_input(tmp_path):
    torch.manual_seed(2)
    c = preset("conv-gan-noise", **SMALL)
    g = make_generator(c).eval()
    assert sum(p.numel() for p in g.parameters()) == expected_generator_params(c)
    path = tmp_path / "g.onnx"
    export.export_onnx(g, path)
    export.check_io(path, c.noise)
    assert export.check_parity(g, path, batch_sizes=(1, 3)) <= 1e-5
    with pytest.raises(export.ContractError, match="inputs are"):
        export.check_io(path)  # without its noise the graph is not the contract's two-input one
    with pytest.raises(ValueError, match="takes 8 noise channels"):
        g(torch.zeros(1, 120, 33), torch.zeros(1, 120, 3))


def test_takes_give_other_motion_the_same_take_the_same(tmp_path):
    import onnxruntime as ort

    torch.manual_seed(3)
    g = make_generator(preset("conv-gan-noise", **SMALL)).eval()
    path = tmp_path / "g.onnx"
    export.export_onnx(g, path)
    sess = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    gen = onnx_generator(sess, {"sizes": {"noise": 8}})
    rng = np.random.default_rng(0)
    s = rng.standard_normal((400, contracts.SPEECH_DIM)).astype(np.float32)
    m = np.zeros((400, 3), np.float32)
    m[:200, 0] = 1
    a, b, a2 = (run_windows(gen, s, m, NORM_MD, take=t) for t in (0, 1, 0))
    assert np.array_equal(a, a2)
    assert np.abs(a - b).mean() > 1e-4


def test_widened_from_a_model_without_noise_it_starts_as_that_model(tmp_path):
    torch.manual_seed(4)
    base = make_generator(preset("conv-gan", **SMALL)).eval()
    path = tmp_path / "base.onnx"
    export.export_onnx(base, path)
    g = make_generator(preset("conv-gan-noise", **SMALL)).eval()
    g.load_state_dict(generator_state(path, g))
    s, m = torch.randn(2, 120, 33), torch.zeros(2, 120, 3)
    with torch.no_grad():
        assert torch.allclose(g(s, m, torch.randn(2, 120, 8)), base(s, m), atol=1e-6)


def test_only_the_convolutional_gan_takes_noise():
    for name in ("tokens", "small"):
        with pytest.raises(ValueError, match="takes no noise input"):
            make_generator(preset(name, noise=4))
