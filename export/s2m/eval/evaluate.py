"""Evaluate generators on the held-out test split against baselines, as the app runs them.

    python -m s2m.eval.evaluate --model public/models/s2m-small.onnx [--model "LABEL=other.onnx" ...]
                           [--checkpoint "LABEL=runs/x/best.pt" ...] [--out docs/results] [--check]

Each test block (the last 10 % of every session, never seen in training or
checkpoint selection) is generated as the app does — windows of 120 every 90,
Algorithm 1, Savitzky–Golay — and compared with the ground truth. Models are
exported ONNX files (no checkpoint needed) or training checkpoints; the first
--model is the one under test. Writes <out>/README.md (tables), metrics.json
and plots. --check compares the first model's numbers with those stored in its
metadata and exits 1 when one differs by more than the tolerance
(s2m.eval.report.TOLERANCE), e.g. on a corpus that is not the one it was trained on.
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from s2m import paths
from s2m.data.behavior import BehaviorConfig, find_beats
from s2m.data.dataset import Windows
from s2m.data.splits import SplitError, load_blocks
from s2m.eval import arms, metrics, report
from s2m.eval.baselines import Baselines
from s2m.eval.methods import EvalError, checkpoint_method, onnx_method
from s2m.eval.selection import generate_blocks
from s2m.shared import contracts, post

REPO = paths.repo()
T = contracts.WINDOW
HOP = contracts.load("generator-io")["inferenceHop"]
C = contracts.CHANNELS  # channels per interlocutor


def perturbations(blocks, stats) -> dict:
    """Speech replaced by silence, and time-reversed (the features of reversed audio are, frame for frame, the
    reversed features up to the centring of frames: |FFT| and YIN do not depend on the direction of time)."""
    from s2m.shared import features

    f0 = features.extract(np.zeros(features.SR, np.float32))[0]
    sil = ((f0 - np.asarray(stats["feature_mean"])) / np.asarray(stats["feature_std"])).astype(np.float32)
    return {
        "silence": [np.broadcast_to(sil, b.speech.shape).copy() for b in blocks],
        "reversed": [b.speech[::-1].copy() for b in blocks],
    }


def block_metrics(d: np.ndarray, b, starts, beats_cfg: BehaviorConfig) -> dict:
    """The per-block numbers of one motion d [F, 132] (degrees) against block b's marking and speech energy."""
    out = {
        "acc_deg": float(np.abs(np.diff(d, 2, axis=0)).mean()),
        "jerk_deg": float(np.abs(np.diff(d, 3, axis=0)).mean()),
        "gaze_at_speaker": metrics.gaze_at_speaker_rate(d, b.marking),
        "energy_ratio": metrics.speaker_listener_energy_ratio(d, b.marking),
        "ratio_per": metrics.per_interlocutor_ratio(d, b.marking),
    }
    out["seam_share"], out["seam_frames"] = metrics.seam_energy_share(d, starts)
    for key, rows in arm_rows(d, b.marking, b.energy).items():
        out[key] = rows
    if b.energy is not None:
        beats = [(p, int(f)) for p in range(3) for f in find_beats(b.energy[:, p], b.marking[:, p], beats_cfg)]
        out["beat_align"], out["beat_align_chance"] = metrics.beat_alignment(d, b.marking, beats)
        out["speech_corr"], out["speech_corr_lag"] = metrics.speech_motion_correlation(d, b.marking, b.energy)
        rng = np.random.default_rng(0)
        shifts = [int(rng.integers(60, max(61, d.shape[0] - 60))) for _ in range(3)]
        out["speech_corr_chance"] = float(
            np.mean([metrics.speech_motion_correlation(d, b.marking, b.energy, shift=s)[0] for s in shifts])
        )
    return out


def arm_rows(d: np.ndarray, marking: np.ndarray, energy: np.ndarray | None) -> dict:
    """s2m.eval.arms' speaking-arm measures as per-interlocutor lists (nan where an interlocutor has too few frames)."""
    rows = arms.speaking_arms(d, marking, energy)
    nan = float("nan")
    keys = ("speed2", "pose_std") + (("corr",) if energy is not None else ())
    return {f"arms_{k}_per": [nan if r[k] is None else r[k] for r in rows] for k in keys}


def evaluate_method(
    gen,
    blocks,
    lo,
    hi,
    perturbed: dict | None,
    post_cfg: dict | None = None,
    with_gt: bool = False,
    io: dict | None = None,
) -> dict:
    """A method's numbers; with_gt also the ground truth's own (fields ending in _gt; the same for every method).
    post_cfg / io: an exported model's post-processing and windowing (its metadata's); default the contract's."""
    span = hi - lo
    hop = (io or {}).get("inferenceHop", HOP)
    outs = generate_blocks(gen, blocks, post_cfg, io=io)
    res: dict[str, list] = {}
    P, Pg, V, Vg = [], [], [], []
    beats_cfg = BehaviorConfig()
    for y, b in zip(outs, blocks, strict=True):
        deg_hat, deg = lo + y * span, lo + b.motion * span
        starts = post.plan_windows(b.speech.shape[0], T, hop)
        P.append(deg_hat), Pg.append(deg), V.append(np.diff(deg_hat, axis=0)), Vg.append(np.diff(deg, axis=0))
        for tag, d in (("", deg_hat), ("_gt", deg)) if with_gt else (("", deg_hat),):
            for k, v in block_metrics(d, b, starts, beats_cfg).items():
                res.setdefault(k + tag, []).append(v)
        res.setdefault("l2", []).append(float(((y - b.motion) ** 2).mean()))
        res.setdefault("vel_l1_deg", []).append(float(np.abs(np.diff(deg_hat, axis=0) - np.diff(deg, axis=0)).mean()))
    with warnings.catch_warnings():  # an interlocutor who never speaks in the split has no ratio (nan), not an error
        warnings.simplefilter("ignore", RuntimeWarning)
        out = {
            k: (np.nanmean(np.asarray(v, float), axis=0).tolist() if "_per" in k else float(np.mean(v)))
            for k, v in res.items()
        }
    out["fd_pose"] = metrics.frechet(np.concatenate(P), np.concatenate(Pg))
    out["fd_vel"] = metrics.frechet(np.concatenate(V), np.concatenate(Vg))
    if perturbed:
        for name, speech in perturbed.items():
            alt = generate_blocks(
                gen,
                [
                    type(b)(b.session, b.first, s, b.marking, b.motion, b.energy)
                    for b, s in zip(blocks, speech, strict=True)
                ],
                post_cfg,
                io=io,
            )
            out[f"change_{name}"] = speech_change(outs, alt, blocks, span)
    out["_first_block"] = (P[0], Pg[0])
    return out


def speech_change(outs, alt, blocks, span) -> dict:
    """Mean |Δ| (deg) between generations with the real and the changed speech: speakers' vs listeners' arms, and
    listeners' gaze + head; `arm_ratio` = speakers' / listeners' arm change."""
    head = [contracts.channel_names().index(n) for n in ("gaze.yaw", "gaze.pitch", "head.x", "head.y", "head.z")]
    sp, li, hd = [], [], []
    for y, z, b in zip(outs, alt, blocks, strict=True):
        d = np.abs((y - z) * span)
        s = metrics.single_speaker(b.marking)
        for p in range(3):
            sp.append(d[s == p][:, C * p + metrics.ARM].ravel())
            li.append(d[(s >= 0) & (s != p)][:, C * p + metrics.ARM].ravel())
            hd.append(d[(s >= 0) & (s != p)][:, [C * p + i for i in head]].ravel())
    a, b_, h = (float(np.concatenate(x).mean()) for x in (sp, li, hd))
    return {"speaker_arms_deg": a, "listener_arms_deg": b_, "listener_gaze_head_deg": h, "arm_ratio": a / max(1e-9, b_)}


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="python -m s2m.eval.evaluate", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--model", action="append", default=[], metavar="[LABEL=]MODEL.onnx")
    ap.add_argument("--checkpoint", action="append", default=[], metavar="[LABEL=]CKPT.pt")
    ap.add_argument("--data", type=Path, default=REPO / "data" / "samples")
    ap.add_argument("--sessions", type=Path, default=REPO / "data" / "sessions")
    ap.add_argument("--out", type=Path, default=REPO / "docs" / "results")
    ap.add_argument("--no-baselines", action="store_true")
    ap.add_argument(
        "--split",
        choices=["test", "val"],
        default="test",
        help="the held-out test split (the report) or the validation split (comparing candidates; never the test)",
    )
    ap.add_argument(
        "--runs",
        action="append",
        default=[],
        metavar="LABEL=RUN_FOLDER",
        help="training runs whose validation curves (val.csv) to plot",
    )
    ap.add_argument("--check", action="store_true", help="compare the first model with the metrics in its metadata")
    return ap


def _methods(a, stats) -> tuple[dict, dict]:
    """The models and checkpoints under test, by label, and where each came from. Raises EvalError."""
    methods, sources = {}, {}
    for spec in a.model:
        label, path = spec.split("=", 1) if "=" in spec else (None, spec)
        gen, md = onnx_method(Path(path), stats)
        label = label or md["name"]
        methods[label], sources[label] = gen, {"model": str(path), "meta": md, "post": md["post"], "io": md["io"]}
    for spec in a.checkpoint:
        label, path = spec.split("=", 1) if "=" in spec else (Path(spec).parent.name, spec)
        if not Path(path).exists():
            raise EvalError(f"{path}: no such checkpoint")
        gen, ck = checkpoint_method(Path(path))
        methods[label], sources[label] = gen, {"checkpoint": str(path), "step": ck["step"], "val": ck.get("val")}
    return methods, sources


def _baselines(data: Path) -> dict:
    b = Baselines(Windows(data, "train"))
    return {
        "baseline: mean pose": b.mean_pose,
        "baseline: random clip, same marking": b.random_same_marking,
        "baseline: nearest neighbour (speech)": b.nearest_speech,
    }


def _evaluate_all(methods: dict, n_models: int, blocks, stats, sources: dict, t0: float) -> dict:
    """Every method on the split; speech perturbations for the models, not the baselines."""
    lo, hi = np.asarray(stats["motion_min"], np.float32), np.asarray(stats["motion_max"], np.float32)
    perturbed = perturbations(blocks, stats)
    results = {}
    for i, (k, g) in enumerate(methods.items()):
        pert = perturbed if i < n_models else None
        r = results[k] = evaluate_method(
            g, blocks, lo, hi, pert, sources.get(k, {}).get("post"), with_gt=i == 0, io=sources.get(k, {}).get("io")
        )
        print(
            f"  {k}: L2 {r['l2']:.4f}, FD poses {r['fd_pose']:.0f}, FD vel {r['fd_vel']:.2f}, "
            f"arm ratio {r['energy_ratio']:.2f} ({time.time() - t0:.0f} s)"
        )
    return results


def _check(summary: dict, first: str, sources: dict, stats) -> int:
    """--check: the first model's numbers against those its metadata stores (exit 1 when they differ)."""
    md = sources[first].get("meta", {})
    want = md.get("training", {}).get("samples", {}).get("digest")
    if want and want != stats.get("digest"):
        print(
            f"warning: this corpus (digest {stats.get('digest')[:12]}…) is not the one {first} was trained on "
            f"({want[:12]}…): it was built by other code or from other sessions (the corpus is byte-identical on "
            "every x86-64 machine: tests/vectors/corpus.json); comparing the numbers within the tolerance",
            file=sys.stderr,
        )
    return report.check(summary["methods"][first], md.get("metrics", {}))


def main(argv=None) -> int:
    ap = _parser()
    a = ap.parse_args(argv)
    if not a.model and not a.checkpoint:
        ap.error("give at least one --model (an exported .onnx) or --checkpoint")
    t0 = time.time()
    try:
        blocks, stats = load_blocks(a.data, a.split, a.sessions)
        methods, sources = _methods(a, stats)
    except (EvalError, SplitError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if any(b.energy is None for b in blocks):
        print(
            f"note: {a.sessions} lacks the sessions' per-person audio; BeatAlign and the speech correlation are skipped"
        )
    n_models = len(methods)
    if not a.no_baselines:
        methods.update(_baselines(a.data))
    results = _evaluate_all(methods, n_models, blocks, stats, sources, t0)
    first = next(iter(methods))
    runs = dict(r.split("=", 1) for r in a.runs)
    summary = report.write(a.out, results, sources, blocks, stats, first, time.time() - t0, runs, a.split)
    print(f"evaluated {len(methods)} methods in {time.time() - t0:.0f} s → {a.out}")
    return _check(summary, first, sources, stats) if a.check else 0


if __name__ == "__main__":
    raise SystemExit(main())
