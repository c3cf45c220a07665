"""The form-free frame (tuner.effects.shapes.frame; that it vanishes exactly at its off values on every
baseline is tests/test_shapes_pivots_mount_cushion.py's, with the other shapes that have states): its
linear form is the library's frame mode, a frame with a rate change and a slipping joint matches the seat on a
frame integrated apart by scipy, and its reading names the class its fitted force shows."""

import math

import numpy as np
import pytest

from tuner.datasets import field
from tuner.effects import get_baseline, get_effect
from tuner.effects.baselines import seat_defaults
from tuner.effects.kernel import simulate_effect
from tuner.effects.shapes import SHAPE_EFFECTS

OUTPUTS = ("seat_acc", "travel")
FRAME = SHAPE_EFFECTS["frame_shape"]


@pytest.fixture(scope="module")
def base_acc():
    return field.make_base_acc("gravel", 60.0, 4.0, 200.0, 3e-4, np.random.default_rng(11))


def test_the_linear_frame_is_the_library_frame_mode(base_acc):
    """r_c = 0 and no joint: the frame mode of tuner.effects.frame_mode with the same f, zeta, m_f."""
    full = seat_defaults()
    ref = simulate_effect(get_effect("frame_mode"), full, np.array([[22.0, 0.06, 12.0]]), base_acc, 200.0)
    mine = simulate_effect(
        FRAME, full, FRAME.values(f_frame_hz=22.0, zeta_frame=0.06, m_frame_kg=12.0)[None, :], base_acc, 200.0
    )
    for out in OUTPUTS:
        scale = np.max(np.abs(ref[out]))
        np.testing.assert_allclose(mine[out], ref[out], rtol=0, atol=1e-12 * scale)


def _rounded_ramp(d, width):
    # max(d, 0) with its corner rounded by a parabola over |d| < width / 2, written here apart
    c = min(max(d + 0.5 * width, 0.0), width)
    return c * c / (2.0 * width) + max(d - 0.5 * width, 0.0)


def test_a_frame_that_stiffens_and_slips_matches_the_seat_on_a_frame_integrated_apart():
    """The linear seat (K_s1 x + C_s x' between pan and frame top) on a frame of mass m_f, integrated by
    scipy's DOP853 from the physics:

        pan:   m (q + r'' + x'') = -(K_s1 x + C_s x')
        frame: m_f (q + r'') = (K_s1 x + C_s x') - m_f [w^2 (r + r_c (H(r - d) - H(-r - d))) + 2 zeta w r'] - f_j z / d_j
        joint: z' = r' - max(r' z / d_j, 0) z / d_j

    (H the rounded hinge, restated above). The kernel's seat acceleration and travel (pan to base,
    x + r) agree within 1e-4 of their RMS (measured 2e-5 and 6e-6); without the joint and the rate change they are far apart."""
    from scipy.integrate import solve_ivp

    rng = np.random.default_rng(3)
    fs, n = 200.0, 600
    q_s = np.convolve(rng.normal(0.0, 6.0, n), np.ones(4) / 4, mode="same")
    m, k, c = 65.0, 20e3, 500.0
    f, zeta, m_f, knot, r_c, f_j, d_j = 18.0, 0.04, 12.0, 0.3e-3, 1.5, 60.0, 0.2e-3
    w = 2 * math.pi * f
    width = 0.3 * knot
    row = get_baseline("seat_linear").full([k, c])
    t = np.arange(n) / fs

    def kernel(**over):
        values = dict(
            f_frame_hz=f,
            zeta_frame=zeta,
            m_frame_kg=m_f,
            frame_knot_m=knot,
            frame_rate_change=r_c,
            joint_slip_N=f_j,
            joint_stroke_m=d_j,
        )
        values.update(over)
        return simulate_effect(FRAME, row, FRAME.values(**values)[None, :], q_s, fs, outputs=OUTPUTS)

    def hinge(u):
        return _rounded_ramp(u - knot, width) - _rounded_ramp(-knot, width)

    def rhs(time, s):
        x, v, r, rd, z = s
        q = np.interp(time, t, q_s)
        force = k * x + c * v
        spring = w * w * (r + r_c * (hinge(r) - hinge(-r)))
        rdd = force / m_f - spring - 2 * zeta * w * rd - f_j * (z / d_j) / m_f - q
        pan = -force / m  # the pan's absolute acceleration
        return [v, pan - q - rdd, rd, rdd, rd - max(rd * z / d_j, 0.0) * z / d_j]

    sol = solve_ivp(
        rhs, (0.0, t[-1]), np.zeros(5), method="DOP853", t_eval=t, rtol=1e-10, atol=1e-13, max_step=0.5 / fs
    )
    x, v, r, _, _ = sol.y
    truth = {"seat_acc": -(k * x + c * v) / m, "travel": x + r}
    sim = kernel()
    plain = kernel(frame_rate_change=0.0, joint_slip_N=0.0)
    for out in OUTPUTS:
        rms = np.sqrt(np.mean(truth[out] ** 2))
        assert np.sqrt(np.mean((sim[out][0] - truth[out]) ** 2)) < 1e-4 * rms, out
        assert np.sqrt(np.mean((plain[out][0] - truth[out]) ** 2)) > 0.02 * rms, out


def _read(acc=8.0, **over):
    values = dict(zip(FRAME.names, FRAME.default_values())) | over
    return FRAME.read_shape(values, {"m": 65.0}, {"seat_acc_max_m_s2": acc})


def test_a_linear_frame_reads_as_a_frame_mode_at_the_deflection_its_load_gives():
    r = _read()
    assert (r.place, r.shape) == ("frame", "frequency_dependent")
    load = 65.0 * 8.0
    assert r.numbers["load_N"] == pytest.approx(load)
    assert r.numbers["deflection_max_m"] == pytest.approx(load / (10.0 * (2 * math.pi * 25.0) ** 2), rel=1e-6)
    assert r.numbers["rate_ratio"] == pytest.approx(1.0, abs=1e-6)


def test_a_slipping_joint_reads_hysteretic_and_one_that_never_slips_does_not():
    r = _read(joint_slip_N=80.0, joint_stroke_m=0.2e-3)  # 15 % of the 520 N load, slipping within 2.1 mm
    assert r.shape == "hysteretic" and r.numbers["joint_share"] == pytest.approx(80.0 / 520.0)
    assert "slips at 80 N over 0.2 mm" in r.sentence
    stiff = _read(joint_slip_N=80.0, joint_stroke_m=2e-3, f_frame_hz=60.0)  # deflects 0.37 mm: never slips
    assert stiff.shape == "frequency_dependent"
    small = _read(joint_slip_N=20.0, joint_stroke_m=0.2e-3)  # 4 % of the load
    assert small.shape == "frequency_dependent"


def test_a_rate_change_past_the_knot_reads_hardening_or_softening():
    soft = _read(frame_rate_change=-0.7, frame_knot_m=0.3e-3)
    assert soft.shape == "softening" and soft.numbers["rate_ratio"] == pytest.approx(0.3, rel=0.02)
    hard = _read(frame_rate_change=3.0, frame_knot_m=0.3e-3)
    assert hard.shape == "hardening" and hard.numbers["rate_ratio"] == pytest.approx(4.0, rel=0.02)
    # past the knot the spring carries the load at d + (r - d) (1 + r_c) = linear deflection
    linear = 520.0 / (10.0 * (2 * math.pi * 25.0) ** 2)
    assert hard.numbers["deflection_max_m"] == pytest.approx(0.3e-3 + (linear - 0.3e-3) / 4.0, rel=0.02)


def test_a_rate_change_on_one_side_only_reads_asymmetric_by_the_rule_of_every_curve():
    """A riser that bows on one side of its load only (a = +-1) is asymmetric, as a main spring's curve
    with one hardening end is (reading.side_class, one rule); a slight split of a rate change both
    sides share stays hardening."""
    from tuner.effects.shapes.reading import side_class

    for a, side in ((1.0, "extended"), (-1.0, "compressed")):
        r = _read(frame_rate_change=1.5, frame_rate_asymmetry=a, frame_knot_m=0.3e-3)
        assert r.shape == "asymmetric" and side in r.sentence, r.sentence
        one, other = ("rate_ratio_positive", "rate_ratio_negative")[:: int(a)]
        assert r.numbers[one] == pytest.approx(4.0, rel=0.02) and r.numbers[other] == pytest.approx(1.0, abs=1e-6)
    near = _read(frame_rate_change=3.0, frame_rate_asymmetry=0.1, frame_knot_m=0.3e-3)
    assert near.shape == "hardening" and near.numbers["rate_ratio"] == pytest.approx(4.3, rel=0.02)
    # the rule itself: one end changed, ends apart by SIDE_RATIO, both changed alike, neither
    assert side_class(2.0, 1.0, 1.0) == side_class(1.0, 0.5, 1.0) == "asymmetric"
    assert side_class(3.0, 2.0, 1.0) == "asymmetric"  # both harden, one 1.5x the other
    assert (side_class(3.0, 2.5, 1.0), side_class(0.5, 0.6, 1.0), side_class(1.2, 1.1, 1.0)) == (
        "hardening",
        "softening",
        "linear",
    )


def test_the_frame_curves_say_what_their_reference_line_is():
    """The baseline has no frame: the dashed line of the frame's curves is its rate at rest, and the
    report's legend says so (it said 'baseline model'); a shape at a place the baseline has keeps it."""
    from tuner.report.diagnose_page import restoring_force_figures

    r = FRAME.read_shape(
        dict(zip(FRAME.names, FRAME.values(f_frame_hz=18.0, joint_slip_N=60.0, joint_stroke_m=0.3e-3))),
        {"m": 65.0},
        {"seat_acc_max_m_s2": 10.0},
    )
    assert all("rate at rest" in c.reference for c in r.curves)
    doc = {
        "verdict": {"effects": [{"effect": "frame_shape", "place": "frame", "shape": r.shape, "reading": r.to_dict()}]}
    }
    figures = restoring_force_figures(doc)
    assert [f.data[1].name for f in figures] == [c.reference for c in r.curves]
    from tuner.effects.shapes.reading import Curve

    assert Curve("deflection", "m", (0.0,), (0.0,), (0.0,)).to_dict()["reference"] == "baseline model"
