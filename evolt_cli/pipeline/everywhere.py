"""Set effects under ``--conditions``: a sometimes-effect that its candidates explain everywhere.

A move east sets the robot's heading to 90; when the robot already faced
east the heading does not change.  So the heading is a *sometimes-effect* of
``go_east`` (it changed in some used occurrences, not in others), no bound on
the heading separates 0 and 270 (changed) from 90 (kept), and ``intersect``
would wipe its candidates -- yet ``set_to_constant`` with ``C = 90``
describes every occurrence: where nothing changed, the heading already was
90.  No condition is needed (docs/conditions.md#set-effects).

**The rule.**  Under ``--refine intersect``, for a sometimes-effect ``F`` of
an action that only ever *changed* (never appeared or vanished), take its
candidates refined over the occurrences in which it changed (what the fold
keeps under ``--conditions``) and prove each once more on every other used
occurrence: on the pair ``(v, v)`` of the value it kept, and on the triple
``(v, param, v)`` for a relation with a parameter, with the candidate's
constants bound (:func:`~evolt_cli.pipeline.hypotheses.proved`, the one rule
by which hypotheses are confirmed).  The candidates that hold everywhere are
what ``intersect`` itself keeps of a feature: true of every used occurrence.
The rule is asked only when no conjunction of tests separates the
occurrences (a condition found, such as ``set_point \\= param(1)`` for a set
to a parameter, is kept as it is: it says the same).  When some candidates
hold everywhere, ``F`` needs no condition
(:attr:`~evolt_cli.pipeline.conditions.Condition.everywhere`), the theory
keeps exactly those candidates, and ``F`` is listed in neither
``action_changes`` nor ``action_when``.  An occurrence in which ``F`` stayed
absent explains nothing, so then no candidate does.

**The pre-state of a negative occurrence** is rebuilt from the conditions
record (:class:`~evolt_cli.pipeline.conditions.ConditionLog`), which holds
every subject's pre-value: lifted ids become plain ones again
(``fuel(param(1))`` with parameter ``t1`` is ``fuel(t1)``), so background
knowledge reads features by their real ids as in the fold.  The record keeps
no post-state: ``post/2`` fails in these proofs (a candidate relying on it is
not confirmed, which only ever asks for a condition).  The map is built only
when a candidate's relation reads the state at all; the proofs stop at the
first occurrence that no candidate explains, so a feature with a real
condition costs one proof per candidate.  Features with a condition are not
proved again at all.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Callable, Iterable, Mapping, Sequence

from ..knowledge.engine import Context
from ..knowledge.types import Value
from ..sld.termops import param_index
from ..syntax.terms import Struct, Term
from .conditions import Condition, ConditionLog
from .fold import ActionFacts, ActionFold, final_facts
from .hypotheses import Hypothesis, Prover, proved
from .lifting import is_param
from .refinement import final_hypotheses
from .settings import LearnOptions, make_prover, settings
from .transitions import Transition
from .truth import ABSENT, param_subject


def _plain(term: Term, params: Sequence[Value]) -> Term:
    """A lifted id with every ``param(I)`` replaced by the parameter's value (the id the snapshot had)."""
    i = param_index(term)
    if i is not None:
        return params[i - 1].term if i <= len(params) else term
    if isinstance(term, Struct):
        return Struct(term.name, tuple(_plain(a, params) for a in term.args))
    return term


def explained_everywhere(log: ConditionLog, feature: Term, candidates: Iterable[Hypothesis], prover: Prover) -> frozenset[Hypothesis]:
    """The ``candidates`` of ``feature`` that also hold on every used occurrence in which it had no effect."""
    alive = set(candidates)
    column = log.columns.get(feature)
    if not alive or column is None:
        return frozenset()
    positives = set(log.effects.get(feature, ()))
    n_params = 0
    while param_subject(n_params + 1) in log.columns:
        n_params += 1
    for i in range(log.n):
        if i in positives:
            continue
        if column[i] == ABSENT:
            return frozenset()  # it stayed absent: nothing was set
        params = [log.tables[param_subject(k)][log.columns[param_subject(k)][i]] for k in range(1, n_params + 1)]
        pre = {}
        if any(h.relation not in prover.context_free for h in alive):  # else no proof reads the pre-state
            for subject, col in log.columns.items():
                if col[i] != ABSENT and not is_param(subject):
                    pre[_plain(subject, params)] = log.tables[subject][col[i]]
        v = log.tables[feature][column[i]]
        by_slot = {(feature, 0): Transition(feature, v, v, 0, None)}
        for k, value in enumerate(params, start=1):
            by_slot[(feature, k)] = Transition(feature, v, v, k, value)
        ctx = Context(pre, {}, tuple(params))
        alive = {h for h in alive if proved(h, by_slot, ctx, prover)}
        if not alive:
            break
    return frozenset(alive)


def explainer(run: ActionFold, prover: Prover) -> Callable[[Term], frozenset[Hypothesis]]:
    """For :func:`~evolt_cli.pipeline.conditions.conditions`: ``F`` -> its candidates that hold everywhere (module docstring)."""
    state, by_feature = run.state, {}
    for h in final_hypotheses(state, "changed", 1.0):
        by_feature.setdefault(h.feature, []).append(h)

    def explained(feature: Term) -> frozenset[Hypothesis]:
        hyps = by_feature.get(feature)
        if not hyps or run.conditions is None or state.appeared.get(feature, 0) or state.disappeared.get(feature, 0):
            return frozenset()
        return explained_everywhere(run.conditions, feature, hyps, prover)

    return explained


def everywhere_prover(bk, options: LearnOptions) -> Prover | None:
    """The prover the rule needs: only with ``--conditions`` under ``--refine intersect`` (and a BK)."""
    if bk is None or not options.conditions or options.refine != "intersect":
        return None
    return make_prover(bk, options)


def facts_of(run: ActionFold, options: LearnOptions, found: Mapping[Term, Condition]) -> ActionFacts:
    """:func:`~evolt_cli.pipeline.fold.final_facts` with the conditions step's verdicts: a feature with a
    condition keeps its candidates, one explained everywhere only those that hold everywhere."""
    everywhere = {f: c.everywhere for f, c in found.items() if c.everywhere}
    kept = [f for f, c in found.items() if c.tests is not None] + list(everywhere)
    facts = final_facts(run, settings(options), kept)
    if not everywhere:
        return facts
    survivors = frozenset(h for h in facts.survivors if h.feature not in everywhere or h in everywhere[h.feature])
    return replace(facts, survivors=survivors)
