"""The theory layer's public face: the model and its two file forms.

A theory is one model (:mod:`~evolt_cli.theory.model`: :class:`Theory`,
:class:`ActionTheory`, :class:`Candidate`, the canonical order and the
formatting of constants) written and read in two forms: the Prolog theory
file (:mod:`~evolt_cli.theory.prolog` writes it,
:mod:`~evolt_cli.theory.reader` reads it back) and JSON
(:mod:`~evolt_cli.theory.json`, both ways).  This module only gathers those
names, so that callers need one import, ``from evolt_cli.theory import
read_theory, to_prolog``, whichever module owns the code.
"""

from __future__ import annotations

from .model import (
    BANNER,
    DEFAULT_ATOL,
    DEFAULT_MAX_STEPS,
    DEFAULT_MIN_SUPPORT,
    DEFAULT_REFINE,
    DEFAULT_RTOL,
    JSON_VERSION,
    REFINE_MODES,
    ActionTheory,
    Candidate,
    Constant,
    Theory,
    candidate_term,
    candidate_text,
    canonical,
    canonical_constant,
    constant_value,
    feature_text,
    format_constant,
    format_header_number,
    test_text,
)
from .json import from_json, to_json
from .prolog import to_prolog
from .reader import Header, read_header, read_theory, read_theory_file, theory_from_clauses

__all__ = [
    "BANNER", "DEFAULT_ATOL", "DEFAULT_MAX_STEPS", "DEFAULT_MIN_SUPPORT", "DEFAULT_REFINE", "DEFAULT_RTOL", "JSON_VERSION",
    "REFINE_MODES", "ActionTheory", "Candidate", "Constant", "Header", "Theory", "candidate_term",
    "candidate_text", "canonical", "canonical_constant", "from_json", "constant_value", "feature_text", "format_constant", "format_header_number",
    "read_header", "read_theory", "read_theory_file", "theory_from_clauses", "test_text", "to_json", "to_prolog",
]  # fmt: skip
