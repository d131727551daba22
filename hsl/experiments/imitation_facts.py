"""Numbers the imitation experiments' commentary cites that are not single fields of their
results: each study under each rule, with its count's mean, spread and success, derived here
from the result alone.  A template reads them as ``{f[run][I][st][J][RULE][FIELD]}``, runs and
studies in the result's order."""

from __future__ import annotations

from .prose import words


def _judged(st: dict) -> dict:
    done = [c for c in st["counts"] if c is not None]
    s = st["success"] or {"successes": 0, "episodes": 0, "rate": 0.0}
    return {"mean": st["mean"], "sem": st["sem"], "orders": len(st["counts"]),
            "failed": st["failed_orders"], "done": len(done),
            "min": min(done, default=None), "max": max(done, default=None),
            "counts": words(["never" if c is None else c for c in st["counts"]]),
            "successes": s["successes"], "episodes": s["episodes"],
            "pct": 100 * s["rate"], "blockers": ", ".join(sorted(st["blockers"])) or "none",
            "skills": st["per_skill"]}


def _run(run: dict) -> dict:
    vs = run["success_vs_demos"]
    flat = run.get("flat") or {}
    best = max((r for _, r in flat.get("success_vs_demos", [])), default=0.0)
    return {"st": [{**{j["rule"]: _judged(j) for j in [st, *st["also"]]},
                    "label": st["label"]} for st in run["studies"]],
            "new": run["new_demos"], "past": run["past_demos"],
            "vs_last": 100 * vs[-1][1] if vs else None,
            "flat_best": 100 * best,
            "flat_max_demos": max((n for n, _ in flat.get("success_vs_demos", [])), default=0)}


def facts(result) -> dict:
    doc = result.to_json()
    out = {"run": [_run(r) for r in doc["runs"]], "size": doc["size"],
           "held_out": doc["size"]["eval_episodes"],
           "vs_episodes": 2 * doc["size"]["eval_episodes"]}
    if doc["zero_shot"]:
        z = doc["zero_shot"]
        out["zero"] = {**z["success"], "train": z["train_demos"]}
    return out


FACTS = {"clear_table": facts, "set_table": facts, "pyramid": facts, "fetch": facts}
