"""The offline baseline of live mode's listener-gaze latency (printed as JSON for scripts/bench-live.mjs).

    python -m s2m.tools.live_baseline AUDIO LABELS [--model public/models/<name>]

Generates the whole recording with its exact labels (s2m.shared.generate: every window sees the marking around it),
then for each turn whose listeners were not both already looking at the new speaker, the time from the turn's
start until both do (s2m.shared.geometry.looked_at, the contract's tolerance); a turn where they never do within 5 s is
left out and counted. Live mode cannot look ahead and hears the onset late, so this is the floor it is compared to.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from s2m import paths
from s2m.shared import contracts, features
from s2m.shared.audio import load as load_audio
from s2m.shared.generate import generate
from s2m.shared.geometry import looked_at
from s2m.shared.labels import read_labels
from s2m.shared.marking import rasterize


def _both_look(looks: list[np.ndarray], who: int, f: int) -> bool:
    return all(looks[q][f] == who for q in range(3) if q != who)


def gaze_latency_ms(motion: np.ndarray, segs) -> tuple[list[float], int]:
    fps = contracts.FPS
    looks = [looked_at(motion, q) for q in range(3)]
    out: list[float] = []
    never = 0
    for start, _end, who in segs:
        k = int(round(start * fps))
        if k > 0 and _both_look(looks, who, k - 1):
            continue  # already looking at them
        f = next((f for f in range(k, min(len(motion), k + 5 * fps)) if _both_look(looks, who, f)), None)
        if f is None:
            never += 1
        else:
            out.append((f - k) * 1000 / fps)
    return out, never


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m s2m.tools.live_baseline", description=__doc__)
    ap.add_argument("audio", type=Path)
    ap.add_argument("labels", type=Path)
    ap.add_argument("--model", type=Path)
    a = ap.parse_args(argv)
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
