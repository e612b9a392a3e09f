"""BVH: the writer against the shared vector (src/formats/bvh.ts runs it too), and retargeting that unwraps Euler
angles along time and clips to the layout's joint limits with a count."""

import json
import warnings

import numpy as np
import pytest

from s2m import paths
from s2m.data import bvh
from s2m.shared import contracts

VECTOR = json.loads((paths.vectors() / "bvh.json").read_text())
CH = {n: i for i, n in enumerate(contracts.channel_names())}


def test_writer_matches_the_shared_vector(tmp_path):
    bvh.write_bvh(np.array(VECTOR["motion44"], np.float32), tmp_path / "v.bvh")
    assert (tmp_path / "v.bvh").read_text() == VECTOR["bvh"]


def test_vector_reads_back_to_its_motion(tmp_path):
    p = tmp_path / "v.bvh"
    p.write_text(VECTOR["bvh"])
    want = np.array(VECTOR["motion44"])
    lim = np.array([ab for j in contracts.load("motion-layout")["joints"] for ab in j["limitsDeg"]])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", bvh.JointLimitWarning)  # the vector's values are not poses
        back = bvh.to_layout(bvh.read_bvh(p), p)
    # frames 0-1 (frame 2 bends the neck by 123°, past where a YXZ Euler triple reads back as written)
    assert np.abs(back[:2] - np.clip(want[:2], lim[:, 0], lim[:, 1])).max() < 0.01


def _sweep(frames=90):
    """A clip that turns the left forearm's y through −180° (a wrap in any Euler reading) and the head past its
    limit; everything else within limits."""
    m = np.zeros((frames, contracts.CHANNELS), np.float32)
    m[:, CH["leftLowerArm.y"]] = np.linspace(-140, -220, frames)  # limit [-150, 5]: crosses -180
    m[:, CH["head.y"]] = np.linspace(0, 90, frames)  # limit [-70, 70]
    m[:, CH["leftUpperArm.z"]] = np.linspace(-20, 20, frames)
    return m


def test_retarget_unwraps_euler_angles_and_clips_with_a_count(tmp_path):
    m = _sweep()
    p = tmp_path / "p0.bvh"
    bvh.write_bvh(m, p)
    b = bvh.read_bvh(p)
    with pytest.warns(bvh.JointLimitWarning) as rec:
        got = bvh.to_layout(b, p)
    assert np.abs(np.diff(got, axis=0)).max() < 5.0  # no wrap left: the sweep moves < 1° per frame
    arm, head = got[:, CH["leftLowerArm.y"]], got[:, CH["head.y"]]
    assert arm.min() == pytest.approx(-150.0) and np.all(np.diff(arm) <= 1e-4)  # held at the limit, not flipped to +
    assert head.max() == pytest.approx(70.0)
    assert np.abs(got[:, CH["leftUpperArm.z"]] - m[:, CH["leftUpperArm.z"]]).max() < 0.01  # within limits: unchanged
    n_arm = int((m[:, CH["leftLowerArm.y"]] < -150 - 0.01).sum())
    n_head = int((m[:, CH["head.y"]] > 70 + 0.01).sum())
    msg = str(rec[0].message)
    assert f"{n_arm + n_head} of {m.size} values" in msg
    assert f"leftLowerArm {n_arm} ({100 * n_arm / (3 * len(m)):.1f} %)" in msg
    assert f"head {n_head} ({100 * n_head / (3 * len(m)):.1f} %)" in msg
    assert bvh.limit_report(got) == {}


def test_unwrap_without_limits_keeps_the_path():
    from s2m.data.bvh.retarget import unwrap_degrees

    x = np.array([170.0, 179.0, -178.0, -170.0, 175.0])[:, None]  # +190°, +200°, then back to 175°
    u = unwrap_degrees(x)[:, 0]
    assert np.allclose(u, [170, 179, 182, 190, 175]) and np.abs(np.diff(u)).max() <= 180


def test_within_limits_no_warning(tmp_path):
    m = _sweep()
    m[:, CH["leftLowerArm.y"]] = np.linspace(-100, -140, len(m))
    m[:, CH["head.y"]] = 10
    p = tmp_path / "p0.bvh"
    bvh.write_bvh(m, p)
    with warnings.catch_warnings():
        warnings.simplefilter("error", bvh.JointLimitWarning)
        got = bvh.to_layout(bvh.read_bvh(p), p)
    assert np.abs(got - m).max() < 0.01


def _as_mixamo_zyx(src: bvh.BVH, text: str) -> str:
    """The same motion as a Mixamo-style file: 'mixamorig:' names, every rotation written 'Z Y X' (as mocap exports
    are), angles re-decomposed, so a wrap can fall anywhere in the file's own channels."""

    rename = {ours: "mixamorig:" + names[0] for ours, names in bvh.NAME_MAPS["mixamo"].items()}
    head = text.split("MOTION")[0].replace("Yrotation Xrotation Zrotation", "Zrotation Yrotation Xrotation")
    for ours, theirs in sorted(rename.items(), key=lambda r: -len(r[0])):
        head = head.replace(f"JOINT {ours}\n", f"JOINT {theirs}\n").replace(f"ROOT {ours}\n", f"ROOT {theirs}\n")
    cols = []
    for i, j in enumerate(src.joints):
        pos = [k for k, c in enumerate(j.channels) if c.lower().endswith("position")]
        if pos:
            cols.append(src.data[:, [j.col + k for k in pos]])
        with warnings.catch_warnings():  # at gimbal lock scipy picks one of the equal decompositions, and says so
            warnings.simplefilter("ignore", UserWarning)
            zyx = src.local_rotations(i).as_euler("ZYX", degrees=True)
        cols.append(zyx)
    data = np.concatenate(cols, axis=1)
    rows = "\n".join(" ".join(f"{v:.4f}" for v in r) for r in data)
    return f"{head}MOTION\nFrames: {len(data)}\nFrame Time: {src.frame_time:.8f}\n{rows}\n"


def test_mixamo_zyx_file_unwraps_and_clips_the_same(tmp_path):
    m = _sweep()
    m[:, CH["leftLowerArm.y"]] = -120
    m[:, CH["leftLowerArm.z"]] = np.linspace(160, 200, len(m))  # limit [-30, 30]; the file's Z channel wraps
    m[:, CH["rightLowerArm.x"]] = np.linspace(-30, 30, len(m))
    p = tmp_path / "p0.bvh"
    bvh.write_bvh(m, p)
    ours = bvh.read_bvh(p)
    q = tmp_path / "mixamo.bvh"
    q.write_text(_as_mixamo_zyx(ours, p.read_text()))
    theirs = bvh.read_bvh(q)
    assert bvh.resolve_map(theirs, q)[0] == "mixamo"
    assert np.abs(np.diff(theirs.data, axis=0)).max() > 300  # the file itself wraps
    with pytest.warns(bvh.JointLimitWarning, match=r"leftLowerArm \d+ .*head \d+|head \d+ .*leftLowerArm \d+"):
        got = bvh.to_layout(theirs, q)
    with pytest.warns(bvh.JointLimitWarning):
        want = bvh.to_layout(ours, p)
    assert np.abs(np.diff(got, axis=0)).max() < 5.0
    assert np.abs(got - want).max() < 0.05
    assert np.abs(got[:, CH["rightLowerArm.x"]] - m[:, CH["rightLowerArm.x"]]).max() < 0.05
