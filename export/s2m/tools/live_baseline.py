"""The offline baseline of live mode's listener-gaze latency (printed as JSON for scripts/bench-live.mjs).

    python -m s2m.tools.live_baseline AUDIO LABELS [--model public/models/<name>]
    python -m s2m.tools.live_baseline --corpus data/sessions


Generates the whole recording with its exact labels (s2m.shared.generate: every window sees the marking around it),
then for each turn whose listeners were not both already looking at the new speaker, the time from the turn's
start until both do (s2m.shared.geometry.looked_at, the contract's tolerance); a turn where they never do within 5 s is
left out and counted. Live mode cannot look ahead and hears the onset late, so this is the floor it is compared to.

With --corpus, the same measure on the corpus's own motion (the behaviour model's listeners, every session, every
change of speaker): how soon the people the model imitates turn, the reference for any latency goal.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from s2m import paths
from s2m.data.sessions import list_sessions, load_session
from s2m.eval.metrics import gaze_latency_ms, turn_changes
from s2m.shared import features
from s2m.shared.audio import load as load_audio
from s2m.shared.generate import generate
from s2m.shared.labels import read_labels
from s2m.shared.marking import rasterize


def corpus_latency(root: Path) -> dict:
    """The ground truth's listener-gaze latency over every session under root: each turn's ms, and a summary."""
    ms: list[float] = []
    never = turns = 0
    for folder in list_sessions(root):
        s = load_session(folder)
        t = turn_changes(sorted(s.segments))
        v, n = gaze_latency_ms(s.motion, t)
        ms += v
        never += n
        turns += len(t)
    a = np.asarray(ms)
    q = {f"p{k}": float(np.percentile(a, k)) for k in (50, 75, 95)} if a.size else {}
    within = float((a <= 500).mean()) if a.size else None
    return {"gazeMs": ms, "never": never, "turns": turns, **q, "within500": within}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m s2m.tools.live_baseline", description=__doc__)
    ap.add_argument("audio", type=Path, nargs="?")
    ap.add_argument("labels", type=Path, nargs="?")
    ap.add_argument("--model", type=Path)
    ap.add_argument("--corpus", type=Path, help="session folders: the ground truth's own latency instead")
    a = ap.parse_args(argv)
    if a.corpus:
        print(json.dumps(corpus_latency(a.corpus)))
        return 0
    if a.audio is None or a.labels is None:
        ap.error("give AUDIO and LABELS, or --corpus DIR")
    stem = a.model
    if stem is None:
        stem = paths.models() / json.loads((paths.models() / "manifest.json").read_text())["default"]
    x = load_audio(a.audio)
    frames = features.frame_count(x.size)
    segs = read_labels(a.labels, duration=x.size / features.SR)
    motion = generate(x, rasterize(segs, frames), stem)
    ms, never = gaze_latency_ms(motion, segs)
    print(json.dumps({"gazeMs": ms, "never": never, "turns": len(segs)}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
