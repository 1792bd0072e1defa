"""The EVOLT pipeline, one module per step of learning (docs/refinement.md#the-steps-of-learning), and the one fold.

``occurrences`` pairs each action with its states (docs/logs.md#how-an-action-is-paired-with-its-states); then, for each
occurrence, ``effects`` (step 1), ``transitions`` (step 2), ``hypotheses``
(step 3) and ``refinement`` (step 4) turn it into an evolving action theory.
``fold`` strings the steps together, once, for every caller (``learn`` in
memory, streaming and with ``--jobs``, and ``explain``).
"""
