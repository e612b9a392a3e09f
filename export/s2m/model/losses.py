"""The paper's objective (section 6) with our reading of its norms.

* Weights w (Eq. 2) and ws (Eq. 3): α (αs) on the arm channels N_A of the
  interlocutor marked as speaking at that frame, 1 elsewhere.
* L_k: the mean over elements of (w ⊙ (Y − Ŷ))² — the "L2 sense" of Eq. 2 taken
  as a mean squared error, which puts λk = 300 on the scale of the
  adversarial term (a sum-of-squares norm would outweigh it ×10⁴).
* L_s: the mean over elements of |ws ⊙ (dY − dŶ)| with d the frame-to-frame
  difference (weights of the later frame).
* Adversarial: the non-saturating cGAN loss with logits (BCE).
"""

from __future__ import annotations

import torch
import torch.nn.functional as F

from s2m.shared import contracts

_ARM = contracts.load("motion-layout")["armChannels"]


def channel_weights(marking: torch.Tensor, alpha: float) -> torch.Tensor:
    """marking [B, T, 3] → weights [B, T, 132]: α on the speaking interlocutor's arm channels."""
    B, T, P = marking.shape
    arm = torch.zeros(contracts.MOTION_DIM // P)
    arm[_ARM["start"] : _ARM["end"]] = 1.0
    per = marking.unsqueeze(-1) * arm  # [B, T, 3, 44]
    return (1.0 + (alpha - 1.0) * per).reshape(B, T, contracts.MOTION_DIM)  # [B, T, 132]


def kinematics_loss(y: torch.Tensor, y_hat: torch.Tensor, marking: torch.Tensor, alpha: float) -> torch.Tensor:
    w = channel_weights(marking, alpha)
    return ((w * (y - y_hat)) ** 2).mean()


def velocity_loss(y: torch.Tensor, y_hat: torch.Tensor, marking: torch.Tensor, alpha_s: float) -> torch.Tensor:
    ws = channel_weights(marking[:, 1:], alpha_s)
    return (ws * ((y[:, 1:] - y[:, :-1]) - (y_hat[:, 1:] - y_hat[:, :-1]))).abs().mean()


def adversarial(logits: torch.Tensor, real: bool) -> torch.Tensor:
    return F.binary_cross_entropy_with_logits(logits, torch.full_like(logits, 1.0 if real else 0.0))
