"""BVH reading and writing, and the mapping between BVH skeletons and the 44-channel layout.

Writing uses contracts/skeleton.json (the app's avatar skeleton) with
'Yrotation Xrotation Zrotation' channels: BVH composes the listed rotations
left to right (R = Ry·Rx·Rz), the layout's three.js order 'YXZ', so channel
values are written unchanged. Reading accepts any hierarchy and channel order.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from .. import contracts


class BVHError(ValueError):
    pass


@dataclass
class Joint:
    name: str
    parent: int  # index, −1 for the root
    offset: np.ndarray
    channels: list[str] = field(default_factory=list)
    col: int = 0  # first column of its channels in the motion rows


@dataclass
class BVH:
    joints: list[Joint]
    frame_time: float
    data: np.ndarray  # [frames, columns]

    def index(self, name: str) -> int:
        for i, j in enumerate(self.joints):
            if j.name == name:
                return i
        return -1

    def local_rotations(self, i: int) -> Rotation:
        """Per-frame local rotation of joint i, composed in its own channel order."""
        j = self.joints[i]
        rot = [(c[0].upper(), k) for k, c in enumerate(j.channels) if c.lower().endswith("rotation")]
        if not rot:
            return Rotation.identity(self.data.shape[0])
        order = "".join(a for a, _ in rot)
        ang = self.data[:, [j.col + k for _, k in rot]]
        return Rotation.from_euler(order, ang, degrees=True)  # upper-case: intrinsic, listed order


def read_bvh(path: Path) -> BVH:
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    except OSError as e:
        raise BVHError(f"{path}: cannot read ({e})") from e
    joints: list[Joint] = []
    stack: list[int] = []
    col = 0
    i = 0
    pending: Joint | None = None

    def err(msg: str, ln: int) -> BVHError:
        return BVHError(f"{path}:{ln + 1}: {msg}")

    if not lines or lines[0].strip() != "HIERARCHY":
        raise err("a BVH file starts with HIERARCHY", 0)
    i = 1
    end_site = 0
    while i < len(lines):
        tok = lines[i].split()
        if not tok:
            i += 1
            continue
        head = tok[0].upper()
        if head in ("ROOT", "JOINT"):
            if len(tok) < 2:
                raise err(f"{head} needs a name", i)
            if head == "ROOT" and (joints or stack):
                raise err("only one ROOT is supported", i)
            if head == "JOINT" and not stack:
                raise err("JOINT outside of a ROOT", i)
            pending = Joint(" ".join(tok[1:]), stack[-1] if stack else -1, np.zeros(3))
            joints.append(pending)
        elif head == "END":
            end_site += 1
            pending = None
        elif head == "{":
            if pending is not None:
                stack.append(len(joints) - 1)
                pending = None
            elif end_site:
                stack.append(-2)  # end site marker
                end_site -= 1
            else:
                raise err("'{' without a joint", i)
        elif head == "}":
            if not stack:
                raise err("unbalanced '}'", i)
            stack.pop()
        elif head == "OFFSET":
            try:
                off = np.array([float(v) for v in tok[1:4]])
            except ValueError:
                raise err(f"non-numeric OFFSET {' '.join(tok[1:])!r}", i) from None
            if off.size != 3:
                raise err("OFFSET needs 3 numbers", i)
            if stack and stack[-1] >= 0:
                joints[stack[-1]].offset = off
        elif head == "CHANNELS":
            try:
                n = int(tok[1])
            except (ValueError, IndexError):
                raise err("CHANNELS needs a count", i) from None
            names = tok[2:]
            if len(names) != n:
                raise err(f"CHANNELS says {n} but lists {len(names)}", i)
            ok = {"xposition", "yposition", "zposition", "xrotation", "yrotation", "zrotation"}
            bad = [c for c in names if c.lower() not in ok]
            if bad:
                raise err(f"unknown channel {bad[0]!r}", i)
            j = joints[stack[-1]]
            j.channels, j.col = names, col
            col += n
        elif head == "MOTION":
            if stack:
                raise err("hierarchy not closed before MOTION", i)
            break
        else:
            raise err(f"unexpected {tok[0]!r} in the hierarchy", i)
        i += 1
    else:
        raise err("no MOTION section", len(lines) - 1)
    if not joints:
        raise err("no joints", i)
    try:
        frames = int(lines[i + 1].split(":")[1])
        frame_time = float(lines[i + 2].split(":")[1])
    except (IndexError, ValueError):
        raise err("expected 'Frames: N' and 'Frame Time: t' after MOTION", i + 1) from None
    rows = []
    for k in range(frames):
        ln = i + 3 + k
        if ln >= len(lines):
            raise err(f"the file ends after {k} of {frames} frames", ln - 1)
        try:
            v = [float(x) for x in lines[ln].split()]
        except ValueError:
            raise err("non-numeric value in the motion data", ln) from None
        if len(v) != col:
            raise err(f"frame {k} has {len(v)} values, the hierarchy declares {col} channels", ln)
        rows.append(v)
    if frame_time <= 0:
        raise err("Frame Time must be positive", i + 2)
    return BVH(joints, frame_time, np.array(rows, np.float64).reshape(frames, col))


# ---------------------------------------------------------------- writing (our skeleton)


def write_bvh(motion44: np.ndarray, path: Path, fps: int = contracts.FPS) -> None:
    """One interlocutor's motion [F, 44] (degrees) → BVH on the app's skeleton (centimetres)."""
    skel = contracts.load("skeleton")["bones"]
    names = contracts.channel_names()
    children: dict[str | None, list[dict]] = {}
    for b in skel:
        children.setdefault(b["parent"], []).append(b)
    order: list[str] = []
    out = ["HIERARCHY"]

    def emit(b: dict, depth: int) -> None:
        pad = "  " * depth
        out.append(f"{pad}{'ROOT' if b['parent'] is None else 'JOINT'} {b['name']}")
        out.append(pad + "{")
        # root OFFSET 0, absolute root position channels (as CMU/Mixamo files; readers disagree on adding the two)
        off = [0.0, 0.0, 0.0] if b["parent"] is None else b["offset"]
        out.append(f"{pad}  OFFSET {' '.join(f'{100 * v:.4f}' for v in off)}")
        out.append(
            f"{pad}  CHANNELS {'6 Xposition Yposition Zposition' if b['parent'] is None else '3'} Yrotation Xrotation Zrotation"
        )
        order.append(b["name"])
        kids = children.get(b["name"], [])
        for c in kids:
            emit(c, depth + 1)
        if not kids:
            out.extend(
                [
                    f"{pad}  End Site",
                    pad + "  {",
                    f"{pad}    OFFSET 0.0000 {'-' if b['name'].endswith('Foot') else ''}5.0000 0.0000",
                    pad + "  }",
                ]
            )
        out.append(pad + "}")

    emit(children[None][0], 0)
    F = motion44.shape[0]
    cols = []
    for name in order:
        yxz = np.zeros((F, 3))
        if name in ("leftEye", "rightEye"):
            yxz[:, 0] = motion44[:, names.index("gaze.yaw")]
            yxz[:, 1] = motion44[:, names.index("gaze.pitch")]
        elif f"{name}.x" in names:
            i = names.index(f"{name}.x")
            yxz[:, 0], yxz[:, 1], yxz[:, 2] = motion44[:, i + 1], motion44[:, i], motion44[:, i + 2]
        if name == "hips":
            root = np.tile(np.array(skel[0]["offset"]) * 100, (F, 1))
            cols.append(root)
        cols.append(yxz)
    data = np.concatenate(cols, axis=1)
    out += ["MOTION", f"Frames: {F}", f"Frame Time: {1.0 / fps:.8f}"]
    out += [" ".join(f"{v:.4f}" for v in row) for row in data]
    Path(path).write_text("\n".join(out) + "\n")


# ---------------------------------------------------------------- reading into the layout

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


def to_layout(bvh: BVH, path: Path, gaze: np.ndarray | None = None) -> np.ndarray:
    """A BVH whose zero pose is a T-pose (+Y up, facing +Z) → [F, 44] degrees in the layout.

    Joints between two mapped bones are composed into the child (a bone missing
    from the source rig stays at rest), so rigs with extra twist or spine bones
    retarget onto our 15 joints. gaze: optional [F, 2] (yaw, pitch) degrees.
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
    out = np.zeros((F, 44))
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
    return out.astype(np.float32)
