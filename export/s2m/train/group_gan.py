"""Train the generator for every group size (s2m.model.group_gan) on conversations of 2 to 6 people.

    python -m s2m.train.group_gan --sessions data/sessions-groups --out runs/group-gan [--steps 1500] [--resume]

Every GroupTrainConfig field is a flag of the same name. Each step takes a batch of windows of one group size, the
sizes in turn. The objective is the conv-GAN's (s2m.train.conv_gan), per person: L1 on the body and (low) on the
arms, the arms' direction-free speed profile and spread, and a least-squares patch discriminator that judges each
person's arms on their real body, conditioned on the speech and on the marking relative to them, with feature
matching. <out>/ckpt.pt holds the configuration, the data statistics, both networks, both optimisers, the step and
every RNG state, so --resume continues the run exactly.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import time
from dataclasses import dataclass, fields
from pathlib import Path

import torch
import torch.nn.functional as F

from s2m.data.group_windows import GroupBatches, Stats, load_blocks
from s2m.data.sessions import SessionError
from s2m.model.config import preset
from s2m.model.conv_gan import ARM, PatchDiscriminator
from s2m.model.group_gan import REL, GroupGenerator, person_config, relative_marking
from s2m.shared import contracts

T, CH = contracts.WINDOW, contracts.CHANNELS


@dataclass(frozen=True)
class GroupTrainConfig:
    sessions: str = "data/sessions-groups"  # session roots, comma-separated (the groups recipe; three-person ones too)
    out: str = "runs/group-gan"
    steps: int = 1500
    batch: int = 16  # windows per step, all of one group size
    lr: float = 3e-4
    lr_d: float = 2e-4
    body_l1: float = 40.0
    arm_l1: float = 0.25
    speed: float = 10.0
    spread: float = 10.0
    adv: float = 2.0
    fm: float = 2.0
    width: int = 128  # trunk channels
    layers: int = 8  # dilated residual blocks
    checkpoint_every: int = 250
    keep_every: int = 0  # also keep <out>/ckpt-<step>.pt every this many steps (0: only the latest), to select on val
    log_every: int = 25
    threads: int = 2
    seed: int = 0


def arm_speeds(y: torch.Tensor) -> torch.Tensor:
    """y [R, T, 44] (one person a row) → per-frame speed of each of the 6 arm joints [R, T−1, 6]."""
    v = torch.diff(y[:, :, ARM], dim=1).reshape(y.shape[0], T - 1, len(ARM) // 3, 3)
    return torch.sqrt((v**2).sum(-1) + 1e-8)


class GroupRun:
    def __init__(self, cfg: GroupTrainConfig):
        self.cfg = cfg
        torch.set_num_threads(cfg.threads)
        torch.manual_seed(cfg.seed)
        roots = [Path(r) for r in cfg.sessions.split(",")]
        hint = "make conversations of any size with python -m s2m.data.synth --recipe groups"
        try:
            self.blocks = load_blocks(roots)
        except SessionError as e:
            raise SystemExit(f"--sessions {cfg.sessions}: {e}; {hint}") from None
        if not self.blocks["train"]:
            raise SystemExit(f"--sessions {cfg.sessions}: no session long enough to train on; {hint}")
        self.stats = Stats.of(self.blocks["train"])
        self.data = GroupBatches(self.blocks["train"], self.stats, cfg.seed)
        self.mcfg = preset("conv-gan", conv_width=cfg.width, conv_layers=cfg.layers)
        self.G = GroupGenerator(self.mcfg)
        self.D = PatchDiscriminator(person_config(self.mcfg))
        betas = (0.5, 0.9)
        self.optG = torch.optim.Adam(self.G.parameters(), lr=cfg.lr, betas=betas)
        self.optD = torch.optim.Adam(self.D.parameters(), lr=cfg.lr_d, betas=betas)
        self.step = 0
        self.arm = torch.zeros(CH, dtype=torch.bool)
        self.arm[ARM] = True

    def _tensors(self, n: int):
        sp, mk, mo, yaw = self.data.batch(n, self.cfg.batch)
        return torch.from_numpy(sp), torch.from_numpy(mk), torch.from_numpy(mo), torch.from_numpy(yaw)

    def _per_person(self, speech, marking, yaw):
        """The discriminator's conditioning, one person a row: speech [R, T, 33], relative marking [R, T, REL]."""
        n = marking.shape[-1]
        rel = relative_marking(marking, yaw).reshape(-1, T, REL)
        return speech.repeat_interleave(n, dim=0), rel

    def train_step(self) -> dict:
        c = self.cfg
        n = self.data.sizes[self.step % len(self.data.sizes)]
        speech, marking, y, yaw = self._tensors(n)
        y_hat = self.G(speech, marking, yaw)
        yp = y.reshape(-1, T, n, CH).transpose(1, 2).reshape(-1, T, CH)  # [B·n, T, 44], person-major
        yhp = y_hat.reshape(-1, T, n, CH).transpose(1, 2).reshape(-1, T, CH)  # [B·n, T, 44]
        sp, rel = self._per_person(speech, marking, yaw)
        fake = torch.where(self.arm, yhp, yp)  # generated arms on the real body
        # discriminator
        d_real, _ = self.D(yp, rel, sp)
        d_fake, _ = self.D(fake.detach(), rel, sp)
        loss_d = ((d_real - 1) ** 2).mean() + (d_fake**2).mean()
        self.optD.zero_grad()
        loss_d.backward()
        self.optD.step()
        # generator
        d_fake, f_fake = self.D(fake, rel, sp)
        with torch.no_grad():
            _, f_real = self.D(yp, rel, sp)
        adv = ((d_fake - 1) ** 2).mean()
        fm = torch.stack([F.l1_loss(a, b) for a, b in zip(f_fake, f_real, strict=True)]).mean()
        body = F.l1_loss(yhp[:, :, ~self.arm], yp[:, :, ~self.arm])
        arm = F.l1_loss(yhp[:, :, self.arm], yp[:, :, self.arm])
        speed = F.l1_loss(arm_speeds(yhp), arm_speeds(yp))
        spread = F.l1_loss(yhp[:, :, self.arm].std(1), yp[:, :, self.arm].std(1))
        loss = c.body_l1 * body + c.arm_l1 * arm + c.speed * speed + c.spread * spread + c.adv * adv + c.fm * fm
        self.optG.zero_grad()
        loss.backward()
        self.optG.step()
        self.step += 1
        scalars = {"loss": loss, "d": loss_d, "body": body, "speed": speed}
        return {"n": n} | {k: float(v.detach()) for k, v in scalars.items()}

    def save(self, path: Path) -> None:
        state = {
            "config": dataclasses.asdict(self.cfg),
            "model": self.mcfg.to_dict(),
            "stats": {k: v.tolist() for k, v in dataclasses.asdict(self.stats).items()},
            "generator": self.G.state_dict(),
            "discriminator": self.D.state_dict(),
            "optG": self.optG.state_dict(),
            "optD": self.optD.state_dict(),
            "step": self.step,
            "rng": {"torch": torch.get_rng_state(), "data": self.data.rng.bit_generator.state},
        }
        tmp = path.with_suffix(".tmp")
        torch.save(state, tmp)
        os.replace(tmp, path)  # a checkpoint is whole or absent

    def load(self, path: Path) -> None:
        ck = torch.load(path, weights_only=False)
        self.G.load_state_dict(ck["generator"])
        self.D.load_state_dict(ck["discriminator"])
        self.optG.load_state_dict(ck["optG"])
        self.optD.load_state_dict(ck["optD"])
        self.step = int(ck["step"])
        torch.set_rng_state(ck["rng"]["torch"])
        self.data.rng.bit_generator.state = ck["rng"]["data"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m s2m.train.group_gan", description=__doc__)
    for f in fields(GroupTrainConfig):
        ap.add_argument(f"--{f.name}", type=type(f.default), default=f.default)
    ap.add_argument("--resume", action="store_true", help="continue <out>/ckpt.pt exactly")
    a = vars(ap.parse_args(argv))
    resume = a.pop("resume")
    run = GroupRun(GroupTrainConfig(**a))
    out = Path(run.cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    if resume:
        run.load(out / "ckpt.pt")
    t0 = time.time()
    while run.step < run.cfg.steps:
        row = run.train_step()
        if run.step % run.cfg.log_every == 0:
            print(
                f"step {run.step} n={row['n']} loss {row['loss']:.3f} d {row['d']:.3f} body {row['body']:.4f} "
                f"speed {row['speed']:.4f} ({time.time() - t0:.0f} s)",
                flush=True,
            )
        if run.step % run.cfg.checkpoint_every == 0 or run.step == run.cfg.steps:
            run.save(out / "ckpt.pt")
        if run.cfg.keep_every and run.step % run.cfg.keep_every == 0:
            run.save(out / f"ckpt-{run.step}.pt")
    print(f"trained {run.step} steps in {(time.time() - t0) / 60:.1f} min → {out / 'ckpt.pt'}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
