"""A session's time, through `serve`'s app on SQLite and on PostgreSQL: the open page's heartbeat keeps the slot,
an expired session ends with its own answer (the timed-out code, or what to do on Prolific), and answers faster
than the clip could have played are flagged in the export and left out of the analysis."""

import time

import httpx
import pytest
from sqlalchemy import text
from study_helpers import Participant, serving, small_spec

from s2m.study import analyze

PROLIFIC = {"PROLIFIC_PID": "0123456789abcdef01234567", "STUDY_ID": "a" * 24, "SESSION_ID": "fedcba9876543210fedcba98"}


def age(store, seconds: float) -> None:
    """Every participant's last sign of life, `seconds` earlier."""
    with store.engine.begin() as c:
        c.execute(text("update participants set last_seen = last_seen - :s"), {"s": seconds})


def heartbeat(p: Participant) -> httpx.Response:
    return p.http.post(f"{p.base}/api/heartbeat", headers=p.headers())


def test_the_heartbeat_keeps_the_slot_through_a_long_sound_check(tmp_path, study_db):
    spec = small_spec(tmp_path / "s", timeout=1)  # a slot is released after 1 minute of silence
    with serving(spec, tmp_path / "s", study_db) as (base, store):
        p = Participant(base)
        p.start()
        assert httpx.get(f"{base}/api/study").json()["heartbeatSeconds"] <= 20  # a third of the timeout at most
        for _ in range(3):  # 3 × 50 s on the instructions and the sound check, the page beating all along
            age(store, 50)
            r = heartbeat(p)
            assert r.status_code == 200 and r.json() == {"status": "active"}
        assert httpx.get(f"{base}/api/state", headers=p.headers()).status_code == 200
        assert p.answer(p.state["schedule"][0]["id"], "left").status_code == 200
        assert httpx.post(f"{base}/api/heartbeat", headers={"X-Study-Token": p.token}).status_code == 403  # no Origin


def test_an_expired_prolific_session_gets_the_timed_out_code(tmp_path, study_db):
    spec = small_spec(tmp_path / "s", timeout=1, prolific=True, timed_out="TIMEDOUT1")
    with serving(spec, tmp_path / "s", study_db) as (base, store):
        p = Participant(base)
        assert p.start(PROLIFIC).status_code == 201
        age(store, 3600)
        for r in (
            heartbeat(p),
            httpx.post(f"{base}/api/session", json={}, headers=p.headers()),  # the page's reload
            httpx.get(f"{base}/api/state", headers=p.headers()),
        ):
            assert r.status_code == 410
            body = r.json()
            assert body["expired"] is True and body["code"] == "TIMEDOUT1"
            assert body["redirect"] == "https://app.prolific.com/submissions/complete?cc=TIMEDOUT1"
            assert "Prolific" in body["error"]
        assert store.export(spec["id"])["participants"][0]["status"] == "expired"


def test_an_expired_prolific_session_without_a_code_is_told_to_return_the_study(tmp_path, study_db):
    spec = small_spec(tmp_path / "s", timeout=1, prolific=True)
    with serving(spec, tmp_path / "s", study_db) as (base, store):
        p = Participant(base)
        p.start(PROLIFIC)
        age(store, 3600)
        body = heartbeat(p).json()
        assert body["code"] is None and body["redirect"] is None and "return your submission" in body["error"]


def test_answers_faster_than_the_clip_are_flagged(tmp_path, study_db):
    spec = small_spec(tmp_path / "s", min_trial_seconds=None, trials=2, attention=0, identical=False)  # 1 s clips
    with serving(spec, tmp_path / "s", study_db, rate_ip=None) as (base, store):
        p = Participant(base)
        p.start()
        first, second = (t["id"] for t in p.state["schedule"])
        assert p.answer(first, "left").status_code == 200  # 0 s after the session started: a script
        time.sleep(1.1)
        assert p.answer(second, "left").status_code == 200  # after the clip's length
        assert p.finish().json()["status"] == "completed"
        rs = store.export(spec["id"])["participants"][0]["responses"]
        assert [r["tooFast"] for r in rs] == [True, False]
        assert rs[0]["serverMs"] < 1000 <= rs[1]["serverMs"]
        csv = httpx.get(f"{base}/admin/export.csv", auth=("r", "pw")).text.splitlines()
        head = csv[0].split(",")
        assert "too_fast" in head and "server_ms" in head
        flags = [dict(zip(head, line.split(","), strict=True))["too_fast"] for line in csv[1:]]
        assert flags == ["True", "False"]
        res = analyze.analyze(spec, store.export(spec["id"]), bootstrap=10)
        assert res["tooFast"] == {"answers": 1, "participants": 1}
        c = res["contrasts"]
        assert sum(x["wins"] + x["ties"] + x["losses"] for x in c) == 1  # the flagged answer left out


def test_the_minimum_trial_time_is_the_specs_to_set(tmp_path):
    from s2m.study.spec import SpecError, min_trial_ms

    spec = small_spec(tmp_path / "s", min_trial_seconds=None)
    assert min_trial_ms(spec, spec["clips"][0]) == 1000  # the clip's length
    assert min_trial_ms({**spec, "minTrialSeconds": 2.5}, spec["clips"][0]) == 2500
    with pytest.raises(SpecError, match="minTrialSeconds"):
        small_spec(tmp_path / "t", min_trial_seconds=-1)


def test_no_answer_is_stored_for_a_session_that_ended_meanwhile(tmp_path, study_db):
    """The server checks the session before it reads the answer; the database checks it again as it stores it, so
    an answer racing the session's expiry is refused, not kept."""
    from s2m.study.db import Store

    spec = small_spec(tmp_path / "s")
    store = Store(study_db)
    p = store.create_participant(spec, pid="p", mode="anonymous", token="t" * 43)
    store.finish(p["id"], "expired", None)
    body = {"trial": p["schedule"][0]["id"], "choice": "left", "responseMs": 5.0, "events": []}
    assert store.save_response(p["id"], body) == "closed"
    assert store.answered(p["id"]) == {}
    store.engine.dispose()
