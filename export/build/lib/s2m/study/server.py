"""The study server (Starlette): the participant API, the page and its stimuli, and the researcher's views.

API (JSON; the session token in the X-Study-Token header, never in a URL):
  GET  /api/study            the public spec (no completion codes)
  POST /api/session          {"prolific": {PROLIFIC_PID, STUDY_ID, SESSION_ID}} or {} (anonymous link) → 201
                             {token, state}; with a valid token header → 200 {state} (resume after a reload)
  GET  /api/state            schedule, answers so far, next trial
  POST /api/trials           one answer (contracts/study.json "submission"); the same body again → 200 duplicate
  POST /api/finish           after the last trial → the completion (or screen-out) code and the redirect
  GET  /admin, /admin/export.csv, /admin/export.json, /admin/status.json   behind HTTP Basic (the password)
"""

from __future__ import annotations

import base64
import hmac
import json
import secrets
import time
from pathlib import Path

from jsonschema import Draft202012Validator
from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.requests import Request
from starlette.responses import HTMLResponse, JSONResponse, PlainTextResponse, Response
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from . import export as export_mod
from .db import Conflict, Store
from .guard import PROLIFIC_KEYS, BodyTooLarge, Buckets, prolific_problem, read_capped, same_origin
from .spec import public, study_contract

NO_STORE = {"Cache-Control": "no-store", "X-Content-Type-Options": "nosniff", "Referrer-Policy": "no-referrer"}


def error(status: int, message: str, **headers) -> JSONResponse:
    return JSONResponse({"error": message}, status_code=status, headers={**NO_STORE, **headers})


def side(choice: str) -> str:
    return "left" if choice.startswith("left") else "right" if choice.startswith("right") else "undecided"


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
) -> Starlette:
    c = study_contract()
    cap = c["limits"]["bodyBytes"]
    header = c["tokenHeader"]
    submission = Draft202012Validator(c["submission"])
    allowed = set(c["scales"][str(spec["scale"])])
    ip_buckets = Buckets(*rate_ip) if rate_ip else None
    token_buckets = Buckets(*rate_token) if rate_token else None
    timeout = 60 * spec["slotTimeoutMinutes"]

    def state(p: dict, answered: dict) -> dict:
        sched = p["schedule"]
        nxt = next((i for i, t in enumerate(sched) if t["id"] not in answered), len(sched))
        return {
            "participant": p["serial"],
            "status": p["status"],
            "schedule": sched,
            "answered": {k: v["choice"] for k, v in answered.items()},
            "next": nxt,
            "total": len(sched),
        }

    async def limited(request: Request, token: str | None = None) -> Response | None:
        ip = request.client.host if request.client else "?"
        if ip_buckets and not ip_buckets.allow(ip):
            return error(429, "Too many requests from this address; wait a few seconds.", **{"Retry-After": "5"})
        if token and token_buckets and not token_buckets.allow(token):
            return error(429, "Too many requests in this session; wait a few seconds.", **{"Retry-After": "5"})
        return None

    async def body_json(request: Request):
        if not same_origin(request, origins):
            return None, error(403, "Requests must come from the study's own page (same origin).")
        try:
            raw = await read_capped(request, cap)
        except BodyTooLarge:
            return None, error(413, f"The request is larger than {cap} bytes.")
        try:
            return (json.loads(raw) if raw else {}), None
        except (json.JSONDecodeError, UnicodeDecodeError):
            return None, error(400, "The request body is not valid JSON.")

    async def participant(request: Request):
        token = request.headers.get(header)
        if not token:
            return None, None, error(401, f"The session token is missing (the {header} header).")
        if (r := await limited(request, token)) is not None:
            return None, None, r
        p = await run_in_threadpool(store.participant_by_token, token)
        if p is None or p["study"] != spec["id"]:
            return None, None, error(401, "The session token is not valid for this study.")
        if p["status"] == "active" and time.time() - p["last_seen"] > timeout:
            await run_in_threadpool(store.finish, p["id"], "expired", None)
            p["status"] = "expired"
        if p["status"] == "expired":
            return (
                None,
                None,
                error(
                    410,
                    "This session expired after a long pause and its place was given to "
                    "another participant. Thank you for your time.",
                ),
            )
        return p, token, None

    async def get_study(request: Request) -> Response:
        if (r := await limited(request)) is not None:
            return r
        return JSONResponse(public(spec), headers=NO_STORE)

    async def post_session(request: Request) -> Response:
        if request.headers.get(header):
            p, _, err = await participant(request)
            if err:
                return err
            return JSONResponse({"state": state(p, await run_in_threadpool(store.answered, p["id"]))}, headers=NO_STORE)
        if (r := await limited(request)) is not None:
            return r
        body, err = await body_json(request)
        if err:
            return err
        if not isinstance(body, dict):
            return error(422, "The session request must be a JSON object.")
        mode = spec["recruitment"]["mode"]
        prolific = body.get("prolific")
        if mode == "prolific":
            if not isinstance(prolific, dict) or (why := prolific_problem(prolific, spec)) is not None:
                return error(
                    422,
                    why
                    if isinstance(prolific, dict)
                    else "Open this study from Prolific: the link carries PROLIFIC_PID, STUDY_ID and SESSION_ID.",
                )
            pid = prolific["PROLIFIC_PID"]
            prolific = {k: prolific[k] for k in PROLIFIC_KEYS}
        else:
            pid, prolific = f"anon-{secrets.token_hex(8)}", None
        token = secrets.token_urlsafe(32)
        try:
            p = await run_in_threadpool(
                store.create_participant,
                spec,
                pid=pid,
                mode=mode,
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
        return JSONResponse({"token": token, "state": state(p, {})}, status_code=201, headers=NO_STORE)

    async def get_state(request: Request) -> Response:
        p, _, err = await participant(request)
        if err:
            return err
        return JSONResponse({"state": state(p, await run_in_threadpool(store.answered, p["id"]))}, headers=NO_STORE)

    async def post_trial(request: Request) -> Response:
        p, _, err = await participant(request)
        if err:
            return err
        if p["status"] != "active":
            return error(409, "This session is finished; no more answers are taken.")
        body, err = await body_json(request)
        if err:
            return err
        problems = sorted(submission.iter_errors(body), key=lambda e: list(e.path))
        if problems:
            e = problems[0]
            where = "/".join(str(x) for x in e.path) or "body"
            return error(422, f"The answer is malformed at {where}: {e.message}")
        trial = next((t for t in p["schedule"] if t["id"] == body["trial"]), None)
        if trial is None:
            return error(403, f"Trial {body['trial']} is not in this session's schedule.")
        if body["choice"] not in allowed:
            return error(422, f"{body['choice']!r} is not on this study's {spec['scale']}-level scale.")
        outcome = await run_in_threadpool(store.save_response, p["id"], body)
        if outcome == "conflict":
            return error(409, f"Trial {body['trial']} was already answered differently; answers are not changed.")
        return JSONResponse({"stored": outcome == "stored", "duplicate": outcome == "duplicate"}, headers=NO_STORE)

    async def post_finish(request: Request) -> Response:
        p, _, err = await participant(request)
        if err:
            return err
        if not same_origin(request, origins):
            return error(403, "Requests must come from the study's own page (same origin).")
        answered = await run_in_threadpool(store.answered, p["id"])
        missing = [t["id"] for t in p["schedule"] if t["id"] not in answered]
        if missing:
            return error(409, f"{len(missing)} trial(s) are not answered yet ({', '.join(missing[:5])}).")
        if p["status"] == "active":
            checks = [t for t in p["schedule"] if t["kind"] == "attention"]
            passed = all(side(answered[t["id"]]["choice"]) == t["expect"] for t in checks)
            status = "completed" if passed else "screened_out"
            code = spec["completion"]["success" if passed else "screenout"]
            await run_in_threadpool(store.finish, p["id"], status, code)
            p = await run_in_threadpool(store.participant_by_token, request.headers[header])
        redirect = spec["completion"].get("redirect", "").replace("{code}", p["code"] or "")
        return JSONResponse({"status": p["status"], "code": p["code"], "redirect": redirect or None}, headers=NO_STORE)

    def admin_ok(request: Request) -> bool:
        auth = request.headers.get("authorization", "")
        if not auth.startswith("Basic "):
            return False
        try:
            _, _, given = base64.b64decode(auth[6:]).decode().partition(":")
        except (ValueError, UnicodeDecodeError):
            return False
        return hmac.compare_digest(given.encode(), password.encode())

    def admin(handler):
        async def wrapped(request: Request) -> Response:
            if (r := await limited(request)) is not None:
                return r
            if not admin_ok(request):
                return PlainTextResponse(
                    "The researcher's pages need the study password.",
                    status_code=401,
                    headers={**NO_STORE, "WWW-Authenticate": 'Basic realm="s2m study"'},
                )
            return await handler(request)

        return wrapped

    async def export_json(request: Request) -> Response:
        data = await run_in_threadpool(store.export, spec["id"])
        return JSONResponse(data, headers=NO_STORE)

    async def export_csv(request: Request) -> Response:
        data = await run_in_threadpool(store.export, spec["id"])
        return PlainTextResponse(export_mod.tidy_csv(spec, data), media_type="text/csv", headers=NO_STORE)

    async def status_json(request: Request) -> Response:
        data = await run_in_threadpool(store.export, spec["id"])
        return JSONResponse(export_mod.status(spec, data), headers=NO_STORE)

    async def dashboard(request: Request) -> Response:
        data = await run_in_threadpool(store.export, spec["id"])
        return HTMLResponse(export_mod.dashboard_html(spec, export_mod.status(spec, data)), headers=NO_STORE)

    routes = [
        Route("/api/study", get_study),
        Route("/api/session", post_session, methods=["POST"]),
        Route("/api/state", get_state),
        Route("/api/trials", post_trial, methods=["POST"]),
        Route("/api/finish", post_finish, methods=["POST"]),
        Route("/admin", admin(dashboard)),
        Route("/admin/export.json", admin(export_json)),
        Route("/admin/export.csv", admin(export_csv)),
        Route("/admin/status.json", admin(status_json)),
        Mount("/stimuli", StaticFiles(directory=folder / "stimuli"), name="stimuli"),
    ]
    if dist is not None:
        routes.append(
            Route(
                "/",
                lambda r: Response(
                    status_code=307, headers={"Location": "/study.html" + ("?" + r.url.query if r.url.query else "")}
                ),
            )
        )
        routes.append(Mount("/", StaticFiles(directory=dist, html=True), name="page"))
    return Starlette(routes=routes)
