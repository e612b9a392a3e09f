"""Per-participant schedules of paired trials, balanced across the study.

An item is one contrast (condition A against condition B) on one clip. Each new
participant gets the `trials` items shown least often so far (among active and
completed participants; ties broken by the participant's seed), so every item is
shown equally often whenever the participants' trials add up to a multiple of
the items. Within each participant and contrast, A is on the left in half of
the trials; an odd one out goes to the side the study has shown A on less. The
order is shuffled, attention checks are placed away from the first and last
trial, and the identical-pair sanity trial anywhere. Pure: the server stores
what it returns at assignment.
"""

from __future__ import annotations

import random
from dataclasses import dataclass


@dataclass(frozen=True)
class Item:
    contrast: int
    clip: str

    @property
    def key(self) -> str:
        return f"{self.contrast}:{self.clip}"


def items(spec: dict) -> list[Item]:
    return [Item(c, clip["id"]) for c in range(len(spec["contrasts"])) for clip in spec["clips"]]


def trial_id(serial: int, index: int) -> str:
    """Trial ids are unique across the study: another participant's id is refused, not confused with one's own."""
    return f"p{serial}t{index}"


def assign(spec: dict, serial: int, shown: dict[str, int], a_left: dict[int, int]) -> list[dict]:
    """The schedule of participant `serial`.

    shown: item key → times in the schedules that count; a_left: contrast → (trials with A on the left) − (with A
    on the right) so far. Both are the server's counts, read under the assignment lock."""
    rng = random.Random(f"{spec['seed']}:{serial}")
    pool = items(spec)
    rng.shuffle(pool)  # ties in `shown` fall in the participant's own random order
    chosen = sorted(pool, key=lambda it: shown.get(it.key, 0))[: spec["trialsPerParticipant"]]
    by_contrast: dict[int, list[Item]] = {}
    for it in chosen:
        by_contrast.setdefault(it.contrast, []).append(it)
    trials = []
    for c, its in sorted(by_contrast.items()):
        a, b = spec["contrasts"][c]
        half = len(its) // 2
        sides = [True] * half + [False] * half
        if len(its) % 2:
            bias = a_left.get(c, 0)
            sides.append(bias < 0 or (bias == 0 and rng.random() < 0.5))
        rng.shuffle(sides)
        for it, left_is_a in zip(its, sides, strict=True):
            left, right = (a, b) if left_is_a else (b, a)
            trials.append(
                {"kind": "pair", "contrast": c, "clip": it.clip, "left": left, "right": right, "aLeft": left_is_a}
            )
    rng.shuffle(trials)
    checks = spec.get("checks", {})
    clips = [clip["id"] for clip in spec["clips"]]
    conds = [cd["id"] for cd in spec["conditions"]]
    for k in range(checks.get("attention", 0)):
        a, b = spec["contrasts"][k % len(spec["contrasts"])]
        expect = rng.choice(["left", "right"])
        at = rng.randint(1, max(1, len(trials) - 1))
        trials.insert(at, {"kind": "attention", "clip": rng.choice(clips), "left": a, "right": b, "expect": expect})
    if checks.get("identicalPair", False):
        same = rng.choice(conds)
        at = rng.randint(0, len(trials))
        trials.insert(at, {"kind": "sanity", "clip": rng.choice(clips), "left": same, "right": same})
    return [{"id": trial_id(serial, i), **t} for i, t in enumerate(trials)]


def counts(schedules: list[list[dict]]) -> tuple[dict[str, int], dict[int, int]]:
    """shown and a_left (as assign takes them) from the schedules that count."""
    shown: dict[str, int] = {}
    a_left: dict[int, int] = {}
    for sched in schedules:
        for t in sched:
            if t["kind"] != "pair":
                continue
            key = Item(t["contrast"], t["clip"]).key
            shown[key] = shown.get(key, 0) + 1
            a_left[t["contrast"]] = a_left.get(t["contrast"], 0) + (1 if t["aLeft"] else -1)
    return shown, a_left
