"""What an effect is, and the pieces every effect module shares.

An effect is an addition to a baseline seat model (``tuner.effects.baselines``): extra parameters
with names, SI units, bounds and an "off" value, up to ``MAX_STATES`` extra states, and ONE
right-hand side ``rhs`` that composes the baseline equations (``seat.seat_rhs``, written once) with
the effect's own terms. Every ``rhs`` has the same signature, so one kernel template integrates any
of them (``tuner.effects.kernel``):

    rhs(x, v, y, s0, s1, s2, q, inv_m, k_s1, k_s3, k_b, c_s, g_1, g_2, f_0, fscale, p0, p1, p2, p3)
      -> (dx, dv, dy, ds0, ds1, ds2, seat_acc, travel, travel_rate)

x, v, y are the baseline states of ``tuner.models.seat`` (travel across the suspension, its rate,
bushing deflection), s0-s2 the effect's own states (unused ones stay 0), q the base acceleration
[m/s^2], then the baseline's kernel coefficients (``baselines.coefficients``), the friction scale
1/eps [s/m], and the effect parameters p0-p3 in the order of ``Effect.parameters`` (SI units, padded
with 0). ``seat_acc`` is the seat-pan acceleration [m/s^2] a pan accelerometer reads; ``travel`` and
``travel_rate`` are what a travel sensor between pan and base reads [m, m/s] (not always x, v: with
a flexible frame the sensor also sees the frame's deflection).

At its "off" values an effect must reproduce the baseline bit for bit (tests/test_effects.py): the
effect terms are written as ``strength * something`` with strength exactly 0 when off, or behind a
branch on the off value when off is a limit (a rigid frame: f = inf).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numba as nb
import numpy as np

from ..models.seat import seat_rhs

MAX_STATES = 3          # extra states an effect may add
MAX_PARAMS = 4          # parameters an effect may add


@nb.njit(inline="always")
def saturation(u):
    """sgn smoothed as in tuner.models.seat_kernel: clip(u, -1, 1)."""
    return min(max(u, -1.0), 1.0)


@nb.njit(inline="always")
def rebound(y):
    return 1.0 if y >= 0.0 else 0.0


seat = nb.njit(inline="always")(seat_rhs)


@nb.njit(inline="always")
def baseline_terms(x, v, y, q, inv_m, k_s1, k_s3, k_b, c_s, g_1, g_2, f_0, fscale):
    """(dx, dv, dy, seat_acc) of the baseline, with the kernel's saturation and damper switch."""
    return seat(x, v, y, q, inv_m, k_s1, k_s3, k_b, c_s, g_1, g_2, f_0, fscale, saturation, rebound)


@dataclass(frozen=True)
class EffectParameter:
    """One parameter of an effect. ``off`` is the value at which the effect vanishes exactly (it
    may lie outside [lower, upper], e.g. inf for a rigid frame); ``log``: search it on a log scale;
    ``truth``: the (weak, strong) range the blind-case generator draws plausible truths from."""

    name: str
    unit: str
    default: float
    lower: float
    upper: float
    off: float
    description: str
    log: bool = False
    truth: tuple = ()

    def __post_init__(self):
        if not self.lower < self.upper:
            raise ValueError(f"effect parameter {self.name}: lower {self.lower} must be below upper {self.upper}")
        if self.log and self.lower <= 0:
            raise ValueError(f"effect parameter {self.name}: a log-scaled parameter needs lower > 0")


def _no_extra_rate(coef, eff, fscale):
    return np.zeros(len(coef))


@dataclass(frozen=True)
class Effect:
    """An addition to a baseline model. ``rhs`` is the numba function described in the module
    docstring; ``fastest_rate(coef, eff, fscale)`` -> (N,) an upper estimate [1/s] of the fastest
    eigen-rate the effect adds (for the RK4 stability check); ``redundant_in`` maps baseline names
    to the baseline parameter that already contains the effect (it is then not a candidate);
    ``requires`` lists baseline features the effect acts on (e.g. "damper_chain")."""

    name: str
    description: str
    parameters: tuple
    states: tuple
    rhs: Callable
    module: str
    fastest_rate: Callable = _no_extra_rate
    redundant_in: dict = field(default_factory=dict)
    requires: tuple = ()
    regime_hint: str = ""           # where in the data the effect shows, for reports

    def __post_init__(self):
        if len(self.parameters) > MAX_PARAMS:
            raise ValueError(f"effect {self.name}: at most {MAX_PARAMS} parameters, got {len(self.parameters)}")
        if len(self.states) > MAX_STATES:
            raise ValueError(f"effect {self.name}: at most {MAX_STATES} extra states, got {len(self.states)}")
        names = [p.name for p in self.parameters]
        if len(set(names)) != len(names):
            raise ValueError(f"effect {self.name}: duplicate parameter names {names}")

    @property
    def names(self) -> tuple:
        return tuple(p.name for p in self.parameters)

    @property
    def n_params(self) -> int:
        return len(self.parameters)

    def off_values(self) -> np.ndarray:
        return np.array([p.off for p in self.parameters], dtype=float)

    def default_values(self) -> np.ndarray:
        return np.array([p.default for p in self.parameters], dtype=float)

    def values(self, given: dict | None = None, **overrides) -> np.ndarray:
        """Parameter row from defaults plus ``given``/``overrides``; unknown names raise ValueError."""
        merged = {p.name: p.default for p in self.parameters}
        for source in (given or {}), overrides:
            for k, val in source.items():
                if k not in merged:
                    raise ValueError(f"effect {self.name} has no parameter {k!r}; its parameters: "
                                     f"{', '.join(merged) or '(none)'}")
                merged[k] = float(val)
        return np.array([merged[p.name] for p in self.parameters], dtype=float)

    def truth_values(self, strength: float) -> np.ndarray:
        """A plausible truth: each parameter interpolated between its (weak, strong) truth range,
        geometrically for log parameters; strength in [0, 1]."""
        if not 0.0 <= strength <= 1.0:
            raise ValueError(f"strength must be in [0, 1], got {strength}")
        out = []
        for p in self.parameters:
            lo, hi = p.truth if p.truth else (p.default, p.default)
            out.append(lo * (hi / lo) ** strength if p.log and lo > 0 and hi > 0 else lo + (hi - lo) * strength)
        return np.array(out, dtype=float)

    def applies_to(self, baseline) -> tuple[bool, str]:
        """(True, "") if the effect is a candidate for ``baseline``, else (False, why)."""
        if baseline.name in self.redundant_in:
            return False, f"already in the {baseline.name} baseline ({self.redundant_in[baseline.name]})"
        missing = [r for r in self.requires if r not in baseline.features]
        if missing:
            return False, f"acts on {', '.join(missing)}, which the {baseline.name} baseline does not have"
        return True, ""
