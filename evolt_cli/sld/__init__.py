"""The SLD machinery that proves background knowledge: built-in predicates (builtins, predicates, control), arithmetic (arith), the interpreter (machine), the compiler (compile, closures), terms inside proofs (termops, termgoals), theory constants (constants) and tolerance (tolerance).

:mod:`evolt_cli.knowledge.engine` is the face the layers above call."""
