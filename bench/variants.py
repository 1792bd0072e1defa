"""Issue 15 rows of ``make bench``: variants of ``evolt learn`` on one log, best of N runs.

On the reference log (100 000 snapshots when measured), ``run.py`` times:

* ``--jobs 1`` and ``--jobs 2`` (the speed-up, and whether the theories are
  byte-identical);
* ``--conditions`` (its cost over plain learning);
* with ``--baseline DIR``: the same ``evolt learn`` run from another source
  tree (``PYTHONPATH=DIR``), e.g. a checkout of the previous release, so
  "today" and "after" are measured in one run on the same machine.

Every command runs ``--repeat`` times (default 2), in rounds -- each round
runs every variant once -- and the best wall time counts: the development
machine is shared and its speed drifts, the best run is the one least
disturbed, and rounds let a slow spell touch every variant alike.

The ``--jobs 2`` target is checked on the best runs.  Beside it the table
gives the median of the per-round ratios (``--jobs 1`` and ``--jobs 2`` run
one after the other in every round), which a drift of the machine's speed
between rounds does not move: information only, not a target.
"""

from __future__ import annotations

import hashlib
import os
import statistics
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

JOBS_SPEEDUP_MIN = 1.7
CONDITIONS_RATIO_MAX = 1.5
BASELINE_RATIO_MAX = 0.5


@dataclass
class Variant:
    name: str
    seconds: float | None = None
    peak_rss_mb: float | None = None
    sha256: str | None = None
    runs: list[float] = field(default_factory=list)
    error: str | None = None


def measure_once(out: Variant, cmd: Sequence[str], theory: Path, env: dict[str, str],
                 run_measured: Callable, timeout: float, cwd: Path | None = None) -> None:
    """One more run of a variant (none after an error), the best one kept."""
    if out.error is not None:
        return
    extra = {} if cwd is None else {"cwd": cwd}
    proc = run_measured([*cmd, "-o", str(theory)], timeout, env=env, **extra)
    if proc.returncode != 0:
        out.error = f"exit {proc.returncode}: {(proc.stderr or '').strip()[-300:]}"
        return
    out.runs.append(proc.seconds)
    if out.seconds is None or proc.seconds < out.seconds:
        out.seconds, out.peak_rss_mb = proc.seconds, proc.peak_rss_mb
    out.sha256 = hashlib.sha256(theory.read_bytes()).hexdigest()


def bench_variants(data_dir: Path, snapshots: int, args, base_cmd: Sequence[str], env: dict[str, str],
                   run_measured: Callable, say) -> dict[str, Any]:
    data_dir = Path(data_dir).resolve()
    learn = [*base_cmd, "learn", str(data_dir / "states.pl"), str(data_dir / "actions.pl"),
             "--bk", str(data_dir / "bk.pl"), "--quiet"]
    plans: list[tuple[str, list[str], dict[str, str], Path | None]] = [
        ("--jobs 1", [*learn, "--jobs", "1"], env, None),
        ("--jobs 2", [*learn, "--jobs", "2"], env, None),
        ("--conditions", [*learn, "--conditions"], env, None),
    ]
    if args.baseline is not None:
        # run from inside the baseline tree: `python -m` puts the working directory first on sys.path
        tree = Path(args.baseline).resolve()
        base_env = dict(os.environ, PYTHONPATH=str(tree))
        plans.insert(0, ("baseline --jobs 1", [sys.executable, "-m", "evolt_cli", *learn[len(base_cmd):]],
                         base_env, tree))
    rows = [Variant(name) for name, *_ in plans]
    for round_ in range(1, max(1, args.repeat) + 1):  # round after round, so that a slow spell of the machine hits every variant
        say(f"  round {round_} of {args.repeat}: {', '.join(name for name, *_ in plans)}")
        for out, (name, cmd, e, cwd) in zip(rows, plans):
            slug = name.replace("-", "").replace(" ", "_")
            measure_once(out, cmd, args.out.resolve() / f"variant-{slug}-n{snapshots}.pl", e, run_measured,
                         args.timeout, cwd)
    got = {v.name: v for v in rows}
    one, two, cond, base = (got.get(k) for k in ("--jobs 1", "--jobs 2", "--conditions", "baseline --jobs 1"))
    speedup = one.seconds / two.seconds if one and two and one.seconds and two.seconds else None
    rounds = [a / b for a, b in zip(one.runs, two.runs) if b] if one and two and len(one.runs) == len(two.runs) else []
    cond_ratio = cond.seconds / one.seconds if cond and one and cond.seconds and one.seconds else None
    base_ratio = one.seconds / base.seconds if base and one and base.seconds and one.seconds else None
    identical = None if not (one and two and one.sha256 and two.sha256) else one.sha256 == two.sha256
    return {
        "snapshots": snapshots,
        "rows": [v.__dict__ for v in rows],
        "jobs_speedup": speedup,
        "jobs_speedup_rounds": rounds,  # --jobs 1 / --jobs 2 in each round
        "jobs_speedup_median_round": statistics.median(rounds) if rounds else None,
        "jobs_identical": identical,
        "conditions_ratio": cond_ratio,
        "over_baseline": base_ratio,
        "baseline_identical": None if not (base and one and base.sha256) else base.sha256 == one.sha256,
    }


def variant_targets(found: dict[str, Any] | None, check) -> list:
    if not found:
        return []
    return [
        check("--jobs 2 speed-up over --jobs 1", found["jobs_speedup"], f">= {JOBS_SPEEDUP_MIN}",
              lambda v: v >= JOBS_SPEEDUP_MIN),
        check("--jobs 2 theory == --jobs 1", None if found["jobs_identical"] is None else float(found["jobs_identical"]),
              "identical", lambda v: v == 1.0),
        check("--conditions / plain", found["conditions_ratio"], f"<= {CONDITIONS_RATIO_MAX}",
              lambda v: v <= CONDITIONS_RATIO_MAX),
        check("learn / baseline learn", found["over_baseline"], f"<= {BASELINE_RATIO_MAX}",
              lambda v: v <= BASELINE_RATIO_MAX),
    ]


def variants_table(found: dict[str, Any]):
    from rich.table import Table

    rounds = found.get("jobs_speedup_rounds") or []
    caption = None if not rounds else (
        "--jobs 1 / --jobs 2 round by round: " + " ".join(f"{r:.2f}" for r in rounds)
        + f" (median {found['jobs_speedup_median_round']:.2f}; the target is checked on the best runs)")
    table = Table(title=f"evolt learn variants on {found['snapshots']:,} snapshots (best of the runs)", caption=caption)
    for col in ("variant", "best s", "runs s", "peak RSS MB", "theory sha256"):
        table.add_column(col, justify="left" if col in ("variant", "theory sha256") else "right")
    for v in found["rows"]:
        table.add_row(v["name"], "-" if v["seconds"] is None else f"{v['seconds']:.2f}",
                      " ".join(f"{s:.2f}" for s in v["runs"]) or (v["error"] or "-"),
                      "-" if v["peak_rss_mb"] is None else f"{v['peak_rss_mb']:.0f}",
                      (v["sha256"] or "-")[:12])
    return table
