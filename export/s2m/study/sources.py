"""Where a study's clips come from: held-out segments of the corpus, or the user's own recordings + marking."""

from __future__ import annotations

import random
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import soundfile as sf

from s2m.shared import contracts


def marking_segments(marking: np.ndarray) -> list[dict]:
    out = []
    for p in range(marking.shape[1]):
        on = np.flatnonzero(np.diff(np.r_[0, marking[:, p] > 0.5, 0].astype(int)))
        for s, e in zip(on[::2], on[1::2], strict=True):
            out.append({"start": s / contracts.FPS, "end": e / contracts.FPS, "who": p})
    return sorted(out, key=lambda x: x["start"])


def choose_clips(blocks, n: int, lo_s: float, hi_s: float, rng: random.Random) -> list[tuple[int, int, int]]:
    """(block, first frame, frames) of n clips, not overlapping one another."""
    taken: dict[int, list[tuple[int, int]]] = {}
    order = list(range(len(blocks)))
    rng.shuffle(order)
    out = []
    for tries in range(200 * n):
        if len(out) == n:
            break
        b = order[tries % len(order)]
        frames = int(round(rng.uniform(lo_s, hi_s) * contracts.FPS))
        room = blocks[b].speech.shape[0] - frames
        if room < 0:
            continue
        s = rng.randint(0, room)
        if any(s < e and t < s + frames for t, e in taken.get(b, [])):
            continue
        taken.setdefault(b, []).append((s, s + frames))
        out.append((b, s, frames))
    if len(out) < n:
        raise SystemExit(f"error: the test split holds only {len(out)} clips of {lo_s:g}–{hi_s:g} s; ask for fewer")
    return out


@dataclass
class ClipSource:
    """One clip: its audio, marking [frames, 3], and each condition's motion in degrees [frames, 132]."""

    frames: int
    audio: np.ndarray
    sr: int
    marking: np.ndarray
    motion: Callable[[dict], np.ndarray]
    source: dict


def recording_sources(a, stems: dict[str, Path]) -> list[ClipSource]:
    from s2m.shared.audio import load as load_audio
    from s2m.shared.features import frame_count
    from s2m.shared.generate import generate
    from s2m.shared.labels import read_labels
    from s2m.shared.marking import rasterize

    out = []
    for audio_path, labels in a.recording:
        whole = load_audio(audio_path)
        segs = read_labels(Path(labels), duration=whole.size / contracts.SR)  # checked against the whole recording
        x = whole[: int(a.seconds[1] * contracts.SR)]
        n = int(x.size / contracts.SR * contracts.FPS)
        m = rasterize(segs, frame_count(x.size))  # the features' frames (one more than n: frame 0 is at t = 0)

        def motion(cond, x=x, m=m, n=n):
            assert cond["kind"] == "model", "build refuses references for recordings"
            return generate(x, m, stems[cond["id"]])[:n]

        out.append(
            ClipSource(
                n,
                x.astype(np.float32),
                contracts.SR,
                m,
                motion,
                {"recording": Path(audio_path).name, "labels": Path(labels).name},
            )
        )
    return out


def corpus_sources(a, blocks, stats, gens, rng) -> list[ClipSource]:
    from s2m.data.splits import Block
    from s2m.eval.selection import generate_blocks

    lo, hi = np.asarray(stats["motion_min"], np.float32), np.asarray(stats["motion_max"], np.float32)
    mean_pose = []
    out = []
    for bi, s, n in choose_clips(blocks, a.clips, a.seconds[0], a.seconds[1], rng):
        b = blocks[bi]
        seg = Block(b.session, b.first + s, b.speech[s : s + n], b.marking[s : s + n], b.motion[s : s + n], None)
        x, sr = sf.read(a.sessions / b.session / "mix.wav", dtype="float32")
        t0 = int(round(seg.first / contracts.FPS * sr))
        audio = x[t0 : t0 + int(round(n / contracts.FPS * sr))]

        def motion(cond, seg=seg, bi=bi, n=n):
            if cond["kind"] == "model":
                gen, md = gens[cond["id"]]
                y = generate_blocks(gen, [seg], md["post"], io=md["io"])[0]
            elif cond["reference"] == "ground-truth":
                y = seg.motion
            elif cond["reference"] == "mean-pose":
                if not mean_pose:
                    mean_pose.append(np.load(Path(a.data) / "train" / "motion.npy", mmap_mode="r").mean(axis=0))
                y = np.repeat(mean_pose[0][None], n, axis=0)
            else:  # random-clip: another block's motion of the same length, seeded
                others = [o for o in range(len(blocks)) if o != bi and blocks[o].motion.shape[0] >= n] or [bi]
                o = rng.choice(others)
                st = rng.randint(0, blocks[o].motion.shape[0] - n)
                y = blocks[o].motion[st : st + n]
            return lo + np.asarray(y, np.float32) * (hi - lo)

        out.append(
            ClipSource(
                n,
                audio,
                sr,
                seg.marking,
                motion,
                {
                    "split": "test",
                    "session": b.session,
                    "firstFrame": int(seg.first),
                    "corpus": stats.get("digest", ""),
                },
            )
        )
    return out
