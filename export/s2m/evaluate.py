"""Evaluate S2M-Net on the held-out split against baselines and ablations.

    python -m s2m.evaluate --checkpoint runs/small/ckpt.pt [--ablation NAME=ckpt ...] [--out docs/results]

Each test block (the last 10 % of every session, never seen in training) is
generated as the app does — windows of 120 every 90, Algorithm 1, Savitzky–
Golay — and compared with the ground truth. Writes <out>/README.md (tables),
<out>/metrics.json and plots.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
import torch

from . import contracts, metrics, post
from .config import ModelConfig
from .data.behavior import energy_db, find_beats, BehaviorConfig
from .dataset import Windows
from .generate import run_windows
from .model import Generator

REPO = Path(__file__).resolve().parents[2]
POST = contracts.load("model-meta")["post"]
T = contracts.WINDOW
HOP = contracts.load("generator-io")["inferenceHop"]


def load_checkpoint(path: Path):
    ck = torch.load(path, map_location="cpu", weights_only=False)
    g = Generator(ModelConfig.from_dict(ck["config"]["model"]), use_transform=ck["config"].get("use_transform", True))
    g.load_state_dict(ck["generator"])
    g.eval()

    def gen(s, m):
        with torch.no_grad():
            return g(torch.from_numpy(s), torch.from_numpy(m)).numpy()
    return gen, ck


def test_blocks(data: Path, sessions: Path):
    """Per session: (name, normalised speech, marking, normalised motion, mix energy dB) of the test block."""
    stats = json.loads((data / "stats.json").read_text())
    te = Windows(data, "test")
    blocks, off = [], 0
    for s in stats["sessions"]:
        n = s["frames"]
        boundary = int(round(n * (1.0 - stats["test_fraction"])))
        m = n - boundary
        e = None
        mix = sessions / s["session"] / "mix.wav"
        if mix.exists():
            from .audio import load as load_audio
            e = energy_db(load_audio(mix), n)[boundary:]
        blocks.append((s["session"], np.asarray(te.speech[off:off + m]), np.asarray(te.marking[off:off + m]),
                       np.asarray(te.motion[off:off + m]), e))
        off += m
    return blocks, stats


def _md(stats) -> dict:
    return {"io": {"windowFrames": T, "inferenceHop": HOP}, "post": POST,
            "motionRange": {"min": [0.0] * 132, "max": [1.0] * 132}}  # normalised output: denormalise later


class Baselines:
    def __init__(self, train: Windows, seed: int = 0):
        self.train = train
        self.rng = np.random.default_rng(seed)
        self.mean = np.asarray(train.motion).mean(0)
        sub = train.starts[:: max(1, len(train) // 4000)]
        rows = sub[:, None] + np.arange(T)[None, :]
        self.sub = sub
        self.sp = np.asarray(train.speech)[rows].reshape(len(sub), -1)            # [N, T·33]
        self.mk = np.asarray(train.marking)[rows]                                  # [N, T, 3]

    def mean_pose(self, s, m):
        return np.broadcast_to(self.mean, (s.shape[0], T, 132)).copy()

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
        d = (q ** 2).sum(1)[:, None] - 2 * q @ self.sp.T + (self.sp ** 2).sum(1)[None, :]
        return np.stack([self._clip(int(i)) for i in d.argmin(1)])


def evaluate_method(gen, blocks, lo, hi) -> dict:
    span = hi - lo
    res = {"l2": [], "vel_l1_deg": [], "poses_gt": [], "poses": [], "vel_gt": [], "vel": [], "acc": [], "jerk": [],
           "gaze": [], "gaze_gt": [], "ratio": [], "ratio_gt": [], "beat": [], "beat_gt": [], "beat_chance": []}
    seams = {}
    for name, sp, mk, mo, e in blocks:
        y = run_windows(gen, sp, mk, _md(None))                       # normalised [F, 132]
        deg_hat, deg = lo + y * span, lo + mo * span
        res["l2"].append(float(((y - mo) ** 2).mean()))
        res["vel_l1_deg"].append(float(np.abs(np.diff(deg_hat, axis=0) - np.diff(deg, axis=0)).mean()))
        res["poses"].append(deg_hat)
        res["poses_gt"].append(deg)
        res["vel"].append(np.diff(deg_hat, axis=0))
        res["vel_gt"].append(np.diff(deg, axis=0))
        res["acc"].append(float(np.abs(np.diff(deg_hat, 2, axis=0)).mean()))
        res["jerk"].append(float(np.abs(np.diff(deg_hat, 3, axis=0)).mean()))
        res.setdefault("acc_gt", []).append(float(np.abs(np.diff(deg, 2, axis=0)).mean()))
        res.setdefault("jerk_gt", []).append(float(np.abs(np.diff(deg, 3, axis=0)).mean()))
        res["gaze"].append(metrics.gaze_at_speaker_rate(deg_hat, mk))
        res["gaze_gt"].append(metrics.gaze_at_speaker_rate(deg, mk))
        res["ratio"].append(metrics.speaker_listener_energy_ratio(deg_hat, mk))
        res["ratio_gt"].append(metrics.speaker_listener_energy_ratio(deg, mk))
        if e is not None:
            beats = [(p, int(f)) for p in range(3) for f in find_beats(e, mk[:, p], BehaviorConfig())]
            sc, ch = metrics.beat_alignment(deg_hat, mk, beats)
            res["beat"].append(sc)
            res["beat_chance"].append(ch)
            res["beat_gt"].append(metrics.beat_alignment(deg, mk, beats)[0])
    P, Pg = np.concatenate(res["poses"]), np.concatenate(res["poses_gt"])
    V, Vg = np.concatenate(res["vel"]), np.concatenate(res["vel_gt"])
    out = {
        "l2": float(np.mean(res["l2"])),
        "vel_l1_deg": float(np.mean(res["vel_l1_deg"])),
        "fd_pose": metrics.frechet(P, Pg),
        "fd_vel": metrics.frechet(V, Vg),
        "acc_deg": float(np.mean(res["acc"])),
        "jerk_deg": float(np.mean(res["jerk"])),
        "acc_deg_gt": float(np.mean(res["acc_gt"])),
        "jerk_deg_gt": float(np.mean(res["jerk_gt"])),
        "gaze_at_speaker": float(np.mean(res["gaze"])),
        "gaze_at_speaker_gt": float(np.mean(res["gaze_gt"])),
        "energy_ratio": float(np.mean(res["ratio"])),
        "energy_ratio_gt": float(np.mean(res["ratio_gt"])),
    }
    if res["beat"]:
        out.update(beat_align=float(np.mean(res["beat"])), beat_align_gt=float(np.mean(res["beat_gt"])),
                   beat_align_chance=float(np.mean(res["beat_chance"])))
    out["_first_block"] = (P[: blocks[0][1].shape[0]], Pg[: blocks[0][1].shape[0]])
    return out


def seam_curve(gen, blocks, overlaps=(5, 10, 20, 30, 40, 50, 60)) -> dict:
    out = {}
    for o in overlaps:
        vals = []
        for _, sp, mk, _, _ in blocks:
            starts = post.plan_windows(sp.shape[0], T, T - o)
            starts = [s for s in starts if s + T <= sp.shape[0]]
            if len(starts) < 2:
                continue
            idx = np.array(starts)[:, None] + np.arange(T)
            vals.append(post.seam_mse(gen(sp[idx].astype(np.float32), mk[idx].astype(np.float32)), o))
        out[o] = float(np.mean(vals))
    return out


ROWS = [("l2", "L2 kinematics distance (MSE, normalised)", "lower"), ("vel_l1_deg", "L1 velocity error (deg/frame)", "lower"),
        ("fd_pose", "Fréchet distance, poses", "lower"), ("fd_vel", "Fréchet distance, velocities", "lower"),
        ("acc_deg", "mean |acceleration| (deg/frame²)", "GT"), ("jerk_deg", "mean |jerk| (deg/frame³)", "GT"),
        ("gaze_at_speaker", "listeners' gaze within 15° of the speaker", "GT"), ("energy_ratio", "speaker/listener arm energy", "GT"),
        ("beat_align", "beat alignment (BeatAlign, σ = 0.1 s)", "GT")]


def plots(out: Path, results: dict, seams: dict, runs: dict) -> list[str]:
    import csv
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = []
    if seams:
        fig, ax = plt.subplots(figsize=(5, 3.2))
        ax.plot(list(seams), list(seams.values()), "o-")
        ax.set_xlabel("overlap (frames)")
        ax.set_ylabel("mean seam MSE (normalised)")
        ax.set_title("Seam MSE vs overlap (cf. paper Fig. 8)")
        fig.tight_layout()
        fig.savefig(out / "seam-overlap.png", dpi=110)
        plt.close(fig)
        files.append("seam-overlap.png")
    if runs:
        fig, ax = plt.subplots(1, 2, figsize=(11, 3.4))
        for label, folder in runs.items():
            rows = list(csv.DictReader(open(Path(folder) / "metrics.csv")))
            ep = [float(r["epoch"]) for r in rows]
            for a, k in zip(ax, ("loss_g_adv", "l2")):
                v = np.array([float(r[k]) for r in rows])
                w = max(1, len(v) // 60)
                a.plot(ep[w - 1:], np.convolve(v, np.ones(w) / w, "valid"), label=label, lw=1)
        ax[0].set_title("generator adversarial loss (cf. Figs. 5a, 7a)")
        ax[1].set_title("L2 kinematics distance, train batches (cf. Figs. 5b, 7b)")
        for a in ax:
            a.set_xlabel("epoch")
            a.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(out / "loss-curves.png", dpi=110)
        plt.close(fig)
        files.append("loss-curves.png")
    names = contracts.all_channel_names()
    ours = results.get("S2M-Net (ours)")
    if ours:
        P, Pg = ours["_first_block"]
        fig, ax = plt.subplots(2, 1, figsize=(9, 4.6), sharex=True)
        t = np.arange(P.shape[0]) / contracts.FPS
        for a, ch in zip(ax, ("p0.gaze.yaw", "p0.head.y")):
            i = names.index(ch)
            a.plot(t, Pg[:, i], "r", lw=1, label="ground truth")
            a.plot(t, P[:, i], "b", lw=1, label="S2M-Net")
            for lab, r in results.items():
                if "without transform" in lab:
                    a.plot(t, r["_first_block"][0][:, i], color="gray", lw=1, label=lab)
            a.set_ylabel(f"{ch} (deg)")
            a.legend(fontsize=7, loc="upper right")
        ax[1].set_xlabel("time in the first test block (s)")
        fig.suptitle("Yaw of eyes and head (cf. paper Fig. 9)")
        fig.tight_layout()
        fig.savefig(out / "yaw-trajectories.png", dpi=110)
        plt.close(fig)
        files.append("yaw-trajectories.png")
    return files


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m s2m.evaluate", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--checkpoint", type=Path, required=True)
    ap.add_argument("--ablation", action="append", default=[], metavar="LABEL=CKPT")
    ap.add_argument("--data", type=Path, default=REPO / "data" / "samples")
    ap.add_argument("--sessions", type=Path, default=REPO / "data" / "sessions")
    ap.add_argument("--out", type=Path, default=REPO / "docs" / "results")
    ap.add_argument("--no-baselines", action="store_true")
    a = ap.parse_args(argv)
    t0 = time.time()
    blocks, stats = test_blocks(a.data, a.sessions)
    lo, hi = np.asarray(stats["motion_min"], np.float32), np.asarray(stats["motion_max"], np.float32)
    gen, ck = load_checkpoint(a.checkpoint)
    methods = {"S2M-Net (ours)": gen}
    runs = {"S2M-Net (ours)": a.checkpoint.parent}
    if not a.no_baselines:
        b = Baselines(Windows(a.data, "train"))
        methods.update({"baseline: mean pose": b.mean_pose, "baseline: random clip, same marking": b.random_same_marking,
                        "baseline: nearest neighbour (speech)": b.nearest_speech})
    for spec in a.ablation:
        label, path = spec.split("=", 1)
        methods[label] = load_checkpoint(Path(path))[0]
        runs[label] = Path(path).parent
    results = {k: evaluate_method(g, blocks, lo, hi) for k, g in methods.items()}
    seams = seam_curve(gen, blocks)
    a.out.mkdir(parents=True, exist_ok=True)
    files = plots(a.out, results, seams, {k: v for k, v in runs.items() if (Path(v) / "metrics.csv").exists()})
    clean = {k: {m: v for m, v in r.items() if not m.startswith("_")} for k, r in results.items()}
    summary = {"checkpoint": str(a.checkpoint.relative_to(REPO)) if a.checkpoint.is_relative_to(REPO) else str(a.checkpoint),
               "test_frames": int(sum(b[1].shape[0] for b in blocks)), "sessions": len(blocks), "methods": clean,
               "seam_mse_by_overlap": seams, "train_steps": ck["step"], "seconds": time.time() - t0}
    (a.out / "metrics.json").write_text(json.dumps(summary, indent=1))
    gt = next(iter(clean.values()))
    lines = [f"# Evaluation on the held-out synthetic split", "",
             f"Checkpoint `{summary['checkpoint']}` ({ck['step']} steps). Test: the last 10 % of each of {len(blocks)} sessions, "
             f"{summary['test_frames']} frames ({summary['test_frames'] / contracts.FPS / 60:.1f} min), generated as the app does "
             "(windows 120 / hop 90, Algorithm 1, Savitzky–Golay). Written by `python -m s2m.evaluate`.", "",
             "| method | " + " | ".join(r[1] for r in ROWS) + " |", "|---" * (len(ROWS) + 1) + "|",
             "| ground truth | " + " | ".join(
                 {"gaze_at_speaker": f"{gt['gaze_at_speaker_gt']:.3f}", "energy_ratio": f"{gt['energy_ratio_gt']:.1f}",
                 "acc_deg": f"{gt['acc_deg_gt']:.3f}", "jerk_deg": f"{gt['jerk_deg_gt']:.3f}",
                  "beat_align": f"{gt.get('beat_align_gt', float('nan')):.3f} (chance {gt.get('beat_align_chance', float('nan')):.3f})"}.get(k, "0" if k in ("l2", "vel_l1_deg", "fd_pose", "fd_vel") else "—")
                 for k, _, _ in ROWS) + " |"]
    for name, r in clean.items():
        cells = []
        for k, _, _ in ROWS:
            v = r.get(k)
            cells.append("—" if v is None else (f"{v:.4f}" if k == "l2" else f"{v:.3f}" if abs(v) < 10 else f"{v:.1f}"))
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines += ["", "Seam MSE at the concatenation point vs overlap length (Algorithm 1's minimum, normalised units):", "",
              "| overlap | " + " | ".join(str(o) for o in seams) + " |", "|---" * (len(seams) + 1) + "|",
              "| MSE | " + " | ".join(f"{v:.5f}" for v in seams.values()) + " |", ""]
    lines += [f"![{f}]({f})" for f in files]
    (a.out / "README.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines[:len(clean) + 8]))
    print(f"evaluated in {time.time() - t0:.0f} s → {a.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
