"""bk/std.pl's offset_feature: Y = X + V + C, V a numeric feature of the action's own objects."""

from __future__ import annotations

from click.testing import CliRunner

from evolt_cli.cli import main
from evolt_cli.pddl.exporter import export_theory
from evolt_cli.theory import read_theory

BK = "type(truck, obj).\nkey(rate, 1).\nkey(load, 1).\n"


def _logs(tmp_path):
    states, actions, t = [], [], 1
    rate = 3
    for load in (2, 0, 5, 1):  # the rate grows by the load plus 1, a load of 0 included
        states.append(f"state_spec({t}, [[rate, t1:truck, {rate}:num], [load, t1:truck, {load}:num], [load, t2:truck, 7:num]]).")
        actions.append(f"action(drive, {t + 1}, [t1:truck]).")
        rate += load + 1
        states.append(f"state_spec({t + 2}, [[rate, t1:truck, {rate}:num], [load, t1:truck, {load}:num], [load, t2:truck, 7:num]]).")
        t += 4
    for name, text in (("s.pl", states), ("a.pl", actions)):
        (tmp_path / name).write_text("\n".join(text) + "\n")
    (tmp_path / "bk.pl").write_text(BK)
    return [str(tmp_path / "s.pl"), str(tmp_path / "a.pl"), "--bk", str(tmp_path / "bk.pl")]


def test_the_rate_grows_by_the_load_plus_one(tmp_path):
    result = CliRunner().invoke(main, ["learn", *_logs(tmp_path), "-q"])
    assert result.exit_code == 0, result.output
    assert "where(offset_feature(X:num, Y:num), ['C' = 1, 'F' = load(param(1))])" in result.stdout
    assert "load(t2)" not in result.stdout.split("relation_is")[1].split("action_observed")[0]  # not a parameter's
    (drive,) = read_theory(result.stdout).actions
    text = export_theory(read_theory(result.stdout)).text
    assert "(increase (rate ?p1) (+ (load ?p1) 1))" in text, text
    assert drive.params == ("truck",)
