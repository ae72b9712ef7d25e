"""The per-trial vector work of the implicit interface solve (``railcosim.master.implicit``)
in few compiled calls: the residual and forward outputs of a trial, the tolerances and the
within-tolerance tests, the scaled residual norm, the predictor's Lagrange extrapolation,
the Newton step through a kept inverse of the Jacobian, Broyden's rank-one update of the
Jacobian, of the forward outputs' sensitivity and (Sherman-Morrison) of the inverse, and
the ``effect`` criterion's three tests, and the predictor's least-squares linear prediction
(an autoregressive model of each lagged input fitted to its last accepted values).

Each function is written once in the subset of Python and numpy that numba compiles and is
decorated with :func:`kernel`: ``numba.njit(cache=True)`` when numba is installed and
``RAILCOSIM_NUMBA`` is not 0/off/false/no, else the plain function (the same switch as the
models' kernels in the FMUs; the master does not import the models, so it has its own).
The plain functions stay reachable in :data:`PLAIN` (by name) for the test that both modes
agree.  On arrays of ~30 values a numpy call costs 1-10 us of interpreter overhead, the
compiled kernel 0.2-1 us (``benchmarks/master_overhead.py --breakdown``).

Units: whatever the caller's arrays hold (the lagged inputs in their SI units, the
tolerances in the same units); nothing here knows the physics.
"""

from __future__ import annotations

import os

import numpy as np

#: False with ``RAILCOSIM_NUMBA=0`` (or off/false/no): numba not even imported.
ENABLED = os.environ.get("RAILCOSIM_NUMBA", "1").strip().lower() not in ("0", "off", "false", "no")

numba = None
if ENABLED:
    try:  # numba is optional: without it every kernel runs interpreted
        import numba
    except Exception:  # pragma: no cover - exercised where numba is not installed
        numba = None

#: True where the kernels are compiled.
COMPILED = numba is not None

#: The plain Python function of every kernel, by name (interpreted whatever the mode).
PLAIN: dict = {}

#: A Sherman-Morrison denominator smaller than this fraction of its terms makes the kept
#: inverse unreliable: it is dropped and computed again from the Jacobian.
SM_GUARD = 1e-10


def kernel(fn):
    """``numba.njit(cache=True)(fn)`` when :data:`COMPILED`, else ``fn``; ``fn`` kept in
    :data:`PLAIN` either way."""
    PLAIN[fn.__name__] = fn
    return numba.njit(cache=True)(fn) if COMPILED else fn


@kernel
def within(r, tol):
    """Every |r_i| <= tol_i (a NaN is not within)."""
    return (np.abs(r) <= tol).all()


@kernel
def tolerance(w, scale, rtol, atol):
    """rtol max(|w|, scale) + atol, elementwise."""
    return rtol * np.maximum(np.abs(w), scale) + atol


@kernel
def scaled_norm(r, tol):
    """The Euclidean norm of r / tol."""
    return np.sqrt(np.sum((r / tol) ** 2))


@kernel
def largest_ratio(r, tol):
    """The largest |r_i| / tol_i."""
    return np.max(np.abs(r) / tol)


@kernel
def residual(w, values, src, fsrc):
    """The residual w - values[src] and the forward outputs values[fsrc] (new arrays)."""
    return w - values[src], values[fsrc]


@kernel
def lagrange(times, nodes, rows, t_end):
    """The polynomial through the rows ``rows`` of ``nodes`` at their ``times`` [s]
    evaluated at ``t_end`` [s] (Lagrange's form, any spacing; the terms summed in the order
    of ``rows``)."""
    out = np.zeros(nodes.shape[1])
    m = rows.shape[0]
    for a in range(m):
        i = rows[a]
        weight = 1.0
        for b in range(m):
            if b != a:
                j = rows[b]
                weight *= (t_end - times[j]) / (times[i] - times[j])
        out += weight * nodes[i]
    return out


@kernel
def newton_step(inverse, jacobian, r):
    """The Newton correction dw = -J^-1 r through the kept inverse, refined once against J
    itself (dw += J^-1 (-r - J dw)), so that an inverse carried through many rank-one
    updates gives the solve's accuracy."""
    dw = -(inverse @ r)
    dw += inverse @ (-r - jacobian @ dw)
    return dw


@kernel
def broyden(jacobian, sensitivity, inverse, has_inverse, dw, dr, df, divisor, effect):
    """Broyden's rank-one update J += (dr - J dw) v^T / (v^T dw), v = dw / ``divisor``
    (ones, or the squared absolute tolerances); with ``effect`` the forward outputs'
    sensitivity G += ((df - G dw) / (v^T dw)) v^T too; with ``has_inverse`` the inverse
    by Sherman-Morrison: J^-1 -= (J^-1 u)(v^T J^-1) / (v^T dw + v^T J^-1 u), u = dr - J dw.
    Returns 0 without an update (v^T dw <= 0), 1 with one, 2 with one that left the inverse
    unreliable (drop it)."""
    v = dw / divisor
    denom = np.dot(v, dw)
    if not denom > 0:
        return 0
    # outer products by broadcasting a column (np.outer costs numba 1.7 s to compile)
    u = dr - jacobian @ dw
    jacobian += u.reshape((u.shape[0], 1)) * v / denom
    if effect:
        g = (df - sensitivity @ dw) / denom
        sensitivity += g.reshape((g.shape[0], 1)) * v
    if not has_inverse:
        return 1
    x = inverse @ u
    vx = np.dot(v, x)
    s = denom + vx
    if not np.isfinite(s) or abs(s) <= SM_GUARD * (abs(denom) + abs(vx)):
        return 2
    inverse -= x.reshape((x.shape[0], 1)) * (v @ inverse) / s
    return 1


@kernel
def effect_test(sensitivity, dw, r, f, fscale, fatol, tol, effect_rtol, rtol):
    """The ``effect`` criterion's three tests of the Newton correction ``dw`` after a trial
    with residual ``r`` and forward outputs ``f``: the forward outputs' change df = G dw
    within effect_rtol max(|f|, fscale) + fatol, and dw and r + dw within the lagged
    inputs' tolerances ``tol`` scaled by effect_rtol / rtol.  Returns df and the largest
    |df| / its tolerance where all three pass, else df and -1."""
    df = sensitivity @ dw
    ftol = effect_rtol * np.maximum(np.abs(f), fscale) + fatol
    etol = tol * (effect_rtol / rtol)
    if ((np.abs(df) <= ftol).all() and (np.abs(dw) <= etol).all()
            and (np.abs(r + dw) <= etol).all()):
        return df, np.max(np.abs(df) / ftol) if df.shape[0] else 0.0
    return df, -1.0


@kernel
def any_moved(values, idx, fixed):
    """Whether some values[idx] differ from ``fixed``."""
    return (values[idx] != fixed).any()


@kernel
def cholesky_solve(matrix, rhs):
    """x with ``matrix`` x = ``rhs`` for a symmetric positive definite ``matrix`` (its
    Cholesky factor, by hand: the normal equations of :func:`linear_prediction` are 4-10
    wide, where LAPACK's call costs more than the arithmetic)."""
    n = rhs.shape[0]
    low = np.zeros((n, n))
    for i in range(n):
        for j in range(i + 1):
            s = matrix[i, j]
            for k in range(j):
                s -= low[i, k] * low[j, k]
            if i == j:
                low[i, i] = np.sqrt(s) if s > 0 else np.inf
            else:
                low[i, j] = s / low[j, j]
    y = np.zeros(n)
    for i in range(n):
        s = rhs[i]
        for k in range(i):
            s -= low[i, k] * y[k]
        y[i] = s / low[i, i]
    x = np.zeros(n)
    for i in range(n - 1, -1, -1):
        s = y[i]
        for k in range(i + 1, n):
            s -= low[k, i] * x[k]
        x[i] = s / low[i, i]
    return x


@kernel
def linear_prediction(times, nodes, rows, t_end, order, ridge, prior, fallback,
                      mean_square, clip):
    """Each lagged input at ``t_end`` [s] by least-squares linear prediction: the
    autoregressive model x_k = sum_j a_j x_(k-j), j = 1 .. ``order``, fitted to the rows
    ``rows`` of ``nodes`` (oldest first; m rows give m - order equations), its
    coefficients pulled towards ``prior`` (the polynomial extrapolation's) by ``ridge``
    (the normal equations A^T A + ridge I, the values scaled by their largest magnitude),
    and evaluated one step on.  A signal that is a polynomial of degree d plus n damped
    sinusoids obeys such a recurrence exactly for order >= d + 1 + 2 n, which the
    polynomial extrapolation does not follow where a sinusoid turns by about a radian a
    step.  Each prediction is kept within ``clip`` times the root of ``mean_square`` (the
    polynomial's running squared error) of ``fallback`` (the polynomial's prediction), so
    that a fit gone wild at a contact opening or closing costs no more than that predictor
    would; the whole of ``fallback`` is returned where the rows and ``t_end`` are not
    equally spaced (a halved step), and ``fallback`` of every input whose limit is 0 (the
    polynomial exact so far: a function of time such as the curvature)."""
    out = fallback.copy()
    m = rows.shape[0]
    h = t_end - times[rows[m - 1]]
    for k in range(m - 1):
        if abs(times[rows[k + 1]] - times[rows[k]] - h) > 1e-9 * abs(h):
            return out
    n_eq = m - order
    normal = np.zeros((order, order))
    rhs = np.zeros(order)
    column = np.zeros(m)
    for i in range(nodes.shape[1]):
        limit = clip * np.sqrt(mean_square[i])
        if not limit > 0:
            continue
        scale = 0.0
        for k in range(m):
            column[k] = nodes[rows[k], i]
            scale = max(scale, abs(column[k]))
        if scale == 0.0:
            continue
        for k in range(m):
            column[k] /= scale
        # the normal equations of the design matrix A[e, j] = x[order + e - 1 - j] and the
        # target b[e] = x[order + e], summed directly (no BLAS call on 16 x 6 numbers)
        for j in range(order):
            g = ridge * prior[j]
            for e in range(n_eq):
                g += column[order + e - 1 - j] * column[order + e]
            rhs[j] = g
            for q in range(j + 1):
                a = 0.0
                for e in range(n_eq):
                    a += column[order + e - 1 - j] * column[order + e - 1 - q]
                normal[j, q] = a
                normal[q, j] = a
            normal[j, j] += ridge
        coef = cholesky_solve(normal, rhs)
        value = 0.0
        for j in range(order):
            value += coef[j] * nodes[rows[m - 1 - j], i]
        if not np.isfinite(value):
            continue
        out[i] = fallback[i] + min(max(value - fallback[i], -limit), limit)
    return out


@kernel
def prediction(times, nodes, poly_rows, ar_rows, t_end, order, ridge, prior, mean_square,
               clip):
    """The predictor in one call: the polynomial extrapolation through the rows
    ``poly_rows`` (:func:`lagrange`) and, unless ``ar_rows`` is empty, the linear prediction
    from the rows ``ar_rows`` within ``clip`` running RMS errors of it
    (:func:`linear_prediction`).  Returns (the prediction, the polynomial's)."""
    poly = lagrange(times, nodes, poly_rows, t_end)
    if ar_rows.shape[0] == 0:
        return poly.copy(), poly
    return (linear_prediction(times, nodes, ar_rows, t_end, order, ridge, prior, poly,
                              mean_square, clip), poly)


@kernel
def accept(history_t, history_w, head, t_end, w, scale, poly, mean_square, memory, track):
    """The bookkeeping of an accepted step in one call: row ``head`` of the history ring
    (``t_end`` [s], ``w``), the largest magnitudes so far ``scale`` and, with ``track``,
    the polynomial predictor's running squared error, memory mean_square + (1 - memory)
    (w - ``poly``)**2, all in place."""
    history_t[head] = t_end
    for i in range(w.shape[0]):
        history_w[head, i] = w[i]
        a = abs(w[i])
        if a > scale[i]:
            scale[i] = a
        if track:
            e = w[i] - poly[i]
            mean_square[i] = memory * mean_square[i] + (1.0 - memory) * e * e
