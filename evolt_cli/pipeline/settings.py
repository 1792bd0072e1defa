"""The settings of one learning run, shared by every way of running it.

:class:`LearnOptions` are the user's options; :func:`settings` is what the
per-occurrence fold reads of them, and :func:`make_prover` /
:func:`make_condition_prover` build the engine and provers of a run.  They
live here, below :mod:`~evolt_cli.tasks.learn` and
:mod:`~evolt_cli.run.shares`, so that the in-process driver and the
workers of ``--jobs`` and ``--dask`` set a run up in exactly one way.

A run also pauses Python's cyclic garbage collector
(:func:`~evolt_cli.collector.paused_gc`):
reading and folding allocate millions of small, acyclic, long-lived objects
(values, entries, hypotheses), and every collection walks all of them again,
which cost about 40 % of a run on the benchmark logs.  Reference counting
still frees everything as usual; the collector runs again after the run.
"""

from __future__ import annotations

from dataclasses import dataclass

from .. import defaults as D
from ..knowledge.bk import BackgroundKnowledge
from ..knowledge.engine import Engine
from ..sld.tolerance import Tolerance
from .conditions import ConditionProver, condition_relations
from .fold import FoldSettings
from .hypotheses import Prover
from .truth import closed_world


@dataclass(frozen=True)
class LearnOptions:
    refine: str = D.REFINE
    min_support: float = D.MIN_SUPPORT
    atol: float = D.ATOL
    rtol: float = D.RTOL
    max_steps: int = D.MAX_STEPS
    conditions: bool = D.CONDITIONS  # --conditions (docs/conditions.md)
    max_tests: int = D.MAX_TESTS  # --max-tests: tests per condition at most
    precondition_degree: int = D.PRECONDITION_DEGREE  # --precondition-degree: 2 adds every product of two features to the region
    lift: bool = D.LIFT  # --lift / --no-lift: object parameters name features (docs/logs.md#features-named-by-an-actions-parameters-lifted-ids)

    @property
    def tol(self) -> Tolerance:
        return Tolerance(self.atol, self.rtol)


def settings(options: LearnOptions) -> FoldSettings:
    """The options the fold reads (docs/refinement.md)."""
    return FoldSettings(options.refine, options.min_support, options.tol, options.conditions, options.lift)


def make_condition_prover(bk: BackgroundKnowledge, prover: Prover, options: LearnOptions) -> ConditionProver | None:
    """With ``--conditions``: the condition relations of the BK (docs/conditions.md#tests), on the run's engine."""
    if not options.conditions:
        return None
    return ConditionProver(prover.engine, bk.types, condition_relations(bk), closed=closed_world(bk.predicates))


def make_prover(bk: BackgroundKnowledge, options: LearnOptions, compile: bool = True, memo: bool = True) -> Prover:
    """An engine and prover for one run (``compile``/``memo`` off: the plain paths, for tests)."""
    engine = Engine(bk, options.tol, options.max_steps, compile=compile)
    return Prover(engine, bk.types, bk.candidates, options.tol, bk.predicates, memo=memo, lift=options.lift)




