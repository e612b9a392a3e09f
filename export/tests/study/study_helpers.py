"""A small study (synthetic stimuli) and a real server on loopback, for the study host's tests."""

from __future__ import annotations

import contextlib
import json
import os
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import httpx
import numpy as np
import soundfile as sf
import uvicorn

from s2m import paths
from s2m.study.conn import server_config
from s2m.study.db import Store
from s2m.study.server import make_app
from s2m.study.spec import make


def small_spec(
    folder: Path,
    *,
    clips=3,
    conditions=("A", "B", "C"),
    contrasts=(("A", "B"), ("A", "C")),
    trials=None,
    scale=3,
    prolific=False,
    timeout=60,
    attention=1,
    seed=7,
    identical=True,
    min_trial_seconds: float | None = 0,
    timed_out: str | None = None,
) -> dict:
    """A study of `clips` one-second clips of silence. min_trial_seconds defaults to 0 here (simulated participants
    answer at once; None: the product's default, the clip's length)."""
    folder.mkdir(parents=True, exist_ok=True)
    cl = []
    for k in range(clips):
        d = folder / "stimuli" / f"c{k + 1}"
        d.mkdir(parents=True, exist_ok=True)
        sf.write(d / "audio.wav", np.zeros(16000, np.float32), 16000)
        motion = {}
        for c in conditions:
            (d / f"{c}.f32").write_bytes(np.zeros((30, 132), "<f4").tobytes())
            motion[c] = f"stimuli/c{k + 1}/{c}.f32"
        cl.append(
            {
                "id": f"c{k + 1}",
                "frames": 30,
                "seconds": 1.0,
                "audio": f"stimuli/c{k + 1}/audio.wav",
                "motion": motion,
                "marking": [],
            }
        )
    spec = make(
        id="t-study",
        title="test",
        conditions=[{"id": c, "kind": "reference", "reference": "ground-truth", "label": c} for c in conditions],
        contrasts=[list(x) for x in contrasts],
        clips=cl,
        trials=trials,
        scale=scale,
        seed=seed,
        attention=attention,
        identical_pair=identical,
        recruitment={"mode": "prolific", "studyId": "a" * 24} if prolific else {"mode": "anonymous"},
        slot_timeout_minutes=timeout,
        codes={"success": "OKCODE", "screenout": "SCREENED", **({"timedOut": timed_out} if timed_out else {})},
        min_trial_seconds=min_trial_seconds,
    )
    (folder / "spec.json").write_text(json.dumps(spec))
    return spec


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def serving(spec: dict, folder: Path, db_url: str, header_seconds: float | None = None, **kw):
    """The app on a real uvicorn server in a thread, with serve's settings (s2m.study.conn.server_config); yields
    (base URL, store)."""
    store = Store(db_url)
    per_address, most = kw.pop("per_address", 64), kw.pop("max_connections", 2000)
    app = make_app(spec, folder, store, password=kw.pop("password", "pw"), **kw)
    store.app = app  # what a test inspects of the running app (its rate limiters)
    port = free_port()
    config = server_config(
        app, host="127.0.0.1", port=port, header_seconds=header_seconds, max_connections=most, per_address=per_address
    )
    server = uvicorn.Server(config)
    t = threading.Thread(target=server.run, daemon=True)
    t.start()
    for _ in range(200):
        if server.started:
            break
        time.sleep(0.02)
    try:
        yield f"http://127.0.0.1:{port}", store
    finally:
        server.should_exit = True
        t.join(10)
        store.engine.dispose()


def server_process(folder: Path, db_url: str, *extra: str) -> tuple[subprocess.Popen, str]:
    """`python -m s2m.study serve` itself, in its own process (a dummy page in folder/dist); returns it and its URL."""
    dist = folder / "dist"
    dist.mkdir(exist_ok=True)
    (dist / "study.html").write_text("<!doctype html><title>study</title>")
    env = {**os.environ, "S2M_STUDY_PASSWORD": "pw", "PYTHONPATH": str(paths.repo() / "export")}
    port = free_port()
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "s2m.study",
            "serve",
            str(folder),
            "--db",
            db_url,
            "--port",
            str(port),
            "--dist",
            str(dist),
            *extra,
        ],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
    )
    base = f"http://127.0.0.1:{port}"
    for _ in range(400):
        try:
            if httpx.get(f"{base}/api/study").status_code == 200:
                return proc, base
        except httpx.HTTPError:
            time.sleep(0.05)
    proc.kill()
    raise AssertionError(proc.stdout.read().decode())


class Participant:
    """A participant's client: the session token in its header, the page's origin on every request."""

    def __init__(self, base: str, client: httpx.Client | None = None):
        self.base = base
        self.http = client or httpx.Client(timeout=30)
        self.token: str | None = None
        self.state: dict | None = None

    def headers(self) -> dict:
        h = {"Origin": self.base}
        if self.token:
            h["X-Study-Token"] = self.token
        return h

    def start(self, prolific: dict | None = None) -> httpx.Response:
        r = self.http.post(
            f"{self.base}/api/session", json={"prolific": prolific} if prolific else {}, headers=self.headers()
        )
        if r.status_code == 201:
            self.token, self.state = r.json()["token"], r.json()["state"]
        return r

    def answer(self, trial: str, choice: str, **extra) -> httpx.Response:
        body = {
            "trial": trial,
            "choice": choice,
            "responseMs": 1234.0,
            "events": [{"type": "shown", "t": 0}, {"type": "play", "t": 10}, {"type": "ended", "t": 1010}],
            **extra,
        }
        return self.http.post(f"{self.base}/api/trials", json=body, headers=self.headers())

    def seen(self, store: Store) -> list[dict]:
        """This participant's schedule as the database stores it: what the person sees on the screen (which
        condition is on which side, what a check's note says), which the page is never sent as data."""
        return store.participant_by_token(self.token)["schedule"]

    def finish(self) -> httpx.Response:
        return self.http.post(f"{self.base}/api/finish", headers=self.headers())


def choose(trial: dict, prefer: str | None, rng: np.random.Generator, p: float = 0.7) -> str:
    """A simulated answer to a trial as the researcher's database stores it (what a person sees on the screen: the
    conditions on each side, a check's drawn instruction): the attention check as instructed; otherwise `prefer` (a
    condition's id) with probability p (of the decided answers), undecided 10 % of the time."""
    if trial["kind"] == "attention":
        return trial["expect"]
    if trial["kind"] == "sanity" or rng.random() < 0.1:
        return "undecided"
    if prefer in (trial["left"], trial["right"]):
        pick = prefer if rng.random() < p else (trial["right"] if trial["left"] == prefer else trial["left"])
    else:
        pick = trial["left"] if rng.random() < 0.5 else trial["right"]
    return "left" if pick == trial["left"] else "right"


def as_instructed(trial: dict, otherwise: str = "left") -> str:
    """The answer of a participant who reads an attention check's note (the stored trial's expect)."""
    return trial["expect"] if trial["kind"] == "attention" else otherwise
