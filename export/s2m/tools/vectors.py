"""Write the shared test vectors in tests/vectors/ (committed; both test suites read them).

    python -m s2m.tools.vectors

* contracts.json — channel names, seat positions, frame counts and centres,
  rasterised marking: what both languages must compute alike.
* features/<case>.wav (float32, 16 kHz mono) + features/<case>.f32 (expected
  [frames × 33] float32 features from s2m.shared.features) + features/index.json.
  Signals made here: tones, a chirp, noise, silence, clipped and DC-offset
  speech-like signals, quiet speech near the RMS gate, eSpeak NG utterances.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import soundfile as sf

from s2m import jsonfile
from s2m.data import tts
from s2m.shared import contracts, features, level, marking, post
from s2m.shared.audio import resample
from s2m.shared.labels import write_labels
from s2m.tools.vector_files import OUT, REPO, differences

SR = features.SR


def contracts_vector_differences() -> list[str]:
    """contracts_vector() against tests/vectors/contracts.json, within the stated tolerance."""
    t = contracts.tolerance("contracts")
    committed = json.loads((OUT / "contracts.json").read_text())
    return differences(committed, json.loads(json.dumps(contracts_vector())), t["relative"], t["absolute"])


def feature_vector_differences() -> list[str]:
    """s2m.shared.features on every committed feature input against its committed frames, within the stated
    tolerance."""
    t = contracts.tolerance("features")
    out, frames, agree = [], 0, 0
    for name in json.loads((OUT / "features" / "index.json").read_text()):
        x, sr = sf.read(OUT / "features" / f"{name}.wav", dtype="float32")
        want = np.fromfile(OUT / "features" / f"{name}.f32", dtype="<f4").reshape(-1, features.DIM)
        got = features.extract(x) if sr == SR else None
        if got is None or got.shape != want.shape:
            out.append(f"{name}: shape {None if got is None else got.shape} vs {want.shape}")
            continue
        worst = float(np.abs(got[:, 1:] - want[:, 1:]).max())
        if worst > t["mfccAbsolute"]:
            out.append(f"{name}: MFCC/energy differ by {worst:.2e} > {t['mfccAbsolute']}")
        both = (got[:, 0] > 0) & (want[:, 0] > 0)
        if both.any() and np.abs(got[both, 0] - want[both, 0]).max() > t["f0Hz"]:
            out.append(f"{name}: F0 differs by more than {t['f0Hz']} Hz")
        frames, agree = frames + got.shape[0], agree + int(np.sum((got[:, 0] > 0) == (want[:, 0] > 0)))
    if frames and agree / frames < t["voicingAgreement"]:
        out.append(f"voicing agrees on {agree / frames:.4f} of frames < {t['voicingAgreement']}")
    return out


def gaze_vector_differences() -> list[str]:
    """s2m.shared.geometry.gaze_vector() against tests/vectors/gaze.json, within the stated tolerance."""
    from s2m.shared import geometry

    t = contracts.tolerance("gaze")
    want = json.loads(geometry.vector_path().read_text())
    got = json.loads(json.dumps(geometry.gaze_vector()))
    if [f["name"] for f in got["frames"]] != [f["name"] for f in want["frames"]]:
        return ["gaze: the frames differ"]
    out = differences(want["toleranceDeg"], got["toleranceDeg"], 0.0, 0.0, "gaze.toleranceDeg")
    for g, w in zip(got["frames"], want["frames"], strict=True):
        at = f"gaze[{w['name']}]"
        out += differences(w["motion"], g["motion"], 0.0, 0.0, at + ".motion")
        out += differences(w["lookedAt"], g["lookedAt"], 0.0, 0.0, at + ".lookedAt")
        for k in ("origin", "dir"):
            out += differences(w[k], g[k], 0.0, t["positionAbsolute"], f"{at}.{k}")
        out += differences(w["anglesDeg"], g["anglesDeg"], 0.0, t["angleDegAbsolute"], at + ".anglesDeg")
    return out


def freshness() -> dict[str, list[str]]:
    """Every committed vector this package computes, recomputed here and compared within its stated tolerance:
    {vector: differences} (all empty when current)."""
    from s2m.tools import life_vector, meta_vector  # the vectors written beside this module

    return {
        "contracts": contracts_vector_differences(),
        "features": feature_vector_differences(),
        "gaze": gaze_vector_differences(),
        "life": life_vector.vector_differences(),
        "meta-validation": meta_vector.differences(),
    }


def write_f32_wav(path: Path, x: np.ndarray, sr: int = SR) -> None:
    """Mono float32 WAV with a plain header (libsndfile adds a PEAK chunk with a timestamp, so its files differ
    on every run)."""
    data = np.asarray(x, "<f4").tobytes()
    head = b"RIFF" + (36 + len(data)).to_bytes(4, "little") + b"WAVEfmt " + (16).to_bytes(4, "little")
    head += (
        (3).to_bytes(2, "little")
        + (1).to_bytes(2, "little")
        + sr.to_bytes(4, "little")
        + (sr * 4).to_bytes(4, "little")
    )
    head += (4).to_bytes(2, "little") + (32).to_bytes(2, "little") + b"data" + len(data).to_bytes(4, "little")
    Path(path).write_bytes(head + data)


def _speech_like(seconds: float, seed: int) -> np.ndarray:
    """Voiced syllables with a moving F0 and formant-like harmonic weights, separated by pauses."""
    rng = np.random.default_rng(seed)
    x = np.zeros(int(seconds * SR))
    t = 0.2
    while t < seconds - 0.4:
        dur = 0.12 + rng.random() * 0.25
        f0 = 100 + rng.random() * 120
        n = int(dur * SR)
        u = np.arange(n) / n
        f = f0 * (1 + 0.1 * np.sin(np.pi * u))
        ph = np.cumsum(2 * np.pi * f / SR)
        v = sum(np.sin(h * ph) * (math.exp(-((h * f0 - 700) ** 2) / 2e5) + 0.3 / h) for h in range(1, 13))
        i0 = int(t * SR)
        x[i0 : i0 + n] += 0.25 * v * np.sin(np.pi * u) ** 2
        t += dur + (0.5 + rng.random() * 0.5 if rng.random() < 0.2 else 0.04 + rng.random() * 0.1)
    return x


def _espeak(text: str, voice: str, pitch: int) -> np.ndarray:
    y, sr = tts.synthesize_fresh(text, voice, 160, pitch)
    return resample(y, sr, SR)


def cases() -> dict[str, np.ndarray]:
    t = np.arange(int(1.5 * SR)) / SR
    rng = np.random.default_rng(42)
    sp = _speech_like(3.0, 1)
    return {
        "tone220": 0.5 * np.sin(2 * np.pi * 220 * t),
        "tone95_loud": 0.99 * np.sin(2 * np.pi * 95 * t),
        "chirp80_400": 0.4 * np.sin(2 * np.pi * (80 * t + (400 - 80) / (2 * 1.5) * t * t)),
        "noise": 0.2 * rng.standard_normal(t.size),
        "silence": np.zeros(t.size),
        "speechlike": sp,
        "speechlike_clipped": np.clip(sp * 6.0, -1.0, 1.0),
        "speechlike_dc": sp * 0.5 + 0.3,
        "speechlike_quiet": sp * 0.012,
        "espeak_male": _espeak("The meeting went well, and we should talk again next week.", "en-us+m3", 40),
        "espeak_female": _espeak("Really? I thought it would take much longer than that.", "en-us+f3", 65),
        "one_sample": np.array([0.5]),
    }


def contracts_vector() -> dict:
    segs = [(0.0, 1.0, 0), (1.2, 2.05, 1), (2.1, 2.9, 2), (3.0, 9.9, 0)]
    return {
        "channelNames": contracts.all_channel_names(),
        "seats": [list(p) for p in contracts.seat_positions()],
        "frameCounts": [
            [n, sr, features.frame_count(n, sr)]
            for n, sr in [
                (1, SR),
                (533, SR),
                (534, SR),
                (SR, SR),
                (44100, 44100),
                (123457, SR),
                (48000 * 7 + 5, 48000),
            ]
        ],
        "frameCentres16k": features.frame_centres(50).tolist(),
        "marking": {"segments": segs, "frames": 100, "flags": marking.rasterize(segs, 100).astype(int).tolist()},
        "savgol": _savgol_vector(),
        "joins": _join_vector(),
        "windowPlans": _window_plans(),
        "speechLevel": _speech_level_vector(),
        "noise": _noise_vector(),
    }


def _noise_vector() -> list[dict]:
    """s2m.shared.noise: takes, channels and absolute frames (knot boundaries, a large frame, the largest seed)."""
    from s2m.shared import noise

    cases = [(0, 8, 0, 32), (7, 3, 89, 33), (123456789, 2, 1_000_003, 17), (2**32 - 1, 1, 14, 3)]
    return [
        {"seed": s, "channels": c, "first": f, "values": noise.frames(s, c, f, n).ravel().tolist()}
        for s, c, f, n in cases
    ]


def _speech_level_vector() -> list[dict]:
    """s2m.shared.level on feature vector inputs (tests/vectors/features/<case>.wav): a quiet, a loud, a silent, a
    one-sample and an ordinary recording, for src/features/level.ts."""
    out, inputs = [], cases()
    for name in ("speechlike", "speechlike_quiet", "tone95_loud", "silence", "noise", "one_sample", "espeak_male"):
        x = inputs[name].astype(np.float32)
        lv = level.level_db(level.block_levels(x))
        out.append({"case": name, "levelDb": lv, "gainDb": level.gain_db(lv)})
    return out


def _window_plans() -> list[dict]:
    """post.plan_windows on the sizes where its loop turns (one frame, a window's worth, a hop past it), and the
    refusal of zero frames."""
    out = []
    for frames, window, hop in [
        (1, 120, 90),
        (119, 120, 90),
        (120, 120, 90),
        (121, 120, 90),
        (210, 120, 90),
        (211, 120, 90),
        (1000, 120, 90),
        (1000, 120, 120),
        (0, 120, 90),
    ]:
        case = {"frames": frames, "window": window, "hop": hop}
        try:
            out.append({**case, "starts": post.plan_windows(frames, window, hop)})
        except ValueError:
            out.append({**case, "error": True})
    return out


def _join_vector() -> dict:
    """Both joins of s2m.shared.post on fixed windows (steady offsets between windows, as the models make), for
    src/post/concat.ts."""
    from s2m.shared import post

    rng = np.random.default_rng(11)
    w = (np.cumsum(rng.standard_normal((4, 120, 5)), axis=1) * 0.01 + rng.uniform(0, 1, (4, 1, 5))).astype(np.float32)
    return {
        "windows": w.tolist(),
        "overlap": 30,
        "epsilon": 5e-4,
        "algorithm1": post.concatenate(w, 30, 5e-4, "algorithm1").tolist(),
        "crossfade": post.concatenate(w, 30, 5e-4, "crossfade").tolist(),
    }


def _savgol_vector() -> dict:
    """scipy.signal.savgol_filter (mode 'interp') on a fixed noisy series, for src/post/savgol.ts."""
    from scipy.signal import savgol_filter

    rng = np.random.default_rng(5)
    x = np.cumsum(rng.standard_normal((64, 3)), axis=0)
    cases = [(9, 3), (5, 2), (11, 4), (31, 3)]
    return {
        "x": x.tolist(),
        "cases": [
            {"window": w, "order": o, "y": savgol_filter(x, w, o, axis=0, mode="interp").tolist()} for w, o in cases
        ],
    }


def pipeline_case() -> None:
    """A committed generation case: audio + marking + the bundled model's motion from s2m.shared.generate (degrees)."""
    from s2m.shared.generate import generate

    d = OUT / "pipeline"
    d.mkdir(parents=True, exist_ok=True)
    parts = [
        _espeak("So what did you think of the concert last night?", "en-us+m3", 45),
        np.zeros(int(0.4 * SR)),
        _espeak("Honestly, it was far too loud for me, but the band was great.", "en-us+m1", 38),
        np.zeros(int(0.3 * SR)),
        _espeak("I agree, and the second half was much better than the first.", "en-us+m7", 52),
    ]
    bounds, t = [], 0.0
    for i, p in enumerate(parts):
        if i % 2 == 0:
            bounds.append((t, t + p.size / SR, i // 2))
        t += p.size / SR
    x = np.concatenate(parts).astype(np.float32)
    write_f32_wav(d / "audio.wav", x)
    write_labels(d / "labels.txt", bounds)
    name = json.loads((REPO / "public/models/manifest.json").read_text())["default"]
    motion = generate(x, marking.rasterize(bounds, features.frame_count(x.size)), REPO / "public/models" / name)
    motion.astype("<f4").tofile(d / "expected.f32")
    (d / "case.json").write_text(
        json.dumps({"model": name, "frames": int(motion.shape[0]), "segments": bounds}, indent=1) + "\n"
    )
    print(f"pipeline case: {x.size / SR:.1f} s, {motion.shape[0]} frames, model {name}")


def resample_case() -> None:
    """A 44.1 kHz stereo speech file and its features through the Python loader (mean of channels, resample_poly)."""
    from s2m.shared.audio import load

    d = OUT / "resample"
    d.mkdir(parents=True, exist_ok=True)
    parts = []
    for text, voice, pitch in [
        ("Could you pass me the salt, please?", "en-us+f3", 65),
        ("Sure, here you go.", "en-us+m3", 45),
        ("We should leave before the traffic gets bad.", "en+m2", 50),
    ]:
        y, sr = tts.synthesize_fresh(text, voice, 160, pitch)
        parts += [resample(y, sr, 44100), np.zeros(int(0.3 * 44100), np.float32)]
    x = np.concatenate(parts)
    stereo = np.stack([x, 0.85 * np.roll(x, 3)], axis=1)
    sf.write(d / "speech44k_stereo.wav", stereo, 44100, subtype="PCM_16")
    f = features.extract(load(d / "speech44k_stereo.wav"))
    f.astype("<f4").tofile(d / "python_features.f32")
    print(f"resample case: {x.size / 44100:.1f} s at 44.1 kHz stereo, {f.shape[0]} frames")


def main() -> int:
    (OUT / "features").mkdir(parents=True, exist_ok=True)
    (OUT / "contracts.json").write_text(jsonfile.dumps(contracts_vector()) + "\n")
    index = {}
    for name, x in cases().items():
        x = np.asarray(x, np.float32)
        f = features.extract(x)
        write_f32_wav(OUT / "features" / f"{name}.wav", x)
        f.astype("<f4").tofile(OUT / "features" / f"{name}.f32")
        index[name] = {"samples": int(x.size), "frames": int(f.shape[0]), "voiced": int((f[:, 0] > 0).sum())}
        print(f"{name:20s} {x.size / SR:5.2f} s  {f.shape[0]:4d} frames  voiced {index[name]['voiced']}")
    (OUT / "features" / "index.json").write_text(jsonfile.dumps(index, indent=1) + "\n")
    resample_case()
    pipeline_case()
    from s2m.shared import geometry
    from s2m.tools import life_vector, meta_vector

    life_vector.write()
    meta_vector.write()
    return geometry.main([])


if __name__ == "__main__":
    raise SystemExit(main())
