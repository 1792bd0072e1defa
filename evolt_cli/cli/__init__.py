"""The command line: the only package that prints or chooses exit codes.

One click group (:class:`~evolt_cli.cli.options.EvoltGroup`), one small
function per command, in modules named for their commands: :mod:`.learning`
(``learn``, ``check``), :mod:`.diff_explain` (``diff``, ``explain``),
:mod:`.theory_checks` (``test``), :mod:`.pddl_commands` (``import pddl``,
``export pddl``) and :mod:`.bk_and_example` (``bk``, ``example``).
:mod:`.options` holds the shared options and their validation, :mod:`.output`
the consoles, error reports and output files, :mod:`.render` the rich
rendering of reports.

Every command turns :class:`~evolt_cli.errors.EvoltError` -- and click's own
usage errors -- into ``file:line:col: error: ...`` (or ``evolt: error: ...``)
on stderr with the source line, a caret and a hint, and exits 2; a Python
traceback appears only with ``--debug``.  The result goes to stdout or to
``-o FILE``; everything else goes to stderr, so piping the result stays clean.
"""

from __future__ import annotations

import click

from .. import __version__
from .bk_and_example import bk_command, example
from .learning import check, learn
from .options import EvoltGroup
from .output import EXIT_BAD, EXIT_DIFFERENT, EXIT_OK, write_atomically
from .diff_explain import diff, explain
from .pddl_commands import export, import_
from .report_command import report
from .theory_checks import theory_test_command


@click.group(cls=EvoltGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="evolt")
def main() -> None:
    """EVOLT learns what actions mean from logged states.

    It reads state snapshots and the actions issued between them, plus typed
    background knowledge, and writes per action a theory: which features the
    action changes and which background relation explains each change.

    \b
    Example:
      evolt example robot .
      evolt learn data/robot/states.pl data/robot/actions.pl --bk bk/robot.pl -o theory.pl
      evolt diff data/robot/expected.pl theory.pl
    """


for _command in (learn, check, diff, explain, theory_test_command, report, bk_command, example, export):
    main.add_command(_command)
main.add_command(import_, "import")

__all__ = ["EXIT_BAD", "EXIT_DIFFERENT", "EXIT_OK", "main", "write_atomically"]

if __name__ == "__main__":  # pragma: no cover
    main()
