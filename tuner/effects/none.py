"""No effect: the baseline alone, through the same composed kernel as every candidate (so the
baseline and the candidates are simulated by the same code)."""
from __future__ import annotations

import numba as nb

from .base import Effect, baseline_terms

NAME = "none"


@nb.njit(inline="always")
def rhs(x, v, y, s0, s1, s2, q, inv_m, k_s1, k_s3, k_b, c_s, g_1, g_2, f_0, fscale, p0, p1, p2, p3):
    dx, dv, dy, acc = baseline_terms(x, v, y, q, inv_m, k_s1, k_s3, k_b, c_s, g_1, g_2, f_0, fscale)
    return dx, dv, dy, 0.0, 0.0, 0.0, acc, x, v


EFFECT = Effect(NAME, "the baseline model alone", parameters=(), states=(), rhs=rhs, module=__name__)
