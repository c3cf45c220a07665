"""The few units a suspension engineer writes, and their factors to SI."""

from __future__ import annotations

STANDARD_GRAVITY_M_S2 = 9.80665  # g_n (CGPM 1901): the one gravity of every model, reading and check

# unit as written -> (SI unit, factor: value_SI = value * factor)
_UNITS = {
    "kg": ("kg", 1.0),
    "N": ("N", 1.0),
    "kN": ("N", 1e3),
    "N/m": ("N/m", 1.0),
    "kN/m": ("N/m", 1e3),
    "N/mm": ("N/m", 1e3),
    "N/m^3": ("N/m^3", 1.0),
    "kN/m^3": ("N/m^3", 1e3),
    "N/m3": ("N/m^3", 1.0),
    "kN/m3": ("N/m^3", 1e3),
    "N s/m": ("N s/m", 1.0),
    "N*s/m": ("N s/m", 1.0),
    "N·s/m": ("N s/m", 1.0),
    "Ns/m": ("N s/m", 1.0),
    "kN s/m": ("N s/m", 1e3),
    "kN*s/m": ("N s/m", 1e3),
    "kN·s/m": ("N s/m", 1e3),
    "m": ("m", 1.0),
    "mm": ("m", 1e-3),
    "m/s": ("m/s", 1.0),
    "mm/s": ("m/s", 1e-3),
    "s": ("s", 1.0),
    "Hz": ("Hz", 1.0),
    "-": ("-", 1.0),
}


def _canonical(unit: str) -> str:
    return " ".join(unit.replace("·", " ").replace("*", " ").split()).replace("Ns/m", "N s/m")


def to_si(value: float, unit: str, expected_si: str) -> float:
    """value in ``unit`` -> value in ``expected_si``; ValueError naming the units if they do not fit."""
    entry = _UNITS.get(unit) or _UNITS.get(_canonical(unit))
    if entry is None:
        known = sorted(u for u, (si, _) in _UNITS.items() if si == expected_si)
        raise ValueError(f"unknown unit {unit!r}; for this quantity use one of {known}")
    si, factor = entry
    if si != expected_si:
        known = sorted(u for u, (s, _) in _UNITS.items() if s == expected_si)
        raise ValueError(f"unit {unit!r} is {si}, but this quantity is {expected_si}; use one of {known}")
    return float(value) * factor


def from_si(value: float, unit: str) -> float:
    entry = _UNITS.get(unit) or _UNITS[_canonical(unit)]
    return float(value) / entry[1]


def unit_suffix(unit: str) -> str:
    """An SI unit as a column-name suffix: 'N s/m' -> 'Ns_per_m', 'N/m^3' -> 'N_per_m3', '-' -> ''."""
    unit = (unit or "").strip()
    if unit in ("", "-"):
        return ""
    log = unit.startswith("log10 ")
    if log:
        unit = unit[len("log10 ") :]
    text = unit.replace(" ", "").replace("^", "").replace("**", "").replace(".", "").replace("/", "_per_")
    return ("log10_" if log else "") + text


def column_name(name: str, unit: str) -> str:
    """The one table-column convention of tuner: ``name`` with its unit suffix ('C_1' -> 'C_1_Ns_per_m'),
    unless the name already ends with it ('gap_m' stays 'gap_m'); dimensionless names stay bare."""
    suffix = unit_suffix(unit)
    return name if not suffix or name.endswith("_" + suffix) else f"{name}_{suffix}"
