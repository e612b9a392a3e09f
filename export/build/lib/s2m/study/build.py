"""python -m s2m.study build: a study spec and its stimuli from conditions and held-out clips.

Conditions are exported models (any <name>.onnx + .json of python -m s2m.export) or references: ground-truth,
mean-pose, random-clip. Clips are segments of 10–20 s of the corpus's test split, chosen with the seed; every
condition's motion is generated (or taken) for exactly that clip, with the clip's own audio and marking.
`--preset paper` is the paper's design (section 9.2): the bundled model against Jin et al. 2019, 5 clip pairs,
left/right and order randomised per participant, more natural / undecided / the other.
"""

from __future__ import annotations

import json
import random
from pathlib import Path

import numpy as np
import soundfile as sf

from .. import contracts
from ..atomic import write_atomic
from .spec import REFERENCES, make

REPO = Path(__file__).resolve().parents[3]


def add_arguments(p) -> None:
    p.add_argument("--preset", choices=["paper"], help="the paper's design: bundled model vs Jin 2019, 5 clips")
    p.add_argument(
        "--condition",
        action="append",
        default=[],
        metavar="ID=MODEL|REFERENCE",
        help=f"a model path without .onnx, or one of {', '.join(REFERENCES)} (repeatable)",
    )
    p.add_argument("--contrast", action="append", default=[], metavar="A:B", help="compare A with B (repeatable)")
    p.add_argument("--clips", type=int, default=5)
    p.add_argument("--seconds", type=float, nargs=2, default=(10.0, 20.0), metavar=("MIN", "MAX"))
    p.add_argument("--trials", type=int, help="trials per participant (default: every contrast × clip)")
    p.add_argument("--scale", type=int, choices=[3, 5], default=3)
    p.add_argument("--attention", type=int, default=1, help="instructed attention checks per participant")
    p.add_argument("--no-identical-pair", action="store_true", help="leave out the identical-pair sanity trial")
    p.add_argument("--prolific-study", help="Prolific's STUDY_ID (recruit on Prolific; default: anonymous link)")
    p.add_argument("--timeout", type=int, default=60, help="minutes of silence before a slot is released")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--id", help="the study's id (default: the output folder's name)")
    p.add_argument("--title", default="Which conversation looks more natural?")
    p.add_argument("--data", type=Path, default=REPO / "data/samples", help="the corpus samples (s2m.data.build)")
    p.add_argument("--sessions", type=Path, default=REPO / "data/sessions", help="the corpus sessions (audio)")
    p.add_argument("--out", type=Path, required=True)


def preset(a) -> None:
    if a.preset == "paper":
        bundled = json.loads((REPO / "public/models/manifest.json").read_text())["default"]
        a.condition = a.condition or [
            f"s2m={REPO / 'public/models' / bundled}",
            f"jin2019={REPO / 'public/models/jin2019-small'}",
        ]
        a.contrast = a.contrast or ["s2m:jin2019"]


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


def main(a) -> int:
    from ..data.bvh.writer import write_bvh
    from ..methods import EvalError, onnx_method
    from ..selection import generate_blocks
    from ..splits import Block, SplitError, load_blocks

    preset(a)
    if not a.condition or not a.contrast:
        print("error: give --preset paper, or --condition ID=… (two or more) and --contrast A:B", flush=True)
        return 2
    try:
        blocks, stats = load_blocks(a.data, "test")
    except SplitError as e:
        print(f"error: {e}")
        return 2
    lo, hi = np.asarray(stats["motion_min"], np.float32), np.asarray(stats["motion_max"], np.float32)
    conds, gens = [], {}
    for c in a.condition:
        cid, _, what = c.partition("=")
        if what in REFERENCES:
            conds.append({"id": cid, "kind": "reference", "reference": what, "label": cid})
            continue
        try:
            gen, md = onnx_method(Path(what), stats)
        except EvalError as e:
            print(f"error: condition {cid}: {e}")
            return 2
        gens[cid] = (gen, md)
        conds.append(
            {
                "id": cid,
                "kind": "model",
                "model": md["name"],
                "variant": md["variant"],
                "label": md["name"],
                "onnxSha256": md["onnxSha256"],
                "trained": md["trained"],
            }
        )
    contrasts = [c.split(":", 1) for c in a.contrast]
    rng = random.Random(a.seed)
    picks = choose_clips(blocks, a.clips, a.seconds[0], a.seconds[1], rng)
    mean_pose = None
    out = Path(a.out)
    study_id = a.id or out.resolve().name

    def write_all(tmp: Path) -> dict:
        nonlocal mean_pose
        clips = []
        for k, (bi, s, n) in enumerate(picks):
            b = blocks[bi]
            seg = Block(b.session, b.first + s, b.speech[s : s + n], b.marking[s : s + n], b.motion[s : s + n], None)
            cid = f"c{k + 1}"
            d = tmp / "stimuli" / cid
            d.mkdir(parents=True)
            x, sr = sf.read(a.sessions / b.session / "mix.wav", dtype="float32")
            t0 = int(round(seg.first / contracts.FPS * sr))
            sf.write(d / "audio.wav", x[t0 : t0 + int(round(n / contracts.FPS * sr))], sr, subtype="PCM_16")
            motion = {}
            for cond in conds:
                if cond["kind"] == "model":
                    gen, md = gens[cond["id"]]
                    y = generate_blocks(gen, [seg], md["post"])[0]
                elif cond["reference"] == "ground-truth":
                    y = seg.motion
                elif cond["reference"] == "mean-pose":
                    if mean_pose is None:
                        mean_pose = np.load(Path(a.data) / "train" / "motion.npy", mmap_mode="r").mean(axis=0)
                    y = np.repeat(mean_pose[None], n, axis=0)
                else:  # random-clip: another block's motion of the same length, seeded
                    others = [o for o in range(len(blocks)) if o != bi and blocks[o].motion.shape[0] >= n] or [bi]
                    o = rng.choice(others)
                    st = rng.randint(0, blocks[o].motion.shape[0] - n)
                    y = blocks[o].motion[st : st + n]
                deg = (lo + np.asarray(y, np.float32) * (hi - lo)).astype("<f4")
                (d / f"{cond['id']}.f32").write_bytes(deg.tobytes())
                for p in range(contracts.PEOPLE):
                    ch = contracts.CHANNELS
                    write_bvh(deg[:, p * ch : (p + 1) * ch], d / f"{cond['id']}-P{p + 1}.bvh")
                motion[cond["id"]] = f"stimuli/{cid}/{cond['id']}.f32"
            clips.append(
                {
                    "id": cid,
                    "frames": n,
                    "seconds": n / contracts.FPS,
                    "audio": f"stimuli/{cid}/audio.wav",
                    "motion": motion,
                    "marking": marking_segments(seg.marking),
                    "source": {
                        "split": "test",
                        "session": b.session,
                        "firstFrame": int(seg.first),
                        "corpus": stats.get("digest", ""),
                    },
                }
            )
        recruitment = {"mode": "prolific", "studyId": a.prolific_study} if a.prolific_study else {"mode": "anonymous"}
        spec = make(
            id=study_id,
            title=a.title,
            conditions=conds,
            contrasts=contrasts,
            clips=clips,
            trials=a.trials,
            scale=a.scale,
            seed=a.seed,
            attention=a.attention,
            identical_pair=not a.no_identical_pair,
            recruitment=recruitment,
            slot_timeout_minutes=a.timeout,
        )
        (tmp / "spec.json").write_text(json.dumps(spec, indent=1) + "\n", encoding="utf-8")
        return spec

    if (out / "study.sqlite").exists():
        print(f"error: {out} already holds a study's answers (study.sqlite); build into another folder", flush=True)
        return 2
    spec = write_atomic(out, write_all)
    lengths = ", ".join(f"{c['seconds']:.1f} s" for c in spec["clips"])
    print(
        f"wrote {out}/spec.json: {len(conds)} conditions, {len(contrasts)} contrast(s), {len(spec['clips'])} clips "
        f"({lengths}), {spec['trialsPerParticipant']} paired trials per participant; completion code "
        f"{spec['completion']['success']}"
    )
    return 0
