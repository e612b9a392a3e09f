"""Train the non-regressive generators of s2m.model.conv_gan (`conv-gan`, `tokens`).

    python -m s2m.train.conv_gan --preset conv-gan --out runs/conv-gan [--steps 6000] [--max_minutes 40] [--resume]

Every GestureTrainConfig field is a flag of the same name; unknown flags are refused. Checkpoints
(<out>/ckpt.pt, every `checkpoint_every` steps and at the end) hold the config, the data statistics, the commit,
both optimisers and every RNG state, so --resume continues the exact run; <out>/best.pt is the best checkpoint
on the validation split under s2m.eval.selection's criterion (the app's pipeline, crossfade join); <out>/metrics.csv
and
<out>/val.csv log the run. Both formats are s2m.train.paper's, so s2m.model.export and s2m.eval.evaluate read them
unchanged.

Objectives (weights are fields below):
* conv-gan: least-squares adversarial loss of a conditioned patch discriminator (model.conv_gan), feature matching on
  its hidden layers, L1 on the body (gaze, head, torso, shoulders: `body_l1`) and on the arms (`arm_l1`, low), and
  the direction-free speed profile: L1 between each arm joint's per-frame speed ‖Δy‖ and the ground truth's, and
  the arm spread: L1 between each arm channel's standard deviation over the window and the ground truth's (how
  widely the hands travel over a phrase, not where to).
* tokens: cross-entropy of each snippet's token against the ground truth snippet's nearest codeword (the codebook
  is fitted first, s2m.model.codebook), L1 on the body channels.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
import time
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F

from s2m import jsonfile
from s2m.data.atomic import write_atomic
from s2m.data.dataset import Windows, data_summary
from s2m.data.splits import load_blocks
from s2m.eval import selection
from s2m.model import codebook
from s2m.model.config import preset as get_preset
from s2m.model.conv_gan import PatchDiscriminator, arm_index
from s2m.model.onnx_init import generator_state
from s2m.model.training_info import wall_at
from s2m.shared import contracts
from s2m.shared import noise as take_noise
from s2m.shared.meta import git_commit
from s2m.train import checkpoint
from s2m.train.conv_gan_terms import body_mask, look_mask, moments, snippet_targets, speeds
from s2m.train.runlog import RowLog, log_validation

T = contracts.WINDOW
P = contracts.MARKING_DIM


@dataclass(frozen=True)
class GestureTrainConfig:
    preset: str = "conv-gan"  # 'conv-gan' | 'tokens' (s2m.model.config.PRESETS)
    model_overrides: str = ""  # JSON object of ModelConfig fields overriding the preset
    data: str = "data/samples"  # folder written by s2m.data.build
    sessions: str = "data/sessions"  # session folders (their per-person audio gives validation's speech energy)
    out: str = "runs/conv-gan"  # run folder
    steps: int = 4500  # training steps
    batch: int = 32  # windows per step
    lr: float = 3e-4  # Adam learning rate of the generator (constant, then linear decay over the last 30 %)
    lr_d: float = 2e-4  # Adam learning rate of the discriminator
    body_l1: float = 40.0  # weight of L1 on the non-arm channels (10 let the adversarial term lift the body's L2)
    arm_l1: float = 0.25  # weight of L1 on the arm channels (conv-gan; low: L1 pulls the arms to their median)
    look_l1: float = 0.0  # weight of an extra L1 on the channels that aim a look (eyes, head, neck): sharper turns
    # to a new speaker without weighing the rest of the body (or, through the shared trunk, the arms) down
    speed: float = 10.0  # weight of the arm speed-profile term (conv-gan)
    spread: float = 10.0  # weight of the arm spread term: L1 of each arm channel's std over the window (conv-gan)
    moments: float = 0.0  # weight of the moment term: each interlocutor's channel means and stds while speaking and
    # while listening, over the batch, against the ground truth's (conv-gan; the Fréchet distances' own terms)
    moments_listen_std: int = 1  # 0: while listening only the means (a generator without a noise input can only
    # spread a listener's pose with the speech, which made the listeners' arms follow the speaker's voice)
    diversity: float = 0.0  # weight of the mode-seeking term (conv-gan with a noise input): two takes of the same
    # windows, rewarded for the mean |Δ| of their arms up to `diversity_cap` (a generator otherwise ignores its noise)
    diversity_cap: float = 0.03  # normalised units (≈ 2–3° on the arms' ranges)
    diversity_speakers: int = 0  # 1: only the arms of whoever speaks count (listeners' arms are left to the other
    # terms: rewarding their difference too made them follow the speech more)
    adv: float = 2.0  # weight of the adversarial term (conv-gan)
    fm: float = 2.0  # weight of discriminator feature matching (conv-gan)
    ce: float = 1.0  # weight of the token cross-entropy (tokens)
    adv_on_body: int = 0  # 1: the discriminator judges the generated body too; 0: the arms only, on the real body
    init: str = ""  # start from this checkpoint's generator and discriminator weights, or an exported .onnx's
    # generator (s2m.model.onnx_init); fresh optimisers, step 0
    val_every: int = 250  # steps between validation runs (0: none)
    checkpoint_every: int = 250  # steps between checkpoints
    log_every: int = 10  # steps between metrics rows
    max_minutes: float = 0.0  # stop (and checkpoint) after this wall time (0: no limit)
    threads: int = 1  # torch CPU threads
    seed: int = 0


def _path(p: str) -> Path:
    return Path(p) if os.path.isabs(p) else Path.cwd() / p


class GestureRun:
    def __init__(self, cfg: GestureTrainConfig):
        self.cfg = cfg
        torch.set_num_threads(cfg.threads)
        torch.manual_seed(cfg.seed)
        self.root = _path(cfg.data)
        self.data = Windows(self.root, "train")
        self.mcfg = get_preset(cfg.preset, **(json.loads(cfg.model_overrides) if cfg.model_overrides else {}))
        if self.mcfg.arch not in ("conv-gan", "tokens"):
            raise SystemExit(f"--preset {cfg.preset}: arch {self.mcfg.arch!r} trains with python -m s2m.train.paper")
        from s2m.model.factory import make_generator

        self.G = make_generator(self.mcfg)
        self.D = PatchDiscriminator(self.mcfg) if self.mcfg.arch == "conv-gan" else None
        if self.mcfg.arch == "tokens":
            cb = codebook.fit(self.data.motion, self.data.starts, T, self.mcfg.snippet, self.mcfg.codebook, cfg.seed)
            self.G.codebook.copy_(torch.from_numpy(cb))
        if cfg.init.endswith(".onnx"):  # an exported model: the generator's weights only, a fresh discriminator
            self.G.load_state_dict(generator_state(_path(cfg.init), self.G))
        elif cfg.init:
            ck = torch.load(_path(cfg.init), map_location="cpu", weights_only=False)
            self.G.load_state_dict(ck["generator"])
            if self.D is not None:
                self.D.load_state_dict(ck["discriminator"])
        self.optG = torch.optim.Adam(self.G.parameters(), lr=cfg.lr, betas=(0.5, 0.999))
        self.optD = torch.optim.Adam(self.D.parameters(), lr=cfg.lr_d, betas=(0.5, 0.999)) if self.D else None
        self.rng = np.random.default_rng(cfg.seed)
        self.step, self.best = 0, float("inf")
        self.out = _path(cfg.out)
        self.body = body_mask()
        self.look = look_mask()
        self.machine = checkpoint.describe_machine(torch.device("cpu"), 1)
        self.val = None
        if cfg.val_every:
            sessions = _path(cfg.sessions)
            self.val, _ = load_blocks(self.root, "val", sessions if sessions.exists() else None)
            st = self.data.stats
            self.lo, self.hi = np.asarray(st["motion_min"], np.float32), np.asarray(st["motion_max"], np.float32)
            mean = np.asarray(self.data.motion).mean(0).astype(np.float32)
            self.val_ref = selection.mean_pose_reference(self.val, mean, self.lo, self.hi)

    # ------------------------------------------------------------ checkpoints (s2m.train.paper's format)
    def state(self) -> dict:
        st = self.data.stats
        return {
            "config": {
                "model": self.mcfg.to_dict(),
                "preset": self.cfg.preset,
                "use_transform": True,
                "train": dataclasses.asdict(self.cfg),
            },
            "generator": self.G.state_dict(),
            "discriminator": self.D.state_dict() if self.D else None,
            "optG": self.optG.state_dict(),
            "optD": self.optD.state_dict() if self.optD else None,
            "step": self.step,
            "best": self.best,
            "rng": {"per_rank": [checkpoint.rng_state(self.rng)]},
            "data": {k: st[k] for k in ("feature_mean", "feature_std", "motion_min", "motion_max")},
            "data_summary": data_summary(st),
            "machine": self.machine,
            "commit": git_commit(),
        }

    def save(self, name: str = "ckpt.pt", extra: dict | None = None) -> None:
        self.out.mkdir(parents=True, exist_ok=True)
        state = {**self.state(), **(extra or {})}
        write_atomic(self.out / name, lambda tmp: torch.save(state, tmp))

    def load(self) -> None:
        ck = torch.load(self.out / "ckpt.pt", map_location="cpu", weights_only=False)
        self.G.load_state_dict(ck["generator"])
        self.optG.load_state_dict(ck["optG"])
        if self.D:
            self.D.load_state_dict(ck["discriminator"])
            self.optD.load_state_dict(ck["optD"])
        self.step, self.best = ck["step"], ck.get("best", float("inf"))
        checkpoint.set_rng_state(ck["rng"]["per_rank"][0], self.rng)

    # ------------------------------------------------------------ one step
    def lr_factor(self) -> float:
        start = 0.7 * self.cfg.steps
        return 1.0 if self.step < start else max(0.0, 1.0 - (self.step - start) / (self.cfg.steps - start))

    def train_step(self) -> dict:
        f = self.lr_factor()
        for opt, lr in ((self.optG, self.cfg.lr), (self.optD, self.cfg.lr_d)):
            if opt:
                for g in opt.param_groups:
                    g["lr"] = lr * f
        idx = self.rng.integers(0, len(self.data), self.cfg.batch)
        speech, marking, y = self.data.batch(idx)
        self.G.train()
        m = self._gan_step(speech, marking, y, self._noise()) if self.D else self._token_step(speech, marking, y)
        self.step += 1
        return {"step": self.step, "lr": self.cfg.lr * f, **m}

    def _noise(self) -> torch.Tensor | None:
        """A batch of takes' noise for a generator with a noise input: each window a random seed at a random absolute
        frame (every phase of the knots, as live mode's windows have), the distribution inference draws from."""
        n = self.mcfg.noise
        if not n:
            return None
        B = self.cfg.batch
        seeds, firsts = self.rng.integers(0, 2**32, B), self.rng.integers(0, 100_000, B)
        z = [take_noise.frames(int(s), n, int(f), T) for s, f in zip(seeds, firsts, strict=True)]
        return torch.from_numpy(np.stack(z))

    def _diversity(self, speech, marking, y_hat) -> torch.Tensor:
        """Mode seeking: the mean |Δ| between the arms of this take and of another take of the same windows, capped
        (beyond the cap the takes differ enough; the other terms keep each one plausible)."""
        other = self.G(speech, marking, self._noise())
        d = torch.stack([(y_hat[:, :, arm_index(p)] - other[:, :, arm_index(p)]).abs().mean(-1) for p in range(P)], -1)
        if self.cfg.diversity_speakers:  # [B, T, P]: each person's arms where they speak
            w = marking
            return torch.clamp((d * w).sum() / w.sum().clamp(min=1.0), max=self.cfg.diversity_cap)
        return torch.clamp(d.mean(), max=self.cfg.diversity_cap)

    def _gan_step(self, speech, marking, y, z=None) -> dict:
        cfg = self.cfg
        y_hat = self.G(speech, marking, z)
        if not cfg.adv_on_body:  # the discriminator sees the generated arms on the real body: no adversarial
            judged = y * self.body + y_hat * (1 - self.body)  # gradient on the body, which L1 regresses
        else:
            judged = y_hat
        # discriminator (least squares: real → 1, generated → 0)
        self.optD.zero_grad(set_to_none=True)
        real, _ = self.D(y, marking, speech)
        fake, _ = self.D(judged.detach(), marking, speech)
        d_loss = ((real - 1) ** 2).mean() + (fake**2).mean()
        d_loss.backward()
        self.optD.step()
        # generator
        self.optG.zero_grad(set_to_none=True)
        fake, f_fake = self.D(judged, marking, speech)
        with torch.no_grad():
            _, f_real = self.D(y, marking, speech)
        adv = ((fake - 1) ** 2).mean()
        fm = sum((a - b).abs().mean() for a, b in zip(f_fake, f_real, strict=True)) / len(f_fake)
        err = (y_hat - y).abs()
        body = (err * self.body).sum(-1).mean() / self.body.sum()
        arm = (err * (1 - self.body)).sum(-1).mean() / (1 - self.body).sum()
        look = (err * self.look).sum(-1).mean() / self.look.sum() if cfg.look_l1 else y_hat.new_zeros(())
        sp = (speeds(y_hat) - speeds(y)).abs().mean() * 10.0  # ×10: a speed in normalised units per 0.33 s
        idx = arm_index()
        spread = (y_hat[:, :, idx].std(dim=1) - y[:, :, idx].std(dim=1)).abs().mean()  # how widely, not where
        mom = moments(y_hat, y, marking, bool(cfg.moments_listen_std)) if cfg.moments else y_hat.new_zeros(())
        div = self._diversity(speech, marking, y_hat) if cfg.diversity and z is not None else y_hat.new_zeros(())
        g = cfg.adv * adv + cfg.fm * fm + cfg.body_l1 * body + cfg.arm_l1 * arm + cfg.speed * sp + cfg.spread * spread
        g = g + cfg.moments * mom - cfg.diversity * div + cfg.look_l1 * look
        g.backward()
        self.optG.step()
        return {
            "loss_d": d_loss.item(),
            "loss_adv": adv.item(),
            "loss_fm": fm.item(),
            "loss_body": body.item(),
            "loss_arm": arm.item(),
            "loss_look": look.item(),
            "loss_speed": sp.item(),
            "loss_spread": spread.item(),
            "loss_moments": mom.item(),
            "diversity": div.item(),
            "loss_g": g.item(),
            "l2": float(((y - y_hat.detach()) ** 2).mean()),
        }

    def _token_step(self, speech, marking, y) -> dict:
        cfg = self.cfg
        G = self.G
        self.optG.zero_grad(set_to_none=True)
        feat = G.trunk(speech, marking)
        base = torch.sigmoid(G.head(feat)).transpose(1, 2)  # [B, T, K]
        logits = G.token_logits(feat)  # [B, P, n, C]
        target = snippet_targets(y, G.codebook, self.mcfg.snippet)  # [B, P, n]
        ce = F.cross_entropy(logits.reshape(-1, logits.shape[-1]), target.reshape(-1))
        body = ((base - y).abs() * self.body).sum(-1).mean() / self.body.sum()
        g = cfg.ce * ce + cfg.body_l1 * body
        g.backward()
        self.optG.step()
        with torch.no_grad():
            acc = float((logits.argmax(-1) == target).float().mean())
        return {"loss_ce": ce.item(), "token_acc": acc, "loss_body": body.item(), "loss_g": g.item()}

    def validate(self) -> dict:
        self.G.eval()

        def gen(s, m, z=None):
            noise = () if z is None else (torch.from_numpy(z),)
            with torch.no_grad():
                return self.G(torch.from_numpy(s), torch.from_numpy(m), *noise).numpy()

        gen.noise = self.mcfg.noise
        post = {**selection.POST, "join": "crossfade"}
        sc = selection.scores(selection.generate_blocks(gen, self.val, post), self.val, self.lo, self.hi)
        sc["criterion"] = selection.criterion(sc, self.val_ref)
        sc["step"] = self.step
        if sc["criterion"] < self.best:
            self.best = sc["criterion"]
            self.save("best.pt", {"val": sc})
        return sc


def run_steps(
    run: GestureRun,
    *,
    steps: int,
    log_every: int,
    checkpoint_every: int,
    val_every: int,
    append: bool = False,
    before: float = 0.0,
    max_minutes: float = 0.0,
) -> float:
    """Train `run` up to `steps`: a metrics.csv row every log_every steps (its clock from `before` seconds, appended
    to the file when `append`), a checkpoint every checkpoint_every, validation every val_every and at the end, a
    checkpoint whatever happens; stops early after max_minutes (0: no limit). Returns the wall time (s)."""
    t0 = time.time()
    log = run.out / "metrics.csv"
    with open(log, "a" if append and log.exists() else "w", newline="") as fh:
        rows = RowLog(fh)
        try:
            while run.step < steps:
                m = run.train_step()
                if run.step % log_every == 0:
                    rows.write({**m, "wall_s": before + time.time() - t0})
                if run.step % checkpoint_every == 0:
                    run.save()
                if run.val is not None and (run.step % val_every == 0 or run.step == steps):
                    log_validation(run)
                if max_minutes and time.time() - t0 > max_minutes * 60:
                    print(f"time budget of {max_minutes} min reached at step {run.step}", flush=True)
                    break
        finally:
            run.save()
    return time.time() - t0


def train(cfg: GestureTrainConfig, resume: bool = False) -> Path:
    run = GestureRun(cfg)
    if resume and (run.out / "ckpt.pt").exists():
        run.load()
    run.out.mkdir(parents=True, exist_ok=True)
    (run.out / "config.json").write_text(jsonfile.dumps(dataclasses.asdict(cfg), indent=1))
    before = (wall_at(run.out / "metrics.csv", run.step) or 0.0) if resume else 0.0  # a resumed run's clock goes on
    wall = run_steps(
        run,
        steps=cfg.steps,
        log_every=cfg.log_every,
        checkpoint_every=cfg.checkpoint_every,
        val_every=cfg.val_every,
        append=resume,
        before=before,
        max_minutes=cfg.max_minutes,
    )
    print(f"trained {run.step} steps in {wall / 60:.1f} min → {run.out / 'ckpt.pt'}", flush=True)
    return run.out / "ckpt.pt"


def parse_args(argv) -> tuple[GestureTrainConfig, bool]:
    ap = argparse.ArgumentParser(
        prog="python -m s2m.train.conv_gan", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--resume", action="store_true", help="continue from <out>/ckpt.pt")
    for f in fields(GestureTrainConfig):
        kind = {int: int, float: float, str: str}[type(f.default)]
        ap.add_argument(f"--{f.name}", type=kind, default=f.default)
    a = ap.parse_args(argv)
    return GestureTrainConfig(**{f.name: getattr(a, f.name) for f in fields(GestureTrainConfig)}), a.resume


def main(argv=None) -> int:
    cfg, resume = parse_args(argv if argv is not None else sys.argv[1:])
    train(cfg, resume)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
