"""Quasi-static curving: the steady state of a scenario's bogie on a constant curve, solved
from the same model equations the FMUs integrate (``railcosim curving``).

The scenario's track gets a constant arc of radius R [m] (signed: + curving left) and cant
[rad] over its whole length, perfect geometry (no irregularity), and the bogie runs at
constant speed.  In the steady state every coordinate of the bogie and the track is at
rest in the track-following frame, except the wheels' spin: each wheel turns at a constant
perturbation rate beta' on top of V / r0 (the two wheels of a solid axle at the same rate,
twisted against each other by a constant angle; independently rotating wheels each at its
own rate).  The unknowns are the positions, the twist and the spin rates, and the running
means of Y/Q (which settle at Y/Q); the residual is every acceleration and every rate of a
running mean.  The nonlinear system (creep saturation and flange contact included) is
solved by ``scipy.optimize.root`` (Powell's hybrid method) started from the state a dynamic
run into the curve reaches (the monolithic model integrated from the centred state until
its accelerations are small): from the kinematic rolling line y0 = e r0 / (gamma_e R)
(Bettaieb 2012, eq 3) alone Newton does not find the flanging solutions of a stiff bogie.

Results per wheelset: lateral displacement [m], angle of attack (yaw to the local track)
[rad], per wheel the creep forces [N], the flange force [N], the guiding force Y [N], Y/Q
and its ratio to the Nadal limit, and the sum of the guiding forces of the axle against
Prud'homme's limit (Sigma Y)lim = alpha (10 + 2 Q0 / 3) kN, 2 Q0 the static axle load in kN
(alpha = 1 here; EN 14363 uses 0.85 for freight wagons).
"""

from __future__ import annotations

import copy
import csv
import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from fmus.common.units import GRAVITY

from .errors import ScenarioError
from .monolithic import Assembly
from .scenario import Scenario

#: [m] length of the constant arc the solver puts on the track (longer than any vehicle)
ARC_LENGTH = 1.0e5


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


def _curved(scenario: Scenario, radius: float, cant: float, speed: float | None,
            component: str, track: str) -> Scenario:
    sc = copy.deepcopy(scenario)
    names = [c.name for c in sc.components]
    for name in (component, track):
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
    if speed is not None:
        sc.component(component).parameters["speed"] = float(speed)
    return sc


def solve(scenario: Scenario, radius: float, cant: float = 0.0, speed: float | None = None,
          component: str = "bogie", track: str = "track", relax_time: float = 5.0,
          overrides: dict | None = None) -> CurvingResult:
    """The quasi-static state on a curve of ``radius`` [m] and ``cant`` [rad] at ``speed``
    [m/s] (default: the scenario's), module docstring; ``relax_time`` [s] bounds the
    dynamic run that gives Newton its starting point."""
    from scipy.optimize import root

    sc = _curved(scenario, radius, cant, speed, component, track)
    if overrides:
        sc.component(component).parameters.update(overrides)
    asm = Assembly.from_scenario(sc)
    names = asm.names
    b = names.index(component)
    bogie, bsl = asm.models[b], asm.slices[b]
    nq, nw = bogie.n_q, bogie.n_wheelsets
    spin = bogie._ispin                                  # positions of the spin angles in q
    solid = bogie.p["axle.torsional_stiffness"] > 0.0 or bogie.p["axle.torsional_damping"] > 0.0
    x0 = asm.initial_state()
    n = x0.size

    # which entries of the full state are unknown positions (velocities stay 0)
    pos_mask = np.zeros(n, dtype=bool)
    for m, sl in zip(asm.models, asm.slices):
        if m is bogie:
            pos_mask[sl.start:sl.start + nq] = True
            pos_mask[sl.start + 2 * nq:sl.stop] = True     # running means of Y/Q
        elif m.n_states:
            pos_mask[sl.start:sl.start + m.n_states // 2] = True
    spin_full = bsl.start + spin                          # beta_L, beta_R of each axle
    pos_mask[spin_full] = False                           # spins handled below
    # the frame is held at x = 0 by an unknown longitudinal pull, the curving resistance
    # that a car body (or a locomotive) supplies to keep the speed constant
    frame_x = bsl.start
    frame_ax = bsl.start + nq
    frame_mass = bogie.p["frame.mass"]
    pos_mask[frame_x] = False
    free = np.flatnonzero(pos_mask)

    def state(z):
        x = x0.copy()
        x[free] = z[:free.size]
        rest = z[free.size:-1]
        left, right = spin_full[0::2], spin_full[1::2]
        if solid:
            twist, rate = rest[:nw], rest[nw:]
            x[left], x[right] = 0.5 * twist, -0.5 * twist
            x[left + nq], x[right + nq] = rate, rate
        else:
            x[left], x[right] = 0.0, 0.0
            x[left + nq], x[right + nq] = rest[:nw], rest[nw:]
        return x

    acc_rows = []
    for m, sl in zip(asm.models, asm.slices):
        if m is bogie:
            acc_rows += list(range(sl.start + nq, sl.start + 2 * nq))   # every acceleration
            acc_rows += list(range(sl.start + 2 * nq, sl.stop))          # mean rates
        elif m.n_states:
            h = m.n_states // 2
            acc_rows += list(range(sl.start + h, sl.stop))
    acc_rows = np.array(acc_rows)

    def residual(z):
        d = asm.rhs(0.0, state(z))
        d[frame_ax] += z[-1] / frame_mass                 # the pull on the frame [N]
        return d[acc_rows]

    # start: the dynamic path into the curve (the monolithic model integrated from the
    # centred state until the motion has settled), then Newton on the steady equations
    x_relaxed, pull = _relax(asm, x0, bogie, bsl, relax_time)
    left, right = spin_full[0::2], spin_full[1::2]
    if solid:
        spins = np.concatenate((x_relaxed[left] - x_relaxed[right],
                                0.5 * (x_relaxed[left + nq] + x_relaxed[right + nq])))
    else:
        spins = np.concatenate((x_relaxed[left + nq], x_relaxed[right + nq]))
    z0 = np.concatenate((x_relaxed[free], spins, [pull]))
    sol = root(residual, z0, method="hybr", options={"xtol": 1e-13, "maxfev": 20000})
    y_kin = _kinematic_lateral(bogie, radius)
    x = state(sol.x)
    res = float(np.max(np.abs(residual(sol.x))))
    _, ys = asm.inputs_outputs(0.0, x)
    y = ys[b]
    v = bogie.speed
    a_nc = v ** 2 / radius * math.cos(cant) + GRAVITY * math.sin(cant)
    out = []
    q0 = bogie.contact.axle_load / 2.0
    for i in range(1, nw + 1):
        def get(name):
            return float(y[bogie.output_index(name)])
        wheels = {}
        for side in ("left", "right"):
            pre = f"axle{i}.{side}."
            wheels[side] = {k: get(pre + k) for k in (
                "guiding_force", "vertical_load", "y_over_q", "nadal_ratio",
                "tread_normal_force", "flange_normal_force", "creepage_longitudinal",
                "creepage_lateral", "creepage_spin")}
        sum_y = wheels["left"]["guiding_force"] - wheels["right"]["guiding_force"]
        out.append(WheelsetResult(
            i, get(f"axle{i}.wheelset.lateral"), get(f"axle{i}.wheelset.yaw"),
            wheels["left"], wheels["right"], sum_y,
            1e3 * (10.0 + (2.0 * q0 / 1e3) / 3.0)))
    return CurvingResult(radius, cant, v, a_nc, y_kin, out, float(sol.x[-1]), res,
                         res < 1e-6)


def _relax(asm: Assembly, x0: np.ndarray, bogie, bsl: slice, relax_time: float,
           chunk: float = 0.25, settled: float = 0.05) -> np.ndarray:
    """Integrate the assembled model from ``x0`` on the curve (DOP853) in chunks of
    ``chunk`` [s] until the bogie's largest acceleration is below ``settled`` [m/s2, rad/s2]
    or ``relax_time`` [s] has passed; the frame is held at x = 0 by a stiff, critically
    damped longitudinal spring (a drawbar).  Returns the state and the drawbar force [N]."""
    from scipy.integrate import solve_ivp

    nq = bogie.n_q
    fx, fv = bsl.start, bsl.start + nq
    mass = bogie.p["frame.mass"]
    k = 1e6                                        # [N/m]
    c = 2.0 * np.sqrt(k * mass)                    # [N s/m]

    def rhs(t, x):
        d = asm.rhs(t, x)
        d[fv] -= (k * x[fx] + c * x[fv]) / mass
        return d

    x, t = x0.copy(), 0.0
    acc = slice(bsl.start + nq, bsl.start + 2 * nq)
    while t < relax_time:
        sol = solve_ivp(rhs, (t, t + chunk), x, method="DOP853", rtol=1e-6, atol=1e-9)
        if not sol.success:
            raise ScenarioError(f"curving: the run into the curve failed at t = {t:g} s "
                                f"({sol.message})")
        x, t = sol.y[:, -1], t + chunk
        if np.max(np.abs(rhs(t, x)[acc])) < settled:
            break
    return x, float(-(k * x[fx] + c * x[fv]))


def _kinematic_lateral(bogie, radius: float) -> float:
    """e r0 / (gamma_e R) [m] (signed like R; the wheelsets run that far outwards) with the
    tread's conicity at the centre (a cone's gamma)."""
    prof = bogie.contact.profile
    g = getattr(prof, "conicity", None)
    if g is None:
        r = prof.tread(np.array([-1e-4, 1e-4])).rolling_radius
        g = float((r[1] - r[0]) / 2e-4)
    e, r0 = bogie.contact.e, bogie.contact.r0
    return e * r0 / (g * radius) if g > 0 else 0.0


def write(results: list[CurvingResult], out_dir: Path) -> list[Path]:
    """``curving.csv`` (a row per radius and wheelset) and ``curving.json``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    files = [out_dir / "curving.csv", out_dir / "curving.json"]
    with open(files[0], "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["varied parameter", "value", "radius [m]", "cant [rad]", "speed [m/s]",
                    "axle [1]", "lateral [m]",
                    "angle of attack [rad]", "Y left [N]", "Y right [N]", "Y/Q left [1]",
                    "Y/Q right [1]", "Nadal ratio max [1]", "flange force left [N]",
                    "flange force right [N]", "sum Y [N]", "Prud'homme limit [N]",
                    "residual [m/s2]"])
        for r in results:
            for ws in r.wheelsets:
                w.writerow([r.varied, r.value, r.radius_m, r.cant_rad, r.speed_m_s,
                            ws.axle, ws.lateral_m,
                            ws.angle_of_attack_rad, ws.left["guiding_force"],
                            ws.right["guiding_force"], ws.left["y_over_q"],
                            ws.right["y_over_q"],
                            max(ws.left["nadal_ratio"], ws.right["nadal_ratio"]),
                            ws.left["flange_normal_force"], ws.right["flange_normal_force"],
                            ws.sum_guiding_N, ws.prudhomme_limit_N, r.residual])
    files[1].write_text(json.dumps([asdict(r) for r in results], indent=1) + "\n")
    return files


def scenario_radius(scenario: Scenario, track: str = "track") -> float:
    """The radius [m] of the first arc of the track's ``design.segments``."""
    text = str(scenario.component(track).parameters.get("design.segments", ""))
    for seg in text.split(";"):
        words = seg.split()
        if words and words[0] == "arc":
            for w in words[2:]:
                if w.startswith("radius="):
                    return float(w.split("=", 1)[1])
    raise ScenarioError("curving: no --radius given and the scenario's track has no arc in "
                        "design.segments")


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
