"""The noise floor [-]: the gap a perfect model would leave, estimated from the data alone.

(seat accelerometer noise power + base-accelerometer noise propagated through the fitted baseline)
/ measured power, per record. The seat noise density is the lowest Welch PSD of any fitted model's
holdout residual over the one-third-octave bands from ``noise_band_lo_hz`` to fs / 2.5 (a fitted
model leaves white sensor noise there; any model error only raises the estimate, which makes
``none`` more, not less, likely); the base noise density is the lowest band PSD of the measured base
acceleration over the same bands, and its effect is simulated: the fitted baseline driven by base +
white noise of that density minus the baseline driven by base (one seeded realisation).
"""
from __future__ import annotations

import math

import numpy as np

from ...effects import NONE
from ...effects.sets import simulate_candidate
from ...signals.spectra import welch_psd
from .options import DiagnosisOptions
from .signals import band_table, noise_density, seat_noise_density, segment_s


def noisy_base(rec, fs, k, bands, rng, opt: DiagnosisOptions) -> np.ndarray:
    """The base acceleration plus one seeded realisation of white noise [m/s^2] of the base
    accelerometer's noise density (the lowest band PSD of the measured base above
    ``opt.noise_band_lo_hz``): driving a model with it shows what the base sensor's noise propagates."""
    f, p_base = welch_psd(rec.base_acc[k:], fs, segment_s=segment_s(rec.seat_acc.size - k, fs, opt))
    n_base = noise_density(f, p_base, bands, opt)
    return rec.base_acc + math.sqrt(n_base * fs / 2.0) * rng.standard_normal(rec.base_acc.size)


def noise_floors(holdout, base_sim, raws, full, eff, fs, k, rng, opt: DiagnosisOptions, baseline=None):
    """Per holdout record: the noise floor [-], the noise PSD as a function of frequency
    [(m/s^2)^2/Hz] (for the 'where' table and plots) and the seat noise density [(m/s^2)^2/Hz].
    ``full``, ``eff``: the fitted ``baseline`` in SI (``EffectProblem.to_si``); ``raws``: candidate fits."""
    bands = band_table(fs, opt)
    floors, noise_psd, seat_noise = [], [], []
    for i, (rec, a) in enumerate(zip(holdout, base_sim)):
        seg = segment_s(rec.seat_acc.size - k, fs, opt)
        n_seat = min([seat_noise_density(a, rec, fs, k, bands, opt)]
                     + [seat_noise_density(r["sims"][i], rec, fs, k, bands, opt) for r in raws
                        if np.all(np.isfinite(r["sims"][i]))])
        noisy = noisy_base(rec, fs, k, bands, rng, opt)
        pert = simulate_candidate(NONE, full, eff, noisy, fs, outputs=("seat_acc",), baseline=baseline)[0]["seat_acc"][0]
        prop = pert[k:] - a[k:]
        f, p_prop = welch_psd(prop, fs, segment_s=seg)
        meas = rec.seat_acc[k:]
        var_meas = float(np.mean((meas - meas.mean()) ** 2))
        floors.append((n_seat * fs / 2.0 + float(np.mean(prop ** 2))) / var_meas)
        seat_noise.append(n_seat)
        noise_psd.append(lambda ff, n=n_seat, fp=f, pp=p_prop: n + np.interp(ff, fp, pp))
    return floors, noise_psd, seat_noise
