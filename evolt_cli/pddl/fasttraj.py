"""A trajectory of the regular shape, read by regular expressions: the fast path of :func:`~evolt_cli.pddl.importer.read_trajectory`.

Nearly every trajectory file is one list of ``(:init ITEM...)``, then
``(operator: (NAME OBJ...))`` and ``(:state ITEM...)`` alternately, where an
ITEM is an atom ``(p o1 ..)`` or a fluent ``(= (f o1 ..) V)``.
:func:`regular` matches that shape on the lower-cased text, its ``;``
comments left out
(:data:`_INIT`, then :data:`_STEP` for each step, :data:`_END`), takes a
state's items with one ``findall`` of :data:`_ITEM` over its body, and
remembers what each item's text gave (checked against the domain the first
time, :func:`_item`: a declared predicate or function, its number of
arguments, a finite number), so a state whose items were all seen before
costs one ``map`` of dictionary look-ups and builds no s-expression nodes.

It never raises and never guesses: a text of any other shape (a nested
term, a stray word, an unbalanced parenthesis) and any item or
operator the domain would refuse give ``None``, and the importer then reads
the text the plain way (:func:`~evolt_cli.pddl.sexpr.parse_sexprs` and its
checks), which accepts what this path accepts with the same result (a
property test compares the two on generated texts) and locates every error.
"""

from __future__ import annotations

import math
import re

from .logtext import State, Step
from .reading import Domain, Signature
from .sexpr import number

# an item: (= (WORDS) VALUE) or (WORDS); a body: items separated by blanks (nothing else: no stray word)
_ITEM_TEXT = r"\((?:\s*=\s*\([^()]*\)\s*[^\s()]+\s*|[^()]*)\)"
_BODY = r"(?:\s*" + _ITEM_TEXT + r")*\s*"
_INIT = re.compile(r"\s*\(\s*\(\s*:init(?=[\s()])(" + _BODY + r")\)")
_STEP = re.compile(r"\s*\(\s*operator:\s*\(([^()]*)\)\s*\)\s*\(\s*:state(?=[\s()])(" + _BODY + r")\)")
_END = re.compile(r"\s*\)\s*")
_COMMENT = re.compile(r";[^\n]*")
_ITEM = re.compile(_ITEM_TEXT)
_PARTS = re.compile(r"\((?:\s*=\s*\(([^()]*)\)\s*([^\s()]+)\s*|([^()]*))\)")


def _ground(words: list[str], table: dict[str, Signature]) -> tuple[str, ...] | None:
    """``(name, obj, ..)`` when ``name`` is declared in ``table`` with that many parameters, else None."""
    if not words or words[0] == "=":
        return None
    sig = table.get(words[0])
    if sig is None or len(words) - 1 != len(sig.params):
        return None
    return tuple(words)


def _item(item: str, domain: Domain) -> tuple | None:
    """What an item's text is: ``(None, atom)`` or ``(fluent, value)``; None for one the domain refuses."""
    inner, value, flat = _PARTS.fullmatch(item).groups()
    if flat is not None:  # an atom (p o1 ..)
        atom = _ground(flat.split(), domain.predicates)
        return None if atom is None else (None, atom)
    fluent = _ground(inner.split(), domain.functions)
    v = number(value)
    return None if fluent is None or v is None or math.isinf(v) else (fluent, v)


def _state(text: str, start: int, end: int, domain: Domain, seen: dict[str, tuple]) -> State | None:
    items = _ITEM.findall(text, start, end)
    got = list(map(seen.get, items))
    if None in got:  # an item not seen before: checked once
        for i, item in enumerate(items):
            if got[i] is None:
                known = seen.get(item) or _item(item, domain)
                if known is None:
                    return None
                got[i] = seen[item] = known
    atoms = frozenset([g[1] for g in got if g[0] is None])
    fluents = dict([g for g in got if g[0] is not None])
    return State(atoms, tuple(sorted(fluents.items())))


def regular(text: str, domain: Domain, actions: dict[str, Signature]) -> tuple[State, tuple[Step, ...]] | None:
    """The initial state and the steps of a trajectory text of the regular shape (module docstring), else None."""
    low = text.lower()
    if ";" in low:  # a comment runs to the end of its line, as for the plain reader (a ';' is never inside a token)
        low = _COMMENT.sub("", low)
    m = _INIT.match(low)
    if m is None:
        return None
    seen: dict[str, tuple] = {}  # an item's text -> (None, atom) or (fluent, value)
    init = _state(low, m.start(1), m.end(1), domain, seen)
    if init is None:
        return None
    steps = []
    pos = m.end()
    step = _STEP.match
    while (m := step(low, pos)) is not None:
        op = _ground(m.group(1).split(), actions)
        after = _state(low, m.start(2), m.end(2), domain, seen) if op is not None else None
        if after is None:
            return None
        steps.append(Step(op[0], op[1:], after))
        pos = m.end()
    if _END.fullmatch(low, pos) is None:
        return None
    return init, tuple(steps)
