"""Do speakers gesture more than listeners on speech the corpus never used?

    python -m s2m.tools.unseen --model public/models/NAME.onnx [--seconds 60] [--seed 7]

Synthesizes a three-party conversation in eSpeak NG voices the corpus never
uses (British RP, Caribbean and Scottish English accents with the variants
`m5`, `anika`, `david`) at speaking rates outside the corpus's 150–186 wpm (125 and
205–215 wpm), with its true turn marking, runs the app's pipeline
(s2m.shared.generate) and prints, per interlocutor, the arm energy while speaking over
the arm energy while listening (goal: ≥ 2 for every one). Writes nothing.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from s2m.data import tts
from s2m.data.language import sentence
from s2m.eval import metrics
from s2m.shared import features
from s2m.shared.audio import resample
from s2m.shared.generate import generate
from s2m.shared.marking import rasterize

VOICES = [("en-gb-x-rp+m5", 125, 44), ("en-029+anika", 215, 62), ("en-gb-scotland+david", 205, 40)]


def conversation(seconds: float, seed: int) -> tuple[np.ndarray, list[tuple[float, float, int]]]:
    rng = np.random.default_rng(seed)
    parts, segs, t, who = [], [], 0.3, 0
    parts.append(np.zeros(int(0.3 * features.SR), np.float32))
    while t < seconds:
        v, rate, pitch = VOICES[who]
        y = np.concatenate(
            [
                resample(*tts.synthesize_isolated(sentence(rng), v, rate, pitch, 60), features.SR)
                for _ in range(int(rng.integers(1, 4)))
            ]
        )
        parts.append(y.astype(np.float32))
        segs.append((t, t + y.size / features.SR, who))
        gap = float(rng.uniform(0.2, 0.8))
        parts.append(np.zeros(int(gap * features.SR), np.float32))
        t += y.size / features.SR + gap
        who = (who + 1 + int(rng.integers(2))) % 3
    return np.concatenate(parts), segs


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m s2m.tools.unseen", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--model", type=Path, required=True, help="an exported model (.onnx, with its .json beside it)")
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--seed", type=int, default=7)
    a = ap.parse_args(argv)
    x, segs = conversation(a.seconds, a.seed)
    frames = features.frame_count(x.size)
    mk = rasterize(segs, frames)
    stem = a.model.with_suffix("") if a.model.suffix == ".onnx" else a.model
    motion = generate(x, mk, stem)
    per = metrics.per_interlocutor_ratio(motion, mk)
    out = {
        "model": str(a.model),
        "seconds": x.size / features.SR,
        "turns": len(segs),
        "voices": VOICES,
        "ratio_per_interlocutor": per,
        "pooled": metrics.speaker_listener_energy_ratio(motion, mk),
        "goal_met": bool(all(r >= 2.0 for r in per)),
    }
    print(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
