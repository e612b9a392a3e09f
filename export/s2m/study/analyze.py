"""The study report: python -m s2m.study analyze SPEC (--db URL | --data export.json) [--out DIR] [--simulate N].

Included: participants who finished and passed the attention checks (others are counted, with the reason).
Answers the server flagged too_fast are left out (and counted). Per contrast: win/tie/loss (figure like the paper's
Fig. 13), the paper's two-tailed paired t-test, Wilcoxon signed-rank, a sign test with one vote per participant,
Holm across contrasts (a test without variance is undefined, not infinite); Bradley–Terry log-strengths with a
participant-cluster bootstrap 95 % interval (undefined for too few or identical participants); position
(left/right) bias; the identical-pair trial; exclusions. Below the participants a power simulation says the design
needs, the report says so first.
"""

from __future__ import annotations

import math
from pathlib import Path

from s2m import jsonfile
from s2m.study import stats
from s2m.study.export import rows as tidy_rows


def fmt_p(p: float) -> str:
    return "—" if math.isnan(p) else ("< 0.001" if p < 0.001 else f"{p:.3f}")


PLAN = {"prefer": 0.7, "ties": 0.2, "power": 0.8}  # the effect the minimum number of participants is sized for


def needed(spec: dict, prefer: float = PLAN["prefer"], ties: float = PLAN["ties"]) -> dict:
    """The participants a study of this design needs (power PLAN["power"] for the paired t-test at α = 0.05 over
    the contrasts, Bonferroni), by the simulation of --simulate."""
    k = len(spec["contrasts"])
    per = max(1, int(round(spec["trialsPerParticipant"] / k)))
    n = stats.participants_needed(per, prefer, ties, 0.05 / k, PLAN["power"], seed=spec["seed"])
    return {"participants": n, "trialsPerContrast": per, "prefer": prefer, "ties": ties, "alpha": 0.05 / k}


def too_few(included: int, need: dict) -> str | None:
    n = need["participants"]
    if n is not None and included >= n:
        return None
    want = f"about {n}" if n is not None else "more than 2,000"
    return (
        f"Too few participants for inference: {included} included, and a --simulate power analysis says this "
        f"design needs {want} (power {PLAN['power']:.0%} to find a {need['prefer']:.0%} preference with "
        f"{need['ties']:.0%} undecided at α = {need['alpha']:.3g}). The numbers below describe these participants; "
        "do not report their p-values as findings."
    )


def analyze(spec: dict, data: dict, bootstrap: int = 1000) -> dict:
    ps = data["participants"]
    included = {p["serial"] for p in ps if p["status"] == "completed"}
    excluded = {
        "failed attention checks (screened out)": sum(p["status"] == "screened_out" for p in ps),
        "did not finish (active or expired)": sum(p["status"] in ("active", "expired") for p in ps),
    }
    all_rows = tidy_rows(spec, data)
    kept = [r for r in all_rows if r["participant"] in included]
    rows = [r for r in kept if not r["too_fast"]]
    finished = [p for p in ps if p["status"] in ("completed", "screened_out")]
    att = [r for r in all_rows if r["kind"] == "attention" and r["participant"] in {p["serial"] for p in finished}]
    contrasts = []
    for a, b in spec["contrasts"]:
        c = stats.contrast_counts(rows, a, b)
        contrasts.append({**{k: v for k, v in c.items() if k != "perParticipant"}, **stats.tests(c)})
    for key in ("p_t", "p_sign"):
        for c, adj in zip(contrasts, stats.holm([c[key] for c in contrasts]), strict=True):
            c[f"{key}_holm"] = adj
    conds = [c["id"] for c in spec["conditions"]]
    used = sorted({x for ab in spec["contrasts"] for x in ab}, key=conds.index)
    bt = stats.bradley_terry(rows, used)
    ci, ci_undefined = stats.bt_bootstrap(rows, used, n=bootstrap, seed=spec["seed"])
    sanity = [r for r in rows if r["kind"] == "sanity"]
    need = needed(spec)
    fast = [r for r in kept if r["too_fast"]]
    return {
        "participants": {"total": len(ps), "included": len(included), "excluded": excluded, "needed": need},
        "warning": too_few(len(included), need),
        "tooFast": {"answers": len(fast), "participants": len({r["participant"] for r in fast})},
        "attention": {"checks": len(att), "passed": sum(r["chosen_side"] == r["expect"] for r in att)},
        "contrasts": contrasts,
        "bradleyTerry": [
            {"condition": c, "logStrength": float(s), "ci95": [float(x) for x in lo_hi]}
            for c, s, lo_hi in zip(used, bt, ci, strict=True)
        ],
        "bradleyTerryInterval": ci_undefined,
        "position": stats.position_bias(rows),
        "identicalPair": {"trials": len(sanity), "undecided": sum(r["chosen_side"] == "undecided" for r in sanity)},
    }


def plot(spec: dict, res: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    label = {c["id"]: c.get("label", c["id"]) for c in spec["conditions"]}
    cs = res["contrasts"]
    fig, ax = plt.subplots(figsize=(7, 0.8 + 0.7 * len(cs)))
    for i, c in enumerate(cs):
        n = max(1, c["wins"] + c["ties"] + c["losses"])
        parts = [
            (c["wins"] / n, "#3b75af", label[c["a"]]),
            (c["ties"] / n, "#bbbbbb", "undecided"),
            (c["losses"] / n, "#ef8636", label[c["b"]]),
        ]
        x = 0.0
        for w, col, name in parts:
            ax.barh(i, w, left=x, color=col)
            if w > 0.06:
                ax.text(x + w / 2, i, f"{name}\n{100 * w:.0f} %", ha="center", va="center", fontsize=8)
            x += w
    ax.set_yticks(range(len(cs)), [f"{label[c['a']]} vs {label[c['b']]}" for c in cs])
    ax.set_xlim(0, 1)
    ax.set_xlabel("share of answers (included participants)")
    ax.set_title("Which conversation looks more natural?")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def t_cell(c: dict) -> str:
    if math.isnan(c["t"]):
        return "undefined (no variance)" if c["undefined"] and "variance" in c["undefined"] else "—"
    return f"{c['t']:.2f} ({c['df']})"


def _summary_lines(spec: dict, res: dict, fig_name: str) -> list[str]:
    P, fast = res["participants"], res["tooFast"]
    lines = [f"# Study report: {spec.get('title', spec['id'])}", ""]
    if res["warning"]:
        lines += [f"> **{res['warning']}**", ""]
    return lines + [
        f"Participants: {P['total']} in all, **{P['included']} included**. Excluded: "
        + ", ".join(f"{v} {k}" for k, v in P["excluded"].items())
        + ".",
        f"Attention checks: {res['attention']['passed']} of {res['attention']['checks']} answered as instructed "
        "(finished participants).",
        f"Answers too fast to have watched the pair (server time below the trial's minimum, column too_fast): "
        f"{fast['answers']} from {fast['participants']} included participant(s), left out of everything below.",
        "",
        f"![answers per contrast]({fig_name})",
        "",
    ]


def _contrast_lines(res: dict, label: dict) -> list[str]:
    lines = [
        "| contrast | A chosen | undecided | B chosen | paired t (df) | p (t) | p Holm | Wilcoxon p | participants "
        "for A / B / even | sign test p | sign p Holm | d_z |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    notes = []
    for c in res["contrasts"]:
        dz = "—" if math.isnan(c["effect_dz"]) else f"{c['effect_dz']:.2f}"
        name = f"{label[c['a']]} (A) vs {label[c['b']]} (B)"
        lines.append(
            f"| {name} | {c['wins']} | {c['ties']} | {c['losses']} | {t_cell(c)} | "
            f"{fmt_p(c['p_t'])} | {fmt_p(c['p_t_holm'])} | {fmt_p(c['p_wilcoxon'])} | "
            f"{c['votes_a']} / {c['votes_b']} / {c['votes_even']} | {fmt_p(c['p_sign'])} | "
            f"{fmt_p(c['p_sign_holm'])} | {dz} |"
        )
        if c["undefined"]:
            notes.append(f"- {name}: {c['undefined']}.")
    return (
        lines
        + ["", *notes, *([""] if notes else [])]
        + [
            "The paired t-test is the paper's (per participant: times A chosen against times B chosen, two-tailed); "
            "Wilcoxon signed-rank uses the same differences with zero differences split between the signs; the sign "
            "test gives each participant one vote (the side they chose more often; a participant with as many of each "
            "abstains), so that trials of one participant are not counted as independent. Holm adjusts across the "
            "contrasts.",
            "",
        ]
    )


def _bradley_terry_lines(res: dict, label: dict) -> list[str]:
    lines = [
        "## Bradley–Terry (all contrasts together; ties count half to each side)",
        "",
        "| condition | log-strength | 95 % interval (participants resampled) |",
        "|---|---|---|",
    ]
    for b in res["bradleyTerry"]:
        lo, hi = b["ci95"]
        ci = "undefined" if math.isnan(lo) else f"[{lo:.2f}, {hi:.2f}]"
        lines.append(f"| {label[b['condition']]} | {b['logStrength']:.2f} | {ci} |")
    if res["bradleyTerryInterval"]:
        lines += ["", f"The intervals are undefined: {res['bradleyTerryInterval']}."]
    return lines


def _bias_lines(res: dict) -> list[str]:
    pos, same = res["position"], res["identicalPair"]
    share = "—" if math.isnan(pos["share"]) else f"{100 * pos['share']:.1f} %"
    return [
        "",
        f"Position bias: the left side was chosen in {pos['left']} of {pos['decided']} decided trials ({share}; "
        f"binomial p = {fmt_p(pos['p'])} against 50 %).",
        f"Identical pair (the same motion on both sides): {same['undecided']} of {same['trials']} answered undecided.",
        "",
    ]


def report_md(spec: dict, res: dict, fig_name: str) -> str:
    label = {c["id"]: c.get("label", c["id"]) for c in spec["conditions"]}
    lines = _summary_lines(spec, res, fig_name) + _contrast_lines(res, label)
    return "\n".join(lines + _bradley_terry_lines(res, label) + _bias_lines(res))


def simulate_md(spec: dict, participants: int, prefer: float, ties: float) -> str:
    k = len(spec["contrasts"])
    trials = spec["trialsPerParticipant"] / k
    per = max(1, int(round(trials)))
    alpha = 0.05 / k
    pw = stats.power(participants, per, prefer, ties, alpha, seed=spec["seed"])
    n = needed(spec, prefer, ties)["participants"]
    return (
        f"Power by simulation: {participants} participants × {per} trials per contrast, preference {prefer:.0%} "
        f"for one condition, {ties:.0%} undecided, two-tailed paired t-test at α = {alpha:.3g} "
        f"(0.05 over {k} contrast{'s' if k > 1 else ''}): **power {pw:.2f}** (2,000 simulated studies). "
        f"Power {PLAN['power']:.0%} takes {n if n is not None else 'more than 2,000'} participants."
    )


def write(spec: dict, data: dict, out: Path, bootstrap: int = 1000) -> dict:
    out.mkdir(parents=True, exist_ok=True)
    res = analyze(spec, data, bootstrap)
    plot(spec, res, out / "answers.png")
    (out / "report.md").write_text(report_md(spec, res, "answers.png"), encoding="utf-8")
    (out / "results.json").write_text(jsonfile.dumps(res, indent=1, default=float) + "\n", encoding="utf-8")
    return res
