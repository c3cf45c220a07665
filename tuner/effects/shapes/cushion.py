"""Form-free cushion: a share of the mass rides on the pan through a spring of fitted shape and a damper.

As ``tuner.effects.payload_compliance`` (read it first): a share phi of the mass m rides on the pan
(the ``pan`` stage), u = payload minus pan [m], the pan's accelerometer reads
a = (-F_susp/m + phi rel) / (1 - phi) with rel the cushion's force per unit payload mass. Here the
spring is a shape: linear at rest (frequency f at rest), and past a knot d on each side its rate
changes, through smoothed hinges (``hinge`` h, a hyperbola of width HINGE_WIDTH d):

    g(u) = w^2 [u + r_e (h(u - d) - h(-d)) - p_c (h(-u - d)^2 - h(-d)^2) / d],   rel = g(u) + 2 zeta w u'

In compression (u < 0) the hinge is progressive: the rate rises by 2 p_c per knot distance past the
knot, as a foam's does towards densification (``payload_compliance``'s 1 / (1 + h u)^2; a hinge whose
rate only stepped up by a share read 1.48x at the largest compression of a foam whose own law read
1.85x there: a straight hinge cannot follow a rising rate). p_c >= 0: a cushion's foam does not
soften in compression in this form (its plateau is left out). On extension (lift-off) the rate
steps by a share r_e in [-0.8, 4]: it softens or stiffens. The h(-d) terms put the rest exactly at
u = 0. g's rate is w^2 (1 + r_e h' + 2 p_c h h' / d) with h, h' >= 0: it never turns back (a spring
that does would let the payload jump). Beside it, one relaxing (Maxwell) branch, a spring of r_m w^2
in series with a damper of relaxation time tau, its spring's deflection z the state:

    dz/dt = u' - z / tau,     rel <- rel + r_m w^2 z

and one slipping (Maxwell-slip, Iwan) element, a spring of r_h w^2 in series with a smoothed
slider that slips once the spring has moved d_h (the pivots shape's ``slip_rate``), its spring's
deflection z_h the state:

    dz_h/dt = slip_rate(u', z_h, d_h),     rel <- rel + r_h w^2 z_h

Why: a seat's polyurethane foam is viscoelastic, its stiffness rising with frequency as it relaxes
(the standard linear solid, the first term of a Prony series; quasi-linear viscoelastic foam models
are sums of such branches), which a spring and one dashpot cannot follow: below 1 / (2 pi tau) the
cushion runs on g alone, above it on g plus r_m w^2. And a foam's loop is largely rate independent:
its cells buckle and rub, and the force on unloading lies below the loading one by about as much at
0.1 Hz as at 10 Hz (the Mullins-type stress softening and the friction of polyurethane foam), which no
viscous branch carries: a slipping element carries a loop per cycle whose width does not move with
frequency (r_h in [0, 3], d_h log 0.5-10 mm: a foam's loop rounds over millimetres; ``shape``
parameters: half of a scan keeps no element, r_h = 0, which adds 0 z_h). r_m in [0, 3] and tau (log,
2-300 ms) are ``shape`` parameters: half of a scan keeps the Kelvin-Voigt cushion (r_m = 0, which adds
0 z: the arithmetic of the cushion without the branch). The cushion pushes and cannot pull: it carries
the payload's weight at rest, m_p g, so its force relative to rest is at most that, rel <= g (lift-off:
past it the payload flies free of the pan; a seat's occupant or sandbags leave the cushion above 1 g of
relative pull, which the gravel records reach). Branch-free, no pow (sqrt, min only). The knot d is ONE
fitted scale (log, 0.5-20 mm, shared by both sides; ``EffectProblem`` has no parameter held fixed);
p_c, r_e and d are ``shape`` parameters: half of a scan keeps the linear cushion. Off: phi = 0 (the
payload states are driven but carry no force).

Reading (``read_shape``): the cushion's force-deflection m phi g(u) over the deflections the records
reach, taken as the quasi-static ones where the spring carries the payload's largest acceleration
(``context["seat_acc_max_m_s2"]``; below the cushion's mode the payload moves with the pan, whose
accelerometer that is). Class: ``hardening`` when the rate at the largest compression is RATE_CHANGE
x the rate at rest or more (a stiffening foam), else ``frequency_dependent`` (a linear cushion mode:
what it adds is a resonance, and a relaxing branch a stiffness that rises with frequency, said from
RELAXING_SHARE on); ``hysteretic`` when the slipping element's force at its slip, r_h w^2 d_h,
is NONLINEAR_SHARE of the payload's largest acceleration or more and it slips within the deflection
read (a loop the records show), the larger of it and the spring's hardening in force when both are;
``linear`` (nothing to see) below a payload share of MIN_SHARE.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ...units import STANDARD_GRAVITY_M_S2 as G_M_S2  # the payload's weight per unit mass: all it holds
from ..base import Effect, EffectParameter
from .context import acceleration_scale
from .pivots import loop_force, slip_rate
from .reading import RATE_CHANGE, Curve, ShapeReading, mm

NAME = "cushion_shape"
HINGE_WIDTH = 0.15  # the hinge's rounding over the knot distance (its rate at rest: 0.6 % of r)
MIN_RATE_CHANGE = -0.8  # the softest rate past the extension knot: 0.2 x the rate at rest
MIN_SHARE = 0.05  # a payload share below this reads as no cushion (the bound is 0.02)
U_MAX_M = 0.03  # the largest cushion deflection the stability estimate assumes
RELAXING_SHARE = 0.2  # a relaxing branch of at least this share of the rate at rest is said in the reading
NONLINEAR_SHARE = 0.1  # a loop or a rate change that moves the cushion's force by this share of its load
V_CUSHION_MAX_M_S = 0.5  # cushion deflection rate the stability estimate assumes for the slip's rate (a
# payload that lifts off moves at up to about this against the pan on the gravel records: at 0.1 m/s a
# 0.4 mm slip diverged in flight)
LOOP_STEPS = 400  # RK4 steps a side of the reading's loop

PARAMETERS = (
    EffectParameter("cushion_share", "-", 0.5, 0.02, 0.9, 0.0, "share of the mass m riding on the cushion"),
    EffectParameter(
        "f_cushion_hz", "Hz", 6.0, 1.5, 25.0, 6.0, "natural frequency of the payload on the cushion at rest", log=True
    ),
    EffectParameter("zeta_cushion", "-", 0.25, 0.02, 1.0, 0.25, "damping ratio of the cushion", log=True),
    EffectParameter(
        "cushion_knot_m",
        "m",
        3e-3,
        0.5e-3,
        20e-3,
        3e-3,
        "deflection from rest where the rates change",
        log=True,
        shape=True,
    ),
    EffectParameter(
        "progression_compression",
        "-",
        0.0,
        0.0,
        4.0,
        0.0,
        "half the rise of the rate, as a share of the rate at rest, per knot distance of compression "
        "past the knot (0: linear)",
        shape=True,
    ),
    EffectParameter(
        "rate_change_extension",
        "-",
        0.0,
        MIN_RATE_CHANGE,
        4.0,
        0.0,
        "rate change past the knot in extension (share of the rate at rest)",
        shape=True,
    ),
    EffectParameter(
        "relaxing_share",
        "-",
        0.0,
        0.0,
        3.0,
        0.0,
        "stiffness of the relaxing (Maxwell) branch, as a share of the rate at rest (0: no branch)",
        shape=True,
    ),
    EffectParameter(
        "relaxation_time_s",
        "s",
        0.02,
        2e-3,
        0.3,
        0.3,
        "relaxation time of that branch (its stiffness is reached above 1 / (2 pi tau))",
        log=True,
        shape=True,
    ),
    EffectParameter(
        "slipping_share",
        "-",
        0.0,
        0.0,
        3.0,
        0.0,
        "stiffness of the slipping (Maxwell-slip) element before it slips, as a share of the rate at rest "
        "(0: no element)",
        shape=True,
    ),
    EffectParameter(
        "slip_stroke_m",
        "m",
        2e-3,
        0.5e-3,
        10e-3,
        10e-3,
        "deflection of that element's spring at which it slips",
        log=True,
        shape=True,
    ),
)


@nb.njit(inline="always")
def hinge(s, width):
    """max(s, 0) smoothed over ``width``: 0.5 (s + sqrt(s^2 + width^2)), slope in (0, 1)."""
    return 0.5 * (s + math.sqrt(s * s + width * width))


@nb.njit(inline="always")
def spring(u, w, knot, p_c, r_e):
    """g(u): the cushion's spring force per unit payload mass [m/s^2] at deflection u [m]."""
    width = HINGE_WIDTH * knot
    rest = hinge(-knot, width)
    squeeze = hinge(-u - knot, width)
    return w * w * (u + r_e * (hinge(u - knot, width) - rest) - p_c * (squeeze * squeeze - rest * rest) / knot)


@nb.njit(inline="always")
def hook(acc, u, u_rate, z, z_h, phi, f_cushion, zeta, knot, p_c, r_e, r_m, tau, r_h, d_h):
    w = 2.0 * math.pi * f_cushion
    rel = spring(u, w, knot, p_c, r_e) + 2.0 * zeta * w * u_rate + w * w * (r_m * z + r_h * z_h)
    rel = min(rel, G_M_S2)  # the cushion pushes, it cannot pull: it lets go of the payload (lift-off)
    a = (acc + phi * rel) / (1.0 - phi)
    return a, u_rate, -rel - a, u_rate - z / tau, slip_rate(u_rate, z_h, d_h)


def fastest_rate(coef, eff, fscale):
    """As ``payload_compliance``'s, on the stiffest rate the spring reaches within U_MAX_M of rest,
    w^2 (1 + max(2 p_c (U_MAX_M - d) / d, r_e, 0)) plus the relaxing branch's r_m w^2, and the branch's
    own decay 1 / tau, the slipping element's r_h w^2 and its slip's rate 2 |u'| / d_h at
    V_CUSHION_MAX_M_S; a run that goes further is caught by the accuracy check."""
    inv_m, k_s1, k_b, c_s, f_0 = coef[:, 0], coef[:, 1], coef[:, 3], coef[:, 4], coef[:, 7]
    pan = 1.0 / np.maximum(1.0 - eff[:, 0], 1e-12)
    w = 2 * np.pi * eff[:, 1]
    knot = np.maximum(eff[:, 3], 1e-12)
    squeezed = 2.0 * np.maximum(eff[:, 4], 0.0) * np.maximum(U_MAX_M - knot, 0.0) / knot
    relaxing = np.maximum(eff[:, 6], 0.0)
    slipping = np.maximum(eff[:, 8], 0.0)
    stiffest = np.sqrt(1.0 + np.maximum(np.maximum(squeezed, eff[:, 5]), 0.0) + relaxing + slipping)
    mech = np.sqrt(np.abs(k_s1 + k_b) * inv_m * pan) + c_s * inv_m * pan
    payload = w * stiffest * np.sqrt(pan) + 2 * eff[:, 2] * w * pan
    friction = f_0 * inv_m * fscale * pan
    decay = 1.0 / np.maximum(eff[:, 7], 1e-12)
    slip = np.where(slipping > 0.0, 2.0 * V_CUSHION_MAX_M_S / np.maximum(eff[:, 9], 1e-12), 0.0)
    return np.maximum.reduce([mech, payload, friction, decay, slip])


def _spring_np(u, values: dict):
    w = 2 * math.pi * values["f_cushion_hz"]
    return np.array(
        [
            spring(
                float(x),
                w,
                values["cushion_knot_m"],
                values["progression_compression"],
                values["rate_change_extension"],
            )
            for x in np.atleast_1d(u)
        ]
    )


def deflection_carrying(acc_m_s2: float, law, side: float, top_m: float = 0.2) -> float:
    """|u| [m] on ``side`` (-1 compression, +1 extension) where the monotone spring law ``law(u)`` (per
    unit payload mass) carries ``acc_m_s2``, by bisection (up to ``top_m``)."""
    lo, hi = 0.0, top_m
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if abs(float(law(side * mid))) < acc_m_s2:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def small_amplitude_frequency(rate_at_rest: float, values: dict) -> float:
    """The cushion mode's frequency [Hz] at small amplitude: f with (2 pi f)^2 = the tangent rate at rest
    per unit mass (spring and unslipped element) + the relaxing branch's storage rate at f,
    r_m w^2 (w_f tau)^2 / (1 + (w_f tau)^2), by fixed point (the branch's rate rises with f, so the
    iteration climbs monotonically from the branch-free frequency). Why: a fit can trade the spring for a
    branch that relaxes below the mode (tau 0.3 s: a spring above 0.5 Hz), and the tangent alone then
    reads a 6 Hz cushion at 5.3 Hz."""
    w = 2 * math.pi * values["f_cushion_hz"]
    r_m, tau = float(values.get("relaxing_share", 0.0)), float(values.get("relaxation_time_s", 0.3))
    w_f = math.sqrt(rate_at_rest)
    for _ in range(60):
        wt2 = (w_f * tau) ** 2
        w_f = math.sqrt(rate_at_rest + r_m * w * w * wt2 / (1.0 + wt2))
    return w_f / (2 * math.pi)


def read_shape(values: dict, baseline: dict, context: dict) -> ShapeReading:
    """The fitted cushion as a place and a shape class with numbers.

    ``context``: ``seat_acc_max_m_s2`` (the largest |seat acceleration| of the records [m/s^2]: the
    payload's acceleration the cushion's spring carries at its largest deflection; where absent,
    ``shapes.context.acceleration_scale`` estimates it from the travel and speed ranges). Numbers (SI):
    ``payload_share``, ``payload_mass_kg``, ``f_rest_hz`` (the cushion mode's frequency at small
    amplitude: on the tangent at rest, the relaxing branch's storage stiffness at that frequency added),
    ``compression_max_m`` / ``extension_max_m`` (the deflections read), ``rate_ratio_compression`` /
    ``rate_ratio_extension`` (the tangent rate there over the rate at rest), ``knot_m``,
    ``slip_force_N`` / ``slip_stroke_m`` (the slipping element's force at its slip and its stroke),
    ``loop_share`` / ``spring_share`` (that force, and the spring's departure from its rate at rest at
    the largest compression, over the payload's load m_p x the acceleration read)."""
    acc = acceleration_scale(context)
    # the backbone, loading from rest: the spring plus the slipping element, whose smoothed slip gives
    # z_h = d_h tanh(u / d_h) from rest (``pivots.slip_rate``); its tangent at rest holds the element's
    # spring, which the records see below its slip
    w = 2 * math.pi * values["f_cushion_hz"]
    d_h = float(values.get("slip_stroke_m", 10e-3))
    r_h = float(values.get("slipping_share", 0.0))
    law = lambda u: _spring_np(u, values)[0] + w * w * r_h * d_h * math.tanh(u / d_h)  # noqa: E731
    u_c = deflection_carrying(acc, law, -1.0)
    u_e = deflection_carrying(acc, law, 1.0)
    eps = 1e-7
    rate = lambda u: (law(u + eps) - law(u - eps)) / (2 * eps)  # noqa: E731
    at_rest = rate(0.0)
    r_c, r_e = rate(-u_c) / at_rest, rate(u_e) / at_rest
    m_p = baseline.get("m", 65.0) * values["cushion_share"]
    u = np.linspace(-u_c, u_e, 81)
    force = m_p * np.array([law(x) for x in u])
    f_rest = small_amplitude_frequency(at_rest, values)
    numbers = {
        "payload_share": float(values["cushion_share"]),
        "payload_mass_kg": m_p,
        "f_rest_hz": f_rest,
        "compression_max_m": u_c,
        "extension_max_m": u_e,
        "rate_ratio_compression": r_c,
        "rate_ratio_extension": r_e,
        "knot_m": float(values["cushion_knot_m"]),
        "relaxing_share": float(values.get("relaxing_share", 0.0)),
        "relaxation_time_s": float(values.get("relaxation_time_s", 0.3)),
        "f_relaxation_hz": 1.0 / (2 * math.pi * float(values.get("relaxation_time_s", 0.3))),
    }
    slip_force = m_p * w * w * r_h * d_h
    load = m_p * acc
    numbers["slip_force_N"] = slip_force
    numbers["slip_stroke_m"] = d_h
    numbers["loop_share"] = slip_force / load if d_h < u_c else 0.0  # an element that never slips is a spring
    numbers["spring_share"] = abs(float(_spring_np(-u_c, values)[0]) + w * w * u_c) * m_p / load
    looped = numbers["loop_share"] >= NONLINEAR_SHARE
    head = f"{values['cushion_share']:.0%} of the mass ({m_p:.3g} kg) rides on a cushion of {f_rest:.3g} Hz at rest"
    if values["cushion_share"] < MIN_SHARE:
        shape, tail = "linear", "too little to see"
    elif looped and (r_c < RATE_CHANGE or numbers["loop_share"] >= numbers["spring_share"]):
        shape = "hysteretic"
        tail = (
            f"whose foam slips at {slip_force:.3g} N over {mm(d_h)} ({numbers['loop_share']:.0%} of its load: "
            f"a loop per cycle whatever the frequency), rate x{r_c:.2g} by {mm(u_c)} of compression"
        )
    elif r_c >= RATE_CHANGE:
        shape, tail = "hardening", f"that stiffens {r_c:.2g}x by {mm(u_c)} of compression"
    else:
        shape, tail = "frequency_dependent", f"linear to {mm(u_c)} of compression (rate x{r_c:.2g}): a cushion mode"
    none = "no cushion (the baseline's payload is rigid)"
    curves = (
        Curve("deflection", "m", tuple(map(float, u)), tuple(map(float, force)), (0.0,) * u.size, reference=none),
    )
    if slip_force > 0.0:
        xs, loop = loop_force(np.array([0.0, -u_c, u_e, -u_c]), np.array([slip_force]), np.array([d_h]), LOOP_STEPS)
        spring_at = m_p * _spring_np(xs, values)
        loop = tuple(map(float, spring_at + loop))
        curves += (Curve("stroke", "m", tuple(map(float, xs)), loop, (0.0,) * xs.size, reference=none),)
    if r_e >= RATE_CHANGE or r_e <= 1.0 / RATE_CHANGE:
        tail += f"; on extension its rate is x{r_e:.2g} by {mm(u_e)}"
    if numbers["relaxing_share"] >= RELAXING_SHARE and shape != "linear":
        tail += (
            f"; it relaxes: its rate rises x{1.0 + numbers['relaxing_share']:.2g} above "
            f"{numbers['f_relaxation_hz']:.2g} Hz (a viscoelastic foam)"
        )
    return ShapeReading("cushion", shape, f"{head}, {tail}", curves, numbers)


def from_payload_compliance(values: dict, baseline: dict) -> dict:
    """This shape's values nearest ``payload_compliance``'s fitted ``values``: its share, frequency and
    damping, on the linear spring (exactly that effect where it does not harden nor lift off)."""
    return {
        "cushion_share": values["payload_fraction"],
        "f_cushion_hz": values["f_payload_hz"],
        "zeta_cushion": values["zeta_payload"],
    }


LIBRARY_FORMS = {"payload_compliance": from_payload_compliance}  # the library effects this shape holds


EFFECT = Effect(
    NAME,
    "form-free cushion: a payload share on a spring of fitted shape, a damper, a relaxing and a slipping element",
    PARAMETERS,
    ("cushion_rel_m", "cushion_rel_vel_m_s", "cushion_relaxing_m", "cushion_slipping_m"),
    "pan",
    hook,
    __name__,
    fastest_rate,
    regime_hint="around and above the cushion frequency",
    place="cushion",
    read_shape=read_shape,
)

__all__ = ["EFFECT", "deflection_carrying", "hinge", "read_shape", "spring"]
