"""The study spec (contracts/study.json's format): what `build` writes, `serve` hosts and `analyze` reads.

A spec is a folder: spec.json, blind.key (the secret behind the participant-facing condition tokens, made by the
server on first use, s2m.study.blind) and stimuli/<clip>/ (audio.wav, <condition>.f32 motion [frames × 132] degrees,
little-endian float32, the layout of contracts/motion-layout.json, and <condition>.bvh per interlocutor for Blender).
"""

from __future__ import annotations

import json
import re
import secrets
from pathlib import Path

from s2m.shared import contracts

REFERENCES = {
    "ground-truth": "the recorded motion of the clip",
    "mean-pose": "the corpus's mean pose, held still",
    "random-clip": "the recorded motion of another clip of the same length (mismatched to the speech)",
}


class SpecError(ValueError):
    pass


def study_contract() -> dict:
    return contracts.load("study")


def default_texts(scale: int) -> dict:
    return {
        "consent": (
            "This study shows short animated conversations between three avatars and asks which of two looks more "
            "natural. It takes about 10 minutes. Your answers are stored with a random participant number (and your "
            "Prolific ID when you come from Prolific), nothing else about you. You may stop at any time by closing "
            "the page. By continuing you agree to take part."
        ),
        "instructions": (
            "Each page plays two versions of the same conversation side by side, with the same voices. Watch both "
            "to the end (you may replay them), then say which looks more natural: the people's gaze, heads, bodies "
            "and hands, as they talk and listen."
            + (" Choose Undecided only if you really cannot tell." if scale in (3, 5) else "")
        ),
        "question": "Which conversation looks more natural?",
        "thanks": "Thank you — your answers are saved.",
        "screenedOut": (
            "Thank you. Your answers to the check pages did not match their instructions, so the study ends here "
            "for you."
        ),
    }


def new_codes() -> dict:
    return {"success": f"S2M{secrets.token_hex(4).upper()}", "screenout": f"S2MX{secrets.token_hex(3).upper()}"}


LIFE = ("mouths", "blinks", "breathing")  # the face and idle life a study may turn off (contracts/life.json)


def validate(spec: dict, folder: Path | None = None) -> dict:
    """Raise SpecError naming the first problem; returns spec."""
    c = study_contract()
    if not isinstance(spec, dict) or spec.get("format") != c["format"]:
        raise SpecError(
            f"not a study spec of format {c['format']!r} (got {spec.get('format')!r}); build one with "
            "python -m s2m.study build"
        )
    for k in (
        "id",
        "conditions",
        "contrasts",
        "clips",
        "trialsPerParticipant",
        "scale",
        "seed",
        "completion",
        "recruitment",
        "slotTimeoutMinutes",
    ):
        if k not in spec:
            raise SpecError(f"the spec lacks {k!r}")
    if not re.fullmatch(r"[A-Za-z0-9_.-]{1,80}", spec["id"]):
        raise SpecError("the spec's id must be 1–80 letters, digits, '.', '_' or '-'")
    conds = [x["id"] for x in spec["conditions"]]
    if len(set(conds)) != len(conds):
        raise SpecError("condition ids must be unique")
    for a, b in spec["contrasts"]:
        if a not in conds or b not in conds or a == b:
            raise SpecError(f"contrast {a!r} vs {b!r} must name two different conditions of {conds}")
    if str(spec["scale"]) not in c["scales"]:
        raise SpecError(f"scale must be one of {sorted(c['scales'])} levels")
    n_items = len(spec["contrasts"]) * len(spec["clips"])
    if not 1 <= spec["trialsPerParticipant"] <= n_items:
        raise SpecError(f"trialsPerParticipant must be 1–{n_items} (contrasts × clips)")
    least = spec.get("minTrialSeconds")
    if least is not None and (isinstance(least, bool) or not isinstance(least, (int, float)) or not 0 <= least <= 3600):
        raise SpecError("minTrialSeconds must be a number of seconds from 0 to 3600 (leave it out: the clip's length)")
    timed_out = spec["completion"].get("timedOut")
    if timed_out is not None and not (isinstance(timed_out, str) and re.fullmatch(r"[A-Za-z0-9_-]{1,80}", timed_out)):
        raise SpecError("completion.timedOut must be a code of 1–80 letters, digits, '_' or '-'")
    if spec["recruitment"].get("mode") not in ("prolific", "anonymous"):
        raise SpecError("recruitment.mode must be 'prolific' or 'anonymous'")
    life = spec.get("life", {})
    if not isinstance(life, dict) or any(k not in LIFE or not isinstance(v, bool) for k, v in life.items()):
        raise SpecError(f"life must map some of {list(LIFE)} to true or false (all are on where it says nothing)")
    stimuli = spec.get("stimuli", "live")
    if stimuli not in ("live", "webm"):
        raise SpecError("stimuli must be 'live' (three.js stages) or 'webm' (videos from npm run study -- render)")
    for clip in spec["clips"]:
        for cond in conds:
            if cond not in clip["motion"]:
                raise SpecError(f"clip {clip['id']!r} has no motion for condition {cond!r}")
            if stimuli == "webm" and cond not in clip.get("video", {}):
                raise SpecError(f"clip {clip['id']!r} has no video for {cond!r}; render them: npm run study -- render")
        if folder is not None:
            for rel in [clip["audio"], *clip["motion"].values(), *(clip.get("video", {}).values())]:
                if not (folder / rel).exists():
                    raise SpecError(f"{folder / rel} is missing (the spec's stimuli); build the study again")
    return spec


def load(folder: Path) -> dict:
    folder = Path(folder)
    path = folder / "spec.json" if folder.is_dir() else folder
    if not path.exists():
        raise SpecError(f"{path}: no study spec here; build one with python -m s2m.study build --out {folder}")
    try:
        spec = json.loads(path.read_text())
    except json.JSONDecodeError as e:
        raise SpecError(f"{path} is not valid JSON ({e})") from None
    return validate(spec, path.parent)


def make(
    *,
    id: str,
    title: str,
    conditions: list[dict],
    contrasts: list[list[str]],
    clips: list[dict],
    trials: int | None = None,
    scale: int = 3,
    seed: int = 1,
    attention: int = 1,
    identical_pair: bool = True,
    recruitment: dict | None = None,
    slot_timeout_minutes: int = 60,
    codes: dict | None = None,
    min_trial_seconds: float | None = None,
) -> dict:
    """A spec from its parts (clips already carry their stimuli paths); validated. codes: success, screenout and,
    optionally, timedOut (shown to a participant whose slot expired: on Prolific, a "timed out" completion code)."""
    extra = {} if min_trial_seconds is None else {"minTrialSeconds": min_trial_seconds}
    return validate(
        {
            "format": study_contract()["format"],
            "id": id,
            "title": title,
            "seed": seed,
            "conditions": conditions,
            "contrasts": contrasts,
            "clips": clips,
            "trialsPerParticipant": trials or len(contrasts) * len(clips),
            "scale": scale,
            "checks": {"attention": attention, "identicalPair": identical_pair, "audioCheck": True},
            "texts": default_texts(scale),
            "completion": {
                **(codes or new_codes()),
                "redirect": "https://app.prolific.com/submissions/complete?cc={code}"
                if (recruitment or {}).get("mode") == "prolific"
                else "",
            },
            "recruitment": recruitment or {"mode": "anonymous"},
            "slotTimeoutMinutes": slot_timeout_minutes,
            "display": {"minWidth": 1024, "minHeight": 600, "desktopOnly": True},
            "stimuli": "live",
            "life": {k: True for k in LIFE},
            **extra,
        }
    )


def min_trial_ms(spec: dict, clip: dict) -> float:
    """The shortest plausible time for one trial of this clip: the spec's minTrialSeconds, or the clip's length
    (the answers open only after the pair has played to its end)."""
    least = spec.get("minTrialSeconds")
    return 1e3 * (clip["seconds"] if least is None else least)
