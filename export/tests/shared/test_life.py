"""Face and idle life (s2m.shared.life, the twin of src/motion/life.ts): goals on the sample conversation through the
app's
pipeline, closed mouths on silence, a DC offset and clipped speech, and the same life from the same seed."""

import numpy as np

from s2m import paths
from s2m.eval import life_report
from s2m.shared import features, life
from s2m.shared.generate import generate

REPO = paths.repo()
MODEL = REPO / "public" / "models" / "s2m-conv-gan"


def test_sample_mouths_follow_their_speaker_and_listeners_stay_closed():
    own, mix, mark = life_report.sample(REPO)
    rows = life_report.measure(own, mix, mark, generate(mix, mark, MODEL))["rows"]
    for r in rows:
        assert r["corr"] >= 0.6 and r["listening_open"] < 0.05, r
        assert r["longest_blink_ms"] <= 400


def _mouth(x: np.ndarray, speaking: bool = True) -> np.ndarray:
    f = features.extract(x.astype(np.float32))
    mark = np.full((len(f), 3), 1.0 if speaking else 0.0, np.float32)
    return life.from_features(f, mark, np.zeros((len(f), 132), np.float32))["face"][:, :, 0]


def test_silence_dc_and_clipping_keep_mouths_plausible():
    sr = features.SR
    assert _mouth(np.zeros(3 * sr)).max() == 0
    # DC: closed throughout; only the recording's last frame, whose window runs past the end into zeros (a step
    # from the offset to nothing), may open
    assert _mouth(np.full(3 * sr, 0.3))[:-1].max() == 0
    t = np.arange(3 * sr) / sr
    syllables = np.sin(2 * np.pi * 180 * t) * (np.sin(2 * np.pi * 4 * t) > 0)
    clipped = np.clip(syllables * 20, -1, 1)  # heavily clipped speech-like bursts: opens and closes, never past 1
    m = _mouth(clipped)[:, 0]
    assert m.max() <= 1 and (m[30:] > 0.7).mean() > 0.2 and (m[30:] < 0.3).mean() > 0.1  # each burst, not a hold
    assert _mouth(clipped, speaking=False).max() == 0


def test_the_same_seed_replays_the_same_life():
    rng = np.random.default_rng(0)
    lv, tl, vo = rng.uniform(0, 150, (300, 3)), rng.uniform(-40, 60, (300, 3)), rng.random((300, 3)) > 0.5
    mk, gz = rng.random((300, 3)) > 0.5, rng.uniform(-10, 10, (300, 3, 2))
    a, b, c = (life.compute(lv, tl, vo, mk, gz, seed) for seed in (3, 3, 4))
    assert all(np.array_equal(a[k], b[k]) for k in a)
    assert not np.array_equal(a["face"][:, :, 6], c["face"][:, :, 6])
