"""The tasks, one module each: :mod:`.learn`, :mod:`.check`, :mod:`.diff`, :mod:`.explain` and :mod:`.tester` (``evolt test``, with :mod:`.claims`, what a theory claims of one occurrence).

Each returns data and raises :class:`~evolt_cli.errors.EvoltError`; none prints."""
