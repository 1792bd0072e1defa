"""Plans and their trajectories learn one theory (docs/planning.md#import).

tests/plans-and-trajectories/ holds, for two of the planning-check domains
(fleet: types under a hierarchy, fuel and loads; gridbot: grid moves and a
charger), three training problems, the plan ENHSP found for each, and the
trajectory that unified-planning's simulator wrote from that plan (not ours:
bench/planbench/planning.py).  `evolt import pddl` of the problem and plan
pairs and of the trajectories must give logs that differ at most in the
declared type of an object (a problem declares ``city1 - city``; a trajectory
only shows what its predicates imply, ``place``), and the same theory with
``--conditions``.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from click.testing import CliRunner

from evolt_cli.cli import main

CASES = Path(__file__).resolve().parent / "plans-and-trajectories"


def _run(*args: str) -> str:
    result = CliRunner().invoke(main, list(args))
    assert result.exit_code == 0, result.output
    return result.stdout


def _body(text: str) -> str:
    return re.sub(r"^%.*\n", "", text, flags=re.M)


@pytest.mark.parametrize("domain", ["fleet", "gridbot"])
def test_plans_learn_the_theory_of_their_trajectories(domain, tmp_path):
    folder = CASES / domain
    problems = sorted(folder.glob(f"{domain}-*.pddl"))
    assert len(problems) == 3
    pairs = [str(p) for problem in problems for p in (problem, problem.with_suffix(".plan"))]
    trajectories = [str(problem.with_suffix(".trajectory")) for problem in problems]
    plans, runs = tmp_path / "plans", tmp_path / "trajectories"
    _run("import", "pddl", str(folder / "domain.pddl"), *pairs, "-o", str(plans))
    _run("import", "pddl", str(folder / "domain.pddl"), *trajectories, "-o", str(runs))

    # the logs: the same entries, up to the object types a trajectory cannot know
    def untyped(path: Path) -> str:
        return re.sub(r"(\w+):\w+", r"\1:T", _body(path.read_text()))

    for name in ("states.pl", "actions.pl"):
        assert untyped(plans / name) == untyped(runs / name)

    # the theories, each learned with the plans' domain.pl (it has the metric the problems name)
    bk = str(plans / "domain.pl")
    theories = [
        _body(_run("learn", str(logs / "states.pl"), str(logs / "actions.pl"), "--bk", bk, "--conditions", "-q"))
        for logs in (plans, runs)
    ]
    assert theories[0] == theories[1]
    assert theories[0].count("action_theory(") == (4 if domain == "fleet" else 2)
    assert "action_requires(" in theories[0]
    if domain == "fleet":  # the three plans drive to cities only; the domain says any place (pddl_action/2)
        assert "action_theory(drive, [_P1:truck, _P2:place, _P3:place]," in theories[0]
        assert "action_theory(refuel, [_P1:truck, _P2:depot]," in theories[0]


def test_a_declared_signature_widens_only_the_types_under_it(tmp_path):
    from evolt_cli.knowledge.bk import load_bk
    from evolt_cli.knowledge.types import declared_params

    (tmp_path / "d.pl").write_text(
        "type(place, obj).\ntype(city, place).\ntype(depot, place).\ntype(truck, obj).\n"
        "pddl_action(drive, [truck, place, place]).\n"
    )
    bk = load_bk([str(tmp_path / "d.pl")])
    assert declared_params(bk.predicates, bk.types, "drive", ("truck", "city", "place")) == ("truck", "place", "place")
    # a seen type not under the declared one, another action, another length: as seen
    assert declared_params(bk.predicates, bk.types, "drive", ("truck", "truck", "city")) == ("truck", "truck", "place")
    assert declared_params(bk.predicates, bk.types, "load", ("truck", "city")) == ("truck", "city")
    assert declared_params(bk.predicates, bk.types, "drive", ("truck", "city")) == ("truck", "city")
