"""Cost of one derivatives and one outputs call of the car body models, compiled kernels
beside interpreted ones.

    python benchmarks/carbody_derivatives.py [--number N] [--repeat R] [--runs K]
                                             [--baseline PYTHON] [--share STOP]

Builds each car body from the build registry (``master/build.py``) with the parameters of
its scenario: the 060-EA of ``scenarios/startup_060EA.toml`` (traction controller in
adhesion mode, the 1500 t train, its resistance, the secondary suspension and rods) and
Messouci's coach of ``scenarios/messouci_fig4_inside.toml``, and times at
three points:

* ``loco-standstill``: the start-up at t = 0.5 s on the force ramp, at rest, static inputs;
* ``loco-running``: 10 m/s, body and frames displaced, wheel loads spread, a canted curve;
* ``coach-running``: the coach at 50 m/s, displaced, in the curve.

Each mode (``compiled``; ``interpreted``: ``RAILCOSIM_NUMBA=0``, the same kernels run as
plain Python, ``fmus/common/kernels.py``) runs ``--runs`` times in a fresh interpreter, the
modes alternating; every run reports the median over ``--repeat`` repeats of the CPU time
(``time.process_time``) per call of ``N`` calls, after one warm-up call (the compile or
the cache load is not counted).  Printed: per point and call the median over the runs of
each mode [us] and the ratio interpreted / compiled.  ``--baseline PYTHON`` adds a third
column, the same runs by another interpreter (e.g. ``/tmp/wt/.venv/bin/python`` of a
worktree of an older commit with its own editable install: that checkout's code, timed by
this script), and its ratio to compiled.

``--share STOP`` measures instead the car body's share of a co-simulation: the first STOP
simulated seconds of ``scenarios/startup_060EA.toml`` (the FMUs run in the process), after
a 2 ms run that builds, instantiates and compiles or loads everything (uncounted); the car
body's ``derivatives`` and ``outputs`` are wrapped to add up their CPU time and calls.
Printed per mode (medians of the runs): the run's CPU [s] (less the wrappers' own cost,
measured on an empty call), the car body's CPU [s] and share, and its CPU per call in the
run [us].  Where the FMU integrates in a compiled loop (``fmu_base``: the model's
``derivatives_kernel`` called from inside compiled code) the derivatives never pass through
the method: they show 0 calls, and the share counts the outputs alone.

Measured (busy 2-core machine, 2 s simulated, 3 runs per mode, ``--baseline`` ab6884b):
ab6884b 17.07 s CPU per run, car body 0.791 s = 4.7 % (80000 derivatives at 8.00 us, 2005
outputs at 75.3 us in the run); at a6a8828 compiled 1.75 s per run, the car body's outputs
0.022 s (10.9 us per call; its derivatives inside the compiled loop).
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MODES = ("compiled", "interpreted")
#: point name -> (FMU name, scenario its parameters come from, component name)
MODELS = {"loco": ("Locomotive060EA", "startup_060EA", "loco"),
          "coach": ("CoachMessouci", "messouci_fig4_inside", "body")}


def build_model(key: str):
    """The car body of MODELS[key] from the build registry with its scenario's parameters
    (those the scenario sets; the rest at their defaults)."""
    from railcosim.master.build import PRODUCT_FMUS
    from railcosim.master.scenario import Scenario

    fmu, scenario, component = MODELS[key]
    spec = PRODUCT_FMUS[fmu]
    cls = getattr(importlib.import_module(f"railcosim.fmus.{spec.module}"), spec.model_class)
    comp = Scenario.from_file(ROOT / "scenarios" / f"{scenario}.toml").component(component)
    if comp.fmu != fmu:
        raise SystemExit(f"error: component {component!r} of {scenario} is {comp.fmu}, "
                         f"not {fmu}")
    # the FMU's solver settings are no model parameters
    return cls({k: v for k, v in comp.parameters.items() if not k.startswith("solver.")})


def points() -> dict:
    """name -> (model, t, x, u)."""
    import numpy as np

    out = {}
    loco = build_model("loco")
    x, u = loco.initial_state(), loco.default_inputs()
    out["loco-standstill"] = (loco, 0.5, x, u)
    for name, key, speed in (("loco-running", "loco", 10.0), ("coach-running", "coach", 50.0)):
        m = loco if key == "loco" else build_model("coach")
        rng = np.random.default_rng(3)
        x, u = m.initial_state(), m.default_inputs()
        x[:10] = rng.normal(scale=1e-3, size=10)
        x[m.state_index("train.speed")] = speed
        names = [v.name for v in m.input_specs]
        for k, n in enumerate(names):
            if ".frame." in n:
                u[k] += rng.normal(scale=1e-3)
            elif n.endswith(".vertical_load"):
                u[k] *= 1.0 + 0.05 * rng.normal()
            elif n.endswith(".curvature"):
                u[k] = 1.0 / 800.0
            elif n.endswith(".cant"):
                u[k] = 0.08
        out[name] = (m, 2.0, x, u)
    return out


def child(number: int, repeat: int) -> dict:
    """Median CPU time [us] per call in this process, per point and call."""
    from railcosim.fmus.common.kernels import COMPILED

    result = {"compiled": COMPILED}
    for name, (m, t, x, u) in points().items():
        for call in ("derivatives", "outputs"):
            fn = getattr(m, call)
            fn(t, x, u)                       # compile or load the kernel, uncounted
            times = []
            for _ in range(repeat):
                c0 = time.process_time()
                for _ in range(number):
                    fn(t, x, u)
                times.append((time.process_time() - c0) / number * 1e6)
            result[f"{name}/{call}"] = statistics.median(times)
    return result


def share_child(stop: float) -> dict:
    """The car body's CPU in the first ``stop`` s of the 060-EA start-up, in this process."""
    import tempfile

    from railcosim.fmus.common.kernels import COMPILED
    from railcosim.master import load_scenario, simulate

    def run(stop_time: float) -> float:
        sc = load_scenario(str(ROOT / "scenarios" / "startup_060EA.toml"))
        sc.simulation.stop_time = stop_time
        sc.output.decimation = 10**9          # only the first and the last row
        sc.output.plots = []
        c0 = time.process_time()
        result = simulate(sc, tempfile.mkdtemp(prefix="railcosim_carbody_"))
        if not result.completed:
            raise SystemExit(f"error: the run stopped: {result.error or result.stop_reason}")
        return time.process_time() - c0

    run(2e-3)                                 # build, instantiate, compile or load
    # the car body class of the FMU's own copy of fmus/ (imported by the first run; later
    # instances reuse it)
    classes = {id(m.CarBodyModel): m.CarBodyModel for name, m in list(sys.modules.items())
               if name.endswith("locomotive.model") and hasattr(m, "CarBodyModel")}
    totals = {"derivatives": [0, 0.0], "outputs": [0, 0.0]}
    clock = time.process_time

    def wrap(function, total):
        def wrapped(self, t, x, u):
            c0 = clock()
            y = function(self, t, x, u)
            total[1] += clock() - c0
            total[0] += 1
            return y
        return wrapped

    for cls in classes.values():
        for name, total in totals.items():
            setattr(cls, name, wrap(getattr(cls, name), total))

    def empty(self, t, x, u):
        return None

    idle = wrap(empty, [0, 0.0])
    c0 = clock()
    for _ in range(100000):
        idle(None, 0.0, None, None)
    wrapped_call = (clock() - c0) / 100000
    c0 = clock()
    for _ in range(100000):
        empty(None, 0.0, None, None)
    overhead = wrapped_call - (clock() - c0) / 100000     # the wrapper's own cost per call
    cpu = run(stop)
    calls = sum(n for n, _ in totals.values())
    cpu -= calls * overhead
    body = sum(c for _, c in totals.values())
    out = {"compiled": COMPILED, "run_cpu": cpu, "carbody_cpu": body, "share": body / cpu}
    for name, (n, c) in totals.items():
        out[f"{name}_calls"] = n
        out[f"{name}_us_per_call"] = c / max(n, 1) * 1e6
    return out


def measure(mode: str, number: int, repeat: int, python: str = sys.executable,
            share: float | None = None) -> dict:
    """One run in a fresh interpreter: ``mode`` compiled, interpreted or baseline (the
    interpreter ``python``, its default mode); with ``share`` the co-simulation's."""
    env = dict(os.environ, RAILCOSIM_NUMBA="0" if mode == "interpreted" else "1")
    what = ["--share-child", str(share)] if share else ["--child", "--number", str(number),
                                                        "--repeat", str(repeat)]
    out = subprocess.run([python, __file__, *what], env=env, capture_output=True, text=True)
    if out.returncode:
        raise SystemExit(f"error: the {mode} run failed: {out.stderr.strip()[-2000:]}")
    data = json.loads(out.stdout.strip().splitlines()[-1])
    if data.pop("compiled") != (mode == "compiled") and mode != "baseline":
        raise SystemExit(f"error: the {mode} run did not run in that mode (numba missing?)")
    return data


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--number", type=int, default=20000, help="calls per repeat")
    ap.add_argument("--repeat", type=int, default=5, help="repeats per run (median)")
    ap.add_argument("--runs", type=int, default=3, help="fresh interpreters per mode")
    ap.add_argument("--baseline", metavar="PYTHON",
                    help="also time the railcosim this interpreter imports")
    ap.add_argument("--share", type=float, metavar="STOP",
                    help="the car body's share of STOP s of the 060-EA start-up instead")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--share-child", type=float, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        print(json.dumps(child(args.number, args.repeat)))
        return 0
    if args.share_child:
        print(json.dumps(share_child(args.share_child)))
        return 0
    modes = MODES + (("baseline",) if args.baseline else ())
    runs: dict[str, list[dict]] = {m: [] for m in modes}
    for _ in range(args.runs):
        for mode in modes:                    # alternately: the same machine load
            python = args.baseline if mode == "baseline" else sys.executable
            runs[mode].append(measure(mode, args.number, args.repeat, python, args.share))
    if args.share:
        print(f"060-EA start-up, {args.share:g} s simulated: medians of {args.runs} runs "
              "per mode (CPU)")
        for mode in modes:
            med = {k: statistics.median(r[k] for r in runs[mode]) for k in runs[mode][0]}
            print(f"  {mode:<12} run {med['run_cpu']:6.2f} s, car body {med['carbody_cpu']:5.3f}"
                  f" s = {100 * med['share']:4.1f} %; {med['derivatives_calls']:.0f} "
                  f"derivatives at {med['derivatives_us_per_call']:.2f} us, "
                  f"{med['outputs_calls']:.0f} outputs at {med['outputs_us_per_call']:.2f} us")
        return 0
    print(f"car body CPU time per call [us], median of {args.runs} runs per mode "
          f"(each the median of {args.repeat} x {args.number} calls)")
    head = f"{'point/call':<30} {'compiled':>10} {'interpreted':>12} {'ratio':>7}"
    print(head + (f" {'baseline':>10} {'ratio':>7}" if args.baseline else ""))
    for key in runs["compiled"][0]:
        med = {m: statistics.median(r[key] for r in runs[m]) for m in modes}
        c, i = med["compiled"], med["interpreted"]
        line = f"{key:<30} {c:10.2f} {i:12.2f} {i / c:7.1f}"
        if args.baseline:
            line += f" {med['baseline']:10.2f} {med['baseline'] / c:7.1f}"
        print(line)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
