"""The safe numeric region of an action: the convex hull of its pre-states (docs/conditions.md#the-safe-numeric-region).

A planner needs to know *where* an action may be taken.  With only positive
observations, the honest answer for numbers is the set of states that are
convex combinations of the pre-states in which the action was taken: if the
true precondition is a conjunction of linear inequalities over these
*coordinates*, every such state satisfies it, so the region is safe.

**Coordinates.**  The numeric features (not ``bool``) present in every used
pre-state whose ids are lifted or 0-ary (the action's own state), except the
metric functions (``total-cost`` and every name of a ``metric_function/1``
fact of the BK: bounding a running total would make longer plans
unsolvable), plus the products ``F * G`` that the action's learned effects
use (a candidate with two feature bindings, ``plus_product`` /
``minus_product``: ``fuel >= distance * burn`` is linear in them), and with
``degree=2`` every product of two coordinates.  Coordinates are ordered by
their printed text.

**Exact arithmetic.**  A logged value is taken as the decimal it was written
as (:func:`exact`: a float by its shortest ``repr``), and every coordinate is
scaled by the least common multiple of its denominators, so all the work is
on Python integers:

1. the affine hull: differences from the first point, row-reduced exactly;
   its equations, reduced to row echelon form (each has a pivot, the latest
   coordinate it fixes), print as ``=`` tests;
2. the points are projected onto the other (free) coordinates, where they are
   full-dimensional; dimension 0 is a point, dimension 1 a ``min``/``max``
   pair on the free coordinate;
3. from dimension 2 on, SciPy's Qhull (``ConvexHull``: triangulated output,
   never the joggle option) finds the facets, in floating point.  Each facet's
   hyperplane is then computed *exactly* through its integer vertices, and
   kept only when it passes three exact checks: its vertices are affinely
   independent, every point lies on its inner side, and every ridge of the
   triangulated boundary is shared by exactly two facets (a closed boundary of
   supporting simplices is the whole boundary of the hull).  Facets with equal
   hyperplanes (the triangles of one flat face) are merged.  A failed check
   falls back as below.

**Printing.**  A facet ``a . x >= b`` has coprime integer coefficients and an
exact rational constant; the terms with positive coefficients come first, in
coordinate order, then the negative ones (``>=`` becomes ``=<`` when every
coefficient is negative; an equation starts with a positive term): ``fuel(param(1)) - 4 * distance(param(2), param(3))
>= 0``, ``x =< 7/2``.  The printed tests are parsed back
(:func:`linear_form`) and checked exactly on every observed point.

**Size limit.**  Qhull runs only up to :data:`MAX_DIMENSION` free coordinates
and its hull is kept up to :data:`MAX_FACETS` facets; beyond either, and when
an exact check fails, the region is a *simplex of observed points* (chosen
greedily, each next point the farthest from the span of those chosen): it
lies inside the hull, so it is still safe, but some observed pre-states fall
outside it, which :class:`Region` says (``fallback``).  Never a bounding box,
which could hold unsafe states.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from fractions import Fraction
from typing import Iterable, Mapping, Sequence

from ..sld.constants import is_binding
from ..syntax.terms import Atom, Struct, Term
from .linear import OPS, Monomial, exact, holds, is_rational, is_region_test, lcm, linear_form, nullspace, primitive
from .linear import rational_value, rref, span_basis, text, write_test
from .truth import ABSENT, is_numeric, is_own, is_param_subject

__all__ = [  # the exact reading and writing of tests lives in .linear; named here for region.X callers
    "MAX_DIMENSION", "MAX_FACETS", "METRIC_NAMES", "OPS", "Monomial", "Region", "action_region", "coordinate_value",
    "exact", "holds", "is_rational", "is_region_test", "linear_form", "metric_names", "product", "rational_value",
    "safe_region",
]  # fmt: skip

MAX_DIMENSION = 8
"""Free coordinates (after the equalities) up to which Qhull computes the hull."""

MAX_FACETS = 256
"""Facets of the hull at most; more and the region is a simplex of observed points."""

METRIC_NAMES = frozenset({"total-cost"})
"""Functions that are always metrics (PDDL's action costs)."""

# ---------------------------------------------------------------------------
# The hull


@dataclass(frozen=True)
class Region:
    """An action's safe numeric region: its tests and how they were found."""

    tests: tuple[Term, ...]
    coordinates: tuple[Term, ...]
    points: int  # distinct observed points
    dimension: int  # of the affine hull
    facets: int  # inequalities
    fallback: str | None = None  # why the region is a simplex of observed points (None: the hull)


def product(f: Term, g: Term) -> Term:
    """The coordinate ``F * G`` (factors in text order)."""
    a, b = sorted((f, g), key=text)
    return Struct("*", (a, b))


def coordinate_value(coord: Term, values: Mapping[Term, Fraction]) -> Fraction | None:
    if coord in values:
        return values[coord]
    if isinstance(coord, Struct) and coord.name == "*" and len(coord.args) == 2:
        a, b = values.get(coord.args[0]), values.get(coord.args[1])
        return None if a is None or b is None else a * b
    return None


class _Fallback(Exception):
    pass


def _facet_through(vertices: Sequence[Sequence[int]], inside: Sequence[int] | None) -> tuple[list[int], int]:
    """The exact hyperplane ``a . x = b`` through affinely independent integer points."""
    width = len(vertices[0])
    diffs = [[a - b for a, b in zip(v, vertices[0])] for v in vertices[1:]]
    normal = nullspace(diffs, width)
    if len(normal) != 1:
        raise _Fallback("a facet of Qhull's hull has affinely dependent vertices")
    a = primitive(normal[0])
    b = sum(x * y for x, y in zip(a, vertices[0]))
    if inside is not None and sum(x * y for x, y in zip(a, inside)) < b:
        a, b = [-x for x in a], -b
    return a, b


def _violated(a: Sequence[int], b: int, points: Sequence[Sequence[int]], array) -> bool:
    """Does some point have ``a . x < b``?  Floats decide where they safely can, integers elsewhere."""
    import numpy as np

    coeff = np.array(a, dtype=float)
    residual = array @ coeff - float(b)
    scale = (np.abs(array) @ np.abs(coeff) + abs(float(b))) * 1e-9 + 1e-9
    if bool((residual < -scale).any()):
        return True
    for i in np.nonzero(residual <= scale)[0]:
        if sum(x * y for x, y in zip(a, points[int(i)])) < b:
            return True
    return False


def _qhull_facets(points: list[tuple[int, ...]]) -> list[tuple[list[int], int]]:
    import numpy as np
    from scipy.spatial import ConvexHull, QhullError

    array = np.array(points, dtype=float)
    try:
        hull = ConvexHull(array)  # triangulated (scipy passes Qt); never QJ
    except QhullError as why:
        raise _Fallback(f"Qhull failed: {str(why).splitlines()[0]}") from None
    dim = len(points[0])
    planes = len({tuple(np.round(e / np.abs(e[:-1]).max(), 9)) for e in hull.equations})
    if planes > 2 * MAX_FACETS:  # far over the limit already in floating point: no exact work
        raise _Fallback(f"the hull has about {planes} facets, more than {MAX_FACETS}")
    centre = [sum(p[k] for p in points) for k in range(dim)]  # n * the centroid: strictly inside
    n = len(points)
    ridges: dict[tuple[int, ...], int] = {}
    found: dict[tuple[tuple[int, ...], int], None] = {}
    for simplex, equation in zip(hull.simplices, hull.equations):
        idx = sorted(int(i) for i in simplex)
        for ridge in itertools.combinations(idx, dim - 1):
            ridges[ridge] = ridges.get(ridge, 0) + 1
        try:
            a, b = _facet_through([points[i] for i in idx], None)
        except _Fallback:  # a flat triangle of a merged facet: the facet's plane through all its points
            near = np.abs(array @ equation[:-1] + equation[-1]) <= 1e-7 * (np.abs(array).max() + 1)
            on = [points[int(i)] for i in np.nonzero(near)[0]]
            basis = span_basis(on) if on else []
            if len(basis) != dim - 1:
                raise
            (normal,) = nullspace(basis, dim)
            a = primitive(normal)
            b = sum(x * y for x, y in zip(a, on[0]))
        if sum(x * y for x, y in zip(a, centre)) < b * n:
            a, b = [-x for x in a], -b
        found.setdefault((tuple(a), b), None)
    if any(c != 2 for c in ridges.values()):
        raise _Fallback("Qhull's boundary is not closed in exact arithmetic")
    if len(found) > MAX_FACETS:
        raise _Fallback(f"the hull has {len(found)} facets, more than {MAX_FACETS}")
    out = []
    for a, b in found:
        if _violated(a, b, points, array):
            raise _Fallback("a facet of Qhull's hull is not supporting in exact arithmetic")
        out.append((list(a), b))
    return out


def _simplex_facets(points: list[tuple[int, ...]]) -> list[tuple[list[int], int]]:
    """The facets of a simplex of observed points, chosen greedily (module docs)."""
    import numpy as np

    array = np.array(points, dtype=float)
    dim = len(points[0])
    chosen = [0]
    basis: list = []
    for _ in range(dim):
        origin = array[chosen[0]]
        rest = array - origin
        for q in basis:
            rest = rest - np.outer(rest @ q, q)
        far = np.einsum("ij,ij->i", rest, rest)
        far[chosen] = -1
        k = int(np.argmax(far))
        v = rest[k]
        basis.append(v / np.linalg.norm(v))
        chosen.append(k)
    vertices = [points[i] for i in chosen]
    if len(span_basis(vertices)) != dim:
        raise _Fallback("no simplex of observed points found")
    out = []
    for skip in range(dim + 1):
        face = [v for i, v in enumerate(vertices) if i != skip]
        out.append(_facet_through(face, vertices[skip]))
    return out


def safe_region(coords: Sequence[Term], points: Iterable[Sequence[Fraction]]) -> Region:
    """The region of the observed ``points`` (exact values, one per coordinate), as tests (module docs)."""
    coords = list(coords)
    unique = sorted(set(tuple(p) for p in points))
    if not coords or not unique:
        return Region((), tuple(coords), len(unique), 0, 0)
    width = len(coords)
    scale = [lcm(p[k].denominator for p in unique) for k in range(width)]
    ints = [tuple(int(v * s) for v, s in zip(p, scale)) for p in unique]
    basis = span_basis(ints)
    dim = len(basis)
    # the equations in row echelon form over the coordinates taken last first: each fixes the latest
    # coordinate it names, and the earliest ones stay free
    back = list(range(width - 1, -1, -1))
    equations, pivots = [], []
    if dim < width:
        reduced, at = rref([[row[k] for k in back] for row in nullspace(basis, width)], width)
        equations = [[row[back.index(k)] for k in range(width)] for row in reduced]
        pivots = [back[c] for c in at]
    tests: list[Term] = []
    origin = ints[0]
    for row in equations:  # in scaled coordinates: row . X = row . origin
        bound = sum(r * o for r, o in zip(row, origin))
        tests.append(write_test([r * s for r, s in zip(row, scale)], coords, "=", bound))
    free = [k for k in range(width) if k not in pivots]
    projected = sorted(set(tuple(p[k] for k in free) for p in ints))
    fallback = None
    facets: list[tuple[list[int], int]] = []
    if dim == 1:
        (k,) = free
        values = [p[0] for p in projected]
        facets = [([1], min(values)), ([-1], -max(values))]
    elif dim >= 2:
        try:
            if dim > MAX_DIMENSION:
                raise _Fallback(f"the hull has {dim} dimensions, more than {MAX_DIMENSION}")
            facets = _qhull_facets(projected)
        except _Fallback as why:
            fallback = str(why)
            facets = _simplex_facets(projected)

    def region_of(facets: list[tuple[list[int], int]], fallback: str | None) -> Region:
        out = list(tests)
        for a, b in facets:
            full = [Fraction(0)] * width
            for k, c in zip(free, a):
                full[k] = Fraction(c * scale[k])
            out.append(write_test(full, coords, ">=", Fraction(b)))
        out.sort(key=text)
        return Region(tuple(out), tuple(coords), len(unique), dim, len(facets), fallback)

    region = region_of(facets, fallback)
    if fallback is None:
        try:
            _check(region, ints, scale)
        except AssertionError as why:  # never seen: Qhull's facets failed the exact check; a safe region all the same
            if dim < 2:
                raise
            region = region_of(_simplex_facets(projected), str(why))
    return region


def _check(region: Region, points: Sequence[Sequence[int]], scale: Sequence[int]) -> None:
    """Every observed point satisfies every printed test, exactly: each test is parsed back
    (:func:`linear_form`) and checked on the scaled integer points."""
    import numpy as np

    index = {c: k for k, c in enumerate(region.coordinates)}
    array = np.array(points, dtype=float)
    for test in region.tests:
        form = linear_form(test.args[0])  # type: ignore[union-attr]
        assert form is not None
        coeffs = [Fraction(0)] * len(index)
        for monomial, c in form.items():
            coord = monomial[0] if len(monomial) == 1 else product(*monomial)
            coeffs[index[coord]] = c / scale[index[coord]]
        bound = rational_value(test.args[1])  # type: ignore[union-attr]
        den = lcm([c.denominator for c in coeffs] + [bound.denominator])
        a, b = [int(c * den) for c in coeffs], int(bound * den)
        ok = True
        if test.name in (">=", "="):  # type: ignore[union-attr]
            ok = not _violated(a, b, points, array)
        if test.name in ("=<", "="):  # type: ignore[union-attr]
            ok = ok and not _violated([-x for x in a], -b, points, array)
        if not ok:
            raise AssertionError(f"the region test {text(test)} excludes an observed point")


def metric_names(predicates: Mapping[tuple[str, int], Sequence]) -> frozenset[str]:
    """``total-cost`` and the names of the BK's ``metric_function/1`` facts."""
    names = set(METRIC_NAMES)
    for clause in predicates.get(("metric_function", 1), ()):
        head = getattr(clause, "head", None)
        if isinstance(head, Struct) and isinstance(head.args[0], Atom):
            names.add(head.args[0].name)
    return frozenset(names)


def _name(feature: Term) -> str | None:
    if isinstance(feature, Struct) and feature.name == "/" and len(feature.args) == 2:
        feature = feature.args[0]
    return feature.name if isinstance(feature, (Atom, Struct)) else None


def action_region(
    log, survivors: Iterable, metrics: frozenset[str] = METRIC_NAMES, degree: int = 1
) -> Region:
    """The safe region of one action from its conditions record (module docs).

    ``log`` is the action's :class:`~evolt_cli.pipeline.conditions.ConditionLog`;
    ``survivors`` its surviving hypotheses (their feature bindings name the
    product coordinates); ``degree=2`` adds every product of two coordinates.
    """
    base: list[tuple[Term, list[Fraction | None]]] = []
    for subject, column in log.columns.items():
        table = log.tables[subject]
        if is_param_subject(subject) or not is_own(subject) or not is_numeric(table) or _name(subject) in metrics:
            continue
        if not log.n or ABSENT in column:
            continue
        values = [exact(v.term.value) for v in table]  # type: ignore[union-attr]
        if any(v is None for v in values):
            continue
        base.append((subject, values))
    base.sort(key=lambda item: text(item[0]))
    names = [f for f, _ in base]
    known = set(names)
    products: set[tuple[int, int]] = set()
    position = {f: k for k, f in enumerate(names)}
    for h in survivors:
        bound = [v for _, v in getattr(h, "constants", ()) if is_binding(v) and v in known]
        for f, g in itertools.combinations(bound, 2):
            products.add(tuple(sorted((position[f], position[g]))))  # type: ignore[arg-type]
    if degree >= 2:
        products.update(itertools.combinations_with_replacement(range(len(names)), 2))
    columns = [log.columns[f] for f in names]
    rows = set(zip(*columns)) if columns else set()
    coords = names + [product(names[i], names[j]) for i, j in sorted(products)]
    points = []
    for row in rows:
        vals = [base[k][1][j] for k, j in enumerate(row)]
        points.append(tuple(vals) + tuple(vals[i] * vals[j] for i, j in sorted(products)))  # type: ignore[operator]
    order = sorted(range(len(coords)), key=lambda k: text(coords[k]))
    coords = [coords[k] for k in order]
    points = [tuple(p[k] for k in order) for p in points]
    return safe_region(coords, points)
