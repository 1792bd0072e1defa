"""Reading logs (docs/logs.md): snapshots, values, features and keys, episodes, errors."""

from __future__ import annotations

import itertools
from pathlib import Path

import pytest

from evolt_cli.knowledge.bk import load_bk
from evolt_cli.logs.read import DEFAULT_EPISODE, features_of, read_logs
from evolt_cli.logs.records import entry_pos
from evolt_cli.errors import DataError, ErrorList, EvoltError, ParseError, flatten, format_error
from evolt_cli.syntax.terms import Atom, Num, Pos, mklist
from evolt_cli.knowledge.types import TypeSystem, Value
from values import fid

REPO = Path(__file__).resolve().parent.parent
TYPES = TypeSystem.standard_core()


def write(tmp_path: Path, name: str, text: str) -> str:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return str(path)


def read(tmp_path, text: str, keys=None, name="log.pl"):
    return read_logs([write(tmp_path, name, text)], TYPES, keys or {})


def errors_of(tmp_path, text: str, keys=None, name="log.pl") -> list[EvoltError]:
    with pytest.raises(EvoltError) as info:
        read(tmp_path, text, keys, name)
    return flatten(info.value)


def only_error(tmp_path, text: str, keys=None) -> EvoltError:
    errors = errors_of(tmp_path, text, keys)
    assert len(errors) == 1, [format_error(e) for e in errors]
    return errors[0]


def the_features(log, index=0, episode=DEFAULT_EPISODE):
    return log.features(log.snapshots[episode][index])


def pos(x, y):
    return mklist([Num(x), Num(y)])


# -- snapshots and values ------------------------------------------------------


def test_state_spec(tmp_path):
    log = read(
        tmp_path,
        "state_spec(31, [\n  [r_pos, [9, 14]:pos],\n  [r_orient, 90:angle],\n  [obj_grab, [none]:obj, 0:bool]\n]).\n",
    )
    (snap,) = log.snapshots[DEFAULT_EPISODE]
    assert snap.time == 31 and snap.episode == DEFAULT_EPISODE
    assert [e.name for e in snap.entries] == ["r_pos", "r_orient", "obj_grab"]
    assert snap.entries[0].components == (Value(pos(9, 14), "pos"),)
    assert snap.entries[1].components == (Value(Num(90), "angle"),)
    assert snap.entries[2].components == (Value(Atom("none"), "obj"), Value(Num(0), "bool"))
    assert snap.pos.line == 1 and entry_pos(snap, 1).line == 3


def test_key_value_state_form(tmp_path):
    """state(T, [x-V:num, ...]): each entry reads (Name-Value):Type, one component."""
    log = read(tmp_path, "state(1, [x-5:num, (y-2.5):dist, p-[1, 2]:pos, h-ball, n-7]).\n")
    (snap,) = log.snapshots[DEFAULT_EPISODE]
    assert {e.name: e.components for e in snap.entries} == {
        "x": (Value(Num(5), "num"),),
        "y": (Value(Num(2.5), "dist"),),
        "p": (Value(pos(1, 2), "pos"),),
        "h": (Value(Atom("ball"), "obj"),),
        "n": (Value(Num(7), "num"),),
    }
    assert the_features(log)[fid("x")] == Value(Num(5), "num")


def test_key_value_and_state_spec_forms_are_the_same_snapshot(tmp_path):
    a = read(tmp_path, "state(1, [x-5:num, o-cup:obj]).\n", name="a.pl")
    b = read(tmp_path, "state_spec(1, [[x, 5:num], [o, [cup]:obj]]).\n", name="b.pl")
    assert a.snapshots == b.snapshots
    assert the_features(a) == the_features(b)


def test_bad_key_value_entry(tmp_path):
    err = only_error(tmp_path, "state(1, [x-5:num, [y, 3:num]]).\n")
    assert err.message == "a state/2 entry is Name-Value:type, not [y, 3:num]"
    assert err.pos == Pos(err.pos.file, 1, 20)  # at the entry's [
    assert err.hint == "for example x-5:num"


def test_obj_as_atom_or_one_atom_list_are_equal(tmp_path):
    log = read(
        tmp_path,
        "state_spec(1, [[held, ball:obj], [pos_of, [cup]:obj, [1, 2]:pos]]).\n"
        "state_spec(2, [[held, [ball]:obj], [pos_of, cup:obj, [1, 2]:pos]]).\n",
        keys={"pos_of": 1},
    )
    first, second = (log.features(s) for s in log.snapshots[DEFAULT_EPISODE])
    assert first == second
    assert first[fid("held")] == Value(Atom("ball"), "obj")
    assert fid("pos_of(cup)") in first


def test_untyped_literals_get_num_or_obj(tmp_path):
    log = read(tmp_path, "state_spec(1, [[n, 5], [f, -2.5], [o, bob], [q, 'Big Box']]).\naction(go, 1, [3, left]).\n")
    feats = the_features(log)
    assert feats[fid("n")] == Value(Num(5), "num")
    assert feats[fid("f")] == Value(Num(-2.5), "num")
    assert feats[fid("o")] == Value(Atom("bob"), "obj")
    assert feats[fid("q")] == Value(Atom("Big Box"), "obj")
    (act,) = log.actions
    assert act.params == (Value(Num(3), "num"), Value(Atom("left"), "obj"))


@pytest.mark.parametrize("component, col", [("[9, 14]", 17), ("f(x)", 17), ("[]", 17), ("X", 17)])
def test_untyped_non_literal_component_is_an_error(tmp_path, component, col):
    err = only_error(tmp_path, f"state_spec(1, [[r_pos, {component}]]).\n")
    assert isinstance(err, DataError)
    assert err.message.startswith("the component ") and err.message.endswith(" has no type")
    assert err.pos.line == 1 and err.pos.column == col + len("[r_pos, ") - 1
    assert err.hint == "write it typed, for example [9, 14]:pos"


def test_actions(tmp_path):
    log = read(
        tmp_path,
        "action(move_forward, 32, [3:dist]).\naction(turn_left, 34, [90:angle]).\n"
        "action(grab, 36, [ball:obj]).\naction(wait, 38, []).\n",
    )
    assert [(a.name, a.time, a.params) for a in log.actions] == [
        ("move_forward", 32, (Value(Num(3), "dist"),)),
        ("turn_left", 34, (Value(Num(90), "angle"),)),
        ("grab", 36, (Value(Atom("ball"), "obj"),)),
        ("wait", 38, ()),
    ]
    assert all(a.episode == DEFAULT_EPISODE for a in log.actions)


def test_states_and_actions_in_one_file_and_pairing_lookup(tmp_path):
    log = read(
        tmp_path,
        "state_spec(31, [[x, 1:num]]).\naction(inc, 32, [1:num]).\nstate_spec(33, [[x, 2:num]]).\n"
        "state_spec(30, [[x, 0:num]]).\n",
    )
    assert [s.time for s in log.snapshots[DEFAULT_EPISODE]] == [30, 31, 33]  # sorted by time
    assert log.around(DEFAULT_EPISODE, 32) == (1, 2)
    assert log.around(DEFAULT_EPISODE, 31) == (1, 2)  # pre-state: latest with time <= t
    assert log.around(DEFAULT_EPISODE, 29) == (None, 0)
    assert log.around(DEFAULT_EPISODE, 40) == (2, None)


# -- features and keys -----------------------------------------------------------


def test_feature_ids_of_the_spec(tmp_path):
    log = read(
        tmp_path,
        "state_spec(31, [\n"
        "  [r_pos, [9, 14]:pos],\n"
        "  [obj_grab, [none]:obj, 0:bool],\n"
        "  [obj_pos, [obst]:obj, [13, 3]:pos],\n"
        "  [obj_seen, [obst]:obj, [13, 3]:pos, 1:bool]\n"
        "]).\n",
        keys={"obj_pos": 1, "obj_seen": 1},
    )
    assert the_features(log) == {
        fid("r_pos"): Value(pos(9, 14), "pos"),  # one component, no key
        fid("obj_grab/1"): Value(Atom("none"), "obj"),  # several non-key components
        fid("obj_grab/2"): Value(Num(0), "bool"),
        fid("obj_pos(obst)"): Value(pos(13, 3), "pos"),  # key obst
        fid("obj_seen(obst)/1"): Value(pos(13, 3), "pos"),  # both
        fid("obj_seen(obst)/2"): Value(Num(1), "bool"),
    }


def test_declared_key_of_two_components(tmp_path):
    log = read(tmp_path, "state_spec(1, [[cell, 1:num, 2:num, red], [cell, 1:num, 3:num, blue]]).\n", keys={"cell": 2})
    assert the_features(log) == {
        fid("cell(1, 2)"): Value(Atom("red"), "obj"),
        fid("cell(1, 3)"): Value(Atom("blue"), "obj"),
    }
    assert log.inferred_keys == ()


def test_key_inferred_from_a_repeated_name_applies_to_every_snapshot(tmp_path):
    log = read(
        tmp_path,
        "state_spec(1, [[obj_pos, [cup]:obj, [1, 2]:pos]]).\n"
        "state_spec(2, [[obj_pos, [cup]:obj, [1, 3]:pos], [obj_pos, ball, [4, 4]:pos], [r, 1]]).\n",
    )
    assert log.inferred_keys == ("obj_pos",)
    assert log.keys == {"obj_pos": 1}
    first, second = (log.features(s) for s in log.snapshots[DEFAULT_EPISODE])
    assert first == {fid("obj_pos(cup)"): Value(pos(1, 2), "pos")}  # keyed although it occurs once here
    assert set(second) == {fid("obj_pos(cup)"), fid("obj_pos(ball)"), fid("r")}


def test_no_key_without_declaration_or_repetition(tmp_path):
    log = read(tmp_path, "state_spec(1, [[obj_pos, [cup]:obj, [1, 2]:pos]]).\n")
    assert log.inferred_keys == () and log.keys == {}
    assert set(the_features(log)) == {fid("obj_pos/1"), fid("obj_pos/2")}


def test_key_inference_is_decided_over_the_whole_input(tmp_path):
    a = write(tmp_path, "a.pl", "state_spec(1, [[o, cup, 1:num]]).\n")
    b = write(tmp_path, "b.pl", "episode(e2).\nstate_spec(1, [[o, cup, 1:num], [o, box, 2:num]]).\n")
    log = read_logs([a, b], TYPES, {})
    assert log.inferred_keys == ("o",)
    assert set(log.features(log.snapshots[DEFAULT_EPISODE][0])) == {fid("o(cup)")}


def test_features_of_matches_the_cached_log_features(tmp_path):
    log = read(tmp_path, "state_spec(1, [[o, cup, 1:num], [o, box, 2:num]]).\n")
    snap = log.snapshots[DEFAULT_EPISODE][0]
    assert features_of(snap, log.keys) == log.features(snap) == log.features(snap)


# -- episodes --------------------------------------------------------------------


def test_episode_markers(tmp_path):
    log = read(
        tmp_path,
        "state_spec(1, [[x, 1]]).\nepisode(run1).\nstate_spec(1, [[x, 2]]).\naction(a, 1, []).\n"
        "episode(run2).\nstate_spec(1, [[x, 3]]).\n",
    )
    assert sorted(log.snapshots) == ["default", "run1", "run2"]
    assert [a.episode for a in log.actions] == ["run1"]
    assert the_features(log, episode="run2")[fid("x")] == Value(Num(3), "num")


def test_episodes_reset_per_file_and_file_order_does_not_matter(tmp_path):
    a = write(
        tmp_path,
        "a.pl",
        "episode(e1).\nstate_spec(1, [[x, 1]]).\nstate_spec(3, [[x, 2]]).\naction(inc, 2, [1:num]).\n",
    )
    b = write(tmp_path, "b.pl", "state_spec(1, [[x, 5]]).\naction(inc, 1, [1:num]).\nstate_spec(2, [[x, 6]]).\n")
    c = write(tmp_path, "c.pl", "episode(e1).\nstate_spec(5, [[x, 9]]).\n")
    logs = [read_logs(list(order), TYPES, {}) for order in itertools.permutations([a, b, c])]
    first = logs[0]
    # b.pl's facts are in episode default whatever comes before it
    assert [s.time for s in first.snapshots["default"]] == [1, 2]
    assert [s.time for s in first.snapshots["e1"]] == [1, 3, 5]
    for log in logs[1:]:
        assert log.snapshots == first.snapshots
        assert log.actions == first.actions
        assert (log.keys, log.inferred_keys) == (first.keys, first.inferred_keys)


def test_same_time_in_different_episodes_is_fine(tmp_path):
    log = read(tmp_path, "state_spec(1, [[x, 1]]).\nepisode(b).\nstate_spec(1, [[x, 2]]).\n")
    assert [len(v) for v in log.snapshots.values()] == [1, 1]


# -- consistency errors ------------------------------------------------------------


def test_duplicate_state_time_stamp_names_both_places(tmp_path):
    err = only_error(tmp_path, "state_spec(31, [[x, 1]]).\n\nstate_spec(31.0, [[x, 2]]).\n")
    assert isinstance(err, DataError)
    assert err.message == "a second state at time 31.0 in episode default"  # as the second one is written
    assert (err.pos.line, err.pos.column) == (3, 1)
    (related,) = err.related
    assert (related.pos.line, related.pos.column) == (1, 1) and related.message == "the first one is here"
    assert "episode(Id)" in err.hint
    text = format_error(err)
    assert ":3:1: error: a second state at time 31" in text and ":1:1: note: the first one is here" in text


def test_duplicate_time_stamp_across_files_in_the_default_episode(tmp_path):
    a = write(tmp_path, "a.pl", "state_spec(7, [[x, 1]]).\n")
    b = write(tmp_path, "b.pl", "state_spec(7, [[x, 1]]).\n")
    with pytest.raises(DataError) as info:
        read_logs([a, b], TYPES, {})
    assert {info.value.pos.file, info.value.related[0].pos.file} == {a, b}


def test_repeated_key_in_one_snapshot_without_declared_key(tmp_path):
    err = only_error(tmp_path, "state_spec(1, [\n  [o, cup, 1:num],\n  [o, box, 2:num],\n  [o, cup, 3:num]\n]).\n")
    assert err.message == "a second o entry with the same key in one snapshot"
    assert (err.pos.line, err.pos.column) == (4, 3)
    (related,) = err.related
    assert (related.pos.line, related.pos.column) == (2, 3)
    assert err.hint == "if more components identify one o entry, declare key(o, N). in the background knowledge"


def test_repeated_key_with_declared_key_has_no_key_hint(tmp_path):
    err = only_error(tmp_path, "state_spec(1, [[o, cup, 1:num], [o, cup, 2:num]]).\n", keys={"o": 1})
    assert err.message == "a second o entry with the same key in one snapshot"
    assert err.hint is None
    assert len(err.related) == 1


def test_repeated_unkeyed_name_with_identical_first_component(tmp_path):
    """Repeated with the same first component: the key is inferred, and the repeat is an error."""
    err = only_error(tmp_path, "state_spec(1, [[r_pos, [1, 2]:pos], [r_pos, [1, 2]:pos]]).\n")
    assert "second r_pos entry" in err.message and "key(r_pos, N)" in err.hint


def test_inconsistent_component_counts(tmp_path):
    err = only_error(tmp_path, "state_spec(1, [[w, 1:num]]).\nstate_spec(2, [[w, 1:num, 2:num]]).\n")
    assert err.message == "w has 2 components here but 1 elsewhere"
    assert (err.pos.line, err.pos.column) == (2, 16)
    assert err.related[0].pos.line == 1 and err.related[0].message == "first seen here"
    assert err.hint == "every entry of a name needs the same components"


def test_entry_shorter_than_its_key(tmp_path):
    err = only_error(tmp_path, "state_spec(1, [[cell, 1:num]]).\n", keys={"cell": 1})
    assert err.message == "cell is keyed by 1 component(s) but this entry has only 1"


def test_inconsistent_action_parameter_types(tmp_path):
    err = only_error(tmp_path, "action(go, 32, [3:dist]).\n\naction(go, 34, [left:obj]).\n")
    assert err.message == "go takes parameters (obj) here but (dist) elsewhere"
    assert (err.pos.line, err.pos.column) == (3, 1)
    assert (err.related[0].pos.line, err.related[0].pos.column) == (1, 1)
    assert err.hint == "an action must have the same number of parameters every time, and types with a common supertype"


def test_inconsistent_action_parameter_counts(tmp_path):
    err = only_error(tmp_path, "action(go, 32, [3:dist]).\naction(go, 34, []).\n")
    assert err.message == "go takes parameters (dist) here but (none) elsewhere" or err.message == (
        "go takes parameters (none) here but (dist) elsewhere"
    )
    assert {err.pos.line, err.related[0].pos.line} == {1, 2}


def test_aliases_count_as_the_same_parameter_type(tmp_path):
    log = read(tmp_path, "action(turn, 1, [90:angle]).\naction(turn, 2, [90:angl]).\n")
    assert {a.params[0].type for a in log.actions} == {"angle"}


def test_type_written_before_the_value(tmp_path):
    err = only_error(tmp_path, "state_spec(1, [[r_battery, num:5]]).\n")
    assert err.message == "the type comes after the value: num:5"
    assert (err.pos.line, err.pos.column) == (1, 28)
    assert err.hint == "write 5:num"


def test_unknown_type_suggests_the_closest(tmp_path):
    err = only_error(tmp_path, "action(go, 1, [3:dst]).\n")
    assert err.message == "unknown type 'dst'"
    assert (err.pos.line, err.pos.column) == (1, 18)  # at the type name
    assert err.hint.startswith("did you mean 'dist'? known types: angl, angle, bool, dist, num")


def test_a_class_is_not_a_value_type(tmp_path):
    err = only_error(tmp_path, "state_spec(1, [[x, 3:arith]]).\n")
    assert err.message == "'arith' is a class of types, not a type"
    assert err.hint == "give the value one of its types: dist, num, pos"


def test_invalid_values_are_located(tmp_path):
    errors = errors_of(tmp_path, "state_spec(1, [[p, [1, 2, 3]:pos], [b, 2:bool], [n, x:num]]).\n")
    assert [e.message for e in errors] == [
        "a pos value is a list of 2 (num, num): [1, 2, 3]:pos",
        "a bool value must be 0 or 1: 2:bool",
        "a num value must be a number: x:num",
    ]
    assert all(e.pos.line == 1 for e in errors)


@pytest.mark.parametrize(
    "text, message",
    [
        ("foo(1).\n", "unexpected fact foo/1 in a log file"),
        ("state_spec(x, [[a, 1]]).\n", "the time stamp of a state must be a number, not x"),
        ("action(go, t, []).\n", "the time stamp of an action must be a number, not t"),
        ("action(Go, 1, []).\n", "an action name must be an atom, not Go"),
        ("action(go, 1, 3:dist).\n", "the parameters of an action must be a list"),
        ("state_spec(1, x).\n", "the entries of a state must be a list"),
        ("state_spec(1, [[a]]).\n", "a state entry is [Name, Value:type, ...], not [a]"),
        ("state_spec(1, [r_pos]).\n", "a state entry is [Name, Value:type, ...], not r_pos"),
        ("state_spec(1, [[x, 1:F]]).\n", "a type must be an atom, not F"),
    ],
)
def test_malformed_facts(tmp_path, text, message):
    err = only_error(tmp_path, text)
    assert err.message == message
    assert err.pos is not None and err.pos.line == 1


def test_directives_are_ignored(tmp_path):
    log = read(tmp_path, ":- discontiguous(state_spec/2).\nstate_spec(1, [[x, 1]]).\n")
    assert len(log.snapshots[DEFAULT_EPISODE]) == 1


def test_every_problem_is_reported_together(tmp_path):
    errors = errors_of(
        tmp_path,
        "state_spec(1, [[x, 1:dst]]).\n"  # unknown type
        "state_spec(2, [[y, num:5]]).\n"  # type before value
        "action(go, 1, [1:num]).\naction(go, 2, [a:obj]).\n"  # parameter types
        "state_spec(3, [[z, 1]]).\nstate_spec(3, [[z, 2]]).\n"  # duplicate time
        "p(a\n",  # syntax
    )
    assert [e.pos.line for e in errors] == [7, 1, 2, 6, 4] or sorted(e.pos.line for e in errors) == [1, 2, 4, 6, 7]
    assert len(errors) == 5
    assert any(isinstance(e, ParseError) for e in errors)


def test_unreadable_files_are_errors_with_the_file_name(tmp_path):
    missing = str(tmp_path / "missing.pl")
    with pytest.raises(EvoltError) as info:
        read_logs([missing, str(tmp_path)], TYPES, {})
    errors = flatten(info.value)
    assert [(e.message, str(e.pos)) for e in errors] == [
        ("no such file", missing),
        ("is a directory, not a file", str(tmp_path)),
    ]
    assert isinstance(info.value, ErrorList)


# -- the shipped examples ----------------------------------------------------------


@pytest.mark.parametrize("example", ["robot", "robot-noisy", "blocked"])
def test_shipped_examples_read_cleanly(example):
    bk = load_bk([str(REPO / "bk" / "robot.pl")])
    keys = {name: n for name, (n, _) in bk.keys.items()}
    folder = REPO / "data" / example
    log = read_logs([str(folder / "states.pl"), str(folder / "actions.pl")], bk.types, keys)
    assert log.keys["obj_pos"] == 1
    snaps = log.snapshots[DEFAULT_EPISODE]
    assert len(snaps) >= 5 and len(log.actions) >= 5
    feats = log.features(snaps[0])
    assert {fid("r_pos"), fid("obj_grab/1"), fid("obj_grab/2")} <= set(feats)
    assert any(str(f).startswith("Struct(name='obj_pos'") for f in feats)
    reversed_log = read_logs([str(folder / "actions.pl"), str(folder / "states.pl")], bk.types, keys)
    assert reversed_log.snapshots == log.snapshots and reversed_log.actions == log.actions


def test_theory_file_given_as_log_is_one_error_per_file(tmp_path):
    from evolt_cli.errors import flatten

    root = Path(__file__).resolve().parent.parent
    with pytest.raises(EvoltError) as info:
        read_logs([str(root / "data/robot/expected.pl"), str(root / "data/robot/states.pl")], TYPES, {})
    errors = flatten(info.value)
    assert len(errors) == 1
    assert errors[0].message.startswith("this looks like a theory file, not a log (")
    assert "evolt diff" in errors[0].hint


def test_repeated_unknown_facts_are_counted_not_repeated(tmp_path):
    from evolt_cli.errors import flatten

    log = tmp_path / "log.pl"
    log.write_text("foo(1).\nfoo(2).\nbar.\nfoo(3).\n")
    with pytest.raises(EvoltError) as info:
        read_logs([str(log)], TYPES, {})
    messages = [e.message for e in flatten(info.value)]
    assert messages == ["unexpected fact foo/1 in a log file (3 such facts in this file)", "unexpected fact bar/0 in a log file"]


# -- issue 10 #7, issue 11: key types, a file given twice -------------------


def test_keys_that_differ_only_in_type_are_an_error_naming_both(tmp_path):
    """Decision: an error, since both entries would be the one feature s(1)."""
    error = only_error(tmp_path, "state_spec(1, [[s, 1:num, 5:num], [s, 1:dist, 7:num]]).\n", {"s": 1})
    assert "num in the first and dist here" in error.message and "s(1)" in error.message
    assert (error.pos.line, error.pos.column) == (1, 35)
    assert error.related[0].pos.column == 16


def test_keys_of_different_values_and_the_same_type_stay_apart(tmp_path):
    log = read(tmp_path, "state_spec(1, [[s, 1:num, 5:num], [s, 2:num, 7:num]]).\n", {"s": 1})
    assert set(the_features(log)) == {fid("s(1)"), fid("s(2)")}


def test_the_same_file_given_twice_is_one_error(tmp_path):
    path = write(tmp_path, "states.pl", "".join(f"state_spec({t}, [[x, {t}]]).\n" for t in range(20)))
    other = str(Path(path).parent / "." / "states.pl")
    for files in ([path, path], [path, other]):
        with pytest.raises(EvoltError) as info:
            read_logs(files, TYPES, {})
        errors = flatten(info.value)
        assert len(errors) == 1, [format_error(e) for e in errors]
        assert errors[0].message.startswith("states.pl is given twice") and errors[0].pos.file == files[1]
