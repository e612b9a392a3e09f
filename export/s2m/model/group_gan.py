"""One generator for every group size: the conv-GAN trunk run per person, with weights shared across seats.

Each person p of a group of n sees the mix's speech and a description of the marking relative to them
(`relative_marking`, REL channels, the same for every n):
* their own speaking track;
* the others' tracks summed and their maximum (without order, so any number of others fits);
* where the others who speak sit, seen from p: the marking-weighted mean of (sin, cos) of the yaw at which p sees
  each speaker (so gaze and head can aim at any seat), and the mean over all the others (where the group is);
* the group's size, as (n − 3) / 5.
The per-person trunks (s2m.model.conv_gan.Trunk) give features [W, T] per person; one exchange step adds to each
the mean over the group of a 1×1 projection of everyone's features (so listeners react together, as the holistic
design wants), and a 1×1 head gives p's 44 channels in [0, 1].

Permuting the people (their marking columns and their seats together) permutes the output, by construction: every
per-person input is a function of p's own track and of the others as a set. `tests` check it in torch and through
ONNX for several n.

ONNX contract (s2m.model.export, arch 'group-gan'): speech [B, T, 33], marking [B, T, n], yaw [n, n] (degrees,
s2m.shared.geometry.seat_yaw_table(n)), noise [B, T, n, N] when the model takes noise → motion [B, T, 44·n]; n is a
dynamic axis.
"""

from __future__ import annotations

import dataclasses

import torch
from torch import nn

from s2m.model.config import ModelConfig
from s2m.model.conv_gan import Trunk
from s2m.shared import contracts

REL = 8  # relative-marking channels per person (relative_marking)
CH = contracts.CHANNELS  # 44 channels per person


def relative_marking(marking: torch.Tensor, yaw_deg: torch.Tensor) -> torch.Tensor:
    """marking [B, T, n] and yaw [n, n] (degrees; p sees q at yaw[p, q]) → [B, n, T, REL] per-person inputs.
    Written with tensor shapes only (no Python int of n), so that an ONNX export keeps n a dynamic axis."""
    m = marking.transpose(1, 2)  # [B, n, T]
    idx = torch.cumsum(torch.ones_like(marking[0, 0]), 0)  # [n] 1…n, from the input's shape (no Python int of n)
    off = (idx[:, None] != idx[None, :]).to(marking.dtype)  # [n, n]: 1 where q ≠ p
    count = off.sum(dim=1)  # [n]: n − 1 others
    others = torch.einsum("pq,bqt->bpt", off, m)  # [B, n, T] sum over q ≠ p
    most = (m[:, None, :, :] * off[None, :, :, None]).amax(dim=2)  # [B, n, T] max over q ≠ p (tracks are ≥ 0)
    rad = yaw_deg.to(marking.dtype) * (torch.pi / 180.0)
    sin, cos = torch.sin(rad) * off, torch.cos(rad) * off  # [n, n]
    w = others.clamp(min=1.0)
    to_spk = torch.stack([torch.einsum("pq,bqt->bpt", sin, m) / w, torch.einsum("pq,bqt->bpt", cos, m) / w], -1)
    group = torch.stack([sin.sum(1), cos.sum(1)], -1) / count.clamp(min=1.0)[:, None]  # [n, 2] where others sit
    size = ((count + 1.0 - 3.0) / 5.0)[None, :, None, None]  # [1, n, 1, 1]
    ones = torch.ones_like(m)[..., None]  # [B, n, T, 1]
    parts = [m[..., None], others[..., None], most[..., None], to_spk, group[None, :, None, :] * ones, size * ones]
    return torch.cat(parts, dim=-1)  # [B, n, T, REL]


def person_config(c: ModelConfig) -> ModelConfig:
    """The per-person trunk's configuration: REL marking channels in, one person's 44 channels out."""
    return dataclasses.replace(c, marking_dim=REL, motion_dim=CH)


class GroupGenerator(nn.Module):
    """speech [B, T, 33], marking [B, T, n], yaw [n, n] (, noise [B, T, n, N]) → motion [B, T, 44·n] in [0, 1]."""

    def __init__(self, c: ModelConfig):
        super().__init__()
        self.c = c
        pc = person_config(c)
        self.trunk = Trunk(pc)
        self.exchange = nn.Conv1d(c.conv_width, c.conv_width, 1)
        self.head = nn.Conv1d(c.conv_width, CH, 1)
        self.act = nn.LeakyReLU(c.leaky_slope)

    def forward(
        self,
        speech: torch.Tensor,
        marking: torch.Tensor,
        yaw: torch.Tensor,
        noise: torch.Tensor | None = None,
    ) -> torch.Tensor:
        B, T = speech.shape[0], speech.shape[1]
        rel = relative_marking(marking, yaw)  # [B, n, T, REL]
        n = rel.shape[1]
        sp = (speech[:, None] * torch.ones_like(rel[..., :1])).reshape(-1, T, speech.shape[-1])  # [B·n, T, 33]
        nz = None if noise is None else noise.permute(0, 2, 1, 3).reshape(-1, T, noise.shape[-1])
        h = self.trunk(sp, rel.reshape(-1, T, REL), nz)  # [B·n, W, T], person-major: row b·n + p
        W = h.shape[1]
        shared = self.exchange(h).reshape(B, n, W, T).mean(dim=1, keepdim=True)  # [B, 1, W, T]
        h = self.act(h.reshape(B, n, W, T) + shared).reshape(-1, W, T)
        y = torch.sigmoid(self.head(h))  # [B·n, 44, T]
        return y.reshape(B, n, CH, T).permute(0, 3, 1, 2).reshape(B, T, -1)  # [B, T, 44·n]


def load_checkpoint(path):
    """A trained group generator (s2m.train.group_gan's ckpt.pt, eval mode) and the data statistics it was trained
    with (s2m.data.group_windows.Stats)."""
    import numpy as np

    from s2m.data.group_windows import Stats

    ck = torch.load(path, weights_only=False)
    G = GroupGenerator(ModelConfig.from_dict(ck["model"]))
    G.load_state_dict(ck["generator"])
    return G.eval(), Stats(**{k: np.array(v) for k, v in ck["stats"].items()})


__all__ = ["GroupGenerator", "REL", "load_checkpoint", "person_config", "relative_marking"]
