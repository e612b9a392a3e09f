import hashlib
import json
import subprocess
import sys

import numpy as np
import pytest
import soundfile as sf

from s2m.data import bvh
from s2m.data.sessions import SessionError, check_no_overlap, load_session
from s2m.eval import metrics
from s2m.shared import contracts, level
from s2m.shared.labels import LabelError, read_labels
from s2m.shared.marking import rasterize

pytestmark = pytest.mark.heavy  # left out of `npm run test:fast`

C = contracts.CHANNELS  # channels per interlocutor


def _session(root, i=0):
    d = root / "sessions" / f"session{i:02d}"
    mo = np.load(d / "motion.npy")
    segs = read_labels(d / "marking.csv")
    ev = json.loads((d / "events.json").read_text())
    return d, mo, rasterize(segs, mo.shape[0]), segs, ev


def test_turns_never_overlap_and_voices_differ(quick_corpus):
    for i in (0, 1):
        d, mo, mk, segs, _ = _session(quick_corpus, i)
        assert mk.sum(axis=1).max() == 1, "two speakers at once"
        assert len({s[2] for s in segs}) >= 2
        info = json.loads((d / "session.json").read_text())
        assert len({v["voice"] for v in info["voices"]}) == 3
    for i, cast in ((0, "male"), (1, "female")):
        info = json.loads((quick_corpus / f"sessions/session0{i}/session.json").read_text())
        assert info["cast"] == cast and info["room"] is None


def test_the_varied_recipe_casts_its_voices_and_records_its_room(quick_varied):
    for i, cast in ((0, "male"), (1, "female")):
        d, mo, mk, segs, _ = _session(quick_varied, i)
        info = json.loads((d / "session.json").read_text())
        assert info["cast"] == cast and {v["gender"] for v in info["voices"]} == {cast}
        assert len({(v["engine"], v["voice"]) for v in info["voices"]}) == 3
        assert set(info["room"]) == {"rt60", "drr_db", "noise_slope", "snr_db", "telephone"}
        assert mk.sum(axis=1).max() == 1 and len({s[2] for s in segs}) >= 2


def test_the_varied_mix_reaches_the_model_at_the_level_recordings_are_scaled_to(quick_varied):
    """Speakers at their own levels, a room and a channel, then the level contract's normalisation: the app scales
    the corpus's own mix by less than a decibel (unless its peaks had to be lowered)."""
    for i in (0, 1):
        x, _ = sf.read(quick_varied / f"sessions/session0{i}/mix.wav", dtype="float32")
        g = level.gain_db(level.level_db(level.block_levels(x)))
        assert abs(g) < 1.0 or np.abs(x).max() > 0.99, g
        assert np.abs(x).max() <= 1.0


def test_the_varied_recipe_keeps_the_behaviour_documented(quick_varied):
    """The behaviour model hears each talker before their level, room and channel: speakers still gesture on
    their own energy peaks and listeners look at them."""
    for i in (0, 1):
        _, mo, mk, _, ev = _session(quick_varied, i)
        beats = [(p, int(round(t * 30))) for p, t in ev["beats"]]
        score, chance = metrics.beat_alignment(mo, mk, beats)
        assert score > chance + 0.15
        assert metrics.gaze_at_speaker_rate(mo, mk) > 0.6


def test_behavior_as_documented(quick_corpus):
    rates, ratios = [], []
    for i in (0, 1):
        _, mo, mk, _, ev = _session(quick_corpus, i)
        rates.append(metrics.gaze_at_speaker_rate(mo, mk))
        ratios.append(metrics.speaker_listener_energy_ratio(mo, mk))
        beats = [(p, int(round(t * 30))) for p, t in ev["beats"]]
        score, chance = metrics.beat_alignment(mo, mk, beats)
        print(
            f"session {i}: gaze-at-speaker {rates[-1]:.3f}, speaker/listener arm energy {ratios[-1]:.1f}, "
            f"beat alignment {score:.3f} vs chance {chance:.3f}, nods {len(ev['nods'])}"
        )
        assert score > chance + 0.15
        assert len(ev["nods"]) > 0
    assert min(rates) > 0.6
    assert min(ratios) > 2.0


def test_listeners_move_their_arms(quick_corpus):
    """Listeners have self-adaptors and posture shifts: their arms move, though less than the speaker's."""
    for i in (0, 1):
        _, mo, mk, _, ev = _session(quick_corpus, i)
        s = metrics.single_speaker(mk)[1:]
        li = np.concatenate([metrics.arm_speed2(mo, p)[(s >= 0) & (s != p)] for p in range(3)])
        assert np.percentile(li, 99) > 4.0, "listeners' arms never move faster than 2°/frame"
        assert len(ev["adaptors"]) > 0
        kinds = {ph[4] for ph in ev["phrases"]}
        assert "beat" in kinds


def test_espeak_isolated_synthesis_does_not_depend_on_what_was_said_before():
    """Male variants: the same bytes whatever was said before and in whichever process (female variants differ
    slightly between processes; see s2m.data.tts.synthesize_isolated)."""
    from s2m.data import tts

    code = (
        "import sys, hashlib; from s2m.data import tts\n"
        "seq = sys.argv[1:]\n"
        "for v in seq: y, _ = tts.synthesize_isolated('Well, I think so too.', v, 170, 50, 60)\n"
        "print(hashlib.sha1(y.tobytes()).hexdigest())"
    )
    after_other = subprocess.run(
        [sys.executable, "-c", code, "en-us+f3", "en+m4", "en-us+m1"], capture_output=True, text=True, check=True
    ).stdout
    alone = subprocess.run([sys.executable, "-c", code, "en-us+m1"], capture_output=True, text=True, check=True).stdout
    assert after_other == alone
    fresh, _ = tts.synthesize_fresh("Well, I think so too.", "en-us+m1", 170, 50, 60)
    assert hashlib.sha1(fresh.tobytes()).hexdigest() == alone.strip()


def test_joint_limits_respected(quick_corpus):
    lim = np.array([ab for j in contracts.load("motion-layout")["joints"] for ab in j["limitsDeg"]] * 3)
    _, mo, _, _, _ = _session(quick_corpus)
    assert np.all(mo >= lim[:, 0] - 1e-4) and np.all(mo <= lim[:, 1] + 1e-4)


def test_rerun_is_identical(quick_corpus, tmp_path):
    subprocess.run(
        [sys.executable, "-m", "s2m.data.synth", "--quick", "--out", str(tmp_path)], check=True, capture_output=True
    )
    for f in ("motion.npy", "mix.wav", "marking.csv"):
        a = hashlib.sha1((quick_corpus / "sessions/session00" / f).read_bytes()).hexdigest()
        b = hashlib.sha1((tmp_path / "session00" / f).read_bytes()).hexdigest()
        assert a == b, f


def test_samples_counts_ranges_and_split(quick_corpus):
    st = json.loads((quick_corpus / "samples/stats.json").read_text())
    assert set(st["blocks"]) == {"train", "val", "test"}
    for sess in st["sessions"]:  # blocks tile each session in time order: train, val, test
        b = [next(x for x in st["blocks"][k] if x["session"] == sess["session"]) for k in ("train", "val", "test")]
        assert (
            b[0]["first"] == 0 and b[0]["frames"] == b[1]["first"] and b[1]["first"] + b[1]["frames"] == b[2]["first"]
        )
        assert b[2]["first"] + b[2]["frames"] == sess["frames"]
    for split in ("train", "val", "test"):
        d = quick_corpus / "samples" / split
        sp, mk, mo, starts = (np.load(d / f"{n}.npy") for n in ("speech", "marking", "motion", "starts"))
        assert sp.shape[1] == 33 and mk.shape[1] == 3 and mo.shape[1] == 132
        assert sp.shape[0] == mk.shape[0] == mo.shape[0] == st["counts"][split]["frames"]
        assert starts.size == st["counts"][split]["windows"] > 0
        assert starts.max() + 120 <= sp.shape[0]
        assert mo.min() >= 0.0 and mo.max() <= 1.0
        if split == "train":
            moving = (
                np.array(st["motion_max"]) - np.array(st["motion_min"]) > 1.0 + 1e-6
            )  # flat channels get a 1° span centred at 0.5
            assert np.allclose(mo.min(0)[moving], 0.0)
            assert np.allclose(mo[:, ~moving], 0.5)
            assert np.allclose(sp.mean(0), 0.0, atol=1e-3)
        assert np.all(np.diff(starts)[np.diff(starts) > 0] >= 1)
    # separation: every window of a split lies inside one session's block of that split
    for s in st["sessions"]:
        n = s["frames"]
        b_val, b_test = (
            int(round(n * (1 - 0.25 - 0.1))),
            int(round(n * 0.75)),
        )  # conftest: --test-fraction 0.25, val 0.1
        assert s["train_windows"] == len(range(0, b_val - 120 + 1, 10))
        assert s["val_windows"] == len(range(b_val, b_test - 120 + 1, 10))
        assert s["test_windows"] == len(range(b_test, n - 120 + 1, 10))


def test_bvh_round_trip_within_half_degree(quick_corpus, tmp_path):
    _, mo, _, _, _ = _session(quick_corpus)
    for p in range(3):
        path = tmp_path / f"p{p}.bvh"
        bvh.write_bvh(mo[:, C * p : C * p + C], path)
        back = bvh.to_layout(bvh.read_bvh(path), path)
        assert np.abs(back - mo[:, C * p : C * p + C]).max() < 0.5


_ROOT = "HIERARCHY\nROOT hips\n{\n OFFSET 0 0 0\n"
_ZXY = " CHANNELS 3 Zrotation Xrotation Yrotation\n"


@pytest.mark.parametrize(
    "text,msg",
    [
        ("ROOT hips\n", "starts with HIERARCHY"),
        (_ROOT + " CHANNELS 3 Xrotation Yrotation\n}\nMOTION\nFrames: 1\nFrame Time: 0.03\n0 0\n", "CHANNELS says 3"),
        (_ROOT + _ZXY + "}\nMOTION\nFrames: 2\nFrame Time: 0.03\n0 0 0\n0 x 0\n", ":11: non-numeric"),
        (_ROOT + _ZXY + "}\nMOTION\nFrames: 1\nFrame Time: 0.03\n0 0 0 0\n", "has 4 values"),
        ("HIERARCHY\nROOT hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\nMOTION\n", "not closed"),
    ],
)
def test_malformed_bvh_names_file_and_line(tmp_path, text, msg):
    p = tmp_path / "bad.bvh"
    p.write_text(text)
    with pytest.raises(bvh.BVHError, match=msg) as e:
        bvh.read_bvh(p)
    assert "bad.bvh:" in str(e.value)


def _import_folder(quick_corpus, tmp_path, drop=(), mutate=None):
    d, mo, _, _, _ = _session(quick_corpus)
    src = tmp_path / "rec"
    src.mkdir()
    for p in range(3):
        bvh.write_bvh(mo[:, C * p : C * p + C], src / f"p{p}.bvh")
        (src / f"p{p}.wav").write_bytes((d / f"p{p}.wav").read_bytes())
    (src / "marking.csv").write_text((d / "marking.csv").read_text())
    for f in drop:
        (src / f).unlink()
    if mutate:
        mutate(src)
    return src, mo


def test_import_recovers_the_session(quick_corpus, tmp_path):
    from s2m.data.importer import import_session

    src, mo = _import_folder(quick_corpus, tmp_path)
    import_session(src, tmp_path / "out")
    s = load_session(tmp_path / "out")
    assert np.abs(s.motion - mo[: s.motion.shape[0]]).max() < 0.5


def test_import_marks_speakers_by_voice_activity(quick_corpus, tmp_path):
    from s2m.data.importer import import_session

    src, mo = _import_folder(quick_corpus, tmp_path, drop=("marking.csv",))
    import_session(src, tmp_path / "out")
    got = load_session(tmp_path / "out").marking
    _, _, want, _, _ = _session(quick_corpus)
    agree = (got.argmax(1) == want.argmax(1))[(want.sum(1) > 0) & (got.sum(1) > 0)].mean()
    assert agree > 0.95


@pytest.mark.parametrize(
    "case,msg",
    [
        ("overlap", "overlap"),
        ("short_motion", "motion lasts"),
        ("missing_joint", "not found"),
        ("bad_audio", "cannot read audio"),
        ("past_end", r"marking.csv, line 3: ends at 400.00 s, past the end of the audio"),
        ("labels_zero_based", r"labels.txt, line 1: .*Audacity labels count from 1"),
        ("csv_speaker_7", r"marking.csv: the marking names 8 people .* an imported session animates 3"),
    ],
)
def test_import_bad_input(quick_corpus, tmp_path, case, msg):
    from s2m.data.importer import import_session
    from s2m.shared import features

    def mutate(src):
        if case == "overlap":
            (src / "marking.csv").write_text("start,end,speaker\n0,5,0\n4,8,1\n")
        elif case == "short_motion":
            b = bvh.read_bvh(src / "p1.bvh")
            bvh.write_bvh(np.zeros((b.data.shape[0] // 2, C)), src / "p1.bvh")
        elif case == "missing_joint":
            (src / "p2.bvh").write_text((src / "p2.bvh").read_text().replace("leftLowerArm", "lElbowThing"))
        elif case == "bad_audio":
            (src / "p0.wav").write_text("not audio")
        elif case == "past_end":
            (src / "marking.csv").write_text("start,end,speaker\n0,5,0\n30,400,1\n")
        elif case == "labels_zero_based":  # used to merge P1 and P2 (0→0, 1→0, 2→1)
            (src / "labels.txt").write_text("0\t5\t0\n6\t8\t1\n9\t10\t2\n")
        elif case == "csv_speaker_7":
            (src / "marking.csv").write_text("start,end,speaker\n0,5,7\n")

    src, _ = _import_folder(quick_corpus, tmp_path, mutate=mutate)
    with pytest.raises((SessionError, LabelError, bvh.BVHError, features.AudioError), match=msg):
        import_session(src, tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_import_cli_names_the_label_file_and_line(quick_corpus, tmp_path, capsys):
    from s2m.data.importer import main

    def mutate(src):
        (src / "labels.txt").write_text("0\t5\tP1\n6\t8\tP9\n")

    src, _ = _import_folder(quick_corpus, tmp_path, mutate=mutate)
    assert main([str(src), "--out", str(tmp_path / "out")]) == 2
    out = capsys.readouterr().err
    assert out.startswith("error: ") and "labels.txt, line 2: label must name one of up to 8 people" in out
    assert "Traceback" not in out and not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    "segs,bad",
    [
        ([(0, 10, 0), (1, 2, 0), (3, 4, 1)], True),  # P2 inside P1's long turn, behind a short P1 segment
        ([(0, 5, 0), (4, 8, 1)], True),
        ([(0, 10, 0), (1, 2, 0), (3, 4, 0), (10, 12, 1)], False),  # one speaker overlapping itself; touching turns
        ([(3, 4, 1), (0, 1, 0), (1, 3, 2)], False),
    ],
)
def test_check_no_overlap_sweeps_all_segments(segs, bad):
    if bad:
        with pytest.raises(SessionError, match="overlap"):
            check_no_overlap(segs, "m.csv")
    else:
        check_no_overlap(segs, "m.csv")
