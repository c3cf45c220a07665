"""Solvers behind one interface: ``solver.solve(problem, seed=, backend=, progress=, x0=)`` returns an
OptimizationResult. Capabilities are attributes: ``supports_constraints``, ``needs_symbolic_model``."""
from __future__ import annotations

from ..errors import TunerInputError
from .result import OptimizationResult

SOLVER_NAMES = ("ga", "local", "collocation")


def get_solver(name: str, **options):
    """A solver by name with options for its options dataclass; unknown options raise ValueError."""
    if name == "ga":
        from .island_ga import IslandGA, IslandGAOptions as Opts
        cls = IslandGA
    elif name == "local":
        from .local_search import LocalSearch, LocalSearchOptions as Opts
        cls = LocalSearch
    elif name == "collocation":
        try:
            from .collocation import Collocation, CollocationOptions as Opts
        except ImportError as exc:  # casadi missing
            raise TunerInputError(f"the collocation solver needs casadi ({exc})", fix="pip install casadi") from None
        cls = Collocation
    else:
        raise TunerInputError(f"unknown solver {name!r}", fix=f"choose one of {', '.join(SOLVER_NAMES)}")
    from dataclasses import fields
    allowed = {f.name for f in fields(Opts)}
    unknown = sorted(set(options) - allowed)
    if unknown:
        raise TunerInputError(f"solver {name!r} has no option {unknown[0]!r}", where=f"solver.{name}",
                              fix=f"its options are {', '.join(sorted(allowed))}")
    try:
        return cls(Opts(**options))
    except (TypeError, ValueError) as exc:
        raise TunerInputError(str(exc), where=f"solver.{name}", fix="correct the solver option") from None


__all__ = ["OptimizationResult", "get_solver", "SOLVER_NAMES"]
