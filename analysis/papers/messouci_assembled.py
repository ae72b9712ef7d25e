"""Messouci's example vehicle on our FMU models: a ``MessouciVehicle`` (the paper's table,
``railcosim.analysis.papers.messouci``) turned into the parameter values of the scenario
``scenarios/messouci_fig4.toml`` (the CoachMessouci car body on two Y32Bogie models and a
rigid track), so that the assembled models and the paper's equations are compared on the
same data, figure by figure.

The mapping (SI; the scenario file's header says why each is so):

    body_mass, body_rho_x, body_rho_z   body.mass, body.roll_inertia = M Q_x^2,
                                        body.yaw_inertia = M Q_z^2 (s0 is not modelled)
    secondary_k*, secondary_c*          secondary.stiffness_*, damping_* = 4 x per spring
    antiyaw_stiffness, antiyaw_lever    secondary.yaw_stiffness = 2 K0_bar b0_bar^2 (eq 1)
    bogie_mass, bogie_rho_*             frame.mass, frame.*_inertia = M Q^2
    wheelset_mass + axlebox_mass        wheelset.mass; roll/yaw m rho_z^2 + m_hat d^2; spin
                                        m rho_y^2
    primary_k*, primary_c*              primary.stiffness_*, damping_* = 2 x per axle box
    c_phi, c_phi_trailing               axle.torsional_damping = the larger, and
                                        axle{1,2}.torsional_damping_factor
    conicity, contact_angle, ...        contact.conicity, contact.contact_angle,
                                        contact.rail_profile_radius, contact.rolling_radius,
                                        contact.half_gauge
    axle_mass (eq 37)                   static.axle_load = W g (g = 9.80665 m/s^2)
    semi_wheelbase, semi_bogie_distance axle{1,2}.x, pivot.half_distance, the bogies' start
                                        positions and the track's axle offsets

The heights of the table are the car body's defaults (``COACH_MESSOUCI``) and are not
mapped; ``gravity_factor`` has no counterpart (our gravitational stiffness comes from the
contact geometry itself): a vehicle with gravity_factor != 1 is refused.
"""

from __future__ import annotations

import copy
from typing import Iterable

from railcosim.fmus.common.units import GRAVITY
from railcosim.master.errors import ScenarioError
from railcosim.master.scenario import Scenario, find_scenario

from .. import stability_map as sm
from .messouci import MESSOUCI_VEHICLE, MessouciVehicle

#: The scenario every figure starts from.
SCENARIO = "messouci_fig4"
BOGIES = ("bogie1", "bogie2")
#: The speed the maps vary: the car body's (the bogies read it, speed.source = "carbody").
SPEED = ("body", "initial.speed")
#: Fields of MessouciVehicle that the assembled model does not take (module docstring).
NOT_MAPPED = ("gravity", "gravity_factor", "body_cg_offset", "body_product_xz",
              "body_cg_height", "secondary_half_height", "secondary_damper_height",
              "bogie_cg_height", "primary_half_height", "secondary_spring_base",
              "secondary_damper_base", "axle_radius", "body_rho_y", "bogie_rho_y",
              "secondary_half_spacing_x", "secondary_half_spacing_y", "primary_half_spacing",
              "antiyaw_lever")


def overrides(p: MessouciVehicle) -> dict[str, dict[str, float]]:
    """{component: {parameter: value}} of the scenario for the vehicle ``p``."""
    if p.gravity_factor != 1.0:
        raise ScenarioError(f"messouci_assembled: gravity_factor = {p.gravity_factor!r} has "
                            "no counterpart in the assembled model (its gravitational "
                            "stiffness comes from the contact geometry); allowed: 1")
    c1, c2 = p.wheelset_c_phi(1), p.wheelset_c_phi(2)
    c_top = max(c1, c2)
    factors = (1.0, 1.0) if c_top == 0.0 else (c1 / c_top, c2 / c_top)
    bogie = {
        "frame.mass": p.bogie_mass,
        "frame.roll_inertia": p.bogie_mass * p.bogie_rho_x ** 2,
        "frame.pitch_inertia": p.bogie_mass * p.bogie_rho_y ** 2,
        "frame.yaw_inertia": p.bogie_mass * p.bogie_rho_z ** 2,
        "wheelset.mass": p.wheelset_mass + p.axlebox_mass,
        "wheelset.roll_yaw_inertia": (p.wheelset_mass * p.wheelset_rho_z ** 2
                                      + p.axlebox_mass * p.primary_half_spacing ** 2),
        "wheelset.spin_inertia": p.wheelset_mass * p.wheelset_rho_y ** 2,
        "primary.half_spacing": p.primary_half_spacing,
        "primary.stiffness_x": 2.0 * p.primary_kx,
        "primary.stiffness_y": 2.0 * p.primary_ky,
        "primary.stiffness_z": 2.0 * p.primary_kz,
        "primary.damping_x": 2.0 * p.primary_cx,
        "primary.damping_y": 2.0 * p.primary_cy,
        "axle.torsional_damping": c_top,
        "axle1.torsional_damping_factor": factors[0],
        "axle2.torsional_damping_factor": factors[1],
        "axle1.x": p.semi_wheelbase,
        "axle2.x": -p.semi_wheelbase,
        "static.axle_load": p.axle_mass * GRAVITY,
        "contact.conicity": p.conicity,
        "contact.contact_angle": p.contact_angle,
        "contact.rail_profile_radius": p.rail_profile_radius,
        "contact.rolling_radius": p.rolling_radius,
        "contact.half_gauge": p.half_gauge,
    }
    a = p.semi_bogie_distance
    body = {
        "body.mass": p.body_mass,
        "body.roll_inertia": p.body_mass * p.body_rho_x ** 2,
        "body.yaw_inertia": p.body_mass * p.body_rho_z ** 2,
        "pivot.half_distance": a,
        "secondary.stiffness_x": 4.0 * p.secondary_kx,
        "secondary.stiffness_y": 4.0 * p.secondary_ky,
        "secondary.stiffness_z": 4.0 * p.secondary_kz,
        "secondary.damping_x": 4.0 * p.secondary_cx,
        "secondary.damping_y": 4.0 * p.secondary_cy,
        "secondary.damping_z": 4.0 * p.secondary_cz,
        "secondary.yaw_stiffness": 2.0 * p.antiyaw_stiffness * p.antiyaw_lever ** 2,
    }
    track = {f"axle{n}.offset": x for n, x in
             enumerate((a + p.semi_wheelbase, a - p.semi_wheelbase,
                        -a + p.semi_wheelbase, -a - p.semi_wheelbase), start=1)}
    out = {"body": body, "track": track}
    for name, sign in zip(BOGIES, (1.0, -1.0)):
        out[name] = {**bogie, "start_position": sign * a}
    return out


def scenario(p: MessouciVehicle = MESSOUCI_VEHICLE, terms: dict | None = None) -> Scenario:
    """The scenario of ``p``: ``SCENARIO`` with ``overrides(p)`` written into its
    components, and ``terms`` (bogie parameters, e.g. {"contact.spin_moment": False}) on
    both bogies."""
    sc = copy.deepcopy(Scenario.from_file(find_scenario(SCENARIO)))
    for comp, values in overrides(p).items():
        sc.component(comp).parameters.update(values)
    for name in BOGIES:
        sc.component(name).parameters.update(terms or {})
    return sc


#: MessouciVehicle fields and the scenario parameter a map over them sets (c_phi: every
#: wheelset's damper, as the paper's Figs 4-10 vary it).
MAP_PARAMETERS = {"c_phi": "axle.torsional_damping", "conicity": "contact.conicity",
                  "primary_kx": "primary.stiffness_x", "primary_ky": "primary.stiffness_y",
                  "antiyaw_stiffness": "body.secondary.yaw_stiffness"}
#: Factor from the paper's value of a MAP_PARAMETERS field to the scenario parameter's.
MAP_FACTORS = {"primary_kx": 2.0, "primary_ky": 2.0}


def critical_speeds(p: MessouciVehicle, speeds: Iterable[float],
                    terms: dict | None = None) -> dict:
    """The first and second critical speeds [m/s] and every crossing of the assembled
    vehicle ``p`` on the speed grid (``stability_map.map_column`` of one value, in this
    process)."""
    sc = scenario(p, terms)
    target = [("bogie1", "axle.torsional_damping"), ("bogie2", "axle.torsional_damping")]
    value = sc.component("bogie1").parameters["axle.torsional_damping"]
    return sm.map_column(sc, target, value, [float(v) for v in speeds], *SPEED)


def stability_map(p: MessouciVehicle, name: str, values: Iterable[float],
                  speeds: Iterable[float], workers: int | None = 0,
                  terms: dict | None = None, progress: bool = False) -> sm.StabilityMap:
    """The map of the MessouciVehicle field ``name`` (one of ``MAP_PARAMETERS``) over
    ``values`` (the paper's units: per axle box for K_x) against ``speeds`` [m/s] on the
    assembled vehicle ``p``; the map's values are the scenario parameter's."""
    if name not in MAP_PARAMETERS:
        raise ScenarioError(f"messouci_assembled: no map over '{name}'; allowed: "
                            f"{', '.join(MAP_PARAMETERS)}")
    factor = MAP_FACTORS.get(name, 1.0)
    if name == "antiyaw_stiffness":
        factor = 2.0 * p.antiyaw_lever ** 2
    vals = [factor * float(v) for v in values]
    sc = scenario(p, terms)
    if name == "c_phi" and p.c_phi_trailing is not None:
        raise ScenarioError("messouci_assembled: a c_phi map sets every wheelset's damper; "
                            "c_phi_trailing must be None")
    return sm.stability_map(sc, MAP_PARAMETERS[name], vals, [float(v) for v in speeds],
                            *SPEED, workers=workers, progress=progress)


def cosimulate_point(scenario_name: str, stop: float, out_dir) -> dict:
    """Co-simulate a point of a map (a scenario of the FMUs, e.g. ``messouci_fig4_inside``)
    for ``stop`` seconds and compare the growth rate of each bogie's leading wheelset
    (``analysis.hunting.envelope_rate`` from 0.3 s on) with the real part of the linear
    hunting mode of the same scenario centred (the least damped mode between 3 and 15 Hz
    whose dominant coordinate is a lateral displacement or yaw, ``analysis.modes``).

    Returns the speed [m/s], the linear mode (real part [1/s], frequency [Hz]), per bogie the
    fitted rate [1/s], the peaks used, the largest lateral displacement [m] and flange
    normal force [N], the CPU time [s] and the bogie 1 trace (time [s], lateral [m])."""
    import time as _time

    import numpy as np

    from railcosim.master import load_scenario, simulate

    from ..hunting import envelope_rate
    from ..modes import ModeNamer
    from ..monolithic import Assembly

    sc = load_scenario(find_scenario(scenario_name))
    sc.simulation.stop_time = float(stop)
    t0 = _time.process_time()
    run = simulate(sc, out_dir)
    cpu = _time.process_time() - t0
    res = run.results
    asm = Assembly.from_scenario(sc, {b: {"initial.lateral": 0.0} for b in BOGIES})
    lam, vec = np.linalg.eig(asm.jacobian())
    namer = ModeNamer(asm)
    hunting = [lam[j] for j in range(lam.size) if 2 * np.pi * 3 < lam[j].imag < 2 * np.pi * 15
               and namer.describe(vec[:, j]).coordinate.endswith((".y", ".yaw"))]
    mode = max(hunting, key=lambda z: z.real)
    out = {"scenario": scenario_name, "speed_m_s": float(sc.component(SPEED[0]).parameters[
        SPEED[1]]), "stop_s": float(stop), "completed": run.completed, "error": run.error,
           "linear_real_1_s": float(mode.real),
           "linear_frequency_Hz": float(mode.imag / (2 * np.pi)), "cpu_s": cpu, "bogies": {}}
    for b in BOGIES:
        y = res[f"{b}.axle1.wheelset.lateral"]
        rate, peaks = envelope_rate(res.time, y, 0.3)
        out["bogies"][b] = {"rate_1_s": rate, "peaks": peaks,
                            "max_lateral_m": float(np.abs(y).max()),
                            "flange_force_max_N": float(
                                res[f"{b}.axle1.right.flange_normal_force"].max())}
    out["time_s"] = res.time.tolist()
    out["lateral_m"] = res["bogie1.axle1.wheelset.lateral"].tolist()
    return out


def lateral_group(asm, jac) -> dict:
    """Messouci's lateral group in our assembled vehicle (Messouci, eq 28, section 4.3).

    The states are transformed so that each wheelset's two spins become their half sum
    (the longitudinal group: both wheels alike) and half difference (the lateral group);
    the lateral group is then every y, roll, yaw (and the car body's vy) with its rate and
    the spin differences with theirs.  Returns the transformation T (columns: the new
    coordinates in the old), the boolean mask of the lateral group in the new coordinates,
    their names, and the coupling between the groups: the largest |entry| of the cross
    blocks of T^-1 J T, absolute [1/s or 1/s^2] and relative to the largest entry."""
    import numpy as np

    names = [f"{n}.{s.name}" for n, m in zip(asm.names, asm.models) for s in m.state_specs]
    n = len(names)
    t = np.eye(n)
    new = list(names)
    lateral = np.array([q.replace("_rate", "").endswith((".y", ".roll", ".yaw", ".vy"))
                        for q in names])
    for i, q in enumerate(names):
        if ".left.spin" in q:
            j = names.index(q.replace(".left.", ".right."))
            t[:, i] = 0.0
            t[:, j] = 0.0
            t[i, i] = t[j, i] = 0.5          # half sum
            t[i, j], t[j, j] = 0.5, -0.5     # half difference
            new[i] = q.replace(".left.spin", ".spin_sum")
            new[j] = q.replace(".left.spin", ".spin_difference")
            lateral[j] = True
    jt = np.linalg.solve(t, jac @ t)
    cross = max(float(np.abs(jt[np.ix_(lateral, ~lateral)]).max()),
                float(np.abs(jt[np.ix_(~lateral, lateral)]).max()))
    return {"transform": t, "lateral": lateral, "names": new, "cross_abs": cross,
            "cross_rel": cross / float(np.abs(jt).max())}
