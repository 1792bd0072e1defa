"""Run the ENHSP planner (the jar of the PyPI package ``up-enhsp``) on a domain and a problem (test helper).

``enhsp_output(tmp_path, domain, problem)`` is what ENHSP prints; ``enhsp_plan`` asserts that it solved the
problem and returns the plan's steps (``"(drive rover1 wp1 wp2)"``).  Tests that call them carry
``@needs_java``; without the ``plan`` extra they skip (``pytest.importorskip``), each with its reason.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

needs_java = pytest.mark.skipif(shutil.which("java") is None, reason="ENHSP needs Java (apt-get install default-jre-headless)")


def enhsp_output(tmp_path: Path, domain: Path, problem: Path) -> str:
    up_enhsp = pytest.importorskip("up_enhsp")
    jar = Path(up_enhsp.__file__).parent / "ENHSP" / "enhsp.jar"
    out = subprocess.run(["java", "-jar", str(jar), "-o", str(domain), "-f", str(problem)],
                         capture_output=True, text=True, timeout=120, cwd=tmp_path)
    return out.stdout + out.stderr


def enhsp_plan(tmp_path: Path, domain: Path, problem: Path) -> list[str]:
    text = enhsp_output(tmp_path, domain, problem)
    assert "Problem Solved" in text, text
    return [line.split(":", 1)[1].strip() for line in text.splitlines() if line.strip()[:1].isdigit() and ": (" in line]
