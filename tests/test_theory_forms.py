"""Theory files, second part: the JSON reader, conditions, max-steps, SWI-Prolog without warnings.

(Issues 10 and 14.)  The round trip Prolog <-> model <-> JSON is a property:
``from_json(to_json(t)) == read_theory(to_prolog(t)) == canonical(t)``.
"""

from __future__ import annotations

import json
import subprocess

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from evolt_cli.errors import DataError
from evolt_cli.syntax.parser import parse_text
from evolt_cli.syntax.terms import Term
from evolt_cli.theory import (
    ActionTheory,
    Candidate,
    Theory,
    canonical,
    from_json,
    read_header,
    read_theory,
    read_theory_file,
    to_json,
    to_prolog,
)

from golden import ROOT
from swi import SWIPL
from test_theory import theories

needs_swipl = pytest.mark.skipif(SWIPL is None, reason="SWI-Prolog is not installed")


def T(text: str) -> Term:
    return parse_text(text + " .")[0]


# -- JSON reads back ---------------------------------------------------------


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(theories())
def test_prolog_model_json_round_trip(theory):
    expected = canonical(theory)
    assert from_json(to_json(theory)) == expected
    assert read_theory(to_json(theory)) == expected  # detected by its first character
    assert read_theory(to_prolog(theory)) == expected  # the two forms give the same model


def test_read_theory_file_detects_json(tmp_path):
    prolog = read_theory_file(ROOT / "data/robot/expected-changed.pl")
    path = tmp_path / "t.json"
    path.write_text("\n  " + to_json(prolog))
    assert read_theory_file(path) == prolog
    assert read_theory_file(str(path)) == prolog


BAD_JSON = [
    ("{", "not valid JSON", 1),
    ('{"format": "other"}', "not an EVOLT theory", 1),
    ('{"format": "evolt-theory", "version": 9}', "unknown version", 1),
]


@pytest.mark.parametrize("text, message, line", BAD_JSON)
def test_bad_json_is_a_located_error(text, message, line):
    with pytest.raises(DataError) as err:
        from_json(text, "t.json")
    assert message in err.value.message
    assert err.value.pos.file == "t.json" and err.value.pos.line == line


def test_json_error_points_at_the_bad_value():
    doc = json.loads(to_json(Theory((ActionTheory("a", (), (), 1, 1, changes=(T("r_pos"),)),))))
    doc["actions"][0]["changes"] = ["r_pos(X)"]
    text = json.dumps(doc, indent=2, sort_keys=True)
    with pytest.raises(DataError) as err:
        from_json(text, "t.json")
    line = next(i for i, ln in enumerate(text.splitlines(), 1) if '"r_pos(X)"' in ln)
    assert err.value.pos.line == line and "ground" in err.value.message


def test_json_without_max_steps_reads_the_default():
    doc = json.loads(to_json(Theory((), max_steps=7)))
    assert from_json(json.dumps(doc)).max_steps == 7
    del doc["max_steps"], doc["max_tests"]
    assert from_json(json.dumps(doc)) == Theory(())


# -- max-steps and conditions in the header ---------------------------------


def test_header_records_max_steps_and_max_tests():
    text = to_prolog(Theory((), max_steps=250, max_tests=2))
    assert text.splitlines()[2] == "% refine: intersect; atol: 1e-09; rtol: 1e-09; max-steps: 250; conditions: max-tests 2"
    header = read_header(text)
    assert (header.max_steps, header.max_tests) == (250, 2)


def test_old_headers_without_max_steps_still_read():
    old = "% refine: changed; atol: 1e-06; rtol: 0.0; min-support: 0.75\n"
    header = read_header(old)
    assert (header.refine, header.min_support, header.max_steps, header.max_tests) == ("changed", 0.75, 100000, None)


def test_bad_max_steps_is_a_located_error():
    with pytest.raises(DataError) as err:
        read_header("% x\n% refine: intersect; atol: 1e-09; rtol: 1e-09; max-steps: lots\n", "t.pl")
    assert (err.value.pos.file, err.value.pos.line) == ("t.pl", 2)


# -- conditions (docs/theories.md#conditions), through the model ------------------------------

MOVE = ActionTheory(
    "move",
    ("dist",),
    ((T("r_pos"), (Candidate(T("travel(X:pos, P1:dist, Y:pos)")),)),),
    3,
    3,
    changes=(T("r_pos"),),
    when=(
        (T("r_pos"), (T("front \\= wall"), T("battery >= 20"), T("obj_grab/1 = none"), T("param(1) =< 3"))),
        (T("obj_pos(ball)"), (T("present(obj_pos(ball))"), T("\\+ clear_ahead(r_pos)"))),
    ),
    requires=(T("battery >= 20"),),
)
CONDITIONS = Theory((MOVE, ActionTheory("wait", (), (), 1, 1)), max_tests=3)


def test_conditions_are_written_after_action_changes():
    lines = to_prolog(CONDITIONS).splitlines()
    i = lines.index("action_changes(move, [r_pos]).")
    assert lines[i + 1 : i + 4] == [
        "action_when(move, obj_pos(ball), [\\+ clear_ahead(r_pos), present(obj_pos(ball))]).",
        "action_when(move, r_pos, [battery >= 20, front \\= wall, obj_grab/1 = none, param(1) =< 3]).",
        "action_requires(move, [battery >= 20]).",
    ]
    assert "action_when" not in to_prolog(Theory((ActionTheory("wait", (), (), 1, 1),)))


def test_conditions_read_back_and_go_through_json():
    assert read_theory(to_prolog(CONDITIONS)) == canonical(CONDITIONS)
    assert from_json(to_json(CONDITIONS)) == canonical(CONDITIONS)
    doc = json.loads(to_json(CONDITIONS))
    move = next(a for a in doc["actions"] if a["name"] == "move")
    assert move["requires"] == ["battery >= 20"]
    assert move["when"][1] == {"feature": "r_pos", "tests": ["battery >= 20", "front \\= wall", "obj_grab/1 = none", "param(1) =< 3"]}


def test_a_second_action_when_for_one_feature_is_located():
    text = to_prolog(CONDITIONS) + "action_when(move, r_pos, [present(r_pos)]).\n"
    with pytest.raises(DataError) as err:
        read_theory(text, "t.pl")
    assert err.value.pos.line == len(text.splitlines())


@needs_swipl
def test_swi_prolog_reads_the_tests_as_the_standard_operators(tmp_path):
    path = tmp_path / "c.pl"
    path.write_text(to_prolog(CONDITIONS))
    goal = (
        f"consult('{path}'), action_when(move, r_pos, L), "
        "memberchk(front \\= wall, L), memberchk(battery >= 20, L), memberchk(obj_grab/1 = none, L), "
        "memberchk(param(1) =< 3, L), action_when(move, obj_pos(ball), M), memberchk(\\+ clear_ahead(r_pos), M), "
        "action_requires(move, [battery >= 20]), halt(0)"
    )
    proc = subprocess.run([SWIPL, "-q", "-g", goal, "-t", "halt(1)"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr


# -- SWI-Prolog consults every theory without a warning ---------------------


def test_singletons_are_marked_and_read_back_unmarked():
    drop = ActionTheory("drop", ("obj",), ((T("obj_grab"), (Candidate(T("released(O:obj, none:obj)")),)),), 1, 1)
    text = to_prolog(Theory((drop,)))
    assert "action_theory(drop, [_P1:obj], relation_is([\n    [obj_grab, [released(_O:obj, none:obj)]]" in text
    assert read_theory(text) == canonical(Theory((drop,)))


def test_old_files_without_marks_or_directive_still_read():
    old = (
        "% refine: intersect; atol: 1e-09; rtol: 1e-09\n"
        "action_theory(drop, [P1:obj], relation_is([[obj_grab, [released(O:obj, none:obj)]]])).\n"
        "action_observed(drop, 1, 1).\n"
    )
    new = to_prolog(read_theory(old))
    assert read_theory(new) == read_theory(old)
    assert ":- discontiguous((" in new


def test_other_directives_are_still_refused():
    with pytest.raises(DataError) as err:
        read_theory(":- initialization(main).\n", "t.pl")
    assert err.value.pos.line == 1


@needs_swipl
@settings(max_examples=1, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(st.lists(theories(), min_size=25, max_size=25))
def test_swi_prolog_consults_generated_theories_silently(tmp_path, batch):
    files = []
    for i, theory in enumerate(batch):
        path = tmp_path / f"t{i}.pl"
        path.write_text(to_prolog(theory), encoding="utf-8")
        files.append(f"'{path}'")
    goal = f"maplist(consult, [{', '.join(files)}]), halt(0)"
    proc = subprocess.run([SWIPL, "-q", "-g", goal, "-t", "halt(1)"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == "", proc.stderr


# -- located errors, '[]' ----------------------------------------------------


def test_a_candidate_listed_twice_is_located_at_the_second():
    text = (
        "action_theory(a, [], relation_is([[r, [where(r(X:num, Y:num), ['C' = 0.2]),\n"
        "    where(r(X:num, Y:num), ['C' = 0.2])]]])).\naction_observed(a, 1, 1).\n"
    )
    with pytest.raises(DataError) as err:
        read_theory(text, "t.pl")
    assert (err.value.pos.file, err.value.pos.line, err.value.pos.column) == ("t.pl", 2, 5)
    assert err.value.related and err.value.related[0].pos.line == 1


def test_an_entry_named_nil_is_written_quoted_and_reads_back():
    theory = Theory((ActionTheory("a", (), ((T("'[]'"), (Candidate(T("inc(X:num, Y:num)")),)),), 1, 1, changes=(T("'[]'"),)),))
    text = to_prolog(theory)
    assert "action_changes(a, ['[]'])." in text and "    ['[]', [" in text
    assert read_theory(text) == canonical(theory)
