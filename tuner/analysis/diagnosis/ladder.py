"""Several effects at once: forward selection on the holdout, one rung per effect or fault.

Rung 1 is the best single candidate. Each further rung refits every candidate that can join the
set (``tuner.effects.sets.EffectSet``: one composed kernel, faults on its input and output) with
ALL parameters free, starting from the set's fit, and keeps the one that lowers the holdout gap
most. Climbing stops when

- what is left is within the noise: the set's holdout gap is at most ``none_ratio`` x the noise
  floor (the rule that gives ``none`` for the baseline), or
- the best next candidate's improvement is not told apart from zero by the block bootstrap of the
  holdout (``resample.py``: its paired resampled improvement changes sign within the central
  ``resample_level`` share), or (after the first rung) it lowers the gap by less than
  ``min_rung_gain_floors`` noise floors: the rule is stated in the noise floor and the resampling
  spread, not as a share of what is left (in the benchmark, true second effects removed 32-80 % of
  what was left and look-alikes 26-51 %: no share separates them), or
- (after the first rung) the best next candidate's own part of that gain is less than
  ``min_rung_gain_floors`` noise floors: at its fit, the set without it (the others at their values
  there) is simulated again. The rung's fit refits every parameter from a scan of the new member's,
  so it can land in a better minimum of the set below; that gain is the set's, not the member's (in
  the benchmark a seat gain error of 8e-5, 0.008 %, was named for 3.9 noise floors after an end stop), or
- on the swapped split (``split.py``, on by default), the best next candidate makes it worse beyond its
  spread, or
- ``max_effects`` rungs are reached.

Ambiguity: at each rung, the candidates whose gap the bootstrap cannot tell apart from the best
one are tied; the tied candidate with the fewest added parameters is taken (then the lowest gap),
and the others are reported as ``ambiguous_with`` -- not a silent parsimony pick. With the swapped
split (``split.py``: train and holdout in each other's roles), so are those of the best
one's nearest rivals that it ranks above it beyond its spread (the order flips with the records fitted); they are
flagged, not picked: when the first version let them into the parsimony pick, a development case
took time skew (1 parameter, the swapped split's favourite) over an end stop that the holdout ranked
clearly first, and the ladder stopped one rung short. A rung's ``confidence``
is the share of holdout resamples in which its candidate has the lowest gap of its rung; its
``swapped["confidence"]`` the same on the swapped split, among the candidates checked there. A rung
that makes the swapped split worse beyond its spread stops the ladder.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ...effects.sets import added_member, compatible, members
from .options import DiagnosisOptions


@dataclass(frozen=True)
class Rung:
    added: str                    # the effect or fault this rung adds
    raw: dict                     # fit_candidate's answer for the set up to this rung
    result: object                # its CandidateResult (effect = the set's name)
    gap_before: float             # holdout gap [-] of the set without it (the baseline for rung 1)
    share_of_left_pct: float      # 100 (gap_before - gap_after) / (gap_before - noise floor)
    ambiguous_with: tuple         # candidates (added names) the bootstrap cannot tell apart from it
    confidence: float             # share of resamples in which it is the best of its rung [-]
    tried: dict                   # added name -> holdout gap [-] of every candidate of the rung
    improvement_interval: tuple   # central resample_level interval of gap_before - gap_after [-]
    pool: tuple = ()              # (added name, raw, result) of every candidate of the rung
    swapped: dict | None = None   # the swapped split: gain [-], interval [-], confidence, gaps of the checked

    @property
    def gap_after(self) -> float:
        return self.result.holdout_gap


@dataclass
class Climb:
    """The ladder and what stopped it."""
    rungs: list = field(default_factory=list)
    stop: str = ""                # why climbing stopped, one sentence


def climb(singles, fit_next, score, resampler, base_sims, base_gap, floor_gap, opt: DiagnosisOptions,
          refloor=None, swapped=None, without_added=None) -> Climb:
    """Forward selection. ``singles``: [(raw, result)] of the one-candidate fits; ``fit_next(rung_index,
    members, start_raw, candidates)`` -> raws of members + each candidate fitted from ``start_raw``;
    ``score(raw)`` -> CandidateResult; ``base_sims``: the baseline's holdout seat acceleration;
    ``refloor(raws)`` -> the noise floor [-] re-estimated with the rungs' fits (a set that fits
    better shows more of the sensor noise; see ``noise.py``); ``swapped``: a ``split.SwappedSplit``
    (None: the holdout bootstrap alone); ``without_added(raw, level_raw)`` -> the holdout gap [-] of
    ``raw``'s fit with its added member taken out (None: not checked).

    Every candidate is tried on every rung: an effect of the truth may not help at all alone while
    another is missing (a Hunt-Crossley stop under an unmodelled foam cushion made the holdout gap
    worse alone and was the best second rung), so no candidate is dropped after rung 1."""
    out = Climb()
    level_name, level_sims, level_gap, level_raw = "baseline", base_sims, base_gap, None
    pool = [(added_member(raw["effect"]).name, raw, res) for raw, res in singles]
    library = [added_member(raw["effect"]) for raw, _ in singles]
    for r in range(opt.max_effects):
        if level_gap <= opt.none_ratio * floor_gap:
            out.stop = (f"what is left ({level_gap:.3g}) is within {opt.none_ratio:g}x the noise floor "
                        f"({floor_gap:.3g})")
            break
        if r > 0:
            present = members(level_raw["effect"])
            nxt = [c for c in library if compatible(present, c)]
            if not nxt:
                out.stop = "no further candidate can join the set"
                break
            raws = fit_next(r, present, level_raw, nxt)
            pool = [(c.name, raw, score(raw)) for c, raw in zip(nxt, raws)]
        finite = [p for p in pool if math.isfinite(p[2].holdout_gap)]
        if not finite:
            out.stop = "no candidate of this rung could be simulated"
            break
        named = {level_name: level_sims} | {res.effect: raw["sims"] for _, raw, res in finite}
        boot = resampler.table(named)
        best = min(finite, key=lambda p: p[2].holdout_gap)
        tied = [p for p in finite if p is best or not boot.separated(p[2].effect, best[2].effect)]
        rivals = sorted((p for p in finite if all(p is not t for t in tied)),
                        key=lambda p: p[2].holdout_gap)[:opt.split_rivals] if swapped is not None else []
        reversed_ = []
        if rivals:
            swap = swapped.table({p[2].effect: p[1] for p in [best] + rivals})
            # only a reversed order counts: the train records may not reach where an effect acts (a
            # stop beyond their travel), so a swapped split that cannot order two candidates says nothing
            reversed_ = [p for p in rivals if swap.interval(p[2].effect, best[2].effect)[1] < 0.0]
        pick = min(tied, key=lambda p: (added_member(p[1]["effect"]).n_params, p[2].holdout_gap))
        name, raw, res = pick
        left = level_gap - floor_gap
        removed = level_gap - res.holdout_gap
        lo, hi = boot.interval(level_name, res.effect)
        if not (removed > 0 and lo > 0):
            out.stop = (f"the best next candidate, {name}, does not lower the holdout gap beyond its resampling "
                        f"spread (improvement {removed:.3g}, {100 * opt.resample_level:g} % interval {lo:.3g} to "
                        f"{hi:.3g})")
            break
        if r > 0 and removed < opt.min_rung_gain_floors * floor_gap:
            out.stop = (f"the best next candidate, {name}, lowers the holdout gap by {removed / floor_gap:.2g} noise "
                        f"floor(s) (a rung must gain {opt.min_rung_gain_floors:g})")
            break
        if r > 0 and without_added is not None:
            own = without_added(raw, level_raw) - res.holdout_gap
            if own < opt.min_rung_gain_floors * floor_gap:
                out.stop = (f"the best next candidate, {name}, lowers the holdout gap by {removed / floor_gap:.2g} noise "
                            f"floor(s), but {own / floor_gap:.2g} of them are its own (taken out again at its fit, the "
                            f"gap rises by less than the {opt.min_rung_gain_floors:g} a rung must gain): the rest is a "
                            f"better fit of the set below it")
                break
        confidence = boot.share_best(res.effect, [p[2].effect for p in finite])
        checked = None
        if swapped is not None:
            checked = _swapped_rung(swapped, level_name, level_raw, pick, [best] + rivals)
            lo_s, hi_s = checked["interval"]
            if hi_s < 0.0:
                out.stop = (f"the best next candidate, {name}, makes the model worse when train and holdout swap "
                            f"roles (improvement {checked['gain']:.3g}, {100 * opt.resample_level:g} % interval "
                            f"{lo_s:.3g} to {hi_s:.3g})")
                break
        out.rungs.append(Rung(
            added=name, raw=raw, result=res, gap_before=level_gap, share_of_left_pct=100.0 * removed / left,
            ambiguous_with=tuple(p[0] for p in tied + reversed_ if p is not pick),
            confidence=confidence, tried={p[0]: p[2].holdout_gap for p in finite}, improvement_interval=(lo, hi),
            pool=tuple(finite), swapped=checked))
        level_name, level_sims, level_gap, level_raw = res.effect, raw["sims"], res.holdout_gap, raw
        if refloor is not None:
            floor_gap = min(floor_gap, refloor([rg.raw for rg in out.rungs]))
    else:
        out.stop = f"the most effects a verdict may name ({opt.max_effects}) are in the set"
    return out


def _swapped_rung(swapped, level_name, level_raw, pick, checked) -> dict:
    """The rung on the swapped split: its gain over the level below [-] and the interval of that
    gain, the added effect's parameters fitted there (SI), the share of resamples in which the pick
    is the best of the checked models, and their gaps."""
    models = {("baseline" if level_raw is None else level_name): level_raw or {}}
    models |= {p[2].effect: p[1] for p in [pick] + [p for p in checked if p is not pick]}
    table = swapped.table(models)
    below, mine = next(iter(models)), pick[2].effect
    lo, hi = table.interval(below, mine)
    rows = list(models)[1:]
    added = added_member(pick[1]["effect"])
    values = swapped.effect_values(mine)
    return {"gain": swapped.gap(below) - swapped.gap(mine), "interval": (lo, hi),
            "parameters": {p.name: values[p.name] for p in added.parameters},
            "confidence": table.share_best(mine, rows),
            "gaps": {added_member(models[n]["effect"]).name: swapped.gap(n) for n in rows}}


def band_gaps(sims, holdout, fs, k, bands, opt: DiagnosisOptions, residual_psds=None) -> np.ndarray:
    """Per one-third-octave band: the residual power of ``sims`` over the measured variance [-],
    averaged over the holdout records (the bands of the gap metric, which they sum to within the
    power outside the bands). ``residual_psds``: per record (f [Hz], residual PSD), when already
    computed (``features.SpectraCache``)."""
    from ...signals.spectra import welch_psd
    from .signals import band_means, segment_s
    out = np.zeros(len(bands.centre_hz))
    for i, (rec, a) in enumerate(zip(holdout, sims)):
        meas = rec.seat_acc[k:]
        seg = segment_s(meas.size, fs, opt)
        f, p = residual_psds[i] if residual_psds is not None else welch_psd(a[k:] - meas, fs, segment_s=seg)
        _, powers = band_means(f, p, bands)
        out += np.nan_to_num(powers) / float(np.mean((meas - meas.mean()) ** 2))
    return out / len(holdout)
