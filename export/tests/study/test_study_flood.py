"""Attacks on the study server's edge, each replayed on
loopback with capped counts and times: one address holding a thousand half-open connections, a bound address the
Host check refused, a 100 KB head in one write, a locked or full database, and stimulus downloads without limit."""

import contextlib
import re
import selectors
import socket
import sqlite3
import subprocess
import sys
import threading
import time
from pathlib import Path

import httpx
import pytest
from sqlalchemy import create_engine, event, text
from study_helpers import Participant, free_port, serving, small_spec

from s2m import paths
from s2m.study.conn import HEAD_BYTES


def raw(host: str, port: int, data: bytes = b"", source: str | None = None) -> socket.socket:
    s = socket.create_connection((host, port), source_address=(source, 0) if source else None)
    if data:
        s.sendall(data)
    return s


def answer_of(s: socket.socket, seconds: float = 3) -> bytes:
    s.settimeout(seconds)
    out = b""
    with contextlib.suppress(TimeoutError, ConnectionResetError):
        while chunk := s.recv(65536):
            out += chunk
    return out


# — 3: one address starved everyone with half-open connections —


class HalfOpenFlood:
    """`n` connections from `source` that send half a request head and are reopened as soon as they are closed."""

    def __init__(self, port: int, source: str, n: int):
        self.port, self.source, self.n = port, source, n
        self.stop = threading.Event()
        self.opened = 0
        self.thread = threading.Thread(target=self.run, daemon=True)

    def open(self, sel: selectors.BaseSelector) -> None:
        try:
            s = raw("127.0.0.1", self.port, b"GET /api/study HTTP/1.1\r\nHost: 127.0.0.1\r\n", self.source)
        except OSError:
            return
        s.setblocking(False)
        sel.register(s, selectors.EVENT_READ)
        self.opened += 1

    def run(self) -> None:
        sel = selectors.DefaultSelector()
        for _ in range(self.n):
            self.open(sel)
        while not self.stop.is_set():
            for key, _ in sel.select(timeout=0.05):
                s = key.fileobj
                try:
                    data = s.recv(4096)
                except OSError:
                    data = b""
                if not data or data.startswith(b"HTTP/1.1 503"):  # closed or refused: open another
                    sel.unregister(s)
                    s.close()
                    self.open(sel)
                    time.sleep(0.002)  # an attacker's loop, not a busy loop on two shared cores
        for key in list(sel.get_map().values()):
            key.fileobj.close()


def test_a_thousand_half_open_connections_from_one_address_leave_another_served(tmp_path):
    spec = small_spec(tmp_path / "s")
    db = f"sqlite:///{tmp_path / 'db.sqlite'}"
    # serve's default of 1,000 connections in all: the flood alone would fill it without a cap per address
    with serving(spec, tmp_path / "s", db, rate_ip=None, rate_files=None, max_connections=1000) as (base, _):
        port = int(base.rsplit(":", 1)[1])
        flood = HalfOpenFlood(port, "127.0.0.2", 1000)
        flood.thread.start()
        time.sleep(1.0)
        codes = []
        with httpx.Client(timeout=10) as http:  # the other address: 127.0.0.1
            t_end = time.monotonic() + 4
            while time.monotonic() < t_end:
                codes.append(http.get(f"{base}/api/study", headers={"Connection": "close"}).status_code)
        flood.stop.set()
        flood.thread.join(10)
    print(f"flood: {flood.opened} connections opened from 127.0.0.2; other address {len(codes)} requests")
    assert flood.opened >= 1000
    assert codes.count(200) / len(codes) >= 0.99, codes


def test_connections_over_a_cap_get_503_with_retry_after(tmp_path):
    spec = small_spec(tmp_path / "s")
    with serving(spec, tmp_path / "s", f"sqlite:///{tmp_path / 'db.sqlite'}", per_address=5) as (base, _):
        port = int(base.rsplit(":", 1)[1])
        held = [raw("127.0.0.1", port, source="127.0.0.3") for _ in range(5)]
        time.sleep(0.2)
        over = raw("127.0.0.1", port, source="127.0.0.3")
        got = answer_of(over)
        assert got.startswith(b"HTTP/1.1 503") and b"Retry-After: 10" in got and b"at most 5" in got
        assert httpx.get(f"{base}/api/study").status_code == 200  # another address is not counted with it
        for s in held + [over]:
            s.close()
        time.sleep(0.2)
        assert answer_of(raw("127.0.0.1", port, b"GET /api/study HTTP/1.1\r\nHost: x\r\n\r\n", "127.0.0.3"), 2)


# — 7: a bound loopback address was refused by the Host check —


def serve_process(folder: Path, *args: str) -> tuple[subprocess.Popen, str]:
    """`python -m s2m.study serve` with args; returns it and the participant URL it printed."""
    dist = folder / "dist"
    dist.mkdir(exist_ok=True)
    (dist / "study.html").write_text("<!doctype html><title>study</title>")
    env = {"S2M_STUDY_PASSWORD": "pw", "PYTHONPATH": str(paths.repo() / "export"), "PATH": "/usr/bin:/bin"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "s2m.study", "serve", str(folder), "--dist", str(dist), *args],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    line = proc.stdout.readline()
    m = re.search(r"participants at (\S+)/study\.html", line)
    if not m:
        proc.kill()
        raise AssertionError(line + proc.stdout.read())
    return proc, m.group(1)


def test_serve_answers_on_the_address_it_is_bound_to(tmp_path):
    small_spec(tmp_path / "s")
    port = free_port()
    proc, url = serve_process(tmp_path / "s", "--host", "127.0.0.3", "--port", str(port))
    try:
        assert url == f"http://127.0.0.3:{port}"
        for _ in range(100):
            with contextlib.suppress(httpx.HTTPError):
                r = httpx.get(f"{url}/api/study")
                break
            time.sleep(0.05)
        assert r.status_code == 200, r.text
        p = Participant(url)
        assert p.start().status_code == 201  # its own origin takes answers too
        assert httpx.get(f"{url}/api/study", headers={"Host": "evil.example"}).status_code == 421
    finally:
        proc.kill()
        proc.wait()


def test_a_wildcard_bind_prints_the_origin_it_answers_to(tmp_path):
    small_spec(tmp_path / "s")
    port = free_port()
    origin = f"http://study.example.org:{port}"
    proc, url = serve_process(tmp_path / "s", "--host", "0.0.0.0", "--port", str(port), "--origin", origin)
    try:
        assert url == origin
    finally:
        proc.kill()
        proc.wait()


# — 8: a 100 KB head in one write was answered —


@pytest.mark.parametrize("writes", [1, 40])
def test_a_head_over_16_kb_is_431_however_it_arrives(tmp_path, writes):
    spec = small_spec(tmp_path / "s")
    with serving(spec, tmp_path / "s", f"sqlite:///{tmp_path / 'db.sqlite'}") as (base, _):
        port = int(base.rsplit(":", 1)[1])
        head = f"GET /api/study HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nX-Pad: {'a' * 100_000}\r\n\r\n".encode()
        s = raw("127.0.0.1", port)
        step = -(-len(head) // writes)
        with contextlib.suppress(OSError):
            for k in range(0, len(head), step):
                s.sendall(head[k : k + step])
        got = answer_of(s)
        assert got.startswith(b"HTTP/1.1 431"), got[:100]
        assert str(HEAD_BYTES).encode() in got
        fits = f"GET /api/study HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nX-Pad: {'a' * 8000}\r\n\r\n".encode()
        assert answer_of(raw("127.0.0.1", port, fits), 2).startswith(b"HTTP/1.1 200")


# — 9: a locked or full database answered a plain 500 after 30 s —


@contextlib.contextmanager
def write_locked(url: str):
    """Another process's transaction holding the database's write lock (SQLite) or the tables (PostgreSQL)."""
    if url.startswith("sqlite"):
        c = sqlite3.connect(url.removeprefix("sqlite:///"), isolation_level=None)
        c.execute("BEGIN IMMEDIATE")
        c.execute("UPDATE participants SET last_seen = last_seen")
        try:
            yield
        finally:
            c.execute("ROLLBACK")
            c.close()
    else:
        e = create_engine(url)
        with e.connect() as c:
            c.execute(text("LOCK TABLE participants, responses IN ACCESS EXCLUSIVE MODE"))
            try:
                yield
            finally:
                c.rollback()
        e.dispose()


def test_a_locked_database_answers_503_in_seconds_and_loses_nothing(tmp_path, study_db):
    spec = small_spec(tmp_path / "s")
    with serving(spec, tmp_path / "s", study_db, rate_ip=None) as (base, store):
        p = Participant(base)
        p.start()
        first = p.state["schedule"][0]["id"]
        with write_locked(study_db):
            t0 = time.perf_counter()
            r = p.answer(first, "left")
            waited = time.perf_counter() - t0
            fresh = Participant(base).start()
        print(f"\nlocked {study_db.split(':')[0]}: 503 after {waited:.2f} s")
        assert r.status_code == 503 and r.headers["Retry-After"] == "3", r.text
        assert "busy" in r.json()["error"] and waited <= 5, waited
        assert fresh.status_code == 503 and fresh.headers["content-type"] == "application/json"
        again = p.answer(first, "left")  # the page sends it again
        assert again.status_code == 200 and again.json()["stored"] is True
        assert list(store.answered(store.participant_by_token(p.token)["id"])) == [first]


def test_a_full_disk_answers_503_and_the_answer_is_stored_once_there_is_room(tmp_path):
    spec = small_spec(tmp_path / "s")
    url = f"sqlite:///{tmp_path / 'db.sqlite'}"
    with serving(spec, tmp_path / "s", url, rate_ip=None) as (base, store):
        p = Participant(base)
        p.start()
        first = p.state["schedule"][0]["id"]
        full = {"on": True}

        @event.listens_for(store.engine, "connect")
        def no_room(conn, _):  # SQLite's own "database or disk is full", at the file's present size
            if full["on"]:
                pages = conn.execute("PRAGMA page_count").fetchone()[0]
                conn.execute(f"PRAGMA max_page_count = {pages}")

        store.engine.dispose()
        big = "x" * 1900
        results = [p.answer(t["id"], "left", comment=big).status_code for t in p.state["schedule"]]
        assert 503 in results, results
        full["on"] = False
        store.engine.dispose()
        kept = {t for t, code in zip((t["id"] for t in p.state["schedule"]), results, strict=True) if code == 200}
        pk = store.participant_by_token(p.token)["id"]
        assert set(store.answered(pk)) == kept  # every acknowledged answer, nothing else
        retry = [t["id"] for t, code in zip(p.state["schedule"], results, strict=True) if code == 503]
        assert all(p.answer(t, "left", comment=big).status_code == 200 for t in retry)
        assert first in store.answered(pk)


# — 10: stimuli and the page's files had no rate limit —


def test_stimulus_downloads_are_rate_limited_per_address(tmp_path):
    spec = small_spec(tmp_path / "s")
    (tmp_path / "dist").mkdir()
    (tmp_path / "dist" / "study.html").write_text("<!doctype html>")
    db = f"sqlite:///{tmp_path / 'db.sqlite'}"
    with serving(spec, tmp_path / "s", db, dist=tmp_path / "dist") as (base, _), httpx.Client() as http:
        codes = [http.get(f"{base}/stimuli/c1/audio.wav").status_code for _ in range(300)]
        assert codes[:200] == [200] * 200 and 429 in codes  # a generous burst, then the rate
        r = http.get(f"{base}/study.html")
        assert r.status_code == 429 and r.headers["Retry-After"] == "5"  # the page's files share the budget
        assert http.get(f"{base}/api/study").status_code == 200  # the API has its own
