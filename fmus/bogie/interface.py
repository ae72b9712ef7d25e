"""Inputs and outputs of the bogie: the wheel-rail interface, the frame, the diagnostics.

The wheel-rail side uses the names of ``railcosim.fmus.common.wheel_rail`` (a bogie connects
to any track FMU with one component-to-component connection each way); the frame side, the
drive torques and the train's motion the car-body-bogie interface of
``railcosim.fmus.common.carbody_bogie`` (``docs/interfaces.md`` §5).
"""

from __future__ import annotations

import numpy as np

from ..common import carbody_bogie as cb
from ..common.model import Variable
from ..common.wheel_rail import SIDES, vehicle_inputs
from .kernels import RESULT_ROWS, SOURCE_FIELDS
from .suspension import FRAME_DOF, WHEELSET_DOF

RAIL_INPUTS = (
    ("rail_lateral", "m", "Lateral position of the {side} rail head under axle {i} (+y: left)"),
    ("rail_vertical", "m", "Vertical position of the {side} rail head under axle {i} (+z: up)"),
    ("rail_lateral_velocity", "m/s", "Lateral velocity of the {side} rail head under axle {i}"),
    ("rail_vertical_velocity", "m/s", "Vertical velocity of the {side} rail head under axle {i}"),
)
AXLE_INPUTS = (
    ("track_roll", "rad", "Roll angle of the rails under axle {i} (+: left rail up)"),
    ("curvature", "1/m", "Design curvature at axle {i} (+: curving left)"),
    ("cant", "rad", "Design cant at axle {i} (+: left rail higher)"),
)
#: the car body's loads on the frame (``carbody_bogie.FRAME_LOADS``)
FRAME_INPUTS = tuple(
    (cb.frame_load_name(n), u, f"Secondary suspension {'force' if u == 'N' else 'moment'} on "
                               f"the frame {d}" + (" (zero: the frame carries the static load "
                                                   "alone)" if n == "force_vertical" else ""))
    for n, u, d in cb.FRAME_LOADS)

#: the train's motion from the car body (``carbody_bogie.TRAIN_MOTION``)
CARBODY_INPUTS = tuple(
    (cb.train_motion_name(n, carbody_side=False), u,
     f"{d[0].upper()}{d[1:]}, from the car body (used when speed.source = 'carbody')")
    for n, u, d in cb.TRAIN_MOTION)

#: per-wheel outputs: name, unit, description, row of ``kernels.RESULT_ROWS`` (the same field
#: of ``contact_forces.ContactResult``) or "y_over_q_mean" (the sliding mean)
WHEEL_OUTPUTS = (
    ("force_lateral", "N", "Lateral force of the {side} wheel of axle {i} on its rail (+y: left)",
     "rail_force_lateral"),
    ("force_vertical", "N", "Vertical force of the {side} wheel of axle {i} on its rail (+z: up; "
                            "a wheel load is negative)", "rail_force_vertical"),
    ("tread_normal_force", "N", "Normal force at the tread contact of the {side} wheel of axle "
                                "{i}", "tread_normal"),
    ("flange_normal_force", "N", "Normal force at the flange contact of the {side} wheel of "
                                 "axle {i}", "flange_normal"),
    ("guiding_force", "N", "Guiding force Y of the {side} wheel of axle {i}: lateral force on "
                           "its rail, positive outwards (towards the flange side)", "guiding"),
    (cb.WHEEL_LOAD[0], cb.WHEEL_LOAD[1], "Vertical load Q of the {side} wheel of axle {i} on "
                                         "its rail (positive down)", "vertical_load"),
    ("y_over_q", "1", "Derailment quotient Y/Q of the {side} wheel of axle {i}", "y_over_q"),
    ("nadal_ratio", "1", "Y/Q over the Nadal limit of the flange angle and friction, {side} "
                         "wheel of axle {i}", "nadal_ratio"),
    ("y_over_q_mean", "1", "Y/Q of the {side} wheel of axle {i}, sliding mean over the last "
                           "derailment.y_over_q_length of track run (EN 14363's 2 m mean; "
                           "instantaneous when the length is 0): what the derailment indicator "
                           "compares with the Nadal limit", "y_over_q_mean"),
    ("flange_contact", "1", "1 while the flange of the {side} wheel of axle {i} touches the rail",
     "flange_contact"),
    ("creepage_longitudinal", "1", "Longitudinal creepage at the tread, {side} wheel of axle {i}",
     "xi_x"),
    ("creepage_lateral", "1", "Lateral creepage at the tread, {side} wheel of axle {i}", "xi_y"),
    ("creepage_spin", "1/m", "Spin creepage at the tread, {side} wheel of axle {i}", "xi_sp"),
    ("rolling_radius", "m", "Rolling radius at the tread contact, {side} wheel of axle {i}",
     "rolling_radius"),
)

#: per-axle traction outputs: name, unit, description (rows of the model's ``axle_traction``)
AXLE_TRACTION_OUTPUTS = (
    ("tractive_force", "N", "Longitudinal force of the rails on wheelset {i} (both wheels, "
                            "tread and flange; + forward: traction, - braking)"),
    ("slip_velocity", "m/s", "Circumferential speed of the wheels of wheelset {i} (mean of "
                             "the two) minus their forward speed: + spinning, - sliding"),
    ("creepage", "1", "Mean longitudinal creepage of the two treads of wheelset {i}, "
                      "positive when driving (the slip velocity over the speed, or over "
                      "contact.creep_reference_speed near standstill)"),
    ("adhesion_used", "1", "Tractive force of wheelset {i} over the friction coefficient times "
                           "its load: the share of the adhesion it uses"),
    ("macro_slip", "1", "1 while wheelset {i} is in macro-slip (its creepage beyond "
                        "slip.macro_creepage: the creep force is saturated)"),
)

WHEELSET_OUTPUTS = (
    ("wheelset.longitudinal", "m", "Longitudinal displacement of wheelset {i}", "x"),
    ("wheelset.lateral", "m", "Lateral displacement of wheelset {i} from the track centre", "y"),
    ("wheelset.vertical", "m", "Vertical displacement of wheelset {i}", "z"),
    ("wheelset.roll", "rad", "Roll angle of wheelset {i}", "roll"),
    ("wheelset.yaw", "rad", "Yaw angle of wheelset {i}", "yaw"),
)


class BogieInterface:
    """Layout of the bogie's input and output vectors for ``n_wheelsets`` wheelsets."""

    def __init__(self, n_wheelsets: int):
        self.nw = nw = n_wheelsets
        ins: list[Variable] = []
        for i in range(1, nw + 1):
            for side in SIDES:
                ins += [Variable(f"axle{i}.{side}.{n}", u, d.format(i=i, side=side))
                        for n, u, d in RAIL_INPUTS]
            ins += [Variable(f"axle{i}.{n}", u, d.format(i=i)) for n, u, d in AXLE_INPUTS]
        ins += [Variable(n, u, d) for n, u, d in FRAME_INPUTS]
        ins += [Variable(cb.drive_torque_name(i), cb.DRIVE_TORQUE[1],
                         f"Drive (+) or brake (-) torque on wheelset {i} about its axle; its "
                         f"reaction goes into the frame through the motor (axle{i}.motor_side)")
                for i in range(1, nw + 1)]
        ins += [Variable(n, u, d) for n, u, d in CARBODY_INPUTS]
        self.input_specs = tuple(ins)
        per_axle_in = 2 * len(RAIL_INPUTS) + len(AXLE_INPUTS)
        self._frame_start = nw * per_axle_in
        self._drive_start = self._frame_start + len(FRAME_INPUTS)
        self._carbody_start = self._drive_start + nw

        outs = list(vehicle_inputs())
        for i in range(1, nw + 1):
            for side in SIDES:
                outs += [Variable(f"axle{i}.{side}.{n}", u, d.format(i=i, side=side))
                         for n, u, d, _ in WHEEL_OUTPUTS]
            outs += [Variable(f"axle{i}.{n}", u, d.format(i=i)) for n, u, d, _ in WHEELSET_OUTPUTS]
            outs.append(Variable(f"axle{i}.wheelset.lateral_acceleration", "m/s2",
                                 f"Lateral acceleration of wheelset {i}"))
            outs += [Variable(f"axle{i}.{n}", u, d.format(i=i))
                     for n, u, d in AXLE_TRACTION_OUTPUTS]
        # the frame's motion for the car body (``carbody_bogie.FRAME_MOTION``): positions,
        # then rates, in the order of the states (``_output_gather``)
        n_frame = len(FRAME_DOF)
        outs += [Variable(cb.frame_motion_name(n), u, f"Frame {d} (from static equilibrium)")
                 for n, u, d in cb.FRAME_MOTION[:n_frame]]
        outs += [Variable(cb.frame_motion_name(n), u, f"Frame {d}")
                 for n, u, d in cb.FRAME_MOTION[n_frame:]]
        outs.append(Variable("frame.lateral_acceleration", "m/s2",
                             "Lateral acceleration of the frame centre"))
        outs.append(Variable("derailment", "1", "1 when a wheel is unloaded (tread normal force "
                             "below derailment.unload_fraction of the static wheel load) or its "
                             "Y/Q, sliding mean over derailment.y_over_q_length of track, "
                             "exceeds the Nadal limit"))
        outs.append(Variable("max_nadal_ratio", "1", "Largest y_over_q_mean of all wheels over "
                             "the Nadal limit (the derailment indicator fires above 1)"))
        outs.append(Variable("contact.friction_coefficient", "1", "Friction coefficient of the "
                             "creep law at the present speed (contact.friction_law)"))
        self.output_specs = tuple(outs)

        # index arrays of the hot path: inputs per wheel (ws1 L, ws1 R, ws2 L, ...), outputs
        # gathered from one source vector (``kernels.bogie_outputs``)
        axle = np.repeat(np.arange(nw) * per_axle_in, 2)      # first input of each wheel's axle
        rail = axle + np.tile([0, len(RAIL_INPUTS)], nw)     # first input of each wheel's rail
        self._rail_index = np.array([rail + k for k in range(len(RAIL_INPUTS))]
                                    + [axle + 2 * len(RAIL_INPUTS)])   # + track_roll
        self._drive_index = self._drive_start + np.repeat(np.arange(nw), 2)
        first = np.arange(nw) * per_axle_in + 2 * len(RAIL_INPUTS)
        self._curvature_index = first + 1
        self._cant_index = first + 2
        self._output_index = self._output_gather()
        assert self._output_index.size == len(self.output_specs)

    def _output_gather(self) -> np.ndarray:
        """Positions in the source vector of ``kernels.bogie_outputs`` of every output.

        Source: speed, position, derailment, max_nadal_ratio, friction coefficient, then
        each row of ``kernels.RESULT_ROWS`` for all wheels, then every wheel's sliding mean
        of Y/Q, then q (from the equilibrium), v and the accelerations, then each row of
        ``AXLE_TRACTION_OUTPUTS`` for all axles.
        """
        nw = self.nw
        nwh = 2 * nw
        nq = len(FRAME_DOF) + (len(WHEELSET_DOF) + 2) * nw
        fields = SOURCE_FIELDS    # after speed, position, derailment, max Y/Q, friction
        mean0 = fields + len(RESULT_ROWS) * nwh
        q0 = mean0 + nwh
        v0, a0 = q0 + nq, q0 + 2 * nq
        t0 = q0 + 3 * nq
        row = {f: fields + RESULT_ROWS.index(f) * nwh for f in RESULT_ROWS}
        row["y_over_q_mean"] = mean0
        ws = len(FRAME_DOF)
        order = [0, 1]
        for i in range(nw):
            for w in (2 * i, 2 * i + 1):
                order += [row[f] + w for *_, f in WHEEL_OUTPUTS]
            first = ws + len(WHEELSET_DOF) * i
            order += [q0 + first + d for d in range(len(WHEELSET_DOF))]
            order.append(a0 + first + 1)   # lateral acceleration of wheelset i
            order += [t0 + f * nw + i for f in range(len(AXLE_TRACTION_OUTPUTS))]
        order += [q0 + d for d in range(ws)] + [v0 + d for d in range(ws)]   # frame
        order += [a0 + 1, 2, 3, 4]   # frame lateral acceleration, derailment, max Y/Q, mu
        return np.array(order, dtype=np.int64)

    @property
    def output_gather(self) -> np.ndarray:
        """The positions of every output in the source vector of ``kernels.bogie_outputs``
        (``_output_gather``'s docstring)."""
        return self._output_index

    # -- inputs --------------------------------------------------------------------------
    def rails(self, u: np.ndarray) -> np.ndarray:
        """Per wheel (ws1 L, ws1 R, ...): rail lateral and vertical position, their velocities
        and the track roll of its axle, the rows of a (5, n_wheels) array (``RAIL_ROWS`` of
        ``contact_forces``)."""
        return u[self._rail_index]

    def curvature(self, u: np.ndarray) -> np.ndarray:
        """Design curvature [1/m] at each axle (+: curving left)."""
        return u[self._curvature_index]

    def cant(self, u: np.ndarray) -> np.ndarray:
        """Design cant [rad] at each axle (+: left rail higher)."""
        return u[self._cant_index]

    def frame_loads(self, u: np.ndarray) -> np.ndarray:
        return u[self._frame_start:self._frame_start + len(FRAME_INPUTS)]

    def drive_torques(self, u: np.ndarray) -> np.ndarray:
        return u[self._drive_start:self._drive_start + self.nw]

    def carbody(self, u: np.ndarray) -> np.ndarray:
        """Speed [m/s], acceleration [m/s2] and position [m] of the car body."""
        return u[self._carbody_start:self._carbody_start + len(CARBODY_INPUTS)]

    def wheel_drive_torques(self, u: np.ndarray) -> np.ndarray:
        """Half the drive torque of its wheelset on each wheel [N.m]."""
        return u[self._drive_index] / 2.0
