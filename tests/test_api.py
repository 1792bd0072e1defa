"""The public API (docs/api.md): its surface, its results, and the CLI as its client.

* ``evolt_cli.__all__`` is pinned: the public surface changes only on purpose;
* on every shipped example the API learns the bytes ``evolt learn`` writes,
  in Prolog and JSON, from files and from facts held in memory;
* the exact command of the issue ("Done when") prints what ``evolt learn`` prints;
* every result has ``to_json()`` with ``format``/``version`` and an HTML table
  whose text is escaped; ``import evolt_cli`` loads neither Lark nor rich;
* the examples of docs/api.md run as doctests.
"""

from __future__ import annotations

import doctest
import json
import subprocess
import sys
import warnings

import pytest
from click.testing import CliRunner

import evolt_cli as evolt
from evolt_cli.cli import main

from golden import ROOT, Golden, goldens

pytestmark = pytest.mark.usefixtures("at_root")

PUBLIC = [
    "ActionTheory", "BKError", "BKListing", "Candidate", "CheckReport", "DataError", "ErrorList", "EvoltError",
    "EvoltWarning", "Explanation", "LearnReport", "ParseError", "Pos", "ReportPage", "TestReport", "Theory",
    "TheoryDiff", "UsageError", "__version__", "check", "diff", "explain", "export_pddl", "import_pddl", "learn",
    "learn_options", "learn_report", "list_bk", "load_bk", "parse_facts", "read_logs", "read_theory", "report", "test",
]  # fmt: skip
ROBOT = ["data/robot/states.pl", "data/robot/actions.pl"]


def test_the_public_names_are_pinned():
    assert evolt.__all__ == PUBLIC
    for name in PUBLIC:
        assert getattr(evolt, name) is not None, name
    with pytest.raises(AttributeError):
        evolt.no_such_name  # noqa: B018


def test_the_api_function_named_test_is_not_collected_by_pytest():
    assert evolt.test.__test__ is False
    assert evolt.TestReport.__test__ is False


def _cli(args: list[str]) -> str:
    result = CliRunner().invoke(main, args, catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return result.stdout


def _api_kwargs(args: list[str]) -> dict:
    """The options of an example's ``options.txt`` as API keywords; an option not known here fails the test."""
    kwargs: dict = {"bk": []}
    words = list(args)
    while words:
        word = words.pop(0)
        if word == "--bk":
            kwargs["bk"].append(words.pop(0))
        elif word == "--conditions":
            kwargs["conditions"] = True
        elif word in ("--atol", "--rtol", "--min-support"):
            kwargs[word[2:].replace("-", "_")] = float(words.pop(0))
        elif word in ("--max-steps", "--max-tests"):
            kwargs[word[2:].replace("-", "_")] = int(words.pop(0))
        elif word == "--refine":
            kwargs["refine"] = words.pop(0)
        else:
            pytest.fail(f"the API test does not know the option {word!r} of an example: add it to _api_kwargs")
    return kwargs


@pytest.mark.parametrize("golden", goldens(), ids=lambda g: g.id)
def test_api_bytes_equal_cli_bytes_on_every_example(golden: Golden):
    kwargs = _api_kwargs(golden.args())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", evolt.EvoltWarning)
        theory = evolt.learn(golden.inputs(), **kwargs)
    assert theory.to_prolog() == _cli(["learn", *golden.inputs(), *golden.args(), "-q"])
    assert theory.to_prolog() == golden.expected.read_text(encoding="utf-8")
    assert theory.to_json() == _cli(["learn", *golden.inputs(), *golden.args(), "-q", "--format", "json"])


@pytest.mark.parametrize("golden", [g for g in goldens() if g.mode == "intersect"], ids=lambda g: g.id)
def test_facts_in_memory_learn_the_same_bytes(golden: Golden):
    kwargs = _api_kwargs(golden.args())
    facts = []
    for path in golden.inputs():
        facts += evolt.parse_facts((ROOT / path).read_text(encoding="utf-8"), path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", evolt.EvoltWarning)
        theory = evolt.learn(facts, inputs=golden.inputs(), **kwargs)
        log = evolt.read_logs(golden.inputs(), kwargs["bk"])
        from_log = evolt.learn(log, **kwargs)
    assert theory.to_prolog() == golden.expected.read_text(encoding="utf-8")
    assert from_log.to_prolog() == theory.to_prolog()


def test_the_command_of_the_issue_prints_what_evolt_learn_prints():
    code = ("import evolt_cli as e; t = e.learn(['data/robot/states.pl', 'data/robot/actions.pl'], "
            "bk=['bk/robot.pl']); print(t.to_prolog())")
    api = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)
    cli = subprocess.run([sys.executable, "-m", "evolt_cli", "learn", *ROBOT, "--bk", "bk/robot.pl"], cwd=ROOT,
                         capture_output=True, text=True, timeout=120)
    assert api.returncode == 0 and cli.returncode == 0, api.stderr + cli.stderr
    assert api.stdout == cli.stdout + "\n"  # print() adds a newline after the file's last one
    assert cli.stdout == (ROOT / "data/robot/expected.pl").read_text(encoding="utf-8")


def test_hand_built_terms_learn_like_their_text():
    from evolt_cli.syntax.terms import Atom, Num, Struct, mklist

    def typed(value, type_name):
        return Struct(":", (value, Atom(type_name)))

    def state(t, count):
        return Struct("state_spec", (Num(t), mklist([mklist([Atom("count"), typed(Num(count), "num")])])))

    def action(t, step):
        return Struct("action", (Atom("add"), Num(t), mklist([typed(Num(step), "num")])))

    terms = [state(1, 0), action(2, 3), state(3, 3), action(4, 2), state(5, 5)]
    text = "state_spec(1, [[count, 0:num]]). action(add, 2, [3:num]). state_spec(3, [[count, 3:num]]).\n" \
           "action(add, 4, [2:num]). state_spec(5, [[count, 5:num]])."
    assert evolt.learn(terms) == evolt.learn(evolt.parse_facts(text))
    assert "add_to(X:num, P1:num, Z:num)" in evolt.learn(terms).to_prolog()


def test_bad_facts_in_memory_are_located_errors():
    with pytest.raises(evolt.DataError) as caught:
        evolt.learn(evolt.parse_facts("state_spec(1, [[count, 0:nosuchtype]]).", "mine.pl"))
    assert caught.value.file == "mine.pl" and caught.value.line == 1


def test_results_render_as_json_with_format_and_version_and_as_escaped_html(tmp_path):
    robot = evolt.read_theory("data/robot/expected.pl")
    results = {
        "evolt-test": evolt.test("data/robot/expected.pl", ROBOT, bk=["bk/robot.pl"]),
        "evolt-diff": evolt.diff("data/robot/expected.pl", "data/robot/expected-changed.pl"),
        "evolt-explain": evolt.explain("wait", ROBOT, bk=["bk/robot.pl"]),
        "evolt-check": evolt.check(ROBOT, bk=["bk/robot.pl"]),
        "evolt-bk": evolt.list_bk(["bk/robot.pl"]),
        "evolt-learn": evolt.learn_report(ROBOT, bk=["bk/robot.pl"]),
    }
    for fmt, result in results.items():
        document = json.loads(result.to_json())
        assert (document["format"], document["version"]) == (fmt, 2 if fmt == "evolt-test" else 1)  # test: version 2
        assert result.to_json().endswith("}\n")
        assert result._repr_html_().startswith("<table>")
        with pytest.raises(Exception):  # frozen
            result.x = 1
    # the CLI prints the same documents
    assert results["evolt-test"].to_json() == CliRunner().invoke(
        main, ["test", "data/robot/expected.pl", *ROBOT, "--bk", "bk/robot.pl", "--format", "json"]).stdout
    assert results["evolt-diff"].to_json() == CliRunner().invoke(
        main, ["diff", "data/robot/expected.pl", "data/robot/expected-changed.pl", "--format", "json"]).stdout
    assert json.loads(evolt.diff(robot, "data/robot/expected-changed.pl").to_json())["old"] == "old"  # in memory
    # text from the data is escaped
    weird = evolt.learn(evolt.parse_facts(
        "state_spec(1, [[count, 0:num]]). action('<b>&x', 2, []). state_spec(3, [[count, 1:num]])."))
    html = weird._repr_html_()
    assert "&lt;b&gt;&amp;x" in html and "<b>" not in html
    report = evolt.learn_report(evolt.parse_facts(
        "state_spec(1, [[count, 0:num]]). action('<b>&x', 2, []). state_spec(3, [[count, 1:num]])."))
    assert "&lt;b&gt;&amp;x" in report._repr_html_() and "<b>" not in report._repr_html_()


def test_read_theory_takes_a_path_or_a_text():
    text = (ROOT / "data/robot/expected.pl").read_text(encoding="utf-8")
    from_path = evolt.read_theory("data/robot/expected.pl")
    assert from_path == evolt.read_theory(text) == evolt.read_theory(ROOT / "data/robot/expected.pl")
    assert evolt.read_theory(from_path.to_json()) == from_path
    with pytest.raises(evolt.ParseError):
        evolt.read_theory("no/such/theory.pl")


def test_learn_warns_through_the_warnings_module():
    facts = evolt.parse_facts("state_spec(1, [[count, 0:num]]). action(inc, 2, []). state_spec(3, [[count, 1:num]]). "
                              "action(add, 4, [1:num]). action(add, 6, [1:num]).")  # inc is used: something is learned
    report = evolt.learn_report(facts)
    assert report.warnings, "an action with no post-state is warned about"
    with pytest.warns(evolt.EvoltWarning):
        evolt.learn(facts)


def test_importing_the_package_is_light():
    code = ("import sys, evolt_cli; "
            "print(sorted(m for m in ('lark', 'rich', 'click', 'evolt_cli.api', 'evolt_cli.tasks') if m in sys.modules))")
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert proc.stdout.strip() == "[]", proc.stdout + proc.stderr


def test_check_and_bk_print_json_documents():
    check = CliRunner().invoke(main, ["check", *ROBOT, "--bk", "bk/robot.pl", "--format", "json"])
    assert check.exit_code == 0
    document = json.loads(check.stdout)
    assert (document["format"], document["version"], document["ok"], document["errors"]) == ("evolt-check", 1, True, [])
    assert document["summary"].startswith("ok: 2 log file(s), 29 snapshots")
    listing = CliRunner().invoke(main, ["bk", "--bk", "bk/robot.pl", "--format", "json"])
    assert listing.exit_code == 0
    document = json.loads(listing.stdout)
    assert (document["format"], document["version"]) == ("evolt-bk", 1)
    assert document["files"] == ["bk/std.pl", "bk/robot.pl"]
    assert {r["group"] for r in document["relations"]} == {"candidate", "helper"}
    add_to = next(r for r in document["relations"] if r["name"] == "add_to")
    assert (add_to["group"], add_to["arity"], add_to["types"]) == ("candidate", 3, ["num", "num", "num"])
    grid = json.loads(CliRunner().invoke(main, ["bk", "--bk", "bk/robot.pl", "--bk", "bk/gridworld.pl",
                                                "--format", "json"]).stdout)
    assert {r["group"] for r in grid["relations"]} == {"candidate", "condition", "helper"}


def test_check_json_lists_the_errors_and_exits_2(tmp_path):
    bad = tmp_path / "bad.pl"
    bad.write_text("state_spec(1, [[r_pos, 3:dst]]).\nstate_spec(1, [[r_pos, 4:num]]).\n", encoding="utf-8")
    result = CliRunner().invoke(main, ["check", str(bad), "--format", "json"])
    assert result.exit_code == 2
    document = json.loads(result.stdout)
    assert document["ok"] is False and document["summary"] == ""
    first = document["errors"][0]
    assert (first["file"], first["line"], first["kind"]) == (str(bad), 1, "error")
    assert "dst" in first["message"]
    assert "error:" in result.stderr  # and the errors are reported as usual


def test_check_json_strict_fails_on_warnings(tmp_path):
    bk = tmp_path / "bk.pl"
    bk.write_text("helper(X) :- undefined_thing(X).\nrel(X:num, Y:num) :- helper(X), Y > X.\n", encoding="utf-8")
    args = ["check", *ROBOT, "--bk", "bk/robot.pl", "--bk", str(bk), "--format", "json"]
    loose = CliRunner().invoke(main, args)
    assert loose.exit_code == 0
    assert json.loads(loose.stdout)["warnings"], "a call of an undefined predicate is a warning"
    assert CliRunner().invoke(main, [*args, "--strict"]).exit_code == 2


def test_the_examples_of_docs_api_md_pass():
    failures, tried = doctest.testfile(str(ROOT / "docs/api.md"), module_relative=False, optionflags=doctest.ELLIPSIS)
    assert tried > 30
    assert failures == 0
