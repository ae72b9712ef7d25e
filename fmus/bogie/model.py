"""Bogie on its wheelsets with wheel-rail contact (Mazilu 2009, section 2).

Coordinates (track frame of ``docs/interfaces.md``: x forward, y left, z up), measured
from the static equilibrium on a centred track:

* frame: x, y, z, roll, pitch, yaw (Mazilu's 5 DOF plus x, which carries traction later);
* wheelset i: x, y, z, roll, yaw and one spin perturbation per wheel (beta_L, beta_R, about
  the axle, on top of the nominal rolling V/r0).  The two wheels are joined by the axle's
  torsional spring and damper: a solid axle, a torsional damper alone (Messouci's
  controlled-creep wheelset) and independent wheels are parameter values.

Mazilu 2009 treats the wheelset's vertical motion and roll as dependent coordinates found
from the contact constraint.  Here they are coordinates too, driven by eqs 8 and 10 with
elastic Hertz contact at the tread and at the flange: the paper's constraint is the limit of
infinite contact stiffness, and the normal forces (and the tread unloading while the flange
is loaded, the bi-contact) follow from the penetration of each wheel into its rail, whose
position comes from the track.

In a curve (design curvature k and cant phi at each axle, from the track) the coordinates
stay measured from the local track: the primary suspension sees each wheelset's local track
turned by k x_i and shifted by k x_i^2 / 2 against the frame's; the creepages get the
kinematic terms of the curve (``contact_forces``); every body feels the uncompensated
lateral acceleration a = V^2 k cos(phi) + g sin(phi) (Bettaieb 2012, eq 2), the frame with
its own mass plus ``static.carried_lateral_share`` of the dead load it carries; the
gyroscopic roll moment includes the track's yaw rate V k.  The rates of k and phi (a
transition) are not inputs: their small inertial and damping terms are neglected.

Under a car body (``speed.source = "carbody"``) the speed, acceleration and position come
from the car body's inputs: every speed-dependent term uses V(t), and the car body's
acceleration a puts -m a on the frame's and the wheelsets' longitudinal coordinates and
-(Is/2) a / r0 on every wheel's spin (the coordinates are measured in the frame moving with
the car body).  A drive torque T on wheelset i is reacted through its traction motor: a
nose-suspended one (``axle{i}.motor_side`` s = +/-1, nose arm e) pushes the frame with
s T / e at x_i + s e and the axle with -s T / e (Dumitru et al., eq 5's lambda0 F0).

Derailment indicator: a wheel unloaded (its tread normal force below
``derailment.unload_fraction`` of the static wheel load, Mazilu 2009's criterion), or a
wheel's Y/Q, averaged over the last ``derailment.y_over_q_length`` of track (2 m, EN 14363's
sliding mean), above the Nadal limit.  The mean is ``criteria.SlidingMean`` over the distance
run (the integral of |V|, so it holds at any speed and either direction), fed with every
wheel's instantaneous Y/Q at the end of each accepted step (``end_step``: a discrete state,
saved and restored with the FMU state, not an ODE state): a flange impact whose Y/Q passes the
Nadal limit over much less than 2 m of track does not climb the rail.

Equations per wheelset (eqs 6-11 of Mazilu 2009, gyroscopic terms included, with the
physically sound reading of the inertias: I_0 = 740 kg m2 for roll and yaw, I_0e = 210 kg m2
the spin inertia, see ``docs/bogie.md``)::

    m0 x''  = sum X + primary          I0 roll'' - Is (V/r0) yaw' = sum (r Y + s e Q) + primary
    m0 y''  = sum Y + primary          I0 yaw''  + Is (V/r0) roll' = sum (-s e X) + primary
    m0 z''  = sum Q - 2Q + primary     Iw beta_j'' = -r X_j + torsion + drive/2
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..common.adhesion import ADHESION_LAWS
from ..common.criteria import SlidingMean
from ..common.model import Model, Parameter, ParameterError, StateGroup, Variable
from ..common.units import GRAVITY
from .contact_forces import RAIL_ROWS, WHEEL_ROWS, WheelRailContact
from .interface import RAIL_INPUTS, WHEEL_OUTPUTS, BogieInterface
from .kernels import (FRICTION_CODES, MI_FIELDS, MR_FIELDS, OR_FIELDS, RESULT_ROWS,
                      FORCE_ROWS, SOURCE_FIELDS, Y_OVER_Q_ROW, bogie_derivatives, bogie_end_step,
                      bogie_forces, bogie_outputs, bogie_rates,
                      friction, model_layout, motion, pack, work_size)
from .parameters import COCO_060EA, COCO_060EA_POSITIONS, Y32_POSITIONS, bogie_parameters
from .suspension import FRAME_DOF, WHEELSET_DOF, primary_matrices

N_FRAME = len(FRAME_DOF)
N_WS = len(WHEELSET_DOF)


class BogieModel(Model):
    """A bogie with ``n_wheelsets`` wheelsets (a class attribute: a build-time choice)."""

    name = "Bogie"
    description = "Bogie frame on wheelsets with wheel-rail contact (Mazilu 2009)"
    role = "bogie"
    #: the communication step of scenarios/y32_defect_2.1mm.toml, the wheel-rail cut with
    #: the implicit interface solve (``docs/coupling.md``) [s]
    default_step = 5e-4
    n_wheelsets = 2
    default_positions: tuple[float, ...] = Y32_POSITIONS
    parameter_set: dict = {}

    @classmethod
    def parameter_specs(cls) -> tuple[Parameter, ...]:
        specs = bogie_parameters(cls.n_wheelsets, cls.default_positions)
        if not cls.parameter_set:
            return specs
        return tuple(dataclasses.replace(s, default=cls.parameter_set.get(s.name, s.default))
                     for s in specs)

    # -- set-up --------------------------------------------------------------------------
    def _build(self) -> None:
        p = self.p
        nw = self.n_wheelsets
        self.x_axles = np.array([p[f"axle{i}.x"] for i in range(1, nw + 1)])
        self.speed = p["speed"]
        self.carbody = p["speed.source"] == "carbody"
        self.n_q = N_FRAME + (N_WS + 2) * nw
        # the sliding mean of every wheel's Y/Q over the track run (discrete state: the
        # buffer, the position of its newest sample [m]; ``end_step``) and the last point
        # the outputs evaluated, (t, x bytes, u bytes, position, rates), whose rates
        # ``derivatives`` and whose position and Y/Q (in ``self._result``) ``end_step`` reuse
        self._y_over_q_mean = SlidingMean(p["derailment.y_over_q_length"], 2 * nw)
        self._mean_position = 0.0
        self._last_point = None
        self._friction_law = p["contact.friction_law"]
        self.contact = WheelRailContact(p, nw)
        self.io = BogieInterface(nw)
        self.input_specs = self.io.input_specs
        self.output_specs = self.io.output_specs
        self.state_specs = self._states()
        # Is V / r0 of the gyroscopic coupling: in the linear matrix at the constant speed,
        # or added at each call at the car body's speed
        self._gyro_per_speed = p["wheelset.spin_inertia"] / p["contact.rolling_radius"]
        self._gyro = self._gyro_per_speed * self.speed
        self._mass = self._mass_vector()
        self._linear = self._linear_matrix()
        self._motor = self._motor_matrix()
        self._inertial = self._inertial_vector()
        # index array into x of the contact kinematics (rows WHEEL_ROWS of contact_forces:
        # wheelset coordinates, their rates, the wheel's spin rate), wheel order ws1 L, ws1 R,
        # ws2 L ...
        ws0 = N_FRAME + N_WS * np.repeat(np.arange(nw), 2)
        self._ispin = N_FRAME + N_WS * nw + np.arange(2 * nw)
        iq = [ws0 + k for k in range(N_WS)]
        self._iwheels = np.array(iq + [i + self.n_q for i in iq] + [self._ispin + self.n_q])
        # curving: indices of the wheelsets' lateral and yaw coordinates and roll, lateral
        # masses feeling the uncompensated acceleration (frame with its carried share)
        ws = N_FRAME + N_WS * np.arange(nw)
        self._ws_lat, self._ws_roll = ws + WHEELSET_DOF.index("y"), ws + WHEELSET_DOF.index("roll")
        self._ws_yaw = ws + WHEELSET_DOF.index("yaw")
        self._ws_x = ws + WHEELSET_DOF.index("x")
        carried = nw * (self.contact.axle_load / GRAVITY - p["wheelset.mass"])
        self._frame_lateral_mass = p["frame.mass"] + p["static.carried_lateral_share"] * max(
            carried - p["frame.mass"], 0.0)
        self._kernel_constants()
        self._static_z = self._static_wheelset_z()   # wheelset z at equilibrium [m]
        # the equilibrium about which the linear forces act (wheelset z at the static
        # penetration); the kernel reads this very array
        self.equilibrium[:] = 0.0
        for i in range(self.n_wheelsets):
            self.equilibrium[N_FRAME + N_WS * i + 2] = self._static_z

    def _kernel_constants(self) -> None:
        """Pack the constants of ``kernels.bogie_rates`` (its docstring) once: the input
        positions from the interface's own accessors applied to 0, 1, 2, ..."""
        p, io, nw = self.p, self.io, self.n_wheelsets
        if self._friction_law not in FRICTION_CODES:
            raise ParameterError(f"parameter 'contact.friction_law' = {self._friction_law!r} "
                                 "is unknown; allowed: "
                                 + ", ".join(repr(k) for k in ADHESION_LAWS))
        # the input positions: the accessors applied to 0., 1., 2., ... (exact integers)
        at = np.arange(len(self.input_specs), dtype=float)
        mi = {"n_wheelsets": nw, "n_q": self.n_q, "carbody": int(self.carbody),
              "friction_law": FRICTION_CODES[self._friction_law],
              "carbody_start": int(io.carbody(at)[0]), "frame_start": int(io.frame_loads(at)[0]),
              "drive_start": int(io.drive_torques(at)[0])}
        mr = {"speed": self.speed, "start_position": p["start_position"],
              "gyro_per_speed": self._gyro_per_speed,
              "frame_lateral_mass": self._frame_lateral_mass,
              "wheelset_mass": p["wheelset.mass"], "axle_load": self.contact.axle_load,
              "friction": self.contact.mu, "adhesion_factor": p["contact.adhesion_factor"]}
        self._mi = pack([mi[k] for k in MI_FIELDS], self._iwheels, io.rails(at),
                        io.curvature(at), io.cant(at), 2.0 * io.wheel_drive_torques(at),
                        self._ws_lat, self._ws_roll, self._ws_yaw, dtype=np.int64)
        self._mr = pack([mr[k] for k in MR_FIELDS], np.zeros(2 * self.n_q), self._mass,
                        self._linear, self._motor, self._inertial, self.x_axles)
        self._kernel_work = np.zeros(work_size(2 * nw))
        layout = getattr(model_layout, "py_func", model_layout)   # plain views, here
        _, arrays, self._work = layout(self._mi, self._mr, self._kernel_work)
        # the equilibrium about which the linear forces act: the kernel reads this view
        self.equilibrium = arrays[0]
        self._kernel_args = (self._mi, self._mr, *self.contact.kernel_arguments,
                             self._kernel_work)
        # the outputs kernel's constants (``kernels.bogie_outputs``): the output gather, the
        # spin positions per wheel and the wheelsets' x positions; OR_FIELDS
        self._n_outputs = len(self.output_specs)
        self._oi = pack(io.output_gather, self._ispin, self._ws_x, dtype=np.int64)
        orr = {"nadal": self.contact.nadal, "unloaded": self.contact.unloaded,
               "r0": self.contact.r0, "macro_creepage": p["slip.macro_creepage"],
               "mean_length": self._y_over_q_mean.length}
        self._or = pack([orr[k] for k in OR_FIELDS])
        self._result = np.zeros((len(RESULT_ROWS), 2 * nw))   # the diagnostics, per wheel
        # the outputs ``selected_outputs`` takes from ``kernels.motion`` alone: output
        # index -> position in its (speed, acceleration, position)
        names = [v.name for v in self.output_specs]
        self._motion_picks = {names.index("vehicle.speed"): 0,
                              names.index("vehicle.position"): 2}
        # the outputs that depend on the sliding mean of Y/Q (the means, the largest Nadal
        # ratio, the derailment flag): their positions in the gather's source vector are 2,
        # 3 and the block of the means after the result rows (kernels.SOURCE_FIELDS)
        nwh = 2 * nw
        first_mean = SOURCE_FIELDS + len(RESULT_ROWS) * nwh
        gather = self._oi[:self._n_outputs]
        self._mean_free = ~((gather == 2) | (gather == 3)
                            | ((gather >= first_mean) & (gather < first_mean + nwh)))
        # the outputs kernels.bogie_forces gives from the rates alone (the speed, the
        # position, the friction and the first FORCE_ROWS result rows: the wheel forces)
        self._force_only = ((gather <= 1) | (gather == 4)
                            | ((gather >= SOURCE_FIELDS)
                               & (gather < SOURCE_FIELDS + FORCE_ROWS * nwh)))
        self._y_over_q = np.empty(nwh)   # end_step's Y/Q (the sliding mean copies it)
        #: ``selected_outputs``' choice per index set (its bytes): the motion rows, the
        #: gather sources for kernels.bogie_forces (an int64 array), or whether every
        #: output is needed with the sliding mean
        self._selections: dict[bytes, list | np.ndarray | bool] = {}

    def _rates(self, t, x, u) -> np.ndarray:
        """[velocities, accelerations] at (t [s], x, u): one call of ``kernels.bogie_rates``,
        which also leaves the contact's arguments (wheels, rails, curvature per wheel), the
        wheel forces, spin torques, diagnostics and (speed, position, friction) in
        ``self._work``."""
        # contiguous float arrays (no copy when they are): the kernel's one compiled signature
        return bogie_rates(float(t), np.ascontiguousarray(x, dtype=float),
                           np.ascontiguousarray(u, dtype=float), *self._kernel_args)

    def _static_wheelset_z(self) -> float:
        """Wheelset height [m] at which the contact carries the static axle load on a centred,
        undeformed track (Newton on the vertical force balance; the tread's spin creep force
        has a small vertical component, so this is not just the Hertz approach)."""
        nwh = 2 * self.n_wheelsets
        rails = np.zeros((len(RAIL_ROWS), nwh))
        wheels = np.zeros((len(WHEEL_ROWS), nwh))

        # at the speed of t = 0 (the car body's start value of its speed input, 0)
        speed = self.motion(0.0, self.default_inputs())[0]
        mu = self.friction(speed)

        def excess(z):
            wheels[WHEEL_ROWS.index("z")] = z
            forces, _ = self.contact.wheel_loads(wheels, rails, speed, None, mu)
            return forces[2].sum() / self.n_wheelsets - self.contact.axle_load

        z = -self.contact.static_penetration()
        for _ in range(50):
            f = excess(z)
            dz = 1e-9
            slope = (excess(z - dz) - f) / -dz
            # no contact yet (slope 0): lower the wheelset by a tenth of a millimetre
            step = -f / slope if slope < 0.0 else -1e-4
            z += step
            if abs(step) < 1e-15:
                break
        if not np.isfinite(z) or abs(excess(z)) > 1e-6 * self.contact.axle_load:
            raise ParameterError(f"{self.name}: no static equilibrium on the rails with the "
                                 f"contact parameters given (wheelset height {z:.3g} m)")
        return z

    def _states(self) -> tuple[Variable, ...]:
        names = [(f"frame.{d}", "rad" if d in ("roll", "pitch", "yaw") else "m")
                 for d in FRAME_DOF]
        for i in range(1, self.n_wheelsets + 1):
            names += [(f"axle{i}.wheelset.{d}", "rad" if d in ("roll", "yaw") else "m")
                      for d in WHEELSET_DOF]
        for i in range(1, self.n_wheelsets + 1):
            names += [(f"axle{i}.left.spin", "rad"), (f"axle{i}.right.spin", "rad")]
        pos = [Variable(n, u, f"{n} (from static equilibrium)") for n, u in names]
        vel = [Variable(n + "_rate", u + "/s", f"rate of {n}") for n, u in names]
        return tuple(pos + vel)

    def _declare_state_groups(self) -> tuple[StateGroup, ...]:
        """frame (6) and wheelsets (5 each) positions, the wheels' spin angles (axle 1 left,
        right, axle 2 ...) and their rates in the same order."""
        nw, nq = self.n_wheelsets, self.n_q
        ws, spin = N_FRAME, N_FRAME + N_WS * nw
        groups = []
        for offset, kind, spin_kind, suffix in ((0, "position", "spin", ""),
                                                (nq, "velocity", "spin_rate", ".rates")):
            rate_of = (lambda name: name) if offset else (lambda name: "")
            groups += [
                StateGroup("frame" + suffix, kind, slice(offset, offset + ws), rate_of("frame")),
                StateGroup("wheelsets" + suffix, kind, slice(offset + ws, offset + spin),
                           rate_of("wheelsets")),
                StateGroup("wheel.spin" + suffix, spin_kind, slice(offset + spin, offset + nq),
                           rate_of("wheel.spin")),
            ]
        return tuple(groups)

    def _declare_output_dependencies(self) -> dict[str, tuple[str, ...]]:
        """Direct feed-through of ``outputs`` (``kernels.bogie_rates``, ``contact_forces``),
        for every parameter value.

        Wheel w (axle i, side s) sees its rail (``axle{i}.{s}.rail_*``), the track roll and
        the design curvature of its axle and the running speed, which is
        ``carbody.speed`` when ``speed.source = "carbody"`` (the friction coefficient of a
        speed-dependent law too).  Of these its contact outputs take: the rolling radius,
        the flange force and flange contact the rail's lateral position (the wheel's shift);
        the tread normal force also the rail's height and roll (penetration, contact
        angle); the longitudinal creepage the shift, the curvature (V e k) and the speed;
        the lateral creepage the shift, the rail's velocities, the roll and the speed; the
        spin creepage the shift (the contact angle of a tabulated profile), the roll, the
        curvature and the speed; the forces, Y/Q and the Nadal ratio all of them.  The
        axle's mean creepage (and its macro-slip flag) has no curvature: the two wheels'
        terms -/+ e V k cancel.  The sliding mean of Y/Q has the present Y/Q as its newest
        sample (all of it when ``derailment.y_over_q_length`` = 0); the derailment flag and
        the largest Nadal ratio read every wheel.  The wheelset's lateral
        acceleration sums its two wheels plus the uncompensated acceleration of its axle
        (curvature, cant, speed); the frame's reads the car body's lateral force and every
        axle's curvature and cant.  The positions, velocities, slip velocities and the
        frame's motion are states; ``vehicle.speed`` and ``vehicle.position`` pass the car
        body's through.  The drive torques, the frame loads other than the lateral force
        and the car body's acceleration reach only accelerations that are not outputs.
        """
        speed = "carbody.speed"
        deps: dict[str, tuple[str, ...]] = {
            "vehicle.speed": (speed,), "vehicle.position": ("carbody.position",),
            "contact.friction_coefficient": (speed,)}
        every_wheel: list[str] = []
        for i in range(1, self.n_wheelsets + 1):
            roll, curvature, cant = (f"axle{i}.{n}" for n in ("track_roll", "curvature",
                                                               "cant"))
            axle: list[str] = []
            shifts = []
            for side in ("left", "right"):
                rail = {n: f"axle{i}.{side}.{n}" for n, *_ in RAIL_INPUTS}
                shift = (rail["rail_lateral"],)
                shifts += shift
                wheel = (*rail.values(), roll, curvature, speed)
                axle += wheel
                per_output = {
                    "rolling_radius": shift, "flange_normal_force": shift,
                    "flange_contact": shift,
                    "tread_normal_force": (*shift, rail["rail_vertical"], roll),
                    "creepage_longitudinal": (*shift, curvature, speed),
                    "creepage_lateral": (*shift, rail["rail_lateral_velocity"],
                                         rail["rail_vertical_velocity"], roll, speed),
                    "creepage_spin": (*shift, roll, curvature, speed),
                }
                for name, *_ in WHEEL_OUTPUTS:
                    deps[f"axle{i}.{side}.{name}"] = per_output.get(name, wheel)
            every_wheel += axle
            deps[f"axle{i}.wheelset.lateral_acceleration"] = (*axle, cant)
            deps[f"axle{i}.tractive_force"] = tuple(axle)
            deps[f"axle{i}.adhesion_used"] = tuple(axle)
            # the mean of the two treads: their curve terms -/+ e V k cancel
            deps[f"axle{i}.creepage"] = (*shifts, speed)
            deps[f"axle{i}.macro_slip"] = (*shifts, speed)
        deps["derailment"] = tuple(every_wheel)
        deps["max_nadal_ratio"] = tuple(every_wheel)
        deps["frame.lateral_acceleration"] = (
            "frame.force_lateral", speed,
            *(f"axle{i}.{n}" for i in range(1, self.n_wheelsets + 1)
              for n in ("curvature", "cant")))
        return deps

    # -- public quantities of the model (for analysis) --------------------------------
    @property
    def axle_load(self) -> float:
        """Static load of one axle on the rails [N] (``static.axle_load``)."""
        return self.contact.axle_load

    @property
    def rolling_radius(self) -> float:
        """Nominal rolling radius r0 of the wheels [m] (of the tabulated profile if one is
        used)."""
        return self.contact.r0

    @property
    def half_gauge(self) -> float:
        """Half the distance e between the nominal contact points [m]."""
        return self.contact.e

    @property
    def frame_mass(self) -> float:
        """Mass of the bogie frame [kg] (``frame.mass``)."""
        return self.p["frame.mass"]

    @property
    def joined_axles(self) -> tuple[bool, ...]:
        """Per wheelset: True when its two wheels are joined (``axle.torsional_stiffness`` > 0,
        or ``axle.torsional_damping`` x ``axle{i}.torsional_damping_factor`` > 0): their spin
        rates are equal in a steady state, their twist constant; False for independently
        rotating wheels."""
        p = self.p
        return tuple(p["axle.torsional_stiffness"] > 0.0
                     or p["axle.torsional_damping"] * p[f"axle{i}.torsional_damping_factor"] > 0.0
                     for i in range(1, self.n_wheelsets + 1))

    @property
    def solid_axles(self) -> bool:
        """True when the two wheels of every axle are joined (``joined_axles``)."""
        return all(self.joined_axles)

    @property
    def speed_from_carbody(self) -> bool:
        """True when the running speed, acceleration and position come from the car body's
        inputs (``speed.source = "carbody"``)."""
        return self.carbody

    @property
    def axle_offsets(self) -> np.ndarray:
        """Track position of each axle ahead of the reference point (the car body's centre,
        or the position a bogie alone starts from) [m]: start_position + axle{i}.x."""
        return self.p["start_position"] + self.x_axles

    def _declare_calculated_parameters(self) -> tuple[Variable, ...]:
        """The static forces of each wheel on its rail with the bogie centred at rest in its
        static equilibrium on an undeformed track: the preload of an elastic track
        (Mazilu 2009, eqs 12 and 14: its Q0 tan g0 and 2 Q0), from this contact model."""
        return (
            Variable("static.rail_lateral_force", "N",
                     "Outward lateral force of each wheel on its rail with the bogie centred "
                     "at rest (normal force component plus the tread's creep force; Mazilu "
                     "2009 eq 12: Q0 tan g0), from the contact model"),
            Variable("static.wheel_load", "N",
                     "Vertical load of each wheel on its rail with the bogie centred at rest "
                     "(Mazilu 2009 eq 14: 2 Q0 per axle), from the contact model"),
        )

    def _calculated_values(self) -> dict[str, float]:
        """The outputs ``axle1.left.force_lateral`` and ``-axle1.left.force_vertical`` at
        the static equilibrium (``equilibrium``: centred, every input at its start value, the
        speed of t = 0).  Every wheel carries the same: one axle load, one profile for all
        wheels, a symmetric centred position (the right wheel's lateral force is the
        mirror, -F_yL)."""
        y = self.outputs(0.0, self.equilibrium, self.default_inputs())
        return {"static.rail_lateral_force": float(y[self.output_index(
                    "axle1.left.force_lateral")]),
                "static.wheel_load": -float(y[self.output_index("axle1.left.force_vertical")])}

    def tread_conicity(self) -> float:
        """Conicity gamma of the treads at the centred position [1]: the cone's parameter,
        or the slope of a tabulated profile's rolling radius over +/- 0.1 mm."""
        prof = self.contact.profile
        g = getattr(prof, "conicity", None)
        if g is None:
            r = prof.tread(np.array([-1e-4, 1e-4])).rolling_radius
            g = float((r[1] - r[0]) / 2e-4)
        return g

    def kinematic_rolling_line(self, radius: float) -> float:
        """Lateral displacement [m] of the kinematic rolling line in a curve of ``radius``
        [m] (signed, + curving left), e r0 / (gamma_e R) (Bettaieb 2012, eq 3), with the
        conicity of :meth:`tread_conicity` (0 when the conicity is not positive)."""
        g = self.tread_conicity()
        return self.half_gauge * self.rolling_radius / (g * radius) if g > 0 else 0.0

    def _declare_coordinate_masses(self) -> dict[str, np.ndarray]:
        """The frame's mass m (x, y, z) and inertias I_x, I_y, I_z; each wheelset's mass
        m_0 (x, y, z) and I_0 (roll, yaw); each wheel's half I_0e / 2 of the wheelset's spin
        inertia (Mazilu 2009, eqs 1-11): the masses the equations divide by
        (``_mass_vector``)."""
        return {g.name: self._mass[g.states] for g in self.state_groups()
                if g.kind in self.INERTIAL_KINDS}

    def _mass_vector(self) -> np.ndarray:
        """Mass or inertia [kg, kg.m2] of every position and spin state, in the state order
        (frame, wheelsets, wheels' spins): the diagonal of the mass matrix."""
        p = self.p
        frame = [p["frame.mass"]] * 3 + [p["frame.roll_inertia"], p["frame.pitch_inertia"],
                                         p["frame.yaw_inertia"]]
        ws = [p["wheelset.mass"]] * 3 + [p["wheelset.roll_yaw_inertia"]] * 2
        spin = [p["wheelset.spin_inertia"] / 2.0] * 2
        return np.array(frame + ws * self.n_wheelsets + spin * self.n_wheelsets)

    def _linear_matrix(self) -> np.ndarray:
        """d(acceleration)/d[q, v] of everything linear: primary suspension, axle torsion
        and gyroscopic coupling (Mazilu 2009 eqs 1-11)."""
        p, nw, nq = self.p, self.n_wheelsets, self.n_q
        k_mat = np.zeros((nq, nq))
        c_mat = np.zeros((nq, nq))
        n_susp = N_FRAME + N_WS * nw
        stiffness = [(p["primary.stiffness_x"], p["primary.stiffness_y"],
                      p["primary.stiffness_z"] * p[f"axle{i}.primary_stiffness_z_factor"])
                     for i in range(1, nw + 1)]
        ks, cs = primary_matrices(
            self.x_axles, p["primary.half_spacing"], stiffness,
            (p["primary.damping_x"], p["primary.damping_y"], p["primary.damping_z"]))
        k_mat[:n_susp, :n_susp] = ks
        c_mat[:n_susp, :n_susp] = cs
        fx = FRAME_DOF.index("x")                # the drawbar of a bogie running alone
        k_mat[fx, fx] += p["frame.drawbar_stiffness"]
        c_mat[fx, fx] += p["frame.drawbar_damping"]
        kt, ct = p["axle.torsional_stiffness"], p["axle.torsional_damping"]
        gyro = 0.0 if self.carbody else self._gyro
        for i in range(nw):
            a, b = n_susp + 2 * i, n_susp + 2 * i + 1
            ct_i = ct * p[f"axle{i + 1}.torsional_damping_factor"]
            for mat, val in ((k_mat, kt), (c_mat, ct_i)):
                mat[a, a] += val
                mat[b, b] += val
                mat[a, b] -= val
                mat[b, a] -= val
            roll = N_FRAME + N_WS * i + 3
            yaw = roll + 1
            c_mat[roll, yaw] -= gyro      # I0 roll'' - Is (V/r0) yaw' = ...
            c_mat[yaw, roll] += gyro      # I0 yaw''  + Is (V/r0) roll' = ...
        return -np.hstack((k_mat, c_mat)) / self._mass[:, None]

    def _motor_matrix(self) -> np.ndarray:
        """Generalised forces per unit drive torque [1/m, 1] of each wheelset's motor
        reaction (columns: wheelsets), over [frame (6), wheelsets (5 each), wheels' spin].

        A nose-suspended motor (s = axle{i}.motor_side = +/-1, nose arm e) rests on its axle
        and on the frame: the torque T on the wheelset is reacted by the nose, which pushes
        the frame with s T / e at x_i + s e and the axle with -s T / e (Dumitru et al.,
        eq 5: lambda0 F0 with lambda0 = r0 / e).  The pair is a couple -T on the bogie.  A
        frame-mounted motor (s = 0) puts the reaction -T on the frame directly.  Pitch is
        positive nose-down, so an upward force F at x gives the moment -x F.
        """
        p, nw = self.p, self.n_wheelsets
        e = p["motor.nose_arm"]
        mat = np.zeros((N_FRAME + (N_WS + 2) * nw, nw))
        fz, fpitch = FRAME_DOF.index("z"), FRAME_DOF.index("pitch")
        for i in range(nw):
            s = p[f"axle{i + 1}.motor_side"]
            if s == 0:
                mat[fpitch, i] = -1.0
                continue
            nose = s / e
            mat[fz, i] = nose
            mat[fpitch, i] = -(self.x_axles[i] + s * e) * nose
            mat[N_FRAME + N_WS * i + WHEELSET_DOF.index("z"), i] = -nose
        return mat

    def _inertial_vector(self) -> np.ndarray:
        """Generalised forces per unit acceleration of the car body [kg, kg.m]: the frame
        and the wheelsets are measured in the frame moving with the car body, so its
        acceleration a puts -m a on their longitudinal coordinates and -(I/2) a / r0 on the
        spin of every wheel (whose nominal rolling is V / r0)."""
        p, nw = self.p, self.n_wheelsets
        vec = np.zeros(N_FRAME + (N_WS + 2) * nw)
        vec[FRAME_DOF.index("x")] = -p["frame.mass"]
        vec[N_FRAME + N_WS * np.arange(nw) + WHEELSET_DOF.index("x")] = -p["wheelset.mass"]
        vec[N_FRAME + N_WS * nw:] = -0.5 * p["wheelset.spin_inertia"] / p["contact.rolling_radius"]
        return vec

    def motion(self, t: float, u: np.ndarray) -> tuple[float, float, float]:
        """Running speed V [m/s], acceleration [m/s2] and track position of the bogie
        centre [m] at time ``t`` [s]: the constant speed, or the car body's
        (``kernels.motion``)."""
        speed, accel, position = motion(float(t), np.asarray(u, dtype=float), self._mi,
                                        self._mr)
        return float(speed), float(accel), float(position)

    def friction(self, speed: float) -> float:
        """Friction coefficient [1] of the creep law at ``speed`` [m/s]
        (``contact.friction_law``, ``kernels.friction``)."""
        return float(friction(float(speed), self._mi[3], self._mr[6], self._mr[7]))

    def initial_state(self) -> np.ndarray:
        """The static equilibrium, with the frame and the wheelsets shifted laterally by
        ``initial.lateral``."""
        x = self.equilibrium.copy()
        y0 = self.p["initial.lateral"]
        if y0 == 0.0:
            return x
        # each wheel keeps its static penetration: the wheelset rises by the mean of its
        # wheels' contact drops and rolls by their difference over the gauge
        drop_left, drop_right = self.contact.profile.tread(np.array([y0, -y0])).drop
        x[FRAME_DOF.index("y")] += y0
        for i in range(self.n_wheelsets):
            ws = N_FRAME + N_WS * i
            x[ws + WHEELSET_DOF.index("y")] += y0
            x[ws + WHEELSET_DOF.index("z")] += 0.5 * (drop_left + drop_right)
            x[ws + WHEELSET_DOF.index("roll")] += (drop_left - drop_right) / (2.0 * self.contact.e)
        return x

    # -- equations -----------------------------------------------------------------------
    # ``kernels.bogie_rates`` (the equations of the module docstring, compiled) through
    # ``_rates``

    @property
    def derivatives_kernel(self):
        """(kernel, arguments) with dx/dt = kernel(*arguments, x, u): the compiled right-hand
        side (``kernels.bogie_derivatives``) and the model's packed constants and work
        array, for a compiled integrator that evaluates the bogie inside its own loop (the
        derivatives do not depend on time t)."""
        return bogie_derivatives, (self._mi, self._mr, *self.contact.kernel_arguments,
                                   self._kernel_work)

    def derivatives(self, t, x, u):
        last = self._last_point
        if last is not None and last[0] == t:
            x = np.ascontiguousarray(x, dtype=float)
            u = np.ascontiguousarray(u, dtype=float)
            if last[1] == x.tobytes() and last[2] == u.tobytes():
                return last[4].copy()   # the rates ``outputs`` just computed at this point
        return self._rates(t, x, u)

    def _distance_run(self, position: float) -> float:
        """Track distance [m] run at ``position`` [m]: that of the sliding mean's newest
        sample plus |position - its position| (0 before any sample)."""
        if not len(self._y_over_q_mean):
            return 0.0
        return self._y_over_q_mean.distance + abs(position - self._mean_position)

    def outputs(self, t, x, u, with_mean: bool = True):
        """Every output at (t [s], x, u): one call of ``kernels.bogie_outputs`` (the rates,
        the contact diagnostics, the sliding mean of Y/Q with the present point as its
        newest sample, the derailment flag, the traction rows and the output vector);
        without ``with_mean`` the outputs that depend on the sliding mean (``_mean_free``
        false) are not computed (0; ``selected_outputs``)."""
        return self._outputs_and_rates(t, x, u, with_mean)[0]

    def _outputs_and_rates(self, t, x, u, with_mean: bool):
        """:meth:`outputs` and the rates computed on the way (the derivatives)."""
        x = np.ascontiguousarray(x, dtype=float)
        u = np.ascontiguousarray(u, dtype=float)
        y = np.empty(self._n_outputs)
        rates = bogie_outputs(float(t), x, u, *self._kernel_args, self._oi, self._or,
                              *self._y_over_q_mean.buffer, self._mean_position,
                              self._result, y, with_mean)
        # the derivatives at this very point need the same rates (the monolithic right-hand
        # side asks for both) and end_step its position and Y/Q: kept, keyed on the exact
        # (t, x, u)
        self._last_point = (t, x.tobytes(), u.tobytes(), float(self._kernel_work[-2]), rates)
        return y, rates

    def _forces_and_rates(self, t, x, u, sources):
        """The outputs of gather ``sources`` (wheel forces, speed, position, friction) and
        the rates, from ``kernels.bogie_forces``."""
        y = np.empty(sources.shape[0])
        rates = bogie_forces(float(t), np.ascontiguousarray(x, dtype=float),
                             np.ascontiguousarray(u, dtype=float), *self._kernel_args,
                             sources, y)
        return y, rates

    def _selection(self, indices) -> list | np.ndarray | bool:
        """How to compute the outputs ``indices``: the rows of ``kernels.motion`` (a list),
        the gather sources of ``kernels.bogie_forces`` (an array: the wheel forces from the
        rates alone), or every output with (True) or without (False) the sliding mean of
        Y/Q; decided once per index set (the monolithic programs reuse theirs)."""
        key = indices.tobytes()
        choice = self._selections.get(key)
        if choice is None:
            wanted = indices.tolist()
            if all(k in self._motion_picks for k in wanted):
                choice = [self._motion_picks[k] for k in wanted]
            elif self._force_only[indices].all():
                choice = np.ascontiguousarray(self._oi[indices], dtype=np.int64)
            else:
                choice = not bool(self._mean_free[indices].all())     # with the mean?
            self._selections[key] = choice
        return choice

    def selected_outputs(self, t, x, u, indices):
        """The outputs ``indices`` at (t [s], x, u) (``Model.selected_outputs``): when they
        are only ``vehicle.speed`` [m/s] and ``vehicle.position`` [m], from ``kernels.motion``
        alone (the constant speed, or the car body's inputs; the same numbers as
        :meth:`outputs`, without the contact); the wheel forces (those the track reads) from
        ``kernels.bogie_forces``, the rates alone; where none depends on the sliding mean of
        Y/Q, from the outputs without it; else from every output (the same numbers in all
        four)."""
        choice = self._selection(indices)
        if choice is True or choice is False:
            return self.outputs(t, x, u, choice)[indices]
        if isinstance(choice, np.ndarray):
            return self._forces_and_rates(t, x, u, choice)[0]
        point = motion(float(t), np.ascontiguousarray(u, dtype=float), self._mi, self._mr)
        return np.array([point[r] for r in choice])

    def outputs_and_derivatives(self, t, x, u, indices):
        """``Model.outputs_and_derivatives``: the outputs ``indices`` and the derivatives
        from one call of ``kernels.bogie_outputs`` (its rates are the derivatives; without
        the sliding mean of Y/Q where no output asked for depends on it), where
        ``selected_outputs`` then ``derivatives`` would key the rates on the exact point
        to hand them on; the motion alone from ``kernels.motion``."""
        choice = self._selection(indices)
        if isinstance(choice, np.ndarray):
            return self._forces_and_rates(t, x, u, choice)
        if choice is True or choice is False:
            y, rates = self._outputs_and_rates(t, x, u, choice)
            return y[indices], rates
        return self.selected_outputs(t, x, u, indices), self.derivatives(t, x, u)

    def end_step(self, t, x, u) -> None:
        """Add every wheel's Y/Q at the accepted point (t [s], x, u) to the sliding mean, at
        the track distance run there (that of the outputs just evaluated at the same point,
        reused)."""
        x = np.ascontiguousarray(x, dtype=float)
        u = np.ascontiguousarray(u, dtype=float)
        last = self._last_point
        mean = self._y_over_q_mean
        if (last is not None and last[0] == t and last[1] == x.tobytes()
                and last[2] == u.tobytes()):
            position, y_over_q = last[3], self._result[Y_OVER_Q_ROW]
            mean.update(self._distance_run(position), y_over_q)
        else:
            # Y/Q, the distance run and the sliding mean's update in one kernel call
            s, a, v, s_first = mean.buffer
            position, s, a, v, s_first = bogie_end_step(
                float(t), x, u, *self._kernel_args, self._y_over_q, s, a, v, s_first,
                mean.length, self._mean_position)
            mean.buffer = (s, a, v, s_first)
            position = float(position)
        self._mean_position = position

    def discrete_state(self) -> dict:
        """The sliding mean's buffer (``SlidingMean.get_state``: its arrays shared, never
        written in place) and the track position [m] of its newest sample."""
        return {"y_over_q_mean": self._y_over_q_mean.get_state(),
                "position": self._mean_position}

    def set_discrete_state(self, state) -> None:
        """Restore :meth:`discrete_state`; None empties the sliding mean (no sample yet)."""
        if state is None:
            self._y_over_q_mean = SlidingMean(self.p["derailment.y_over_q_length"],
                                              2 * self.n_wheelsets)
            self._mean_position = 0.0
            return
        self._y_over_q_mean.set_state(state["y_over_q_mean"])
        self._mean_position = float(state["position"])


class Y32BogieModel(BogieModel):
    """The two-axle Y32 passenger bogie of Mazilu 2009."""

    name = "Y32Bogie"
    description = ("Y32 passenger bogie (Mazilu 2009): frame on two wheelsets with Hertz tread "
                   "and flange contact and saturated Kalker creep forces")


class CoCoBogieModel(BogieModel):
    """The three-axle bogie of the Co-Co locomotive 060-EA (Dumitru et al.)."""

    name = "CoCoBogie"
    description = "Three-axle bogie of the Co-Co locomotive 060-EA (Dumitru et al.)"
    n_wheelsets = 3
    default_positions = COCO_060EA_POSITIONS
    parameter_set = COCO_060EA
