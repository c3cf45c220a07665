"""Form-free damper mount: a few parallel Maxwell branches whose stiffnesses are fitted.

Branch j is a spring k_j in series with a dashpot of time constant tau_j (k_j tau_j N s/m): with z_j
its spring's deflection, dz_j/dt = v - z_j / tau_j (``maxwell_rate``) and it carries k_j z_j. Its
dynamic stiffness is k_j (j w tau_j) / (1 + j w tau_j): a damper k_j tau_j below its corner
1 / (2 pi tau_j), a spring k_j above. A few of them in parallel are any frequency-dependent stiffness
and damping that relaxes (a Prony series, the generalised Maxwell model of rubber mounts), so the
fitted k_j ARE the mount's shape. The time constants are not fitted one by one: tau_j = 1 / (2 pi
f_corner_hz x CORNER_SHARES_j), corners at f/3, f and 3f, f_corner_hz ONE fitted scale (log, 0.5-50
Hz), the shares fixed here, never per case (``EffectProblem`` has no parameter held fixed, so the one
scale is fitted instead of taken from the records).

Where it acts. A damper that acts through a compliant mount is a dashpot in series with a spring:
itself a Maxwell branch. On a baseline whose damper is the direct C_s v (``seat_linear``) the
branches replace a share ``damper_share`` of that direct force (F = sum k_j z_j - share C_s v): at
share 1 and one branch k = K_m, tau = C_s / K_m the shape is ``bushing_compliance``'s spring mount
exactly, and a mount with a spectrum of corners, or its own damping, is more branches. On 001's seat
the damper chain already runs through its bushings (K_b, ``bushing_compliance`` is redundant there):
the branches are then more Maxwell paths beside that chain (the chain's mount is not one spring),
and ``damper_share`` acts on the rubber spring's small C_s. Off: k_j = 0 and share 0 (the states are
driven but carry no force; F = 0 exactly). No spline hardening in this form: the mount is linear.

Reading (``read_shape``): the place's total dynamic stiffness K*(f) [N/m] (every damping path between
pan and base: the direct (1 - share) C_s, 001's damper chain K_b j w tau_c / (1 + j w tau_c), the
mean of rebound and compression, and the branches) as magnitude and loss angle against frequency
over the records' band. Class ``frequency_dependent`` when the branches change |K*| by
MIN_CHANGE somewhere in the band, else ``linear`` (nothing the records can see). Numbers: the corner
frequency (where the total's loss angle crosses 45 degrees: damping-like below, spring-like above;
for a C_s-through-K_m mount K_m / (2 pi C_s)), |K*| at the band's ends.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..base import Effect, EffectParameter
from .reading import Curve, ShapeReading

NAME = "damper_mount_shape"
CORNER_SHARES = (1.0 / 3.0, 1.0, 3.0)  # the branches' corners over f_corner_hz: a decade of spectrum
MIN_CHANGE = 0.1  # the branches change the place's |K*| by this share: a mount shape
LOSS_CORNER_RAD = math.pi / 4  # the corner: where storage and loss stiffness are equal
BAND_HZ = (0.5, 30.0)  # the band read when the context gives none (the records' input band)

PARAMETERS = (
    EffectParameter(
        "k_branch_1_N_per_m",
        "N/m",
        10e3,
        0.0,
        300e3,
        0.0,
        "stiffness of the branch with the lowest corner (f_corner / 3)",
    ),
    EffectParameter(
        "k_branch_2_N_per_m", "N/m", 10e3, 0.0, 300e3, 0.0, "stiffness of the branch with its corner at f_corner"
    ),
    EffectParameter(
        "k_branch_3_N_per_m",
        "N/m",
        10e3,
        0.0,
        300e3,
        0.0,
        "stiffness of the branch with the highest corner (3 f_corner)",
    ),
    EffectParameter("f_corner_hz", "Hz", 8.0, 0.5, 50.0, 8.0, "corner frequency of the middle branch", log=True),
    EffectParameter(
        "damper_share",
        "-",
        0.0,
        0.0,
        1.0,
        0.0,
        "share of the baseline's direct damping C_s v that acts through the mount (0: none)",
        shape=True,
    ),
)


@nb.njit(inline="always")
def maxwell_rate(v, z, inv_tau):
    """dz/dt of a Maxwell branch (spring deflection z [m]) at speed v [m/s], inverse time constant [1/s]."""
    return v - z * inv_tau


@nb.njit(inline="always")
def hook(x, v, y, z1, z2, z3, inv_m, k_s1, k_s3, k_b, c_s, g_1, g_2, f_0, fscale, k1, k2, k3, f_corner, share):
    w = 2.0 * math.pi * f_corner
    force = k1 * z1 + k2 * z2 + k3 * z3 - share * c_s * v
    return (
        force,
        maxwell_rate(v, z1, w * CORNER_SHARES[0]),
        maxwell_rate(v, z2, w * CORNER_SHARES[1]),
        maxwell_rate(v, z3, w * CORNER_SHARES[2]),
    )


def fastest_rate(coef, eff, fscale):
    """The fastest branch's relaxation 1 / tau_3, the seat mode on the main spring, the chain and every
    branch's spring, and the branches' low-frequency damping sum k_j tau_j on the mass."""
    inv_m, k_s1, k_b = coef[:, 0], coef[:, 1], coef[:, 3]
    w = 2 * np.pi * np.abs(eff[:, 3])
    k = np.abs(eff[:, :3])
    inv_tau = w[:, None] * np.asarray(CORNER_SHARES)[None, :]
    damping = np.sum(k / np.maximum(inv_tau, 1e-12), axis=1)
    mode = np.sqrt(np.abs(k_s1 + k_b + k.sum(axis=1)) * inv_m)
    return np.maximum(inv_tau.max(axis=1), mode + damping * inv_m)


def branches(values: dict) -> tuple[np.ndarray, np.ndarray]:
    """(stiffnesses [N/m], time constants [s]) of the fitted branches."""
    k = np.array([values["k_branch_1_N_per_m"], values["k_branch_2_N_per_m"], values["k_branch_3_N_per_m"]])
    tau = 1.0 / (2 * np.pi * values["f_corner_hz"] * np.asarray(CORNER_SHARES))
    return k, tau


def maxwell_stiffness(f_hz, k, tau) -> np.ndarray:
    """Dynamic stiffness [N/m, complex] of Maxwell branches k (N/m), tau (s) in parallel at f_hz."""
    jw = 2j * np.pi * np.asarray(f_hz, dtype=float)[..., None]
    return np.sum(np.asarray(k) * jw * tau / (1.0 + jw * tau), axis=-1)


def baseline_stiffness(f_hz, baseline: dict, share: float = 0.0) -> np.ndarray:
    """The baseline's damping paths between pan and base [N/m, complex]: the direct C_s (less the share
    the mount carries) and, with K_b > 0, the damper chain, the mean of its rebound (C_1) and
    compression (C_2) Maxwell stiffness."""
    jw = 2j * np.pi * np.asarray(f_hz, dtype=float)
    out = jw * (1.0 - share) * baseline.get("C_s", 0.0)
    k_b = baseline.get("K_b", 0.0)
    if k_b > 0:
        for c in (baseline["C_1"], baseline["C_2"]):
            out = out + 0.5 * maxwell_stiffness(f_hz, [k_b], [c / k_b])
    return out


def corner_frequency(f_hz, stiffness) -> float:
    """Where the loss angle of ``stiffness`` (complex, on the increasing grid f_hz) first falls through
    45 degrees, interpolated in log f; nan if it does not within the grid."""
    angle = np.angle(stiffness)
    below = np.flatnonzero((angle[:-1] >= LOSS_CORNER_RAD) & (angle[1:] < LOSS_CORNER_RAD))
    if not below.size:
        return math.nan
    i = below[0]
    lf = np.log(f_hz[i : i + 2])
    return float(np.exp(np.interp(-LOSS_CORNER_RAD, -angle[i : i + 2], lf)))


def read_shape(values: dict, baseline: dict, context: dict) -> ShapeReading:
    """The fitted mount as a place and a shape class with numbers.

    ``context``: ``band_hz`` (optional, (low, high) [Hz]: the band the records excite; default
    BAND_HZ). Numbers (SI): ``corner_frequency_hz`` (the place's total, nan if its loss angle does not
    cross 45 degrees in the band), ``stiffness_low_N_per_m`` / ``stiffness_high_N_per_m`` (|K*| at the
    band's ends), ``loss_angle_low_deg`` / ``loss_angle_high_deg``, ``largest_change`` (the branches'
    largest relative change of |K*| in the band), ``damper_share``."""
    lo, hi = context.get("band_hz", BAND_HZ)
    f = np.geomspace(lo, hi, 200)
    k, tau = branches(values)
    share = float(values["damper_share"])
    base = baseline_stiffness(f, baseline)
    total = baseline_stiffness(f, baseline, share) + maxwell_stiffness(f, k, tau)
    change = float(np.max(np.abs(total - base) / np.maximum(np.abs(base), 1e-300))) if np.any(base) else math.inf
    corner = corner_frequency(f, total)
    numbers = {
        "corner_frequency_hz": corner,
        "stiffness_low_N_per_m": float(abs(total[0])),
        "stiffness_high_N_per_m": float(abs(total[-1])),
        "loss_angle_low_deg": float(np.degrees(np.angle(total[0]))),
        "loss_angle_high_deg": float(np.degrees(np.angle(total[-1]))),
        "largest_change": change,
        "damper_share": share,
    }
    if change >= MIN_CHANGE:
        shape = "frequency_dependent"
        where = f"a corner at {corner:.3g} Hz" if math.isfinite(corner) else "no corner in the band"
        sentence = (
            f"the damper acts through a frequency-dependent mount: {where}, |K*| {abs(total[0]) / 1e3:.3g} "
            f"kN/m at {lo:.3g} Hz to {abs(total[-1]) / 1e3:.3g} kN/m at {hi:.3g} Hz"
        )
    else:
        shape = "linear"
        sentence = f"the damper's mount changes its dynamic stiffness by {change:.0%} at most: nothing to see"
    curves = (
        Curve(
            "frequency",
            "Hz",
            tuple(map(float, f)),
            tuple(map(float, np.abs(total))),
            tuple(map(float, np.abs(base))),
            force_unit="N/m",
        ),
        Curve(
            "frequency",
            "Hz",
            tuple(map(float, f)),
            tuple(map(float, np.degrees(np.angle(total)))),
            tuple(map(float, np.degrees(np.angle(base)))),
            force_unit="deg",
        ),
    )
    return ShapeReading("damper_mount", shape, sentence, curves, numbers)


def from_bushing_compliance(values: dict, baseline: dict) -> dict:
    """``bushing_compliance``'s spring mount on a direct damper (``seat_linear``: C_s through K_m) as one
    branch at its corner K_m / (2 pi C_s) carrying the whole C_s (exactly, without its own damping and
    hardening)."""
    k_m, c_s = values["K_mount_N_per_m"], baseline.get("C_s", 0.0)
    corner = k_m / (2 * math.pi * c_s) if c_s > 0 else BAND_HZ[1]
    return {
        "k_branch_1_N_per_m": 0.0,
        "k_branch_2_N_per_m": k_m,
        "k_branch_3_N_per_m": 0.0,
        "f_corner_hz": corner,
        "damper_share": 1.0 if c_s > 0 else 0.0,
    }


LIBRARY_FORMS = {"bushing_compliance": from_bushing_compliance}  # the library effects this shape holds


EFFECT = Effect(
    NAME,
    "form-free damper mount: parallel Maxwell branches whose stiffnesses are fitted",
    PARAMETERS,
    ("mount_z1_m", "mount_z2_m", "mount_z3_m"),
    "force",
    hook,
    __name__,
    fastest_rate,
    regime_hint="above the mount's corner frequency",
    place="damper_mount",
    read_shape=read_shape,
)

__all__ = [
    "CORNER_SHARES",
    "EFFECT",
    "baseline_stiffness",
    "branches",
    "corner_frequency",
    "maxwell_rate",
    "maxwell_stiffness",
    "read_shape",
]
