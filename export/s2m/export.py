"""Export the S2M-Net generator to ONNX with its metadata.

    python -m s2m.export --preset small [--checkpoint ckpt.pt] [--name s2m-small] [--out public/models]

Without --checkpoint the export is an *untrained* model of the real
architecture (seeded), and its metadata says trained: false.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import torch

from . import contracts, meta
from .config import ModelConfig, preset
from .model import load_generator, make_generator

REPO = Path(__file__).resolve().parents[2]


def export_onnx(gen: torch.nn.Module, path: Path, opset: int = 17) -> None:
    gen.eval()
    io = contracts.load("generator-io")
    T = io["windowFrames"]
    speech = torch.zeros(2, T, contracts.SPEECH_DIM)
    marking = torch.zeros(2, T, contracts.MARKING_DIM)
    names_in = [i["name"] for i in io["inputs"]]
    names_out = [o["name"] for o in io["outputs"]]
    with torch.no_grad():
        torch.onnx.export(
            gen,
            (speech, marking),
            str(path),
            input_names=names_in,
            output_names=names_out,
            dynamic_axes={n: {0: "B"} for n in names_in + names_out},
            opset_version=opset,
            dynamo=False,
        )


def check_parity(gen: torch.nn.Module, path: Path, batch_sizes=(1, 3, 5), seed: int = 0) -> float:
    """Max |onnxruntime − torch| over random inputs at batch sizes other than the export's (2)."""
    import onnxruntime as ort

    sess = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    rng = np.random.default_rng(seed)
    worst = 0.0
    gen.eval()
    for b in batch_sizes:
        s = rng.standard_normal((b, contracts.WINDOW, contracts.SPEECH_DIM)).astype(np.float32)
        m = (rng.random((b, contracts.WINDOW, contracts.MARKING_DIM)) > 0.5).astype(np.float32)
        with torch.no_grad():
            ref = gen(torch.from_numpy(s), torch.from_numpy(m)).numpy()
        got = sess.run(["motion"], {"speech": s, "marking": m})[0]
        worst = max(worst, float(np.abs(ref - got).max()))
    return worst


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m s2m.export", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--preset", default="small")
    ap.add_argument("--checkpoint", type=Path, help="a training checkpoint; omit for an untrained export")
    ap.add_argument("--name", help="file stem (default s2m-<preset>[-untrained])")
    ap.add_argument("--out", type=Path, default=REPO / "public" / "models")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--make-default", action="store_true", help="name this model in <out>/manifest.json as the app's default"
    )
    ap.add_argument("--metrics", type=Path, help="metrics.json written by s2m.evaluate, stored in the metadata")
    ap.add_argument(
        "--data-description",
        help="what the model was trained on, in words (shown in the app); default: "
        "the synthetic corpus, with the sessions and minutes the checkpoint's data summary records",
    )
    ap.add_argument(
        "--data",
        type=Path,
        default=REPO / "data" / "samples",
        help="the corpus samples the checkpoint was trained on (for its digest, when the checkpoint lacks it)",
    )
    ap.add_argument(
        "--join",
        choices=["algorithm1", "crossfade"],
        default="algorithm1",
        help="how the app joins windows: the paper's Algorithm 1 (default) or the crossfade (s2m.post)",
    )
    ap.add_argument(
        "--machine", default="unstated", help="what it was trained on, e.g. '2 CPU cores' (stored as given)"
    )
    a = ap.parse_args(argv)

    if a.checkpoint:
        ck = torch.load(a.checkpoint, map_location="cpu", weights_only=False)
        cfg = ModelConfig.from_dict(ck["config"]["model"])
        gen = load_generator(ck)
        stats = ck["data"]
        summ = dict(ck.get("data_summary", {}))
        st_path = a.data / "stats.json"
        if not summ.get("digest") and st_path.exists():
            st = json.loads(st_path.read_text())
            if st.get("motion_min") == stats["motion_min"] and st.get("feature_mean") == stats["feature_mean"]:
                summ["digest"] = st.get("digest")  # same statistics: the corpus this checkpoint was trained on
        frames = sum(v.get("frames", 0) for v in summ.get("counts", {}).values())
        desc = a.data_description or (
            "the project's synthetic three-party corpus (python -m s2m.data.synth: eSpeak NG speech, rule-based "
            f"behavior model); {frames / contracts.FPS / 60:.0f} min in all, trained on the "
            f"{summ.get('counts', {}).get('train', {}).get('frames', 0) / contracts.FPS / 60:.0f}-min training split"
        )
        trained, preset_name = True, ck["config"].get("preset", a.preset)
        csv_path = a.checkpoint.parent / "metrics.csv"
        wall = None
        if csv_path.exists():
            last = csv_path.read_text().strip().splitlines()[-1].split(",")
            wall = float(last[-1])
        tcfg = ck["config"].get("train", {})
        training = {
            "data": desc,
            "samples": summ,
            "steps": ck["step"],
            "epochs": round(
                ck["step"] / max(1, -(-ck["data_summary"]["counts"]["train"]["windows"] // tcfg.get("batch", 128))), 2
            ),
            "wallMinutes": None if wall is None else round(wall / 60, 1),
            "config": tcfg,
            "machine": a.machine,
            "selected": ck.get("val"),
        }
        metrics = {}
        if a.metrics:  # s2m.evaluate's metrics.json: this model's row (its first), the ground truth, the references
            ev = json.loads(a.metrics.read_text())
            metrics = {
                "test": ev["methods"][ev["first"]],
                "groundTruth": ev["ground_truth"],
                "tolerance": ev["tolerance"],
                "others": {
                    k: {m: v[m] for m in ("l2", "fd_pose", "fd_vel", "energy_ratio") if m in v}
                    for k, v in ev["methods"].items()
                    if k != ev["first"]
                },
                "testFrames": ev["test_frames"],
                "command": "python -m s2m.evaluate --model <this model>",
            }
        fmean, fstd, mmin, mmax = stats["feature_mean"], stats["feature_std"], stats["motion_min"], stats["motion_max"]
    else:
        torch.manual_seed(a.seed)
        cfg = preset(a.preset)
        gen = make_generator(cfg)
        trained, preset_name = False, a.preset
        training = {"data": "none: untrained export of the real architecture (random weights, seed %d)" % a.seed}
        metrics = {}
        fmean, fstd = [0.0] * contracts.SPEECH_DIM, [1.0] * contracts.SPEECH_DIM
        mmin, mmax = meta.default_motion_range()

    name = a.name or f"s2m-{preset_name}" + ("" if trained else "-untrained")
    a.out.mkdir(parents=True, exist_ok=True)
    onnx_path, json_path = a.out / f"{name}.onnx", a.out / f"{name}.json"
    tmp = onnx_path.with_suffix(".onnx.part")
    export_onnx(gen, tmp)
    err = check_parity(gen, tmp)
    if err > 1e-5:
        tmp.unlink()
        print(f"error: onnxruntime differs from torch by {err:.2e} (> 1e-5); nothing written", file=sys.stderr)
        return 1
    md = meta.build(
        name=name,
        preset=preset_name,
        cfg=cfg,
        trained=trained,
        feature_mean=fmean,
        feature_std=fstd,
        motion_min=mmin,
        motion_max=mmax,
        training=training,
        metrics=metrics,
    )
    md["exportParityMaxAbs"] = err
    md["post"]["join"] = a.join
    meta.validate(md)
    tmp.replace(onnx_path)
    json_path.write_text(json.dumps(md, indent=1) + "\n", encoding="utf-8")
    if a.make_default:
        (a.out / "manifest.json").write_text(json.dumps({"default": name}) + "\n")
    size = onnx_path.stat().st_size / 1e6
    print(f"wrote {onnx_path} ({size:.1f} MB) and {json_path.name}; parity vs torch {err:.1e}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
