"""Bad input is a located error, exit 2, never a traceback (issue 25, items 6 and 8)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from evolt_cli.cli import main

REPO = Path(__file__).resolve().parent.parent
ROBOT = REPO / "data" / "robot"
LOGS = [str(ROBOT / "states.pl"), str(ROBOT / "actions.pl"), "--bk", str(REPO / "bk" / "robot.pl")]


def run(*args: str):
    return CliRunner().invoke(main, list(args))


def _json_theory(tmp_path: Path) -> dict:
    done = run("learn", *LOGS, "-q", "--format", "json")
    assert done.exit_code == 0, done.stderr
    return json.loads(done.stdout)


@pytest.mark.parametrize("where", ["actions", "value"])
def test_a_deeply_nested_json_theory_is_a_located_error(tmp_path, where):
    doc = _json_theory(tmp_path)
    good = tmp_path / "good.json"
    good.write_text(json.dumps(doc))
    deep = "[" * 1000 + "]" * 1000
    if where == "actions":
        text = json.dumps(doc).replace('"actions": [', '"actions": [' + deep + ", ", 1)
    else:
        text = json.dumps({**doc, "extra": json.loads("[" * 200 + "]" * 200)}).replace("[[", "[" * 900 + "[[", 1)
        text = text.replace("]]", "]]" + "]" * 900, 1)
    bad = tmp_path / "deep.json"
    bad.write_text(text)
    for args in (["diff", str(good), str(bad)], ["test", str(bad), *LOGS]):
        done = run(*args)
        assert done.exit_code == 2, done.output
        assert f"{bad}:1:" in done.stderr and "nested more than 256 levels deep" in done.stderr
        assert done.exception is None or isinstance(done.exception, SystemExit)
