"""The report of ``evolt test``: its records, and its JSON form.

:class:`TheoryTestReport` holds, per action (:class:`ActionReport`), the counts
of occurrences tested and consistent, the occurrences refuting each claim
kind, the first failures, the claims no occurrence checked, the narrowed
candidates, the unexplained effects and the pre-states outside the numeric
region (docs/ci.md#testing-a-theory).  :meth:`TheoryTestReport.passed` is the
verdict: accurate enough, and nothing unchecked or unexplained that is not
allowed, and no narrowing or pre-state outside a region under ``strict``.

JSON (:func:`report_to_json`, keys sorted, 2-space indent, newline at the end)::

    {
      "format": "evolt-test", "version": 2,
      "theory": "theory.pl", "inputs": ["logs/a.pl"], "bk": ["bk/std.pl", "bk/robot.pl"],
      "atol": 1e-09, "rtol": 1e-09, "min_accuracy": 1.0,
      "strict": false, "allow_unchecked": false, "allow_unexplained": false,
      "tested": 9, "consistent": 8, "skipped": 0, "unknown": 1,
      "accuracy": 0.888888889,               # null when nothing was tested
      "accurate": false,                     # accuracy >= min_accuracy
      "unchecked": 0, "narrowed": 1, "unexplained": 0,   # totals over the actions
      "outside_region": 0,                   # occurrences outside their action's numeric region
      "passed": false,                       # the verdict (exit 0 / 1)
      "actions": [{
        "name": "move_forward", "seen": 5, "tested": 5, "consistent": 4, "skipped": 0,
        "failed": {"changes": 0, "adds": 0, "deletes": 0, "preserves": 0,
                   "relation": 1, "when": 0, "requires": 0},   # occurrences refuting each kind
        "refutations": 2,                    # claims refuted, all occurrences
        "failures": [FAILURE, ...],          # the first `limit` refutations
        "unchecked": [{"claim": "preserves", "feature": FEATURE,
                       "reason": "the feature occurs in no tested occurrence"}],
        "narrowed": [{"feature": FEATURE, "candidate": "where(offset(X:num, Y:num), ['C' = 2])",
                      "occurrences": 3, "first": FAILURE}],     # refuted where another held
        "unexplained": [{"feature": FEATURE, "occurrences": 4, "first": FAILURE}],
        "outside_region": {"occurrences": 1, "first": FAILURE,   # first: null when 0
                           "values": [{"feature": FEATURE, "value": VALUE}]}   # what its failing tests read
      }],
      "unknown_actions": [{"name": "dance", "count": 1}],
      "notes": ["..."], "warnings": ["file:line:col: message"]
    }

A ``FAILURE`` is::

    {
      "claim": "relation", "reason": "not proved",   # "unexplained" for an unexplained effect
      "feature": FEATURE,                            # or null
      "candidate": {"text": "where(travel_x(...), ['C' = 2])", "relation": "travel_x/3",
                    "param": 1, "head": TERM, "constants": {"C": 2}, "bindings": {}},   # or null
      "tests": [{"text": "front \\\\= wall", "term": TERM}],         # when / requires
      "before": VALUE, "after": VALUE,   # null when absent or not about a feature
      "predicted": {"text": "[9, 8]", "value": TERM},   # relation: the candidate's after-value, or null
      "fit": {"C": 3},                   # relation: constants of the same names that fit, or null
      "params": [VALUE, ...],
      "episode": "default", "time": 40,
      "location": {"file": "logs/a.pl", "line": 5, "column": 1}    # the action fact; or null
    }

``FEATURE`` is ``{"text": "r_pos", "term": TERM}``; ``VALUE`` is ``{"type":
"pos", "text": "[9, 14]", "value": TERM}``; ``TERM`` is structured: a number
as a JSON number, an atom as ``{"atom": name}``, a proper list as an array, a
variable as ``{"var": name}``, any other compound as ``{"functor": name,
"args": [TERM, ...]}``.  Version 2 added ``unchecked``, ``narrowed``,
``unexplained``, ``accurate``, ``strict``, ``allow_*`` and a failure's
``predicted`` and ``fit``, then ``outside_region``: a pre-state outside the
action's numeric region is counted there, not in ``failed.requires`` (its
``FAILURE`` has the claim ``requires`` and the region's tests that fail).
"""

from __future__ import annotations

import json
from collections import Counter
from dataclasses import dataclass, field

from .. import defaults as D
from ..errors import EvoltError, Pos
from ..knowledge.types import Value
from ..sld.constants import is_binding
from ..sld.tolerance import Tolerance
from ..syntax.printer import term_to_text
from ..syntax.terms import Atom, Num, Term, Var, list_items
from ..theory import candidate_text, feature_text
from .claims import CLAIMS, Refutation

JSON_VERSION = 2
DEFAULT_LIMIT = D.LIMIT


@dataclass(frozen=True)
class TheoryTestOptions:
    atol: float | None = None  # None: the theory's own tolerance
    rtol: float | None = None
    max_steps: int = D.MAX_STEPS
    min_accuracy: float = D.MIN_ACCURACY
    limit: int = DEFAULT_LIMIT  # failures kept per action
    lift: bool | None = None  # None: as the theory was learned (its header; docs/logs.md#features-named-by-an-actions-parameters-lifted-ids)
    strict: bool = False  # --strict: a narrowed candidate fails the run
    allow_unchecked: bool = False  # --allow-unchecked: claims no occurrence checked do not fail the run
    allow_unexplained: bool = False  # --allow-unexplained: effects the theory says nothing about do not fail it


@dataclass(frozen=True, slots=True)
class Failure:
    """A refuted claim and the occurrence that refuted it."""

    action: str
    refutation: Refutation
    episode: str
    time: int | float
    params: tuple[Value, ...]
    pos: Pos | None


@dataclass
class ActionReport:
    name: str
    seen: int = 0
    tested: int = 0
    consistent: int = 0
    skipped: int = 0
    failed: Counter = field(default_factory=Counter)  # claim kind -> occurrences refuting it
    refutations: int = 0
    failures: list[Failure] = field(default_factory=list)
    pending: set | None = None  # claim keys no tested occurrence has checked yet (None: none tested yet)
    present: set = field(default_factory=set)  # pending keys whose feature some tested occurrence holds
    narrowed: dict = field(default_factory=dict)  # (feature, candidate text) -> [occurrences, first Failure]
    unexplained: dict = field(default_factory=dict)  # feature -> [occurrences, first Failure]
    outside: int = 0  # occurrences whose pre-state is outside the numeric region (not refutations)
    outside_first: Failure | None = None  # the first of them, with the region's tests that fail there

    @property
    def unchecked(self) -> list[tuple[str, Term, str]]:
        """``(claim, feature, reason)`` of every claim no tested occurrence checked (none when nothing was tested)."""
        if not self.tested or not self.pending:
            return []
        out = []
        for kind, f in self.pending:
            if (kind, f) not in self.present:
                reason = "the feature occurs in no tested occurrence"
            elif kind == "preserves":
                reason = "the feature is absent from every tested pre-state"
            elif kind == "relation":
                reason = "the feature changed in no tested occurrence"
            else:
                reason = "no tested occurrence checked it"
            out.append((kind, f, reason))
        return sorted(out, key=lambda u: (CLAIMS.index(u[0]), feature_text(u[1])))


@dataclass
class TheoryTestReport:
    theory: str
    inputs: tuple[str, ...]
    bk: tuple[str, ...]
    tolerance: Tolerance
    min_accuracy: float
    limit: int
    actions: tuple[ActionReport, ...]
    unknown: tuple[tuple[str, int], ...]
    notes: list[str] = field(default_factory=list)
    warnings: list[EvoltError] = field(default_factory=list)
    strict: bool = False
    allow_unchecked: bool = False
    allow_unexplained: bool = False

    @property
    def unchecked(self) -> int:
        """Claims of tested actions that no occurrence checked."""
        return sum(len(a.unchecked) for a in self.actions)

    @property
    def narrowed(self) -> int:
        """Candidates refuted where another candidate of their feature held."""
        return sum(len(a.narrowed) for a in self.actions)

    @property
    def unexplained(self) -> int:
        """(action, feature) pairs with effects the theory says nothing about."""
        return sum(len(a.unexplained) for a in self.actions)

    @property
    def outside(self) -> int:
        """Occurrences whose pre-state is outside their action's numeric region."""
        return sum(a.outside for a in self.actions)

    @property
    def tested(self) -> int:
        return sum(a.tested for a in self.actions)

    @property
    def consistent(self) -> int:
        return sum(a.consistent for a in self.actions)

    @property
    def skipped(self) -> int:
        return sum(a.skipped for a in self.actions)

    @property
    def accuracy(self) -> float | None:
        return self.consistent / self.tested if self.tested else None

    @property
    def accurate(self) -> bool:
        """Consistent fraction >= min_accuracy; nothing tested is accurate only at 0."""
        if not self.tested:
            return self.min_accuracy <= 0
        return self.consistent >= self.min_accuracy * self.tested - 1e-9

    @property
    def passed(self) -> bool:
        """Accurate, and no unchecked claim, unexplained effect or (with strict) narrowing or pre-state
        outside a numeric region that is not allowed."""
        return (
            self.accurate
            and (self.allow_unchecked or not self.unchecked)
            and (self.allow_unexplained or not self.unexplained)
            and not (self.strict and (self.narrowed or self.outside))
        )


# -- JSON ---------------------------------------------------------------------------


def term_json(term: Term):
    """A term as structured JSON data (module docs)."""
    if isinstance(term, Num):
        return term.value
    if isinstance(term, Atom):
        return {"atom": term.name}
    if isinstance(term, Var):
        return {"var": term.name}
    items = list_items(term)
    if items is not None:
        return [term_json(t) for t in items]
    return {"functor": term.name, "args": [term_json(a) for a in term.args]}


def value_json(value: Value | None):
    if value is None:
        return None
    return {"type": value.type, "text": term_to_text(value.term), "value": term_json(value.term)}


def _failure_json(f: Failure) -> dict:
    r = f.refutation
    candidate = None
    if r.candidate is not None and r.hypothesis is not None:
        name, arity = r.hypothesis.relation
        candidate = {
            "text": candidate_text(r.candidate),
            "relation": f"{name}/{arity}",
            "param": r.hypothesis.param,
            "head": term_json(r.candidate.head),
            "constants": {n: v for n, v in r.candidate.constants if not is_binding(v)},
            "bindings": {n: term_json(v) for n, v in r.candidate.constants if is_binding(v)},
        }
    return {
        "claim": r.claim,
        "reason": r.reason,
        "feature": None if r.feature is None else {"text": feature_text(r.feature), "term": term_json(r.feature)},
        "candidate": candidate,
        "tests": [{"text": term_to_text(t), "term": term_json(t)} for t in r.tests],
        "before": value_json(r.before),
        "after": value_json(r.after),
        "params": [value_json(v) for v in f.params],
        "episode": f.episode,
        "time": f.time,
        "location": None if f.pos is None else {"file": f.pos.file, "line": f.pos.line, "column": f.pos.column},
        "predicted": None if r.predicted is None else {"text": term_to_text(r.predicted), "value": term_json(r.predicted)},
        "fit": None if r.fit is None else {n: (term_json(v) if is_binding(v) else v) for n, v in r.fit},
    }


def _feature_json(f: Term) -> dict:
    return {"text": feature_text(f), "term": term_json(f)}


def _action_json(a: ActionReport) -> dict:
    return {
        "name": a.name,
        "seen": a.seen,
        "tested": a.tested,
        "consistent": a.consistent,
        "skipped": a.skipped,
        "failed": {k: a.failed.get(k, 0) for k in CLAIMS},
        "refutations": a.refutations,
        "failures": [_failure_json(f) for f in a.failures],
        "unchecked": [{"claim": k, "feature": _feature_json(f), "reason": why} for k, f, why in a.unchecked],
        "narrowed": [
            {"feature": _feature_json(f), "candidate": text, "occurrences": n, "first": _failure_json(first)}
            for (f, text), (n, first) in sorted(a.narrowed.items(), key=lambda e: (feature_text(e[0][0]), e[0][1]))
        ],
        "unexplained": [
            {"feature": _feature_json(f), "occurrences": n, "first": _failure_json(first)}
            for f, (n, first) in sorted(a.unexplained.items(), key=lambda e: feature_text(e[0]))
        ],
        "outside_region": {
            "occurrences": a.outside,
            "first": None if a.outside_first is None else _failure_json(a.outside_first),
            "values": [] if a.outside_first is None else [
                {"feature": _feature_json(f), "value": value_json(v)} for f, v in a.outside_first.refutation.values
            ],
        },
    }


def report_to_json(report: TheoryTestReport) -> str:
    """The report as JSON (schema in the module docs)."""
    accuracy = report.accuracy
    document = {
        "format": "evolt-test",
        "version": JSON_VERSION,
        "theory": report.theory,
        "inputs": list(report.inputs),
        "bk": list(report.bk),
        "atol": report.tolerance.atol,
        "rtol": report.tolerance.rtol,
        "min_accuracy": report.min_accuracy,
        "tested": report.tested,
        "consistent": report.consistent,
        "skipped": report.skipped,
        "unknown": sum(n for _, n in report.unknown),
        "accuracy": None if accuracy is None else round(accuracy, 9),
        "accurate": report.accurate,
        "passed": report.passed,
        "unchecked": report.unchecked,
        "narrowed": report.narrowed,
        "unexplained": report.unexplained,
        "outside_region": report.outside,
        "strict": report.strict,
        "allow_unchecked": report.allow_unchecked,
        "allow_unexplained": report.allow_unexplained,
        "actions": [_action_json(a) for a in report.actions],
        "unknown_actions": [{"name": n, "count": c} for n, c in report.unknown],
        "notes": list(report.notes),
        "warnings": [str(w) for w in report.warnings],
    }
    return json.dumps(document, sort_keys=True, indent=2, allow_nan=False) + "\n"
