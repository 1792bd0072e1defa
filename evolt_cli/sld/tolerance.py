"""Equality with tolerance (docs/refinement.md#tolerance).

Two numbers are equal when ``|a - b| <= atol + rtol * |b|``.  The same test is
used for effect detection, for ``=:=``/``=\\=`` inside background knowledge and
wherever unification meets two numbers, so a relation written for exact
integers also holds on a simulator's floats.

Python integers are unbounded and a float is not: ``rtol * |b|`` for an
integer above ``1.8e308`` overflows.  Such numbers are compared exactly, as
fractions, so a huge logged integer is never a crash.

>>> Tolerance().eq(0.1 + 0.2, 0.3)
True
>>> Tolerance().eq(1.0, 1.001)
False
>>> Tolerance(atol=1e-6).eq(9.0000001, 9)
True
>>> Tolerance().eq(10**400, 10**400 + 1), Tolerance().eq(10**400, 10**400 * 2), Tolerance().eq(10**400, 1.5)
(True, False, False)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

from .. import defaults as D
from ..syntax.terms import Atom, Num, Struct, Term, Var


@dataclass(frozen=True, slots=True)
class Tolerance:
    atol: float = D.ATOL
    rtol: float = D.RTOL

    def eq(self, a: float, b: float) -> bool:
        if a == b:
            return True
        try:
            if math.isnan(a) or math.isnan(b):
                return False
            return abs(a - b) <= self.atol + self.rtol * abs(b)
        except OverflowError:  # an integer beyond the floats: compare exactly
            return self._exact_eq(a, b)

    def _exact_eq(self, a: float, b: float) -> bool:
        if any(isinstance(x, float) and not math.isfinite(x) for x in (a, b)):
            return False
        fa, fb = Fraction(a), Fraction(b)
        return abs(fa - fb) <= Fraction(self.atol) + Fraction(self.rtol) * abs(fb)

    def terms_eq(self, a: Term, b: Term) -> bool:
        """Structural equality of ground terms, numbers compared with tolerance.

        This is the machine's unification of two ground terms, in its order
        (the last arguments first, ``eq(a, b)`` with ``a`` from the left).
        """
        if a is b:
            return True
        if type(a) is Num and type(b) is Num:  # the usual case: two numbers
            return self.eq(a.value, b.value)
        stack = [(a, b)]
        eq = self.eq
        while stack:
            x, y = stack.pop()
            if x is y:
                continue
            tx = type(x)
            if tx is Num:
                if type(y) is not Num or not eq(x.value, y.value):
                    return False
            elif tx is Struct:
                if type(y) is not Struct or x.name != y.name or len(x.args) != len(y.args):
                    return False
                stack.extend(zip(x.args, y.args))
            elif tx is Atom or tx is Var:
                if x != y:
                    return False
            else:  # pragma: no cover - no other term kinds exist
                return False
        return True
