"""Distillation (s2m.train.distill): a smaller student fitted to an exported teacher's motion."""

import json
import shutil

import numpy as np
import pytest
import torch

from s2m.model import export
from s2m.model.conv_gan import arm_index
from s2m.train.conv_gan import train
from s2m.train.distill import DistillConfig, DistillRun, distill, load_teacher, perturb_speech

pytestmark = pytest.mark.heavy  # left out of `npm run test:fast`


@pytest.fixture(scope="module")
def teacher(quick_corpus, tmp_path_factory, gesture_config):
    """A conv-gan-noise generator trained 2 steps on the quick corpus and exported: a deterministic function of
    speech, marking and noise, with that corpus's z-scoring and motion range."""
    out = tmp_path_factory.mktemp("teacher")
    cfg = gesture_config(quick_corpus, out / "run", preset="conv-gan-noise", batch=4)
    ckpt = train(cfg)
    export.main(["--checkpoint", str(ckpt), "--name", "t", "--out", str(out), "--data", cfg.data])
    return out / "t.onnx"


def _cfg(corpus, teacher, out, **kw):
    base = dict(
        teacher=str(teacher),
        model_overrides='{"conv_width": 8}',
        data=str(corpus / "samples"),
        sessions=str(corpus / "sessions"),
        out=str(out),
        steps=40,
        batch=8,
        lr=3e-3,
        val_every=40,
        checkpoint_every=40,
        log_every=10,
        threads=1,
    )
    base.update(kw)
    return DistillConfig(**base)


def _logged(corpus, teacher, out, steps=40, **kw):
    """The logged rows of `steps` training steps of a seeded run (the same batches for any weights)."""
    torch.manual_seed(0)
    run = DistillRun(_cfg(corpus, teacher, out, **kw))
    return [run.train_step() for _ in range(steps)]


def test_the_student_gets_closer_to_the_teacher(quick_corpus, teacher, tmp_path):
    t, name, c, _ = load_teacher(teacher)
    assert name == "conv-gan-noise" and c.noise == 8
    run = DistillRun(_cfg(quick_corpus, teacher, tmp_path / "r"))
    assert run.mcfg.conv_width == 8 and run.mcfg.noise == 8  # the teacher's sizes, the override on top
    first = [run.train_step()["loss_fit"] for _ in range(5)]
    for _ in range(60):
        last = run.train_step()["loss_fit"]
    assert last < 0.8 * sum(first) / len(first)  # measured: 0.054 → 0.036 in 60 steps
    assert not any(p.requires_grad for p in run.teacher.parameters())


def test_the_look_term_fits_the_look_channels_closer(quick_corpus, teacher, tmp_path):
    """--look adds the L1 of the eyes', head's and neck's channels: after the same steps those channels are closer
    to their target than without it, relative to the rest."""

    rows = _logged(quick_corpus, teacher, tmp_path / "plain")
    weighted = _logged(quick_corpus, teacher, tmp_path / "look", look=20.0)
    share = lambda r: r[-1]["loss_look"] / r[-1]["loss_fit"]  # noqa: E731
    assert all(r["loss_look"] > 0 for r in rows)  # logged either way, weighed only when asked
    assert share(weighted) < share(rows)


def test_the_moment_term_brings_the_moments_closer_to_the_corpus(quick_corpus, teacher, tmp_path):
    """--moments weighs the per-role moments against the corpus (loss_moments, logged either way): after the same
    steps on the same batches they are closer with it than without."""

    plain = [r["loss_moments"] for r in _logged(quick_corpus, teacher, tmp_path / "plain")]
    weighted = [r["loss_moments"] for r in _logged(quick_corpus, teacher, tmp_path / "moments", moments=200.0)]
    assert plain[0] == pytest.approx(weighted[0])  # the same first batch, before any step
    assert sum(weighted[-10:]) < 0.9 * sum(plain[-10:])  # measured 0.80; unweighted runs are identical (1.0)


def test_a_run_writes_a_checkpoint_that_exports(quick_corpus, teacher, tmp_path):
    best = distill(_cfg(quick_corpus, teacher, tmp_path / "r", augment=0.5))
    ck = torch.load(best, weights_only=False)
    assert ck["config"]["distill"]["teacher"] == str(teacher) and ck["config"]["model"]["conv_width"] == 8
    export.main(
        ["--checkpoint", str(best), "--name", "s", "--out", str(tmp_path), "--data", str(quick_corpus / "samples")]
    )
    meta = json.loads((tmp_path / "s.json").read_text())
    assert meta["sizes"]["conv_width"] == 8
    assert meta["training"]["data"].startswith("the motion of t (distilled from it")
    assert meta["training"]["config"]["augment"] == 0.5  # the distillation's own settings
    # --body corpus: the metadata says the corpus's motion is the target, only the arms the teacher's
    ck["config"]["distill"]["body"] = "corpus"
    torch.save(ck, tmp_path / "body.pt")
    export.main(["--checkpoint", str(tmp_path / "body.pt"), "--name", "b", "--out", str(tmp_path)])
    data = json.loads((tmp_path / "b.json").read_text())["training"]["data"]
    assert data.startswith("the project's synthetic")
    assert data.endswith("the arms distilled from t (python -m s2m.train.distill --body corpus)")


def test_perturbed_speech_keeps_the_rest_and_unvoiced_frames():
    g = torch.Generator().manual_seed(0)
    x = torch.randn(64, 120, 33)
    x[:, :10, 0] = -87.2 / 106.4  # 0 Hz after z-scoring with mean 87.2, std 106.4
    y = perturb_speech(x, 0.5, g, 87.2, 106.4)
    changed = (y != x).flatten(1).any(1)
    assert 16 < int(changed.sum()) < 48  # about half the windows
    assert torch.equal(y[~changed], x[~changed])
    assert torch.allclose(y[:, :10, 0], x[:, :10, 0], atol=1e-6)  # unvoiced stays unvoiced
    assert torch.equal(perturb_speech(x, 0.0, g, 87.2, 106.4), x)


def test_a_teacher_from_another_corpus_is_refused(quick_corpus, tmp_path):
    export.main(["--preset", "conv-gan-noise", "--name", "u", "--out", str(tmp_path)])  # untrained: identity z-scoring
    with pytest.raises(SystemExit, match="feature mean differs from this corpus"):
        DistillRun(_cfg(quick_corpus, tmp_path / "u.onnx", tmp_path / "r"))


def test_a_teacher_that_is_not_a_float32_conv_gan_is_refused(tmp_path):
    export.main(["--preset", "small", "--name", "p", "--out", str(tmp_path)])
    with pytest.raises(SystemExit, match="float32 'conv-gan'"):
        load_teacher(tmp_path / "p.onnx")
    with pytest.raises(SystemExit, match="metadata q.json is missing"):
        load_teacher(tmp_path / "q.onnx")


def _other_build(teacher, tmp_path):
    """The teacher as if trained on another build of the corpus: the same speech, its motion range 3 degrees wider."""
    shutil.copy(teacher, tmp_path / "o.onnx")
    meta = json.loads(teacher.with_suffix(".json").read_text())
    meta["motionRange"] = {k: [v + (3.0 if k == "max" else -3.0) for v in vs] for k, vs in meta["motionRange"].items()}
    (tmp_path / "o.json").write_text(json.dumps(meta))
    return tmp_path / "o.onnx", meta["motionRange"]


def test_body_corpus_takes_the_arms_from_the_teacher_and_the_rest_from_the_corpus(quick_corpus, teacher, tmp_path):
    other, rng = _other_build(teacher, tmp_path)
    with pytest.raises(SystemExit, match="motion min differs"):  # the whole motion from the teacher: refused
        DistillRun(_cfg(quick_corpus, other, tmp_path / "a"))
    run = DistillRun(_cfg(quick_corpus, other, tmp_path / "b", body="corpus", model_overrides="{}"))
    speech, marking, motion = run.data.batch(np.arange(4))
    z = run._noise()[:4]
    got = run.targets(speech, marking, motion, z)
    arms = torch.zeros(132, dtype=torch.bool)
    arms[arm_index()] = True
    assert torch.equal(got[..., ~arms], motion[..., ~arms])  # gaze, head, torso: the corpus's own
    st = run.data.stats
    deg = np.asarray(rng["min"]) + run.teacher(speech, marking, z).detach().numpy() * (
        np.asarray(rng["max"]) - np.asarray(rng["min"])
    )  # the teacher's motion in degrees, back in this corpus's normalisation
    want = np.clip(
        (deg - np.asarray(st["motion_min"])) / (np.asarray(st["motion_max"]) - np.asarray(st["motion_min"])), 0, 1
    )
    assert np.allclose(got[..., arms].numpy(), want[..., arms.numpy()], atol=1e-5)
    assert not torch.equal(got[..., arms], motion[..., arms])
    with pytest.raises(SystemExit, match="--body is 'teacher' or 'corpus'"):
        DistillRun(_cfg(quick_corpus, teacher, tmp_path / "c", body="gt"))
