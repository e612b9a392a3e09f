"""Real recorded speech in the loop: three-party test conversations assembled from real recordings, and the
speaking-arm measures of any model on them (no ground truth needed).

    python -m s2m.eval.realspeech [--model public/models/<name> ...] [--out docs/results/real-speech]

The clips are in assets/realspeech/ (their sources, licences and attributions in its SOURCES.md; never used for
training). `conversations.json` there says which clips make each conversation and who speaks them: the clips are
decoded and resampled with s2m.shared.audio (several are not at 16 kHz), joined in turn order with 0.3 s gaps, and the
marking is the clips' own extents (marked by construction, then checked by ear). For each conversation and model:
the app's pipeline (s2m.shared.generate), then per interlocutor s2m.eval.arms' speaking-arm measures (speech energy:
the mix's),
the speaker/listener arm-energy ratio and the listeners' gaze at the speaker; compared with the synthetic corpus's
ground truth on its test split. Writes <out>/README.md, metrics.json and one plot per conversation (the arms of the
longest-speaking interlocutor against their speech energy).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from s2m import jsonfile
from s2m.data.behavior import energy_db
from s2m.eval import arms, metrics
from s2m.shared import features
from s2m.shared.audio import AudioError
from s2m.shared.audio import load as load_audio
from s2m.shared.marking import rasterize

GAP_S = 0.3  # silence between turns
FS = features.SR


def assemble(spec: dict, clips: Path) -> tuple[np.ndarray, np.ndarray]:
    """One conversation of conversations.json → (mono 16 kHz audio, marking [frames, 3])."""
    if "recording" in spec:
        return _recording(spec, clips)
    parts, segs, t = [np.zeros(int(GAP_S * FS), np.float32)], [], GAP_S
    for turn in spec["turns"]:
        x = load_audio(clips / turn["clip"])
        a, b = turn.get("from", 0.0), turn.get("to")
        x = x[int(a * FS) : None if b is None else int(b * FS)]
        x = x / max(1e-6, float(np.sqrt((x**2).mean()))) * 0.05  # the same loudness for every voice (−26 dBFS)
        parts += [x.astype(np.float32), np.zeros(int(GAP_S * FS), np.float32)]
        segs.append((t, t + x.size / FS, int(turn["who"])))
        t += x.size / FS + GAP_S
    audio = np.concatenate(parts)
    return audio, rasterize(segs, features.frame_count(audio.size))


def _recording(spec: dict, clips: Path) -> tuple[np.ndarray, np.ndarray]:
    """A real multi-party recording marked by its RTTM: each frame goes to the latest-started turn that covers it
    (the app's Resolve overlaps); speakers without a seat stay unmarked."""
    audio = load_audio(clips / spec["recording"])
    frames = features.frame_count(audio.size)
    owner = np.full(frames, -1)
    turns = []
    for line in (clips / spec["rttm"]).read_text().splitlines():
        f = line.split()
        if len(f) >= 8 and f[0] == "SPEAKER" and f[7] in spec["seats"]:
            turns.append((float(f[3]), float(f[3]) + float(f[4]), spec["seats"][f[7]]))
    for a, b, who in sorted(turns):
        owner[int(round(a * 30)) : int(round(b * 30))] = who
    marking = np.zeros((frames, 3), np.float32)
    marking[owner >= 0, owner[owner >= 0]] = 1.0
    return audio, marking


def label_lines(marking: np.ndarray) -> str:
    """Audacity label lines (P1–P3) of a marking's runs."""
    out = []
    for p in range(3):
        m = np.concatenate([[0], marking[:, p] > 0.5, [0]]).astype(int)
        for a, b in zip(np.flatnonzero(np.diff(m) == 1), np.flatnonzero(np.diff(m) == -1), strict=True):
            out.append((a / 30, b / 30, p))
    return "".join(f"{a:.3f}\t{b:.3f}\tP{p + 1}\n" for a, b, p in sorted(out))


def measure(motion: np.ndarray, marking: np.ndarray, audio: np.ndarray) -> dict:
    """Speaking-arm measures (s2m.eval.arms, the mix's energy for every speaker), ratios and gaze for one motion."""
    e = energy_db(audio, motion.shape[0])
    energy = np.repeat(e[:, None], 3, axis=1)
    rows = arms.speaking_arms(motion, marking, energy)
    return {
        "speed2": [r["speed2"] for r in rows],
        "pose_std": [r["pose_std"] for r in rows],
        "corr": [r["corr"] for r in rows],
        "speaking_frames": [r["frames"] for r in rows],
        "ratio_per": metrics.per_interlocutor_ratio(motion, marking),
        "gaze_at_speaker": metrics.gaze_at_speaker_rate(motion, marking),
    }


def plot(path: Path, motion: np.ndarray, marking: np.ndarray, audio: np.ndarray, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    p = int(np.argmax(marking.sum(0)))
    e = energy_db(audio, motion.shape[0])
    acc = metrics.arm_acceleration(motion, p)
    t = np.arange(motion.shape[0]) / 30.0
    fig, ax = plt.subplots(2, 1, figsize=(11, 4.2), sharex=True)
    ax[0].plot(t, e, lw=0.6, color="0.3")
    ax[0].fill_between(t, e.min(), e.max(), where=marking[:, p] > 0.5, color="C1", alpha=0.15, lw=0)
    ax[0].set_ylabel("speech dB")
    ax[1].plot(t, acc, lw=0.7, color="C0")
    ax[1].fill_between(t, 0, acc.max() + 1e-6, where=marking[:, p] > 0.5, color="C1", alpha=0.15, lw=0)
    ax[1].set_ylabel(f"P{p + 1} arm accel.")
    ax[1].set_xlabel(f"s (shaded: P{p + 1} speaks)")
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _cell(v, f="{:.2f}"):
    return "—" if v is None or (isinstance(v, float) and np.isnan(v)) else f.format(v)


def report(out: Path, results: dict, truth: dict | None, specs: dict) -> None:
    lines = [
        "# Real recorded speech: speaking-arm measures without ground truth",
        "",
        "Written by `python -m s2m.eval.realspeech`. Conversations assembled from real recordings (assets/realspeech/, "
        "never used for training), generated with the app's pipeline (each recording first scaled to the corpus's "
        "speech level, contracts/speech-level.json: the AMI excerpts are 23 dB quieter). Per interlocutor P1 / P2 / P3 "
        "over the frames where that one speaks: median speed² (deg/frame)², pose std (deg), best-lag "
        "acceleration–energy correlation; speaker/listener arm energy; listeners' gaze within 15° of the speaker.",
        "",
    ]
    if truth:
        lines += [
            "Reference: the synthetic corpus's ground truth on its test split (s2m.eval.evaluate): median speed² "
            + " / ".join(_cell(x) for x in truth["speed2"])
            + ", pose std "
            + " / ".join(_cell(x) for x in truth["pose_std"])
            + ", correlation "
            + " / ".join(_cell(x, "{:.3f}") for x in truth.get("corr", []))
            + ".",
            "",
        ]
    lines += [
        "| conversation | model | median speed² | pose std | correlation | speaker/listener | gaze at speaker |",
        "|---|---|---|---|---|---|---|",
    ]
    for conv, per_model in results.items():
        for name, r in per_model.items():
            lines.append(
                f"| {conv} | {name} | "
                + " | ".join(
                    " / ".join(_cell(x, fmt) for x in r[k])
                    for k, fmt in (
                        ("speed2", "{:.2f}"),
                        ("pose_std", "{:.2f}"),
                        ("corr", "{:.3f}"),
                        ("ratio_per", "{:.1f}"),
                    )
                )
                + f" | {r['gaze_at_speaker']:.3f} |"
            )
    lines += ["", "Conversations:", ""]
    for conv, spec in specs.items():
        lines.append(f"- **{conv}**: {spec.get('description', '')}")
        lines.append(f"  ![{conv}]({conv}.png)")
    (out / "README.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def main(argv=None) -> int:
    from s2m.shared.generate import generate

    repo = Path.cwd()
    ap = argparse.ArgumentParser(
        prog="python -m s2m.eval.realspeech", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--model", action="append", default=[], metavar="[LABEL=]STEM", help="model path without .onnx")
    ap.add_argument("--clips", type=Path, default=repo / "assets" / "realspeech")
    ap.add_argument("--truth", type=Path, default=repo / "docs" / "results" / "metrics.json")
    ap.add_argument("--out", type=Path, default=repo / "docs" / "results" / "real-speech")
    ap.add_argument("--wav", type=Path, help="also write each assembled conversation (WAV + labels) to this folder")
    ap.add_argument("--take", type=int, default=0, help="the take (noise seed) of models with a noise input")
    a = ap.parse_args(argv)
    conv_file = a.clips / "conversations.json"
    if not conv_file.exists():
        print(f"error: {conv_file} is missing; --clips must name the folder with the clips", file=sys.stderr)
        return 2
    specs = json.loads(conv_file.read_text())["conversations"]
    models = a.model or [
        str(repo / "public" / "models" / json.loads((repo / "public/models/manifest.json").read_text())["default"])
    ]
    a.out.mkdir(parents=True, exist_ok=True)
    results: dict = {}
    for conv, spec in specs.items():
        try:
            audio, marking = assemble(spec, a.clips)
        except AudioError as e:
            print(f"error: {conv}: {e}", file=sys.stderr)
            return 2
        if a.wav:
            import soundfile as sf

            a.wav.mkdir(parents=True, exist_ok=True)
            sf.write(a.wav / f"{conv}.wav", audio, FS)
            (a.wav / f"{conv}.txt").write_text(label_lines(marking))
        results[conv] = {}
        for spec_m in models:
            label, stem = spec_m.split("=", 1) if "=" in spec_m else (Path(spec_m).name, spec_m)
            motion = generate(audio, marking, Path(stem), a.take)
            results[conv][label] = measure(motion, marking, audio)
            if label == (models[0].split("=", 1)[0] if "=" in models[0] else Path(models[0]).name):
                plot(a.out / f"{conv}.png", motion, marking, audio, f"{conv}: {label} on real speech")
    truth = None
    if a.truth.exists():
        ev = json.loads(a.truth.read_text())
        g = ev.get("ground_truth", {})
        if "arms_speed2_per" in g:
            truth = {
                "speed2": g["arms_speed2_per"],
                "pose_std": g["arms_pose_std_per"],
                "corr": g.get("arms_corr_per", []),
            }
    (a.out / "metrics.json").write_text(jsonfile.dumps({"conversations": results, "synthetic_truth": truth}, indent=1))
    report(a.out, results, truth, specs)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
