"""The functions of the public API (docs/api.md), one per task.

Every function takes what a notebook has at hand (:mod:`.inputs` says what
and reads it) and returns a result object (:mod:`evolt_cli.api.results`) or
a :class:`~evolt_cli.theory.Theory`; bad input raises a located
:class:`~evolt_cli.errors.EvoltError`.  The CLI calls these same functions
and only prints what they return, so a theory learned here is byte for byte
the one ``evolt learn`` writes.
"""

from __future__ import annotations

import dataclasses
import functools
import os
import warnings
from typing import TYPE_CHECKING, Iterable, Sequence

from .. import defaults as D
from ..errors import EvoltError, UsageError
from .inputs import BK, Logs, Path, TheorySource, label_of, load_bk, located, paths_of, read_input, read_theory

if TYPE_CHECKING:
    from ..pipeline.settings import LearnOptions
    from ..tasks.learn import Progress
    from ..theory import Theory
    from .results import BKListing, CheckReport, Explanation, LearnReport, ReportPage, TestReport, TheoryDiff


class EvoltWarning(UserWarning):
    """A warning of a learning run (the CLI prints it as ``warning: ...``), raised through :mod:`warnings`."""


def learn_options(like: TheorySource | None = None, **given) -> LearnOptions:
    """The options of a learning run: those given (not ``None``) win over ``like``'s header, then the defaults.

    ``given`` are ``refine``, ``min_support``, ``atol``, ``rtol``,
    ``max_steps``, ``conditions``, ``max_tests``, ``precondition_degree`` and ``lift``
    (:mod:`evolt_cli.defaults`); ``max_tests`` and ``precondition_degree`` imply ``conditions``.

    Args:
        like: a theory (path, text or :class:`Theory`) whose header gives the options not given.
        given: the options by name; ``None`` means not given.

    Raises:
        TypeError: an option this function does not know.
        UsageError: ``min_support`` out of (0, 1], or below 1 without ``refine="changed"``.
    """
    from ..pipeline.settings import LearnOptions

    base = dict(refine=D.REFINE, min_support=D.MIN_SUPPORT, atol=D.ATOL, rtol=D.RTOL, max_steps=D.MAX_STEPS,
                conditions=D.CONDITIONS, max_tests=D.MAX_TESTS, precondition_degree=D.PRECONDITION_DEGREE, lift=D.LIFT)
    unknown = set(given) - set(base)
    if unknown:
        raise TypeError(f"unknown learning option(s): {', '.join(sorted(unknown))}")
    if like is not None:
        theory = read_theory(like)
        base.update(refine=theory.refine, min_support=theory.min_support, atol=theory.atol, rtol=theory.rtol,
                    lift=theory.lift)
        if theory.max_steps:
            base["max_steps"] = theory.max_steps
        if theory.max_tests is not None:
            base.update(conditions=True, max_tests=theory.max_tests)
        if theory.precondition_degree is not None:
            base.update(precondition_degree=theory.precondition_degree)
    for says in ("max_tests", "precondition_degree"):
        if given.get(says) is not None and given.get("conditions") is None:
            given["conditions"] = True  # max_tests and precondition_degree say conditions
    if given.get("refine") == "intersect" and given.get("min_support") is None:
        base["min_support"] = D.MIN_SUPPORT
    values = {k: (given[k] if given.get(k) is not None else v) for k, v in base.items()}
    if not 0 < values["min_support"] <= 1:
        raise UsageError(f"--min-support must be in (0, 1], not {values['min_support']}")
    if values["min_support"] < 1 and values["refine"] != "changed":
        raise UsageError("--min-support below 1 needs --refine changed",
                         hint="add --refine changed, or leave --min-support out")
    return LearnOptions(**values)


def learn_report(
    logs: Logs,
    bk: BK = (),
    *,
    std: bool = True,
    options: LearnOptions | None = None,
    jobs: int = D.JOBS,
    dask: str | None = None,
    stream: bool | None = None,
    progress: Progress | None = None,
    inputs: Sequence[str] | None = None,
    **settings,
) -> LearnReport:
    """Learn a theory and report on the run (what ``evolt learn`` prints beside the theory).

    Takes the arguments of :func:`learn`; ``options`` (from :func:`learn_options`)
    replaces the individual settings.  Warnings are in the report, not raised.
    Args:
        logs: as for :func:`learn`.
        bk: as for :func:`learn`.
        std: load ``bk/std.pl`` first.
        options: a :class:`LearnOptions` from :func:`learn_options` (explicit
            options, then a ``like`` theory's header, then the defaults).
        jobs: worker processes.
        dask: the address of a Dask scheduler.
        stream: True streams the log files with bounded memory, False never
            does, ``None`` (the default) streams large ones.
        progress: told the stages and the occurrences done (the CLI's bar).
        inputs: the names the header records as inputs.
        settings: learn's settings by name (``refine="changed"``), instead of ``options``.

    Raises:
        TypeError: both ``options`` and settings, or an unknown setting.
        ParseError, DataError, BKError, UsageError, ErrorList: as for :func:`learn`.
    """
    from ..tasks.learn import learn as learn_files
    from ..tasks.learn import learn_from_log
    from .results import LearnReport

    if options is None:
        options = learn_options(**settings)
    elif settings:
        raise TypeError("give either options= or the individual settings, not both")
    runner = None
    if dask:
        from ..run.cluster import dask_runner, dask_workers

        runner = dask_runner(dask)
        jobs = max(jobs, dask_workers(dask))
    paths = None if not isinstance(bk, (str, os.PathLike, list, tuple)) else paths_of(bk)
    log_paths = paths_of(logs) if isinstance(logs, (str, os.PathLike, list, tuple)) else None
    if paths is not None and log_paths is not None:  # as the CLI: streaming, --jobs shares and Dask need files
        kwargs = dict(bk_files=paths, use_std=std, options=options, progress=progress, stream=stream)
        if jobs > 1:
            kwargs["jobs"] = jobs
        if runner is not None:
            kwargs["runner"] = runner
        result = located(lambda: learn_files(log_paths, **kwargs), log_paths)
    else:
        knowledge = load_bk(bk, std=std)
        _, log = read_input(logs, knowledge)
        result = learn_from_log(log, knowledge, options, progress, jobs)
    theory = result.theory
    if inputs is not None:
        theory = dataclasses.replace(theory, inputs=tuple(sorted(inputs)))
    return LearnReport(theory, result.summary, tuple(result.inferred_keys), tuple(result.notes),
                       tuple(result.warnings))


def learn(
    logs: Logs,
    bk: BK = (),
    *,
    std: bool = True,
    refine: str = D.REFINE,
    min_support: float = D.MIN_SUPPORT,
    atol: float = D.ATOL,
    rtol: float = D.RTOL,
    max_steps: int = D.MAX_STEPS,
    conditions: bool = D.CONDITIONS,
    max_tests: int = D.MAX_TESTS,
    precondition_degree: int = D.PRECONDITION_DEGREE,
    lift: bool = D.LIFT,
    jobs: int = D.JOBS,
    dask: str | None = None,
    inputs: Sequence[str] | None = None,
) -> Theory:
    """Learn a theory for every action in the logs (``evolt learn``).

    Args:
        logs: log files, a :class:`Log` from :func:`read_logs`, or ``state_spec``/``action``
            terms in memory (module docs).
        bk: background knowledge files, or what :func:`load_bk` returned.
        std: load ``bk/std.pl`` first.
        refine: ``"intersect"`` or ``"changed"`` (docs/refinement.md).
        min_support: with ``refine="changed"``, the share of changes a candidate must explain.
        atol: absolute tolerance (docs/refinement.md#tolerance).
        rtol: relative tolerance.
        max_steps: resolution steps per proof (docs/background-knowledge.md#step-limit-and-errors).
        conditions: also learn when sometimes-effects happen (docs/conditions.md).
        max_tests: with ``conditions``, tests per condition at most.
        precondition_degree: with ``conditions``, 2 adds every product of two numeric features to the
            safe numeric region (docs/conditions.md#the-safe-numeric-region).
        lift: name features keyed by object parameters through them
            (docs/logs.md#features-named-by-an-actions-parameters-lifted-ids).
        jobs: worker processes (the theory is the same for any number).
        dask: the address of a Dask scheduler to learn on.
        inputs: the names the theory's header records as its inputs (default:
            the log files; none for data in memory).

    Returns:
        The :class:`Theory`; ``theory.to_prolog()`` is what ``evolt learn`` prints.
        The run's warnings are issued as :class:`EvoltWarning` (module :mod:`warnings`).

    Raises:
        ParseError: a file is not Prolog syntax or cannot be read.
        DataError: the logs are inconsistent (types, keys, time stamps).
        BKError: the background knowledge is malformed.
        UsageError: contradictory options (``min_support`` below 1 without ``refine="changed"``).
        ErrorList: several errors at once (``.errors``), each located.
    """
    report = learn_report(logs, bk, std=std, jobs=jobs, dask=dask, inputs=inputs, refine=refine, min_support=min_support,
                          atol=atol, rtol=rtol, max_steps=max_steps, conditions=conditions or None,
                          max_tests=max_tests if conditions else None,
                          precondition_degree=precondition_degree if conditions else None, lift=lift)
    for warning in report.warnings:
        warnings.warn(str(warning), EvoltWarning, stacklevel=2)
    return report.theory


def test(
    theory: TheorySource,
    logs: Logs,
    bk: BK = (),
    *,
    std: bool = True,
    atol: float | None = None,
    rtol: float | None = None,
    max_steps: int = D.MAX_STEPS,
    min_accuracy: float = D.MIN_ACCURACY,
    limit: int | None = D.LIMIT,
    lift: bool | None = None,
    strict: bool = False, allow_unchecked: bool = False, allow_unexplained: bool = False,
    stream: bool | None = None,
    progress: Progress | None = None,
) -> TestReport:
    """Check a theory against logs (``evolt test``): every occurrence confirms or refutes its claims.

    Args:
        theory: a :class:`Theory`, a theory file, or its text.
        logs: as for :func:`learn`.
        bk: the background knowledge the theory was learned with.
        std: load ``bk/std.pl`` first.
        atol, rtol: absolute and relative tolerance (``None``: the theory's own).
        max_steps: resolution steps per proof.
        min_accuracy: the report passes when at least this share of tested occurrences is consistent.
        limit: failures kept per action (``None``: all).
        lift: lifted feature ids (``None``: as the theory was learned).
        strict, allow_unchecked, allow_unexplained: fail on narrowed candidates; pass despite unchecked claims, unexplained effects.

    Raises:
        UsageError: ``min_accuracy`` outside [0, 1].
        ParseError, DataError, BKError, ErrorList: bad theory, logs or BK, located.
    """
    import sys

    from ..tasks.tester import TheoryTestOptions, check_theory
    from .results import TestReport

    if not 0 <= min_accuracy <= 1:
        raise UsageError(f"--min-accuracy must be in [0, 1], not {min_accuracy}")
    options = TheoryTestOptions(atol, rtol, max_steps, min_accuracy, limit or sys.maxsize, lift, strict, allow_unchecked, allow_unexplained)
    loaded_theory = read_theory(theory)
    label = label_of(theory, "<theory>")
    knowledge = load_bk(bk, std=std)
    paths = paths_of(logs) if isinstance(logs, (str, os.PathLike, list, tuple)) else None
    if paths is not None:
        report = located(lambda: check_theory(label, paths, options=options, progress=progress, stream=stream,
                                               loaded=(loaded_theory, knowledge, None)), paths)
    else:
        _, log = read_input(logs, knowledge)
        report = check_theory(label, (), options=options, progress=progress, loaded=(loaded_theory, knowledge, log))
    return TestReport(report, page=functools.partial(_page, theory, logs, bk, std, None))


test.__test__ = False  # type: ignore[attr-defined]  # pytest: a function named test, not a test


def diff(
    old: TheorySource,
    new: TheorySource,
    *,
    atol: float = D.ATOL,
    rtol: float = D.RTOL,
    ignore_counts: bool = False,
) -> TheoryDiff:
    """Compare two theories by meaning (``evolt diff``); ``.equal`` tells whether they mean the same.

    Args:
        old: a :class:`Theory`, a theory file (Prolog or JSON) or its text.
        new: the same, for the other side.
        atol: absolute tolerance for constants.
        rtol: relative tolerance for constants.
        ignore_counts: leave the occurrence counts (used, seen, effect support) out.

    Raises:
        ParseError, DataError: a theory cannot be read.
    """
    from ..sld.tolerance import Tolerance
    from ..tasks.diff import diff_theories
    from .results import TheoryDiff

    a, b = read_theory(old), read_theory(new)
    return TheoryDiff(diff_theories(a, b, Tolerance(atol, rtol), label_of(old, "old"), label_of(new, "new"),
                                    ignore_counts))


def explain(
    action: str,
    logs: Logs,
    bk: BK = (),
    *,
    std: bool = True,
    options: LearnOptions | None = None,
    limit: int | None = D.LIMIT,
    features: Sequence[str] = (),
    **settings,
) -> Explanation:
    """Replay the learning of one action (``evolt explain``), occurrence by occurrence.

    Args:
        action: the action's name.
        logs: as for :func:`learn`.
        bk: as for :func:`learn`.
        std: load ``bk/std.pl`` first.
        options: from :func:`learn_options`; or give learn's settings (``refine=...``) by name.
        limit: occurrences kept in the story (``None``: all); the counts cover every one.
        features: tell the story of these features only, as the theory prints them (empty: all).

    Raises:
        UsageError: no such action in the logs; a feature the story never mentions.
        ParseError, DataError, BKError, ErrorList: bad logs or BK, located.
    """
    from ..tasks.explain import explain_action
    from .results import Explanation

    if options is None:
        options = learn_options(**settings)
    knowledge = load_bk(bk, std=std)
    paths, log = read_input(logs, knowledge)
    story = located(lambda: explain_action(action, paths or (), options=options,
                                           limit=None if features else limit, loaded=(knowledge, log)), paths or ())
    if features:
        from ..tasks.explain_filter import only_features

        story = only_features(story, features, limit)
    return Explanation(story, page=functools.partial(_page, None, logs, bk, std, options, actions=(action,), features=features))


def report(
    theory: TheorySource,
    logs: Logs,
    bk: BK = (),
    *,
    std: bool = True,
    actions: Sequence[str] = (),
    features: Sequence[str] = (),
    max_points: int = D.REPORT_MAX_POINTS,
    limit: int | None = D.REPORT_LIMIT,
) -> ReportPage:
    """A theory and its test on logs, as one HTML page (``evolt report``); ``to_html()`` writes it.

    Args:
        theory: a :class:`Theory`, a theory file, or its text.
        logs: as for :func:`learn`.
        bk: the background knowledge the theory was learned with.
        std: load ``bk/std.pl`` first.
        actions: show only these actions (empty: all).
        features: show only these features, as the theory prints them (empty: all).
        max_points: occurrences plotted per numeric effect before every k-th is sampled.
        limit: refutations kept per action (``None``: all); the counts cover every one.

    Raises:
        UsageError: an action or feature the theory does not have; matplotlib missing (``evolt[report]``).
        ParseError, DataError, BKError, ErrorList: bad theory, logs or BK, located; logs with none of the
            theory's actions.
    """
    import sys

    from ..reports.plots import require
    from ..tasks.report import build_report
    from .results import ReportPage

    require()  # the extra is missing: say so before any work
    loaded_theory = read_theory(theory)
    label = label_of(theory, "<theory>")
    knowledge = load_bk(bk, std=std)
    paths, log = read_input(logs, knowledge)
    built = located(lambda: build_report(label, paths or (), actions=actions, features=features,
                                          max_points=max_points, limit=limit or sys.maxsize,
                                          loaded=(loaded_theory, knowledge, log)), paths or ())
    return ReportPage(built)


def _page(theory, logs, bk, std: bool, options, **page_options) -> ReportPage:
    """The :func:`report` page of a test's or an explanation's inputs (theory None: learned with ``options``)."""
    if theory is None:
        theory = learn_report(logs, bk, std=std, options=options).theory
    return report(theory, logs, bk, std=std, **page_options)


def check(logs: Logs, bk: BK = (), *, std: bool = True) -> CheckReport:
    """Validate logs and background knowledge without learning (``evolt check``).

    Errors are returned in the report (``.errors``, ``.ok``), not raised:
    a check reports every problem of every file.  Warnings name what
    learning would silently ignore (docs/commands.md#evolt-check).

    Args:
        logs: log files (a path or paths).
        bk: background knowledge files.
        std: load ``bk/std.pl`` first.

    Raises:
        UsageError: logs or bk that are not paths (a check reads files).
    """
    from ..errors import flatten
    from ..tasks.check import check_all
    from .results import CheckReport

    paths = paths_of(logs)
    bk_paths = paths_of(bk)
    if paths is None or bk_paths is None:
        raise UsageError("check reads files: give the logs and the bk as paths")
    try:
        report = check_all(paths, bk_paths, use_std=std)
    except EvoltError as err:
        return CheckReport(tuple(flatten(err)), (), "")
    return CheckReport((), tuple(report.warnings), report.summary)


def list_bk(bk: BK = (), *, std: bool = True) -> BKListing:
    """The loaded background knowledge, grouped as ``evolt bk`` lists it.

    Candidate relations (typed heads of arity 2 or 3), condition relations
    (docs/background-knowledge.md#condition-relations) and helpers, each with
    its declared types, its place and its first clause.

    Args:
        bk: background knowledge files, or what :func:`load_bk` returned.
        std: load ``bk/std.pl`` first.

    Raises:
        ParseError, BKError, ErrorList: the background knowledge cannot be loaded.
    """
    from ..pipeline.conditions import condition_relations
    from ..syntax.printer import term_to_text
    from ..syntax.terms import Atom, Struct, is_typed
    from .results import BKListing, Relation

    knowledge = load_bk(bk, std=std)
    conditions = condition_relations(knowledge)
    relations = []
    for key, clauses in sorted(knowledge.predicates.items()):
        group = "candidate" if key in knowledge.candidates else "condition" if key in conditions else "helper"
        first = clauses[0]
        types = () if group == "helper" else tuple(
            term_to_text(a.args[1]) if is_typed(a) else "?" for a in getattr(first.head, "args", ()))
        body = first.body
        text = term_to_text(first.head if isinstance(body, Atom) and body.name == "true"
                            else Struct(":-", (first.head, body))) + "."
        relations.append(Relation(group, key[0], key[1], types, str(first.pos) if first.pos else "?", len(clauses),
                                  text))
    return BKListing(tuple(knowledge.files), tuple(knowledge.types.known_types()),
                     tuple((n, k[0]) for n, k in sorted(knowledge.keys.items())), tuple(relations), knowledge)


def import_pddl(domain: Path, files: Iterable[Path]):
    """A PDDL domain and its runs as EVOLT logs (``evolt import pddl``, docs/planning.md#import).

    ``files`` are trajectories and (problem, plan) pairs: each problem file followed by its plan.

    Returns the texts of ``states.pl``, ``actions.pl`` and ``domain.pl``
    (``.states``, ``.actions``, ``.domain``) and their counts.

    Args:
        domain: the PDDL domain file.
        files: trajectory files, and problem files each followed by its plan.

    Raises:
        ParseError, DataError: the domain or a trajectory cannot be read, located.
    """
    from ..pddl.importer import import_pddl as run_import

    return run_import(os.fspath(domain), [os.fspath(f) for f in files])


def export_pddl(theory: TheorySource, bk: BK = (), *, std: bool = True, name: str | None = None, unsafe: bool = False):
    """A theory as a PDDL domain (``evolt export pddl``, docs/planning.md#export).

    Returns ``.text`` (the domain), ``.left_out`` (candidates and tests with no PDDL form) and
    ``.actions_left_out`` (actions not written because a part of them is not safe for a planner).

    Args:
        theory: a :class:`Theory`, a theory file or its text.
        bk: the BK files the theory was learned with (a relation they redefine is not the standard one).
        std: the standard relations were loaded.
        name: the domain's name (default: the theory file's name, or ``theory``).
        unsafe: write every action with what has a PDDL form (the file says it is not safe).

    Raises:
        ParseError, DataError: the theory cannot be read.
    """
    from ..pddl.exporter import domain_name, export_theory, redefined_relations

    loaded = read_theory(theory)
    label = label_of(theory, "theory")
    if isinstance(bk, (str, os.PathLike, list, tuple)):
        bk_paths = paths_of(bk) or []
    else:  # loaded knowledge: the files it was loaded from, but the standard one
        from ..knowledge.bk import STD_NAME

        bk_paths = [f for f in load_bk(bk).files if f != STD_NAME]
    redefined = redefined_relations(bk_paths, std) if bk_paths else {}
    knowledge = load_bk(bk_paths, std=std) if bk_paths else None  # types and signature (docs/planning.md)
    return export_theory(loaded, name or domain_name(label), label, redefined, unsafe=unsafe, bk=knowledge)
