"""Policy files: learned skill models as plain JSON, checked on load, served as skill bodies.

Format (``hsl_policy: 1``), one JSON object::

    {"hsl_policy": 1, "program": "table", "learner": "hsl", "hsl_version": "0.1.0",
     "skills": {"MoveToLoc": {"signature": {...}, "signature_hash": "...", "validated": true,
                              "mode": "new", "report": {...}, "model": {...}}},
     "digest": "sha256:<hex>"}

``model`` holds numbers and parameter names only; loading never runs code.  The digest is a
SHA-256 over the canonical JSON of everything else: it catches corrupted or edited files (it is
not a signature: whoever can write the file can recompute it).  Loading also refuses a policy
whose skills no longer match the sketch, naming the skill that changed, and any model whose
arrays do not fit its skill (which would otherwise crash mid-run).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from .. import __version__
from ..check.program import Program
from ..demos.format import write_atomic
from ..errors import DataError
from ..signature import SkillSig, diff_signatures
from .. import modelspec as S
from .data import encoding
from .estimators import Timed
from .features import Layout, decode, encode_input, make_layout
from .skillmodel import ChoiceModel, SkillModel, _cols
from .state import from_state, to_state

SCHEMA = 1
MAX_BYTES = 512 * 1024 * 1024


@dataclass(frozen=True)
class Entry:
    """One learned skill: its signature, feature layout, fitted model and how it validated."""

    sig: SkillSig
    layout: Layout
    model: SkillModel | ChoiceModel
    validated: bool
    mode: str | None
    report: Mapping[str, Any]


@dataclass(frozen=True)
class LearnedActivation:
    layout: Layout
    model: SkillModel | ChoiceModel
    args: tuple

    def step(self, cnt: int, prev: str | None, ret: tuple) -> tuple:
        x = np.asarray([encode_input(self.layout, self.args, cnt, prev, ret,
                                     f"learned {self.layout.sig.name}")])
        ops, Y = self.model.predict(x)
        return decode(self.layout, int(ops[0]), Y[0])


@dataclass(frozen=True)
class LearnedBody:
    """A skill body whose every step is a prediction of the learned model (Fig. 2)."""

    layout: Layout
    model: SkillModel | ChoiceModel

    def start(self, args: tuple) -> LearnedActivation:
        return LearnedActivation(self.layout, self.model, tuple(args))


@dataclass(frozen=True)
class Policy:
    """The learned models of one sketch's skills; ``body(skill)`` fills a skill with one."""

    program: str
    learner: str
    entries: Mapping[str, Entry]

    @property
    def skills(self) -> list[str]:
        return list(self.entries)

    def validated(self, skill: str) -> bool:
        e = self.entries.get(skill)
        return bool(e and e.validated)

    def body(self, skill: str) -> LearnedBody | None:
        """The learned body of ``skill`` (validated or not), None when none was learned."""
        e = self.entries.get(skill)
        if e is not None and hasattr(e.model, "as_body"):  # a model that drives its own steps
            return e.model.as_body()
        return LearnedBody(e.layout, e.model) if e else None

    # -------------------------------------------------------------------- files

    def to_json(self) -> dict:
        skills = {}
        for name, e in sorted(self.entries.items()):
            skills[name] = {"signature": e.sig.to_json(), "signature_hash": e.sig.hash,
                            "validated": e.validated, "mode": e.mode, "report": dict(e.report),
                            "model": model_state(e.model)}
        doc = {"hsl_policy": SCHEMA, "program": self.program, "learner": self.learner,
               "hsl_version": __version__, "skills": skills}
        doc["digest"] = digest(doc)
        return doc

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        try:
            text = json.dumps(self.to_json(), sort_keys=True, allow_nan=False)
        except ValueError:
            raise DataError(f"{path}: a learned model has non-finite numbers; not saved") \
                from None
        try:
            write_atomic(path, (text + "\n").encode("utf-8"))
        except OSError as e:
            raise DataError(f"{path}: cannot write the policy ({e.strerror or e})") from None
        return path

    @staticmethod
    def load(path: str | Path, program: Program) -> "Policy":
        """Read a policy file for ``program``; DataError when it is not one, or not for it."""
        path = Path(path)
        try:
            if path.stat().st_size > MAX_BYTES:
                raise DataError(f"{path}: too large to be a policy file")
            doc = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise DataError(f"{path}: no such policy file") from None
        except (OSError, UnicodeDecodeError, json.JSONDecodeError, RecursionError) as e:
            raise DataError(f"{path}: not a policy file ({type(e).__name__})") from None
        return Policy.from_json(doc, program, str(path))

    @staticmethod
    def from_json(doc: Any, program: Program, where: str = "policy") -> "Policy":
        if not isinstance(doc, dict) or "hsl_policy" not in doc:
            raise DataError(f"{where}: not an hsl policy file (no 'hsl_policy')")
        if doc["hsl_policy"] != SCHEMA:
            raise DataError(f"{where}: policy format {doc['hsl_policy']!r} is not supported "
                            f"(this hsl reads version {SCHEMA}); learn it again")
        if doc.get("digest") != digest(doc):
            raise DataError(f"{where}: the file was modified after it was written (content "
                            "digest mismatch); refusing to load it")
        skills, learner = doc.get("skills"), doc.get("learner")
        if not isinstance(skills, dict) or not isinstance(learner, str):
            raise DataError(f"{where}: malformed policy (no skills or learner)")
        try:
            enc = encoding(learner)
            found = {n: SkillSig.from_json(d["signature"]) for n, d in skills.items()}
        except (KeyError, TypeError, ValueError, AttributeError) as e:
            raise DataError(f"{where}: malformed policy ({e})") from None
        except DataError as e:
            raise DataError(f"{where}: {e.message}") from None
        expected = {n: program.signatures[n] for n in found if n in program.signatures}
        problems = diff_signatures(expected, found)
        if problems:
            raise DataError(f"{where}: learned for a different sketch: " + "; ".join(problems)
                            + "; learn it again from demonstrations of this sketch")
        entries = {}
        for name, d in skills.items():
            sig = expected[name]
            lay = make_layout(sig, enc)
            try:
                model = model_from_state(d["model"], lay, learner)
                rep = d.get("report") or {}
                if not isinstance(rep, dict):
                    raise ValueError("report must be an object")
                entries[name] = Entry(sig, lay, model, bool(d.get("validated")),
                                      d.get("mode"), rep)
            except (KeyError, TypeError, ValueError, IndexError, AttributeError) as e:
                raise DataError(f"{where}: skill {name}: malformed model ({e})") from None
        return Policy(str(doc.get("program", "")), learner, entries)


def digest(doc: Mapping) -> str:
    body = {k: v for k, v in doc.items() if k != "digest"}
    try:
        blob = json.dumps(body, sort_keys=True, allow_nan=False, separators=(",", ":"))
    except (TypeError, ValueError):
        return ""
    return "sha256:" + hashlib.sha256(blob.encode("utf-8")).hexdigest()


# ----------------------------------------------------------------- model states

def model_state(model) -> dict:
    if hasattr(model, "to_state"):  # RL holes (hsl.rl.policyio) serialise themselves
        return model.to_state()
    if isinstance(model, ChoiceModel):
        return {"kind": "choice", "spec": S.to_json(model.spec), "chosen": model.chosen_,
                "model": model_state(model.model_)}
    outs = []
    for o in model.outputs_:
        if o is None:
            outs.append(None)
        elif "all" in o:
            outs.append({"all": to_state(o["all"])})
        else:
            outs.append({"real": to_state(o["real"]) if o["real"] is not None else None,
                         "enum": [to_state(c) for c in o["enum"]]})
    return {"kind": "skill", "spec": S.to_json(model.spec), "chooser": to_state(model.chooser_),
            "outputs": outs}


def model_from_state(d: Any, layout: Layout, learner: str):
    """Rebuild and check a skill model; ValueError on anything inconsistent."""
    if not isinstance(d, dict):
        raise ValueError("a model must be an object")
    if d.get("kind") == "hac":  # a hole learned by reinforcement: its arrays, numpy only
        from ..rl.policyio import hac_from_state
        return hac_from_state(d, layout.sig)
    spec = S.from_json(d.get("spec"), "model")
    if d.get("kind") == "choice":
        if not isinstance(spec, S.ChoiceSpec):
            raise ValueError("a choice model needs a choice specification")
        chosen = d.get("chosen")
        if not isinstance(chosen, int) or not 0 <= chosen < len(spec.options):
            raise ValueError(f"bad chosen option {chosen!r}")
        m = ChoiceModel(spec, layout, learner)
        m.chosen_, m.scores_ = chosen, []
        m.model_ = model_from_state(d.get("model"), layout, learner)
        if m.model_.spec != spec.options[chosen]:
            raise ValueError("the chosen model does not match its option")
        return m
    if d.get("kind") != "skill" or isinstance(spec, S.ChoiceSpec):
        raise ValueError(f"unknown model kind {d.get('kind')!r}")
    m = SkillModel(spec, layout, learner)
    n = layout.n_features
    m.chooser_ = _est(d.get("chooser"), n, range(len(layout.ops)), "the operation chooser")
    outs = d.get("outputs")
    if not isinstance(outs, list) or len(outs) != len(layout.ops):
        raise ValueError(f"expected outputs for {len(layout.ops)} operations")
    m.outputs_ = []
    for k, o in enumerate(outs):
        real, enum = _cols(layout, k)
        what = f"the outputs of {layout.op_name(k)}"
        if o is None:
            m.outputs_.append(None)
        elif learner == "hilmt":
            m.outputs_.append({"all": _est(o.get("all"), n, None, what, len(real) + len(enum))})
        else:
            reg = o.get("real")
            if bool(real) != (reg is not None):
                raise ValueError(f"{what}: real outputs do not match the signature")
            enums = o.get("enum")
            if not isinstance(enums, list) or len(enums) != len(enum):
                raise ValueError(f"{what}: enum outputs do not match the signature")
            m.outputs_.append({
                "real": _est(reg, n, None, what, len(real)) if real else None,
                "enum": [_est(c, n, range(len(layout.out_cols[j].members)), what)
                         for c, j in zip(enums, enum)]})
    return m


def _est(d, n_features: int, labels, what: str, n_out: int | None = None):
    est = from_state(d)
    if est.n_features_in_ != n_features:
        raise ValueError(f"{what}: expects {est.n_features_in_} features, the skill has "
                         f"{n_features}")
    for e in _leaves(est):
        if labels is not None:
            cl = np.asarray(getattr(e, "classes_", []))
            if cl.dtype.kind not in "iu" or not np.isin(cl, list(labels)).all() or not cl.size:
                raise ValueError(f"{what}: predicts labels outside its range")
        elif n_out is not None and max(1, getattr(e, "n_outputs_", 0)) != n_out:
            raise ValueError(f"{what}: predicts {getattr(e, 'n_outputs_', 0)} values, "
                             f"expected {n_out}")
    return est


def _leaves(est):
    if isinstance(est, Timed):
        for e in est.estimators_:
            yield from _leaves(e)
    else:
        yield est
