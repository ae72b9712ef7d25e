"""Compiled kernels of the track models: irregularity, design geometry, outputs, the elastic
track's equations (Mazilu 2009, eqs 12-15).

Written once in the subset of Python that numba compiles (floats, ints and float arrays; no
Python objects) and decorated with ``kernel`` (``railcosim.fmus.common.kernels``): compiled
when numba is present and enabled, else the same functions run interpreted.  The model
classes (``irregularity``, ``design``, ``base``, ``elastic``, ``rigid``) keep their public
API and pack their constants into arrays when they are built:

* irregularity: ``kind`` (``IRR_NONE``, ``IRR_DEFECT``, ``IRR_RANDOM``, ``IRR_TABLE``),
  ``par`` (defect: lateral and vertical amplitude [m], wavelength [m], start [m], end [m];
  random: start [m], length [m], taper [m]), ``lines`` (random: one column per spectral
  line, one row per ``LINE_ROWS``) and ``table`` (CSV: one row per table point, ``TABLE_COLUMNS``);
* design: ``pieces``, one row per piece, ``PIECE_COLUMNS``;
* elastic track: ``stiffness``, ``damping`` (5 x 5, the order of ``elastic.DOF``),
  ``inv_mass`` (5,), ``preload`` (5,) [N, N.m] and the half gauge ``e`` [m].

The track derivatives and outputs are one kernel call each; the outputs evaluate the
irregularity at the axles and +/- ``CURVATURE_STEP`` around them in one pass.
"""

from __future__ import annotations

import math

import numpy as np

from ..common.kernels import kernel
from ..common.wheel_rail import AXLE_OUTPUTS, MAX_AXLES, OUTPUTS_PER_AXLE, RAIL_OUTPUTS

IRR_NONE, IRR_DEFECT, IRR_RANDOM, IRR_TABLE = 0, 1, 2, 3
#: rows of ``lines``: wavenumber Omega [rad/m], then the coefficients of cos(theta) and
#: of sin(theta), theta = Omega (x - start), for lateral [m], vertical [m], lateral slope [1]
#: and vertical slope [1]
LINE_ROWS = ("omega", "cos_lateral", "cos_vertical", "cos_lateral_slope",
                "cos_vertical_slope", "sin_lateral", "sin_vertical", "sin_lateral_slope",
                "sin_vertical_slope")
#: columns of ``table``: position [m], lateral [m], vertical [m], and the slopes [1] of the
#: segment starting at the row (0 in the last row)
TABLE_COLUMNS = ("position", "lateral", "vertical", "lateral_slope", "vertical_slope")
#: columns of ``pieces``: start [m], length [m], curvature [1/m], cant [rad] and widening
#: [m] at the start, and their d/ds [1/m2, rad/m, 1] along the piece
PIECE_COLUMNS = ("start", "length", "curvature", "cant", "widening", "curvature_slope",
                 "cant_slope", "widening_slope")
#: half-width of the central difference of the irregularity's slope that gives its
#: curvature (the rail's lateral acceleration speed^2 times it) [m]
CURVATURE_STEP = 5e-3

_N_AXLE_OUT = len(AXLE_OUTPUTS)
_N_RAIL_OUT = len(RAIL_OUTPUTS)


@kernel
def right_index(a, v):
    """Number of entries of the increasing ``a`` that are <= ``v``
    (``numpy.searchsorted(a, v, side="right")``)."""
    lo, hi = 0, a.shape[0]
    while lo < hi:
        mid = (lo + hi) // 2
        if v < a[mid]:
            hi = mid
        else:
            lo = mid + 1
    return lo


@kernel
def irregularity_into(kind, par, lines, table, x, out):
    """Irregularity at the track positions ``x`` (1-D) [m] into ``out`` (4, x.size):
    lateral [m], vertical [m], lateral slope [1], vertical slope [1] (see the module
    docstring for the packed constants; ``irregularity`` for the formulas)."""
    n = x.shape[0]
    out[:, :] = 0.0
    if kind == IRR_DEFECT:
        # LocalDefect: A sin(2 pi (x - start) / wavelength) on [start, end] (Mazilu 2009)
        a_lat, a_vert, wavelength, start, end = par[0], par[1], par[2], par[3], par[4]
        k = 2.0 * math.pi / wavelength
        for i in range(n):
            if x[i] >= start and x[i] <= end:
                phase = 2.0 * math.pi * (x[i] - start) / wavelength
                sin, dsin = math.sin(phase), math.cos(phase) * k
                out[0, i] = a_lat * sin
                out[1, i] = a_vert * sin
                out[2, i] = a_lat * dsin
                out[3, i] = a_vert * dsin
    elif kind == IRR_RANDOM:
        # RandomIrregularity: w(x) sum_k a_k cos(Omega_k (x - start) + phi_k) (Mazilu 2009,
        # eq. 20), the sum as cos(theta) @ cos coefficients + sin(theta) @ sin coefficients
        start, length, taper = par[0], par[1], par[2]
        for i in range(n):
            s = x[i] - start
            if s < 0.0 or s > length:
                continue
            theta = s * lines[0]
            cos_theta, sin_theta = np.cos(theta), np.sin(theta)
            for q in range(4):
                out[q, i] = (np.sum(cos_theta * lines[1 + q])
                             + np.sum(sin_theta * lines[5 + q]))
            if taper > 0.0:
                # raised cosine w = (1 - cos(pi u / T)) / 2, u the distance to the nearer end
                u = min(s, length - s)
                w, dw = 1.0, 0.0
                if u < taper:
                    w = 0.5 * (1.0 - math.cos(math.pi * u / taper))
                    dw = 0.5 * math.pi / taper * math.sin(math.pi * u / taper)
                if not s <= length - s:
                    dw = -dw                   # du/dx = -1 near the far end
                for q in range(2):
                    y = out[q, i]
                    out[2 + q, i] = w * out[2 + q, i] + dw * y
                    out[q, i] = w * y
    elif kind == IRR_TABLE:
        # TabulatedIrregularity: linear between rows, zero outside the table
        last = table.shape[0] - 1
        for i in range(n):
            if x[i] < table[0, 0] or x[i] > table[last, 0]:
                continue
            seg = min(max(right_index(table[:, 0], x[i]) - 1, 0), last - 1)
            for q in range(2):
                slope = table[seg, 3 + q]
                out[2 + q, i] = slope
                out[q, i] = table[seg, 1 + q] + slope * (x[i] - table[seg, 0])


@kernel
def design_into(pieces, s, value, slope):
    """Design curvature [1/m], cant [rad], widening [m] (``value``, (3, s.size)) and their
    d/ds (``slope``) at the track positions ``s`` (1-D) [m]: piecewise linear, constant
    beyond both ends with zero derivatives (``design.TrackDesign``)."""
    n = pieces.shape[0]
    value[:, :] = 0.0
    slope[:, :] = 0.0
    if n == 0:
        return
    end = pieces[n - 1, 0] + pieces[n - 1, 1]
    for i in range(s.shape[0]):
        k = min(max(right_index(pieces[:, 0], s[i]) - 1, 0), n - 1)
        u = min(max(s[i] - pieces[k, 0], 0.0), pieces[k, 1])
        inside = s[i] >= pieces[0, 0] and s[i] < end
        for q in range(3):
            value[q, i] = pieces[k, 2 + q] + pieces[k, 5 + q] * u
            if inside:
                slope[q, i] = pieces[k, 5 + q]


@kernel
def track_outputs(u, offsets, kind, par, lines, table, pieces, rail, roll, roll_rate):
    """Output vector of a track model (layout of ``wheel_rail.track_outputs``).

    ``u`` are the track's inputs (speed [m/s], position [m], wheel forces); ``rail`` has
    shape (n_axles, 2 sides, 5): the elastic lateral and vertical position [m], velocity
    [m/s] and lateral acceleration [m/s2] of the rail heads; ``roll``, ``roll_rate`` shape
    (n_axles,) [rad, rad/s].  Added here: the irregularity, its rate (speed times slope)
    and its lateral acceleration (speed^2 times its curvature, a central difference of the
    slope over +/- ``CURVATURE_STEP``), and the design curvature, cant and their rates
    (speed times d/ds) at each axle.
    """
    n = offsets.shape[0]
    speed = u[0]
    points = np.empty(3 * n)
    for i in range(n):
        xi = u[1] + offsets[i]
        points[i] = xi
        points[n + i] = xi + CURVATURE_STEP
        points[2 * n + i] = xi - CURVATURE_STEP
    irr = np.empty((4, 3 * n))
    irregularity_into(kind, par, lines, table, points, irr)
    value = np.empty((3, n))
    slope = np.empty((3, n))
    design_into(pieces, points[:n], value, slope)
    y = np.zeros((MAX_AXLES, OUTPUTS_PER_AXLE))
    for i in range(n):
        y[i, 0] = points[i]
        y[i, 1] = value[0, i]
        y[i, 2] = value[1, i]
        y[i, 3] = roll[i]
        y[i, 4] = roll_rate[i]
        y[i, 5] = irr[0, i]
        y[i, 6] = irr[1, i]
        y[i, 7] = speed * slope[0, i]
        y[i, 8] = speed * slope[1, i]
        curvature = (irr[2, n + i] - irr[2, 2 * n + i]) / (2 * CURVATURE_STEP)
        for side in range(2):
            j = _N_AXLE_OUT + side * _N_RAIL_OUT
            y[i, j] = rail[i, side, 0] + irr[0, i]
            y[i, j + 1] = rail[i, side, 1] + irr[1, i]
            y[i, j + 2] = rail[i, side, 2] + speed * irr[2, i]
            y[i, j + 3] = rail[i, side, 3] + speed * irr[3, i]
            y[i, j + 4] = rail[i, side, 4] + speed * speed * curvature
    return y.reshape(-1)


@kernel
def elastic_accelerations(x, u, stiffness, damping, inv_mass, preload, e):
    """q'' = M^-1 (f - C q' - K q) under every axle (Mazilu 2009, eqs 12-15), shape
    (n_axles, 5) [m/s2, rad/s2]; ``x`` = all deflections q, then all rates q' (5 per axle),
    f = [F_yL, F_yR, 0, F_zL + F_zR, e (F_zL - F_zR)] + preload from the wheel forces in
    ``u[2:]`` (per axle: left lateral, left vertical, right lateral, right vertical) [N]."""
    n = x.shape[0] // 10
    acc = np.empty((n, 5))
    f = np.empty(5)
    for i in range(n):
        w = 2 + 4 * i
        f[0] = u[w]
        f[1] = u[w + 2]
        f[2] = 0.0
        f[3] = u[w + 1] + u[w + 3]
        f[4] = e * (u[w + 1] - u[w + 3])
        for r in range(5):
            kq, cqd = 0.0, 0.0
            for c in range(5):
                kq += x[5 * i + c] * stiffness[r, c]
                cqd += x[5 * (n + i) + c] * damping[r, c]
            acc[i, r] = (f[r] + preload[r] - kq - cqd) * inv_mass[r]
    return acc


@kernel
def elastic_derivatives(x, u, stiffness, damping, inv_mass, preload, e):
    """State derivative of the elastic track: the rates, then ``elastic_accelerations``."""
    half = x.shape[0] // 2
    dx = np.empty(x.shape[0])
    dx[:half] = x[half:]
    dx[half:] = elastic_accelerations(x, u, stiffness, damping, inv_mass, preload,
                                      e).reshape(-1)
    return dx


@kernel
def elastic_outputs(x, u, stiffness, damping, inv_mass, preload, e, offsets, kind, par, lines,
                    table, pieces):
    """Outputs of the elastic track: the rail heads at the rails (lateral) and at the
    sleeper's z +/- e roll (vertical, left +), their velocities and the rails' lateral
    accelerations, then ``track_outputs``."""
    n = x.shape[0] // 10
    acc = elastic_accelerations(x, u, stiffness, damping, inv_mass, preload, e)
    rail = np.empty((n, 2, 5))
    roll = np.empty(n)
    roll_rate = np.empty(n)
    for i in range(n):
        q, qd = 5 * i, 5 * (n + i)
        roll[i] = x[q + 4]
        roll_rate[i] = x[qd + 4]
        for side in range(2):
            sign = 1.0 - 2.0 * side
            rail[i, side, 0] = x[q + side]
            rail[i, side, 1] = x[q + 3] + e * x[q + 4] * sign
            rail[i, side, 2] = x[qd + side]
            rail[i, side, 3] = x[qd + 3] + e * x[qd + 4] * sign
            rail[i, side, 4] = acc[i, side]
    return track_outputs(u, offsets, kind, par, lines, table, pieces, rail, roll, roll_rate)
