"""Attacks on what a request carries, each replayed through
`serve`'s app on loopback, on SQLite and on PostgreSQL where storage is involved: a body built to make the parser
quadratic, a lone surrogate in an answer, bots that read every participant response, admin password guessing, and
an expired Prolific participant in a new browser. The network-edge attacks are in test_study_flood.py."""

import contextlib
import hashlib
import io
import json
import threading
import time

import httpx
import pytest
from PIL import Image
from sqlalchemy import text
from study_helpers import Participant, as_instructed, serving, small_spec

from s2m.study.guard import Backoff
from s2m.study.jsonbody import parse
from s2m.study.notes import BYTES

PROLIFIC = {"PROLIFIC_PID": "0123456789abcdef01234567", "STUDY_ID": "a" * 24, "SESSION_ID": "fedcba9876543210fedcba98"}


# — 1: one body froze the server (the string-stripping regex was quadratic) —

ATTACK = b'"' + b'\\"' * 32_000  # 64 KB: 19.8 s to parse before the fix


def test_the_quadratic_body_is_refused_at_once_while_others_are_served(tmp_path):
    spec = small_spec(tmp_path / "s")
    with serving(spec, tmp_path / "s", f"sqlite:///{tmp_path / 'db.sqlite'}", rate_ip=None) as (base, _):
        answered: list[tuple[int, float]] = []

        def attack():
            t0 = time.perf_counter()
            r = httpx.post(f"{base}/api/session", content=ATTACK, headers={"Origin": base}, timeout=60)
            answered.append((r.status_code, time.perf_counter() - t0))

        threads = [threading.Thread(target=attack) for _ in range(4)]
        for t in threads:
            t.start()
        t0 = time.perf_counter()
        other = httpx.get(f"{base}/api/study", timeout=60)
        other_s = time.perf_counter() - t0
        for t in threads:
            t.join()
        assert other.status_code == 200
        assert [s for s, _ in answered] == [400] * 4
        # before the fix: 18.8 s for the attack, 18.3 s for the other request (bounds far from both, not timings)
        assert max(s for _, s in answered) < 2 and other_s < 2, (answered, other_s)


@pytest.mark.parametrize(
    "body",
    [
        ATTACK,
        b'"' + b"\\\\" * 32_000 + b'"',
        b'["' + b"[{" * 32_000 + b'"]',
        b"[" * 32_768 + b"]" * 32_768,
        (b'{"a":"\\"[",' * 6000)[:65536],
    ],
    ids=["escaped-quotes", "backslashes", "brackets-in-a-string", "deep", "mixed"],
)
def test_a_64_kb_body_of_any_shape_is_read_in_linear_time(body):
    """The review's 64 KB body took 19.8 s to parse (16 KB: 1.2 s): each shape here must take under half a second
    at 64 KB, a bound far from the quadratic parser and far from this one's milliseconds on a busy machine (the
    timings and the 50 ms goal are the benchmark's, python -m s2m.study.bench_bodies)."""
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        with contextlib.suppress(ValueError):
            parse(body)
        best = min(best, time.perf_counter() - t0)
    print(f"{len(body)} B: {best * 1e3:.1f} ms")
    assert best < 0.5


# — 2: a lone surrogate broke the JSON export —


def test_a_lone_surrogate_is_kept_as_u_fffd_and_every_export_works(tmp_path, study_db):
    spec = small_spec(tmp_path / "s")
    with serving(spec, tmp_path / "s", study_db, rate_ip=None) as (base, store):
        p = Participant(base)
        p.start()
        first, second = (t["id"] for t in p.state["schedule"][:2])
        bad = {"trial": first, "choice": "left", "responseMs": 900.0, "events": [], "comment": "\ud800 x \udfff"}
        raw = json.dumps(bad).encode()  # ASCII with the escapes \ud800 and \udfff, as JSON.stringify sends them
        r = p.http.post(f"{base}/api/trials", content=raw, headers={**p.headers(), "Content-Type": "application/json"})
        assert r.status_code == 200 and r.json()["stored"] is True
        assert p.http.post(f"{base}/api/trials", content=raw, headers=p.headers()).json()["duplicate"] is True
        # a row stored before the fix, as the old server wrote it: the escape in the database itself
        pk = store.participant_by_token(p.token)["id"]
        old = json.dumps({"trial": second, "choice": "right", "responseMs": 900.0, "events": [], "comment": "\udbff"})
        with store.engine.begin() as c:
            c.execute(
                text(
                    "insert into responses (participant, trial, choice, response_ms, body, created) "
                    "values (:p, :t, 'right', 900, :b, 0)"
                ),
                {"p": pk, "t": second, "b": old},
            )
        export = httpx.get(f"{base}/admin/export.json", auth=("r", "pw"))
        assert export.status_code == 200, export.text[:200]
        answers = {a["trial"]: a for a in export.json()["participants"][0]["responses"]}
        assert answers[first]["comment"] == "\ufffd x \ufffd" and answers[second]["comment"] == "\ufffd"
        assert export.json()["repairedAnswers"] == 1  # the old row; the database is left as it was
        assert httpx.get(f"{base}/admin/export.csv", auth=("r", "pw")).status_code == 200


# — 4: bots read the attention checks from the API —


def bot_view(base: str, http: httpx.Client, p: Participant) -> list[dict]:
    """Everything a script gets from the participant API for each trial: the trial's JSON, and for its sides and its
    note the status, headers and bytes (the strategies below read them, and decode the note short of reading its
    glyphs: template matching and OCR are outside the threat model)."""
    view = []
    for t in p.state["schedule"]:
        files = {}
        for side, ext in (("left", "f32"), ("right", "f32"), ("note", "png")):
            r = http.get(f"{base}/stimuli/t/{t['id']}/{t[side]}.{ext}")
            assert r.status_code == 200
            files[side] = (dict(r.headers), r.content)
        view.append({"trial": t, "files": files})
    return view


def chunk_lengths(png: bytes) -> list[int]:
    """The lengths of a PNG's chunks, read from its bytes (no decoding)."""
    out, i = [], 8
    while i < len(png):
        n = int.from_bytes(png[i : i + 4], "big")
        out.append(n)
        i += 12 + n
    return out


def drawn_box(png: bytes) -> tuple[int, ...]:
    """The extent of the note's visible pixels (decoding the image, short of reading its glyphs)."""
    img = Image.open(io.BytesIO(png))
    return img.getchannel("A").getbbox() or (0, 0, 0, 0)


STRATEGIES = {
    "always left": lambda v: "left",
    "tokens in order": lambda v: "left" if v["trial"]["left"] < v["trial"]["right"] else "right",
    "note token parity": lambda v: "left" if int(v["trial"]["note"][-1], 16) % 2 else "right",
    "note bytes hash": lambda v: "left" if hashlib.sha256(v["files"]["note"][1]).digest()[0] & 1 else "right",
    "trial position": lambda v: "left" if int(v["trial"]["id"].rsplit("t", 1)[1]) % 2 else "right",
    "header set": lambda v: "left" if len(v["files"]["note"][0]) % 2 else "right",
    "note chunk lengths": lambda v: "left" if sum(chunk_lengths(v["files"]["note"][1])) % 2 else "right",
    "drawn box width": lambda v: "left" if (lambda b: b[2] - b[0])(drawn_box(v["files"]["note"][1])) % 2 else "right",
    "drawn box place": lambda v: "left" if drawn_box(v["files"]["note"][1])[0] % 2 else "right",
}


def test_a_script_that_reads_every_response_scores_at_chance_on_the_checks(tmp_path):
    spec = small_spec(tmp_path / "s", trials=2, attention=2)
    with (
        serving(spec, tmp_path / "s", f"sqlite:///{tmp_path / 'db.sqlite'}", rate_ip=None, rate_files=None) as (
            base,
            store,
        ),
        httpx.Client(timeout=30) as http,
    ):
        public = http.get(f"{base}/api/study").text
        hits = {name: 0 for name in STRATEGIES}
        checks = screened = 0
        for _ in range(100):
            p = Participant(base, http)
            p.start()
            truth = {t["id"]: t for t in p.seen(store)}
            view = bot_view(base, http, p)
            responses = [public, json.dumps(p.state)]
            assert all(w not in r for r in responses for w in ('"expect"', '"kind"', "attention", "sanity"))
            assert len({json.dumps(sorted(v["trial"])) for v in view}) == 1  # every trial has the same fields
            tokens = [v["trial"][k] for v in view for k in ("left", "right", "note")]
            assert len(set(tokens)) == len(tokens)  # no name repeats: the identical pair shows two
            assert {len(v["files"]["note"][1]) for v in view} == {BYTES}
            assert len({tuple(chunk_lengths(v["files"]["note"][1])) for v in view}) == 1  # one structure for all
            heads = [{k: h for k, h in v["files"][side][0].items() if k != "date"} for v in view for side in ("note",)]
            assert all(h == heads[0] for h in heads)  # the notes' headers are alike
            for v in view:
                t = truth[v["trial"]["id"]]
                if t["kind"] == "attention":
                    checks += 1
                    for name, pick in STRATEGIES.items():
                        hits[name] += pick(v) == t["expect"]
            for v in view:  # the bot answers with one strategy; the server scores the checks
                assert p.answer(v["trial"]["id"], STRATEGIES["tokens in order"](v)).status_code == 200
            screened += p.finish().json()["status"] == "screened_out"
    assert checks == 200
    rates = {name: n / checks for name, n in hits.items()}
    print("checks answered right, per strategy:", {k: round(v, 3) for k, v in rates.items()})
    for name, rate in rates.items():  # a blind guess between the two sides: 0.5 ± 0.035 (one standard error)
        assert 0.38 < rate < 0.62, f"{name}: {rate:.2f} of the checks"
    # both checks right by chance: a quarter of the bots pass (and none of the old way's all)
    assert 0.6 < screened / 100 < 0.9, screened


def test_a_person_who_reads_the_note_passes(tmp_path):
    spec = small_spec(tmp_path / "s", attention=2)
    with serving(spec, tmp_path / "s", f"sqlite:///{tmp_path / 'db.sqlite'}") as (base, store):
        p = Participant(base)
        p.start()
        for t in p.seen(store):
            assert p.answer(t["id"], as_instructed(t)).status_code == 200
        assert p.finish().json()["status"] == "completed"


# — 5: the admin password could be guessed as fast as the rate limit allowed —


def test_password_guessing_is_slowed_per_account(tmp_path, caplog):
    spec = small_spec(tmp_path / "s")
    db = f"sqlite:///{tmp_path / 'db.sqlite'}"
    with serving(spec, tmp_path / "s", db, rate_ip=None) as (base, store), httpx.Client() as http:
        codes = [http.get(f"{base}/admin/status.json", auth=("r", f"guess{k}")).status_code for k in range(300)]
        assert codes[:5] == [401] * 5
        assert codes.count(401) <= 6  # 300 guesses in about a second: five, then one per 6 s
        locked = http.get(f"{base}/admin/status.json", auth=("r", "pw"))  # even the right one waits its turn
        assert locked.status_code == 429 and 1 <= int(locked.headers["Retry-After"]) <= 6
        assert "one try per 6 s" in locked.json()["error"]
        store.app.state.admin.backoff.state["researcher"] = (5, time.monotonic() - 7)  # its turn came
        assert http.get(f"{base}/admin/status.json", auth=("r", "pw")).status_code == 200
        assert http.get(f"{base}/admin/status.json", auth=("r", "wrong")).status_code == 401  # count cleared
    assert any("wrong study password from 127.0.0.1" in r.message for r in caplog.records)


def test_the_backoff_allows_ten_tries_a_minute_after_five_failures():
    now = [0.0]
    b = Backoff()
    b.clock = lambda: now[0]
    tried = 0
    while now[0] < 600:  # a guesser trying every 0.1 s for ten minutes
        if b.wait("researcher") == 0:
            tried += 1
            b.failed("researcher")
        now[0] += 0.1
    assert tried <= 5 + 10 * 10 + 1, tried


# — 6: an expired Prolific participant in a new browser was told to continue elsewhere —


def test_the_same_prolific_id_in_a_new_browser_gets_the_timed_out_page(tmp_path, study_db):
    spec = small_spec(tmp_path / "s", timeout=1, prolific=True, timed_out="TIMEDOUT1")
    with serving(spec, tmp_path / "s", study_db) as (base, store):
        assert Participant(base).start(PROLIFIC).status_code == 201
        active = Participant(base).start(PROLIFIC)  # still within its slot: continue where it started
        assert active.status_code == 409 and "another session" in active.json()["error"]
        with store.engine.begin() as c:
            c.execute(text("update participants set last_seen = last_seen - 3600"))
        for _ in range(2):  # silent past the timeout, then expired in the database
            r = Participant(base).start(PROLIFIC)
            assert r.status_code == 410, r.text
            assert r.json()["code"] == "TIMEDOUT1" and r.json()["expired"] is True
        assert store.participant_by_pid(spec["id"], PROLIFIC["PROLIFIC_PID"])["status"] == "expired"
