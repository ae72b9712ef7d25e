"""The per-trial vector work of the implicit interface solve (``railcosim.master.implicit``)
in few compiled calls: the residual and forward outputs of a trial, the tolerances and the
within-tolerance tests, the scaled residual norm, the predictor's Lagrange extrapolation,
the Newton step through a kept inverse of the Jacobian, Broyden's rank-one update of the
Jacobian, of the forward outputs' sensitivity and (Sherman-Morrison) of the inverse, and
the ``effect`` criterion's three tests.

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
