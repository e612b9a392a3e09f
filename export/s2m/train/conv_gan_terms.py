"""The loss terms of s2m.train.conv_gan that compare generated windows with the ground truth's: arm speeds, the
per-role moments, the body and look masks, the token targets. Shapes: B batch, T = 120 frames, K = 132 channels."""

from __future__ import annotations

import torch

from s2m.model.conv_gan import ARM, CH, arm_index
from s2m.shared import contracts

T = contracts.WINDOW
P = contracts.MARKING_DIM
LOOK_JOINTS = ("gaze", "head", "neck")


def speeds(y: torch.Tensor) -> torch.Tensor:
    """y [B, T, K] → per-frame speed of every arm joint [B, T−1, P·6] (normalised units per frame)."""
    B = y.shape[0]
    v = torch.diff(y[:, :, arm_index()], dim=1).reshape(B, T - 1, P * len(ARM) // 3, 3)
    return torch.sqrt((v**2).sum(-1) + 1e-8)


def moments(y_hat: torch.Tensor, y: torch.Tensor, marking: torch.Tensor, listen_std: bool = True) -> torch.Tensor:
    """Mean |Δ| of each interlocutor's per-channel mean and std of poses and velocities, over the batch's frames where
    they speak and, separately, where they listen (there the std only when listen_std): the first two moments the
    Fréchet distances compare, per role."""
    terms = []
    for a, b in ((y_hat, y), (torch.diff(y_hat, dim=1) * 10.0, torch.diff(y, dim=1) * 10.0)):
        n = a.shape[1]
        for p in range(P):
            ch = slice(CH * p, CH * (p + 1))
            speaking = marking[:, :n, p] > 0.5
            for mask, with_std in ((speaking, True), (~speaking, listen_std)):
                if int(mask.sum()) < 16:
                    continue
                xa, xb = a[:, :, ch][mask], b[:, :, ch][mask]  # [N, 44]
                t = (xa.mean(0) - xb.mean(0)).abs().mean()
                terms.append(t + (xa.std(0) - xb.std(0)).abs().mean() if with_std else t)
    return torch.stack(terms).mean() if terms else y.new_zeros(())


def body_mask() -> torch.Tensor:
    m = torch.ones(contracts.MOTION_DIM)
    m[arm_index()] = 0.0
    return m


def look_mask() -> torch.Tensor:
    """1 on the channels that aim a look most (eyes, head, neck: s2m.shared.geometry's chain above the torso)."""
    look = [n.split(".")[0] in LOOK_JOINTS for n in contracts.channel_names()]
    return torch.tensor(look * P, dtype=torch.float32)


def snippet_targets(y: torch.Tensor, cb: torch.Tensor, snippet: int) -> torch.Tensor:
    """Ground truth y [B, T, K] → nearest codeword of each interlocutor's snippet at each position [B, P, n]."""
    H = snippet // 2
    B = y.shape[0]
    arms = y[:, :, arm_index()].reshape(B, T, P, len(ARM))
    pad = torch.cat([arms[:, :1].expand(B, H, P, len(ARM)), arms, arms[:, -1:].expand(B, H, P, len(ARM))], 1)
    snips = pad.unfold(1, snippet, H)  # [B, n, P, 18, snippet]
    x = snips.permute(0, 2, 1, 4, 3).reshape(-1, snippet * len(ARM))  # [B·P·n, L·18]
    c = cb.reshape(cb.shape[0], -1)
    d = (x**2).sum(1, keepdim=True) - 2 * x @ c.T + (c**2).sum(1)[None]
    return d.argmin(1).reshape(B, P, -1)
