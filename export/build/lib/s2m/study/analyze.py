"""The study report: python -m s2m.study analyze SPEC (--db URL | --data export.json) [--out DIR] [--simulate N].

Included: participants who finished and passed the attention checks (others are counted, with the reason).
Per contrast: win/tie/loss (figure like the paper's Fig. 13), the paper's two-tailed paired t-test, Wilcoxon
signed-rank, binomial test on non-tie trials, Holm across contrasts; Bradley–Terry log-strengths with a
participant-cluster bootstrap 95 % interval; position (left/right) bias; the identical-pair trial; exclusions.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from . import stats
from .export import rows as tidy_rows


def fmt_p(p: float) -> str:
    return "—" if math.isnan(p) else ("< 0.001" if p < 0.001 else f"{p:.3f}")


def analyze(spec: dict, data: dict, bootstrap: int = 1000) -> dict:
    ps = data["participants"]
    included = {p["serial"] for p in ps if p["status"] == "completed"}
    excluded = {
        "failed attention checks (screened out)": sum(p["status"] == "screened_out" for p in ps),
        "did not finish (active or expired)": sum(p["status"] in ("active", "expired") for p in ps),
    }
    all_rows = tidy_rows(spec, data)
    rows = [r for r in all_rows if r["participant"] in included]
    finished = [p for p in ps if p["status"] in ("completed", "screened_out")]
    att = [r for r in all_rows if r["kind"] == "attention" and r["participant"] in {p["serial"] for p in finished}]
    contrasts = []
    for a, b in spec["contrasts"]:
        c = stats.contrast_counts(rows, a, b)
        contrasts.append({**{k: v for k, v in c.items() if k != "perParticipant"}, **stats.tests(c)})
    for key in ("p_t", "p_binomial"):
        for c, adj in zip(contrasts, stats.holm([c[key] for c in contrasts]), strict=True):
            c[f"{key}_holm"] = adj
    conds = [c["id"] for c in spec["conditions"]]
    used = sorted({x for ab in spec["contrasts"] for x in ab}, key=conds.index)
    bt = stats.bradley_terry(rows, used)
    ci = stats.bt_bootstrap(rows, used, n=bootstrap, seed=spec["seed"])
    sanity = [r for r in rows if r["kind"] == "sanity"]
    return {
        "participants": {"total": len(ps), "included": len(included), "excluded": excluded},
        "attention": {"checks": len(att), "passed": sum(r["chosen_side"] == r["expect"] for r in att)},
        "contrasts": contrasts,
        "bradleyTerry": [
            {"condition": c, "logStrength": float(s), "ci95": [float(x) for x in lo_hi]}
            for c, s, lo_hi in zip(used, bt, ci, strict=True)
        ],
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


def report_md(spec: dict, res: dict, fig_name: str) -> str:
    label = {c["id"]: c.get("label", c["id"]) for c in spec["conditions"]}
    P = res["participants"]
    lines = [
        f"# Study report: {spec.get('title', spec['id'])}",
        "",
        f"Participants: {P['total']} in all, **{P['included']} included**. Excluded: "
        + ", ".join(f"{v} {k}" for k, v in P["excluded"].items())
        + ".",
        f"Attention checks: {res['attention']['passed']} of {res['attention']['checks']} answered as instructed "
        "(finished participants).",
        "",
        f"![answers per contrast]({fig_name})",
        "",
        "| contrast | A chosen | undecided | B chosen | paired t (df) | p (t) | p Holm | Wilcoxon p | binomial p "
        "(non-ties) | binomial p Holm | d_z |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for c in res["contrasts"]:
        t = "—" if math.isnan(c["t"]) else f"{c['t']:.2f} ({c['df']})"
        dz = "—" if math.isnan(c["effect_dz"]) else f"{c['effect_dz']:.2f}"
        lines.append(
            f"| {label[c['a']]} (A) vs {label[c['b']]} (B) | {c['wins']} | {c['ties']} | {c['losses']} | {t} | "
            f"{fmt_p(c['p_t'])} | {fmt_p(c['p_t_holm'])} | {fmt_p(c['p_wilcoxon'])} | {fmt_p(c['p_binomial'])} | "
            f"{fmt_p(c['p_binomial_holm'])} | {dz} |"
        )
    lines += [
        "",
        "The paired t-test is the paper's (per participant: times A chosen against times B chosen, two-tailed); "
        "Wilcoxon signed-rank uses the same differences with zero differences split between the signs; the binomial "
        "test counts the trials that were not undecided. Holm adjusts across the contrasts.",
        "",
        "## Bradley–Terry (all contrasts together; ties count half to each side)",
        "",
        "| condition | log-strength | 95 % interval (participants resampled) |",
        "|---|---|---|",
    ]
    for b in res["bradleyTerry"]:
        lo, hi = b["ci95"]
        ci = "—" if math.isnan(lo) else f"[{lo:.2f}, {hi:.2f}]"
        lines.append(f"| {label[b['condition']]} | {b['logStrength']:.2f} | {ci} |")
    pos, same = res["position"], res["identicalPair"]
    share = "—" if math.isnan(pos["share"]) else f"{100 * pos['share']:.1f} %"
    lines += [
        "",
        f"Position bias: the left side was chosen in {pos['left']} of {pos['decided']} decided trials ({share}; "
        f"binomial p = {fmt_p(pos['p'])} against 50 %).",
        f"Identical pair (the same motion on both sides): {same['undecided']} of {same['trials']} answered undecided.",
        "",
    ]
    return "\n".join(lines)


def simulate_md(spec: dict, participants: int, prefer: float, ties: float) -> str:
    k = len(spec["contrasts"])
    trials = spec["trialsPerParticipant"] / k
    per = max(1, int(round(trials)))
    alpha = 0.05 / k
    pw = stats.power(participants, per, prefer, ties, alpha, seed=spec["seed"])
    return (
        f"Power by simulation: {participants} participants × {per} trials per contrast, preference {prefer:.0%} "
        f"for one condition, {ties:.0%} undecided, two-tailed paired t-test at α = {alpha:.3g} "
        f"(0.05 over {k} contrast{'s' if k > 1 else ''}): **power {pw:.2f}** (2,000 simulated studies)."
    )


def write(spec: dict, data: dict, out: Path, bootstrap: int = 1000) -> dict:
    out.mkdir(parents=True, exist_ok=True)
    res = analyze(spec, data, bootstrap)
    plot(spec, res, out / "answers.png")
    (out / "report.md").write_text(report_md(spec, res, "answers.png"), encoding="utf-8")
    (out / "results.json").write_text(json.dumps(res, indent=1, default=float) + "\n", encoding="utf-8")
    return res
