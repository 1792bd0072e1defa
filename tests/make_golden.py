"""Re-learn every expected theory in data/ (`make golden`). Review the diff!"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from golden import ROOT, goldens  # noqa: E402


def main() -> None:
    os.chdir(ROOT)
    for g in goldens():
        cmd = [sys.executable, "-m", "evolt_cli", "learn", *g.inputs(), *g.args(), "-q", "-o", str(g.expected)]
        subprocess.run(cmd, check=True)
        print(f"wrote {g.expected.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
