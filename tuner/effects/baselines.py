"""Baseline models the effects are added to, in the kernel's parametrisation.

Baseline parameters (SI): m [kg], K_s1 [N/m], K_s3 [N/m^3], K_b [N/m], C_s [N s/m], C_1 [N s/m],
C_2 [N s/m], F_0 [N]. K_b is the series stiffness of the two damper bushings: only it reaches the
data (``tuner.models.seat``), so the diagnosis identifies K_b, not K_b1 and K_b2.

- ``seat``: paper 001, Eq. 1-4. m fixed at 65 kg (the matching block: a known mass; with m free
  the seat acceleration is invariant to scaling m, stiffnesses, dampings and F_0 together). Bounds:
  Table 1 of 001; K_b's bounds are the series values of Table 1's bushing bounds (80-150 kN/m
  each -> 40-75 kN/m).
- ``seat_linear``: the simpler baseline the four "simpler-baseline" effects are for: a linear
  spring K_s1 and a viscous damper C_s, no cubic term, no friction, no damper chain (K_b = 0 makes
  the chain carry no force; its state then just follows the travel).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..models import seat as seat_model

NAMES = ("m", "K_s1", "K_s3", "K_b", "C_s", "C_1", "C_2", "F_0")
UNITS = {"m": "kg", "K_s1": "N/m", "K_s3": "N/m^3", "K_b": "N/m", "C_s": "N s/m", "C_1": "N s/m",
         "C_2": "N s/m", "F_0": "N"}
LOG_SCALED = ("K_s3",)          # searched on a log scale (spans more than a factor 5)


@dataclass(frozen=True)
class BaselineParameter:
    name: str
    lower: float
    upper: float
    initial: float

    @property
    def unit(self) -> str:
        return UNITS[self.name]


@dataclass(frozen=True)
class Baseline:
    name: str
    description: str
    free: tuple                  # BaselineParameter, ...
    fixed: dict                  # name -> SI value
    features: tuple = ()         # e.g. ("damper_chain",)

    @property
    def free_names(self) -> tuple:
        return tuple(p.name for p in self.free)

    def full(self, free_values) -> np.ndarray:
        """(N, n_free) -> (N, 8) in NAMES order."""
        X = np.atleast_2d(np.asarray(free_values, dtype=float))
        out = np.empty((X.shape[0], len(NAMES)))
        for j, name in enumerate(NAMES):
            if name in self.fixed:
                out[:, j] = self.fixed[name]
        for j, name in enumerate(self.free_names):
            out[:, NAMES.index(name)] = X[:, j]
        return out

    def as_dict(self, full_row) -> dict:
        return {n: float(v) for n, v in zip(NAMES, full_row)}


_SEAT_K_B = seat_model.series_stiffness(seat_model.DEFAULTS["K_b1"], seat_model.DEFAULTS["K_b2"])

BASELINES: dict[str, Baseline] = {
    "seat": Baseline(
        "seat", "paper 001 Eq. 1-4: cubic rubber spring, Coulomb friction, asymmetric damper on bushings",
        free=(BaselineParameter("K_s1", 8e3, 30e3, 12e3),
              BaselineParameter("K_s3", 1800e3, 9950e3, 2120e3),
              BaselineParameter("K_b", 40e3, 75e3, 50e3),
              BaselineParameter("C_s", 100.0, 500.0, 100.0),
              BaselineParameter("C_1", 300.0, 1600.0, 600.0),
              BaselineParameter("C_2", 100.0, 1000.0, 200.0),
              BaselineParameter("F_0", 2.0, 30.0, 10.0)),
        fixed={"m": 65.0}, features=("damper_chain", "cubic_spring", "friction", "asymmetric_damper")),
    "seat_linear": Baseline(
        "seat_linear", "linear spring K_s1 and viscous damper C_s (a simpler baseline than 001's)",
        free=(BaselineParameter("K_s1", 8e3, 60e3, 20e3),
              BaselineParameter("C_s", 100.0, 2000.0, 500.0)),
        fixed={"m": 65.0, "K_s3": 0.0, "K_b": 0.0, "C_1": 1.0, "C_2": 1.0, "F_0": 0.0}),
}


def get_baseline(name: str) -> Baseline:
    try:
        return BASELINES[name]
    except KeyError:
        raise ValueError(f"unknown baseline model {name!r}; choose from {', '.join(BASELINES)}") from None


def coefficients(full) -> np.ndarray:
    """(N, 8) baseline parameters in NAMES order -> (N, 8) kernel coefficients
    (inv_m, K_s1, K_s3, K_b, C_s, K_b/C_1, K_b/C_2, F_0), as ``seat.derived_coefficients``."""
    p = np.atleast_2d(np.asarray(full, dtype=float))
    m, k_s1, k_s3, k_b, c_s, c_1, c_2, f_0 = p.T
    return np.column_stack([1.0 / m, k_s1, k_s3, k_b, c_s, k_b / c_1, k_b / c_2, f_0])


def from_seat_parameters(params) -> np.ndarray:
    """(N, 9) parameters in ``seat.PARAMETER_NAMES`` order -> (N, 8) in NAMES order."""
    p = np.atleast_2d(np.asarray(params, dtype=float))
    d = dict(zip(seat_model.PARAMETER_NAMES, p.T))
    k_b = seat_model.series_stiffness(d["K_b1"], d["K_b2"])
    return np.column_stack([d["m"], d["K_s1"], d["K_s3"], k_b, d["C_s"], d["C_1"], d["C_2"], d["F_0"]])


def seat_defaults() -> np.ndarray:
    """Table 3 averages of 001 in NAMES order (1, 8)."""
    return from_seat_parameters(seat_model.parameter_matrix())
