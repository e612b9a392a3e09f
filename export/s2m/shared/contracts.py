"""The shared contracts (../../contracts/*.json), read by the Python side.

The JSON files are the single source of truth; src/contracts/index.ts reads the
same files. Nothing here restates a number that the JSON holds.
"""

from __future__ import annotations

import json
from functools import cache
from pathlib import Path

from s2m import paths


def contracts_dir() -> Path:
    """The folder that holds the contract files (s2m.paths.contracts: S2M_CONTRACTS, the installed package's, or
    the checkout's)."""
    path = paths.contracts()
    if not (path / "motion-layout.json").is_file():
        raise FileNotFoundError(
            f"contract files not found in {path}; run inside the S2M-Net Web checkout, set S2M_REPO to it, "
            "or set S2M_CONTRACTS to its contracts folder"
        )
    return path


@cache
def load(name: str) -> dict:
    """One contract file by stem: 'motion-layout', 'features', 'generator-io', 'model-meta'."""
    with open(contracts_dir() / f"{name}.json", encoding="utf-8") as f:
        return json.load(f)


def tolerance(vector: str) -> dict:
    """How closely a fresh computation must match the committed vector `vector` (contracts/tolerances.json)."""
    return load("tolerances")["vectors"][vector]


def channel_names() -> list[str]:
    """The 44 channel names of one interlocutor, in order (e.g. 'head.x', 'gaze.yaw')."""
    layout = load("motion-layout")
    names = [f"{j['name']}.{a}" for j in layout["joints"] for a in j["axes"]]
    assert len(names) == layout["channelsPerInterlocutor"], "layout joints disagree with the channel count"
    return names


def all_channel_names() -> list[str]:
    """The 132 channel names of a frame: 'p0.head.x' … 'p2.rightHand.z'."""
    n = load("motion-layout")["interlocutors"]
    return [f"p{p}.{c}" for p in range(n) for c in channel_names()]


def seat_positions() -> list[tuple[float, float, float]]:
    """World positions (x, y, z) of the three seats, metres."""
    import math

    seats = load("motion-layout")["seats"]
    return [
        (seats["radius"] * math.sin(math.radians(a)), 0.0, seats["radius"] * math.cos(math.radians(a)))
        for a in seats["azimuthDeg"]
    ]


WINDOW = load("generator-io")["windowFrames"]  # frames per generator window (120)
INFERENCE_BATCH = load("generator-io")["inferenceBatch"]  # windows per run after the first (24), as the browser
SPEECH_DIM = len(load("features")["names"])  # 33
MARKING_DIM = load("motion-layout")["interlocutors"]  # 3
MOTION_DIM = MARKING_DIM * load("motion-layout")["channelsPerInterlocutor"]  # 132
FPS = load("motion-layout")["fps"]
PEOPLE = load("motion-layout")["interlocutors"]  # interlocutors (3)
CHANNELS = load("motion-layout")["channelsPerInterlocutor"]  # motion channels per interlocutor (44)
SR = load("features")["sampleRate"]  # audio sample rate of the features, Hz (16000)
