"""`evolt diff` on the command line: exit codes and formats (the diff logic is in test_diff.py)."""

from __future__ import annotations

import json

from click.testing import CliRunner

from evolt_cli.cli import main

from golden import ROOT

EXPECTED = ROOT / "data/robot/expected.pl"


def diff(*args: str):
    return CliRunner().invoke(main, ["diff", *args], catch_exceptions=False)


def test_equal_theories_exit_0_despite_layout(tmp_path):
    shuffled = tmp_path / "shuffled.pl"
    lines = EXPECTED.read_text().splitlines()
    facts = "\n".join(reversed([l for l in lines if l.startswith(("action_observed", "action_changes"))]))
    rest = "\n".join(l for l in lines if not l.startswith(("action_observed", "action_changes")))
    shuffled.write_text("% reordered by hand\n" + facts + "\n" + rest + "\n")
    assert diff(str(EXPECTED), str(shuffled)).exit_code == 0


def test_changed_meaning_exits_1(tmp_path):
    changed = tmp_path / "changed.pl"
    changed.write_text(EXPECTED.read_text().replace("['C' = 2]", "['C' = 3]"))
    result = diff(str(EXPECTED), str(changed))
    assert result.exit_code == 1
    assert "travel_x" in result.stdout
    as_json = diff(str(EXPECTED), str(changed), "--format", "json")
    assert as_json.exit_code == 1
    assert json.loads(as_json.stdout)["equal"] is False


def test_bad_theory_exits_2(tmp_path):
    bad = tmp_path / "bad.pl"
    bad.write_text("action_theory(x, [], relation_is([).\n")
    result = diff(str(EXPECTED), str(bad))
    assert result.exit_code == 2
    assert "bad.pl:1:" in result.stderr
    missing = diff(str(EXPECTED), str(tmp_path / "nope.pl"))
    assert missing.exit_code == 2 and "no such file" in missing.stderr
