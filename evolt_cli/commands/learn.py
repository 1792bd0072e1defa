"""``evolt learn``: the whole method, from log files to a theory.

The loop is the paper's, occurrence by occurrence, in (episode, time) order::

    for each occurrence of action a:
        Eff  = effects(pre, post)                        # step 1
        Tr   = transitions(Eff, pre, post, params)       # step 2
        H_i  = hypotheses(Tr)   (only survivors, once known)  # step 3
        T_a  = refine(T_a, H_i)                          # step 4

and at the end every action's evolving state becomes an
:class:`~evolt_cli.theory.model.ActionTheory`.  Occurrences are processed in a
canonical order and the theory is sorted when written, so the result never
depends on the order in which files were given.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Callable, Iterable, Protocol, Sequence

from ..knowledge.bk import BackgroundKnowledge, Relation, load_bk
from ..logs.read import FeatureCache, Log, Snapshot, read_logs
from ..logs.stream import STREAM_ABOVE_BYTES, KeysChanged, NotStreamable, merged_facts, peek, snapshot_check, survey
from ..knowledge.engine import Context, Engine
from ..errors import EvoltError
from ..pipeline.effects import effects
from ..pipeline.hypotheses import Prover, hypotheses, same_hypothesis
from ..pipeline.occurrences import Occurrence, Skipped, pair_actions, pair_stream
from ..pipeline.refinement import Evolving, final_hypotheses, refine
from ..pipeline.transitions import transitions
from ..syntax.terms import Atom, Struct, Term, Var
from ..theory.model import ActionTheory, Candidate, Theory
from ..knowledge.tolerance import Tolerance

REFINE_MODES = ("intersect", "changed")


class Progress(Protocol):
    """What ``learn`` reports while it works (the CLI shows it as a bar)."""

    def stage(self, description: str, total: int | None) -> None: ...

    def advance(self, n: int) -> None: ...


@dataclass(frozen=True)
class LearnOptions:
    refine: str = "intersect"
    min_support: float = 1.0
    atol: float = 1e-9
    rtol: float = 1e-9
    max_steps: int = 100_000

    @property
    def tol(self) -> Tolerance:
        return Tolerance(self.atol, self.rtol)


@dataclass(frozen=True)
class ActionSummary:
    name: str
    seen: int
    used: int
    skipped: int
    changed: int  # features in action_changes
    candidates: int  # surviving candidates


@dataclass
class LearnResult:
    theory: Theory
    summary: tuple[ActionSummary, ...]
    inferred_keys: tuple[str, ...]
    notes: list[str] = field(default_factory=list)
    warnings: list[EvoltError] = field(default_factory=list)


@dataclass
class _ActionRun:
    """What the learner keeps per action name while it folds occurrences."""

    params: tuple[str, ...]
    seen: int = 0
    skipped: int = 0
    state: Evolving = field(default_factory=Evolving)


def _changed_mode_hypotheses(occ_trans, ctx, prover: Prover, run: _ActionRun, options: LearnOptions):
    """``--refine changed``: re-check known features, prove new ones freely."""
    state = run.state
    support = state.support_of()
    known = {h.feature for h in support}
    fresh = tuple(t for t in occ_trans if t.feature not in known)
    old = tuple(t for t in occ_trans if t.feature in known)
    found = set(hypotheses(fresh, ctx, prover)) if fresh else set()
    if old:
        if options.min_support >= 1:
            full = [h for h, n in support.items() if n == state.changed[h.feature]]
            found |= hypotheses(old, ctx, prover, survivors=full)
        else:
            free = hypotheses(old, ctx, prover)
            unmatched = [h for h in support if not any(same_hypothesis(h, g, prover.tol) for g in free)]
            found |= free | hypotheses(old, ctx, prover, survivors=unmatched)
    return frozenset(found)


def _learn_occurrence(occ: Occurrence, features, prover: Prover, run: _ActionRun, options: LearnOptions) -> None:
    pre, post = features(occ.pre), features(occ.post)
    eff = effects(pre, post, options.tol)
    trans = transitions(eff, pre, post, occ.action.params)
    ctx = Context(pre, post, occ.action.params)
    if options.refine == "intersect":
        survivors = run.state.survivors
        if survivors is None:
            found = hypotheses(trans, ctx, prover)
        elif survivors:
            found = hypotheses(trans, ctx, prover, survivors=survivors)
        else:
            found = frozenset()
    else:
        found = _changed_mode_hypotheses(trans, ctx, prover, run, options)
    run.state = refine(run.state, eff, found, frozenset(pre), options.refine, options.tol)


def learn_items(
    items: Iterable[Occurrence | Skipped],
    features: Callable[[Snapshot], dict],
    bk: BackgroundKnowledge,
    options: LearnOptions,
    progress: "Progress | None" = None,
) -> tuple[dict[str, _ActionRun], Engine]:
    """Fold paired occurrences, in order, into per-action states."""
    engine = Engine(bk, options.tol, options.max_steps)
    prover = Prover(engine, bk.types, bk.candidates, options.tol, bk.predicates)
    runs: dict[str, _ActionRun] = {}
    for i, item in enumerate(items, start=1):
        act = item.action
        run = runs.setdefault(act.name, _ActionRun(tuple(p.type for p in act.params)))
        run.seen += 1
        if isinstance(item, Skipped):
            run.skipped += 1
        else:
            _learn_occurrence(item, features, prover, run, options)
        if progress is not None and i % 256 == 0:
            progress.advance(256)
    return runs, engine


def learn_log(
    log: Log,
    bk: BackgroundKnowledge,
    options: LearnOptions,
    progress: "Progress | None" = None,
) -> tuple[dict[str, _ActionRun], Engine]:
    """Learn from a log held in memory."""
    return learn_items(pair_actions(log), log.features, bk, options, progress)


# -- from evolving state to the theory ------------------------------------------


def candidate_head(relation: Relation, param: int, param_types: Sequence[str]) -> Term:
    """The relation's first head, the parameter slot replaced by ``Pi:ti``."""
    head = relation.clauses[0].head
    assert isinstance(head, Struct)
    if param == 0:
        return head
    reserved = {f"P{i}" for i in range(1, len(param_types) + 1)}
    renamed = _rename_vars(head, reserved)
    slot = Struct(":", (Var(f"P{param}"), Atom(param_types[param - 1])))
    args = list(renamed.args)
    args[1] = slot
    return Struct(head.name, tuple(args))


def _rename_vars(term: Term, reserved: set[str]) -> Term:
    if isinstance(term, Var):
        if term.name in reserved:
            name = term.name + "_"
            while name in reserved:
                name += "_"
            return Var(name, term.serial)
        return term
    if isinstance(term, Struct):
        return Struct(term.name, tuple(_rename_vars(a, reserved) for a in term.args))
    return term


def action_theory(name: str, run: _ActionRun, bk: BackgroundKnowledge, options: LearnOptions) -> ActionTheory:
    state = run.state
    used = state.used
    survivors = final_hypotheses(state, options.refine, options.min_support)
    relations: dict[Term, list[Candidate]] = {}
    for h in survivors:
        head = candidate_head(bk.candidates[h.relation], h.param, run.params)
        relations.setdefault(h.feature, []).append(Candidate(head, h.constants))
    ever = set(state.changed) | set(state.appeared) | set(state.disappeared)
    preserves = tuple((state.in_every_pre or frozenset()) - ever)
    changes = tuple(f for f, n in state.changed.items() if used and n == used)
    if options.refine == "intersect":
        adds = tuple(f for f, n in state.appeared.items() if n == used)
        deletes = tuple(f for f, n in state.disappeared.items() if n == used)
        support: tuple = ()
    else:
        adds = tuple(f for f, n in state.appeared.items() if n > 0)
        deletes = tuple(f for f, n in state.disappeared.items() if n > 0)
        total = state.changed + state.appeared + state.disappeared
        support = tuple((f, n, used) for f, n in total.items() if n > 0)
    return ActionTheory(
        name=name,
        params=run.params,
        relations=tuple((f, tuple(c)) for f, c in relations.items()),
        used=used,
        seen=run.seen,
        preserves=preserves,
        changes=changes,
        adds=adds,
        deletes=deletes,
        support=support,
    )


def _input_bytes(files: Sequence[str]) -> int:
    total = 0
    for f in files:
        try:
            total += os.path.getsize(f)
        except OSError:
            pass
    return total


def _learn_streaming(files: Sequence[str], bk: BackgroundKnowledge, options: LearnOptions, progress):
    """Learn while reading, holding only a window of the log (stream.py)."""
    declared = {k: v[0] for k, v in bk.keys.items()}
    watch = peek(files, bk.types, declared)
    try:
        return _stream_once(files, bk, options, progress, watch)
    except KeysChanged:
        return _stream_once(files, bk, options, progress, survey(files, bk.types, declared))


def _stream_once(files, bk, options, progress, watch):
    watch.strict = True
    facts = merged_facts(files, bk.types, watch)
    runs, engine = learn_items(pair_stream(facts, snapshot_check(watch.keys)), FeatureCache(watch.keys), bk, options, progress)
    return runs, list(engine.warnings), tuple(sorted(watch.inferred))


def prepare(files: Sequence[str], bk_files: Sequence[str], use_std: bool) -> tuple[BackgroundKnowledge, Log]:
    """Load the background knowledge, then the logs validated against its types."""
    bk = load_bk(list(bk_files), use_std=use_std)
    log = read_logs(files, bk.types, {k: v[0] for k, v in bk.keys.items()})
    return bk, log


def learn(
    files: Iterable[str],
    bk_files: Sequence[str] = (),
    use_std: bool = True,
    options: LearnOptions = LearnOptions(),
    progress: "Progress | None" = None,
    jobs: int = 1,
    stream: bool | None = None,
) -> LearnResult:
    """Read, learn and build the theory; raises :class:`EvoltError` on bad input.

    ``stream``: True streams the logs with bounded memory (falling back to
    memory, with a note, when they are not sorted by time), False never
    streams, None (the default) streams logs larger than
    :data:`~evolt_cli.logs.stream.STREAM_ABOVE_BYTES`.
    """
    files = tuple(files)
    bk = load_bk(list(bk_files), use_std=use_std)
    notes = list(bk.notes)
    streamed = None
    if jobs == 1 and (stream or (stream is None and _input_bytes(files) > STREAM_ABOVE_BYTES)):
        try:
            if progress is not None:
                progress.stage("learning (streaming)", None)
            streamed = _learn_streaming(files, bk, options, progress)
        except NotStreamable as why:
            notes.append(f"learned in memory, not streaming: {why}")
    if streamed is not None:
        runs, warnings, inferred = streamed
    else:
        if progress is not None:
            progress.stage("reading logs", None)
        log = read_logs(files, bk.types, {k: v[0] for k, v in bk.keys.items()})
        inferred = log.inferred_keys
        if progress is not None:
            progress.stage("learning", len(log.actions))
        if jobs > 1 and len(log.snapshots) > 1:
            from .parallel import learn_parallel

            runs, warnings = learn_parallel(log, bk, options, jobs)
        else:
            runs, engine = learn_log(log, bk, options, progress)
            warnings = list(engine.warnings)
    actions = tuple(action_theory(name, runs[name], bk, options) for name in sorted(runs))
    theory = Theory(
        actions=actions,
        inputs=tuple(sorted(files)),
        bk=tuple(bk.files),
        refine=options.refine,
        atol=options.atol,
        rtol=options.rtol,
        min_support=options.min_support,
    )
    summary = tuple(
        ActionSummary(
            a.name,
            a.seen,
            a.used,
            runs[a.name].skipped,
            len(a.changes),
            sum(len(c) for _, c in a.relations),
        )
        for a in actions
    )
    return LearnResult(theory, summary, inferred, notes, warnings)
