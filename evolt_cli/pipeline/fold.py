"""The per-occurrence fold: steps 1-4 of learning (docs/refinement.md#the-steps-of-learning), once, for every caller.

``evolt learn`` (in memory and streaming), ``--jobs`` and ``evolt explain``
all learn through :func:`fold_items`; nothing else in EVOLT strings the steps
together.  For each item of the paired log (docs/logs.md#how-an-action-is-paired-with-its-states) in (episode, time) order:

    skipped?   count it, with its reason
    Eff  = effects(pre, post)                          # step 1
    Tr   = transitions(Eff, pre, post, params)         # step 2
    pooled hypotheses of the features that count: proved(h) with constants bound
    new hypotheses where one could still survive: hypotheses(Tr)    # step 3
    pool, counts  <- refinement rules                  # step 4

With ``--lift`` (the default, docs/logs.md#features-named-by-an-actions-parameters-lifted-ids) the pre- and post-state maps are
lifted first (:func:`~evolt_cli.pipeline.lifting.lift`): the occurrence's
object parameters name its features, and every step above works on those
ids; the engine's context keeps the plain maps, so background knowledge reads
features by their real ids.  :func:`occurrence_features` is that one place.

With ``--conditions`` (docs/conditions.md) each used occurrence is also recorded for the
conditions step (:mod:`~evolt_cli.pipeline.conditions`): its pre-state, its
parameters and the features that had an effect.  And hypotheses are then
counted over the occurrences in which their feature changed even under
``intersect``, because a sometimes-effect whose condition is found is refined
over its positive occurrences only; :func:`final_facts` applies
``intersect``'s verdict to the features that end up without a condition.

For ``--jobs`` and ``--dask`` (:mod:`~evolt_cli.pipeline.merge`) a share is
folded from an empty state with a :class:`Trace` -- every admitted hypothesis
is also proved, its constants bound, where it was admitted -- and the merge
may then ask for :func:`fold_pools`: the same pool step (:func:`check_pool`)
over the share again, for given hypotheses only.

With the prover's memo on, the fold hands what repeats -- an occurrence's
maps, effects and transitions, a pooled hypothesis's verdict -- to
:class:`~evolt_cli.pipeline.memo.Verdicts`, which finds it again by identity;
the rules are the same either way.

An *observer* (``explain``) receives one :class:`Step` per item -- what was
proved, kept and eliminated -- so it tells the story of this very fold rather
than of a copy of it.  :func:`final_facts` turns an action's state into the
facts of its theory (features and surviving hypotheses; printing is the
theory's business).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import Callable, Iterable, Mapping

from ..knowledge.engine import Context
from ..knowledge.types import TypeSystem
from ..sld.tolerance import Tolerance
from ..syntax.terms import Term
from .conditions import ConditionLog, ConditionProver, record
from .effects import Effects, effects
from .hypotheses import Hypothesis, Prover, hypotheses, proved, same_hypothesis
from .lifting import lifted_maps
from .memo import FeatureMap, Features, Verdicts
from .occurrences import Occurrence, Skipped
from .refinement import Evolving, count_effects, counted, dead, final_hypotheses, required, slot, supported
from .transitions import Transition, transitions

Totals = Mapping[tuple[str, Term], int]  # (action, feature) -> occurrences that count, over the whole log


@dataclass(frozen=True)
class FoldSettings:
    """What the fold needs of the options: ``--refine``, ``--min-support``, tolerance."""

    refine: str = "intersect"  # --refine
    min_support: float = 1.0
    tol: Tolerance = field(default_factory=Tolerance)
    conditions: bool = False  # --conditions: record for docs/conditions.md, count over changes
    lift: bool = True  # --lift: object parameters name features (docs/logs.md#features-named-by-an-actions-parameters-lifted-ids)

    @property
    def counting(self) -> str:
        """Which occurrences count for a feature's hypotheses while folding."""
        return "changed" if self.conditions else self.refine

    @property
    def needs_totals(self) -> bool:
        """Would knowing the final counts let the fold drop hypotheses early?"""
        return self.refine != "intersect" and self.min_support < 1


@dataclass
class ActionFold:
    """What the fold keeps per action name."""

    params: tuple[str, ...]
    first: object = None  # where the action first occurs (a Pos), for messages
    seen: int = 0
    skipped: Counter = field(default_factory=Counter)  # reason -> count
    state: Evolving = field(default_factory=Evolving)
    conditions: ConditionLog | None = None  # --conditions: what the conditions step needs


def joined_params(types: TypeSystem, a: tuple[str, ...], b: tuple[str, ...]) -> tuple[str, ...]:
    """Parameter types of one action seen as ``a`` and ``b``: position by position the most
    specific common supertype (the log reader has refused types without one)."""
    return tuple(types.common_supertype(x, y) or x for x, y in zip(a, b))


@dataclass(frozen=True)
class Step:
    """What one item did to its action's theory (for observers)."""

    item: Occurrence | Skipped
    eff: Effects | None = None
    trans: tuple[Transition, ...] = ()
    pre: Mapping[Term, object] | None = None
    post: Mapping[Term, object] | None = None
    ctx: Context | None = None
    free: frozenset[Hypothesis] | None = None  # proved freely here (None: not needed here)
    kept: tuple[Hypothesis, ...] = ()  # pooled hypotheses proved again here
    eliminated: tuple[Hypothesis, ...] = ()  # dropped here: they can no longer survive


Observer = Callable[[str, Step], None]




@dataclass
class Trace:
    """What the merge needs beyond the states: every admitted hypothesis, proved again at its admission.

    ``admitted``: action -> hypothesis -> whether it also holds, its constants
    bound, at the occurrence that admitted it; ``checking`` is True while
    those proofs run (so that their failures are told apart).
    """

    admitted: dict[str, dict[Hypothesis, bool]] = field(default_factory=dict)
    checking: bool = False


def occurrence_features(
    occ: Occurrence, features: Features, settings: FoldSettings
) -> tuple[FeatureMap, FeatureMap, FeatureMap, FeatureMap]:
    """``(pre, post, plain pre, plain post)``: the maps the steps use, lifted with ``--lift``, and the BK's."""
    return lifted_maps(features(occ.pre), features(occ.post), occ.action.params, settings.lift)


def fold_occurrence(
    run: ActionFold,
    occ: Occurrence,
    features: Features,
    prover: Prover,
    settings: FoldSettings,
    totals: Totals | None = None,
    conditions: ConditionProver | None = None,
    trace: Trace | None = None,
    verdicts: Verdicts | None = None,
    observed: bool = True,
) -> Step | None:
    """Steps 1-4 of learning (docs/refinement.md#the-steps-of-learning) for one used occurrence; updates ``run`` in place.

    ``trace`` (for :mod:`~evolt_cli.pipeline.merge`) collects every admitted
    hypothesis, with whether it is also proved here with its constants bound.
    Returns what it did (None when nobody is ``observed`` to want it).
    """
    tol, mode = settings.tol, settings.counting
    p = required(mode, settings.min_support)
    act = occ.action
    if verdicts is None:
        pre, post, plain_pre, plain_post = occurrence_features(occ, features, settings)
        eff = effects(pre, post, tol)
        trans = transitions(eff, pre, post, act.params)
        by_slot = {(t.feature, t.param): t for t in trans}
        pre_set, here = frozenset(pre), None
        ctx = Context(plain_pre, plain_post, act.params)
    else:
        pre, post, plain_pre, plain_post, eff, trans, by_slot, pre_set, here, ctx = verdicts.analysed(occ, features, settings.lift, settings.tol)
    state = run.state
    count_effects(state, eff, pre_set)
    prover.occurrence = (act.episode, act.time, act.name)
    if settings.conditions:
        if run.conditions is None:
            run.conditions = ConditionLog()
        had_effect = eff.changed | eff.appeared | eff.disappeared
        record(run.conditions, pre, act.params, had_effect, post, conditions, plain_pre, plain_post,
               act.episode, settings.lift)

    if totals is None:
        total: Callable[[Term], int | None] = _no_total
    else:
        def total(feature: Term) -> int | None:
            return totals.get((act.name, feature))

    kept, eliminated = check_pool(state, eff, by_slot, ctx, prover, mode, p, total, verdicts, here)
    fresh = _fresh(trans, state, mode, p, total)
    free = hypotheses(fresh, ctx, prover) if fresh else None
    admitted = []
    for h in sorted(free or (), key=repr):
        entries = state.pool.setdefault(h.feature, {}).setdefault(slot(h), {})
        if h not in entries and not any(same_hypothesis(h, g, tol) for g in entries):
            entries[h] = 1
            admitted.append(h)
    if trace is not None and admitted:  # for the merge: does it also hold here with its constants bound?
        trace.checking = True
        mine = trace.admitted.setdefault(act.name, {})
        for h in admitted:
            mine[h] = proved(h, by_slot, ctx, prover)
        trace.checking = False
    if not observed:
        return None
    return Step(occ, eff, trans, pre, post, ctx, free, tuple(kept), tuple(eliminated))


def _fresh(trans: tuple[Transition, ...], state: Evolving, mode: str, p: float,
           total: Callable[[Term], int | None]) -> tuple[Transition, ...]:
    """The transitions whose feature could still gain a hypothesis that survives (decided once per feature:
    :func:`~evolt_cli.pipeline.transitions.transitions` lists a feature's transitions together)."""
    out = []
    feature, alive = None, False
    for t in trans:
        if t.feature is not feature:
            feature = t.feature
            alive = not dead(1, counted(state, feature, mode), total(feature), p)
        if alive:
            out.append(t)
    return tuple(out)



def check_pool(
    state: Evolving,
    eff: Effects,
    by_slot: Mapping[tuple[Term, int], Transition],
    ctx: Context,
    prover: Prover,
    mode: str,
    p: float,
    total: Callable[[Term], int | None],
    verdicts: Verdicts | None = None,
    here: int | None = None,
) -> tuple[list[Hypothesis], list[Hypothesis]]:
    """Step 4 at one occurrence: prove the pooled hypotheses of the features that count, drop the dead.

    ``state`` has already counted the occurrence (:func:`count_effects`).
    Returns the hypotheses proved (kept) and those dropped (eliminated).
    """
    kept: list[Hypothesis] = []
    eliminated: list[Hypothesis] = []
    pool = state.pool
    checked = pool if mode == "intersect" else {f: pool[f] for f in eff.changed if f in pool}
    prove = proved if verdicts is None else verdicts.proved
    emptied = []
    for feature, slots in checked.items():
        n, final = counted(state, feature, mode), total(feature)
        before = len(eliminated)
        for entries in slots.values():
            dropped = None
            for h, hits in entries.items():  # (values change in place; the dead are dropped after the loop)
                if final is not None and supported(hits, final, p):
                    continue  # survives whatever comes: no need to prove it again
                if prove(h, by_slot, ctx, prover) if verdicts is None else prove(h, by_slot, ctx, prover, here):
                    hits += 1
                    entries[h] = hits
                    kept.append(h)
                if dead(hits, n, final, p):
                    if dropped is None:
                        dropped = []
                    dropped.append(h)
            if dropped is not None:
                for h in dropped:
                    del entries[h]
                eliminated.extend(dropped)
        if len(eliminated) > before:  # some slot of this feature may now be empty
            for key in [key for key, entries in slots.items() if not entries]:
                del slots[key]
            if not slots:
                emptied.append(feature)
    for feature in emptied:
        del pool[feature]
    return kept, eliminated


def fold_items(
    items: Iterable[Occurrence | Skipped],
    features: Features,
    prover: Prover,
    settings: FoldSettings,
    totals: Totals | None = None,
    observer: Observer | None = None,
    progress: Callable[[int], None] | None = None,
    runs: dict[str, ActionFold] | None = None,
    conditions: ConditionProver | None = None,
    trace: Trace | None = None,
) -> dict[str, ActionFold]:
    """Fold paired items, in order, into per-action states (docs/refinement.md#the-steps-of-learning, steps 1-4).

    ``totals`` (from :func:`change_totals` over the whole log) only lets the
    fold drop hopeless hypotheses early under ``--min-support P < 1``; the
    result is the same without it.  ``runs`` continues a fold over earlier
    items (updated in place).
    """
    runs = {} if runs is None else runs
    verdicts = Verdicts() if prover.memo else None
    seen_params: dict[str, tuple] = {}  # per action: the parameters last joined (the reader shares equal ones)
    for i, item in enumerate(items, start=1):
        act = item.action
        run = runs.get(act.name)
        if run is None:
            run = runs[act.name] = ActionFold(tuple(p.type for p in act.params), act.pos)
        elif seen_params.get(act.name) is act.params:
            pass  # the very parameters joined last time: their types are joined already
        elif len(run.params) == len(act.params) and any(p.type != t for p, t in zip(act.params, run.params)):
            run.params = joined_params(prover.types, run.params, tuple(p.type for p in act.params))
        seen_params[act.name] = act.params
        run.seen += 1
        if isinstance(item, Skipped):
            run.skipped[item.reason] += 1
            step = Step(item)
        else:
            step = fold_occurrence(
                run, item, features, prover, settings, totals, conditions, trace, verdicts, observer is not None
            )
        if observer is not None:
            observer(act.name, step)  # type: ignore[arg-type]  # a Step: observed
        if progress is not None and i % 256 == 0:
            progress(256)
    return runs



def fold_pools(
    items: Iterable[Occurrence | Skipped],
    features: Features,
    prover: Prover,
    settings: FoldSettings,
    wanted: Mapping[str, Iterable[Hypothesis]],
) -> dict[str, frozenset[Hypothesis]]:
    """The fold restricted to given hypotheses: which of them survive these items.

    Per action, ``wanted`` is a pool entering the items (in pool order); each
    is proved at every occurrence that counts for its feature, exactly as the
    fold proves a pooled hypothesis (:func:`check_pool`), and nothing new is
    admitted.  Only for ``P = 1``, where one miss is fatal, so the hits before
    the items do not matter (:mod:`~evolt_cli.pipeline.merge`).
    """
    mode = settings.counting
    p = required(mode, settings.min_support)
    assert p >= 1, "the restricted fold is for P = 1"
    states: dict[str, Evolving] = {}
    for name, hyps in wanted.items():
        state = states[name] = Evolving()
        for h in hyps:
            state.pool.setdefault(h.feature, {}).setdefault(slot(h), {})[h] = 0
    alive = sum(1 for s in states.values() if s.pool)
    verdicts = Verdicts() if prover.memo else None
    for item in items:
        if alive == 0:
            break
        state = states.get(item.action.name)
        if state is None or not state.pool or isinstance(item, Skipped):
            continue
        act = item.action
        pre, post, plain_pre, plain_post = occurrence_features(item, features, settings)
        eff = effects(pre, post, settings.tol)
        count_effects(state, eff, frozenset(pre))
        if mode != "intersect" and not any(f in state.pool for f in eff.changed):
            continue
        trans = transitions(eff, pre, post, act.params)
        prover.occurrence = (act.episode, act.time, act.name)
        by_slot = {(t.feature, t.param): t for t in trans}
        check_pool(state, eff, by_slot, Context(plain_pre, plain_post, act.params), prover, mode, p, _no_total, verdicts)
        if not state.pool:
            alive -= 1
    return {name: frozenset(h for h, _ in state.entries()) for name, state in states.items()}


def _no_total(feature: Term) -> None:
    return None


def change_totals(
    items: Iterable[Occurrence | Skipped], features: Features, settings: FoldSettings
) -> dict[tuple[str, Term], int]:
    """Per action and feature (lifted as the fold lifts), the used occurrences in which it changed."""
    totals: Counter = Counter()
    for item in items:
        if isinstance(item, Occurrence):
            pre, post, _, _ = occurrence_features(item, features, settings)
            eff = effects(pre, post, settings.tol)
            name = item.action.name
            totals.update((name, f) for f in eff.changed)
    return dict(totals)


@dataclass(frozen=True)
class ActionFacts:
    """An action's theory before printing: surviving hypotheses and feature lists."""

    survivors: frozenset[Hypothesis]
    changes: tuple[Term, ...]
    preserves: tuple[Term, ...]
    adds: tuple[Term, ...]
    deletes: tuple[Term, ...]
    support: tuple[tuple[Term, int, int], ...]  # feature, changed, used (``--refine changed``)


def final_facts(run: ActionFold, settings: FoldSettings, conditioned: Iterable[Term] = ()) -> ActionFacts:
    """docs/refinement.md and docs/theories.md: what an action's folded state says, fact by fact.

    ``conditioned``: the sometimes-effects for which the conditions step found
    a condition (their candidates were refined over their positives).
    """
    state = run.state
    used = state.used
    ever = set(state.changed) | set(state.appeared) | set(state.disappeared)
    preserves = tuple((state.in_every_pre or frozenset()) - ever)
    changes = tuple(f for f, n in state.changed.items() if used and n == used)
    if settings.refine == "intersect":
        adds = tuple(f for f, n in state.appeared.items() if n == used)
        deletes = tuple(f for f, n in state.disappeared.items() if n == used)
        support: tuple = ()
    else:
        adds = tuple(f for f, n in state.appeared.items() if n > 0)
        deletes = tuple(f for f, n in state.disappeared.items() if n > 0)
        total = state.changed + state.appeared + state.disappeared
        support = tuple((f, n, used) for f, n in total.items() if n > 0)
    survivors = final_hypotheses(state, settings.counting, settings.min_support)
    if settings.conditions and settings.refine == "intersect":
        # intersect's verdict for the features without a condition: only what
        # changed in every used occurrence keeps candidates (docs/conditions.md#the-condition-of-a-sometimes-effect)
        keep = set(conditioned) | {f for f, n in state.changed.items() if n == used}
        survivors = frozenset(h for h in survivors if h.feature in keep)
    return ActionFacts(survivors, changes, preserves, adds, deletes, support)
