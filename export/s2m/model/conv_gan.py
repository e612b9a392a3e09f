"""Non-regressive generators: a temporal-convolution trunk with two heads that do not average gestures.

Why a new structure. The paper's seq2seq trained with its objective is, in practice, an L2 regression (the L2 term
gives 76–97 % of the gradient, docs/results/diagnosis.md), and an L2 regression outputs the conditional mean: every
stochastic part of a gesture (when a stroke starts, which hand, how large) averages out and the arms drift slowly
around a rest pose. Both generators here keep the ONNX contract (speech [B, 120, 33], marking [B, 120, 3] →
motion [B, 120, 132] in [0, 1]) and are non-autoregressive: every frame is computed in parallel from the speech
around it (the diagnosis found the paper's decoder barely uses its own previous output), which is also what makes
them fast in WASM.

* ``conv-gan`` — the paper's cGAN made to work. The generator's arms are trained by a patch discriminator that sees
  the speech, the marking, the poses and their velocities (one logit per ~16-frame patch, so the adversarial term
  has a dense gradient), feature matching on that discriminator, and a direction-free speed-profile term
  (‖v_t‖ per joint is predictable from speech where the direction is not). L2 stays at full weight on gaze, head and
  torso (they are close to deterministic given the marking) and is lowered on the arms.
* ``tokens`` — discrete motion tokens. Each interlocutor's arms (18 channels) are cut into 10-frame snippets every
  5 frames; a k-means codebook of such snippets is fitted on the training split (s2m.model.codebook); the generator
  predicts one token per snippet with cross-entropy and, at inference, takes the argmax and overlap-adds the
  codewords with a periodic Hann window (two windows at hop L/2 sum to 1, so the result is continuous). A mode,
  not a mean: a codeword is one kind of stroke, not the average over strokes.

Shapes: B batch, T = 120 frames, W trunk width, K = 132 kinematic channels, P = 3 interlocutors.
"""

from __future__ import annotations

import math

import torch
from torch import nn

from s2m.model.config import ModelConfig
from s2m.shared import contracts

_LAYOUT = contracts.load("motion-layout")
_ARM = _LAYOUT["armChannels"]
CH = contracts.MOTION_DIM // contracts.MARKING_DIM  # 44 channels per interlocutor
ARM = list(range(_ARM["start"], _ARM["end"]))  # 18 arm channels within an interlocutor's 44


def arm_index(p: int | None = None) -> list[int]:
    """Arm channel indices of interlocutor p (all three when None) in the 132-channel layout."""
    ps = range(contracts.MARKING_DIM) if p is None else [p]
    return [CH * q + c for q in ps for c in ARM]


class ResBlock(nn.Module):
    """Dilated convolution → LeakyReLU → 1×1 convolution, added to the input. 'Same' padding, or causal (all of
    the padding on the past side: the output at t sees inputs ≤ t)."""

    def __init__(self, w: int, kernel: int, dilation: int, slope: float, causal: bool = False):
        super().__init__()
        reach = dilation * (kernel - 1)
        self.past = reach if causal else 0  # left padding applied in forward; 'same' padding lives in the conv
        self.conv = nn.Conv1d(w, w, kernel, padding=0 if causal else reach // 2, dilation=dilation)
        self.mix = nn.Conv1d(w, w, 1)
        self.act = nn.LeakyReLU(slope)

    def forward(self, x: torch.Tensor) -> torch.Tensor:  # [B, W, T'] → [B, W, T']
        h = self.act(x)
        if self.past:
            h = nn.functional.pad(h, (self.past, 0))
        return x + self.mix(self.act(self.conv(h)))


class Trunk(nn.Module):
    """speech ⊕ marking [B, T, 36] → features [B, W, T]: a stride-2 convolution to 15 fps, dilated residual blocks
    (dilations 1, 2, 4, … : the receptive field spans the whole window), nearest upsampling back to 30 fps and a
    full-rate convolution that restores the frame timing from the input itself (a skip).

    With ``causal`` (the live generator) every convolution is causal and the output at frame t sees the input up to
    frame t + ``lookahead`` and nothing later: live mode waits `lookahead` frames and takes the window's frame
    T − 1 − lookahead, which is computed exactly as any other frame (the window's last `lookahead` frames see the
    input's last frame repeated). Same weights and shapes as the 'same' trunk."""

    def __init__(self, c: ModelConfig):
        super().__init__()
        i, w = c.speech_dim + c.marking_dim + c.noise, c.conv_width
        self.noise = c.noise
        self.causal, self.ahead = c.causal, c.lookahead if c.causal else 0
        self.down = nn.Conv1d(i, w, 4, stride=2, padding=0 if c.causal else 1)
        self.blocks = nn.Sequential(
            *(ResBlock(w, 3, 2 ** (k % 6), c.leaky_slope, c.causal) for k in range(c.conv_layers))
        )
        self.direct = nn.Conv1d(i, w, 5, padding=0 if c.causal else 2)
        self.up = nn.Conv1d(w, w, 3, padding=0 if c.causal else 1)
        self.act = nn.LeakyReLU(c.leaky_slope)

    def forward(self, speech: torch.Tensor, marking: torch.Tensor, noise: torch.Tensor | None = None) -> torch.Tensor:
        if self.noise and not torch.jit.is_tracing() and (noise is None or noise.shape[-1] != self.noise):
            raise ValueError(f"this trunk takes {self.noise} noise channels (s2m.shared.noise); got {_shape(noise)}")
        parts = [speech, marking] + ([noise] if self.noise else [])
        x = torch.cat(parts, dim=-1).transpose(1, 2)  # [B, 36 + N, T]
        if self.causal:
            return self._causal(x)
        h = self.blocks(self.down(x))  # [B, W, T/2]
        h = torch.repeat_interleave(h, 2, dim=2)  # [B, W, T]
        return self.act(self.up(self.act(h + self.direct(x))))  # [B, W, T]

    def _causal(self, x: torch.Tensor) -> torch.Tensor:
        pad = nn.functional.pad
        T, A = x.shape[2], self.ahead
        x = pad(x, (0, A), mode="replicate") if A else x  # [B, 36, T + A]: the frames after the window
        # down: 15-fps frame j sees 30-fps frames 2j − 3 … 2j, so both 30-fps frames it covers see only their past
        h = self.blocks(self.down(pad(x, (3, 0))))  # [B, W, ⌈(T + A)/2⌉]
        h = torch.repeat_interleave(h, 2, dim=2)[:, :, : T + A]
        h = self.act(h + self.direct(pad(x, (4, 0))))
        return self.act(self.up(pad(h, (2, 0))))[:, :, A:]  # [B, W, T]: frame t from the input ≤ t + A


def _shape(t: torch.Tensor | None) -> str:
    return "none" if t is None else f"shape {list(t.shape)}"


class ConvGenerator(nn.Module):
    """The `conv-gan` generator: trunk → 1×1 → sigmoid, every channel. With ``noise`` channels it also takes the
    take's noise [B, T, N] (s2m.shared.noise): a sample of the motion, not a function of the speech alone."""

    def __init__(self, c: ModelConfig):
        super().__init__()
        self.c = c
        self.trunk = Trunk(c)
        self.head = nn.Conv1d(c.conv_width, c.motion_dim, 1)

    def forward(self, speech: torch.Tensor, marking: torch.Tensor, noise: torch.Tensor | None = None) -> torch.Tensor:
        return torch.sigmoid(self.head(self.trunk(speech, marking, noise))).transpose(1, 2)  # [B, T, K]


def hann(n: int) -> torch.Tensor:
    """Periodic Hann window of n samples: at hop n/2 two of them sum to exactly 1."""
    k = torch.arange(n, dtype=torch.float32)
    return 0.5 - 0.5 * torch.cos(2 * math.pi * k / n)


class TokenGenerator(nn.Module):
    """The `tokens` generator. Non-arm channels: trunk → 1×1 → sigmoid (regression). Arms: one token per
    interlocutor and snippet position; snippets of L = 2H frames start every H frames at −H, 0, H, …, T − H
    (T/H + 1 of them), the argmax codeword of each is Hann-windowed and overlap-added."""

    def __init__(self, c: ModelConfig):
        super().__init__()
        self.c = c
        self.H = c.snippet // 2
        self.n = c.frames // self.H + 1  # snippet positions per window (25)
        self.trunk = Trunk(c)
        self.head = nn.Conv1d(c.conv_width, c.motion_dim, 1)
        P = contracts.MARKING_DIM
        self.logits = nn.Conv1d(c.conv_width, P * c.codebook, 1)
        self.register_buffer("codebook", torch.zeros(c.codebook, c.snippet, len(ARM)))  # [C, L, 18] normalised
        self.register_buffer("window", hann(c.snippet))

    def token_logits(self, feat: torch.Tensor) -> torch.Tensor:
        """trunk features [B, W, T] → logits [B, P, n, C]: each snippet position pools the L frames it covers."""
        B = feat.shape[0]
        pad = nn.functional.pad(feat, (self.H, self.H), mode="replicate")  # [B, W, T + 2H]
        pooled = nn.functional.avg_pool1d(pad, self.c.snippet, self.H)  # [B, W, n]
        lg = self.logits(pooled)  # [B, P·C, n]
        return lg.reshape(B, contracts.MARKING_DIM, self.c.codebook, self.n).transpose(2, 3)

    def decode_tokens(self, tokens: torch.Tensor) -> torch.Tensor:
        """tokens [B, P, n] (long) → arms [B, T, P·18] by Hann overlap-add of the codewords."""
        B, P, n = tokens.shape
        H = self.H
        snip = self.codebook[tokens.reshape(-1)].reshape(B, P, n, 2 * H, len(ARM)) * self.window[:, None]
        blocks = snip[:, :, 1:, :H] + snip[:, :, :-1, H:]  # [B, P, n−1, H, 18]: block j = halves of snippets j+1, j
        arms = blocks.reshape(B, P, self.c.frames, len(ARM)).transpose(1, 2)  # [B, T, P, 18]
        return arms.reshape(B, self.c.frames, P * len(ARM))

    def forward(self, speech: torch.Tensor, marking: torch.Tensor) -> torch.Tensor:
        feat = self.trunk(speech, marking)
        base = torch.sigmoid(self.head(feat)).transpose(1, 2)  # [B, T, K]
        arms = self.decode_tokens(self.token_logits(feat).argmax(dim=-1))  # [B, T, P·18]
        return self.compose(base, arms)

    def compose(self, base: torch.Tensor, arms: torch.Tensor) -> torch.Tensor:
        """base [B, T, K] with each interlocutor's arm channels (the last 18 of their 44) taken from arms."""
        a0, n = ARM[0], len(ARM)
        parts = []
        for p in range(contracts.MARKING_DIM):
            parts += [
                base[:, :, CH * p : CH * p + a0],
                arms[:, :, n * p : n * (p + 1)],
                base[:, :, CH * p + a0 + n : CH * (p + 1)],
            ]
        return torch.cat(parts, dim=-1)  # [B, T, K]


class PatchDiscriminator(nn.Module):
    """Conditioned two-scale discriminator: poses ⊕ velocities ⊕ speech ⊕ marking [B, T, 2K + 36] → one logit per
    patch (three stride-2 convolutions: ~40-frame receptive fields, the strokes) and one for the whole window (the
    mean of the last features: where the hands are over a phrase), [B, T/8 + 1]; and its hidden features for feature
    matching."""

    def __init__(self, c: ModelConfig):
        super().__init__()
        i, w = 2 * c.motion_dim + c.speech_dim + c.marking_dim, c.disc_hidden
        self.layers = nn.ModuleList(
            [
                nn.Conv1d(i, w, 5, padding=2),
                nn.Conv1d(w, w, 4, stride=2, padding=1),
                nn.Conv1d(w, w, 4, stride=2, padding=1),
                nn.Conv1d(w, w, 4, stride=2, padding=1),
            ]
        )
        self.out = nn.Conv1d(w, 1, 3, padding=1)
        self.whole = nn.Linear(w, 1)
        self.act = nn.LeakyReLU(0.2)

    def forward(
        self, motion: torch.Tensor, marking: torch.Tensor, speech: torch.Tensor
    ) -> tuple[torch.Tensor, list[torch.Tensor]]:
        vel = torch.diff(motion, dim=1, prepend=motion[:, :1]) * 10.0  # velocities on the poses' scale
        x = torch.cat([motion, vel, speech, marking], dim=-1).transpose(1, 2)  # [B, 2K + 36, T]
        feats = []
        for layer in self.layers:
            x = self.act(layer(x))
            feats.append(x)
        patches = self.out(x).squeeze(1)  # [B, T/8]
        return torch.cat([patches, self.whole(x.mean(dim=2))], dim=1), feats  # [B, T/8 + 1], hidden features


__all__ = ["ConvGenerator", "TokenGenerator", "PatchDiscriminator", "Trunk", "arm_index", "hann"]
