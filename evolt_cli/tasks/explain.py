"""``evolt explain``: how one action's theory came about.

The learner folds occurrences silently; ``explain`` runs *the same fold*
(:func:`~evolt_cli.pipeline.fold.fold_items`, as ``learn`` does) on the
action's occurrences with an observer that keeps the story: for each
occurrence, the features that changed (with their pre and post values), the
transitions offered, every candidate the background knowledge proves there
freely (with its constants), and -- the useful part -- each candidate that
this occurrence *eliminated* (the fold dropped it: it can no longer survive),
with the reason:

* ``feature unchanged``: the feature kept its value (or appeared or
  disappeared), so under ``intersect`` the candidate cannot explain it;
* ``constant mismatch``: the relation holds here, but only with other values
  for constants of the same names than the ones solved earlier;
* ``not proved``: the relation does not hold on this transition.

With ``--conditions`` the story ends with the conditions step (docs/conditions.md#the-condition-of-a-sometimes-effect)
for each sometimes-effect of the action: every test tried, true in how many
positive and negative occurrences, and the conjunction chosen -- or that none
of at most ``--max-tests`` tests separates them.

The story only observes: what it tells is what ``evolt learn`` did.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from typing import Sequence

from ..errors import UsageError
from ..knowledge.bk import BackgroundKnowledge
from ..logs.read import Log
from .learn import LearnOptions, make_condition_prover, make_prover, prepare, settings
from .theorybuild import candidates_of, conditions_of, numeric_region
from ..pipeline.everywhere import facts_of
from ..pipeline.fold import Step, change_totals, fold_items
from ..pipeline.hypotheses import Hypothesis, hypotheses
from ..pipeline.occurrences import Skipped, pair_actions
from ..pipeline.refinement import slot
from ..syntax.printer import format_number, term_to_text
from ..theory import Candidate, candidate_text, canonical_constant, feature_text


@dataclass(frozen=True)
class Elimination:
    candidate: str
    reason: str


@dataclass(frozen=True)
class OccurrenceStory:
    time: str
    episode: str
    where: str
    skipped: str | None = None
    changes: tuple[tuple[str, str, str], ...] = ()  # feature, before, after
    appeared: tuple[str, ...] = ()
    disappeared: tuple[str, ...] = ()
    transitions: tuple[str, ...] = ()
    proved: tuple[str, ...] = ()
    eliminated: tuple[Elimination, ...] = ()


@dataclass(frozen=True)
class TriedTest:
    """One test of the conditions step: true in how many positives and negatives."""

    test: str
    in_positives: int
    in_negatives: int


@dataclass(frozen=True)
class ConditionStory:
    """The conditions step for one sometimes-effect (docs/conditions.md#the-condition-of-a-sometimes-effect)."""

    feature: str
    positives: int
    negatives: int
    may_misclassify: int
    chosen: tuple[str, ...] | None  # None: no condition separates them
    misclassified: int
    why: str
    tried: tuple[TriedTest, ...]


@dataclass(frozen=True)
class RegionStory:
    """The safe numeric region of the action (docs/conditions.md#the-safe-numeric-region)."""

    coordinates: tuple[str, ...]
    points: int  # distinct observed pre-state vectors
    dimension: int  # of their affine hull
    equalities: int
    facets: int
    fallback: str | None  # why the region is the hull of only some observed points, and which (None: of all)
    tests: tuple[str, ...]


@dataclass
class Explanation:
    action: str
    params: tuple[str, ...]
    refine: str
    seen: int = 0
    used: int = 0
    skipped: int = 0
    shown: int = 0
    occurrences: list[OccurrenceStory] = field(default_factory=list)
    surviving: tuple[str, ...] = ()
    eliminated_total: int = 0
    conditions: tuple[ConditionStory, ...] = ()
    region: RegionStory | None = None  # with --conditions


def _value_text(value) -> str:
    return f"{term_to_text(value.term)}:{value.type}"


def _why(h: Hypothesis, eff, free: frozenset[Hypothesis]) -> str:
    if h.feature not in eff.changed:
        return "feature unchanged"
    if any(g.feature == h.feature and slot(g) == slot(h) for g in free):
        return "constant mismatch"  # it holds here with constants of the same names, but other values
    return "not proved"


def explain_action(
    action: str,
    files: Sequence[str],
    bk_files: Sequence[str] = (),
    use_std: bool = True,
    options: LearnOptions = LearnOptions(),
    limit: int | None = None,
    loaded: "tuple[BackgroundKnowledge, Log] | None" = None,
) -> Explanation:
    """The story of ``action``'s learning; ``loaded``: the BK and the log already read (then ``files`` are not read)."""
    bk, log = loaded or prepare(tuple(files), bk_files, use_std)
    names = sorted({a.name for a in log.actions})
    if action not in names:
        raise UsageError(
            f"no action '{action}' in the logs",
            hint="actions in the logs: " + (", ".join(names) or "none"),
        )
    tol = options.tol
    fold = settings(options)
    prover = make_prover(bk, options)
    story = Explanation(action, (), options.refine)
    params = next(tuple(p.type for p in a.params) for a in log.actions if a.name == action)

    def show(h: Hypothesis) -> str:
        ((feature, (candidate,)),) = candidates_of((h,), bk, params, tol).items()
        constants = tuple((n, canonical_constant(v, tol.atol, tol.rtol)) for n, v in candidate.constants)
        return f"{feature_text(feature)}: {candidate_text(Candidate(candidate.head, constants))}"

    def observe(name: str, step: Step) -> None:
        act = step.item.action
        story.seen += 1
        base = dict(time=format_number(act.time), episode=act.episode, where=str(act.pos) if act.pos else "?")
        if isinstance(step.item, Skipped):
            story.skipped += 1
            _append(story, OccurrenceStory(skipped=step.item.reason, **base), limit)
            return
        pre, post, eff = step.pre, step.post, step.eff
        free = step.free if step.free is not None else hypotheses(step.trans, step.ctx, prover)
        eliminated = tuple(
            sorted((Elimination(show(h), _why(h, eff, free)) for h in step.eliminated), key=lambda e: e.candidate)
        )
        story.used += 1
        story.eliminated_total += len(eliminated)
        _append(
            story,
            OccurrenceStory(
                changes=tuple(
                    sorted((feature_text(f), _value_text(pre[f]), _value_text(post[f])) for f in eff.changed)
                ),
                appeared=tuple(sorted(feature_text(f) for f in eff.appeared)),
                disappeared=tuple(sorted(feature_text(f) for f in eff.disappeared)),
                transitions=tuple(sorted(_transition_text(t) for t in step.trans)),
                proved=tuple(sorted({show(h) for h in free})),
                eliminated=eliminated,
                **base,
            ),
            limit,
        )

    def items():
        return (item for item in pair_actions(log) if item.action.name == action)

    totals = change_totals(items(), log.features, fold) if fold.needs_totals else None
    cond = make_condition_prover(bk, prover, options)
    runs = fold_items(items(), log.features, prover, fold, totals, observe, conditions=cond)
    found = conditions_of({action: runs[action]}, options, bk).get(action, {})
    story.params = params
    survivors = facts_of(runs[action], options, found).survivors
    story.surviving = tuple(sorted({show(h) for h in survivors}))
    region = numeric_region(runs[action], bk, options, survivors)
    if region is not None:
        story.region = RegionStory(
            tuple(feature_text(c) for c in region.coordinates), region.points, region.dimension,
            len(region.tests) - region.facets, region.facets, region.fallback,
            tuple(term_to_text(t, 999) for t in region.tests),
        )
    story.conditions = tuple(
        _condition_story(c, options.max_tests) for c in sorted(found.values(), key=lambda c: feature_text(c.feature))
    )
    return story


def _condition_story(c, max_tests: int) -> ConditionStory:
    if c.everywhere:
        why = "no condition needed: a candidate also holds where it had no effect (it was already at its new value)"
    elif c.tests is None:
        why = f"no conjunction of at most {max_tests} tests separates them"
    else:
        k = len(c.tests)
        smaller = "no single test does" if k == 2 else f"no conjunction of {k - 1} tests does" if k > 1 else ""
        why = f"{k} test{'s' if k != 1 else ''} separate{'' if k != 1 else 's'} them" + (f"; {smaller}" if smaller else "")
        if c.misclassified:
            why += f" (misclassifying {c.misclassified} of the {c.budget} allowed)"
    return ConditionStory(
        feature_text(c.feature),
        c.positives,
        c.negatives,
        c.budget,
        None if c.tests is None else tuple(t.text for t in c.tests),
        c.misclassified,
        why,
        tuple(TriedTest(t.text, t.in_positives, t.in_negatives) for t in c.tried),
    )


def _transition_text(t) -> str:
    values = ", ".join(_value_text(v) for v in t.args)
    kind = "pair" if t.value is None else f"P{t.param}"
    return f"{feature_text(t.feature)} ({kind}): <{values}>"


def _append(story: Explanation, occ: OccurrenceStory, limit: int | None) -> None:
    if limit is None or story.shown < limit:
        story.occurrences.append(occ)
        story.shown += 1


def explanation_to_json(story: Explanation) -> str:
    return json.dumps(asdict(story), indent=2, sort_keys=True) + "\n"
