"""The traction controller: the tractive force of every axle at the rail.

``traction.mode``:

* ``"off"``: no force.
* ``"force"``: every axle gets ``traction.force``.
* ``"adhesion"``: every axle is kept at the largest force it can carry (Dumitru et al.,
  section 4, eq 19, with the measured load in place of the computed one)::

      F_i = u mu_a(V) Q_i / (1 + u mu_a(V) k_d)

  u = ``traction.utilisation``; mu_a from ``railcosim.fmus.common.adhesion``
  (``traction.adhesion_law``, ``traction.adhesion_factor``); Q_i the axle's measured load
  (its two wheels' ``vertical_load``); k_d = ``traction.dynamic_reserve``, the extra
  unloading per unit force that a step in force would cause (Dumitru et al.'s dynamic
  unloading -Delta Q_ld = k_d F): the force then equals u mu_a times the design load
  Q_l = Q_i - k_d F_i.  ``traction.distribution = "equal"`` gives every axle the force of
  the lightest one (Dumitru et al.'s start-up rule), ``"individual"`` each axle its own.

In every mode the force rises linearly from 0 over ``traction.ramp_time`` from
``traction.start_time`` (0 = a step) and is limited to ``traction.max_force``.  The drive
torque of an axle is F_i r_0.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from ..common.adhesion import adhesion_coefficient
from ..common.kernels import kernel
from .parameters import DISTRIBUTIONS, TRACTION_MODES

#: integer code of each ``traction.mode`` for the kernels: its place in TRACTION_MODES
MODE_OFF, MODE_FORCE, MODE_ADHESION = (TRACTION_MODES.index(m)
                                       for m in ("off", "force", "adhesion"))
#: positions in ``TractionController.constants``: the mode code, traction.force [N],
#: ramp_time [s], start_time [s], utilisation [1], dynamic_reserve k_d [1], 1 for the
#: "equal" distribution (0 "individual"), max_force [N]
MODE, FORCE, RAMP_TIME, START_TIME, UTILISATION, RESERVE, EQUAL, MAX_FORCE = range(8)
N_CONSTANTS = 8


@kernel
def ramp_share(c: np.ndarray, t: float) -> float:
    """Share [1] of the demanded force applied at time ``t`` [s]; ``c`` the packed
    constants (``TractionController.constants``)."""
    if t < c[START_TIME]:
        return 0.0
    if c[RAMP_TIME] <= 0.0:
        return 1.0
    return min((t - c[START_TIME]) / c[RAMP_TIME], 1.0)


@kernel
def tractive_forces(c: np.ndarray, t: float, mu: float, loads: np.ndarray,
                    out: np.ndarray) -> None:
    """Write into ``out`` the tractive force of every axle [N] at time ``t`` [s] with the
    adhesion coefficient ``mu`` = mu_a(V) [1] under the measured axle ``loads`` [N]
    (positive down): the module docstring's law, Dumitru et al.'s eq 19 in "adhesion"
    mode; ``c`` the packed constants (``TractionController.constants``)."""
    n = loads.shape[0]
    mode = int(c[MODE])
    if mode == MODE_OFF:
        for i in range(n):
            out[i] = 0.0
        return
    share = ramp_share(c, t)
    if mode == MODE_FORCE:
        for i in range(n):
            out[i] = min(c[FORCE], c[MAX_FORCE]) * share
        return
    um = c[UTILISATION] * mu
    lightest = np.min(loads)
    for i in range(n):
        q = lightest if c[EQUAL] != 0.0 else loads[i]
        demand = max(um * q / (1.0 + um * c[RESERVE]), 0.0)
        out[i] = min(demand, c[MAX_FORCE]) * share


class TractionController:
    """Tractive force per axle [N] from time, speed and the measured axle loads."""

    def __init__(self, params: Mapping[str, Any], n_axles: int):
        p = params
        self.mode = p["traction.mode"]
        self.force = p["traction.force"]
        self.ramp_time = p["traction.ramp_time"]
        self.start_time = p["traction.start_time"]
        self.utilisation = p["traction.utilisation"]
        self.law = p["traction.adhesion_law"]
        self.factor = p["traction.adhesion_factor"]
        self.reserve = p["traction.dynamic_reserve"]
        self.equal = p["traction.distribution"] == "equal"
        self.max_force = p["traction.max_force"]
        self.n_axles = n_axles
        if self.mode not in TRACTION_MODES or p["traction.distribution"] not in DISTRIBUTIONS:
            raise ValueError(f"traction.mode = {self.mode!r} (allowed {TRACTION_MODES}) or "
                             f"traction.distribution = {p['traction.distribution']!r} "
                             f"(allowed {DISTRIBUTIONS}) is unknown")
        #: the settings above packed for the kernels (positions MODE, FORCE, ...)
        self.constants = np.array([TRACTION_MODES.index(self.mode), self.force,
                                   self.ramp_time, self.start_time, self.utilisation,
                                   self.reserve, 1.0 if self.equal else 0.0,
                                   self.max_force], dtype=float)

    def ramp(self, t: float) -> float:
        """Share [1] of the demanded force applied at time ``t`` [s]."""
        return ramp_share(self.constants, float(t))

    def adhesion(self, speed: float) -> float:
        """mu_a [1] at ``speed`` [m/s]."""
        return adhesion_coefficient(speed, self.law, self.factor)

    def forces(self, t: float, speed: float, loads: np.ndarray) -> tuple[np.ndarray, float]:
        """Tractive force of every axle [N] and mu_a [1] at time ``t`` [s], ``speed`` [m/s],
        under the measured axle ``loads`` [N] (positive down)."""
        mu = self.adhesion(speed)
        out = np.empty(self.n_axles)
        tractive_forces(self.constants, float(t), float(mu),
                        np.ascontiguousarray(loads, dtype=float), out)
        return out, mu
