"""Training the group generator (s2m.train.group_gan) on conversations of two sizes: a step takes one size, the
sizes in turn; --resume continues exactly; s2m.eval.groups measures the result per size beside the ground truth."""

import json

import pytest
import torch

from s2m.data import synth
from s2m.eval import groups as eval_groups
from s2m.train.group_gan import main

pytestmark = pytest.mark.heavy  # left out of `npm run test:fast`
SMALL = ["--width", "16", "--layers", "2", "--batch", "4", "--threads", "1", "--checkpoint_every", "2"]


@pytest.fixture(scope="module")
def sessions(tmp_path_factory):
    root = tmp_path_factory.mktemp("groups")
    for idx, n in ((0, 2), (1, 4)):
        synth.render_group_session(idx, 0, 60, n, root / f"session{idx:02d}")
    return root


def _train(sessions, out, steps, *extra):
    assert main(["--sessions", str(sessions), "--out", str(out), "--steps", str(steps), *SMALL, *extra]) == 0
    return torch.load(out / "ckpt.pt", weights_only=False)


def test_two_steps_and_a_resume_equal_four_steps(sessions, tmp_path):
    a = _train(sessions, tmp_path / "a", 4)
    _train(sessions, tmp_path / "b", 2)
    b = _train(sessions, tmp_path / "b", 4, "--resume")
    assert a["step"] == b["step"] == 4
    for k in a["generator"]:
        assert torch.equal(a["generator"][k], b["generator"][k]), k


def test_the_evaluation_reports_every_size_beside_the_ground_truth(sessions, tmp_path):
    _train(sessions, tmp_path / "run", 2)
    assert (
        eval_groups.main(
            ["--checkpoint", str(tmp_path / "run/ckpt.pt"), "--sessions", str(sessions), "--out", str(tmp_path / "r")]
        )
        == 0
    )
    res = json.loads((tmp_path / "r/groups.json").read_text())
    assert sorted(res) == ["2", "4"]
    for r in res.values():
        assert r["blocks"] == 1 and r["truth"]["speakersOverListeners"] > 2.5  # the corpus's speakers gesture
        assert 0.0 <= r["model"]["gazeAtSpeaker"] <= 1.0
        # chance (the ground truth at the wrong times) loses what the marking explains
        assert r["chance"]["speakersOverListeners"] < r["truth"]["speakersOverListeners"]
    # with two people, looking at the other one is looking at the speaker: only a larger group tells them apart
    assert res["4"]["chance"]["gazeAtSpeaker"] < res["4"]["truth"]["gazeAtSpeaker"]


def test_no_sessions_is_refused_with_the_command_that_makes_them(tmp_path):
    with pytest.raises(SystemExit, match="--recipe groups"):
        main(["--sessions", str(tmp_path), "--out", str(tmp_path / "o"), "--steps", "1"])
