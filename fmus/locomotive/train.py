"""The train's longitudinal motion and running resistance (Dumitru et al., section 4).

The train reference moves with the car body at the speed V >= 0.  Its equation of motion
(Dumitru et al.'s eq 18, with the inertia of the bogies left to the bogie FMUs)::

    (m_c + m_rot + m_V (1 + gamma)) dV/dt = F_x + F_e - R_L(V) - R_V(V)

    R_L = R_L0 + R_L2 V^2                    (the vehicle's own resistance)
    R_V = m_V g (r_V0 + r_V2 V^2)            (the wagons')

F_x is the longitudinal force of both bogies' secondary suspension and traction rods on the
body; F_e the input ``train.external_force``, an external longitudinal force on the body
at its centre of gravity (forward positive, 0 unless a steady-state analysis drives it: it
then holds the speed); m_rot the locomotive's rotating parts not carried by the bogie
FMUs; gamma the wagons' rotating-mass coefficient.  The wagons hang on the hook with the force

    F_h = m_V (1 + gamma) dV/dt + R_V,

which acts backwards on the body at the hook height.  R_L and F_e act at the body's centre
of gravity (no pitch moment).

Standstill: resistance never pushes the train backwards.  At V <= 0, unless F_x + F_e
exceeds the resistance R(0), dV/dt = 0 and the resistances are the reactions that hold the
train: R_L and R_V scaled by (F_x + F_e) / R(0) (so an unpowered train at rest has no hook force).
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from ..common.kernels import kernel
from ..common.units import GRAVITY

#: positions in ``TrainMotion.constants``, the packed constants the kernels read:
#: R_L0 [N], R_L2 [N.s2/m2], R_V0 [N], R_V2 [N.s2/m2], m_V (1 + gamma) [kg], the whole
#: longitudinal inertia [kg], R(0) = R_L0 + R_V0 [N]
(LOCO_CONSTANT, LOCO_QUADRATIC, WAGON_CONSTANT, WAGON_QUADRATIC, WAGON_INERTIA, INERTIA,
 STANDSTILL_RESISTANCE) = range(7)
N_CONSTANTS = 7


@kernel
def running_resistance(c: np.ndarray, speed: float) -> tuple[float, float]:
    """R_L and R_V [N] at ``speed`` [m/s] (>= 0) while running; ``c`` the packed constants
    (``TrainMotion.constants``)."""
    v2 = speed * speed
    return (c[LOCO_CONSTANT] + c[LOCO_QUADRATIC] * v2,
            c[WAGON_CONSTANT] + c[WAGON_QUADRATIC] * v2)


@kernel
def train_motion(c: np.ndarray, speed: float, force: float,
                 external: float) -> tuple[float, float, float, float]:
    """dV/dt [m/s2], R_L, R_V and the hook force F_h [N] at ``speed`` [m/s] under the
    longitudinal force ``force`` [N] of the bogies on the body and the ``external`` force
    F_e [N] on the body at its centre of gravity (forward positive); ``c`` the packed
    constants (``TrainMotion.constants``).  Dumitru et al.'s eq 18 while running; held at
    rest the resistances react F_x + F_e (module docstring)."""
    force = force + external
    standstill = c[STANDSTILL_RESISTANCE]
    if speed > 0.0 or force > standstill:
        r_loco, r_wagons = running_resistance(c, max(speed, 0.0))
        accel = (force - r_loco - r_wagons) / c[INERTIA]
        return accel, r_loco, r_wagons, c[WAGON_INERTIA] * accel + r_wagons
    # held at rest: the resistances react F_x
    share = force / standstill if standstill > 0.0 else 0.0
    r_wagons = share * c[WAGON_CONSTANT]
    return 0.0, share * c[LOCO_CONSTANT], r_wagons, r_wagons


class TrainMotion:
    """Running resistance and longitudinal acceleration of the train."""

    def __init__(self, params: Mapping[str, Any]):
        p = params
        self.loco_constant = p["locomotive.resistance_constant"]        # [N]
        self.loco_quadratic = p["locomotive.resistance_quadratic"]      # [N.s2/m2]
        weight = p["wagons.mass"] * GRAVITY
        self.wagon_constant = weight * p["wagons.resistance_constant"]  # [N]
        self.wagon_quadratic = weight * p["wagons.resistance_quadratic"]  # [N.s2/m2]
        #: mass of the wagons with their rotating parts [kg]
        self.wagon_inertia = p["wagons.mass"] * (1.0 + p["wagons.rotating_mass_coefficient"])
        #: everything the longitudinal equation accelerates [kg]
        self.inertia = p["body.mass"] + p["locomotive.rotating_mass"] + self.wagon_inertia
        self.standstill_resistance = self.loco_constant + self.wagon_constant   # R(0) [N]
        #: the constants above packed for the kernels (positions LOCO_CONSTANT, ...)
        self.constants = np.array([self.loco_constant, self.loco_quadratic,
                                   self.wagon_constant, self.wagon_quadratic,
                                   self.wagon_inertia, self.inertia,
                                   self.standstill_resistance], dtype=float)

    def resistance(self, speed: float) -> tuple[float, float]:
        """R_L and R_V [N] at ``speed`` [m/s] (>= 0) while running."""
        return running_resistance(self.constants, float(speed))

    def motion(self, speed: float, force: float,
               external: float = 0.0) -> tuple[float, float, float, float]:
        """dV/dt [m/s2], R_L, R_V and the hook force F_h [N] at ``speed`` [m/s] under the
        longitudinal force ``force`` [N] of the bogies on the body and the ``external``
        force F_e [N] on the body at its centre of gravity (forward positive)."""
        return train_motion(self.constants, float(speed), float(force), float(external))
