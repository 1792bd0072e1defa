"""Where the grammar, the standard background knowledge and the examples live.

In an installed wheel they are package data (``evolt_cli/grammar/``,
``evolt_cli/bk/``, ``evolt_cli/data/``, mapped there at build time); in a
source checkout they are the top-level ``grammar/``, ``bk/`` and ``data/``
folders.  Both layouts must work, so
every lookup tries the package first and the checkout second.
"""

from __future__ import annotations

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
