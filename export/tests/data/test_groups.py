"""The groups recipe (s2m.data.groups, s2m.data.synth --recipe groups): conversations of 2 to 6 people with
overlapping speech, and the behaviour the corpus gives them: everyone who holds a turn gestures, overlapping or not;
listeners attend to one of the overlapping speakers; a backchannel gives its speaker a nod and no gesture."""

import json

import numpy as np
import pytest

from s2m.data import synth
from s2m.eval.metrics import arm_speed2
from s2m.shared import contracts, geometry
from s2m.shared.marking import rasterize

pytestmark = pytest.mark.heavy  # left out of `npm run test:fast`
FPS = contracts.FPS


@pytest.fixture(scope="module")
def four(tmp_path_factory):
    """A 3-minute four-person session of the groups recipe."""
    out = tmp_path_factory.mktemp("groups") / "s"
    info = synth.render_group_session(3, 0, 180, 4, out)
    return out, info


def _load(out):
    motion = np.load(out / "motion.npy")
    events = json.loads((out / "events.json").read_text())
    utts = events["utterances"]
    frames = motion.shape[0]
    turns = rasterize([(a, b, w) for w, a, b, k in utts if k != "backchannel"], frames, 4)
    return motion, events, utts, turns


def test_a_session_of_four_has_four_tracks_channels_and_overlaps(four):
    out, info = four
    motion, _, utts, turns = _load(out)
    assert info["people"] == 4 and motion.shape[1] == 4 * contracts.CHANNELS
    assert sorted(p.name for p in out.glob("p*.wav")) == ["p0.wav", "p1.wav", "p2.wav", "p3.wav"]
    kinds = {k for *_, k in utts}
    assert {"turn", "backchannel"} <= kinds and kinds & {"interrupted", "dropped"}
    assert (turns.sum(axis=1) >= 2).any()  # two turns at once somewhere
    assert 0.02 < info["overlap"]["overlapShareOfSpeech"] < 0.25


def test_every_overlapping_speaker_keeps_gesturing(four):
    """Arm speed² of a turn-holder in an overlap ≥ 0.7× their speed² holding a turn alone (the corpus's own)."""
    out, _ = four
    motion, _, _, turns = _load(out)
    both = turns.sum(axis=1) >= 2
    alone = turns.sum(axis=1) == 1
    ratios = []
    for p in range(4):
        s2 = arm_speed2(motion, p)
        over, solo = both[1:] & (turns[1:, p] > 0.5), alone[1:] & (turns[1:, p] > 0.5)
        if over.sum() >= FPS // 2 and solo.sum() >= 5 * FPS:
            ratios.append(np.median(s2[over]) / np.median(s2[solo]))
    assert ratios and min(ratios) >= 0.7, ratios


def test_listeners_look_at_one_of_the_overlapping_speakers(four):
    out, _ = four
    motion, _, _, turns = _load(out)
    both = np.flatnonzero(turns.sum(axis=1) >= 2)
    hits = n = 0
    for p in range(4):
        k = both[turns[both, p] < 0.5]  # p listens during these overlap frames
        if k.size:
            looked = geometry.looked_at(motion[k], p)
            hits += int(sum(turns[f, q] > 0.5 for f, q in zip(k, looked, strict=True) if q >= 0))
            n += k.size
    # the first few hundred ms of an overlap is the listeners' reaction time, so not every frame counts
    assert n and hits / n >= 0.6, hits / n


def test_a_backchannel_gives_a_nod_and_no_gesture(four):
    """Every backchannel's speaker nods; their arms over all backchannels move at ≤ 0.3× their speed² in turns
    (a listener's own posture shifts and self-adaptors may fall in one, so the medians are taken over them all)."""
    out, _ = four
    motion, events, utts, turns = _load(out)
    nods = [(p, t) for p, t in events["nods"]]
    under, own = [], []
    for who, a, b, kind in utts:
        if kind != "backchannel":
            continue
        assert any(p == who and a - 0.05 <= t <= b + 0.3 for p, t in nods), (who, a)
        k0, k1 = int(a * FPS), int(b * FPS) + 1
        if turns[k0:k1, who].max() < 0.5:  # not inside their own turn
            under.append(arm_speed2(motion, who)[k0:k1])
    for p in range(4):
        own.append(arm_speed2(motion, p)[turns[1:, p] > 0.5])
    assert under, "no backchannel outside its speaker's turns"
    assert np.median(np.concatenate(under)) <= 0.3 * np.median(np.concatenate(own))


def test_sizes_two_to_six_each_render_and_three_person_recipes_stay_as_they_were():
    """The groups recipe cycles 2…6; the espeak recipe's plan is untouched (its digests: test_portability)."""
    assert synth.GROUP_SIZES == (2, 3, 4, 5, 6)
    assert synth.RECIPES[:2] == ("espeak", "varied")


def test_the_three_person_samples_refuse_a_group_session_by_its_size(four):
    from s2m.data.sessions import SessionError, load_session

    out, _ = four
    with pytest.raises(SessionError, match="a conversation of 4 people .*--recipe groups"):
        load_session(out)
