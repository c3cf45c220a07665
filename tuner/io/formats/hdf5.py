"""HDF5 (``.h5``, ``.hdf5``): every numeric vector dataset, named by its path without the leading '/'.

A dataset's ``units`` (or ``unit``) attribute is taken as its unit, and ``fs_hz`` (or
``sampling_rate_hz``) as its sampling rate. Without a map a dataset is matched by its path or by
its last part (``run1/base_acc`` is ``base_acc``).

Listing reads metadata only (names, shapes, types, small attributes); a dataset's values are read
when tuner loads it, after its shape and cost were judged (tuner.io.limits): a 23 KB file can hold
an unwritten 40000 x 40000 gzip dataset, 11.9 GiB if read, and nobody named it.
"""
from __future__ import annotations

import numpy as np

from ...errors import RecordingError
from ..limits import check_rate, memory_fence
from . import IndexPlaces, StatedRates, Table, check_vector_cost, vector

# h5py's answers to a damaged file: OSError mostly, and these from deeper in its object layer;
# MemoryError when the memory fence stops an allocation the file's damage asked for
H5_ERRORS = (OSError, RuntimeError, KeyError, ValueError, TypeError, MemoryError)
# units and rates are a word or a number; a bigger attribute is not one of them and is not read
MAX_ATTRIBUTE_ELEMENTS = 64


def _text(value):
    if isinstance(value, bytes):
        return value.decode("utf-8", "replace")
    if isinstance(value, np.ndarray) and value.dtype.kind in "US" and value.size == 1:
        return _text(value.reshape(-1)[0])
    return value if isinstance(value, str) else None


def _attribute(obj, *names):
    """The first of the attributes ``names`` that is present and small, read; else None."""
    for name in names:
        if name in obj.attrs:
            shape = obj.attrs.get_id(name).shape
            if int(np.prod(shape or (1,))) <= MAX_ATTRIBUTE_ELEMENTS:
                return obj.attrs[name]
    return None


def _rate(value, name, source, word):
    """A stated sampling rate as a float in the plausible range, or a refusal naming the dataset."""
    try:
        fs = float(np.asarray(value).reshape(-1)[0])
    except (TypeError, ValueError, IndexError):
        raise RecordingError(f"its attribute fs_hz is {value!r}, not a number.", source=source,
                             where=f"{word} {name!r}", fix="store the sampling rate [Hz] as a number.") from None
    check_rate(fs, "its attribute fs_hz", RecordingError, source=source, where=f"{word} {name!r}")
    return fs


def hdf5_table(file, source, word="dataset") -> Table:
    import h5py

    shapes, units, stated = {}, {}, {}
    try:
        with memory_fence(), h5py.File(file, "r") as h5:
            def visit(name, obj):
                if isinstance(obj, h5py.Dataset) and obj.dtype.kind in "biuf" and obj.ndim <= 2:
                    shapes[name] = (obj.shape, obj.dtype.name)
                    unit = _text(_attribute(obj, "units", "unit"))
                    if unit:
                        units[name] = unit
                    fs = _attribute(obj, "fs_hz", "sampling_rate_hz")
                    if fs is not None:
                        stated[name] = fs
            h5.visititems(visit)
    except H5_ERRORS as err:
        raise RecordingError(f"is not a readable HDF5 file ({err}).", source=source,
                             fix="re-export it, or export CSV.") from err
    if not shapes:
        raise RecordingError("holds no numeric datasets.", source=source,
                             fix="store each signal as a numeric vector dataset (time, base_acc, seat_acc, travel).")
    rates = StatedRates(stated, lambda name, value: _rate(value, name, source, word))

    def load(name):
        shape, dtype = shapes[name]
        check_vector_cost(name, shape, dtype, source, word)
        rates.note(name)
        try:
            with memory_fence(), h5py.File(file, "r") as h5:
                values = h5[name][()]
        except H5_ERRORS as err:
            raise RecordingError(f"cannot be read ({err}).", source=source, where=f"{word} {name!r}",
                                 fix="re-export the file; its data is damaged.") from err
        return vector(name, values, source, word)

    return Table(names=list(shapes), load=load, places=IndexPlaces(word), kind=word, units=units, fs_hz=rates,
                 meta={"format": "hdf5"})


def read(file, source, rmap, wanted=None) -> Table:
    return hdf5_table(file, source)
