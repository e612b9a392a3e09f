"""BVH parsing: any hierarchy, any channel order → joints and the motion table (s2m.data.bvh.reader)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation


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
