"""Bushing compliance (for baselines with a rigidly mounted damper): the viscous damper C_s acts
through a rubber mounting bushing of stiffness K_m and damping c_m (a Kelvin-Voigt mount in series
with the damper). With y_m the mount deflection, the damper carries C_s (v - dy_m/dt) and the mount
K_m y_m + c_m dy_m/dt; they are equal, so

    dy_m/dt = (C_s v - K_m y_m) / (C_s + c_m),      F = K_m y_m + c_m dy_m/dt

replacing the direct force C_s v. With c_m = 0 (this effect's first form) it is a Maxwell chain,
F = K_m y_m, dy_m/dt = v - K_m y_m / C_s. Already in 001's seat (the damper chain's K_b). Shows as
less damping force above the corner frequency K_m / (2 pi (C_s + c_m)). Extra state y_m [m]. Off:
K_m = inf (a rigid mount; the kernel branches on it).

Why the mount's own damping: a filled rubber bushing dissipates (loss factors 0.1-0.3 are usual), so
above the corner some force is left, which a pure spring mount cannot carry; on the independent
benchmark's development seeds a frame mode then explained such a mount better than this effect did.
c_m is a ``shape`` parameter: half of the scan keeps the spring mount (c_m = 0), and
``simplest_form`` puts it back where the train records cannot tell.
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from .base import Effect, EffectParameter

NAME = "bushing_compliance"
PARAMETERS = (
    EffectParameter("K_mount_N_per_m", "N/m", 50e3, 5e3, 500e3, math.inf, "stiffness of the damper mount",
                    log=True, truth=(60e3, 25e3)),
    EffectParameter("c_mount_N_s_per_m", "N s/m", 0.0, 0.0, 1500.0, 0.0,
                    "damping of the damper mount (0: a spring mount)", truth=(0.0, 0.0), shape=True),
)


@nb.njit(inline="always")
def hook(x, v, y, y_m, inv_m, k_s1, k_s3, k_b, c_s, g_1, g_2, f_0, fscale, k_mount, c_mount):
    if k_mount > 1e300:                             # rigid mount: the baseline exactly
        return 0.0, 0.0
    rate = (c_s * v - k_mount * y_m) / (c_s + c_mount)
    force = k_mount * y_m + c_mount * rate
    # the mount force replaces the direct C_s v, which the baseline already applied
    return force - c_s * v, rate


def fastest_rate(coef, eff, fscale):
    k = np.where(np.isfinite(eff[:, 0]), eff[:, 0], 0.0)
    return k / np.maximum(coef[:, 4] + np.maximum(eff[:, 1], 0.0), 1e-12) + np.sqrt(np.abs(coef[:, 1] + k) * coef[:, 0])


EFFECT = Effect(NAME, "damper mounted through a compliant bushing", PARAMETERS, ("mount_defl_m",), "force", hook, __name__,
                fastest_rate, redundant_in={"seat": "K_b"}, requires=("C_s",), regime_hint="above the mount corner frequency")
