"""Problem definitions as TOML files, judged at load with messages that name the key and the fix.

A definition (see problems/c1c2_match.toml for a commented example)::

    [problem]
    name = "c1c2_match"
    kind = "optimize"                 # identify | optimize
    model = "seat"

    [records]
    files = ["data/highway_85kmh.csv"]   # relative to this file

    [objective]
    name = "wrms"                     # rms_match | time_residual | log_psd | wrms | weighted_sum
    weighting = "paper"               # objective options, see tuner.problems.objectives

    [[constraints]]
    name = "travel_ratio"
    limit_m = 0.035
    max_ratio = 0.3333333333

    [parameters.fixed]                # all others keep the Table 3 defaults
    m = 65.0                          # plain numbers are SI; or { value = 17.3, unit = "kN/m" }

    [parameters.free]
    C_1 = { initial = 653.6, lower = 500, upper = 1100, unit = "N s/m" }

    [solver]                          # optional defaults for the CLI
    name = "ga"
"""
from __future__ import annotations

import difflib
import tomllib
from dataclasses import fields
from pathlib import Path

from ..errors import ProblemDefinitionError
from ..models import seat
from ..units import to_si
from .objectives import CONSTRAINTS, OBJECTIVES, WeightedSum
from .problem import FreeParameter, Problem

TOP_KEYS = {"problem", "records", "objective", "constraints", "parameters", "solver", "simulator"}
KINDS = ("identify", "optimize")


def _suggest(word, choices):
    close = difflib.get_close_matches(word, list(choices), n=1)
    return f"did you mean {close[0]!r}? " if close else ""


class _Reader:
    def __init__(self, path: Path):
        self.path = path

    def fail(self, key, message, fix):
        raise ProblemDefinitionError(message, source=str(self.path), where=f"key {key}", fix=fix)

    def table(self, data, key, required=True):
        value = data.get(key.split(".")[-1])
        if value is None:
            if required:
                self.fail(key, "is missing", f"add a [{key}] table (see problems/c1c2_match.toml)")
            return {}
        if not isinstance(value, dict):
            self.fail(key, f"must be a table, got {type(value).__name__}", f"write it as [{key}]")
        return value

    def number(self, value, key, si_unit):
        if isinstance(value, bool) or not isinstance(value, (int, float, dict, str)):
            self.fail(key, f"must be a number (SI: {si_unit}) or {{ value = ..., unit = ... }}, got {value!r}",
                      f"write e.g. {key.split('.')[-1]} = 1.0")
        unit = si_unit
        if isinstance(value, dict):
            unknown = set(value) - {"value", "unit"}
            if unknown or "value" not in value:
                self.fail(key, f"a value with unit takes the keys value and unit, got {sorted(value)}",
                          f"write {{ value = 1.0, unit = \"{si_unit}\" }}")
            unit = value.get("unit", si_unit)
            value = value["value"]
        if isinstance(value, str):
            self.fail(key, f"is the text {value!r}, not a number", "remove the quotes")
        try:
            return to_si(value, unit, si_unit)
        except ValueError as exc:
            self.fail(key, str(exc), f"give the value in {si_unit} or a unit listed")


def _objective(reader, spec, key="objective"):
    name = spec.get("name")
    options = {k: v for k, v in spec.items() if k not in ("name", "terms", "per_record")}
    if name == "weighted_sum":
        terms = spec.get("terms")
        if not isinstance(terms, list) or not terms:
            reader.fail(f"{key}.terms", "weighted_sum needs a list of terms",
                        'write terms = [{ name = "time_residual", weight = 1.0 }, { name = "log_psd", weight = 0.01 }]')
        built = []
        for i, term in enumerate(terms):
            if not isinstance(term, dict):
                reader.fail(f"{key}.terms[{i}]", "must be a table", 'write { name = "time_residual", weight = 1.0 }')
            weight = term.get("weight", 1.0)
            sub = {k: v for k, v in term.items() if k != "weight"}
            built.append((float(weight), _objective(reader, sub, f"{key}.terms[{i}]")[1]))
        return name, WeightedSum(terms=tuple(built))
    if name not in OBJECTIVES:
        reader.fail(f"{key}.name", f"unknown objective {name!r}",
                    f"{_suggest(str(name), OBJECTIVES)}use one of {', '.join(list(OBJECTIVES) + ['weighted_sum'])}")
    cls = OBJECTIVES[name]
    allowed = {f.name for f in fields(cls)}
    for k in options:
        if k not in allowed:
            reader.fail(f"{key}.{k}", f"objective {name!r} has no option {k!r}",
                        f"{_suggest(k, allowed)}options: {', '.join(sorted(allowed)) or 'none'}")
    if name == "wrms" and options.get("weighting", "paper") not in ("paper", "wk", "wd"):
        reader.fail(f"{key}.weighting", f"unknown weighting {options['weighting']!r}", "use 'paper', 'wk' or 'wd'")
    return name, cls(**options)


def _constraints(reader, specs):
    if not isinstance(specs, list):
        reader.fail("constraints", "must be an array of tables", "write [[constraints]] blocks")
    out = []
    for i, spec in enumerate(specs):
        name = spec.get("name")
        if name not in CONSTRAINTS:
            reader.fail(f"constraints[{i}].name", f"unknown constraint {name!r}",
                        f"{_suggest(str(name), CONSTRAINTS)}use one of {', '.join(CONSTRAINTS)}")
        cls = CONSTRAINTS[name]
        allowed = {f.name for f in fields(cls)}
        options = {k: v for k, v in spec.items() if k != "name"}
        for k in options:
            if k not in allowed:
                reader.fail(f"constraints[{i}].{k}", f"constraint {name!r} has no option {k!r}",
                            f"{_suggest(k, allowed)}options: {', '.join(sorted(allowed))}")
        out.append((name, cls(**{k: float(v) for k, v in options.items()})))
    return tuple(out)


def _free_parameters(reader, free):
    out = []
    for name, spec in free.items():
        key = f"parameters.free.{name}"
        if name not in seat.PARAMETERS_BY_NAME:
            reader.fail(key, f"unknown parameter {name!r}",
                        f"{_suggest(name, seat.PARAMETER_NAMES)}the seat model has {', '.join(seat.PARAMETER_NAMES)}")
        if not isinstance(spec, dict):
            reader.fail(key, "must be a table", f"write {name} = {{ initial = ..., lower = ..., upper = ..., unit = ... }}")
        unknown = set(spec) - {"initial", "lower", "upper", "unit"}
        if unknown:
            reader.fail(f"{key}.{sorted(unknown)[0]}", "is not a key of a free parameter",
                        "use initial, lower, upper and unit")
        for k in ("lower", "upper"):
            if k not in spec:
                reader.fail(f"{key}.{k}", "is missing", f"give the {k} bound")
        si = seat.PARAMETERS_BY_NAME[name].unit
        unit = spec.get("unit", si)
        vals = {}
        for k in ("initial", "lower", "upper"):
            if k in spec:
                vals[k] = reader.number({"value": spec[k], "unit": unit}, f"{key}.{k}", si)
        lo, hi = vals["lower"], vals["upper"]
        if lo > hi:
            reader.fail(key, f"lower bound {spec['lower']} {unit} is above upper bound {spec['upper']} {unit}",
                        "swap them or correct one")
        if lo <= 0:
            reader.fail(f"{key}.lower", f"lower bound {spec['lower']} {unit} must be positive for this physical "
                        "parameter", "give a positive lower bound")
        init = vals.get("initial", seat.DEFAULTS[name] if lo <= seat.DEFAULTS[name] <= hi else 0.5 * (lo + hi))
        if not lo <= init <= hi:
            side = "below its lower" if init < lo else "above its upper"
            note = (" (Table 1 of paper 001 has exactly this defect for C_s: initial 80 N s/m, lower bound 100)"
                    if name == "C_s" else "")
            reader.fail(f"{key}.initial", f"initial value {spec['initial']} {unit} is {side} bound "
                        f"[{spec['lower']}, {spec['upper']}] {unit}{note}",
                        f"set initial within the bounds, e.g. initial = {spec['lower'] if init < lo else spec['upper']}")
        out.append(FreeParameter(name, init, lo, hi, si, unit))
    if not out:
        reader.fail("parameters.free", "no free parameters", "add at least one [parameters.free.NAME] entry")
    return tuple(out)


def load_problem(path, records=None) -> Problem:
    """Read and check a problem definition; ``records`` (list of Recording) overrides [records]."""
    from ..io.load import load_recording
    path = Path(path)
    reader = _Reader(path)
    if not path.is_file():
        raise ProblemDefinitionError("no such problem file", source=str(path),
                                     fix="give the path to a .toml file, e.g. problems/c1c2_match.toml")
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ProblemDefinitionError(f"is not valid TOML: {exc}", source=str(path),
                                     fix="correct the syntax at the line named") from None
    for key in data:
        if key not in TOP_KEYS:
            reader.fail(key, "is not a section of a problem definition",
                        f"{_suggest(key, TOP_KEYS)}sections: {', '.join(sorted(TOP_KEYS))}")
    head = reader.table(data, "problem")
    kind = head.get("kind", "identify")
    if kind not in KINDS:
        reader.fail("problem.kind", f"unknown kind {kind!r}", "use 'identify' or 'optimize'")
    model = head.get("model", "seat")
    if model != "seat":
        reader.fail("problem.model", f"unknown model {model!r}", "this version runs the 'seat' model")
    params = reader.table(data, "parameters")
    fixed = {}
    for name, value in reader.table(params, "parameters.fixed", required=False).items():
        if name not in seat.PARAMETERS_BY_NAME:
            reader.fail(f"parameters.fixed.{name}", f"unknown parameter {name!r}",
                        f"{_suggest(name, seat.PARAMETER_NAMES)}the seat model has {', '.join(seat.PARAMETER_NAMES)}")
        fixed[name] = reader.number(value, f"parameters.fixed.{name}", seat.PARAMETERS_BY_NAME[name].unit)
    free = _free_parameters(reader, reader.table(params, "parameters.free"))
    both = set(fixed) & {p.name for p in free}
    if both:
        reader.fail(f"parameters.fixed.{sorted(both)[0]}", "is both fixed and free", "remove it from one of the two")
    objective_spec = reader.table(data, "objective")
    objective_name, objective = _objective(reader, objective_spec)
    constraints = _constraints(reader, data.get("constraints", []))
    if records is None:
        files = reader.table(data, "records").get("files")
        if not isinstance(files, list) or not files:
            reader.fail("records.files", "must list at least one recording", 'write files = ["data/highway_85kmh.csv"]')
        records = []
        for i, f in enumerate(files):
            fp = (path.parent / f) if not Path(f).is_absolute() else Path(f)
            if not fp.exists():
                reader.fail(f"records.files[{i}]", f"recording {f!r} not found (looked at {fp})",
                            "correct the path (relative to the problem file) or run `tuner generate`")
            needs = ("base_acc", "seat_acc") if getattr(objective, "needs_measured", True) else ("base_acc",)
            records.append(load_recording(fp, require=needs))
    options = {"per_record": bool(objective_spec.get("per_record", False)),
               "solver": data.get("solver", {}), "simulator": data.get("simulator", {})}
    full_fixed = {n: v for n, v in seat.DEFAULTS.items() if n not in {p.name for p in free}}
    full_fixed.update(fixed)
    return Problem(name=head.get("name", path.stem), kind=kind, free=free, fixed=full_fixed,
                   records=tuple(records), objective=objective, objective_name=objective_name,
                   constraints=constraints, description=head.get("description", ""), source=str(path),
                   options=options, model=model)
