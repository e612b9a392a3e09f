"""S2M-Net generator and discriminator (paper section 5). No I/O here.

Shapes: B batch, T = 120 frames, S = 33 speech features, M = 3 marking flags,
K = 132 kinematic channels.
"""

from __future__ import annotations

import torch
from torch import nn

from s2m.model.config import ModelConfig


def _fc_block(i: int, o: int, c: ModelConfig) -> nn.Sequential:
    """FC → batch norm → LeakyReLU → dropout (the paper's block)."""
    return nn.Sequential(nn.Linear(i, o), nn.BatchNorm1d(o), nn.LeakyReLU(c.leaky_slope), nn.Dropout(c.dropout))


class TransformUnit(nn.Module):
    """4 FC layers: enc_hidden → 1024 → 1024 → 1024 → 132 (last one linear)."""

    def __init__(self, c: ModelConfig):
        super().__init__()
        widths = [c.enc_hidden] + [c.transform_hidden] * (c.transform_layers - 1)
        blocks = [_fc_block(a, b, c) for a, b in zip(widths[:-1], widths[1:], strict=True)]
        self.net = nn.Sequential(*blocks, nn.Linear(widths[-1], c.motion_dim))

    def forward(self, z: torch.Tensor) -> torch.Tensor:  # [B, H] → [B, K]
        return self.net(z)


class Generator(nn.Module):
    def __init__(self, c: ModelConfig, use_transform: bool = True):
        super().__init__()
        self.c = c
        self.use_transform = use_transform
        self.fc = nn.Sequential(
            _fc_block(c.speech_dim + c.marking_dim, c.fc_hidden, c), _fc_block(c.fc_hidden, c.fc_out, c)
        )
        self.encoder = nn.LSTM(c.fc_out, c.enc_hidden, num_layers=c.enc_layers, batch_first=True)
        if use_transform:
            self.transform_h = TransformUnit(c)
            self.transform_c = TransformUnit(c)
        else:  # ablation (paper Fig. 5): a single linear projection to the decoder's size
            self.transform_h = nn.Linear(c.enc_hidden, c.motion_dim)
            self.transform_c = nn.Linear(c.enc_hidden, c.motion_dim)
        # One single-layer LSTM per decoder layer, stepped one frame at a time
        # (autoregressive); exported to ONNX as LSTM nodes unrolled over T.
        dec_in = [c.motion_dim * (2 if c.dec_context else 1) + c.frame_context] + [c.motion_dim] * (c.dec_layers - 1)
        if c.frame_context:
            self.frame_proj = nn.Linear(c.enc_hidden, c.frame_context)
            self.register_buffer(
                "ahead", torch.clamp(torch.arange(c.frames) + c.lookahead, max=c.frames - 1), persistent=False
            )
        self.decoder = nn.ModuleList(nn.LSTM(i, c.motion_dim, batch_first=True) for i in dec_in)

    def forward(self, speech: torch.Tensor, marking: torch.Tensor, teacher: torch.Tensor | None = None) -> torch.Tensor:
        """teacher [B, T, K] (diagnosis only): feed the ground-truth previous frame instead of the decoder's own."""
        B, T, _ = speech.shape
        x = torch.cat([speech, marking], dim=-1)  # [B, T, S+M]
        x = self.fc(x.reshape(B * T, -1)).reshape(B, T, -1)  # [B, T, fc_out]
        enc, (h, cell) = self.encoder(x)  # enc: [B, T, H]; h, cell: [L, B, H]
        z_y = self.transform_h(h[-1])  # [B, K]
        z_c = self.transform_c(cell[-1])  # [B, K]
        # per-frame context: the encoder output lookahead frames ahead of each step → [B, T, frame_context]
        fctx = self.frame_proj(enc.index_select(1, self.ahead)) if self.c.frame_context else None
        states = [(z_y.unsqueeze(0), z_c.unsqueeze(0)) for _ in self.decoder]  # each [1, B, K]
        step_in = z_y.unsqueeze(1)  # [B, 1, K]
        if not torch.onnx.is_in_onnx_export():
            return self._decode_cells(z_y, z_c, fctx, teacher)
        frames = []
        ctx = z_y.unsqueeze(1)  # [B, 1, K]
        for t in range(self.c.frames):
            out = torch.cat([step_in, ctx], dim=-1) if self.c.dec_context else step_in
            if fctx is not None:
                out = torch.cat([out, fctx[:, t : t + 1]], dim=-1)  # [B, 1, 2K + frame_context]
            for i, layer in enumerate(self.decoder):
                out, states[i] = layer(out, states[i])  # out: [B, 1, K]
            y = (out + 1.0) * 0.5  # kinematics in (0, 1)
            frames.append(y)
            step_in = y
        return torch.cat(frames, dim=1)  # [B, T, K]

    def _decode_cells(
        self,
        z_y: torch.Tensor,
        z_c: torch.Tensor,
        fctx: torch.Tensor | None = None,
        teacher: torch.Tensor | None = None,
    ) -> torch.Tensor:
        """The same decoder through torch.lstm_cell on the modules' own weights
        (faster in training; the export path above gives ONNX LSTM nodes)."""
        states = [(z_y, z_c) for _ in self.decoder]  # each ([B, K], [B, K])
        x = z_y
        frames = []
        for t in range(self.c.frames):
            if teacher is not None and t > 0:
                x = teacher[:, t - 1]  # [B, K] ground-truth previous frame
            if self.c.dec_context:
                x = torch.cat([x, z_y], dim=-1)  # [B, 2K]
            if fctx is not None:
                x = torch.cat([x, fctx[:, t]], dim=-1)  # [B, 2K + frame_context]
            for i, l in enumerate(self.decoder):
                states[i] = torch.lstm_cell(x, states[i], l.weight_ih_l0, l.weight_hh_l0, l.bias_ih_l0, l.bias_hh_l0)
                x = states[i][0]
            x = (x + 1.0) * 0.5  # [B, K] kinematics in (0, 1)
            frames.append(x)
        return torch.stack(frames, dim=1)  # [B, T, K]


class Discriminator(nn.Module):
    """1-layer LSTM of 512 over kinematics ⊕ marking (⊕ speech with disc_speech), FC, dropout → one logit."""

    def __init__(self, c: ModelConfig):
        super().__init__()
        self.speech = c.disc_speech
        self.lstm = nn.LSTM(
            c.motion_dim + c.marking_dim + (c.speech_dim if c.disc_speech else 0), c.disc_hidden, batch_first=True
        )
        self.fc = nn.Linear(c.disc_hidden, 1)
        self.drop = nn.Dropout(c.dropout)

    def forward(self, motion: torch.Tensor, marking: torch.Tensor, speech: torch.Tensor | None = None) -> torch.Tensor:
        parts = [motion, marking] + ([speech] if self.speech else [])
        _, (h, _) = self.lstm(torch.cat(parts, dim=-1))  # h: [1, B, disc_hidden]
        return self.drop(self.fc(h[-1])).squeeze(-1)  # [B] logits
