"""What a fitted shape says: its place in the chain, its shape class, a sentence and the curve itself.

A verdict is scored right when its place and shape class match the truth's (issue 31): names of
library modules are not the answer, readings of fitted curves are. Every candidate -- a form-free
shape of this package or a parametric library effect -- reads its fit into one ``ShapeReading``.

Places (where in the seat an unmodelled force acts): ``PLACES``. Shape classes: ``SHAPES``. The
classifier of an elastic or a damping curve (``classify_curve``) is written once here and read by
every shape: a curve is the TOTAL force of its place (the baseline's part plus the fitted addition)
against deflection [m] or velocity [m/s] over the range the records cover, so that "hardening"
means what an engineer would see on a force-deflection plot, whatever the module's parameters are.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

PLACES = ("main_spring", "damper", "damper_mount", "cushion", "frame", "pivots", "sensor")
SHAPES = (
    "linear",
    "hardening",
    "softening",
    "asymmetric",
    "dead_zone",
    "knee",
    "stick_slip",
    "hysteretic",
    "frequency_dependent",
    "gain_error",
    "time_skew",
    "drift",
)

# How much a curve's rate must change to count, and where: a rate that rises by less than
# RATE_CHANGE between the middle of the range and its ends reads as linear (a 1.5x rise at the end of
# a seat's travel is what an engineer would call hardening; a spring's +-20 % tolerance is not).
RATE_CHANGE = 1.5
SIDE_RATIO = 1.4  # one side's end rate over the other's beyond this: asymmetric
DEAD_ZONE_SHARE = 0.1  # the middle rate below this share of both ends': a dead zone (a bump stop
# is 2-10x its spring's rate: a knee; free play leaves next to no rate)
KNEE_SPAN = 0.25  # a rate rise of which 80 % happens within this share of the side: a knee
MIDDLE_SHARE = 0.2  # the middle of the range: |x| below this share of the largest
END_SHARE = 0.8  # the ends: |x| above this share
STICK_SHARE = 0.1  # friction: the force at 1 % of the speed range at least this share of the largest
STICK_SPEED_SHARE = 0.01  # (a damper's force there is about 1 % of its largest; a friction's is all of it)


BASELINE_REFERENCE = "baseline model"  # a Curve's ``baseline`` where it is the baseline's own force


def curve_grid(top: float, n: int = 40) -> np.ndarray:
    """A grid over [-top, top] for ``classify_curve``: zero, and n points a side log-spaced from 0.5 %
    of ``top`` (where friction steps and dead zones show) to ``top`` (where hardening does)."""
    side = top * np.geomspace(0.005, 1.0, n)
    return np.concatenate([-side[::-1], [0.0], side])


@dataclass(frozen=True)
class Curve:
    """One fitted curve of a place: ``x`` in ``x_unit`` (deflection m, velocity m/s, frequency Hz,
    stroke m), the place's total modelled ``force`` and the baseline's own ``baseline`` at the same
    points (N, or N s/m and N/m for a frequency-dependent mount), as lists for JSON."""

    against: str  # "deflection", "velocity", "frequency" or "stroke"
    x_unit: str
    x: tuple
    force: tuple
    baseline: tuple
    force_unit: str = "N"
    # what ``baseline`` is, for a plot's legend: the baseline model's own force at the place, or, where
    # the baseline has no such place (a frame, a cushion), the reference the shape's curve is read against
    reference: str = BASELINE_REFERENCE

    def to_dict(self) -> dict:
        return {
            "against": self.against,
            "x_unit": self.x_unit,
            "x": list(self.x),
            "force_unit": self.force_unit,
            "force": list(self.force),
            "baseline": list(self.baseline),
            "reference": self.reference,
        }


@dataclass(frozen=True)
class ShapeReading:
    """``place`` in PLACES, ``shape`` in SHAPES, ``sentence``: the reading in an engineer's words with
    units ("the main spring hardens symmetrically beyond +-12 mm (rate x3 at 20 mm)"); ``curves``:
    the fitted curves it was read from; ``numbers``: the figures the sentence quotes, SI, by name."""

    place: str
    shape: str
    sentence: str
    curves: tuple = ()
    numbers: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.place not in PLACES:
            raise ValueError(f"place must be one of {PLACES}, got {self.place!r}")
        if self.shape not in SHAPES:
            raise ValueError(f"shape must be one of {SHAPES}, got {self.shape!r}")

    def to_dict(self) -> dict:
        return {
            "place": self.place,
            "shape": self.shape,
            "sentence": self.sentence,
            "numbers": dict(self.numbers),
            "curves": [c.to_dict() for c in self.curves],
        }


def rates(x, force) -> np.ndarray:
    """Tangent rate dF/dx on the grid ``x`` (increasing) [N per unit of x]."""
    return np.gradient(np.asarray(force, dtype=float), np.asarray(x, dtype=float))


def _side(x, k, sign):
    """(mean rate at the end of one side, where the rate change of that side happens: the |x| at which
    20 % and 80 % of the rise from the middle -- or of the fall, for a side that softens -- are
    reached)."""
    a = np.abs(x)
    sel = (np.sign(x) == sign) | (x == 0)
    xs, ks = a[sel], k[sel]
    order = np.argsort(xs)
    xs, ks = xs[order], ks[order]
    top = xs.max()
    end = float(np.mean(ks[xs >= END_SHARE * top]))
    mid = float(np.mean(ks[xs <= MIDDLE_SHARE * top]))
    sign = 1.0 if end >= mid else -1.0
    rise = np.maximum.accumulate(sign * (ks - mid))
    total = rise[-1]
    if total <= 0:
        return end, (math.nan, math.nan)
    return end, (float(np.interp(0.2 * total, rise, xs)), float(np.interp(0.8 * total, rise, xs)))


def relative_to(x, force, baseline) -> np.ndarray:
    """``force`` as the baseline would be had it been linear: each point scaled by the baseline's
    middle rate times x over the baseline's force there. The class then says what the fit changed
    of the baseline's own form (001's damper is C_1 in rebound and C_2 in compression, its spring
    cubic: neither is a finding), and a linear baseline leaves the curve as it is."""
    x, f, b = (np.asarray(a, dtype=float) for a in (x, force, baseline))
    top = float(np.max(np.abs(x)))
    middle = np.abs(x) <= MIDDLE_SHARE * top
    k_b = float(np.mean(rates(x, b)[middle]))
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = np.where(np.abs(b) > 1e-12 * max(float(np.max(np.abs(b))), 1e-300), k_b * x / b, 1.0)
    if not k_b > 0 or not np.all(np.isfinite(scale)) or np.any(scale <= 0):
        return f
    return f * scale


def classify_curve(x, force, *, against: str = "deflection", baseline=None, rest_rate: float = 0.0) -> tuple[str, dict]:
    """(shape class, numbers) of a total force curve over a symmetric-ish grid ``x`` (increasing, holding
    both signs). Elastic and damping curves read alike: rates in the middle and at each end, a dead
    zone (a sharp rise from next to no rate), a knee (80 % of the rise within ``KNEE_SPAN`` of the side), and for ``against="velocity"`` a stick-slip
    step at zero speed (the force at 1 % of the speed range a tenth of the largest or more; pass ``curve_grid``'s points). Numbers: SI
    rates ``rate_middle``, ``rate_positive``, ``rate_negative``, ``knee_positive``/``knee_negative``
    (where 20 % of the side's rise is reached), ``ratio_positive``/``ratio_negative`` (end rate over
    the middle's). ``baseline``: the baseline's own force at the same points; the class is then read
    from ``relative_to`` (what the fit changed of the baseline's form), the numbers too. ``rest_rate``:
    a dead zone also needs the middle rate below this [N/m] (a spring: the rate that would hold the
    seat's mass at 0.5 Hz; a stiff stop 10x its spring is a knee, not free play)."""
    x, f = np.asarray(x, dtype=float), np.asarray(force, dtype=float)
    if x.ndim != 1 or x.size < 9 or not (x.min() < 0 < x.max()):
        raise ValueError("a curve needs at least 9 points on both sides of zero")
    if baseline is not None:
        f = relative_to(x, f, baseline)
    k = rates(x, f)
    top = float(np.max(np.abs(x)))
    numbers = {}
    if against == "velocity":
        at = STICK_SPEED_SHARE * top
        step = 0.5 * (float(np.interp(at, x, f)) - float(np.interp(-at, x, f)))
        largest = float(np.max(np.abs(f)))
        numbers["force_at_rest_step"] = step
        if largest > 0 and step >= STICK_SHARE * largest:
            numbers["rate_middle"] = float(np.median(k[np.abs(x) > 0.1 * top]))
            return "stick_slip", numbers
    mid = float(np.mean(k[np.abs(x) <= MIDDLE_SHARE * top]))
    k_pos, (kn_p, kn80_p) = _side(x, k, 1.0)
    k_neg, (kn_n, kn80_n) = _side(x, k, -1.0)
    numbers |= {
        "rate_middle": mid,
        "rate_positive": k_pos,
        "rate_negative": k_neg,
        "knee_positive": kn_p,
        "knee_negative": kn_n,
    }
    r_p, r_n = end_ratios(k_pos, k_neg, mid)
    numbers |= {"ratio_positive": r_p, "ratio_negative": r_n}
    sharp = [(b - a) <= KNEE_SPAN * top for a, b in ((kn_p, kn80_p), (kn_n, kn80_n)) if math.isfinite(a)]
    sharp = bool(sharp) and all(sharp)
    if sharp and mid < DEAD_ZONE_SHARE * min(k_pos, k_neg) and (rest_rate <= 0 or mid < rest_rate):
        return "dead_zone", numbers
    shape = side_class(k_pos, k_neg, mid)
    return ("knee" if shape == "hardening" and sharp else shape), numbers


def end_ratios(rate_positive: float, rate_negative: float, rate_middle: float) -> tuple[float, float]:
    """Each end's rate over the middle's (both inf when the middle has next to no rate)."""
    scale = max(abs(rate_positive), abs(rate_negative), abs(rate_middle), 1e-300)
    if rate_middle > 1e-9 * scale:
        return rate_positive / rate_middle, rate_negative / rate_middle
    return math.inf, math.inf


def side_class(rate_positive: float, rate_negative: float, rate_middle: float) -> str:
    """The class of an elastic or damping law from its rate at each side's end and in the middle (or at
    rest): ``asymmetric`` when one side's rate changes by RATE_CHANGE and the other's does not, or the
    two ends' rates differ by SIDE_RATIO; else ``hardening`` / ``softening`` when both change; else
    ``linear``. One rule for every place's curves (``classify_curve``) and the frame's two sides."""
    k_pos, k_neg = rate_positive, rate_negative
    r_p, r_n = end_ratios(k_pos, k_neg, rate_middle)
    harder = (r_p >= RATE_CHANGE, r_n >= RATE_CHANGE)
    softer = (r_p <= 1.0 / RATE_CHANGE, r_n <= 1.0 / RATE_CHANGE)
    side_ratio = max(k_pos, k_neg) / max(min(k_pos, k_neg), 1e-300) if min(k_pos, k_neg) > 0 else math.inf
    if (harder[0] != harder[1] or softer[0] != softer[1]) or side_ratio >= SIDE_RATIO:
        return "asymmetric"
    if all(harder):
        return "hardening"
    if all(softer):
        return "softening"
    return "linear"


def mm(value_m: float) -> str:
    """A deflection in mm for a sentence, 2 significant digits."""
    return f"{value_m * 1e3:.2g} mm"
