"""The term model: what every EVOLT file is made of.

Everything EVOLT reads is a Prolog term, and it is represented by four small
immutable classes:

* :class:`Atom` -- a constant symbol (``foo``, ``'Huey'``, ``[]``; the
  quoted ``'[]'`` is another atom, named :data:`QUOTED_NIL`);
* :class:`Num` -- a number; Python ``int`` stays ``int`` and ``float`` stays
  ``float``, so ``3`` and ``3.0`` print differently but compare equal;
* :class:`Var` -- a logic variable; ``serial`` tells renamed copies of the same
  source variable apart (0 for a variable as written in a file);
* :class:`Struct` -- a compound term ``name(arg, ...)``.  Lists are the usual
  cons cells ``'[|]'(Head, Tail)`` ending in ``[]``; typed values are the
  operator term ``':'(Value, Type)``.

Source positions are carried along (``pos``) but excluded from equality and
hashing, so two terms read from different places compare equal when they are
the same term.  ``depth`` on a :class:`Struct` is the nesting depth the parser
computed; it lets the parser refuse absurdly deep terms before any recursive
code sees them.

>>> mklist([Num(1), Num(2)]) == Struct("[|]", (Num(1), Struct("[|]", (Num(2), NIL))))
True
>>> Num(3) == Num(3.0)
True
>>> list_items(mklist([Atom("a")]))
(Atom(name='a'),)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable, Union

from ..errors import Pos


@dataclass(frozen=True, slots=True)
class Atom:
    name: str
    pos: Pos | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True, slots=True)
class Num:
    value: int | float
    pos: Pos | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True, slots=True)
class Var:
    name: str
    serial: int = 0
    pos: Pos | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True, slots=True)
class _Compound:
    """The fields of :class:`Struct` (the dataclass: equality, repr, pickling)."""

    name: str
    args: tuple["Term", ...]
    pos: Pos | None = field(default=None, compare=False, repr=False)
    depth: int = field(default=1, compare=False, repr=False)

    @property
    def arity(self) -> int:
        return len(self.args)


class Struct(_Compound):
    """A compound term; its hash is worked out once.

    Feature ids such as ``at(truck1, depot2)`` are dict keys all through
    learning, and the generated hash walks the whole term at every lookup.
    The hash is the generated one's value, kept in a slot that is no field:
    never compared, printed or pickled (a hash of text differs between
    processes), set by the first ``hash``.
    """

    __slots__ = ("_hash",)

    def __hash__(self) -> int:
        try:
            return self._hash
        except AttributeError:
            h = hash((self.name, self.args))
            object.__setattr__(self, "_hash", h)
            return h


Term = Union[Atom, Num, Var, Struct]

NIL = Atom("[]")
CONS = "[|]"

QUOTED_NIL = "\x00'[]'"
"""The name under which the quoted atom ``'[]'`` is kept.

In SWI-Prolog 7 ``[]`` is the empty list, a constant of its own, and
``'[]'`` an ordinary atom: ``'[]' == []`` fails.  EVOLT keeps them apart the
same way: the reader names the atom ``'[]'`` by this string (which no other
atom can have: the reader refuses it) and the printer writes it back as
``'[]'``."""


def mklist(items: Iterable[Term], tail: Term = NIL) -> Term:
    """Build a Prolog list from ``items`` ending in ``tail``."""
    result = tail
    for item in reversed(tuple(items)):
        result = Struct(CONS, (item, result))
    return result


def list_items(term: Term) -> tuple[Term, ...] | None:
    """The elements of a proper list, or ``None`` if ``term`` is not one."""
    items = []
    while isinstance(term, Struct) and term.name == CONS and len(term.args) == 2:
        items.append(term.args[0])
        term = term.args[1]
    if term == NIL:
        return tuple(items)
    return None


def is_typed(term: Term) -> bool:
    """``Value:Type`` -- the postfix typed-value notation."""
    return isinstance(term, Struct) and term.name == ":" and len(term.args) == 2


def is_ground(term: Term) -> bool:
    """No variable anywhere in ``term`` (iterative: deep terms are fine).

    >>> is_ground(Struct("f", (Atom("a"), mklist([Num(1)])))), is_ground(Struct("f", (Var("X"),)))
    (True, False)
    """
    stack = [term]
    while stack:
        t = stack.pop()
        if isinstance(t, Var):
            return False
        if isinstance(t, Struct):
            stack.extend(t.args)
    return True


def variable_names(*terms: Term) -> set[str]:
    """The names of the variables in ``terms`` (iterative).

    >>> sorted(variable_names(Struct("f", (Var("X"), mklist([Var("Y")]))), Var("X")))
    ['X', 'Y']
    """
    names: set[str] = set()
    stack = list(terms)
    while stack:
        t = stack.pop()
        if isinstance(t, Var):
            names.add(t.name)
        elif isinstance(t, Struct):
            stack.extend(t.args)
    return names
