"""The theory model (docs/theories.md): what ``evolt learn`` produces.

What ``evolt learn`` produces is a :class:`Theory`: one :class:`ActionTheory`
per action name, each saying which features the action changes, preserves,
adds and deletes, and which candidate relations (:class:`Candidate`) survived
refinement for every changed feature.  Sibling modules turn that model into the
theory file -- Prolog text that EVOLT and SWI-Prolog both read -- or JSON,
and read such files back into the same model, which is what ``evolt diff`` compares.

Canonical form
--------------
The file is meant to live in git, so the same meaning must always give the
same bytes.  The writer therefore never trusts the order it is given:

* actions are sorted by name;
* features (in ``relation_is``, in the feature lists and in
  ``effect_support``) are sorted by their printed text (:func:`feature_text`),
  candidates by their printed text, constants by name; texts are compared as
  Python strings, i.e. by Unicode code point;
* a constant is printed by :func:`format_constant`: an integer when it is
  integral within the theory's tolerance, else the decimal with the fewest
  significant digits that is within the tolerance of the solved value
  (``2/3`` prints ``0.666666667`` with the default tolerance);
* anonymous variables (``_``) are all alike, whatever serial the parser gave
  them, and a variable ``_Name`` is ``Name`` (the writer marks singletons so);
* conditions: ``when`` sorted by feature, every list of tests by its text.

:func:`canonical` applies exactly these rules to a model, so
``read_theory(to_prolog(t)) == canonical(t)`` for every theory ``t``, and
``read_theory(to_prolog(t)) == t`` when ``t`` is already canonical
(``canonical(t) == t``).  Rounding is not always idempotent: a value rounded to
the edge of the tolerance can, rarely, round once more to fewer digits when it
is written again.  The learner writes from solved values, so the same inputs
still give the same bytes, and ``evolt diff`` compares with a tolerance.
"""

from __future__ import annotations

import math
from html import escape
from dataclasses import dataclass, replace
from typing import Callable, Iterable

from .. import defaults as D
from ..syntax.printer import format_number, term_to_text
from ..syntax.terms import Atom, Num, Struct, Term, Var, mklist
from ..sld.constants import constant_term, is_binding
from ..sld.tolerance import Tolerance

BANNER = "% EVOLT theory. Do not edit: regenerate with `evolt learn`."
REFINE_MODES = D.REFINE_MODES
DEFAULT_REFINE = D.REFINE  # what a header that does not say means (evolt_cli/defaults.py)
DEFAULT_ATOL = D.ATOL
DEFAULT_RTOL = D.RTOL
DEFAULT_MIN_SUPPORT = D.MIN_SUPPORT
DEFAULT_MAX_STEPS = D.MAX_STEPS
JSON_VERSION = 1

Constant = tuple[str, "int | float | Term"]
"""``(name, value)`` in ``where/2``: a number for a theory constant, a term
(a feature id, lifted or plain) for a binding (docs/background-knowledge.md#bindings-which-feature-a-relation-read)."""


# --------------------------------------------------------------------------
# The model (docs/DESIGN.md, "Theory")
# --------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Candidate:
    """One surviving explanation of a feature's change."""

    head: Term  # as printed: BK head, parameter slot = Pi:ti
    constants: tuple[Constant, ...] = ()


@dataclass(frozen=True, slots=True)
class ActionTheory:
    """What one action means."""

    name: str
    params: tuple[str, ...]  # types of P1..Pk
    relations: tuple[tuple[Term, tuple[Candidate, ...]], ...]  # feature id -> candidates
    used: int
    seen: int
    preserves: tuple[Term, ...] = ()
    changes: tuple[Term, ...] = ()
    adds: tuple[Term, ...] = ()
    deletes: tuple[Term, ...] = ()
    support: tuple[tuple[Term, int, int], ...] = ()  # effect_support(Name, F, Changed, Used)
    # Conditions (docs/theories.md#conditions): tests that held whenever a feature changed, and
    # tests that held whenever the action was taken; no learner fills them yet.
    when: tuple[tuple[Term, tuple[Term, ...]], ...] = ()  # action_when(Name, F, [Test, ...])
    requires: tuple[Term, ...] = ()  # action_requires(Name, [Test, ...])


@dataclass(frozen=True, slots=True)
class Theory:
    """A whole theory file."""

    actions: tuple[ActionTheory, ...]
    inputs: tuple[str, ...] = ()
    bk: tuple[str, ...] = ()
    refine: str = DEFAULT_REFINE
    atol: float = DEFAULT_ATOL
    rtol: float = DEFAULT_RTOL
    min_support: float = DEFAULT_MIN_SUPPORT
    max_steps: int = DEFAULT_MAX_STEPS
    max_tests: int | None = None  # conditions: the learner's bound on tests per condition
    precondition_degree: int | None = None  # conditions: 2 when the numeric region had the products of two features
    lift: bool = True  # learned with lifted feature ids (docs/logs.md#features-named-by-an-actions-parameters-lifted-ids); --no-lift: False

    @property
    def tolerance(self) -> Tolerance:
        return Tolerance(self.atol, self.rtol)

    def to_prolog(self) -> str:
        """The theory file, byte for byte what ``evolt learn`` writes (docs/theories.md)."""
        from . import to_prolog  # the writer, through the package's face: it imports this module

        return to_prolog(self)

    def to_json(self) -> str:
        """The JSON form, byte for byte what ``evolt learn --format json`` writes (docs/theories.md#json)."""
        from . import to_json

        return to_json(self)

    def _repr_html_(self) -> str:
        """A small table for Jupyter: per action its parameters, occurrences, changes and candidates."""
        rows = "".join(
            f"<tr><td>{escape(a.name)}</td><td>{escape(', '.join(a.params))}</td><td>{a.used}/{a.seen}</td>"
            f"<td>{escape(', '.join(feature_text(f) for f in a.changes))}</td>"
            f"<td>{sum(len(c) for _, c in a.relations)}</td></tr>"
            for a in self.actions
        )
        return (
            f"<table><caption>EVOLT theory: {len(self.actions)} action(s), refine {escape(self.refine)}</caption>"
            "<tr><th>action</th><th>parameters</th><th>used/seen</th><th>changes</th><th>candidates</th></tr>"
            f"{rows}</table>"
        )


# --------------------------------------------------------------------------
# Printing pieces
# --------------------------------------------------------------------------


def feature_text(feature: Term) -> str:
    """A feature id as written in theories: ``r_pos``, ``obj_pos(obst)/2``.

    An entry named ``'[]'`` is written quoted, ``'[]'``: for SWI-Prolog (and
    EVOLT) the bare ``[]`` is the empty list, a different constant.
    """
    if isinstance(feature, Struct) and feature.name == "/" and len(feature.args) == 2:
        left, right = feature.args
        if isinstance(right, Num) and isinstance(right.value, int) and right.value >= 0:
            return f"{_base_text(left, 400)}/{right.value}"
    return _base_text(feature, 1200)


def _base_text(term: Term, priority: int) -> str:
    return term_to_text(term, priority)


def constant_value(value: int | float, atol: float = DEFAULT_ATOL, rtol: float = DEFAULT_RTOL) -> int | float:
    """The canonical number for a solved constant (see :func:`format_constant`)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise TypeError(f"a theory constant must be a number, not {value!r}")
    if isinstance(value, int):
        return value
    if not math.isfinite(value):
        raise ValueError(f"a theory constant must be finite, not {value!r}")
    tol = Tolerance(atol, rtol)
    nearest = round(value)
    if tol.eq(float(nearest), value):
        return int(nearest)
    return _shortest_decimal(value, tol)


def _shortest_decimal(value: float, tol: Tolerance) -> float:
    for digits in range(1, 18):
        candidate = float(f"{value:.{digits - 1}e}")
        if tol.eq(candidate, value):
            return candidate
    return value  # pragma: no cover - 17 significant digits always round-trip


def canonical_constant(value: "int | float | Term", atol: float = DEFAULT_ATOL, rtol: float = DEFAULT_RTOL):
    """A constant's canonical number (:func:`constant_value`); a binding (a term) as it is.

    >>> canonical_constant(2.0000000001), canonical_constant(Atom("fuel_cost"))
    (2, Atom(name='fuel_cost'))
    """
    return value if is_binding(value) else constant_value(value, atol, rtol)


def format_constant(value: int | float, atol: float = DEFAULT_ATOL, rtol: float = DEFAULT_RTOL) -> str:
    """A constant as written in ``where/2``.

    >>> format_constant(2.0000000001), format_constant(2 / 3), format_constant(-0.25)
    ('2', '0.666666667', '-0.25')
    >>> format_constant(1 / 3, atol=1e-3, rtol=0.0), format_constant(3.2e-7, 1e-12, 1e-12)
    ('0.333', '3.2e-7')
    """
    return format_number(constant_value(value, atol, rtol))


def format_header_number(value: float) -> str:
    """Header numbers: Python's ``repr`` of the float (``1e-09``, ``0.001``, ``1.0``)."""
    return repr(float(value))


def _canonical_constants(constants: Iterable[Constant], tol: Tolerance) -> tuple[Constant, ...]:
    return tuple(sorted(((name, canonical_constant(v, tol.atol, tol.rtol)) for name, v in constants), key=_by_name))


def _by_name(constant: Constant) -> str:
    return constant[0]


def candidate_term(candidate: Candidate) -> Term:
    """The candidate as a term: its head, or ``where(Head, ['C' = V, ...])``.

    The constants are used as they are; :func:`canonical` rounds them first.
    """
    if not candidate.constants:
        return candidate.head
    items = [Struct("=", (Atom(name), constant_term(value))) for name, value in sorted(candidate.constants, key=_by_name)]
    return Struct("where", (candidate.head, mklist(items)))


def candidate_text(candidate: Candidate) -> str:
    return term_to_text(candidate_term(candidate), 999)



# --------------------------------------------------------------------------
# Canonical form
# --------------------------------------------------------------------------


def _plain_anonymous(term: Term) -> Term:
    """Every ``_`` alike: the parser numbers them per file, which means nothing here.

    A ``_Name`` variable is ``Name``: the writer marks a variable that occurs
    once in its clause with a leading ``_`` (so SWI-Prolog does not warn
    about singletons), which is layout, not meaning.
    """
    if isinstance(term, Var):
        if term.name == "_":
            return Var("_")
        if term.name[:1] == "_" and term.name[1:2].isupper() and term.serial == 0:
            return Var(term.name[1:])
        return term
    if isinstance(term, Struct):
        return Struct(term.name, tuple(_plain_anonymous(a) for a in term.args), term.pos, term.depth)
    return term


def test_text(test: Term) -> str:
    """A condition's test as written in a theory: ``front \\= wall``, ``\\+ clear_ahead(r_pos)``."""
    return term_to_text(test, 999)


def _sorted_tests(tests: Iterable[Term]) -> tuple[Term, ...]:
    return tuple(sorted((_plain_anonymous(t) for t in tests), key=test_text))


def _sorted_features(features: Iterable[Term]) -> tuple[Term, ...]:
    return tuple(sorted(features, key=feature_text))


def _sorted_action(action: ActionTheory, constants: Callable[[tuple[Constant, ...]], tuple[Constant, ...]]) -> ActionTheory:
    def fix(c: Candidate) -> Candidate:
        return Candidate(_plain_anonymous(c.head), constants(c.constants))

    relations = tuple(
        sorted(
            ((f, tuple(sorted(map(fix, cands), key=candidate_text))) for f, cands in action.relations),
            key=lambda pair: feature_text(pair[0]),
        )
    )
    return replace(
        action,
        params=tuple(action.params),
        relations=relations,
        preserves=_sorted_features(action.preserves),
        changes=_sorted_features(action.changes),
        adds=_sorted_features(action.adds),
        deletes=_sorted_features(action.deletes),
        support=tuple(sorted(action.support, key=lambda s: feature_text(s[0]))),
        when=tuple(sorted(((f, _sorted_tests(ts)) for f, ts in action.when), key=lambda w: feature_text(w[0]))),
        requires=_sorted_tests(action.requires),
    )


def sorted_theory(theory: Theory, constants: Callable[[tuple[Constant, ...]], tuple[Constant, ...]]) -> Theory:
    actions = tuple(sorted((_sorted_action(a, constants) for a in theory.actions), key=lambda a: a.name))
    return replace(theory, actions=actions, inputs=tuple(theory.inputs), bk=tuple(theory.bk))


def canonical(theory: Theory) -> Theory:
    """``theory`` as the writer sees it: sorted, constants rounded (module docs)."""
    tol = theory.tolerance
    return sorted_theory(theory, lambda cs: _canonical_constants(cs, tol))

