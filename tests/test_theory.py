"""Theory files (docs/theories.md): exact layout, canonical order, constants, reader errors, round trip."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from evolt_cli.errors import DataError, EvoltError, ParseError
from evolt_cli.syntax.parser import parse_text
from evolt_cli.syntax.terms import Atom, Num, Struct, Term, Var, mklist
from evolt_cli.theory import test_text as condition_text
from evolt_cli.theory import (
    ActionTheory,
    Candidate,
    Theory,
    candidate_text,
    canonical,
    constant_value,
    feature_text,
    format_constant,
    format_header_number,
    read_header,
    read_theory,
    read_theory_file,
    to_json,
    to_prolog,
)


def T(text: str) -> Term:
    return parse_text(text + ".")[0]


def features(*texts: str) -> tuple[Term, ...]:
    return tuple(T(t) for t in texts)


TRAVEL_X = Candidate(T("travel_x([X1, Y]:pos, P1:dist, [X2, Y]:pos)"), (("C", 2.0000000001),))
ROTATED = Candidate(T("rotated_by(A:angle, P1:angle, B:angle)"), ())

MOVE = ActionTheory(
    "move_forward",
    ("dist",),
    ((T("r_pos"), (TRAVEL_X,)),),
    12,
    12,
    features("r_orient", "obj_pos(obst)", "obj_num", "obj_grab/2", "obj_grab/1"),
    features("r_pos"),
)
SPEC_THEORY = Theory(
    (MOVE,),
    ("data/robot/states.pl", "data/robot/actions.pl"),
    ("bk/std.pl", "bk/robot.pl"),
)

SPEC_TEXT = """\
% EVOLT theory. Do not edit: regenerate with `evolt learn`.
% inputs: data/robot/states.pl data/robot/actions.pl; bk: bk/std.pl bk/robot.pl
% refine: intersect; atol: 1e-09; rtol: 1e-09; max-steps: 100000
:- discontiguous((action_theory/3, action_observed/3, action_preserves/2, action_changes/2)).
action_theory(move_forward, [P1:dist], relation_is([
    [r_pos, [where(travel_x([_X1, Y]:pos, P1:dist, [_X2, Y]:pos), ['C' = 2])]]
])).
action_observed(move_forward, 12, 12).
action_preserves(move_forward, [obj_grab/1, obj_grab/2, obj_num, obj_pos(obst), r_orient]).
action_changes(move_forward, [r_pos]).
"""

GRAB = ActionTheory(
    "grab",
    ("obj",),
    (
        (T("obj_grab/1"), (Candidate(T("obj_set_to(_:obj, P1:obj, P1:obj)"), ()), Candidate(T("acquired(none:obj, O:obj)"), ()))),
        (T("r_orient"), (ROTATED,)),
    ),
    5,
    6,
    features("r_pos"),
    features("obj_grab/1", "r_orient"),
    features("obj_pos(ball)"),
    features("obj_pos(cup)", "obj_pos(box)"),
    ((T("r_orient"), 2, 5), (T("obj_grab/1"), 5, 5)),
)
WAIT = ActionTheory("wait", (), (), 3, 3, features("r_pos", "obj_num"), ())

CHANGED_THEORY = Theory((WAIT, GRAB), ("a.pl",), ("bk/std.pl",), "changed", 1e-06, 0.0, 0.75)

CHANGED_TEXT = """\
% EVOLT theory. Do not edit: regenerate with `evolt learn`.
% inputs: a.pl; bk: bk/std.pl
% refine: changed; atol: 1e-06; rtol: 0.0; min-support: 0.75; max-steps: 100000
:- discontiguous((action_theory/3, action_observed/3, action_preserves/2, action_changes/2, action_adds/2, action_deletes/2, effect_support/4)).
action_theory(grab, [P1:obj], relation_is([
    [obj_grab/1, [acquired(none:obj, _O:obj), obj_set_to(_:obj, P1:obj, P1:obj)]],
    [r_orient, [rotated_by(_A:angle, P1:angle, _B:angle)]]
])).
action_observed(grab, 5, 6).
action_preserves(grab, [r_pos]).
action_changes(grab, [obj_grab/1, r_orient]).
action_adds(grab, [obj_pos(ball)]).
action_deletes(grab, [obj_pos(box), obj_pos(cup)]).
effect_support(grab, obj_grab/1, 5, 5).
effect_support(grab, r_orient, 2, 5).

action_theory(wait, [], relation_is([])).
action_observed(wait, 3, 3).
action_preserves(wait, [obj_num, r_pos]).
action_changes(wait, []).
"""


# -- the exact layout --------------------------------------------------------


def test_spec_example_byte_for_byte():
    assert to_prolog(SPEC_THEORY) == SPEC_TEXT


def test_changed_layout_with_adds_deletes_support_and_min_support():
    assert to_prolog(CHANGED_THEORY) == CHANGED_TEXT


def test_intersect_header_has_no_min_support():
    assert "min-support" not in to_prolog(SPEC_THEORY)


def test_empty_theory_is_just_the_header():
    text = to_prolog(Theory(()))
    assert text == (
        "% EVOLT theory. Do not edit: regenerate with `evolt learn`.\n"
        "% inputs:; bk:\n"
        "% refine: intersect; atol: 1e-09; rtol: 1e-09; max-steps: 100000\n"
    )
    assert read_theory(text) == Theory(())


def test_candidates_features_and_actions_are_sorted():
    relations = (
        (T("r_pos"), (Candidate(T("b(X:pos, Y:pos)"), ()), Candidate(T("a(X:pos, Y:pos)"), ()))),
        (T("obj_num"), (Candidate(T("incremented(X:num, Y:num)"), ()),)),
    )
    zed = ActionTheory("zed", (), relations, 1, 1, (), ())
    text = to_prolog(Theory((zed, WAIT)))
    assert text.index("action_theory(wait") < text.index("action_theory(zed")
    assert "    [obj_num, [incremented(X:num, Y:num)]],\n    [r_pos, [a(X:pos, Y:pos), b(X:pos, Y:pos)]]\n" in text


def test_output_does_not_depend_on_input_order():
    def reverse(action: ActionTheory) -> ActionTheory:
        return ActionTheory(
            action.name,
            action.params,
            tuple((f, tuple(reversed(c))) for f, c in reversed(action.relations)),
            action.used,
            action.seen,
            tuple(reversed(action.preserves)),
            tuple(reversed(action.changes)),
            tuple(reversed(action.adds)),
            tuple(reversed(action.deletes)),
            tuple(reversed(action.support)),
        )

    shuffled = Theory(tuple(reverse(a) for a in reversed(CHANGED_THEORY.actions)), *[
        getattr(CHANGED_THEORY, f) for f in ("inputs", "bk", "refine", "atol", "rtol", "min_support")
    ])
    assert to_prolog(shuffled) == CHANGED_TEXT
    assert to_json(shuffled) == to_json(CHANGED_THEORY)


def test_quoted_names_and_several_constants_sorted_by_name():
    cand = Candidate(T("shifted([X1, Y1]:pos, [X2, Y2]:pos)"), (("CY", -0.5), ("CX", 2 / 3)))
    action = ActionTheory("Move It", ("dist", "angle"), ((T("r_pos"), (cand,)),), 1, 2, (), features("r_pos"))
    text = to_prolog(Theory((action,)))
    # every variable occurs once in the clause: written _Name (no singleton warning in SWI-Prolog)
    assert "action_theory('Move It', [_P1:dist, _P2:angle], relation_is([\n" in text
    assert "where(shifted([_X1, _Y1]:pos, [_X2, _Y2]:pos), ['CX' = 0.666666667, 'CY' = -0.5])" in text
    assert read_theory(text) == canonical(Theory((action,)))


def test_feature_ids_print_without_spaces_around_slash():
    assert feature_text(T("obj_grab/1")) == "obj_grab/1"
    assert feature_text(T("obj_pos(obst)/2")) == "obj_pos(obst)/2"
    assert feature_text(T("obj_pos(obst)")) == "obj_pos(obst)"
    assert feature_text(T("'my feature'")) == "'my feature'"


def test_output_consults_in_swi_prolog(tmp_path):
    if shutil.which("swipl") is None:
        pytest.skip("SWI-Prolog is not installed")
    for i, text in enumerate((SPEC_TEXT, CHANGED_TEXT)):
        path = tmp_path / f"t{i}.pl"
        path.write_text(text)
        goal = f"consult('{path}'), action_observed(A, U, S), write(A-U-S), nl, halt"
        run = subprocess.run(["swipl", "-q", "-g", goal, "-t", "halt(1)"], capture_output=True, text=True, timeout=60)
        assert run.returncode == 0, run.stderr
        assert run.stderr == "", run.stderr  # not even a warning


# -- numbers -----------------------------------------------------------------


@pytest.mark.parametrize(
    "value, atol, rtol, text",
    [
        (2, 1e-9, 1e-9, "2"),
        (2.0, 1e-9, 1e-9, "2"),
        (2.0000000001, 1e-9, 1e-9, "2"),
        (-3.0000000004, 1e-9, 1e-9, "-3"),
        (2 / 3, 1e-9, 1e-9, "0.666666667"),
        (-2 / 3, 1e-9, 1e-9, "-0.666666667"),
        (0.1 + 0.2, 1e-9, 1e-9, "0.3"),
        (0.25, 0.0, 0.0, "0.25"),
        (1 / 3, 1e-3, 0.0, "0.333"),
        (3.2e-7, 1e-12, 1e-12, "3.2e-7"),
        (1.5e-10, 1e-9, 1e-9, "0"),
        (123456.789, 0.0, 0.0, "123456.789"),
        (2.5e20, 1e-9, 1e-9, "250000000000000000000"),
        (1e15 + 0.5, 0.0, 0.0, "1000000000000000.5"),
        (2 / 3, 0.0, 0.0, "0.6666666666666666"),
    ],
)
def test_format_constant(value, atol, rtol, text):
    assert format_constant(value, atol, rtol) == text


def test_format_constant_refuses_non_finite_values():
    with pytest.raises(ValueError):
        format_constant(float("nan"))
    with pytest.raises(ValueError):
        format_constant(float("inf"))


@given(st.floats(allow_nan=False, allow_infinity=False, min_value=-1e12, max_value=1e12), st.sampled_from([0.0, 1e-9, 1e-6, 1e-3]))
def test_constant_value_is_within_tolerance_and_never_longer_than_repr(value, atol):
    result = constant_value(value, atol, atol)
    assert abs(result - value) <= atol + atol * abs(value)
    assert len(format_constant(value, atol, atol).lstrip("-")) <= len(repr(value).lstrip("-")) + 2


def test_header_numbers_are_python_repr():
    assert [format_header_number(x) for x in (1e-9, 1e-6, 0.001, 2.5e-7, 1.0, 0)] == [
        "1e-09", "1e-06", "0.001", "2.5e-07", "1.0", "0.0"
    ]


# -- JSON --------------------------------------------------------------------


def test_json_has_the_same_content():
    doc = json.loads(to_json(CHANGED_THEORY))
    assert doc["format"] == "evolt-theory" and doc["version"] == 1
    assert (doc["refine"], doc["atol"], doc["rtol"], doc["min_support"]) == ("changed", 1e-06, 0.0, 0.75)
    assert [a["name"] for a in doc["actions"]] == ["grab", "wait"]
    grab = doc["actions"][0]
    assert grab["relations"][0] == {
        "feature": "obj_grab/1",
        "candidates": [
            {"head": "acquired(none:obj, O:obj)", "constants": {}, "bindings": {}},
            {"head": "obj_set_to(_:obj, P1:obj, P1:obj)", "constants": {}, "bindings": {}},
        ],
    }
    assert grab["deletes"] == ["obj_pos(box)", "obj_pos(cup)"]
    assert grab["support"] == [
        {"feature": "obj_grab/1", "changed": 5, "used": 5},
        {"feature": "r_orient", "changed": 2, "used": 5},
    ]
    assert doc["actions"][1]["adds"] == []


def test_json_constants_are_canonical_numbers():
    doc = json.loads(to_json(SPEC_THEORY))
    (cand,) = doc["actions"][0]["relations"][0]["candidates"]
    assert cand["constants"] == {"C": 2} and isinstance(cand["constants"]["C"], int)


def test_json_is_sorted_indented_and_ends_in_a_newline():
    text = to_json(SPEC_THEORY)
    assert text.endswith("}\n")
    assert text == json.dumps(json.loads(text), sort_keys=True, indent=2) + "\n"


# -- reading -----------------------------------------------------------------


def test_read_back_equals_the_canonical_model():
    assert read_theory(SPEC_TEXT) == canonical(SPEC_THEORY)
    assert read_theory(CHANGED_TEXT) == canonical(CHANGED_THEORY)
    assert to_prolog(read_theory(CHANGED_TEXT)) == CHANGED_TEXT


def test_canonical_rounds_constants_and_normalises_anonymous_variables():
    (pair,) = canonical(SPEC_THEORY).actions[0].relations
    assert pair[1][0].constants == (("C", 2),)
    head = canonical(CHANGED_THEORY).actions[0].relations[0][1][1].head
    assert head.args[0].args[0] == Var("_")


def test_read_ignores_layout_comments_and_order():
    scrambled = """
    /* hand-reordered */
    action_changes(move_forward, [r_pos]).   % changed
    action_preserves(move_forward,
        [r_orient, obj_pos(obst), obj_num, obj_grab/2, obj_grab/1]).
    action_observed(move_forward, 12, 12).
    action_theory(move_forward, [P1:dist], relation_is([[r_pos,
        [where(travel_x([X1, Y]:pos, P1:dist, [X2, Y]:pos), ['C' = 2.0])]]])).
    """
    theory = read_theory(scrambled)
    assert (theory.refine, theory.atol, theory.rtol, theory.min_support) == ("intersect", 1e-9, 1e-9, 1.0)
    assert theory.inputs == () and theory.bk == ()
    assert theory.actions == read_theory(SPEC_TEXT).actions


def test_header_settings_are_read():
    header = read_header(CHANGED_TEXT)
    assert (header.inputs, header.bk, header.refine, header.atol, header.rtol, header.min_support) == (
        ("a.pl",), ("bk/std.pl",), "changed", 1e-06, 0.0, 0.75
    )


def test_paths_with_spaces_quotes_and_semicolons_round_trip():
    odd = ("my logs/day 1.pl", "it's.pl", "a;b.pl", "back\\slash.pl", "tab\there.pl", "line\nbreak.pl")
    theory = Theory((WAIT,), odd, ("bk/std.pl", "x y.pl"))
    text = to_prolog(theory)
    assert "% inputs: 'my logs/day 1.pl' 'it\\'s.pl' 'a;b.pl'" in text
    assert read_theory(text) == canonical(theory)


def test_read_theory_file_and_missing_file(tmp_path):
    path = tmp_path / "theory.pl"
    path.write_text(CHANGED_TEXT)
    assert read_theory_file(path) == canonical(CHANGED_THEORY)
    assert read_theory_file(str(path)) == canonical(CHANGED_THEORY)
    assert read_theory(Path(path)) == canonical(CHANGED_THEORY)
    with pytest.raises(ParseError) as info:
        read_theory_file(tmp_path / "missing.pl")
    assert info.value.pos.file.endswith("missing.pl")


def test_syntax_errors_keep_their_position():
    with pytest.raises(EvoltError) as info:
        read_theory("action_observed(a, 1, 1\n", "t.pl")
    assert info.value.pos.file == "t.pl" and info.value.pos.line == 1


def test_a_relation_called_where_is_not_mistaken_for_constants():
    cand = Candidate(T("where(X:num, Y:num)"), ())
    wrapped = Candidate(T("where(X:num, Y:num)"), (("C", 1),))
    action = ActionTheory("a", (), ((T("f"), (cand, wrapped)),), 1, 1, (), features("f"))
    assert read_theory(to_prolog(Theory((action,)))) == canonical(Theory((action,)))


BAD = [
    ("foo(bar).", 1, 1, "unknown fact foo/1", "regenerate"),
    ("action(move, 32, [3:dist]).", 1, 1, "unknown fact action/3", "looks like a log file"),
    ("action_observed(a, 1, 1) :- true.", 1, 1, "only facts", "regenerate"),
    (":- dynamic(foo/1).", 1, 4, "only facts", None),
    ("action_theory(a, [], relation_is([])).\naction_observed(a, -1, 1).", 2, 20, "Used must be an integer", "action_observed(Name, Used, Seen)"),
    ("action_theory(a, [], relation_is([])).\naction_observed(a, 1, 1.0).", 2, 23, "Seen must be an integer", None),
    ("action_theory(a, [], foo).\naction_observed(a, 1, 1).", 1, 22, "relation_is", "relation_is([[Feature"),
    ("action_theory(a, [x], relation_is([])).", 1, 19, "Pi:type", None),
    ("action_theory(a, [], relation_is([[f]])).", 1, 35, "[Feature, [Candidate", None),
    ("action_theory(a, [], relation_is([[f, [3]]])).", 1, 40, "candidate must be", None),
    ("action_theory(a, [], relation_is([[f, [where(g(X:num, Y:num), ['C' = f(_)])]]])).", 1, 64, "'Name' = Number", None),
    ("action_theory(a, [], relation_is([[f, [g(X:num), g(X:num)]]])).", 1, 50, "listed twice", None),
    ("action_theory(a, [], relation_is([[X, [g(X:num)]]])).", 1, 36, "feature id", None),
    ("action_theory(a, [], relation_is([])).\naction_observed(a, 1, 1).\naction_changes(a, [r, r]).", 3, 23, "listed twice", None),
    ("action_theory(a, [], relation_is([])).\naction_observed(a, 1, 1).\naction_changes(a, r).", 3, 19, "proper list", None),
    ("action_theory(a, [], relation_is([])).\naction_theory(a, [], relation_is([])).", 2, 1, "a second action_theory/3", "keep one"),
    ("action_observed(b, 1, 1).", 1, 1, "no action_theory/3", "add action_theory(b"),
    ("action_theory(a, [], relation_is([])).", 1, 1, "no action_observed/3", "add action_observed(a"),
    ("action_theory(\"a\", [], relation_is([])).", 1, 15, "action name must be an atom", None),
    ("action_theory(a, [], relation_is([])).\naction_observed(a, 1, 1).\neffect_support(a, f, 1, 1).\neffect_support(a, f, 2, 2).", 4, 1, "a second effect_support/4", None),
    ("% refine: merge; atol: 1e-09; rtol: 1e-09\n", 1, 1, "unknown refine mode", "intersect"),
    ("% refine: changed; atol: tiny; rtol: 1e-09\n", 1, 1, "atol", None),
    ("% refine: changed atol 1\n", 1, 1, "malformed 'refine' header", None),
]


@pytest.mark.parametrize("text, line, column, message, hint", BAD)
def test_malformed_theories_are_located_data_errors(text, line, column, message, hint):
    try:
        read_theory(text, "bad.pl")
    except DataError as err:
        assert message in err.message
        assert (err.pos.file, err.pos.line, err.pos.column) == ("bad.pl", line, column)
        if hint is not None:
            assert hint in (err.hint or "")
        assert err.hint
    except ParseError as err:  # a string literal may not even parse
        assert "name must be an atom" in message, err
    else:
        pytest.fail("no error")


def test_duplicates_name_the_first_place():
    text = "action_theory(a, [], relation_is([])).\naction_observed(a, 1, 1).\naction_observed(a, 2, 2)."
    with pytest.raises(DataError) as info:
        read_theory(text, "d.pl")
    assert info.value.pos.line == 3 and info.value.related[0].pos.line == 2


# -- round trip over generated theories ----------------------------------------

names = st.from_regex(r"[a-z][a-z0-9_]{0,6}", fullmatch=True)
quoted_names = st.sampled_from(["Huey", "a b", "it's", "mod", "[]x", "ça"])
atom_names = st.one_of(names, quoted_names)
types = st.sampled_from(["num", "dist", "angle", "pos", "obj", "bool", "my type"])
var_names = st.sampled_from(["X", "Y", "X1", "X2", "A", "_", "_Tmp", "Z"])


@st.composite
def feature_ids(draw) -> Term:
    base: Term = Atom(draw(names))
    if draw(st.booleans()):
        key = draw(st.one_of(names.map(Atom), st.integers(-5, 50).map(Num)))
        base = Struct(draw(names), (key,))
    if draw(st.booleans()):
        base = Struct("/", (base, Num(draw(st.integers(1, 4)))))
    return base


@st.composite
def typed_args(draw, param_types: tuple[str, ...]) -> Term:
    kind = draw(st.integers(0, 3 if not param_types else 4))
    if kind == 0:
        value: Term = Var(draw(var_names))
    elif kind == 1:
        value = mklist([Var(draw(var_names)), Var(draw(var_names))])
    elif kind == 2:
        value = Num(draw(st.one_of(st.integers(-3, 3), st.sampled_from([0.5, -2.25]))))
    elif kind == 3:
        value = Atom(draw(names))
    else:
        i = draw(st.integers(1, len(param_types)))
        return Struct(":", (Var(f"P{i}"), Atom(param_types[i - 1])))
    return Struct(":", (value, Atom(draw(types))))


constant_values = st.one_of(
    st.integers(-10**6, 10**6),
    st.floats(allow_nan=False, allow_infinity=False, min_value=-1e9, max_value=1e9),
    st.floats(allow_nan=False, allow_infinity=False, min_value=-1e-3, max_value=1e-3),
)


@st.composite
def candidates(draw, param_types: tuple[str, ...]) -> Candidate:
    arity = draw(st.integers(2, 3))
    head = Struct(draw(names), tuple(draw(typed_args(param_types)) for _ in range(arity)))
    constant_names = draw(st.lists(st.sampled_from(["C", "CX", "CY", "D", "K"]), unique=True, max_size=3))
    return Candidate(head, tuple((n, draw(constant_values)) for n in constant_names))


def unique_by(items, key):
    seen, out = set(), []
    for item in items:
        if key(item) not in seen:
            seen.add(key(item))
            out.append(item)
    return tuple(out)


@st.composite
def action_theories(draw, name: str, canon) -> ActionTheory:
    params = tuple(draw(st.lists(types, max_size=3)))
    feats = lambda: unique_by(draw(st.lists(feature_ids(), max_size=4)), feature_text)  # noqa: E731
    relations = []
    for feature in feats():
        cands = draw(st.lists(candidates(params), min_size=1, max_size=3))
        relations.append((feature, unique_by(cands, lambda c: candidate_text(canon(c)))))
    support = tuple((f, draw(st.integers(0, 9)), draw(st.integers(0, 9))) for f in feats())
    used = draw(st.integers(0, 100))
    when = tuple((f, unique_by(draw(st.lists(condition_tests(), max_size=3)), condition_text)) for f in feats())
    requires = unique_by(draw(st.lists(condition_tests(), max_size=3)), condition_text)
    return ActionTheory(
        name, params, tuple(relations), used, used + draw(st.integers(0, 5)), feats(), feats(), feats(), feats(), support,
        when, requires,
    )  # fmt: skip


@st.composite
def condition_tests(draw) -> Term:
    """A condition's test (docs/theories.md#conditions): a comparison, a presence test or a negation."""
    feature = draw(feature_ids())
    kind = draw(st.integers(0, 2))
    if kind == 0:
        op = draw(st.sampled_from(["=", "\\=", ">=", "=<", "<", ">"]))
        value = draw(st.one_of(names.map(Atom), st.integers(-5, 50).map(Num), st.just(Struct("param", (Num(1),)))))
        return Struct(op, (feature, value))
    if kind == 1:
        return Struct("present", (feature,))
    return Struct("\\+", (Struct(draw(names), (feature,)),))


paths = st.text(st.characters(codec="utf-8", exclude_categories=("Cs",)), min_size=1, max_size=12)


@st.composite
def theories(draw) -> Theory:
    refine = draw(st.sampled_from(["intersect", "changed"]))
    atol = draw(st.sampled_from([0.0, 1e-9, 1e-6, 0.001]))
    rtol = draw(st.sampled_from([0.0, 1e-9, 1e-4]))
    min_support = draw(st.sampled_from([1.0, 0.5, 0.8])) if refine == "changed" else 1.0
    probe = Theory((), refine=refine, atol=atol, rtol=rtol)

    def canon(c: Candidate) -> Candidate:
        action = ActionTheory("x", (), ((Atom("f"), (c,)),), 0, 0)
        return canonical(Theory((action,), atol=probe.atol, rtol=probe.rtol)).actions[0].relations[0][1][0]

    action_names = draw(st.lists(atom_names, unique=True, max_size=3))
    actions = tuple(draw(action_theories(n, canon)) for n in action_names)
    return Theory(
        actions, tuple(draw(st.lists(paths, max_size=3))), tuple(draw(st.lists(paths, max_size=2))),
        refine, atol, rtol, min_support, draw(st.sampled_from([100000, 1, 5000])),
        draw(st.sampled_from([None, 0, 3])),
    )


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(theories())
def test_round_trip(theory):
    assert read_theory(to_prolog(theory)) == canonical(theory)


def stable(theory: Theory) -> Theory:
    """Round constants until rounding changes nothing more (it always ends: digits only decrease)."""
    while (again := canonical(theory)) != theory:
        theory = again
    return theory


def has_duplicate_candidates(theory: Theory) -> bool:
    texts = [[candidate_text(c) for c in cands] for a in theory.actions for _, cands in a.relations]
    return any(len(set(t)) != len(t) for t in texts)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(theories())
def test_canonical_theories_round_trip_exactly(theory):
    theory = stable(theory)
    assume(not has_duplicate_candidates(theory))
    text = to_prolog(theory)
    back = read_theory(text)
    assert back == theory
    assert to_prolog(back) == text
    assert to_json(back) == to_json(theory)
