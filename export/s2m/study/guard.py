"""What the study server checks before it reads a request: rate, size, time to send it, origin, the session token's
shape, and the Prolific parameters."""

from __future__ import annotations

import asyncio
import re
import threading
import time
from collections import OrderedDict

from s2m.study.spec import study_contract

TOKEN = re.compile(r"[A-Za-z0-9_-]{43}")  # secrets.token_urlsafe(32), what the server hands out


class Buckets:
    """Token buckets by key (an address, a participant): `rate` requests per second, bursts of `burst`.

    At most `capacity` keys are remembered, the least recently seen forgotten first (a forgotten key starts again
    with a full bucket), so no stream of new keys grows the server's memory."""

    def __init__(self, rate: float, burst: float, capacity: int = 50_000):
        self.rate, self.burst, self.capacity = rate, burst, capacity
        self.state: OrderedDict[object, tuple[float, float]] = OrderedDict()
        self.lock = threading.Lock()

    def __len__(self) -> int:
        return len(self.state)

    def allow(self, key: object) -> bool:
        now = time.monotonic()
        with self.lock:
            tokens, at = self.state.pop(key, (self.burst, now))
            tokens = min(self.burst, tokens + (now - at) * self.rate)
            ok = tokens >= 1
            self.state[key] = (tokens - 1 if ok else tokens, now)
            while len(self.state) > self.capacity:
                self.state.popitem(last=False)
            return ok


class Backoff:
    """Wrong passwords per account: after `free` failures in a row, one try per `spacing` seconds (10 a minute),
    the next one refused unchecked (so a guess costs the wait, whatever it is); a right password clears the count,
    and `forget` seconds of quiet forgive the failures."""

    def __init__(self, free: int = 5, spacing: float = 6.0, forget: float = 900.0):
        self.free, self.spacing, self.forget = free, spacing, forget
        self.state: dict[str, tuple[int, float]] = {}  # account → (failures in a row, time of the last try)
        self.lock = threading.Lock()
        self.clock = time.monotonic

    def wait(self, account: str) -> float:
        """Seconds before this account may try again (0: now); a try counts from here."""
        now = self.clock()
        with self.lock:
            fails, last = self.state.get(account, (0, 0.0))
            if fails and now - last > self.forget:
                fails = 0
            left = self.spacing - (now - last) if fails >= self.free else 0.0
            if left > 0:
                return left
            self.state[account] = (fails, now)
            return 0.0

    def failed(self, account: str) -> int:
        with self.lock:
            fails, last = self.state.get(account, (0, self.clock()))
            self.state[account] = (fails + 1, last)
            return fails + 1

    def succeeded(self, account: str) -> None:
        with self.lock:
            self.state.pop(account, None)


class BodyTooLarge(Exception):
    pass


class BodyTooSlow(Exception):
    pass


async def read_capped(request, cap: int, seconds: float) -> bytes:
    """The request body, refusing more than cap bytes (whether or not Content-Length says so) and a body not
    wholly received within `seconds`."""
    declared = request.headers.get("content-length")
    if declared is not None and declared.isdigit() and int(declared) > cap:
        raise BodyTooLarge()

    async def read() -> bytes:
        chunks, n = [], 0
        async for chunk in request.stream():
            n += len(chunk)
            if n > cap:
                raise BodyTooLarge()
            chunks.append(chunk)
        return b"".join(chunks)

    try:
        return await asyncio.wait_for(read(), seconds)
    except TimeoutError:
        raise BodyTooSlow() from None


def origin_problem(request, origins: tuple[str, ...] = ()) -> str | None:
    """Why a state-changing request is refused as not coming from the study's page, or None.

    The page's origin is the server's own (scheme and Host; the Host is one the server answers to, checked for
    every request) or one the researcher listed with --origin."""
    origin = request.headers.get("origin")
    if origin is None:
        return "Requests must come from the study's own page (the Origin header is missing)."
    own = f"{request.url.scheme}://{request.headers.get('host', '')}"
    if origin == own or origin in origins:
        return None
    if origin.partition("://")[2] == own.partition("://")[2]:
        return (
            f"The page's origin {origin} differs from this server's {own} only in its scheme: behind an HTTPS proxy, "
            "have the proxy send X-Forwarded-Proto and start the server with --trusted-proxy (the proxy's address), "
            f"or list the origin: --origin {origin}."
        )
    return f"Requests must come from the study's own page; {origin} is not one of its origins."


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
