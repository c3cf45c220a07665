"""The diagnosis's figures (matplotlib, imported only here): residual PSDs, residual by regime,
candidates' shrink."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...effects.shapes.reading import BASELINE_REFERENCE
from ...io.atomic import atomic_path
from ...signals.spectra import welch_psd
from .signals import lowpass, segment_s

TRAVEL_BINS_MM = np.linspace(-35, 35, 29)
VELOCITY_BINS_M_S = np.linspace(-0.4, 0.4, 33)
SHRINK_FLOOR_PCT = -100.0  # worse candidates are drawn at -100 % with their value written


def plot_report(report, out_dir) -> list:
    """diagnosis_psd.png, diagnosis_regimes.png, diagnosis_candidates.png and, when the verdict has a
    ladder, diagnosis_ladder.png, and when a named place has a force curve and the records a measured
    travel, diagnosis_restoring_force.png into ``out_dir``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    data = report._plot_data
    if data is None:
        raise ValueError("this report carries no signals to plot (it was loaded from JSON); rerun the diagnosis")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return (
        [
            _save(plt, _psd_figure(plt, report, data), out / "diagnosis_psd.png"),
            _save(plt, _regime_figure(plt, report, data), out / "diagnosis_regimes.png"),
            _save(plt, _candidates_figure(plt, report), out / "diagnosis_candidates.png"),
        ]
        + (
            [_save(plt, _ladder_figure(plt, report), out / "diagnosis_ladder.png")]
            if report.verdict.get("effects")
            else []
        )
        + (
            [_save(plt, fig, out / "diagnosis_restoring_force.png")]
            if (fig := _restoring_force_figure(plt, report, data))
            else []
        )
    )


def _ladder_figure(plt, report):
    """The gap per one-third-octave band after each rung, beside the baseline's and the noise floor."""
    v, b = report.verdict, report.baseline
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4.2), gridspec_kw={"width_ratios": [2.2, 1]})
    f = np.array(list(v["baseline_per_band_gap"]), dtype=float)
    ax.semilogx(f, np.maximum(list(v["baseline_per_band_gap"].values()), 1e-12), "k-o", ms=3, label="baseline")
    for e in v["effects"]:
        ax.semilogx(f, np.maximum(list(e["per_band_gap"].values()), 1e-12), "-o", ms=3, label=f"+ {e['effect']}")
    ax.set_yscale("log")
    ax.set_xlabel("one-third-octave band centre [Hz]")
    ax.set_ylabel("residual power / measured variance [-]")
    ax.set_title("holdout gap per band, rung by rung")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    labels = ["baseline"] + [f"+ {e['effect']}" for e in v["effects"]]
    gaps = [b["holdout_gap"]] + [e["gap_after"] for e in v["effects"]]
    ax2.bar(range(len(gaps)), gaps, color=["0.4"] + ["C%d" % i for i in range(len(gaps) - 1)])
    ax2.axhline(b["noise_floor"], color="k", ls="--", lw=1, label="noise floor")
    ax2.set_yscale("log")
    ax2.set_xticks(range(len(gaps)), labels, rotation=30, ha="right", fontsize=8)
    ax2.set_ylabel("holdout gap [-]")
    ax2.set_title("the ladder")
    ax2.legend(fontsize=8)
    fig.tight_layout()
    return fig


RESTORING_BINS = 31
RESTORING_DOTS = 4000  # samples drawn as dots (evenly thinned): the binned line carries the reading


def _place_force(place: str, against: str, baseline: dict, x, v):
    """The baseline's own force [N] at ``place`` at the measured samples: the main spring at the travel,
    the damper's settled force or the pivots' friction at the rate."""
    from ...effects.shapes.library import pivot_friction_force, seat_spring_force, steady_damper_force

    if against == "deflection":
        return seat_spring_force(baseline, x)
    if place == "pivots":
        return pivot_friction_force(baseline, v)
    return steady_damper_force(baseline, v)


def _restoring_force_figure(plt, report, data):
    """The restoring-force view at each named place with a force curve: the force measured there (the
    baseline's force at the place plus the force residual, the equation error of the baseline at each
    holdout sample) against deflection or velocity, binned, beside the baseline's curve and the
    verdict's fitted curve. None when no named place has a curve or the records have no travel."""
    force = data.get("force")
    entries = [
        e
        for e in report.verdict.get("effects", [])
        if e.get("reading")
        and e["reading"]["curves"]
        and e["reading"]["curves"][0]["against"] in ("deflection", "velocity")
    ]
    if force is None or not entries:
        return None
    baseline = {n: p["value"] for n, p in report.baseline["params"].items()}
    fig, axes = plt.subplots(1, len(entries), figsize=(5.2 * len(entries), 4.3), squeeze=False)
    for ax, e in zip(axes[0], entries):
        curve = e["reading"]["curves"][0]
        against = curve["against"]
        xs = force["x"] if against == "deflection" else force["v"]
        measured = _place_force(e["place"], against, baseline, force["x"], force["v"]) + force["r"]
        scale, unit = (1e3, "mm") if against == "deflection" else (1.0, "m/s")
        top = max(abs(curve["x"][0]), abs(curve["x"][-1]))
        step = max(1, xs.size // RESTORING_DOTS)
        ax.plot(scale * xs[::step], measured[::step], ".", color="0.75", ms=1.5, label="measured samples")
        edges = np.linspace(-top, top, RESTORING_BINS + 1)
        idx = np.digitize(xs, edges) - 1
        centres, medians = [], []
        for b in range(RESTORING_BINS):
            sel = idx == b
            if sel.sum() >= report.options.min_bin_samples:
                centres.append(0.5 * (edges[b] + edges[b + 1]))
                medians.append(float(np.median(measured[sel])))
        ax.plot(scale * np.array(centres), medians, "k-o", ms=3, lw=1.2, label="measured (binned median)")
        reference = curve.get("reference", BASELINE_REFERENCE)  # a place the baseline lacks says its own
        ax.plot(
            scale * np.array(curve["x"]),
            curve["baseline"],
            "--",
            color="tab:red",
            lw=1.2,
            label=f"baseline {report.model}" if reference == BASELINE_REFERENCE else reference,
        )
        ax.plot(
            scale * np.array(curve["x"]),
            curve["force"],
            "-",
            color="tab:blue",
            lw=1.8,
            label=f"fitted: {e['shape'].replace('_', ' ')} ({e['effect']})",
        )
        ax.set_xlim(-scale * top, scale * top)
        lo, hi = np.percentile(measured, [0.5, 99.5])
        ax.set_ylim(min(lo, min(curve["force"])) * 1.1, max(hi, max(curve["force"])) * 1.1)
        ax.set_xlabel(f"{'travel' if against == 'deflection' else 'relative velocity'} [{unit}]")
        ax.set_ylabel(f"force at the {e['place'].replace('_', ' ')} [N]")
        ax.set_title(_wrap(e["reading"]["sentence"], 60), fontsize=8)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="upper left")
    fig.suptitle("restoring force at the named places", fontsize=9)
    fig.tight_layout()
    return fig


def plot_restoring_force(report, path):
    """diagnosis_restoring_force.png alone (``_restoring_force_figure``) at ``path``; None when the verdict
    names no place with a force curve or the records have no travel."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if report._plot_data is None:
        raise ValueError("this report carries no signals to plot (it was loaded from JSON); rerun the diagnosis")
    fig = _restoring_force_figure(plt, report, report._plot_data)
    return None if fig is None else _save(plt, fig, Path(path))


def _wrap(text: str, width: int) -> str:
    import textwrap

    return "\n".join(textwrap.wrap(text, width))


def _save(plt, fig, path):
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
    return path


def _binned_rms(xv, y, edges, min_samples):
    """Bin centres and RMS of ``y`` in the bins of ``xv`` holding at least ``min_samples`` samples."""
    centres, rms = [], []
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = (xv >= lo) & (xv < hi)
        if sel.sum() < min_samples:
            continue
        centres.append(0.5 * (lo + hi))
        rms.append(np.sqrt(np.mean(y[sel] ** 2)))
    return centres, rms


def _psd_figure(plt, report, data):
    fs, k, holdout, opt = data["fs"], data["k"], data["holdout"], report.options
    best, best_sims = data["best"], data["best_sims"]  # the verdict's effect, else the best-scoring one
    fig, axes = plt.subplots(len(holdout), 1, figsize=(8, 3.2 * len(holdout)), squeeze=False)
    for i, (ax, rec) in enumerate(zip(axes[:, 0], holdout)):
        seg = segment_s(rec.seat_acc.size - k, fs, opt)
        feat, cache = (data["features"][i], data["spectra"]) if data.get("features") else (None, None)
        if feat is not None:  # the diagnosis's own spectra (features.py), not computed again
            f, pm = feat.f_hz, feat.seat_psd
            pb = cache.get("baseline", i, feat, data["baseline_sim"][i]).residual_psd
        else:
            f, pm = welch_psd(rec.seat_acc[k:], fs, segment_s=seg)
            _, pb = welch_psd(data["baseline_sim"][i][k:] - rec.seat_acc[k:], fs, segment_s=seg)
        ax.loglog(f[1:], pm[1:], color="k", lw=1.2, label="measured seat acceleration")
        ax.loglog(f[1:], pb[1:], color="tab:red", lw=1, label=f"residual, baseline {report.model}")
        if best_sims is not None:
            pc = (
                cache.get(best.effect, i, feat, best_sims[i]).residual_psd
                if feat is not None
                else welch_psd(best_sims[i][k:] - rec.seat_acc[k:], fs, segment_s=seg)[1]
            )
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
    return fig


def _regime_figure(plt, report, data):
    fs, k, holdout, opt = data["fs"], data["k"], data["holdout"], report.options
    best, best_sims, force = data["best"], data["best_sims"], data.get("force")
    n_min = opt.min_bin_samples
    fig, axes = plt.subplots(
        2 if force is not None else 1, 2, figsize=(10, 7.0 if force is not None else 3.6), squeeze=False
    )
    res_b, res_c, trav, vel = [], [], [], []
    for i, rec in enumerate(holdout):
        if rec.travel is None:
            continue
        tr = lowpass(rec.travel, fs, opt.travel_lowpass_hz)
        trav.append(tr[k:])
        vel.append((np.gradient(tr) * fs)[k:])
        res_b.append(data["baseline_sim"][i][k:] - rec.seat_acc[k:])
        if best_sims is not None:
            res_c.append(best_sims[i][k:] - rec.seat_acc[k:])
    if trav:
        trav, vel, res_b = np.concatenate(trav), np.concatenate(vel), np.concatenate(res_b)
        res_c = np.concatenate(res_c) if res_c else None
        for ax, xv, edges, label in (
            (axes[0, 0], 1e3 * trav, TRAVEL_BINS_MM, "travel [mm]"),
            (axes[0, 1], vel, VELOCITY_BINS_M_S, "relative velocity [m/s]"),
        ):
            centres, rb = _binned_rms(xv, res_b, edges, n_min)
            ax.plot(centres, rb, "o-", color="tab:red", ms=3, label=f"baseline {report.model}")
            if res_c is not None:
                centres, rc = _binned_rms(xv, res_c, edges, n_min)
                if rc:
                    ax.plot(centres, rc, "s-", color="tab:blue", ms=3, label=f"+ {best.effect}")
            ax.axhline(report.where["noise_rms_m_s2"], color="0.5", ls="--", lw=1, label="noise (estimated)")
            _log_axes(ax, label, "residual RMS [m/s²]")
        axes[0, 0].legend(fontsize=7)
        axes[0, 0].set_title("simulated (closed-loop) residual of the seat acceleration", fontsize=9)
    if force is not None:
        for ax, key, ref_key, scale, edges, label in (
            (axes[1, 0], "x", "x0", 1e3, TRAVEL_BINS_MM, "travel [mm]"),
            (axes[1, 1], "v", "v0", 1.0, VELOCITY_BINS_M_S, "relative velocity [m/s]"),
        ):
            for sig, res_key, style, lab in (
                (key, "r", "o-", f"baseline {report.model}, measured records"),
                (ref_key, "r0", "--", "a correct model (own simulation + noise)"),
            ):
                centres, rr = _binned_rms(force[sig] * scale, force[res_key], edges, n_min)
                ax.plot(centres, rr, style, color="tab:red" if res_key == "r" else "0.4", ms=3, lw=1.2, label=lab)
            _log_axes(ax, label, "force residual RMS [N]")
        axes[1, 0].legend(fontsize=7)
        axes[1, 0].set_title("force residual (equation error) of the baseline", fontsize=9)
    fig.suptitle("holdout residual by operating regime", fontsize=10)
    fig.tight_layout()
    return fig


def _log_axes(ax, xlabel, ylabel):
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_yscale("log")
    ax.grid(True, alpha=0.3)


def _candidates_figure(plt, report):
    fig, ax = plt.subplots(figsize=(8, 3.6))
    names = [c.effect for c in report.candidates]
    vals = [c.shrink_pct for c in report.candidates]
    colors = [
        "tab:green" if c.effect == report.verdict["effect"] else ("tab:blue" if c.qualifies else "0.6")
        for c in report.candidates
    ]
    shown = [max(v, SHRINK_FLOOR_PCT) for v in vals]
    ax.bar(range(len(names)), shown, color=colors)
    for i, (v, h) in enumerate(zip(vals, shown)):
        ax.text(
            i,
            h + (3 if h >= 0 else -3),
            f"{v:.0f} %" if abs(v) < 1e4 else f"{v:.1e} %",
            ha="center",
            va="bottom" if h >= 0 else "top",
            fontsize=7,
        )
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
    return fig
