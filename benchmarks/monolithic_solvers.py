"""The monolithic reference with each scipy solver: cost and accuracy (why its default is).

    python benchmarks/monolithic_solvers.py [--stop 0.86] [--runs DOP853:1e-8,BDF:1e-6]
        [--scenarios y32_defect_2.1mm.toml,y32_defect_4.6mm.toml] [--repeat 1]
        [--json out.json]

Solves each scenario (default: the default scenario, the Y32 bogie + elastic track over
the 2.1 mm defect at 66.22 m/s, and the same over the 4.6 mm defect; the same models the
FMUs run, assembled into one ODE by ``railcosim.analysis.monolithic``) from 0 to ``--stop``
s (0.86 s: through the first flange impact, as ``validation/coupling_study.py``),
recording every signal of the scenario at every ``--sample`` s (1e-4 s, so that a flange
impact's peak is resolved; ``--sample 0``: at the scenario's own step and decimation, as
``railcosim run --monolithic`` does), with each run of ``--runs``
(``METHOD:RTOL[:JACOBIAN[:MAX_STEP]]``, atol = rtol / 100 in the states' SI units as the
reference's 1e-10 at 1e-8; JACOBIAN ``assembly`` or ``scipy``, implicit methods only;
MAX_STEP [s] the solver's largest step, none by default), one after the other in this
process, and prints per run:

- the CPU time of the run [s] (``time.process_time``, median of ``--repeat``) and its
  real-time factor (simulated s per CPU s);
- the solver's right-hand sides per simulated second, and all of them (the Jacobians'
  finite differences included), the Jacobians and LU decompositions;
- the peak guiding force of the leading wheelset (the larger of its two wheels' over the
  run) [kN] and its deviation from the reference (the first run, DOP853 at rtol 1e-8,
  atol 1e-10: the monolithic reference as it was) [%];
- the largest deviation of a recorded continuous signal from the reference over the run,
  relative to that signal's largest magnitude (and which signal), and the number of
  recorded points where a 0/1 flag (flange contact, derailment) differs.
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from railcosim.analysis.monolithic import IMPLICIT_METHODS, simulate_monolithic
from railcosim.master import load_scenario

SCENARIOS = ("y32_defect_2.1mm.toml", "y32_defect_4.6mm.toml")
#: the monolithic reference as it was (first: every other run is compared with it)
REFERENCE = "DOP853:1e-8"
RUNS = (REFERENCE, "DOP853:1e-7", "DOP853:1e-6", "DOP853:1e-5", "DOP853:1e-4", "RK45:1e-6",
        "LSODA:1e-6::5e-4", "BDF:1e-6", "BDF:1e-6:scipy", "Radau:1e-6", "Radau:1e-5")
GUIDING = ("bogie.axle1.left.guiding_force", "bogie.axle1.right.guiding_force")


def parse_run(text: str) -> tuple[str, float, str, float]:
    """``METHOD:RTOL[:JACOBIAN[:MAX_STEP]]`` -> (method, rtol, jacobian, max step [s])."""
    parts = text.split(":")
    if len(parts) not in (2, 3, 4):
        raise SystemExit(f"--runs: '{text}' is not METHOD:RTOL[:JACOBIAN[:MAX_STEP]]")
    jac = parts[2] if len(parts) > 2 and parts[2] else "assembly"
    return parts[0], float(parts[1]), jac, float(parts[3]) if len(parts) == 4 else np.inf


def solve(scenario: str, stop: float, sample: float | None, method: str, rtol: float,
          jacobian: str, max_step: float, repeat: int, out: Path) -> tuple[dict, dict]:
    """One run's figures and its recorded signals (name -> array)."""
    times, run = [], None
    for _ in range(repeat):
        sc = load_scenario(scenario)
        sc.simulation.stop_time = stop
        if sample:
            sc.simulation.step, sc.output.decimation = sample, 1
        t0 = time.process_time()
        run = simulate_monolithic(sc, out, rtol=rtol, atol=rtol * 1e-2, method=method,
                                  jacobian=jacobian, max_step=max_step)
        times.append(time.process_time() - t0)
    res = run.results
    signals = {name: np.asarray(res[name]) for name in res.names}
    cpu = statistics.median(times)
    st = run.algorithm_stats
    done = run.simulated_time
    return {"scenario": scenario, "sample_s": sample, "method": method, "rtol": rtol,
            "atol": rtol * 1e-2, "jacobian": jacobian if method in IMPLICIT_METHODS else "",
            "max_step_s": None if np.isinf(max_step) else max_step,
            "completed": run.completed, "error": run.error, "stop_reason": run.stop_reason,
            "simulated_s": done, "cpu_s": cpu, "rtf": done / cpu,
            "rhs_per_s": st["rhs_calls"] / done, "rhs_total_per_s": st["rhs_total"] / done,
            "rhs_calls": st["rhs_calls"], "rhs_total": st["rhs_total"],
            "jacobians": st["jacobians"], "lu": st["lu_decompositions"],
            "us_per_rhs_total": 1e6 * cpu / st["rhs_total"],
            "peak_guiding_N": float(np.max(np.maximum(signals[GUIDING[0]],
                                                      signals[GUIDING[1]])))}, signals


def compare(row: dict, signals: dict, ref_row: dict, ref: dict) -> None:
    """Add the deviations from the reference to ``row``."""
    row["peak_dev_pct"] = 100.0 * (row["peak_guiding_N"] / ref_row["peak_guiding_N"] - 1.0)
    n = min(len(signals["time"]), len(ref["time"]))
    worst, which, flips = 0.0, "", 0
    for name, r in ref.items():
        if name == "time":
            continue
        a, r = signals[name][:n], r[:n]
        if np.isin(r, (0.0, 1.0)).all():
            flips += int(np.count_nonzero(a != r))
            continue
        scale = float(np.max(np.abs(r)))
        dev = float(np.max(np.abs(a - r))) / scale if scale > 0 else 0.0
        if dev > worst:
            worst, which = dev, name
    row.update(max_signal_dev=worst, max_signal=which, flag_flips=flips, compared_points=n)


HEAD = (f"{'scenario':<22}{'run':<24}{'CPU s':>7}{'RTF':>7}{'rhs/s':>8}{'all/s':>8}"
        f"{'jac':>5}{'LU':>6}{'us/rhs':>7}{'peak kN':>10}{'peak dev %':>12}{'max sig dev':>12}"
        f"{'flips':>6}  worst signal")


def line(r: dict) -> str:
    run = (f"{r['method']} {r['rtol']:g}" + (f" {r['jacobian']}" if r["jacobian"] else "")
           + (f" h<{r['max_step_s']:g}" if r["max_step_s"] else ""))
    status = "" if r["completed"] else f"  FAILED: {r['error']}"
    return (f"{r['scenario'][:21]:<22}{run:<24}{r['cpu_s']:7.2f}{r['rtf']:7.3f}"
            f"{r['rhs_per_s']:8.0f}{r['rhs_total_per_s']:8.0f}{r['jacobians']:5d}{r['lu']:6d}"
            f"{r['us_per_rhs_total']:7.0f}{r['peak_guiding_N'] / 1e3:10.4f}"
            f"{r.get('peak_dev_pct', 0.0):12.5f}{r.get('max_signal_dev', 0.0):12.2e}"
            f"{r.get('flag_flips', 0):6d}  {r.get('max_signal', '')}{status}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stop", type=float, default=0.86, help="simulated time [s]")
    parser.add_argument("--scenarios", default=",".join(SCENARIOS))
    parser.add_argument("--runs", default=",".join(RUNS),
                        help=f"METHOD:RTOL[:JACOBIAN[:MAX_STEP]],... (the reference {REFERENCE} is "
                             "added first when absent)")
    parser.add_argument("--sample", type=float, default=1e-4,
                        help="communication step and recording interval [s] (0: the "
                             "scenario's own step and decimation)")
    parser.add_argument("--repeat", type=int, default=1, help="runs per CPU figure (median)")
    parser.add_argument("--json", help="write the rows to this file")
    args = parser.parse_args()
    runs = [parse_run(r) for r in args.runs.split(",")]
    if runs[0] != parse_run(REFERENCE):
        runs = [parse_run(REFERENCE)] + [r for r in runs if r != parse_run(REFERENCE)]
    rows = []
    print(HEAD, flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        for scenario in args.scenarios.split(","):
            ref_row = ref = None
            for k, (method, rtol, jac, max_step) in enumerate(runs):
                row, signals = solve(scenario, args.stop, args.sample, method, rtol, jac,
                                     max_step, args.repeat, Path(tmp) / f"run{k}")
                if ref is None:
                    ref_row, ref = row, signals
                compare(row, signals, ref_row, ref)
                rows.append(row)
                print(line(row), flush=True)
                if args.json:
                    Path(args.json).write_text(json.dumps({"stop_s": args.stop,
                                                           "rows": rows}, indent=1))


if __name__ == "__main__":
    main()
