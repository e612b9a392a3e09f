"""python -m s2m.study build from a corpus's held-out split, and the study host without PyTorch."""

import json
import subprocess
import sys

import numpy as np

from s2m import paths
from s2m.study.__main__ import main

REPO = paths.repo()


def test_build_makes_every_conditions_stimuli_for_held_out_clips(quick_corpus, tmp_path):
    out = tmp_path / "study"
    rc = main(
        [
            "build",
            "--condition",
            f"s2m={REPO / 'public/models/s2m-small-frames'}",
            "--condition",
            "gt=ground-truth",
            "--condition",
            "mean=mean-pose",
            "--condition",
            "rnd=random-clip",
            "--contrast",
            "s2m:gt",
            "--contrast",
            "s2m:mean",
            "--contrast",
            "gt:rnd",
            "--clips",
            "2",
            "--seconds",
            "4",
            "6",
            "--data",
            str(quick_corpus / "samples"),
            "--sessions",
            str(quick_corpus / "sessions"),
            "--out",
            str(out),
        ]
    )
    assert rc == 0
    spec = json.loads((out / "spec.json").read_text())
    assert spec["format"] == "s2m-study/1" and spec["trialsPerParticipant"] == 6
    assert spec["conditions"][0]["variant"] == "float32" and len(spec["conditions"][0]["onnxSha256"]) == 64
    for clip in spec["clips"]:
        assert 4 <= clip["seconds"] <= 6 and clip["source"]["split"] == "test"
        motions = {c: np.fromfile(out / p, "<f4").reshape(clip["frames"], 132) for c, p in clip["motion"].items()}
        assert not np.allclose(motions["s2m"], motions["gt"])  # generated, not copied
        assert np.ptp(motions["mean"], axis=0).max() == 0  # held still
        assert (out / clip["audio"]).stat().st_size > 1000
        assert (out / "stimuli" / clip["id"] / "s2m-P1.bvh").read_text().startswith("HIERARCHY")
    assert main(["build", "--preset", "paper", "--data", str(tmp_path / "none"), "--out", str(tmp_path / "x")]) == 2


def test_the_study_host_runs_without_pytorch(tmp_path):
    """Serve, analyze and simulate import nothing of torch (it is the train extra): checked with torch made
    unimportable in a fresh interpreter."""
    code = (
        "import sys\n"
        "class NoTorch:\n"
        "    def find_spec(self, name, path=None, target=None):\n"
        "        if name == 'torch' or name.startswith('torch.'):\n"
        "            raise ImportError('torch is not installed')\n"
        "sys.meta_path.insert(0, NoTorch())\n"
        "sys.path.insert(0, 'tests/study')\n"
        "from study_helpers import small_spec\n"
        "from pathlib import Path\n"
        "import s2m.study.server, s2m.study.analyze, s2m.study.build, s2m.study.db\n"
        "import s2m.eval.methods, s2m.eval.selection, s2m.data.splits, s2m.data.bvh.writer  # what build uses\n"
        "from s2m.study.__main__ import main\n"
        f"small_spec(Path({str(tmp_path / 's')!r}))\n"
        f"raise SystemExit(main(['analyze', {str(tmp_path / 's')!r}, '--simulate', '10']))\n"
    )
    r = subprocess.run([sys.executable, "-c", code], cwd=REPO / "export", capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "power" in r.stdout


def test_build_from_your_own_recording_and_marking(tmp_path):
    out = tmp_path / "own"
    sample = REPO / "public/samples"
    rc = main(
        [
            "build",
            "--condition",
            f"s2m={REPO / 'public/models/s2m-small-frames'}",
            "--condition",
            f"jin={REPO / 'public/models/jin2019-small'}",
            "--contrast",
            "s2m:jin",
            "--recording",
            str(sample / "conversation.ogg"),
            str(sample / "conversation.txt"),
            "--seconds",
            "10",
            "12",
            "--out",
            str(out),
        ]
    )
    assert rc == 0
    spec = json.loads((out / "spec.json").read_text())
    (clip,) = spec["clips"]
    assert clip["frames"] == 12 * 30 and clip["source"]["recording"] == "conversation.ogg"
    assert clip["marking"] and {m["who"] for m in clip["marking"]} <= {0, 1, 2}
    a = np.fromfile(out / clip["motion"]["s2m"], "<f4").reshape(360, 132)
    b = np.fromfile(out / clip["motion"]["jin"], "<f4").reshape(360, 132)
    assert np.abs(a - b).mean() > 0.1  # two models, two motions
    bad = main(
        [
            "build",
            "--condition",
            f"s2m={REPO / 'public/models/s2m-small-frames'}",
            "--condition",
            "gt=ground-truth",
            "--contrast",
            "s2m:gt",
            "--recording",
            str(sample / "conversation.ogg"),
            str(sample / "conversation.txt"),
            "--out",
            str(tmp_path / "bad"),
        ]
    )
    assert bad == 2 and not (tmp_path / "bad").exists()  # no ground truth for a recording; nothing half-written


def test_a_webm_spec_needs_every_conditions_video(tmp_path):
    import pytest
    from study_helpers import small_spec

    from s2m.study.spec import SpecError, validate

    spec = small_spec(tmp_path / "s", clips=1, conditions=("A", "B"), contrasts=(("A", "B"),))
    with pytest.raises(SpecError, match="has no video for 'A'"):
        validate({**spec, "stimuli": "webm"}, tmp_path / "s")
    with pytest.raises(SpecError, match="stimuli must be"):
        validate({**spec, "stimuli": "mp4"})
    clip = {**spec["clips"][0], "video": {"A": "stimuli/c1/A.webm", "B": "stimuli/c1/B.webm"}}
    with pytest.raises(SpecError, match="A.webm is missing"):
        validate({**spec, "stimuli": "webm", "clips": [clip]}, tmp_path / "s")


def test_a_spec_may_turn_the_face_and_idle_life_off(tmp_path):
    import pytest
    from study_helpers import small_spec

    from s2m.study.blind import Blinding
    from s2m.study.spec import SpecError, validate

    spec = small_spec(tmp_path / "s", clips=1, conditions=("A", "B"), contrasts=(("A", "B"),))
    assert spec["life"] == {"mouths": True, "blinks": True, "breathing": True}  # on by default
    bodies_only = validate({**spec, "life": {"mouths": False, "blinks": False}})
    assert Blinding(bodies_only, b"k" * 32).public_spec()["life"] == {
        "mouths": False,
        "blinks": False,
    }  # the page is told
    for bad in ({"mouth": False}, {"mouths": "no"}, ["mouths"]):
        with pytest.raises(SpecError, match="life must map"):
            validate({**spec, "life": bad})
