"""The generators' one factory: the network a configuration (or a checkpoint) describes, whatever its structure
(the paper's S2M-Net, the Jin et al. 2019 baseline, the shipped conv-GAN, motion tokens)."""

from __future__ import annotations

from torch import nn

from s2m.model.config import ModelConfig
from s2m.model.conv_gan import ConvGenerator, TokenGenerator
from s2m.model.jin2019 import SpeakerListener
from s2m.model.s2mnet import Generator
from s2m.shared import contracts


def make_generator(c: ModelConfig, use_transform: bool = True) -> nn.Module:
    """The generator a configuration describes (the one place checkpoints and exports build it from)."""
    causal = contracts.load("model-meta")["causal"]["structures"]
    if c.causal and c.arch not in causal:
        raise ValueError(f"causal=True: a {c.arch!r} generator is not built causal (only {', '.join(causal)})")
    if c.noise and c.arch != "conv-gan":
        raise ValueError(f"noise={c.noise}: a {c.arch!r} generator takes no noise input (only 'conv-gan')")
    if c.arch == "jin2019":
        return SpeakerListener(c, use_transform)
    if c.arch in ("conv-gan", "tokens"):
        return ConvGenerator(c) if c.arch == "conv-gan" else TokenGenerator(c)
    if c.arch != "s2m":
        raise ValueError(f"unknown generator arch {c.arch!r}; known: 's2m', 'jin2019', 'conv-gan', 'tokens'")
    return Generator(c, use_transform)


def load_generator(ck: dict) -> nn.Module:
    """Generator from a checkpoint dict (s2m.train.paper's format), in eval mode."""
    g = make_generator(ModelConfig.from_dict(ck["config"]["model"]), ck["config"].get("use_transform", True))
    g.load_state_dict(ck["generator"])
    return g.eval()
