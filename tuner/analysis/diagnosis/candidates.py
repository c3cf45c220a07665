"""The candidates: baseline + one library effect, re-identified on train and scored on holdout."""

from __future__ import annotations

import importlib
import math
import time
from dataclasses import replace

import numpy as np

from ...effects.problem import EffectProblem, fit
from ...parallel import single_blas_thread
from ...simulation.verification import screening
from .options import DiagnosisOptions
from .report import CandidateResult
from .signals import gap, wrms


def stall_rule(opt: DiagnosisOptions, floor_gap: float | None):
    """``polish``'s ``stall`` argument: (window [Jacobians], ``opt.stall_floors`` x ``floor_gap`` [-]), or
    None (no early stop) without a floor or with ``stall_floors`` 0. The floor is the holdout's; the
    train gap is the same metric on records of the same sensor and roads."""
    if floor_gap is None or not opt.stall_floors or not math.isfinite(floor_gap) or floor_gap <= 0.0:
        return None
    return (opt.stall_jacobians, opt.stall_floors * floor_gap)


def fit_candidate(
    base,
    effect,
    train,
    holdout,
    baseline_fit,
    seed_key,
    seed,
    opt: DiagnosisOptions,
    *,
    added=None,
    spawn_key=None,
    floor_gap=None,
) -> dict:
    """Re-identify baseline + ``effect`` (an ``Effect`` or an ``EffectSet``) on train and simulate
    holdout: a scan of ``opt.n_scan`` random points of the parameters of ``added`` (default: all of
    the effect's; for a ladder rung, the newly added member's) plus its defaults, with the other
    parameters at ``baseline_fit``'s point (half of the points with the effect's ``shape`` parameters
    at their defaults), then polishes of all parameters from the best ``opt.n_starts`` scan points,
    then ``simplest_form``. The scan's random points come from ``SeedSequence(seed,
    spawn_key=spawn_key or (7, seed_key))``, so a candidate's answer does not depend on which worker
    fits it. ``floor_gap``: the noise floor [-] the polishes' stall rule is stated in (``stall_rule``;
    None: trf's tolerances alone)."""
    # a worker process of a dask or joblib backend fits with one BLAS thread too, as run_diagnosis's
    # threads do (the same digits whichever backend fits it); kept, not restored: OpenBLAS's limit is
    # process-wide and the worker's other threads may be fitting
    single_blas_thread()
    if added is None and getattr(effect, "penalty", None) is not None:
        # a form-free shape (tuner.effects.shapes): knots at the data's reach, strength chosen on held-out train
        from ...effects.shapes.freedom import fit_shape_candidate

        return fit_shape_candidate(base, effect, train, holdout, baseline_fit, seed, opt)
    t0 = time.perf_counter()
    # a set holding a form-free shape (a ladder rung) keeps the shape's knots at the train records' reach
    from ...effects.shapes.freedom import set_references

    fixed = set_references(effect, base, tuple(train), baseline_fit.baseline, opt.skip_s)
    problem = EffectProblem(base, effect, tuple(train), opt.skip_s, fixed_effect=fixed)
    new = effect if added is None else added
    free = np.array([p.name not in fixed for p in new.parameters], dtype=bool)
    n_new = int(free.sum())
    nb = len(problem.lower) - n_new
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=spawn_key or (7, seed_key)))
    lo, hi = problem.lower[nb:], problem.upper[nb:]
    scan = np.vstack([problem.x0[nb:], lo + rng.random((opt.n_scan, n_new)) * (hi - lo)])
    shape = new.shape_mask()[free]
    if shape.any():  # the second half of the scan searches the simpler form (EffectParameter.shape)
        scan[1 + opt.n_scan // 2 :, shape] = problem.x0[nb:][shape]
    X = np.hstack([np.repeat(baseline_fit.x[None, :], len(scan), axis=0), scan])
    with screening():  # the scan only picks the polishes' starts (tuner.simulation.verification)
        ev = problem.evaluate(X)
    n_starts = opt.n_starts if added is None else opt.rung_starts
    order = [i for i in np.argsort(ev.F, kind="stable") if np.isfinite(ev.F[i])][:n_starts]
    best = fit(
        problem,
        seed=seed,
        starts=[X[i] for i in order] or [X[0]],
        tol=opt.fit_tol,
        stall=stall_rule(opt, floor_gap),
    )
    best = simplest_form(problem, best, opt.fit_tol)
    sims = problem.with_records(tuple(holdout)).simulate(best.x[None, :])
    return {
        "effect": effect,
        "fit": best,
        "problem": problem,
        "n_evaluations": best.n_evaluations + len(X),
        "sims": [s["seat_acc"][0] for s in sims],
        "time_s": time.perf_counter() - t0,
    }


def refit_candidate(base, effect, train, holdout, start, seed, opt: DiagnosisOptions, floor_gap=None) -> dict:
    """Re-identify baseline + ``effect`` on train from ``start`` (search coordinates: the baseline's
    free parameters, then the effect's) alone, with every parameter free, and simulate holdout; the
    answer ``fit_candidate`` gives. For the backward pass of the ladder (``ladder.prune``): a set
    without one member, from the values its members had in the larger set's fit, needs no scan."""
    single_blas_thread()
    t0 = time.perf_counter()
    # a set holding a form-free shape keeps its knots at the train records' reach (``start`` then holds no
    # coordinate for them: ``EffectProblem.fixed_effect``)
    from ...effects import NONE
    from ...effects.shapes.freedom import set_references

    plain = EffectProblem(base, NONE, tuple(train), opt.skip_s)
    start_si = plain.as_dicts(np.asarray(start, dtype=float)[: len(plain.lower)])[0]
    fixed = set_references(effect, base, tuple(train), start_si, opt.skip_s)
    problem = EffectProblem(base, effect, tuple(train), opt.skip_s, fixed_effect=fixed)
    best = simplest_form(
        problem,
        fit(
            problem,
            seed=seed,
            starts=[np.asarray(start, dtype=float)],
            tol=opt.fit_tol,
            stall=stall_rule(opt, floor_gap),
        ),
        opt.fit_tol,
    )
    sims = problem.with_records(tuple(holdout)).simulate(best.x[None, :])
    return {
        "effect": effect,
        "fit": best,
        "problem": problem,
        "n_evaluations": best.n_evaluations,
        "sims": [s["seat_acc"][0] for s in sims],
        "time_s": time.perf_counter() - t0,
    }


def library_forms(effect) -> dict:
    """{library effect name: values -> this shape's values} for a form-free shape that holds library
    effects as special cases (its module's ``LIBRARY_FORMS``); {} for anything else."""
    module = getattr(effect, "module", None)  # a fault's EffectSet has none; a library effect's, no forms
    return getattr(importlib.import_module(module), "LIBRARY_FORMS", {}) if module else {}


def restarts_from_library(raws) -> list:
    """(index into ``raws``, the library raw) for each form-free shape whose train fit ended above a
    library effect it holds (``library_forms``): the shape can be that effect exactly or nearly, so a
    worse fit is its search's failure, not its form's. Why: a shape's scan draws all its parameters at
    random, a library effect's only its few: the frame shape fitted a crooked riser worse than
    frame_mode, its own linear case (29 % against 49 % of the excess, held-out round 4's 10004)."""
    by_name = {r["effect"].name: r for r in raws}
    out = []
    for i, raw in enumerate(raws):
        held = [by_name[n] for n in library_forms(raw["effect"]) if n in by_name]
        held = [r for r in held if np.isfinite(r["fit"].f) and r["fit"].f < raw["fit"].f]
        if held:
            out.append((i, min(held, key=lambda r: r["fit"].f)))
    return out


def restart_from_library(base, raw, library_raw, train, holdout, seed, opt: DiagnosisOptions) -> dict:
    """``raw``'s shape refitted (``refit_candidate``) from ``library_raw``'s fitted point: its baseline
    values and the shape's values that are the library effect's (``library_forms``), clipped to the
    shape's bounds, every other shape parameter at its default; the refit's answer where it ends lower
    on train, else ``raw`` (the fits' times and evaluations added either way)."""
    shape, problem = raw["effect"], raw["problem"]
    lib_fit = library_raw["fit"]
    mapped = library_forms(shape)[library_raw["effect"].name](lib_fit.effect, lib_fit.baseline)
    bounds = {p.name: (p.lower, p.upper) for p in shape.parameters}
    values = shape.values({n: float(np.clip(v, *bounds[n])) for n, v in mapped.items()})
    start = problem.to_search(lib_fit.baseline, values)
    new = refit_candidate(base, shape, train, holdout, start, seed, opt)
    kept = new if new["fit"].f < raw["fit"].f else raw
    return dict(
        kept,
        n_evaluations=raw["n_evaluations"] + new["n_evaluations"],
        time_s=raw["time_s"] + new["time_s"],
    )


def simplest_form(problem, best, tol: float):
    """``best`` with each ``shape`` parameter (``EffectParameter.shape``) put back to its default where
    that raises the train gap by at most ``tol`` (relative: the polish's own tolerance), i.e. where the
    train records cannot tell the richer form from the simpler one. Why: a rebound stop the train
    records never reach leaves its clearance free, the polish wanders off along it (to a stop 5x
    further out, measured), and the holdout, which does reach it, then sees no stop; the simpler
    form is the one to extrapolate with."""
    free = np.array([p.name not in problem.fixed_effect for p in problem.effect.parameters], dtype=bool)
    shape = np.flatnonzero(problem.effect.shape_mask()[free])  # indices among the free coordinates
    if not shape.size:
        return best
    nb = len(problem.lower) - problem.n_effect
    x, f = best.x.copy(), best.f
    for i in shape:
        if x[nb + i] == problem.x0[nb + i]:
            continue
        trial = x.copy()
        trial[nb + i] = problem.x0[nb + i]
        ft = float(problem.evaluate(trial[None, :]).F[0])
        if np.isfinite(ft) and ft <= best.f * (1.0 + tol):
            x, f = trial, ft
    if np.array_equal(x, best.x):
        return best
    b, e = problem.as_dicts(x)
    return replace(best, result=replace(best.result, x=x, f=f), baseline=b, effect=e)


def score_candidate(
    raw, base, holdout, fs, k, base_record_gaps, base_gap, floor_gap, meas_wrms, opt: DiagnosisOptions, features=None
) -> CandidateResult:
    """Holdout gap [-] per record and overall, its shrink against the baseline [%], the Wk weighted
    RMS error [%] per record, and whether the candidate qualifies (``opt.min_excess_shrink``).
    ``features``: the holdout records' ``features.RecordFeatures`` (their measured seat after the skip
    and its variance, not computed again per candidate)."""
    effect, best = raw["effect"], raw["fit"]
    per_record, gaps = {}, []
    for i, (rec, a, g0) in enumerate(zip(holdout, raw["sims"], base_record_gaps)):
        ok = bool(np.all(np.isfinite(a)))
        if not ok:
            g = math.inf
        elif features is not None:  # the gap metric, signals.gap, with the measured variance read once
            r = a[k:] - features[i].seat
            g = float(np.mean(r * r) / features[i].variance)
        else:
            g = float(gap(a, rec.seat_acc, k))
        gaps.append(g)
        w = wrms(a, fs) if ok else math.nan
        per_record[rec.name] = {
            "gap": g,
            "shrink_pct": 100.0 * (1.0 - g / g0),
            "wrms_m_s2": w,
            "wrms_error_pct": 100.0 * (w / meas_wrms[rec.name] - 1.0),
        }
    g = float(np.mean(gaps))
    excess = base_gap - floor_gap
    excess_shrink = (base_gap - g) / excess if excess > 0 else 0.0
    return CandidateResult(
        effect=effect.name,
        description=effect.description,
        params={p.name: {"value": best.effect[p.name], "unit": p.unit} for p in effect.parameters},
        baseline_params={n: {"value": best.baseline[n], "unit": base.units[n]} for n in base.free_names},
        n_params=effect.n_params,
        train_gap=float(best.f),
        holdout_gap=g,
        shrink_pct=100.0 * (1.0 - g / base_gap),
        excess_shrink_pct=100.0 * excess_shrink,
        per_record=per_record,
        qualifies=bool(excess_shrink >= opt.min_excess_shrink),
        n_evaluations=int(raw["n_evaluations"]),
        time_s=float(raw["time_s"]),
    )
