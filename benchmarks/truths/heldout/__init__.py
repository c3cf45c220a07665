"""Held-out truth forms (issue 31): written after the code freeze recorded in ``FROZEN_AT``; see
``benchmarks/diagnose_heldout.py`` for the protocol."""
