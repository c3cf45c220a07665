"""Held-out truth forms, round 6 (issue 31): written in ``forms.py`` here AFTER the code freeze
recorded in ``FROZEN_AT`` (rounds 1 to 5's forms are spent: development forms since their runs).
Nothing under ``tuner/`` changes until round 6's held-out run; see ``benchmarks/diagnose_heldout.py``
(``--round 6``) for the protocol."""
