"""Creep forces of the wheel-rail contact: the creep laws of the papers, by name.

Each law is written once, at one contact point, as a compiled kernel (:func:`creep_force`,
:func:`saturate`; ``kernels.kernel``) that the models' kernels call; the array functions
below apply it at every point of broadcast arrays.  All quantities are SI.

Sign convention
---------------
Creepages are the slip velocities of the WHEEL relative to the rail at the contact point,
divided by the rolling speed V: ``xi_x`` longitudinal (along the rolling direction x) [1],
``xi_y`` lateral in the contact plane [1] and ``phi`` spin (angular slip velocity about the
contact normal over V) [1/m].  The forces are those of the rail ON THE WHEEL, in the
contact plane, opposite to the slip: the linear Kalker forces are

    Fx = -f11 xi_x,    Fy = -f22 xi_y - f23 phi.

The laws (``contact.creep_law``; :data:`CREEP_LAWS` lists every accepted name)
-----------------------------------------------------------------------------
* ``"mazilu-eq18"``: Mazilu 2009, eq. 18 (Chartet's modified formula) exactly as the paper
  writes it: one creepage coefficient kappa, the longitudinal and lateral creepages, no
  spin,

      Tx = -kappa vx N / sqrt(1 + (kappa v / mu)^2),  Ty = -kappa vy N / sqrt(...),
      v = sqrt(vx^2 + vy^2).

  Mazilu 2009 says kappa is "determined in accordance to Kalker's theory".  Kalker's linear
  theory (Kalker 1990: Fx = -f11 xi_x, Fy = -f22 xi_y, f11 = G a b C11, f22 = G a b C22)
  has two coefficients where eq. 18 has one, kappa N; they differ by C11/C22 = 1.12 ... 1.18
  on a tread ellipse (a/b = 0.5 ... 1).  We take kappa N as their mean,

      kappa = (f11 + f22) / (2 N),

  at the contact's own ellipse and load (so kappa falls as N^(-1/3), the Hertz scaling of
  f / N), which makes eq. 18's linear slope within +/- 8 % of Kalker's in both directions.
  ``kappa`` > 0 in :func:`creep_law` replaces it by that constant value (Chartet's formula
  with a fixed coefficient).
* ``"kalker-eq18"`` (old name ``"mazilu"``, kept as an alias): Kalker's linear forces with
  spin (f11, f22, f23), their resultant saturated by eq. 18's form: with Kalker's
  coefficients in place of Mazilu's kappa, kappa v N is the linear resultant |F_lin|, hence
  F = F_lin / sqrt(1 + (|F_lin| / (mu N))^2).
* ``"kalker-johnson-vermeulen"`` (old name ``"johnson-vermeulen"``, an alias): the same
  linear forces saturated by Johnson and Vermeulen's law as used by Bettaieb 2012:
  |F| = mu N (t - t^2/3 + t^3/27) for t = |F_lin| / (mu N) <= 3, else mu N.
* ``"polach"``: Polach's method (Polach, Wear 258 (2005) 992-1000, which extends
  Polach, Vehicle System Dynamics 33 suppl. (2000)) with longitudinal and lateral
  creepage (his spin term is not included):

      F = 2 Q mu / pi [kA eps / (1 + (kA eps)^2) + arctan(kS eps)],
      eps = (2/3) C pi a^2 b s / (Q mu) = (pi / 4) |F_K| / (mu Q),
      mu = mu0 [(1 - A) exp(-B w) + A],   w = s V [m/s],
      Fx = -F xi_x / s,  Fy = -F xi_y / s,  s = sqrt(xi_x^2 + xi_y^2),

  with Kalker's C = 3 G c_jj / (8 a), c_jj = sqrt((C11 xi_x/s)^2 + (C22 xi_y/s)^2), so
  that |F_K| = sqrt((f11 xi_x)^2 + (f22 xi_y)^2).  Its linear slope is (kA + kS)/2 times
  Kalker's; the force peaks near mu Q and falls with the slip velocity towards A mu0 Q.

The Kalker-resultant laws scale both components by one factor, so the resultant keeps the
direction of the linear force; every law stays below its friction limit mu N.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .kernels import kernel
from .model import ParameterError


@kernel
def saturate(law, fx_lin, fy_lin, mu_n):
    """The saturation of the Kalker resultant at ONE point: law 0 Mazilu 2009 eq. 18's form,
    F_lin / sqrt(1 + t^2), law 1 Johnson-Vermeulen, F_lin (1 - t/3 + t^2/27) for t <= 3,
    F_lin / t beyond, with t = |F_lin| / (mu N) (0 where mu N <= 0, where no force)."""
    positive = 1.0 if mu_n > 0.0 else 0.0
    t = math.hypot(fx_lin, fy_lin) * (1.0 / mu_n if mu_n > 0.0 else 0.0)
    if law == 0:
        scale = positive / math.sqrt(1.0 + t * t)
    else:
        # |F| / |F_lin| = 1 - t/3 + t^2/27 for t <= 3, 1/t beyond (both 1/3 at t = 3)
        scale = positive * (1.0 - t / 3.0 + t * t / 27.0 if t <= 3.0 else 1.0 / max(t, 3.0))
    return fx_lin * scale, fy_lin * scale


@kernel
def _saturate_all(law, fx_lin, fy_lin, mu_n, fx, fy):
    """:func:`saturate` over flat arrays, into ``fx``, ``fy``."""
    for i in range(fx.shape[0]):
        fx[i], fy[i] = saturate(law, fx_lin[i], fy_lin[i], mu_n[i])


def broadcast_flat(*values):
    """The broadcast shape of ``values`` and each as a flat contiguous float array: the
    arguments of a kernel that applies a point function at every point."""
    arrays = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in values))
    return arrays[0].shape, [np.ascontiguousarray(a).reshape(-1) for a in arrays]


def reshaped(shape, *flat):
    """The flat results of such a kernel in ``shape`` (numpy scalars for a scalar shape)."""
    return tuple(f.reshape(shape)[()] if shape == () else f.reshape(shape) for f in flat)


def _saturated(law, fx_lin, fy_lin, mu_n):
    shape, (fx_lin, fy_lin, mu_n) = broadcast_flat(fx_lin, fy_lin, mu_n)
    fx, fy = np.empty(fx_lin.size), np.empty(fx_lin.size)
    _saturate_all(law, fx_lin, fy_lin, mu_n, fx, fy)
    return reshaped(shape, fx, fy)


def saturate_mazilu(fx_lin, fy_lin, mu_n):
    """Saturated creep force, Mazilu 2009 eq. 18 applied to the Kalker resultant.

    Parameters
    ----------
    fx_lin, fy_lin : array_like
        Linear (Kalker) creep force components [N].
    mu_n : array_like
        Friction limit mu N [N]; no force where mu N <= 0.

    Returns
    -------
    fx, fy : ndarray
        F_lin / sqrt(1 + (|F_lin| / (mu N))^2) [N]: linear for small creepage, |F| -> mu N
        (:func:`saturate` at every point).
    """
    return _saturated(0, fx_lin, fy_lin, mu_n)


def saturate_johnson_vermeulen(fx_lin, fy_lin, mu_n):
    """Saturated creep force, Johnson-Vermeulen law (Bettaieb 2012) on the Kalker resultant.

    Parameters
    ----------
    fx_lin, fy_lin : array_like
        Linear (Kalker) creep force components [N].
    mu_n : array_like
        Friction limit mu N [N]; no force where mu N <= 0.

    Returns
    -------
    fx, fy : ndarray
        Components [N] of |F| = mu N (t - t^2/3 + t^3/27) for t = |F_lin|/(mu N) <= 3 and
        mu N beyond, along F_lin (:func:`saturate` at every point).  The law is monotone
        (d|F|/dt = mu N (1 - t/3)^2).
    """
    return _saturated(1, fx_lin, fy_lin, mu_n)


class PolachParameters(NamedTuple):
    """Parameters of Polach's creep force method (Polach 2005)."""

    k_a: float  #: kA, reduction of Kalker's coefficient in the area of adhesion [1], <= 1
    k_s: float  #: kS, reduction in the area of slip [1], kS <= kA
    mu0: float  #: maximum friction coefficient at zero slip velocity [1]
    ratio: float  #: A = mu_inf / mu0, friction at infinite slip velocity over mu0 [1]
    decay: float  #: B, exponential rate of the friction decrease with slip velocity [s/m]


#: Polach 2005, Table 1, "dry" (the parameters fitted to his measured locomotive creep
#: curves on dry rails): kA = 1, kS = 0.4, mu0 = 0.55, A = 0.4, B = 0.6 s/m.
POLACH_DRY = PolachParameters(k_a=1.0, k_s=0.4, mu0=0.55, ratio=0.4, decay=0.6)

#: Saturation of the Kalker resultant (with spin) by law name.
KALKER_SATURATIONS = {
    "kalker-eq18": saturate_mazilu,
    "kalker-johnson-vermeulen": saturate_johnson_vermeulen,
}
#: Old names of the Kalker-resultant laws, kept for existing scenarios.
LAW_ALIASES = {
    "mazilu": "kalker-eq18",
    "johnson-vermeulen": "kalker-johnson-vermeulen",
}
#: Every accepted value of ``contact.creep_law`` (module docstring).
CREEP_LAWS = ("mazilu-eq18", "kalker-eq18", "kalker-johnson-vermeulen", "polach",
              *LAW_ALIASES)


def mazilu_eq18(f11, f22, xi_x, xi_y, normal_force, mu, kappa=0.0):
    """Mazilu 2009, eq. 18 exactly: one creepage coefficient, no spin.

    Parameters
    ----------
    f11, f22 : array_like
        Kalker coefficients of the contact [N]; kappa N = (f11 + f22)/2 (module docstring).
    xi_x, xi_y : array_like
        Longitudinal and lateral creepages [1].
    normal_force : array_like
        N [N]; no force where N <= 0.
    mu : array_like
        Friction coefficient [1].
    kappa : float
        Creepage coefficient kappa [1]; 0 (default) takes it from Kalker's theory.

    Returns
    -------
    fx, fy : ndarray
        -kappa xi N / sqrt(1 + (kappa |xi| / mu)^2) per component [N].
    """
    return _law_forces(2, f11, f22, 0.0, xi_x, xi_y, 0.0, normal_force, mu, 0.0, kappa,
                       POLACH_DRY)


def polach(f11, f22, xi_x, xi_y, normal_force, speed, parameters=POLACH_DRY, mu0=None):
    """Polach's creep forces (Polach 2005), longitudinal and lateral creepage.

    Parameters
    ----------
    f11, f22 : array_like
        Kalker coefficients of the contact [N] (Polach's C pi a^2 b from Kalker's c_jj).
    xi_x, xi_y : array_like
        Longitudinal and lateral creepages [1].
    normal_force : array_like
        Q [N]; no force where Q <= 0.
    speed : float or array_like
        Rolling speed V [m/s] the creepages are relative to: the slip velocity is w = s V.
    parameters : PolachParameters
        kA, kS, mu0, A, B (default: Polach's dry set, :data:`POLACH_DRY`).
    mu0 : array_like, optional
        Friction at zero slip velocity used where ``parameters.mu0`` is 0 (the friction
        coefficient of the creep law, e.g. a friction law's adhesion).

    Returns
    -------
    fx, fy : ndarray
        -F xi_x / s, -F xi_y / s [N] with F of the module docstring; 0 where Q <= 0, at
        zero creepage or zero friction.
    """
    return _law_forces(3, f11, f22, 0.0, xi_x, xi_y, 0.0, normal_force,
                       0.0 if mu0 is None else mu0, speed, 0.0, parameters)


#: Integer code of each canonical law in the compiled kernels (:func:`creep_force`).
LAW_CODES = {"kalker-eq18": 0, "kalker-johnson-vermeulen": 1, "mazilu-eq18": 2, "polach": 3}


@kernel
def creep_force(law, f11, f22, f23, xi_x, xi_y, phi, normal_force, mu, speed, kappa,
                polach_parameters):
    """Creep forces (fx, fy) [N] of the rail on the wheel at ONE contact point by the law of
    code ``law`` (:data:`LAW_CODES`): the laws of the module docstring, written once for
    the compiled kernels of the models (``kernels.kernel``) and for the array functions of
    this module, which apply it at every point.  The arguments are floats, as for
    :func:`creep_law`'s function: f11, f22 [N], f23 [N.m], xi_x, xi_y [1], phi [1/m],
    normal_force [N], mu [1], speed [m/s] (Polach's slip velocity is s V), ``kappa`` the
    creepage coefficient of ``"mazilu-eq18"`` (0: from f11, f22) and
    ``polach_parameters`` the float array (kA, kS, mu0, A, B [s/m]) of
    :class:`PolachParameters` (mu0 = 0: ``mu``)."""
    load = max(normal_force, 0.0)
    if law == 2:                                   # Mazilu 2009 eq 18, no spin
        kappa_n = 0.5 * (f11 + f22) if kappa <= 0.0 else kappa * load
        return saturate(0, -(kappa_n * xi_x), -(kappa_n * xi_y), mu * load)
    if law == 3:                                   # Polach 2005
        k_a, k_s, mu_zero = polach_parameters[0], polach_parameters[1], polach_parameters[2]
        ratio, decay = polach_parameters[3], polach_parameters[4]
        if mu_zero <= 0.0:
            mu_zero = mu
        s = math.hypot(xi_x, xi_y)
        mu_n = mu_zero * ((1.0 - ratio) * math.exp(-decay * s * abs(speed)) + ratio) * load
        kalker = math.hypot(f11 * xi_x, f22 * xi_y)       # |F_K| = f_jj s
        positive = 1.0 if mu_n > 0.0 else 0.0
        eps = 0.25 * math.pi * kalker * (1.0 / mu_n if mu_n > 0.0 else 0.0)
        # F / |F_K| = (1/2) [kA / (1 + (kA eps)^2) + arctan(kS eps) / eps]: finite at eps = 0
        slip = k_s if eps < 1e-8 else math.atan(k_s * eps) / eps
        per_kalker = positive * 0.5 * (k_a / (1.0 + (k_a * eps) ** 2) + slip)
        # F xi / s = (F / |F_K|) f_jj xi, f_jj = |F_K| / s
        scale = per_kalker * (kalker * (1.0 / s if s > 0.0 else 0.0))
        return -scale * xi_x, -scale * xi_y
    # Kalker's linear forces with spin, saturated (law 0: eq 18's form, 1: Johnson-Vermeulen)
    return saturate(law, -(f11 * xi_x), -(f22 * xi_y) - f23 * phi, mu * load)


@kernel
def _creep_all(law, f11, f22, f23, xi_x, xi_y, phi, normal_force, mu, speed, kappa,
               polach_parameters, fx, fy):
    """:func:`creep_force` over flat arrays, into ``fx``, ``fy``."""
    for i in range(fx.shape[0]):
        fx[i], fy[i] = creep_force(law, f11[i], f22[i], f23[i], xi_x[i], xi_y[i], phi[i],
                                   normal_force[i], mu[i], speed[i], kappa,
                                   polach_parameters)


def _law_forces(law, f11, f22, f23, xi_x, xi_y, phi, normal_force, mu, speed, kappa,
                parameters):
    """:func:`creep_force` of law code ``law`` at every point of the broadcast arrays."""
    shape, flat = broadcast_flat(f11, f22, f23, xi_x, xi_y, phi, normal_force, mu, speed)
    fx, fy = np.empty(flat[0].size), np.empty(flat[0].size)
    _creep_all(law, *flat, float(kappa), np.array(parameters, dtype=float), fx, fy)
    return reshaped(shape, fx, fy)


def canonical_law(law):
    """The canonical name of creep law ``law`` (aliases resolved); ParameterError if unknown."""
    if law not in CREEP_LAWS:
        raise ParameterError(f"parameter 'contact.creep_law' = {law!r} is unknown; allowed: "
                             + ", ".join(repr(k) for k in CREEP_LAWS))
    return LAW_ALIASES.get(law, law)


def creep_law(law="mazilu", kappa=0.0, polach_parameters=POLACH_DRY):
    """The creep force function of law ``law`` with its parameters fixed.

    Parameters
    ----------
    law : str
        A name of :data:`CREEP_LAWS` (module docstring).
    kappa : float
        ``"mazilu-eq18"``: creepage coefficient kappa [1]; 0 takes it from Kalker's f11, f22.
    polach_parameters : PolachParameters
        ``"polach"``: kA, kS, mu0, A, B; mu0 = 0 takes the friction coefficient ``mu``
        passed at each call (``contact.friction`` or a friction law's adhesion) as mu0.

    Returns
    -------
    callable
        ``f(f11, f22, f23, xi_x, xi_y, phi, normal_force, mu, speed)`` -> (fx, fy) [N], the
        arguments as for :func:`creep_forces`.
    """
    code = LAW_CODES[canonical_law(law)]

    def law_forces(f11, f22, f23, xi_x, xi_y, phi, normal_force, mu, speed=0.0):
        return _law_forces(code, f11, f22, f23, xi_x, xi_y, phi, normal_force, mu, speed,
                           kappa, polach_parameters)
    return law_forces


def creep_forces(f11, f22, f23, xi_x, xi_y, phi, normal_force, mu, law="mazilu", speed=0.0):
    """Creep forces on the wheel by the law ``law`` with its default parameters.

    Parameters
    ----------
    f11, f22, f23 : array_like
        Kalker coefficients [N], [N], [N.m] (``ContactData.creep_coefficients``).
    xi_x, xi_y : array_like
        Longitudinal and lateral creepages [1].
    phi : array_like
        Spin creepage [1/m] (used by the Kalker-resultant laws only).
    normal_force : array_like
        Contact normal force N [N]; no force where N <= 0.
    mu : array_like
        Friction (adhesion) coefficient [1] (``"polach"`` uses its own mu0).
    law : str
        A name of :data:`CREEP_LAWS` (default ``"mazilu"``, i.e. ``"kalker-eq18"``).
    speed : float
        Rolling speed [m/s] (``"polach"``: the slip velocity is the creepage times it).

    Returns
    -------
    fx, fy : ndarray
        Longitudinal and lateral creep forces of the rail on the wheel [N] (module
        docstring for the signs); finite for zero creepage and zero load.
    """
    return creep_law(law)(f11, f22, f23, xi_x, xi_y, phi, normal_force, mu, speed)
