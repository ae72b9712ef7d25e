"""The FMI traffic of the master (issue 13, item 4, "lean FMI traffic"): on every trial step
each component gets one set of its connected inputs, each once, and one get of its
connected outputs only; the recorded signals and the stop conditions are fetched through
their ``Exchange.probe`` at the communication points, on their own cadence; what a probe
reads is the accepted step (no input set after it), whatever the algorithm; the direct C
calls on preallocated buffers (``Component.get``/``put``) fail as fmpy's calls do.
"""

from __future__ import annotations

import numpy as np
import pytest

from railcosim.master import Results, Scenario, load_system, simulate
from railcosim.master.component import Component, RealBatch, description_for
from railcosim.master.errors import ComponentError
from railcosim.master.exchange import Exchange
from railcosim.master.execution import Execution
from railcosim.master.observers import Observer, Recording, StopConditions, recorded_signals

#: the stiff two-mass oscillator of tests/test_implicit.py [kg, N/m, m]
M1 = {"mass": 1.0, "stiffness": 1.0, "x0": 1.0}
M2 = {"mass": 1.0, "stiffness": 4.0, "x0": 1.0, "coupling_stiffness": 1e4}


def two_masses(algorithm: str, step: float, stop: float, force_back: bool = True,
               m2: dict | None = None, **simulation) -> Scenario:
    """Mass 1 drives mass 2 through x and v; with ``force_back`` the coupling force acts
    back on mass 1 (a loop: the implicit solve iterates it), else m2.force is an output no
    input reads."""
    connections = [{"from": "m1.x", "to": "m2.x_other"}, {"from": "m1.v", "to": "m2.v_other"}]
    if force_back:
        connections.append({"from": "m2.force", "to": "m1.force"})
    return Scenario.from_dict({
        "simulation": {"stop_time": stop, "step": step, "algorithm": algorithm,
                       "solver_step": 1e-3, **simulation},
        "components": {"m1": {"fmu": "OscillatorMass", "parameters": M1},
                       "m2": {"fmu": "OscillatorCoupling", "parameters": m2 or M2}},
        "connections": connections,
    }, name="two_masses")


class _Marker(Observer):
    """First in the observer list: flags the communication steps (from the first observer
    call to the last), so that the set-up's exchanges are not counted."""

    def __init__(self, calls: list):
        self.calls = calls

    def start(self, t, exchange):
        self.calls.append("start")

    def finish(self, step, t, exchange):
        self.calls.append("finish")


def test_a_trial_sets_each_input_once_and_gets_only_the_connected_outputs(
        fmu_dir, run_dir, monkeypatch):
    """Implicit solve on the stiff loop, every output recorded every 4th step and a stop
    condition on m2.x, which no input reads: per trial one set per component with each of
    its connected inputs once and one get of its connected outputs, m2's with m2.x after
    them (watched: the stop condition tests it at every step, so it comes with the get the
    trial makes anyway, not with a get of its own per step); the recording fetches the
    other outputs once per recorded row, m2.x from the table."""
    sc = two_masses("implicit", 0.01, 0.2, stop_when=["m2.x > 100"])
    system = load_system(sc, fmu_dir)
    calls: list = []
    get, put = Component.get, Component.put

    def counted_get(self, batch):
        calls.append(("get", self.name, tuple(batch.vrs)))
        return get(self, batch)

    def counted_put(self, batch):
        calls.append(("put", self.name, tuple(batch.vrs)))
        put(self, batch)

    monkeypatch.setattr(Component, "get", counted_get)
    monkeypatch.setattr(Component, "put", counted_put)
    execution = Execution(system, sc.simulation)
    decimation = 4
    observers = [_Marker(calls),
                 Recording(run_dir / "results.csv", system, recorded_signals(system, None),
                           decimation),
                 StopConditions(sc.simulation.stop_when, system)]
    execution.run(observers)
    assert execution.completed, execution.error
    steps, trials = execution.steps, execution.stats()["trials"]
    assert steps == 20 and trials > steps             # the loop is iterated
    during = calls[calls.index("start") + 1:calls.index("finish")]

    def vrs(comp, names):
        return tuple(system.variable(comp, n).vr for n in names)

    connected_in = {"m1": vrs("m1", ["force"]), "m2": vrs("m2", ["x_other", "v_other"])}
    connected_out = {"m1": vrs("m1", ["x", "v"]), "m2": vrs("m2", ["force"])}
    m2_x = vrs("m2", ["x"])
    puts = [(c, v) for kind, c, v in during if kind == "put"]
    gets = [(c, v) for kind, c, v in during if kind == "get"]
    read = {"m1": connected_out["m1"], "m2": connected_out["m2"] + m2_x}
    rows = 1 + steps // decimation                    # the start row and every 4th step
    for comp in ("m1", "m2"):
        mine = [v for c, v in puts if c == comp]
        assert len(mine) == trials and set(mine) == {connected_in[comp]}
        assert len(set(connected_in[comp])) == len(connected_in[comp])   # each input once
        assert [v for c, v in gets if c == comp and v == read[comp]] == [read[comp]] * trials
        others = [v for c, v in gets if c == comp and v != read[comp]]
        assert len(others) <= rows and not any(set(v) & set(m2_x) for v in others)
    assert len(gets) <= 2 * trials + 2 * rows
    assert len(Results.from_csv(run_dir / "results.csv")) == rows


@pytest.mark.parametrize("algorithm", ["jacobi", "gauss-seidel"])
def test_recorded_outputs_are_those_of_the_accepted_step(fmu_dir, run_dir, algorithm):
    """m2.force = kc (x2 - x_other) is fed through from m2's input and read by no input, so
    the recording fetches it.  It must be the force of m2's step end with the input that
    step had at its end: constant extrapolation (coupling_order 0) of x1 at the step's
    start under Jacobi, x1 at the step's end under Gauss-Seidel (m1 steps first), not the
    force with an input set after the step."""
    kc = 100.0                                        # [N/m]
    sc = two_masses(algorithm, 0.01, 0.3, force_back=False, coupling_order=0,
                    m2={**M2, "coupling_stiffness": kc, "x0": 0.5})
    res = simulate(sc, run_dir, fmu_dir=fmu_dir).results
    x1, x2, force = res["m1.x"], res["m2.x"], res["m2.force"]
    held = x1[:-1] if algorithm == "jacobi" else x1[1:]
    np.testing.assert_allclose(force[1:], kc * (x2[1:] - held), rtol=0, atol=1e-8)
    assert force[0] == pytest.approx(kc * (x2[0] - x1[0]), abs=1e-8)
    assert np.max(np.abs(np.diff(x1))) > 1e-3        # the input changes between the rows


def _stepped_coupling_mass(fmu_dir, name: str) -> Component:
    """An OscillatorCoupling component ``name`` with the parameters M2, one 1 ms step done
    (the caller closes it)."""
    comp = Component(name, description_for(fmu_dir / "OscillatorCoupling.fmu"))
    try:
        comp.instantiate(0.0)
        comp.set_parameters(M2)
        comp.exit_initialization()
        comp.do_step(0.0, 1e-3)
    except BaseException:
        comp.close()
        raise
    return comp


def test_direct_calls_fail_like_fmpy_calls_naming_the_input(fmu_dir):
    """A non-finite input through ``Component.put`` (fmi2SetReal on the preallocated
    buffer) is refused by the FMU and raised as a ComponentError with its message; the
    buffered get returns the outputs and ``get_reals`` agrees with it."""
    comp = _stepped_coupling_mass(fmu_dir, "m2_nan")
    variables = comp.description.variables
    try:
        out = comp.batch([variables["force"].vr, variables["x"].vr])
        assert list(comp.get(out)) == comp.get_reals(out.vrs)
        inputs = comp.batch([variables["x_other"].vr])
        inputs.values[:] = [float("nan")]
        with pytest.raises(ComponentError) as err:
            comp.put(inputs)
        assert "fmi2SetReal" in str(err.value) and "m2_nan" in str(err.value)
        assert "input 'x_other' = nan is not finite" in str(err.value)
    finally:
        comp.close()


def test_the_fast_real_access_changes_no_result(fmu_dir, tmp_path, monkeypatch):
    """The implicit solve on the stiff loop, every output recorded: the fast Real get and
    set of the FMI export layer (fmus/common/fmi_access.py) and pythonfmu's general path
    (RAILCOSIM_FMI_FAST=0) give the same results.csv, byte for byte."""
    sc = two_masses("implicit", 0.01, 0.2)
    texts = []
    for fast in ("1", "0"):
        monkeypatch.setenv("RAILCOSIM_FMI_FAST", fast)
        out = tmp_path / f"fast{fast}"
        out.mkdir()
        simulate(sc, out, fmu_dir=fmu_dir)
        texts.append((out / "results.csv").read_bytes())
    assert texts[0] == texts[1]
    assert len(texts[0].splitlines()) == 22           # the header and 21 rows


def test_a_batch_on_an_external_buffer_fills_it_in_place_and_refuses_a_bad_one(fmu_dir):
    """``RealBatch(vrs, out=...)``: a get lands in the given array itself (a slice of a
    larger table here, as the exchange's value table), no other element touched; a buffer
    of the wrong length, type or layout is refused naming what it must be."""
    comp = _stepped_coupling_mass(fmu_dir, "m2_buf")
    variables = comp.description.variables
    try:
        vrs = [variables["force"].vr, variables["x"].vr]
        table = np.full(5, -7.0)
        batch = RealBatch(vrs, out=table[1:3])
        assert comp.get(batch) is batch.values and np.shares_memory(batch.values, table)
        assert list(table[1:3]) == comp.get_reals(vrs)
        assert table[0] == table[3] == table[4] == -7.0
        for bad in (np.zeros(3), np.zeros(2, dtype=np.float32), np.zeros(4)[::2]):
            with pytest.raises(ValueError, match="C-contiguous float64 array of 2 values"):
                RealBatch(vrs, out=bad)
    finally:
        comp.close()


def test_the_exchange_reads_into_its_table_and_copies_contiguous_inputs_as_a_slice(
        fmu_dir):
    """The connected outputs are got straight into the value table (the read batch's
    buffer is its slice); inputs fed by one contiguous run of the table are filled by a
    slice copy, others by a gather, with the same values as ``write_from`` gives."""
    sc = two_masses("gauss-seidel", 0.01, 0.05)
    system = load_system(sc, fmu_dir)
    comps = {}
    try:
        for n in system.names:
            comps[n] = Component(n, system.fmus[n])
            comps[n].instantiate(0.0)
            comps[n].set_parameters(M1 if n == "m1" else M2)
            comps[n].exit_initialization()
        ex = Exchange(system, comps)
        ex.read_all()
        for n in system.names:
            batch = ex._reads[n]
            assert np.shares_memory(batch.values, ex.values)
            assert list(ex.values[ex.slices[n]]) == comps[n].get_reals(batch.vrs)
            expected = ex.values[ex.write_from[n]]
            assert list(ex.inputs(n)) == list(expected)
        assert ex._runs["m2"] == slice(0, 2)      # m1.x, m1.v in order: one slice
    finally:
        for comp in comps.values():
            comp.close()
