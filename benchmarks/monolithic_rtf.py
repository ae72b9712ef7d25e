"""CPU cost of the monolithic reference: real-time factor, right-hand side, set-up, Jacobian.

    python benchmarks/monolithic_rtf.py [--stop 0.3] [--repeat 3] [--json out.json]
        [--method M --rtol R --atol A]
    python benchmarks/monolithic_rtf.py --compare before.json after.json

Runs ``railcosim.analysis.monolithic.simulate_monolithic`` (what ``railcosim run
--monolithic`` runs; ``--method``, ``--rtol``, ``--atol`` given to it when set, else its
defaults) on the default scenario (``railcosim.cli.DEFAULT_SCENARIO``, the Y32 bogie on the
elastic track over the 2.1 mm defect at 66.22 m/s) from 0 to ``--stop`` s and prints, as
the median of ``--repeat`` runs in this one process (CPU time, ``time.process_time``):

- the whole run's CPU time [s] and its real-time factor, simulated seconds per CPU second;
- the right-hand sides per simulated second;
- the CPU time per right-hand side [us], split into the time in ``scipy.integrate.solve_ivp``
  (the right-hand sides and DOP853's own work) and after it (the recording), and, from one
  more run with the models' methods timed, its split into the models' derivatives, their
  outputs (per model, with the calls per right-hand side; the recording's calls counted
  in) and the rest: the assembly's own work, the solver's and the recording's;
- the set-up (``Assembly.from_scenario``, the models' instantiation) [s] and one
  finite-difference Jacobian (``Assembly.jacobian``, 2 right-hand sides per state) [s], on
  the default scenario and on ``scenarios/messouci_fig4.toml`` (the Messouci coach on two
  bogies).

Only the public API is used, so that the same script measures an older checkout (run it
with that checkout's interpreter, write ``--json``, then ``--compare`` the two files).

Measured (``--stop 3 --repeat 3``, this checkout and 233cef1 alternately, CPU, 2 shared
cores): 233cef1 (before issue 13's item 5 was finished) 1.89-2.16 s, real-time factor
1.39-1.58, 38-43 us per right-hand side, the bogie's outputs 2.18 calls per right-hand
side; now 1.40-1.48 s on a quiet machine, real-time factor 2.03-2.15 (1.60-1.80 s, 1.66-1.88
with the other core busy), 28-30 us, the bogie's outputs 1.06 calls and its speed and
position alone (``selected``) 1.12; the same 49625 right-hand sides (16542 per simulated
s) and the same results.  The split of the 28 us (``analysis/monolithic.py``): the models'
calls 12.6, the assembly's own work 4, scipy's DOP853 about 8, the recording about 3.  The
timed run's split adds about 1 us per timed call (two ``process_time`` calls).

At the default of session 9 (H = 0.25 ms: twice the communication points, at each of which
the bogie's sliding mean of Y/Q advances, ~15 us each), alternately with 11816fc (its own
benchmark and 0.5 ms scenario): real-time factor 1.89 / 2.16 against 1.87 / 1.97, after the
right-hand side asked the bogie only for the wheel forces the track reads, from its rates
alone and with its derivatives from the same evaluation (``Model.selected_outputs``,
``Model.outputs_and_derivatives``), and the solver stepped in the run's own loop; in other
rounds of the same hour 1.78-1.90 (the machine's speed varies by 10-30 %).  The split
"in solve_ivp" is now the solver's own clock (``algorithm_stats["solver_cpu_s"]``).
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

from railcosim.analysis.monolithic import Assembly, simulate_monolithic
from railcosim.cli import DEFAULT_SCENARIO
from railcosim.fmus.common.model import Model
from railcosim.master import load_scenario

MESSOUCI = "messouci_fig4.toml"


def _cpu(fn, repeat: int) -> tuple[float, object]:
    """Median CPU time [s] of ``repeat`` calls of ``fn`` and the last call's result."""
    times, out = [], None
    for _ in range(repeat):
        t0 = time.process_time()
        out = fn()
        times.append(time.process_time() - t0)
    return statistics.median(times), out


class _Timed:
    """Wraps the ``derivatives``, ``outputs`` and ``selected_outputs`` (a checkout that has
    it: some outputs alone) of the given model classes with CPU timers (class attributes,
    restored by :meth:`restore`), summed over all and per class; ``selected_outputs``
    counts with the outputs (a call of it that falls back to ``outputs`` counts once)."""

    def __init__(self, classes):
        self.spent = {"derivatives": 0.0, "outputs": 0.0}
        self.calls = {"derivatives": 0, "outputs": 0}
        self.per_class: dict = {}
        self._saved = []
        self._depth = 0
        for cls in set(classes):
            for name, kind in (("derivatives", "derivatives"), ("outputs", "outputs"),
                               ("selected_outputs", "outputs")):
                original = getattr(cls, name, None)
                # the base class's selected_outputs (every output, then the choice) left
                # alone: the assembly asks only a model that has its own
                if original is None or (name == "selected_outputs"
                                        and original is getattr(Model, name, None)):
                    continue
                self._saved.append((cls, name, cls.__dict__.get(name)))
                label = f"{cls.__name__}.{name.replace('selected_outputs', 'selected')}"
                setattr(cls, name, self._wrap(label, kind, original))

    def _wrap(self, label, kind, original):
        self.per_class[label] = [0.0, 0]

        def timed(model, *args):
            if self._depth:      # called by another timed method of a model: counted there
                return original(model, *args)
            self._depth += 1
            t0 = time.process_time()
            try:
                return original(model, *args)
            finally:
                dt = time.process_time() - t0
                self._depth -= 1
                self.spent[kind] += dt
                self.calls[kind] += 1
                self.per_class[label][0] += dt
                self.per_class[label][1] += 1
        return timed

    def restore(self) -> None:
        for cls, name, value in self._saved:
            if value is None:
                delattr(cls, name)
            else:
                setattr(cls, name, value)


class _SolveTimer:
    """Times every ``scipy.integrate.solve_ivp`` call (CPU) while active: the module
    attribute replaced, which ``simulate_monolithic`` imports when it runs; what a run
    spends after it is the recording (the outputs at the communication points, the
    discrete states, the file)."""

    def __init__(self):
        import scipy.integrate
        self._module, self._original = scipy.integrate, scipy.integrate.solve_ivp
        self.spent: list[float] = []

    def __enter__(self):
        original = self._original

        def timed(*args, **kwargs):
            t0 = time.process_time()
            try:
                return original(*args, **kwargs)
            finally:
                self.spent.append(time.process_time() - t0)
        self._module.solve_ivp = timed
        return self

    def __exit__(self, *exc):
        self._module.solve_ivp = self._original


def _classes(scenario) -> list[type]:
    return [type(m) for m in Assembly.from_scenario(scenario).models]


def run_case(stop: float, repeat: int, options: dict | None = None) -> dict:
    options = options or {}
    out: dict = {"stop": stop, "repeat": repeat, "options": options}
    with tempfile.TemporaryDirectory() as tmp:
        def scenario():
            sc = load_scenario(DEFAULT_SCENARIO)
            sc.simulation.stop_time = stop
            return sc

        def run():
            return simulate_monolithic(scenario(), Path(tmp) / "run", **options)

        with _SolveTimer() as solves:
            cpu, result = _cpu(run, repeat)
        # every right-hand side, those of the implicit methods' Jacobians included
        stats = result.algorithm_stats
        n_rhs = stats.get("rhs_total", stats["rhs_calls"])
        out.update(run_cpu=cpu, rtf=stop / cpu, rhs_calls=n_rhs, rhs_per_s=n_rhs / stop,
                   us_per_rhs=1e6 * cpu / n_rhs)
        # the solver's own share: its steps and dense output as simulate_monolithic clocks
        # them where it steps the solver itself (it streams every step's points), else
        # solve_ivp's calls (an older checkout)
        solve = stats.get("solver_cpu_s")
        if solve is None and len(solves.spent) == repeat:
            solve = statistics.median(solves.spent)
        if solve is not None:
            out.update(us_solve=1e6 * solve / n_rhs, us_after_solve=1e6 * (cpu - solve) / n_rhs)
        timer = _Timed(_classes(scenario()))
        try:
            t0 = time.process_time()
            timed = simulate_monolithic(scenario(), Path(tmp) / "timed", **options)
            total = time.process_time() - t0
        finally:
            timer.restore()
        # the recording after the solve evaluates outputs too: per right-hand side, both
        # counted over the solver's calls
        n = timed.algorithm_stats.get("rhs_total", timed.algorithm_stats["rhs_calls"])
        out["per_model"] = {label: {"us_per_rhs": 1e6 * spent / n, "calls_per_rhs": calls / n}
                            for label, (spent, calls) in sorted(timer.per_class.items())}
        out.update(us_derivatives=1e6 * timer.spent["derivatives"] / n,
                   us_outputs=1e6 * timer.spent["outputs"] / n,
                   outputs_calls_per_rhs=timer.calls["outputs"] / n,
                   derivatives_calls_per_rhs=timer.calls["derivatives"] / n,
                   us_timed_total=1e6 * total / n)
    for key, name in (("default", DEFAULT_SCENARIO), ("messouci_fig4", MESSOUCI)):
        sc = load_scenario(name)
        setup, asm = _cpu(lambda sc=sc: Assembly.from_scenario(sc), repeat)
        jac, _ = _cpu(asm.jacobian, repeat)
        out[key] = {"setup_cpu": setup, "jacobian_cpu": jac, "n_states": asm.n_states}
    return out


ROWS = (
    ("run CPU time [s]", lambda r: r["run_cpu"], "{:.2f}"),
    ("real-time factor (CPU) [1]", lambda r: r["rtf"], "{:.4f}"),
    ("right-hand sides", lambda r: r["rhs_calls"], "{:d}"),
    ("right-hand sides per simulated s", lambda r: r["rhs_per_s"], "{:.0f}"),
    ("CPU per right-hand side [us]", lambda r: r["us_per_rhs"], "{:.1f}"),
    ("  in solve_ivp (the rhs and DOP853) [us]", lambda r: r.get("us_solve"), "{:.1f}"),
    ("  after it (the recording) [us]", lambda r: r.get("us_after_solve"), "{:.1f}"),
    ("  models' derivatives [us]", lambda r: r["us_derivatives"], "{:.0f}"),
    ("  models' outputs [us]", lambda r: r["us_outputs"], "{:.0f}"),
    ("  outputs calls per rhs", lambda r: r["outputs_calls_per_rhs"], "{:.2f}"),
    ("  the rest [us] (assembly, solver, recording)",
     lambda r: r["us_timed_total"] - r["us_derivatives"] - r["us_outputs"], "{:.0f}"),
    ("default: set-up [s]", lambda r: r["default"]["setup_cpu"], "{:.3f}"),
    ("default: one Jacobian [s]", lambda r: r["default"]["jacobian_cpu"], "{:.3f}"),
    ("messouci_fig4: set-up [s]", lambda r: r["messouci_fig4"]["setup_cpu"], "{:.3f}"),
    ("messouci_fig4: one Jacobian [s]", lambda r: r["messouci_fig4"]["jacobian_cpu"], "{:.3f}"),
)


def table(columns: list[tuple[str, dict]]) -> str:
    head = f"{'':46}" + "".join(f"{name:>12}" for name, _ in columns)
    lines = [head]
    for label, get, fmt in ROWS:
        lines.append(f"{label:46}" + "".join(
            f"{'-' if get(r) is None else fmt.format(get(r)):>12}" for _, r in columns))
    labels = sorted({k for _, r in columns for k in r.get("per_model", {})})
    for label in labels:
        cells = [r.get("per_model", {}).get(label) for _, r in columns]
        lines.append(f"{'  ' + label + ' [us] (calls/rhs)':46}" + "".join(
            f"{'-':>12}" if c is None else f"{c['us_per_rhs']:>6.0f} ({c['calls_per_rhs']:.2f})"
            .rjust(12) for c in cells))
    if len(columns) == 2:
        (_, a), (_, b) = columns
        lines.append(f"{'speed-up of the run (CPU) [1]':46}{'':12}"
                     f"{a['run_cpu'] / b['run_cpu']:>12.2f}")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stop", type=float, default=0.3, help="simulated time [s]")
    parser.add_argument("--repeat", type=int, default=3, help="runs per figure (median)")
    parser.add_argument("--json", help="write the figures to this file")
    parser.add_argument("--method", help="the solver (default: simulate_monolithic's)")
    parser.add_argument("--rtol", type=float, help="its relative tolerance [1]")
    parser.add_argument("--atol", type=float, help="its absolute tolerance (SI units)")
    parser.add_argument("--compare", nargs=2, metavar=("BEFORE", "AFTER"),
                        help="print two --json files side by side and exit")
    args = parser.parse_args()
    if args.compare:
        cols = [(Path(p).stem, json.loads(Path(p).read_text())) for p in args.compare]
        print(table(cols))
        return
    options = {k: v for k, v in (("method", args.method), ("rtol", args.rtol),
                                 ("atol", args.atol)) if v is not None}
    result = run_case(args.stop, args.repeat, options)
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=1))
    print(table([("this", result)]))


if __name__ == "__main__":
    main()
