"""Critically damped smoothing shared by the behavior model's modules."""

from __future__ import annotations

import math

import numpy as np
from scipy.signal import lfilter, lfilter_zi

from s2m.shared import contracts

FPS = contracts.FPS


def smooth(x: np.ndarray, tau_s: float) -> np.ndarray:
    """Critically damped second-order smoothing (two first-order lags of time constant tau_s) along axis 0."""
    a = 1.0 - math.exp(-1.0 / (FPS * tau_s))
    b, den = [a], [1.0, -(1.0 - a)]
    zi = lfilter_zi(b, den)
    y = x
    for _ in range(2):
        y = (
            lfilter(b, den, y, axis=0, zi=zi * y[0])[0]
            if y.ndim == 1
            else np.stack([lfilter(b, den, y[:, i], zi=zi * y[0, i])[0] for i in range(y.shape[1])], axis=1)
        )
    return y
