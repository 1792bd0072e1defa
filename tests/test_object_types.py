"""Object types under obj: an action's parameter type is the most specific common supertype seen there."""

from __future__ import annotations

from click.testing import CliRunner

from evolt_cli.cli import main
from evolt_cli.theory import read_theory

BK = "type(vehicle, obj).\ntype(truck, vehicle).\ntype(plane, vehicle).\ntype(city, obj).\nkey(at, 1).\n"
STATES = """state_spec(1, [[at, t1:truck, c1:city], [at, p1:plane, c1:city]]).
state_spec(3, [[at, t1:truck, c2:city], [at, p1:plane, c1:city]]).
state_spec(5, [[at, t1:truck, c2:city], [at, p1:plane, c2:city]]).
"""
ACTIONS = "action(move, 2, [t1:truck, c2:city]).\naction(move, 4, [p1:plane, c2:city]).\n"


def run(*args: str):
    return CliRunner().invoke(main, list(args))


def _files(tmp_path, actions=ACTIONS):
    for name, text in (("bk.pl", BK), ("s.pl", STATES), ("a.pl", actions)):
        (tmp_path / name).write_text(text)
    return str(tmp_path / "s.pl"), str(tmp_path / "a.pl"), str(tmp_path / "bk.pl")


def test_parameter_type_is_the_common_supertype(tmp_path):
    s, a, bk = _files(tmp_path)
    outputs = []
    for jobs in ("1", "2"):
        result = run("learn", s, a, "--bk", bk, "-q", "--jobs", jobs)
        assert result.exit_code == 0, result.output
        outputs.append(result.stdout)
    (move,) = read_theory(outputs[0]).actions
    assert move.params == ("vehicle", "city")
    assert "at(param(1))" in outputs[0]  # lifted over both vehicles
    assert outputs[0] == outputs[1]


def test_types_without_a_common_supertype_are_an_error_naming_both_places(tmp_path):
    s, a, bk = _files(tmp_path, "action(move, 2, [t1:truck, c2:city]).\naction(move, 4, [3:num, c2:city]).\n")
    result = run("learn", s, a, "--bk", bk, "-q")
    assert result.exit_code == 2
    assert f"{a}:2:1: error: move takes parameters (num, city) here but (truck, city) elsewhere" in result.stderr
    assert f"{a}:1:1: note: first seen here" in result.stderr
    assert "common supertype" in result.stderr
