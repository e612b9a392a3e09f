"""The study server's network edge, through `serve`'s app and settings on loopback: forwarded headers only from a
trusted proxy, only the study's host names, the rate limiters' memory bounded, and slow or idle clients cut off.
Tests that reach the database run on SQLite and on PostgreSQL."""

import asyncio
import secrets
import socket
import time

import httpx
import pytest
from study_helpers import Participant, serving, small_spec

from s2m.study.__main__ import main
from s2m.study.guard import Buckets
from s2m.study.net import forwarded_client, hostname, networks


@pytest.fixture
def folder(tmp_path):
    small_spec(tmp_path / "s")
    return tmp_path / "s"


def spec_of(folder):
    import json

    return json.loads((folder / "spec.json").read_text())


# — 2: X-Forwarded-For —


def flood(base: str, headers_for) -> list[int]:
    with httpx.Client() as http:
        return [http.get(f"{base}/api/study", headers=headers_for(i)).status_code for i in range(40)]


def test_spoofed_forwarded_for_does_not_evade_the_address_limit(folder, tmp_path):
    url = f"sqlite:///{tmp_path / 'db.sqlite'}"
    spoof = {"X-Forwarded-For": None}

    def spoofed(i):
        return {**spoof, "X-Forwarded-For": f"198.51.100.{i}"}

    # no trusted proxy: the header is nobody's word
    with serving(spec_of(folder), folder, url, rate_ip=(5, 10)) as (base, _):
        assert 429 in flood(base, spoofed)
    # the proxy on loopback is trusted: a client's own entries come first, the proxy appends what it saw
    with serving(spec_of(folder), folder, url, rate_ip=(5, 10), trusted_proxies=("127.0.0.1",)) as (base, _):
        assert 429 in flood(base, lambda i: {"X-Forwarded-For": f"198.51.100.{i}, 203.0.113.7"})
        # distinct clients behind the proxy each have their own budget
        assert 429 not in flood(base, lambda i: {"X-Forwarded-For": f"203.0.113.{i + 10}"})
    # a trusted proxy elsewhere: this peer's headers are ignored
    with serving(spec_of(folder), folder, url, rate_ip=(5, 10), trusted_proxies=("10.0.0.1",)) as (base, _):
        assert 429 in flood(base, spoofed)


def test_the_forwarded_client_is_the_right_most_untrusted_hop():
    nets = networks(("127.0.0.1", "10.0.0.0/8"))
    assert forwarded_client("1.1.1.1, 203.0.113.7", nets) == "203.0.113.7"
    assert forwarded_client("1.1.1.1, 203.0.113.7, 10.1.2.3", nets) == "203.0.113.7"
    assert forwarded_client("10.0.0.5", nets) == "10.0.0.5"
    assert forwarded_client("", nets) is None


def test_x_forwarded_proto_counts_only_from_the_trusted_proxy(folder, study_db):
    spec = spec_of(folder)
    with serving(spec, folder, study_db, trusted_proxies=("127.0.0.1",)) as (base, _):
        host = base.removeprefix("http://")
        ok = httpx.post(
            f"{base}/api/session", json={}, headers={"Origin": f"https://{host}", "X-Forwarded-Proto": "https"}
        )
        assert ok.status_code == 201, ok.text
    with serving(spec, folder, study_db) as (base, _):
        host = base.removeprefix("http://")
        r = httpx.post(
            f"{base}/api/session", json={}, headers={"Origin": f"https://{host}", "X-Forwarded-Proto": "https"}
        )
        assert r.status_code == 403 and "X-Forwarded-Proto" in r.json()["error"] and "--origin" in r.json()["error"]


def test_serve_refuses_the_old_proxy_flag_and_a_public_bind_without_origin(folder, capsys):
    assert main(["serve", str(folder), "--behind-proxy"]) == 2
    assert "--trusted-proxy" in capsys.readouterr().err
    assert main(["serve", str(folder), "--host", "0.0.0.0"]) == 2
    assert "--origin" in capsys.readouterr().err
    assert main(["serve", str(folder), "--trusted-proxy", "not-an-address"]) == 2
    assert "not an IP address" in capsys.readouterr().err
    assert main(["serve", str(folder), "--origin", "study.example.org"]) == 2
    assert "scheme://host" in capsys.readouterr().err


# — 12: host names (DNS rebinding) and origins —


def test_only_the_studys_host_names_are_answered(folder, study_db):
    with serving(spec_of(folder), folder, study_db) as (base, _):
        port = base.rsplit(":", 1)[1]
        for bad in ("evil.example", f"evil.example:{port}", "127.0.0.1.nip.io", ""):
            r = httpx.get(f"{base}/api/study", headers={"Host": bad})
            assert r.status_code == 421, (bad, r.status_code)
            assert "--origin" in r.json()["error"]
            r = httpx.post(f"{base}/api/session", json={}, headers={"Host": bad, "Origin": f"http://{bad}"})
            assert r.status_code == 421
        for good in (f"localhost:{port}", f"127.0.0.1:{port}", f"[::1]:{port}", "LOCALHOST"):
            assert httpx.get(f"{base}/api/study", headers={"Host": good}).status_code == 200, good
        rebound = httpx.post(
            f"{base}/api/session",
            json={},
            headers={"Host": f"localhost:{port}", "Origin": f"http://evil.example:{port}"},
        )
        assert rebound.status_code == 403


def test_a_listed_origin_is_answered_and_takes_answers(folder, study_db):
    with serving(spec_of(folder), folder, study_db, origins=("https://study.example.org",)) as (base, store):
        h = {"Host": "study.example.org", "Origin": "https://study.example.org"}
        r = httpx.post(f"{base}/api/session", json={}, headers=h)  # no X-Forwarded-Proto: the listed origin counts
        assert r.status_code == 201, r.text
        assert httpx.get(f"{base}/api/study", headers={"Host": "other.example.org"}).status_code == 421


def test_host_names_are_compared_without_port_and_case():
    assert hostname("Study.Example.org:443") == "study.example.org"
    assert hostname("[::1]:8765") == "[::1]"
    assert hostname("localhost.") == "localhost"


# — 6: the per-session limiter —


def test_the_limiters_memory_is_bounded():
    b = Buckets(1, 2, capacity=1000)
    for k in range(10_000):
        b.allow(f"key-{k}")
    assert len(b) == 1000
    assert b.allow("key-9999") and not b.allow("key-9999")  # a recent key keeps its spent bucket
    assert b.allow("key-0") and b.allow("key-0")  # the oldest was forgotten: a full bucket again


async def asgi_get(app, path: str, headers: dict[str, str]) -> int:
    """One GET straight into the ASGI app (no sockets: thousands of them in seconds); its status."""
    scope = {
        "type": "http",
        "asgi": {"version": "3.0"},
        "http_version": "1.1",
        "method": "GET",
        "scheme": "http",
        "path": path,
        "raw_path": path.encode(),
        "query_string": b"",
        "root_path": "",
        "headers": [(b"host", b"127.0.0.1")] + [(k.lower().encode(), v.encode()) for k, v in headers.items()],
        "client": ("127.0.0.1", 50000),
        "server": ("127.0.0.1", 8765),
    }
    status = []

    async def receive():
        return {"type": "http.request", "body": b"", "more_body": False}

    async def send(message):
        if message["type"] == "http.response.start":
            status.append(message["status"])

    await app(scope, receive, send)
    return status[0]


async def forged_requests(app, n: int) -> list[int]:
    sem = asyncio.Semaphore(32)

    async def one(k: int) -> int:
        forged = secrets.token_urlsafe(32) if k % 2 else "x" * (100 + k % 4000)  # valid shape, or anything
        async with sem:
            return await asgi_get(app, "/api/state", {"X-Study-Token": forged})

    return await asyncio.gather(*[one(k) for k in range(n)])


def test_forged_tokens_leave_no_limiter_state(folder, study_db):
    with serving(spec_of(folder), folder, study_db, rate_ip=None, rate_token=(2, 5)) as (base, store):
        real = Participant(base)
        real.start()
        codes = asyncio.run(forged_requests(store.app, 2_000))
        assert set(codes) == {401}
        limiter = store.app.state.study.token_buckets
        assert len(limiter) <= 1  # the one real session at most; no forged token was remembered
        burst = [httpx.get(f"{base}/api/state", headers=real.headers()).status_code for _ in range(20)]
        assert 429 in burst  # the real session is still limited


# — 8: slow and idle clients —


def raw_request(base: str, head: str) -> socket.socket:
    host, port = base.removeprefix("http://").split(":")
    s = socket.create_connection((host, int(port)))
    s.sendall(head.encode())
    return s


def read_all(s: socket.socket, seconds: float) -> bytes:
    s.settimeout(seconds)
    out = b""
    try:
        while chunk := s.recv(4096):
            out += chunk
    except TimeoutError:
        pass
    return out


def test_a_trickled_body_is_refused_with_408(folder, study_db):
    with serving(spec_of(folder), folder, study_db, rate_ip=None, body_seconds=1) as (base, store):
        p = Participant(base)
        p.start()
        host = base.removeprefix("http://")
        for path, token in (("/api/session", ""), ("/api/trials", f"X-Study-Token: {p.token}\r\n")):
            s = raw_request(
                base,
                f"POST {path} HTTP/1.1\r\nHost: {host}\r\nOrigin: {base}\r\n{token}"
                "Content-Type: application/json\r\nContent-Length: 200\r\n\r\n",
            )
            t0 = time.monotonic()
            answer = b""
            for _ in range(40):  # a byte every 0.1 s: 4 s for a body the server gives 1 s
                try:
                    s.sendall(b" ")
                except OSError:
                    break
                s.settimeout(0.1)
                try:
                    answer += s.recv(4096)
                except TimeoutError:
                    continue
                if answer:
                    break
            answer += read_all(s, 0.5)
            s.close()
            assert answer.startswith(b"HTTP/1.1 408"), answer[:200]
            assert time.monotonic() - t0 < 3
            assert b"did not arrive within 1 s" in answer
        assert store.answered(1) == {}
        with store.engine.connect() as c:
            from sqlalchemy import text

            assert c.execute(text("select count(*) from participants")).scalar() == 1


def test_half_open_and_idle_connections_are_closed(folder, tmp_path):
    with serving(spec_of(folder), folder, f"sqlite:///{tmp_path / 'db.sqlite'}", header_seconds=1) as (base, _):
        host = base.removeprefix("http://")
        half = [raw_request(base, f"GET /api/study HTTP/1.1\r\nHost: {host}\r\n") for _ in range(30)]
        idle = [raw_request(base, "") for _ in range(10)]
        time.sleep(1.5)
        for s in half + idle:
            assert read_all(s, 2) == b""  # closed by the server, no request served
            s.close()
        assert httpx.get(f"{base}/api/study").status_code == 200  # a whole request is still answered
        # a connection that finished a request and then dawdles over the next one's head is closed too
        s = raw_request(base, f"GET /api/study HTTP/1.1\r\nHost: {host}\r\n\r\n")
        time.sleep(0.3)
        s.sendall(b"GET /api/study HTTP/1.1\r\n")
        got = read_all(s, 3)
        assert got.count(b"HTTP/1.1 200") == 1
        s.close()
