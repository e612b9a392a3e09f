"""tests/vectors/life.json: inputs and expected outputs of s2m.shared.life, read by tests/unit/life.test.ts.

Cases: the sample conversation's first 8 s (its mix's features and marking, a gaze with shifts), three people with
their own levels, and a silent then DC-offset recording that everyone is marked speaking in."""

from __future__ import annotations

import json

import numpy as np

from s2m import jsonfile
from s2m.shared import contracts, life
from s2m.tools.vector_files import OUT, REPO, differences

VECTOR = OUT / "life.json"
FRAMES = 240


def _gaze(f: int, rng) -> np.ndarray:
    """[F × 3 × 2]: still stretches and jumps (gaze shifts) every 1–2 s."""
    g = np.zeros((f, 3, 2))
    for p in range(3):
        k = 0
        while k < f:
            n = int(rng.integers(30, 60))
            g[k : k + n, p] = rng.uniform(-20, 20, 2)
            k += n
    return g.round(3)


def _sample() -> dict:
    from s2m.eval import life_report
    from s2m.shared import features

    _, mix, mark = life_report.sample(REPO)
    levels, tilts, voiced = life.mix_inputs(features.extract(mix)[:FRAMES])
    return {"levels": levels, "tilts": tilts, "voiced": voiced, "marking": mark[:FRAMES]}


def _own_levels(rng) -> dict:
    f = FRAMES // 2
    on = (np.arange(f)[:, None] // 40 + np.arange(3)) % 3 == 0
    levels = np.where(on, rng.uniform(40, 180, (f, 3)), rng.uniform(0, 8, (f, 3)))
    return {"levels": levels.round(3), "tilts": rng.uniform(-40, 80, (f, 3)).round(3), "voiced": on, "marking": on}


def _silence_then_dc() -> dict:
    f = 120
    levels = np.where(np.arange(f) < 60, 0.0, 12.98)[:, None].repeat(3, 1)
    return {"levels": levels, "tilts": np.zeros((f, 3)), "voiced": np.zeros((f, 3), bool), "marking": np.ones((f, 3))}


def cases() -> dict[str, dict]:
    rng = np.random.default_rng(22)
    out = {"sample": _sample(), "own-levels": _own_levels(rng), "silence-then-dc": _silence_then_dc()}
    for c in out.values():
        c["gaze"] = _gaze(len(c["marking"]), rng)
    return out


def _case(inputs: dict, seed: int) -> dict:
    got = life.compute(inputs["levels"], inputs["tilts"], inputs["voiced"], inputs["marking"], inputs["gaze"], seed)
    flat = lambda a, t=float: [t(v) for v in np.asarray(a).reshape(-1)]  # noqa: E731
    return {
        "seed": seed,
        "frames": len(inputs["marking"]),
        "levels": flat(np.asarray(inputs["levels"], np.float32)),
        "tilts": flat(np.asarray(inputs["tilts"], np.float32)),
        "voiced": flat(inputs["voiced"], int),
        "marking": flat(inputs["marking"], int),
        "gaze": flat(inputs["gaze"]),
        "face": flat(got["face"]),
        "breath": flat(got["breath"]),
        "saccade": flat(got["saccade"]),
    }


def vector() -> dict:
    # the inputs as the file stores them (float32 levels), so both languages start from the same numbers
    return {name: _case(_as_stored(c), seed) for seed, (name, c) in enumerate(cases().items(), start=7)}


def _as_stored(c: dict) -> dict:
    return {**c, "levels": np.asarray(c["levels"], np.float32), "tilts": np.asarray(c["tilts"], np.float32)}


def write() -> None:
    VECTOR.write_text(jsonfile.dumps(vector()) + "\n")


def vector_differences() -> list[str]:
    t = contracts.tolerance("life")
    want = json.loads(VECTOR.read_text())
    return differences(want, json.loads(json.dumps(vector())), 0.0, t["absolute"], "life")
