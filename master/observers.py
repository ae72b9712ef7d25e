"""Observers of a run: what watches the exchange after every communication step.

``Observer`` is the interface the execution (``railcosim.master.execution``) calls:

* ``start(t, exchange)``: once, after initialisation, at the start time ``t`` [s]; an
  observer that reads outputs plans its ``exchange.probe(pairs)`` here and calls
  ``probe.values()`` only at the points it needs them (the coupling itself reads only the
  connected outputs, on every trial step);
* ``after_step(step, t, exchange)``: after each communication step (``step`` steps done,
  time ``t`` [s]); a text ends the run after this step (the stop reason), None goes on;
* ``finish(step, t, exchange)``: once, when the run ends at the stop time, at a stop
  condition or at a Ctrl-C after a step (not after a failure);
* ``close()``: always, also after a failure.

Every observer sees every step; when several give a stop reason the first in the list names
it.  The observers here: ``Recording`` (the CSV of ``railcosim.master.recorder``, every
``decimation``-th point and the last one), ``StopConditions`` (``[simulation] stop_when``,
``railcosim.master.scenario.parse_condition``) and ``Progress`` (a callback with the
fraction done, 0 when the steps begin).  ``recorded_signals`` resolves ``[output] signals``
against a system.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

from .errors import ScenarioError
from .exchange import Exchange, Probe
from .recorder import CsvRecorder
from .scenario import COMPARISONS, parse_condition
from .system import System


class Observer:
    """Base of the observers: every hook does nothing (see the module docstring)."""

    def start(self, t: float, exchange: Exchange) -> None:
        """The run starts at ``t`` [s]; the exchange holds the initial outputs."""

    def after_step(self, step: int, t: float, exchange: Exchange) -> str | None:
        """``step`` communication steps are done, the exchange holds the outputs at ``t``
        [s]; return a stop reason to end the run here."""
        return None

    def finish(self, step: int, t: float, exchange: Exchange) -> None:
        """The run ended after a whole step (stop time, stop condition or Ctrl-C) after
        ``step`` steps at ``t`` [s]."""

    def close(self) -> None:
        """Release what the observer holds; called after every run, failed or not."""


def recorded_signals(system: System, wanted: list[str] | None) -> list[tuple[str, str]]:
    """(component, variable) pairs of ``[output] signals``: ``"comp.var"`` (an output or a
    local), ``"comp.*"`` (every output of comp); None: every output of every component.
    Raises ScenarioError naming a reference that is no such variable."""
    if wanted is None:
        return [(n, v) for n in system.names for v in system.fmus[n].names("output")]
    out = []
    for ref in wanted:
        comp, _, var = ref.partition(".")
        if comp not in system.fmus:
            raise ScenarioError(f"[output] signals: '{ref}' names no component; components: "
                                f"{', '.join(system.names)}")
        names = system.fmus[comp].names("output") + system.fmus[comp].names("local")
        if var == "*":
            out += [(comp, v) for v in system.fmus[comp].names("output")]
        elif var in names:
            out.append((comp, var))
        else:
            raise ScenarioError(f"[output] signals: '{ref}': '{var}' is not an output of "
                                f"'{comp}'")
    return out


class Recording(Observer):
    """Write ``signals`` to the CSV ``path`` at the start, at every ``decimation``-th
    communication point and at the last point of the run (the stop time, or where a stop
    condition ended it); the file is closed, every computed row kept, in every case."""

    def __init__(self, path: Path, system: System, signals: list[tuple[str, str]],
                 decimation: int = 1):
        self.path = Path(path)
        self.signals = list(signals)
        self.units = [system.variable(c, v).unit for c, v in self.signals]
        self.decimation = decimation
        self.recorder: CsvRecorder | None = None
        self._probe: Probe | None = None
        self._last = -1

    def start(self, t: float, exchange: Exchange) -> None:
        self._probe = exchange.probe(self.signals)
        self.recorder = CsvRecorder(self.path, [f"{c}.{v}" for c, v in self.signals],
                                    self.units)
        self._record(0, t, exchange)

    def after_step(self, step: int, t: float, exchange: Exchange) -> None:
        if step % self.decimation == 0:
            self._record(step, t, exchange)

    def finish(self, step: int, t: float, exchange: Exchange) -> None:
        if step != self._last:
            self._record(step, t, exchange)

    def close(self) -> None:
        if self.recorder is not None:
            self.recorder.close()

    def _record(self, step: int, t: float, exchange: Exchange) -> None:
        self.recorder.record(t, self._probe.values())
        self._last = step


class StopConditions(Observer):
    """End the run after the first step where one of ``conditions`` holds
    (``"component.output OP number"``, OP one of ``COMPARISONS``)."""

    def __init__(self, conditions: list[str], system: System):
        self.conditions = [parse_condition(c) for c in conditions]
        for comp, var, _, _ in self.conditions:
            if comp not in system.fmus or var not in system.fmus[comp].names("output"):
                raise ScenarioError(f"[simulation] stop_when: '{comp}.{var}' is not an "
                                    "output of a component")
        self._tests: list[tuple[str, int, Callable, float]] = []
        self._probe: Probe | None = None

    def start(self, t: float, exchange: Exchange) -> None:
        self._probe = exchange.probe([(c, v) for c, v, _, _ in self.conditions])
        self._tests = [(f"{c}.{v} {op} {val:g}", k, COMPARISONS[op], val)
                       for k, (c, v, op, val) in enumerate(self.conditions)]

    def after_step(self, step: int, t: float, exchange: Exchange) -> str | None:
        if not self._tests:
            return None
        now = self._probe.values()
        for text, k, op, val in self._tests:
            if op(now[k], val):
                return f"stopped at t = {t:.6g} s: {text}"
        return None


class Progress(Observer):
    """Call ``callback(fraction done)`` once at the start (0.0, the steps begin) and about
    200 times over a run of ``n_steps`` steps."""

    def __init__(self, callback: Callable[[float], None], n_steps: int):
        self.callback, self.n_steps = callback, n_steps
        self.every = max(1, n_steps // 200)

    def start(self, t: float, exchange: Exchange) -> None:
        self.callback(0.0)

    def after_step(self, step: int, t: float, exchange: Exchange) -> None:
        if step % self.every == 0:
            self.callback(step / self.n_steps)
