"""The size limits of the safe numeric region (docs/conditions.md#the-safe-numeric-region, "Its size limit").

Over the facet limit the region is the hull of as many observed points as
fit, never a looser region: inside the hull of all of them.
"""

from __future__ import annotations

import math
import random
from fractions import Fraction as F

from evolt_cli.pipeline import region as region_module
from evolt_cli.pipeline.region import holds, safe_region
from evolt_cli.syntax.terms import Atom


def inside(region, point) -> bool:
    values = dict(zip(region.coordinates, point))
    return all(holds(t, lambda f: region_module.coordinate_value(f, values)) for t in region.tests)


def polygon(n: int, radius: int = 1000) -> list[tuple[F, F]]:
    """``n`` integer points near a circle: every one a vertex of their hull (n edges)."""
    return [(F(round(radius * math.cos(2 * math.pi * k / n))), F(round(radius * math.sin(2 * math.pi * k / n))))
            for k in range(n)]


def test_over_the_facet_limit_the_region_is_the_hull_of_the_points_that_fit(monkeypatch):
    monkeypatch.setattr(region_module, "MAX_FACETS", 8)
    pts = polygon(24)
    r = safe_region([Atom("x"), Atom("y")], pts)
    assert r.fallback is not None and "more than 8 facets" in r.fallback
    assert r.facets <= 8 and r.kept > 3  # more than a simplex (a triangle) of observed points
    assert "the hull of %d of the 24 observed points" % r.kept in r.fallback
    on = [p for p in pts if inside(r, p)]
    assert len(on) == r.kept  # its vertices are observed points, and the others fall outside
    # inside the hull of all points: a grid point outside the 24-gon's hull is outside the region too
    monkeypatch.setattr(region_module, "MAX_FACETS", 256)
    full = safe_region([Atom("x"), Atom("y")], pts)
    assert full.fallback is None and full.facets == 24
    grid = [(F(a), F(b)) for a in range(-1100, 1101, 50) for b in range(-1100, 1101, 50)]
    assert all(inside(full, p) for p in grid if inside(r, p))
    assert sum(inside(r, p) for p in grid) < sum(inside(full, p) for p in grid)


def test_nine_free_coordinates_get_the_exact_hull():
    # a simplex in 9 dimensions and points inside it: 10 facets, computed (the limit was 8 coordinates)
    coords = [Atom(f"x{k}") for k in range(9)]
    corners = [tuple(F(0) for _ in range(9))] + [tuple(F(10 if j == k else 0) for j in range(9)) for k in range(9)]
    rnd = random.Random(9)
    inner = [tuple(F(rnd.randint(0, 1)) for _ in range(9)) for _ in range(20)]
    r = safe_region(coords, corners + inner)
    assert r.fallback is None and r.dimension == 9 and r.facets == 10
    assert all(inside(r, p) for p in corners + inner)
    assert not inside(r, tuple(F(2) for _ in range(9)))  # 18 > 10: beyond the slanted facet


def test_many_points_in_ten_dimensions_stay_cheap():
    import time

    rnd = random.Random(10)
    coords = [Atom(f"x{k:02d}") for k in range(10)]
    pts = [tuple(F(rnd.randint(0, 100)) for _ in range(10)) for _ in range(300)]
    start = time.process_time()
    r = safe_region(coords, pts)
    spent = time.process_time() - start
    assert r.fallback is not None and r.facets <= region_module.MAX_FACETS
    assert sum(inside(r, p) for p in pts) == r.kept >= 11
    assert spent < 30  # the plain hull of these points takes minutes (docs); about 1 s here on a quiet machine


def test_values_beyond_float_precision_get_an_exact_region():
    """Found by review: values near 1e20 that differ by units are one point to floats, so Qhull and the float
    choice of a simplex both failed, and `learn --conditions` ended in a traceback (`no simplex of observed
    points found`) with a numpy warning.  The simplex is now chosen exactly: a region inside the hull whose
    corners are observed points."""
    big = 10 ** 20
    rows = [(1, 0, 2), (0, 3, 3), (3, 3, 1), (0, 3, 0), (3, 3, 0), (3, 2, 1), (0, 2, 0), (0, 0, 0), (3, 1, 3), (0, 1, 3), (3, 1, 2)]
    pts = [(F(big + x), F(big + y), F(z)) for x, y, z in rows]
    r = safe_region([Atom("x"), Atom("y"), Atom("z")], pts)
    assert r.dimension == 3 and r.fallback is not None and "simplex of 4 observed points" in r.fallback
    assert r.facets == 4 and sum(inside(r, p) for p in pts) >= 4  # its corners, at least
    assert not inside(r, (F(big - 1), F(big), F(0)))  # left of every observed x
