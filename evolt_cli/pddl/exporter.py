"""PDDL out: a learned theory as a PDDL 2.1 domain (``evolt export pddl``).

Every action of the theory becomes a ``(:action ...)`` whose parameters are
``?p1 .. ?pk``: an ``obj`` parameter is an untyped PDDL object (the import's
convention, read backwards), any other type is declared in ``(:types ...)``.
Feature ids become PDDL atoms: ``current_load(param(3))`` is
``(current_load ?p3)``, ``'fuel-used'`` is ``(fuel-used)``, and a key that is
an atom (``at(t1, l1)``) is a PDDL constant.  Names are written as they are in
the theory, so what ``evolt import pddl`` quoted comes back unchanged.

**Effects.**  Per feature of ``relation_is``, one candidate is written: the
first, in the theory's order, among those read through another feature (the
docs/background-knowledge.md#bindings-which-feature-a-relation-read relations, which carry a binding), else the first with any PDDL form.
The other candidates with a PDDL form follow as ``; also fits:`` comments;
those without one as ``; left out:`` comments, and are counted.

==================================  =============================================
candidate                           PDDL effect on feature ``F``
==================================  =============================================
``became_true`` / ``became_false``  ``F`` / ``(not F)`` (F is a predicate)
``incremented`` / ``decremented``   ``(increase F 1)`` / ``(decrease F 1)``
``offset``, ``C``                   ``(increase F C)`` (``decrease`` when C < 0)
``scaled``, ``C``                   ``(assign F (* C F))``
``plus_feature`` / ``minus_feature``  ``(increase F G)`` / ``(decrease F G)``, ``'F' = G``
``set_to_feature``                  ``(assign F G)``
``scaled_feature``, ``C``           ``(increase F (* C G))``
``plus_product`` / ``minus_product``  ``(increase F (* G1 G2))`` / ``(decrease ...)``
==================================  =============================================

Relations that use a numeric action parameter (``add_to``, ``set_to``,
``scaled_add``, ...) have no PDDL 2.1 form: PDDL parameters are objects.
Features in ``action_adds`` / ``action_deletes`` that are not numeric become
add / delete effects (a feature that appears reads as an atom made true).
With ``--bk``, a relation of the table that a ``--bk`` file redefines is not
taken for the standard one and is left out.

**Preconditions** come from ``action_requires``: ``F = 1`` / ``F = 0`` on a
predicate is ``F`` / ``(not F)``, ``F = V`` on a number ``(= F V)``; tests with
no PDDL form (``present(F)``, condition relations, object values,
``param(I) = V``) are left out with a comment.  **Conditions**
(``action_when``) wrap the feature's effect in ``(when (and ...) effect)``,
``F >= V`` and ``F =< V`` included; a condition with a test that has no PDDL
form leaves the whole effect out, since dropping the test would make the
effect unconditional.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from decimal import Decimal
from pathlib import Path
from typing import Iterable, Mapping, Sequence

from ..knowledge.bk import STD_NAME, load_bk
from ..sld.constants import is_binding
from ..sld.termops import param_index
from ..pipeline.lifting import is_lifted
from ..syntax.printer import term_to_text
from ..syntax.terms import Atom, Num, Struct, Term
from ..theory import Theory, candidate_text, feature_text, read_theory_file

_BOOL = {"became_true": "add", "became_false": "delete"}
_ARITH = {"incremented", "decremented", "offset", "scaled"}
_BOUND = {"plus_feature", "minus_feature", "set_to_feature", "scaled_feature", "plus_product", "minus_product"}
_PARAMETER = {"add_to", "sub_from", "mult_by", "set_to", "scaled_add"}
MAPPED = frozenset(_BOOL) | _ARITH | _BOUND
_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_-]*\Z")
_RESERVED = frozenset(
    "and or not imply exists forall when either object number define domain problem "
    "increase decrease assign scale-up scale-down".split()
)


def pddl_name(name: str) -> bool:
    """Whether ``name`` can stand in PDDL as it is (not a keyword of the language)."""
    return bool(_NAME.match(name)) and name.lower() not in _RESERVED


@dataclass(frozen=True, slots=True)
class Exported:
    text: str
    left_out: int  # candidates and tests with no PDDL form


def domain_name(path: str) -> str:
    """A PDDL name from a file name: ``expected-lifted.pl`` -> ``expected-lifted``."""
    stem = re.sub(r"[^A-Za-z0-9_-]", "-", Path(path).stem) or "evolt"
    return stem if stem[0].isalpha() else "d-" + stem


def pddl_number(value: int | float) -> str:
    """A number as PDDL writes it: no exponent (``1e-06`` -> ``0.000001``), ``(- 2)`` for -2."""
    if value == 0:
        return "0"  # -0.0 included
    if value < 0:
        return f"(- {pddl_number(-value)})"
    if isinstance(value, int):
        return str(value)
    text = format(Decimal(repr(float(value))), "f")
    return text.rstrip("0").rstrip(".") if "." in text else text


def _value(term: Term) -> Term:
    """A test value without its type: ``1:bool`` -> ``1``."""
    while isinstance(term, Struct) and term.name == ":" and len(term.args) == 2:
        term = term.args[0]
    return term


_param_index = param_index  # the one rule of param(I) (evolt_cli.sld.termops)


@dataclass
class _Domain:
    """What the actions need declared, gathered while they are written."""

    kinds: dict[str, tuple[str, int]] = field(default_factory=dict)  # name -> (bool|num, arity)
    constants: set[str] = field(default_factory=set)
    types: set[str] = field(default_factory=set)
    requirements: set[str] = field(default_factory=lambda: {":strips"})
    left_out: int = 0

    def atom(self, feature: Term, kind: str, declare: bool = True) -> str | None:
        """The feature as a PDDL atom of ``kind`` (declared), or ``None`` when it has no PDDL form."""
        if isinstance(feature, Atom):
            name, args = feature.name, ()
        elif isinstance(feature, Struct) and feature.name not in ("/", ":", "[|]", "param"):
            name, args = feature.name, feature.args
        else:
            return None
        words = []
        for arg in args:
            index = _param_index(arg)
            if index is not None:
                words.append(f"?p{index}")
            elif isinstance(arg, Atom) and pddl_name(arg.name):
                words.append(arg.name)
            else:
                return None
        if not pddl_name(name) or self.kinds.get(name, (kind, len(args))) != (kind, len(args)):
            return None  # not a PDDL name, or already declared with another kind or arity
        if declare:
            self.kinds[name] = (kind, len(args))
            self.constants.update(w for w in words if not w.startswith("?"))
            if kind == "num":
                self.requirements.add(":numeric-fluents")
        return "(" + " ".join([name, *words]) + ")"


def _kinds(theory: Theory) -> dict[str, str]:
    """Which feature names are numeric: read by an arithmetic relation or a binding."""
    out: dict[str, str] = {}
    for action in theory.actions:
        for feature, cands in action.relations:
            for c in cands:
                name = c.head.name if isinstance(c.head, Struct) else ""
                if name in _ARITH or name in _BOUND or name in _PARAMETER:
                    out[_feature_name(feature)] = "num"
                for _, v in c.constants:
                    if is_binding(v):  # a feature a relation reads (docs/background-knowledge.md#bindings-which-feature-a-relation-read) is numeric
                        out[_feature_name(v)] = "num"
    return out


def _feature_name(feature: Term) -> str:
    return feature.name if isinstance(feature, (Atom, Struct)) else ""


def _rank(candidate) -> int:
    """Which effect to state first: a relation reading features named by the
    parameters (0), then one with constants only (1), then one reading
    features of particular objects (2), which a lifted action cannot name."""
    name = candidate.head.name if isinstance(candidate.head, Struct) else ""
    if name not in _BOUND:
        return 1
    bound = [v for _, v in candidate.constants if is_binding(v)]
    return 0 if bound and all(isinstance(v, Atom) or is_lifted(v) for v in bound) else 2


def _number(v) -> int | float | None:
    if isinstance(v, Num):
        v = v.value
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return None
    return v if math.isfinite(v) else None


def _effect(candidate, f: str, kind: str, domain: _Domain, declare: bool = True) -> str | None:
    """The PDDL effect of one candidate on the feature written ``f``, of ``kind`` (module table)."""
    name = candidate.head.name if isinstance(candidate.head, Struct) else ""
    values = dict(candidate.constants)
    c = _number(values.get("C"))
    if (name in _BOOL) != (kind == "bool"):
        return None  # a predicate changes by add and delete, a function by arithmetic
    if name in _BOOL:
        return f if _BOOL[name] == "add" else f"(not {f})"
    if name == "incremented":
        return f"(increase {f} 1)"
    if name == "decremented":
        return f"(decrease {f} 1)"
    if name == "offset" and c is not None:
        return f"(increase {f} {pddl_number(c)})" if c >= 0 else f"(decrease {f} {pddl_number(-c)})"
    if name == "scaled" and c is not None:
        return f"(assign {f} (* {pddl_number(c)} {f}))"
    if name in _BOUND:
        g = [
            domain.atom(values[k], "num", declare) if isinstance(values.get(k), (Atom, Struct)) else None
            for k in ("F", "F1", "F2")
        ]
        if name == "plus_feature" and g[0]:
            return f"(increase {f} {g[0]})"
        if name == "minus_feature" and g[0]:
            return f"(decrease {f} {g[0]})"
        if name == "set_to_feature" and g[0]:
            return f"(assign {f} {g[0]})"
        if name == "scaled_feature" and g[0] and c is not None:
            return f"(increase {f} (* {pddl_number(c)} {g[0]}))"
        if name in ("plus_product", "minus_product") and g[1] and g[2]:
            return f"({'increase' if name == 'plus_product' else 'decrease'} {f} (* {g[1]} {g[2]}))"
    return None


def _test(test: Term, kinds: Mapping[str, str], domain: _Domain) -> str | None:
    """One test (docs/conditions.md#tests) as a PDDL condition, or ``None``."""
    if not (isinstance(test, Struct) and len(test.args) == 2 and test.name in ("=", "\\=", ">=", "=<")):
        return None
    feature, value = test.args[0], _value(test.args[1])
    v = _number(value)
    if v is None or _param_index(feature) is not None:
        return None
    numeric = kinds.get(_feature_name(feature)) == "num"
    if test.name in (">=", "=<") or numeric:
        f = domain.atom(feature, "num")
        op = {"=": "=", "\\=": "=", ">=": ">=", "=<": "<="}[test.name]
        text = f and f"({op} {f} {pddl_number(v)})"
        return f"(not {text})" if text and test.name == "\\=" else text
    f = domain.atom(feature, "bool")
    if f is None or v not in (0, 1):
        return None
    holds = (v == 1) == (test.name == "=")
    if not holds:
        domain.requirements.add(":negative-preconditions")
    return f if holds else f"(not {f})"


def _when_pairs(action) -> dict[str, tuple[Term, ...]]:
    when = getattr(action, "when", ())
    pairs = when.items() if isinstance(when, Mapping) else when
    return {feature_text(f): tuple(tests) for f, tests in pairs}


class _Writer:
    def __init__(self, theory: Theory, redefined: Mapping[str, str]) -> None:
        self.theory = theory
        self.redefined = redefined
        self.kinds = _kinds(theory)
        self.domain = _Domain()
        self.action_names: set[str] = set()

    def left_out(self, lines: list[str], what: str) -> None:
        self.domain.left_out += 1
        lines.append(f"; left out: {what}")

    def feature_atom(self, feature: Term, cands) -> tuple[str | None, str]:
        """The feature as a PDDL atom (not yet declared) and its kind, ``bool`` or ``num``."""
        kind = "bool" if any(getattr(c.head, "name", "") in _BOOL for c in cands) else "num"
        kind = self.kinds.get(_feature_name(feature), kind)
        return self.domain.atom(feature, kind, declare=False), kind

    def candidate_effect(self, c, f: str, kind: str, declare: bool = True) -> str | None:
        """The candidate's PDDL effect; ``declare``: declare the functions and constants it reads."""
        name = c.head.name if isinstance(c.head, Struct) else ""
        return None if name in self.redefined else _effect(c, f, kind, self.domain, declare)

    def why(self, c, f: str | None) -> str:
        name = c.head.name if isinstance(c.head, Struct) else ""
        if f is None:
            return "the feature has no PDDL form"
        if name in self.redefined:
            return f"{name} is redefined in {self.redefined[name]}"
        if name in _PARAMETER:
            return "it uses a numeric action parameter, which PDDL 2.1 does not have"
        return "no PDDL form"

    def effects(self, action) -> list[str]:
        lines: list[str] = []
        when = _when_pairs(action)
        done: set[str] = set()
        for feature, cands in action.relations:
            key = feature_text(feature)
            done.add(key)
            f, kind = self.feature_atom(feature, cands)
            forms = [(c, self.candidate_effect(c, f, kind, declare=False) if f else None) for c in cands]
            usable = [(c, e) for c, e in forms if e]
            usable.sort(key=lambda ce: _rank(ce[0]))  # stable: theory order within a rank
            if usable:  # only the effect stated declares what it reads; "also fits" are comments
                self.domain.atom(feature, kind)
                usable[0] = (usable[0][0], self.candidate_effect(usable[0][0], f, kind))
            for c, e in forms:
                if not e:
                    self.left_out(lines, f"{candidate_text(c)} for {key} ({self.why(c, f)})")
            for c, e in usable[1:]:
                lines.append(f"; also fits: {e} ({candidate_text(c)} for {key})")
            if usable:
                lines.extend(self.conditional(key, usable[0][1], when))
        for features, positive in ((action.adds, True), (action.deletes, False)):
            for feature in features:
                key = feature_text(feature)
                f = None if self.kinds.get(_feature_name(feature)) == "num" else self.domain.atom(feature, "bool")
                if key in done:
                    continue
                if f is None:
                    self.left_out(lines, f"{'appears' if positive else 'disappears'}: {key} (no PDDL form)")
                else:
                    lines.extend(self.conditional(key, f if positive else f"(not {f})", when))
        return lines

    def conditional(self, key: str, effect: str, when: Mapping[str, tuple[Term, ...]]) -> list[str]:
        if key not in when:
            return [effect]
        tests = [(t, _test(t, self.kinds, self.domain)) for t in when[key]]
        missing = [term_to_text(t) for t, c in tests if c is None]
        if missing:
            self.domain.left_out += 1
            return [f"; left out: {effect} when {', '.join(missing)} (a condition with no PDDL form)"]
        self.domain.requirements.add(":conditional-effects")
        conds = [c for _, c in tests]
        cond = conds[0] if len(conds) == 1 else "(and " + " ".join(conds) + ")"
        return [f"(when {cond} {effect})"]

    def preconditions(self, action) -> list[str]:
        lines: list[str] = []
        for test in getattr(action, "requires", ()):
            text = _test(test, self.kinds, self.domain)
            if text:
                lines.append(text)
            else:
                self.left_out(lines, f"requires {term_to_text(test)} (no PDDL form)")
        return lines

    def action(self, action) -> list[str]:
        params = []
        for i, t in enumerate(action.params, 1):
            if t == "obj" or not pddl_name(t):  # an untyped PDDL parameter is an object
                params.append(f"?p{i}")
            else:
                self.domain.types.add(t)
                params.append(f"?p{i} - {t}")
        name = action.name if pddl_name(action.name) else "a-" + re.sub(r"[^A-Za-z0-9_-]", "-", action.name)
        base, k = name, 2
        while name.lower() in self.action_names:  # PDDL names are case-insensitive
            name, k = f"{base}-{k}", k + 1
        self.action_names.add(name.lower())
        pre, eff = self.preconditions(action), self.effects(action)
        out = [f"  (:action {name}"]
        if name != action.name:
            out.append(f"    ; the theory's action {term_to_text(Atom(action.name))}")
        out.append(f"    :parameters ({' '.join(params)})")
        for keyword, body in ((":precondition", pre), (":effect", eff)):
            out.append(f"    {keyword} (and")
            out.extend(f"      {line}" for line in body)
            out.append("    )")
        out.append("  )")
        return out

    def text(self, name: str, source: str) -> str:
        actions = [line for a in self.theory.actions for line in ["", *self.action(a)]]
        d = self.domain
        if d.types:
            d.requirements.add(":typing")
        head = [f"; PDDL domain exported by `evolt export pddl` from {source}."]
        if d.left_out:
            head.append(f"; {d.left_out} candidate(s) or test(s) with no PDDL form are left out, each named in a comment below.")
        body = [f"(define (domain {name})", f"  (:requirements {' '.join(sorted(d.requirements))})"]
        if d.types:
            body.append(f"  (:types {' '.join(sorted(d.types))})")
        if d.constants:
            body.append(f"  (:constants {' '.join(sorted(d.constants))})")
        for section, kind in ((":predicates", "bool"), (":functions", "num")):
            decls = [
                "(" + " ".join([n, *(f"?x{i}" for i in range(1, arity + 1))]) + ")"
                for n, (k, arity) in sorted(d.kinds.items())
                if k == kind
            ]
            if decls:
                body.append(f"  ({section}")
                body.extend(f"    {decl}" for decl in decls)
                body.append("  )")
        return "\n".join(head + body + actions + [")", ""])


def export_theory(theory: Theory, name: str = "evolt", source: str = "a theory", redefined: Mapping[str, str] = {}) -> Exported:
    """The theory as PDDL domain text; ``redefined`` maps relation names to the file redefining them."""
    writer = _Writer(theory, redefined)
    text = writer.text(name, source)
    return Exported(text, writer.domain.left_out)


def effect_forms(theory: Theory, redefined: Mapping[str, str] = {}) -> dict[str, list[tuple[str, list[str | None]]]]:
    """Per action, per feature of ``relation_is`` (theory order): the PDDL effect
    of every candidate, ``None`` for one without a PDDL form.

    These are the effects the export chooses from (it states one and lists
    the others as ``; also fits:``); ``bench/nsam.py`` compares them with the
    effects of the domain the trajectories came from.
    """
    writer = _Writer(theory, redefined)
    out: dict[str, list[tuple[str, list[str | None]]]] = {}
    for action in theory.actions:
        rows = []
        for feature, cands in action.relations:
            f, kind = writer.feature_atom(feature, cands)
            rows.append((feature_text(feature), [writer.candidate_effect(c, f, kind) if f else None for c in cands]))
        out[action.name] = rows
    return out


def redefined_relations(bk_files: Sequence[str], use_std: bool = True) -> dict[str, str]:
    """The relations of the table that a ``--bk`` file (not ``bk/std.pl``) defines."""
    bk = load_bk(bk_files, use_std)
    out = {}
    for (name, _), clauses in bk.predicates.items():
        files = {c.pos.file for c in clauses if c.pos}
        if name in MAPPED | _PARAMETER and files and files != {STD_NAME}:
            out[name] = sorted(files - {STD_NAME})[0]
    return out


def export_file(path: str, bk_files: Iterable[str] = (), use_std: bool = True, name: str | None = None) -> Exported:
    """Read the theory at ``path`` (and the BK) and export it."""
    theory = read_theory_file(path)
    bk_files = tuple(bk_files)
    redefined = redefined_relations(bk_files, use_std) if bk_files else {}
    return export_theory(theory, name or domain_name(path), path, redefined)
