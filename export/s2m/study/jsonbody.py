"""A request body as JSON, or BadBody naming what is wrong with it: every number finite and of bounded size, the
nesting bounded (contracts/study.json "limits"), so nothing a client sends can reach the database or the export
as NaN, Infinity, a 5,000-digit integer or a structure that exhausts the parser's stack."""

from __future__ import annotations

import json
import math
import re

from s2m.study.spec import study_contract

_STRING = re.compile(r'"(?:[^"\\]|\\.)*"', re.DOTALL)
_BRACKET = re.compile(r"[\[\]{}]")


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
    """The deepest nesting of arrays and objects in a JSON text (brackets inside strings do not count)."""
    deepest = level = 0
    for ch in _BRACKET.findall(_STRING.sub("", text)):
        level += 1 if ch in "[{" else -1
        deepest = max(deepest, level)
    return deepest


def parse(raw: bytes) -> object:
    """The JSON value of raw (an empty body is {}); raises BadBody."""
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
        return json.loads(
            text,
            parse_constant=_no_constant,
            parse_float=_finite_float,
            parse_int=_bounded_int(limits["intDigits"]),
        )
    except BadBody:
        raise
    except (ValueError, RecursionError) as e:
        raise BadBody(f"the request body is not valid JSON ({str(e)[:80]})") from None
