"""Wall time of the seeds' whole workflows, each beside a scipy solve_ivp baseline measured in the same run.

    PYTHONPATH=. python benchmarks/speed_workflows.py [--quick] [--out results] [--seed 2026] [--jobs 2]
    -> results/speed.md, speed.json, speed_scaling.png                       (about 3 min on 2 cores)

1. 001 identification: the island GA of Table 2 (10 islands x 10 x 10 generations = 1000 evaluations) on
   problems/c1c2_identify_time.toml (one fit over the three 40 s highway records) and the paper's way,
   problems/c1c2_identify.toml (one GA per record, then averaged).
2. 001 damping match: problems/c1c2_match.toml with the GA, and its dense grid (tuner.report.landscape).
3. 000: 55 simulations of 120 s of the 001 seat on 000's vehicle corner (seat_on_vehicle.damping_sweep),
   against the seed's 15 hours for 55 runs of 120 s.
4. Scaling of the cost per evaluation with record length (10-600 s), population size (10-10 000) and
   workers (1, 2); peak memory (tracemalloc, ru_maxrss).

Baselines: the same evaluations with scipy solve_ivp RK45 rtol 1e-6 atol 1e-9 (seat:
tuner.models.reference.simulate_seat_reference; vehicle: the same quarter-car equations,
quarter_car.rhs_python, in solve_ivp). A baseline GA would take hours, so a few of its evaluations are
timed and the mean is multiplied by the evaluation count (stated as "sampled, extrapolated" wherever shown).
JIT compile time is excluded from every figure and reported on its own. Figures more than 30 % worse than
the previous results/speed.json (same mode) are listed as regressions. --quick: a tiny version of every
step for the test (seconds; its figures mean nothing).
"""
from __future__ import annotations

import argparse
import cProfile
import json
import math
import os
import platform
import pstats
import resource
import statistics
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numba  # noqa: E402
import numpy as np  # noqa: E402
import scipy  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

from tuner import report  # noqa: E402
from tuner.io.atomic import atomic_path, atomic_write_text  # noqa: E402
from tuner.io.recording import Recording  # noqa: E402
from tuner.models import quarter_car as qc  # noqa: E402
from tuner.models import seat_on_vehicle as sov  # noqa: E402
from tuner.models.reference import simulate_seat_reference  # noqa: E402
from tuner.models.seat_kernel import CHUNK  # noqa: E402
from tuner.models.seat_simulator import simulate_seat  # noqa: E402
from tuner.parallel import make_backend  # noqa: E402
from tuner.problems.definition import load_problem  # noqa: E402
from tuner.roads.iso8608 import class_mean, road_time_history  # noqa: E402
from tuner.runs import solve  # noqa: E402
from tuner.signals.metrics import running_rms  # noqa: E402
from tuner.signals.paper import paper_wrms  # noqa: E402
from tuner.signals.weighting import apply_weighting  # noqa: E402

SEED = 2026
REGRESSION_FACTOR = 1.3                     # a figure is a regression when its cost grew by more than 30 %
IVP = dict(method="RK45", rtol=1e-6, atol=1e-9)
IVP_TEXT = "scipy solve_ivp RK45 rtol 1e-6 atol 1e-9 max_step 1/fs"
SEED_000_HOURS = 15.0                       # 000: "55 simulations of 120 s each in 15 hour span" on one notebook
SEED_000_RUNS, SEED_000_RUN_S = 55, 120.0
SEED_001_GA_MIN = 40.0                      # the brief: a solve_ivp-based GA of 1000 evaluations of a 40 s record
ROADS_000 = (("C", 50.0), ("D", 32.0))      # ISO 8608 class, speed [km/h] (vehicle_workflows: 000's roads 1, 2)
BLOCK = 256                                 # sets per block for the blocked-evaluation comparison
TARGETS = {"ga_identify_s": 2.0, "sweep_000_s": 2.0, "slope_tol": 0.15, "script_s": 300.0}

FULL = dict(mode="full", repeats=3, ga={}, record_s=None, baseline_samples=3, baseline_samples_000=3,
            grid_n=101, roads_000=5, factors_000=tuple(np.round(np.arange(1, 12) * 0.2, 10)), run_000_s=120.0,
            lead_000_s=8.0, lengths_s=(10, 20, 40, 80, 150, 300, 600), length_pop=100,
            pops=(10, 32, 100, 320, 1000, 3200, 10000),
            layout_pops=(100, 1000, 10000), copy_bytes=256 * 2**20,
            fill_bytes=2**30, memory_pops=(1000, 10000), cold_jit=True)
QUICK = dict(mode="quick", repeats=1, ga={"islands": 2, "subpopulation": 4, "generations": 2}, record_s=3.0,
             baseline_samples=1, baseline_samples_000=1, grid_n=5, roads_000=1, factors_000=(0.8, 1.6),
             run_000_s=6.0, lead_000_s=2.0, lengths_s=(2, 4, 8), length_pop=8, pops=(10, 40), layout_pops=(8, 40),
             copy_bytes=16 * 2**20, fill_bytes=16 * 2**20,
             memory_pops=(40,), cold_jit=False)


# ------------------------------------------------------------------------------------------- machine
def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def l2_bytes() -> int | None:
    try:
        text = Path("/sys/devices/system/cpu/cpu0/cache/index2/size").read_text().strip()
        return int(text[:-1]) * 1024 if text.endswith("K") else int(text)
    except (OSError, ValueError):
        return None


def maxrss_bytes() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024          # Linux reports KiB


def machine() -> dict:
    return {"nproc": os.cpu_count(), "affinity_cpus": len(os.sched_getaffinity(0)), "cpu_model": cpu_model(),
            "l2_bytes_per_core": l2_bytes(), "numba_threads": numba.get_num_threads(),
            "python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__,
            "numba": numba.__version__, "loadavg_1_5_15_at_start": list(os.getloadavg())}


def memory_fill(n_bytes: int) -> dict:
    """Rate of filling n_bytes of fresh numpy memory, first and second time [B/s]. On a VM the first touch of
    guest memory never used before can be much slower than the page zeroing a second fill pays."""
    rates = []
    for _ in range(2):
        t0 = time.perf_counter()
        a = np.ones(n_bytes // 8)
        rates.append(n_bytes / (time.perf_counter() - t0))
        del a
    return {"bytes": n_bytes, "first_fill_bytes_per_s": rates[0], "second_fill_bytes_per_s": rates[1]}


def cold_compile_s() -> dict:
    """Compile time of the seat and quarter-car kernels in a fresh interpreter with an empty numba cache
    (first call minus second call)."""
    code = ("import time, numpy as np\n"
            "from tuner.models.seat_simulator import simulate_seat\n"
            "from tuner.models import seat, quarter_car as qc\n"
            "p = seat.parameter_matrix(); a = np.zeros(200)\n"
            "t0 = time.perf_counter(); simulate_seat(p, a, 200.0); t1 = time.perf_counter()\n"
            "simulate_seat(p, a, 200.0); t2 = time.perf_counter()\n"
            "road = qc.SampledRoad(np.zeros(401), 400.0, np.zeros(401)); q = qc.parameter_matrix()\n"
            "t3 = time.perf_counter(); qc.simulate_quarter_car(q, [road], 200.0, 1.0, ('body_acc',))\n"
            "t4 = time.perf_counter(); qc.simulate_quarter_car(q, [road], 200.0, 1.0, ('body_acc',))\n"
            "t5 = time.perf_counter(); print((t1 - t0) - (t2 - t1), (t4 - t3) - (t5 - t4))\n")
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONPATH=str(ROOT))
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    seat_s, qc_s = map(float, out.stdout.split()[-2:])
    return {"seat_kernel_cold_s": seat_s, "quarter_car_kernel_cold_s": qc_s}


def warm_up() -> float:
    """First calls of every compiled kernel in this process (loads numba's on-disk cache) [s]."""
    from tuner.models import seat
    t0 = time.perf_counter()
    simulate_seat(seat.parameter_matrix(), np.zeros(200), 200.0)
    simulate_seat(np.repeat(seat.parameter_matrix(), 2 * CHUNK, axis=0), np.zeros(200), 200.0, threads=2)
    road = qc.SampledRoad(np.zeros(401), 400.0, np.zeros(401))
    qc.simulate_quarter_car(np.repeat(qc.parameter_matrix(), 2 * CHUNK, axis=0), [road], 200.0, 1.0, ("body_acc",))
    make_backend(2).map(lambda s: None, [0, 1])
    return time.perf_counter() - t0


# ------------------------------------------------------------------------------------------- helpers
CPU_LOG = []                                # process CPU time [s] of every timed() call, all threads


def timed(fn, repeats: int):
    """(median wall [s], all walls [s], last result); appends the median process CPU time to CPU_LOG."""
    walls, cpus, out = [], [], None
    for _ in range(repeats):
        c0, t0 = time.process_time(), time.perf_counter()
        out = fn()
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    CPU_LOG.append(statistics.median(cpus))
    return statistics.median(walls), walls, out


def int_seed(seq) -> int:
    return int(seq.generate_state(1)[0])


def shorten(problem, record_s):
    if record_s is None:
        return problem
    return problem.with_records([r.segment(float(r.time[0]), float(r.time[0]) + record_s) for r in problem.records])


def random_sets(problem, n, rng) -> np.ndarray:
    return problem.lower + (problem.upper - problem.lower) * rng.random((n, len(problem.free)))


def reference_sims(problem, x):
    """solve_ivp outputs of one parameter set on every record of ``problem``, shaped like Problem.simulate."""
    full = problem.full_parameters(x[None])[0]
    sims = []
    for rec in problem.records:
        r = simulate_seat_reference(full, rec.base_acc, rec.fs_hz, **IVP)
        sims.append({"seat_acc": r["seat_acc"][None], "travel": r["travel"][None]})
    return sims


def baseline_evaluations(problem, X) -> dict:
    """Time a sample of evaluations of ``problem`` with solve_ivp; compare objectives with tuner's."""
    per_eval, per_record, rel = [], [[] for _ in problem.records], []
    for x in X:
        t0 = time.perf_counter()
        sims = []
        for k, rec in enumerate(problem.records):
            t1 = time.perf_counter()
            sims += reference_sims(problem.with_records([rec]), x)
            per_record[k].append(time.perf_counter() - t1)
        f_ref = float(np.asarray(problem.objective(sims, problem.records)).reshape(-1)[0])
        per_eval.append(time.perf_counter() - t0)
        f_tuner = float(problem.evaluate(x[None]).F[0])
        rel.append(abs(f_ref - f_tuner) / max(abs(f_ref), 1e-300))
    return {"n_sampled": len(X), "per_evaluation_s": per_eval, "mean_per_evaluation_s": float(np.mean(per_eval)),
            "per_record_mean_s": [float(np.mean(t)) for t in per_record],
            "objective_rel_diff_max": float(max(rel)), "method": IVP_TEXT}


def ga_row(name, problem, runs, walls, baseline_s, note, sims_per_eval, cpu_s):
    wall = statistics.median(walls)
    n = runs.n_evaluations
    return {"workflow": name, "problem": problem, "wall_s": wall, "walls_s": walls, "cpu_s": cpu_s, "n_evaluations": n,
            "evaluations_per_s": n / wall, "simulations_per_s": n * sims_per_eval / wall,
            "baseline_extrapolated_s": baseline_s, "speedup_vs_baseline": baseline_s / wall, "note": note,
            "best_f": runs.f, "best_x": list(runs.x)}


# ------------------------------------------------------------------------------------------- 001
def run_001(cfg, seq, jobs) -> dict:
    s_ga, s_base = seq.spawn(2)
    ga_seed = int_seed(s_ga)
    opts = cfg["ga"] or None
    ident = shorten(load_problem(ROOT / "problems" / "c1c2_identify_time.toml"), cfg["record_s"])
    paper = shorten(load_problem(ROOT / "problems" / "c1c2_identify.toml"), cfg["record_s"])
    reps = cfg["repeats"]
    _, w_id, r_id = timed(lambda: solve(ident, "ga", seed=ga_seed, jobs=jobs, solver_options=opts), reps)
    c_id = CPU_LOG[-1]
    _, w_id1, r_id1 = timed(lambda: solve(ident, "ga", seed=ga_seed, jobs=1, solver_options=opts), reps)
    c_id1 = CPU_LOG[-1]
    _, w_pa, r_pa = timed(lambda: solve(paper, "ga", seed=ga_seed, jobs=jobs, solver_options=opts), reps)
    c_pa = CPU_LOG[-1]
    rng = np.random.default_rng(s_base)
    base = baseline_evaluations(ident, random_sets(ident, cfg["baseline_samples"], rng))
    n_rec = len(ident.records)
    per_rec = base["per_record_mean_s"]
    base_id = base["mean_per_evaluation_s"] * r_id.n_evaluations
    # the paper's way: each per-record GA evaluates on its own record; the average is one 3-record evaluation
    per_ga = r_pa.n_evaluations - 1
    base_pa = sum(per_rec) * per_ga / n_rec + sum(per_rec)
    rec_s = ident.records[0].duration_s
    rows = [
        ga_row("001 identification, time residual over 3 records (Table 2 GA)", "c1c2_identify_time", r_id, w_id,
               base_id, f"{jobs} jobs", n_rec, c_id),
        ga_row("same, 1 job", "c1c2_identify_time", r_id1, w_id1, base_id, "1 job", n_rec, c_id1),
        ga_row("001 identification, the paper's way (one GA per record, averaged)", "c1c2_identify", r_pa, w_pa,
               base_pa, f"{jobs} jobs; {n_rec} GAs + 1 averaged evaluation", 1, c_pa),
    ]
    prof = breakdown(lambda: solve(ident, "ga", seed=ga_seed, jobs=1, solver_options=opts))
    return {"rows": rows, "baseline": base, "record_s": rec_s, "n_records": n_rec, "ga_seed": ga_seed,
            "breakdown": prof, "per_record_ga_evaluations": per_ga // n_rec,
            "same_result_1_and_%d_jobs" % jobs: bool(r_id.x == r_id1.x and r_id.f == r_id1.f),
            "brief_ga_40_min_s": SEED_001_GA_MIN * 60.0}


# ------------------------------------------------------------------------------------------- match
def run_match(cfg, seq, jobs) -> dict:
    s_ga, s_base = seq.spawn(2)
    ga_seed = int_seed(s_ga)
    match = shorten(load_problem(ROOT / "problems" / "c1c2_match.toml"), cfg["record_s"])
    backend = make_backend(jobs)
    _, w_ga, r_ga = timed(lambda: solve(match, "ga", seed=ga_seed, jobs=jobs, solver_options=cfg["ga"] or None),
                          cfg["repeats"])
    c_ga = CPU_LOG[-1]
    n = cfg["grid_n"]
    w_grid, walls_grid, grid = timed(lambda: report.landscape(match, n=n, backend=backend), cfg["repeats"])
    c_grid = CPU_LOG[-1]
    x_grid, f_grid = report.grid_optimum(*grid)
    base = baseline_evaluations(match, random_sets(match, cfg["baseline_samples"], np.random.default_rng(s_base)))
    per = base["mean_per_evaluation_s"]
    rows = [ga_row("001 damping match C_1, C_2 (Table 2 GA)", "c1c2_match", r_ga, w_ga, per * r_ga.n_evaluations,
                   f"{jobs} jobs", 1, c_ga)]
    rows.append({"workflow": f"001 damping match, dense grid {n} x {n}", "problem": "c1c2_match", "wall_s": w_grid,
                 "walls_s": walls_grid, "cpu_s": c_grid, "n_evaluations": n * n, "evaluations_per_s": n * n / w_grid,
                 "simulations_per_s": n * n / w_grid, "baseline_extrapolated_s": per * n * n,
                 "speedup_vs_baseline": per * n * n / w_grid,
                 "note": f"{jobs} jobs, one batched evaluation; runs " + ", ".join(f"{w:.2f}" for w in walls_grid) + " s",
                 "best_f": f_grid, "best_x": x_grid.tolist()})
    return {"rows": rows, "baseline": base, "ga_vs_grid_pct": 100.0 * (r_ga.f - f_grid) / f_grid,
            "record_s": match.records[0].duration_s}


# ------------------------------------------------------------------------------------------- 000
def scipy_chain(system, road, factor) -> np.ndarray:
    """000's run with solve_ivp: the vehicle corner (quarter_car.rhs_python, the kernel's equations) on the
    lead-in road, then the 001 seat on its body acceleration; returns the seat acceleration [m/s^2]."""
    veh = system.vehicle
    fs = road.fs_hz
    n_sub = max(1, math.ceil(1.0 / (fs * qc.MAX_STEP_S) - 1e-9))
    road_in = sov.lead_in_road(road, system.lead_s, 2 * n_sub)         # the same input as cab_floor_acc
    coef = qc.derived_coefficients(veh.params_for([factor]))[0]
    grid = np.arange(road_in.z.size) / road_in.fs_hz
    n_t = road.n_samples + int(round(system.lead_s * fs))
    t = np.arange(n_t) / fs

    def rhs(tt, s):
        return qc.rhs_python(s, np.interp(tt, grid, road_in.z), np.interp(tt, grid, road_in.velocity), coef)[:4]

    sol = solve_ivp(rhs, (0.0, t[-1]), np.zeros(4), t_eval=t, max_step=1.0 / fs, **IVP)
    if not sol.success:
        raise RuntimeError(f"vehicle solve_ivp failed: {sol.message}")
    zr, vr = road_in.sample(t)
    floor = np.array([qc.rhs_python(sol.y[:, k], zr[k], vr[k], coef)[1] for k in range(n_t)])
    return simulate_seat_reference(system.seat_params[0], floor, fs, **IVP)["seat_acc"]


def run_000(cfg, seq, jobs) -> dict:
    s_road, s_base = seq.spawn(2)
    rng = np.random.default_rng(s_road)
    kinds = [ROADS_000[i % len(ROADS_000)] for i in range(cfg["roads_000"])]
    roads = [road_time_history(class_mean(c), kmh / 3.6, cfg["run_000_s"], 200.0, rng) for c, kmh in kinds]
    factors = cfg["factors_000"]
    system = sov.SeatOnVehicle(lead_s=cfg["lead_000_s"])
    n_runs = len(roads) * len(factors)
    sweep = lambda j: sov.damping_sweep(system, roads, factors, backend=make_backend(j))  # noqa: E731
    w_par, walls_par, res = timed(lambda: sweep(jobs), cfg["repeats"])
    c_par = CPU_LOG[-1]
    w_ser, walls_ser, res1 = timed(lambda: sweep(1), cfg["repeats"])
    c_ser = CPU_LOG[-1]
    # baseline: a few (road, factor) runs with solve_ivp, objective compared with tuner's
    brng = np.random.default_rng(s_base)
    picks = brng.choice(n_runs, size=min(cfg["baseline_samples_000"], n_runs), replace=False)
    times, rel = [], []
    n_lead = int(round(system.lead_s * 200.0))
    for k in picks:
        r, f = divmod(int(k), len(factors))
        t0 = time.perf_counter()
        acc = scipy_chain(system, roads[r], factors[f])
        obj = float(np.max(running_rms(apply_weighting(acc, 200.0, "wk")[n_lead:], 200.0, system.tau_s)))
        times.append(time.perf_counter() - t0)
        ref = res.max_running_wrms_m_s2[r][f]
        rel.append(abs(obj - ref) / ref)
    per_run = float(np.mean(times))
    prof = breakdown(lambda: sweep(1))
    sim_s = cfg["run_000_s"] + system.lead_s
    seed_s = SEED_000_HOURS * 3600.0
    return {"roads": [f"class {c} at {kmh:g} km/h" for c, kmh in kinds], "factors": list(factors),
            "n_runs": n_runs, "run_s": cfg["run_000_s"], "lead_s": system.lead_s, "simulated_s_per_run": sim_s,
            "wall_s": w_par, "walls_s": walls_par, "cpu_s": c_par, "wall_1_job_s": w_ser, "walls_1_job_s": walls_ser,
            "cpu_1_job_s": c_ser,
            "same_result_1_and_%d_jobs" % jobs: res.max_running_wrms_m_s2 == res1.max_running_wrms_m_s2,
            "best_factor_per_road": list(res.best_factor), "breakdown": prof,
            "baseline": {"n_sampled": len(times), "per_run_s": times, "mean_per_run_s": per_run,
                         "extrapolated_s": per_run * n_runs, "objective_rel_diff_max": float(max(rel)),
                         "method": f"{IVP_TEXT}, vehicle (quarter_car.rhs_python) then seat (reference.py)"},
            "seed_s": seed_s, "seed_per_run_s": seed_s / SEED_000_RUNS,
            "speedup_vs_seed_workload": seed_s / SEED_000_RUNS * n_runs / w_par,
            "speedup_vs_baseline": per_run * n_runs / w_par}


# ------------------------------------------------------------------------------------------- scaling
def tiled_base(n: int) -> np.ndarray:
    """n samples of the three highway base accelerations, one after another, repeated."""
    recs = load_problem(ROOT / "problems" / "c1c2_identify_time.toml").records
    one = np.concatenate([r.base_acc for r in recs])
    return np.resize(one, n)


def per_eval_cost(fn, n, repeats, warm=True) -> float:
    """Median wall per evaluation [s] after one untimed warm-up call (on this VM the first touch of memory the
    guest has not used before costs far more than the kernel's page zeroing; see the markdown)."""
    if warm:
        fn()
    return timed(fn, repeats)[0] / n


def first_touch_cost(full, base_acc, fs, repeats) -> dict:
    """The seat kernel (1 thread) writing into a fresh np.empty output, as simulate_seat does, against
    writing into one it has written before: the difference is the cost of first-touching the pages."""
    from tuner.models import seat
    from tuner.models.seat_kernel import integrate_batch
    n = full.shape[0]
    dt = 1.0 / fs
    n_sub = max(1, math.ceil(dt / 1.25e-3 - 1e-9))
    coef = np.ascontiguousarray(seat.derived_coefficients(full))
    want = np.array([name in ("seat_acc", "travel") for name in seat.OUTPUTS])
    scale = 1.0 / seat.FRICTION_WIDTH_M_S
    previous = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        fresh = per_eval_cost(lambda: integrate_batch(base_acc, dt, n_sub, coef, scale, want,
                                                      np.empty((2, base_acc.size, n))), n, repeats)
        out = np.empty((2, base_acc.size, n))
        integrate_batch(base_acc, dt, n_sub, coef, scale, want, out)
        reused = per_eval_cost(lambda: integrate_batch(base_acc, dt, n_sub, coef, scale, want, out), n, repeats)
    finally:
        numba.set_num_threads(previous)
    return {"population": n, "fresh_output_ms_per_eval": fresh * 1e3, "reused_output_ms_per_eval": reused * 1e3}


def slope(xs, ys) -> float:
    return float(np.polyfit(np.log(xs), np.log(ys), 1)[0])


def plateau(ns, costs, tol=0.15):
    """Smallest N from which no larger population is more than ``tol`` cheaper per evaluation."""
    for i, n in enumerate(ns):
        if costs[i] <= (1.0 + tol) * min(costs[i:]):
            return int(n)
    return int(ns[-1])


def run_scaling(cfg, seq) -> dict:
    s_len, s_pop = seq.spawn(2)
    match = load_problem(ROOT / "problems" / "c1c2_match.toml")
    fs = match.records[0].fs_hz
    reps = cfg["repeats"]
    # (a) record length, 1 worker (a shared machine's second core is least trustworthy)
    n_pop = cfg["length_pop"]
    X = random_sets(match, n_pop, np.random.default_rng(s_len))
    full = match.full_parameters(X)
    base_all = tiled_base(int(max(cfg["lengths_s"]) * fs))
    length_rows = []
    for L in cfg["lengths_s"]:
        base = base_all[: int(L * fs)]
        prob = match.with_records([Recording.from_base_acc(base, fs, source=f"tiled highway records {L:g} s")])
        sim = per_eval_cost(lambda: simulate_seat(full, base, fs, outputs=("seat_acc", "travel"), threads=1),
                            n_pop, reps)
        ev = per_eval_cost(lambda: prob.evaluate(X, backend=make_backend(1)), n_pop, reps)
        length_rows.append({"record_s": L, "samples": base.size, "simulate_ms_per_eval": sim * 1e3,
                            "evaluate_ms_per_eval": ev * 1e3})
    Ls = [r["record_s"] for r in length_rows]
    slopes = {"simulate": slope(Ls, [r["simulate_ms_per_eval"] for r in length_rows]),
              "evaluate": slope(Ls, [r["evaluate_ms_per_eval"] for r in length_rows])}
    # (b) population size x workers, on the 40 s record with the match problem's FFT objective
    rec = match.records[0]
    rng = np.random.default_rng(s_pop)
    pop_rows = []
    for n in cfg["pops"]:
        X = random_sets(match, n, rng)
        full = match.full_parameters(X)
        r = reps if n <= 1000 else 1
        row = {"population": n}
        for w in (1, 2):
            sim = lambda: simulate_seat(full, rec.base_acc, fs, outputs=("seat_acc", "travel"), threads=w)  # noqa: E731
            sim()
            u0 = resource.getrusage(resource.RUSAGE_SELF)
            row[f"simulate_{w}_threads_ms_per_eval"] = 1e3 * per_eval_cost(sim, n, r, warm=False)
            u1 = resource.getrusage(resource.RUSAGE_SELF)
            if w == 1:
                row["simulate_1_thread_minor_faults_per_eval"] = (u1.ru_minflt - u0.ru_minflt) / (n * r)
                row["simulate_1_thread_sys_share"] = (u1.ru_stime - u0.ru_stime) / max(
                    1e-12, (u1.ru_stime - u0.ru_stime) + (u1.ru_utime - u0.ru_utime))
            b = make_backend(w)
            row[f"evaluate_{w}_workers_ms_per_eval"] = 1e3 * per_eval_cost(lambda: match.evaluate(X, backend=b), n, r)
        if n > BLOCK:                   # the same population evaluated in blocks of BLOCK sets, 1 worker
            b = make_backend(1)
            row[f"evaluate_1_worker_blocks_of_{BLOCK}_ms_per_eval"] = 1e3 * per_eval_cost(
                lambda: [match.evaluate(X[k:k + BLOCK], backend=b) for k in range(0, n, BLOCK)], n, r)
        pop_rows.append(row)
    ns = [r["population"] for r in pop_rows]
    plateaus = {k: plateau(ns, [r[k] for r in pop_rows]) for k in pop_rows[0] if k.endswith("_ms_per_eval")}
    # (c) why: memory layout of the outputs for the FFT objective, memory bandwidth, a 2-worker dispatch
    layout = []
    for n in cfg["layout_pops"]:
        r = reps if n <= 1000 else 1
        full = match.full_parameters(random_sets(match, n, rng))
        acc = simulate_seat(full, rec.base_acc, fs, outputs=("seat_acc",), threads=1)["seat_acc"]
        contig = np.ascontiguousarray(acc)
        layout.append({
            "population": n, "strides_bytes": list(acc.strides),
            "paper_wrms_strided_ms_per_eval": 1e3 * per_eval_cost(lambda: paper_wrms(acc, fs), n, r),
            "paper_wrms_contiguous_ms_per_eval": 1e3 * per_eval_cost(lambda: paper_wrms(contig, fs), n, r),
            "rfft_strided_ms_per_eval": 1e3 * per_eval_cost(lambda: np.fft.rfft(acc, axis=-1), n, r),
            "rfft_contiguous_ms_per_eval": 1e3 * per_eval_cost(lambda: np.fft.rfft(contig, axis=-1), n, r),
            "make_contiguous_ms_per_eval": 1e3 * per_eval_cost(lambda: np.ascontiguousarray(acc), n, r)})
        del acc, contig
    first_touch = []
    for n in cfg["layout_pops"]:
        first_touch.append(first_touch_cost(match.full_parameters(random_sets(match, n, rng)), rec.base_acc, fs,
                                            reps if n <= 1000 else 1))
    src = np.ones(cfg["copy_bytes"] // 8)
    dst = np.empty_like(src)
    copy_s = timed(lambda: np.copyto(dst, src), 3)[0]
    del src, dst
    b2 = make_backend(2)
    dispatch = timed(lambda: b2.map(lambda s: None, [0, 1]), 5)[0]
    from concurrent.futures import ThreadPoolExecutor
    with ThreadPoolExecutor(2) as pool:
        pool_dispatch = timed(lambda: list(pool.map(lambda s: None, [0, 1])), 5)[0]
    # (d) memory: tracemalloc peak (numpy buffers; numba-internal scratch is not traced) and ru_maxrss
    memory = []
    for n in cfg["memory_pops"]:
        X = random_sets(match, n, rng)
        rss0 = maxrss_bytes()
        tracemalloc.start()
        match.evaluate(X, backend=make_backend(1))
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        memory.append({"population": n, "tracemalloc_peak_bytes": peak, "tracemalloc_peak_bytes_per_eval": peak / n,
                       "maxrss_increase_bytes": maxrss_bytes() - rss0})
    return {"lengths": length_rows, "length_population": n_pop, "slopes": slopes, "populations": pop_rows,
            "plateau_population": plateaus, "layout": layout, "joblib_2_dispatch_ms": dispatch * 1e3,
            "persistent_pool_2_dispatch_ms": pool_dispatch * 1e3, "first_touch": first_touch, "block": BLOCK,
            "copy_bandwidth_bytes_per_s": 2 * cfg["copy_bytes"] / copy_s, "copy_bytes": cfg["copy_bytes"],
            "memory": memory, "outputs_bytes_per_eval": rec.base_acc.size * 2 * 8, "samples": rec.base_acc.size,
            "chunk": CHUNK}


# ------------------------------------------------------------------------------------------- profile
GROUPS = (("seat kernel (numba)", lambda f, fn: f.endswith("seat_kernel.py")),
          ("quarter-car kernel (numba)", lambda f, fn: f.endswith("quarter_car.py") and fn == "integrate_batch"),
          ("FFT (numpy/scipy pocketfft)", lambda f, fn: "pocketfft" in f or "pocketfft" in fn or "/fft/" in f),
          ("GA bookkeeping (pymoo, island_ga)", lambda f, fn: "pymoo" in f or f.endswith("island_ga.py")),
          ("objectives, weighting, metrics (Python side)", lambda f, fn: "/tuner/signals/" in f
           or f.endswith("objectives.py") or f.endswith("problem.py")),
          ("numpy builtins (reductions, copies, arithmetic)", lambda f, fn: f == "~" or "/numpy/" in f))


def breakdown(fn) -> dict:
    """Share of the wall time by component (cProfile tottime, main thread only: run with 1 job)."""
    prof = cProfile.Profile()
    t0 = time.perf_counter()
    prof.enable()
    fn()
    prof.disable()
    wall = time.perf_counter() - t0
    shares = {name: 0.0 for name, _ in GROUPS}
    shares["other"] = 0.0
    for (file, _, func), (_, _, tt, _, _) in pstats.Stats(prof).stats.items():
        name = next((g for g, match in GROUPS if match(file, func)), "other")
        shares[name] += tt
    return {"wall_with_profiler_s": wall, "seconds": shares}


# ------------------------------------------------------------------------------------------- figures
def figures(doc) -> dict:
    """Flat figures for the regression check: name -> value, unit, which direction is better."""
    out = {}

    def add(name, value, unit, better):
        out[name] = {"value": float(value), "unit": unit, "better": better}
    for row, key in zip(doc["001"]["rows"], ("ga_identify_time", "ga_identify_time_1_job", "ga_identify_paper")):
        add(f"{key}_wall_s", row["wall_s"], "s", "lower")
        add(f"{key}_speedup_vs_solve_ivp", row["speedup_vs_baseline"], "x", "higher")
    for row, key in zip(doc["match"]["rows"], ("ga_match", "grid_match")):
        add(f"{key}_wall_s", row["wall_s"], "s", "lower")
        add(f"{key}_evaluations_per_s", row["evaluations_per_s"], "1/s", "higher")
    d = doc["000"]
    add("sweep_000_wall_s", d["wall_s"], "s", "lower")
    add("sweep_000_1_job_wall_s", d["wall_1_job_s"], "s", "lower")
    add("sweep_000_speedup_vs_solve_ivp", d["speedup_vs_baseline"], "x", "higher")
    sc = doc["scaling"]
    for r in sc["lengths"]:
        add(f"evaluate_ms_per_eval_{r['record_s']:g}s_record", r["evaluate_ms_per_eval"], "ms", "lower")
    for r in sc["populations"]:
        for k, v in r.items():
            if k.endswith("_ms_per_eval"):
                add(f"{k}_pop_{r['population']}", v, "ms", "lower")
    for m in sc["memory"]:
        add(f"tracemalloc_peak_bytes_per_eval_pop_{m['population']}", m["tracemalloc_peak_bytes_per_eval"], "B",
            "lower")
    add("script_wall_s", doc["script_wall_s"], "s", "lower")
    return out


def regressions(now: dict, previous: dict | None) -> list:
    """Figures whose cost grew by more than REGRESSION_FACTOR: new/old for 'lower', old/new for 'higher'."""
    if not previous or previous.get("mode") != now["mode"]:
        return []
    old = previous.get("figures", {})
    found = []
    for name, fig in now["figures"].items():
        o = old.get(name)
        if not o or not o.get("value") or not fig["value"]:
            continue
        factor = fig["value"] / o["value"] if fig["better"] == "lower" else o["value"] / fig["value"]
        if factor > REGRESSION_FACTOR:
            found.append({"figure": name, "previous": o["value"], "now": fig["value"], "unit": fig["unit"],
                          "better": fig["better"], "cost_factor": factor})
    return found


def checks(doc) -> list:
    d1 = doc["001"]["rows"][0]
    sl = doc["scaling"]["slopes"]["evaluate"]
    lens = doc["scaling"]["lengths"]
    return [
        {"name": f"001 GA identification (Table 2, {d1['n_evaluations']} evaluations x 3 records) < "
                 f"{TARGETS['ga_identify_s']:g} s wall", "value": d1["wall_s"], "unit": "s",
         "pass": d1["wall_s"] < TARGETS["ga_identify_s"]},
        {"name": f"000's workload ({doc['000']['n_runs']} runs x {doc['000']['run_s']:g} s) < "
                 f"{TARGETS['sweep_000_s']:g} s wall", "value": doc["000"]["wall_s"], "unit": "s",
         "pass": doc["000"]["wall_s"] < TARGETS["sweep_000_s"]},
        {"name": f"cost per evaluation linear in record length ({lens[0]['record_s']:g}-{lens[-1]['record_s']:g} s): "
                 f"log-log slope 1 +- {TARGETS['slope_tol']:g}", "value": sl, "unit": "-",
         "pass": abs(sl - 1.0) <= TARGETS["slope_tol"]},
        {"name": f"whole script < {TARGETS['script_s']:g} s", "value": doc["script_wall_s"], "unit": "s",
         "pass": doc["script_wall_s"] < TARGETS["script_s"]},
    ]


def plot(doc, path):
    sc = doc["scaling"]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    ax = axes[0]
    L = [r["record_s"] for r in sc["lengths"]]
    for key, label, m in (("simulate_ms_per_eval", "simulate_seat (1 thread)", "o-"),
                          ("evaluate_ms_per_eval", "Problem.evaluate, c1c2_match (1 worker)", "s-")):
        y = [r[key] for r in sc["lengths"]]
        ax.loglog(L, y, m, label=f"{label}: slope {slope(L, y):.2f}")
    ax.loglog(L, np.array(L) / L[0] * sc["lengths"][0]["simulate_ms_per_eval"], "k:", lw=1, label="slope 1")
    ax.set_xlabel("record length [s]")
    ax.set_ylabel("cost per evaluation [ms]")
    ax.set_title(f"record length (population {sc['length_population']})")
    ax.legend(fontsize=8)
    ax = axes[1]
    N = [r["population"] for r in sc["populations"]]
    for key, label, m in (("simulate_1_threads_ms_per_eval", "simulate_seat, 1 thread", "o-"),
                          ("simulate_2_threads_ms_per_eval", "simulate_seat, 2 threads", "o--"),
                          ("evaluate_1_workers_ms_per_eval", "Problem.evaluate, 1 worker", "s-"),
                          ("evaluate_2_workers_ms_per_eval", "Problem.evaluate, 2 workers", "s--")):
        ax.loglog(N, [r[key] for r in sc["populations"]], m, label=label)
    blk = f"evaluate_1_worker_blocks_of_{sc['block']}_ms_per_eval"
    nb_ = [r["population"] for r in sc["populations"] if blk in r]
    if nb_:
        ax.loglog(nb_, [r[blk] for r in sc["populations"] if blk in r], "^:",
                  label=f"Problem.evaluate, 1 worker, blocks of {sc['block']}")
    ax.axvline(sc["chunk"], color="grey", ls=":", lw=1)
    ax.text(sc["chunk"], ax.get_ylim()[1], f" chunk {sc['chunk']}", va="top", fontsize=8, color="grey")
    ax.set_xlabel("population size [parameter sets]")
    ax.set_ylabel("cost per evaluation [ms]")
    ax.set_title(f"population ({sc['samples'] / 200:g} s record at 200 Hz)")
    ax.legend(fontsize=8)
    ax = axes[2]
    rows = doc["001"]["rows"][:1] + doc["001"]["rows"][2:] + doc["match"]["rows"]
    names = ["001 ident.\n(time res.)", "001 ident.\n(per record)", "match GA", "match grid", "000 55 runs"]
    tuner_s = [r["wall_s"] for r in rows] + [doc["000"]["wall_s"]]
    ivp_s = [r["baseline_extrapolated_s"] for r in rows] + [doc["000"]["baseline"]["extrapolated_s"]]
    x = np.arange(len(names))
    ax.bar(x - 0.2, ivp_s, 0.4, label="solve_ivp (sampled, extrapolated)", color="tab:grey")
    ax.bar(x + 0.2, tuner_s, 0.4, label="tuner", color="tab:blue")
    ax.axhline(SEED_000_HOURS * 3600, color="tab:red", ls="--", lw=1, label="000: 55 runs in 15 h")
    ax.set_yscale("log")
    ax.set_xticks(x)
    ax.set_xticklabels(names, fontsize=8)
    ax.set_ylabel("wall time [s]")
    ax.set_title("workflows")
    ax.set_ylim(top=max(ivp_s + [SEED_000_HOURS * 3600]) * 30)
    ax.legend(fontsize=8, loc="upper right", ncol=2)
    fig.suptitle(f"benchmarks/speed_workflows.py ({doc['mode']} mode), {doc['machine']['nproc']} cores, "
                 f"1-min load {doc['machine']['loadavg_1_5_15_at_start'][0]:.2f} at start")
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)


# ------------------------------------------------------------------------------------------- markdown
def _t(s: float) -> str:
    """A wall time with a readable unit."""
    if s >= 3600:
        return f"{s / 3600:.2f} h"
    if s >= 120:
        return f"{s / 60:.1f} min"
    return f"{s:.3g} s"


def markdown(doc) -> str:
    m, j, d0, sc = doc["machine"], doc["jit"], doc["000"], doc["scaling"]
    jobs = doc["jobs"]
    L = ["# Speed of the seeds' workflows", "",
         f"Produced by `benchmarks/speed_workflows.py` ({doc['mode']} mode, seed {doc['seed']}, {jobs} jobs) in one run; "
         "every tuner figure is measured in the same run as its baseline. Times are medians of "
         f"{doc['repeats']} runs unless stated; JIT compile time is excluded everywhere (see JIT below).", "",
         f"Machine: {m['cpu_model']}, nproc {m['nproc']} (affinity {m['affinity_cpus']}), numba threads "
         f"{m['numba_threads']}, L2 {m['l2_bytes_per_core'] / 2**20 if m['l2_bytes_per_core'] else float('nan'):g} MiB "
         f"per core; Python {m['python']}, numpy {m['numpy']}, scipy {m['scipy']}, numba {m['numba']}. "
         f"Shared machine: 1/5/15-min load average {', '.join(f'{v:.2f}' for v in m['loadavg_1_5_15_at_start'])} at "
         f"start, {', '.join(f'{v:.2f}' for v in m['loadavg_1_5_15_at_end'])} at end (on {m['nproc']} cores; a load "
         "above 1 means other jobs share the cores, which hurts the 2-worker figures most). Filling "
         f"{m['memory_fill']['bytes'] / 2**30:g} GiB of fresh memory at the start ran at "
         f"{m['memory_fill']['first_fill_bytes_per_s'] / 1e9:.2f} GB/s the first time and "
         f"{m['memory_fill']['second_fill_bytes_per_s'] / 1e9:.2f} GB/s the second (a VM backs guest memory on first "
         "touch); the scaling runs below are each preceded by an untimed warm-up run, the workflows are not.", "",
         "## Workflows", "",
         "| workflow | tuner wall [s] | tuner CPU [s] | evaluations [-] | evaluations per s [1/s] | simulations per s [1/s] | "
         f"{IVP_TEXT}, sampled and extrapolated [s] | speed-up vs solve_ivp [x] | notes |",
         "|---|---:|---:|---:|---:|---:|---:|---:|---|"]
    for row in doc["001"]["rows"] + doc["match"]["rows"]:
        L.append(f"| {row['workflow']} | {row['wall_s']:.3f} | {row['cpu_s']:.3f} | {row['n_evaluations']:,} | {row['evaluations_per_s']:,.0f} "
                 f"| {row['simulations_per_s']:,.0f} | {row['baseline_extrapolated_s']:,.0f} ({_t(row['baseline_extrapolated_s'])}) "
                 f"| {row['speedup_vs_baseline']:,.0f} | {row['note']} |")
    b0 = d0["baseline"]
    L.append(f"| 000 damper sweep, {d0['n_runs']} runs of {d0['run_s']:g} s (+ {d0['lead_s']:g} s lead-in) | "
             f"{d0['wall_s']:.3f} | {d0['cpu_s']:.3f} | {d0['n_runs']} | {d0['n_runs'] / d0['wall_s']:,.0f} | {2 * d0['n_runs'] / d0['wall_s']:,.0f} "
             f"(vehicle + seat) | {b0['extrapolated_s']:,.0f} ({_t(b0['extrapolated_s'])}) | {d0['speedup_vs_baseline']:,.0f} | "
             f"{jobs} jobs; 1 job {d0['wall_1_job_s']:.3f} s wall, {d0['cpu_1_job_s']:.3f} s CPU; 000's notebook: {SEED_000_RUNS} runs in "
             f"{SEED_000_HOURS:g} h, i.e. {d0['speedup_vs_seed_workload']:,.0f}x that |")
    b1, bm = doc["001"]["baseline"], doc["match"]["baseline"]
    d1 = doc["001"]
    L += ["",
          f"Evaluation = one parameter set on every record of the problem: the time-residual identification "
          f"simulates {d1['n_records']} records of {d1['record_s']:g} s per evaluation, the paper's way and the match one "
          "record each. "
          f"The 000 run = vehicle corner + seat over {d0['simulated_s_per_run']:g} s (the {d0['lead_s']:g} s lead-in is "
          f"discarded), {len(d0['roads'])} ISO 8608 roads ({', '.join(d0['roads'])}) x {len(d0['factors'])} damper "
          f"factors ({d0['factors'][0]:g}-{d0['factors'][-1]:g}).", "",
          "Tuner CPU = process CPU time (all threads) of the median run; CPU below wall means the run waited for a "
          "core (a shared machine), CPU above wall means both cores worked.", "",
          "Baselines (sampled, extrapolated): the solve_ivp GA was not run. "
          f"{b1['n_sampled']} random Table 1 sets were evaluated with solve_ivp on the 3 records "
          f"({', '.join(f'{t:.2f}' for t in b1['per_evaluation_s'])} s per evaluation; per record "
          f"{', '.join(f'{t:.2f}' for t in b1['per_record_mean_s'])} s); the mean times the GA's evaluation count is the "
          f"baseline (the paper's way: per-record means x {d1['per_record_ga_evaluations']:,} per GA, + 1 averaged "
          "evaluation). Match: "
          f"{bm['n_sampled']} sets, {', '.join(f'{t:.2f}' for t in bm['per_evaluation_s'])} s each, times the GA's count "
          f"and the grid's. 000: {b0['n_sampled']} (road, factor) runs, {', '.join(f'{t:.1f}' for t in b0['per_run_s'])} s "
          f"each ({b0['method']}), times {d0['n_runs']}. GA bookkeeping is not added to the baselines, so the speed-ups are "
          "lower bounds. The baselines compute the same objectives: largest relative difference from tuner's "
          f"{100 * b1['objective_rel_diff_max']:.3g} % (identification), {100 * bm['objective_rel_diff_max']:.3g} % "
          f"(match), {100 * b0['objective_rel_diff_max']:.3g} % (000, max running wRMS).", "",
          f"The brief's solve_ivp GA of 001 (1000 evaluations of one 40 s record) took about {SEED_001_GA_MIN:g} min; "
          f"here the same kind of run is one of the paper's-way GAs, extrapolated at "
          f"{_t(b1['per_record_mean_s'][0] * d1['per_record_ga_evaluations'])} on this machine. 000's 15 h ran 000's own vehicle model in its "
          "own software on a notebook; our vehicle is a quarter-car corner of it (seat_on_vehicle.py), so the 15 h "
          "is a workload-size comparison, not like for like; the solve_ivp column is like for like.", "",
          f"Same answer with 1 and {jobs} jobs: identification {d1['same_result_1_and_%d_jobs' % jobs]}, 000 sweep "
          f"{d0['same_result_1_and_%d_jobs' % jobs]}. Match GA vs dense grid: {doc['match']['ga_vs_grid_pct']:+.3f} % "
          f"(GA best {doc['match']['rows'][0]['best_f']:.6g} m/s^2, grid best {doc['match']['rows'][1]['best_f']:.6g} m/s^2). "
          f"000's best factor per road: {', '.join(f'{b:g}' for b in d0['best_factor_per_road'])}.", "",
          "## Targets", ""]
    for c in doc["checks"]:
        L.append(f"- {'PASS' if c['pass'] else 'FAIL'}: {c['name']} (measured {c['value']:.3g} {c['unit']})")
    L += ["", "## JIT", ""]
    if j.get("seat_kernel_cold_s") is not None:
        L.append(f"Cold compile (fresh interpreter, empty numba cache, first call minus second): seat kernel "
                 f"{j['seat_kernel_cold_s']:.2f} s, quarter-car kernel {j['quarter_car_kernel_cold_s']:.2f} s. ")
    else:
        L.append("Cold compile not measured in quick mode. ")
    L[-1] += (f"First calls in this process (loading numba's on-disk cache, starting the thread pools): "
              f"{j['first_calls_this_process_s']:.2f} s. None of it is in the figures above.")
    # scaling
    L += ["", "## Cost per evaluation against record length", "",
          f"Population {sc['length_population']}, 1 thread / 1 worker, c1c2_match (paper-weighted RMS by FFT + travel "
          "constraint); records: the three highway base accelerations one after another, repeated.", "",
          "| record [s] | samples [-] | simulate_seat [ms per eval] | Problem.evaluate [ms per eval] | per s of record [ms/s] |",
          "|---:|---:|---:|---:|---:|"]
    for r in sc["lengths"]:
        L.append(f"| {r['record_s']:g} | {r['samples']:,} | {r['simulate_ms_per_eval']:.4f} | {r['evaluate_ms_per_eval']:.4f} "
                 f"| {r['evaluate_ms_per_eval'] / r['record_s']:.4f} |")
    L += ["", f"Log-log slopes: simulate_seat {sc['slopes']['simulate']:.3f}, Problem.evaluate {sc['slopes']['evaluate']:.3f} "
          "(1 = linear; the FFT adds a log T factor).", "",
          "## Cost per evaluation against population size and workers", "",
          f"The {sc['samples'] / 200:g} s highway 85 km/h record, c1c2_match; simulate_seat(threads=1|2) and "
          "Problem.evaluate with tuner.parallel.make_backend(1|2) (the backend splits the population into one chunk "
          "per worker, each simulated on one thread). Median of "
          f"{doc['repeats']} runs up to 1000 sets, one run above, each after one untimed warm-up run.", "",
          "| population [-] | simulate 1 thread [ms/eval] | simulate 2 threads [ms/eval] | evaluate 1 worker [ms/eval] | "
          f"evaluate 2 workers [ms/eval] | evaluate 1 worker in blocks of {sc['block']} [ms/eval] | "
          "simulate 1 thread: minor page faults [1/eval] | simulate 1 thread: system share of CPU time [%] |",
          "|---:|---:|---:|---:|---:|---:|---:|---:|"]
    blk = f"evaluate_1_worker_blocks_of_{sc['block']}_ms_per_eval"
    for r in sc["populations"]:
        L.append(f"| {r['population']:,} | {r['simulate_1_threads_ms_per_eval']:.4f} | {r['simulate_2_threads_ms_per_eval']:.4f} "
                 f"| {r['evaluate_1_workers_ms_per_eval']:.4f} | {r['evaluate_2_workers_ms_per_eval']:.4f} | "
                 + (f"{r[blk]:.4f}" if blk in r else "(one block)")
                 + f" | {r['simulate_1_thread_minor_faults_per_eval']:.1f} | {100 * r['simulate_1_thread_sys_share']:.0f} |")
    pl, pops = sc["plateau_population"], sc["populations"]
    l2 = m["l2_bytes_per_core"] or 0
    big = pops[-1]
    write_rate = sc["outputs_bytes_per_eval"] / (big["simulate_1_threads_ms_per_eval"] * 1e-3)
    share = [1.0 - r["simulate_1_threads_ms_per_eval"] / r["evaluate_1_workers_ms_per_eval"] for r in pops]
    small = pops[0]
    ft0, ft1 = sc["first_touch"][0], sc["first_touch"][-1]
    best_sim = min(r["simulate_1_threads_ms_per_eval"] for r in pops)
    L += ["", "### Where the cost per evaluation stops falling, and why", "",
          "Population from which no larger one is more than 15 % cheaper per evaluation: "
          + ", ".join(f"{k.replace('_ms_per_eval', '').replace('_', ' ')} {v:,}" for k, v in pl.items()) + ".", "",
          f"- SIMD chunks. The kernel integrates sets in chunks of seat_kernel.CHUNK = {sc['chunk']} with the set loop "
          "innermost (vectorised across sets); below a full chunk the per-sample work that does not depend on the set "
          "(input interpolation, loop control) is shared by fewer sets. 1 thread: "
          f"{small['simulate_1_threads_ms_per_eval']:.3f} ms/eval at N = {small['population']} against {best_sim:.3f} at "
          f"best. A 2nd thread can only help from 2 chunks ({2 * sc['chunk']} sets) on (simulate_seat runs 1 thread up to "
          f"{sc['chunk']} sets); Problem.evaluate with 2 workers gives each worker half the population, so each needs "
          f"{sc['chunk']}+ sets.",
          f"- Output stores. Each set writes {sc['outputs_bytes_per_eval'] / 1024:.0f} KiB (seat_acc, travel: "
          f"{sc['samples']:,} samples x 2 x 8 B), {write_rate / 1e9:.2f} GB/s at N = {big['population']:,} on 1 thread, "
          f"far below the {sc['copy_bandwidth_bytes_per_s'] / 1e9:.1f} GB/s of a {sc['copy_bytes'] / 2**20:.0f} MiB numpy "
          "copy (read + write), so bandwidth is not the limit. What can cost is the pattern: the kernel keeps the outputs "
          "as (T, N), so a chunk's consecutive samples land N x 8 B apart, and once the (T, N) array outgrows the caches "
          f"(a core's L2 is {l2 / 2**20:g} MiB, i.e. {max(1, int(l2 / sc['outputs_bytes_per_eval'])) if l2 else '?'} sets) "
          "the stores miss; and simulate_seat allocates a fresh output per call, whose pages the OS must fault in and "
          f"zero. The kernel alone (1 thread): from N = {ft0['population']:,} to {ft1['population']:,} its cost into an "
          f"already written output goes from {ft0['reused_output_ms_per_eval']:.3f} to {ft1['reused_output_ms_per_eval']:.3f} "
          f"ms/eval (store pattern, {100 * (ft1['reused_output_ms_per_eval'] / ft0['reused_output_ms_per_eval'] - 1):+.0f} %), "
          f"and a fresh output adds {100 * (ft1['fresh_output_ms_per_eval'] / ft1['reused_output_ms_per_eval'] - 1):+.0f} % "
          f"at N = {ft1['population']:,} (first touch):", "",
          "| population [-] | fresh output [ms/eval] | reused output [ms/eval] |", "|---:|---:|---:|"]
    for r in sc["first_touch"]:
        L.append(f"| {r['population']:,} | {r['fresh_output_ms_per_eval']:.4f} | {r['reused_output_ms_per_eval']:.4f} |")
    L += ["", "  (The population table's minor faults are few because numpy asks for transparent huge pages (madvise) for "
          "large arrays, 2 MiB per fault; its system share of CPU time includes zeroing them.)",
          "- Strided reads by the FFT objective. simulate_seat returns the (N, T) transposed view of the (T, N) output, "
          "so every objective reads each set's record with a stride of N x 8 B. Measured (one output, seat_acc):", "",
          "| population [-] | strides [B] | rfft on the view [ms/eval] | rfft on a C-contiguous copy [ms/eval] | "
          "paper_wrms on the view [ms/eval] | paper_wrms contiguous [ms/eval] | making the copy [ms/eval] |",
          "|---:|---|---:|---:|---:|---:|---:|"]
    for r in sc["layout"]:
        L.append(f"| {r['population']:,} | {r['strides_bytes']} | {r['rfft_strided_ms_per_eval']:.4f} | "
                 f"{r['rfft_contiguous_ms_per_eval']:.4f} | {r['paper_wrms_strided_ms_per_eval']:.4f} | "
                 f"{r['paper_wrms_contiguous_ms_per_eval']:.4f} | {r['make_contiguous_ms_per_eval']:.4f} |")
    mem_big = sc["memory"][-1]
    grid_row = doc["match"]["rows"][1]
    fill = m["memory_fill"]
    L += ["", f"- Fresh memory. One Problem.evaluate call keeps {mem_big['tracemalloc_peak_bytes_per_eval'] / 1e3:.0f} kB of "
          f"numpy buffers per set alive at once (tracemalloc, below): {mem_big['tracemalloc_peak_bytes'] / 1e9:.2f} GB at "
          f"N = {mem_big['population']:,}. Fresh memory on this VM fills at {fill['first_fill_bytes_per_s'] / 1e9:.2f} GB/s "
          f"the first time against {fill['second_fill_bytes_per_s'] / 1e9:.2f} GB/s the second, so a large population pays "
          "for memory more than for arithmetic on its first call: the dense grid (one call of "
          f"{grid_row['n_evaluations']:,} sets) ran in {', '.join(f'{w:.2f}' for w in grid_row['walls_s'])} s. Evaluating "
          f"in blocks of {sc['block']} sets (population table) bounds the buffers to "
          f"{sc['block'] * mem_big['tracemalloc_peak_bytes_per_eval'] / 1e6:.0f} MB."]
    L += ["", "- Share of Problem.evaluate (1 worker) spent outside the simulator (objective, constraint, checks): "
          + ", ".join(f"{100 * sh:.0f} % at N = {r['population']:,}" for sh, r in zip(share, pops)) + ".",
          f"- Starting joblib's threads for a 2-chunk map costs {sc['joblib_2_dispatch_ms']:.1f} ms per evaluate call, "
          f"which dominates small populations with 2 workers; a thread pool kept open (concurrent.futures) costs "
          f"{sc['persistent_pool_2_dispatch_ms']:.2f} ms for the same map.", "",
          "### Peak memory", "",
          "| population [-] | tracemalloc peak [MB] | per evaluation [kB] | ru_maxrss increase [MB] |", "|---:|---:|---:|---:|"]
    for r in sc["memory"]:
        L.append(f"| {r['population']:,} | {r['tracemalloc_peak_bytes'] / 1e6:,.1f} | {r['tracemalloc_peak_bytes_per_eval'] / 1e3:,.1f} "
                 f"| {r['maxrss_increase_bytes'] / 1e6:,.1f} |")
    L += ["", f"Problem.evaluate, 1 worker, c1c2_match. tracemalloc sees numpy's buffers (outputs, FFT spectra, "
          f"temporaries), not numba's scratch; ru_maxrss is the process's high-water mark ({doc['maxrss_end_bytes'] / 1e6:,.0f} MB at "
          "the end), so its increase is 0 when an earlier step already reached it. Memory grows linearly with the "
          "population because Problem.evaluate simulates the whole chunk at once.", "",
          "## Where the time goes (cProfile, 1 job)", "",
          "| component | 001 identification GA [s] | 000 sweep [s] |", "|---|---:|---:|"]
    bd = doc["breakdown"]
    for k in bd["001"]["seconds"]:
        L.append(f"| {k} | {bd['001']['seconds'][k]:.3f} | {bd['000']['seconds'][k]:.3f} |")
    L += [f"| total with profiler | {bd['001']['wall_with_profiler_s']:.3f} | {bd['000']['wall_with_profiler_s']:.3f} |", "",
          "cProfile's own overhead inflates the Python-heavy rows (pymoo). In the 000 sweep each of the "
          f"{d0['n_runs']} seat runs is a separate simulate_seat call with a single set (each run has its own cab-floor "
          "record, and the kernel takes one record for all sets), so the seat part runs without SIMD across sets.", "",
          "## Regressions", "",
          f"Against the previous results (same mode) in {doc['previous']['path']} "
          f"({doc['previous']['status']}); a figure is listed when its cost grew by more than "
          f"{100 * (REGRESSION_FACTOR - 1):.0f} % (times: new/old; rates and speed-ups: old/new).", ""]
    if doc["regressions"]:
        L += ["| figure | previous | now | unit | cost factor [x] |", "|---|---:|---:|---|---:|"]
        for r in doc["regressions"]:
            L.append(f"| {r['figure']} | {r['previous']:.4g} | {r['now']:.4g} | {r['unit']} | {r['cost_factor']:.2f} |")
        prev_load = doc["previous"].get("loadavg_1_5_15_at_start")
        if prev_load:
            L += ["", f"Previous run's 1-min load at start {prev_load[0]:.2f}; this run's "
                  f"{m['loadavg_1_5_15_at_start'][0]:.2f}."]
    else:
        L.append("none")
    L += ["", "![scaling](speed_scaling.png)", "", f"Script wall time {doc['script_wall_s']:.1f} s.", ""]
    return "\n".join(L)


# ------------------------------------------------------------------------------------------- main
def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="tiny version of every step (for the test)")
    ap.add_argument("--out", type=Path, default=ROOT / "results")
    ap.add_argument("--seed", type=int, default=SEED)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--previous", type=Path, default=None, help="results to compare with (default OUT/speed.json)")
    args = ap.parse_args(argv)
    cfg = QUICK if args.quick else FULL
    t_start = time.perf_counter()
    args.out.mkdir(parents=True, exist_ok=True)
    prev_path = args.previous or args.out / "speed.json"
    try:
        previous = json.loads(prev_path.read_text())
        prev_status = f"mode {previous.get('mode')}, from {previous.get('date', '?')}"
        if previous.get("mode") != cfg["mode"]:
            prev_status += "; other mode, not compared"
    except FileNotFoundError:
        previous, prev_status = None, "not present: nothing to compare"
    except (OSError, json.JSONDecodeError) as exc:
        previous, prev_status = None, f"unreadable ({exc}): nothing compared"

    mach = machine()
    mach["memory_fill"] = memory_fill(cfg["fill_bytes"])
    jit = cold_compile_s() if cfg["cold_jit"] else {"seat_kernel_cold_s": None, "quarter_car_kernel_cold_s": None}
    jit["first_calls_this_process_s"] = warm_up()
    seqs = dict(zip(("001", "match", "000", "scaling"), np.random.SeedSequence(args.seed).spawn(4)))
    doc = {"benchmark": "speed_workflows", "mode": cfg["mode"], "seed": args.seed, "jobs": args.jobs,
           "repeats": cfg["repeats"], "date": time.strftime("%Y-%m-%d %H:%M:%S"), "machine": mach, "jit": jit}
    steps = (("001", lambda: run_001(cfg, seqs["001"], args.jobs)),
             ("match", lambda: run_match(cfg, seqs["match"], args.jobs)),
             ("000", lambda: run_000(cfg, seqs["000"], args.jobs)),
             ("scaling", lambda: run_scaling(cfg, seqs["scaling"])))
    for name, step in steps:
        t0 = time.perf_counter()
        doc[name] = step()
        print(f"  {name}: {time.perf_counter() - t0:.1f} s", flush=True)
    doc["breakdown"] = {"001": doc["001"].pop("breakdown"), "000": doc["000"].pop("breakdown")}
    mach["loadavg_1_5_15_at_end"] = list(os.getloadavg())
    doc["maxrss_end_bytes"] = maxrss_bytes()
    doc["script_wall_s"] = time.perf_counter() - t_start
    doc["checks"] = checks(doc)
    doc["figures"] = figures(doc)
    doc["regressions"] = regressions(doc, previous)
    shown = prev_path.resolve()
    shown = shown.relative_to(ROOT) if shown.is_relative_to(ROOT) else shown
    doc["previous"] = {"path": str(shown), "status": prev_status,
                       "loadavg_1_5_15_at_start": (previous or {}).get("machine", {}).get("loadavg_1_5_15_at_start")}
    plot(doc, args.out / "speed_scaling.png")
    md = markdown(doc)
    atomic_write_text(args.out / "speed.json", json.dumps(doc, indent=2, default=float) + "\n")
    atomic_write_text(args.out / "speed.md", md)
    print(md)
    for c in doc["checks"]:
        print(f"{'PASS' if c['pass'] else 'FAIL'} {c['name']}: {c['value']:.4g} {c['unit']}")
    print("regressions: " + (", ".join(r["figure"] for r in doc["regressions"]) or "none"))
    return doc


if __name__ == "__main__":
    main()
