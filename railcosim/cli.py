"""The ``railcosim`` command: build, run, validate and inspect the FMUs.

    railcosim build [--force] [NAME ...]
    railcosim run [SCENARIO] [--out DIR] [--stop-time S] [--step S] [--algorithm A]
                  [--coupling-order K] [--no-plots]
    railcosim stability [SCENARIO] [--speeds 40:90:2.5] [--component C] [--vary P=v,v]
    railcosim stability [SCENARIO] --map P=a:b:n [--map-scale log|linear] [--speeds ...]
                        [--workers N] [--scheduler ADDRESS]
    railcosim hopf [SCENARIO] [--speeds 56:80:2] [--stop-time S] [--workers N]
                   [--scheduler ADDRESS]
    railcosim curving [SCENARIO] --radius R [--cant PHI] [--speed V] [--sweep R1,R2,...]
                      [--vary PARAMETER=v1,v2,...]
    railcosim loadtransfer SCENARIO [--force F0] [--output DIR]
    railcosim validate
    railcosim info FMU|SCENARIO
    railcosim export SCENARIO --ssp FILE.ssp

``railcosim run FILE.ssp`` runs an SSP 1.0 package (``railcosim.master.ssp``).

Every error is one line on stderr, never a traceback, and the exit status says what
happened:

* 0: done;
* 1: the run failed part-way (its results up to the failure are kept, the summary says
  so), or an internal error (a bug: the line says so, ``-v`` shows its traceback);
* 2: a bad command, scenario, setting or parameter, or an output folder that cannot be
  written, refused before anything runs (an override such as ``--step 0`` is checked as
  the same value in the scenario file, ``railcosim.master.scenario.check_settings``);
* 130: interrupted by Ctrl-C ("interrupted at t = ... s; results kept in DIR" once the
  steps have begun; the CSV and the summary are written).

Progress goes to stderr: FMU builds as lines; a run's progress as a bar on a terminal,
otherwise as a line every ``PROGRESS_EVERY`` percent.  ``-v`` adds the FMUs' log messages
and the traceback of an internal error.
"""

from __future__ import annotations

import argparse
import logging
import re
import sys
import time
import traceback
from pathlib import Path

from railcosim.master import build
from railcosim.master.algorithms import ALGORITHM_NAMES
from railcosim.master.errors import CosimError, ScenarioError

#: the default scenario of ``railcosim run`` (and of the analysis commands), a packaged one
DEFAULT_SCENARIO = "y32_defect_2.1mm.toml"

#: a run's progress line on a stderr that is no terminal, every this many percent
PROGRESS_EVERY = 5

#: exit status of a run interrupted by Ctrl-C (128 + SIGINT, as a shell reports it)
EXIT_INTERRUPTED = 130

#: a negative number argparse would take for an option (``-1e-4``, ``-inf``)
_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|nan)$", re.I)


class _Parser(argparse.ArgumentParser):
    """argparse with its errors as one line on stderr and exit 2 (no usage block)."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: {message} (see {self.prog} --help)\n")


def _negative_values(argv: list[str]) -> list[str]:
    """``--step -1e-4`` as ``--step=-1e-4``: argparse takes a negative number in exponent
    form for an option, so the value would be missing and the check never see it."""
    out: list[str] = []
    for word in argv:
        if (out and out[-1].startswith("--") and "=" not in out[-1]
                and _NEGATIVE_NUMBER.match(word)):
            out[-1] = f"{out[-1]}={word}"
        else:
            out.append(word)
    return out


def finite(text: str) -> float:
    """A finite number (argparse type of the analysis commands' options; ``run``'s step and
    times are checked with the scenario's, ``railcosim.master.scenario.check_settings``)."""
    value = float(text)
    if value != value or value in (float("inf"), float("-inf")):
        raise ValueError(text)
    return value


def build_parser() -> argparse.ArgumentParser:
    """The command line of ``railcosim`` (``parse_args`` parses without running anything;
    its errors exit 2 with one line)."""
    parser = _Parser(prog="railcosim", description=__doc__.splitlines()[0])
    parser.add_argument("--fmu-dir", type=Path, default=None,
                        help="where FMUs are built and found (default: ./build/fmus)")
    parser.add_argument("-v", "--verbose", action="store_true", help="show FMU log messages")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("build", help="build the FMUs whose sources changed")
    p.add_argument("names", nargs="*", help="FMUs to build (default: all)")
    p.add_argument("--force", action="store_true", help="rebuild even if up to date")

    p = sub.add_parser("run", help="run a scenario (default: scenarios/y32_defect_2.1mm.toml)")
    p.add_argument("scenario", nargs="?", type=Path, default=None)
    p.add_argument("--out", type=Path, default=None, help="output folder")
    p.add_argument("--stop-time", type=float, default=None,
                   help="override [simulation] stop_time [s]")
    p.add_argument("--step", type=float, default=None, help="override the communication step [s]")
    p.add_argument("--algorithm", choices=ALGORITHM_NAMES, default=None)
    p.add_argument("--coupling-order", type=int, choices=[0, 1, 2], default=None)
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.add_argument("--monolithic", action="store_true",
                   help="reference run: the same models in one ODE, a scipy solver at tight "
                        "tolerances (DOP853, rtol 1e-6), no FMUs")
    p.add_argument("--method", default="DOP853",
                   choices=["DOP853", "Radau", "BDF", "LSODA", "RK45"],
                   help="scipy solver of --monolithic (default DOP853; Radau, BDF and LSODA "
                        "are the stiff ones)")
    p.add_argument("--rtol", type=float, default=None,
                   help="relative tolerance of --monolithic (default 1e-6; atol = rtol / 100 "
                        "in SI units; 1e-8 is the reference before issue 13)")

    p = sub.add_parser("stability", help="eigenvalues against speed and the linear critical "
                                         "speed of a scenario's assembled models")
    p.add_argument("scenario", nargs="?", type=Path, default=None)
    p.add_argument("--speeds", default="30:100:5",
                   help="speed grid [m/s]: start:stop:step or v1,v2,... (default 30:100:5)")
    p.add_argument("--component", default="bogie", help="component whose speed is varied")
    p.add_argument("--parameter", default="speed", help="its speed parameter")
    p.add_argument("--modes", type=int, default=4, help="least damped modes to tabulate")
    p.add_argument("--max-frequency", type=finite, default=30.0,
                   help="tabulate modes up to this frequency [Hz] (the vehicle's; default 30)")
    p.add_argument("--vary", action="append", default=[], metavar="PARAMETER=v1,v2",
                   help="also find the critical speed with this parameter of the component "
                        "set to each value (repeatable)")
    p.add_argument("--map", default=None, metavar="PARAMETER=a:b:n",
                   help="stability map: n values of PARAMETER from a to b against the speeds, "
                        "every stability boundary (PARAMETER on every component that has "
                        "it, or COMPONENT.PARAMETER); writes stability_map.csv/.json/.png")
    p.add_argument("--map-scale", choices=["log", "linear"], default=None,
                   help="spacing of the --map values (default: log when a > 0 and b/a >= "
                        "100, else linear)")
    p.add_argument("--workers", type=int, default=None,
                   help="--map: local Dask worker processes (default: one per core; 0: in "
                        "this process, no Dask)")
    p.add_argument("--scheduler", default=None,
                   help="--map: address of an existing Dask scheduler (tcp://host:8786)")
    p.add_argument("--out", type=Path, default=None, help="output folder")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plot")

    p = sub.add_parser("hopf", help="bifurcation diagram of a hunting bogie from co-simulation "
                                    "runs on Dask workers: nonlinear critical, linear critical "
                                    "and derailment speeds")
    p.add_argument("scenario", nargs="?", type=Path, default=None)
    p.add_argument("--speeds", default="56:80:2",
                   help="speed grid [m/s] of the stable branch: start:stop:step or v1,v2,...")
    p.add_argument("--unstable-speeds", default=None,
                   help="speeds [m/s] of the defect-threshold bisections (default: the grid "
                        "speeds between the end of the stable branch and the linear critical "
                        "speed)")
    p.add_argument("--stop-time", type=finite, default=5.0, help="length of every run [s]")
    p.add_argument("--window", type=finite, default=1.0,
                   help="window of the decay/cycle test at the end of each run [s]")
    p.add_argument("--speed-tolerance", type=finite, default=0.25,
                   help="bisections on speed stop at this bracket [m/s]")
    p.add_argument("--amplitude-range", default="0.5e-3,6e-3",
                   help="defect amplitudes [m] that bracket the threshold: low,high")
    p.add_argument("--amplitude-tolerance", type=finite, default=0.05e-3,
                   help="defect bisections stop at this bracket [m]")
    p.add_argument("--initial-lateral", type=finite, default=None,
                   help="large-amplitude start [m] (default 0.9 x the flange clearance)")
    p.add_argument("--workers", type=int, default=None,
                   help="local Dask worker processes (default: one per core)")
    p.add_argument("--scheduler", default=None,
                   help="address of an existing Dask scheduler (tcp://host:8786)")
    p.add_argument("--out", type=Path, default=None, help="output folder")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plot")

    p = sub.add_parser("curving", help="quasi-static curving: the steady state of the "
                                       "scenario's bogie on a constant curve")
    p.add_argument("scenario", nargs="?", type=Path, default=None)
    p.add_argument("--radius", type=finite, default=None,
                   help="curve radius [m], + curving left (default: the scenario's design)")
    p.add_argument("--cant", type=finite, default=None,
                   help="cant angle [rad], + left rail up (default: the cant of the scenario's "
                        "constant curve, 0 if it has none)")
    p.add_argument("--speed", type=finite, default=None, help="speed [m/s] (default: the "
                                                             "scenario's)")
    p.add_argument("--sweep", default=None,
                   help="radii [m] to solve in turn: start:stop:step or r1,r2,... (writes a "
                        "plot against the radius)")
    p.add_argument("--vary", default=None, metavar="PARAMETER=v1,v2,...",
                   help="sweep a bogie parameter (e.g. primary.stiffness_x, contact.conicity) "
                        "or speed at the given radius")
    p.add_argument("--component", default="bogie")
    p.add_argument("--track", default="track")
    p.add_argument("--out", type=Path, default=None, help="output folder")

    p = sub.add_parser("loadtransfer", help="axle-load transfer of a locomotive under "
                                            "traction: the assembled models' steady state, "
                                            "gallop mode and the dynamic reserve of a start, "
                                            "beside Dumitru et al.'s planar calculator")
    p.add_argument("scenario", type=Path, help="scenario with a car body and its two bogies")
    p.add_argument("--force", type=float, default=55e3,   # checked by loadtransfer_report
                   help="tractive force F0 per axle [N] (default 55000)")
    p.add_argument("--output", type=Path, default=None,
                   help="output folder (default: results/loadtransfer/<scenario stem>)")

    sub.add_parser("validate", help="fmpy validation of every built FMU")

    p = sub.add_parser("info", help="variables, units and descriptions of an FMU; for a "
                                    "scenario its components and each bogie's wheel-rail "
                                    "contact at the centred position")
    p.add_argument("fmu", help="path to an .fmu, the name of a railcosim FMU, or a scenario")

    p = sub.add_parser("export", help="write a scenario as an SSP 1.0 package: the system, "
                                      "its parameter sets and its FMUs")
    p.add_argument("scenario", type=Path)
    p.add_argument("--ssp", type=Path, required=True, help="the .ssp file to write")

    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser().parse_args(_negative_values(argv))
    logging.basicConfig(level=logging.INFO if args.verbose else logging.CRITICAL,
                        format="%(message)s", stream=sys.stderr)
    try:
        return {"build": _build, "run": _run, "stability": _stability, "hopf": _hopf,
                "curving": _curving, "loadtransfer": _loadtransfer, "validate": _validate,
                "info": _info, "export": _export}[args.command](args)
    except (CosimError, ValueError) as err:
        return _fail(args, str(err), 2)
    except OSError as err:   # a file or folder the command could not read or write
        where = f": '{err.filename}'" if err.filename else ""
        return _fail(args, f"{err.strerror or err}{where}", 2)
    except KeyboardInterrupt:
        return _fail(args, "interrupted", EXIT_INTERRUPTED)
    except Exception as err:  # noqa: BLE001 - a bug: one line, the traceback behind -v
        if args.verbose:
            traceback.print_exc()
        hint = "" if args.verbose else " (run with -v for the traceback)"
        return _fail(args, f"internal error: {type(err).__name__}: {err}{hint}", 1)


def _fail(args, message: str, status: int) -> int:
    """Print ``message`` as one line on stderr, prefixed by the command; return ``status``."""
    print(f"railcosim {args.command}: {' '.join(message.split())}", file=sys.stderr)
    return status


def _note(text: str) -> None:
    """A progress line on stderr (FMU builds, a run's progress where no bar is shown)."""
    print(text, file=sys.stderr, flush=True)


def _build(args) -> int:
    build.build(args.names or None, args.fmu_dir, args.force)
    return 0


def _run(args) -> int:
    from railcosim.analysis.contact_report import contact_summaries
    from railcosim.analysis.report import plot_signals, summarise, write_summary
    from railcosim.master.run import RunInterrupted, default_output, output_folder, simulate

    scenario = _run_scenario(args)
    s = scenario.simulation
    out_dir = output_folder(args.out or default_output(scenario))
    with _RunProgress(scenario) as progress:
        try:
            if args.monolithic:
                from railcosim.analysis.monolithic import simulate_monolithic

                tol = {} if args.rtol is None else {"rtol": args.rtol, "atol": args.rtol / 100}
                run = simulate_monolithic(scenario, out_dir, method=args.method, **tol)
            else:
                run = simulate(scenario, out_dir, fmu_dir=args.fmu_dir, progress=progress,
                               log=_note)
        except RunInterrupted as stop:
            run = stop.result
    summary = summarise(run, scenario.name)
    summary["contact"] = contact_summaries(scenario)
    write_summary(summary, out_dir / "summary.json")
    if run.interrupted:
        print(f"railcosim run: {run.stop_reason}; results kept in {out_dir}", file=sys.stderr)
        return EXIT_INTERRUPTED
    plots = [] if args.no_plots else plot_signals(run, scenario.output.plots, out_dir)
    print(f"{scenario.name}: {run.steps} steps of {s.step:g} s ({run.simulated_time:g} s "
          f"simulated) in {run.wall_time:.2f} s wall, real-time factor "
          f"{run.real_time_factor:.2f}")
    print(f"results: {run.csv_path}\nsummary: {out_dir / 'summary.json'}")
    if run.bound_parameters:
        print("bound:   " + ", ".join(f"{k} = {b['value']:.6g} {b['unit']} ({b['source']})"
                                      for k, b in run.bound_parameters.items()))
    for path in plots:
        print(f"plot:    {path}")
    if run.stop_reason:
        print(f"{scenario.name}: {run.stop_reason}")
    if not run.completed:
        print(f"railcosim run: {run.error}", file=sys.stderr)
        return 1
    return 0


#: ``railcosim run``'s overrides: [simulation] key -> option
_RUN_OVERRIDES = {"stop_time": "--stop-time", "step": "--step", "algorithm": "--algorithm",
                  "coupling_order": "--coupling-order"}


def _run_scenario(args):
    """The scenario of ``railcosim run`` with the command's overrides, checked as a run
    needs it (``Scenario.check``); a refused override is named by its option."""
    from railcosim.master.scenario import Scenario, SettingsError

    given = {key: getattr(args, key) for key in _RUN_OVERRIDES
             if getattr(args, key) is not None}
    try:
        if args.scenario is not None and args.scenario.suffix == ".ssp":
            from railcosim.master.ssp import read_ssp

            scenario = read_ssp(args.scenario, step=args.step, stop_time=args.stop_time)
        else:
            scenario = Scenario.from_file(args.scenario or DEFAULT_SCENARIO)
        for key, value in given.items():
            setattr(scenario.simulation, key, value)
        scenario.check()
    except SettingsError as err:
        named = [f"{_RUN_OVERRIDES[k]} {given[k]:g}" if isinstance(given[k], float) else
                 f"{_RUN_OVERRIDES[k]} {given[k]}" for k in err.keys if k in given]
        if named:
            raise ScenarioError(f"{', '.join(named)}: {err}") from None
        raise
    return scenario


class _RunProgress:
    """The run's progress on stderr, as a context giving the ``progress(fraction)``
    callback: a tqdm bar on a terminal, else a line every ``PROGRESS_EVERY`` percent
    (``NAME: 25 % (t = 0.75 s of 3 s, 10 s wall)``)."""

    def __init__(self, scenario):
        self.name, self.settings = scenario.name, scenario.simulation
        self.bar = None
        self.next = 0
        self.t0: float | None = None    # wall clock when the steps began

    def __enter__(self):
        if sys.stderr.isatty():
            from tqdm import tqdm

            self.bar = tqdm(total=100, unit="%", desc=self.name, file=sys.stderr,
                            bar_format="{l_bar}{bar}| {elapsed}<{remaining}")
        return self.update

    def update(self, fraction: float) -> None:
        percent = int(100 * fraction + 1e-9)   # 99.5 % done is not 100 %; 0.29 is 29 %
        if self.t0 is None:
            self.t0 = time.perf_counter()
        if self.bar is not None:
            self.bar.update(percent - self.bar.n)
        elif percent >= self.next:
            s = self.settings
            t = s.start_time + fraction * (s.stop_time - s.start_time)
            _note(f"{self.name}: {percent:3d} % (t = {t:.6g} s of {s.stop_time:g} s, "
                  f"{time.perf_counter() - self.t0:.0f} s wall)")
            self.next = (percent // PROGRESS_EVERY + 1) * PROGRESS_EVERY

    def __exit__(self, *exc) -> None:
        if self.bar is not None:
            self.bar.close()


def _stability(args) -> int:
    from railcosim.analysis import stability
    from railcosim.master.scenario import Scenario

    scenario = Scenario.from_file(args.scenario or DEFAULT_SCENARIO)
    speeds = stability.parse_range(args.speeds)
    if args.map is not None:
        return _stability_map(args, scenario, speeds)
    variations = dict(stability.parse_variation(v) for v in args.vary)
    result = stability.analyse(scenario, speeds, args.component, args.parameter, args.modes,
                               variations, max_frequency=args.max_frequency)
    out_dir = Path(args.out or Path("results") / scenario.name / "stability")
    files = stability.write(result, out_dir, scenario.name, plots=not args.no_plots)
    print(f"{scenario.name}: {len(speeds)} speeds from {speeds[0]:g} to {speeds[-1]:g} m/s")
    print(f"{'speed [m/s]':>11} {'frequency [Hz]':>14} {'damping ratio':>13}  "
          "least damped mode: body (dominant coordinate)")
    for m in result.modes:
        if m.rank == 1:
            print(f"{m.speed:11.2f} {m.frequency:14.3f} {m.damping_ratio:13.4f}  {m.body} "
                  f"({m.coordinate})")
    if result.critical_speed is None:
        print("no linear critical speed in the range")
    else:
        print(f"linear critical speed {result.critical_speed:.3f} m/s, frequency "
              f"{result.critical_frequency:.3f} Hz, wavelength "
              f"{result.critical_wavelength:.2f} m")
    for v in result.variations:
        vc = v["critical_speed_m_s"]
        text = "none in the range" if vc is None else (f"{vc:.3f} m/s at "
                                                       f"{v['frequency_Hz']:.3f} Hz")
        print(f"  {v['parameter']} = {v['value']:g}: critical speed {text}")
    for path in files:
        print(f"wrote {path}")
    return 0


def _stability_map(args, scenario, speeds) -> int:
    """``railcosim stability --map``: the stability map (``railcosim.analysis.stability_map``)."""
    from railcosim.analysis import stability_map as sm

    if args.vary:
        raise ScenarioError("--map and --vary: vary one thing at a time")
    if args.workers is not None and args.workers < 0:
        raise ScenarioError(f"--workers {args.workers}: 0 (in this process) or more")
    name, values, scale = sm.parse_map(args.map, args.map_scale)
    result = sm.stability_map(scenario, name, values, speeds, args.component, args.parameter,
                              scale=scale, workers=args.workers, scheduler=args.scheduler,
                              progress=sys.stderr.isatty())
    out_dir = Path(args.out or Path("results") / scenario.name / "stability_map")
    files = sm.write(result, out_dir, plots=not args.no_plots)
    targets = ", ".join(f"{c}.{p}" for c, p in result.targets)
    print(f"{scenario.name}: {len(values)} values of {name} ({targets}; {scale}) against "
          f"{len(speeds)} speeds from {speeds[0]:g} to {speeds[-1]:g} m/s, "
          f"{result.wall_s:.1f} s wall")
    head = f"{name} [{result.unit}]"
    print(f"{head:>24} {'first [m/s]':>12} {'second [m/s]':>12}  crossings")
    for v in values:
        c = result.column(v)
        if c is None:
            continue
        kinds = ", ".join(f"{x['speed_m_s']:.3f} m/s {x['becomes']} ({x['kind']}"
                          + (f" {x['frequency_Hz']:.2f} Hz)" if x["kind"] == "oscillatory"
                             else ")") for x in c["crossings"]) or "none"
        print(f"{v:24.6g} {c['first_critical_speed_m_s']:12.3f} "
              f"{c['second_critical_speed_m_s']:12.3f}  {kinds}")
    for f in result.failures:
        print(f"{f['value']:24.6g} failed: {' '.join(f['error'].split())}")
    removed = sorted({n for c in result.columns for n in c["removed_states"]})
    null = max((k for c in result.columns for k in c["n_null_directions"]), default=0)
    neutral = max((k for c in result.columns for k in c["n_neutral"]), default=0)
    print(f"structural zeros removed: {', '.join(removed) or 'none'}; null directions "
          f"deflated: up to {null}; neutral eigenvalues: up to {neutral}")
    for path in files:
        print(f"wrote {path}")
    return 1 if result.failures else 0


def _hopf(args) -> int:
    from railcosim.analysis import hopf
    from railcosim.master.scenario import Scenario
    from railcosim.analysis.stability import parse_range

    scenario = Scenario.from_file(args.scenario or DEFAULT_SCENARIO)
    lo_hi = parse_range(args.amplitude_range)
    if len(lo_hi) != 2:
        raise ValueError(f"--amplitude-range '{args.amplitude_range}': expected low,high [m]")
    settings = hopf.HopfSettings(
        speeds=parse_range(args.speeds),
        unstable_speeds=parse_range(args.unstable_speeds) if args.unstable_speeds else None,
        stop_time=args.stop_time, window=args.window, speed_tolerance=args.speed_tolerance,
        amplitude_range=(lo_hi[0], lo_hi[1]), amplitude_tolerance=args.amplitude_tolerance,
        initial_lateral=args.initial_lateral)
    out_dir = Path(args.out or Path("results") / scenario.name / "hopf")
    if args.fmu_dir is not None:
        import os
        os.environ["RAILCOSIM_FMU_DIR"] = str(args.fmu_dir.resolve())  # for the workers
    diagram = hopf.trace(scenario, settings, out_dir, scheduler=args.scheduler,
                         workers=args.workers, progress=sys.stderr.isatty())
    files = hopf.write(diagram, out_dir, plots=not args.no_plots)
    print(f"{scenario.name}: bifurcation diagram from {len(settings.speeds)} speeds")
    print(f"{'speed [m/s]':>11} {'outcome':>8} {'amplitude [mm]':>14} {'frequency [Hz]':>14}")
    for r in diagram.stable:
        amp = 1e3 * r["amplitude_m"] if r["outcome"] == "cycle" else float("nan")
        freq = r["frequency_Hz"] if r["outcome"] == "cycle" else float("nan")
        print(f"{r['speed_m_s']:11.2f} {r['outcome']:>8} {amp:14.2f} {freq:14.2f}")
    for u in diagram.unstable:
        if hopf.is_unstable_cycle(u):
            print(f"unstable cycle at {u['speed_m_s']:.2f} m/s: threshold defect "
                  f"{1e3 * u['threshold_low_m']:.3f}-{1e3 * u['threshold_high_m']:.3f} mm, "
                  f"amplitude {1e3 * u['unstable_amplitude_m']:.2f} mm")
        elif "threshold_high_m" in u:
            print(f"at {u['speed_m_s']:.2f} m/s defects above "
                  f"{1e3 * u['threshold_low_m']:.3f}-{1e3 * u['threshold_high_m']:.3f} mm "
                  f"{hopf.above_outcome(u).replace('derails', 'derail')}, smaller ones decay "
                  "(no unstable cycle)")
        else:
            print(f"unstable cycle at {u['speed_m_s']:.2f} m/s: {u.get('note', '')}")

    def speed(v):
        return "not found" if v is None else f"{v:.2f} m/s"
    print(f"nonlinear critical speed {speed(diagram.nonlinear_critical_speed)}, linear "
          f"critical speed {speed(diagram.linear_critical_speed)}, derailment speed "
          f"{speed(diagram.derailment_speed)}")
    for note in diagram.notes:
        print(f"note: {note}")
    for path in files:
        print(f"wrote {path}")
    return 0


def _curving(args) -> int:
    from railcosim.analysis import curving
    from railcosim.master.scenario import Scenario
    from railcosim.analysis.stability import parse_range

    scenario = Scenario.from_file(args.scenario or DEFAULT_SCENARIO)
    if args.sweep:
        radii = parse_range(args.sweep)
    elif args.radius is not None:
        radii = [args.radius]
    else:
        radii = [curving.scenario_radius(scenario, args.track)]
    if args.cant is None:
        try:
            args.cant = curving.scenario_cant(scenario, args.track)
        except ScenarioError:
            args.cant = 0.0
    if args.vary:
        if args.sweep:
            raise ValueError("--vary and --sweep: sweep one thing at a time")
        from railcosim.analysis.stability import parse_variation
        name, values = parse_variation(args.vary)
        results = []
        for v in values:
            speed, over = (v, None) if name == "speed" else (args.speed, {name: v})
            r = curving.solve(scenario, radii[0], args.cant, speed, args.component,
                              args.track, overrides=over)
            r.varied, r.value = name, v
            results.append(r)
    else:
        results = [curving.solve(scenario, r, args.cant, args.speed, args.component,
                                 args.track) for r in radii]
    out_dir = Path(args.out or Path("results") / scenario.name / "curving")
    files = curving.write(results, out_dir)
    if len(results) > 1:
        files.append(curving.plot(results, out_dir / "curving.png"))
    for r in results:
        if r.varied:
            print(f"{r.varied} = {r.value:g}:")
        print(f"R = {r.radius_m:g} m, cant {r.cant_rad:g} rad, V = {r.speed_m_s:g} m/s: "
              f"uncompensated {r.uncompensated_acceleration_m_s2:.3f} m/s2, curving "
              f"resistance {r.curving_resistance_N:.0f} N, kinematic line "
              f"{1e3 * r.kinematic_lateral_m:.2f} mm{'' if r.converged else ', NOT CONVERGED'}")
        print(f"  {'axle':>4} {'y [mm]':>8} {'attack [mrad]':>13} {'Y left [kN]':>11} "
              f"{'Y right [kN]':>12} {'flange [kN]':>11} {'Y/Q max':>7} {'/Nadal':>6} "
              f"{'sum Y [kN]':>10} {'Prud.':>6}")
        for w in r.wheelsets:
            flange = max(w.left["flange_normal_force"], w.right["flange_normal_force"])
            yq = max(w.left["y_over_q"], w.right["y_over_q"])
            nadal = max(w.left["nadal_ratio"], w.right["nadal_ratio"])
            print(f"  {w.axle:>4} {1e3 * w.lateral_m:8.3f} {1e3 * w.angle_of_attack_rad:13.3f} "
                  f"{w.left['guiding_force'] / 1e3:11.2f} {w.right['guiding_force'] / 1e3:12.2f}"
                  f" {flange / 1e3:11.2f} {yq:7.3f} {nadal:6.3f} {w.sum_guiding_N / 1e3:10.2f}"
                  f" {w.prudhomme_limit_N / 1e3:6.1f}")
    for path in files:
        print(f"wrote {path}")
    return 0 if all(r.converged for r in results) else 1


def _loadtransfer(args) -> int:
    from railcosim.analysis import loadtransfer_report

    return loadtransfer_report.command(args.scenario, args.force, args.output)


def _validate(args) -> int:
    from fmpy.validation import validate_fmu

    from railcosim.master.run import resolve_fmu
    from railcosim.master.scenario import ComponentSpec

    dest = args.fmu_dir or build.default_dest()
    _note(f"railcosim validate: first building the FMUs missing or out of date in {dest}")
    paths = [resolve_fmu(ComponentSpec(name, name), Path.cwd(), args.fmu_dir, log=_note)
             for name in build.PRODUCT_FMUS]
    bad = 0
    for path in paths:
        problems = validate_fmu(str(path))
        print(f"{path}: {'valid' if not problems else f'{len(problems)} problem(s)'}")
        for msg in problems:
            print(f"  {msg}")
        bad += bool(problems)
    return 1 if bad else 0


def _info(args) -> int:
    from railcosim.analysis.contact_report import bogie_contact, contact_summaries, describe
    from railcosim.master.component import description_for
    from railcosim.master.run import resolve_fmu
    from railcosim.master.scenario import ComponentSpec, Scenario, find_scenario

    known = {**build.PRODUCT_FMUS, **build.TEST_FMUS}
    if args.fmu not in known and not args.fmu.endswith(".fmu"):
        scenario = Scenario.from_file(find_scenario(args.fmu))
        print(f"{scenario.name}:")
        for comp in scenario.components:
            print(f"  {comp.name}: {comp.fmu}")
        for name, summary in contact_summaries(scenario).items():
            print(f"\n{name}: wheel-rail contact at the centred position")
            for line in describe(summary):
                print(f"  {line}")
        return 0
    path = resolve_fmu(ComponentSpec("info", args.fmu), Path.cwd(), args.fmu_dir)
    d = description_for(path)
    md = d.model_description
    print(f"{md.modelName}: {md.description or ''}\n{path}\n")
    print(f"{'causality':<10} {'type':<8} {'unit':<10} {'start':<12} name: description")
    for v in md.modelVariables:
        unit = v.unit or ""
        start = "" if v.start is None else str(v.start)
        print(f"{v.causality:<10} {v.type:<8} {unit:<10} {start:<12} {v.name}: {v.description}")
    if md.modelName in known:
        summary = bogie_contact(md.modelName)
        if summary is not None:
            print("\nwheel-rail contact at the centred position, default parameters:")
            for line in describe(summary):
                print(f"  {line}")
    return 0


def _export(args) -> int:
    from railcosim.master.scenario import Scenario
    from railcosim.master.ssp import export_ssp

    scenario = Scenario.from_file(args.scenario)
    path = export_ssp(scenario, args.ssp, fmu_dir=args.fmu_dir)
    print(f"{scenario.name}: wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
