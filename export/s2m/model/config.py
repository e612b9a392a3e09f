"""Model configurations: the paper's sizes and a small CPU preset.

Choices where the paper (Jin, Deng & Deng, MIG 2022, section 5) is ambiguous:

* Encoder cell state. The paper says each encoder LSTM layer has 1024 units and
  also that the recorded cell state c_|X| has 256 dimensions. An LSTM's cell
  state has as many dimensions as its hidden state, so a 1024-unit LSTM has a
  1024-dimensional cell state; we take the cell state of the top encoder layer
  at the last frame (enc_hidden values, 1024 in `paper`) and read "256" as a
  slip (256 is the FC output feeding the LSTM).
* Transform unit for the cell state. "The cell state is also transformed to 132
  dimensions through the transform unit": we use a second unit of the same
  shape with its own weights (latent and cell state live in different spaces;
  sharing weights would force one map onto both).
* Last transform layer. The first three FC layers are followed by batch norm,
  LeakyReLU(0.2) and dropout; the fourth (132) is linear. A LeakyReLU there
  would bend the decoder's initial state and dropout would randomise it.
* Dropout "keep probability 0.2" (TensorFlow's keep_prob) means p_drop = 0.8.
  That is extreme with batch norm on 1024 units; we keep the paper's value in
  `paper` and use p_drop = 0.2 in `small`, and say so in the metadata.
* Decoder output. The decoder's 132 hidden units are the kinematics: the output
  frame is y_t = (h_t + 1) / 2, mapping the LSTM's (-1, 1) range onto the [0, 1]
  normalised kinematics without extra weights. y_t is the next step's input;
  the first step's input is the transformed latent z_Y and both decoder layers
  start from (h, c) = (z_Y, z_C).
* Decoder context (dec_context, our addition). With only the previous frame as
  input, the autoregressive decoder forgets its initial state within a few
  frames: trained on our corpus for 2 epochs its output varied by 2e-4 across
  inputs (it learnt the mean pose only). Concatenating z_Y to the previous
  frame at every step (the usual seq2seq context vector) keeps the speech and
  marking in reach of every frame. dec_context=False is the paper's decoder.
* Frame context (frame_context, lookahead; our addition, preset `small-frames`).
  Even with dec_context the decoder sees one vector per window: the speech
  reaches frame t only through the window summary, so the beat timing is lost
  and the arms settle into a pose per window (the diagnosis,
  docs/results/diagnosis.md). With frame_context > 0 the first decoder layer
  also receives, at step t, a linear projection of the encoder's top-layer
  output at frame min(t + lookahead, T − 1): the speech up to a few frames ahead
  of the pose it drives (strokes anticipate their apex). Batchable as before.
* Discriminator conditioning (disc_speech, our addition): the paper's
  discriminator sees kinematics + marking; with disc_speech it also sees the
  speech features, so it can tell motion that ignores the speech from real.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path

from s2m.shared import contracts


@dataclass(frozen=True)
class ModelConfig:
    arch: str = (
        "s2m"  # 's2m' (the paper's) | 'jin2019' (speaker + listener models) | 'conv-gan' | 'tokens' (model.conv_gan)
    )
    speech_dim: int = contracts.SPEECH_DIM  # F0 + 32 MFCC per frame (33)
    marking_dim: int = contracts.MARKING_DIM  # one speaker-marking flag per interlocutor (3)
    motion_dim: int = contracts.MOTION_DIM  # 3 × 44 kinematic channels (132)
    frames: int = contracts.WINDOW  # frames per window (generator output length, 120)
    fc_hidden: int = 1024  # encoder FC layer 1 width
    fc_out: int = 256  # encoder FC layer 2 width (LSTM input)
    enc_hidden: int = 1024  # encoder LSTM units per layer (latent size)
    enc_layers: int = 2  # encoder LSTM layers
    transform_hidden: int = 1024  # transform unit FC 1-3 width (layer 4 is motion_dim)
    transform_layers: int = 4  # FC layers in each transform unit
    dec_layers: int = 2  # decoder LSTM layers (each motion_dim units)
    disc_hidden: int = 512  # discriminator LSTM units (1 layer)
    dropout: float = 0.8  # p_drop (the paper's keep probability 0.2)
    leaky_slope: float = 0.2  # LeakyReLU negative slope
    dec_context: bool = True  # feed the transformed latent z_Y to the first decoder layer at every step (see below)
    frame_context: int = 0  # width of the per-frame encoder projection fed to the decoder (0: off, the paper)
    lookahead: int = 0  # frames ahead of step t it sees: s2m's decoder (with frame_context), a causal conv trunk
    causal: bool = False  # conv trunk: causal convolutions, frame t sees speech and marking ≤ t + lookahead (live)
    noise: int = 0  # conv trunk: channels of the take's noise input (s2m.shared.noise; 0: none, a function of speech)
    disc_speech: bool = False  # the discriminator also sees the speech features (the paper: marking only)
    conv_width: int = 128  # s2m.model.conv_gan trunk: channels of its convolutions
    conv_layers: int = 8  # s2m.model.conv_gan trunk: dilated residual blocks at 15 fps (dilations 1, 2, 4, … 32, 1, …)
    snippet: int = 10  # tokens: frames per motion snippet (even; one snippet starts every snippet/2 frames)
    codebook: int = 512  # tokens: codewords (k-means centroids of the training split's arm snippets)

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> ModelConfig:
        known = {f.name for f in fields(cls)}
        unknown = set(d) - known
        if unknown:
            raise ValueError(f"unknown model config keys: {sorted(unknown)}; known: {sorted(known)}")
        return cls(**d)


PRESETS: dict[str, ModelConfig] = {
    # The paper's sizes (section 5).
    "paper": ModelConfig(),
    # A CPU-sized generator: same structure, narrower layers (the decoder keeps
    # the paper's 2 × 132). Sized so that the default corpus trains for ~60
    # epochs in about 80 minutes on 2 CPU cores.
    "small": ModelConfig(fc_hidden=256, fc_out=128, enc_hidden=128, transform_hidden=256, disc_hidden=128, dropout=0.2),
    # `small` with per-frame speech context in the decoder (6 frames ahead) and a
    # speech-conditioned discriminator, against still arms and seams.
    "small-frames": ModelConfig(
        fc_hidden=256,
        fc_out=128,
        enc_hidden=128,
        transform_hidden=256,
        disc_hidden=128,
        dropout=0.2,
        frame_context=64,
        lookahead=6,
        disc_speech=True,
    ),
    # The comparison baseline in the style of Jin et al. 2019 (s2m.model.jin2019): a speaker
    # model and a separate listener model per interlocutor, each a `small`-width
    # seq2seq over 44 channels, composed by the marking.
    "jin2019": ModelConfig(
        arch="jin2019", fc_hidden=256, fc_out=128, enc_hidden=128, transform_hidden=256, disc_hidden=128, dropout=0.2
    ),
    # The non-regressive generators (s2m.model.conv_gan): a temporal-convolution trunk with an adversarial head
    # (patch discriminator that sees the speech, feature matching, speed profile) or a motion-token head.
    "conv-gan": ModelConfig(arch="conv-gan", disc_hidden=128),
    # the bundled structure with a take's noise input (s2m.shared.noise): a sample of the motion for the speech
    "conv-gan-noise": ModelConfig(arch="conv-gan", disc_hidden=128, noise=8),
    # live mode's generator: the same structure made causal (frame t sees nothing after t). A 100 ms lookahead
    # (lookahead=3, which live mode would wait for) was measured and turned listeners no sooner
    # (docs/results/live-edge.md)
    "conv-gan-live": ModelConfig(arch="conv-gan", disc_hidden=128, causal=True, lookahead=0),
    # ... with the take's noise input, as the offline one
    "conv-gan-live-noise": ModelConfig(arch="conv-gan", disc_hidden=128, causal=True, lookahead=0, noise=8),
    "tokens": ModelConfig(arch="tokens"),
    # For tests only: tiny and fast.
    "tiny": ModelConfig(fc_hidden=32, fc_out=16, enc_hidden=32, transform_hidden=32, disc_hidden=16, dropout=0.1),
}


def preset(name: str, **overrides) -> ModelConfig:
    if name not in PRESETS:
        raise ValueError(f"unknown preset {name!r}; choose one of {sorted(PRESETS)}")
    cfg = PRESETS[name]
    if overrides:
        cfg = ModelConfig.from_dict({**cfg.to_dict(), **overrides})
    return cfg


def expected_generator_params(c: ModelConfig) -> int:
    """Parameter count of the generator computed from the sizes alone."""
    if c.arch in ("conv-gan", "tokens"):
        i, w = c.speech_dim + c.marking_dim + c.noise, c.conv_width
        n = (i * 4 * w + w) + c.conv_layers * (w * w * 3 + w + w * w + w) + (i * 5 * w + w) + (w * w * 3 + w)
        n += w * c.motion_dim + c.motion_dim
        if c.arch == "tokens":
            n += w * c.marking_dim * c.codebook + c.marking_dim * c.codebook
        return n
    if c.arch == "jin2019":
        return 2 * expected_generator_params(replace(c, arch="s2m", motion_dim=c.motion_dim // 3))

    def lin(i, o):
        return i * o + o

    def bn(n):
        return 2 * n

    def lstm(i, h):  # PyTorch keeps two bias vectors per layer
        return 4 * h * (i + h) + 8 * h

    n = lin(c.speech_dim + c.marking_dim, c.fc_hidden) + bn(c.fc_hidden)
    n += lin(c.fc_hidden, c.fc_out) + bn(c.fc_out)
    n += lstm(c.fc_out, c.enc_hidden) + (c.enc_layers - 1) * lstm(c.enc_hidden, c.enc_hidden)
    unit = lin(c.enc_hidden, c.transform_hidden) + bn(c.transform_hidden)
    unit += (c.transform_layers - 2) * (lin(c.transform_hidden, c.transform_hidden) + bn(c.transform_hidden))
    unit += lin(c.transform_hidden, c.motion_dim)
    n += 2 * unit
    dec_in = c.motion_dim * (2 if c.dec_context else 1) + c.frame_context
    n += lstm(dec_in, c.motion_dim) + (c.dec_layers - 1) * lstm(c.motion_dim, c.motion_dim)
    if c.frame_context:
        n += lin(c.enc_hidden, c.frame_context)
    return n


def expected_discriminator_params(c: ModelConfig) -> int:
    i = c.motion_dim + c.marking_dim + (c.speech_dim if c.disc_speech else 0)
    return 4 * c.disc_hidden * (i + c.disc_hidden) + 8 * c.disc_hidden + c.disc_hidden + 1


__all__ = ["ModelConfig", "PRESETS", "preset", "replace", "expected_generator_params", "expected_discriminator_params"]


@dataclass(frozen=True)
class TrainConfig:
    preset: str = "small"  # model size preset (s2m.model.config.PRESETS)
    model_overrides: str = ""  # JSON object of ModelConfig fields overriding the preset, e.g. '{"lookahead": 15}'
    data: str = "data/samples"  # folder written by s2m.data.build
    out: str = "runs/small"  # run folder: checkpoints, metrics, plots
    epochs: int = 60  # total epochs (the paper: 1000)
    const_epochs: int = 30  # epochs at the full learning rate before the linear decay (the paper: 40)
    batch: int = 128  # windows per step (per process under DDP: batch / world size)
    lr: float = 5e-4  # Adam learning rate for G and D
    beta1: float = 0.9
    beta2: float = 0.999
    lambda_k: float = 300.0  # weight of the kinematics loss
    lambda_s: float = 1.0  # weight of the velocity loss
    alpha: float = 5.0  # w on the speaker's arm channels (Eq. 2)
    alpha_s: float = 10.0  # ws on the speaker's arm channels (Eq. 3)
    loss: str = "ours"  # 'ours' | 'rl' (no w, ws: cGAN with reconstruction losses) | 'vanilla' (adversarial only)
    use_transform: bool = True  # False: the ablation without the transform unit
    overlap_weight: float = 0.0  # weight of the overlap-consistency term between successive windows (0: off, the paper)
    val_every: int = 100  # steps between validation runs (0: none); best.pt keeps the best by s2m.eval.selection
    seed: int = 0
    checkpoint_every: int = 200  # steps between checkpoints
    log_every: int = 10  # steps between metrics rows
    snapshot_epochs: str = ""  # comma-separated epochs at which to keep a copy ckpt-e<N>.pt (ablation comparisons)
    max_steps: int = 0  # stop after this many steps (0: no limit; for tests)
    max_minutes: float = 0.0  # stop (and checkpoint) after this wall time (0: no limit)
    threads: int = 0  # torch CPU threads (0: all cores / world size)
    device: str = "auto"  # 'auto' | 'cpu' | 'cuda'

    @classmethod
    def from_sources(cls, file: str | None, overrides: dict) -> TrainConfig:
        known = {f.name for f in fields(cls)}
        d = {}
        if file:
            d = json.loads(Path(file).read_text())
            bad = set(d) - known
            if bad:
                raise SystemExit(f"{file}: unknown config keys {sorted(bad)}; known: {sorted(known)}")
        d.update({k: v for k, v in overrides.items() if v is not None})
        if d.get("loss", "ours") not in ("ours", "rl", "vanilla"):
            raise SystemExit(f"loss must be 'ours', 'rl' or 'vanilla', got {d['loss']!r}")
        return cls(**d)


def lr_factor(epoch: float, cfg: TrainConfig) -> float:
    if epoch < cfg.const_epochs:
        return 1.0
    return max(0.0, 1.0 - (epoch - cfg.const_epochs) / max(1e-9, cfg.epochs - cfg.const_epochs))


def parse_train_args(argv, doc: str | None = None) -> tuple[TrainConfig, bool]:
    """python -m s2m.train.paper's flags: every TrainConfig field by name, --config FILE, --resume."""
    ap = argparse.ArgumentParser(
        prog="python -m s2m.train.paper", description=doc, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--config", help="JSON file of TrainConfig fields")
    ap.add_argument("--resume", action="store_true", help="continue from <out>/ckpt.pt")
    for f in fields(TrainConfig):
        kind = {bool: lambda s: s.lower() in ("1", "true", "yes"), int: int, float: float, str: str}[type(f.default)]
        ap.add_argument(f"--{f.name}", type=kind, default=None)
    a = ap.parse_args(argv)
    over = {f.name: getattr(a, f.name) for f in fields(TrainConfig)}
    return TrainConfig.from_sources(a.config, over), a.resume
