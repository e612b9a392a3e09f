"""Assignment's cost does not grow with the participants already in a study (the balance rows are read, not every
assignment), counted in SQL statements and rows rather than in time; the balance rows stay equal to a recount of
the schedules that hold slots through releases; the dashboard's status comes from them. SQLite and PostgreSQL."""

import re

import pytest
from sqlalchemy import create_engine, event, text

from s2m.study import balance, db, schedule, tables
from s2m.study.bench_assign import bench_spec, populate

SCANS = re.compile(r"\bSCAN (participants|assignments|responses)\b")


def fresh(url: str) -> db.Store:
    e = create_engine(url)
    tables.md.drop_all(e)
    e.dispose()
    return db.Store(url)


def recorded_assignment(store: db.Store, spec: dict, pid: str) -> list[tuple[str, int]]:
    """(statement, rows it returned — PostgreSQL reports them, SQLite −1) of one new session's assignment."""
    seen: list[tuple[str, int]] = []

    def after(conn, cursor, statement, parameters, context, executemany):
        seen.append((statement, cursor.rowcount if statement.lstrip().upper().startswith("SELECT") else 0))

    event.listen(store.engine, "after_cursor_execute", after)
    try:
        store.create_participant(spec, pid=pid, mode="anonymous", token=f"{pid}-token")
    finally:
        event.remove(store.engine, "after_cursor_execute", after)
    return seen


def plan_scans(store: db.Store, statements: list[str]) -> list[str]:
    """The full-table scans SQLite's query planner would make for these statements."""
    out = []
    with store.engine.connect() as c:
        for s in statements:
            if s.lstrip().upper().startswith(("SELECT", "UPDATE")) and "pg_advisory" not in s:
                raw = c.connection.driver_connection
                params = [None] * s.count("?")
                for row in raw.execute(f"EXPLAIN QUERY PLAN {s}", params):
                    if SCANS.search(row[-1]):
                        out.append(f"{row[-1]}  ←  {s}")
    return out


@pytest.mark.parametrize("backend", ["sqlite", "postgresql"])
def test_assignment_reads_the_same_rows_at_300_and_3000_participants(backend, tmp_path, request):
    spec = bench_spec()
    keys = len(balance.balance_keys(spec))
    runs = []
    for n in (300, 3000):
        url = (
            f"sqlite:///{tmp_path / f'{n}.sqlite'}" if backend == "sqlite" else request.getfixturevalue("postgres_url")
        )
        store = fresh(url)
        populate(store, spec, n)
        store.create_participant(spec, pid="first", mode="anonymous", token="first-token")  # a warm connection
        seen = recorded_assignment(store, spec, f"new-{n}")
        statements = [s for s, _ in seen]
        reads_assignments = [s for s in statements if re.search(r"FROM assignments|JOIN assignments", s)]
        assert reads_assignments == [], reads_assignments  # only inserts touch the assignments table
        if backend == "sqlite":
            assert plan_scans(store, statements) == []
        else:
            rows = sum(r for _, r in seen)
            assert rows <= keys + 4, seen  # one row per balance key, and a few single rows
        runs.append((len(statements), sum(r for _, r in seen)))
        store.engine.dispose()
    assert runs[0] == runs[1], runs  # the same statements and rows, ten times the participants


def recount(store: db.Store, spec: dict) -> dict[str, int]:
    data = store.export(spec["id"])
    shown, _ = schedule.counts([p["schedule"] for p in data["participants"] if p["status"] in tables.COUNTING])
    return shown


def small_study(study_db, participants: int) -> tuple[dict, db.Store]:
    """A 3-trial bench study on an empty database with `participants` anonymous sessions p0, p1, …"""
    spec = bench_spec()
    spec["trialsPerParticipant"] = 3
    store = fresh(study_db)
    for k in range(participants):
        store.create_participant(spec, pid=f"p{k}", mode="anonymous", token=f"t{k}")
    return spec, store


def test_the_balance_rows_follow_assignments_and_releases(tmp_path, study_db):
    spec, store = small_study(study_db, 12)
    store.finish(1, "screened_out", "NO")  # a screened-out schedule releases its items
    store.finish(2, "completed", "OK")  # a completed one keeps them
    store.finish(2, "screened_out", "NO")  # no second end for a session
    with store.engine.begin() as c:
        c.execute(text("update participants set last_seen = last_seen - 7200 where id in (3, 4)"))
    store.create_participant(spec, pid="late", mode="anonymous", token="late")  # expires 3 and 4 first
    status = store.status(spec["id"])
    assert status["participants"] == {"active": 9, "completed": 1, "screened_out": 1, "expired": 2}
    assert {k: v for k, v in status["shown"].items() if v} == recount(store, spec)
    with store.engine.connect() as c:
        assert (
            dict(c.execute(text("select status, count(*) from participants group by status")).all())
            == (status["participants"])
        )


def test_a_database_of_an_earlier_version_gets_its_balance_rows(tmp_path, study_db):
    spec, store = small_study(study_db, 5)
    with store.engine.begin() as c:
        c.execute(text("delete from balance"))  # as before the balance table existed
    store.finish(1, "screened_out", "NO")
    store.create_participant(spec, pid="next", mode="anonymous", token="next")
    status = store.status(spec["id"])
    assert {k: v for k, v in status["shown"].items() if v} == recount(store, spec)
    assert status["participants"] == {"active": 5, "screened_out": 1}
