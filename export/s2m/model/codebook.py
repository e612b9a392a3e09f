"""The motion-token codebook of the `tokens` generator: k-means over the training split's arm snippets.

A snippet is one interlocutor's 18 arm channels (normalised) over `snippet` frames. Snippets are taken at every
snippet/2 frames of every training window, for each interlocutor; k-means++ seeding and Lloyd iterations in
float64 numpy, seeded, so the same corpus gives the same codebook.

Velocity-aware: the clustering sees each snippet's frame-to-frame differences too, weighted by VELOCITY_WEIGHT.
On poses alone a cluster mixes snippets that pass the same poses in different directions, and its centroid (their
mean) barely moves: a codebook fitted that way gave speaking arms 0.07–0.09× the ground truth's median speed²
(docs/results/head-to-head.md). Differences are linear in the snippet, so a centroid's own differences are its
members' mean differences; grouping by them keeps each codeword's motion.
"""

from __future__ import annotations

import numpy as np

from s2m.model.conv_gan import arm_index

MAX_SNIPPETS = 60_000  # k-means sample (drawn at random from all snippets)
VELOCITY_WEIGHT = 4.0  # weight of the snippets' frame differences in the clustering distance


def arm_snippets(motion: np.ndarray, starts: np.ndarray, frames: int, snippet: int) -> np.ndarray:
    """Every interlocutor's arm snippets in the windows that start at `starts` → [N, snippet, 18]."""
    hop = snippet // 2
    offs = np.arange(0, frames - snippet + 1, hop)
    rows = (starts[:, None] + offs[None, :]).reshape(-1)[:, None] + np.arange(snippet)  # [S, snippet]
    out = [np.asarray(motion[rows][:, :, arm_index(p)], np.float32) for p in range(3)]
    return np.concatenate(out)


def kmeans(x: np.ndarray, k: int, seed: int = 0, iters: int = 30) -> tuple[np.ndarray, float]:
    """x [N, D] → (centroids [k, D], mean squared distance to the nearest centroid)."""
    rng = np.random.default_rng(seed)
    x = x.astype(np.float64)
    sq = (x**2).sum(1)
    c = [x[rng.integers(len(x))]]
    d2 = ((x - c[0]) ** 2).sum(1)
    for _ in range(1, k):  # k-means++ seeding
        c.append(x[rng.choice(len(x), p=d2 / d2.sum())])
        d2 = np.minimum(d2, ((x - c[-1]) ** 2).sum(1))
    c = np.stack(c)
    for _ in range(iters):
        lab = np.argmin(sq[:, None] - 2 * x @ c.T + (c**2).sum(1)[None], axis=1)
        for j in range(k):
            m = lab == j
            c[j] = x[m].mean(0) if m.any() else x[rng.integers(len(x))]
    dist = sq[:, None] - 2 * x @ c.T + (c**2).sum(1)[None]
    return c, float(np.maximum(dist.min(1), 0).mean())


def fit(motion: np.ndarray, starts: np.ndarray, frames: int, snippet: int, k: int, seed: int = 0) -> np.ndarray:
    """The codebook [k, snippet, 18] of the training split."""
    s = arm_snippets(motion, starts, frames, snippet)
    rng = np.random.default_rng(seed)
    if len(s) > MAX_SNIPPETS:
        s = s[rng.choice(len(s), MAX_SNIPPETS, replace=False)]
    feats = np.concatenate([s.reshape(len(s), -1), VELOCITY_WEIGHT * np.diff(s, axis=1).reshape(len(s), -1)], 1)
    c, err = kmeans(feats, k, seed)
    print(f"codebook: {k} codewords from {len(s)} arm snippets of {snippet} frames, mean sq. error {err:.5f}")
    return c[:, : snippet * s.shape[2]].reshape(k, snippet, -1).astype(np.float32)
