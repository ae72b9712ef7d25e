"""Is the cost linear in simulated time and in the number of axles? (issue 13's targets)

    python benchmarks/scaling.py [--short 1] [--long 10] [--repeat 3] [--number 2000]

1. Simulated time: the default scenario (``railcosim run``'s) for ``--short`` and ``--long``
   simulated seconds, alternately, ``--repeat`` times each; prints the median CPU time
   (``time.process_time``, the whole run) of each, the CPU seconds per simulated second and
   their ratio (1.00 = linear; issue 13 asks for within 10 %), and the trials per step of
   each (the implicit solve works harder while the defect passes, in the first second).
2. Axles: one ``derivatives`` and one ``outputs`` call of the two-axle ``Y32BogieModel`` and
   the three-axle ``CoCoBogieModel`` at their static equilibrium (median of ``--repeat``
   ``timeit`` runs of ``--number`` calls), per call and per axle [us].

Every figure is CPU time of this process on the machine it runs on; run it alone.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
import timeit
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from railcosim.cli import DEFAULT_SCENARIO  # noqa: E402
from railcosim.fmus.bogie.model import CoCoBogieModel, Y32BogieModel  # noqa: E402
from railcosim.master import load_scenario, simulate  # noqa: E402


def run_cpu(stop: float) -> tuple[float, float]:
    """CPU time [s] of a run of the default scenario to ``stop`` [s], trials per step."""
    sc = load_scenario(DEFAULT_SCENARIO)
    sc.simulation.stop_time = stop
    sc.output.decimation = 10**9          # the first and last rows only: no output cost
    t0 = time.process_time()
    run = simulate(sc, tempfile.mkdtemp(prefix="railcosim_scaling_"))
    cpu = time.process_time() - t0
    trials = run.algorithm_stats.get("trials", run.steps) / run.steps
    return cpu, trials


def per_call(model, number: int, repeat: int) -> tuple[float, float]:
    """Median [us] of one ``derivatives`` and one ``outputs`` call at the equilibrium."""
    x, u = model.initial_state(), model.default_inputs()
    out = []
    for fn in (model.derivatives, model.outputs):
        times = timeit.repeat(lambda fn=fn: fn(0.0, x, u), number=number, repeat=repeat)
        out.append(1e6 * statistics.median(times) / number)
    return out[0], out[1]


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--short", type=float, default=1.0, help="short run [s]")
    ap.add_argument("--long", type=float, default=10.0, help="long run [s]")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--number", type=int, default=2000, help="calls per timeit run")
    args = ap.parse_args(argv)
    runs = {args.short: [], args.long: []}
    for _ in range(args.repeat):
        for stop in runs:
            runs[stop].append(run_cpu(stop))
    print(f"default scenario ({Path(DEFAULT_SCENARIO).name}), CPU time, median of "
          f"{args.repeat}, alternately")
    print(f"{'simulated [s]':>14} {'CPU [s]':>9} {'CPU per simulated s':>20} "
          f"{'trials per step':>16}")
    rates = {}
    for stop, values in runs.items():
        cpu = statistics.median(v[0] for v in values)
        trials = statistics.median(v[1] for v in values)
        rates[stop] = cpu / stop
        print(f"{stop:14g} {cpu:9.2f} {rates[stop]:20.3f} {trials:16.2f}")
    print(f"ratio of CPU per simulated second, long / short: "
          f"{rates[args.long] / rates[args.short]:.3f}")
    print("\nper model call at the static equilibrium [us], median of "
          f"{args.repeat} x {args.number}")
    print(f"{'model':>16} {'axles':>6} {'derivatives':>12} {'per axle':>9} {'outputs':>9} "
          f"{'per axle':>9}")
    for cls in (Y32BogieModel, CoCoBogieModel):
        m = cls()
        d, o = per_call(m, args.number, args.repeat)
        n = m.n_wheelsets
        print(f"{cls.__name__:>16} {n:6d} {d:12.1f} {d / n:9.1f} {o:9.1f} {o / n:9.1f}")


if __name__ == "__main__":
    main()
