"""Messouci's vehicle on our FMU models beside the paper's equations: the section "Our FMU
models" of ``docs/messouci.md`` (``validation/messouci_report.py`` calls ``compute`` and
``markdown``; alone, ``python validation/messouci_vehicle.py`` prints the section).

Every case is a ``MessouciVehicle`` (the paper's data, ``analysis/papers/messouci.py``) run
twice on the same data: through Messouci's equations (``messouci.critical_speeds``) and
through our assembled models (``messouci_assembled.critical_speeds``: the CoachMessouci car
body on two Y32Bogie models and a rigid track, linearised by finite differences, every
eigenvalue counted, ``analysis/stability_map.py``'s rules).  Then the terms our contact
model adds to the paper's (Messouci, eqs 2-4 and 35-36) are switched one by one, and two
points of the Fig. 4 map are checked by co-simulation of the FMUs.  SI units throughout.
"""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from railcosim.analysis.papers import messouci as ms  # noqa: E402
from railcosim.analysis.papers import messouci_assembled as ma  # noqa: E402

P = ms.MESSOUCI_VEHICLE
#: Speed grid of the assembled model's searches [m/s] (each crossing refined by Brent's
#: method to 1e-4 m/s + 1e-6 V, analysis/stability_map.py); 300 m/s is the car body's limit.
SPEEDS = (0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0,
          80.0, 90.0, 100.0, 120.0, 140.0, 160.0, 180.0, 200.0, 250.0, 300.0)
PAPER_SPEEDS = np.geomspace(0.02, 300.0, 80)
K0 = P.antiyaw_stiffness

#: The cases compared on the same data: (label, the vehicle).
CASES = (
    [(f"Fig. 2/6: gamma_e {ge}, C_phi 0.5 MN m s/rad, K0_bar {k0 / 1e6:g} MN/m",
      replace(P, conicity=ge, antiyaw_stiffness=k0)) for k0 in (0.0, K0) for ge in (0.1, 0.2, 0.3)]
    + [(f"Fig. 4: gamma_e {ge}, C_phi {c:g} N m s/rad, K0_bar 0",
        replace(P, conicity=ge, c_phi=c, antiyaw_stiffness=0.0))
       for c in (1e3, 1e4) for ge in (0.1, 0.2, 0.3)]
    + [(f"Fig. 5: gamma_e {ge}, C_phi 5000 N m s/rad (the stated common point), K0_bar 0",
        replace(P, conicity=ge, c_phi=5e3, primary_kx=ms.FIG5_KX, antiyaw_stiffness=0.0))
       for ge in (0.1, 0.2, 0.3)]
    + [(f"Fig. 3: C_phi1 {c:g}, C_phi2 0, gamma_e 0.2, K0_bar 0",
        replace(P, c_phi=c, c_phi_trailing=0.0, antiyaw_stiffness=0.0)) for c in (1e3, 0.5e6)]
    + [("free wheels, no anti-yaw restraint, K_x 5 MN/m, gamma_e 0.2",
        replace(P, c_phi=0.0, antiyaw_stiffness=0.0))]
    + [(f"free wheels, K0_bar 3.6 MN/m, K_x 10 MN/m, gamma_e {ge} (Fig. {9 if ge == 0.1 else 10})",
        replace(P, c_phi=0.0, primary_kx=10e6, conicity=ge)) for ge in (0.1, 0.2)]
)

#: Our contact terms beyond Messouci's eqs 35-36, as bogie parameters (docs/validation.md,
#: "Mazilu 2009: our contact term by term", has the same switches).
PAPER_TERMS = {"contact.roll_rate_creepage": False, "contact.contact_plane_projection": False,
               "contact.lateral_force_load_transfer": False, "contact.spin_moment": True}
TERMS = (
    ("the paper's creepages: no roll-rate creepage, no contact-plane projection, no "
     "lateral-force load transfer (Kalker's f11, f22, f23, f33 as eqs 35-36)", PAPER_TERMS),
    ("+ roll-rate creepage", {**PAPER_TERMS, "contact.roll_rate_creepage": True}),
    ("+ contact-plane projection", {**PAPER_TERMS, "contact.contact_plane_projection": True}),
    ("+ lateral-force load transfer", {**PAPER_TERMS,
                                       "contact.lateral_force_load_transfer": True}),
    ("all three (= the scenarios)", {}),
    ("all three, without Kalker's spin moment f33", {"contact.spin_moment": False}),
)
TERM_VEHICLES = (("second critical speed, gamma_e 0.2, C_phi 0.5 MN m s/rad, K0_bar 3.6 MN/m",
                  P, "second"),
                 ("first critical speed, gamma_e 0.2, C_phi 5000 N m s/rad, K0_bar 3.6 MN/m",
                  replace(P, c_phi=5e3), "first"))
#: The two co-simulated points of the Fig. 4 map (scenarios/messouci_fig4_{inside,outside}).
COSIM = (("inside", 2.5), ("outside", 1.3))


def _paper(p) -> ms.CriticalSpeeds:
    return ms.critical_speeds(p, PAPER_SPEEDS)


def compute(workers: int | None = None, cosim_dir: Path | None = None,
            progress: bool = False) -> dict:
    """Every case on both models, the term table, the co-simulated points (``cosim_dir``:
    where their runs go; None: not run)."""
    from railcosim.master import build
    from railcosim.master.parallel import call, run_parallel

    t0 = time.perf_counter()
    job = {"function": ma.critical_speeds, "speeds": SPEEDS}
    jobs = {("case", k): {**job, "p": p} for k, (_, p) in enumerate(CASES)}
    for i, (_, p, _) in enumerate(TERM_VEHICLES):
        for j, (_, terms) in enumerate(TERMS):
            jobs[("terms", i, j)] = {**job, "p": p, "terms": terms}
    if cosim_dir is not None:
        build.build(None, log=None)
        for case, stop in COSIM:
            jobs[("cosim", case)] = {"function": ma.cosimulate_point,
                                     "scenario_name": f"messouci_fig4_{case}", "stop": stop,
                                     "out_dir": Path(cosim_dir) / case}
    done = run_parallel(call, jobs, workers=workers, description="messouci: our FMU models",
                        progress=progress)
    failed = {str(k): f"{type(v).__name__}: {v}" for k, v in done.items()
              if isinstance(v, Exception)}
    cases = []
    for k, (label, _p) in enumerate(CASES):
        r = done[("case", k)]
        cases.append({"label": label,
                       "ours": None if isinstance(r, Exception) else _slim(r)})
    terms = []
    for i, (label, _p, which) in enumerate(TERM_VEHICLES):
        rows = [{"terms": t, "ours": None if isinstance(done[("terms", i, j)], Exception)
                 else _slim(done[("terms", i, j)])} for j, (t, _) in enumerate(TERMS)]
        terms.append({"label": label, "which": which, "rows": rows})
    cosim = [done[("cosim", c)] for c, _ in COSIM if ("cosim", c) in done
             and not isinstance(done[("cosim", c)], Exception)]
    return {"cases": cases, "terms": terms, "cosim": cosim, "failures": failed,
            "speeds_m_s": list(SPEEDS),
            "wall_s": time.perf_counter() - t0}


def state_count() -> dict:
    """The assembled vehicle's states: all, positions, and the positions of the lateral group
    (y, roll, yaw of every body and the wheel spins) against the others (x, z, pitch, the
    train's travel), by name."""
    from railcosim.analysis.monolithic import Assembly

    asm = Assembly.from_scenario(ma.scenario(P), {"body": {"initial.speed": 60.0}})
    pos = [f"{n}.{m.state_specs[i].name}" for n, m in zip(asm.names, asm.models)
           for i in m.states_of_kind("position", "spin", "travel")]
    group = ma.lateral_group(asm, asm.jacobian())
    lat = [q for q, k in zip(group["names"], group["lateral"])
           if k and not q.endswith(("rate", ".vy"))]
    return {"states": int(asm.n_states), "positions": len(pos), "lateral": len(lat),
            "wheelset_roll": sum(q.endswith("wheelset.roll") for q in lat),
            "spin_differences": sum(q.endswith("spin_difference") for q in lat),
            "cross_abs": group["cross_abs"], "cross_rel": group["cross_rel"]}


def _slim(r: dict) -> dict:
    return {k: r[k] for k in ("first_critical_speed_m_s", "second_critical_speed_m_s",
                              "stable_at_lowest", "crossings", "evaluations", "wall_s")}


# --------------------------------------------------------------------------- markdown
def speed_text(x, lowest: float, highest: float, fmt: str = "{:.3g}") -> str:
    """A critical speed [m/s] for a table: nan = stable already at the grid's lowest speed
    ("< lowest"), inf = stable to its highest ("> highest"), None = "-"."""
    if x is None:
        return "-"
    if isinstance(x, float) and math.isnan(x):
        return f"< {lowest:g}"
    if isinstance(x, float) and math.isinf(x):
        return f"> {highest:g}"
    return fmt.format(x)


def _v(x, lowest=SPEEDS[0], highest=SPEEDS[-1]) -> str:
    return speed_text(x, lowest, highest)


def _stable_range(first, second, stable_at_lowest) -> bool:
    """A stable range exists: stable at the lowest speed, or a first critical speed."""
    return bool(stable_at_lowest) or (isinstance(first, float) and math.isfinite(first))


def paper_columns(p) -> dict:
    """The paper's equations as printed and with reading R22 for the vehicle ``p``: first
    and second critical speeds [m/s], stable at the grid's lowest speed (computed when the
    report is written: the saved assembled results hold only ours)."""
    out = {}
    for key, q in (("paper", p), ("r22", replace(p, spin_reference_inertia=True))):
        r = _paper(q)
        out.update({f"{key}_first_m_s": r.first, f"{key}_second_m_s": r.second,
                    f"{key}_stable_at_lowest": r.stable_at_start})
    return out


def _diff(ours, paper) -> str:
    if all(isinstance(x, float) and math.isfinite(x) for x in (ours, paper)) and paper:
        return f"{100 * (ours / paper - 1):+.1f} %"
    return ""


def _ours(c, key):
    return math.nan if c["ours"] is None else c["ours"][key]


def _states_text(n: dict) -> str:
    return (f"The assembled vehicle has {n['states']} states, {n['positions']} of them "
            f"positions. With each wheelset's two spins written as their half sum and half "
            f"difference (`messouci_assembled.lateral_group`), {n['lateral']} positions form "
            "Messouci's lateral group: the y, roll and yaw of the body, the frames and the "
            f"wheelsets and the {n['spin_differences']} spin differences (the paper's 25 "
            f"coordinates hold the 4 spin sums instead of our {n['wheelset_roll']} wheelset "
            "rolls, which its eq 2 makes kinematic; the sums belong with x, z and pitch), and "
            "at the centred state it is decoupled from the vertical and longitudinal group "
            "as the paper's eq 28 has it: the cross blocks of the Jacobian are at most "
            f"{n['cross_abs']:.1e} in absolute value ({n['cross_rel']:.0e} of its largest "
            "entry; 60 m/s). ")


def markdown(res: dict) -> str:
    out = ["## Our FMU models beside the paper's equations", "",
           "The same data through two models: Messouci's equations (`analysis/papers/"
           "messouci.py`, the full vehicle, its readings) and our assembled FMU models "
           "(`scenarios/messouci_fig4.toml`: the CoachMessouci car body on two Y32Bogie "
           "models and a rigid straight track; the paper's table mapped onto their "
           "parameters by `analysis/papers/messouci_assembled.py`, which says how), "
           "linearised about the centred state by finite differences and every eigenvalue "
           "counted (`railcosim stability --map`'s rules, `analysis/stability_map.py`). "
           f"Our speed grid: {SPEEDS[0]:g}-{SPEEDS[-1]:g} m/s ({len(SPEEDS)} speeds, the car "
           "body's limit 300 m/s), each crossing refined to 1e-4 m/s; the paper's: 80 "
           f"geometric speeds {PAPER_SPEEDS[0]:g}-{PAPER_SPEEDS[-1]:g} m/s. "
           + _states_text(state_count()) +
           "Our model has what the paper's lateral group leaves out: the wheelsets' vertical "
           "and roll on "
           "their Hertz contacts (the paper: kinematic, eqs 2-3), the longitudinal group "
           "(frames and wheelsets along the track, the train's speed), the body's vertical "
           "and pitch; the contact is the linearised geometry of eqs 2-4 with Kalker's "
           "f11, f22, f23 and the spin moment f33 on its Hertz ellipse, plus our 3-D "
           "creepage terms (table below). Computed in "
           f"{res['wall_s']:.0f} s on the machine's Dask workers.", "",
           "The third column adds to the paper's equations the inertia of the spin "
           "coordinates' moving reference (reading R22 of `analysis/papers/messouci.py`: "
           "phi is measured against a wheel rolling without slipping at the present "
           "yaw rate and rolling radius, so the wheel's own equation carries I_w s (e0 "
           "alpha''/r0 + V gamma_e y'/r0^2), which eqs 15-19 leave out; our spin "
           "coordinate is absolute and has them): where the wheels are free (Fig. 3's "
           "trailing wheelsets, Fig. 9) it is the term that separates the two models.", "",
           "| case | paper's equations: first / second [m/s] | with R22's spin inertia "
           "| ours: first / second [m/s] | second: ours vs paper | ours vs with R22 |",
           "|---|---|---|---|---|---|"]
    labels = {label: p for label, p in CASES}
    for c in res["cases"]:
        c = {**c, **paper_columns(labels[c["label"]])}
        of, os_ = _ours(c, "first_critical_speed_m_s"), _ours(c, "second_critical_speed_m_s")
        if c["ours"] is None:
            ours = "failed"
        elif not _stable_range(of, os_, c["ours"]["stable_at_lowest"]):
            ours = "unstable at every speed"
        else:
            ours = f"{_v(of)} / {_v(os_)}"
        cells = []
        for key in ("paper", "r22"):
            pf, ps = c[f"{key}_first_m_s"], c[f"{key}_second_m_s"]
            cells.append(f"{_v(pf, PAPER_SPEEDS[0], PAPER_SPEEDS[-1])} / "
                         f"{_v(ps, PAPER_SPEEDS[0], PAPER_SPEEDS[-1])}"
                         if _stable_range(pf, ps, c[f"{key}_stable_at_lowest"])
                         else "unstable at every speed")
        out.append(f"| {c['label']} | {cells[0]} | {cells[1]} | {ours} | "
                   f"{_diff(os_, c['paper_second_m_s'])} | {_diff(os_, c['r22_second_m_s'])} |")
    out += ["", "'< v': stable already at the grid's lowest speed v (the first critical "
            "speed lies below it); '> v': stable to the grid's end.", ""]
    out += ["### Our contact terms, one by one", "",
            "Messouci's eqs 35-36 have Kalker's linear creep and spin coefficients on the "
            "linearised geometry and nothing else; our contact model (the bogie's "
            "`contact.*` switches, as in docs/validation.md's 'Mazilu 2009: our contact term "
            "by term') adds the roll rate to the lateral creepage, projects the creep forces "
            "on the tilted contact plane and transfers load between the wheels under the "
            "lateral force. Each row switches them on the assembled vehicle, the paper's "
            "equations beside:", ""]
    term_vehicles = {label: (p, which) for label, p, which in TERM_VEHICLES}
    for t in res["terms"]:
        p, which = term_vehicles[t["label"]]
        paper = _paper(p)
        t = {**t, "paper_m_s": paper.first if which == "first" else paper.second}
        out += [f"**{t['label']}** (paper's equations: "
                f"{_v(t['paper_m_s'], PAPER_SPEEDS[0], PAPER_SPEEDS[-1])} m/s)", "",
                "| our contact terms | ours [m/s] | vs the first row | vs the paper's "
                "equations |", "|---|---|---|---|"]
        key = f"{t['which']}_critical_speed_m_s"
        base = t["rows"][0]["ours"][key] if t["rows"][0]["ours"] else math.nan
        for r in t["rows"]:
            v = r["ours"][key] if r["ours"] else math.nan
            out.append(f"| {r['terms']} | {_v(v)} | {_diff(v, base)} | "
                       f"{_diff(v, t['paper_m_s'])} |")
        out.append("")
    if res["cosim"]:
        out += ["### Two points of the Fig. 4 map by co-simulation", "",
                "`scenarios/messouci_fig4_inside.toml` and `_outside.toml`: the four FMUs "
                "(CoachMessouci, two Y32Bogie, RigidTrack; Jacobi at 1 ms, RK4 at 0.1 ms "
                "inside each FMU), every wheelset and frame starting 1 mm to the left, at "
                "90 % and 110 % of our linear critical speed of these data. The growth rate "
                "is fitted to the peaks of the leading wheelsets' lateral displacement from "
                "0.3 s on (`analysis.hunting.envelope_rate`), beside the real part of the "
                "linear hunting mode (the least damped mode between 3 and 15 Hz whose "
                "dominant coordinate is a lateral displacement or yaw, "
                "`analysis/modes.py`).", "",
                "| point | speed [m/s] | linear hunting mode [1/s, Hz] | co-simulation: "
                "rate bogie 1 / bogie 2 [1/s] | largest lateral [mm] | flange force [N] |",
                "|---|---|---|---|---|---|"]
        for c in res["cosim"]:
            b1, b2 = c["bogies"]["bogie1"], c["bogies"]["bogie2"]
            point = c["scenario"].rsplit("_", 1)[-1]
            out.append(f"| {point} ({c['stop_s']:g} s) | {c['speed_m_s']:g} | "
                       f"{c['linear_real_1_s']:+.2f}, {c['linear_frequency_Hz']:.2f} | "
                       f"{b1['rate_1_s']:+.2f} / {b2['rate_1_s']:+.2f} | "
                       f"{1e3 * max(b1['max_lateral_m'], b2['max_lateral_m']):.2f} | "
                       f"{max(b1['flange_force_max_N'], b2['flange_force_max_N']):.0f} |")
        out += ["", "![co-simulation](messouci/cosim.png)", ""]
    if res["failures"]:
        out += ["Failed jobs: " + "; ".join(f"{k}: {v}" for k, v in res["failures"].items()),
                ""]
    return "\n".join(out) + "\n"


def plot_cosim(res: dict, path: Path) -> Path | None:
    if not res["cosim"]:
        return None
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 3.8))
    for c in res["cosim"]:
        t, y = np.array(c["time_s"]), 1e3 * np.array(c["lateral_m"])
        line, = ax.plot(t, y, lw=0.9, label=f"{c['scenario']}: {c['speed_m_s']:g} m/s")
        env = 1e3 * np.abs(y[t >= 0.3]).max() * np.exp(c["linear_real_1_s"] * (t - t[-1]))
        ax.plot(t, env, ls="--", lw=0.8, color=line.get_color())
    ax.set_xlabel("time [s]")
    ax.set_ylabel("bogie 1 leading wheelset lateral [mm]")
    ax.set_title("Messouci Fig. 4 data: co-simulation, dashed: linear hunting mode's rate",
                 fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main() -> None:
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--no-cosim", action="store_true")
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args()
    res = compute(args.workers, None if args.no_cosim else ROOT / "results" / "messouci_cosim",
                  progress=sys.stderr.isatty())
    if args.json:
        args.json.write_text(json.dumps(res, default=str, indent=1))
    print(markdown(res))


if __name__ == "__main__":
    main()
