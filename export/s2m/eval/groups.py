"""The group generator per group size, on the test part of every session (the last 15 %, never trained on), beside
the corpus's own ground truth on the same frames.

    python -m s2m.eval.groups --checkpoint runs/group-gan/ckpt.pt --sessions data/sessions-groups --out DIR

Rows per size n, each the median over the people of that size's test blocks (model | ground truth):
* speakers ÷ listeners: a person's median arm speed² in their own turns ÷ while nobody marks them;
* speaking speed²: the median arm speed² in own turns, model ÷ ground truth;
* overlap ÷ alone: a person's median arm speed² in their turns while another turn overlaps ÷ in their turns alone;
* gaze at the speaker: share of (listener, frame) pairs with one turn-holder where the listener looks at them
  (s2m.shared.geometry, the stage's definition);
* backchannel ÷ turn: arm speed² during a person's backchannels (outside their turns) ÷ in their turns.
Chance: the same measures of the ground truth half a block later under the same marking (right poses, wrong times).
Writes DIR/groups.json (null: not measurable, e.g. no overlap in that size's test blocks) and prints the table.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch

from s2m import jsonfile
from s2m.data.group_windows import Block, Stats, load_blocks
from s2m.eval.metrics import arm_speed2
from s2m.model.group_gan import load_checkpoint
from s2m.shared import contracts, geometry

T, CH = contracts.WINDOW, contracts.CHANNELS


def generate(G, stats: Stats, b: Block, hop: int = 60) -> np.ndarray:
    """The block's motion (degrees) [F, 44·n]: windows every `hop` frames, overlap-added with triangular weights."""
    F_, n = b.features.shape[0], b.n
    starts = list(range(0, F_ - T + 1, hop))
    if starts[-1] != F_ - T:
        starts.append(F_ - T)
    sp = ((b.features - stats.fmean) / stats.fstd).astype(np.float32)
    yaw = torch.tensor(geometry.seat_yaw_table(n), dtype=torch.float32)
    w = np.minimum(np.arange(1, T + 1), np.arange(T, 0, -1)).astype(np.float64)[:, None]
    acc, wsum = np.zeros((F_, n * CH)), np.zeros((F_, 1))
    with torch.no_grad():
        for k in starts:
            y = G(torch.from_numpy(sp[None, k : k + T]), torch.from_numpy(b.marking[None, k : k + T]), yaw)[0].numpy()
            acc[k : k + T] += w * y
            wsum[k : k + T] += w
    return stats.denorm_motion((acc / wsum).astype(np.float32), n)


def _median(x) -> float | None:
    x = np.asarray(x, np.float64)
    return float(np.median(x)) if x.size else None


def _ratio(a, b) -> float | None:
    return None if a is None or b is None or b <= 0 else a / b


def measures(motion: np.ndarray, b: Block) -> dict:
    """The rows above for one block, per person (lists) and for gaze pooled."""
    turns, marked = b.turns[1:] > 0.5, b.marking[1:] > 0.5
    over = turns.sum(1) >= 2
    rows = {"spk_lst": [], "speak": [], "over_alone": [], "back_turn": []}
    for p in range(b.n):
        s2 = arm_speed2(motion, p)
        own, quiet = turns[:, p], ~marked[:, p]
        back = marked[:, p] & ~turns[:, p]
        rows["spk_lst"].append(_ratio(_median(s2[own]), _median(s2[quiet])))
        rows["speak"].append(_median(s2[own]))
        if (own & over).sum() >= 15 and (own & ~over).sum() >= 150:
            rows["over_alone"].append(_ratio(_median(s2[own & over]), _median(s2[own & ~over])))
        if back.sum() >= 5:
            rows["back_turn"].append(_ratio(_median(s2[back]), _median(s2[own])))
    one = b.turns.sum(1) == 1
    hits = n = 0
    for p in range(b.n):
        k = one & (b.turns[:, p] < 0.5)
        if k.any():
            spk = b.turns[k].argmax(1)
            hits += int((geometry.looked_at(motion[k], p) == spk).sum())
            n += int(k.sum())
    rows["gaze"] = (hits, n)
    return rows


def _pool(per_block: list[dict]) -> dict:
    def med(key):
        return _median([v for r in per_block for v in r[key] if v is not None])

    hits = sum(r["gaze"][0] for r in per_block)
    n = sum(r["gaze"][1] for r in per_block)
    return {
        "speakersOverListeners": med("spk_lst"),
        "speakingSpeed2": med("speak"),
        "overlapOverAlone": med("over_alone"),
        "backchannelOverTurn": med("back_turn"),
        "gazeAtSpeaker": hits / n if n else None,
    }


def bundled_motion(stem: Path, b: Block) -> np.ndarray:
    """A three-person block's motion from a three-person model (the bundled one) by the reference pipeline, run on
    its whole session (the model's windows see what they would in the app) and cut to the block."""
    from s2m.shared.audio import load as load_audio
    from s2m.shared.generate import generate as generate3

    audio = load_audio(b.folder / "mix.wav")
    marking = np.zeros((b.first + b.marking.shape[0] + 200, 3), np.float32)
    marking[b.first : b.first + b.marking.shape[0]] = b.marking
    full = generate3(audio, marking, stem)
    return full[b.first : b.first + b.marking.shape[0]]


def evaluate(checkpoint: Path, roots: list[Path], baseline: Path | None = None, split: str = "test") -> dict:
    G, stats = load_checkpoint(checkpoint)
    tests = load_blocks(roots)[split]
    out = {}
    for n in sorted({b.n for b in tests}):
        blocks = [b for b in tests if b.n == n]
        model = _pool([measures(generate(G, stats, b), b) for b in blocks])
        truth = _pool([measures(b.motion, b) for b in blocks])
        # chance: the ground truth's own motion half a block later, under this marking (right poses, wrong times)
        chance = _pool([measures(np.roll(b.motion, b.motion.shape[0] // 2, axis=0), b) for b in blocks])
        rows = [model, chance]
        if baseline is not None and n == 3:
            out_b = _pool([measures(bundled_motion(baseline, b), b) for b in blocks])
            rows.append(out_b)
        for r in rows:
            r["speakingSpeed2OverTruth"] = _ratio(r["speakingSpeed2"], truth["speakingSpeed2"])
        frames = sum(b.features.shape[0] for b in blocks)
        out[str(n)] = {
            "blocks": len(blocks),
            "minutes": frames / contracts.FPS / 60,
            "model": model,
            "truth": truth,
            "chance": chance,
        } | ({"bundled": rows[2]} if len(rows) > 2 else {})
    return out


def table(res: dict) -> str:
    f = lambda x, d=2: "—" if x is None else f"{x:.{d}f}"  # noqa: E731
    head = (
        "| n | test min | speakers ÷ listeners | speaking speed², ÷ truth | overlap ÷ alone | gaze at speaker "
        "| backchannel ÷ turn |"
    )
    lines = [head, "|---|---|---|---|---|---|---|"]
    for n, r in res.items():
        m, t, c = r["model"], r["truth"], r["chance"]
        lines.append(
            f"| {n} | {r['minutes']:.1f} | {f(m['speakersOverListeners'], 1)} ({f(t['speakersOverListeners'], 1)}; "
            f"{f(c['speakersOverListeners'], 1)}) | {f(m['speakingSpeed2OverTruth'])} "
            f"| {f(m['overlapOverAlone'])} ({f(t['overlapOverAlone'])}; {f(c['overlapOverAlone'])}) "
            f"| {f(m['gazeAtSpeaker'], 3)} ({f(t['gazeAtSpeaker'], 3)}; {f(c['gazeAtSpeaker'], 3)}) "
            f"| {f(m['backchannelOverTurn'])} ({f(t['backchannelOverTurn'])}; {f(c['backchannelOverTurn'])}) |"
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m s2m.eval.groups", description=__doc__)
    ap.add_argument("--checkpoint", type=Path, required=True)
    ap.add_argument("--sessions", default="data/sessions-groups", help="session roots, comma-separated")
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--baseline", type=Path, help="a three-person model's stem (the bundled one) for the n = 3 row")
    ap.add_argument("--split", choices=("val", "test"), default="test", help="val: to choose a checkpoint by")
    a = ap.parse_args(argv)
    res = evaluate(a.checkpoint, [Path(r) for r in a.sessions.split(",")], a.baseline, a.split)
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "groups.json").write_text(jsonfile.dumps(res, indent=1))
    print("model (ground truth; chance: the ground truth half a block later)\n" + table(res))
    if "bundled" in res.get("3", {}):
        b = res["3"]["bundled"]
        print("n = 3, the baseline model: " + ", ".join(f"{k} {v:.3f}" for k, v in b.items() if v is not None))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
