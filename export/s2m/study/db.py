"""The study's database: SQLite (WAL, fully synchronous: an acknowledged trial survives a crash) or PostgreSQL.

Tables: participants (one row per study and participant id, the schedule stored at assignment), assignments (the
schedule's paired items), balance (per study: how often each item is in a schedule that holds its slot, each
contrast's A-left minus A-right, and the participants by status, kept in the same transaction as every assignment,
end and release, so that assigning a session reads one row per item, not every assignment, and the dashboard reads
no schedule), responses (one row per participant and trial; its body as received, canonical JSON, with the
server's time since the previous answer and whether that was shorter than the trial's minimum). Assignment, ends
and releases are serialised: a lock in this process and, on PostgreSQL, a transaction-level advisory lock, so that
several server processes on one database keep the balance.

A busy database (another process holding its write lock, a lock wait on PostgreSQL, a full pool) or a full disk
makes a call fail within BUSY_SECONDS with sqlalchemy's OperationalError or TimeoutError, or Busy: the server
answers 503 with Retry-After (s2m.study.server), never a plain 500 after half a minute, and nothing is acknowledged
that was not committed.
"""

from __future__ import annotations

import hashlib
import json
import threading
import time

from sqlalchemy import create_engine, event, func, insert, inspect, select, text, update
from sqlalchemy.exc import IntegrityError

from s2m.study import schedule
from s2m.study.balance import add_balance, balance_delta, balance_keys, moved, write_balance
from s2m.study.jsonbody import well_formed
from s2m.study.tables import COUNTING, active_by_time, assignments, balance, md, participants, responses

BUSY_SECONDS = 3  # the longest a request waits for a lock (SQLite's busy timeout, PostgreSQL's lock_timeout, the pool)


class Busy(Exception):
    """The database could not be written within BUSY_SECONDS; try again."""


def token_hash(token: str) -> str:
    return hashlib.sha256(token.encode()).hexdigest()


class Conflict(Exception):
    """A second session for a participant id that already has one."""


class Store:
    def __init__(self, url: str):
        self.url = url
        self.sqlite = url.startswith("sqlite")
        if self.sqlite:
            self.engine = create_engine(url, connect_args={"timeout": BUSY_SECONDS, "check_same_thread": False})

            @event.listens_for(self.engine, "connect")
            def _pragmas(conn, _):
                cur = conn.cursor()
                cur.execute("PRAGMA journal_mode=WAL")
                cur.execute("PRAGMA synchronous=FULL")  # a committed trial is on disk before it is acknowledged
                cur.execute("PRAGMA foreign_keys=ON")
                cur.execute(f"PRAGMA busy_timeout={1000 * BUSY_SECONDS}")
                cur.close()

        else:
            waits = f"-c lock_timeout={1000 * BUSY_SECONDS}"  # a lock wait, not a long export, is "busy"
            self.engine = create_engine(
                url,
                pool_size=10,
                max_overflow=20,
                pool_pre_ping=True,
                pool_timeout=BUSY_SECONDS,
                connect_args={"options": waits, "connect_timeout": BUSY_SECONDS},
            )
        md.create_all(self.engine)
        self._upgrade()
        self.lock = threading.Lock()

    def _upgrade(self) -> None:
        """Bring a database made by an earlier version up to these tables (columns and index added, data kept)."""
        have = {col["name"] for col in inspect(self.engine).get_columns("responses")}
        with self.engine.begin() as c:
            for name, kind in (("server_ms", "FLOAT"), ("too_fast", "BOOLEAN")):
                if name not in have:
                    exists = "" if self.sqlite else "IF NOT EXISTS "
                    c.execute(text(f"ALTER TABLE responses ADD COLUMN {exists}{name} {kind}"))
            c.execute(
                text(f"CREATE INDEX IF NOT EXISTS {active_by_time.name} ON participants (study, status, last_seen)")
            )

    def _serialise(self, c, study: str) -> None:
        """Across server processes on PostgreSQL: one assignment or release of a study at a time."""
        if not self.sqlite:
            c.execute(text("SELECT pg_advisory_xact_lock(hashtext(:s))"), {"s": study})

    # — participants —
    def create_participant(self, spec: dict, *, pid: str, mode: str, token: str, prolific=None, ua="") -> dict:
        """Assign a schedule and store the participant, or raise Conflict if pid already has a session.

        Reads one balance row per item (not the study's assignments): the cost does not grow with participants."""
        now = time.time()
        if not self.lock.acquire(timeout=BUSY_SECONDS):
            raise Busy()
        try:
            return self._create(spec, now, pid=pid, mode=mode, token=token, prolific=prolific, ua=ua)
        finally:
            self.lock.release()

    def _create(self, spec: dict, now: float, *, pid: str, mode: str, token: str, prolific, ua: str) -> dict:
        with self.engine.begin() as c:
            self._serialise(c, spec["id"])
            if c.execute(
                select(participants.c.id).where(participants.c.study == spec["id"], participants.c.pid == pid)
            ).first():
                raise Conflict(pid)
            self._expire(c, spec, now)  # on SQLite, this first write also takes the database's write lock
            serial = (
                c.execute(select(func.max(participants.c.serial)).where(participants.c.study == spec["id"])).scalar()
                or 0
            ) + 1
            shown, a_left = self._balance(c, spec)
            sched = schedule.assign(spec, serial, shown, a_left)
            try:
                pk = c.execute(
                    insert(participants).values(
                        study=spec["id"],
                        pid=pid,
                        mode=mode,
                        prolific_study=(prolific or {}).get("STUDY_ID"),
                        prolific_session=(prolific or {}).get("SESSION_ID"),
                        token_hash=token_hash(token),
                        serial=serial,
                        status="active",
                        schedule=sched,
                        created=now,
                        last_seen=now,
                        user_agent=ua[:400],
                    )
                ).inserted_primary_key[0]
            except IntegrityError:
                raise Conflict(pid) from None
            pairs = [t for t in sched if t["kind"] == "pair"]
            if pairs:
                c.execute(
                    insert(assignments),
                    [
                        {
                            "participant": pk,
                            "item": schedule.Item(t["contrast"], t["clip"]).key,
                            "contrast": t["contrast"],
                            "a_left": t["aLeft"],
                        }
                        for t in pairs
                    ],
                )
            add_balance(c, spec["id"], {**balance_delta([sched], +1), "status:active": 1})
        return self.participant_by_token(token)

    def _balance(self, c, spec: dict) -> tuple[dict[str, int], dict[int, int]]:
        """shown and a_left from the balance rows; a study without them (a database of an earlier version) gets them
        once, counted from its assignments."""
        rows = dict(c.execute(select(balance.c.key, balance.c.value).where(balance.c.study == spec["id"])).all())
        if not rows:
            shown, a_left = self._count_assignments(c, spec["id"])
            write_balance(c, spec, shown, a_left, self._count_statuses(c, spec["id"]))
            return shown, a_left
        missing = [k for k in balance_keys(spec) if k not in rows]
        if missing:
            statuses = self._count_statuses(c, spec["id"]) if any(k.startswith("status:") for k in missing) else {}
            c.execute(
                insert(balance),
                [{"study": spec["id"], "key": k, "value": statuses.get(k[7:], 0)} for k in missing],
            )
        shown = {k[5:]: v for k, v in rows.items() if k.startswith("item:")}
        a_left = {int(k[5:]): v for k, v in rows.items() if k.startswith("side:")}
        return shown, a_left

    def _count_statuses(self, c, study: str) -> dict[str, int]:
        return dict(
            c.execute(
                select(participants.c.status, func.count())
                .where(participants.c.study == study)
                .group_by(participants.c.status)
            ).all()
        )

    def _count_assignments(self, c, study: str) -> tuple[dict[str, int], dict[int, int]]:
        shown: dict[str, int] = {}
        a_left: dict[int, int] = {}
        for item, contrast, left in c.execute(
            select(assignments.c.item, assignments.c.contrast, assignments.c.a_left)
            .join(participants, participants.c.id == assignments.c.participant)
            .where(participants.c.study == study, participants.c.status.in_(COUNTING))
        ):
            shown[item] = shown.get(item, 0) + 1
            a_left[contrast] = a_left.get(contrast, 0) + (1 if left else -1)
        return shown, a_left

    def _expire(self, c, spec: dict, now: float) -> None:
        """Release the slots of participants silent for longer than the spec's timeout."""
        stale = (
            c.execute(
                update(participants)
                .where(
                    participants.c.study == spec["id"],
                    participants.c.status == "active",
                    participants.c.last_seen < now - 60 * spec["slotTimeoutMinutes"],
                )
                .values(status="expired", finished=now)
                .returning(participants.c.schedule)
            )
            .scalars()
            .all()
        )
        add_balance(c, spec["id"], {**balance_delta(stale, -1), **moved("active", "expired", len(stale))})

    def participant_by_pid(self, study: str, pid: str) -> dict | None:
        with self.engine.connect() as c:
            r = c.execute(
                select(participants).where(participants.c.study == study, participants.c.pid == pid)
            ).mappings()
            return dict(r.first() or {}) or None

    def schedule_of(self, study: str, serial: int) -> list[dict] | None:
        """The schedule of a study's participant by serial (what its stimulus URLs name), or None."""
        with self.engine.connect() as c:
            return c.execute(
                select(participants.c.schedule).where(participants.c.study == study, participants.c.serial == serial)
            ).scalar()

    def participant_by_token(self, token: str) -> dict | None:
        with self.engine.connect() as c:
            r = c.execute(select(participants).where(participants.c.token_hash == token_hash(token))).mappings().first()
            return dict(r) if r else None

    def touch(self, pk: int) -> None:
        """The participant is still there (the page's heartbeat): the slot's silence starts again."""
        with self.engine.begin() as c:
            c.execute(
                update(participants)
                .where(participants.c.id == pk, participants.c.status == "active")
                .values(last_seen=time.time())
            )

    def finish(self, pk: int, status: str, code: str | None) -> None:
        """End an active session (completed, screened_out, expired); the last two release the slot's items."""
        with self.engine.begin() as c:
            if not self.sqlite:
                c.execute(
                    text("SELECT pg_advisory_xact_lock(hashtext(study)) FROM participants WHERE id = :pk"), {"pk": pk}
                )
            row = c.execute(
                update(participants)
                .where(participants.c.id == pk, participants.c.status == "active")
                .values(status=status, code=code, finished=time.time())
                .returning(participants.c.study, participants.c.schedule)
            ).first()
            if row is not None:
                released = balance_delta([row.schedule], -1) if status not in COUNTING else {}
                add_balance(c, row.study, {**released, **moved("active", status)})

    # — responses —
    def answered(self, pk: int) -> dict[str, dict]:
        with self.engine.connect() as c:
            rows = c.execute(select(responses.c.trial, responses.c.body).where(responses.c.participant == pk)).all()
        return {t: json.loads(b) for t, b in rows}

    def save_response(self, pk: int, body: dict, min_ms: float = 0.0) -> str:
        """'stored', 'duplicate' (the same body again: idempotent), 'conflict' (another answer to the trial) or
        'closed' (the session is no longer active: nothing stored).

        A stored answer carries the server's time since the participant's previous answer (or the session's
        start), measured under the participant's row lock, and whether it was below min_ms (too fast to have
        watched the pair)."""
        canon = json.dumps(body, sort_keys=True, separators=(",", ":"), allow_nan=False)
        now = time.time()
        try:
            with self.engine.begin() as c:
                start = c.execute(
                    update(participants)
                    .where(participants.c.id == pk, participants.c.status == "active")
                    .values(last_seen=now)
                    .returning(participants.c.created)
                ).scalar()
                if start is None:  # the session ended (expired, finished) since the request was checked
                    return "closed"
                prev = c.execute(select(func.max(responses.c.created)).where(responses.c.participant == pk)).scalar()
                elapsed = max(0.0, (now - max(start, prev or start)) * 1e3)
                c.execute(
                    insert(responses).values(
                        participant=pk,
                        trial=body["trial"],
                        choice=body["choice"],
                        response_ms=float(body["responseMs"]),
                        body=canon,
                        created=now,
                        server_ms=elapsed,
                        too_fast=elapsed < min_ms,
                    )
                )
            return "stored"
        except IntegrityError:
            with self.engine.connect() as c:
                old = c.execute(
                    select(responses.c.body).where(responses.c.participant == pk, responses.c.trial == body["trial"])
                ).scalar()
            return "duplicate" if old == canon else "conflict"

    # — researcher —
    def status(self, study: str) -> dict:
        """The study's progress from the balance rows (participants by status, how often each item is in a schedule
        that holds its slot) and a count of the answers: no schedule or answer is read."""
        with self.engine.connect() as c:
            rows = dict(c.execute(select(balance.c.key, balance.c.value).where(balance.c.study == study)).all())
            by = {k[7:]: v for k, v in rows.items() if k.startswith("status:") and v}
            if not any(k.startswith("status:") for k in rows):  # no session yet, or not since this version
                by = self._count_statuses(c, study)
            answers = c.execute(
                select(func.count())
                .select_from(responses)
                .join(participants, participants.c.id == responses.c.participant)
                .where(participants.c.study == study)
            ).scalar()
        shown = {k[5:]: v for k, v in rows.items() if k.startswith("item:")}
        return {"participants": by, "answers": answers, "shown": shown}

    def export(self, study: str) -> dict:
        """Every participant of the study with their answers. Text that UTF-8 cannot encode (lone surrogates, in rows
        stored before the server made bodies well formed) is exported as U+FFFD, the database left as it is;
        repairedAnswers counts those answers."""
        with self.engine.connect() as c:
            ps = [
                dict(r)
                for r in c.execute(
                    select(participants).where(participants.c.study == study).order_by(participants.c.id)
                ).mappings()
            ]
            rs = c.execute(
                select(responses)
                .join(participants, participants.c.id == responses.c.participant)
                .where(participants.c.study == study)
                .order_by(responses.c.id)
            ).mappings()
            by: dict[int, list] = {}
            repaired = 0
            for r in rs:
                raw = json.loads(r["body"])
                body = well_formed(raw)  # a row stored before bodies were made well formed
                repaired += body != raw
                by.setdefault(r["participant"], []).append(
                    {
                        **body,
                        "savedAt": r["created"],
                        "serverMs": r["server_ms"],
                        "tooFast": r["too_fast"],
                    }
                )
        for p in ps:
            p.pop("token_hash", None)
            p["responses"] = by.get(p["id"], [])
        return {"study": study, "participants": ps, "repairedAnswers": repaired}
