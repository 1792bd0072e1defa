"""EVOLT benchmark harness (issue 6): ``make bench`` runs ``python bench/run.py``.

For every size (``--sizes``, default 10 000, 100 000 and 1 000 000 snapshots)
the harness

1. generates the synthetic logs with ``bench/gen.py`` (cached under
   ``--out``/data, keyed by size, seed, episodes and a hash of ``gen.py``);
2. measures the **parse throughput** of ``states.pl`` in MB/s: the call
   ``evolt_cli.logs.fastread.read_file(path)`` (the reader `evolt learn` uses), else
   ``evolt_cli.syntax.parser.parse_file(path)``, timed inside a worker process
   (``run.py --parse-worker``) so that the parsed terms of one size never
   weigh on the next measurement and an out-of-memory parse is a failed cell,
   not a dead harness.  Files larger than ``--parse-max-mb`` are measured on
   a prefix of that size, cut at a clause boundary;
3. times ``evolt learn states.pl actions.pl --bk bk.pl -o OUT --quiet`` end to
   end in a subprocess, with the peak RSS of that very process
   (``os.wait4`` rusage), and derives snapshots per second;
4. when ``swipl`` is on ``PATH``, times SWI-Prolog reading the same states file
   with ``read_term/3`` in a loop (time measured inside ``swipl``), and the
   throughput ratio ours / swipl.

It prints a rich table and a pass/fail table for the targets of issue 6, and
writes everything to ``--out``/results.json.  A step that cannot run (parser or
CLI not written yet, error exit, timeout) is reported as failed with the tail
of its stderr; the harness itself never crashes on it.  ``--strict`` makes the
exit code 1 when a step failed or a target was missed.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import platform
import resource
import shutil
import subprocess
import sys
import threading
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Sequence

sys.path.insert(0, str(Path(__file__).resolve().parent))
import variants  # noqa: E402  (bench/variants.py: the issue 15 rows)
import worstcase  # noqa: E402  (bench/worstcase.py: the reader's worst cases, issue 26)
import planlogs  # noqa: E402  (bench/planlogs.py: planning logs, the import route, issue 26)
import memphases  # noqa: E402  (bench/memphases.py: where learn's memory goes, issue 26)

BENCH_DIR = Path(__file__).resolve().parent
REPO = BENCH_DIR.parent
DEFAULT_SIZES = "10000,100000,1000000"
TAIL_LINES = 12
MB = 1_000_000

# Targets of issue 6.
PARSE_MB_S_MIN = 12.0  # issue 15 (issue 6: 5)
SWIPL_RATIO_MIN = 1 / 6
LEARN_100K_MAX_S = 10.0
LINEARITY_MAX = 11.0  # issue 15 (issue 6: 12)
RSS_1M_MAX_MB = 400.0
# Issue 26: the SWI-Prolog EVOLT learns the 100k log in 6.6 x the time of a plain
# SWI read_term loop over states.pl; ours must take at most 0.75 x that, timed in the same run.
SWI_REFERENCE_FACTOR = 6.6
SWI_REFERENCE_RATIO_MAX = 0.75


# ---------------------------------------------------------------- results

@dataclass
class Step:
    """One measured step: ``ok`` or failed with a reason and a stderr tail."""

    ok: bool
    seconds: float | None = None
    detail: dict[str, Any] = field(default_factory=dict)
    error: str | None = None
    stderr_tail: str | None = None


@dataclass
class SizeResult:
    snapshots: int
    actions: int
    states_mb: float
    data_dir: str
    gen_seconds: float
    gen_cached: bool
    parse: Step | None = None
    learn: Step | None = None
    swipl: Step | None = None

    def parse_mb_s(self) -> float | None:
        return self.parse.detail.get("mb_s") if self.parse and self.parse.ok else None

    def swipl_mb_s(self) -> float | None:
        return self.swipl.detail.get("mb_s") if self.swipl and self.swipl.ok else None

    def ratio(self) -> float | None:
        ours, theirs = self.parse_mb_s(), self.swipl_mb_s()
        return ours / theirs if ours and theirs else None

    def learn_s(self) -> float | None:
        return self.learn.seconds if self.learn and self.learn.ok else None

    def rss_mb(self) -> float | None:
        return self.learn.detail.get("peak_rss_mb") if self.learn and self.learn.ok else None


@dataclass(frozen=True)
class Target:
    name: str
    value: float | None
    limit: str
    passed: bool | None       # None: not measured


@dataclass(frozen=True)
class Proc:
    """A finished subprocess with its own resource usage."""

    returncode: int | None
    seconds: float
    peak_rss_mb: float
    stdout: str
    stderr: str
    timed_out: bool
    cpu_seconds: float = 0.0  # user + system time of exactly this child (its rusage)


# ---------------------------------------------------------------- subprocesses

def tail(text: str, lines: int = TAIL_LINES) -> str:
    return "\n".join(text.strip().splitlines()[-lines:])


def run_measured(cmd: Sequence[str], timeout: float, cwd: Path = REPO,
                 env: dict[str, str] | None = None, preexec=None) -> Proc:
    """Run ``cmd``; wall time and peak RSS of exactly this child (``os.wait4``).

    ``RUSAGE_CHILDREN`` would give the maximum over *all* children so far, so
    the harness reaps each child itself and reads that child's own rusage.
    """
    killed = threading.Event()
    start = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=cwd, env=env, stdin=subprocess.DEVNULL,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            preexec_fn=preexec)
    timer = threading.Timer(timeout, lambda: (killed.set(), proc.kill()))
    timer.start()
    captured: dict[str, bytes] = {}
    readers = [threading.Thread(target=drain, args=(stream, captured, key))
               for key, stream in (("out", proc.stdout), ("err", proc.stderr))]
    for reader in readers:
        reader.start()
    _, status, usage = os.wait4(proc.pid, 0)
    seconds = time.perf_counter() - start
    timer.cancel()
    for reader in readers:
        reader.join()
    proc.returncode = os.waitstatus_to_exitcode(status)
    return Proc(
        returncode=proc.returncode,
        seconds=seconds,
        peak_rss_mb=usage.ru_maxrss * 1024 / MB,     # Linux reports KiB
        stdout=captured.get("out", b"").decode("utf-8", "replace"),
        stderr=captured.get("err", b"").decode("utf-8", "replace"),
        timed_out=killed.is_set(),
        cpu_seconds=usage.ru_utime + usage.ru_stime,
    )


def drain(stream, captured: dict[str, bytes], key: str) -> None:
    """Read a child's pipe to the end (a thread per pipe, so neither blocks)."""
    with stream:
        captured[key] = stream.read()


def failed_step(proc: Proc, what: str) -> Step:
    if proc.timed_out:
        reason = f"timed out after {proc.seconds:.0f} s"
    elif proc.returncode is not None and proc.returncode < 0:
        reason = f"{what} was killed by signal {-proc.returncode}"
    else:
        reason = f"{what} exited with code {proc.returncode}"
    return Step(ok=False, seconds=proc.seconds, error=reason,
                stderr_tail=tail(proc.stderr or proc.stdout))


def byte_compile(trees: Sequence[Path]) -> None:
    """Byte-compile the source trees timed, as an installed package is (pip compiles at install).

    Every timed run then starts as a user's does, whether or not the
    environment forbids writing bytecode (``PYTHONDONTWRITEBYTECODE``): only
    the interpreter's start and the imports remain, not compiling our sources.
    """
    for tree in trees:
        subprocess.run([sys.executable, "-m", "compileall", "-q", str(Path(tree) / "evolt_cli")],
                       check=False, capture_output=True)


def child_env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPO), env.get("PYTHONPATH")]))
    return env


# ---------------------------------------------------------------- generation

def gen_module():
    if str(BENCH_DIR) not in sys.path:
        sys.path.insert(0, str(BENCH_DIR))
    import gen  # noqa: E402  (bench/gen.py, next to this file)
    return gen


def gen_fingerprint() -> str:
    return hashlib.sha256((BENCH_DIR / "gen.py").read_bytes()).hexdigest()[:16]


def ensure_logs(snapshots: int, args: argparse.Namespace) -> tuple[Path, dict, bool]:
    """The data directory for ``snapshots`` (generated unless cached)."""
    gen = gen_module()
    cfg = gen.GenConfig(snapshots=snapshots, episodes=args.episodes, seed=args.seed)
    data_dir = args.out / "data" / f"n{snapshots}-s{args.seed}-e{args.episodes}"
    marker = data_dir / "gen.json"
    wanted = {"config": asdict(cfg), "gen_sha": gen_fingerprint()}
    if marker.exists():
        meta = json.loads(marker.read_text())
        if {k: meta.get(k) for k in wanted} == wanted:
            return data_dir, meta, True
    start = time.perf_counter()
    summary = gen.generate(cfg, data_dir)
    meta = {**wanted, "summary": asdict(summary), "seconds": time.perf_counter() - start}
    marker.write_text(json.dumps(meta, indent=2) + "\n")
    return data_dir, meta, False


def prefix_file(path: Path, max_bytes: int) -> Path:
    """``path`` itself, or a cached prefix of at most ``max_bytes`` ending a clause."""
    if path.stat().st_size <= max_bytes:
        return path
    target = path.with_name(f"{path.stem}-prefix{max_bytes // MB}MB{path.suffix}")
    if target.exists() and target.stat().st_mtime >= path.stat().st_mtime:
        return target
    with open(path, "rb") as src:
        head = src.read(max_bytes)
    cut = head.rfind(b".\n")
    target.write_bytes(head[: cut + 2])
    return target


# ---------------------------------------------------------------- parse

def find_reader():
    """``(name, function)`` of the fastest available reader, or ``(None, reason)``."""
    import importlib
    import importlib.util
    if str(REPO) not in sys.path:
        sys.path.insert(0, str(REPO))
    for module, func in (("evolt_cli.logs.fastread", "read_file"), ("evolt_cli.syntax.parser", "parse_file")):
        try:
            found = importlib.util.find_spec(module) is not None
        except ModuleNotFoundError:
            found = False
        if found:
            return f"{module}.{func}", getattr(importlib.import_module(module), func)
    return None, ("neither evolt_cli.logs.fastread.read_file nor evolt_cli.syntax.parser.parse_file "
                  "exists yet (the parser is not written)")


def parse_worker(path: Path) -> int:
    """Child mode: time the reader on ``path`` and print one JSON line."""
    name, reader = find_reader()
    if name is None:
        print(reader, file=sys.stderr)
        return 3
    start = time.perf_counter()
    result = reader(str(path))
    terms = len(result) if hasattr(result, "__len__") else sum(1 for _ in result)
    seconds = time.perf_counter() - start
    info = {"reader": name, "seconds": seconds, "terms": terms, "bytes": path.stat().st_size}
    if name.endswith("fastread.read_file"):
        # the same read once more with the standard BK's types already loaded (evolt learn loads the
        # BK before it reads a log): the reader alone, without the fixed cost of the BK and the grammar
        from evolt_cli.knowledge.bk import load_bk
        types = load_bk([]).types
        del result
        start = time.perf_counter()
        reader(str(path), types)
        info["reader_only_seconds"] = time.perf_counter() - start
    print(json.dumps(info))
    return 0


def limit_memory(mb: int):
    def apply() -> None:
        limit = mb * 1024 * 1024
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    return apply


def measure_parse(states: Path, args: argparse.Namespace) -> Step:
    path = prefix_file(states, int(args.parse_max_mb * MB))
    cmd = [sys.executable, str(Path(__file__).resolve()), "--parse-worker", str(path)]
    proc = run_measured(cmd, args.timeout, env=child_env(), preexec=limit_memory(args.parse_mem_mb))
    if proc.returncode != 0:
        return failed_step(proc, "parse")
    try:
        info = json.loads(proc.stdout.strip().splitlines()[-1])
    except (ValueError, IndexError):
        return Step(ok=False, error="parse worker printed no result", stderr_tail=tail(proc.stderr))
    detail = {**info, "file": str(path), "prefix": path != states,
              "mb_s": info["bytes"] / MB / info["seconds"], "peak_rss_mb": proc.peak_rss_mb}
    if info.get("reader_only_seconds"):
        detail["reader_only_mb_s"] = info["bytes"] / MB / info["reader_only_seconds"]
    return Step(ok=True, seconds=info["seconds"], detail=detail)


# ---------------------------------------------------------------- learn

def evolt_command() -> tuple[list[str] | None, str]:
    """How to start the CLI: the ``evolt`` script, else ``python -m evolt_cli``."""
    script = Path(sys.executable).parent / "evolt"
    if script.exists():
        return [str(script)], "evolt"
    on_path = shutil.which("evolt")
    if on_path:
        return [on_path], "evolt"
    if (REPO / "evolt_cli" / "__main__.py").exists():
        return [sys.executable, "-m", "evolt_cli"], "python -m evolt_cli"
    return None, ("evolt CLI not found: no `evolt` script and no evolt_cli/__main__.py "
                  "(the CLI is not written yet)")


def measure_learn(data_dir: Path, snapshots: int, args: argparse.Namespace) -> Step:
    base, how = evolt_command()
    if base is None:
        return Step(ok=False, error=how)
    theory = args.out / f"theory-n{snapshots}.pl"
    cmd = [*base, "learn", str(data_dir / "states.pl"), str(data_dir / "actions.pl"),
           "--bk", str(data_dir / "bk.pl"), "-o", str(theory), "--quiet"]
    if args.jobs is not None:
        cmd += ["--jobs", str(args.jobs)]
    runs, proc = [], None
    for _ in range(max(1, args.repeat)):  # the best of --repeat runs, as for the variants
        got = run_measured(cmd, args.timeout, env=child_env())
        if got.returncode != 0:
            return failed_step(got, "evolt learn")
        runs.append(got.seconds)
        if proc is None or got.seconds < proc.seconds:
            proc = got
    detail = {"command": how, "peak_rss_mb": proc.peak_rss_mb,
              "snapshots_per_s": snapshots / proc.seconds, "theory": str(theory),
              "stderr_tail": tail(proc.stderr) or None, "runs": runs}
    if theory.exists():
        detail["theory_sha256"] = hashlib.sha256(theory.read_bytes()).hexdigest()
    return Step(ok=True, seconds=proc.seconds, detail=detail)


# ---------------------------------------------------------------- swipl

def prolog_quote(text: str) -> str:
    return "'" + text.replace("\\", "\\\\").replace("'", "\\'") + "'"


def swipl_goal(path: Path) -> str:
    return (
        f"open({prolog_quote(str(path))}, read, S), get_time(T0), "
        "repeat, read_term(S, T, []), T == end_of_file, !, "
        "get_time(T1), close(S), D is T1 - T0, format('~6f~n', [D])"
    )


def measure_swipl(states: Path, swipl: str, args: argparse.Namespace) -> Step:
    """The loop's own time, the best of ``--repeat`` runs (as ``evolt learn``'s, so the ratio compares best with best)."""
    runs, best = [], None
    for _ in range(max(1, args.repeat)):
        proc = run_measured([swipl, "-q", "-g", swipl_goal(states), "-t", "halt"], args.timeout)
        if proc.returncode != 0:
            return failed_step(proc, "swipl")
        try:
            seconds = float(proc.stdout.strip().splitlines()[-1])
        except (ValueError, IndexError):
            return Step(ok=False, error="could not read swipl's timing", stderr_tail=tail(proc.stdout))
        runs.append(seconds)
        if best is None or seconds < best[0]:
            best = (seconds, proc)
    seconds, proc = best  # type: ignore[misc]
    size = states.stat().st_size
    return Step(ok=True, seconds=seconds,
                detail={"mb_s": size / MB / seconds, "wall_s": proc.seconds,
                        "peak_rss_mb": proc.peak_rss_mb, "runs": runs})


def swipl_version(swipl: str | None) -> str | None:
    if swipl is None:
        return None
    out = subprocess.run([swipl, "--version"], capture_output=True, text=True, check=False)
    return out.stdout.strip() or None


# ---------------------------------------------------------------- one size

def guarded(measure, *args) -> Step:
    """Run one measurement; an unexpected exception becomes a failed step."""
    try:
        return measure(*args)
    except Exception as exc:  # noqa: BLE001 -- the report must not crash
        return Step(ok=False, error=f"{type(exc).__name__}: {exc}")


def bench_size(snapshots: int, args: argparse.Namespace, swipl: str | None, say) -> SizeResult:
    say(f"[bold]{snapshots:,} snapshots[/]: logs")
    data_dir, meta, cached = ensure_logs(snapshots, args)
    states = data_dir / "states.pl"
    result = SizeResult(
        snapshots=meta["summary"]["snapshots"], actions=meta["summary"]["actions"],
        states_mb=states.stat().st_size / MB, data_dir=str(data_dir),
        gen_seconds=meta["seconds"], gen_cached=cached)
    if not args.no_parse:
        say("  parse")
        result.parse = guarded(measure_parse, states, args)
    if not args.no_learn and swipl and not args.no_swipl:
        say("  evolt learn and swipl read_term, alternating")
        result.learn, result.swipl = interleaved(data_dir, snapshots, states, swipl, args)
    elif not args.no_learn:
        say("  evolt learn")
        result.learn = guarded(measure_learn, data_dir, snapshots, args)
    elif swipl and not args.no_swipl:
        say("  swipl read_term")
        result.swipl = guarded(measure_swipl, states, swipl, args)
    return result


def interleaved(data_dir: Path, snapshots: int, states: Path, swipl: str, args: argparse.Namespace) -> tuple[Step, Step]:
    """``evolt learn`` and the SWI loop run by turns, ``--repeat`` times each, the best of each kept.

    The shared machine's speed drifts by up to 2 x within minutes: taken one
    after the other, the best learn and the best loop may come from two
    different speeds, and their ratio (the SWI reference) with them.
    """
    once = argparse.Namespace(**{**vars(args), "repeat": 1})
    learns, loops = [], []
    for _ in range(max(1, args.repeat)):
        learns.append(guarded(measure_learn, data_dir, snapshots, once))
        loops.append(guarded(measure_swipl, states, swipl, once))
    return best_step(learns), best_step(loops)


def best_step(steps: list[Step]) -> Step:
    """The fastest of some runs of one step, with every run's seconds in ``runs`` (a failed run fails the step)."""
    failed = next((s for s in steps if not s.ok), None)
    if failed is not None:
        return failed
    best = min(steps, key=lambda s: s.seconds)
    runs = [r for s in steps for r in s.detail.get("runs", [s.seconds])]
    return Step(ok=True, seconds=best.seconds, detail={**best.detail, "runs": runs})


# ---------------------------------------------------------------- targets

def by_size(results: list[SizeResult], snapshots: int) -> SizeResult | None:
    return next((r for r in results if r.snapshots == snapshots), None)


def reference(results: list[SizeResult]) -> SizeResult | None:
    """The 100 000 file when measured, else the largest one."""
    return by_size(results, 100_000) or (max(results, key=lambda r: r.snapshots) if results else None)


def linearity(results: list[SizeResult]) -> float | None:
    small, big = by_size(results, 100_000), by_size(results, 1_000_000)
    if small and big and small.learn_s() and big.learn_s():
        return big.learn_s() / small.learn_s()
    return None


def swi_reference_ratio(result: SizeResult | None) -> float | None:
    """learn s / (6.6 x the SWI read_term loop's s) on the same file, in the same run (issue 26)."""
    if result is None or not result.learn_s() or not (result.swipl and result.swipl.ok and result.swipl.seconds):
        return None
    return result.learn_s() / (SWI_REFERENCE_FACTOR * result.swipl.seconds)


def check(name: str, value: float | None, limit: str, ok) -> Target:
    return Target(name, value, limit, None if value is None else bool(ok(value)))


def targets(results: list[SizeResult]) -> list[Target]:
    ref = reference(results)
    at_100k, at_1m = by_size(results, 100_000), by_size(results, 1_000_000)
    ref_name = f"{ref.snapshots:,}" if ref else "-"
    return [
        check(f"parse MB/s ({ref_name})", ref and ref.parse_mb_s(),
              f">= {PARSE_MB_S_MIN}", lambda v: v >= PARSE_MB_S_MIN),
        check(f"parse / swipl ({ref_name})", ref and ref.ratio(),
              ">= 1/6 (0.167)", lambda v: v >= SWIPL_RATIO_MIN),
        check("learn s (100,000)", at_100k and at_100k.learn_s(),
              f"<= {LEARN_100K_MAX_S}", lambda v: v <= LEARN_100K_MAX_S),
        check("learn 1M / 100k", linearity(results),
              f"<= {LINEARITY_MAX}", lambda v: v <= LINEARITY_MAX),
        check("peak RSS MB (1,000,000)", at_1m and at_1m.rss_mb(),
              f"<= {RSS_1M_MAX_MB:.0f}", lambda v: v <= RSS_1M_MAX_MB),
        check("learn / SWI reference EVOLT (100,000)", swi_reference_ratio(at_100k),
              f"<= {SWI_REFERENCE_RATIO_MAX}", lambda v: v <= SWI_REFERENCE_RATIO_MAX),
    ]


# ---------------------------------------------------------------- output

def fmt(value: float | None, spec: str = ".2f") -> str:
    return "-" if value is None else format(value, spec)


def step_cell(step: Step | None, value: float | None, spec: str = ".2f") -> str:
    if step is None:
        return "[dim]skipped[/]"
    if not step.ok:
        return "[red]failed[/]"
    return fmt(value, spec)


def results_table(results: list[SizeResult]):
    from rich.table import Table
    table = Table(title="EVOLT benchmark")
    for name in ("snapshots", "actions", "states MB", "gen s", "parse MB/s",
                 "learn s", "snapshots/s", "peak RSS MB", "swipl MB/s", "ours/swipl"):
        table.add_column(name, justify="right")
    for r in results:
        parse_text = step_cell(r.parse, r.parse_mb_s())
        if r.parse and r.parse.ok and r.parse.detail.get("prefix"):
            parse_text += f" [dim](first {r.parse.detail['bytes'] / MB:.0f} MB)[/]"
        table.add_row(
            f"{r.snapshots:,}", f"{r.actions:,}", f"{r.states_mb:.1f}",
            f"{r.gen_seconds:.1f}" + (" [dim](cached)[/]" if r.gen_cached else ""),
            parse_text,
            step_cell(r.learn, r.learn_s()),
            step_cell(r.learn, r.learn.detail.get("snapshots_per_s") if r.learn and r.learn.ok else None, ",.0f"),
            step_cell(r.learn, r.rss_mb(), ".0f"),
            step_cell(r.swipl, r.swipl_mb_s(), ".1f"),
            "-" if r.ratio() is None else f"{r.ratio():.3f}",
        )
    return table


def targets_table(items: list[Target]):
    from rich.table import Table
    table = Table(title="Targets (issue 6)")
    for name in ("target", "value", "limit", "result"):
        table.add_column(name)
    verdicts = {True: "[green]PASS[/]", False: "[red]FAIL[/]", None: "[dim]n/a[/]"}
    for t in items:
        table.add_row(t.name, fmt(t.value, ".3f"), t.limit, verdicts[t.passed])
    return table


def failures(results: list[SizeResult]) -> list[tuple[str, Step]]:
    return [(f"{r.snapshots:,} snapshots: {name}", step)
            for r in results
            for name, step in (("parse", r.parse), ("learn", r.learn), ("swipl", r.swipl))
            if step is not None and not step.ok]


def report(console, results: list[SizeResult], items: list[Target]) -> None:
    from rich.panel import Panel
    console.print(results_table(results))
    readers = sorted({r.parse.detail["reader"] for r in results if r.parse and r.parse.ok})
    if readers:
        console.print(f"parse: {', '.join(readers)} (in a worker process, time of the call only)")
        alone = [f"{r.snapshots:,}: {r.parse.detail['reader_only_mb_s']:.2f}" for r in results
                 if r.parse and r.parse.ok and r.parse.detail.get("reader_only_mb_s")]
        if alone:
            console.print("parse MB/s of the reader alone (standard BK loaded before the clock): " + ", ".join(alone))
    at_100k = by_size(results, 100_000)
    ratio = swi_reference_ratio(at_100k)
    if ratio is not None:
        console.print(f"100,000: learn {at_100k.learn_s():.2f} s, SWI read_term loop {at_100k.swipl.seconds:.3f} s, "
                      f"SWI reference EVOLT ({SWI_REFERENCE_FACTOR} x the loop) {SWI_REFERENCE_FACTOR * at_100k.swipl.seconds:.2f} s: "
                      f"learn / reference {ratio:.2f} (target <= {SWI_REFERENCE_RATIO_MAX})")
    lin = linearity(results)
    console.print(f"linearity (learn time at 1M / at 100k): {fmt(lin)}"
                  + ("" if lin is None else f"  (target <= {LINEARITY_MAX})"))
    console.print(targets_table(items))
    for title, step in failures(results):
        body = step.error or "failed"
        if step.stderr_tail:
            body += "\n" + step.stderr_tail
        console.print(Panel(body, title=f"[red]{title} failed[/]", title_align="left"))


# ---------------------------------------------------------------- min-support

SUPPORT_P = 0.8


def bench_support(args: argparse.Namespace, echo) -> list[dict[str, Any]]:
    """``--refine changed --min-support 0.8`` (and 1) on noisy logs (issue 10, item 9)."""
    rows = []
    for n in args.support_sizes:
        path = gen_module().noisy_support_log(n, args.out / "data" / f"noisy-{n}.pl")
        row: dict[str, Any] = {"occurrences": n}
        for p in (SUPPORT_P, 1.0):
            cmd = [sys.executable, "-m", "evolt_cli", "learn", str(path), "--refine", "changed",
                   "--min-support", str(p), "-q", "-o", str(args.out / f"noisy-{n}-{p}.pl")]
            proc = run_measured(cmd, args.timeout, env=child_env())
            row[f"p{p}"] = proc.seconds if proc.returncode == 0 else None
        echo(f"min-support: {n} occurrences: P={SUPPORT_P} {fmt(row[f'p{SUPPORT_P}'])} s, "
             f"P=1 {fmt(row['p1.0'])} s")
        rows.append(row)
    return rows


def support_table(rows: list[dict[str, Any]]):
    from rich.table import Table
    table = Table(title="--refine changed on noisy logs (every constant differs)")
    table.add_column("occurrences", justify="right")
    table.add_column(f"--min-support {SUPPORT_P} (s)", justify="right")
    table.add_column("--min-support 1 (s)", justify="right")
    for r in rows:
        table.add_row(str(r["occurrences"]), fmt(r[f"p{SUPPORT_P}"]), fmt(r["p1.0"]))
    return table


def run_variants(results: list[SizeResult], args: argparse.Namespace, say) -> dict[str, Any] | None:
    """The issue 15 rows on the reference log (bench/variants.py)."""
    ref = reference(results)
    base, _how = evolt_command()
    if ref is None or base is None:
        return None
    say(f"[bold]variants on {ref.snapshots:,} snapshots[/]")
    return variants.bench_variants(Path(ref.data_dir), ref.snapshots, args, base, child_env(), run_measured, say)


def write_json(path: Path, args: argparse.Namespace, swipl: str | None,
               results: list[SizeResult], items: list[Target], support: list | None = None,
               found: dict[str, Any] | None = None, worst: dict[str, Any] | None = None,
               planning: list | None = None) -> None:
    doc = {
        "machine": {"cpus": os.cpu_count(), "python": sys.version.split()[0],
                    "platform": platform.platform(), "swipl": swipl_version(swipl)},
        "config": {"sizes": [r.snapshots for r in results], "seed": args.seed,
                   "episodes": args.episodes, "jobs": args.jobs,
                   "parse_max_mb": args.parse_max_mb},
        "results": [asdict(r) | {"parse_mb_s": r.parse_mb_s(), "learn_s": r.learn_s(),
                                 "peak_rss_mb": r.rss_mb(), "swipl_mb_s": r.swipl_mb_s(),
                                 "ours_over_swipl": r.ratio()} for r in results],
        "linearity": linearity(results),
        "targets": [asdict(t) for t in items],
        "min_support": support or [],
        "variants": found,
        "swi_reference_ratio": swi_reference_ratio(by_size(results, 100_000)),
        "worstcase": worst,
        "planning": planning,
    }
    path.write_text(json.dumps(doc, indent=2) + "\n")


# ---------------------------------------------------------------- CLI

def sizes_arg(text: str) -> list[int]:
    try:
        sizes = sorted({int(s.replace("_", "")) for s in text.split(",") if s.strip()})
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a list of integers: {text!r}") from None
    if not sizes or sizes[0] < 2:
        raise argparse.ArgumentTypeError("sizes must be integers >= 2")
    return sizes


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="bench/run.py",
        description="EVOLT benchmark: parse throughput, `evolt learn` time and "
                    "peak RSS, SWI-Prolog read_term for comparison (issue 6).")
    parser.add_argument("--sizes", type=sizes_arg, default=sizes_arg(DEFAULT_SIZES),
                        help=f"comma-separated snapshot counts (default {DEFAULT_SIZES})")
    parser.add_argument("--out", type=Path, default=BENCH_DIR / "out",
                        help="cache and results directory (default bench/out)")
    parser.add_argument("--seed", type=int, default=1, help="generator seed (default 1)")
    parser.add_argument("--episodes", type=int, default=4, help="episodes per log (default 4)")
    parser.add_argument("--jobs", type=int, default=None,
                        help="pass --jobs N to evolt learn (default: not passed)")
    parser.add_argument("--timeout", type=float, default=1800.0,
                        help="seconds allowed per step (default 1800)")
    parser.add_argument("--parse-max-mb", type=float, default=20.0,
                        help="parse at most this many MB of a states file (default 20)")
    parser.add_argument("--parse-mem-mb", type=int, default=8192,
                        help="address-space limit of the parse worker (default 8192)")
    parser.add_argument("--no-parse", action="store_true", help="skip the parse step")
    parser.add_argument("--no-learn", action="store_true", help="skip evolt learn")
    parser.add_argument("--no-swipl", action="store_true", help="skip SWI-Prolog")
    parser.add_argument("--support-sizes", type=sizes_arg, default=sizes_arg("250,1000,2000"),
                        help="occurrences of the noisy --min-support logs (default 250,1000,2000)")
    parser.add_argument("--no-support", action="store_true", help="skip the --min-support rows")
    parser.add_argument("--repeat", type=int, default=2,
                        help="runs of each evolt learn (every size, every variant); the best counts (default 2)")
    parser.add_argument("--baseline", type=Path, default=None,
                        help="also time evolt learn from this source tree (PYTHONPATH) on the reference log")
    parser.add_argument("--no-variants", action="store_true",
                        help="skip the issue 15 rows (--jobs 1/2, --conditions, baseline)")
    parser.add_argument("--no-worstcase", action="store_true",
                        help="skip the reader's worst cases (one huge snapshot, a bad last line; "
                             "run only when --sizes reaches 100000)")
    parser.add_argument("--no-planning", action="store_true",
                        help="skip the planning logs (evolt import pddl, imported vs converted logs; "
                             "run only when --sizes reaches 100000)")
    parser.add_argument("--plan-transitions", type=int, default=11_000,
                        help="transitions of each planning log (default 11000, in 10 trajectories)")
    parser.add_argument("--strict", action="store_true",
                        help="exit 1 when a step failed or a target was missed")
    parser.add_argument("--parse-worker", type=Path, help=argparse.SUPPRESS)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.parse_worker is not None:
        return parse_worker(args.parse_worker)
    from rich.console import Console
    console = Console() if sys.stdout.isatty() else Console(width=160)
    args.out.mkdir(parents=True, exist_ok=True)
    swipl = shutil.which("swipl")
    if swipl is None and not args.no_swipl:
        console.print("[yellow]swipl not on PATH: SWI-Prolog comparison skipped[/]")
    byte_compile([REPO] + ([Path(args.baseline)] if args.baseline is not None else []))
    results = [bench_size(n, args, swipl, console.print) for n in args.sizes]
    support = [] if args.no_support else bench_support(args, console.print)
    found = None if args.no_variants or args.no_learn else run_variants(results, args, console.print)
    full = max(args.sizes) >= 100_000  # the issue 26 rows take minutes: only in a full bench
    worst = None
    if full and not args.no_worstcase:
        console.print("[bold]reader worst cases[/]")
        worst = worstcase.bench_worstcase(args.out, evolt_command()[0], child_env(), run_measured,
                                          args.timeout, console.print)
    planning = None
    if full and not args.no_planning:
        console.print("[bold]planning logs[/]")
        planning = planlogs.bench_planning(args.out, evolt_command()[0], child_env(), run_measured, args.timeout,
                                           console.print, args.plan_transitions, repeat=args.repeat,
                                           memory=lambda d: memphases.measure(d, child_env(), args.timeout))
    items = (targets(results) + variants.variant_targets(found, check) + worstcase.worstcase_targets(worst, check)
             + planlogs.planning_targets(planning, check))
    report(console, results, items)
    for table in worstcase.worstcase_tables(worst) if worst else ():
        console.print(table)
    if planning:
        console.print(planlogs.planning_table(planning))
        for line in planlogs.memory_lines(planning):  # where the memory goes (issue 26)
            console.print(line)
    if found:
        console.print(variants.variants_table(found))
    if support:
        console.print(support_table(support))
    write_json(args.out / "results.json", args, swipl, results, items, support, found, worst, planning)
    console.print(f"results written to {args.out / 'results.json'}")
    missed = any(t.passed is False for t in items) or bool(failures(results))
    return 1 if args.strict and missed else 0


if __name__ == "__main__":
    sys.exit(main())
