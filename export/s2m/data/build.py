"""Sessions → training samples, as the paper's section 4.

    python -m s2m.data.build [--sessions data/sessions] [--out data/samples] [--hop 10]
                             [--test-fraction 0.1] [--val-fraction 0.1]

Per frame: 33 speech features (s2m.shared.features on the mixed audio), 3 marking
flags, 132 kinematic channels. Samples are 120-frame windows starting every
`hop` frames (hop 10: 110 frames shared with the next, the paper's Fig. 3).

Split: the last `test-fraction` of every session (a contiguous block of time)
is the test split, the `val-fraction` before it the validation split (for
checkpoint selection), the rest training. Windows lie wholly inside one block;
the windows that would straddle a boundary are dropped, so no validation or
test frame is ever seen in training. stats.json lists every block
(session, first frame in the session, frames, first row in the split's arrays).
Kinematics are min–max normalised to [0, 1] per channel with the training
frames' range; features are z-scored with the training frames' mean and std
(both stored in stats.json and later in the model metadata).

Output (memory-mappable .npy): <split>/speech.npy [N, 33], marking.npy [N, 3],
motion.npy [N, 132] (normalised), starts.npy (window start rows), plus
stats.json. Written to <out>.part and renamed when complete; features are
cached per session (features-<config hash>.npy), so reruns are cheap and
give identical files.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from s2m import jsonfile
from s2m import paths
from s2m.shared import contracts, features
from s2m.data import portable
from s2m.data.atomic import write_atomic
from s2m.data.sessions import list_sessions, load_session

REPO = paths.repo()
T = contracts.WINDOW


def _feature_cache(folder: Path, audio: np.ndarray) -> np.ndarray:
    key = hashlib.sha1(json.dumps(contracts.load("features"), sort_keys=True).encode()).hexdigest()[:10]
    path = folder / f"features-{key}.npy"
    if path.exists():
        f = np.load(path)
        if f.shape[0] == features.frame_count(audio.size):
            return f
    f = features.extract(audio)
    write_atomic(path, lambda tmp: _save_npy(tmp, f))
    return f


def _save_npy(path: Path, a: np.ndarray) -> None:
    with open(path, "wb") as fh:  # a file handle: np.save would append .npy to a path
        np.save(fh, a)


SPLITS = ("train", "val", "test")


def corpus_digest(folders) -> str:
    """SHA-256 over every session's audio, marking and motion bytes (what a model was trained on, to the byte)."""
    h = hashlib.sha256()
    for folder in folders:
        for name in ("mix.wav", "p0.wav", "p1.wav", "p2.wav", "marking.csv", "motion.npy"):
            f = Path(folder) / name
            if f.exists():
                h.update(f"{Path(folder).name}/{name}\0".encode())
                h.update(f.read_bytes())
    return h.hexdigest()


def split_bounds(frames: int, test_fraction: float, val_fraction: float) -> dict[str, tuple[int, int]]:
    """[first, end) frames of the train, val and test blocks of one session (val may be empty)."""
    b_test = int(round(frames * (1.0 - test_fraction)))
    b_val = int(round(frames * (1.0 - test_fraction - val_fraction)))
    return {"train": (0, b_val), "val": (b_val, b_test), "test": (b_test, frames)}


def block_starts(a: int, b: int, hop: int) -> np.ndarray:
    """Window starts (relative to a) of the windows lying wholly in [a, b)."""
    return np.arange(0, b - a - T + 1, hop)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m s2m.data.build", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--sessions", type=Path, default=REPO / "data" / "sessions")
    ap.add_argument("--out", type=Path, default=REPO / "data" / "samples")
    ap.add_argument("--hop", type=int, default=10)
    ap.add_argument("--test-fraction", type=float, default=0.1)
    ap.add_argument("--val-fraction", type=float, default=0.1, help="validation block before the test block (0: none)")
    a = ap.parse_args(argv)
    if not (0 < a.test_fraction < 1 and 0 <= a.val_fraction < 1 and a.test_fraction + a.val_fraction < 0.9):
        raise SystemExit("need 0 < --test-fraction, 0 ≤ --val-fraction and test + val < 0.9 (training keeps the rest)")
    t0 = time.time()
    folders = list_sessions(a.sessions)
    parts = {k: [] for k in SPLITS}
    summary = []
    for folder in tqdm(folders, desc="sessions", unit="session", file=sys.stdout):
        s = load_session(folder)
        f = _feature_cache(folder, s.audio)
        n = f.shape[0]
        bounds = split_bounds(n, a.test_fraction, a.val_fraction)
        row = {"session": s.name, "frames": n}
        for split, (lo_, hi_) in bounds.items():
            st = block_starts(lo_, hi_, a.hop)
            parts[split].append((f[lo_:hi_], s.marking[lo_:hi_], s.motion[lo_:hi_], st, s.name, lo_))
            row[f"{split}_windows"] = int(st.size)
        summary.append(row)
    train_f, train_m = _cat(parts, 0, "train"), _cat(parts, 2, "train")
    fmean, fstd = train_f.mean(0), train_f.std(0)
    fstd = np.where(fstd > 1e-6, fstd, 1.0)
    mmin, mmax = train_m.min(0), train_m.max(0)
    # A channel that never moves in training would map to 0, which the decoder's
    # (h + 1)/2 output cannot reach; centre it at 0.5 with a 1° span instead.
    flat = mmax - mmin <= 1e-6
    mmin, mmax = np.where(flat, mmin - 0.5, mmin), np.where(flat, mmax + 0.5, mmax)
    recipes = _recipes([_session_info(f) for f in folders])
    imported = len(folders) - sum(recipes.values())
    stats = write_atomic(
        a.out, lambda tmp: _write_samples(tmp, a, parts, folders, summary, imported, recipes, fmean, fstd, mmin, mmax)
    )
    counts = stats["counts"]
    total = sum(c["frames"] for c in counts.values())
    names = contracts.all_channel_names()
    print(
        f"{len(folders)} sessions ({imported} imported), {total} frames ({total / contracts.FPS / 60:.1f} min); "
        "samples: " + ", ".join(f"{k} {counts[k]['windows']}" for k in SPLITS) + f" (window {T}, hop {a.hop})"
    )
    widest = np.argsort(-(mmax - mmin))[:6]
    print("widest channel ranges (deg): " + ", ".join(f"{names[i]} [{mmin[i]:.0f}, {mmax[i]:.0f}]" for i in widest))
    print(f"corpus digest {stats['digest']}")
    print(f"wrote {a.out} in {time.time() - t0:.0f} s")
    return 0


def _cat(parts: dict, k: int, split: str) -> np.ndarray:
    """Field k (0 speech, 1 marking, 2 motion) of every session's block of a split, in session order."""
    return np.concatenate([p[k] for p in parts[split]])


def _recipes(info: list[dict]) -> dict:
    """How many synthetic sessions each s2m.data.synth recipe made (session.json says; older ones are espeak)."""
    synthetic = [i for i in info if not i.get("imported")]
    varied = sum(1 for i in synthetic if i.get("recipe") == "varied")
    return {"espeak": len(synthetic) - varied, "varied": varied}


def _session_info(folder: Path) -> dict:
    p = Path(folder) / "session.json"
    return json.loads(p.read_text()) if p.exists() else {}


def _write_samples(tmp: Path, a, parts, folders, summary, imported, recipes, fmean, fstd, mmin, mmax) -> dict:
    """The split arrays and stats.json into the folder tmp; returns the stats."""
    span = mmax - mmin
    counts, blocks = {}, {}
    for split in SPLITS:
        d = tmp / split
        d.mkdir(parents=True)
        offs, starts, blocks[split] = 0, [], []
        for feats, mark, mot, st, name, first in parts[split]:
            starts.append(st + offs)
            blocks[split].append(
                {"session": name, "first": int(first), "frames": int(feats.shape[0]), "row": int(offs)}
            )
            offs += feats.shape[0]
        np.save(d / "speech.npy", ((_cat(parts, 0, split) - fmean) / fstd).astype(np.float32))
        np.save(d / "marking.npy", _cat(parts, 1, split).astype(np.float32))
        np.save(d / "motion.npy", np.clip((_cat(parts, 2, split) - mmin) / span, 0.0, 1.0).astype(np.float32))
        np.save(d / "starts.npy", np.concatenate(starts).astype(np.int64))
        counts[split] = {"frames": int(offs), "windows": int(sum(x.size for x in starts))}
    stats = {
        "feature_mean": fmean.tolist(),
        "feature_std": fstd.tolist(),
        "motion_min": mmin.tolist(),
        "motion_max": mmax.tolist(),
        "window": T,
        "hop": a.hop,
        "test_fraction": a.test_fraction,
        "val_fraction": a.val_fraction,
        "sessions": summary,
        "imported_sessions": imported,  # sessions from s2m.data.import (the rest are synthetic)
        "recipes": recipes,
        "blocks": blocks,
        "counts": counts,
        "source": str(a.sessions.name),
        "features": contracts.load("features"),
        "digest": corpus_digest(folders),
    }
    (tmp / "stats.json").write_text(jsonfile.dumps(stats, indent=1))
    return stats


if __name__ == "__main__":
    portable.reexec_pinned()  # the same bytes on every x86-64 machine
    raise SystemExit(main())
