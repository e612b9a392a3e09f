import pytest
import torch

from s2m.model.config import PRESETS, expected_discriminator_params, expected_generator_params, preset
from s2m.model.s2mnet import Discriminator, Generator


def n_params(m):
    return sum(p.numel() for p in m.parameters())


@pytest.mark.parametrize("name", ["tiny", "small", "paper"])
def test_shapes_per_preset(name):
    c = PRESETS[name]
    g, d = Generator(c).eval(), Discriminator(c).eval()
    speech, marking = torch.randn(3, c.frames, c.speech_dim), torch.zeros(3, c.frames, c.marking_dim)
    with torch.no_grad():
        y = g(speech, marking)
        logit = d(y, marking)
    assert y.shape == (3, 120, 132)
    assert float(y.min()) >= 0.0 and float(y.max()) <= 1.0
    assert logit.shape == (3,)


def test_paper_parameter_count():
    c = PRESETS["paper"]
    g, d = Generator(c), Discriminator(c)
    print(f"paper generator: {n_params(g):,} parameters; discriminator: {n_params(d):,}")
    assert n_params(g) == expected_generator_params(c)
    assert n_params(d) == expected_discriminator_params(c)
    # By hand: FC 36→1024 (+BN) 39,936; FC 1024→256 (+BN) 262,912; LSTM 256→1024
    # 5,251,072; LSTM 1024→1024 8,396,800; two transform units 1024→1024→1024→1024→132
    # (+BN) 2 × 3,290,244; decoder LSTMs (132 + 132 context)→132 210,144 and 132→132 140,448.
    assert n_params(g) == 20_881_800
    # The paper's decoder without the context input: 20,812,104.
    assert n_params(Generator(preset("paper", dec_context=False))) == 20_812_104
    assert expected_generator_params(preset("paper", dec_context=False)) == 20_812_104
    # Discriminator: LSTM 135→512 1,327,104 + FC 512→1 513.
    assert n_params(d) == 1_329_665


def test_ablation_without_transform_unit_is_smaller():
    c = PRESETS["small"]
    assert n_params(Generator(c, use_transform=False)) < n_params(Generator(c))


def test_unknown_override_rejected():
    with pytest.raises(ValueError, match="unknown model config keys"):
        preset("small", widht=3)
    with pytest.raises(ValueError, match="unknown preset"):
        preset("huge")


def test_eval_mode_is_deterministic():
    c = PRESETS["tiny"]
    g = Generator(c).eval()
    s, m = torch.randn(2, 120, 33), torch.zeros(2, 120, 3)
    with torch.no_grad():
        assert torch.equal(g(s, m), g(s, m))
