"""`evolt test` never passes vacuously (issue 25 item 3): unchecked claims, unexplained effects,
narrowed candidates, and refutations that show the predicted and the logged value.

Both scenarios of the issue, written small: a theory learned with one ``obj_pos`` entry per
snapshot (``obj_pos/1``) tested on logs with two entries, where the ball moves during ``wait``;
and a theory whose intersection lost 8 of 13 effects, tested on a long held-out log.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from evolt_cli.cli import main
from evolt_cli.logs import stream
from evolt_cli.tasks.learn import learn
from evolt_cli.tasks.tester import TheoryTestOptions, check_theory, report_to_json
from evolt_cli.theory import feature_text, to_prolog

ONE_ENTRY = """state_spec(1, [[r_pos, [0, 0]:pos], [obj_pos, ball:obj, [3, 3]:pos]]).
action(wait, 2, []).
state_spec(3, [[r_pos, [0, 0]:pos], [obj_pos, ball:obj, [3, 3]:pos]]).
action(move, 4, []).
state_spec(5, [[r_pos, [1, 0]:pos], [obj_pos, ball:obj, [3, 3]:pos]]).
action(wait, 6, []).
state_spec(7, [[r_pos, [1, 0]:pos], [obj_pos, ball:obj, [3, 3]:pos]]).
"""
TWO_ENTRIES = """state_spec(1, [[r_pos, [0, 0]:pos], [obj_pos, ball:obj, [3, 3]:pos], [obj_pos, cup:obj, [5, 5]:pos]]).
action(wait, 2, []).
state_spec(3, [[r_pos, [0, 0]:pos], [obj_pos, ball:obj, [4, 3]:pos], [obj_pos, cup:obj, [5, 5]:pos]]).
action(wait, 4, []).
state_spec(5, [[r_pos, [0, 0]:pos], [obj_pos, ball:obj, [5, 3]:pos], [obj_pos, cup:obj, [5, 5]:pos]]).
"""


def run(*args: str):
    return CliRunner().invoke(main, ["test", *args], catch_exceptions=False)


def learned(tmp: Path, log: str, name: str = "theory.pl") -> str:
    train = tmp / "train.pl"
    train.write_text(log)
    theory = tmp / name
    theory.write_text(to_prolog(learn([str(train)]).theory))
    return str(theory)


@pytest.fixture
def keyed_apart(tmp_path):
    """(theory, test log): obj_pos/1 and obj_pos/2 in the theory; obj_pos(ball), obj_pos(cup) in the log."""
    theory = learned(tmp_path, ONE_ENTRY)
    assert "action_preserves(wait, [obj_pos/1, obj_pos/2, r_pos])" in Path(theory).read_text()
    log = tmp_path / "test.pl"
    log.write_text(TWO_ENTRIES)
    return theory, str(log)


def test_claims_about_features_the_test_logs_never_hold_are_unchecked(keyed_apart):
    theory, log = keyed_apart
    report = check_theory(theory, [log])
    assert (report.tested, report.consistent) == (2, 2)  # nothing refuted: it used to PASS
    (wait,) = [a for a in report.actions if a.name == "wait"]
    assert {(k, why) for k, _, why in wait.unchecked} == {("preserves", "the feature occurs in no tested occurrence")}
    assert sorted(feature_text(f) for _, f, _ in wait.unchecked) == ["obj_pos/1", "obj_pos/2"] and report.unchecked == 2
    assert not report.passed
    result = run(theory, log)
    assert result.exit_code == 1
    assert "wait: 2 unchecked claims" in result.stdout and "preserves obj_pos/1: the feature occurs in no" in result.stdout
    assert result.stdout.endswith("2 unchecked, 1 unexplained: FAIL\n")


def test_an_effect_the_theory_says_nothing_about_is_unexplained(keyed_apart):
    theory, log = keyed_apart
    report = check_theory(theory, [log], options=TheoryTestOptions(allow_unchecked=True))
    assert not report.passed and report.unexplained == 1
    ((feature, (count, first)),) = next(a for a in report.actions if a.name == "wait").unexplained.items()
    assert str(first.pos) == f"{log}:2:1" and count == 2
    assert first.refutation.before.term != first.refutation.after.term
    both = check_theory(theory, [log], options=TheoryTestOptions(allow_unchecked=True, allow_unexplained=True))
    assert both.passed
    assert run(theory, log, "--allow-unchecked", "--allow-unexplained").exit_code == 0
    assert run(theory, log, "--allow-unexplained").exit_code == 1  # still unchecked
    doc = json.loads(run(theory, log, "--format", "json").stdout)
    assert (doc["version"], doc["passed"], doc["accurate"], doc["unchecked"], doc["unexplained"]) == (2, False, True, 2, 1)
    wait = next(a for a in doc["actions"] if a["name"] == "wait")
    assert [u["feature"]["text"] for u in wait["unexplained"]] == ["obj_pos(ball)"]
    assert wait["unexplained"][0]["occurrences"] == 2
    assert wait["unexplained"][0]["first"]["before"]["value"] == [3, 3]
    assert wait["unexplained"][0]["first"]["after"]["value"] == [4, 3]
    assert sorted(u["feature"]["text"] for u in wait["unchecked"]) == ["obj_pos/1", "obj_pos/2"]


def lossy_log(occurrences: int) -> str:
    """``step`` changes f1..f5 every time, f6..f13 only in some occurrences (each at its own rhythm)."""
    values = [0] * 13
    lines = []
    for t in range(occurrences + 1):
        entries = ", ".join(f"[f{i + 1}, {v}:num]" for i, v in enumerate(values))
        lines.append(f"state_spec({2 * t}, [{entries}]).")
        if t < occurrences:
            lines.append(f"action(step, {2 * t + 1}, []).")
            for i in range(13):
                if i < 5 or (t + i) % (i - 3) != 0:
                    values[i] += 1
    return "\n".join(lines) + "\n"


def test_a_theory_that_lost_8_of_13_effects_fails_on_them(tmp_path):
    theory = learned(tmp_path, lossy_log(40))
    text = Path(theory).read_text()
    assert "action_changes(step, [f1, f2, f3, f4, f5])." in text  # f6..f13 changed only sometimes: lost
    held_out = tmp_path / "held_out.pl"
    held_out.write_text(lossy_log(400))
    report = check_theory(theory, [str(held_out)])
    assert report.tested == report.consistent == 400  # every claim it makes holds
    (step,) = report.actions
    assert sorted(feature_text(f) for f in step.unexplained) == sorted(f"f{i}" for i in range(6, 14))
    assert report.unexplained == 8 and not report.passed
    result = run(theory, str(held_out))
    assert result.exit_code == 1 and "step: 8 unexplained effects" in result.stdout
    assert result.stdout.endswith("400 tested, 400 consistent (100.0%), 0 skipped, 0 unknown; required 100%; 8 unexplained: FAIL\n")


def test_a_refutation_shows_the_predicted_and_the_logged_value(tmp_path):
    train = "state_spec(1, [[x, 1:num]]). action(go, 2, []). state_spec(3, [[x, 3:num]]).\n" \
            "action(go, 4, []). state_spec(5, [[x, 5:num]]).\n"  # fmt: skip
    bk = tmp_path / "bk.pl"
    bk.write_text("type(num).\noffset(X:num, Y:num) :- Y =:= X + C.\n")
    (tmp_path / "train.pl").write_text(train)
    theory = tmp_path / "theory.pl"
    theory.write_text(to_prolog(learn([str(tmp_path / "train.pl")], [str(bk)], use_std=False).theory))
    assert "['C' = 2]" in theory.read_text()
    log = tmp_path / "new.pl"
    log.write_text("state_spec(1, [[x, 10:num]]). action(go, 2, []). state_spec(3, [[x, 13.5:num]]).\n")
    result = run(str(theory), str(log), "--no-std", "--bk", str(bk))
    assert result.exit_code == 1
    assert "relation x where(offset(X:num, Y:num), ['C' = 2]): not proved" in result.stdout
    assert "predicted 12 (C = 2), logged 13.5; C = 3.5 would fit" in result.stdout
    doc = json.loads(run(str(theory), str(log), "--no-std", "--bk", str(bk), "--format", "json").stdout)
    [f] = doc["actions"][0]["failures"]
    assert f["predicted"] == {"text": "12", "value": 12} and f["after"]["value"] == 13.5 and f["fit"] == {"C": 3.5}


def test_a_relation_that_only_tests_predicts_nothing(tmp_path):
    bk = tmp_path / "bk.pl"
    bk.write_text("type(num).\nup(X:num, Y:num) :- Y > X.\n")
    (tmp_path / "train.pl").write_text("state_spec(1, [[x, 1:num]]). action(go, 2, []). state_spec(3, [[x, 3:num]]).\n")
    theory = tmp_path / "theory.pl"
    theory.write_text(to_prolog(learn([str(tmp_path / "train.pl")], [str(bk)], use_std=False).theory))
    log = tmp_path / "new.pl"
    log.write_text("state_spec(1, [[x, 10:num]]). action(go, 2, []). state_spec(3, [[x, 5:num]]).\n")
    result = run(str(theory), str(log), "--no-std", "--bk", str(bk))
    assert result.exit_code == 1 and "predicted nothing, logged 5" in result.stdout


def test_streamed_findings_are_located_like_in_memory(tmp_path, monkeypatch):
    theory = learned(tmp_path, lossy_log(20))
    held_out = tmp_path / "held_out.pl"
    held_out.write_text("episode('run 1').\n" + lossy_log(30) + "episode(run2).\n" + lossy_log(30))
    memory = report_to_json(check_theory(theory, [str(held_out)], stream=False))
    monkeypatch.setattr(stream, "CHUNK_BYTES", 400)
    streamed = check_theory(theory, [str(held_out)], stream=True)
    assert not any("not streaming" in n for n in streamed.notes)
    assert report_to_json(streamed) == memory
    lines = held_out.read_text().splitlines()
    firsts = [u["first"]["location"] for a in json.loads(memory)["actions"] for u in a["unexplained"]]
    assert len(firsts) == 8 and all(lines[loc["line"] - 1].startswith("action(step,") for loc in firsts)


# -- a pre-state outside the numeric region: counted apart, fails only with --strict ---------


def _fly_theory(tmp_path):
    from test_region import TRAIN, fly_log

    theory = tmp_path / "fly.pl"
    learned = CliRunner().invoke(main, ["learn", *fly_log(tmp_path / "train", TRAIN), "--conditions", "-q",
                                        "-o", str(theory)])
    assert learned.exit_code == 0, learned.output
    return theory, fly_log


def test_a_pre_state_outside_the_region_is_counted_apart_not_refuted(tmp_path):
    theory, fly_log = _fly_theory(tmp_path)
    # (30, 10): fuel 30 < 4 * 10, outside the region; (50, 10): inside. The fuel burnt is right in both.
    logs = fly_log(tmp_path / "held", [(30, 10), (50, 10)])
    text = run(str(theory), *logs)
    assert text.exit_code == 0, text.output
    assert "fly: 1 of 2 pre-states outside the numeric region (the model is conservative there, not wrong)" \
        in text.stdout
    assert ("  first: fuel(param(1)) - 4 * distance(param(2), param(3)) >= 0 does not hold (fuel(param(1)) = 30, "
            "distance(param(2), param(3)) = 10)") in text.stdout
    assert f"at {tmp_path / 'held' / 'actions.pl'}:2:1 (episode e0, time 2)" in text.stdout
    assert text.stdout.rstrip().endswith(
        "2 tested, 2 consistent (100.0%), 0 skipped, 0 unknown; required 100%; 1 outside the region (allowed): PASS")
    row = next(line for line in text.stdout.splitlines() if line.startswith("fly "))
    assert row.split()[-2:] == ["0", "0"]  # requires refuted in 0 occurrences, 0 skipped
    strict = run(str(theory), *logs, "--strict")
    assert strict.exit_code == 1 and strict.stdout.rstrip().endswith("1 outside the region: FAIL")
    doc = json.loads(run(str(theory), *logs, "--format", "json").stdout)
    assert (doc["passed"], doc["consistent"], doc["outside_region"]) == (True, 2, 1)
    (fly,) = doc["actions"]
    assert fly["failed"]["requires"] == 0 and fly["refutations"] == 0 and fly["failures"] == []
    first = fly["outside_region"]["first"]
    assert fly["outside_region"]["occurrences"] == 1 and first["claim"] == "requires"
    assert [t["text"] for t in first["tests"]] == ["fuel(param(1)) - 4 * distance(param(2), param(3)) >= 0"]
    assert first["reason"].startswith("outside the numeric region") and first["time"] == 2
    assert [(v["feature"]["text"], v["value"]["value"]) for v in fly["outside_region"]["values"]] == [
        ("fuel(param(1))", 30), ("distance(param(2), param(3))", 10)]
    strict_doc = json.loads(run(str(theory), *logs, "--format", "json", "--strict").stdout)
    assert strict_doc["passed"] is False and strict_doc["strict"] is True


def test_outside_the_region_and_a_refutation_are_told_apart(tmp_path):
    """An occurrence outside the region that also burns the wrong fuel refutes its relation: both are counted."""
    theory, fly_log = _fly_theory(tmp_path)
    logs = fly_log(tmp_path / "held", [(30, 10), (60, 10)])
    states = Path(logs[0])
    text = states.read_text().splitlines()
    assert "[fuel, p1:obj, -10:num]" in text[2]
    text[2] = text[2].replace("[fuel, p1:obj, -10:num]", "[fuel, p1:obj, 35:num]")  # e0: fuel grew, no candidate holds
    states.write_text("\n".join(text) + "\n")
    doc = json.loads(run(str(theory), *logs, "--format", "json").stdout)
    (fly,) = doc["actions"]
    assert (fly["tested"], fly["consistent"], fly["outside_region"]["occurrences"]) == (2, 1, 1)
    assert fly["failed"]["requires"] == 0 and fly["failed"]["relation"] == 1
    assert {f["episode"] for f in fly["failures"]} == {"e0"} and doc["passed"] is False
    assert fly["outside_region"]["first"]["episode"] == "e0"


def test_a_discrete_requirement_that_fails_is_still_a_refutation(tmp_path):
    log = tmp_path / "d.pl"
    log.write_text("state_spec(1, [[door, shut:obj], [x, 0:num]]). action(go, 2, []). "
                   "state_spec(3, [[door, shut:obj], [x, 1:num]]).\n"
                   "action(go, 4, []). state_spec(5, [[door, shut:obj], [x, 2:num]]).\n")
    theory = tmp_path / "d-theory.pl"
    assert CliRunner().invoke(main, ["learn", str(log), "--conditions", "-q", "-o", str(theory)]).exit_code == 0
    assert "action_requires(go, [door = shut" in theory.read_text()
    held = tmp_path / "h.pl"
    held.write_text("state_spec(1, [[door, open:obj], [x, 0:num]]). action(go, 2, []). "
                    "state_spec(3, [[door, open:obj], [x, 1:num]]).\n")
    doc = json.loads(run(str(theory), str(held), "--format", "json").stdout)
    (go,) = doc["actions"]
    assert go["failed"]["requires"] == 1 and go["outside_region"]["occurrences"] == 0 and doc["passed"] is False


def test_the_report_page_shows_the_pre_states_outside_the_region(tmp_path):
    theory, fly_log = _fly_theory(tmp_path)
    page = tmp_path / "page.html"
    done = CliRunner().invoke(main, ["report", str(theory), *fly_log(tmp_path / "held", [(30, 10), (50, 10)]),
                                     "-q", "-o", str(page)])
    assert done.exit_code == 0, done.output
    html = page.read_text()
    assert "Outside the numeric region: 1 pre-state (not refutations: the model is conservative there)" in html
    assert ("fuel(param(1)) - 4 * distance(param(2), param(3)) &gt;= 0</code> does not hold (fuel(param(1)) = 30, "
            "distance(param(2), param(3)) = 10)") in html
