"""PDDL interchange: :mod:`.importer` turns a PDDL domain and its trajectories into logs and BK; :mod:`.exporter` writes a learned theory as a PDDL domain (docs/planning.md).

It knows no task and no CLI (an import-linter contract)."""
