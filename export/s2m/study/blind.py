"""Blinding: what the participant sees of the study names no condition or model.

Each condition is shown under an opaque token, HMAC-SHA256 of the study's id and the condition's id under a secret
that lives in the study folder (blind.key, made on first use, never served), so the tokens are the same in every
server process and every restart of one study, and differ between studies. The page gets the public spec (no
conditions, contrasts, labels, models, sources or codes; each clip's motion and videos keyed by token), schedules
whose left and right are tokens, and stimulus URLs stimuli/<clip>/<token>.f32|.webm; the researcher's spec.json,
database and exports keep the real ids.
"""

from __future__ import annotations

import hashlib
import hmac
import os
import secrets
from pathlib import Path, PurePosixPath

KEY_FILE = "blind.key"
PUBLIC_TRIAL = ("id", "kind", "clip", "left", "right", "expect")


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
        self.spec = spec
        self.token = {
            c["id"]: hmac.new(key, f"{spec['id']}:{c['id']}".encode(), hashlib.sha256).hexdigest()[:20]
            for c in spec["conditions"]
        }
        self.files = self._files()

    def _files(self) -> dict[str, str]:
        """Public stimulus path (under stimuli/) → the file's path in the study folder."""
        out = {}
        for clip in self.spec["clips"]:
            out[f"{clip['id']}/audio{PurePosixPath(clip['audio']).suffix}"] = clip["audio"]
            for kind, ext in (("motion", ".f32"), ("video", ".webm")):
                for cond, rel in clip.get(kind, {}).items():
                    out[f"{clip['id']}/{self.token[cond]}{ext}"] = rel
        return out

    def _urls(self, clip: dict, kind: str, ext: str) -> dict[str, str]:
        return {
            self.token[c]: f"stimuli/{clip['id']}/{self.token[c]}{ext}"
            for c in sorted(clip.get(kind, {}), key=lambda c: self.token[c])
        }

    def public_spec(self) -> dict:
        """What the participant page may see of the spec."""
        s = self.spec
        clips = []
        for clip in s["clips"]:
            c = {
                "id": clip["id"],
                "frames": clip["frames"],
                "seconds": clip["seconds"],
                "audio": f"stimuli/{clip['id']}/audio{PurePosixPath(clip['audio']).suffix}",
                "motion": self._urls(clip, "motion", ".f32"),
                "marking": clip["marking"],
            }
            if clip.get("video"):
                c["video"] = self._urls(clip, "video", ".webm")
            clips.append(c)
        return {
            "format": s["format"],
            "id": s["id"],
            "title": s.get("title", ""),
            "scale": s["scale"],
            "texts": s.get("texts", {}),
            "recruitment": {"mode": s["recruitment"]["mode"]},
            "checks": s.get("checks", {}),
            "display": s.get("display", {}),
            "stimuli": s.get("stimuli", "live"),
            "life": s.get("life", {}),
            "heartbeatSeconds": heartbeat_seconds(s),
            "clips": clips,
        }

    def schedule(self, sched: list[dict]) -> list[dict]:
        """A participant's schedule as the page sees it: conditions as tokens, no contrast or side bookkeeping."""
        out = []
        for t in sched:
            p = {k: t[k] for k in PUBLIC_TRIAL if k in t}
            p["left"], p["right"] = self.token[t["left"]], self.token[t["right"]]
            out.append(p)
        return out

    def stimulus(self, path: str) -> str | None:
        """The study folder's file behind a public stimulus path (clip/name), or None."""
        return self.files.get(path)


def heartbeat_seconds(spec: dict) -> int:
    """How often the open page tells the server it is there: every minute, or more often for short timeouts."""
    return max(5, min(60, int(60 * spec["slotTimeoutMinutes"] / 3)))
