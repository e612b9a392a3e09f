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


CHANNEL_NAMES = {"xposition", "yposition", "zposition", "xrotation", "yrotation", "zrotation"}


class _Hierarchy:
    """The HIERARCHY section, read line by line: one method per keyword; `err` names the file and the line."""

    def __init__(self, err):
        self.err = err
        self.joints: list[Joint] = []
        self.stack: list[int] = []  # open joints (−2: an End Site)
        self.col = 0  # channels so far
        self.pending: Joint | None = None
        self.end_site = 0

    def line(self, tok: list[str], i: int) -> None:
        head = tok[0].upper()
        handler = {
            "ROOT": self.joint,
            "JOINT": self.joint,
            "END": self.end,
            "{": self.open,
            "}": self.close,
            "OFFSET": self.offset,
            "CHANNELS": self.channels,
        }.get(head)
        if handler is None:
            raise self.err(f"unexpected {tok[0]!r} in the hierarchy", i)
        handler(tok, i)

    def joint(self, tok: list[str], i: int) -> None:
        head = tok[0].upper()
        if len(tok) < 2:
            raise self.err(f"{head} needs a name", i)
        if head == "ROOT" and (self.joints or self.stack):
            raise self.err("only one ROOT is supported", i)
        if head == "JOINT" and not self.stack:
            raise self.err("JOINT outside of a ROOT", i)
        self.pending = Joint(" ".join(tok[1:]), self.stack[-1] if self.stack else -1, np.zeros(3))
        self.joints.append(self.pending)

    def end(self, tok: list[str], i: int) -> None:
        self.end_site += 1
        self.pending = None

    def open(self, tok: list[str], i: int) -> None:
        if self.pending is not None:
            self.stack.append(len(self.joints) - 1)
            self.pending = None
        elif self.end_site:
            self.stack.append(-2)
            self.end_site -= 1
        else:
            raise self.err("'{' without a joint", i)

    def close(self, tok: list[str], i: int) -> None:
        if not self.stack:
            raise self.err("unbalanced '}'", i)
        self.stack.pop()

    def offset(self, tok: list[str], i: int) -> None:
        try:
            off = np.array([float(v) for v in tok[1:4]])
        except ValueError:
            raise self.err(f"non-numeric OFFSET {' '.join(tok[1:])!r}", i) from None
        if off.size != 3:
            raise self.err("OFFSET needs 3 numbers", i)
        if self.stack and self.stack[-1] >= 0:
            self.joints[self.stack[-1]].offset = off

    def channels(self, tok: list[str], i: int) -> None:
        try:
            n = int(tok[1])
        except (ValueError, IndexError):
            raise self.err("CHANNELS needs a count", i) from None
        names = tok[2:]
        if len(names) != n:
            raise self.err(f"CHANNELS says {n} but lists {len(names)}", i)
        bad = [c for c in names if c.lower() not in CHANNEL_NAMES]
        if bad:
            raise self.err(f"unknown channel {bad[0]!r}", i)
        j = self.joints[self.stack[-1]]
        j.channels, j.col = names, self.col
        self.col += n


def _read_hierarchy(lines: list[str], err) -> tuple[_Hierarchy, int]:
    """The joints and channel columns, and the line of MOTION."""
    if not lines or lines[0].strip() != "HIERARCHY":
        raise err("a BVH file starts with HIERARCHY", 0)
    h = _Hierarchy(err)
    for i in range(1, len(lines)):
        tok = lines[i].split()
        if not tok:
            continue
        if tok[0].upper() == "MOTION":
            if h.stack:
                raise err("hierarchy not closed before MOTION", i)
            if not h.joints:
                raise err("no joints", i)
            return h, i
        h.line(tok, i)
    raise err("no MOTION section", len(lines) - 1)


def _read_motion(lines: list[str], i: int, columns: int, err) -> tuple[float, np.ndarray]:
    """Frame time and the [frames × columns] table after MOTION (at line i)."""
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
        if len(v) != columns:
            raise err(f"frame {k} has {len(v)} values, the hierarchy declares {columns} channels", ln)
        rows.append(v)
    if frame_time <= 0:
        raise err("Frame Time must be positive", i + 2)
    return frame_time, np.array(rows, np.float64).reshape(frames, columns)


def read_bvh(path: Path) -> BVH:
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    except OSError as e:
        raise BVHError(f"{path}: cannot read ({e})") from e

    def err(msg: str, ln: int) -> BVHError:
        return BVHError(f"{path}:{ln + 1}: {msg}")

    h, i = _read_hierarchy(lines, err)
    frame_time, data = _read_motion(lines, i, h.col, err)
    return BVH(h.joints, frame_time, data)
