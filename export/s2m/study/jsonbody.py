"""A request body as JSON, or BadBody naming what is wrong with it: every number finite and of bounded size, the
nesting bounded (contracts/study.json "limits"), every string valid Unicode, so nothing a client sends can reach the
database or the export as NaN, Infinity, a 5,000-digit integer, a lone UTF-16 surrogate or a structure that exhausts
the parser's stack. Every step is linear in the body: a 64 KB body of any shape is read in milliseconds."""

from __future__ import annotations

import json
import math
import re

from s2m.study.spec import study_contract

_SPECIAL = re.compile(r'["\\\[\]{}]')  # what changes the nesting scanner's state; everything else is skipped
_SURROGATE = re.compile("[\ud800-\udfff]")


class BadBody(ValueError):
    """The body cannot be taken; the message says why, in the sender's terms."""


def _no_constant(name: str):
    raise BadBody(f"{name} is not a number the study accepts; send a finite number")


def _finite_float(text: str) -> float:
    v = float(text)
    if not math.isfinite(v):
        raise BadBody(f"the number {text[:24]} is out of range; send a finite number")
    return v


def _bounded_int(digits: int):
    def parse(text: str) -> int:
        if len(text.lstrip("-")) > digits:
            raise BadBody(f"an integer of {len(text.lstrip('-'))} digits is too long (at most {digits})")
        return int(text)

    return parse


def nesting(text: str) -> int:
    """The deepest nesting of arrays and objects in a JSON text (brackets inside strings do not count).

    One pass over the characters that matter (quotes, backslashes, brackets): linear in the text, whatever its
    shape (a regex that matches whole strings backtracks quadratically on a body of escaped quotes)."""
    deepest = level = 0
    in_string = False
    escaped_at = -1  # the position of the character a backslash escapes
    for m in _SPECIAL.finditer(text):
        ch = m.group()
        if in_string:
            if m.start() == escaped_at:
                continue  # an escaped quote or backslash is part of the string
            if ch == "\\":
                escaped_at = m.start() + 1
            elif ch == '"':
                in_string = False
        elif ch == '"':
            in_string = True
        elif ch in "[{":
            level += 1
            deepest = max(deepest, level)
        elif ch in "]}":
            level -= 1
    return deepest


def well_formed(value):
    """value with every lone UTF-16 surrogate in its strings (JSON's "\\ud800", which UTF-8 cannot encode) replaced
    by U+FFFD: the answer is kept, and the database, the CSV and the JSON export can always write it."""
    if isinstance(value, str):
        return _SURROGATE.sub("\ufffd", value)
    if isinstance(value, list):
        return [well_formed(v) for v in value]
    if isinstance(value, dict):
        return {well_formed(k): well_formed(v) for k, v in value.items()}
    return value


def parse(raw: bytes) -> object:
    """The JSON value of raw (an empty body is {}), its strings well formed; raises BadBody."""
    limits = study_contract()["limits"]
    if not raw:
        return {}
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise BadBody("the request body is not UTF-8 text") from None
    if nesting(text) > limits["depth"]:
        raise BadBody(f"the request body is nested deeper than {limits['depth']} levels")
    try:
        value = json.loads(
            text,
            parse_constant=_no_constant,
            parse_float=_finite_float,
            parse_int=_bounded_int(limits["intDigits"]),
        )
    except BadBody:
        raise
    except (ValueError, RecursionError) as e:
        raise BadBody(f"the request body is not valid JSON ({str(e)[:80]})") from None
    return well_formed(value)
