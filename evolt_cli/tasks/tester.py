"""``evolt test``: a learned theory checked against logs it was not learned from.

A theory is worth something only if it holds on new logs.  ``check_theory``
reads the theory (:func:`~evolt_cli.theory.read_theory_file`), the
background knowledge that defines its relations and the logs, pairs every
action with its states exactly as ``learn`` does
(:func:`~evolt_cli.pipeline.occurrences.pair_actions`, or
:func:`~evolt_cli.pipeline.occurrences.pair_stream` for logs larger than
:data:`~evolt_cli.logs.stream.STREAM_ABOVE_BYTES`, so memory stays bounded),
and checks every occurrence of every action the theory names against the
theory's claims (:mod:`evolt_cli.tasks.claims`).  An occurrence is
*consistent* when it refutes no claim.

The algorithm::

    claims  = map every candidate of the theory onto a BK relation and a
              parameter position (a missing relation is bad input, exit 2)
    for each paired occurrence, in (episode, time) order:
        not in the theory  -> counted as unknown
        skipped by pairing -> counted as skipped
        else               -> refutations = check(claims, pre, post, params)

Only the first ``limit`` failures of each action are kept (the counts are
complete), so memory does not grow with the number of failures either.
Positions of streamed facts are chunk-relative; the few kept failures are
located again by one text scan of their files (:func:`relocate`).

Verdict: the *accuracy* is ``consistent / tested``; the run passes when it is
at least ``min_accuracy`` (default 1).  When nothing was tested (no occurrence
of a theory action could be paired), the accuracy is undefined and the run
fails -- a CI job whose log glob matched the wrong files must not go green --
unless ``min_accuracy`` is 0.  The tolerance defaults to the one recorded in
the theory's header, and so does lifting (docs/logs.md#features-named-by-an-actions-parameters-lifted-ids: a theory learned with
lifted feature ids is checked on lifted occurrences, one learned with
``--no-lift`` on plain ones).

The report's records and their JSON form (``"version": 2``) are in
:mod:`~evolt_cli.tasks.testreport`.  Beyond refutations a run counts, per
action: *unchecked* claims (``preserves``, ``relation``, ``when`` of a
feature no tested occurrence let it check: absent from every pre-state,
never changed, never present), *narrowed* candidates (refuted where another
candidate of the feature held: the relation claim holds), and *unexplained*
effects (a feature changed, appeared or disappeared although the theory says
nothing about it for the action), and occurrences whose pre-state is *outside
the numeric region* of ``action_requires`` (counted apart from refutations:
such an occurrence is consistent when it refutes nothing else).  Unchecked
claims and unexplained effects fail the run unless allowed, narrowings and
pre-states outside the region only with ``strict``
(docs/ci.md#testing-a-theory).
"""

from __future__ import annotations

import os
from collections import Counter
from dataclasses import replace
from typing import Callable, Iterable, Sequence

from ..knowledge.bk import BackgroundKnowledge, load_bk
from ..logs.read import FeatureCache, Log, Snapshot, read_logs
from ..logs.stream import STREAM_ABOVE_BYTES, KeysChanged, NotStreamable, merged_facts, peek, snapshot_check, survey
from ..pipeline.lifting import lift
from ..pipeline.occurrences import Occurrence, Skipped, pair_actions, pair_stream
from ..sld.tolerance import Tolerance
from ..syntax.printer import quote_atom
from ..theory import Theory, candidate_text, read_theory_file
from .claims import REGION_REASON, ActionClaims, Checker, Refutation, coverable, region_values
from .learn import Progress
from .relocate import action_positions
from .testreport import (  # noqa: F401 -- the report's records and JSON, named here for callers
    DEFAULT_LIMIT,
    JSON_VERSION,
    ActionReport,
    Failure,
    TheoryTestOptions,
    TheoryTestReport,
    report_to_json,
    term_json,
    value_json,
)
from .theoryclaims import action_claims

__all__ = [
    "DEFAULT_LIMIT", "JSON_VERSION", "ActionReport", "Failure", "TheoryTestOptions", "TheoryTestReport",
    "action_claims", "check_theory", "relocate", "report_to_json", "term_json", "value_json",
]


# -- folding occurrences ----------------------------------------------------------


def _fold(
    items: Iterable[Occurrence | Skipped],
    features: Callable[[Snapshot], dict],
    claims: dict[str, ActionClaims],
    checker: Checker,
    limit: int,
    progress: Progress | None,
) -> tuple[dict[str, ActionReport], Counter]:
    reports = {name: ActionReport(name) for name in sorted(claims)}
    unknown: Counter = Counter()
    for i, item in enumerate(items, start=1):
        if progress is not None and i % 256 == 0:
            progress.advance(256)
        act = item.action
        report = reports.get(act.name)
        if report is None:
            unknown[act.name] += 1
            continue
        report.seen += 1
        if isinstance(item, Skipped):
            report.skipped += 1
            continue
        action = claims[act.name]
        if report.pending is None:
            report.pending = set(coverable(action))
        found = checker.examine(action, features(item.pre), features(item.post), act.params, report.pending)
        report.tested += 1
        if found.checked:
            report.pending -= found.checked
        if found.present:
            report.present |= found.present
        for r in found.narrowed:
            key = (r.feature, candidate_text(r.candidate))  # type: ignore[arg-type]
            entry = report.narrowed.get(key)
            if entry is None:
                report.narrowed[key] = [1, Failure(act.name, r, act.episode, act.time, act.params, act.pos)]
            else:
                entry[0] += 1
        if found.unexplained:
            _unexplained(report, found.unexplained, checker, item, features)
        if found.outside:
            report.outside += 1
            if report.outside_first is None:
                pre = features(item.pre)
                r = Refutation("requires", REGION_REASON, tests=found.outside,
                               values=region_values(found.outside, lift(pre, act.params) if checker.lift else pre))
                report.outside_first = Failure(act.name, r, act.episode, act.time, act.params, act.pos)
        refuted = found.refutations
        if not refuted:
            report.consistent += 1
            continue
        report.failed.update({r.claim for r in refuted})
        report.refutations += len(refuted)
        for r in refuted[: max(0, limit - len(report.failures))]:
            report.failures.append(Failure(act.name, r, act.episode, act.time, act.params, act.pos))
    return reports, unknown


def _unexplained(report: ActionReport, unexplained, checker: Checker, item: Occurrence, features) -> None:
    """Count each unexplained effect; the first of a feature keeps its values and place."""
    act = item.action
    pre = post = None
    for f in unexplained:
        entry = report.unexplained.get(f)
        if entry is not None:
            entry[0] += 1
            continue
        if pre is None:
            pre, post = features(item.pre), features(item.post)
            if checker.lift:
                pre, post = lift(pre, act.params), lift(post, act.params)
        before, after = pre.get(f), post.get(f)
        why = "appeared" if before is None else "disappeared" if after is None else "changed"
        r = Refutation("unexplained", f"{why}; the theory says nothing about it", f, before=before, after=after)
        report.unexplained[f] = [1, Failure(act.name, r, act.episode, act.time, act.params, act.pos)]


def _input_bytes(files: Sequence[str]) -> int:
    return sum(os.path.getsize(f) for f in files if os.path.isfile(f))


def _stream(files, bk, claims, checker, limit, progress):
    declared = {k: v[0] for k, v in bk.keys.items()}

    def once(watch):
        watch.strict = True
        facts = merged_facts(files, bk.types, watch)
        items = pair_stream(facts, snapshot_check(watch.keys))
        return _fold(items, FeatureCache(watch.keys), claims, checker, limit, progress)

    try:
        return once(peek(files, bk.types, declared))
    except KeysChanged:
        return once(survey(files, bk.types, declared))


def check_theory(
    theory_file: str,
    files: Iterable[str],
    bk_files: Sequence[str] = (),
    use_std: bool = True,
    options: TheoryTestOptions = TheoryTestOptions(),
    progress: Progress | None = None,
    stream: bool | None = None,
    loaded: "tuple[Theory | None, BackgroundKnowledge | None, Log | None]" = (None, None, None),
) -> TheoryTestReport:
    """Check ``theory_file`` against the logs; raises :class:`EvoltError` on bad input.

    ``stream``: True streams (falling back to memory, with a note, when the
    logs are not sorted), False never streams, None streams logs larger than
    :data:`~evolt_cli.logs.stream.STREAM_ABOVE_BYTES`.  ``loaded``: the theory,
    the background knowledge and the log already in memory (the public API's
    callers); each one given is not read again, and ``theory_file`` only names it.
    """
    files = tuple(files)
    theory = loaded[0] or read_theory_file(theory_file)
    bk = loaded[1] or load_bk(list(bk_files), use_std=use_std)
    tol = Tolerance(
        theory.atol if options.atol is None else options.atol,
        theory.rtol if options.rtol is None else options.rtol,
    )
    lifted = theory.lift if options.lift is None else options.lift
    checker = Checker(bk, tol, options.max_steps, lifted)
    claims = action_claims(theory, bk, checker, str(theory_file))
    notes = list(bk.notes)
    if theory.bk and tuple(theory.bk) != tuple(bk.files):
        notes.append(f"the theory was learned with bk: {' '.join(theory.bk)}; this test loads: {' '.join(bk.files) or 'none'}")
    folded = None
    log = loaded[2]
    if log is not None:
        files = log.files
        folded = _fold(pair_actions(log), log.features, claims, checker, options.limit, progress)
    elif stream or (stream is None and _input_bytes(files) > STREAM_ABOVE_BYTES):
        try:
            if progress is not None:
                progress.stage("testing (streaming)", None)
            folded = _stream(files, bk, claims, checker, options.limit, progress)
            relocate(folded[0])
        except NotStreamable as why:
            checker = Checker(bk, tol, options.max_steps, lifted)
            notes.append(f"tested in memory, not streaming: {why}")
            folded = None
    if folded is None:
        if progress is not None:
            progress.stage("reading logs", None)
        log = read_logs(files, bk.types, {k: v[0] for k, v in bk.keys.items()})
        if progress is not None:
            progress.stage("testing", len(log.actions))
        folded = _fold(pair_actions(log), log.features, claims, checker, options.limit, progress)
    reports, unknown = folded
    return TheoryTestReport(
        theory=str(theory_file),
        inputs=tuple(sorted(files)),
        bk=tuple(bk.files),
        tolerance=tol,
        min_accuracy=options.min_accuracy,
        limit=options.limit,
        actions=tuple(reports[n] for n in sorted(reports)),
        unknown=tuple(sorted(unknown.items())),
        notes=notes,
        warnings=list(checker.engine.warnings),
        strict=options.strict,
        allow_unchecked=options.allow_unchecked,
        allow_unexplained=options.allow_unexplained,
    )


# -- locating streamed failures ---------------------------------------------------


def relocate(reports: dict[str, ActionReport]) -> None:
    """Give streamed failures the true ``file:line:col`` of their action facts (:mod:`~evolt_cli.tasks.relocate`).

    The kept failures, the first counter-example of each narrowed candidate,
    the first occurrence of each unexplained effect and the first pre-state
    outside the numeric region.
    """
    def key(f: Failure) -> tuple:
        return (f.pos.file, f.episode, quote_atom(f.action), float(f.time))  # type: ignore[union-attr]

    kept = [f for r in reports.values() for f in _kept(r) if f.pos is not None]
    found = action_positions({key(f) for f in kept})
    for r in reports.values():
        r.failures = [replace(f, pos=found.get(key(f))) if f.pos else f for f in r.failures]
        for entries in (r.narrowed, r.unexplained):
            for entry in entries.values():
                if entry[1].pos is not None:
                    entry[1] = replace(entry[1], pos=found.get(key(entry[1])))
        if r.outside_first is not None and r.outside_first.pos is not None:
            r.outside_first = replace(r.outside_first, pos=found.get(key(r.outside_first)))


def _kept(r: ActionReport) -> list[Failure]:
    first = [r.outside_first] if r.outside_first is not None else []
    return r.failures + [e[1] for e in r.narrowed.values()] + [e[1] for e in r.unexplained.values()] + first
