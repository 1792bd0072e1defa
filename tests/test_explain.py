"""`evolt explain`: the story of one action's theory."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from evolt_cli.cli import main
from evolt_cli.tasks.explain import explain_action


BLOCKED = ["data/blocked/states.pl", "data/blocked/actions.pl"]


pytestmark = pytest.mark.usefixtures("at_root")  # conftest.py: run from the repository root


def test_intersection_eliminates_travel_x_at_the_blocked_move():
    story = explain_action("move_forward", BLOCKED, ["bk/robot.pl"])
    assert (story.seen, story.used, story.skipped) == (7, 7, 0)
    travel = "r_pos: where(travel_x([X1, Y]:pos, P1:dist, [X2, Y]:pos), ['C' = 2])"
    where = [(occ.time, occ.where, e.reason) for occ in story.occurrences for e in occ.eliminated if e.candidate == travel]
    # the third move (t = 6, line 5 of actions.pl) is blocked by the wall
    assert where == [("6", "data/blocked/actions.pl:5:1", "feature unchanged")]
    assert travel in story.occurrences[0].proved
    assert story.surviving == ()


def test_constant_mismatch_is_named():
    story = explain_action("move_forward", BLOCKED, ["bk/robot.pl"])
    second = story.occurrences[1]
    reasons = {e.candidate: e.reason for e in second.eliminated}
    assert reasons["r_battery: where(offset(X:num, Y:num), ['C' = -2])"] == "constant mismatch"


def test_limit_and_json():
    result = CliRunner().invoke(
        main,
        ["explain", "move_forward", *BLOCKED, "--bk", "bk/robot.pl", "--limit", "2", "--format", "json"],
        catch_exceptions=False,
    )
    assert result.exit_code == 0
    data = json.loads(result.stdout)
    assert data["shown"] == 2 and len(data["occurrences"]) == 2 and data["seen"] == 7


def test_text_report_and_unknown_action():
    ok = CliRunner().invoke(main, ["explain", "turn_left", *BLOCKED, "--bk", "bk/robot.pl"], catch_exceptions=False)
    assert ok.exit_code == 0 and "survives" in ok.stdout and "rotated_by" in ok.stdout
    bad = CliRunner().invoke(main, ["explain", "fly", *BLOCKED, "--bk", "bk/robot.pl"], catch_exceptions=False)
    assert bad.exit_code == 2
    assert "no action 'fly'" in bad.stderr and "move_forward" in bad.stderr
