"""Generate the synthetic conversation corpus.

    python -m s2m.data.synth [--out data/sessions] [--sessions 10] [--minutes 8 10] [--seed 0]
                             [--recipe espeak|varied|groups] [--quick]

Each session: interlocutors' turns of synthesized speech, and motion from the
rule-based behavior model (s2m.data.behavior). Three recipes:

* espeak (the default, the bundled model's corpus): eSpeak NG's formant voices,
  all male or all female by turns (like the paper's sessions), dry;
* varied: four engines (s2m.data.voices: eSpeak NG, Flite, Festival, Piper),
  male, female and mixed casts, each speaker with their own pitch, tempo and
  level, and the session's room and channel (s2m.data.augment: reverberation,
  noise, a telephone line), the mix at the level contract's target;
* groups: conversations of 2, 3, 4, 5 and 6 people by turns (GROUP_SIZES), mixed
  casts of eSpeak NG voices, dry, with overlapping speech: overlapping changes of
  speaker, interruptions, simultaneous starts and backchannels (s2m.data.groups,
  with the figures it is held to).

The espeak and varied sessions are three-person, one voice at a time. A session
folder holds mix.wav, p0.wav … p<n−1>.wav (16 kHz), marking.csv, motion.npy
[frames, 44·n] (degrees), events.json and session.json. Folders are
written under a temporary name and renamed when complete; existing complete
sessions are kept (resume). Reruns with the same arguments give identical files.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import sys
import time
from pathlib import Path

import numpy as np
import soundfile as sf
from tqdm import tqdm

from s2m import jsonfile
from s2m import paths
from s2m.data import augment, behavior, groups, portable
from s2m.data.atomic import write_atomic
from s2m.data.language import sentence
from s2m.data.voices import CASTS, ESPEAK_FEMALE, ESPEAK_MALE, Speakers, pick
from s2m.shared import contracts, features, level
from s2m.shared.audio import below_clipping, mix_tracks
from s2m.shared.labels import write_labels
from s2m.shared.marking import rasterize

REPO = paths.repo()
SR = features.SR

RECIPES = ("espeak", "varied", "groups")
GROUP_SIZES = (2, 3, 4, 5, 6)  # the groups recipe's sizes, by session index


def _espeak_voices(rng: np.random.Generator, female: bool) -> list[dict]:
    """eSpeak NG voices only (the app's sample conversation)."""
    pool = ESPEAK_FEMALE if female else ESPEAK_MALE
    pick = rng.choice(len(pool), 3, replace=False)
    return [
        {
            "voice": pool[i][0],
            "pitch": int(pool[i][1] + rng.integers(-4, 5)),
            "rate": int(rng.integers(150, 186)),
            "range": int(rng.integers(40, 75)),
        }
        for i in pick
    ]


def plan_turns(rng: np.random.Generator, seconds: float) -> list[dict]:
    """Turn-taking plan: who speaks, how many sentences, the gap before the turn."""
    turns, t, who, prev = [], 0.5, int(rng.integers(3)), -1
    while t < seconds:
        n = int(rng.choice([1, 2, 3, 4], p=[0.45, 0.3, 0.15, 0.1]))
        gap = float(rng.uniform(1.2, 2.8) if rng.random() < 0.1 else rng.uniform(0.15, 0.7))
        turns.append({"who": who, "sentences": [sentence(rng) for _ in range(n)], "gap": gap})
        t += gap + 2.2 * n
        # Next speaker: rarely the same after a pause; otherwise prefer the one who spoke before (a reply).
        if rng.random() < 0.08:
            nxt = who
        else:
            others = [q for q in range(3) if q != who]
            nxt = prev if prev in others and rng.random() < 0.6 else others[int(rng.integers(2))]
        prev, who = who, nxt
    return turns


def _speak(plan: list[dict], speakers: Speakers, rng, seconds: float):
    """The turns spoken, one voice at a time: each person's track (chunks at 16 kHz), the segments (start, end,
    who; seconds), and each person's pauses between their sentences (samples)."""
    tracks = [[] for _ in range(3)]
    segs, pauses = [], [[] for _ in range(3)]
    pos = 0  # samples at 16 kHz
    for turn in plan:
        gap = int(turn["gap"] * SR)
        for q in range(3):
            tracks[q].append(np.zeros(gap, np.float32))
        pos += gap
        start = pos
        for j, text in enumerate(turn["sentences"]):
            y = speakers.say(turn["who"], text)
            if j > 0:
                p = int(rng.uniform(0.2, 0.6) * SR)
                for q in range(3):
                    tracks[q].append(np.zeros(p, np.float32))
                pauses[turn["who"]].append((pos, pos + p))
                pos += p
            for q in range(3):
                tracks[q].append(y if q == turn["who"] else np.zeros_like(y))
            pos += y.size
        segs.append((start / SR, pos / SR, turn["who"]))
        if pos >= seconds * SR:
            break
    return tracks, segs, pauses


def frame(samples: int) -> int:
    """A sample index at 16 kHz → the nearest motion frame (30 fps)."""
    return int(round(samples * contracts.FPS / SR))


def _recorded(per: list[np.ndarray], voices: list[dict], room: augment.Room, rng) -> tuple[list, np.ndarray]:
    """Each speaker at their own level, and the mix their room and channel make of them, at the level contract's
    target (what the app feeds the model)."""
    per = [below_clipping(x * np.float32(10.0 ** (v["gain_db"] / 20.0))) for x, v in zip(per, voices)]
    mix, _ = level.normalize(augment.apply_room(per, room, rng))
    return per, below_clipping(mix)


def _write_session(out: Path, mix, per, segs, motion, events, info: dict) -> None:
    out.mkdir(parents=True)
    sf.write(out / "mix.wav", mix, SR, subtype="PCM_16")
    for q, track in enumerate(per):
        sf.write(out / f"p{q}.wav", track, SR, subtype="PCM_16")
    write_labels(out / "marking.csv", segs, csv=True)
    np.save(out / "motion.npy", motion)
    (out / "events.json").write_text(jsonfile.dumps(events))
    (out / "session.json").write_text(jsonfile.dumps(info, indent=1))


def render_session(idx: int, seed: int, seconds: float, cast: str, out: Path, augmented: bool = False) -> dict:
    """Synthesize one session into `out` (a fresh folder). Runs in its own process (eSpeak keeps state).
    augmented=False: the espeak recipe (eSpeak voices only, dry; also the app's sample conversation); True: the
    varied recipe."""
    if not augmented and cast not in ("male", "female"):
        raise ValueError(f"the espeak recipe's casts are male or female, not {cast!r} (mixed casts: the varied one)")
    rng = np.random.default_rng([seed, idx])
    if augmented:
        draw = np.random.default_rng([seed, idx, 1])  # the cast and the room: a stream of their own
        voices, room = pick(draw, cast), augment.draw_room(draw, idx)
    else:
        voices, room = _espeak_voices(rng, cast == "female"), None
    with Speakers(voices, seed * 1000 + idx) as speakers:
        tracks, segs, pauses = _speak(plan_turns(rng, seconds), speakers, rng, seconds)
    tail = int(0.5 * SR)
    dry = [np.concatenate(tr + [np.zeros(tail, np.float32)]) for tr in tracks]
    # one speaker at a time: the plain sum (scaled only if it would clip), or as their room records them
    per, mix = (dry, mix_tracks(dry)) if room is None else _recorded(dry, voices, room, draw)
    frames = features.frame_count(mix.size)
    marking = rasterize(segs, frames)
    # the behaviour model hears each talker before their level, room and channel
    energies = [behavior.energy_db(x, frames) for x in dry]

    turn_pauses = [[(frame(a), frame(b)) for a, b in pp] for pp in pauses]
    motion, events = behavior.generate(marking, energies, seed=int(rng.integers(2**31)), turn_pauses=turn_pauses)
    info = {
        "index": idx,
        "seed": seed,
        "seconds": mix.size / SR,
        "frames": frames,
        "recipe": "varied" if augmented else "espeak",
        "cast": cast,
        "voices": voices,
        "room": room.as_dict() if room else None,
        "turns": len(segs),
        "channels": contracts.all_channel_names(),
    }
    _write_session(out, mix, per, segs, motion, events, info)
    return info


def render_group_session(idx: int, seed: int, seconds: float, n: int, out: Path) -> dict:
    """Synthesize one session of the groups recipe into `out`: n people, overlaps, a mixed eSpeak cast, dry."""
    rng = np.random.default_rng([seed, idx, 2])  # a stream of its own: the other recipes' sessions are unchanged
    voices = groups.group_cast(rng, n)
    with Speakers(voices, seed * 1000 + idx) as speakers:
        utts = groups.speak_group(speakers, rng, n, seconds, SR)
    dry, segs = groups.tracks_and_segments(utts, n, SR, int(0.5 * SR))
    mix = mix_tracks(dry)
    frames = features.frame_count(mix.size)
    marking = rasterize(segs, frames, n)
    energies = [behavior.energy_db(x, frames) for x in dry]

    pauses = [[(frame(a), frame(b)) for u in utts if u.who == q for a, b in u.pauses] for q in range(n)]
    kinds = [[u.who, u.start / SR, (u.start + u.audio.size) / SR, u.kind] for u in utts]
    back = [(u.who, frame(u.start), frame(u.start + u.audio.size)) for u in utts if u.kind == "backchannel"]
    motion, events = behavior.generate(
        marking, energies, seed=int(rng.integers(2**31)), turn_pauses=pauses, backchannels=back
    )
    events["utterances"] = kinds
    info = {
        "index": idx,
        "seed": seed,
        "seconds": mix.size / SR,
        "frames": frames,
        "recipe": "groups",
        "people": n,
        "cast": "mixed",
        "voices": voices,
        "room": None,
        "turns": sum(k[3] != "backchannel" for k in kinds),
        "overlap": groups.overlap_stats(marking, contracts.FPS),
        "channels": [f"p{q}.{c}" for q in range(n) for c in contracts.channel_names()],
    }
    _write_session(out, mix, dry, segs, motion, events, info)
    return info


def _job(args):
    idx, seed, seconds, cast, recipe, final = args
    if recipe == "groups":
        n = GROUP_SIZES[idx % len(GROUP_SIZES)]
        return write_atomic(final, lambda tmp: render_group_session(idx, seed, seconds, n, tmp))
    varied = recipe == "varied"
    return write_atomic(final, lambda tmp: render_session(idx, seed, seconds, cast, tmp, augmented=varied))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m s2m.data.synth", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--out", type=Path, default=REPO / "data" / "sessions")
    ap.add_argument("--sessions", type=int, default=10)
    ap.add_argument("--minutes", type=float, nargs=2, default=(8.0, 10.0), metavar=("MIN", "MAX"))
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--recipe", choices=RECIPES, default="espeak", help="espeak: the bundled model's corpus")
    ap.add_argument("--quick", action="store_true", help="2 sessions of 40 s (tests)")
    a = ap.parse_args(argv)
    if a.quick:
        a.sessions, a.minutes = 2, (40 / 60, 40 / 60)
    rng = np.random.default_rng(a.seed)
    lengths = rng.uniform(a.minutes[0], a.minutes[1], a.sessions) * 60
    a.out.mkdir(parents=True, exist_ok=True)
    jobs = []
    for i in range(a.sessions):
        final = a.out / f"session{i:02d}"
        if (final / "session.json").exists():
            made = json.loads((final / "session.json").read_text()).get("recipe", "espeak")
            if made != a.recipe:
                raise SystemExit(
                    f"{final} was made with --recipe {made}, not {a.recipe}: use another --out, or remove it to remake it"
                )
            continue
        cast = {"varied": CASTS[i % 3], "groups": "mixed"}.get(a.recipe, "female" if i % 2 else "male")
        jobs.append((i, a.seed, float(lengths[i]), cast, a.recipe, final))
    t0 = time.time()
    if jobs:
        ctx = mp.get_context("spawn")
        with ctx.Pool(min(a.jobs, len(jobs)), maxtasksperchild=1) as pool:
            for info in tqdm(
                pool.imap_unordered(_job, jobs), total=len(jobs), desc="sessions", unit="session", file=sys.stdout
            ):
                tqdm.write(
                    f"session{info['index']:02d}: {info.get('people', 3)} people, {info['seconds']:.0f} s, "
                    f"{info['turns']} turns, {info['cast']}, "
                    + " / ".join(f"{v.get('engine', 'espeak')} {v['voice']}" for v in info["voices"])
                )
    print(f"{a.sessions} sessions in {a.out} ({len(a.sessions and jobs)} new) in {time.time() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    portable.reexec_pinned()  # the same bytes on every x86-64 machine
    raise SystemExit(main())
