"""Where the memory of ``evolt learn`` goes (issue 26): resident size after each phase, in a fresh process.

``python bench/memphases.py DIR`` learns ``DIR/states.pl`` and
``DIR/actions.pl`` with ``DIR/domain.pl`` as ``evolt learn`` does in memory
(the collector paused, the standard BK loaded), in three phases, and prints
one JSON object: the resident MB (``/proc/self/statm``) after the
interpreter and EVOLT's modules are loaded and the background knowledge is
read (``start``), after the log is read and held (``log``), after the fold
(``fold``: the per-action states, the memo of verdicts and lifted maps), and
the peak (``ru_maxrss``).  :func:`memory_line` says it in one line;
``bench/planlogs.py`` runs it for each domain kind and route.
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parent.parent


def _resident_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1e6


def phases(folder: Path) -> dict[str, float]:
    """The resident MB after each phase of learning ``folder``'s logs (module docstring)."""
    from evolt_cli.collector import paused_gc
    from evolt_cli.knowledge.bk import load_bk
    from evolt_cli.logs.read import read_logs
    from evolt_cli.pipeline.settings import LearnOptions
    from evolt_cli.tasks.learn import learn_log

    with paused_gc():
        bk = load_bk([str(folder / "domain.pl")], use_std=True)
        start = _resident_mb()
        log = read_logs([str(folder / "states.pl"), str(folder / "actions.pl")], bk.types,
                        {k: v[0] for k, v in bk.keys.items()})
        held = _resident_mb()
        runs, _ = learn_log(log, bk, LearnOptions())
        folded = _resident_mb()
    assert runs, "nothing learned"
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # kB on Linux
    return {"start_mb": start, "log_mb": held, "fold_mb": folded, "peak_mb": peak}


def measure(folder: Path, env: dict | None = None, timeout: float = 900.0) -> dict[str, Any]:
    """:func:`phases` in a child process (its own peak); ``{"error": ...}`` when it fails."""
    proc = subprocess.run([sys.executable, str(Path(__file__).resolve()), str(folder)], cwd=REPO, env=env,
                          capture_output=True, text=True, timeout=timeout, check=False)
    if proc.returncode != 0:
        return {"error": (proc.stderr or proc.stdout)[-300:]}
    return json.loads(proc.stdout.strip().splitlines()[-1])


def memory_line(label: str, m: dict[str, Any]) -> str:
    """``driverlog, imported: start and BK 41 MB, the log held +93 MB, the fold +45 MB (peak 180 MB)``."""
    if "error" in m:
        return f"{label}: memory phases failed: {m['error']}"
    return (f"{label}: interpreter, EVOLT and BK {m['start_mb']:.0f} MB, the log held +{m['log_mb'] - m['start_mb']:.0f} MB, "
            f"the fold (states, memo) +{m['fold_mb'] - m['log_mb']:.0f} MB; peak {m['peak_mb']:.0f} MB")


if __name__ == "__main__":
    print(json.dumps(phases(Path(sys.argv[1]))))
