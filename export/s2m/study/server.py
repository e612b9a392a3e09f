"""The study server (Starlette): the participant API, the page and its stimuli, and the researcher's views.

API (JSON; the session token in the X-Study-Token header, never in a URL):
  GET  /api/study            the public spec (no conditions, models or codes: s2m.study.blind)
  POST /api/session          {"prolific": {PROLIFIC_PID, STUDY_ID, SESSION_ID}} or {} (anonymous link) → 201
                             {token, state}; with a valid token header → 200 {state} (resume after a reload)
  GET  /api/state            schedule (conditions as tokens), answers so far, next trial
  POST /api/trials           one answer (contracts/study.json "submission"); the same body again → 200 duplicate
  POST /api/heartbeat        the open page is still there: the slot's silence starts again
  POST /api/finish           after the last trial → the completion (or screen-out) code and the redirect
  GET  /stimuli/<clip>/<token>.f32|.webm, /stimuli/<clip>/audio.*   the stimuli under their blinded names
  GET  /admin, /admin/export.csv, /admin/export.json, /admin/status.json, /admin/spec.json, /admin/stimuli/…
                             behind HTTP Basic (the password)
An expired session answers 410 {error, expired, code, redirect}. Every request passes the network edge first
(s2m.study.net): forwarded headers only from trusted proxies, and only the study's host names."""

from __future__ import annotations

import base64
import hmac
import secrets
import time
from pathlib import Path

from jsonschema import Draft202012Validator
from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.middleware import Middleware
from starlette.requests import Request
from starlette.responses import FileResponse, HTMLResponse, JSONResponse, PlainTextResponse, Response
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from s2m.study import export as export_mod
from s2m.study.blind import Blinding, study_key
from s2m.study.db import Conflict, Store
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
from s2m.study.net import HostGuard, ProxyHeaders, allowed_hosts, check_origin
from s2m.study.spec import min_trial_ms, study_contract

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
    """One study's participant API and researcher's views on a Store."""

    def __init__(self, spec, folder, store, *, password, rate_ip, rate_token, origins, body_seconds):
        c = study_contract()
        self.spec, self.folder, self.store, self.password, self.origins = spec, Path(folder), store, password, origins
        self.cap, self.header = c["limits"]["bodyBytes"], c["tokenHeader"]
        self.body_seconds = body_seconds or c["limits"]["bodySeconds"]
        self.submission = Draft202012Validator(c["submission"])
        self.allowed = set(c["scales"][str(spec["scale"])])
        self.ip_buckets = Buckets(*rate_ip) if rate_ip else None
        self.token_buckets = Buckets(*rate_token, capacity=20_000) if rate_token else None
        self.timeout = 60 * spec["slotTimeoutMinutes"]
        self.blind = Blinding(spec, study_key(self.folder))
        self.clips = {clip["id"]: clip for clip in spec["clips"]}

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
        ip = request.client.host if request.client else "?"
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
            return parse(raw)
        except BadBody as e:
            raise Problem(error(400, f"The request body cannot be read: {e}.")) from None

    async def participant(self, request: Request) -> dict:
        """The session of the token header: checked (shape, then the database) before any per-session state is kept."""
        token = request.headers.get(self.header)
        if not token:
            raise Problem(error(401, f"The session token is missing (the {self.header} header)."))
        self.limit_address(request)
        p = await run_in_threadpool(self.store.participant_by_token, token) if TOKEN.fullmatch(token) else None
        if p is None or p["study"] != self.spec["id"]:
            raise Problem(error(401, "The session token is not valid for this study."))
        if self.token_buckets is not None and not self.token_buckets.allow(p["id"]):
            raise Problem(
                error(429, "Too many requests from this participant; wait a few seconds.", **{"Retry-After": "5"})
            )
        if p["status"] == "active" and time.time() - p["last_seen"] > self.timeout:
            await run_in_threadpool(self.store.finish, p["id"], "expired", None)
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
            return JSONResponse(
                {"state": self.state(p, await run_in_threadpool(self.store.answered, p["id"]))}, headers=NO_STORE
            )
        self.limit_address(request)
        body = await self.body(request)
        if not isinstance(body, dict):
            return error(422, "The session request must be a JSON object.")
        pid, prolific = self.recruit(body.get("prolific"))
        token = secrets.token_urlsafe(32)
        try:
            p = await run_in_threadpool(
                self.store.create_participant,
                self.spec,
                pid=pid,
                mode=self.spec["recruitment"]["mode"],
                token=token,
                prolific=prolific,
                ua=request.headers.get("user-agent", ""),
            )
        except Conflict:
            return error(
                409,
                "This Prolific ID has already started the study in another session; continue in "
                "the browser where you started it (your answers there are kept).",
            )
        return JSONResponse({"token": token, "state": self.state(p, {})}, status_code=201, headers=NO_STORE)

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
        return JSONResponse(
            {"state": self.state(p, await run_in_threadpool(self.store.answered, p["id"]))}, headers=NO_STORE
        )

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
        outcome = await run_in_threadpool(self.store.save_response, p["id"], body, least)
        if outcome == "closed":
            return error(409, "This participation is finished; no more answers are taken.")
        if outcome == "conflict":
            return error(409, f"Trial {body['trial']} was already answered differently; answers are not changed.")
        return JSONResponse({"stored": outcome == "stored", "duplicate": outcome == "duplicate"}, headers=NO_STORE)

    async def post_heartbeat(self, request: Request) -> Response:
        p = await self.participant(request)
        self.same_origin(request)
        if p["status"] == "active":
            await run_in_threadpool(self.store.touch, p["id"])
        return JSONResponse({"status": p["status"]}, headers=NO_STORE)

    async def post_finish(self, request: Request) -> Response:
        p = await self.participant(request)
        self.same_origin(request)
        answered = await run_in_threadpool(self.store.answered, p["id"])
        missing = [t["id"] for t in p["schedule"] if t["id"] not in answered]
        if missing:
            return error(409, f"{len(missing)} trial(s) are not answered yet ({', '.join(missing[:5])}).")
        if p["status"] == "active":
            checks = [t for t in p["schedule"] if t["kind"] == "attention"]
            passed = all(side(answered[t["id"]]["choice"]) == t["expect"] for t in checks)
            status = "completed" if passed else "screened_out"
            code = self.spec["completion"]["success" if passed else "screenout"]
            await run_in_threadpool(self.store.finish, p["id"], status, code)
            p = await run_in_threadpool(self.store.participant_by_token, request.headers[self.header])
        redirect = self.spec["completion"].get("redirect", "").replace("{code}", p["code"] or "")
        return JSONResponse({"status": p["status"], "code": p["code"], "redirect": redirect or None}, headers=NO_STORE)

    async def stimulus(self, request: Request) -> Response:
        rel = self.blind.stimulus(f"{request.path_params['clip']}/{request.path_params['name']}")
        if rel is None:
            return error(404, "No such stimulus.")
        return FileResponse(self.folder / rel)

    # — the researcher's views —
    def admin_ok(self, request: Request) -> bool:
        auth = request.headers.get("authorization", "")
        if not auth.startswith("Basic "):
            return False
        try:
            _, _, given = base64.b64decode(auth[6:]).decode().partition(":")
        except (ValueError, UnicodeDecodeError):
            return False
        return hmac.compare_digest(given.encode(), self.password.encode())

    def admin(self, handler):
        async def wrapped(request: Request) -> Response:
            self.limit_address(request)
            if not self.admin_ok(request):
                return PlainTextResponse(
                    "The researcher's pages need the study password.",
                    status_code=401,
                    headers={**NO_STORE, "WWW-Authenticate": 'Basic realm="s2m study"'},
                )
            return await handler(request)

        return answers(wrapped)

    async def export_json(self, request: Request) -> Response:
        return JSONResponse(await run_in_threadpool(self.store.export, self.spec["id"]), headers=NO_STORE)

    async def export_csv(self, request: Request) -> Response:
        data = await run_in_threadpool(self.store.export, self.spec["id"])
        return PlainTextResponse(export_mod.tidy_csv(self.spec, data), media_type="text/csv", headers=NO_STORE)

    async def status(self) -> dict:
        return export_mod.status(self.spec, await run_in_threadpool(self.store.status, self.spec["id"]))

    async def status_json(self, request: Request) -> Response:
        return JSONResponse(await self.status(), headers=NO_STORE)

    async def dashboard(self, request: Request) -> Response:
        return HTMLResponse(export_mod.dashboard_html(self.spec, await self.status()), headers=NO_STORE)

    async def spec_json(self, request: Request) -> Response:
        """The whole spec, real condition ids and all (what `npm run study -- render` reads)."""
        return JSONResponse(self.spec, headers=NO_STORE)

    async def raw_stimulus(self, request: Request) -> Response:
        root = (self.folder / "stimuli").resolve()
        path = (root / request.path_params["path"]).resolve()
        if not path.is_relative_to(root) or not path.is_file():
            return error(404, "No such stimulus.")
        return FileResponse(path, headers=NO_STORE)

    def routes(self) -> list:
        a = answers
        return [
            Route("/api/study", a(self.get_study)),
            Route("/api/session", a(self.post_session), methods=["POST"]),
            Route("/api/state", a(self.get_state)),
            Route("/api/trials", a(self.post_trial), methods=["POST"]),
            Route("/api/heartbeat", a(self.post_heartbeat), methods=["POST"]),
            Route("/api/finish", a(self.post_finish), methods=["POST"]),
            Route("/stimuli/{clip}/{name}", self.stimulus),
            Route("/admin", self.admin(self.dashboard)),
            Route("/admin/export.json", self.admin(self.export_json)),
            Route("/admin/export.csv", self.admin(self.export_csv)),
            Route("/admin/status.json", self.admin(self.status_json)),
            Route("/admin/spec.json", self.admin(self.spec_json)),
            Route("/admin/stimuli/{path:path}", self.admin(self.raw_stimulus)),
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
    origins: tuple[str, ...] = (),
    trusted_proxies: tuple[str, ...] = (),
    body_seconds: float | None = None,
) -> Starlette:
    """The study's ASGI app. origins: the page's public origins (scheme://host[:port]); the server answers to their
    host names and loopback's. trusted_proxies: addresses or networks whose X-Forwarded-For/-Proto are believed.
    body_seconds: the time a client has to send a request's whole body (contracts/study.json limits)."""
    origins = tuple(check_origin(o) for o in origins)
    study = Study(
        spec,
        folder,
        store,
        password=password,
        rate_ip=rate_ip,
        rate_token=rate_token,
        origins=origins,
        body_seconds=body_seconds,
    )
    app = Starlette(
        routes=study.routes() + (page_routes(dist) if dist is not None else []),
        middleware=[
            Middleware(ProxyHeaders, trusted=tuple(trusted_proxies)),
            Middleware(HostGuard, hosts=allowed_hosts(origins)),
        ],
    )
    app.state.study = study
    return app
