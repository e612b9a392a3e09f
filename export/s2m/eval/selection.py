"""Checkpoint selection on the validation split (the test split is only for the report).

Criterion, and why. L2 alone picks the motion nearest the mean: on this corpus
the L2-best checkpoints are the stillest ones (measured: the epoch-3 checkpoint
had the best L2 and arms 100× too still). What the product needs is motion
whose poses and dynamics are distributed like the ground truth's, while still
tracking it. So the score is the sum of the two Fréchet distances (poses,
velocities) each divided by the mean-pose baseline's on the same blocks, and a
checkpoint qualifies only while its L2 stays below the mean pose's (otherwise
it is noise shaped like motion). Lower is better; non-qualifying checkpoints
rank after every qualifying one, by L2.

The Fréchet distances alone still let a near-still model score well (measured: an earlier bundled model's speaking arms
moved 20–40× slower than the ground truth's while its Fréchet sum fell). So the criterion also adds, where the
scores have them, |ln r| for the speaking arms' median speed² ratio and pose-std ratio to the ground truth's
(s2m.eval.arms; 0 when equal, +3.5 at 0.03×), and 1 − corr/corr_truth (floored at 0) for the speech–arm acceleration
correlation: a model that does not move, or moves without the speech, cannot win. And it adds |ln r| of the
speaker/listener arm-energy ratio to the ground truth's: a generator that matches the poses' spread by moving the
listeners with the speaker's voice (measured: a moment term on every role took the ratio from 14.5 to 5.5 against the
ground truth's 14) loses what it gained. Last, |ln r| of the listeners' gaze latency (the p95 of the time from a
change of speaker until both listeners look at the new one, s2m.tools.live_baseline's measure; a turn never looked at
within 5 s counts as 5 s) to the ground truth's: a body fitted closely on average can still turn late (measured: the
bundled model's listeners p95 633 ms against the ground truth's 333 on the validation split at an equal score
without this term), and listeners who attend are half of what a viewer sees.
"""

from __future__ import annotations

import numpy as np

from s2m.eval import arms, metrics
from s2m.eval.metrics import gaze_latency_ms, turn_changes
from s2m.shared import contracts
from s2m.shared.generate import run_windows
from s2m.shared.marking import segments_from_frames

POST = contracts.load("model-meta")["post"]
IO = contracts.load("generator-io")
NORM_MD = {
    "io": {"windowFrames": contracts.WINDOW, "inferenceHop": IO["inferenceHop"]},
    "post": POST,
    "motionRange": {"min": [0.0] * contracts.MOTION_DIM, "max": [1.0] * contracts.MOTION_DIM},
}


def generate_blocks(gen, blocks, post: dict | None = None, take: int = 0, io: dict | None = None) -> list[np.ndarray]:
    """The app's pipeline (windows 120/90, the join, Savitzky–Golay) on each block → normalised motion [F, 132].
    post: the model's post-processing (its metadata's `post`); default the contract's (Algorithm 1). take: the noise
    seed of a generator with a noise input (s2m.shared.generate.run_windows). io: the model's windowing (its
    metadata's `io`: window and hop); default the contract's."""
    md = {**NORM_MD, "post": post or POST, "io": io or NORM_MD["io"]}
    return [run_windows(gen, b.speech, b.marking, md, take=take) for b in blocks]


def scores(outs: list[np.ndarray], blocks, lo: np.ndarray, hi: np.ndarray) -> dict:
    span = hi - lo
    P = np.concatenate([lo + y * span for y in outs])
    G = np.concatenate([lo + b.motion * span for b in blocks])
    V = np.concatenate([np.diff(lo + y * span, axis=0) for y in outs])
    Vg = np.concatenate([np.diff(lo + b.motion * span, axis=0) for b in blocks])
    ratio = np.nanmean(
        [metrics.speaker_listener_energy_ratio(lo + y * span, b.marking) for y, b in zip(outs, blocks, strict=True)]
    )
    truth = np.nanmean([metrics.speaker_listener_energy_ratio(lo + b.motion * span, b.marking) for b in blocks])
    out = {
        "l2": float(np.mean([((y - b.motion) ** 2).mean() for y, b in zip(outs, blocks, strict=True)])),
        "fd_pose": metrics.frechet(P, G),
        "fd_vel": metrics.frechet(V, Vg),
        "energy_ratio": float(ratio),
        "energy_ratio_truth": float(truth),
    }
    return {**out, **speaking_arm_scores(outs, blocks, lo, hi), **listener_gaze_scores(outs, blocks, lo, hi)}


NEVER_MS = 5000.0  # a turn whose listeners never both look at the new speaker within 5 s


def _gaze_p95(motions: list[np.ndarray], blocks) -> float | None:
    ms: list[float] = []
    for m, b in zip(motions, blocks, strict=True):
        v, never = gaze_latency_ms(m, turn_changes(segments_from_frames(b.marking)))
        ms += v + [NEVER_MS] * never
    return float(np.percentile(ms, 95)) if ms else None


def listener_gaze_scores(outs: list[np.ndarray], blocks, lo: np.ndarray, hi: np.ndarray) -> dict:
    """p95 ms from each change of speaker until both listeners look at the new one, the model's and the truth's."""
    span = hi - lo
    return {
        "gaze_p95": _gaze_p95([lo + y * span for y in outs], blocks),
        "gaze_p95_truth": _gaze_p95([lo + b.motion * span for b in blocks], blocks),
    }


def _geo_mean(xs) -> float | None:
    xs = [max(x, 1e-3) for x in xs if x is not None]
    return float(np.exp(np.mean(np.log(xs)))) if xs else None


def speaking_arm_scores(outs: list[np.ndarray], blocks, lo: np.ndarray, hi: np.ndarray) -> dict:
    """Speaking arms against the ground truth's (s2m.eval.arms), per interlocutor pooled over the blocks: speed² and
    pose-std ratios (geometric mean over interlocutors), and the mean speech–arm correlation of each."""
    span = hi - lo
    energy = [b.energy for b in blocks]
    mod = [arms.speaking_arms(lo + y * span, b.marking, e) for y, b, e in zip(outs, blocks, energy, strict=True)]
    gt = [arms.speaking_arms(lo + b.motion * span, b.marking, e) for b, e in zip(blocks, energy, strict=True)]
    out = {
        "arm_speed_ratio": _geo_mean(arms.ratio_to(arms.pooled(mod, "speed2"), arms.pooled(gt, "speed2"))),
        "arm_std_ratio": _geo_mean(arms.ratio_to(arms.pooled(mod, "pose_std"), arms.pooled(gt, "pose_std"))),
    }
    cm, cg = [c for c in arms.pooled(mod, "corr") if c is not None], arms.pooled(gt, "corr")
    if cm and any(c is not None for c in cg):
        out["arm_corr"] = float(np.mean(cm))
        out["arm_corr_truth"] = float(np.mean([c for c in cg if c is not None]))
    return out


def mean_pose_reference(blocks, mean: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> dict:
    return scores([np.broadcast_to(mean, b.motion.shape).astype(np.float32) for b in blocks], blocks, lo, hi)


def criterion(s: dict, ref: dict) -> float:
    if s["l2"] >= ref["l2"]:
        return 1e6 + s["l2"]
    c = s["fd_pose"] / ref["fd_pose"] + s["fd_vel"] / ref["fd_vel"]
    for k in ("arm_speed_ratio", "arm_std_ratio"):
        if s.get(k) is not None:
            c += abs(float(np.log(max(s[k], 1e-3))))
    if s.get("arm_corr") is not None and s.get("arm_corr_truth"):
        c += max(0.0, 1.0 - s["arm_corr"] / s["arm_corr_truth"])
    er, et = s.get("energy_ratio"), s.get("energy_ratio_truth")
    if er is not None and et and np.isfinite(er) and np.isfinite(et):  # a block with no lone speaker gives nan
        c += abs(float(np.log(max(er, 1e-3) / et)))
    g, gt = s.get("gaze_p95"), s.get("gaze_p95_truth")
    if g is not None and gt:
        c += abs(float(np.log(max(g, 1.0) / gt)))
    return c
