"""The study database's tables (SQLAlchemy Core): participants, their schedules' paired items, the answers, and the
balance rows kept beside them (s2m.study.balance). s2m.study.db reads and writes them."""

from __future__ import annotations

from sqlalchemy import (
    JSON,
    Boolean,
    Column,
    Float,
    ForeignKey,
    Index,
    Integer,
    MetaData,
    String,
    Table,
    Text,
    UniqueConstraint,
)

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
    Column("server_ms", Float),  # ms from the previous answer (or the session's start) to this one, by the server
    Column("too_fast", Boolean),  # server_ms below the trial's minimum plausible time
    UniqueConstraint("participant", "trial"),
)
balance = Table(
    "balance",
    md,
    Column("study", String(80), primary_key=True),
    Column("key", String(160), primary_key=True),  # item:<contrast>:<clip> (times shown) | side:<contrast>
    Column("value", Integer, nullable=False),  # times shown | A left minus A right
)
active_by_time = Index(
    "ix_participants_study_status_seen", participants.c.study, participants.c.status, participants.c.last_seen
)

COUNTING = ("active", "completed")  # schedules that hold slots; expired and screened-out ones release theirs
STATUSES = ("active", "completed", "screened_out", "expired")
