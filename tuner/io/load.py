"""Load recordings from DAQ exports, judged at the door, and say how each was read.

Signals and units in tuner (SI, uniformly sampled):

=============  =======  ========================================================
name           unit     meaning
=============  =======  ========================================================
``time``       s        sample times, strictly increasing, uniform step
``base_acc``   m/s²     seat base / cab floor acceleration, vertical, no gravity
``seat_acc``   m/s²     seat pan acceleration, vertical, no gravity
``travel``     m        suspension travel, seat minus base
=============  =======  ========================================================

``time`` (or a sampling rate) and ``base_acc`` are always required; ``require=`` may add
``seat_acc`` and ``travel``.

Any channels (``channels="any"``, what ``tuner metrics`` asks for): a file with neither ``base_acc``
nor ``seat_acc`` is read with every other channel as an acceleration under its own name (its bare
name: ``acc [g]`` is ``acc``), in ``Recording.channels`` [m/s²]; units as for the signals (header,
units row, ``[units] NAME`` in a map). Only ``time`` (or a rate) is then required. A file with either
role is read exactly as with ``channels="roles"`` (the default, what every analysis uses).

Formats (one reader each in :mod:`tuner.io.formats`): delimited text ``.csv .tsv .txt .dat``
(pandas; ``,`` ``;`` tab ``|`` delimiters and decimal commas; metadata lines before the header),
MATLAB ``.mat`` v4-v7 (scipy) and v7.3 (h5py), HDF5 ``.h5 .hdf5``, NI ``.tdms`` (npTDMS, waveform
timing), UFF ``.uff .unv`` dataset 58 time responses (pyuff), ASAM MDF ``.mf4 .mdf`` (asammdf; one time
raster per channel group), NumPy ``.npz``.

Names and units
    Without a map, a channel is found by its exact name (``time``) or its name with a unit
    (``time [ms]``, ``base_acc (g)``); the unit is honoured. HDF5 and TDMS channels are also found
    by their last path part, with the unit the file states. A *recording map* (:mod:`tuner.io.maps`,
    ``--map MAP.toml``) names the channels, units, scale and offset, dialect, sampling rate and
    per-channel files. What was assumed is kept in ``Recording.read_as`` and said by
    ``Recording.describe()`` ("SI assumed: no units in file or map").

Checks, in order; each failure raises one :class:`~tuner.errors.RecordingError` naming the file,
the place (text: the 1-based line and the column; binary: the field and the 0-based index) and
the fix: the file exists, has a known extension and is not empty; the required channels are
present (a misspelt name gets "did you mean ...?", a misspelt optional one a ``UserWarning``);
every cell is a number and finite (the earliest bad line over all channels is reported; with ``[read]
max_gap_s`` in a map, short gaps are bridged instead, :mod:`tuner.io.gaps`); at least 2 samples; ``time`` strictly increasing and uniform
(``TIME_JITTER_TOL``); a clock's rate (epoch time) rounded, said in ``read_as["notes"]``
(``CLOCK_STEP_RTOL``); ``min_fs_hz``, ``min_duration_s``; accelerations not constant; and with
``check_units=True`` the plausibility of the units (:mod:`tuner.io.plausible`): an impossible
level is refused, an ambiguous one read as SI and warned (``read_as["warnings"]``).

Costs, before they are paid (:mod:`tuner.io.limits`): a binary reader lists a file's channels from
its metadata and reads a channel only when it is one of the signals, after its size (from the file's
shapes, headers or lengths) was judged against ``TUNER_MAX_BYTES`` (2 GiB of float64 by default);
text and UFF files are priced by their size, text lines and columns are bounded before the file is
read whole, resampled lengths are priced before resampling, and stated rates must lie in 1 Hz to 1 MHz.
"""

from __future__ import annotations

import difflib
import math
import os
import warnings
from pathlib import Path

import numpy as np

from ..errors import RecordingError
from .formats import EXTENSIONS, reader_for
from .gaps import bridge_gaps, refuse_first_bad
from .maps import NO_MAP, as_map, other_channel_keys, refuse_channel_key
from .plausible import STANDARD_GRAVITY, ambiguous_level, check_time_unit, gravity_means
from .plausible import check_units as _check_units
from .recording import Recording
from .units import (
    DYNO_AS_RECORDED,
    DYNO_QUANTITIES,
    SI_UNITS,
    UnitProblem,
    si_factor,
    si_unit,
    split_header_unit,
    time_unit_in_name,
)

__all__ = ["load_recording", "load_recordings", "KNOWN_SIGNALS", "UNITS", "TIME_JITTER_TOL", "STANDARD_GRAVITY"]

KNOWN_SIGNALS = ("time", "base_acc", "seat_acc", "travel")
UNITS = dict(SI_UNITS)
ALWAYS_REQUIRED = ("time", "base_acc")
ROLES = ("base_acc", "seat_acc")
CHANNEL_MODES = ("roles", "any")
GRAVITY_MODES = ("refuse", "remove")
TIME_JITTER_TOL = 1e-3
# A time column whose values cannot resolve its own step to CLOCK_STEP_RTOL is a clock (UNIX epoch
# seconds: float64 holds 1.7e9 s to 2.4e-7 s, so 200 Hz reads as 199.995 Hz). Its rate is the
# median step's, rounded to the nearest whole Hz when that is within RATE_ROUNDING_RTOL (0.1 %: the
# median step of an epoch clock at 2 kHz is uncertain by 0.05 %; no DAQ rate lies within 0.1 % of a
# whole number without being it), and time is re-based to start at 0, the clock's start noted.
CLOCK_STEP_RTOL = 1e-9
RATE_ROUNDING_RTOL = 1e-3
# a dyno's channels (tuner damper judges them itself): a constant temperature or command is normal
DYNO_CHANNELS = (*DYNO_QUANTITIES, *DYNO_AS_RECORDED)
_COLUMNS_HELP = ", ".join(f"{n} [{u}]" for n, u in UNITS.items())


# ---------------------------------------------------------------- public API


def load_recording(
    path,
    *,
    require=("base_acc",),
    min_duration_s: float | None = None,
    min_fs_hz: float | None = None,
    check_units: bool = True,
    recording_map=None,
    channels: str = "roles",
    gravity: str = "refuse",
) -> Recording:
    """Read one recording and check it; see the module docstring.

    require:        signals that must be present besides ``time`` and ``base_acc``
                    (``"seat_acc"``, ``"travel"``); a single name may be given as a string.
    min_duration_s: refuse recordings shorter than this [s] (e.g. what a metric needs).
    min_fs_hz:      refuse sampling rates below this [Hz] (e.g. what a weighting needs).
    check_units:    refuse signals whose values look like another unit than the one assumed.
    recording_map:  a map file path or :class:`~tuner.io.maps.RecordingMap` (channels, units, dialect).
    channels:       "roles" (base_acc required) or "any": a file without base_acc and seat_acc gives its
                    other channels as accelerations in ``Recording.channels``; ``require`` then asks
                    only for time (see the module docstring).
    gravity:        "refuse" (base_acc/seat_acc with gravity in them are refused with the fix: the model
                    is driven by them) or "remove" (for an AC analysis, weighting or transmissibility: a
                    mean of gravity's size is subtracted and said in ``read_as["notes"]`` and
                    ``read_as["mean_removed_m_s2"]``; smaller means are left as they are).

    Raises ``RecordingError`` (a ``ValueError``) for a file or map that cannot be used as it is,
    and ``TypeError``/``ValueError`` for bad arguments.
    """
    required = _required_names(require)
    if channels not in CHANNEL_MODES:
        raise ValueError(f"channels must be one of {CHANNEL_MODES}, got {channels!r}")
    min_duration_s = _optional_positive("min_duration_s", min_duration_s)
    min_fs_hz = _optional_positive("min_fs_hz", min_fs_hz)
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a str or os.PathLike, got {type(path).__name__}")
    rmap = as_map(recording_map)
    if rmap.fs_hz is not None:
        required = tuple(n for n in required if n != "time")
    source = str(path)
    own = [n for n in KNOWN_SIGNALS if n not in rmap.files and not (n == "time" and rmap.fs_hz is not None)]
    any_channels = channels == "any" and not any(n in rmap.files for n in ROLES)
    main_part = _read_part(
        Path(path), source, rmap, own, tuple(n for n in required if n in own), main=True, any_channels=any_channels
    )
    if not main_part.get("others"):
        for section, name in other_channel_keys(rmap):  # a map for roles names only tuner's signals
            refuse_channel_key(rmap.source, section, name)
    parts = _by_rate(main_part)
    for name, extra in rmap.files.items():
        parts += _by_rate(_read_part(Path(extra), extra, rmap, [name, "time"], (name,), main=False))
    if gravity not in GRAVITY_MODES:
        raise ValueError(f"gravity must be one of {GRAVITY_MODES}, got {gravity!r}")
    return _assemble(parts, source, rmap, min_duration_s, min_fs_hz, check_units, gravity)


def load_recordings(
    paths,
    *,
    require=("base_acc",),
    min_duration_s: float | None = None,
    min_fs_hz: float | None = None,
    check_units: bool = True,
    recording_map=None,
) -> list[Recording]:
    """Load several recordings with the same checks and map; every bad file is reported, in one error.

    With one bad file its own ``RecordingError`` is raised; with several, one ``RecordingError``
    lists them all, one per line. A bad map is reported once.
    """
    if isinstance(paths, (str, os.PathLike)):
        raise TypeError("load_recordings takes a list of paths; use load_recording for one file")
    paths = list(paths)
    if not paths:
        raise RecordingError("no recording files given.", fix="pass at least one .csv, .mat or .npz file.")
    rmap = as_map(recording_map)
    recordings, errors = [], []
    for path in paths:
        try:
            recordings.append(
                load_recording(
                    path,
                    require=require,
                    min_duration_s=min_duration_s,
                    min_fs_hz=min_fs_hz,
                    check_units=check_units,
                    recording_map=rmap,
                )
            )
        except RecordingError as err:
            errors.append(err)
    if len(errors) == 1:
        raise errors[0]
    if errors:
        listing = "\n".join(f"  - {e}" for e in errors)
        raise RecordingError(f"{len(errors)} of {len(paths)} recordings cannot be used:\n{listing}")
    return recordings


# ---------------------------------------------------------------- arguments


def _required_names(require) -> tuple[str, ...]:
    if isinstance(require, str):
        require = (require,)
    try:
        names = tuple(require)
    except TypeError:
        raise TypeError(
            f"require must be a tuple of signal names, e.g. ('base_acc', 'seat_acc'); got {require!r}"
        ) from None
    for name in names:
        if name not in KNOWN_SIGNALS:
            close = difflib.get_close_matches(str(name), KNOWN_SIGNALS, n=1)
            hint = f" Did you mean {close[0]!r}?" if close else ""
            raise ValueError(f"require: unknown signal {name!r}; choose from {KNOWN_SIGNALS}.{hint}")
    return ALWAYS_REQUIRED + tuple(n for n in dict.fromkeys(names) if n not in ALWAYS_REQUIRED)


def _optional_positive(name: str, value):
    if value is None:
        return None
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a number or None, got {value!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be a positive finite number or None, got {value!r}")
    return value


# ---------------------------------------------------------------- one file


def _open(file: Path, source: str):
    if not file.exists():
        raise RecordingError(
            "file not found.", source=source, fix=f"check the path (relative paths start at {os.getcwd()})."
        )
    if file.is_dir():
        raise RecordingError(
            "is a directory, not a recording file.",
            source=source,
            fix="give the path of a .csv, .mat or .npz file inside it.",
        )
    reader = reader_for(file)
    if reader is None:
        raise RecordingError(
            f"unknown extension {file.suffix or '(none)'!r}; tuner reads {', '.join(EXTENSIONS)}.",
            source=source,
            fix=f"export the recording as CSV with the columns {_COLUMNS_HELP}.",
        )
    if file.stat().st_size == 0:
        raise RecordingError(
            "the file is empty (0 bytes).",
            source=source,
            fix="re-export the recording; the file was probably not written.",
        )
    return reader


def _read_part(file: Path, source: str, rmap, signals, required, main: bool, any_channels: bool = False) -> dict:
    """Read the ``signals`` one file holds: raw values converted to SI, and how they were found.
    With ``any_channels`` and no role in the file, also every other channel (``part["others"]``)."""
    try:
        reader = _open(file, source)
        wanted = {n: rmap.columns[n] for n in signals if n in rmap.columns}
        if not main:
            wanted.pop("time", None)
        table = reader(file, source, rmap, wanted or None)
    except OSError as err:
        raise RecordingError(
            f"cannot be read: {err.strerror or err}.",
            source=source,
            fix="check the file's permissions and that it is not locked.",
        ) from err
    _refuse_text_signals(table, rmap, signals, source)
    others = []
    if any_channels:
        with warnings.catch_warnings():  # "ignored - did you mean": said by the roles pass, or untrue
            warnings.simplefilter("ignore")
            found = _find_channels(
                table, rmap, signals, tuple(n for n in required if n not in ROLES), source, file_has_time=main
            )
        used = {label for label, _, _ in found.values()}
        unknown = [n for n in (table.top_level if table.top_level is not None else table.names) if n not in used]
        if any(n in found or _suggest(n, unknown) is not None for n in ROLES):
            # a file with roles, or with a misspelt one ('seat_ac'), is read (or refused) as it always was
            found = _find_channels(table, rmap, signals, required, source, file_has_time=main)
        else:
            extra = _other_channels(table, rmap, found, source)
            others = list(extra)
            found.update(extra)
    else:
        found = _find_channels(table, rmap, signals, required if main else (), source, file_has_time=main)
    values, how = {}, {}
    for name, (label, unit, origin) in found.items():
        raw = table.load(label)
        values[name], how[name] = _to_si(raw, name, label, unit, origin, rmap, table, source)
    return {
        "source": source,
        "table": table,
        "values": values,
        "how": how,
        "labels": {n: found[n][0] for n in found},
        "main": main,
        "others": others,
    }


def _refuse_text_signals(table, rmap, signals, source) -> None:
    """A text field is metadata, but one under a signal's name (or the name a map gives) is a mistake."""
    for name in signals:
        label = rmap.columns.get(name)
        for field_name, text in table.text.items():
            if field_name == label or label is None and field_name.rsplit("/", 1)[-1] == name:
                raise RecordingError(
                    f"is text ({text[:40]!r}), not a real numeric vector.",
                    source=source,
                    where=table.places.signal(field_name),
                    fix=f"store {name} as a real double vector.",
                )


def _other_channels(table, rmap, found, source) -> dict:
    """{name: (label, unit, origin)} of every channel not taken by a signal, each an acceleration under
    its bare name; a map's [units]/[scale]/[offset] key must name one of them."""
    used = {label for label, _, _ in found.values()} | set(rmap.columns.values())
    out = {}
    for label in table.top_level if table.top_level is not None else table.names:
        if not label or label in used:
            continue
        name = split_header_unit(label)[0].strip() or label
        if name in KNOWN_SIGNALS or split_header_unit(label.rsplit("/", 1)[-1])[0] in KNOWN_SIGNALS:
            continue  # e.g. a time column beside a map's fs_hz: never an acceleration
        if name in out:
            name = label
        out[name] = _channel(label, name, rmap, table)
    if not out:
        listing = ", ".join(repr(n) for n in table.names if n) or "(none)"
        raise RecordingError(
            f"no acceleration {table.kind}: found {listing}.",
            source=source,
            where=table.places.header,
            fix=f"add a {table.kind} of accelerations (any name, e.g. 'z [m/s^2]').",
        )
    for section, name in other_channel_keys(rmap):
        if name not in out:
            close = difflib.get_close_matches(name, list(out), n=1)
            raise RecordingError(
                f"{name!r} names no {table.kind} of {source} (found "
                f"{', '.join(repr(n) for n in out)})." + (f" Did you mean {close[0]!r}?" if close else ""),
                source=rmap.source,
                where=f"key {section}.{name}",
                fix=f"write the {table.kind}'s name as in the file (without its unit).",
            )
    key = "ignored_columns" if table.kind == "column" else "ignored_variables"
    taken = {label for label, _, _ in out.values()}
    table.meta[key] = [n for n in table.meta.get(key, []) if n not in taken]
    return out


def _by_rate(part) -> list[dict]:
    """A file whose channels state different sampling rates (TDMS, UFF) and has no time channel,
    split into one part per rate, so that they are resampled to one rate like separate files."""
    table, labels = part["table"], part["labels"]
    rates = {n: table.fs_hz.get(labels[n]) for n in part["values"]}
    if "time" in part["values"] or None in rates.values() or len(set(rates.values())) < 2:
        return [part]
    out = []
    for rate in sorted(set(rates.values()), reverse=True):
        names = [n for n in part["values"] if rates[n] == rate]
        out.append(
            {
                **part,
                "values": {n: part["values"][n] for n in names},
                "how": {n: part["how"][n] for n in names},
                "labels": {n: labels[n] for n in names},
            }
        )
    return out


def _channel(label, name, rmap, table):
    unit, origin = _unit_of(label, name, rmap, table)
    return label, unit, origin


def _unit_of(label, name, rmap, table):
    if name in rmap.units:
        return rmap.units[name], f"map {rmap.source}"
    header_unit = split_header_unit(label)[1]
    if header_unit:
        return header_unit, "file header"
    if label in table.units:
        return table.units[label], "file"
    if name == "time" and (named := time_unit_in_name(label)):
        return named, "column name"
    return None, "SI assumed: no units in file or map"


def _aliases(table) -> dict:
    """Names a channel answers to without a map: its own, its bare name, its last path part, each also
    in lower case (DAQ exports write ``Time [s]`` or ``SEAT_ACC``; tuner's names are lower case, and two
    labels that then answer to one name are refused as ambiguous unless one is the name exactly)."""
    names = table.top_level if table.top_level is not None else table.names
    out: dict[str, list[str]] = {}
    for label in names:
        if not label:
            continue
        bare = split_header_unit(label)[0]
        for alias in (label, bare, label.rsplit("/", 1)[-1], bare.rsplit("/", 1)[-1]):
            out.setdefault(alias, []).append(label)
            if alias.lower() != alias:
                out.setdefault(alias.lower(), []).append(label)
    return out


def _find_channels(table, rmap, signals, required, source, file_has_time) -> dict:
    """{signal: (label in file, unit as recorded or None, where the unit came from)}."""
    found = {}
    aliases = _aliases(table)
    where = table.places.header
    for name in signals:
        if name in rmap.columns:
            label = rmap.columns[name]
            if label not in table.names:
                if name == "time" and not file_has_time:
                    continue
                # a name another signal is mapped to is not what was meant (the base channel for the seat)
                taken = {other for key, other in rmap.columns.items() if key != name}
                close = difflib.get_close_matches(
                    label, [n for n in table.names if n and n not in taken], n=1, cutoff=0.5
                )
                listing = ", ".join(repr(n) for n in table.names[:12] if n)
                raise RecordingError(
                    f"the mapped {table.kind} {label!r} is not in {source} (found {listing})."
                    + (f" Did you mean {close[0]!r}?" if close else ""),
                    source=rmap.source,
                    where=f"key columns.{name}",
                    fix=f"write {name} = {close[0]!r}"
                    if close
                    else f"write the {table.kind}'s name exactly as in the file.",
                )
            found[name] = _channel(label, name, rmap, table)
            continue
        labels = list(dict.fromkeys(aliases.get(name, [])))
        if len(labels) > 1:
            exact = [lab for lab in labels if lab == name]
            if not exact:
                raise RecordingError(
                    f"{len(labels)} {table.kind}s could be {name!r}: {', '.join(repr(lab) for lab in labels)}.",
                    source=source,
                    where=where,
                    fix=f"say which in a map: [columns] {name} = {labels[0]!r}.",
                )
            labels = exact
        if labels:
            found[name] = _channel(labels[0], name, rmap, table)
    _check_names(table, rmap, found, required, source, where)
    return found


def _check_names(table, rmap, found, required, source, where) -> None:
    """Raise for missing required signals, warn for misspelt optional ones; note what is ignored."""
    kind = table.kind
    used = {label for label, _, _ in found.values()}
    unknown = [n for n in (table.top_level if table.top_level is not None else table.names) if n not in used]
    has_rate = bool(table.fs_hz) or rmap.fs_hz is not None
    missing = [n for n in required if n not in found and not (n == "time" and has_rate)]
    if missing:
        listing = ", ".join(repr(n) for n in table.names if n) or "(none)"
        said, fixes = [], []
        # every known name not found competes for the file's columns (a 'Seat accel' is seat_acc's
        # even where only base_acc is required)
        guesses = _suggest_each(missing + [n for n in UNITS if n not in found and n not in missing], unknown)
        for name in missing:
            guess = guesses[name]
            if guess is not None:
                said.append(f"{kind.capitalize()} {guess!r} is not a known name - did you mean {name!r}?")
                unit = split_header_unit(guess)[1]
                fixes.append(
                    f"rename {guess!r} to {name + (f' [{unit}]' if unit else '')!r}, or map it: "
                    f"[columns] {name} = {guess!r}"
                )
            else:
                fixes.append(
                    f"add a {kind} {name!r} [{UNITS[name]}], or name yours in a map: "
                    f'[columns] {name} = "<its name in the file>"'
                    + (" (or give the rate: [read] fs_hz = ...)" if name == "time" else "")
                )
        plural = "s" if len(missing) > 1 else ""
        message = (
            f"required {kind}{plural} {', '.join(repr(n) for n in missing)} missing; found {listing}. " + " ".join(said)
        )
        raise RecordingError(
            message.strip(), source=source, where=where, fix="; ".join(fixes) + f" (known names: {_COLUMNS_HELP})."
        )
    for name in KNOWN_SIGNALS:
        if name not in found:
            guess = _suggest(name, unknown)
            if guess is not None:
                warnings.warn(
                    f"{source}: {kind} {guess!r} is not a known name and is ignored - "
                    f"did you mean {name!r}? Rename it to load it.",
                    UserWarning,
                    stacklevel=5,
                )
    key = "ignored_columns" if kind == "column" else "ignored_variables"
    table.meta[key] = [n for n in unknown if n] + list(table.text)  # text: kept in read_as, never a signal


def _normalised(name: str) -> str:
    """'Base Acc [m/s2]' -> 'base_acc': for suggestions only; names are matched exactly."""
    import re

    bare = split_header_unit(name)[0]
    return re.sub(r"[\s\-]+", "_", bare.lower())


def _by_normalised(unknown: list[str]) -> dict[str, str]:
    """{normalised name: the file's first name that normalises to it} of the unknown names."""
    by_norm: dict[str, str] = {}
    for name in unknown:
        if name:
            by_norm.setdefault(_normalised(name), name)
    return by_norm


def _suggest_each(missing: list[str], unknown: list[str]) -> dict[str, str | None]:
    """For each missing name the unknown one the user most probably meant, no unknown name for two:
    the closest pairs first (pass every known name not found, so that none takes another's column).
    Why: a file with 'Floor accel' and 'Seat accel' had both base_acc and seat_acc told to rename
    'Seat accel' (the nearer spelling of either), so the fix for base_acc named the seat's channel."""
    by_norm = _by_normalised(unknown)
    pairs = []
    for i, m in enumerate(missing):
        for j, key in enumerate(by_norm):
            score = 2.0 if key == m else difflib.SequenceMatcher(None, m, key).ratio()
            if score >= 0.6:
                pairs.append((-score, i, j, m, key))
    out: dict[str, str | None] = dict.fromkeys(missing)
    taken = set()
    for _, _, _, m, key in sorted(pairs):
        if out[m] is None and key not in taken:
            out[m] = by_norm[key]
            taken.add(key)
    return out


def _suggest(missing: str, unknown: list[str]) -> str | None:
    """The unknown name the user most probably meant as ``missing``."""
    by_norm = _by_normalised(unknown)
    if missing in by_norm:
        return by_norm[missing]
    close = difflib.get_close_matches(missing, list(by_norm), n=1, cutoff=0.6)
    return by_norm[close[0]] if close else None


def _to_si(raw, name, label, unit, origin, rmap, table, source):
    """SI values, leaving the array untouched (bit for bit) when nothing is to be converted."""
    how = {"channel": label, "unit": unit or si_unit(name), "unit_from": origin}
    x = raw
    scale, offset = rmap.scale.get(name), rmap.offset.get(name)
    if scale is not None and scale != 1.0:
        x = x * scale
        how["scale"] = scale
    if offset is not None and offset != 0.0:
        x = x + offset
        how["offset"] = offset
    if unit is not None:
        try:
            factor = si_factor(unit, name)
        except UnitProblem as err:
            key = f"key units.{name}" if name in rmap.units else table.places.unit(label)
            raise RecordingError(
                f"{err}.",
                source=rmap.source if name in rmap.units else source,
                where=key,
                fix=f'write the unit pint understands, or map it: [units] {name} = "...".',
            ) from None
        if factor != 1.0:
            x = x * factor
            how["factor_to_si"] = factor
    return x, how


# ---------------------------------------------------------------- the judgement


def _time_axis(part, rmap, places, label):
    """(time [s], where the rate came from) of one file."""
    values, table = part["values"], part["table"]
    if "time" in values:
        return values["time"], f"time {table.kind} {label!r}"
    rates = {table.fs_hz[part["labels"][n]] for n in values if part["labels"][n] in table.fs_hz}
    n = next(iter(values.values())).size
    if len(rates) == 1:
        fs = rates.pop()
        stated = [part["labels"][name] for name in values]
        said = next((table.rate_from[s] for s in stated if s in table.rate_from), None)
        _note_start(part, {table.start_s[s] for s in stated if s in table.start_s})
        return _sample_times(n, fs), f"file's waveform timing ({fs:g} Hz" + (f", from {said})" if said else ")")
    if rmap.fs_hz is not None:
        return _sample_times(n, rmap.fs_hz), f"map {rmap.source} read.fs_hz = {rmap.fs_hz:g}"
    said = (
        "channels at different rates " + ", ".join(f"{r:g} Hz" for r in sorted(rates))
        if rates
        else "no time channel and no sampling rate"
    )
    raise RecordingError(
        f"{said}.",
        source=part["source"],
        where=places.header,
        fix="add a time column, or give the rate in a map: [read] fs_hz = 1000.0"
        + (" (one file per rate, [files] in the map)" if rates else ""),
    )


def _step_before_gaps(part, rmap) -> float | None:
    """The sample step [s] gaps are measured in: the median time step, or 1 / the stated rate; None without
    either (the file is then refused for its missing rate, not for a gap)."""
    values, table = part["values"], part["table"]
    if "time" in values:
        return float(np.median(np.diff(values["time"])))
    rates = {table.fs_hz[part["labels"][n]] for n in values if part["labels"][n] in table.fs_hz}
    fs = rates.pop() if len(rates) == 1 else rmap.fs_hz
    return None if fs is None else 1.0 / fs


def _note_start(part, starts) -> None:
    """A waveform's stated start time [s] (TDMS wf_start_offset, MDF4 master): kept, since tuner's time starts
    at 0; channels of one rate that start at different times are said, not shifted."""
    starts = sorted(starts)
    if not starts or starts == [0.0]:
        return
    part["time_origin_s"] = starts[0]
    spread = (
        f"; its channels start at {', '.join(f'{t:.9g}' for t in starts)} s, not aligned" if len(starts) > 1 else ""
    )
    part.setdefault("notes", []).append(f"the file's waveform starts at {starts[0]:.9g} s{spread}; time starts at 0")


def _judge_part(part, rmap, min_fs_hz, check_units) -> tuple[np.ndarray, str]:
    """Check one file's samples and time; return its time axis [s] and where the rate came from."""
    source, table = part["source"], part["table"]
    places, values, labels = table.places, part["values"], part["labels"]
    some = next(iter(values))
    n = values["time"].size if "time" in values else values[some].size
    for name, x in values.items():
        if x.size != n:
            ref = "time" if "time" in values else some
            raise RecordingError(
                f"has {x.size} samples but {labels[ref]!r} has {n}.",
                source=source,
                where=places.signal(labels[name]),
                fix="store all signals with the same length.",
            )
    if n < 2:
        said = "no data rows after the header" if n == 0 else "only 1 sample"
        if places.header is None:
            said = "no samples" if n == 0 else "only 1 sample"
        raise RecordingError(
            f"{said}; at least 2 are needed to know the sampling rate.",
            source=source,
            where=places.header,
            fix="use a recording with more samples.",
        )
    refuse_first_bad(part, bridging=rmap.max_gap_s is not None)
    dt = None if rmap.max_gap_s is None else _step_before_gaps(part, rmap)
    if dt is not None:
        bridge_gaps(part, dt, rmap.max_gap_s, rmap.source)
    time, fs_from = _time_axis(part, rmap, places, labels.get("time"))
    if "time" not in values:
        return time, fs_from
    tl = labels["time"]
    step = np.diff(time)
    if (step <= 0).any():
        k = int(np.argmax(step <= 0)) + 1
        raise RecordingError(
            f"time does not increase: {float(time[k])!r} s follows {float(time[k - 1])!r} s "
            f"({places.sample(k - 1)}); time must increase strictly.",
            source=source,
            where=places.at(tl, k),
            fix="sort the rows by time and remove duplicated samples (joined files often restart at 0).",
        )
    dt = float(np.median(step))
    jitter = np.abs(step - dt) / dt
    k = int(np.argmax(jitter))
    if jitter[k] > TIME_JITTER_TOL:
        count = int((jitter > TIME_JITTER_TOL).sum())
        gap = round(step[k] / dt)
        gap_said = f" (about {gap - 1} samples missing)" if gap >= 2 else ""
        raise RecordingError(
            f"time is not uniformly sampled: the step to this sample is {step[k]:.6g} s{gap_said} but "
            f"the median step is {dt:.6g} s, a relative deviation of {jitter[k]:.3g} (tolerance "
            f"{TIME_JITTER_TOL:g}; {count} step{'s exceed' if count > 1 else ' exceeds'} it, this is the worst).",
            source=source,
            where=places.at(tl, k + 1),
            fix="resample onto a uniform time base; if the time column was rounded when it was "
            "written, write it with more digits (or as index / fs)"
            + (
                "; if rows are missing, bridge short gaps: [read] max_gap_s = 0.01 in a map."
                if gap >= 2 and rmap.max_gap_s is None
                else "."
            ),
        )
    if check_units and part["how"]["time"]["unit"] == "s" and part["how"]["time"]["unit_from"].startswith("SI"):
        check_time_unit(dt, source, places.signal(tl), tl)
    time, fs, note = _clock_time(time, dt, tl)
    if note:
        part.setdefault("notes", []).append(note)
        part["time_origin_s"] = float(values["time"][0])
    if min_fs_hz is not None and fs < min_fs_hz:
        ms = (
            " If time is in milliseconds, divide it by 1000: time must be in seconds."
            if fs < 2.0 and fs * 1000 >= min_fs_hz
            else ""
        )
        raise RecordingError(
            f"the sampling rate is {fs:.6g} Hz but at least {min_fs_hz:g} Hz is needed.",
            source=source,
            where=places.signal(tl),
            fix=f"record or export at {min_fs_hz:g} Hz or more (upsampling does not "
            f"restore the missing frequencies).{ms}",
        )
    return time, fs_from


def _clock_time(time, dt, label):
    """(time [s], rate [Hz], note or None): a clock's time re-based to 0 at its rounded rate (see
    CLOCK_STEP_RTOL); any other time column as it is, bit for bit."""
    resolution = float(np.spacing(np.max(np.abs(time))))
    if resolution / dt <= CLOCK_STEP_RTOL:
        return time, 1.0 / dt, None
    median_fs = 1.0 / dt
    whole = float(round(median_fs))
    rounded = whole >= 1.0 and abs(median_fs - whole) <= RATE_ROUNDING_RTOL * whole
    fs = whole if rounded else median_fs
    said = (
        f"rounded to {fs:g} Hz (within {RATE_ROUNDING_RTOL:.1%})"
        if rounded
        else f"not within {RATE_ROUNDING_RTOL:.1%} of a whole rate, kept"
    )
    note = (
        f"time {label!r} is a clock from {float(time[0]):.15g} s: at that size its values resolve steps only to "
        f"{resolution:.2g} s, so the median step {dt:.9g} s ({median_fs:.6f} Hz) was {said}; time "
        "starts at 0"
    )
    return _sample_times(time.size, fs), fs, note


def _sample_times(n: int, fs_hz: float) -> np.ndarray:
    """n / fs_hz for n = 0, 1, ...: the same values as np.arange(n) / fs_hz (whole numbers are exact in
    float64), divided in place, so that a long record's clock costs one array, not an integer one too."""
    t = np.arange(n, dtype=np.float64)
    t /= fs_hz
    return t


def _assemble(parts, source, rmap, min_duration_s, min_fs_hz, check_units, gravity="refuse") -> Recording:
    from .resample import align

    axes = [_judge_part(p, rmap, min_fs_hz, check_units) for p in parts]
    signals, resampling = align(parts, axes, rmap)
    time = signals.pop("time")
    main = parts[0]
    n = time.size
    # time made as index / fs (resampled, a clock re-based, or a rate instead of a time column): its first
    # step is the rate itself; the median of its steps is 1/fs only to a few ulps (500.0000000002771 Hz)
    rebuilt = resampling or any("time_origin_s" in p or "time" not in p["values"] for p in parts)
    dt = float(time[1] - time[0]) if rebuilt else float(np.median(np.diff(time)))
    fs = 1.0 / dt
    if min_fs_hz is not None and fs < min_fs_hz:
        raise RecordingError(
            f"the sampling rate is {fs:.6g} Hz but at least {min_fs_hz:g} Hz is needed.",
            source=source,
            fix=f"record or export at {min_fs_hz:g} Hz or more.",
        )
    duration = n * dt
    if min_duration_s is not None and duration < min_duration_s:
        raise RecordingError(
            f"the recording lasts {duration:.6g} s ({n} samples at {fs:.6g} Hz) but at "
            f"least {min_duration_s:g} s is needed.",
            source=source,
            fix=f"use a recording of {min_duration_s:g} s or more.",
        )
    how = {name: h for p in parts for name, h in p["how"].items() if name in signals or name == "time"}
    labels = {name: p["labels"][name] for p in parts for name in p["labels"]}
    others = [n for p in parts for n in p.get("others", ()) if n in signals]
    for name in ("base_acc", "seat_acc", *(n for n in others if n not in DYNO_CHANNELS)):
        x = signals.get(name)
        if x is not None and x.size and float(np.max(x)) == float(np.min(x)):
            owner = next(p for p in parts if name in p["values"])
            raise RecordingError(
                f"is constant ({float(x[0]):.6g} m/s² in every sample): its RMS is 0, so "
                "there is no vibration to work with.",
                source=owner["source"],
                where=owner["table"].places.signal(labels[name]),
                fix="check the channel (sensor unplugged, wrong channel exported).",
            )
    removed = gravity_means(signals) if gravity == "remove" else {}
    for name, mean in removed.items():  # an AC analysis: gravity is a mean, not vibration
        signals[name] = signals[name] - mean
    warned = []
    if check_units:
        owners = {n: p for p in parts for n in p["values"]}
        places = {n: (owners[n]["source"], owners[n]["table"].places.signal(labels[n])) for n in signals}
        _check_units(signals, how, places, rmap)
        warned = [w for w in [ambiguous_level(signals, how, places)] if w]
    for message in warned:
        warnings.warn(message, UserWarning, stacklevel=3)
    read_as = {
        "path": source,
        "format": None,
        "map": None if rmap is NO_MAP else rmap.source,
        "channels": {n: labels[n] for n in labels},
        "units": {n: h["unit"] for n, h in how.items()},
        "unit_from": {n: h["unit_from"] for n, h in how.items()},
        "conversions": {
            n: {k: h[k] for k in ("scale", "offset", "factor_to_si") if k in h}
            for n, h in how.items()
            if any(k in h for k in ("scale", "offset", "factor_to_si"))
        },
        "fs_hz": fs,
        "fs_from": axes[0][1],
        "resampling": resampling,
        "files": {n: p["source"] for p in parts for n in p["values"]},
        "notes": [note for p in parts for note in p.get("notes", ())]
        + [
            f"{name}: its mean {mean:.4g} m/s² (gravity) removed, as an AC analysis (weighting, transmissibility) does"
            for name, mean in removed.items()
        ],
        "warnings": warned,
    }
    if removed:
        read_as["mean_removed_m_s2"] = removed
    gaps = [p["gaps_bridged"] for p in parts if "gaps_bridged" in p]
    if gaps:
        read_as["gaps_bridged"] = {
            "gaps": sum(g["gaps"] for g in gaps),
            "samples": sum(g["samples"] for g in gaps),
            "longest_s": max(g["longest_s"] for g in gaps),
            "max_gap_s": gaps[0]["max_gap_s"],
        }
    origin = next((p["time_origin_s"] for p in parts if "time_origin_s" in p), None)
    if origin is not None:
        read_as["time_origin_s"] = origin
    if others:
        read_as["acceleration_channels"] = others
    if main["table"].text:  # a MAT char variable, an HDF5 string: the file's notes, not channels
        read_as["text_fields"] = dict(main["table"].text)
    meta = {"format": Path(source).suffix.lower().lstrip("."), **main["table"].meta}
    read_as["format"] = meta["format"]
    return Recording(
        time=time,
        base_acc=signals.get("base_acc"),
        seat_acc=signals.get("seat_acc"),
        travel=signals.get("travel"),
        source=source,
        meta=meta,
        read_as=read_as,
        channels={n: signals[n] for n in others},
    )
