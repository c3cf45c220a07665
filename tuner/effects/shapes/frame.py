"""Form-free frame: the frame under the suspension on a spring of fitted shape, with a slipping joint.

As ``tuner.effects.frame_mode`` (read it first): the suspension stands on a frame of modal mass m_f,
r the frame deflection (frame top minus base), m_f (q'' + r'') = F_susp - (restoring force); the
suspension sees the base acceleration q'' + r'', the travel sensor reads x + r. Here the restoring
force is a shape, per unit frame mass:

    g(r) = w^2 [r + r_+ H(r - d) - r_- H(-r - d)] + 2 zeta w r' + (f_j / m_f) z / d_j,
    r_+- = max(r_c (1 +- a), MIN_RATE_CHANGE)

* a spring linear at rest (frequency f at rest) whose rate changes by a share r_c past a knot d on
  both sides (``smooth_hinge``, the hinge of every form-free shape): a frame that stiffens as a riser
  or a rubber mount closes up (r_c > 0), or softens as a bolted or clamped joint gives (r_c < 0, down
  to 0.2 x), the two sides apart by the asymmetry a in [-1, 1] (a = 1: only r > 0 changes, by 2 r_c;
  a = -1: only r < 0): a riser that bows, or a stop that closes, on one side of its load only;
* one Maxwell-slip element (the pivots shape's ``slip_rate_of``: a spring in series with a smoothed
  Coulomb slider) of slip force f_j and stroke d_j: a joint that microslips, stiff under small loads
  and slipping under large ones, a rate-independent loop per cycle (Iwan's element; the frame's
  friction dissipation, which no viscous term of one frequency can carry).

Why: ``frame_mode`` is one linear mode, so a frame whose stiffness moves with the load (a progressive
riser, a joint that slips) is read there only as far as a linear mode can follow it. d (log, 0.05-5
mm), r_c, a, f_j and d_j are ``shape`` parameters: half of a scan keeps the linear frame (r_c = 0, f_j
= 0: the arithmetic of ``frame_mode`` plus zero terms). Off: f = inf (a rigid frame; the kernel
branches on it, as ``frame_mode``'s does).

Reading (``read_shape``): the frame's restoring force against its own deflection over the loads the
records put on it (the suspension's force m x the records' largest seat acceleration,
``shapes.context.acceleration_scale``): ``hysteretic`` when the joint's slip force is at least
NONLINEAR_SHARE of that load and slips within the deflection it gives; when the spring's rate there
is RATE_CHANGE x (or 1 / RATE_CHANGE x) its rate at rest on a side, and its force moves by
NONLINEAR_SHARE of the load, the two sides' rates are read by the rule of every place's curves
(``reading.side_class``): ``asymmetric`` when one side changes and the other does not or they differ
by SIDE_RATIO, else ``hardening`` / ``softening``; the larger of joint and spring in force when both
are; else ``frequency_dependent`` (a linear frame mode, what ``frame_mode`` reads).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..base import Effect, EffectParameter, smooth_hinge
from ..frame_mode import frame_on_base_rate
from .context import acceleration_scale
from .cushion import deflection_carrying
from .knots import hinge_np
from .pivots import loop_force, slip_rate_of
from .reading import RATE_CHANGE, Curve, ShapeReading, mm, side_class

NAME = "frame_shape"
HINGE_WIDTH = 0.3  # the hinge's rounding over the knot distance
NONLINEAR_SHARE = 0.1  # a joint or a rate change that moves the frame's force by this share of its load
MIN_RATE_CHANGE = -0.8  # the softest a side may get past the knot: 0.2 x the rate at rest
V_FRAME_MAX_M_S = 0.1  # frame deflection rate the stability estimate assumes (1 mm at 15 Hz)
LOOP_STEPS = 400  # RK4 steps a side of the reading's loop
REST_RATE = "the frame's rate at rest (the baseline has no frame)"  # the curves' reference line

PARAMETERS = (
    EffectParameter(
        "f_frame_hz", "Hz", 25.0, 8.0, 80.0, math.inf, "frame resonance at rest (on a rigid base, no seat)", log=True
    ),
    EffectParameter("zeta_frame", "-", 0.05, 0.01, 0.5, 0.05, "viscous damping ratio of the frame", log=True),
    EffectParameter("m_frame_kg", "kg", 10.0, 1.0, 60.0, 10.0, "modal mass of the frame", log=True),
    EffectParameter(
        "frame_knot_m",
        "m",
        0.5e-3,
        0.05e-3,
        5e-3,
        0.5e-3,
        "frame deflection where its rate changes",
        log=True,
        shape=True,
    ),
    EffectParameter(
        "frame_rate_change",
        "-",
        0.0,
        MIN_RATE_CHANGE,
        4.0,
        0.0,
        "rate change past the knot, both sides (share of the rate at rest; < 0 softens)",
        shape=True,
    ),
    EffectParameter(
        "frame_rate_asymmetry",
        "-",
        0.0,
        -1.0,
        1.0,
        0.0,
        "how the rate change splits between the sides: r_c (1 + a) for r > 0, r_c (1 - a) for r < 0",
        shape=True,
    ),
    EffectParameter("joint_slip_N", "N", 0.0, 0.0, 300.0, 0.0, "slip force of the frame's joint", shape=True),
    EffectParameter(
        "joint_stroke_m", "m", 0.3e-3, 0.1e-3, 2e-3, 2e-3, "slip stroke of the frame's joint", log=True, shape=True
    ),
)


@nb.njit(inline="always")
def side_changes(r_c, asym):
    """(r_+, r_-): the spring's rate change past the knot for r > 0 and for r < 0 (shares of the rate at
    rest), each no softer than MIN_RATE_CHANGE; the hook's and the reading's."""
    return max(r_c * (1.0 + asym), MIN_RATE_CHANGE), max(r_c * (1.0 - asym), MIN_RATE_CHANGE)


@nb.njit(inline="always")
def hook(x, v, acc, q, inv_m, r, r_rate, z, f_frame, zeta, m_frame, knot, r_c, asym, f_joint, stroke):
    if f_frame > 1e300:  # rigid frame: the baseline exactly
        return 0.0, 0.0, 0.0, 0.0, x, v
    w = 2.0 * math.pi * f_frame
    width = HINGE_WIDTH * knot
    half_inv = 0.5 / width
    r_pos, r_neg = side_changes(r_c, asym)
    beyond = r_pos * smooth_hinge(r, knot, width, half_inv) - r_neg * smooth_hinge(-r, knot, width, half_inv)
    wz = z / stroke
    rdd = -w * w * (r + beyond) - 2.0 * zeta * w * r_rate - f_joint * wz / m_frame - acc / (inv_m * m_frame) - q
    return rdd, r_rate, rdd, slip_rate_of(r_rate, wz), x + r, v + r_rate


def fastest_rate(coef, eff, fscale):
    """``frame_mode``'s, on the stiffest rate the spring reaches (w^2 (1 + max(r_c (1 + |a|), 0))) plus
    the joint's presliding stiffness f_j / d_j, and the joint's slip rate 2 |r'| / d_j at
    V_FRAME_MAX_M_S; a run that goes further is caught by the accuracy check."""
    rigid = ~np.isfinite(eff[:, 0])
    w = 2 * np.pi * np.where(rigid, 0.0, eff[:, 0])
    m_f = np.maximum(eff[:, 2], 1e-12)
    stroke = np.maximum(eff[:, 7], 1e-12)
    stiffest_side = np.maximum(eff[:, 4] * (1.0 + np.abs(eff[:, 5])), 0.0)
    stiff = w * w * (1.0 + stiffest_side) + np.abs(eff[:, 6]) / (stroke * m_f)
    slip = np.where(rigid, 0.0, 2.0 * V_FRAME_MAX_M_S / stroke)
    return np.maximum(frame_on_base_rate(coef, stiff, 2 * eff[:, 1] * w, m_f, rigid, fscale), slip)


def spring_force(r, values: dict) -> np.ndarray:
    """The frame spring's force [N] at deflections ``r`` [m] (the elastic part of the restoring force)."""
    w = 2 * math.pi * values["f_frame_hz"]
    knot = values["frame_knot_m"]
    width = HINGE_WIDTH * knot
    r = np.asarray(r, dtype=float)
    r_pos, r_neg = side_changes(float(values["frame_rate_change"]), float(values.get("frame_rate_asymmetry", 0.0)))
    beyond = r_pos * hinge_np(r, knot, width) - r_neg * hinge_np(-r, knot, width)
    return values["m_frame_kg"] * w * w * (r + beyond)


def read_shape(values: dict, baseline: dict, context: dict) -> ShapeReading:
    """The fitted frame as a place and a shape class with numbers (SI): ``frequency_hz`` (at rest),
    ``load_N`` (the suspension force read at: m x the records' largest seat acceleration),
    ``deflection_max_m`` (where the spring alone carries it, on the side whose spring departs more from
    its rate at rest), ``rate_ratio`` (the spring's rate there over its rate at rest; per side
    ``rate_ratio_positive`` / ``rate_ratio_negative``), ``joint_slip_N``, ``joint_stroke_m``,
    ``joint_share`` and ``spring_share`` (the joint's force, and the spring's departure from its rate at
    rest, over the load)."""
    load = baseline.get("m", 65.0) * acceleration_scale(context)
    law = lambda r: float(spring_force(r, values)) / values["m_frame_kg"]  # noqa: E731  (per unit mass)
    w = 2 * math.pi * values["f_frame_hz"]
    at_rest = values["m_frame_kg"] * w * w

    def side(sign):
        """(deflection where the spring alone carries the load on that side [m], its rate there over the
        rate at rest, its force's departure from the rate at rest there over the load)."""
        r_s = deflection_carrying(load / values["m_frame_kg"], law, sign)
        eps = 1e-3 * r_s
        x = sign * r_s
        rate = float(spring_force(x + eps, values) - spring_force(x - eps, values)) / (2 * eps)
        return r_s, float(rate / at_rest), float(abs(float(spring_force(x, values)) - at_rest * x) / load)

    (r_pos, ratio_pos, share_pos), (r_neg, ratio_neg, share_neg) = side(1.0), side(-1.0)
    # the side whose spring departs more from its rate at rest is the one read (both, when symmetric)
    r_max, ratio, spring_share = (
        (r_pos, ratio_pos, share_pos) if share_pos >= share_neg else (r_neg, ratio_neg, share_neg)
    )
    f_j, stroke = float(values["joint_slip_N"]), float(values["joint_stroke_m"])
    joint_share = f_j / load if stroke < r_max else 0.0  # a joint that never slips is a stiffer spring
    numbers = {
        "frequency_hz": float(values["f_frame_hz"]),
        "damping_ratio": float(values["zeta_frame"]),
        "modal_mass_kg": float(values["m_frame_kg"]),
        "load_N": float(load),
        "deflection_max_m": float(r_max),
        "rate_ratio": ratio,
        "rate_ratio_positive": ratio_pos,
        "rate_ratio_negative": ratio_neg,
        "joint_slip_N": f_j,
        "joint_stroke_m": stroke,
        "joint_share": joint_share,
        "spring_share": spring_share,
    }
    head = (
        f"the frame under the suspension resonates at {values['f_frame_hz']:.3g} Hz at rest "
        f"({100 * values['zeta_frame']:.2g} % damping, {values['m_frame_kg']:.2g} kg modal mass)"
    )
    elastic = ratio >= RATE_CHANGE or ratio <= 1.0 / RATE_CHANGE
    if joint_share >= NONLINEAR_SHARE and (not elastic or joint_share >= spring_share):
        shape = "hysteretic"
        tail = f"; its joint slips at {f_j:.3g} N over {mm(stroke)} (a loop per cycle, {joint_share:.0%} of its load)"
    elif elastic and spring_share >= NONLINEAR_SHARE:
        # the sides read by the rule every place's curves are read by (a riser that bows on one side
        # of its load only is asymmetric, not hardening)
        shape = side_class(ratio_pos, ratio_neg, 1.0)
        tail = f"; it {'stiffens' if ratio > 1.0 else 'softens'} to x{ratio:.2g} of its rate by {mm(r_max)}"
        if shape == "asymmetric":
            tail += (
                f" {'extended' if share_pos >= share_neg else 'compressed'} "
                f"(x{ratio_pos:.2g} extended, x{ratio_neg:.2g} compressed: one side more than the other)"
            )
    else:
        shape, tail = "frequency_dependent", ""
    r = np.linspace(-r_neg, r_pos, 81)
    path = np.array([0.0, r_pos, -r_neg, r_pos])
    xs, loop = loop_force(path, np.array([f_j]), np.array([stroke]), LOOP_STEPS)
    curves = (
        Curve(
            "stroke",
            "m",
            tuple(map(float, r)),
            tuple(map(float, spring_force(r, values))),
            tuple(map(float, at_rest * r)),
            reference=REST_RATE,
        ),
        Curve(
            "stroke",
            "m",
            tuple(map(float, xs)),
            tuple(map(float, spring_force(xs, values) + loop)),
            tuple(map(float, at_rest * xs)),
            reference=REST_RATE,
        ),
    )
    return ShapeReading("frame", shape, head + tail, curves, numbers)


def from_frame_mode(values: dict, baseline: dict) -> dict:
    """This shape's values that are ``frame_mode``'s fitted ``values`` exactly (the linear frame)."""
    return {n: values[n] for n in ("f_frame_hz", "zeta_frame", "m_frame_kg")}


LIBRARY_FORMS = {"frame_mode": from_frame_mode}  # the library effects this shape holds (a fit's restart)


EFFECT = Effect(
    NAME,
    "form-free frame: a frame on a spring of fitted shape with a slipping joint",
    PARAMETERS,
    ("frame_defl_m", "frame_rate_m_s", "frame_joint_m"),
    "base",
    hook,
    __name__,
    fastest_rate,
    regime_hint="above 8 Hz",
    place="frame",
    read_shape=read_shape,
)

__all__ = ["EFFECT", "read_shape", "spring_force"]
