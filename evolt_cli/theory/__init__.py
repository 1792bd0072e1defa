"""Theory files (SPEC 7): the model (core), the Prolog writer (prolog) and reader (reader), JSON (json).

Every public name is gathered in :mod:`~evolt_cli.theory.model`.
"""
