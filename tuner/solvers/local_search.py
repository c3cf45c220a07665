"""Gradient-free local search with bounds, alone or as a polish after the GA.

Default method ``pattern``: a pattern search in bound-scaled coordinates
u = (x - lower)/(upper - lower) in [0, 1]^n on a rotating basis (see ``_adaptive_pattern``). Each
iteration polls 2n + 1 points in ONE batched evaluation (the simulator's strength) and moves to the
best improving one; when none improves, the steps halve. It stops when s < ``min_step`` or the evaluation budget is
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
    method: str = "pattern"        # "pattern" | "nelder-mead" | "powell" | "least_squares"
    initial_step: float = 0.1      # fraction of each bound range
    min_step: float = 1e-4         # fraction of each bound range
    max_evaluations: int = 4000

    def __post_init__(self):
        if self.method not in ("pattern", "nelder-mead", "powell", "least_squares"):
            raise ValueError(f"local search method must be 'pattern', 'nelder-mead', 'powell' or 'least_squares', "
                             f"got {self.method!r}")


class LocalSearch:
    name = "local"
    supports_constraints = True
    needs_symbolic_model = False

    def __init__(self, options: LocalSearchOptions | None = None, **kw):
        self.options = options or LocalSearchOptions(**kw)

    def _adaptive_pattern(self, u, f_u, score, counters, history, progress):
        """Batched pattern search on a rotating orthonormal basis (Rosenbrock's rotation).

        Each iteration polls u +- s_i d_i for every direction d_i, plus the extrapolated pattern
        move u + (u - u_previous), in one batched evaluation. A successful direction doubles its
        step, a failed iteration halves all steps; when an iteration fails after progress, the basis
        is re-orthogonalised (Gram-Schmidt) along the accumulated successful moves, so the search
        turns into the curved, correlated valleys that parameter identification produces.
        """
        opts = self.options
        n = len(u)
        basis = np.eye(n)
        steps = np.full(n, opts.initial_step)
        moved = np.zeros(n)               # accumulated successful displacement per direction
        u_prev = u.copy()
        it = 0
        while np.max(steps) >= opts.min_step:
            if counters["n_eval"] + 2 * n + 1 > opts.max_evaluations:
                return u, f_u, "max_evaluations", f"evaluation budget {opts.max_evaluations} used"
            offsets = np.vstack([steps[:, None] * basis, -steps[:, None] * basis])
            polls = np.vstack([u + offsets, (u + (u - u_prev))[None]])
            polls = np.clip(polls, 0.0, 1.0)
            f_p, _ = score(polls)
            best = int(np.argmin(f_p))
            if f_p[best] < f_u:
                u_prev = u
                if best < 2 * n:
                    i = best % n
                    moved[i] += steps[i] * (1 if best < n else -1)
                    steps[i] *= 2.0
                else:                       # pattern move: credit it to the basis by projection
                    moved += basis @ (polls[best] - u)
                u, f_u = polls[best], float(f_p[best])
            else:
                u_prev = u
                steps *= 0.5
                if np.count_nonzero(moved) and np.linalg.norm(moved) > 0:
                    basis = _rotate(basis, moved)
                    moved[:] = 0.0
            it += 1
            rec = {"iteration": it, "n_evaluations": counters["n_eval"], "best_scored": f_u,
                   "step": float(np.max(steps))}
            history.append(rec)
            if progress:
                progress(rec)
        return u, f_u, "converged", f"pattern steps below {opts.min_step} of the bound range"

    def _least_squares(self, problem, u, backend, counters, history, progress):
        """Trust-region reflective least squares (scipy) on the objective's residual vector, for
        sum-of-squares objectives such as the time-domain residual. Not gradient-free: the Jacobian is
        taken by forward differences, all n + 1 points of it in one batched simulation."""
        from scipy.optimize import least_squares
        if not problem.has_residuals or problem.n_constraints:
            raise ValueError(f"least_squares needs an unconstrained sum-of-squares objective (time_residual); "
                             f"{problem.objective_name!r} is not one: use method 'pattern'")
        opts = self.options
        lo, span = problem.lower, problem.upper - problem.lower
        h = 1e-6
        cache = {}

        def batch(U):
            r = problem.residuals(lo + np.clip(U, 0, 1) * span, backend=backend)
            counters["n_eval"] += len(U)
            return np.where(np.isfinite(r), r, 1e3)

        def fun(uu):
            key = uu.tobytes()
            if key not in cache:
                cache.clear()
                pts = np.vstack([uu, uu + h * np.eye(len(uu)) * np.where(uu + h > 1, -1, 1)[:, None]])
                cache[key] = batch(pts)
            rec = {"iteration": len(history) + 1, "n_evaluations": counters["n_eval"],
                   "best_scored": float(np.sum(cache[key][0] ** 2))}
            history.append(rec)
            if progress:
                progress(rec)
            return cache[key][0]

        def jac(uu):
            fun(uu)
            r = cache[uu.tobytes()]
            sign = np.where(uu + h > 1, -1, 1)
            return ((r[1:] - r[0]) / (h * sign[:, None])).T

        res = least_squares(fun, u, jac=jac, bounds=(0.0, 1.0), method="trf", x_scale="jac",
                            max_nfev=max(10, opts.max_evaluations // (len(u) + 1)), xtol=1e-10, ftol=1e-12)
        return np.clip(res.x, 0, 1), ("converged" if res.success else "max_evaluations"), str(res.message)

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
            u, f_u, status, message = self._adaptive_pattern(u, f_u, score, counters, history, progress)
        elif opts.method == "least_squares":
            u, status, message = self._least_squares(problem, u, backend, counters, history, progress)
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
        return OptimizationResult(
            problem=problem.name, solver=self.name, names=problem.names, units=tuple(p.unit for p in problem.free),
            x=tuple(map(float, x)), f=float(final.F[0]), objective=problem.objective_name,
            objective_unit=problem.objective_unit,
            constraints={name: float(final.G[0, j]) for j, (name, _) in enumerate(problem.constraints)},
            feasible=bool(final.feasible[0]), n_evaluations=counters["n_eval"] + 1, n_failed=counters["n_failed"],
            time_s=time.perf_counter() - start, seed=seed, status=status, message=message,
            history=tuple(history),
            extras={"options": asdict(opts), **{k: float(v[0]) for k, v in final.extras.items()}})


def _rotate(basis, moved):
    """Rosenbrock's rotation: new orthonormal basis whose first vector is the total successful move."""
    n = len(moved)
    a = np.array([basis[i:].T @ moved[i:] if np.any(moved[i:]) else basis[i] for i in range(n)])
    out = []
    for vec in a:
        for q in out:
            vec = vec - (vec @ q) * q
        norm = np.linalg.norm(vec)
        if norm < 1e-12:
            continue
        out.append(vec / norm)
    for e in np.eye(n):                # fill up if moves were linearly dependent
        if len(out) == n:
            break
        for q in out:
            e = e - (e @ q) * q
        if np.linalg.norm(e) > 1e-8:
            out.append(e / np.linalg.norm(e))
    return np.array(out)
