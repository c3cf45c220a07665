"""Physical ranges of model parameters and simulator settings, as data, checked at every door.

A value outside its range is not a parameter set that could be measured or built: simulating it
gives numbers (e.g. a seat RMS of 1e6 m/s^2 for a negative damping), not an answer. The problem
file reader (fixed values, bounds, initial values), ``tuner simulate --set`` and the notebook API
refuse such values with the range, its unit and the reason. The plausible upper limits are wide
(one to three orders of magnitude above the seat of paper 001, Table 3), so they catch unit slips
(N/mm written as N/m, kN/m written as N/m) without judging a design.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..units import STANDARD_GRAVITY_M_S2


@dataclass(frozen=True)
class Range:
    """lower <= value <= upper (``lower_open``: lower < value), finite, in ``unit`` (SI)."""

    unit: str
    lower: float
    upper: float
    lower_open: bool
    reason: str

    def describe(self) -> str:
        low = f"> {self.lower:g}" if self.lower_open else f">= {self.lower:g}"
        return f"{low} and <= {self.upper:g} {self.unit}"

    def problem(self, value) -> str | None:
        """Why ``value`` is outside the range, or None when it is inside."""
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return f"must be a number in {self.unit}, got {value!r}"
        if not math.isfinite(value):
            return f"must be finite, got {value!r}"
        if value < self.lower or (self.lower_open and value == self.lower):
            return f"{value:g} {self.unit} is not physical: it must be {self.describe()} ({self.reason})"
        if value > self.upper:
            return f"{value:g} {self.unit} is beyond the plausible range {self.describe()} (a unit slip? {self.reason})"
        return None


# The seat of paper 001 (Eq. 1-4); Table 3 values for scale: m 65 kg, K_s1 17.3 kN/m,
# K_s3 9355 kN/m^3, K_b 119 kN/m, C_s 103 N s/m, C_1 654 N s/m, C_2 430 N s/m, F_0 12.8 N.
SEAT = {
    "m": Range("kg", 0.0, 1000.0, True, "a suspended mass is positive; seat plus occupant is well below a tonne"),
    "K_s1": Range("N/m", 0.0, 1e7, False, "a spring stiffness cannot be negative"),
    "K_s3": Range("N/m^3", 0.0, 1e12, False, "a hardening cubic stiffness cannot be negative"),
    "K_b1": Range(
        "N/m", 0.0, 1e9, True, "the bushings act in series (K_b1 K_b2 / (K_b1 + K_b2)): each must be positive"
    ),
    "K_b2": Range(
        "N/m", 0.0, 1e9, True, "the bushings act in series (K_b1 K_b2 / (K_b1 + K_b2)): each must be positive"
    ),
    "C_s": Range("N s/m", 0.0, 1e5, False, "a damping coefficient cannot be negative (it would feed energy in)"),
    "C_1": Range("N s/m", 0.0, 1e5, True, "the bushing deflection relaxes at K_b / C_1, so C_1 must be positive"),
    "C_2": Range("N s/m", 0.0, 1e5, True, "the bushing deflection relaxes at K_b / C_2, so C_2 must be positive"),
    "F_0": Range("N", 0.0, 1e4, False, "a friction force magnitude cannot be negative"),
}

MODELS = {"seat": SEAT}


def ranges(model: str) -> dict:
    """{parameter: Range} of ``model``: the seat's above; other models declare theirs with their
    parameters (``lower``/``upper`` of e.g. ``tuner.models.air_seat.AIR_SEAT_PARAMETERS``)."""
    if model not in MODELS:
        from ..models.problem_models import model_spec

        MODELS[model] = {
            name: Range(p.unit, p.lower, p.upper, False, p.description)
            for name, p in model_spec(model).PARAMETERS_BY_NAME.items()
        }
    return MODELS[model]


# [simulator] settings of a problem file: the only keys simulate_seat takes besides the parameters
SIMULATOR = {
    "max_step_s": Range("s", 0.0, 1.0, True, "an integration step is a positive time, at most the sample interval"),
    "friction_width_m_s": Range("m/s", 0.0, 1.0, True, "the friction smoothing width is a positive speed"),
}


def parameter_problem(name: str, value, model: str = "seat") -> str | None:
    """Why ``value`` [SI] is not a physical value of ``model``'s parameter ``name``, or None."""
    rng = ranges(model).get(name)
    return None if rng is None else rng.problem(value)


def bounds_problem(name: str, lower, upper, model: str = "seat") -> str | None:
    """Why the bounds [lower, upper] (SI) are not inside the physical range, or None."""
    for which, value in (("lower bound", lower), ("upper bound", upper)):
        why = parameter_problem(name, value, model)
        if why:
            return f"{which}: {why}"
    return None


def simulator_problem(key: str, value, sample_interval_s: float | None = None) -> str | None:
    """Why a [simulator] setting is refused (unknown key, not physical, step above the sample
    interval), or None."""
    rng = SIMULATOR.get(key)
    if rng is None:
        return f"is not a simulator setting (known: {', '.join(SIMULATOR)})"
    why = rng.problem(value)
    if why:
        return why
    if key == "max_step_s" and sample_interval_s is not None and value > sample_interval_s * (1 + 1e-12):
        return (
            f"{value:g} s is longer than the records' sample interval {sample_interval_s:g} s; the simulator "
            "would silently step at the sample interval instead"
        )
    return None


def refuse_unphysical(values: dict, where: str, model: str = "seat") -> None:
    """Raise TunerInputError for the first of ``values`` (name -> SI value) outside its range."""
    from ..errors import TunerInputError

    for name, value in values.items():
        why = parameter_problem(name, value, model)
        if why:
            rng = ranges(model)[name]
            raise TunerInputError(f"{name}: {why}", where=where, fix=f"give {name} a value {rng.describe()}")


# A seat or cab floor never sees 1000 g; larger samples are corrupt (a flipped byte, a wrong column)
MAX_ACCELERATION_M_S2 = 1000 * STANDARD_GRAVITY_M_S2
MAX_TRAVEL_M = 10.0


def refuse_unphysical_recording(rec) -> None:
    """Refuse a recording whose samples cannot be a vibration measurement (naming file and channel)."""
    import numpy as np

    from ..errors import RecordingError

    checked = [
        ("base_acc", getattr(rec, "base_acc", None), MAX_ACCELERATION_M_S2, "m/s^2"),
        ("seat_acc", getattr(rec, "seat_acc", None), MAX_ACCELERATION_M_S2, "m/s^2"),
        ("travel", getattr(rec, "travel", None), MAX_TRAVEL_M, "m"),
    ]
    checked += [(n, x, MAX_ACCELERATION_M_S2, "m/s^2") for n, x in getattr(rec, "channels", {}).items()]
    for name, values, limit, unit in checked:
        if values is None:
            continue
        values = np.asarray(values, dtype=float)
        bad = ~np.isfinite(values) | (np.abs(values) > limit)
        if bad.any():
            i = int(np.argmax(bad))
            raise RecordingError(
                f"{name} sample {i} (t = {rec.time[i]:g} s) is {values[i]:g} {unit}, beyond any "
                f"physical {name} (|{name}| <= {limit:g} {unit})",
                source=rec.source,
                where=f"column {name}",
                fix="repair or cut the corrupt samples, or check the column's unit",
            )


# A measured travel beyond a model's own end stops (issue 32, item 4): a unit slip the generic check
# (plausible.SEAT_STROKE_MAX_M, 0.2 m for any seat) lets through, e.g. a quiet ride's +-1.5 mm written in
# cm without a unit and read as +-0.15 m. Only models with stops are judged (002's air seat: its seat
# file's stop heights); 001's seat has none. The margin above the stop-to-stop travel is physical, not
# a tolerance on the unit: rubber buffers compress beyond contact (seat buffers are 20-30 mm thick; the
# air seat's 200 kN/m stop under 5 kN, 8 g on 65 kg, gives 25 mm) on each side, and a travel sensor
# adds noise and drift of a few mm. Unit slips are 10x (mm for cm), 25x (in for mm) or 100x (cm for
# m): any of them on a travel that nears the stops lands far beyond this margin.
STOP_COMPLIANCE_M = 0.025  # each stop's buffer may be squeezed this far past contact
TRAVEL_SENSOR_M = 0.005  # noise and drift of a travel sensor over a record


def end_stops(model):
    """(setup, (lowest, highest) stop position [m] on the travel's axis) of ``model`` (a model name, a
    diagnosis ``Baseline`` or an ``AirSeatSetup``), or None for a model without end stops (001's seat).
    The air seat's stops are pivot-line heights: their difference is the stop-to-stop travel (travel =
    h - h0)."""
    if isinstance(model, str):
        if model != "air_seat":
            return None
        from ..models.air_seat import default_setup

        model = default_setup()
    setup = getattr(model, "setup", model)
    link = getattr(setup, "linkage", None)
    return None if link is None else (setup, (float(link.stops_h[0]), float(link.stops_h[1])))


def refuse_travels_beyond_stops(records, model, seat_flag: str | None = None) -> None:
    """``refuse_travel_beyond_stops`` for each of ``records`` against ``model``'s stops (``end_stops``);
    ``seat_flag``: the option that names another seat file (diagnose's --seat), said in the fix."""
    found = end_stops(model)
    if found is None:
        return
    setup, stops = found
    for rec in records:
        refuse_travel_beyond_stops(rec, stops, f"the air seat ({setup.source})", seat_flag)


def refuse_travel_beyond_stops(rec, stops, model_label: str, seat_flag: str | None = None) -> None:
    """Refuse ``rec`` when its measured travel's range (max - min: the sensor's zero does not matter)
    exceeds the stop-to-stop travel of ``stops`` by more than the buffers' compression and sensor noise
    (STOP_COMPLIANCE_M each side, TRAVEL_SENSOR_M). The message names file, channel, the range, the stops
    in mm and the fix; a unit written in the file is taken as written, and if it still exceeds the
    stops the travel is refused as impossible, with that said."""
    import numpy as np

    from ..errors import RecordingError

    travel = getattr(rec, "travel", None)
    if travel is None or stops is None:
        return
    travel = np.asarray(travel, dtype=float)
    low, high = float(np.min(travel)), float(np.max(travel))
    span = stops[1] - stops[0]
    allowed = span + 2.0 * STOP_COMPLIANCE_M + TRAVEL_SENSOR_M
    if high - low <= allowed:
        return
    read = getattr(rec, "read_as", {}) or {}
    label = read.get("channels", {}).get("travel", "travel")
    origin = read.get("unit_from", {}).get("travel", "SI assumed")
    unit = read.get("units", {}).get("travel", "m")
    mm = 1e3
    other_seat = f"; or, if another seat was measured, give its seat file ({seat_flag} SEAT.toml)" if seat_flag else ""
    said = (
        f"the travel spans {mm * low:.4g} to {mm * high:.4g} mm, a range of {mm * (high - low):.4g} mm, "
        f"but the end stops of {model_label} are {mm * span:.4g} mm apart (at {mm * stops[0]:.4g} and "
        f"{mm * stops[1]:.4g} mm); at most {mm * allowed:.4g} mm can be measured (each buffer squeezed "
        f"{mm * STOP_COMPLIANCE_M:g} mm past contact, {mm * TRAVEL_SENSOR_M:g} mm of sensor noise)"
    )
    if origin.startswith("SI"):
        in_other = ", ".join(
            f"in {u} it would be {mm * (high - low) * f:.3g} mm" for u, f in (("cm", 1e-2), ("mm", 1e-3))
        )
        raise RecordingError(
            f"{said}. No unit is written for travel, so it was read as metres; {in_other}.",
            source=rec.source,
            where=f"column {label}",
            fix=f"declare the unit in the header ('{label} [cm]' or '{label} [mm]') or in a map: "
            '[units] travel = "cm" (--map MAP.toml)' + other_seat,
        )
    raise RecordingError(
        f"{said}. The unit {unit!r} is declared ({origin}) and taken as declared: in it this "
        "travel is impossible for the seat.",
        source=rec.source,
        where=f"column {label}",
        fix="check the unit the DAQ writes for this channel (a channel set up in mm but labelled "
        "cm is 10x too large) and correct it in the file or override it in a map "
        '([units] travel = "mm", --map MAP.toml)' + other_seat,
    )
