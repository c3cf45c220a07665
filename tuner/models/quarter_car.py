"""The two-degree-of-freedom quarter car of paper 003 with its damping schemes, written once.

Coordinates from the static equilibrium (gravity drops out):

    z_s, v_s   body (sprung mass) displacement [m] and velocity [m/s], up positive
    z_u, v_u   wheel (unsprung mass) displacement [m] and velocity [m/s]
    u, u'      road elevation under the tyre [m] and its time derivative [m/s]
    z = z_s - z_u            workspace (suspension deflection) [m], > 0 in extension (rebound)
    z' = v_s - v_u           relative velocity [m/s], > 0 in rebound, < 0 in compression (003's words)

    m_s z_s'' = -k_s z - F_d
    m_u z_u'' =  k_s z + F_d + F_t,      F_t = k_t (u - z_u) + c_t (u' - v_u)   (dynamic tyre load [N])

The damper force F_d [N] (positive in rebound) is a sum of 003's schemes, each scaled by the body's
critical damping c_crit = 2 sqrt(k_s m_s) [N s/m] (003's program: ``damper := cheta * 3920``):

    F_d = c_crit [ zeta_v(z') + zeta_d(z) + b |z| + B z'^2 ] z'  +  c_crit F_sky
    zeta_v = zeta_rebound if z' > 0 else zeta_compression     (003 ch. V, asymmetric damping)
    zeta_d = zeta_disp_rebound if z > 0 else zeta_disp_compression
                                       (003 ch. V, damping switched by the sign of the displacement)
    b |z|  : damping ratio growing with the deflection, b [1/m]. 003's Eq. 18 (a damper whose
             "end zone fluid flow area is narrow") is illegible in our copy of the seed; b|z| is OUR
             reading of it, kept as a separate term so that it can be switched off (b = 0).
    B z'^2 : cubic damping F = c_crit B z'^3, B [s^2/m^2] (003's program: ``cheta := c_cubic*vz*vz``).
    F_sky  : skyhook semi-active damper (003 ch. VI, body-velocity feedback): the damper produces the
             part of the skyhook force -c_crit zeta_sky v_s that it can, i.e. when v_s z' > 0 the ratio
             zeta_sky v_s / z' clipped to [0, zeta_max], else nothing (003: clip at 2):
             F_sky = [v_s z' > 0] sign(z') min(zeta_sky |v_s|, zeta_max |z'|)  [m/s]

A plain linear damper is zeta_rebound = zeta_compression = zeta and all else 0. 003's passenger-car
defaults: m_s = 240 kg, m_u = 36 kg, k_s = 16 kN/m, k_t = 160 kN/m, no tyre damping, zeta = 0.3
(c = 1176 N s/m, 003's reference case).

``quarter_car_rhs`` is the single definition of these equations. It uses only arithmetic, ``abs``,
``min`` and one injected step function, so the same function is compiled by numba for the batched
simulator, evaluated on floats for the scipy reference, and probed with unit states to get the exact
linear state-space model (``linear_state_space``) when the damping is linear.

Integration (``simulate_quarter_car``): ``MODEL`` below declares the car to the one simulation core
(``tuner.simulation``): classical RK4 at a fixed step h = 1/(fs n_sub) with the road evaluated exactly
at every stage time (the caller's road object is sampled on the half-step grid, input mode "stages"),
so the road's own accuracy is the only input error; chunks of sets spread over cores with numba's
prange; a running step-ratio check (the damper's tangent damping changes with its state).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numba as nb
import numpy as np

from ..simulation import Model, Response, simulate, substeps
from ..simulation.reduce import time_rms
from ..units import STANDARD_GRAVITY_M_S2

# ---------------------------------------------------------------------------------------------
# parameters
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class QuarterCarParameter:
    name: str
    unit: str
    default: float  # SI
    description: str


QUARTER_CAR_PARAMETERS: tuple[QuarterCarParameter, ...] = (
    QuarterCarParameter("m_s", "kg", 240.0, "sprung (body) mass of one corner (003)"),
    QuarterCarParameter("m_u", "kg", 36.0, "unsprung (wheel) mass (003)"),
    QuarterCarParameter("k_s", "N/m", 16e3, "suspension spring (003)"),
    QuarterCarParameter("k_t", "N/m", 160e3, "tyre radial stiffness (003)"),
    QuarterCarParameter("c_t", "N s/m", 0.0, "tyre damping (003: none)"),
    QuarterCarParameter("zeta_rebound", "-", 0.3, "damping ratio when z' > 0 (rebound), of c_crit"),
    QuarterCarParameter("zeta_compression", "-", 0.3, "damping ratio when z' < 0 (compression)"),
    QuarterCarParameter("zeta_disp_rebound", "-", 0.0, "damping ratio added when z > 0 (extended)"),
    QuarterCarParameter("zeta_disp_compression", "-", 0.0, "damping ratio added when z < 0 (compressed)"),
    QuarterCarParameter("b_disp", "1/m", 0.0, "damping ratio per metre of |z| (our reading of 003 Eq. 18)"),
    QuarterCarParameter("B_cubic", "s^2/m^2", 0.0, "cubic damping: F = c_crit B z'^3 (003 Eq. 19)"),
    QuarterCarParameter("zeta_sky", "-", 0.0, "skyhook damping ratio, semi-active (003 ch. VI)"),
    QuarterCarParameter("zeta_max", "-", 2.0, "largest damping ratio the semi-active damper reaches (003: 2)"),
)
PARAMETER_NAMES: tuple[str, ...] = tuple(p.name for p in QUARTER_CAR_PARAMETERS)
PARAMETERS_BY_NAME = {p.name: p for p in QUARTER_CAR_PARAMETERS}
DEFAULTS: dict[str, float] = {p.name: p.default for p in QUARTER_CAR_PARAMETERS}
LINEAR_ZERO = ("zeta_disp_rebound", "zeta_disp_compression", "b_disp", "B_cubic", "zeta_sky")

OUTPUTS: dict[str, str] = {
    "body_acc": "m/s^2",  # z_s''
    "workspace": "m",  # z = z_s - z_u
    "tyre_force": "N",  # F_t, dynamic tyre load (static load excluded), > 0 compresses the tyre
    "damper_force": "N",  # F_d, > 0 in rebound
    "body_vel": "m/s",
    "rel_vel": "m/s",  # z'
    "body_disp": "m",
    "wheel_disp": "m",
    "wheel_acc": "m/s^2",
    "body_jerk": "m/s^3",  # derivative of body_acc, central differences at the output rate
}
_KERNEL_OUTPUTS = tuple(k for k in OUTPUTS if k != "body_jerk")

G_M_S2 = STANDARD_GRAVITY_M_S2


def parameter_matrix(values: dict | None = None, **overrides) -> np.ndarray:
    """One parameter set (1, 13) in PARAMETER_NAMES order: defaults plus overrides (SI units).

    ``zeta=`` sets zeta_rebound and zeta_compression together.
    """
    merged = dict(DEFAULTS)
    for source in (values or {}), overrides:
        for name, value in source.items():
            if name == "zeta":
                merged["zeta_rebound"] = merged["zeta_compression"] = float(value)
                continue
            if name not in PARAMETERS_BY_NAME:
                raise ValueError(f"unknown quarter-car parameter {name!r}; known: zeta, {', '.join(PARAMETER_NAMES)}")
            merged[name] = float(value)
    return np.array([[merged[n] for n in PARAMETER_NAMES]])


def column(name: str) -> int:
    """Column of parameter ``name`` in a parameter matrix."""
    try:
        return PARAMETER_NAMES.index(name)
    except ValueError:
        raise ValueError(f"unknown quarter-car parameter {name!r}; known: {', '.join(PARAMETER_NAMES)}") from None


def critical_damping(params) -> np.ndarray:
    """c_crit = 2 sqrt(k_s m_s) [N s/m] per set (003: 3920 N s/m; 2 sqrt(16000 x 240) = 3919.2)."""
    p = np.atleast_2d(np.asarray(params, dtype=float))
    return 2.0 * np.sqrt(p[:, column("k_s")] * p[:, column("m_s")])


def derived_coefficients(params) -> np.ndarray:
    """(N, 13) parameters -> (N, 14) kernel coefficients:
    (1/m_s, 1/m_u, k_s, k_t, c_t, c_crit, zeta_r, zeta_c, zeta_dr, zeta_dc, b, B, zeta_sky, zeta_max)."""
    p = np.atleast_2d(np.asarray(params, dtype=float))
    if p.shape[1] != len(PARAMETER_NAMES):
        raise ValueError(
            f"quarter-car params must have {len(PARAMETER_NAMES)} columns "
            f"({', '.join(PARAMETER_NAMES)}), got shape {p.shape}"
        )
    m_s, m_u, k_s, k_t, c_t = p[:, 0], p[:, 1], p[:, 2], p[:, 3], p[:, 4]
    return np.column_stack([1.0 / m_s, 1.0 / m_u, k_s, k_t, c_t, 2.0 * np.sqrt(k_s * m_s), p[:, 5:]])


# ---------------------------------------------------------------------------------------------
# the equations, once
# ---------------------------------------------------------------------------------------------


def quarter_car_rhs(
    zs,
    vs,
    zu,
    vu,
    road_z,
    road_v,
    inv_ms,
    inv_mu,
    k_s,
    k_t,
    c_t,
    c_crit,
    zeta_r,
    zeta_c,
    zeta_dr,
    zeta_dc,
    b_disp,
    b_cubic,
    zeta_sky,
    zeta_max,
    positive,
):
    """The quarter car in state form.

    Returns (dz_s, dv_s, dz_u, dv_u, F_d, F_t, c_tangent): the four derivatives [m/s, m/s^2, m/s,
    m/s^2], the damper force and the dynamic tyre load [N], and the damper's tangent damping
    dF_d/dz' [N s/m] (for the step-size check). ``positive(x)`` is 1 for x > 0 else 0.
    """
    z = zs - zu
    zd = vs - vu
    zeta = zeta_c + (zeta_r - zeta_c) * positive(zd) + zeta_dc + (zeta_dr - zeta_dc) * positive(z) + b_disp * abs(z)
    cubic = b_cubic * zd * zd
    sky = positive(vs * zd) * min(zeta_sky * abs(vs), zeta_max * abs(zd)) * (2.0 * positive(zd) - 1.0)
    f_d = c_crit * ((zeta + cubic) * zd + sky)
    f_t = k_t * (road_z - zu) + c_t * (road_v - vu)
    acc_s = (-k_s * z - f_d) * inv_ms
    acc_u = (k_s * z + f_d + f_t) * inv_mu
    c_tangent = c_crit * (zeta + 3.0 * cubic + positive(vs * zd) * zeta_max)
    return vs, acc_s, vu, acc_u, f_d, f_t, c_tangent


def _positive_py(x):
    return 1.0 if x > 0.0 else 0.0


def rhs_python(state, road_z, road_v, coef):
    """``quarter_car_rhs`` on Python floats for one set (``coef`` one row of derived_coefficients)."""
    return quarter_car_rhs(state[0], state[1], state[2], state[3], road_z, road_v, *map(float, coef), _positive_py)


def linear_state_space(params_row):
    """Exact (A, B, C, D) of a quarter car with LINEAR damping, derived from ``quarter_car_rhs``.

    States x = [z_s, v_s, z_u, v_u]; inputs [u, u'] (road elevation [m], road velocity [m/s]);
    outputs in the order of ``LINEAR_OUTPUTS``. Because the equations are linear in (x, u) when the
    damping is linear, evaluating them at unit vectors gives A, B, C, D exactly.
    Raises ValueError for nonlinear damping (asymmetric, displacement-dependent, cubic, skyhook).
    """
    row = np.asarray(params_row, dtype=float).reshape(-1)
    p = dict(zip(PARAMETER_NAMES, row))
    if p["zeta_rebound"] != p["zeta_compression"] or any(p[k] != 0.0 for k in LINEAR_ZERO):
        raise ValueError(
            "linear_state_space needs linear damping: zeta_rebound == zeta_compression and "
            f"{', '.join(LINEAR_ZERO)} all 0; simulate nonlinear damping with simulate_quarter_car"
        )
    coef = derived_coefficients(row[None])[0]

    def evaluate(x, u):
        d = rhs_python(x, u[0], u[1], coef)
        zs, vs, zu, vu = x
        outs = (d[1], zs - zu, d[5], d[4], vs, vs - vu, zs, zu, d[3])
        return np.array(d[:4]), np.array(outs)

    A = np.zeros((4, 4))
    B = np.zeros((4, 2))
    C = np.zeros((len(LINEAR_OUTPUTS), 4))
    D = np.zeros((len(LINEAR_OUTPUTS), 2))
    for i in range(4):
        e = np.zeros(4)
        e[i] = 1.0
        A[:, i], C[:, i] = evaluate(e, (0.0, 0.0))
    for i in range(2):
        e = np.zeros(2)
        e[i] = 1.0
        B[:, i], D[:, i] = evaluate(np.zeros(4), e)
    return A, B, C, D


LINEAR_OUTPUTS = (
    "body_acc",
    "workspace",
    "tyre_force",
    "damper_force",
    "body_vel",
    "rel_vel",
    "body_disp",
    "wheel_disp",
    "wheel_acc",
)


def frequency_response(params_row, f_hz, output: str = "body_acc") -> np.ndarray:
    """Complex response of ``output`` to unit road ELEVATION at f_hz [output unit per m] (linear damping).

    Divide by i 2 pi f for the response to unit road velocity (003's Figures 5-6)."""
    A, B, C, D = linear_state_space(params_row)
    k = LINEAR_OUTPUTS.index(output)
    w = 2.0 * np.pi * np.atleast_1d(np.asarray(f_hz, dtype=float))
    out = np.empty(w.size, dtype=complex)
    for i, wi in enumerate(w):
        bu = B[:, 0] + 1j * wi * B[:, 1]
        x = np.linalg.solve(1j * wi * np.eye(4) - A, bu)
        out[i] = C[k] @ x + D[k, 0] + 1j * wi * D[k, 1]
    return out


def natural_frequencies(params_row) -> list[tuple[float, float]]:
    """Damped modes (natural frequency [Hz], damping ratio [-]) of the linear quarter car: body, wheel hop."""
    A = linear_state_space(params_row)[0]
    lam = np.linalg.eigvals(A)
    lam = lam[lam.imag > 0]
    return sorted((float(abs(l) / (2 * np.pi)), float(-l.real / abs(l))) for l in lam)


# ---------------------------------------------------------------------------------------------
# roads as time histories at the tyre
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class HarmonicRoad:
    """A ``tuner.roads.HarmonicProfile`` (003's saw-tooth series, multi-sine rough road, a sine) driven
    at ``speed_m_s``: exact elevation [m] and velocity [m/s] at any time; tyre at x = start + v t - behind."""

    profile: object
    speed_m_s: float
    start_m: float = 0.0
    behind_m: float = 0.0

    def sample(self, t):
        x = self.start_m + self.speed_m_s * np.asarray(t, dtype=float) - self.behind_m
        return (self.profile.elevation(x), self.profile.elevation(x, derivative=1, speed_m_s=self.speed_m_s))

    @property
    def name(self) -> str:
        return f"{getattr(self.profile, 'name', 'harmonic')} at {self.speed_m_s * 3.6:g} km/h"


@dataclass(frozen=True)
class ProfileRoad:
    """Any profile with ``elevation(x)`` (exact saw-tooth, cosine bump, cleat) driven at ``speed_m_s``.

    The velocity is a central difference over ``dx_m`` [m] (a step becomes a ramp dx_m long); it only
    enters through tyre damping c_t."""

    profile: object
    speed_m_s: float
    start_m: float = 0.0
    behind_m: float = 0.0
    dx_m: float = 1e-3

    def sample(self, t):
        x = self.start_m + self.speed_m_s * np.asarray(t, dtype=float) - self.behind_m
        z = self.profile.elevation(x)
        dz = (self.profile.elevation(x + 0.5 * self.dx_m) - self.profile.elevation(x - 0.5 * self.dx_m)) / self.dx_m
        return z, dz * self.speed_m_s

    @property
    def name(self) -> str:
        return f"{getattr(self.profile, 'name', 'profile')} at {self.speed_m_s * 3.6:g} km/h"


@dataclass(frozen=True)
class SampledRoad:
    """Uniform samples of the road at the tyre: elevation z [m] at t_k = k / fs_hz.

    Between samples z is linear. Without ``velocity`` the velocity is that of the linear pieces
    (piecewise constant: exact for a white-noise road velocity held over each sample); with
    ``velocity`` [m/s] given it is interpolated linearly too. Beyond the last sample the road holds.
    """

    z: np.ndarray
    fs_hz: float
    velocity: np.ndarray | None = None
    name: str = "sampled road"

    def sample(self, t):
        t = np.asarray(t, dtype=float)
        grid = np.arange(self.z.size) / self.fs_hz
        z = np.interp(t, grid, self.z)
        if self.velocity is not None:
            return z, np.interp(t, grid, self.velocity)
        slope = np.append(np.diff(self.z) * self.fs_hz, 0.0)
        k = np.clip(np.floor(t * self.fs_hz + 1e-9).astype(np.int64), 0, self.z.size - 1)
        return z, slope[k]

    @property
    def duration_s(self) -> float:
        return (self.z.size - 1) / self.fs_hz


def white_noise_velocity_road(
    intensity_m2_s: float, duration_s: float, hold_hz: float, rng: np.random.Generator
) -> SampledRoad:
    """Road whose VELOCITY is white noise of two-sided intensity q [m^2/s] (E[u'(t) u'(s)] = q delta(t-s),
    one-sided PSD 2q [m^2/s^2/Hz]), realised as Gaussian samples of variance q hold_hz held constant for
    1/hold_hz s (Karnopp's road of 003 ch. III, there with a 5 ms hold). The elevation is its exact
    integral, u(0) = 0."""
    n = int(round(duration_s * hold_hz))
    w = rng.standard_normal(n) * math.sqrt(intensity_m2_s * hold_hz)
    z = np.concatenate([[0.0], np.cumsum(w) / hold_hz])
    return SampledRoad(z, float(hold_hz), None, f"white-noise road velocity, q={intensity_m2_s:.3g} m^2/s")


def periodic_road_input(road, upsample: int = 1, delay_s: float = 0.0) -> SampledRoad:
    """A ``tuner.roads.PeriodicRoad`` (ISO 8608) on a grid ``upsample`` times finer than its own,
    band-limited exactly (zero-padded spectrum), with its exact spectral velocity; optionally delayed
    by ``delay_s`` [s] (a rear wheel). Covers one period plus one sample (periodic wrap)."""
    m = int(upsample)
    if m < 1:
        raise ValueError(f"upsample must be a positive integer, got {upsample}")
    n_fine = road.n_samples * m
    z = np.fft.irfft(road.spectrum(0, delay_s), n_fine) * m
    v = np.fft.irfft(road.spectrum(1, delay_s), n_fine) * m
    z = np.append(z, z[0])
    v = np.append(v, v[0])
    return SampledRoad(z, road.fs_hz * m, v, road.description or "periodic road")


def iso8608_road(
    letter_or_gd, speed_m_s: float, duration_s: float, fs_hz: float, rng: np.random.Generator, upsample: int = 1, **kw
):
    """An ISO 8608 random road (class letter or Gd(n0) [m^3]) at the tyre as (PeriodicRoad, SampledRoad)."""
    from ..roads.iso8608 import class_mean, road_time_history

    gd = class_mean(letter_or_gd) if isinstance(letter_or_gd, str) else float(letter_or_gd)
    road = road_time_history(gd, speed_m_s, duration_s, fs_hz, rng, **kw)
    return road, periodic_road_input(road, upsample)


# ---------------------------------------------------------------------------------------------
# batched simulator
# ---------------------------------------------------------------------------------------------

# Largest RK4 step [s]: 0.5 ms. The wheel-hop rate of 003's car is sqrt(176e3/36) = 70 1/s and the
# damper adds c_crit zeta / m_u = 109 zeta 1/s, so h |lambda| stays below 0.25 up to zeta = 4; the
# Lyapunov and DOP853 checks (tests/test_quarter_car.py) bound the error at this step.
MAX_STEP_S = 5e-4
QuarterCarResponse = Response
_positive = nb.njit(inline="always")(_positive_py)
_rhs = nb.njit(inline="always")(quarter_car_rhs)


@nb.njit(inline="always")
def kernel_rhs(states, inputs, coef, constants):
    """The four derivatives and the running rate estimate [1/s]: wheel hop plus the damper's and the
    tyre's tangent damping over the wheel mass (the fastest mode; it changes with the damper state)."""
    zs, vs, zu, vu = states
    road_z, road_v = inputs
    (
        inv_ms,
        inv_mu,
        k_s,
        k_t,
        c_t,
        c_crit,
        zeta_r,
        zeta_c,
        zeta_dr,
        zeta_dc,
        b_disp,
        b_cubic,
        zeta_sky,
        zeta_max,
        hop_rate,
    ) = coef
    dzs, dvs, dzu, dvu, _, _, c_tangent = _rhs(
        zs,
        vs,
        zu,
        vu,
        road_z,
        road_v,
        inv_ms,
        inv_mu,
        k_s,
        k_t,
        c_t,
        c_crit,
        zeta_r,
        zeta_c,
        zeta_dr,
        zeta_dc,
        b_disp,
        b_cubic,
        zeta_sky,
        zeta_max,
        _positive,
    )
    return dzs, dvs, dzu, dvu, hop_rate + (c_tangent + c_t) * inv_mu


@nb.njit(inline="always")
def kernel_outputs(states, inputs, coef, constants):
    """The outputs of ``_KERNEL_OUTPUTS`` in order."""
    zs, vs, zu, vu = states
    road_z, road_v = inputs
    inv_ms, inv_mu, k_s, k_t, c_t, c_crit, zeta_r, zeta_c, zeta_dr, zeta_dc, b_disp, b_cubic, zeta_sky, zeta_max, _ = (
        coef
    )
    _, a_s, _, a_u, f_d, f_t, _ = _rhs(
        zs,
        vs,
        zu,
        vu,
        road_z,
        road_v,
        inv_ms,
        inv_mu,
        k_s,
        k_t,
        c_t,
        c_crit,
        zeta_r,
        zeta_c,
        zeta_dr,
        zeta_dc,
        b_disp,
        b_cubic,
        zeta_sky,
        zeta_max,
        _positive,
    )
    return a_s, zs - zu, f_t, f_d, vs, vs - vu, zs, zu, a_u


def kernel_coefficients(params) -> np.ndarray:
    """(N, 13) parameters -> (N, 15): ``derived_coefficients`` and the wheel-hop rate sqrt((k_s + k_t)/m_u)."""
    c = derived_coefficients(params)
    return np.column_stack([c, np.sqrt((c[:, 2] + c[:, 3]) * c[:, 1])])


def _invalid(coef):
    return ~np.all(np.isfinite(coef), axis=1) | ~(coef[:, 0] > 0) | ~(coef[:, 1] > 0)


MODEL = Model(
    name="quarter_car",
    states=("z_s", "v_s", "z_u", "v_u"),
    coefficients=(
        "inv_ms",
        "inv_mu",
        "k_s",
        "k_t",
        "c_t",
        "c_crit",
        "zeta_r",
        "zeta_c",
        "zeta_dr",
        "zeta_dc",
        "b_disp",
        "B_cubic",
        "zeta_sky",
        "zeta_max",
        "hop_rate",
    ),
    inputs=("road_z", "road_v"),
    outputs={k: OUTPUTS[k] for k in _KERNEL_OUTPUTS},
    rhs=f"{__name__}:kernel_rhs",
    output_function=f"{__name__}:kernel_outputs",
    safe_coefficients=kernel_coefficients(parameter_matrix())[0],
    running_rate=True,
    invalid=_invalid,
    depends=(__name__,),
    input_mode="stages",
    parallel="prange",
    description="003 quarter car: body and wheel, driven by the road elevation and velocity at the tyre",
)


def simulate_quarter_car(
    params,
    roads,
    fs_hz: float,
    duration_s: float,
    outputs=("body_acc", "workspace"),
    *,
    road_index=None,
    max_step_s: float = MAX_STEP_S,
    threads: int | None = None,
) -> Response:
    """Simulate every row of ``params`` ((N, 13), PARAMETER_NAMES order, SI) from rest over
    ``duration_s`` [s], outputs sampled at ``fs_hz`` [Hz] (T = round(duration fs) samples).

    ``roads``: one road or a sequence of R roads, each an object with ``sample(t) -> (z [m], z' [m/s])``
    (``HarmonicRoad``, ``ProfileRoad``, ``SampledRoad``), evaluated at every RK4 stage time; set j runs on
    ``roads[road_index[j]]`` (default: all on road 0 if R == 1, else set j on road j). ``threads`` caps
    numba's threads. Unstable sets (h x the running rate estimate beyond the limit, nonsense parameters,
    divergence) are flagged and NaN.
    """
    params = np.atleast_2d(np.asarray(params, dtype=float))
    with np.errstate(invalid="ignore", divide="ignore"):
        coef = kernel_coefficients(params)
    unknown = [o for o in outputs if o not in OUTPUTS]
    if unknown:
        raise ValueError(f"unknown quarter-car output(s) {unknown}; choose from {list(OUTPUTS)}")
    if not (fs_hz > 0 and duration_s > 0):
        raise ValueError(f"fs_hz ({fs_hz}) and duration_s ({duration_s}) must be positive")
    roads = list(roads) if isinstance(roads, (list, tuple)) else [roads]
    n = params.shape[0]
    if road_index is None:
        if len(roads) not in (1, n):
            raise ValueError(f"{len(roads)} roads for {n} parameter sets: pass road_index (one road row per set)")
        road_index = np.zeros(n, dtype=np.int64) if len(roads) == 1 else np.arange(n, dtype=np.int64)
    road_index = np.asarray(road_index, dtype=np.int64)
    if road_index.shape != (n,) or road_index.min(initial=0) < 0 or road_index.max(initial=0) >= len(roads):
        raise ValueError(f"road_index must have one entry in [0, {len(roads)}) per parameter set")
    n_t = int(round(duration_s * fs_hz))

    def stages(n_sub):
        # the roads at every RK4 stage time of n_sub sub-steps per sample: the core asks for a finer
        # grid where a set needs more sub-steps than max_step_s gives (tuner.simulation.step)
        h = substeps(fs_hz, 1.0 / (fs_hz * n_sub))[1]
        t_half = np.arange(2 * (n_t - 1) * n_sub + 1) * (0.5 * h)
        values = np.empty((len(roads), 2, t_half.size))
        for i, road in enumerate(roads):
            values[i, 0], values[i, 1] = road.sample(t_half)
        return values

    kernel_outputs_wanted = [
        name for name in _KERNEL_OUTPUTS if name in outputs or (name == "body_acc" and "body_jerk" in outputs)
    ]
    r = simulate(
        MODEL,
        coef,
        stages,
        fs_hz,
        kernel_outputs_wanted,
        max_step_s=max_step_s,
        n_t=n_t,
        road_index=road_index,
        threads=threads,
        params=params,
    )
    result = dict(r.outputs)
    if "body_jerk" in outputs:
        result["body_jerk"] = np.gradient(result["body_acc"], 1.0 / fs_hz, axis=1)
    result = {k: v for k, v in result.items() if k in outputs}
    return replace(r, outputs=result, units={k: OUTPUTS[k] for k in result})


# ---------------------------------------------------------------------------------------------
# 003's performance index
# ---------------------------------------------------------------------------------------------

# 003 ch. IV: weight of the body acceleration [s^2] or jerk [s^3] against the workspace, and of the
# concrete-slab road (0.8) against the rough road (0.2), Eq. 16; RMS over 2-10 s of a 10 s run.
P_ACC_S2 = 0.03
P_JERK_S3 = 0.003
ROAD_WEIGHTS = (0.8, 0.2)
SKIP_S = 2.0
RUN_S = 10.0


def rms_after(x, fs_hz: float, skip_s: float = SKIP_S) -> np.ndarray:
    """RMS along the last axis of the samples at t >= skip_s (003 discards the first 2 s)."""
    k = int(math.ceil(skip_s * fs_hz - 1e-9))
    return time_rms(np.asarray(x)[..., k:])


def road_cost(response: QuarterCarResponse, measure: str = "acc", skip_s: float = SKIP_S) -> np.ndarray:
    """003's cost of one road: J = p RMS(body acc or jerk) + RMS(workspace) [m], per set, with
    p = 0.03 s^2 (acceleration) or 0.003 s^3 (jerk)."""
    if measure == "acc":
        p, name = P_ACC_S2, "body_acc"
    elif measure == "jerk":
        p, name = P_JERK_S3, "body_jerk"
    else:
        raise ValueError(f"measure must be 'acc' or 'jerk', got {measure!r}")
    fs = response.fs_hz
    return p * rms_after(response[name], fs, skip_s) + rms_after(response["workspace"], fs, skip_s)


def paper003_roads():
    """003's two roads as (name, road, weight): the 18-term saw-tooth concrete slab (6.3 m, 6 mm) at
    80 km/h and the multi-sine rough road (h = 0.05 m) at 20 km/h."""
    from ..roads.profiles import SawToothSlab, multi_sine_road

    slab = HarmonicRoad(SawToothSlab(n_terms=18).harmonics(), 80.0 / 3.6)
    rough = HarmonicRoad(multi_sine_road(), 20.0 / 3.6)
    return (("concrete slab 80 km/h", slab, ROAD_WEIGHTS[0]), ("rough road 20 km/h", rough, ROAD_WEIGHTS[1]))


def performance_cost(
    params, measure: str = "acc", fs_hz: float = 1000.0, duration_s: float = RUN_S, threads: int | None = None
) -> dict:
    """003 Eq. 16 for every set: J_cr = 0.8 J_slab + 0.2 J_rough [m], with the RMS values behind it.

    Returns {"J": (N,), "unstable": (N,), and per road "<road>": {"acc_rms", "jerk_rms", "workspace_rms",
    "J"}}. 003's performance index PI is J_cr divided by its minimum over the schemes compared."""
    params = np.atleast_2d(np.asarray(params, dtype=float))
    roads = paper003_roads()
    n = params.shape[0]
    resp = simulate_quarter_car(
        np.vstack([params, params]),
        [r for _, r, _ in roads],
        fs_hz,
        duration_s,
        ("body_acc", "body_jerk", "workspace"),
        road_index=np.repeat(np.arange(2), n),
        threads=threads,
    )
    out = {"J": np.zeros(n), "unstable": resp.unstable[:n] | resp.unstable[n:]}
    for i, (name, _, weight) in enumerate(roads):
        sl = slice(i * n, (i + 1) * n)
        sub = replace(
            resp,
            outputs={k: v[sl] for k, v in resp.outputs.items()},
            params=params,
            unstable=resp.unstable[sl],
            step_ratio=resp.step_ratio[sl],
        )
        j = road_cost(sub, measure)
        out[name] = {
            "acc_rms": rms_after(sub["body_acc"], fs_hz),
            "jerk_rms": rms_after(sub["body_jerk"], fs_hz),
            "workspace_rms": rms_after(sub["workspace"], fs_hz),
            "J": j,
        }
        out["J"] = out["J"] + weight * j
    return out
