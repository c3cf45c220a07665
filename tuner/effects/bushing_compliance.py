"""Bushing compliance (for baselines with a rigidly mounted damper): the viscous damper C_s acts
through a mounting bushing of stiffness K_m, a Maxwell chain: F = K_m y_m, dy_m/dt = v - K_m y_m / C_s,
replacing the direct force C_s v. Already in 001's seat (the damper chain's K_b). Shows as less
damping force above the corner frequency K_m / (2 pi C_s). Extra state y_m [m]. Off: K_m = inf (a
rigid mount; the kernel branches on it)."""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from .base import Effect, EffectParameter

NAME = "bushing_compliance"
PARAMETERS = (
    EffectParameter("K_mount_N_per_m", "N/m", 50e3, 5e3, 500e3, math.inf, "stiffness of the damper mount",
                    log=True, truth=(60e3, 25e3)),
)


@nb.njit(inline="always")
def hook(x, v, y, y_m, inv_m, k_s1, k_s3, k_b, c_s, g_1, g_2, f_0, fscale, k_mount):
    if k_mount > 1e300:                             # rigid mount: the baseline exactly
        return 0.0, 0.0
    force = k_mount * y_m
    # the mount force replaces the direct C_s v, which the baseline already applied
    return force - c_s * v, v - force / c_s


def fastest_rate(coef, eff, fscale):
    k = np.where(np.isfinite(eff[:, 0]), eff[:, 0], 0.0)
    return k / np.maximum(coef[:, 4], 1e-12) + np.sqrt(np.abs(coef[:, 1] + k) * coef[:, 0])


EFFECT = Effect(NAME, "damper mounted through a compliant bushing", PARAMETERS, ("mount_defl_m",), "force", hook, __name__,
                fastest_rate, redundant_in={"seat": "K_b"}, requires=("C_s",), regime_hint="above the mount corner frequency")
