"""Step 3 of learning (docs/refinement.md#the-steps-of-learning): which background relations explain a transition.

Every triplet is tried against every arity-3 candidate relation, every pair
against every arity-2 one.  Type matching comes first because it is cheap and
prunes most of the space: a relation over positions is never proved on an
angle.  Only then is the relation's body proved by the engine.  Every clause and
every solution counts, so one relation may contribute several hypotheses that
differ in their solved theory constants.

A hypothesis is what it prints: the tuple ``(feature, relation, parameter
position, constants)`` -- constants and bindings by name, nothing about the
clause that first proved it.  A later occurrence confirms it when *any* clause
of the relation that has a variable of each of its names is proved with those
names bound to its values (:func:`proved`; :meth:`Prover.owners` picks those
clauses).  A clause that lacks one of the names cannot confirm it (``Y > X``
beside ``Y =:= X + C`` says nothing about ``C``).  So a relation written as one
clause per case -- ``stepped(X, Y) :- pre(dir, up), Y =:= X + C`` and
``... pre(dir, down), Y =:= X - C`` -- keeps ``C = 1`` across the cases, as the
SWI-Prolog reference does.  ``learn``, ``explain`` and ``evolt test`` all
confirm through :func:`proved`: this is the one place the rule lives.

A *binding* (docs/background-knowledge.md#bindings-which-feature-a-relation-read) is kept the same way: a relation such as
``plus_feature(X:num, Y:num) :- pre(F, V:num), Y =:= X + V`` is proved
once per feature ``F`` can be, and each feature it was proved with is its own
hypothesis.  The engine reports the plain id it enumerated (``weight(c1)``);
with ``--lift`` it is lifted by the rule of 13.1
(:func:`~evolt_cli.pipeline.lifting.lifted_bindings`, ``weight(param(2))``),
and a later occurrence proves the clause with it grounded in *its* parameters
(:func:`~evolt_cli.sld.constants.grounded`).  A binding to the very
feature being explained is dropped: ``X`` is already its value, so such a
candidate only restates a relation on ``X`` (``Y = X + X``).

Proofs of relations that never read ``pre/2``, ``post/2`` or ``param/2``
-- whose :func:`read_set` is empty: no such goal, and none that could be
built at run time -- depend on their arguments alone and are remembered
(:class:`Prover`).  The
memo key holds the *kind* of every number (integer or float) next to its
value: ``4`` and ``4.0`` are equal numbers, but ``4.0 // 2`` is a type error
and ``4 // 2`` is not, so they are different proofs.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

from ..knowledge.bk import Relation
from ..sld.constants import Constants, constants_match, grounded
from ..knowledge.engine import Context, Engine
from ..syntax.terms import Atom, Num, Struct, Term, Var, is_ground, variable_names
from ..sld.tolerance import Tolerance
from ..knowledge.types import TypeSystem
from .lifting import lifted_bindings
from .transitions import Transition

__all__ = ["Constants", "Hypothesis", "Prover", "constants_match", "hypotheses", "proved", "same_hypothesis"]

Solutions = tuple[tuple[int, Constants], ...]  # (clause index, constants) per proof


@dataclass(frozen=True, slots=True)
class Hypothesis:
    feature: Term
    relation: tuple[str, int]
    param: int  # 0: the parameter-free pair; i: action parameter i
    constants: Constants = ()
    _hash: int = field(default=0, init=False, repr=False, compare=False)

    def __hash__(self) -> int:
        # The pool counts a hypothesis's hits in a dict at every occurrence:
        # its hash is worked out once.  Never pickled (__reduce__): a hash of
        # text differs from process to process.
        h = self._hash
        if not h:
            h = hash((self.feature, self.relation, self.param, self.constants)) or 1
            object.__setattr__(self, "_hash", h)
        return h

    def __reduce__(self):
        return (Hypothesis, (self.feature, self.relation, self.param, self.constants))


def same_hypothesis(a: Hypothesis, b: Hypothesis, tol: Tolerance) -> bool:
    """Same feature, relation and position; constants (same names) within the tolerance."""
    return (
        a.feature == b.feature
        and a.relation == b.relation
        and a.param == b.param
        and constants_match(a.constants, b.constants, tol)
    )


MEMO_LIMIT = 100_000
"""Proofs remembered per run (then forgotten at once, so memory stays bounded)."""

RECORD_LIMIT = 250_000
"""Proofs a ``--jobs`` worker records at most (the parent proves the rest itself)."""

_CONTEXT = {("pre", 2), ("post", 2), ("param", 2)}


_CONTROL = {(",", 2): (0, 1), (";", 2): (0, 1), ("->", 2): (0, 1), ("*->", 2): (0, 1), ("\\+", 1): (0,),
            ("not", 1): (0,), ("once", 1): (0,), ("ignore", 1): (0,), ("forall", 2): (0, 1),
            ("findall", 3): (1,), ("findall", 4): (1,), ("bagof", 3): (1,), ("setof", 3): (1,),
            ("aggregate_all", 3): (1,), ("^", 2): (1,)}
"""Control constructs and which of their arguments are goals."""

_NAMES_CONTEXT = {"pre", "post", "param", "call"}

Reads = tuple[tuple[str, Term], ...]


def read_set(key: tuple[str, int], predicates: Mapping[tuple[str, int], tuple]) -> Reads | None:
    """What of the context a relation's proofs can read, when that is fixed by its text.

    ``()`` for a relation that reads nothing; ``(("pre", r_orient), ("param", Num(1)))``
    when every ``pre/2``/``post/2`` goal reachable from it names a ground
    feature id (no ``param(I)`` inside) and every ``param/2`` a literal
    position.  Then a proof depends on its arguments, its constants and the
    values of just those entries, and the fold may remember it by them.
    ``None`` -- the proof may read anything -- when a goal enumerates
    features, names one at run time, is a variable, or the names ``pre``,
    ``post``, ``param`` or ``call`` appear in any other way (a goal could be
    built from them).
    """
    reads: set[tuple[str, Term]] = set()
    seen, todo = {key}, [key]
    while todo:
        for clause in predicates.get(todo.pop(), ()):
            goals: list[Any] = [clause.body]
            terms: list[Any] = []
            while goals or terms:
                at_goal = bool(goals)
                t = goals.pop() if goals else terms.pop()
                if isinstance(t, Var):
                    if at_goal:
                        return None  # a variable goal: any goal at run time
                    continue
                if isinstance(t, Atom):
                    if t.name in _NAMES_CONTEXT:
                        return None
                    name = (t.name, 0)
                elif isinstance(t, Struct):
                    name = (t.name, len(t.args))
                    if name in _CONTEXT:
                        first = t.args[0]
                        if not is_ground(first) or _mentions(first, _NAMES_CONTEXT):
                            return None
                        if t.name == "param" and not (isinstance(first, Num) and type(first.value) is int):
                            return None
                        reads.add((t.name, first))
                        terms.append(t.args[1])
                        continue
                    if t.name in _NAMES_CONTEXT:
                        return None
                    control = _CONTROL.get(name, ()) if at_goal else ()
                    for i, arg in enumerate(t.args):
                        (goals if i in control else terms).append(arg)
                else:
                    continue
                if at_goal and name in predicates and name not in seen:
                    seen.add(name)
                    todo.append(name)
    return tuple(sorted(reads, key=repr))


def _mentions(term: Any, names: set[str]) -> bool:
    stack = [term]
    while stack:
        t = stack.pop()
        if isinstance(t, Atom) and t.name in names:
            return True
        if isinstance(t, Struct):
            if t.name in names:
                return True
            stack.extend(t.args)
    return False


def read_values(reads: Reads, ctx: Context) -> tuple:
    """The values the entries of a :func:`read_set` have in ``ctx`` (None: absent)."""
    out = []
    for which, what in reads:
        if which == "param":
            i = what.value  # type: ignore[union-attr]
            out.append(ctx.params[i - 1] if 1 <= i <= len(ctx.params) else None)
        else:
            out.append((ctx.pre if which == "pre" else ctx.post).get(what))
    return tuple(out)


def kinds(term: Any) -> Any:
    """The number kinds inside a term (``int``/``float``), for keys that must tell 4 from 4.0."""
    if isinstance(term, Num):
        return type(term.value) is float
    if isinstance(term, Struct):
        return tuple(kinds(a) for a in term.args)
    return None


def exact_constants(constants: Constants) -> tuple:
    """Constants as a key: value and kind, no tolerance (2 and 2.0 are two keys)."""
    return tuple((n, type(v) is float, v) for n, v in constants)


@dataclass
class Prover:
    """The engine plus what it needs to try relations on transitions quickly.

    ``table`` (optional) holds proofs already made elsewhere -- by ``--jobs``
    workers -- keyed by :meth:`table_key`; ``record`` (optional) collects the
    proofs this prover makes, in the same form.  Neither changes a result:
    a proof is a function of its key.
    """

    engine: Engine
    types: TypeSystem
    relations: Mapping[tuple[str, int], Relation]
    tol: Tolerance
    predicates: Mapping[tuple[str, int], tuple] = field(default_factory=dict)
    memo: bool = True
    failed: Any = None  # called as failed(key, trans, ctx, constants, bound, outcome) at every failed proof, memo hits too
    table: dict | None = None
    record: dict | None = None
    occurrence: Any = None  # the key of the occurrence being proved (for table/record)
    lift: bool = True  # --lift: bindings to liftable features are lifted (docs/background-knowledge.md#bindings-which-feature-a-relation-read)
    _fits: dict = field(default_factory=dict)
    _memo: dict[tuple, Solutions] = field(default_factory=dict)
    _owners: dict[tuple[tuple[str, int], tuple[str, ...]], tuple[Relation, tuple[int, ...]]] = field(default_factory=dict)
    context_free: frozenset[tuple[str, int]] = frozenset()
    read_sets: dict[tuple[str, int], Reads | None] = field(default_factory=dict)  # per relation: read_set
    _failures: dict[tuple, Any] = field(default_factory=dict)  # memo keys of failed proofs (with ``failed`` only)

    def __post_init__(self) -> None:
        self.read_sets = {k: read_set(k, self.predicates) for k in self.relations}
        self.context_free = frozenset(k for k, reads in self.read_sets.items() if reads == ())

    def owners(self, key: tuple[str, int], names: tuple[str, ...] = ()) -> tuple[Relation, tuple[int, ...]]:
        """The clauses of the relation that may confirm a hypothesis with constants ``names``
        (docs/background-knowledge.md#theory-constants).

        Those with a variable of each name, as a relation of their own, and
        their indices in the whole relation.  No names: the relation itself
        (every clause), which is also the free proof.
        """
        found = self._owners.get((key, names))
        if found is None:
            relation = self.relations[key]
            if not names:
                found = (relation, tuple(range(len(relation.clauses))))
            else:
                wanted = set(names)
                picked = tuple(i for i, c in enumerate(relation.clauses) if wanted <= variable_names(c.head, c.body))
                found = (
                    Relation(relation.name, relation.arity, tuple(relation.clauses[i] for i in picked),
                             tuple(relation.head_types[i] for i in picked)),
                    picked,
                )
            self._owners[(key, names)] = found  # kept alive: the engine caches compiled clauses by id
        return found

    def fits(self, key: tuple[str, int], args, names: tuple[str, ...] = ()) -> bool:
        """Does some clause of the relation (that has all of ``names``) accept values of these types?"""
        types = tuple([v.type for v in args])
        memo = (key, types, names)
        found = self._fits.get(memo)
        if found is None:
            heads = self.owners(key, names)[0].head_types
            found = any(self.engine.head_fits(head, types) for head in heads)
            self._fits[memo] = found
        return found

    def table_key(self, key, trans: Transition, constants: Constants, bound: bool) -> tuple:
        return (self.occurrence, key, bound, trans.feature, trans.param, exact_constants(constants))

    def solutions(
        self, key, trans: Transition, ctx: Context, constants: Constants = (), bound: bool = False,
        remember: bool = True,
    ) -> Solutions:
        """``(clause, constants)`` of every proof of the relation's clauses that have all the constants' names.

        ``constants`` are bound before the body runs; ``bound``
        says the proof checks a hypothesis (False: a free proof, ``constants``
        then empty), which only tells failures apart.  Remembered for
        relations that never read the context, by value *and* number kind
        (unless ``remember`` is False: a proof is the same either way).
        """
        shared = None
        if self.table is not None or self.record is not None:
            shared = self.table_key(key, trans, constants, bound)
            if self.table is not None:
                found = self.table.get(shared)
                if found is not None:
                    return found
        memo_key = None
        if remember and self.memo and key in self.context_free:
            memo_key = (key, bound, trans.args, tuple(kinds(v.term) for v in trans.args), exact_constants(constants))
            found = self._memo.get(memo_key)
            if found is not None:
                if self.failed is not None and memo_key in self._failures:
                    self.failed(key, trans, ctx, constants, bound, self._failures[memo_key])
                return found
        relation, index = self.owners(key, tuple([name for name, _ in constants]) if constants else ())
        outcome = self.engine.prove(relation, trans.args, ctx, dict(constants) if constants else None)
        failed = outcome.step_limited or outcome.error is not None
        if failed and self.failed is not None:
            self.failed(key, trans, ctx, constants, bound, outcome)
            if memo_key is not None:
                self._failures[memo_key] = outcome
        if failed:
            result: Solutions = ()
        else:
            result = tuple((index[s.clause], s.constants) for s in outcome.solutions)
        if memo_key is not None:
            if len(self._memo) >= MEMO_LIMIT:
                self._memo.clear()
                self._failures.clear()
            self._memo[memo_key] = result
        if self.record is not None and not failed and len(self.record) < RECORD_LIMIT:
            self.record[shared] = result  # failures are not recorded: proved again, they warn again
        return result


def hypotheses(trans: tuple[Transition, ...], ctx: Context, prover: Prover) -> frozenset[Hypothesis]:
    """The occurrence's theory (docs/refinement.md#the-steps-of-learning): every relation, clause and solution proved freely."""
    found = set()
    for t in trans:
        arity = 2 if t.value is None else 3
        for key in prover.relations:
            if key[1] != arity or not prover.fits(key, t.args):
                continue
            for _, consts in prover.solutions(key, t, ctx):
                for lifted in lifted_bindings(consts, ctx.params) if prover.lift else (consts,):
                    if not any(v == t.feature for _, v in lifted):  # a binding reads *another* feature
                        found.add(Hypothesis(t.feature, key, t.param, lifted))
    return frozenset(found)


def proved(
    h: Hypothesis, by_slot: Mapping[tuple[Term, int], Transition], ctx: Context, prover: Prover, remember: bool = True
) -> bool:
    """Does some clause with all of ``h``'s names hold on this occurrence with ``h``'s constants bound?

    The one rule by which ``learn``, ``explain`` and ``evolt test`` confirm a
    hypothesis.  ``remember=False``: not through the prover's memo (for a
    caller that remembers verdicts itself).
    """
    t = by_slot.get((h.feature, h.param))
    if t is None or not prover.fits(h.relation, t.args, tuple([name for name, _ in h.constants]) if h.constants else ()):
        return False
    constants = grounded(h.constants, ctx.params)  # a lifted binding names this occurrence's feature
    sols = prover.solutions(h.relation, t, ctx, constants, True, remember)
    return any(constants_match(c, constants, prover.tol) for _, c in sols)
