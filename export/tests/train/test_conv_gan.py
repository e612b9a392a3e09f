"""The non-regressive generators (s2m.model.conv_gan), their training (s2m.train.conv_gan) and the speaking-arm
measures."""

import numpy as np
import onnx
import pytest
import torch

from s2m import paths
from s2m.eval import arms
from s2m.model import codebook, export
from s2m.model.config import expected_generator_params, preset
from s2m.model.conv_gan import ARM, PatchDiscriminator, arm_index, hann
from s2m.model.factory import make_generator
from s2m.shared import contracts
from s2m.train.conv_gan import train

pytestmark = pytest.mark.heavy  # left out of `npm run test:fast`

SMALL = {"conv_width": 16, "conv_layers": 2, "codebook": 8, "disc_hidden": 8}


def _gen(name: str, seed: int = 0):
    torch.manual_seed(seed)
    return make_generator(preset(name, **SMALL)).eval()


@pytest.mark.parametrize("name", ["conv-gan", "tokens"])
def test_shapes_range_and_parameter_count(name):
    for c in (preset(name), preset(name, **SMALL)):
        g = make_generator(c).eval()
        with torch.no_grad():
            y = g(torch.randn(3, 120, 33), torch.zeros(3, 120, 3))
        assert y.shape == (3, 120, 132)
        assert float(y.min()) >= 0.0 and float(y.max()) <= 1.0
        assert sum(p.numel() for p in g.parameters()) == expected_generator_params(c)


def test_periodic_hann_at_half_hop_sums_to_one():
    w = hann(10)
    assert torch.allclose(w[:5] + w[5:], torch.ones(5), atol=1e-6)


def test_tokens_overlap_add_is_continuous_and_exact():
    """A constant codeword gives that constant on every frame; two codewords meet without a step (the blend of
    adjacent snippets moves by at most one codeword difference × the window's slope per frame)."""
    g = _gen("tokens")
    L = g.c.snippet
    g.codebook.zero_()
    g.codebook[1] = 0.25
    g.codebook[2] = 0.75
    tok = torch.ones(1, 3, g.n, dtype=torch.long)
    assert torch.allclose(g.decode_tokens(tok), torch.full((1, 120, 54), 0.25), atol=1e-6)
    tok[:, :, 12:] = 2
    arms_ = g.decode_tokens(tok)[0, :, 0]
    assert float(arms_[0]) == pytest.approx(0.25) and float(arms_[-1]) == pytest.approx(0.75)
    assert float(arms_.diff().abs().max()) <= 0.5 * float((hann(L)[1:] - hann(L)[:-1]).abs().max()) + 1e-6


def test_tokens_put_arms_on_the_arm_channels_only():
    g = _gen("tokens")
    base = torch.zeros(2, 120, 132)
    out = g.compose(base, torch.ones(2, 120, 54))
    assert out[:, :, arm_index()].eq(1).all() and out.sum() == 2 * 120 * 54


@pytest.mark.parametrize("name", ["conv-gan", "conv-gan-live", "tokens"])
def test_export_parity_and_contract(tmp_path, name):
    g = _gen(name, seed=4)
    if name == "tokens":
        g.codebook.copy_(torch.rand_like(g.codebook))
    path = tmp_path / "g.onnx"
    export.export_onnx(g, path)
    export.check_io(path)
    ops = {n.op_type for n in onnx.load(str(path)).graph.node}
    assert "Conv" in ops and "LSTM" not in ops
    assert export.check_parity(g, path, batch_sizes=(1, 4)) <= 1e-5


@pytest.mark.parametrize("ahead", [0, 3, 4])
def test_causal_trunk_sees_no_further_than_its_lookahead(ahead):
    """Live mode shows frame T − 1 − lookahead of each window: it must not depend on anything after frame T − 1, and
    frame t on nothing after t + lookahead."""
    torch.manual_seed(1)
    g = make_generator(preset("conv-gan-live", **SMALL, lookahead=ahead)).eval()
    s, m = torch.randn(1, 120, 33), (torch.rand(1, 120, 3) > 0.5).float()
    with torch.no_grad():
        y = g(s, m)
        for t0 in (10, 61, 119):
            s2, m2 = s.clone(), m.clone()
            s2[:, t0:] += 1.0
            m2[:, t0:] = 1 - m2[:, t0:]
            changed = torch.nonzero((g(s2, m2) - y).abs().amax(-1)[0] > 0)[:, 0]
            assert int(changed[0]) == t0 - ahead


def test_only_the_convolutional_generator_is_built_causal():
    for arch in ("tokens", "s2m"):
        with pytest.raises(ValueError, match=f"a '{arch}' generator is not built causal"):
            make_generator(preset(arch if arch == "tokens" else "small", causal=True))


def test_generator_weights_read_back_from_its_onnx(tmp_path):
    from s2m.model.onnx_init import generator_state

    g = _gen("conv-gan", seed=3)
    path = tmp_path / "g.onnx"
    export.export_onnx(g, path)
    live = make_generator(preset("conv-gan-live", **SMALL))
    live.load_state_dict(generator_state(path, live))
    for k, v in g.state_dict().items():
        assert torch.equal(v, live.state_dict()[k])
    wide = make_generator(preset("conv-gan", **{**SMALL, "conv_width": 24}))
    with pytest.raises(ValueError, match=r"g\.onnx: .*different shapes: trunk\.down\.weight \[16, 36, 4\]"):
        generator_state(path, wide)
    deeper = make_generator(preset("conv-gan", **{**SMALL, "conv_layers": 3}))
    with pytest.raises(ValueError, match=r"missing trunk\.blocks\.2\.conv\.weight"):
        generator_state(path, deeper)
    (tmp_path / "bad.onnx").write_bytes(b"not a model")
    with pytest.raises(ValueError, match=r"bad\.onnx: not a readable ONNX model"):
        generator_state(tmp_path / "bad.onnx", live)


def test_export_refuses_a_graph_off_the_contract(tmp_path):
    class Wrong(torch.nn.Module):
        def forward(self, speech, marking):
            return speech[:, :, :1].repeat(1, 1, 131)

    path = tmp_path / "w.onnx"
    export.export_onnx(Wrong(), path)
    with pytest.raises(export.ContractError, match=r"output 'motion' is tensor\(float\) \['B', 120, 131\]"):
        export.check_io(path)


def test_discriminator_patches():
    d = PatchDiscriminator(preset("conv-gan", **SMALL))
    logits, feats = d(torch.rand(2, 120, 132), torch.zeros(2, 120, 3), torch.randn(2, 120, 33))
    assert logits.shape == (2, 16) and len(feats) == 4


def test_codebook_kmeans_recovers_separated_clusters():
    rng = np.random.default_rng(0)
    centres = rng.random((4, 6)) * 10
    x = np.concatenate([c + 0.01 * rng.standard_normal((50, 6)) for c in centres])
    c, err = codebook.kmeans(x, 4, seed=1)
    assert err < 1e-3
    assert np.allclose(np.sort(c[:, 0]), np.sort(centres[:, 0]), atol=0.01)


def test_speaking_arm_measures_on_a_known_motion():
    """P1 speaks the first half and waves an arm channel by ±10° at 1 Hz; P2 the second half, still."""
    F = 300
    m = np.zeros((F, 132))
    t = np.arange(F)
    m[:, arm_index(0)[0]] = 10 * np.sin(2 * np.pi * t / 30)
    mark = np.zeros((F, 3), np.float32)
    mark[:150, 0], mark[150:, 1] = 1, 1
    rows = arms.speaking_arms(m, mark)
    i = np.arange(149)  # the steps into P1's speaking frames 1…149
    w = 2 * np.pi / 30
    assert rows[0]["speed2"] == pytest.approx(np.median((10 * (np.sin(w * (i + 1)) - np.sin(w * i))) ** 2))
    assert rows[0]["pose_std"] == pytest.approx(10 / np.sqrt(2) / len(ARM), rel=0.05)
    assert rows[1]["speed2"] == 0 and rows[2]["speed2"] is None  # P3 never speaks


@pytest.fixture
def gcfg(gesture_config, quick_corpus):
    """The shared small configuration (conftest's gesture_config) as these tests train it: with a codebook (for the
    tokens structure), 6 steps, validated and saved every 3."""
    codebook = '{"conv_width": 16, "conv_layers": 2, "codebook": 8, "disc_hidden": 8}'

    def make(out, **kw):
        base = {"model_overrides": codebook, "steps": 6, "val_every": 3, "checkpoint_every": 3}
        return gesture_config(quick_corpus, out, **{**base, **kw})

    return make


@pytest.mark.parametrize("name", ["conv-gan", "tokens"])
def test_training_validates_and_resumes_exactly(gcfg, tmp_path, name):
    """6 steps straight == 3 steps + resume + 3 steps, bit for bit; best.pt holds the validation scores."""
    train(gcfg(tmp_path / "a", preset=name))
    train(gcfg(tmp_path / "b", preset=name, steps=3))
    train(gcfg(tmp_path / "b", preset=name), resume=True)
    a = torch.load(tmp_path / "a" / "ckpt.pt", weights_only=False)
    b = torch.load(tmp_path / "b" / "ckpt.pt", weights_only=False)
    assert a["step"] == b["step"] == 6
    for k, v in a["generator"].items():
        assert torch.equal(v, b["generator"][k]), k
    best = torch.load(tmp_path / "a" / "best.pt", weights_only=False)
    assert {"criterion", "arm_speed_ratio", "fd_pose"} <= set(best["val"])
    assert (tmp_path / "a" / "val.csv").read_text().startswith("step,l2,")
    walls = [float(r.split(",")[-1]) for r in (tmp_path / "b" / "metrics.csv").read_text().splitlines()[1:]]
    assert walls == sorted(walls), "a resumed run's wall time goes on from where it stopped"


def test_criterion_ranks_a_still_model_after_a_moving_one():
    from s2m.eval.selection import criterion

    ref = {"l2": 0.03, "fd_pose": 100.0, "fd_vel": 10.0}
    base = {"l2": 0.025, "fd_pose": 60.0, "fd_vel": 6.0}
    still = {**base, "arm_speed_ratio": 0.03, "arm_std_ratio": 0.4, "arm_corr": 0.0, "arm_corr_truth": 0.3}
    moving = {**base, "arm_speed_ratio": 0.9, "arm_std_ratio": 0.8, "arm_corr": 0.25, "arm_corr_truth": 0.3}
    assert criterion(moving, ref) < criterion(still, ref)
    assert criterion({**moving, "arm_speed_ratio": 1.0, "arm_std_ratio": 1.0, "arm_corr": 0.3}, ref) == pytest.approx(
        1.2
    )


def test_criterion_penalises_listeners_who_move_like_speakers():
    from s2m.eval.selection import criterion

    ref = {"l2": 0.03, "fd_pose": 100.0, "fd_vel": 10.0}
    base = {"l2": 0.025, "fd_pose": 40.0, "fd_vel": 4.0, "energy_ratio_truth": 15.0}
    contrast, blurred = {**base, "energy_ratio": 14.0}, {**base, "energy_ratio": 5.0}
    assert criterion(contrast, ref) < criterion(blurred, ref)
    assert criterion(blurred, ref) - criterion({**base, "energy_ratio": 15.0}, ref) == pytest.approx(np.log(3.0))


def test_moment_term_compares_each_role_and_ignores_listeners_spread_when_asked():
    import torch

    from s2m.train.conv_gan_terms import moments as _moments

    torch.manual_seed(0)
    y = torch.rand(4, contracts.WINDOW, contracts.MOTION_DIM)
    marking = torch.zeros(4, contracts.WINDOW, 3)
    marking[:, :60, 0] = 1.0  # P1 speaks in the first half
    assert float(_moments(y, y, marking)) == 0.0
    shifted = y + 0.1  # every mean off by 0.1, the spreads equal
    assert float(_moments(shifted, y, marking)) == pytest.approx(0.05, rel=1e-4)  # poses off by 0.1, velocities 0
    calm = y.clone()
    calm[:, 60:, :44] = y[:, 60:, :44].mean(dim=1, keepdim=True)  # P1 still (listening) in the second half
    assert float(_moments(calm, y, marking)) > float(_moments(calm, y, marking, listen_std=False))


def test_arm_index_covers_each_interlocutors_last_18_channels():
    ch = contracts.MOTION_DIM // 3
    assert arm_index() == [ch * p + c for p in range(3) for c in range(26, 44)]


def test_look_mask_covers_each_interlocutors_eyes_head_and_neck_only():
    from s2m.train.conv_gan_terms import look_mask

    names = [f"{j['name']}.{a}" for j in contracts.load("motion-layout")["joints"] for a in j["axes"]]
    m = look_mask()
    ch = contracts.MOTION_DIM // 3
    want = [ch * p + c for p in range(3) for c, n in enumerate(names) if n.split(".")[0] in ("gaze", "head", "neck")]
    assert m.nonzero().flatten().tolist() == want and len(want) == 3 * 8
    assert not set(want) & set(arm_index())


def test_look_term_weighs_only_when_asked(gcfg, tmp_path):
    """--look_l1 adds the look channels' L1 to the generator's loss (logged as loss_look); 0 leaves it out."""
    import csv

    def logged(out, **kw):
        train(gcfg(tmp_path / out, steps=2, **kw))
        rows = list(csv.DictReader((tmp_path / out / "metrics.csv").open()))
        return [float(r["loss_look"]) for r in rows], [float(r["loss_g"]) for r in rows]

    off, g_off = logged("off")
    on, g_on = logged("on", look_l1=100.0)
    assert all(v == 0.0 for v in off) and all(v > 0.0 for v in on)
    assert g_on[0] == pytest.approx(g_off[0] + 100.0 * on[0], rel=1e-5)  # same first step, the term added


def test_metadata_structure_vector():
    """The twin of tests/unit/model-meta.test.ts on tests/vectors/meta-structures.json."""
    import json

    from s2m.shared import meta

    repo = paths.repo()
    name = json.loads((repo / "public/models/manifest.json").read_text())["default"]
    base = json.loads((repo / "public/models" / f"{name}.json").read_text())
    for case in json.loads((repo / "tests/vectors/meta-structures.json").read_text())["cases"]:
        md = {**base, "sizes": case["sizes"]}
        if case["error"] is None:
            meta.validate(md)
        else:
            with pytest.raises(meta.MetadataError, match=case["error"]):
                meta.validate(md)
