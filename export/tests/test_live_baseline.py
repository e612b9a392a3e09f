"""s2m.tools.live_baseline: the offline floor of live mode's listener-gaze latency."""

import numpy as np

from s2m.shared.geometry import looked_at
from s2m.tools.live_baseline import gaze_latency_ms


def _yaw_to_look(p: int, q: int) -> float:
    """A gaze yaw (degrees) with which p looks at q, found with the one gaze definition."""
    for yaw in np.arange(-35, 35.5, 0.5):
        m = np.zeros((1, 132), np.float32)
        m[0, p * 44] = yaw
        if looked_at(m, p)[0] == q:
            return float(yaw)
    raise AssertionError(f"{p} cannot look at {q}")


def test_time_until_both_listeners_look_at_the_new_speaker():
    m = np.zeros((300, 132), np.float32)
    # participant 0 speaks from 2 s; listener 1 turns to them 6 frames later, listener 2 after 12
    m[66:, 1 * 44] = _yaw_to_look(1, 0)
    m[72:, 2 * 44] = _yaw_to_look(2, 0)
    ms, never = gaze_latency_ms(m, [(2.0, 4.0, 0)])
    assert never == 0
    assert ms == [400.0]


def test_turns_already_attended_are_left_out_and_never_is_counted():
    m = np.zeros((300, 132), np.float32)
    m[:, 1 * 44] = _yaw_to_look(1, 0)
    m[:, 2 * 44] = _yaw_to_look(2, 0)
    ms, never = gaze_latency_ms(m, [(2.0, 4.0, 0), (5.0, 7.0, 1)])
    assert ms == []  # turn 1: already looking at 0; turn 2: nobody looks at 1
    assert never == 1
