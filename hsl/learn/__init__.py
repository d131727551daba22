"""Learning skills from demonstrations (HIL-MT §IV-B): per-skill models, validation, reuse.

The Python API (the CLI commands ``hsl learn`` and ``hsl curve`` are thin layers over it)::

    from hsl.learn import learn, curve, Policy
    res = learn(program, new_demos, past_demos=(), mode="auto", learner="hsl", jobs=1,
                folds=20, seed=0, skills=None, progress=None)
    res.reports["MoveToLoc"]      # SkillReport: family, mode, demos, accuracy, RMSE, validated
    res.ok                        # every hole validated
    res.policy.save("table.policy.json")
    policy = Policy.load("table.policy.json", program)   # DataError if tampered or stale
    policy.body("MoveToLoc")      # a Body (hsl.robot) that the interpreter can run
    c = curve(program, new_demos, past_demos=(), mode="auto", orders=10, seed=0)
    c.mean, c.std, c.orders[0].count, c.orders[0].first["MoveToLoc"]

``program`` is a checked :class:`hsl.check.program.Program`; demonstrations are
:class:`hsl.demos.format.Demo` records (``hsl.demos.format.load_set``).
"""

from .curve import CurveResult, OrderResult, curve
from .learner import Column, LearnResult, SkillReport, fit, learn
from .policy import Policy
from .validate import MODES, ModeResult

__all__ = ["learn", "fit", "curve", "Policy", "LearnResult", "SkillReport", "Column", "CurveResult",
           "OrderResult", "ModeResult", "MODES"]
