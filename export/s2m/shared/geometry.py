"""Shared geometry: where the seats face and where people look (contracts/geometry.json).

The one definition of gaze, the same as src/motion/gaze.ts and checked on the
shared vectors tests/vectors/gaze.json (`python -m s2m.shared.geometry` writes them):
forward kinematics from the seat along hips → spine → chest → upperChest →
neck → head (offsets from contracts/skeleton.json, each joint's Euler x, y, z
degrees composed in three.js order 'YXZ', R = Ry·Rx·Rz, relative to the
T-pose), then the eyes: the ray starts at the midpoint of the eyes and points
along +Z turned by the eyes' (yaw, pitch). p looks at q when the ray is within
the contract's tolerance of the line to q's eye midpoint.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

from s2m import jsonfile, paths
from s2m.shared import contracts

_LAYOUT = contracts.load("motion-layout")
_GEOMETRY = contracts.load("geometry")
PEOPLE = _LAYOUT["interlocutors"]
CHANNELS = _LAYOUT["channelsPerInterlocutor"]
LOOK_AT_TOLERANCE_DEG = float(_GEOMETRY["gaze"]["lookAtToleranceDeg"])


def seat_facing_deg(p: int) -> float:
    """Yaw (degrees, about +Y) that turns seat p's root from facing +Z to facing the centre."""
    return _LAYOUT["seats"]["azimuthDeg"][p] + _GEOMETRY["seatFacingOffsetDeg"]


def seat_yaw_table(n: int = PEOPLE) -> np.ndarray:
    """[n, n] yaw (degrees) at which seat p sees seat q, relative to p's forward (to the centre), in a group of n
    (contracts/motion-layout.json groups; n = 3: the three seats)."""
    pos = np.array(contracts.group_seat_positions(n))
    out = np.zeros((n, n))
    for p in range(n):
        fwd = -pos[p] / np.linalg.norm(pos[p])
        left = np.array([fwd[2], 0.0, -fwd[0]])  # local +X in world (root rotated by azimuth + 180°)
        for q in range(n):
            if p != q:
                d = pos[q] - pos[p]
                out[p, q] = math.degrees(math.atan2(d @ left, d @ fwd))
    return out


def _offset(name: str) -> np.ndarray:
    for b in contracts.load("skeleton")["bones"]:
        if b["name"] == name:
            return np.array(b["offset"], np.float64)
    raise KeyError(f"contracts/skeleton.json has no bone {name!r} (contracts/geometry.json names it)")


def _channel(name: str) -> int:
    """Index of a joint's first channel within one interlocutor's 44."""
    off = 0
    for j in _LAYOUT["joints"]:
        if j["name"] == name:
            return off
        off += len(j["axes"])
    raise KeyError(f"contracts/motion-layout.json has no joint {name!r}")


_CHAIN = [(_offset(n), _channel(n)) for n in _GEOMETRY["gaze"]["chain"]]
_EYES = np.mean([_offset(n) for n in _GEOMETRY["gaze"]["eyes"]], axis=0)
_GAZE = _channel("gaze")
_FORWARD = np.array(_GEOMETRY["gaze"]["forward"], np.float64)


def _rot(axis: str, deg: np.ndarray) -> np.ndarray:
    """[F, 3, 3] rotations about one axis by deg [F]."""
    a = np.radians(np.asarray(deg, np.float64))
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    if axis == "x":
        m = [[o, z, z], [z, c, -s], [z, s, c]]
    elif axis == "y":
        m = [[c, z, s], [z, o, z], [-s, z, c]]
    else:
        m = [[c, -s, z], [s, c, z], [z, z, o]]
    return np.moveaxis(np.array(m), (0, 1), (-2, -1))  # [3, 3, F] → [F, 3, 3]


def euler_yxz(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
    """[F, 3, 3] rotations of Euler angles (degrees) in three.js order 'YXZ': R = Ry · Rx · Rz."""
    return _rot("y", y) @ _rot("x", x) @ _rot("z", z)


def gaze_rays(channels: np.ndarray, p: int, n: int = PEOPLE) -> tuple[np.ndarray, np.ndarray]:
    """Gaze of interlocutor p of a group of n from p's own channels [F, 44] (degrees) → origin [F, 3] (eye midpoint,
    metres), unit direction [F, 3], both in world space."""
    ch = np.asarray(channels, np.float64).reshape(-1, CHANNELS)  # [F, 44]
    F = ch.shape[0]
    facing = contracts.group_seat_azimuths(n)[p] + _GEOMETRY["seatFacingOffsetDeg"]
    r = np.broadcast_to(_rot("y", np.array([facing]))[0], (F, 3, 3))  # [F, 3, 3]
    pos = np.broadcast_to(np.array(contracts.group_seat_positions(n)[p], np.float64), (F, 3)).copy()  # [F, 3]
    for offset, at in _CHAIN:
        pos += r @ offset
        r = r @ euler_yxz(ch[:, at], ch[:, at + 1], ch[:, at + 2])
    pos += r @ _EYES
    eyes = euler_yxz(ch[:, _GAZE + 1], ch[:, _GAZE], np.zeros(F))  # (pitch about X, yaw about Y)
    d = (r @ eyes) @ _FORWARD  # [F, 3]
    return pos, d / np.linalg.norm(d, axis=1, keepdims=True)


def gaze_angles(motion: np.ndarray, p: int) -> np.ndarray:
    """motion [F, 44·n] degrees (a group of n) → [F, n] angle (degrees) between p's gaze and each q's eye midpoint
    (nan for q = p)."""
    motion = np.asarray(motion, np.float64)
    n = motion.shape[-1] // CHANNELS
    m = motion.reshape(-1, n, CHANNELS)  # [F, n, 44]
    origin, d = gaze_rays(m[:, p], p, n)
    out = np.full((m.shape[0], n), np.nan)
    for q in range(n):
        if q == p:
            continue
        v = gaze_rays(m[:, q], q, n)[0] - origin  # [F, 3]
        # atan2(|v × d|, v · d), not arccos: exact near 0°
        out[:, q] = np.degrees(np.arctan2(np.linalg.norm(np.cross(v, d), axis=1), (v * d).sum(axis=1)))
    return out


def looks_at(motion: np.ndarray, p: int, q: int, tol_deg: float = LOOK_AT_TOLERANCE_DEG) -> np.ndarray:
    """[F] bool: p's gaze is within tol of q's eye midpoint."""
    return gaze_angles(motion, p)[:, q] < tol_deg


def looked_at(motion: np.ndarray, p: int, tol_deg: float = LOOK_AT_TOLERANCE_DEG) -> np.ndarray:
    """[F] whom p looks at (the nearest within tol), −1 for nobody."""
    a = np.nan_to_num(gaze_angles(motion, p), nan=np.inf)
    best = a.argmin(axis=1)
    return np.where(a[np.arange(a.shape[0]), best] < tol_deg, best, -1)


# ---------------------------------------------------------------- shared vectors


def vector_path() -> Path:
    """tests/vectors/gaze.json, read by tests/unit/gaze.test.ts."""
    return paths.vectors() / "gaze.json"


def _hand_frames(names: list[str], yaw_to) -> dict[str, list[float]]:
    """Hand-chosen poses: at rest, heads or eyes alone on someone, gaze shared along the chain, tilts."""

    def frame(**per: dict[str, float]) -> list[float]:
        f = np.zeros((PEOPLE, CHANNELS))
        for key, chans in per.items():
            for n, v in chans.items():
                f[int(key[1:]), names.index(n)] = v
        return f.reshape(-1).tolist()

    return {
        "rest": frame(),
        "heads turned to the next seat": frame(**{f"p{p}": {"head.y": yaw_to[p, (p + 1) % 3]} for p in range(3)}),
        "eyes only to the previous seat": frame(**{f"p{p}": {"gaze.yaw": yaw_to[p, (p + 2) % 3]} for p in range(3)}),
        "shared by torso, neck, head and eyes": frame(
            **{
                f"p{p}": {"spine.y": 4.0, "chest.y": 3.0, "neck.y": 8.0, "head.y": yaw_to[p, (p + 1) % 3] - 25.0}
                | {"gaze.yaw": 10.0}
                for p in range(3)
            }
        ),
        "looking down, then the head tilted back up": frame(
            p0={"gaze.pitch": 20.0, "head.x": -20.0, "head.y": yaw_to[0, 1]},
            p1={"gaze.pitch": 25.0, "gaze.yaw": yaw_to[1, 2]},
            p2={"hips.z": 8.0, "spine.x": 15.0, "head.z": 20.0, "gaze.yaw": yaw_to[2, 0]},
        ),
    }


def _random_frames(seed: int, names: list[str], yaw_to) -> dict[str, list[float]]:
    """Random poses within the joint limits, and small ones with the eyes on someone (either side of the tolerance)."""
    rng = np.random.default_rng(seed)
    lim = np.array([ab for j in _LAYOUT["joints"] for ab in j["limitsDeg"]], np.float64)
    gaze_yaw = names.index("gaze.yaw")
    frames = {}
    for i in range(4):
        frames[f"random {i}"] = np.round(rng.uniform(lim[:, 0], lim[:, 1], (PEOPLE, CHANNELS)), 3).reshape(-1).tolist()
    for i in range(4):
        f = rng.uniform(0.25 * lim[:, 0], 0.25 * lim[:, 1], (PEOPLE, CHANNELS))
        for p in range(PEOPLE):
            f[p, gaze_yaw] = yaw_to[p, (p + 1 + rng.integers(2)) % 3]
        frames[f"random near someone {i}"] = np.round(f, 3).reshape(-1).tolist()
    return frames


def _vector_case(name: str, f: list[float]) -> dict:
    m = np.array(f, np.float64)[None]  # [1, 132]
    rays = [gaze_rays(m.reshape(PEOPLE, CHANNELS)[p][None], p) for p in range(PEOPLE)]
    angles = [gaze_angles(m, p)[0] for p in range(PEOPLE)]
    return {
        "name": name,
        "motion": [round(v, 12) for v in f],
        "origin": [r[0][0].tolist() for r in rays],
        "dir": [r[1][0].tolist() for r in rays],
        "anglesDeg": [[None if np.isnan(a) else float(a) for a in row] for row in angles],
        "lookedAt": [int(looked_at(m, p)[0]) for p in range(PEOPLE)],
    }


def gaze_vector(seed: int = 12) -> dict:
    """Hand-chosen and random frames → every person's gaze ray, angles to the others and whom they look at."""
    names = contracts.channel_names()
    yaw_to = seat_yaw_table()
    frames = _hand_frames(names, yaw_to) | _random_frames(seed, names, yaw_to)
    return {
        "$comment": "Made by python -m s2m.shared.geometry from contracts/geometry.json; checked by "
        "export/tests/shared/test_geometry.py and tests/unit/gaze.test.ts. Per frame: motion [132] degrees; per "
        "person p: origin and dir of the gaze ray, angle to each q's eye midpoint (null for q = p), whom p looks at "
        "(-1: none).",
        "toleranceDeg": LOOK_AT_TOLERANCE_DEG,
        "frames": [_vector_case(name, f) for name, f in frames.items()],
        "groups": [_group_case(n) for n in range(contracts.MIN_PEOPLE, contracts.MAX_PEOPLE + 1)],
    }


def _group_case(n: int) -> dict:
    """A group of n's seats: azimuths, positions and the yaw at which each sees each other."""
    return {
        "n": n,
        "azimuthDeg": contracts.group_seat_azimuths(n),
        "positions": [list(p) for p in contracts.group_seat_positions(n)],
        "yawToDeg": seat_yaw_table(n).tolist(),
    }


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if args:
        print("usage: python -m s2m.shared.geometry   (writes tests/vectors/gaze.json)", file=sys.stderr)
        return 2
    vector = vector_path()
    vector.write_text(jsonfile.dumps(gaze_vector(), indent=1) + "\n")
    print(f"wrote {vector}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
