"""Writing a theory as a Prolog file (docs/theories.md).

:func:`to_prolog` first makes the model canonical
(:func:`~evolt_cli.theory.model.canonical`), then writes the header comment
lines and one block of facts per action, in a fixed layout, so the same
meaning always gives the same bytes.

The layout::

    % EVOLT theory. Do not edit: regenerate with `evolt learn`.
    % inputs: data/robot/states.pl data/robot/actions.pl; bk: bk/std.pl bk/robot.pl
    % refine: intersect; atol: 1e-09; rtol: 1e-09; max-steps: 100000
    :- discontiguous((action_theory/3, action_observed/3, action_preserves/2, action_changes/2)).
    action_theory(move_forward, [P1:dist], relation_is([
        [r_pos, [where(travel_x([_X1, Y]:pos, P1:dist, [_X2, Y]:pos), ['C' = 2])]]
    ])).
    action_observed(move_forward, 12, 12).
    action_preserves(move_forward, [obj_grab/1, obj_num, r_orient]).
    action_changes(move_forward, [r_pos]).

    action_theory(wait, [], relation_is([])).
    ...

* Header line 3 holds ``; min-support: P`` only when ``refine`` is
  ``changed``, then always ``; max-steps: N`` (the learner's step budget), then
  ``; conditions: max-tests K`` only when :attr:`Theory.max_tests` is set
  (then ``; precondition-degree D`` when :attr:`Theory.precondition_degree` is),
  then ``; no-lift`` only when the theory was learned without lifted feature
  ids (:attr:`Theory.lift` false, ``--no-lift``).
  Header numbers are Python's ``repr`` of the float (the shortest
  text that reads back as the same float): ``1e-09``, ``0.001``, ``2.5e-07``,
  ``1.0``.  Paths in the ``inputs``/``bk`` line are separated by one space and
  single-quoted (Prolog style, ``\\'`` and ``\\\\`` escapes) only when they
  contain white space, a quote, a backslash or ``;``.
* The file must consult in SWI-Prolog without a single warning.  So a
  ``:- discontiguous((p/N, ...)).`` directive follows the header, naming the
  predicates the file uses (the facts of one action stand together, so those
  of one predicate do not), and a variable that occurs only once in its clause
  is written ``_Name`` (``[_P1:obj]``, ``released(_O:obj, none:obj)``): a
  singleton otherwise.  Both are layout: the reader drops the ``_`` again.
* One blank line separates two actions; the file ends with one newline.
* An action without surviving candidates writes ``relation_is([])`` on one
  line; otherwise each ``[Feature, Candidates]`` pair has a line of its own.
* ``action_observed``, ``action_preserves`` and ``action_changes`` are always
  written; then the conditions (docs/theories.md#conditions), one
  ``action_when(Name, Feature, [Test, ...])`` per entry of
  :attr:`ActionTheory.when` and ``action_requires(Name, [Test, ...])`` when
  :attr:`ActionTheory.requires` is not empty, tests as Prolog goals with the
  standard operators (``front \\= wall``, ``battery >= 20``,
  ``\\+ clear_ahead(r_pos)``); ``action_adds`` and ``action_deletes`` only
  when not empty; then one ``effect_support/4`` per entry of
  :attr:`ActionTheory.support` (the learner fills it only under
  ``--refine changed``).
* Feature ids ``F/N`` print without spaces around ``/`` (``obj_grab/1``).
"""

from __future__ import annotations

import re
from types import MappingProxyType
from typing import Iterable, Sequence

from ..syntax.printer import quote_atom, term_to_text
from ..syntax.terms import Atom, Struct, Term, Var, list_items, mklist
from .model import (
    BANNER,
    ActionTheory,
    Candidate,
    Theory,
    candidate_text,
    canonical,
    feature_text,
    format_header_number,
    test_text,
)

def _list_text(features: Iterable[Term]) -> str:
    return "[" + ", ".join(feature_text(f) for f in features) + "]"


def _params_text(params: Sequence[str], singletons: frozenset[str]) -> str:
    items = [Struct(":", (_mark(Var(f"P{i}"), singletons), Atom(t))) for i, t in enumerate(params, 1)]
    return term_to_text(mklist(items))


# --------------------------------------------------------------------------
# Singletons: SWI-Prolog warns about a variable that occurs once in a clause
# --------------------------------------------------------------------------


def _count_vars(term: Term, counts: dict[str, int]) -> None:
    stack = [term]
    while stack:
        t = stack.pop()
        if isinstance(t, Var):
            if t.name != "_":
                counts[t.name] = counts.get(t.name, 0) + 1
        elif isinstance(t, Struct):
            stack.extend(t.args)


def _singletons(terms: Iterable[Term], params: Sequence[str] = ()) -> frozenset[str]:
    """Names of the variables that occur exactly once in one clause made of ``terms`` (and ``P1..Pk``)."""
    counts: dict[str, int] = {f"P{i}": 1 for i in range(1, len(params) + 1)}
    for term in terms:
        _count_vars(term, counts)
    return frozenset(name for name, n in counts.items() if n == 1 and not name.startswith("_"))


def _mark(term: Term, singletons: frozenset[str]) -> Term:
    """``term`` with every singleton variable written ``_Name`` (the reader drops the ``_`` again)."""
    if not singletons:
        return term
    if isinstance(term, Var):
        return Var("_" + term.name, term.serial) if term.name in singletons else term
    if isinstance(term, Struct):
        return Struct(term.name, tuple(_mark(a, singletons) for a in term.args), term.pos, term.depth)
    return term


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
    settings += f"; max-steps: {theory.max_steps}"
    if theory.max_tests is not None:
        settings += f"; conditions: max-tests {theory.max_tests}"
        if theory.precondition_degree is not None:
            settings += f"; precondition-degree {theory.precondition_degree}"
    if not theory.lift:
        settings += "; no-lift"
    return [BANNER, f"% inputs:{inputs}; bk:{bk}", settings]


def _theory_lines(action: ActionTheory, name: str) -> list[str]:
    heads = [c.head for _, cands in action.relations for c in cands]
    singletons = _singletons(heads, action.params)
    params = _params_text(action.params, singletons)
    if not action.relations:
        return [f"action_theory({name}, {params}, relation_is([]))."]

    def text(c: Candidate) -> str:
        return candidate_text(Candidate(_mark(c.head, singletons), c.constants))

    pairs = [f"    [{feature_text(f)}, [{', '.join(text(c) for c in cands)}]]" for f, cands in action.relations]
    body = [line + "," for line in pairs[:-1]] + pairs[-1:]
    return [f"action_theory({name}, {params}, relation_is(["] + body + ["]))."]


def _action_lines(action: ActionTheory) -> list[str]:
    name = quote_atom(action.name)
    lines = _theory_lines(action, name)
    lines.append(f"action_observed({name}, {action.used}, {action.seen}).")
    lines.append(f"action_preserves({name}, {_list_text(action.preserves)}).")
    lines.append(f"action_changes({name}, {_list_text(action.changes)}).")
    for feature, tests in action.when:
        lines.append(f"action_when({name}, {feature_text(feature)}, {_tests_text(tests)}).")
    if action.requires:
        lines.append(f"action_requires({name}, {_tests_text(action.requires)}).")
    if action.adds:
        lines.append(f"action_adds({name}, {_list_text(action.adds)}).")
    if action.deletes:
        lines.append(f"action_deletes({name}, {_list_text(action.deletes)}).")
    for feature, changed, used in action.support:
        lines.append(f"effect_support({name}, {feature_text(feature)}, {changed}, {used}).")
    return lines


def _tests_text(tests: Sequence[Term]) -> str:
    marked = _mark(mklist(tests), _singletons(tests))
    return "[" + ", ".join(test_text(t) for t in list_items(marked) or ()) + "]"


# The facts a theory file may hold, in the order the writer writes them.
PREDICATES = (
    ("action_theory", 3), ("action_observed", 3), ("action_preserves", 2), ("action_changes", 2),
    ("action_when", 3), ("action_requires", 2), ("action_adds", 2), ("action_deletes", 2), ("effect_support", 4),
)  # fmt: skip


def _directive(blocks: Sequence[str]) -> str:
    """``:- discontiguous((p/N, ...)).`` for the predicates the file uses (SWI-Prolog warns otherwise)."""
    used = [f"{n}/{a}" for n, a in PREDICATES if any(line.startswith(n + "(") for b in blocks for line in b.split("\n"))]
    return f":- discontiguous(({', '.join(used)}))."


def to_prolog(theory: Theory) -> str:
    """The theory file, byte for byte (module docs)."""
    theory = canonical(theory)
    blocks = ["\n".join(_action_lines(a)) for a in theory.actions]
    head = _header(theory)
    if blocks:
        head.append(_directive(blocks))
    return "\n".join(head) + "\n" + "".join(block + "\n\n" for block in blocks).removesuffix("\n")


