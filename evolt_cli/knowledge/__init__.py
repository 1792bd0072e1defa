"""Background knowledge: types, tolerance, loading BK, the interpreter and the compiler."""
