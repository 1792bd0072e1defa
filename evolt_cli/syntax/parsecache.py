"""Parsed files remembered between runs, so that background knowledge is read without Lark.

Every run reads background knowledge, and nearly every run reads the same
files: ``bk/std.pl`` and a domain file that seldom changes.  Parsing them is
cheap, but the parser is not: importing Lark and loading the grammar take
longer than the rest of EVOLT's start-up.  So the clauses of a text that
parsed without an error are kept, pickled, in the user's own cache folder
(:func:`~evolt_cli.resources.cache_file`: private to the user, never a shared
folder; ``EVOLT_NO_CACHE=1`` turns it off), under the SHA-256 of everything
the result depends on:

* the text and the file name (every position names its file);
* the source of the ``syntax`` package and the grammar, and the versions of
  Lark and Python -- so an upgraded or edited EVOLT never meets the clauses
  an older one made.

A hit gives exactly the clauses, positions included, that parsing gives (a
test checks every shipped file both ways).  Anything else is a miss and
parses as usual: a text with errors (never kept, so its errors are always
reported in full), an unreadable, truncated or foreign cache file, no cache
folder.  At most :data:`KEEP` files are kept; writing one more removes the
oldest.  Writes are atomic (a temporary file renamed into place), so two
runs at once never read half a file.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
import os
import pickle
import sys
import tempfile
from pathlib import Path

from .. import resources
from ..errors import EvoltError
from .parser import parse_text_collect
from .terms import Atom, Num, Struct, Term, Var

KEEP = 64
"""Parsed files kept in the cache folder."""

_PREFIX = "parsed-"
_MAGIC = b"evolt-parsed-1\n"


@functools.cache
def _stamp() -> bytes:
    """What every cached result depends on besides its text: the syntax code, the grammar, Lark, Python."""
    digest = hashlib.sha256(_MAGIC)
    for path in sorted(Path(__file__).parent.glob("*.py")):
        digest.update(path.name.encode() + b"\0" + path.read_bytes())
    digest.update(resources.resource_path("grammar", "evolt.lark").read_bytes())
    spec = importlib.util.find_spec("lark")  # found, not imported
    if spec is not None and spec.origin:
        digest.update(Path(spec.origin).read_bytes())  # lark/__init__.py names its version
    digest.update(sys.version.encode())
    return digest.digest()


def _key(text: str, file: str) -> str:
    digest = hashlib.sha256(_stamp())
    digest.update(file.encode("utf-8", "surrogatepass") + b"\0" + text.encode("utf-8", "surrogatepass"))
    return digest.hexdigest()


def parse_known(text: str, file: str) -> tuple[tuple[Term, ...], list[EvoltError]]:
    """:func:`~evolt_cli.syntax.parser.parse_text_collect`, from the cache when this text was parsed before."""
    path = resources.cache_file(_PREFIX + _key(text, file))
    if path is not None:
        terms = _load(path)
        if terms is not None:
            return terms, []
    terms, errors = parse_text_collect(text, file)
    if path is not None and not errors:
        _store(path, terms)
    return terms, errors


_DAMAGED = (OSError, EOFError, pickle.UnpicklingError, AttributeError, ImportError, IndexError, TypeError, ValueError,
            RecursionError)
"""What reading a damaged, truncated or foreign cache file raises: a miss, and the file is written again."""


def _load(path: str) -> tuple[Term, ...] | None:
    try:
        with open(path, "rb") as f:
            if f.read(len(_MAGIC)) != _MAGIC:
                return None
            terms = pickle.load(f)
    except _DAMAGED:
        return None
    if isinstance(terms, tuple) and all(isinstance(t, (Atom, Num, Struct, Var)) for t in terms):
        return terms
    return None


def _store(path: str, terms: tuple[Term, ...]) -> None:
    folder = os.path.dirname(path)
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(prefix=".parsed-", dir=folder)
        with os.fdopen(fd, "wb") as f:
            f.write(_MAGIC)
            pickle.dump(terms, f, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, path)
    except (OSError, pickle.PicklingError, RecursionError):  # not kept: the next run parses again
        if tmp is not None and os.path.exists(tmp):
            os.unlink(tmp)
        return
    _prune(folder)


def _prune(folder: str) -> None:
    """Keep the :data:`KEEP` newest parsed files."""
    try:
        entries = [e for e in os.scandir(folder) if e.name.startswith(_PREFIX)]
        if len(entries) <= KEEP:
            return
        entries.sort(key=lambda e: (e.stat().st_mtime_ns, e.name))
        for old in entries[: len(entries) - KEEP]:
            os.unlink(old.path)
    except OSError:  # another run pruned first
        pass
