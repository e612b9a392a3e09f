"""The study's database: SQLite (WAL, fully synchronous: an acknowledged trial survives a crash) or PostgreSQL.

Tables: participants (one row per study and participant id, the schedule stored at assignment), assignments (the
schedule's paired items, for balance counts), responses (one row per participant and trial; its body as received,
canonical JSON). Assignment is serialised: a lock in this process and, on PostgreSQL, a transaction-level advisory
lock, so that several server processes on one database keep the balance.
"""

from __future__ import annotations

import hashlib
import json
import threading
import time

from sqlalchemy import (
    JSON,
    Boolean,
    Column,
    Float,
    ForeignKey,
    Integer,
    MetaData,
    String,
    Table,
    Text,
    UniqueConstraint,
    create_engine,
    event,
    func,
    insert,
    select,
    text,
    update,
)
from sqlalchemy.exc import IntegrityError

from . import schedule

md = MetaData()
participants = Table(
    "participants",
    md,
    Column("id", Integer, primary_key=True, autoincrement=True),
    Column("study", String(80), nullable=False),
    Column("pid", String(80), nullable=False),
    Column("mode", String(16), nullable=False),  # prolific | anonymous
    Column("prolific_study", String(40)),
    Column("prolific_session", String(40)),
    Column("token_hash", String(64), nullable=False, unique=True),
    Column("serial", Integer, nullable=False),
    Column("status", String(16), nullable=False),  # active | completed | screened_out | expired
    Column("schedule", JSON, nullable=False),
    Column("created", Float, nullable=False),
    Column("last_seen", Float, nullable=False),
    Column("finished", Float),
    Column("code", String(80)),
    Column("user_agent", String(400)),
    UniqueConstraint("study", "pid"),
    UniqueConstraint("study", "serial"),
)
assignments = Table(
    "assignments",
    md,
    Column("participant", Integer, ForeignKey("participants.id"), nullable=False),
    Column("item", String(120), nullable=False),
    Column("contrast", Integer, nullable=False),
    Column("a_left", Boolean, nullable=False),
)
responses = Table(
    "responses",
    md,
    Column("id", Integer, primary_key=True, autoincrement=True),
    Column("participant", Integer, ForeignKey("participants.id"), nullable=False),
    Column("trial", String(24), nullable=False),
    Column("choice", String(16), nullable=False),
    Column("response_ms", Float, nullable=False),
    Column("body", Text, nullable=False),
    Column("created", Float, nullable=False),
    UniqueConstraint("participant", "trial"),
)

COUNTING = ("active", "completed")  # schedules that hold slots; expired and screened-out ones release theirs


def token_hash(token: str) -> str:
    return hashlib.sha256(token.encode()).hexdigest()


class Conflict(Exception):
    """A second session for a participant id that already has one."""


class Store:
    def __init__(self, url: str):
        self.url = url
        self.sqlite = url.startswith("sqlite")
        if self.sqlite:
            self.engine = create_engine(url, connect_args={"timeout": 30, "check_same_thread": False})

            @event.listens_for(self.engine, "connect")
            def _pragmas(conn, _):
                cur = conn.cursor()
                cur.execute("PRAGMA journal_mode=WAL")
                cur.execute("PRAGMA synchronous=FULL")  # a committed trial is on disk before it is acknowledged
                cur.execute("PRAGMA foreign_keys=ON")
                cur.execute("PRAGMA busy_timeout=30000")
                cur.close()

        else:
            self.engine = create_engine(url, pool_size=10, max_overflow=20, pool_pre_ping=True)
        md.create_all(self.engine)
        self.lock = threading.Lock()

    # — participants —
    def create_participant(self, spec: dict, *, pid: str, mode: str, token: str, prolific=None, ua="") -> dict:
        """Assign a schedule and store the participant, or raise Conflict if pid already has a session."""
        now = time.time()
        with self.lock, self.engine.begin() as c:
            if not self.sqlite:
                c.execute(text("SELECT pg_advisory_xact_lock(hashtext(:s))"), {"s": spec["id"]})
            if c.execute(
                select(participants.c.id).where(participants.c.study == spec["id"], participants.c.pid == pid)
            ).first():
                raise Conflict(pid)
            self._expire(c, spec, now)
            serial = (
                c.execute(select(func.max(participants.c.serial)).where(participants.c.study == spec["id"])).scalar()
                or 0
            ) + 1
            rows = c.execute(
                select(assignments.c.item, assignments.c.contrast, assignments.c.a_left)
                .join(participants, participants.c.id == assignments.c.participant)
                .where(participants.c.study == spec["id"], participants.c.status.in_(COUNTING))
            ).all()
            shown: dict[str, int] = {}
            a_left: dict[int, int] = {}
            for item, contrast, left in rows:
                shown[item] = shown.get(item, 0) + 1
                a_left[contrast] = a_left.get(contrast, 0) + (1 if left else -1)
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
        return self.participant_by_token(token)

    def _expire(self, c, spec: dict, now: float) -> None:
        """Release the slots of participants silent for longer than the spec's timeout."""
        c.execute(
            update(participants)
            .where(
                participants.c.study == spec["id"],
                participants.c.status == "active",
                participants.c.last_seen < now - 60 * spec["slotTimeoutMinutes"],
            )
            .values(status="expired")
        )

    def participant_by_token(self, token: str) -> dict | None:
        with self.engine.connect() as c:
            r = c.execute(select(participants).where(participants.c.token_hash == token_hash(token))).mappings().first()
            return dict(r) if r else None

    def touch(self, pk: int) -> None:
        with self.engine.begin() as c:
            c.execute(update(participants).where(participants.c.id == pk).values(last_seen=time.time()))

    def finish(self, pk: int, status: str, code: str | None) -> None:
        with self.engine.begin() as c:
            c.execute(
                update(participants)
                .where(participants.c.id == pk, participants.c.status == "active")
                .values(status=status, code=code, finished=time.time())
            )

    # — responses —
    def answered(self, pk: int) -> dict[str, dict]:
        with self.engine.connect() as c:
            rows = c.execute(select(responses.c.trial, responses.c.body).where(responses.c.participant == pk)).all()
        return {t: json.loads(b) for t, b in rows}

    def save_response(self, pk: int, body: dict) -> str:
        """'stored', 'duplicate' (the same body again: idempotent) or 'conflict' (another answer to the trial)."""
        canon = json.dumps(body, sort_keys=True, separators=(",", ":"))
        now = time.time()
        try:
            with self.engine.begin() as c:
                c.execute(
                    insert(responses).values(
                        participant=pk,
                        trial=body["trial"],
                        choice=body["choice"],
                        response_ms=float(body["responseMs"]),
                        body=canon,
                        created=now,
                    )
                )
                c.execute(update(participants).where(participants.c.id == pk).values(last_seen=now))
            return "stored"
        except IntegrityError:
            with self.engine.connect() as c:
                old = c.execute(
                    select(responses.c.body).where(responses.c.participant == pk, responses.c.trial == body["trial"])
                ).scalar()
            return "duplicate" if old == canon else "conflict"

    # — researcher —
    def export(self, study: str) -> dict:
        with self.engine.connect() as c:
            ps = [dict(r) for r in c.execute(select(participants).where(participants.c.study == study)).mappings()]
            rs = c.execute(
                select(responses)
                .join(participants, participants.c.id == responses.c.participant)
                .where(participants.c.study == study)
            ).mappings()
            by: dict[int, list] = {}
            for r in rs:
                by.setdefault(r["participant"], []).append({**json.loads(r["body"]), "savedAt": r["created"]})
        for p in ps:
            p.pop("token_hash", None)
            p["responses"] = by.get(p["id"], [])
        return {"study": study, "participants": ps}
