"""The HRL study as an experiment: its figures (Fig. 5: pretraining; Fig. 6: the variants,
with bands; Push-Gap's critic) and its report section (the table of episodes to 50% against
the paper's), from its result alone."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import hrl, prose
from .base import Context
from .hrl import AGENTS, KINDS, LOW, SCENARIOS, SIZES, HrlResult, HrlSize, Test, episodes_to
from .papers import HRL as PAPER

FIG5, FIG6, CRITIC = "hrl_fig5.png", "hrl_fig6.png", "hrl_push_gap_q.png"


def _task_rate(row: Test) -> float:
    return row.success


def _reach_rate(row: Test) -> float:
    return row.subgoal.get(LOW, 0.0)


def summary(res: HrlResult) -> dict:
    """Per variant: episodes to 50% of each run, final rates, and how often the action level
    reached Top's test subgoals at each test."""
    size = res.size
    pre = {(r.task, r.seed): r.episodes for r in res.pretrain}
    out = {}
    for v, b in SCENARIOS:
        if v not in size.variants:
            continue
        row: dict[str, Any] = {"base": b, "pretrain_episodes": [
            pre[(b, s % size.pretrain_seeds)] for s in range(size.seeds)]}
        for kind in ("scratch", "transfer"):
            rs = [r for r in res.training if r.task == v and r.kind == kind]
            row[kind] = [episodes_to(r.history) for r in rs]
            row[kind + "_final"] = [r.last.success for r in rs]
            row[kind + "_reach"] = [[_reach_rate(h) for h in r.history] for r in rs]
        row["transfer_with_pretraining"] = [None if t is None else t + p for t, p in
                                            zip(row["transfer"], row["pretrain_episodes"])]
        out[v] = row
    return out


# ----------------------------------------------------------------------------- figures

def _band(ax, hs: list[list[Test]], metric, colour: str, label: str, dx: int = 0) -> None:
    """Mean over runs, and the band from their minimum to their maximum, at each test."""
    if not hs or not all(hs):
        return
    n = min(len(h) for h in hs)
    x = np.array([h.episode for h in hs[0][:n]]) + dx
    y = np.array([[metric(h) for h in hist[:n]] for hist in hs])
    ax.plot(x, y.mean(0), color=colour, label=label)
    ax.fill_between(x, y.min(0), y.max(0), color=colour, alpha=0.2)


def figures(res: HrlResult, img: Path) -> list[str]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    img.mkdir(parents=True, exist_ok=True)
    names = []
    bases = sorted({r.task for r in res.pretrain})
    fig, axes = plt.subplots(1, len(bases), figsize=(5 * len(bases), 3.6), squeeze=False)
    for ax, b in zip(axes[0], bases):
        _band(ax, [r.history for r in res.pretrain if r.task == b], _task_rate, "tab:green",
              "test success")
        _band(ax, [r.history for r in res.pretrain if r.task == b], _reach_rate, "tab:purple",
              f"{LOW}: test subgoals reached")
        ax.set(xlabel="training episodes", ylabel="rate", ylim=(-0.02, 1.02),
               title=f"Fig. 5: pretraining on {b}")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(img / FIG5, dpi=90)
    plt.close(fig)
    names.append(FIG5)
    rows = summary(res)
    if rows:
        names.append(_fig6(res, rows, img / FIG6, plt))
    if res.push_gap is not None and res.push_gap.q is not None:
        gap_plot(res.push_gap, img / CRITIC)
        names.append(CRITIC)
    return names


def _fig6(res: HrlResult, rows: dict, path: Path, plt) -> str:
    """Top row the paper's Fig. 6 (test success per variant); bottom row how often the
    action level reached Top's test subgoals: what a transferred action level changes first."""
    fig, axes = plt.subplots(2, len(rows), figsize=(4 * len(rows), 6.4), squeeze=False)
    for col, (v, row) in enumerate(rows.items()):
        shift = int(np.mean(row["pretrain_episodes"]))
        for ax, metric, ylabel in ((axes[0][col], _task_rate, "test success rate"),
                                   (axes[1][col], _reach_rate, f"{LOW}: subgoals reached")):
            for kind, colour, dx, label in (("scratch", "tab:blue", 0, "from scratch"),
                                            ("transfer", "tab:orange", 0, "transferred"),
                                            ("transfer", "tab:green", shift,
                                             "transferred, shifted by pretraining")):
                _band(ax, [r.history for r in res.training if r.task == v and r.kind == kind],
                      metric, colour, label, dx)
            ax.set(xlabel="training episodes", ylabel=ylabel, ylim=(-0.02, 1.02), title=v)
            ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path.name


def gap_plot(gap, path: Path) -> None:
    """Fig. 8: the subgoal level's critic over the table top, with the cube and the goal."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5, 5))
    ext = (gap.x[0], gap.x[-1], gap.y[0], gap.y[-1])
    im = ax.imshow(np.array(gap.q), origin="lower", extent=ext, aspect="auto")
    y0, y1, bridge_x, _ = gap.gap
    ax.add_patch(plt.Rectangle((ext[0], y0), bridge_x - ext[0], y1 - y0, fill=False,
                               edgecolor="w", linestyle="--", label="gap"))
    ax.plot(*gap.cube, "ws", label="cube")
    ax.plot(*gap.goal, "r*", markersize=12, label="goal")
    ax.set(xlabel="subgoal x (m)", ylabel="subgoal y (m)",
           title="Push-Gap: Top's Q over the table (initial state)")
    fig.colorbar(im, ax=ax)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


# ----------------------------------------------------------------------------- section

def _cell(vals) -> str:
    got = [v for v in vals if v is not None]
    if not got:
        return f"not reached (0/{len(vals)} seeds)"
    return f"{np.mean(got):.0f} ({len(got)}/{len(vals)} seeds)"


def _reach_cell(row: dict) -> str:
    def one(kind):
        runs = [r for r in row[kind + "_reach"] if r]
        if not runs:
            return "-"
        return (f"{100 * np.mean([np.mean(r) for r in runs]):.0f}% "
                f"(last {100 * np.mean([r[-1] for r in runs]):.0f}%)")
    return f"{one('transfer')} / {one('scratch')}"


def _size_line(res: HrlResult) -> str:
    size = res.size
    npre = size.pretrain_seeds
    shared = ("" if npre == size.seeds else
              f" ({npre} per base task; transfer seed s starts from pretraining s mod {npre})")
    until = "the task" if size.criterion == "task" else size.criterion + " reaching its subgoals"
    caps = "".join(f" ({b}: {n})" for b, n in size.pretrain_caps)
    settings = [f"minibatch {size.batch}"] if size.batch else []
    settings += [f"{size.updates} updates per level and episode"] if size.updates else []
    if not AGENTS[size.agent].before:  # the stored scaled study's line stays as it was
        settings.insert(0, "hsl train's settings (the transfer paper's code's)")
    return (f"{size.seeds} seed(s) per scenario; pretraining{shared}: both levels for at most "
            f"{size.pretrain} episodes{caps}, stopped at {100 * size.until:.0f}% test success "
            f"of {until}; {size.episodes} training episodes per variant run; a test of "
            f"{size.test_episodes} held-out episodes every {size.test_every}; "
            f"{', '.join(settings)}.")


def table(res: HrlResult) -> list[str]:
    lines = ["Episodes to 50% test success (mean over the seeds that got there):", "",
             "| scenario | pretraining episodes | transferred | transferred + pretraining | "
             "from scratch | final success (transferred / scratch) | "
             f"{LOW} reached Top's test subgoals, mean over the tests (transferred / scratch) | "
             "paper (transferred / scratch) |", "|---|---|---|---|---|---|---|---|"]
    for v, row in summary(res).items():
        p = PAPER["to50"][v]
        paper = (f"{p['transfer']} / {p['scratch']}" if p["transfer"] else
                 PAPER["notes"].get(v, ""))
        fin = (f"{100 * np.mean(row['transfer_final']):.0f}% / "
               f"{100 * np.mean(row['scratch_final']):.0f}%")
        lines.append(f"| {v} | {', '.join(map(str, row['pretrain_episodes']))} | "
                     f"{_cell(row['transfer'])} | {_cell(row['transfer_with_pretraining'])} | "
                     f"{_cell(row['scratch'])} | {fin} | {_reach_cell(row)} | {paper} |")
    return lines


def _pretraining(res: HrlResult) -> list[str]:
    out = []
    for r in res.pretrain:
        last = r.last
        first = episodes_to(r.history, 0.9)
        out.append(f"- pretraining {r.task} seed {r.seed}: {r.episodes} episodes, test success "
                   f"{100 * last.success:.0f}%, {LOW} reached "
                   f"{100 * last.subgoal.get(LOW, 0):.0f}% of its test subgoals; 90% "
                   + (f"first at {first}" if first else "not reached")
                   + f" (paper: {PAPER['pretrain'][r.task]}; {r.seconds} s"
                   + (", reused from an earlier run with the same settings)" if r.reused
                      else ")"))
    return out


def _times(res: HrlResult) -> str:
    """What each part of the study cost: its runs' own times, summed."""
    parts = [("pretraining", res.pretrain)] + [
        (name, [r for r in res.training if r.kind == kind])
        for kind, name in (("scratch", "from scratch"), ("transfer", "transferred"))]
    return "Time, each run on one core: " + "; ".join(
        f"{name} {len(rs)} run{'s' * (len(rs) != 1)}, {sum(r.seconds for r in rs) / 3600:.2f} "
        "hours"
        for name, rs in parts if rs) + "."


def _gap(res: HrlResult) -> list[str]:
    gap = res.push_gap
    if gap is None:
        return []
    e = gap.ends
    lines = ["", f"Push-Gap, transferred agent (seed 0), {gap.episodes} held-out episodes: "
             f"{e['success']} on the goal, {e['fell']} with the cube in the gap, {e['other']} "
             f"elsewhere{_crossed(gap)}; the subgoal level's critic for the first test "
             f"episode's initial state: ![](img/{CRITIC})"]
    for kind in KINDS:
        g = res.push_gap_ends[kind]
        e = g.ends
        who = {"transfer": "transferred agent", "scratch": "agent from scratch"}[kind]
        lines += ["", f"Push-Gap, every {who} ({g.episodes} held-out episodes in all): "
                  f"{e['success']} on the goal, {e['fell']} with the cube in the gap, "
                  f"{e['other']} elsewhere{_crossed(g)}."]
    return lines


def _crossed(gap) -> str:
    c = gap.crossed
    return (f". The cube got past the gap over the bridge in {c['bridge']}, skipped over the "
            f"gap beside it in {c['gap']} (the paper's agents' way), and not at all in "
            f"{c['not']}")


def _words(values) -> str:
    """prose.words, with episode counts written with thousands separators."""
    return prose.words([f"{x:,}" if isinstance(x, int) else x for x in values])


def _variant_facts(res: HrlResult, v: str, row: dict) -> dict:
    runs = {k: [r for r in res.training if r.task == v and r.kind == k] for k in KINDS}
    best = {k: [100 * max(h.success for h in r.history) for r in rs if r.history]
            for k, rs in runs.items()}
    first = {k: [100 * _reach_rate(r.history[0]) for r in rs if r.history]
             for k, rs in runs.items()}
    got = [t for t in row["transfer"] if t is not None]
    with_pre = [t for t in row["transfer_with_pretraining"] if t is not None]
    return {"transfer_reached": len(got),
            "scratch_reached": sum(t is not None for t in row["scratch"]),
            "transfer_list": _words(["never" if t is None else t for t in row["transfer"]]),
            "transfer_to50_max": max(got, default=None),
            "with_pretraining_min": min(with_pre, default=None),
            "with_pretraining_max": max(with_pre, default=None),
            "transfer_best_min": min(best["transfer"], default=0),
            "transfer_best_max": max(best["transfer"], default=0),
            "scratch_best_max": max(best["scratch"], default=0),
            "scratch_best_successes": round(max(best["scratch"], default=0) / 100
                                            * res.size.test_episodes),
            "first_reach_transfer_min": min(first["transfer"], default=0),
            "first_reach_transfer_max": max(first["transfer"], default=0),
            "first_reach_scratch_min": min(first["scratch"], default=0),
            "first_reach_scratch_max": max(first["scratch"], default=0),
            "transfer_finals": _words([f"{100 * x:.0f}%" for x in row["transfer_final"]])}


def _critic_facts(gap) -> dict:
    if gap is None or gap.q is None:
        return {}
    q = np.array(gap.q)
    iy, ix = np.unravel_index(int(np.argmax(q)), q.shape)
    return {"q_max_x": gap.x[ix], "q_max_y": gap.y[iy], "q_min": float(q.min()),
            "q_max": float(q.max())}


def facts(res: HrlResult) -> dict:
    """Numbers the commentary cites that are not single fields of the result."""
    f: dict = {"run_hours": (res.run_seconds or 0) / 3600, "critic": _critic_facts(res.push_gap)}
    for v, row in summary(res).items():
        f[v] = _variant_facts(res, v, row)
    for r in res.pretrain:
        best = max(r.history, key=lambda h: h.success) if r.history else None
        f[f"pretrain_{r.task}_{r.seed}"] = {
            "final": 100 * r.history[-1].success if r.history else 0,
            "best": 100 * best.success if best else 0,
            "best_at": best.episode if best else None,
            "to50": episodes_to(r.history, 0.5), "to90": episodes_to(r.history, 0.9)}
    return f


def section(res: HrlResult) -> str:
    notes = prose.render("hrl", {"r": res.to_json(), "f": facts(res), "paper": PAPER},
                         size=res.size_name.split(",")[0])
    lines = [notes, "", _size_line(res), "", *table(res), "", *_pretraining(res), "",
             _times(res), *_gap(res),
             "", f"![](img/{FIG5})"]
    if summary(res):
        lines.append(f"![](img/{FIG6})")
    return "\n".join(lines)


# ----------------------------------------------------------------------------- experiment

@dataclass(frozen=True)
class Hrl:
    """The study as an experiment (the :class:`~.base.Experiment` shape)."""

    name: str = "hrl"
    title: str = "5. Hierarchical RL (HAC): transferring the action level"
    sizes: dict = field(default_factory=lambda: dict(SIZES))
    result: type = HrlResult
    alone: bool = True

    def run(self, ctx: Context, size: HrlSize) -> HrlResult:
        t0 = time.perf_counter()
        res = hrl.study(ctx, size, self.name)
        runs = res["pretrain"] + res["training"]
        # A rerun reuses finished runs, so its wall time alone would understate the study:
        # the runs' own times, summed, say what it cost (on one core each).
        return HrlResult(experiment=self.name, title=self.title, command="", size_name="",
                         seconds=round(time.perf_counter() - t0, 1),
                         run_seconds=round(sum(r.seconds for r in runs), 1), **res)

    def figures(self, result: HrlResult, img: Path) -> list[str]:
        return figures(result, img)

    def section(self, result: HrlResult) -> str:
        return section(result)
