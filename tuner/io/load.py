"""Load recordings from CSV, MAT and NPZ files, judged at the door.

Signals and units (SI, uniformly sampled):

=============  =======  ========================================================
name           unit     meaning
=============  =======  ========================================================
``time``       s        sample times, strictly increasing, uniform step
``base_acc``   m/s²     seat base / cab floor acceleration, vertical, no gravity
``seat_acc``   m/s²     seat pan acceleration, vertical, no gravity
``travel``     m        suspension travel, seat minus base
=============  =======  ========================================================

``time`` and ``base_acc`` are always required; ``require=`` may add ``seat_acc`` and ``travel``.
Names are exact and case-sensitive (``time [s]`` or ``Time`` is refused, with the name to use).

CSV (``.csv``)
    UTF-8 text (a BOM is allowed; other encodings are read as Latin-1), comma separated, with
    ``\\n``, ``\\r\\n`` or ``\\r`` line ends. Lines starting with ``#`` and blank lines may come
    before the header; their text is kept in ``meta["comments"]``. Then one header row of column
    names, then one row per sample. Columns may come in any order; other columns are allowed and
    ignored (listed in ``meta["ignored_columns"]``). Every row has as many fields as the header.
    Cells are plain decimal numbers (``0.25``, ``-1.5e-3``); fields may be double-quoted, but a
    quoted field cannot span lines. Blank lines between rows are skipped; ``#`` lines after the
    header are refused. Example::

        # seat test 12, cab floor sensor S3
        time,base_acc,seat_acc,travel
        0.0,0.012,-0.003,0.0001
        0.005,0.034,0.001,0.0002

MAT (``.mat``, MATLAB v4 to v7; v7.3/HDF5 is refused) and NPZ (``.npz``, ``np.savez``)
    One top-level variable per signal with the names above, each a real numeric vector: 1-D, or
    a single row or column (``1×n`` or ``n×1``). Other variables are ignored. All signals have
    the same length. NPZ files are read with ``allow_pickle=False``.

Checks, in order; each failure raises one :class:`~tuner.errors.RecordingError` naming the file,
the place (CSV: the 1-based line number in the file and the column; MAT/NPZ: the variable, as
``field 'x'``, and the 0-based index) and the fix:

1. the file exists, has a known extension and is not empty;
2. the required columns are present (a misspelt name gets "did you mean ...?"); a misspelt
   *optional* column is ignored with a ``UserWarning``;
3. every cell is a number, and every value is finite (no NaN/inf);
4. at least 2 samples; ``time`` strictly increasing;
5. ``time`` uniform: ``max |dt_i - median(dt)| / median(dt) <= TIME_JITTER_TOL`` (1e-3);
6. ``min_fs_hz`` and ``min_duration_s`` if given (duration = n · dt);
7. unit plausibility (``check_units=True``), deliberately conservative:

   - ``base_acc``/``seat_acc`` with ``0.9 <= |mean| <= 1.1`` and ``std < 0.5``: looks like g
     with gravity included;
   - ``base_acc``/``seat_acc`` with ``8.8 <= |mean| <= 10.8`` and ``std < 5``: m/s² with
     gravity included;
   - ``travel`` with ``max |travel| > 1`` m: looks like mm.

   A small RMS alone is *not* taken as a sign of g: vibration of 0.05-0.5 is plausible both
   in g and in m/s², so that test would refuse good files.
"""
from __future__ import annotations

import csv
import difflib
import math
import os
import re
import warnings
from pathlib import Path

import numpy as np

from ..errors import RecordingError
from .recording import Recording

__all__ = ["load_recording", "load_recordings", "KNOWN_SIGNALS", "UNITS", "TIME_JITTER_TOL",
           "STANDARD_GRAVITY"]

KNOWN_SIGNALS = ("time", "base_acc", "seat_acc", "travel")
UNITS = {"time": "s", "base_acc": "m/s²", "seat_acc": "m/s²", "travel": "m"}
ALWAYS_REQUIRED = ("time", "base_acc")
TIME_JITTER_TOL = 1e-3
STANDARD_GRAVITY = 9.80665
G_MEAN_BAND = (0.9, 1.1)          # |mean| of an acceleration in g with gravity
G_MEAN_MAX_STD = 0.5
GRAVITY_MEAN_BAND = (8.8, 10.8)   # |mean| of an acceleration in m/s² with gravity
GRAVITY_MAX_STD = 5.0
TRAVEL_MAX_M = 1.0

_EXTENSIONS = (".csv", ".mat", ".npz")
_COLUMNS_HELP = ", ".join(f"{n} [{u}]" for n, u in UNITS.items())


# ---------------------------------------------------------------- where a problem is

class _CsvPlaces:
    def __init__(self, header_line: int, lines: np.ndarray):
        self.header = f"line {header_line}"
        self.lines = lines

    def sample(self, i: int) -> str:
        return f"line {int(self.lines[i])}"

    def at(self, name: str, i: int) -> str:
        return f"line {int(self.lines[i])}, column '{name}'"

    def signal(self, name: str) -> str:
        return f"column '{name}'"


class _FieldPlaces:
    header = None

    def sample(self, i: int) -> str:
        return f"index {i}"

    def at(self, name: str, i: int) -> str:
        return f"field '{name}', index {i} (0-based)"

    def signal(self, name: str) -> str:
        return f"field '{name}'"


# ---------------------------------------------------------------- public API

def load_recording(path, *, require=("base_acc",), min_duration_s: float | None = None,
                   min_fs_hz: float | None = None, check_units: bool = True) -> Recording:
    """Read one recording (``.csv``, ``.mat`` or ``.npz``) and check it; see the module docstring.

    require:        signals that must be present besides ``time`` and ``base_acc``
                    (``"seat_acc"``, ``"travel"``); a single name may be given as a string.
    min_duration_s: refuse recordings shorter than this [s] (e.g. what a metric needs).
    min_fs_hz:      refuse sampling rates below this [Hz] (e.g. what a weighting needs).
    check_units:    refuse signals that look like g, include gravity, or travel in mm.

    Raises ``RecordingError`` (a ``ValueError``) for a file that cannot be used as it is, and
    ``TypeError``/``ValueError`` for bad arguments.
    """
    required = _required_names(require)
    min_duration_s = _optional_positive("min_duration_s", min_duration_s)
    min_fs_hz = _optional_positive("min_fs_hz", min_fs_hz)
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a str or os.PathLike, got {type(path).__name__}")
    file = Path(path)
    source = str(path)
    ext = file.suffix.lower()
    if not file.exists():
        raise RecordingError("file not found.", source=source,
                             fix=f"check the path (relative paths start at {os.getcwd()}).")
    if file.is_dir():
        raise RecordingError("is a directory, not a recording file.", source=source,
                             fix="give the path of a .csv, .mat or .npz file inside it.")
    if ext not in _EXTENSIONS:
        raise RecordingError(f"unknown extension {file.suffix or '(none)'!r}; tuner reads "
                             f"{', '.join(_EXTENSIONS)}.", source=source,
                             fix=f"export the recording as CSV with the columns {_COLUMNS_HELP}.")
    try:
        if file.stat().st_size == 0:
            raise RecordingError("the file is empty (0 bytes).", source=source,
                                 fix="re-export the recording; the file was probably not written.")
        signals, places, meta = _READERS[ext](file, source, required)
    except OSError as err:
        raise RecordingError(f"cannot be read: {err.strerror or err}.", source=source,
                             fix="check the file's permissions and that it is not locked.") from err
    meta = {"format": ext[1:], **meta}
    return _judge(signals, places, source, meta, min_duration_s, min_fs_hz, check_units)


def load_recordings(paths, *, require=("base_acc",), min_duration_s: float | None = None,
                    min_fs_hz: float | None = None, check_units: bool = True) -> list[Recording]:
    """Load several recordings with the same checks; every bad file is reported, in one error.

    With one bad file its own ``RecordingError`` is raised; with several, one ``RecordingError``
    lists them all, one per line.
    """
    if isinstance(paths, (str, os.PathLike)):
        raise TypeError("load_recordings takes a list of paths; use load_recording for one file")
    paths = list(paths)
    if not paths:
        raise RecordingError("no recording files given.", fix="pass at least one .csv, .mat or .npz file.")
    recordings, errors = [], []
    for path in paths:
        try:
            recordings.append(load_recording(path, require=require, min_duration_s=min_duration_s,
                                             min_fs_hz=min_fs_hz, check_units=check_units))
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
        raise TypeError(f"require must be a tuple of signal names, e.g. ('base_acc', 'seat_acc'); "
                        f"got {require!r}") from None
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


# ---------------------------------------------------------------- column names

def _normalised(name: str) -> str:
    """'Base Acc [m/s2]' -> 'base_acc': for suggestions only; names are matched exactly."""
    bare = re.sub(r"\s*[\[(].*[\])]\s*$", "", name.strip())
    return re.sub(r"[\s\-]+", "_", bare.lower())


def _suggest(missing: str, unknown: list[str]) -> str | None:
    """The unknown name the user most probably meant as ``missing``."""
    by_norm = {}
    for name in unknown:
        by_norm.setdefault(_normalised(name), name)
    if missing in by_norm:
        return by_norm[missing]
    close = difflib.get_close_matches(missing, list(by_norm), n=1, cutoff=0.6)
    return by_norm[close[0]] if close else None


def _check_names(found: list[str], required, source: str, where: str | None, kind: str) -> list[str]:
    """Raise for missing required signals, warn for misspelt optional ones; return ignored names."""
    unknown = [n for n in found if n not in KNOWN_SIGNALS]
    missing = [n for n in required if n not in found]
    if missing:
        listing = ", ".join(repr(n) for n in found if n) or "(none)"
        said, fixes = [], []
        for name in missing:
            guess = _suggest(name, unknown)
            if guess is not None:
                said.append(f"{kind.capitalize()} {guess!r} is not a known name - did you mean {name!r}?")
                fixes.append(f"rename {guess!r} to {name!r}")
            else:
                fixes.append(f"add a {kind} {name!r} [{UNITS[name]}]")
        plural = "s" if len(missing) > 1 else ""
        message = (f"required {kind}{plural} {', '.join(repr(n) for n in missing)} missing; "
                   f"found {listing}. " + " ".join(said))
        raise RecordingError(message.strip(), source=source, where=where,
                             fix="; ".join(fixes) + f" (known names: {_COLUMNS_HELP}).")
    for name in KNOWN_SIGNALS:
        if name not in found:
            guess = _suggest(name, unknown)
            if guess is not None:
                warnings.warn(f"{source}: {kind} {guess!r} is not a known name and is ignored - "
                              f"did you mean {name!r}? Rename it to load it.", UserWarning, stacklevel=4)
    return unknown


# ---------------------------------------------------------------- CSV

def _read_csv(file: Path, source: str, required):
    raw = file.read_bytes()
    if b"\x00" in raw[:8192]:
        what = "a zip archive (an Excel .xlsx?)" if raw[:2] == b"PK" else "binary data"
        raise RecordingError(f"is {what}, not CSV text.", source=source,
                             fix=f"save it as CSV (comma separated) with the columns {_COLUMNS_HELP}.")
    meta = {}
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
        meta["encoding"] = "latin-1"
    lines = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")

    comments, i = [], 0
    while i < len(lines) and (not lines[i].strip() or lines[i].lstrip().startswith("#")):
        if lines[i].strip():
            comments.append(lines[i].lstrip()[1:].strip())
        i += 1
    if i == len(lines):
        what = "only comment lines" if comments else "only blank lines"
        raise RecordingError(f"the file is empty: {what}, no header row.", source=source,
                             fix=f"add a header row such as 'time,base_acc,seat_acc' and one row per sample.")
    header_line = i + 1
    header_text = lines[i]
    names = [h.strip() for h in next(csv.reader([header_text]))]
    where = f"line {header_line}"
    if len(names) == 1:
        for sep, called in ((";", "semicolons"), ("\t", "tabs")):
            if sep in header_text:
                raise RecordingError(f"the header is separated by {called}; tuner reads comma-separated "
                                     "files.", source=source, where=where,
                                     fix="export with ',' as the separator and '.' as the decimal point.")
    if all(_is_number(n) for n in names if n) and any(names):
        raise RecordingError("this line holds numbers, not column names: the header row is missing.",
                             source=source, where=where,
                             fix="add a header row such as 'time,base_acc,seat_acc' above the data.")
    for name in KNOWN_SIGNALS:
        cols = [k + 1 for k, n in enumerate(names) if n == name]
        if len(cols) > 1:
            raise RecordingError(f"column {name!r} appears {len(cols)} times (fields "
                                 f"{', '.join(map(str, cols))}).", source=source, where=where,
                                 fix="keep one of them, or rename the others.")
    ignored = _check_names(names, required, source, where, "column")

    data, line_numbers = [], []
    for j in range(i + 1, len(lines)):
        line = lines[j]
        if not line.strip():
            continue
        if line.lstrip().startswith("#"):
            raise RecordingError("a comment line after the header; '#' lines are allowed only above "
                                 "the header.", source=source, where=f"line {j + 1}",
                                 fix="move the comment above the header, or delete it.")
        data.append(line)
        line_numbers.append(j + 1)
    rows = list(csv.reader(data)) if any('"' in s for s in data) else [s.split(",") for s in data]
    if len(rows) != len(data):
        raise RecordingError("a double quote is not closed; a quoted field cannot span lines.",
                             source=source, fix="remove the stray '\"' or close the quote.")
    width = len(names)
    for k, row in enumerate(rows):
        if len(row) != width:
            hint = (" A decimal comma (0,5) or an unquoted comma inside a value does this."
                    if len(row) > width else " A value is missing.")
            raise RecordingError(f"this row has {len(row)} fields but the header (line {header_line}) "
                                 f"has {width}.{hint}", source=source, where=f"line {line_numbers[k]}",
                                 fix="give every row one value per header column, separated by ','"
                                     " with '.' as the decimal point.")
    places = _CsvPlaces(header_line, np.asarray(line_numbers))
    signals = {}
    for name in KNOWN_SIGNALS:
        if name in names:
            c = names.index(name)
            signals[name] = _numbers([row[c] for row in rows], name, places, source)
    meta.update(comments=comments, ignored_columns=[n for n in ignored if n])
    return signals, places, meta


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _numbers(cells: list[str], name: str, places: _CsvPlaces, source: str) -> np.ndarray:
    try:
        return np.array(cells, dtype=float)
    except ValueError:
        pass
    for k, cell in enumerate(cells):
        if not _is_number(cell):
            what = "the cell is empty" if not cell.strip() else f"{cell.strip()!r} is not a number"
            raise RecordingError(f"{what}.", source=source, where=places.at(name, k),
                                 fix=f"write {name} [{UNITS[name]}] as a plain decimal number "
                                     "(e.g. 0.25 or -1.5e-3), or cut the bad rows.")
    raise AssertionError("unreachable: numpy refused a column that float() accepts")


# ---------------------------------------------------------------- MAT and NPZ

def _read_mat(file: Path, source: str, required):
    import scipy.io

    try:
        content = scipy.io.loadmat(file, squeeze_me=False)
    except NotImplementedError as err:  # scipy's answer to HDF5-based v7.3 files
        raise RecordingError("is a MATLAB v7.3 (HDF5) file, which tuner cannot read.", source=source,
                             fix="save it again with save(..., '-v7'), or export CSV.") from err
    except Exception as err:  # scipy raises ValueError, TypeError, struct.error... on damaged files
        raise RecordingError(f"is not a readable MAT file ({type(err).__name__}: {err}).", source=source,
                             fix="re-export it from MATLAB with save(..., '-v7'), or export CSV.") from err
    variables = {k: v for k, v in content.items() if not k.startswith("__")}
    if not variables:
        raise RecordingError("the MAT file holds no variables.", source=source,
                             fix=f"save the signals as variables named {_COLUMNS_HELP}.")
    if "time" not in variables:
        for var, value in variables.items():
            fields = getattr(getattr(value, "dtype", None), "names", None) or ()
            if "time" in fields:
                raise RecordingError(f"the signals are fields of the struct {var!r}; tuner reads "
                                     "top-level variables.", source=source, where=f"field {var!r}",
                                     fix=f"save them as variables: save(file, '-struct', '{var}', '-v7').")
    ignored = _check_names(list(variables), required, source, None, "variable")
    places = _FieldPlaces()
    signals = {n: _vector(n, variables[n], source) for n in KNOWN_SIGNALS if n in variables}
    return signals, places, {"ignored_variables": ignored}


def _read_npz(file: Path, source: str, required):
    how = "write it with np.savez(path, time=..., base_acc=..., seat_acc=...)."
    # The file is opened here, not by np.load, which leaks its handle when the zip is damaged.
    with open(file, "rb") as f:
        magic = f.read(6)
        f.seek(0)
        if magic == b"\x93NUMPY":
            raise RecordingError("holds a single array (.npy), not named arrays.", source=source, fix=how)
        if not magic.startswith(b"PK"):
            raise RecordingError("is not an .npz archive (it is not a zip file).", source=source, fix=how)
        try:
            archive = np.load(f, allow_pickle=False)
        except Exception as err:
            raise RecordingError(f"is not a readable .npz archive ({type(err).__name__}: {err}).",
                                 source=source, fix=how) from err
        with archive:
            names = list(archive.files)
            ignored = _check_names(names, required, source, None, "array")
            signals = {}
            for name in KNOWN_SIGNALS:
                if name in names:
                    try:
                        value = archive[name]
                    except Exception as err:  # object arrays need pickle; damaged members
                        raise RecordingError(f"cannot be read ({err}).", source=source,
                                             where=f"field {name!r}",
                                             fix="save it as a plain float array (no object arrays).") from err
                    signals[name] = _vector(name, value, source)
    return signals, _FieldPlaces(), {"ignored_variables": ignored}


def _vector(name: str, value, source: str) -> np.ndarray:
    where = f"field {name!r}"
    value = np.asarray(value)
    kind = value.dtype.kind
    if kind not in "biuf":
        what = {"c": "complex", "U": "text", "S": "text", "O": "a cell array or object",
                "V": "a struct"}.get(kind, f"of type {value.dtype}")
        raise RecordingError(f"is {what}, not a real numeric vector.", source=source, where=where,
                             fix=f"store {name} [{UNITS[name]}] as a real double vector.")
    if value.ndim == 0:
        raise RecordingError("is a single number, not a vector of samples.", source=source, where=where,
                             fix=f"store {name} [{UNITS[name]}] with one value per sample.")
    if sum(s != 1 for s in value.shape) > 1:
        raise RecordingError(f"has shape {'x'.join(map(str, value.shape))}; a vector is needed "
                             "(1-D, one row or one column).", source=source, where=where,
                             fix=f"store each signal as its own vector named {name}.")
    return value.reshape(-1).astype(float)


_READERS = {".csv": _read_csv, ".mat": _read_mat, ".npz": _read_npz}


# ---------------------------------------------------------------- the judgement

def _judge(signals: dict, places, source: str, meta: dict, min_duration_s, min_fs_hz,
           check_units: bool) -> Recording:
    time = signals["time"]
    n = time.size
    for name, x in signals.items():
        if x.size != n:
            raise RecordingError(f"has {x.size} samples but 'time' has {n}.", source=source,
                                 where=places.signal(name), fix="store all signals with the same length.")
    if n < 2:
        said = "no data rows after the header" if n == 0 else "only 1 sample"
        if isinstance(places, _FieldPlaces):
            said = "no samples" if n == 0 else "only 1 sample"
        raise RecordingError(f"{said}; at least 2 are needed to know the sampling rate.", source=source,
                             where=places.header, fix="use a recording with more samples.")
    for name, x in signals.items():
        bad = ~np.isfinite(x)
        if bad.any():
            k = int(np.argmax(bad))
            count = int(bad.sum())
            more = f" ({count} non-finite values in this signal; this is the first)" if count > 1 else ""
            raise RecordingError(f"the value is {float(x[k])!r}{more}; signals must be finite.", source=source,
                                 where=places.at(name, k),
                                 fix="cut the recording to a clean stretch, or fill short dropouts by "
                                     "interpolation before loading.")
    step = np.diff(time)
    if (step <= 0).any():
        k = int(np.argmax(step <= 0)) + 1
        raise RecordingError(f"time does not increase: {float(time[k])!r} s follows {float(time[k - 1])!r} s "
                             f"({places.sample(k - 1)}); time must increase strictly.", source=source,
                             where=places.at("time", k),
                             fix="sort the rows by time and remove duplicated samples (joined files "
                                 "often restart at 0).")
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
            source=source, where=places.at("time", k + 1),
            fix="resample onto a uniform time base; if the time column was rounded when it was "
                "written, write it with more digits (or as index / fs).")
    fs = 1.0 / dt
    if min_fs_hz is not None and fs < min_fs_hz:
        ms = (" If time is in milliseconds, divide it by 1000: time must be in seconds."
              if fs < 2.0 and fs * 1000 >= min_fs_hz else "")
        raise RecordingError(f"the sampling rate is {fs:.6g} Hz but at least {min_fs_hz:g} Hz is needed.",
                             source=source, where=places.signal("time"),
                             fix=f"record or export at {min_fs_hz:g} Hz or more (upsampling does not "
                                 f"restore the missing frequencies).{ms}")
    duration = n * dt
    if min_duration_s is not None and duration < min_duration_s:
        raise RecordingError(f"the recording lasts {duration:.6g} s ({n} samples at {fs:.6g} Hz) but at "
                             f"least {min_duration_s:g} s is needed.", source=source,
                             fix=f"use a recording of {min_duration_s:g} s or more.")
    if check_units:
        _check_units(signals, places, source)
    return Recording(time=time, base_acc=signals["base_acc"], seat_acc=signals.get("seat_acc"),
                     travel=signals.get("travel"), source=source, meta=meta)


def _check_units(signals: dict, places, source: str) -> None:
    escape = " If the values really are in SI units, load with check_units=False."
    for name in ("base_acc", "seat_acc"):
        x = signals.get(name)
        if x is None:
            continue
        mean, std = float(np.mean(x)), float(np.std(x))
        sign = "-" if mean > 0 else "+"
        if G_MEAN_BAND[0] <= abs(mean) <= G_MEAN_BAND[1] and std < G_MEAN_MAX_STD:
            raise RecordingError(f"the mean is {mean:.4g} with std {std:.3g}: this looks like g with "
                                 "gravity included, not m/s².", source=source, where=places.signal(name),
                                 fix=f"convert to m/s² without gravity: ({name} {sign} 1) * "
                                     f"{STANDARD_GRAVITY}.{escape}")
        if GRAVITY_MEAN_BAND[0] <= abs(mean) <= GRAVITY_MEAN_BAND[1] and std < GRAVITY_MAX_STD:
            raise RecordingError(f"the mean is {mean:.4g} m/s² with std {std:.3g}: gravity is included.",
                                 source=source, where=places.signal(name),
                                 fix=f"subtract gravity: {name} {sign} {STANDARD_GRAVITY} (or subtract "
                                     f"the record's mean).{escape}")
    travel = signals.get("travel")
    if travel is not None:
        peak = float(np.max(np.abs(travel)))
        if peak > TRAVEL_MAX_M:
            raise RecordingError(f"the largest |travel| is {peak:.4g} m; a seat suspension travels well "
                                 f"under {TRAVEL_MAX_M:g} m, so this looks like mm.", source=source,
                                 where=places.signal("travel"),
                                 fix=f"divide travel by 1000: it must be in metres.{escape}")
