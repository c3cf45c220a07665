"""Batched simulation of the seat model: a whole GA population over one or several records."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from . import seat
from .seat_kernel import CHUNK, integrate_batch

# Largest RK4 step [s]. 1.25 ms = 4 sub-steps per 200 Hz sample; keeps the seat acceleration
# within 0.1 % relative RMS of a DOP853 rtol=1e-10 reference on the bundled records (measured in
# tests/test_seat_simulator.py) and keeps RK4 stable (h*lambda < 1) for every parameter set inside
# Table 1's bounds of 001, whose stiffest mode is the bushing-damper chain K_b/C_2 <= 750 1/s.
MAX_STEP_S = 1.25e-3
# RK4's stability limit on the negative real axis is 2.785; beyond 2.5 a set is reported unstable.
STABILITY_LIMIT = 2.5


@dataclass(frozen=True)
class SeatResponse:
    """Outputs of N parameter sets over one record: each output is (N, T) in SI units
    (see ``seat.OUTPUTS``). ``unstable[i]`` marks sets that the fixed step could not integrate
    stably (their outputs are NaN); ``step_ratio`` is h times the fastest eigen-rate [-]."""

    time: np.ndarray
    outputs: dict
    params: np.ndarray
    unstable: np.ndarray
    step_ratio: np.ndarray
    step_s: float

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.outputs[name]
        except KeyError:
            raise KeyError(f"output {name!r} was not simulated; asked: {sorted(self.outputs)}") from None


def fastest_rate(coef: np.ndarray, friction_scale: float) -> np.ndarray:
    """Upper estimate of the fastest eigen-rate [1/s] of each set, for the stability check."""
    inv_m, k_s1, _, k_b, c_s, g_1, g_2, f_0 = coef.T
    bushing_chain = np.maximum(g_1, g_2)
    friction = f_0 * inv_m * friction_scale          # slope of the smoothed friction at v = 0
    mechanical = np.sqrt(np.abs(k_s1 + k_b) * inv_m) + c_s * inv_m
    return np.maximum.reduce([bushing_chain, friction, mechanical])


def simulate_seat(params, base_acc, fs_hz: float, outputs=("seat_acc", "travel"), *,
                  max_step_s: float = MAX_STEP_S, friction_width_m_s: float = seat.FRICTION_WIDTH_M_S,
                  threads: int | None = None) -> SeatResponse:
    """Simulate every row of ``params`` ((N, 9) in ``seat.PARAMETER_NAMES`` order, SI units)
    over the base acceleration ``base_acc`` [m/s^2] sampled at ``fs_hz``.

    ``threads`` caps numba's worker threads (default: all cores). Results do not depend on it.
    """
    params = np.atleast_2d(np.asarray(params, dtype=float))
    if params.shape[1] != len(seat.PARAMETER_NAMES):
        raise ValueError(f"params must have {len(seat.PARAMETER_NAMES)} columns "
                         f"({', '.join(seat.PARAMETER_NAMES)}), got shape {params.shape}")
    unknown = [o for o in outputs if o not in seat.OUTPUTS]
    if unknown:
        raise ValueError(f"unknown output(s) {unknown}; choose from {list(seat.OUTPUTS)}")
    base_acc = np.ascontiguousarray(base_acc, dtype=float)
    dt = 1.0 / fs_hz
    n_sub = max(1, math.ceil(dt / max_step_s - 1e-9))
    h = dt / n_sub
    friction_scale = 1.0 / friction_width_m_s
    with np.errstate(invalid="ignore", divide="ignore"):
        coef = np.ascontiguousarray(seat.derived_coefficients(params))
        ratio = h * fastest_rate(coef, friction_scale)
    bad = ~np.isfinite(ratio) | (ratio > STABILITY_LIMIT) | ~np.all(np.isfinite(coef), axis=1)
    order = list(seat.OUTPUTS)
    want = np.array([name in outputs for name in order])
    wanted = [name for name in order if name in outputs]
    out = np.empty((len(wanted), base_acc.size, params.shape[0]))
    safe = coef.copy()
    safe[bad] = seat.derived_coefficients(seat.parameter_matrix())[0]   # integrate a harmless set instead
    previous = numba.get_num_threads()
    if params.shape[0] <= CHUNK:
        threads = 1          # one chunk runs on one thread anyway; waking a second only costs time
    try:
        if threads:
            numba.set_num_threads(min(int(threads), numba.config.NUMBA_NUM_THREADS))
        integrate_batch(base_acc, dt, n_sub, safe, friction_scale, want, out)
    finally:
        numba.set_num_threads(previous)
    result = {}
    for s, name in enumerate(wanted):
        arr = out[s].T                       # (N, T) view
        arr[bad] = np.nan
        result[name] = arr
    return SeatResponse(time=np.arange(base_acc.size) * dt, outputs=result, params=params,
                        unstable=bad, step_ratio=ratio, step_s=h)
