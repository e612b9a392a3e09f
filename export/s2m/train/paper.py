"""Train S2M-Net with the paper's recipe (section 7).

    python -m s2m.train.paper [--config run.json] [--preset small] [--epochs 60] [--out runs/small] [--resume] ...
    torchrun --nproc_per_node 2 -m s2m.train.paper ...        (DistributedDataParallel; gloo on CPU, nccl on GPU)

Every TrainConfig field is a flag of the same name; a config file (JSON) sets
fields too (flags win); unknown keys are refused. Adam (0.9, 0.999); the
learning rate stays at `lr` for `const_epochs` epochs, then decays linearly to 0
at `epochs`; batches of `batch` windows drawn at random; batch norm and dropout
only in training. Writes <out>/metrics.csv, <out>/loss.png, checkpoints
<out>/ckpt.pt every `checkpoint_every` steps (and at the end) with the config,
the data statistics, the commit and all RNG states, so --resume continues the
exact run. Every `val_every` steps the generator runs the app's pipeline on the
validation split (s2m.eval.selection): scores go to <out>/val.csv and the best
checkpoint under the selection criterion is kept as <out>/best.pt.

`overlap_weight` > 0 adds an overlap-consistency term: half of each batch are
windows whose successor (the window 90 frames later, as the app places them)
is the other half, and the two predictions of the 30 shared frames are pulled
together (mean squared difference, normalised units).

About 330 lines: the run (its state, one step, validation) and the loop stay together; the config and its flags
live in s2m.model.config, the RNG and machine records of a checkpoint in s2m.train.checkpoint, the loss plot in
s2m.eval.plots.
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from s2m import jsonfile, paths
from s2m.data.atomic import write_atomic
from s2m.data.dataset import Windows, data_summary
from s2m.data.splits import SplitError, load_blocks
from s2m.eval import selection
from s2m.eval.plots import plot_curves
from s2m.model import losses
from s2m.model.config import TrainConfig, lr_factor, parse_train_args
from s2m.model.config import preset as get_preset
from s2m.model.factory import make_generator
from s2m.model.s2mnet import Discriminator
from s2m.shared import contracts
from s2m.shared.meta import git_commit
from s2m.train import checkpoint
from s2m.train.runlog import RowLog

REPO = paths.repo()


class Run:
    def __init__(self, cfg: TrainConfig):
        self.cfg = cfg
        self.world = int(os.environ.get("WORLD_SIZE", "1"))
        self.rank = int(os.environ.get("RANK", "0"))
        use_cuda = cfg.device == "cuda" or (cfg.device == "auto" and torch.cuda.is_available())
        self.device = torch.device(f"cuda:{int(os.environ.get('LOCAL_RANK', 0))}" if use_cuda else "cpu")
        if self.world > 1:
            torch.distributed.init_process_group("nccl" if use_cuda else "gloo")
        torch.set_num_threads(cfg.threads or max(1, (os.cpu_count() or 1) // self.world))
        torch.manual_seed(cfg.seed)
        self.data = Windows(REPO / cfg.data if not os.path.isabs(cfg.data) else cfg.data, "train")
        self.mcfg = get_preset(cfg.preset, **(json.loads(cfg.model_overrides) if cfg.model_overrides else {}))
        self.G = make_generator(self.mcfg, use_transform=cfg.use_transform).to(self.device)
        self.D = Discriminator(self.mcfg).to(self.device)
        self.gm, self.dm = self.G, self.D
        if self.world > 1:
            from torch.nn.parallel import DistributedDataParallel as DDP

            self.G, self.D = DDP(self.G), DDP(self.D)
        betas = (cfg.beta1, cfg.beta2)
        self.optG = torch.optim.Adam(self.G.parameters(), lr=cfg.lr, betas=betas)
        self.optD = torch.optim.Adam(self.D.parameters(), lr=cfg.lr, betas=betas)
        self.rng = np.random.default_rng([cfg.seed, self.rank])
        self.step = 0
        self.per_rank = max(1, cfg.batch // self.world)
        self.steps_per_epoch = max(1, math.ceil(len(self.data) / cfg.batch))
        self.out = REPO / cfg.out if not os.path.isabs(cfg.out) else Path(cfg.out)
        self.pairs = self.data.successor_pairs(selection.IO["inferenceHop"])  # windows with a successor 90 frames later
        self.val, self.val_ref, self.best = None, None, float("inf")
        self.machine = checkpoint.describe_machine(self.device, self.world)
        if cfg.val_every:
            root = REPO / cfg.data if not os.path.isabs(cfg.data) else Path(cfg.data)
            try:
                self.val, _ = load_blocks(root, "val")
            except SplitError as e:
                raise SystemExit(f"{e}\n(or train without validation: --val_every 0)") from None
            st = self.data.stats
            self.lo, self.hi = np.asarray(st["motion_min"], np.float32), np.asarray(st["motion_max"], np.float32)
            mean = np.asarray(self.data.motion).mean(0).astype(np.float32)
            self.val_ref = selection.mean_pose_reference(self.val, mean, self.lo, self.hi)

    # ------------------------------------------------------------ checkpoints
    def state(self, rngs: list | None = None) -> dict:
        """Everything a checkpoint holds; rngs: every process's rng_state() (default: this one's)."""
        return {
            "config": {
                "model": self.mcfg.to_dict(),
                "preset": self.cfg.preset,
                "use_transform": self.cfg.use_transform,
                "train": dataclasses.asdict(self.cfg),
            },
            "generator": self.gm.state_dict(),
            "discriminator": self.dm.state_dict(),
            "optG": self.optG.state_dict(),
            "optD": self.optD.state_dict(),
            "step": self.step,
            "best": self.best,
            "rng": {"per_rank": rngs if rngs is not None else [self.rng_state()]},
            "data": {k: self.data.stats[k] for k in ("feature_mean", "feature_std", "motion_min", "motion_max")},
            "data_summary": self.data_summary(),
            "machine": self.machine,
            "commit": git_commit(),
        }

    def data_summary(self) -> dict:
        """What the corpus was (from its stats.json): split sizes, sessions, source folder and digest."""
        return data_summary(self.data.stats)

    def rng_state(self) -> dict:
        return checkpoint.rng_state(self.rng)

    def set_rng_state(self, st: dict) -> None:
        checkpoint.set_rng_state(st, self.rng)

    def save(self) -> None:
        """Checkpoint with every process's RNG states (gathered to rank 0 under DDP; every rank must call it)."""
        rngs = checkpoint.gather(self.rng_state(), self.world)
        if self.rank != 0:
            return
        self.out.mkdir(parents=True, exist_ok=True)
        state = self.state(rngs)
        write_atomic(self.out / "ckpt.pt", lambda tmp: torch.save(state, tmp))

    def load(self) -> None:
        ck = torch.load(self.out / "ckpt.pt", map_location="cpu", weights_only=False)
        self.gm.load_state_dict(ck["generator"])
        self.dm.load_state_dict(ck["discriminator"])
        self.optG.load_state_dict(ck["optG"])
        self.optD.load_state_dict(ck["optD"])
        self.step = ck["step"]
        self.best = ck.get("best", float("inf"))
        per_rank = ck["rng"].get("per_rank", [ck["rng"]])  # older checkpoints: one state, rank 0's
        if len(per_rank) != self.world:
            raise SystemExit(
                f"{self.out / 'ckpt.pt'} was written by {len(per_rank)} process(es); resume it with as many "
                f"(now {self.world}), or the run would not continue exactly"
            )
        self.set_rng_state(per_rank[self.rank])

    # ------------------------------------------------------------ one step
    def train_step(self) -> dict:
        cfg = self.cfg
        f = lr_factor(self.step / self.steps_per_epoch, cfg)
        for opt in (self.optG, self.optD):
            for g in opt.param_groups:
                g["lr"] = cfg.lr * f
        half = self.per_rank // 2
        if cfg.overlap_weight > 0 and half and self.pairs[0].size:
            j = self.rng.integers(0, self.pairs[0].size, half)
            idx = np.concatenate([self.pairs[0][j], self.pairs[1][j]])  # [first windows; their successors]
        else:
            idx = self.rng.integers(0, len(self.data), self.per_rank)
        speech, marking, y = (t.to(self.device) for t in self.data.batch(idx))
        self.G.train()
        self.D.train()
        y_hat = self.G(speech, marking)
        # discriminator
        self.optD.zero_grad(set_to_none=True)
        d_loss = losses.adversarial(self.D(y, marking, speech), True) + losses.adversarial(
            self.D(y_hat.detach(), marking, speech), False
        )
        d_loss.backward()
        self.optD.step()
        # generator
        self.optG.zero_grad(set_to_none=True)
        adv = losses.adversarial(self.D(y_hat, marking, speech), True)
        a, a_s = (cfg.alpha, cfg.alpha_s) if cfg.loss == "ours" else (1.0, 1.0)
        lk = losses.kinematics_loss(y, y_hat, marking, a)
        ls = losses.velocity_loss(y, y_hat, marking, a_s)
        g_loss = adv if cfg.loss == "vanilla" else adv + cfg.lambda_k * lk + cfg.lambda_s * ls
        lo_ = torch.zeros(())
        if cfg.overlap_weight > 0 and idx.size == 2 * half:
            ov = contracts.WINDOW - selection.IO["inferenceHop"]
            lo_ = ((y_hat[:half, -ov:] - y_hat[half:, :ov]) ** 2).mean()  # shared frames of successive windows
            g_loss = g_loss + cfg.overlap_weight * lo_
        g_loss.backward()
        self.optG.step()
        self.step += 1
        with torch.no_grad():
            l2 = float(((y - y_hat) ** 2).mean())
        return {
            "step": self.step,
            "epoch": self.step / self.steps_per_epoch,
            "lr": cfg.lr * f,
            "loss_d": d_loss.item(),
            "loss_g_adv": adv.item(),
            "loss_k": lk.item(),
            "loss_s": ls.item(),
            "loss_o": lo_.item(),
            "loss_g": g_loss.item(),
            "l2": l2,
        }

    def validate(self) -> dict:
        """Scores of the current generator on the validation split; keeps best.pt."""
        g = self.gm
        g.eval()

        def gen(s, m):
            with torch.no_grad():
                return g(torch.from_numpy(s).to(self.device), torch.from_numpy(m).to(self.device)).cpu().numpy()

        sc = selection.scores(selection.generate_blocks(gen, self.val), self.val, self.lo, self.hi)
        sc["criterion"] = selection.criterion(sc, self.val_ref)
        sc["step"] = self.step
        if sc["criterion"] < self.best and self.rank == 0:
            self.best = sc["criterion"]
            st = self.state()
            st["val"] = sc
            write_atomic(self.out / "best.pt", lambda tmp: torch.save(st, tmp))
        return sc


VAL_FIELDS = [
    "step",
    "epoch",
    "l2",
    "fd_pose",
    "fd_vel",
    "energy_ratio",
    "criterion",
    "arm_speed_ratio",
    "arm_std_ratio",
    "gaze_p95",
]


def _validate_and_log(run: Run) -> None:
    """Validate (rank 0), append the scores to <out>/val.csv and say them."""
    v = run.validate()
    new = not (run.out / "val.csv").exists()
    with open(run.out / "val.csv", "a", newline="") as vf:
        w = csv.DictWriter(vf, fieldnames=VAL_FIELDS, extrasaction="ignore")
        if new:
            w.writeheader()
        w.writerow({**v, "epoch": run.step / run.steps_per_epoch})
    tqdm.write(
        f"val @{run.step}: L2 {v['l2']:.4f} (mean pose {run.val_ref['l2']:.4f}), FD poses {v['fd_pose']:.0f}, "
        f"FD vel {v['fd_vel']:.2f}, arm ratio {v['energy_ratio']:.2f}, criterion {v['criterion']:.3f}"
        + (" *best*" if v["criterion"] <= run.best else "")
    )


def _snapshot(run: Run) -> None:
    """Keep ckpt-e<N>.pt at the epochs named in snapshot_epochs (rank 0)."""
    e = run.step // run.steps_per_epoch
    if run.step % run.steps_per_epoch == 0 and str(e) in run.cfg.snapshot_epochs.split(","):
        state = run.state()
        write_atomic(run.out / f"ckpt-e{e}.pt", lambda tmp: torch.save(state, tmp))


def _steps(run: Run, total: int, bar, rows, t0: float, lead: bool) -> None:
    """Train until `total` steps or the time budget: log, checkpoint, validate and snapshot on their schedules."""
    cfg = run.cfg
    while run.step < total:
        m = run.train_step()
        bar.update(1)
        if lead and (run.step % cfg.log_every == 0 or run.step == total):
            m["wall_s"] = time.time() - t0
            rows.write(m)
            bar.set_postfix(
                d=f"{m['loss_d']:.3f}", g=f"{m['loss_g_adv']:.3f}", k=f"{m['loss_k']:.4f}", l2=f"{m['l2']:.4f}"
            )
        if run.step % cfg.checkpoint_every == 0:
            run.save()
        if run.val is not None and lead and (run.step % cfg.val_every == 0 or run.step == total):
            _validate_and_log(run)
        if lead and cfg.snapshot_epochs:
            _snapshot(run)
        if cfg.max_minutes and time.time() - t0 > cfg.max_minutes * 60:
            tqdm.write(f"time budget of {cfg.max_minutes} min reached at step {run.step}")
            break


def train(cfg: TrainConfig, resume: bool = False) -> Path:
    run = Run(cfg)
    if resume and (run.out / "ckpt.pt").exists():
        run.load()
    total = cfg.epochs * run.steps_per_epoch
    if cfg.max_steps:
        total = min(total, cfg.max_steps)
    lead = run.rank == 0
    if lead:
        run.out.mkdir(parents=True, exist_ok=True)
        (run.out / "config.json").write_text(jsonfile.dumps(dataclasses.asdict(cfg), indent=1))
    log_path = run.out / "metrics.csv"
    t0 = time.time()
    bar = tqdm(
        total=total,
        initial=run.step,
        desc=f"train {cfg.preset}",
        unit="step",
        file=sys.stdout,
        disable=not lead,
        mininterval=2.0,
    )
    with contextlib.ExitStack() as stack:
        fh = None
        if lead:  # metrics.csv: a new file, or appended to on resume
            fh = stack.enter_context(open(log_path, "a" if resume and log_path.exists() else "w", newline=""))
        rows = RowLog(fh) if fh else None
        try:
            _steps(run, total, bar, rows, t0, lead)
        finally:
            bar.close()
            run.save()
            if run.world > 1:  # every rank leaves the group together: a rank that exits while another still talks
                torch.distributed.barrier()  # to it makes gloo abort that one (seen under load in CI)
                torch.distributed.destroy_process_group()
    if lead and log_path.exists():
        title = f"{cfg.preset} · loss={cfg.loss} · transform={cfg.use_transform}"
        plot_curves(log_path, run.out / "loss.png", title)
    if lead:
        minutes = (time.time() - t0) / 60
        print(
            f"trained {run.step} steps ({run.step / run.steps_per_epoch:.2f} epochs) in {minutes:.1f} min "
            f"→ {run.out / 'ckpt.pt'}"
        )
    return run.out / "ckpt.pt"


def main(argv=None) -> int:
    cfg, resume = parse_train_args(argv, __doc__)
    train(cfg, resume)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
