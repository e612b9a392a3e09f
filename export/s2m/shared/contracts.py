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


GROUPS = load("motion-layout")["groups"]
MIN_PEOPLE, MAX_PEOPLE = int(GROUPS["minPeople"]), int(GROUPS["maxPeople"])


def check_group(n: int) -> None:
    """Raises ValueError unless n people can be seated (contracts/motion-layout.json groups)."""
    if not (isinstance(n, int) and MIN_PEOPLE <= n <= MAX_PEOPLE):
        raise ValueError(f"a conversation has {MIN_PEOPLE} to {MAX_PEOPLE} people, not {n}")


def group_seat_azimuths(n: int) -> list[float]:
    """Azimuth (degrees, in (−180, 180]) of each seat of a group of n (contracts/motion-layout.json groups)."""
    check_group(n)
    az = [180.0 + ((n - 1) / 2 - p) * 360.0 / n for p in range(n)]
    return [a - 360.0 if a > 180.0 else a for a in az]  # 180 + at most 180·(n − 1)/n: only the top wraps


def group_radius(n: int) -> float:
    """Distance (metres) of a group of n's seats from the centre: neighbours as far apart as the three seats."""
    import math

    check_group(n)
    s = lambda d: math.sin(math.radians(d))  # noqa: E731
    return load("motion-layout")["seats"]["radius"] * s(60.0) / s(180.0 / n)


def group_seat_positions(n: int) -> list[tuple[float, float, float]]:
    """World positions (x, y, z) of a group of n's seats, metres; n = 3 gives seat_positions() exactly."""
    import math

    r = group_radius(n)
    return [(r * math.sin(math.radians(a)), 0.0, r * math.cos(math.radians(a))) for a in group_seat_azimuths(n)]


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
