"""``evolt diff``: every kind of difference, equality despite layout, tolerance, JSON golden files."""

from __future__ import annotations

import io
import json
import os
from pathlib import Path

import pytest
from rich.console import Console

from evolt_cli.tasks.diff import (
    ActionDiff,
    Change,
    ConstantChange,
    FeatureDiff,
    SetDiff,
    SupportChange,
    diff_files,
    diff_theories,
)
from evolt_cli.reports.diff import diff_to_json, report_lines, to_text
from evolt_cli.cli.render import render_diff as render, render_text
from evolt_cli.errors import DataError, EvoltError, ParseError
from evolt_cli.theory import read_theory, to_prolog
from evolt_cli.sld.tolerance import Tolerance

GOLDEN = Path(__file__).parent / "golden"
UPDATE = os.environ.get("EVOLT_UPDATE_GOLDEN") == "1"

OLD = """\
% EVOLT theory. Do not edit: regenerate with `evolt learn`.
% inputs: data/robot/states.pl data/robot/actions.pl; bk: bk/std.pl bk/robot.pl
% refine: changed; atol: 1e-09; rtol: 1e-09; min-support: 1.0
action_theory(drop, [], relation_is([])).
action_observed(drop, 2, 2).
action_preserves(drop, [r_pos]).
action_changes(drop, []).

action_theory(move_forward, [P1:dist], relation_is([
    [r_orient, [rotated_by(A:angle, P1:angle, B:angle)]],
    [r_pos, [moved_along_x([X1, Y]:pos, [X2, Y]:pos), where(travel_x([X1, Y]:pos, P1:dist, [X2, Y]:pos), ['C' = 2])]]
])).
action_observed(move_forward, 12, 12).
action_preserves(move_forward, [obj_grab/1, obj_num]).
action_changes(move_forward, [r_orient, r_pos]).
action_adds(move_forward, [obj_pos(ball)]).
effect_support(move_forward, r_orient, 3, 12).
effect_support(move_forward, r_pos, 12, 12).

action_theory(turn_left, [P1:angle], relation_is([
    [r_orient, [rotated_by(A:angle, P1:angle, B:angle)]]
])).
action_observed(turn_left, 4, 4).
action_preserves(turn_left, [r_pos]).
action_changes(turn_left, [r_orient]).
"""

# The same meaning: other comments, layout and order everywhere.
OLD_REORDERED = """\
/* hand-shuffled copy */
action_changes(turn_left, [r_orient]).
action_theory(turn_left, [P1:angle],
              relation_is([[r_orient, [rotated_by(A:angle, P1:angle, B:angle)]]])).
action_preserves(turn_left, [r_pos]).   % the position stays
action_observed(turn_left, 4, 4).
effect_support(move_forward, r_pos, 12, 12).
effect_support(move_forward, r_orient, 3, 12).
action_theory(move_forward, [P1:dist], relation_is([
    [r_pos, [where(travel_x([X1, Y]:pos, P1:dist, [X2, Y]:pos), ['C' = 2.0000000000001]),
             moved_along_x([X1, Y]:pos, [X2, Y]:pos)]],
    [r_orient, [rotated_by(A:angle, P1:angle, B:angle)]]])).
action_adds(move_forward, [obj_pos(ball)]).
action_changes(move_forward, [r_pos, r_orient]).
action_preserves(move_forward, [obj_num, obj_grab/1]).
action_observed(move_forward, 12, 12).
action_changes(drop, []).  action_preserves(drop, [r_pos]).
action_theory(drop, [], relation_is([])).  action_observed(drop, 2, 2).
"""

# Every kind of difference at once.
NEW = """\
action_theory(grab, [P1:obj], relation_is([
    [obj_grab/1, [obj_set_to(_:obj, P1:obj, P1:obj)]]
])).
action_observed(grab, 5, 5).
action_preserves(grab, [r_pos]).
action_changes(grab, [obj_grab/1]).

action_theory(move_forward, [P1:dist], relation_is([
    [obj_num, [incremented(X:num, Y:num)]],
    [r_pos, [moved_along_y([X, Y1]:pos, [X, Y2]:pos), where(travel_x([X1, Y]:pos, P1:dist, [X2, Y]:pos), ['C' = 2.5])]]
])).
action_observed(move_forward, 11, 13).
action_preserves(move_forward, [obj_grab/1, r_orient]).
action_changes(move_forward, [obj_num, r_pos]).
action_deletes(move_forward, [obj_pos(cup)]).
effect_support(move_forward, obj_num, 11, 11).
effect_support(move_forward, r_pos, 10, 11).

action_theory(turn_left, [P1:num], relation_is([])).
action_observed(turn_left, 4, 4).
action_preserves(turn_left, [r_pos]).
action_changes(turn_left, [r_orient]).
"""


def read(text: str):
    return read_theory(text, "t.pl")


def diff(old: str, new: str, tol: Tolerance = Tolerance()):
    return diff_theories(read(old), read(new), tol, "theory.pl", "new.pl")


def check_golden(name: str, text: str) -> None:
    path = GOLDEN / f"diff_{name}.json"
    if UPDATE:
        path.parent.mkdir(exist_ok=True)
        path.write_text(text)
    assert text == path.read_text(), f"{path} is out of date (EVOLT_UPDATE_GOLDEN=1 rewrites it)"


# -- equality ----------------------------------------------------------------


def test_a_theory_equals_itself():
    d = diff(OLD, OLD)
    assert d.equal and d.actions == () and d.actions_added == d.actions_removed == ()


def test_equal_despite_reordering_comments_layout_and_float_noise():
    d = diff(OLD, OLD_REORDERED)
    assert d.equal, to_text(d)
    assert "mean the same" in to_text(d)


def test_rewriting_a_theory_changes_nothing():
    assert diff(OLD, to_prolog(read(OLD_REORDERED))).equal


def test_header_settings_are_not_compared():
    other_header = OLD.replace("refine: changed", "refine: intersect").replace("inputs: data", "inputs: elsewhere")
    assert diff(OLD, other_header).equal


# -- every kind of difference ----------------------------------------------------


@pytest.fixture(scope="module")
def full():
    return diff(OLD, NEW)


def test_actions_added_and_removed(full):
    assert full.actions_added == ("grab",)
    assert full.actions_removed == ("drop",)
    assert not full.equal


def test_only_differing_actions_are_listed(full):
    assert [a.name for a in full.actions] == ["move_forward", "turn_left"]


def action(full, name) -> ActionDiff:
    return next(a for a in full.actions if a.name == name)


def test_candidates_added_removed_and_constants_changed(full):
    move = action(full, "move_forward")
    obj_num, r_orient, r_pos = move.relations
    assert obj_num == FeatureDiff("obj_num", added=("incremented(X:num, Y:num)",))
    assert r_orient == FeatureDiff("r_orient", removed=("rotated_by(A:angle, P1:angle, B:angle)",))
    assert r_pos.added == ("moved_along_y([X, Y1]:pos, [X, Y2]:pos)",)
    assert r_pos.removed == ("moved_along_x([X1, Y]:pos, [X2, Y]:pos)",)
    (changed,) = r_pos.changed
    assert changed.head == "travel_x([X1, Y]:pos, P1:dist, [X2, Y]:pos)"
    assert changed.constants == (ConstantChange("C", 2, 2.5),)
    assert changed.old.endswith("['C' = 2])") and changed.new.endswith("['C' = 2.5])")


def test_counts_and_feature_lists(full):
    move = action(full, "move_forward")
    assert move.used == Change(12, 11) and move.seen == Change(12, 13)
    assert move.params is None
    assert move.preserves == SetDiff(added=("r_orient",), removed=("obj_num",))
    assert move.changes == SetDiff(added=("obj_num",), removed=("r_orient",))
    assert move.adds == SetDiff(removed=("obj_pos(ball)",))
    assert move.deletes == SetDiff(added=("obj_pos(cup)",))


def test_support_changed_appeared_and_vanished(full):
    assert action(full, "move_forward").support == (
        SupportChange("obj_num", None, (11, 11)),
        SupportChange("r_orient", (3, 12), None),
        SupportChange("r_pos", (12, 12), (10, 11)),
    )


def test_params_changed(full):
    turn = action(full, "turn_left")
    assert turn.params == Change(("angle",), ("num",))
    assert turn.relations == (FeatureDiff("r_orient", removed=("rotated_by(A:angle, P1:angle, B:angle)",)),)
    assert turn.used is None and turn.preserves.equal


# -- constants and tolerance ---------------------------------------------------------


def one_constant(value: str) -> str:
    return f"""
    action_theory(a, [P1:num], relation_is([[x, [where(scaled_add(X:num, P1:num, Z:num), ['C' = {value}])]]])).
    action_observed(a, 1, 1).
    """


@pytest.mark.parametrize(
    "old, new, tol, equal",
    [
        ("2", "2.0", Tolerance(), True),
        ("2", "2.0000000005", Tolerance(), True),
        ("2", "2.00001", Tolerance(), False),
        ("2", "2.00001", Tolerance(atol=1e-4), True),
        ("0.5", "0.55", Tolerance(0.0, 0.2), True),
        ("0.5", "0.55", Tolerance(0.0, 0.01), False),
        ("-1", "1", Tolerance(), False),
    ],
)
def test_constants_within_tolerance_are_equal_beyond_are_changed(old, new, tol, equal):
    d = diff(one_constant(old), one_constant(new), tol)
    assert d.equal is equal
    if not equal:
        (feature,) = d.actions[0].relations
        assert feature.added == feature.removed == ()
        assert feature.changed[0].constants[0].name == "C"


def test_constant_names_are_part_of_a_candidates_identity():
    renamed = one_constant("2").replace("'C'", "'K'")
    (feature,) = diff(one_constant("2"), renamed).actions[0].relations
    assert feature.changed == ()
    assert len(feature.added) == len(feature.removed) == 1


def test_only_the_constants_beyond_tolerance_are_listed():
    def two(cx: str, cy: str) -> str:
        return f"""
        action_theory(a, [], relation_is([[p, [where(shifted([X1, Y1]:pos, [X2, Y2]:pos), ['CX' = {cx}, 'CY' = {cy}])]]])).
        action_observed(a, 1, 1).
        """

    (feature,) = diff(two("1", "2"), two("1.0000000001", "3")).actions[0].relations
    assert feature.changed[0].constants == (ConstantChange("CY", 2, 3),)


def test_several_solutions_of_one_relation_are_matched_by_value():
    def rotated(*values: str) -> str:
        cands = ", ".join(f"where(rotated(A:angle, B:angle), ['C' = {v}])" for v in values)
        return f"action_theory(a, [], relation_is([[r, [{cands}]]])).\naction_observed(a, 1, 1).\n"

    assert diff(rotated("90", "-270"), rotated("-270", "90.0000000001")).equal
    (feature,) = diff(rotated("90", "-270"), rotated("90", "-180")).actions[0].relations
    assert [c.constants for c in feature.changed] == [(ConstantChange("C", -270, -180),)]
    (feature,) = diff(rotated("90", "-270"), rotated("90")).actions[0].relations
    assert feature.removed == ("where(rotated(A:angle, B:angle), ['C' = -270])",) and feature.changed == ()


# -- the text report ------------------------------------------------------------------


def test_text_report(full):
    assert to_text(full) == """\
--- theory.pl
+++ new.pl
note: learned with other options: refine changed -> intersect
action move_forward
  obj_num:
    + incremented(X:num, Y:num)
  r_orient:
    - rotated_by(A:angle, P1:angle, B:angle)
  r_pos:
    + moved_along_y([X, Y1]:pos, [X, Y2]:pos)
    - moved_along_x([X1, Y]:pos, [X2, Y]:pos)
    ~ travel_x([X1, Y]:pos, P1:dist, [X2, Y]:pos): C 2 -> 2.5
  observed: used 12 -> 11, seen 12 -> 13
  preserves: + r_orient - obj_num
  changes: + obj_num - r_orient
  adds: - obj_pos(ball)
  deletes: + obj_pos(cup)
  effect_support obj_num: none -> 11/11 (changed/used)
  effect_support r_orient: 3/12 -> none (changed/used)
  effect_support r_pos: 12/12 -> 10/11 (changed/used)
action turn_left
  params: [P1:angle] -> [P1:num]
  r_orient:
    - rotated_by(A:angle, P1:angle, B:angle)
+ action grab
- action drop
4 actions differ (1 added, 1 removed, 2 changed).
"""


def test_report_lines_carry_styles(full):
    styles = {style for line in report_lines(full) for _, style in line}
    assert {"green", "red", "yellow", "bold"} <= styles


def test_render_on_a_terminal_is_coloured_and_keeps_brackets(full):
    out = io.StringIO()
    render(full, Console(file=out, force_terminal=True, color_system="standard", width=200))
    text = out.getvalue()
    assert "\x1b[32m" in text and "\x1b[31m" in text and "\x1b[33m" in text
    assert "[P1:angle] -> [P1:num]" in text


def test_render_off_a_terminal_is_the_plain_report(full):
    out = io.StringIO()
    render(full, Console(file=out, force_terminal=False, width=80))
    assert out.getvalue() == to_text(full)
    assert "\x1b" not in out.getvalue()


# -- JSON ------------------------------------------------------------------------------


def test_json_golden_full(full):
    check_golden("full", diff_to_json(full))


def test_json_golden_equal():
    check_golden("equal", diff_to_json(diff(OLD, OLD_REORDERED)))


def test_json_golden_constants():
    check_golden("constants", diff_to_json(diff(one_constant("2"), one_constant("2.00001"), Tolerance(1e-6, 0.0))))


def test_json_schema(full):
    doc = json.loads(diff_to_json(full))
    assert set(doc) == {
        "format", "version", "old", "new", "atol", "rtol", "equal", "actions_added", "actions_removed", "actions",
        "ignore_counts", "settings",
    }
    assert doc["settings"] == [{"name": "refine", "old": "changed", "new": "intersect"}]
    assert (doc["format"], doc["version"], doc["equal"]) == ("evolt-diff", 1, False)
    for act in doc["actions"]:
        assert set(act) == {
            "name", "params", "used", "seen", "relations", "preserves", "changes", "adds", "deletes", "support",
            "requires", "when",
        }
        for rel in act["relations"]:
            assert set(rel) == {"feature", "added", "removed", "changed"}


def test_json_is_stable():
    rewritten_old = to_prolog(read(OLD_REORDERED))
    rewritten_new = to_prolog(read(NEW))
    def meaning(text: str) -> dict:  # the settings note compares headers, which the rewrite changes
        doc = json.loads(text)
        del doc["settings"]
        return doc

    assert meaning(diff_to_json(diff(OLD, NEW))) == meaning(diff_to_json(diff(rewritten_old, rewritten_new)))


def test_values_are_reported_as_written():
    (feature,) = diff(one_constant("2.0000000000001"), one_constant("3")).actions[0].relations
    assert feature.changed[0].constants == (ConstantChange("C", 2.0000000000001, 3),)


# -- files -----------------------------------------------------------------------------


def test_diff_files(tmp_path):
    old, new = tmp_path / "theory.pl", tmp_path / "new.pl"
    old.write_text(OLD)
    new.write_text(NEW)
    d = diff_files(old, new)
    assert (d.old, d.new) == (str(old), str(new))
    assert not d.equal
    assert diff_files(str(old), str(old)).equal


def test_diff_files_errors_propagate(tmp_path):
    good, bad = tmp_path / "good.pl", tmp_path / "bad.pl"
    good.write_text(OLD)
    bad.write_text("action_theory(a, [], relation_is([])).\nfoo(bar).\n")
    with pytest.raises(ParseError):
        diff_files(tmp_path / "missing.pl", good)
    with pytest.raises(DataError) as info:
        diff_files(good, bad)
    assert (info.value.pos.file, info.value.pos.line) == (str(bad), 2)
    bad.write_text("action_theory(a, [\n")
    with pytest.raises(EvoltError):
        diff_files(good, bad)


# -- the example in docs/ci.md ------------------------------------------------

DOC_OLD = """\
action_theory(move_forward, [P1:dist], relation_is([
    [r_pos, [where(travel_x([X1, Y]:pos, P1:dist, [X2, Y]:pos), ['C' = 2])]]
])).
action_observed(move_forward, 12, 12).
action_preserves(move_forward, [obj_grab/1, obj_grab/2, obj_num, obj_pos(obst), r_orient]).
action_changes(move_forward, [r_pos]).
action_theory(turn_left, [P1:angle], relation_is([
    [r_orient, [rotated_by(A:angle, P1:angle, B:angle)]]
])).
action_observed(turn_left, 6, 6).
action_preserves(turn_left, [obj_grab/1, obj_grab/2, obj_num, obj_pos(obst), r_pos]).
action_changes(turn_left, [r_orient]).
"""

DOC_NEW = """\
action_theory(move_forward, [P1:dist], relation_is([
    [r_pos, [where(travel_x([X1, Y]:pos, P1:dist, [X2, Y]:pos), ['C' = 2.5])]]
])).
action_observed(move_forward, 14, 14).
action_preserves(move_forward, [obj_grab/1, obj_grab/2, obj_num, obj_pos(obst), r_orient]).
action_changes(move_forward, [r_pos]).
action_theory(turn_left, [P1:angle], relation_is([])).
action_observed(turn_left, 7, 7).
action_preserves(turn_left, [obj_grab/1, obj_grab/2, obj_num, obj_pos(obst)]).
action_changes(turn_left, [r_orient]).
action_theory(wait, [], relation_is([])).
action_observed(wait, 3, 3).
action_preserves(wait, [obj_grab/1, obj_grab/2, obj_num, obj_pos(obst), r_orient, r_pos]).
action_changes(wait, []).
"""


def test_the_report_in_the_ci_docs_is_what_the_code_prints():
    doc = (Path(__file__).parent.parent / "docs" / "ci.md").read_text()
    report = to_text(diff(DOC_OLD, DOC_NEW))
    assert f"$ evolt diff theory.pl new.pl\n{report}$ echo $?\n1\n" in doc


def test_render_text_gives_rich_text_lines(full):

    lines = render_text(full)
    assert "".join(t.plain + "\n" for t in lines) == to_text(full)
