"""Free play: backlash in the damper linkage or its bushings.

The damper chain of 001 (damper in series with the bushings, total bushing deflection y) carries
force only once a gap of +-b is taken up: F_c = K_b * dz(y), dz(y) = y - b (y > b), y + b (y < -b),
0 in between; inside the gap the linkage slides and the damper does not move. Shows as missing
damping at small amplitude and near velocity reversals. Off: b = 0.
"""
from __future__ import annotations

import numba as nb

from .base import Effect, EffectParameter, baseline_terms

NAME = "free_play"
PARAMETERS = (
    EffectParameter("half_gap_m", "m", 0.5e-3, 0.02e-3, 5e-3, 0.0, "half width of the backlash in the damper chain",
                    log=True, truth=(0.4e-3, 1.0e-3)),
)


@nb.njit(inline="always")
def rhs(x, v, y, s0, s1, s2, q, inv_m, k_s1, k_s3, k_b, c_s, g_1, g_2, f_0, fscale, p0, p1, p2, p3):
    if y > p0:
        engaged = y - p0
    elif y < -p0:
        engaged = y + p0
    else:
        engaged = 0.0
    dx, dv, dy, acc = baseline_terms(x, v, engaged, q, inv_m, k_s1, k_s3, k_b, c_s, g_1, g_2, f_0, fscale)
    return dx, dv, dy, 0.0, 0.0, 0.0, acc, x, v


EFFECT = Effect(NAME, "backlash in the damper linkage or its bushings", PARAMETERS, (), rhs, __name__,
                requires=("damper_chain",), regime_hint="small amplitude and velocity reversals")
