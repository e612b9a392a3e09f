"""Reference methods for the evaluation: mean pose, a random real clip with the same marking,
nearest neighbour by speech.

Each is a generator function gen(speech [B, 120, 33], marking [B, 120, 3]) → normalised motion [B, 120, 132],
built from the training split only.
"""

from __future__ import annotations

import numpy as np

from s2m.data.dataset import Windows
from s2m.shared import contracts

T = contracts.WINDOW


class Baselines:
    def __init__(self, train: Windows, seed: int = 0):
        self.train = train
        self.rng = np.random.default_rng(seed)
        self.mean = np.asarray(train.motion).mean(0)
        sub = train.starts[:: max(1, len(train) // 4000)]
        rows = sub[:, None] + np.arange(T)[None, :]
        self.sub = sub
        self.sp = np.asarray(train.speech)[rows].reshape(len(sub), -1)  # [N, T·33]
        self.mk = np.asarray(train.marking)[rows]  # [N, T, 3]

    def mean_pose(self, s, m):
        return np.broadcast_to(self.mean, (s.shape[0], T, contracts.MOTION_DIM)).copy()

    def _clip(self, i):
        r = self.sub[i] + np.arange(T)
        return np.asarray(self.train.motion)[r]

    def random_same_marking(self, s, m):
        out = []
        for b in range(s.shape[0]):
            d = np.abs(self.mk - m[b][None]).sum(axis=(1, 2))
            best = np.nonzero(d <= d.min() + 1e-6)[0]
            out.append(self._clip(int(self.rng.choice(best))))
        return np.stack(out)

    def nearest_speech(self, s, m):
        q = s.reshape(s.shape[0], -1)
        d = (q**2).sum(1)[:, None] - 2 * q @ self.sp.T + (self.sp**2).sum(1)[None, :]
        return np.stack([self._clip(int(i)) for i in d.argmin(1)])
