"""What a candidate predicts: the post-value its relation computes from the pre-state.

A candidate ``R(X, P, Y)`` (or ``R(X, Y)``) is a claim about a transition:
``evolt test`` proves it with all three values given.  Where the relation's
body *computes* ``Y`` -- by ``is``, or by ``=:=`` solved for the one unknown
as the learner solves a theory constant (docs/background-knowledge.md#theory-constants) -- the candidate also
*predicts* the post-value, and the report plots that prediction against the
logged value.

:func:`predict` proves each clause of the relation whose head types accept
the values (the machine's path, not the compiled closures) with:

* the head unified with the pre-value (and the parameter) and, in the place
  of the post-value, a fresh variable ``Y``;
* the candidate's constants bound, as ``evolt test`` binds them;
* every variable still unbound after that -- those of ``Y``'s head pattern
  and the body's own -- *eligible* for the linear solve, as a theory
  constant would be.

The first solution whose ``Y`` is ground is the prediction.  A relation that
only constrains (``Y > X``), that needs the post-state, or whose proof fails
or errs, predicts nothing (``None``): it is plotted as such, never guessed.

``evolt test`` shows the prediction of a refuted candidate beside the logged
value (docs/ci.md#testing-a-theory: "predicted 21.0 (C = 0.15), logged 22.0;
C = 0.2 would fit"): :func:`predicted` predicts with the clauses that have all
of the candidate's constant names (the learner's rule,
:meth:`~evolt_cli.pipeline.hypotheses.Prover.owners`), its numbers rounded to
the tolerance, and :func:`fitting` proves the relation freely on the logged
transition for constants of the same names that would have fitted.  Neither
changes a verdict.
"""

from __future__ import annotations

from typing import Mapping

from ..errors import EvoltError
from ..knowledge.bk import Relation
from ..knowledge.engine import Context, Engine
from ..knowledge.types import Value
from ..pipeline.hypotheses import kinds, read_set
from ..sld.builtins import EvalError, StepLimit
from ..sld.clauses import ClauseCode, compile_clause
from ..sld.constants import ConstantValue, constant_term
from ..sld.machine import Machine
from ..pipeline.hypotheses import Hypothesis, Prover
from ..pipeline.transitions import Transition
from ..sld.constants import Constants, grounded, is_binding
from ..syntax.terms import Num, Struct, Term, Var, is_ground, list_items
from ..theory import canonical_constant


class Predictor:
    """Predictions of candidate relations on one engine; clause code compiled once per relation.

    A relation that reads nothing of the occurrence (``pre/2``, ``post/2``,
    ``param/2``: :func:`~evolt_cli.pipeline.hypotheses.read_set` is empty)
    predicts by its arguments and constants alone, so its predictions are
    remembered by them (numbers' kinds included: ``4`` and ``4.0`` are two keys).
    """

    def __init__(self, engine: Engine) -> None:
        self.engine = engine
        self._code: dict[int, tuple[Relation, tuple[ClauseCode, ...]]] = {}
        self._free: dict[tuple[str, int], bool] = {}
        self._memo: dict[tuple, Term | None] = {}

    def _context_free(self, relation: Relation) -> bool:
        key = (relation.name, relation.arity)
        free = self._free.get(key)
        if free is None:
            free = self._free[key] = read_set(key, self.engine.bk.predicates) == ()
        return free

    def _clauses(self, relation: Relation) -> tuple[ClauseCode, ...]:
        entry = self._code.get(id(relation))
        if entry is None or entry[0] is not relation:
            code = tuple(compile_clause(c.head, c.body, c.pos) for c in relation.clauses)
            entry = self._code[id(relation)] = (relation, code)
        return entry[1]

    def predict(
        self,
        relation: Relation,
        given: tuple[Value, ...],
        post_type: str,
        ctx: Context,
        constants: Mapping[str, ConstantValue],
    ) -> Term | None:
        """The post-value ``relation`` computes from ``given`` (pre-value, parameter), or None."""
        if self._context_free(relation):
            terms = tuple(v.term for v in given)
            key = (relation.name, relation.arity, terms, tuple(kinds(t) for t in terms),
                   tuple(v.type for v in given), post_type,
                   tuple(sorted((n, repr(c)) for n, c in constants.items())))
            if key in self._memo:
                return self._memo[key]
            found = self._memo[key] = self._predict(relation, given, post_type, ctx, constants)
            return found
        return self._predict(relation, given, post_type, ctx, constants)

    def _predict(self, relation, given, post_type, ctx, constants) -> Term | None:
        engine = self.engine
        types = tuple(v.type for v in given) + (post_type,)
        terms = tuple(v.term for v in given)
        for index, code in enumerate(self._clauses(relation)):
            if not engine.head_fits(relation.head_types[index], types):
                continue
            found = self._solve(code, terms, ctx, constants)
            if found is not None:
                return found
        return None

    def _solve(self, code: ClauseCode, terms: tuple[Term, ...], ctx: Context, constants) -> Term | None:
        m = Machine(self.engine, ctx, [self.engine.max_steps])
        post = m.fresh("_Predicted")
        slots: list = [None] * len(code.names)
        try:
            if not m.unify_head(code, terms + (post,), slots):
                return None
            for name, value in constants.items():
                i = code.slot_of.get(name)
                if i is None:
                    continue
                if slots[i] is None:
                    slots[i] = constant_term(value)
                elif not m.unify(slots[i], constant_term(value)):
                    return None
            eligible = set()
            for i in range(len(slots)):
                t = m.deref(m.slot(slots, code.names, i))
                if type(t) is Var:
                    eligible.add(t)
            eligible.update(m.unbound_vars((post,)))
            m.eligible = eligible
            for _ in m.run(m.push_body(code, slots, 0, None)):
                value = m.resolve(post)
                if is_ground(value):
                    return value
        except (StepLimit, EvalError, EvoltError):
            return None
        return None


def numbers(term: Term | None) -> tuple[float, ...] | None:
    """A value's numeric components: ``(x,)`` for a number, ``(x, y, ..)`` for a list of numbers, else None."""
    if term is None:
        return None
    if isinstance(term, Num):
        return (float(term.value),)
    items = list_items(term)
    if items and all(isinstance(t, Num) for t in items):
        return tuple(float(t.value) for t in items)  # type: ignore[union-attr]
    return None


def predicted(prover: Prover, h: Hypothesis, t: Transition, ctx: Context, predictor: Predictor | None = None) -> Term | None:
    """The after-value candidate ``h`` predicts on this transition, rounded to the tolerance (None: none).

    Only the clauses with all of ``h``'s constant names predict, as only they can confirm it.
    """
    constants = grounded(h.constants, ctx.params)
    relation, _ = prover.owners(h.relation, tuple(name for name, _ in constants))
    found = (predictor or Predictor(prover.engine)).predict(relation, t.args[:-1], t.args[-1].type, ctx, dict(constants))
    return None if found is None else rounded(found, prover)


def fitting(prover: Prover, h: Hypothesis, t: Transition, ctx: Context) -> Constants | None:
    """Constants of the same names with which the relation holds on this transition (None: none do).

    A solution that keeps the candidate's bindings (``F = obj_num``) is
    preferred to one that reads another feature; numbers are rounded to the
    tolerance as a theory file writes them.
    """
    if not h.constants:
        return None
    names = [name for name, _ in h.constants]
    bindings = {n: v for n, v in grounded(h.constants, ctx.params) if is_binding(v)}
    found = None
    for _, solved in prover.solutions(h.relation, t, ctx):
        if [name for name, _ in solved] != names:
            continue
        if all(prover.tol.terms_eq(v, bindings[n]) for n, v in solved if n in bindings and is_binding(v)):
            found = solved
            break
        found = found or solved
    if found is None:
        return None
    return tuple((n, canonical_constant(v, prover.tol.atol, prover.tol.rtol)) for n, v in found)


def rounded(term: Term, prover: Prover) -> Term:
    """A predicted value with its numbers rounded to the tolerance (``21.000000000000004`` as ``21``)."""
    if isinstance(term, Num):
        return Num(canonical_constant(term.value, prover.tol.atol, prover.tol.rtol))
    if isinstance(term, Struct):
        return Struct(term.name, tuple(rounded(a, prover) for a in term.args))
    return term
