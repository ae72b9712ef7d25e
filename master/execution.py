"""One run of a system: set up the instances, initialise, step an algorithm with observers,
always clean up.

``Execution(system, settings)`` checks the run settings against the system before anything
is instantiated (stepping order, whole number of steps, coupling parameters).  ``run``
then

1. instantiates every component and sets its parameters plus the coupling parameters of
   the algorithm (``railcosim.master.algorithms.coupling_parameters``), then the bound
   parameters (``railcosim.master.system.parameter_bindings``: each read from its source's
   calculatedParameter in Initialization Mode, its source's parameters all set, and set on
   its target before any component leaves Initialization Mode; ``bound_parameters`` keeps
   them);
2. plans the ``Exchange`` (the connected outputs; the observers fetch what they read
   besides through their ``Exchange.probe``), lets the initial values settle through the
   chain (one pass per component), leaves initialisation mode and reads the outputs once
   more (each algorithm sets the inputs before its first doStep);
3. starts the observers, builds the algorithm (``ALGORITHMS[settings.algorithm]``) and
   takes ``n_steps`` communication steps of ``settings.step`` [s], calling every observer
   after each; the run ends early when an observer gives a stop reason;
4. closes the observers and terminates and frees every instance, in every case.

Ctrl-C (SIGINT) from the first instantiation to the clean-up only raises a flag (when the
run is in the main thread and SIGINT has Python's default handler; the FMUs run Python in
this interpreter, so a KeyboardInterrupt raised inside one of their callbacks would come
back as that FMU's error).  During the steps the run then ends after the current step:
``interrupted`` is True, ``completed`` False, ``stop_reason`` says "interrupted at t = ... s",
and the observers finish as at a stop condition (the CSV keeps every row and the last
point).  Before the steps (while instantiating or initialising) the run cleans up and
raises KeyboardInterrupt.  The previous SIGINT handler is back when ``run`` returns.

A ``CosimError`` before the observers start (an FMU refusing to instantiate or to
initialise) is a setup error and raises, as does any ``ScenarioError``; one after that
(an FMU error or discard in a step, an interface the implicit solve cannot converge) ends
the run with ``completed = False`` and the message in ``error``, the observers keeping
what they have (the CSV up to the failure).
"""

from __future__ import annotations

import signal
import threading
import time
from typing import Sequence

from .algorithms import CouplingAlgorithm, algorithm_class, coupling_parameters
from .component import Component
from .errors import CosimError, ScenarioError
from .exchange import Exchange
from .observers import Observer
from .scenario import SimulationSettings, parse_condition, step_count
from .system import System


class Execution:
    """A run of ``system`` with ``settings``; the outcome is in its attributes after
    ``run``: ``completed``, ``error``, ``steps``, ``simulated_time`` [s], ``wall_time``
    [s], ``stop_reason``, ``interrupted``, ``messages`` (per component, the FMU's log) and
    ``stats()``."""

    def __init__(self, system: System, settings: SimulationSettings):
        self.n_steps = step_count(settings)   # every setting checked (scenario.check_settings)
        self.system, self.settings = system, settings
        order = settings.order or system.names
        if sorted(order) != sorted(system.names):
            raise ScenarioError(f"[simulation] order = {order} must list each component "
                                f"once: {', '.join(system.names)}")
        self.order = list(order)
        self.algorithm_class = algorithm_class(settings.algorithm)
        step_end = self.algorithm_class.step_end_inputs(system, self.order)
        self.parameters = {n: coupling_parameters(system, n, settings, step_end[n])
                           for n in system.names}
        self.algorithm: CouplingAlgorithm | None = None
        self.completed = False
        self.error: str | None = None
        self.steps = 0
        self.stop_reason: str | None = None
        self.interrupted = False
        self.wall_time = 0.0
        self.messages: dict[str, list[str]] = {}
        #: the bound parameters of the run: "target.parameter" -> {"value", "unit",
        #: "source"} (``bind_parameters``)
        self.bound_parameters: dict[str, dict] = {}
        self._started = False

    @property
    def simulated_time(self) -> float:
        """Simulated time of the steps done [s]."""
        return self.steps * self.settings.step

    def stats(self) -> dict[str, int]:
        """The algorithm's counts (``CouplingAlgorithm.stats``); empty before it is built."""
        return self.algorithm.stats() if self.algorithm is not None else {}

    def run(self, observers: Sequence[Observer] = ()) -> "Execution":
        """Run (see the module docstring); returns ``self``, its outcome in the attributes."""
        s, system, order = self.settings, self.system, self.order
        components: dict[str, Component] = {}
        self.algorithm, self.completed, self.error = None, False, None
        self.steps, self.stop_reason, self._started = 0, None, False
        self.interrupted = False
        wall0 = time.perf_counter()
        latch = _SigintLatch()
        try:
            for n in system.names:
                comp = Component(n, system.fmus[n])
                components[n] = comp
                comp.instantiate(s.start_time, s.stop_time)
                comp.set_parameters(self.parameters[n])
            self.bound_parameters = bind_parameters(system, components)
            # the stop conditions' outputs read with the connected ones (Exchange: watched)
            # (those naming no output are StopConditions' to refuse, with its message)
            watched = [(c, v) for c, v, _, _ in map(parse_condition, s.stop_when)
                       if c in system.fmus and v in system.fmus[c].names("output")]
            exchange = Exchange(system, {n: components[n] for n in order}, watched)
            for _ in range(len(order)):   # let initial values settle through the chain
                exchange.read_all()
                exchange.write_all()
            for n in order:
                components[n].exit_initialization()
            exchange.read_all()
            if latch.hit:
                raise KeyboardInterrupt
            self._run_steps(exchange, observers, latch)
        except ScenarioError:
            raise
        except CosimError as err:
            self.error = str(err)
        finally:
            for obs in observers:
                obs.close()
            for comp in components.values():
                comp.close()
            latch.release()
            self.wall_time = time.perf_counter() - wall0
            self.messages = {n: list(c.messages) for n, c in components.items()}
        if not self._started:  # failed before the observers started: a setup error
            if latch.hit:
                raise KeyboardInterrupt
            raise CosimError(self.error or "the run failed during initialisation")
        self.completed = self.error is None and not self.interrupted
        return self

    def _run_steps(self, exchange: Exchange, observers: Sequence[Observer],
                   latch: "_SigintLatch") -> None:
        s = self.settings
        t0, h = s.start_time, s.step
        for obs in observers:
            obs.start(t0, exchange)
        self._started = True
        self.algorithm = self.algorithm_class(exchange, self.order, self.system)
        for k in range(self.n_steps):
            self.algorithm.step(t0 + k * h, h)
            self.steps = k + 1
            t = t0 + self.steps * h
            for obs in observers:         # every observer sees the step; the first names it
                reason = obs.after_step(self.steps, t, exchange)
                if reason is not None and self.stop_reason is None:
                    self.stop_reason = reason
            if latch.hit and self.stop_reason is None:
                self.interrupted = True
                self.stop_reason = f"interrupted at t = {t:.6g} s"
            if self.stop_reason is not None:
                break
        for obs in observers:
            obs.finish(self.steps, t0 + self.steps * h, exchange)


def bind_parameters(system: System, components: dict[str, Component]) -> dict[str, dict]:
    """Apply the system's parameter bindings (``System.parameter_bindings``) to live
    instances in Initialization Mode, their own parameters set: each calculatedParameter is
    read from its source and set on its target.  Returns "target.parameter" -> {"value":
    the value [unit], "unit", "source": "component.calculatedParameter"}."""
    out = {}
    for b in system.parameter_bindings():
        record = _read_binding(system, components[b.source], b)
        components[b.target].set_parameters({b.parameter: record["value"]})
        out[f"{b.target}.{b.parameter}"] = record
    return out


def _read_binding(system: System, source: Component, b) -> dict:
    """The value of binding ``b`` read from its live ``source`` instance, as
    ``bound_parameters`` keeps it: {"value" [unit], "unit", "source"}."""
    info = system.variable(b.source, b.calculated)
    return {"value": float(source.get_reals([info.vr])[0]), "unit": info.unit,
            "source": f"{b.source}.{b.calculated}"}


def bound_parameter_values(system: System, start_time: float = 0.0) -> dict[str, dict]:
    """The values the system's parameter bindings take (``bind_parameters``), for a tool
    that sets parameters itself (an SSP package, libcosim): each source is instantiated
    with its parameters, read in Initialization Mode and freed.  Same result as a run's
    ``bound_parameters``."""
    bindings = system.parameter_bindings()
    if not bindings:
        return {}
    components: dict[str, Component] = {}
    out = {}
    try:
        for b in bindings:
            if b.source not in components:
                comp = Component(b.source, system.fmus[b.source])
                components[b.source] = comp
                comp.instantiate(start_time)
                comp.set_parameters(system.parameters.get(b.source, {}))
            out[f"{b.target}.{b.parameter}"] = _read_binding(system, components[b.source], b)
    finally:
        for comp in components.values():
            comp.close()
    return out


class _SigintLatch:
    """Ctrl-C as a flag (``hit``) instead of a KeyboardInterrupt, from creation to
    ``release``: installed only in the main thread over Python's default SIGINT handler
    (a program with its own handler keeps it)."""

    def __init__(self):
        self.hit = False
        self._previous = None
        if (threading.current_thread() is threading.main_thread()
                and signal.getsignal(signal.SIGINT) is signal.default_int_handler):
            self._previous = signal.signal(signal.SIGINT, self._handler)

    def _handler(self, signum, frame) -> None:
        self.hit = True

    def release(self) -> None:
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)
            self._previous = None
