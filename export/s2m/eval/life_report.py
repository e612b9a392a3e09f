"""How the face and idle life (s2m.shared.life, the app's twin) measure against their goals, on the sample conversation
and on real recorded speech (assets/realspeech/).

    python -m s2m.eval.life_report [--out docs/results/face]

For each conversation: the app's pipeline (s2m.shared.generate with the bundled model, then s2m.shared.life from the
mix's
features, its marking and the generated gaze), and per interlocutor
- the correlation of their mouth opening with their own speech envelope (RMS per 30 fps frame) over the frames they
  are marked speaking, at the best lag of 0–3 frames. The sample has a track per person; in the real recordings a
  person's own envelope is the mix's over their marked frames (turns joined from separate clips do not overlap; in
  the AMI meetings, overlapped speech makes this an approximation);
- the share of their listening frames with the mouth open (opening > 0.1);
- blinks a minute while speaking and while listening (a blink: the lid weight rising above 0.5), and the longest.
Goals: correlation ≥ 0.6, listeners open < 5 %, blink rates
in the cited human ranges, no blink over 400 ms. Writes <out>/README.md and metrics.json.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from s2m import jsonfile
from s2m.shared import audio, contracts, features, labels, level, life, marking

OPEN = 0.1
FPS = contracts.FPS


def envelope(x: np.ndarray, frames: int) -> np.ndarray:
    """RMS of x in each 30 fps frame (16 kHz samples)."""
    hop = features.SR / FPS
    out = np.zeros(frames)
    for k in range(frames):
        seg = x[int(k * hop) : int((k + 1) * hop)]
        out[k] = float(np.sqrt(np.mean(seg.astype(np.float64) ** 2))) if seg.size else 0.0
    return out


def best_lag_corr(mouth: np.ndarray, env: np.ndarray, mask: np.ndarray) -> float | None:
    best = None
    for lag in range(4):
        a, b, m = mouth[lag:], env[: len(env) - lag], mask[: len(mask) - lag]
        if m.sum() < 10 or a[m].std() == 0 or b[m].std() == 0:
            continue
        r = float(np.corrcoef(a[m], b[m])[0, 1])
        best = r if best is None else max(best, r)
    return best


def blinks(w: np.ndarray, mask: np.ndarray) -> tuple[int, float, int]:
    """Blink starts within the masked frames, the masked minutes, and the longest closure (frames above 0.5)."""
    closed = w > 0.5
    starts = closed & ~np.concatenate([[False], closed[:-1]])
    longest, run = 0, 0
    for c in closed:
        run = run + 1 if c else 0
        longest = max(longest, run)
    return int((starts & mask).sum()), float(mask.sum() / FPS / 60), longest


def measure(own: list[np.ndarray], mix: np.ndarray, mark: np.ndarray, motion: np.ndarray) -> dict:
    feats = features.extract(level.normalize(mix)[0])  # as the app: the mix at the corpus's level
    f = min(len(feats), len(mark), len(motion))
    lv = life.from_features(feats[:f], mark[:f], motion[:f])
    rows = []
    for p in range(3):
        env = envelope(own[p], f)
        spk = mark[:f, p] > 0.5
        mouth, lid = lv["face"][:, p, 0], lv["face"][:, p, 6]
        bs, ms, ls = blinks(lid, spk)
        bl, ml, ll = blinks(lid, ~spk)
        rows.append(
            {
                "speaking_s": round(float(spk.sum() / FPS), 1),
                "corr": best_lag_corr(mouth, env, spk),
                "listening_open": float((mouth[~spk] > OPEN).mean()) if (~spk).any() else None,
                "blinks_speaking": [bs, ms],
                "blinks_listening": [bl, ml],
                "longest_blink_ms": max(ls, ll) / FPS * 1000,
            }
        )
    return {"rows": rows}


def sample(repo: Path) -> tuple[list[np.ndarray], np.ndarray, np.ndarray]:
    tracks = [audio.load(repo / "public" / "samples" / f"P{i}.ogg") for i in (1, 2, 3)]
    mix = audio.mix_tracks(tracks)
    mark = marking.rasterize(
        labels.read_labels(repo / "public" / "samples" / "conversation.txt"), features.frame_count(mix.size)
    )
    return tracks, mix, mark


def own_from_mix(mix: np.ndarray, mark: np.ndarray) -> list[np.ndarray]:
    """Each person's speech as the mix over their marked frames (silence elsewhere)."""
    idx = (np.arange(mix.size) / (features.SR / FPS)).astype(int).clip(0, len(mark) - 1)
    return [mix * (mark[idx, p] > 0.5) for p in range(3)]


def conversations(repo: Path) -> dict[str, tuple[list[np.ndarray], np.ndarray, np.ndarray]]:
    from s2m.eval import realspeech

    clips = repo / "assets" / "realspeech"
    specs = json.loads((clips / "conversations.json").read_text())["conversations"]
    out = {"sample (per-person tracks)": sample(repo)}
    for name, spec in specs.items():
        mix, mark = realspeech.assemble(spec, clips)
        out[name] = (own_from_mix(mix, mark), mix, mark)
    return out


def pooled(results: dict) -> dict:
    rows = [r for res in results.values() for r in res["rows"]]
    rate = lambda k: sum(r[k][0] for r in rows) / max(1e-9, sum(r[k][1] for r in rows))  # noqa: E731
    return {
        "corr_min": min(r["corr"] for r in rows if r["corr"] is not None),
        "listening_open_max": max(r["listening_open"] for r in rows if r["listening_open"] is not None),
        "blinks_per_min_speaking": rate("blinks_speaking"),
        "blinks_per_min_listening": rate("blinks_listening"),
        "longest_blink_ms": max(r["longest_blink_ms"] for r in rows),
    }


def verdicts(p: dict) -> list[tuple[str, str, bool]]:
    h = contracts.load("life")["blink"]["humanRanges"]
    s, li = h["speaking"], h["listening"]
    return [
        (
            "mouth–own-envelope correlation, every speaker",
            f"min {p['corr_min']:.2f} (goal ≥ 0.6)",
            p["corr_min"] >= 0.6,
        ),
        (
            "listeners' mouths open",
            f"max {100 * p['listening_open_max']:.1f} % (goal < 5 %)",
            p["listening_open_max"] < 0.05,
        ),
        (
            "blinks a minute while speaking",
            f"{p['blinks_per_min_speaking']:.1f} (cited range {s[0]}–{s[1]})",
            s[0] <= p["blinks_per_min_speaking"] <= s[1],
        ),
        (
            "blinks a minute while listening",
            f"{p['blinks_per_min_listening']:.1f} (cited range {li[0]}–{li[1]})",
            li[0] <= p["blinks_per_min_listening"] <= li[1],
        ),
        (
            "longest blink",
            f"{p['longest_blink_ms']:.0f} ms (goal ≤ {h['maxBlinkMs']})",
            p["longest_blink_ms"] <= h["maxBlinkMs"],
        ),
    ]


def report(out: Path, results: dict, model: str) -> list[tuple[str, str, bool]]:
    p = pooled(results)
    v = verdicts(p)
    cell = lambda x, f="{:.2f}": "–" if x is None else f.format(x)  # noqa: E731
    lines = [
        "# Face and idle life: mouths, blinks",
        "",
        f"Written by `python -m s2m.eval.life_report` (model {model}; the app's pipeline and its twin "
        f"s2m.shared.life). Per "
        "interlocutor P1 / P2 / P3: seconds marked speaking; correlation of the mouth opening with their own speech "
        "envelope over their speaking frames (best lag 0–3 frames; in the real recordings the own envelope is the "
        "mix's over their marked frames); share of listening frames with the mouth open (> 0.1); blinks a minute "
        "speaking / listening; the longest blink.",
        "",
        "| conversation | speaking s | mouth–envelope r | listening open | blinks/min speaking | blinks/min listening "
        "| longest blink ms |",
        "|---|---|---|---|---|---|---|",
    ]
    per = lambda b: "–" if b[1] == 0 else f"{b[0] / b[1]:.0f}"  # noqa: E731
    for name, res in results.items():
        r = res["rows"]
        lines.append(
            f"| {name} | {' / '.join(str(x['speaking_s']) for x in r)} | {' / '.join(cell(x['corr']) for x in r)} | "
            f"{' / '.join(cell(x['listening_open'], '{:.1%}') for x in r)} | "
            f"{' / '.join(per(x['blinks_speaking']) for x in r)} | "
            f"{' / '.join(per(x['blinks_listening']) for x in r)} | "
            f"{' / '.join(str(round(x['longest_blink_ms'])) for x in r)} |"
        )
    lines += ["", "Goals, pooled over every conversation and interlocutor:", ""]
    lines += [f"- {'met' if ok else '**not met**'}: {what}: {val}" for what, val, ok in v]
    lines += [
        "",
        "Blink rates per conversation are noisy (30–50 s each, a handful of blinks); the pooled rates are the ones "
        "compared with the literature (contracts/life.json cites it).",
        "",
    ]
    out.mkdir(parents=True, exist_ok=True)
    (out / "README.md").write_text("\n".join(lines))
    (out / "metrics.json").write_text(jsonfile.dumps({"model": model, "conversations": results, "pooled": p}, indent=1))
    return v


def main(argv=None) -> int:
    from s2m.shared.generate import generate

    repo = Path.cwd()
    ap = argparse.ArgumentParser(prog="python -m s2m.eval.life_report", description=__doc__)
    ap.add_argument("--out", type=Path, default=repo / "docs" / "results" / "face")
    ap.add_argument("--model", help="model path without .onnx (default: the app's bundled default)")
    a = ap.parse_args(argv)
    stem = a.model or str(
        repo / "public" / "models" / json.loads((repo / "public/models/manifest.json").read_text())["default"]
    )
    results = {}
    for name, (own, mix, mark) in conversations(repo).items():
        motion = generate(mix, mark, Path(stem))
        results[name] = measure(own, mix, mark, motion)
        print(name, json.dumps(results[name]["rows"]))
    for what, val, ok in report(a.out, results, Path(stem).name):
        print(f"{'met' if ok else 'NOT MET'}: {what}: {val}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
