"""Merging the folds of consecutive shares of a log (``--jobs``, ``--dask``).

The fold (:mod:`~evolt_cli.pipeline.fold`) is sequential: an occurrence sees
the pool that the occurrences before it left.  To learn shares of the
episodes in parallel, every share is folded *from an empty state* by its own
worker, and the partial states are merged here into exactly the state of the
sequential fold over all shares in order.  Most of the state is associative
and merges by adding up, share by share: occurrences seen and skipped, the
used occurrences, the counts of changes, appearances and disappearances, the
features in every pre-state (an intersection), the conditions step's record
(:func:`~evolt_cli.pipeline.conditions.merge`).

The pool is not.  This merge is for ``P = 1`` (``--refine intersect``, or
``changed`` with ``--min-support 1``), where a hypothesis enters the pool
only at the first occurrence that counts for its feature and dies at its
first miss.  For a feature ``F`` of an action let ``j`` be the first share
with an occurrence that counts for ``F``.  Before share ``j`` the sequential
fold has no hypothesis of ``F`` and has counted nothing for it, so its pool of
``F`` after share ``j`` is share ``j``'s own: the *candidates*.  Every later
share ``k`` (with occurrences that count for ``F``) must then be survived by
a candidate: the sequential fold proves it, its constants bound, at each of
``k``'s occurrences that count, in order, and drops it at the first miss.

Share ``k``'s own fold usually knows that fate already.  When it admitted a
hypothesis exactly equal to the candidate -- same clause and constants of the
same kind and value, not merely within the tolerance -- its own fold proved
exactly the same proofs at every later occurrence of ``F`` in ``k``, and the
worker also proved it, bound, at its admission (the trace of
:func:`~evolt_cli.pipeline.fold.fold_items`).  A free proof may well solve
slightly different float constants, or none where a coefficient is zero; for
any candidate without such a twin the fate is not known, and share ``k``'s
worker, which still holds its share, folds again over it with just those
hypotheses (:func:`~evolt_cli.pipeline.fold.fold_pools`): the *second round*,
one request per share, all shares at once.  A candidate survives when it
survives every later share.

So the result is the sequential fold's, byte for byte, whatever the split
(``tests/test_merge.py`` checks it against the sequential fold on random
logs).  ``P < 1`` is not merged this way: a hypothesis can then enter at any
occurrence and its admission depends on every pooled one within the
tolerance; ``--jobs`` folds such logs in order (:mod:`~evolt_cli.tasks.learn`).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Sequence

from ..knowledge.types import TypeSystem
from ..syntax.terms import Term
from .conditions import merge as merge_conditions
from .fold import ActionFold, FoldSettings, joined_params
from .hypotheses import Hypothesis, kinds
from .refinement import Evolving, Pool, required, slot


def mergeable(settings: FoldSettings) -> bool:
    """Can shares folded apart be merged exactly (``P = 1``)?"""
    return required(settings.counting, settings.min_support) >= 1


@dataclass
class FoldPart:
    """One share folded from an empty state: its states and its admissions (the trace)."""

    runs: dict[str, ActionFold]
    admitted: dict[str, dict[Hypothesis, bool]]  # the trace's admissions


Request = dict[str, tuple[Hypothesis, ...]]  # action -> candidates whose fate in a share is not known
Answer = dict[str, frozenset[Hypothesis]]  # action -> the requested candidates that survive the share


def exact(h: Hypothesis) -> tuple:
    """A hypothesis as a key without tolerance: ``2`` and ``2.0``, ``0.0`` and ``-0.0`` differ."""
    return (h.feature, h.relation, h.param,
            tuple((n, type(v).__name__, repr(v) if isinstance(v, float) else v, kinds(v)) for n, v in h.constants))


def _counted(run: ActionFold | None, feature: Term, mode: str) -> int:
    if run is None:
        return 0
    return run.state.used if mode == "intersect" else run.state.changed[feature]


@dataclass
class MergePlan:
    """Between the rounds: the candidates, the fates known, and what each share is asked."""

    settings: FoldSettings
    parts: list[FoldPart]
    candidates: dict[str, list[tuple[int, Hypothesis]]] = field(default_factory=dict)  # action -> (j, h)
    known: dict[tuple[int, str, Hypothesis], bool] = field(default_factory=dict)  # (share, action, h) -> survives
    checked: dict[tuple[int, str, Hypothesis], bool] = field(default_factory=dict)  # ... -> its twin held at admission
    requests: list[Request] = field(default_factory=list)
    answers: list[Answer] = field(default_factory=list)

    def first_share(self, name: str, feature: Term) -> int | None:
        """The first share with an occurrence that counts for ``feature``."""
        mode = self.settings.counting
        return next((k for k, part in enumerate(self.parts) if _counted(part.runs.get(name), feature, mode)), None)

    def survives(self, k: int, name: str, h: Hypothesis) -> bool:
        """Does candidate ``h`` survive share ``k`` (after both rounds)?"""
        if not _counted(self.parts[k].runs.get(name), h.feature, self.settings.counting):
            return True
        fate = self.known.get((k, name, h))
        return h in self.answers[k].get(name, ()) if fate is None else fate

    def alive(self, j: int, k: int, name: str, h: Hypothesis) -> bool:
        """Is candidate ``h`` of share ``j`` still in the sequential pool when share ``k`` begins?"""
        return all(self.survives(m, name, h) for m in range(j + 1, k))


def plan_merge(parts: Sequence[FoldPart], settings: FoldSettings) -> MergePlan:
    """The candidates of every action and feature, and per share the candidates it must fold again."""
    assert mergeable(settings)
    mode = settings.counting
    plan = MergePlan(settings, list(parts))
    asked: list[dict[str, list[Hypothesis]]] = [{} for _ in parts]
    names = dict.fromkeys(name for part in parts for name in part.runs)
    for name in names:
        runs = [part.runs.get(name) for part in parts]
        twins = [{exact(h): h for h in part.admitted.get(name, {})} for part in parts]
        found: list[tuple[int, Hypothesis]] = []
        for j, run in enumerate(runs):
            if run is None:
                continue
            for feature, slots in run.state.pool.items():
                if any(_counted(runs[i], feature, mode) for i in range(j)):
                    continue  # counted in an earlier share: this share's own hypotheses are not the fold's
                found += [(j, h) for entries in slots.values() for h in entries]
        plan.candidates[name] = found
        for j, h in found:
            for k in range(j + 1, len(parts)):
                run = runs[k]
                if not _counted(run, h.feature, mode):
                    continue
                twin = twins[k].get(exact(h))
                if twin is None:
                    asked[k].setdefault(name, []).append(h)
                else:
                    entries = run.state.pool.get(h.feature, {}).get(slot(twin), {})  # type: ignore[union-attr]
                    checked = plan.checked[(k, name, h)] = parts[k].admitted[name][twin]
                    plan.known[(k, name, h)] = checked and twin in entries
    plan.requests = [{name: tuple(hs) for name, hs in ask.items()} for ask in asked]
    return plan


def finish_merge(plan: MergePlan, answers: Sequence[Answer], types: TypeSystem | None = None) -> dict[str, ActionFold]:
    """The sequential fold's states, from the parts and each share's answer to its request
    (``types``: to join parameter types that differ between shares, as the fold joins them)."""
    mode = plan.settings.counting
    plan.answers = list(answers)
    out: dict[str, ActionFold] = {}
    for name, found in plan.candidates.items():
        merged = _sums([run for run in (part.runs.get(name) for part in plan.parts) if run is not None], types)
        pool: Pool = {}
        for j, h in found:
            if plan.alive(j, len(plan.parts), name, h):
                pool.setdefault(h.feature, {}).setdefault(slot(h), {})[h] = _counted(merged, h.feature, mode)
        merged.state.pool = pool
        out[name] = merged
    return out


def _sums(runs: Sequence[ActionFold], types: TypeSystem | None = None) -> ActionFold:
    """Everything but the pool, added up share by share in order."""
    params = runs[0].params
    for run in runs[1:]:
        if types is not None and run.params != params and len(run.params) == len(params):
            params = joined_params(types, params, run.params)
    out = ActionFold(params, runs[0].first)
    state = out.state = Evolving()
    for run in runs:
        out.seen += run.seen
        out.skipped.update(run.skipped)
        part = run.state
        state.used += part.used
        state.changed.update(part.changed)
        state.appeared.update(part.appeared)
        state.disappeared.update(part.disappeared)
        if part.in_every_pre is not None:
            state.in_every_pre = part.in_every_pre if state.in_every_pre is None else state.in_every_pre & part.in_every_pre
    logs = [run.conditions for run in runs if run.conditions is not None]
    out.conditions = functools.reduce(merge_conditions, logs) if logs else None
    return out

