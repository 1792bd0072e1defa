"""The reader's worst cases (issue 26), timed by ``make bench``: one huge snapshot, one bad last line.

Two kinds of log that once made ``evolt check`` (and so ``evolt learn``)
much slower than its size suggests:

* **many entries in one snapshot**: a ``state_spec/2`` with N entries, one
  per line (an entry's position used to be found by counting the newlines
  from the start of the snapshot: quadratic in N);
* **a syntax error on the last line** of a clean log of N lines (the whole
  file used to go to the Lark parser, twice: minutes and gigabytes where the
  clean file reads in seconds).

For each case and size the harness times ``evolt check`` on the log (wall
time and peak RSS of that process) and, for the second case, on the same log
without its bad line; the ratio broken / clean is the target (at most 2).
The logs are written under ``--out``/data (cached by name).  ``run.py``
calls :func:`bench_worstcase`; ``python bench/worstcase.py`` runs it alone.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any, Callable, Sequence

ENTRIES_SIZES = (20_000, 40_000, 80_000)
ERROR_LINES_SIZES = (100_000, 300_000, 1_000_000)
ERROR_RATIO_MAX = 2.0
BAD_LINE = "state_spec(99999999, [[r_pos, [1, 2]:pos]]\n"  # no ')' and no '.'


def many_entries_log(n: int, path: Path) -> Path:
    """One snapshot with ``n`` entries (a keyed object feature each), one entry a line, then a small one."""
    if not path.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(path, "w") as out:
            out.write("state_spec(1, [\n")
            out.write(",\n".join(f"    [obj_pos, [o{i}]:obj, [{i % 97}, {i % 89}]:pos]" for i in range(n)))
            out.write("\n]).\nstate_spec(3, [[obj_pos, [o1]:obj, [0, 0]:pos]]).\n")
    return path


def clean_and_broken(lines: int, out_dir: Path) -> tuple[Path, Path]:
    """The bench's states log of ``lines`` snapshots, and the same with :data:`BAD_LINE` appended."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import gen  # noqa: E402  (bench/gen.py)

    clean = out_dir / f"clean-{lines}.pl"
    broken = out_dir / f"broken-{lines}.pl"
    if not clean.exists() or not broken.exists():
        tmp = out_dir / f"gen-{lines}"
        gen.generate(gen.GenConfig(snapshots=lines), tmp)
        (tmp / "states.pl").replace(clean)
        with open(broken, "wb") as fh, open(clean, "rb") as src:
            while block := src.read(1 << 24):
                fh.write(block)
            fh.write(BAD_LINE.encode())
        for leftover in tmp.iterdir():
            leftover.unlink()
        tmp.rmdir()
    return clean, broken


def _check(base: Sequence[str], path: Path, run_measured: Callable, env, timeout: float) -> dict[str, Any]:
    proc = run_measured([*base, "check", str(path), "-q", "--max-errors", "3"], timeout, env=env)
    first = (proc.stderr or proc.stdout).strip().splitlines()
    return {"seconds": proc.seconds, "peak_rss_mb": proc.peak_rss_mb, "exit": proc.returncode,
            "timed_out": proc.timed_out, "message": first[0] if first else ""}


def bench_worstcase(out: Path, base: Sequence[str], env, run_measured: Callable, timeout: float, say,
                    entries_sizes: Sequence[int] = ENTRIES_SIZES,
                    error_sizes: Sequence[int] = ERROR_LINES_SIZES) -> dict[str, list[dict[str, Any]]]:
    """Both tables' rows: ``entries`` (n, check) and ``error`` (lines, clean, broken, ratio)."""
    data = out / "data" / "worstcase"
    rows: dict[str, list[dict[str, Any]]] = {"entries": [], "error": []}
    for n in entries_sizes:
        got = _check(base, many_entries_log(n, data / f"entries-{n}.pl"), run_measured, env, timeout)
        say(f"  one snapshot of {n:,} entries: check {got['seconds']:.2f} s, {got['peak_rss_mb']:.0f} MB")
        rows["entries"].append({"entries": n, "check": got})
    for n in error_sizes:
        clean, broken = clean_and_broken(n, data)
        a = _check(base, clean, run_measured, env, timeout)
        b = _check(base, broken, run_measured, env, timeout)
        ratio = b["seconds"] / a["seconds"] if not (a["timed_out"] or b["timed_out"]) else None
        say(f"  {n:,} lines: clean {a['seconds']:.2f} s / {a['peak_rss_mb']:.0f} MB, bad last line "
            f"{b['seconds']:.2f} s / {b['peak_rss_mb']:.0f} MB")
        rows["error"].append({"lines": n, "mb": clean.stat().st_size / 1e6, "clean": a, "broken": b, "ratio": ratio})
    return rows


def worstcase_tables(rows: dict[str, list[dict[str, Any]]]):
    """Two rich tables (rich is imported only here, as in run.py)."""
    from rich.table import Table

    one = Table(title="Reader worst case 1: one snapshot with many entries (evolt check)")
    for name in ("entries", "check s", "peak RSS MB", "s per 10k entries"):
        one.add_column(name, justify="right")
    for r in rows["entries"]:
        c = r["check"]
        one.add_row(f"{r['entries']:,}", f"{c['seconds']:.2f}", f"{c['peak_rss_mb']:.0f}",
                    f"{c['seconds'] / r['entries'] * 10_000:.3f}")
    two = Table(title="Reader worst case 2: a syntax error on the last line (evolt check)")
    for name in ("lines", "MB", "clean s", "clean RSS MB", "broken s", "broken RSS MB", "broken / clean"):
        two.add_column(name, justify="right")
    for r in rows["error"]:
        a, b = r["clean"], r["broken"]
        two.add_row(f"{r['lines']:,}", f"{r['mb']:.0f}", f"{a['seconds']:.2f}", f"{a['peak_rss_mb']:.0f}",
                    f"{b['seconds']:.2f}", f"{b['peak_rss_mb']:.0f}", "-" if r["ratio"] is None else f"{r['ratio']:.2f}")
    return one, two


def worstcase_targets(rows: dict[str, list[dict[str, Any]]] | None, check: Callable) -> list:
    """Broken / clean at the largest size at most 2; time per entry at the largest size at most 2 x the smallest's."""
    if not rows:
        return []
    out = []
    if rows["error"]:
        big = rows["error"][-1]
        out.append(check(f"bad last line / clean ({big['lines']:,} lines)", big["ratio"],
                         f"<= {ERROR_RATIO_MAX}", lambda v: v <= ERROR_RATIO_MAX))
    if len(rows["entries"]) >= 2:
        small, big = rows["entries"][0], rows["entries"][-1]
        per = [r["check"]["seconds"] / r["entries"] for r in (small, big)]
        out.append(check(f"entries: s/entry at {big['entries']:,} / at {small['entries']:,}", per[1] / per[0],
                         "<= 2 (linear)", lambda v: v <= 2))
    return out


def main(argv: Sequence[str] | None = None) -> int:
    import run  # noqa: E402  (bench/run.py: the subprocess helpers)
    from rich.console import Console

    parser = argparse.ArgumentParser(prog="bench/worstcase.py", description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "out")
    parser.add_argument("--entries", type=run.sizes_arg, default=list(ENTRIES_SIZES))
    parser.add_argument("--lines", type=run.sizes_arg, default=list(ERROR_LINES_SIZES))
    parser.add_argument("--timeout", type=float, default=600.0)
    args = parser.parse_args(argv)
    console = Console(width=160)
    base, _ = run.evolt_command()
    rows = bench_worstcase(args.out, base, run.child_env(), run.run_measured, args.timeout, console.print,
                           args.entries, args.lines)
    for table in worstcase_tables(rows):
        console.print(table)
    for t in worstcase_targets(rows, run.check):
        console.print(f"{t.name}: {run.fmt(t.value, '.2f')} ({t.limit}): {'PASS' if t.passed else 'FAIL'}")
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    sys.exit(main())
