"""The statistics of paired-comparison studies: per-contrast tests, Holm, Bradley–Terry, position bias, power and
the participants a study needs.

Every function takes the tidy rows of s2m.study.export (one per answered trial) of the included participants.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import stats as st


def contrast_counts(rows: list[dict], a: str, b: str) -> dict:
    """Win/tie/loss of a against b, in total and per participant (in the order of first appearance)."""
    per: dict[int, list[int]] = {}
    for r in rows:
        if r["kind"] != "pair" or {r["a"], r["b"]} != {a, b}:
            continue
        w = per.setdefault(r["participant"], [0, 0, 0])  # a wins, ties, b wins
        w[0 if r["winner"] == a else 1 if r["winner"] == "tie" else 2] += 1
    m = np.array(list(per.values()), float).reshape(-1, 3)
    return {
        "a": a,
        "b": b,
        "wins": int(m[:, 0].sum()),
        "ties": int(m[:, 1].sum()),
        "losses": int(m[:, 2].sum()),
        "perParticipant": m,
        "participants": len(per),
    }


def tests(c: dict) -> dict:
    """The paper's two-tailed paired t-test (per participant: times a chosen vs times b chosen), Wilcoxon
    signed-rank on the same differences (zero differences split between the signs), and a sign test with one vote
    per participant (the side they chose more often; even participants abstain), so that a participant with many
    trials weighs no more than one with few.

    A test that cannot be computed is NaN with the reason in `undefined`: fewer than two participants, or no variance
    (every participant's difference the same — t would be infinite)."""
    m = c["perParticipant"]
    d = m[:, 0] - m[:, 2] if len(m) else np.zeros(0)
    votes_a, votes_b = int((d > 0).sum()), int((d < 0).sum())
    out = {
        "t": math.nan,
        "df": max(0, len(m) - 1),
        "p_t": math.nan,
        "p_wilcoxon": math.nan,
        "p_sign": math.nan,
        "votes_a": votes_a,
        "votes_b": votes_b,
        "votes_even": int(len(d) - votes_a - votes_b),
        "mean_diff": float(d.mean()) if len(d) else math.nan,
        "effect_dz": math.nan,
        "undefined": None,
    }
    if votes_a + votes_b:
        out["p_sign"] = float(st.binomtest(votes_a, votes_a + votes_b, 0.5).pvalue)
    if len(m) < 2:
        out["undefined"] = f"{len(m)} participant(s) answered this contrast; the paired tests need at least 2"
        return out
    sd = d.std(ddof=1)
    if sd > 0:
        r = st.ttest_rel(m[:, 0], m[:, 2])
        out["t"], out["p_t"] = float(r.statistic), float(r.pvalue)
        out["effect_dz"] = float(d.mean() / sd)
    else:
        out["undefined"] = (
            f"every participant's difference is {d[0]:g} (no variance): the t-test is undefined, not infinitely "
            "significant"
        )
    if np.any(d != 0):
        out["p_wilcoxon"] = float(st.wilcoxon(d, zero_method="zsplit").pvalue)
    return out


def holm(pvalues: list[float]) -> list[float]:
    """Holm–Bonferroni adjusted p-values (NaN stays NaN)."""
    idx = [i for i, p in enumerate(pvalues) if not math.isnan(p)]
    order = sorted(idx, key=lambda i: pvalues[i])
    adj = [math.nan] * len(pvalues)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (len(order) - rank) * pvalues[i]))
        adj[i] = running
    return adj


def bradley_terry(rows: list[dict], conditions: list[str], iters: int = 500) -> np.ndarray:
    """Log-strengths (mean 0) by Hunter's MM algorithm; a tie counts half a win to each side. A small prior (one
    half-win each way between every pair) keeps them finite when a condition always wins or loses."""
    k = len(conditions)
    ix = {c: i for i, c in enumerate(conditions)}
    W = np.full((k, k), 0.5) - 0.5 * np.eye(k)  # W[i, j]: wins of i over j
    for r in rows:
        if r["kind"] != "pair":
            continue
        i, j = ix[r["left"]], ix[r["right"]]
        if r["winner"] == "tie":
            W[i, j] += 0.5
            W[j, i] += 0.5
        elif r["winner"] == r["left"]:
            W[i, j] += 1
        else:
            W[j, i] += 1
    N = W + W.T
    p = np.ones(k)
    for _ in range(iters):
        denom = (N / (p[:, None] + p[None, :])).sum(axis=1)
        p_new = W.sum(axis=1) / denom
        p_new /= np.exp(np.log(p_new).mean())
        if np.allclose(p_new, p, rtol=1e-10, atol=0):
            break
        p = p_new
    return np.log(p) - np.log(p).mean()


MIN_BOOTSTRAP_PARTICIPANTS = 5


def bt_bootstrap(
    rows: list[dict], conditions: list[str], n: int = 1000, seed: int = 0
) -> tuple[np.ndarray, str | None]:
    """95 % percentile intervals [k, 2] of the log-strengths, resampling participants (clusters) with replacement,
    and why they are undefined (NaN) if they are: fewer than MIN_BOOTSTRAP_PARTICIPANTS participants, or every
    resample alike (participants who all answered the same way: an interval of zero width says nothing)."""
    rng = np.random.default_rng(seed)
    by: dict[int, list[dict]] = {}
    for r in rows:
        by.setdefault(r["participant"], []).append(r)
    groups = list(by.values())
    undefined = np.full((len(conditions), 2), math.nan)
    if len(groups) < MIN_BOOTSTRAP_PARTICIPANTS:
        return undefined, f"{len(groups)} participant(s): a resampling interval needs {MIN_BOOTSTRAP_PARTICIPANTS}"
    draws = np.array(
        [
            bradley_terry([r for g in rng.integers(0, len(groups), len(groups)) for r in groups[g]], conditions, 200)
            for _ in range(n)
        ]
    )
    ci = np.percentile(draws, [2.5, 97.5], axis=0).T
    if np.any(ci[:, 1] - ci[:, 0] < 1e-9):
        return undefined, "every resample of the participants gives the same strengths (they all answered alike)"
    return ci, None


def position_bias(rows: list[dict]) -> dict:
    """Left chosen among the decided pair trials, against 0.5."""
    dec = [r for r in rows if r["kind"] == "pair" and r["chosen_side"] != "undecided"]
    left = sum(r["chosen_side"] == "left" for r in dec)
    p = float(st.binomtest(left, len(dec), 0.5).pvalue) if dec else math.nan
    return {"left": left, "decided": len(dec), "share": left / len(dec) if dec else math.nan, "p": p}


def power(
    participants: int, trials: int, prefer: float, ties: float, alpha: float, runs: int = 2000, seed: int = 0
) -> float:
    """Share of simulated studies in which the paired t-test finds the preference (two-tailed, p < alpha): each of
    `participants` answers `trials` pairs of the contrast, choosing the preferred condition with probability
    prefer·(1 − ties), the other (1 − prefer)·(1 − ties), undecided with probability ties. A study without variance
    (the t-test undefined, see tests) does not count as found."""
    if participants < 2:
        return 0.0
    rng = np.random.default_rng(seed)
    m = rng.multinomial(trials, [prefer * (1 - ties), ties, (1 - prefer) * (1 - ties)], size=(runs, participants))
    d = (m[..., 0] - m[..., 2]).astype(float)  # [runs, participants]
    sd = d.std(axis=1, ddof=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = d.mean(axis=1) / (sd / math.sqrt(participants))
    p = 2 * st.t.sf(np.abs(t), participants - 1)
    return float(np.mean((sd > 0) & (p < alpha)))


def participants_needed(
    trials: int, prefer: float, ties: float, alpha: float, target: float = 0.8, most: int = 2000, seed: int = 0
) -> int | None:
    """The fewest participants whose simulated power (see power) reaches target; None if more than `most`."""
    lo, hi = 1, 2
    while power(hi, trials, prefer, ties, alpha, runs=1000, seed=seed) < target:
        lo, hi = hi, hi * 2
        if hi > most:
            return None
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if power(mid, trials, prefer, ties, alpha, runs=1000, seed=seed) >= target:
            hi = mid
        else:
            lo = mid
    return hi
