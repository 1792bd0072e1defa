"""Bad input is a located error, exit 2, never a traceback (issue 25, items 6 and 8)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from evolt_cli.cli import main

REPO = Path(__file__).resolve().parent.parent
ROBOT = REPO / "data" / "robot"
LOGS = [str(ROBOT / "states.pl"), str(ROBOT / "actions.pl"), "--bk", str(REPO / "bk" / "robot.pl")]


def run(*args: str):
    return CliRunner().invoke(main, list(args))


def _json_theory(tmp_path: Path) -> dict:
    done = run("learn", *LOGS, "-q", "--format", "json")
    assert done.exit_code == 0, done.stderr
    return json.loads(done.stdout)


@pytest.mark.parametrize("where", ["actions", "value"])
def test_a_deeply_nested_json_theory_is_a_located_error(tmp_path, where):
    doc = _json_theory(tmp_path)
    good = tmp_path / "good.json"
    good.write_text(json.dumps(doc))
    deep = "[" * 1000 + "]" * 1000
    if where == "actions":
        text = json.dumps(doc).replace('"actions": [', '"actions": [' + deep + ", ", 1)
    else:
        text = json.dumps({**doc, "extra": json.loads("[" * 200 + "]" * 200)}).replace("[[", "[" * 900 + "[[", 1)
        text = text.replace("]]", "]]" + "]" * 900, 1)
    bad = tmp_path / "deep.json"
    bad.write_text(text)
    for args in (["diff", str(good), str(bad)], ["test", str(bad), *LOGS]):
        done = run(*args)
        assert done.exit_code == 2, done.output
        assert f"{bad}:1:" in done.stderr and "nested more than 256 levels deep" in done.stderr
        assert done.exception is None or isinstance(done.exception, SystemExit)


# -- issue 25, item 8: silent mistakes ------------------------------------------------------

STATES_IN_EPISODES = """episode(e1).
state(0, [x-0:num, temp-20:num]).
state(2, [x-1:num, temp-20:num]).
state(4, [x-2:num, tmep-20:num]).
state(6, [x-3:num, temp-20:num]).
state(8, [x-4:num, temp-20:num]).
episode(e2).
state(0, [x-0:num, temp-20:num]).
state(2, [x-1:num, temp-20:num]).
"""


@pytest.fixture
def logs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("s.pl").write_text(STATES_IN_EPISODES)
    Path("a.pl").write_text("action(inc, 1, []).\naction(inc, 3, []).\naction(inc, 5, []).\n")
    Path("a2.pl").write_text("episode(e1).\n" + Path("a.pl").read_text())
    return tmp_path


def test_actions_without_the_states_episode_markers(logs):
    done = run("check", "s.pl", "a.pl")
    assert "a.pl:1:1: warning: the 3 action(s) in no episode (no episode/1 marker before them) have no snapshot " \
           "in their episode (the states are in e1, e2)" in done.stderr
    assert "episode(Id). markers" in done.stderr
    learned = run("learn", "s.pl", "a.pl", "-q")
    assert learned.exit_code == 2 and "no action has a used occurrence" in learned.stderr
    assert "in the same episode" in learned.stderr
    assert "no snapshot in their episode" not in run("check", "s.pl", "a2.pl").stderr


def test_a_feature_name_typed_wrong_in_one_snapshot(logs):
    done = run("check", "s.pl", "a2.pl")
    assert done.exit_code == 0
    assert ("s.pl:4:20: warning: entry name tmep occurs in 1 of 7 snapshots, temp in 6: a typo for temp?"
            in done.stderr)
    assert "strict" not in done.stderr and run("check", "s.pl", "a2.pl", "--strict").exit_code == 2


def test_learn_warns_of_a_feature_name_typed_wrong_once(logs):
    """learn gives check's did-you-mean warning, once, however it reads the logs; the theory is unchanged."""
    from evolt_cli.tasks.learn import learn

    warning = ("s.pl:4:20: warning: entry name tmep occurs in 1 of 7 snapshots, temp in 6: a typo for temp? As "
               "written, temp is absent there and tmep appears, which changes the theory")
    Path("a3.pl").write_text(Path("a2.pl").read_text() + "episode(e2).\naction(inc, 1, []).\n")
    plain = run("learn", "s.pl", "a3.pl", "-q")
    assert plain.exit_code == 0 and plain.stderr.count(warning) == 1 and plain.stderr.count("warning:") == 1, \
        plain.stderr
    jobs = run("learn", "s.pl", "a3.pl", "-q", "--jobs", "2")
    assert (jobs.stdout, jobs.stderr) == (plain.stdout, plain.stderr)
    assert "action_preserves(inc, [])." in plain.stdout  # the typo does change the theory, as warned
    streamed = learn(["s.pl", "a3.pl"], stream=True)
    assert [str(w) for w in streamed.warnings] == [warning.replace(": warning: ", ": ", 1)]
    Path("fixed.pl").write_text(STATES_IN_EPISODES.replace("tmep", "temp"))
    fixed = run("learn", "fixed.pl", "a3.pl", "-q")
    assert "warning" not in fixed.stderr and "action_preserves(inc, [temp])." in fixed.stdout
    assert run("learn", "s.pl", "a3.pl", "-q", "--strict").exit_code == 2


def test_the_shipped_examples_raise_no_new_warning():
    for name in ("robot", "logistics", "trucks", "zenotravel"):
        folder = REPO / "data" / name
        words = (folder / "options.txt").read_text().split()
        bk = [a for w, b in zip(words, words[1:]) if w == "--bk" for a in ("--bk", str(REPO / b))]
        done = run("check", str(folder / "states.pl"), str(folder / "actions.pl"), *bk)
        assert done.exit_code == 0 and "warning" not in done.stderr, (name, done.stderr)


def test_a_misspelt_log_fact_gets_a_did_you_mean(tmp_path):
    log = tmp_path / "c.pl"
    log.write_text("state_spce(1, [[x, 1:num]]).\nstate_spec(3, [[x, 1:num]]).\n")
    done = run("check", str(log))
    assert done.exit_code == 2
    assert "unexpected fact state_spce/2 in a log file" in done.stderr and "did you mean state_spec/2?" in done.stderr
    assert "background knowledge given as a log" not in done.stderr


@pytest.mark.parametrize("which", ["s.pl", "a2.pl"])
def test_a_log_given_as_bk_is_refused(logs, which):
    done = run("check", "s.pl", "a2.pl", "--bk", which)
    assert done.exit_code == 2
    assert f"{which}:1:1: error: this file holds logged" in done.stderr and "not after --bk" in done.stderr


def test_an_empty_states_file_is_a_located_error(tmp_path):
    """A run that learns nothing says why and writes nothing: exit 2, the -o file untouched."""
    empty = tmp_path / "states.pl"
    empty.write_text("")
    out = tmp_path / "theory.pl"
    out.write_text("kept\n")
    learned = run("learn", str(empty), str(ROBOT / "actions.pl"), "--bk", str(REPO / "bk" / "robot.pl"), "-q",
                  "-o", str(out))
    assert learned.exit_code == 2, learned.output
    assert learned.stderr.count("error:") == 1 and "warning:" not in learned.stderr, learned.stderr
    assert ("data/robot/actions.pl:3:1: error: nothing to learn: the logs hold no state snapshot, so none of the "
            "28 occurrences of the 6 actions can be used") in learned.stderr
    assert "is it empty?" in learned.stderr
    assert out.read_text() == "kept\n"
    checked = run("check", str(empty), str(ROBOT / "actions.pl"), "--bk", str(REPO / "bk" / "robot.pl"))
    assert "warning: the logs hold no state snapshot: none of the 28 actions can be used" in checked.stderr


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_every_run_that_learns_nothing_is_the_same_error(logs, jobs):
    """No action, no snapshot, every occurrence skipped: exit 2 with the reason, on every path."""
    Path("states-only.pl").write_text(STATES_IN_EPISODES)
    Path("shared.pl").write_text("state(0, [x-1:num]).\naction(go, 1, []).\naction(go, 1, []).\nstate(2, [x-2:num]).\n")
    Path("shared.pl.none").write_text("% no actions here\n")
    cases = {
        ("states-only.pl",): "states-only.pl: error: nothing to learn: the logs have no actions",
        # two files: neither is named as the culprit (found by review: the first, the states, was)
        ("states-only.pl", "shared.pl.none"): "error: nothing to learn: the logs have no actions (read: states-only.pl, shared.pl.none)",
        ("a2.pl",): "a2.pl:2:1: error: nothing to learn: the logs hold no state snapshot, so none of the 3 "
                    "occurrences of the 1 action can be used",
        ("s.pl", "a.pl"): "a.pl:1:1: error: nothing to learn: no action has a used occurrence (all 3 occurrences "
                          "of the 1 action were skipped: no pre-state 3)",
        ("shared.pl",): "shared.pl:2:1: error: nothing to learn: no action has a used occurrence (all 2 occurrences "
                        "of the 1 action were skipped: shares its states 2)",
    }
    for files, message in cases.items():
        done = run("learn", *files, "-q", "--jobs", jobs, "-o", "out.pl")
        assert done.exit_code == 2 and done.stdout == "", (files, done.output)
        assert message in done.stderr, (files, done.stderr)
        assert not Path("out.pl").exists()


@pytest.mark.parametrize("text", ["", "% only a comment\n"])
def test_an_empty_file_is_not_a_theory(tmp_path, text):
    empty = tmp_path / "t.pl"
    empty.write_text(text)
    for args in (["diff", str(empty), str(ROBOT / "expected.pl")], ["test", str(empty), *LOGS]):
        done = run(*args)
        assert done.exit_code == 2, done.output
        assert f"{empty}: error: {empty} " in done.stderr and "it is not a theory" in done.stderr


def test_a_theory_of_no_action_still_reads(tmp_path):
    """Learning refuses to write one (above), but a theory file without actions is still a theory."""
    from evolt_cli.theory import Theory

    theory = tmp_path / "t.pl"
    theory.write_text(Theory(actions=(), inputs=("s.pl",)).to_prolog())
    assert run("diff", str(theory), str(theory)).exit_code == 0


def test_logs_before_the_theory_say_the_theory_comes_first():
    done = run("test", str(ROBOT / "states.pl"), str(ROBOT / "expected.pl"))
    assert done.exit_code == 2
    assert "the theory comes first (evolt test THEORY LOGS...," in done.stderr


def test_the_name_census_counts_snapshots_per_name_however_it_is_fed(monkeypatch):
    """Counts per name equal a plain count, whatever the folding bound, split into shares and pickled."""
    import pickle
    import random

    from evolt_cli.logs import census as census_module
    from evolt_cli.logs.records import Entry, Snapshot
    from evolt_cli.knowledge.types import Value
    from evolt_cli.syntax.terms import Num, Pos

    rng = random.Random(7)
    names = ["temp", "tmep", "x", "obj_pos"]
    snaps = []
    for t in range(300):
        chosen = [n for n in names if rng.random() < 0.6] or ["x"]
        chosen += ["obj_pos"] * rng.randint(0, 2)  # a name twice in a snapshot counts once
        snaps.append(Snapshot("e", t, tuple(Entry(n, (Value(Num(t), "num"),), Pos("s.pl", t + 1, 3 + 5 * k))
                                            for k, n in enumerate(chosen))))
    plain = {n: sum(any(e.name == n for e in s.entries) for s in snaps) for n in names}
    plain = {n: c for n, c in plain.items() if c}
    first = {n: next(Pos("s.pl", s.time + 1, 3 + 5 * k) for s in snaps for k, e in enumerate(s.entries) if e.name == n)
             for n in plain}
    for held in (1, 3, 4096):
        monkeypatch.setattr(census_module, "HELD", held)
        whole = census_module.census_of(snaps)
        parts = [pickle.loads(pickle.dumps(census_module.census_of(snaps[i:i + 70]))) for i in range(0, 300, 70)]
        merged = census_module.NameCensus()
        for part in reversed(parts):  # merged out of order: the earliest position still wins
            merged.merge(part)
        for c in (whole, merged):
            assert (dict(c.counts), c.total, c.first) == (plain, 300, first), held
