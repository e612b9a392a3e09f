"""The researcher's views (HTTP Basic, the study's password): the dashboard, the exports, the whole spec and the
raw stimuli. Wrong passwords are slowed per account (s2m.study.guard.Backoff: after 5 in a row, one try per 6 s),
each logged with its address; the comparison is constant-time."""

from __future__ import annotations

import base64
import hmac
import logging
import math

from starlette.requests import Request
from starlette.responses import FileResponse, HTMLResponse, JSONResponse, PlainTextResponse, Response

from s2m.study import export as export_mod
from s2m.study.guard import Backoff

log = logging.getLogger("s2m.study")
ACCOUNT = "researcher"  # the one account: HTTP Basic's user name is not checked, the password is


class Admin:
    def __init__(self, study, password: str, backoff: Backoff | None = None):
        self.study, self.password = study, password
        self.backoff = backoff or Backoff()

    def password_ok(self, request: Request) -> bool:
        auth = request.headers.get("authorization", "")
        if not auth.startswith("Basic "):
            return False
        try:
            _, _, given = base64.b64decode(auth[6:]).decode().partition(":")
        except (ValueError, UnicodeDecodeError):
            return False
        return hmac.compare_digest(given.encode(), self.password.encode())

    def refused(self, request: Request) -> Response | None:
        """Why this request may not see the researcher's pages (a response), or None. Only a request that sends a
        password is a try (a browser's first request, without one, only asks for it)."""
        if not request.headers.get("authorization"):
            return self.challenge()
        wait = self.backoff.wait(ACCOUNT)
        if wait > 0:
            secs = math.ceil(wait)
            return self.study.refuse(
                429,
                f"Too many wrong passwords: after {self.backoff.free} in a row the researcher's pages take one try "
                f"per {self.backoff.spacing:g} s; try again in {secs} s.",
                **{"Retry-After": str(secs)},
            )
        if self.password_ok(request):
            self.backoff.succeeded(ACCOUNT)
            return None
        n = self.backoff.failed(ACCOUNT)
        ip = request.client.host if request.client else "?"
        log.warning("wrong study password from %s (%d in a row)", ip, n)
        return self.challenge()

    def challenge(self) -> Response:
        return PlainTextResponse(
            "The researcher's pages need the study password.",
            status_code=401,
            headers={**self.study.no_store, "WWW-Authenticate": 'Basic realm="s2m study"'},
        )

    def guarded(self, handler):
        async def wrapped(request: Request) -> Response:
            self.study.limit_address(request)
            if (no := self.refused(request)) is not None:
                return no
            return await handler(request)

        return self.study.answers(wrapped)

    async def export_json(self, request: Request) -> Response:
        data = await self.study.db(self.study.store.export, self.study.spec["id"])
        return JSONResponse(data, headers=self.study.no_store)

    async def export_csv(self, request: Request) -> Response:
        data = await self.study.db(self.study.store.export, self.study.spec["id"])
        body = export_mod.tidy_csv(self.study.spec, data)
        return PlainTextResponse(body, media_type="text/csv", headers=self.study.no_store)

    async def status(self) -> dict:
        return export_mod.status(self.study.spec, await self.study.db(self.study.store.status, self.study.spec["id"]))

    async def status_json(self, request: Request) -> Response:
        return JSONResponse(await self.status(), headers=self.study.no_store)

    async def dashboard(self, request: Request) -> Response:
        return HTMLResponse(
            export_mod.dashboard_html(self.study.spec, await self.status()), headers=self.study.no_store
        )

    async def spec_json(self, request: Request) -> Response:
        """The whole spec, real condition ids and all (what `npm run study -- render` reads)."""
        return JSONResponse(self.study.spec, headers=self.study.no_store)

    async def raw_stimulus(self, request: Request) -> Response:
        root = (self.study.folder / "stimuli").resolve()
        path = (root / request.path_params["path"]).resolve()
        if not path.is_relative_to(root) or not path.is_file():
            return self.study.refuse(404, "No such stimulus.")
        return FileResponse(path, headers=self.study.no_store)

    def routes(self) -> list[tuple[str, object]]:
        g = self.guarded
        return [
            ("/admin", g(self.dashboard)),
            ("/admin/export.json", g(self.export_json)),
            ("/admin/export.csv", g(self.export_csv)),
            ("/admin/status.json", g(self.status_json)),
            ("/admin/spec.json", g(self.spec_json)),
            ("/admin/stimuli/{path:path}", g(self.raw_stimulus)),
        ]
