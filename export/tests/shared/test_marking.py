"""The speaker marking's raster and the motion layout (s2m.shared.marking, s2m.shared.contracts)."""

from s2m.shared import contracts, marking


def test_marking_raster():
    m = marking.rasterize([(0.0, 1.0, 0), (1.0, 1.5, 2)], 60)
    assert m[:30, 0].all() and not m[30:, 0].any()
    assert m[30:45, 2].all() and not m[45:, 2].any()
    assert marking.segments_from_frames(m) == [(0.0, 1.0, 0), (1.0, 1.5, 2)]


def test_layout():
    names = contracts.channel_names()
    assert len(names) == 44 and names[:2] == ["gaze.yaw", "gaze.pitch"] and names[26] == "leftUpperArm.x"
    assert contracts.MOTION_DIM == 132
