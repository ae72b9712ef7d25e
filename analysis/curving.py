"""Quasi-static curving: the steady state of a scenario's bogie, or of its whole vehicle, on
a constant curve, solved from the same model equations the FMUs integrate
(``railcosim curving``).

The scenario's track gets a constant arc of radius R [m] (signed: + curving left) and cant
[rad] over its whole length, perfect geometry (no irregularity), and the vehicle runs at
constant speed.  In the steady state every coordinate of the bogie and the track is at
rest in the track-following frame, except the wheels' spin: each wheel turns at a constant
perturbation rate beta' on top of V / r0 (the two wheels of a solid axle at the same rate,
twisted against each other by a constant angle; independently rotating wheels each at its
own rate).  The unknowns are the positions, the twist and the spin rates; the residual is
every acceleration (the bogies' sliding means of Y/Q are no ODE states: at a steady state
they read the steady Y/Q).  The nonlinear system (creep saturation and flange contact included) is
solved by ``scipy.optimize.root`` (Powell's hybrid method) started from the state a dynamic
run into the curve reaches (the monolithic model integrated from the centred state until
its accelerations are small): from the kinematic rolling line y0 = e r0 / (gamma_e R)
(Bettaieb 2012, eq 3) alone Newton does not find the flanging solutions of a stiff bogie.

One bogie (a scenario without a car body): the frame is held at x = 0 by an unknown
longitudinal pull, the curving resistance.

The full vehicle (a scenario with a car body, the component whose model's ``role`` is
"carbody", and its bogies, the "bogie" components connected to it): the same unknowns for
every bogie (its frame's x too, now held by the secondary suspension and traction rods),
the car body's lateral, vertical, roll, pitch and yaw at rest, and the train at the
constant speed V, held by an unknown longitudinal pull on the car body (its input
``train.external_force``, at its centre of gravity) that balances its longitudinal
equation; the residual adds the body's accelerations and dV/dt.

The solver reads each model's declared structure (``railcosim.fmus.common.model``): its
role, its state groups (positions are unknowns, velocities stay at zero, wheel
spins are unknown twist and rates, the train's travel stays and its speed is held) and the
inputs an analysis may drive; the quantities it needs (axle load, rolling line, frame
mass, solid axles) are the models' public properties.

The curving resistance is that pull plus the tractive force of the scenario's traction
controller minus the running resistance R_L + R_V at V.

Newton's start for a vehicle (and on request for a bogie) is a continuation instead of the
dynamic run: the steady states along a path from the straight track (the centred static
state, or Newton's answer from it under a running resistance or a tractive force) to the
curve, curvature and cant scaled by lambda = 0 ... 1, each step's
Newton started from the secant through the last two solutions.  It is much cheaper than a
dynamic run of four bodies on stiff contacts (about 2 s against minutes) and does not
depend on the run settling: with the flange loaded (Bettaieb's bogie at R = 100 m) the
bogie's largest acceleration stays near 80 m/s2 through a 5 s dynamic run.  A vehicle's
result also gives the largest growth rate of the motion linearised about its steady state:
a steady state that is unstable (> 0) is one no run settles on.

:func:`bogie_alone` is one bogie of a vehicle alone with the car body's share of the dead
load feeling the uncompensated acceleration on its frame: Bettaieb 2012's M(5,5) reading of
our model, against the vehicle's M(14,14).

Results per wheelset (numbered along the vehicle, leading first): lateral displacement [m],
angle of attack (yaw to the local track) [rad], per wheel the creep forces [N], the flange
force [N], the guiding force Y [N], Y/Q and its ratio to the Nadal limit, and the sum of
the guiding forces of the axle against Prud'homme's limit (Sigma Y)lim = alpha (10 + 2 Q0 /
3) kN, 2 Q0 the static axle load in kN (alpha = 1 here; EN 14363 uses 0.85 for freight
wagons); for a vehicle also the car body's lateral displacement, yaw and roll relative to
the track (its centre of gravity from its place on the chord of the pivots).
"""

from __future__ import annotations

import copy
import csv
import json
import math
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from railcosim.fmus.common.criteria import prudhomme_limit
from railcosim.fmus.common.units import GRAVITY

from railcosim.master.errors import ScenarioError
from .monolithic import Assembly, components_with_role, model_class
from railcosim.master.algorithms import SOLVER_PARAMETER_NAMES
from railcosim.master.scenario import ComponentSpec, ConnectionSpec, Scenario

#: [m] length of the constant arc the solver puts on the track (longer than any vehicle)
ARC_LENGTH = 1.0e5
#: the car body's input that holds the train's speed: an external longitudinal force [N]
PULL_INPUT = "train.external_force"


@dataclass
class WheelsetResult:
    axle: int
    lateral_m: float
    angle_of_attack_rad: float
    left: dict
    right: dict
    sum_guiding_N: float  #: Sigma Y of the axle (left + right guiding forces, signed)
    prudhomme_limit_N: float


@dataclass
class VehicleWheelsetResult(WheelsetResult):
    bogie: str = ""       #: the bogie component of this wheelset
    bogie_axle: int = 0   #: its number in its bogie (``axle`` counts along the vehicle)


@dataclass
class CurvingResult:
    radius_m: float
    cant_rad: float
    speed_m_s: float
    uncompensated_acceleration_m_s2: float
    kinematic_lateral_m: float  #: e r0 / (gamma_e R): the rolling line, outwards (-y for R > 0)
    wheelsets: list[WheelsetResult]
    curving_resistance_N: float  #: longitudinal pull on the frame that holds the speed
    residual: float
    converged: bool
    varied: str = ""  #: name of the bogie parameter a sweep varies ("" for none)
    value: float = math.nan  #: its value in this solution


@dataclass
class VehicleResult(CurvingResult):
    """The steady state of a car body on its bogies; ``curving_resistance_N`` is what the
    curve costs: ``pull_N + tractive_force_N - running_resistance_N``."""

    carbody: str = ""
    bogies: list[str] = field(default_factory=list)   #: leading first
    #: its centre of gravity from its place on the chord of the pivots, ``body.y`` (from the
    #: track centre line at the body centre) minus the sagitta l^2 / (2 R) [m]
    body_lateral_m: float = math.nan
    body_yaw_rad: float = math.nan     #: to the track's tangent at the body centre
    body_roll_rad: float = math.nan    #: to the track plane (+: left side up)
    pull_N: float = math.nan           #: longitudinal force on the body that holds V
    running_resistance_N: float = math.nan   #: R_L + R_V at V
    tractive_force_N: float = math.nan       #: the traction controller's total
    #: largest real part of the eigenvalues of the motion linearised about the steady state
    #: (the speed held) [1/s]: > 0, a run into the curve does not settle on it
    growth_rate_1_s: float = math.nan
    growth_frequency_Hz: float = math.nan    #: the frequency of that mode


# -- the scenario ------------------------------------------------------------------------
def _parameter_names(fmu: str) -> set[str]:
    return {s.name for s in model_class(fmu).parameter_specs()}


def parameter_value(comp: ComponentSpec, name: str):
    """The component's value of parameter ``name`` (the model's default if not set)."""
    if name in comp.parameters:
        return comp.parameters[name]
    for s in model_class(comp.fmu).parameter_specs():
        if s.name == name:
            return s.default
    raise KeyError(name)


def carbody_of(scenario: Scenario) -> str | None:
    """The name of the scenario's car body component (its model's role is "carbody"), or
    None."""
    bodies = components_with_role(scenario, "carbody")
    if len(bodies) > 1:
        raise ScenarioError(f"curving: more than one car body ({', '.join(bodies)}); "
                            "allowed: one vehicle")
    return bodies[0] if bodies else None


def vehicle_bogies(scenario: Scenario, body: str) -> list[str]:
    """The bogie components of the car body ``body`` (role "bogie", connected to it), the
    leading one (largest ``start_position``, its offset ahead of the body) first."""
    linked = _connected(scenario, body)
    found = [scenario.component(n) for n in components_with_role(scenario, "bogie")
             if n in linked]
    if not found:
        raise ScenarioError(f"curving: car body '{body}' has no bogie connected to it")
    found.sort(key=lambda c: -float(parameter_value(c, "start_position")))
    return [c.name for c in found]


def _connected(scenario: Scenario, name: str) -> set[str]:
    """Components the scenario connects to ``name`` (either way)."""
    out = set()
    for conn in scenario.connections:
        src, dst = conn.source.partition(".")[0], conn.target.partition(".")[0]
        if src == name:
            out.add(dst)
        elif dst == name:
            out.add(src)
    return out


def _curved(scenario: Scenario, radius: float, cant: float, track: str,
            components: list[str]) -> Scenario:
    sc = copy.deepcopy(scenario)
    names = [c.name for c in sc.components]
    for name in components + [track]:
        if name not in names:
            raise ScenarioError(f"curving: component '{name}' is not in the scenario "
                                f"(components: {', '.join(names)})")
    if not (math.isfinite(radius) and abs(radius) >= 1.0):
        raise ScenarioError(f"curving: radius = {radius:g} m; allowed: |radius| >= 1 m "
                            "(+ curving left)")
    if not abs(cant) <= 0.2:
        raise ScenarioError(f"curving: cant = {cant:g} rad; allowed: |cant| <= 0.2 rad")
    tp = sc.component(track).parameters
    for key in [k for k in tp if k.startswith(("irregularity.", "design."))]:
        del tp[key]
    tp["design.segments"] = f"arc {ARC_LENGTH:g} radius={radius!r} cant_angle={cant!r}"
    return sc


def bogie_alone(scenario: Scenario, bogie: str, track: str = "track",
                speed: float | None = None) -> Scenario:
    """The bogie ``bogie`` of a vehicle scenario running alone on the scenario's track: its
    own parameters with ``speed.source = "parameter"`` at ``speed`` (default: the car body's
    ``initial.speed``), centred (``start_position = 0``), and the whole dead load it carries
    (its ``static.axle_load``, the car body's share included) feeling the uncompensated
    acceleration on its frame (``static.carried_lateral_share = 1``); the track with one
    axle under each of its wheelsets."""
    body = carbody_of(scenario)
    comp = copy.deepcopy(scenario.component(bogie))
    if speed is None:
        if body is None:
            speed = float(parameter_value(comp, "speed"))
        else:
            speed = float(parameter_value(scenario.component(body), "initial.speed"))
    comp.parameters.update({"speed.source": "parameter", "speed": float(speed),
                            "start_position": 0.0, "static.carried_lateral_share": 1.0})
    nw = model_class(comp.fmu).n_wheelsets
    tr = copy.deepcopy(scenario.component(track))
    tr.parameters = {k: v for k, v in tr.parameters.items()
                     if not (k == "n_axles" or (k.startswith("axle") and k.endswith(".offset")))}
    tr.parameters["n_axles"] = nw
    for i in range(1, nw + 1):
        tr.parameters[f"axle{i}.offset"] = float(parameter_value(comp, f"axle{i}.x"))
    sim = replace(scenario.simulation, order=None, stop_when=[])
    return Scenario(f"{scenario.name}_{bogie}_alone", sim, [comp, tr],
                    [ConnectionSpec(bogie, track), ConnectionSpec(track, bogie)],
                    base_dir=scenario.base_dir)


# -- the solver --------------------------------------------------------------------------
@dataclass
class _Slots:
    """Where one bogie component sits in the assembled state (from its declared state
    groups)."""

    name: str
    index: int        #: in the assembly
    model: object
    spin: np.ndarray  #: its wheels' spin angles (axle 1 left, right, axle 2 ...), full state
    spin_rate: np.ndarray  #: their rates, in the same order
    solid: bool       #: the two wheels of an axle joined

    @classmethod
    def of(cls, asm: Assembly, name: str) -> "_Slots":
        m = asm.model(name)
        joined = getattr(m, "joined_axles", (m.solid_axles,))
        if any(joined) and not all(joined):
            raise ScenarioError(f"curving: bogie '{name}' has joined and independent wheels "
                                f"(joined per axle: {joined}, from axle{{i}}."
                                "torsional_damping_factor): the steady state assumes one "
                                "kind per bogie")
        spin = m.states_of_kind("spin")
        return cls(name, asm.index(name), m, asm.states(name, spin),
                   asm.states(name, m.rates_of(spin)), m.solid_axles)


def _rhs(asm: Assembly, t: float, x: np.ndarray) -> np.ndarray:
    return asm.rhs(t, x)


#: state kinds of a steady state: unknown, the rows of the residual, held at x0
_UNKNOWN_KINDS = ("position",)
_RESIDUAL_KINDS = ("velocity", "spin_rate", "speed")
_SPIN_KINDS = ("spin", "spin_rate")


class _Steady:
    """Unknowns and residual of the steady state of an assembly: positions (velocities at
    zero, the train's travel and speed held), the spin of every bogie's wheels and one pull
    (on the frame of a lone bogie, or on the car body), from the models' declared state
    groups; the residual is the rates of the velocities, spin rates and the train's
    speed."""

    def __init__(self, asm: Assembly, bogies: list[_Slots], body: int | None):
        self.asm, self.bogies, self.body = asm, bogies, body
        self.x0 = x0 = asm.initial_state()
        n = x0.size
        mine = {s.index for s in bogies}
        pos_mask = np.zeros(n, dtype=bool)          # unknown entries of the full state
        rows = np.zeros(n, dtype=bool)              # entries of the derivative in the residual
        for k, (m, name) in enumerate(zip(asm.models, asm.names)):
            if k not in mine and m.states_of_kind(*_SPIN_KINDS).size:
                raise ScenarioError(f"curving: component '{name}' has wheel spins but is "
                                    "not one of the bogies solved")
            if k != body and m.states_of_kind("speed").size:
                raise ScenarioError(f"curving: component '{name}' carries a train speed "
                                    "but is not the car body solved")
            pos_mask[asm.states(name, m.states_of_kind(*_UNKNOWN_KINDS))] = True
            rows[asm.states(name, m.states_of_kind(*_RESIDUAL_KINDS))] = True
        if body is None:
            # the frame is held at x = 0 by an unknown longitudinal pull, the curving
            # resistance that a car body (or a locomotive) supplies to keep the speed constant
            s = bogies[0]
            fx = s.model.state_index("frame.x")
            self.frame_x = int(asm.states(s.name, [fx])[0])
            self.frame_ax = int(asm.states(s.name, s.model.rates_of([fx]))[0])
            self.frame_mass = s.model.frame_mass
            pos_mask[self.frame_x] = False
            self.held = None
            self.pull_scale = 1.0
        else:
            self.held = asm.names[body]
            # the pull's unknown in m/s2 (its share of the train's acceleration), of the
            # size of the other unknowns rather than a million times larger
            self.pull_scale = float(asm.models[body].longitudinal_inertia)
        self.free = np.flatnonzero(pos_mask)
        self.acc_rows = np.flatnonzero(rows)

    def state(self, z: np.ndarray) -> np.ndarray:
        x = self.x0.copy()
        x[self.free] = z[:self.free.size]
        rest = z[self.free.size:-1]
        k = 0
        for s in self.bogies:
            nw = s.spin.size // 2
            r = rest[k:k + 2 * nw]
            k += 2 * nw
            left, right = s.spin[0::2], s.spin[1::2]
            left_rate, right_rate = s.spin_rate[0::2], s.spin_rate[1::2]
            if s.solid:
                twist, rate = r[:nw], r[nw:]
                x[left], x[right] = 0.5 * twist, -0.5 * twist
                x[left_rate], x[right_rate] = rate, rate
            else:
                x[left], x[right] = 0.0, 0.0
                x[left_rate], x[right_rate] = r[:nw], r[nw:]
        return x

    def unknowns(self, x: np.ndarray, pull: float) -> np.ndarray:
        """z of a full state ``x`` and a pull [N]."""
        parts = [x[self.free]]
        for s in self.bogies:
            left, right = s.spin[0::2], s.spin[1::2]
            left_rate, right_rate = s.spin_rate[0::2], s.spin_rate[1::2]
            if s.solid:
                parts.append(np.concatenate((x[left] - x[right],
                                             0.5 * (x[left_rate] + x[right_rate]))))
            else:
                parts.append(np.concatenate((x[left_rate], x[right_rate])))
        return np.concatenate(parts + [[pull / self.pull_scale]])

    def pull(self, z: np.ndarray) -> float:
        """The pull [N] of unknowns ``z``."""
        return float(z[-1]) * self.pull_scale

    def residual(self, z: np.ndarray) -> np.ndarray:
        if self.held is None:
            d = _rhs(self.asm, 0.0, self.state(z))
            d[self.frame_ax] += z[-1] / self.frame_mass    # the pull on the frame [N]
        else:
            self.asm.drive(self.held, PULL_INPUT, self.pull(z))
            d = _rhs(self.asm, 0.0, self.state(z))
        return d[self.acc_rows]

    def solve(self, z0: np.ndarray, jac: bool = False):
        """Powell's hybrid method from ``z0``; ``jac`` gives it the forward-difference
        Jacobian of :meth:`jacobian` (MINPACK's own steps are relative to each unknown, so
        an unknown at a round-off value like 1e-17 gets a step of 1e-25 and a column of
        noise)."""
        from scipy.optimize import root

        sol = root(self.residual, z0, method="hybr", jac=self.jacobian if jac else None,
                   options={"xtol": 1e-13, "maxfev": 20000})
        res = float(np.max(np.abs(self.residual(sol.x))))
        return sol.x, res

    def jacobian(self, z: np.ndarray) -> np.ndarray:
        """d residual / d z by forward differences, steps 1.5e-8 max(|z|, 1e-3)."""
        f0 = self.residual(z)
        jac = np.empty((f0.size, z.size))
        for k in range(z.size):
            h = 1.5e-8 * max(abs(z[k]), 1e-3)
            zk = z.copy()
            zk[k] += h
            jac[:, k] = (self.residual(zk) - f0) / h
        return jac

    def continuation(self, sc: Scenario, track: str, radius: float, cant: float,
                     first: float = 0.125, largest: float = 0.25, smallest: float = 1.0 / 512,
                     tol: float = 1e-6):
        """Newton along the path lambda = 0 ... 1 on which the track's curvature and cant
        are lambda / radius and lambda cant, from the steady state on the straight track:
        steps of ``first``, doubled after a success up to ``largest``, halved after a
        failure down to ``smallest`` (then the last attempt is returned), each started from
        the secant through the last two solutions.  Returns (z, residual) at lambda = 1."""
        comp = sc.component(track)
        params = {k: v for k, v in comp.parameters.items() if k not in SOLVER_PARAMETER_NAMES}

        def curve(lam):
            design = (f"arc {ARC_LENGTH:g} radius={radius / lam!r} cant_angle={lam * cant!r}"
                      if lam > 0.0 else "")
            self.asm.set_parameters(track, {**params, "design.segments": design})

        lam, z, step = 0.0, self.unknowns(self.x0, 0.0), first
        before = None                                   # (lambda, z) of the last but one
        res = math.inf
        try:
            # the straight track: the centred state, unless a running resistance or a
            # traction force moves it (then Newton from there)
            curve(0.0)
            if not float(np.max(np.abs(self.residual(z)))) < tol:
                z, res = self.solve(z, jac=True)
            while lam < 1.0:
                target = min(1.0, lam + step)
                curve(target)
                guess = z if before is None else \
                    z + (z - before[1]) * (target - lam) / (lam - before[0])
                zn, res = self.solve(guess, jac=True)
                if res < tol:
                    before, lam, z = (lam, z), target, zn
                    step = min(2.0 * step, largest)
                elif step / 2.0 < smallest:
                    return zn, res
                else:
                    step /= 2.0
            return z, res
        finally:
            curve(1.0)


def solve(scenario: Scenario, radius: float, cant: float = 0.0, speed: float | None = None,
          component: str = "bogie", track: str = "track", relax_time: float = 5.0,
          overrides: dict | None = None, start: str | None = None) -> CurvingResult:
    """The quasi-static state on a curve of ``radius`` [m] and ``cant`` [rad] at ``speed``
    [m/s] (default: the scenario's), module docstring.  ``start`` is Newton's starting
    point: "relax" (a lone bogie's default) the state a dynamic run into the curve reaches
    within ``relax_time`` [s], "continuation" (a vehicle's only start) the solutions along
    a path from the straight track, curvature and cant scaled by lambda = 0 ... 1.  In a
    scenario with a car body the whole vehicle is solved (a :class:`VehicleResult`;
    ``component`` may name the car body or stay at its default) and ``overrides`` go to
    every bogie (bogie parameters) or to the car body (its parameters)."""
    if start not in (None, "relax", "continuation"):
        raise ScenarioError(f"curving: start = '{start}'; allowed: relax, continuation")
    body = carbody_of(scenario)
    if body is not None:
        if component not in ("bogie", body):
            raise ScenarioError(f"curving: the scenario has a car body '{body}': the whole "
                                f"vehicle is solved, not component '{component}' alone (use "
                                "curving.bogie_alone for one of its bogies)")
        if start == "relax":
            raise ScenarioError("curving: start = 'relax' is for a bogie alone; a vehicle "
                                "starts from the continuation")
        return _solve_vehicle(scenario, body, radius, cant, speed, track, overrides)
    return _solve_bogie(scenario, radius, cant, speed, component, track, relax_time,
                        overrides, start or "relax")


def _solve_bogie(scenario, radius, cant, speed, component, track, relax_time, overrides,
                 start):
    sc = _curved(scenario, radius, cant, track, [component])
    if speed is not None:
        sc.component(component).parameters["speed"] = float(speed)
    if overrides:
        sc.component(component).parameters.update(overrides)
    asm = Assembly.from_scenario(sc)
    role = asm.model(component).role
    if role != "bogie":
        raise ScenarioError(f"curving: component '{component}' is a {role} model; allowed: a "
                            "bogie (or a scenario with a car body)")
    s = _Slots.of(asm, component)
    steady = _Steady(asm, [s], None)
    if start == "continuation":
        z, res = steady.continuation(sc, track, radius, cant)
    else:
        # start: the dynamic path into the curve (the monolithic model integrated from the
        # centred state until the motion has settled), then Newton on the steady equations
        x_relaxed, pull = _relax_bogie(asm, steady.x0, s, relax_time)
        z, res = steady.solve(steady.unknowns(x_relaxed, pull))
    x = steady.state(z)
    _, ys = asm.inputs_outputs(0.0, x)
    bogie = s.model
    v = bogie.speed
    a_nc = v ** 2 / radius * math.cos(cant) + GRAVITY * math.sin(cant)
    out = _wheelsets(bogie, ys[s.index])
    return CurvingResult(radius, cant, v, a_nc, bogie.kinematic_rolling_line(radius), out,
                         float(z[-1]), res, res < 1e-6)


def _wheelsets(bogie, y: np.ndarray, first: int = 1, name: str | None = None) -> list:
    """Per wheelset results of ``bogie`` from its output vector ``y``; with ``name``
    :class:`VehicleWheelsetResult` numbered from ``first``."""
    out = []
    limit = float(prudhomme_limit(bogie.axle_load))
    for i in range(1, bogie.n_wheelsets + 1):
        def get(var):
            return float(y[bogie.output_index(var)])
        wheels = {}
        for side in ("left", "right"):
            pre = f"axle{i}.{side}."
            wheels[side] = {k: get(pre + k) for k in (
                "guiding_force", "vertical_load", "y_over_q", "nadal_ratio",
                "tread_normal_force", "flange_normal_force", "creepage_longitudinal",
                "creepage_lateral", "creepage_spin")}
        sum_y = wheels["left"]["guiding_force"] - wheels["right"]["guiding_force"]
        args = (get(f"axle{i}.wheelset.lateral"), get(f"axle{i}.wheelset.yaw"),
                wheels["left"], wheels["right"], sum_y, limit)
        if name is None:
            out.append(WheelsetResult(i, *args))
        else:
            out.append(VehicleWheelsetResult(first + i - 1, *args, bogie=name, bogie_axle=i))
    return out


def _solve_vehicle(scenario, body, radius, cant, speed, track, overrides):
    bogies = vehicle_bogies(scenario, body)
    sc = _curved(scenario, radius, cant, track, [body] + bogies)
    if speed is not None:
        sc.component(body).parameters["initial.speed"] = float(speed)
        for b in bogies:
            sc.component(b).parameters["speed"] = float(speed)
    if overrides:
        body_names = _parameter_names(sc.component(body).fmu)
        for key, val in overrides.items():
            targets = [b for b in bogies if key in _parameter_names(sc.component(b).fmu)]
            if not targets and key in body_names:
                targets = [body]
            if not targets:
                raise ScenarioError(f"curving: '{key}' is a parameter of neither the bogies "
                                    f"nor the car body '{body}'")
            for t in targets:
                sc.component(t).parameters[key] = val
    asm = Assembly.from_scenario(sc)
    ib = asm.index(body)
    slots = [_Slots.of(asm, b) for b in bogies]
    for s in slots:
        if not s.model.speed_from_carbody:
            raise ScenarioError(f"curving: bogie '{s.name}' of car body '{body}' does not "
                                "take its speed from the car body (speed.source = "
                                "'carbody' needed)")
    steady = _Steady(asm, slots, ib)
    z, res = steady.continuation(sc, track, radius, cant)
    x = steady.state(z)
    growth, freq = _growth(asm, x, body)
    asm.drive(body, PULL_INPUT, steady.pull(z))
    _, ys = asm.inputs_outputs(0.0, x)
    cb = asm.models[ib]
    yb = ys[ib]

    def body_out(var):
        return float(yb[cb.output_index(var)])

    # wheelsets numbered along the vehicle
    order = sorted(((float(xa), s.name, i)
                    for s in slots for i, xa in enumerate(s.model.axle_offsets, start=1)),
                   key=lambda t: -t[0])
    number = {(name, i): k for k, (_, name, i) in enumerate(order, start=1)}
    out = []
    for s in slots:
        ws = _wheelsets(s.model, ys[s.index], 1, s.name)
        for w in ws:
            w.axle = number[(s.name, w.bogie_axle)]
        out += ws
    out.sort(key=lambda w: w.axle)
    v = body_out("vehicle.speed")
    a_nc = v ** 2 / radius * math.cos(cant) + GRAVITY * math.sin(cant)
    pull = steady.pull(z)
    running = body_out("resistance.total")
    traction = body_out("traction.total_force")
    return VehicleResult(
        radius, cant, v, a_nc, slots[0].model.kinematic_rolling_line(radius), out,
        pull + traction - running, res, res < 1e-6, carbody=body, bogies=bogies,
        body_lateral_m=body_out("body.y") - 0.5 * cb.half_pivot_distance ** 2 / radius,
        body_yaw_rad=body_out("body.yaw"),
        body_roll_rad=body_out("body.roll"), pull_N=pull, running_resistance_N=running,
        tractive_force_N=traction, growth_rate_1_s=growth, growth_frequency_Hz=freq)


def _growth(asm: Assembly, x: np.ndarray, body: str) -> tuple[float, float]:
    """The largest real part [1/s] of the eigenvalues of the assembled model linearised at
    ``x`` with the train's speed held (the car body's ``train.external_force`` driven by its
    ``holding_force`` at every evaluation: dV/dt = 0; central differences), and its mode's
    frequency [Hz].  The rigid rotations (the wheels' mean spin angle, the train's
    position) give zero eigenvalues, so a stable steady state reads about 0."""
    asm.drive(body, PULL_INPUT, asm.model(body).holding_force)
    n = x.size
    jac = np.zeros((n, n))
    for k in range(n):
        h = 1e-7 * max(abs(x[k]), 1.0) if abs(x[k]) > 1e-3 else 1e-8
        xp, xm = x.copy(), x.copy()
        xp[k] += h
        xm[k] -= h
        jac[:, k] = (_rhs(asm, 0.0, xp) - _rhs(asm, 0.0, xm)) / (2.0 * h)
    ev = np.linalg.eigvals(jac)
    k = int(np.argmax(ev.real))
    return float(ev[k].real), float(abs(ev[k].imag) / (2.0 * math.pi))


def _run_chunks(rhs, x: np.ndarray, acc, relax_time: float, chunk: float = 0.25,
                settled: float = 0.05) -> np.ndarray:
    """Integrate ``rhs`` from ``x`` (DOP853) in chunks of ``chunk`` [s] until the largest
    acceleration ``acc`` (indices) is below ``settled`` [m/s2, rad/s2] or ``relax_time``
    [s] has passed."""
    from scipy.integrate import solve_ivp

    t = 0.0
    while t < relax_time:
        sol = solve_ivp(rhs, (t, t + chunk), x, method="DOP853", rtol=1e-6, atol=1e-9)
        if not sol.success:
            raise ScenarioError(f"curving: the run into the curve failed at t = {t:g} s "
                                f"({sol.message})")
        x, t = sol.y[:, -1], t + chunk
        if np.max(np.abs(rhs(t, x)[acc])) < settled:
            break
    return x


def _relax_bogie(asm: Assembly, x0: np.ndarray, s: _Slots, relax_time: float):
    """Integrate the assembled model from ``x0`` on the curve until the bogie's largest
    acceleration is small (:func:`_run_chunks`); the frame is held at x = 0 by a stiff,
    critically damped longitudinal spring (a drawbar).  Returns the state and the drawbar
    force [N]."""
    m = s.model
    own_fx = m.state_index("frame.x")
    fx = int(asm.states(s.name, [own_fx])[0])
    fv = int(asm.states(s.name, m.rates_of([own_fx]))[0])
    mass = m.frame_mass
    k = 1e6                                        # [N/m]
    c = 2.0 * np.sqrt(k * mass)                    # [N s/m]

    def rhs(t, x):
        d = _rhs(asm, t, x)
        d[fv] -= (k * x[fx] + c * x[fv]) / mass
        return d

    acc = asm.states(s.name, m.states_of_kind("velocity", "spin_rate"))
    x = _run_chunks(rhs, x0.copy(), acc, relax_time)
    return x, float(-(k * x[fx] + c * x[fv]))


def write(results: list[CurvingResult], out_dir: Path) -> list[Path]:
    """``curving.csv`` (a row per radius and wheelset) and ``curving.json``.  A vehicle adds
    the columns bogie, its axle number, and the car body's lateral displacement and yaw."""
    out_dir.mkdir(parents=True, exist_ok=True)
    files = [out_dir / "curving.csv", out_dir / "curving.json"]
    vehicle = any(isinstance(r, VehicleResult) for r in results)
    with open(files[0], "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["varied parameter", "value", "radius [m]", "cant [rad]", "speed [m/s]",
                    "axle [1]", "lateral [m]",
                    "angle of attack [rad]", "Y left [N]", "Y right [N]", "Y/Q left [1]",
                    "Y/Q right [1]", "Nadal ratio max [1]", "flange force left [N]",
                    "flange force right [N]", "sum Y [N]", "Prud'homme limit [N]",
                    "residual [m/s2]"]
                   + (["bogie", "bogie axle [1]", "body lateral [m]", "body yaw [rad]",
                       "curving resistance [N]"] if vehicle else []))
        for r in results:
            for ws in r.wheelsets:
                row = [r.varied, r.value, r.radius_m, r.cant_rad, r.speed_m_s,
                       ws.axle, ws.lateral_m,
                       ws.angle_of_attack_rad, ws.left["guiding_force"],
                       ws.right["guiding_force"], ws.left["y_over_q"],
                       ws.right["y_over_q"],
                       max(ws.left["nadal_ratio"], ws.right["nadal_ratio"]),
                       ws.left["flange_normal_force"], ws.right["flange_normal_force"],
                       ws.sum_guiding_N, ws.prudhomme_limit_N, r.residual]
                if vehicle:
                    row += [getattr(ws, "bogie", ""), getattr(ws, "bogie_axle", ws.axle),
                            getattr(r, "body_lateral_m", math.nan),
                            getattr(r, "body_yaw_rad", math.nan), r.curving_resistance_N]
                w.writerow(row)
    files[1].write_text(json.dumps([asdict(r) for r in results], indent=1) + "\n")
    return files


def scenario_curve(scenario: Scenario, track: str = "track") -> tuple[float, float]:
    """Radius [m] (signed, + curving left) and cant angle [rad] of the first constant curve
    of the track's design (``design.segments`` or ``design.file``, read by the track's own
    ``railcosim.fmus.track.design``)."""
    from railcosim.fmus.track.design import from_parameters

    design = from_parameters(scenario.component(track).parameters)
    for k in range(design.start.size):
        start, end = design.value_start[:, k], design.value_end[:, k]
        if start[0] != 0.0 and np.array_equal(start, end):
            return 1.0 / float(start[0]), float(start[1])
    raise ScenarioError("curving: no --radius given and the scenario's track design has no "
                        "constant curve")


def scenario_radius(scenario: Scenario, track: str = "track") -> float:
    """The radius [m] of the first constant curve of the track's design."""
    return scenario_curve(scenario, track)[0]


def scenario_cant(scenario: Scenario, track: str = "track") -> float:
    """The cant angle [rad] of the first constant curve of the track's design."""
    return scenario_curve(scenario, track)[1]


def plot(results: list[CurvingResult], path: Path) -> Path:
    """Lateral displacement, angle of attack and guiding forces against the radius (or the
    parameter a sweep varies)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    varied = results[0].varied
    radii = [r.value if varied else r.radius_m for r in results]
    xlabel = varied if varied else "curve radius [m]"
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    for i in range(len(results[0].wheelsets)):
        ws = [r.wheelsets[i] for r in results]
        axes[0].plot(radii, [1e3 * w.lateral_m for w in ws], "o-", label=f"axle {i + 1}")
        axes[1].plot(radii, [1e3 * w.angle_of_attack_rad for w in ws], "o-")
        axes[2].plot(radii, [abs(w.sum_guiding_N) / 1e3 for w in ws], "o-",
                     label=f"|sum Y| axle {i + 1}")
    axes[2].plot(radii, [r.wheelsets[0].prudhomme_limit_N / 1e3 for r in results], "k--",
                 label="Prud'homme limit")
    for ax, lab in zip(axes, ("lateral displacement [mm]", "angle of attack [mrad]",
                              "guiding force [kN]")):
        ax.set_xlabel(xlabel)
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    axes[2].legend(fontsize=7)
    r0 = results[0]
    fig.suptitle(f"Quasi-static curving at {r0.speed_m_s:g} m/s, cant {r0.cant_rad:g} rad",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
