"""The objects of an imported state entry are written untyped: they are its key (docs/planning.md#import).

A state entry ``[at, truck1, city2, 1:bool]`` names the feature
``at(truck1, city2)``; a feature id holds no types, so typing the objects
there (``truck1:truck``, as the import wrote them before) cannot change what
is learned, and only costs the reader a type per object.  These tests check
that on the plans and trajectories of tests/plans-and-trajectories/: the logs
as imported and the same logs with every state object typed (its type in the
actions, else the declared type of its position) learn byte-identical
theories, with and without ``--conditions``, and ``evolt check`` finds no
mixed key types in the imported logs (the typed ones have them: a depot and
a city at one position of ``at``).
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from click.testing import CliRunner

from evolt_cli.cli import main

CASES = Path(__file__).resolve().parent / "plans-and-trajectories"
_ENTRY = re.compile(r"^(    \[)(.*?)(\],?)$", re.M)


def _run(*args: str):
    return CliRunner().invoke(main, list(args))


def _body(text: str) -> str:
    return re.sub(r"^%.*\n", "", text, flags=re.M)


def _typed(states: str, actions: str, domain_pl: str) -> str:
    """``states`` with every object of an entry typed: its type in ``actions``, else its position's declared type."""
    of = dict(re.findall(r"([a-z][\w-]*):([a-z]\w*)", "".join(line for line in actions.splitlines() if line.startswith("action("))))
    signature = {name.strip("'"): [t.strip() for t in args.split(",")] if args.strip() else []
                 for name, args in re.findall(r"^pddl_(?:predicate|function)\(([^,]+), \[(.*)\]\)\.$", domain_pl, re.M)}

    def entry(m: re.Match) -> str:
        name, *objs, value = m.group(2).split(", ")
        declared = signature[name.strip("'")]
        assert len(declared) == len(objs), m.group(0)
        typed = [f"{o}:{of.get(o, t)}" for o, t in zip(objs, declared)]
        return m.group(1) + ", ".join([name, *typed, value]) + m.group(3)

    out, count = _ENTRY.subn(entry, states)
    assert count > 0
    return out


@pytest.mark.parametrize("domain", ["fleet", "gridbot"])
@pytest.mark.parametrize("source", ["plans", "trajectories"])
def test_untyped_state_objects_learn_what_typed_ones_do(domain, source, tmp_path):
    folder = CASES / domain
    problems = sorted(folder.glob(f"{domain}-*.pddl"))
    inputs = ([str(p) for problem in problems for p in (problem, problem.with_suffix(".plan"))] if source == "plans"
              else [str(problem.with_suffix(".trajectory")) for problem in problems])
    out = tmp_path / "imported"
    done = _run("import", "pddl", str(folder / "domain.pddl"), *inputs, "-o", str(out))
    assert done.exit_code == 0, done.output
    states, actions, bk = ((out / n).read_text() for n in ("states.pl", "actions.pl", "domain.pl"))
    assert not re.search(r"^    \[[^\]]*[a-z]:[a-z][^\]]*, [^\]]*\],?$", states.replace(":bool]", "]").replace(":num]", "]"), re.M)
    typed = tmp_path / "typed"
    typed.mkdir()
    (typed / "states.pl").write_text(_typed(states, actions, bk))
    assert ":truck" in (typed / "states.pl").read_text() or ":robot" in (typed / "states.pl").read_text()
    for extra in ([], ["--conditions"]):
        theories = []
        for logs in (out, typed):
            result = _run("learn", str(logs / "states.pl"), str(out / "actions.pl"), "--bk", str(out / "domain.pl"), "-q", *extra)
            assert result.exit_code == 0, result.output
            theories.append(_body(result.stdout))
        assert theories[0] == theories[1], extra
        assert "action_theory(" in theories[0]


def test_check_sees_one_type_per_key_position(tmp_path):
    folder = CASES / "fleet"
    problems = sorted(folder.glob("fleet-*.pddl"))
    out = tmp_path / "imported"
    pairs = [str(p) for problem in problems for p in (problem, problem.with_suffix(".plan"))]
    assert _run("import", "pddl", str(folder / "domain.pddl"), *pairs, "-o", str(out)).exit_code == 0
    typed = tmp_path / "typed"
    typed.mkdir()
    (typed / "states.pl").write_text(_typed(*((out / n).read_text() for n in ("states.pl", "actions.pl", "domain.pl"))))
    plain = _run("check", str(out / "states.pl"), str(out / "actions.pl"), "--bk", str(out / "domain.pl"))
    assert plain.exit_code == 0 and "has type" not in plain.output, plain.output
    mixed = _run("check", str(typed / "states.pl"), str(out / "actions.pl"), "--bk", str(out / "domain.pl"))
    assert "component 2 of at has type" in mixed.output, mixed.output  # a depot and a city: what the typed layout warned
