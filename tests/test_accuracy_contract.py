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
