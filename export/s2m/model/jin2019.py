"""The comparison baseline in the style of Jin et al. 2019: separate speaker and listener models.

The paper (section 9) compares S2M-Net with the prior state of the art, which
models a speaker and a listener separately. Here: two seq2seq generators of the
paper's structure (FC → LSTM encoder → transform units → LSTM decoder), each
over one interlocutor's 44 channels — the *speaker model* and the *listener
model*. Both see the speech and the marking, rotated so that the interlocutor
they drive comes first (the seats are 120° apart, so the rotation keeps the
geometry: index 1 is always the seat to the right). Interlocutor p's output at
frame t is the speaker model's where p is marked as speaking, the listener
model's elsewhere; the three interlocutors are generated independently (no
joint, holistic state — the point of the comparison). Same ONNX inputs and
outputs as S2M-Net, so the app, the evaluation and a user study can run it.
"""

from __future__ import annotations

import torch
from torch import nn

from s2m.model.config import ModelConfig, replace
from s2m.model.s2mnet import Generator


class SpeakerListener(nn.Module):
    def __init__(self, c: ModelConfig, use_transform: bool = True):
        super().__init__()
        self.c = c
        self.per = c.motion_dim // c.marking_dim  # 44 channels per interlocutor
        sub = replace(c, arch="s2m", motion_dim=self.per)
        self.speaker = Generator(sub, use_transform)
        self.listener = Generator(sub, use_transform)

    def forward(self, speech: torch.Tensor, marking: torch.Tensor) -> torch.Tensor:
        _, T, P = marking.shape
        rot = torch.cat([marking[..., [(p + i) % P for i in range(P)]] for p in range(P)], dim=0)  # [P·B, T, P]
        sp = speech.repeat(P, 1, 1)  # [P·B, T, S]
        ys, yl = self.speaker(sp, rot), self.listener(sp, rot)  # [P·B, T, 44] each
        w = rot[..., :1]  # p's own flag
        y = w * ys + (1.0 - w) * yl  # [P·B, T, 44]
        return y.reshape(P, -1, T, self.per).permute(1, 2, 0, 3).flatten(2)  # [B, T, P·44]
