"""Live mode's generator at the edge of its window, on a held-out split: how soon both listeners look at a new
speaker, and how much the speakers' arms move, next to the same model generated offline and the ground truth.

    python -m s2m.tools.live_edge --model public/models/s2m-conv-gan [--split test] [--data data/samples]
    python -m s2m.tools.live_edge --model public/models/s2m-conv-gan --real   # assets/realspeech, no ground truth

Live mode (src/live/engine.ts) runs one window every `tick` frames over the last 120 frames heard and shows its
frames up to `lookahead` before the newest (the model's sizes: 0 unless it is causal). This replays that on the
split's blocks with their exact features and marking (no voice activity, no joining: the generator alone), so a
generator can be chosen for live mode on hundreds of turns rather than the benchmark's eight. Prints JSON: per
source (truth, offline, live) the listeners' gaze latency after each change of speaker (s2m.tools.live_baseline's
measure: p50 / p95 ms, turns never looked at within 5 s) and the speaking arms' median speed² and pose std per
interlocutor (s2m.eval.arms).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from s2m import paths
from s2m.data.splits import load_blocks
from s2m.eval import arms
from s2m.eval.metrics import gaze_latency_ms, turn_changes
from s2m.shared import contracts, noise
from s2m.shared import meta as meta_mod
from s2m.shared.generate import onnx_generator, run_windows
from s2m.shared.marking import segments_from_frames

T = contracts.WINDOW


def lookahead(md: dict) -> int:
    """Frames live mode waits for after the newest frame it shows (contracts/model-meta.json `causal`)."""
    return int(md["sizes"]["lookahead"]) if md["sizes"].get("causal") is True else 0


def live_frames(gen, speech: np.ndarray, marking: np.ndarray, ahead: int, tick: int = 2, batch: int = 64) -> np.ndarray:
    """Normalised features [F, 33] + marking [F, 3] → normalised motion [F, 132] as live mode shows it: frame k
    comes from the window whose newest frame is k + ahead rounded up to live mode's tick, at the row that is frame k.
    The block's last `ahead` frames see its last frame repeated (a stream's end, which live mode never shows)."""
    F = speech.shape[0]
    # live mode generates once `tick` more frames can be shown: shown frames 0 … tick − 1 from the window ending at
    # frame tick − 1 + ahead, and so on
    ends = list(range(ahead + tick - 1, F + ahead, tick))
    if ends[-1] < F - 1 + ahead:  # the last frames: one more window, as live mode's last tick
        ends.append(F - 1 + ahead)
    out = np.zeros((F, contracts.MOTION_DIM), np.float32)
    n = int(getattr(gen, "noise", 0) or 0)  # take 0's noise by absolute frame; before frame 0, frame 0's
    z_all = noise.frames(0, n, 0, ends[-1] + 1) if n else None
    for i in range(0, len(ends), batch):
        e = np.asarray(ends[i : i + batch])
        # before frame 0 a window repeats frame 0, as live mode does (and the block's last frame after its end)
        rows = e[:, None] - T + 1 + np.arange(T)[None]
        idx = np.clip(rows, 0, F - 1)
        args = (speech[idx].astype(np.float32), marking[idx].astype(np.float32))
        y = gen(*args, z_all[np.maximum(rows, 0)]) if n else gen(*args)
        for j, end in enumerate(e):
            for lag in range(tick):  # the tick's frames, newest last
                k = end - ahead - lag
                if 0 <= k < F:
                    out[k] = y[j, T - 1 - ahead - lag]
    return out


def summary(ms: list[float], never: int) -> dict:
    a = np.asarray(ms)
    q = {f"p{k}": float(np.percentile(a, k)) for k in (50, 95)} if a.size else {}
    return {**q, "turns": int(a.size), "never": never}


def _open(model: Path):
    """A model stem → (its validated metadata, gen(speech [B, 120, 33], marking [B, 120, 3]) → motion)."""
    import onnxruntime as ort

    md = json.loads(Path(f"{model}.json").read_text())
    meta_mod.validate(md)
    sess = ort.InferenceSession(f"{model}.onnx", providers=["CPUExecutionProvider"])
    return md, onnx_generator(sess, md)


def measure(model: Path, data: Path, split: str, sessions: Path | None, tick: int) -> dict:
    md, gen = _open(model)
    blocks, stats = load_blocks(data, split, sessions)
    lo, hi = np.asarray(stats["motion_min"], np.float32), np.asarray(stats["motion_max"], np.float32)
    ahead = lookahead(md)
    got: dict[str, dict] = {k: {"ms": [], "never": 0, "arms": []} for k in ("truth", "offline", "live")}
    for b in blocks:
        segs = turn_changes(segments_from_frames(b.marking))
        motions = {
            "truth": lo + b.motion * (hi - lo),
            "offline": run_windows(gen, b.speech, b.marking, md),
            "live": lo + live_frames(gen, b.speech, b.marking, ahead, tick) * (hi - lo),
        }
        for k, m in motions.items():
            v, n = gaze_latency_ms(m, segs)
            got[k]["ms"] += v
            got[k]["never"] += n
            got[k]["arms"].append(arms.speaking_arms(m, b.marking, b.energy))
    out = {"model": md["name"], "lookahead": ahead, "tick": tick, "split": split}
    for k, g in got.items():
        out[k] = {
            "gaze": summary(g["ms"], g["never"]),
            "speed2": arms.pooled(g["arms"], "speed2"),
            "pose_std": arms.pooled(g["arms"], "pose_std"),
            "corr": arms.pooled(g["arms"], "corr"),
        }
    return out


def measure_real(model: Path, clips: Path, tick: int) -> dict:
    """The same replay on the real-speech conversations (s2m.eval.realspeech: assets/realspeech, no ground truth):
    per conversation, offline and live, the speaking-arm measures and the listeners' gaze latency."""
    from s2m.eval import realspeech
    from s2m.shared import features, level

    md, gen = _open(model)
    ahead = lookahead(md)
    lo, hi = np.asarray(md["motionRange"]["min"], np.float32), np.asarray(md["motionRange"]["max"], np.float32)
    st = md["featureStats"]
    out = {"model": md["name"], "lookahead": ahead, "tick": tick, "conversations": {}}
    for name, spec in json.loads((clips / "conversations.json").read_text())["conversations"].items():
        audio, marking = realspeech.assemble(spec, clips)
        x = features.normalize(features.extract(level.normalize(audio)[0]), st["mean"], st["std"])
        marking = marking[: x.shape[0]]
        segs = turn_changes(segments_from_frames(marking))
        row = {}
        for k, m in (
            ("offline", run_windows(gen, x, marking, md)),
            ("live", lo + live_frames(gen, x, marking, ahead, tick) * (hi - lo)),
        ):
            v, n = gaze_latency_ms(m, segs)
            row[k] = {**realspeech.measure(m, marking, audio), "gaze": summary(v, n)}
        out["conversations"][name] = row
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m s2m.tools.live_edge", description=__doc__)
    ap.add_argument("--model", type=Path, help="model stem (default: the manifest's live model)")
    ap.add_argument("--data", type=Path, default=Path("data/samples"))
    ap.add_argument("--sessions", type=Path, default=Path("data/sessions"))
    ap.add_argument("--split", default="test", choices=["val", "test"])
    ap.add_argument("--tick", type=int, default=2)
    ap.add_argument(
        "--real",
        type=Path,
        nargs="?",
        const=paths.repo() / "assets" / "realspeech",
        help="the real-speech conversations instead (default assets/realspeech)",
    )
    a = ap.parse_args(argv)
    stem = a.model
    if stem is None:
        manifest = json.loads((paths.models() / "manifest.json").read_text())
        stem = paths.models() / manifest.get("live", manifest["default"])
    if a.real:
        print(json.dumps(measure_real(stem, a.real, a.tick), indent=1))
        return 0
    sessions = a.sessions if a.sessions.exists() else None
    print(json.dumps(measure(stem, a.data, a.split, sessions, a.tick), indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
