"""Where the grammar, the standard background knowledge and the examples live.

In an installed wheel they are package data (``evolt_cli/grammar/``,
``evolt_cli/bk/``, ``evolt_cli/data/``, mapped there at build time); in a
source checkout they are the top-level ``grammar/``, ``bk/`` and ``data/``
folders.  Both layouts must work, so
every lookup tries the package first and the checkout second.

:func:`cache_file` is the one place EVOLT keeps something between runs (the
compiled grammar): a directory of the user's own, never a shared one.
"""

from __future__ import annotations

import os
import stat
from importlib.resources import files
from pathlib import Path

PACKAGE = "evolt_cli"
_CHECKOUT = Path(__file__).resolve().parent.parent


def in_package(folder: str, name: str) -> bool:
    """True when ``folder/name`` ships inside the installed package."""
    return (files(PACKAGE) / folder / name).is_file()


def resource_path(folder: str, name: str) -> Path:
    """A filesystem path to a shipped resource (for tools such as swipl)."""
    packaged = files(PACKAGE) / folder / name
    if packaged.is_file():
        return Path(str(packaged))
    return _CHECKOUT / folder / name


def resource_folder(folder: str) -> Path:
    """A filesystem path to a shipped folder (``data`` for the examples, ``bk``)."""
    packaged = files(PACKAGE) / folder
    if packaged.is_dir():
        return Path(str(packaged))
    return _CHECKOUT / folder


def cache_file(name: str) -> str | None:
    """``$XDG_CACHE_HOME/evolt/NAME`` (else ``~/.cache/evolt/NAME``), or None: do not cache.

    The directory is created private (0700).  It is used only when it is a
    real directory owned by this user that nobody else may write to: a cache
    in a shared directory such as ``/tmp`` could be replaced by another user,
    and the grammar cache is a pickle.  ``EVOLT_NO_CACHE=1`` turns caching off.
    """
    if os.environ.get("EVOLT_NO_CACHE"):
        return None
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    if not os.path.isabs(base):
        return None  # no home directory to speak of
    folder = os.path.join(base, "evolt")
    try:
        os.makedirs(folder, mode=0o700, exist_ok=True)
        info = os.lstat(folder)
    except OSError:
        return None
    getuid = getattr(os, "getuid", None)
    if not stat.S_ISDIR(info.st_mode) or info.st_mode & 0o022 or (getuid is not None and info.st_uid != getuid()):
        return None
    return os.path.join(folder, name)
