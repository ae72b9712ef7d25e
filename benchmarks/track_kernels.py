"""Cost of one call of the track models and of the input interpolation, compiled and
interpreted.

    python benchmarks/track_kernels.py [--number N] [--repeat R] [--baseline DIR]

Prints the median CPU time (``time.process_time``) [us] per call (median over R repeats of
N calls each) of

* ``ElasticTrackModel.derivatives`` and ``outputs`` (Mazilu 2009, eqs 12-15) under the two
  axles of the default scenario (``scenarios/y32_defect_2.1mm.toml``: the 2.1 mm, 18 m
  local defect, both axles on it), and ``outputs`` on the random irregularity (Mazilu 2009,
  eq. 20: 600 m, 10-82 m, 53 lines) on a clothoid;
* ``RigidTrackModel.outputs`` on the defect;
* ``InputHistory.evaluate`` of the track's 26 inputs at order 1 with every input stamped at
  the step end (the implicit interface solve of the default scenario) and at order 2 with
  a mix of step-start and step-end inputs;

with the kernels compiled (this process: numba, ``fmus/track/kernels.py``,
``fmus/common/input_history.py``) and interpreted (a subprocess with ``RAILCOSIM_NUMBA=0``),
side by side, and their ratio.  The two take turns within every repeat (one repeat here,
then one in the subprocess, which stays alive), so that a change of machine load affects
both alike.

``--baseline DIR`` times a copy of the ``fmus`` package as well (DIR is the copied package
directory, e.g. ``/tmp/old/fmus_old``; imported under its directory name), in this process,
and prints the largest difference of its results from the current package's.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from percall import medians_by_mode, serve  # noqa: E402

DEFECT = {"irregularity.kind": "defect", "irregularity.defect_lateral_amplitude": 2.1e-3,
          "irregularity.defect_wavelength": 18.0, "irregularity.defect_start": 10.0}
RANDOM = {"irregularity.kind": "random", "irregularity.random_taper": 10.0,
          "design.segments": "tangent 100; clothoid 80; arc 300 radius=1200 cant=0.12"}


def track_inputs(model, position: float) -> np.ndarray:
    """Speed 66.22 m/s, the vehicle at ``position`` [m], wheel loads of 55 kN and lateral
    forces of +/- 4 kN."""
    u = model.default_inputs().astype(float)
    u[0], u[1] = 66.22, position
    forces = u[2:].reshape(-1, 2, 2)
    forces[:, :, 1] = -55e3
    forces[:, 0, 0], forces[:, 1, 0] = 4e3, -3e3
    return u


def calls(package: str) -> dict[str, tuple]:
    """(function, x, u) per 'model/case/call' label; every function takes (t, x, u)."""
    elastic = importlib.import_module(f"{package}.track.elastic").ElasticTrackModel
    rigid = importlib.import_module(f"{package}.track.rigid").RigidTrackModel
    history = importlib.import_module(f"{package}.common.input_history").InputHistory
    rng = np.random.default_rng(3)
    out = {}
    for name, cls, params, position, names in (
            ("ElasticTrack/defect", elastic, DEFECT, 19.0, ("derivatives", "outputs")),
            ("ElasticTrack/random", elastic, RANDOM, 150.0, ("outputs",)),
            ("RigidTrack/defect", rigid, DEFECT, 19.0, ("outputs",))):
        model = cls(params)
        x = rng.normal(0.0, 1e-4, model.n_states)
        u = track_inputs(model, position)
        for call in names:
            out[f"{name}/{call}"] = (getattr(model, call), x, u)
    n_inputs = 26
    for order, mask in ((1, np.ones(n_inputs, bool)), (2, np.arange(n_inputs) % 3 == 0)):
        hist = history(n_inputs, mask, order)
        hist.seed(0.0, rng.normal(size=n_inputs))
        h = 5e-4
        for k in range(3):
            hist.begin_step(k * h, h, rng.normal(size=n_inputs))
        u = rng.normal(size=n_inputs)
        out[f"InputHistory/order{order}/evaluate"] = (
            lambda t, x, u, hist=hist, tau=2.3 * h: hist.evaluate(tau, u), None, u)
    return out


def worker(number: int) -> None:
    """One repeat per line read on stdin, its timings as a JSON line on stdout."""
    functions = calls("railcosim.fmus")
    serve(functions, number)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--number", type=int, default=2000, help="calls per repeat")
    parser.add_argument("--repeat", type=int, default=5, help="repeats (median)")
    parser.add_argument("--baseline", type=Path, default=None,
                        help="directory of a copy of the fmus package to time as well")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        worker(args.number)
        return

    from railcosim.fmus.common import kernels
    if not kernels.COMPILED:
        sys.exit("the kernels are not compiled here (numba missing or RAILCOSIM_NUMBA=0)")
    functions = calls("railcosim.fmus")
    base = None
    if args.baseline is not None:
        sys.path.insert(0, str(args.baseline.resolve().parent))
        base = calls(args.baseline.name)
        for label, (fn, x, u) in base.items():
            new = np.asarray(functions[label][0](0.1, x, u))
            old = np.asarray(fn(0.1, x, u))
            rel = np.max(np.abs(new - old)) / max(np.max(np.abs(old)), 1e-300)
            print(f"{label}: current vs baseline, max|a-b|/max|b| = {rel:.3g}")
    median = medians_by_mode(__file__, ["--number", str(args.number)], functions,
                             base, args.repeat, args.number)
    print(f"CPU time per call [us], median of {args.repeat} x {args.number} calls")
    head = f"{'model':13s} {'case':8s} {'call':12s} {'compiled':>9s} {'interpreted':>12s} " \
           f"{'ratio':>7s}"
    print(head + (f" {'baseline':>9s} {'base/comp':>9s}" if base is not None else ""))
    for label in functions:
        cls, case, name = label.split("/")
        c, i = median["compiled"][label], median["interpreted"][label]
        line = f"{cls:13s} {case:8s} {name:12s} {c:9.2f} {i:12.2f} {i / c:7.1f}"
        if base is not None:
            b = median["baseline"][label]
            line += f" {b:9.2f} {b / c:9.1f}"
        print(line)


if __name__ == "__main__":
    main()
