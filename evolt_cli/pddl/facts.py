"""What the export reads of an action's facts, and the orders it writes candidates in.

* :func:`when_pairs`: ``action_when`` as feature text -> tests;
* :func:`test_parts`: a test ``Op(Lhs, Rhs)`` as its three parts (the value
  without its type);
* :func:`required_features`: the features ``action_requires`` names in a test
  that they are present for (numeric tests, ``present(F)``, ``F = V`` but for
  ``F = 0``, which a closed-world atom passes when absent).  Each was present
  before every used occurrence of the action, so one that is not in
  ``action_preserves`` had an effect in some occurrence;
* :func:`simplicity` (the safe export: fewer bindings, no fitted constant,
  integral constants, then the text) and :func:`rank` (the unsafe export:
  features named by the parameters, constants only, particular objects).
"""

from __future__ import annotations

from typing import Mapping

from ..pipeline.truth import is_closed
from ..sld.constants import is_binding
from ..syntax.terms import Atom, Num, Struct, Term
from ..theory import candidate_text, feature_text
from . import numeric as nm
from .symbols import BOUND_RELATIONS, name_of, param_index, plain_value


def when_pairs(action) -> dict[str, tuple[Term, ...]]:
    when = getattr(action, "when", ())
    pairs = when.items() if isinstance(when, Mapping) else when
    return {feature_text(f): tuple(tests) for f, tests in pairs}


def rank(candidate) -> int:
    """The unsafe export's order: a relation reading features named by the parameters (0),
    then one with constants only (1), then one reading features of particular objects (2)."""
    from ..pipeline.lifting import is_lifted

    if name_of(candidate.head) not in BOUND_RELATIONS:
        return 1
    bound = [v for _, v in candidate.constants if isinstance(v, (Atom, Struct)) and is_binding(v)]
    return 0 if bound and all(isinstance(v, Atom) or is_lifted(v) for v in bound) else 2


def simplicity(candidate) -> tuple:
    """The safe export's order: fewer bindings, no fitted constant, integral constants, then the text."""
    bindings = sum(1 for _, v in candidate.constants if isinstance(v, (Atom, Struct)) and is_binding(v))
    fitted = [v for _, v in candidate.constants if isinstance(v, (int, float)) and not isinstance(v, bool)]
    fractional = any(nm.rational(v).denominator != 1 for v in fitted)
    return (bindings, bool(fitted), fractional, candidate_text(candidate))


def required_features(action, closed: frozenset = frozenset()) -> list[Term]:
    """The features that ``action_requires`` names (each was present before every used occurrence); ``closed``:
    the closed-world ``(name, arity)`` pairs of the BK, whose atoms pass ``F = 0`` while absent, so that test
    alone does not say they were there."""
    out: dict[str, Term] = {}

    def walk(t: Term) -> None:
        if nm.number_of(t) is not None or param_index(t):
            return
        if isinstance(t, Struct) and t.name in ("+", "-", "*", "/") and len(t.args) in (1, 2):
            for a in t.args:
                walk(a)
        elif isinstance(t, (Atom, Struct)) and not isinstance(t, Num):
            out.setdefault(feature_text(t), t)

    for test in getattr(action, "requires", ()):
        if not (isinstance(test, Struct) and len(test.args) in (1, 2)):
            continue
        lhs = test.args[0]
        if len(test.args) == 1:  # present(F), R(F)
            walk(lhs)
        elif test.name in ("=", "\\=") and not (isinstance(lhs, Struct) and lhs.name in ("+", "-", "*", "/")):
            if not (test.name == "=" and nm.number_of(test.args[1]) == 0 and is_closed(lhs, closed)):
                walk(lhs)  # F = V: V is a value, not a feature
        elif test.name in nm.TEST_OPS:
            walk(lhs)
            walk(test.args[1])
    return list(out.values())


def test_parts(test: Term) -> tuple[str, Term, Term] | None:
    if isinstance(test, Struct) and len(test.args) == 2:
        return test.name, test.args[0], plain_value(test.args[1])
    return None
