"""The researcher's views of the data: a tidy per-trial table, the study's progress, and the dashboard page.

too_fast marks an answer the server received sooner after the participant's previous one (or the session's start)
than the trial's minimum plausible time (the spec's minTrialSeconds, or the clip's length): server_ms is that time.
"""

from __future__ import annotations

import csv
import html
import io

COLUMNS = [
    "study",
    "participant",
    "pid",
    "status",
    "trial",
    "index",
    "kind",
    "contrast",
    "clip",
    "left",
    "right",
    "a",
    "b",
    "choice",
    "chosen_side",
    "winner",
    "strength",
    "expect",
    "response_ms",
    "plays",
    "replays",
    "seeks",
    "blurs",
    "fullscreen",
    "first_play_ms",
    "first_end_ms",
    "server_ms",
    "too_fast",
    "saved_at",
]


def chosen_side(choice: str) -> str:
    return "left" if choice.startswith("left") else "right" if choice.startswith("right") else "undecided"


def rows(spec: dict, data: dict) -> list[dict]:
    """One row per answered trial; winner is the condition chosen ('tie' for undecided)."""
    out = []
    for p in data["participants"]:
        by_trial = {r["trial"]: r for r in p["responses"]}
        for i, t in enumerate(p["schedule"]):
            r = by_trial.get(t["id"])
            if r is None:
                continue
            ev = r.get("events", [])
            kinds = [e["type"] for e in ev]

            def first(kind: str, ev=ev):
                return next((e["t"] for e in ev if e["type"] == kind), None)

            s = chosen_side(r["choice"])
            a, b = spec["contrasts"][t["contrast"]] if t["kind"] == "pair" else (t["left"], t["right"])
            out.append(
                {
                    "study": data["study"],
                    "participant": p["serial"],
                    "pid": p["pid"],
                    "status": p["status"],
                    "trial": t["id"],
                    "index": i,
                    "kind": t["kind"],
                    "contrast": t.get("contrast", ""),
                    "clip": t["clip"],
                    "left": t["left"],
                    "right": t["right"],
                    "a": a,
                    "b": b,
                    "choice": r["choice"],
                    "chosen_side": s,
                    "winner": "tie" if s == "undecided" else t[s],
                    "strength": 2 if r["choice"].endswith("-much") else (0 if s == "undecided" else 1),
                    "expect": t.get("expect", ""),
                    "response_ms": r["responseMs"],
                    "plays": kinds.count("play"),
                    "replays": kinds.count("replay"),
                    "seeks": kinds.count("seek"),
                    "blurs": kinds.count("blur"),
                    "fullscreen": kinds.count("fullscreen"),
                    "first_play_ms": first("play"),
                    "first_end_ms": first("ended"),
                    "server_ms": r.get("serverMs"),
                    "too_fast": bool(r.get("tooFast")),
                    "saved_at": r["savedAt"],
                }
            )
    return out


def tidy_csv(spec: dict, data: dict) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, COLUMNS, lineterminator="\n")
    w.writeheader()
    for r in rows(spec, data):
        w.writerow(r)
    return buf.getvalue()


def status(spec: dict, counts: dict) -> dict:
    """The dashboard's numbers from Store.status (counts kept by the database, not a full export)."""
    shown = {}
    for key, n in counts["shown"].items():
        contrast, _, clip = key.partition(":")
        shown[f"{'/'.join(spec['contrasts'][int(contrast)])} · {clip}"] = n
    return {
        "study": spec["id"],
        "participants": dict(sorted(counts["participants"].items())),
        "answers": counts["answers"],
        "itemsShown": dict(sorted(shown.items())),
    }


def dashboard_html(spec: dict, st: dict) -> str:
    def table(d: dict) -> str:
        return "".join(f"<tr><th>{html.escape(str(k))}</th><td>{v}</td></tr>" for k, v in d.items()) or (
            "<tr><td>none yet</td></tr>"
        )

    return f"""<!doctype html><html lang="en"><head><meta charset="utf-8"><meta http-equiv="refresh" content="10">
<title>{html.escape(spec["id"])} — study dashboard</title>
<style>body{{font:15px system-ui;margin:2em;max-width:60em}}table{{border-collapse:collapse;margin:1em 0}}
th,td{{border:1px solid #ccc;padding:.3em .7em;text-align:left}}</style></head><body>
<h1>{html.escape(spec.get("title", spec["id"]))}</h1>
<p>{st["answers"]} answers saved. This page refreshes every 10 s.
<a href="/admin/export.csv">Per-trial CSV</a> · <a href="/admin/export.json">raw JSON</a></p>
<h2>Participants</h2><table>{table(st["participants"])}</table>
<h2>Pairs shown (active and completed schedules)</h2><table>{table(st["itemsShown"])}</table>
</body></html>"""
