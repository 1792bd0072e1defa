"""What the public API accepts, and how it reads it (docs/api.md).

* *logs*: a path or a list of paths (``str`` or ``os.PathLike``); or a
  :class:`~evolt_cli.logs.read.Log` that :func:`read_logs` returned; or a
  list of terms already in memory (``state_spec/2``, ``action/3`` and
  ``episode/1`` facts, built with :mod:`evolt_cli.syntax.terms` or parsed
  with :func:`parse_facts`);
* *bk*: a path or a list of paths, or the
  :class:`~evolt_cli.knowledge.bk.BackgroundKnowledge` :func:`load_bk`
  returned (then ``std`` is what it was loaded with);
* *theory*: a :class:`~evolt_cli.theory.Theory`, a path, or a theory's text.

Paths are used and recorded (in a theory's header, in error positions) as
given; the CLI gives them relative to the working directory when they lie
below it, so that a theory's bytes do not depend on where a checkout lives.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Sequence, Union

from ..errors import EvoltError, UsageError

if TYPE_CHECKING:
    from ..knowledge.bk import BackgroundKnowledge
    from ..logs.read import Log
    from ..syntax.terms import Term
    from ..theory import Theory

Path = Union[str, "os.PathLike[str]"]
Logs = Union[Path, Sequence[Path], "Log", Sequence["Term"]]
BK = Union[Path, Sequence[Path], "BackgroundKnowledge"]
TheorySource = Union["Theory", Path]


def paths_of(given) -> list[str] | None:
    """The paths in ``given`` (one path or a sequence of them), else ``None``."""
    if isinstance(given, (str, os.PathLike)):
        return [os.fspath(given)]
    items = list(given)
    if all(isinstance(p, (str, os.PathLike)) for p in items):
        return [os.fspath(p) for p in items]
    return None


def load_bk(bk: BK = (), *, std: bool = True) -> BackgroundKnowledge:
    """Load background knowledge: ``bk/std.pl`` (unless ``std=False``), then the files in order.

    Args:
        bk: a path or paths of BK files (docs/background-knowledge.md); a loaded
            :class:`BackgroundKnowledge` is returned as it is.
        std: load the standard relations of ``bk/std.pl`` first (docs/std.md).

    Raises:
        ParseError: a file cannot be read or is not Prolog syntax.
        BKError: a clause is malformed, a declared type is unknown.
        ErrorList: several of these at once (``.errors`` lists them).
    """
    from ..knowledge.bk import BackgroundKnowledge, load_bk as load

    if isinstance(bk, BackgroundKnowledge):
        return bk
    paths = paths_of(bk)
    if paths is None:
        raise UsageError("bk must be a path, a list of paths or what load_bk returned")
    return load(paths, use_std=std)


def parse_facts(text: str, file: str = "<string>") -> list[Term]:
    """The clauses of ``text`` as terms (Prolog syntax, docs/logs.md#syntax-of-every-file).

    Args:
        text: Prolog text, such as the facts of a log file.
        file: the name error positions give the text.

    Raises:
        ParseError: the text is not valid syntax (located in ``file``).
    """
    from ..syntax.parser import parse_text

    return list(parse_text(text, file))


def read_logs(logs: Logs, bk: BK = (), *, std: bool = True) -> Log:
    """Read and validate logs against the types of the background knowledge.

    Args:
        logs: a path or paths of log files, or terms in memory (``state_spec/2``,
            ``action/3``, ``episode/1`` facts); a :class:`Log` is returned as it is.
        bk: the background knowledge whose types and keys the logs use.
        std: with the standard relations (``bk/std.pl``).

    Raises:
        DataError: inconsistent states or actions (types, keys, time stamps).
        ParseError: a file cannot be read or is not Prolog syntax.
        ErrorList: several problems at once, each located.
    """
    return read_input(logs, load_bk(bk, std=std))[1]


def read_input(logs: Logs, knowledge: BackgroundKnowledge) -> tuple[list[str] | None, Log]:
    """The paths (``None`` for data in memory) and the log."""
    from ..logs.read import Log, Reader, build_log
    from ..logs.read import read_logs as read_files

    keys = {k: v[0] for k, v in knowledge.keys.items()}
    if isinstance(logs, Log):
        return None, logs
    paths = paths_of(logs)
    if paths is not None:
        return paths, located(lambda: read_files(paths, knowledge.types, keys), paths)
    reader = Reader(knowledge.types)
    reader.read_clauses(list(logs))  # type: ignore[arg-type]
    return None, build_log(reader.snapshots, reader.actions, keys, (), reader.errors)


def located(work, paths: Sequence[str]):
    """Run ``work``; a log file that is really background knowledge becomes one error with the fix."""
    from ..errors import ErrorList, flatten
    from ..tasks.check import bk_given_as_log

    try:
        return work()
    except EvoltError as err:
        errors = bk_given_as_log(flatten(err), paths)
        raise (errors[0] if len(errors) == 1 else ErrorList(errors)) from None


def read_theory(theory: TheorySource) -> Theory:
    """Read a theory: a path to a theory file, or the text of one (Prolog or JSON).

    A ``str`` is a path when it holds no line break and no ``(`` or ``{``
    (a theory's text always does); an ``os.PathLike`` is always a path.  A
    :class:`Theory` is returned as it is.

    Args:
        theory: a path, a theory's text (Prolog or JSON), or a :class:`Theory`.

    Raises:
        ParseError: bad syntax, or the file cannot be read.
        DataError: facts that are not a theory's (docs/theories.md).
    """
    from pathlib import Path as FilePath

    from ..theory import Theory, read_theory as read

    if isinstance(theory, Theory):
        return theory
    if isinstance(theory, str) and not any(c in theory for c in "\n({"):
        theory = FilePath(theory)
    if isinstance(theory, os.PathLike):
        return read(FilePath(theory), os.fspath(theory))
    return read(theory)


def label_of(theory: TheorySource, default: str) -> str:
    """How reports name a theory: its path, or ``default`` for one in memory."""
    if isinstance(theory, os.PathLike) or (isinstance(theory, str) and not any(c in theory for c in "\n({")):
        return os.fspath(theory)
    return default
