"""The balance rows of a study (table `balance`): how often each item is in a schedule that holds its slot, each
contrast's A-left minus A-right, and the participants by status. They change in the same transaction as every
assignment, end and release, so that assigning a session reads one row per item, not every assignment."""

from __future__ import annotations

from sqlalchemy import bindparam, insert, update

from s2m.study import schedule
from s2m.study.tables import STATUSES, balance


def balance_delta(schedules: list[list[dict]], sign: int) -> dict[str, int]:
    """The balance rows these schedules add (sign +1, at assignment) or take away (−1, at release)."""
    shown, a_left = schedule.counts(schedules)
    return {**{f"item:{k}": sign * v for k, v in shown.items()}, **{f"side:{c}": sign * v for c, v in a_left.items()}}


def moved(old: str, new: str, n: int = 1) -> dict[str, int]:
    """The balance rows' participant counts when n sessions go from status old to new."""
    return {f"status:{old}": -n, f"status:{new}": n} if n else {}


def balance_keys(spec: dict) -> list[str]:
    return (
        [f"item:{it.key}" for it in schedule.items(spec)]
        + [f"side:{c}" for c in range(len(spec["contrasts"]))]
        + [f"status:{s}" for s in STATUSES]
    )


def write_balance(
    c, spec: dict, shown: dict[str, int], a_left: dict[int, int], statuses: dict[str, int] | None = None
) -> None:
    """A study's balance rows, every key of its spec, from counts (shown, a_left as schedule.assign takes them;
    statuses: participants by status)."""
    have = (
        {"item:" + k: v for k, v in shown.items()}
        | {f"side:{k}": v for k, v in a_left.items()}
        | {f"status:{k}": v for k, v in (statuses or {}).items()}
    )
    c.execute(insert(balance), [{"study": spec["id"], "key": k, "value": have.get(k, 0)} for k in balance_keys(spec)])


def add_balance(c, study: str, delta: dict[str, int]) -> None:
    """Apply a balance delta (keys in sorted order, so that concurrent writers lock rows in one order)."""
    rows = [{"s": study, "k": k, "d": d} for k, d in sorted(delta.items()) if d]
    if rows:
        c.execute(
            update(balance)
            .where(balance.c.study == bindparam("s"), balance.c.key == bindparam("k"))
            .values(value=balance.c.value + bindparam("d")),
            rows,
        )
