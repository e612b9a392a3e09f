"""Import a real three-party recording as a session folder (the synthetic corpus's format).

    python -m s2m.data.import SRC [--out data/imported/NAME]

SRC folder:
  p0.bvh p1.bvh p2.bvh        one BVH per interlocutor (any skeleton with a known name map:
                              VRM/our export, Mixamo-style, Talking-With-Hands/DAZ-style; any channel order;
                              zero pose = T-pose, +Y up, facing +Z)
  mix.wav | p0.wav p1.wav p2.wav   one mixed recording, or one per interlocutor (mixed here)
  labels.txt | marking.csv    Audacity label track (start<TAB>end<TAB>P1|P2|P3) or CSV start,end,speaker (0-based);
                              omitted: derived from the per-interlocutor recordings by voice activity
  p0_gaze.csv …               optional: time,yaw,pitch (degrees, eye-in-head) per interlocutor

Per-person recordings are mixed as the app mixes them (s2m.shared.audio.mix_tracks: the sum, scaled down when it would
clip). BVH Euler angles are unwrapped along time and clipped to the layout's joint limits, with a warning that
counts the clipped values per joint. Writes mix.wav (16 kHz), marking.csv, motion.npy [frames, 132] at 30 fps,
session.json, into OUT.part and renames it when complete.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
import warnings
from pathlib import Path

import numpy as np
import soundfile as sf

from s2m import jsonfile
from s2m import paths
from s2m.shared import contracts, features
from s2m.data.atomic import write_atomic
from s2m.shared.audio import load as load_audio
from s2m.shared.audio import mix_tracks
from s2m.shared.labels import LabelError, format_csv, read_labels
from s2m.shared.marking import MarkingError, check_people, true_runs
from s2m.data.behavior import energy_db
from s2m.data.bvh import BVHError, JointLimitWarning, read_bvh, to_layout
from s2m.data.sessions import SessionError, check_no_overlap

REPO = paths.repo()
FPS = contracts.FPS


def vad_marking(tracks: list[np.ndarray], frames: int, hangover_s: float = 0.3) -> list[tuple[float, float, int]]:
    """Who speaks when, from one recording per interlocutor: the loudest track above a noise-relative threshold,
    with hysteresis and a hang-over, one speaker at a time."""
    e = np.stack([energy_db(t, frames) for t in tracks])  # [3, F]
    floor = np.percentile(e, 10, axis=1, keepdims=True)
    on = e > floor + 15
    loud = np.where(on.any(0), e.argmax(0), -1)
    who = np.full(frames, -1)
    cur, quiet = -1, 0
    for k in range(frames):
        if loud[k] >= 0:
            cur, quiet = int(loud[k]), 0
        elif cur >= 0:
            quiet += 1
            if quiet > hangover_s * FPS:
                cur = -1
        who[k] = cur
    return sorted((a / FPS, b / FPS, p) for p in range(len(tracks)) for a, b in true_runs(who == p) if b - a >= 3)


def _resample_motion(m: np.ndarray, fps_in: float, frames: int) -> np.ndarray:
    t_in = np.arange(m.shape[0]) / fps_in
    t = np.arange(frames) / FPS
    return np.stack([np.interp(t, t_in, m[:, c]) for c in range(m.shape[1])], axis=1).astype(np.float32)


def _gaze_csv(path: Path, n: int, fps: float) -> np.ndarray:
    rows = []
    with open(path, newline="") as fh:
        for i, row in enumerate(csv.reader(fh), start=1):
            if i == 1 and not row[0].replace(".", "").isdigit():
                continue
            try:
                rows.append([float(row[0]), float(row[1]), float(row[2])])
            except (ValueError, IndexError):
                raise SessionError(f"{path}:{i}: expected time,yaw,pitch numbers") from None
    a = np.array(rows)
    t = np.arange(n) / fps
    return np.stack([np.interp(t, a[:, 0], a[:, 1]), np.interp(t, a[:, 0], a[:, 2])], axis=1)


def _marking(src: Path, seconds: float, tracks, frames: int):
    """The recording's segments and where they came from: labels.txt, marking.csv, or the voice activity of the
    per-person tracks; three people at most (an imported session is a three-person one)."""
    if (src / "labels.txt").exists():
        mpath = src / "labels.txt"
        segs = read_labels(mpath, duration=seconds)
    elif (src / "marking.csv").exists():
        mpath = src / "marking.csv"
        segs = read_labels(mpath, duration=seconds)
    elif tracks is not None:
        segs = vad_marking(tracks, frames)
        mpath = src / "(voice activity)"
    else:
        raise SessionError(
            f"{src}: no speaker marking: add labels.txt or marking.csv, or per-interlocutor p0.wav … p2.wav"
        )
    try:
        check_people(segs, contracts.MARKING_DIM, "an imported session")
    except MarkingError as e:
        raise SessionError(f"{mpath}: {e}") from None
    return segs, mpath


def import_session(src: Path, out: Path) -> dict:
    src = Path(src)
    bvhs = [src / f"p{p}.bvh" for p in range(3)]
    for b in bvhs:
        if not b.exists():
            raise SessionError(f"{src}: missing {b.name} (one BVH per interlocutor: p0.bvh, p1.bvh, p2.bvh)")
    per = [src / f"p{p}.wav" for p in range(3)]
    if (src / "mix.wav").exists():
        mix = load_audio(src / "mix.wav")
        tracks = [load_audio(p) for p in per] if all(p.exists() for p in per) else None
    elif all(p.exists() for p in per):
        tracks = [load_audio(p) for p in per]
        n = max(t.size for t in tracks)
        tracks = [np.pad(t, (0, n - t.size)) for t in tracks]
        mix = mix_tracks(tracks)  # scaled when the sum would clip, as the app mixes them
    else:
        raise SessionError(f"{src}: no audio: add mix.wav, or p0.wav, p1.wav and p2.wav")
    frames = features.frame_count(mix.size)
    seconds = mix.size / features.SR
    parts = []
    for p, b in enumerate(bvhs):
        bv = read_bvh(b)
        gz = src / f"p{p}_gaze.csv"
        fps_in = 1.0 / bv.frame_time
        gaze = _gaze_csv(gz, bv.data.shape[0], fps_in) if gz.exists() else None
        m = to_layout(bv, b, gaze)
        dur = m.shape[0] / fps_in
        if abs(dur - seconds) > 1.0:
            raise SessionError(
                f"{b}: motion lasts {dur:.2f} s but the audio {seconds:.2f} s; trim them to the same span"
            )
        parts.append(_resample_motion(m, fps_in, frames))
    segs, mpath = _marking(src, seconds, tracks, frames)
    check_no_overlap(segs, mpath)
    for a, b_, w in segs:
        if b_ > seconds + 0.5 or a < 0:
            raise SessionError(f"{mpath}: segment {a:.2f}–{b_:.2f} s lies outside the audio (0–{seconds:.2f} s)")
    info = {"source": src.name, "seconds": seconds, "frames": frames, "turns": len(segs), "imported": True}

    def write(tmp: Path) -> None:
        tmp.mkdir(parents=True)
        sf.write(tmp / "mix.wav", mix, features.SR, subtype="PCM_16")
        (tmp / "marking.csv").write_text(format_csv(segs), encoding="utf-8")
        np.save(tmp / "motion.npy", np.concatenate(parts, axis=1))
        (tmp / "session.json").write_text(jsonfile.dumps(info, indent=1))

    write_atomic(Path(out), write)
    return info


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m s2m.data.import", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("src", type=Path)
    ap.add_argument("--out", type=Path)
    a = ap.parse_args(argv)
    out = a.out or REPO / "data" / "imported" / a.src.name
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", JointLimitWarning)
        try:
            info = import_session(a.src, out)
        except (SessionError, LabelError, BVHError, features.AudioError) as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
        finally:
            for w in caught:
                print(f"warning: {w.message}", file=sys.stderr)
    print(
        f"imported {a.src} → {out}: {info['seconds']:.1f} s, {info['frames']} frames, {info['turns']} speaker segments"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
