"""End stops: rubber bump stops that engage when the travel exceeds a clearance.

Penetration d = -x - gap into the compression (bump) stop, x - r gap into the rebound (top-out) stop
(r: the rebound clearance's ratio to the compression one); the stop force, added to the suspension force, is

    F = k_stop d_ref (d / d_ref)^n (1 + alpha d')      (d > 0; d_ref = 5 mm: k_stop is the secant
                                                      stiffness there; d' the penetration rate)

signed to resist the travel, zero between the stops, and never pulling (held at >= 0 as the buffer
leaves faster than it recovers). Shows in the data as a gap that grows with
travel beyond a clearance (spikes at travel peaks, broadband above the seat resonance). Off: k_stop = 0.

Why two clearances and an exponent (the first form had one clearance and n = 1): a seat's bump and
top-out stops sit at different travels from its static height (the height adjustment moves both),
some seats have only a bump stop (a rebound clearance beyond the travel), and rubber or polyurethane
buffers stiffen as they are squeezed (a Hertz contact of a rounded buffer goes as d^1.5; Hunt &
Crossley 1975, Gilardi & Sharf 2002). The independent blind benchmark's stops (asymmetric, Hertz,
progressive, one-sided) left 15-30 % of their excess to the symmetric linear stop on development
seeds. The form's parameters (r, n, alpha) are ``shape`` parameters: half of a candidate's scan keeps
them at the old form's values, so the richer form is never searched worse than the old one was. The
damping alpha is the buffer's loss in the form of K. H. Hunt and F. R. E. Crossley (1975,
ASME J. Appl. Mech. 42, 440-445): proportional to the elastic force, so there is no force jump at
first contact, and a restitution e ~ 1 - (2/3) alpha v_impact. The old form is r = 1, n = 1, alpha = 0.
"""
from __future__ import annotations

import numba as nb
import numpy as np

from .base import Effect, EffectParameter

NAME = "end_stop"
D_REF_M = 0.005          # the penetration at which k_stop is the secant stiffness
D_MAX_M = 0.02           # the most penetration the stability estimate assumes...
F_MAX_N = 5000.0         # ...or the penetration where the stop's elastic force reaches this (8 g on 65 kg)
PARAMETERS = (
    EffectParameter("gap_m", "m", 0.015, 0.003, 0.040, 0.015, "clearance from static equilibrium to the compression stop",
                    truth=(0.018, 0.012)),
    EffectParameter("k_stop_N_per_m", "N/m", 50e3, 5e3, 1e6, 0.0, "stop contact stiffness (secant, at 5 mm)", log=True,
                    truth=(40e3, 150e3)),
    EffectParameter("rebound_gap_ratio", "-", 1.0, 0.3, 6.0, 1.0,
                    "rebound clearance over the compression one (beyond the travel: no rebound stop)", log=True,
                    truth=(1.0, 1.0), shape=True),
    EffectParameter("exponent", "-", 1.0, 1.0, 3.0, 1.0, "how the stop force grows with penetration (1: linear, 1.5: Hertz)",
                    truth=(1.0, 1.0), shape=True),          # the blind cases' stops (tuner.datasets.blind) stay symmetric, linear...
    EffectParameter("damping_s_per_m", "s/m", 0.0, 0.0, 10.0, 0.0,
                    "buffer loss per unit penetration rate (Hunt-Crossley; 0: elastic)", truth=(0.0, 0.0),
                    shape=True),   # ...and elastic
)


@nb.njit(inline="always")
def hook(x, v, y, inv_m, k_s1, k_s3, k_b, c_s, g_1, g_2, f_0, fscale, gap, k_stop, ratio, exponent, damping):
    rebound_gap = ratio * gap
    if x > rebound_gap:
        return (k_stop * D_REF_M * ((x - rebound_gap) / D_REF_M) ** exponent * max(1.0 + damping * v, 0.0),)
    if x < -gap:
        return (-k_stop * D_REF_M * ((-x - gap) / D_REF_M) ** exponent * max(1.0 - damping * v, 0.0),)
    return (0.0,)


def fastest_rate(coef, eff, fscale):
    """The stop's stiffness n F / d and damping alpha F at the penetration where its elastic force F
    reaches F_MAX_N (at most D_MAX_M): a steeper stop is never loaded that far on a seat, and where a
    run does get there the kernel's check of non-finite states catches it."""
    inv_m, k_s1, k_b, c_s = coef[:, 0], coef[:, 1], coef[:, 3], coef[:, 4]
    k_stop, n, alpha = np.abs(eff[:, 1]), eff[:, 3], np.abs(eff[:, 4])
    with np.errstate(divide="ignore"):
        d = np.minimum(D_REF_M * (F_MAX_N / (k_stop * D_REF_M)) ** (1.0 / n), D_MAX_M)
    f = k_stop * D_REF_M * (d / D_REF_M) ** n
    return np.sqrt(np.abs(k_s1 + k_b + n * f / d) * inv_m) + (c_s + alpha * f) * inv_m


EFFECT = Effect(NAME, "bump stops beyond a clearance", PARAMETERS, (), "force", hook, __name__, fastest_rate,
                regime_hint="large travel (beyond the clearance)")
