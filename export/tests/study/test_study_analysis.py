"""Simulated participants with a planted preference through the real HTTP API: the schedule's balance holds exactly
and the analysis recovers the preference; the statistics on known cases; a server killed mid-study loses nothing."""

import re
import signal

import httpx
import numpy as np
import pytest
from study_helpers import Participant, choose, server_process, serving, small_spec

from s2m.study import analyze, stats


def run_participants(base: str, store, n: int, prefer: str, seed: int = 0) -> None:
    rng = np.random.default_rng(seed)
    with httpx.Client(timeout=30) as http:
        for _ in range(n):
            p = Participant(base, http)
            assert p.start().status_code == 201
            for t in p.seen(store):
                assert p.answer(t["id"], choose(t, prefer, rng)).status_code == 200
            assert p.finish().json()["status"] == "completed"


def test_planted_preference_is_recovered_and_balance_is_exact(tmp_path):
    spec = small_spec(tmp_path / "s", trials=3)  # 6 pairs, 3 per participant: 40 participants see each pair 20 times
    # every simulated participant is on loopback: one address, so the per-address limit is off here
    with serving(spec, tmp_path / "s", f"sqlite:///{tmp_path / 'db.sqlite'}", rate_ip=None) as (base, store):
        run_participants(base, store, 40, prefer="A")
        data = store.export(spec["id"])
    shown: dict = {}
    a_left: dict = {}
    for p in data["participants"]:
        pairs = [t for t in p["schedule"] if t["kind"] == "pair"]
        assert len(pairs) == 3
        for c in (0, 1):  # within a participant and contrast, A is left in half (± one) of the trials
            sides = [t["aLeft"] for t in pairs if t["contrast"] == c]
            assert abs(sum(sides) - (len(sides) - sum(sides))) <= 1
        for t in pairs:
            shown[(t["contrast"], t["clip"])] = shown.get((t["contrast"], t["clip"]), 0) + 1
            a_left[t["contrast"]] = a_left.get(t["contrast"], 0) + (1 if t["aLeft"] else -1)
    assert sorted(shown.values()) == [20] * 6, shown  # every contrast × clip equally often, exactly
    assert all(abs(v) <= 1 for v in a_left.values()), a_left  # and A left as often as right across the study
    res = analyze.write(spec, data, tmp_path / "report", bootstrap=200)
    assert res["participants"]["included"] == 40
    for c in res["contrasts"]:
        share = c["wins"] / (c["wins"] + c["losses"])
        print(
            f"A vs {c['b']}: {c['wins']}/{c['ties']}/{c['losses']}, share {share:.2f}, p_t {c['p_t']:.2g}, "
            f"p_holm {c['p_t_holm']:.2g}, Wilcoxon {c['p_wilcoxon']:.2g}, sign {c['p_sign']:.2g}"
        )
        assert 0.6 < share < 0.8  # planted 0.7
        assert c["p_t_holm"] < 0.01 and c["p_wilcoxon"] < 0.01
        assert c["p_sign_holm"] < 0.05  # one vote per participant (1–2 trials each): the weaker test
    assert res["warning"] is None and res["participants"]["needed"]["participants"] <= 40
    bt = {b["condition"]: b for b in res["bradleyTerry"]}
    assert bt["A"]["logStrength"] > bt["B"]["logStrength"] and bt["A"]["ci95"][0] > bt["B"]["ci95"][1]
    assert res["position"]["p"] > 0.01  # no side was planted
    report = (tmp_path / "report" / "report.md").read_text()
    assert "| A (A) vs B (B) |" in report and (tmp_path / "report" / "answers.png").stat().st_size > 5000


def test_no_preference_is_not_found():
    rng = np.random.default_rng(3)
    rows = []
    for p in range(30):
        for _ in range(6):
            w = rng.choice(["A", "B", "tie"], p=[0.4, 0.4, 0.2])
            rows.append(
                {
                    "kind": "pair",
                    "participant": p,
                    "a": "A",
                    "b": "B",
                    "left": "A",
                    "right": "B",
                    "winner": w,
                    "chosen_side": {"A": "left", "B": "right", "tie": "undecided"}[w],
                }
            )
    c = stats.contrast_counts(rows, "A", "B")
    t = stats.tests(c)
    assert t["p_t"] > 0.05 and t["p_sign"] > 0.05


def test_holm_and_bradley_terry_on_known_cases():
    assert stats.holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])
    assert np.isnan(stats.holm([float("nan"), 0.5])[0])
    # A beats B 3:1, B beats C 3:1 → log-strength gaps of about log 3 each (the half-win prior shrinks them)
    rows = []
    for win, lose, n in [("A", "B", 30), ("B", "A", 10), ("B", "C", 30), ("C", "B", 10)]:
        rows += [{"kind": "pair", "left": win, "right": lose, "winner": win}] * n
    s = stats.bradley_terry(rows, ["A", "B", "C"])
    assert s[0] - s[1] == pytest.approx(np.log(3), abs=0.1) and s[1] - s[2] == pytest.approx(np.log(3), abs=0.1)


def test_power_by_simulation_grows_with_participants():
    lo = stats.power(8, 5, 0.7, 0.2, 0.05, runs=400)
    hi = stats.power(40, 5, 0.7, 0.2, 0.05, runs=400)
    print(f"power at 8 participants {lo:.2f}, at 40 {hi:.2f}")
    assert lo < hi and hi > 0.9
    assert stats.power(40, 5, 0.5, 0.2, 0.05, runs=400) < 0.1  # no effect: about α


def test_killing_the_server_mid_study_loses_no_saved_trial(tmp_path):
    """SIGKILL the real server process after some acknowledged answers: a new server on the same database has every
    one of them, and the participant resumes at the next trial."""
    folder = tmp_path / "s"
    small_spec(folder)
    db = f"sqlite:///{tmp_path / 'db.sqlite'}"
    proc, base = server_process(folder, db)
    p = Participant(base)
    p.start()
    acked = []
    for t in p.state["schedule"][:4]:
        if p.answer(t["id"], "left").status_code == 200:
            acked.append(t["id"])
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    proc, base = server_process(folder, db)
    try:
        p.base = base
        st = httpx.get(f"{base}/api/state", headers=p.headers()).json()["state"]
        assert sorted(st["answered"]) == sorted(acked) and len(acked) == 4
        assert st["next"] == 4
    finally:
        proc.kill()
        proc.wait()


def always_a(a: str):
    """A participant who always prefers condition a (as they see it on the screen) and reads the checks' notes."""

    def pick(t: dict) -> str:
        if t["kind"] == "attention":
            return t["expect"]
        return "left" if t["left"] == a else "right" if t["right"] == a else "undecided"

    return pick


def test_two_participants_who_always_chose_a_are_too_few(tmp_path, study_db):
    """The report says so first (with the number a power simulation asks for), gives no infinite t, no interval of
    zero width, and counts each participant once in the sign test."""
    spec = small_spec(tmp_path / "s")
    with serving(spec, tmp_path / "s", study_db, rate_ip=None) as (base, store):
        pick = always_a("A")
        for _ in range(2):
            p = Participant(base)
            p.start()
            for t in p.seen(store):
                assert p.answer(t["id"], pick(t)).status_code == 200
            assert p.finish().json()["status"] == "completed"
        data = store.export(spec["id"])
    res = analyze.write(spec, data, tmp_path / "report", bootstrap=50)
    need = res["participants"]["needed"]["participants"]
    assert need > 2 and res["warning"].startswith("Too few participants") and f"about {need}" in res["warning"]
    for c in res["contrasts"]:
        assert (c["wins"], c["losses"]) == (6, 0)
        assert np.isnan(c["t"]) and np.isnan(c["p_t"]) and "no variance" in c["undefined"]
        assert c["votes_a"] == 2 and c["p_sign"] == pytest.approx(0.5)  # two votes, not six trials
    assert all(np.isnan(b["ci95"]).all() for b in res["bradleyTerry"])
    assert "2 participant(s)" in res["bradleyTerryInterval"]
    report = (tmp_path / "report" / "report.md").read_text()
    assert report.index("Too few participants") < report.index("| contrast |")
    assert not re.search(r"\binf\b|∞", report) and "undefined (no variance)" in report
    assert "[0.00, 0.00]" not in report and "| undefined |" in report


def test_the_sign_test_counts_participants_not_trials():
    rows = [{"kind": "pair", "participant": 0, "a": "A", "b": "B", "winner": "A"}] * 20
    rows += [{"kind": "pair", "participant": k, "a": "A", "b": "B", "winner": "B"} for k in range(1, 7)]
    t = stats.tests(stats.contrast_counts(rows, "A", "B"))
    assert (t["votes_a"], t["votes_b"], t["votes_even"]) == (1, 6, 0)
    assert t["p_sign"] == pytest.approx(0.125)  # pooled over trials, 20 of 26 for A would have read p ≈ 0.009


def test_participants_who_all_answered_alike_give_no_zero_width_interval():
    rows = [
        {"kind": "pair", "participant": k, "left": "A", "right": "B", "winner": "A"}
        for k in range(10)
        for _ in range(3)
    ]
    ci, why = stats.bt_bootstrap(rows, ["A", "B"], n=50)
    assert np.isnan(ci).all() and "alike" in why
    assert stats.power(2, 1, 0.99, 0.0, 0.05, runs=200) == 0.0  # no variance is not a finding, even for power
