"""Ask SWI-Prolog, in one batch, whether it reads each of many texts (test helper).

``swi_reads(texts, tmp_path)`` writes every text to a file of its own and runs
one ``swipl`` process that reads every file with ``read_term/3``
(``syntax_errors(error)``), so a whole corpus costs one process start.  It
returns one bool per text, or None when ``swipl`` is not installed.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

SWIPL = shutil.which("swipl")

_PROGRAM = """\
read_all(S) :- read_term(S, T, [syntax_errors(error)]), ( T == end_of_file -> true ; read_all(S) ).
check(F) :- catch(setup_call_cleanup(open(F, read, S, [encoding(utf8)]), read_all(S), close(S)), _, fail), !,
    format("ok~n").
check(_) :- format("error~n").
main :- current_prolog_flag(argv, Files), forall(member(F, Files), check(F)).
"""

_CODES = """\
show(F) :- setup_call_cleanup(open(F, read, S, [encoding(utf8)]), read_term(S, T, []), close(S)),
    T = x(A), atom_codes(A, Cs), format("~w~n", [Cs]).
main :- current_prolog_flag(argv, Files), forall(member(F, Files), (catch(show(F), _, format("error~n")) -> true ; true)).
"""


def _run(program: str, texts: list[str], tmp_path: Path) -> list[str]:
    prog = tmp_path / "swi_prog.pl"
    prog.write_text(program)
    files = []
    for i, text in enumerate(texts):
        path = tmp_path / f"swi_in_{i}.pl"
        path.write_bytes(text.encode("utf-8"))
        files.append(str(path))
    proc = subprocess.run(
        [SWIPL, "-q", "-g", "main", "-t", "halt", str(prog), "--", *files],
        capture_output=True,
        text=True,
        timeout=120,
    )
    lines = proc.stdout.splitlines()
    assert len(lines) == len(texts), proc.stdout + proc.stderr
    return lines


def swi_reads(texts: list[str], tmp_path: Path) -> list[bool] | None:
    """Does SWI-Prolog read each text without a syntax error?"""
    if SWIPL is None:
        return None
    return [line == "ok" for line in _run(_PROGRAM, texts, tmp_path)]


def swi_atom_codes(texts: list[str], tmp_path: Path) -> list[list[int] | None] | None:
    """For texts ``x('...').``: the character codes of the atom SWI-Prolog reads (None: a syntax error)."""
    if SWIPL is None:
        return None
    out: list[list[int] | None] = []
    for line in _run(_CODES, texts, tmp_path):
        out.append(None if line == "error" else [int(c) for c in line.strip("[]").split(",") if c])
    return out
