"""The names and declarations of an exported PDDL domain (shared by :mod:`~evolt_cli.pddl.writer`).

:class:`Declarations` collects, while the actions are written, what the
domain must declare: each predicate and function with its kind (``bool`` or
``num``), arity and the parameter types seen at each argument, the
requirements, and the names renamed because PDDL or EVOLT reserves them
(``either``, ``param``) or PDDL cannot spell them (``fuel/2``): renamed the
same way each time, never dropped.  :func:`feature_kinds` tells numeric
features from predicates by the candidates that change them;
:func:`bk_signature` reads the signature and object types that ``evolt
import pddl`` wrote into the BK.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

from ..knowledge.bk import BackgroundKnowledge
from ..sld.constants import is_binding
from ..sld.termops import param_index as termops_param_index
from ..syntax.terms import Atom, Num, Struct, Term, list_items
from ..theory import Candidate, Theory
from . import numeric as nm

BOOL_RELATIONS = {"became_true": "add", "became_false": "delete"}
ARITH_RELATIONS = {"incremented", "decremented", "offset", "scaled", "set_to_constant"}
BOUND_RELATIONS = {"plus_feature", "minus_feature", "set_to_feature", "scaled_feature", "plus_product", "minus_product", "offset_feature"}
PARAMETER_RELATIONS = {"add_to", "sub_from", "mult_by", "set_to", "scaled_add"}
MAPPED = frozenset(BOOL_RELATIONS) | ARITH_RELATIONS | BOUND_RELATIONS | {"toggled"}
_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_-]*\Z")
_RESERVED = frozenset(
    "and or not imply exists forall when either object number define domain problem "
    "increase decrease assign scale-up scale-down param".split()
)


def pddl_name(name: str) -> bool:
    """Whether ``name`` can stand in PDDL as it is (not a keyword of PDDL or EVOLT)."""
    return bool(_NAME.match(name)) and name.lower() not in _RESERVED


@dataclass(frozen=True, slots=True)
class Exported:
    text: str
    left_out: int  # candidates and tests with no PDDL form (comments)
    actions_left_out: int = 0  # actions not written because a part of them is not safe


def domain_name(path: str) -> str:
    """A PDDL name from a file name: ``expected-lifted.pl`` -> ``expected-lifted``."""
    stem = re.sub(r"[^A-Za-z0-9_-]", "-", Path(path).stem) or "evolt"
    return stem if stem[0].isalpha() else "d-" + stem


def pddl_number(value: int | float) -> str:
    """A number as PDDL writes it, exactly: no exponent, ``(- 2)`` for -2, ``(/ 2 3)`` for a fitted 0.666666667."""
    return nm.pddl_fraction(nm.rational(value))


param_index = termops_param_index  # the one rule of param(I) (evolt_cli.sld.termops)


def name_of(feature: Term) -> str:
    return feature.name if isinstance(feature, (Atom, Struct)) else ""


def names_objects(term: Term) -> bool:
    """Does the feature id or test name an object that is not a parameter (``at(hoist1, d0)``, ``param(1) = rover1``)?"""
    if isinstance(term, Struct) and term.name in ("=", "\\=") and len(term.args) == 2 and param_index(term.args[0]):
        value = term.args[1]
        while isinstance(value, Struct) and value.name == ":" and len(value.args) == 2:
            value = value.args[0]
        return isinstance(value, Atom)
    todo = [term]
    while todo:
        t = todo.pop()
        if isinstance(t, Struct) and t.name not in ("param", ":"):
            features = t.args if t.name in ("=", "\\=", ">=", "=<", ">", "<", "=:=", "+", "-", "*", "/", "present", "absent") else ()
            todo.extend(features)
            if not features:
                if any(isinstance(a, Atom) and not isinstance(a, Num) for a in t.args):
                    return True
    return False


@dataclass
class Declarations:
    """What the actions need declared, gathered while they are written."""

    kinds: dict[str, tuple[str, int]] = field(default_factory=dict)  # name -> (bool|num, arity)
    arg_types: dict[str, list[set[str]]] = field(default_factory=dict)  # name -> per argument, parameter types
    constants: set[str] = field(default_factory=set)
    types: set[str] = field(default_factory=set)
    requirements: set[str] = field(default_factory=lambda: {":strips"})
    renamed: dict[str, str] = field(default_factory=dict)
    left_out: int = 0
    costs: list[bool] = field(default_factory=list)  # per use of total-cost: a non-negative constant increase?
    allow_constants: bool = True
    reserved: frozenset[str] = frozenset()  # names the theory may write as they are, lower-cased: never a renaming's target

    plain: dict[str, str] = field(default_factory=dict)  # lower-cased -> the name written as it is

    def symbol(self, name: str) -> str:
        """The PDDL name of a theory name (renamed when PDDL cannot take it, the same each time).

        PDDL names are case-insensitive: of two names that differ only in case
        (``Huey``, ``huey``) the first one asked for is written as it is, the
        other renamed.
        """
        if name not in self.renamed and pddl_name(name) and self.plain.setdefault(name.lower(), name) == name:
            return name
        if name not in self.renamed:
            base = re.sub(r"[^A-Za-z0-9_-]", "-", name).strip("-") or "f"
            base = base if base[0].isalpha() else "f-" + base
            k, new = 1, base
            # '' becomes f, unless the theory has an f (or an F: PDDL names are case-insensitive) of its own
            taken = {n.lower() for n in self.renamed.values()} | self.reserved
            while not pddl_name(new) or new.lower() in taken:
                new, k = f"{base}-{k}", k + 1
            self.renamed[name] = new
        return self.renamed[name]

    def atom(self, feature: Term, kind: str, params: Sequence[str] = (), declare: bool = True) -> str | None:
        """The feature as a PDDL atom of ``kind`` (declared), or ``None`` when it has no PDDL form."""
        if isinstance(feature, Atom):
            name, args = feature.name, ()
        elif isinstance(feature, Struct) and feature.name not in ("/", ":", "[|]", "param", "-", "+", "*"):
            name, args = feature.name, feature.args
        else:
            return None
        words, types = [], []
        for arg in args:
            index = param_index(arg)
            if index is not None:
                words.append(f"?p{index}")
                types.append(params[index - 1] if index <= len(params) else "obj")
            elif isinstance(arg, Atom) and pddl_name(arg.name) and self.allow_constants:
                words.append(arg.name)
                types.append("obj")
            else:
                return None
        if name == "[]" or self.kinds.get(name, (kind, len(args))) != (kind, len(args)):
            return None  # already declared with another kind or arity
        if declare:
            self.kinds[name] = (kind, len(args))
            seen = self.arg_types.setdefault(name, [set() for _ in args])
            for s, t in zip(seen, types):
                s.add(t)
            self.constants.update(w for w in words if not w.startswith("?"))
            if kind == "num":
                self.requirements.add(":numeric-fluents" if name != "total-cost" else ":action-costs")
        return "(" + " ".join([self.symbol(name), *words]) + ")"


def theory_names(theory: Theory) -> frozenset[str]:
    """Every atom and functor name in the theory's actions (features, constants, tests, adds, deletes, ...), lower-cased."""
    todo: list = []
    for action in theory.actions:
        for field_name in ("relations", "requires", "when", "adds", "deletes", "preserves", "changes"):
            todo.extend(getattr(action, field_name, ()))
    out: set[str] = set()
    while todo:
        t = todo.pop()
        if isinstance(t, Atom):
            out.add(t.name)
        elif isinstance(t, Struct):
            out.add(t.name)
            todo.extend(t.args)
        elif isinstance(t, tuple):
            todo.extend(t)
        elif isinstance(t, Candidate):  # its relation and bound constants
            todo.append(t.head)
            todo.extend(v for _, v in t.constants)
    return frozenset(n.lower() for n in out)


def feature_kinds(theory: Theory) -> dict[str, str]:
    """Which feature names are numeric: read by an arithmetic relation or a binding."""
    out: dict[str, str] = {}
    for action in theory.actions:
        for feature, cands in action.relations:
            for c in cands:
                name = name_of(c.head)
                if name in ARITH_RELATIONS or name in BOUND_RELATIONS or name in PARAMETER_RELATIONS:
                    out[name_of(feature)] = "num"
                elif name in BOOL_RELATIONS or name == "toggled":
                    out.setdefault(name_of(feature), "bool")
                for _, v in c.constants:
                    if isinstance(v, (Atom, Struct)) and is_binding(v):  # a feature a relation reads is numeric
                        out[name_of(v)] = "num"
    return out


def bk_signature(bk: BackgroundKnowledge | None) -> tuple[dict[str, tuple[str, list[str]]], dict[str, str | None]]:
    """From the BK: name -> (kind, argument types) of ``pddl_predicate/2`` / ``pddl_function/2``, and types under obj."""
    out: dict[str, tuple[str, list[str]]] = {}
    types: dict[str, str | None] = {}
    if bk is None:
        return out, types
    for (name, arity), clauses in bk.predicates.items():
        if name in ("pddl_predicate", "pddl_function") and arity == 2:
            for c in clauses:
                head = getattr(c, "head", c)
                if isinstance(head, Struct) and isinstance(head.args[0], Atom):
                    items = list_items(head.args[1]) or []
                    out[head.args[0].name] = ("bool" if name == "pddl_predicate" else "num", [getattr(i, "name", "obj") for i in items])
    for t in bk.types.supertype:
        chain = bk.types.ancestors(t)
        if t != "obj" and "obj" in chain:
            types[t] = chain[1] if len(chain) > 1 else "obj"
    return out, types


def pddl_type(t: str) -> str:
    if t == "obj":
        return "object"
    return t[5:] if t.startswith("pddl_") and t[5:] in ("num", "dist", "angle", "angl", "pos", "bool", "obj") else t


class Unsafe(Exception):
    """A part of an action that cannot be written safely (the message says which)."""


def plain_value(term: Term) -> Term:
    while isinstance(term, Struct) and term.name == ":" and len(term.args) == 2:
        term = term.args[0]
    return term


