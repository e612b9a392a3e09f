"""1,000 concurrent participant sessions on loopback, on SQLite and on PostgreSQL: no answer lost or duplicated, the
balance exact; throughput and p95 latency printed (a benchmark's numbers, not asserted)."""

import asyncio
import time

import httpx
import numpy as np
import pytest
from sqlalchemy import create_engine, text
from study_helpers import server_process, small_spec

from s2m.study import db as study_db
from s2m.study import tables

pytestmark = pytest.mark.heavy  # left out of `npm run test:fast`

SESSIONS = 1000
IN_FLIGHT = 100  # requests open at once (bounded: the clients, the server and the database share 2 cores)


def fresh(url: str) -> str:
    e = create_engine(url)
    tables.md.drop_all(e)
    e.dispose()
    return url


async def crowd(base: str) -> tuple[dict[str, str], list[float], float]:
    """Every session starts, then all answer their trials interleaved, then finish. Returns the acknowledged answers
    (trial → choice), each request's latency, and the wall time."""
    sem = asyncio.Semaphore(IN_FLIGHT)
    lat: list[float] = []
    acked: dict[str, str] = {}
    retries: list[str] = []
    limits = httpx.Limits(max_connections=IN_FLIGHT, max_keepalive_connections=IN_FLIGHT)
    async with httpx.AsyncClient(timeout=120, limits=limits) as http:

        async def req(method, path, **kw):
            """A request as the page makes it: retried after a dropped connection (answers are idempotent, so a
            retry after a lost response stores nothing twice — the assertions below check exactly that)."""
            async with sem:
                for attempt in range(3):
                    t0 = time.perf_counter()
                    try:
                        r = await http.request(method, f"{base}{path}", **kw)
                    except httpx.TransportError:
                        retries.append(path)
                        if attempt == 2:
                            raise
                        continue
                    lat.append(time.perf_counter() - t0)
                    return r

        t_start = time.perf_counter()
        starts = await asyncio.gather(
            *[req("POST", "/api/session", json={}, headers={"Origin": base}) for _ in range(SESSIONS)]
        )
        assert [r.status_code for r in starts] == [201] * SESSIONS
        sessions = [(r.json()["token"], r.json()["state"]["schedule"]) for r in starts]
        rng = np.random.default_rng(0)
        jobs = []
        for tok, sched in sessions:
            for t in sched:
                choice = str(rng.choice(["left", "right", "undecided"]))
                jobs.append((tok, t["id"], choice))
        order = rng.permutation(len(jobs))

        async def answer(tok, trial, choice):
            body = {"trial": trial, "choice": choice, "responseMs": 900.0, "events": [{"type": "ended", "t": 800}]}
            r = await req("POST", "/api/trials", json=body, headers={"Origin": base, "X-Study-Token": tok})
            assert r.status_code == 200, r.text
            acked[trial] = choice

        await asyncio.gather(*[answer(*jobs[i]) for i in order])
        fin = await asyncio.gather(
            *[req("POST", "/api/finish", headers={"Origin": base, "X-Study-Token": tok}) for tok, _ in sessions]
        )
        assert {r.json()["status"] for r in fin} == {"completed"}
        if retries:
            print(f"({len(retries)} request(s) retried after a dropped connection)")
        return acked, lat, time.perf_counter() - t_start


@pytest.mark.parametrize("backend", ["sqlite", "postgresql"])
def test_a_thousand_concurrent_sessions_lose_and_duplicate_nothing(backend, tmp_path, request):
    sqlite = f"sqlite:///{tmp_path / 'db.sqlite'}"
    url = sqlite if backend == "sqlite" else fresh(request.getfixturevalue("postgres_url"))
    # 20 pairs (2 contrasts × 10 clips), one trial each (no checks): 50 showings per pair; 3 requests per session
    spec = small_spec(tmp_path / "s", trials=1, attention=0, clips=10, identical=False)
    # its own process, as deployed; every simulated participant is on loopback, one address: no per-address caps
    proc, base = server_process(tmp_path / "s", url, "--ip-rate", "0", "--max-connections-per-address", "0")
    try:
        acked, lat, wall = asyncio.run(crowd(base))
    finally:
        proc.kill()
        proc.wait()
    store = study_db.Store(url)
    with store.engine.connect() as c:
        rows = c.execute(text("select r.trial, r.choice from responses r")).all()
        participants = c.execute(text("select count(*) from participants")).scalar()
    data = store.export(spec["id"])
    store.engine.dispose()
    stored = {}
    for trial, choice in rows:
        assert trial not in stored, f"{trial} stored twice"
        stored[trial] = choice
    assert stored == acked and participants == SESSIONS  # nothing lost, nothing duplicated, nothing extra
    shown: dict = {}
    for p in data["participants"]:
        for t in p["schedule"]:
            if t["kind"] == "pair":
                shown[(t["contrast"], t["clip"])] = shown.get((t["contrast"], t["clip"]), 0) + 1
    assert sorted(shown.values()) == [50] * 20  # balance under concurrency
    lat_ms = np.asarray(lat) * 1e3
    print(
        f"\n{backend}: {SESSIONS} sessions, {len(lat)} requests in {wall:.1f} s = {len(lat) / wall:.0f} req/s; "
        f"latency p50 {np.percentile(lat_ms, 50):.0f} ms, p95 {np.percentile(lat_ms, 95):.0f} ms "
        f"({IN_FLIGHT} in flight, loopback, 2 cores shared by clients, server and database)"
    )


@pytest.mark.parametrize("backend", ["sqlite", "postgresql"])
def test_kill_9_under_16_threads_of_load_loses_no_acknowledged_answer(backend, tmp_path, request):
    """The review's replay: 16 threads answering as fast as the server takes it, the server SIGKILLed mid-way; every
    answer it acknowledged is in the database a new server reads."""
    import signal
    import threading

    from study_helpers import Participant

    sqlite = f"sqlite:///{tmp_path / 'db.sqlite'}"
    url = sqlite if backend == "sqlite" else fresh(request.getfixturevalue("postgres_url"))
    small_spec(tmp_path / "s", clips=10, attention=0, identical=False)
    proc, base = server_process(tmp_path / "s", url, "--ip-rate", "0", "--max-connections-per-address", "0")
    acked: list[str] = []
    lock = threading.Lock()

    def participant_loop():
        with httpx.Client(timeout=10) as http:
            while True:
                p = Participant(base, http)
                try:
                    if p.start().status_code != 201:
                        continue
                    for t in p.state["schedule"]:
                        if p.answer(t["id"], "left").status_code == 200:
                            with lock:
                                acked.append(t["id"])
                except httpx.HTTPError:
                    return  # the server is gone

    threads = [threading.Thread(target=participant_loop, daemon=True) for _ in range(16)]
    for t in threads:
        t.start()
    time.sleep(3)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    for t in threads:
        t.join(20)
    with lock:
        seen = list(acked)
    store = study_db.Store(url)
    with store.engine.connect() as c:
        stored = {r[0] for r in c.execute(text("select trial from responses"))}
    store.engine.dispose()
    print(f"\n{backend}: {len(seen)} answers acknowledged before SIGKILL, {len(stored)} stored")
    assert len(seen) > 50 and set(seen) <= stored
