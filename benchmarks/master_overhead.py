"""What the co-simulation master and the FMI calls cost, apart from the models.

    python benchmarks/master_overhead.py [SCENARIO] [--stop 0.3] [--repeat 3]

Runs the scenario (default: the one `railcosim run` uses) ``--repeat`` times for
``--stop`` simulated seconds with its own step, scheme, recorded signals and stop
conditions (what ``railcosim.master.simulate`` runs), and prints medians of:

* the CPU time of the whole run [s] (``time.process_time`` around set-up, steps and
  clean-up) and of the communication steps alone (from the first observer call to the
  last);
* the time inside the models [s], two ways: the CPU time of every ``Component.do_step``
  (``time.process_time`` around each fmi2DoStep, taken on the master's side: the models'
  integration plus the few microseconds of the FMI call itself), and each FMU's own
  ``diagnostics.model_time`` (``time.perf_counter`` around its integration, read at the
  end of the run through ``Component.get_reals``, so the benchmark adds nothing to the
  exchange).  The latter is wall-clock time: on a loaded machine (2 cores shared) it holds
  the preemption too and can exceed the CPU time of the run, so the CPU figures below
  subtract the former;
* master + FMI [s]: the steps' CPU time - the doStep CPU time - the doStep clock's own
  cost (``wrapper_cost``, 0.3-0.5 us per doStep, calibrated on an empty method): the
  master's Python, the FMI export layer of the FMUs for get/set/state, state
  save/restore, the interface iteration, recording; its share of the CPU time, and the
  share of the wall time (the steps' wall time - ``diagnostics.model_time``);
* trials per communication step (doStep calls per FMU; ``algorithm_stats["trials"]`` of
  the implicit solve, one per step for the explicit schemes);
* master + FMI per trial [us]: master + FMI / trials (CPU; the wall-clock figure beside);
* the cost of each FMI call of a trial [us CPU], per component, at the end of the run:
  ``Component.get`` of the connected outputs, ``Component.put`` of the connected inputs,
  ``get_state`` + ``free_state`` and ``set_state`` (each repeated ``--calls`` times; the
  same values set again and the saved state restored, so the run is not changed; no
  model work: the outputs are current, and a put does not evaluate them), and from them
  the FMI calls' cost per trial (one get and one put per component, a save per step and a
  restore per trial after a step's first).  These are hot-loop figures: inside a run,
  between the models' work, the same calls cost more;
* the wall time of the whole run (set-up included) and the master + FMI share of it (the
  whole run's wall time less the FMUs' own ``diagnostics.model_time``, over it);
* with ``--breakdown``, one more run in which every ``Component`` call, the ``Exchange``
  and ``Probe`` calls, the observers' ``after_step``, the recorder's ``record`` and every
  method of the algorithm's class (and the functions of its module) are wrapped with
  ``time.process_time``: the exclusive CPU time of each per trial [us] (its callees' and
  the wrappers' own cost subtracted, the wrapper's cost calibrated on an empty method),
  largest first.  The wrappers add about 1 us per call, so the run is slower; the figures
  say where the master's per-trial time goes, inside a real run.

Measured (default scenario, 0.3 s, 1.68 trials per step, medians of 3 rounds, old and new
run alternately): 77.9 us CPU per trial at 233cef1, 52.3 us with the implicit solve's
vector work in compiled kernels and the Newton step through a kept inverse
(``master/implicit_kernels.py``; 83-87 -> 53-55 us in loaded windows: the machine is
shared, so compare only runs made side by side); master + FMI 37 -> 28 % of the steps' CPU
time, 40 -> 32 % of their wall time.  Of the ~52 us, ``--breakdown`` puts ~14 us in
``Component.get`` (the FMUs evaluate their outputs at the first get after a doStep: model
work the doStep clock does not see), ~14 us in the FMU state save/restore/free, ~5 us in
the sets, ~31 us (58 before) in the solve's Python and kernels (the wrappers' calibrated
cost subtracted, so the parts add up to more than the unwrapped run).

At the default of session 9 (H = 0.25 ms, the track stepped first, the autoregressive
predictor: 1.075 trials per step over these 0.3 s): 55-57 us per trial (rounds 55.7 / 54.9 /
57.2), 59-61 us per step against 101 at session 8 (52 us x 1.95).  With about one trial a
step the per-step costs dominate: the state save and free of both FMUs (2.9 and 3.3 us, the
parameters' dict now shared by the states instead of copied), the predictor (one kernel,
~7 us), the solve's Python; the stop condition's output comes with the trials' gets
(``Exchange`` watched), not with a get of its own per step.

Only the public master API is used, so the same file measures an older commit (copy it into
a worktree of that commit and run it with that worktree's environment).
"""

from __future__ import annotations

import argparse
import inspect
import statistics
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

from railcosim.cli import DEFAULT_SCENARIO
from railcosim.master import load_scenario, load_system
from railcosim.master.algorithms import algorithm_class
from railcosim.master.component import Component
from railcosim.master.exchange import Exchange, Probe
from railcosim.master.execution import Execution
from railcosim.master.observers import Observer, Recording, StopConditions, recorded_signals
from railcosim.master.recorder import CsvRecorder


class CallClock(Observer):
    """At the end of the run: the CPU time [s] of one call of each FMI function a trial
    makes, per component (``calls`` repetitions each, the mean)."""

    def __init__(self, system, calls: int):
        self.system, self.calls = system, calls
        self.costs: dict[str, dict[str, float]] = {}

    def finish(self, step, t, exchange):
        for n, comp in exchange.components.items():
            gets = comp.batch([self.system.variable(n, v).vr for v in exchange.read_names[n]])
            puts = comp.batch([self.system.variable(n, v).vr for v in exchange.write_inputs[n]])
            self.costs[n] = self._costs(comp, gets, puts)

    def _costs(self, comp, gets, puts) -> dict[str, float]:
        """CPU time [s] of one get of ``gets``, one put of ``puts`` (the inputs as they
        are), one state save + free and one restore of ``comp``; the state kept."""
        saved = comp.get_state()
        comp.get(puts)                           # the inputs as they are, set again below
        cost = {}

        def timed(key, call):
            c0 = time.process_time()
            for _ in range(self.calls):
                call()
            cost[key] = (time.process_time() - c0) / self.calls

        timed(f"get {gets.size}", lambda: comp.get(gets))
        timed(f"put {puts.size}", lambda: comp.put(puts))
        timed("get+free state", lambda: comp.free_state(comp.get_state()))
        timed("set state", lambda: comp.set_state(saved))
        comp.free_state(saved)
        return cost


class StepClock(Observer):
    """CPU and wall time [s] at the start and the end of the communication steps, and each
    component's ``diagnostics.model_time`` [s] at both."""

    def __init__(self, system):
        self.vrs = {n: system.variable(n, "diagnostics.model_time").vr for n in system.names}
        self.model0: dict[str, float] = {}
        self.model1: dict[str, float] = {}

    def _model_times(self, exchange) -> dict[str, float]:
        return {n: float(exchange.components[n].get_reals([vr])[0])
                for n, vr in self.vrs.items()}

    def start(self, t, exchange):
        self.model0 = self._model_times(exchange)
        self.cpu0, self.wall0 = time.process_time(), time.perf_counter()

    def finish(self, step, t, exchange):
        self.cpu1, self.wall1 = time.process_time(), time.perf_counter()
        self.model1 = self._model_times(exchange)


def _timed(original, total: list):
    """``original(self, t, h)`` with its CPU time [s] added to ``total[0]`` and the calls
    counted in ``total[1]``."""
    def do_step(self, t, h):
        c0 = time.process_time()
        try:
            original(self, t, h)
        finally:
            total[0] += time.process_time() - c0
            total[1] += 1
    return do_step


def wrapper_cost(n: int = 100000) -> float:
    """CPU time [s] one call of the ``_timed`` wrapper adds outside what it measures (its
    call, the clock reads, the sums): measured around an empty method."""
    total = [0.0, 0]
    timed = _timed(lambda self, t, h: None, total)
    c0 = time.process_time()
    for _ in range(n):
        timed(None, 0.0, 0.0)
    return (time.process_time() - c0 - total[0]) / n


@contextmanager
def timed_do_steps():
    """Within: the CPU time [s] of every ``Component.do_step`` summed in the yielded list's
    first element, their number in its second (the class attribute wrapped, restored on
    exit)."""
    total = [0.0, 0]
    original = Component.do_step
    Component.do_step = _timed(original, total)
    try:
        yield total
    finally:
        Component.do_step = original


class ExclusiveClock:
    """Exclusive CPU time [s] and call count per wrapped function: the time between entry
    and exit less that of the wrapped functions it called and their wrappers' own cost
    (``overhead`` [s] per call, calibrated by ``calibrate``).  ``wrap`` replaces an
    attribute of a class or module; ``restore`` puts every original back."""

    def __init__(self):
        self.time: dict[str, float] = {}
        self.calls: dict[str, int] = {}
        self.overhead = 0.0
        self._stack = [0.0]
        self._saved: list[tuple[object, str, object]] = []

    def wrap(self, owner, name: str, label: str) -> None:
        original = owner.__dict__[name]
        if isinstance(original, (staticmethod, classmethod)) or not callable(original):
            return
        clock, stack, cpu = self, self._stack, time.process_time

        def timed(*args, **kwargs):
            stack.append(0.0)
            c0 = cpu()
            try:
                return original(*args, **kwargs)
            finally:
                elapsed = cpu() - c0
                inner = stack.pop()
                clock.time[label] = clock.time.get(label, 0.0) + elapsed - inner
                clock.calls[label] = clock.calls.get(label, 0) + 1
                stack[-1] += elapsed + clock.overhead

        self._saved.append((owner, name, original))
        setattr(owner, name, timed)

    def wrap_all(self, owner, prefix: str) -> None:
        """Every function defined in the class or module ``owner`` itself."""
        for name, value in list(vars(owner).items()):
            func = value.__func__ if isinstance(value, (staticmethod, classmethod)) else value
            if inspect.isfunction(func) and func.__module__ == getattr(
                    owner, "__module__", getattr(owner, "__name__", None)) and name != "__init__":
                self.wrap(owner, name, f"{prefix}.{name}")

    def calibrate(self, n: int = 100000) -> None:
        """The cost of one wrapped call seen by its caller: a wrapped method calling an
        empty wrapped method, its exclusive time per call."""
        class Empty:
            def inner(self):
                pass

            def outer(self):
                self.inner()

        self.wrap(Empty, "inner", "inner")
        self.wrap(Empty, "outer", "outer")
        obj = Empty()
        for _ in range(n):
            obj.outer()
        self.overhead = self.time["outer"] / n
        self.time.clear()
        self.calls.clear()
        for owner, name, original in self._saved[-2:]:
            setattr(owner, name, original)
        del self._saved[-2:]

    def restore(self) -> None:
        for owner, name, original in reversed(self._saved):
            setattr(owner, name, original)
        self._saved.clear()


def breakdown(path: Path, stop: float) -> tuple[ExclusiveClock, int]:
    """One run as ``measure`` with the ``ExclusiveClock`` on the master's per-trial path:
    the clock (exclusive CPU time [s] and calls per function) and the trials."""
    sc = load_scenario(path)
    clock = ExclusiveClock()
    clock.calibrate()
    for cls in (Component, Exchange, Probe):
        for name in ("do_step", "get", "put", "get_state", "set_state", "free_state",
                     "read", "inputs", "send", "write", "values"):
            if name in vars(cls):
                clock.wrap(cls, name, f"{cls.__name__}.{name}")
    for cls in (Recording, StopConditions):
        clock.wrap(cls, "after_step", f"{cls.__name__}.after_step")
    clock.wrap(CsvRecorder, "record", "CsvRecorder.record")
    algorithm = algorithm_class(sc.simulation.algorithm)
    clock.wrap_all(algorithm, algorithm.__name__)
    module = sys.modules[algorithm.__module__]
    clock.wrap_all(module, module.__name__.rsplit(".", 1)[-1])
    try:
        result = measure(path, stop)
    finally:
        clock.restore()
    return clock, result["trials"]


def measure(path: Path, stop: float, calls: int = 0) -> dict:
    """One run of the scenario at ``path`` for ``stop`` [s] as ``simulate`` runs it."""
    sc = load_scenario(path)
    sc.simulation.stop_time = min(stop, sc.simulation.stop_time)
    system = load_system(sc)        # builds missing FMUs (not timed)
    out = Path(tempfile.mkdtemp(prefix="railcosim_overhead_"))
    with timed_do_steps() as do_step_cpu:
        cpu0, wall0 = time.process_time(), time.perf_counter()
        execution = Execution(system, sc.simulation)
        clock = StepClock(system)
        observers = [Recording(out / "results.csv", system,
                               recorded_signals(system, sc.output.signals),
                               sc.output.decimation),
                     StopConditions(sc.simulation.stop_when, system), clock]
        call_clock = CallClock(system, calls)
        if calls:
            observers.append(call_clock)     # after the clock: not part of the steps' time
        execution.run(observers)
        cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
    if not execution.completed:
        raise SystemExit(f"{path}: the run failed: {execution.error}")
    model_wall = sum(clock.model1[n] - clock.model0[n] for n in system.names)
    steps = execution.steps
    trials = execution.stats().get("trials", steps)
    step_cpu, step_wall = clock.cpu1 - clock.cpu0, clock.wall1 - clock.wall0
    # the doStep clock's own cost is the benchmark's, not the master's
    master_cpu = step_cpu - do_step_cpu[0] - do_step_cpu[1] * wrapper_cost()
    master_wall = step_wall - model_wall
    return {"cpu": cpu, "wall": wall, "run_master_wall_share": (wall - model_wall) / wall,
            "step_cpu": step_cpu, "step_wall": step_wall,
            "do_step_cpu": do_step_cpu[0], "model_wall": model_wall,
            "master_cpu": master_cpu, "master_cpu_share": master_cpu / step_cpu,
            "master_wall_share": master_wall / step_wall,
            "trials": trials, "per_trial_cpu": master_cpu / trials,
            "per_trial_wall": master_wall / trials,
            "steps": steps, "h": sc.simulation.step, "algorithm": sc.simulation.algorithm,
            "calls": call_clock.costs}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", type=Path, default=DEFAULT_SCENARIO)
    parser.add_argument("--stop", type=float, default=0.3, help="simulated seconds per run")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--calls", type=int, default=2000,
                        help="repetitions of each FMI call timed at the end (0: none)")
    parser.add_argument("--breakdown", action="store_true",
                        help="one more run with the per-function exclusive CPU times")
    args = parser.parse_args()
    runs = [measure(args.scenario, args.stop, args.calls) for _ in range(args.repeat)]

    def med(key):
        return statistics.median(r[key] for r in runs)

    r0 = runs[0]
    print(f"scenario {args.scenario.name}: {r0['algorithm']}, H = {r0['h']:g} s, "
          f"{r0['steps']} steps of {args.stop:g} s, median of {args.repeat} runs")
    print(f"  CPU time, whole run              {med('cpu'):7.3f} s "
          f"(CPU real-time factor {r0['steps'] * r0['h'] / med('cpu'):.3f})")
    print(f"  wall time, whole run             {med('wall'):7.3f} s "
          f"(master + FMI {100 * med('run_master_wall_share'):.1f} % of it: the wall time less "
          f"the FMUs' diagnostics.model_time)")
    print(f"  CPU time, communication steps    {med('step_cpu'):7.3f} s")
    print(f"  CPU time in doStep (the models)  {med('do_step_cpu'):7.3f} s "
          f"(their own clock, diagnostics.model_time: {med('model_wall'):.3f} s wall)")
    print(f"  master + FMI, CPU                {med('master_cpu'):7.3f} s "
          f"({100 * med('master_cpu_share'):.1f} % of the steps' CPU time; "
          f"{100 * med('master_wall_share'):.1f} % of their wall time)")
    print(f"  trials per communication step    {med('trials') / r0['steps']:7.3f} "
          f"({med('trials'):.0f} doStep calls per FMU)")
    print(f"  master + FMI per trial           {1e6 * med('per_trial_cpu'):7.1f} us CPU "
          f"({1e6 * med('per_trial_wall'):.1f} us wall)")
    per_trial = 0.0
    saves = r0["steps"] / med("trials")     # a save per step, a restore per further trial
    for n, cost in r0["calls"].items():
        costs = {key: statistics.median(r["calls"][n][key] for r in runs) for key in cost}
        text = ", ".join(f"{key} {1e6 * c:.2f}" for key, c in costs.items())
        print(f"  FMI calls of {n} [us CPU]: {text}")
        gets, puts, save, restore = costs.values()
        per_trial += gets + puts + saves * save + (1 - saves) * restore
    if r0["calls"]:
        print(f"  of which FMI calls per trial   {1e6 * per_trial:7.1f} us CPU (the call costs "
              f"above: a get and a put per component, a save per step, a restore per "
              f"further trial)")


    if args.breakdown:
        clock, trials = breakdown(args.scenario, args.stop)
        times, counts = clock.time, clock.calls
        print(f"  exclusive CPU per trial [us] ({trials} trials; wrapper cost "
              f"{1e6 * clock.overhead:.2f} us per call subtracted):")
        rest = 0.0
        for label, t in sorted(times.items(), key=lambda kv: -kv[1]):
            if label == "Component.do_step":
                continue
            rest += t
            print(f"    {label:40s} {1e6 * t / trials:7.2f}  ({counts[label]} calls, "
                  f"{1e6 * t / counts[label]:.2f} us each)")
        print(f"    {'sum (the doStep calls excluded)':40s} {1e6 * rest / trials:7.2f}")


if __name__ == "__main__":
    main()
