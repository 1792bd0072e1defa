"""``evolt check``: parse and validate everything, report every error.

Background knowledge is loaded first (its type declarations are needed to
validate the data).  If it has errors, they are kept and the data is still
checked against the standard knowledge alone, so one run shows the problems
of every file.
"""

from __future__ import annotations

from typing import Sequence

from ..knowledge.bk import load_bk
from ..logs.read import read_logs
from ..errors import ErrorList, EvoltError, flatten


def check_inputs(files: Sequence[str], bk_files: Sequence[str], use_std: bool = True) -> str:
    """A one-line summary when all is well; raises every error otherwise."""
    errors: list[EvoltError] = []
    try:
        bk = load_bk(list(bk_files), use_std=use_std)
    except EvoltError as err:
        errors.extend(flatten(err))
        bk = load_bk([], use_std=use_std)
    log = None
    try:
        log = read_logs(files, bk.types, {k: v[0] for k, v in bk.keys.items()})
    except EvoltError as err:
        errors.extend(flatten(err))
    if errors:
        raise errors[0] if len(errors) == 1 else ErrorList(errors)
    assert log is not None
    snapshots = sum(len(s) for s in log.snapshots.values())
    episodes = len(log.snapshots)
    relations = len(bk.candidates)
    return (
        f"ok: {len(files)} log file(s), {snapshots} snapshots in {episodes} episode(s), "
        f"{len(log.actions)} actions; {len(bk.files)} bk file(s), {relations} candidate relations"
    )
