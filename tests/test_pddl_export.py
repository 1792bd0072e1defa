"""`evolt export pddl`: theories as PDDL 2.1 domains, parsed back with the PyPI `pddl` package."""

from __future__ import annotations

from dataclasses import dataclass

import pytest
from click.testing import CliRunner
from hypothesis import given, settings, strategies as st

from evolt_cli.cli import main
from evolt_cli.pddl.importer import effects_of, read_domain
from evolt_cli.pddl.exporter import export_theory, pddl_number
from evolt_cli.syntax.parser import parse_text
from evolt_cli.syntax.printer import term_to_text
from evolt_cli.syntax.terms import Atom, Num, Struct, Term, list_items
from evolt_cli.theory import Candidate, Theory, read_theory_file

from golden import ROOT
from strategies import atom_names, numbers, terms

pddl = pytest.importorskip("pddl")

LOGISTICS = ROOT / "data/logistics"


pytestmark = pytest.mark.usefixtures("at_root")  # conftest.py: run from the repository root


@dataclass(frozen=True)
class Action:
    """An ActionTheory with the condition fields (docs/theories.md#conditions) (``requires``, ``when``) the exporter reads."""

    name: str
    params: tuple[str, ...]
    relations: tuple[tuple[Term, tuple[Candidate, ...]], ...]
    used: int = 1
    seen: int = 1
    preserves: tuple[Term, ...] = ()
    changes: tuple[Term, ...] = ()
    adds: tuple[Term, ...] = ()
    deletes: tuple[Term, ...] = ()
    requires: tuple[Term, ...] = ()
    when: tuple[tuple[Term, tuple[Term, ...]], ...] = ()


def term(text: str) -> Term:
    return parse_text(text + ".", "<test>")[0]


def cand(text: str) -> Candidate:
    """``where(Head, ['C' = 2, 'F' = weight(param(2))])`` or a bare head; bindings stay terms."""
    t = term(text)
    if isinstance(t, Struct) and t.name == "where":
        pairs = []
        for item in list_items(t.args[1]):
            name, value = item.args
            pairs.append((name.name, value.value if hasattr(value, "value") else value))
        return Candidate(t.args[0], tuple(pairs))
    return Candidate(t)


def lifted_model(path) -> Theory:
    """The theory file as a model, ``action_requires`` and bindings included.

    A stand-in for the theory reader until it reads conditions and bindings
    (``test_expected_lifted_reads_back`` says when it does).
    """
    facts: dict[str, dict[str, Term]] = {}
    for clause in parse_text(path.read_text(), str(path)):
        facts.setdefault(clause.args[0].name, {})[clause.name] = clause
    actions = []
    for name, f in sorted(facts.items()):
        theory = f["action_theory"]
        params = tuple(p.args[1].name for p in list_items(theory.args[1]))
        relations = []
        for pair in list_items(theory.args[2].args[0]):
            feature, cands = list_items(pair)
            relations.append((feature, tuple(cand_from_term(c) for c in list_items(cands))))
        requires = tuple(list_items(f["action_requires"].args[1])) if "action_requires" in f else ()
        preserves = tuple(list_items(f["action_preserves"].args[1])) if "action_preserves" in f else ()
        actions.append(Action(name, params, tuple(relations), requires=requires, preserves=preserves))
    return Theory(tuple(actions), max_tests=read_theory_file(path).max_tests)


def cand_from_term(t: Term) -> Candidate:
    return cand(term_to_text(t, 999))


def parse_domain_text(tmp_path, text: str):
    path = tmp_path / "exported.pddl"
    path.write_text(text)
    return pddl.parse_domain(str(path))


# -- the mapping, on a hand-built theory ---------------------------------------


HAND = Theory((
    Action(
        "load",
        ("obj", "obj", "obj", "obj"),
        (
            (term("current_load(param(3))"), (cand("increased(X:num, Y:num)"), cand("where(plus_feature(X:num, Y:num), ['F' = weight(param(2))])"))),
            (term("'fuel-used'"), (cand("where(add_to(X:num, P1:dist, Z:num), [])"), cand("where(offset(X:num, Y:num), ['C' = -2.5])"))),
            (term("in(param(2), param(3))"), (cand("became_true(0:bool, 1:bool)"),)),
            (term("at(param(2), param(4))"), (cand("became_false(1:bool, 0:bool)"), cand("toggled(X:bool, Y:bool)"))),
            (term("n_loads"), (cand("incremented(X:num, Y:num)"),)),
        ),
        requires=(term("at(param(2), param(4)) = 1"), term("in(param(2), param(3)) = 0"), term("present(x)")),
        when=((term("n_loads"), (term("current_load(param(3)) >= 2"),)),),
    ),
    Action("wait", (), ((term("clock"), (cand("where(scaled(X:num, Y:num), ['C' = 0.000001])"),)),)),
    Action("spin", ("dist",), ((term("heading"), (cand("add_to(X:num, P1:dist, Z:num)"),)),), adds=(term("spun"),), deletes=(term("still(t1)"),)),
))


def test_hand_built_theory_gives_the_expected_effects(tmp_path):
    result = export_theory(HAND, "hand", unsafe=True)
    domain = parse_domain_text(tmp_path, result.text)
    actions = {a.name: a for a in domain.actions}
    assert str(actions["load"].effect) == (
        "(and (increase (current_load ?p3) (weight ?p2)) (decrease (fuel-used) 2.5) (in ?p2 ?p3) "
        "(not (at ?p2 ?p4)) (when (>= (current_load ?p3) 2) (increase (n_loads) 1)))"
    )
    assert str(actions["load"].precondition) == "(and (at ?p2 ?p4) (not (in ?p2 ?p3)))"
    assert [str(p) for p in actions["load"].parameters] == ["?p1", "?p2", "?p3", "?p4"]
    assert str(actions["wait"].effect) == "(assign (clock) (* 1e-06 (clock)))"
    assert actions["wait"].parameters == ()
    assert str(actions["spin"].effect) == "(and (spun) (not (still t1)))"
    # what has no PDDL form is named in a comment and counted
    assert "; left out: toggled(X:bool, Y:bool) for at(param(2), param(4)) (no PDDL form)" in result.text
    assert "; left out: requires present(x) (no PDDL form)" in result.text
    assert "add_to(X:num, P1:dist, Z:num) for heading (it uses a numeric action parameter" in result.text
    assert "; left out: increased(X:num, Y:num) for current_load(param(3)) (no PDDL form)" in result.text
    assert result.left_out == 5 == result.text.count("; left out:")
    assert {p.name for p in domain.predicates} == {"at", "in", "spun", "still"}
    assert {f.name for f in domain.functions} == {"current_load", "weight", "fuel-used", "n_loads", "clock"}


def test_alternatives_are_comments_and_bound_relations_come_first():
    theory = Theory((Action("a", ("obj",), ((term("f(param(1))"), (
        cand("where(offset(X:num, Y:num), ['C' = 3])"),
        cand("where(plus_feature(X:num, Y:num), ['F' = g(param(1))])"),
    )),)),))
    text = export_theory(theory, unsafe=True).text
    assert "      (increase (f ?p1) (g ?p1))\n" in text
    assert "; also fits: (increase (f ?p1) 3) (where(offset(X:num, Y:num), ['C' = 3]) for f(param(1)))" in text


def test_a_condition_without_pddl_form_leaves_the_effect_out(tmp_path):
    theory = Theory((Action("a", (), ((term("f"), (cand("incremented(X:num, Y:num)"),)),), when=((term("f"), (term("clear_ahead(r_pos)"),)),)),))
    result = export_theory(theory, unsafe=True)
    assert "(increase (f) 1)" not in result.text.replace("; left out: (increase (f) 1)", "")
    assert "; left out: (increase (f) 1) when clear_ahead(r_pos)" in result.text
    assert result.left_out == 1
    parse_domain_text(tmp_path, result.text)


def test_numbers_have_no_exponent():
    assert [pddl_number(v) for v in (3, 2.0, -2.5, 1e-06, 1e16, -0.0, 0.6666666667)] == ["3", "2", "(- 0 2.5)", "0.000001", "10000000000000000", "0", "(/ 2 3)"]


def test_redefined_relation_is_not_taken_for_the_standard_one(tmp_path):
    bk = tmp_path / "my.pl"
    bk.write_text("offset(X:num, Y:num) :- Y =:= X * C.\n")
    theory = tmp_path / "t.pl"
    theory.write_text(
        "action_theory(a, [], relation_is([[f, [where(offset(X:num, Y:num), ['C' = 2])]]])).\n"
        "action_observed(a, 1, 1).\naction_preserves(a, []).\naction_changes(a, [f]).\n"
    )
    plain = CliRunner().invoke(main, ["export", "pddl", str(theory), "--unsafe"])
    assert plain.exit_code == 0 and "(increase (f) 2)" in plain.stdout
    redefined = CliRunner().invoke(main, ["export", "pddl", str(theory), "--bk", str(bk), "--unsafe"])
    assert redefined.exit_code == 0, redefined.output
    assert "(increase (f) 2)" not in redefined.stdout.split("left out")[0]
    assert f"offset is redefined in {bk}" in redefined.stdout
    assert "1 candidate(s) or test(s) have no PDDL form" in redefined.stderr


# -- the CLI on real theories ----------------------------------------------------


@pytest.mark.parametrize("golden", ["robot", "blocked", "logistics"])
def test_learned_theories_export_and_parse(golden, tmp_path):
    out = tmp_path / "domain.pddl"
    result = CliRunner().invoke(main, ["export", "pddl", str(ROOT / f"data/{golden}/expected.pl"), "-o", str(out), "--unsafe"])
    assert result.exit_code == 0, result.output
    domain = pddl.parse_domain(str(out))
    assert {a.name for a in domain.actions} == {a.name for a in read_theory_file(ROOT / f"data/{golden}/expected.pl").actions}


def test_robot_export_counts_what_it_leaves_out(tmp_path):
    result = CliRunner().invoke(main, ["export", "pddl", str(ROOT / "data/robot/expected.pl"), "--unsafe"])
    assert result.exit_code == 0
    comments = result.stdout.count("; left out:")
    assert comments > 0 and f"note: {comments} candidate(s) or test(s)" in result.stderr


def test_bad_theory_is_located(tmp_path):
    bad = tmp_path / "bad.pl"
    bad.write_text("action_theory(a, [], relation_is([])).\nfoo(1).\n")
    result = CliRunner().invoke(main, ["export", "pddl", str(bad)])
    assert result.exit_code == 2
    assert f"{bad}:2:1: error: unknown fact foo/1" in result.stderr


# -- the round trip: PDDL -> logs -> (lifted) theory -> PDDL ----------------------


def test_lifted_theory_exports_the_domains_effects(tmp_path):
    """The theory lifting should learn on data/logistics exports domain.pddl's effects."""
    truth = read_domain(str(LOGISTICS / "domain.pddl"))
    result = export_theory(lifted_model(LOGISTICS / "expected-lifted.pl"), "logistics-fuel", unsafe=True)
    path = tmp_path / "exported.pddl"
    path.write_text(result.text)
    pddl.parse_domain(str(path))
    exported = read_domain(str(path))
    assert exported.actions.keys() == truth.actions.keys()
    for name, action in truth.actions.items():
        assert effects_of(exported.actions[name]) == effects_of(action), name
    assert result.left_out == 11  # toggled/2 beside the six predicate effects, increased/decreased beside the five numeric ones


def test_expected_lifted_reads_back():
    theory = read_theory_file(LOGISTICS / "expected-lifted.pl")
    assert export_theory(theory).text == export_theory(lifted_model(LOGISTICS / "expected-lifted.pl")).text
    assert export_theory(theory, unsafe=True).text == export_theory(lifted_model(LOGISTICS / "expected-lifted.pl"), unsafe=True).text


def test_learned_lifted_theory_exports_the_domains_effects(tmp_path):
    runner = CliRunner()
    learned = tmp_path / "lifted.pl"
    args = ["learn", "data/logistics/states.pl", "data/logistics/actions.pl", "--bk", "data/logistics/domain.pl"]
    result = runner.invoke(main, [*args, "--lift", "--conditions", "-q", "-o", str(learned)])
    assert result.exit_code == 0, result.output
    out = tmp_path / "exported.pddl"
    assert runner.invoke(main, ["export", "pddl", str(learned), "-o", str(out), "--unsafe"]).exit_code == 0
    truth, exported = read_domain(str(LOGISTICS / "domain.pddl")), read_domain(str(out))
    for name, action in truth.actions.items():
        assert effects_of(exported.actions[name]) == effects_of(action), name



# -- never a crash: any theory exports to a domain the pddl package parses ---------

RELATIONS = [
    "became_true", "became_false", "toggled", "incremented", "decremented", "offset", "scaled", "add_to",
    "plus_feature", "minus_feature", "set_to_feature", "scaled_feature", "plus_product", "minus_product", "travel_x",
]
names = st.one_of(st.sampled_from(["at", "fuel", "fuel-used", "and", "f/2", "x"]), atom_names)
keys = st.one_of(st.integers(1, 3).map(lambda i: Struct("param", (Num(i),))), names.map(Atom), numbers, terms)
features = st.one_of(
    names.map(Atom),
    st.builds(lambda n, ks: Struct(n, tuple(ks)), names, st.lists(keys, min_size=1, max_size=2)),
    terms,
)
values = st.one_of(numbers, features)
candidates = st.builds(
    lambda r, consts: Candidate(Struct(r, (Struct(":", (Atom("X"), Atom("num"))),)), tuple(consts)),
    st.sampled_from(RELATIONS),
    st.lists(st.tuples(st.sampled_from(["C", "F", "F1", "F2"]), values), max_size=3, unique_by=lambda kv: kv[0]),
)
tests_ = st.one_of(
    st.builds(lambda op, f, v: Struct(op, (f, v)), st.sampled_from(["=", "\\=", ">=", "=<"]), features, st.one_of(numbers, features)),
    terms,
)
actions = st.builds(
    lambda name, params, rels, adds, requires, when: Action(name, tuple(params), tuple(rels), adds=tuple(adds), requires=tuple(requires), when=tuple(when)),
    names,
    st.lists(st.sampled_from(["obj", "dist", "num", "object", "a b"]), max_size=3),
    st.lists(st.tuples(features, st.lists(candidates, max_size=3).map(tuple)), max_size=3),
    st.lists(features, max_size=2),
    st.lists(tests_, max_size=3),
    st.lists(st.tuples(features, st.lists(tests_, min_size=1, max_size=2).map(tuple)), max_size=2),
)


def test_a_name_or_source_with_a_line_break_stays_inside_its_comment(tmp_path):
    """An action named "\\n0" (found by the property test below with 1500 examples) had its name written raw into
    the header comment of actions with no safe region, so the line after the break was PDDL text: the pddl package
    refused the file.  The source path goes into the header too."""
    odd = Action("\n0", (), ((Atom("at"), (Candidate(Struct("became_true", (Struct(":", (Atom("X"), Atom("num"))),))),)),))
    for unsafe in (True, False):
        result = export_theory(Theory((Action("at", (), ()), odd)), "random", unsafe=unsafe, source="logs\nx/theory.pl")
        assert all(line.startswith((";", "(", " ", ")")) or not line for line in result.text.splitlines()), result.text
        path = tmp_path / f"odd-{unsafe}.pddl"
        path.write_text(result.text)
        assert len(pddl.parse_domain(str(path)).actions) == 2 - result.actions_left_out


def test_a_renamed_name_never_takes_a_name_the_theory_has(tmp_path):
    """The feature '' has no PDDL name and became f, while the theory had an f of its own: (:functions (f) (at) (f))
    (found by the property test below, 2026-12-24; the pddl package then failed with a TypeError)."""
    x = Struct(":", (Atom("X"), Atom("num")))
    first = Action("at", ("obj",), ((Atom("at"), (Candidate(Struct("minus_product", (x,))),)),),
                   requires=(Struct("=", (Atom(""), Num(-270))),))
    second = Action("at", ("obj",), ((Atom("at"), ()),), requires=(Struct("=", (Atom("f"), Num(-548))),))
    result = export_theory(Theory((first, second)), "random", unsafe=True)
    assert "; f-1 is the theory's '' (renamed: PDDL cannot take the name)" in result.text, result.text
    assert "(= (f-1) (- 0 270))" in result.text and "(= (f) (- 0 548))" in result.text
    path = tmp_path / "renamed.pddl"
    path.write_text(result.text)
    assert len(pddl.parse_domain(str(path)).actions) == 2
    # and PDDL names are case-insensitive: '' (f) and '¼F' (F) are one name to the pddl package
    third = Action("go", (), ((Atom("x"), ()),), requires=(Struct("=", (Atom("¼F"), Num(-3))), Struct("=", (Atom(""), Num(-2)))))
    result = export_theory(Theory((third,)), "random", unsafe=True)
    path.write_text(result.text)
    assert len(pddl.parse_domain(str(path)).actions) == 1, result.text
    # two names of the theory that differ only in case: the second is renamed
    fourth = Action("go", (), ((Atom("x"), ()),), requires=(Struct("=", (Atom("Huey"), Num(-3))), Struct("=", (Atom("huey"), Num(-2)))))
    result = export_theory(Theory((fourth,)), "random", unsafe=True)
    assert "(= (Huey) (- 0 3))" in result.text and "(= (huey-1) (- 0 2))" in result.text, result.text
    path.write_text(result.text)
    assert len(pddl.parse_domain(str(path)).actions) == 1, result.text


@settings(deadline=None, max_examples=40)
@given(st.lists(actions, max_size=3))
def test_any_theory_exports_to_parsable_pddl(tmp_path_factory, acts):
    for unsafe in (True, False):
        result = export_theory(Theory(tuple(acts)), "random", unsafe=unsafe)
        comments = sum(line.strip().startswith("; left out:") for line in result.text.splitlines())
        assert result.left_out + result.actions_left_out == comments
        path = tmp_path_factory.mktemp("pddl") / "random.pddl"
        path.write_text(result.text)
        domain = pddl.parse_domain(str(path))
        assert len(domain.actions) == len(acts) - result.actions_left_out
        assert result.actions_left_out == 0 or not unsafe


def test_only_the_stated_effects_declare_what_they_read(tmp_path):
    """`; also fits:` alternatives are comments: the objects and functions they read are not declared."""
    learned = tmp_path / "l.pl"
    runner = CliRunner()
    args = ["learn", "data/logistics/states.pl", "data/logistics/actions.pl", "--bk", "data/logistics/domain.pl"]
    assert runner.invoke(main, [*args, "-q", "-o", str(learned)]).exit_code == 0
    text = export_theory(read_theory_file(learned), unsafe=True).text
    assert "; also fits: (increase (fuel ?p1) (* (distance l3 l4) (weight p2)))" in text
    assert "(:constants" not in text  # no stated effect (and, without --conditions, no precondition) names an object
