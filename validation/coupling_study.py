"""Coupling accuracy study: co-simulation of the seed 001 defect cases against the monolithic
reference (regenerates ``docs/coupling.md`` and ``docs/coupling/*``).

    python validation/coupling_study.py [--stop 0.86] [--workers N] [--scheduler ADDRESS]
                                        [--repeats 3] [--cases 2.1mm,4.6mm]
    python validation/coupling_study.py --timing-only  # the CPU times again, accuracy kept
    python validation/coupling_study.py --report-only  # table and plot from the JSON

The cases are ``scenarios/y32_defect_2.1mm.toml`` (the default scenario: Y32 bogie + elastic
track, 2.1 mm 18 m alignment defect at 66.22 m/s, which touches the flange once at 0.40 s)
and ``scenarios/y32_defect_4.6mm.toml`` (the same with the 4.6 mm defect, in flange impacts
from about 0.42 s, which inherits the default's coupling), both over 0-0.86 s.  The reference is
the same models assembled into one ODE (``railcosim.analysis.monolithic``: DOP853, rtol 1e-8,
atol 1e-10, given explicitly; sampled every 1e-5 s); its own accuracy is checked against
rtol 1e-10.  Each scheme (Jacobi and Gauss-Seidel with input extrapolation of order 0, 1, 2;
the implicit interface solve) runs at a ladder of communication steps H, with each of the
FMUs' internal integrators (``solver.method``):

* ``rk4`` at min(H, 0.25 ms);
* ``ros34pw2`` (Rang & Angermann 2005, linearly implicit, L-stable) with one internal step
  per communication step (``solver.jacobian`` = damping refreshed every 10 ms), for the
  implicit scheme and the Jacobi and Gauss-Seidel orders 1 and 2 at the steps where they
  can be stable (order 0 needs H of 1e-5 s, where one RK4 step per H is as cheap).

The 4.6 mm case runs the explicit schemes with rk4 from 4e-5 s up only: the smaller steps
cost most and cannot give the least-cost run within the tolerance.

Per run:

* ``error_lateral``: largest |y1 - y1_ref| of the leading wheelset's lateral displacement
  over the run, relative to the largest |y1_ref| [1];
* ``error_peak_guiding``: peak guiding force of the leading wheelset (the larger of its two
  wheels) over the co-simulation's recorded instants relative to the reference's peak over
  the same instants (the reference interpolated there), minus 1 [1]: the coupling's error
  alone.  ``error_peak_guiding_raw`` compares with the reference's own peak (sampled every
  1e-5 s) instead; on the 2.1 mm case that peak is a flange touch at 0.4035 s whose guiding
  force jumps from 3.0 to 10.9 kN and decays to 9.2 kN within 0.1 ms, which no record at
  0.1 ms or coarser resolves, so every co-simulation misses it by about 4.4 % whatever its
  scheme and step;
* the observed order log2(e(H) / e(H/2)) of ``error_lateral`` between consecutive steps;
* stable: the run completes, with no stop condition firing and ``error_lateral`` < 0.5.

The accuracy runs go to Dask worker processes (``railcosim.master.parallel``), two at a time
on the development machine, so their CPU and wall times are only indicative.  The cost that
picks the default is measured afterwards: for each scheme and integrator, the largest step
whose peak guiding force is within the 1 % tolerance on every case is run again on the
default case ``--repeats`` times, one run at a time in this process (the FMUs run in it),
the candidates interleaved, after one uncounted warm-up run; the CPU time
(``time.process_time``) of each whole ``simulate`` call is taken, and the report quotes the
medians and the CPU real-time factor (simulated seconds per CPU second).  The default is the
candidate of least median CPU time.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import time
from pathlib import Path

import numpy as np

from railcosim.analysis.monolithic import simulate_monolithic
from railcosim.master import load_scenario, simulate
from railcosim.master.parallel import call, run_parallel

ROOT = Path(__file__).resolve().parents[1]

#: case label -> scenario; the first is the default scenario, whose default is chosen
CASES = {"2.1mm": ROOT / "scenarios" / "y32_defect_2.1mm.toml",
         "4.6mm": ROOT / "scenarios" / "y32_defect_4.6mm.toml"}
DEFAULT_CASE = "2.1mm"
RUNS = ROOT / "results" / "coupling_study"
DOC = ROOT / "docs" / "coupling.md"
PLOTS = ROOT / "docs" / "coupling"
DATA = PLOTS / "coupling_study.json"

LATERAL = "bogie.axle1.wheelset.lateral"
GUIDING = ("bogie.axle1.left.guiding_force", "bogie.axle1.right.guiding_force")
SIGNALS = [LATERAL, *GUIDING]
REFERENCE_SAMPLE = 1e-5  #: [s] sampling of the reference run
REFERENCE_RTOL = 1e-8    #: [1] the reference's DOP853 rtol (atol 1e-2 of it)
REFERENCE_CHECK_RTOL = 1e-10  #: [1] the reference's own check
RECORD = 1e-4  #: [s] the co-simulations record at least this often

BOGIE_FIRST = ("bogie", "track")   #: the track's rail motion lagged (the bogie's inputs)
TRACK_FIRST = ("track", "bogie")   #: the bogie's wheel forces lagged (the track's inputs)
#: scheme label -> (algorithm, coupling order, stepping order: None for the scenario's,
#: which Jacobi does not depend on)
SCHEMES = {
    "Jacobi, order 0": ("jacobi", 0, None), "Jacobi, order 1": ("jacobi", 1, None),
    "Jacobi, order 2": ("jacobi", 2, None),
    "Gauss-Seidel, order 0": ("gauss-seidel", 0, BOGIE_FIRST),
    "Gauss-Seidel, order 1": ("gauss-seidel", 1, BOGIE_FIRST),
    "Gauss-Seidel, order 2": ("gauss-seidel", 2, BOGIE_FIRST),
    "implicit, bogie first": ("implicit", 1, BOGIE_FIRST),
    "implicit, track first": ("implicit", 1, TRACK_FIRST),
}
EXPLICIT_STEPS = (1e-5, 2e-5, 4e-5, 8e-5, 1.6e-4)  #: [s] rk4
#: [s] the other cases run the explicit schemes with rk4 from this step up only (the
#: smaller steps cost most and cannot be the least-cost run within the tolerance)
EXPLICIT_CHECK_STEP_MIN = 4e-5
EXPLICIT_ROS_STEPS = (1.6e-4, 2.5e-4, 5e-4)  #: [s] ros34pw2, orders 1 and 2
IMPLICIT_STEPS = (1.25e-4, 2.5e-4, 5e-4, 1e-3, 2e-3)  #: [s] rk4
IMPLICIT_ROS_STEPS = (2.5e-4, 5e-4, 1e-3, 2e-3)  #: [s] ros34pw2
SOLVER_STEP_MAX = 2.5e-4  #: [s] RK4 step inside the FMUs (at most)
#: ros34pw2's settings beside its step (benchmarks/integrators.py)
ROS_PARAMETERS = {"solver.jacobian": "damping", "solver.jacobian_interval": 0.01}
INTEGRATORS = ("rk4", "ros34pw2")
TOLERANCE = 0.01  #: peak guiding force within 1 % of the reference (issue 4, section 2)
#: the default takes at most this many doSteps per FMU per communication step on every case
#: (issue 13, item 3: "at most 1.5 trials per step ... flange contact included")
TRIALS_MAX = 1.5


def ladder(case: str, algorithm: str, order: int, integrator: str) -> tuple:
    """The communication steps [s] run for one case, scheme and integrator (module
    docstring)."""
    if integrator == "rk4":
        if algorithm == "implicit":
            return IMPLICIT_STEPS
        return EXPLICIT_STEPS if case == DEFAULT_CASE else tuple(
            h for h in EXPLICIT_STEPS if h >= EXPLICIT_CHECK_STEP_MIN)
    if algorithm == "implicit":
        return IMPLICIT_ROS_STEPS
    return EXPLICIT_ROS_STEPS if order >= 1 else ()


def solver_parameters(integrator: str, step: float) -> dict:
    """The FMUs' internal integrator at communication step ``step`` [s]."""
    if integrator == "rk4":
        return {"solver.method": "rk4", "solver.step": min(step, SOLVER_STEP_MAX)}
    return {"solver.method": integrator, "solver.step": step, **ROS_PARAMETERS}


def guiding(res) -> np.ndarray:
    """The leading wheelset's guiding force [N], the larger of its two wheels', per row."""
    return np.maximum(res[GUIDING[0]], res[GUIDING[1]])


def series(res) -> dict:
    """What ``compare`` needs of a run's results: times [s], lateral [m], guiding [N]."""
    return {"time": res.time.tolist(), "lateral": res[LATERAL].tolist(),
            "guiding": guiding(res).tolist()}


def reference_run(case: str, stop: float, rtol: float, out: Path) -> dict:
    """The monolithic reference (runs in a worker)."""
    sc = load_scenario(CASES[case])
    sc.simulation.stop_time, sc.simulation.step = stop, REFERENCE_SAMPLE
    sc.output.signals, sc.output.decimation = SIGNALS, 1
    t0, c0 = time.perf_counter(), time.process_time()
    run = simulate_monolithic(sc, out, rtol=rtol, atol=rtol * 1e-2)
    res = run.results
    return {"completed": run.completed, "error": run.error, "wall_s": time.perf_counter() - t0,
            "cpu_s": time.process_time() - c0,
            "rtol": rtol, **series(res), "peak_guiding_N": float(np.max(guiding(res))),
            "stop_reason": run.stop_reason}


def run_name(case: str, algorithm: str, order: int, integrator: str, step: float,
             stepping) -> str:
    """The folder of one run under ``RUNS``."""
    first = f"_{stepping[0]}_first" if stepping else ""
    return f"{case}_{algorithm}_{order}{first}_{integrator}_{step:g}"


def cosim_run(case: str, algorithm: str, order: int, integrator: str, step: float,
              stop: float, out: Path, stepping=None) -> dict:
    """One co-simulation (runs in a worker, or in this process for the timing);
    ``stepping`` the components' stepping order (None: the scenario's)."""
    sc = load_scenario(CASES[case])
    sim = sc.simulation
    sim.algorithm, sim.coupling_order, sim.step, sim.stop_time = algorithm, order, step, stop
    if stepping:
        sim.order = list(stepping)
    sim.solver_step = None
    for comp in sc.components:          # a component without states ignores its integrator
        comp.parameters.update(solver_parameters(integrator, step))
    sc.output.signals = SIGNALS
    sc.output.decimation = max(1, int(round(RECORD / step)))
    c0 = time.process_time()
    run = simulate(sc, out)
    cpu = time.process_time() - c0
    res = run.results
    ok = run.completed and not run.stop_reason and len(res.time) > 1
    return {"case": case, "algorithm": algorithm, "order": order, "integrator": integrator,
            "stepping": list(sim.order or []), "step_s": step, "completed": run.completed,
            "error": run.error,
            "stop_reason": run.stop_reason, "wall_s": run.wall_time, "cpu_s": cpu,
            **(series(res) if ok else {"time": [], "lateral": [], "guiding": []}),
            "peak_guiding_N": float(np.max(guiding(res))) if ok else math.nan,
            "doSteps_per_fmu_step": (run.algorithm_stats.get("trials", 0)
                                     / max(run.algorithm_stats.get("steps", 1), 1)
                                     if algorithm == "implicit" else 1.0)}


def compare(run: dict, ref: dict) -> dict:
    """Errors of one co-simulation against the reference (module docstring)."""
    if not run["time"]:
        return {"error_lateral": math.nan, "error_peak_guiding": math.nan,
                "error_peak_guiding_raw": math.nan, "stable": False}
    t, y = np.array(run["time"]), np.array(run["lateral"])
    y_ref = np.interp(t, ref["time"], ref["lateral"])
    e_y = float(np.max(np.abs(y - y_ref)) / np.max(np.abs(ref["lateral"])))
    peak = float(np.max(run["guiding"]))
    peak_ref_at_t = float(np.max(np.interp(t, ref["time"], ref["guiding"])))
    return {"error_lateral": e_y, "error_peak_guiding": peak / peak_ref_at_t - 1.0,
            "error_peak_guiding_raw": peak / ref["peak_guiding_N"] - 1.0,
            "stable": bool(e_y < 0.5)}


def rescore(data: dict) -> None:
    """The errors of every row again from the saved runs' ``results.csv`` (``RUNS``), with
    ``compare`` as it is now; the runs' other figures kept."""
    from railcosim.master.recorder import Results

    def load(name):
        return series(Results.from_csv(RUNS / name / "results.csv"))

    refs = {case: load(f"{case}_reference_{REFERENCE_RTOL:g}") for case in data["cases"]}
    for r in data["rows"]:
        run = {"time": []}
        if r["completed"] and not r["stop_reason"]:
            stepping = SCHEMES[r["scheme"]][2]
            run = load(run_name(r["case"], r["algorithm"], r["order"], r["integrator"],
                                r["step_s"], stepping))
        r.update(compare({**r, **run}, {**data["references"][r["case"]], **refs[r["case"]]}))


def jobs(stop: float, cases: list[str]) -> dict:
    out = {}
    for case in cases:
        for rtol in (REFERENCE_RTOL, REFERENCE_CHECK_RTOL):
            out[(case, "reference", rtol, 0.0)] = (reference_run, {
                "case": case, "stop": stop, "rtol": rtol,
                "out": RUNS / f"{case}_reference_{rtol:g}"})
        for label, (algorithm, order, stepping) in SCHEMES.items():
            for integrator in INTEGRATORS:
                for h in ladder(case, algorithm, order, integrator):
                    out[(case, label, integrator, h)] = (cosim_run, {
                        "case": case, "algorithm": algorithm, "order": order,
                        "integrator": integrator, "step": h, "stop": stop,
                        "stepping": stepping,
                        "out": RUNS / run_name(case, algorithm, order, integrator, h,
                                               stepping)})
    return out


def commit() -> str:
    """The checkout's commit (with "+changes" when its tracked files differ from it)."""
    def git(*args):
        return subprocess.run(["git", *args], cwd=ROOT, capture_output=True,
                              text=True).stdout.strip()
    head = git("rev-parse", "--short", "HEAD") or "unknown"
    return head + ("+changes" if git("status", "--porcelain", "--untracked-files=no") else "")


def measure(stop: float, cases: list[str], workers: int | None, scheduler: str | None,
            repeats: int) -> dict:
    todo = jobs(stop, cases)
    # the longest runs first (references, then the smallest steps), so the workers stay busy
    order = sorted(todo, key=lambda k: (k[1] != "reference", k[3], k[0]))
    results = run_parallel(call, {k: {"function": todo[k][0], **todo[k][1]} for k in order},
                           scheduler=scheduler, workers=workers, description="coupling study")
    for key, value in results.items():
        if isinstance(value, Exception):
            raise SystemExit(f"coupling study: run {key} failed: {value}")
    data = {"stop_s": stop, "cases": cases, "accuracy_commit": commit(), "references": {},
            "rows": []}
    for case in cases:
        ref = results[(case, "reference", REFERENCE_RTOL, 0.0)]
        ref_fine = results[(case, "reference", REFERENCE_CHECK_RTOL, 0.0)]
        data["references"][case] = {
            **{k: v for k, v in ref.items() if k not in ("time", "lateral", "guiding")},
            "against_rtol_1e-10": compare(ref, ref_fine)}
        for label in SCHEMES:
            for integrator in INTEGRATORS:
                keys = sorted((k for k in todo if k[:3] == (case, label, integrator)),
                              key=lambda k: k[3])
                for k in keys:
                    run = results[k]
                    data["rows"].append({"scheme": label, **{
                        n: v for n, v in run.items() if n not in ("time", "lateral", "guiding")},
                        **compare(run, ref)})
    PLOTS.mkdir(parents=True, exist_ok=True)
    DATA.write_text(json.dumps(data, indent=1) + "\n")  # kept for --timing-only
    timing(data, repeats)
    return data


def same_step(rows: list[dict], r: dict) -> list[dict]:
    """The rows of every case with ``r``'s scheme, integrator and step."""
    return [s for s in rows if (s["scheme"], s["integrator"], s["step_s"])
            == (r["scheme"], r["integrator"], r["step_s"])]


def within_trials(rows: list[dict], r: dict) -> bool:
    """Whether ``r``'s scheme, integrator and step take at most TRIALS_MAX doSteps per FMU
    per step on every case."""
    return all(s["doSteps_per_fmu_step"] <= TRIALS_MAX for s in same_step(rows, r))


def candidates(data: dict, trials_max: float = TRIALS_MAX) -> list[dict]:
    """Each scheme and integrator's largest step within TOLERANCE, stable and within
    ``trials_max`` doSteps per FMU per step on every case (its row of the default case)."""
    rows = data["rows"]
    out = []
    for label in SCHEMES:
        for integrator in INTEGRATORS:
            good = []
            for r in rows:
                if (r["case"], r["scheme"], r["integrator"]) != (DEFAULT_CASE, label,
                                                                 integrator):
                    continue
                same = same_step(rows, r)
                if len(same) == len(data["cases"]) and all(
                        s["stable"] and abs(s["error_peak_guiding"]) <= TOLERANCE
                        and s["doSteps_per_fmu_step"] <= trials_max for s in same):
                    good.append(r)
            if good:
                out.append(max(good, key=lambda r: r["step_s"]))
    return out


def timing(data: dict, repeats: int) -> None:
    """Median CPU time of every candidate on the default case, runs one at a time in this
    process, interleaved, after one uncounted warm-up (module docstring); stored in the row
    as ``timed_cpu_s`` (and every run's in ``timed_cpus_s``)."""
    stop = data["stop_s"]
    # the candidates within the trials criterion and, beside them, those within the peak
    # tolerance alone (the report says what the criterion costs)
    chosen = candidates(data)
    chosen += [r for r in candidates(data, math.inf) if all(r is not c for c in chosen)]
    for r in data["rows"]:
        for k in ("timed_cpu_s", "timed_cpus_s", "timed_wall_s", "timed_walls_s"):
            r.pop(k, None)
    if chosen:       # the kernels loaded and the FMUs built before any counted run
        r = chosen[0]
        cosim_run(DEFAULT_CASE, r["algorithm"], r["order"], r["integrator"], r["step_s"],
                  min(stop, 0.01), RUNS / "timing_warmup", SCHEMES[r["scheme"]][2])
    cpus = {id(r): [] for r in chosen}
    walls = {id(r): [] for r in chosen}
    for k in range(repeats):
        for r in chosen:
            stepping = SCHEMES[r["scheme"]][2]
            run = cosim_run(DEFAULT_CASE, r["algorithm"], r["order"], r["integrator"],
                            r["step_s"], stop,
                            RUNS / ("timing_" + run_name(DEFAULT_CASE, r["algorithm"],
                                                         r["order"], r["integrator"],
                                                         r["step_s"], stepping)),
                            stepping)
            cpus[id(r)].append(run["cpu_s"])
            walls[id(r)].append(run["wall_s"])
            print(f"timing {k + 1}/{repeats}: {r['scheme']}, {r['integrator']} at "
                  f"{r['step_s']:g} s: {run['cpu_s']:.2f} s CPU", flush=True)
    for r in chosen:
        r["timed_cpu_s"] = float(np.median(cpus[id(r)]))
        r["timed_cpus_s"] = cpus[id(r)]
        r["timed_wall_s"] = float(np.median(walls[id(r)]))
    data["repeats"] = repeats
    data["timing_commit"] = commit()
    data["timing_date"] = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())


def orders(rows: list[dict]) -> None:
    """Observed order of the lateral error between consecutive steps of each scheme."""
    for a, b in zip(rows, rows[1:]):
        if (a["case"], a["scheme"], a["integrator"]) == (b["case"], b["scheme"],
                                                         b["integrator"]) \
                and a["stable"] and b["stable"]:
            b["observed_order"] = math.log(b["error_lateral"] / a["error_lateral"]) / math.log(
                b["step_s"] / a["step_s"])


def default_choice(rows: list[dict]) -> dict:
    """The run of least timed (median) CPU time whose peak guiding force is within
    TOLERANCE and whose doSteps per FMU per step are within TRIALS_MAX on every case (the
    timed runs are those candidates)."""
    good = [r for r in rows if "timed_cpu_s" in r and within_trials(rows, r)]
    return min(good, key=lambda r: r["timed_cpu_s"]) if good else {}


def plot(data: dict) -> list[str]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    PLOTS.mkdir(parents=True, exist_ok=True)
    cases = data["cases"]
    fig, axes = plt.subplots(len(cases), 2, figsize=(11, 4.2 * len(cases)), squeeze=False)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for row, case in zip(axes, cases):
        for i, label in enumerate(SCHEMES):
            for integrator, style in zip(INTEGRATORS, ("o-", "s--")):
                rs = [r for r in data["rows"] if (r["case"], r["scheme"], r["integrator"])
                      == (case, label, integrator) and r["stable"]]
                if not rs:
                    continue
                h = [r["step_s"] for r in rs]
                name = f"{label}, {integrator}"
                colour = colours[i % len(colours)]
                row[0].loglog(h, [r["error_lateral"] for r in rs], style, color=colour,
                              label=name)
                row[1].loglog(h, [max(abs(r["error_peak_guiding"]), 1e-6) for r in rs],
                              style, color=colour, label=name)
        row[0].set_ylabel(f"{case}: error in leading wheelset lateral [1]")
        row[1].set_ylabel(f"{case}: |error in peak guiding force| [1]")
        row[1].axhline(TOLERANCE, color="k", lw=0.8, ls="--")
        for ax in row:
            ax.set_xlabel("communication step H [s]")
            ax.grid(True, which="both", alpha=0.3)
    axes[0][0].legend(fontsize=6, ncol=2)
    fig.suptitle("Co-simulation against the monolithic reference, Y32 + elastic track, "
                 f"0-{data['stop_s']:g} s")
    fig.tight_layout()
    name = "coupling_errors.png"
    fig.savefig(PLOTS / name, dpi=100)
    plt.close(fig)
    return [name]


def fmt(v, spec=".3g", pct=False):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    return f"{100 * v:+.3f} %" if pct else format(v, spec)


#: issue 13's interface criterion, measured by benchmarks/trials.py (not by this study)
CRITERION = (
    "**Interface criterion (issue 13, item 3).** The implicit solve accepts a step by the "
    "effect of its remaining residual (`ImplicitInterface(criterion=\"effect\")`, the default; "
    "`railcosim.master.implicit` explains it): after a trial, the Newton correction dw through "
    "the interface Jacobian, and the change G dw it would cause in the bogie's wheel forces "
    "(G from the same finite-difference builds and rank-one updates), are compared with "
    "tolerances of relative size `effect_rtol` = 1e-4 (6.5 N on a 55 kN wheel load, 1e-5 m/s "
    "of rail velocity); within them the step is accepted linearly implicitly (the trial's "
    "states, the interface values corrected by dw and G dw) without stepping again, after "
    "Sadjina et al. 2017. On 0.6 s (`benchmarks/trials.py`) it takes 1.95 trials per step "
    "instead of 2.35 on the 2.1 mm defect and 2.53 instead of 3.31 on the 4.6 mm one, 3.17 "
    "instead of 4.48 over 3 s of the 4.6 mm flange limit cycle, with the peak guiding force "
    "and the RMS differences of the guiding-force and lateral-displacement histories to the "
    "monolithic reference unchanged within 0.1 %. The residual criterion of before is "
    "`criterion=\"residual\"`. One trial per step is out of reach this way: after the "
    "quadratic predictor the wheel forces miss by a median 1.4-4 N on the tread and 180 N in "
    "flange contact, and every step accepted with a residual left leaves its states "
    "inconsistent by it, which excites the rail's vibration on the Hertz springs so that the "
    "next prediction misses by about twice the tolerance, whatever the tolerance (1e-2: still "
    "1.9-2.0 trials per step on the tread, 2.7 in flange contact, peak guiding force +0.44 %). "
    "(These counts are those of the quadratic predictor with the bogie stepped first at "
    "5e-4 s; the next paragraph has what the stepping order, the step and the "
    "autoregressive predictor of the default change.)")


#: issue 13's stepping order and predictor, measured by benchmarks/trials.py (not by this
#: study): ``python benchmarks/trials.py --variants "previous,previous track first,0.5 ms,
#: polynomial,default"`` (0.6 s) and ``--stop 3 --variants previous,polynomial,default``
PREDICTOR = (
    "**The stepping order and the predictor (issue 13, item 3).** Trials per step of "
    "`python benchmarks/trials.py` (against the monolithic reference at rtol 1e-8 sampled "
    "every 5e-5 s), from the default of before (5e-4 s, the bogie first, the quadratic "
    "predictor) one change at a time: the track first 1.954 -> 1.759 (2.1 mm, 0.6 s) and "
    "2.529 -> 2.085 (4.6 mm, 0.6 s), one Jacobian build instead of 12; the autoregressive "
    "predictor (`master/implicit.py`: least-squares linear prediction of order 6 over the "
    "last 16 steps, within 3 running RMS errors of the quadratic's) -> 1.538 and 1.907; at "
    "2.5e-4 s with the quadratic 1.253 and 1.532, with the autoregressive predictor (the "
    "default) **1.065 and 1.328**; over 3 s 1.954 -> 1.136 -> **1.013** (2.1 mm) and "
    "3.201 -> 1.752 -> **1.440** (4.6 mm, the flange limit cycle; 93 Jacobian builds -> 1). "
    "The forces ring at the rail's vibration on the Hertz springs, about 490 Hz vertically "
    "(0.77 rad a step at 2.5e-4 s), which a recurrence of order 6 follows and a quadratic "
    "does not: the predictor's median miss goes from 57-68 to 17-22 interface tolerances. "
    "Neither the order nor the predictor changes the converged answer: peak and RMS "
    "differences to the monolithic equal within 0.3 % at each step; the step does: over 3 s "
    "of the 4.6 mm case the RMS differences of the guiding force and of the lateral "
    "displacement fall from 3164 N and 1.79e-4 m at 5e-4 s to 1586 N and 4.37e-5 m at "
    "2.5e-4 s. The default's 3 s of the 2.1 mm case take 2.35 s CPU against 3.03 s for the "
    "default of before (one run each, two benchmarks sharing the 2 cores).")


#: issue 13's contact linearised across the cut, measured by benchmarks/trials.py on commit
#: 5080c54 (reverted by the commit after it; not by this study)
LINEARISATION = (
    "**The contact linearised across the cut (issue 13, item 3: measured, not adopted).** "
    "Commit 5080c54 has the bogie publish, per wheel, its contact linearised in its own rail's "
    "state (the rail state R* its forces were computed at and dF/dR by the rail's lateral and "
    "vertical position and velocity: the Hertz stiffness, 1.5e9 N/m on the tread, and the "
    "creep damping, 1.7e5 N.s/m laterally) and the elastic track apply every force at its own "
    "rail motion, F + dF/dR (R - R*); the effect criterion judges such a force as the track "
    "applies it. Trials per step (`python benchmarks/trials.py`, checked out at 5080c54, "
    "`contact.linearisation` = none / damping / full): 1.954 / 1.937 / 1.699 on 0.6 s of the "
    "2.1 mm case, 2.529 / 2.527 / 2.103 on the 4.6 mm one, 3.201 / 3.142 / 2.344 over its 3 s "
    "(Jacobian builds 93 / 95 / 2, CPU 5.1 / 6.3 / 4.2 s); the stiffness is what saves the "
    "trials. The peak guiding force stays within 0.2 % of the monolithic one in all, but the "
    "converged coupling is less accurate: the wheel still sees its rail's chord over the step "
    "while the rail feels the contact's spring at its own motion, so action and reaction "
    "differ within the step by dF/dR (R - R*). Over the 3 s of the 4.6 mm case the RMS "
    "difference of the leading wheelset's lateral displacement to the monolithic reference "
    "goes from 1.79e-4 to 3.70e-4 m and that of its guiding force from 3164 to 4057 N (the "
    "residual criterion gives the same 3.70e-4 m: it is the coupling, not the acceptance); a "
    "wheel on its rail through the Hertz contact (tests/test_implicit.py at 5080c54) ends "
    "3.6 times as far from the solve at a twentieth of the step (16 % against 4.5 % of its "
    "motion at 0.5 ms, 2.8 % against 0.88 % at 0.25 ms). The damping alone changes the trials "
    "by less than 1 % (it improves the 2.1 mm case's RMS guiding-force difference, 65 -> 21 N, "
    "but not the toy wheel's: 1.4 % -> 4.8 % on a 60 kg rail with a 1.7e5 N.s/m contact "
    "damper). Reverted, with the 48 more outputs, 144 more inputs and their traffic on every "
    "trial: a coupling that cuts trials by breaking action and reaction is not the default of "
    "a reference component set. The correction's impulse over the step returned to the wheel "
    "as a lagged input (a scratch experiment on the same toy, not in the FMUs) restores "
    "action and reaction per step and the accuracy on the Hertz contact (3.4 % against "
    "4.5 % at 0.5 ms) but not the trials (1.90 against 2.00), and on the light rail with "
    "the damper it is 2.2 times less accurate; not pursued.")


def outcome(r: dict) -> str:
    if r["stable"]:
        return "stable"
    return (r.get("error") or r.get("stop_reason") or "diverges (lateral error > 50 %)")[:80]


def write_report(data: dict, plots: list[str]) -> None:
    rows = data["rows"]
    orders(rows)
    best = default_choice(rows)
    stop = data["stop_s"]
    lines = [
        "# Coupling accuracy study",
        "",
        "Regenerated by `python validation/coupling_study.py --workers 2` (the accuracy runs "
        "on Dask worker processes of the development machine, 2 shared cores; accuracy at "
        f"commit {data['accuracy_commit']}, CPU times at commit {data['timing_commit']}, "
        f"{data['timing_date']}). Cases, each from 0 to {stop:g} s: "
        "`scenarios/y32_defect_2.1mm.toml`, the default scenario (Y32 bogie + elastic track "
        "over the 2.1 mm, 18 m alignment defect at 66.22 m/s; with Mazilu 2009's eq 18 "
        "contact it touches the flange once, at 0.40 s), and "
        "`scenarios/y32_defect_4.6mm.toml`, the same over "
        "the 4.6 mm defect, which reaches the flange at about 0.42 s and inherits the "
        "default's coupling.",
        "",
    ]
    for case in data["cases"]:
        ref = data["references"][case]
        rc = ref["against_rtol_1e-10"]
        lines.append(
            f"Reference, {case}: the same models assembled into one ODE (`railcosim run "
            f"--monolithic`, `railcosim.analysis.monolithic`), DOP853 at rtol "
            f"{REFERENCE_RTOL:g}, atol {REFERENCE_RTOL * 1e-2:g}, {ref['cpu_s']:.1f} s CPU; "
            f"peak guiding force {ref['peak_guiding_N'] / 1e3:.3f} kN. Against the same at "
            f"rtol {REFERENCE_CHECK_RTOL:g}: lateral {rc['error_lateral']:.2g}, peak guiding "
            f"force {100 * rc['error_peak_guiding']:+.2g} %, so the reference is exact for "
            "this table.")
        lines.append("")
    lines += [
        "Errors: *lateral* is the largest difference of the leading wheelset's lateral "
        "displacement over the run relative to its largest value; *peak Y* is the peak "
        "guiding force of the leading wheelset over the co-simulation's recorded instants "
        "relative to the reference's peak over the same instants (the reference, sampled every "
        "1e-5 s, interpolated there): the coupling's error without that of the recording "
        "interval; it is the one the 1 % tolerance applies to. *Peak Y raw* compares with the "
        "reference's own peak instead: on the 2.1 mm case that is a flange touch at 0.4035 s "
        "whose guiding force jumps from 3.0 to 10.9 kN and decays to 9.2 kN within 0.1 ms, "
        "which no record at 0.1 ms or coarser resolves (every co-simulation misses it by "
        "about 4.4 %, whatever its scheme and step; their peak is the later, smooth one near "
        "0.53 s, 10.40 kN). *Order* is the "
        "observed order of the lateral error against the step before. *Integrator* is the "
        f"FMUs' internal one: `rk4` at min(H, {SOLVER_STEP_MAX:g} s), `ros34pw2` "
        "(Rosenbrock-W, Rang & Angermann 2005) with one internal step per communication step "
        "and the damping Jacobian refreshed every 10 ms. A run counts as stable when it "
        "completes with no stop condition and a lateral error under 50 %. *CPU* is that of "
        "the run on a worker (two at a time: indicative); *timed CPU* the median of "
        f"{data['repeats']} runs alone in one process (the FMUs in it), the candidates "
        "interleaved, which picks the default.",
        "",
    ]
    for case in data["cases"]:
        lines += [
            f"### {case}",
            "",
            "| scheme | integrator | H [s] | lateral error | order | peak Y error | "
            "peak Y raw | CPU [s] | timed CPU [s] (median, alone) | doStep per FMU per step "
            "| outcome |",
            "|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        for r in rows:
            if r["case"] != case:
                continue
            lines.append(
                f"| {r['scheme']} | {r['integrator']} | {r['step_s']:g} | "
                f"{fmt(r['error_lateral'])} | {fmt(r.get('observed_order'), '.2f')} | "
                f"{fmt(r['error_peak_guiding'], pct=True)} | "
                f"{fmt(r.get('error_peak_guiding_raw'), pct=True)} | {r['cpu_s']:.1f} | "
                f"{fmt(r.get('timed_cpu_s'), '.2f')} | {r['doSteps_per_fmu_step']:.2f} | "
                f"{outcome(r)} |")
        lines.append("")
    lines += ["Largest step of each scheme and integrator that is stable with the peak "
              f"guiding force within {100 * TOLERANCE:g} % (of the steps run):", "",
              "| scheme | integrator | " + " | ".join(data["cases"]) + " |",
              "|---|---|" + "---|" * len(data["cases"])]
    for label in SCHEMES:
        for integrator in INTEGRATORS:
            cells = []
            for case in data["cases"]:
                rs = [r for r in rows if (r["case"], r["scheme"], r["integrator"])
                      == (case, label, integrator)]
                ok = [r["step_s"] for r in rs if r["stable"]
                      and abs(r["error_peak_guiding"]) <= TOLERANCE]
                cells.append(f"{max(ok):g} s" if ok else ("none" if rs else "not run"))
            if any(c != "not run" for c in cells):
                lines.append(f"| {label} | {integrator} | " + " | ".join(cells) + " |")
    lines += [""]
    if best:
        timed = sorted((r for r in rows if "timed_cpu_s" in r), key=lambda r: r["timed_cpu_s"])

        def trials(r):
            return " / ".join(f"{s['doSteps_per_fmu_step']:.2f}" for s in same_step(rows, r))

        lines += [
            f"**Default.** The run of least CPU time with the peak guiding force within "
            f"{100 * TOLERANCE:g} % of the monolithic one and at most {TRIALS_MAX:g} doSteps "
            "per FMU per communication step (issue 13, item 3) on every case is "
            f"**{best['scheme']} with {best['integrator']} at H = {best['step_s']:g} s** "
            "(peak Y "
            + ", ".join(f"{s['case']} {100 * s['error_peak_guiding']:+.3f} %"
                        for s in same_step(rows, best))
            + f"; doSteps per FMU per step {trials(best)}; median {best['timed_cpu_s']:.2f} s "
            f"CPU over {data['repeats']} runs of {stop:g} s of the default case alone, a CPU "
            f"real-time factor of {stop / best['timed_cpu_s']:.2f} including the set-up). "
            "Timed, each scheme and integrator's largest step within the peak tolerance on "
            "every case, and where that takes more trials, its largest step within both "
            "(doSteps per FMU per step on the cases in brackets): "
            + ", ".join(f"{r['scheme']}, {r['integrator']} at {r['step_s']:g} s "
                        f"{r['timed_cpu_s']:.2f} s ({trials(r)}"
                        + ("" if within_trials(rows, r) else f": over {TRIALS_MAX:g}") + ")"
                        for r in timed) + ". "
            "The seed 001 scenarios use it; `tests/test_coupling.py` checks it on a short run.",
            ""]
    lines += reading(data) + [CRITERION, "", PREDICTOR, "", LINEARISATION, ""]
    lines += [f"![{p}](coupling/{p})" for p in plots] + [""]
    DOC.write_text("\n".join(lines))


def reading(data: dict) -> list[str]:
    """The observations on the table (the prose of the report)."""
    return ["**Reading the table.**", "", *READING, ""]


#: observations from the last regeneration (written by hand against its table)
READING: list[str] = [
    "* Both cases touch the flange: the 2.1 mm defect briefly at 0.4035 s (the guiding force "
    "jumps to 10.9 kN and is back under 9.2 kN 0.1 ms later), the 4.6 mm one in full impacts "
    "(68.1 kN at 0.517 s). The explicit schemes meet the contact stiffness across the cut "
    "there: Jacobi order 0 is unstable from 4e-5 s, Gauss-Seidel order 0 from 1.6e-4 s (and "
    "from 4e-5 s in the 4.6 mm impacts), Jacobi order 2 diverges from 8e-5 s; otherwise "
    "orders 1 and 2 follow the lateral displacement to 1e-4-1e-3 of its peak, but on the "
    "2.1 mm case their recorded guiding force carries "
    "spurious spikes of +25 to +77 % at the flange touch at most steps (the spike lands on a "
    "recorded instant or not: 2e-5 s happens to miss it), and on the 4.6 mm case they hold "
    "1 % only up to 4e-5 s (Jacobi) or 8e-5 s (Gauss-Seidel).",
    "* ros34pw2 with one internal step per communication step does not rescue the explicit "
    "schemes: at 1.6e-4 s they do as RK4 does (Gauss-Seidel order 2 runs, 4 % off the peak "
    "in the 4.6 mm impacts; the others derail or diverge), from 2.5e-4 s up all derail within "
    "0.02-0.46 s, because the "
    "instability is that of the coupling across the wheel-rail cut, not of the integrators "
    "inside the FMUs.",
    "* The implicit solve holds the peak within 0.04 % on the 2.1 mm case from 1.25e-4 to "
    "1e-3 s with either integrator and either stepping order, its lateral error 0.4e-3 to "
    "2e-3 of the peak. Through the 4.6 mm impacts RK4 holds 0.24 % up to 5e-4 s and "
    "ros34pw2 only up to 2.5e-4 s (+1.86 % at 5e-4 s); at 1e-3 s both derail during the first "
    "impacts (0.42-0.52 s), and at 2e-3 s both derail on the 2.1 mm case too. The default "
    "must hold on the 4.6 mm case, which inherits it (`extends`).",
    "* The stepping order changes the trials, not the answer: the bogie first or the track "
    "first give the same errors to two or three digits at every step (the converged "
    "interface is the same within its tolerances), but with the track first the lagged "
    "inputs are the bogie's 10 wheel forces and speed instead of the track's 22 rail states, "
    "and its solve takes 1.05 / 1.39 doSteps per FMU per step at 2.5e-4 s (2.1 mm / 4.6 mm) "
    "against 1.18 / 1.78 with the bogie first, 1.53 / 2.01 at 5e-4 s against 1.81 / 2.78. "
    "With the bogie first only 1.25e-4 s stays within 1.5 on both cases (1.03 / 1.31), at "
    "twice the CPU of the default.",
    "* Cost: the cheapest run within the peak tolerance is the implicit solve at 5e-4 s with "
    "the track first and RK4 at 2.5e-4 s inside, 20 % cheaper than the default, but it takes "
    "1.53 / 2.01 trials per step and has 3.8 times the default's lateral error in the 4.6 mm "
    "impacts (7.7e-3 against 2.0e-3); the default, 2.5e-4 s with the track first, is the "
    "cheapest within both criteria; ros34pw2 at 2.5e-4 s takes the same trials for 20 % more "
    "CPU. ros34pw2 at 1e-3 s would be as cheap as RK4 at 1e-3 s on the 2.1 mm case alone but "
    "does not survive the 4.6 mm impacts.",
]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stop", type=float, default=0.86, help="simulated time [s]")
    parser.add_argument("--cases", default=",".join(CASES),
                        help="comma-separated cases, of: " + ", ".join(CASES))
    parser.add_argument("--workers", type=int, default=None, help="local worker processes")
    parser.add_argument("--scheduler", default=None, help="address of a Dask scheduler")
    parser.add_argument("--repeats", type=int, default=3,
                        help="timed repetitions of each candidate (median CPU time)")
    parser.add_argument("--timing-only", action="store_true",
                        help="measure the candidates' CPU times again, the accuracy runs "
                             "kept from the saved JSON")
    parser.add_argument("--rescore", action="store_true",
                        help="the errors again from the saved runs (results/coupling_study), "
                             "then the CPU times, the runs' other figures kept")
    parser.add_argument("--report-only", action="store_true",
                        help="rewrite the report from the saved JSON")
    args = parser.parse_args()
    cases = args.cases.split(",")
    bad = [c for c in cases if c not in CASES]
    if bad or DEFAULT_CASE not in cases:
        raise SystemExit(f"--cases {args.cases}: choose among {', '.join(CASES)}, "
                         f"{DEFAULT_CASE} included")
    if args.report_only or args.timing_only or args.rescore:
        data = json.loads(DATA.read_text())
        if args.rescore:
            rescore(data)
        if args.timing_only or args.rescore:
            timing(data, args.repeats)
    else:
        data = measure(args.stop, cases, args.workers, args.scheduler, args.repeats)
    if not args.report_only:
        PLOTS.mkdir(parents=True, exist_ok=True)
        DATA.write_text(json.dumps(data, indent=1) + "\n")
    write_report(data, plot(data))
    print(f"wrote {DOC}")


if __name__ == "__main__":
    main()
