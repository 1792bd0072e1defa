"""Text and JSON renderings of the tasks' results: :mod:`.diff` (``evolt diff``) and :mod:`.testrun` (``evolt test``).

They turn a result into a string and print nothing; the CLI writes the string."""
