"""PDDL as the published N-SAM benchmarks write it, and the benchmark script.

The snippets are made up, each in the syntax of a published domain or
trajectory that the importer met (farmland, sailing, depots, zenotravel of the
numeric-sam datasets): a type glued to its dash (``?f1 ?f2 -farm``), a 0-ary
fluent written ``(cost )``, negative and float values, ``( and)``, a state
closed by `` )``.  ``bench/nsam.py`` is tested on the repository's own
``data/zenotravel`` (random problems of numeric Zenotravel).
"""

from __future__ import annotations

import importlib.util
import shutil
import sys

import pytest

from evolt_cli.pddl.importer import import_pddl, read_domain
from evolt_cli.errors import ParseError

from golden import ROOT

GLUED = """(define (domain farms)
    (:types farm -object)
    (:predicates (adj ?f1 ?f2 -farm))
    (:functions (x ?b -farm) (cost) -number)
    (:action move
         :parameters(?f1 ?f2 -farm)
         :precondition ( and (adj ?f1 ?f2))
         :effect (and(decrease (x ?f1) 1) (increase (x ?f2) 1.5) (increase (cost) 1))))
"""

TRAJECTORY = (
    "((:init (= (cost ) 0.0) (= (x f0) -2.0) (= (x f1) 0.5) (adj f0 f1))\n"
    "(operator: (move f0 f1))\n"
    "(:state (= (cost ) 1.0) (= (x f0) -3.0) (= (x f1) 2.0)  (adj f0 f1) )\n"
    ")"
)


def test_a_type_glued_to_its_dash_is_a_type(tmp_path):
    (tmp_path / "d.pddl").write_text(GLUED)
    domain = read_domain(str(tmp_path / "d.pddl"))
    assert domain.types == {"farm": "object"}
    assert domain.actions["move"].signature.params == (("?f1", "farm"), ("?f2", "farm"))
    assert domain.predicates["adj"].params == (("?f1", "farm"), ("?f2", "farm"))
    assert [s.params for s in domain.functions.values()] == [(), (("?b", "farm"),)]  # by name: cost, x


def test_the_published_trajectory_syntax_imports(tmp_path):
    (tmp_path / "d.pddl").write_text(GLUED)
    (tmp_path / "p1.trajectory").write_text(TRAJECTORY)
    out = import_pddl(str(tmp_path / "d.pddl"), [str(tmp_path / "p1.trajectory")])
    assert out.states.split("episode(p1).\n")[1] == (
        "state_spec(1, [\n    [adj, f0, f1, 1:bool],\n    [cost, 0.0:num],\n"
        "    [x, f0, -2.0:num],\n    [x, f1, 0.5:num]\n]).\n"
        "state_spec(3, [\n    [adj, f0, f1, 1:bool],\n    [cost, 1.0:num],\n"
        "    [x, f0, -3.0:num],\n    [x, f1, 2.0:num]\n]).\n"
    )
    assert out.actions.endswith("action(move, 2, [f0:farm, f1:farm]).\n")


def test_a_dash_type_with_no_names_before_it_is_located(tmp_path):
    (tmp_path / "d.pddl").write_text("(define (domain d)\n (:predicates (p -farm)))")
    with pytest.raises(ParseError) as info:
        read_domain(str(tmp_path / "d.pddl"))
    assert (info.value.pos.line, info.value.pos.column) == (2, 18)


# -- bench/nsam.py ------------------------------------------------------------------


def _nsam():
    spec = importlib.util.spec_from_file_location("nsam", ROOT / "bench" / "nsam.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["nsam"] = module
    spec.loader.exec_module(module)
    return module


def test_effects_are_compared_in_one_form():
    nsam = _nsam()
    assert nsam.canonical("(decrease (x ?p1) 4)") == nsam.canonical("(increase (x ?p1) -4.0)") == "(increase (x ?1) -4)"
    assert nsam.canonical("(increase (x ?p1) (- 2))") == "(increase (x ?1) -2)"
    assert nsam.canonical("(increase (f) (* (b ?p1) (a ?p2 ?p3)))") == "(increase (f) (* (a ?2 ?3) (b ?1)))"
    assert nsam.canonical("(decrease (fuel ?p1) (d ?p2))") == "(decrease (fuel ?1) (d ?2))"  # not a number: kept
    assert nsam.canonical("(increase (x ?p1) 1.5)") != nsam.canonical("(increase (x ?p1) 1)")
    assert nsam.canonical("(increase (c ?p3) (* 1 (w ?p2)))") == "(increase (c ?3) (w ?2))"
    assert nsam.canonical("(increase (c ?p3) (* -1 (w ?p2)))") == "(decrease (c ?3) (w ?2))"
    assert nsam.grounded("(increase (f) (* (distance city0 city1) 2))") and not nsam.grounded("(increase (f ?p1) (g))")


def test_the_benchmark_states_every_effect_of_the_simulated_zenotravel(tmp_path):
    nsam = _nsam()
    folder = tmp_path / "zeno"
    folder.mkdir()
    for f in [ROOT / "data/zenotravel/domain.pddl", *sorted((ROOT / "data/zenotravel").glob("*.trajectory"))]:
        shutil.copy(f, folder)
    result = nsam.measure(folder, tmp_path / "out", max_trajectories=30, timeout=600)
    assert result["learn"]["exit"] == 0, result["learn"]["stderr"]
    rows = {a["action"]: a for a in result["actions"]}
    assert set(rows) == {"board", "debark", "fly", "zoom", "refuel"}
    assert result["totals"]["effects"] == 15
    assert result["totals"]["stated"] == result["totals"]["exported"] == 15
    assert rows["refuel"]["detail"][0]["effect"] == "(assign (fuel ?1) (capacity ?1))"
    # with two trajectories fewer, the same effects are there, perhaps among more candidates
    fewer = nsam.measure(folder, tmp_path / "out2", max_trajectories=4, timeout=600)
    assert fewer["totals"]["stated"] == 15 and fewer["totals"]["spurious"] >= result["totals"]["spurious"]


def test_effect_forms_give_every_candidates_pddl_effect():
    from evolt_cli.pddl.exporter import effect_forms
    from evolt_cli.theory import read_theory_file

    forms = dict(effect_forms(read_theory_file(str(ROOT / "data/trucks/expected.pl")))["load"])
    assert "(increase (current_load ?p2) (weight ?p1))" in forms["current_load(param(2))"]
    assert None in forms["current_load(param(2))"]  # increased/2: no PDDL form
