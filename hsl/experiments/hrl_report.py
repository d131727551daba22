"""The HRL study as an experiment: its figures (Fig. 5: pretraining; Fig. 6: the variants,
with bands; Push-Gap's critic) and its report section (the table of episodes to 50% against
the paper's), from its result alone."""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from . import hrl, hrl_progress, prose
from .base import Context
from .hrl_jobs import (AGENTS, KINDS, LOW, SCENARIOS, SIZES, HrlResult, HrlSize, Test, episodes_to,
                       jobs)
from .papers import HRL as PAPER

FIG5, FIG6, CRITIC = "hrl_fig5.png", "hrl_fig6.png", "hrl_push_gap_q.png"
NOT_RUN = "not recorded yet"


def _task_rate(row: Test) -> float:
    return row.success


def _reach_rate(row: Test) -> float:
    return row.subgoal.get(LOW, 0.0)


def pending(res: HrlResult) -> dict[str, tuple[int, int]]:
    """The base tasks and variants of the study whose runs are not all in the result (a study
    under way, read from its records): (its runs in the result, its runs in the study).  A
    variant is pending while its base task's pretraining is."""
    have = {(r.kind, r.task, r.seed) for r in res.pretrain + res.training}
    pre, scratch, transfer = jobs(res.size)
    counts: dict[str, list[int]] = {}
    for j in pre + scratch + transfer:
        c = counts.setdefault(j.task, [0, 0])
        c[0] += (j.kind, j.task, j.seed) in have
        c[1] += 1
    base = dict(SCENARIOS)
    return {t: (n, want) for t, (n, want) in counts.items()
            if n < want or (t in base and counts.get(base[t], [0, 0])[0] < counts.get(
                base[t], [0, 0])[1])}


def _not_run(res: HrlResult, task: str) -> str:
    n, want = pending(res)[task]
    return f"{NOT_RUN} ({n} of {want} runs recorded)"


def _variants(res: HrlResult) -> list[str]:
    return [v for v, _ in SCENARIOS if v in res.size.variants]


def summary(res: HrlResult) -> dict:
    """Per variant whose runs are all in the result: episodes to 50% of each run, final
    rates, and how often the action level reached Top's test subgoals at each test."""
    size = res.size
    pre = {(r.task, r.seed): r.episodes for r in res.pretrain}
    out = {}
    waiting = pending(res)
    for v, b in SCENARIOS:
        if v not in size.variants or v in waiting:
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

def _band(ax, hs: list[list[Test]], metric, colour: str, label: str, dx: int = 0,
          hold: bool = False) -> None:
    """Mean over runs, and the band from their minimum to their maximum, at each test; up to
    the shortest run, or (``hold``: runs stopped at their goal) the longest, a run that
    stopped held at its last test."""
    if not hs or not all(hs):
        return
    if hold:
        n = max(len(h) for h in hs)
        longest = next(h for h in hs if len(h) == n)
        hs = [h + [replace(h[-1], episode=t.episode) for t in longest[len(h):]] for h in hs]
    n = min(len(h) for h in hs)
    x = np.array([h.episode for h in hs[0][:n]]) + dx
    y = np.array([[metric(h) for h in hist[:n]] for hist in hs])
    ax.plot(x, y.mean(0), color=colour, label=label)
    ax.fill_between(x, y.min(0), y.max(0), color=colour, alpha=0.2)


def _mark_not_run(ax, what: str) -> None:
    ax.text(0.5, 0.5, what, ha="center", va="center", transform=ax.transAxes, fontsize=11,
            color="0.4")
    ax.set(xticks=[], yticks=[])


def _fig5(res: HrlResult, path: Path, plt) -> str:
    """Per base task: its pretraining runs (a band over seeds), the 90% they stop at and the
    episodes the paper's agent needed to get there; once all its runs are recorded."""
    bases = sorted({j.task for j in jobs(res.size)[0]})
    waiting = pending(res)
    fig, axes = plt.subplots(1, len(bases), figsize=(5 * len(bases), 3.6), squeeze=False)
    for ax, b in zip(axes[0], bases):
        title = f"Fig. 5: pretraining on {b}"
        if b in waiting:
            ax.set(title=title)
            _mark_not_run(ax, _not_run(res, b))
            continue
        hs = [r.history for r in res.pretrain if r.task == b]
        _band(ax, hs, _task_rate, "tab:green", "test success", hold=True)
        _band(ax, hs, _reach_rate, "tab:purple", f"{LOW}: test subgoals reached", hold=True)
        ax.axhline(res.size.until, color="0.5", linestyle=":", linewidth=1,
                   label=f"{100 * res.size.until:.0f}%: pretraining stops")
        ax.axvline(PAPER["pretrain"][b], color="tab:red", linestyle="--", linewidth=1,
                   label=f"paper: {100 * res.size.until:.0f}% at {PAPER['pretrain'][b]:,}")
        ax.set(xlabel="training episodes", ylabel="rate", ylim=(-0.02, 1.02), title=title)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path.name


def figures(res: HrlResult, img: Path) -> list[str]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    img.mkdir(parents=True, exist_ok=True)
    names = [_fig5(res, img / FIG5, plt)]
    if _variants(res):
        names.append(_fig6(res, summary(res), img / FIG6, plt))
    if res.push_gap is not None and res.push_gap.q is not None:
        gap_plot(res.push_gap, img / CRITIC)
        names.append(CRITIC)
    return names


def _fig6(res: HrlResult, rows: dict, path: Path, plt) -> str:
    """Top row the paper's Fig. 6 (test success per variant); bottom row how often the
    action level reached Top's test subgoals: what a transferred action level changes first.
    A variant's panels once all its runs (``rows``) are recorded."""
    variants = _variants(res)
    fig, axes = plt.subplots(2, len(variants), figsize=(4 * len(variants), 6.4),
                             squeeze=False)
    for col, v in enumerate(variants):
        if v not in rows:
            for ax in (axes[0][col], axes[1][col]):
                ax.set(title=v)
                _mark_not_run(ax, _not_run(res, v))
            continue
        shift = int(np.mean(rows[v]["pretrain_episodes"]))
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
    mean = _mean(vals)
    if mean is None:
        return f"not reached (0/{len(vals)} seeds)"
    return f"{mean:,.0f} ({sum(v is not None for v in vals)}/{len(vals)} seeds)"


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
    caps = "".join(f" ({b}: {n:,})" for b, n in size.pretrain_caps)
    settings = [f"minibatch {size.batch}"] if size.batch else []
    settings += [f"{size.updates} updates per level and episode"] if size.updates else []
    if not AGENTS[size.agent].before:  # the stored scaled study's line stays as it was
        settings.insert(0, "hsl train's settings (the transfer paper's code's)")
    seeds = f"{size.seeds} seed{'s' * (size.seeds != 1)}"
    return (f"{seeds} per scenario; pretraining{shared}: both levels for at most "
            f"{size.pretrain:,} episodes{caps}, stopped at {100 * size.until:.0f}% test success "
            f"of {until}; {size.episodes:,} training episodes per variant run; a test of "
            f"{size.test_episodes} held-out episodes every {size.test_every}; "
            f"{', '.join(settings)}.")


def table(res: HrlResult) -> list[str]:
    lines = ["Episodes to 50% test success (mean over the seeds that got there):", "",
             "| scenario | pretraining episodes | transferred | transferred + pretraining | "
             "from scratch | final success (transferred / scratch) | "
             f"{LOW} reached Top's test subgoals, mean over the tests (transferred / scratch) | "
             "paper (transferred / scratch) |", "|---|---|---|---|---|---|---|---|"]
    rows = summary(res)
    for v in _variants(res):
        if v not in rows:
            lines.append(f"| {v} | {_not_run(res, v)} |" + " |" * 6)
            continue
        row = rows[v]
        p = PAPER["to50"][v]
        paper = (f"{p['transfer']:,} / {p['scratch']:,}" if p["transfer"] else
                 PAPER["notes"].get(v, ""))
        fin = (f"{100 * np.mean(row['transfer_final']):.0f}% / "
               f"{100 * np.mean(row['scratch_final']):.0f}%")
        lines.append(f"| {v} | {'; '.join(f'{n:,}' for n in row['pretrain_episodes'])} | "
                     f"{_cell(row['transfer'])} | {_cell(row['transfer_with_pretraining'])} | "
                     f"{_cell(row['scratch'])} | {fin} | {_reach_cell(row)} | {paper} |")
    return lines


def _pretraining(res: HrlResult) -> list[str]:
    have = {(r.task, r.seed) for r in res.pretrain}
    missing = [(j.task, j.seed, f"- pretraining {j.task} seed {j.seed}: {NOT_RUN}")
               for j in jobs(res.size)[0] if (j.task, j.seed) not in have]
    out = []
    for r in res.pretrain:
        last = r.last
        first = episodes_to(r.history, 0.9)
        out.append(f"- pretraining {r.task} seed {r.seed}: {r.episodes:,} episodes, test success "
                   f"{100 * last.success:.0f}%, {LOW} reached "
                   f"{100 * last.subgoal.get(LOW, 0):.0f}% of its test subgoals; 90% "
                   + (f"first at {first:,}" if first else "not reached")
                   + f" (paper: {PAPER['pretrain'][r.task]:,}; {r.seconds} s"
                   # a run of several sittings: its seconds are every attempt's
                   + (f", trained on from its checkpoint at {r.resumed_at:,} episodes)"
                      if r.resumed_at else ")"))
    if not missing:
        return out
    return [line for _, _, line in sorted(missing + [(r.task, r.seed, line) for r, line
                                                    in zip(res.pretrain, out)])]


def _times(res: HrlResult) -> str:
    """What each part of the study cost: its runs' own times, summed."""
    parts = [("pretraining", res.pretrain)] + [
        (name, [r for r in res.training if r.kind == kind])
        for kind, name in (("scratch", "from scratch"), ("transfer", "transferred"))]
    if not any(rs for _, rs in parts):
        return "Time, each run on one core: no run recorded yet."
    return "Time, each run on one core: " + "; ".join(
        f"{name} {len(rs)} run{'s' * (len(rs) != 1)}, {sum(r.seconds for r in rs) / 3600:.2f} "
        "hours"
        for name, rs in parts if rs) + "."


# a Push-Gap study's "fell" end: the cube's centre below the table top at the end, so in the
# gap, or off the table after a skip too far
FELL = "with the cube fallen below the table top (into the gap or off the table)"


def _gap(res: HrlResult) -> list[str]:
    gap = res.push_gap
    if gap is None:
        return []
    e = gap.ends
    lines = ["", f"Push-Gap, transferred agent (seed 0), {gap.episodes} held-out episodes: "
             f"{e['success']} on the goal, {e['fell']} {FELL}, {e['other']} "
             f"elsewhere{_crossed(gap)}; the subgoal level's critic for the first test "
             f"episode's initial state: ![](img/{CRITIC})"]
    for kind in KINDS:
        g = res.push_gap_ends[kind]
        e = g.ends
        who = {"transfer": "transferred agent", "scratch": "agent from scratch"}[kind]
        lines += ["", f"Push-Gap, every {who} ({g.episodes} held-out episodes in all): "
                  f"{e['success']} on the goal, {e['fell']} {FELL}, "
                  f"{e['other']} elsewhere{_crossed(g)}."]
    return lines


def _crossed(gap) -> str:
    c = gap.crossed
    held = "" if gap.success_by is None else (
        f" ({gap.success_by['not']} of them on the goal all the same: the cube held on the "
        "gap's far edge, its centre short of it, within the task's distance of the goal)")
    return (f". The cube got past the gap over the bridge in {c['bridge']}, skipped over the "
            f"gap beside it in {c['gap']} (the paper's agents' way), and not at all in "
            f"{c['not']}{held}")


def _words(values) -> str:
    """prose.words, with episode counts written with thousands separators."""
    return prose.words([f"{x:,}" if isinstance(x, int) else x for x in values])


def _variant_facts(res: HrlResult, v: str, row: dict) -> dict:
    runs = {k: [r for r in res.training if r.task == v and r.kind == k] for k in KINDS}
    first = {k: [100 * _reach_rate(r.history[0]) for r in rs if r.history]
             for k, rs in runs.items()}
    got = [t for t in row["transfer"] if t is not None]
    with_pre = [t for t in row["transfer_with_pretraining"] if t is not None]
    return _comparison_facts(res, runs, first, row) | _best_facts(res, runs) | {
            "transfer_reached": len(got),
            "scratch_reached": sum(t is not None for t in row["scratch"]),
            "transfer_list": _words(["never" if t is None else t for t in row["transfer"]]),
            "transfer_to50_max": max(got, default=None),
            "with_pretraining_min": min(with_pre, default=None),
            "with_pretraining_max": max(with_pre, default=None),
            "first_reach_transfer_min": min(first["transfer"], default=0),
            "first_reach_transfer_max": max(first["transfer"], default=0),
            "first_reach_scratch_min": min(first["scratch"], default=0),
            "first_reach_scratch_max": max(first["scratch"], default=0),
            "transfer_finals": _words([f"{100 * x:.0f}%" for x in row["transfer_final"]])}


def _best_facts(res: HrlResult, runs: dict) -> dict:
    """Each run's best test per kind (of ``runs``), as a list and at its extremes: what the
    prose says where a kind's runs never reach 50%."""
    best = {k: [100 * max(h.success for h in r.history) for r in rs if r.history]
            for k, rs in runs.items()}
    return {"transfer_best_min": min(best["transfer"], default=0),
            "transfer_best_max": max(best["transfer"], default=0),
            "scratch_best_max": max(best["scratch"], default=0),
            "scratch_best_successes": round(max(best["scratch"], default=0) / 100
                                            * res.size.test_episodes),
            **{f"{k}_best_list": _words([f"{b:.0f}%" for b in best[k]]) for k in KINDS}}


def _mean(values) -> float | None:
    got = [v for v in values if v is not None]
    return float(np.mean(got)) if got else None


def _times_as(a: float | None, b: float | None, what: str) -> str:
    """How ``a`` episodes compare with ``b`` (both means, None: never), as the prose says it:
    "3.7 times sooner than WHAT"."""
    if a is None or b is None:
        return (f"where {what} never did" if b is None and a is not None else
                f"never, where {what} did" if a is None and b is not None else
                f"never, and neither did {what}")
    if 0.9 <= a / b <= 1.1:
        return f"about as soon as {what}"
    r = b / a if a < b else a / b
    return f"{r:.1f} times {'sooner' if a < b else 'later'} than {what}"


def _fifths(runs: list, fifth: int, episodes: int) -> tuple[list, list, list]:
    """Over ``runs``: each one's test success at ``fifth`` episodes, every test's success in
    the last fifth, every test's reach rate in the first (percentages)."""
    at = [next((100 * h.success for h in r.history if h.episode >= fifth), 0.0) for r in runs]
    late = [100 * h.success for r in runs for h in r.history if h.episode > episodes - fifth]
    reach = [100 * _reach_rate(h) for r in runs for h in r.history if h.episode <= fifth]
    return at, late, reach


def _comparison_facts(res: HrlResult, runs: dict, first: dict, row: dict) -> dict:
    """Transfer against scratch on one variant (``runs`` and the first tests' reach rates
    ``first`` per kind): means, and how they compare in words; the test rates a fifth of the
    way through (where the paper sees transfer help at once) and over the last fifth (whether
    the help lasts)."""
    t, s = _mean(row["transfer"]), _mean(row["scratch"])
    tp = _mean(row["transfer_with_pretraining"])
    early = res.size.episodes // 5
    fifths = {k: _fifths(rs, early, res.size.episodes) for k, rs in runs.items()}
    at, late, reach = ({k: f[i] for k, f in fifths.items()} for i in range(3))
    return {"transfer_mean": t, "scratch_mean": s, "with_pretraining_mean": tp,
            "scratch_list": _words(["never" if x is None else x for x in row["scratch"]]),
            "transfer_vs_scratch": _times_as(t, s, "the agents from scratch"),
            "counted_vs_scratch": _times_as(tp, s, "the agents from scratch"),
            "early": early, **{f"{k}_early": _words([f"{x:.0f}%" for x in at[k]])
                               for k in KINDS},
            **{f"{k}_early_mean": _mean(at[k]) or 0.0 for k in KINDS},
            **{f"{k}_late_mean": _mean(late[k]) or 0.0 for k in KINDS},
            **{f"first_reach_{k}_mean": _mean(first[k]) or 0.0 for k in KINDS},
            **{f"early_reach_{k}_mean": _mean(reach[k]) or 0.0 for k in KINDS}}


def _pretrain_facts(res: HrlResult, base: str) -> dict:
    """A base task's pretraining over its seeds, against the paper's episodes to 90%."""
    rs = sorted((r for r in res.pretrain if r.task == base), key=lambda r: r.seed)
    to90 = [episodes_to(r.history, 0.9) for r in rs]
    paper = PAPER["pretrain"][base]
    got = [t for t in to90 if t is not None]
    return {"seeds": len(rs), "to90_list": _words(["never" if t is None else t for t in to90]),
            "to90_mean": _mean(to90), "to90_min": min(got, default=None),
            "to90_max": max(got, default=None),
            "within_paper": sum(t is not None and t <= paper for t in to90),
            "vs_paper": _times_as(_mean(to90), paper, "the paper's agent")}


def _critic_facts(gap) -> dict:
    if gap is None or gap.q is None:
        return {}
    q = np.array(gap.q)
    iy, ix = np.unravel_index(int(np.argmax(q)), q.shape)
    y = gap.y[iy]
    # where Top's best subgoal lies: the paper's Fig. 8 finds it behind the gap
    where = ("" if gap.gap is None else "on the cube's side of the gap" if y < gap.gap[0]
             else "beyond the gap" if y > gap.gap[1] else "over the gap")
    return {"q_max_x": gap.x[ix], "q_max_y": y, "q_min": float(q.min()),
            "q_max": float(q.max()), "q_max_where": where}


def facts(res: HrlResult) -> dict:
    """Numbers the commentary cites that are not single fields of the result."""
    cpu = [r.cpu_seconds for r in res.pretrain + res.training]
    known = [c for c in cpu if c is not None]
    f: dict = {"run_hours": (res.run_seconds or 0) / 3600, "critic": _critic_facts(res.push_gap),
               # None where a record predates CPU times: the prose cites run_hours then
               "cpu_hours": sum(known) / 3600 if len(known) == len(cpu) else None}
    for v, row in summary(res).items():
        f[v] = _variant_facts(res, v, row)
    f["pretraining"] = {b: _pretrain_facts(res, b) for b in dict.fromkeys(
        r.task for r in res.pretrain)}
    for r in res.pretrain:
        best = max(r.history, key=lambda h: h.success) if r.history else None
        f[f"pretrain_{r.task}_{r.seed}"] = {
            "final": 100 * r.history[-1].success if r.history else 0,
            "best": 100 * best.success if best else 0,
            "best_at": best.episode if best else None,
            "to50": episodes_to(r.history, 0.5), "to90": episodes_to(r.history, 0.9)}
    return f


def _under_way(res: HrlResult) -> str:
    """What a section of a study under way says in place of its commentary."""
    waiting = pending(res)
    n = len(res.pretrain) + len(res.training)
    want = n + sum(w - h for h, w in waiting.values())
    return (f"**The study is under way: {n} of {want} runs recorded.** This section is made "
            f"from the records of the runs that have finished; a base task's pretraining "
            f"curves, a variant's panel of Fig. 6 and its row of the table appear once all "
            f"their runs are recorded ({NOT_RUN}: {', '.join(waiting)}). The commentary is "
            f"written from the finished study's numbers.")


def _gap_waiting(res: HrlResult) -> list[str]:
    if "push_gap" not in res.size.variants or res.push_gap is not None:
        return []
    return ["", f"Push-Gap's cube paths and Top's critic: {NOT_RUN} (`hsl experiment hrl` "
            "studies the Push-Gap policies once every Push-Gap run is recorded)."]


def section(res: HrlResult) -> str:
    notes = _under_way(res) if pending(res) else prose.render(
        "hrl", {"r": res.to_json(), "f": facts(res), "paper": PAPER},
        size=res.size_name.split(",")[0])
    lines = [notes, "", _size_line(res), "", *table(res), "", *_pretraining(res), "",
             _times(res), *_gap(res), *_gap_waiting(res),
             "", f"![](img/{FIG5})"]
    if _variants(res):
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

    def progress(self, ctx: Context, size: HrlSize) -> tuple[hrl_progress.Progress, HrlResult]:
        """What the study has recorded so far, and the result made of the recorded runs
        (nothing runs)."""
        t0 = time.perf_counter()
        prog, res = hrl_progress.progress(ctx, size, self.name)
        runs = res["pretrain"] + res["training"]
        return prog, HrlResult(experiment=self.name, title=self.title, command="",
                               size_name="", seconds=round(time.perf_counter() - t0, 1),
                               run_seconds=round(sum(r.seconds for r in runs), 1), **res)

    def figures(self, result: HrlResult, img: Path) -> list[str]:
        return figures(result, img)

    def section(self, result: HrlResult) -> str:
        return section(result)
