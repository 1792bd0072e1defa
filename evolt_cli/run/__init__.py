"""Execution machinery that knows no task: the worker pool of ``--jobs`` (:mod:`.pool`), what a worker reads and folds (:mod:`.shares`), episodes cut into time windows (:mod:`.cuts`) and Dask (:mod:`.cluster`).

It may not import :mod:`evolt_cli.tasks`, :mod:`evolt_cli.reports` or the CLI (an import-linter contract)."""
