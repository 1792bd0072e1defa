"""The EVOLT pipeline, one module per step of SPEC section 6, and the one fold.

``occurrences`` pairs each action with its states (SPEC 2.5); then, for each
occurrence, ``effects`` (step 1), ``transitions`` (step 2), ``hypotheses``
(step 3) and ``refinement`` (step 4) turn it into an evolving action theory.
``fold`` strings the steps together, once, for every caller (``learn`` in
memory, streaming and with ``--jobs``, and ``explain``).
"""
