"""Local (practical) identifiability of a problem's free parameters at a point.

From the Jacobian of residuals with respect to the log-parameters, J = dr / d ln(x), by central
finite differences (steps h and h/2: all 4 n + 1 points simulated in one batched call per
record), two residuals are judged at the same point:

- ``time``: every seat-acceleration sample of every record, r = a_sim - a_meas [m/s^2];
- ``rms``: one number per record, r_k = RMS_sim,k - RMS_test,k [m/s^2], the residual whose square
  Eq. 5 of 001 minimises (``RmsMatch``).

For each: the Fisher information J^T J (through the singular values s of J; cond(J^T J) =
cond(J)^2), its numerical rank (s_i > ``rank_rtol`` * s_max, default 1e-3: see below), the
condition number, the null space (which log-parameter combinations leave the residual
unchanged to first order), a parameter correlation matrix, and approximate 95 % confidence
intervals from sigma^2 = |r|^2 / (M - rank) (Gauss-Newton covariance, t quantile). In
log-parameters the CI half-width is relative: 0.05 means about ±5 %. A parameter with a loading
> ``NULL_LOADING_TOL`` on the null space has an unbounded CI (reported as inf); it is "pinned"
when its CI is within ±``pinned_rel_ci`` (default 10 %). The "conditional" CI is the one the
parameter would have if all others were known (t sigma / |J_j|).

The scalar RMS objective has one residual per record: with fewer records than free parameters
it is underdetermined (rank <= number of records) and no residual variance is left to estimate
sigma from. It is then taken from the time-domain residual, as the standard error of an RMS
value under white measurement noise: sigma_rms = sigma_time / sqrt(T) (T samples per record;
the mean length if they differ), which makes the two objectives' CIs comparable (the RMS is a
statistic of the same data, so it can never pin more than the time series does).

Finite differences on a piecewise-smooth model
----------------------------------------------
With friction the seat response is only piecewise smooth in the parameters (the saturated sgn of
``seat.FRICTION_WIDTH_M_S`` acts as a stiff viscous term while the seat sticks, and the damper
switches between C_1 and C_2), so central differences converge like O(h), not O(h^2). Measured on
20 s of 0.5-30 Hz base acceleration at the Table 3 parameters: at rel_step 1e-3 the m and K_s1
columns are 6 % from their h -> 0 limit (0.7 % at 1e-4), the others 0.1-5 %; with F_0 = 0 all are
within 0.05 %. The CIs carry that error, so every report also gives, per column, how much the
derivative moves when the step is halved (``fd_rel_error``; the same batch simulates both steps).
A structurally zero direction shows up at the level of that error: the bushing pair (both only
move K_b) at 1e-6 s_max with equal bushings and up to 5e-5 s_max with K_b1 = 80, K_b2 = 150 kN/m
(Table 1's extremes), while the weakest genuine direction on broadband records is 5e-3-1e-2 s_max;
``rank_rtol`` = 1e-3 lies between (a direction below it would have a CI over 1000 times the
best-determined one's anyway). A zero direction made of different parameters (the scale
invariance below) is exact only as a directional difference; the column-wise Jacobian misses it
by |J 1| / |J| ~ 1e-2 to 4e-2 with friction (1e-6 without), which would leave m looking pinned.
By default (``impose_structure=True``) the known exact invariances of the model
(``known_null_directions``) are therefore projected out of the Jacobian before the rank, CIs
and correlations, J <- J (I - Q Q^T), so a direction the model cannot see is never
reported as determined; the raw Jacobian's rank, singular values, column cosines and |J u| are
reported beside, as the numerical evidence.

Model facts the report states: K_b1 and K_b2 enter the seat model only through
K_b = K_b1 K_b2 / (K_b1 + K_b2) (``tuner.models.seat``), so d r / d ln K_b1 =
(K_b2 / K_b1) d r / d ln K_b2 exactly: their columns are proportional (cosine +1, estimate
correlation -1) and the direction d ln K_b1 : d ln K_b2 = K_b1 : -K_b2 is unidentifiable. And
multiplying m, every stiffness, every damping and F_0 by one factor leaves the seat
acceleration unchanged, so with all nine free the all-ones log direction is in the null space.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np
from scipy import stats

from ..io.jsonable import to_jsonable as _jsonable
from ..models import seat

OBJECTIVES = ("both", "time", "rms")
RANK_RTOL = 1e-3           # s_i > RANK_RTOL * s_max counts towards the rank (see module docstring)
NULL_LOADING_TOL = 1e-2    # |projection of e_j on the null space| above this: CI unbounded
PAIR_COSINE = 0.999        # |cosine| of two Jacobian columns above this: indistinguishable effects
CI_LEVEL = 0.95
FD_WARN = 0.05             # summary warns when halving the step moves a column by more than this
UNIT = {"time": "m/s^2", "rms": "m/s^2"}
TITLE = {"time": "time-domain residual (seat acceleration samples)",
         "rms": "scalar RMS residual (Eq. 5 of 001, one per record)"}


@dataclass(frozen=True, eq=False)
class ObjectiveIdentifiability:
    """Identifiability from one residual. Log-parameter quantities are dimensionless; a CI
    half-width of 0.05 is about ±5 % of the value."""

    kind: str                     # "time" | "rms"
    names: tuple
    x: tuple                      # SI
    n_residuals: int
    residual_unit: str
    residual_norm: float          # |r| at x [residual_unit]
    singular_values: np.ndarray   # (n,) of J = dr/dln x, descending, zero-padded [residual_unit]
    rank: int
    rank_rtol: float
    condition_number: float       # s_max / s_min of J (inf if s_min = 0)
    dof: int                      # n_residuals - rank
    sigma: float                  # residual standard error [residual_unit] (nan if unknown)
    sigma_source: str
    covariance: np.ndarray        # (n, n) log-parameter covariance on the identifiable subspace
    correlation: np.ndarray       # (n, n) estimate correlation (null directions included)
    column_cosine: np.ndarray     # (n, n) cosine between Jacobian columns
    null_loading: np.ndarray      # (n,) |projection of e_j on the null space| [-]
    ci_halfwidth: np.ndarray      # (n,) 95 % half-width in ln x (inf: not identifiable)
    ci_lower: np.ndarray          # (n,) SI
    ci_upper: np.ndarray          # (n,) SI
    conditional_halfwidth: np.ndarray  # (n,) 95 % half-width in ln x with the others known
    pinned: tuple                 # names with ci_halfwidth < pinned_rel_ci
    pinned_rel_ci: float
    null_space: tuple             # ({"loadings": {name: v}, "singular_value_rel": s/s_max}, ...)
    weakest: dict | None          # the least-determined identifiable direction
    proportional_pairs: tuple     # ({"pair": (a, b), "cosine": c, "ratio": J_a.J_b / J_b.J_b}, ...)
    underdetermined: bool         # fewer residuals than parameters
    fd_rel_error: np.ndarray = None    # (n,) change of each column when the step is halved [-]
    raw_singular_values: np.ndarray = None  # of the finite-difference J before structure is imposed
    raw_rank: int = -1
    structural: tuple = ()        # ({"label", "loadings", "raw_residual_rel": |J_raw u| / |J_raw|}, ...)
    jacobian: np.ndarray = field(repr=False, default=None)    # raw finite-difference J (M, n)

    @property
    def n_parameters(self) -> int:
        return len(self.names)

    def to_dict(self) -> dict:
        d = {k: getattr(self, k) for k in (
            "kind", "names", "x", "n_residuals", "residual_unit", "residual_norm", "singular_values",
            "rank", "rank_rtol", "condition_number", "dof", "sigma", "sigma_source", "null_loading",
            "ci_halfwidth", "ci_lower", "ci_upper", "conditional_halfwidth", "pinned", "pinned_rel_ci",
            "null_space", "weakest", "proportional_pairs", "underdetermined", "fd_rel_error",
            "raw_singular_values", "raw_rank", "structural")}
        d["correlation"] = self.correlation
        d["column_cosine"] = self.column_cosine
        d["jacobian_shape"] = None if self.jacobian is None else self.jacobian.shape
        return _jsonable(d)


@dataclass(frozen=True, eq=False)
class IdentifiabilityReport:
    """Local identifiability at ``x`` for the time-domain and/or scalar-RMS residuals."""

    problem: str
    names: tuple
    units: tuple
    x: tuple                          # SI
    rel_step: float                   # central-difference step in ln x
    skip_s: float
    records: tuple                    # record names
    time: ObjectiveIdentifiability | None
    rms: ObjectiveIdentifiability | None
    model_notes: tuple                # plain-words statements of model facts and their check
    comparison: dict                  # time vs rms, when both were computed
    summary: str

    def to_dict(self) -> dict:
        return _jsonable({
            "analysis": "local identifiability, Gauss-Newton / Fisher information in log-parameters",
            "problem": self.problem, "names": self.names, "units": self.units, "x": self.x,
            "rel_step": self.rel_step, "skip_s": self.skip_s, "records": self.records,
            "time": None if self.time is None else self.time.to_dict(),
            "rms": None if self.rms is None else self.rms.to_dict(),
            "model_notes": self.model_notes, "comparison": self.comparison, "summary": self.summary,
        })

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2, allow_nan=True)

    def to_markdown(self) -> str:
        out = [f"# Identifiability of {self.problem} at x", "",
               f"Free parameters: {', '.join(self.names)}; records: {', '.join(self.records)}; "
               f"log-step {self.rel_step:g}; first {self.skip_s:g} s of each record skipped.", "",
               "## Summary", "", self.summary, ""]
        for part in (self.time, self.rms):
            if part is not None:
                out += _objective_markdown(part, self.units)
        if self.model_notes:
            out += ["## Model facts", ""] + [f"- {note}" for note in self.model_notes] + [""]
        if self.comparison:
            c = self.comparison
            out += ["## Time-domain vs scalar RMS", "",
                    f"- rank: {c['rank_time']} vs {c['rank_rms']} of {len(self.names)}",
                    f"- pinned (CI within ±{100 * self.time.pinned_rel_ci:g} %): "
                    f"{c['n_pinned_time']} vs {c['n_pinned_rms']}",
                    f"- unidentifiable ln-combinations: {c['n_unidentifiable_time']} vs {c['n_unidentifiable_rms']}",
                    f"- weakest identifiable singular value of J/sigma (1/sd of the worst-determined "
                    f"identifiable ln-combination): {c['s_weakest_scaled_time']:.3g} vs "
                    f"{c['s_weakest_scaled_rms']:.3g}",
                    f"- CI half-widths with all other parameters known: the RMS ones are a median "
                    f"{c['median_conditional_ratio']:.3g} times wider", "",
                    "| parameter | CI ± time | CI ± rms | ratio | conditional ± time | conditional ± rms | ratio |",
                    "|---|---|---|---|---|---|---|"]
            for n in self.names:
                r = c["per_parameter"][n]
                out.append(f"| {n} | {_pct(r['ci_time'])} | {_pct(r['ci_rms'])} | {_num(r['ci_ratio'])} | "
                           f"{_pct(r['conditional_time'])} | {_pct(r['conditional_rms'])} | "
                           f"{_num(r['conditional_ratio'])} |")
            out.append("")
        return "\n".join(out)


def _pct(v) -> str:
    if v is None or not np.isfinite(v):
        return "unbounded" if v is not None and np.isinf(v) else "n/a"
    return f"{100 * v:.3g} %"


def _num(v) -> str:
    if v is None or not np.isfinite(v):
        return "inf" if v is not None and np.isinf(v) else "n/a"
    return f"{v:.3g}"


def _objective_markdown(o: ObjectiveIdentifiability, units) -> list:
    s_rel = o.singular_values / o.singular_values[0] if o.singular_values[0] > 0 else o.singular_values
    out = [f"## {TITLE[o.kind][0].upper()}{TITLE[o.kind][1:]}", "",
           f"{o.n_residuals} residuals, |r| = {o.residual_norm:.4g} {o.residual_unit}, "
           f"sigma = {o.sigma:.4g} {o.residual_unit} ({o.sigma_source}); rank {o.rank} of {o.n_parameters} "
           f"(s_i > {o.rank_rtol:g} s_max), cond(J) = {o.condition_number:.3g}"
           + ("; **underdetermined**: fewer residuals than parameters" if o.underdetermined else ""), "",
           "Singular values / s_max: " + ", ".join(f"{v:.2e}" for v in s_rel), "",
           "Raw finite-difference Jacobian (no structure imposed): rank "
           f"{o.raw_rank}, singular values / s_max: "
           + ", ".join(f"{v:.2e}" for v in (o.raw_singular_values / o.raw_singular_values[0]
                                            if o.raw_singular_values[0] > 0 else o.raw_singular_values)), "",
           "| parameter | x | 95 % CI | ± | ± if others known | null loading | pinned | FD change, h -> h/2 |",
           "|---|---|---|---|---|---|---|---|"]
    for j, n in enumerate(o.names):
        ci = (f"{o.ci_lower[j]:.4g} – {o.ci_upper[j]:.4g}" if np.isfinite(o.ci_halfwidth[j]) else "unbounded")
        fd = "n/a" if o.fd_rel_error is None else _pct(o.fd_rel_error[j])
        out.append(f"| {n} [{units[j]}] | {o.x[j]:.5g} | {ci} | {_pct(o.ci_halfwidth[j])} | "
                   f"{_pct(o.conditional_halfwidth[j])} | {o.null_loading[j]:.2g} | "
                   f"{'yes' if n in o.pinned else 'no'} | {fd} |")
    note = (" (dominated by the arbitrary null directions: not meaningful when underdetermined)"
            if o.underdetermined else "")
    out += ["", f"Correlation of the estimates{note}:", "", "| | " + " | ".join(o.names) + " |",
            "|---|" + "---|" * o.n_parameters]
    for j, n in enumerate(o.names):
        out.append(f"| {n} | " + " | ".join(f"{v:+.2f}" for v in o.correlation[j]) + " |")
    out.append("")
    if o.null_space:
        out += ["Null space (combinations of ln x that leave the residual unchanged"
                + (f"; {len(o.null_space)} dimensions, the basis is arbitrary" if len(o.null_space) > 1 else "")
                + "):", ""]
        out += [f"- {_direction(d)}" for d in o.null_space]
        out.append("")
    if o.weakest:
        out += [f"Weakest identifiable direction: {_direction(o.weakest)}", ""]
    if o.proportional_pairs:
        out += ["Proportional Jacobian columns (indistinguishable effects):", ""]
        out += [f"- {p['pair'][0]} / {p['pair'][1]}: cosine {p['cosine']:+.6f}, ratio {p['ratio']:.4g}"
                for p in o.proportional_pairs]
        out.append("")
    return out


def _direction(d: dict, min_loading: float = 0.1) -> str:
    parts = [f"{v:+.2f} ln {n}" for n, v in sorted(d["loadings"].items(), key=lambda kv: -abs(kv[1]))
             if abs(v) >= min_loading]
    return " ".join(parts) + f"  (s/s_max = {d['singular_value_rel']:.1e})"


# ----- the computation ------------------------------------------------------------------------
def _check(problem, x, objective, rel_step):
    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {OBJECTIVES}, got {objective!r}")
    if not (0.0 < float(rel_step) <= 0.05):
        raise ValueError(f"rel_step is a step in ln x (1e-3 = 0.1 %); give 0 < rel_step <= 0.05, got {rel_step!r}")
    x = np.asarray(x, dtype=float).reshape(-1)
    if x.size != len(problem.free):
        raise ValueError(f"x has {x.size} values but the problem has {len(problem.free)} free parameters "
                         f"({', '.join(problem.names)})")
    if not np.all(np.isfinite(x)) or np.any(x <= 0):
        bad = [n for n, v in zip(problem.names, x) if not (np.isfinite(v) and v > 0)]
        raise ValueError(f"log-parameters need positive finite values; {bad} are not. Fix such a "
                         "parameter (problem.with_free) or give it a positive value")
    if not problem.records:
        raise ValueError("the problem has no records")
    missing = [r.name for r in problem.records if getattr(r, "seat_acc", None) is None]
    if missing:
        raise ValueError(f"records {missing} have no measured seat_acc; identifiability needs measurements")
    return x


def _jacobians(problem, x, rel_step, skip_s, threads):
    """Residuals at x and their central-difference Jacobians w.r.t. ln x, both objectives, at the
    step h and (as an accuracy check) at h/2: rows x, x e^(+-h e_j), x e^(+-h/2 e_j), one batch."""
    n = x.size
    X = np.repeat(x[None, :], 1 + 4 * n, axis=0)
    for j in range(n):
        X[1 + 2 * j, j] *= np.exp(rel_step)
        X[2 + 2 * j, j] *= np.exp(-rel_step)
        X[1 + 2 * n + 2 * j, j] *= np.exp(0.5 * rel_step)
        X[2 + 2 * n + 2 * j, j] *= np.exp(-0.5 * rel_step)
    sims = problem.simulate(X, outputs=("seat_acc",), threads=threads)
    r_time, J_time, r_rms, J_rms, lengths = [], [], [], [], []
    J_time_half, J_rms_half = [], []
    for sim, rec in zip(sims, problem.records):
        if np.any(sim["_unstable"]):
            raise ValueError(f"record {rec.name!r}: the simulator could not integrate some perturbed points "
                             "stably; move x away from the stability limit or use a smaller rel_step")
        k = int(round(skip_s * rec.fs_hz))
        a = sim["seat_acc"][:, k:]
        meas = np.asarray(rec.seat_acc, dtype=float)[k:]
        if a.shape[1] < 2:
            raise ValueError(f"record {rec.name!r} is shorter than skip_s = {skip_s} s")
        lengths.append(a.shape[1])
        full, half = a[1:1 + 2 * n], a[1 + 2 * n:]
        r_time.append(a[0] - meas)
        J_time.append(((full[0::2] - full[1::2]) / (2 * rel_step)).T)
        J_time_half.append(((half[0::2] - half[1::2]) / rel_step).T)
        rms = np.sqrt(np.mean(a ** 2, axis=1))
        rms_full, rms_half = rms[1:1 + 2 * n], rms[1 + 2 * n:]
        r_rms.append(rms[0] - np.sqrt(np.mean(meas ** 2)))
        J_rms.append((rms_full[0::2] - rms_full[1::2]) / (2 * rel_step))
        J_rms_half.append((rms_half[0::2] - rms_half[1::2]) / rel_step)
    return (np.concatenate(r_time), np.vstack(J_time), np.vstack(J_time_half), np.array(r_rms),
            np.vstack(J_rms), np.vstack(J_rms_half), np.array(lengths))


def _fd_rel_error(J, J_half):
    """Per column |J_h - J_h/2| / |J_h/2| [-]: how much the derivative estimate moves when the step
    is halved (about the error of J_h for a smooth response, an indicator for a non-smooth one)."""
    scale = np.linalg.norm(J_half, axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(scale > 0, np.linalg.norm(J - J_half, axis=0) / scale, 0.0)


def _sign_fix(v):
    j = np.argmax(np.abs(v))
    return v if v[j] >= 0 else -v


def _svd(J):
    """Singular values (n,), zero-padded when M < n, and the full right basis V (n, n)."""
    M, n = J.shape
    if M >= n:
        _, s, Vt = np.linalg.svd(J, full_matrices=False)
    else:
        _, s, Vt = np.linalg.svd(J, full_matrices=True)
        s = np.concatenate([s, np.zeros(n - M)])
    return s, Vt.T


def _numerical_rank(s, rank_rtol):
    return int(np.sum(s > rank_rtol * s[0])) if s[0] > 0 else 0


def _analyse(kind, J_raw, r, names, x, rank_rtol, pinned_rel_ci, sigma_fallback=None, fallback_source="",
             fd_rel_error=None, structural=()):
    M, n = J_raw.shape
    raw_s, _ = _svd(J_raw)
    raw_rank = _numerical_rank(raw_s, rank_rtol)
    J = J_raw
    structure = []
    if structural:
        # Known exact invariances: remove the finite-difference error along them, J <- J (I - Q Q^T).
        Q, _ = np.linalg.qr(np.column_stack([u for _, u in structural]))
        J = J_raw - (J_raw @ Q) @ Q.T
        norm = np.linalg.norm(J_raw, 2)
        structure = [{"label": label, "loadings": dict(zip(names, map(float, u))),
                      "raw_residual_rel": float(np.linalg.norm(J_raw @ u) / norm) if norm > 0 else 0.0}
                     for label, u in structural]
    s, V = _svd(J)
    s_max = s[0]
    rank = _numerical_rank(s, rank_rtol)
    cond = float(s[0] / s[-1]) if s[-1] > 0 else float("inf")
    dof = M - rank
    if dof > 0:
        sigma, source = float(np.sqrt(r @ r / dof)), f"residual, {dof} degrees of freedom"
        quantile = float(stats.t.ppf(0.5 + CI_LEVEL / 2, dof))
    elif sigma_fallback is not None and np.isfinite(sigma_fallback):
        sigma, source = float(sigma_fallback), fallback_source
        quantile = float(stats.norm.ppf(0.5 + CI_LEVEL / 2))
    else:
        sigma, source = float("nan"), "unknown: no residual degrees of freedom"
        quantile = float(stats.norm.ppf(0.5 + CI_LEVEL / 2))
    V_id, s_id, V_null = V[:, :rank], s[:rank], V[:, rank:]
    covariance = sigma ** 2 * (V_id / s_id ** 2) @ V_id.T
    null_loading = np.linalg.norm(V_null, axis=1) if V_null.size else np.zeros(n)
    identifiable = null_loading < NULL_LOADING_TOL
    with np.errstate(invalid="ignore"):
        half = np.where(identifiable, quantile * np.sqrt(np.maximum(np.diag(covariance), 0.0)), np.inf)
        col_norm = np.linalg.norm(J, axis=0)
        conditional = np.where(col_norm > 0, quantile * sigma / np.where(col_norm > 0, col_norm, 1.0), np.inf)
        raw_norm = np.linalg.norm(J_raw, axis=0)
        # Estimate correlation with every direction kept (null ones floored, so they dominate the
        # parameters they touch: a series-only pair shows as -1).
        s_floor = np.maximum(s, 1e-12 * s_max if s_max > 0 else 1.0)
        cov_full = (V / s_floor ** 2) @ V.T
        d = np.sqrt(np.diag(cov_full))
        correlation = cov_full / np.outer(d, d)
        # Column cosines from the raw finite differences: the numerical evidence, model facts aside.
        unit_cols = J_raw / np.where(raw_norm > 0, raw_norm, np.nan)
        cosine = unit_cols.T @ unit_cols
    x = np.asarray(x, dtype=float)
    ci_lower, ci_upper = x * np.exp(-half), x * np.exp(half)
    pinned = tuple(nm for nm, h in zip(names, half) if h < pinned_rel_ci)
    null_space = tuple({"loadings": dict(zip(names, map(float, _sign_fix(V[:, i])))),
                        "singular_value_rel": float(s[i] / s_max) if s_max > 0 else 0.0}
                       for i in range(rank, n))
    weakest = ({"loadings": dict(zip(names, map(float, _sign_fix(V[:, rank - 1])))),
                "singular_value_rel": float(s[rank - 1] / s_max)} if rank > 0 else None)
    pairs = []
    for i in range(n):
        for j in range(i + 1, n):
            if np.isfinite(cosine[i, j]) and abs(cosine[i, j]) > PAIR_COSINE:
                pairs.append({"pair": (names[i], names[j]), "cosine": float(cosine[i, j]),
                              "ratio": float(J_raw[:, i] @ J_raw[:, j] / (J_raw[:, j] @ J_raw[:, j]))})
    return ObjectiveIdentifiability(
        kind=kind, names=tuple(names), x=tuple(map(float, x)), n_residuals=M, residual_unit=UNIT[kind],
        residual_norm=float(np.linalg.norm(r)), singular_values=s, rank=rank, rank_rtol=rank_rtol,
        condition_number=cond, dof=dof, sigma=sigma, sigma_source=source, covariance=covariance,
        correlation=correlation, column_cosine=cosine, null_loading=null_loading, ci_halfwidth=half,
        ci_lower=ci_lower, ci_upper=ci_upper, conditional_halfwidth=conditional, pinned=pinned,
        pinned_rel_ci=pinned_rel_ci, null_space=null_space, weakest=weakest,
        proportional_pairs=tuple(pairs), underdetermined=M < n, fd_rel_error=fd_rel_error,
        raw_singular_values=raw_s, raw_rank=raw_rank, structural=tuple(structure), jacobian=J_raw)


def known_null_directions(names, x) -> tuple:
    """Exact invariances of the seat model among the free ``names`` at ``x``, as unit vectors in
    ln x: the series bushings (d ln K_b1 : d ln K_b2 = K_b1 : -K_b2, when both are free) and the
    scale (all ones, when all nine parameters are free). ((label, u), ...)"""
    names = tuple(names)
    values = dict(zip(names, np.asarray(x, dtype=float)))
    out = []
    if "K_b1" in values and "K_b2" in values:
        u = np.zeros(len(names))
        u[names.index("K_b1")], u[names.index("K_b2")] = values["K_b1"], -values["K_b2"]
        out.append(("series bushings", u / np.linalg.norm(u)))
    if set(seat.PARAMETER_NAMES) <= set(names):
        out.append(("scale invariance", np.ones(len(names)) / np.sqrt(len(names))))
    return tuple(out)


def _model_notes(names, x, parts, imposed: bool) -> list:
    """Plain-words model facts, each with its check on the raw finite-difference Jacobian."""
    notes = []
    values = dict(zip(names, x))
    how = ("imposed on the Jacobian before the rank and CIs (impose_structure=True)" if imposed else
           "not imposed (impose_structure=False): rank and CIs are from the raw finite differences")
    for label, u in known_null_directions(names, x):
        checks = []
        for part in parts:
            raw = part.jacobian
            resid = np.linalg.norm(raw @ u) / np.linalg.norm(raw, 2)
            text = f"{part.kind}: |J u| / |J| = {resid:.1e}"
            if label == "series bushings":
                i, j = part.names.index("K_b1"), part.names.index("K_b2")
                Ji, Jj = raw[:, i], raw[:, j]
                ratio = float(Ji @ Jj / (Jj @ Jj)) if Jj @ Jj > 0 else float("nan")
                cos = part.column_cosine[i, j]
                detected = bool(np.isfinite(cos) and abs(cos) > PAIR_COSINE)
                corr = ("n/a (underdetermined)" if part.underdetermined
                        else f"{part.correlation[i, j]:+.4f}")
                text += (f", column cosine {cos:+.7f}, column ratio {ratio:.4g}, estimate correlation {corr} "
                         f"({'detected' if detected else 'NOT detected'} as a series-only pair)")
            else:
                text += (" (the invariance is exact; a value well above the finite-difference error means the "
                         "column-wise differences are not additive at this step: the response is not smooth "
                         "in the parameters there, e.g. friction)") if resid > 1e-4 else ""
            checks.append(text)
        if label == "series bushings":
            fact = ("K_b1 and K_b2 enter the model only through their series stiffness K_b = K_b1 K_b2 / "
                    "(K_b1 + K_b2): d r/d ln K_b1 = (K_b2/K_b1) d r/d ln K_b2 exactly "
                    f"(K_b2/K_b1 = {values['K_b2'] / values['K_b1']:.4g}), so only K_b = "
                    f"{seat.series_stiffness(values['K_b1'], values['K_b2']):.5g} N/m can be identified and "
                    "the direction u: d ln K_b1 : d ln K_b2 = K_b1 : -K_b2 is free. Identify K_b (fix one "
                    "bushing, or both in a fixed ratio) instead.")
        else:
            fact = ("Scale invariance: multiplying m, all stiffnesses, all dampings and F_0 by one factor "
                    "leaves the seat acceleration unchanged, so with all nine parameters free the direction "
                    "u = (1, ..., 1) in ln x is unidentifiable; fix the mass.")
        notes.append(f"{fact} Raw finite differences: {'; '.join(checks)}. This direction is {how}.")
    return notes


def _comparison(time, rms) -> dict:
    def weakest_scaled(o):
        # 1/sd of the worst-determined identifiable ln-combination; 0 if nothing is identifiable
        if o.rank == 0:
            return 0.0
        return float(o.singular_values[o.rank - 1] / o.sigma) if o.sigma > 0 else float("nan")

    per = {}
    for j, n in enumerate(time.names):
        ct, cr = float(time.ci_halfwidth[j]), float(rms.ci_halfwidth[j])
        kt, kr = float(time.conditional_halfwidth[j]), float(rms.conditional_halfwidth[j])
        with np.errstate(invalid="ignore", divide="ignore"):
            per[n] = {"ci_time": ct, "ci_rms": cr, "ci_ratio": float(np.divide(cr, ct)),
                      "conditional_time": kt, "conditional_rms": kr,
                      "conditional_ratio": float(np.divide(kr, kt))}
    ratios = np.array([v["conditional_ratio"] for v in per.values()])
    return {"rank_time": time.rank, "rank_rms": rms.rank, "n_pinned_time": len(time.pinned),
            "n_pinned_rms": len(rms.pinned), "s_weakest_scaled_time": weakest_scaled(time),
            "s_weakest_scaled_rms": weakest_scaled(rms),
            "n_unidentifiable_time": time.n_parameters - time.rank,
            "n_unidentifiable_rms": rms.n_parameters - rms.rank,
            "median_conditional_ratio": float(np.nanmedian(ratios)) if np.any(np.isfinite(ratios)) else float("nan"),
            "per_parameter": per}


def _summary(names, time, rms, notes, comparison) -> str:
    lines = []
    for o in (time, rms):
        if o is None:
            continue
        head = (f"{TITLE[o.kind][0].upper()}{TITLE[o.kind][1:]}: rank {o.rank} of {o.n_parameters}, cond(J) = "
                f"{o.condition_number:.2g}.")
        if o.underdetermined:
            head += (f" Underdetermined: {o.n_residuals} residuals for {o.n_parameters} parameters, so "
                     f"rank <= {o.n_residuals} and at least {o.n_parameters - o.n_residuals} combinations "
                     "cannot be identified from it at all.")
        elif o.rank < o.n_parameters:
            head += f" {o.n_parameters - o.rank} combination(s) cannot be identified."
        if o.structural and o.raw_rank != o.rank:
            head += (f" (The raw finite differences have rank {o.raw_rank}: imposing the model's exact "
                     f"invariance(s) - {', '.join(d['label'] for d in o.structural)} - lowers it.)")
        lines.append(head)
        if o.pinned:
            lines.append("  Pinned (95 % CI within ±{:g} %): ".format(100 * o.pinned_rel_ci)
                         + ", ".join(f"{n} ±{100 * o.ci_halfwidth[o.names.index(n)]:.2g} %" for n in o.pinned)
                         + ".")
        else:
            lines.append("  No parameter is pinned (95 % CI within ±{:g} %).".format(100 * o.pinned_rel_ci))
        loose = [n for n in o.names if n not in o.pinned]
        if loose:
            lines.append("  Not pinned: " + ", ".join(
                f"{n} ({'unbounded' if not np.isfinite(o.ci_halfwidth[o.names.index(n)]) else '±%.2g %%' % (100 * o.ci_halfwidth[o.names.index(n)])})"
                for n in loose) + ".")
        if o.fd_rel_error is not None and np.max(o.fd_rel_error) > FD_WARN:
            worst = np.argsort(-o.fd_rel_error)[:2]
            lines.append("  Finite differences: halving the step moves the Jacobian columns by up to "
                         + ", ".join(f"{100 * o.fd_rel_error[k]:.2g} % ({o.names[k]})" for k in worst)
                         + ": the response is not smooth in the parameters at this scale (friction); "
                         "read the CIs as rough.")
        if len(o.null_space) > 1:
            lines.append(f"  The null space has {len(o.null_space)} dimensions (any basis of it is as good; one "
                         "follows).")
        for d in o.null_space[:4]:
            lines.append("  Trades off (null space): " + _direction(d))
        if len(o.null_space) > 4:
            lines.append(f"  ... and {len(o.null_space) - 4} more null directions.")
    if comparison:
        c = comparison
        lines.append(f"The scalar RMS objective pins down far less than the time series: rank {c['rank_rms']} vs "
                     f"{c['rank_time']}, {c['n_pinned_rms']} vs {c['n_pinned_time']} parameters pinned; even with "
                     f"all others known its CIs are a median {c['median_conditional_ratio']:.3g} times wider.")
    lines += notes
    return "\n".join(lines)


def identifiability_report(problem, x, *, objective: str = "both", rel_step: float = 1e-3,
                           skip_s: float = 1.0, rank_rtol: float = RANK_RTOL, pinned_rel_ci: float = 0.10,
                           impose_structure: bool = True, threads: int | None = None) -> IdentifiabilityReport:
    """Local identifiability of ``problem``'s free parameters at ``x`` (SI, problem.names order).

    objective: "time" (every seat-acceleration sample), "rms" (Eq. 5's RMS_sim - RMS_test per record)
    or "both" (and a comparison). rel_step: central-difference step in ln x. skip_s: seconds dropped
    at the start of each record (start-up transient) [s]. rank_rtol: singular values below
    rank_rtol * s_max count as zero. pinned_rel_ci: a parameter is pinned when its 95 % CI
    half-width in ln x (about the relative half-width) is below this. impose_structure: remove the
    finite-difference error along the model's exact invariances (``known_null_directions``) before
    the rank and CIs, so that friction's non-smoothness cannot make an exactly unidentifiable
    direction look determined; the raw Jacobian's own evidence is reported either way.
    """
    x = _check(problem, x, objective, rel_step)
    names = problem.names
    r_time, J_time, J_time_half, r_rms, J_rms, J_rms_half, lengths = _jacobians(problem, x, rel_step, skip_s,
                                                                                 threads)
    structural = known_null_directions(names, x) if impose_structure else ()
    time = rms = None
    if objective in ("both", "time"):
        time = _analyse("time", J_time, r_time, names, x, rank_rtol, pinned_rel_ci,
                        fd_rel_error=_fd_rel_error(J_time, J_time_half), structural=structural)
    if objective in ("both", "rms"):
        fallback = time.sigma / np.sqrt(lengths.mean()) if time is not None else None
        rms = _analyse("rms", J_rms, r_rms, names, x, rank_rtol, pinned_rel_ci, fallback,
                       "sigma_time / sqrt(samples per record): standard error of an RMS value under white "
                       "measurement noise", fd_rel_error=_fd_rel_error(J_rms, J_rms_half), structural=structural)
    parts = [p for p in (time, rms) if p is not None]
    notes = _model_notes(names, x, parts, bool(structural))
    comparison = _comparison(time, rms) if time is not None and rms is not None else {}
    return IdentifiabilityReport(
        problem=problem.name, names=names, units=tuple(p.unit for p in problem.free), x=tuple(map(float, x)),
        rel_step=float(rel_step), skip_s=float(skip_s), records=tuple(r.name for r in problem.records),
        time=time, rms=rms, model_notes=tuple(notes), comparison=comparison,
        summary=_summary(names, time, rms, notes, comparison))
