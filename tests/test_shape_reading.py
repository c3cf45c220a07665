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
