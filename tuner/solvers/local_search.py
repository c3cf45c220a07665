"""Gradient-free local search with bounds, alone or as a polish after the GA.

Default method ``pattern``: a compass (generalised pattern) search in bound-scaled coordinates
u = (x - lower)/(upper - lower) in [0, 1]^n. Each iteration polls the 2n points u +- s e_i in ONE
batched evaluation (the simulator's strength) and moves to the best improving poll point; when no
poll point improves, the step halves. It stops when s < ``min_step`` or the evaluation budget is
spent. Constraints: feasibility first (any feasible point beats any infeasible one; infeasible
points rank by their total violation), so a polish that starts feasible ends feasible; an exterior
penalty would let it settle slightly outside the constraint. ``nelder-mead`` and ``powell`` run
scipy.optimize.minimize with bounds on the same ranking, one point at a time.
"""
from __future__ import annotations

import time
from dataclasses import asdict, dataclass

import numpy as np

from .result import OptimizationResult

INFEASIBLE = 1e10    # scores above this are infeasible points, ranked by violation


def feasibility_first(F, G):
    """One scalar that orders points feasible-first, then by objective (or by violation)."""
    viol = np.sum(np.maximum(G, 0.0), axis=1) if G.size else np.zeros(len(F))
    with np.errstate(invalid="ignore"):
        score = np.where(viol > 0, INFEASIBLE * (1.0 + viol), F)
    return np.where(np.isfinite(score), score, np.inf)


@dataclass(frozen=True)
class LocalSearchOptions:
    method: str = "pattern"        # "pattern" | "nelder-mead" | "powell"
    initial_step: float = 0.1      # fraction of each bound range
    min_step: float = 1e-4         # fraction of each bound range
    max_evaluations: int = 2000

    def __post_init__(self):
        if self.method not in ("pattern", "nelder-mead", "powell"):
            raise ValueError(f"local search method must be 'pattern', 'nelder-mead' or 'powell', got {self.method!r}")


class LocalSearch:
    name = "local"
    supports_constraints = True
    needs_symbolic_model = False

    def __init__(self, options: LocalSearchOptions | None = None, **kw):
        self.options = options or LocalSearchOptions(**kw)

    def solve(self, problem, *, seed: int = 0, backend=None, progress=None, x0=None, **_) -> OptimizationResult:
        opts = self.options
        start = time.perf_counter()
        lo, hi = problem.lower, problem.upper
        span = hi - lo
        counters = {"n_eval": 0, "n_failed": 0}
        history = []

        def score(U):
            X = lo + np.clip(U, 0.0, 1.0) * span
            ev = problem.evaluate(X, backend=backend)
            counters["n_eval"] += len(X)
            counters["n_failed"] += int(ev.failed.sum())
            return feasibility_first(ev.F, ev.G), ev

        x_start = problem.x0 if x0 is None else np.asarray(x0, dtype=float)
        u = np.clip((x_start - lo) / span, 0.0, 1.0)
        f_u, ev = score(u[None])
        f_u = float(f_u[0])
        status, message = "converged", ""
        if opts.method == "pattern":
            n = len(u)
            step = opts.initial_step
            directions = np.vstack([np.eye(n), -np.eye(n)])
            it = 0
            while step >= opts.min_step:
                if counters["n_eval"] + 2 * n > opts.max_evaluations:
                    status, message = "max_evaluations", f"evaluation budget {opts.max_evaluations} used"
                    break
                polls = np.clip(u + step * directions, 0.0, 1.0)
                f_p, _ = score(polls)
                best = int(np.argmin(f_p))
                if f_p[best] < f_u:
                    u, f_u = polls[best], float(f_p[best])
                else:
                    step *= 0.5
                it += 1
                rec = {"iteration": it, "n_evaluations": counters["n_eval"], "best_scored": f_u, "step": step}
                history.append(rec)
                if progress:
                    progress(rec)
            if not message:
                message = f"pattern step below {opts.min_step} of the bound range"
        else:
            from scipy.optimize import minimize

            def fun(uu):
                val = float(score(np.asarray(uu)[None])[0][0])
                return val if np.isfinite(val) else 1e30

            res = minimize(fun, u, method="Nelder-Mead" if opts.method == "nelder-mead" else "Powell",
                           bounds=[(0.0, 1.0)] * len(u),
                           options={"maxfev": opts.max_evaluations, "xatol": opts.min_step, "xtol": opts.min_step}
                           if opts.method == "nelder-mead" else {"maxfev": opts.max_evaluations, "xtol": opts.min_step})
            u, f_u = np.clip(res.x, 0, 1), float(res.fun)
            status = "converged" if res.success else "max_evaluations"
            message = str(res.message)
        x = lo + u * span
        final = problem.evaluate(x[None], backend=backend)
        from ..problems.objectives import UNITS
        return OptimizationResult(
            problem=problem.name, solver=self.name, names=problem.names, units=tuple(p.unit for p in problem.free),
            x=tuple(map(float, x)), f=float(final.F[0]), objective=problem.objective_name,
            objective_unit=UNITS.get(problem.objective_name, "-"),
            constraints={name: float(final.G[0, j]) for j, (name, _) in enumerate(problem.constraints)},
            feasible=bool(final.feasible[0]), n_evaluations=counters["n_eval"] + 1, n_failed=counters["n_failed"],
            time_s=time.perf_counter() - start, seed=seed, status=status, message=message,
            history=tuple(history),
            extras={"options": asdict(opts), **{k: float(v[0]) for k, v in final.extras.items()}})
