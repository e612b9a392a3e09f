"""The app's sample conversation, made by the project (nothing downloaded).

    python -m s2m.data.sample [--out public/samples] [--seconds 32] [--seed 15]

Synthesizes one short three-party session with the corpus generator
(s2m.data.synth: eSpeak NG voices, non-overlapping turns) and writes what the
app shows on a first visit and what its voice-activity test listens to:

    conversation.ogg        the mix (Ogg Opus, 16 kHz mono)
    P1.ogg, P2.ogg, P3.ogg  each interlocutor alone (for automatic marking; named as the page names people)
    conversation.txt        the true speaker marking as an Audacity label track
    sample.json             voices, duration, turns

The seed is chosen so that all three interlocutors speak. A rerun with the same
arguments writes the same audio (eSpeak runs in a fresh process).
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import shutil
import tempfile
from pathlib import Path

import soundfile as sf

from s2m import jsonfile
from s2m import paths
from s2m.data.synth import render_session
from s2m.shared.labels import read_labels, write_labels

REPO = paths.repo()


def _render(args):
    seed, seconds, female, out = args
    return render_session(0, seed, seconds, "female" if female else "male", Path(out))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m s2m.data.sample", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--out", type=Path, default=REPO / "public" / "samples")
    ap.add_argument("--seconds", type=float, default=32.0)
    ap.add_argument("--seed", type=int, default=15)
    ap.add_argument("--female", action="store_true")
    a = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        session = Path(tmp) / "session"
        with mp.get_context("spawn").Pool(1) as pool:
            info = pool.apply(_render, ((a.seed, a.seconds, a.female, str(session)),))
        segs = read_labels(session / "marking.csv")
        speakers = {q for _, _, q in segs}
        if speakers != {0, 1, 2}:
            raise SystemExit(
                f"seed {a.seed}: only interlocutors {sorted(q + 1 for q in speakers)} speak; try another --seed"
            )
        a.out.mkdir(parents=True, exist_ok=True)
        for src, dst in [("mix", "conversation")] + [(f"p{q}", f"P{q + 1}") for q in range(3)]:
            y, sr = sf.read(session / f"{src}.wav", dtype="float32")
            sf.write(a.out / f"{dst}.ogg", y, sr, format="OGG", subtype="OPUS")
        write_labels(a.out / "conversation.txt", segs)
        shutil.copy(session / "marking.csv", a.out / "conversation.csv")
    meta = {
        # shown on the page: in the user's words (the commands are in "madeBy")
        "what": "A sample three-party conversation synthesized by the project: three computer voices (eSpeak NG) "
        "taking turns as the project's behaviour model plans them. Not a recording of people.",
        "madeBy": "python -m s2m.data.sample (turns planned by s2m.data.synth)",
        "seconds": round(info["seconds"], 3),
        "turns": info["turns"],
        "voices": info["voices"],
        "seed": a.seed,
    }
    (a.out / "sample.json").write_text(jsonfile.dumps(meta, indent=1) + "\n")
    print(f"{a.out}: {info['seconds']:.1f} s, {info['turns']} turns, speakers {sorted(q + 1 for q in speakers)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
