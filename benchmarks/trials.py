"""Trials per communication step of the implicit interface solve (issue 13, item 3).

    python benchmarks/trials.py [--stop 0.6] [--repeat 1] [--variants old,default]
                                [--cases y32_defect_2.1mm,y32_defect_4.6mm]
                                [--fmu-dir DIR] [--json out.json] [--reference-only]

Runs the first ``--stop`` s of the default scenario (``scenarios/y32_defect_2.1mm.toml``,
the Y32 bogie on the elastic track over the 2.1 mm defect at 66.22 m/s, on the tread) and
of its 4.6 mm twin (flange contact from about 0.34 s) with each variant of
``railcosim.master.implicit.ImplicitInterface`` (``VARIANTS``: its keyword arguments, but
for ``step`` and ``order``, which set the scenario's communication step and stepping
order) and prints per case and variant:

- trials (doSteps per FMU) per communication step: mean, median and histogram;
- the finite-difference Jacobian builds and the trials they cost;
- the predictor's error: the largest |accepted - predicted| lagged input of a step in
  interface tolerances (``ImplicitInterface.predictor_errors``), median, 90th percentile
  and the share of steps within one tolerance;
- the peak guiding force of the leading wheelset at the communication points [kN] and its
  difference to the monolithic reference (``railcosim.analysis.monolithic``, DOP853 at
  rtol 1e-8, atol 1e-10, sampled every ``REFERENCE_SAMPLE`` = 5e-5 s, a divisor of every
  variant's step; computed once per case and stop time and kept in ``--out``), and the
  largest difference of the leading wheelset's lateral displacement to the reference's,
  relative to the reference's largest value;
- the CPU time of the run [s] (``time.process_time``, median of ``--repeat``, variants
  run alternately);
- the mean trials per step by phase (``PHASES``: before the defect, on the tread, flange
  contact of the 4.6 mm case, its limit cycle after 0.6 s), and the largest and RMS
  differences of the guiding force [N] and lateral displacement [m] histories to the
  reference's.

Measured with the default of issue 13's end (H = 0.25 ms, the track first, the
autoregressive predictor; ``--variants "previous,previous track first,0.5 ms,polynomial,
default"`` on 0.6 s, ``--stop 3 --variants previous,polynomial,default``): trials per step
from the default of before (``previous``: 0.5 ms, the bogie first, the quadratic
predictor) 1.954 -> 1.759 (the track first) -> 1.538 (the autoregressive predictor) on 0.6 s
of the 2.1 mm case, 2.529 -> 2.085 -> 1.907 on the 4.6 mm one; at 0.25 ms 1.253
(``polynomial``) and **1.065** (``default``), 1.532 and **1.328**; over 3 s 1.954 / 1.136 /
**1.013** and 3.201 / 1.752 / **1.440** (previous / polynomial / default; Jacobian builds
1 / 1 / 1 and 93 / 1 / 1).  Peak guiding force +0.030 % -> +0.023 % and -0.292 % ->
-0.261 %; RMS differences over 3 s of the 4.6 mm case 3164 -> 1586 N (guiding force) and
1.79e-4 -> 4.37e-5 m (lateral): the step, not the order or the predictor (equal within
0.3 % at each step).  CPU of 3 s of the 2.1 mm case 3.03 / 2.74 / 2.35 s (one run each,
two benchmarks on the 2 cores).

The figures below were measured before (H = 0.5 ms, the bogie first) and against the
reference sampled at the communication points (0.5 ms), rtol 1e-8.

Measured with the effect criterion (the default since ba7045f; ``--variants
old,residual,default --repeat 3``, 0.6 s): trials per step 3.04 / 2.35 / 1.95 on the
2.1 mm case (by phase 0-0.1-0.35-0.6 s: 1.11 / 1.11 / 1.11, 3.13 / 2.35 / 1.97,
3.72 / 2.86 / 2.28), 4.21 / 3.31 / 2.53 on the 4.6 mm case (1.11 / 1.11 / 1.11,
3.77 / 2.79 / 2.24, 5.89 / 4.71 / 3.38); CPU 0.97 / 0.76 / 0.68 s and 1.29 / 1.08 / 0.93 s;
peak guiding force +0.034 / +0.034 / +0.030 % and +0.202 % for all three; RMS guiding
force difference 65.08 / 65.08 / 65.07 N and 1524.67 / 1524.67 / 1524.74 N, RMS lateral
2.927e-6 / 2.927e-6 / 2.920e-6 m and 1.292e-5 m for all three.  3 s of the 4.6 mm case
(``--stop 3 --variants residual,default``): 4.48 / 3.17 trials per step (0.6-3 s: 4.77 /
3.33), RMS guiding force 3161.3 / 3164.4 N, RMS lateral 1.791e-4 / 1.788e-4 m, peak
+0.202 % both, CPU 18.4 / 9.7 s (one run each).  Looser effect tolerances save little and
cost accuracy (0.6 s, 4.6 mm case, effect_rtol 1e-3 / 1e-2 / 3e-2: 2.29 / 2.12 / 2.07
trials per step, peak +0.22 / +0.44 / +3.3 %).

Measured before the effect criterion (0.6 s, FMUs of 90c7e1c, a busy 2-core machine;
``--variants old,default,"default rtol 1e-5"``, default then what ``residual`` is now):
trials per step 3.04 / 2.35 / 2.15 on the 2.1 mm case and 4.21 / 3.31 / 2.95 on the
4.6 mm case; Jacobian builds 9 / 2 / 1 and 41 / 12 / 11; peak guiding force
+0.034 % and +0.202 % against the monolithic reference and lateral error 1.65e-3 and
3.97e-3 for all three.  By phase of the 4.6 mm case (default): 1.46 trials per step before
the defect, 2.83 on the tread, 5.32 in deep flange contact (0.40-0.50 s), where a Jacobian
built afresh by finite differences at every step still needs 3.76 trials besides the build:
the residual is far from linear over the predictor's miss, not merely a stale Jacobian.
"""

from __future__ import annotations

import argparse
import functools
import json
import statistics
import time
from pathlib import Path

import numpy as np

from railcosim.analysis.monolithic import simulate_monolithic
from railcosim.master import load_scenario
from railcosim.master.execution import Execution
from railcosim.master.implicit import ImplicitInterface
from railcosim.master.observers import Recording, StopConditions, recorded_signals
from railcosim.master.recorder import Results
from railcosim.master.run import load_system

ROOT = Path(__file__).resolve().parent.parent
CASES = ("y32_defect_2.1mm", "y32_defect_4.6mm")
GUIDING = ["bogie.axle1.left.guiding_force", "bogie.axle1.right.guiding_force"]
LATERAL = "bogie.axle1.wheelset.lateral"

#: ImplicitInterface keyword arguments of the solve before issue 13's item 3: linear
#: predictor, every column by finite differences, a rebuild on every stall, Broyden unscaled
OLD = {"predictor": "polynomial", "predictor_order": 1, "skip_exogenous": False,
       "broyden_first": False, "scaled_broyden": False, "criterion": "residual"}
#: a variant's keys that set the scenario's [simulation] instead of ImplicitInterface's
#: arguments: the communication step [s] and the stepping order
SIMULATION_KEYS = ("step", "order")
BOGIE_FIRST = ["bogie", "track"]
#: the default of before the stepping order and the predictor (session 8): H = 0.5 ms, the
#: bogie first, the quadratic predictor
PREVIOUS = {"step": 5e-4, "order": BOGIE_FIRST, "predictor": "polynomial"}
#: the variants: the solve's options one by one from OLD (at the scenario's step and order),
#: then the step, the stepping order and the predictor
VARIANTS = {
    "old": OLD,
    "quadratic": {**OLD, "predictor_order": 2},
    "+skip": {**OLD, "predictor_order": 2, "skip_exogenous": True},
    "+scaled broyden": {**OLD, "predictor_order": 2, "skip_exogenous": True,
                        "scaled_broyden": True},
    "residual": {"criterion": "residual"},      # + broyden_first: the default of 69c5730
    "residual cubic": {"criterion": "residual", "predictor_order": 3},
    "correction": {"criterion": "correction"},
    "residual rtol 1e-5": {"criterion": "residual", "rtol": 1e-5},
    "residual rtol 1e-4": {"criterion": "residual", "rtol": 1e-4},
    "default": {},                              # + the effect criterion, effect_rtol 1e-4
    "effect 1e-6": {"effect_rtol": 1e-6},
    "effect 1e-5": {"effect_rtol": 1e-5},
    "effect 1e-3": {"effect_rtol": 1e-3},
    "effect 1e-2": {"effect_rtol": 1e-2},
    "effect 3e-2": {"effect_rtol": 3e-2},
    "effect 1e-3 linear": {"effect_rtol": 1e-3, "predictor_order": 1},
    "effect 1e-3 cubic": {"effect_rtol": 1e-3, "predictor_order": 3},
    "previous": PREVIOUS,
    "previous track first": {**PREVIOUS, "order": ["track", "bogie"]},
    "0.5 ms": {"step": 5e-4},
    "bogie first": {"order": BOGIE_FIRST},
    "bogie first polynomial": {"order": BOGIE_FIRST, "predictor": "polynomial"},
    "polynomial": {"predictor": "polynomial"},
    "ar unclipped": {"ar_clip": 999.0},
    "ar order 8": {"ar_order": 8, "ar_window": 24},
}
#: phases of the runs [s]: before the defect, the defect on the tread (2.1 mm: all of it),
#: flange contact of the 4.6 mm case, its limit cycle after the defect
PHASES = ((0.0, 0.1), (0.1, 0.35), (0.35, 0.6), (0.6, float("inf")))


#: a folder of prebuilt FMUs to run instead of building them from the working tree
#: (``--fmu-dir``: FMUs built from a commit while the models are being edited)
FMU_DIR: Path | None = None


def scenario(case: str, stop: float, simulation: dict | None = None):
    """The case over ``stop`` [s] recording the guiding forces and the lateral displacement
    at every step; ``simulation``: [simulation] settings to change (SIMULATION_KEYS)."""
    sc = load_scenario(ROOT / "scenarios" / f"{case}.toml")
    for key, value in (simulation or {}).items():
        setattr(sc.simulation, key, value)
    if FMU_DIR is not None:
        for comp in sc.components:
            comp.fmu = str(FMU_DIR / f"{comp.fmu}.fmu")
    sc.simulation.stop_time = stop
    sc.output.signals = GUIDING + [LATERAL]
    sc.output.decimation = 1
    return sc


def peak(results: Results) -> float:
    """Peak guiding force of the leading wheelset at the recorded points [N]."""
    return float(np.max(guiding(results)))


#: [s] the monolithic reference records this often (a divisor of every variant's step, so
#: that the history differences compare at the reference's own instants, not between them)
REFERENCE_SAMPLE = 5e-5
#: the reference's DOP853 tolerances (relative [1]; absolute, in the states' SI units)
REFERENCE_RTOL, REFERENCE_ATOL = 1e-8, 1e-10


def reference(case: str, stop: float, out: Path) -> Results:
    """The monolithic reference's results (DOP853 at REFERENCE_RTOL, sampled every
    REFERENCE_SAMPLE), computed once into ``out``."""
    folder = out / f"mono_{case}_{stop:g}_{REFERENCE_SAMPLE:g}"
    if not (folder / "results.csv").is_file():
        run = simulate_monolithic(scenario(case, stop, {"step": REFERENCE_SAMPLE}), folder,
                                  rtol=REFERENCE_RTOL, atol=REFERENCE_ATOL)
        if not run.completed:
            raise RuntimeError(f"monolithic {case}: {run.error or run.stop_reason}")
    return Results.from_csv(folder / "results.csv")


def lateral_error(results: Results, ref: Results) -> float:
    """Largest difference of the leading wheelset's lateral displacement to the
    reference's, relative to the reference's largest value [1] (as in docs/coupling.md)."""
    y_ref = np.interp(results.time, ref.time, ref[LATERAL])
    return float(np.max(np.abs(results[LATERAL] - y_ref)) / np.max(np.abs(ref[LATERAL])))


def history_errors(results: Results, ref: Results) -> dict:
    """Largest and RMS differences of the time histories to the reference's, at the
    recorded points: the leading wheelset's guiding force (the larger of its two wheels')
    [N] and its lateral displacement [m]."""
    out = {}
    for key, a, b in (("guiding_N", guiding(results), guiding(ref)),
                      ("lateral_m", results[LATERAL], ref[LATERAL])):
        d = a - np.interp(results.time, ref.time, b)
        out[f"{key}_max"] = float(np.max(np.abs(d)))
        out[f"{key}_rms"] = float(np.sqrt(np.mean(d ** 2)))
    return out


def guiding(results: Results) -> np.ndarray:
    """The leading wheelset's guiding force, the larger of its two wheels' [N]."""
    return np.maximum(results[GUIDING[0]], results[GUIDING[1]])


def run_variant(case: str, stop: float, options: dict, out: Path,
                ref: Results | None = None) -> dict:
    """One co-simulation with ``ImplicitInterface(**options)`` (the SIMULATION_KEYS among
    them set the scenario instead); its counts and peak."""
    simulation = {k: v for k, v in options.items() if k in SIMULATION_KEYS}
    options = {k: v for k, v in options.items() if k not in SIMULATION_KEYS}
    sc = scenario(case, stop, simulation)
    settings = sc.simulation
    system = load_system(sc)
    execution = Execution(system, settings)
    execution.algorithm_class = functools.partial(ImplicitInterface, **options)
    out.mkdir(parents=True, exist_ok=True)
    recording = Recording(out / "results.csv", system,
                          recorded_signals(system, sc.output.signals), sc.output.decimation)
    cpu0 = time.process_time()
    execution.run([recording, StopConditions(settings.stop_when, system)])
    cpu = time.process_time() - cpu0
    if not execution.completed or execution.stop_reason:
        raise RuntimeError(f"{case} {options}: {execution.error or execution.stop_reason}")
    alg = execution.algorithm
    trials = np.array(alg.step_trials)
    times = np.array(alg.step_times)
    errors = np.array(alg.predictor_errors)
    phases = {f"{a:g}-{min(b, stop):g}": float(trials[(times >= a) & (times < b)].mean())
              for a, b in PHASES if a < stop}
    res = Results.from_csv(recording.path)
    return {"cpu_s": cpu, "step_s": settings.step, "order": list(settings.order or []),
            "trials_per_step": float(trials.mean()),
            "median_trials": float(np.median(trials)),
            "histogram": {int(k): int(v) for k, v in zip(*np.unique(trials,
                                                                   return_counts=True))},
            **alg.stats(),
            "predictor_error_median": float(np.median(errors)),
            "predictor_error_p90": float(np.percentile(errors, 90)),
            "predictor_within_tol": float(np.mean(errors <= 1.0)),
            "phase_trials_per_step": phases,
            "peak_N": peak(res),
            "lateral_error": lateral_error(res, ref) if ref is not None else float("nan"),
            **(history_errors(res, ref) if ref is not None else {})}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stop", type=float, default=0.6, help="simulated time [s]")
    parser.add_argument("--repeat", type=int, default=1, help="runs per variant (CPU median)")
    parser.add_argument("--variants", default="previous,polynomial,default",
                        help=f"comma-separated, of {', '.join(VARIANTS)}")
    parser.add_argument("--cases", default=",".join(CASES))
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "trials")
    parser.add_argument("--json", type=Path, help="write the table here")
    parser.add_argument("--fmu-dir", type=Path,
                        help="run the FMUs of this folder (e.g. built from another commit)")
    parser.add_argument("--reference-only", action="store_true",
                        help="only compute (or show) the monolithic references")
    args = parser.parse_args()
    global FMU_DIR
    FMU_DIR = args.fmu_dir
    variants = args.variants.split(",")
    for v in variants:
        if v not in VARIANTS:
            parser.error(f"--variants: '{v}' is not one of {', '.join(VARIANTS)}")
    table = []
    for case in args.cases.split(","):
        ref_results = reference(case, args.stop, args.out)
        ref = peak(ref_results)
        if args.reference_only:
            print(f"{case}: monolithic peak guiding force {ref / 1e3:.3f} kN")
            continue
        runs: dict[str, list[dict]] = {v: [] for v in variants}
        for _ in range(args.repeat):               # variants alternately (a noisy machine)
            for v in variants:
                runs[v].append(run_variant(case, args.stop, VARIANTS[v],
                                           args.out / f"{case}_{args.stop:g}_{v}", ref_results))
        print(f"\n{case}, 0-{args.stop:g} s; monolithic peak guiding force "
              f"{ref / 1e3:.3f} kN")
        print(f"{'variant':<18} {'trials/step':>11} {'median':>6} {'jac builds':>10} "
              f"{'jac trials':>10} {'pred err med':>12} {'p90':>8} {'<=1 tol':>7} "
              f"{'peak [kN]':>9} {'vs mono':>8} {'lat err':>8} {'CPU [s]':>7}  "
              "histogram (trials: steps)")
        for v in variants:
            r = dict(runs[v][-1])
            r["cpu_s"] = statistics.median(x["cpu_s"] for x in runs[v])
            r["peak_vs_monolithic_percent"] = 100 * (r["peak_N"] / ref - 1)
            hist = " ".join(f"{k}:{n}" for k, n in sorted(r["histogram"].items()))
            print(f"{v:<18} {r['trials_per_step']:11.3f} {r['median_trials']:6.1f} "
                  f"{r['jacobian_builds']:10d} {r['jacobian_trials']:10d} "
                  f"{r['predictor_error_median']:12.3g} {r['predictor_error_p90']:8.3g} "
                  f"{100 * r['predictor_within_tol']:6.1f}% {r['peak_N'] / 1e3:9.3f} "
                  f"{r['peak_vs_monolithic_percent']:+7.3f}% {r['lateral_error']:8.2e} "
                  f"{r['cpu_s']:7.2f}  {hist}")
        print(f"{'variant':<18} trials/step by phase [s]; guiding force vs mono max / RMS "
              "[N]; lateral vs mono max / RMS [m]")
        for v in variants:
            r = runs[v][-1]
            ph = " ".join(f"{k}: {x:.2f}" for k, x in r["phase_trials_per_step"].items())
            print(f"{v:<18} {ph};  {r['guiding_N_max']:.1f} / {r['guiding_N_rms']:.2f};  "
                  f"{r['lateral_m_max']:.3e} / {r['lateral_m_rms']:.3e}")
            table.append({"case": case, "variant": v, "options": VARIANTS[v],
                          "stop_s": args.stop, "reference_peak_N": ref, **r})
    if args.json:
        args.json.write_text(json.dumps(table, indent=1))


if __name__ == "__main__":
    main()
