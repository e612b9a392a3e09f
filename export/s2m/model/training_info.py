"""The `training` block of an exported model's metadata: what data it was fitted to, how long, on what machine (from
the checkpoint and its corpus's stats.json)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

from s2m.shared import contracts


def describe_machine(m: dict | None) -> str:
    """A checkpoint's machine record (s2m.train.paper.Run.describe_machine) in words, e.g. '16 CPU cores, 1 × NVIDIA
    H100'."""
    if not m:
        return "unstated (the checkpoint predates machine records; give --machine)"
    parts = [f"{m.get('cpus')} CPU cores ({m.get('threads')} torch threads per process)"]
    if m.get("gpu"):
        parts.append(f"{m.get('processes', 1)} × {m['gpu']}")
    elif m.get("processes", 1) > 1:
        parts.append(f"{m['processes']} processes")
    return ", ".join(parts)


def corpus_summary(ck: dict, data: Path) -> dict:
    """The corpus the checkpoint was trained on: its data summary, completed from <data>/stats.json when that is
    the same corpus (same normalisation statistics)."""
    summ = dict(ck.get("data_summary", {}))
    st_path = Path(data) / "stats.json"
    if st_path.exists():
        st = json.loads(st_path.read_text())
        same = st.get("motion_min") == ck["data"]["motion_min"] and st.get("feature_mean") == ck["data"]["feature_mean"]
        if same:  # checkpoints from before the summary recorded these fields
            st = {**st, "sessions": len(st.get("sessions", []))}
            for k in ("digest", "source", "counts", "sessions", "imported_sessions", "recipes"):
                if summ.get(k) is None:
                    summ[k] = st.get(k)
    return summ


def _speech(summ: dict) -> str:
    r = summ.get("recipes") or {"espeak": summ.get("sessions")}
    dry = "dry eSpeak NG speech"
    varied = (
        "speech from eSpeak NG, Flite, Festival and Piper voices with each speaker's own pitch, tempo and level, "
        "in rooms, noise and telephone lines"
    )
    if r.get("varied") and r.get("espeak"):
        return f"{r['espeak']} sessions of {dry}, {r['varied']} of {varied}"
    return varied if r.get("varied") else dry


def describe_corpus(summ: dict) -> str:
    counts = summ.get("counts") or {}
    total = sum(v.get("frames", 0) for v in counts.values()) / contracts.FPS / 60
    train = counts.get("train", {}).get("frames", 0) / contracts.FPS / 60
    n, imported = summ.get("sessions"), summ.get("imported_sessions")
    if imported:
        kind = f"{imported} imported recordings and {n - imported} synthetic sessions" if n else "imported recordings"
    elif imported == 0:
        kind = f"the project's synthetic three-party corpus, {n} sessions (python -m s2m.data.synth: {_speech(summ)}"
        kind += "; rule-based behavior model)"
    else:
        kind = f"a corpus of {n} sessions" if n else "a corpus of unrecorded size"
    digest = summ.get("digest")
    return f"{kind}; {total:.0f} min in all, trained on the {train:.0f}-min training split" + (
        f" (corpus digest {digest[:12]})" if digest else ""
    )


def training_info(ck: dict, checkpoint: Path, data: Path, description: str | None, machine: str | None) -> dict:
    """The metadata's `training` block: what data, how long, on what machine, from the checkpoint and its corpus."""
    summ = corpus_summary(ck, data)
    # the run's wall time up to this checkpoint (a best.pt may be an early step of a longer run)
    wall = wall_at(Path(checkpoint).parent / "metrics.csv", ck["step"])
    tcfg = ck["config"].get("train", {})
    windows = (summ.get("counts") or {}).get("train", {}).get("windows", 0)
    return {
        "data": description or _describe_data(ck["config"], summ),
        "samples": summ,
        "steps": ck["step"],
        "epochs": round(ck["step"] / max(1, -(-windows // tcfg.get("batch", 128))), 2) if windows else None,
        "wallMinutes": None if wall is None else round(wall / 60, 1),
        "config": tcfg,
        "machine": machine or describe_machine(ck.get("machine")),
        "selected": ck.get("val"),
    }


def _describe_data(config: dict, summ: dict) -> str:
    """What a checkpoint was fitted to: its corpus, or for s2m.train.distill the teacher's motion on it (with
    `--body corpus` only the arms the teacher's)."""
    corpus = describe_corpus(summ)
    d = config.get("distill")
    if not d:
        return corpus
    teacher = Path(d["teacher"]).stem
    if d.get("body") == "corpus":
        return (
            f"{corpus}: gaze, head and torso fitted to it, the arms distilled from {teacher} "
            "(python -m s2m.train.distill --body corpus)"
        )
    return f"the motion of {teacher} (distilled from it, python -m s2m.train.distill) on {corpus}"


def wall_at(log: Path, step: int) -> float | None:
    """A run's wall time (s) up to `step`: the last `wall_s` logged at or before it in metrics.csv; None without a
    log, its column or such a row."""
    if not Path(log).exists():
        return None
    with open(log, newline="") as fh:
        done = [float(r["wall_s"]) for r in csv.DictReader(fh) if r.get("wall_s") and int(float(r["step"])) <= step]
    return done[-1] if done else None
