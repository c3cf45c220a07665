"""Identification of a baseline + one effect on recordings: a problem the solvers accept, and a fit.

``EffectProblem`` duck-types ``tuner.problems.problem.Problem`` for the solvers in
``tuner.solvers`` (``evaluate(X, backend)`` -> F, G, failed; ``lower/upper/x0/names/free/
n_constraints/constraints/name/objective_name``). Its free parameters are the baseline's free
parameters followed by the effect's, in *search coordinates*: log10 of the SI value for
log-scaled parameters (spans of a decade or more), the SI value otherwise; ``to_si`` maps back.

Objective: the normalised time-domain residual of the seat acceleration [-], averaged over the
records, after a start-up transient of ``skip_s`` (``tuner.problems.objectives.TimeResidual``):
J = mean_r sum_t (a_sim - a_meas)^2 / sum_t (a_meas - mean)^2. A time-domain residual pins the
parameters (one RMS number per record does not: see the identifiability report).

``fit`` = optional GA (the Table 2 island GA of ``tuner.solvers``) for a global start, then a
bounded Gauss-Newton / Levenberg-Marquardt polish (scipy ``least_squares``, trust-region
reflective) on the residual vector, whose Jacobian is n + 1 parameter sets simulated in ONE batched
call per record. On this sum-of-squares objective it converges in tens of iterations where a
compass search needs thousands of evaluations.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..parallel import SerialBackend, split_rows
from ..problems.problem import Evaluation, FreeParameter, ParameterSpace
from .base import Effect
from .baselines import LOG_SCALED, NAMES, Baseline
from .kernel import simulate_effect

FAILED_RESIDUAL = 10.0      # objective given to sets that cannot be integrated (the mean scores 1)


@dataclass(frozen=True)
class Coordinate:
    name: str
    unit: str
    lower: float          # SI
    upper: float          # SI
    initial: float        # SI
    log: bool

    def to_search(self, value):
        return np.log10(value) if self.log else np.asarray(value, dtype=float)

    def to_si(self, value):
        return 10.0 ** np.asarray(value) if self.log else np.asarray(value, dtype=float)


@dataclass(frozen=True)
class EffectProblem(ParameterSpace):
    baseline: Baseline
    effect: Effect
    records: tuple
    skip_s: float = 1.0
    fixed_baseline: dict = field(default_factory=dict)   # baseline parameters pinned (SI) instead of free
    objective_name = "time_residual"
    objective_unit = "-"
    constraints = ()
    n_constraints = 0
    has_residuals = True

    # ----- coordinates -----------------------------------------------------------------------
    @property
    def coordinates(self) -> tuple:
        coords = [Coordinate(p.name, p.unit, p.lower, p.upper, p.initial, p.name in LOG_SCALED)
                  for p in self.baseline.free if p.name not in self.fixed_baseline]
        coords += [Coordinate(p.name, p.unit, p.lower, p.upper, p.default, p.log) for p in self.effect.parameters]
        return tuple(coords)

    @property
    def name(self) -> str:
        return f"{self.baseline.name}+{self.effect.name}"

    @property
    def free(self) -> tuple:
        return tuple(FreeParameter(c.name, float(c.to_search(c.initial)), float(c.to_search(c.lower)),
                                   float(c.to_search(c.upper)), ("log10 " + c.unit) if c.log else c.unit)
                     for c in self.coordinates)

    @property
    def n_effect(self) -> int:
        return self.effect.n_params

    def with_records(self, records) -> "EffectProblem":
        return EffectProblem(self.baseline, self.effect, tuple(records), self.skip_s, dict(self.fixed_baseline))

    def to_search(self, baseline_si: dict, effect_si=None) -> np.ndarray:
        """A point in search coordinates from baseline values {name: SI} and effect values (SI, in order)."""
        eff = self.effect.default_values() if effect_si is None else np.asarray(effect_si, dtype=float)
        vals = [baseline_si[c.name] for c in self.coordinates[:len(self.coordinates) - self.n_effect]] + list(eff)
        return np.array([float(c.to_search(v)) for c, v in zip(self.coordinates, vals)])

    def to_si(self, X) -> tuple[np.ndarray, np.ndarray]:
        """(N, n_free) search coordinates -> ((N, 8) baseline in baselines.NAMES order, (N, n_effect))."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        coords = self.coordinates
        si = np.column_stack([c.to_si(X[:, j]) for j, c in enumerate(coords)]) if coords else np.zeros((len(X), 0))
        nb = len(coords) - self.n_effect
        names = [c.name for c in coords[:nb]]
        free_base = si[:, :nb]
        full = self.baseline.full(np.zeros((len(X), len(self.baseline.free))))
        for j, name in enumerate(NAMES):
            if name in self.fixed_baseline:
                full[:, j] = self.fixed_baseline[name]
        for j, name in enumerate(names):
            full[:, NAMES.index(name)] = free_base[:, j]
        return full, si[:, nb:]

    def as_dicts(self, x) -> tuple[dict, dict]:
        """({baseline name: SI} for all 8 baseline parameters, {effect name: SI}) of one point."""
        full, eff = self.to_si(x)
        return (dict(zip(NAMES, map(float, full[0]))), dict(zip(self.effect.names, map(float, eff[0]))))

    # ----- simulation -------------------------------------------------------------------------
    def simulate(self, X, records=None, outputs=("seat_acc",), backend=None) -> list:
        """Per record: dict output -> (N, T) plus '_unstable' (N,), for every row of X."""
        records = self.records if records is None else records
        full, eff = self.to_si(X)
        backend = backend or SerialBackend()
        chunks = split_rows(len(full), max(1, backend.jobs // max(1, len(records))) if len(full) > 1 else 1)
        tasks = [(i, s) for i in range(len(records)) for s in chunks]
        threads = 1

        def run(task):
            i, s = task
            rec = records[i]
            r = simulate_effect(self.effect, full[s], eff[s], rec.base_acc, rec.fs_hz, outputs=outputs,
                                threads=threads)
            return i, s, r

        parts = backend.map(run, tasks)
        sims = [{o: np.empty((len(full), rec.base_acc.size)) for o in outputs} | {"_unstable": np.zeros(len(full), bool)}
                for rec in records]
        for i, s, r in parts:
            for o in outputs:
                sims[i][o][s] = r.outputs[o]
            sims[i]["_unstable"][s] = r.unstable
        return sims

    def _skip(self, rec) -> int:
        return int(round(self.skip_s * rec.fs_hz))

    def residuals(self, X, backend=None) -> np.ndarray:
        """(N, M) residuals whose squared sums are the objective; rows that failed are NaN (the
        ``Problem.residuals`` contract, for least-squares solvers)."""
        R, failed = self.residuals_and_failed(X, backend=backend)
        R[failed] = np.nan
        return R

    def residuals_and_failed(self, X, backend=None) -> tuple[np.ndarray, np.ndarray]:
        """(N, M) residual vectors whose squared sum is the objective (failed rows: a constant vector
        of squared sum FAILED_RESIDUAL, so least squares sees a bad but finite point), and (N,) failed."""
        sims = self.simulate(X, backend=backend)
        pieces, failed = [], np.zeros(len(np.atleast_2d(X)), dtype=bool)
        n_rec = len(self.records)
        for sim, rec in zip(sims, self.records):
            k = self._skip(rec)
            meas = rec.seat_acc[k:]
            scale = 1.0 / np.sqrt(np.sum((meas - meas.mean()) ** 2) * n_rec)
            res = (sim["seat_acc"][:, k:] - meas) * scale
            bad = sim["_unstable"] | ~np.all(np.isfinite(res), axis=1)
            failed |= bad
            pieces.append(res)
        R = np.concatenate(pieces, axis=1)
        if failed.any():
            R[failed] = np.sqrt(FAILED_RESIDUAL / R.shape[1])
        return R, failed

    def evaluate(self, X, backend=None) -> Evaluation:
        X = np.atleast_2d(np.asarray(X, dtype=float))
        R, failed = self.residuals_and_failed(X, backend=backend)
        F = np.einsum("ij,ij->i", R, R)
        F = np.where(failed, np.inf, F)
        return Evaluation(F=F, G=np.zeros((len(X), 0)), failed=failed)


# ------------------------------------------------------------------------------------------ fit
@dataclass(frozen=True)
class Fit:
    """A fitted point: search coordinates ``x``, objective ``f`` [-], SI values, evaluations used."""
    x: np.ndarray
    f: float
    baseline: dict
    effect: dict
    n_evaluations: int
    status: str
    history: tuple = ()


def polish(problem: EffectProblem, x0, *, backend=None, max_iterations: int = 60, diff_step: float = 2e-3,
           tol: float = 1e-7) -> Fit:
    """Bounded Levenberg-Marquardt-type polish (scipy least_squares 'trf') from ``x0`` (search coords).

    Works in unit coordinates u = (x - lower) / (upper - lower); the Jacobian is a forward difference
    of step ``diff_step`` (backward at the upper bound) with all n + 1 sets in one batched call.
    """
    from scipy.optimize import least_squares

    lo, hi = problem.lower, problem.upper
    span = hi - lo
    n = len(lo)
    counter = {"n": 0}
    cache = {}

    def batch(U):
        X = lo + np.clip(U, 0.0, 1.0) * span
        R, failed = problem.residuals_and_failed(X, backend=backend)
        counter["n"] += len(X)
        return R, failed

    def fun(u):
        key = u.tobytes()
        if key not in cache:
            R, _ = batch(u[None])
            cache.clear()
            cache[key] = (R[0], None)
        return cache[key][0]

    def jac(u):
        key = u.tobytes()
        steps = np.where(u + diff_step <= 1.0, diff_step, -diff_step)
        U = np.vstack([u] + [u + steps[i] * np.eye(n)[i] for i in range(n)])
        R, _ = batch(U)
        cache.clear()
        cache[key] = (R[0], None)
        return ((R[1:] - R[0]) / steps[:, None]).T

    u0 = np.clip((np.asarray(x0, dtype=float) - lo) / span, 0.0, 1.0)
    if n == 0:
        R, _ = batch(u0[None])
        x = lo + u0 * span
        b, e = problem.as_dicts(x)
        return Fit(x, float(R[0] @ R[0]), b, e, counter["n"], "no free parameters")
    res = least_squares(fun, u0, jac=jac, bounds=(np.zeros(n), np.ones(n)), method="trf", x_scale=1.0,
                        ftol=tol, xtol=tol, gtol=tol, max_nfev=max_iterations)
    x = lo + np.clip(res.x, 0.0, 1.0) * span
    r = fun(np.clip(res.x, 0.0, 1.0))
    b, e = problem.as_dicts(x)
    return Fit(x, float(r @ r), b, e, counter["n"], "converged" if res.success else str(res.message))


def fit(problem: EffectProblem, *, seed: int, backend=None, starts=(), ga: dict | None = None,
        max_iterations: int = 60) -> Fit:
    """Identify ``problem``: optional GA (options ``ga`` for ``get_solver('ga', ...)``, seeded with the
    first start), then ``polish`` from the GA's best and from each of ``starts`` (search coords);
    the best polished point wins (ties: the earlier start)."""
    points, n_eval = [np.asarray(s, dtype=float) for s in starts], 0
    history = []
    if ga is not None:
        from ..solvers import get_solver
        res = get_solver("ga", **ga).solve(problem, seed=seed, backend=backend,
                                           x0=points[0] if points else None)
        n_eval += res.n_evaluations
        points.insert(0, np.asarray(res.x, dtype=float))
        history.append({"stage": "ga", "f": res.f, "n_evaluations": res.n_evaluations})
    if not points:
        points = [problem.x0]
    best = None
    for i, p in enumerate(points):
        f = polish(problem, p, backend=backend, max_iterations=max_iterations)
        n_eval += f.n_evaluations
        history.append({"stage": f"polish {i}", "f": f.f, "n_evaluations": f.n_evaluations})
        if best is None or f.f < best.f:
            best = f
    return Fit(best.x, best.f, best.baseline, best.effect, n_eval, best.status, tuple(history))
