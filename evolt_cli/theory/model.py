"""Theory files (SPEC section 7): the model, the writer and the reader.

What ``evolt learn`` produces is a :class:`Theory`: one :class:`ActionTheory`
per action name, each saying which features the action changes, preserves,
adds and deletes, and which candidate relations (:class:`Candidate`) survived
refinement for every changed feature.  This module turns that model into the
theory file -- Prolog text that EVOLT and SWI-Prolog both read -- and reads such
a file back into the same model, which is what ``evolt diff`` compares.

Canonical form
--------------
The file is meant to live in git, so the same meaning must always give the
same bytes.  The writer therefore never trusts the order it is given:

* actions are sorted by name;
* features (in ``relation_is``, in the feature lists and in
  ``effect_support``) are sorted by their printed text (:func:`feature_text`),
  candidates by their printed text, constants by name; texts are compared as
  Python strings, i.e. by Unicode code point;
* a constant is printed by :func:`format_constant`: an integer when it is
  integral within the theory's tolerance, else the decimal with the fewest
  significant digits that is within the tolerance of the solved value
  (``2/3`` prints ``0.666666667`` with the default tolerance);
* anonymous variables (``_``) are all alike, whatever serial the parser gave
  them.

:func:`canonical` applies exactly these rules to a model, so
``read_theory(to_prolog(t)) == canonical(t)`` for every theory ``t``, and
``read_theory(to_prolog(t)) == t`` when ``t`` is already canonical
(``canonical(t) == t``).  Rounding is not always idempotent: a value rounded to
the edge of the tolerance can, rarely, round once more to fewer digits when it
is written again.  The learner writes from solved values, so the same inputs
still give the same bytes, and ``evolt diff`` compares with a tolerance.

The layout::

    % EVOLT theory. Do not edit: regenerate with `evolt learn`.
    % inputs: data/robot/states.pl data/robot/actions.pl; bk: bk/std.pl bk/robot.pl
    % refine: intersect; atol: 1e-09; rtol: 1e-09
    action_theory(move_forward, [P1:dist], relation_is([
        [r_pos, [where(travel_x([X1, Y]:pos, P1:dist, [X2, Y]:pos), ['C' = 2])]]
    ])).
    action_observed(move_forward, 12, 12).
    action_preserves(move_forward, [obj_grab/1, obj_num, r_orient]).
    action_changes(move_forward, [r_pos]).

    action_theory(wait, [], relation_is([])).
    ...

* Header line 3 ends in ``; min-support: P`` only when ``refine`` is
  ``changed``.  Header numbers are Python's ``repr`` of the float (the shortest
  text that reads back as the same float): ``1e-09``, ``0.001``, ``2.5e-07``,
  ``1.0``.  Paths in the ``inputs``/``bk`` line are separated by one space and
  single-quoted (Prolog style, ``\\'`` and ``\\\\`` escapes) only when they
  contain white space, a quote, a backslash or ``;``.
* One blank line separates two actions; the file ends with one newline.
* An action without surviving candidates writes ``relation_is([])`` on one
  line; otherwise each ``[Feature, Candidates]`` pair has a line of its own.
* ``action_observed``, ``action_preserves`` and ``action_changes`` are always
  written; ``action_adds`` and ``action_deletes`` only when not empty; then one
  ``effect_support/4`` per entry of :attr:`ActionTheory.support` (the learner
  fills it only under ``--refine changed``).
* Feature ids ``F/N`` print without spaces around ``/`` (``obj_grab/1``).

Reading
-------
The header lines are comments, so the parser never sees them: the reader
takes ``inputs``, ``bk``, ``refine``, ``atol``, ``rtol`` and ``min-support``
from the leading comment lines with regular expressions, and falls back to
``()``, ``()``, ``intersect``, ``1e-9``, ``1e-9`` and ``1.0`` when a line is
absent.  Every clause must be one of the facts above; anything else -- a rule,
an unknown fact, a fact of the wrong shape, a duplicate, a fact about an action
that has no ``action_theory/3`` -- is a :class:`~evolt_cli.errors.DataError`
located at the offending term, with a hint.  The reader sorts what it reads, so
two files that differ only in order, layout or comments give equal models.

JSON (``--format json``)
------------------------
:func:`to_json` writes the same content (keys sorted, 2-space indent, a
trailing newline)::

    {
      "actions": [
        {
          "adds": ["obj_pos(ball)"],          # feature ids as Prolog text
          "changes": ["r_pos"],
          "deletes": [],
          "name": "move_forward",
          "params": ["dist"],                 # types of P1..Pk
          "preserves": ["obj_num", "r_orient"],
          "relations": [
            {"candidates": [
               {"constants": {"C": 2},        # numbers, canonical as above
                "head": "travel_x([X1, Y]:pos, P1:dist, [X2, Y]:pos)"}],
             "feature": "r_pos"}
          ],
          "seen": 12,
          "support": [{"changed": 11, "feature": "r_pos", "used": 12}],
          "used": 12
        }
      ],
      "atol": 1e-09, "bk": ["bk/std.pl"], "format": "evolt-theory",
      "inputs": ["data/robot/states.pl"], "min_support": 1.0,
      "refine": "intersect", "rtol": 1e-09, "version": 1
    }

Every key is always present (empty lists included), in the same canonical
order as the Prolog file.
"""

from __future__ import annotations

import json
import math
import os
import re
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import MappingProxyType
from typing import Callable, Iterable, Sequence

from ..errors import DataError, Related
from ..syntax.parser import parse_text, read_source
from ..syntax.printer import format_number, quote_atom, term_to_text
from ..syntax.terms import Atom, Num, Pos, Struct, Term, Var, list_items, mklist
from ..knowledge.tolerance import Tolerance

BANNER = "% EVOLT theory. Do not edit: regenerate with `evolt learn`."
REFINE_MODES = ("intersect", "changed")
DEFAULT_REFINE = "intersect"
DEFAULT_ATOL = 1e-9
DEFAULT_RTOL = 1e-9
DEFAULT_MIN_SUPPORT = 1.0
JSON_VERSION = 1

Constant = tuple[str, int | float]


# --------------------------------------------------------------------------
# The model (docs/DESIGN.md, "Theory")
# --------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Candidate:
    """One surviving explanation of a feature's change."""

    head: Term  # as printed: BK head, parameter slot = Pi:ti
    constants: tuple[Constant, ...] = ()


@dataclass(frozen=True, slots=True)
class ActionTheory:
    """What one action means."""

    name: str
    params: tuple[str, ...]  # types of P1..Pk
    relations: tuple[tuple[Term, tuple[Candidate, ...]], ...]  # feature id -> candidates
    used: int
    seen: int
    preserves: tuple[Term, ...] = ()
    changes: tuple[Term, ...] = ()
    adds: tuple[Term, ...] = ()
    deletes: tuple[Term, ...] = ()
    support: tuple[tuple[Term, int, int], ...] = ()  # effect_support(Name, F, Changed, Used)


@dataclass(frozen=True, slots=True)
class Theory:
    """A whole theory file."""

    actions: tuple[ActionTheory, ...]
    inputs: tuple[str, ...] = ()
    bk: tuple[str, ...] = ()
    refine: str = DEFAULT_REFINE
    atol: float = DEFAULT_ATOL
    rtol: float = DEFAULT_RTOL
    min_support: float = DEFAULT_MIN_SUPPORT

    @property
    def tolerance(self) -> Tolerance:
        return Tolerance(self.atol, self.rtol)


# --------------------------------------------------------------------------
# Printing pieces
# --------------------------------------------------------------------------


def feature_text(feature: Term) -> str:
    """A feature id as written in theories: ``r_pos``, ``obj_pos(obst)/2``."""
    if isinstance(feature, Struct) and feature.name == "/" and len(feature.args) == 2:
        left, right = feature.args
        if isinstance(right, Num) and isinstance(right.value, int) and right.value >= 0:
            return f"{term_to_text(left, 400)}/{right.value}"
    return term_to_text(feature)


def constant_value(value: int | float, atol: float = DEFAULT_ATOL, rtol: float = DEFAULT_RTOL) -> int | float:
    """The canonical number for a solved constant (see :func:`format_constant`)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise TypeError(f"a theory constant must be a number, not {value!r}")
    if isinstance(value, int):
        return value
    if not math.isfinite(value):
        raise ValueError(f"a theory constant must be finite, not {value!r}")
    tol = Tolerance(atol, rtol)
    nearest = round(value)
    if tol.eq(float(nearest), value):
        return int(nearest)
    return _shortest_decimal(value, tol)


def _shortest_decimal(value: float, tol: Tolerance) -> float:
    for digits in range(1, 18):
        candidate = float(f"{value:.{digits - 1}e}")
        if tol.eq(candidate, value):
            return candidate
    return value  # pragma: no cover - 17 significant digits always round-trip


def format_constant(value: int | float, atol: float = DEFAULT_ATOL, rtol: float = DEFAULT_RTOL) -> str:
    """A constant as written in ``where/2``.

    >>> format_constant(2.0000000001), format_constant(2 / 3), format_constant(-0.25)
    ('2', '0.666666667', '-0.25')
    >>> format_constant(1 / 3, atol=1e-3, rtol=0.0), format_constant(3.2e-7, 1e-12, 1e-12)
    ('0.333', '3.2e-7')
    """
    return format_number(constant_value(value, atol, rtol))


def format_header_number(value: float) -> str:
    """Header numbers: Python's ``repr`` of the float (``1e-09``, ``0.001``, ``1.0``)."""
    return repr(float(value))


def _canonical_constants(constants: Iterable[Constant], tol: Tolerance) -> tuple[Constant, ...]:
    return tuple(sorted((name, constant_value(v, tol.atol, tol.rtol)) for name, v in constants))


def candidate_term(candidate: Candidate) -> Term:
    """The candidate as a term: its head, or ``where(Head, ['C' = V, ...])``.

    The constants are used as they are; :func:`canonical` rounds them first.
    """
    if not candidate.constants:
        return candidate.head
    items = [Struct("=", (Atom(name), Num(value))) for name, value in sorted(candidate.constants)]
    return Struct("where", (candidate.head, mklist(items)))


def candidate_text(candidate: Candidate) -> str:
    return term_to_text(candidate_term(candidate), 999)


def _list_text(features: Iterable[Term]) -> str:
    return "[" + ", ".join(feature_text(f) for f in features) + "]"


def _params_text(params: Sequence[str]) -> str:
    items = [Struct(":", (Var(f"P{i}"), Atom(t))) for i, t in enumerate(params, 1)]
    return term_to_text(mklist(items))


# --------------------------------------------------------------------------
# Canonical form
# --------------------------------------------------------------------------


def _plain_anonymous(term: Term) -> Term:
    """Every ``_`` alike: the parser numbers them per file, which means nothing here."""
    if isinstance(term, Var) and term.name == "_":
        return Var("_")
    if isinstance(term, Struct):
        return Struct(term.name, tuple(_plain_anonymous(a) for a in term.args), term.pos, term.depth)
    return term


def _sorted_features(features: Iterable[Term]) -> tuple[Term, ...]:
    return tuple(sorted(features, key=feature_text))


def _sorted_action(action: ActionTheory, constants: Callable[[tuple[Constant, ...]], tuple[Constant, ...]]) -> ActionTheory:
    def fix(c: Candidate) -> Candidate:
        return Candidate(_plain_anonymous(c.head), constants(c.constants))

    relations = tuple(
        sorted(
            ((f, tuple(sorted(map(fix, cands), key=candidate_text))) for f, cands in action.relations),
            key=lambda pair: feature_text(pair[0]),
        )
    )
    return replace(
        action,
        params=tuple(action.params),
        relations=relations,
        preserves=_sorted_features(action.preserves),
        changes=_sorted_features(action.changes),
        adds=_sorted_features(action.adds),
        deletes=_sorted_features(action.deletes),
        support=tuple(sorted(action.support, key=lambda s: feature_text(s[0]))),
    )


def _sorted_theory(theory: Theory, constants: Callable[[tuple[Constant, ...]], tuple[Constant, ...]]) -> Theory:
    actions = tuple(sorted((_sorted_action(a, constants) for a in theory.actions), key=lambda a: a.name))
    return replace(theory, actions=actions, inputs=tuple(theory.inputs), bk=tuple(theory.bk))


def canonical(theory: Theory) -> Theory:
    """``theory`` as the writer sees it: sorted, constants rounded (module docs)."""
    tol = theory.tolerance
    return _sorted_theory(theory, lambda cs: _canonical_constants(cs, tol))


# --------------------------------------------------------------------------
# Writing Prolog
# --------------------------------------------------------------------------

_BARE_PATH = re.compile(r"[^\s'\\;]+\Z")
_PATH_ESCAPES = MappingProxyType({"\\": "\\\\", "'": "\\'", "\n": "\\n", "\t": "\\t"})


def _escape_path_char(ch: str) -> str:
    if ch in _PATH_ESCAPES:
        return _PATH_ESCAPES[ch]
    return ch if ch.isprintable() else f"\\x{ord(ch):x}\\"


def _quote_path(path: str) -> str:
    """A path for the header: bare when safe, else quoted with Prolog escapes."""
    if _BARE_PATH.match(path) and path.isprintable():
        return path
    return "'" + "".join(map(_escape_path_char, path)) + "'"


def _header(theory: Theory) -> list[str]:
    inputs = "".join(" " + _quote_path(p) for p in theory.inputs)
    bk = "".join(" " + _quote_path(p) for p in theory.bk)
    settings = (
        f"% refine: {theory.refine}; atol: {format_header_number(theory.atol)}; "
        f"rtol: {format_header_number(theory.rtol)}"
    )
    if theory.refine == "changed":
        settings += f"; min-support: {format_header_number(theory.min_support)}"
    return [BANNER, f"% inputs:{inputs}; bk:{bk}", settings]


def _theory_lines(action: ActionTheory, name: str) -> list[str]:
    params = _params_text(action.params)
    if not action.relations:
        return [f"action_theory({name}, {params}, relation_is([]))."]
    pairs = [
        f"    [{feature_text(f)}, [{', '.join(candidate_text(c) for c in cands)}]]" for f, cands in action.relations
    ]
    body = [line + "," for line in pairs[:-1]] + pairs[-1:]
    return [f"action_theory({name}, {params}, relation_is(["] + body + ["]))."]


def _action_lines(action: ActionTheory) -> list[str]:
    name = quote_atom(action.name)
    lines = _theory_lines(action, name)
    lines.append(f"action_observed({name}, {action.used}, {action.seen}).")
    lines.append(f"action_preserves({name}, {_list_text(action.preserves)}).")
    lines.append(f"action_changes({name}, {_list_text(action.changes)}).")
    if action.adds:
        lines.append(f"action_adds({name}, {_list_text(action.adds)}).")
    if action.deletes:
        lines.append(f"action_deletes({name}, {_list_text(action.deletes)}).")
    for feature, changed, used in action.support:
        lines.append(f"effect_support({name}, {feature_text(feature)}, {changed}, {used}).")
    return lines


def to_prolog(theory: Theory) -> str:
    """The theory file, byte for byte (module docs)."""
    theory = canonical(theory)
    blocks = ["\n".join(_action_lines(a)) for a in theory.actions]
    head = "\n".join(_header(theory))
    return head + "\n" + "".join(block + "\n\n" for block in blocks).removesuffix("\n")


# --------------------------------------------------------------------------
# Writing JSON
# --------------------------------------------------------------------------


def _candidate_json(candidate: Candidate) -> dict:
    return {"head": term_to_text(candidate.head, 999), "constants": dict(candidate.constants)}


def _action_json(action: ActionTheory) -> dict:
    return {
        "name": action.name,
        "params": list(action.params),
        "relations": [
            {"feature": feature_text(f), "candidates": [_candidate_json(c) for c in cands]}
            for f, cands in action.relations
        ],
        "used": action.used,
        "seen": action.seen,
        "preserves": [feature_text(f) for f in action.preserves],
        "changes": [feature_text(f) for f in action.changes],
        "adds": [feature_text(f) for f in action.adds],
        "deletes": [feature_text(f) for f in action.deletes],
        "support": [{"feature": feature_text(f), "changed": c, "used": u} for f, c, u in action.support],
    }


def to_json(theory: Theory) -> str:
    """The theory as JSON (schema in the module docs)."""
    theory = canonical(theory)
    document = {
        "format": "evolt-theory",
        "version": JSON_VERSION,
        "inputs": list(theory.inputs),
        "bk": list(theory.bk),
        "refine": theory.refine,
        "atol": float(theory.atol),
        "rtol": float(theory.rtol),
        "min_support": float(theory.min_support),
        "actions": [_action_json(a) for a in theory.actions],
    }
    return json.dumps(document, sort_keys=True, indent=2, allow_nan=False) + "\n"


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


_INPUTS_LINE = re.compile(r"%\s*inputs:(?P<rest>.*)\Z")
_SETTINGS_LINE = re.compile(
    r"%\s*refine:\s*(?P<refine>[^\s;]+)\s*;\s*atol:\s*(?P<atol>[^\s;]+)\s*;\s*rtol:\s*(?P<rtol>[^\s;]+)"
    r"(?:\s*;\s*min-support:\s*(?P<min_support>[^\s;]+))?\s*\Z"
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
    first: Struct | None = None


def _count(term: Term, what: str, ind: tuple[str, int]) -> int:
    if isinstance(term, Num) and isinstance(term.value, int) and term.value >= 0:
        return term.value
    raise _shape_error(f"{what} must be an integer >= 0", term, ind)


def _is_ground(term: Term) -> bool:
    if isinstance(term, Var):
        return False
    if isinstance(term, Struct):
        return all(_is_ground(a) for a in term.args)
    return True


def _feature(term: Term, ind: tuple[str, int]) -> Term:
    if isinstance(term, (Atom, Struct)) and _is_ground(term) and term != Atom("[]"):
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
    if (
        isinstance(term, Struct)
        and term.name == "="
        and len(term.args) == 2
        and isinstance(term.args[0], Atom)
        and isinstance(term.args[1], Num)
    ):
        return (term.args[0].name, term.args[1].value)
    raise _shape_error("a constant must be written 'Name' = Number", term, ind)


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
    candidates = tuple(_candidate(c, ind) for c in _items(items[1], "the candidate list", ind))
    _unique([candidate_term(c) for c in candidates], lambda t: term_to_text(t, 999), "candidate")
    return _feature(items[0], ind), candidates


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
_LOG_HINT = "this looks like a log file; `evolt diff` compares theory files written by `evolt learn`"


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
    )


def theory_from_clauses(clauses: Iterable[Term], header: Header = Header()) -> Theory:
    """Rebuild the model from parsed clauses (sorted, constants as written)."""
    actions: dict[str, _Action] = {}
    for clause in clauses:
        _add_fact(actions, _check_clause(clause))
    theory = Theory(
        actions=tuple(_finish(name, entry) for name, entry in actions.items()),
        inputs=header.inputs,
        bk=header.bk,
        refine=header.refine,
        atol=header.atol,
        rtol=header.rtol,
        min_support=header.min_support,
    )
    return _sorted_theory(theory, lambda cs: tuple(sorted(cs)))


def read_theory(source: str | os.PathLike[str], file: str | None = None) -> Theory:
    """Read a theory: ``source`` is the file's text (a ``str``) or a path (``os.PathLike``).

    ``file`` names the text in error positions (default ``<string>``, or the
    path).  Errors: :class:`~evolt_cli.errors.ParseError` for bad syntax or an
    unreadable file, :class:`~evolt_cli.errors.DataError` for facts that are
    not a theory's.
    """
    if isinstance(source, os.PathLike):
        name = file or os.fspath(source)
        text = read_source(source)
    else:
        name = file or "<string>"
        text = source
    header = read_header(text, name)
    return theory_from_clauses(parse_text(text, name), header)


def read_theory_file(path: str | os.PathLike[str]) -> Theory:
    """Read the theory file at ``path``."""
    return read_theory(Path(path), os.fspath(path))
