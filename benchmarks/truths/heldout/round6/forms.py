"""Held-out truth forms, round 6 (issue 31): eight literature laws written AFTER the code freeze
recorded in ``FROZEN_AT`` (0a59613), from the papers and handbooks cited in each docstring, without
reading tuner's effect, shape or diagnosis modules (only the spellings of ``PLACES`` and ``SHAPES``).
None is the law of a round-1 to round-5 form (spent) or of a development form (``truths.forms*``:
read by class name and first docstring line only).

    form                          place         shapes                                  slot      baselines
    torsion_bar_crank_spring      main_spring   hardening, asymmetric                   force     seat, seat_linear
    bypass_groove_damper          damper        hardening, knee                         viscous   seat_linear
    biviscous_mr_damper           damper        hysteretic, knee                        viscous   seat_linear
    carreau_silicone_mount        damper_mount  frequency_dependent, softening          viscous   seat_linear
    softening_occupant            cushion       frequency_dependent, softening          pan       seat, seat_linear
    mooney_rivlin_riser           frame         frequency_dependent, asymmetric,        base      seat, seat_linear
                                                hardening
    rocking_base_frame            frame         frequency_dependent                     base      seat, seat_linear
    bliman_sorine_pivot_friction  pivots        stick_slip, hysteretic                  friction  seat, seat_linear

Conventions as in ``truths.formbase`` / ``truths.seat_ode``: x > 0 rebound (pan above its static
position), forces added to F_sus are positive when they push the pan down, SI units throughout.
``HELD_OUT_FORMS`` are the classes, ``HELD_OUT_PLAN`` the cases (``truths.cases._entry``); the
comments on the plan give the noise-free RMS change of seat_acc on the holdout records (highway 65 /
gravel 60 km/h, 20 s, reference baseline; ``truths.survey.entry_changes``), measured on the truth alone
before the run (never with tuner's diagnosis).
"""

from __future__ import annotations

import math

from ...cases import _entry
from ...formbase import G_M_S2, Form, lin, softplus
from ...seat_ode import FRICTION_WIDTH_M_S

TWO_PI = 2.0 * math.pi
FRICTION_EXPECTED = {"seat": "stiction", "seat_linear": "coulomb_friction"}


def _saturate(z: float, limit: float, width: float) -> float:
    """z clipped to [-limit, limit], the two corners smoothed by softplus over ``width``."""
    return width * (softplus((z + limit) / width) - softplus((z - limit) / width)) - limit


# --- main spring -------------------------------------------------------------------------------


class TorsionBarCrankSpring(Form):
    """The linear part of the main spring (K_s1 x and the static load m g) carried instead by a
    torsion bar that lifts the pan through a crank: the bar (torsional rate k_t [N m/rad]) is fixed at
    one end and turns a crank arm of radius R [m] at the other, whose tip carries the pan through a
    roller (or a short vertical link) so that the pan height is x = R (sin theta - sin theta_s), theta
    the arm's angle above the horizontal (negative: below it), theta_s < 0 its static angle. The bar
    is pre-twisted to carry the load and unwinds as the pan rises: T = T_s - k_t (theta - theta_s),
    and lifts the pan with F_up = T / (R cos theta) [N] (virtual work: F dx = T dtheta,
    dx = R cos theta dtheta), so the motion ratio dtheta / dx = 1 / (R cos theta) changes with the
    travel and the tangent rate -dF_up/dx = k_t / (R cos theta)^2 - T sin theta / (R^2 cos^3 theta)
    rises steeply as the arm swings down towards its bottom dead centre (theta -> -90 deg, in
    compression) and falls into rebound, where the arm nears the horizontal. Sizing: F_up(0) = m g and
    -dF_up/dx(0) = K_s1 (T_s = m g R cos theta_s,
    k_t = (K_s1 + T_s sin theta_s / (R^2 cos^3 theta_s)) R^2 cos^2 theta_s). The element returns
    m g - F_up - K_s1 x (001's cubic term K_s3 x^3 stays). Beyond |sin theta| = 0.97 the lift is
    continued linearly (numerical guard, ours: 40 mm of compression at the strong end).
    At R = 80 mm, theta_s = -25 deg the rate is 4.3, 2.1, 1.36, 1.0, 0.81, 0.71, 0.66 x K_s1 at
    x = -30, -20, -10, 0, +10, +20, +30 mm; at theta_s = -10 deg 2.0, 1.46, 1.16, 1.0, 0.92, 0.89,
    0.93 x. On seat_linear k_t = 84 N m/rad at theta_s = -25 deg (an 8 mm bar 0.4 m long, G = 79 GPa,
    pre-twisted by 32 deg under the static load; about 440 MPa of shear, within a spring steel's
    range).

    Sources: the torsion-bar spring's rate k_t = G pi d^4 / (32 L) and its installation through a
    lever arm, J. Reimpell, H. Stoll and J. W. Betzler (2001), "The Automotive Chassis: Engineering
    Principles", 2nd ed., Butterworth-Heinemann (springing, torsion bars; section not checked); the
    motion (installation) ratio of a spring worked through a linkage and the resulting wheel rate,
    J. C. Dixon (2009), "Suspension Geometry and Computation", Wiley (chapter not checked); torsion-bar
    seat suspensions (a crank and roller under the pan) are an industrial design, no paper checked
    for their geometry: R and theta_s are ours. R = 80 mm; theta_s = -10 -> -28 deg.
    Not a development law: the dev main springs (variable-pitch coil, polytropic air spring) and the
    earlier rounds' (bilinear stop, rolling lobe, dual chamber, leaf, Belleville stack, tender coil,
    Gent bump, quasi-zero-stiffness, scissor tension spring) are coil, gas, disc or rubber laws, or a
    linear spring through the scissor's lever H / b (a rate k_h (H / b)^2 - T l^2 / b^3 in the arm
    angle of a symmetric cross, softer into compression); here a torque law through a single crank,
    F = T / (R cos theta), whose lever arm R cos theta shortens towards the bottom dead centre
    (1 / cos^3 growth of the rate into compression), no slack and no scissor. Off: R = inf."""

    name, family, expected = "torsion_bar_crank_spring", "cubic_stiffness", "cubic_stiffness"
    also_acceptable = ("asymmetric_stiffness", "end_stop")
    place, shapes = "main_spring", ("hardening", "asymmetric")
    slot = "force"
    units = {"crank_m": "m", "theta_s_deg": "deg"}
    RANGES = {"crank_m": 0.08, "theta_s_deg": (-10.0, -28.0)}
    OFF = {"crank_m": math.inf}
    S_MAX = 0.97

    def setup(self, crank_m, theta_s_deg):
        self.off = math.isinf(crank_m)
        if self.off:
            return
        m, k1 = self.baseline_params["m"], self.baseline_params["K_s1"]
        self.r, self.ths = crank_m, math.radians(theta_s_deg)
        c, sn = math.cos(self.ths), math.sin(self.ths)
        self.ts = m * G_M_S2 * crank_m * c
        self.kt = (k1 + self.ts * sn / (crank_m**2 * c**3)) * crank_m**2 * c**2
        if not self.kt > 0.0:
            raise ValueError("torsion bar crank: the static angle leaves no torsional rate")
        self.mg, self.k1 = m * G_M_S2, k1
        dx = 1e-7
        self.x_lo = crank_m * (-self.S_MAX - sn)
        self.x_hi = crank_m * (self.S_MAX - sn)
        self.f_lo, self.f_hi = self._lift_raw(self.x_lo), self._lift_raw(self.x_hi)
        self.k_lo = (self._lift_raw(self.x_lo + dx) - self.f_lo) / dx
        self.k_hi = (self.f_hi - self._lift_raw(self.x_hi - dx)) / dx

    def _lift_raw(self, x):
        th = math.asin(math.sin(self.ths) + x / self.r)
        return (self.ts - self.kt * (th - self.ths)) / (self.r * math.cos(th))

    def force(self, x, v, y, dy):
        if self.off:
            return 0.0
        if x < self.x_lo:
            f_up = self.f_lo + self.k_lo * (x - self.x_lo)
        elif x > self.x_hi:
            f_up = self.f_hi + self.k_hi * (x - self.x_hi)
        else:
            f_up = self._lift_raw(x)
        return self.mg - f_up - self.k1 * x


# --- damper ------------------------------------------------------------------------------------


class BypassGrooveDamper(Form):
    """seat_linear's damper C_s made position-sensitive by bypass grooves in its pressure tube: over a
    band of the stroke about the static ride position (|x| < L_g / 2) the piston's seal passes shallow
    axial grooves cut in the tube wall, through which oil bypasses the piston valve; outside the band
    the seal closes on plain tube and all the flow goes through the valve. The groove is a narrow slot,
    its flow laminar (Q_g = w h^3 dp / (12 mu l): conductance G_g), in parallel with the valve's
    (G_v, linear: C_s = A_p^2 / G_v), so F = A_p^2 v / (G_v + G_g a(x)) = C_s v / (1 + r a(x)) [N],
    r = G_g / G_v, a(x) the groove's open fraction, 1 inside the band and 0 outside, its ends tapered
    over w_t (a(x) = (tanh((x + L_g / 2) / w_t) - tanh((x - L_g / 2) / w_t)) / 2, ours). So the seat
    is softly damped for the small strokes about its ride position and firmly once a stroke leaves the
    band: the force-velocity slope depends on where the piston is, not on the velocity, and a
    record's force grows faster than its velocity as the strokes lengthen (amplitude-hardening with a
    knee at the groove ends). L_g = 16 mm (+-8 mm: the highway's strokes stay inside
    the band, most of the gravel's leave it), w_t = 2 mm; r = 0.6 -> 1.5 (the damping inside the band
    62 % -> 40 % of C_s).

    Sources: position-dependent (displacement-sensitive) dampers with bypass grooves or holes,
    J. C. Dixon (2007), "The Shock Absorber Handbook", 2nd ed., Wiley (position-dependent damping;
    chapter not checked); C.-T. Lee and B.-Y. Moon (2005), "Study of the simulation model of a
    displacement-sensitive shock absorber of a vehicle by considering the fluid force", Proc. IMechE
    Part D: J. Automobile Engineering 219(8), 965-975 (a bypass groove switching the damping over a
    band of the stroke; their valve model is orifice-type, ours linear, and their dimensions not
    checked); the laminar slot flow, any fluid-power text (e.g. H. E. Merritt (1967), "Hydraulic
    Control Systems", Wiley).
    Not a development law: every dev and earlier rounds' damper is a function of the velocity (power
    law, tanh, orifice, blowoff, check valve, Herschel-Bulkley, cavitation, eddy current, rectified
    generator), of the velocity and an internal state (Spencer's Bouc-Wen, an inerter's flywheel), of
    the velocity times a motion ratio that is the same both ways and grows away from a centre (toggle
    linkage: the force's lever), or switched by the sign of x v (balance logic); here the damping
    coefficient itself falls inside a band of the travel and is restored outside it, whatever the
    direction. Off: r = 0 (F = C_s v)."""

    name, family, expected = "bypass_groove_damper", "digressive_damping", "digressive_damping"
    also_acceptable = ("end_stop", "asymmetric_damping", "hysteresis")
    place, shapes = "damper", ("hardening", "knee")
    baselines = ("seat_linear",)
    slot = "viscous"
    units = {"bypass_ratio": "-", "band_m": "m", "taper_m": "m"}
    RANGES = {"bypass_ratio": (0.6, 1.5), "band_m": 0.016, "taper_m": 0.002}
    OFF = {"bypass_ratio": 0.0}

    def setup(self, bypass_ratio, band_m, taper_m):
        self.cs = self.baseline_params["C_s"]
        self.rg, self.half, self.wt = bypass_ratio, 0.5 * band_m, taper_m

    def viscous(self, v, y, dy):
        if self.rg == 0.0:
            return self.cs * v
        x = y[0]
        a = 0.5 * (math.tanh((x + self.half) / self.wt) - math.tanh((x - self.half) / self.wt))
        return self.cs * v / (1.0 + self.rg * a)


class BiviscousMRDamper(Form):
    """seat_linear's damper C_s replaced by a magnetorheological damper at a fixed coil current, in
    Wereley, Pang and Kamath's nonlinear hysteretic biviscous form: a pre-yield viscous line of slope
    c_pr (the fluid not yet flowing through the activated gap) offset by the hysteresis velocity v_0,
    bounded by the two post-yield lines c_po v +- F_y:
    F = c_po v + clip(c_pr (v - v_h) - c_po v, -F_y, F_y), v_h = +v_0 while the velocity rises and
    -v_0 while it falls (their two branches; the intersections with the post-yield lines are their
    yield velocities v_1, v_2). The sign of the acceleration is read from a velocity lagged by
    tau = 5 ms, v_h = v_0 tanh((v - v_lag) / 1 mm/s), and the clip's corners are smoothed over 1 N
    (ours). The force-velocity plot is a parallelogram-like loop (steep and offset about v = 0, then the
    shallow post-yield lines): a yield knee with hysteresis. State v_lag [m/s].

    Sources: N. M. Wereley, L. Pang and G. M. Kamath (1998), "Idealized hysteresis modeling of
    electrorheological and magnetorheological dampers", J. Intelligent Material Systems and
    Structures 9(8), 642-649 (the hysteretic biviscous model, its four parameters c_pr, c_po, F_y,
    v_0; their fitted values not used); the non-hysteretic biviscous model of R. Stanway,
    J. L. Sproston and A. K. El-Wahed (1996), "Applications of electro-rheological fluids in vibration
    control: a survey", Smart Materials and Structures 5(4), 464-482 (not checked); MR seat
    suspensions, e.g. S.-B. Choi, M.-H. Nam and B.-K. Lee (2000), "Vibration control of a MR seat
    damper for commercial vehicles", J. Intelligent Material Systems and Structures 11(12), 936-944
    (not checked). c_po = 0.5 C_s (the field-off viscous part and the post-yield slope), c_pr = 5 C_s,
    v_0 = 4 mm/s; F_y = 25 -> 70 N (the yield force set by the current: from about the damper's RMS
    force on the highway, ~27 N, to well above it; a fraction of its force on gravel).
    Not a development law: the dev and earlier dampers have no yield with an offset pre-yield line;
    round 1's Spencer MR damper is a Bouc-Wen state through a spring and two dashpots (smooth loop,
    rounded yield), round 3's Herschel-Bulkley is a yield plus a power law with no hysteresis; the
    balance-logic damper switches its slope by the sign of x v; here a piecewise-linear loop switched
    by the sign of the acceleration. Off: F_y = 0, c_pr = c_po = C_s, v_0 = 0 (F = C_s v)."""

    name, family, expected = "biviscous_mr_damper", "hysteresis", "hysteresis"
    also_acceptable = ("coulomb_friction", "digressive_damping", "stiction")
    place, shapes = "damper", ("hysteretic", "knee")
    baselines = ("seat_linear",)
    slot = "viscous"
    state_scales = (0.1,)
    units = {
        "F_y_N": "N",
        "post_ratio": "-",
        "pre_ratio": "-",
        "v_0_m_s": "m/s",
        "lag_s": "s",
        "sign_width_m_s": "m/s",
        "corner_N": "N",
    }
    RANGES = {
        "F_y_N": (25.0, 70.0),
        "post_ratio": 0.5,
        "pre_ratio": 5.0,
        "v_0_m_s": 4e-3,
        "lag_s": 5e-3,
        "sign_width_m_s": 1e-3,
        "corner_N": 1.0,
    }
    OFF = {"F_y_N": 0.0, "post_ratio": 1.0, "pre_ratio": 1.0, "v_0_m_s": 0.0}

    def setup(self, F_y_N, post_ratio, pre_ratio, v_0_m_s, lag_s, sign_width_m_s, corner_N):
        self.cs = self.baseline_params["C_s"]
        self.off = F_y_N == 0.0 and post_ratio == 1.0 and pre_ratio == 1.0 and v_0_m_s == 0.0
        self.fy, self.cpo, self.cpr = F_y_N, post_ratio * self.cs, pre_ratio * self.cs
        self.v0, self.tau, self.ws, self.wc = v_0_m_s, lag_s, sign_width_m_s, corner_N

    def viscous(self, v, y, dy):
        i = self.at
        if self.off:
            dy[i] = 0.0
            return self.cs * v
        v_lag = y[i]
        dy[i] = (v - v_lag) / self.tau
        v_h = self.v0 * math.tanh((v - v_lag) / self.ws)
        return self.cpo * v + _saturate(self.cpr * (v - v_h) - self.cpo * v, self.fy, self.wc)


# --- damper mount ------------------------------------------------------------------------------


class CarreauSiliconeMount(Form):
    """seat_linear's damper C_s on a viscous-damped mount: a rubber ring (rate k_m) in parallel with a
    silicone-oil shear film (a sleeve on the damper's eye sliding in a housing filled with high-
    viscosity polydimethylsiloxane), whose oil thins with the shear rate after Carreau's law,
    eta(gamma') = eta_0 (1 + (lambda gamma')^2)^((n - 1) / 2). With the film's area and gap folded
    into c_0 = A eta_0 / h and v_c = h / lambda (the mount velocity at which the oil starts to thin), the
    film's force is F_v(y') = c_0 y' (1 + (y' / v_c)^2)^((n - 1) / 2) [N] (monotone for n > 0). The
    damper force passes through the mount: C_s (v - y') = k_m y + F_v(y') (solved for y' by Newton's
    method each step). Small, slow mount motions see the thick oil (the mount nearly locked, stiffer
    than its rubber), fast ones see the thinned oil and the bare rubber: a compliance that grows with
    the mount's velocity, i.e. with the amplitude and frequency of the damper force. State y [m]
    (mount deflection, y > 0 when the damper pulls).

    Sources: P. J. Carreau (1972), "Rheological equations from molecular network theories",
    Trans. Society of Rheology 16(1), 99-127 (the viscosity law); the shear thinning of PDMS silicone
    fluids of 10^4 - 10^5 cSt above shear rates of order 10 1/s, e.g. the viscous dampers of
    vibration isolation, C. M. Harris and A. G. Piersol (eds., 2002), "Harris' Shock and Vibration
    Handbook", 5th ed., McGraw-Hill (viscous damping fluids; chapter and values not checked).
    k_m = 120 -> 35 kN/m (geometric), c_0 = 2.5 C_s, v_c = 5 mm/s, n = 0.35 (ours, not fitted to an
    oil's data).
    Not a development law: the dev mounts (Jeffreys: a linear Kelvin ring; progressive Maxwell:
    stiffening) and the earlier rounds' (fractional, hydraulic bushing: linear; slotted link: a gap;
    Payne, Berg, Bergstroem-Boyce: softening by an amplitude state, a friction element or a
    stress-activated flow; grommet: piecewise-linear elastic; pinched bush: Bouc-Wen) have no
    viscous element whose coefficient falls with its own rate; here a Kelvin mount whose dashpot
    shear-thins (a generalised-Newtonian fluid), elastic part linear. Off: k_m = inf (a rigid mount,
    F = C_s v)."""

    name, family, expected = "carreau_silicone_mount", "bushing_compliance", "bushing_compliance"
    also_acceptable = ("digressive_damping", "hysteresis")
    place, shapes = "damper_mount", ("frequency_dependent", "softening")
    baselines = ("seat_linear",)
    slot = "viscous"
    state_scales = (1e-4,)
    units = {"k_m_N_per_m": "N/m", "c_0_ratio": "-", "v_c_m_s": "m/s", "n_index": "-"}
    RANGES = {
        "k_m_N_per_m": ("geo", 120e3, 35e3),
        "c_0_ratio": 2.5,
        "v_c_m_s": 5e-3,
        "n_index": 0.35,
    }
    OFF = {"k_m_N_per_m": math.inf}

    def setup(self, k_m_N_per_m, c_0_ratio, v_c_m_s, n_index):
        self.cs = self.baseline_params["C_s"]
        self.rigid = math.isinf(k_m_N_per_m)
        if self.rigid:
            return
        self.km, self.c0, self.vc, self.ex = k_m_N_per_m, c_0_ratio * self.cs, v_c_m_s, 0.5 * (n_index - 1.0)
        self.n = n_index

    def _film(self, r):
        q = r / self.vc
        b = 1.0 + q * q
        f = self.c0 * r * b**self.ex
        df = self.c0 * b ** (self.ex - 1.0) * (1.0 + self.n * q * q)
        return f, df

    def viscous(self, v, y, dy):
        i = self.at
        if self.rigid:
            dy[i] = 0.0
            return self.cs * v
        rhs = self.cs * v - self.km * y[i]
        r = rhs / (self.cs + self.c0)
        for _ in range(40):
            f, df = self._film(r)
            step = (self.cs * r + f - rhs) / (self.cs + df)
            r -= step
            if abs(step) <= 1e-12 + 1e-10 * abs(r):
                break
        dy[i] = r
        return self.cs * (v - r)


# --- cushion -----------------------------------------------------------------------------------


class SofteningOccupant(Form):
    """The occupant's moving body (mass m_b) on the pan through a softening tissue-and-cushion spring:
    the seated body's principal resonance falls as the vibration grows (about 5.5 Hz at low
    magnitudes to 4-4.5 Hz at a few m/s^2, the biodynamic non-linearity measured in apparent mass and
    seat-to-head transmissibility). One body mass, m_b u'' = -(F_e(u) + c_b u') - m_b a_p,
    (m - m_b) a_p = -F_sus + F_e(u) + c_b u' (u the body relative to the pan [m], about its static
    sag), with F_e(u) = k_0 u_0 asinh(u / u_0): tangent rate k_0 / sqrt(1 + (u / u_0)^2), k_0 from
    f_0 = 5.5 Hz, u_0 = 1.5 mm (the rate falls to 71 % at 1.5 mm, 45 % at 3 mm of relative motion;
    ours: the published models are fitted per magnitude, not as one law), c_b from zeta = 0.35 of k_0.
    States u [m], u' [m/s].

    Sources: N. J. Mansfield and M. J. Griffin (2000), "Non-linearities in apparent mass and
    transmissibility during exposure to whole-body vertical vibration", J. Biomechanics 33(8), 933-941
    (the resonance falling with the magnitude; their numbers not checked); Y. Matsumoto and
    M. J. Griffin (2002), "Non-linear characteristics in the dynamic responses of seated subjects
    exposed to vertical whole-body vibration", J. Biomechanical Engineering 124(5), 527-532 (models
    fitted at each magnitude, a softening stiffness; not checked); the one-mass apparent-mass model of
    L. Wei and M. J. Griffin (1998), "Mathematical models for the apparent mass of the seated human
    body exposed to vertical vibration", J. Sound and Vibration 212(5), 855-874. m_b = 15 -> 32 kg
    (geometric: the share of the body that moves on the pan).
    Not a development law: the dev cushions (Zener, Kelvin-Voigt, nonlinear hardening foam) and the
    earlier rounds' (exponential, Gibson-Ashby, QLV power law, Sherwood-Frost, Mullins, Storakers:
    stiffening foams; two-mass occupant: linear) stiffen with the compression or are linear; here the
    body's spring softens symmetrically with its relative motion, about its static sag, bilateral
    (no lift-off: the body's tissue, not a contact). Off: m_b = 0."""

    name, family, expected = "softening_occupant", "payload_compliance", "payload_compliance"
    also_acceptable = ("frame_mode", "bushing_compliance")
    place, shapes = "cushion", ("frequency_dependent", "softening")
    slot = "pan"
    state_scales = (1e-3, 0.05)
    units = {"m_body_kg": "kg", "f_0_hz": "Hz", "u_0_m": "m", "zeta": "-"}
    RANGES = {"m_body_kg": ("geo", 15.0, 32.0), "f_0_hz": 5.5, "u_0_m": 1.5e-3, "zeta": 0.35}
    OFF = {"m_body_kg": 0.0}

    def setup(self, m_body_kg, f_0_hz, u_0_m, zeta):
        self.mb = m_body_kg
        if m_body_kg <= 0.0:
            return
        self.k0 = m_body_kg * (TWO_PI * f_0_hz) ** 2
        self.u0 = u_0_m
        self.cb = 2.0 * zeta * math.sqrt(self.k0 * m_body_kg)
        self.m_rest = self.baseline_params["m"] - m_body_kg

    def pan(self, f_sus, y, dy):
        i = self.at
        if self.mb <= 0.0:
            dy[i] = dy[i + 1] = 0.0
            return -f_sus / self.baseline_params["m"]
        f_b = self.k0 * self.u0 * math.asinh(y[i] / self.u0) + self.cb * y[i + 1]
        a_p = (-f_sus + f_b) / self.m_rest
        dy[i] = y[i + 1]
        dy[i + 1] = -f_b / self.mb - a_p
        return a_p


# --- frame -------------------------------------------------------------------------------------


class MooneyRivlinRiser(Form):
    """The suspension's base frame (mass m_f) on rubber isolation pads between it and the cab floor
    (bonded rubber blocks of height H in compression under the static load of the seat, the occupant
    and the frame), the rubber hyperelastic after Mooney and Rivlin: in uniaxial compression of an
    incompressible block (stretch lambda = 1 - c / H, c the compression [m]) the nominal stress is
    P = 2 (lambda - lambda^-2) (C_10 + C_01 / lambda), so the pads push the frame up with
    F_p(c) = S (lambda^-2 - lambda) (1 + kappa / lambda) [N], kappa = C_01 / C_10, S (the area times
    2 C_10) set by the static load: F_p(c_s) = (m + m_f) g at the static strain eps_s = c_s / H. The
    frame top r [m] (relative to the floor): c = c_s - r; m_f r'' = F_sus - (F_p(c_s) - F_p(c)) - c_f r'
    - m_f q''; the suspension base accelerates at q'' + r''. The pads stiffen into compression and
    soften as they unload (their tangent rate at eps_s = 0.2 rises by about 20 % per 5 % of extra
    strain and falls by about 15 % per 5 % less), so the frame's mode is stiffer on its downward
    half-cycles. Below lambda = 0.4 the force is continued linearly (numerical guard, ours). c_f = 2 zeta sqrt(k_s m_f), zeta = 0.08 (rubber),
    k_s the static tangent rate. States r [m], r' [m/s].

    Sources: M. Mooney (1940), "A theory of large elastic deformation", J. Applied Physics 11(9),
    582-592; R. S. Rivlin (1948), "Large elastic deformations of isotropic materials. IV. Further
    developments of the general theory", Phil. Trans. Royal Society of London A 241(835), 379-397 (the
    strain energy W = C_10 (I_1 - 3) + C_01 (I_2 - 3) and its uniaxial stress, derived here); rubber
    blocks as isolators, A. N. Gent (ed., 2012), "Engineering with Rubber", 3rd ed., Hanser (springs
    in compression; chapter not checked; bonded blocks of low shape factor are treated here as in
    free uniaxial compression, ours). m_f = 10 kg, eps_s = 0.2, kappa = 0.25; H = 25 -> 55 mm
    (geometric: taller pads, softer; the static rate 200 -> 90 kN/m on 001's seat, the frame mode
    about 22 -> 15 Hz).
    Not a development law: the dev frames (cantilever mode, two-mass riser) are linear; round 1's riser
    stiffens symmetrically (Duffing), round 3's bolted joint softens by microslip with loops, round 4's
    crooked column softens towards a buckling load, round 5's breathing crack is bilinear with its kink
    at the static position; here a smooth hyperelastic pad law about a static preload (no loop, no
    kink, the rate a rational function of the stretch). Off: m_f = 0 (a rigid frame)."""

    name, family, expected = "mooney_rivlin_riser", "frame_mode", "frame_mode"
    also_acceptable = ("payload_compliance", "asymmetric_stiffness", "cubic_stiffness")
    place, shapes = "frame", ("frequency_dependent", "asymmetric", "hardening")
    slot = "base"
    state_scales = (1e-4, 0.01)
    units = {"m_f_kg": "kg", "height_m": "m", "eps_static": "-", "kappa": "-", "zeta": "-"}
    RANGES = {
        "m_f_kg": 10.0,
        "height_m": ("geo", 0.025, 0.055),
        "eps_static": 0.2,
        "kappa": 0.25,
        "zeta": 0.08,
    }
    OFF = {"m_f_kg": 0.0}
    LAMBDA_MIN = 0.4

    def setup(self, m_f_kg, height_m, eps_static, kappa, zeta):
        self.mf = m_f_kg
        if m_f_kg <= 0.0:
            return
        self.h, self.kappa, self.cs = height_m, kappa, eps_static * height_m
        self.scale = 1.0
        p_s = (self.baseline_params["m"] + m_f_kg) * G_M_S2
        self.scale = p_s / self._pad(self.cs)
        self.p_s = p_s
        dc = 1e-7
        self.k_s = (self._pad(self.cs + dc) - self._pad(self.cs - dc)) / (2.0 * dc)
        self.cf = 2.0 * zeta * math.sqrt(self.k_s * m_f_kg)

    def _shape(self, lam):
        return (lam**-2 - lam) * (1.0 + self.kappa / lam)

    def _pad(self, c):
        lam = 1.0 - c / self.h
        if lam >= self.LAMBDA_MIN:
            return self.scale * self._shape(lam)
        l0, dl = self.LAMBDA_MIN, 1e-7
        slope = (self._shape(l0 - dl) - self._shape(l0 + dl)) / (2.0 * dl)
        return self.scale * (self._shape(l0) + slope * (l0 - lam))

    def base(self, qdd, f_sus, y, dy):
        i = self.at
        if self.mf <= 0.0:
            dy[i] = dy[i + 1] = 0.0
            return qdd, 0.0
        r, dr = y[i], y[i + 1]
        f_r = self.p_s - self._pad(self.cs - r)
        a_b = (f_sus - f_r - self.cf * dr) / self.mf
        dy[i] = dr
        dy[i + 1] = a_b - qdd
        return a_b, r


class RockingBaseFrame(Form):
    """The suspension's base plate (mass m_f, radius of gyration rho about its centre of mass) on a front
    and a rear pair of rubber mounts (rate k each pair, loss c), 2 l apart, with the suspension's load
    point an offset e ahead of the mounts' centre (the scissor's feet sit ahead of the riser, as on a
    seat base that overhangs its mounting pattern): the plate heaves (z) and pitches (theta), and the
    load point moves r = z + e theta. Mount deflections d_f = z + l theta, d_r = z - l theta;
    m_f (q'' + z'') = F_sus - k (d_f + d_r) - c (d_f' + d_r'),
    m_f rho^2 theta'' = e F_sus - l (k d_f + c d_f') + l (k d_r + c d_r');
    the suspension base accelerates at q'' + z'' + e theta''. Two modes of the plate both load the
    suspension, heave at sqrt(2 k / m_f) and pitch at sqrt(2 k l^2 / (m_f rho^2)), the pitch one the
    lower (l < rho) and the more strongly driven (its share of the load-point compliance
    (e / l)^2 against 1 for heave): a two-resonance, eccentrically driven base. Linear.
    c = 2 zeta sqrt(k m_f / 2), zeta = 0.06. States z, z', theta, theta' ([m], [m/s], [rad], [rad/s]).

    Sources: the coupled translational and rotational modes of a rigid body on resilient mounts and
    their decoupling when the load acts at the elastic centre, C. E. Crede (1951), "Vibration and
    Shock Isolation", Wiley (chapter not checked), and the isolator-system chapters of C. M. Harris
    and A. G. Piersol (eds., 2002), "Harris' Shock and Vibration Handbook", 5th ed., McGraw-Hill (not
    checked); here reduced to the vertical plane with symmetric mounts and an eccentric load (ours).
    m_f = 14 kg, rho = 0.12 m, l = 0.07 m, e = 0.10 m; k = 220 -> 110 kN/m (geometric: heave 28 ->
    20 Hz, pitch 16.5 -> 11.6 Hz).
    Not a development law: the dev frames are a cantilever's bending mode (one mode in series) and a
    two-mass riser (two masses stacked in series: the upper mode on the lower); the earlier rounds'
    frames are single modes with a nonlinear spring (Duffing riser, microslip joint, crooked column,
    breathing crack); here one rigid body with two degrees of freedom whose rotation the load point's
    offset couples in, two parallel modes at the load point. Off: m_f = 0 (a rigid frame)."""

    name, family, expected = "rocking_base_frame", "frame_mode", "frame_mode"
    also_acceptable = ("payload_compliance", "bushing_compliance")
    place, shapes = "frame", ("frequency_dependent",)
    slot = "base"
    state_scales = (1e-4, 0.01, 1e-3, 0.1)
    units = {
        "m_f_kg": "kg",
        "k_pair_N_per_m": "N/m",
        "gyration_m": "m",
        "half_span_m": "m",
        "offset_m": "m",
        "zeta": "-",
    }
    RANGES = {
        "m_f_kg": 14.0,
        "k_pair_N_per_m": ("geo", 220e3, 110e3),
        "gyration_m": 0.12,
        "half_span_m": 0.07,
        "offset_m": 0.10,
        "zeta": 0.06,
    }
    OFF = {"m_f_kg": 0.0}

    def setup(self, m_f_kg, k_pair_N_per_m, gyration_m, half_span_m, offset_m, zeta):
        self.mf = m_f_kg
        if m_f_kg <= 0.0:
            return
        self.k, self.l, self.e = k_pair_N_per_m, half_span_m, offset_m
        self.j = m_f_kg * gyration_m**2
        self.c = 2.0 * zeta * math.sqrt(k_pair_N_per_m * m_f_kg / 2.0)

    def base(self, qdd, f_sus, y, dy):
        i = self.at
        if self.mf <= 0.0:
            dy[i] = dy[i + 1] = dy[i + 2] = dy[i + 3] = 0.0
            return qdd, 0.0
        z, dz, th, dth = y[i], y[i + 1], y[i + 2], y[i + 3]
        ff = self.k * (z + self.l * th) + self.c * (dz + self.l * dth)
        fr = self.k * (z - self.l * th) + self.c * (dz - self.l * dth)
        a_z = (f_sus - ff - fr) / self.mf  # absolute heave acceleration
        a_th = (self.e * f_sus - self.l * ff + self.l * fr) / self.j
        dy[i] = dz
        dy[i + 1] = a_z - qdd
        dy[i + 2] = dth
        dy[i + 3] = a_th
        return a_z + self.e * a_th, z + self.e * th


# --- pivots ------------------------------------------------------------------------------------


class BlimanSorinePivotFriction(Form):
    """Friction in the scissor pivots in Bliman and Sorine's second-order rate-independent form: the
    friction is a linear system in the path length s (ds = |v| dt), driven by the direction of
    motion, dX/ds = A X + B sgn(v), F_f = x_1 + x_2, with A = diag(-1 / (eta eps_f), -1 / eps_f),
    B = (f_1 / (eta eps_f), -f_2 / eps_f); in time dx_1/dt = (f_1 v - |v| x_1) / (eta eps_f),
    dx_2/dt = (-f_2 v - |v| x_2) / eps_f. A fast state (length eta eps_f) rises to f_1 and a slow one
    (length eps_f) pulls it back by f_2: after each reversal the friction overshoots to a peak F_s
    within a fraction of a millimetre of travel and relaxes to the sliding level F_c = f_1 - f_2
    (a static-friction peak in the space domain, the same at every speed); at rest the states hold
    (no creep), and small reversals run on the steep initial slope (presliding). eta = 0.2,
    eps_f = 1 mm (referred to the travel); f_2 solved from F_s / F_c (the peak after a full reversal
    from steady sliding, F(s) = F_c - 2 f_1 exp(-s / (eta eps_f)) + 2 f_2 exp(-s / eps_f), at its
    stationary point). On 001's seat it replaces F_0 (F_c = F_0, F_s / F_c = 1.4 -> 2.0); on
    seat_linear F_c = 8 -> 18 N, F_s / F_c = 1.7. States x_1, x_2 [N].

    Sources: P.-A. Bliman and M. Sorine (1995), "Easy-to-use realistic dry friction models for
    automatic control", Proc. 3rd European Control Conference, Rome, 3788-3794 (the second-order
    model; page numbers not checked); P.-A. Bliman and M. Sorine (1991), "Friction modelling by
    hysteresis operators. Application to Dahl, stiction and Stribeck effect", Proc. Conference
    "Models of Hysteresis", Trento (not checked); the model as reviewed in H. Olsson, K. J. Astroem,
    C. Canudas de Wit, M. Gaefvert and P. Lischinsky (1998), "Friction models and friction
    compensation", European J. Control 4(3), 176-195.
    Not a development law: Dahl (dev) is Bliman-Sorine's first-order case (no peak: the friction rises
    monotonically to F_c), LuGre and Karnopp-Stribeck (dev) have their static peak in the velocity
    (a Stribeck curve), not in the distance; the earlier rounds' Maxwell slip, Preisach and Masing
    laws are sums or rules of many elements, rate-and-state adds the contact's age, the elastoplastic
    form an elastic stick with a yield map and a Stribeck curve; here two first-order states in the
    path length whose difference makes the peak. Off: f_2 = 0, eps_f = 0 (the Coulomb limit: on 001's
    seat exactly its F_0 law; on seat_linear also F_c = 0)."""

    name, family = "bliman_sorine_pivot_friction", "friction"
    expected = FRICTION_EXPECTED
    also_acceptable = {"seat": ("coulomb_friction", "hysteresis"), "seat_linear": ("stiction", "hysteresis")}
    place, shapes = "pivots", ("stick_slip", "hysteretic")
    slot = "friction"
    state_scales = (10.0, 10.0)
    units = {"F_c_N": "N", "peak_ratio": "-", "eps_f_m": "m", "eta": "-", "width_m_s": "m/s"}
    EXTRA = {"eta": 0.2, "width_m_s": FRICTION_WIDTH_M_S}

    @classmethod
    def params_at(cls, s, base, baseline):
        if baseline == "seat":
            f_c, ratio = base["F_0"], lin(1.4, 2.0, s)
        else:
            f_c, ratio = lin(8.0, 18.0, s), 1.7
        return dict(cls.EXTRA, F_c_N=f_c, peak_ratio=ratio, eps_f_m=1e-3)

    @classmethod
    def off_params(cls, base, baseline):
        f_c = base["F_0"] if baseline == "seat" else 0.0
        return dict(cls.EXTRA, F_c_N=f_c, peak_ratio=1.0, eps_f_m=0.0)

    @staticmethod
    def _peak(f_c, f_2, eta):
        """The friction's peak over F_c after a full reversal (eps_f = 1), for f_1 = F_c + f_2."""
        f_1 = f_c + f_2
        s = eta * math.log(f_1 / (eta * f_2)) / (1.0 - eta)
        return f_c - 2.0 * f_1 * math.exp(-s / eta) + 2.0 * f_2 * math.exp(-s)

    def setup(self, F_c_N, peak_ratio, eps_f_m, eta, width_m_s):
        self.fc, self.w = F_c_N, width_m_s
        self.coulomb = eps_f_m == 0.0
        if self.coulomb:
            return
        if not peak_ratio > 1.0:
            raise ValueError("Bliman-Sorine friction needs a peak above the sliding level (peak_ratio > 1)")
        lo, hi = 1e-12 * F_c_N, 100.0 * F_c_N
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if self._peak(F_c_N, mid, eta) < peak_ratio * F_c_N:
                lo = mid
            else:
                hi = mid
        self.f2 = 0.5 * (lo + hi)
        self.f1 = F_c_N + self.f2
        self.l1, self.l2 = eta * eps_f_m, eps_f_m

    def friction(self, v, y, dy, xdd_of):
        i = self.at
        if self.coulomb:
            dy[i] = dy[i + 1] = 0.0
            return self.fc * v / math.sqrt(v * v + self.w * self.w)
        x1, x2 = y[i], y[i + 1]
        av = abs(v)
        dy[i] = (self.f1 * v - av * x1) / self.l1
        dy[i + 1] = (-self.f2 * v - av * x2) / self.l2
        return x1 + x2


HELD_OUT_FORMS = (
    TorsionBarCrankSpring,
    BypassGrooveDamper,
    BiviscousMRDamper,
    CarreauSiliconeMount,
    SofteningOccupant,
    MooneyRivlinRiser,
    RockingBaseFrame,
    BlimanSorinePivotFriction,
)

HELD_OUT_PLAN = (
    _entry("single", "seat", [("torsion_bar_crank_spring", 0.8)]),  #  4 / 12 %
    _entry("single", "seat", [("softening_occupant", 0.5)]),  # 19 / 25 %
    _entry("single", "seat", [("mooney_rivlin_riser", 0.5)]),  # 30 / 26 %
    _entry("single", "seat", [("rocking_base_frame", 0.5)]),  # 37 / 33 %
    _entry("single", "seat", [("bliman_sorine_pivot_friction", 0.6)]),  # 19 /  3 %
    _entry("single", "seat_linear", [("bypass_groove_damper", 0.5)]),  # 47 / 24 %
    _entry("single", "seat_linear", [("biviscous_mr_damper", 0.5)]),  # 56 / 20 %
    _entry("single", "seat_linear", [("carreau_silicone_mount", 0.6)]),  # 13 / 14 %
    _entry("single", "seat_linear", [("bliman_sorine_pivot_friction", 0.5)]),  # 31 /  7 %
    _entry("single", "seat_linear", [("torsion_bar_crank_spring", 0.8)]),  #  4 / 14 %
    _entry("compound", "seat", [("torsion_bar_crank_spring", 0.8), ("softening_occupant", 0.4)]),  # 18 / 25 %
    _entry(
        "compound",
        "seat",
        [("bliman_sorine_pivot_friction", 0.6), ("mooney_rivlin_riser", 0.5)],
        [("gain_error", 0.5)],
    ),  # 36 / 30 %
    _entry("compound", "seat_linear", [("biviscous_mr_damper", 0.4), ("softening_occupant", 0.5)]),  # 51 / 22 %
    _entry(
        "compound",
        "seat_linear",
        [("carreau_silicone_mount", 0.6), ("torsion_bar_crank_spring", 0.8)],
        [("time_skew", 0.5)],
    ),  # 17 / 22 %
    _entry(
        "compound", "seat_linear", [("bypass_groove_damper", 0.5), ("bliman_sorine_pivot_friction", 0.5)]
    ),  # 24 / 20 %
    _entry(
        "compound",
        "seat_linear",
        [("rocking_base_frame", 0.5), ("softening_occupant", 0.4), ("bliman_sorine_pivot_friction", 0.4)],
    ),  # 25 / 31 %
)

__all__ = ["HELD_OUT_FORMS", "HELD_OUT_PLAN"] + [c.__name__ for c in HELD_OUT_FORMS]
