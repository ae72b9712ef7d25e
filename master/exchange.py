"""The exchange with the FMUs: one flat value table of the connected outputs and, per
component, one batched get of the outputs it provides and one batched set of the inputs it
receives, on buffers allocated once (``railcosim.master.component.RealBatch``).

``Exchange`` is planned once from a ``System`` (its connections); the algorithms
(``railcosim.master.algorithms``, ``railcosim.master.implicit``) and the observers
(``railcosim.master.observers``) see the FMUs only through it.  The coupling reads only
what some input needs, on every trial step; what an observer wants besides (recorded
signals) it fetches through a ``Probe`` when it needs it, at a communication point and on
its own cadence (issue 13, "lean FMI traffic").  The outputs an observer tests at every
communication point (the stop conditions) are ``watched``: read in the same batched get as
the connected ones, on every trial, so that the probe takes them from the table instead of
a get of its own per step (one value more per trial against a call per step: 3.8 us a
step on the default scenario at H = 0.25 ms, ``benchmarks/master_overhead.py``).  Values are in
the SI unit of each variable (the connections are unit-checked by the ``System``).
"""

from __future__ import annotations

import numpy as np

from .component import Component, RealBatch
from .system import System


class Exchange:
    """Where each connected input's value comes from, as flat index arrays.

    ``read(name)`` stores the connected outputs of one component (and the ``watched``
    ones, (component, output) pairs that observers test at every communication point) in
    the flat value table ``values``; ``write(name)`` gathers the values of its inputs from
    that table into its input buffer (``inputs(name)``) and sets them in one call
    (``send(name)``).  An
    algorithm that sets some inputs to values of its own (the implicit solve's lagged
    inputs) overwrites them in ``inputs(name)`` before ``send(name)``: one set per input.
    """

    def __init__(self, system: System, components: dict[str, Component],
                 watched: list[tuple[str, str]] = ()):
        self.system = system
        self.components = components
        wanted: dict[str, list[str]] = {n: [] for n in system.names}
        for c in system.connections:
            if c.output not in wanted[c.source]:
                wanted[c.source].append(c.output)
        # the watched outputs after the connected ones (``index`` of a connected output is
        # the same with or without them)
        for comp, var in watched:
            if var not in wanted[comp]:
                wanted[comp].append(var)
        #: per component, the outputs read on every trial: the connected ones, then the
        #: watched ones
        self.read_names = wanted
        self.slices: dict[str, slice] = {}
        offset = 0
        for n in system.names:
            self.slices[n] = slice(offset, offset + len(wanted[n]))
            offset += len(wanted[n])
        self.values = np.zeros(offset)
        # each component's connected outputs are got straight into their slice of the table
        self._reads = {n: RealBatch([system.variable(n, v).vr for v in wanted[n]],
                                    out=self.values[self.slices[n]])
                       for n in components}
        self.write_inputs: dict[str, list[str]] = {}
        self.write_from: dict[str, np.ndarray] = {}
        self._writes = {}
        for n in system.names:
            conns = system.inputs_of(n)
            self.write_inputs[n] = [c.input for c in conns]
            self.write_from[n] = np.array(
                [self.slices[c.source].start + wanted[c.source].index(c.output) for c in conns],
                dtype=int)
            if n in components:
                self._writes[n] = components[n].batch(
                    [system.variable(n, c.input).vr for c in conns])
        #: per component: its inputs' sources as one slice of the table where they are a
        #: contiguous run in order (one component feeding another, as bogie and track),
        #: else None (a gather by ``write_from``)
        self._runs: dict[str, slice | None] = {}
        for n, idx in self.write_from.items():
            run = idx.size and np.array_equal(idx, np.arange(idx[0], idx[0] + idx.size))
            self._runs[n] = slice(int(idx[0]), int(idx[0]) + idx.size) if run else None
        #: per component with inputs, what ``inputs`` needs in one look-up: its input
        #: buffer, the view of the table its sources form where they are a run (the table
        #: is only ever updated in place, so the view stays valid) or None, and their indices
        self._fills = {n: (batch.values,
                           None if self._runs[n] is None else self.values[self._runs[n]],
                           self.write_from[n])
                       for n, batch in self._writes.items()}

    def index(self, comp: str, output: str) -> int:
        """Position of the connected output ``comp.output`` in the value table (any other
        output an observer reads through a ``probe``)."""
        try:
            return self.slices[comp].start + self.read_names[comp].index(output)
        except (KeyError, ValueError):
            raise KeyError(f"'{comp}.{output}' feeds no input, so it is not in the exchange's "
                           "value table; read it with Exchange.probe") from None

    def input_position(self, comp: str, input_name: str) -> int:
        """Position of the connected input ``comp.input_name`` in ``inputs(comp)``."""
        return self.write_inputs[comp].index(input_name)

    def read(self, name: str) -> None:
        """One batched get of the connected outputs of ``name`` into the value table (its
        slice is the batch's buffer: no copy)."""
        self.components[name].get(self._reads[name])

    def inputs(self, name: str) -> np.ndarray:
        """The input buffer of ``name`` filled from the value table (ordered as
        ``write_inputs[name]``); ``send(name)`` sets what it holds."""
        buffer, run, sources = self._fills[name]
        if run is not None:
            buffer[:] = run                             # a view: no temporary
        else:
            np.take(self.values, sources, out=buffer)
        return buffer

    def send(self, name: str) -> None:
        """One batched set of the input buffer of ``name``."""
        self.components[name].put(self._writes[name])

    def write(self, name: str) -> None:
        """Set the inputs of ``name`` to the values of their sources in the table."""
        if self._writes[name].size:
            self.inputs(name)
            self.send(name)

    def read_all(self) -> None:
        for n in self.components:
            self.read(n)

    def write_all(self) -> None:
        for n in self.components:
            self.write(n)

    def probe(self, pairs: list[tuple[str, str]]) -> "Probe":
        """A ``Probe`` of the (component, variable) pairs: outputs or locals."""
        return Probe(self, pairs)


class Probe:
    """The current values of some variables for an observer, in the order of ``pairs``:
    those the coupling reads are taken from the value table, the others fetched on each
    ``values()`` call, one batched get per component.  Call it at a communication point
    (the components hold the accepted step, as after every ``CouplingAlgorithm.step``)."""

    def __init__(self, exchange: Exchange, pairs: list[tuple[str, str]]):
        self.exchange = exchange
        self._out = np.zeros(len(pairs))
        table_pos, table_idx = [], []
        fetch: dict[str, tuple[list[int], list[int]]] = {}
        for k, (comp, var) in enumerate(pairs):
            if var in exchange.read_names.get(comp, ()):
                table_pos.append(k)
                table_idx.append(exchange.index(comp, var))
            else:
                vrs, pos = fetch.setdefault(comp, ([], []))
                vrs.append(exchange.system.variable(comp, var).vr)
                pos.append(k)
        self._table_pos = np.array(table_pos, dtype=int)
        self._table_idx = np.array(table_idx, dtype=int)
        self._from_table = bool(table_pos)
        #: per component fetched: (component, batch, positions or None); where the
        #: positions are a contiguous run the batch's buffer is that slice of the output
        #: (no copy; positions None)
        self._fetch = []
        for c, (vrs, pos) in fetch.items():
            comp = exchange.components[c]
            first, last = pos[0], pos[-1] + 1
            if pos == list(range(first, last)):
                self._fetch.append((comp, RealBatch(vrs, out=self._out[first:last]), None))
            else:
                self._fetch.append((comp, RealBatch(vrs), np.array(pos, dtype=int)))

    def values(self) -> np.ndarray:
        """The values now [SI], in the order of the pairs (a buffer the next call
        overwrites)."""
        out = self._out
        if self._from_table:
            out[self._table_pos] = self.exchange.values[self._table_idx]
        for comp, batch, pos in self._fetch:
            if pos is None:
                comp.get(batch)
            else:
                out[pos] = comp.get(batch)
        return out
