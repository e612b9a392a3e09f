"""What the study server checks before it reads a request: rate, size, origin, and the Prolific parameters."""

from __future__ import annotations

import re
import threading
import time

from .spec import study_contract


class Buckets:
    """Token buckets by key (an IP, a session token): `rate` requests per second, bursts of `burst`."""

    def __init__(self, rate: float, burst: float):
        self.rate, self.burst = rate, burst
        self.state: dict[str, tuple[float, float]] = {}
        self.lock = threading.Lock()

    def allow(self, key: str) -> bool:
        now = time.monotonic()
        with self.lock:
            tokens, at = self.state.get(key, (self.burst, now))
            tokens = min(self.burst, tokens + (now - at) * self.rate)
            ok = tokens >= 1
            self.state[key] = (tokens - 1 if ok else tokens, now)
            if len(self.state) > 100_000:  # forget keys idle long enough to be full again
                full = [k for k, (t, a) in self.state.items() if t + (now - a) * self.rate >= self.burst]
                for k in full:
                    del self.state[k]
            return ok


class BodyTooLarge(Exception):
    pass


async def read_capped(request, cap: int) -> bytes:
    """The request body, refusing more than cap bytes whether or not Content-Length says so."""
    declared = request.headers.get("content-length")
    if declared is not None and declared.isdigit() and int(declared) > cap:
        raise BodyTooLarge()
    chunks, n = [], 0
    async for chunk in request.stream():
        n += len(chunk)
        if n > cap:
            raise BodyTooLarge()
        chunks.append(chunk)
    return b"".join(chunks)


def same_origin(request, extra: tuple[str, ...] = ()) -> bool:
    """A state-changing request must come from a page of this server (or an origin the researcher named)."""
    origin = request.headers.get("origin")
    if origin is None:
        return False
    own = f"{request.url.scheme}://{request.headers.get('host', '')}"
    return origin == own or origin in extra


PROLIFIC_KEYS = ("PROLIFIC_PID", "STUDY_ID", "SESSION_ID")


def prolific_problem(params: dict, spec: dict) -> str | None:
    """Why these Prolific parameters are refused, or None."""
    pattern = re.compile(study_contract()["prolificIdPattern"])
    for k in PROLIFIC_KEYS:
        v = params.get(k)
        if not isinstance(v, str) or not pattern.fullmatch(v):
            return f"{k} must be Prolific's 24-character lower-case hexadecimal id (open the study from Prolific)"
    want = spec["recruitment"].get("studyId")
    if want and params["STUDY_ID"] != want:
        return "STUDY_ID is not this study's Prolific id (open the study from its Prolific page)"
    return None
