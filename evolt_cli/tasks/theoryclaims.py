"""A theory's claims mapped onto the background knowledge, for ``evolt test``.

Every candidate of ``relation_is`` names a BK relation and, for arity 3, the
action parameter in its second head argument (``P1:dist``): it becomes a
:class:`~evolt_cli.pipeline.hypotheses.Hypothesis` (feature, relation,
position, constants) -- what the learner would have pooled.  Every test of
``action_when`` / ``action_requires`` must be one of the forms of
docs/conditions.md#tests, and a condition relation it calls must exist.  A
relation the BK does not define, a missing parameter or a malformed test is
bad input, located in the theory file (exit 2).
"""

from __future__ import annotations

import re

from ..errors import DataError, Pos
from ..knowledge.bk import BackgroundKnowledge
from ..pipeline.hypotheses import Hypothesis
from ..syntax.printer import term_to_text
from ..syntax.terms import Struct, Term, Var
from ..theory import ActionTheory, Candidate, Theory, candidate_text
from .claims import ActionClaims, Checker, as_test, condition_of, is_test

_PARAM_VAR = re.compile(r"P([1-9][0-9]*)\Z")


def _where(term: Term | None, theory_file: str) -> Pos:
    pos = getattr(term, "pos", None)
    return pos if pos is not None else Pos(theory_file, 0, 0)


def _bk_hint(theory: Theory, bk: BackgroundKnowledge) -> str:
    learned = " ".join(theory.bk) or "unknown"
    return f"pass the background knowledge the theory was learned with (its header says: {learned}); loaded: {' '.join(bk.files) or 'none'}"


def _param_of(candidate: Candidate, action: ActionTheory, theory_file: str) -> int:
    head = candidate.head
    assert isinstance(head, Struct)
    if len(head.args) != 3:
        return 0
    slot = head.args[1]
    if isinstance(slot, Struct) and slot.name == ":" and len(slot.args) == 2 and isinstance(slot.args[0], Var):
        m = _PARAM_VAR.match(slot.args[0].name)
        if m and 1 <= int(m[1]) <= len(action.params):
            return int(m[1])
    raise DataError(
        f"candidate {candidate_text(candidate)} of {action.name} has no parameter P1..P{len(action.params)} "
        "in its second argument",
        _where(slot, theory_file),
        "an arity-3 candidate names the action parameter it uses as Pi:type",
    )


def _hypothesis(feature: Term, candidate: Candidate, action: ActionTheory, theory: Theory, bk, theory_file: str):
    head = candidate.head
    assert isinstance(head, Struct)
    key = (head.name, len(head.args))
    if key not in bk.candidates:
        what = (
            "is defined by the background knowledge but is not a candidate relation (a head argument is untyped)"
            if key in bk.predicates
            else "is not defined by the background knowledge"
        )
        raise DataError(f"relation {key[0]}/{key[1]} of action {action.name} {what}", _where(head, theory_file), _bk_hint(theory, bk))
    return Hypothesis(feature, key, _param_of(candidate, action, theory_file), tuple(sorted(candidate.constants)))


def _check_test(test: Term, action: ActionTheory, checker: Checker, theory_file: str) -> None:
    if not is_test(test):
        raise DataError(
            f"{term_to_text(test)} in the tests of action {action.name} is not a test",
            _where(test, theory_file),
            "a test is F = V, F \\= V, F >= V, F =< V, present(F), absent(F), R(F) or \\+ R(F); F may be param(I)",
        )
    name = condition_of(test)
    if name is not None and name not in checker.conditions:
        raise DataError(
            f"condition {name}/1 in the tests of action {action.name} is not a condition relation of the "
            "background knowledge",
            _where(test, theory_file),
            "a condition relation has arity 1 and a typed head, like clear_ahead(P:pos) :- ...",
        )


def action_claims(theory: Theory, bk: BackgroundKnowledge, checker: Checker, theory_file: str) -> dict[str, ActionClaims]:
    """Every action's claims, candidates mapped to (relation, parameter); raises on a missing relation."""
    out = {}
    for action in theory.actions:
        relations = tuple(
            (f, tuple((c, _hypothesis(f, c, action, theory, bk, theory_file)) for c in cands))
            for f, cands in action.relations
        )
        when = tuple((f, tuple(as_test(t) for t in tests)) for f, tests in getattr(action, "when", ()))
        requires = tuple(as_test(t) for t in getattr(action, "requires", ()))
        for test in requires + tuple(t for _, tests in when for t in tests):
            _check_test(test, action, checker, theory_file)
        every = theory.refine == "intersect"  # under `changed`, adds/deletes mean "at least once"
        adds, deletes = (action.adds, action.deletes) if every else ((), ())
        out[action.name] = ActionClaims(action, relations, when, requires, adds, deletes)
    return out
