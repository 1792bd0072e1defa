"""Where the CLI's words go: consoles, error reports, warnings, output files.

Three rules hold for everything printed here:

* **Verbatim.**  Text that comes from data (file names, candidates, messages
  that quote a clause) is printed exactly as it is: every console is made with
  ``emoji=False, markup=False, highlight=False``, so ``states.pl:100:23`` never
  turns into an emoji and ``[bold]`` in an atom is not markup.  Styled parts
  are :class:`rich.text.Text` objects with explicit styles.
* **No wrapping.**  Lines are printed with ``soft_wrap=True``: a terminal
  wraps them, a pipe gets them whole (no hard break at 80 columns, no ``…``).
* **Streams.**  The theory or report goes to stdout; errors, warnings, notes,
  summaries and progress go to stderr.

Error reports are limited to ``--max-errors`` (default 20) with a count of
the rest.  Warnings always print (``--quiet`` hides only notes, summaries and
progress); ``--strict`` turns them into exit 2.

Output files (``-o``) are checked *before* any work is done -- the path is
not a folder, the nearest folder on it that exists is writable, it is none
of the inputs (standard input redirected from it included) -- and written
atomically, so a failed run (a full disk included) keeps an existing file.
Missing folders are made when the result is written (one rule for every
command that writes files: ``learn``, ``import``, ``example``, ``export``).
A symbolic link is followed: its target is written, the link stays.
``-o -`` is stdout; a device or other special file (say ``/dev/null``) is
written to in place, never replaced.  A result that cannot be written to
stdout (``> /dev/full``) is an error that says ``stdout``.
"""

from __future__ import annotations

import errno
import os
import stat
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from functools import cache
from typing import TYPE_CHECKING, Iterable, Sequence

from .. import defaults as D
from ..errors import EvoltError, SourceCache, UsageError, format_error

EXIT_OK, EXIT_DIFFERENT, EXIT_BAD = 0, 1, 2
DEFAULT_MAX_ERRORS = D.MAX_ERRORS


if TYPE_CHECKING:
    from rich.console import Console


@cache
def _console_class() -> type[Console]:
    """A rich console for which a closed pipe is a normal end (exit 0, quietly).

    rich is imported here, when something is first printed: a quiet run that
    writes its result to a file never needs it (and starts faster).
    """
    from rich.console import Console

    class _Console(Console):
        def _write_buffer(self) -> None:
            try:
                super()._write_buffer()
            except BrokenPipeError:
                raise
            except OSError as err:  # a full disk (> /dev/full), an I/O error
                del self._buffer[:]
                if err.errno == errno.EPIPE:
                    raise BrokenPipeError(*err.args) from None
                if not self.stderr:
                    raise cannot_write(None, err) from None
                self.quiet = True  # the messages are lost; the result is not
                quiet_broken_pipe(sys.stderr)

        def on_broken_pipe(self) -> None:
            if self.stderr:  # nobody reads the messages any more: the run goes on, its result is still saved
                self.quiet = True
                quiet_broken_pipe(sys.stderr)
                return
            quiet_broken_pipe()
            raise SystemExit(0)

    return _Console


def stderr_console() -> Console:
    """The console for everything that is not the result.

    A closed stderr (``evolt learn -o t.pl 2>&1 | head -2``) silences it and
    nothing else: the run goes on, writes its result and keeps its exit code.
    """
    return _console_class()(stderr=True, emoji=False, markup=False, highlight=False, soft_wrap=True)


def stdout_console() -> Console:
    """The console for a report that *is* the result (diff, explain, bk)."""
    return _console_class()(emoji=False, markup=False, highlight=False, soft_wrap=True)


def say(console: Console, text) -> None:
    """Print one line (str or rich Text) verbatim and unwrapped."""
    console.print(text, markup=False, emoji=False, highlight=False, soft_wrap=True)


# -- errors and warnings ---------------------------------------------------------


def report_errors(
    errors: Sequence[EvoltError],
    console: Console,
    max_errors: int = DEFAULT_MAX_ERRORS,
    rename: dict[str, str] | None = None,
) -> None:
    """The first ``max_errors`` errors in full, then how many were left out."""
    sources = SourceCache()
    shown = errors if max_errors <= 0 else errors[:max_errors]
    for err in shown:
        say(console, renamed(format_error(err, sources), rename))
    rest = len(errors) - len(shown)
    if rest:
        say(console, f"... and {rest} more error{'s' if rest != 1 else ''} (--max-errors {max_errors}; 0 shows all)")
    elif len(errors) > 1:
        say(console, f"{len(errors)} errors")


def report_warnings(warnings: Iterable[EvoltError], console: Console, rename: dict[str, str] | None = None) -> int:
    """Print each warning as ``file:line:col: warning: ...``; return how many."""
    sources = SourceCache()
    count = 0
    for warning in warnings:
        text = format_error(warning, sources).replace(f": {warning.kind}: ", ": warning: ", 1)
        say(console, renamed(text, rename))
        count += 1
    return count


def renamed(text: str, rename: dict[str, str] | None) -> str:
    """``text`` with the temporary file of standard input named as the user gave it (``-``)."""
    for old, new in (rename or {}).items():
        text = text.replace(old, new)
    return text


# -- standard input as a log ---------------------------------------------------------


@dataclass
class Inputs:
    """The log files, with ``-`` (standard input) saved to a temporary file.

    ``rename`` maps the temporary path back to ``-`` in messages and headers.
    """

    files: tuple[str, ...]
    rename: dict[str, str]
    _tmp: str | None = None

    def close(self) -> None:
        if self._tmp:
            Path(self._tmp).unlink(missing_ok=True)
            self._tmp = None


def read_inputs(files: Sequence[str]) -> Inputs:
    if "-" not in files:
        return Inputs(tuple(files), {})
    if list(files).count("-") > 1:
        raise UsageError("standard input ('-') can be given only once")
    fd, tmp = tempfile.mkstemp(prefix="evolt-stdin-", suffix=".pl")
    with os.fdopen(fd, "wb") as fh:
        fh.write(sys.stdin.buffer.read())
    return Inputs(tuple(tmp if f == "-" else f for f in files), {tmp: "-"}, tmp)


def relative(path: str) -> str:
    """``path`` relative to the working directory when it lies below it.

    Theory headers record the inputs; relative paths make the bytes the same
    wherever a checkout lives.
    """
    if path == "-":
        return path
    if not os.path.isabs(path):
        return os.path.normpath(path) if path.startswith("./") else path
    try:
        rel = os.path.relpath(path)
    except ValueError:  # another drive on Windows
        return path
    return path if rel.startswith("..") else rel


# -- output files ---------------------------------------------------------------------


def is_special(path: str) -> bool:
    """True for an existing device, FIFO or socket (written in place)."""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return False
    return not stat.S_ISREG(mode) and not stat.S_ISDIR(mode)


def check_output(output: str | None, inputs: Iterable[str] = ()) -> None:
    """Refuse, before any work, an output that cannot or must not be written."""
    if output is None or output == "-" or is_special(output):
        return
    target = Path(output)
    hint_o = "choose another -o path"
    if target.is_dir():
        raise UsageError(f"-o {output}: is a folder", hint="give a file name inside it, e.g. -o " + str(target / "theory.pl"))
    for given in inputs:
        if given == "-":
            if _stdin_is(target):
                raise UsageError(f"-o {output} is also standard input ('-' reads it); it would be overwritten",
                                 hint=hint_o)
            continue
        try:
            same = target.exists() and os.path.samefile(target, given)
        except OSError:
            same = False
        if same or (not target.exists() and target.resolve() == Path(given).resolve()):
            raise UsageError(f"-o {output} is also an input ({given}); it would be overwritten", hint=hint_o)
    target = Path(os.path.realpath(output))  # a symbolic link: its target is written (and its folder probed)
    folder, shown = target.parent, Path(output).parent
    while not folder.exists():  # missing folders are made when the result is written, as mkdir -p does
        folder, shown = folder.parent, shown.parent
    if not folder.is_dir():
        raise UsageError(f"-o {output}: {shown} is not a folder", hint=hint_o)
    try:
        fd, probe = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".probe", dir=folder)
    except OSError as err:
        raise UsageError(f"-o {output}: cannot write into {folder}: {err.strerror}", hint=hint_o) from None
    os.close(fd)
    os.unlink(probe)


def _stdin_is(target: Path) -> bool:
    """Is standard input redirected from the file ``target`` (``evolt learn - -o log.pl < log.pl``)?"""
    try:
        here = os.fstat(sys.stdin.fileno())
        there = os.stat(target)
    except (OSError, ValueError, AttributeError):
        return False
    return stat.S_ISREG(here.st_mode) and (here.st_dev, here.st_ino) == (there.st_dev, there.st_ino)


def refuse_clashes(plan: Iterable[tuple[Path, bytes]], force: bool) -> None:
    """The rule of the commands that write a folder (``example``, ``import``): a file that exists with
    other content is replaced only with ``--force``; one with the same content is left alone."""
    clashes = [str(p) for p, data in plan if p.exists() and (not p.is_file() or p.read_bytes() != data)]
    if clashes and not force:
        raise UsageError("these files exist with other content: " + ", ".join(clashes),
                         hint="choose another folder, or give --force to replace them")


def write_atomically(path: str, text: str) -> None:
    """Write ``text`` to ``path`` so that a failure never leaves a partial file.

    A symbolic link is followed: its target gets the new text, the link stays.
    """
    target = Path(os.path.realpath(path))
    folder = target.parent
    folder.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
        if target.exists():
            os.chmod(tmp, target.stat().st_mode & 0o777)
        else:
            os.chmod(tmp, 0o644)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_output(output: str | None, text: str) -> None:
    """The result to stdout (no ``-o``, or ``-o -``), a special file, or a file."""
    try:
        if output is None or output == "-":
            sys.stdout.write(text)
            sys.stdout.flush()
        elif is_special(output):
            with open(output, "w", encoding="utf-8", newline="\n") as fh:
                fh.write(text)
        else:
            write_atomically(output, text)
    except BrokenPipeError:
        raise
    except OSError as err:
        if err.errno == errno.EPIPE:
            raise
        raise cannot_write(output, err) from None


def cannot_write(output: str | None, err: OSError) -> UsageError:
    """The error for a result that could not be written to ``output`` (None or ``-``: stdout)."""
    why = "the disk is full" if err.errno == errno.ENOSPC else (err.strerror or str(err))
    if output is None or output == "-":
        return UsageError(f"stdout: cannot write: {why}", hint="write the result to a file instead: -o FILE")
    hint = "an existing file was left as it was" if not is_special(output) else "choose another -o path"
    return UsageError(f"-o {output}: cannot write: {why}", hint=hint)


def quiet_broken_pipe(stream=None) -> None:
    """After the reader of ``stream`` (stdout unless told) went away (``| head``): what follows goes nowhere."""
    stream = sys.stdout if stream is None else stream
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, stream.fileno())
        os.close(devnull)
    except (OSError, ValueError):  # pragma: no cover - a stream without a file descriptor
        pass
