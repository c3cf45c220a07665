"""``run_diagnosis``: baseline, candidates, noise floor, where, how far, verdict -> ``DiagnosisReport``."""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from ...effects import EFFECT_NAMES, FORM_FREE, NONE, candidates_for, get_baseline
from ...effects.baselines import BASELINE_NAMES, Baseline
from ...effects.baselines import NAMES as SEAT_KERNEL_NAMES
from ...effects.faults import FAULT_NAMES, FAULTS
from ...effects.problem import EffectProblem, fit
from ...effects.sets import EffectSet, added_member
from ...errors import TunerInputError
from ...parallel import SerialBackend, make_backend, single_blas_thread
from .candidates import fit_candidate, refit_candidate, restart_from_library, restarts_from_library, score_candidate
from .coverage import travel_coverage
from .features import SpectraCache, record_features
from .ladder import band_gaps, climb, set_without
from .noise import noise_floors
from .options import DEFAULT_OPTIONS, DEFAULT_SEED, GAP_METRIC, DiagnosisOptions
from .propose import propose_test
from .readings import add_readings, name_shapes_by_library, reading_context, reads_linear, shape_sentences
from .report import DiagnosisReport
from .resample import BlockResampler
from .signals import band_table, gap, wrms
from .smoothing import sharper_friction_gaps
from .split import SwappedSplit
from .verdict import decide
from .where import locate


def check_records(train, holdout, opt: DiagnosisOptions):
    """(train, holdout, fs_hz) after refusing records without seat_acc, of another rate, or too short."""
    train, holdout = list(train), list(holdout)
    if not train:
        raise TunerInputError("no train records", fix="pass at least one recording after --train")
    if not holdout:
        raise TunerInputError("no holdout records", fix="pass at least one recording after --holdout")
    fs = train[0].fs_hz
    shortest_s = opt.skip_s + opt.min_analysed_s
    for rec in train + holdout:
        if rec.seat_acc is None:
            raise TunerInputError(
                "has no seat_acc column; the diagnosis compares the model with it",
                source=rec.source,
                fix="use recordings with time, base_acc and seat_acc",
            )
        if abs(rec.fs_hz - fs) > 1e-6 * fs:
            raise TunerInputError(
                f"is sampled at {rec.fs_hz:g} Hz, the first train record at {fs:g} Hz",
                source=rec.source,
                fix="resample the recordings to one rate",
            )
        if rec.duration_s < shortest_s:
            raise TunerInputError(
                f"lasts {rec.duration_s:g} s; the diagnosis needs at least {shortest_s:g} s",
                source=rec.source,
                fix="use longer recordings (20 s or more is better)",
            )
    return train, holdout, fs


# the physical candidates of each ``DiagnosisOptions.candidates``: every place has a form-free shape
# (the frame's since 2026-12-25, when ``frame_mode`` stood in for it in ``shapes``)
DEFAULT_PHYSICAL = {"library": EFFECT_NAMES, "shapes": FORM_FREE, "both": EFFECT_NAMES + FORM_FREE}


def _candidates(base, effects, which: str = "library"):
    """(effects and faults to try, {name: why not} for the library's others). Faults are one-member
    ``EffectSet``s, so they fit and simulate like any set. ``which``: ``DiagnosisOptions.candidates``,
    the physical candidates when ``effects`` names none."""
    names = None if effects is None else ((effects,) if isinstance(effects, str) else tuple(effects))
    faults = [FAULTS[n] for n in (FAULT_NAMES if names is None else [n for n in names if n in FAULTS])]
    physical = DEFAULT_PHYSICAL[which] if names is None else tuple(n for n in names if n not in FAULTS)
    try:
        cands, skipped = candidates_for(base, physical)
    except ValueError as exc:
        raise TunerInputError(
            f"{exc}, or a measurement fault: {', '.join(FAULT_NAMES)}",
            where="effects",
            fix="name effects of the library",
        ) from None
    if effects is not None or which != "both":  # say what the library has that was not tried, and why
        _, not_applicable = candidates_for(base)
        others = (
            "a form-free shape: tried with candidates 'shapes' or 'both' (tuner diagnose --candidates)"
            if which == "library"
            else "a parametric library effect: tried with candidates 'library' or 'both' (tuner diagnose --candidates)"
        )
        for name in EFFECT_NAMES + FORM_FREE + FAULT_NAMES:
            if name not in skipped and name not in {e.name for e in cands} | {f.name for f in faults}:
                skipped[name] = not_applicable.get(name, "not requested" if effects is not None else others)
    return cands + [EffectSet((f,)) for f in faults], skipped


def _seed_key(candidate) -> int:
    """A candidate's place in the library (effects, faults, then the shapes): its scan's seed, whatever
    is tried (the shapes come last so that the library's candidates keep the seeds they had)."""
    return (EFFECT_NAMES + FAULT_NAMES + FORM_FREE).index(added_member(candidate).name)


def run_diagnosis(
    train,
    holdout,
    *,
    model: str = "seat",
    seed: int = DEFAULT_SEED,
    jobs: int = 1,
    progress=None,
    effects=None,
    backend=None,
    options: DiagnosisOptions | None = None,
) -> DiagnosisReport:
    """Diagnose the gap between ``model`` identified on ``train`` and the ``holdout`` recordings.

    train, holdout: lists of ``tuner.io.Recording`` with seat_acc (and ideally travel), one sample
    rate. ``model``: a baseline of ``tuner.effects.baselines`` ("seat": 001; "seat_linear"; "air_seat":
    002's air seat of the bundled seat file), or a ``Baseline`` (e.g. ``air_seat_baseline(setup)``).
    ``effects``: names to try (default: every library effect that applies to the model).
    ``jobs``: candidates fitted in parallel threads (the answer does not depend on it).
    ``progress(message: str)`` is called at each stage. ``backend`` (from ``tuner.parallel.make_backend``,
    e.g. dask) overrides ``jobs``: each candidate fit is one unit of work. ``options``: the thresholds
    (``DiagnosisOptions``; default its defaults), written into the report. Returns a ``DiagnosisReport``.
    """
    with single_blas_thread():  # restored on return: the caller's BLAS threads are the caller's
        return _run_diagnosis(train, holdout, model, seed, jobs, progress, effects, backend, options)


WARM_S = 1.0  # seconds of a train record a candidate's kernel is compiled (or loaded) on before its fit


def _warm_problems(base, effects, train, opt) -> list:
    """A short problem per candidate (its first WARM_S seconds after the skip of one train record): the
    kernel is the effect set's whatever the record, so simulating x0 on it compiles what the fit uses."""
    rec = train[0]
    short = rec.segment(rec.time[0], rec.time[0] + opt.skip_s + WARM_S)
    return [EffectProblem(base, effect, (short,), opt.skip_s) for effect in effects]


def _run_diagnosis(train, holdout, model, seed, jobs, progress, effects, backend, options) -> DiagnosisReport:
    t_start = time.perf_counter()
    opt = DEFAULT_OPTIONS if options is None else options
    if not isinstance(opt, DiagnosisOptions):
        raise TypeError(f"options must be a DiagnosisOptions, got {type(opt).__name__}")
    say = progress or (lambda msg: None)
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool):
        raise TunerInputError(f"seed must be an integer, got {seed!r}", fix="pass seed=2026 (or any integer)")
    seed = int(seed)
    try:
        base = model if isinstance(model, Baseline) else get_baseline(model)
        model = base.name
    except ValueError as exc:
        raise TunerInputError(str(exc), where="--model", fix=f"use --model {' or '.join(BASELINE_NAMES)}") from None
    cands, skipped = _candidates(base, effects, opt.candidates)
    train, holdout, fs = check_records(train, holdout, opt)
    k = int(round(opt.skip_s * fs))
    # ``backend`` (e.g. parallel.DaskBackend): the candidate fits are its units of work.
    backend = backend or (make_backend(jobs) if jobs and jobs > 1 else SerialBackend())

    # 1. the baseline, identified on train
    say(f"identifying the {model} baseline on {len(train)} train record(s)")
    t0 = time.perf_counter()
    problem = EffectProblem(base, NONE, tuple(train), opt.skip_s)
    ga_seed = int(np.random.SeedSequence(seed, spawn_key=(1,)).generate_state(1)[0])
    baseline_fit = fit(problem, seed=ga_seed, ga=opt.ga, starts=[problem.x0], backend=backend)
    t_base = time.perf_counter() - t0
    sims = problem.with_records(tuple(holdout)).simulate(baseline_fit.x[None, :], outputs=("seat_acc", "travel"))
    base_sim = [s["seat_acc"][0] for s in sims]
    base_travel = [s["travel"][0] for s in sims]
    record_gaps = [float(gap(a, r.seat_acc, k)) for a, r in zip(base_sim, holdout)]
    base_gap = float(np.mean(record_gaps))
    # what 'none' is judged on: the same parameters with the friction's smoothing sharper (smoothing.py)
    sharper_gaps = sharper_friction_gaps(
        base, problem.to_si(baseline_fit.x[None, :])[0], holdout, k, opt.none_friction_widths_m_s
    )
    none_gap = min([base_gap, *sharper_gaps.values()])
    # each holdout record's measured features once (features.py); each model's spectra once (by name)
    bands = band_table(fs, opt)
    feats = [record_features(r, fs, k, opt, bands) for r in holdout]
    spectra = SpectraCache()

    # 3. which: each candidate re-identified on train; each one's kernel compiled (or loaded) first, so
    # the count's ETA is of the fits alone
    from ...progress import Countdown, warm_kernels

    warm_kernels(_warm_problems(base, cands, train, opt), "candidates", say, backend)
    count = Countdown(len(cands), report=getattr(progress, "count", None))
    # the one-candidate fits run without the polishes' stall rule (``stall_rule``): it is stated in the
    # noise floor, and before any candidate is fitted the only estimate is the baseline's own, up to
    # 100x the final one (noise.py); with it, the end stop + stiction test case's rung-1 fit stopped
    # early and its set was left at 2.4x the floor (under 2x without the rule)

    def run_one(effect):
        say(f"fitting candidate {effect.name} on train")
        raw = fit_candidate(base, effect, train, holdout, baseline_fit, _seed_key(effect), seed, opt)
        say(f"candidate {effect.name} fitted: {count.tick()}")
        return raw

    raws = backend.map(run_one, cands)
    # a form-free shape that ended above a library effect it holds starts again from that effect's fit
    restarts = restarts_from_library(raws)
    for i, held in restarts:
        say(f"candidate {raws[i]['effect'].name} starts again from {held['effect'].name}'s fit, a form it holds")
    refits = backend.map(
        lambda task: restart_from_library(base, raws[task[0]], task[1], train, holdout, seed, opt), restarts
    )
    for (i, _), refit in zip(restarts, refits):
        raws[i] = refit

    def floors_with(fits):
        """Noise floors from the baseline's and ``fits``' holdout sims (noise.py), never from every
        candidate tried: before the ladder with the best single candidate (the one rung 1 has to beat),
        while climbing the lower of that and the floor with the rungs' sets up to there (``ladder.climb``
        keeps the lowest), after it with the verdict's own set (the ladder's last) alone, so the floor
        does not move with how many candidates the search tried. Why not
        the baseline alone before the ladder: a missing effect that acts at every cycle (free play at
        each zero crossing, stiction at each reversal) passes noise.py's bounds, and the baseline's
        estimate alone put the blind benchmark's free play (seed 9002) and stiction (9005) cases
        within 2x of it (verdict none; 150x the floor with the best candidate's)."""
        return noise_floors(feats, {"baseline": base_sim} | {f["effect"].name: f["sims"] for f in fits}, opt, spectra)

    def holdout_gap(raw):
        sims = raw["sims"]
        if not all(np.all(np.isfinite(a)) for a in sims):
            return math.inf
        return float(np.mean([gap(a, r.seat_acc, k) for a, r in zip(sims, holdout)]))

    best_single = min(raws, key=holdout_gap, default=None)
    floors, noise_psd, seat_noise = floors_with(
        [best_single] if best_single is not None and math.isfinite(holdout_gap(best_single)) else []
    )
    floor_gap = float(np.mean(floors))
    meas_wrms = {f.name: f.wrms_m_s2 for f in feats}
    base_wrms = {r.name: wrms(a, fs) for r, a in zip(holdout, base_sim)}

    def score(raw):  # against the noise floor of the moment (it is re-estimated after the ladder)
        return score_candidate(
            raw, base, holdout, fs, k, record_gaps, base_gap, floor_gap, meas_wrms, opt, features=feats
        )

    # 4. the ladder: forward selection of effects and faults on the holdout bootstrap
    resampler = BlockResampler(holdout, fs, k, opt, np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(4,))))

    def fit_next(rung, members, start, nxt):
        say(f"rung {rung + 1}: fitting {len(nxt)} candidate(s) on top of {' + '.join(m.name for m in members)}")
        warm_kernels(
            _warm_problems(base, [EffectSet(tuple(members) + (c,)) for c in nxt], train, opt),
            f"rung {rung + 1} sets",
            say,
            backend,
        )
        rung_count = Countdown(len(nxt), report=getattr(progress, "count", None))

        def one(c):
            raw = fit_candidate(
                base,
                EffectSet(tuple(members) + (c,)),
                train,
                holdout,
                start["fit"],
                _seed_key(c),
                seed,
                opt,
                added=c,
                spawn_key=(8, rung, _seed_key(c)),
                floor_gap=ladder_floor[0],
            )
            say(f"rung {rung + 1}: {c.name} fitted: {rung_count.tick()}")
            return raw

        return backend.map(one, nxt)

    def without(raw, name):
        return gap_without(raw, name, holdout, k)

    def refit(raw, name):
        """``raw``'s set without ``name``, every parameter refitted on train from its values in ``raw``."""
        say(f"backward pass: refitting {raw['effect'].name} without {name}")
        effect, x = point_without(raw, name)
        return refit_candidate(base, effect, train, holdout, x, seed, opt, floor_gap=ladder_floor[0])

    swapped = (
        SwappedSplit(
            base,
            train,
            holdout,
            baseline_fit.x,
            fs,
            k,
            opt,
            np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(9,))),
            backend=backend,
        )
        if opt.swapped_split
        else None
    )
    # a member that reads linear over the range the verdict's readings span names no shape (ladder.py)
    reach = reading_context(train, holdout, k, base_travel)

    def names_nothing(raw, result, name):
        return reads_linear(raw["effect"], result, name, base, reach)

    ladder_floor = [floor_gap]  # the ladder's floor of the moment: the rung fits' stall rule is stated in it

    def refloor(fits):
        ladder_floor[0] = min(ladder_floor[0], float(np.mean(floors_with(fits)[0])))
        return ladder_floor[0]

    ladder = climb(
        [(r, score(r)) for r in raws],
        fit_next,
        score,
        resampler,
        base_sim,
        base_gap,
        floor_gap,
        opt,
        refloor=refloor,
        swapped=swapped,
        without=without,
        refit=refit,
        names_nothing=names_nothing,
    )
    # every number against the final noise floor: the baseline's and the verdict's own set's
    if ladder.rungs:
        floors, noise_psd, seat_noise = floors_with([ladder.rungs[-1].raw])
        floor_gap = float(np.mean(floors))
    results = [score(r) for r in raws]
    ladder.rungs = [replace(r, result=score(r.raw)) for r in ladder.rungs]

    # 2. where, on the baseline's holdout residual
    say("locating the gap on the holdout records")
    # the force residual is 001's equation error: only for baselines in its parameters
    force_params = baseline_fit.baseline if base.names == SEAT_KERNEL_NAMES else None
    where = locate(
        holdout,
        base_sim,
        floors,
        noise_psd,
        fs,
        k,
        base_travel,
        opt,
        params=force_params,
        seat_noise=seat_noise,
        rng=np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(3,))),
        features=feats,
        spectra=[spectra.get("baseline", i, f, a) for i, (f, a) in enumerate(zip(feats, base_sim))],
    )
    force_signals = where.pop("_force_signals")

    # 5. the verdict, the ladder's numbers per band, the separating test
    swap_floor = swapped.noise_floor(ladder.rungs[-1].result.effect) if ladder.rungs and swapped is not None else None
    verdict = decide(results, ladder, base_gap, floor_gap, opt, swap_floor=swap_floor, none_gap=none_gap)
    add_readings(verdict, ladder, base, reading_context(train, holdout, k, base_travel))
    if verdict.get("place") and shape_sentences(verdict):
        verdict["summary"] += f" Read by shape: {shape_sentences(verdict)}."
    verdict["travel_coverage"] = travel_coverage(train, holdout, fs, k, opt)
    if verdict["effect"] == "unexplained" and verdict["travel_coverage"]["sentence"]:  # a reason it may be
        verdict["summary"] += " " + verdict["travel_coverage"]["sentence"]

    def residual_psds(name, sims):
        return [(f.f_hz, spectra.get(name, i, f, a).residual_psd) for i, (f, a) in enumerate(zip(feats, sims))]

    for entry, rung in zip(verdict["effects"], ladder.rungs):
        entry["per_band_gap"] = dict(
            zip(
                map(float, bands.centre_hz),
                band_gaps(
                    rung.raw["sims"],
                    holdout,
                    fs,
                    k,
                    bands,
                    opt,
                    residual_psds=residual_psds(rung.result.effect, rung.raw["sims"]),
                ),
            )
        )
    verdict["baseline_per_band_gap"] = dict(
        zip(
            map(float, bands.centre_hz),
            band_gaps(base_sim, holdout, fs, k, bands, opt, residual_psds=residual_psds("baseline", base_sim)),
        )
    )
    proposal = None
    if verdict["effect"] != "none":
        pair = pair_to_separate(ladder)
        if pair is not None:
            say(f"searching the rig input that separates {pair[0][0]} from {pair[1][0]}")
            travels = [float(np.max(np.abs(r.travel))) for r in train + holdout if r.travel is not None]
            proposal = propose_test(
                *pair,
                fs,
                float(np.mean(seat_noise)),
                opt,
                np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(5,))),
                max_travel_m=max(travels) if travels else math.inf,
                baseline=base,
            )
            if proposal is not None:
                verdict["proposed_test"] = {kk: v for kk, v in proposal.to_dict().items() if kk != "grid"}
    best_name = (
        ladder.rungs[-1].result.effect if ladder.rungs and verdict["effect"] != "unexplained" else verdict["effect"]
    )
    order = sorted(results, key=lambda c: (c.effect != verdict["effect"], c.holdout_gap))
    best = next((r.result for r in ladder.rungs if r.result.effect == best_name), None) or (order[0] if order else None)
    raw_of = {r["effect"].name: r for r in raws} | {r.result.effect: r.raw for r in ladder.rungs}
    per_record = _per_record(holdout, record_gaps, floors, meas_wrms, base_wrms, best)
    name_shapes_by_library(verdict, model)

    b_dict = baseline_fit.baseline
    baseline = {
        "params": {n: {"value": b_dict[n], "unit": base.units[n]} for n in base.names},
        "free": list(base.free_names),
        "train_gap": float(baseline_fit.f),
        "holdout_gap": base_gap,
        "gap_metric": GAP_METRIC,
        "noise_floor": floor_gap,
        "gap_over_noise": base_gap / floor_gap,
        # the friction smoothed sharper (smoothing.py): width [m/s] -> holdout gap, and what 'none' read
        "holdout_gap_sharper_friction": {f"{w:g}": g for w, g in sharper_gaps.items()},
        "none_gap": none_gap,
        "none_gap_over_noise": none_gap / floor_gap,
        "per_record_gap": dict(zip([r.name for r in holdout], record_gaps)),
        "n_evaluations": baseline_fit.n_evaluations,
        "time_s": t_base,
        "fit_history": list(baseline_fit.history),
    }
    settings = {
        "seed": seed,
        "jobs": jobs,
        "skip_s": opt.skip_s,
        "ga": opt.ga,
        "n_scan": opt.n_scan,
        "n_starts": opt.n_starts,
        "none_ratio": opt.none_ratio,
        "min_excess_shrink": opt.min_excess_shrink,
        "max_effects": opt.max_effects,
        "train": [r.name for r in train],
        "holdout": [r.name for r in holdout],
        "wrms_weighting": "ISO 2631-1 Wk",
    }
    plot_data = {
        "fs": fs,
        "k": k,
        "holdout": holdout,
        "features": feats,
        "spectra": spectra,
        "baseline_sim": base_sim,
        "noise_psd": noise_psd,
        "best": best,
        "base": base,
        "force": force_signals,
        "best_sims": raw_of[best.effect]["sims"] if best is not None else None,
        "proposal": proposal,
        "ladder": ladder,
    }
    report = DiagnosisReport(
        model=model,
        gap_metric=GAP_METRIC,
        baseline=baseline,
        where=where,
        candidates=tuple(order),
        skipped=skipped,
        verdict=verdict,
        per_record=per_record,
        settings=settings,
        time_s=time.perf_counter() - t_start,
        options=opt,
        _plot_data=plot_data,
    )
    say(f"verdict: {verdict['effect']}")
    return report


def point_without(raw, name):
    """(``raw``'s set without its member ``name``, its fit's point (search coordinates) without that
    member's parameters): the set below it, or any member taken out, at the fit's other values."""
    effect, keep = set_without(raw["effect"], name)
    x = raw["fit"].x
    fixed = raw["problem"].fixed_effect  # a shape's data reach: a parameter, not a coordinate
    free = np.array([p.name not in fixed for p in raw["effect"].parameters], dtype=bool)
    nb = len(x) - int(free.sum())
    return effect, np.concatenate([x[:nb], x[nb:][keep[free]]])


def gap_without(raw, name, holdout, k) -> float:
    """Holdout gap [-] of ``raw``'s fit with its member ``name`` taken out, the others at ``raw``'s
    values (``k``: the start-up samples the gap skips): what the fit keeps without that member (the
    ladder's own-gain check and backward pass)."""
    effect, x = point_without(raw, name)
    p = raw["problem"]
    problem = EffectProblem(
        p.baseline,
        effect,
        tuple(holdout),
        p.skip_s,
        dict(p.fixed_baseline),
        fixed_effect={n: v for n, v in p.fixed_effect.items() if n in effect.names},
    )
    sims = [s["seat_acc"][0] for s in problem.simulate(x[None, :])]
    if not all(np.all(np.isfinite(a)) for a in sims):
        return math.inf  # the rest cannot even be simulated there: the member is needed (as score_candidate)
    return float(np.mean([gap(a, rec.seat_acc, k) for a, rec in zip(sims, holdout)]))


def pair_to_separate(ladder):
    """The two fitted candidates a test should tell apart: the first rung with an ambiguity (its pick
    and its nearest tie, at its own place first), else rung 1's pick and its best rival. Each as (name,
    candidate, baseline (1, 8) SI, effect (1, n) SI)."""
    rungs = ladder.rungs
    if not rungs:
        return None
    rung = next((r for r in rungs if r.ambiguous_with or r.ambiguous_places), rungs[0])
    rivals = [p for p in rung.pool if p[0] != rung.added]
    if not rivals:
        return None
    # the nearest tie: at the pick's own place first, else the best tied candidate elsewhere
    tie = (
        rung.ambiguous_with[0]
        if rung.ambiguous_with
        else (rung.ambiguous_places[0][1] if rung.ambiguous_places else None)
    )
    rival = next((p for p in rivals if p[0] == tie), None) if tie else None
    rival = rival or min(rivals, key=lambda p: p[2].holdout_gap)

    def model(name, raw):
        full, eff = raw["problem"].to_si(raw["fit"].x[None, :])
        return (raw["effect"].name, raw["effect"], full, eff)

    return model(rung.added, rung.raw), model(rival[0], rival[1])


def _per_record(holdout, record_gaps, floors, meas_wrms, base_wrms, best) -> list:
    """Per holdout record: baseline gap, noise floor, Wk weighted RMS [m/s^2] and its error [%], and
    the same for the best (verdict's) candidate."""
    rows = []
    for rec, g0, fl in zip(holdout, record_gaps, floors):
        row = {
            "record": rec.name,
            "baseline_gap": g0,
            "noise_floor": fl,
            "measured_wrms_m_s2": meas_wrms[rec.name],
            "baseline_wrms_m_s2": base_wrms[rec.name],
            "baseline_wrms_error_pct": 100.0 * (base_wrms[rec.name] / meas_wrms[rec.name] - 1.0),
        }
        if best is not None:
            pr = best.per_record[rec.name]
            row.update(
                {
                    "candidate": best.effect,
                    "candidate_gap": pr["gap"],
                    "gap_shrink_pct": pr["shrink_pct"],
                    "candidate_wrms_m_s2": pr["wrms_m_s2"],
                    "candidate_wrms_error_pct": pr["wrms_error_pct"],
                }
            )
        rows.append(row)
    return rows
