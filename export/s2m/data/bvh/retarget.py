"""Retargeting: a BVH skeleton (VRM, Mixamo-style or Talking-With-Hands/DAZ-style names) → the 44-channel layout."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from s2m.shared import contracts
from s2m.data.bvh.reader import BVH, BVHError

NAME_MAPS: dict[str, dict[str, list[str]]] = {
    # our own export (VRM humanoid names)
    "vrm": {
        j: [j]
        for j in [
            "hips",
            "spine",
            "chest",
            "upperChest",
            "neck",
            "head",
            "leftEye",
            "rightEye",
            "leftShoulder",
            "rightShoulder",
            "leftUpperArm",
            "rightUpperArm",
            "leftLowerArm",
            "rightLowerArm",
            "leftHand",
            "rightHand",
        ]
    },
    # Mixamo-style rigs (with or without the 'mixamorig:' prefix)
    "mixamo": {
        "hips": ["Hips"],
        "spine": ["Spine"],
        "chest": ["Spine1"],
        "upperChest": ["Spine2"],
        "neck": ["Neck"],
        "head": ["Head"],
        "leftEye": ["LeftEye"],
        "rightEye": ["RightEye"],
        "leftShoulder": ["LeftShoulder"],
        "rightShoulder": ["RightShoulder"],
        "leftUpperArm": ["LeftArm"],
        "rightUpperArm": ["RightArm"],
        "leftLowerArm": ["LeftForeArm"],
        "rightLowerArm": ["RightForeArm"],
        "leftHand": ["LeftHand"],
        "rightHand": ["RightHand"],
    },
    # Talking-With-Hands / DAZ / CMU-style names
    "twh": {
        "hips": ["hip", "Hips", "pelvis"],
        "spine": ["abdomen", "abdomenLower", "spine"],
        "chest": ["chest", "abdomenUpper", "spine1"],
        "upperChest": ["chestUpper", "spine2", "spine3"],
        "neck": ["neck", "neckLower"],
        "head": ["head"],
        "leftEye": ["lEye"],
        "rightEye": ["rEye"],
        "leftShoulder": ["lCollar", "lShoulder"],
        "rightShoulder": ["rCollar", "rShoulder"],
        "leftUpperArm": ["lShldr", "lShldrBend", "lUpperArm"],
        "rightUpperArm": ["rShldr", "rShldrBend", "rUpperArm"],
        "leftLowerArm": ["lForeArm", "lForearmBend", "lLowerArm"],
        "rightLowerArm": ["rForeArm", "rForearmBend", "rLowerArm"],
        "leftHand": ["lHand"],
        "rightHand": ["rHand"],
    },
}
REQUIRED = [
    "hips",
    "spine",
    "neck",
    "head",
    "leftUpperArm",
    "rightUpperArm",
    "leftLowerArm",
    "rightLowerArm",
    "leftHand",
    "rightHand",
]


def _strip(name: str) -> str:
    return name.split(":")[-1]


def resolve_map(bvh: BVH, path: Path) -> tuple[str, dict[str, int]]:
    """Pick the name map that matches the file and return our bone → joint index."""
    names = {_strip(j.name): i for i, j in enumerate(bvh.joints)}
    best = None
    for key, m in NAME_MAPS.items():
        found = {ours: next((names[c] for c in cands if c in names), -1) for ours, cands in m.items()}
        score = sum(v >= 0 for v in found.values())
        if best is None or score > best[2]:
            best = (key, found, score)
    key, found, _ = best
    missing = [b for b in REQUIRED if found.get(b, -1) < 0]
    if missing:
        raise BVHError(
            f"{path}: joints {', '.join(missing)} not found (closest name map: {key}; "
            f"file joints: {', '.join(_strip(j.name) for j in bvh.joints[:12])}…); rename them or add a map"
        )
    return key, {k: v for k, v in found.items() if v >= 0}


class JointLimitWarning(UserWarning):
    """Retargeted values lay outside the layout's joint limits and were clipped."""


LIMIT_SLACK_DEG = 0.01  # beyond a limit by less than this is rounding (e.g. of a 4-decimal BVH), not counted


def unwrap_degrees(x: np.ndarray) -> np.ndarray:
    """[F, C] angles (degrees) with no jump over 180° between frames: each channel's ±360° wraps removed, then the
    channel shifted by whole turns so that its median lies in [−180°, 180°]."""
    u = np.unwrap(x, period=360.0, axis=0)
    return u - 360.0 * np.round(np.median(u, axis=0) / 360.0)


def limit_report(motion44: np.ndarray) -> dict[str, tuple[int, float]]:
    """Per joint: (values outside the layout's limits, their share of the joint's values), joints with any only."""
    lim = np.array([ab for j in contracts.load("motion-layout")["joints"] for ab in j["limitsDeg"]], np.float64)
    out_ = (motion44 < lim[:, 0] - LIMIT_SLACK_DEG) | (motion44 > lim[:, 1] + LIMIT_SLACK_DEG)  # [F, 44]
    rep, col = {}, 0
    for j in contracts.load("motion-layout")["joints"]:
        n = len(j["axes"])
        k = int(out_[:, col : col + n].sum())
        if k:
            rep[j["name"]] = (k, k / out_[:, col : col + n].size)
        col += n
    return rep


def clip_to_limits(motion44: np.ndarray, path: Path) -> np.ndarray:
    """Clip to the layout's joint limits, warning (JointLimitWarning) with the count and share clipped per joint."""
    rep = limit_report(motion44)
    if rep:
        total = sum(k for k, _ in rep.values())
        per = ", ".join(
            f"{name} {k} ({100 * sh:.1f} %)" for name, (k, sh) in sorted(rep.items(), key=lambda r: -r[1][0])
        )
        warnings.warn(
            f"{path}: {total} of {motion44.size} values ({100 * total / motion44.size:.1f} %) lay outside the "
            f"joint limits of contracts/motion-layout.json and were clipped; per joint (share of its values): {per}",
            JointLimitWarning,
            stacklevel=3,
        )
    lim = np.array([ab for j in contracts.load("motion-layout")["joints"] for ab in j["limitsDeg"]], np.float64)
    return np.clip(motion44, lim[:, 0], lim[:, 1])


def to_layout(bvh: BVH, path: Path, gaze: np.ndarray | None = None) -> np.ndarray:
    """A BVH whose zero pose is a T-pose (+Y up, facing +Z) → [F, 44] degrees in the layout.

    Joints between two mapped bones are composed into the child (a bone missing
    from the source rig stays at rest), so rigs with extra twist or spine bones
    retarget onto our 15 joints. gaze: optional [F, 2] (yaw, pitch) degrees.
    Euler angles are unwrapped along time (no jump over 180° between frames),
    then clipped to the layout's joint limits with a JointLimitWarning that
    counts what was clipped per joint.
    """
    _, m = resolve_map(bvh, path)
    F = bvh.data.shape[0]
    glob: dict[int, Rotation] = {}

    def world(i: int) -> Rotation:
        if i not in glob:
            p = bvh.joints[i].parent
            glob[i] = bvh.local_rotations(i) if p < 0 else world(p) * bvh.local_rotations(i)
        return glob[i]

    layout = contracts.load("motion-layout")
    parent_of = {b["name"]: b["parent"] for b in contracts.load("skeleton")["bones"]}
    out = np.zeros((F, contracts.CHANNELS))
    col = 0
    for j in layout["joints"]:
        if j["name"] == "gaze":
            if gaze is not None:
                out[:, col : col + 2] = gaze
            elif "leftEye" in m:
                e = (world(m["head"]).inv() * world(m["leftEye"])).as_euler("YXZ", degrees=True)
                out[:, col], out[:, col + 1] = e[:, 0], e[:, 1]
            col += 2
            continue
        bone = j["bones"][0]
        if bone in m:
            par = parent_of[bone]
            while par is not None and par not in m:
                par = parent_of[par]
            rel = world(m[bone]) if par is None else world(m[par]).inv() * world(m[bone])
            yxz = rel.as_euler("YXZ", degrees=True)  # [F, (y, x, z)]
            out[:, col], out[:, col + 1], out[:, col + 2] = yxz[:, 1], yxz[:, 0], yxz[:, 2]
        col += 3
    return clip_to_limits(unwrap_degrees(out), path).astype(np.float32)
