"""Measure int8 dynamic quantization of an exported generator.

    python -m s2m.tools.quantize --model public/models/<name> [--data data/samples] [--model-only]

Writes <out>/<name>-int8.onnx (onnxruntime.quantization.quantize_dynamic, weights
int8) with its metadata <name>-int8.json (variant int8, the float model's
statistics, its own size and hash) and prints size, native speed and the L2
change on the held-out split;
scripts/bench-quant.mjs measures onnxruntime-web speed. Not shipped unless the
metrics hold (see docs/model-card.md). --model-only writes the int8 model and its
metadata without the held-out comparison (npm run bench times it in the browser
and needs no corpus).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from s2m import jsonfile
from s2m.data.atomic import write_atomic
from s2m.data.dataset import Windows
from s2m.shared import meta as meta_mod
from s2m.shared import noise
from s2m.shared.generate import onnx_generator


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m s2m.tools.quantize")
    ap.add_argument("--model", type=Path, required=True)
    ap.add_argument("--data", type=Path, default=Path("data/samples"))
    ap.add_argument("--out", type=Path, default=Path("test-output/quant"))
    ap.add_argument("--model-only", action="store_true", help="write the int8 model only, no held-out comparison")
    a = ap.parse_args(argv)
    import onnxruntime as ort
    from onnxruntime.quantization import QuantType, quantize_dynamic

    a.out.mkdir(parents=True, exist_ok=True)
    src = Path(f"{a.model}.onnx")
    dst = a.out / f"{src.stem}-int8.onnx"
    quantize_dynamic(str(src), str(dst), weight_type=QuantType.QInt8)
    md = json.loads(Path(f"{a.model}.json").read_text())
    meta_mod.validate(md)
    md.update(name=f"{md['name']}-int8", variant="int8")
    md["training"] = {**md["training"], "quantizedFrom": f"{src.name} (onnxruntime quantize_dynamic, int8 weights)"}
    md[
        "metrics"
    ] = {}  # the float model's scores are not this model's: evaluate it (python -m s2m.eval.evaluate --model …)
    meta_mod.stamp(md, dst)
    meta_mod.validate(md)
    text = json.dumps(md, indent=1) + "\n"
    write_atomic(dst.with_suffix(".json"), lambda tmp: tmp.write_text(text, encoding="utf-8"))
    if a.model_only:
        print(f"wrote {dst} and its metadata (no held-out comparison: --model-only)")
        return 0
    te = Windows(a.data, "test")
    idx = np.arange(0, len(te), max(1, len(te) // 256))
    s, m, y = (t.numpy() for t in te.batch(idx))
    res = {}
    z = noise.windows(0, int(md["sizes"].get("noise", 0)), te.starts[idx], s.shape[1])  # take 0, by absolute frame
    for label, path in (("float32", src), ("int8", dst)):
        gen = onnx_generator(ort.InferenceSession(str(path), providers=["CPUExecutionProvider"]), md)
        t0 = time.perf_counter()
        out = np.concatenate(
            [gen(s[i : i + 8], m[i : i + 8], z[i : i + 8] if gen.noise else None) for i in range(0, len(idx), 8)]
        )
        res[label] = {
            "bytes": path.stat().st_size,
            "ms_per_window": (time.perf_counter() - t0) * 1e3 / len(idx),
            "l2": float(((out - y) ** 2).mean()),
        }
    res["l2_change"] = res["int8"]["l2"] / res["float32"]["l2"] - 1
    print(json.dumps(res, indent=1))
    (a.out / "quantization.json").write_text(jsonfile.dumps(res, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
