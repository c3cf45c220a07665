"""Asymmetric damping (for baselines with a symmetric damper): the viscous damper C_s is stronger in
rebound than in compression: C_s (1 + a) for v > 0, C_s (1 - a) for v < 0, i.e. an added force
a C_s |v|. Already in 001's seat (C_1 != C_2). Shows as a gap that differs with the sign of the
relative velocity. Off: a = 0."""
from __future__ import annotations

import numba as nb

from .base import Effect, EffectParameter

NAME = "asymmetric_damping"
PARAMETERS = (
    EffectParameter("asymmetry", "-", 0.2, -0.9, 0.9, 0.0, "(C_rebound - C_compression) / (C_rebound + C_compression)",
                    truth=(0.3, 0.5)),
)


@nb.njit(inline="always")
def hook(x, v, y, inv_m, k_s1, k_s3, k_b, c_s, g_1, g_2, f_0, fscale, asymmetry):
    return (asymmetry * c_s * abs(v),)


EFFECT = Effect(NAME, "different damping in rebound and compression", PARAMETERS, (), "force", hook, __name__,
                redundant_in={"seat": "C_1, C_2", "air_seat": "the damper table's two sides"},
                requires=("C_s",), regime_hint="the sign of the relative velocity")
