"""Blinding, through `serve`'s app on SQLite and on PostgreSQL: no response or URL the participant's page sees
names a condition, a model or a reference; the stimuli behind the opaque tokens are the right ones; the researcher
keeps the real ids."""

import json

import httpx
import numpy as np
import pytest
from study_helpers import Participant, as_instructed, serving, small_spec

from s2m.study.blind import KEY_FILE, Blinding, study_key

CONDITIONS = ("s2mnetmodel", "jinbaseline", "truthmotion")


@pytest.fixture
def folder(tmp_path):
    spec = small_spec(tmp_path / "s", conditions=CONDITIONS, contrasts=(CONDITIONS[:2], CONDITIONS[::2]))
    spec["conditions"][0].update(kind="model", model="s2m-small-frames", label="S2M-Net small")
    spec["conditions"][1].update(kind="model", model="jin2019-small", label="Jin et al. 2019")
    for k, clip in enumerate(spec["clips"]):  # each condition's motion distinct, to check which file is served
        for j, cond in enumerate(CONDITIONS):
            (tmp_path / "s" / clip["motion"][cond]).write_bytes(np.full((30, 132), 10 * k + j, "<f4").tobytes())
    (tmp_path / "s" / "spec.json").write_text(json.dumps(spec))
    return tmp_path / "s"


def forbidden(spec: dict) -> list[str]:
    words = set(CONDITIONS) | {"ground-truth", "reference", "jin2019", "s2m-small", "Jin et al", "S2M-Net"}
    for c in spec["conditions"]:
        words |= {c["id"], c.get("label", ""), c.get("model", "")}
    return sorted(w for w in words if w)


def test_the_participant_never_sees_a_condition_or_model_name(folder, study_db):
    spec = json.loads((folder / "spec.json").read_text())
    with serving(spec, folder, study_db, rate_ip=None) as (base, store):
        seen: list[tuple[str, str]] = []  # (url, body) of every participant-facing response

        def get(path, **kw):
            r = httpx.get(f"{base}/{path}", **kw)
            seen.append((path, r.text if "json" in r.headers.get("content-type", "") else ""))
            return r

        public = get("api/study").json()
        p = Participant(base)
        r = p.start()
        seen.append(("api/session", r.text))
        state = get("api/state", headers=p.headers()).json()["state"]
        for t in p.seen(store):
            r = p.answer(t["id"], as_instructed(t))
            seen.append(("api/trials", r.text))
        seen.append(("api/heartbeat", httpx.post(f"{base}/api/heartbeat", headers=p.headers()).text))
        seen.append(("api/finish", p.finish().text))
        urls = [clip["audio"] for clip in public["clips"]]
        urls += [f"stimuli/t/{t['id']}/{t[side]}.f32" for t in state["schedule"] for side in ("left", "right")]
        urls += [f"stimuli/t/{t['id']}/{t['note']}.png" for t in state["schedule"]]
        for u in urls:
            r = get(u)
            assert r.status_code == 200, u
            if "/t/" in u:  # no header ties the two sides of a trial (the identical pair's) to one file
                assert "etag" not in r.headers and "last-modified" not in r.headers, u
        words = forbidden(spec)
        for url, body in seen:
            for w in words:
                assert w not in url and w not in body, f"{w!r} in {url}: {body[:300]}"
        # the bytes behind each side's name are that condition's, as the researcher's schedule says
        data = store.export(spec["id"])["participants"][0]
        for pub, t in zip(state["schedule"], data["schedule"], strict=True):
            for side in ("left", "right"):
                got = httpx.get(f"{base}/stimuli/t/{t['id']}/{pub[side]}.f32").content
                assert got == (folder / spec_clip(spec, t["clip"])[t[side]]).read_bytes()
        assert data["schedule"][0]["left"] in CONDITIONS  # the researcher's export keeps the real ids


def spec_clip(spec: dict, clip: str) -> dict:
    return next(c for c in spec["clips"] if c["id"] == clip)["motion"]


def test_only_the_listed_stimuli_are_served(folder, tmp_path):
    spec = json.loads((folder / "spec.json").read_text())
    with serving(spec, folder, f"sqlite:///{tmp_path / 'db.sqlite'}") as (base, _):
        for path in (
            "stimuli/c1/s2mnetmodel.f32",  # the real file name
            "stimuli/c1/motion.f32",
            "stimuli/c1/s2mnetmodel-P1.bvh",
            f"stimuli/c1/%2e%2e/%2e%2e/{KEY_FILE}",
            f"stimuli/c1/%2e%2e/%2e%2e/{KEY_FILE}",
            KEY_FILE,
            "spec.json",
        ):
            assert httpx.get(f"{base}/{path}").status_code == 404, path
        # the researcher's views (what the WebM render reads) need the password
        assert httpx.get(f"{base}/admin/spec.json").status_code == 401
        assert httpx.get(f"{base}/admin/stimuli/c1/s2mnetmodel.f32").status_code == 401
        full = httpx.get(f"{base}/admin/spec.json", auth=("r", "pw")).json()
        assert [c["id"] for c in full["conditions"]] == list(CONDITIONS)
        raw = httpx.get(f"{base}/admin/stimuli/c1/s2mnetmodel.f32", auth=("r", "pw"))
        assert raw.content == (folder / "stimuli/c1/s2mnetmodel.f32").read_bytes()
        assert httpx.get(f"{base}/admin/stimuli/%2e%2e/spec.json", auth=("r", "pw")).status_code == 404


def test_names_are_stable_per_study_and_differ_between_trials_and_studies(folder, tmp_path):
    spec = json.loads((folder / "spec.json").read_text())
    a = Blinding(spec, study_key(folder))
    names = {(t, side): a.token(t, side) for t in ("p1t0", "p1t1", "p2t0") for side in ("left", "right", "note")}
    again = Blinding(spec, study_key(folder))  # another server process, the same key file
    assert {k: again.token(*k) for k in names} == names
    assert (folder / KEY_FILE).stat().st_mode & 0o077 == 0  # readable by its owner only
    assert len(set(names.values())) == len(names)  # no two sides or trials share a name
    other = small_spec(tmp_path / "o", conditions=CONDITIONS, contrasts=(CONDITIONS[:2],))
    b = Blinding(other | {"id": "other"}, study_key(tmp_path / "o"))
    assert {b.token(*k) for k in names}.isdisjoint(names.values())


def test_a_trials_files_are_only_its_own(folder, study_db):
    """Another trial's, another participant's or a forged name is 404; a side is never served as the note."""
    spec = json.loads((folder / "spec.json").read_text())
    with serving(spec, folder, study_db, rate_ip=None) as (base, store):
        p, q = Participant(base), Participant(base)
        p.start(), q.start()
        t, u = p.state["schedule"][0], q.state["schedule"][0]
        assert httpx.get(f"{base}/stimuli/t/{t['id']}/{t['left']}.f32").status_code == 200
        for path in (
            f"{u['id']}/{t['left']}.f32",  # p's name under q's trial
            f"{t['id']}/{u['left']}.f32",
            f"{t['id']}/{t['left']}.png",  # a side as a note
            f"{t['id']}/{t['note']}.f32",  # the note as a side
            f"{t['id']}/{'0' * 24}.f32",
            f"p99t0/{t['left']}.f32",  # no such participant
            f"x/{t['left']}.f32",
            f"{t['id']}/{t['left']}",
        ):
            assert httpx.get(f"{base}/stimuli/t/{path}").status_code == 404, path
