"""The noise floor [-]: the gap a perfect model would leave, estimated from the data alone.

Per record and model (its simulated seat acceleration s against the measured m, r = s - m):

1. **What the model cannot explain linearly, per frequency.** The part of the measured seat PSD
   not coherent with the simulation, N(f) = (1 - gamma^2(f)) S_mm(f) n / (n - 1), gamma^2 the
   magnitude-squared coherence of m and s over the Welch segments, n their equivalent number of
   independent segments (``features.independent_segments``): fitting one complex gain per frequency
   to n segments keeps (n - 1) / n of the noise power, so the raw estimate is low by that factor
   (3 segments of a 9 s record: by a third). Sensor noise, whatever its colour, is incoherent with
   the simulation: a perfect model leaves N(f) = S_noise(f), in every band. This replaces the old
   white-noise assumption (one density from the lowest band above 10 Hz, times fs / 2), which took
   0.02 m/s^2 of noise band-limited to 0.5-8 Hz for a misfit (ratio 4.98 on two 10 s records of the
   exact model; 1.09 now). The base accelerometer's noise enters s through the model and is
   incoherent with m too, so N(f) holds it: it is not added again.
2. **Above the records' bandwidth, the residual itself.** When the measured seat PSD falls by more
   than ``recorded_rolloff_db`` per one-third octave (a recorder's low-pass: no seat does that, its
   sensor noise would not let it), the bands from the filter's corner up hold nothing measured to fit,
   and a model driven by the filtered base still puts its friction's and stops' harmonics there. What
   it leaves there is no misfit of what was recorded: N(f) = S_rr(f) there. Exact-model records
   low-pass filtered at 40 Hz (4th-order Butterworth, zero phase, seat and base): ratio 5.03 before,
   1.04 now.
3. **Only what repeats between segments of the record.** Nonlinearity also lowers the coherence: an
   end stop the model lacks leaves a residual incoherent with s, and step 1 alone counted it as noise
   (ratio 0.72 on the withheld end stop of ``tests/test_identify_misfit.py``). Sensor noise is
   stationary; a missing stop or knee acts in bursts, when the travel is large. So the noise power is
   at most the residual's typical power in windows of ``noise_window_s``, the median over windows
   (half overlap): the withheld end stop 11.5 (pooled over its two records), the exact model with
   either noise 1.04-1.09. The median of a stationary noise's window powers is a little below their
   mean (5-8 % in these cases): the floor errs towards "misfit". N(f) is scaled down to that power.

Limits. A misfit that is both stationary (acting on every cycle) and not linear in the simulation
(a friction or stiffness form the model lacks, acting at every reversal) passes both tests and is
counted as noise as far as it is incoherent with s; a linear error (a gain, a resonance shifted) is
coherent with s and never counted. The coherence needs several segments: on records shorter than
about 3 Welch segments the n / (n - 1) correction is large. A low-pass below the seat's own band
cannot be told from the seat's dynamics by its roll-off and is not detected.

Which models (``noise_floors``): the per-record minimum over the models given, i.e. the baseline and
the verdict's own set (``run.py``), never every candidate the search tried, so the floor does not move
with what the search happened to try. A model's misfit can only raise its estimate.
"""
from __future__ import annotations

import math

import numpy as np

from .features import RecordFeatures, SpectraCache, model_spectra
from .options import DiagnosisOptions


def noisy_base(rec, feat: RecordFeatures, rng: np.random.Generator) -> np.ndarray:
    """The base acceleration plus one seeded realisation of white noise [m/s^2] of the base
    accelerometer's noise density (``feat.base_noise_density``): driving a model with it shows what
    the base sensor's noise propagates (identify's report splits the noise power with it)."""
    return rec.base_acc + math.sqrt(feat.base_noise_density * feat.fs_hz / 2.0) * rng.standard_normal(rec.base_acc.size)


def median_share(psd, df_hz: float, window_s: float) -> float:
    """Median over mean [-] of the mean square over ``window_s`` of Gaussian noise of PSD ``psd``:
    that mean square is about chi^2 with nu = 2 T (sum N df)^2 / (sum N^2 df) degrees of freedom
    over nu (Satterthwaite), whose median over mean is (1 - 2 / (9 nu))^3 (Wilson-Hilferty). White
    noise over 0.25 s at 200 Hz: nu = 50, 0.99; noise band-limited to 0.5-8 Hz: nu = 3.8, 0.83."""
    total, square = float(np.sum(psd) * df_hz), float(np.sum(psd * psd) * df_hz)
    if not (total > 0 and square > 0):
        return 1.0
    nu = max(1.0, 2.0 * window_s * total * total / square)
    return (1.0 - 2.0 / (9.0 * nu)) ** 3


def quiet_window_power(r, a_sim, fs: float, opt: DiagnosisOptions) -> float:
    """The residual's power where the seat is quiet [its unit^2]: over windows of ``opt.noise_window_s``
    (half overlap), the median mean square of ``r`` among the ``opt.noise_quiet_share`` of windows in
    which the simulated seat ``a_sim`` (after the skip, as ``r``) moves least (the mean square of ``r``
    when the record holds fewer than 8 windows). Windows are chosen by the simulation, not the
    measurement, so the choice does not prefer stretches where the sensor noise happened to be low.
    A median, not a mean: below the noise's mean by ``median_share`` (the caller divides by it)."""
    n = max(2, int(round(opt.noise_window_s * fs)))
    if r.size < 4 * n:
        return float(np.mean(r * r))
    starts = np.arange(0, r.size - n + 1, max(1, n // 2))

    def window_means(x):
        c = np.concatenate([[0.0], np.cumsum(x)])
        return (c[starts + n] - c[starts]) / n
    s = np.asarray(a_sim, dtype=float)
    moving = window_means(s * s) - window_means(s) ** 2           # the seat's variance in each window
    quiet = moving <= np.quantile(moving, opt.noise_quiet_share)
    return float(np.median(window_means(r * r)[quiet]))


def record_noise(feat: RecordFeatures, a_sim, opt: DiagnosisOptions, spectra=None) -> tuple[float, np.ndarray]:
    """(noise power [(m/s^2)^2], noise PSD per Welch bin of ``feat.f_hz`` [(m/s^2)^2/Hz]) of one record
    against one model's seat acceleration ``a_sim`` (whole record); ``spectra``: its ``ModelSpectra``
    if already computed. See the module docstring for the three steps."""
    ms = model_spectra(feat, a_sim) if spectra is None else spectra
    n = feat.n_independent
    psd = (1.0 - ms.coherence) * feat.seat_psd * (n / (n - 1.0) if n > 1.5 else 1.0)
    out = feat.f_hz >= feat.recorded_hi_hz
    psd = np.where(out, ms.residual_psd, psd)
    power = float(np.sum(psd) * feat.df_hz)
    s = np.asarray(a_sim, dtype=float)[feat.k:]
    typical = quiet_window_power(s - feat.seat, s, feat.fs_hz, opt) / median_share(psd, feat.df_hz, opt.noise_window_s)
    if power > typical > 0:
        psd = psd * (typical / power)
        power = typical
    return power, psd


def noise_floors(features, model_sims, opt: DiagnosisOptions, cache: SpectraCache | None = None):
    """Per record: the noise floor [-] (noise power over the measured variance), the noise PSD as a
    function of frequency [(m/s^2)^2/Hz] (for the 'where' table and plots) and the white-equivalent
    density of the noise [(m/s^2)^2/Hz] (noise power / (fs / 2): the level the force residual's
    correct-model reference and the proposed test's noise take).

    ``features``: ``RecordFeatures`` per record; ``model_sims``: {model name: per-record seat
    acceleration} of the models to estimate with (the baseline and the verdict's set: see the module
    docstring); a record's floor is the lowest over them. Sims that are not finite are skipped."""
    cache = cache or SpectraCache()
    floors, noise_psd, white = [], [], []
    for i, feat in enumerate(features):
        best = None
        for name, sims in model_sims.items():
            a = sims[i]
            if not np.all(np.isfinite(a)):
                continue
            power, psd = record_noise(feat, a, opt, cache.get(name, i, feat, a))
            if best is None or power < best[0]:
                best = (power, psd)
        if best is None:
            raise ValueError(f"record {feat.name!r}: no model could be simulated to estimate its noise")
        power, psd = best
        floors.append(power / feat.variance if feat.variance > 0 else math.inf)
        white.append(power / (feat.fs_hz / 2.0))
        noise_psd.append(lambda ff, fp=feat.f_hz, pp=psd: np.interp(ff, fp, pp))
    return floors, noise_psd, white
