"""Reading a theory file back into the model (docs/theories.md).

The header lines are comments, so the parser never sees them: the reader
takes ``inputs``, ``bk``, ``refine``, ``atol``, ``rtol``, ``min-support``,
``max-steps``, ``conditions: max-tests`` and ``no-lift`` from the leading
comment lines with regular expressions, and falls back to ``()``, ``()``,
``intersect``, ``1e-9``, ``1e-9``, ``1.0``, ``100000``, none and lifted when a
line or a field is absent (files written before a field existed still read).  The writer's
``:- discontiguous(...)`` directive is skipped, and ``_Name`` variables are
read as ``Name`` (the canonical form), so files with and without these marks
give equal models.  Every clause must be one of the facts the writer writes
(:mod:`~evolt_cli.theory.prolog`); anything else -- a rule,
an unknown fact, a fact of the wrong shape, a duplicate, a fact about an action
that has no ``action_theory/3`` -- is a :class:`~evolt_cli.errors.DataError`
located at the offending term (or at least its clause), with a hint.  The reader sorts what it reads, so
two files that differ only in order, layout or comments give equal models.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from types import MappingProxyType
from typing import Callable, Iterable, Sequence

from ..errors import DataError, Related
from ..syntax.parser import parse_text, read_source
from ..syntax.printer import quote_atom, term_to_text
from ..syntax.terms import Atom, Num, Pos, Struct, Term, Var, is_ground, list_items
from .json import from_json
from .model import (
    DEFAULT_ATOL,
    DEFAULT_MAX_STEPS,
    DEFAULT_MIN_SUPPORT,
    DEFAULT_REFINE,
    DEFAULT_RTOL,
    REFINE_MODES,
    ActionTheory,
    Candidate,
    Constant,
    Theory,
    candidate_term,
    feature_text,
    sorted_theory,
    test_text,
)

# --------------------------------------------------------------------------
# Reading: the header
# --------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Header:
    """What the leading comment lines say (defaults where a line is absent)."""

    inputs: tuple[str, ...] = ()
    bk: tuple[str, ...] = ()
    refine: str = DEFAULT_REFINE
    atol: float = DEFAULT_ATOL
    rtol: float = DEFAULT_RTOL
    min_support: float = DEFAULT_MIN_SUPPORT
    max_steps: int = DEFAULT_MAX_STEPS
    max_tests: int | None = None
    precondition_degree: int | None = None
    lift: bool = True


_INPUTS_LINE = re.compile(r"%\s*inputs:(?P<rest>.*)\Z")
_SETTINGS_LINE = re.compile(
    r"%\s*refine:\s*(?P<refine>[^\s;]+)\s*;\s*atol:\s*(?P<atol>[^\s;]+)\s*;\s*rtol:\s*(?P<rtol>[^\s;]+)"
    r"(?:\s*;\s*min-support:\s*(?P<min_support>[^\s;]+))?"
    r"(?:\s*;\s*max-steps:\s*(?P<max_steps>[^\s;]+))?"
    r"(?:\s*;\s*conditions:\s*max-tests\s+(?P<max_tests>[^\s;]+))?"
    r"(?:\s*;\s*precondition-degree\s+(?P<precondition_degree>[^\s;]+))?"
    r"(?:\s*;\s*(?P<no_lift>no-lift))?\s*\Z"
)
_PATH_TOKEN = re.compile(r"\s*(?:(?P<quoted>'(?:[^'\\]|\\x[0-9a-fA-F]+\\|\\.)*')|(?P<sep>;\s*bk:)|(?P<bare>[^\s';]+))")
_UNESCAPE = re.compile(r"\\x([0-9a-fA-F]+)\\|\\(.)")
_UNESCAPES = MappingProxyType({"n": "\n", "t": "\t"})


def _unescape_path(body: str) -> str:
    def one(m: re.Match[str]) -> str:
        return chr(int(m[1], 16)) if m[1] else _UNESCAPES.get(m[2], m[2])

    return _UNESCAPE.sub(one, body)


def _leading_comments(text: str) -> list[tuple[int, str]]:
    """``(line number, text)`` of the comment lines before the first clause."""
    out = []
    for number, line in enumerate(text.splitlines(), 1):
        stripped = line.strip()
        if stripped and not stripped.startswith("%"):
            break
        if stripped:
            out.append((number, stripped))
    return out


def _paths(rest: str, pos: Pos) -> tuple[tuple[str, ...], tuple[str, ...]]:
    groups: tuple[list[str], list[str]] = ([], [])
    current, offset = 0, 0
    while rest[offset:].strip():
        match = _PATH_TOKEN.match(rest, offset)
        if match is None or (match["sep"] and current == 1):
            raise DataError("malformed 'inputs' header line", pos, _HEADER_HINT)
        offset = match.end()
        if match["sep"]:
            current = 1
        elif match["quoted"]:
            body = match["quoted"][1:-1]
            groups[current].append(_unescape_path(body))
        else:
            groups[current].append(match["bare"])
    return tuple(groups[0]), tuple(groups[1])


_HEADER_HINT = "regenerate the theory with `evolt learn`, or delete the header line to use the defaults"


def _header_number(text: str, what: str, pos: Pos) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value) or value < 0:
        raise DataError(f"the header's {what} is not a number >= 0: {text!r}", pos, _HEADER_HINT)
    return value


def _settings(match: re.Match[str], pos: Pos) -> dict:
    refine = match["refine"]
    if refine not in REFINE_MODES:
        raise DataError(f"unknown refine mode {refine!r} in the header", pos, "use 'intersect' or 'changed'")
    out = {
        "refine": refine,
        "atol": _header_number(match["atol"], "atol", pos),
        "rtol": _header_number(match["rtol"], "rtol", pos),
    }
    if match["min_support"] is not None:
        out["min_support"] = _header_number(match["min_support"], "min-support", pos)
    for key, what in (("max_steps", "max-steps"), ("max_tests", "max-tests"), ("precondition_degree", "precondition-degree")):
        if match[key] is not None:
            if not match[key].isdigit():
                raise DataError(f"the header's {what} is not an integer >= 0: {match[key]!r}", pos, _HEADER_HINT)
            out[key] = int(match[key])
    if match["no_lift"] is not None:
        out["lift"] = False
    return out


def read_header(text: str, file: str = "<string>") -> Header:
    """The settings from a theory file's leading comment lines."""
    values: dict = {}
    for number, line in _leading_comments(text):
        pos = Pos(file, number, 1)
        if match := _INPUTS_LINE.match(line):
            values["inputs"], values["bk"] = _paths(match["rest"], pos)
        elif line.startswith("% refine:") or line.startswith("%refine:"):
            if not (match := _SETTINGS_LINE.match(line)):
                raise DataError("malformed 'refine' header line", pos, _HEADER_HINT)
            values.update(_settings(match, pos))
    return Header(**values)


# --------------------------------------------------------------------------
# Reading: the facts
# --------------------------------------------------------------------------

_FACTS = MappingProxyType({
    ("action_theory", 3): "action_theory(Name, [P1:Type, ...], relation_is([[Feature, [Candidate, ...]], ...]))",
    ("action_observed", 3): "action_observed(Name, Used, Seen)",
    ("action_preserves", 2): "action_preserves(Name, [Feature, ...])",
    ("action_changes", 2): "action_changes(Name, [Feature, ...])",
    ("action_adds", 2): "action_adds(Name, [Feature, ...])",
    ("action_deletes", 2): "action_deletes(Name, [Feature, ...])",
    ("action_when", 3): "action_when(Name, Feature, [Test, ...])",
    ("action_requires", 2): "action_requires(Name, [Test, ...])",
    ("effect_support", 4): "effect_support(Name, Feature, Changed, Used)",
})
_KNOWN_FACTS = ", ".join(f"{n}/{a}" for n, a in _FACTS)


def _fail(message: str, term: Term, hint: str | None = None, related: tuple[Related, ...] = ()) -> DataError:
    return DataError(message, term.pos, hint, related)


def _shape_error(what: str, term: Term, indicator: tuple[str, int]) -> DataError:
    return _fail(f"{what} in {indicator[0]}/{indicator[1]}", term, f"write it as {_FACTS[indicator]}")


@dataclass(slots=True)
class _Action:
    """The facts read so far about one action (local to one read)."""

    theory: tuple[Struct, ActionTheory] | None = None
    observed: tuple[Struct, int, int] | None = None
    lists: dict[str, tuple[Struct, tuple[Term, ...]]] = field(default_factory=dict)
    support: dict[str, tuple[Struct, tuple[Term, int, int]]] = field(default_factory=dict)
    when: dict[str, tuple[Struct, tuple[Term, tuple[Term, ...]]]] = field(default_factory=dict)
    requires: tuple[Struct, tuple[Term, ...]] | None = None
    first: Struct | None = None


def _count(term: Term, what: str, ind: tuple[str, int]) -> int:
    if isinstance(term, Num) and isinstance(term.value, int) and term.value >= 0:
        return term.value
    raise _shape_error(f"{what} must be an integer >= 0", term, ind)


def _feature(term: Term, ind: tuple[str, int]) -> Term:
    if isinstance(term, (Atom, Struct)) and is_ground(term):  # '[]' names an entry too
        return term
    raise _shape_error("a feature id must be a ground atom or compound term (r_pos, obj_pos(obst)/2)", term, ind)


def _items(term: Term, what: str, ind: tuple[str, int]) -> tuple[Term, ...]:
    items = list_items(term)
    if items is None:
        raise _shape_error(f"{what} must be a proper list", term, ind)
    return items


def _unique(items: Sequence[Term], key: Callable[[Term], str], what: str) -> None:
    seen: dict[str, Term] = {}
    for item in items:
        k = key(item)
        if k in seen:
            first = seen[k]
            related = (Related(first.pos, "first listed here"),) if first.pos else ()
            raise _fail(f"{what} {k} is listed twice", item, "list it once", related)
        seen[k] = item


def _features(term: Term, ind: tuple[str, int]) -> tuple[Term, ...]:
    features = tuple(_feature(t, ind) for t in _items(term, "the feature list", ind))
    _unique(features, feature_text, "feature")
    return features


def _constant(term: Term, ind: tuple[str, int]) -> Constant:
    """``'C' = 2`` (a theory constant) or ``'F' = weight(param(2))`` (a binding, a ground feature id)."""
    if isinstance(term, Struct) and term.name == "=" and len(term.args) == 2 and isinstance(term.args[0], Atom):
        value = term.args[1]
        if isinstance(value, Num):
            return (term.args[0].name, value.value)
        if isinstance(value, (Atom, Struct)) and is_ground(value) and not (isinstance(value, Struct) and value.name == ":"):
            return (term.args[0].name, value)
    raise _shape_error(
        "a constant must be written 'Name' = Number, a binding 'Name' = FeatureId (a ground term)", term, ind
    )


def _is_where(term: Term) -> bool:
    return (
        isinstance(term, Struct)
        and term.name == "where"
        and len(term.args) == 2
        and list_items(term.args[1]) is not None
    )


def _candidate(term: Term, ind: tuple[str, int]) -> Candidate:
    head, constants = term, ()
    if _is_where(term):
        head = term.args[0]
        constants = tuple(_constant(c, ind) for c in list_items(term.args[1]) or ())
        names = [name for name, _ in constants]
        if len(set(names)) != len(names):
            raise _shape_error("a constant is named twice", term.args[1], ind)
    if not isinstance(head, Struct) or head.name in ("[|]", ":"):
        raise _shape_error("a candidate must be a relation's head, or where(Head, ['C' = Value, ...])", head, ind)
    return Candidate(head, constants)


def _pair(term: Term, ind: tuple[str, int]) -> tuple[Term, tuple[Candidate, ...]]:
    items = list_items(term)
    if items is None or len(items) != 2:
        raise _shape_error("each entry of relation_is/1 must be [Feature, [Candidate, ...]]", term, ind)
    written = _items(items[1], "the candidate list", ind)
    candidates = tuple(_candidate(c, ind) for c in written)
    # compare as the writer prints them, but point at the terms as written (located errors)
    texts = {id(w): term_to_text(candidate_term(c), 999) for w, c in zip(written, candidates)}
    _unique(written, lambda w: texts[id(w)], "candidate")
    return _feature(items[0], ind), candidates


def _tests(term: Term, ind: tuple[str, int]) -> tuple[Term, ...]:
    tests = _items(term, "the test list", ind)
    for test in tests:
        if not isinstance(test, (Atom, Struct)) or test == Atom("[]"):
            raise _shape_error("a test must be a goal such as front \\= wall or battery >= 20", test, ind)
    _unique(tests, test_text, "test")
    return tests


def _param(term: Term, ind: tuple[str, int]) -> str:
    if isinstance(term, Struct) and term.name == ":" and len(term.args) == 2:
        var, type_ = term.args
        if isinstance(var, Var) and isinstance(type_, Atom):
            return type_.name
    raise _shape_error("a parameter must be written Pi:type", term, ind)


def _action_theory(fact: Struct, name: str) -> ActionTheory:
    ind = ("action_theory", 3)
    params = tuple(_param(p, ind) for p in _items(fact.args[1], "the parameter list", ind))
    wrapper = fact.args[2]
    if not (isinstance(wrapper, Struct) and wrapper.name == "relation_is" and len(wrapper.args) == 1):
        raise _shape_error("the third argument must be relation_is([...])", wrapper, ind)
    pairs = tuple(_pair(p, ind) for p in _items(wrapper.args[0], "relation_is/1's argument", ind))
    _unique([f for f, _ in pairs], feature_text, "feature")
    return ActionTheory(name, params, pairs, 0, 0)


def _duplicate(fact: Struct, first: Struct, name: str) -> DataError:
    related = (Related(first.pos, "first written here"),) if first.pos else ()
    return _fail(f"a second {fact.name}/{len(fact.args)} fact for action {name}", fact, "keep one", related)


def _add_fact(actions: dict[str, _Action], fact: Struct) -> None:
    ind = (fact.name, len(fact.args))
    subject = fact.args[0]
    if not isinstance(subject, Atom):
        raise _shape_error("the action name must be an atom", subject, ind)
    name = subject.name
    entry = actions.setdefault(name, _Action())
    entry.first = entry.first or fact
    if ind == ("action_theory", 3):
        if entry.theory:
            raise _duplicate(fact, entry.theory[0], name)
        entry.theory = (fact, _action_theory(fact, name))
    elif ind == ("action_observed", 3):
        if entry.observed:
            raise _duplicate(fact, entry.observed[0], name)
        entry.observed = (fact, _count(fact.args[1], "Used", ind), _count(fact.args[2], "Seen", ind))
    elif ind == ("action_when", 3):
        feature = _feature(fact.args[1], ind)
        key = feature_text(feature)
        if key in entry.when:
            raise _duplicate(fact, entry.when[key][0], f"{name} and feature {key}")
        entry.when[key] = (fact, (feature, _tests(fact.args[2], ind)))
    elif ind == ("action_requires", 2):
        if entry.requires:
            raise _duplicate(fact, entry.requires[0], name)
        entry.requires = (fact, _tests(fact.args[1], ind))
    elif ind == ("effect_support", 4):
        feature = _feature(fact.args[1], ind)
        key = feature_text(feature)
        if key in entry.support:
            raise _duplicate(fact, entry.support[key][0], f"{name} and feature {key}")
        entry.support[key] = (fact, (feature, _count(fact.args[2], "Changed", ind), _count(fact.args[3], "Used", ind)))
    else:
        if fact.name in entry.lists:
            raise _duplicate(fact, entry.lists[fact.name][0], name)
        entry.lists[fact.name] = (fact, _features(fact.args[1], ind))


def _is_discontiguous(clause: Term) -> bool:
    """The writer's ``:- discontiguous((p/N, ...)).`` directive (for SWI-Prolog)."""
    if not (isinstance(clause, Struct) and clause.name == ":-" and len(clause.args) == 1):
        return False
    body = clause.args[0]
    return isinstance(body, Struct) and body.name == "discontiguous" and len(body.args) == 1


def _check_clause(clause: Term) -> Struct:
    if isinstance(clause, Struct) and clause.name == ":-":
        raise _fail("a theory file holds only facts, not rules or directives", clause, _regenerate_hint())
    ind = (clause.name, len(clause.args)) if isinstance(clause, Struct) else (getattr(clause, "name", "?"), 0)
    if ind not in _FACTS:
        hint = _LOG_HINT if ind in _LOG_FACTS else _regenerate_hint()
        raise _fail(f"unknown fact {ind[0]}/{ind[1]} in a theory file", clause, hint)
    assert isinstance(clause, Struct)
    return clause


_LOG_FACTS = frozenset({("state_spec", 2), ("state", 2), ("action", 3), ("episode", 1)})
_LOG_HINT = ("this looks like a log file, not a theory: the theory comes first (evolt test THEORY LOGS..., "
             "evolt diff OLD NEW compare theories written by `evolt learn`)")


def _regenerate_hint() -> str:
    return f"a theory file holds only {_KNOWN_FACTS}; regenerate it with `evolt learn`"


def _finish(name: str, entry: _Action) -> ActionTheory:
    if entry.theory is None:
        assert entry.first is not None
        raise _fail(
            f"{entry.first.name}/{len(entry.first.args)} for action {name}, which has no action_theory/3",
            entry.first,
            f"add action_theory({quote_atom(name)}, [...], relation_is([...])). or remove the fact",
        )
    fact, action = entry.theory
    if entry.observed is None:
        raise _fail(
            f"action {name} has no action_observed/3 fact", fact, f"add action_observed({quote_atom(name)}, Used, Seen)."
        )
    lists = {key: features for key, (_, features) in entry.lists.items()}
    return replace(
        action,
        used=entry.observed[1],
        seen=entry.observed[2],
        preserves=lists.get("action_preserves", ()),
        changes=lists.get("action_changes", ()),
        adds=lists.get("action_adds", ()),
        deletes=lists.get("action_deletes", ()),
        support=tuple(s for _, s in entry.support.values()),
        when=tuple(w for _, w in entry.when.values()),
        requires=entry.requires[1] if entry.requires else (),
    )


def theory_from_clauses(clauses: Iterable[Term], header: Header = Header()) -> Theory:
    """Rebuild the model from parsed clauses (sorted, constants as written)."""
    actions: dict[str, _Action] = {}
    for clause in clauses:
        if not _is_discontiguous(clause):
            try:
                _add_fact(actions, _check_clause(clause))
            except DataError as err:
                if err.pos is None:  # every error is located: at least at its clause
                    err.pos = clause.pos
                raise
    settings = {f.name: getattr(header, f.name) for f in fields(Header)}  # the header is the theory's settings
    theory = Theory(actions=tuple(_finish(name, entry) for name, entry in actions.items()), **settings)
    return sorted_theory(theory, lambda cs: tuple(sorted(cs)))


def read_theory(source: str | os.PathLike[str], file: str | None = None) -> Theory:
    """Read a theory: ``source`` is the file's text (a ``str``) or a path (``os.PathLike``).

    ``file`` names the text in error positions (default ``<string>``, or the
    path).  A text whose first non-blank character is ``{`` is the JSON form
    (:func:`~evolt_cli.theory.json.from_json`).  Errors:
    :class:`~evolt_cli.errors.ParseError` for bad syntax or an unreadable file, :class:`~evolt_cli.errors.DataError` for facts that are
    not a theory's.
    """
    if isinstance(source, os.PathLike):
        name = file or os.fspath(source)
        text = read_source(source)
    else:
        name = file or "<string>"
        text = source
    if text.lstrip()[:1] == "{":  # the --format json form
        return from_json(text, name)
    header = read_header(text, name)
    clauses = parse_text(text, name)
    if not clauses and not _EVOLT_HEADER.search(text):  # a theory learned from no action still has its header
        empty = "is empty" if not text.strip() else "holds no clause"
        raise DataError(f"{name} {empty}: it is not a theory", Pos(name, 0, 0),
                        "a theory is the file `evolt learn -o FILE` writes")
    return theory_from_clauses(clauses, header)


_EVOLT_HEADER = re.compile(r"^% EVOLT theory", re.M)


def read_theory_file(path: str | os.PathLike[str]) -> Theory:
    """Read the theory file at ``path``: Prolog, or JSON when it starts with ``{``."""
    return read_theory(Path(path), os.fspath(path))
