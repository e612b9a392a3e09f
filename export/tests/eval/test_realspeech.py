"""The real-speech test conversations (assets/realspeech) assemble as documented, and their measures run."""

import json

import numpy as np
import soundfile as sf

from s2m import paths
from s2m.eval import realspeech
from s2m.shared import features

CLIPS = paths.repo() / "assets" / "realspeech"


def test_every_conversation_assembles_with_three_marked_speakers():
    specs = json.loads((CLIPS / "conversations.json").read_text())["conversations"]
    rates = set()
    for name, spec in specs.items():
        audio, marking = realspeech.assemble(spec, CLIPS)
        assert marking.shape == (features.frame_count(audio.size), 3), name
        assert marking.sum(1).max() == 1, f"{name}: two speakers marked at once"
        assert (marking.sum(0) >= 30).all(), f"{name}: each seat speaks at least 1 s"
        assert 20 < audio.size / features.SR < 120, name
        for clip in [spec.get("recording")] + [t["clip"] for t in spec.get("turns", [])]:
            if clip:
                rates.add(sf.info(str(CLIPS / clip)).samplerate)
    assert rates - {16000}, "at least one source is not at 16 kHz"
    for f in CLIPS.iterdir():
        if f.suffix in (".flac", ".ogg", ".wav"):
            assert f.name in (CLIPS / "SOURCES.md").read_text(), f"{f.name} has no attribution"


def test_recording_marking_follows_the_rttm_and_resolves_overlaps():
    spec = json.loads((CLIPS / "conversations.json").read_text())["conversations"]["ami-trn04"]
    _, marking = realspeech.assemble(spec, CLIPS)
    # RTTM: MEE076 (P2) from 14.032 s for 1.744 s, MEO074 (P3) from 14.345 s: the later start takes the overlap
    assert marking[int(14.2 * 30), 1] == 1 and marking[int(14.5 * 30), 2] == 1 and marking[int(14.5 * 30), 1] == 0
    lines = realspeech.label_lines(marking).splitlines()
    assert lines and all(line.split("\t")[2] in ("P1", "P2", "P3") for line in lines)


def test_measures_of_a_still_motion():
    audio = np.random.default_rng(0).standard_normal(16000 * 10).astype(np.float32) * 0.05
    frames = features.frame_count(audio.size)
    marking = np.zeros((frames, 3), np.float32)
    marking[:150, 0] = 1
    m = realspeech.measure(np.zeros((frames, 132), np.float32), marking, audio)
    assert m["speed2"][0] == 0 and m["speed2"][1] is None and m["speaking_frames"][0] == 150


def test_another_take_is_another_sample_of_the_same_conversations(tmp_path):
    repo = paths.repo()
    stem = repo / "public" / "models" / json.loads((repo / "public/models/manifest.json").read_text())["default"]
    runs = {}
    for take in (0, 1):
        out = tmp_path / f"t{take}"
        args = ["--model", f"m={stem}", "--clips", str(CLIPS), "--out", str(out), "--take", str(take)]
        assert realspeech.main([*args, "--truth", str(repo / "docs" / "results" / "metrics.json")]) == 0
        runs[take] = json.loads((out / "metrics.json").read_text())["conversations"]
    assert runs[0].keys() == runs[1].keys()
    for conv in runs[0]:
        a, b = runs[0][conv]["m"]["speed2"], runs[1][conv]["m"]["speed2"]
        assert a != b, conv  # the take's noise moves the arms
