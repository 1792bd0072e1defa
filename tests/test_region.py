"""The safe numeric region (docs/conditions.md, "Where numbers allow an action"): the hull, exactly."""

from __future__ import annotations

import json
import random
import shutil
import subprocess
from fractions import Fraction as F

import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

import evolt_cli.theory as theory_api
from evolt_cli.cli import main
from evolt_cli.pipeline import region as region_module
from evolt_cli.pipeline.region import holds, linear_form, safe_region
from evolt_cli.syntax.terms import Atom

X, Y, Z = Atom("x"), Atom("y"), Atom("z")


def texts(region) -> list[str]:
    return [theory_api.test_text(t) for t in region.tests]


def inside(region, point) -> bool:
    values = dict(zip(region.coordinates, point))
    return all(holds(t, lambda f: region_module.coordinate_value(f, values)) for t in region.tests)


def test_a_square_with_inner_points_is_four_facets():
    pts = [(F(a), F(b)) for a in (0, 1, 2) for b in (0, 1, 2)]
    r = safe_region([X, Y], pts)
    assert texts(r) == ["x =< 2", "x >= 0", "y =< 2", "y >= 0"]
    assert (r.dimension, r.facets, r.fallback) == (2, 4, None)
    assert all(inside(r, p) for p in pts)
    assert not inside(r, (F(3), F(1))) and not inside(r, (F(-1, 10), F(1)))


def test_a_triangle_prints_coprime_integers_and_exact_rationals():
    pts = [(F(0), F(0)), (F(1, 2), F(0)), (F(0), F(3, 4))]
    r = safe_region([X, Y], pts)
    assert texts(r) == ["3 * x + 2 * y =< 3/2", "x >= 0", "y >= 0"]
    assert inside(r, (F(1, 4), F(3, 8))) and not inside(r, (F(1, 4), F(3, 8) + F(1, 1000)))


def test_flat_data_gives_equalities_and_one_dimension_gives_min_max():
    r = safe_region([X, Y, Z], [(F(1), F(5), F(6)), (F(2), F(5), F(7)), (F(4), F(5), F(9))])
    assert texts(r) == ["x - z = -5", "x =< 4", "x >= 1", "y = 5"]
    assert r.dimension == 1
    assert texts(safe_region([X], [(F(7, 2),)])) == ["x = 7/2"]


def test_a_logged_decimal_is_taken_as_written():
    assert region_module.exact(5.676) == F(5676, 1000)
    r = safe_region([X], [(region_module.exact(0.1),), (region_module.exact(0.3),)])
    assert texts(r) == ["x =< 3/10", "x >= 1/10"]


def test_over_the_size_limit_the_region_is_a_simplex_of_observed_points(monkeypatch):
    monkeypatch.setattr(region_module, "MAX_FACETS", 3)
    pts = [(F(a), F(b)) for a in (0, 1, 2) for b in (0, 1, 2)]
    r = safe_region([X, Y], pts)
    assert r.fallback is not None and "more than 3" in r.fallback
    assert r.facets == 3
    kept = [p for p in pts if inside(r, p)]
    assert 3 <= len(kept) < len(pts)  # its vertices are observed points, and some observations fall outside
    grid = [(F(a, 4), F(b, 4)) for a in range(-4, 13) for b in range(-4, 13)]
    assert all(0 <= p[0] <= 2 and 0 <= p[1] <= 2 for p in grid if inside(r, p))  # inside the hull: safe


@settings(max_examples=30, deadline=None)
@given(st.lists(st.tuples(*[st.integers(-20, 20)] * 3), min_size=1, max_size=40), st.integers(1, 3))
def test_the_region_holds_every_point_and_agrees_with_scipy_on_others(raw, scale):
    pts = [tuple(F(v, scale) for v in p) for p in raw]
    r = safe_region([X, Y, Z], pts)
    assert all(inside(r, p) for p in pts)
    if r.dimension == 3 and r.fallback is None:
        import numpy as np
        from scipy.spatial import Delaunay

        tri = Delaunay(np.array(pts, dtype=float))
        rnd = random.Random(len(raw))
        for _ in range(40):
            q = tuple(F(rnd.randint(-25 * scale, 25 * scale), scale) for _ in range(3))
            found = tri.find_simplex(np.array([float(v) for v in q])) >= 0
            near = any(abs(float(_slack(t, q, r))) < 1e-6 for t in r.tests)
            if not near:
                assert inside(r, q) == bool(found), q


def _slack(test, q, r):
    values = dict(zip(r.coordinates, q))
    form = linear_form(test.args[0])
    total = sum(c * region_module.coordinate_value(m[0], values) for m, c in form.items())
    return total - region_module.rational_value(test.args[1])


# -- learn, test, diff, explain, files ------------------------------------------------------


def fly_log(folder, rows):
    """rows: (fuel, distance) pre-states of fly(p1, a, b), fuel burnt 4 per unit of distance."""
    folder.mkdir(parents=True, exist_ok=True)
    states, actions = [], []
    for k, (fuel, dist) in enumerate(rows):
        states.append(f"episode(e{k}).")
        actions.append(f"episode(e{k}).")
        for t, (f, at) in enumerate(((fuel, "a"), (fuel - 4 * dist, "b"))):
            states.append(
                f"state_spec({2 * t + 1}, [[fuel, p1:obj, {f}:num], [distance, a:obj, b:obj, {dist}:num], "
                f"[distance, b:obj, a:obj, {dist}:num], [at, p1:obj, a:obj, {int(at == 'a')}:bool], "
                f"[at, p1:obj, b:obj, {int(at == 'b')}:bool]])."
            )
        actions.append("action(fly, 2, [p1:obj, a:obj, b:obj]).")
    (folder / "states.pl").write_text("\n".join(states) + "\n")
    (folder / "actions.pl").write_text("\n".join(actions) + "\n")
    (folder / "bk.pl").write_text("key(fuel, 1).\nkey(distance, 2).\nkey(at, 2).\n")
    return [str(folder / "states.pl"), str(folder / "actions.pl"), "--bk", str(folder / "bk.pl")]


TRAIN = [(40, 10), (100, 10), (20, 5), (100, 5), (100, 20), (80, 20), (60, 12)]


def test_learn_writes_the_region_and_test_checks_it(tmp_path):
    args = fly_log(tmp_path / "train", TRAIN)
    out = tmp_path / "t.pl"
    run = CliRunner().invoke(main, ["learn", *args, "--conditions", "-q", "-o", str(out)])
    assert run.exit_code == 0, run.output
    (fly,) = theory_api.read_theory_file(str(out)).actions
    got = [theory_api.test_text(t) for t in fly.requires]
    assert "fuel(param(1)) - 4 * distance(param(2), param(3)) >= 0" in got
    assert "distance(param(2), param(3)) - distance(param(3), param(2)) = 0" in got
    assert "fuel(param(1)) =< 100" in got
    assert got == sorted(got)
    ok = CliRunner().invoke(main, ["test", str(out), *fly_log(tmp_path / "in", [(50, 10), (90, 15)]), "-q"])
    assert ok.exit_code == 0, ok.output
    outside = fly_log(tmp_path / "out", [(30, 10)])
    bad = CliRunner().invoke(main, ["test", str(out), *outside, "--format", "json"])
    assert bad.exit_code == 0  # outside the region is counted apart, not a refutation: it fails only with --strict
    report = json.loads(bad.stdout)
    assert "outside the numeric region" in bad.stdout and report["outside_region"] == 1
    assert "fuel(param(1)) - 4 * distance(param(2), param(3)) >= 0" in json.dumps(report)
    assert CliRunner().invoke(main, ["test", str(out), *outside, "--strict", "-q"]).exit_code == 1


def test_the_region_survives_json_and_diff_names_its_tests(tmp_path):
    out = tmp_path / "t.pl"
    CliRunner().invoke(main, ["learn", *fly_log(tmp_path / "a", TRAIN), "--conditions", "-q", "-o", str(out)])
    theory = theory_api.read_theory_file(str(out))
    assert theory_api.from_json(theory_api.to_json(theory)) == theory
    assert theory_api.to_prolog(theory_api.from_json(theory_api.to_json(theory))) == out.read_text()
    smaller = tmp_path / "s.pl"
    CliRunner().invoke(main, ["learn", *fly_log(tmp_path / "b", TRAIN[:-2]), "--conditions", "-q", "-o", str(smaller)])
    diff = CliRunner().invoke(main, ["diff", str(smaller), str(out)])
    assert diff.exit_code == 1
    assert "distance(param(2), param(3)) =< 20" in diff.stdout


def test_a_theory_with_a_region_consults_in_swi_prolog_without_warnings(tmp_path):
    if shutil.which("swipl") is None:
        pytest.skip("SWI-Prolog is not installed")
    out = tmp_path / "t.pl"
    CliRunner().invoke(main, ["learn", *fly_log(tmp_path / "a", TRAIN + [(33.5, 1.25)]), "--conditions", "-q",
                              "-o", str(out)])
    assert "/" in out.read_text().split("action_requires")[1]  # a rational constant N/D
    goal = f"consult('{out}'), action_requires(fly, T), length(T, N), write(N), nl, halt"
    run = subprocess.run(["swipl", "-q", "-g", goal, "-t", "halt(1)"], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    assert run.stderr == ""
    assert int(run.stdout) > 3


def test_without_conditions_there_is_no_region(tmp_path):
    out = tmp_path / "t.pl"
    CliRunner().invoke(main, ["learn", *fly_log(tmp_path / "a", TRAIN), "-q", "-o", str(out)])
    assert "action_requires" not in out.read_text()


def test_explain_shows_the_region_in_text_and_json(tmp_path):
    args = fly_log(tmp_path / "a", TRAIN)
    text = CliRunner().invoke(main, ["explain", "fly", *args, "--conditions", "--limit", "0"])
    assert text.exit_code == 0, text.output
    assert "the safe numeric region" in text.stdout
    assert "affine hull of dimension 2: 1 equalities, 4 facets" in text.stdout
    assert "requires  fuel(param(1)) - 4 * distance(param(2), param(3)) >= 0" in text.stdout
    js = CliRunner().invoke(main, ["explain", "fly", *args, "--conditions", "--format", "json"])
    region = json.loads(js.stdout)["region"]
    assert region["points"] == len(TRAIN) and region["dimension"] == 2 and region["fallback"] is None
    assert region["coordinates"] == ["distance(param(2), param(3))", "distance(param(3), param(2))", "fuel(param(1))"]
    plain = CliRunner().invoke(main, ["explain", "fly", *args, "--format", "json"])
    assert json.loads(plain.stdout)["region"] is None  # only with --conditions


def test_precondition_degree_2_adds_the_products_and_is_recorded(tmp_path):
    args = fly_log(tmp_path / "a", TRAIN)
    out = tmp_path / "t.pl"
    run = CliRunner().invoke(main, ["learn", *args, "--precondition-degree", "2", "-q", "-o", str(out)])
    assert run.exit_code == 0, run.output
    text = out.read_text()
    assert "; conditions: max-tests 2; precondition-degree 2" in text.splitlines()[2]  # implies --conditions
    theory = theory_api.read_theory_file(str(out))
    assert theory.precondition_degree == 2 and theory_api.from_json(theory_api.to_json(theory)) == theory
    (fly,) = theory.actions
    got = [theory_api.test_text(t) for t in fly.requires]
    assert any("fuel(param(1)) * fuel(param(1))" in t for t in got)  # a square is a coordinate
    again = tmp_path / "again.pl"
    CliRunner().invoke(main, ["learn", *args, "--like", str(out), "-q", "-o", str(again)])
    assert again.read_text() == text  # --like takes the degree from the header
    plain = tmp_path / "plain.pl"
    CliRunner().invoke(main, ["learn", *args, "--conditions", "-q", "-o", str(plain)])
    assert "precondition-degree" not in plain.read_text()
    assert "fuel(param(1)) * fuel(param(1))" not in plain.read_text()


def test_jobs_and_streaming_learn_the_same_region(tmp_path):
    args = fly_log(tmp_path / "a", TRAIN + [(70, 15), (90, 7)])
    outs = []
    for extra in ([], ["--jobs", "2"], ["--jobs", "3"]):
        run = CliRunner().invoke(main, ["learn", *args, "--conditions", "-q", *extra])
        assert run.exit_code == 0, run.output
        outs.append(run.stdout)
    assert outs[0] == outs[1] == outs[2]
    assert "fuel(param(1)) - 4 * distance(param(2), param(3)) >= 0" in outs[0]
