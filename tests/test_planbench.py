"""The planning check (bench/planbench/) on a tiny domain, end to end.

Training problems are solved by ENHSP under the true domain, their plans
become logs (``evolt import pddl``), ``evolt learn --conditions`` learns a
theory, ``evolt export pddl`` writes it as a domain, ENHSP plans with that
domain on held-out problems, and every plan it finds is replayed in the true
domain by unified-planning's validator.  Skipped, with the reason, where Java,
up-enhsp or unified-planning is missing (``make test`` installs the last two
with the ``plan`` extra; Java is Debian's default-jre-headless).
"""

from __future__ import annotations

import random
import sys
from fractions import Fraction
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "bench"))
from planbench import compare, planning, problems  # noqa: E402
from planbench import run as planbench  # noqa: E402

WHY = planning.missing()
pytestmark = pytest.mark.skipif(WHY is not None, reason=f"the planning check needs Java, ENHSP and unified-planning: {WHY}")

# Carts on a line of stops; a move needs a track and enough charge for the track's length.
SHUTTLE = """(define (domain shuttle)
  (:requirements :strips :typing :numeric-fluents)
  (:types cart stop - object)
  (:predicates (at ?c - cart ?s - stop) (track ?from ?to - stop))
  (:functions (travelled ?c - cart) (span ?from ?to - stop))
  (:action go
    :parameters (?c - cart ?from ?to - stop)
    :precondition (and (at ?c ?from) (track ?from ?to))
    :effect (and (not (at ?c ?from)) (at ?c ?to) (increase (travelled ?c) (span ?from ?to)))))
"""


def shuttle(seed: int) -> problems.Problem:
    rng = random.Random(seed)
    stops = [f"s{i}" for i in range(1, rng.randint(3, 5) + 1)]
    atoms: list[tuple[str, ...]] = []
    numbers: dict[tuple[str, ...], int] = {("travelled", "cart1"): 0}
    for a, b in zip(stops, stops[1:]):
        atoms += [("track", a, b), ("track", b, a)]
        numbers[("span", a, b)] = numbers[("span", b, a)] = rng.randint(1, 5)
    start, goal = rng.sample(stops, 2)
    atoms.append(("at", "cart1", start))
    objects = [(s, "stop") for s in stops] + [("cart1", "cart")]
    return problems.Problem(f"shuttle-{seed}", "shuttle", objects, atoms, numbers, f"(at cart1 {goal})")


@pytest.fixture(scope="module")
def shuttle_domain(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("planbench") / "shuttle.pddl"
    path.write_text(SHUTTLE)
    return path


def test_route_learned_plans_are_valid_in_the_true_domain(shuttle_domain, tmp_path):
    result = planbench.run_domain("shuttle", shuttle_domain, shuttle, 4, 4, tmp_path, "plans", 120, compare_import=True)
    assert "error" not in result, result.get("error")
    assert result["training_plans"] == 4 and result["logged_steps"] > 0 and result["unseen_actions"] == []
    assert result["imported_from"] == "plans" and result["plans_learn_as_trajectories"] is True
    assert sum(result["training_actions"].values()) == result["logged_steps"]
    assert result["solved_true"] == result["problems"] == 4
    found = [r for r in result["held_out"] if r["learned"] == "solved"]
    assert found, [r.get("learned_message") for r in result["held_out"]]
    assert all(r["valid"] for r in found), [r.get("invalid_because") for r in found]
    assert result["all_found_valid"] and result["valid_in_true"] == len(found)
    # the true plans, step by step in the learned domain: each step the learned domain allows has the true effect
    # (it may allow fewer: its numeric region is the hull of the few pre-states seen, travelled = 0 when every
    # training plan had one step)
    assert result["true_steps"] > 0 and result["true_steps_allowed"] > 0
    assert result["true_steps_same_effects"] == result["true_steps_allowed"], [
        r["true_plan_in_learned"]["first_difference"] for r in result["held_out"]]
    assert (tmp_path / "shuttle" / "learned.pddl").read_text().startswith("; PDDL domain exported by `evolt export pddl`")
    # every true effect of go, checked on every grounding in the states of the held-out true plans
    for key in ("effects", "effects_theory"):
        assert result[key]["counts"] == {"exact": 3}, result[key]["rows"]
        assert all(row["agree"] > 0 and row["disagree"] == 0 for row in result[key]["rows"])
    assert result["effects_exact"] and result["effects"]["allowed_but_forbidden"] == 0
    assert result["pddl_package"] == "ok" and result["enhsp_accepts"] and result["export_read"]
    assert "| shuttle | 4 from plans" in planbench.table([result])


def test_the_validator_rejects_what_the_true_domain_forbids(shuttle_domain, tmp_path):
    p = shuttle(3)
    pf = tmp_path / "p.pddl"
    pf.write_text(p.pddl())
    got = planning.solve(shuttle_domain, pf, tmp_path / "p.plan", 120)
    assert got.status == "solved" and got.plan
    assert planning.validate(shuttle_domain, pf, got.plan) == (True, "")
    ok, why = planning.validate(shuttle_domain, pf, got.plan[:-1])  # stops short of the goal
    assert not ok and "Goals" in why
    ok, why = planning.validate(shuttle_domain, pf, ["(go cart1 s1 s3)"])  # no such track (and perhaps not there)
    assert not ok and "go(cart1, s1, s3)" in why
    ok, why = planning.validate(shuttle_domain, pf, ["(fly cart1 s1 s2)"])
    assert not ok and "does not read" in why


def test_failed_steps_are_logged_with_the_state_unchanged(tmp_path):
    domain = planbench.DOMAINS / "rover.pddl"
    p = problems.Problem(
        "r", "rover", [("wp1", "waypoint"), ("wp2", "waypoint"), ("rover1", "rover")],
        [("at", "rover1", "wp1"), ("path", "wp1", "wp2"), ("path", "wp2", "wp1"), ("rock", "wp2")],
        {("battery", "rover1"): 3, ("energy", "wp1", "wp2"): 2, ("energy", "wp2", "wp1"): 2},
        "(sampled rover1 wp2)",
    )
    pf = tmp_path / "r.pddl"
    pf.write_text(p.pddl())
    tries = ["(sample rover1 wp1)", "(drive rover1 wp1 wp2)"]  # no rock at wp1; the drive is applicable
    first, run = planning.simulate(domain, pf, ["(drive rover1 wp1 wp2)", "(sample rover1 wp2)"],
                                   lambda state: list(tries), lambda: 0.0, 1.0)
    # before each step the first proposal that is not applicable is logged: sample at wp1 (no rock there, and
    # later not there at all); the proposed drive is applicable in the first state, so it is never logged as failed
    assert [s for s, _ in run] == ["(sample rover1 wp1)", "(drive rover1 wp1 wp2)", "(sample rover1 wp1)", "(sample rover1 wp2)"]
    assert run[0][1] == first  # the failed sample changed nothing
    assert run[1][1][("battery", "rover1")] == 1 and run[1][1][("at", "rover1", "wp2")] is True
    assert run[2][1] == run[1][1] and run[3][1][("sampled", "rover1", "wp2")] is True
    text = planning.trajectory_text("t", first, run)
    assert text.count("(operator:") == len(run) and "(= (battery rover1) 1)" in text


def test_numbers_are_written_exactly():
    assert planning.number_text(Fraction(7)) == "7"
    assert planning.number_text(Fraction(-7, 4)) == "-1.75"
    assert planning.number_text(Fraction(1, 20)) == "0.05"
    with pytest.raises(ValueError):
        planning.number_text(Fraction(1, 3))


def test_problems_are_deterministic_and_declared_names_are_read():
    for name, generate in problems.GENERATORS.items():
        assert generate(7).pddl() == generate(7).pddl(), name
    decl = planning.declared("; c\n(define (domain Theory) (:types a - object) (:constants k1 k2 - a)"
                             " (:predicates (at ?x ?y)) (:functions (fuel ?x) (max_int)))")
    assert decl == planning.Declared("theory", True, frozenset({"k1", "k2"}), frozenset({"at", "fuel", "max_int"}))
    text = problems.counters(1).pddl(domain="theory", typed=False)
    assert "(:domain theory)" in text and " - counter" not in text


def test_replay_finds_wrong_effects_and_too_strict_preconditions(shuttle_domain, tmp_path):
    p = shuttle(3)
    pf = tmp_path / "p.pddl"
    pf.write_text(p.pddl())
    plan = planning.solve(shuttle_domain, pf, tmp_path / "p.plan", 120).plan
    assert plan
    same = planning.replay(shuttle_domain, pf, shuttle_domain, pf, plan)
    assert same == {"steps": len(plan), "allowed": len(plan), "same_effects": len(plan), "first_difference": "",
                    "refused_by": {}}
    wrong = tmp_path / "wrong.pddl"
    wrong.write_text(SHUTTLE.replace("(increase (travelled ?c) (span ?from ?to))", "(increase (travelled ?c) 1)"))
    got = planning.replay(shuttle_domain, pf, wrong, pf, plan)
    assert got["allowed"] == len(plan) and got["same_effects"] < len(plan)
    assert "travelled cart1 is" in got["first_difference"]
    strict = tmp_path / "strict.pddl"
    strict.write_text(SHUTTLE.replace("(track ?from ?to))", "(track ?from ?to) (< (travelled ?c) 0))"))
    got = planning.replay(shuttle_domain, pf, strict, pf, plan)
    assert got["allowed"] == 0 and "not applicable in the learned domain" in got["first_difference"]
    assert "(false there: (< (travelled ?c) 0))" in got["first_difference"]
    assert got["refused_by"] == {"go: (< (travelled ?c) 0)": len(plan)}


def _shuttle_states(shuttle_domain: Path, tmp_path: Path, seed: int = 3):
    p = shuttle(seed)
    pf = tmp_path / f"p{seed}.pddl"
    pf.write_text(p.pddl())
    plan = planning.solve(shuttle_domain, pf, tmp_path / f"p{seed}.plan", 120).plan
    first, run = planning.simulate(shuttle_domain, pf, plan)
    return p.objects, [first] + [state for _, state in run]


def test_the_effects_check_tells_exact_conditioned_wrong_missing_and_left_out(shuttle_domain, tmp_path):
    objects, states = _shuttle_states(shuttle_domain, tmp_path)
    truth = compare.read_domain(SHUTTLE)

    def check(text: str, failed_steps: bool = False) -> dict[str, str]:
        got = compare.effects_check(truth, compare.read_domain(text), [objects], [states], failed_steps)
        return {row["effect"]: row["status"] for row in got["rows"]}

    assert check(SHUTTLE) == {"(at ?c ?from)": "exact", "(at ?c ?to)": "exact", "(travelled ?c)": "exact"}
    # parameters are matched by position, whatever their names
    renamed = SHUTTLE.replace("?from", "?p2").replace("?to", "?p3").replace("?c ", "?p1 ").replace("?c)", "?p1)")
    assert set(check(renamed).values()) == {"exact"}
    wrong = SHUTTLE.replace("(increase (travelled ?c) (span ?from ?to))", "(increase (travelled ?c) 1)")
    assert check(wrong)["(travelled ?c)"] == "wrong"
    missing = SHUTTLE.replace(" (increase (travelled ?c) (span ?from ?to))", "")
    assert check(missing)["(travelled ?c)"] == "missing"
    assert set(check(SHUTTLE.replace("(:action go", "(:action walk")).values()) == {"left out"}
    # a when-effect whose condition holds wherever the action is applicable is exactly conditioned ...
    cond = SHUTTLE.replace("(increase (travelled ?c) (span ?from ?to))",
                           "(when (>= (span ?from ?to) 1) (increase (travelled ?c) (span ?from ?to)))")
    assert check(cond)["(travelled ?c)"] == "conditioned"
    # ... one that does not, is wrong
    cond = cond.replace("(>= (span ?from ?to) 1)", "(> (span ?from ?to) 5)")  # spans are 1 .. 5
    assert check(cond)["(travelled ?c)"] == "wrong"


def test_the_effects_check_counts_what_the_learned_domain_allows_and_the_true_one_forbids(shuttle_domain, tmp_path):
    objects, states = _shuttle_states(shuttle_domain, tmp_path)
    truth = compare.read_domain(SHUTTLE)
    loose_text = SHUTTLE.replace(":precondition (and (at ?c ?from) (track ?from ?to))", ":precondition (at ?c ?from)")
    loose = compare.read_domain(loose_text)
    got = compare.effects_check(truth, loose, [objects], [states], False)
    assert got["allowed_but_forbidden"] > 0  # a go along no track
    assert {r["status"] for r in got["rows"]} == {"exact"}  # where the true go applies, its effects are right
    # where failed steps are logged (nothing changed), the learned effects must change nothing there: an effect
    # that reads an undefined fluent (the span of no track) makes the step change nothing, so these agree ...
    got = compare.effects_check(truth, loose, [objects], [states], True)
    assert got["allowed_but_forbidden"] == 0 and {r["status"] for r in got["rows"]} == {"exact"}
    # ... and without it, the cart moves along no track
    moves = compare.read_domain(loose_text.replace(" (increase (travelled ?c) (span ?from ?to))", ""))
    got = compare.effects_check(truth, moves, [objects], [states], True)
    assert {r["effect"]: r["status"] for r in got["rows"]} == {
        "(at ?c ?from)": "wrong", "(at ?c ?to)": "wrong", "(travelled ?c)": "missing"}


def test_refused_by_names_the_false_conjuncts(shuttle_domain):
    strict = compare.read_domain(SHUTTLE.replace("(track ?from ?to))", "(track ?from ?to) (< (travelled ?c) 0))"))
    state = {("at", "cart1", "s1"): True, ("track", "s1", "s2"): True, ("travelled", "cart1"): Fraction(0),
             ("span", "s1", "s2"): Fraction(2)}
    assert compare.refused_by(strict.actions["go"], ["cart1", "s1", "s2"], state, strict.functions) == [
        "(< (travelled ?c) 0)"]
    assert compare.refused_by(strict.actions["go"], ["cart1", "s2", "s1"], state, strict.functions) == [
        "(at ?c ?from)", "(track ?from ?to)", "(< (travelled ?c) 0)"]
    state.pop(("travelled", "cart1"))
    assert compare.refused_by(strict.actions["go"], ["cart1", "s1", "s2"], state, strict.functions) == [
        "(< (travelled ?c) 0) (undefined: travelled cart1)"]


def test_the_sizes_table_gives_solved_counts_per_training_size():
    def r(domain, plans, solved, true, valid=True):
        return {"domain": domain, "training_plans": plans, "solved_learned_of_true": solved, "solved_true": true,
                "all_found_valid": valid}

    runs = {40: [r("fleet", 40, 9, 10), r("counters", 40, 8, 10)], 12: [r("fleet", 12, 0, 10), r("counters", 12, 6, 10, False)]}
    assert planbench.sizes_table(runs).splitlines() == [
        "| domain | 12 training problems | 40 training problems |",
        "| --- | --- | --- |",
        "| fleet | 0 of 10 (12 plans) | 9 of 10 (40 plans) |",
        "| counters | 6 of 10 (12 plans, invalid plans) | 8 of 10 (40 plans) |",
    ]
