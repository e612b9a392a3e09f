"""BVH writing on the app's skeleton (contracts/skeleton.json).

Channels are 'Yrotation Xrotation Zrotation': BVH composes the listed rotations
left to right (R = Ry·Rx·Rz), the layout's three.js order 'YXZ', so channel
values are written unchanged. src/formats/bvh.ts is the TypeScript twin; both
are checked against tests/vectors/bvh.json.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from s2m.shared import contracts
from s2m.shared.jsformat import to_fixed


def f4(v: float) -> str:
    """A BVH number as src/formats/bvh.ts writes it: 4 decimals, JavaScript's rounding, no '-0.0000'."""
    return "0.0000" if abs(v) < 5e-5 else to_fixed(v, 4)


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
        out.append(f"{pad}  OFFSET {' '.join(f4(100 * v) for v in off)}")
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
    out += ["MOTION", f"Frames: {F}", f"Frame Time: {to_fixed(1.0 / fps, 8)}"]
    out += [" ".join(f4(v) for v in row) for row in data.tolist()]
    Path(path).write_text("\n".join(out) + "\n")
