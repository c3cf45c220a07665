"""The `tuner` command: a thin layer over problems, solvers and analyses.

Every user error (bad file, bad key, bad option) prints one message naming what and how to fix
it and exits with status 2; results are written atomically, so nothing is left half-written.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .errors import TunerInputError

DEFAULT_SEED = 2026


def bundled_problems_dir() -> Path:
    here = Path(__file__).resolve().parent.parent / "problems"
    if here.is_dir():
        return here
    cwd = Path.cwd() / "problems"
    if cwd.is_dir():
        return cwd
    raise TunerInputError("the bundled problems/ folder was not found next to the package or in the current folder",
                          fix="run from a clone of tuner installed with `pip install -e .`, or pass a problem file")


def _shared(p: argparse.ArgumentParser, solver=True):
    p.add_argument("--seed", type=int, default=DEFAULT_SEED, help=f"random seed (default {DEFAULT_SEED})")
    p.add_argument("--jobs", type=int, default=2, help="parallel workers (default 2; results do not depend on it)")
    p.add_argument("--backend", choices=("auto", "serial", "joblib", "dask"), default="auto",
                   help="where evaluations run (default: joblib threads for --jobs > 1)")
    p.add_argument("--scheduler", default=None, help="dask.distributed scheduler address for --backend dask")
    p.add_argument("--out", type=Path, default=None, help="folder for result.json, summary.md and plots")
    if solver:
        p.add_argument("--solver", choices=("ga", "collocation", "local"), default=None,
                       help="solver (default: the problem file's [solver] name, else ga)")
        p.add_argument("--polish", action="store_true", help="polish the solver's result with local search")
        p.add_argument("--resume", action="store_true", help="resume an interrupted GA run from its checkpoint in --out")
        p.add_argument("--quiet", action="store_true", help="no progress display")
        p.add_argument("--warm-start", type=Path, default=None, metavar="RESULT.json",
                       help="start from the parameters of an earlier run's result.json (e.g. the GA's, for collocation)")


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="tuner", description="Identify seat suspension models from measured vibration "
                                 "and tune dampers for ride comfort.")
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("identify", help="identify model parameters (a problem of kind 'identify')")
    p.add_argument("problem", type=Path)
    _shared(p)
    p = sub.add_parser("optimize", help="optimise damper parameters (default: the bundled c1c2_match problem)")
    p.add_argument("problem", type=Path, nargs="?", default=None)
    _shared(p)
    p = sub.add_parser("sensitivity", help="±10 %% sensitivity of weighted RMS (Eq. 9-10 of 001)")
    p.add_argument("problem", type=Path)
    p.add_argument("--records", type=Path, nargs="+", default=None, help="recordings to use instead of the problem's")
    p.add_argument("--weighting", choices=("paper", "wk", "wd"), default="paper")
    p.add_argument("--out", type=Path, default=Path("sensitivity"))
    p = sub.add_parser("diagnose", help="diagnose the sim-to-real gap: where, which unmodelled effect, how far it shrinks")
    p.add_argument("--model", choices=("seat", "seat_linear"), default="seat", help="baseline model (default seat, 001)")
    p.add_argument("--train", type=Path, nargs="+", required=True, help="recordings to identify on")
    p.add_argument("--holdout", type=Path, nargs="+", required=True, help="recordings to judge the gap on")
    p.add_argument("--effects", nargs="+", default=None, help="candidate effects (default: the whole library)")
    p.add_argument("--json", type=Path, required=True, help="report to write")
    p.add_argument("--out", type=Path, default=None, help="folder for the plots")
    p.add_argument("--seed", type=int, default=DEFAULT_SEED)
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--backend", choices=("auto", "serial", "joblib", "dask"), default="auto",
                   help="where the candidate fits run (dask: one task per candidate)")
    p.add_argument("--scheduler", default=None, help="dask.distributed scheduler address for --backend dask")
    p = sub.add_parser("simulate", help="simulate the seat on a recording's base acceleration")
    p.add_argument("recording", type=Path)
    p.add_argument("--set", nargs="*", default=[], metavar="NAME=VALUE", help="seat parameters in SI, e.g. C_1=891.8")
    p.add_argument("--out", type=Path, required=True, help="CSV to write (time, base_acc, seat_acc, travel)")
    p = sub.add_parser("generate", help="remake the bundled synthetic recordings bit-identically")
    p.add_argument("--out", type=Path, default=None, help="folder (default problems/data)")
    p.add_argument("--seed", type=int, default=None)
    p = sub.add_parser("metrics", help="ride-comfort metrics of recordings")
    p.add_argument("files", type=Path, nargs="+")
    p.add_argument("--json", type=Path, default=None)
    p.add_argument("--weighting", choices=("wk", "paper", "wd"), default="wk")
    return ap


def _run_problem(args, kind):
    from .problems.definition import load_problem
    from .runs import progress_printer, solve, write_outputs
    from . import report

    path = args.problem or (bundled_problems_dir() / "c1c2_match.toml")
    problem = load_problem(path)
    if problem.kind != kind:
        raise TunerInputError(f"is a problem of kind {problem.kind!r}", source=str(path), where="key problem.kind",
                              fix=f"run it with `tuner {problem.kind}`")
    solver = args.solver or problem.options.get("solver", {}).get("name", "ga")
    out = args.out or Path("out") / problem.name
    out.mkdir(parents=True, exist_ok=True)
    ga_opts = problem.options.get("solver", {}).get("ga", {})
    n_gen = ga_opts.get("generations", 10) if solver == "ga" else None
    progress = None if args.quiet else progress_printer(sys.stderr, problem, n_gen)
    sys.stderr.write(f"tuner {kind} {problem.name}: {len(problem.free)} free parameters, "
                     f"{len(problem.records)} record(s) (bundled data are synthetic), solver {solver}, "
                     f"seed {args.seed}, {args.jobs} worker(s)\n")
    from .parallel import make_backend
    backend = make_backend(args.jobs, args.backend, args.scheduler)
    x0 = _warm_start(args.warm_start, problem) if args.warm_start else None
    result = solve(problem, solver, seed=args.seed, backend=backend, progress=progress, polish=args.polish,
                   checkpoint=out / "checkpoint.pkl" if solver == "ga" else None, resume=args.resume, x0=x0)
    ident = None
    if kind == "identify":
        try:
            from .analysis.identifiability import identifiability_report
            ident = identifiability_report(problem, result.x)
        except ImportError:
            ident = None
    files = write_outputs(problem, result, out, backend=backend, identifiability=ident)
    print(f"\n{problem.name}: {result.objective} = {result.f:.6g} {result.objective_unit}  "
          f"({result.solver}, {result.n_evaluations} evaluations, {result.n_failed} failed, {result.time_s:.2f} s)")
    print(report.text_table(problem, result.x))
    for line in report.constraint_lines(problem, result):
        print("constraint: " + line)
    if ident is not None:
        print("identifiability: " + ident.summary)
    print("wrote " + ", ".join(str(f) for f in files.values()))
    return 0


def _warm_start(path: Path, problem):
    """The free parameters' values from an earlier result.json (SI), as a start point."""
    import numpy as np
    try:
        params = json.loads(path.read_text())["params"]
        return np.array([float(params[n]["value"]) for n in problem.names])
    except FileNotFoundError:
        raise TunerInputError("no such result file", source=str(path), where="--warm-start",
                              fix="give the result.json an earlier `tuner optimize/identify --out DIR` wrote") from None
    except (KeyError, ValueError, TypeError) as exc:
        raise TunerInputError(f"has no value for free parameter {exc}", source=str(path), where="--warm-start",
                              fix=f"use a result of a problem with the free parameters {', '.join(problem.names)}") from None


def _simulate(args):
    import numpy as np
    from .io.load import load_recording
    from .io.recording import Recording
    from .io.save import save_recording_csv
    from .models import seat
    from .models.seat_simulator import simulate_seat

    rec = load_recording(args.recording)
    values = {}
    for item in args.set:
        name, _, val = item.partition("=")
        try:
            values[name] = float(val)
        except ValueError:
            raise TunerInputError(f"--set {item!r} is not NAME=NUMBER", fix="write e.g. --set C_1=891.8") from None
    try:
        params = seat.parameter_matrix(values)
    except ValueError as exc:
        raise TunerInputError(str(exc), where="--set", fix="use the parameter names listed") from None
    r = simulate_seat(params, rec.base_acc, rec.fs_hz)
    if r.unstable[0]:
        raise TunerInputError("these parameters cannot be integrated stably with the fixed step",
                              where="--set", fix="check the damper and bushing values (K_b/C must stay below ~2000 1/s)")
    out = Recording(rec.time, rec.base_acc, r["seat_acc"][0], r["travel"][0], source=str(args.out))
    save_recording_csv(out, args.out)
    from .signals.paper import paper_wrms
    print(f"simulated {rec.name}: seat RMS {np.sqrt(np.mean(out.seat_acc ** 2)):.4f} m/s^2, paper-weighted RMS "
          f"{paper_wrms(out.seat_acc, rec.fs_hz):.4f} m/s^2, travel std {1e3 * np.std(out.travel):.2f} mm -> {args.out}")
    return 0


def _generate(args):
    from .synthetic import DEFAULT_SEED as GEN_SEED, generate_bundled
    out = args.out or (bundled_problems_dir() / "data")
    seed = GEN_SEED if args.seed is None else args.seed
    report = generate_bundled(out, seed=seed, progress=lambda msg: sys.stderr.write(f"  {msg}\n"))
    for row in report:
        print(row)
    return 0


def _metrics(args):
    from .io.load import load_recording
    from .signals.metrics import record_metrics, seat_ratio
    from .io.atomic import atomic_write_text

    files = []
    keys = ("peak", "rms", "wrms", "mtvv", "vdv", "evdv", "crest", "rmq")
    print(f"weighting: {args.weighting}; accelerations in m/s^2, VDV/eVDV in m/s^1.75, crest and SEAT in -")
    print(f"{'file':28} {'signal':8} " + " ".join(f"{k:>8}" for k in keys) + f" {'SEAT':>7}")
    for path in args.files:
        rec = load_recording(path, require=("base_acc", "seat_acc"), min_duration_s=1.0)
        entry = {"path": str(path), "fs_hz": rec.fs_hz, "duration_s": rec.duration_s}
        for sig in ("seat_acc", "base_acc"):
            m = record_metrics(getattr(rec, sig), rec.fs_hz, weighting=args.weighting)
            entry[sig] = {k: float(m[k]) for k in keys}
        entry["seat"] = float(seat_ratio(rec.seat_acc, rec.base_acc, rec.fs_hz, weighting=args.weighting))
        for sig in ("seat_acc", "base_acc"):
            vals = " ".join(f"{entry[sig][k]:8.4f}" for k in keys)
            print(f"{Path(path).name[:28]:28} {sig:8} {vals}" + (f" {entry['seat']:7.3f}" if sig == "seat_acc" else ""))
        files.append(entry)
    if args.json:
        atomic_write_text(args.json, json.dumps({"weighting": args.weighting, "files": files}, indent=2))
        print(f"wrote {args.json}")
    return 0


def _sensitivity(args):
    from .analysis.sensitivity import sensitivity
    from .io.load import load_recordings
    from .problems.definition import load_problem
    from .io.atomic import atomic_write_text

    problem = load_problem(args.problem)
    records = load_recordings(args.records) if args.records else problem.records
    params = problem.as_dict(problem.x0)
    res = sensitivity(params, records, weighting=args.weighting)
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(args.out / "sensitivity.md", res.to_markdown())
    atomic_write_text(args.out / "sensitivity.json", json.dumps(res.to_dict(), indent=2))
    res.plot(args.out / "sensitivity.png")
    print(res.to_markdown())
    print(f"wrote {args.out}/sensitivity.md, sensitivity.json, sensitivity.png")
    return 0


def _diagnose(args):
    from .analysis.diagnosis import run_diagnosis
    from .effects import EFFECT_NAMES
    from .io.atomic import atomic_write_text
    from .io.load import load_recordings

    if args.effects:
        unknown = [e for e in args.effects if e not in EFFECT_NAMES]
        if unknown:
            raise TunerInputError(f"unknown effect {unknown[0]!r}", where="--effects",
                                  fix=f"choose from {', '.join(EFFECT_NAMES)}")
    need = ("base_acc", "seat_acc")
    train, holdout = load_recordings(args.train, require=need), load_recordings(args.holdout, require=need)
    sys.stderr.write(f"tuner diagnose: baseline {args.model}, {len(train)} train and {len(holdout)} holdout record(s)\n")
    backend = None
    if args.backend == "dask" or args.scheduler:
        from .parallel import make_backend
        backend = make_backend(args.jobs, "dask", args.scheduler)
    rep = run_diagnosis(train, holdout, model=args.model, seed=args.seed, jobs=args.jobs, effects=args.effects,
                        backend=backend, progress=lambda msg: sys.stderr.write(f"  {msg}\n"))
    atomic_write_text(args.json, rep.to_json())
    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        rep.plot(args.out)
    print(rep.summary)
    print(f"wrote {args.json}" + (f" and plots in {args.out}" if args.out else ""))
    return 0


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command in ("identify", "optimize"):
            return _run_problem(args, args.command)
        return {"simulate": _simulate, "generate": _generate, "metrics": _metrics, "diagnose": _diagnose,
                "sensitivity": _sensitivity}[args.command](args)
    except TunerInputError as exc:
        sys.stderr.write(f"tuner: error: {exc}\n")
        return exc.exit_status
    except KeyboardInterrupt:
        sys.stderr.write("tuner: interrupted; a GA run continues with --resume\n")
        return 130


if __name__ == "__main__":
    sys.exit(main())
