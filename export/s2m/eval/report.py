"""The evaluation report: tables with every row's own chance level, the product's goals checked, plots."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from s2m import jsonfile
from s2m.eval.plots import plot_runs, plot_speaker
from s2m.shared import contracts

# --check: |ours − stored| ≤ ABS + REL·|stored| for every number. On the corpus the model was trained on (same
# digest) the numbers agree to ~1e-6; a corpus regenerated elsewhere differs in its female-voice sessions (eSpeak NG,
# see s2m.data.tts.synthesize_isolated), which moved the numbers by up to 3.5 % when measured, hence 5 %.
TOLERANCE = {"rel": 0.05, "abs": 1e-3}
CHECKED = (
    "l2",
    "vel_l1_deg",
    "fd_pose",
    "fd_vel",
    "gaze_at_speaker",
    "energy_ratio",
    "beat_align",
    "speech_corr",
    "seam_share",
)


def _f(v, k=""):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "—"
    if k == "l2":
        return f"{v:.4f}"
    return f"{v:.3f}" if abs(v) < 10 else f"{v:.1f}"


def _gt(r: dict) -> dict:
    """The ground truth's own row, from the _gt fields the first method carries (evaluate_method with_gt)."""
    g = {k[:-3]: v for k, v in r.items() if k.endswith("_gt")}
    g.update(l2=0.0, vel_l1_deg=0.0, fd_pose=0.0, fd_vel=0.0)
    return g


def _error_table(rows: dict) -> list[str]:
    L = [
        "| method | L2 (MSE, normalised) | L1 velocity error (deg/frame) | Fréchet, poses | Fréchet, velocities | "
        "mean abs. acceleration (deg/frame²) | mean abs. jerk (deg/frame³) |",
        "|---|---|---|---|---|---|---|",
    ]
    for n, r in rows.items():
        L.append(
            f"| {n} | "
            + " | ".join(_f(r.get(k), k) for k in ("l2", "vel_l1_deg", "fd_pose", "fd_vel", "acc_deg", "jerk_deg"))
            + " |"
        )
    return L


def _behaviour_table(rows: dict) -> list[str]:
    L = [
        "",
        "Behaviour. Each cell shows the row's own value and, in brackets, its own chance level (BeatAlign: the "
        "row's kinematic beats shifted by random offsets; correlation: the row's motion rolled by a random offset) "
        "or reference (seams: the share of frames within ±5 frames of a window seam).",
        "",
        "| method | listeners' gaze within 15° of the speaker | speaker/listener arm energy (pooled) "
        "| per interlocutor P1 / P2 / P3 | BeatAlign (chance) | speech–arm correlation, best lag 0–15 (chance) "
        "| seam energy share (frame share) |",
        "|---|---|---|---|---|---|---|",
    ]
    for n, r in rows.items():
        per = " / ".join(_f(x) for x in r.get("ratio_per", [])) or "—"
        beat = f"{_f(r.get('beat_align'))} ({_f(r.get('beat_align_chance'))})" if "beat_align" in r else "—"
        corr = (
            f"{_f(r.get('speech_corr'))} ({_f(r.get('speech_corr_chance'))}), lag {r.get('speech_corr_lag', 0):.1f}"
            if "speech_corr" in r
            else "—"
        )
        seam = f"{_f(r.get('seam_share'))} ({_f(r.get('seam_frames'))})"
        L.append(
            f"| {n} | {_f(r.get('gaze_at_speaker'))} | {_f(r.get('energy_ratio'))} | {per} | {beat} | {corr} | {seam} |"
        )
    return L


def _arms_table(rows: dict) -> list[str]:
    L = [
        "",
        "Speaking arms (s2m.eval.arms), per interlocutor P1 / P2 / P3, over the frames where that one speaks: median "
        "speed² (deg/frame)², pose std (deg), and the best-lag (0–15 frames) correlation of arm acceleration with "
        "their own speech energy.",
        "",
        "| method | median speed² | pose std | acceleration–energy correlation |",
        "|---|---|---|---|",
    ]
    for n, r in rows.items():
        cells = [" / ".join(_f(x) for x in r.get(f"arms_{k}_per", [])) or "—" for k in ("speed2", "pose_std", "corr")]
        L.append(f"| {n} | " + " | ".join(cells) + " |")
    return L


def _speech_change_table(results: dict) -> list[str]:
    ch = [(n, r) for n, r in results.items() if "change_silence" in r]
    if not ch:
        return []
    L = [
        "",
        "Does the motion follow the speech? Mean absolute change (deg) when the speech is replaced by silence "
        "or time-reversed, marking unchanged:",
        "",
        "| method | silence: speakers' arms | listeners' arms | listeners' gaze + head | speaker/listener | "
        "reversed: speakers' arms | listeners' arms | listeners' gaze + head | speaker/listener |",
        "|---" * 9 + "|",
    ]
    keys = ("speaker_arms_deg", "listener_arms_deg", "listener_gaze_head_deg", "arm_ratio")
    for n, r in ch:
        cells = [_f(r[k][c]) for k in ("change_silence", "change_reversed") for c in keys]
        L.append(f"| {n} | " + " | ".join(cells) + " |")
    return L


def tables(results: dict, first: str) -> list[str]:
    rows = {"ground truth": _gt(results[first]), **results}
    return _error_table(rows) + _behaviour_table(rows) + _arms_table(rows) + _speech_change_table(results)


def _arm_goals(r: dict, g: dict, goal) -> None:
    for key, what in (("speed2", "median speed²"), ("pose_std", "pose std")):
        m, t = r.get(f"arms_{key}_per", []), g.get(f"arms_{key}_per", [])
        pairs = [(a, b) for a, b in zip(m, t, strict=True) if not (math.isnan(a) or math.isnan(b)) and b > 0]
        goal(
            f"speaking arms' {what} ≥ 0.5× the ground truth's, each interlocutor",
            bool(pairs) and all(a >= 0.5 * b for a, b in pairs),
            ", ".join(f"P{i + 1} {a / b:.2f}×" for i, (a, b) in enumerate(pairs)),
        )
    m, t = r.get("arms_corr_per", []), g.get("arms_corr_per", [])
    if m:
        pairs = [(a, b) for a, b in zip(m, t, strict=True) if not (math.isnan(a) or math.isnan(b))]
        goal(
            "speech–arm acceleration correlation ≥ half the ground truth's, each interlocutor",
            bool(pairs) and all(a >= 0.5 * b for a, b in pairs),
            ", ".join(f"P{i + 1} {a:.3f} vs {b:.3f}" for i, (a, b) in enumerate(pairs)),
        )
    per, per_gt = r.get("ratio_per", []), g.get("ratio_per", [])
    dev = [abs(a / b - 1) for a, b in zip(per, per_gt, strict=True) if b and not math.isnan(a)]
    goal(
        "speaker/listener arm energy within 25 % of the ground truth's, each interlocutor",
        bool(dev) and max(dev) <= 0.25,
        ", ".join(f"P{i + 1} {a:.2f} vs {b:.2f}" for i, (a, b) in enumerate(zip(per, per_gt, strict=True))),
    )


def _timing_goals(r: dict, g: dict, goal) -> None:
    if "beat_align" in r:
        goal(
            "BeatAlign ≥ 0.5 and ≥ 2× its chance",
            r["beat_align"] >= 0.5 and r["beat_align"] >= 2 * r["beat_align_chance"],
            f"{r['beat_align']:.3f} (chance {r['beat_align_chance']:.3f}; ground truth {g['beat_align']:.3f})",
        )
        goal(
            "speech–arm correlation ≥ half the ground truth's",
            r["speech_corr"] >= 0.5 * g["speech_corr"],
            f"{r['speech_corr']:.3f} vs ground truth {g['speech_corr']:.3f} (chance {r['speech_corr_chance']:.3f})",
        )
    goal(
        "seam energy share ≤ 1.5× the share of seam frames",
        bool(r["seam_share"] <= 1.5 * r["seam_frames"]),
        f"{r['seam_share']:.3f} vs {r['seam_frames']:.3f} of the frames (ground truth {g['seam_share']:.3f})",
    )


def _baseline_goals(r: dict, g: dict, results: dict, goal) -> None:
    rnd = results.get("baseline: random clip, same marking", {})
    mean = results.get("baseline: mean pose", {})
    if mean:
        goal("L2 below the mean-pose baseline", r["l2"] < mean["l2"], f"{r['l2']:.4f} vs {mean['l2']:.4f}")
    if rnd:
        goal(
            "Fréchet distances ≤ 2× the random-real-clip baseline",
            r["fd_pose"] <= 2 * rnd["fd_pose"] and r["fd_vel"] <= 2 * rnd["fd_vel"],
            f"poses {r['fd_pose'] / rnd['fd_pose']:.2f}×, velocities {r['fd_vel'] / rnd['fd_vel']:.2f}×",
        )
    goal(
        "listeners' gaze at the speaker within 10 points of the ground truth",
        abs(r["gaze_at_speaker"] - g["gaze_at_speaker"]) <= 0.10,
        f"{r['gaze_at_speaker']:.3f} vs {g['gaze_at_speaker']:.3f}",
    )
    if "change_silence" in r:
        s, v = r["change_silence"]["arm_ratio"], r["change_reversed"]["arm_ratio"]
        goal(
            "changing the speech changes the speaker's arms clearly (≥ 1.5×) more than the listeners'",
            s >= 1.5 and v >= 1.5,
            f"silence {s:.2f}×, reversed {v:.2f}×",
        )
    jin = next((v for k, v in results.items() if "Jin" in k), None)
    if jin is not None:
        goal(
            "better than the Jin 2019 baseline on L2 and both Fréchet distances",
            r["l2"] < jin["l2"] and r["fd_pose"] < jin["fd_pose"] and r["fd_vel"] < jin["fd_vel"],
            f"L2 {r['l2']:.4f} vs {jin['l2']:.4f}, poses {r['fd_pose']:.0f} vs {jin['fd_pose']:.0f}, "
            f"velocities {r['fd_vel']:.2f} vs {jin['fd_vel']:.2f}",
        )


def goals(results: dict, first: str) -> list[str]:
    """The product's goals for the motion, each met or not, with the numbers."""
    r, g = results[first], _gt(results[first])
    out = []

    def goal(text, ok, detail):
        out.append(f"| {text} | {'**met**' if ok else 'not met'} | {detail} |")

    _arm_goals(r, g, goal)
    _timing_goals(r, g, goal)
    _baseline_goals(r, g, results, goal)
    return ["| goal | | numbers |", "|---|---|---|"] + out


def write(
    out: Path,
    results: dict,
    sources: dict,
    blocks,
    stats: dict,
    first: str,
    seconds: float,
    runs: dict | None = None,
    split: str = "test",
) -> dict:
    out.mkdir(parents=True, exist_ok=True)
    lo, hi = np.asarray(stats["motion_min"], np.float32), np.asarray(stats["motion_max"], np.float32)
    png = plot_speaker(out, results, blocks, lo, hi)
    curves = plot_runs(out, runs or {})
    clean = {k: {m: v for m, v in r.items() if not m.startswith("_")} for k, r in results.items()}
    frames = int(sum(b.speech.shape[0] for b in blocks))
    src = {k: {kk: vv for kk, vv in v.items() if kk != "meta"} for k, v in sources.items()}
    summary = {
        "first": first,
        "sources": src,
        "test_frames": frames,
        "sessions": len(blocks),
        "methods": clean,
        "ground_truth": _gt(clean[first]),
        "tolerance": TOLERANCE,
        "seconds": seconds,
    }
    (out / "metrics.json").write_text(jsonfile.dumps(summary, indent=1))
    lines = [
        f"# Evaluation on the held-out synthetic {'test' if split == 'test' else 'validation'} split",
        "",
        f"Written by `python -m s2m.eval.evaluate --split {split}`. "
        + (
            f"Test: the last 10 % of each of {len(blocks)} sessions, {frames} frames "
            f"({frames / contracts.FPS / 60:.1f} min), never used for training or checkpoint selection, generated as "
            if split == "test"
            else f"Validation: the 10 % before the test block of each of {len(blocks)} sessions, {frames} frames "
            f"({frames / contracts.FPS / 60:.1f} min), never used for training (it selects checkpoints), generated as "
        )
        + "the app does (windows 120 / hop 90, each model's join — exported models as their metadata says, checkpoints "
        "the paper's Algorithm 1 — then Savitzky–Golay). Models: "
        + "; ".join(f"**{k}** ({v.get('model') or v.get('checkpoint')})" for k, v in src.items())
        + ". In `metrics.json` a number that is not defined for a row (a correlation of the mean-pose baseline, "
        "which does not move) is `null`.",
        "",
        *goals(results, first),
        "",
        *tables(results, first),
        "",
    ]
    for f in (png, curves):
        if f:
            lines.append(f"![{f}]({f})")
    (out / "README.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines[4:]))
    return summary


def check(ours: dict, stored: dict) -> int:
    """Exit status 0 when every stored number is reproduced within TOLERANCE."""
    row = stored.get("test", stored)
    if not row:
        print("check: the model's metadata holds no metrics to compare with")
        return 1
    bad = []
    for k in CHECKED:
        if k in row and k in ours:
            a, b = float(ours[k]), float(row[k])
            if abs(a - b) > TOLERANCE["abs"] + TOLERANCE["rel"] * abs(b):
                bad.append(f"{k}: {a:.6g} here vs {b:.6g} in the metadata")
    n = sum(1 for k in CHECKED if k in row and k in ours)
    if bad:
        print(
            "check FAILED (tolerance {rel:.0%} relative + {abs:g} absolute):\n  ".format(**TOLERANCE) + "\n  ".join(bad)
        )
        return 1
    tol = f"{TOLERANCE['rel']:.0%} (+{TOLERANCE['abs']:g})"
    print(f"check passed: {n} metrics reproduce the model's metadata within {tol}")
    return 0
