"""Asymmetric damping (for baselines with a symmetric damper): the viscous damper C_s is stronger in
rebound than in compression, and each side may be progressive (an orifice):

    F_add = C_s [a |v| + (q_r max(v, 0)^2 - q_c min(v, 0)^2) / v_ref],     v_ref = 0.1 m/s

i.e. C_s (1 + a) for v > 0, C_s (1 - a) for v < 0, plus on each side a force quadratic in the speed
that reaches q C_s v_ref at v_ref. Already in 001's seat (C_1 != C_2). Shows as a gap that differs
with the sign of the relative velocity. Off: a = q_r = q_c = 0.

Why the quadratic sides (the first form was the constant slope ratio a alone): a valve's flow through
a fixed orifice is turbulent, its pressure drop, and so its force, goes with the square of the flow
(J. C. Dixon, 2007, "The Shock Absorber Handbook", 2nd ed., Ch. 5), and dampers tune rebound and
compression with separate valves, so the asymmetry grows with speed. The slope ratio alone removed
56 % of the excess of a rebound-orifice damper (benchmarks/diagnose_independent.py, case 9110). q_r and
q_c are ``shape`` parameters: half of the scan keeps the linear form (q = 0), and ``simplest_form``
puts it back where the train records cannot tell. Branch-free arithmetic, no pow (SIMD lanes).
"""
from __future__ import annotations

import numba as nb
import numpy as np

from .base import Effect, EffectParameter

NAME = "asymmetric_damping"
V_REF_M_S = 0.1             # the speed at which the quadratic sides are measured
INV_V_REF = 1.0 / V_REF_M_S
V_MAX_M_S = 0.5             # relative speed assumed for the stability estimate
PARAMETERS = (
    EffectParameter("asymmetry", "-", 0.2, -0.9, 0.9, 0.0, "(C_rebound - C_compression) / (C_rebound + C_compression)",
                    truth=(0.3, 0.5)),
    EffectParameter("quadratic_rebound", "-", 0.0, 0.0, 3.0, 0.0,
                    "rebound force quadratic in speed, at 0.1 m/s over C_s x 0.1 m/s (0: linear)",
                    truth=(0.0, 0.0), shape=True),        # tuner.datasets.blind's dampers stay linear
    EffectParameter("quadratic_compression", "-", 0.0, 0.0, 3.0, 0.0,
                    "compression force quadratic in speed, at 0.1 m/s over C_s x 0.1 m/s (0: linear)",
                    truth=(0.0, 0.0), shape=True),
)


@nb.njit(inline="always")
def hook(x, v, y, inv_m, k_s1, k_s3, k_b, c_s, g_1, g_2, f_0, fscale, asymmetry, q_rebound, q_compression):
    v_r = max(v, 0.0)
    v_c = min(v, 0.0)
    return (c_s * (asymmetry * abs(v) + (q_rebound * v_r * v_r - q_compression * v_c * v_c) * INV_V_REF),)


def fastest_rate(coef, eff, fscale):
    """The added damping's slope dF/dv at V_MAX_M_S, over the mass."""
    q = np.maximum(np.abs(eff[:, 1]), np.abs(eff[:, 2]))
    return coef[:, 4] * (np.abs(eff[:, 0]) + 2.0 * q * V_MAX_M_S * INV_V_REF) * coef[:, 0]


EFFECT = Effect(NAME, "different damping in rebound and compression", PARAMETERS, (), "force", hook, __name__,
                fastest_rate, redundant_in={"seat": "C_1, C_2", "air_seat": "the damper table's two sides"},
                requires=("C_s",), regime_hint="the sign of the relative velocity")
