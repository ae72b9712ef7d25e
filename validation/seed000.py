"""Validation of the 060-EA against Dumitru et al. (seed 000): writes the seed 000 section of
``docs/validation.md`` and its plots.

    python validation/seed000.py [--workers 2] [--startup-results DIR] [--report-only]

Runs (co-simulations of the car body FMU with two CoCoBogie FMUs on a rigid track, on Dask
workers):

* the start-up of ``scenarios/startup_060EA.toml``, standstill to 50.4 km/h (107 s
  simulated, about 50 s CPU): Tables 2 and 3 at every tabulated speed;
* nine short start-ups (3 s) with the adhesion of Table 4 (mu_a at V = 0 from 0.34 to
  0.486: the adhesion factor of the bogies' creep law and of the controller);
* the traction step of ``scenarios/loco_060EA_traction_step.toml`` (gallop, peak
  unloading) and a slow rise of 20 kN per axle (the steady axle loads of Table 1).

Beside them: the planar calculator (``railcosim.analysis.papers.dumitru_loadtransfer``, beside
the assembled model in ``railcosim loadtransfer``) and the paper's formulas as we read them
(``railcosim.analysis.papers.dumitru_traction``).
``--startup-results DIR`` reuses a finished ``railcosim run scenarios/startup_060EA.toml``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from railcosim.fmus.common.adhesion import CURTIUS_KNIFFLER_STANDSTILL  # noqa: E402
from railcosim.master import Results, load_scenario, simulate  # noqa: E402
from railcosim.analysis.papers import dumitru_loadtransfer as lt  # noqa: E402
from railcosim.analysis import loadtransfer as assembled  # noqa: E402
from railcosim.analysis.loadtransfer_report import analyse as analyse_loadtransfer  # noqa: E402
from railcosim.analysis.papers import dumitru_loadtransfer as dyn  # noqa: E402
from railcosim.analysis.papers import dumitru_traction as dt  # noqa: E402
from railcosim.analysis.papers.dumitru_tables import (GALLOP_OMEGA, TABLE1, TABLE2, TABLE3,  # noqa: E402
                                            TABLE4)
from railcosim.master.parallel import call, run_parallel  # noqa: E402
from validation.sections import write_section  # noqa: E402

DAN = dt.DAN
FIGS = ROOT / "docs" / "validation"
RUNS = ROOT / "results" / "validation_seed000"
STARTUP = ROOT / "scenarios" / "startup_060EA.toml"
STEP = ROOT / "scenarios" / "loco_060EA_traction_step.toml"
AXLES = [(b, a) for b in (1, 2) for a in (1, 2, 3)]
LOADS = [f"bogie{b}.axle{a}.{s}.vertical_load" for b, a in AXLES for s in ("left", "right")]
TRAIN = ["loco.vehicle.speed", "loco.vehicle.acceleration", "loco.traction.axle_force",
         "loco.traction.design_axle_load", "loco.traction.adhesion_coefficient",
         "loco.resistance.total", "loco.hook.force", "loco.body.pitch",
         "bogie1.axle1.macro_slip", "bogie1.axle1.tractive_force"]
#: the window over which the V = 0 row is averaged: two gallop periods after the rise [s]
STANDSTILL_WINDOW = (1.6, 3.0)
#: half width of the speed window of the other rows [m/s]
SPEED_WINDOW = 0.2


def _axle_loads(r: Results | dict) -> np.ndarray:
    return np.array([np.asarray(r[f"bogie{b}.axle{a}.left.vertical_load"])
                     + np.asarray(r[f"bogie{b}.axle{a}.right.vertical_load"])
                     for b, a in AXLES])


def run_case(path: str, out: str, stop: float, loco: dict, bogies: dict,
             decimation: int, signals: list[str]) -> dict:
    """One co-simulation; the recorded signals as lists (picklable, JSON-able)."""
    sc = load_scenario(path)
    sc.simulation.stop_time = stop
    sc.output.decimation = decimation
    sc.output.signals = signals
    sc.component("loco").parameters.update(loco)
    for name in ("bogie1", "bogie2"):
        sc.component(name).parameters.update(bogies)
    t0 = time.perf_counter()
    run = simulate(sc, out)
    r = run.results
    data = {n: np.asarray(r[n]).tolist() for n in ["time", *signals]}
    data.update(completed=run.completed, error=run.error, wall_s=time.perf_counter() - t0,
                steps=run.steps)
    return data


def jobs(startup_results: Path | None) -> dict:
    signals = TRAIN + LOADS
    todo = {
        "step": dict(path=str(STEP), out=str(RUNS / "step"), stop=2.6, loco={}, bogies={},
                     decimation=1, signals=signals),
        "steady": dict(path=str(STEP), out=str(RUNS / "steady"), stop=4.0,
                       loco={"traction.force": 20e3, "traction.ramp_time": 2.0}, bogies={},
                       decimation=5, signals=signals),
    }
    if startup_results is None:
        todo["startup"] = dict(path=str(STARTUP), out=str(RUNS / "startup"), stop=150.0,
                               loco={}, bogies={}, decimation=50, signals=signals)
    for mu in TABLE4[:, 0]:
        factor = float(mu) / CURTIUS_KNIFFLER_STANDSTILL
        todo[f"mu_{mu:.3f}"] = dict(path=str(STARTUP), out=str(RUNS / f"mu_{mu:.3f}"), stop=3.0,
                                    loco={"traction.adhesion_factor": factor},
                                    bogies={"contact.adhesion_factor": factor},
                                    decimation=10, signals=signals)
    return {k: {"function": run_case, **v} for k, v in todo.items()}


def _read_csv(folder: Path) -> dict:
    res = Results.from_csv(folder / "results.csv")
    return {n: np.asarray(res[n]).tolist() for n in res.names} | {"completed": True}


# ---------------------------------------------------------------------------------------
# figures from the runs
# ---------------------------------------------------------------------------------------
def _window_means(r: dict, mask) -> dict:
    q = _axle_loads(r)[:, mask]
    out = {k: float(np.mean(np.asarray(r[k])[mask])) for k in TRAIN}
    out["axle_loads_N"] = q.mean(axis=1).tolist()
    return out


def standstill_row(r: dict) -> dict:
    t = np.asarray(r["time"])
    return _window_means(r, (t >= STANDSTILL_WINDOW[0]) & (t < STANDSTILL_WINDOW[1]))


def speed_rows(r: dict) -> list[dict]:
    """Means of the start-up run around each tabulated speed (V = 0: after the rise)."""
    v = np.asarray(r["loco.vehicle.speed"])
    rows = []
    for kmh in TABLE2[:, 0]:
        target = kmh / 3.6
        if kmh == 0.0:
            row = standstill_row(r)
        else:
            mask = np.abs(v - target) < SPEED_WINDOW
            if not mask.any():
                rows.append(None)
                continue
            row = _window_means(r, mask)
        row["target_kmh"] = float(kmh)
        rows.append(row)
    return rows


def gallop(r: dict) -> dict:
    """Body pitch period after the step (nose-up extremes, parabola-refined), the smallest
    load change of axle 1 [N]."""
    t, p = np.asarray(r["time"]), np.asarray(r["loco.body.pitch"])
    late = t > 0.2
    t, p = t[late], p[late]
    k = np.flatnonzero((p[1:-1] < p[:-2]) & (p[1:-1] <= p[2:])) + 1
    y0, y1, y2 = p[k - 1], p[k], p[k + 1]
    times = t[k] + 0.5 * (t[1] - t[0]) * (y0 - y2) / (y0 - 2 * y1 + y2)
    q = _axle_loads(r)
    return {"omega_rad_s": float(2 * np.pi / np.mean(np.diff(times))),
            "dQ1_min_N": float((q[0] - q[0, 0]).min()),
            "pitch_min_rad": float(np.min(p))}


def figures(runs: dict) -> dict:
    sc = load_scenario(STARTUP)
    loco = lt.PlanarLocomotive.from_scenario(sc)
    static = lt.static_solution(loco, 1.0)
    k1 = float(-static.coefficients[0])
    step_sc = load_scenario(STEP)
    step_loco = lt.PlanarLocomotive.from_scenario(step_sc)
    step_f0 = float(step_sc.component("loco").parameters["traction.force"])
    step_pred = dyn.step_response(step_loco, step_f0, t_end=2.5, dt=1e-3)
    q0 = float(loco.static_axle_loads[0])
    steady = runs["steady"]
    t = np.asarray(steady["time"])
    q_steady = _axle_loads(steady)[:, t > t[-1] - 1.4].mean(axis=1)
    reserve = float(sc.component("loco").parameters["traction.dynamic_reserve"])
    # ours: the steady state and the linearisation of the assembled model (railcosim
    # loadtransfer), beside the planar calculator that mirrors the paper's reasoning
    ours = assembled.steady_state(sc, 20e3, "constant_speed")
    ours_step = analyse_loadtransfer(step_sc, step_f0)[0]
    out = {
        "k1": k1, "k_d": reserve, "Q0_N": q0,
        "table1": {"paper": TABLE1.tolist(), "calculator": static.coefficients.tolist(),
                   "analytic": dt.table1_coefficients().tolist(),
                   "assembled": ours.coefficients.tolist(),
                   "cosim": ((q_steady - loco.static_axle_loads) / 20e3).tolist(),
                   "cosim_loads_N": q_steady.tolist(),
                   "calculator_loads_N": (loco.static_axle_loads
                                          + lt.static_solution(loco, 20e3).dQ).tolist()},
        "gallop": {"paper": GALLOP_OMEGA, **gallop(runs["step"]),
                   "calculator_held": dyn.gallop_mode(step_loco, held=True).omega_rad_s,
                   "assembled_held": ours_step.gallop["omega_rad_s"],
                   "calculator_free": dyn.gallop_summary(loco)["omega_elastic_rad_s"],
                   "calculator_rigid": dyn.gallop_summary(loco)["omega_rigid_bogies_rad_s"],
                   "eq15": dyn.omega_eq15(loco),
                   "calculator_dQ1_min_N": float(step_pred.dQ[:, 0].min()),
                   "step_force_N": step_f0},
        "startup": {"rows": speed_rows(runs["startup"]),
                    "completed": runs["startup"].get("completed", True),
                    "end_speed": float(np.asarray(runs["startup"]["loco.vehicle.speed"])[-1]),
                    "end_time": float(np.asarray(runs["startup"]["time"])[-1]),
                    "macro_slip": float(np.max(runs["startup"]["bogie1.axle1.macro_slip"]))},
        "table4": [{"mu": float(mu), **standstill_row(runs[f"mu_{mu:.3f}"])}
                   for mu in TABLE4[:, 0]],
    }
    return out


# ---------------------------------------------------------------------------------------
# report
# ---------------------------------------------------------------------------------------
def pct(ours: float, paper: float) -> str:
    return f"{100.0 * (ours / paper - 1.0):+.1f} %"


def f_static(mu: float, k1: float, q0: float) -> float:
    """F'a: the adhesion force without dynamic unloading, mu Q0 / (1 + mu k1) [N]."""
    return mu * q0 / (1.0 + mu * k1)


def write_report(f: dict, plots: list[str], wall_minutes: float | None) -> None:
    k1, kd, q0 = f["k1"], f["k_d"], f["Q0_N"]
    t1 = f["table1"]
    ratio = np.asarray(t1["cosim_loads_N"]) / np.asarray(t1["calculator_loads_N"]) - 1.0
    rows1 = [f"| {i + 1} | {t1['paper'][i]:+.3f} | {t1['assembled'][i]:+.3f} "
             f"({t1['assembled'][i] - t1['paper'][i]:+.3f}) | {t1['calculator'][i]:+.3f} | "
             f"{t1['cosim'][i]:+.3f} | {t1['analytic'][i]:+.3f} | {ratio[i]:+.2%} |"
             for i in range(6)]
    g = f["gallop"]
    rows2 = []
    for k, (row, paper) in enumerate(zip(f["startup"]["rows"], TABLE2)):
        if row is None:
            rows2.append(f"| {paper[0]:.1f} | not reached | | | | | |")
            continue
        mu = row["loco.traction.adhesion_coefficient"]
        fa = row["loco.traction.axle_force"] / DAN
        fs = f_static(mu, k1, q0) / DAN
        ql = row["loco.traction.design_axle_load"] / DAN
        rr = row["loco.resistance.total"] / DAN
        acc = row["loco.vehicle.acceleration"]
        rows2.append(
            f"| {paper[0]:.1f} | {rr:.0f} / {paper[1]:.0f} ({pct(rr, paper[1])}) | "
            f"{fa:.0f} / {paper[2]:.0f} ({pct(fa, paper[2])}) | "
            f"{fs:.0f} / {paper[3]:.0f} ({pct(fs, paper[3])}) | "
            f"{k1 * fa:.0f} / {paper[4]:.0f} | {kd * fa:.0f} / {paper[5]:.0f} | "
            f"{ql:.0f} / {paper[6]:.0f} ({pct(ql, paper[6])}) | "
            f"{acc:.4f} / {TABLE3[k]:.4f} ({pct(acc, TABLE3[k])}) |")
    rows4 = []
    for row, paper in zip(f["table4"], TABLE4):
        fa = row["loco.traction.axle_force"] / DAN
        ql = row["loco.traction.design_axle_load"] / DAN
        rows4.append(f"| {paper[0]:.3f} | {fa:.0f} / {paper[1]:.0f} ({pct(fa, paper[1])}) | "
                     f"{ql:.0f} / {paper[2]:.0f} ({pct(ql, paper[2])}) |")
    s = f["startup"]
    took = f" (runs in {wall_minutes:.0f} min on 2 worker processes)" if wall_minutes else ""
    text = [
        "## Dumitru et al.: the Co-Co locomotive 060-EA under traction",
        "",
        f"Regenerated by `python validation/seed000.py`{took}. Co-simulations of the "
        "`Locomotive060EA` car body FMU with two `CoCoBogie` FMUs on a six-axle `RigidTrack` "
        "(`scenarios/include/loco_060EA.toml`: Jacobi at 1 ms, inside the FMUs the "
        "Rosenbrock-W method ros34pw2 at 0.5 ms, whose Table 2-4 figures are RK4's at 0.1 ms "
        "within 3e-5), beside the steady state and "
        "the linearisation of the same models assembled into one ODE (`railcosim "
        "loadtransfer`, `analysis/loadtransfer.py`), the planar calculator that mirrors the "
        "paper's reasoning (`analysis/papers/dumitru_loadtransfer.py`: the planar "
        "equilibrium of body, bogies and suspension) and the paper. Forces in the paper's "
        "daN, read as kgf "
        "(`docs/dumitru_traction.md`).",
        "",
        "### Table 1: axle-load changes under a tractive force F0 per axle",
        "",
        "Co-simulation: 20 kN per axle raised over 2 s against a braked train, the loads "
        "averaged over the last two gallop periods. The assembled model (at constant speed, "
        "the hook carrying 6 F0: Table 1's condition), the calculator and the co-simulation "
        "take the FMU parameters; the analytic column is the paper's data alone.",
        "",
        "| axle | paper ΔQ/F0 | assembled model (− paper) | calculator | co-simulation | "
        "analytic module | co-simulation load / calculator load − 1 |",
        "|---|---|---|---|---|---|---|",
        *rows1,
        "",
        "* Axle 1 is the most unloaded and the sign pattern is the paper's in all three "
        "of ours. The co-simulation's loads are within 2 % of the calculator's (the issue's "
        "criterion; `tests/test_startup.py`).",
        "* **Table 1 within ±0.1 F0 is not reached on axles 1 and 3** (and 4, 6). Only the "
        "rails and the hook load the locomotive from outside, so every equilibrium pattern "
        "has Σ x_i ΔQ_i = −6 F0 H (−6.30 F0·m). Ours does. Table 1 gives −7.70 F0·m, which "
        "would need a hook at 1.28 m instead of 1.05 m. Split into body and bogies, the "
        "table's bogie side implies a traction line at 0.30 m (ours 0.31 m, where the "
        "drawbars' lines cross) and its body side one at 0.07 m. One drawbar pair cannot "
        "give both (`docs/dumitru_traction.md`). We did not tune a parameter to close "
        "the gap.",
        "* The FMU set differs from the paper's data in the secondary longitudinal springs "
        "(1 MN/m per bogie at 1.1 m, a flexicoil in parallel with the drawbars): they move "
        "axle 3 by 0.04 F0 (`docs/loadtransfer.md`).",
        "",
        "### Gallop: the car body's pitch after a step in tractive force",
        "",
        "| quantity | paper | co-simulation | assembled model | calculator | difference |",
        "|---|---|---|---|---|---|",
        f"| ω after a step of {g['step_force_N'] / 1e3:.0f} kN per axle (braked train) | "
        f"{g['paper']:.3f} rad/s | {g['omega_rad_s']:.3f} rad/s | "
        f"{g['assembled_held']:.3f} rad/s | "
        f"{g['calculator_held']:.3f} rad/s | {pct(g['omega_rad_s'], g['assembled_held'])} "
        f"against the assembled model, {pct(g['omega_rad_s'], g['calculator_held'])} "
        f"against the calculator, {pct(g['omega_rad_s'], g['paper'])} against the paper |",
        f"| ω, rigid bogies on the secondary springs alone (the paper's eq 15) | "
        f"{g['paper']:.3f} rad/s | | | {g['eq15']:.3f} rad/s | "
        f"{pct(g['eq15'], g['paper'])} |",
        f"| ω, rigid bogies with the drawbars | | | | {g['calculator_rigid']:.3f} rad/s | |",
        f"| ω, free train, elastic primary | | | | {g['calculator_free']:.3f} rad/s | |",
        f"| smallest load change of axle 1 after the step | | "
        f"{g['dQ1_min_N'] / 1e3:.1f} kN | | {g['calculator_dQ1_min_N'] / 1e3:.1f} kN | "
        f"{pct(g['dQ1_min_N'], g['calculator_dQ1_min_N'])} |",
        "",
        "* **The paper's 11.011 rad/s is eq 15**: the body pitching on the secondary "
        "springs c_c of two rigid bogies. Our calculator gives it exactly under that "
        "assumption. The co-simulation has the primary springs in series with c_c, which "
        "lowers ω. The inclined drawbars, which tie the pitching body to bogies that roll "
        "freely on their wheels, change it again. The co-simulation's frequency is the "
        "calculator's for the same parameters, within 1 % (`tests/test_startup.py`). "
        "So the difference from the paper is its model, not our numerics.",
        "* **The peak unloading is far larger than the paper's dynamic term** (−ΔQld ≈ "
        "0.16 Fa). A step of the drive torque is a step of the motor nose forces, λ0 F0 on "
        "every axle and frame. The bogie frames bounce and pitch on their primary springs, "
        "which adds far more than the body's gallop. The calculator's step response "
        "matches the co-simulation's within 10 %, which is also a test. So the start-up "
        "controller raises its force over 1 s, and its dynamic reserve k_d = "
        f"{kd:.4f} is what the calculator derives for that rise.",
        "",
        "### Tables 2 and 3: start-up at the adhesion limit, 1500 t of wagons",
        "",
        f"`scenarios/startup_060EA.toml`: standstill to {s['end_speed'] * 3.6:.1f} km/h "
        f"in {s['end_time']:.1f} s, macro-slip "
        f"{'never' if s['macro_slip'] == 0 else 'on axle 1'}. Each cell is ours / the "
        "paper's. Ours are means over the run where V is within 0.2 m/s of the tabulated "
        "speed; at V = 0 they are means over two gallop periods after the force has risen "
        "(1.6–3.0 s). The controller gives every axle the force of the lightest one, "
        "F = μa Q_min/(1 + μa k_d), with Q_min the measured load. Q_l = Q_min − k_d F is the "
        f"design load it plans for, and F'a = μa Q0/(1 + μa k1) with our k1 = {k1:.4f} "
        "(Table 1, axle 1, calculator). −ΔQls = k1 Fa and −ΔQld = k_d Fa are in daN.",
        "",
        "| V [km/h] | R [daN] | Fa [daN] | F'a [daN] | −ΔQls | −ΔQld | Ql [daN] | "
        "dV/dt [m/s²] (Table 3) |",
        "|---|---|---|---|---|---|---|---|",
        *rows2,
        "",
        "* R is the car body's resistance output: the paper's formulas with daN read as "
        "kgf.",
        "* The split of the unloading is not the paper's: our −ΔQls is about 13 % lower "
        "(k1 0.62 against Table 1's 0.707), and our −ΔQld is larger (k_d 0.18 against the "
        "paper's 0.16). Their sum, and so Fa, Ql and dV/dt, come out close. The pieces are "
        "derived in the calculator, not fitted to the paper.",
        "",
        "### Table 4: Fa and Ql against the adhesion at standstill",
        "",
        "Nine 3 s start-ups with the Curtius–Kniffler curve scaled to μa(0). The same "
        "factor goes into the bogies' creep law and the controller. Means over 1.6–3.0 s.",
        "",
        "| μa(0) | Fa [daN] ours / paper | Ql [daN] ours / paper |",
        "|---|---|---|",
        *rows4,
        "",
        "### Plots",
        "",
        *[f"![{p}](validation/{p})" for p in plots],
        "",
    ]
    write_section("seed000", "\n".join(text))


def plot(f: dict, runs: dict | None) -> list[str]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    FIGS.mkdir(parents=True, exist_ok=True)
    names = []
    rows = [r for r in f["startup"]["rows"] if r is not None]
    v = [r["target_kmh"] for r in rows]
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    ax = axes[0]
    ax.plot(TABLE2[:, 0], TABLE2[:, 2], "ks", label="Fa, paper")
    ax.plot(v, [r["loco.traction.axle_force"] / DAN for r in rows], "o-", label="Fa, ours")
    ax.plot(TABLE2[:, 0], TABLE2[:, 3], "k^", label="F'a, paper")
    ax.plot(v, [f_static(r["loco.traction.adhesion_coefficient"], f["k1"], f["Q0_N"]) / DAN
                for r in rows], "^--", label="F'a, ours")
    ax.set(xlabel="V [km/h]", ylabel="force per axle [daN]", title="Fa, F'a (Table 2)")
    ax.legend(fontsize=8)
    ax = axes[1]
    ax.plot(TABLE2[:, 0], TABLE2[:, 6], "ks", label="paper")
    ax.plot(v, [r["loco.traction.design_axle_load"] / DAN for r in rows], "o-", label="ours")
    ax.set(xlabel="V [km/h]", ylabel="Ql [daN]", title="design load of axle 1 (Table 2)")
    ax.legend(fontsize=8)
    ax = axes[2]
    ax.plot(TABLE2[:, 0], TABLE3, "ks", label="paper")
    ax.plot(v, [r["loco.vehicle.acceleration"] for r in rows], "o-", label="ours")
    ax.set(xlabel="V [km/h]", ylabel="dV/dt [m/s2]", title="acceleration (Table 3)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    names.append("seed000_tables2_3.png")
    fig.savefig(FIGS / names[-1], dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 3.8))
    mus = [r["mu"] for r in f["table4"]]
    ax.plot(TABLE4[:, 0], TABLE4[:, 1], "ks", label="Fa, paper")
    ax.plot(mus, [r["loco.traction.axle_force"] / DAN for r in f["table4"]], "o-",
            label="Fa, ours")
    ax2 = ax.twinx()
    ax2.plot(TABLE4[:, 0], TABLE4[:, 2], "k^", label="Ql, paper")
    ax2.plot(mus, [r["loco.traction.design_axle_load"] / DAN for r in f["table4"]], "^--",
             color="C1", label="Ql, ours")
    ax.set(xlabel="mu_a at V = 0", ylabel="Fa [daN]", title="Table 4")
    ax2.set_ylabel("Ql [daN]")
    ax.legend(loc="upper left", fontsize=8)
    ax2.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    names.append("seed000_table4.png")
    fig.savefig(FIGS / names[-1], dpi=110)
    plt.close(fig)

    if runs is not None:
        r = runs["startup"]
        t = np.asarray(r["time"])
        q = _axle_loads(r)
        fig, axes = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True)
        axes[0].plot(t, np.asarray(r["loco.vehicle.speed"]) * 3.6)
        axes[0].set(ylabel="V [km/h]", title="start-up of the 060-EA with 1500 t")
        axes[1].plot(t, q[0] / DAN, label="axle 1 load")
        axes[1].plot(t, np.asarray(r["loco.traction.design_axle_load"]) / DAN,
                     label="design load Ql")
        axes[1].plot(t, np.asarray(r["loco.traction.axle_force"]) / DAN / 0.3,
                     label="force per axle / 0.3")
        axes[1].set(xlabel="t [s]", ylabel="[daN]")
        axes[1].legend(fontsize=8)
        fig.tight_layout()
        names.append("seed000_startup.png")
        fig.savefig(FIGS / names[-1], dpi=110)
        plt.close(fig)

        r = runs["step"]
        sc = load_scenario(STEP)
        loco = lt.PlanarLocomotive.from_scenario(sc)
        f0 = float(sc.component("loco").parameters["traction.force"])
        pred = dyn.step_response(loco, f0, t_end=2.5, dt=1e-3)
        t = np.asarray(r["time"]) - float(sc.component("loco").parameters["traction.start_time"])
        q = _axle_loads(r)
        fig, axes = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True)
        axes[0].plot(t, np.asarray(r["loco.body.pitch"]) * 1e3, label="co-simulation")
        axes[0].set(ylabel="body pitch [mrad]", title=f"step of {f0 / 1e3:.0f} kN per axle "
                    "at t = 0 (braked train)")
        axes[1].plot(t, (q[0] - q[0, 0]) / 1e3, label="axle 1, co-simulation")
        axes[1].plot(pred.t, pred.dQ[:, 0] / 1e3, "--", label="axle 1, calculator")
        axes[1].set(xlabel="t after the step [s]", ylabel="load change [kN]", xlim=(-0.1, 2.5))
        axes[1].legend(fontsize=8)
        axes[0].legend(fontsize=8)
        fig.tight_layout()
        names.append("seed000_gallop_step.png")
        fig.savefig(FIGS / names[-1], dpi=110)
        plt.close(fig)
    return names


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--startup-results", type=Path, default=None,
                        help="folder of a finished `railcosim run scenarios/startup_060EA.toml`")
    parser.add_argument("--report-only", action="store_true",
                        help="rewrite the section from the last runs' seed000.json")
    args = parser.parse_args()
    RUNS.mkdir(parents=True, exist_ok=True)
    if args.report_only:
        data = json.loads((RUNS / "seed000.json").read_text())
        write_report(data["figures"], plot(data["figures"], None) + data.get("plots_runs", []),
                     data.get("wall_minutes"))
        return
    t0 = time.perf_counter()
    from railcosim.master import build
    build.build(log=None)
    results = run_parallel(call, jobs(args.startup_results), workers=args.workers,
                           description="060-EA runs")
    failed = {k: v for k, v in results.items() if isinstance(v, Exception)}
    if failed:
        raise SystemExit(f"seed000: runs failed: {failed}")
    if args.startup_results is not None:
        results["startup"] = _read_csv(args.startup_results)
    f = figures(results)
    plots = plot(f, results)
    wall = (time.perf_counter() - t0) / 60.0
    (RUNS / "seed000.json").write_text(json.dumps(
        {"figures": f, "plots_runs": plots[2:], "wall_minutes": wall}, indent=1) + "\n")
    write_report(f, plots, wall)
    print(f"wrote the seed 000 section of docs/validation.md in {wall:.1f} min")


if __name__ == "__main__":
    main()
