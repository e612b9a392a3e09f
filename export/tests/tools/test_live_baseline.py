"""s2m.tools.live_baseline: the offline floor of live mode's listener-gaze latency."""

import numpy as np
import pytest

from s2m.eval.metrics import gaze_latency_ms
from s2m.shared.geometry import looked_at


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


def test_the_corpus_own_listeners_each_change_of_speaker_once(tmp_path):
    import soundfile as sf

    from s2m.tools.live_baseline import corpus_latency

    s = tmp_path / "session00"
    s.mkdir()
    sf.write(s / "mix.wav", np.zeros(16000 * 10, np.float32), 16000)
    # 0 speaks 1–3 s and again 3.5–5 s (one turn), then 1 from 6 s; the listeners turn 9 and 15 frames late
    (s / "marking.csv").write_text("start,end,speaker\n1.0,3.0,0\n3.5,5.0,0\n6.0,8.0,1\n")
    m = np.zeros((300, 132), np.float32)
    m[39:, 1 * 44] = _yaw_to_look(1, 0)
    m[39:, 2 * 44] = _yaw_to_look(2, 0)
    m[195:, 0 * 44] = _yaw_to_look(0, 1)
    m[195:, 2 * 44] = _yaw_to_look(2, 1)
    np.save(s / "motion.npy", m)
    r = corpus_latency(tmp_path)
    assert r["turns"] == 2  # the pause within 0's talk is not a turn
    assert r["gazeMs"] == [300.0, 500.0]
    assert r["never"] == 0 and r["within500"] == 1.0


def test_live_edge_shows_each_frame_from_the_row_its_lookahead_before_the_newest():
    """s2m.tools.live_edge replays live mode (src/live/engine.ts, tick 2): frame k from the window whose newest frame
    is k + ahead rounded up to the tick (windows end at ahead + 1, ahead + 3, …), at that window's row for frame k;
    before frame 0 a window repeats frame 0."""
    from s2m.shared import contracts
    from s2m.tools.live_edge import live_frames

    T, F, tick = contracts.WINDOW, 301, 2
    frame = np.arange(F, dtype=np.float32)
    speech = np.repeat(frame[:, None], 33, axis=1)  # each row holds its frame number
    marking = np.zeros((F, 3), np.float32)
    for ahead in (0, 3):

        def gen(s, m):
            out = np.zeros((s.shape[0], T, 132), np.float32)
            out[:, :, 0] = s[:, :, 0]  # which frame each row saw
            out[:, :, 1] = s[:, -1:, 0]  # the window's newest frame
            out[:, :, 2] = np.arange(T)  # the row
            return out

        y = live_frames(gen, speech, marking, ahead, tick=tick, batch=16)
        assert np.array_equal(y[:, 0], frame)  # frame k shows what frame k heard
        end, row = y[:, 1], y[:, 2]
        lag = end - frame - ahead  # frames heard after k + ahead when k was shown
        early = frame < F - ahead - tick  # before the block's end, where windows are clipped
        assert set(lag[early]) == set(range(tick))
        assert np.all((end[early] - ahead) % tick == tick - 1)  # the engine's tick phase
        assert np.array_equal(row[early], T - 1 - ahead - lag[early])


def test_validation_scores_the_listeners_gaze_and_a_still_model_as_never_looking():
    """s2m.eval.selection's gaze score: the p95 latency of model and truth, 5 s for a turn never looked at; the
    criterion adds |ln| of their ratio, so listeners who turn late or not at all cannot win."""
    from types import SimpleNamespace

    from s2m.eval import selection

    lo, hi = np.full(132, -40.0, np.float32), np.full(132, 40.0, np.float32)
    marking = np.zeros((300, 3), np.float32)
    marking[60:150, 0] = 1.0  # participant 0 speaks 2–5 s
    truth = np.zeros((300, 132), np.float32)
    truth[66:, 1 * 44] = _yaw_to_look(1, 0)
    truth[72:, 2 * 44] = _yaw_to_look(2, 0)  # both look 400 ms in
    late = np.zeros_like(truth)
    late[66:, 1 * 44] = _yaw_to_look(1, 0)
    late[84:, 2 * 44] = _yaw_to_look(2, 0)  # 800 ms in
    norm = lambda m: (m - lo) / (hi - lo)  # noqa: E731
    blocks = [SimpleNamespace(motion=norm(truth), marking=marking)]
    s = selection.listener_gaze_scores([norm(late)], blocks, lo, hi)
    assert s == {"gaze_p95": 800.0, "gaze_p95_truth": 400.0}
    still = selection.listener_gaze_scores([norm(np.zeros_like(truth))], blocks, lo, hi)
    assert still["gaze_p95"] == selection.NEVER_MS
    base = {"l2": 0.02, "fd_pose": 10.0, "fd_vel": 1.0}
    ref = {"l2": 0.03, "fd_pose": 10.0, "fd_vel": 1.0}
    c = lambda g: selection.criterion({**base, "gaze_p95": g, "gaze_p95_truth": 400.0}, ref)  # noqa: E731
    assert c(400.0) == 2.0 and c(800.0) == pytest.approx(2.0 + np.log(2.0)) and c(5000.0) > c(800.0)
