"""Model specifications (`linear`, `quadratic`, `poly(N)`, `table`, `timed X`, `A | B`) as data."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Union

from ..errors import DataError, HslCheckError
from ..syntax import ast as A

DEGREES = {"linear": 1, "quadratic": 2}
FAMILIES = ("linear", "quadratic", "poly", "table")
MAX_DEGREE = 6  # beyond this the feature count explodes for any realistic skill


@dataclass(frozen=True, slots=True)
class FamilySpec:
    """A base family; ``degree`` is the polynomial degree (0 for ``table``)."""

    name: str  # "poly" for linear/quadratic/poly(N); "table"
    degree: int = 0

    @property
    def text(self) -> str:
        if self.name == "table":
            return "table"
        return {1: "linear", 2: "quadratic"}.get(self.degree, f"poly({self.degree})")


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


def family(name: str, degree: int | None = None) -> FamilySpec:
    """The family called ``name`` (``poly`` needs ``degree``); ValueError when unknown."""
    if name in DEGREES and degree is None:
        return FamilySpec("poly", DEGREES[name])
    if name == "table" and degree is None:
        return FamilySpec("table", 0)
    if name == "poly" and degree is not None:
        if not 1 <= degree <= MAX_DEGREE:
            raise ValueError(f"poly({degree}): the degree must be between 1 and {MAX_DEGREE}")
        return FamilySpec("poly", degree)
    if name == "poly":
        raise ValueError("poly needs a degree, e.g. poly(3)")
    if name in FAMILIES:
        raise ValueError(f"{name} takes no degree")
    raise ValueError(f"unknown model family '{name}' (one of linear, quadratic, poly(N), table)")


def from_ast(model: A.ModelSpec | None, where: str = "") -> Spec:
    """The spec of a checked skill's ``model`` clause (None: the default, quadratic)."""
    if model is None:
        return DEFAULT
    try:
        return _from_ast(model)
    except ValueError as e:
        raise HslCheckError(f"{where}: {e}" if where else str(e)) from None


def _from_ast(m: A.ModelSpec) -> Spec:
    if isinstance(m, A.Family):
        return family(m.name.text, m.degree)
    if isinstance(m, A.Timed):
        if m.cap is not None and m.cap < 0:
            raise ValueError("timed(N) needs N >= 0")
        return TimedSpec(_from_ast(m.inner), m.cap)
    if isinstance(m, A.Choice):
        opts = tuple(_from_ast(o) for o in m.options)
        if any(isinstance(o, ChoiceSpec) for o in opts):
            raise ValueError("a choice cannot nest another choice")
        return opts[0] if len(opts) == 1 else ChoiceSpec(opts)
    raise ValueError(f"not a model specification: {m!r}")


def to_json(spec: Spec) -> Any:
    if isinstance(spec, FamilySpec):
        return {"family": spec.name, "degree": spec.degree}
    if isinstance(spec, TimedSpec):
        return {"timed": to_json(spec.inner), "cap": spec.cap}
    return {"choice": [to_json(o) for o in spec.options]}


def from_json(d: Any, where: str) -> Spec:
    """Rebuild a spec from a policy file; anything malformed is a DataError."""
    try:
        if not isinstance(d, dict):
            raise ValueError("a model specification must be an object")
        if "family" in d:
            name, degree = d["family"], d.get("degree")
            if name == "table":
                return family("table")
            if name == "poly" and isinstance(degree, int) and not isinstance(degree, bool):
                return family("poly", degree)
            raise ValueError(f"bad family {name!r} of degree {degree!r}")
        if "timed" in d:
            cap = d.get("cap")
            if cap is not None and (not isinstance(cap, int) or isinstance(cap, bool) or cap < 0):
                raise ValueError(f"bad cap {cap!r}")
            inner = from_json(d["timed"], where)
            if isinstance(inner, ChoiceSpec):
                raise ValueError("timed cannot wrap a choice")
            return TimedSpec(inner, cap)
        if "choice" in d and isinstance(d["choice"], list) and len(d["choice"]) >= 2:
            opts = tuple(from_json(o, where) for o in d["choice"])
            if any(isinstance(o, ChoiceSpec) for o in opts):
                raise ValueError("a choice cannot nest another choice")
            return ChoiceSpec(opts)
        raise ValueError(f"unknown model specification {d!r}")
    except ValueError as e:
        raise DataError(f"{where}: {e}") from None
