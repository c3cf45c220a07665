"""Is a recording in the units it claims? Refusals that say what the values look like and the fix.

Deliberately conservative, from what real seat records look like: seat and cab-floor vertical
accelerations have an RMS of 0.1-3 m/s² (0.01-0.3 g), no mean once gravity is removed, and travel
stays well under 1 m. So:

- time assumed in s whose steps make the rate < 5 Hz while the same steps in ms give 50 Hz-100 kHz
  (steps of 1, 5, 10): milliseconds;
- an acceleration assumed in m/s² with |mean| in 0.9-1.1 and std < 0.5: g with gravity;
- any acceleration with |mean| in 8.8-10.8 m/s² and std < 5 m/s²: gravity included;
- travel with max |travel| > 1 m: mm;
- travel assumed in m (no unit written) with max |travel| > 0.2 m (SEAT_STROKE_MAX_M): beyond any seat
  suspension's stroke (seat suspensions travel +-40 to +-100 mm; 001's limit is 35 mm), so cm or mm.

Where an analysis has a model with end stops (the air seat: identify, diagnose), a travel whose range
exceeds the stop-to-stop travel by more than the buffers' compression is refused too, declared unit or
not (``tuner.problems.physical.refuse_travel_beyond_stops``): that catches a quiet ride's travel
written in cm (0.15 "m"), which is under 0.2 m.

These are refused. A level that is plausible both in m/s² and in g is not: all accelerations
(tuner's signals, or every channel read under its own name by ``tuner metrics``)
assumed in m/s² with an RMS about their mean below 0.3 and |mean| < 0.5 (a quiet train or smooth
road at 0.03 m/s², or a ride in g at 0.03 g) are read as m/s² and warned about
(:func:`ambiguous_level`), with the line that declares the unit. Quiet records are normal; a quiet
record is never refused for being quiet. One lively channel settles it: in g it would be above
2.9 m/s², so the quiet one beside it is taken as m/s² without a word (a base of 0.05 m/s² under a
lively seat is real).

Declaring the unit (header ``base_acc [m/s^2]``, a units row, or ``[units]`` in a map) turns off
the checks and the warning that guess a unit; the gravity check stays, since it holds in any unit.
Gravity is refused only where DC matters (the model is driven by base_acc: simulate, identify,
diagnose); an AC analysis (``tuner metrics``, ``tuner transmissibility``) loads with
``gravity="remove"``: a mean of gravity's size is removed and said (``gravity_means``).
"""

from __future__ import annotations

import numpy as np

from ..errors import RecordingError
from ..units import STANDARD_GRAVITY_M_S2

STANDARD_GRAVITY = STANDARD_GRAVITY_M_S2
G_MEAN_BAND = (0.9, 1.1)  # |mean| of an acceleration in g with gravity
G_MEAN_MAX_STD = 0.5
GRAVITY_MEAN_BAND = (8.8, 10.8)  # |mean| of an acceleration in m/s² with gravity
GRAVITY_MAX_STD = 5.0
AMBIGUOUS_MAX_RMS = 0.3  # as g, 2.9 m/s²: still a seat level (0.1-3 m/s²); above it only m/s² fits
AMBIGUOUS_MAX_MEAN = 0.5  # a larger mean is an offset or gravity, judged by the checks above
TRAVEL_MAX_M = 1.0
SEAT_STROKE_MAX_M = 0.2
MS_FS_MAX_HZ = 5.0
MS_FS_PLAUSIBLE_HZ = (50.0, 1e5)

_ESCAPE = " If the values really are in SI units, say so (header 'name [unit]' or [units] in a map) or load with check_units=False."


def _assumed(how: dict) -> bool:
    return how["unit_from"].startswith("SI")


def check_time_unit(dt: float, source: str, where: str, label: str) -> None:
    fs = 1.0 / dt
    if fs < MS_FS_MAX_HZ and MS_FS_PLAUSIBLE_HZ[0] <= 1000.0 * fs <= MS_FS_PLAUSIBLE_HZ[1]:
        raise RecordingError(
            f"the time step is {dt:.6g} (median), no unit given: in seconds the sampling rate "
            f"would be {fs:.6g} Hz, in milliseconds {1000 * fs:.6g} Hz. This looks like "
            "milliseconds.",
            source=source,
            where=where,
            fix=f"name the unit in the header ('{label} [ms]') or in a map: "
            '[units] time = "ms" (tuner --map MAP.toml).',
        )


def check_units(signals: dict, how: dict, places: dict, rmap) -> None:
    """Refuse values that look like another unit; ``places[name]`` is (file, place in it)."""
    accs = [n for n in ("base_acc", "seat_acc") if signals.get(n) is not None]
    for name in accs:
        x = signals[name]
        source, where = places[name]
        mean, std = float(np.mean(x)), float(np.std(x))
        sign = "-" if mean > 0 else "+"
        if _assumed(how[name]) and G_MEAN_BAND[0] <= abs(mean) <= G_MEAN_BAND[1] and std < G_MEAN_MAX_STD:
            raise RecordingError(
                f"the mean is {mean:.4g} with std {std:.3g}: this looks like g with gravity included, not m/s².",
                source=source,
                where=where,
                fix=f"convert to m/s² without gravity: ({name} {sign} 1) * "
                f'{STANDARD_GRAVITY}; or in a map: [units] {name} = "g" and '
                f"[offset] {name} = {-1.0 if mean > 0 else 1.0}.{_ESCAPE}",
            )
        if GRAVITY_MEAN_BAND[0] <= abs(mean) <= GRAVITY_MEAN_BAND[1] and std < GRAVITY_MAX_STD:
            factor = how[name].get("factor_to_si", 1.0)
            offset = -np.sign(mean) * STANDARD_GRAVITY / factor + how[name].get("offset", 0.0)
            raise RecordingError(
                f"the mean is {mean:.4g} m/s² with std {std:.3g}: gravity is included. This "
                "analysis drives the model with it (simulate, identify, diagnose integrate the "
                "base acceleration), where a constant 9.81 m/s² is a load, not vibration; tuner "
                "metrics and tuner transmissibility remove it themselves.",
                source=source,
                where=where,
                fix=f"subtract gravity: {name} {sign} {STANDARD_GRAVITY} (or subtract "
                f"the record's mean); or in a map: [offset] {name} = {offset:.6g} "
                f"(in {how[name]['unit']}); or load with check_units=False.",
            )
    travel = signals.get("travel")
    if travel is not None:
        peak = float(np.max(np.abs(travel)))
        if _assumed(how["travel"]) and SEAT_STROKE_MAX_M < peak <= TRAVEL_MAX_M:
            source, where = places["travel"]
            unit = "cm" if peak * 1e-2 <= SEAT_STROKE_MAX_M else "mm"
            raise RecordingError(
                f"the largest |travel| is {peak:.4g}, no unit given: as metres that is beyond any "
                f"seat suspension's stroke (under {SEAT_STROKE_MAX_M:g} m); in {unit} it is "
                f"{peak * (1e-2 if unit == 'cm' else 1e-3) * 1e3:.4g} mm.",
                source=source,
                where=where,
                fix=f'say the unit: [units] travel = "{unit}" in a map (--map MAP.toml) or a header '
                f"'travel [{unit}]'; a unit written in the file is always taken as it is.",
            )
        if peak > TRAVEL_MAX_M:
            source, where = places["travel"]
            if not _assumed(how["travel"]):  # a unit written is taken as written: then it is impossible
                raise RecordingError(
                    f"the largest |travel| is {peak:.4g} m in the unit declared, "
                    f"{how['travel']['unit']!r} ({how['travel']['unit_from']}); a seat suspension "
                    f"travels well under {TRAVEL_MAX_M:g} m, so this travel is impossible.",
                    source=source,
                    where=where,
                    fix="check the unit the DAQ writes for travel (a channel set up in mm but "
                    "labelled cm is 10x too large) and correct it, or override it in a map: "
                    '[units] travel = "mm" (--map MAP.toml).',
                )
            raise RecordingError(
                f"the largest |travel| is {peak:.4g} m; a seat suspension travels well "
                f"under {TRAVEL_MAX_M:g} m, so this looks like mm.",
                source=source,
                where=where,
                fix=f'divide travel by 1000: it must be in metres; or in a map: [units] travel = "mm".{_ESCAPE}',
            )


def gravity_means(signals: dict) -> dict:
    """{name: mean [m/s²]} of base_acc and seat_acc whose mean is gravity (the band check_units refuses):
    what an AC analysis (weighting, transmissibility: ``load_recording(gravity="remove")``) removes."""
    out = {}
    for name in ("base_acc", "seat_acc"):
        x = signals.get(name)
        if (
            x is not None
            and GRAVITY_MEAN_BAND[0] <= abs(float(np.mean(x))) <= GRAVITY_MEAN_BAND[1]
            and float(np.std(x)) < GRAVITY_MAX_STD
        ):
            out[name] = float(np.mean(x))
    return out


def ambiguous_level(signals: dict, how: dict, places: dict) -> str | None:
    """A warning (file, channels, levels, the one-line fix) when every acceleration's unit is assumed
    and its level is plausible both in m/s² and in g; None otherwise. Read as m/s², never refused."""
    accs = [n for n in signals if n not in ("time", "travel") and signals[n] is not None]
    if not accs or not all(_assumed(how[n]) for n in accs):
        return None
    if not all(
        float(np.std(signals[n])) < AMBIGUOUS_MAX_RMS and abs(float(np.mean(signals[n]))) < AMBIGUOUS_MAX_MEAN
        for n in accs
    ):
        return None
    levels = ", ".join(f"{n} {float(np.std(signals[n])):.3g} m/s²" for n in accs)
    as_g = ", ".join(f"{float(np.std(signals[n])) * STANDARD_GRAVITY:.3g}" for n in accs)
    source, where = places[accs[0]]
    return (
        f"{source} ({where}): no unit given and the RMS levels ({levels}) fit both m/s² (a quiet ride) and g "
        f"(then {as_g} m/s²): READ AS m/s². If the file is in g, say so: [units] "
        + " and ".join(f'{n} = "g"' for n in accs)
        + " in a map (--map MAP.toml) or a header '"
        + f"{accs[0]} [g]'; if m/s² is right, declare it ('{accs[0]} [m/s^2]') to silence this."
    )
