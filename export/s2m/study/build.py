"""python -m s2m.study build: a study spec and its stimuli from conditions and held-out clips.

Conditions are exported models (any <name>.onnx + .json of python -m s2m.model.export) or references: ground-truth,
mean-pose, random-clip. Clips are segments of 10–20 s of the corpus's test split, chosen with the seed, or your
own recordings with their marking (--recording AUDIO LABELS); every condition's motion is generated (or taken) for
exactly that clip, with the clip's own audio and marking.
`--preset paper` is the paper's design (section 9.2): the bundled model against Jin et al. 2019, 5 clip pairs,
left/right and order randomised per participant, more natural / undecided / the other.
"""

from __future__ import annotations

import json
import random
import sys
from pathlib import Path

import numpy as np
import soundfile as sf

from s2m import jsonfile, paths
from s2m.data.atomic import write_atomic
from s2m.shared import contracts
from s2m.study.sources import corpus_sources, marking_segments, recording_sources
from s2m.study.spec import REFERENCES, make, new_codes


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
    p.add_argument(
        "--timed-out-code",
        help="the code shown to a participant whose slot expired (on Prolific: the study's 'timed out' completion "
        "code; without it they are asked to return the study)",
    )
    p.add_argument(
        "--min-trial-seconds",
        type=float,
        help="answers sooner than this after the previous one are flagged too_fast (default: the clip's length)",
    )
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--id", help="the study's id (default: the output folder's name)")
    p.add_argument("--title", default="Which conversation looks more natural?")
    p.add_argument("--data", type=Path, help="the corpus samples (default: the checkout's data/samples)")
    p.add_argument("--sessions", type=Path, help="the corpus sessions (audio; default: the checkout's data/sessions)")
    p.add_argument(
        "--recording",
        nargs=2,
        action="append",
        default=[],
        metavar=("AUDIO", "LABELS"),
        help="your own recording and its marking (Audacity labels or CSV) as a clip, instead of the "
        "corpus's (repeatable; the first MAX seconds of each; references need the corpus)",
    )
    p.add_argument("--out", type=Path, required=True)


def preset(a) -> None:
    if a.preset == "paper":
        bundled = json.loads((paths.models() / "manifest.json").read_text())["default"]
        a.condition = a.condition or [
            f"s2m={paths.models() / bundled}",
            f"jin2019={paths.models() / 'jin2019-small'}",
        ]
        a.contrast = a.contrast or ["s2m:jin2019"]


class BuildError(Exception):
    """A usage error: said on stderr, exit code 2, nothing written."""


def _model_condition(cid: str, what: str, stats, gens: dict, stems: dict) -> dict:
    from s2m.eval.methods import EvalError, onnx_method
    from s2m.shared.meta import MetadataError, check_model_file, validate

    try:
        if stats is not None:
            gen, md = onnx_method(Path(what), stats)
            gens[cid] = (gen, md)
        else:
            md = json.loads(Path(f"{what}.json").read_text())
            validate(md)
            check_model_file(md, Path(f"{what}.onnx"))
        stems[cid] = Path(what)
    except (EvalError, MetadataError, OSError, json.JSONDecodeError) as e:
        raise BuildError(f"condition {cid}: {e}") from e
    return {
        "id": cid,
        "kind": "model",
        "model": md["name"],
        "variant": md["variant"],
        "label": md["name"],
        "onnxSha256": md["onnxSha256"],
        "trained": md["trained"],
    }


def _conditions(a, stats) -> tuple[list[dict], dict, dict]:
    """The conditions (references and models, each model checked), the corpus generators, the model stems."""
    conds, gens, stems = [], {}, {}
    for c in a.condition:
        cid, _, what = c.partition("=")
        if what in REFERENCES:
            conds.append({"id": cid, "kind": "reference", "reference": what, "label": cid})
        else:
            conds.append(_model_condition(cid, what, stats, gens, stems))
    refs = [c["reference"] for c in conds if c["kind"] == "reference"]
    if a.recording and refs:
        raise BuildError(f"{', '.join(refs)} need(s) the corpus's clips; with --recording every condition is a model")
    return conds, gens, stems


def _sources(a, stats, blocks, gens, stems) -> list:
    from s2m.shared.audio import AudioError
    from s2m.shared.labels import LabelError

    try:
        if a.recording:
            return recording_sources(a, stems)
        return corpus_sources(a, blocks, stats, gens, random.Random(a.seed))
    except (AudioError, LabelError) as e:
        raise BuildError(str(e)) from e


def _write_clip(tmp: Path, k: int, src, conds: list[dict]) -> dict:
    """One clip's stimuli: its audio, each condition's motion (degrees, float32) and BVH per person."""
    from s2m.data.bvh.writer import write_bvh

    cid = f"c{k + 1}"
    d = tmp / "stimuli" / cid
    d.mkdir(parents=True)
    sf.write(d / "audio.wav", src.audio, src.sr, subtype="PCM_16")
    motion = {}
    for cond in conds:
        deg = np.asarray(src.motion(cond), "<f4")
        (d / f"{cond['id']}.f32").write_bytes(deg.tobytes())
        ch = contracts.CHANNELS
        for p in range(contracts.PEOPLE):
            write_bvh(deg[:, p * ch : (p + 1) * ch], d / f"{cond['id']}-P{p + 1}.bvh")
        motion[cond["id"]] = f"stimuli/{cid}/{cond['id']}.f32"
    return {
        "id": cid,
        "frames": src.frames,
        "seconds": src.frames / contracts.FPS,
        "audio": f"stimuli/{cid}/audio.wav",
        "motion": motion,
        "marking": marking_segments(src.marking),
        "source": src.source,
    }


def _spec(a, study_id: str, conds: list[dict], contrasts: list, clips: list[dict]) -> dict:
    recruitment = {"mode": "prolific", "studyId": a.prolific_study} if a.prolific_study else {"mode": "anonymous"}
    return make(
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
        codes={**new_codes(), **({"timedOut": a.timed_out_code} if a.timed_out_code else {})},
        min_trial_seconds=a.min_trial_seconds,
    )


def _check_arguments(a):
    """The corpus's test split (blocks, stats) when the clips come from it; BuildError for what cannot work."""
    from s2m.data.splits import SplitError, load_blocks

    preset(a)
    if not a.condition or not a.contrast:
        raise BuildError("give --preset paper, or --condition ID=… (two or more) and --contrast A:B")
    if (Path(a.out) / "study.sqlite").exists():
        raise BuildError(f"{a.out} already holds a study's answers (study.sqlite); build into another folder")
    if a.recording:
        return None, None
    a.data = a.data or paths.repo() / "data/samples"  # the corpus's held-out clips: the checkout's unless given
    a.sessions = a.sessions or paths.repo() / "data/sessions"
    try:
        return load_blocks(a.data, "test")
    except SplitError as e:
        raise BuildError(str(e)) from e


def main(a) -> int:
    try:
        blocks, stats = _check_arguments(a)
        conds, gens, stems = _conditions(a, stats)
        sources = _sources(a, stats, blocks, gens, stems)
    except BuildError as e:
        print(f"error: {e}", file=sys.stderr, flush=True)
        return 2
    out = Path(a.out)
    contrasts = [c.split(":", 1) for c in a.contrast]

    def write_all(tmp: Path) -> dict:
        clips = [_write_clip(tmp, k, src, conds) for k, src in enumerate(sources)]
        spec = _spec(a, a.id or out.resolve().name, conds, contrasts, clips)
        (tmp / "spec.json").write_text(jsonfile.dumps(spec, indent=1) + "\n", encoding="utf-8")
        return spec

    spec = write_atomic(out, write_all)
    lengths = ", ".join(f"{c['seconds']:.1f} s" for c in spec["clips"])
    print(
        f"wrote {out}/spec.json: {len(conds)} conditions, {len(contrasts)} contrast(s), {len(spec['clips'])} clips "
        f"({lengths}), {spec['trialsPerParticipant']} paired trials per participant; completion code "
        f"{spec['completion']['success']}"
    )
    return 0
