"""What a shape's reading needs to know of the records: the ranges they cover (``reading_context``).

A fitted shape is read over the travel, speeds, accelerations and band the records reach, not over
a range picked per case: outside it the fit says nothing. Keys (SI): ``travel_max_m`` (largest
|travel|), ``velocity_max_m_s`` (largest |relative velocity|, the travel's central difference),
``seat_acc_max_m_s2`` (largest |seat acceleration|), ``fs_hz``, ``band_hz`` ((low, high): the input
band, default 0.5 Hz to the smaller of 30 Hz and 0.4 fs). A reader given fewer keys falls back on
``DEFAULT_TRAVEL_M`` and ``DEFAULT_VELOCITY_M_S`` (those of ``shapes.library`` on main: 20 mm,
0.3 m/s) and, for the acceleration, on ``acceleration_scale``: what a sine of those ranges reaches.
"""
from __future__ import annotations

import numpy as np

BAND_LOW_HZ = 0.5           # the field records' input band (tuner.datasets.field's road spectra)
BAND_HIGH_HZ = 30.0
DEFAULT_TRAVEL_M = 0.02
DEFAULT_VELOCITY_M_S = 0.3


def ranges(context: dict) -> tuple[float, float]:
    """(travel_max_m, velocity_max_m_s) of ``context``, the defaults where absent."""
    context = context or {}
    return (float(context.get("travel_max_m") or DEFAULT_TRAVEL_M),
            float(context.get("velocity_max_m_s") or DEFAULT_VELOCITY_M_S))


def acceleration_scale(context: dict) -> float:
    """``seat_acc_max_m_s2`` of ``context``, else v_max^2 / x_max of its ranges (a sine's peak
    acceleration from its peak speed and travel) [m/s^2]."""
    if (context or {}).get("seat_acc_max_m_s2"):
        return float(context["seat_acc_max_m_s2"])
    travel, speed = ranges(context)
    return speed * speed / travel


def reading_context(records) -> dict:
    """The ranges ``records`` (with ``travel`` and ``seat_acc``) cover, as the keys above."""
    records = tuple(records)
    if not records:
        raise ValueError("a reading context needs at least one record")
    fs = float(records[0].fs_hz)
    travel = [np.asarray(r.travel, dtype=float) for r in records if r.travel is not None]
    if not travel:
        raise ValueError("a reading context needs records with travel")
    return {"travel_max_m": float(max(np.max(np.abs(t)) for t in travel)),
            "velocity_max_m_s": float(max(np.max(np.abs(np.gradient(t))) * fs for t in travel)),
            "seat_acc_max_m_s2": float(max(np.max(np.abs(r.seat_acc)) for r in records)),
            "fs_hz": fs, "band_hz": (BAND_LOW_HZ, min(BAND_HIGH_HZ, 0.4 * fs))}
