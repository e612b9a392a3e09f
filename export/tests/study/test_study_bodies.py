"""What a client may send the study server: non-finite numbers, oversized integers, deep nesting, bodies that do
not parse — each refused with 400 and a message naming the problem, nothing stored, the export still whole. Every
test runs `serve`'s app on SQLite and on PostgreSQL."""

import json

import httpx
import pytest
from study_helpers import Participant, serving, small_spec

from s2m.study.jsonbody import BadBody, nesting, parse
from s2m.study.spec import study_contract


@pytest.fixture
def study(tmp_path, study_db):
    spec = small_spec(tmp_path / "s")
    with serving(spec, tmp_path / "s", study_db, rate_ip=None) as (base, store):
        p = Participant(base)
        assert p.start().status_code == 201
        yield base, store, p


def post_raw(p: Participant, text: str) -> httpx.Response:
    return p.http.post(
        f"{p.base}/api/trials", content=text.encode(), headers={**p.headers(), "Content-Type": "application/json"}
    )


def trial_body(trial: str, response_ms: str = "1234", t: str = "10") -> str:
    return (
        f'{{"trial": "{trial}", "choice": "left", "responseMs": {response_ms}, '
        f'"events": [{{"type": "shown", "t": 0}}, {{"type": "play", "t": {t}}}]}}'
    )


def test_non_finite_numbers_are_refused_and_the_export_stays_readable(study):
    base, store, p = study
    first = p.state["schedule"][0]["id"]
    for bad in ("NaN", "Infinity", "-Infinity", "1e999", "-1e999"):
        for body in (trial_body(first, response_ms=bad), trial_body(first, t=bad)):
            r = post_raw(p, body)
            assert r.status_code == 400, (bad, r.text)
            assert "finite" in r.json()["error"], r.text
    assert store.answered(1) == {}
    assert p.answer(first, "left").status_code == 200
    export = httpx.get(f"{base}/admin/export.json", auth=("r", "pw"))
    assert export.status_code == 200 and len(export.json()["participants"][0]["responses"]) == 1
    assert httpx.get(f"{base}/admin/export.csv", auth=("r", "pw")).status_code == 200


def test_a_nan_response_time_is_a_400_not_a_false_conflict(study):
    _, store, p = study
    first = p.state["schedule"][0]["id"]
    r = post_raw(p, trial_body(first, response_ms="NaN"))
    assert r.status_code == 400 and "already answered" not in r.text
    assert p.answer(first, "left").json()["stored"] is True  # the trial is still open for its real answer


def test_too_deep_too_long_and_unparsable_bodies_are_400(study):
    base, store, p = study
    first = p.state["schedule"][0]["id"]
    deep = "[" * 30_000 + "]" * 30_000
    digits = "9" * 5000
    cases = {
        "nested deeper": deep,
        "digits is too long": trial_body(first, response_ms=digits),
        "not valid JSON": '{"trial": ',
        "not UTF-8": "\udcff",
    }
    for why, text in cases.items():
        raw = text.encode("utf-8", "surrogateescape")
        r = p.http.post(f"{base}/api/trials", content=raw, headers={**p.headers(), "Content-Type": "application/json"})
        assert r.status_code == 400, (why, r.status_code, r.text[:200])
        assert why in r.json()["error"], r.text
        s = p.http.post(
            f"{base}/api/session", content=raw, headers={"Origin": base, "Content-Type": "application/json"}
        )
        assert s.status_code == 400, (why, s.text[:200])
    assert store.answered(1) == {}
    with store.engine.connect() as c:
        from sqlalchemy import text

        assert c.execute(text("select count(*) from participants")).scalar() == 1  # no session from a bad body


def test_every_number_of_the_submission_is_bounded():
    """The schema bounds every number (JSON Schema cannot say 'finite'; the parser does), and the server's
    checks reject what is outside them."""
    found = []

    def walk(node, where):
        if isinstance(node, dict):
            if node.get("type") in ("number", "integer"):
                found.append(where)
                assert "minimum" in node and "maximum" in node, f"{where} is not bounded"
            for k, v in node.items():
                walk(v, f"{where}/{k}")

    walk(study_contract()["submission"], "submission")
    assert len(found) == 3  # responseMs, events/t, events/at


def test_out_of_range_numbers_are_422(study):
    _, store, p = study
    first = p.state["schedule"][0]["id"]
    for body in (trial_body(first, t="1e12"), trial_body(first, response_ms="1e12")):
        assert post_raw(p, body).status_code == 422
    assert store.answered(1) == {}


def test_the_parser_on_its_own():
    assert parse(b"") == {}
    assert parse(b'{"a": [1, 2.5, "[[[{"]}') == {"a": [1, 2.5, "[[[{"]}
    assert nesting('{"a": "[[[[[[[[[[[[", "b": [[1]]}') == 3
    for raw in (b"NaN", b"[Infinity]", b"1e400", b"1" * 19, b"[" * 9 + b"]" * 9, b"\xff", b"[1,]"):
        with pytest.raises(BadBody):
            parse(raw)
    assert parse(b"[" * 8 + b"]" * 8) is not None
    json.loads("1" * 19)  # what the standard parser would have taken
