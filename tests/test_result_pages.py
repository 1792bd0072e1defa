"""A test's and an explanation's results render the page `evolt report` writes for the same inputs."""

from __future__ import annotations

import pytest

import evolt_cli as evolt

pytest.importorskip("matplotlib", reason="the report's plots need matplotlib: pip install 'evolt[report]'")

ROBOT = ["data/robot/states.pl", "data/robot/actions.pl"]
BK = ["bk/robot.pl"]


def test_a_test_report_renders_the_report_page_of_its_inputs():
    tested = evolt.test("data/robot/expected.pl", ROBOT, BK)
    page = evolt.report("data/robot/expected.pl", ROBOT, BK).to_html()
    assert tested.to_html() == page
    assert "<html" in page and "move_forward" in page
    only = tested.to_html(actions=["move_forward"])
    assert only == evolt.report("data/robot/expected.pl", ROBOT, BK, actions=["move_forward"]).to_html()
    assert only != page


def test_an_explanation_renders_the_page_of_its_action_in_the_learned_theory():
    story = evolt.explain("move_forward", ROBOT, BK)
    learned = evolt.learn(ROBOT, bk=BK)
    assert story.to_html() == evolt.report(learned, ROBOT, BK, actions=["move_forward"]).to_html()


def test_a_result_built_by_hand_says_how_to_get_the_page():
    tested = evolt.test("data/robot/expected.pl", ROBOT, BK)
    by_hand = type(tested)(tested.report)
    with pytest.raises(evolt.UsageError, match=r"not made by evolt_cli\.test\(\)") as caught:
        by_hand.to_html()
    assert "evolt_cli.report(theory, logs, bk)" in caught.value.hint
    assert by_hand == tested  # the page maker takes no part in equality
