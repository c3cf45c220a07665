"""Analyses on top of a problem and a result: Eq. 9-10 sensitivities (``tuner.analysis.sensitivity``,
paper 001 section 3.1), local identifiability (``tuner.analysis.identifiability``) and, for vehicles
and the sim-to-real gap, the modules beside them. Import from the submodules: this package re-exports
nothing, so ``tuner.analysis.sensitivity`` is always the module."""
