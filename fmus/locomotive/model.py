"""A rigid car body on two bogies: secondary suspension, train motion, traction control.

Coordinates (track frame of ``docs/interfaces.md``: x forward, y left, z up; small
rotations, pitch + lowers the front), measured from the static equilibrium:

* car body: y, z, roll, pitch, yaw of its centre of gravity (0, 0, ``body.cg_height``) and
  their rates.  Its x is zero by definition: the train reference moves with the body;
* train: position s and speed V >= 0 (``train.py``), driven by the longitudinal row F_x of
  the suspension's forces on the body plus the input ``train.external_force`` F_e [N], a
  longitudinal force on the body at its centre of gravity (forward positive, default 0:
  unconnected in every scenario; a steady-state analysis sets it to the pull that holds V).

The bogie frames are the bogie FMUs' states; their coordinates (inputs ``bogieB.frame.*``)
are measured from their local track.  Equations::

    m_c y''    = Q_y - m_c a_nc          a_nc = V^2 k cos(phi) + g sin(phi)
    m_c z''    = Q_z                           (Bettaieb 2012, eq 2; mean k, phi of the pivots)
    I_x roll'' = Q_roll
    I_y pitch''= Q_pitch + F_h (h_c - H)       (the hook pulls back at H below the CG)
    I_z yaw''  = Q_yaw

Q = -(K q + C v) are the generalised forces of the secondary suspension and the traction
rods (``secondary.py``) with q = [body, frame 1, frame 2]; in a curve frame B's lateral
position and yaw are increased by k_B x_B^2 / 2 and k_B x_B (its local track against the
body's), as the bogie model does for its wheelsets.  The longitudinal row of Q on the body
is F_x of the train's equation of motion; the frames' rows are the forces sent to the
bogies.  Dead-load (geometric) stiffness is not modelled: forces are deviations from the
dead load, as in the bogie model.

The equations are kernels (``fmus/common/kernels.py``, issue 13): ``carbody_derivatives``
and ``carbody_outputs`` are compiled with numba from this source (or run as plain Python
with numba absent or ``RAILCOSIM_NUMBA=0``) and read the parameters packed into arrays by
``CarBodyModel._build``; one derivatives or outputs call of the model is one kernel call.
Only mu_a(V) for the outputs is evaluated outside, by ``fmus/common/adhesion.py``.
"""

from __future__ import annotations

import math

import numpy as np

from ..common import carbody_bogie as cb
from ..common.kernels import kernel
from ..common.model import Model, Parameter, ParameterError, StateGroup, Variable
from ..common.units import GRAVITY
from . import traction as tr
from . import train as tm
from .interface import (BODY_DOF, BODY_RATES, EXTERNAL_FORCE, CarBodyInterface,
                        sum_axle_loads, write_outputs)
from .parameters import (COACH_MESSOUCI, LOCOMOTIVE_060EA, STATIC_AXLE_LOAD_060EA,
                         STATIC_AXLE_LOAD_COACH, carbody_parameters)
from .secondary import DOF, N_DOF, SecondarySuspension, rods_active
from .traction import TractionController, tractive_forces
from .train import TrainMotion, train_motion

N_BODY = len(BODY_DOF)           # body coordinates y, z, roll, pitch, yaw
_PITCH = 3                       # index of pitch among them
N_STATES = 2 * N_BODY + 2        # body coordinates, their rates, train position and speed
_SPEED = 2 * N_BODY + 1          # index of the train's speed V among the states

# The kernels below read the model's constants packed into two arrays by ``_build``:
#: ``CarBodyModel._constants`` [float]: the body's mass and inertias (the 5 masses its
#: equations divide by) [kg, kg.m2], the hook's arm h_c - H [m], the rolling radius r_0 [m],
#: then the train's (``train.TrainMotion.constants``) and the traction controller's
#: (``traction.TractionController.constants``)
HOOK_ARM, RADIUS = N_BODY, N_BODY + 1
TRAIN = N_BODY + 2
TRACTION = TRAIN + tm.N_CONSTANTS
N_CONSTANTS = TRACTION + tr.N_CONSTANTS
#: ``CarBodyModel._index`` [int]: the inputs train.external_force, bogie1/2.curvature,
#: bogie1/2.cant, the number of outputs, then the wheel loads (two per axle, bogie 1 axle 1
#: first: ``CarBodyInterface.all_loads``)
EXTERNAL, CURVATURE_1, CURVATURE_2, CANT_1, CANT_2, N_OUTPUTS, LOADS = range(7)


@kernel
def generalised_forces(g_x: np.ndarray, g_u: np.ndarray, x: np.ndarray,
                       u: np.ndarray) -> np.ndarray:
    """Q = G_x x + G_u u [N, N.m]: the 18 generalised forces of the secondary suspension and
    rods on the body, frame 1 and frame 2 (``CarBodyModel._force_matrices``)."""
    return g_x @ x + g_u @ u


@kernel
def body_equations(g_x: np.ndarray, g_u: np.ndarray, c: np.ndarray, index: np.ndarray,
                   x: np.ndarray, u: np.ndarray):
    """The module docstring's equations in the state ``x`` with the inputs ``u``; ``c`` and
    ``index`` the packed constants and input indices (``N_CONSTANTS``, ``LOADS``).

    Returns the generalised forces Q (18), the body's accelerations (5), the speed V >= 0
    [m/s], dV/dt [m/s2], the uncompensated acceleration a_nc [m/s2], the hook force F_h,
    R_L and R_V [N]."""
    gen = generalised_forces(g_x, g_u, x, u)
    speed = max(x[_SPEED], 0.0)
    accel, r_loco, r_wagons, hook = train_motion(c[TRAIN:TRACTION], speed, gen[0],
                                                 u[index[EXTERNAL]])
    kappa = 0.5 * (u[index[CURVATURE_1]] + u[index[CURVATURE_2]])
    cant = 0.5 * (u[index[CANT_1]] + u[index[CANT_2]])
    a_nc = speed * speed * kappa * math.cos(cant) + GRAVITY * math.sin(cant)
    acc = gen[1:1 + N_BODY] / c[:N_BODY]
    acc[0] -= a_nc
    acc[_PITCH] += hook * c[HOOK_ARM] / c[_PITCH]
    return gen, acc, speed, accel, a_nc, hook, r_loco, r_wagons


@kernel
def carbody_derivatives(g_x: np.ndarray, g_u: np.ndarray, c: np.ndarray, index: np.ndarray,
                        x: np.ndarray, u: np.ndarray) -> np.ndarray:
    """dx/dt of the car body (``CarBodyModel.derivatives``): the body's rates, its
    accelerations, V and dV/dt."""
    _, acc, speed, accel, _, _, _, _ = body_equations(g_x, g_u, c, index, x, u)
    dx = np.empty(N_STATES)
    dx[:N_BODY] = x[N_BODY:2 * N_BODY]
    dx[N_BODY:2 * N_BODY] = acc
    dx[2 * N_BODY] = speed
    dx[_SPEED] = accel
    return dx


@kernel
def carbody_outputs(g_x: np.ndarray, g_u: np.ndarray, c: np.ndarray, index: np.ndarray,
                    t: float, mu: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
    """The output vector of the car body (``CarBodyModel.outputs``) at time ``t`` [s] with
    the adhesion coefficient ``mu`` = mu_a(V) [1] the traction controller uses."""
    gen, acc, speed, accel, a_nc, hook, r_loco, r_wagons = body_equations(g_x, g_u, c,
                                                                          index, x, u)
    wheels = index[LOADS:]
    loads = np.empty(wheels.shape[0] // 2)
    sum_axle_loads(u, wheels, loads)
    forces = np.empty(loads.shape[0])
    tractive_forces(c[TRACTION:N_CONSTANTS], t, mu, loads, forces)
    lightest = np.argmin(loads)
    design = loads[lightest] - c[TRACTION + tr.RESERVE] * forces[lightest]
    body = np.empty(2 * N_BODY + 2)
    body[:2 * N_BODY] = x[:2 * N_BODY]
    body[2 * N_BODY] = acc[0] + a_nc
    body[2 * N_BODY + 1] = acc[1]
    motion = np.array([speed, accel, x[2 * N_BODY]])
    extras = np.array([hook, r_loco, r_wagons, r_loco + r_wagons, forces[lightest], mu,
                       design, forces.sum()])
    y = np.empty(index[N_OUTPUTS])
    write_outputs(y, gen[N_DOF:], forces, c[RADIUS], motion, body, extras)
    return y


class CarBodyModel(Model):
    """A car body on two bogies of ``n_axles_per_bogie`` axles (a class attribute: the
    variables do not depend on parameter values)."""

    name = "CarBody"
    description = "Rigid car body on two bogies with secondary suspension, traction rods, " \
                  "train motion and traction control"
    role = "carbody"
    #: the communication step of the locomotive and vehicle scenarios
    #: (scenarios/include/loco_060EA.toml, bettaieb_vehicle.toml) [s]
    default_step = 1e-3
    n_axles_per_bogie = 3
    #: complete parameter set giving the defaults
    parameter_set: dict = LOCOMOTIVE_060EA
    #: static load of one axle [N]: start value of the wheel load inputs (twice each)
    static_axle_load = STATIC_AXLE_LOAD_060EA
    #: the external longitudinal force on the body (interface.EXTERNAL_FORCE)
    analysis_inputs = (EXTERNAL_FORCE[0],)

    @classmethod
    def parameter_specs(cls) -> tuple[Parameter, ...]:
        return carbody_parameters(cls.parameter_set)

    # -- set-up --------------------------------------------------------------------------
    def _build(self) -> None:
        p = self.p
        self._check_combinations()
        n = self.n_axles_per_bogie
        self.io = CarBodyInterface(n, self.static_axle_load)
        self.input_specs = self.io.input_specs
        self.output_specs = self.io.output_specs
        self.state_specs = self._states()
        self.suspension = SecondarySuspension(p)
        self.train = TrainMotion(p)
        self.traction = TractionController(p, 2 * n)
        self._mass = np.array([p["body.mass"], p["body.mass"], p["body.roll_inertia"],
                               p["body.pitch_inertia"], p["body.yaw_inertia"]])
        self._hook_arm = p["body.cg_height"] - p["hook.height"]   # h_c - H [m]
        self._radius = p["wheel.radius"]
        self._gen_x, self._gen_u = self._force_matrices()
        # the kernels' packed constants and indices (HOOK_ARM, ..., EXTERNAL, ...)
        self._constants = np.concatenate((self._mass, (self._hook_arm, self._radius),
                                          self.train.constants, self.traction.constants))
        io = self.io
        self._index = np.concatenate((
            (io.external_force_index, io.curvature_index[0], io.curvature_index[1],
             io.cant_index[0], io.cant_index[1], len(self.output_specs)),
            io.all_loads)).astype(np.int64)
        assert self._constants.shape == (N_CONSTANTS,) and self.n_states == N_STATES

    def _check_combinations(self) -> None:
        """Non-physical combinations of parameters that are each within range (each message
        names the parameter, its value, the bound the other parameter sets and its own
        range)."""
        p = self.p
        ranges = {s.name: s.allowed() for s in self.parameter_specs()}
        half = p["pivot.half_distance"]
        if rods_active(p):
            d, d1 = p["traction_rod.body_span"], p["traction_rod.bogie_span"]
            if d <= d1:
                raise ParameterError(
                    f"parameter 'traction_rod.body_span' = {d!r} must exceed "
                    f"'traction_rod.bogie_span' = {d1!r} while the traction rods are on "
                    "(traction_rod.stiffness or traction_rod.damping > 0): the rods must "
                    "slope from the body pins outside to the frame pins inside; its range "
                    f"alone: {ranges['traction_rod.body_span']}")
            if d / 2.0 >= half:
                raise ParameterError(
                    f"parameter 'traction_rod.body_span' = {d!r} must be below twice "
                    f"'pivot.half_distance' = {2.0 * half!r} m: the two bogies' rods overlap; "
                    f"its range alone: {ranges['traction_rod.body_span']}")
        a_s = p["secondary.half_spacing_x"]
        if a_s >= half:
            raise ParameterError(
                f"parameter 'secondary.half_spacing_x' = {a_s!r} must be below "
                f"'pivot.half_distance' = {half!r} m: the two bogies' springs overlap; its "
                f"range alone: {ranges['secondary.half_spacing_x']}")
        if p["traction.mode"] == "force" and p["traction.force"] > p["traction.max_force"]:
            raise ParameterError(
                f"parameter 'traction.force' = {p['traction.force']!r} exceeds "
                f"'traction.max_force' = {p['traction.max_force']!r} N in 'force' mode; its "
                f"range alone: {ranges['traction.force']}")

    def _states(self) -> tuple[Variable, ...]:
        pos = [Variable(f"body.{d}", u, f"Car body {d} (from static equilibrium)")
               for d, u in BODY_DOF]
        vel = [Variable(f"body.{d}", u, f"Car body {d}") for d, u in BODY_RATES]
        train = [Variable("train.position", "m", "Track position s of the car body centre",
                          self.p["start_position"]),
                 Variable("train.speed", "m/s", "Running speed V of the train",
                          self.p["initial.speed"])]
        return tuple(pos + vel + train)

    def _declare_state_groups(self) -> tuple[StateGroup, ...]:
        """The body's 5 coordinates, their rates, the train's position and its speed."""
        n = N_BODY
        return (StateGroup("body", "position", slice(0, n)),
                StateGroup("body.rates", "velocity", slice(n, 2 * n), "body"),
                StateGroup("train.position", "travel", slice(2 * n, 2 * n + 1)),
                StateGroup("train.speed", "speed", slice(2 * n + 1, 2 * n + 2),
                           "train.position"))

    def _declare_coordinate_masses(self) -> dict[str, np.ndarray]:
        """The body's mass m_c (y, z) and inertias I_x, I_y, I_z (the masses its equations
        divide by).  The train's travel is the reference frame's, not a coordinate: its
        inertia is ``longitudinal_inertia``."""
        return {"body": self._mass.copy()}

    def _declare_output_dependencies(self) -> dict[str, tuple[str, ...]]:
        """Direct feed-through of ``outputs``, for every parameter value.

        The suspension's forces are linear in the frames' motion (``_force_matrices``).
        The elements of bogie B (its four spring points at x_B +/- a_s, y = +/- b_s, its
        two traction rods mirrored about x_B in the plane y = 0, the anti-yaw element) are
        symmetric left-right and fore-aft about the frame's centre, so a force of one
        parity under y -> -y and x - x_B -> -(x - x_B) only reads frame coordinates of the
        same parity: x and pitch (odd fore-aft, even left-right), y and roll (even, odd),
        z (even, even) and yaw (odd, odd), each with its rate.  In a curve the frame's
        local track shifts its y and yaw (``bogieB.curvature``).  So frame B's longitudinal
        force and pitch moment read its x, pitch; its lateral force and roll moment its
        y, roll and curvature; its vertical force its z; its yaw moment its yaw and
        curvature.  The body feels the sum of the opposite forces: its longitudinal force
        drives the train's acceleration, the hook force and (at standstill) the resistance
        reactions, with ``train.external_force``; its lateral force its lateral
        acceleration (the uncompensated acceleration of the cant cancels there); its
        vertical force its vertical acceleration.  The traction controller reads the
        measured axle loads: every wheel load, since ``traction.distribution = "equal"``
        gives every axle the force of the lightest one.  The body's coordinates, the
        train's speed and position and mu_a(V) are states.
        """
        def frame(b: int, *coords: str) -> tuple[str, ...]:
            names = {n: cb.frame_motion_name(n, b) for n, *_ in cb.FRAME_MOTION}
            rate = {"x": "vx", "y": "vy", "z": "vz", "roll": "roll_rate",
                    "pitch": "pitch_rate", "yaw": "yaw_rate"}
            return tuple(names[c] for c in coords) + tuple(names[rate[c]] for c in coords)

        io = self.io
        inputs = [v.name for v in self.input_specs]
        loads = tuple(inputs[k] for k in io.all_loads)
        longitudinal = frame(1, "x", "pitch") + frame(2, "x", "pitch") + (EXTERNAL_FORCE[0],)
        deps: dict[str, tuple[str, ...]] = {}
        for b in (1, 2):
            curvature = inputs[io.curvature_index[b - 1]]
            on_frame = {"force_longitudinal": frame(b, "x", "pitch"),
                        "moment_pitch": frame(b, "x", "pitch"),
                        "force_lateral": frame(b, "y", "roll") + (curvature,),
                        "moment_roll": frame(b, "y", "roll") + (curvature,),
                        "force_vertical": frame(b, "z"),
                        "moment_yaw": frame(b, "yaw") + (curvature,)}
            for name, *_ in cb.FRAME_LOADS:
                deps[cb.frame_load_name(name, b)] = on_frame[name]
            for i in range(1, self.n_axles_per_bogie + 1):
                deps[cb.drive_torque_name(i, b)] = loads
                deps[f"bogie{b}.axle{i}.tractive_force"] = loads
        deps[cb.train_motion_name("acceleration", carbody_side=True)] = longitudinal
        deps["body.lateral_acceleration"] = (
            frame(1, "y", "roll") + frame(2, "y", "roll") + tuple(inputs[k] for k in
                                                                  io.curvature_index))
        deps["body.vertical_acceleration"] = frame(1, "z") + frame(2, "z")
        for name in ("hook.force", "resistance.locomotive", "resistance.wagons",
                     "resistance.total"):
            deps[name] = longitudinal
        for name in ("traction.axle_force", "traction.design_axle_load",
                     "traction.total_force"):
            deps[name] = loads
        return deps

    @property
    def half_pivot_distance(self) -> float:
        """Half the distance l between the bogie pivots [m] (``pivot.half_distance``)."""
        return self.p["pivot.half_distance"]

    @property
    def hook_height(self) -> float:
        """Height H of the draw hook above the rail [m] (``hook.height``)."""
        return self.p["hook.height"]

    @property
    def wagon_mass(self) -> float:
        """Mass m_V of the train behind the hook [kg] (``wagons.mass``; 0: no wagons)."""
        return self.p["wagons.mass"]

    @property
    def wheel_radius(self) -> float:
        """Rolling radius r_0 [m] that turns each axle's tractive force into its drive
        torque (``wheel.radius``)."""
        return self._radius

    @property
    def traction_ramp_time(self) -> float:
        """Time [s] over which the controller raises every axle's force linearly from 0
        (``traction.ramp_time``; 0: a step)."""
        return self.traction.ramp_time

    @property
    def max_tractive_force(self) -> float:
        """Largest tractive force per axle the drive gives [N] (``traction.max_force``)."""
        return self.traction.max_force

    def _force_matrices(self) -> tuple[np.ndarray, np.ndarray]:
        """Q = G_x x + G_u u: the 18 generalised forces of the suspension on [body, frame 1,
        frame 2] as linear maps of the state and the inputs (the curvature offsets of the
        frames folded into the curvature inputs' columns)."""
        k_mat, c_mat = self.suspension.stiffness, self.suspension.damping
        body = slice(1, 1 + N_BODY)          # body y ... yaw (x is not a coordinate)
        g_x = np.zeros((k_mat.shape[0], self.n_states))
        g_x[:, :N_BODY] = -k_mat[:, body]
        g_x[:, N_BODY:2 * N_BODY] = -c_mat[:, body]
        g_u = np.zeros((k_mat.shape[0], len(self.input_specs)))
        for b, xb in enumerate(self.suspension.pivots):
            cols = slice(N_DOF * (1 + b), N_DOF * (2 + b))
            idx = self.io.frame_index[b]
            g_u[:, idx[:N_DOF]] = -k_mat[:, cols]
            g_u[:, idx[N_DOF:]] = -c_mat[:, cols]
            y_col = N_DOF * (1 + b) + DOF.index("y")
            yaw_col = N_DOF * (1 + b) + DOF.index("yaw")
            g_u[:, self.io.curvature_index[b]] = -(k_mat[:, y_col] * 0.5 * xb ** 2
                                                   + k_mat[:, yaw_col] * xb)
        return g_x, g_u

    # -- equations -----------------------------------------------------------------------
    def suspension_forces(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Generalised forces of the secondary suspension and rods [N, N.m]: on the body
        (x, y, z, roll, pitch, yaw at its CG), frame 1 and frame 2 (at their CGs)."""
        return generalised_forces(self._gen_x, self._gen_u, _vector(x), _vector(u))

    @property
    def longitudinal_inertia(self) -> float:
        """Everything the train's longitudinal equation accelerates [kg]: body, rotating
        parts and the wagons with theirs (``train.py``)."""
        return self.train.inertia

    def holding_force(self, x: np.ndarray, u: np.ndarray) -> float:
        """The external force F_e [N] (input ``train.external_force``) at which dV/dt = 0 in
        the state ``x`` with the inputs ``u``: R_L(V) + R_V(V) - F_x.  A steady-state or
        linear analysis that holds the train's speed drives the input with it."""
        speed = max(x[2 * N_BODY + 1], 0.0)
        r_loco, r_wagons = self.train.resistance(speed)
        return r_loco + r_wagons - self.suspension_forces(x, u)[0]

    @property
    def derivatives_kernel(self):
        """(kernel, arguments) with dx/dt = kernel(*arguments, x, u): the compiled right-hand
        side and the model's packed constants, for a compiled integrator that evaluates the
        car body inside its own loop (the derivatives do not depend on time t)."""
        return carbody_derivatives, (self._gen_x, self._gen_u, self._constants, self._index)

    def derivatives(self, t, x, u):
        return carbody_derivatives(self._gen_x, self._gen_u, self._constants, self._index,
                                   _vector(x), _vector(u))

    def outputs(self, t, x, u):
        x = _vector(x)
        # mu_a(V) outside the kernel: fmus/common/adhesion.py has no kernel of it yet
        mu = self.traction.adhesion(max(x[_SPEED], 0.0))
        return carbody_outputs(self._gen_x, self._gen_u, self._constants, self._index,
                               float(t), float(mu), x, _vector(u))


def _vector(v) -> np.ndarray:
    """``v`` as the contiguous float array the kernels take (no copy if it is one)."""
    return np.ascontiguousarray(v, dtype=float)


class Locomotive060EAModel(CarBodyModel):
    """The car body of the Co-Co electric locomotive 060-EA (Dumitru et al., section 4)."""

    name = "Locomotive060EA"
    description = ("Car body of the Co-Co locomotive 060-EA (Dumitru et al.): secondary "
                   "suspension, drawbars, train of 1500 t and adhesion traction control")


class CoachMessouciModel(CarBodyModel):
    """The passenger coach body of Messouci on two two-axle bogies, no traction."""

    name = "CoachMessouci"
    description = ("Passenger coach body of Messouci on two two-axle bogies: secondary "
                   "suspension with anti-yaw stiffness, no traction")
    n_axles_per_bogie = 2
    parameter_set = COACH_MESSOUCI
    static_axle_load = STATIC_AXLE_LOAD_COACH
