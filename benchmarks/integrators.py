"""RK4 against the Rosenbrock-W integrators inside the FMUs: accuracy and CPU cost.

    python benchmarks/integrators.py [--case defect|startup|both] [--repeat 3]
                                     [--defect-stop 0.3] [--startup-stop 3]
    python benchmarks/integrators.py --case default [--default-stop 0.6]
    python benchmarks/integrators.py --case dostep [--repeat 3] [--dosteps 400]
                                     [--baseline OTHER_CHECKOUT/.venv/bin/python]

Each case is run with RK4 at today's internal step and with the linearly implicit
Rosenbrock-W methods (``fmus/common/integrators.py``) at one internal step per communication
step (Jacobian of the damping block refreshed every 10 ms), the runs of one repeat
alternating, after one short warm-up run of each (numba's compile cache, the FMU builds).
CPU time is ``time.process_time`` of the whole run in this process (the FMUs run
in-process), median of ``--repeat``; the machine is shared, so only ratios measured side by
side mean much.

1. ``defect``: ``scenarios/y32_defect_4.6mm.toml`` (the Y32 bogie on the elastic track in
   flange contact, implicit interface solve at H = 0.5 ms) to ``--defect-stop`` s: RK4 at
   0.25 ms (the scenario's ``solver_step``) against ros34pw2 and ros2 at 0.5 ms.  The
   reference is the monolithic run (``railcosim run --monolithic``: DOP853 at rtol 1e-8, the
   same models in one ODE, the same communication points).  Printed: the peak guiding force
   of the leading wheelset (the larger of left and right, max over time, as
   ``validation/coupling_study.py``) and its error against the reference's, and the largest
   difference of the time histories of that guiding force and of the leading wheelset's
   lateral displacement from the reference's (``dY hist``, ``dy hist``) and from RK4's
   (``dY rk4``, ``dy rk4``: the integrator's share), relative to their peaks; the trials
   (doSteps per component) per communication step.  Also ros34pw2 with one internal step
   per communication step of 1 ms (``H=1ms``; RK4 cannot take an internal step that long
   in flange contact, issue 13), the recording interval kept at 1 ms;
2. ``default`` (``--case default`` only): the same for ``scenarios/y32_defect_2.1mm.toml``,
   the default scenario, to ``--default-stop`` s;
3. ``startup``: ``scenarios/startup_060EA.toml`` (the 060-EA Co-Co locomotive from
   standstill, Jacobi at H = 1 ms) to ``--startup-stop`` s: RK4 at 0.1 ms (the scenario's)
   against ros34pw2 at 1 and 0.5 ms and ros2 at 1 ms.  The reference is RK4 at 0.05 ms
   (ros34pw2 at 0.25 ms agrees with it to 1.5e-4 of the total tractive force over 3 s;
   RK4 at 0.1 ms, at its stability limit near standstill, gives -6.5 kN for +2.9 kN on the
   first axle at t = 0.05 s); printed: the largest differences from it of the first axle's
   tractive force, the speed and the total tractive force, relative to their peaks.

4. ``dostep`` (``--case dostep`` only): the CPU time of one doStep of the bogie and of the
   track of ``scenarios/y32_defect_2.1mm.toml`` (its parameters, in-process FMU slaves, no
   FMI or master; H = 0.5 ms, inputs varied by 0.1 % each step, linear interpolation of
   step-end inputs as the implicit master sets it), RK4 at 0.25 ms and ros34pw2 at 0.5 ms:
   the whole integration as one kernel call (``compiled loop``) beside the Python loop over
   the step rules (``RAILCOSIM_COMPILED_LOOP=0``) and, with ``--baseline PYTHON``, another
   checkout's interpreter (``before``), each in fresh interpreters, the modes alternating per
   round, median of ``--repeat`` rounds of ``--dosteps`` doSteps.  Measured with the
   compiled loop and ``InputHistory``'s push kernel on eb38ea2 (a worktree) against eb38ea2,
   ``--repeat 5``, load average 5-12, us CPU per doStep compiled loop / Python loop /
   before: bogie rk4 138.1 / 148.6 / 162.5 (x0.85), bogie ros34pw2 153.3 / 151.6 / 171.4
   (x0.89), track rk4 43.9 / 54.9 / 66.4 (x0.66), track ros34pw2 56.0 / 58.7 / 73.9 (x0.76).
   The bogie's doStep is mostly its outputs and numba's dispatch of the loop (~10 us);
   ros34pw2 at one internal step per doStep gains nothing from the loop (4 stages).

The settings measured are the ones in ``CASES`` below; the scenarios' own defaults are not
changed here.

Measured at eb477ca (start-up: b3f1acf), compiled bogie and track kernels, 2 shared cores;
CPU s per simulated s, peak guiding force against the monolithic reference:

* defect, 0.3 s: rk4 0.25 ms 1.60, -0.018 %; ros34pw2 0.5 ms 1.66, -0.021 % (guiding force
  history within 4.6e-3 of its peak of RK4's); ros2 0.5 ms 1.41, +1.93 %; ros34pw2 at
  H = 1 ms 1.14, -0.23 % (x0.71 of today's);
* default, 0.6 s: rk4 1.64, +0.034 %; ros34pw2 0.5 ms 1.80, +0.034 %; ros34pw2 at H = 1 ms
  1.21, -0.010 % (x0.74);
* startup, 3 s: rk4 0.1 ms 1.17; ros34pw2 1 ms 0.63 (x0.54; total tractive force within
  1.1 % of the reference, speed 3.6e-4); ros34pw2 0.5 ms 0.86 (x0.74; 1.6e-3, 4.4e-5);
  ros2 1 ms 0.47 but wrong (loads and tractive force collapse; right with
  solver.jacobian = "mechanical": 1.4e-2).

These short windows do not decide a default: over the whole start-up ros34pw2 at 1 ms
diverges on axle 5 from 24.5 s (the run fails at 27.8 s), so the 060-EA scenarios run
ros34pw2 at 0.5 ms (scenarios/include/loco_060EA.toml); and through the 4.6 mm case's
impacts at 0.42-0.52 s (beyond the 0.3 s above) ros34pw2 at H = 1 ms derails and at 0.5 ms
is +1.86 % (docs/coupling.md), so the Y32 scenarios keep RK4 at 0.25 ms.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from railcosim.analysis.monolithic import simulate_monolithic  # noqa: E402
from railcosim.master import load_scenario, simulate  # noqa: E402

GUIDING = ("bogie.axle1.left.guiding_force", "bogie.axle1.right.guiding_force")
LATERAL = "bogie.axle1.wheelset.lateral"
STARTUP_SIGNALS = ("bogie1.axle1.tractive_force", "loco.vehicle.speed",
                   "loco.traction.total_force")

ROS = {"solver.jacobian": "damping", "solver.jacobian_interval": 0.01}  #: [s]
#: case -> (scenario, reference (None: the monolithic run), [(label, solver parameters of
#: every component with states)])
CASES = {
    "defect": ("scenarios/y32_defect_4.6mm.toml", None, [
        ("rk4 0.25 ms", {"solver.method": "rk4", "solver.step": 2.5e-4}),
        ("ros34pw2 0.5 ms", {"solver.method": "ros34pw2", "solver.step": 5e-4, **ROS}),
        ("ros2 0.5 ms", {"solver.method": "ros2", "solver.step": 5e-4, **ROS}),
        ("ros34pw2 H=1ms", {"solver.method": "ros34pw2", "solver.step": 1e-3, **ROS,
                            "step": 1e-3}),
    ]),
    "default": ("scenarios/y32_defect_2.1mm.toml", None, [
        ("rk4 0.25 ms", {"solver.method": "rk4", "solver.step": 2.5e-4}),
        ("ros34pw2 0.5 ms", {"solver.method": "ros34pw2", "solver.step": 5e-4, **ROS}),
        ("ros34pw2 H=1ms", {"solver.method": "ros34pw2", "solver.step": 1e-3, **ROS,
                            "step": 1e-3}),
    ]),
    "startup": ("scenarios/startup_060EA.toml",
                ("rk4 0.05 ms", {"solver.method": "rk4", "solver.step": 5e-5}), [
        ("rk4 0.1 ms", {"solver.method": "rk4", "solver.step": 1e-4}),
        ("ros34pw2 1 ms", {"solver.method": "ros34pw2", "solver.step": 1e-3, **ROS}),
        ("ros34pw2 0.5 ms", {"solver.method": "ros34pw2", "solver.step": 5e-4, **ROS}),
        ("ros2 1 ms", {"solver.method": "ros2", "solver.step": 1e-3, **ROS}),
    ]),
}


def scenario_with(path: str, stop: float, solver: dict):
    """The scenario at ``path`` run to ``stop`` [s] with ``solver`` set on every component
    (a component without states ignores its integrator); its key ``"step"``, if any, is
    the communication step [s] instead, the recording interval kept (decimation scaled)."""
    sc = load_scenario(ROOT / path)
    sc.simulation.stop_time = stop
    sc.simulation.solver_step = None
    solver = dict(solver)
    step = solver.pop("step", None)
    if step is not None:
        record = sc.simulation.step * sc.output.decimation
        sc.simulation.step = step
        sc.output.decimation = max(1, round(record / step))
    for comp in sc.components:
        comp.parameters.update(solver)
    return sc


def run_case(path: str, stop: float, solver: dict) -> dict:
    """One co-simulation: CPU time [s], results, trials per step."""
    sc = scenario_with(path, stop, solver)
    out = tempfile.mkdtemp(prefix="railcosim_integrators_")
    t0 = time.process_time()
    run = simulate(sc, out)
    cpu = time.process_time() - t0
    stats = run.algorithm_stats
    return {"cpu": cpu, "completed": run.completed, "error": run.error, "results": run.results,
            "trials": stats.get("trials", run.steps) / max(stats.get("steps", run.steps), 1)}


def peak_guiding(res) -> float:
    return float(np.max(np.maximum(res[GUIDING[0]], res[GUIDING[1]])))


def history_difference(res, ref, name: str) -> float:
    """Largest |res - ref| of signal ``name`` over the common time points, relative to the
    largest |ref|."""
    n = min(len(res.time), len(ref.time))
    a, b = np.asarray(res[name])[:n], np.asarray(ref[name])[:n]
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


def monolithic_results(path: str, stop: float):
    sc = load_scenario(ROOT / path)
    sc.simulation.stop_time = stop
    return simulate_monolithic(sc, tempfile.mkdtemp(prefix="railcosim_integrators_")).results


def measure(case: str, stop: float, repeat: int) -> None:
    path, reference, variants = CASES[case]
    for _, solver in variants:                     # warm-up: compile caches, FMU builds
        run_case(path, 0.01, solver)
    runs: dict[str, list[dict]] = {label: [] for label, _ in variants}
    for _ in range(repeat):
        for label, solver in variants:
            runs[label].append(run_case(path, stop, solver))
    print(f"\n{case}: {path} to {stop:g} s, CPU time median of {repeat}, alternately")
    if reference is None:
        ref = monolithic_results(path, stop)
        ref_peak = peak_guiding(ref)
        print(f"reference: monolithic, peak guiding force {ref_peak / 1e3:.4f} kN")
        print(f"{'integrator':>16} {'CPU [s]':>8} {'CPU/sim s':>10} {'trials/step':>12} "
              f"{'peak Y [kN]':>12} {'vs ref':>8} {'dY hist':>8} {'dy hist':>8} "
              f"{'dY rk4':>8} {'dy rk4':>8}")
    else:
        ref_run = run_case(path, stop, reference[1])
        ref = ref_run["results"]
        print(f"reference: {reference[0]}" + ("" if ref_run["completed"]
                                              else f" FAILED: {ref_run['error']}"))
        print(f"{'integrator':>16} {'CPU [s]':>8} {'CPU/sim s':>10} "
              + " ".join(f"{'d ' + s.split('.')[-1]:>16}" for s in STARTUP_SIGNALS))
    cpu0 = None
    for label, _ in variants:
        rs = runs[label]
        cpu = statistics.median(r["cpu"] for r in rs)
        cpu0 = cpu0 or cpu
        res = rs[0]["results"]
        if not rs[0]["completed"]:
            print(f"{label:>16} {cpu:8.2f} failed: {rs[0]['error'][:200]}")
            continue
        if reference is None:
            peak = peak_guiding(res)
            dY = max(history_difference(res, ref, g) for g in GUIDING)
            rk4 = runs[variants[0][0]][0]["results"]
            dY_rk4 = max(history_difference(res, rk4, g) for g in GUIDING)
            print(f"{label:>16} {cpu:8.2f} {cpu / stop:10.2f} {rs[0]['trials']:12.2f} "
                  f"{peak / 1e3:12.4f} {100 * (peak / ref_peak - 1):+7.3f}% {dY:8.1e} "
                  f"{history_difference(res, ref, LATERAL):8.1e} {dY_rk4:8.1e} "
                  f"{history_difference(res, rk4, LATERAL):8.1e}")
        else:
            print(f"{label:>16} {cpu:8.2f} {cpu / stop:10.2f} "
                  + " ".join(f"{history_difference(res, ref, s):16.1e}"
                             for s in STARTUP_SIGNALS))
        each = ", ".join(f"{r['cpu']:.2f}" for r in rs)
        print(f"{'':>16} CPU ratio to {variants[0][0]}: {cpu / cpu0:.3f} (runs: {each} s)")


#: the doStep case: (component of the default scenario, solver label, solver parameters)
DOSTEP = [(c, label, solver) for c in ("bogie", "track") for label, solver in (
    ("rk4 0.25 ms", {"solver.method": "rk4", "solver.step": 2.5e-4}),
    ("ros34pw2 0.5 ms", {"solver.method": "ros34pw2", "solver.step": 5e-4, **ROS}))]
DOSTEP_H = 5e-4        #: [s] the default scenario's communication step


def dostep_child(dosteps: int) -> dict:
    """CPU us per doStep of every ``DOSTEP`` case in this process (``--dostep-child``)."""
    import importlib

    from railcosim.fmus.common import fmu_base
    from railcosim.fmus.common.fmu_base import ModelSlave
    from railcosim.master.build import PRODUCT_FMUS
    sc = load_scenario(str(ROOT / CASES["default"][0]))
    comps = {c.name: c for c in sc.components}
    out = {}
    for name, label, solver in DOSTEP:
        spec = PRODUCT_FMUS[comps[name].fmu]
        model_class = getattr(importlib.import_module(f"railcosim.fmus.{spec.module}"),
                              spec.model_class)
        slave = type("Slave", (ModelSlave,), {"model_class": model_class})(instance_name=name)
        slave._pvals.update({**comps[name].parameters, **solver, "coupling.input_order": 1,
                             "coupling.step_end_inputs": "*"})
        slave.setup_experiment(0.0)
        slave.exit_initialization_mode()
        u0 = slave._u.copy()
        _dosteps(slave, u0, 0, 20)                 # kernels compiled or loaded
        c0 = time.process_time()
        _dosteps(slave, u0, 20, dosteps)
        out[f"{name} {label}"] = (time.process_time() - c0) / dosteps * 1e6
    return {"source": fmu_base.__file__, "us": out}


def _dosteps(slave, u0: np.ndarray, k0: int, n: int) -> None:
    """doSteps k0 .. k0 + n - 1 of ``slave``, the inputs ``u0`` varied by 0.1 % each."""
    ramp = np.arange(len(u0))
    for k in range(k0, k0 + n):
        wave = np.sin(0.3 * k + ramp)
        slave._u[:] = u0 * (1.0 + 1e-3 * wave) + 1e-6 * wave
        if not slave.do_step(k * DOSTEP_H, DOSTEP_H):
            raise RuntimeError(f"{slave.instance_name}: doStep failed at step {k}")


def measure_dostep(repeat: int, dosteps: int, baseline: str | None) -> None:
    """The ``dostep`` case: the loop modes (and ``baseline``) in alternating fresh
    interpreters, medians of ``repeat`` rounds, us CPU per doStep."""
    modes = [("compiled loop", sys.executable, {}),
             ("python loop", sys.executable, {"RAILCOSIM_COMPILED_LOOP": "0"})]
    if baseline:
        modes.append(("before", baseline, {}))
    runs: dict[str, list[dict]] = {m[0]: [] for m in modes}
    sources: dict[str, str] = {}
    for _ in range(repeat):
        for label, python, env in modes:
            done = subprocess.run([python, str(Path(__file__).resolve()), "--dostep-child",
                                   "--dosteps", str(dosteps)], env={**os.environ, **env},
                                  capture_output=True, text=True, check=True)
            result = json.loads(done.stdout.strip().splitlines()[-1])
            sources.setdefault(label, result["source"])
            runs[label].append(result["us"])
    if baseline and sources["before"] == sources["compiled loop"]:
        raise SystemExit(f"--baseline {baseline} runs this checkout's models")
    cases = list(runs[modes[0][0]][0])
    print(f"us CPU per doStep (H = {DOSTEP_H * 1e3:g} ms), median of {repeat}:")
    print(f"{'case':>26} " + " ".join(f"{m[0]:>14}" for m in modes))
    for case in cases:
        med = [statistics.median(r[case] for r in runs[m[0]]) for m in modes]
        print(f"{case:>26} " + " ".join(f"{v:14.1f}" for v in med)
              + "   ratio compiled/" + "/".join(m[0] for m in modes[1:]) + ": "
              + ", ".join(f"{med[0] / v:.3f}" for v in med[1:]))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", choices=("defect", "default", "startup", "both", "dostep"),
                    default="both", help="both: defect and startup")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--defect-stop", type=float, default=0.3, help="[s]")
    ap.add_argument("--startup-stop", type=float, default=3.0, help="[s]")
    ap.add_argument("--default-stop", type=float, default=0.6, help="[s]")
    ap.add_argument("--dosteps", type=int, default=400, help="doSteps timed per case")
    ap.add_argument("--baseline", help="dostep: another checkout's Python, measured beside")
    ap.add_argument("--dostep-child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.dostep_child:
        print(json.dumps(dostep_child(args.dosteps)))
        return
    if args.case == "dostep":
        measure_dostep(args.repeat, args.dosteps, args.baseline)
        return
    if args.case in ("defect", "both"):
        measure("defect", args.defect_stop, args.repeat)
    if args.case == "default":
        measure("default", args.default_stop, args.repeat)
    if args.case in ("startup", "both"):
        measure("startup", args.startup_stop, args.repeat)


if __name__ == "__main__":
    main()
