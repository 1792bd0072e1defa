"""Exact linear arithmetic for the safe numeric region (docs/conditions.md#the-safe-numeric-region).

:mod:`~evolt_cli.pipeline.region` computes an action's region; this module
holds what it, ``evolt test`` and the export need to *read* and *write* the
region's tests, and the exact integer linear algebra the hull is checked
with.  Nothing here is floating point.

* :func:`exact` takes a logged number as the decimal it was written as
  (``5.676`` is ``5676/1000``: a float by its shortest ``repr``);
* :func:`linear_form` reads a test's left side back as a polynomial of
  feature ids, ``{monomial: Fraction}``; :func:`holds` evaluates a test
  exactly; :func:`is_region_test`, :func:`is_rational` and
  :func:`rational_value` recognise the shapes the region prints;
* :func:`write_test` prints ``c1*x1 + ... op b`` with coprime integer
  coefficients and an exact rational constant: the terms with positive
  coefficients first in coordinate order, then the negative ones, ``>=``
  turned into ``=<`` when every coefficient is negative, an equation
  starting with a positive term;
* row reduction over the rationals (:func:`rref`) and fraction-free integer
  bases (:func:`echelon`, :func:`nullspace`, :func:`span_basis`): the affine
  hull of the observed points, and the exact hyperplane through a facet's
  vertices.
"""

from __future__ import annotations

import functools
import itertools
import math
from fractions import Fraction
from typing import Callable, Iterable, Sequence

from ..syntax.printer import term_to_text
from ..syntax.terms import Num, Struct, Term

OPS = (">=", "=<", "=")
"""The comparisons of a region test."""

Monomial = tuple[Term, ...]  # feature ids, sorted by text; () is the constant


@functools.lru_cache(maxsize=4096)
def text(term: Term) -> str:
    """A term as theories print it (cached: coordinates are printed and sorted often)."""
    return term_to_text(term, 999)


def is_product(coord: Term) -> bool:
    """Is ``coord`` a product coordinate ``F * G``?"""
    return isinstance(coord, Struct) and coord.name == "*" and len(coord.args) == 2


def exact(value: object) -> Fraction | None:
    """A logged number as the exact decimal it was written as (None: not a finite number)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    if isinstance(value, int):
        return Fraction(value)
    if math.isnan(value) or math.isinf(value):
        return None
    return Fraction(repr(value))


def is_rational(term: Term) -> bool:
    """``N`` or ``N/D`` with integers (``D > 0``): a region test's constant."""
    if isinstance(term, Num):
        return not isinstance(term.value, bool)
    return (
        isinstance(term, Struct) and term.name == "/" and len(term.args) == 2
        and all(isinstance(a, Num) and isinstance(a.value, int) for a in term.args)
        and term.args[1].value > 0  # type: ignore[union-attr]
    )  # fmt: skip


def rational_value(term: Term) -> Fraction:
    if isinstance(term, Num):
        return exact(term.value) or Fraction(0)
    return Fraction(term.args[0].value, term.args[1].value)  # type: ignore[union-attr]


def linear_form(expr: Term) -> dict[Monomial, Fraction] | None:
    """A polynomial of feature ids as ``{monomial: coefficient}`` (None: not arithmetic of ours).

    ``+``, ``-`` (binary and unary), ``*``, integers, floats and ``N/D``; any
    other term is a feature id (``obj_grab/2`` too: a ``/`` of two integers
    is a rational, anything else a feature).
    """
    if is_rational(expr):
        return {(): rational_value(expr)}
    if isinstance(expr, Struct) and expr.name in ("+", "-") and len(expr.args) == 2:
        left, right = linear_form(expr.args[0]), linear_form(expr.args[1])
        if left is None or right is None:
            return None
        sign = 1 if expr.name == "+" else -1
        out = dict(left)
        for k, v in right.items():
            out[k] = out.get(k, Fraction(0)) + sign * v
        return {k: v for k, v in out.items() if v}
    if isinstance(expr, Struct) and expr.name == "-" and len(expr.args) == 1:
        inner = linear_form(expr.args[0])
        return None if inner is None else {k: -v for k, v in inner.items()}
    if isinstance(expr, Struct) and expr.name == "*" and len(expr.args) == 2:
        left, right = linear_form(expr.args[0]), linear_form(expr.args[1])
        if left is None or right is None:
            return None
        out: dict[Monomial, Fraction] = {}
        for (ka, va), (kb, vb) in itertools.product(left.items(), right.items()):
            key = tuple(sorted(ka + kb, key=text))
            out[key] = out.get(key, Fraction(0)) + va * vb
        return {k: v for k, v in out.items() if v}
    if isinstance(expr, Num) or (isinstance(expr, Struct) and expr.name in ("+", "-", "*")):
        return None
    return {(expr,): Fraction(1)}


def is_region_test(test: Term) -> bool:
    """Is ``test`` a linear comparison ``Lhs Op N`` with ``Op`` one of ``>=``, ``=<``, ``=``?"""
    return (
        isinstance(test, Struct) and test.name in OPS and len(test.args) == 2
        and is_rational(test.args[1]) and linear_form(test.args[0]) is not None
    )  # fmt: skip


def holds(test: Term, value_of: Callable[[Term], Fraction | None]) -> bool:
    """Does the linear test hold, exactly, when each feature id has ``value_of(id)`` (None: absent)?"""
    assert isinstance(test, Struct)
    form = linear_form(test.args[0])
    if form is None:
        return False
    total = Fraction(0)
    for monomial, coefficient in form.items():
        term = coefficient
        for feature in monomial:
            v = value_of(feature)
            if v is None:
                return False
            term *= v
        total += term
    bound = rational_value(test.args[1])
    return total >= bound if test.name == ">=" else total <= bound if test.name == "=<" else total == bound



def lcm(values: Iterable[int]) -> int:
    out = 1
    for v in values:
        out = out * v // math.gcd(out, v)
    return out


def primitive(vector: Sequence[Fraction]) -> list[int]:
    """The vector scaled to coprime integers (same direction)."""
    den = lcm(v.denominator for v in vector)
    ints = [int(v * den) for v in vector]
    g = 0
    for v in ints:
        g = math.gcd(g, v)
    return [v // g for v in ints] if g else ints


def rref(rows: list[list[Fraction]], width: int) -> tuple[list[list[Fraction]], list[int]]:
    """Reduced row echelon form (exact) and the pivot columns."""
    m = [list(r) for r in rows]
    pivots: list[int] = []
    r = 0
    for c in range(width):
        k = next((i for i in range(r, len(m)) if m[i][c] != 0), None)
        if k is None:
            continue
        m[r], m[k] = m[k], m[r]
        p = m[r][c]
        m[r] = [v / p for v in m[r]]
        for i in range(len(m)):
            if i != r and m[i][c] != 0:
                f = m[i][c]
                m[i] = [a - f * b for a, b in zip(m[i], m[r])]
        pivots.append(c)
        r += 1
        if r == len(m):
            break
    return m[:r], pivots


def _reduce(v: list[int], basis: Sequence[tuple[int, list[int]]]) -> list[int]:
    """``v`` with the pivot columns of ``basis`` eliminated, fraction-free (a primitive integer vector)."""
    for pivot, row in basis:
        if v[pivot]:
            a, b = row[pivot], v[pivot]
            v = [x * a - y * b for x, y in zip(v, row)]
            g = 0
            for x in v:
                g = math.gcd(g, x)
            if g > 1:
                v = [x // g for x in v]
    return v


def echelon(rows: Iterable[Sequence[int]], width: int) -> list[tuple[int, list[int]]]:
    """An integer basis of the span of ``rows``: ``(pivot, row)``, each row zero at the earlier rows' pivots."""
    basis: list[tuple[int, list[int]]] = []
    for r in rows:
        v = _reduce(list(r), basis)
        lead = next((c for c in range(width) if v[c]), None)
        if lead is not None:
            basis.append((lead, v))
            if len(basis) == width:
                break
    return basis


def nullspace(rows: Sequence[Sequence[int]], width: int) -> list[list[Fraction]]:
    """A basis of the vectors orthogonal to every (integer) row, exact: one vector per free column."""
    basis = echelon(rows, width)
    pivots = {p for p, _ in basis}
    out = []
    for f in (c for c in range(width) if c not in pivots):
        v = [Fraction(0)] * width
        v[f] = Fraction(1)
        for pivot, row in reversed(basis):  # a row is zero at the earlier rows' pivots: solve the last first
            v[pivot] = -sum((row[c] * v[c] for c in range(width) if c != pivot and row[c]), Fraction(0)) / row[pivot]
        out.append(v)
    return out


def span_basis(points: Sequence[Sequence[int]]) -> list[list[int]]:
    """An integer basis of the differences of ``points`` from the first."""
    origin = points[0]
    return [row for _, row in echelon(([a - b for a, b in zip(p, origin)] for p in points[1:]), len(origin))]


def write_test(coeffs: Sequence[Fraction], coords: Sequence[Term], op: str, bound: Fraction) -> Term:
    """``c1*x1 + ... op bound`` as a term (module docs): coprime integers, the positive terms first."""
    den = lcm(c.denominator for c in coeffs)
    a = [int(c * den) for c in coeffs]
    g = 0
    for v in a:
        g = math.gcd(g, v)
    a = [v // g for v in a]
    rhs = bound * den / g
    if all(v <= 0 for v in a) or (op == "=" and next(v for v in a if v) < 0):
        a, rhs = [-v for v in a], -rhs
        op = {">=": "=<", "=<": ">=", "=": "="}[op]
    order = [k for k in range(len(a)) if a[k] > 0] + [k for k in range(len(a)) if a[k] < 0]
    lhs: Term | None = None
    for c, coord in ((a[k], coords[k]) for k in order):
        if not c:
            continue
        term = coord
        if abs(c) != 1:
            term = (
                Struct("*", (Struct("*", (Num(abs(c)), coord.args[0])), coord.args[1]))  # type: ignore[union-attr]
                if is_product(coord)
                else Struct("*", (Num(abs(c)), coord))
            )
        lhs = term if lhs is None else Struct("+" if c > 0 else "-", (lhs, term))
    assert lhs is not None
    constant: Term = Num(rhs.numerator) if rhs.denominator == 1 else Struct("/", (Num(rhs.numerator), Num(rhs.denominator)))
    return Struct(op, (lhs, constant))
