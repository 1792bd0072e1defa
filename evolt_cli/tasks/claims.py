"""The claims of a learned theory, checked on one occurrence (``evolt test``).

A theory says, for every action, what happens whenever it is taken.  Each of
those sentences is a *claim* that one paired occurrence (pre-state, action,
post-state) confirms or refutes:

``changes``
    every feature of ``action_changes`` has its value changed (present in
    both states, different values under the tolerance);
``adds`` / ``deletes``
    every feature of ``action_adds`` appears (absent before, present after),
    every one of ``action_deletes`` disappears.  Only a theory learned with
    ``--refine intersect`` claims this of every occurrence; under ``changed``
    the lists mean "at least once" and claim nothing per occurrence;
``preserves``
    every feature of ``action_preserves`` that is present in the pre-state
    keeps its value (disappearing is a change too);
``relation``
    for every feature of ``relation_is`` that changed, every candidate is
    proved again with its theory constants bound (docs/background-knowledge.md#theory-constants) -- or, since
    the file holds constants rounded to the tolerance, proved with them free
    and solved within the tolerance of the written values
    (:meth:`Checker._rounded`);
``when``
    for every ``action_when(A, F, Tests)``, ``F`` has an effect (changed,
    appeared or disappeared) exactly when all of ``Tests`` hold;
``requires``
    every test of ``action_requires`` holds.  A test of the safe numeric
    region (a linear comparison on numbers, docs/conditions.md#the-safe-numeric-region) that
    fails is not a refutation: the pre-state is *outside the region*, where
    the model is conservative (it does not let a planner take the action),
    not wrong.  :meth:`Checker.examine` reports those tests apart.

Nothing here re-implements the learner: effects come from
:func:`~evolt_cli.pipeline.effects.effects`, transitions from
:func:`~evolt_cli.pipeline.transitions.transitions`, and a candidate is
re-proved by :func:`~evolt_cli.pipeline.hypotheses.proved` -- any clause
that has all of its constants' names, with them bound -- exactly
the check ``learn`` applies to an
action's second and later occurrences, so a theory always holds on the log it
was learned from.  Verdicts that repeat are remembered as the learner
remembers them (:class:`~evolt_cli.pipeline.memo.Verdicts`: by the identity
of the values proved on, and of the pre-state values the relation reads);
``Checker(memo=False)`` proves every candidate afresh, and the tests compare
the two.

Tests (docs/conditions.md#tests) are evaluated on the pre-state and the parameters only:
``F = V``, ``F \\= V`` (true when ``F`` is absent), ``F >= V``, ``F =< V``
(numbers, exact comparison), ``present(F)``, ``absent(F)``, ``R(F)`` and
``\\+ R(F)``, where ``F`` is a feature id or ``param(I)`` and ``R`` a
*condition relation*: an arity-1 BK predicate whose clause heads are typed,
proved with the feature's pre-value in a context whose post-state is empty,
so ``post/2`` fails inside it.

A theory learned with lifted feature ids (docs/logs.md#features-named-by-an-actions-parameters-lifted-ids, the default) names the
features of an occurrence through its parameters (``obj_pos(param(1))``), so
:meth:`Checker.check` lifts the occurrence's maps with the learner's own
:func:`~evolt_cli.pipeline.lifting.lift` before checking any claim; the
background knowledge, as when learning, reads the plain maps.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

from ..knowledge.bk import BackgroundKnowledge, Relation
from ..knowledge.engine import Context, Engine
from ..sld.tolerance import Tolerance
from ..knowledge.types import Value
from ..pipeline.effects import Effects, effects
from ..sld.constants import grounded
from ..pipeline.hypotheses import Hypothesis, Prover, constants_match, proved
from ..pipeline.conditions import condition_relations as find_condition_relations
from ..pipeline.lifting import is_param, lift
from ..pipeline.memo import Verdicts
from ..pipeline import region
from ..pipeline.transitions import transitions
from ..pipeline.truth import FALSE, closed_world, is_closed
from .predict import Predictor, fitting, predicted
from ..syntax.terms import Atom, Num, Struct, Term, Var
from ..theory import ActionTheory, Candidate

CLAIMS = ("changes", "adds", "deletes", "preserves", "relation", "when", "requires")
"""The claim kinds, in the order reports list them."""

_COMPARISONS = ("=", "\\=", ">=", "=<", "<")


@dataclass(frozen=True, slots=True)
class Refutation:
    """One claim an occurrence refutes."""

    claim: str  # one of CLAIMS
    reason: str
    feature: Term | None = None
    candidate: Candidate | None = None
    hypothesis: Hypothesis | None = None  # the candidate mapped onto the BK
    tests: tuple[Term, ...] = ()  # the tests of a `when` or `requires` claim
    before: Value | None = None
    after: Value | None = None
    predicted: Term | None = None  # relation: the after-value the candidate predicts (None: none)
    fit: tuple | None = None  # relation: constants of the same names that would fit here (None: none)
    values: tuple = ()  # outside the region: (feature, pre-value or None) of each feature its failing tests read


@dataclass(frozen=True, slots=True)
class Examined:
    """What one occurrence tells about an action's claims (:meth:`Checker.examine`).

    ``refutations``: the claims it refutes (empty: consistent); ``narrowed``:
    candidates refuted where another candidate of their feature holds (the
    relation claim holds); ``unexplained``: features that had an effect
    although the theory says nothing about them; ``checked`` and ``present``:
    of the ``pending`` claim keys asked about, those this occurrence checked
    and those whose feature it holds (before or after); ``outside``: the
    tests of the numeric region that fail here (the pre-state is outside the
    region: not a refutation).
    """

    refutations: list[Refutation]
    narrowed: list[Refutation]
    unexplained: tuple[Term, ...]
    checked: frozenset = frozenset()
    present: frozenset = frozenset()
    outside: tuple[Term, ...] = ()


@dataclass(frozen=True, slots=True)
class ActionClaims:
    """An action's theory with every candidate mapped to its BK relation."""

    theory: ActionTheory
    relations: tuple[tuple[Term, tuple[tuple[Candidate, Hypothesis], ...]], ...]
    when: tuple[tuple[Term, tuple[Term, ...]], ...] = ()
    requires: tuple[Term, ...] = ()
    adds: tuple[Term, ...] = ()  # claimed for every occurrence: empty under --refine changed
    deletes: tuple[Term, ...] = ()


def as_test(test: Any) -> Term:
    """A test as a term: theories may hold terms, or records with a ``term``."""
    return test if isinstance(test, (Atom, Num, Struct, Var)) else test.term


def condition_relations(bk: BackgroundKnowledge) -> Mapping[str, Relation]:
    """The condition relations of ``bk`` by name, by the one rule of
    :func:`evolt_cli.pipeline.conditions.condition_relations` (arity 1, every
    head typed; a type that is not known is a located error)."""
    return {name: rel for (name, _), rel in find_condition_relations(bk).items()}


def mentioned(claims: ActionClaims) -> frozenset[Term]:
    """The features an action's theory says something about (changes, when, preserves, adds, deletes, relations).

    An effect on any other feature is *unexplained* (docs/ci.md#testing-a-theory).
    ``adds`` and ``deletes`` are the theory's lists, also under ``--refine
    changed`` where they claim nothing per occurrence.
    """
    theory = claims.theory
    return frozenset((*theory.changes, *theory.preserves, *theory.adds, *theory.deletes,
                      *(f for f, _ in claims.when), *(f for f, _ in claims.relations)))


def coverable(claims: ActionClaims) -> tuple[tuple[str, Term], ...]:
    """The claim keys an occurrence may leave unchecked: ``preserves``, ``relation`` and ``when`` per feature.

    The other claims are checked by every tested occurrence (a feature that
    is absent refutes ``changes``, ``adds``; a test on an absent feature is
    false).
    """
    theory = claims.theory
    keys = [("preserves", f) for f in theory.preserves]
    keys += [("relation", f) for f, _ in claims.relations]
    keys += [("when", f) for f, _ in claims.when]
    return tuple(dict.fromkeys(keys))


def is_test(test: Term) -> bool:
    """Is ``test`` one of the forms of docs/conditions.md#tests (``\\+`` only before a relation test)?"""
    if isinstance(test, Struct) and test.name == "\\+" and len(test.args) == 1:
        inner = test.args[0]
        return isinstance(inner, Struct) and len(inner.args) == 1 and inner.name not in ("present", "absent")
    if not isinstance(test, Struct):
        return False
    if test.name == "<" and len(test.args) == 2:  # F < G: two features
        return not region.is_rational(test.args[1]) and not _is_arithmetic(test.args[0])
    return (test.name in _COMPARISONS and len(test.args) == 2) or len(test.args) == 1


def condition_of(test: Term) -> str | None:
    """The condition relation a test calls (``R`` of ``R(F)`` / ``\\+ R(F)``), if any."""
    if isinstance(test, Struct) and test.name == "\\+" and len(test.args) == 1:
        test = test.args[0]
    if not isinstance(test, Struct) or len(test.args) != 1 or test.name in ("present", "absent"):
        return None
    return test.name


class Checker:
    """Checks occurrences against claims; one engine for the whole run."""

    def __init__(
        self, bk: BackgroundKnowledge, tol: Tolerance, max_steps: int, lift: bool = True, memo: bool = True,
    ) -> None:
        self.tol = tol
        self.lift = lift  # the theory was learned with lifted feature ids (docs/logs.md#features-named-by-an-actions-parameters-lifted-ids)
        self.engine = Engine(bk, tol, max_steps)
        self.prover = Prover(self.engine, bk.types, bk.candidates, tol, bk.predicates, memo=memo, lift=lift)
        # the learner's memory of verdicts (memo=False: the plain path, which the tests compare with)
        self.verdicts = Verdicts() if memo else None
        self.conditions = condition_relations(bk)
        self.closed = closed_world(bk.predicates)  # an unlisted atom of these names is false (docs/conditions.md#closed-world-predicates)
        self.predictor = Predictor(self.engine)  # what a refuted candidate predicted
        self._mentioned: dict[int, tuple[ActionClaims, frozenset[Term]]] = {}  # id(claims) -> (claims, features said)

    # -- tests (docs/conditions.md#tests) ---------------------------------------------------------
    def subject(self, term: Term, pre: Mapping[Term, Value], params: tuple[Value, ...]) -> Value | None:
        if is_param(term):
            i = term.args[0].value  # type: ignore[union-attr]
            return params[i - 1] if 1 <= i <= len(params) else None
        found = pre.get(term)
        if found is None and is_closed(term, self.closed):
            return FALSE
        return found

    def holds(
        self, test: Term, pre: Mapping[Term, Value], params: tuple[Value, ...], plain: Mapping[Term, Value] | None = None
    ) -> bool:
        """Is the test true in this pre-state with these parameters?

        ``plain``: the pre-state by real feature ids, for the BK's ``pre/2``
        when ``pre`` is lifted (default: ``pre``).
        """
        if isinstance(test, Struct) and test.name == "\\+" and len(test.args) == 1:
            return not self.holds(test.args[0], pre, params, plain)
        if not isinstance(test, Struct):
            raise ValueError(f"not a test: {test!r}")
        if region.is_region_test(test) and _is_arithmetic(test.args[0]):  # type: ignore[union-attr]
            return region.holds(test, lambda f: _exact(pre.get(f)))  # the numeric region, exactly
        if test.name in _COMPARISONS and len(test.args) == 2:
            value = self.subject(test.args[0], pre, params)
            wanted = test.args[1]
            if test.name in ("=", "\\=") and is_param(wanted):  # F = param(I), F \= param(I)
                other = self.subject(wanted, pre, params)
                same = value is not None and other is not None and (
                    value.term == other.term or self.tol.terms_eq(value.term, other.term)
                )
                return same if test.name == "=" else not same
            if test.name in ("=", "\\=") and isinstance(wanted, Struct) and region.is_rational(wanted):
                a = _exact(value)
                same = a is not None and a == region.rational_value(wanted)
                return same if test.name == "=" else not same
            if test.name in (">=", "=<", "<") and not region.is_rational(wanted):  # F >= G, F < G
                a, b = _exact(value), _exact(self.subject(wanted, pre, params))
                if a is None or b is None:
                    return False
                return a >= b if test.name == ">=" else a < b if test.name == "<" else a <= b
            if test.name in ("=", "\\="):
                same = value is not None and (value.term == wanted or self.tol.terms_eq(value.term, wanted))
                return same if test.name == "=" else not same
            if value is None or not isinstance(value.term, Num) or not region.is_rational(wanted):
                return False
            a, b = _exact(value), region.rational_value(wanted)
            if a is None:
                return False
            return a >= b if test.name == ">=" else a <= b if test.name == "=<" else a < b
        if len(test.args) == 1 and test.name in ("present", "absent"):
            present = self.subject(test.args[0], pre, params) is not None
            return present if test.name == "present" else not present
        if len(test.args) == 1:
            value = self.subject(test.args[0], pre, params)
            relation = self.conditions.get(test.name)
            if value is None or relation is None:
                return False
            return self.engine.prove(relation, (value,), Context(pre if plain is None else plain, {}, params)).proved
        raise ValueError(f"not a test: {test!r}")

    # -- one occurrence ------------------------------------------------------------
    def check(
        self,
        claims: ActionClaims,
        pre: Mapping[Term, Value],
        post: Mapping[Term, Value],
        params: tuple[Value, ...],
    ) -> list[Refutation]:
        """Every claim of ``claims`` this occurrence refutes (empty: consistent).

        ``pre`` and ``post`` are the plain feature maps; with :attr:`lift` the
        claims are checked on their lifted forms.
        """
        return self.examine(claims, pre, post, params).refutations

    def examine(
        self,
        claims: ActionClaims,
        pre: Mapping[Term, Value],
        post: Mapping[Term, Value],
        params: tuple[Value, ...],
        pending: frozenset | set = frozenset(),
    ) -> Examined:
        """Refutations, narrowed candidates and unexplained effects of one occurrence.

        ``pending``: claim keys (:func:`coverable`) not yet checked by an
        earlier occurrence; the result says which of them this one checks.
        """
        plain_pre, plain_post = pre, post
        if self.lift:
            pre, post = lift(pre, params), lift(post, params)
        eff = effects(pre, post, self.tol)
        theory = claims.theory
        out: list[Refutation] = []

        def refute(claim: str, reason: str, feature: Term | None = None, **more) -> None:
            if feature is not None:
                more.setdefault("before", pre.get(feature))
                more.setdefault("after", post.get(feature))
            out.append(Refutation(claim, reason, feature, **more))

        for f in theory.changes:
            if f not in eff.changed:
                refute("changes", _no_change(f, pre, post, eff), f)
        for f in claims.adds:
            if f not in eff.appeared:
                refute("adds", "was present before" if f in pre else "did not appear", f)
        for f in claims.deletes:
            if f not in eff.disappeared:
                refute("deletes", "was absent before" if f not in pre else "did not disappear", f)
        for f in theory.preserves:
            if f in pre and f not in eff.unchanged:
                refute("preserves", "disappeared" if f not in post else "changed", f)
        refuted, narrowed = self._relations(claims, eff, pre, post, params, Context(plain_pre, plain_post, params))
        out.extend(refuted)
        for f, tests in claims.when:
            had_effect = f in eff.changed or f in eff.appeared or f in eff.disappeared
            condition = all(self.holds(t, pre, params, plain_pre) for t in tests)
            if had_effect != condition:
                why = "had an effect although its condition is false" if had_effect else (
                    "had no effect although its condition holds"
                )
                refute("when", why, f, tests=tests)
        outside = []
        for t in claims.requires:
            if not self.holds(t, pre, params, plain_pre):
                if _in_region(t, pre):  # a test of the safe numeric region: counted apart
                    outside.append(t)
                else:
                    refute("requires", "does not hold in the pre-state", tests=(t,))
        said = self._said(claims)
        unexplained = tuple(f for f in (*eff.changed, *eff.appeared, *eff.disappeared) if f not in said)
        checked, present = set(), set()
        for key in pending:
            kind, f = key
            if f in pre or f in post:
                present.add(key)
            if (kind == "preserves" and f in pre) or (kind == "relation" and f in eff.changed) or (
                kind == "when" and (f in pre or f in post or any(r.claim == "when" and r.feature == f for r in out))
            ):
                checked.add(key)
        return Examined(out, narrowed, unexplained, frozenset(checked), frozenset(present), tuple(outside))

    def _said(self, claims: ActionClaims) -> frozenset[Term]:
        """The features the theory says something about for this action (found once per action)."""
        found = self._mentioned.get(id(claims))
        if found is None or found[0] is not claims:
            found = self._mentioned[id(claims)] = (claims, mentioned(claims))
        return found[1]

    def _relations(self, claims, eff: Effects, pre, post, params, ctx: Context) -> tuple[list[Refutation], list[Refutation]]:
        """Refutations (no candidate of a changed feature holds) and narrowings (some do, these do not)."""
        wanted = [(f, cands) for f, cands in claims.relations if f in eff.changed]
        if not wanted:
            return [], []
        changed = Effects(frozenset(f for f, _ in wanted), frozenset(), frozenset(), frozenset())
        trans = transitions(changed, pre, post, params)
        by_slot = {(t.feature, t.param): t for t in trans}
        refuted, narrowed = [], []
        for f, cands in wanted:
            failed = []
            for candidate, h in cands:
                t = by_slot.get((f, h.param))
                if self._holds(h, by_slot, ctx) or self._rounded(h, t, ctx):
                    continue
                reason = "not proved"
                if t is None:
                    reason = f"the occurrence has no parameter P{h.param}"
                elif not self.prover.fits(h.relation, t.args):
                    reason = "the values' types do not fit the relation: " + ", ".join(v.type for v in t.args)
                failed.append((candidate, h, t, reason))
            held = len(failed) < len(cands)
            for candidate, h, t, reason in failed:
                more: dict = {}
                if t is not None and reason == "not proved":
                    more = dict(predicted=predicted(self.prover, h, t, ctx, self.predictor), fit=fitting(self.prover, h, t, ctx))
                if held:
                    reason = "refuted where another candidate holds"
                (narrowed if held else refuted).append(
                    Refutation("relation", reason, f, candidate, h, before=pre.get(f), after=post.get(f), **more)
                )
        return refuted, narrowed

    def _holds(self, h: Hypothesis, by_slot, ctx: Context) -> bool:
        """The learner's rule: some clause with all the candidate's names proves it with them bound."""
        if self.verdicts is None:
            return proved(h, by_slot, ctx, self.prover)
        return self.verdicts.proved(h, by_slot, ctx, self.prover)

    def _rounded(self, h: Hypothesis, t, ctx: Context) -> bool:
        """Proved freely, with constants that the written (rounded) ones stand for?

        A theory file prints a constant as the shortest decimal within the
        tolerance of the solved value (``8/3`` as ``2.66666667``).  Bound
        back into the equation, the rounding error is multiplied by the
        constant's coefficient (``Y =:= C * 3``) and can exceed the tolerance
        although the data agree with the constant the file means; so a candidate the bound proof refutes is also proved
        with its constants free, and holds when some solution's constants
        equal the written ones within the tolerance (either way round).
        """
        if not h.constants or t is None or not self.prover.fits(h.relation, t.args):
            return False
        written = grounded(h.constants, ctx.params)  # lifted bindings name this occurrence's features
        return any(
            constants_match(solved, written, self.tol) or constants_match(written, solved, self.tol)
            for _, solved in self.prover.solutions(h.relation, t, ctx)
        )


REGION_REASON = "outside the numeric region (the pre-state is not within the observed ones' hull)"
"""Why a pre-state is outside the safe numeric region (docs/conditions.md#the-safe-numeric-region): not a refutation."""


def _exact(value: Value | None):
    """A numeric value (not ``bool``) as the exact decimal it was logged as, or None."""
    if value is None or value.type == "bool" or not isinstance(value.term, Num):
        return None
    return region.exact(value.term.value)


def _is_arithmetic(term: Term) -> bool:
    return isinstance(term, Struct) and term.name in ("+", "-", "*") and len(term.args) in (1, 2)


def _in_region(test: Term, pre: Mapping[Term, Value]) -> bool:
    """Is ``test`` one of the numeric region's (a linear comparison on numbers, not a discrete ``F = V``)?"""
    if not region.is_region_test(test):
        return False
    assert isinstance(test, Struct)
    lhs = test.args[0]
    if test.name == "=" and region.linear_form(lhs) == {(lhs,): 1}:
        value = pre.get(lhs)
        return value is not None and value.type != "bool" and isinstance(value.term, Num)
    return True


def region_values(tests: tuple[Term, ...], pre: Mapping[Term, Value]) -> tuple[tuple[Term, Value | None], ...]:
    """Each feature the region's ``tests`` read, in order of first mention, with its pre-value (None: absent)."""
    seen: dict[Term, Value | None] = {}
    for test in tests:
        form = region.linear_form(test.args[0]) if isinstance(test, Struct) and test.args else None
        for monomial in form or ():
            for f in monomial:
                if f not in seen:
                    seen[f] = pre.get(f)
    return tuple(seen.items())


def _no_change(f: Term, pre, post, eff: Effects) -> str:
    if f not in pre and f not in post:
        return "is absent"
    if f in eff.appeared:
        return "appeared (absent before)"
    if f in eff.disappeared:
        return "disappeared"
    return "kept its value"
