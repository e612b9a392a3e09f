"""Native onnxruntime timings for the benchmark table (scripts/bench.mjs).

    python -m s2m.tools.bench --model public/models/<name> --seconds 97.1 145.1 214.2

Prints JSON: per length, the generator time for its windows (batched as the
browser Worker batches them: one window, then contracts.INFERENCE_BATCH) and the
Python post-processing time, on this machine.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from s2m.shared import contracts, noise, post
from s2m.shared.features import SR, frame_count
from s2m.shared.generate import onnx_generator


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m s2m.tools.bench")
    ap.add_argument("--model", required=True)
    ap.add_argument("--seconds", type=float, nargs="+", default=[97.1, 145.1, 214.2])
    ap.add_argument("--threads", type=int, default=2)
    a = ap.parse_args(argv)
    import onnxruntime as ort

    so = ort.SessionOptions()
    so.intra_op_num_threads = a.threads
    sess = ort.InferenceSession(f"{a.model}.onnx", so, providers=["CPUExecutionProvider"])
    md = json.loads(Path(f"{a.model}.json").read_text())
    T, hop, B = contracts.WINDOW, md["io"]["inferenceHop"], contracts.INFERENCE_BATCH
    rng = np.random.default_rng(0)
    gen = onnx_generator(sess, md)  # with the take's noise when the model takes it
    z = noise.windows(0, gen.noise, [0], T) if gen.noise else None
    gen(np.zeros((1, T, 33), np.float32), np.zeros((1, T, 3), np.float32), z)
    rows = []
    for s in a.seconds:
        frames = frame_count(int(round(s * SR)))
        starts = post.plan_windows(frames, T, hop)
        n = len(starts)
        sp = rng.standard_normal((n, T, 33)).astype(np.float32)
        mk = np.zeros((n, T, 3), np.float32)
        zs = noise.windows(0, gen.noise, starts, T) if gen.noise else [None] * n
        best = 1e9
        for _ in range(3):
            t0 = time.perf_counter()
            bounds = [0, *range(1, n, B), n]
            outs = [
                gen(sp[i:j], mk[i:j], zs[i:j] if gen.noise else None) for i, j in zip(bounds, bounds[1:], strict=False)
            ]
            best = min(best, time.perf_counter() - t0)
        w = np.concatenate(outs)
        t0 = time.perf_counter()
        post.assemble(w, frames, md["post"])
        rows.append(
            {"seconds": s, "windows": n, "inference_ms": best * 1e3, "post_ms": (time.perf_counter() - t0) * 1e3}
        )
    print(json.dumps(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
