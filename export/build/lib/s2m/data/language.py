"""Sentences for the synthetic conversations: a small template grammar, seeded.

Varied length and form (statements, questions, answers, hedges) so that the
synthesized speech has the pauses and prosodic variety of conversation.
"""

from __future__ import annotations

import numpy as np

SUBJECTS = [
    "I",
    "we",
    "you",
    "my sister",
    "the team",
    "our neighbour",
    "everyone",
    "nobody",
    "the manager",
    "my friend Alex",
    "the kids",
    "they",
    "people at work",
    "the new guy",
    "my parents",
]
VERBS = [
    "think about",
    "talk about",
    "really like",
    "never understood",
    "worry about",
    "keep forgetting",
    "finally tried",
    "want to change",
    "should look at",
    "heard about",
    "read about",
    "almost missed",
    "planned",
    "argued about",
    "remember",
]
OBJECTS = [
    "the weekend",
    "that old movie",
    "the budget",
    "the trip to the coast",
    "the garden",
    "the new project",
    "the meeting on Friday",
    "dinner tonight",
    "the rent",
    "the football game",
    "that strange noise",
    "the train schedule",
    "the book club",
    "the election",
    "the recipe",
    "the deadline",
    "the concert",
    "the weather",
]
TAILS = [
    "",
    "",
    "",
    " last week",
    " every single day",
    " for a long time",
    " again",
    " this morning",
    " at the office",
    " before lunch",
    " after the holidays",
    " with the whole family",
]
OPENERS = ["Well,", "Honestly,", "You know,", "Actually,", "I mean,", "So,", "Right,", "Okay,", "Look,", "Hmm,", ""]
QUESTIONS = [
    "Do you think {s} will {v} {o}?",
    "Have you ever {v2} {o}?",
    "What do you make of {o}?",
    "Why does {s} always {v} {o}?",
    "Did you hear what happened with {o}?",
    "How long have you known about {o}?",
]
ANSWERS = [
    "Yes, absolutely.",
    "No, not really.",
    "I am not sure about that.",
    "That is a good point.",
    "Maybe, maybe not.",
    "I guess so.",
    "Exactly!",
    "That sounds right to me.",
    "I doubt it.",
    "Oh, I had no idea.",
]
CONNECTIVES = ["and then", "but", "because", "so", "although", "which means"]


def _pick(rng: np.random.Generator, xs: list[str]) -> str:
    return xs[int(rng.integers(len(xs)))]


def sentence(rng: np.random.Generator) -> str:
    r = rng.random()
    if r < 0.2:
        q = _pick(rng, QUESTIONS)
        return q.format(
            s=_pick(rng, SUBJECTS),
            v=_pick(rng, VERBS),
            v2=_pick(rng, ["thought about", "talked about", "tried", "heard about"]),
            o=_pick(rng, OBJECTS),
        )
    if r < 0.32:
        return _pick(rng, ANSWERS)
    s = f"{_pick(rng, OPENERS)} {_pick(rng, SUBJECTS)} {_pick(rng, VERBS)} {_pick(rng, OBJECTS)}{_pick(rng, TAILS)}".strip()
    if rng.random() < 0.45:
        s += f", {_pick(rng, CONNECTIVES)} {_pick(rng, SUBJECTS)} {_pick(rng, VERBS)} {_pick(rng, OBJECTS)}"
    s = s[0].upper() + s[1:]
    return s + ("!" if rng.random() < 0.1 else ".")
