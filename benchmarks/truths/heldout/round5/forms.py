"""Held-out truth forms, round 5 (issue 31): nine literature laws written AFTER the code freeze
recorded in ``FROZEN_AT`` (9cf7798), from the papers and handbooks cited in each docstring, without
reading tuner's effect, shape or diagnosis modules (only the spellings of ``PLACES`` and ``SHAPES`` in
``tuner.effects.shapes.reading``). None is the law of a round-1 to round-4 form (spent) or of a
development form (``truths.forms*``: read by class name and first docstring line only).

    form                          place         shapes                                  slot      baselines
    scissor_tension_spring        main_spring   asymmetric, softening, hardening        force     seat, seat_linear
    balance_logic_damper          damper        hysteretic                              viscous   seat_linear
    ball_screw_inerter            damper        frequency_dependent                     force     seat, seat_linear
    preloaded_grommet_mount       damper_mount  frequency_dependent, softening,         viscous   seat_linear
                                                asymmetric
    pinched_eye_bush              damper_mount  hysteretic, dead_zone                   viscous   seat_linear
    two_mass_occupant             cushion       frequency_dependent                     pan       seat, seat_linear
    storakers_hyperfoam_cushion   cushion       hardening, asymmetric                   pan       seat, seat_linear
    breathing_crack_riser         frame         frequency_dependent, asymmetric         base      seat, seat_linear
    elastoplastic_pivot_friction  pivots        stick_slip                              friction  seat, seat_linear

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


def _positive(z: float, width: float) -> float:
    """max(z, 0) smoothed by softplus over ``width`` (same units as z)."""
    return width * softplus(z / width)


# --- main spring -------------------------------------------------------------------------------


class ScissorTensionSpring(Form):
    """A share beta of the main spring's static load and static rate carried by a tension spring
    that pulls the scissor's sliding foot towards its fixed foot (the usual spring of a mechanical
    scissor seat). Arms of length l [m] cross at their middles; the scissor's height H = l sin(theta)
    and the feet's span b = sqrt(l^2 - H^2); the spring lies along the span, tension
    T = k_h (b - b_f) [N] (k_h its rate, b_f its free length [m]), and by virtual work it lifts the pan
    with F_up = T H / b [N] (db/dH = -H / b). H = H_s + x. The tangent rate of the travel,
    -dF_up/dH = k_h (H / b)^2 - T l^2 / b^3, rises with the height (the lever H / b grows and the
    geometric term falls): softer into compression, stiffer into rebound. Sizing: F_up(H_s) = beta m g
    and the static rate beta K_s1 give T_s = beta m g b_s / H_s and k_h = (beta K_s1 + T_s l^2 / b_s^3)
    b_s^2 / H_s^2; the spring goes slack once b < b_f (top of the travel; tension smoothed as
    k_h 0.2 mm softplus((b - b_f) / 0.2 mm), ours). The element returns beta m g - F_up - beta K_s1 x
    (the rest of the coil and, on 001's seat, its cubic term stay).
    At beta = 1, l = 0.35 m, theta_s = 20 deg (a low scissor: H_s = 120 mm; on the linear seat
    k_h = 196 kN/m, pre-extended by 8.9 mm) the spring's rate is 0.12, 0.37, 0.66, 1.0, 1.39, 1.83 x
    K_s1 at x = -30, -20, -10, 0, +10, +20 mm, and the spring goes slack beyond x = +22 mm (its 8.9 mm
    of pre-extension along the span is ~22 mm of travel through the lever H / b = 0.36: a top-out of
    the spring near the end of the rebound travel, at the same travel whatever beta).

    Sources: the scissor linkage's vertical force from a horizontal spring by virtual work, as in
    X. Sun, X. Jing, J. Xu and L. Cheng (2014), "Vibration isolation via a scissor-like structured
    platform", J. Sound and Vibration 333(9), 2404-2420 (their platform has several layers and
    rotational friction; here one layer, no friction; page numbers not checked); the rest is the
    elementary kinematics of the scissor. l = 0.35 m, theta_s = 20 deg; beta = 0.6 -> 1.0 (the share of the load on the tension
    spring; 1: no coil left).
    Not a development law: the dev main springs (variable-pitch coil, polytropic air spring) and the
    earlier rounds' (bilinear stop, rolling-lobe, dual-chamber, leaf, Belleville stack, tender coil,
    Gent bump, quasi-zero-stiffness) are coil, gas, disc or rubber laws in the travel; this one is a
    linear spring seen through the scissor's changing lever H / b, a rational function of sin and cos
    of the arm angle (the Belleville stack also softens into compression, but as a cubic of its own
    deflection with a lift-off; the oblique springs of the quasi-zero-stiffness form act across the
    travel and are symmetric). Off: beta = 0."""

    name, family, expected = "scissor_tension_spring", "cubic_stiffness", "cubic_stiffness"
    also_acceptable = ("asymmetric_stiffness", "end_stop")
    place, shapes = "main_spring", ("asymmetric", "softening", "hardening")
    slot = "force"
    units = {"beta": "-", "arm_m": "m", "theta_deg": "deg", "slack_width_m": "m"}
    RANGES = {"beta": (0.6, 1.0), "arm_m": 0.35, "theta_deg": 20.0, "slack_width_m": 2e-4}
    OFF = {"beta": 0.0}

    def setup(self, beta, arm_m, theta_deg, slack_width_m):
        self.beta = beta
        if beta == 0.0:
            return
        m, k1 = self.baseline_params["m"], self.baseline_params["K_s1"]
        th = math.radians(theta_deg)
        self.l, self.w = arm_m, slack_width_m
        self.hs, bs = arm_m * math.sin(th), arm_m * math.cos(th)
        ts = beta * m * G_M_S2 * bs / self.hs
        self.kh = (beta * k1 + ts * arm_m**2 / bs**3) * bs**2 / self.hs**2
        self.bf = bs - ts / self.kh
        self.kb = beta * k1
        self.f_static = self._lift(0.0)

    def _lift(self, x):
        h = min(self.hs + x, 0.999 * self.l)
        b = math.sqrt(self.l * self.l - h * h)
        return self.kh * _positive(b - self.bf, self.w) * h / b

    def force(self, x, v, y, dy):
        if self.beta == 0.0:
            return 0.0
        return self.f_static - self._lift(x) - self.kb * x


# --- damper ------------------------------------------------------------------------------------


class BalanceLogicDamper(Form):
    """seat_linear's damper C_s replaced by a two-state semi-active damper (an MR or solenoid-valve
    damper switched between a firm and a soft setting) under the "balance" on-off logic: the damper is
    firm (c_on) while the pan returns towards its static position (x v < 0: the damper force then
    opposes the spring force and lowers the force passed to the pan) and soft (c_off) while it moves
    away (x v > 0: the damper force would add to the spring's). F = c(x, v) v [N],
    c = c_off + (c_on - c_off) (1 - tanh(x v / e_sw)) / 2, the switch smoothed over
    e_sw = 2e-5 m^2/s (e.g. 1 mm at 20 mm/s; the valve's own delay left out, ours). The force depends on
    the sign of the position as well as the velocity: its force-velocity plot is a pair of lines,
    c_on v on the returning half of each cycle and c_off v on the outgoing half (a loop, not a
    curve); on a force-travel plot the loop is bent towards the static position.

    Sources: S. Rakheja and S. Sankar (1985), "Vibration and shock isolation performance of a
    semi-active 'on-off' damper", J. Vibration, Acoustics, Stress, and Reliability in Design 107(4),
    398-403 (the on-off damper switched by the relative displacement and velocity; pages not
    checked); semi-active dampers, D. Karnopp, M. J. Crosby and R. A. Harwood (1974), "Vibration
    control using semi-active force generators", J. Engineering for Industry 96(2), 619-626; the
    strategies compared in Y. Liu, T. P. Waters and M. J. Brennan (2005), "A comparison of semi-active
    damping control strategies for vibration isolation of harmonic disturbances", J. Sound and
    Vibration 280(1-2), 21-39. c_on = 1.6 -> 2.4 C_s, c_off = 0.4 -> 0.15 C_s.
    Not a development law: every dev and earlier rounds' damper is a function of the velocity alone
    (power law, tanh, orifice, blowoff, check valve, Herschel-Bulkley, cavitation, eddy current,
    rectified generator), of the velocity and an internal state (Spencer's Bouc-Wen), or of the
    velocity times a position-dependent motion ratio that is the same both ways (toggle linkage); here
    the coefficient switches with the sign of x v. Off: c_on = c_off = C_s (F = C_s v)."""

    name, family, expected = "balance_logic_damper", "hysteresis", "hysteresis"
    also_acceptable = ("digressive_damping", "asymmetric_damping", "coulomb_friction")
    place, shapes = "damper", ("hysteretic",)
    baselines = ("seat_linear",)
    slot = "viscous"
    units = {"on_ratio": "-", "off_ratio": "-", "switch_m2_s": "m^2/s"}
    RANGES = {"on_ratio": (1.6, 2.4), "off_ratio": (0.4, 0.15), "switch_m2_s": 2e-5}
    OFF = {"on_ratio": 1.0, "off_ratio": 1.0}

    def setup(self, on_ratio, off_ratio, switch_m2_s):
        self.cs = self.baseline_params["C_s"]
        self.c_on, self.c_off, self.e = on_ratio * self.cs, off_ratio * self.cs, switch_m2_s
        self.off = on_ratio == 1.0 and off_ratio == 1.0

    def viscous(self, v, y, dy):
        if self.off:
            return self.cs * v
        c = self.c_off + (self.c_on - self.c_off) * 0.5 * (1.0 - math.tanh(y[0] * v / self.e))
        return c * v


class BallScrewInerter(Form):
    """An inerter in parallel with the seat's damper: a flywheel turned by a ball screw between the pan
    and the suspension base, whose force is proportional to the relative acceleration of its terminals
    (F = b u'' [N], b the inertance [kg]), connected through its rubber end bushes (series stiffness
    k_c, damping c_c: an inerter's measured series compliance). u [m] is the inerter's terminal
    displacement relative to the base: F = k_c (x - u) + c_c (v - u') (added to F_sus),
    b u'' = F. Below the series resonance sqrt(k_c / b) / 2 pi the pan feels an apparent extra mass b
    on the relative motion (a force in phase with the relative acceleration: an anti-resonance of the
    seat's transmissibility near sqrt(K / b), damped by C_s); above it the bushes isolate the flywheel. The screw's
    friction and backlash are left out (ours). States u [m], u' [m/s].

    Sources: M. C. Smith (2002), "Synthesis of mechanical networks: the inerter", IEEE Trans.
    Automatic Control 47(10), 1648-1662 (the inerter, F = b (v_2' - v_1'), and the ball-screw
    realisation); M. C. Smith and F.-C. Wang (2004), "Performance benefits in passive vehicle
    suspensions employing inerters", Vehicle System Dynamics 42(4), 235-257; C. Papageorgiou,
    N. E. Houghton and M. C. Smith (2009), "Experimental testing and analysis of inerter devices",
    J. Dynamic Systems, Measurement, and Control 131(1), 011001 (the series stiffness, friction and
    backlash of real inerters). k_c = 60 kN/m, c_c from a damping ratio 0.1 of k_c on b;
    b = 6 -> 20 kg (geometric; the series resonance 16 -> 8.7 Hz).
    Not a development law: no dev or earlier rounds' form has a force proportional to an
    acceleration between the pan and the base; the mass-like forms (payload on a cushion, frame
    modes, the hydraulic bushing's fluid column) are masses hung on one side of the suspension, not
    an inertance across it. Off: b = 0."""

    name, family, expected = "ball_screw_inerter", "bushing_compliance", "bushing_compliance"
    also_acceptable = ("payload_compliance", "frame_mode")
    place, shapes = "damper", ("frequency_dependent",)
    slot = "force"
    state_scales = (0.01, 0.1)
    units = {"b_kg": "kg", "k_c_N_per_m": "N/m", "zeta_c": "-"}
    RANGES = {"b_kg": ("geo", 6.0, 20.0), "k_c_N_per_m": 60e3, "zeta_c": 0.1}
    OFF = {"b_kg": 0.0}

    def setup(self, b_kg, k_c_N_per_m, zeta_c):
        self.b, self.kc = b_kg, k_c_N_per_m
        self.cc = 2.0 * zeta_c * math.sqrt(k_c_N_per_m * b_kg) if b_kg > 0.0 else 0.0

    def force(self, x, v, y, dy):
        i = self.at
        if self.b <= 0.0:
            dy[i] = dy[i + 1] = 0.0
            return 0.0
        u, du = y[i], y[i + 1]
        f = self.kc * (x - u) + self.cc * (v - du)
        dy[i] = du
        dy[i + 1] = f / self.b
        return f


# --- damper mount ------------------------------------------------------------------------------


class PreloadedGrommetMount(Form):
    """seat_linear's damper C_s on a stem mount: the damper's stem passes through the bracket between
    two rubber grommets clamped by a nut, each pre-compressed by the preload F_p [N]. The stem's
    deflection y [m] (y > 0: the damper pulls, rebound) compresses the lower grommet (rate k_a) further
    and unloads the upper one (rate k_b): F(y) = [F_p + k_a y]_+ - [F_p - k_b y]_+ [N] (the bolted
    joint's load sharing until the member separates): rate k_a + k_b while both grommets bear, k_a
    once the upper one lifts off (y > F_p / k_b, a pull above F_p (1 + k_a / k_b)), k_b once the lower
    one does (a push above F_p (1 + k_b / k_a)). [.]_+ smoothed by softplus over 1 N (ours); a rubber
    loss b_g dy/dt in parallel, b_g from a loss factor 0.1 of k_a + k_b at 10 Hz. The damper force
    passes through the mount: C_s (v - dy/dt) = F(y) + b_g dy/dt. Small damper forces see the stiff
    clamped pair (the mount is nearly rigid), large ones a softer single grommet with more lag, and the
    softer grommet is on the compression side (asymmetric). State y [m].

    Sources: the preloaded joint's load diagram (the external load shared by the members in
    proportion to their stiffness until one separates), R. G. Budynas and J. K. Nisbett (2011),
    "Shigley's Mechanical Engineering Design", 9th ed., McGraw-Hill (Ch. 8, tension joints; section
    not checked); stem-type damper mountings with a pair of rubber bushes, J. C. Dixon (2007), "The
    Shock Absorber Handbook", 2nd ed., Wiley (mountings; chapter not checked); the piecewise-linear
    isolator, e.g. R. Narimani, A. Golnaraghi and G. Nakhaie Jazar (2004), "Frequency response of a
    piecewise linear vibration isolator", J. Vibration and Control 10(12), 1775-1794 (not checked).
    k_b = 0.4 k_a; k_a = 120 -> 50 kN/m (geometric), F_p = 60 -> 25 N.
    Not a development law: the dev mounts (Jeffreys: linear; progressive Maxwell: stiffening) and the
    earlier rounds' (fractional, hydraulic bushing: linear; slotted link: a gap; Payne, Berg,
    Bergstroem-Boyce: softening by an amplitude state, a friction element or a stress-activated flow)
    are linear, stiffen, have play or soften with memory; here the mount is elastic and piecewise
    linear in its deflection, stiffest about zero force and with a different softer rate on each side
    (a preload released). Off: k_a = inf (a rigid mount, F = C_s v)."""

    name, family, expected = "preloaded_grommet_mount", "bushing_compliance", "bushing_compliance"
    also_acceptable = ("digressive_damping", "asymmetric_damping")
    place, shapes = "damper_mount", ("frequency_dependent", "softening", "asymmetric")
    baselines = ("seat_linear",)
    slot = "viscous"
    state_scales = (1e-4,)
    units = {"k_a_N_per_m": "N/m", "k_b_ratio": "-", "F_p_N": "N", "eta": "-", "width_N": "N"}
    RANGES = {
        "k_a_N_per_m": ("geo", 120e3, 50e3),
        "k_b_ratio": 0.4,
        "F_p_N": (60.0, 25.0),
        "eta": 0.1,
        "width_N": 1.0,
    }
    OFF = {"k_a_N_per_m": math.inf}

    def setup(self, k_a_N_per_m, k_b_ratio, F_p_N, eta, width_N):
        self.cs = self.baseline_params["C_s"]
        self.rigid = math.isinf(k_a_N_per_m)
        if self.rigid:
            return
        self.ka, self.kb, self.fp, self.wf = k_a_N_per_m, k_b_ratio * k_a_N_per_m, F_p_N, width_N
        self.bg = eta * (self.ka + self.kb) / (TWO_PI * 10.0)

    def viscous(self, v, y, dy):
        i = self.at
        if self.rigid:
            dy[i] = 0.0
            return self.cs * v
        ym = y[i]
        f = _positive(self.fp + self.ka * ym, self.wf) - _positive(self.fp - self.kb * ym, self.wf)
        rate = (self.cs * v - f) / (self.cs + self.bg)
        dy[i] = rate
        return self.cs * (v - rate)


class PinchedEyeBush(Form):
    """seat_linear's damper C_s through a worn eye bush whose hysteresis pinches (the rubber torn
    from its sleeve: the pin slides across the tear with little force before it bears on rubber and
    friction again), in the Bouc-Wen-Baber-Noori form without the degradation terms: the bush force
    F = k_p y + F_y w [N] (k_p the rubber's remaining rate, F_y the hysteretic (friction) force, y the
    bush deflection [m]), with the normalised hysteretic variable w (|w| <= 1)
    dw/dt = h(w) (dy/dt / y_y) [1 - |w|^n (gamma + beta sgn(w dy/dt))], gamma = beta = 0.5, n = 2
    (the Bouc-Wen law with A = 1, y_y = F_y / k_0 the yield deflection), and Baber and Noori's pinching
    function h(w) = 1 - zeta_1 exp(-((w sgn(dy/dt) - q)^2) / zeta_2^2): after each reversal, as w
    passes q, h drops to 1 - zeta_1 and the bush slips at nearly constant force (the pinch), then stiffens
    again and yields at F_y. zeta_2 = psi (lambda + zeta_1), written in w (ours: normalised by y_y). The
    damper force passes through the bush: C_s (v - dy/dt) = F. sgn(dy/dt) smoothed as tanh over
    1 mm/s (ours). States y [m], w [-].

    Sources: T. T. Baber and M. N. Noori (1985), "Random vibration of degrading, pinching systems",
    J. Engineering Mechanics 111(8), 1010-1026 (the pinching function h(z)); T. T. Baber and M. N. Noori
    (1986), "Modeling general hysteresis behavior and random vibration application", J. Vibration,
    Acoustics, Stress, and Reliability in Design 108(4), 411-420; the BWBN model's usual form with
    zeta_2 = (psi + delta_psi eps)(lambda + zeta_1), G. C. Foliente (1995), "Hysteresis modeling of wood
    joints and structural systems", J. Structural Engineering 121(6), 1013-1022. Degradation
    (nu, eta) and the growth of the pinching with the dissipated energy are left out: the bush is worn
    before the record (zeta_1 at its final value). k_0 = 200 kN/m (pre-yield), zeta_1 = 0.9, q = 0.1,
    psi = 0.25, lambda = 0.5; k_p = 30 kN/m (the torn rubber's remaining rate); F_y = 100 -> 200 N
    (the friction and rubber force the bush holds before it yields: a third to two thirds of the
    damper's peak force on gravel, so most strokes stay on the pinched, pre-yield part of the loop; the slip
    about each reversal spans 1-2 mm of bush deflection, a badly worn bush).
    Not a development law: the dev Bouc-Wen form (a force on the travel) and round 1's Spencer damper
    (Bouc-Wen inside an MR damper) have no pinching; of the earlier mounts Berg's friction element
    stiffens right after every reversal, the slotted link is a rigid backlash with no friction, and the
    Jeffreys, progressive Maxwell, fractional, Payne, hydraulic, Bergstroem-Boyce and this round's
    grommet mounts have no rate-independent loop; here the loop of a hysteretic bush narrows to a slip
    about each reversal. Off: F_y = 0 and k_p = inf (a
    rigid bush, F = C_s v)."""

    name, family, expected = "pinched_eye_bush", "free_play", "free_play"
    also_acceptable = ("hysteresis", "bushing_compliance", "coulomb_friction")
    place, shapes = "damper_mount", ("hysteretic", "dead_zone")
    baselines = ("seat_linear",)
    slot = "viscous"
    state_scales = (1e-4, 0.1)
    units = {
        "F_y_N": "N",
        "k_0_N_per_m": "N/m",
        "k_p_N_per_m": "N/m",
        "zeta_1": "-",
        "q_pinch": "-",
        "psi": "-",
        "lambda_pinch": "-",
        "width_m_s": "m/s",
    }
    RANGES = {
        "F_y_N": (100.0, 200.0),
        "k_0_N_per_m": 200e3,
        "k_p_N_per_m": 30e3,
        "zeta_1": 0.9,
        "q_pinch": 0.1,
        "psi": 0.25,
        "lambda_pinch": 0.5,
        "width_m_s": 1e-3,
    }
    OFF = {"F_y_N": 0.0, "k_p_N_per_m": math.inf}

    def setup(self, F_y_N, k_0_N_per_m, k_p_N_per_m, zeta_1, q_pinch, psi, lambda_pinch, width_m_s):
        self.cs = self.baseline_params["C_s"]
        self.rigid = F_y_N == 0.0 and math.isinf(k_p_N_per_m)
        if self.rigid:
            return
        self.fy, self.kp, self.yy = F_y_N, k_p_N_per_m, F_y_N / k_0_N_per_m
        self.z1, self.q, self.z2 = zeta_1, q_pinch, psi * (lambda_pinch + zeta_1)
        self.wv = width_m_s

    def viscous(self, v, y, dy):
        i = self.at
        if self.rigid:
            dy[i] = dy[i + 1] = 0.0
            return self.cs * v
        ym, w = y[i], y[i + 1]
        f = self.kp * ym + self.fy * w
        rate = v - f / self.cs
        s = math.tanh(rate / self.wv)
        h = 1.0 - self.z1 * math.exp(-(((w * s - self.q) / self.z2) ** 2))
        sw = 1.0 if w * rate >= 0.0 else -1.0
        dy[i] = rate
        dy[i + 1] = h * rate / self.yy * (1.0 - w * w * (0.5 + 0.5 * sw))
        return f


# --- cushion -----------------------------------------------------------------------------------


class TwoMassOccupant(Form):
    """The occupant's moving body as two masses on the pan, each on its own spring and damper (a
    two-degree-of-freedom apparent-mass model of the seated body, the cushion's compliance included in
    the springs): m_i u_i'' = -(k_i u_i + c_i u_i') - m_i a_p, (m - m_1 - m_2) a_p = -F_sus +
    sum_i (k_i u_i + c_i u_i') (u_i the mass's motion relative to the pan [m]; the rest of the 65 kg
    block, the pan, the frame and the legs' rigid share, moves with the pan). m_1 (the upper body)
    resonates at f_1 = 5 Hz, zeta_1 = 0.3 (the principal whole-body resonance of the seated body's
    apparent mass near 4-6 Hz), m_2 (viscera, pelvis on the cushion) at f_2 = 9 Hz, zeta_2 = 0.35; m_1 =
    0.6 m_b, m_2 = 0.4 m_b. Linear: the pan feels an apparent mass that falls from m_b at low frequency
    through the two resonances, with large phase (a frequency-dependent load). States u_1, u_1', u_2,
    u_2' [m], [m/s].

    Sources: L. Wei and M. J. Griffin (1998), "Mathematical models for the apparent mass of the seated
    human body exposed to vertical vibration", J. Sound and Vibration 212(5), 855-874 (one- and
    two-degree-of-freedom models fitted to measured apparent masses; which of their two-DOF variants
    this parallel arrangement matches and their fitted values not checked: ours are set to the
    resonances above); ISO 5982:2001, "Mechanical vibration and shock - Range of idealized values to
    characterize seated-body biodynamic response under vertical vibration" (the principal resonance
    near 5 Hz; not checked). m_b = 12 -> 28 kg (geometric: the moving share of the body, from a light
    occupant's trunk to most of a heavy one's upper body and viscera).
    Not a development law: the dev cushions (Zener, Kelvin-Voigt, nonlinear foam) and the earlier
    rounds' (exponential, Gibson-Ashby, QLV, Sherwood-Frost, Mullins) carry one payload mass; here two
    body masses with two resonances load the pan in parallel (a two-mode apparent mass), linearly.
    Off: m_b = 0."""

    name, family, expected = "two_mass_occupant", "payload_compliance", "payload_compliance"
    also_acceptable = ("frame_mode", "bushing_compliance")
    place, shapes = "cushion", ("frequency_dependent",)
    slot = "pan"
    state_scales = (1e-3, 0.05, 1e-3, 0.05)
    units = {
        "m_body_kg": "kg",
        "share_1": "-",
        "f_1_hz": "Hz",
        "zeta_1": "-",
        "f_2_hz": "Hz",
        "zeta_2": "-",
    }
    RANGES = {
        "m_body_kg": ("geo", 12.0, 28.0),
        "share_1": 0.6,
        "f_1_hz": 5.0,
        "zeta_1": 0.3,
        "f_2_hz": 9.0,
        "zeta_2": 0.35,
    }
    OFF = {"m_body_kg": 0.0}

    def setup(self, m_body_kg, share_1, f_1_hz, zeta_1, f_2_hz, zeta_2):
        self.mb = m_body_kg
        if m_body_kg <= 0.0:
            return
        self.m1, self.m2 = share_1 * m_body_kg, (1.0 - share_1) * m_body_kg
        self.k1, self.k2 = self.m1 * (TWO_PI * f_1_hz) ** 2, self.m2 * (TWO_PI * f_2_hz) ** 2
        self.c1 = 2.0 * zeta_1 * math.sqrt(self.k1 * self.m1)
        self.c2 = 2.0 * zeta_2 * math.sqrt(self.k2 * self.m2)
        self.m_rest = self.baseline_params["m"] - m_body_kg

    def pan(self, f_sus, y, dy):
        i = self.at
        if self.mb <= 0.0:
            dy[i] = dy[i + 1] = dy[i + 2] = dy[i + 3] = 0.0
            return -f_sus / self.baseline_params["m"]
        f1 = self.k1 * y[i] + self.c1 * y[i + 1]
        f2 = self.k2 * y[i + 2] + self.c2 * y[i + 3]
        a_p = (-f_sus + f1 + f2) / self.m_rest
        dy[i] = y[i + 1]
        dy[i + 1] = -f1 / self.m1 - a_p
        dy[i + 2] = y[i + 3]
        dy[i + 3] = -f2 / self.m2 - a_p
        return a_p


class StorakersHyperfoamCushion(Form):
    """The occupant (payload m_p) on a flexible foam cushion of thickness H, hyperelastic after
    Storaakers' compressible (Ogden-type) strain energy, one term:
    W = (2 mu / alpha^2) (lambda_1^alpha + lambda_2^alpha + lambda_3^alpha - 3 + (J^(-alpha beta) - 1) / beta).
    In uniaxial compression with free sides the lateral stretches are lambda^(-nu), nu = beta / (1 + 2 beta),
    and the nominal stress is P = (2 mu / (alpha lambda)) (lambda^alpha - lambda^(-alpha nu)); the force
    against the compression c [m] (lambda = 1 - c / H) is F_e(c) = A_c (2 mu / alpha) (lambda^(-alpha nu)
    - lambda^alpha) / lambda [N], scaled so that F_e(c_s) = m_p g (A_c mu from the payload), with a
    viscous loss -c_v du/dt (c_v = 2 zeta sqrt(k_s m_p), zeta = 0.2, k_s the static tangent rate:
    ours); unilateral (F >= 0: the occupant may lift off). With alpha = 2, nu = 0.2 (beta = 0.33) the
    curve stiffens with the compression and the 1 / lambda term densifies it towards c = H; below
    lambda = 0.15 continued linearly (numerical guard, ours). States u, du/dt (payload minus pan [m],
    [m/s]).

    Sources: B. Storaakers (1986), "On material representation and constitutive branching in finite
    compressible elasticity", J. Mechanics and Physics of Solids 34(2), 125-145 (the strain energy
    above; its uniaxial form derived here); R. W. Ogden (1972), "Large deformation isotropic
    elasticity: on the correlation of theory and experiment for compressible rubberlike solids",
    Proc. Royal Society of London A 328, 567-583; the same law is the "hyperfoam" model of
    finite-element codes used for seat foams (not checked). H = 80 mm, c_s = 30 mm, alpha = 2,
    nu = 0.2 (a fairly firm seat foam: 2.7x the static force at 50 mm, a quarter of it at 10 mm; the
    payload on it resonates at 3.6 Hz whatever m_p); m_p = 12 -> 30 kg (the share of the occupant's
    mass that rides on the cushion).
    Not a development law: the dev cushions (Zener, Kelvin-Voigt, cubic nonlinear foam) and the earlier
    rounds' (exponential, Gibson-Ashby, QLV power law, Sherwood-Frost cubic with a rate factor, Mullins
    power law) are written in the compression itself; this one is a strain energy in the stretches,
    with a volumetric term set by the foam's Poisson ratio, whose force rises as a power of the stretch
    over it (1 / lambda at densification). Off: m_p = 0."""

    name, family, expected = "storakers_hyperfoam_cushion", "payload_compliance", "payload_compliance"
    also_acceptable = ("frame_mode", "cubic_stiffness")
    place, shapes = "cushion", ("hardening", "asymmetric")
    slot = "pan"
    state_scales = (1e-3, 0.05)
    units = {
        "m_payload_kg": "kg",
        "thickness_m": "m",
        "c_static_m": "m",
        "alpha": "-",
        "nu": "-",
        "zeta": "-",
    }
    RANGES = {
        "m_payload_kg": (12.0, 30.0),
        "thickness_m": 0.08,
        "c_static_m": 0.03,
        "alpha": 2.0,
        "nu": 0.2,
        "zeta": 0.2,
    }
    OFF = {"m_payload_kg": 0.0}
    LAMBDA_MIN = 0.15

    def setup(self, m_payload_kg, thickness_m, c_static_m, alpha, nu, zeta):
        self.m_p, self.h, self.cs, self.a, self.nu = m_payload_kg, thickness_m, c_static_m, alpha, nu
        if m_payload_kg <= 0.0:
            return
        self.scale = 1.0
        self.scale = m_payload_kg * G_M_S2 / self._elastic(c_static_m)
        dc = 1e-6
        k_s = (self._elastic(c_static_m + dc) - self._elastic(c_static_m - dc)) / (2.0 * dc)
        self.cv = 2.0 * zeta * math.sqrt(k_s * m_payload_kg)

    def _shape(self, lam):
        return (lam ** (-self.a * self.nu) - lam**self.a) / lam * 2.0 / self.a

    def _elastic(self, c):
        lam = 1.0 - c / self.h
        if lam >= self.LAMBDA_MIN:
            return self.scale * self._shape(lam)
        l0, dl = self.LAMBDA_MIN, 1e-6
        slope = (self._shape(l0 - dl) - self._shape(l0 + dl)) / (2.0 * dl)  # d shape / d(1 - lambda)
        return self.scale * (self._shape(l0) + slope * (l0 - lam))

    def pan(self, f_sus, y, dy):
        i = self.at
        m = self.baseline_params["m"]
        if self.m_p <= 0.0:
            dy[i] = dy[i + 1] = 0.0
            return -f_sus / m
        c = self.cs - y[i]
        push = max(self._elastic(c) - self.cv * y[i + 1], 0.0) if c > 0.0 else 0.0
        f_pl = push - self.m_p * G_M_S2
        a_p = (-f_sus - f_pl) / (m - self.m_p)
        dy[i] = y[i + 1]
        dy[i + 1] = f_pl / self.m_p - a_p
        return a_p


# --- frame -------------------------------------------------------------------------------------


class BreathingCrackRiser(Form):
    """The suspension's base frame (mass m_f) on a riser with a deep fatigue crack at a weld toe that
    breathes: closed, the riser has its full rate k_c; open, the cracked section is more compliant and
    the rate falls to (1 - kappa) k_c. The crack opens when the frame top rises above its static
    position (the cracked face goes into tension relative to the static state; the static stress at the
    crack is taken as zero, so it breathes about the static position: ours) and closes when it is
    pushed down: the bilinear ("breathing crack") oscillator, F_r(r) = k_c r - kappa k_c w (softplus(r / w)
    - ln 2) [N] (the kink smoothed over w = 20 um, ours; r the frame top relative to the floor [m]).
    Frame equation m_f r'' = F_sus - F_r(r) - c_f r' - m_f q''; the suspension base accelerates at
    q'' + r''. Its free vibration has the bilinear frequency 2 f_c f_o / (f_c + f_o) between the closed
    and the open frequencies, and each cycle is stiff on the way down and soft on the way up (a
    signature of cracks: harmonics of the mode). c_f = 2 zeta sqrt(k_c m_f), zeta = 0.03. States r [m],
    r' [m/s].

    Sources: M. Chati, R. Rand and S. Mukherjee (1997), "Modal analysis of a cracked beam", J. Sound and
    Vibration 207(2), 249-270 (the breathing crack as a piecewise-linear, bilinear oscillator and its
    bilinear frequency); A. D. Dimarogonas (1996), "Vibration of cracked structures: a state of the art
    review", Engineering Fracture Mechanics 55(5), 831-857 (the opening and closing crack, the loss of
    stiffness with the crack depth). m_f = 12 kg, k_c = 250 -> 160 kN/m (geometric; closed
    23 -> 18 Hz), kappa = 0.3 -> 0.6 (open 19 -> 11.6 Hz: a crack through about half of the section;
    not checked against a fracture-mechanics compliance).
    Not a development law: the dev frames (cantilever mode, two-mass riser) are linear; round 1's riser
    stiffens symmetrically (Duffing), round 3's bolted joint softens by microslip with loops, round 4's
    crooked column softens smoothly towards a buckling load; this frame is piecewise linear with its
    kink at the static position, no loop and no load threshold. Off: m_f = 0 (a rigid frame)."""

    name, family, expected = "breathing_crack_riser", "frame_mode", "frame_mode"
    also_acceptable = ("payload_compliance", "asymmetric_stiffness", "cubic_stiffness")
    place, shapes = "frame", ("frequency_dependent", "asymmetric")
    slot = "base"
    state_scales = (1e-4, 0.01)
    units = {"m_f_kg": "kg", "k_closed_N_per_m": "N/m", "kappa": "-", "zeta": "-", "width_m": "m"}
    RANGES = {
        "m_f_kg": 12.0,
        "k_closed_N_per_m": ("geo", 250e3, 160e3),
        "kappa": (0.3, 0.6),
        "zeta": 0.03,
        "width_m": 2e-5,
    }
    OFF = {"m_f_kg": 0.0}

    def setup(self, m_f_kg, k_closed_N_per_m, kappa, zeta, width_m):
        self.mf = m_f_kg
        if m_f_kg <= 0.0:
            return
        self.k, self.kappa, self.w = k_closed_N_per_m, kappa, width_m
        self.cf = 2.0 * zeta * math.sqrt(k_closed_N_per_m * m_f_kg)

    def base(self, qdd, f_sus, y, dy):
        i = self.at
        if self.mf <= 0.0:
            dy[i] = dy[i + 1] = 0.0
            return qdd, 0.0
        r, dr = y[i], y[i + 1]
        f_r = self.k * r - self.kappa * self.k * self.w * (softplus(r / self.w) - math.log(2.0))
        a_b = (f_sus - f_r - self.cf * dr) / self.mf
        dy[i] = dr
        dy[i + 1] = a_b - qdd
        return a_b, r


# --- pivots ------------------------------------------------------------------------------------


class ElastoplasticPivotFriction(Form):
    """Friction in the scissor pivots in the single-state elastoplastic form of Dupont, Hayward,
    Armstrong and Altpeter: the presliding deflection z [m] of the pivots' bushings obeys
    dz/dt = v (1 - alpha(z, v) z sgn(v) / z_ss(v)), F_f = sigma_0 z [N], with z_ss(v) = g(v) / sigma_0
    the steady deflection at the Stribeck level g(v) = F_c + (F_s - F_c) exp(-(v / v_s)^2) and the
    adhesion map alpha(z, v) = 0 when sgn(z) != sgn(v) or |z| <= z_ba (a truly elastic stick: no
    creep below the break-away deflection z_ba), alpha = (1 + sin(pi (|z| - (z_ss + z_ba) / 2) /
    (z_ss - z_ba))) / 2 for z_ba < |z| < z_ss, 1 beyond. So the pivots stick elastically (rate
    sigma_0) up to z_ba, yield gradually to the static level F_s at z_ss, then slide on the Stribeck
    curve; a reversal inside the stick range retraces the elastic line without loss (no drift under a
    steady small force). sigma_1 = sigma_2 = 0 (the seat's damper carries the viscous part: ours).
    sigma_0 = F_s / z_s0 with the presliding range z_s0 = 0.2 mm (compliant polymer bushings referred
    to the travel), z_ba = 0.3 z_s0, v_s = 5 mm/s. On 001's seat it replaces F_0 (F_c = F_0,
    F_s = F_0 + dF, dF = 6 -> 15 N); on seat_linear F_c = 8 -> 16 N, F_s = 1.6 F_c. State z [m].

    Source: P. Dupont, V. Hayward, B. Armstrong and F. Altpeter (2002), "Single state elastoplastic
    friction models", IEEE Trans. Automatic Control 47(5), 787-792 (the state equation, the adhesion
    map alpha with its sine transition and the condition z_ba < z_ss(v); here with the Gaussian
    Stribeck curve of the LuGre papers); the Stribeck curve as in C. Canudas de Wit, H. Olsson,
    K. J. Astroem and P. Lischinsky (1995), "A new model for control of systems with friction", IEEE
    Trans. Automatic Control 40(3), 419-425.
    Not a development law: LuGre and Dahl (dev) creep under any nonzero friction force (their
    deflection relaxes at every |v| > 0, a drift at small amplitude); Karnopp-Stribeck (dev) has no
    presliding; the earlier rounds' Maxwell-slip, Preisach and Masing laws are sums or rules of many
    elements, the load-dependent pivot friction is Coulomb with a level following the spring force,
    rate-and-state adds the contact's age; here one state with an elastic stick region and a
    yield map in the deflection. Off: dF = 0, z_s0 = 0 (the Coulomb limit: on 001's seat exactly its
    F_0 law; on seat_linear also F_c = 0)."""

    name, family = "elastoplastic_pivot_friction", "friction"
    expected = FRICTION_EXPECTED
    also_acceptable = {"seat": ("coulomb_friction", "hysteresis"), "seat_linear": ("stiction", "hysteresis")}
    place, shapes = "pivots", ("stick_slip",)
    slot = "friction"
    state_scales = (1e-4,)
    units = {
        "F_c_N": "N",
        "dF_N": "N",
        "z_s0_m": "m",
        "ba_ratio": "-",
        "v_s_m_s": "m/s",
        "width_m_s": "m/s",
    }
    EXTRA = {"ba_ratio": 0.3, "v_s_m_s": 5e-3, "width_m_s": FRICTION_WIDTH_M_S}

    @classmethod
    def params_at(cls, s, base, baseline):
        if baseline == "seat":
            f_c, d_f = base["F_0"], lin(6.0, 15.0, s)
        else:
            f_c = lin(8.0, 16.0, s)
            d_f = 0.6 * f_c
        return dict(cls.EXTRA, F_c_N=f_c, dF_N=d_f, z_s0_m=2e-4)

    @classmethod
    def off_params(cls, base, baseline):
        f_c = base["F_0"] if baseline == "seat" else 0.0
        return dict(cls.EXTRA, F_c_N=f_c, dF_N=0.0, z_s0_m=0.0)

    def setup(self, F_c_N, dF_N, z_s0_m, ba_ratio, v_s_m_s, width_m_s):
        self.fc, self.df, self.vs, self.w = F_c_N, dF_N, v_s_m_s, width_m_s
        self.coulomb = z_s0_m == 0.0
        if self.coulomb:
            return
        self.sigma0 = (F_c_N + dF_N) / z_s0_m
        self.zba = ba_ratio * z_s0_m
        if not self.zba < F_c_N / self.sigma0:
            raise ValueError("elastoplastic friction needs z_ba < F_c / sigma_0 (the break-away below every z_ss)")

    def friction(self, v, y, dy, xdd_of):
        i = self.at
        if self.coulomb:
            dy[i] = 0.0
            return self.fc * v / math.sqrt(v * v + self.w * self.w)
        z = y[i]
        az = abs(z)
        alpha = 0.0
        if z * v > 0.0 and az > self.zba:
            z_ss = (self.fc + self.df * math.exp(-((v / self.vs) ** 2))) / self.sigma0
            if az >= z_ss:
                alpha = 1.0
            else:
                alpha = 0.5 * (1.0 + math.sin(math.pi * (az - 0.5 * (z_ss + self.zba)) / (z_ss - self.zba)))
            dy[i] = v * (1.0 - alpha * az / z_ss)
        else:
            dy[i] = v
        return self.sigma0 * z


HELD_OUT_FORMS = (
    ScissorTensionSpring,
    BalanceLogicDamper,
    BallScrewInerter,
    PreloadedGrommetMount,
    PinchedEyeBush,
    TwoMassOccupant,
    StorakersHyperfoamCushion,
    BreathingCrackRiser,
    ElastoplasticPivotFriction,
)

HELD_OUT_PLAN = (
    _entry("single", "seat", [("scissor_tension_spring", 0.5)]),  #  4 / 12 %
    _entry("single", "seat", [("two_mass_occupant", 0.5)]),  # 15 / 12 %
    _entry("single", "seat", [("breathing_crack_riser", 0.5)]),  # 30 / 25 %
    _entry("single", "seat", [("elastoplastic_pivot_friction", 0.6)]),  # 18 /  3 %
    _entry("single", "seat", [("storakers_hyperfoam_cushion", 0.5)]),  # 37 / 45 %
    _entry("single", "seat_linear", [("balance_logic_damper", 0.5)]),  # 43 / 45 %
    _entry("single", "seat_linear", [("ball_screw_inerter", 0.5)]),  # 20 / 20 %
    _entry("single", "seat_linear", [("preloaded_grommet_mount", 0.5)]),  #  9 / 15 %
    _entry("single", "seat_linear", [("pinched_eye_bush", 0.5)]),  # 14 / 11 %
    _entry("single", "seat_linear", [("elastoplastic_pivot_friction", 0.5)]),  # 24 /  6 %
    _entry("compound", "seat", [("scissor_tension_spring", 0.5), ("two_mass_occupant", 0.4)]),  # 14 / 17 %
    _entry(
        "compound",
        "seat",
        [("elastoplastic_pivot_friction", 0.6), ("breathing_crack_riser", 0.5)],
        [("gain_error", 0.5)],
    ),  # 38 / 29 %
    _entry(
        "compound", "seat_linear", [("balance_logic_damper", 0.4), ("storakers_hyperfoam_cushion", 0.4)]
    ),  # 66 / 70 %
    _entry(
        "compound",
        "seat_linear",
        [("preloaded_grommet_mount", 0.5), ("scissor_tension_spring", 0.5)],
        [("time_skew", 0.5)],
    ),  # 12 / 22 %
    _entry("compound", "seat_linear", [("pinched_eye_bush", 0.5), ("elastoplastic_pivot_friction", 0.5)]),  # 27 / 11 %
    _entry(
        "compound",
        "seat_linear",
        [("ball_screw_inerter", 0.5), ("breathing_crack_riser", 0.5), ("two_mass_occupant", 0.4)],
    ),  # 40 / 39 %
)

__all__ = ["HELD_OUT_FORMS", "HELD_OUT_PLAN"] + [c.__name__ for c in HELD_OUT_FORMS]
