"""bench/memphases.py: where learn's memory goes, phase by phase, in a child process (a ``make bench`` line per domain kind)."""

from __future__ import annotations

import importlib.util
import shutil
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def _memphases():
    spec = importlib.util.spec_from_file_location("bench_memphases", REPO / "bench" / "memphases.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def test_the_phases_of_learning_an_example_and_their_line(tmp_path):
    memphases = _memphases()
    for name in ("states.pl", "actions.pl", "domain.pl"):
        shutil.copy(REPO / "data" / "logistics" / name, tmp_path / name)
    m = memphases.measure(tmp_path)
    assert "error" not in m, m
    assert 5 < m["start_mb"] <= m["peak_mb"] and m["log_mb"] <= m["peak_mb"] * 1.05 and m["fold_mb"] <= m["peak_mb"] * 1.05
    line = memphases.memory_line("logistics, imported", m)
    assert line.startswith("logistics, imported: interpreter, EVOLT and BK ") and line.endswith(f"peak {m['peak_mb']:.0f} MB")


def test_a_failed_child_is_said_not_hidden(tmp_path):
    memphases = _memphases()
    m = memphases.measure(tmp_path)  # no logs there
    assert "error" in m and m["error"]
    assert "memory phases failed" in memphases.memory_line("x, imported", m)
