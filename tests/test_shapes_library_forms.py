"""The library effects a form-free shape holds (each shape module's ``LIBRARY_FORMS``): mapped onto the
shape they run the library effect's own response, exactly where the docstring says exactly, nearly
where it says nearest; and the diagnosis restarts a shape from such an effect's fit only where the
shape ended above it (``candidates.restarts_from_library``)."""

from types import SimpleNamespace

import numpy as np
import pytest

from tuner.analysis.diagnosis.candidates import library_forms, restarts_from_library
from tuner.datasets import field
from tuner.effects import get_baseline, get_effect
from tuner.effects.baselines import seat_defaults
from tuner.effects.kernel import simulate_effect
from tuner.effects.shapes import SHAPE_EFFECTS


@pytest.fixture(scope="module")
def base_acc():
    return field.make_base_acc("gravel", 60.0, 6.0, 200.0, 3e-4, np.random.default_rng(11))


def _row(baseline):
    base = get_baseline(baseline)
    row = seat_defaults() if baseline == "seat" else base.full(np.array([[p.initial for p in base.free]]))
    return np.atleast_2d(row)[0]


def _pair(shape_name, library_name, baseline, library_values, acc):
    """(shape's seat acceleration with the mapped values, the library effect's) on ``acc``."""
    shape, lib = SHAPE_EFFECTS[shape_name], get_effect(library_name)
    row = _row(baseline)
    base_si = get_baseline(baseline).as_dict(row)
    lib_row = lib.values(library_values)
    mapped = library_forms(shape)[library_name](dict(zip(lib.names, lib_row)), base_si)
    mine = simulate_effect(shape, row, shape.values(mapped)[None, :], acc, 200.0, outputs=("seat_acc",))
    ref = simulate_effect(lib, row, lib_row[None, :], acc, 200.0, outputs=("seat_acc",))
    return mine["seat_acc"][0], ref["seat_acc"][0]


@pytest.mark.parametrize(
    "shape_name, library_name, baseline, values, scale",
    [
        ("frame_shape", "frame_mode", "seat", {"f_frame_hz": 22.0, "zeta_frame": 0.06, "m_frame_kg": 12.0}, 1.0),
        ("frame_shape", "frame_mode", "seat_linear", {"f_frame_hz": 15.0, "zeta_frame": 0.1, "m_frame_kg": 30.0}, 1.0),
        (
            "damper_mount_shape",
            "bushing_compliance",
            "seat_linear",
            {"K_mount_N_per_m": 40e3, "c_mount_N_s_per_m": 0.0, "mount_hardening": 0.0},
            1.0,
        ),
        # below 1 g of pull (the shape's cushion lets go of its payload there, sandbags do not)
        (
            "cushion_shape",
            "payload_compliance",
            "seat",
            {"payload_fraction": 0.6, "f_payload_hz": 6.0, "zeta_payload": 0.25, "hardening_per_m": 0.0},
            0.3,
        ),
    ],
)
def test_an_exact_library_form_runs_as_its_shape(base_acc, shape_name, library_name, baseline, values, scale):
    mine, ref = _pair(shape_name, library_name, baseline, values, scale * base_acc)
    np.testing.assert_allclose(mine, ref, rtol=0, atol=1e-9 * np.max(np.abs(ref)))


@pytest.mark.parametrize(
    "library_name, baseline, values, bound",
    [
        ("coulomb_friction", "seat_linear", {"F_coulomb_N": 20.0, "F_static_excess_N": 0.0}, 1e-9),  # measured 0
        ("coulomb_friction", "seat_linear", {"F_coulomb_N": 20.0, "F_static_excess_N": 10.0}, 0.01),  # 0.0022
        ("stiction", "seat", {"F_static_excess_N": 10.0, "v_stribeck_m_s": 0.01}, 0.08),  # 0.045
        ("hysteresis", "seat", {"F_hyst_N": 20.0, "delta_hyst_m": 1e-3}, 0.15),  # 0.085
    ],
)
def test_a_nearest_library_form_starts_near_its_shape(base_acc, library_name, baseline, values, bound):
    """The pivots shape holds the Coulomb level exactly, a Stribeck or stiction excess as its third-order
    decay (a Gaussian there) and Dahl's loop as one tanh element: RMS difference over the library
    effect's own part of the response (with it minus without it) within ``bound``."""
    mine, ref = _pair("pivots_shape", library_name, baseline, values, base_acc)
    lib = get_effect(library_name)
    row = _row(baseline)
    without = simulate_effect(lib, row, lib.off_values()[None, :], base_acc, 200.0, outputs=("seat_acc",))
    own = np.sqrt(np.mean((ref - without["seat_acc"][0]) ** 2))
    assert np.sqrt(np.mean((mine - ref) ** 2)) <= bound * own


def _raw(effect, f):
    return {"effect": effect, "fit": SimpleNamespace(f=f)}


def test_a_shape_restarts_only_from_a_held_library_effect_that_fitted_better():
    frame, mount = SHAPE_EFFECTS["frame_shape"], SHAPE_EFFECTS["damper_mount_shape"]
    raws = [
        _raw(get_effect("frame_mode"), 0.010),
        _raw(frame, 0.020),  # above frame_mode: restarts from it
        _raw(get_effect("bushing_compliance"), 0.050),
        _raw(mount, 0.030),  # below bushing_compliance: kept
        _raw(get_effect("end_stop"), 0.001),  # better than both, but neither holds it
    ]
    restarts = restarts_from_library(raws)
    assert [(i, held["effect"].name) for i, held in restarts] == [(1, "frame_mode")]
    assert library_forms(get_effect("frame_mode")) == {}
