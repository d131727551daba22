"""Results (JSON) -> plots (PNG) and the generated Markdown report docs/results.md."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

PAPER = {
    ("clear_table", "hsl"): "11.2",
    ("set_table", "hsl / past only"): "failed",
    ("set_table", "hsl / new only"): "19 ± 0.3",
    ("set_table", "hsl / joint"): "failed",
    ("set_table", "hsl / per-skill"): "11.6 ± 0.25",
    ("pyramid2", "hsl"): "16.5",
    ("pyramid3", "hsl"): "8.2",
    ("pyramid4", "hsl"): "5",
    ("pyramid4", "hsl / per-skill"): "2.7",
    ("pyramid4", "hsl / joint"): "2.7",
}


def _num(x, digits: int = 1) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    return f"{x:.{digits}f}"


def _count(study: dict) -> str:
    n = len(study["counts"])
    failed = study["failed_orders"]
    if study["mean"] is None:
        return f"failed ({n}/{n} orders)"
    text = _num(study["mean"])
    if study.get("sem") is not None and not math.isnan(study["sem"]):
        text += f" ± {_num(study['sem'])}"
    if failed:
        text += f" ({failed}/{n} orders failed)"
    return text


def _rate(r: dict | None) -> str:
    if not r:
        return "–"
    return f"{100 * r['rate']:.0f}% ({r['successes']}/{r['episodes']})"


def _skill_cell(d: dict | None) -> str:
    if not d:
        return "–"
    text = _num(d["mean_first"])
    if d["never"]:
        text += f" (never in {d['never']})"
    modes = ", ".join(f"{m} ×{k}" for m, k in sorted(d["modes"].items()))
    return f"{text}; {modes}" if modes else text


# The rules as the report names them (hsl.learn.rules); a study without a rule predates them
# and was judged by the pooled rule.
RULE_NAMES = {"determined": "rule: determined", "pooled": "rule: pooled, the paper's"}


def _rule_name(rule: str) -> str:
    return RULE_NAMES.get(rule, rule)


def _rules(run: dict) -> list[str]:
    """The rules any study of ``run`` was judged by, the first study's first."""
    out: list[str] = []
    for st in run["studies"]:
        for j in [st, *st.get("also", [])]:
            r = j.get("rule", "pooled")
            if r not in out:
                out.append(r)
    return out


def plot_run(run: dict, path: Path) -> Path | None:
    """Skills validated, and success rate, against new demonstrations, per study."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.6))
    name = run["task"] + (f" after {run['past_task']}" if run.get("past_task") else "")
    for st in run["studies"]:
        xs = [p[0] for p in st["skills_vs_demos"]]
        ys = np.array([p[1] for p in st["skills_vs_demos"]])
        line, = a.plot(xs, ys, marker=".", label=st["label"])
        if all(len(p) > 2 for p in st["skills_vs_demos"]):  # a mean over orders: +- 1 sd
            sd = np.array([p[2] for p in st["skills_vs_demos"]])
            a.fill_between(xs, ys - sd, ys + sd, color=line.get_color(), alpha=0.15, lw=0)
    a.set_xlabel("new demonstrations")
    a.set_ylabel("skills validated (mean ± sd over orders)")
    a.set_title(f"{name}: skills validated")
    a.grid(alpha=0.3)
    if run["studies"]:
        a.legend(fontsize=8)
    curves = [("hsl", run.get("success_vs_demos"))]
    if run.get("flat"):
        curves.append(("flat BC", run["flat"]["success_vs_demos"]))
    for label, pts in curves:
        if pts:
            b.plot([p[0] for p in pts], [100 * p[1] for p in pts], marker="o", label=label)
    b.set_xlabel("new demonstrations")
    b.set_ylabel("success rate (%) on held-out episodes")
    b.set_ylim(-5, 105)
    b.set_title(f"{name}: success, all skills learned")
    b.grid(alpha=0.3)
    if any(pts for _, pts in curves):
        b.legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _run_section(run: dict, img_dir: Path, docs: Path, out: list[str]) -> None:
    task = run["task"]
    past = f" after {run['past_task']}" if run.get("past_task") else ""
    out.append(f"### {task}{past}")
    out.append("")
    out.append(f"{run['new_demos']} new demonstrations"
               + (f", {run['past_demos']} of {run['past_task']}" if run.get("past_task") else "")
               + f"; {len(run['studies'][0]['counts'])} random orders.")
    out.append("")
    rules = _rules(run)
    _studies_table(run, rules, bool(past), out)
    if run.get("flat"):
        out.append(_flat_row(run["flat"], rules))
    out.append("")
    _per_skill_table(run["studies"], out)
    img = plot_run(run, img_dir / f"{task}{'_after_' + run['past_task'] if past else ''}.png")
    if img is not None:
        out.append(f"![{task}]({img.relative_to(docs).as_posix()})")
        out.append("")


def _studies_table(run: dict, rules: list[str], past: bool, out: list[str]) -> None:
    """One row per study: each rule's count and the success of its policy, and the paper's."""
    task = run["task"]
    out.append("| learner / mode | " + " | ".join(
        f"demonstrations until every skill validates ({_rule_name(r)}) | success of that "
        f"policy ({_rule_name(r)}, held-out)" for r in rules) + " | paper |")
    out.append("|---|" + "---|---|" * len(rules) + "---|")
    for st in run["studies"]:
        paper = PAPER.get((task, st["label"]), "")
        if not paper and st["label"] in ("hsl", "hsl / per-skill") and not past:
            paper = PAPER.get((task, "hsl"), "")
        judged = {j.get("rule", "pooled"): j for j in [st, *st.get("also", [])]}
        cells = [f"{_count(judged[r])} | {_rate(judged[r]['success'])}" if r in judged
                 else "– | –" for r in rules]
        label = st["label"] + (" (its own rule)" if len(judged) == 1 and len(rules) > 1
                               else "")
        out.append(f"| {label} | " + " | ".join(cells) + f" | {paper or '–'} |")


def _flat_row(f: dict, rules: list[str]) -> str:
    pts = ", ".join(f"{n}: {100 * r:.0f}%" for n, r in f["success_vs_demos"])
    need = (f"reaches {100 * f['target_rate']:.0f}% with {f['needed']}" if f["needed"]
            else f"does not reach {100 * (f['target_rate'] or 0):.0f}% with up to "
                 f"{max((n for n, _ in f['success_vs_demos']), default=0)}")
    cap = f" (episodes capped at {f['max_steps']} steps)" if f.get("max_steps") else ""
    return f"| flat behaviour cloning{cap} | {need} | {pts} |" + " – | – |" * (len(rules) - 1) \
        + " – |"


def _per_skill_table(studies: list[dict], out: list[str]) -> None:
    out.append("Per skill: mean demonstrations until it first validated (orders where it never "
               "did), and the data mode it validated with, under each study's first rule "
               f"({_rule_name(studies[0].get('rule', 'pooled'))} for hsl).")
    out.append("")
    out.append("| skill | " + " | ".join(st["label"] for st in studies) + " |")
    out.append("|---|" + "---|" * len(studies))
    main = studies[0]
    for s in sorted(main["per_skill"], key=lambda k: -(main["per_skill"][k]["mean_first"] or 1e9)):
        out.append(f"| {s} | " + " | ".join(_skill_cell(st["per_skill"].get(s)) for st in studies)
                   + " |")
    out.append("")


# results/NAME.json written by other programs than `hsl experiment` (bench/hilmt_real.py),
# reported after the experiments.
EXTERNAL = ("hilmt_real",)


def write_report(results_dir: Path, docs: Path, command: str, notes: dict[str, str]) -> Path:
    """Assemble docs/results.md from the results/*.json present: the experiments in the order
    of ``notes`` (name -> commentary, possibly empty), then :data:`EXTERNAL`."""
    img_dir = docs / "img"
    out = ["# Results", "",
           "Generated by `hsl experiment` from the JSON in the results folder; do not edit by "
           "hand. Every number below comes from simulation (robots/hsr, robots/fetch) with the "
           "oracle teacher's default, seeded noise, unless a section says otherwise.", ""]
    for name in [*notes, *EXTERNAL]:
        f = results_dir / f"{name}.json"
        if not f.exists():
            continue
        res = json.loads(f.read_text())
        out.append(f"## {res.get('title', name)}")
        out.append("")
        # run_seconds: a study that reuses finished runs sums their own times as well
        runs = f"; its runs {res['run_seconds']} s, one core each" if "run_seconds" in res else ""
        out.append(f"Command: `{res.get('command', command)}` "
                   f"({res.get('seconds', '?')} s{runs}, {res.get('size_name', '')}).")
        out.append("")
        if notes.get(name):
            out.append(notes[name])
            out.append("")
        for run in res.get("runs", []):
            _run_section(run, img_dir, docs, out)
        if "zero_shot" in res:
            z = res["zero_shot"]
            out.append(f"### Zero-shot {z['task']}")
            out.append("")
            out.append(f"All skills trained on {z['train_demos']} demonstrations of "
                       f"pyramid2–4, run on {z['task']}: {_rate(z['success'])}"
                       + (f"; not validated: {', '.join(z['not_validated'])}"
                          if z["not_validated"] else "") + ".")
            out.append("")
        if "markdown" in res:
            out.append(res["markdown"])
            out.append("")
    path = docs / "results.md"
    path.write_text("\n".join(out) + "\n")
    return path
