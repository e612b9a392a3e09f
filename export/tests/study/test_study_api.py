"""The study server through its real HTTP API (uvicorn on loopback): a whole session, and every bad input refused
with its status and nothing stored wrongly."""

import httpx
import pytest
from study_helpers import Participant, as_instructed, serving, small_spec

PID = "0123456789abcdef01234567"
STUDY = "a" * 24
SESSION = "fedcba9876543210fedcba98"


@pytest.fixture
def study(tmp_path):
    spec = small_spec(tmp_path / "s")
    with serving(spec, tmp_path / "s", f"sqlite:///{tmp_path / 'db.sqlite'}") as (base, store):
        yield spec, base, store


def test_a_whole_session_resume_and_completion_code(study):
    spec, base, store = study
    p = Participant(base)
    assert p.start().status_code == 201
    sched = p.seen(store)
    assert len([t for t in sched if t["kind"] == "pair"]) == 6  # 2 contrasts × 3 clips
    assert {t["kind"] for t in sched} == {"pair", "attention", "sanity"}
    assert [t["id"] for t in p.state["schedule"]] == [t["id"] for t in sched]
    assert "completion" not in httpx.get(f"{base}/api/study").json()  # codes are the server's
    for t in sched[:3]:
        assert p.answer(t["id"], as_instructed(t)).json()["stored"] is True
    # a reload: the page presents its token again and resumes where it was, earlier answers kept
    again = httpx.post(f"{base}/api/session", headers=p.headers(), json={})
    assert again.status_code == 200
    st = again.json()["state"]
    assert st["next"] == 3 and set(st["answered"]) == {t["id"] for t in sched[:3]}
    assert p.finish().status_code == 409  # not all answered
    for t in sched[3:]:
        assert p.answer(t["id"], as_instructed(t, "right")).status_code == 200
    done = p.finish().json()
    assert done == {"status": "completed", "code": "OKCODE", "redirect": None}
    assert p.finish().json()["code"] == "OKCODE"  # idempotent
    assert p.answer(sched[0]["id"], "left").status_code == 409  # finished: no more answers


def test_failed_attention_check_gets_the_screen_out_code(study):
    _, base, store = study
    p = Participant(base)
    p.start()
    for t in p.seen(store):
        wrong = {"left": "right", "right": "left"}.get(t.get("expect"), "left")
        p.answer(t["id"], wrong if t["kind"] == "attention" else "left")
    assert p.finish().json()["status"] == "screened_out"
    assert p.finish().json()["code"] == "SCREENED"


def test_tokens_trials_and_bodies_are_checked(study):
    spec, base, store = study
    a, b = Participant(base), Participant(base)
    a.start(), b.start()
    ta, tb = a.state["schedule"][0]["id"], b.state["schedule"][0]["id"]
    h = {"Origin": base}
    body = {"trial": ta, "choice": "left", "responseMs": 5, "events": []}
    assert httpx.post(f"{base}/api/trials", json=body, headers=h).status_code == 401  # no token
    assert httpx.post(f"{base}/api/trials", json=body, headers={**h, "X-Study-Token": "nope"}).status_code == 401
    assert httpx.get(f"{base}/api/state", params={"token": a.token}).status_code == 401  # never from the URL
    assert a.answer(tb, "left").status_code == 403  # another participant's trial
    assert a.answer("p99t0", "left").status_code == 403
    bad = [
        ({"trial": ta, "choice": "left"}, 422),  # fields missing
        ({**body, "choice": "maybe"}, 422),
        ({**body, "responseMs": -1}, 422),
        ({**body, "extra": 1}, 422),
        ({**body, "events": [{"type": "hack", "t": 0}]}, 422),
        ({**body, "choice": "left-much"}, 422),  # a 5-level answer in a 3-level study
    ]
    for payload, status in bad:
        r = httpx.post(f"{base}/api/trials", json=payload, headers=a.headers())
        assert r.status_code == status, (payload, r.text)
        assert "error" in r.json()
    r = httpx.post(
        f"{base}/api/trials", content=b"{not json", headers={**a.headers(), "Content-Type": "application/json"}
    )
    assert r.status_code == 400
    big = {**body, "comment": "x" * 70_000}
    assert httpx.post(f"{base}/api/trials", json=big, headers=a.headers()).status_code == 413
    assert (
        httpx.post(f"{base}/api/trials", json=body, headers={"X-Study-Token": a.token}).status_code == 403
    )  # no Origin
    evil = {"X-Study-Token": a.token, "Origin": "https://evil.example"}
    assert httpx.post(f"{base}/api/trials", json=body, headers=evil).status_code == 403
    assert store.answered(1) == {} and store.answered(2) == {}  # nothing of the above was stored
    # a replay: the same body again is acknowledged, not stored twice; a different answer is refused
    assert a.answer(ta, "left").json()["stored"] is True
    rep = a.answer(ta, "left").json()
    assert rep["stored"] is False and rep["duplicate"] is True
    assert a.answer(ta, "right").status_code == 409
    saved = store.answered(1)
    assert list(saved) == [ta] and saved[ta]["choice"] == "left"


def test_prolific_ids_are_validated_and_one_session_per_pid(tmp_path):
    spec = small_spec(tmp_path / "s", prolific=True)
    with serving(spec, tmp_path / "s", f"sqlite:///{tmp_path / 'db.sqlite'}") as (base, store):
        good = {"PROLIFIC_PID": PID, "STUDY_ID": STUDY, "SESSION_ID": SESSION}
        for wrong in [
            {},
            {**good, "PROLIFIC_PID": "x" * 24},
            {**good, "PROLIFIC_PID": PID.upper()},
            {**good, "STUDY_ID": "b" * 24},
            {**good, "SESSION_ID": "1"},
        ]:
            r = Participant(base).start(wrong)
            assert r.status_code == 422, (wrong, r.text)
        assert Participant(base).start().status_code == 422  # the anonymous link is closed in Prolific mode
        first = Participant(base)
        assert first.start(good).status_code == 201
        second = Participant(base).start(good)
        assert second.status_code == 409 and "another session" in second.json()["error"]
        with store.engine.connect() as c:
            from sqlalchemy import text

            assert c.execute(text("select count(*) from participants")).scalar() == 1


def test_flooding_is_rate_limited(tmp_path):
    spec = small_spec(tmp_path / "s")
    with serving(spec, tmp_path / "s", f"sqlite:///{tmp_path / 'db.sqlite'}", rate_ip=(5, 10)) as (base, _):
        codes = [httpx.get(f"{base}/api/study").status_code for _ in range(40)]
        assert codes[:10] == [200] * 10 and 429 in codes
    with serving(spec, tmp_path / "s", f"sqlite:///{tmp_path / 'db2.sqlite'}", rate_ip=None, rate_token=(2, 5)) as (
        base,
        store,
    ):
        p = Participant(base)
        p.start()
        codes = [httpx.get(f"{base}/api/state", headers=p.headers()).status_code for _ in range(30)]
        assert 429 in codes and codes[:5] == [200] * 5


def test_the_researcher_views_need_the_password(study):
    spec, base, _ = study
    p = Participant(base)
    p.start()
    t = p.state["schedule"][0]
    p.answer(t["id"], "left")
    assert httpx.get(f"{base}/admin").status_code == 401
    assert httpx.get(f"{base}/admin/export.csv", auth=("r", "wrong")).status_code == 401
    csv = httpx.get(f"{base}/admin/export.csv", auth=("r", "pw")).text.splitlines()
    assert csv[0].startswith("study,participant,pid,status,trial") and len(csv) == 2
    raw = httpx.get(f"{base}/admin/export.json", auth=("r", "pw")).json()
    assert raw["participants"][0]["responses"][0]["trial"] == t["id"] and "token_hash" not in raw["participants"][0]
    assert "answers saved" in httpx.get(f"{base}/admin", auth=("r", "pw")).text


def test_stale_slots_are_released(tmp_path):
    """A participant silent past the timeout loses the slot: balance is counted over the others (the next two
    participants cover every pair exactly once); the stale token is told so (410)."""
    spec = small_spec(tmp_path / "s", trials=3, timeout=1)
    with serving(spec, tmp_path / "s", f"sqlite:///{tmp_path / 'db.sqlite'}") as (base, store):
        a = Participant(base)
        a.start()
        with store.engine.begin() as c:
            from sqlalchemy import text

            c.execute(text("update participants set last_seen = last_seen - 3600"))
        b, c_ = Participant(base), Participant(base)
        b.start(), c_.start()
        data = store.export("t-study")  # the researcher's view: the schedules with their contrasts
        pairs = sorted(
            (t["contrast"], t["clip"]) for p in data["participants"][1:] for t in p["schedule"] if t["kind"] == "pair"
        )
        assert pairs == sorted((k, f"c{i}") for k in (0, 1) for i in (1, 2, 3))
        assert httpx.get(f"{base}/api/state", headers=a.headers()).status_code == 410
        data = store.export("t-study")
        assert [p["status"] for p in data["participants"]] == ["expired", "active", "active"]
