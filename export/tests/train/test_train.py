import json
import random
import subprocess
import sys

import numpy as np
import pytest
import torch

from s2m.train.paper import TrainConfig, lr_factor, train

pytestmark = pytest.mark.heavy  # left out of `npm run test:fast`


def _cfg(corpus, out, **kw):
    base = dict(
        preset="tiny",
        data=str(corpus / "samples"),
        out=str(out),
        batch=16,
        epochs=2,
        const_epochs=1,
        checkpoint_every=1000,
        log_every=1,
        threads=1,
        seed=3,
    )
    base.update(kw)
    return TrainConfig(**base)


def test_a_few_steps_lower_the_loss(quick_corpus, tmp_path):
    train(_cfg(quick_corpus, tmp_path, max_steps=30, loss="rl", lr=2e-3))
    rows = [l.split(",") for l in (tmp_path / "metrics.csv").read_text().splitlines()]
    col = rows[0].index("loss_k")
    k = [float(r[col]) for r in rows[1:]]
    assert np.mean(k[-5:]) < np.mean(k[:5])
    assert (tmp_path / "loss.png").exists()


def test_resume_reaches_the_same_state(quick_corpus, tmp_path):
    """6 steps straight == 3 steps + resume + 3 steps, bit for bit: dropout (torch RNG) and the batch draws (numpy)
    are active, and every RNG is disturbed between the two halves, so a state that is not restored shows."""
    from s2m.model.config import preset

    assert preset("tiny").dropout > 0  # dropout draws from torch's RNG in every training step
    train(_cfg(quick_corpus, tmp_path / "a", max_steps=6, overlap_weight=1.0))
    train(_cfg(quick_corpus, tmp_path / "b", max_steps=3, overlap_weight=1.0))
    # what else runs in the process moves the global RNGs (numpy's legacy one too)
    torch.rand(1000), np.random.rand(1000), random.random()  # noqa: NPY002
    train(_cfg(quick_corpus, tmp_path / "b", max_steps=6, overlap_weight=1.0), resume=True)
    a = torch.load(tmp_path / "a/ckpt.pt", weights_only=False)
    b = torch.load(tmp_path / "b/ckpt.pt", weights_only=False)
    assert a["step"] == b["step"] == 6
    for part in ("generator", "discriminator"):
        for k in a[part]:
            assert torch.equal(a[part][k], b[part][k]), (part, k)
    ra, rb = a["rng"]["per_rank"][0], b["rng"]["per_rank"][0]
    assert torch.equal(ra["torch"], rb["torch"]) and ra["numpy"] == rb["numpy"]
    assert a["machine"]["cpus"] and a["machine"]["device"] == "cpu"


def test_load_restores_every_rng(quick_corpus, tmp_path):
    from s2m.train.paper import Run

    run = Run(_cfg(quick_corpus, tmp_path, val_every=0))
    run.rng.random(7)
    run.save()
    saved = run.rng_state()
    torch.rand(50), np.random.rand(50), random.random(), run.rng.random(50)  # noqa: NPY002  (moves the legacy state)
    if torch.cuda.is_available():
        torch.cuda.manual_seed_all(123)
    run.load()
    now = run.rng_state()
    assert torch.equal(now["torch"], saved["torch"])
    assert now["numpy"] == saved["numpy"] and now["python"] == saved["python"]
    assert all(np.array_equal(x, y) for x, y in zip(now["numpy_global"], saved["numpy_global"], strict=True))
    if torch.cuda.is_available():
        assert all(torch.equal(x, y) for x, y in zip(now["cuda"], saved["cuda"], strict=True))


def test_config_rejects_unknown_keys(tmp_path):
    p = tmp_path / "c.json"
    p.write_text(json.dumps({"epochs": 3, "learning_rate": 1}))
    with pytest.raises(SystemExit, match="unknown config keys"):
        TrainConfig.from_sources(str(p), {})


def test_cli_refuses_bad_flags_with_a_usage_error(capsys):
    """argparse's usage error (exit 2, a message naming the flag), not a crash; the command line's own main."""
    from s2m.train.paper import main

    for argv, message in (
        (["--epochs", "3x"], "argument --epochs: invalid int value: '3x'"),
        (["--learning_rate", "1"], "unrecognized arguments: --learning_rate"),
    ):
        with pytest.raises(SystemExit) as e:
            main(argv)
        err = capsys.readouterr().err
        assert e.value.code == 2 and message in err and "Traceback" not in err, err


def test_learning_rate_schedule():
    c = TrainConfig(epochs=100, const_epochs=40)
    assert lr_factor(0, c) == lr_factor(39.9, c) == 1.0
    assert lr_factor(70, c) == pytest.approx(0.5)
    assert lr_factor(100, c) == 0.0


def _torchrun(corpus, out, steps, *extra):
    cmd = [
        sys.executable,
        "-m",
        "torch.distributed.run",
        "--standalone",
        "--nproc_per_node",
        "2",
        "-m",
        "s2m.train.paper",
    ]
    args = ["--preset", "tiny", "--data", str(corpus / "samples"), "--out", str(out), "--batch", "16"]
    args += ["--max_steps", str(steps), "--threads", "1", "--device", "cpu", "--val_every", "0", *extra]
    r = subprocess.run(cmd + args, capture_output=True, text=True, timeout=300)
    # the workers' own messages come first; torchrun's summary of who failed ends stderr
    assert r.returncode == 0, r.stderr[:4000] + "\n…\n" + r.stderr[-1000:]
    return torch.load(out / "ckpt.pt", weights_only=False)


def test_ddp_two_processes_gloo_resume_exactly(quick_corpus, tmp_path):
    """Under DDP each process draws its own batches and dropout masks: the checkpoint keeps every rank's RNG
    states, so 2 steps + resume + 2 steps equals 4 steps straight."""
    a = _torchrun(quick_corpus, tmp_path / "a", 4)
    assert a["step"] == 4 and len(a["rng"]["per_rank"]) == 2
    r0, r1 = a["rng"]["per_rank"]
    assert r0["numpy"] != r1["numpy"]  # the ranks' generators differ
    _torchrun(quick_corpus, tmp_path / "b", 2)
    b = _torchrun(quick_corpus, tmp_path / "b", 4, "--resume")
    for k in a["generator"]:
        assert torch.equal(a["generator"][k], b["generator"][k]), k


def test_validation_keeps_the_best_checkpoint(quick_corpus, tmp_path):
    train(_cfg(quick_corpus, tmp_path, max_steps=6, val_every=3, overlap_weight=300.0))
    rows = (tmp_path / "val.csv").read_text().splitlines()
    assert rows[0].startswith("step,epoch,l2,fd_pose,fd_vel,energy_ratio,criterion") and len(rows) == 3
    best = torch.load(tmp_path / "best.pt", weights_only=False)
    col = rows[0].split(",").index("criterion")
    crit = [float(r.split(",")[col]) for r in rows[1:]]
    assert best["val"]["criterion"] == pytest.approx(min(crit))
    m = (tmp_path / "metrics.csv").read_text().splitlines()
    col = m[0].split(",").index("loss_o")
    assert all(float(r.split(",")[col]) > 0 for r in m[1:])  # the overlap term is active


def test_selection_criterion_prefers_distribution_over_stillness():
    from s2m.eval.selection import criterion

    ref = {"l2": 0.03, "fd_pose": 100.0, "fd_vel": 10.0}
    still = {"l2": 0.025, "fd_pose": 90.0, "fd_vel": 9.5}
    moving = {"l2": 0.028, "fd_pose": 40.0, "fd_vel": 4.0}
    noise = {"l2": 0.05, "fd_pose": 10.0, "fd_vel": 1.0}
    assert criterion(moving, ref) < criterion(still, ref) < criterion(noise, ref)


def test_evaluation_on_fixture_is_finite(quick_corpus, tmp_path):
    train(_cfg(quick_corpus, tmp_path / "run", max_steps=4))
    from s2m.eval.evaluate import main

    assert (
        main(
            [
                "--checkpoint",
                f"ours={tmp_path / 'run/ckpt.pt'}",
                "--data",
                str(quick_corpus / "samples"),
                "--sessions",
                str(quick_corpus / "sessions"),
                "--out",
                str(tmp_path / "report"),
                "--checkpoint",
                f"again={tmp_path / 'run/best.pt'}",
            ]
        )
        == 0
    )
    m = json.loads((tmp_path / "report/metrics.json").read_text())
    assert len(m["methods"]) == 5
    # nan is allowed only where it means "not defined": an interlocutor who never speaks in this short test split,
    # and a correlation of motion that does not move (the mean pose)
    # (also the speaking-arm measures of an interlocutor who speaks under a second here)
    maybe_nan = {"ratio_per", "ratio_per_gt"} | {
        f"arms_{a}_per{t}" for a in ("speed2", "pose_std", "corr") for t in ("", "_gt")
    }
    for name, vals in m["methods"].items():
        for k, v in vals.items():
            xs = np.ravel(list(v.values()) if isinstance(v, dict) else v).astype(float)
            if "mean pose" in name and k in ("speech_corr", "speech_corr_chance", "seam_share", "arms_corr_per"):
                assert np.isnan(xs).all(), (name, k)  # a still pose has no correlation, and says so
            elif k in maybe_nan:
                assert np.isfinite(xs).any(), (name, k)
            else:
                assert np.isfinite(xs).all(), (name, k)
    gt = m["ground_truth"]
    assert gt["beat_align"] > gt["beat_align_chance"] and gt["speech_corr"] > gt["speech_corr_chance"]
    assert 0 < m["methods"]["ours"]["seam_frames"] < 0.3
    text = (tmp_path / "report/README.md").read_text()
    assert "| goal |" in text and "not met" in text  # 4 steps meet no goal, and the report says so
