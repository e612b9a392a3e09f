"""Conversations of n people with overlapping speech: the plan and the speech of the `groups` recipe of
s2m.data.synth (the three-person recipes keep their own plan, s2m.data.synth.plan_turns, byte for byte).

The figures the plan is held to, and where they come from (the corpus's own are measured by overlap_stats, and
reported beside them in docs/results):
* about 40 % of changes of speaker overlap instead of leaving a gap (Heldner & Edlund 2010, "Pauses, gaps and
  overlaps in conversations", J. Phonetics 38);
* overlapped speech is about a tenth of the speaking time in meetings (Çetin & Shriberg 2006, ICSI meetings);
* overlaps are short, their durations roughly log-normal (Laskowski, Heldner & Edlund 2012, Interspeech);
* backchannels ("mm-hm", "yeah") are about a fifth of utterances (Jurafsky et al. 1997, Switchboard SWBD-DAMSL:
  19 %), short, and do not take the turn.

The kinds of overlap: a turn that starts before the last one ends (an overlapping change of speaker), an
interruption (the next speaker starts mid-turn and the current one stops soon after), a simultaneous start after
a gap (one of the two drops out), and backchannels under a turn. Every draw comes from the session's generator, in
plan order, so a seed gives one plan.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from s2m.data.language import sentence
from s2m.data.voices import ESPEAK_FEMALE, ESPEAK_MALE
from s2m.shared.marking import frame_runs

BACKCHANNELS = ("mm-hm", "yeah", "right", "uh-huh", "okay", "I see", "mm")


@dataclass(frozen=True)
class GroupConfig:
    overlap_change: float = 0.3  # with interruptions and backchannels, ~40 % of changes overlap (Heldner & Edlund)
    overlap_median_s: float = 0.5  # log-normal overlap at a change of speaker (Laskowski et al. 2012)
    interrupt: float = 0.12  # share of changes that interrupt mid-turn
    simultaneous: float = 0.06  # share of changes after a gap where two start at once
    backchannels_per_turn: float = 0.25  # among all listeners: 0.25 / (1 + 0.25) = 20 % of utterances (19 %)
    stop_after_s: tuple[float, float] = (0.3, 1.2)  # the interrupted (or the one who drops out) stops within


def group_cast(rng: np.random.Generator, n: int) -> list[dict]:
    """n eSpeak NG voices, male and female mixed, each with their own pitch, rate and range."""
    pool = ESPEAK_MALE + ESPEAK_FEMALE
    return [
        {
            "voice": pool[i][0],
            "pitch": int(pool[i][1] + rng.integers(-4, 5)),
            "rate": int(rng.integers(150, 186)),
            "range": int(rng.integers(40, 75)),
        }
        for i in rng.choice(len(pool), n, replace=False)
    ]


def _next_speaker(rng, n: int, who: int, prev: int) -> int:
    """Rarely the same after a pause; otherwise, often the one who spoke before (a reply)."""
    if rng.random() < 0.08:
        return who
    others = [q for q in range(n) if q != who]
    return prev if prev in others and rng.random() < 0.6 else others[int(rng.integers(len(others)))]


@dataclass
class Utterance:
    who: int
    start: int  # samples at 16 kHz
    audio: np.ndarray
    kind: str  # turn | interrupted | dropped | backchannel
    pauses: list  # (start, end) samples of the silences between its sentences


def _say_turn(speakers, rng, who: int, start: int, sentences: list[str], sr: int) -> Utterance:
    parts, pauses, pos = [], [], start
    for j, text in enumerate(sentences):
        if j > 0:
            p = int(rng.uniform(0.2, 0.6) * sr)
            parts.append(np.zeros(p, np.float32))
            pauses.append((pos, pos + p))
            pos += p
        y = speakers.say(who, text)
        parts.append(y)
        pos += y.size
    return Utterance(who, start, np.concatenate(parts), "turn", pauses)


def _cut(u: Utterance, at: int, kind: str, sr: int) -> None:
    """The speaker stops at sample `at` (absolute), with a 30 ms fade."""
    keep = max(int(0.2 * sr), at - u.start)
    if keep < u.audio.size:
        fade = min(keep, int(0.03 * sr))
        u.audio = u.audio[:keep].copy()
        u.audio[-fade:] *= np.linspace(1.0, 0.0, fade, dtype=np.float32)
        u.pauses = [(a, b) for a, b in u.pauses if b <= u.start + keep]
        u.kind = kind


def _backchannels(speakers, rng, n: int, turn: Utterance, cfg: GroupConfig, sr: int) -> list[Utterance]:
    """Listeners' backchannels under a turn, at its pauses when it has them, else at a random point in it."""
    out = []
    for q in (q for q in range(n) if q != turn.who):
        if rng.random() >= cfg.backchannels_per_turn / (n - 1):
            continue
        if turn.pauses and rng.random() < 0.7:
            a, _ = turn.pauses[int(rng.integers(len(turn.pauses)))]
            at = a + int(rng.uniform(0.05, 0.25) * sr)
        else:
            at = turn.start + int(rng.uniform(0.3, 0.8) * turn.audio.size)
        y = speakers.say(q, BACKCHANNELS[int(rng.integers(len(BACKCHANNELS)))])[: int(0.9 * sr)]
        out.append(Utterance(q, at, y, "backchannel", []))
    return out


def speak_group(speakers, rng, n: int, seconds: float, sr: int, cfg: GroupConfig = GroupConfig()):
    """The conversation, spoken: utterances (who, start, audio, kind) with their overlaps, in time order."""
    utts: list[Utterance] = []
    who, prev, t = int(rng.integers(n)), -1, int(0.5 * sr)
    while t < seconds * sr:
        k = int(rng.choice([1, 2, 3, 4], p=[0.45, 0.3, 0.15, 0.1]))
        turn = _say_turn(speakers, rng, who, t, [sentence(rng) for _ in range(k)], sr)
        utts.append(turn)
        end = turn.start + turn.audio.size
        prev, who = who, _next_speaker(rng, n, who, prev)
        r = rng.random()
        if who != prev and r < cfg.interrupt and turn.audio.size > 2 * sr:
            t = turn.start + int(rng.uniform(0.4, 0.8) * turn.audio.size)  # the next one cuts in
            _cut(turn, t + int(rng.uniform(*cfg.stop_after_s) * sr), "interrupted", sr)
        elif who != prev and r < cfg.interrupt + cfg.overlap_change:
            overlap = float(np.clip(rng.lognormal(np.log(cfg.overlap_median_s), 0.5), 0.1, 1.2))
            t = end - int(overlap * sr)  # starts before the last turn ends
        else:
            t = end + int((rng.uniform(1.2, 2.8) if rng.random() < 0.1 else rng.uniform(0.15, 0.7)) * sr)
            if who != prev and rng.random() < cfg.simultaneous / (1 - cfg.interrupt - cfg.overlap_change):
                # someone else starts at the same moment, and drops out
                rival = [q for q in range(n) if q not in (who, prev)] or [prev]
                q = rival[int(rng.integers(len(rival)))]
                u = _say_turn(speakers, rng, q, t + int(rng.uniform(-0.1, 0.1) * sr), [sentence(rng)], sr)
                _cut(u, u.start + int(rng.uniform(*cfg.stop_after_s) * sr), "dropped", sr)
                utts.append(u)
        utts += _backchannels(speakers, rng, n, turn, cfg, sr)  # under the turn as it was spoken (cut or not)
        t = max(t, turn.start + int(0.2 * sr))
    return sorted(utts, key=lambda u: (u.start, u.who))


def tracks_and_segments(utts: list[Utterance], n: int, sr: int, tail: int):
    """Each person's track (float32) and the segments (start, end, who; seconds), from the utterances."""
    total = max(u.start + u.audio.size for u in utts) + tail
    tracks = [np.zeros(total, np.float32) for _ in range(n)]
    segs = []
    for u in utts:
        tracks[u.who][u.start : u.start + u.audio.size] += u.audio
        segs.append((u.start / sr, (u.start + u.audio.size) / sr, u.who))
    return tracks, sorted(segs)


def overlap_stats(marking: np.ndarray, fps: int) -> dict:
    """The measures the plan is held to, on a marking [frames, n]: overlapped share of speaking time, overlaps
    per minute, and the share of changes of speaker (one marked run to the next by someone else) that overlap."""
    on = marking > 0.5
    talking = on.any(axis=1)
    both = on.sum(axis=1) >= 2
    starts = np.flatnonzero(np.diff(both.astype(np.int8)) == 1)
    minutes = marking.shape[0] / fps / 60
    runs = frame_runs(marking)
    changes = [(r, s) for r, s in zip(runs, runs[1:], strict=False) if r[2] != s[2]]
    return {
        "overlapShareOfSpeech": float(both.sum() / max(1, talking.sum())),
        "overlapsPerMinute": float(starts.size / minutes) if minutes else 0.0,
        "overlappingChanges": float(np.mean([s[0] < r[1] for r, s in changes])) if changes else 0.0,
    }
