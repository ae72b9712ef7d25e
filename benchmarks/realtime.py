"""CPU real-time factor of a co-simulation, compiled kernels beside interpreted ones.

    python benchmarks/realtime.py [SCENARIO] [--stop 0.3] [--repeat 3]
                                  [--modes compiled,interpreted] [--interpreted-stop S]
                                  [--json out.json]

Runs the scenario (default: the one ``railcosim run`` uses) at its own communication step,
scheme and solver, ``--repeat`` times per mode, the modes alternating, each run in a fresh
interpreter (``RAILCOSIM_NUMBA=0`` for ``interpreted``: the same kernels run as plain
Python, ``fmus/common/kernels.py``), and prints per mode the medians of

- the CPU time of the whole run (``time.process_time`` of the process: the FMUs run in it)
  and the **CPU real-time factor**, simulated seconds per CPU second (> 1: faster than real
  time), and the wall-time one beside it;
- the split of the wall time between each FMU's own work (its ``diagnostics.model_time``,
  a wall-clock time: the integration inside doStep) and the rest (master, FMI calls, state
  save/restore, the interface iteration, recording) — the master and FMI share;
- doStep calls per FMU per communication step (trials) and derivative calls per
  communication step per FMU;

then the ratio of the modes' CPU real-time factors, measured side by side in this one run.
The start-up of the 060-EA (107 s simulated) interpreted takes far longer than compiled:
``--interpreted-stop`` runs the interpreted mode over a shorter stretch (the real-time
factor is per simulated second; ``benchmarks/scaling.py`` shows the cost is linear in time).
A run in each mode first compiles or loads the kernels once, uncounted (one step).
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

MODES = ("compiled", "interpreted")


def _child(path: str, stop: float) -> dict:
    """One run in this process (``--child``): the figures as a dict."""
    from railcosim.master import load_scenario, simulate

    def run(stop_time: float | None):
        sc = load_scenario(path)
        sc.simulation.stop_time = min(stop_time or sc.simulation.step, sc.simulation.stop_time)
        names = [c.name for c in sc.components]
        sc.output.signals = [f"{n}.diagnostics.model_time" for n in names] + \
            [f"{n}.diagnostics.rhs_calls" for n in names]
        sc.output.decimation = 10**9          # only the first and the last row
        sc.output.plots = []
        c0, w0 = time.process_time(), time.perf_counter()
        result = simulate(sc, tempfile.mkdtemp(prefix="railcosim_rtf_"))
        return result, names, time.process_time() - c0, time.perf_counter() - w0

    first, _, _, _ = run(None)                    # kernels compiled or loaded, uncounted
    result, names, cpu, wall = run(stop)
    if not result.completed:
        raise SystemExit(f"error: the run stopped: {result.error or result.stop_reason}")
    res = result.results
    model = {n: float(res[f"{n}.diagnostics.model_time"][-1]) for n in names}
    rhs = {n: float(res[f"{n}.diagnostics.rhs_calls"][-1]) / result.steps for n in names}
    trials = result.algorithm_stats.get("trials", result.steps) / result.steps
    return {"simulated": result.simulated_time, "cpu": cpu, "wall": wall, "model": model,
            "rhs_per_step": rhs, "trials_per_step": trials, "steps": result.steps,
            "step": result.settings.step, "algorithm": result.settings.algorithm}


def measure(path: Path, stop: float, mode: str) -> dict:
    """One run in a fresh interpreter in ``mode``."""
    env = dict(os.environ, RAILCOSIM_NUMBA="0" if mode == "interpreted" else "1")
    out = subprocess.run([sys.executable, __file__, "--child", str(path), "--stop", str(stop)],
                         env=env, capture_output=True, text=True)
    if out.returncode:
        raise SystemExit(f"error: the {mode} run failed: "
                         f"{(out.stderr or out.stdout).strip().splitlines()[-1:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def summary(runs: list[dict]) -> dict:
    med = statistics.median
    r0 = runs[0]
    out = {"runs": len(runs), "simulated": r0["simulated"], "algorithm": r0["algorithm"],
           "step": r0["step"], "cpu": med(r["cpu"] for r in runs),
           "rtf_cpu": med(r["simulated"] / r["cpu"] for r in runs),
           "rtf_wall": med(r["simulated"] / r["wall"] for r in runs),
           "trials_per_step": r0["trials_per_step"], "rhs_per_step": r0["rhs_per_step"],
           "model_share": {n: med(r["model"][n] / r["wall"] for r in runs)
                           for n in r0["model"]}}
    out["master_fmi_share"] = 1.0 - sum(out["model_share"].values())
    return out


def report(path: Path, results: dict) -> str:
    lines = []
    for mode, s in results.items():
        lines.append(f"{path.name} [{mode}]: {s['algorithm']}, H = {s['step']:g} s, "
                     f"{s['simulated']:g} s simulated, {s['runs']} runs")
        lines.append(f"  CPU real-time factor {s['rtf_cpu']:.3f} (wall {s['rtf_wall']:.3f}); "
                     f"CPU per run {s['cpu']:.2f} s")
        for name, share in s["model_share"].items():
            lines.append(f"    FMU {name:<10} {100 * share:5.1f} % of the wall time   "
                         f"{s['rhs_per_step'][name]:.1f} derivative calls per step")
        lines.append(f"    master + FMI   {100 * s['master_fmi_share']:5.1f} % of the wall time   "
                     f"{s['trials_per_step']:.2f} doStep calls per FMU per step")
    if len(results) == 2:
        a, b = (results[m] for m in MODES)
        lines.append(f"compiled / interpreted CPU real-time factor: "
                     f"{a['rtf_cpu'] / b['rtf_cpu']:.2f}")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", type=Path)
    parser.add_argument("--stop", type=float, default=0.3, help="simulated seconds per run")
    parser.add_argument("--repeat", type=int, default=3, help="runs per mode (median)")
    parser.add_argument("--modes", default="compiled,interpreted",
                        help="comma-separated: compiled, interpreted")
    parser.add_argument("--interpreted-stop", type=float,
                        help="simulated seconds of the interpreted runs (default --stop)")
    parser.add_argument("--json", help="write the figures to this file")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.scenario is None:
        from railcosim.cli import DEFAULT_SCENARIO
        args.scenario = Path(DEFAULT_SCENARIO)
    if args.child:
        print(json.dumps(_child(str(args.scenario), args.stop)))
        return
    modes = [m.strip() for m in args.modes.split(",") if m.strip()]
    bad = [m for m in modes if m not in MODES]
    if bad:
        raise SystemExit(f"error: --modes '{bad[0]}' is not one of {', '.join(MODES)}")
    stops = {m: (args.interpreted_stop or args.stop) if m == "interpreted" else args.stop
             for m in modes}
    runs: dict[str, list[dict]] = {m: [] for m in modes}
    for _ in range(args.repeat):
        for m in modes:                       # alternately: the same machine load
            runs[m].append(measure(args.scenario, stops[m], m))
    results = {m: summary(r) for m, r in runs.items()}
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1))
    print(report(args.scenario, results))


if __name__ == "__main__":
    main()
