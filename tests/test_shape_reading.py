"""The curve classifier of ``tuner.effects.shapes.reading`` on curves whose class is known by
construction (a spring plus a stop, a cubic, free play, a blow-off valve, friction): the classes the
issue's scoring counts in (place and shape class), checked on analytic force laws."""
import numpy as np
import pytest

from tuner.effects import EFFECTS
from tuner.effects.faults import FAULTS
from tuner.effects.shapes import PLACES, ShapeReading, classify_curve, curve_grid

X = curve_grid(0.03)
V = curve_grid(0.4)
K = 1e4                     # N/m, a seat's main spring
C = 800.0                   # N s/m, a seat damper


def hinge(u):
    return np.maximum(u, 0.0)


@pytest.mark.parametrize("force, shape", [
    (K * X, "linear"),
    (1.2 * K * X, "linear"),
    (K * X + 2e7 * X ** 3, "hardening"),                              # rate x 3.7 at 30 mm, gradual
    (K * X + 5e4 * np.sign(X) * hinge(np.abs(X) - 0.012), "knee"),    # bump stops at +-12 mm
    (K * X + 2e5 * hinge(X - 0.012), "asymmetric"),                   # a rebound stop only
    (K * X + 3e6 * X ** 2, "asymmetric"),                             # an even (gas-law) term
    (K * np.sign(X) * hinge(np.abs(X) - 0.005), "dead_zone"),         # 5 mm of free play
    (K * X - 4e3 * np.sign(X) * hinge(np.abs(X) - 0.012), "softening"),
])
def test_elastic_curves(force, shape):
    assert classify_curve(X, force)[0] == shape


@pytest.mark.parametrize("force, shape", [
    (C * V, "linear"),
    (C * np.sign(V) * np.minimum(np.abs(V), 0.05) + 200 * V, "softening"),     # blow-off above 0.05 m/s
    (C * V + 4000 * V * np.abs(V), "hardening"),                              # an orifice both ways
    (np.where(V > 0, 1200.0, 500.0) * V, "asymmetric"),                       # rebound over compression
    (30 * np.tanh(V / 1e-3) + 300 * V, "stick_slip"),                         # 30 N of friction
])
def test_damping_curves(force, shape):
    assert classify_curve(V, force, against="velocity")[0] == shape


def test_numbers_of_a_knee():
    _, n = classify_curve(X, K * X + 5e4 * np.sign(X) * hinge(np.abs(X) - 0.012))
    assert n["rate_middle"] == pytest.approx(K, rel=1e-6)
    assert n["ratio_positive"] == pytest.approx(6.0, rel=0.1)      # (K + 5e4) / K at the end
    assert 0.010 <= n["knee_positive"] <= 0.016        # 20 % of the rise, read on the grid


def test_every_effect_and_fault_has_a_place():
    assert all(e.place in PLACES for e in EFFECTS.values())
    assert all(f.place == "sensor" for f in FAULTS.values())


def test_refusals():
    with pytest.raises(ValueError, match="both sides"):
        classify_curve(np.linspace(0, 1, 20), np.linspace(0, 1, 20))
    with pytest.raises(ValueError, match="place"):
        ShapeReading("seat_belt", "linear", "")
    with pytest.raises(ValueError, match="shape"):
        ShapeReading("main_spring", "wobbly", "")


# the library's effects read by their fitted curves (tuner.effects.shapes.library) -----------------
SEAT = dict(m=65.0, K_s1=12e3, K_s3=2.12e6, K_b=50e3, C_s=100.0, C_1=600.0, C_2=200.0, F_0=10.0)
LINEAR = dict(m=65.0, K_s1=20e3, K_s3=0.0, K_b=0.0, C_s=800.0, C_1=1.0, C_2=1.0, F_0=0.0)
RANGE = {"travel_max_m": 0.025, "velocity_max_m_s": 0.3}


def _read(name, baseline=SEAT, **values):
    from tuner.effects import get_effect
    from tuner.effects.shapes import read
    effect = get_effect(name)
    return read(effect, {p.name: values.get(p.name, p.off) for p in effect.parameters}, baseline, RANGE)


@pytest.mark.parametrize("name, values, baseline, place, shape", [
    ("end_stop", dict(gap_m=0.012, k_stop_N_per_m=150e3, rebound_gap_ratio=1.0), SEAT, "main_spring", "knee"),
    ("end_stop", dict(gap_m=0.012, k_stop_N_per_m=150e3, rebound_gap_ratio=6.0), SEAT, "main_spring", "asymmetric"),
    ("end_stop", dict(gap_m=0.035, k_stop_N_per_m=150e3), SEAT, "main_spring", "linear"),     # beyond the travel
    ("cubic_stiffness", dict(k3_N_per_m3=2e7), LINEAR, "main_spring", "hardening"),
    ("digressive_damping", dict(v_knee_m_s=0.06, slope_ratio=0.25), SEAT, "damper", "softening"),
    ("asymmetric_damping", dict(asymmetry=0.4), LINEAR, "damper", "asymmetric"),
    ("stiction", dict(F_static_excess_N=25.0, v_stribeck_m_s=0.01), SEAT, "pivots", "stick_slip"),
    ("coulomb_friction", dict(F_coulomb_N=30.0), LINEAR, "pivots", "stick_slip"),
    ("hysteresis", dict(F_hyst_N=30.0, delta_hyst_m=1e-3), SEAT, "pivots", "hysteretic"),
    ("free_play", dict(half_gap_m=1e-3), SEAT, "damper_mount", "dead_zone"),
])
def test_library_effects_read_as_their_fitted_curves_show(name, values, baseline, place, shape):
    from tuner.effects import get_effect
    known = {p.name for p in get_effect(name).parameters}
    assert set(values) <= known, f"{name} has no parameter {set(values) - known}"
    reading = _read(name, baseline, **values)
    assert (reading.place, reading.shape) == (place, shape), reading.sentence


def test_the_baselines_own_form_is_no_finding():
    # 001's damper is C_1 in rebound and C_2 in compression, its spring cubic: with the effect off, the
    # place's curve is the baseline's and reads linear, relative to the baseline
    assert _read("asymmetric_damping", SEAT).shape == "linear"
    assert _read("cubic_stiffness", dict(SEAT, K_s3=9e6)).shape == "linear"


def test_a_stop_reads_where_it_sits():
    r = _read("end_stop", SEAT, gap_m=0.012, k_stop_N_per_m=150e3, rebound_gap_ratio=1.0)
    assert 0.010 <= r.numbers["knee_positive"] <= 0.014
    assert "12 mm" in r.sentence or "11 mm" in r.sentence or "13 mm" in r.sentence
    curve = r.curves[0].to_dict()
    assert curve["against"] == "deflection" and len(curve["x"]) == len(curve["force"]) == len(curve["baseline"])


def test_a_form_free_shape_holds_its_place_alone_in_a_set():
    from tuner.effects import get_effect
    from tuner.effects.faults import FAULTS
    from tuner.effects.sets import compatible
    spring, stop, cubic = get_effect("main_spring_shape"), get_effect("end_stop"), get_effect("cubic_stiffness")
    assert not compatible((spring,), stop) and not compatible((stop,), spring)
    assert compatible((stop,), cubic)                               # two library forms: as before
    assert compatible((spring,), get_effect("damper_shape"))        # another place
    assert compatible((spring,), FAULTS["gain_error"])
