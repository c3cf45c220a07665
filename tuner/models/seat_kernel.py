"""Compiled batched integrator for the seat model: N parameter sets, one record, one call.

Integration: classical 4th-order Runge-Kutta with a fixed step h = dt / n_sub, where dt is
the record's sample interval and n_sub = ceil(dt / max_step). The base acceleration is
linear between samples (the same convention as the scipy reference in ``reference.py``),
so stage times inside a sub-step see the interpolated input and every sample instant is
a step boundary.

Layout, for speed: parameter sets are processed in chunks of CHUNK; inside a chunk the loop
over parameter sets is innermost, so LLVM vectorises the RK4 update across the batch
(SIMD), and the chunks are spread over the cores with numba's prange. No fast-math and no
reductions across parameter sets: each set's arithmetic is the same whichever chunk, batch
or thread it lands in, so results are bit-identical whatever the batch split or the
number of threads.
"""
from __future__ import annotations

import numba as nb
import numpy as np

from .seat import seat_rhs

CHUNK = 32


@nb.njit(inline="always")
def _saturation(u):
    # sgn(v) smoothed: clip(v / eps, -1, 1); exact sgn for |v| >= eps.
    return min(max(u, -1.0), 1.0)


@nb.njit(inline="always")
def _rebound(y):
    return 1.0 if y >= 0.0 else 0.0


_rhs = nb.njit(inline="always")(seat_rhs)

# Output rows of the kernel's out array.
SEAT_ACC, TRAVEL, REL_VEL, DAMPER_FORCE, BUSHING = 0, 1, 2, 3, 4


@nb.njit(parallel=True, error_model="numpy", cache=True, nogil=True)
def integrate_batch(base_acc, dt, n_sub, coef, friction_scale, want, out):
    """Integrate len(coef) parameter sets over one base-acceleration record.

    base_acc: (T,) [m/s^2]; coef: (N, 8) from ``seat.derived_coefficients``;
    want: (5,) booleans selecting output rows; out: (n_wanted, T, N) filled in place,
    in the order of the rows wanted. Initial state is rest at static equilibrium.
    """
    n_sets = coef.shape[0]
    n_t = base_acc.shape[0]
    n_chunks = (n_sets + CHUNK - 1) // CHUNK
    slot = np.full(5, -1, dtype=np.int64)
    s = 0
    for r in range(5):
        if want[r]:
            slot[r] = s
            s += 1
    h = dt / n_sub
    h2 = 0.5 * h
    h6 = h / 6.0
    for c in nb.prange(n_chunks):
        i0 = c * CHUNK
        i1 = min(n_sets, i0 + CHUNK)
        b = i1 - i0
        inv_m = coef[i0:i1, 0].copy()
        k_s1 = coef[i0:i1, 1].copy()
        k_s3 = coef[i0:i1, 2].copy()
        k_b = coef[i0:i1, 3].copy()
        c_s = coef[i0:i1, 4].copy()
        g_1 = coef[i0:i1, 5].copy()
        g_2 = coef[i0:i1, 6].copy()
        f_0 = coef[i0:i1, 7].copy()
        x = np.zeros(b)
        v = np.zeros(b)
        y = np.zeros(b)
        for k in range(n_t):
            if k > 0:
                q0 = base_acc[k - 1]
                dq = (base_acc[k] - q0) / n_sub
                for sub in range(n_sub):
                    qa = q0 + dq * sub
                    qb = qa + 0.5 * dq
                    qc = qa + dq
                    for j in range(b):
                        x0 = x[j]
                        v0 = v[j]
                        y0 = y[j]
                        a1, b1, c1, _ = _rhs(x0, v0, y0, qa, inv_m[j], k_s1[j], k_s3[j], k_b[j], c_s[j],
                                             g_1[j], g_2[j], f_0[j], friction_scale, _saturation, _rebound)
                        a2, b2, c2, _ = _rhs(x0 + h2 * a1, v0 + h2 * b1, y0 + h2 * c1, qb, inv_m[j], k_s1[j],
                                             k_s3[j], k_b[j], c_s[j], g_1[j], g_2[j], f_0[j], friction_scale,
                                             _saturation, _rebound)
                        a3, b3, c3, _ = _rhs(x0 + h2 * a2, v0 + h2 * b2, y0 + h2 * c2, qb, inv_m[j], k_s1[j],
                                             k_s3[j], k_b[j], c_s[j], g_1[j], g_2[j], f_0[j], friction_scale,
                                             _saturation, _rebound)
                        a4, b4, c4, _ = _rhs(x0 + h * a3, v0 + h * b3, y0 + h * c3, qc, inv_m[j], k_s1[j],
                                             k_s3[j], k_b[j], c_s[j], g_1[j], g_2[j], f_0[j], friction_scale,
                                             _saturation, _rebound)
                        x[j] = x0 + h6 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
                        v[j] = v0 + h6 * (b1 + 2.0 * b2 + 2.0 * b3 + b4)
                        y[j] = y0 + h6 * (c1 + 2.0 * c2 + 2.0 * c3 + c4)
            qk = base_acc[k]
            for j in range(b):
                if slot[SEAT_ACC] >= 0:
                    _, _, _, acc = _rhs(x[j], v[j], y[j], qk, inv_m[j], k_s1[j], k_s3[j], k_b[j], c_s[j],
                                        g_1[j], g_2[j], f_0[j], friction_scale, _saturation, _rebound)
                    out[slot[SEAT_ACC], k, i0 + j] = acc
                if slot[TRAVEL] >= 0:
                    out[slot[TRAVEL], k, i0 + j] = x[j]
                if slot[REL_VEL] >= 0:
                    out[slot[REL_VEL], k, i0 + j] = v[j]
                if slot[DAMPER_FORCE] >= 0:
                    out[slot[DAMPER_FORCE], k, i0 + j] = k_b[j] * y[j]
                if slot[BUSHING] >= 0:
                    out[slot[BUSHING], k, i0 + j] = y[j]
