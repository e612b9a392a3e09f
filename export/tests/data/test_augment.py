"""The corpus's augmentation does what its names say, measured on signals whose answer is known."""

import hashlib

import numpy as np
import pytest

from s2m.data import augment as A

SR = 16000
# sha256 of audioop.lin2ulaw over every 16-bit value, and of audioop.ulaw2lin over the 256 codes (Python 3.11)
MULAW_TABLE_SHA256 = "81d633c9e6972a18c74a58720b96cb8ca0bdd096d4060b646dd708c3b846019a"
MULAW_DECODE_SHA256 = "3dab54339e520bb2c924826e3b72a917a2b612e9fd12fc867500f1d983a75827"


def _tone(hz: float, seconds: float = 1.0) -> np.ndarray:
    return 0.5 * np.sin(2 * np.pi * hz * np.arange(int(seconds * SR)) / SR)


def _pitch(x: np.ndarray) -> float:
    """The strongest frequency (Hz) of the middle of x, to a fraction of a bin (quadratic peak)."""
    seg = x[x.size // 4 : 3 * x.size // 4]
    spec = np.abs(np.fft.rfft(seg * np.hanning(seg.size), 16 * seg.size))
    k = int(np.argmax(spec))
    a, b, c = np.log(spec[k - 1 : k + 2])
    return (k + 0.5 * (a - c) / (a - 2 * b + c)) * SR / (16 * seg.size)


@pytest.mark.parametrize("speed", [0.88, 1.15])
def test_wsola_changes_the_length_not_the_pitch(speed):
    y = A.wsola(_tone(200.0), speed)
    assert y.size == round(SR / speed)
    assert _pitch(y) == pytest.approx(200.0, abs=1.0)
    mid = y[y.size // 4 : 3 * y.size // 4]
    assert np.sqrt(np.mean(mid**2)) == pytest.approx(0.5 / np.sqrt(2), rel=0.05)  # no gaps, no doubled frames


def test_wsola_does_not_fade_the_ends():
    y = A.wsola(_tone(200.0), 1.1)
    rms = lambda z: np.sqrt(np.mean(z**2))  # noqa: E731
    middle = rms(y[y.size // 2 : y.size // 2 + 800])
    assert rms(y[:256]) == pytest.approx(middle, rel=0.1) and rms(y[-256:]) == pytest.approx(middle, rel=0.1)


@pytest.mark.parametrize("slope", [0.0, -3.0, -6.0])
def test_noise_has_its_slope_and_nothing_below_the_band(slope):
    """Power per octave falls by |slope| − 3 dB (white +3, pink 0, brown −3), no offset, nothing below 50 Hz."""
    y = A.colored_noise(np.random.default_rng(2), 8 * SR, slope)
    assert abs(y.mean()) < 1e-3 and np.sqrt(np.mean(y**2)) == pytest.approx(1.0)
    p = np.abs(np.fft.rfft(y)) ** 2
    f = np.fft.rfftfreq(y.size, 1 / SR)
    assert p[f < A.NOISE_LOW_HZ].sum() < 1e-9 * p.sum()
    octave = lambda lo: p[(f >= lo) & (f < 2 * lo)].sum()  # noqa: E731
    assert 10 * np.log10(octave(2000) / octave(1000)) == pytest.approx(slope + 3.0, abs=0.5)


@pytest.mark.parametrize("semitones", [-2.0, 2.0])
def test_voice_change_shifts_the_pitch_and_keeps_the_length(semitones):
    y = A.voice_change(_tone(200.0), semitones, 1.0)
    assert abs(y.size - SR) <= 2
    assert _pitch(y) == pytest.approx(200.0 * 2 ** (semitones / 12), rel=0.01)


def test_mulaw_matches_g711():
    """Codes of Sun's g711.c convention (CPython's audioop, which implements it, gave these), over every 16-bit value:
    the whole table pinned by its digest (taken from audioop, which Python 3.13 removed); the error at most half a
    step."""
    x = np.array([0, 32767, -32768, -1, 100, 1000, -5000, -31611])
    assert A.mulaw_encode(x).tolist() == [255, 128, 0, 126, 242, 206, 43, 0]
    assert A.mulaw_decode(np.array([255, 128, 0, 127, 242])).tolist() == [0, 32124, -32124, 0, 104]
    every = np.arange(-32768, 32768)
    table = A.mulaw_encode(every).astype(np.uint8).tobytes()
    assert hashlib.sha256(table).hexdigest() == MULAW_TABLE_SHA256
    decoded = A.mulaw_decode(np.arange(256)).astype("<i2").tobytes()
    assert hashlib.sha256(decoded).hexdigest() == MULAW_DECODE_SHA256
    err = np.abs(A.mulaw_decode(A.mulaw_encode(every)) - every)
    top = np.abs(every) < 32000
    assert err[top].max() <= 516  # half the widest step (1024) and the 14-bit truncation


def test_telephone_removes_what_lies_above_4_khz():
    x = _tone(1000.0) + _tone(6000.0)
    y = A.telephone(x)
    spec = np.abs(np.fft.rfft(y[2000:-2000]))
    f = np.fft.rfftfreq(y.size - 4000, 1 / SR)
    assert spec[np.abs(f - 6000) < 20].max() < 1e-3 * spec[np.abs(f - 1000) < 20].max()


def test_room_response_decays_at_its_rt60():
    """Schroeder's backward integration: the energy decay falls 20 dB (−5 to −25) in rt60/3."""
    rir = A.room_response(np.random.default_rng(1), rt60=0.5, drr_db=-20.0)  # reverberant, to see the tail
    edc = np.cumsum((rir**2)[::-1])[::-1]
    db = 10 * np.log10(edc / edc[0])
    t5, t25 = np.argmax(db < -5) / SR, np.argmax(db < -25) / SR
    assert 3 * (t25 - t5) == pytest.approx(0.5, rel=0.1)
    direct = A.room_response(np.random.default_rng(1), rt60=0.5, drr_db=6.0)
    assert 10 * np.log10(1.0 / np.sum(direct[1:] ** 2)) == pytest.approx(6.0, abs=0.01)


def test_noise_is_added_at_its_snr():
    speech = np.concatenate([np.zeros(SR), _tone(300.0, 2.0)])
    room = A.Room(rt60=None, drr_db=0.0, noise_slope=-3.0, snr_db=20.0, telephone=False)
    mix = A.apply_room([speech], room, np.random.default_rng(0))
    noise = mix.astype(np.float64) - speech
    assert 20 * np.log10(A.active_rms(speech) / np.sqrt(np.mean(noise**2))) == pytest.approx(20.0, abs=0.1)


def test_a_dry_quiet_room_changes_nothing():
    x = _tone(440.0)
    room = A.Room(rt60=None, drr_db=0.0, noise_slope=None, snr_db=0.0, telephone=False)
    assert np.array_equal(A.apply_room([x], room, np.random.default_rng(0)), x.astype(np.float32))


def test_the_default_ten_sessions_cover_every_room_and_channel():
    rooms = [A.draw_room(np.random.default_rng(i), i) for i in range(10)]
    assert sum(r.rt60 is not None for r in rooms) == 5
    assert sum(r.noise_slope is not None for r in rooms) == 6
    assert sum(r.telephone for r in rooms) == 2
    dry = [i for i, r in enumerate(rooms) if r.rt60 is None and r.noise_slope is None and not r.telephone]
    assert dry == [3, 7]
    assert all(0.2 <= r.rt60 <= 0.7 for r in rooms if r.rt60) and all(10 <= r.snr_db <= 35 for r in rooms)
