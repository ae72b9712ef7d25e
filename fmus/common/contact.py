"""Wheel-rail contact: profile geometry, Hertz ellipse and Kalker linear creep coefficients.

Everything is vectorised over wheels (numpy arrays of any shape) and uses numpy only: these
functions run inside the FMUs on the hot path.  All quantities are SI.

Conventions
-----------
* ``shift`` [m]: lateral displacement of a wheel relative to its rail, positive TOWARDS THE
  FLANGE of that wheel.  The caller converts: left wheel ``y_wheelset - y_rail_left``,
  right wheel ``-(y_wheelset - y_rail_right)``.
* Contact angle [rad]: positive when the contact normal tilts towards the track centre for
  that wheel (a tread cone of conicity ``g`` has the contact angle ``arctan(g)``).
* Contact ellipse: ``a`` is the semi-axis along the ROLLING direction x, ``b`` the lateral
  one.  ``A`` and ``B`` [1/m] are the curvature sums (half the relative curvatures of the
  two bodies) in x and in the lateral direction; the semi-axis along the direction of the
  smaller curvature sum is the longer one.
* Both bodies are steel, E = 2.1e11 Pa, nu = 0.25.  nu = 0.25 (not 0.3) is chosen because
  the Kalker 1990 tables used here (REFERENCE.md section 2) are those at nu = 0.25.
  G = E / (2 (1 + nu)) = 8.4e10 Pa; the contact modulus of two equal bodies is
  E* = E / (2 (1 - nu^2)), i.e. 1/E* = pi (k1 + k2) with k_i = (1 - nu^2) / (pi E).
* Normal force from the approach (penetration) delta of the bodies: N = C_h delta^1.5.

Hertz theory (Johnson, Contact Mechanics, ch. 4): with c = [3 pi N (k1+k2) / (4 (A+B))]^(1/3)
the major and minor semi-axes are m c and n c, and delta = 3 N K(e) / (2 pi E* a_major).
m and n follow from the ratio of the curvature sums through the eccentricity e of the
ellipse and the complete elliptic integrals K(e), E(e), computed with the arithmetic-
geometric mean.  On the hot path the dimensionless Hertz coefficients come from a table
built at import on a fine grid of the exact solution (relative error < 1e-6).

Kalker linear creep coefficients: f11 = G a b C11, f22 = G a b C22, f23 = G (ab)^1.5 C23,
f33 = G (ab)^2 C33 (Kalker 1990 tables at nu = 0.25).  At a fixed ellipse shape a, b scale
as N^(1/3), so f11, f22 scale as N^(2/3), f23 as N and f33 as N^(4/3): a
:class:`ContactData` holds everything at the reference load ``REFERENCE_LOAD`` = 1 N and
scales it to the actual load.

Linearised contact geometry (:class:`LinearisedFlangedProfile`)
---------------------------------------------------------------
Wickens' linearisation of a wheel profile of transverse radius R on a rail head of radius
R' touching at the contact angle delta0 when centred (Wickens 1965; Messouci, eqs 2-4 and
39): per wheel, as functions of its shift u towards the flange,

    r(u) = r0 + gamma_e u,   delta(u) = delta0 + u / ((R - R') cos delta0),

the slopes of two circular arcs in contact (the line of centres keeps the length R - R':
sin delta = sin delta0 + u / (R - R'), and the rolling radius of the arcs grows by
tan(delta) R / (R - R') per unit shift).  The drop is the integral of tan(delta), so the
normal force stays normal to the constraint the drop describes (no spurious work):
drop(u) = ln(cos delta0 / cos delta(u)) / k, k = d delta / du.  The inputs are gamma_e,
delta0 and R'; the wheel radius follows from gamma_e = tan(delta0) R / (R - R') (Messouci's
eq. 39 without the roll factor, as Messouci: "R function of gamma_e").  gamma_e = tan delta0
gives R = inf, k = 0: the pure cone of :class:`ConicalFlangedProfile`, exactly.  The
contact-angle difference delta_L - delta_R = 2 k y makes the gravitational stiffness
W k / cos^2(delta0) = W / ((R - R') cos^3 delta0) of a wheelset of axle load W; the cone
has none.

Like the other profiles these are functions of the wheel's lateral shift relative to its
rail: the wheelset roll enters the penetration, not the contact angle or the rolling
radius.  The roll that the drop makes, tan(delta0) y / e0, is Messouci's roll coefficient
Gamma = gamma0 / (e0 - r0 gamma0) (eq. 2) without the r0 gamma0 term, the lateral motion of
the contact point on the rolled wheel (1.5 % at delta0 = 0.025, e0 = 0.75 m, r0 = 0.445 m):
:func:`messouci_roll_coefficient` gives the paper's value.  Every profile reports its
centred geometry (equivalent conicity, delta0, d delta/du, gravitational stiffness, roll
coefficient) through ``centred_geometry``.

Tabulated contact function file (:class:`TabulatedProfile`)
------------------------------------------------------------
A CSV text file: one header line, then one row per lateral shift with five or six
comma-separated numbers (blank lines are ignored)::

    shift [m], rolling_radius [m], contact_angle [rad],
    wheel_transverse_curvature [1/m], rail_transverse_curvature [1/m][, contact_drop [m]]

* ``shift`` strictly increasing and spanning 0 (the nominal rolling radius ``r0`` is the
  row value interpolated at shift 0);
* ``rolling_radius`` > 0, ``|contact_angle|`` < pi/2;
* curvatures of the profile cross-sections at the contact point: positive convex, negative
  concave (a cone: 0; a 300 mm rail crown: 1/0.3), with wheel + rail > 0 (a conformal or
  concave-dominated contact is not Hertzian);
* ``contact_drop`` (optional): how far the wheel would have to be lowered, from its height
  at zero shift, to touch the rail again at this shift [m]: the change of the minimum
  vertical gap between the profiles, gap(0) - gap(shift).  It is what the elastic
  penetration is measured from.  For a cone on a flat rail it is r - r0, which is used
  when the column is absent.  Unlike r - r0 it stays continuous where the contact point
  jumps across the tread (the minimum of a gap that moves continuously is continuous), so
  a jump of the rolling radius changes the creepages, as it does on the real profiles, but
  not the normal force.
Between rows every column is linear in the shift; outside the table the end rows hold
(the table should extend beyond the flange clearance).  ``profiles/conical_0124.csv`` is
the pure cone of conicity 0.124, r0 = 0.445 m on a 300 mm rail crown (Mazilu 2009 data).
"""

from __future__ import annotations

import functools
import math
from pathlib import Path
from typing import NamedTuple

import numpy as np

from .creep import broadcast_flat, reshaped
from .kernels import kernel
from .model import ParameterError
from .tables import TableError, read_table

YOUNG_MODULUS = 2.1e11  #: E of wheel and rail steel [Pa]
POISSON_RATIO = 0.25  #: nu [1]; 0.25 because the Kalker tables below are at nu = 0.25
SHEAR_MODULUS = YOUNG_MODULUS / (2.0 * (1.0 + POISSON_RATIO))  #: G [Pa]
CONTACT_MODULUS = YOUNG_MODULUS / (2.0 * (1.0 - POISSON_RATIO**2))  #: E*, 1/E* = pi(k1+k2) [Pa]
REFERENCE_LOAD = 1.0  #: normal force [N] at which ContactData stores its scalable values
FLANGE_ANGLE = math.radians(70.0)  #: default flange contact angle [rad]
PROFILE_DIR = Path(__file__).resolve().parent / "profiles"  #: bundled contact function files

_HALF_PI = 0.5 * math.pi


# ---------------------------------------------------------------- elliptic integrals, Hertz
def _agm(k):
    """AGM of (1, k) for the complementary modulus k = sqrt(1 - e^2) in (0, 1].

    Returns ``K(e)``, ``e^2`` and ``rest`` = sum_{n>=1} 2^(n-1) c_n^2, so that
    E(e) = K(e) (1 - e^2/2 - rest) without cancellation for small e.
    """
    a = np.ones_like(k)
    b = k.copy()
    e2 = (1.0 - k) * (1.0 + k)
    rest = np.zeros_like(k)
    weight = 0.5
    for _ in range(60):  # quadratic convergence: ~8 iterations for k >= 1e-3
        c = 0.5 * (a - b)
        weight *= 2.0
        rest += weight * c * c
        a, b = 0.5 * (a + b), np.sqrt(a * b)
        if not np.any(c > 1e-17 * a):
            break
    return _HALF_PI / a, e2, rest


def elliptic_integrals(e):
    """Complete elliptic integrals of the first and second kind, K(e) and E(e).

    Parameters
    ----------
    e : array_like
        Modulus (eccentricity of the contact ellipse), 0 <= e < 1 [1].  Note that
        ``scipy.special.ellipk`` takes the parameter m = e^2.

    Returns
    -------
    K, E : ndarray
        K(e) = int_0^{pi/2} (1 - e^2 sin^2 t)^(-1/2) dt and
        E(e) = int_0^{pi/2} (1 - e^2 sin^2 t)^(1/2) dt [1], by the arithmetic-geometric mean.
    """
    e = np.asarray(e, dtype=float)
    K, e2, rest = _agm(np.sqrt((1.0 - e) * (1.0 + e)))
    return K, K * (1.0 - 0.5 * e2 - rest)


def _hertz_of_k(k):
    """Curvature ratio (larger/smaller sum) and Hertz m, n, r for axis ratio k = b/a <= 1.

    B/A = ((1/k^2) E - K) / (K - E) (Hertz; Johnson 1985, ch. 4; a the major semi-axis);
    m = (2 E / (pi k^2))^(1/3), n = m k, and r = 2 K / (pi m) gives delta = r (A+B) c^2.
    """
    K, e2, rest = _agm(k)
    s = 0.5 * e2 + rest  # 1 - E/K
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.where(e2 > 0.0, (0.5 * e2 - rest) / (k * k * s), 1.0)
    m = np.cbrt(2.0 * K * (1.0 - s) / (math.pi * k * k))
    return ratio, m, m * k, 2.0 * K / (math.pi * m)


def _solve_k(ratio):
    """Axis ratio k = b/a of the ellipse for a curvature ratio >= 1 (bisection in ln k).

    64 halvings at most; it stops at the first one that leaves the bracket as it was (lo and
    hi adjacent doubles): every later one would repeat it, so the result is that of all 64.
    """
    lo = np.full(ratio.shape, math.log(1e-12))
    hi = np.zeros(ratio.shape)
    for _ in range(64):  # the ratio decreases with k
        mid = 0.5 * (lo + hi)
        too_elongated = _hertz_of_k(np.exp(mid))[0] > ratio
        new_lo = np.where(too_elongated, mid, lo)
        new_hi = np.where(too_elongated, hi, mid)
        if np.array_equal(new_lo, lo) and np.array_equal(new_hi, hi):
            break
        lo, hi = new_lo, new_hi
    return np.exp(0.5 * (lo + hi))


@functools.lru_cache(maxsize=256)
def _exact_mnr(ratio: float):
    """Exact Hertz m, n, r of one curvature ratio (a float), remembered: a model's set-up
    solves the same few ratios (its tread and flange) every time it is built."""
    out = _hertz_of_k(_solve_k(np.float64(ratio)))[1:]
    for v in out:
        if isinstance(v, np.ndarray):
            v.setflags(write=False)
    return out


def hertz_coefficients(theta):
    """Exact Hertz coefficients m, n of the contact ellipse.

    Parameters
    ----------
    theta : array_like
        Auxiliary angle, cos(theta) = |B - A| / (A + B), 0 < theta <= pi/2 [rad].

    Returns
    -------
    m, n : ndarray
        Major and minor semi-axes are m c and n c, c = [3 pi N (k1+k2) / (4 (A+B))]^(1/3)
        [1] (m = n = 1 for theta = pi/2; 2.731, 0.493 at 30 deg).
    """
    cos_t = np.abs(np.cos(np.asarray(theta, dtype=float)))
    _, m, n, _ = _hertz_of_k(_solve_k((1.0 + cos_t) / (1.0 - cos_t)))
    return m, n


class _Table:
    """Rows ``fp`` (k, n) tabulated at increasing ``xp`` (n,): linear, clamped at the ends."""

    def __init__(self, xp, fp):
        self.xp = np.asarray(xp, dtype=float)
        self.fp = np.atleast_2d(np.asarray(fp, dtype=float))
        self.slope = np.diff(self.fp, axis=1) / np.diff(self.xp)
        self._ends = float(self.xp[0]), float(self.xp[-1])
        self._inner = self.xp[1:-1]  # interval i = number of inner nodes <= x
        k = self.fp.shape[0]
        self._k = k
        # per interval: the start values, the slopes and the start node, gathered at once
        self._intervals = np.vstack((self.fp[:, :-1], self.slope, self.xp[None, :-1]))
        self._intervals.setflags(write=False)

    def __call__(self, x):
        low, high = self._ends
        x = np.minimum(np.maximum(x, low), high)  # np.clip is slower on small arrays
        i = np.searchsorted(self._inner, x, side="right")
        rows = self._intervals.take(i, axis=1)
        k = self._k
        return rows[:k] + rows[k:2 * k] * (x - rows[2 * k])  # shape (k, *x.shape)


def _hertz_table(k_min=1e-3, size=4001):
    """ln m, ln n, ln r against ln(curvature ratio), exact at the nodes (built at import)."""
    k = np.exp(np.linspace(0.0, math.log(k_min), size))
    ratio, m, n, r = _hertz_of_k(k)
    return _Table(np.log(ratio), np.log([m, n, r]))


#: Curvature ratios up to ~1e5 (b/a >= 1e-3); beyond, the ellipse shape is clamped.
_HERTZ = _hertz_table()


def curvature_sums(rolling_radius, wheel_transverse_radius, rail_transverse_radius,
                   contact_angle=0.0):
    """Curvature sums A (rolling direction x) and B (lateral) of a wheel-rail contact.

    Parameters
    ----------
    rolling_radius : array_like
        Wheel rolling radius at the contact [m].
    wheel_transverse_radius, rail_transverse_radius : array_like
        Radii of the wheel and rail profile cross-sections at the contact [m]: positive
        convex, negative concave (wheel flange root), ``inf`` for straight (cone, flank).
    contact_angle : array_like, optional
        Contact angle [rad].  The wheel's circumferential curvature in the contact normal
        plane is cos(angle)/r (Meusnier); the default 0 gives A = 1/(2 r).

    Returns
    -------
    A, B : ndarray
        A = cos(angle) / (2 r), B = (1/R_wheel + 1/R_rail) / 2 [1/m] (the rail is straight
        along x).  Hertz theory needs A > 0 and B > 0.
    """
    A = 0.5 * np.cos(contact_angle) / np.asarray(rolling_radius, dtype=float)
    B = 0.5 * (1.0 / np.asarray(wheel_transverse_radius, dtype=float)
               + 1.0 / np.asarray(rail_transverse_radius, dtype=float))
    return A, B


class HertzContact(NamedTuple):
    """Hertz contact of a given normal force (arrays, SI)."""

    a: np.ndarray  #: semi-axis along the rolling direction x [m]
    b: np.ndarray  #: lateral semi-axis [m]
    delta: np.ndarray  #: approach of the two bodies [m]
    hertz_constant: np.ndarray  #: C_h with N = C_h delta^1.5 [N/m^1.5]


def _hertz_mnr(A, B):
    """Exact Hertz m, n, r of curvature sums A, B (the table path is
    :func:`point_contact_data`)."""
    ratio = np.maximum(A, B) / np.minimum(A, B)
    if np.ndim(ratio) == 0 and type(ratio) is np.float64:
        return _exact_mnr(float(ratio))
    return _hertz_of_k(_solve_k(ratio))[1:]


@kernel
def ellipse_point(A, B, m, n, r):
    """Semi-axes (a along x, b lateral) [m] and C_h [N/m^1.5] at REFERENCE_LOAD from the
    Hertz m, n, r of ONE point of curvature sums A, B [1/m]."""
    s = A + B
    c = np.cbrt(3.0 * REFERENCE_LOAD / (4.0 * CONTACT_MODULUS * s))
    if A <= B:
        a, b = m * c, n * c
    else:
        a, b = n * c, m * c
    return a, b, 4.0 * CONTACT_MODULUS / (3.0 * r * np.sqrt(r * s))


@kernel
def _ellipse_all(A, B, m, n, r, out):
    """:func:`ellipse_point` over flat arrays, into the rows of ``out`` (3, n)."""
    for i in range(A.shape[0]):
        out[0, i], out[1, i], out[2, i] = ellipse_point(A[i], B[i], m[i], n[i], r[i])


def _ellipse(A, B, m, n, r):
    """:func:`ellipse_point` at every point of the broadcast arrays."""
    shape, flat = broadcast_flat(A, B, m, n, r)
    out = np.empty((3, flat[0].size))
    _ellipse_all(*flat, out)
    return reshaped(shape, *out)


def hertz_contact(normal_force, A, B):
    """Exact Hertz ellipse, approach and constant (exact eccentricity; not the hot path).

    Parameters
    ----------
    normal_force : array_like
        Normal force N >= 0 [N].
    A, B : array_like
        Curvature sums along the rolling direction and lateral, both > 0 [1/m]
        (see :func:`curvature_sums`).

    Returns
    -------
    HertzContact
        a, b [m] (a along x; the longer semi-axis lies along the smaller curvature sum),
        delta = 3 N K(e) / (2 pi E* a_major) [m], C_h [N/m^1.5] with N = C_h delta^1.5.
    """
    A, B = np.broadcast_arrays(np.asarray(A, dtype=float), np.asarray(B, dtype=float))
    if np.any(A <= 0.0) or np.any(B <= 0.0):
        raise ValueError("Hertz contact needs positive curvature sums A and B")
    m, n, r = _hertz_mnr(A, B)
    a1, b1, ch = _ellipse(A, B, m, n, r)
    load = np.maximum(np.asarray(normal_force, dtype=float), 0.0)
    scale = np.cbrt(load / REFERENCE_LOAD)
    a, b = a1 * scale, b1 * scale
    major = np.maximum(a, b)
    K = 0.5 * math.pi * r * m  # r = 2 K / (pi m)
    with np.errstate(invalid="ignore", divide="ignore"):
        delta = np.where(major > 0.0, 3.0 * load * K / (2.0 * math.pi * CONTACT_MODULUS * major),
                         0.0)
    return HertzContact(a, b, delta, ch)


# ------------------------------------------------------------------------------- Kalker
#: Slenderness g = min(a/b, b/a) [1] below which the asymptotic expressions hold (Kalker's
#: table ends at g = 0.1 on both sides).
KALKER_TABLE_END = 0.1
#: Kalker 1990 C11, C22, C23, C33 at nu = 0.25 against x = g = a/b (0.1 ... 1.0), then
#: x = 2 - b/a (b/a = 0.8 ... 0.1); a along the rolling direction.  x = 0.2 ... 1.8:
#: REFERENCE.md section 2 (Kalker 1990 tables).  C11, C22, C23 at g = 0.1 (x = 0.1 and 1.9):
#: Kalker 1990, Table E.3 (nu = 0.25 column), as held in E.A.H. Vollebregt's CONTACT program,
#: GitHub eve70a/CONTACT, src/m_hertz.f90, subroutine linrol (commit 6a9d48e0ee2c); a/b = 0.1:
#: 3.31, 2.52, 0.473; b/a = 0.1: 11.7, 12.8, 14.6.  That source holds no C33 and none was
#: found for g = 0.1: C33 keeps its g = 0.2 values below 0.2 (``kalker_coefficients``).
_KALKER = _Table([0.1, *np.linspace(0.2, 1.8, 9), 1.9], [
    [3.31, 3.37, 3.53, 3.72, 3.91, 4.12, 4.36, 4.78, 5.57, 7.78, 11.7],
    [2.52, 2.63, 2.88, 3.14, 3.41, 3.67, 3.99, 4.50, 5.48, 8.14, 12.8],
    [0.473, 0.603, 0.823, 1.03, 1.25, 1.47, 1.75, 2.23, 3.24, 6.63, 14.6],
    [4.27, 4.27, 2.32, 1.68, 1.37, 1.19, 1.04, 0.892, 0.747, 0.601, 0.601],
])


@kernel
def table_interval(xp, x):
    """Interval i of increasing nodes ``xp`` that holds ``x`` clamped to [xp[0], xp[-1]]
    (the number of inner nodes <= x, as ``_Table``), and the clamped x."""
    n = xp.shape[0]
    x = min(max(x, xp[0]), xp[n - 1])
    lo, hi = 0, n - 2
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if xp[mid] <= x:
            lo = mid
        else:
            hi = mid - 1
    return lo, x


@kernel
def kalker_asymptote(g, long_in_x, nu):
    """Kalker's slender-ellipse asymptotes C11, C22, C23 of ONE slenderness ``g`` [1]
    (``long_in_x``: a > b) at Poisson's ratio ``nu`` (:func:`kalker_asymptotes`)."""
    pi = math.pi
    ln4 = math.log(4.0)
    if long_in_x:
        L = np.log(16.0 / g**2)
        S = L - 2.0 * nu
        W = (1.0 - nu) * L + 2.0 * nu
        return (2.0 * pi / (S * g) * (1.0 + (3.0 - ln4) / S),
                2.0 * pi / (g * W) * (1.0 + (1.0 - nu) * (3.0 - ln4) / W),
                2.0 * pi / (3.0 * g**1.5 * ((1.0 - nu) * L - 2.0 + 4.0 * nu)))
    return (pi**2 / (4.0 * (1.0 - nu)), 0.25 * pi**2,
            pi * np.sqrt(g) / (3.0 * (1.0 - nu)) * (1.0 + nu * (np.log(16.0 / g) - 5.0)))


@kernel
def kalker_point(a, b, kalker):
    """Kalker's f11 [N], f22 [N], f23 [N.m], f33 [N.m^2] of ONE ellipse of semi-axes a (along
    x), b [m] (:func:`kalker_coefficients`, whose Notes give the method); ``kalker`` is
    :data:`KALKER_TABLE`."""
    kx, kf, ks, scales = kalker
    g = a / b
    long_in_x = g > 1.0
    j, xg = table_interval(kx, 2.0 - 1.0 / g if long_in_x else g)
    c11 = kf[0, j] + ks[0, j] * (xg - kx[j])
    c22 = kf[1, j] + ks[1, j] * (xg - kx[j])
    c23 = kf[2, j] + ks[2, j] * (xg - kx[j])
    c33 = kf[3, j] + ks[3, j] * (xg - kx[j])
    slender = min(g, 1.0 / g)
    if slender < KALKER_TABLE_END:
        a11, a22, a23 = kalker_asymptote(slender, long_in_x, POISSON_RATIO)
        weight = slender / KALKER_TABLE_END
        col = 1 if long_in_x else 0
        c11 = a11 * (1.0 + (scales[0, col] - 1.0) * weight)
        c22 = a22 * (1.0 + (scales[1, col] - 1.0) * weight)
        c23 = a23 * (1.0 + (scales[2, col] - 1.0) * weight)
    ab = a * b
    gab = SHEAR_MODULUS * ab
    return gab * c11, gab * c22, gab * np.sqrt(ab) * c23, gab * ab * c33


@kernel
def _kalker_all(a, b, kalker, out):
    """:func:`kalker_point` over flat arrays, into the rows of ``out`` (4, n)."""
    for i in range(a.shape[0]):
        out[0, i], out[1, i], out[2, i], out[3, i] = kalker_point(a[i], b[i], kalker)


def kalker_asymptotes(g, long_in_x, nu=POISSON_RATIO):
    """Kalker's slender-ellipse asymptotes of C11, C22, C23 as g -> 0 (Kalker 1990).

    Parameters
    ----------
    g : array_like
        Slenderness min(a/b, b/a) > 0 [1].
    long_in_x : array_like of bool
        True where a > b (the ellipse long along the rolling direction, g = b/a).
    nu : float
        Poisson's ratio [1].

    Returns
    -------
    C11, C22, C23 : ndarray
        a < b: C11 = pi^2 / (4 (1 - nu)), C22 = pi^2 / 4,
        C23 = pi sqrt(g) / (3 (1 - nu)) (1 + nu (ln(16/g) - 5));
        a > b, with L = ln(16 / g^2): C11 = 2 pi / ((L - 2 nu) g) (1 + (3 - ln 4) / (L - 2 nu)),
        C22 = 2 pi / (g W) (1 + (1 - nu)(3 - ln 4) / W), W = (1 - nu) L + 2 nu,
        C23 = 2 pi / (3 g^1.5 ((1 - nu) L - 2 + 4 nu)).
        These are the asymptotic rows of Kalker 1990, Table E.3, as E.A.H. Vollebregt's
        CONTACT program uses them below g = 0.1 (eve70a/CONTACT, src/m_hertz.f90, linrol).
        Asymptotes of g -> 0: within 4 % of the table at g = 0.1 (nu = 0.25).
    """
    shape, (g, long_in_x) = broadcast_flat(g, long_in_x)
    point = getattr(kalker_asymptote, "py_func", kalker_asymptote)   # plain: no compile
    out = np.array([point(gi, li != 0.0, nu) for gi, li in zip(g, long_in_x)],
                   dtype=float).reshape(-1, 3).T
    return reshaped(shape, *out)


def _asymptote_scales():
    """Table / asymptote of C11, C22, C23 at g = KALKER_TABLE_END: (3, 2) [a<b, a>b]."""
    end = KALKER_TABLE_END
    table = _KALKER(np.array([end, 2.0 - end]))[:3]
    asym = np.array(kalker_asymptotes(np.array([end, end]), np.array([False, True])))
    return table / asym


_ASYMPTOTE_SCALE = _asymptote_scales()


def kalker_coefficients(a, b):
    """Kalker linear creep coefficients of a contact ellipse (Kalker 1990, nu = 0.25).

    Parameters
    ----------
    a, b : array_like
        Semi-axes along the rolling direction and lateral, > 0 [m].

    Returns
    -------
    f11, f22, f23, f33 : ndarray
        Longitudinal [N], lateral [N], lateral/spin [N.m] and spin [N.m^2] coefficients,
        G a b C11, G a b C22, G (ab)^1.5 C23, G (ab)^2 C33.

    Notes
    -----
    For 0.1 <= a/b <= 10 the C are Kalker's table (``_KALKER``), linear in a/b for a <= b and
    in b/a for a > b.  For g = min(a/b, b/a) < 0.1 (the flange's slender ellipse: b/a about
    0.05-0.1) C11, C22, C23 follow Kalker's asymptotes (:func:`kalker_asymptotes`), scaled
    to meet the table at g = 0.1: C = C_asym(g) (1 + (s - 1) g / 0.1), s = C_table(0.1) /
    C_asym(0.1) (1.00-1.05 at nu = 0.25; the linear fade of s is our choice of junction),
    so they are continuous at g = 0.1 and tend to Kalker's asymptotes as g -> 0.  C33
    (which no creep law's force uses) holds its g = 0.2 value below g = 0.2: no source of
    C33 at g = 0.1 was found.
    """
    shape, (a, b) = broadcast_flat(a, b)
    out = np.empty((4, a.size))
    _kalker_all(a, b, KALKER_TABLE, out)
    return reshaped(shape, *out)


# ------------------------------------------------- the same at one point, compiled kernels
#: The import-time Hertz table of ``contact_data`` as (nodes, values, slopes) for
#: :func:`point_contact_data`: ln m, ln n, ln r against ln(curvature ratio).
HERTZ_TABLE = (_HERTZ.xp, _HERTZ.fp, np.ascontiguousarray(_HERTZ.slope))
#: Kalker's table of :func:`kalker_coefficients` as (nodes, values, slopes, the (3, 2)
#: table/asymptote scales at g = KALKER_TABLE_END) for :func:`point_contact_data`.
KALKER_TABLE = (_KALKER.xp, _KALKER.fp, np.ascontiguousarray(_KALKER.slope),
                np.ascontiguousarray(_ASYMPTOTE_SCALE))


@kernel
def point_contact_data(A, B, hertz, kalker):
    """:func:`contact_data` (the table path, ``exact=False``) of ONE point of curvature
    sums A, B > 0 [1/m]: the nine fields of :class:`ContactData` (A, B, C_h, a_ref, b_ref,
    f11_ref, f22_ref, f23_ref, f33_ref) as floats.  ``hertz`` is :data:`HERTZ_TABLE` (ln m,
    ln n, ln r against ln(curvature ratio), linear, clamped), ``kalker``
    :data:`KALKER_TABLE`."""
    hx, hf, hs = hertz
    ratio = max(A, B) / min(A, B)
    i, lx = table_interval(hx, np.log(ratio))
    m = np.exp(hf[0, i] + hs[0, i] * (lx - hx[i]))
    n = np.exp(hf[1, i] + hs[1, i] * (lx - hx[i]))
    r = np.exp(hf[2, i] + hs[2, i] * (lx - hx[i]))
    a, b, ch = ellipse_point(A, B, m, n, r)
    f11, f22, f23, f33 = kalker_point(a, b, kalker)
    return (A, B, ch, a, b, f11, f22, f23, f33)


@kernel
def _contact_all(A, B, hertz, kalker, out):
    """:func:`point_contact_data` over flat arrays, into the rows of ``out`` (9, n)."""
    for i in range(A.shape[0]):
        (out[0, i], out[1, i], out[2, i], out[3, i], out[4, i], out[5, i], out[6, i],
         out[7, i], out[8, i]) = point_contact_data(A[i], B[i], hertz, kalker)


# ------------------------------------------------------------------------- contact data
class ContactData(NamedTuple):
    """Normal-contact stiffness and creep data of contact points of fixed curvature.

    Fields are arrays (or floats) broadcastable with the normal forces; the scalable ones
    are stored at ``REFERENCE_LOAD`` = 1 N.
    """

    A: np.ndarray  #: curvature sum along the rolling direction [1/m]
    B: np.ndarray  #: lateral curvature sum [1/m]
    hertz_constant: np.ndarray  #: C_h, N = C_h delta^1.5 [N/m^1.5]
    a_ref: np.ndarray  #: semi-axis along x at 1 N [m]; a = a_ref N^(1/3)
    b_ref: np.ndarray  #: lateral semi-axis at 1 N [m]
    f11_ref: np.ndarray  #: f11 at 1 N [N]; f11 = f11_ref N^(2/3)
    f22_ref: np.ndarray  #: f22 at 1 N [N]; scales as N^(2/3)
    f23_ref: np.ndarray  #: f23 at 1 N [N.m]; scales as N
    f33_ref: np.ndarray  #: f33 at 1 N [N.m^2]; scales as N^(4/3)

    def creep_coefficients(self, normal_force):
        """Kalker f11 [N], f22 [N], f23 [N.m], f33 [N.m^2] at ``normal_force`` [N] (0 if <= 0)."""
        s = np.cbrt(np.maximum(normal_force, 0.0) / REFERENCE_LOAD)
        s2 = s * s
        return self.f11_ref * s2, self.f22_ref * s2, self.f23_ref * s2 * s, self.f33_ref * s2 * s2

    def semi_axes(self, normal_force):
        """Semi-axes (a along x, b lateral) [m] at ``normal_force`` [N]; 0 if N <= 0."""
        s = np.cbrt(np.maximum(normal_force, 0.0) / REFERENCE_LOAD)
        return self.a_ref * s, self.b_ref * s

    def normal_force(self, penetration):
        """Hertz normal force C_h delta^1.5 [N] of the approach ``penetration`` [m] (0 if <= 0)."""
        d = np.maximum(penetration, 0.0)
        return self.hertz_constant * d * np.sqrt(d)

    def approach(self, normal_force):
        """Approach delta = (N / C_h)^(2/3) [m] of ``normal_force`` [N] (0 if N <= 0)."""
        q = np.cbrt(np.maximum(normal_force, 0.0) / self.hertz_constant)
        return q * q

    def stiffness(self, penetration):
        """Tangent stiffness dN/d delta = 1.5 C_h delta^0.5 [N/m] at ``penetration`` [m]."""
        return 1.5 * self.hertz_constant * np.sqrt(np.maximum(penetration, 0.0))


def contact_data(A, B, exact=False):
    """:class:`ContactData` of curvature sums A, B > 0 [1/m].

    ``exact=False`` (hot path) takes m, n, r from the import-time table (relative error
    < 1e-6); ``exact=True`` solves for the eccentricity (for precomputed constants).
    """
    if exact:
        A = np.asarray(A, dtype=float)
        B = np.asarray(B, dtype=float)
        a, b, ch = _ellipse(A, B, *_hertz_mnr(A, B))
        return ContactData(A, B, ch, a, b, *kalker_coefficients(a, b))
    shape, (A, B) = broadcast_flat(A, B)
    out = np.empty((9, A.size))
    _contact_all(A, B, HERTZ_TABLE, KALKER_TABLE, out)
    return ContactData(*reshaped(shape, *out))


# ----------------------------------------------------------------------------- profiles
class TreadGeometry(NamedTuple):
    """Tread contact of each wheel: arrays of the shape of ``shift``."""

    rolling_radius: np.ndarray  #: [m]
    contact_angle: np.ndarray  #: [rad], positive tilting towards the track centre
    contact: ContactData  #: curvature sums, Hertz constant, creep data
    drop: np.ndarray  #: [m] lowering that restores contact from the zero-shift height

    def creep_coefficients(self, normal_force):
        """Kalker coefficients at the tread normal force [N] (see ContactData)."""
        return self.contact.creep_coefficients(normal_force)


class FlangeGeometry(NamedTuple):
    """Flange contact, the same for every wheel (floats)."""

    angle: float  #: flange contact angle [rad]
    rolling_radius: float  #: rolling radius at the flange contact [m]
    clearance: float  #: shift at which the flange touches [m]
    contact: ContactData  #: curvature sums, Hertz constant, creep data

    def creep_coefficients(self, normal_force):
        """Kalker coefficients at the flange normal force [N] (see ContactData)."""
        return self.contact.creep_coefficients(normal_force)


class CentredGeometry(NamedTuple):
    """Linear contact geometry of a centred wheelset (``centred_geometry`` of a profile)."""

    equivalent_conicity: float  #: gamma_e = (r_L - r_R) / (2 y) [1]
    contact_angle: float  #: delta0 at zero shift [rad]
    contact_angle_slope: float  #: d delta / du per wheel [rad/m]; delta_L - delta_R = 2 slope y
    gravitational_stiffness: float  #: -dY/dy of the normal forces at the axle load [N/m]
    roll_coefficient: float  #: wheelset roll per lateral displacement from the drops [rad/m]


def messouci_roll_coefficient(contact_angle, half_gauge, rolling_radius):
    """Roll coefficient Gamma = gamma0 / (e0 - r0 gamma0) [rad/m] (Messouci, eq. 2b).

    ``contact_angle`` gamma0 [rad], ``half_gauge`` e0 [m], ``rolling_radius`` r0 [m]: the
    wheelset roll psi = Gamma y of a wheelset displaced by y on its rails.
    """
    return contact_angle / (half_gauge - rolling_radius * contact_angle)


def _fail(name, value, problem, allowed):
    """One-line ParameterError naming parameter ``contact.<name>`` and its value."""
    return ParameterError(
        f"parameter 'contact.{name}' = {value!r} {problem}; allowed: {allowed}")


def _check(name, value, ok, allowed):
    """``value`` as a float if ``ok(value)``, else ParameterError naming ``contact.<name>``."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise _fail(name, value, "is not a number", allowed) from None
    if math.isnan(number) or not ok(number):
        raise _fail(name, value, "is not allowed", allowed)
    return number


def _check_radii(wheel_name, wheel_radius, rail_name, rail_radius):
    """Profile radii [m]: nonzero, convex-dominated (1/R_wheel + 1/R_rail > 0)."""
    rw = _check(wheel_name, wheel_radius, lambda v: v != 0.0, "nonzero [m], inf for straight")
    rr = _check(rail_name, rail_radius, lambda v: v != 0.0, "nonzero [m], inf for straight")
    if 1.0 / rw + 1.0 / rr <= 0.0:
        raise _fail(wheel_name, rw, f"with {rail_name} = {rr!r} gives a non-Hertzian "
                    "(conformal or concave) contact", "1/wheel radius + 1/rail radius > 0")
    return rw, rr


class _FlangedProfile:
    """Flange data shared by the profiles (see :class:`ConicalFlangedProfile`)."""

    def __init__(self, r0, flange_clearance, flange_angle, flange_radius_offset,
                 flange_wheel_transverse_radius, flange_rail_transverse_radius):
        self.r0 = r0
        clearance = _check("flange_clearance", flange_clearance, lambda v: 0.0 < v < 0.1,
                           "(0, 0.1) m")
        angle = _check("flange_angle", flange_angle, lambda v: 0.0 < v < _HALF_PI,
                       "(0, pi/2) rad")
        offset = _check("flange_radius_offset", flange_radius_offset,
                        lambda v: 0.0 <= v < 0.1, "[0, 0.1) m")
        radii = _check_radii("flange_wheel_transverse_radius", flange_wheel_transverse_radius,
                             "flange_rail_transverse_radius", flange_rail_transverse_radius)
        radius = r0 + offset
        data = contact_data(*curvature_sums(radius, *radii, angle), exact=True)
        self.flange = FlangeGeometry(angle, radius, clearance,
                                     ContactData(*(float(v) for v in data)))

    def centred_geometry(self, axle_load, half_gauge, step=1e-4):
        """Linear contact geometry of a wheelset at the centred position.

        Parameters
        ----------
        axle_load : float
            Vertical load W of the wheelset on the rails [N] (W/2 per wheel).
        half_gauge : float
            Half the distance e0 between the nominal contact points [m].
        step : float
            Wheelset lateral displacement of the central differences [m] (0.1 mm: the
            local slopes of a tabulated profile, as ``BogieModel.tread_conicity``).

        Returns
        -------
        CentredGeometry
            From the profile's contact functions at shifts +/- ``step``: the equivalent
            conicity (r_L - r_R) / (2 y) [1], the centred contact angle [rad], its slope
            d delta / du [rad/m], the gravitational stiffness -dY/dy of the normal forces
            W/2 (tan delta(y) - tan delta(-y)) / y at constant vertical wheel loads W/2 [N/m]
            and the roll the contact drops make, (drop(y) - drop(-y)) / (2 e0 y) [rad/m].
        """
        u = np.array([step, -step])
        tread = self.tread(u)
        r, angle, drop = tread.rolling_radius, tread.contact_angle, tread.drop
        tan = np.tan(angle)
        centre = float(self.tread(np.zeros(1)).contact_angle[0])
        return CentredGeometry(
            equivalent_conicity=float(r[0] - r[1]) / (2.0 * step),
            contact_angle=centre,
            contact_angle_slope=float(angle[0] - angle[1]) / (2.0 * step),
            gravitational_stiffness=0.5 * axle_load * float(tan[0] - tan[1]) / step,
            roll_coefficient=float(drop[0] - drop[1]) / (2.0 * half_gauge * step))

    def flange_gap(self, shift):
        """Lateral flange gap, flange_clearance - shift [m] (negative: overlap).

        With a rigid rail the approach normal to the flange face is -gap * sin(flange angle).
        """
        return self.flange.clearance - np.asarray(shift, dtype=float)


class ConicalFlangedProfile(_FlangedProfile):
    """Conical tread with a flange: constant contact angle and curvature sums.

    Parameters
    ----------
    r0 : float
        Nominal rolling radius [m] (Mazilu 2009: 0.445 m).
    conicity : float
        Tread conicity [1]; contact angle arctan(conicity) (Mazilu 2009: 0.124).
    flange_clearance : float
        Shift at which the flange touches [m] (Bettaieb 2012: play 10 mm; S1002 on UIC 60
        at 1435 mm: 6.61 mm, :mod:`flange_data`).
    flange_angle : float
        Flange contact angle [rad] (70 deg, the steepest S1002 flank; 69.6 deg at the first
        flange contact of S1002 on UIC 60).
    flange_radius_offset : float
        Rolling radius at the flange contact minus r0 [m] (S1002 on UIC 60: 12.0 mm; the
        class default 0.010 is a round value of that order).
    wheel_transverse_radius, rail_transverse_radius : float
        Tread cross-section radii [m]: cone ``inf``; UIC 60 rail head crown 0.3 m.
    flange_wheel_transverse_radius, flange_rail_transverse_radius : float
        Flange cross-section radii [m], convex positive: class defaults a straight flange
        flank ``inf`` on the UIC 60 gauge corner 0.013 m; S1002 on UIC 60 touches first
        with its concave 20.5 mm flange root (-0.0205 m, :mod:`flange_data`), which the
        Y32 bogie's parameters use.

    Notes
    -----
    The tread curvature sums use r0 (the rolling radius varies by conicity * shift, under
    0.3 % of A for a 10 mm shift), so the contact data are precomputed once; the flange
    contact is the same for every shift.  Invalid values raise ParameterError naming
    ``contact.<argument>``.
    """

    def __init__(self, r0=0.445, conicity=0.124, flange_clearance=0.010,
                 flange_angle=FLANGE_ANGLE, flange_radius_offset=0.010,
                 wheel_transverse_radius=math.inf, rail_transverse_radius=0.3,
                 flange_wheel_transverse_radius=math.inf, flange_rail_transverse_radius=0.013):
        r0 = _check("r0", r0, lambda v: 0.1 < v < 2.0, "(0.1, 2) m")
        self.conicity = _check("conicity", conicity, lambda v: 0.0 <= v < 1.0, "[0, 1)")
        super().__init__(r0, flange_clearance, flange_angle, flange_radius_offset,
                         flange_wheel_transverse_radius, flange_rail_transverse_radius)
        radii = _check_radii("wheel_transverse_radius", wheel_transverse_radius,
                             "rail_transverse_radius", rail_transverse_radius)
        self.contact_angle = math.atan(self.conicity)
        if self.flange.angle <= self.contact_angle:
            raise _fail("flange_angle", self.flange.angle, "is not steeper than the tread "
                        f"(conicity {self.conicity:g})", "flange_angle > arctan(conicity)")
        data = contact_data(*curvature_sums(r0, *radii, self.contact_angle), exact=True)
        self._scalar_contact = tuple(float(v) for v in data)
        self._shape = None

    def _constants(self, shape):
        """Read-only arrays of the shift-independent fields, cached for the last shape."""
        if shape != self._shape:
            def full(v):
                out = np.full(shape, v)
                out.setflags(write=False)
                return out
            self._angle = full(self.contact_angle)
            self._contact = ContactData(*(full(v) for v in self._scalar_contact))
            self._shape = shape
        return self._angle, self._contact

    def tread(self, shift):
        """Tread contact at ``shift`` [m]: rolling radius r0 + conicity * shift [m], the
        same drop."""
        shift = np.asarray(shift, dtype=float)
        angle, contact = self._constants(shift.shape)
        drop = self.conicity * shift
        return TreadGeometry(self.r0 + drop, angle, contact, drop)


class LinearisedFlangedProfile(_FlangedProfile):
    """Wickens' linearised tread geometry with a flange (module docstring).

    Parameters
    ----------
    r0 : float
        Nominal rolling radius [m] (Mazilu 2009: 0.445 m).
    conicity : float
        Equivalent conicity gamma_e [1] (Mazilu 2009: 0.124): r = r0 + gamma_e u.
    contact_angle : float
        Centred contact angle delta0 [rad], in (0, 1) and below the flange angle (Messouci:
        gamma0 = 0.025; S1002 on UIC 60 at 1:40 about 0.024).  tan(delta0) = gamma_e is the
        cone.
    rail_transverse_radius : float
        Rail head radius R' at the contact [m] (UIC 60 crown 0.3 m; Messouci R' = 0.30 m).
    flange_clearance, flange_angle, flange_radius_offset, flange_wheel_transverse_radius, \
flange_rail_transverse_radius : float
        As for :class:`ConicalFlangedProfile`.

    Notes
    -----
    The wheel radius R follows from gamma_e = tan(delta0) R / (R - R'): concave (R > R')
    for gamma_e > tan(delta0), convex (R < 0) below; ``wheel_transverse_radius`` is -R in
    this module's convention (positive convex).  The lateral curvature sum is then
    (1/R' - 1/R) / 2 = tan(delta0) / (2 gamma_e R') > 0: always Hertzian, conformal as
    tan(delta0) / gamma_e -> 0.  The curvature sums use r0, delta0, R and R' (constant, as
    the cone's).  Beyond the shifts where the contact angle would pass
    +/- the flange angle the end values hold.
    """

    def __init__(self, r0=0.445, conicity=0.124, contact_angle=0.025,
                 rail_transverse_radius=0.3, flange_clearance=0.010,
                 flange_angle=FLANGE_ANGLE, flange_radius_offset=0.010,
                 flange_wheel_transverse_radius=math.inf, flange_rail_transverse_radius=0.013):
        r0 = _check("r0", r0, lambda v: 0.1 < v < 2.0, "(0.1, 2) m")
        self.conicity = _check("conicity", conicity, lambda v: 0.0 < v < 1.0, "(0, 1)")
        angle = _check("contact_angle", contact_angle, lambda v: 0.0 < v < 1.0, "(0, 1) rad")
        rail = _check("rail_profile_radius", rail_transverse_radius,
                      lambda v: 0.0 < v < math.inf, "(0, inf) m")
        super().__init__(r0, flange_clearance, flange_angle, flange_radius_offset,
                         flange_wheel_transverse_radius, flange_rail_transverse_radius)
        if self.flange.angle <= angle:
            raise _fail("flange_angle", self.flange.angle, "is not steeper than the tread "
                        f"(contact angle {angle:g})", "flange_angle > contact_angle")
        self.contact_angle = angle
        self.rail_transverse_radius = rail
        # Wickens' R (positive concave): R / (R - R') = q = gamma_e / tan(delta0), so
        # 1/(R - R') = (q - 1) / R' and R = q R' / (q - 1); in this module's sign convention
        # (positive convex) the wheel's cross-section radius is -R
        q = self.conicity / math.tan(angle)
        self.wheel_transverse_radius = -rail * q / (q - 1.0) if q != 1.0 else math.inf
        #: d delta / du = 1 / ((R - R') cos delta0) [rad/m]
        self.contact_angle_slope = (q - 1.0) / (rail * math.cos(angle))
        k = self.contact_angle_slope
        limit = self.flange.angle
        if k > 0.0:
            self._shift_range = ((-limit - angle) / k, (limit - angle) / k)
        elif k < 0.0:
            self._shift_range = ((limit - angle) / k, (-limit - angle) / k)
        else:
            self._shift_range = (-math.inf, math.inf)
        #: shifts [m] beyond which the end values hold (contact angle at +/- the flange angle)
        self.shift_range = self._shift_range
        data = contact_data(*curvature_sums(r0, self.wheel_transverse_radius, rail, angle),
                            exact=True)
        self._scalar_contact = tuple(float(v) for v in data)
        self._shape = None

    _constants = ConicalFlangedProfile._constants

    def tread(self, shift):
        """Tread contact at ``shift`` [m]: r0 + gamma_e u, delta0 + k u and the drop
        ln(cos delta0 / cos delta) / k (tan(delta0) u for the cone, k = 0)."""
        low, high = self._shift_range
        u = np.minimum(np.maximum(np.asarray(shift, dtype=float), low), high)
        _, contact = self._constants(u.shape)
        k = self.contact_angle_slope
        d0 = self.contact_angle
        if k == 0.0:
            angle, _ = self._constants(u.shape)
            drop = math.tan(d0) * u
        else:
            half = 0.5 * k * u
            angle = d0 + k * u
            # cos d0 - cos d = 2 sin(d0 + k u/2) sin(k u/2): no cancellation for small k u
            drop = -np.log1p(-2.0 * np.sin(d0 + half) * np.sin(half) / math.cos(d0)) / k
        return TreadGeometry(self.r0 + self.conicity * u, angle, contact, drop)


def read_contact_functions(path, parameter="profile_file"):
    """The checked rows (n, 5 or 6) of a contact function file (module docstring) [SI].

    A relative ``path`` not found from the working directory is looked up in the bundled
    ``profiles/`` directory.  Any problem raises ParameterError naming
    ``contact.<parameter>``, the path and what is wrong.
    """
    def fail(problem, allowed="a contact function CSV file (see fmus/common/contact.py)"):
        return _fail(parameter, path, problem, allowed)

    file = Path(path)
    if not path:
        raise fail("is empty")
    if not file.is_absolute() and not file.exists() and (PROFILE_DIR / file).exists():
        file = PROFILE_DIR / file
    try:
        t = read_table(file, (5, 6), "shift, rolling radius, contact angle, wheel and "
                                     "rail transverse curvature[, contact drop]")
    except TableError as err:
        raise fail(str(err)) from None
    checks = (
        (t[:, 1] > 0.0, "has a rolling radius <= 0"),
        (np.abs(t[:, 2]) < _HALF_PI, "has a contact angle outside (-pi/2, pi/2)"),
        (t[:, 3] + t[:, 4] > 0.0, "has wheel + rail transverse curvature <= 0 "
                                  "(not a Hertzian contact)"),
    )
    for good, problem in checks:
        if not np.all(good):
            raise fail(f"{problem} (data row {np.flatnonzero(~good)[0] + 1})")
    if not t[0, 0] <= 0.0 <= t[-1, 0]:
        raise fail(f"shifts {t[0, 0]:g} ... {t[-1, 0]:g} m do not span 0")
    return t


class TabulatedProfile(_FlangedProfile):
    """Tread contact interpolated from a contact function file (format: module docstring).

    Parameters
    ----------
    path : str or path-like
        The CSV file.  A relative path not found from the working directory is looked up
        in the bundled ``profiles/`` directory.  Any problem raises ParameterError naming
        ``contact.profile_file``, the path and what is wrong.
    flange_clearance, flange_angle, flange_radius_offset, flange_wheel_transverse_radius, \
flange_rail_transverse_radius : float
        As for :class:`ConicalFlangedProfile`; r0 is the file's rolling radius at shift 0.
    """

    def __init__(self, path, flange_clearance=0.010, flange_angle=FLANGE_ANGLE,
                 flange_radius_offset=0.010, flange_wheel_transverse_radius=math.inf,
                 flange_rail_transverse_radius=0.013):
        self.path = str(path)
        table = read_contact_functions(self.path)
        self.has_drop = table.shape[1] == 6
        self._table = _Table(table[:, 0], table[:, 1:].T)
        #: the table for the compiled kernels: (shifts, rows of values, slopes), contiguous
        self.kernel_table = (self._table.xp, np.ascontiguousarray(self._table.fp),
                             np.ascontiguousarray(self._table.slope))
        at_zero = self._table(np.float64(0.0))
        r0 = float(at_zero[0])
        self._drop0 = float(at_zero[4]) if self.has_drop else 0.0   # drop 0 at shift 0
        #: the table's contact drop at shift 0 [m] (0 without a drop column)
        self.drop_at_zero = self._drop0
        super().__init__(r0, flange_clearance, flange_angle, flange_radius_offset,
                         flange_wheel_transverse_radius, flange_rail_transverse_radius)

    def tread(self, shift):
        """Tread contact at ``shift`` [m], every field interpolated linearly in the shift;
        without a contact_drop column the drop is r - r0."""
        radius, angle, wheel_curv, rail_curv, *drop = self._table(
            np.asarray(shift, dtype=float))
        A = 0.5 * np.cos(angle) / radius  # as curvature_sums, with curvatures
        B = 0.5 * (wheel_curv + rail_curv)
        drop = drop[0] - self._drop0 if drop else radius - self.r0
        return TreadGeometry(radius, angle, contact_data(A, B), drop)

