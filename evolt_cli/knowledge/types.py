"""The type system (docs/background-knowledge.md#types): data, declared in background knowledge.

Types form a small hierarchy that background knowledge declares with facts:

* ``type(num).`` -- a base type;
* ``type(dist, num).`` -- ``dist`` is a subtype of ``num``;
* ``type(pos, [num, num]).`` -- a product type, a list of two ``num``;
* ``alias(angl, angle).`` -- another spelling of a type;
* ``class(arith, [num, pos, dist]).`` -- a named set of types, usable wherever
  a relation declares an argument type.

A value of type ``t`` *matches* an argument declared ``s`` when ``t = s``, when
``t`` is a (transitive) subtype of ``s``, or when ``s`` is a class containing
``t`` or one of its supertypes.  Matching is what keeps the hypothesis space
small: a relation over positions is never tried on an angle.

Validation checks a logged value against its type and normalises it: a
``num`` must be a number, a ``bool`` 0 or 1, an ``obj`` an atom (a one-atom
list ``[ball]`` is the same object as ``ball``), a product a list of the right
length whose items validate against the component types.  A subtype is
validated as its base type; a user's own base type accepts any ground term.

>>> ts = TypeSystem.standard_core()
>>> ts.matches("dist", "num"), ts.matches("num", "dist")
(True, False)
>>> ts.validate(Struct("[|]", (Atom("ball"), Atom("[]"))), "obj")
Atom(name='ball')
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass, field
from typing import Mapping, Sequence

from ..syntax.terms import Atom, Num, Pos, Struct, Term, is_ground, list_items


@dataclass(frozen=True, slots=True)
class Value:
    """A validated data value: plain content plus its resolved type name."""

    term: Term
    type: str


@dataclass
class TypeSystem:
    supertype: dict[str, str | None] = field(default_factory=dict)
    products: dict[str, tuple[str, ...]] = field(default_factory=dict)
    aliases: dict[str, str] = field(default_factory=dict)
    classes: dict[str, frozenset[str]] = field(default_factory=dict)
    where: dict[str, Pos | None] = field(default_factory=dict)

    @classmethod
    def standard_core(cls) -> "TypeSystem":
        """The paper's table without reading ``bk/std.pl`` (for tests and doctests)."""
        ts = cls()
        for name, sup in [("num", None), ("dist", "num"), ("angle", "num"), ("bool", None), ("obj", None)]:
            ts.supertype[name] = sup
        ts.supertype["pos"] = None
        ts.products["pos"] = ("num", "num")
        ts.aliases.update({"angl": "angle", "truthVal": "bool"})
        ts.classes.update(
            {
                "arith": frozenset({"num", "pos", "dist"}),
                "comp": frozenset({"num", "obj"}),
                "spatial": frozenset({"pos", "dist", "angle", "obj"}),
                "logic": frozenset({"bool", "obj"}),
            }
        )
        return ts

    # -- declarations ------------------------------------------------------
    def add_declaration(self, term: Term, pos: Pos | None = None) -> bool:
        """Record ``type/1,2``, ``alias/2`` or ``class/2``; False if ``term`` is none of them.

        Raises ``ValueError`` with a message for a malformed declaration.
        """
        if isinstance(term, Struct) and term.name == "type" and len(term.args) in (1, 2):
            self._declare_type(term, pos)
            return True
        if isinstance(term, Struct) and term.name == "alias" and len(term.args) == 2:
            new, old = term.args
            if not (isinstance(new, Atom) and isinstance(old, Atom)):
                raise ValueError("alias/2 takes two type names: alias(New, Existing)")
            self.aliases[new.name] = old.name
            self.where.setdefault(new.name, pos)
            return True
        if isinstance(term, Struct) and term.name == "class" and len(term.args) == 2:
            name, members = term.args
            items = list_items(members)
            if not isinstance(name, Atom) or items is None or not all(isinstance(i, Atom) for i in items):
                raise ValueError("class/2 takes a name and a list of type names: class(arith, [num, pos])")
            old = self.classes.get(name.name, frozenset())
            self.classes[name.name] = old | {i.name for i in items}  # type: ignore[union-attr]
            self.where.setdefault(name.name, pos)
            return True
        return False

    def _declare_type(self, term: Struct, pos: Pos | None) -> None:
        name = term.args[0]
        if not isinstance(name, Atom):
            raise ValueError("a type name must be an atom: type(num). or type(dist, num).")
        self.where.setdefault(name.name, pos)
        if len(term.args) == 1:
            self.supertype.setdefault(name.name, None)
            return
        spec = term.args[1]
        if isinstance(spec, Atom) and spec.name != "[]":
            self.supertype[name.name] = spec.name
            return
        items = list_items(spec)
        if not items or not all(isinstance(i, Atom) for i in items):
            raise ValueError(
                "type/2 takes a supertype or a list of component types: type(dist, num). type(pos, [num, num])."
            )
        self.supertype[name.name] = None
        self.products[name.name] = tuple(i.name for i in items)  # type: ignore[union-attr]

    # -- queries -----------------------------------------------------------
    def resolve(self, name: str) -> str | None:
        """The type or class a name stands for (aliases followed), or None."""
        seen = set()
        while name in self.aliases and name not in seen:
            seen.add(name)
            name = self.aliases[name]
        if name in self.supertype or name in self.classes:
            return name
        return None

    def is_type(self, name: str) -> bool:
        return self.resolve(name) in self.supertype

    def is_class(self, name: str) -> bool:
        resolved = self.resolve(name)
        return resolved is not None and resolved in self.classes and resolved not in self.supertype

    def ancestors(self, name: str) -> tuple[str, ...]:
        """``name`` and its supertypes, nearest first."""
        chain = []
        current: str | None = self.resolve(name)
        while current is not None and current not in chain:
            chain.append(current)
            current = self.supertype.get(current)
        return tuple(chain)

    def common_supertype(self, a: str, b: str) -> str | None:
        """The most specific type of which both ``a`` and ``b`` are (``truck``, ``plane`` -> ``vehicle``), or None.

        >>> ts = TypeSystem.standard_core()
        >>> ts.common_supertype("dist", "angle"), ts.common_supertype("dist", "obj")
        ('num', None)
        """
        if a == b:
            return a
        theirs = self.ancestors(b)
        return next((t for t in self.ancestors(a) if t in theirs), None)

    def matches(self, value_type: str, declared: str) -> bool:
        """Does a value of ``value_type`` fit an argument declared ``declared``?"""
        target = self.resolve(declared)
        if target is None:
            return False
        chain = self.ancestors(value_type)
        if target in chain:
            return True
        members = self.classes.get(target)
        if members is None:
            return False
        resolved_members = {self.resolve(m) or m for m in members}
        return any(t in resolved_members for t in chain)

    def known_types(self) -> tuple[str, ...]:
        return tuple(sorted(set(self.supertype) | set(self.aliases)))

    def closest(self, name: str) -> str | None:
        names = [n for n in list(self.known_types()) + sorted(self.classes) if n != name]
        found = difflib.get_close_matches(name, names, n=1, cutoff=0.5)
        return found[0] if found else None

    def unknown_type_hint(self, name: str) -> str:
        guess = self.closest(name)
        known = ", ".join(self.known_types())
        if guess:
            return f"did you mean '{guess}'? known types: {known}"
        return f"known types: {known}; declare new ones with type/1 or type/2"

    # -- validation --------------------------------------------------------
    def validate(self, term: Term, type_name: str) -> Term:
        """Check ``term`` against ``type_name`` and return its normal form.

        Raises ``ValueError`` with a user-facing message when it does not fit.
        """
        resolved = self.resolve(type_name)
        if resolved is None or resolved not in self.supertype:
            raise ValueError(f"unknown type '{type_name}'")
        base = self.ancestors(resolved)
        for t in base:
            if t in self.products:
                return self._validate_product(term, t, type_name)
        root = base[-1]
        return self._validate_base(term, root, type_name)

    def _validate_product(self, term: Term, product: str, shown: str) -> Term:
        components = self.products[product]
        items = list_items(term)
        if items is None or len(items) != len(components):
            raise ValueError(f"{_article(shown)} {shown} value is a list of {len(components)} ({', '.join(components)})")
        return _rebuild_list(tuple(self.validate(i, c) for i, c in zip(items, components)))

    def _validate_base(self, term: Term, root: str, shown: str) -> Term:
        if root == "num":
            if not isinstance(term, Num):
                raise ValueError(f"{_article(shown)} {shown} value must be a number")
            return term
        if root == "bool":
            if not (isinstance(term, Num) and term.value in (0, 1)):
                raise ValueError(f"{_article(shown)} {shown} value must be 0 or 1")
            return Num(int(term.value), term.pos)
        if root == "obj":
            items = list_items(term)
            if items is not None and len(items) == 1:
                term = items[0]
            if not isinstance(term, Atom):  # [] and '[]' are objects too (two of them, as in SWI-Prolog 7)
                raise ValueError(f"{_article(shown)} {shown} value must be an atom (an object identifier)")
            return term
        if not is_ground(term):
            raise ValueError(f"{_article(shown)} {shown} value must not contain variables")
        return term


def _article(word: str) -> str:
    return "an" if word[:1].lower() in "aeiou" else "a"


def _rebuild_list(items: tuple[Term, ...]) -> Term:
    result: Term = Atom("[]")
    for item in reversed(items):
        result = Struct("[|]", (item, result))
    return result




def declared_params(
    predicates: Mapping[tuple[str, int], Sequence], types: TypeSystem, action: str, seen: Sequence[str]
) -> tuple[str, ...]:
    """An action's parameter types, widened to its declared signature (docs/planning.md#import).

    ``seen``: the most specific common supertype of the types seen at each
    position.  Background knowledge may declare an action's signature,
    ``pddl_action(drive, [truck, place, place]).`` (``evolt import pddl``
    writes one per PDDL action): a position whose seen type is the declared
    type or under it then has the declared type, since the domain says any
    ``place`` may be passed there, whatever the training problems happened to
    pass (only cities, say).  A problem declares its objects' types and a
    trajectory only implies them, so without this rule plans and their
    trajectories could learn different types.  A seen type that is not under
    the declared one, an unknown declared type, or a declaration of another
    length leaves the seen types as they are.
    """
    for clause in predicates.get(("pddl_action", 2), ()):
        head = getattr(clause, "head", None)
        if not (isinstance(head, Struct) and isinstance(head.args[0], Atom) and head.args[0].name == action):
            continue
        declared = list_items(head.args[1])
        if declared is None or len(declared) != len(seen) or not all(isinstance(d, Atom) for d in declared):
            continue
        out = []
        for mine, d in zip(seen, declared):
            wide = types.resolve(d.name)  # type: ignore[union-attr]
            out.append(wide if wide is not None and wide in types.supertype and types.matches(mine, wide) else mine)
        return tuple(out)
    return tuple(seen)
