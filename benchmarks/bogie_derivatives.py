"""Cost of one right-hand side evaluation of the bogie models, compiled and interpreted.

    python benchmarks/bogie_derivatives.py [--number N] [--repeat R] [--profile P]
                                           [--baseline DIR]

Prints the median CPU time (``time.process_time``) [us] per ``derivatives`` and per
``outputs`` call of ``Y32BogieModel`` and ``CoCoBogieModel`` (median over R repeats of N
calls each; conical profile unless ``--profile table``), and of what a bogie FMU runs per
doStep besides its integration (``step``: outputs and ``end_step`` at an accepted point
0.5 ms after the last, the sliding mean's update; ``save``/``restore``: the discrete state
of an FMU state, ``discrete_state``/``set_discrete_state``) at two states:

* centred: the static equilibrium on a centred track (tread contact only);
* flange: the first wheelset past its left flange clearance by 1.9 mm, the others by 1.4 mm,
  yawed, with velocities and a little rail motion (tread and flange contact);

with the kernels compiled (this process: numba, ``fmus/bogie/kernels.py``) and interpreted
(a subprocess with ``RAILCOSIM_NUMBA=0``), side by side, and their ratio.  The two take
turns within every repeat (one repeat in this process, then one in the subprocess, which
stays alive), so that a change of machine load affects both alike.

``--baseline DIR`` times a copy of the ``fmus`` package as well (DIR is the copied package
directory, e.g. ``/tmp/old/fmus_old``; it is imported under its directory name), in this
process, and prints the largest difference of its results from the current package's.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from percall import medians_by_mode, serve  # noqa: E402

MODELS = ("Y32BogieModel", "CoCoBogieModel")


def states(model) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The benchmark states (x, u) by name."""
    nq = model.n_q
    x0 = model.initial_state()
    u0 = model.default_inputs()
    flange = x0.copy()
    clearance = model.p["contact.flange_clearance"]
    for i in range(1, model.n_wheelsets + 1):
        sign = (-1.0) ** i
        flange[model.state_index(f"axle{i}.wheelset.y")] += clearance + (1.9e-3 if i == 1
                                                                         else 1.4e-3)
        flange[model.state_index(f"axle{i}.wheelset.x")] += 0.2e-3 * sign
        flange[model.state_index(f"axle{i}.wheelset.yaw")] += 2e-3 * sign
        flange[nq + model.state_index(f"axle{i}.wheelset.x")] = 0.01 * sign
        flange[nq + model.state_index(f"axle{i}.wheelset.y")] = 0.05
        flange[nq + model.state_index(f"axle{i}.wheelset.roll")] = 0.001 * sign
        flange[nq + model.state_index(f"axle{i}.wheelset.yaw")] = 0.01 * sign
        flange[nq + model.state_index(f"axle{i}.left.spin")] = 0.05 * sign
        flange[nq + model.state_index(f"axle{i}.right.spin")] = -0.05 * sign
    u = u0.copy()
    u[model.input_index("axle1.left.rail_lateral")] = 0.2e-3
    u[model.input_index("axle1.left.rail_lateral_velocity")] = 0.01
    u[model.input_index("axle2.right.rail_vertical")] = -0.02e-3
    return {"centred": (x0, u0), "flange": (flange, u)}


def load(package: str, cls: str, profile: str):
    params = {"contact.profile": profile}
    if profile == "table":
        params["contact.profile_file"] = "conical_0124.csv"
    return getattr(importlib.import_module(f"{package}.bogie.model"), cls)(params)


#: the calls whose results are compared with the baseline's (the others return nothing)
EVALUATIONS = ("derivatives", "outputs")
#: [s] between the accepted points of ``step``: a 0.5 ms communication step
STEP_TIME = 5e-4


def step_calls(model) -> dict[str, object]:
    """What a bogie FMU runs per doStep besides its integration, as f(t, x, u): ``step``,
    the outputs and ``end_step`` at an accepted point STEP_TIME after the last (the
    sliding mean's update; from the second repeat on its buffer holds the whole 2 m
    window), ``save`` and ``restore``, the discrete state of an FMU state
    (``discrete_state``, ``set_discrete_state``)."""
    clock = [0.0]

    def step(_t, x, u):
        clock[0] += STEP_TIME
        model.outputs(clock[0], x, u)
        model.end_step(clock[0], x, u)

    saved = [model.discrete_state()]

    def save(_t, x, u):
        saved[0] = model.discrete_state()

    def restore(_t, x, u):
        model.set_discrete_state(saved[0])

    return {"step": step, "save": save, "restore": restore}


def calls(package: str, profile: str) -> dict[str, tuple]:
    """(function, x, u) per 'model/state/call' label."""
    out = {}
    for cls in MODELS:
        model = load(package, cls, profile)
        for state, (x, u) in states(model).items():
            for name in EVALUATIONS:
                out[f"{cls}/{state}/{name}"] = (getattr(model, name), x, u)
            for name, fn in step_calls(model).items():
                out[f"{cls}/{state}/{name}"] = (fn, x, u)
    return out


def worker(profile: str, number: int) -> None:
    """One repeat per line read on stdin, its timings as a JSON line on stdout."""
    functions = calls("railcosim.fmus", profile)
    serve(functions, number)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--number", type=int, default=1000, help="calls per repeat")
    parser.add_argument("--repeat", type=int, default=5, help="repeats (median)")
    parser.add_argument("--profile", choices=("conical", "table"), default="conical",
                        help="contact.profile ('table': the bundled conical_0124.csv)")
    parser.add_argument("--baseline", type=Path, default=None,
                        help="directory of a copy of the fmus package to time as well")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        worker(args.profile, args.number)
        return

    from railcosim.fmus.common import kernels
    if not kernels.COMPILED:
        sys.exit("the kernels are not compiled here (numba missing or RAILCOSIM_NUMBA=0)")
    functions = calls("railcosim.fmus", args.profile)
    base = None
    if args.baseline is not None:
        sys.path.insert(0, str(args.baseline.resolve().parent))
        base = calls(args.baseline.name, args.profile)
        for label, (fn, x, u) in base.items():
            if label.rsplit("/", 1)[1] not in EVALUATIONS:
                continue
            new = functions[label][0](0.1, x, u)
            old = fn(0.1, x, u)
            rel = np.max(np.abs(new - old)) / max(np.max(np.abs(old)), 1e-300)
            print(f"{label}: current vs baseline, max|a-b|/max|b| = {rel:.3g}")
    worker_args = ["--profile", args.profile, "--number", str(args.number)]
    median = medians_by_mode(__file__, worker_args, functions, base, args.repeat, args.number)
    print(f"CPU time per call [us], median of {args.repeat} x {args.number} calls, "
          f"{args.profile} profile")
    head = f"{'model':15s} {'state':8s} {'call':12s} {'compiled':>9s} {'interpreted':>12s} " \
           f"{'ratio':>7s}"
    print(head + (f" {'baseline':>9s}" if args.baseline is not None else ""))
    for label in functions:
        cls, state, name = label.split("/")
        c, i = median["compiled"][label], median["interpreted"][label]
        line = f"{cls:15s} {state:8s} {name:12s} {c:9.1f} {i:12.1f} {i / c:7.1f}"
        if args.baseline is not None:
            line += f" {median['baseline'][label]:9.1f}"
        print(line)


if __name__ == "__main__":
    main()
