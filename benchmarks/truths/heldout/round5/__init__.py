"""Held-out truth forms, round 5 (issue 31): written in ``forms.py`` here AFTER the code freeze
recorded in ``FROZEN_AT`` (rounds 1 to 4's forms are spent: development forms since their runs).
Nothing under ``tuner/`` changes until round 5's held-out run; see ``benchmarks/diagnose_heldout.py``
(``--round 5``) for the protocol."""
