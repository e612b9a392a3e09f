"""The generators an evaluation compares: exported ONNX models (with their own normalisation) and training
checkpoints, each as gen(speech [B, 120, 33], marking [B, 120, 3][, noise]) → motion [B, 120, 132] in the corpus's
units (gen.noise: its noise channels, s2m.shared.generate.run_windows)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from s2m.shared import contracts


class EvalError(ValueError):
    pass


def onnx_method(path: Path, stats: dict):
    """gen(speech, marking) in the corpus's normalisation from an exported model with its own statistics."""
    import onnxruntime as ort

    from s2m.shared import meta as meta_mod
    from s2m.shared.generate import onnx_generator

    path = Path(path)
    stem = path.with_suffix("") if path.suffix == ".onnx" else path
    if not Path(f"{stem}.onnx").exists() or not Path(f"{stem}.json").exists():
        raise EvalError(f"{stem}.onnx and {stem}.json must both exist (an export of python -m s2m.model.export)")
    md = json.loads(Path(f"{stem}.json").read_text())
    try:
        meta_mod.validate(md)
        meta_mod.check_model_file(md, Path(f"{stem}.onnx"))
    except meta_mod.MetadataError as e:
        raise EvalError(f"{stem}.json: {e}") from None
    corpus_features = stats.get("features", contracts.load("features"))
    if md["features"] != corpus_features:
        diff = sorted(
            k for k in set(md["features"]) | set(corpus_features) if md["features"].get(k) != corpus_features.get(k)
        )
        raise EvalError(
            f"{stem}: its feature configuration differs from the corpus's in {diff}; rebuild the corpus "
            "with the model's contracts/features.json or evaluate a model trained on this corpus"
        )
    sess = ort.InferenceSession(f"{stem}.onnx", providers=["CPUExecutionProvider"])
    cm, cs = np.asarray(stats["feature_mean"], np.float32), np.asarray(stats["feature_std"], np.float32)
    mm, ms = np.asarray(md["featureStats"]["mean"], np.float32), np.asarray(md["featureStats"]["std"], np.float32)
    clo, chi = np.asarray(stats["motion_min"], np.float32), np.asarray(stats["motion_max"], np.float32)
    mlo, mhi = np.asarray(md["motionRange"]["min"], np.float32), np.asarray(md["motionRange"]["max"], np.float32)

    run = onnx_generator(sess, md)

    def gen(s, m, z=None):
        x = ((s * cs + cm - mm) / ms).astype(np.float32)  # corpus z-scores → the model's
        y = run(x, m, z)
        return ((mlo + y * (mhi - mlo) - clo) / (chi - clo)).astype(np.float32)  # the model's range → the corpus's

    gen.noise = run.noise
    return gen, md


def checkpoint_method(path: Path):
    import torch

    from s2m.model.factory import load_generator

    torch.set_num_threads(1)  # windows are small; more threads only contend (and with a training run beside it, stall)
    ck = torch.load(path, map_location="cpu", weights_only=False)
    g = load_generator(ck)

    def gen(s, m, z=None):
        with torch.no_grad():
            noise = () if z is None else (torch.from_numpy(z),)
            return g(torch.from_numpy(s), torch.from_numpy(m), *noise).numpy()

    gen.noise = int(ck["config"]["model"].get("noise", 0))
    return gen, ck
