"""python -m s2m.study.bench_assign [--sizes 1000 100000] [--new 50] [--db URL]: milliseconds per new session's
assignment in a synthetic study that already holds N participants (SQLite in a temporary folder by default).

The study is the paper's shape (2 contrasts × 5 clips, 10 paired trials each); the N earlier participants are
inserted in bulk (completed, with schedules rotated through the items, their balance counts kept), then `--new`
sessions are assigned one after another through Store.create_participant, as the server does. The dashboard's
status (Store.status: participants by status, answers, items shown) is timed once at each size.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from sqlalchemy import insert, text

from s2m.study import balance, db, schedule, tables
from s2m.study.spec import make


def bench_spec() -> dict:
    clips = [
        {
            "id": f"c{k + 1}",
            "frames": 450,
            "seconds": 15.0,
            "audio": f"stimuli/c{k + 1}/audio.wav",
            "motion": {c: f"stimuli/c{k + 1}/{c}.f32" for c in ("A", "B", "C")},
            "marking": [],
        }
        for k in range(5)
    ]
    return make(
        id="bench",
        title="bench",
        conditions=[{"id": c, "kind": "reference", "reference": "ground-truth", "label": c} for c in "ABC"],
        contrasts=[["A", "B"], ["A", "C"]],
        clips=clips,
        codes={"success": "OK", "screenout": "NO"},
    )


def populate(store: db.Store, spec: dict, n: int, chunk: int = 5000) -> None:
    """n completed participants (ids 1…n: an empty database), inserted in bulk with their assignments and the
    balance rows they make."""
    items = schedule.items(spec)
    per = spec["trialsPerParticipant"]
    now = time.time()
    shown: dict[str, int] = {}
    sides: dict[int, int] = {}
    with store.engine.begin() as c:
        for start in range(0, n, chunk):
            people, rows = [], []
            for k in range(start, min(n, start + chunk)):
                sched = []
                for j in range(per):
                    it = items[(k * per + j) % len(items)]
                    a, b = spec["contrasts"][it.contrast]
                    left = (k + j) % 2 == 0
                    sched.append(
                        {
                            "id": schedule.trial_id(k + 1, j),
                            "kind": "pair",
                            "contrast": it.contrast,
                            "clip": it.clip,
                            "left": a if left else b,
                            "right": b if left else a,
                            "aLeft": left,
                        }
                    )
                    rows.append({"participant": k + 1, "item": it.key, "contrast": it.contrast, "a_left": left})
                    shown[it.key] = shown.get(it.key, 0) + 1
                    sides[it.contrast] = sides.get(it.contrast, 0) + (1 if left else -1)
                people.append(
                    {
                        "id": k + 1,
                        "study": spec["id"],
                        "pid": f"bench-{k}",
                        "mode": "anonymous",
                        "token_hash": db.token_hash(f"bench-token-{k}"),
                        "serial": k + 1,
                        "status": "completed",
                        "schedule": sched,
                        "created": now,
                        "last_seen": now,
                        "finished": now,
                    }
                )
            c.execute(insert(tables.participants), people)
            c.execute(insert(tables.assignments), rows)
        balance.write_balance(c, spec, shown, sides, {"completed": n})
        if not store.sqlite:  # the ids were given: PostgreSQL's sequence continues after them
            c.execute(text("SELECT setval(pg_get_serial_sequence('participants', 'id'), :n)"), {"n": n})


def measure(url: str, n: int, new: int) -> tuple[float, float]:
    """Milliseconds per assignment (the mean of `new` sessions) with n participants already in the study, and
    milliseconds for the dashboard's status (Store.status)."""
    spec = bench_spec()
    store = db.Store(url)
    try:
        populate(store, spec, n)
        with store.engine.begin() as c:  # as a database that has been running: the bulk load checkpointed, analysed
            c.execute(text("PRAGMA wal_checkpoint(TRUNCATE)" if store.sqlite else "ANALYZE"))
        store.create_participant(spec, pid="warm-up", mode="anonymous", token="warm-up")
        t0 = time.perf_counter()
        for k in range(new):
            store.create_participant(spec, pid=f"new-{k}", mode="anonymous", token=f"new-token-{k}")
        per = (time.perf_counter() - t0) / new * 1e3
        t0 = time.perf_counter()
        store.status(spec["id"])
        return per, (time.perf_counter() - t0) * 1e3
    finally:
        store.engine.dispose()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m s2m.study.bench_assign", description=__doc__)
    ap.add_argument("--sizes", type=int, nargs="+", default=[1000, 100_000], help="participants already there")
    ap.add_argument("--new", type=int, default=50, help="sessions assigned and timed at each size")
    ap.add_argument("--db", help="an empty PostgreSQL database URL (default: a fresh SQLite file per size)")
    a = ap.parse_args(argv)
    ms = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in a.sizes:
            url = a.db or f"sqlite:///{Path(tmp) / f'bench-{n}.sqlite'}"
            if a.db:
                store = db.Store(url)
                tables.md.drop_all(store.engine)
                store.engine.dispose()
            per, status_ms = measure(url, n, a.new)
            ms.append(per)
            print(
                f"{n:>7} participants: {per:.2f} ms per new session's assignment; dashboard status {status_ms:.0f} ms",
                flush=True,
            )
    if len(ms) > 1:
        print(f"ratio {a.sizes[-1]:,} / {a.sizes[0]:,} participants: {ms[-1] / ms[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
