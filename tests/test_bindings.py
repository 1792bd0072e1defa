"""Bindings in hypotheses (docs/background-knowledge.md#bindings-which-feature-a-relation-read): a feature or position an enumeration chose.

``plus_feature(X:num, Y:num) :- pre(F, V:num), Y =:= X + V`` is proved once
per feature ``F`` that fits; each is its own hypothesis, re-proved with ``F``
bound on later occurrences, lifted through the action's parameters, printed
in ``where/2``, read back, compared by ``evolt diff`` and exported to PDDL.
The example ``data/trucks`` (random problems of a PDDL domain, converted by
``evolt import pddl``) must give the true domain's effects, exactly.
"""

from __future__ import annotations

import json
import shutil
import subprocess

import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

from evolt_cli.cli import main
from evolt_cli.tasks.learn import LearnOptions, learn
from evolt_cli.knowledge.bk import knowledge_from_terms, load_bk, std_bk_path
from evolt_cli.sld.constants import constants_match, grounded
from evolt_cli.sld.termops import ground_params
from evolt_cli.knowledge.engine import Context, Engine
from evolt_cli.sld.tolerance import Tolerance
from evolt_cli.knowledge.types import Value
from evolt_cli.pipeline.lifting import lifted_bindings
from evolt_cli.syntax.parser import parse_text
from evolt_cli.syntax.printer import term_to_text
from evolt_cli.syntax.terms import Atom, Num, Struct
from evolt_cli.theory import candidate_text, feature_text, from_json, read_theory, to_json, to_prolog

from values import fid

TRUCKS = ["data/trucks/states.pl", "data/trucks/actions.pl"]
TRUCKS_BK = ["data/trucks/domain.pl"]


pytestmark = pytest.mark.usefixtures("at_root")  # conftest.py: run from the repository root



def n(v):
    return Value(Num(v), "num")


def o(name):
    return Value(Atom(name), "obj")


BK = knowledge_from_terms(parse_text("""
    type(num). type(obj).
    plus_feature(X:num, Y:num) :- pre(F, V:num), Y =:= X + V.
    plus_product(X:num, Y:num) :- pre(F1, V1:num), pre(F2, V2:num), Y =:= X + V1 * V2.
    by_param(X:num, Y:num) :- param(I, V:num), Y =:= X + V.
    via_helper(X:num, Y:num) :- reads(F, V), Y =:= X + C * V.
    reads(G, W) :- post(G, W:num).
    not_mine(X:num, Y:num) :- helper_enum(V), Y =:= X + V.
    helper_enum(V) :- pre(_, V:num).
""", "b.pl"))


def prove(engine, name, args, ctx, constants=None):
    relation = next(r for (nm, _), r in BK.candidates.items() if nm == name)
    return engine.prove(relation, args, ctx, constants)


STATE = {fid("weight(c1)"): n(2), fid("weight(c2)"): n(4), fid("fuel_cost"): n(3), fid("owner"): o("ann")}


@pytest.mark.parametrize("compile", [True, False])
def test_an_enumerated_feature_is_a_binding_and_every_fit_counts(compile):
    engine = Engine(BK, compile=compile)
    ctx = Context(STATE, {}, ())
    found = prove(engine, "plus_feature", (n(1), n(5)), ctx).solutions
    assert [(c, term_to_text(v)) for s in found for c, v in s.constants] == [("F", "weight(c2)")]
    found = prove(engine, "plus_feature", (n(0), n(3)), ctx).solutions  # 3 = 0 + fuel_cost only
    assert [term_to_text(v) for s in found for _, v in s.constants] == ["fuel_cost"]
    pairs = prove(engine, "plus_product", (n(0), n(8)), ctx).solutions  # 2 * 4 and 4 * 2
    assert sorted(tuple(term_to_text(v) for _, v in s.constants) for s in pairs) == [
        ("weight(c1)", "weight(c2)"), ("weight(c2)", "weight(c1)")
    ]


@pytest.mark.parametrize("compile", [True, False])
def test_a_bound_binding_is_re_proved_as_it_is(compile):
    engine = Engine(BK, compile=compile)
    ctx = Context(STATE, {}, ())
    assert prove(engine, "plus_feature", (n(1), n(5)), ctx, {"F": fid("weight(c2)")}).proved
    assert not prove(engine, "plus_feature", (n(1), n(5)), ctx, {"F": fid("weight(c1)")}).proved
    assert not prove(engine, "plus_feature", (n(1), n(5)), ctx, {"F": fid("weight(c9)")}).proved


def test_positions_helpers_and_constants_together():
    engine = Engine(BK)
    ctx = Context({}, {fid("speed(a)"): n(2)}, (o("a"), n(7), n(3)))
    by_param = prove(engine, "by_param", (n(1), n(8)), ctx).solutions
    assert [s.constants for s in by_param] == [(("I", 2),)]  # a position prints as its integer
    helper = prove(engine, "via_helper", (n(1), n(7)), ctx).solutions  # the candidate's F, through a helper
    assert [(s.constants[0][0], s.constants[0][1]) for s in helper] == [("C", 3)]
    assert term_to_text(helper[0].constants[1][1]) == "speed(a)"
    # a helper's own variable is not the candidate's: no binding, no constant
    assert [s.constants for s in prove(engine, "not_mine", (n(1), n(3)), Context(STATE, {}, ())).solutions] == [()]


def test_backtracking_forgets_a_binding_that_failed():
    engine = Engine(BK)
    ctx = Context(STATE, {}, ())
    found = prove(engine, "plus_product", (n(0), n(9)), ctx).solutions  # 3 * 3 only
    assert [tuple(term_to_text(v) for _, v in s.constants) for s in found] == [("fuel_cost", "fuel_cost")]


def test_lifting_and_grounding_bindings():
    params = (o("t1"), o("c1"), o("c1"))
    lifted = lifted_bindings((("C", 2), ("F", fid("weight(c1)"))), params)
    assert [[term_to_text(v) if not isinstance(v, int) else v for _, v in c] for c in lifted] == [
        [2, "weight(param(2))"], [2, "weight(param(3))"]
    ]
    assert lifted_bindings((("F", fid("weight(c9)")),), params) == ((("F", fid("weight(c9)")),),)
    assert term_to_text(grounded((("F", fid("distance(param(2), param(3))")),), (o("t"), o("a"), o("b")))[0][1]) == "distance(a, b)"
    assert grounded((("C", 1.5),), params) == (("C", 1.5),)


names = st.sampled_from(["weight", "load", "at"])
atoms = st.sampled_from(["a", "b", "c"])


@settings(max_examples=60, deadline=None)
@given(names, st.lists(atoms, min_size=1, max_size=2), st.lists(atoms, min_size=1, max_size=3))
def test_grounding_a_lifted_binding_gives_back_the_feature(name, keys, objects):
    """ground_params inverts lifted_bindings: every lifted form names the feature it came from."""
    feature = Struct(name, tuple(Atom(k) for k in keys))
    params = tuple(o(x) for x in objects)
    for form in lifted_bindings((("F", feature),), params):
        assert ground_params(form[0][1], params) == feature


def test_constants_match_tells_bindings_from_numbers():
    tol = Tolerance()
    assert constants_match((("F", fid("w(param(1))")),), (("F", fid("w(param(1))")),), tol)
    assert not constants_match((("F", fid("w(param(1))")),), (("F", fid("w(param(2))")),), tol)
    assert not constants_match((("F", Atom("w")),), (("F", 1),), tol)


# -- the theory file ------------------------------------------------------------


def _learned(tmp_path=None):
    return learn(TRUCKS, TRUCKS_BK, options=LearnOptions()).theory


def test_bindings_print_lifted_and_read_back():
    theory = _learned()
    text = to_prolog(theory)
    assert "where(plus_feature(X:num, Y:num), ['F' = weight(param(1))])" in text
    assert "where(minus_product(X:num, Y:num), ['F1' = distance(param(2), param(3)), 'F2' = slow_burn(param(1))])" in text
    again = read_theory(text)
    assert to_prolog(again) == text
    doc = json.loads(to_json(again))
    load = next(a for a in doc["actions"] if a["name"] == "load")
    cands = next(r for r in load["relations"] if r["feature"] == "current_load(param(2))")["candidates"]
    assert {"head": "plus_feature(X:num, Y:num)", "constants": {}, "bindings": {"F": "weight(param(1))"}} in cands
    assert to_prolog(from_json(to_json(again))) == text


def test_the_trucks_example_states_the_true_effects_exactly():
    """Each action schema's changed features and their binding candidates are the domain's own."""
    theory = read_theory(to_prolog(_learned()))
    by_action = {a.name: dict(a.relations) for a in theory.actions}

    def texts(action, feature):
        return {candidate_text(c) for c in by_action[action][fid(feature)] if c.constants}

    assert texts("load", "current_load(param(2))") == {"where(plus_feature(X:num, Y:num), ['F' = weight(param(1))])"}
    assert texts("unload", "current_load(param(2))") == {"where(minus_feature(X:num, Y:num), ['F' = weight(param(1))])"}
    fuel = texts("drive", "fuel(param(1))")
    assert "where(minus_product(X:num, Y:num), ['F1' = distance(param(2), param(3)), 'F2' = slow_burn(param(1))])" in fuel
    assert all("minus_product" in t and "slow_burn(param(1))" in t for t in fuel)  # distances are symmetric
    assert texts("refuel", "fuel(param(1))") == {"where(offset(X:num, Y:num), ['C' = 10])"}


@pytest.mark.parametrize("domain", ["trucks", "zenotravel"])
def test_the_learned_theory_exports_the_domain_it_was_simulated_from(tmp_path, domain):
    """Random problems of a numeric PDDL domain, imported: learning with the std BK alone and
    exporting gives back exactly the domain's effects, numeric ones included."""
    pytest.importorskip("pddl")
    from evolt_cli.pddl.importer import effects_of, read_domain

    runner = CliRunner(catch_exceptions=False)
    learned, out = tmp_path / "learned.pl", tmp_path / "learned.pddl"
    logs = [f"data/{domain}/states.pl", f"data/{domain}/actions.pl", "--bk", f"data/{domain}/domain.pl"]
    assert runner.invoke(main, ["learn", *logs, "-q", "-o", str(learned)]).exit_code == 0
    assert runner.invoke(main, ["export", "pddl", str(learned), "-o", str(out), "--unsafe"]).exit_code == 0  # effects, safe or not
    truth, exported = read_domain(f"data/{domain}/domain.pddl"), read_domain(str(out))
    assert set(exported.actions) == set(truth.actions)
    for name, action in truth.actions.items():
        assert effects_of(exported.actions[name]) == effects_of(action), name


def test_zenotravel_refuels_to_the_capacity_and_burns_by_the_rate():
    theory = read_theory(to_prolog(learn(["data/zenotravel/states.pl", "data/zenotravel/actions.pl"],
                                         ["data/zenotravel/domain.pl"]).theory))
    by_action = {a.name: {feature_text(f): {candidate_text(c) for c in cs} for f, cs in a.relations} for a in theory.actions}
    assert "where(set_to_feature(_:num, Y:num), ['F' = capacity(param(1))])" in by_action["refuel"]["fuel(param(1))"]
    zoom = by_action["zoom"]["'total-fuel-used'"]
    assert "where(plus_product(X:num, Y:num), ['F1' = 'fast-burn'(param(1)), 'F2' = distance(param(2), param(3))])" in zoom
    assert not any("slow-burn" in t for t in zoom)


def test_no_lift_keeps_bindings_plain():
    theory = learn(TRUCKS, TRUCKS_BK, options=LearnOptions(lift=False)).theory
    text = to_prolog(theory)
    assert "param(" not in text
    assert "'F' = weight(" not in text  # a plain weight(p1) holds for one package only: refuted


def test_diff_sees_a_changed_binding_as_another_candidate(tmp_path):
    text = to_prolog(_learned())
    old, new = tmp_path / "old.pl", tmp_path / "new.pl"
    old.write_text(text)
    new.write_text(text.replace("['F' = weight(param(1))]", "['F' = weight(param(3))]", 1))
    result = CliRunner().invoke(main, ["diff", str(old), str(new)])
    assert result.exit_code == 1
    assert "- where(plus_feature(X:num, Y:num), ['F' = weight(param(1))])" in result.output
    assert "+ where(plus_feature(X:num, Y:num), ['F' = weight(param(3))])" in result.output


def test_evolt_test_accepts_the_learned_trucks_theory(tmp_path):
    theory = tmp_path / "t.pl"
    theory.write_text(to_prolog(_learned()))
    result = CliRunner().invoke(main, ["test", str(theory), *TRUCKS, "--bk", *TRUCKS_BK])
    assert result.exit_code == 0, result.output


# -- SWI-Prolog, an independent route ---------------------------------------------

SWIPL = shutil.which("swipl")

RELATIONS = {  # relation -> the names of its bindings, in clause order
    "plus_feature": ("F",), "minus_feature": ("F",), "set_to_feature": ("F",),
    "plus_product": ("F1", "F2"), "minus_product": ("F1", "F2"),
}


@pytest.mark.skipif(SWIPL is None, reason="swipl is not installed")
def test_std_binding_relations_find_the_features_swipl_finds(tmp_path):
    """SWI-Prolog, with pre/2 given as facts, enumerates the same bindings as our engine."""
    state = {fid(f"w({k})"): n(v) for k, v in (("a", 2), ("b", 3), ("c", 5), ("d", 0.5))}
    state[fid("cost")] = n(4)
    facts = "".join(f"pre({term_to_text(k)}, {term_to_text(v.term)}:num).\n" for k, v in state.items())
    bk, engine = load_bk([]), None
    engine = Engine(bk)
    queries, ours = [], []
    for name, binding_names in RELATIONS.items():
        relation = bk.candidates[(name, 2)]
        for x, y in ((1, 4), (10, 5), (0, 6), (2, 12), (1, 1.5), (3, 3)):
            outcome = engine.prove(relation, (n(x), n(y)), Context(state, {}, ()))
            ours.append(sorted("-".join(term_to_text(dict(s.constants)[b]) for b in binding_names) for s in outcome.solutions))
            queries.append(f"q{len(queries)} :- answers({name}, {x}, {y}, {len(binding_names)}).")
    driver = """
answers(Name, X, Y, K) :-
    Head =.. [Name, X:num, Y:num],
    findall(Key, (clause(Head, Body), term_variables(Body, Vs), pick(K, Vs, Bs), call(Body), keys(Bs, Key)), Keys),
    msort(Keys, Sorted), forall(member(K0, Sorted), format('~w ', [K0])), nl.
pick(1, [F|_], [F]).
pick(2, [F1, _, F2|_], [F1, F2]).
keys(Bs, Key) :- maplist([B, T]>>format(atom(T), '~q', [B]), Bs, Ts), atomic_list_concat(Ts, '-', Key).
"""
    program = tmp_path / "q.pl"
    program.write_text(":- dynamic pre/2.\n" + facts + driver + "\n".join(queries) + "\n")
    goals = ",".join(f"q{i}" for i in range(len(queries)))
    proc = subprocess.run(
        [SWIPL, "-q", "-g", "style_check(-singleton)", "-g", f"consult('{std_bk_path()}')", "-g", f"consult('{program}')",
         "-g", goals, "-t", "halt"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    theirs = [line.split() for line in proc.stdout.splitlines()]
    assert theirs == ours
    assert any(ours) and not all(ours)
