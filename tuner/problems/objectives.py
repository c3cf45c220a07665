"""Objectives and constraints over simulated outputs, vectorised over a population.

Every objective maps the simulated outputs of N parameter sets on each record (arrays (N, T))
and the measured records to N values; smaller is better. Constraints map to N values that are
feasible when <= 0. Registries at the bottom are what problem files name.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..signals.spectra import band_rms, third_octave_bands
from ..signals.weighting import weighted_rms


def _rms(a, axis=-1):
    return np.sqrt(np.mean(np.square(a), axis=axis))


def _transient(record, skip_s):
    return int(round(skip_s * record.fs_hz))


@dataclass(frozen=True)
class RmsMatch:
    """Eq. 5 of 001: J_I = (RMS_sim - RMS_test)^2 of the seat acceleration [(m/s^2)^2], summed
    over records. A single number per record: it cannot pin eight parameters down (see the
    identifiability report)."""
    skip_s: float = 0.0
    needs = ("seat_acc",)
    needs_measured = True

    def __call__(self, sims, records):
        total = 0.0
        for sim, rec in zip(sims, records):
            k = _transient(rec, self.skip_s)
            total = total + (_rms(sim["seat_acc"][:, k:]) - _rms(rec.seat_acc[k:])) ** 2
        return total


@dataclass(frozen=True)
class TimeResidual:
    """Normalised time-domain residual of the seat acceleration [-], averaged over records:
    sum (a_sim - a_meas)^2 / sum (a_meas - mean)^2. 0 is a perfect fit, 1 is no better than
    the mean."""
    skip_s: float = 1.0
    needs = ("seat_acc",)
    needs_measured = True

    def residuals(self, sims, records):
        """(N, M) residual vectors whose squared sum is this objective (for least-squares solvers)."""
        parts = []
        for sim, rec in zip(sims, records):
            k = _transient(rec, self.skip_s)
            meas = rec.seat_acc[k:]
            scale = np.sqrt(np.sum((meas - meas.mean()) ** 2) * len(records))
            parts.append((sim["seat_acc"][:, k:] - meas) / scale)
        return np.concatenate(parts, axis=-1)

    def __call__(self, sims, records):
        return np.sum(self.residuals(sims, records) ** 2, axis=-1)


@dataclass(frozen=True)
class LogPsd:
    """Mean squared level error over one-third-octave bands [dB^2], averaged over records:
    mean_b (10 log10(P_sim,b / P_meas,b))^2, bands with centres in [f_lo_hz, f_hi_hz]."""
    f_lo_hz: float = 0.5
    f_hi_hz: float = 40.0
    skip_s: float = 1.0
    needs = ("seat_acc",)
    needs_measured = True

    def __call__(self, sims, records):
        total = 0.0
        for sim, rec in zip(sims, records):
            k = _transient(rec, self.skip_s)
            bands = third_octave_bands(self.f_lo_hz, min(self.f_hi_hz, rec.fs_hz / 2.5))
            p_meas = band_rms(rec.seat_acc[k:], rec.fs_hz, bands) ** 2
            p_sim = band_rms(sim["seat_acc"][:, k:], rec.fs_hz, bands) ** 2
            with np.errstate(divide="ignore", invalid="ignore"):
                err = 10 * np.log10(np.maximum(p_sim, 1e-300) / np.maximum(p_meas, 1e-300))
            total = total + np.mean(err ** 2, axis=-1)
        return total / len(records)


@dataclass(frozen=True)
class WeightedRms:
    """Eq. 7/11 of 001: frequency-weighted RMS seat acceleration [m/s^2], averaged over records.
    ``weighting``: 'paper' (Eq. 8, as the paper computes) or 'wk' (ISO 2631-1)."""
    weighting: str = "paper"
    skip_s: float = 0.0
    needs = ("seat_acc",)
    needs_measured = False

    def __call__(self, sims, records):
        total = 0.0
        for sim, rec in zip(sims, records):
            k = _transient(rec, self.skip_s)
            total = total + weighted_rms(sim["seat_acc"][:, k:], rec.fs_hz, self.weighting)
        return total / len(records)


@dataclass(frozen=True)
class WeightedSum:
    """sum_i w_i J_i of other objectives (each in its own unit; weights make them commensurate)."""
    terms: tuple = field(default_factory=tuple)      # ((weight, objective), ...)
    needs_measured = True

    @property
    def needs(self):
        return tuple(sorted({o for _, term in self.terms for o in term.needs}))

    def __call__(self, sims, records):
        return sum(w * term(sims, records) for w, term in self.terms)


@dataclass(frozen=True)
class TravelRatio:
    """Eq. 12 of 001: sigma(f_d) / [f_d] <= max_ratio, worst record. Returns the ratio [-]; the
    constraint value is ratio - max_ratio (<= 0 feasible)."""
    limit_m: float = 0.035
    max_ratio: float = 1.0 / 3.0
    needs = ("travel",)

    name = "travel_ratio"

    def ratio(self, sims, records):
        return np.max([np.std(sim["travel"], axis=-1) for sim in sims], axis=0) / self.limit_m

    def __call__(self, sims, records):
        return self.ratio(sims, records) - self.max_ratio


OBJECTIVES = {
    "rms_match": RmsMatch,
    "time_residual": TimeResidual,
    "log_psd": LogPsd,
    "wrms": WeightedRms,
}
CONSTRAINTS = {
    "travel_ratio": TravelRatio,
}
UNITS = {"rms_match": "(m/s^2)^2", "time_residual": "-", "log_psd": "dB^2", "wrms": "m/s^2",
         "weighted_sum": "-", "travel_ratio": "-"}
