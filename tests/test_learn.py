"""`evolt learn` end to end: the paper's results, options, and the output guarantees."""

from __future__ import annotations

import os

import json
import subprocess
import sys

import pytest
from click.testing import CliRunner

from evolt_cli.cli import main
from evolt_cli.theory import candidate_text, feature_text, read_theory

from golden import ROOT

ROBOT = ["data/robot/states.pl", "data/robot/actions.pl", "--bk", "bk/robot.pl"]


pytestmark = pytest.mark.usefixtures("at_root")  # conftest.py: run from the repository root


def run(*args: str):
    return CliRunner().invoke(main, list(args), catch_exceptions=False)


def theory_of(*args: str):
    result = run("learn", *args, "-q")
    assert result.exit_code == 0, result.output
    return {a.name: a for a in read_theory(result.stdout).actions}


def candidates(action, feature: str) -> set[str]:
    for f, cands in action.relations:
        if feature_text(f) == feature:
            return {candidate_text(c) for c in cands}
    return set()


def test_paper_move_forward_is_travel_x_with_c_2():
    acts = theory_of(*ROBOT)
    assert "where(travel_x([X1, Y]:pos, P1:dist, [X2, Y]:pos), ['C' = 2])" in candidates(acts["move_forward"], "r_pos")
    assert acts["move_forward"].used == acts["move_forward"].seen == 12


def test_turn_left_rotates_by_its_parameter_and_keeps_position():
    turn = theory_of(*ROBOT)["turn_left"]
    assert "rotated_by(A:angle, P1:angle, B:angle)" in candidates(turn, "r_orient")
    assert "r_pos" in {feature_text(f) for f in turn.preserves}


def test_grab_and_drop_explain_the_gripper_and_move_objects_off_the_floor():
    acts = theory_of(*ROBOT)
    assert "acquired(none:obj, O:obj)" in candidates(acts["grab"], "obj_grab/1")
    assert "obj_set_to(_:obj, P1:obj, O:obj)" in candidates(acts["grab"], "obj_grab/1")
    assert "released(O:obj, none:obj)" in candidates(acts["drop"], "obj_grab/1")
    assert [feature_text(f) for f in acts["grab"].deletes] == ["obj_pos(param(1))"]  # lifted (docs/logs.md#features-named-by-an-actions-parameters-lifted-ids)
    assert [feature_text(f) for f in acts["drop"].adds] == ["obj_pos(param(1))"]
    plain = theory_of(*ROBOT, "--no-lift")
    assert [feature_text(f) for f in plain["grab"].deletes] == ["obj_pos(ball)"]
    assert [feature_text(f) for f in plain["drop"].adds] == ["obj_pos(ball)"]


def test_parameterless_actions():
    acts = theory_of(*ROBOT)
    assert acts["wait"].params == () and acts["wait"].relations == () and acts["wait"].changes == ()
    assert "where(offset(X:num, Y:num), ['C' = 20])" in candidates(acts["recharge"], "r_battery")


def test_blocked_robot_intersect_loses_position_changed_keeps_it():
    blocked = ["data/blocked/states.pl", "data/blocked/actions.pl", "--bk", "bk/robot.pl"]
    assert candidates(theory_of(*blocked)["move_forward"], "r_pos") == set()
    changed = theory_of(*blocked, "--refine", "changed")["move_forward"]
    assert "where(travel_x([X1, Y]:pos, P1:dist, [X2, Y]:pos), ['C' = 2])" in candidates(changed, "r_pos")
    support = {feature_text(f): (n, used) for f, n, used in changed.support}
    assert support["r_pos"] == (5, 7)


def test_min_support_admits_noisy_candidates(tmp_path):
    # one blocked move in five: travel_x explains 4/5 of the r_pos changes only
    # if a bad observation is added; here a position jump by 7 that no C fits
    states = (ROOT / "data/blocked/states.pl").read_text()
    bad = states.replace("[r_pos, [4, 5]:pos]", "[r_pos, [4.5, 5]:pos]", 1)
    assert bad != states
    (tmp_path / "states.pl").write_text(bad)
    args = [str(tmp_path / "states.pl"), "data/blocked/actions.pl", "--bk", "bk/robot.pl", "--refine", "changed"]
    strict = theory_of(*args)["move_forward"]
    loose = theory_of(*args, "--min-support", "0.6")["move_forward"]
    travel = "where(travel_x([X1, Y]:pos, P1:dist, [X2, Y]:pos), ['C' = 2])"
    assert travel not in candidates(strict, "r_pos")
    assert travel in candidates(loose, "r_pos")


def test_json_format_has_the_same_content():
    result = run("learn", *ROBOT, "-q", "--format", "json")
    data = json.loads(result.stdout)
    assert result.exit_code == 0
    assert "move_forward" in json.dumps(data)


def test_output_file_and_summary(tmp_path):
    out = tmp_path / "theory.pl"
    result = run("learn", *ROBOT, "-o", str(out))
    assert result.exit_code == 0
    assert result.stdout == ""
    assert "EVOLT summary" in result.stderr and "move_forward" in result.stderr
    assert out.read_text() == (ROOT / "data/robot/expected.pl").read_text()


def test_failed_run_keeps_existing_output(tmp_path):
    out = tmp_path / "theory.pl"
    out.write_text("precious\n")
    bad = tmp_path / "bad.pl"
    bad.write_text("state_spec(1, [[x, 1:num]]\n")
    result = run("learn", str(bad), "-o", str(out))
    assert result.exit_code == 2
    assert out.read_text() == "precious\n"
    assert "bad.pl:1:" in result.stderr and "error:" in result.stderr
    assert list(tmp_path.iterdir()) == [bad, out] or sorted(tmp_path.iterdir()) == sorted([bad, out])


def test_usage_errors_exit_2():
    assert run("learn", *ROBOT, "--min-support", "0.5").exit_code == 2  # needs --refine changed
    assert run("learn", *ROBOT, "--refine", "changed", "--min-support", "0").exit_code == 2
    assert run("learn", *ROBOT, "--max-steps", "0").exit_code == 2


def test_no_traceback_without_debug(tmp_path):
    bad = tmp_path / "bad.pl"
    bad.write_text("action(go, 1, [3:nosuchtype]).\n")
    proc = subprocess.run([sys.executable, "-m", "evolt_cli", "learn", str(bad)], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert "unknown type 'nosuchtype'" in proc.stderr
    debug = subprocess.run(
        [sys.executable, "-m", "evolt_cli", "learn", str(bad), "--debug"], capture_output=True, text=True
    )
    assert "Traceback" in debug.stderr


def test_every_command_has_help_with_an_example():
    for name, command in main.commands.items():
        result = run(name, "--help")
        assert result.exit_code == 0, name
        assert "Example:" in result.output, name
    assert "Example:" in run("--help").output


def test_progress_reports_stages_and_counts():
    from evolt_cli.tasks.learn import learn

    class Recorder:
        def __init__(self):
            self.events = []

        def stage(self, description, total):
            self.events.append((description, total))

        def advance(self, n):
            self.events.append(("advance", n))

    rec = Recorder()
    learn(ROBOT[:2], ["bk/robot.pl"], progress=rec)
    size = sum(os.path.getsize(f) for f in ROBOT[:2])
    assert rec.events[0] == ("reading logs", size)  # bytes: a percentage from the start (issue 26)
    stages = [e for e in rec.events if e[0] != "advance"]
    assert stages[1] == ("learning", 28)  # every action of the robot log
    assert sum(n for what, n in rec.events[1 : rec.events.index(stages[1])]) == size


def test_a_looping_bk_relation_never_hangs_a_run(tmp_path):
    bk = tmp_path / "loop.pl"
    bk.write_text("spin(X:num, Y:num) :- spin(X, Y).\n")
    result = run("learn", "data/robot/states.pl", "data/robot/actions.pl", "--bk", "bk/robot.pl", "--bk", str(bk), "--max-steps", "2000")
    assert result.exit_code == 0
    assert "spin" in result.stderr and "warning" in result.stderr
    acts = {a.name: a for a in read_theory(result.stdout).actions}
    assert "where(travel_x([X1, Y]:pos, P1:dist, [X2, Y]:pos), ['C' = 2])" in candidates(acts["move_forward"], "r_pos")
    assert not any("spin" in c for f, cs in acts["move_forward"].relations for c in map(candidate_text, cs))


# -- warnings about what the theory is silent on (issue 14) -----------------------------


def _learn_text(tmp_path, log: str, *extra: str):
    from evolt_cli.tasks.learn import LearnOptions, learn

    path = tmp_path / "log.pl"
    path.write_text(log)
    bk = tmp_path / "bk.pl"
    bk.write_text("type(num).\nincremented(X:num, Y:num) :- Y =:= X + 1.\n")
    return learn([str(path)], [str(bk)], use_std=False, options=LearnOptions(*extra))


def test_an_action_never_used_is_warned_with_its_skip_reasons(tmp_path):
    log = (
        "state_spec(1, [[x, 0:num]]). action(go, 2, []). state_spec(3, [[x, 1:num]]).\n"
        "action(stop, 4, []). action(stop, 4, []). action(stop, 5, []).\n"
        "episode(b).\naction(stop, 1, []).\n"
    )
    result = _learn_text(tmp_path, log)
    (stop,) = [s for s in result.summary if s.name == "stop"]
    assert (stop.seen, stop.used, stop.skipped) == (4, 0, 4)
    assert stop.skip_reasons == (("no pre-state", 1), ("no post-state", 3))
    (warning,) = [w for w in result.warnings if "stop" in w.message]
    assert warning.kind == "warning" and "(no pre-state 1, no post-state 3)" in warning.message
    assert warning.line == 4  # its first occurrence in (episode, time) order: episode b before default
    (go,) = [s for s in result.summary if s.name == "go"]
    assert go.skip_reasons == ()


def test_shared_states_are_a_skip_reason(tmp_path):
    log = ("state_spec(1, [[x, 0:num]]). action(go, 2, []). action(go, 2, []). state_spec(3, [[x, 1:num]]).\n"
           "action(stop, 4, []). state_spec(5, [[x, 1:num]]).\n")  # stop is used: the run learns something
    result = _learn_text(tmp_path, log)
    assert [s.name for s in result.summary] == ["go", "stop"]
    assert result.summary[0].skip_reasons == (("shares its states", 2),)
    assert any("shares its states 2" in w.message for w in result.warnings)


def test_an_empty_log_learns_nothing_and_says_so(tmp_path):
    from evolt_cli.tasks.learn import NothingLearned

    with pytest.raises(NothingLearned, match="nothing to learn: the logs have no actions"):
        _learn_text(tmp_path, "% nothing here\n")


def test_a_sometimes_effect_under_intersect_is_warned(tmp_path):
    log = (
        "state_spec(1, [[x, 0:num], [y, 0:num]]). action(go, 2, []). state_spec(3, [[x, 1:num], [y, 1:num]]).\n"
        "action(go, 4, []). state_spec(5, [[x, 2:num], [y, 1:num]]).\n"
    )
    result = _learn_text(tmp_path, log)
    (warning,) = result.warnings
    assert "action go: y changed in 1 of 2 used occurrences" in warning.message
    assert "--refine changed" in warning.hint and "--conditions" in warning.hint
    assert _learn_text(tmp_path, log, "changed").warnings == []
