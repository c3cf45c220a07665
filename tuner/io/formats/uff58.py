"""Universal File Format (``.uff``, ``.unv``) dataset 58 through pyuff.

Time responses (function type 1, evenly spaced) become channels named by their first ID line
(``id1``); their abscissa increment [s] is the sampling rate and the ordinate unit label the
unit. Measured FRFs (function type 4 and others) are read by :func:`read_frfs`, not as recordings.
"""
from __future__ import annotations

import os

import numpy as np

from ...errors import RecordingError
from ..limits import check_bytes, check_rate, human, memory_fence
from . import IndexPlaces, StatedRates, Table, vector

TIME_RESPONSE = 1
# pyuff reads and parses the whole file at once: measured 17 bytes of memory per byte of an ASCII
# UFF58 (tracemalloc), so the file's size is its cost, judged before pyuff starts.
MEMORY_PER_FILE_BYTE = 20


def _sets(file, source):
    import pyuff
    size = os.path.getsize(file)
    check_bytes(size * MEMORY_PER_FILE_BYTE, f"reading a UFF file of {human(size)} (about {MEMORY_PER_FILE_BYTE} "
                "bytes of memory per byte)", RecordingError, source=source,
                fix="export the time histories as HDF5, MAT or NPZ, or cut them into shorter files")
    try:
        with memory_fence():
            sets = pyuff.UFF(str(file)).read_sets()
    except Exception as err:  # pyuff raises bare Exception on files it cannot parse
        raise RecordingError(f"is not a readable UFF file ({type(err).__name__}: {err}).", source=source,
                             fix="re-export it as UFF dataset 58, or export CSV.") from err
    sets = [sets] if isinstance(sets, dict) else list(sets)
    return [s for s in sets if s.get("type") == 58]


def read(file, source, rmap, wanted=None) -> Table:
    arrays, units, rates = {}, {}, {}
    other = 0
    for s in _sets(file, source):
        if s.get("func_type") != TIME_RESPONSE:
            other += 1
            continue
        name = str(s.get("id1", "")).strip() or f"node{s.get('rsp_node')}:{s.get('rsp_dir')}"
        if name in arrays:
            raise RecordingError(f"two type-58 time responses are both named {name!r} (id1).", source=source,
                                 fix="give every channel its own first ID line when exporting.")
        arrays[name] = np.asarray(s["data"])
        unit = str(s.get("ordinate_axis_units_lab", "")).strip()
        if unit:
            units[name] = unit
        if s.get("abscissa_spacing", 1) and s.get("abscissa_inc"):
            rates[name] = s["abscissa_inc"]
    if not arrays:
        said = f" ({other} type-58 sets are FRFs or spectra, not time responses)" if other else ""
        raise RecordingError(f"holds no type-58 time responses{said}.", source=source,
                             fix="export the time histories (function type 1); read FRFs with "
                                 "tuner.io.formats.uff58.read_frfs.")
    rates = StatedRates(rates, lambda name, inc: _rate(inc, name, source))

    def load(name):
        rates.note(name)
        return vector(name, arrays[name], source, "channel")

    return Table(names=list(arrays), load=load, places=IndexPlaces("channel"), kind="channel", units=units,
                 fs_hz=rates, meta={"format": "uff58"})


def _rate(increment, name, source) -> float:
    """1 / the abscissa increment [s], in the range a rig samples at, or a refusal naming the set."""
    try:
        fs = 1.0 / float(increment)
    except (TypeError, ValueError, ZeroDivisionError, OverflowError):
        raise RecordingError(f"its abscissa increment is {increment!r}, not a step in seconds.", source=source,
                             where=f"channel {name!r}", fix="re-export it as UFF dataset 58 with the time step.") from None
    check_rate(fs, f"its rate 1/abscissa increment ({float(increment):g} s)", RecordingError, source=source,
               where=f"channel {name!r}")
    return fs


def read_frfs(path) -> dict:
    """Measured FRFs of a UFF file: {id1: (frequency [Hz], complex values, unit label)}."""
    out = {}
    for s in _sets(path, str(path)):
        if s.get("func_type") != TIME_RESPONSE:
            out[str(s.get("id1", "")).strip()] = (np.asarray(s["x"], dtype=float), np.asarray(s["data"]),
                                                  str(s.get("ordinate_axis_units_lab", "")).strip())
    return out
