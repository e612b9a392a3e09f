"""Distil a trained `conv-gan` generator into a smaller one (fewer channels or blocks) for the browser's budget.

    python -m s2m.train.distill --teacher public/models/s2m-conv-gan.onnx --model_overrides '{"conv_width": 80}' \
        --out runs/distill-80 [--steps 4000]

A generator with a noise input is a deterministic function of (speech, marking, noise): for given inputs there is
one right answer, the teacher's, so a student can be fitted to it by plain regression without the regression to
the mean that an L1 on the ground truth causes (docs/results/diagnosis.md). Each step draws training windows and a
random take's noise (the distribution inference draws from), runs the teacher without gradients and fits the
student to its motion: L1 on every channel plus `vel` × L1 on the frame-to-frame differences, these in normalised
units per 10 frames as s2m.train.conv_gan's speed term (the strokes, which a smooth fit would round off; `vel` 10
weighs a frame's step 100× a pose error). The corpus must be the teacher's (its z-scoring and motion range). The
student's preset is the teacher's (its metadata's `preset` and `sizes`) with `model_overrides` on top.

The teacher's answer is known for any input, not only the corpus's speech, so a share (`augment`) of each batch is
speech the corpus does not have: features of other microphones, rooms and levels, as they look after z-scoring
(`perturb_speech`). A student fitted on the corpus alone matched the teacher there but moved 10–30 % more slowly
than it on real meeting recordings.

With `body corpus` only the arms are the teacher's: every other channel (gaze, head, neck, torso) is fitted to the
corpus's own motion, as s2m.train.conv_gan fits the body (a plain regression there too). That carries a generator's
arms over to a corpus whose behaviour model changed elsewhere (e.g. how soon listeners look at a new speaker) without
a new adversarial run, whose fresh discriminator would move the arms too. The teacher may then come from another
build of the corpus: same speech features (its z-scoring must be this corpus's), its motion range mapped onto this
corpus's.

`moments` adds the corpus's per-role moments (s2m.train.conv_gan_terms.moments against the batch's own motion):
a student fitted frame by frame inherits the teacher's distribution of poses, and this moves it toward the data's
(with `--moments 10` the bundled model's Fréchet distances on the test split fell from 2,321 / 18.0 to
1,854 / 16.4; docs/model-card.md).

The run is s2m.train.conv_gan's: its checkpoints, validation under s2m.eval.selection's criterion (the app's
pipeline, crossfade join) and <out>/best.pt, which s2m.model.export and s2m.eval.evaluate read unchanged; the
teacher's own validation row is printed first, as the reference. Every DistillConfig field is a flag of the same
name.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from dataclasses import dataclass, fields
from pathlib import Path

import torch

from s2m import jsonfile
from s2m.model.config import ModelConfig
from s2m.model.conv_gan import arm_index
from s2m.model.factory import make_generator
from s2m.model.onnx_init import generator_state
from s2m.shared import contracts
from s2m.train.conv_gan import GestureRun, GestureTrainConfig, _path, run_steps
from s2m.train.conv_gan_terms import moments


@dataclass(frozen=True)
class DistillConfig:
    teacher: str = "public/models/s2m-conv-gan.onnx"  # a float32 export (its .json beside it gives its sizes)
    model_overrides: str = '{"conv_width": 80}'  # JSON object of ModelConfig fields: the student's difference
    data: str = "data/samples"
    sessions: str = "data/sessions"
    out: str = "runs/distill"
    steps: int = 4000
    batch: int = 32
    lr: float = 1e-3  # Adam (constant, then linear decay over the last 30 %)
    vel: float = 10.0  # weight of L1 on the frame-to-frame differences (×10: per 10 frames)
    augment: float = 0.0  # share of each batch's windows whose speech is perturbed (perturb_speech)
    body: str = "teacher"  # non-arm channels fitted to: the teacher's motion, or the corpus's own ("corpus")
    look: float = 0.0  # weight of an extra L1 on the channels that aim a look (eyes, head, neck; as
    # s2m.train.conv_gan's look_l1): listeners who turn to a new speaker as soon as the corpus's do
    moments: float = 0.0  # weight of the per-role moments against the corpus's own motion (s2m.train.conv_gan_terms
    # .moments, every channel): the means and spreads the Fréchet distances compare, where the teacher's are off.
    # Listeners' means only: with their spreads too, L2 rose to the mean pose's and listeners moved more on real speech
    init: str = ""  # start from this distillation's checkpoint (its generator; fresh optimiser, step 0)
    val_every: int = 500
    checkpoint_every: int = 250
    log_every: int = 10
    threads: int = 2
    seed: int = 0


def perturb_speech(
    speech: torch.Tensor, share: float, gen: torch.Generator, f0_mean: float, f0_std: float
) -> torch.Tensor:
    """speech [B, T, 33] (z-scored F0 + MFCC) with a `share` of its windows made to sound like another recording:
    per window, a constant offset of every MFCC (a microphone's or room's frequency response is additive in the
    cepstrum), their frame-to-frame variation scaled by 0.6–1.2 around the window's mean (noise and reverberation
    flatten it, close talk sharpens it) and a little noise; F0 in Hz is scaled by 0.85–1.15 (another voice; unvoiced
    frames stay 0 Hz), through the z-scoring's `f0_mean` and `f0_std`."""
    B = speech.shape[0]
    pick = torch.rand(B, generator=gen) < share
    if not pick.any():
        return speech
    x = speech.clone()
    m = x[pick, :, 1:]
    n = m.shape[0]
    mean = m.mean(dim=1, keepdim=True)
    scale = 0.6 + 0.6 * torch.rand(n, 1, 1, generator=gen)
    offset = 0.5 * torch.randn(n, 1, m.shape[2], generator=gen)
    noise = 0.15 * torch.randn(m.shape, generator=gen)
    x[pick, :, 1:] = mean + (m - mean) * scale + offset + noise
    a = 0.85 + 0.3 * torch.rand(n, 1, 1, generator=gen)
    x[pick, :, :1] = a * x[pick, :, :1] + (a - 1) * (f0_mean / f0_std)  # z of a·F0
    return x


def load_teacher(path: Path) -> tuple[torch.nn.Module, str, ModelConfig, dict]:
    """The teacher generator from its .onnx and metadata: (module in eval mode, preset name, sizes, metadata)."""
    meta_path = path.with_suffix(".json")
    if not meta_path.exists():
        raise SystemExit(f"{path}: its metadata {meta_path.name} is missing; give an export of s2m.model.export")
    meta = json.loads(meta_path.read_text())
    if meta.get("sizes", {}).get("arch") != "conv-gan" or meta.get("variant") != "float32":
        raise SystemExit(f"{path}: distillation takes a float32 'conv-gan' generator (this is {meta.get('sizes')})")
    c = ModelConfig.from_dict(meta["sizes"])
    g = make_generator(c)
    g.load_state_dict(generator_state(path, g))
    return g.eval(), meta["preset"], c, meta


def check_same_corpus(meta: dict, stats: dict, teacher: Path, motion: bool = True) -> None:
    """Refuses a corpus whose z-scoring (and, with `motion`, motion range) is not the teacher's: its answers would be
    to other inputs."""
    pairs = [
        ("feature mean", meta["featureStats"]["mean"], stats["feature_mean"]),
        ("feature std", meta["featureStats"]["std"], stats["feature_std"]),
    ]
    if motion:
        pairs += [
            ("motion min", meta["motionRange"]["min"], stats["motion_min"]),
            ("motion max", meta["motionRange"]["max"], stats["motion_max"]),
        ]
    for name, a, b in pairs:
        if len(a) != len(b) or any(
            abs(float(x) - float(y)) > 1e-4 * max(1.0, abs(float(y))) for x, y in zip(a, b, strict=True)
        ):
            raise SystemExit(
                f"{teacher}: its {name} differs from this corpus's stats.json; distil on the corpus it was trained "
                "on (its metadata's training.data names the digest)"
            )


class DistillRun(GestureRun):
    def __init__(self, cfg: DistillConfig):
        self.teacher, preset, tc, meta = load_teacher(_path(cfg.teacher))
        overrides = {**tc.to_dict(), **json.loads(cfg.model_overrides or "{}")}
        gcfg = GestureTrainConfig(
            preset=preset,
            model_overrides=json.dumps(overrides),
            data=cfg.data,
            sessions=cfg.sessions,
            out=cfg.out,
            steps=cfg.steps,
            batch=cfg.batch,
            lr=cfg.lr,
            val_every=cfg.val_every,
            init=cfg.init,
            threads=cfg.threads,
            seed=cfg.seed,
        )
        super().__init__(gcfg)
        if cfg.body not in ("teacher", "corpus"):
            raise SystemExit(f"--body is 'teacher' or 'corpus', not {cfg.body!r}")
        check_same_corpus(meta, self.data.stats, _path(cfg.teacher), motion=cfg.body == "teacher")
        self.remap = _range_map(meta["motionRange"], self.data.stats)  # teacher's [0, 1] → this corpus's
        self.arms = torch.zeros(contracts.MOTION_DIM, dtype=torch.bool)
        self.arms[arm_index()] = True
        self.dcfg = cfg
        self.gen = torch.Generator().manual_seed(cfg.seed)
        for p in self.teacher.parameters():
            p.requires_grad_(False)

    def state(self) -> dict:
        s = super().state()
        s["config"]["train"] = s["config"]["distill"] = dataclasses.asdict(self.dcfg)  # what this run did
        return s

    @torch.no_grad()
    def targets(self, speech, marking, motion, z) -> torch.Tensor:
        """What the student is fitted to [B, T, 132]: the teacher's motion in this corpus's normalisation, with the
        corpus's own `motion` on every channel but the arms when `body` is 'corpus'."""
        scale, shift = self.remap
        target = (self.teacher(speech, marking, z) * scale + shift).clamp(0, 1)
        return torch.where(self.arms, target, motion) if self.dcfg.body == "corpus" else target

    def train_step(self) -> dict:
        f = self.lr_factor()
        for g in self.optG.param_groups:
            g["lr"] = self.cfg.lr * f
        idx = self.rng.integers(0, len(self.data), self.cfg.batch)
        speech, marking, motion = self.data.batch(idx)
        if self.dcfg.augment:
            st = self.data.stats
            speech = perturb_speech(speech, self.dcfg.augment, self.gen, st["feature_mean"][0], st["feature_std"][0])
        z = self._noise()
        target = self.targets(speech, marking, motion, z)
        self.G.train()
        self.optG.zero_grad(set_to_none=True)
        y = self.G(speech, marking, z)
        fit = (y - target).abs().mean()
        dv = (torch.diff(y, dim=1) - torch.diff(target, dim=1)).abs()
        # the corpus's body: its gaze shifts land at a random lag, so a velocity fit would only flatten them
        vel = (dv[..., self.arms] if self.dcfg.body == "corpus" else dv).mean() * 10.0
        look = ((y - target).abs() * self.look).sum(-1).mean() / self.look.sum()
        shape = moments(y, motion, marking, listen_std=False)
        loss = fit + self.dcfg.vel * vel + self.dcfg.look * look + self.dcfg.moments * shape
        loss.backward()
        self.optG.step()
        self.step += 1
        return {
            "step": self.step,
            "lr": self.cfg.lr * f,
            "loss_fit": fit.item(),
            "loss_vel": vel.item(),
            "loss_look": look.item(),
            "loss_moments": shape.item(),
        }


def _range_map(teacher: dict, stats: dict) -> tuple[torch.Tensor, torch.Tensor]:
    """(scale, shift) [132] taking the teacher's normalised motion to this corpus's: degrees = lo + y·span on each side
    (the identity when the ranges are equal)."""
    t = lambda v: torch.tensor(v, dtype=torch.float64)  # noqa: E731
    lo_t, hi_t, lo, hi = t(teacher["min"]), t(teacher["max"]), t(stats["motion_min"]), t(stats["motion_max"])
    span = (hi - lo).clamp_min(1e-6)
    return ((hi_t - lo_t) / span).float(), ((lo_t - lo) / span).float()


def teacher_row(run: DistillRun) -> None:
    """The teacher's validation row, through the same code (its generator in the student's place, nothing saved)."""
    scale, shift = run.remap
    if not (torch.allclose(scale, torch.ones_like(scale)) and torch.allclose(shift, torch.zeros_like(shift))):
        print("teacher: trained on another build of the corpus (its motion range differs): no validation row")
        return
    student, best = run.G, run.best
    run.G, run.best = run.teacher, float("-inf")
    try:
        print("teacher:", end=" ")
        v = run.validate()
        print(
            f"speed² ×{v['arm_speed_ratio'] or 0:.2f} std ×{v['arm_std_ratio'] or 0:.2f} "
            f"FD {v['fd_pose']:.0f} / {v['fd_vel']:.1f} criterion {v['criterion']:.3f}",
            flush=True,
        )
    finally:
        run.G, run.best = student, best


def distill(cfg: DistillConfig) -> Path:
    run = DistillRun(cfg)
    run.out.mkdir(parents=True, exist_ok=True)
    (run.out / "config.json").write_text(jsonfile.dumps(dataclasses.asdict(cfg), indent=1))
    params = sum(p.numel() for p in run.G.parameters())
    print(f"student {params:,} parameters, teacher {sum(p.numel() for p in run.teacher.parameters()):,}", flush=True)
    if run.val is not None:
        teacher_row(run)
    wall = run_steps(
        run, steps=cfg.steps, log_every=cfg.log_every, checkpoint_every=cfg.checkpoint_every, val_every=cfg.val_every
    )
    print(f"distilled {run.step} steps in {wall / 60:.1f} min → {run.out / 'best.pt'}", flush=True)
    return run.out / "best.pt"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m s2m.train.distill", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    for f in fields(DistillConfig):
        ap.add_argument(f"--{f.name}", type={int: int, float: float, str: str}[type(f.default)], default=f.default)
    a = ap.parse_args(argv if argv is not None else sys.argv[1:])
    distill(DistillConfig(**{f.name: getattr(a, f.name) for f in fields(DistillConfig)}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
