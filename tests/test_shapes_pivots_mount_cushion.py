"""The form-free shapes of the pivots, the damper's mount and the cushion (tuner.effects.shapes): each
vanishes exactly at its off values, its element against closed form (a Maxwell-slip loop, a Maxwell
branch's dynamic stiffness, the library forms it contains as special cases), and, fitted to blind
records of a library effect whose class is known, it reads back that place and class with the number
that class is about."""

import math

import numpy as np
import pytest

from tuner.datasets import field
from tuner.effects import BASELINES, EFFECTS, NONE, get_baseline, get_effect
from tuner.effects.baselines import NAMES, seat_defaults
from tuner.effects.kernel import simulate_effect
from tuner.effects.shapes import PLACES, SHAPE_EFFECTS, cushion, damper_mount, pivots

OUTPUTS = ("seat_acc", "travel", "rel_vel")
SHAPE_NAMES = ("pivots_shape", "damper_mount_shape", "cushion_shape")
# the shapes with states of their own, whose off values must drive those states without a force (the
# frame's own tests: tests/test_shape_frame.py)
STATEFUL_SHAPES = SHAPE_NAMES + ("frame_shape",)


@pytest.fixture(scope="module")
def base_acc():
    """6 s of gravel-road cab-floor acceleration (as tests/test_effects.py's)."""
    return field.make_base_acc("gravel", 60.0, 6.0, 200.0, 3e-4, np.random.default_rng(11))


def _baseline_row(baseline):
    return seat_defaults() if baseline.name == "seat" else baseline.full(np.array([[p.initial for p in baseline.free]]))


def test_shapes_are_registered_but_not_default_candidates():
    assert tuple(SHAPE_EFFECTS)[: len(SHAPE_NAMES)] == SHAPE_NAMES  # other shapes of shapes/ follow them
    assert {SHAPE_EFFECTS[n].place for n in SHAPE_NAMES} == {"pivots", "damper_mount", "cushion"} <= set(PLACES)
    assert not set(SHAPE_EFFECTS) & set(EFFECTS)  # the lead wires them in after measuring cost
    for eff in SHAPE_EFFECTS.values():
        assert eff.read_shape is not None and eff.module.startswith("tuner.effects.shapes.")
        for p in eff.parameters:
            assert p.unit and p.description and p.lower <= p.default <= p.upper, (eff.name, p.name)


@pytest.mark.parametrize("name", STATEFUL_SHAPES)
def test_off_values_reproduce_the_baseline_bit_for_bit(name, base_acc):
    eff = SHAPE_EFFECTS[name]
    for baseline in BASELINES.values():
        full = _baseline_row(baseline)
        ref = simulate_effect(NONE, full, None, base_acc, 200.0, outputs=OUTPUTS)
        off = simulate_effect(eff, full, eff.off_values()[None, :], base_acc, 200.0, outputs=OUTPUTS)
        assert not off.unstable[0]
        for out in OUTPUTS:
            assert np.array_equal(off[out], ref[out]), (name, baseline.name, out)


@pytest.mark.parametrize("name", STATEFUL_SHAPES)
def test_default_values_change_the_response(name, base_acc):
    eff = SHAPE_EFFECTS[name]
    full = seat_defaults()
    ref = simulate_effect(NONE, full, None, base_acc, 200.0)
    on = simulate_effect(eff, full, eff.default_values()[None, :], base_acc, 200.0)
    assert not on.unstable[0]
    rel = np.sqrt(np.mean((on["seat_acc"] - ref["seat_acc"]) ** 2) / np.mean(ref["seat_acc"] ** 2))
    assert rel > 0.005


# ------------------------------------------------------------------------------------------- pivots
def test_one_maxwell_slip_element_follows_its_closed_form_loop():
    """From rest dz/dx = 1 - (z/d)^2: F = f tanh(x/d); after a reversal at saturation the spring unloads
    elastically (F = f (1 - s/d) over the first stroke d), then loads the other way, f tanh((s - d)/d)
    below zero; a large stroke saturates at f."""
    f, d, top = 30.0, 1e-3, 8e-3
    x, force = pivots.loop_force(np.array([0.0, top, -top]), np.array([f]), np.array([d]), 4000)
    up, down = slice(0, 4001), slice(4000, None)
    np.testing.assert_allclose(force[up], f * np.tanh(x[up] / d), rtol=0, atol=1e-9 * f)
    s = top - x[down]  # stroke since the reversal
    f_top = f * math.tanh(top / d)
    expected = np.where(s <= d * f_top / f, f_top - f * s / d, 0.0)
    elastic = s <= d * f_top / f
    np.testing.assert_allclose(force[down][elastic], expected[elastic], rtol=0, atol=1e-9 * f)
    past = s[~elastic] - d * f_top / f
    np.testing.assert_allclose(force[down][~elastic], -f * np.tanh(past / d), rtol=0, atol=1e-8 * f)
    assert force[-1] == pytest.approx(-f, rel=1e-5)


def test_elements_saturate_at_their_slip_forces_and_presliding_stiffness_is_their_sum():
    """A large stroke: the loop's force is every slip force, the rigid slider's included; a small one
    from rest: the elastic elements' stiffnesses f_i / d_i add."""
    values = {
        "f_slip_1_N": 8.0,
        "f_slip_2_N": 12.0,
        "f_slip_3_N": 5.0,
        "stroke_m": 0.4e-3,
        "F_static_excess_N": 0.0,
        "v_stick_m_s": 0.01,
    }
    forces, strokes = pivots.element_arrays(values)
    np.testing.assert_allclose(strokes, 0.4e-3 * np.array([1.0, 4.0]))
    big = 30 * strokes[-1]
    _, f_big = pivots.loop_force(np.array([0.0, big]), forces, strokes, 20000, 8.0)
    assert f_big[-1] == pytest.approx(25.0, rel=1e-9)
    small = 1e-3 * strokes[0]  # tanh(s) = s (1 - s^2/3): 1e-6 off at a thousandth
    x, f_small = pivots.loop_force(np.array([0.0, small]), forces, strokes, 100)
    assert f_small[-1] / x[-1] == pytest.approx(12.0 / 0.4e-3 + 5.0 / 1.6e-3, rel=1e-5)


def test_steady_sliding_friction_is_the_coulomb_levels_plus_the_static_excess():
    values = {
        "f_slip_1_N": 8.0,
        "f_slip_2_N": 12.0,
        "f_slip_3_N": 5.0,
        "stroke_m": 0.4e-3,
        "F_static_excess_N": 20.0,
        "v_stick_m_s": 0.01,
    }
    base = {"F_0": 10.0}
    # the excess's decay 1 / (1 + r + r^2/2 + r^3/6), r = (v / v_s)^2: 3/8 at v_s, 1e-7 of it at 30 v_s
    assert pivots.steady_friction(0.3, values, base) == pytest.approx(35.0, rel=1e-7)
    assert pivots.steady_friction(-0.01, values, base) == pytest.approx(-(35.0 + 20.0 * 3.0 / 8.0), rel=1e-12)
    assert pivots.steady_friction(0.0, values, base) == 0.0  # the smoothed sgn


def test_the_rigid_slider_takes_the_baselines_coulomb_away_but_never_more_than_it_has(base_acc):
    """f_1 < 0 lowers 001's Coulomb level below its fit bound, to none at f_1 = -F_0 (the seat with F_0
    = 0 and no slider, simulated apart), and no further (f_1 = -F_0 - 5 N is f_1 = -F_0); on seat_linear
    (F_0 = 0) a negative slider is no slider. The steady friction and the reading say the same level."""
    eff = SHAPE_EFFECTS["pivots_shape"]
    assert eff.parameters[0].lower == -pivots.RIGID_TAKES_N == -2.0
    seat = get_baseline("seat")
    row = {p.name: p.initial for p in seat.free} | {"F_0": 2.0}
    full = seat.full(np.array([[row[p.name] for p in seat.free]]))
    none = seat.full(np.array([[(row | {"F_0": 0.0})[p.name] for p in seat.free]]))
    plain = {"f_slip_1_N": 0.0, "f_slip_2_N": 0.0, "f_slip_3_N": 0.0, "F_static_excess_N": 0.0}
    ref = simulate_effect(NONE, none, None, base_acc, 200.0)["seat_acc"][0]
    rms = np.sqrt(np.mean(ref**2))
    for f_1 in (-2.0, -7.0):
        taken = simulate_effect(eff, full, eff.values(plain | {"f_slip_1_N": f_1})[None, :], base_acc, 200.0)
        np.testing.assert_allclose(taken["seat_acc"][0], ref, rtol=0, atol=1e-12 * rms)
    kept = simulate_effect(NONE, full, None, base_acc, 200.0)["seat_acc"][0]
    assert np.sqrt(np.mean((kept - ref) ** 2)) > 1e-3 * rms  # the 2 N it took away are seen
    linear = get_baseline("seat_linear")
    lin = linear.full(np.array([[p.initial for p in linear.free]]))
    lin_ref = simulate_effect(NONE, lin, None, base_acc, 200.0)["seat_acc"][0]
    lin_neg = simulate_effect(eff, lin, eff.values(plain | {"f_slip_1_N": -2.0})[None, :], base_acc, 200.0)
    np.testing.assert_array_equal(lin_neg["seat_acc"][0], lin_ref)
    values = dict(zip(eff.names, eff.values(plain | {"f_slip_1_N": -5.0, "f_slip_2_N": 12.0})))
    assert pivots.steady_friction(0.3, values, {"F_0": 2.0}) == pytest.approx(12.0, rel=1e-9)
    r = pivots.read_shape(values, {"F_0": 2.0}, {"travel_max_m": 0.02, "velocity_max_m_s": 0.4})
    assert r.numbers["coulomb_N"] == 0.0 and r.numbers["loop_saturation_N"] == pytest.approx(12.0)


@pytest.mark.parametrize("slope, growth, q90_share", [(0.0, 0.0, 1e-3), (-15.0, 40.0, 3e-3)])
def test_the_kernels_pivots_are_the_loop_of_their_own_element(base_acc, slope, growth, q90_share):
    """The force the kernel applies (seat acceleration against the baseline's, times m), less the
    rigid slider's, equals the elastic elements' force along the simulated travel, integrated again
    here in deflection by loop_force: the hook and the reading share ``slip_rate_of``; with a level
    s(x) = 1 + a x + b |x| (here computed apart, in numpy), every force at that level. The error is
    compared per unit of level; its tail is where a reversal or the rigid slider's smoothed sgn falls
    between two samples (200 Hz), which a level up to 2.7x here widens (q90 0.032 against 0.014)."""
    full = get_baseline("seat_linear").full(np.array([[20e3, 700.0]]))
    values = {
        "f_slip_1_N": 5.0,
        "f_slip_2_N": 10.0,
        "f_slip_3_N": 6.0,
        "stroke_m": 0.8e-3,
        "F_static_excess_N": 0.0,
        "v_stick_m_s": 0.01,
        "level_slope_per_m": slope,
        "level_growth_per_m": growth,
    }
    eff = SHAPE_EFFECTS["pivots_shape"]
    r = simulate_effect(eff, full, eff.values(values)[None, :], base_acc, 200.0, outputs=OUTPUTS)
    x, v, a = r["travel"][0], r["rel_vel"][0], r["seat_acc"][0]
    m, k, c = 65.0, 20e3, 700.0
    level = np.maximum(1.0 + slope * x + growth * np.abs(x), 0.0)
    rigid = level * 5.0 * np.clip(v / 1e-3, -1.0, 1.0)  # the rigid slider, 001's smoothed sgn, at its level
    applied = -(a * m + k * x + c * v) - rigid  # m a = -k x - c v - F
    forces, strokes = pivots.element_arrays(values)
    # the path through every sample: exact but where a reversal falls between two samples
    _, loop = pivots.loop_force(np.concatenate([[0.0], x]), forces, strokes, 20, 0.0, slope, growth)
    err = np.abs(loop[20::20] - applied) / level
    assert np.quantile(err, 0.9) < q90_share * forces.sum()
    assert np.median(err) < 1e-4 * forces.sum()
    assert err.max() < 0.03 * forces.sum()


def test_pivot_rate_estimate_is_the_elements_steepest_slope():
    """fastest_rate's slip term 2 V_MAX / d: the largest |d(dz/dt)/dz| of the element's law over
    speeds up to V_MAX_M_S and every deflection it reaches (|w| <= 1), by differences here."""
    from tuner.effects.baselines import coefficients

    coef = coefficients(get_baseline("seat_linear").full(np.array([[20e3, 700.0]])))
    d = 0.5e-3
    est = pivots.fastest_rate(coef, np.array([[0.0, 1e-3, 1e-3, d, 0.0, 0.01, 0.0, 0.0]]), 1e3)[0]
    v = np.linspace(-pivots.V_MAX_M_S, pivots.V_MAX_M_S, 41)
    z = np.linspace(-d, d, 201)
    slope = max(
        abs(pivots.slip_rate(vi, zi + 1e-9, d) - pivots.slip_rate(vi, zi - 1e-9, d)) / 2e-9 for vi in v for zi in z
    )
    assert est == pytest.approx(slope, rel=1e-3)


def test_a_rigid_slider_at_a_deflection_dependent_level_dissipates_its_integral():
    """A Coulomb slider f at the level s(x) = 1 + a x + b |x| around a cycle of +-A dissipates
    2 f int_{-A}^{A} s dx = 4 f A (1 + b A / 2) (the odd slope a integrates to zero), and its force
    at the turning points is f s(+-A): the loop the reading integrates is the level's, by closed form."""
    f, amp, a, b = 12.0, 20e-3, 25.0, 60.0
    x, force = pivots.loop_force(np.array([0.0, amp, -amp, amp]), np.array([0.0]), np.array([1e-3]), 20000, f, a, b)
    closed = slice(20000, None)
    area = abs(np.trapezoid(force[closed], x[closed]))
    # each reversal's step lies across the jump from +f s(A) to -f s(A): 2 steps of 2A / 20000 lost, 7e-5
    assert area == pytest.approx(4.0 * f * amp * (1.0 + b * amp / 2.0), rel=2e-4)
    assert force[20000] == pytest.approx(f * (1.0 + a * amp + b * amp), rel=1e-12)  # arriving at +A, moving up
    assert force[40000] == pytest.approx(-f * (1.0 - a * amp + b * amp), rel=1e-12)  # at -A, moving down
    assert pivots.level_of(-1.0, 40.0, 0.0) == 0.0  # the level never turns a friction into a drive


def test_the_pivots_reading_says_a_level_that_grows_with_the_travel():
    """The reading's loop friction of a rigid slider alone at level s(x) is the closed form's f (1 + b A / 2)
    over the travel A; the level at the ends is quoted and said, and a friction step stays stick_slip."""
    values = dict(pivots_values(), f_slip_1_N=10.0, f_slip_2_N=0.0, f_slip_3_N=0.0, level_growth_per_m=50.0)
    r = pivots.read_shape(values, {"F_0": 0.0}, {"travel_max_m": 0.02, "velocity_max_m_s": 0.3})
    assert r.numbers["level_at_positive_travel"] == pytest.approx(2.0, rel=1e-12)
    assert r.numbers["level_at_negative_travel"] == pytest.approx(2.0, rel=1e-12)
    assert r.shape == "stick_slip" and "x2 at" in r.sentence


def pivots_values():
    return {p.name: p.default for p in SHAPE_EFFECTS["pivots_shape"].parameters}


# -------------------------------------------------------------------------------------- damper mount
def test_a_maxwell_branch_sine_sweep_matches_its_dynamic_stiffness():
    """The branch's own rate law driven by x = A sin(w t) (RK4 in numpy, after 20 time constants):
    the force's first harmonic over A is k (j w tau) / (1 + j w tau)."""
    k, tau, amp = 40e3, 0.02, 1e-3
    for f_hz in (0.5, 3.0, 8.0, 25.0):
        w = 2 * math.pi * f_hz
        periods = max(4, math.ceil(20 * tau * f_hz)) + 2
        n = 2000 * periods
        h = periods / f_hz / n
        z, t = 0.0, 0.0
        zs = np.empty(n)
        rate = lambda t, z: damper_mount.maxwell_rate(amp * w * math.cos(w * t), z, 1.0 / tau)  # noqa: E731
        for i in range(n):
            k1 = rate(t, z)
            k2 = rate(t + h / 2, z + h / 2 * k1)
            k3 = rate(t + h / 2, z + h / 2 * k2)
            k4 = rate(t + h, z + h * k3)
            z += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            t += h
            zs[i] = z
        last = slice(n - 2000 * 2, n)  # the last two periods
        tt = (np.arange(n) + 1) * h
        phase = np.exp(-1j * w * tt[last])
        measured = 2 * np.mean(k * zs[last] * phase) / (amp * -1j)  # x = A sin = A Im e^{jwt}
        expected = damper_mount.maxwell_stiffness(f_hz, [k], [tau])
        assert abs(measured - expected) < 1e-4 * abs(expected), f_hz


def test_one_branch_through_the_whole_damper_is_bushing_compliance(base_acc):
    """On seat_linear, share 1 with one branch k = K_m, tau = C_s / K_m is bushing_compliance's spring
    mount (two modules, one law)."""
    full = get_baseline("seat_linear").full(np.array([[20e3, 700.0]]))
    k_m, c_s = 40e3, 700.0
    ref = simulate_effect(get_effect("bushing_compliance"), full, np.array([[k_m, 0.0, 0.0]]), base_acc, 200.0)
    eff = SHAPE_EFFECTS["damper_mount_shape"]
    values = eff.values(
        k_branch_1_N_per_m=0.0,
        k_branch_2_N_per_m=k_m,
        k_branch_3_N_per_m=0.0,
        f_corner_hz=k_m / (2 * math.pi * c_s),
        damper_share=1.0,
    )
    mine = simulate_effect(eff, full, values[None, :], base_acc, 200.0)
    scale = np.max(np.abs(ref["seat_acc"]))
    np.testing.assert_allclose(mine["seat_acc"], ref["seat_acc"], rtol=0, atol=1e-6 * scale)


def test_mount_reading_of_a_known_mount():
    """A C_s-through-K_m mount on seat_linear reads frequency_dependent with its corner K_m / (2 pi C_s)
    (the loss angle's 45 degrees); no branches read linear."""
    eff = SHAPE_EFFECTS["damper_mount_shape"]
    k_m, c_s = 40e3, 700.0
    corner = k_m / (2 * math.pi * c_s)
    values = dict(
        zip(
            eff.names,
            eff.values(
                k_branch_2_N_per_m=k_m,
                k_branch_1_N_per_m=0.0,
                k_branch_3_N_per_m=0.0,
                f_corner_hz=corner,
                damper_share=1.0,
            ),
        )
    )
    base = {"C_s": c_s, "K_b": 0.0}
    r = eff.read_shape(values, base, {"band_hz": (0.5, 30.0)})
    assert (r.place, r.shape) == ("damper_mount", "frequency_dependent")
    assert r.numbers["corner_frequency_hz"] == pytest.approx(corner, rel=1e-3)
    assert r.numbers["stiffness_high_N_per_m"] == pytest.approx(
        abs(damper_mount.maxwell_stiffness(30.0, [k_m], [c_s / k_m])), rel=1e-9
    )
    none = eff.read_shape(dict(values, k_branch_2_N_per_m=0.0, damper_share=0.0), base, {})
    assert none.shape == "linear"
    # on 001's seat the place holds the damper chain too: the mean of its rebound and compression
    # Maxwell stiffness K_b (j w C / K_b) / (1 + j w C / K_b) beside C_s, whether branches are fitted or not
    seat = dict(zip(NAMES, seat_defaults()[0]))
    chain = eff.read_shape(dict(values, k_branch_2_N_per_m=0.0, damper_share=0.0), seat, {}).numbers
    w = 2 * math.pi * 30.0
    expected = 1j * w * seat["C_s"] + sum(
        0.5 * seat["K_b"] * 1j * w * c / seat["K_b"] / (1 + 1j * w * c / seat["K_b"])
        for c in (seat["C_1"], seat["C_2"])
    )
    assert chain["stiffness_high_N_per_m"] == pytest.approx(abs(expected), rel=1e-9)


# --------------------------------------------------------------------------------------------- cushion
def test_cushion_spring_rates_at_rest_and_past_the_knots():
    """g(0) = 0; far past the knots the rate is w^2 (1 + 2 p_c (|u| - d) / d) in compression (the
    progressive hinge) and w^2 (1 + r_e) on extension; w^2 at rest but for the hinges' rounding; and
    it never turns back, at the softest extension and the most progressive compression."""
    w, knot = 2 * math.pi * 6.0, 3e-3
    assert cushion.spring(0.0, w, knot, 2.0, -0.5) == 0.0
    rate = lambda u, pc, re: (
        (
            cushion.spring(u + 1e-8, w, knot, pc, re)  # noqa: E731
            - cushion.spring(u - 1e-8, w, knot, pc, re)
        )
        / 2e-8
    )
    assert rate(-10 * knot, 2.0, -0.5) == pytest.approx((1 + 2 * 2.0 * 9) * w * w, rel=2e-3)
    assert rate(10 * knot, 2.0, -0.5) == pytest.approx(0.5 * w * w, rel=2e-3)
    assert rate(0.0, 2.0, -0.5) == pytest.approx(w * w, rel=0.01)
    u = np.linspace(-0.05, 0.05, 2001)
    for pc in (0.0, 4.0):
        g = np.array([cushion.spring(x, w, knot, pc, -0.8) for x in u])
        assert np.all(np.diff(g) > 0)


def test_a_linear_cushion_is_payload_compliance_until_the_payload_lifts_off(base_acc):
    """Below 1 g of the cushion's pull the linear cushion is payload_compliance's sandbags exactly; on
    the gravel record at full strength the payload lifts off (the cushion cannot pull), which the
    sandbags' spring does not."""
    full = seat_defaults()
    eff = SHAPE_EFFECTS["cushion_shape"]

    def both(acc):
        ref = simulate_effect(get_effect("payload_compliance"), full, np.array([[0.6, 6.0, 0.25, 0.0]]), acc, 200.0)
        mine = simulate_effect(
            eff, full, eff.values(cushion_share=0.6, f_cushion_hz=6.0, zeta_cushion=0.25)[None, :], acc, 200.0
        )
        return mine["seat_acc"], ref["seat_acc"], np.max(np.abs(ref["seat_acc"]))

    mine, ref, scale = both(0.3 * base_acc)
    np.testing.assert_allclose(mine, ref, rtol=0, atol=1e-9 * scale)
    mine, ref, scale = both(base_acc)
    assert np.max(np.abs(mine - ref)) > 1e-3 * scale


def test_cushion_reading_of_known_springs():
    eff = SHAPE_EFFECTS["cushion_shape"]
    base = {"m": 65.0}
    linear = dict(zip(eff.names, eff.values(cushion_share=0.5, f_cushion_hz=6.0)))
    r = eff.read_shape(linear, base, {"seat_acc_max_m_s2": 10.0})
    assert (r.place, r.shape) == ("cushion", "frequency_dependent")
    assert r.numbers["f_rest_hz"] == pytest.approx(6.0, rel=1e-6)
    assert r.numbers["compression_max_m"] == pytest.approx(10.0 / (2 * math.pi * 6.0) ** 2, rel=1e-6)
    assert r.numbers["payload_mass_kg"] == pytest.approx(32.5)
    # past a 1 mm knot, u + (|u| - d)^2 / d carries A / w^2 at |u| = d (1 + t), t = (sqrt(4a - 3) - 1) / 2,
    # a = A / (w^2 d): the rate there 1 + 2 t = sqrt(4a - 3) times the rate at rest
    hard = dict(linear, cushion_knot_m=1e-3, progression_compression=1.0)
    r = eff.read_shape(hard, base, {"seat_acc_max_m_s2": 10.0})
    a = 10.0 / ((2 * math.pi * 6.0) ** 2 * 1e-3)
    assert r.shape == "hardening" and r.numbers["rate_ratio_compression"] == pytest.approx(
        math.sqrt(4 * a - 3), rel=0.02
    )
    lift = dict(linear, cushion_knot_m=1e-3, rate_change_extension=-0.6)
    r = eff.read_shape(lift, base, {"seat_acc_max_m_s2": 10.0})
    assert r.shape == "frequency_dependent" and r.numbers["rate_ratio_extension"] == pytest.approx(0.4, rel=0.02)


# -------------------------------------------------------------------------------------------- recovery
def _recover(effect, shape_name, *, baseline="seat", effect_values=None, seed=43, n_scan=16):
    """Blind records (2 x 20 s at 200 Hz, the blind cases' train conditions) of ``effect``; the shape
    fitted as the diagnosis fits a candidate (``candidates.fit_candidate``: the baseline's own fit,
    a scan of the shape's parameters, half with its ``shape`` parameters at their defaults, then
    polishes of everything from the best two), and read over the records' ranges."""
    from tuner.datasets.blind import make_case
    from tuner.effects.problem import EffectProblem, fit
    from tuner.effects.shapes.context import reading_context

    case = make_case(effect, 0.5, seed=seed, baseline=baseline, holdout=(), effect_values=effect_values)
    base = get_baseline(baseline)
    alone = EffectProblem(base, NONE, case.train)
    base_fit = fit(alone, seed=seed, starts=[alone.x0], max_iterations=40, tol=1e-5)
    shape = SHAPE_EFFECTS[shape_name]
    problem = EffectProblem(base, shape, case.train)
    nb = len(base_fit.x)
    rng = np.random.default_rng(seed)
    lo, hi = problem.lower[nb:], problem.upper[nb:]
    scan = np.vstack([problem.x0[nb:], lo + rng.random((n_scan, shape.n_params)) * (hi - lo)])
    mask = shape.shape_mask()
    scan[1 + n_scan // 2 :, mask] = problem.x0[nb:][mask]
    X = np.hstack([np.repeat(base_fit.x[None, :], len(scan), axis=0), scan])
    F = problem.evaluate(X).F
    starts = [X[i] for i in np.argsort(F, kind="stable")[:2] if np.isfinite(F[i])]
    best = fit(problem, seed=seed, starts=starts, max_iterations=40, tol=1e-5)
    reading = shape.read_shape(best.effect, best.baseline, reading_context(case.train))
    return case, base_fit, best, reading


def _dahl_loop_friction(f_max, delta, travel):
    """The Dahl law's (``hysteresis``) loop over +-travel as the Coulomb force that dissipates as much:
    its area / (4 travel), the law dz/dx = (1 - z sgn dx) / delta integrated here in closed form
    (z = 1 - 2 exp(-s / delta) after a reversal from saturation, s the stroke since)."""
    s = 2 * travel
    decay = 1 - math.exp(-s / delta)
    # the rising leg's integral of F dx minus the falling leg's (its mirror): 2 F (s - 2 delta decay)
    return 2 * f_max * (s - 2 * delta * decay) / (4 * travel)


def test_stiction_reads_as_pivots_sticking_with_its_breakaway():
    case, base_fit, best, r = _recover("stiction", "pivots_shape")
    assert best.f < 0.1 * base_fit.f
    assert (r.place, r.shape) == ("pivots", "stick_slip")
    truth = case.truth_baseline["F_0"] + case.truth_effect["F_static_excess_N"]
    assert r.numbers["breakaway_N"] == pytest.approx(truth, rel=0.1)
    assert r.numbers["sliding_N"] == pytest.approx(case.truth_baseline["F_0"], rel=0.15)
    assert r.numbers["stick_speed_m_s"] == pytest.approx(case.truth_effect["v_stribeck_m_s"], rel=0.3)


def test_coulomb_friction_reads_as_a_friction_step():
    case, base_fit, best, r = _recover("coulomb_friction", "pivots_shape", baseline="seat_linear")
    assert best.f < 0.1 * base_fit.f
    assert (r.place, r.shape) == ("pivots", "stick_slip")
    assert r.numbers["sliding_N"] == pytest.approx(case.truth_effect["F_coulomb_N"], rel=0.1)


def test_hysteresis_reads_as_a_hysteretic_loop_with_its_presliding():
    """Dahl's loop swings half way within delta ln 2 of a reversal; its friction over the travel is
    the closed form above (the baseline's Coulomb F_0 added: the place's total)."""
    case, base_fit, best, r = _recover("hysteresis", "pivots_shape")
    assert best.f < 0.1 * base_fit.f
    assert (r.place, r.shape) == ("pivots", "hysteretic")
    f_h, delta = case.truth_effect["F_hyst_N"], case.truth_effect["delta_hyst_m"]
    travel = max(float(np.max(np.abs(rec.travel))) for rec in case.train)
    assert r.numbers["presliding_stroke_m"] == pytest.approx(delta * math.log(2), rel=0.35)
    expected = case.truth_baseline["F_0"] + _dahl_loop_friction(f_h, delta, travel)
    assert r.numbers["sliding_N"] == pytest.approx(expected, rel=0.15)


def test_bushing_compliance_reads_as_a_frequency_dependent_mount_with_its_corner():
    """seat_linear + bushing_compliance: C_s through a spring mount K_m, corner K_m / (2 pi C_s)."""
    case, base_fit, best, r = _recover("bushing_compliance", "damper_mount_shape", baseline="seat_linear")
    assert best.f < 0.1 * base_fit.f
    assert (r.place, r.shape) == ("damper_mount", "frequency_dependent")
    corner = case.truth_effect["K_mount_N_per_m"] / (2 * math.pi * case.truth_baseline["C_s"])
    assert r.numbers["corner_frequency_hz"] == pytest.approx(corner, rel=0.1)
    high = abs(
        damper_mount.maxwell_stiffness(
            30.0,
            [case.truth_effect["K_mount_N_per_m"]],
            [case.truth_baseline["C_s"] / case.truth_effect["K_mount_N_per_m"]],
        )
    )
    assert r.numbers["stiffness_high_N_per_m"] == pytest.approx(high, rel=0.1)


def test_a_hardening_payload_reads_as_a_hardening_cushion():
    """payload_compliance with a foam's hardening (h = 50 /m): the same reading rule on the truth's own
    law w^2 u / (1 + h u) (the deflection where it carries the records' largest acceleration, its
    rate there over the rate at rest, in closed form) gives the rate ratio the fit must read."""
    values = {"payload_fraction": 0.6, "f_payload_hz": 6.0, "zeta_payload": 0.25, "hardening_per_m": 50.0}
    case, base_fit, best, r = _recover("payload_compliance", "cushion_shape", effect_values=values)
    assert best.f < 0.1 * base_fit.f
    assert (r.place, r.shape) == ("cushion", "hardening")
    w2, h = (2 * math.pi * 6.0) ** 2, 50.0
    acc = max(float(np.max(np.abs(rec.seat_acc))) for rec in case.train)
    u = acc / (w2 + h * acc)  # w^2 u / (1 - h u) = acc, in compression
    assert r.numbers["rate_ratio_compression"] == pytest.approx(1.0 / (1.0 - h * u) ** 2, rel=0.25)
    assert r.numbers["payload_share"] == pytest.approx(0.6, abs=0.05)
    assert r.numbers["f_rest_hz"] == pytest.approx(6.0, rel=0.05)


def test_a_linear_payload_reads_as_a_cushion_mode_not_a_hardening():
    """The negative control of the hardening case: sandbags (h = 0) read as a linear cushion mode."""
    values = {"payload_fraction": 0.6, "f_payload_hz": 6.0, "zeta_payload": 0.25, "hardening_per_m": 0.0}
    case, base_fit, best, r = _recover("payload_compliance", "cushion_shape", effect_values=values)
    assert best.f < 0.1 * base_fit.f
    assert (r.place, r.shape) == ("cushion", "frequency_dependent")
    assert abs(r.numbers["rate_ratio_compression"] - 1.0) < 0.2
    assert r.numbers["f_rest_hz"] == pytest.approx(6.0, rel=0.05)


@pytest.mark.parametrize("shape_name, place", [("pivots_shape", "pivots"), ("damper_mount_shape", "damper_mount")])
def test_a_seat_with_nothing_missing_reads_as_nothing(shape_name, place):
    """The null control: fitted to a linear seat with no effect, the shapes read linear (nothing to
    see) at their place, not a friction or a mount the records do not hold."""
    _, _, _, r = _recover("none", shape_name, baseline="seat_linear")
    assert (r.place, r.shape) == (place, "linear")


def test_readers_take_the_diagnosis_context_of_main():
    """The diagnosis passes travel_max_m, velocity_max_m_s and fs_hz only: the cushion then reads at a
    sine's acceleration v^2 / x of those ranges, the pivots over them; an empty context reads at the
    defaults."""
    eff = SHAPE_EFFECTS["cushion_shape"]
    linear = dict(zip(eff.names, eff.values(cushion_share=0.5, f_cushion_hz=6.0)))
    r = eff.read_shape(linear, {"m": 65.0}, {"travel_max_m": 0.02, "velocity_max_m_s": 0.4, "fs_hz": 200.0})
    assert r.numbers["compression_max_m"] == pytest.approx(0.4**2 / 0.02 / (2 * math.pi * 6.0) ** 2, rel=1e-6)
    piv = SHAPE_EFFECTS["pivots_shape"]
    values = dict(zip(piv.names, piv.default_values()))
    assert piv.read_shape(values, {"F_0": 10.0}, {}).place == "pivots"
    mount = SHAPE_EFFECTS["damper_mount_shape"]
    assert mount.read_shape(dict(zip(mount.names, mount.default_values())), {"C_s": 700.0}, {}).place == "damper_mount"


def test_a_relaxing_cushion_matches_a_standard_linear_solid_integrated_apart():
    """The cushion's relaxing branch against a second implementation written from the physics: on the
    linear seat (spring K_s1, damper C_s on the travel x), a pan of m (1 - phi) and a payload of m phi
    joined by the cushion's spring w^2 u, its dashpot 2 zeta w u' and a Maxwell branch (a spring r_m w^2
    in series with a dashpot of relaxation time tau, its spring's deflection z), per unit payload mass:

        payload:  (q + x'' + u'') = -rel,      pan:  (1 - phi) m (q + x'') = -(K_s1 x + C_s x') + phi m rel
        rel = w^2 u + 2 zeta w u' + r_m w^2 z,  z' = u' - z / tau

    integrated by scipy's DOP853 on the base's linear interpolation; the kernel's seat acceleration
    (the pan's) agrees within 1e-5 of its RMS. A branch that were dropped (r_m = 1.5 here) moves it by
    about 10 % (checked below against the branch-free cushion)."""
    from scipy.integrate import solve_ivp

    from tuner.effects import get_baseline

    rng = np.random.default_rng(5)
    fs, n = 200.0, 800
    base_acc = np.convolve(rng.normal(0.0, 2.0, n), np.ones(8) / 8, mode="same")
    m, k, c = 65.0, 20e3, 500.0
    phi, f_c, zeta, r_m, tau = 0.5, 6.0, 0.2, 1.5, 0.01
    w = 2 * math.pi * f_c
    base = get_baseline("seat_linear")
    row = base.full([k, c])
    eff = SHAPE_EFFECTS["cushion_shape"]

    def kernel(relax):
        values = eff.values(
            cushion_share=phi, f_cushion_hz=f_c, zeta_cushion=zeta, relaxing_share=relax, relaxation_time_s=tau
        )
        return simulate_effect(eff, row, values[None, :], base_acc, fs, outputs=("seat_acc",))["seat_acc"][0]

    t = np.arange(n) / fs

    def rhs(time, s):
        x, v, u, ud, z = s
        q = np.interp(time, t, base_acc)
        rel = w * w * u + 2 * zeta * w * ud + r_m * w * w * z
        pan = (-(k * x + c * v) + phi * m * rel) / ((1 - phi) * m)
        return [v, pan - q, ud, -rel - pan, ud - z / tau]

    sol = solve_ivp(rhs, (0.0, t[-1]), np.zeros(5), method="DOP853", t_eval=t, rtol=1e-10, atol=1e-12, max_step=1 / fs)
    x, v, u, ud, z = sol.y
    rel = w * w * u + 2 * zeta * w * ud + r_m * w * w * z
    truth = (-(k * x + c * v) + phi * m * rel) / ((1 - phi) * m)
    rms = np.sqrt(np.mean(truth**2))
    assert np.sqrt(np.mean((kernel(r_m) - truth) ** 2)) < 1e-5 * rms  # measured 1.2e-7
    assert np.sqrt(np.mean((kernel(0.0) - truth) ** 2)) > 0.05 * rms  # the branch is seen


def test_a_relaxing_cushion_says_so_and_stays_a_frequency_dependent_cushion():
    eff = SHAPE_EFFECTS["cushion_shape"]
    values = dict(
        zip(eff.names, eff.values(cushion_share=0.5, f_cushion_hz=6.0, relaxing_share=1.0, relaxation_time_s=0.02))
    )
    r = eff.read_shape(values, {"m": 65.0}, {"seat_acc_max_m_s2": 10.0})
    assert (r.place, r.shape) == ("cushion", "frequency_dependent")
    assert r.numbers["f_relaxation_hz"] == pytest.approx(1 / (2 * math.pi * 0.02))
    assert "relaxes: its rate rises x2 above 8 Hz" in r.sentence
    plain = dict(values, relaxing_share=0.0)
    assert "relaxes" not in eff.read_shape(plain, {"m": 65.0}, {"seat_acc_max_m_s2": 10.0}).sentence


def test_a_slipping_cushion_runs_the_maxwell_slip_law_integrated_apart():
    """seat_linear + a cushion whose foam slips (one Maxwell-slip element beside its spring) and that
    lets go of its payload above 1 g of pull: the kernel against the same equations written here and
    integrated by scipy's DOP853; without the element the response differs (the loop is seen)."""
    from scipy.integrate import solve_ivp

    from tuner.effects import get_baseline

    rng = np.random.default_rng(6)
    fs, n = 200.0, 800
    base_acc = np.convolve(rng.normal(0.0, 30.0, n), np.ones(8) / 8, mode="same")
    m, k, c, g = 65.0, 20e3, 500.0, 9.80665
    phi, f_c, zeta, r_h, d_h = 0.5, 6.0, 0.1, 1.0, 0.5e-3
    w = 2 * math.pi * f_c
    row = get_baseline("seat_linear").full([k, c])
    eff = SHAPE_EFFECTS["cushion_shape"]

    def kernel(share):
        values = eff.values(
            cushion_share=phi, f_cushion_hz=f_c, zeta_cushion=zeta, slipping_share=share, slip_stroke_m=d_h
        )
        return simulate_effect(eff, row, values[None, :], base_acc, fs, outputs=("seat_acc",))["seat_acc"][0]

    t = np.arange(n) / fs

    def rhs(time, s):
        x, v, u, ud, z = s
        q = np.interp(time, t, base_acc)
        rel = min(w * w * u + 2 * zeta * w * ud + r_h * w * w * z, g)  # its pull at most the weight
        pan = (-(k * x + c * v) + phi * m * rel) / ((1 - phi) * m)
        held = z / d_h  # the element's force over its slip force; it slips only while loading outward
        return [v, pan - q, ud, -rel - pan, ud - max(ud * held, 0.0) * held]

    sol = solve_ivp(rhs, (0.0, t[-1]), np.zeros(5), method="DOP853", t_eval=t, rtol=1e-10, atol=1e-12, max_step=1 / fs)
    x, v, u, ud, z = sol.y
    pull = w * w * u + 2 * zeta * w * ud + r_h * w * w * z
    truth = (-(k * x + c * v) + phi * m * np.minimum(pull, g)) / ((1 - phi) * m)
    rms = np.sqrt(np.mean(truth**2))
    assert np.any(pull > g)  # the payload lifts off in this record
    assert np.max(np.abs(z)) > 0.7 * d_h  # the element reaches its slip in this record
    assert np.sqrt(np.mean((kernel(r_h) - truth) ** 2)) < 2e-4 * rms  # measured 3.0e-5 (the lift-off's kink)
    assert np.sqrt(np.mean((kernel(0.0) - truth) ** 2)) > 0.05 * rms


def test_a_slipping_cushion_reads_hysteretic_with_its_slip_force():
    """The reading's slip force is m_p w^2 r_h d_h (closed form); a loop of a tenth of the load or
    more within the deflection read is 'hysteretic'; the same element with a stroke beyond that
    deflection never slips there and is a stiffer spring (the rate at rest holds it: f sqrt(1 + r_h))."""
    eff = SHAPE_EFFECTS["cushion_shape"]
    base, ctx = {"m": 65.0}, {"seat_acc_max_m_s2": 10.0}
    values = dict(
        zip(eff.names, eff.values(cushion_share=0.5, f_cushion_hz=6.0, slipping_share=1.0, slip_stroke_m=1e-3))
    )
    r = eff.read_shape(values, base, ctx)
    w2 = (2 * math.pi * 6.0) ** 2
    assert (r.place, r.shape) == ("cushion", "hysteretic")
    assert r.numbers["slip_force_N"] == pytest.approx(32.5 * w2 * 1.0 * 1e-3)
    assert r.numbers["loop_share"] == pytest.approx(w2 * 1e-3 / 10.0)
    assert "slips at" in r.sentence and len(r.curves) == 2
    never = dict(values, slip_stroke_m=10e-3)
    r = eff.read_shape(never, base, ctx)
    assert r.shape == "frequency_dependent" and r.numbers["loop_share"] == 0.0
    assert r.numbers["f_rest_hz"] == pytest.approx(6.0 * math.sqrt(2.0), rel=1e-4)
