"""`evolt report`: the page's numbers are those of `evolt test` and `evolt learn`, and bad input writes nothing."""

from __future__ import annotations

import json
import os
import re
import stat
import sys

import pytest
from click.testing import CliRunner

from evolt_cli.cli import main
from evolt_cli.knowledge.bk import load_bk
from evolt_cli.knowledge.engine import Context, Engine
from evolt_cli.knowledge.types import Value
from evolt_cli.reports import plots
from evolt_cli.reports.html import render
from evolt_cli.syntax.terms import Num, mklist
from evolt_cli.tasks import report as report_task
from evolt_cli.tasks.predict import Predictor, numbers

from report_pages import examples, parse, resolve, svg_count

pytest.importorskip("matplotlib", reason="evolt report needs the report extra: pip install -e '.[report]'")

pytestmark = pytest.mark.usefixtures("at_root")

ROBOT = ["data/robot/expected.pl", "data/robot/states.pl", "data/robot/actions.pl", "--bk", "bk/robot.pl"]
HELDOUT = ["data/robot/expected.pl", "data/robot-heldout/new-states.pl", "data/robot-heldout/new-actions.pl",
           "--bk", "bk/robot.pl"]


def invoke(*args: str):
    return CliRunner().invoke(main, list(args), catch_exceptions=False)


@pytest.fixture(scope="module")
def pages(tmp_path_factory):
    """Every example's page, written by the command (id -> HTML text)."""
    folder = tmp_path_factory.mktemp("pages")
    out = {}
    old = os.getcwd()
    os.chdir(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    try:
        for page in examples():
            target = folder / f"{page.id}.html"
            result = invoke("report", *page.args(), "-o", str(target), "-q")
            assert result.exit_code == 0, result.output
            out[page.id] = target.read_text()
    finally:
        os.chdir(old)
    return out


@pytest.mark.parametrize("page", examples(), ids=lambda p: p.id)
def test_numbers_on_the_page_are_those_of_test_and_learn(page, pages):
    island, cells = parse(pages[page.id])
    tested = invoke("test", *page.args(), "--format", "json", "--limit", "200")
    assert tested.exit_code in (0, 1)
    assert island["test"] == json.loads(tested.stdout)
    learned = invoke("learn", *page.files, *(a for b in page.bk for a in ("--bk", b)), "--like", page.theory,
                     "--format", "json", "-q")
    assert learned.exit_code == 0, learned.output
    assert island["learned"] == json.loads(learned.stdout)
    if page.trained:  # the shipped theory is what learn makes of its own logs
        assert island["theory"]["actions"] == island["learned"]["actions"]
    assert len(cells) > 5
    for src, text in cells:
        assert text == str(resolve(island, src)), src
    # every action of the theory has its section, its numbers among the cells
    for action in island["theory"]["actions"]:
        assert f'data-action="{action["name"]}"' in pages[page.id]
        assert ["test", "actions", action["name"], "tested"] in [json.loads(s) for s, _ in cells]


def only_travel_x(tmp_path) -> str:
    """The robot theory without moved_along_x: on the held-out logs the 3-cell move refutes r_pos's only candidate.

    (With moved_along_x beside it, travel_x is only narrowed there and the test passes: docs/ci.md#testing-a-theory.)
    """
    text = open("data/robot/expected.pl", encoding="utf-8").read()
    assert "moved_along_x([X1, Y]:pos, [X2, Y]:pos), " in text
    theory = tmp_path / "travel_x.pl"
    theory.write_text(text.replace("moved_along_x([X1, Y]:pos, [X2, Y]:pos), ", ""))
    return str(theory)


def test_the_held_out_page_shows_the_refutations_where_they_are(pages, tmp_path):
    island, cells = parse(pages["robot-heldout"])
    assert island["test"]["tested"] == 9 and island["test"]["consistent"] == 9 and island["test"]["narrowed"] == 2
    # travel_x is narrowed by the move at new-actions.pl:5:1: listed, and circled in the r_pos plot with a link
    held_out = pages["robot-heldout"]
    assert 'id="narrowed-move_forward-0"' in held_out and 'href="#narrowed-move_forward-0"' in held_out
    text = render(report_task.build_report(only_travel_x(tmp_path), HELDOUT[1:3], ["bk/robot.pl"]))
    island, cells = parse(text)
    assert island["test"]["tested"] == 9 and island["test"]["consistent"] == 8
    # the refuted move_forward at new-actions.pl:5:1 is listed, and its plot marks link to it
    assert "data/robot-heldout/new-actions.pl:5:1" in text
    assert 'id="fail-move_forward-0"' in text
    assert 'href="#fail-move_forward-0"' in text  # a red ring in the r_pos plot links there
    assert "evolt test: FAIL" in text


def test_plots_are_inline_svg_with_no_network(pages):
    for page_id, text in pages.items():
        assert svg_count(text) >= 1, page_id
        # nothing is fetched when the page is viewed: no source, link, style import or url() off the page
        assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", text), page_id
        assert "<link" not in text and "@import" not in text and not re.search(r"url\((?!#)", text), page_id


def test_the_page_is_the_same_bytes_every_time_and_with_the_test_in_a_child_process(tmp_path):
    files = ("data/robot/states.pl", "data/robot/actions.pl")
    one = render(report_task.build_report("data/robot/expected.pl", files, ("bk/robot.pl",), parallel_above=10**12))
    two = render(report_task.build_report("data/robot/expected.pl", files, ("bk/robot.pl",), parallel_above=0))
    assert one == two
    target = tmp_path / "r.html"
    assert invoke("report", *ROBOT, "-o", str(target), "-q").exit_code == 0
    assert target.read_text() == one


def test_sampling_keeps_every_kth_and_every_refuted_occurrence(tmp_path):
    theory = only_travel_x(tmp_path)
    full = report_task.build_report(theory, HELDOUT[1:3], ["bk/robot.pl"])
    sampled = report_task.build_report(theory, HELDOUT[1:3], ["bk/robot.pl"], max_points=2)
    by_name = {p.name: p for p in full.actions}
    for page in sampled.actions:
        for effect in page.numeric:
            whole = next(e for e in by_name[page.name].numeric if e.feature == effect.feature)
            assert effect.occurrences == whole.occurrences
            kept = {p.index for p in effect.points}
            assert kept >= {p.index for p in whole.points if p.refuted is not None}
            unrefuted = [p for p in effect.points if p.refuted is None]
            assert len(unrefuted) <= -(-len(whole.points) // effect.stride)  # every k-th at most
            assert len(effect.points) <= len(whole.points)
    move = next(p for p in sampled.actions if p.name == "move_forward")
    r_pos = next(e for e in move.numeric if e.feature == "r_pos")
    assert r_pos.stride == 2
    assert any(p.refuted is not None for p in r_pos.points)
    assert "every 2nd occurrence is plotted" in render(sampled)


def test_filters_show_only_the_action_and_feature_asked_for(tmp_path):
    target = tmp_path / "r.html"
    result = invoke("report", *ROBOT, "--action", "move_forward", "--feature", "r_pos", "-o", str(target), "-q")
    assert result.exit_code == 0, result.output
    text = target.read_text()
    island, _ = parse(text)
    assert island["shown"]["actions"] == ["move_forward"] and island["shown"]["features"] == ["r_pos"]
    assert 'data-action="move_forward"' in text and 'data-action="turn_left"' not in text
    assert 'data-feature="r_pos"' in text and 'data-feature="r_battery"' not in text


@pytest.mark.parametrize("option, value, message", [
    ("--action", "fly", "the theory has no action fly"),
    ("--feature", "r_speed", "no such feature in the theory"),
])
def test_a_filter_that_matches_nothing_is_bad_usage(tmp_path, option, value, message):
    target = tmp_path / "r.html"
    result = invoke("report", *ROBOT, option, value, "-o", str(target))
    assert result.exit_code == 2
    assert message in result.stderr and not target.exists()


def test_a_theory_that_does_not_parse_is_located_and_writes_nothing(tmp_path):
    bad = tmp_path / "bad.pl"
    bad.write_text("action_theory(move_forward, [P1:dist], relation_is([\n")
    target = tmp_path / "r.html"
    target.write_text("old page")
    result = invoke("report", str(bad), *ROBOT[1:], "-o", str(target))
    assert result.exit_code == 2
    assert f"{bad}:" in result.stderr and "error" in result.stderr
    assert "Traceback" not in result.output
    assert target.read_text() == "old page"


def test_logs_of_other_actions_are_bad_input_located_at_their_first_action(tmp_path):
    target = tmp_path / "r.html"
    result = invoke("report", "data/robot/expected.pl", "data/logistics/states.pl", "data/logistics/actions.pl",
                    "--bk", "bk/robot.pl", "--bk", "data/logistics/domain.pl", "-o", str(target))
    assert result.exit_code == 2, result.output
    assert "data/logistics/actions.pl:" in result.stderr
    assert "none of the theory's actions" in result.stderr
    assert not target.exists()


def test_an_unwritable_output_is_refused_before_any_work(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    result = invoke("report", *ROBOT, "-o", str(blocker / "r.html"))
    assert result.exit_code == 2 and "is not a folder" in result.stderr
    assert blocker.read_text() == ""
    result = invoke("report", *ROBOT, "-o", str(tmp_path))
    assert result.exit_code == 2 and "is a folder" in result.stderr
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        result = invoke("report", *ROBOT, "-o", str(locked / "r.html"))
        if not os.access(locked, os.W_OK):  # (root writes anywhere)
            assert result.exit_code == 2 and "cannot write" in result.stderr
            assert list(locked.iterdir()) == []
    finally:
        locked.chmod(stat.S_IRWXU)


def test_without_matplotlib_the_error_names_the_extra(tmp_path, monkeypatch):
    monkeypatch.setattr(plots, "_plt", None)
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    monkeypatch.setitem(sys.modules, "matplotlib.pyplot", None)
    target = tmp_path / "r.html"
    result = invoke("report", *ROBOT, "-o", str(target))
    assert result.exit_code == 2
    assert "evolt[report]" in result.stderr and "matplotlib" in result.stderr
    assert not target.exists()


def _pos(x, y):
    return Value(mklist([Num(x), Num(y)]), "pos")


def test_a_candidate_predicts_what_its_relation_computes():
    bk = load_bk(["bk/robot.pl"])
    predictor = Predictor(Engine(bk))
    travel = bk.candidates[("travel_x", 3)]
    facing_west = Context({}, {}, ())
    from evolt_cli.syntax.terms import Atom

    ctx = Context({Atom("r_orient"): Value(Num(180), "angle")}, {}, ())
    got = predictor.predict(travel, (_pos(9, 14), Value(Num(3), "dist")), "pos", ctx, {"C": 2})
    assert numbers(got) == (3.0, 14.0)
    ctx = Context({Atom("r_orient"): Value(Num(0), "angle")}, {}, ())
    got = predictor.predict(travel, (_pos(9, 14), Value(Num(3), "dist")), "pos", ctx, {"C": 2})
    assert numbers(got) == (15.0, 14.0)
    # a relation that only constrains predicts nothing; so does one whose proof needs what is not there
    decreased = bk.candidates[("decreased", 2)]
    assert predictor.predict(decreased, (Value(Num(5), "num"),), "num", facing_west, {}) is None
    assert predictor.predict(travel, (_pos(9, 14), Value(Num(3), "dist")), "pos", facing_west, {"C": 2}) is None


def test_the_api_writes_the_page_the_command_writes(tmp_path):
    import evolt_cli as evolt

    target = tmp_path / "r.html"
    assert invoke("report", *HELDOUT, "-o", str(target), "-q").exit_code == 0
    theory = evolt.read_theory(HELDOUT[0])
    logs = evolt.read_logs(HELDOUT[1:3], bk=["bk/robot.pl"])
    page = evolt.report(HELDOUT[0], HELDOUT[1:3], ["bk/robot.pl"])
    assert page.to_html() == target.read_text()
    assert json.loads(page.to_json()) == parse(target.read_text())[0]
    in_memory = evolt.report(theory, logs, evolt.load_bk(["bk/robot.pl"]))
    assert json.loads(in_memory.to_json())["test"]["tested"] == 9
    assert "<td>move_forward</td>" in page._repr_html_()


def test_explain_tells_the_story_of_the_features_asked_for_only():
    whole = invoke("explain", "move_forward", *ROBOT[1:], "--format", "json", "--limit", "0")
    part = invoke("explain", "move_forward", *ROBOT[1:], "--feature", "r_pos", "--format", "json", "--limit", "0")
    assert whole.exit_code == 0 and part.exit_code == 0, part.output
    full, only = json.loads(whole.stdout), json.loads(part.stdout)
    assert only["used"] == full["used"] == 12 and only["shown"] == 12
    assert {s.split(":")[0] for s in full["surviving"]} == {"r_battery", "r_pos"}
    assert only["surviving"] == [s for s in full["surviving"] if s.startswith("r_pos: ")]
    for occ, mine in zip(full["occurrences"], only["occurrences"]):
        assert mine["proved"] == [p for p in occ["proved"] if p.startswith("r_pos: ")]
        assert [c[0] for c in mine["changes"]] == ["r_pos"]
        assert all(e["candidate"].startswith("r_pos: ") for e in mine["eliminated"])
    assert only["eliminated_total"] == sum(len(o["eliminated"]) for o in only["occurrences"]) < full["eliminated_total"]
    limited = json.loads(invoke("explain", "move_forward", *ROBOT[1:], "--feature", "r_pos", "--format", "json",
                                "--limit", "2").stdout)
    assert limited["occurrences"] == only["occurrences"][:2] and limited["eliminated_total"] == only["eliminated_total"]
    bad = invoke("explain", "move_forward", *ROBOT[1:], "--feature", "r_speed")
    assert bad.exit_code == 2 and "never mentions it" in bad.stderr and "r_pos" in bad.stderr


def test_unchecked_narrowed_and_unexplained_are_shown_when_the_test_reports_them(tmp_path):
    import dataclasses
    from types import SimpleNamespace

    from evolt_cli.syntax.terms import Atom

    built = report_task.build_report(only_travel_x(tmp_path), HELDOUT[1:3], ["bk/robot.pl"], actions=["move_forward"])
    page = built.actions[0]
    first = page.test.failures[0]  # travel_x alone: the 3-cell move is a refutation
    fields = {k: getattr(page.test, k) for k in ("name", "seen", "tested", "consistent", "skipped", "failed",
                                                 "refutations", "failures")}
    test = SimpleNamespace(**fields, unchecked=[("preserves", Atom("obj_num"), "the feature occurs in no tested occurrence")],
                           narrowed={(Atom("r_pos"), "moved_along_x(...)"): [2, first]},
                           unexplained={Atom("r_speed"): [3, first]})
    text = render(dataclasses.replace(built, actions=[dataclasses.replace(page, test=test)]))
    assert "Unchecked" in text and "the feature occurs in no tested occurrence" in text
    assert "Narrowed" in text and "refuted in 2 occurrences where another candidate held" in text
    assert "Unexplained" in text and "had an effect in 3 occurrences" in text
    assert text.count("data/robot-heldout/new-actions.pl:5:1") >= 3


def test_a_sometimes_effect_shows_the_tests_tried_with_their_counts(pages):
    text = pages["gridworld"]
    island, _ = parse(text)
    assert island["theory"]["max_tests"] is not None  # learned with --conditions
    when = {w["feature"]: w["tests"] for a in island["theory"]["actions"] for w in a["when"] if a["name"] == "move_forward"}
    assert when == {"r_battery": ["clear_ahead(r_pos)"], "r_pos": ["clear_ahead(r_pos)"]}
    assert "effect in 9 of 13 used occurrences; chosen: clear_ahead(r_pos)" in text
    chosen = text.index('<tr class="chosen"><td><code>clear_ahead(r_pos)</code></td><td>9 / 9</td><td>0 / 4</td></tr>')
    assert chosen > text.index("Conditions: the tests tried")
