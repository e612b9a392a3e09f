"""A model's metadata (<name>.json beside <name>.onnx), built from its config, statistics, training and metrics;
s2m.shared.meta validates and stamps it (contracts/model-meta.json is the format)."""

from __future__ import annotations

import datetime as _dt

from s2m.model.config import ModelConfig
from s2m.shared import contracts
from s2m.shared.meta import git_commit


def build(
    *,
    name: str,
    preset: str,
    cfg: ModelConfig,
    trained: bool,
    feature_mean,
    feature_std,
    motion_min,
    motion_max,
    training: dict,
    metrics: dict,
    variant: str = "float32",
) -> dict:
    """The metadata of a model; stamp() adds the .onnx file's size and hash once it is written."""
    mm = contracts.load("model-meta")
    io = contracts.load("generator-io")
    return {
        "format": mm["format"],
        "name": name,
        "trained": trained,
        "variant": variant,
        "preset": preset,
        "sizes": cfg.to_dict(),
        "features": contracts.load("features"),
        "featureStats": {"mean": [float(x) for x in feature_mean], "std": [float(x) for x in feature_std]},
        "layout": {
            "channels": contracts.all_channel_names(),
            "eulerOrder": contracts.load("motion-layout")["eulerOrder"],
            "units": contracts.load("motion-layout")["units"],
        },
        "motionRange": {"min": [float(x) for x in motion_min], "max": [float(x) for x in motion_max]},
        "io": {k: io[k] for k in ("windowFrames", "inferenceHop", "inputs", "outputs")},
        "post": dict((k, v) for k, v in mm["post"].items()),
        "training": training,
        "metrics": metrics,
        "commit": git_commit(),
        "createdAt": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
    }
