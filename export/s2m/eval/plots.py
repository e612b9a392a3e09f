"""Plots of training and evaluation (matplotlib, Agg): loss curves of a run, validation curves of several runs, a
speaker's arms against their speech energy."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from s2m.eval import metrics
from s2m.shared import contracts


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_curves(csv_path: Path, png: Path, title: str = "") -> None:
    plt = _plt()

    with open(csv_path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    if not rows:
        return
    ep = [float(r["epoch"]) for r in rows]
    fig, ax = plt.subplots(1, 3, figsize=(13, 3.4))
    for k, a in zip(("loss_g_adv", "loss_d", "l2"), ax, strict=True):
        a.plot(ep, [float(r[k]) for r in rows], lw=0.8)
        a.set_xlabel("epoch")
        a.set_title(
            {
                "loss_g_adv": "generator adversarial loss",
                "loss_d": "discriminator loss",
                "l2": "L2 kinematics distance (train batch)",
            }[k]
        )
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)


def plot_speaker(out: Path, results: dict, blocks, lo, hi) -> str | None:
    """A speaker's arm channels and arm acceleration against their own speech energy (first test block)."""
    plt = _plt()

    b = blocks[0]
    if b.energy is None:
        return None
    p = int(np.argmax(b.marking.sum(0)))
    F = b.speech.shape[0]
    sp = b.marking[:, p] > 0.5
    k0 = int(np.argmax(np.convolve(sp, np.ones(600), "valid"))) if F > 600 else 0
    sl = slice(k0, min(F, k0 + 600))
    t = np.arange(F)[sl] / contracts.FPS
    names = contracts.all_channel_names()
    ch = names.index(f"p{p}.rightLowerArm.y")
    fig, ax = plt.subplots(3, 1, figsize=(11, 6.4), sharex=True)
    ax[0].plot(t, b.energy[sl, p], "k", lw=0.8)
    ax[0].fill_between(t, b.energy[sl, p].min(), b.energy[sl, p].max(), where=sp[sl], color="0.9", step="mid")
    ax[0].set_ylabel(f"P{p + 1} speech energy (dB)")
    gt = lo + b.motion * (hi - lo)
    models = [x for x in results.items() if not x[0].startswith("baseline")][:3]
    series = [("ground truth", gt, "r")] + [
        (n, r["_first_block"][0], c) for (n, r), c in zip(models, "bgm"[: len(models)], strict=True)
    ]
    for n, d, c in series:
        ax[1].plot(t, d[sl, ch], c, lw=0.9, label=n)
        ax[2].plot(t, metrics.arm_acceleration(d, p)[sl], c, lw=0.9, label=n)
    ax[1].set_ylabel(f"{names[ch]} (deg)")
    ax[2].set_ylabel("arm acceleration (deg/frame²)")
    ax[2].set_xlabel(f"time in the first test block (s); grey: P{p + 1} speaks")
    ax[1].legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(out / "speaker-arms-vs-energy.png", dpi=110)
    plt.close(fig)
    return "speaker-arms-vs-energy.png"


def plot_runs(out: Path, runs: dict) -> str | None:
    """Validation curves of training runs (<run>/val.csv): the selection criterion, arm energy ratio and the
    Fréchet distance of velocities."""
    plt = _plt()

    runs = {k: Path(v) / "val.csv" for k, v in runs.items() if (Path(v) / "val.csv").exists()}
    if not runs:
        return None
    fig, ax = plt.subplots(1, 3, figsize=(13, 3.4))
    for label, f in runs.items():
        with open(f, newline="") as fh:
            rows = list(csv.DictReader(fh))
        step = [int(float(r["step"])) for r in rows]
        for a, k in zip(ax, ("criterion", "energy_ratio", "fd_vel"), strict=True):
            v = [float(r[k]) for r in rows]
            ok = [(x, y) for x, y in zip(step, v, strict=True) if y < 1e5]
            a.plot([x for x, _ in ok], [y for _, y in ok], lw=1, label=label)
    titles = ("selection criterion (lower is better)", "speaker/listener arm energy", "Fréchet distance, velocities")
    for a, t in zip(ax, titles, strict=True):
        a.set_title(t, fontsize=9)
        a.set_xlabel("training step (128 windows)")
    ax[0].legend(fontsize=7)
    fig.suptitle("Validation split during training")
    fig.tight_layout()
    fig.savefig(out / "validation-curves.png", dpi=110)
    plt.close(fig)
    return "validation-curves.png"
