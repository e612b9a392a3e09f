"""Speech level normalisation (s2m.shared.level, contracts/speech-level.json): a recording is heard at the corpus's
level whatever its microphone gain, and the shipped generator's speakers gesture as much on a quiet recording as on
the same recording at the corpus's level."""

import json
from pathlib import Path

import numpy as np

from s2m import paths
from s2m.eval import realspeech
from s2m.shared import features, level
from s2m.shared.generate import generate

CLIPS = paths.repo() / "assets" / "realspeech"


def test_corpus_level_is_the_target():
    sample = paths.repo() / "public" / "samples" / "conversation.ogg"
    from s2m.shared.audio import load

    g = level.gain_db(level.level_db(level.block_levels(load(sample))))
    assert abs(g) < 2.0, f"the sample (synthesised like the corpus) needs {g:.1f} dB; the target is off"


def test_gain_limits_and_silence():
    assert level.normalize(np.zeros(16000, np.float32))[1] == 0.0
    assert level.normalize(np.full(100, 0.5, np.float32))[1] == 0.0  # shorter than a block
    assert level.normalize((1e-3 * np.sin(np.arange(16000) / 7)).astype(np.float32))[1] == level.CFG["maxGainDb"]
    loud = np.where(np.arange(16000) % 2, 1.0, -1.0).astype(np.float32)
    assert abs(level.normalize(loud)[1] - level.CFG["targetDb"]) < 1e-9


def test_quiet_copy_gets_the_same_features():
    spec = json.loads((CLIPS / "conversations.json").read_text())["conversations"]["readers-mixed"]
    audio, _ = realspeech.assemble(spec, CLIPS)
    a, ga = level.normalize(audio)
    b, gb = level.normalize((audio * 10 ** (-18 / 20)).astype(np.float32))
    assert abs((gb - ga) - 18.0) < 1e-3
    fa, fb = features.extract(a), features.extract(b)
    assert np.abs(fa[:, 1:] - fb[:, 1:]).max() < 1e-3
    raw = features.extract((audio * 10 ** (-18 / 20)).astype(np.float32))
    assert np.abs(fa[:, 1:] - raw[:, 1:]).max() > 10  # without the scaling the MFCCs move far


def test_a_quiet_meeting_gestures_like_a_loud_one():
    """AMI trn04 is recorded at −37 dBFS (95th percentile), 23 dB under the corpus: its motion must not depend on it."""
    spec = json.loads((CLIPS / "conversations.json").read_text())["conversations"]["ami-trn04"]
    audio, marking = realspeech.assemble(spec, CLIPS)
    stem = paths.models() / json.loads((paths.models() / "manifest.json").read_text())["default"]
    quiet = generate(audio, marking, Path(stem))
    loud = generate((audio * 10 ** (20 / 20)).astype(np.float32), marking, Path(stem))
    assert np.abs(quiet - loud).max() < 0.05  # degrees
    # not like silence: the speakers' arms move clearly more than with silence under the same marking (the marking
    # and the take's noise alone move them too: 2.0–5.3 (deg/frame)² against 2.7–10.2 with this speech)
    speed = realspeech.measure(quiet, marking, audio)["speed2"]
    still = realspeech.measure(generate(np.zeros_like(audio), marking, Path(stem)), marking, audio)["speed2"]
    assert np.mean(speed) > 1.5 * np.mean(still), f"speaking arms' median speed² {speed} against {still} on silence"
