"""Island-model genetic algorithm on pymoo, with the settings of Table 2 of paper 001 as defaults.

Each island is a pymoo ``GA`` driven by ask/tell; all islands' offspring of one generation are
evaluated in ONE batched call of the problem (one simulator call for the whole population).
Migration: every ``migration_interval`` generations, each island sends its best
max(1, round(migration_rate * subpopulation)) individuals to the next island on a ring
(island i -> i+1 mod n), where they replace the worst. With Table 2's rate 0.01 and
sub-populations of 10 that is one migrant (the paper's tool rounds up the same way).

Selection: tournaments of max(2, round(tournament_fraction * subpopulation)) individuals
(Table 2's "tournament size 0.5" read as a fraction, as in Isight's multi-island GA).
Replacement: generational with ``elite`` best parents kept (Table 2: elite 1).
Constraints: exterior penalty F + multiplier * (base + sum max(0, g))^exponent when violated
(Table 2: base 0, multiplier 1000, exponent 2), or pymoo's feasibility-first comparison.

Seeds: one seed -> SeedSequence -> one child per island; islands are stepped in a fixed order and
the population evaluation is bit-identical for any number of workers, so the result is too.
Checkpoints: with ``checkpoint=path`` the whole state is pickled atomically after every
generation; ``resume=True`` continues from it and ends where the uninterrupted run ends.
"""
from __future__ import annotations

import pickle
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from pymoo.algorithms.soo.nonconvex.ga import GA
from pymoo.core.evaluator import Evaluator
from pymoo.core.problem import Problem as PymooProblem
from pymoo.core.survival import Survival
from pymoo.operators.crossover.sbx import SBX
from pymoo.operators.mutation.pm import PM
from pymoo.operators.sampling.rnd import FloatRandomSampling
from pymoo.operators.selection.tournament import TournamentSelection
from pymoo.problems.static import StaticProblem

from .result import OptimizationResult


@dataclass(frozen=True)
class IslandGAOptions:
    islands: int = 10
    subpopulation: int = 10
    generations: int = 10              # including the initial one: budget = islands * subpopulation * generations
    crossover_rate: float = 1.0
    mutation_rate: float = 0.01        # per gene
    migration_rate: float = 0.01       # fraction of a sub-population
    migration_interval: int = 5
    elite: int = 1
    tournament_fraction: float = 0.5
    penalty_base: float = 0.0
    penalty_multiplier: float = 1000.0
    penalty_exponent: float = 2.0
    constraint_handling: str = "penalty"   # "penalty" | "feasibility_first"
    sbx_eta: float = 15.0
    pm_eta: float = 20.0
    topology: str = "ring"

    def __post_init__(self):
        if self.constraint_handling not in ("penalty", "feasibility_first"):
            raise ValueError(f"constraint_handling must be 'penalty' or 'feasibility_first', "
                             f"got {self.constraint_handling!r}")
        if self.topology != "ring":
            raise ValueError("only the ring migration topology is implemented (topology = 'ring')")
        for k in ("islands", "subpopulation", "generations"):
            if getattr(self, k) < 1:
                raise ValueError(f"{k} must be at least 1, got {getattr(self, k)}")


def penalised(F, G, opts: IslandGAOptions):
    """Exterior penalty of Table 2; infeasibility only adds when a constraint is violated."""
    viol = np.sum(np.maximum(G, 0.0), axis=1) if G.size else np.zeros(len(F))
    pen = np.where(viol > 0, opts.penalty_multiplier * (opts.penalty_base + viol) ** opts.penalty_exponent, 0.0)
    with np.errstate(invalid="ignore"):
        return np.where(np.isfinite(F) & np.isfinite(viol), F + pen, np.inf)


class _Bounds(PymooProblem):
    """Bounds only: evaluations happen outside pymoo, batched over all islands."""

    def __init__(self, n_var, n_ieq_constr, xl, xu):
        super().__init__(n_var=n_var, n_obj=1, n_ieq_constr=n_ieq_constr, xl=xl, xu=xu)


class _ElitistGenerational(Survival):
    """Offspring replace the parents, but the ``elite`` best parents survive."""

    def __init__(self, subpopulation: int, elite: int):
        super().__init__(filter_infeasible=False)
        self.subpopulation, self.elite = subpopulation, elite

    def _do(self, _, pop, n_survive=None, **kwargs):
        n_par = len(pop) - self.subpopulation if len(pop) > self.subpopulation else 0
        F, cv = pop.get("F", "cv")

        def order(idx):
            return idx[np.lexsort([F[idx, 0], cv[idx]])]

        if n_par == 0:
            return pop[order(np.arange(len(pop)))[:n_survive]]
        parents = order(np.arange(n_par))[:self.elite]
        children = order(np.arange(n_par, len(pop)))[:n_survive - len(parents)]
        return pop[order(np.concatenate([parents, children]))]


def _tournament(pop, P, random_state=None, **kwargs):
    """Winner of each row of P: lowest constraint violation, then lowest F; ties by lowest index."""
    F = pop.get("F")[:, 0]
    cv = pop.get("cv")
    keys = np.stack([cv[P], F[P]], axis=-1)
    winners = []
    for row, k in zip(P, keys):
        winners.append(row[np.lexsort([k[:, 1], k[:, 0]])[0]])
    return np.array(winners)[:, None]


class IslandGA:
    name = "ga"
    supports_constraints = True
    needs_symbolic_model = False

    def __init__(self, options: IslandGAOptions | None = None, **kw):
        self.options = options or IslandGAOptions(**kw)

    def _new_islands(self, problem, seed):
        opts = self.options
        n_g = problem.n_constraints if opts.constraint_handling == "feasibility_first" else 0
        pressure = max(2, int(round(opts.tournament_fraction * opts.subpopulation)))
        children = np.random.SeedSequence(seed).spawn(opts.islands)
        islands = []
        for child in children:
            alg = GA(pop_size=opts.subpopulation, n_offsprings=opts.subpopulation,
                     sampling=FloatRandomSampling(),
                     selection=TournamentSelection(func_comp=_tournament, pressure=pressure),
                     crossover=SBX(prob=opts.crossover_rate, eta=opts.sbx_eta),
                     mutation=PM(prob=1.0, prob_var=opts.mutation_rate, eta=opts.pm_eta),
                     survival=_ElitistGenerational(opts.subpopulation, opts.elite), eliminate_duplicates=False)
            alg.setup(_Bounds(len(problem.free), n_g, problem.lower, problem.upper), termination=("n_gen", opts.generations + 1),
                      seed=int(child.generate_state(1)[0]), verbose=False)
            islands.append(alg)
        return islands

    def _migrate(self, islands):
        opts = self.options
        n_mig = max(1, int(round(opts.migration_rate * opts.subpopulation)))
        outgoing = []
        for alg in islands:
            F, cv = alg.pop.get("F")[:, 0], alg.pop.get("cv")
            best = np.lexsort([F, cv])[:n_mig]
            outgoing.append([alg.pop[i].copy() for i in best])
        for i, alg in enumerate(islands):
            incoming = outgoing[(i - 1) % len(islands)]
            F, cv = alg.pop.get("F")[:, 0], alg.pop.get("cv")
            worst = np.lexsort([F, cv])[::-1][:len(incoming)]
            for slot, ind in zip(worst, incoming):
                alg.pop[slot] = ind.copy()

    def solve(self, problem, *, seed: int = 0, backend=None, progress=None, checkpoint=None,
              resume: bool = False, stop_after_generation: int | None = None, x0=None) -> OptimizationResult:
        opts = self.options
        start = time.perf_counter()
        state = None
        if resume and checkpoint and Path(checkpoint).exists():
            with open(checkpoint, "rb") as fh:
                state = pickle.load(fh)
            if state["seed"] != seed or state["options"] != asdict(opts) or state["problem"] != problem.name:
                raise ValueError(f"checkpoint {checkpoint} belongs to another run (problem {state['problem']!r}, "
                                 f"seed {state['seed']}); remove it or run without --resume")
        if state is None:
            state = {"islands": self._new_islands(problem, seed), "generation": 0, "history": [], "n_eval": 0,
                     "n_failed": 0, "best": None, "seed": seed, "options": asdict(opts), "problem": problem.name,
                     "elapsed": 0.0}
        islands = state["islands"]
        status, message = "max_evaluations", "generation budget used"
        while state["generation"] < opts.generations:
            gen = state["generation"]
            t_gen = time.perf_counter()
            asks = [alg.ask() for alg in islands]
            X = np.vstack([pop.get("X") for pop in asks])
            if gen == 0 and x0 is not None:
                X[0] = np.clip(x0, problem.lower, problem.upper)     # seed the initial guess in island 0
                asks[0][0].set("X", X[0].copy())
            ev = problem.evaluate(X, backend=backend)
            state["n_eval"] += len(X)
            state["n_failed"] += int(ev.failed.sum())
            scored = penalised(ev.F, ev.G, opts) if opts.constraint_handling == "penalty" else ev.F
            sizes = np.cumsum([0] + [len(p) for p in asks])
            for k, (alg, pop) in enumerate(zip(islands, asks)):
                sl = slice(sizes[k], sizes[k + 1])
                F = np.where(np.isfinite(scored[sl]), scored[sl], 1e300)[:, None]
                kwargs = {"F": F}
                if opts.constraint_handling == "feasibility_first" and problem.n_constraints:
                    kwargs["G"] = np.where(np.isfinite(ev.G[sl]), ev.G[sl], 1e300)
                Evaluator().eval(StaticProblem(alg.problem, **kwargs), pop)
                alg.tell(infills=pop)
            # track the best evaluated point (feasible first, then objective)
            viol = np.sum(np.maximum(ev.G, 0), axis=1) if ev.G.size else np.zeros(len(X))
            viol = np.where(ev.failed, np.inf, viol)
            i = int(np.lexsort([scored, viol])[0])
            cand = (float(viol[i]), float(scored[i]), X[i].copy(), float(ev.F[i]), ev.G[i].copy(),
                    {k: float(v[i]) for k, v in ev.extras.items()})
            if state["best"] is None or (cand[0], cand[1]) < (state["best"][0], state["best"][1]):
                state["best"] = cand
            state["generation"] = gen + 1
            if opts.migration_interval and state["generation"] % opts.migration_interval == 0 \
                    and state["generation"] < opts.generations and len(islands) > 1:
                self._migrate(islands)
            dt = time.perf_counter() - t_gen
            b = state["best"]
            rec = {"generation": state["generation"], "n_evaluations": state["n_eval"], "best_f": b[3],
                   "best_scored": b[1], "feasible": bool(b[0] <= 0), "n_failed": state["n_failed"],
                   "evaluations_per_s": len(X) / dt if dt > 0 else float("inf")}
            state["history"].append(rec)
            if progress:
                progress(rec)
            if checkpoint:
                from ..io.atomic import atomic_write_bytes
                atomic_write_bytes(checkpoint, pickle.dumps(state))
            if stop_after_generation is not None and state["generation"] >= stop_after_generation \
                    and state["generation"] < opts.generations:
                status, message = "stopped", f"stopped after generation {state['generation']} (resume to continue)"
                break
        viol, _, x, f, g, extras = state["best"]
        return OptimizationResult(
            problem=problem.name, solver=self.name, names=problem.names, units=tuple(p.unit for p in problem.free),
            x=tuple(map(float, x)), f=f, objective=problem.objective_name,
            objective_unit=problem.objective_unit,
            constraints={name: float(g[j]) for j, (name, _) in enumerate(problem.constraints)},
            feasible=bool(viol <= 0), n_evaluations=state["n_eval"], n_failed=state["n_failed"],
            time_s=time.perf_counter() - start, seed=seed, status=status, message=message,
            history=tuple(state["history"]), extras={"options": asdict(opts), **extras})
