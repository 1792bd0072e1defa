"""``evolt learn --conditions`` end to end (docs/conditions.md): the examples, invariance, bad input."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from evolt_cli.cli import main
from evolt_cli.tasks.diff import diff_theories
from evolt_cli.tasks.learn import LearnOptions, learn
from evolt_cli.theory import feature_text, read_theory, to_json, to_prolog
from evolt_cli.theory import test_text as text_of_test

ROOT = Path(__file__).resolve().parent.parent
GRID = [str(ROOT / "data/gridworld/states.pl"), str(ROOT / "data/gridworld/actions.pl")]
GRID_BK = [str(ROOT / "bk/robot.pl"), str(ROOT / "bk/gridworld.pl")]
TRAIN = [str(ROOT / "data/minigrid/train/states.pl"), str(ROOT / "data/minigrid/train/actions.pl")]
HELDOUT = [str(ROOT / "data/minigrid/heldout/states.pl"), str(ROOT / "data/minigrid/heldout/actions.pl")]
MG_BK = [str(ROOT / "bk/minigrid.pl")]
ON = LearnOptions(conditions=True)


def run(*args):
    return CliRunner(catch_exceptions=False).invoke(main, list(args))


def bk_args(files):
    return [w for f in files for w in ("--bk", f)]


def whens(theory):
    return {(a.name, feature_text(f)): [text_of_test(t) for t in tests] for a in theory.actions for f, tests in a.when}


@pytest.fixture(scope="module")
def minigrid():
    return learn(TRAIN, MG_BK, options=ON)


def test_gridworld_keeps_travel_x_under_intersect_with_its_condition():
    text = to_prolog(learn(GRID, GRID_BK, options=ON).theory)
    assert "where(travel_x([X1, Y]:pos, P1:dist, [X2, Y]:pos), ['C' = 2])" in text
    assert "action_when(move_forward, r_pos, [clear_ahead(r_pos)])." in text
    assert "action_when(move_forward, r_battery, [clear_ahead(r_pos)])." in text
    plain = to_prolog(learn(GRID, GRID_BK).theory)
    assert "travel_x" not in plain and "action_when" not in plain  # without --conditions: the paper's theory


def test_minigrid_conditions_are_the_environments_rules(minigrid):
    text = to_prolog(minigrid.theory)
    assert "action_when(forward, agent_pos, [front = empty])." in text  # a plain value test
    assert "action_when(drop, carrying, [carrying \\= none, front = empty])." in text  # two tests
    assert "action_when(pickup, carrying, [\\+ pickable(carrying), pickable(front)])." in text  # BK relations
    assert "[agent_pos, [ahead([_X1, _Y1]:pos, [_X2, _Y2]:pos)]]" in text  # refined over the moves that got through
    notes = " ".join(minigrid.notes)
    assert "forward: front had an effect in" in notes  # a sometimes-effect without a condition is named


def test_minigrid_conditions_predict_held_out_episodes(minigrid, tmp_path):
    theory = tmp_path / "theory.pl"
    theory.write_text(to_prolog(minigrid.theory))
    result = run("test", str(theory), *HELDOUT, *bk_args(MG_BK), "--format", "json", "--allow-unexplained")
    report = json.loads(result.output)
    assert result.exit_code == 0, result.output[-2000:]
    assert report["tested"] > 1000 and report["consistent"] == report["tested"]
    # `front` changes in some forward / turn occurrences, and no condition for it was learned: the
    # theory says nothing about it, so a plain `evolt test` fails on those unexplained effects
    unexplained = {(a["name"], u["feature"]["text"]) for a in report["actions"] for u in a["unexplained"]}
    assert unexplained == {("forward", "front"), ("turn_left", "front"), ("turn_right", "front")}
    assert run("test", str(theory), *HELDOUT, *bk_args(MG_BK), "-q").exit_code == 1


def test_a_refuted_condition_is_reported_as_a_when_claim(minigrid, tmp_path):
    text = to_prolog(minigrid.theory).replace("[carrying \\= none, front = empty]", "[front = empty]")
    theory = tmp_path / "theory.pl"
    theory.write_text(text)
    result = run("test", str(theory), *HELDOUT, *bk_args(MG_BK), "--format", "json")
    assert result.exit_code == 1
    assert '"when"' in result.output


@pytest.mark.parametrize("refine", ["intersect", "changed"])
def test_jobs_streaming_and_file_order_do_not_change_conditions(refine):
    options = LearnOptions(refine=refine, conditions=True)
    one = to_prolog(learn(TRAIN, MG_BK, options=options).theory)
    assert to_prolog(learn(TRAIN[::-1], MG_BK, options=options, jobs=2).theory) == one
    assert to_prolog(learn(TRAIN, MG_BK, options=options, stream=True).theory) == one


def test_conditional_theories_read_back_and_diff(minigrid):
    theory = minigrid.theory
    assert read_theory(to_prolog(theory)) == read_theory(to_json(theory))
    again = read_theory(to_prolog(theory))
    assert diff_theories(theory, again).equal
    changed = read_theory(to_prolog(theory).replace("[front = empty]).", "[front \\= wall]).", 1))
    d = diff_theories(theory, changed)
    assert not d.equal
    (forward,) = [a for a in d.actions if a.name == "forward"]
    assert forward.when[0].added == ("front \\= wall",) and forward.when[0].removed == ("front = empty",)


def test_max_tests_bounds_the_search():
    one = learn(TRAIN, MG_BK, options=LearnOptions(conditions=True, max_tests=1)).theory
    assert ("drop", "carrying") not in whens(one)  # needs two tests
    assert whens(one)[("forward", "agent_pos")] == ["front = empty"]
    assert "conditions: max-tests 1" in to_prolog(one)


@pytest.mark.parametrize("bad", ["0", "-1"])
def test_max_tests_must_be_positive(bad):
    result = run("learn", *GRID, *bk_args(GRID_BK[:1]), "--conditions", "--max-tests", bad)
    assert result.exit_code == 2 and "--max-tests" in result.output


def test_an_undeclared_condition_type_is_a_located_error(tmp_path):
    bk = tmp_path / "c.pl"
    bk.write_text("% conditions\nclear(P:poss) :- true.\n")
    result = run("learn", *GRID, "--bk", str(bk), "--conditions")
    assert result.exit_code == 2
    assert f"{bk}:2:" in result.output and "did you mean 'pos'" in result.output


def test_a_looping_condition_relation_warns_once_and_the_run_goes_on(tmp_path):
    bk = tmp_path / "loop.pl"
    bk.write_text("spin(P:pos) :- spin(P).\n")
    result = learn(GRID, GRID_BK + [str(bk)], options=LearnOptions(conditions=True, max_steps=500))
    texts = [str(w) for w in result.warnings if "spin" in str(w)]
    assert len(texts) == 1 and "step limit" in texts[0]
    assert whens(result.theory)[("move_forward", "r_pos")] == ["clear_ahead(r_pos)"]


def test_post_fails_inside_a_condition_relation(tmp_path):
    bk = tmp_path / "peek.pl"
    bk.write_text("moved_on(P:pos) :- post(r_pos, Q), Q \\= P.\n")
    result = learn(GRID, GRID_BK + [str(bk)], options=ON)
    assert "moved_on" not in to_prolog(result.theory)  # it would separate perfectly if post/2 worked


def test_like_picks_the_conditions_up_from_the_header(tmp_path):
    theory = tmp_path / "t.pl"
    assert run("learn", *GRID, *bk_args(GRID_BK), "--conditions", "-q", "-o", str(theory)).exit_code == 0
    again = tmp_path / "again.pl"
    assert run("learn", *GRID, *bk_args(GRID_BK), "--like", str(theory), "-q", "-o", str(again)).exit_code == 0
    assert again.read_text() == theory.read_text()


# -- evolt test on the real environment's held-out episodes (issue 12) -----------


def _without_blocked_forwards(tmp_path):
    """The training log with every forward that did not move removed (its states stay)."""
    import re

    states = (ROOT / "data/minigrid/train/states.pl").read_text().splitlines()
    pos = {}
    episode = None
    for line in states:
        if line.startswith("episode("):
            episode = line
        m = re.match(r"state_spec\((\d+), \[\[agent_pos, (\[[^]]*\])", line)
        if m:
            pos[(episode, int(m.group(1)))] = m.group(2)
    kept, episode = [], None
    for line in (ROOT / "data/minigrid/train/actions.pl").read_text().splitlines():
        if line.startswith("episode("):
            episode = line
        m = re.match(r"action\(forward, (\d+), \[\]\)\.", line)
        if m and pos[(episode, int(m.group(1)) - 1)] == pos[(episode, int(m.group(1)) + 1)]:
            continue  # blocked: the agent stayed where it was
        kept.append(line)
    (tmp_path / "actions.pl").write_text("\n".join(kept) + "\n")
    return [str(ROOT / "data/minigrid/train/states.pl"), str(tmp_path / "actions.pl")]


def test_a_theory_learned_without_blocked_moves_is_refuted_at_the_blocked_moves(tmp_path):
    result = learn(_without_blocked_forwards(tmp_path), MG_BK)
    text = to_prolog(result.theory)
    assert "action_changes(forward, [agent_pos])." in text
    theory = tmp_path / "theory.pl"
    theory.write_text(text)
    out = run("test", str(theory), *HELDOUT, *bk_args(MG_BK), "--format", "json", "--limit", "0")
    assert out.exit_code == 1
    report = json.loads(out.output)
    (forward,) = [a for a in report["actions"] if a["name"] == "forward"]
    failures = forward["failures"]
    assert failures and {f["claim"] for f in failures} <= {"changes", "relation"}
    actions = (ROOT / "data/minigrid/heldout/actions.pl").read_text().splitlines()
    for f in failures:  # each located at its action fact: a forward that did not move
        line = actions[f["location"]["line"] - 1] if isinstance(f.get("location"), dict) else None
        assert line is not None and line.startswith("action(forward,"), f


def test_an_altered_constant_is_refuted_in_json_naming_the_relation(minigrid, tmp_path):
    text = to_prolog(minigrid.theory)
    assert "['C' = 270]" in text
    theory = tmp_path / "theory.pl"
    theory.write_text(text.replace("['C' = 270]", "['C' = 90]", 1))
    out = run("test", str(theory), *HELDOUT, *bk_args(MG_BK), "--format", "json")
    assert out.exit_code == 1
    report = json.loads(out.output)
    claims = {(a["name"], f["claim"]) for a in report["actions"] for f in a["failures"]}
    assert ("turn_left", "relation") in claims
    assert "rotated" in out.output
