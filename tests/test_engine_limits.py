"""Nothing in background knowledge hangs a run or crashes it (issue 11, docs/background-knowledge.md#step-limit-and-errors).

Each case is a BK clause that used to loop, build a huge term, compute a huge
number or crash with a Python exception.  It is proved by the engine directly
(both ways, machine and compiler), under an alarm that fails the test if the
proof does not return within a few seconds, and also given as an extra
``--bk`` file to ``evolt learn`` on the robot example, in a subprocess with a
timeout: the run must end, exit 0, print the expected warning (or none, where
the clause simply fails) and never a traceback.
"""

from __future__ import annotations

import gc
import signal
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import pytest

from evolt_cli.knowledge.bk import knowledge_from_terms, load_bk
from evolt_cli.knowledge.engine import Context, Engine
from evolt_cli.sld.tolerance import Tolerance
from evolt_cli.knowledge.types import Value
from evolt_cli.syntax.parser import parse_text
from evolt_cli.syntax.terms import Num

ROOT = Path(__file__).resolve().parent.parent

# name, clause, what the proof gives: "fails" (quietly), "steps" (step-limit warning), or an error's words
CASES = [
    ("cy", "cy(X:num, Y:num) :- A = f(A), B = f(B), A = B.", "fails"),  # the occurs check
    ("cl", "cl(X:num, Y:num) :- L = [a|L], length(L, _).", "fails"),
    ("cm", "cm(X:num, Y:num) :- L = [a|L], member(Y, L).", "fails"),
    ("cn", "cn(X:num, Y:num) :- L = [a|L], nth0(5, L, Y), nth1(I, L, Y).", "fails"),
    ("ch", "ch(X:num, Y:num) :- same(A, f(A)).\nsame(Z, Z).", "fails"),  # head unification too
    ("lh", "lh(X:num, Y:num) :- length(L, 100000000).", "steps"),
    ("ln", "ln(X:num, Y:num) :- nth0(100000000, L, X).", "steps"),
    ("l1", "l1(X:num, Y:num) :- nth1(100000000, L, X).", "steps"),
    ("ph", "ph(X:num, Y:num) :- Y =:= X + 10 ** (10 ** 10).", "evaluation error in ph/2: integer too large"),
    ("pm", "pm(X:num, Y:num) :- Z is 7 ** 100000, Y =:= X + Z.", "evaluation error in pm/2: integer too large"),
    ("mp", "mp(X:num, Y:num) :- member(Y, L), fail.", "steps"),
    ("lp", "lp(X:num, Y:num) :- length(L, N), fail.", "steps"),
    ("bg", "bg(X:num, Y:num) :- Y =:= X + 10 ** 400.", "fails"),
    ("bf", "bf(X:num, Y:num) :- Y =:= X + 0.5 + 10 ** 400.", "evaluation error in bf/2: float overflow"),
    ("cx", "cx(X:num, Y:num) :- Y =:= X + (-8) ** 0.5.", "evaluation error in cx/2: undefined"),
    ("cs", "cs(X:num, Y:num) :- Y =:= X + C * (-8) ** 0.5.", "evaluation error in cs/2: undefined"),
]


@contextmanager
def within(seconds: int):
    """Fail (instead of hanging the suite) when the block runs longer than ``seconds``."""

    def stop(signum, frame):
        raise TimeoutError(f"still running after {seconds} s")

    old = signal.signal(signal.SIGALRM, stop)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def _num(x) -> Value:
    return Value(Num(x), "num")


@pytest.mark.parametrize("compiled", [False, True])
@pytest.mark.parametrize("name, text, expected", CASES, ids=[c[0] for c in CASES])
def test_a_bad_clause_ends_quickly_with_a_warning_or_fails(name, text, expected, compiled):
    bk = knowledge_from_terms(parse_text(text, "extra.pl"))
    engine = Engine(bk, max_steps=100_000, compile=compiled)
    relation = bk.candidates[(name, 2)]
    start = time.monotonic()
    with within(20):
        outcome = engine.prove(relation, (_num(100), _num(97)), Context())
    assert time.monotonic() - start < 20
    assert outcome.solutions == ()
    if expected == "fails":
        assert not outcome.step_limited and outcome.error is None
        assert engine.warnings == []
    elif expected == "steps":
        assert outcome.step_limited
        assert "exceeded the step limit" in engine.warnings[0].message
    else:
        assert outcome.error is not None and expected in str(outcome.error)
        assert str(outcome.error).startswith("extra.pl:1:1: ")  # the clause's file and line
    assert len(engine.warnings) <= 1  # once per relation


def test_an_error_is_reported_once_per_relation():
    bk = knowledge_from_terms(parse_text("cx(X:num, Y:num) :- Y =:= X + (-8) ** 0.5.", "extra.pl"))
    engine = Engine(bk)
    for x in range(5):
        engine.prove(bk.candidates[("cx", 2)], (_num(x), _num(1)), Context())
    assert len(engine.warnings) == 1


def test_partial_lists_grow_in_linear_time():
    """The k-th solution of member/2 on an unbound list costs O(1) more, not O(k)."""
    bk = knowledge_from_terms(parse_text("mp(X:num, Y:num) :- member(Y, L), fail.", "extra.pl"))
    times = []
    for steps in (20_000, 80_000):
        best = float("inf")
        for _ in range(3):  # best of 3, the collector off: a full collection of a long session's heap is no growth
            engine = Engine(bk, max_steps=steps)
            gc.collect()
            gc.disable()
            try:
                start = time.process_time()
                with within(30):
                    engine.prove(bk.candidates[("mp", 2)], (_num(1), _num(2)), Context())
                best = min(best, time.process_time() - start)
            finally:
                gc.enable()
        times.append(best)
    assert times[1] < 4 * times[0] * 2 + 0.5  # quadratic growth would be 16x


def test_member_and_length_still_enumerate_partial_lists_in_order():
    bk = knowledge_from_terms(
        parse_text(
            """first(X:num, Y:num) :- ( member(a, L), nth0(2, L, Z), Z == a -> nth0(1, L, W), var(W) ; fail ).
               lens(X:num, Y:num) :- ( length(L, N), N >= 3 -> Y =:= N ; fail ).""",
            "extra.pl",
        )
    )
    engine = Engine(bk)
    assert engine.prove(bk.candidates[("first", 2)], (_num(1), _num(2)), Context()).proved
    assert engine.prove(bk.candidates[("lens", 2)], (_num(1), _num(3)), Context()).proved
    assert not engine.prove(bk.candidates[("lens", 2)], (_num(1), _num(4)), Context()).proved


def test_huge_integers_compare_within_the_tolerance_without_overflow():
    tol = Tolerance()
    assert tol.eq(10**400, 10**400 + 1)
    assert not tol.eq(10**400, 2 * 10**400)
    assert not tol.eq(10**400, 1.5) and not tol.eq(1.5, 10**400)
    assert not tol.eq(float("inf"), 10**400)
    assert tol.terms_eq(Num(10**400), Num(10**400 + 7))


def _learn(*extra: str, logs=("data/robot/states.pl", "data/robot/actions.pl"), out=None) -> subprocess.CompletedProcess:
    args = [sys.executable, "-m", "evolt_cli", "learn", *logs, "--bk", "bk/robot.pl"]
    if out is not None:
        args += ["-o", str(out)]
    for path in extra:
        args += ["--bk", path]
    return subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize(
    "name, text, expected", [c for c in CASES if c[0] in ("cy", "cl", "lh", "ln", "ph", "mp", "bg", "bf", "cx")]
)
def test_each_case_as_an_extra_bk_file_ends_with_a_warning_and_no_traceback(tmp_path, name, text, expected):
    extra = tmp_path / "extra.pl"
    extra.write_text(text + "\n", encoding="utf-8")
    run = _learn(str(extra), out=tmp_path / "o.pl")
    assert run.returncode == 0, run.stderr
    assert "Traceback" not in run.stderr
    if expected == "fails":
        assert f"{name}/2" not in run.stderr
    elif expected == "steps":
        assert f"warning: proving {name}/2 exceeded the step limit" in run.stderr
    else:
        assert f"extra.pl:1:1: warning: {expected}" in run.stderr


def test_a_logged_integer_beyond_the_floats_is_no_crash(tmp_path):
    big = 10**400
    states = tmp_path / "states.pl"
    states.write_text(
        "".join(f"state_spec({t}, [[c, {v}:num], [d, 1:num]]).\n" for t, v in
                [(1, big), (3, big + 1), (5, 2 * big + 1), (7, 2 * big + 2)]),  # fmt: skip
        encoding="utf-8",
    )
    actions = tmp_path / "actions.pl"
    actions.write_text("action(inc, 2, []).\naction(inc, 4, []).\naction(inc, 6, []).\n", encoding="utf-8")
    run = _learn(logs=(str(states), str(actions)), out=tmp_path / "o.pl")
    assert run.returncode == 0, run.stderr
    assert "Traceback" not in run.stderr
    assert "action_preserves(inc, [d])." in (tmp_path / "o.pl").read_text(encoding="utf-8")  # c changes sometimes: not preserved


def test_one_bad_line_reports_its_cause_not_its_consequences(tmp_path):
    bad = tmp_path / "bad.pl"
    bad.write_text("type(pos3, [num, num, num].\ngood1(X:pos3, Y:pos3) :- X = Y.\n", encoding="utf-8")
    run = _learn(str(bad))
    assert run.returncode == 2
    assert "bad.pl:1:" in run.stderr and "missing ')'" in run.stderr
    assert "unknown type" not in run.stderr
    assert "Traceback" not in run.stderr


def test_unknown_types_are_reported_once_the_file_parses(tmp_path):
    good = tmp_path / "good.pl"
    good.write_text("good1(X:pos3, Y:pos3) :- X = Y.\n", encoding="utf-8")
    with pytest.raises(Exception, match="unknown type 'pos3'"):
        load_bk([str(good)])


@pytest.mark.parametrize("log, what", [("data/robot/states.pl", "states"), ("data/robot/actions.pl", "actions")])
def test_a_log_given_as_background_knowledge_is_a_clear_error(log, what):
    run = _learn(log)
    assert run.returncode == 2
    assert f"this file holds logged {what}, not background knowledge: give it as a log, not after --bk" in run.stderr
    assert "Traceback" not in run.stderr


def test_load_bk_refuses_a_states_file():
    with pytest.raises(Exception, match="logged states"):
        load_bk([str(ROOT / "data" / "robot" / "states.pl")])


@pytest.mark.parametrize("name, text, expected", CASES, ids=[c[0] for c in CASES])
def test_both_ways_of_proving_share_the_limits(name, text, expected):
    bk = knowledge_from_terms(parse_text(text, "extra.pl"))
    relation = bk.candidates[(name, 2)]
    outcomes = []
    for compiled in (False, True):
        engine = Engine(bk, max_steps=5_000, compile=compiled)
        with within(20):
            outcome = engine.prove(relation, (_num(100), _num(97)), Context())
        outcomes.append((outcome.solutions, outcome.step_limited, str(outcome.error), engine.steps))
    assert outcomes[0] == outcomes[1]
