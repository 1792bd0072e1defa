"""Equality with tolerance (SPEC section 4).

Two numbers are equal when ``|a - b| <= atol + rtol * |b|``.  The same test is
used for effect detection, for ``=:=``/``=\\=`` inside background knowledge and
wherever unification meets two numbers, so a relation written for exact
integers also holds on a simulator's floats.

>>> Tolerance().eq(0.1 + 0.2, 0.3)
True
>>> Tolerance().eq(1.0, 1.001)
False
>>> Tolerance(atol=1e-6).eq(9.0000001, 9)
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..syntax.terms import Atom, Num, Struct, Term, Var


@dataclass(frozen=True, slots=True)
class Tolerance:
    atol: float = 1e-9
    rtol: float = 1e-9

    def eq(self, a: float, b: float) -> bool:
        if a == b:
            return True
        if math.isnan(a) or math.isnan(b):
            return False
        return abs(a - b) <= self.atol + self.rtol * abs(b)

    def terms_eq(self, a: Term, b: Term) -> bool:
        """Structural equality of ground terms, numbers compared with tolerance."""
        stack = [(a, b)]
        while stack:
            x, y = stack.pop()
            if isinstance(x, Num):
                if not (isinstance(y, Num) and self.eq(x.value, y.value)):
                    return False
            elif isinstance(x, Struct):
                if not (
                    isinstance(y, Struct)
                    and x.name == y.name
                    and len(x.args) == len(y.args)
                ):
                    return False
                stack.extend(zip(x.args, y.args))
            elif isinstance(x, (Atom, Var)):
                if x != y:
                    return False
            else:  # pragma: no cover - no other term kinds exist
                return False
        return True
