"""Speaker labels in and out: the one reader and writer on the Python side.

src/timeline/labels.ts is its TypeScript twin; both run every case of
tests/vectors/labels.json. The rules, the same in both languages:

* Audacity label track: ``start<TAB>end<TAB>label``, label ``P1`` … ``P8`` or
  ``1`` … ``8`` (case-insensitive, optional ``person``/``speaker``/``spk`` prefix),
  1-based: a conversation has up to 8 people (contracts/motion-layout.json groups;
  how many a model animates is checked where the labels meet it, marking.check_people).
  Label 0 is an error (Audacity labels count from 1; CSV is the 0-based format).
  Spectral-selection lines (starting with a backslash) are skipped.
* CSV: the first non-blank line is the header ``start,end,speaker``; speaker is
  exactly one digit from 0 to 7.
* Times are finite seconds, start >= 0, end > start. With ``duration``, an end more
  than 0.05 s past it is an error, a smaller overrun is clipped to the duration,
  and a start at or past the duration is an error.
* A file with NUL bytes or mostly non-printable characters is refused as not a
  text label file; a quoted excerpt of a bad line is at most 40 printable
  characters. An empty file is an error. Overlaps are accepted (the corpus
  checks them where it needs one speaker at a time).
* Output is sorted by start, then interlocutor (a stable sort).
* Writers: times as JavaScript's ``toFixed(6)`` with trailing zeros trimmed;
  Audacity ``P1``..``P8`` (1-based), CSV header + 0-based speaker.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

from s2m.shared import contracts
from s2m.shared.jsformat import to_fixed

Segment = tuple[float, float, int]

PEOPLE = contracts.MAX_PEOPLE  # the most a label file can name
END_SLACK_S = 0.05  # an end this far past the audio is rounding and is clipped; further is an error
EXCERPT_CHARS = 40  # longest quoted excerpt of a bad line
NON_PRINTABLE_SHARE = 0.1  # a file with more non-printable characters than this is not a text file

_WS = " \t\r"
_TIME = re.compile(r"-?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?")
_WHO = re.compile(r"(?:p|person|speaker|spk)?[ \t]*([0-9]+)", re.IGNORECASE | re.ASCII)
_CSV_HEADER = re.compile(r"start[ \t]*,[ \t]*end[ \t]*,[ \t]*speaker", re.IGNORECASE | re.ASCII)
_SPEAKER = re.compile(f"[0-{PEOPLE - 1}]")
_LINES = re.compile(r"\r?\n")


class LabelError(ValueError):
    """A label file that cannot be read; .line is the 1-based line (None for the whole file), .code its kind."""

    def __init__(self, message: str, code: str, line: int | None = None):
        super().__init__(message)
        self.code = code
        self.line = line


def _printable(c: str) -> bool:
    o = ord(c)
    return not (o < 0x20 and c not in "\t\r\n") and not (0x7F <= o <= 0x9F) and c != "\ufffd"


def excerpt(s: str) -> str:
    """At most EXCERPT_CHARS printable characters of s (others become '?'), with '…' when cut."""
    s = "".join(c if _printable(c) else "?" for c in s.strip(_WS).replace("\t", " "))
    return s if len(s) <= EXCERPT_CHARS else s[:EXCERPT_CHARS] + "…"


def _trim(s: str) -> str:
    return s.strip(_WS)


def _time(s: str) -> float:
    s = _trim(s)
    return float(s) + 0.0 if _TIME.fullmatch(s) else math.nan


def _fmt_s(t: float) -> str:
    return to_fixed(t, 2)  # as JavaScript rounds (12.125 → 12.13), so both languages say the same


def _check_text(text: str, name: str) -> None:
    bad = sum(1 for c in text if not _printable(c))
    if "\0" in text or (text and bad > NON_PRINTABLE_SHARE * len(text)):
        raise LabelError(
            f"{name} is not a text label file (it holds binary data). Expected an Audacity label track "
            '("start<TAB>end<TAB>P1") or a CSV with the header "start,end,speaker".',
            "not-text",
        )


def _who(label: str, csv: bool, fail, i: int) -> int:
    """The interlocutor (0–7) a label names: 0-based in CSV, P1–P8 (or 1–8) in Audacity labels."""
    if csv:
        if not _SPEAKER.fullmatch(label):
            fail(i, "speaker", f'speaker must be 0 to {PEOPLE - 1} (0-based), got "{excerpt(label)}"')
        return int(label)
    m = _WHO.fullmatch(label)
    n = int(m.group(1)) if m else -1
    if n == 0:
        fail(
            i,
            "label-zero",
            f'label "{excerpt(label)}": Audacity labels count from 1 (P1, P2, …); '
            "the 0-based format is CSV with the header start,end,speaker",
        )
    if not 1 <= n <= PEOPLE:
        fail(i, "label", f'label must name one of up to {PEOPLE} people (P1 … P{PEOPLE}), got "{excerpt(label)}"')
    return n - 1


def _bounded(start: float, end: float, duration: float | None, fail, i: int) -> tuple[float, float]:
    """One label's start and end (seconds), checked against each other and the audio; the end clipped to it."""
    if start < 0:
        fail(i, "negative", f"starts at {_num(start)} s, before the recording begins (0 s)")
    if end <= start:
        fail(i, "order", f"ends ({_num(end)} s) before it starts ({_num(start)} s)")
    if duration is None:
        return start, end
    if end > duration + END_SLACK_S or start >= duration:
        at = f"starts at {_fmt_s(start)} s" if start >= duration else f"ends at {_fmt_s(end)} s"
        fail(
            i,
            "past-end",
            f"{at}, past the end of the audio ({_fmt_s(duration)} s): is it the label file of another recording?",
        )
    return start, min(end, duration)


def _segment(line: str, csv: bool, duration: float | None, fail, i: int) -> Segment:
    cols = line.split("," if csv else "\t")
    if len(cols) < 3:
        fail(
            i,
            "columns",
            f'expected "start,end,speaker", got "{excerpt(line)}"'
            if csv
            else f'expected "start<TAB>end<TAB>label" (label P1 … P{PEOPLE}), got "{excerpt(line)}"',
        )
    start, end = _time(cols[0]), _time(cols[1])
    if not (math.isfinite(start) and math.isfinite(end)):
        fail(i, "time", f'the times "{excerpt(cols[0])}" and "{excerpt(cols[1])}" must be numbers of seconds')
    who = _who(_trim(("," if csv else "\t").join(cols[2:])), csv, fail, i)
    return (*_bounded(start, end, duration, fail, i), who)


def parse_labels(text: str, name: str = "the label file", duration: float | None = None) -> list[Segment]:
    """An Audacity label track or a CSV file (told apart by the first non-blank line) → sorted segments.

    Raises LabelError naming the file and line."""
    if text.startswith("\ufeff"):
        text = text[1:]
    _check_text(text, name)
    lines = _LINES.split(text)
    first = next((i for i, s in enumerate(lines) if _trim(s)), None)
    csv = first is not None and _CSV_HEADER.fullmatch(_trim(lines[first])) is not None

    def fail(i: int, code: str, msg: str):
        raise LabelError(f"{name}, line {i + 1}: {msg}{'' if msg[-1:] in '.?!' else '.'}", code, i + 1)

    if not csv and first is not None and "," in lines[first] and "\t" not in lines[first]:
        fail(
            first,
            "csv-header",
            f'a CSV label file starts with the header "start,end,speaker", got "{excerpt(lines[first])}"',
        )
    segs = [
        _segment(line, csv, duration, fail, i)
        for i, line in enumerate(lines)
        if _trim(line) and not (csv and i == first) and not (not csv and line.startswith("\\"))
    ]  # Audacity's spectral-selection lines ("\\<TAB>f0<TAB>f1", under a label) are skipped
    if not segs:
        raise LabelError(
            f'{name} has no labels. Expected lines "start<TAB>end<TAB>P1" (Audacity) '
            'or a CSV with the header "start,end,speaker".',
            "empty",
        )
    return sorted(segs, key=lambda s: (s[0], s[2]))


def _num(t: float) -> str:
    """A time as JavaScript prints a number (1.0 → '1', 0.5 → '0.5'), for messages that match labels.ts."""
    return str(int(t)) if t == int(t) and abs(t) < 1e21 else repr(t)


def read_labels(path: Path, duration: float | None = None) -> list[Segment]:
    """A label file on disk → segments (bytes that are not UTF-8 count as non-printable)."""
    path = Path(path)
    return parse_labels(path.read_bytes().decode("utf-8", errors="replace"), str(path), duration)


def fmt_time(t: float) -> str:
    """labels.ts `fmt`: t.toFixed(6) with trailing zeros trimmed."""
    return to_fixed(t, 6).rstrip("0").removesuffix(".")


def _ordered(segs) -> list[Segment]:
    return sorted(segs, key=lambda s: s[0])


def format_audacity(segs) -> str:
    """Segments (start, end, speaker 0-2) → an Audacity label track with P1..P3 (File ▸ Import ▸ Labels)."""
    return "".join(f"{fmt_time(a)}\t{fmt_time(b)}\tP{q + 1}\n" for a, b, q in _ordered(segs))


def format_csv(segs) -> str:
    """Segments → CSV with the header start,end,speaker and 0-based speakers (the corpus's marking.csv)."""
    return "start,end,speaker\n" + "".join(f"{fmt_time(a)},{fmt_time(b)},{q}\n" for a, b, q in _ordered(segs))


def write_labels(path: Path, segs, csv: bool = False) -> None:
    """Write segments as an Audacity label track, or as CSV when csv=True."""
    Path(path).write_text(format_csv(segs) if csv else format_audacity(segs), encoding="utf-8", newline="")
