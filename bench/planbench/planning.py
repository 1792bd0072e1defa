"""The planner, the validator and the simulator of the planning check.

* `solve` runs ENHSP (the jar that the PyPI package ``up-enhsp`` ships, on
  Java) on a domain and problem file exactly as written -- so a learned domain
  is parsed by the planner itself, not rewritten first -- with the search
  that ``up-enhsp`` uses by default (greedy best-first on h_add) and naive
  grounding (see `solve`), and reads the plan file it writes.
* `validate` replays a plan in a domain with unified-planning's
  ``SequentialPlanValidator``: every step's preconditions are checked in the
  state the previous steps made, and the goal in the last state.  Numbers are
  exact rationals there.  A step naming an action or object the domain does
  not know makes the plan invalid too.
* `simulate` replays a plan with unified-planning's sequential simulator and
  returns every state, each as a mapping from ground atoms and numeric
  fluents to their values; `trajectory_text` writes such a run in the
  trajectory format `evolt import pddl` reads (``(:init ...)``, then
  ``(operator: ...)`` and ``(:state ...)`` alternately).  A run may hold
  failed steps: an attempted action that was not applicable, logged with the
  state unchanged.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import time
import warnings
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Callable

Value = int | Fraction | bool
State = dict[tuple[str, ...], Value]


def missing() -> str | None:
    """Why the planning check cannot run here (None when Java, ENHSP and unified-planning are present)."""
    if shutil.which("java") is None:
        return "java is not installed (Debian: default-jre-headless)"
    try:
        import unified_planning  # noqa: F401
        import up_enhsp  # noqa: F401
    except ImportError as exc:
        return f"{exc.name} is not installed (pip install -e '.[plan]')"
    return None


def enhsp_jar() -> str:
    from up_enhsp.enhsp_planner import ENHSP_JAR

    return ENHSP_JAR


@dataclass
class Solved:
    """What one planner call gave: status solved / unsolvable / timeout / error, the plan, the time."""

    status: str
    plan: list[str] | None
    seconds: float
    message: str = ""


def solve(domain: Path, problem: Path, plan_file: Path, timeout: float) -> Solved:
    """Run ENHSP on `domain` and `problem`; the plan (one ``(name args)`` a line) is also left in `plan_file`."""
    plan_file.unlink(missing_ok=True)
    cmd = ["java", "-Xmx2g", "-jar", enhsp_jar(), "-o", str(domain), "-f", str(problem), "-sp", str(plan_file), "-npm"]
    # naive grounding: ENHSP's default (internal) grounding takes time exponential in the number of numeric
    # preconditions of an action (0.15, 0.26, 1.1, 16.6 s for 0 .. 3 per action of a learned fleet domain; out of
    # 2 GB of heap with all 40 of them); naive grounding makes every action instance and takes well under a second
    cmd += ["-h", "hadd", "-s", "gbfs", "-gro", "naive"]
    start = time.perf_counter()
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return Solved("timeout", None, time.perf_counter() - start, f"no answer within {timeout:g} s")
    seconds = time.perf_counter() - start
    out = done.stdout + done.stderr
    if "Problem Solved" in out and plan_file.exists():
        steps = [line.strip().lower() for line in plan_file.read_text().splitlines() if line.strip().startswith("(")]
        return Solved("solved", steps, seconds)
    if "unsolvable" in out.lower() or "goal is not reachable" in out.lower():
        return Solved("unsolvable", None, seconds, "the planner proved there is no plan")
    tail = [line for line in out.splitlines() if line.strip()][-6:]
    return Solved("error", None, seconds, " | ".join(tail)[:600])


def pddl_package_reads(domain: Path) -> str:
    """"ok", or the first line of the error with which the PyPI ``pddl`` package rejects the domain file."""
    try:
        from pddl import parse_domain
    except ImportError:
        return "not checked: the pddl package is not installed"
    try:
        parse_domain(str(domain))
    except Exception as exc:  # the package raises lark's and its own errors
        return f"rejected: {str(exc).strip().splitlines()[0][:300] if str(exc).strip() else type(exc).__name__}"
    return "ok"


def _reader():
    import unified_planning.shortcuts as ups
    from unified_planning.io import PDDLReader

    ups.get_environment().credits_stream = None
    return PDDLReader()


def read_problem(domain: Path, problem: Path):
    """The unified-planning problem of a domain and problem file."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return _reader().parse_problem(str(domain), str(problem))


def validate(domain: Path, problem: Path, steps: list[str]) -> tuple[bool, str]:
    """Is the plan `steps` applicable from the initial state and does it reach the goal, in `domain`?"""
    from unified_planning.engines.plan_validator import SequentialPlanValidator
    from unified_planning.engines.results import ValidationResultStatus

    task = read_problem(domain, problem)
    try:
        plan = _reader().parse_plan_string(task, "\n".join(steps) + "\n")
    except Exception as exc:  # an unknown action or object, a wrong arity: the plan is not one of this domain's
        return False, f"the plan does not read in the true domain: {exc}"
    validator = SequentialPlanValidator()
    validator.skip_checks = True  # undefined numeric fluents are allowed; reading one makes the step invalid
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = validator.validate(task, plan)
    if result.status == ValidationResultStatus.VALID:
        return True, ""
    return False, " ".join(m.message for m in result.log_messages or [])[:600]


def _key(fluent_expr) -> tuple[str, ...]:
    return (fluent_expr.fluent().name, *(str(a) for a in fluent_expr.args))


def _state(task, up_state) -> State:
    out: State = {}
    for expr in task.initial_values:
        try:
            value = up_state.get_value(expr).constant_value()
        except Exception:  # an undefined numeric fluent
            continue
        out[_key(expr)] = value if isinstance(value, bool) else Fraction(value)
    return out


def simulate(
    domain: Path,
    problem: Path,
    steps: list[str],
    failures: Callable[[State], list[str]] | None = None,
    chance: Callable[[], float] | None = None,
    rate: float = 0.0,
) -> tuple[State, list[tuple[str, State]]]:
    """The initial state and, per step, the step and the state after it.

    With `failures`, before each plan step (with probability `rate`, drawn by
    `chance`) one of the steps that `failures` proposes in the current state
    and that is not applicable there is logged too, with the state unchanged.
    """
    from unified_planning.engines.sequential_simulator import UPSequentialSimulator

    task = read_problem(domain, problem)
    plan = _reader().parse_plan_string(task, "\n".join(steps) + "\n")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sim = UPSequentialSimulator(task, error_on_failed_checks=False)
    current = sim.get_initial_state()
    first = _state(task, current)
    run: list[tuple[str, State]] = []
    for step, ai in zip(steps, plan.actions):
        if failures is not None and chance is not None and chance() < rate:
            here = _state(task, current)
            for bad in failures(here):
                (bad_ai,) = _reader().parse_plan_string(task, bad + "\n").actions
                if not sim.is_applicable(current, bad_ai.action, bad_ai.actual_parameters):
                    run.append((bad, here))
                    break
        nxt = sim.apply(current, ai.action, ai.actual_parameters)
        if nxt is None:
            raise ValueError(f"step {step} of the plan is not applicable in {problem}")
        current = nxt
        run.append((step, _state(task, current)))
    return first, run


def number_text(value: Fraction) -> str:
    """An exact decimal (the trajectory format has no fractions)."""
    if value.denominator == 1:
        return str(value.numerator)
    d, twos, fives = value.denominator, 0, 0
    while d % 2 == 0:
        d, twos = d // 2, twos + 1
    while d % 5 == 0:
        d, fives = d // 5, fives + 1
    if d != 1:
        raise ValueError(f"{value} has no exact decimal form")
    places = max(twos, fives)
    scaled = value * 10**places
    sign = "-" if scaled < 0 else ""
    digits = str(abs(scaled.numerator)).rjust(places + 1, "0")
    return f"{sign}{digits[:-places]}.{digits[-places:]}"


def state_text(state: State) -> str:
    parts = [f"(= ({' '.join(k)}) {number_text(v)})" for k, v in sorted(state.items()) if not isinstance(v, bool)]
    parts += [f"({' '.join(k)})" for k, v in sorted(state.items()) if v is True]
    return " ".join(parts)


def trajectory_text(title: str, first: State, run: list[tuple[str, State]]) -> str:
    """The run in the trajectory format of N-SAM and SAM that `evolt import pddl` reads."""
    lines = [f"; {title}", f"((:init {state_text(first)})"]
    for step, state in run:
        lines.append(f"(operator: {step})")
        lines.append(f"(:state {state_text(state)})")
    lines[-1] += ")"
    return "\n".join(lines) + "\n"


def environment_note() -> str:
    """The Java version, for the results file."""
    try:
        done = subprocess.run(["java", "-version"], capture_output=True, text=True, timeout=30, env=dict(os.environ))
        return (done.stderr or done.stdout).splitlines()[0]
    except (OSError, subprocess.TimeoutExpired, IndexError):
        return "unknown"


@dataclass
class Declared:
    """What a domain file declares that a problem must agree with."""

    name: str
    typed: bool
    constants: frozenset[str]
    symbols: frozenset[str]


def sexprs(text: str) -> list:
    """The S-expressions of PDDL text as nested lists of lower-cased atoms (comments dropped)."""
    text = "\n".join(line.split(";", 1)[0] for line in text.splitlines()).lower()
    stack: list[list] = [[]]
    for token in text.replace("(", " ( ").replace(")", " ) ").split():
        if token == "(":
            stack.append([])
        elif token == ")" and len(stack) > 1:
            done = stack.pop()
            stack[-1].append(done)
        else:
            stack[-1].append(token)
    return stack[0]


def declared(domain_text: str) -> Declared:
    """The name, typing, constants and predicate / function names of a domain."""
    (define,) = [x for x in sexprs(domain_text) if isinstance(x, list) and x and x[0] == "define"][:1] or [[]]
    name, typed, constants, symbols = "unknown", False, set(), set()
    for part in define[1:]:
        if not isinstance(part, list) or not part:
            continue
        if part[0] == "domain" and len(part) > 1:
            name = part[1]
        elif part[0] == ":types":
            typed = len(part) > 1
        elif part[0] == ":constants":
            words = part[1:]
            constants |= {w for i, w in enumerate(words) if w != "-" and (i == 0 or words[i - 1] != "-")}
        elif part[0] in (":predicates", ":functions"):
            symbols |= {x[0] for x in part[1:] if isinstance(x, list) and x}
    return Declared(name, typed, frozenset(constants), frozenset(symbols))


def replay(true_domain: Path, true_problem: Path, learned_domain: Path, learned_problem: Path, steps: list[str]) -> dict:
    """The true domain's plan, step by step, against the learned domain.

    Each step is taken in the state the true domain reaches before it, copied
    into the learned domain: is it applicable there (the learned preconditions
    allow what truly works), and is the state it leads to the true one (on the
    fluents both domains have)?  Counts, the first difference seen, and per
    conjunct of a learned precondition how many refused steps it made false
    (``refused_by``: "action: conjunct" to a count).
    """
    from unified_planning.engines.sequential_simulator import UPSequentialSimulator
    from unified_planning.model.state import UPState

    out = {"steps": len(steps), "allowed": 0, "same_effects": 0, "first_difference": ""}
    truth = read_problem(true_domain, true_problem)
    try:
        learned = read_problem(learned_domain, learned_problem)
    except Exception as exc:  # unified-planning's reader is stricter than the planner's on some files
        out["first_difference"] = f"unified-planning does not read the learned domain: {str(exc)[:200]}"
        return out
    from planbench import compare

    mine_domain = compare.read_domain(learned_domain.read_text())
    refused: dict[str, int] = {}
    em = learned.environment.expression_manager
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        tsim = UPSequentialSimulator(truth, error_on_failed_checks=False)
        lsim = UPSequentialSimulator(learned, error_on_failed_checks=False)
    current = tsim.get_initial_state()
    for step in steps:
        (tai,) = _reader().parse_plan_string(truth, step + "\n").actions
        before = _state(truth, current)
        after = tsim.apply(current, tai.action, tai.actual_parameters)
        try:
            (lai,) = _reader().parse_plan_string(learned, step + "\n").actions
            values = {}
            for expr in learned.initial_values:
                v = before.get(_key(expr))
                if v is not None:
                    values[expr] = em.Bool(v) if isinstance(v, bool) else em.Real(Fraction(v))
            lstate = UPState(values, learned)
            ok = lsim.is_applicable(lstate, lai.action, lai.actual_parameters)
        except Exception as exc:  # an action the export left out, or a fluent the learned domain reads but lacks
            ok, why = False, f"{step}: {str(exc)[:200]}"
        else:
            why = f"{step}: not applicable in the learned domain"
            name, *args = step.strip("()").split()
            if not ok and name in mine_domain.actions:
                false = compare.refused_by(mine_domain.actions[name], args, before, mine_domain.functions)
                for c in false:
                    key = f"{name}: {c}"
                    refused[key] = refused.get(key, 0) + 1
                why += f" (false there: {'; '.join(false)[:300]})"
        if ok:
            out["allowed"] += 1
            mine, real = _state(learned, lsim.apply(lstate, lai.action, lai.actual_parameters)), _state(truth, after)
            wrong = sorted(k for k in mine if k in real and mine[k] != real[k])
            if not wrong:
                out["same_effects"] += 1
            elif not out["first_difference"]:
                k = wrong[0]
                out["first_difference"] = f"{step}: {' '.join(k)} is {real[k]} in the true domain, {mine[k]} in the learned"
        elif not out["first_difference"]:
            out["first_difference"] = why
        current = after
    out["refused_by"] = dict(sorted(refused.items(), key=lambda kv: (-kv[1], kv[0])))
    return out
