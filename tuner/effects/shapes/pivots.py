"""Form-free pivots: friction and presliding as a hysteretic element whose loop shape is fitted.

A few Maxwell-slip (Iwan) elements in parallel: element i is a spring in series with a Coulomb slider
of slip force f_i, its state z_i the spring's deflection; it carries f_i z_i / d_i, d_i its slip
stroke (the spring's stiffness k_i = f_i / d_i). While the spring holds, dz_i/dt = v; once its force
reaches f_i the slider slips. The slip is smoothed so that RK4 and the accuracy contract can carry
it, with a rate-independent law (the trick of the Dahl law in ``tuner.effects.hysteresis``, dz/dt =
v - z|v|/d, whose saturation is gradual from the first millimetre on), here elastic until the
spring nears its slip force and elastic on unloading:

    w = z / d,     dz/dt = v - max(v w, 0) w          (``slip_rate_of``)

Loading outward (v w > 0) dz/dt = v (1 - w^2): z = d tanh(stroke / d) from rest, the force saturating
at f_i; unloading (v w < 0) dz/dt = v: the spring's stiffness k_i all the way back through zero.
Branch-free (max, no pow), so a batch runs in SIMD lanes as ``end_stop``'s hook does. Small strokes
see the presliding stiffness sum k_i, large ones a friction force sum f_i whatever the speed: the
fitted slip forces ARE the loop's shape (Iwan 1966: a distribution of slip forces over strokes is
any rate-independent hysteresis loop).

The stiffest element is rigid (stroke 0): a Coulomb slider f_1 sgn(v), the sgn smoothed as 001's
friction (1 mm/s), Iwan's limit of a vanishing stroke. Why: a friction step is sharper than any
elastic element RK4 can carry at a seat's step; a Coulomb truth (seat_linear + coulomb_friction, 19 N)
fitted by three elastic elements at 0.1 mm strokes left 0.039 of gap at the truth's baseline (its
smoothed law: 1e-4 or less), and the fit then hid the friction in the static excess. The elastic
elements' strokes are not fitted one by one: d_i = ``stroke_m`` x STROKE_SHARES (1, 4), ``stroke_m``
ONE fitted scale (log, 0.1-10 mm: from a sharp presliding to a rubber loop of several mm; its
lower bound keeps the element's rate 2 |v| / d within 7x the seat's sub-steps, 1.25 ms / 7 at 0.5 m/s;
0.2 mm and 4x until round 5's elastoplastic pivot friction, a spent form, fitted there at the bound
with twice the residual it left at 0.11 mm, its presliding 0.06-0.2 mm), the shares fixed here,
never per case. (A fixed reference stroke taken from the records would need a parameter the fit
holds fixed, which ``EffectProblem`` has not; the one scale is fitted instead.) Beside the loop, a
Stribeck-like static excess: F_st d(v/v_s) sgn(v), the force at rest above the sliding level, d
``stiction``'s Gaussian exp(-(v/v_s)^2) to third order (``stick_decay``), which no rate-independent
element can carry. Parameters: f_1 (rigid), f_2, f_3, stroke_m, F_st, v_s (v_s a ``shape``
parameter: half of a scan keeps 10 mm/s). On 001's seat f_1 and the baseline's F_0 are one Coulomb
level (only their sum reaches the data; the reading adds them); f_1 may be negative, to take up to
RIGID_TAKES_N of the baseline's Coulomb away and never more than it has (``rigid_level``): a friction
that is all presliding has no rigid level, and the baseline's F_0 cannot go below its fit bound.
The whole friction (loop, slider and excess) is scaled by a level that moves with the deflection x,

    s(x) = max(0, 1 + a x + b |x|)        (``level_of``; a, b [1/m]: ``level_slope_per_m``, ``level_growth_per_m``)

Why: the normal load on a friction contact is rarely constant along the travel -- a pin carries the
spring's force, a leaf stack's interleaf pressure grows with its deflection -- and a friction of one
level fitted to a band that widens with the stroke leaves most of the band's growth unexplained (a
deflection-dependent envelope, 30 N at rest, doubling at 20 mm: the level-free elements' best force fit
left 6.5 N RMS of 27 N, these two terms 1.7 N; measured on a synthetic path, not a benchmark case).
Both are ``shape`` parameters (half of a scan keeps the constant level, a = b = 0).
Off: f_i = 0 and F_st = 0 (the states are driven but carry no force), with the stroke at its upper
bound, so that the driven states' rate estimate asks the baseline's own step and the off set runs
the baseline's arithmetic bit for bit.

Reading (``read_shape``): the place's total friction (the baseline's Coulomb F_0 plus this) against
velocity in steady sliding, and the loop (force against deflection over a stroke of the records'
largest travel, from the elements' own ``slip_rate``). Class: ``stick_slip`` when the force at rest
exceeds the sliding level by STICK_EXCESS_SHARE (a breakaway); ``hysteretic`` when the elastic
elements' loop dissipates more than the rigid slider adds and swings half way over a stroke of
STEP_STROKE_SHARE of the largest travel or more (and STEP_STROKE_FLOOR_M: a rate-independent loop
with gradual presliding); else ``stick_slip`` (a friction step at zero speed, a Coulomb law); and
``linear`` (nothing to see) when all the shape adds is below NEGLIGIBLE_N.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from ..base import Effect, EffectParameter, deflection_level_parameters, saturation
from ..base import deflection_level as level_of
from ..baselines import BASELINES
from .context import ranges
from .reading import Curve, ShapeReading, curve_grid, mm

NAME = "pivots_shape"
STROKE_SHARES = (1.0, 4.0)  # the elastic elements' slip strokes over stroke_m
V_MAX_M_S = 0.5  # relative speed assumed for the stability estimate (a seat's gravel
# records reach 0.45-0.52 m/s)
STICK_EXCESS_SHARE = 0.3  # the force at rest above the sliding level by this share: a breakaway
STEP_STROKE_SHARE = 0.01  # presliding over less than this share of the travel: a step, not a loop,
STEP_STROKE_FLOOR_M = 0.3e-3  # nor over less than 3x the sharpest loop at stroke_m's former lower
# bound of 0.2 mm (a Coulomb law's fit ends at the bound; kept when the bound fell to 0.1 mm)
V_STICK_MAX_M_S = 0.03  # a static excess that held to 0.1 m/s (stiction's bound) would be a
# sliding level over most of a seat's speeds: a Coulomb friction's fit
# took it there (18 N "stuck" below 0.1 m/s, 0.3 N sliding), and that
# level is the elements' to carry
# How much Coulomb friction the rigid slider may take away: the 001 seat's F_0 floor (its fit bound),
# so that a set with this shape can carry a friction that is all presliding, none of it rigid (the
# baseline alone cannot go below that floor; on seat_linear F_0 is 0, and ``rigid_level`` keeps the
# total there at 0 or more). Why: round 5's elastoplastic pivot friction on 001's seat (a spent form)
# fitted here with 2 N of rigid Coulomb it did not have left twice the frame shape's train residual.
RIGID_TAKES_N = next(p.lower for p in BASELINES["seat"].free if p.name == "F_0")
NEGLIGIBLE_N = 1.0  # a fitted friction below this (rigid slider, loop and excess together)
# reads as nothing: a fit to a seat with none put 0.14 N there
LOOP_STEPS = 400  # RK4 steps a side of the reading's loop
LEVEL_SLOPE_MAX_PER_M = 40.0  # |a| of the level s(x): x(1 -+ 0.8) at 20 mm of travel
LEVEL_GROWTH_MAX_PER_M = 100.0  # b of s(x): up to x3 at 20 mm (a leaf stack's band; down to x0.5)
LEVEL_TRAVEL_M = 0.03  # the travel at which the stability estimate takes the level s(x) (a seat's
# records reach 20-30 mm; a larger travel is caught by the step's verification)
LEVEL_CHANGE = 0.2  # a level that moves by this share over the travel is said in the reading

PARAMETERS = (
    EffectParameter(
        "f_slip_1_N",
        "N",
        5.0,
        -RIGID_TAKES_N,
        80.0,
        0.0,
        "slip force of the rigid element (a Coulomb slider; < 0 takes the baseline's Coulomb away, to none)",
    ),
    EffectParameter(
        "f_slip_2_N", "N", 5.0, 0.0, 80.0, 0.0, "slip force of the stiffer elastic element (stroke 1 x stroke_m)"
    ),
    EffectParameter(
        "f_slip_3_N", "N", 5.0, 0.0, 80.0, 0.0, "slip force of the softer elastic element (stroke 4 x stroke_m)"
    ),
    EffectParameter(
        "stroke_m",
        "m",
        1e-3,
        0.1e-3,
        10e-3,
        10e-3,
        "slip stroke of the stiffer elastic element (the softer one's 4x it)",
        log=True,
    ),
    EffectParameter("F_static_excess_N", "N", 0.0, 0.0, 80.0, 0.0, "static friction above the sliding level"),
    EffectParameter(
        "v_stick_m_s",
        "m/s",
        0.01,
        0.001,
        V_STICK_MAX_M_S,
        0.01,
        "speed below which the static excess holds",
        log=True,
        shape=True,
    ),
    *deflection_level_parameters(
        LEVEL_SLOPE_MAX_PER_M,
        LEVEL_GROWTH_MAX_PER_M,
        "the friction level's change per metre of deflection, signed (a load that follows the spring's force)",
        "the friction level's growth per metre of |deflection| (a band that widens away from rest)",
    ),
)


@nb.njit(inline="always")
def slip_rate_of(v, w):
    """dz/dt [m/s] of one smoothed Maxwell-slip element at speed v [m/s] and w = z / d, its spring's
    force over its slip force."""
    return v - max(v * w, 0.0) * w


@nb.njit(inline="always")
def slip_rate(v, z, stroke):
    """dz/dt of one smoothed Maxwell-slip element of slip stroke ``stroke`` [m] at speed v [m/s]."""
    return slip_rate_of(v, z / stroke)


INV_SHARES = tuple(1.0 / s for s in STROKE_SHARES)


def rigid_level_of(f1, f_0):
    """The rigid slider's slip force [N] beside the baseline's Coulomb F_0: f1, but never below -F_0
    (the slider may take the baseline's Coulomb level away, never make the total push along)."""
    return max(f1, -f_0)


rigid_level = nb.njit(inline="always")(rigid_level_of)  # the hook's; the readings call rigid_level_of


@nb.njit(inline="always")
def stick_decay(v, v_stick):
    """How much of the static excess is left at speed v: 1 / (1 + r + r^2/2 + r^3/6), r = (v / v_s)^2,
    the Gaussian exp(-r) of ``stiction`` to within 2 % up to v_s (its Taylor series to third order),
    with a longer tail beyond (6 / r^3). Why not the exp itself: numba's exp keeps the kernel's rows
    out of SIMD lanes; with it a 20 s record and set of this shape cost 4.8x ``hysteresis``'s (as
    ``stiction``'s does), 1.9x without (measured side by side, 4 sub-steps all)."""
    r = v / v_stick
    r = r * r
    return 1.0 / (1.0 + r * (1.0 + r * (0.5 + r * (1.0 / 6.0))))


@nb.njit(inline="always")
def hook(
    x,
    v,
    y,
    z2,
    z3,
    inv_m,
    k_s1,
    k_s3,
    k_b,
    c_s,
    g_1,
    g_2,
    f_0,
    fscale,
    f1,
    f2,
    f3,
    stroke,
    f_static,
    v_stick,
    slope,
    growth,
):
    inv_d = 1.0 / stroke  # one division: the hook runs at every RK4 stage
    w2, w3 = z2 * inv_d * INV_SHARES[0], z3 * inv_d * INV_SHARES[1]
    sliding = (rigid_level(f1, f_0) + f_static * stick_decay(v, v_stick)) * saturation(v * fscale)
    return level_of(x, slope, growth) * (f2 * w2 + f3 * w3 + sliding), slip_rate_of(v, w2), slip_rate_of(v, w3)


def fastest_rate(coef, eff, fscale):
    """The stiffer elastic element's slip rate |d(dz/dt)/dz| <= 2 |v| / d at V_MAX_M_S (w at most 1),
    the seat mode on the presliding stiffness sum f_i / d_i, and the slope at rest of the smoothed
    sgn under every Coulomb level (F_0, the rigid slider, the static excess), as 001's friction;
    the shape's forces at their level s(x) at LEVEL_TRAVEL_M, and the level's own slope
    (|a| + |b|) times every force as a stiffness of the mode."""
    inv_m, k_s1, k_b, f_0 = coef[:, 0], coef[:, 1], coef[:, 3], coef[:, 7]
    stroke = np.maximum(eff[:, 3], 1e-12)
    slope, growth = np.abs(eff[:, 6]), eff[:, 7]
    level = np.maximum(1.0, 1.0 + (slope + np.maximum(growth, 0.0)) * LEVEL_TRAVEL_M)
    forces = np.abs(eff[:, 0]) + np.abs(eff[:, 1]) + np.abs(eff[:, 2]) + np.abs(eff[:, 4])
    presliding = level * sum(np.abs(eff[:, 1 + i]) / (stroke * s) for i, s in enumerate(STROKE_SHARES))
    slip = 2.0 * V_MAX_M_S / (stroke * STROKE_SHARES[0])
    mode = np.sqrt(np.abs(k_s1 + k_b + presliding + (slope + np.abs(growth)) * forces) * inv_m)
    coulomb = (f_0 + level * (np.abs(eff[:, 0]) + np.abs(eff[:, 4]))) * inv_m * fscale
    return np.maximum.reduce([slip, mode, coulomb])


@nb.njit(cache=False)
def loop_force(path_m, forces, strokes, steps_per_segment, rigid_N=0.0, slope_per_m=0.0, growth_per_m=0.0):
    """The elements' total force [N] along a prescribed deflection path (the turning points
    ``path_m``, from rest at path_m[0]): elastic elements of slip forces ``forces`` and strokes
    ``strokes`` integrated in deflection (the law is rate independent: dz/dx = slip_rate(1, z, d)
    moving up, slip_rate(-1, z, d) down) by RK4, ``steps_per_segment`` steps a segment, plus a rigid
    slider's ``rigid_N`` against the direction of each leg, all at the level ``level_of(x,
    slope_per_m, growth_per_m)``. Returns (x, force) at every step."""
    n_seg = path_m.size - 1
    n = n_seg * steps_per_segment + 1
    xs = np.empty(n)
    out = np.empty(n)
    z = np.zeros(forces.size)
    xs[0] = path_m[0]
    out[0] = 0.0
    k = 1
    u = 1.0
    for s in range(n_seg):
        dx = (path_m[s + 1] - path_m[s]) / steps_per_segment
        if dx != 0.0:  # a segment that does not move keeps the last direction
            u = 1.0 if dx > 0 else -1.0
        h = abs(dx)
        for _ in range(steps_per_segment):
            total = 0.0
            for i in range(forces.size):
                d = strokes[i]
                a1 = slip_rate(u, z[i], d)
                a2 = slip_rate(u, z[i] + 0.5 * h * a1, d)
                a3 = slip_rate(u, z[i] + 0.5 * h * a2, d)
                a4 = slip_rate(u, z[i] + h * a3, d)
                z[i] += h * (a1 + 2.0 * a2 + 2.0 * a3 + a4) / 6.0
                total += forces[i] * z[i] / d
            xs[k] = xs[k - 1] + dx
            out[k] = level_of(xs[k], slope_per_m, growth_per_m) * (total + rigid_N * u)
            k += 1
    return xs, out


def element_arrays(values: dict) -> tuple[np.ndarray, np.ndarray]:
    """(slip forces [N], slip strokes [m]) of the fitted elastic elements (the rigid one is
    ``values["f_slip_1_N"]``)."""
    forces = np.array([values["f_slip_2_N"], values["f_slip_3_N"]], dtype=float)
    strokes = values["stroke_m"] * np.asarray(STROKE_SHARES, dtype=float)
    return forces, strokes


def stick_decay_np(v, v_stick):
    """``stick_decay`` on arrays."""
    r = (np.asarray(v, dtype=float) / v_stick) ** 2
    return 1.0 / (1.0 + r * (1.0 + r * (0.5 + r / 6.0)))


def steady_friction(v, values: dict, baseline: dict) -> np.ndarray:
    """The place's total friction [N] in steady sliding at speed v [m/s] (the elements saturated):
    the baseline's Coulomb F_0, every element's slip force sum f_i, and the static excess, each times sgn v
    smoothed as in the kernel (001's 1 mm/s)."""
    from ...models.seat import FRICTION_WIDTH_M_S

    v = np.asarray(v, dtype=float)
    sgn = np.clip(v / FRICTION_WIDTH_M_S, -1.0, 1.0)
    forces, _ = element_arrays(values)
    excess = values["F_static_excess_N"] * stick_decay_np(v, values["v_stick_m_s"])
    f_0 = baseline.get("F_0", 0.0)
    return (f_0 + rigid_level_of(values["f_slip_1_N"], f_0) + forces.sum() + excess) * sgn


def read_shape(values: dict, baseline: dict, context: dict) -> ShapeReading:
    """The fitted pivots as a place and a shape class with numbers.

    ``context``: ``travel_max_m`` (the largest |travel| the records cover [m]: the loop's stroke and
    the scale a presliding stroke is judged against) and ``velocity_max_m_s`` (the largest |relative
    velocity| [m/s]: the sliding curve's range); ``shapes.context.reading_context`` makes both from
    records (``shapes.context.ranges``' defaults where absent). The loop is read over the travel the records reach, not at its asymptote: an element
    whose stroke is beyond the travel never slips there, it is a spring, and dissipates nothing.
    The Coulomb level is the baseline's F_0 and the rigid slider together (on 001's seat only their
    sum reaches the data, so the class is judged on what the elastic elements add beside it).
    Numbers (SI): ``coulomb_N`` (F_0 + f_1), ``loop_friction_N`` (the elastic elements' loop energy
    over +-travel_max_m as the Coulomb force that dissipates as much, area / (4 travel)),
    ``sliding_N`` (the two), ``breakaway_N`` (plus the static excess: the force at rest),
    ``static_excess_N``, ``stick_speed_m_s`` (where the excess has fallen to 3/8, the Gaussian's 1/e),
    ``presliding_stroke_m`` (the stroke after a reversal over which the elastic loop swings half way),
    ``presliding_stiffness_N_per_m`` (sum k_i of the elastic elements), ``loop_area_J`` (theirs), and
    ``loop_saturation_N`` (every slip force, F_0 and the rigid slider's included: the steady-sliding
    level of the velocity curve), ``level_at_negative_travel`` / ``level_at_positive_travel`` (the
    level s(x) at -+travel: the velocity curve is the level at rest, s = 1)."""
    from ...models.seat import FRICTION_WIDTH_M_S

    travel, speed = ranges(context)
    forces, strokes = element_arrays(values)
    f_0 = float(baseline.get("F_0", 0.0))
    rigid_n = rigid_level_of(float(values["f_slip_1_N"]), f_0)  # what the slider adds (< 0: takes away)
    coulomb = f_0 + rigid_n
    v = curve_grid(speed)
    total = steady_friction(v, values, baseline)
    base = f_0 * np.clip(v / FRICTION_WIDTH_M_S, -1.0, 1.0)
    # the elastic loop: from rest to +travel, down to -travel, back up to +travel (the last two legs closed)
    path = np.array([0.0, travel, -travel, travel])
    a, b = float(values["level_slope_per_m"]), float(values["level_growth_per_m"])
    x, f = loop_force(path, forces, strokes, LOOP_STEPS, 0.0, a, b)
    closed = slice(LOOP_STEPS, None)
    area = float(abs(np.trapezoid(f[closed], x[closed])))
    friction = area / (4.0 * travel)
    # the rigid slider's own loop at the same level: the Coulomb force that dissipates as much
    _, rigid = loop_force(path, forces * 0.0, strokes, LOOP_STEPS, rigid_n, a, b)
    rigid_friction = float(abs(np.trapezoid(rigid[closed], x[closed]))) / (4.0 * travel)
    up_x, up_f = x[2 * LOOP_STEPS :], f[2 * LOOP_STEPS :]  # the rising leg from -travel
    half = 0.5 * (up_f[0] + up_f[-1])
    stroke = float(np.interp(half, up_f, up_x) + travel) if up_f[-1] > up_f[0] else 0.0
    _, base_loop = loop_force(path, forces * 0.0, strokes, LOOP_STEPS, f_0)
    whole = f + rigid + base_loop  # the baseline's F_0 keeps its level (it is not the shape's)
    levels = (float(level_of(-travel, a, b)), float(level_of(travel, a, b)))
    excess = float(values["F_static_excess_N"])
    sliding = coulomb + friction
    breakaway = sliding + excess
    numbers = {
        "breakaway_N": breakaway,
        "sliding_N": sliding,
        "coulomb_N": coulomb,
        "loop_friction_N": friction,
        "static_excess_N": excess,
        "stick_speed_m_s": float(values["v_stick_m_s"]),
        "presliding_stroke_m": stroke,
        "presliding_stiffness_N_per_m": float(np.sum(forces / strokes)),
        "loop_area_J": area,
        "loop_saturation_N": float(forces.sum()) + coulomb,
        "level_at_negative_travel": levels[0],
        "level_at_positive_travel": levels[1],
    }
    breaks = excess > 0 and excess >= STICK_EXCESS_SHARE * sliding
    loop = friction > rigid_friction and stroke >= max(STEP_STROKE_SHARE * travel, STEP_STROKE_FLOOR_M)
    if abs(rigid_n) + friction + excess < NEGLIGIBLE_N:
        shape = "linear"
        sentence = (
            f"the pivots add {abs(rigid_n) + friction + excess:.2g} N of friction at most: nothing the records can see"
        )
    elif breaks:
        shape = "stick_slip"
        sentence = (
            f"the pivots stick below {values['v_stick_m_s']:.2g} m/s with a breakaway of {breakaway:.3g} N "
            f"(sliding at {sliding:.3g} N)"
        )
    elif loop:
        shape = "hysteretic"
        sentence = (
            f"the pivots carry a rate-independent loop worth {friction:.3g} N of friction over the "
            f"travel, presliding over {mm(stroke)} after a reversal, beside {coulomb:.3g} N of Coulomb "
            "friction"
        )
    else:
        shape = "stick_slip"
        sentence = f"the pivots slide at {sliding:.3g} N with a friction step at zero speed"
    if shape != "linear" and max(abs(lv - 1.0) for lv in levels) >= LEVEL_CHANGE:
        sentence += (
            f"; the friction's level is x{levels[0]:.2g} at -{mm(travel)} and x{levels[1]:.2g} at +{mm(travel)} "
            "of its level at rest"
        )
    curves = (
        Curve("velocity", "m/s", tuple(map(float, v)), tuple(map(float, total)), tuple(map(float, base))),
        Curve(
            "stroke",
            "m",
            tuple(map(float, x[closed])),
            tuple(map(float, whole[closed])),
            tuple(map(float, base_loop[closed])),
        ),
    )
    return ShapeReading("pivots", shape, sentence, curves, numbers)


def from_coulomb_friction(values: dict, baseline: dict) -> dict:
    """Nearest ``coulomb_friction``: its level on the rigid slider, its Stribeck peak as the static excess
    (a Gaussian there, ``stick_decay`` here)."""
    return {
        "f_slip_1_N": values["F_coulomb_N"],
        "f_slip_2_N": 0.0,
        "f_slip_3_N": 0.0,
        "F_static_excess_N": values["F_static_excess_N"],
        "v_stick_m_s": values["v_stribeck_m_s"],
    }


def from_stiction(values: dict, baseline: dict) -> dict:
    """Nearest ``stiction``: its excess over the baseline's Coulomb level, no element of this shape's own."""
    return {
        "f_slip_1_N": 0.0,
        "f_slip_2_N": 0.0,
        "f_slip_3_N": 0.0,
        "F_static_excess_N": values["F_static_excess_N"],
        "v_stick_m_s": values["v_stribeck_m_s"],
    }


def from_hysteresis(values: dict, baseline: dict) -> dict:
    """Nearest ``hysteresis`` (Dahl): its force on the stiffer elastic element over its stroke (tanh here,
    Dahl's exponential there)."""
    return {
        "f_slip_1_N": 0.0,
        "f_slip_2_N": values["F_hyst_N"],
        "f_slip_3_N": 0.0,
        "stroke_m": values["delta_hyst_m"],
        "F_static_excess_N": 0.0,
    }


LIBRARY_FORMS = {"coulomb_friction": from_coulomb_friction, "stiction": from_stiction, "hysteresis": from_hysteresis}


EFFECT = Effect(
    NAME,
    "form-free pivot friction: Maxwell-slip elements whose loop is fitted, plus a static excess",
    PARAMETERS,
    ("pivot_z2_m", "pivot_z3_m"),
    "force",
    hook,
    __name__,
    fastest_rate,
    regime_hint="small amplitude, reversals and near-zero relative velocity",
    place="pivots",
    read_shape=read_shape,
)

__all__ = [
    "EFFECT",
    "STROKE_SHARES",
    "element_arrays",
    "level_of",
    "loop_force",
    "read_shape",
    "slip_rate",
    "steady_friction",
]
