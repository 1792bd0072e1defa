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

JSON (:func:`report_to_json`, keys sorted, 2-space indent, newline at the end)::

    {
      "format": "evolt-test", "version": 1,
      "theory": "theory.pl", "inputs": ["logs/a.pl"], "bk": ["bk/std.pl", "bk/robot.pl"],
      "atol": 1e-09, "rtol": 1e-09, "min_accuracy": 1.0,
      "tested": 9, "consistent": 8, "skipped": 0, "unknown": 1,
      "accuracy": 0.888888889,               # null when nothing was tested
      "passed": false,
      "actions": [{
        "name": "move_forward", "seen": 5, "tested": 5, "consistent": 4, "skipped": 0,
        "failed": {"changes": 0, "adds": 0, "deletes": 0, "preserves": 0,
                   "relation": 1, "when": 0, "requires": 0},   # occurrences refuting each kind
        "refutations": 2,                    # claims refuted, all occurrences
        "failures": [{                       # the first `limit` refutations
          "claim": "relation", "reason": "not proved",
          "feature": {"text": "r_pos", "term": {"atom": "r_pos"}},      # or null
          "candidate": {"text": "where(travel_x(...), ['C' = 2])", "relation": "travel_x/3",
                        "param": 1, "head": TERM, "constants": {"C": 2}},   # or null
          "tests": [{"text": "front \\\\= wall", "term": TERM}],         # when / requires
          "before": VALUE, "after": VALUE,   # null when absent or not about a feature
          "params": [VALUE, ...],
          "episode": "default", "time": 40,
          "location": {"file": "logs/a.pl", "line": 5, "column": 1}    # the action fact; or null
        }]
      }],
      "unknown_actions": [{"name": "dance", "count": 1}],
      "notes": ["..."], "warnings": ["file:line:col: message"]
    }

``VALUE`` is ``{"type": "pos", "text": "[9, 14]", "value": TERM}``; ``TERM`` is
structured: a number as a JSON number, an atom as ``{"atom": name}``, a
proper list as an array, a variable as ``{"var": name}``, any other compound
as ``{"functor": name, "args": [TERM, ...]}``.
"""

from __future__ import annotations

import json
import os
import re
from collections import Counter
from dataclasses import dataclass, field, replace
from typing import Callable, Iterable, Sequence

from .. import defaults as D
from ..errors import DataError, EvoltError, Pos
from ..sld.constants import is_binding
from ..knowledge.bk import BackgroundKnowledge, load_bk
from ..sld.tolerance import Tolerance
from ..knowledge.types import Value
from ..logs.read import DEFAULT_EPISODE, FeatureCache, Log, Snapshot, read_logs
from ..logs.stream import STREAM_ABOVE_BYTES, KeysChanged, NotStreamable, merged_facts, peek, snapshot_check, survey
from ..pipeline.hypotheses import Hypothesis
from ..pipeline.occurrences import Occurrence, Skipped, pair_actions, pair_stream
from ..syntax.parser import parse_text
from ..syntax.printer import quote_atom, term_to_text
from ..syntax.terms import Atom, Num, Struct, Term, Var, list_items
from ..theory import ActionTheory, Candidate, Theory, candidate_text, feature_text, read_theory_file
from .claims import CLAIMS, ActionClaims, Checker, Refutation, as_test, condition_of, is_test
from .learn import Progress

JSON_VERSION = 1
DEFAULT_LIMIT = D.LIMIT


@dataclass(frozen=True)
class TheoryTestOptions:
    atol: float | None = None  # None: the theory's own tolerance
    rtol: float | None = None
    max_steps: int = D.MAX_STEPS
    min_accuracy: float = D.MIN_ACCURACY
    limit: int = DEFAULT_LIMIT  # failures kept per action
    lift: bool | None = None  # None: as the theory was learned (its header; docs/logs.md#features-named-by-an-actions-parameters-lifted-ids)


@dataclass(frozen=True, slots=True)
class Failure:
    """A refuted claim and the occurrence that refuted it."""

    action: str
    refutation: Refutation
    episode: str
    time: int | float
    params: tuple[Value, ...]
    pos: Pos | None


@dataclass
class ActionReport:
    name: str
    seen: int = 0
    tested: int = 0
    consistent: int = 0
    skipped: int = 0
    failed: Counter = field(default_factory=Counter)  # claim kind -> occurrences refuting it
    refutations: int = 0
    failures: list[Failure] = field(default_factory=list)


@dataclass
class TheoryTestReport:
    theory: str
    inputs: tuple[str, ...]
    bk: tuple[str, ...]
    tolerance: Tolerance
    min_accuracy: float
    limit: int
    actions: tuple[ActionReport, ...]
    unknown: tuple[tuple[str, int], ...]
    notes: list[str] = field(default_factory=list)
    warnings: list[EvoltError] = field(default_factory=list)

    @property
    def tested(self) -> int:
        return sum(a.tested for a in self.actions)

    @property
    def consistent(self) -> int:
        return sum(a.consistent for a in self.actions)

    @property
    def skipped(self) -> int:
        return sum(a.skipped for a in self.actions)

    @property
    def accuracy(self) -> float | None:
        return self.consistent / self.tested if self.tested else None

    @property
    def passed(self) -> bool:
        """Consistent fraction >= min_accuracy; nothing tested passes only at 0."""
        if not self.tested:
            return self.min_accuracy <= 0
        return self.consistent >= self.min_accuracy * self.tested - 1e-9


# -- the theory's claims, mapped onto the BK ---------------------------------------

_PARAM_VAR = re.compile(r"P([1-9][0-9]*)\Z")


def _where(term: Term | None, theory_file: str) -> Pos:
    pos = getattr(term, "pos", None)
    return pos if pos is not None else Pos(theory_file, 0, 0)


def _bk_hint(theory: Theory, bk: BackgroundKnowledge) -> str:
    learned = " ".join(theory.bk) or "unknown"
    return f"pass the background knowledge the theory was learned with (its header says: {learned}); loaded: {' '.join(bk.files) or 'none'}"


def _param_of(candidate: Candidate, action: ActionTheory, theory_file: str) -> int:
    head = candidate.head
    assert isinstance(head, Struct)
    if len(head.args) != 3:
        return 0
    slot = head.args[1]
    if isinstance(slot, Struct) and slot.name == ":" and len(slot.args) == 2 and isinstance(slot.args[0], Var):
        m = _PARAM_VAR.match(slot.args[0].name)
        if m and 1 <= int(m[1]) <= len(action.params):
            return int(m[1])
    raise DataError(
        f"candidate {candidate_text(candidate)} of {action.name} has no parameter P1..P{len(action.params)} "
        "in its second argument",
        _where(slot, theory_file),
        "an arity-3 candidate names the action parameter it uses as Pi:type",
    )


def _hypothesis(feature: Term, candidate: Candidate, action: ActionTheory, theory: Theory, bk, theory_file: str):
    head = candidate.head
    assert isinstance(head, Struct)
    key = (head.name, len(head.args))
    if key not in bk.candidates:
        what = (
            "is defined by the background knowledge but is not a candidate relation (a head argument is untyped)"
            if key in bk.predicates
            else "is not defined by the background knowledge"
        )
        raise DataError(f"relation {key[0]}/{key[1]} of action {action.name} {what}", _where(head, theory_file), _bk_hint(theory, bk))
    return Hypothesis(feature, key, _param_of(candidate, action, theory_file), tuple(sorted(candidate.constants)))


def _check_test(test: Term, action: ActionTheory, checker: Checker, theory_file: str) -> None:
    if not is_test(test):
        raise DataError(
            f"{term_to_text(test)} in the tests of action {action.name} is not a test",
            _where(test, theory_file),
            "a test is F = V, F \\= V, F >= V, F =< V, present(F), absent(F), R(F) or \\+ R(F); F may be param(I)",
        )
    name = condition_of(test)
    if name is not None and name not in checker.conditions:
        raise DataError(
            f"condition {name}/1 in the tests of action {action.name} is not a condition relation of the "
            "background knowledge",
            _where(test, theory_file),
            "a condition relation has arity 1 and a typed head, like clear_ahead(P:pos) :- ...",
        )


def action_claims(theory: Theory, bk: BackgroundKnowledge, checker: Checker, theory_file: str) -> dict[str, ActionClaims]:
    """Every action's claims, candidates mapped to (relation, parameter); raises on a missing relation."""
    out = {}
    for action in theory.actions:
        relations = tuple(
            (f, tuple((c, _hypothesis(f, c, action, theory, bk, theory_file)) for c in cands))
            for f, cands in action.relations
        )
        when = tuple((f, tuple(as_test(t) for t in tests)) for f, tests in getattr(action, "when", ()))
        requires = tuple(as_test(t) for t in getattr(action, "requires", ()))
        for test in requires + tuple(t for _, tests in when for t in tests):
            _check_test(test, action, checker, theory_file)
        every = theory.refine == "intersect"  # under `changed`, adds/deletes mean "at least once"
        adds, deletes = (action.adds, action.deletes) if every else ((), ())
        out[action.name] = ActionClaims(action, relations, when, requires, adds, deletes)
    return out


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
        refuted = checker.check(claims[act.name], features(item.pre), features(item.post), act.params)
        report.tested += 1
        if not refuted:
            report.consistent += 1
            continue
        report.failed.update({r.claim for r in refuted})
        report.refutations += len(refuted)
        for r in refuted[: max(0, limit - len(report.failures))]:
            report.failures.append(Failure(act.name, r, act.episode, act.time, act.params, act.pos))
    return reports, unknown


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
    )


# -- locating streamed failures ---------------------------------------------------

_ACTION_LINE = re.compile(r"(\s*)action\(\s*('(?:[^'\\]|\\.)*'|[^,\s]+)\s*,\s*([^,\s]+)\s*,")
_EPISODE_LINE = re.compile(r"\s*episode\(\s*(.*?)\s*\)\s*\.")


def _time_of(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def _episode_id(line: str, written: str) -> str:
    """The episode id as the reader names it (the marker's argument, printed)."""
    try:
        return term_to_text(parse_text(line, "<episode>")[0].args[0])  # type: ignore[union-attr]
    except (EvoltError, IndexError, AttributeError):
        return written


def relocate(reports: dict[str, ActionReport]) -> None:
    """Give streamed failures the true ``file:line:col`` of their action facts.

    Streamed positions count lines from the start of a chunk.  One scan of
    each file that holds a kept failure finds the line of the fact by
    episode, name and time (facts written on one line, as loggers write
    them); a fact not found keeps no position rather than a wrong one.
    """
    wanted = {
        (f.pos.file, f.episode, quote_atom(f.action), float(f.time))
        for r in reports.values()
        for f in r.failures
        if f.pos is not None
    }
    found: dict[tuple, Pos] = {}
    for path in sorted({w[0] for w in wanted}):
        episode = DEFAULT_EPISODE
        with open(path, encoding="utf-8") as fh:
            for number, line in enumerate(fh, start=1):
                if m := _EPISODE_LINE.match(line):
                    episode = _episode_id(line, m[1])
                elif m := _ACTION_LINE.match(line):
                    key = (path, episode, m[2], _time_of(m[3]))
                    if key in wanted and key not in found:
                        found[key] = Pos(path, number, len(m[1]) + 1)
    for r in reports.values():
        r.failures = [
            replace(f, pos=found.get((f.pos.file, f.episode, quote_atom(f.action), float(f.time)))) if f.pos else f
            for f in r.failures
        ]


# -- JSON ---------------------------------------------------------------------------


def term_json(term: Term):
    """A term as structured JSON data (module docs)."""
    if isinstance(term, Num):
        return term.value
    if isinstance(term, Atom):
        return {"atom": term.name}
    if isinstance(term, Var):
        return {"var": term.name}
    items = list_items(term)
    if items is not None:
        return [term_json(t) for t in items]
    return {"functor": term.name, "args": [term_json(a) for a in term.args]}


def value_json(value: Value | None):
    if value is None:
        return None
    return {"type": value.type, "text": term_to_text(value.term), "value": term_json(value.term)}


def _failure_json(f: Failure) -> dict:
    r = f.refutation
    candidate = None
    if r.candidate is not None and r.hypothesis is not None:
        name, arity = r.hypothesis.relation
        candidate = {
            "text": candidate_text(r.candidate),
            "relation": f"{name}/{arity}",
            "param": r.hypothesis.param,
            "head": term_json(r.candidate.head),
            "constants": {n: v for n, v in r.candidate.constants if not is_binding(v)},
            "bindings": {n: term_json(v) for n, v in r.candidate.constants if is_binding(v)},
        }
    return {
        "claim": r.claim,
        "reason": r.reason,
        "feature": None if r.feature is None else {"text": feature_text(r.feature), "term": term_json(r.feature)},
        "candidate": candidate,
        "tests": [{"text": term_to_text(t), "term": term_json(t)} for t in r.tests],
        "before": value_json(r.before),
        "after": value_json(r.after),
        "params": [value_json(v) for v in f.params],
        "episode": f.episode,
        "time": f.time,
        "location": None if f.pos is None else {"file": f.pos.file, "line": f.pos.line, "column": f.pos.column},
    }


def _action_json(a: ActionReport) -> dict:
    return {
        "name": a.name,
        "seen": a.seen,
        "tested": a.tested,
        "consistent": a.consistent,
        "skipped": a.skipped,
        "failed": {k: a.failed.get(k, 0) for k in CLAIMS},
        "refutations": a.refutations,
        "failures": [_failure_json(f) for f in a.failures],
    }


def report_to_json(report: TheoryTestReport) -> str:
    """The report as JSON (schema in the module docs)."""
    accuracy = report.accuracy
    document = {
        "format": "evolt-test",
        "version": JSON_VERSION,
        "theory": report.theory,
        "inputs": list(report.inputs),
        "bk": list(report.bk),
        "atol": report.tolerance.atol,
        "rtol": report.tolerance.rtol,
        "min_accuracy": report.min_accuracy,
        "tested": report.tested,
        "consistent": report.consistent,
        "skipped": report.skipped,
        "unknown": sum(n for _, n in report.unknown),
        "accuracy": None if accuracy is None else round(accuracy, 9),
        "passed": report.passed,
        "actions": [_action_json(a) for a in report.actions],
        "unknown_actions": [{"name": n, "count": c} for n, c in report.unknown],
        "notes": list(report.notes),
        "warnings": [str(w) for w in report.warnings],
    }
    return json.dumps(document, sort_keys=True, indent=2, allow_nan=False) + "\n"
