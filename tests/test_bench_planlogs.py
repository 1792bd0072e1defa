"""bench/planlogs.py: the planning rows of ``make bench`` take the best of ``--repeat`` runs, for import and learn.

The commands are not run: a stand-in for ``run.run_measured`` answers with
given times, so the test checks which run each row reports and that the
two learn routes alternate (a change of load then falls on both).
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def _load(name: str):
    """bench/NAME.py as the module ``bench_NAME`` (bench/run.py imports planlogs from its own folder)."""
    sys.path.insert(0, str(REPO / "bench"))
    try:
        spec = importlib.util.spec_from_file_location(f"bench_{name}", REPO / "bench" / f"{name}.py")
        module = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = module  # dataclasses look the module up
        spec.loader.exec_module(module)
        return module
    finally:
        sys.path.remove(str(REPO / "bench"))


def test_learn_rows_are_the_best_of_repeat_alternating_runs(tmp_path):
    planlogs, run = _load("planlogs"), _load("run")
    calls: list[str] = []
    times = {"import": [3.0, 2.0, 4.0], "imported": [9.0, 7.0, 8.0], "converted": [6.0, 8.0, 5.0]}
    rss = {"import": [100, 90, 95], "imported": [300, 310, 305], "converted": [250, 240, 260]}

    def fake(cmd, timeout, env=None):
        what = "import" if cmd[1] == "import" else ("imported" if "/imported/" in cmd[2] else "converted")
        k = sum(1 for c in calls if c == what)
        calls.append(what)
        if what == "import":
            (tmp_path / "data" / "plan-satellite-40-2" / "imported").mkdir(parents=True, exist_ok=True)
            for name in ("states.pl", "actions.pl", "domain.pl"):
                (tmp_path / "data" / "plan-satellite-40-2" / "imported" / name).write_text("x")
        return run.Proc(0, times[what][k], rss[what][k], "", "", False, times[what][k] - 0.5)

    (row,) = planlogs.bench_planning(tmp_path, ["evolt"], None, fake, 60.0, lambda *a: None,
                                     transitions=40, episodes=2, kinds=["satellite"], repeat=3)
    assert calls == ["import"] * 3 + ["imported", "converted"] * 3
    assert row["import"]["seconds"] == 2.0 and row["import"]["cpu_seconds"] == 1.5
    assert (row["imported"]["seconds"], row["imported"]["cpu_seconds"], row["imported"]["peak_rss_mb"]) == (7.0, 6.5, 310)
    assert (row["converted"]["seconds"], row["converted"]["peak_rss_mb"]) == (5.0, 260)
    assert [r["seconds"] for r in row["imported"]["runs"]] == [9.0, 7.0, 8.0]
    rss_ok, time_ratio, rss_ratio, _ = planlogs.planning_targets([row], run.check)
    assert (rss_ok.passed, time_ratio.value, time_ratio.passed, rss_ratio.value) == (True, 7.0 / 5.0, False, 310 / 260)
