"""Import the app's exports into Blender (headless, the `bpy` wheel) and check them.

    python -m venv /tmp/bpy && /tmp/bpy/bin/pip install bpy==4.2.0
    /tmp/bpy/bin/python scripts/check-exports-blender.py talk-P1.bvh talk-P2.bvh talk-P3.bvh [talk.glb]

Not part of `npm test` (bpy is a 400 MB wheel). For every file: Blender's
importer must create an armature with every joint and a frame per BVH frame;
then the world position of every joint, read from Blender's pose at a few
frames, must equal our own forward kinematics of the file (BVH semantics:
child = parent · T(offset) · Ry·Rx·Rz in the listed channel order) mapped to
Blender's Z-up axes. Prints the worst difference in BVH units (cm).

With the .glb of the same motion (Export ▸ Scene as glTF), Blender's glTF
importer must give three armatures whose joints P1_head … stand where the
BVH files' joints stand at the same times (glTF in metres, BVH in cm).
"""

import sys

import bpy
import numpy as np
from mathutils import Vector


def rot(axis: str, deg: float) -> np.ndarray:
    a = np.radians(deg)
    c, s = np.cos(a), np.sin(a)
    return {
        "X": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
        "Y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
        "Z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]),
    }[axis]


def parse(path: str):
    with open(path) as fh:
        tok = fh.read().split()
    joints, stack, i = [], [], 0
    while tok[i] != "MOTION":
        t = tok[i]
        if t in ("ROOT", "JOINT"):
            joints.append(
                {
                    "name": tok[i + 1],
                    "parent": stack[-1] if stack else -1,
                    "channels": [],
                }
            )
            i += 2
        elif t == "End":
            joints.append({"name": None, "parent": stack[-1], "channels": []})
            i += 2
        elif t == "{":
            stack.append(len(joints) - 1)
            i += 1
        elif t == "}":
            stack.pop()
            i += 1
        elif t == "OFFSET":
            joints[-1]["offset"] = np.array([float(v) for v in tok[i + 1 : i + 4]])
            i += 4
        elif t == "CHANNELS":
            n = int(tok[i + 1])
            joints[-1]["channels"] = tok[i + 2 : i + 2 + n]
            i += 2 + n
        else:
            i += 1
    frames = int(tok[i + 2])
    values = np.array([float(v) for v in tok[i + 6 :]]).reshape(frames, -1)
    return joints, values


def world_positions(joints, row):
    out, mats, col = {}, {}, 0
    for j, spec in enumerate(joints):
        R = np.eye(3)
        p = spec["offset"].copy()
        for ch in spec["channels"]:
            v = row[col]
            col += 1
            if ch.endswith("position"):
                p["XYZ".index(ch[0])] = v
            else:
                R = R @ rot(ch[0], v)
        if spec["parent"] < 0:
            mats[j] = (R, p)
        else:
            PR, Pp = mats[spec["parent"]]
            mats[j] = (PR @ R, Pp + PR @ p)
        if spec["name"]:
            out[spec["name"]] = mats[j][1]
    return out


def main(paths) -> int:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    worst = 0.0
    for path in [p for p in paths if p.endswith(".bvh")]:
        joints, values = parse(path)
        before = set(bpy.data.objects.keys())
        bpy.ops.import_anim.bvh(
            filepath=path,
            global_scale=1.0,
            frame_start=1,
            use_fps_scale=False,
            update_scene_fps=True,
            update_scene_duration=True,
            rotate_mode="NATIVE",
            axis_forward="-Z",
            axis_up="Y",
        )
        arm = bpy.data.objects[(set(bpy.data.objects.keys()) - before).pop()]
        names = [j["name"] for j in joints if j["name"]]
        missing = [n for n in names if n not in arm.pose.bones]
        first, last = arm.animation_data.action.frame_range
        assert not missing, f"{path}: Blender dropped joints {missing}"
        assert int(last - first + 1) == len(values), (
            f"{path}: {int(last - first + 1)} frames in Blender, {len(values)} in the file"
        )
        for k in np.linspace(0, len(values) - 1, 5).astype(int):
            bpy.context.scene.frame_set(int(k) + 1)
            want = world_positions(joints, values[k])
            for n in names:
                x, y, z = want[n]
                worst = max(
                    worst,
                    ((arm.matrix_world @ arm.pose.bones[n].head) - Vector((x, -z, y))).length,
                )
        print(f"{path}: {len(names)} joints, {len(values)} frames at {bpy.context.scene.render.fps} fps")
    print(f"worst joint position difference, Blender vs forward kinematics: {worst:.4f} cm")
    ok = worst < 0.1
    glbs = [p for p in paths if p.endswith(".glb")]
    if glbs:
        ok &= check_glb(glbs[0], [p for p in paths if p.endswith(".bvh")])
    return 0 if ok else 1


def check_glb(glb: str, bvhs) -> bool:
    """Joints of the glTF import against the BVH imports of the same motion, at the same times."""
    scene = bpy.context.scene
    bvh_arms = [o for o in bpy.data.objects if o.type == "ARMATURE"]
    before = set(bpy.data.objects.keys())
    bpy.ops.import_scene.gltf(filepath=glb)
    new = [bpy.data.objects[n] for n in set(bpy.data.objects.keys()) - before]
    gl_arms = [o for o in new if o.type == "ARMATURE"]
    assert len(gl_arms) == 3, f"{glb}: {len(gl_arms)} armatures, expected 3"
    worst = 0.0
    for t in (0.0, 2.0, 5.0):
        scene.frame_set(
            round(t * scene.render.fps) + 1
        )  # the BVH actions start at frame 1, the glTF ones at 0: same time below
        bvh_pos = {(i, b.name): (a.matrix_world @ b.head) / 100 for i, a in enumerate(bvh_arms) for b in a.pose.bones}
        scene.frame_set(round(t * scene.render.fps))
        for a in gl_arms:
            for b in a.pose.bones:
                p, name = int(b.name[1]) - 1, b.name[3:]
                if (p, name) in bvh_pos:
                    worst = max(worst, ((a.matrix_world @ b.head) - bvh_pos[(p, name)]).length)
    print(f"{glb}: 3 armatures; worst joint position difference, glTF vs BVH import: {100 * worst:.4f} cm")
    return worst < 0.005


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
