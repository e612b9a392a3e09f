"""One generator for every group size (s2m.model.group_gan): the same weights serve n = 2…8, permuting the people
(their marking and their seats together) permutes the motion, in torch and through an ONNX export whose n is a
dynamic axis."""

import numpy as np
import pytest
import torch

from s2m.model.config import preset
from s2m.model.group_gan import REL, GroupGenerator, relative_marking
from s2m.shared import contracts
from s2m.shared.geometry import seat_yaw_table

pytestmark = pytest.mark.train_extra  # torch
T, CH = contracts.WINDOW, contracts.CHANNELS


@pytest.fixture(scope="module")
def gen():
    torch.manual_seed(0)
    return GroupGenerator(preset("conv-gan", conv_width=24, conv_layers=3, noise=4)).eval()


def _inputs(n: int, seed: int, B: int = 2):
    g = torch.Generator().manual_seed(seed)
    speech = torch.rand(B, T, contracts.SPEECH_DIM, generator=g)
    marking = (torch.rand(B, T, n, generator=g) > 0.6).float()
    noise = torch.randn(B, T, n, 4, generator=g)
    return speech, marking, torch.tensor(seat_yaw_table(n), dtype=torch.float32), noise


def _per_person(y: torch.Tensor, n: int) -> torch.Tensor:
    return y.reshape(y.shape[0], T, n, CH)


@pytest.mark.parametrize("n", range(contracts.MIN_PEOPLE, contracts.MAX_PEOPLE + 1))
def test_the_same_weights_serve_every_size(gen, n):
    speech, marking, yaw, noise = _inputs(n, n)
    with torch.no_grad():
        y = gen(speech, marking, yaw, noise)
    assert y.shape == (2, T, CH * n) and float(y.min()) >= 0.0 and float(y.max()) <= 1.0
    assert relative_marking(marking, yaw).shape == (2, n, T, REL)


@pytest.mark.parametrize("n", [2, 3, 5, 8])
def test_permuting_the_people_permutes_their_motion(gen, n):
    """A random relabelling of the people: their marking columns, their noise and the seat table permuted
    together; each person's motion follows them."""
    speech, marking, yaw, noise = _inputs(n, 10 + n)
    perm = torch.from_numpy(np.random.default_rng(n).permutation(n))
    with torch.no_grad():
        y = _per_person(gen(speech, marking, yaw, noise), n)
        yp = _per_person(gen(speech, marking[..., perm], yaw[perm][:, perm], noise[:, :, perm]), n)
    assert torch.allclose(yp, y[:, :, perm], atol=1e-5)


def test_moving_everyone_one_seat_round_moves_their_motion_round(gen):
    """On the circle of seats, one step round leaves the seat table as it is; so a marking rolled by one seat gives
    the motion rolled by one seat (a speaker's listeners turn to where the speaker now sits)."""
    n = 5
    speech, marking, yaw, noise = _inputs(n, 3)
    assert torch.allclose(yaw, yaw.roll((1, 1), (0, 1)), atol=1e-9)
    with torch.no_grad():
        y = _per_person(gen(speech, marking, yaw, noise), n)
        yr = _per_person(gen(speech, marking.roll(1, -1), yaw, noise.roll(1, 2)), n)
    assert torch.allclose(yr, y.roll(1, 2), atol=1e-5)


def test_the_marking_reaches_each_person_relative_to_them():
    """p's own track, the others' count and maximum, and the direction of whoever speaks, seen from p."""
    n = 4
    yaw = torch.tensor(seat_yaw_table(n), dtype=torch.float32)
    marking = torch.zeros(1, T, n)
    marking[0, :, 2] = 1.0  # person 3 speaks throughout
    rel = relative_marking(marking, yaw)[0, :, 0]  # [n, REL] at frame 0
    assert rel[2, 0] == 1 and rel[0, 0] == 0  # own track
    assert rel[0, 1] == 1 and rel[2, 1] == 0 and rel[0, 2] == 1  # others' sum and max
    for p in (0, 1, 3):
        yaw_to = np.degrees(np.arctan2(float(rel[p, 3]), float(rel[p, 4])))
        assert yaw_to == pytest.approx(seat_yaw_table(n)[p, 2], abs=1e-4)
    assert float(rel[0, 7]) == pytest.approx((n - 3) / 5)


def _feeds(speech, marking, yaw, noise) -> dict:
    return {"speech": speech.numpy(), "marking": marking.numpy(), "yaw": yaw.numpy(), "noise": noise.numpy()}


def test_through_onnx_n_is_a_dynamic_axis_and_the_permutation_holds(gen, tmp_path):
    ort = pytest.importorskip("onnxruntime")
    path = tmp_path / "group.onnx"
    args = _inputs(3, 0, B=1)
    torch.onnx.export(
        gen,
        args,
        str(path),
        input_names=["speech", "marking", "yaw", "noise"],
        output_names=["motion"],
        dynamic_axes={
            "speech": {0: "B"},
            "marking": {0: "B", 2: "n"},
            "yaw": {0: "n", 1: "n"},
            "noise": {0: "B", 2: "n"},
            "motion": {0: "B", 2: "channels"},
        },
        opset_version=17,
        dynamo=False,
    )
    sess = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    for n in (2, 4, 6):
        speech, marking, yaw, noise = _inputs(n, 20 + n, B=1)
        perm = torch.from_numpy(np.random.default_rng(n).permutation(n))
        out = sess.run(None, _feeds(speech, marking, yaw, noise))[0]
        with torch.no_grad():
            want = gen(speech, marking, yaw, noise).numpy()
        assert out.shape == (1, T, CH * n)
        assert np.abs(out - want).max() < 1e-5, n
        outp = sess.run(None, _feeds(speech, marking[..., perm], yaw[perm][:, perm], noise[:, :, perm]))[0]
        assert np.abs(outp.reshape(T, n, CH) - out.reshape(T, n, CH)[:, perm.numpy()]).max() < 1e-5, n
