"""The monolithic assembly: the same models in one ODE, without FMUs."""

from __future__ import annotations

import numpy as np
import pytest

from railcosim.fmus.testing.oscillator import exact_solution
from railcosim.master import Scenario
from railcosim.analysis.monolithic import Assembly, simulate_monolithic
from railcosim.analysis.stability import oscillatory_modes

M1 = {"mass": 1.0, "stiffness": 1.0, "x0": 1.0}
M2 = {"mass": 1.0, "stiffness": 1.0, "x0": 0.0, "coupling_stiffness": 2.0}


def oscillator() -> Scenario:
    return Scenario.from_dict({
        "simulation": {"stop_time": 2.0, "step": 0.01},
        "components": {"m1": {"fmu": "OscillatorMass", "parameters": M1},
                       "m2": {"fmu": "OscillatorCoupling", "parameters": M2}},
        "connections": [{"from": "m1.x", "to": "m2.x_other"}, {"from": "m1.v", "to": "m2.v_other"},
                        {"from": "m2.force", "to": "m1.force"}],
    }, name="oscillator")


def test_monolithic_run_matches_the_exact_solution(tmp_path):
    run = simulate_monolithic(oscillator(), tmp_path)
    assert run.completed
    res = run.results
    exact = exact_solution(M1, M2, res.time)
    assert np.max(np.abs(res["m1.x"] - exact[:, 0])) < 1e-6
    assert np.max(np.abs(res["m2.x"] - exact[:, 2])) < 1e-6
    header = run.csv_path.read_text().splitlines()[0]
    assert header.startswith("time [s],m1.x [m]")


def test_linearisation_gives_the_oscillator_frequencies():
    jac = Assembly.from_scenario(oscillator()).jacobian()
    lam = np.sort(np.abs(np.linalg.eigvals(jac).imag))
    # undamped: omega^2 = eigenvalues of M^-1 K with K = [[k1 + kc, -kc], [-kc, k2 + kc]]
    expected = np.sqrt(np.linalg.eigvalsh(np.array([[3.0, -2.0], [-2.0, 3.0]])))
    assert np.allclose(lam[::2], expected, rtol=1e-6)
    assert abs(oscillatory_modes(jac, min_frequency=0.01)[0].real) < 1e-6


def adder_chain(order: list[str]) -> Scenario:
    """ramp -> a1 -> a2 -> a3 (offsets 1, 2, 3), the simulation order given."""
    return Scenario.from_dict({
        "simulation": {"stop_time": 1.0, "step": 0.1, "order": order},
        "components": {"ramp": {"fmu": "Ramp", "parameters": {"slope": 2.0}},
                       **{f"a{k}": {"fmu": "Adder", "parameters": {"offset": float(k)}}
                          for k in (1, 2, 3)}},
        "connections": [{"from": "ramp.y", "to": "a1.u"}, {"from": "a1.y", "to": "a2.u"},
                        {"from": "a2.y", "to": "a3.u"}],
    }, name="adders")


class _Counted:
    """Counts the ``outputs`` calls of every model of an assembly, by component, and its
    ``selected_outputs`` calls (``selected``: component -> the output names asked for, per
    call; those that fall back to ``outputs`` count there too)."""

    def __init__(self, asm: Assembly):
        self.calls = {n: 0 for n in asm.names}
        self.selected = {n: [] for n in asm.names}
        #: per component, the output names of each ``outputs_and_derivatives`` call
        self.both = {n: [] for n in asm.names}
        for name, model in zip(asm.names, asm.models):
            model.outputs = self._wrap(name, model.outputs)
            model.selected_outputs = self._wrap_selected(name, model, model.selected_outputs)
            model.outputs_and_derivatives = self._wrap_both(name, model,
                                                            model.outputs_and_derivatives)

    def _wrap(self, name, outputs):
        def counted(t, x, u, *options):
            self.calls[name] += 1
            return outputs(t, x, u, *options)
        return counted

    def _wrap_both(self, name, model, outputs_and_derivatives):
        def counted(t, x, u, indices):
            self.both[name].append([model.output_specs[k].name for k in indices])
            return outputs_and_derivatives(t, x, u, indices)
        return counted

    def _wrap_selected(self, name, model, selected_outputs):
        def counted(t, x, u, indices):
            self.selected[name].append([model.output_specs[k].name for k in indices])
            return selected_outputs(t, x, u, indices)
        return counted


def test_a_chain_against_the_order_settles_with_one_evaluation_per_model():
    # the simulation order runs against the chain: the old rounds needed 4 x 4 visits
    asm = Assembly.from_scenario(adder_chain(["a3", "a2", "a1", "ramp"]))
    counted = _Counted(asm)
    us, ys = asm.inputs_outputs(0.5, asm.initial_state())
    assert [float(y[0]) for y in ys] == [1.0, 2.0, 4.0, 7.0]   # 2 * 0.5 + 1, + 2, + 3
    assert [float(u[0]) for u in us[1:]] == [1.0, 2.0, 4.0]
    assert counted.calls == {"ramp": 1, "a1": 1, "a2": 1, "a3": 1}


def test_an_algebraic_loop_falls_back_to_rounds():
    sc = Scenario.from_dict({
        "simulation": {"stop_time": 1.0, "step": 0.1},
        "components": {"a": {"fmu": "Adder", "parameters": {"offset": 1.0}},
                       "b": {"fmu": "Adder", "parameters": {"offset": 2.0}}},
        "connections": [{"from": "a.y", "to": "b.u"}, {"from": "b.y", "to": "a.u"}],
    }, name="loop")
    us, ys = Assembly.from_scenario(sc).inputs_outputs(0.0, np.zeros(0))
    # two rounds (as many as models) of a then b from u = 0: a 1, b 3, a 4, b 6
    assert [float(u[0]) for u in us] == [3.0, 4.0]
    assert [float(y[0]) for y in ys] == [4.0, 6.0]


def _default():
    from railcosim.cli import DEFAULT_SCENARIO
    from railcosim.master import load_scenario
    return Assembly.from_scenario(load_scenario(DEFAULT_SCENARIO))


def test_the_default_scenario_evaluates_the_track_once_per_right_hand_side():
    """The bogie's motion settles the track's rails, the rails its forces: bogie, track,
    bogie (the track's outputs at the final forces only when every output is asked for);
    the first bogie evaluation gives only its speed and position (``selected_outputs``,
    without the contact), the one at the settled rails in the right-hand side the outputs
    the track reads (its wheel forces, without the sliding mean of Y/Q) with its
    derivatives from the same evaluation (``outputs_and_derivatives``), in
    ``inputs_outputs`` every output."""
    asm = _default()
    rng = np.random.default_rng(0)
    x = asm.initial_state() + 1e-5 * rng.standard_normal(asm.n_states)
    counted = _Counted(asm)
    d = asm.rhs(0.2, x)
    assert counted.calls == {"bogie": 0, "track": 1}   # the bogie's contact: in ``both``
    motion = ["vehicle.speed", "vehicle.position"]
    bogie, track = asm.names.index("bogie"), asm.names.index("track")
    bogie_model = asm.models[bogie]
    read = sorted({int(k) for d_, _, s_, ib in asm.links if (d_, s_) == (track, bogie)
                   for k in ib})
    forces = [bogie_model.output_specs[k].name for k in read]
    assert "axle1.left.force_vertical" in forces and "y_over_q_mean" not in str(forces)
    assert counted.selected == {"bogie": [motion], "track": []}
    assert counted.both == {"bogie": [forces], "track": []}
    us, ys = asm.inputs_outputs(0.2, x)
    assert counted.calls == {"bogie": 1, "track": 3}
    assert counted.selected == {"bogie": [motion, motion], "track": []}
    # the right-hand side is the models' derivatives at the settled inputs, and every
    # output is that of the model at its settled inputs
    expected = np.concatenate([m.derivatives(0.2, x[sl], u)
                               for m, sl, u in zip(asm.models, asm.slices, us)])
    assert np.array_equal(d, expected)
    for m, sl, u, y in zip(asm.models, asm.slices, us, ys):
        assert np.array_equal(y, m.outputs(0.2, x[sl], u))


@pytest.mark.parametrize("model, params", [("Y32BogieModel", {}),
                                           ("CoCoBogieModel", {"speed.source": "carbody"})])
def test_the_bogies_selected_outputs_are_its_outputs(model, params):
    """Model.selected_outputs: the bogie's speed and position alone (kernels.motion, the
    constant speed or the car body's inputs) bitwise what its outputs give, any other
    choice from every output, and the track (the base class's default) the same."""
    import railcosim.fmus.bogie.model as bogie_model

    bogie = getattr(bogie_model, model)(params)
    rng = np.random.default_rng(2)
    x = bogie.initial_state() + 1e-5 * rng.standard_normal(bogie.n_states)
    u = bogie.default_inputs()
    if params:
        for name, value in (("carbody.speed", 12.5), ("carbody.acceleration", 0.3),
                            ("carbody.position", 41.0)):
            u[bogie.input_index(name)] = value
    motion = np.array([bogie.output_index("vehicle.position"),
                       bogie.output_index("vehicle.speed")])
    mixed = np.array([bogie.output_index("vehicle.speed"), 3, 17])
    # without the sliding mean (the wheel forces), and with it (a mean, the derailment flag)
    forces = np.array([k for k, v in enumerate(bogie.output_specs) if "force" in v.name])
    rail = np.array([k for k, v in enumerate(bogie.output_specs)          # the track's
                     if v.name.endswith(("force_lateral", "force_vertical"))]
                    + [bogie.output_index("vehicle.speed")])
    means = np.array([bogie.output_index("derailment"), 2] + [
        k for k, v in enumerate(bogie.output_specs) if v.name.endswith("y_over_q_mean")])
    for t in (0.0, 0.37, 2.9):
        for idx in (motion, mixed, motion[:1], forces, means, rail):
            assert np.array_equal(bogie.selected_outputs(t, x, u, idx),
                                  bogie.outputs(t, x, u)[idx])
            y, dx = bogie.outputs_and_derivatives(t, x, u, idx)     # one evaluation
            assert np.array_equal(y, bogie.outputs(t, x, u)[idx])
            assert np.array_equal(dx, type(bogie)(params).derivatives(t, x, u))
    assert bogie.selected_outputs(0.37, x, u, motion)[1] == (12.5 if params else bogie.speed)
    track = _default().model("track")
    xt, ut = track.initial_state(), track.default_inputs()
    assert np.array_equal(track.selected_outputs(0.2, xt, ut, np.array([4, 0])),
                          track.outputs(0.2, xt, ut)[[4, 0]])


def test_the_jacobians_reuse_of_evaluations_is_exact():
    """A column leaves the other models' evaluations as they were: reusing them gives the
    same numbers as the plain central differences of rhs."""
    from railcosim.master import load_scenario

    for asm in (_default(), Assembly.from_scenario(load_scenario("messouci_fig4.toml"))):
        x = asm.initial_state()
        jac = asm.jacobian(x)
        plain = np.zeros_like(jac)
        for k in range(len(x)):
            h = 1e-7 * max(abs(x[k]), 1.0) if abs(x[k]) > 1e-3 else 1e-8
            xp, xm = x.copy(), x.copy()
            xp[k] += h
            xm[k] -= h
            plain[:, k] = (asm.rhs(0.0, xp) - asm.rhs(0.0, xm)) / (2 * h)
        assert np.array_equal(jac, plain)
        assert np.abs(jac).max() > 0.0


def test_the_remembered_hertz_solve_is_the_solve():
    """The set-up's exact Hertz solve of one curvature ratio, remembered per process, gives
    the numbers of the same solve on an array."""
    from railcosim.fmus.common.contact import contact_data

    A, B = np.array([1.1, 0.9, 3.0]), np.array([1.7, 0.9, 0.02])
    together = np.array(contact_data(A, B, exact=True), dtype=float)
    for k in range(3):
        for _ in range(2):   # the second time from the cache
            one = np.array(contact_data(float(A[k]), float(B[k]), exact=True), dtype=float)
            assert np.array_equal(one, together[:, k])


def _settled_rhs(asm: Assembly, t: float, x: np.ndarray) -> np.ndarray:
    """The models' derivatives at the settled inputs of ``inputs_outputs``."""
    us, _ = asm.inputs_outputs(t, x)
    return np.concatenate([m.derivatives(t, x[sl], u)
                           for m, sl, u in zip(asm.models, asm.slices, us)])


def test_the_right_hand_side_follows_a_rebuilt_model_and_a_new_drive():
    """The right-hand side's fixed evaluation program is made again when a model is rebuilt
    (set_parameters) or a driven input changes (drive): each time the same numbers as a
    fresh assembly's, and the derivatives at the settled inputs."""
    from railcosim.master import load_scenario

    asm = Assembly.from_scenario(oscillator())
    x = np.array([0.3, -0.1, 0.2, 0.05])
    before = asm.rhs(0.0, x)
    asm.set_parameters("m2", {**M2, "coupling_stiffness": 5.0})
    fresh = Assembly.from_scenario(oscillator(), {"m2": {"coupling_stiffness": 5.0}})
    assert np.array_equal(asm.rhs(0.0, x), fresh.rhs(0.0, x))
    assert not np.array_equal(asm.rhs(0.0, x), before)

    sc = load_scenario("startup_060EA.toml")
    asm = Assembly.from_scenario(sc)
    body = next(n for n, m in zip(asm.names, asm.models) if m.analysis_inputs)
    name = asm.model(body).analysis_inputs[0]
    k = asm.model(body).input_index(name)
    x = asm.initial_state()
    free = asm.rhs(0.0, x)
    for value in (2.0e4, lambda xb, u: 3.0e4 + 1e3 * xb[0]):
        asm.drive(body, name, value)
        d = asm.rhs(0.0, x)
        assert np.array_equal(d, _settled_rhs(asm, 0.0, x))
        assert not np.array_equal(d, free)
        us, _ = asm.inputs_outputs(0.0, x)
        i = asm.index(body)
        expected = value if not callable(value) else value(x[asm.slices[i]], us[i])
        assert us[i][k] == expected


def test_the_inputs_returned_are_the_callers():
    """inputs_outputs gives fresh arrays: changing them leaves the next right-hand side
    as it was."""
    asm = _default()
    x = asm.initial_state()
    d = asm.rhs(0.1, x)
    us, ys = asm.inputs_outputs(0.1, x)
    for u, y in zip(us, ys):
        u[:] = 1e3
        y[:] = 1e3
    assert np.array_equal(asm.rhs(0.1, x), d)


def test_the_frozen_right_hand_side_is_the_right_hand_side():
    """Assembly.frozen_rhs (the solver's, without the check per call): bitwise rhs, counted
    in rhs_calls, on the default scenario and on the algebraic loop (where it is rhs)."""
    asm = _default()
    rng = np.random.default_rng(3)
    fast = asm.frozen_rhs()
    for t in (0.0, 0.15, 1.3):
        x = asm.initial_state() + 1e-5 * rng.standard_normal(asm.n_states)
        assert np.array_equal(fast(t, x), asm.rhs(t, x))
    assert asm.rhs_calls == 6
    loop = Assembly.from_scenario(Scenario.from_dict({
        "simulation": {"stop_time": 1.0, "step": 0.1},
        "components": {"a": {"fmu": "Adder", "parameters": {"offset": 1.0}},
                       "b": {"fmu": "Adder", "parameters": {"offset": 2.0}}},
        "connections": [{"from": "a.y", "to": "b.u"}, {"from": "b.y", "to": "a.u"}],
    }, name="loop"))
    assert loop.frozen_rhs() == loop.rhs


def test_an_implicit_method_with_the_assemblys_jacobian_matches_the_exact_solution(tmp_path):
    run = simulate_monolithic(oscillator(), tmp_path, method="Radau", rtol=1e-9, atol=1e-11)
    assert run.completed
    assert run.algorithm_stats["jacobians"] >= 1
    # the Jacobians' central differences are right-hand sides too (2 per state each)
    assert run.algorithm_stats["rhs_total"] >= (run.algorithm_stats["rhs_calls"]
                                                + 8 * run.algorithm_stats["jacobians"])
    res = run.results
    exact = exact_solution(M1, M2, res.time)
    assert np.max(np.abs(res["m1.x"] - exact[:, 0])) < 1e-6


def test_unknown_or_impossible_solver_settings_are_refused(tmp_path):
    from railcosim.master.errors import ScenarioError

    with pytest.raises(ScenarioError, match="jacobian 'exact' is not one of assembly, scipy"):
        simulate_monolithic(oscillator(), tmp_path, method="BDF", jacobian="exact")
    with pytest.raises(ScenarioError, match="rtol -1e-06 must be > 0"):
        simulate_monolithic(oscillator(), tmp_path, rtol=-1e-6)
    with pytest.raises(ScenarioError, match="max_step 0.0 s is not > 0"):
        simulate_monolithic(oscillator(), tmp_path, max_step=0.0)


def test_the_reference_is_dop853_at_rtol_1e6_and_the_old_one_stays_selectable(tmp_path):
    """The default solver and tolerances (analysis/monolithic's docstring says why) and the
    reference before issue 13, DOP853 at rtol 1e-8, atol 1e-10: on the oscillator both
    follow the exact solution, the old one more closely and with more right-hand sides."""
    new = simulate_monolithic(oscillator(), tmp_path / "new")
    old = simulate_monolithic(oscillator(), tmp_path / "old", rtol=1e-8, atol=1e-10)
    assert (new.algorithm_stats["method"], new.algorithm_stats["rtol"],
            new.algorithm_stats["atol"]) == ("DOP853", 1e-6, 1e-8)
    errors = []
    for run in (new, old):
        res = run.results
        errors.append(np.max(np.abs(res["m1.x"] - exact_solution(M1, M2, res.time)[:, 0])))
    assert errors[1] < errors[0] < 1e-5
    assert old.algorithm_stats["rhs_calls"] > new.algorithm_stats["rhs_calls"]


def test_end_step_settles_only_the_inputs_of_the_models_with_a_discrete_state():
    """Assembly.end_step advances the bogie's sliding mean as its end_step at the settled
    inputs of inputs_outputs does, with the evaluations its inputs need (bogie for the
    track's speed and position, its selected_outputs alone, track for the rails: not the
    bogie again for the track's forces, the track having no discrete state)."""
    a, b = _default(), _default()
    rng = np.random.default_rng(1)
    x0 = a.initial_state()
    for k, t in enumerate((0.0, 0.01, 0.02)):
        x = x0 + 1e-4 * k * rng.standard_normal(a.n_states)
        counted = _Counted(a)
        a.end_step(t, x)
        assert counted.calls == {"bogie": 0, "track": 1}
        assert counted.selected == {"bogie": [["vehicle.speed", "vehicle.position"]],
                                    "track": []}
        us, _ = b.inputs_outputs(t, x)
        for m, sl, u in zip(b.models, b.slices, us):
            m.end_step(t, x[sl], u)
    for ma, mb in zip(a.models, b.models):
        sa, sb = ma.discrete_state(), mb.discrete_state()
        assert (sa is None) == (sb is None)
        if sa is not None:
            assert sa["position"] == sb["position"]
            for key in sa["y_over_q_mean"]:
                assert np.array_equal(np.asarray(sa["y_over_q_mean"][key]),
                                      np.asarray(sb["y_over_q_mean"][key]))


@pytest.mark.slow
def test_the_default_tolerance_keeps_the_peak_guiding_force_of_the_flange_impact(tmp_path):
    """DOP853 at the default rtol 1e-6 against the reference before issue 13 (rtol 1e-8):
    the leading wheelset's peak guiding force through the first flange impacts of the 4.6 mm
    defect case (about 65 kN at 0.42 s) within 0.01 % (measured 2.6e-5 %), with fewer
    right-hand sides."""
    from railcosim.master import load_scenario

    runs = []
    for rtol in (1e-6, 1e-8):
        sc = load_scenario("y32_defect_4.6mm.toml")
        sc.simulation.stop_time = 0.5
        sc.output.signals = ["bogie.axle1.left.guiding_force", "bogie.axle1.right.guiding_force"]
        sc.output.decimation = 1
        kw = {} if rtol == 1e-6 else {"rtol": 1e-8, "atol": 1e-10}
        runs.append(simulate_monolithic(sc, tmp_path / f"r{rtol:g}", **kw))
    peaks = [float(np.max(np.maximum(r.results[sc.output.signals[0]],
                                     r.results[sc.output.signals[1]]))) for r in runs]
    assert peaks[1] > 50e3                       # through the flange impacts
    assert peaks[0] == pytest.approx(peaks[1], rel=1e-4)
    assert runs[0].algorithm_stats["rhs_calls"] < 0.8 * runs[1].algorithm_stats["rhs_calls"]
