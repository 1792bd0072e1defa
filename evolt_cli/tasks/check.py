"""``evolt check``: parse and validate everything, report every error, warn
about what ``evolt learn`` would silently ignore.

Background knowledge is loaded first (its type declarations are needed to
validate the data).  If it has errors, they are kept and the data is still
checked against the standard knowledge alone, so one run shows the problems
of every file.

When everything parses, :func:`lint` looks at the loaded knowledge and the
log for mistakes that are not errors but make a relation silently useless:

* a body calls a predicate that is defined nowhere (nor a built-in): the
  call can only fail, so the relation never holds;
* a predicate whose every head argument is typed, but of arity 4 or more:
  only arity 2 and 3 are candidate relations (arity 1 is a condition
  relation, kept for conditions);
* a predicate of arity 2 or 3 with some typed and some untyped head
  arguments: one untyped argument makes it a helper, never a candidate;
* a component of one entry name logged with different types -- typically
  ``90:angle`` in one snapshot and an untyped ``90`` (a ``num``) in another:
  values of different types differ, so the feature looks changed (read from
  the validated log, no second parse);
* an action parameter written as an untyped number while candidate relations
  declare subtypes of ``num`` (``dist``, ``angle``) that then never apply to
  it (a regular-expression scan of the ``action/3`` facts).  Features are
  left alone: an untyped counter is common and fine.

Writing such a value typed would change the theory.  And about the log
itself (:mod:`~evolt_cli.tasks.loglint`): no snapshot at all, actions in an
episode without snapshots (an actions file without its states' ``episode/1``
markers), an entry name seen in very few snapshots and close to a frequent
one (a typo).

:func:`bk_given_as_log` rewrites the errors of a log file that is really
background knowledge (its "unexpected fact" errors, and what follows from
them) into one error with the fix: give the file after ``--bk``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Iterable, Sequence

from ..errors import ErrorList, EvoltError, UsageError, flatten
from ..knowledge.bk import BackgroundKnowledge, load_bk
from ..knowledge.engine import BUILTIN_PREDICATES
from ..logs.read import Log, Snapshot, read_logs
from ..logs.records import entry_pos, misspelt_log_fact
from ..syntax.parser import parse_text_collect, read_source
from ..syntax.terms import Atom, Pos, Struct, Term, is_typed
from .loglint import lint_log


class CheckWarning(EvoltError):
    """Something that is allowed but almost certainly not meant."""

    kind = "warning"


@dataclass
class CheckReport:
    summary: str
    warnings: list[EvoltError] = field(default_factory=list)


def check_all(files: Sequence[str], bk_files: Sequence[str], use_std: bool = True) -> CheckReport:
    """Validate every file; the summary and the warnings of :func:`lint`."""
    errors: list[EvoltError] = []
    try:
        bk = load_bk(list(bk_files), use_std=use_std)
    except EvoltError as err:
        errors.extend(flatten(err))
        bk = load_bk([], use_std=use_std)
    log = None
    try:
        log = read_logs(files, bk.types, {k: v[0] for k, v in bk.keys.items()})
    except EvoltError as err:
        errors.extend(flatten(err))
    if errors:
        errors = bk_given_as_log(errors, files)
        raise errors[0] if len(errors) == 1 else ErrorList(errors)
    assert log is not None
    snapshots = sum(len(s) for s in log.snapshots.values())
    episodes = len(log.snapshots)
    relations = len(bk.candidates)
    summary = (
        f"ok: {len(files)} log file(s), {snapshots} snapshots in {episodes} episode(s), "
        f"{len(log.actions)} actions; {len(bk.files)} bk file(s), {relations} candidate relations"
    )
    return CheckReport(summary, lint(bk, log, files))


# -- the background knowledge ---------------------------------------------------------

_CONTROL = {(",", 2), (";", 2), ("->", 2), ("*->", 2), ("\\+", 1), ("call", 1)}


def _goals(body: Term) -> Iterable[Term]:
    """The goals a body calls, through the control constructs."""
    if isinstance(body, Struct) and (body.name, len(body.args)) in _CONTROL:
        for arg in body.args:
            yield from _goals(arg)
    elif isinstance(body, (Atom, Struct)):
        yield body


def _indicator(goal: Term) -> tuple[str, int]:
    if isinstance(goal, Atom):
        return goal.name, 0
    assert isinstance(goal, Struct)
    return goal.name, len(goal.args)


def _closest(name: str, arity: int, known: Iterable[tuple[str, int]]) -> str | None:
    import difflib

    names = sorted({n for n, a in known if a == arity})
    found = difflib.get_close_matches(name, names, n=1)
    return f"{found[0]}/{arity}" if found else None


def lint_bk(bk: BackgroundKnowledge) -> list[EvoltError]:
    """Warnings about predicates that can never take part (module docs)."""
    out: list[EvoltError] = []
    defined = set(bk.predicates) | set(BUILTIN_PREDICATES)
    for (name, arity), clauses in sorted(bk.predicates.items()):
        for clause in clauses:
            for goal in _goals(clause.body):
                key = _indicator(goal)
                if key in defined:
                    continue
                guess = _closest(key[0], key[1], defined)
                hint = f"did you mean {guess}? " if guess else ""
                out.append(CheckWarning(
                    f"{name}/{arity} calls {key[0]}/{key[1]}, which is defined nowhere: this call always fails",
                    goal.pos or clause.pos,
                    hint + "define it in a --bk file (or check the spelling and the number of arguments)",
                ))
        heads = [c.head for c in clauses if isinstance(c.head, Struct)]
        if not heads or (name, arity) in bk.candidates:
            continue
        typed = [[is_typed(a) for a in h.args] for h in heads]
        if arity >= 4 and all(all(row) for row in typed):
            out.append(CheckWarning(
                f"{name}/{arity} is typed like a candidate relation, but has {arity} arguments: it is never a candidate",
                clauses[0].pos,
                "candidate relations have 2 arguments (before, after) or 3 (before, parameter, after); "
                "read other features with pre/2 and parameters with param/2",
            ))
        elif arity in (2, 3) and any(any(row) for row in typed):
            for clause, row in zip(clauses, typed):
                if not all(row):
                    i = row.index(False) + 1
                    out.append(CheckWarning(
                        f"argument {i} of {name}/{arity} has no type: {name}/{arity} is a helper, never a candidate",
                        clause.head.args[i - 1].pos or clause.pos,  # type: ignore[union-attr]
                        "type every head argument of every clause (X:num) to make it a candidate relation",
                    ))
                    break
    return out


# -- untyped values in the log -----------------------------------------------------------


def _num_subtypes(bk: BackgroundKnowledge) -> dict[str, list[str]]:
    """Declared head types that an untyped number (num) does not match -> relations."""
    out: dict[str, list[str]] = {}
    ts = bk.types
    for (name, arity), relation in sorted(bk.candidates.items()):
        for row in relation.head_types:
            for declared in row:
                if ts.matches("num", declared):
                    continue
                if ts.is_type(declared) and "num" in ts.ancestors(declared):
                    rel = f"{name}/{arity}"
                    if rel not in out.setdefault(declared, []):
                        out[declared].append(rel)
    return out


def lint_types(log: Log) -> list[EvoltError]:
    """Components of one name logged with different types (``90:angle`` here,
    ``90`` -- a num -- there): values of different types differ, so the feature
    looks changed.  One warning per component, at the first minority value."""
    seen: dict[tuple[str, int], dict[str, tuple[Snapshot, int]]] = {}
    for snapshots in log.snapshots.values():
        for snapshot in snapshots:
            for k, entry in enumerate(snapshot.entries):
                for i, value in enumerate(entry.components, 1):
                    seen.setdefault((entry.name, i), {}).setdefault(value.type, (snapshot, k))
    out: list[EvoltError] = []
    for (name, i), by_type in sorted(seen.items()):
        if len(by_type) < 2:
            continue
        where = {t: entry_pos(snapshot, k) for t, (snapshot, k) in by_type.items()}
        ordered = sorted(where.items(), key=lambda kv: _pos_key(kv[1]))
        (first_type, first), rest = ordered[0], ordered[1:]
        for other_type, pos in rest:
            out.append(CheckWarning(
                f"component {i} of {name} has type {other_type} here but {first_type} at {first}: "
                "values of different types differ, so the feature looks changed",
                pos,
                f"write every value of it with one type (an untyped number is a num), e.g. as {first_type}",
            ))
    return out


_ACTION_FACT = re.compile(r"^[ \t]*action\([ \t]*([a-z][A-Za-z0-9_]*)[ \t]*,[^,\n]*,[ \t]*\[([^\]\[\n]*)\]", re.M)
_BARE_NUMBER = re.compile(r"[ \t]*(-?[0-9]+(?:\.[0-9]+)?(?:[eE][-+]?[0-9]+)?)[ \t]*\Z")


def lint_params(bk: BackgroundKnowledge, files: Sequence[str]) -> list[EvoltError]:
    """An action parameter written as an untyped number (a num) while candidate
    relations declare subtypes of num (dist, angle): those never apply to it.
    One warning per action and position; a quick scan of the action facts."""
    subtypes = _num_subtypes(bk)
    if not subtypes:
        return []
    offered = "; ".join(f"{t}: {', '.join(rels[:3])}{', ...' if len(rels) > 3 else ''}"
                        for t, rels in sorted(subtypes.items()))
    done: set[tuple[str, int]] = set()
    out: list[EvoltError] = []
    for path in files:
        try:
            text = read_source(path)
        except EvoltError:
            continue
        for match in _ACTION_FACT.finditer(text):
            offset = match.start(2)
            for i, item in enumerate(match[2].split(","), 1):
                number = _BARE_NUMBER.match(item)
                if number and (match[1], i) not in done:
                    done.add((match[1], i))
                    at = offset + number.start(1)
                    line = text.count("\n", 0, at) + 1
                    column = at - (text.rfind("\n", 0, at) + 1) + 1
                    out.append(CheckWarning(
                        f"parameter {i} of {match[1]} is written untyped ({number[1]}), so it is a num: relations "
                        f"declared for subtypes of num never apply to it ({offered})",
                        Pos(path, line, column),
                        f"if it is one of those, write it typed, e.g. {number[1]}:{sorted(subtypes)[0]}",
                    ))
                offset += len(item) + 1
    return out


def _pos_key(pos: Pos | None) -> tuple:
    return (pos.file, pos.line, pos.column) if pos else ("", 0, 0)


def lint(bk: BackgroundKnowledge, log: Log, files: Sequence[str]) -> list[EvoltError]:
    """Every warning of ``evolt check`` (module docs)."""
    return lint_bk(bk) + lint_log(log) + lint_types(log) + lint_params(bk, files)


# -- background knowledge given as a log -------------------------------------------------


def _holds_clauses(path: str) -> bool:
    """True when ``path`` parses and holds at least one rule or declaration."""
    try:
        clauses, errors = parse_text_collect(read_source(path), path)
    except EvoltError:
        return False
    if errors or not clauses:
        return False
    log_facts = {("state_spec", 2), ("state", 2), ("action", 3), ("episode", 1)}
    rules = [c for c in clauses if isinstance(c, Struct) and c.name == ":-" and len(c.args) == 2]
    other = [c for c in clauses if isinstance(c, (Atom, Struct)) and _indicator(c) not in log_facts
             and misspelt_log_fact(_indicator(c)[0]) is None]  # state_spce(...) is a log fact misspelt
    return bool(rules) or len(other) > len(clauses) // 2


def bk_given_as_log(errors: list[EvoltError], files: Sequence[str]) -> list[EvoltError]:
    """Replace the errors of log files that are really background knowledge by one each."""
    suspects = {
        e.pos.file for e in errors
        if e.pos is not None and e.message.startswith("unexpected fact") and e.pos.file in set(files)
    }
    bk_files = {f for f in suspects if _holds_clauses(f)}
    if not bk_files:
        return errors
    out: list[EvoltError] = []
    for f in sorted(bk_files):
        first = next(e for e in errors if e.pos is not None and e.pos.file == f)
        out.append(UsageError(
            f"{f} holds clauses, not log facts: it is background knowledge given as a log",
            first.pos,
            f"give it after --bk: --bk {f}",
        ))
    out += [e for e in errors if not (e.pos is not None and e.pos.file in bk_files)]
    return out

