"""tests/vectors/meta-validation.json: the bundled model's metadata with one fault each, and which problem
s2m.shared.meta.validate names (its code; null: accepted). tests/unit/model-meta.test.ts checks that
src/model/meta.ts validateMeta names the same one for every case."""

from __future__ import annotations

import copy
import json

from s2m import jsonfile, paths
from s2m.shared import meta

VECTOR = "meta-validation.json"

# (name, {dotted path: value}, [dotted paths to delete]); an integer segment indexes a list
CASES = [
    ("the bundled model as shipped", {}, []),
    ("an unknown format", {"format": "s2m-model/0"}, []),
    ("a required field missing", {}, ["onnxSha256"]),
    ("an unknown variant", {"variant": "float64"}, []),
    ("a hash too short", {"onnxSha256": "abc"}, []),
    ("a hash in upper case", {"onnxSha256": "A" * 64}, []),
    ("a size of zero bytes", {"onnxBytes": 0}, []),
    ("a fractional size", {"onnxBytes": 1.5}, []),
    ("a size that is a boolean", {"onnxBytes": True}, []),
    ("an unknown generator structure", {"sizes.arch": "transformer"}, []),
    ("a structure lacking its sizes", {"sizes": {"arch": "conv-gan"}}, []),
    ("another channel order", {"layout.channels.0": "gaze.pitch", "layout.channels.1": "gaze.yaw"}, []),
    ("too few feature means", {"featureStats.mean": [0.0] * 32}, []),
    ("a feature std of zero", {"featureStats.std.3": 0}, []),
    ("a negative feature std", {"featureStats.std.0": -1.0}, []),
    ("a feature std written as text", {"featureStats.std.5": "1"}, []),
    ("too few motion maxima", {"motionRange.max": [1.0] * 131}, []),
]


def _apply(md: dict, sets: dict, deletes: list[str]) -> dict:
    out = copy.deepcopy(md)
    for path, value in sets.items():
        *head, last = path.split(".")
        node = out
        for k in head:
            node = node[int(k)] if isinstance(node, list) else node[k]
        if isinstance(node, list):
            node[int(last)] = value
        else:
            node[last] = value
    for path in deletes:
        out.pop(path)
    return out


def _code(md: dict) -> str | None:
    try:
        meta.validate(md)
    except meta.MetadataError as e:
        return e.code
    return None


def vector() -> dict:
    name = json.loads((paths.models() / "manifest.json").read_text())["default"]
    base = json.loads((paths.models() / f"{name}.json").read_text())
    cases = [
        {"name": n, "set": sets, "delete": deletes, "code": _code(_apply(base, sets, deletes))}
        for n, sets, deletes in CASES
    ]
    return {
        "$comment": "Made by python -m s2m.tools.vectors (s2m.tools.meta_vector). Each case applies `set` (dotted "
        "paths; an integer segment indexes a list) and `delete` to the bundled model's metadata; `code` is the "
        "problem both validators name (null: accepted).",
        "cases": cases,
    }


def differences() -> list[str]:
    want = json.loads((paths.vectors() / VECTOR).read_text())
    got = vector()
    return [] if got["cases"] == want["cases"] else [f"{VECTOR} is stale: run npm run vectors"]


def write() -> None:
    (paths.vectors() / VECTOR).write_text(jsonfile.dumps(vector(), indent=1) + "\n")
