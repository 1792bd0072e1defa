"""The warnings of a merged fold: those the sequential fold's proofs would give.

A proof that hits the step limit or a BK error fails, and the engine warns
once per relation and kind, with the error of the first such proof
(:meth:`~evolt_cli.knowledge.engine.Engine.prove`).  Shares folded apart make
proofs the sequential fold never makes -- free proofs of a feature that an
earlier share already counted, a share's own hypotheses that the sequential
pool does not hold, a second round's candidates that an earlier share already
refuted -- and their failures must not warn.

So a share's worker records its failed proofs (:class:`Failures`, hooked
into the provers): for every *subject* -- the condition tests, the free proofs
of a feature, the proofs of one hypothesis -- and every warning, the first
failure, its place in the fold's order and its error.  Whether a subject's
proofs are the sequential fold's is decided per subject, once the merge is
known (:func:`merged_warnings`, from the
:class:`~evolt_cli.pipeline.merge.MergePlan`): then the failures that are
are sorted in the sequential order -- share, episode, time, then condition
tests, pooled hypotheses in pool order, free proofs -- and the first per
relation and kind is the warning, as one engine folding everything in order
would give it.  A step-limit warning names the first clause proved; it is taken
from a fresh engine proving the same again (once per relation and constant names).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

from .conditions import ConditionProver
from .fold import Trace
from .hypotheses import Hypothesis, Prover
from .merge import MergePlan, exact
from .refinement import slot

COND, POOLED, FREE = 0, 1, 2  # the phases of one occurrence, in the fold's order


@dataclass
class Failures:
    """The failed proofs of one share's fold: the first per subject and warning."""

    share: int
    ranks: Mapping[str, int]  # episode -> its place among the share's episodes
    trace: Trace | None = None  # the first round's trace (its admission proofs are told apart)
    second: bool = False  # the second round: every bound proof is of a requested candidate
    fresh: Callable[[], Prover] | None = None  # a prover of the run, for step-limit warnings
    first: dict[tuple, tuple] = field(default_factory=dict)  # (subject, warning) -> (order, error)
    _prover: Prover | None = None
    _conditions: ConditionProver | None = None
    _count: int = 0
    _steps: dict = field(default_factory=dict)

    def attach(self, prover: Prover, conditions: ConditionProver | None = None) -> None:
        self._prover = prover
        prover.failed = self.proof
        if conditions is not None:
            self._conditions = conditions
            conditions.failed = self.condition

    def _add(self, subject: tuple, key: tuple[str, int], phase: int, outcome, err: Callable[[], Any]) -> None:
        assert self._prover is not None
        episode, time, _ = self._prover.occurrence
        self._count += 1
        warning = (f"{key[0]}/{key[1]}", "error" if outcome.error is not None else "steps")
        if (subject, warning) not in self.first:
            order = (self.share, self.ranks[episode], time, phase, self._count)
            self.first[(subject, warning)] = (order, outcome.error if outcome.error is not None else err())

    def proof(self, key, trans, ctx, constants, bound, outcome) -> None:
        """A failed candidate proof (free unless ``bound``: a hypothesis proved with its constants)."""
        assert self._prover is not None
        action = self._prover.occurrence[2]
        if not bound:
            subject: tuple = ("free", action, trans.feature)
        else:
            kind = "asked" if self.second else "admitted" if self.trace is not None and self.trace.checking else "pooled"
            subject = (kind, action, Hypothesis(trans.feature, key, trans.param, constants))
        names = tuple(name for name, _ in constants)

        def step_warning():
            found = self._steps.get((key, names))
            if found is None:
                assert self.fresh is not None
                other = self.fresh()
                other.solutions(key, trans, ctx, constants, bound)
                found = self._steps[(key, names)] = other.engine.warnings[-1]
            return found

        self._add(subject, key, POOLED if bound else FREE, outcome, step_warning)

    def condition(self, key, value, ctx, outcome) -> None:
        """A failed condition test (docs/conditions.md#tests)."""

        def step_warning():
            found = self._steps.get((key, "condition"))
            if found is None:
                assert self.fresh is not None and self._conditions is not None
                engine = self.fresh().engine
                engine.prove(self._conditions.relations[key], (value,), ctx)
                found = self._steps[(key, "condition")] = engine.warnings[-1]
            return found

        self._add(("condition",), key, COND, outcome, step_warning)


def merged_warnings(plan: MergePlan, failures: Sequence[Mapping[tuple, tuple]]) -> list:
    """The warnings of the sequential fold, from every share's failures of both rounds (``plan`` finished)."""
    places = [{name: {exact(h): i for i, h in enumerate(_pool_order(list(admitted)))}
               for name, admitted in part.admitted.items()} for part in plan.parts]
    index = {name: {exact(h): j for j, h in found} for name, found in plan.candidates.items()}
    events = []
    for first in failures:
        for (subject, warning), (order, err) in first.items():
            rank = _rank(plan, index, places, order[0], subject)
            if rank is not None:
                events.append(((*order[:4], rank, order[4]), warning, err))
    out: dict[tuple, Any] = {}
    for _, warning, err in sorted(events, key=lambda e: e[0]):
        out.setdefault(warning, err)
    return list(out.values())


def _rank(plan: MergePlan, index, places, k: int, subject: tuple) -> tuple | None:
    """The subject's place among one occurrence's proofs of its phase; None: not the sequential fold's.

    Pooled hypotheses are proved in pool order: by the share that admitted
    them, then in that share's pool order (under ``--refine changed`` the
    fold takes the features of an occurrence in the order of its changes,
    which this does not reproduce: two different warnings at one occurrence
    may then come in another order).
    """
    kind = subject[0]
    if kind == "condition":
        return (0, 0)
    name = subject[1]
    if kind == "free":
        return (0, 0) if plan.first_share(name, subject[2]) == k else None
    h = subject[2]
    key = exact(h)
    if kind == "pooled" and plan.first_share(name, h.feature) == k:
        return (k, places[k][name].get(key, 0))  # the share that counted the feature first: its fold is the fold
    j = index.get(name, {}).get(key)
    if j is None or j >= k:
        return None
    candidate = next(c for i, c in plan.candidates[name] if i == j and exact(c) == key)
    if not plan.alive(j, k, name, candidate):
        return None
    if kind == "pooled" and not plan.checked.get((k, name, candidate), False):
        return None  # refuted at its admission here: the share's later proofs of its twin are not the fold's
    return (j, places[j][name].get(key, 0))


def _pool_order(admitted: list[Hypothesis]) -> list[Hypothesis]:
    """Admitted hypotheses (in admission order) in pool order: by feature, then slot, then admission."""
    features: dict = {}
    for h in admitted:
        features.setdefault(h.feature, {}).setdefault(slot(h), []).append(h)
    return [h for slots in features.values() for hs in slots.values() for h in hs]
