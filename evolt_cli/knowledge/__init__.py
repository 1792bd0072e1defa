"""Background knowledge: types (:mod:`.types`), loading and checking BK files (:mod:`.bk`) and the engine that proves relations (:mod:`.engine`, on the SLD machinery of :mod:`evolt_cli.sld`)."""
