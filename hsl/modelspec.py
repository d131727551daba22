"""Model specifications (``linear``, ``quadratic``, ``poly(N)``, ``table``, ``timed X``,
``A | B``) and the registry of model families.

This is the one home of a skill's ``model`` clause.  The checker resolves the clause here into
the :data:`Spec` the learner builds its estimators from; policy files store the spec as JSON
through :func:`to_json`/:func:`from_json`.  Nothing here imports scikit-learn: a family names its
estimator classes (in :mod:`hsl.learn.estimators`), and the learner looks them up.  Adding a
family is one :data:`FAMILIES` entry plus its estimator classes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple, Union

from .errors import DataError, Span
from .syntax import ast as A


@dataclass(frozen=True, slots=True)
class Family:
    """One family as a sketch writes it."""

    name: str  # as written: "linear", "poly"
    kind: str  # the estimators it builds (FamilySpec.name): "poly", "table"
    classifier: str  # estimator class names in hsl.learn.estimators
    regressor: str
    degree: int | None = None  # the degree it stands for; None: written with one, name(N)
    degrees: tuple[int, int] = (0, 0)  # the allowed range of N when written name(N)
    doc: str = ""


MAX_DEGREE = 6  # beyond this the feature count explodes for any realistic skill
_POLY = ("poly", "PolyClassifier", "PolyRegressor")
_TABLE = ("table", "TableClassifier", "TableRegressor")
FAMILIES: dict[str, Family] = {f.name: f for f in (
    Family("linear", *_POLY, degree=1, doc="linear in the features"),
    Family("quadratic", *_POLY, degree=2, doc="quadratic in the features (the default)"),
    Family("poly", *_POLY, degrees=(1, MAX_DEGREE), doc="polynomial of degree N"),
    Family("table", *_TABLE, degree=0, doc="look-up of the inputs seen in training"),
)}
KINDS: dict[str, Family] = {}
for _f in FAMILIES.values():
    KINDS.setdefault(_f.kind, _f)  # one family per kind names its estimator classes
SYNTAX = "linear, quadratic, poly(N), table, timed X, timed(N) X, A | B"


@dataclass(frozen=True, slots=True)
class FamilySpec:
    """A base family: ``name`` is its kind (``poly``, ``table``), ``degree`` its degree."""

    name: str
    degree: int = 0

    @property
    def family(self) -> Family:
        return KINDS[self.name]

    @property
    def text(self) -> str:
        f = _written(self.name, self.degree)
        return f.name if f.degree is not None else f"{f.name}({self.degree})"


@dataclass(frozen=True, slots=True)
class TimedSpec:
    """One ``inner`` model per step-counter value; counters >= ``cap`` share the cap's model."""

    inner: "Spec"
    cap: int | None = None

    @property
    def text(self) -> str:
        cap = f"({self.cap})" if self.cap is not None else ""
        return f"timed{cap} {self.inner.text}"


@dataclass(frozen=True, slots=True)
class ChoiceSpec:
    """``A | B``: the option that validates first under internal cross-validation."""

    options: tuple["Spec", ...]

    @property
    def text(self) -> str:
        return " | ".join(o.text for o in self.options)


Spec = Union[FamilySpec, TimedSpec, ChoiceSpec]
DEFAULT = FamilySpec("poly", 2)


class Problem(NamedTuple):
    """Why a model clause is refused (``span`` None outside a sketch, e.g. a policy file)."""

    span: Span | None
    message: str
    hint: str | None = None


def _written(kind: str, degree: int) -> Family:
    """How a sketch writes the family of this kind and degree (its own name, else name(N))."""
    fams = [f for f in FAMILIES.values() if f.kind == kind]
    return next((f for f in fams if f.degree == degree), None) or \
        next((f for f in fams if f.degree is None), fams[0])


# ------------------------------------------------------------------------------ the rules
# Each rule returns the spec, or raises _Refused; both the checker (with spans) and the policy
# reader (without) use them, so the two cannot disagree.

class _Refused(Exception):
    def __init__(self, problem: Problem):
        self.problem = problem


def family(name: str, degree: int | None = None, span: Span | None = None) -> FamilySpec:
    f = FAMILIES.get(name)
    if f is None:
        from .errors import did_you_mean
        raise _Refused(Problem(span, f"unknown model family '{name}'",
                               did_you_mean(name, [*FAMILIES, "timed"]) or f"families: {SYNTAX}"))
    if f.degree is not None:
        if degree is not None:
            raise _Refused(Problem(span, f"'{name}' takes no degree",
                                   f"use poly({degree}) for degree {degree}"))
        return FamilySpec(f.kind, f.degree)
    lo, hi = f.degrees
    if degree is None:
        raise _Refused(Problem(span, f"'{name}' needs a degree, e.g. {name}(3)"))
    if not lo <= degree <= hi:
        raise _Refused(Problem(span, f"degree of {name} must be {lo}..{hi}"))
    return FamilySpec(f.kind, degree)


def timed(inner: Spec, cap: Any, span: Span | None = None,
          inner_span: Span | None = None) -> TimedSpec:
    if cap is not None and (not isinstance(cap, int) or isinstance(cap, bool) or cap < 1):
        raise _Refused(Problem(span, "the counter cap of 'timed(N)' must be at least 1"))
    if isinstance(inner, TimedSpec):
        raise _Refused(Problem(inner_span or span, "'timed' inside 'timed' means nothing more"))
    if isinstance(inner, ChoiceSpec):
        raise _Refused(Problem(span, "'timed' cannot wrap a choice",
                               "write 'timed A | timed B' for a choice of timed models"))
    return TimedSpec(inner, cap)


def choice(options: tuple[Spec, ...], span: Span | None = None) -> Spec:
    if any(isinstance(o, ChoiceSpec) for o in options):
        raise _Refused(Problem(span, "a choice cannot nest another choice"))
    return options[0] if len(options) == 1 else ChoiceSpec(options)


# ------------------------------------------------------------------------ from a sketch

def resolve(model: A.ModelSpec | None) -> tuple[Spec | None, list[Problem]]:
    """The spec of a ``model`` clause (None: the default), or None and every problem in it."""
    if model is None:
        return DEFAULT, []
    problems: list[Problem] = []
    spec = _resolve(model, problems)
    return (spec if not problems else None), problems


def _resolve(m: A.ModelSpec, problems: list[Problem]) -> Spec | None:
    try:
        if isinstance(m, A.Family):
            return family(m.name.text, m.degree, m.name.span if m.name.text not in FAMILIES
                          else m.span)
        if isinstance(m, A.Timed):
            inner = _resolve(m.inner, problems)
            return None if inner is None else timed(inner, m.cap, m.span, m.inner.span)
        opts = [_resolve(o, problems) for o in m.options]
        known = tuple(o for o in opts if o is not None)  # every option's problem is reported
        return choice(known, m.span) if len(known) == len(opts) else None
    except _Refused as e:
        problems.append(e.problem)
        return None


# --------------------------------------------------------------------------- policy files

def to_json(spec: Spec) -> Any:
    if isinstance(spec, FamilySpec):
        return {"family": spec.name, "degree": spec.degree}
    if isinstance(spec, TimedSpec):
        return {"timed": to_json(spec.inner), "cap": spec.cap}
    return {"choice": [to_json(o) for o in spec.options]}


def from_json(d: Any, where: str) -> Spec:
    """Rebuild a spec from a policy file, by the same rules; anything malformed: DataError."""
    try:
        return _from_json(d)
    except _Refused as e:
        raise DataError(f"{where}: {e.problem.message}") from None


def _from_json(d: Any) -> Spec:
    if not isinstance(d, dict):
        raise _Refused(Problem(None, "a model specification must be an object"))
    if "family" in d:
        kind, degree = d["family"], d.get("degree")
        f = _written(kind, degree) if kind in KINDS and isinstance(degree, int) \
            and not isinstance(degree, bool) else None
        if f is None:
            raise _Refused(Problem(None, f"bad family {kind!r} of degree {degree!r}"))
        spec = family(f.name, None if f.degree is not None else degree)
        if spec.degree != degree:
            raise _Refused(Problem(None, f"bad family {kind!r} of degree {degree!r}"))
        return spec
    if "timed" in d:
        return timed(_from_json(d["timed"]), d.get("cap"))
    if "choice" in d and isinstance(d["choice"], list) and len(d["choice"]) >= 2:
        return choice(tuple(_from_json(o) for o in d["choice"]))
    raise _Refused(Problem(None, f"unknown model specification {d!r}"))
