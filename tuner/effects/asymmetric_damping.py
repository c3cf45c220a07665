"""Asymmetric damping (for baselines with a symmetric damper): the viscous damper C_s is stronger in
rebound than in compression: C_s (1 + a) for v > 0, C_s (1 - a) for v < 0, i.e. an added force
a C_s |v|. Already in 001's seat (C_1 != C_2). Shows as a gap that differs with the sign of the
relative velocity. Off: a = 0."""
from __future__ import annotations

import numba as nb

from .base import Effect, EffectParameter, baseline_terms

NAME = "asymmetric_damping"
PARAMETERS = (
    EffectParameter("asymmetry", "-", 0.2, -0.9, 0.9, 0.0, "(C_rebound - C_compression) / (C_rebound + C_compression)",
                    truth=(0.3, 0.5)),
)


@nb.njit(inline="always")
def rhs(x, v, y, s0, s1, s2, q, inv_m, k_s1, k_s3, k_b, c_s, g_1, g_2, f_0, fscale, p0, p1, p2, p3):
    dx, dv, dy, acc = baseline_terms(x, v, y, q, inv_m, k_s1, k_s3, k_b, c_s, g_1, g_2, f_0, fscale)
    a = acc - p0 * c_s * abs(v) * inv_m
    return dx, a - q, dy, 0.0, 0.0, 0.0, a, x, v


EFFECT = Effect(NAME, "different damping in rebound and compression", PARAMETERS, (), rhs, __name__,
                redundant_in={"seat": "C_1, C_2"}, regime_hint="the sign of the relative velocity")
