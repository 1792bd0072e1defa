import os
import sys
from pathlib import Path

import pytest
from hypothesis import settings

# tests/ holds small shared helpers (golden.py, strategies.py, values.py) imported by name.
sys.path.insert(0, str(Path(__file__).resolve().parent))

# A property holds or fails whatever one example takes, and CI machines are
# shared and sometimes slow: no per-example deadline.  In CI the examples are
# also derandomised, so a red run is reproducible; locally they stay random
# and keep exploring.
settings.register_profile("local", deadline=None)
settings.register_profile("ci", deadline=None, derandomize=True)
settings.load_profile("ci" if os.environ.get("CI") else "local")


@pytest.fixture
def at_root(monkeypatch):
    """Run the test from the repository's root, where the examples' relative paths hold.

    Modules whose tests all need it say ``pytestmark = pytest.mark.usefixtures("at_root")``.
    """
    monkeypatch.chdir(Path(__file__).resolve().parent.parent)


@pytest.fixture
def shares_learned(monkeypatch):
    """What every call of ``learn_shares`` returned, in order (None: the whole log was read instead)."""
    from evolt_cli.tasks import learn as learn_module

    done: list = []
    real = learn_module.learn_shares
    monkeypatch.setattr(learn_module, "learn_shares", lambda *a, **k: done.append(real(*a, **k)) or done[-1])
    return done
