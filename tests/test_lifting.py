"""Lifted feature ids (docs/logs.md#features-named-by-an-actions-parameters-lifted-ids): the function, and what it does to learning and testing."""

from __future__ import annotations

import itertools
import re
from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

from evolt_cli.cli import main
from evolt_cli.tasks.explain import explain_action
from evolt_cli.tasks.learn import LearnOptions, learn
from evolt_cli.tasks.tester import TheoryTestOptions, check_theory
from evolt_cli.knowledge.types import Value
from evolt_cli.pipeline.lifting import is_lifted, lift, param_term, shape
from evolt_cli.syntax.terms import Atom, Num, Struct
from evolt_cli.theory import Theory, candidate_text, feature_text, from_json, read_theory, read_theory_file, to_json, to_prolog

from golden import ROOT, goldens
from values import fid

ROBOT = ["data/robot/states.pl", "data/robot/actions.pl"]
ROBOT_BK = ["bk/robot.pl"]
LOGISTICS = ["data/logistics/states.pl", "data/logistics/actions.pl"]
LOGISTICS_BK = ["data/logistics/domain.pl"]


pytestmark = pytest.mark.usefixtures("at_root")  # conftest.py: run from the repository root



def obj(name: str) -> Value:
    return Value(Atom(name), "obj")


def texts(mapping) -> dict[str, object]:
    return {feature_text(f): v for f, v in mapping.items()}


# -- the function ----------------------------------------------------------------------


def test_a_feature_keyed_by_a_parameter_is_named_by_its_position():
    state = {fid("obj_pos(ball)"): 1, fid("obj_pos(cup)"): 2, fid("r_pos"): 3}
    assert texts(lift(state, [obj("ball")])) == {"obj_pos(param(1))": 1, "obj_pos(cup)": 2, "r_pos": 3}
    assert texts(lift(state, [obj("cup")])) == {"obj_pos(ball)": 1, "obj_pos(param(1))": 2, "r_pos": 3}
    assert texts(state) == {"obj_pos(ball)": 1, "obj_pos(cup)": 2, "r_pos": 3}  # the input is not changed


def test_a_repeated_parameter_value_gives_one_lifted_id_per_position():
    state = {fid("at(a)"): 1, fid("road(a, a)"): 0}
    got = texts(lift(state, [obj("a"), obj("a")]))
    assert got == {
        "at(param(1))": 1, "at(param(2))": 1,
        "road(param(1), param(1))": 0, "road(param(1), param(2))": 0,
        "road(param(2), param(1))": 0, "road(param(2), param(2))": 0,
    }  # fmt: skip


def test_only_atom_valued_parameters_lift():
    state = {fid("cell(3)"): 1, fid("obj_pos(ball)"): 2}
    params = [Value(Num(3), "num"), Value(Atom("ball"), "obj")]
    assert texts(lift(state, params)) == {"cell(3)": 1, "obj_pos(param(2))": 2}
    numeric = [Value(Num(3), "num")]
    assert lift(state, numeric) is state  # nothing to lift: the very same map
    assert lift(state, []) is state


def test_a_key_only_partly_made_of_parameters_is_not_liftable():
    state = {fid("distance(l1, l2)"): 3.0, fid("distance(l1, l4)"): 9.0, fid("at(t1, l1)"): 1}
    got = texts(lift(state, [obj("t1"), obj("l1"), obj("l2")]))
    assert got == {"distance(param(2), param(3))": 3.0, "distance(l1, l4)": 9.0, "at(param(1), param(2))": 1}


def test_numbered_components_keep_their_number():
    state = {fid("obj_grab/1"): "none", fid("gripper(left)/2"): 0, fid("gripper(left)/1"): 5}
    got = texts(lift(state, [obj("left")]))
    assert got == {"obj_grab/1": "none", "gripper(param(1))/2": 0, "gripper(param(1))/1": 5}


def test_lifted_ids_are_recognised_and_keep_the_shape_of_the_plain_ones():
    lifted = fid("at(param(1), param(2))/2")
    assert is_lifted(lifted) and not is_lifted(fid("at(t1, l1)/2")) and not is_lifted(fid("r_pos"))
    assert shape(lifted) == shape(fid("at(t1, l1)/2")) != shape(fid("at(t1)/2"))
    assert lifted == Struct("/", (Struct("at", (param_term(1), param_term(2))), Num(2)))


atoms = st.sampled_from(["a", "b", "c"])
keys = st.lists(st.one_of(atoms.map(Atom), st.integers(0, 2).map(Num)), min_size=0, max_size=2)
ids = st.builds(
    lambda name, key, part: (Struct(name, tuple(key)) if key else Atom(name)) if part is None
    else Struct("/", (Struct(name, tuple(key)) if key else Atom(name), Num(part))),
    st.sampled_from(["f", "g"]), keys, st.one_of(st.none(), st.integers(1, 2)),
)  # fmt: skip
params_st = st.lists(st.one_of(atoms.map(obj), st.integers(0, 2).map(lambda n: Value(Num(n), "num"))), max_size=3)


def by_definition(features, params):
    """docs/logs.md#features-named-by-an-actions-parameters-lifted-ids spelled out: try every assignment of parameter positions to every key."""
    out = {}
    for f, v in features.items():
        base, part = (f.args[0], f.args[1]) if isinstance(f, Struct) and f.name == "/" else (f, None)
        keyed = isinstance(base, Struct) and base.args
        found = []
        if keyed:
            for chosen in itertools.product(range(1, len(params) + 1), repeat=len(base.args)):
                if all(isinstance(k, Atom) and params[i - 1].term == k for k, i in zip(base.args, chosen)):
                    new = Struct(base.name, tuple(param_term(i) for i in chosen))
                    found.append(new if part is None else Struct("/", (new, part)))
        for g in found:
            out[g] = v
        if not found:
            out[f] = v
    return out


@settings(deadline=None, max_examples=150)
@given(features=st.dictionaries(ids, st.integers(0, 9), max_size=6), params=params_st)
def test_lift_is_the_definition(features, params):
    assert dict(lift(features, params)) == by_definition(features, params)


# -- learning -----------------------------------------------------------------------------


def by_name(theory: Theory):
    return {a.name: a for a in theory.actions}


def feature_texts(fs) -> list[str]:
    return sorted(feature_text(f) for f in fs)


def test_robot_grab_deletes_and_drop_adds_the_grabbed_objects_position():
    acts = by_name(learn(ROBOT, ROBOT_BK).theory)
    assert feature_texts(acts["grab"].deletes) == ["obj_pos(param(1))"]
    assert feature_texts(acts["drop"].adds) == ["obj_pos(param(1))"]
    assert "obj_pos(ball)" not in feature_texts(acts["grab"].preserves)  # a lifted feature's plain id is gone
    assert "obj_pos(ball)" in feature_texts(acts["wait"].preserves)  # no parameter: plain


def test_no_lift_gives_the_plain_theory():
    lifted = learn(ROBOT, ROBOT_BK).theory
    plain = learn(ROBOT, ROBOT_BK, options=LearnOptions(lift=False)).theory
    assert not plain.lift and lifted.lift
    acts, plain_acts = by_name(lifted), by_name(plain)
    assert feature_texts(plain_acts["grab"].deletes) == ["obj_pos(ball)"]
    assert feature_texts(plain_acts["drop"].adds) == ["obj_pos(ball)"]
    for name in ("move_forward", "turn_left", "recharge", "wait"):  # no object parameter: the same
        assert plain_acts[name] == acts[name]
    text = to_prolog(plain)
    assert text.splitlines()[2].endswith("; max-steps: 100000; no-lift")
    assert "param(" not in text


@pytest.mark.parametrize("golden", [g for g in goldens() if g.domain in ("blocked", "gridworld")], ids=lambda g: g.id)
def test_examples_without_object_parameters_are_unchanged_by_lifting(golden):
    runner = CliRunner()
    lifted = runner.invoke(main, ["learn", *golden.inputs(), *golden.args(), "-q"])
    plain = runner.invoke(main, ["learn", *golden.inputs(), *golden.args(), "--no-lift", "-q"])
    assert lifted.exit_code == plain.exit_code == 0
    assert lifted.stdout == golden.expected.read_text()
    header = lifted.stdout.splitlines()[2]
    assert plain.stdout == lifted.stdout.replace(header, header + "; no-lift", 1)


@pytest.mark.parametrize(
    "files, bk, options",
    [
        (LOGISTICS, LOGISTICS_BK, LearnOptions()),
        (LOGISTICS, LOGISTICS_BK, LearnOptions(refine="changed", min_support=0.5)),
        (LOGISTICS, LOGISTICS_BK, LearnOptions(conditions=True)),
        (["data/robot-noisy/states.pl", "data/robot-noisy/actions.pl"], ROBOT_BK, LearnOptions(refine="changed", min_support=0.8)),
    ],
)
def test_jobs_and_streaming_lift_alike(files, bk, options):
    one = to_prolog(learn(files, bk, options=options, stream=False).theory)
    assert "param(" in one
    assert to_prolog(learn(files, bk, options=options, jobs=2).theory) == one
    streamed = learn(files, bk, options=options, stream=True)
    assert not any("not streaming" in n for n in streamed.notes)
    assert to_prolog(streamed.theory) == one


def load_log(loads: list[tuple[str, str, str, float]]) -> str:
    """``load(Package, Truck, Place)``: the truck's ``current_load`` grows by 5 each time."""
    trucks = sorted({t for _, t, _, _ in loads})
    lines = ["key(current_load, 1)."]
    weight = {t: 0.0 for t in trucks}
    for i, (pkg, truck, place, _) in enumerate(loads):
        state = ", ".join(f"[current_load, {t}:obj, {weight[t]}:num]" for t in trucks)
        lines.append(f"state_spec({2 * i}, [{state}]).")
        lines.append(f"action(load, {2 * i + 1}, [{pkg}:obj, {truck}:obj, {place}:obj]).")
        weight[truck] += 5
    state = ", ".join(f"[current_load, {t}:obj, {weight[t]}:num]" for t in trucks)
    lines.append(f"state_spec({2 * len(loads)}, [{state}]).")
    return "\n".join(lines) + "\n"


def test_a_feature_keyed_by_a_parameter_is_learned_exactly(tmp_path):
    log = tmp_path / "loads.pl"
    loads = [("p1", "t1", "l1", 5), ("p2", "t2", "l2", 5), ("p3", "t1", "l3", 5), ("p4", "t3", "l1", 5)]
    text = load_log(loads)
    log.write_text(text.split("\n", 1)[1])
    bk = tmp_path / "keys.pl"
    bk.write_text(text.split("\n", 1)[0] + "\n")
    (load,) = read_theory(to_prolog(learn([str(log)], [str(bk)]).theory)).actions  # constants as printed
    relations = {feature_text(f): sorted(candidate_text(c) for c in cs) for f, cs in load.relations}
    assert feature_texts(load.changes) == ["current_load(param(2))"]
    assert relations == {"current_load(param(2))": ["increased(X:num, Y:num)", "where(offset(X:num, Y:num), ['C' = 5])"]}
    plain = learn([str(log)], [str(bk)], options=LearnOptions(lift=False)).theory.actions[0]
    assert plain.relations == () and plain.changes == ()  # each truck's load changes only sometimes


def test_the_pddl_logistics_example_learns_lifted_effects():
    acts = by_name(learn(LOGISTICS, LOGISTICS_BK).theory)
    relations = {name: {feature_text(f) for f, _ in a.relations} for name, a in acts.items()}
    assert {"at(param(1), param(2))", "at(param(1), param(3))", "fuel(param(1))"} <= relations["drive"]
    assert relations["load"] == relations["unload"] == {"'pkg-at'(param(1), param(3))", "current_load(param(2))", "in(param(1), param(2))"}
    assert relations["refuel"] == {"fuel(param(1))"}
    (fuel,) = [cs for f, cs in acts["refuel"].relations]
    assert any(c.constants == (("C", 10),) for c in fuel)  # refuel adds 10, whichever truck
    assert "weight(param(1))" in feature_texts(acts["load"].preserves)


def test_conditions_require_presence_only_of_what_was_absent_somewhere():
    lifted = by_name(learn(LOGISTICS, LOGISTICS_BK, options=LearnOptions(conditions=True)).theory)
    for action in lifted.values():
        tests = [feature_text(t) for t in action.requires]
        assert not [t for t in tests if re.match(r"present\((weight|distance|fuel|current_load)\(", t)], tests
    robot = by_name(learn(ROBOT, ROBOT_BK, options=LearnOptions(conditions=True)).theory)
    assert "present(obj_pos(param(1)))" in [feature_text(t) for t in robot["grab"].requires]


def test_explain_tells_the_lifted_story():
    story = explain_action("grab", ROBOT, ROBOT_BK, options=LearnOptions())
    assert all(o.disappeared == ("obj_pos(param(1))",) for o in story.occurrences)
    plain = explain_action("grab", ROBOT, ROBOT_BK, options=LearnOptions(lift=False))
    assert all(o.disappeared == ("obj_pos(ball)",) for o in plain.occurrences)


# -- the header, --like, and evolt test ---------------------------------------------------------


def test_no_lift_reads_back_from_prolog_and_json():
    for lift_on in (True, False):
        theory = learn(ROBOT, ROBOT_BK, options=LearnOptions(lift=lift_on)).theory
        assert read_theory(to_prolog(theory)).lift is lift_on
        assert from_json(to_json(theory)).lift is lift_on
        assert read_theory(to_prolog(theory)) == from_json(to_json(theory))


def test_like_takes_no_lift_from_the_header(tmp_path):
    runner = CliRunner()
    plain = tmp_path / "plain.pl"
    assert runner.invoke(main, ["learn", *ROBOT, "--bk", *ROBOT_BK, "--no-lift", "-q", "-o", str(plain)]).exit_code == 0
    again = runner.invoke(main, ["learn", *ROBOT, "--bk", *ROBOT_BK, "--like", str(plain), "-q"])
    assert again.exit_code == 0 and again.stdout == plain.read_text()
    lifted = runner.invoke(main, ["learn", *ROBOT, "--bk", *ROBOT_BK, "--like", str(plain), "--lift", "-q"])
    assert lifted.stdout == (ROOT / "data/robot/expected.pl").read_text()


def grab_cup_log(path: Path) -> Path:
    """The robot grabs the cup, which it never did while learning."""
    state = "[r_pos, [9, 14]:pos], [r_orient, 0:angle], [r_battery, 100:num], [obj_num, {n}:num], [obj_grab, [{g}]:obj, {b}:bool], {cup}[obj_pos, [ball]:obj, [5, 14]:pos], [obj_pos, [obst]:obj, [13, 3]:pos]"
    path.write_text(
        f"state_spec(1, [{state.format(n=3, g='none', b=0, cup='[obj_pos, [cup]:obj, [21, 14]:pos], ')}]).\n"
        "action(grab, 2, [cup:obj]).\n"
        f"state_spec(3, [{state.format(n=2, g='cup', b=1, cup='')}]).\n"
    )
    return path


def test_evolt_test_lifts_as_the_theory_was_learned(tmp_path):
    log = str(grab_cup_log(tmp_path / "cup.pl"))
    lifted = check_theory("data/robot/expected.pl", [log], ROBOT_BK)
    assert (lifted.tested, lifted.consistent) == (1, 1)
    forced = check_theory("data/robot/expected.pl", [log], ROBOT_BK, options=TheoryTestOptions(lift=False))
    assert forced.consistent == 0  # grab deletes obj_pos(param(1)): no such feature without lifting
    plain_theory = tmp_path / "plain.pl"
    plain_theory.write_text(to_prolog(learn(ROBOT, ROBOT_BK, options=LearnOptions(lift=False)).theory))
    assert not read_theory_file(plain_theory).lift
    plain = check_theory(str(plain_theory), [log], ROBOT_BK)
    (grab,) = [a for a in plain.actions if a.name == "grab"]
    assert grab.consistent == 0 and {"deletes", "preserves"} <= set(grab.failed)  # ball kept, cup vanished


@pytest.mark.parametrize("files", [ROBOT, ["data/robot-noisy/states.pl", "data/robot-noisy/actions.pl"]])
def test_a_lifted_theory_holds_on_the_logs_it_was_learned_from(files, tmp_path):
    theory = tmp_path / "t.pl"
    theory.write_text(to_prolog(learn(files, ROBOT_BK, options=LearnOptions(conditions=True)).theory))
    for stream in (False, True):
        report = check_theory(str(theory), files, ROBOT_BK, stream=stream)
        assert report.tested and report.consistent == report.tested


def test_the_lifted_logistics_theory_exports_the_domains_logical_effects(tmp_path):
    """With lifting, every add and delete of domain.pddl is learned; the numeric effects that read
    another feature (``(decrease (fuel ?t) (distance ?from ?to))``) need bindings (docs/background-knowledge.md#bindings-which-feature-a-relation-read)."""
    pytest.importorskip("pddl")
    from evolt_cli.pddl.importer import effects_of, read_domain

    runner = CliRunner()
    learned, out = tmp_path / "lifted.pl", tmp_path / "exported.pddl"
    args = ["learn", *LOGISTICS, "--bk", *LOGISTICS_BK, "--conditions", "-q", "-o", str(learned)]
    assert runner.invoke(main, args).exit_code == 0
    assert runner.invoke(main, ["export", "pddl", str(learned), "-o", str(out), "--unsafe"]).exit_code == 0  # effects, safe or not
    truth, exported = read_domain(str(ROOT / "data/logistics/domain.pddl")), read_domain(str(out))

    def logical(action):
        return [e for e in effects_of(action) if not re.match(r"\((increase|decrease|assign)\b", e)]

    for name, action in truth.actions.items():
        assert logical(exported.actions[name]) == logical(action), name
    assert effects_of(exported.actions["refuel"]) == effects_of(truth.actions["refuel"])  # (increase (fuel ?t) 10)


def push_log(episodes: list[list[str]]) -> str:
    """``push(O)`` moves object ``O`` one step; the other objects stay where they are."""
    lines = []
    for e, pushes in enumerate(episodes):
        lines.append(f"episode(e{e}).")
        where = {o: 0 for o in "abc"}
        for t, o in enumerate(pushes):
            lines.append(f"state_spec({2 * t}, [" + ", ".join(f"[pos, {k}:obj, {v}:num]" for k, v in where.items()) + "]).")
            lines.append(f"action(push, {2 * t + 1}, [{o}:obj]).")
            where[o] += 1
        lines.append(f"state_spec({2 * len(pushes)}, [" + ", ".join(f"[pos, {k}:obj, {v}:num]" for k, v in where.items()) + "]).")
    return "\n".join(lines) + "\n"


@settings(deadline=None, max_examples=12)
@given(st.lists(st.lists(st.sampled_from("abc"), min_size=1, max_size=4), min_size=1, max_size=3))
def test_random_pushes_are_learned_lifted_alike_by_every_route(episodes):
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        log = Path(tmp, "push.pl")
        log.write_text(push_log(episodes))
        files = [str(log)]
        one = to_prolog(learn(files, stream=False).theory)
        assert "[pos(param(1)), [" in one and "where(offset(X:num, Y:num), ['C' = 1])" in one
        assert "action_changes(push, [pos(param(1))])." in one
        assert to_prolog(learn(files, jobs=2).theory) == one
        assert to_prolog(learn(files, stream=True).theory) == one
