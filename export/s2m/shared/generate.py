"""The Python reference of the browser's generation pipeline (onnxruntime).

    python -m s2m.shared.generate AUDIO --marking LABELS [--model public/models/<name>] -o motion.npy

AUDIO: any file soundfile reads. LABELS: an Audacity label track (start<TAB>end<TAB>label,
label P1/P2/P3 or 1/2/3, 1-based, as the app exports) or CSV 'start,end,speaker' (0-based); s2m.shared.labels reads
both.
Writes motion [frames, 132] in degrees (float32). The steps are the browser's:
level → features → z-score → windows of 120 every 90 (last padded) → generator →
Algorithm 1 per interlocutor → Savitzky–Golay → trim → denormalise.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from s2m import paths
from s2m.shared import contracts, features, level, noise, post
from s2m.shared import meta as meta_mod
from s2m.shared.audio import load as load_audio
from s2m.shared.labels import LabelError, read_labels
from s2m.shared.marking import MarkingError, check_people, rasterize


def onnx_generator(sess, md: dict):
    """gen(speech, marking[, noise]) of an onnxruntime session of a model with metadata md; gen.noise is its noise
    channels (0: it takes no noise input)."""
    n = int(md.get("sizes", {}).get("noise", 0) or 0)

    def gen(s, m, z=None):
        feeds = {"speech": s, "marking": m, **({noise.SPEC["name"]: z} if n else {})}
        return sess.run(["motion"], feeds)[0]

    gen.noise = n
    return gen


def generate(audio16k: np.ndarray, marking: np.ndarray, model_stem: Path, take: int = 0) -> np.ndarray:
    import onnxruntime as ort

    md = json.loads(Path(f"{model_stem}.json").read_text())
    meta_mod.validate(md)
    meta_mod.check_model_file(md, Path(f"{model_stem}.onnx"))
    sess = ort.InferenceSession(f"{model_stem}.onnx", providers=["CPUExecutionProvider"])
    f = features.extract(level.normalize(audio16k)[0])  # the corpus's level first (contracts/speech-level.json)
    frames = f.shape[0]
    x = features.normalize(f, md["featureStats"]["mean"], md["featureStats"]["std"])
    return run_windows(onnx_generator(sess, md), x, marking[:frames], md, take=take)


def run_windows(gen, speech: np.ndarray, marking: np.ndarray, md: dict, batch: int = 32, take: int = 0) -> np.ndarray:
    """Normalised features [F, 33] + marking [F, 3] → motion [F, 132] degrees.

    gen(speech [B, 120, 33], marking [B, 120, 3]) → normalised motion [B, 120, 132]; a gen with a `noise` attribute
    > 0 is called gen(speech, marking, noise [B, 120, noise]) with the noise of take `take` (s2m.shared.noise)."""
    n = int(getattr(gen, "noise", 0) or 0)
    T, hop = md["io"]["windowFrames"], md["io"]["inferenceHop"]
    frames = speech.shape[0]
    starts = post.plan_windows(frames, T, hop)
    pad = starts[-1] + T - frames
    s = np.concatenate([speech, np.zeros((pad, speech.shape[1]), np.float32)])
    m = np.concatenate([marking, np.zeros((pad, marking.shape[1]), np.float32)])
    outs = []
    for i in range(0, len(starts), batch):
        idx = np.array(starts[i : i + batch])[:, None] + np.arange(T)
        args = (s[idx].astype(np.float32), m[idx].astype(np.float32))
        outs.append(gen(*args, noise.windows(take, n, starts[i : i + batch], T)) if n else gen(*args))
    norm = post.assemble(np.concatenate(outs), frames, md["post"])
    lo, hi = np.asarray(md["motionRange"]["min"], np.float32), np.asarray(md["motionRange"]["max"], np.float32)
    return (lo + norm * (hi - lo)).astype(np.float32)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m s2m.shared.generate", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("audio", type=Path)
    ap.add_argument("--marking", type=Path, required=True)
    ap.add_argument("--model", type=Path, help="model path without extension (default: the bundled model)")
    ap.add_argument("-o", "--out", type=Path, required=True)
    ap.add_argument("--take", type=int, default=0, help="the take (noise seed) of a model with a noise input")
    a = ap.parse_args(argv)
    stem = a.model
    if stem is None:
        name = json.loads((paths.models() / "manifest.json").read_text())["default"]
        stem = paths.models() / name
    x = load_audio(a.audio)
    frames = features.frame_count(x.size)
    try:
        segs = read_labels(a.marking, duration=x.size / features.SR)
        check_people(segs, contracts.MARKING_DIM, f"the model {Path(stem).name}")
    except (LabelError, MarkingError) as e:
        print(f"error: {a.marking}: {e}", file=sys.stderr)
        return 2
    try:
        motion = generate(x, rasterize(segs, frames), stem, a.take)
    except (meta_mod.MetadataError, FileNotFoundError) as e:
        print(f"error: {stem}: {e}", file=sys.stderr)
        return 2
    np.save(a.out, motion)
    frames, channels = motion.shape
    print(f"wrote {a.out}: {frames} frames × {channels} channels ({frames / contracts.FPS:.1f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
