"""``evolt explain``: how one action's theory came about.

The learner folds occurrences silently; ``explain`` replays the same fold for
one action and keeps the story: for each occurrence, the features that changed
(with their pre and post values), the transitions offered, every candidate the
background knowledge proved there (with its constants), and -- the useful part
-- each candidate that this occurrence *eliminated*, with the reason:

* ``feature unchanged``: the feature kept its value (or appeared or
  disappeared), so under ``intersect`` the candidate cannot explain it;
* ``constant mismatch``: the relation holds here, but only with other constant
  values than the ones solved earlier;
* ``not proved``: the relation does not hold on this transition.

The replay uses the pipeline modules themselves, so what it tells is what
``evolt learn`` did.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from typing import Sequence

from ..knowledge.engine import Context, Engine
from ..errors import UsageError
from .learn import LearnOptions, candidate_head, prepare
from ..pipeline.effects import effects
from ..pipeline.hypotheses import Hypothesis, Prover, hypotheses, same_hypothesis
from ..pipeline.occurrences import Skipped, pair_actions
from ..pipeline.refinement import Evolving, final_hypotheses, refine
from ..pipeline.transitions import transitions
from ..syntax.printer import format_number, term_to_text
from ..theory.model import Candidate, candidate_text, constant_value, feature_text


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


def _value_text(value) -> str:
    return f"{term_to_text(value.term)}:{value.type}"


def _why(h: Hypothesis, eff, free: frozenset[Hypothesis], tol) -> str:
    if h.feature not in eff.changed:
        return "feature unchanged"
    if any(g.feature == h.feature and g.relation == h.relation and g.param == h.param for g in free):
        if not any(same_hypothesis(h, g, tol) for g in free):
            return "constant mismatch"
    return "not proved"


def explain_action(
    action: str,
    files: Sequence[str],
    bk_files: Sequence[str] = (),
    use_std: bool = True,
    options: LearnOptions = LearnOptions(),
    limit: int | None = None,
) -> Explanation:
    bk, log = prepare(tuple(files), bk_files, use_std)
    names = sorted({a.name for a in log.actions})
    if action not in names:
        raise UsageError(
            f"no action '{action}' in the logs",
            hint="actions in the logs: " + (", ".join(names) or "none"),
        )
    tol = options.tol
    engine = Engine(bk, tol, options.max_steps)
    prover = Prover(engine, bk.types, bk.candidates, tol, bk.predicates)
    params: tuple[str, ...] | None = None
    state = Evolving()
    story = Explanation(action, (), options.refine)

    def show(h: Hypothesis) -> str:
        head = candidate_head(bk.candidates[h.relation], h.param, params or ())
        constants = tuple((n, constant_value(v, tol.atol, tol.rtol)) for n, v in h.constants)
        return f"{feature_text(h.feature)}: {candidate_text(Candidate(head, constants))}"

    for item in pair_actions(log):
        act = item.action
        if act.name != action:
            continue
        params = params or tuple(p.type for p in act.params)
        story.seen += 1
        where = str(act.pos) if act.pos else "?"
        base = dict(time=format_number(act.time), episode=act.episode, where=where)
        if isinstance(item, Skipped):
            story.skipped += 1
            _append(story, OccurrenceStory(skipped=item.reason, **base), limit)
            continue
        pre, post = log.features(item.pre), log.features(item.post)
        eff = effects(pre, post, tol)
        trans = transitions(eff, pre, post, act.params)
        ctx = Context(pre, post, act.params)
        free = hypotheses(trans, ctx, prover)
        previous = final_hypotheses(state, options.refine, options.min_support) if state.used else frozenset()
        kept = hypotheses(trans, ctx, prover, survivors=previous) if state.used else free
        found = kept if options.refine == "intersect" and state.used else free
        eliminated = tuple(
            Elimination(show(h), _why(h, eff, free, tol))
            for h in sorted(previous - kept, key=show)
            if options.refine == "intersect" or h.feature in eff.changed
        )
        state = refine(state, eff, found, frozenset(pre), options.refine, tol)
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
                transitions=tuple(sorted(_transition_text(t) for t in trans)),
                proved=tuple(sorted(show(h) for h in free)),
                eliminated=eliminated,
                **base,
            ),
            limit,
        )
    story.params = params or ()
    story.surviving = tuple(sorted(show(h) for h in final_hypotheses(state, options.refine, options.min_support)))
    return story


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
