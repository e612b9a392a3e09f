"""The shared gaze geometry (s2m.shared.geometry) against its committed vectors and against first principles."""

import json

import numpy as np
import pytest

from s2m.eval import metrics
from s2m.shared import contracts, geometry
from s2m.tools.vectors import gaze_vector_differences

VEC = json.loads(geometry.vector_path().read_text())


def test_committed_vectors_are_what_the_code_computes():
    """tests/vectors/gaze.json (also read by tests/unit/gaze.test.ts) is current (npm run vectors), within
    contracts/tolerances.json; its look-at tolerance is the contract's."""
    assert VEC["toleranceDeg"] == contracts.load("geometry")["gaze"]["lookAtToleranceDeg"]
    assert not gaze_vector_differences()


def test_rest_pose_eyes_and_forward():
    """At rest p's eyes are the skeleton's eye midpoint above its seat, looking at the centre (level)."""
    z = np.zeros((1, 44))
    bones = {b["name"]: np.array(b["offset"]) for b in contracts.load("skeleton")["bones"]}
    height = sum(bones[n][1] for n in ("hips", "spine", "chest", "upperChest", "neck", "head")) + bones["leftEye"][1]
    for p in range(3):
        origin, d = geometry.gaze_rays(z, p)
        seat = np.array(contracts.seat_positions()[p])
        assert abs(origin[0, 1] - height) < 1e-12
        to_centre = -seat / np.linalg.norm(seat)
        np.testing.assert_allclose(d[0], to_centre, atol=1e-12)
        # the eyes are 7.8 cm in front of the head, toward the centre
        np.testing.assert_allclose(origin[0, [0, 2]], (seat + 0.078 * to_centre)[[0, 2]], atol=1e-12)


def test_euler_order_is_three_yxz():
    """R = Ry·Rx·Rz: a yaw then a pitch turns +Z to (sin y cos x, −sin x, cos y cos x)."""
    r = geometry.euler_yxz(np.array([20.0]), np.array([50.0]), np.array([0.0]))[0]
    x, y = np.radians(20), np.radians(50)
    np.testing.assert_allclose(r @ [0, 0, 1], [np.sin(y) * np.cos(x), -np.sin(x), np.cos(y) * np.cos(x)], atol=1e-12)


def test_gaze_at_speaker_rate_uses_the_forward_kinematics():
    """Listeners whose head turns to the speaker count; eyes pitched far down (yaw alone would count them) do not."""
    yaw_to = geometry.seat_yaw_table()
    names = contracts.channel_names()
    F = 10
    marking = np.zeros((F, 3))
    marking[:, 0] = 1
    motion = np.zeros((F, 3, 44))
    for p in (1, 2):
        motion[:, p, names.index("head.y")] = yaw_to[p, 0]
    assert metrics.gaze_at_speaker_rate(motion.reshape(F, -1), marking) == 1.0
    motion[:, 1, names.index("gaze.pitch")] = 25.0
    motion[:, 1, names.index("head.x")] = 30.0
    assert metrics.gaze_at_speaker_rate(motion.reshape(F, -1), marking) == 0.5


def test_seat_facing_turns_plus_z_to_the_centre():
    for p in range(3):
        a = np.radians(geometry.seat_facing_deg(p))
        seat = np.array(contracts.seat_positions()[p])
        np.testing.assert_allclose([np.sin(a), 0, np.cos(a)], -seat / np.linalg.norm(seat), atol=1e-12)


def test_groups_of_any_size_sit_on_a_circle_and_three_on_the_three_seats():
    """Every seat of a group of n is at the group's radius, neighbours as far apart as the three seats; n = 3 is
    the three seats bit for bit (the corpus's geometry, and so its bytes, do not change)."""
    assert contracts.group_seat_positions(3) == contracts.seat_positions()
    assert (geometry.seat_yaw_table(3) == geometry.seat_yaw_table()).all()
    spacing = np.linalg.norm(np.subtract(*contracts.seat_positions()[:2]))
    for n in range(contracts.MIN_PEOPLE, contracts.MAX_PEOPLE + 1):
        pos = np.array(contracts.group_seat_positions(n))
        assert np.allclose(np.linalg.norm(pos, axis=1), contracts.group_radius(n))
        gaps = np.linalg.norm(pos - np.roll(pos, -1, axis=0), axis=1)
        assert np.allclose(gaps if n > 2 else gaps[:1], spacing), n
        yaw = geometry.seat_yaw_table(n)
        assert np.allclose(yaw, -yaw[::-1, ::-1]), n  # mirror-symmetric about the seat across (p ↔ n−1−p)
        assert (np.abs(yaw[~np.eye(n, dtype=bool)]) < 90).all()  # everyone is in front of everyone else


def test_a_group_the_seats_cannot_hold_is_refused_by_size():
    for n in (0, 1, 9, 2.5):
        with pytest.raises(ValueError, match=f"2 to 8 people, not {n}"):
            contracts.group_seat_positions(n)
