"""One result type for every solver: frozen, self-describing, exportable."""
from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field

from ..io.jsonable import to_jsonable as _plain


@dataclass(frozen=True)
class OptimizationResult:
    problem: str
    solver: str
    names: tuple                 # free parameter names
    units: tuple                 # their SI units
    x: tuple                     # best point, SI
    f: float                     # objective at x
    objective: str               # objective name
    objective_unit: str
    constraints: dict            # name -> constraint value at x (<= 0 feasible)
    feasible: bool
    n_evaluations: int
    n_failed: int                # evaluations that crashed / diverged (penalised, counted)
    time_s: float
    seed: int | None
    status: str                  # "converged" | "max_evaluations" | "stopped" | "failed"
    message: str
    history: tuple = ()          # ({"generation", "n_evaluations", "best_f", "feasible", ...}, ...)
    extras: dict = field(default_factory=dict)

    @property
    def params(self) -> dict:
        return dict(zip(self.names, self.x))

    def to_dict(self) -> dict:
        d = asdict(self)
        d["params"] = {n: {"value": v, "unit": u} for n, v, u in zip(self.names, self.x, self.units)}
        return _plain(d)

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2, allow_nan=True)
