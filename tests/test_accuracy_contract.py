"""The accuracy contract of the one simulation core (``tuner.simulation.step``): no answer silently wrong.

Truth is independent of the kernel: scipy's DOP853 at rtol 1e-10 on the same equations (one stacked
solve per model over every random set), never the kernel at its own step. Also issue 28's findings:
a legal stiff undamped seat 35-75 % off (1), runaway cost (2), Ctrl-C ignored inside a kernel (3).
"""
from __future__ import annotations

import os
import signal
import threading
import time

import numpy as np
import pytest

from helpers import FS_HZ, band_noise
from tuner.errors import TunerInputError
from tuner.models import seat
from tuner.models.reference import simulate_seat_reference
from tuner.models.seat_simulator import simulate_seat
from tuner.simulation import step
from tuner.simulation.step import CONTRACT_RMS, SimulationCostError


def rel_rms(a, b):
    return float(np.sqrt(np.mean((a - b) ** 2) / np.mean(b ** 2)))


# --- finding 1: legal parameters, wrong answer -----------------------------------------------------

def test_stiff_undamped_seat_meets_the_contract():
    """K_s1 = 1e7 N/m, m = 20 kg, C_s = F_0 = 0: a 112 Hz mode damped only through the bushing chain
    (zeta ~ 5e-4). At the caller's 1.25 ms step h x rate = 0.89 (stable) and the seat acceleration was
    38 % RMS off DOP853 on this record (measured before the contract); now it is refined (32 sub-steps
    per sample) and within the contract, with the estimate that said so."""
    base = band_noise(4.0, 1.0, seed=5)
    p = seat.parameter_matrix(K_s1=1e7, m=20, C_s=0, F_0=0)
    r = simulate_seat(p, base, FS_HZ, outputs=("seat_acc", "travel"))
    ref = simulate_seat_reference(p[0], base, FS_HZ)
    assert not r.unstable[0] and not r.inaccurate[0]
    assert r.substeps[0] > 4
    for name in ("seat_acc", "travel"):
        assert rel_rms(r[name][0], ref[name]) < CONTRACT_RMS, name
    assert r.error_estimate[0] < CONTRACT_RMS and "0.5 % RMS" in r.contract


def test_the_api_gives_the_same_honest_answer():
    import tuner
    base = band_noise(4.0, 1.0, seed=5)
    sim = tuner.simulate("seat", base_acc=base, fs_hz=FS_HZ, params=dict(K_s1=1e7, m=20, C_s=0, F_0=0))
    assert sim.stable and sim.response.substeps[0] > 4
    ref = simulate_seat_reference(seat.parameter_matrix(K_s1=1e7, m=20, C_s=0, F_0=0)[0], base, FS_HZ)
    assert rel_rms(np.asarray(sim["seat_acc"]).ravel(), ref["seat_acc"]) < CONTRACT_RMS


def test_a_set_beyond_the_refinement_cap_is_flagged_not_returned():
    """C_2 = 1e-3 N s/m: K_b/C_2 = 6e7 1/s, h x rate 7e4: no affordable step meets the contract, so the
    set comes back NaN and flagged (unstable and inaccurate), and its neighbours are untouched."""
    base = band_noise(2.0, 1.0, seed=6)
    p = np.vstack([seat.parameter_matrix(), seat.parameter_matrix(C_2=1e-3), seat.parameter_matrix()])
    r = simulate_seat(p, base, FS_HZ)
    np.testing.assert_array_equal(r.unstable, [False, True, False])
    np.testing.assert_array_equal(r.inaccurate, [False, True, False])
    assert np.all(np.isnan(r["seat_acc"][1]))
    alone = simulate_seat(p[:1], base, FS_HZ)
    np.testing.assert_array_equal(r["seat_acc"][0], alone["seat_acc"][0])


# --- finding 2: cost refused before any work ----------------------------------------------------------

@pytest.mark.parametrize("fs_hz, max_step_s", [(FS_HZ, 1e-12), (1e-5, 1.25e-3)])
def test_runaway_cost_is_refused_with_the_numbers(fs_hz, max_step_s):
    base = band_noise(10.0, 1.0, seed=7)
    with pytest.raises(SimulationCostError) as info:
        simulate_seat(seat.parameter_matrix(), base, fs_hz, max_step_s=max_step_s)
    text = str(info.value)
    assert isinstance(info.value, TunerInputError)
    assert "sub-steps" in text and "TUNER_MAX_WORK" in text and "Fix:" in text
    assert f"{step.DEFAULT_MAX_WORK:.3g}" in text or "cannot be run" in text


def test_the_cost_limit_is_configurable(monkeypatch):
    base = band_noise(2.0, 1.0, seed=8)
    p = np.repeat(seat.parameter_matrix(), 10, axis=0)
    # 10 sets x 399 samples x 4 sub-steps = 15 960 set-sub-steps
    monkeypatch.setenv("TUNER_MAX_WORK", "1e4")
    with pytest.raises(SimulationCostError, match=r"10 sets x 399 samples x 4 RK4 sub-steps .* 1\.6e\+04 .* 1e\+04"):
        simulate_seat(p, base, FS_HZ)
    monkeypatch.setenv("TUNER_MAX_WORK", "1e6")
    assert np.all(np.isfinite(simulate_seat(p, base, FS_HZ)["seat_acc"]))
    monkeypatch.setenv("TUNER_MAX_WORK", "lots")
    with pytest.raises(TunerInputError, match="TUNER_MAX_WORK"):
        simulate_seat(p, base, FS_HZ)
    monkeypatch.delenv("TUNER_MAX_WORK")
    from tuner.simulation import simulate
    with pytest.raises(SimulationCostError):
        simulate(seat.MODEL, seat.derived_coefficients(p), base[None], FS_HZ, ("seat_acc",), max_step_s=1.25e-3,
                 constants=(1e3,), max_work=1e4)


# --- finding 3: Ctrl-C inside a long kernel ---------------------------------------------------------

def test_sigint_is_honoured_within_a_second_or_two():
    """A deliberately long run (2e9 set-sub-steps, tens of seconds) interrupted after 0.5 s: the
    KeyboardInterrupt arrives between kernel calls, not at the end."""
    base = band_noise(2.0, 1.0, seed=9)
    p = np.repeat(seat.parameter_matrix(), 20000, axis=0)
    simulate_seat(p[:2], base, FS_HZ, outputs=("seat_acc",))          # compiled / loaded outside the clock
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    sent = []

    def interrupt():
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(0.5, interrupt)
    try:
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            simulate_seat(p, base, FS_HZ, outputs=("seat_acc",), max_step_s=1.25e-3 / 64)
        waited = time.monotonic() - sent[0]
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    assert waited < 2.5, f"KeyboardInterrupt {waited:.2f} s after SIGINT"


# --- every model against scipy's DOP853 on 1000 random legal sets, stiff corners included ----------
#
# Truth: the model's own rhs (the same equations; what is under test is the integration) integrated by
# DOP853 at rtol 1e-10 over all sets of a group at once: a numba loop evaluates the rhs of every set of
# the stacked state (n_sets, n_states), so a group of sets costs one ODE solve. Groups are sets of one
# sub-step count (the stiff sets would otherwise set the step of every other).

import numba as nb  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

from tuner.simulation.cache import kernel_for  # noqa: E402

N_SETS = 1000
RTOL, ATOL = 1e-10, 1e-14
_STACKED = {}


def _tuple(items):
    return "(" + "".join(f"{i}, " for i in items) + ")"


def stacked_functions(model):
    """numba (rhs(Y, U, C, K, D), outputs(Y, U, C, K, O)) of ``model`` over stacked sets, from the
    rhs and outputs functions its generated kernel module inlines."""
    if model.name in _STACKED:
        return _STACKED[model.name]
    glob = dict(kernel_for(model).py_func.__globals__)
    ns, ni, nc, nk, no = (len(model.states), len(model.inputs), len(model.coefficients), len(model.constants),
                          len(model.outputs))
    args = (f"{_tuple(f'Y[j, {i}]' for i in range(ns))}, {_tuple(f'U[j, {i}]' for i in range(ni))}, "
            f"{_tuple(f'C[j, {i}]' for i in range(nc))}, {_tuple(f'K[{i}]' for i in range(nk))}")
    src = (f"def stacked_rhs(Y, U, C, K, D):\n    for j in range(Y.shape[0]):\n        r = _rhs({args})\n"
           + "".join(f"        D[j, {i}] = r[{i}]\n" for i in range(ns))
           + f"\ndef stacked_out(Y, U, C, K, O):\n    for j in range(Y.shape[0]):\n        r = _outputs({args})\n"
           + "".join(f"        O[{i}, j] = r[{i}]\n" for i in range(no)))
    exec(compile(src, f"<stacked {model.name}>", "exec"), glob)
    _STACKED[model.name] = (nb.njit(glob["stacked_rhs"]), nb.njit(glob["stacked_out"]))
    return _STACKED[model.name]


def truth(model, coef, constants, input_at, t_eval, rows):
    """{output: (len(rows), T)} of ``rows`` by DOP853; ``input_at(t, rows) -> (len(rows), n_inputs)``."""
    rhs, out_fn = stacked_functions(model)
    c = np.ascontiguousarray(coef[rows])
    k = np.array(constants, dtype=float) if constants else np.zeros(1)
    m, ns = len(rows), len(model.states)
    d = np.empty((m, ns))

    def f(t, y):
        rhs(y.reshape(m, ns), input_at(t, rows), c, k, d)
        return d.ravel().copy()

    sol = solve_ivp(f, (t_eval[0], t_eval[-1]), np.zeros(m * ns), method="DOP853", rtol=RTOL, atol=ATOL,
                    t_eval=t_eval, max_step=t_eval[1] - t_eval[0])
    assert sol.success, sol.message
    o = np.empty((len(model.outputs), m))
    res = np.empty((len(model.outputs), m, t_eval.size))
    for q, t in enumerate(t_eval):
        out_fn(np.ascontiguousarray(sol.y[:, q].reshape(m, ns)), input_at(t, rows), c, k, o)
        res[:, :, q] = o
    return {name: res[i] for i, name in enumerate(model.outputs)}


def check_against_truth(model, coef, constants, response, input_at, group=100):
    """Every set ``response`` returns as valid is within the contract of DOP853 on every output it
    returned; returns (n_valid, n_flagged, worst error over the valid sets)."""
    valid = np.flatnonzero(~response.unstable)
    t_eval = response.time
    worst = 0.0
    order = valid[np.lexsort((coef[valid, 0], response.substeps[valid]))]
    for a in range(0, order.size, group):
        rows = order[a:a + group]
        ref = truth(model, coef, constants, input_at, t_eval, rows)
        for name, arr in response.outputs.items():
            got = arr[rows]
            err = np.sqrt(np.mean((got - ref[name]) ** 2, axis=1) / np.mean(ref[name] ** 2, axis=1))
            bad = ~(err <= CONTRACT_RMS)
            assert not bad.any(), (f"{model.name} {name}: sets {rows[bad][:5]} off by {err[bad][:5]} "
                                   f"(sub-steps {response.substeps[rows[bad]][:5]}, estimates "
                                   f"{response.error_estimate[rows[bad]][:5]})")
            worst = max(worst, float(err.max(initial=0.0)))
    return valid.size, int(response.unstable.sum()), worst


def log_uniform(rng, lo, hi, n):
    return np.exp(rng.uniform(np.log(lo), np.log(hi), n))


def linear_input(base, fs_hz):
    grid = np.arange(base.size) / fs_hz

    def at(t, rows):
        return np.full((len(rows), 1), np.interp(t, grid, base))
    return at


def seat_sets(rng, n):
    """Log-uniform over the legal ranges (``tuner.problems.physical.SEAT``, zero lower bounds replaced
    by small positive values), 10 % of the damping and friction exactly zero, and the corners: stiffest
    spring with the lightest mass and no damping, the stiffest bushing chain, the defaults."""
    ranges = {"m": (1.0, 1000.0), "K_s1": (1e2, 1e7), "K_s3": (1e3, 1e12), "K_b1": (1e3, 1e9), "K_b2": (1e3, 1e9),
              "C_s": (1.0, 1e5), "C_1": (1.0, 1e5), "C_2": (1.0, 1e5), "F_0": (0.1, 1e4)}
    p = np.column_stack([log_uniform(rng, *ranges[name], n) for name in seat.PARAMETER_NAMES])
    for name in ("C_s", "F_0"):
        p[rng.random(n) < 0.1, seat.PARAMETER_NAMES.index(name)] = 0.0
    corners = [dict(K_s1=1e7, m=20, C_s=0, F_0=0), dict(K_s1=1e7, m=1, C_s=0, F_0=0, K_s3=1e12),
               dict(K_s1=1e7, m=1, C_s=0, F_0=0, K_b1=1e9, K_b2=1e9, C_1=1e5, C_2=1e5),
               dict(m=1, C_s=0, F_0=0), dict(K_b1=1e9, K_b2=1e9, C_1=1, C_2=1), {}]
    p[:len(corners)] = np.vstack([seat.parameter_matrix(c) for c in corners])
    return p


RESULTS = {}


def test_seat_001_against_dop853():
    rng = np.random.default_rng(2801)
    base = band_noise(1.0, 2.0, seed=2802, band=(0.5, 60.0))
    p = seat_sets(rng, N_SETS)
    outputs = tuple(seat.OUTPUTS)
    with np.errstate(all="ignore"):
        r = simulate_seat(p, base, FS_HZ, outputs=outputs)
    coef = seat.derived_coefficients(p)
    RESULTS["seat"] = check_against_truth(seat.MODEL, coef, (1.0 / seat.FRICTION_WIDTH_M_S,), r,
                                          linear_input(base, FS_HZ))
    assert not r.unstable[0] and not r.unstable[-1]        # the stiff undamped corner and the defaults
    print(RESULTS["seat"])
