"""Numbers, arithmetic tests and effects as PDDL, exactly (``evolt export pddl``).

**Numbers** (:func:`rational`, :func:`pddl_fraction`).  A theory writes a
fitted constant as a float (``1.333333333``); PDDL gets the exact rational it
stands for: the float's own decimal value, or the simple fraction (denominator
up to 1000) within ``1e-9`` of it when there is one, so ``1.333333333`` is
``(/ 4 3)`` and ``0.5`` stays ``0.5``.  A rational whose decimal expansion ends
is written as a decimal without exponent, any other as ``(/ N D)``; negative
numbers as ``(- 0 X)`` (ENHSP reads no unary minus in a condition).

**Expressions and tests** (:func:`expression`, :func:`test_text`).  A test of
``action_requires`` or ``action_when`` is a term ``Op(Lhs, Rhs)``, ``Op`` one
of ``>= =< > < =:= = \\=``, and each side an arithmetic expression: feature
ids, integers, ``N/D``, floats, ``+ - * /`` and unary minus (``fuel(param(1)) -
4*distance(param(2), param(3)) >= 0``).  Both sides are translated node by node
(``(>= (- (fuel ?p1) (* 4 (distance ?p2 ?p3))) 0)``); a feature without a PDDL
form makes the whole test ``None``.

**Linear forms** (:class:`Linear`, :func:`candidate_form`).  Every numeric or
boolean candidate with a PDDL meaning says what the feature's new value is,
as ``a*F + sum b_i*G_i + c`` over *coordinates*: feature ids and products of
two (``incremented`` is ``F + 1``, ``set_to_constant`` is ``C``, ``set_to_feature`` is ``G``, ``plus_product``
is ``F + G1*G2``, ``became_true`` is ``1``, ``toggled`` is ``1 - F``).  Two
candidates *agree on a region* when their difference is a combination of the
region's equalities (:func:`agree`, exact Gaussian elimination): ``+ 1`` and
``+ 0.01 * max_int`` agree where ``max_int = 100`` is one of them.  The effect
written for a form (:func:`effect_text`) is ``increase`` / ``decrease`` when
``a = 1``, ``assign`` otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Callable, Mapping

from ..sld.constants import is_binding
from ..syntax.printer import term_to_text
from ..syntax.terms import Atom, Num, Struct, Term

AtomFn = Callable[[Term], "str | None"]  # a feature id as a PDDL function term, or None


def rational(value: int | float | Fraction) -> Fraction:
    """The exact rational a theory's number stands for (module docstring)."""
    if isinstance(value, (int, Fraction)):
        return Fraction(value)
    exact = Fraction(repr(float(value)))
    simple = exact.limit_denominator(1000)
    if simple != exact and abs(simple - exact) <= Fraction(1, 10**9) * max(1, abs(exact)):
        return simple
    return exact


def _terminates(d: int) -> bool:
    for p in (2, 5):
        while d % p == 0:
            d //= p
    return d == 1


def pddl_fraction(v: Fraction) -> str:
    """``3``, ``0.25``, ``(/ 2 3)``, ``(- 0 2.5)``: exact, no exponent (ENHSP has no unary minus in conditions)."""
    if v < 0:
        return f"(- 0 {pddl_fraction(-v)})"
    if v.denominator == 1:
        return str(v.numerator)
    if _terminates(v.denominator):
        digits = 0
        while (v * 10**digits).denominator != 1:
            digits += 1
        whole = v.numerator * 10**digits // v.denominator
        text = str(whole).rjust(digits + 1, "0")
        return text[:-digits] + "." + text[-digits:]
    return f"(/ {v.numerator} {v.denominator})"


def number_of(term: Term) -> Fraction | None:
    """A number term (``3``, ``2.5``, ``7/2``, ``-7/2``, ``-(3)``) as an exact rational, or None."""
    if isinstance(term, Struct) and term.name == ":" and len(term.args) == 2:
        return number_of(term.args[0])
    if isinstance(term, Num) and not isinstance(term.value, bool):
        value = term.value
        if isinstance(value, float) and value != value or value in (float("inf"), float("-inf")):
            return None
        return rational(value)
    if isinstance(term, Struct) and term.name == "/" and len(term.args) == 2:
        a, b = number_of(term.args[0]), number_of(term.args[1])
        return a / b if a is not None and b else None
    if isinstance(term, Struct) and term.name == "-" and len(term.args) == 1:
        a = number_of(term.args[0])
        return -a if a is not None else None
    return None


_ARITH_OPS = {"+": "+", "-": "-", "*": "*", "/": "/"}
TEST_OPS = {">=": ">=", "=<": "<=", ">": ">", "<": "<", "=:=": "=", "=": "=", "\\=": "="}


def expression(term: Term, atom: AtomFn) -> str | None:
    """An arithmetic term as a PDDL numeric expression (module docstring), or None."""
    value = number_of(term)
    if value is not None:
        return pddl_fraction(value)
    if isinstance(term, Struct) and term.name in _ARITH_OPS and len(term.args) == 2:
        a, b = expression(term.args[0], atom), expression(term.args[1], atom)
        return f"({term.name} {a} {b})" if a and b else None
    if isinstance(term, Struct) and term.name == "-" and len(term.args) == 1:
        a = expression(term.args[0], atom)
        return f"(- 0 {a})" if a else None
    return atom(term)


def test_text(test: Term, atom: AtomFn) -> str | None:
    """A numeric test ``Op(Lhs, Rhs)`` as a PDDL comparison, or None."""
    if not (isinstance(test, Struct) and test.name in TEST_OPS and len(test.args) == 2):
        return None
    lhs, rhs = expression(test.args[0], atom), expression(test.args[1], atom)
    if lhs is None or rhs is None:
        return None
    text = f"({TEST_OPS[test.name]} {lhs} {rhs})"
    return f"(not {text})" if test.name == "\\=" else text


# --------------------------------------------------------------------------
# Linear forms
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class Linear:
    """``sum coef * coordinate + const``; a coordinate is a tuple of one or two feature texts (sorted)."""

    coefs: tuple[tuple[tuple[str, ...], Fraction], ...]
    const: Fraction

    @staticmethod
    def of(coefs: Mapping[tuple[str, ...], Fraction], const: Fraction) -> "Linear":
        return Linear(tuple(sorted((k, v) for k, v in coefs.items() if v != 0)), Fraction(const))

    def minus(self, other: "Linear") -> "Linear":
        return self.plus(other, Fraction(-1))

    def plus(self, other: "Linear", k: Fraction = Fraction(1)) -> "Linear":
        out = dict(self.coefs)
        for key, v in other.coefs:
            out[key] = out.get(key, Fraction(0)) + k * v
        return Linear.of(out, self.const + k * other.const)


Names = dict  # feature text -> the feature id, filled as coordinates are made


def coordinate(*features: Term, names: Names | None = None) -> tuple[str, ...]:
    """The coordinate of a feature id or of the product of two (their texts, sorted)."""
    texts = []
    for f in features:
        text = term_to_text(f)
        if names is not None:
            names[text] = f
        texts.append(text)
    return tuple(sorted(texts))


_NOT_EFFECTS = frozenset({"increased", "decreased", "moved_along_x", "moved_along_y", "left_of"})


def is_weak(name: str) -> bool:
    """A relation that holds of the change without fixing the new value (``increased``): no effect of its own."""
    return name in _NOT_EFFECTS


def candidate_form(name: str, constants: Mapping[str, object], feature: Term, names: Names | None = None) -> Linear | None:
    """The new value of ``feature`` under a std candidate, as a linear form (module docstring), or None."""
    f = coordinate(feature, names=names)
    one = Fraction(1)
    c = constants.get("C")
    cv = rational(c.value if isinstance(c, Num) else c) if isinstance(c, (int, float, Num)) and not isinstance(c, bool) else None

    def bound(key: str) -> tuple[str, ...] | None:
        v = constants.get(key)
        return coordinate(v, names=names) if isinstance(v, (Atom, Struct)) and is_binding(v) else None

    g, g1, g2 = bound("F"), bound("F1"), bound("F2")
    forms: dict[str, Callable[[], Linear | None]] = {
        "became_true": lambda: Linear.of({}, one),
        "became_false": lambda: Linear.of({}, Fraction(0)),
        "toggled": lambda: Linear.of({f: -one}, one),
        "incremented": lambda: Linear.of({f: one}, one),
        "decremented": lambda: Linear.of({f: one}, -one),
        "offset": lambda: Linear.of({f: one}, cv) if cv is not None else None,
        "scaled": lambda: Linear.of({f: cv}, Fraction(0)) if cv is not None else None,
        "set_to_constant": lambda: Linear.of({}, cv) if cv is not None else None,
        "plus_feature": lambda: Linear.of(_add({f: one}, g, one), Fraction(0)) if g else None,
        "minus_feature": lambda: Linear.of(_add({f: one}, g, -one), Fraction(0)) if g else None,
        "set_to_feature": lambda: Linear.of({g: one}, Fraction(0)) if g else None,
        "scaled_feature": lambda: Linear.of(_add({f: one}, g, cv), Fraction(0)) if g and cv is not None else None,
        "offset_feature": lambda: Linear.of(_add({f: one}, g, one), cv) if g and cv is not None else None,
        "plus_product": lambda: Linear.of(_add({f: one}, tuple(sorted((*g1, *g2))), one), Fraction(0)) if g1 and g2 else None,
        "minus_product": lambda: Linear.of(_add({f: one}, tuple(sorted((*g1, *g2))), -one), Fraction(0)) if g1 and g2 else None,
    }
    make = forms.get(name)
    return make() if make else None


def _add(coefs: dict, key: tuple[str, ...] | None, value: Fraction) -> dict:
    out = dict(coefs)
    if key is not None:
        out[key] = out.get(key, Fraction(0)) + value
    return out


def equality_form(test: Term, names: Names | None = None) -> Linear | None:
    """An equality of ``action_requires`` (``F = V``, ``Lhs = Rhs``, ``Lhs =:= Rhs``) as ``lhs - rhs`` (= 0), or None."""
    if not (isinstance(test, Struct) and test.name in ("=", "=:=") and len(test.args) == 2):
        return None
    a, b = linear_of(test.args[0], names), linear_of(test.args[1], names)
    return a.minus(b) if a is not None and b is not None else None


def linear_of(term: Term, names: Names | None = None) -> Linear | None:
    """An arithmetic term that is linear in coordinates (feature ids and their products), or None."""
    value = number_of(term)
    if value is not None:
        return Linear.of({}, value)
    if isinstance(term, Struct) and term.name in ("+", "-") and len(term.args) == 2:
        a, b = linear_of(term.args[0], names), linear_of(term.args[1], names)
        if a is None or b is None:
            return None
        return a.minus(b) if term.name == "-" else a.plus(b)
    if isinstance(term, Struct) and term.name == "-" and len(term.args) == 1:
        a = linear_of(term.args[0], names)
        return Linear.of({}, Fraction(0)).minus(a) if a is not None else None
    if isinstance(term, Struct) and term.name == "*" and len(term.args) == 2:
        x, y = term.args
        for k, other in ((number_of(x), y), (number_of(y), x)):
            if k is not None:
                inner = linear_of(other, names)
                return Linear.of({c: k * v for c, v in inner.coefs}, k * inner.const) if inner is not None else None
        if _is_feature(x) and _is_feature(y):
            return Linear.of({coordinate(x, y, names=names): Fraction(1)}, Fraction(0))
        return None
    if _is_feature(term):
        return Linear.of({coordinate(term, names=names): Fraction(1)}, Fraction(0))
    return None


def _is_feature(term: Term) -> bool:
    if isinstance(term, Atom):
        return term.name != "[]"
    return isinstance(term, Struct) and term.name not in ("+", "-", "*", "/", ":", "[|]", "param")


def agree(a: Linear, b: Linear, equalities: list[Linear]) -> bool:
    """Is ``a - b`` zero wherever every equality (``e = 0``) holds?  Exact elimination over the rationals."""
    d = a.minus(b)
    if not d.coefs and d.const == 0:
        return True
    keys = sorted({k for e in [*equalities, d] for k, _ in e.coefs}) + [("",)]

    def vector(e: Linear) -> list[Fraction]:
        m = dict(e.coefs)
        return [m.get(k, Fraction(0)) for k in keys[:-1]] + [e.const]

    def reduced(v: list[Fraction], rows: list[list[Fraction]]) -> list[Fraction]:
        for r in rows:
            pivot = next(i for i, x in enumerate(r) if x != 0)
            if v[pivot] != 0:
                k = v[pivot] / r[pivot]
                v = [x - k * y for x, y in zip(v, r)]
        return v

    rows: list[list[Fraction]] = []
    for e in equalities:
        v = reduced(vector(e), rows)
        if any(x != 0 for x in v):
            rows.append(v)
    return all(x == 0 for x in reduced(vector(d), rows))


def effect_text(feature: tuple[str, ...], f: str, form: Linear, term: Callable[[tuple[str, ...]], str | None]) -> str | None:
    """The PDDL effect making the feature (written ``f``) equal ``form``; ``term`` writes a coordinate."""
    coefs = dict(form.coefs)
    a = coefs.pop(feature, Fraction(0))
    parts: list[tuple[Fraction, str]] = []
    for key, v in sorted(coefs.items()):
        t = term(key)
        if t is None:
            return None
        parts.append((v, t))
    if a == 1:
        if not parts and form.const == 0:
            return None  # no change
        signs = {v > 0 for v, _ in parts} | ({form.const > 0} if form.const else set())
        if signs == {False}:  # everything subtracted: decrease by the negated form
            return f"(decrease {f} {_sum([(-v, t) for v, t in parts], -form.const)})"
        return f"(increase {f} {_sum(parts, form.const)})"
    if a != 0:
        parts.insert(0, (a, f))
    return f"(assign {f} {_sum(parts, form.const)})"


def _sum(parts: list[tuple[Fraction, str]], const: Fraction) -> str:
    terms = [t if v == 1 else f"(* {pddl_fraction(v)} {t})" for v, t in parts]
    if const != 0 or not terms:
        terms.append(pddl_fraction(const))
    out = terms[0]
    for t in terms[1:]:
        out = f"(+ {out} {t})"
    return out
