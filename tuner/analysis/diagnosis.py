"""Diagnosis of the sim-to-real gap: where it lies, which unmodelled effect causes it, how far it shrinks.

``run_diagnosis(train, holdout, model="seat")``:

1. **Baseline.** Identify the baseline model's free parameters (``tuner.effects.baselines``; for
   001's seat K_s1, K_s3, K_b, C_s, C_1, C_2, F_0 with m = 65 kg known) on the train records with the
   normalised time-domain residual of the seat acceleration (which pins them, unlike one RMS per
   record), by the Table 2 island GA and a batched Levenberg-Marquardt polish
   (``tuner.effects.problem.fit``).
2. **Where.** On the holdout records: one-third-octave bands (residual-to-measured power ``gap_db``,
   the noise floor in the band, the level error and the sim/measured coherence), operating regimes
   (travel amplitude, signed relative velocity, near-zero velocity, damper direction; from the
   measured travel, low-passed at 20 Hz, else the simulated one) and events in time (0.5 s windows
   whose residual RMS is far above the record's median), plus a sentence. Two residuals per regime:
   the simulated (closed-loop) one, the gap itself, which a force error spreads over the motion that
   follows; and, when travel is measured, the force residual (equation error) F_true - F_model [N]:
   the baseline's suspension force computed from the measured travel, its rate and the damper chain
   driven by it, against m a of the pan. It stays where the error happens (an end stop shows only
   beyond its clearance), and each regime bin is compared with what a correct model leaves there
   (the same computation on the fitted baseline's own simulation plus the estimated sensor noise;
   friction makes that level high near zero velocity). Its sign at speed says whether the model
   under- or over-damps rebound and compression.
3. **Which.** Each applicable effect of the library is added to the baseline and the whole model is
   re-identified on train (baseline parameters free again, plus the effect's): a scan of the
   effect's parameters with the baseline at its fit, then the polish from the best scan points and
   from the baseline fit. Candidates are scored on holdout.
4. **How far.** Holdout gap before and after, in percent, per record and overall; and the error of
   the ISO 2631-1 Wk weighted RMS of the seat acceleration, per record.
5. **Verdict** (thresholds below).

Gap metric ``time_residual`` [-]: mean over holdout records of sum (a_sim - a_meas)^2 / sum
(a_meas - mean)^2 after the first ``SKIP_S`` s (start-up from rest). 0 is a perfect prediction; 1
is no better than the mean.

Noise floor [-]: the gap a perfect model would leave, estimated from the data alone:
(seat accelerometer noise power + base-accelerometer noise propagated through the fitted baseline)
/ measured power, per record. The seat noise density is the lowest Welch PSD of the baseline's
holdout residual over the one-third-octave bands from 10 Hz to fs/2.5 (a fitted model leaves white
sensor noise there; any model error only raises the estimate, which makes ``none`` more, not less,
likely); the base noise density is the lowest band PSD of the measured base acceleration over the
same bands, and its effect is simulated: the fitted baseline driven by base + white noise of that
density minus the baseline driven by base (one seeded realisation).

Verdict:
- ``none`` when the baseline's holdout gap is at most ``NONE_RATIO`` (2) times the noise floor;
- otherwise a candidate qualifies when it removes at least ``MIN_EXCESS_SHRINK`` (80 %) of the
  excess gap (baseline gap minus noise floor) on holdout; ``unexplained`` when none qualifies.
  Why 80 %: in development cases the true effect removed 98-100 % of the excess, while the best
  wrong candidate removed up to 71 % (hysteresis mimicking digressive damping) -- wrong effects
  partly mimic the right one, so a lower bar would name a look-alike when the true effect is
  missing from the library;
- parsimony guard: among qualifying candidates, those within ``TIE_FRACTION`` (10 %) of the excess
  gap of the best one are tied, and the tied candidate with the fewest parameters wins (then the
  lowest gap). Scoring on holdout records of other driving conditions (and independent noise)
  already stops a parameter that only fits train noise from gaining; the tie rule stops an extra
  parameter from winning on a difference the holdout cannot resolve.
"""
from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field

import numba as nb
import numpy as np

from ..effects import EFFECT_NAMES, NONE, candidates_for, get_baseline
from ..effects.baselines import NAMES as BASELINE_NAMES
from ..effects.baselines import UNITS as BASELINE_UNITS
from ..effects.kernel import simulate_effect
from ..effects.problem import EffectProblem, fit
from ..errors import TunerInputError
from ..io.jsonable import to_jsonable as _plain
from ..parallel import SerialBackend, make_backend
from ..signals.spectra import third_octave_bands, welch_psd
from ..signals.weighting import weighted_rms

GAP_METRIC = "time_residual"
GAP_METRIC_DESCRIPTION = ("normalised time-domain residual of the seat acceleration, sum (a_sim - a_meas)^2 / "
                          "sum (a_meas - mean)^2 after the first 1 s, averaged over the holdout records [-]")
SKIP_S = 1.0
NONE_RATIO = 2.0
MIN_EXCESS_SHRINK = 0.8
TIE_FRACTION = 0.10
DEFAULT_SEED = 2026
GA_OPTIONS = dict(islands=10, subpopulation=10, generations=10)   # Table 2 of 001
N_SCAN = 48                    # effect-parameter scan points per candidate (plus the defaults)
N_STARTS = 2                   # polishes per candidate from the best scan points (plus the baseline fit)
WELCH_SEGMENT_S = 10.0
NOISE_BAND_LO_HZ = 10.0
TRAVEL_LOWPASS_HZ = 20.0
NEAR_ZERO_M_S = 0.01
TRAVEL_EDGES_MM = (0.0, 2.0, 5.0, 10.0, 15.0, 20.0, 30.0, math.inf)
VELOCITY_EDGES_M_S = (-math.inf, -0.2, -0.1, -0.05, -NEAR_ZERO_M_S, NEAR_ZERO_M_S, 0.05, 0.1, 0.2, math.inf)
MIN_BIN_FRACTION = 0.01        # regime bins with fewer samples are not reported
EVENT_WINDOW_S = 0.5
EVENT_RATIO = 3.0              # window residual RMS / median window residual RMS
BAND_FLAG_NOISE_RATIO = 4.0    # a band is "in the gap" when its residual power is > 4x its noise power ...
BAND_FLAG_GAP_DB = -20.0       # ... and above 1 % of the measured power
EXCESS_POWER_SHARE = 0.7       # "the gap lies in": the narrowest band range with 70 % of the excess power
MISSED_DB = -6.0               # a band's content is "missed" when the residual is within 6 dB of it
TREND_RATIO = 1.8              # regime phrases: relative residual ratios that count as a trend
NEAR_ZERO_RATIO = 2.5
DIRECTION_RATIO = 1.3
FORCE_WINDOW = 5               # Savitzky-Golay window [samples] for travel, its rate and the pan acceleration
FRICTION_WIDTH_M_S = 1e-3      # the seat model's friction smoothing (tuner.models.seat.FRICTION_WIDTH_M_S)
FORCE_TREND_RATIO = 3.0        # force-residual phrases: growth of (residual / correct-model level) that counts


# ------------------------------------------------------------------------------------ results
@dataclass(frozen=True)
class CandidateResult:
    effect: str
    description: str
    params: dict                   # effect parameter -> {"value", "unit"}
    baseline_params: dict          # baseline parameters re-identified with the effect -> {"value", "unit"}
    n_params: int                  # extra parameters of the effect
    train_gap: float
    holdout_gap: float
    shrink_pct: float              # 100 (G_base - G_cand) / G_base on holdout
    excess_shrink_pct: float       # 100 (G_base - G_cand) / (G_base - noise floor)
    per_record: dict               # record -> {"gap", "shrink_pct", "wrms_error_pct"}
    qualifies: bool
    n_evaluations: int
    time_s: float

    def to_dict(self) -> dict:
        return _plain(self.__dict__)


@dataclass(frozen=True)
class DiagnosisReport:
    model: str
    gap_metric: str
    baseline: dict
    where: dict
    candidates: tuple              # CandidateResult, best first
    skipped: dict                  # effect -> why it is not a candidate
    verdict: dict
    per_record: list
    settings: dict
    time_s: float
    _plot_data: dict = field(default=None, repr=False, compare=False)

    def to_dict(self) -> dict:
        return _plain({"model": self.model, "gap_metric": self.gap_metric,
                       "gap_metric_description": GAP_METRIC_DESCRIPTION,
                       "baseline": self.baseline, "where": self.where,
                       "candidates": [c.to_dict() for c in self.candidates], "skipped": self.skipped,
                       "verdict": self.verdict, "per_record": self.per_record, "settings": self.settings,
                       "time_s": self.time_s})

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2, allow_nan=True)

    @property
    def summary(self) -> str:
        b = self.baseline
        lines = [f"Diagnosis of the {self.model} model: verdict {self.verdict['effect']!r}.",
                 self.verdict["summary"],
                 f"Where: {self.where['summary']}",
                 f"Baseline holdout gap {b['holdout_gap']:.3g} ({self.gap_metric}), noise floor {b['noise_floor']:.3g}.",
                 "Candidates (holdout gap, shrink):"]
        for c in self.candidates:
            lines.append(f"  {c.effect:20s} {c.holdout_gap:10.3g}  {c.shrink_pct:+7.1f} %"
                         f"{'' if c.qualifies else '  (does not qualify)'}")
        for name, why in self.skipped.items():
            lines.append(f"  {name:20s} skipped: {why}")
        return "\n".join(lines)

    def plot(self, out_dir) -> list:
        """PNG figures into ``out_dir``: residual PSDs, residual against travel and velocity, candidate
        shrink. Returns the paths written."""
        return _plot_report(self, out_dir)


# ------------------------------------------------------------------------------------ checks
def _check_records(train, holdout):
    train, holdout = list(train), list(holdout)
    if not train:
        raise TunerInputError("no train records", fix="pass at least one recording after --train")
    if not holdout:
        raise TunerInputError("no holdout records", fix="pass at least one recording after --holdout")
    fs = train[0].fs_hz
    for rec in train + holdout:
        if rec.seat_acc is None:
            raise TunerInputError("has no seat_acc column; the diagnosis compares the model with it",
                                  source=rec.source, fix="use recordings with time, base_acc and seat_acc")
        if abs(rec.fs_hz - fs) > 1e-6 * fs:
            raise TunerInputError(f"is sampled at {rec.fs_hz:g} Hz, the first train record at {fs:g} Hz",
                                  source=rec.source, fix="resample the recordings to one rate")
        if rec.duration_s < SKIP_S + 4.0:
            raise TunerInputError(f"lasts {rec.duration_s:g} s; the diagnosis needs at least {SKIP_S + 4.0:g} s",
                                  source=rec.source, fix="use longer recordings (20 s or more is better)")
    return train, holdout, fs


# ------------------------------------------------------------------------------------ signals
def _gap(sim, meas, k):
    r = sim[..., k:] - meas[k:]
    m = meas[k:]
    return np.sum(r * r, axis=-1) / np.sum((m - m.mean()) ** 2)


def _band_table(fs_hz):
    return third_octave_bands(0.5, min(80.0, fs_hz / 2.5))


def _band_means(f, psd, bands):
    """Mean PSD [(m/s^2)^2/Hz] and power [(m/s^2)^2] in each band; NaN where a band holds no bin."""
    df = f[1] - f[0]
    means, powers = [], []
    for lo, hi in zip(bands.lower_hz, bands.upper_hz):
        sel = (f >= lo) & (f < hi)
        if sel.any():
            means.append(float(np.mean(psd[..., sel])))
            powers.append(float(np.sum(psd[..., sel]) * df))
        else:
            means.append(math.nan)
            powers.append(math.nan)
    return np.array(means), np.array(powers)


def _segment_s(n, fs):
    return min(WELCH_SEGMENT_S, n / fs / 2.0)


def _noise_density(psd_f, psd, bands):
    means, _ = _band_means(psd_f, psd, bands)
    sel = (bands.centre_hz >= NOISE_BAND_LO_HZ) & np.isfinite(means)
    return float(np.min(means[sel])) if sel.any() else float(np.nanmin(means))


def _lowpass(x, fs, f_hz):
    from scipy.signal import butter, sosfiltfilt
    if f_hz >= 0.45 * fs:
        return np.asarray(x, dtype=float)
    sos = butter(4, f_hz, fs=fs, output="sos")
    return sosfiltfilt(sos, x)


def _coherence_bands(a, b, fs, bands, seg_s):
    from scipy.signal import coherence
    nper = int(round(seg_s * fs))
    f, c = coherence(a, b, fs=fs, nperseg=nper, noverlap=nper // 2)
    means, _ = _band_means(f, c, bands)
    return means


# ------------------------------------------------------------------------------------ force residual
@nb.njit(cache=True, nogil=True)
def _chain_deflection(v, dt, g_1, g_2):
    """Bushing deflection y [m] of 001's damper chain driven by a relative velocity v [m/s]:
    dy/dt = v - g y, g = g_1 (y >= 0) or g_2, exact for v linear... held at the step's mean."""
    y = np.zeros(v.size)
    for n in range(v.size - 1):
        g = g_1 if y[n] >= 0.0 else g_2
        vm = 0.5 * (v[n] + v[n + 1])
        if g > 0.0:
            y[n + 1] = vm / g + (y[n] - vm / g) * math.exp(-g * dt)
        else:
            y[n + 1] = y[n] + vm * dt
    return y


def _force_residual(travel, seat_acc, params: dict, fs: float):
    """Equation error of the baseline [N]: the suspension force the model computes from the measured
    travel (its rate, and the damper chain driven by it) against the force m a that moved the pan.
    (x, v, r_F) with r_F = -F_model(x, v, y) - m a_meas. Unlike the simulated (closed-loop) residual,
    which spreads a force error at one instant over the following motion, this one stays where the
    error happens, so it places a local effect (an end stop) in the regime where it acts."""
    from scipy.signal import savgol_filter
    x = savgol_filter(travel, FORCE_WINDOW, 2)
    v = savgol_filter(travel, FORCE_WINDOW, 2, deriv=1) * fs
    a = savgol_filter(seat_acc, FORCE_WINDOW, 2)
    p = params
    k_b = p["K_b"]
    y = _chain_deflection(v, 1.0 / fs, k_b / p["C_1"], k_b / p["C_2"]) if k_b > 0 else np.zeros_like(v)
    friction = p["F_0"] * np.clip(v / FRICTION_WIDTH_M_S, -1.0, 1.0)
    force = p["K_s1"] * x + p["K_s3"] * x ** 3 + p["C_s"] * v + k_b * y + friction
    return x, v, -force - p["m"] * a


def _force_bins(kind, values, edges, r_f, ref_values, ref_r, scale, unit):
    """RMS force residual per bin [N], and what a correct model leaves there (the same pipeline on the
    fitted baseline's own simulation with the estimated sensor noise added)."""
    out = {}
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = (values >= lo) & (values < hi)
        ref = (ref_values >= lo) & (ref_values < hi)
        if sel.sum() < max(20, MIN_BIN_FRACTION * values.size) or ref.sum() < 20:
            continue
        r = float(np.sqrt(np.mean(r_f[sel] ** 2)))
        r0 = float(np.sqrt(np.mean(ref_r[ref] ** 2)))
        out[(kind, lo * scale)] = {"force_residual_rms_N": r, "force_residual_mean_N": float(np.mean(r_f[sel])),
                                   "force_reference_rms_N": r0, "force_ratio": r / r0 if r0 > 0 else math.nan}
    return out


# ------------------------------------------------------------------------------------ where
def _where(holdout, sims, floors, noise_psd, fs, k, sim_travel, params=None, seat_noise=None, rng=None):
    """Bands, regimes and events of the baseline's holdout residual (see module docstring). With
    ``params`` (the fitted baseline, SI) and measured travel, the regimes also carry the force
    residual (equation error) against the level a correct model leaves."""
    bands = _band_table(fs)
    seg = _segment_s(holdout[0].seat_acc.size - k, fs)
    P_res = np.zeros(len(bands))
    P_meas = np.zeros(len(bands))
    P_sim = np.zeros(len(bands))
    P_noise = np.zeros(len(bands))
    coh = np.zeros(len(bands))
    res_all, meas_all, travel_all, vel_all = [], [], [], []
    events = []
    travel_source = "measured"
    force = {"x": [], "v": [], "r": [], "x0": [], "v0": [], "r0": []}
    use_force = params is not None and all(r.travel is not None for r in holdout)
    for i, (rec, sim, nd, st) in enumerate(zip(holdout, sims, noise_psd, sim_travel)):
        a_sim = sim[k:]
        a_meas = rec.seat_acc[k:]
        res = a_sim - a_meas
        f, p_res = welch_psd(res, fs, segment_s=seg)
        _, p_meas = welch_psd(a_meas, fs, segment_s=seg)
        _, p_sim = welch_psd(a_sim, fs, segment_s=seg)
        P_res += _band_means(f, p_res, bands)[1]
        P_meas += _band_means(f, p_meas, bands)[1]
        P_sim += _band_means(f, p_sim, bands)[1]
        P_noise += _band_means(f, nd(f), bands)[1]
        coh += _coherence_bands(a_sim, a_meas, fs, bands, seg) / len(holdout)
        if rec.travel is not None:
            trav = _lowpass(rec.travel, fs, TRAVEL_LOWPASS_HZ)
        else:
            trav = st
            travel_source = "simulated by the fitted baseline (the records have no travel)"
        vel = np.gradient(trav) * fs
        res_all.append(res)
        meas_all.append(a_meas - a_meas.mean())
        travel_all.append(trav[k:])
        vel_all.append(vel[k:])
        events += _events(rec, res, trav[k:], k, fs)
        if use_force:
            x, v, r_f = _force_residual(rec.travel, rec.seat_acc, params, fs)
            f_t, p_t = welch_psd(rec.travel[k:], fs, segment_s=seg)
            sigma_t = math.sqrt(_noise_density(f_t, p_t, bands) * fs / 2.0)
            sigma_a = math.sqrt(seat_noise[i] * fs / 2.0)
            noisy_t = st + sigma_t * rng.standard_normal(st.size)
            noisy_a = sim + sigma_a * rng.standard_normal(sim.size)
            x0, v0, r0 = _force_residual(noisy_t, noisy_a, params, fs)
            for key, val in (("x", x), ("v", v), ("r", r_f), ("x0", x0), ("v0", v0), ("r0", r0)):
                force[key].append(val[k:])
    with np.errstate(divide="ignore", invalid="ignore"):
        gap_db = 10 * np.log10(P_res / P_meas)
        noise_db = 10 * np.log10(P_noise / P_meas)
        level_db = 10 * np.log10(P_sim / P_meas)
    excess = np.maximum(P_res - P_noise, 0.0)
    share = excess / np.nansum(excess) if np.nansum(excess) > 0 else np.zeros_like(excess)
    flagged = (P_res > BAND_FLAG_NOISE_RATIO * P_noise) & (gap_db > BAND_FLAG_GAP_DB)
    band_rows = []
    for i in range(len(bands)):
        if not np.isfinite(P_meas[i]):
            continue
        band_rows.append({"f_centre_hz": float(bands.nominal_hz[i]), "f_lo_hz": float(bands.lower_hz[i]),
                          "f_hi_hz": float(bands.upper_hz[i]), "gap_db": float(gap_db[i]),
                          "noise_db": float(noise_db[i]), "level_error_db": float(level_db[i]),
                          "coherence": float(coh[i]), "excess_share": float(share[i]), "in_gap": bool(flagged[i])})
    res = np.concatenate(res_all)
    meas = np.concatenate(meas_all)
    trav = np.concatenate(travel_all)
    vel = np.concatenate(vel_all)
    noise_rms = math.sqrt(float(np.mean([fl for fl in floors])) * float(np.mean(meas ** 2)))
    regimes = _regimes(res, meas, trav, vel, noise_rms)
    if use_force:
        fx = {key: np.concatenate(val) for key, val in force.items()}
        fb = _force_bins("travel_amplitude", np.abs(fx["x"]), np.array(TRAVEL_EDGES_MM) / 1e3, fx["r"],
                         np.abs(fx["x0"]), fx["r0"], 1e3, "mm")
        fb |= _force_bins("relative_velocity", fx["v"], np.array(VELOCITY_EDGES_M_S), fx["r"], fx["v0"], fx["r0"],
                          1.0, "m/s")
        for row in regimes:
            row.update(fb.get((row["kind"], row["lo"]), {}))
    else:
        fx = None
    events.sort(key=lambda e: -e["ratio"])
    summary = _where_summary(band_rows, regimes, events, res, noise_rms, sum(r.size for r in res_all) / fs)
    return {"bands": band_rows, "regimes": regimes, "events": events[:20], "n_events": len(events),
            "summary": summary, "travel_source": travel_source, "residual_rms_m_s2": float(np.sqrt(np.mean(res ** 2))),
            "noise_rms_m_s2": noise_rms, "_force_signals": fx}


def _bin_rows(kind, values, edges, res, meas, noise_rms, unit, scale, label_fmt):
    rows = []
    n_all = values.size
    total_rms = float(np.sqrt(np.mean(res ** 2)))
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = (values >= lo) & (values < hi)
        n = int(sel.sum())
        if n < MIN_BIN_FRACTION * n_all or n < 20:
            continue
        r = float(np.sqrt(np.mean(res[sel] ** 2)))
        m = float(np.sqrt(np.mean(meas[sel] ** 2)))
        rows.append({"kind": kind, "label": label_fmt(lo * scale, hi * scale), "lo": lo * scale, "hi": hi * scale,
                     "unit": unit, "n_samples": n, "fraction": n / n_all, "residual_rms_m_s2": r,
                     "measured_rms_m_s2": m, "relative_residual": r / m if m > 0 else math.nan,
                     "ratio_to_overall": r / total_rms if total_rms > 0 else math.nan,
                     "ratio_to_noise": r / noise_rms if noise_rms > 0 else math.nan})
    return rows


def _fmt_range(unit):
    def f(lo, hi):
        if not np.isfinite(hi):
            return f">= {lo:g} {unit}"
        if not np.isfinite(lo):
            return f"< {hi:g} {unit}"
        return f"{lo:g} to {hi:g} {unit}"
    return f


def _regimes(res, meas, trav, vel, noise_rms):
    rows = _bin_rows("travel_amplitude", np.abs(trav), np.array(TRAVEL_EDGES_MM) / 1e3, res, meas, noise_rms,
                     "mm", 1e3, _fmt_range("mm"))
    rows += _bin_rows("relative_velocity", vel, np.array(VELOCITY_EDGES_M_S), res, meas, noise_rms, "m/s", 1.0,
                      _fmt_range("m/s"))
    direction = np.where(vel > NEAR_ZERO_M_S, 1.0, np.where(vel < -NEAR_ZERO_M_S, -1.0, 0.0))
    for label, code in (("rebound (v > 10 mm/s)", 1.0), ("near-zero velocity (|v| <= 10 mm/s)", 0.0),
                        ("compression (v < -10 mm/s)", -1.0)):
        sel = direction == code
        if sel.sum() < 20:
            continue
        r = float(np.sqrt(np.mean(res[sel] ** 2)))
        m = float(np.sqrt(np.mean(meas[sel] ** 2)))
        rows.append({"kind": "damper_direction", "label": label, "lo": code, "hi": code, "unit": "-",
                     "n_samples": int(sel.sum()), "fraction": float(sel.mean()), "residual_rms_m_s2": r,
                     "measured_rms_m_s2": m, "relative_residual": r / m if m > 0 else math.nan,
                     "ratio_to_overall": r / float(np.sqrt(np.mean(res ** 2))),
                     "ratio_to_noise": r / noise_rms if noise_rms > 0 else math.nan})
    return rows


def _events(rec, res, trav, k, fs):
    n = int(round(EVENT_WINDOW_S * fs))
    hop = max(1, n // 2)
    if res.size < 4 * n:
        return []
    starts = np.arange(0, res.size - n + 1, hop)
    rms = np.array([np.sqrt(np.mean(res[s:s + n] ** 2)) for s in starts])
    med = float(np.median(rms))
    hot = rms > EVENT_RATIO * med
    out, i = [], 0
    while i < len(starts):
        if not hot[i]:
            i += 1
            continue
        j = i
        while j + 1 < len(starts) and hot[j + 1]:
            j += 1
        s0, s1 = starts[i], starts[j] + n
        seg = slice(s0, s1)
        out.append({"record": rec.name, "t_start_s": (s0 + k) / fs, "t_end_s": (s1 + k) / fs,
                    "ratio": float(rms[i:j + 1].max() / med), "peak_residual_m_s2": float(np.max(np.abs(res[seg]))),
                    "max_abs_travel_mm": float(1e3 * np.max(np.abs(trav[seg])))})
        i = j + 1
    return out


def _band_range(lo, hi, bands) -> str:
    if hi is bands[-1] and lo is not bands[0]:
        return f"above {lo['f_lo_hz']:.2g} Hz"
    if lo is bands[0] and hi is not bands[-1]:
        return f"below {hi['f_hi_hz']:.2g} Hz"
    if lo is bands[0] and hi is bands[-1]:
        return "across the whole band"
    return f"between {lo['f_lo_hz']:.2g} and {hi['f_hi_hz']:.2g} Hz"


def _where_summary(bands, regimes, events, res, noise_rms, duration_s) -> str:
    """One sentence: where the residual power lies in frequency, in which bands the model misses the
    measured content, how it varies with the operating regime, and the events."""
    parts = []
    if not any(b["in_gap"] for b in bands):
        parts.append("no one-third-octave band stands out from the noise")
    else:
        # the narrowest run of contiguous bands holding EXCESS_POWER_SHARE of the excess power
        share = np.array([b["excess_share"] for b in bands])
        best = (0, len(bands) - 1)
        for i in range(len(bands)):
            acc = 0.0
            for j in range(i, len(bands)):
                acc += share[j]
                if acc >= EXCESS_POWER_SHARE:
                    if j - i < best[1] - best[0]:
                        best = (i, j)
                    break
        lo, hi = bands[best[0]], bands[best[1]]
        parts.append(f"the gap lies {_band_range(lo, hi, bands)} ({100 * share[best[0]:best[1] + 1].sum():.0f} % of the "
                     f"residual power above the noise)")
        missed = [b for b in bands if b["in_gap"] and b["gap_db"] > MISSED_DB]
        if missed:
            first = missed[0]
            tail = all(b["gap_db"] > MISSED_DB for b in bands[bands.index(first):])
            if tail and first is not bands[-1]:
                parts.append(f"above {first['f_lo_hz']:.2g} Hz the model misses most of the measured content "
                             f"(residual within {-MISSED_DB:g} dB of the measured power)")
            else:
                worst = max(missed, key=lambda b: b["gap_db"])
                parts.append(f"the model misses most of the measured content in {len(missed)} band(s), worst "
                             f"{worst['f_centre_hz']:g} Hz ({worst['gap_db']:+.0f} dB re measured)")
    overall = float(np.sqrt(np.mean(res ** 2)))
    if overall > 1.5 * noise_rms:
        has_force = any("force_ratio" in r for r in regimes)
        parts += _force_phrases(regimes) if has_force else _regime_phrases(regimes)
    if events:
        peak_travel = max(e["max_abs_travel_mm"] for e in events)
        span = sum(e["t_end_s"] - e["t_start_s"] for e in events)
        parts.append(f"{len(events)} event(s) with the residual over {EVENT_RATIO:g}x its median "
                     f"({100 * span / duration_s:.1f} % of the time, travel up to {peak_travel:.0f} mm)")
    text = "; ".join(parts)
    return text[0].upper() + text[1:] + "."


def _force_phrases(regimes) -> list:
    """Trends of the force residual over regimes, each bin against what a correct model leaves there."""
    out = []
    trav = [r for r in regimes if r["kind"] == "travel_amplitude" and "force_ratio" in r]
    if len(trav) >= 2:
        ratios = [r["force_ratio"] for r in trav]
        i_min = int(np.argmin(ratios))
        if i_min < len(trav) - 1 and ratios[-1] >= FORCE_TREND_RATIO * ratios[i_min]:
            knee = math.sqrt(ratios[i_min] * max(ratios))          # geometric midpoint of the rise
            start = next(r for r in trav[i_min + 1:] if r["force_ratio"] >= knee)
            below = [r["force_residual_rms_N"] for r in trav if r["hi"] <= start["lo"]]
            tail = f" against at most {max(below):.0f} N below it" if below else ""
            out.append(f"grows with travel beyond {start['lo']:g} mm (force residual {trav[-1]['force_residual_rms_N']:.0f} N "
                       f"RMS at {trav[-1]['label']}{tail})")
        elif i_min > 0 and ratios[0] >= FORCE_TREND_RATIO * ratios[i_min]:
            out.append(f"is largest at small travel ({trav[0]['label']}: force residual "
                       f"{trav[0]['force_residual_rms_N']:.0f} N RMS, x{ratios[0] / ratios[i_min]:.1f} the correct-model "
                       f"level there relative to {trav[i_min]['label']})")
    speed = [r for r in regimes if r["kind"] == "relative_velocity" and "force_ratio" in r]
    near = [r for r in speed if r["lo"] == -NEAR_ZERO_M_S]
    others = [r for r in speed if r["lo"] != -NEAR_ZERO_M_S]
    if near and others:
        ratio = near[0]["force_ratio"] / float(np.median([r["force_ratio"] for r in others]))
        if ratio >= NEAR_ZERO_RATIO:
            out.append(f"concentrated near zero relative velocity (|v| < {1e3 * NEAR_ZERO_M_S:g} mm/s: force residual "
                       f"{near[0]['force_residual_rms_N']:.0f} N RMS, x{ratio:.1f} the other velocities against a "
                       f"correct model)")
    fast = [r for r in speed if min(abs(r["lo"]), abs(r["hi"])) >= 0.1]
    slow = [r for r in speed if max(abs(r["lo"]), abs(r["hi"])) <= 0.05 and r["lo"] != -NEAR_ZERO_M_S]
    if fast and slow:
        ratio = float(np.mean([r["force_ratio"] for r in fast]) / np.mean([r["force_ratio"] for r in slow]))
        if ratio >= FORCE_TREND_RATIO:
            f_n = max(r["force_residual_rms_N"] for r in fast)
            out.append(f"grows with relative velocity beyond 0.1 m/s (force residual up to {f_n:.0f} N RMS, x{ratio:.1f} "
                       f"that at 0.01-0.05 m/s against a correct model)")
    # the sign of the force residual at speed: r_F = F_true - F_model, so r_F v > 0 means the model's
    # force is short in that direction (it under-damps), r_F v < 0 that it over-damps
    words = []
    for name, rows, sign in (("rebound", [r for r in speed if r["lo"] >= 0.1], 1.0),
                             ("compression", [r for r in speed if r["hi"] <= -0.1], -1.0)):
        if not rows:
            continue
        mean = float(np.mean([sign * r["force_residual_mean_N"] for r in rows]))
        rms = float(np.mean([r["force_residual_rms_N"] for r in rows]))
        ref = float(np.mean([r["force_reference_rms_N"] for r in rows]))
        if abs(mean) >= 0.5 * rms and abs(mean) >= FORCE_TREND_RATIO * ref:
            words.append(f"{'under' if mean > 0 else 'over'}-damps {name} by about {abs(mean):.0f} N")
    if words:
        out.append("at |v| >= 0.1 m/s the model " + " and ".join(words))
    return out


def _regime_phrases(regimes) -> list:
    """Trends of the relative residual (residual RMS / measured RMS in the bin) across regimes:
    relative, because the residual of any model error grows with the motion."""
    out = []
    trav = [r for r in regimes if r["kind"] == "travel_amplitude"]
    if len(trav) >= 2:
        rel = [r["relative_residual"] for r in trav]
        i_min = int(np.argmin(rel))
        lowest = rel[i_min]
        if i_min < len(trav) - 1 and rel[-1] >= TREND_RATIO * lowest:
            start = next(r for r in trav[i_min + 1:] if r["relative_residual"] > 1.25 * lowest)
            out.append(f"grows with travel beyond {start['lo']:g} mm (relative residual x{rel[-1] / lowest:.1f} from "
                       f"{trav[i_min]['label']} to {trav[-1]['label']})")
        if i_min > 0 and rel[0] >= TREND_RATIO * lowest:
            out.append(f"is relatively large at small travel ({trav[0]['label']}: relative residual "
                       f"x{rel[0] / lowest:.1f} that at {trav[i_min]['label']})")
    speed = [r for r in regimes if r["kind"] == "relative_velocity"]
    near = [r for r in speed if r["lo"] == -NEAR_ZERO_M_S]
    others = [r for r in speed if r["lo"] != -NEAR_ZERO_M_S]
    if near and others:
        ratio = near[0]["relative_residual"] / float(np.mean([r["relative_residual"] for r in others]))
        if ratio >= NEAR_ZERO_RATIO:
            out.append(f"concentrated near zero relative velocity (|v| < {1e3 * NEAR_ZERO_M_S:g} mm/s: relative "
                       f"residual x{ratio:.1f} the other velocities)")
    fast = [r for r in speed if min(abs(r["lo"]), abs(r["hi"])) >= 0.1]
    slow = [r for r in speed if max(abs(r["lo"]), abs(r["hi"])) <= 0.05]
    if fast and slow:
        ratio = float(np.mean([r["relative_residual"] for r in fast]) / np.mean([r["relative_residual"] for r in slow]))
        if ratio >= TREND_RATIO:
            out.append(f"relatively larger at high relative velocity (|v| >= 0.1 m/s: x{ratio:.1f} that at |v| <= 0.05 m/s)")
    reb = [r for r in regimes if r["kind"] == "damper_direction" and r["lo"] == 1.0]
    com = [r for r in regimes if r["kind"] == "damper_direction" and r["lo"] == -1.0]
    if reb and com:
        ratio = reb[0]["residual_rms_m_s2"] / com[0]["residual_rms_m_s2"]
        if ratio >= DIRECTION_RATIO:
            out.append(f"larger in rebound than in compression (x{ratio:.1f})")
        elif ratio <= 1 / DIRECTION_RATIO:
            out.append(f"larger in compression than in rebound (x{1 / ratio:.1f})")
    return out


# ------------------------------------------------------------------------------------ the run
def _wrms(a, fs):
    return float(weighted_rms(a, fs, "wk"))


def _seat_noise_density(a_sim, rec, fs, k, bands) -> float:
    """Lowest band PSD [(m/s^2)^2/Hz] of a model's holdout residual over bands >= NOISE_BAND_LO_HZ."""
    seg = _segment_s(rec.seat_acc.size - k, fs)
    f, p = welch_psd(a_sim[k:] - rec.seat_acc[k:], fs, segment_s=seg)
    return _noise_density(f, p, bands)


def _candidate_fit(base, effect, train, holdout, baseline_fit, seed_key, seed, fs, k) -> dict:
    """Re-identify baseline + ``effect`` on train (scan of the effect's parameters with the baseline
    at its fit, then polishes of all parameters from the best scan points) and simulate holdout."""
    t0 = time.perf_counter()
    problem = EffectProblem(base, effect, tuple(train), SKIP_S)
    nb = len(problem.lower) - effect.n_params
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(7, seed_key)))
    lo, hi = problem.lower[nb:], problem.upper[nb:]
    scan = np.vstack([problem.x0[nb:], lo + rng.random((N_SCAN, effect.n_params)) * (hi - lo)])
    X = np.hstack([np.repeat(baseline_fit.x[None, :], len(scan), axis=0), scan])
    ev = problem.evaluate(X)
    order = [i for i in np.argsort(ev.F, kind="stable") if np.isfinite(ev.F[i])][:N_STARTS]
    best = fit(problem, seed=seed, starts=[X[i] for i in order] or [X[0]])
    sims = problem.with_records(tuple(holdout)).simulate(best.x[None, :])
    return {"effect": effect, "fit": best, "n_evaluations": best.n_evaluations + len(X),
            "sims": [s["seat_acc"][0] for s in sims], "time_s": time.perf_counter() - t0}


def _candidate_result(raw, base, holdout, fs, k, base_record_gaps, base_gap, floor_gap, meas_wrms) -> CandidateResult:
    effect, best = raw["effect"], raw["fit"]
    per_record, gaps = {}, []
    for rec, a, g0 in zip(holdout, raw["sims"], base_record_gaps):
        ok = bool(np.all(np.isfinite(a)))
        g = float(_gap(a, rec.seat_acc, k)) if ok else math.inf
        gaps.append(g)
        w = _wrms(a, fs) if ok else math.nan
        per_record[rec.name] = {"gap": g, "shrink_pct": 100.0 * (1.0 - g / g0),
                                "wrms_m_s2": w, "wrms_error_pct": 100.0 * (w / meas_wrms[rec.name] - 1.0)}
    g = float(np.mean(gaps))
    excess = base_gap - floor_gap
    excess_shrink = (base_gap - g) / excess if excess > 0 else 0.0
    return CandidateResult(
        effect=effect.name, description=effect.description,
        params={p.name: {"value": best.effect[p.name], "unit": p.unit} for p in effect.parameters},
        baseline_params={n: {"value": best.baseline[n], "unit": BASELINE_UNITS[n]} for n in base.free_names},
        n_params=effect.n_params, train_gap=float(best.f), holdout_gap=g,
        shrink_pct=100.0 * (1.0 - g / base_gap), excess_shrink_pct=100.0 * excess_shrink,
        per_record=per_record, qualifies=bool(excess_shrink >= MIN_EXCESS_SHRINK),
        n_evaluations=int(raw["n_evaluations"]), time_s=float(raw["time_s"]))


def run_diagnosis(train, holdout, *, model: str = "seat", seed: int = DEFAULT_SEED, jobs: int = 1,
                  progress=None, effects=None, backend=None) -> DiagnosisReport:
    """Diagnose the gap between ``model`` identified on ``train`` and the ``holdout`` recordings.

    train, holdout: lists of ``tuner.io.Recording`` with seat_acc (and ideally travel), one sample
    rate. ``model``: a baseline of ``tuner.effects.baselines`` ("seat": 001; "seat_linear").
    ``effects``: names to try (default: every library effect that applies to the model).
    ``jobs``: candidates fitted in parallel threads (the answer does not depend on it).
    ``progress(message: str)`` is called at each stage. ``backend`` (from ``tuner.parallel.make_backend``,
    e.g. dask) overrides ``jobs``: each candidate fit is one unit of work. Returns a ``DiagnosisReport``.
    """
    t_start = time.perf_counter()
    say = progress or (lambda msg: None)
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool):
        raise TunerInputError(f"seed must be an integer, got {seed!r}", fix="pass seed=2026 (or any integer)")
    seed = int(seed)
    try:
        base = get_baseline(model)
    except ValueError as exc:
        raise TunerInputError(str(exc), where="--model", fix="use --model seat or --model seat_linear") from None
    try:
        cands, skipped = candidates_for(base, effects)
    except ValueError as exc:
        raise TunerInputError(str(exc), where="effects", fix="name effects of the library") from None
    if effects is not None:                 # say what the library has that was not tried, and why
        _, not_applicable = candidates_for(base)
        for name in EFFECT_NAMES:
            if name not in skipped and name not in {e.name for e in cands}:
                skipped[name] = not_applicable.get(name, "not requested")
    train, holdout, fs = _check_records(train, holdout)
    k = int(round(SKIP_S * fs))
    # ``backend`` (e.g. parallel.DaskBackend): the candidate fits are its units of work.
    backend = backend or (make_backend(jobs) if jobs and jobs > 1 else SerialBackend())

    # 1. the baseline, identified on train
    say(f"identifying the {model} baseline on {len(train)} train record(s)")
    t0 = time.perf_counter()
    problem = EffectProblem(base, NONE, tuple(train), SKIP_S)
    ga_seed = int(np.random.SeedSequence(seed, spawn_key=(1,)).generate_state(1)[0])
    baseline_fit = fit(problem, seed=ga_seed, ga=dict(GA_OPTIONS), starts=[problem.x0], backend=backend)
    t_base = time.perf_counter() - t0
    sims = problem.with_records(tuple(holdout)).simulate(baseline_fit.x[None, :], outputs=("seat_acc", "travel"))
    base_sim = [s["seat_acc"][0] for s in sims]
    base_travel = [s["travel"][0] for s in sims]
    record_gaps = [float(_gap(a, r.seat_acc, k)) for a, r in zip(base_sim, holdout)]
    base_gap = float(np.mean(record_gaps))

    # 3. which: each candidate re-identified on train (run before "where": the noise floor uses them)
    def run_one(effect):
        say(f"fitting candidate {effect.name} on train")
        return _candidate_fit(base, effect, train, holdout, baseline_fit, EFFECT_NAMES.index(effect.name), seed, fs, k)

    raws = backend.map(run_one, cands)

    # noise floor: white seat-sensor noise at the lowest residual density any fitted model leaves in
    # the bands >= 10 Hz, plus the base-sensor noise propagated through the fitted baseline
    bands = _band_table(fs)
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(2,)))
    full, eff = problem.to_si(baseline_fit.x[None, :])
    floors, noise_psd, seat_noise = [], [], []
    for i, (rec, a) in enumerate(zip(holdout, base_sim)):
        seg = _segment_s(rec.seat_acc.size - k, fs)
        n_seat = min([_seat_noise_density(a, rec, fs, k, bands)]
                     + [_seat_noise_density(r["sims"][i], rec, fs, k, bands) for r in raws
                        if np.all(np.isfinite(r["sims"][i]))])
        f, p_base = welch_psd(rec.base_acc[k:], fs, segment_s=seg)
        n_base = _noise_density(f, p_base, bands)
        noisy = rec.base_acc + math.sqrt(n_base * fs / 2.0) * rng.standard_normal(rec.base_acc.size)
        pert = simulate_effect(NONE, full, eff, noisy, fs, outputs=("seat_acc",), threads=1)["seat_acc"][0]
        prop = pert[k:] - a[k:]
        _, p_prop = welch_psd(prop, fs, segment_s=seg)
        meas = rec.seat_acc[k:]
        var_meas = float(np.mean((meas - meas.mean()) ** 2))
        floors.append((n_seat * fs / 2.0 + float(np.mean(prop ** 2))) / var_meas)
        seat_noise.append(n_seat)
        noise_psd.append(lambda ff, n=n_seat, fp=f, pp=p_prop: n + np.interp(ff, fp, pp))
    floor_gap = float(np.mean(floors))

    # 2. where, on the baseline's holdout residual
    say("locating the gap on the holdout records")
    where = _where(holdout, base_sim, floors, noise_psd, fs, k, base_travel, params=baseline_fit.baseline,
                   seat_noise=seat_noise, rng=np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(3,))))
    force_signals = where.pop("_force_signals")

    # 4. how far
    meas_wrms = {r.name: _wrms(r.seat_acc, fs) for r in holdout}
    base_wrms = {r.name: _wrms(a, fs) for r, a in zip(holdout, base_sim)}
    results = [_candidate_result(r, base, holdout, fs, k, record_gaps, base_gap, floor_gap, meas_wrms) for r in raws]

    # 5. verdict
    verdict = _verdict(results, base_gap, floor_gap, where)
    order = sorted(results, key=lambda c: (c.effect != verdict["effect"], c.holdout_gap))
    best = order[0] if order else None
    per_record = []
    for rec, g0, fl in zip(holdout, record_gaps, floors):
        row = {"record": rec.name, "baseline_gap": g0, "noise_floor": fl,
               "measured_wrms_m_s2": meas_wrms[rec.name], "baseline_wrms_m_s2": base_wrms[rec.name],
               "baseline_wrms_error_pct": 100.0 * (base_wrms[rec.name] / meas_wrms[rec.name] - 1.0)}
        if best is not None:
            pr = best.per_record[rec.name]
            row.update({"candidate": best.effect, "candidate_gap": pr["gap"], "gap_shrink_pct": pr["shrink_pct"],
                        "candidate_wrms_m_s2": pr["wrms_m_s2"], "candidate_wrms_error_pct": pr["wrms_error_pct"]})
        per_record.append(row)

    b_dict = baseline_fit.baseline
    baseline = {"params": {n: {"value": b_dict[n], "unit": BASELINE_UNITS[n]} for n in BASELINE_NAMES},
                "free": list(base.free_names), "train_gap": float(baseline_fit.f), "holdout_gap": base_gap,
                "gap_metric": GAP_METRIC, "noise_floor": floor_gap, "gap_over_noise": base_gap / floor_gap,
                "per_record_gap": dict(zip([r.name for r in holdout], record_gaps)),
                "n_evaluations": baseline_fit.n_evaluations, "time_s": t_base,
                "fit_history": list(baseline_fit.history)}
    settings = {"seed": seed, "jobs": jobs, "skip_s": SKIP_S, "ga": GA_OPTIONS, "n_scan": N_SCAN,
                "n_starts": N_STARTS, "none_ratio": NONE_RATIO, "min_excess_shrink": MIN_EXCESS_SHRINK,
                "tie_fraction": TIE_FRACTION, "train": [r.name for r in train], "holdout": [r.name for r in holdout],
                "wrms_weighting": "ISO 2631-1 Wk"}
    plot_data = {"fs": fs, "k": k, "holdout": holdout, "baseline_sim": base_sim, "noise_psd": noise_psd,
                 "best": best, "base": base, "force": force_signals,
                 "best_sims": next((r["sims"] for r in raws if best is not None and r["effect"].name == best.effect), None)}
    report = DiagnosisReport(model=model, gap_metric=GAP_METRIC, baseline=baseline, where=where,
                             candidates=tuple(order), skipped=skipped, verdict=verdict, per_record=per_record,
                             settings=settings, time_s=time.perf_counter() - t_start, _plot_data=plot_data)
    say(f"verdict: {verdict['effect']}")
    return report


def _verdict(results, base_gap, floor_gap, where) -> dict:
    ratio = base_gap / floor_gap if floor_gap > 0 else math.inf
    excess = base_gap - floor_gap
    ranked = sorted(results, key=lambda c: c.holdout_gap)
    runner = ranked[0] if ranked else None
    if ratio <= NONE_RATIO:
        return {"effect": "none", "shrink_pct": 0.0, "excess_shrink_pct": 0.0, "gap_over_noise": ratio,
                "runner_up": runner.effect if runner else None,
                "summary": (f"The baseline already explains the holdout within the noise: its gap {base_gap:.3g} is "
                            f"{ratio:.2f}x the noise floor {floor_gap:.3g} (threshold {NONE_RATIO:g}x).")}
    qualifying = [c for c in ranked if c.qualifies]
    if not qualifying:
        top = f"; the best candidate, {runner.effect}, removes {runner.excess_shrink_pct:.0f} % of it" if runner else ""
        return {"effect": "unexplained", "shrink_pct": runner.shrink_pct if runner else 0.0,
                "excess_shrink_pct": runner.excess_shrink_pct if runner else 0.0, "gap_over_noise": ratio,
                "runner_up": runner.effect if runner else None,
                "summary": (f"No candidate explains the gap: the baseline's holdout gap {base_gap:.3g} is {ratio:.1f}x the "
                            f"noise floor, and none removes at least {100 * MIN_EXCESS_SHRINK:.0f} % of the excess"
                            f"{top}.")}
    best = qualifying[0]
    tied = [c for c in qualifying if c.holdout_gap - best.holdout_gap <= TIE_FRACTION * excess]
    winner = min(tied, key=lambda c: (c.n_params, c.holdout_gap))
    others = [c for c in ranked if c is not winner]
    runner = others[0] if others else None
    params = ", ".join(f"{n} {_fmt(v['value'])} {v['unit']}" for n, v in winner.params.items())
    text = (f"{winner.effect} ({winner.description}) explains the gap: the holdout gap falls from {base_gap:.3g} to "
            f"{winner.holdout_gap:.3g} ({winner.shrink_pct:.1f} % shrink; {winner.excess_shrink_pct:.0f} % of the excess "
            f"over the noise floor {floor_gap:.3g}), with {params}.")
    if winner is not best:
        text += (f" {best.effect} scores {best.holdout_gap:.3g}, within {100 * TIE_FRACTION:.0f} % of the excess, with more "
                 f"parameters; the simpler effect is preferred.")
    if runner is not None:
        text += f" Runner-up: {runner.effect} ({runner.shrink_pct:.1f} %)."
    return {"effect": winner.effect, "shrink_pct": winner.shrink_pct, "excess_shrink_pct": winner.excess_shrink_pct,
            "gap_over_noise": ratio, "runner_up": runner.effect if runner else None,
            "margin": (runner.holdout_gap - winner.holdout_gap) / excess if runner is not None and excess > 0 else None,
            "summary": text}


def _fmt(v: float) -> str:
    if v == 0 or not np.isfinite(v):
        return str(v)
    a = abs(v)
    return f"{v:.3g}" if 1e-2 <= a < 1e4 else f"{v:.3e}"


# ------------------------------------------------------------------------------------ plots
def _plot_report(report: DiagnosisReport, out_dir) -> list:
    from pathlib import Path

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..io.atomic import atomic_path

    data = report._plot_data
    if data is None:
        raise ValueError("this report carries no signals to plot (it was loaded from JSON); rerun the diagnosis")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    fs, k, holdout = data["fs"], data["k"], data["holdout"]
    best = data["best"]
    best_sims = data["best_sims"]             # the verdict's effect, else the best-scoring candidate
    paths = []

    # residual PSDs
    n = len(holdout)
    fig, axes = plt.subplots(n, 1, figsize=(8, 3.2 * n), squeeze=False)
    for i, (ax, rec) in enumerate(zip(axes[:, 0], holdout)):
        seg = _segment_s(rec.seat_acc.size - k, fs)
        f, pm = welch_psd(rec.seat_acc[k:], fs, segment_s=seg)
        _, pb = welch_psd(data["baseline_sim"][i][k:] - rec.seat_acc[k:], fs, segment_s=seg)
        ax.loglog(f[1:], pm[1:], color="k", lw=1.2, label="measured seat acceleration")
        ax.loglog(f[1:], pb[1:], color="tab:red", lw=1, label=f"residual, baseline {report.model}")
        if best_sims is not None:
            _, pc = welch_psd(best_sims[i][k:] - rec.seat_acc[k:], fs, segment_s=seg)
            tag = "" if best.effect == report.verdict["effect"] else " (best candidate)"
            ax.loglog(f[1:], pc[1:], color="tab:blue", lw=1, label=f"residual, + {best.effect}{tag}")
        ax.loglog(f[1:], data["noise_psd"][i](f[1:]), color="0.5", ls="--", lw=1, label="noise floor (estimated)")
        ax.set_xlim(0.5, fs / 2)
        ax.set_ylabel("PSD [(m/s²)²/Hz]")
        ax.set_title(rec.name, fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
    axes[-1, 0].set_xlabel("frequency [Hz]")
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    paths.append(_save(fig, out / "diagnosis_psd.png", atomic_path, plt))

    # residual against travel and velocity
    force = data.get("force")
    fig, axes = plt.subplots(2 if force is not None else 1, 2, figsize=(10, 7.0 if force is not None else 3.6),
                             squeeze=False)
    ax1, ax2 = axes[0]
    res_b, res_c, trav, vel = [], [], [], []
    for i, rec in enumerate(holdout):
        tr = _lowpass(rec.travel, fs, TRAVEL_LOWPASS_HZ) if rec.travel is not None else None
        if tr is None:
            continue
        trav.append(tr[k:])
        vel.append((np.gradient(tr) * fs)[k:])
        res_b.append(data["baseline_sim"][i][k:] - rec.seat_acc[k:])
        if best_sims is not None:
            res_c.append(best_sims[i][k:] - rec.seat_acc[k:])
    if trav:
        trav, vel, res_b = np.concatenate(trav), np.concatenate(vel), np.concatenate(res_b)
        res_c = np.concatenate(res_c) if res_c else None
        for ax, xv, edges, label in ((ax1, 1e3 * trav, np.linspace(-35, 35, 29), "travel [mm]"),
                                     (ax2, vel, np.linspace(-0.4, 0.4, 33), "relative velocity [m/s]")):
            centres, rb, rc = [], [], []
            for lo, hi in zip(edges[:-1], edges[1:]):
                sel = (xv >= lo) & (xv < hi)
                if sel.sum() < 20:
                    continue
                centres.append(0.5 * (lo + hi))
                rb.append(np.sqrt(np.mean(res_b[sel] ** 2)))
                if res_c is not None:
                    rc.append(np.sqrt(np.mean(res_c[sel] ** 2)))
            ax.plot(centres, rb, "o-", color="tab:red", ms=3, label=f"baseline {report.model}")
            if rc:
                ax.plot(centres, rc, "s-", color="tab:blue", ms=3, label=f"+ {best.effect}")
            ax.axhline(report.where["noise_rms_m_s2"], color="0.5", ls="--", lw=1, label="noise (estimated)")
            ax.set_xlabel(label)
            ax.set_ylabel("residual RMS [m/s²]")
            ax.set_yscale("log")
            ax.grid(True, alpha=0.3)
        ax1.legend(fontsize=7)
        ax1.set_title("simulated (closed-loop) residual of the seat acceleration", fontsize=9)
    if force is not None:
        for ax, key, ref_key, scale, edges, label in (
                (axes[1, 0], "x", "x0", 1e3, np.linspace(-35, 35, 29), "travel [mm]"),
                (axes[1, 1], "v", "v0", 1.0, np.linspace(-0.4, 0.4, 33), "relative velocity [m/s]")):
            for sig, res_key, style, lab in ((key, "r", "o-", f"baseline {report.model}, measured records"),
                                             (ref_key, "r0", "--", "a correct model (own simulation + noise)")):
                xv = force[sig] * scale
                centres, rr = [], []
                for lo, hi in zip(edges[:-1], edges[1:]):
                    sel = (xv >= lo) & (xv < hi)
                    if sel.sum() < 20:
                        continue
                    centres.append(0.5 * (lo + hi))
                    rr.append(np.sqrt(np.mean(force[res_key][sel] ** 2)))
                ax.plot(centres, rr, style, color="tab:red" if res_key == "r" else "0.4", ms=3, lw=1.2, label=lab)
            ax.set_xlabel(label)
            ax.set_ylabel("force residual RMS [N]")
            ax.set_yscale("log")
            ax.grid(True, alpha=0.3)
        axes[1, 0].legend(fontsize=7)
        axes[1, 0].set_title("force residual (equation error) of the baseline", fontsize=9)
    fig.suptitle("holdout residual by operating regime", fontsize=10)
    fig.tight_layout()
    paths.append(_save(fig, out / "diagnosis_regimes.png", atomic_path, plt))

    # candidates' shrink
    fig, ax = plt.subplots(figsize=(8, 3.6))
    names = [c.effect for c in report.candidates]
    vals = [c.shrink_pct for c in report.candidates]
    colors = ["tab:green" if c.effect == report.verdict["effect"] else ("tab:blue" if c.qualifies else "0.6")
              for c in report.candidates]
    floor_pct = -100.0                       # worse candidates are drawn at -100 % with their value written
    shown = [max(v, floor_pct) for v in vals]
    ax.bar(range(len(names)), shown, color=colors)
    for i, (v, h) in enumerate(zip(vals, shown)):
        ax.text(i, h + (3 if h >= 0 else -3), f"{v:.0f} %" if abs(v) < 1e4 else f"{v:.1e} %", ha="center",
                va="bottom" if h >= 0 else "top", fontsize=7)
    ax.set_xticks(range(len(names)))
    ax.set_xticklabels(names, rotation=30, ha="right", fontsize=8)
    ax.axhline(0, color="k", lw=0.8)
    ceiling = 100 * (1 - report.baseline["noise_floor"] / report.baseline["holdout_gap"])
    ax.axhline(ceiling, color="0.5", ls="--", lw=1, label=f"noise-floor ceiling {ceiling:.0f} %")
    ax.set_ylabel("holdout gap shrink [%]")
    ax.set_title(f"candidates on the {report.model} baseline: verdict {report.verdict['effect']}", fontsize=10)
    ax.set_ylim(min(-10.0, min(shown, default=0.0) - 12), 112)
    ax.legend(fontsize=7)
    fig.tight_layout()
    paths.append(_save(fig, out / "diagnosis_candidates.png", atomic_path, plt))
    return paths


def _save(fig, path, atomic_path, plt):
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
    return path
