"""What the participant page downloads: each clip's audio, each trial's two sides and its note under the trial's
own opaque names (s2m.study.blind), and the page's static files, all behind a per-address rate limit.

A side's file is served without ETag or Last-Modified (they derive from the file, so the two sides of the
identical pair would show equal ones), and a note is the same size for every trial (s2m.study.notes)."""

from __future__ import annotations

from collections import OrderedDict

from starlette.requests import Request
from starlette.responses import FileResponse, Response

from s2m.study.blind import serial_of
from s2m.study.guard import Buckets
from s2m.study.net import address_key, send_json
from s2m.study.notes import note_png


class PlainFile(FileResponse):
    """A file with its length only: no header tells two files' origins apart."""

    def set_stat_headers(self, stat_result) -> None:
        self.headers.setdefault("content-length", str(stat_result.st_size))


class Stimuli:
    def __init__(self, study, cache: int = 10_000):
        self.study = study
        self.schedules: OrderedDict[int, list[dict]] = OrderedDict()  # serial → schedule (fixed at assignment)
        self.cache = cache

    async def schedule(self, serial: int) -> list[dict] | None:
        if (sched := self.schedules.get(serial)) is not None:
            self.schedules.move_to_end(serial)
            return sched
        sched = await self.study.db(self.study.store.schedule_of, self.study.spec["id"], serial)
        if sched is not None:
            self.schedules[serial] = sched
            while len(self.schedules) > self.cache:
                self.schedules.popitem(last=False)
        return sched

    async def clip_audio(self, request: Request) -> Response:
        rel = self.study.blind.stimulus(f"{request.path_params['clip']}/{request.path_params['name']}")
        if rel is None:
            return self.study.refuse(404, "No such stimulus.")
        return FileResponse(self.study.folder / rel)

    async def trial_file(self, request: Request) -> Response:
        trial, name = request.path_params["trial"], request.path_params["name"]
        serial = serial_of(trial)
        sched = await self.schedule(serial) if serial is not None else None
        found = self.study.blind.trial_file(sched, trial, name) if sched else None
        if found is None:
            return self.study.refuse(404, "No such stimulus.")
        t, side, ext = found
        if side == "note":
            expect = t.get("expect") if t["kind"] == "attention" else None
            png = note_png(self.study.blind.token(trial, "note"), expect)
            return Response(png, media_type="image/png", headers={"Cache-Control": "private, max-age=86400"})
        rel = self.study.blind.condition_file(t, side, ext)
        if rel is None:
            return self.study.refuse(404, "No such stimulus.")
        return PlainFile(self.study.folder / rel, media_type="video/webm" if ext == "webm" else None)


class FileRate:
    """ASGI middleware: GETs of anything but the API and the researcher's pages (stimuli, the page's files) drawn
    from a per-address bucket; over it, 429 with Retry-After."""

    def __init__(self, app, rate: tuple[float, float] | None):
        self.app, self.buckets = app, Buckets(*rate) if rate else None

    async def __call__(self, scope, receive, send):
        path = scope.get("path", "")
        if (
            self.buckets is not None
            and scope["type"] == "http"
            and not path.startswith(("/api/", "/admin"))
            and not self.buckets.allow(address_key((scope.get("client") or ("?",))[0]))
        ):
            await send_json(send, 429, "Too many downloads from this address; wait a few seconds.", Retry_After="5")
            return
        await self.app(scope, receive, send)
