"""The bogie model and FMU: equilibrium, symmetry, suspension terms, derailment stop."""

from __future__ import annotations

import numpy as np
import pytest

from railcosim.fmus.bogie import kernels as bogie_kernels
from railcosim.fmus.bogie import model as bogie_model
from railcosim.fmus.bogie.model import CoCoBogieModel, Y32BogieModel
from railcosim.fmus.bogie.suspension import primary_matrices
from railcosim.master import Scenario, load_scenario, simulate
from railcosim.master.scenario import find_scenario



def test_equilibrium_is_exact_on_a_centred_track():
    for cls in (Y32BogieModel, CoCoBogieModel):
        m = cls()
        d = m.derivatives(0.0, m.initial_state(), m.default_inputs())
        assert np.max(np.abs(d)) < 1e-9, cls.__name__
        y = m.outputs(0.0, m.initial_state(), m.default_inputs())
        names = [v.name for v in m.output_specs]
        q = m.p["static.axle_load"] / 2
        for i in range(1, m.n_wheelsets + 1):
            for side in ("left", "right"):
                assert y[names.index(f"axle{i}.{side}.force_vertical")] == pytest.approx(-q)


def test_primary_suspension_gives_mazilu_terms():
    """Mazilu 2009 eqs 1, 5, 7, 11: k_y per wheelset, k_psi_x = k_x b^2, k_psi_y = k_y a^2."""
    kx, ky, kz, a, b = 40e6, 6e6, 1.25e6, 1.28, 1.0
    k, _ = primary_matrices([a, -a], b, (kx, ky, kz), (0.0, 0.0, 0.0))
    fy, fyaw = 1, 5                       # frame y, yaw
    w1y, w1yaw = 6 + 1, 6 + 4             # wheelset 1 y, yaw
    assert k[fy, fy] == pytest.approx(2 * ky)                       # eq 1: 2 k_y y
    assert k[fyaw, fyaw] == pytest.approx(2 * kx * b**2 + 2 * ky * a**2)   # eq 5
    assert k[w1y, w1y] == pytest.approx(ky)                         # eq 7
    assert k[w1y, fyaw] == pytest.approx(-ky * a)                   # eq 7: (-1)^i a psi, i = 1
    assert k[w1yaw, w1yaw] == pytest.approx(kx * b**2)              # eq 11
    assert k[w1yaw, fyaw] == pytest.approx(-kx * b**2)
    assert np.allclose(k, k.T)


def test_independent_wheels_are_a_parameter_value():
    solid = Y32BogieModel()
    free = Y32BogieModel({"axle.torsional_stiffness": 0.0})
    x = solid.initial_state()
    x[solid._ispin[0]] = 1e-3            # twist the left wheel of axle 1
    u = solid.default_inputs()
    spin_acc = solid.n_q + solid._ispin
    assert solid.derivatives(0, x, u)[spin_acc[1]] > 0      # the axle drags the right wheel
    assert free.derivatives(0, x, u)[spin_acc[1]] == 0.0    # free wheels: no coupling


def _y32(amplitude: float, stop: float, kind: str = "defect") -> Scenario:
    sc = load_scenario(find_scenario("y32_defect_2.1mm"))
    sc.simulation.stop_time = stop
    track = sc.component("track").parameters
    track["irregularity.kind"] = kind
    track["irregularity.defect_lateral_amplitude"] = amplitude
    track["irregularity.defect_start"] = 2.0
    sc.output.signals = None
    return sc


def test_centred_bogie_on_perfect_track_stays_centred(fmu_dir, run_dir):
    run = simulate(_y32(0.0, 0.1, kind="none"), run_dir)
    assert run.completed, run.error
    res = run.results
    # the implicit interface iteration stops at a relative residual of 1e-6 of the interface
    # values; its rounding is not mirror-exact, so "centred" means picometres and micro-g
    for name in res.names:
        if "bogie" in name and name.endswith((".lateral", "yaw")):
            assert np.max(np.abs(res[name])) < 1e-12, name
        if "bogie" in name and name.endswith("lateral_acceleration"):
            assert np.max(np.abs(res[name])) < 1e-6, name
    # the interface tolerance on the rail height, 1e-9 m, times the Hertz stiffness
    # (1.2e9 N/m) allows about 1 N of noise in the wheel load
    q = res["bogie.axle1.left.vertical_load"]
    assert np.max(np.abs(q - 55e3)) < 5.0


def test_symmetric_defect_gives_mirrored_response(fmu_dir, run_dir):
    plus = simulate(_y32(2.1e-3, 0.3), run_dir / "p").results
    minus = simulate(_y32(-2.1e-3, 0.3), run_dir / "m").results
    y = plus["bogie.axle1.wheelset.lateral"]
    assert np.max(np.abs(y)) > 1e-3                      # the defect is felt
    # mirror-exact up to the implicit interface tolerance (relative 1e-6)
    assert np.allclose(y, -minus["bogie.axle1.wheelset.lateral"], rtol=0,
                       atol=1e-6 * np.max(abs(y)))
    for a, b in (("left", "right"), ("right", "left")):
        fa = plus[f"bogie.axle1.{a}.guiding_force"]
        fb = minus[f"bogie.axle1.{b}.guiding_force"]
        assert np.allclose(fa, fb, rtol=0, atol=1e-6 * np.max(np.abs(fa)) + 5.0), (a, b)


def test_large_defect_derails_and_stops_the_run(fmu_dir, run_dir):
    run = simulate(_y32(20e-3, 1.0), run_dir)
    assert run.stop_reason is not None and "bogie.derailment > 0.5" in run.stop_reason
    res = run.results
    assert res["bogie.derailment"][-1] == 1.0
    assert res.time[-1] < 1.0


def test_initial_lateral_start_keeps_both_wheels_loaded():
    # the large-amplitude start of the Hopf diagram: frame and wheelsets shifted 7 mm, each
    # wheelset lifted and rolled so that both wheels keep their static load
    m = Y32BogieModel({"initial.lateral": 7e-3})
    x = m.initial_state()
    y = m.outputs(0.0, x, m.default_inputs())
    for axle in (1, 2):
        left, right = (y[m.output_index(f"axle{axle}.{s}.tread_normal_force")]
                       for s in ("left", "right"))
        assert left == pytest.approx(right, rel=1e-9)
        assert y[m.output_index(f"axle{axle}.wheelset.lateral")] == pytest.approx(7e-3)
    # the linear forces still act about the centred equilibrium
    assert np.all(m.equilibrium == Y32BogieModel({}).initial_state())


def _run_with_y_over_q(m, high, start, end, step=0.01, to=8.0):
    """Outputs of the bogie ``m`` held at its centred equilibrium while it runs ``to`` [m] of
    track in steps of ``step`` [m], the leading left wheel's Y/Q set to ``high`` between
    ``start`` and ``end`` [m] of track (its own Y/Q elsewhere), each point accepted
    (``end_step``) after its outputs are read, as the FMU does.

    The Y/Q is replaced where the outputs kernel computes it: ``kernels.bogie_outputs``
    runs as its plain Python function (``py_func`` when compiled; its compiled callees
    stay compiled) with ``kernels.contact_diagnostics`` wrapped to overwrite that wheel's
    Y/Q row after computing it, so the y_over_q output, the sliding mean, the flag and the
    sample end_step adds all see the impact."""
    where = {"s": 0.0}
    diagnostics = bogie_kernels.contact_diagnostics
    calls = []

    def with_impact(forces, spin_torque, diag, side, nadal, unloaded, out):
        flag = diagnostics(forces, spin_torque, diag, side, nadal, unloaded, out)
        calls.append(1)
        if start - 1e-9 <= where["s"] <= end + 1e-9:
            out[bogie_kernels.RESULT_ROWS.index("y_over_q"), 0] = high
        return flag

    outputs = bogie_kernels.bogie_outputs
    x, u = m.initial_state(), m.default_inputs()
    rows = []
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(bogie_kernels, "contact_diagnostics", with_impact)
        patch.setattr(bogie_model, "bogie_outputs", getattr(outputs, "py_func", outputs))
        for k in range(int(round(to / step)) + 1):
            where["s"] = k * step
            t = where["s"] / m.speed
            rows.append(m.outputs(t, x, u))
            m.end_step(t, x, u)
    assert len(calls) == len(rows)          # every outputs call went through the wrapper
    return np.array(rows)


def test_derailment_trips_on_a_2m_mean_above_nadal_not_on_a_half_metre_impact():
    # the leading left wheel's Y/Q at 1.01 Nadal over 2 m of track (from 3 m on, when the
    # window is 2 m long already): its 2 m sliding mean
    # reaches 1.01 Nadal at the plateau's end and the flag trips; the same height over 0.5 m
    # reads about (0.5 x 1.01 N + 1.5 Y/Q0) / 2 = 0.27 N and does not
    m = Y32BogieModel({})
    nadal = m.contact.nadal
    i_flag, i_ratio = m.output_index("derailment"), m.output_index("max_nadal_ratio")
    i_mean = m.output_index("axle1.left.y_over_q_mean")
    static = m.outputs(0.0, m.initial_state(), m.default_inputs())[
        m.output_index("axle1.left.y_over_q")]
    long = _run_with_y_over_q(Y32BogieModel({}), 1.01 * nadal, 3.0, 5.0)
    assert long[:, i_mean].max() == pytest.approx(1.01 * nadal, rel=1e-9)
    assert long[:, i_ratio].max() == pytest.approx(1.01, rel=1e-9)
    tripped = np.flatnonzero(long[:, i_flag] == 1.0)
    # it trips only when (almost) the whole window is on the plateau, at 5 m of track
    assert tripped.size and tripped[0] * 0.01 == pytest.approx(5.0, abs=0.021)
    short = _run_with_y_over_q(Y32BogieModel({}), 1.01 * nadal, 3.0, 3.5)
    assert not short[:, i_flag].any()
    # (sampled every 10 mm, the trapezoids add half a step of ramp at each end: 0.51 m)
    assert short[:, i_mean].max() == pytest.approx(
        (0.51 * 1.01 * nadal + 1.49 * static) / 2.0, rel=1e-3)
    # length 0: the instantaneous Y/Q, which trips on the short impact too
    instant = _run_with_y_over_q(Y32BogieModel({"derailment.y_over_q_length": 0.0}),
                                 1.01 * nadal, 3.0, 3.5)
    assert instant[:, i_flag].any()


def test_the_bogie_has_no_mean_states_and_its_mean_is_the_discrete_state():
    m = Y32BogieModel({})
    assert m.n_states == 2 * m.n_q
    assert not any("mean" in v.name for v in m.state_specs)
    x, u = m.initial_state(), m.default_inputs()
    # before any accepted point the mean is the present Y/Q; outputs alone change nothing
    y = m.outputs(0.0, x, u)
    assert y[m.output_index("axle1.left.y_over_q_mean")] == y[m.output_index("axle1.left.y_over_q")]
    saved = m.discrete_state()
    for k in range(5):
        m.end_step(1e-3 * k, x, u)
    after = m.outputs(5e-3, x, u)
    m.set_discrete_state(saved)
    np.testing.assert_array_equal(m.outputs(0.0, x, u), y)
    for k in range(5):
        m.end_step(1e-3 * k, x, u)
    np.testing.assert_array_equal(m.outputs(5e-3, x, u), after)
    # the distance run is |track position| run: 4 ms at 66.22 m/s
    assert m.discrete_state()["y_over_q_mean"]["s"][-1] == pytest.approx(4e-3 * m.speed)


def test_derivatives_reuse_the_accelerations_of_outputs_at_the_same_point():
    """``outputs`` keeps its accelerations for ``derivatives`` at the exact same (t, x, u)
    (the monolithic right-hand side asks for both): bitwise what a fresh model computes, and
    a different input is not served from the kept point."""
    rng = np.random.default_rng(3)
    m, fresh = Y32BogieModel({"contact.profile": "linearised"}), Y32BogieModel(
        {"contact.profile": "linearised"})
    x = m.initial_state() + 1e-4 * rng.standard_normal(m.n_states)
    u = m.default_inputs() + 1e-4 * rng.standard_normal(len(m.input_specs))
    m.outputs(0.1, x, u)
    np.testing.assert_array_equal(m.derivatives(0.1, x, u), fresh.derivatives(0.1, x, u))
    u2 = u.copy()
    u2[0] += 1e-3
    np.testing.assert_array_equal(m.derivatives(0.1, x, u2), fresh.derivatives(0.1, x, u2))
    np.testing.assert_array_equal(m.derivatives(0.2, x, u), fresh.derivatives(0.2, x, u))
