"""Blinding: what the participant sees of the study names no condition or model, and tells no check from a pair.

Each trial's two sides and its note are shown under opaque tokens, HMAC-SHA256 of the study's id, the trial's id
and the side under a secret that lives in the study folder (blind.key, made on first use, never served): the same
in every server process and restart of one study, different in every trial, so no name tells which condition a
side shows, that the two sides of the identical pair are one condition, or which trial is an attention check
(every trial has a note image; only a check's says what to answer, s2m.study.notes; comparing the files' contents
is another matter, docs/study.md threat model). The page gets
the public spec (no conditions, contrasts, labels, models, sources or codes, no per-condition files), schedules of
{id, clip, left, right, note} and stimulus URLs stimuli/t/<trial>/<token>.f32|.webm|.png; the researcher's
spec.json, database and exports keep the real ids, kinds and expected answers.
"""

from __future__ import annotations

import hashlib
import hmac
import os
import re
import secrets
from pathlib import Path, PurePosixPath

KEY_FILE = "blind.key"
SIDES = ("left", "right", "note")
TRIAL_ID = re.compile(r"p([0-9]{1,7})t([0-9]{1,4})")  # schedule.trial_id


def study_key(folder: Path) -> bytes:
    """The study's blinding secret, made (readable by its owner only) the first time it is needed. It appears
    whole or not at all (written aside, then linked into place), so server processes starting together agree."""
    path = Path(folder) / KEY_FILE
    if not path.exists():
        aside = path.with_name(f".{KEY_FILE}.{secrets.token_hex(6)}")
        fd = os.open(aside, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        with os.fdopen(fd, "w") as f:
            f.write(secrets.token_hex(32) + "\n")
        try:
            os.link(aside, path)  # fails if another process linked its key first: that one is the study's
        except FileExistsError:
            pass
        finally:
            os.unlink(aside)
    key = path.read_text().strip()
    if len(key) < 32:
        raise ValueError(f"{path} is not a blinding key (delete it before the study starts and serve again)")
    return key.encode()


class Blinding:
    def __init__(self, spec: dict, key: bytes):
        self.spec, self.key = spec, key
        self.clips = {clip["id"]: clip for clip in spec["clips"]}
        self.audio = {
            f"{clip['id']}/audio{PurePosixPath(clip['audio']).suffix}": clip["audio"] for clip in spec["clips"]
        }

    def token(self, trial: str, side: str) -> str:
        """The opaque name of one side ('left', 'right') or of the note of a trial."""
        mac = hmac.new(self.key, f"{self.spec['id']}:{trial}:{side}".encode(), hashlib.sha256)
        return mac.hexdigest()[:24]

    def public_spec(self) -> dict:
        """What the participant page may see of the spec."""
        s = self.spec
        clips = [
            {
                "id": clip["id"],
                "frames": clip["frames"],
                "seconds": clip["seconds"],
                "audio": f"stimuli/{clip['id']}/audio{PurePosixPath(clip['audio']).suffix}",
                "marking": clip["marking"],
            }
            for clip in s["clips"]
        ]
        return {
            "format": s["format"],
            "id": s["id"],
            "title": s.get("title", ""),
            "scale": s["scale"],
            "texts": s.get("texts", {}),
            "recruitment": {"mode": s["recruitment"]["mode"]},
            "checks": {"audioCheck": s.get("checks", {}).get("audioCheck", False)},
            "display": s.get("display", {}),
            "stimuli": s.get("stimuli", "live"),
            "life": s.get("life", {}),
            "heartbeatSeconds": heartbeat_seconds(s),
            "clips": clips,
        }

    def schedule(self, sched: list[dict]) -> list[dict]:
        """A participant's schedule as the page sees it: every trial alike, {id, clip, left, right, note}, its
        three names opaque and its own (no kind, condition, expected answer, contrast or side bookkeeping)."""
        return [{"id": t["id"], "clip": t["clip"], **{k: self.token(t["id"], k) for k in SIDES}} for t in sched]

    def trial_file(self, sched: list[dict], trial: str, name: str) -> tuple[dict, str, str] | None:
        """What stimuli/t/<trial>/<name> of this participant's schedule shows: (the trial as stored, the side
        'left'|'right'|'note', the extension), or None when the name is not one of the trial's."""
        t = next((x for x in sched if x["id"] == trial), None)
        stem, dot, ext = name.partition(".")
        if t is None or not dot:
            return None
        side = next((k for k in SIDES if hmac.compare_digest(self.token(trial, k), stem)), None)
        if side is None or (side == "note") != (ext == "png") or ext not in ("f32", "webm", "png"):
            return None
        return t, side, ext

    def condition_file(self, trial: dict, side: str, ext: str) -> str | None:
        """The study folder's file of one side of a stored trial (motion .f32 or video .webm), or None."""
        kind = {"f32": "motion", "webm": "video"}[ext]
        return self.clips[trial["clip"]].get(kind, {}).get(trial[side])

    def stimulus(self, path: str) -> str | None:
        """The study folder's file behind a public clip path (clip/audio.ext), or None."""
        return self.audio.get(path)


def serial_of(trial: str) -> int | None:
    """The participant serial a trial id names (schedule.trial_id), or None for a malformed id."""
    m = TRIAL_ID.fullmatch(trial)
    return int(m.group(1)) if m else None


def heartbeat_seconds(spec: dict) -> int:
    """How often the open page tells the server it is there: every minute, or more often for short timeouts."""
    return max(5, min(60, int(60 * spec["slotTimeoutMinutes"] / 3)))
