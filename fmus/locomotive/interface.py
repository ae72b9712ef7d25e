"""Inputs and outputs of the car body (names of the car-body-bogie interface,
``railcosim.fmus.common.carbody_bogie``, ``docs/interfaces.md`` §5, and the car body spec).

Per bogie B = 1, 2 the body reads the frame's motion (the bogie FMU's ``frame.*`` outputs),
its wheels' vertical loads and the design curvature and cant at its pivot, and sends the
secondary suspension's force and moment on the frame and the drive torque of every axle.
One more input, ``train.external_force`` [N], is a longitudinal force on the body at its
centre of gravity (forward positive, default 0) for a steady-state analysis to drive.
"""

from __future__ import annotations

import numpy as np

from ..common import carbody_bogie as cb
from ..common.carbody_bogie import FRAME_LOADS, FRAME_MOTION, SIDES
from ..common.kernels import kernel
from ..common.model import Variable
from .secondary import DOF, N_DOF

#: body coordinates (states) and their rates, with units
BODY_DOF = (("y", "m"), ("z", "m"), ("roll", "rad"), ("pitch", "rad"), ("yaw", "rad"))
BODY_RATES = (("vy", "m/s"), ("vz", "m/s"), ("roll_rate", "rad/s"),
              ("pitch_rate", "rad/s"), ("yaw_rate", "rad/s"))
#: the input a steady-state or linear analysis drives: name, unit, description
EXTERNAL_FORCE = (
    "train.external_force", "N",
    "External longitudinal force on the car body at its centre of gravity (+: forward), "
    "added to the suspension's F_x in the train's equation of motion (train.py); no pitch "
    "moment.  Not connected in a co-simulation (0); a steady-state analysis sets it to the "
    "pull that holds the train's speed")


@kernel
def sum_axle_loads(u: np.ndarray, wheel_index: np.ndarray, out: np.ndarray) -> None:
    """Write into ``out`` the measured load of every axle [N], bogie 1 axle 1 first: the sum
    of its two wheels' inputs ``u[wheel_index[2 i]]``, ``u[wheel_index[2 i + 1]]``."""
    for i in range(out.shape[0]):
        out[i] = u[wheel_index[2 * i]] + u[wheel_index[2 * i + 1]]


@kernel
def write_outputs(y: np.ndarray, frame_loads: np.ndarray, forces: np.ndarray, radius: float,
                  motion: np.ndarray, body: np.ndarray, extras: np.ndarray) -> None:
    """Fill the output vector ``y`` (``CarBodyInterface.output_specs``) from the 12
    ``frame_loads`` (bogie 1's six, then bogie 2's), the tractive ``forces`` of the 2n axles
    [N], the rolling ``radius`` [m], ``motion`` (speed, acceleration, position), ``body``
    (5 coordinates, 5 rates, lateral and vertical acceleration) and ``extras`` (hook force,
    R_L, R_V, R, axle force, mu_a, design load, total force)."""
    n = forces.shape[0] // 2
    k = 0
    for b in range(2):
        y[k:k + N_DOF] = frame_loads[N_DOF * b:N_DOF * (b + 1)]
        y[k + N_DOF:k + N_DOF + n] = forces[b * n:(b + 1) * n] * radius
        y[k + N_DOF + n:k + N_DOF + 2 * n] = forces[b * n:(b + 1) * n]
        k += N_DOF + 2 * n
    for part in (motion, body, extras):
        y[k:k + part.shape[0]] = part
        k += part.shape[0]


class CarBodyInterface:
    """Layout of the input and output vectors for ``n_axles`` axles per bogie.

    ``static_axle_load`` [N] sets the start value of every wheel load input (half of it),
    so a body whose inputs are not connected carries its static load.
    """

    def __init__(self, n_axles: int, static_axle_load: float):
        self.n_axles = n = n_axles
        ins: list[Variable] = []
        self.frame_index = []          # per bogie: indices of its 12 frame inputs
        self.load_index = []           # per bogie: (n, 2) indices of the wheel loads
        self.curvature_index = []
        self.cant_index = []
        for b in (1, 2):
            start = len(ins)
            ins += [Variable(cb.frame_motion_name(name, b), unit,
                             f"Bogie {b} frame: {text} of its centre of gravity from its "
                             "static place (track frame, measured from its local track)")
                    for name, unit, text in FRAME_MOTION]
            self.frame_index.append(np.arange(start, start + len(FRAME_MOTION)))
            loads = []
            for i in range(1, n + 1):
                for side in SIDES:
                    loads.append(len(ins))
                    ins.append(Variable(
                        cb.wheel_load_name(i, side, b), cb.WHEEL_LOAD[1],
                        f"Vertical load of the {side} wheel of axle {i} of bogie {b} on its "
                        "rail (positive down; start value: half the static axle load, "
                        f"{static_axle_load / 2.0:.6g} N, so an unconnected body is sane)",
                        start=static_axle_load / 2.0))
            self.load_index.append(np.array(loads).reshape(n, 2))
            self.curvature_index.append(len(ins))
            ins.append(Variable(f"bogie{b}.curvature", "1/m",
                                f"Design curvature of the track at the pivot of bogie {b} "
                                "(+: curving left)"))
            self.cant_index.append(len(ins))
            ins.append(Variable(f"bogie{b}.cant", "rad",
                                f"Design cant of the track at the pivot of bogie {b} "
                                "(+: left rail higher)"))
        #: index of the external longitudinal force on the body (``EXTERNAL_FORCE``)
        self.external_force_index = len(ins)
        ins.append(Variable(*EXTERNAL_FORCE))
        self.input_specs = tuple(ins)
        self.all_loads = np.concatenate([ix.reshape(-1) for ix in self.load_index])
        self.curvature_index = np.array(self.curvature_index)
        self.cant_index = np.array(self.cant_index)

        outs: list[Variable] = []
        for b in (1, 2):
            outs += [Variable(cb.frame_load_name(name, b), unit,
                              f"Secondary suspension and traction rods on the frame of bogie "
                              f"{b}, {text}, reduced to the frame's centre of gravity")
                     for name, unit, text in FRAME_LOADS]
            outs += [Variable(cb.drive_torque_name(i, b), cb.DRIVE_TORQUE[1],
                              f"Drive torque on axle {i} of bogie {b}: its tractive force "
                              "times wheel.radius (+: drives forward)") for i in range(1, n + 1)]
            outs += [Variable(f"bogie{b}.axle{i}.tractive_force", "N",
                              f"Tractive force at the rail the controller gives axle {i} of "
                              f"bogie {b}") for i in range(1, n + 1)]
        outs += [Variable(cb.train_motion_name(name, carbody_side=True), unit,
                          f"{text[0].upper()}{text[1:]}") for name, unit, text in cb.TRAIN_MOTION]
        outs += [Variable(f"body.{name}", unit, f"Car body {name} of its centre of gravity "
                          "from the static equilibrium (track frame)") for name, unit in BODY_DOF]
        outs += [Variable(f"body.{name}", unit, f"Car body {name}")
                 for name, unit in BODY_RATES]
        outs += [
            Variable("body.lateral_acceleration", "m/s2", "Lateral acceleration of the car "
                     "body's centre of gravity in the track plane, the uncompensated "
                     "acceleration of a curve included (suspension force over body mass)"),
            Variable("body.vertical_acceleration", "m/s2", "Vertical acceleration of the car "
                     "body's centre of gravity"),
            Variable("hook.force", "N", "Force F_h of the wagons on the draw hook (+: pulling "
                     "back)"),
            Variable("resistance.locomotive", "N", "Running resistance R_L of the vehicle "
                     "itself (at rest: the part of the holding reaction)"),
            Variable("resistance.wagons", "N", "Running resistance R_V of the wagons"),
            Variable("resistance.total", "N", "Total running resistance R_L + R_V"),
            Variable("traction.axle_force", "N", "Tractive force of the lightest-loaded axle: "
                     "the force of every axle with equal distribution"),
            Variable("traction.adhesion_coefficient", "1", "Adhesion coefficient mu_a(V) the "
                     "controller uses"),
            Variable("traction.design_axle_load", "N", "Design axle load Q_l = Q_min - k_d F of "
                     "the lightest axle (Dumitru et al., Table 2)"),
            Variable("traction.total_force", "N", "Sum of the tractive forces of all axles"),
        ]
        self.output_specs = tuple(outs)
        assert len(DOF) == len(FRAME_LOADS)

    def axle_loads(self, u: np.ndarray) -> np.ndarray:
        """Measured load of every axle [N], bogie 1 axle 1 first: sum of its two wheels."""
        out = np.empty(len(self.all_loads) // 2)
        sum_axle_loads(np.ascontiguousarray(u, dtype=float), self.all_loads, out)
        return out

    def assemble_outputs(self, frame_loads: np.ndarray, forces: np.ndarray, radius: float,
                         motion: tuple, body: np.ndarray, extras: tuple) -> np.ndarray:
        """Output vector from the (2, 6) ``frame_loads``, the tractive ``forces`` of the 2n
        axles, ``motion`` (speed, acceleration, position), ``body`` (5 coordinates, 5 rates,
        lateral and vertical acceleration) and ``extras`` (hook force, R_L, R_V, R, axle
        force, mu_a, design load, total force)."""
        y = np.empty(len(self.output_specs))
        write_outputs(y, np.ascontiguousarray(frame_loads, dtype=float).reshape(-1),
                      np.ascontiguousarray(forces, dtype=float), float(radius),
                      np.asarray(motion, dtype=float), np.ascontiguousarray(body, dtype=float),
                      np.asarray(extras, dtype=float))
        return y
