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

**Size limit.**  The hull is kept up to :data:`MAX_FACETS` facets.  Qhull's
cost grows with the facets it makes, and from 8 dimensions on a few hundred
points make hundreds of thousands of them (measured, uniform integer points,
CPU seconds for the plain ``ConvexHull``: 8 dimensions 0.7 s for 100 points,
3.9 s for 200, 29 s for 500; 9 dimensions 5.3 s for 100; 10 dimensions 1.5 s
for 50 and over 20 s for 100).  So Qhull never sees all the points at once
before it is clear that their hull is small (:func:`_small_hull`: hulls of
2, 4, 8, ... times a simplex's points, stopped at twice the limit).  When it
is not, the region is the hull of the observed points that fit the limit
(:func:`_within_budget`: a simplex of points far apart -- each next point the
farthest from the span of those chosen -- then the others, farthest from the
centroid first, each kept when the hull with it still has at most
:data:`MAX_FACETS` facets, at most :data:`MAX_TRIES` tried).  The hull of some
observed points lies inside the hull of all, so it is still safe, but some
observed pre-states may fall outside it, which :class:`Region` says
(``fallback``, ``kept``).  Measured with that rule, the whole region of 500
such points costs 1.6 s in 8 or 10 dimensions and 2.6 s in 12 (15 or 16
points kept), so Qhull runs up to :data:`MAX_DIMENSION` = 12 free coordinates;
beyond, and when an exact check fails, the region is the simplex of those far
points.  Never a bounding box, which could hold unsafe states.
"""

from __future__ import annotations

import itertools
import math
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

MAX_DIMENSION = 12
"""Free coordinates (after the equalities) up to which Qhull computes the hull (module docs: Size limit)."""

MAX_FACETS = 256
"""Facets of the hull at most; more and the region is the hull of fewer observed points."""

MAX_TRIES = 256
"""Points outside the hull so far that the fallback tries to add, at most."""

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
    fallback: str | None = None  # why the region is the hull of some observed points only (None: of all)
    kept: int = 0  # with a fallback: the observed points whose hull it is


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


def _simplex_vertices(points: list[tuple[int, ...]]) -> list[int]:
    """The indices of ``dim + 1`` affinely independent points, chosen greedily far apart (module docs)."""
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
        v, norm = rest[k], float(np.linalg.norm(rest[k]))
        if not norm > 0 or not math.isfinite(norm):  # rounding lost the direction: chosen exactly below
            break
        basis.append(v / norm)
        chosen.append(k)
    if len(span_basis([points[i] for i in chosen])) != dim:  # rounding: coordinates beyond float precision
        chosen = [0]
        for i in range(1, len(points)):  # exactly, greedily: the projected points span their space
            if len(span_basis([points[j] for j in (*chosen, i)])) == len(chosen):
                chosen.append(i)
                if len(chosen) == dim + 1:
                    break
    return chosen


def _simplex_facets(points: list[tuple[int, ...]]) -> list[tuple[list[int], int]]:
    """The facets of a simplex of observed points (:func:`_simplex_vertices`)."""
    vertices = [points[i] for i in _simplex_vertices(points)]
    dim = len(points[0])
    out = []
    for skip in range(dim + 1):
        face = [v for i, v in enumerate(vertices) if i != skip]
        out.append(_facet_through(face, vertices[skip]))
    return out


def _planes(hull) -> int:
    """Distinct facet planes of a Qhull hull (its triangles of one flat face count once)."""
    import numpy as np

    return len({tuple(np.round(e / np.abs(e[:-1]).max(), 9)) for e in hull.equations})


def _small_hull(points: list[tuple[int, ...]]) -> bool:
    """Does the hull of all ``points`` stay within :data:`MAX_FACETS`, as far as floating point tells?

    Qhull's cost grows with the facets it makes, and in 8 or more dimensions
    a few hundred points can make hundreds of thousands (module docs).  So
    the hull is first made of a simplex of points far apart, then of twice as
    many points each time (the others in their sorted order), and the answer
    is no as soon as one of them has more than twice the limit.
    """
    import numpy as np
    from scipy.spatial import ConvexHull, QhullError

    array = np.array(points, dtype=float)
    first = _simplex_vertices(points)
    taken = set(first)
    order = first + [i for i in range(len(points)) if i not in taken]
    size = len(first)
    while True:
        size = min(2 * size, len(order))
        try:
            planes = _planes(ConvexHull(array[order[:size]]))
        except QhullError:
            return True  # the full hull's own call says what went wrong
        if planes > 2 * MAX_FACETS:
            return False
        if size == len(order):
            return planes <= MAX_FACETS


def _within_budget(points: list[tuple[int, ...]]) -> list[tuple[int, ...]]:
    """Observed points whose hull has at most :data:`MAX_FACETS` facets, chosen greedily (module docs).

    A simplex of points far apart first; then the other points, farthest
    from the centroid first, each taken when the hull with it still has at
    most the limit (at most :data:`MAX_TRIES` tried).  The hull of any of
    the observed points lies inside the hull of all of them: safe.
    """
    import numpy as np
    from scipy.spatial import ConvexHull, QhullError

    array = np.array(points, dtype=float)
    chosen = _simplex_vertices(points)
    taken = set(chosen)
    centre = array.mean(axis=0)
    far = ((array - centre) ** 2).sum(axis=1)
    order = sorted((i for i in range(len(points)) if i not in taken), key=lambda i: (-far[i], points[i]))
    hull = ConvexHull(array[chosen])
    tries = 0
    for i in order:
        slack = hull.equations[:, :-1] @ array[i] + hull.equations[:, -1]
        if (slack <= 1e-9 * (np.abs(array[i]).sum() + 1)).all():
            continue  # inside the hull of those chosen: it adds nothing
        tries += 1
        if tries > MAX_TRIES:
            break
        try:
            bigger = ConvexHull(array[chosen + [i]])
        except QhullError:
            continue
        if _planes(bigger) <= MAX_FACETS:
            chosen.append(i)
            hull = bigger
    return [points[i] for i in sorted(chosen)]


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
    kept = projected
    facets: list[tuple[list[int], int]] = []
    if dim == 1:
        (k,) = free
        values = [p[0] for p in projected]
        facets = [([1], min(values)), ([-1], -max(values))]
    elif dim >= 2:
        try:
            if dim > MAX_DIMENSION:
                raise _Fallback(f"the hull has {dim} dimensions, more than {MAX_DIMENSION}")
            try:
                if not _small_hull(projected):
                    raise _Fallback(f"the hull has more than {MAX_FACETS} facets")
                facets = _qhull_facets(projected)
            except _Fallback as why:
                if "facets" not in str(why):
                    raise
                kept = _within_budget(projected)
                facets = _qhull_facets(kept)
                fallback = f"{why}: the region is the hull of {len(kept)} of the {len(projected)} observed points"
        except _Fallback as why:
            kept = [projected[i] for i in _simplex_vertices(projected)]
            facets = _simplex_facets(projected)
            fallback = f"{why}: the region is a simplex of {len(kept)} observed points"

    def region_of(facets: list[tuple[list[int], int]], fallback: str | None) -> Region:
        out = list(tests)
        for a, b in facets:
            full = [Fraction(0)] * width
            for k, c in zip(free, a):
                full[k] = Fraction(c * scale[k])
            out.append(write_test(full, coords, ">=", Fraction(b)))
        out.sort(key=text)
        return Region(tuple(out), tuple(coords), len(unique), dim, len(facets), fallback, 0 if fallback is None else len(kept))

    region = region_of(facets, fallback)
    full = {tuple(p[k] for k in free): p for p in ints}  # on the affine hull, the free coordinates fix the point
    try:
        _check(region, [full[p] for p in kept], scale)
    except AssertionError as why:  # never seen: Qhull's facets failed the exact check; a safe region all the same
        if dim < 2:
            raise
        kept = [projected[i] for i in _simplex_vertices(projected)]
        region = region_of(_simplex_facets(projected), f"{why}: the region is a simplex of {len(kept)} observed points")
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
