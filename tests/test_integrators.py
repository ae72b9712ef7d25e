"""The FMUs' internal integrators (``railcosim.fmus.common.integrators``): the order and the
stiff stability of the Rosenbrock-W methods, their linear solves and finite-difference
Jacobian, and inside an FMU the bit-for-bit repetition of a step after a state restore.

The stiff test system is a two-degree-of-freedom mechanical system (unit masses) with the
structure of a wheelset on its creep forces: one lightly damped 5 Hz mode and one mode
damped so heavily (2e4 1/s on 1e6 1/s^2) that it splits into eigenvalues of -1.995e4 and
-50 rad/s, like the creep-damped wheel spin (-6.6e3 to -3.4e4 rad/s, issue 13).  It is
linear, so its exact solution is a matrix exponential.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

from railcosim.fmus.bogie.model import CoCoBogieModel, Y32BogieModel
from railcosim.fmus.common import integrators, kernels
from railcosim.fmus.common.fmu_base import ModelSlave
from railcosim.fmus.common.integrators import (
    ROS2,
    ROS34PW2,
    ROSENBROCK_METHODS,
    DenseW,
    SecondOrderW,
    fd_columns,
    rk4_step,
    rosenbrock_w_step,
)
from railcosim.fmus.locomotive.model import Locomotive060EAModel
from railcosim.fmus.track.elastic import ElasticTrackModel
from railcosim.master import load_scenario, simulate
from railcosim.master.scenario import find_scenario
from railcosim.master.component import Component, description_for
from railcosim.master.errors import ComponentError

_R = np.array([[np.cos(0.4), -np.sin(0.4)], [np.sin(0.4), np.cos(0.4)]])
K = _R @ np.diag([(2 * np.pi * 5.0) ** 2, 1e6]) @ _R.T     #: [1/s^2] stiffness per mass
C = _R @ np.diag([2.0, 2e4]) @ _R.T                       #: [1/s] damping per mass
A = np.block([[np.zeros((2, 2)), np.eye(2)], [-K, -C]])   #: dx/dt = A x, x = [q, v]
X0 = np.array([0.01, -0.02, 0.1, 0.0])                    #: [m, m, m/s, m/s]
Q, V = np.array([0, 1]), np.array([2, 3])
T_END = 0.2                                               #: [s]


def rhs(t, x):
    return A @ x


def integrate(method, n: int, jacobian: str, t_end: float = T_END) -> np.ndarray:
    """x(t_end) with n steps of ``method`` and W from the mechanical Jacobian ('mechanical':
    K and C, exact here), its damping block alone ('damping', the W-method case) or the
    dense exact one ('dense')."""
    h = t_end / n
    if jacobian == "dense":
        solve = DenseW(A, h, method.gamma)
    else:
        solve = SecondOrderW(4, Q, V, -K if jacobian == "mechanical" else None, -C, h,
                             method.gamma)
    x = X0.copy()
    for j in range(n):
        x = rosenbrock_w_step(method, rhs, j * h, x, h, solve)
    return x


def test_stiff_system_is_stiff():
    lam = np.linalg.eigvals(A)
    assert lam.real.min() < -1.9e4 and np.abs(lam.imag).max() > 30.0


@pytest.mark.parametrize("jacobian", ["mechanical", "damping"])
@pytest.mark.parametrize("method", [ROS2, ROS34PW2], ids=lambda m: m.name)
def test_order_of_convergence_on_the_stiff_system(method, jacobian):
    """Slope of the error at t = 0.2 s over h = 2 ms ... 0.25 ms (h lambda of the stiff mode
    -40 ... -5): the method's order, with the exact Jacobian and with the damping block
    alone (a W-method keeps its order whatever W holds)."""
    exact = scipy.linalg.expm(A * T_END) @ X0
    ns = (100, 200, 400, 800)
    errors = np.array([np.abs(integrate(method, n, jacobian) - exact).max() for n in ns])
    slopes = np.log2(errors[:-1] / errors[1:])
    assert np.all(np.abs(slopes - method.order) < 0.2), slopes
    assert errors[-1] < (1e-3 if method.order == 2 else 1e-6) * np.abs(X0).max()


def test_mechanical_solve_equals_the_dense_one():
    for method in ROSENBROCK_METHODS.values():
        a, b = integrate(method, 50, "mechanical"), integrate(method, 50, "dense")
        assert np.allclose(a, b, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("method", [ROS2, ROS34PW2], ids=lambda m: m.name)
def test_stable_at_h_lambda_minus_100_where_rk4_diverges(method):
    """h = 5 ms: h lambda = -100 on the stiff mode.  RK4 (stability limit -2.79) blows up;
    the L-stable Rosenbrock-W methods stay bounded, with the damping block as W too, and
    follow the slow motion (within 5 % of its largest state over the run)."""
    h, n = 5e-3, 40
    x = X0.copy()
    for j in range(n):
        x = rk4_step(rhs, j * h, x, h)
    assert not np.all(np.abs(x) < 1e10)
    exact = scipy.linalg.expm(A * n * h) @ X0
    scale = max(np.abs(scipy.linalg.expm(A * j * h) @ X0).max() for j in range(n + 1))
    for jacobian in ("mechanical", "damping"):
        y = integrate(method, n, jacobian, t_end=n * h)
        assert np.all(np.isfinite(y))
        assert np.abs(y - exact).max() < 0.05 * scale


def test_stability_function_is_l_stable():
    """The stability function R(h lambda), one step of dx/dt = lambda x from x = 1:
    |R| < 1 on the negative real axis down to h lambda = -1e8, -> 0 at the far end."""
    for method in ROSENBROCK_METHODS.values():
        for z in (-0.1, -1.0, -10.0, -100.0, -1e4, -1e8):
            lam = z / 1e-3
            solve = DenseW(np.array([[lam]]), 1e-3, method.gamma)
            r = rosenbrock_w_step(method, lambda t, x, lam=lam: lam * x, 0.0, np.ones(1),
                                  1e-3, solve)
            assert abs(r[0]) < 1.0, (method.name, z, r)
        assert abs(r[0]) < 1e-6


def explicit_part_factor(method, h_omega: float) -> float:
    """|R(i h omega)| of ``method`` with J = 0 (an oscillation the Jacobian leaves out)."""
    h = 1e-3
    lam = 1j * h_omega / h
    stages = np.zeros(method.stages, dtype=complex)
    for i in range(method.stages):
        xi = 1.0 + method.a[i, :i] @ stages[:i]
        stages[i] = h * method.gamma * (lam * xi + (method.c[i, :i] / h) @ stages[:i])
    return abs(1.0 + method.m @ stages)


def test_explicit_part_on_the_imaginary_axis():
    """What the module docstring states: with J = 0, ROS2 amplifies every oscillation,
    ROS34PW2 is stable up to |h omega| = 1.5 and not at 2."""
    assert all(explicit_part_factor(ROS2, y) > 1.0 for y in (0.25, 0.5, 1.0, 1.5))
    assert all(explicit_part_factor(ROS34PW2, y) < 1.0 for y in (0.25, 0.5, 1.0, 1.5))
    assert explicit_part_factor(ROS34PW2, 2.0) > 1.0


def test_fd_columns_of_a_nonlinear_function():
    def f(t, x):
        return np.array([np.sin(x[0]) * x[1], x[1] ** 2 + t, np.exp(x[2]) - x[0]])
    x = np.array([0.3, -1.2, 0.1])
    exact = np.array([[np.cos(0.3) * -1.2, np.sin(0.3), 0.0], [0.0, -2.4, 0.0],
                      [-1.0, 0.0, np.exp(0.1)]])
    cols, calls = fd_columns(f, 0.5, x, np.array([0, 2]), rows=np.array([0, 2]))
    assert calls == 3
    assert np.allclose(cols, exact[np.ix_([0, 2], [0, 2])], rtol=1e-6, atol=1e-7)


def test_rate_pairs_of_the_bogie():
    """Model.rate_pairs: d x[coordinates]/dt = x[rates] (the W matrix's position rows)."""
    model = Y32BogieModel()
    coords, rates = model.rate_pairs()
    assert len(coords) == len(rates) == 20
    x = model.initial_state() + 1e-4 * np.sin(np.arange(model.n_states))
    f = model.derivatives(0.0, x, model.default_inputs())
    assert np.array_equal(f[coords], x[rates])


H = 5e-4   #: [s] communication step of the FMU tests


def _bogie(fmu_paths, label: str, params: dict):
    desc = description_for(fmu_paths["Y32Bogie"])
    md_inputs = [v for v in desc.model_description.modelVariables if v.causality == "input"]
    in_vrs = [v.valueReference for v in md_inputs]
    starts = np.array([float(v.start or 0.0) for v in md_inputs])
    out_vrs = [desc.variables[n].vr for n in desc.names("output")]
    rhs_vr = desc.variables["diagnostics.rhs_calls"].vr
    comp = Component(label, desc)
    comp.instantiate(0.0)
    comp.set_parameters({"coupling.step_end_inputs": "*", "coupling.input_order": 1,
                         **params})
    comp.set_reals(in_vrs, starts)
    comp.exit_initialization()
    return comp, in_vrs, starts, out_vrs, rhs_vr


def _inputs(starts: np.ndarray, k: int) -> np.ndarray:
    wave = np.sin(0.7 * k + np.arange(len(starts)))
    return starts * (1.0 + 1e-3 * wave) + 1e-6 * wave


@pytest.mark.parametrize(("method", "jacobian"), [("ros2", "damping"), ("ros34pw2", "damping"),
                                                 ("ros34pw2", "mechanical"),
                                                 ("ros34pw2", "full")])
def test_repeated_step_after_restore_is_bit_identical(fmu_paths, method, jacobian):
    """The implicit master's pattern: save the state, step, restore, step again with other
    inputs (a trial), restore, step with the first inputs: the outputs equal the first
    step's bit for bit, over Jacobian refreshes (interval 2 H), for every form of the
    Jacobian; the trials after the first pay no new Jacobian (stages per trial only)."""
    comp, in_vrs, starts, out_vrs, rhs_vr = _bogie(
        fmu_paths, f"ros_restore_{method}_{jacobian}",
        {"solver.method": method, "solver.step": H, "solver.jacobian": jacobian,
         "solver.jacobian_interval": 2 * H})
    stages = ROSENBROCK_METHODS[method].stages
    try:
        for k in range(5):
            comp.set_reals(in_vrs, _inputs(starts, k + 1))
            comp.do_step(k * H, H)
        for k in range(5, 9):                  # refreshes at k = 6 and 8
            state = comp.get_state()
            comp.set_reals(in_vrs, _inputs(starts, k + 1))
            comp.do_step(k * H, H)
            first = np.array(comp.get_reals(out_vrs))
            calls = comp.get_reals([rhs_vr])[0]
            comp.set_state(state)
            comp.set_reals(in_vrs, _inputs(starts, k + 50))
            comp.do_step(k * H, H)
            other = np.array(comp.get_reals(out_vrs))
            assert comp.get_reals([rhs_vr])[0] - calls == stages
            comp.set_state(state)
            comp.set_reals(in_vrs, _inputs(starts, k + 1))
            comp.do_step(k * H, H)
            again = np.array(comp.get_reals(out_vrs))
            comp.free_state(state)
            assert np.any(other != first), "the trial inputs change nothing: proves nothing"
            assert first.tobytes() == again.tobytes()
    finally:
        comp.close()


#: outputs of the bogie compared, each continuous: [m, m, N, N]
COMPARED = ("axle1.wheelset.lateral", "axle1.wheelset.vertical", "axle1.left.force_lateral",
            "axle1.right.force_vertical")


def _smooth_inputs(starts: np.ndarray, t: float) -> np.ndarray:
    """Inputs at t [s]: the start values varied by a 5 Hz sine of 1 % (plus 1e-4 in their
    SI units), a different phase for each input."""
    wave = np.sin(2 * np.pi * 5.0 * t + np.arange(len(starts)))
    return starts * (1.0 + 1e-2 * wave) + 1e-4 * wave


def test_rosenbrock_in_the_bogie_fmu_converges_to_rk4(fmu_paths):
    """The Y32 bogie FMU alone on moving rails (inputs): ros34pw2's outputs over 20 ms
    converge to those of RK4 at 0.05 ms (the reference): the error falls by at least 3 from
    2.5e-4 to 1.25e-4 s (measured 3.5-8: the order 3 not yet asymptotic at these steps), to
    within 1 % of each output's range at 1.25e-4 s.  (On rails
    that are inputs, without the track's compliance, the wheelset's vertical motion on its
    Hertz springs is not resolved at 0.5 ms; coupled to the track it is: see
    test_defect_scenario_peak_guiding_force.)"""
    desc = description_for(fmu_paths["Y32Bogie"])
    names = desc.names("output")
    cols = [names.index(n) for n in COMPARED]
    rows = {}
    for method, step in (("rk4", 5e-5), ("ros34pw2", 2.5e-4), ("ros34pw2", 1.25e-4)):
        comp, in_vrs, starts, out_vrs, _ = _bogie(
            fmu_paths, f"ros_vs_rk4_{method}_{step}",
            {"solver.method": method, "solver.step": step})
        try:
            out = []
            for k in range(40):
                comp.set_reals(in_vrs, _smooth_inputs(starts, (k + 1) * H))
                comp.do_step(k * H, H)
                out.append(comp.get_reals(out_vrs))
        finally:
            comp.close()
        rows[step] = np.array(out)[:, cols]
    ref = rows[5e-5]
    span = ref.max(axis=0) - ref.min(axis=0)
    assert np.all(span > 0)
    coarse, fine = (np.abs(rows[s] - ref).max(axis=0) / span for s in (2.5e-4, 1.25e-4))
    assert np.all(coarse >= 3.0 * fine), (coarse, fine)
    assert np.all(fine < 0.01), fine


def test_defect_scenario_peak_guiding_force(tmp_path, fmu_dir):
    """scenarios/y32_defect_4.6mm.toml (flange contact) to 0.3 s: ros34pw2 with one internal
    step per 0.5 ms communication step gives the peak guiding force of RK4 at 0.25 ms within
    0.2 % (both within 0.05 % of the monolithic reference, benchmarks/integrators.py)."""
    peaks = {}
    for method, step in (("rk4", 2.5e-4), ("ros34pw2", 5e-4)):
        sc = load_scenario(find_scenario("y32_defect_4.6mm"))
        sc.simulation.stop_time = 0.3
        sc.simulation.solver_step = None
        for comp in sc.components:
            comp.parameters.update({"solver.method": method, "solver.step": step})
        run = simulate(sc, tmp_path / method)
        assert run.completed, run.error
        res = run.results
        peaks[method] = float(np.max(np.maximum(res["bogie.axle1.left.guiding_force"],
                                                res["bogie.axle1.right.guiding_force"])))
    assert peaks["rk4"] > 1e4           # flange contact: the hard case
    assert abs(peaks["ros34pw2"] / peaks["rk4"] - 1.0) < 2e-3, peaks


@pytest.mark.parametrize(("name", "value", "words"), [
    ("solver.jacobian_interval", -0.01, ("allowed range", "[0, 1000] s")),
    ("solver.jacobian", "exact", ("'damping'", "'mechanical'", "'full'")),
    ("solver.method", "ros3", ("'rk4'", "'ros2'", "'ros34pw2'")),
])
def test_bad_solver_parameter_names_itself_and_its_range(fmu_paths, name, value, words):
    comp = Component(f"bad_{name}", description_for(fmu_paths["Y32Bogie"]))
    try:
        comp.instantiate(0.0)
        comp.set_parameters({name: value})
        with pytest.raises(ComponentError):
            comp.exit_initialization()
    finally:
        comp.close()
    errors = [m for m in comp.messages if m.startswith("[ERROR]")]
    assert errors and name in errors[0] and repr(value) in errors[0], comp.messages
    assert all(w in errors[0] for w in words), errors[0]


#: the models that hand a compiled integrator their derivatives kernel
LOOP_MODELS = (Y32BogieModel, CoCoBogieModel, ElasticTrackModel, Locomotive060EAModel)
#: (solver.method, solver.jacobian): every step rule, every form of the Rosenbrock-W solve
LOOP_METHODS = (("rk4", "damping"), ("heun", "damping"), ("euler", "damping"),
                ("ros2", "mechanical"), ("ros34pw2", "damping"), ("ros34pw2", "full"))


def _slave(model_class, method: str, jacobian: str, compiled_loop: bool) -> ModelSlave:
    """An in-process FMU slave of ``model_class`` (what the build wraps), initialised with
    4 internal steps per 1 ms doStep, quadratic input interpolation, half of the inputs
    stamped at the step end; ``compiled_loop`` False: the Python loop (the reference)."""
    slave = type(f"{model_class.__name__}Slave", (ModelSlave,),
                 {"model_class": model_class})(instance_name="loop")
    names = [v.name for v in slave._proto.input_specs]
    slave._pvals.update({"solver.method": method, "solver.jacobian": jacobian,
                         "solver.step": 2.5e-4, "solver.jacobian_interval": 2e-3,
                         "coupling.input_order": 2,
                         "coupling.step_end_inputs": ",".join(names[::2])})
    slave.setup_experiment(0.0)
    slave.exit_initialization_mode()
    slave._compiled_loop = compiled_loop
    return slave


def _counted(derivatives, calls: list):
    """``derivatives`` appending the time of every call to ``calls``."""
    def counted(t, x, u):
        calls.append(t)
        return derivatives(t, x, u)
    return counted


@pytest.mark.parametrize("model_class", LOOP_MODELS, ids=lambda c: c.__name__)
@pytest.mark.parametrize(("method", "jacobian"), LOOP_METHODS)
def test_compiled_loop_equals_the_python_loop(model_class, method, jacobian):
    """The whole integration of a doStep as one kernel call (``integrators.explicit_steps``,
    ``rosenbrock_steps``, the inputs interpolated inside) gives the state of the Python loop
    over the step rules to 1e-12 relative (measured: bit for bit) after 5 doSteps with
    varying inputs (Jacobian refreshes included), makes no Python derivatives call between
    the Jacobians, and counts the same derivative calls.  In the mode of this process
    (compiled, or RAILCOSIM_NUMBA=0: test_compiled_loop_interpreted)."""
    assert kernels.COMPILED == (os.environ.get("RAILCOSIM_NUMBA", "1") != "0")
    assert hasattr(integrators.explicit_steps, "py_func") == kernels.COMPILED
    states, calls = [], []
    for compiled_loop in (False, True):
        slave = _slave(model_class, method, jacobian, compiled_loop)
        model = slave._model
        python_calls = []
        model.derivatives = _counted(model.derivatives, python_calls)
        x0, u0 = slave._x.copy(), slave._u.copy()
        for k in range(5):
            wave = np.sin(0.7 * k + np.arange(len(u0)))
            slave._u[:] = u0 * (1.0 + 1e-3 * wave) + 1e-4 * wave
            jac_calls = slave._rhs_calls
            assert slave.do_step(k * 1e-3, 1e-3)
            stages = 4 * integrators.RHS_PER_STEP[method]
            assert slave._rhs_calls - jac_calls >= stages
            if compiled_loop:       # every Python call made is a Jacobian column
                assert len(python_calls) == slave._rhs_calls - jac_calls - stages
            python_calls.clear()
        assert np.any(slave._x != x0), "the steps moved nothing: proves nothing"
        states.append(slave._x.copy())
        calls.append(slave._rhs_calls)
    python, compiled = states
    assert calls[0] == calls[1]
    assert np.all(np.abs(compiled - python) <= 1e-12 * np.abs(python)), \
        np.max(np.abs(compiled - python) / np.maximum(np.abs(python), 1e-300))


def test_compiled_loop_interpreted():
    """test_compiled_loop_equals_the_python_loop in a fresh interpreter with
    RAILCOSIM_NUMBA=0: the same loop functions run as plain Python and agree too."""
    root = Path(__file__).resolve().parent.parent
    env = {**os.environ, "RAILCOSIM_NUMBA": "0"}
    done = subprocess.run([sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider",
                           str(Path(__file__)), "-k", "compiled_loop_equals"],
                          cwd=root, env=env, capture_output=True, text=True, timeout=900)
    cases = len(LOOP_MODELS) * len(LOOP_METHODS)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    assert f"{cases} passed" in done.stdout, done.stdout[-3000:]
