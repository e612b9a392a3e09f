"""The study server (Starlette): the participant API, the page and its stimuli, and the researcher's views.

API (JSON; the session token in the X-Study-Token header, never in a URL):
  GET  /api/study            the public spec (no conditions, models or codes: s2m.study.blind)
  POST /api/session          {"prolific": {PROLIFIC_PID, STUDY_ID, SESSION_ID}} or {} (anonymous link) → 201
                             {token, state}; with a valid token header → 200 {state} (resume after a reload)
  GET  /api/state            schedule (conditions as tokens), answers so far, next trial
  POST /api/trials           one answer (contracts/study.json "submission"); the same body again → 200 duplicate
  POST /api/heartbeat        the open page is still there: the slot's silence starts again
  POST /api/finish           after the last trial → the completion (or screen-out) code and the redirect
  GET  /stimuli/t/<trial>/<token>.f32|.webm|.png, /stimuli/<clip>/audio.*   the stimuli under the trial's own
                             opaque names, and each clip's audio (s2m.study.stimuli)
  GET  /admin, /admin/export.csv, /admin/export.json, /admin/status.json, /admin/spec.json, /admin/stimuli/…
                             behind HTTP Basic (the password; s2m.study.admin)
An expired session answers 410 {error, expired, code, redirect}; a busy or full database 503 with Retry-After.
Attention checks are scored here, at /api/finish: nothing the page is sent says which trial is one or what it
expects (s2m.study.blind, s2m.study.notes). Every request passes the network edge first (s2m.study.net):
forwarded headers only from trusted proxies, only the study's host names, and the page's files rate-limited."""

from __future__ import annotations

import logging
import secrets
import time
from pathlib import Path

from jsonschema import Draft202012Validator
from sqlalchemy.exc import OperationalError
from sqlalchemy.exc import TimeoutError as PoolTimeout
from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.middleware import Middleware
from starlette.requests import Request
from starlette.responses import JSONResponse, Response
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from s2m.study.admin import Admin
from s2m.study.blind import Blinding, study_key
from s2m.study.db import Busy, Conflict, Store
from s2m.study.guard import (
    PROLIFIC_KEYS,
    TOKEN,
    BodyTooLarge,
    BodyTooSlow,
    Buckets,
    origin_problem,
    prolific_problem,
    read_capped,
)
from s2m.study.jsonbody import BadBody, parse
from s2m.study.net import HostGuard, ProxyHeaders, address_key, allowed_hosts, check_origin
from s2m.study.spec import min_trial_ms, study_contract
from s2m.study.stimuli import FileRate, Stimuli

log = logging.getLogger("s2m.study")
NO_STORE = {"Cache-Control": "no-store", "X-Content-Type-Options": "nosniff", "Referrer-Policy": "no-referrer"}


def error(status: int, message: str, **headers) -> JSONResponse:
    return JSONResponse({"error": message}, status_code=status, headers={**NO_STORE, **headers})


def side(choice: str) -> str:
    return "left" if choice.startswith("left") else "right" if choice.startswith("right") else "undecided"


class Problem(Exception):
    """A request refused: its response is ready."""

    def __init__(self, response: Response):
        self.response = response


def answers(handler):
    """A handler that may raise Problem: its response is the answer."""

    async def wrapped(request: Request) -> Response:
        try:
            return await handler(request)
        except Problem as p:
            return p.response

    return wrapped


class Study:
    """One study's participant API on a Store."""

    no_store = NO_STORE
    refuse = staticmethod(error)
    answers = staticmethod(answers)

    def __init__(self, spec, folder, store, *, rate_ip, rate_token, origins, body_seconds):
        c = study_contract()
        self.spec, self.folder, self.store, self.origins = spec, Path(folder), store, origins
        self.cap, self.header = c["limits"]["bodyBytes"], c["tokenHeader"]
        self.body_seconds = body_seconds or c["limits"]["bodySeconds"]
        self.submission = Draft202012Validator(c["submission"])
        self.allowed = set(c["scales"][str(spec["scale"])])
        self.ip_buckets = Buckets(*rate_ip) if rate_ip else None
        self.token_buckets = Buckets(*rate_token, capacity=20_000) if rate_token else None
        self.timeout = 60 * spec["slotTimeoutMinutes"]
        self.blind = Blinding(spec, study_key(self.folder))
        self.clips = {clip["id"]: clip for clip in spec["clips"]}

    async def db(self, fn, *args, **kw):
        """fn(*args) of the Store in a worker thread; a busy or full database is a 503 with Retry-After, at once."""
        try:
            return await run_in_threadpool(fn, *args, **kw)
        except (OperationalError, PoolTimeout, Busy) as e:
            log.warning("study database busy or failing: %s", str(e).splitlines()[0][:200] if str(e) else type(e))
            raise Problem(
                error(
                    503,
                    "The study's database is busy; nothing was lost, and the page sends this again in a few seconds.",
                    **{"Retry-After": "3"},
                )
            ) from None

    # — checks every participant request passes —
    def state(self, p: dict, answered: dict) -> dict:
        sched = p["schedule"]
        nxt = next((i for i, t in enumerate(sched) if t["id"] not in answered), len(sched))
        return {
            "participant": p["serial"],
            "status": p["status"],
            "schedule": self.blind.schedule(sched),
            "answered": {k: v["choice"] for k, v in answered.items()},
            "next": nxt,
            "total": len(sched),
        }

    def limit_address(self, request: Request) -> None:
        ip = address_key(request.client.host) if request.client else "?"
        if self.ip_buckets is not None and not self.ip_buckets.allow(ip):
            raise Problem(
                error(429, "Too many requests from this address; wait a few seconds.", **{"Retry-After": "5"})
            )

    def same_origin(self, request: Request) -> None:
        if (why := origin_problem(request, self.origins)) is not None:
            raise Problem(error(403, why))

    async def body(self, request: Request):
        """The request's JSON body, from the study's page, complete in time and within the limits."""
        self.same_origin(request)
        try:
            raw = await read_capped(request, self.cap, self.body_seconds)
        except BodyTooLarge:
            raise Problem(error(413, f"The request is larger than {self.cap} bytes.")) from None
        except BodyTooSlow:
            raise Problem(
                error(408, f"The request's body did not arrive within {self.body_seconds:g} s; send it again.")
            ) from None
        try:
            return await run_in_threadpool(parse, raw)  # off the event loop: other requests go on meanwhile
        except BadBody as e:
            raise Problem(error(400, f"The request body cannot be read: {e}.")) from None

    async def participant(self, request: Request) -> dict:
        """The session of the token header: checked (shape, then the database) before any per-session state is kept."""
        token = request.headers.get(self.header)
        if not token:
            raise Problem(error(401, f"The session token is missing (the {self.header} header)."))
        self.limit_address(request)
        p = await self.db(self.store.participant_by_token, token) if TOKEN.fullmatch(token) else None
        if p is None or p["study"] != self.spec["id"]:
            raise Problem(error(401, "The session token is not valid for this study."))
        if self.token_buckets is not None and not self.token_buckets.allow(p["id"]):
            raise Problem(
                error(429, "Too many requests from this participant; wait a few seconds.", **{"Retry-After": "5"})
            )
        if p["status"] == "active" and time.time() - p["last_seen"] > self.timeout:
            await self.db(self.store.finish, p["id"], "expired", None)
            p["status"] = "expired"
        if p["status"] == "expired":
            raise Problem(self.expired())
        return p

    def expired(self) -> JSONResponse:
        """The end of a session whose slot was released: the spec's timed-out code if it has one, and on Prolific
        what to do there; the page shows it as the study's end (no reload)."""
        code = self.spec["completion"].get("timedOut")
        message = (
            "Your visit expired after a long pause and its place was given to another participant. "
            "Thank you for your time."
        )
        if self.spec["recruitment"]["mode"] == "prolific":
            message += (
                " Enter the code below on Prolific."
                if code
                else " Please return your submission on Prolific (the study's page there has a Return button)."
            )
        redirect = self.spec["completion"].get("redirect", "").replace("{code}", code) if code else ""
        return JSONResponse(
            {"error": message, "expired": True, "code": code, "redirect": redirect or None},
            status_code=410,
            headers=NO_STORE,
        )

    # — the participant API —
    async def get_study(self, request: Request) -> Response:
        self.limit_address(request)
        return JSONResponse(self.blind.public_spec(), headers=NO_STORE)

    async def post_session(self, request: Request) -> Response:
        if request.headers.get(self.header):
            p = await self.participant(request)
            return JSONResponse({"state": self.state(p, await self.db(self.store.answered, p["id"]))}, headers=NO_STORE)
        self.limit_address(request)
        body = await self.body(request)
        if not isinstance(body, dict):
            return error(422, "The session request must be a JSON object.")
        pid, prolific = self.recruit(body.get("prolific"))
        token = secrets.token_urlsafe(32)
        try:
            p = await self.db(
                self.store.create_participant,
                self.spec,
                pid=pid,
                mode=self.spec["recruitment"]["mode"],
                token=token,
                prolific=prolific,
                ua=request.headers.get("user-agent", ""),
            )
        except Conflict:
            return await self.known(pid)
        return JSONResponse({"token": token, "state": self.state(p, {})}, status_code=201, headers=NO_STORE)

    async def known(self, pid: str) -> Response:
        """A new session for a Prolific ID that has one already: the timed-out page if that one expired (or has
        been silent past the timeout), else where its answers are."""
        p = await self.db(self.store.participant_by_pid, self.spec["id"], pid)
        if p is not None and p["status"] == "active" and time.time() - p["last_seen"] > self.timeout:
            await self.db(self.store.finish, p["id"], "expired", None)
            p["status"] = "expired"
        if p is not None and p["status"] == "expired":
            return self.expired()
        if p is not None and p["status"] != "active":
            return error(409, "This Prolific ID has already finished the study; thank you for taking part.")
        return error(
            409,
            "This Prolific ID has already started the study in another session; continue in "
            "the browser where you started it (your answers there are kept).",
        )

    def recruit(self, prolific) -> tuple[str, dict | None]:
        """The participant id and Prolific parameters of a new session (Prolific's, checked, or an anonymous one)."""
        if self.spec["recruitment"]["mode"] != "prolific":
            return f"anon-{secrets.token_hex(8)}", None
        if not isinstance(prolific, dict):
            raise Problem(
                error(422, "Open this study from Prolific: the link carries PROLIFIC_PID, STUDY_ID and SESSION_ID.")
            )
        if (why := prolific_problem(prolific, self.spec)) is not None:
            raise Problem(error(422, why))
        return prolific["PROLIFIC_PID"], {k: prolific[k] for k in PROLIFIC_KEYS}

    async def get_state(self, request: Request) -> Response:
        p = await self.participant(request)
        return JSONResponse({"state": self.state(p, await self.db(self.store.answered, p["id"]))}, headers=NO_STORE)

    async def post_trial(self, request: Request) -> Response:
        p = await self.participant(request)
        if p["status"] != "active":
            return error(409, "This participation is finished; no more answers are taken.")
        body = await self.body(request)
        problems = sorted(self.submission.iter_errors(body), key=lambda e: list(e.path))
        if problems:
            e = problems[0]
            where = "/".join(str(x) for x in e.path) or "body"
            return error(422, f"The answer is malformed at {where}: {e.message}")
        trial = next((t for t in p["schedule"] if t["id"] == body["trial"]), None)
        if trial is None:
            return error(403, f"Trial {body['trial']} is not in this participant's schedule.")
        if body["choice"] not in self.allowed:
            return error(422, f"{body['choice']!r} is not on this study's {self.spec['scale']}-level scale.")
        least = min_trial_ms(self.spec, self.clips[trial["clip"]])
        outcome = await self.db(self.store.save_response, p["id"], body, least)
        if outcome == "closed":
            return error(409, "This participation is finished; no more answers are taken.")
        if outcome == "conflict":
            return error(409, f"Trial {body['trial']} was already answered differently; answers are not changed.")
        return JSONResponse({"stored": outcome == "stored", "duplicate": outcome == "duplicate"}, headers=NO_STORE)

    async def post_heartbeat(self, request: Request) -> Response:
        p = await self.participant(request)
        self.same_origin(request)
        if p["status"] == "active":
            await self.db(self.store.touch, p["id"])
        return JSONResponse({"status": p["status"]}, headers=NO_STORE)

    async def post_finish(self, request: Request) -> Response:
        p = await self.participant(request)
        self.same_origin(request)
        answered = await self.db(self.store.answered, p["id"])
        missing = [t["id"] for t in p["schedule"] if t["id"] not in answered]
        if missing:
            return error(409, f"{len(missing)} trial(s) are not answered yet ({', '.join(missing[:5])}).")
        if p["status"] == "active":
            checks = [t for t in p["schedule"] if t["kind"] == "attention"]
            passed = all(side(answered[t["id"]]["choice"]) == t["expect"] for t in checks)
            status = "completed" if passed else "screened_out"
            code = self.spec["completion"]["success" if passed else "screenout"]
            await self.db(self.store.finish, p["id"], status, code)
            p = await self.db(self.store.participant_by_token, request.headers[self.header])
        redirect = self.spec["completion"].get("redirect", "").replace("{code}", p["code"] or "")
        return JSONResponse({"status": p["status"], "code": p["code"], "redirect": redirect or None}, headers=NO_STORE)

    def routes(self) -> list:
        a = answers
        return [
            Route("/api/study", a(self.get_study)),
            Route("/api/session", a(self.post_session), methods=["POST"]),
            Route("/api/state", a(self.get_state)),
            Route("/api/trials", a(self.post_trial), methods=["POST"]),
            Route("/api/heartbeat", a(self.post_heartbeat), methods=["POST"]),
            Route("/api/finish", a(self.post_finish), methods=["POST"]),
        ]


def page_routes(dist: Path) -> list:
    def to_page(r: Request) -> Response:
        return Response(
            status_code=307, headers={"Location": "/study.html" + ("?" + r.url.query if r.url.query else "")}
        )

    return [Route("/", to_page), Mount("/", StaticFiles(directory=dist, html=True), name="page")]


def make_app(
    spec: dict,
    folder: Path,
    store: Store,
    *,
    password: str,
    dist: Path | None = None,
    rate_ip: tuple[float, float] | None = (20, 120),
    rate_token: tuple[float, float] | None = (10, 40),
    rate_files: tuple[float, float] | None = (10, 200),
    origins: tuple[str, ...] = (),
    trusted_proxies: tuple[str, ...] = (),
    body_seconds: float | None = None,
    bind: str | None = None,
) -> Starlette:
    """The study's ASGI app. origins: the page's public origins (scheme://host[:port]); the server answers to their
    host names, loopback's and the address it is bound to (bind). trusted_proxies: addresses or networks whose
    X-Forwarded-For/-Proto are believed. rate_*: (requests per second, burst) per address for the API, per session,
    and for the stimuli and the page's files (None: no limit). body_seconds: the time a client has to send a
    request's whole body (contracts/study.json limits)."""
    origins = tuple(check_origin(o) for o in origins)
    study = Study(
        spec, folder, store, rate_ip=rate_ip, rate_token=rate_token, origins=origins, body_seconds=body_seconds
    )
    admin, stimuli = Admin(study, password), Stimuli(study)
    routes = study.routes() + [
        Route("/" + study_contract()["trialFile"], answers(stimuli.trial_file)),
        Route("/stimuli/{clip}/{name}", answers(stimuli.clip_audio)),
        *(Route(path, handler) for path, handler in admin.routes()),
    ]
    app = Starlette(
        routes=routes + (page_routes(dist) if dist is not None else []),
        middleware=[
            Middleware(ProxyHeaders, trusted=tuple(trusted_proxies)),
            Middleware(HostGuard, hosts=allowed_hosts(origins, bind)),
            Middleware(FileRate, rate=rate_files),
        ],
    )
    app.state.study, app.state.admin = study, admin
    return app
