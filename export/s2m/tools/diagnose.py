"""Why a generator under-gestures and jumps at window seams: four measurements on the validation split.

    python -m s2m.tools.diagnose --checkpoint LABEL=runs/x/best.pt [...] [--out docs/results]

1. Probe: does the speech timing reach the decoder? Ridge regressions predict
   the speaker's beat train (Gaussian bumps, σ = 2 frames, on the energy-peak
   beats the behaviour model gestures on) from (a) the encoder's per-frame
   top-layer output and (b) the window summary h_T the paper's decoder starts
   from. R² on held-out windows.
2. Decoder free-running (as in inference) vs teacher-forced (the ground-truth
   previous frame as its input): L2 and the speakers' arm speed².
3. Each loss term's share of the generator's gradient (norms of the separate
   gradients, averaged over batches).
4. How far successive windows (hop 90) disagree on their 30 shared frames,
   before Algorithm 1 joins them.
Writes <out>/diagnosis.json and prints a Markdown summary.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import torch

from s2m import jsonfile, paths
from s2m.data.behavior import BehaviorConfig, find_beats
from s2m.data.dataset import Windows
from s2m.data.splits import load_blocks
from s2m.eval import metrics
from s2m.model import losses
from s2m.model.factory import load_generator
from s2m.model.s2mnet import Discriminator
from s2m.shared import contracts

REPO = paths.repo()
T = contracts.WINDOW
HOP = contracts.load("generator-io")["inferenceHop"]


def val_windows(blocks, step: int = 30):
    """Windows of the validation blocks every `step` frames: speech, marking, motion, speaker beat train."""
    S, M, Y, B = [], [], [], []
    for b in blocks:
        F = b.speech.shape[0]
        beat = np.zeros(F)
        for p in range(3):
            for f in find_beats(b.energy[:, p], b.marking[:, p], BehaviorConfig()):
                beat += np.exp(-0.5 * ((np.arange(F) - f) / 2.0) ** 2)
        for s in range(0, F - T + 1, step):
            (
                S.append(b.speech[s : s + T]),
                M.append(b.marking[s : s + T]),
                Y.append(b.motion[s : s + T]),
                B.append(beat[s : s + T]),
            )
    return (torch.from_numpy(np.stack(S)), torch.from_numpy(np.stack(M)), torch.from_numpy(np.stack(Y)), np.stack(B))


def _ridge_r2(X: np.ndarray, y: np.ndarray, lam: float = 1.0) -> float:
    n = X.shape[0] // 2
    mu, sd = X[:n].mean(0), X[:n].std(0) + 1e-6
    Xa = np.hstack([(X - mu) / sd, np.ones((X.shape[0], 1))])
    w = np.linalg.solve(Xa[:n].T @ Xa[:n] + lam * np.eye(Xa.shape[1]), Xa[:n].T @ y[:n])
    pred = Xa[n:] @ w
    return float(1 - ((y[n:] - pred) ** 2).sum() / ((y[n:] - y[n:].mean(0)) ** 2).sum())


def probe(g, S, M, beat) -> dict:
    with torch.no_grad():
        B_, T_, _ = S.shape
        x = g.fc(torch.cat([S, M], -1).reshape(B_ * T_, -1)).reshape(B_, T_, -1)
        enc, (h, _) = g.encoder(x)
    enc, h = enc.numpy(), h[-1].numpy()
    out = {}
    for lag in (0, 6):  # encoder output `lag` frames after the beat frame (what a lookahead gives)
        X = enc[:, lag:].reshape(-1, enc.shape[-1])
        out[f"per_frame_lag{lag}"] = _ridge_r2(X, beat[:, : T - lag].reshape(-1))
    out["window_summary"] = _ridge_r2(h, beat)  # h_T → the whole 120-frame beat train
    # reference: the raw speech features of frames t−6 … t+6 (what any per-frame context could offer at best, linearly)
    sp = S.numpy()
    idx = np.clip(np.arange(T)[:, None] + np.arange(-6, 7)[None, :], 0, T - 1)  # [T, 13]
    X = sp[:, idx].reshape(sp.shape[0] * T, -1)  # [B·T, 13·33]
    out["raw_features_pm6"] = _ridge_r2(X, beat.reshape(-1))
    return out


def _speaker_arm_speed2(y: np.ndarray, marking: np.ndarray) -> float:
    """Mean squared arm speed (normalised units per frame) of whoever is marked as speaking; y [B, T, 132]."""
    C = contracts.CHANNELS
    v = [(np.diff(y[..., C * p + metrics.ARM], axis=1) ** 2).sum(-1)[marking[:, 1:, p] > 0.5] for p in range(3)]
    return float(np.concatenate(v).mean())


def free_vs_teacher(g, S, M, Y) -> dict:
    arm = np.concatenate([contracts.CHANNELS * p + metrics.ARM for p in range(3)])
    y_true, m = Y.numpy(), M.numpy()
    res = {}
    with torch.no_grad():
        for name, kw in (("free", {}), ("teacher", {"teacher": Y})):
            y = g(S, M, **kw).numpy()
            res[name] = {
                "l2": float(((y - y_true) ** 2).mean()),
                "l2_arms": float(((y - y_true)[..., arm] ** 2).mean()),
                "speaker_arm_speed2": _speaker_arm_speed2(y, m),
            }
    res["ground_truth_speaker_arm_speed2"] = _speaker_arm_speed2(y_true, m)
    return res


def gradient_shares(ck, g, data: Windows, batches: int = 4, seed: int = 0) -> dict:
    from s2m.model.config import ModelConfig

    tc = ck["config"]["train"]
    mc = ModelConfig.from_dict(ck["config"]["model"])
    D = Discriminator(mc)
    D.load_state_dict(ck["discriminator"])
    D.eval()
    g.train()
    rng = np.random.default_rng(seed)
    params = [p for p in g.parameters() if p.requires_grad]
    norms = {"adversarial": [], "kinematics (λk·Lk)": [], "velocity (λs·Ls)": [], "overlap (λo·Lo)": []}
    first, second = data.successor_pairs(HOP)
    for _ in range(batches):
        j = rng.integers(0, first.size, 32)
        s, m, y = data.batch(np.concatenate([first[j], second[j]]))
        y_hat = g(s, m)
        terms = {
            "adversarial": losses.adversarial(D(y_hat, m, s), True),
            "kinematics (λk·Lk)": tc["lambda_k"] * losses.kinematics_loss(y, y_hat, m, tc["alpha"]),
            "velocity (λs·Ls)": tc["lambda_s"] * losses.velocity_loss(y, y_hat, m, tc["alpha_s"]),
            "overlap (λo·Lo)": tc.get("overlap_weight", 0.0) * ((y_hat[:32, -30:] - y_hat[32:, :30]) ** 2).mean(),
        }
        for k, v in terms.items():
            if not v.requires_grad:
                norms[k].append(0.0)
                continue
            gr = torch.autograd.grad(v, params, retain_graph=True, allow_unused=True)
            norms[k].append(float(torch.sqrt(sum((x**2).sum() for x in gr if x is not None))))
    g.eval()
    mean = {k: float(np.mean(v)) for k, v in norms.items()}
    tot = sum(mean.values())
    return {k: {"grad_norm": v, "share": v / tot} for k, v in mean.items()}


def overlap_disagreement(g, blocks) -> dict:
    arm = np.concatenate([contracts.CHANNELS * p + metrics.ARM for p in range(3)])
    d_all, d_arm = [], []
    for b in blocks:
        F = b.speech.shape[0]
        starts = list(range(0, F - T + 1, HOP))
        if len(starts) < 2:
            continue
        idx = np.array(starts)[:, None] + np.arange(T)
        with torch.no_grad():
            y = g(torch.from_numpy(b.speech[idx]), torch.from_numpy(b.marking[idx])).numpy()
        a, c = y[:-1, HOP:], y[1:, : T - HOP]
        d_all.append(((a - c) ** 2).mean())
        d_arm.append(((a - c)[..., arm] ** 2).mean())
    return {"mse_shared_frames": float(np.mean(d_all)), "mse_shared_frames_arms": float(np.mean(d_arm))}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m s2m.tools.diagnose", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--checkpoint", action="append", required=True, metavar="LABEL=CKPT")
    ap.add_argument("--data", type=Path, default=REPO / "data" / "samples")
    ap.add_argument("--sessions", type=Path, default=REPO / "data" / "sessions")
    ap.add_argument("--out", type=Path, default=REPO / "docs" / "results")
    a = ap.parse_args(argv)
    torch.manual_seed(0)
    torch.set_num_threads(1)
    blocks, _ = load_blocks(a.data, "val", a.sessions)
    S, M, Y, beat = val_windows(blocks)
    train = Windows(a.data, "train")
    out = {}
    for spec in a.checkpoint:
        label, path = spec.split("=", 1)
        ck = torch.load(path, map_location="cpu", weights_only=False)
        g = load_generator(ck)
        r = {"step": ck["step"]}
        if hasattr(g, "encoder"):
            r["probe_r2"] = probe(g, S, M, beat)
            r["decoder"] = free_vs_teacher(g, S, M, Y)
        r["gradients"] = gradient_shares(ck, g, train)
        r["overlap"] = overlap_disagreement(g, blocks)
        out[label] = r
        print(f"## {label} (step {ck['step']})\n{json.dumps(r, indent=1)}")
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "diagnosis.json").write_text(jsonfile.dumps(out, indent=1))
    print("\n".join(markdown(out)))
    return 0


def markdown(out: dict) -> list[str]:
    """The four measurements as Markdown tables (pasted into docs/results/diagnosis.md)."""

    def table(head: str, key: str, cells, label=lambda k, r: k) -> list[str]:
        rows = [f"| {label(k, r)} | " + " | ".join(cells(r[key])) + " |" for k, r in out.items() if key in r]
        return [head, "|---" * (head.count("|") - 1) + "|", *rows, ""]

    L = table(
        "| model (step) | R² per-frame encoder output, lag 0 | lag 6 | window summary h_T | raw features ±6 frames |",
        "probe_r2",
        lambda p: [
            f"{p['per_frame_lag0']:.3f}",
            f"{p['per_frame_lag6']:.3f}",
            f"{p['window_summary']:.3f}",
            f"{p['raw_features_pm6']:.3f}",
        ],
        label=lambda k, r: f"{k} ({r['step']})",
    )
    L += table(
        "| model | L2 free-running | L2 teacher-forced | speakers' arm speed² free | teacher-forced | ground truth |",
        "decoder",
        lambda d: [
            f"{d['free']['l2']:.4f}",
            f"{d['teacher']['l2']:.4f}",
            f"{d['free']['speaker_arm_speed2']:.2e}",
            f"{d['teacher']['speaker_arm_speed2']:.2e}",
            f"{d['ground_truth_speaker_arm_speed2']:.2e}",
        ],
    )
    terms = list(next(iter(out.values()))["gradients"])
    L += table(
        "| model | " + " | ".join(f"{t} share (norm)" for t in terms) + " |",
        "gradients",
        lambda gr: [f"{gr[t]['share']:.2%} ({gr[t]['grad_norm']:.3g})" for t in terms],
    )
    L += table(
        "| model | MSE of successive windows on their 30 shared frames (normalised) | arms only |",
        "overlap",
        lambda o: [f"{o['mse_shared_frames']:.5f}", f"{o['mse_shared_frames_arms']:.5f}"],
    )
    return L


if __name__ == "__main__":
    raise SystemExit(main())
