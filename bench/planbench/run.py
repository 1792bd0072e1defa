"""The planning check: does a planner find plans that work with the domain EVOLT learned?

    make planbench                      # = python bench/planbench/run.py
    .venv/bin/python bench/planbench/run.py --domains fleet,rover --train 12 --test 10

Per domain of ``bench/planbench/domains/`` (true domains, written by hand):

1. generate the training problems (seeds 1, 2, ...) and the held-out ones
   (seeds 1001, 1002, ...) with `problems.GENERATORS`;
2. solve each training problem with ENHSP under the true domain, and turn its
   plan into a log: ``evolt import pddl DOMAIN (PROBLEM PLAN)...`` where the
   import reads plans (``--via plans``), or else a trajectory that
   unified-planning's simulator writes, imported as ``evolt import pddl
   DOMAIN TRAJECTORY...``.  The rover domain's logs also hold failed steps
   (an attempted action that was not applicable, logged with nothing
   changed), which only a trajectory can carry;
3. ``evolt learn --conditions``, then ``evolt export pddl``;
4. solve every held-out problem with ENHSP under the true domain and under the
   learned one, and validate every plan found with the learned domain in the
   true domain (unified-planning's sequential plan validator).

The targets (checked per domain): every plan found with the learned domain is
valid in the true domain, and the learned domain solves (with a valid plan) at
least 90 % of the held-out problems the true domain solves.  Results go to
``OUT/results.json`` and ``OUT/results.md``; every file of the run (problems,
plans, logs, theory, learned domain) stays under ``OUT/DOMAIN/``.
"""

from __future__ import annotations

import argparse
import collections
import datetime as dt
import json
import random
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Callable

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
from planbench import compare, planning, problems  # noqa: E402  (bench/planbench/)

ROOT = HERE.parent.parent
DOMAINS = HERE / "domains"
# training problems per domain (README.md, "Training size": the fewest of 12, 24, 40, 60, 150 measured to meet the
# targets; counters' rare corners, a counter near a high bound, need many)
DEFAULT_TRAIN = {"fleet": 60, "gridbot": 40, "counters": 150, "rover": 40, "visits": 40}


def rover_failures(rng: random.Random):
    """Steps the rover may have tried in a state although they were not applicable there."""

    def propose(state: planning.State) -> list[str]:
        (here,) = [k[2] for k, v in state.items() if k[0] == "at" and v is True]
        battery = state[("battery", "rover1")]
        out = [f"(drive rover1 {here} {k[2]})" for k, v in state.items()
               if k[0] == "path" and k[1] == here and v is True and battery < state.get(("energy", here, k[2]), 0)]
        if state.get(("rock", here)) is not True:
            out.append(f"(sample rover1 {here})")
        if state.get(("sunny", here)) is True and battery > 5:
            out.append(f"(recharge rover1 {here})")
        rng.shuffle(out)
        return out

    return propose


FAILURES = {"rover": (rover_failures, 0.5)}  # domain: (proposer of failed steps, chance per plan step)


def evolt(*args: str, timeout: float) -> subprocess.CompletedProcess:
    """Run the evolt CLI; a command that outlives `timeout` is stopped and reported as failed (exit code -1)."""
    cmd = [sys.executable, "-m", "evolt_cli", *args]
    try:
        return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=ROOT)
    except subprocess.TimeoutExpired:
        return subprocess.CompletedProcess(cmd, -1, "", f"error: evolt {args[0]} did not finish within {timeout:g} s\n")


def first_error(done: subprocess.CompletedProcess) -> str:
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    return next((line for line in lines if "error" in line), lines[0] if lines else f"exit {done.returncode}")[:400]


def make_logs(
    name: str, domain: Path, train: list[problems.Problem], work: Path, via: str, timeout: float, evolt_timeout: float
) -> dict:
    """Solve the training problems, write their plans and logs, import them; returns what happened."""
    (work / "train").mkdir(parents=True, exist_ok=True)
    pairs: list[str] = []
    trajectories: list[str] = []
    steps = failed = 0
    seen: collections.Counter[str] = collections.Counter()
    for p in train:
        pf = work / "train" / f"{p.name}.pddl"
        pf.write_text(p.pddl())
        got = planning.solve(domain, pf, work / "train" / f"{p.name}.plan", timeout)
        if got.plan is None:
            continue
        rng = random.Random(f"{name}-failures-{p.name}")
        proposer, rate = FAILURES.get(name, (None, 0.0))
        first, run = planning.simulate(domain, pf, got.plan, proposer(rng) if proposer else None, rng.random, rate)
        failed += len(run) - len(got.plan)
        seen.update(step.strip("()").split()[0] for step, _ in run)
        steps += len(run)
        tf = work / "train" / f"{p.name}.trajectory"
        tf.write_text(planning.trajectory_text(f"{p.name}: ENHSP's plan under the true domain, simulated", first, run))
        trajectories.append(str(tf))
        pairs += [str(pf), str(work / "train" / f"{p.name}.plan")]
    info = {"training_problems": len(train), "training_plans": len(trajectories), "logged_steps": steps, "failed_steps": failed}
    info["training_actions"] = dict(sorted(seen.items()))
    info["unseen_actions"] = sorted(set(re.findall(r"\(:action\s+([^\s()]+)", domain.read_text().lower())) - set(seen))
    out = work / "logs"
    used = "trajectories"
    if via == "plans" and failed == 0 and pairs:
        done = evolt("import", "pddl", str(domain), *pairs, "-o", str(out), timeout=evolt_timeout)
        if done.returncode == 0:
            used = "plans"
        else:
            info["plans_import_error"] = first_error(done)
    # from trajectories: the log itself, or (plans read) the log to compare with
    target = out if used == "trajectories" else work / "logs-trajectories"
    done = evolt("import", "pddl", str(domain), *trajectories, "-o", str(target), timeout=evolt_timeout)
    if done.returncode != 0:
        info["error"] = f"evolt import pddl (trajectories): {first_error(done)}"
    info["imported_from"] = used
    return info


def learn(
    logs: Path, theory: Path, timeout: float, *options: str, bk: Path | None = None
) -> tuple[subprocess.CompletedProcess, float]:
    start = time.perf_counter()
    bk = bk or logs / "domain.pl"
    done = evolt("learn", str(logs / "states.pl"), str(logs / "actions.pl"), "--bk", str(bk), "-q", *options,
                 "-o", str(theory), timeout=timeout)
    return done, round(time.perf_counter() - start, 2)


def theory_body(path: Path) -> list[str]:
    """A theory file without its comment lines (the header names the input files)."""
    return [line for line in path.read_text().splitlines() if not line.startswith("%")]


def learn_and_export(work: Path, timeout: float, compare_import: bool = False) -> dict:
    """learn --conditions, export pddl; also what learning costs without --conditions, and whether the log
    imported from problems and plans learns the theory that their trajectories learn."""
    logs, info = work / "logs", {}
    done, info["learn_seconds"] = learn(logs, work / "theory.pl", timeout, "--conditions")
    if done.returncode != 0:
        info["error"] = f"evolt learn --conditions: {first_error(done)}"
        return info
    done = evolt("export", "pddl", str(work / "theory.pl"), "--bk", str(logs / "domain.pl"), "-o", str(work / "learned.pddl"),
                 timeout=timeout)
    if done.returncode != 0:
        info["error"] = f"evolt export pddl: {first_error(done)}"
        return info
    info["export_notes"] = [line for line in done.stderr.splitlines() if line.strip()]
    # everything the theory states in PDDL, safe for a planner or not: what the effects check reads as "learned"
    done = evolt("export", "pddl", str(work / "theory.pl"), "--bk", str(logs / "domain.pl"), "--unsafe",
                 "-o", str(work / "learned-unsafe.pddl"), timeout=timeout)
    if done.returncode != 0:
        info["error"] = f"evolt export pddl --unsafe: {first_error(done)}"
        return info
    info["pddl_package"] = planning.pddl_package_reads(work / "learned.pddl")
    done, seconds = learn(logs, work / "theory-plain.pl", timeout)
    info["learn_plain_seconds"] = seconds if done.returncode == 0 else None
    if compare_import and (work / "logs-trajectories").is_dir():
        # with the BK of the import from problems: a trajectory does not say which function a metric names
        done, _ = learn(work / "logs-trajectories", work / "theory-trajectories.pl", timeout, "--conditions",
                        bk=logs / "domain.pl")
        same = done.returncode == 0 and theory_body(work / "theory.pl") == theory_body(work / "theory-trajectories.pl")
        info["plans_learn_as_trajectories"] = same
    return info


def held_out(
    domain: Path, learned: Path | None, tests: list[problems.Problem], work: Path, timeout: float,
    states: list[tuple[list[tuple[str, str]], list[planning.State]]] | None = None,
) -> list[dict]:
    """Each held-out problem solved under both domains; learned-domain plans validated in the true one.  The
    states of the true plans (with the problem's typed objects) are added to `states` when it is given."""
    folder = work / "test"
    folder.mkdir(parents=True, exist_ok=True)
    decl = planning.declared(learned.read_text()) if learned is not None else None
    rows = []
    for p in tests:
        row: dict = {"problem": p.name}
        pf = folder / f"{p.name}.pddl"
        pf.write_text(p.pddl())
        truth = planning.solve(domain, pf, folder / f"{p.name}.true.plan", timeout)
        row.update(true=truth.status, true_seconds=round(truth.seconds, 2), true_length=len(truth.plan or []))
        if truth.plan is not None and states is not None:
            first, run = planning.simulate(domain, pf, truth.plan)
            states.append((p.objects, [first] + [state for _, state in run]))
        if decl is None:
            row["learned"] = "no learned domain"
            rows.append(row)
            continue
        lf = folder / f"{p.name}.learned-problem.pddl"
        known = decl.symbols.__contains__
        lf.write_text(p.pddl(domain=decl.name, typed=decl.typed, constants=decl.constants, known=known))
        row["facts_dropped"] = p.dropped(known)
        if truth.plan is not None:
            row["true_plan_in_learned"] = planning.replay(domain, pf, learned, lf, truth.plan)
        got = planning.solve(learned, lf, folder / f"{p.name}.learned.plan", timeout)
        row.update(learned=got.status, learned_seconds=round(got.seconds, 2), learned_length=len(got.plan or []))
        if got.message and got.status != "solved":
            row["learned_message"] = got.message
        if got.plan is not None:
            ok, why = planning.validate(domain, pf, got.plan)
            row["valid"] = ok
            if not ok:
                row["invalid_because"] = why
        rows.append(row)
    return rows


def run_domain(
    name: str, domain: Path, generate: Callable[[int], problems.Problem], train: int, test: int, out: Path, via: str,
    timeout: float, evolt_timeout: float = 900.0, compare_import: bool = False,
) -> dict:
    """The whole check for one domain: training seeds 1..train, held-out seeds 1001..1000+test."""
    start = time.perf_counter()
    work = out / name
    shutil.rmtree(work, ignore_errors=True)
    result: dict = {"domain": name}
    result.update(make_logs(name, domain, [generate(s) for s in range(1, train + 1)], work, via, timeout, evolt_timeout))
    learned = None
    if "error" not in result:
        result.update(learn_and_export(work, evolt_timeout, compare_import))
        learned = work / "learned.pddl" if "error" not in result else None
    states: list = []
    rows = held_out(domain, learned, [generate(1000 + s) for s in range(1, test + 1)], work, timeout, states)
    if learned is not None:
        truth = compare.read_domain(domain.read_text())
        objects, runs = [o for o, _ in states], [r for _, r in states]
        for key, path in (("effects", learned), ("effects_theory", work / "learned-unsafe.pddl")):
            check = compare.effects_check(truth, compare.read_domain(path.read_text()), objects, runs, name in FAILURES)
            result[key] = check
    solved_true = sum(r["true"] == "solved" for r in rows)
    found = [r for r in rows if r.get("learned") == "solved"]
    valid = sum(bool(r.get("valid")) for r in found)
    result.update(
        problems=len(rows), solved_true=solved_true, solved_learned=len(found), valid_in_true=valid,
        solved_learned_of_true=sum(r.get("valid", False) and r["true"] == "solved" for r in rows),
        seconds=round(time.perf_counter() - start, 1), held_out=rows,
    )
    replays = [r["true_plan_in_learned"] for r in rows if "true_plan_in_learned" in r]
    result["true_steps"] = sum(x["steps"] for x in replays)
    result["true_steps_allowed"] = sum(x["allowed"] for x in replays)
    result["true_steps_same_effects"] = sum(x["same_effects"] for x in replays)
    refused: collections.Counter[str] = collections.Counter()
    for x in replays:
        refused.update(x.get("refused_by", {}))
    result["refused_by"] = dict(refused.most_common(5))
    result["all_found_valid"] = valid == len(found)
    result["solves_90_percent"] = result["solved_learned_of_true"] >= 0.9 * solved_true and solved_true > 0
    # the planner read the learned domain wherever it was given one (an "error" is a parse or grounding failure,
    # or running out of memory; a timeout or a proof of unsolvability means it read the file)
    result["enhsp_accepts"] = learned is not None and all(r.get("learned") != "error" for r in rows)
    result["export_read"] = result["enhsp_accepts"] and result.get("pddl_package") == "ok"
    result["effects_exact"] = "effects_theory" in result and all(
        r["status"] in ("exact", "conditioned") for r in result["effects_theory"]["rows"])
    return result


def effects_cell(check: dict | None) -> str:
    """``exact + conditioned of all`` true effects, e.g. ``9 + 1 of 16``."""
    if not check:
        return "-"
    c = check["counts"]
    return f"{c.get('exact', 0)} + {c.get('conditioned', 0)} of {check['effects']}"


def table(results: list[dict]) -> str:
    head = ("| domain | training plans (steps, failed steps) | held-out problems | solved, true domain "
            "| solved, learned domain | learned plans valid in the true domain "
            "| true plans' steps: allowed, same effects in the learned domain "
            "| true effects exact + conditioned: theory; export | export read by pddl; ENHSP "
            "| learn without / with --conditions | time | targets |")
    lines = [head, "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in results:
        missed = [t for t, ok in (("plans valid: no", r["all_found_valid"]), ("90 % solved: no", r["solves_90_percent"]),
                                  ("effects: no", r.get("effects_exact", False)),
                                  ("export read: no", r.get("export_read", False))) if not ok]
        read = (f"{'yes' if r.get('pddl_package') == 'ok' else 'no'}; "
                f"{'yes' if r.get('enhsp_accepts') else 'no'}")
        learn_times = f"{r.get('learn_plain_seconds')} s / {r.get('learn_seconds')} s" if "learn_seconds" in r else "-"
        lines.append(
            f"| {r['domain']} | {r['training_plans']} from {r['imported_from']} ({r['logged_steps']}, {r['failed_steps']}) "
            f"| {r['problems']} | {r['solved_true']} | {r['solved_learned']} | {r['valid_in_true']} of {r['solved_learned']} "
            f"| {r.get('true_steps_allowed', 0)}, {r.get('true_steps_same_effects', 0)} of {r.get('true_steps', 0)} "
            f"| {effects_cell(r.get('effects_theory'))}; {effects_cell(r.get('effects'))} | {read} "
            f"| {learn_times} | {r['seconds']} s | {', '.join(missed) or 'all met'} |"
        )
    return "\n".join(lines)


def why_not(results: list[dict]) -> list[str]:
    """One line per domain that missed a target: the first reason seen."""
    notes = []
    for r in results:
        if "error" in r:
            notes.append(f"{r['domain']}: {r['error']}")
            continue
        if r.get("unseen_actions"):
            notes.append(f"{r['domain']}: no training plan uses {', '.join(r['unseen_actions'])}")
        if r.get("pddl_package", "ok") != "ok":
            notes.append(f"{r['domain']}: the PyPI pddl package: {r['pddl_package']}")
        if r.get("plans_learn_as_trajectories") is False:
            notes.append(f"{r['domain']}: the log imported from problems and plans learns another theory than their trajectories")
        bad = [x for x in r["held_out"] if x.get("valid") is False]
        if bad:
            notes.append(f"{r['domain']}: {len(bad)} invalid plan(s), e.g. {bad[0]['problem']}: {bad[0]['invalid_because'][:300]}")
        diffs = [x["true_plan_in_learned"]["first_difference"] for x in r["held_out"]
                 if x.get("true_plan_in_learned", {}).get("first_difference")]
        if diffs:
            notes.append(f"{r['domain']}: true plans in the learned domain, first difference: {diffs[0][:300]}")
        if r.get("refused_by"):
            (why, count), = list(r["refused_by"].items())[:1]
            notes.append(f"{r['domain']}: the learned precondition most often false at a true step: {why[:300]} ({count} steps)")
        for key, what in (("effects_theory", "theory"), ("effects", "export")):
            off = [x for x in r.get(key, {}).get("rows", []) if x["status"] not in ("exact", "conditioned")]
            if off:
                notes.append(f"{r['domain']}: true effects not learned exactly ({what}): " + "; ".join(
                    f"{x['action']} {x['effect']} {x['status']}" for x in off)[:400]
                    + (f" -- e.g. {off[0]['example'][:200]}" if off[0].get("example") else ""))
        unsolved = [x for x in r["held_out"] if x["true"] == "solved" and x.get("learned") != "solved"]
        if unsolved:
            x = unsolved[0]
            notes.append(f"{r['domain']}: {len(unsolved)} problem(s) solved with the true domain only, e.g. {x['problem']}: "
                         f"{x.get('learned')} {x.get('learned_message', '')[:300]}")
    return notes


def sizes_table(runs: dict[int, list[dict]]) -> str:
    """Per domain and training size: solved with the learned domain (valid plans) of those the true one solves."""
    sizes = sorted(runs)
    lines = ["| domain | " + " | ".join(f"{n} training problems" for n in sizes) + " |",
             "| --- |" + " --- |" * len(sizes)]
    for i, r0 in enumerate(runs[sizes[0]]):
        cells = []
        for n in sizes:
            r = runs[n][i]
            flags = "" if r["all_found_valid"] else ", invalid plans"
            cells.append(f"{r['solved_learned_of_true']} of {r['solved_true']} ({r['training_plans']} plans{flags})")
        lines.append(f"| {r0['domain']} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def run_size(names: list[str], train: int | None, args: argparse.Namespace, out: Path, commit: str) -> tuple[list[dict], str]:
    """Every domain with `train` training problems (None: `DEFAULT_TRAIN`'s); results.json and results.md under `out`."""
    out.mkdir(parents=True, exist_ok=True)
    when = dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    results = []
    for name in names:
        n = train or DEFAULT_TRAIN[name]
        print(f"planbench: {name}, {n} training problems ...", file=sys.stderr, flush=True)
        domain, generate = DOMAINS / f"{name}.pddl", problems.GENERATORS[name]
        results.append(run_domain(name, domain, generate, n, args.test, out, args.via, args.timeout,
                                  args.evolt_timeout, args.compare_import))
    meta = {"date": when, "commit": commit, "java": planning.environment_note(),
            "train": {r["domain"]: r["training_problems"] for r in results}, "test": args.test,
            "planner": "ENHSP (up-enhsp jar), -h hadd -s gbfs -gro naive", "validator": "unified-planning SequentialPlanValidator"}
    (out / "results.json").write_text(json.dumps({"meta": meta, "domains": results}, indent=2) + "\n")
    sizes = f"{train} training" if train else "the default number of training (" + ", ".join(
        f"{name} {DEFAULT_TRAIN[name]}" for name in names) + ")"
    text = f"planbench {when} (commit {commit}), {sizes} and {args.test} held-out problems per domain\n\n"
    text += table(results) + "\n"
    notes = why_not(results)
    if notes:
        text += "\n" + "\n".join(f"- {n}" for n in notes) + "\n"
    (out / "results.md").write_text(text)
    return results, text


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--domains", default=",".join(problems.GENERATORS), help="comma-separated (default: all)")
    ap.add_argument("--train", default=None,
                    help="training problems per domain (default: " + ", ".join(f"{k} {v}" for k, v in DEFAULT_TRAIN.items())
                         + "); several, comma-separated (12,24,40), run each size under OUT/train-N/ and add a table "
                         "of solved counts per size")
    ap.add_argument("--test", type=int, default=10, help="held-out problems per domain (default 10)")
    ap.add_argument("--out", type=Path, default=HERE / "out")
    ap.add_argument("--via", choices=("plans", "trajectories"), default="plans",
                    help="import training problems with their plans (default; trajectories where the import cannot)")
    ap.add_argument("--timeout", type=float, default=30.0, help="seconds per planner call (default 30)")
    ap.add_argument("--evolt-timeout", type=float, default=900.0, help="seconds per evolt command (default 900)")
    ap.add_argument("--compare-import", action="store_true",
                    help="also learn from the trajectories of the training plans and compare with the plans' theory")
    ap.add_argument("--strict", action="store_true",
                    help="exit 1 when a target is missed (plans valid, 90 %% solved, effects, export read)")
    args = ap.parse_args(argv)
    why = planning.missing()
    if why:
        print(f"planbench: cannot run: {why}", file=sys.stderr)
        return 2
    names = [n for n in args.domains.split(",") if n]
    unknown = [n for n in names if n not in problems.GENERATORS]
    if unknown:
        print(f"planbench: unknown domain(s) {', '.join(unknown)}; known: {', '.join(problems.GENERATORS)}", file=sys.stderr)
        return 2
    try:
        sizes: list[int | None] = [int(x) for x in args.train.split(",") if x] if args.train is not None else [None]
    except ValueError:
        sizes = []
    if not sizes or min(n or 1 for n in sizes) < 1:
        print(f"planbench: --train wants positive whole numbers, comma-separated, not {args.train!r}", file=sys.stderr)
        return 2
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=ROOT).stdout.strip()
    runs: dict[int | None, list[dict]] = {}
    for n in sizes:
        out = args.out if len(sizes) == 1 else args.out / f"train-{n}"
        runs[n], text = run_size(names, n, args, out, commit)
        print(text, flush=True)
    if len(sizes) > 1:
        summary = f"planbench (commit {commit}): solved with the learned domain, per training size\n\n{sizes_table(runs)}\n"
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "sizes.md").write_text(summary)
        print(summary)
    missed = [r for results in runs.values() for r in results
              if not (r["all_found_valid"] and r["solves_90_percent"] and r["effects_exact"] and r["export_read"])]
    return 1 if args.strict and missed else 0


if __name__ == "__main__":
    sys.exit(main())
