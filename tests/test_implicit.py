"""Direct tests of the implicit interface solve (``railcosim.master.implicit``): convergence
on a stiff two-FMU case against the closed-form solution, the step halving, the error paths.

The halving tests drive ``ImplicitInterface`` itself on two small Python components (a ball
and a Hertzian floor, or a floor whose force jumps), standing in for FMUs behind the same
``Exchange``: their force laws are chosen to make Newton fail, which the test FMUs (linear)
cannot.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from railcosim.fmus.testing.oscillator import exact_solution
from railcosim.master import CosimError, Scenario, simulate
from railcosim.master.algorithms import ALGORITHMS, CouplingAlgorithm
from railcosim.master.component import RealBatch, VariableInfo
from railcosim.master.exchange import Exchange
from railcosim.master.implicit import ImplicitInterface
from railcosim.master.system import Connection, System

# -- a stiff two-FMU case: the two-mass oscillator with a coupling spring of 1e4 N/m -------
#: mass 1 [kg, N/m, m]; the ground springs differ, so the coupling spring carries a force
STIFF_M1 = {"mass": 1.0, "stiffness": 1.0, "x0": 1.0}
#: mass 2 and the coupling spring kc = 1e4 N/m: sqrt(kc (1/m1 + 1/m2)) = 141 rad/s, so
#: omega H = 2.8, 1.4, 0.71 at the steps below, beyond the explicit schemes' stability
STIFF_M2 = {"mass": 1.0, "stiffness": 4.0, "x0": 1.0, "coupling_stiffness": 1e4}


def stiff_oscillator(step: float, algorithm: str) -> Scenario:
    return Scenario.from_dict({
        "simulation": {"stop_time": 1.0, "step": step, "algorithm": algorithm,
                       "solver_step": 1e-3},
        "components": {"m1": {"fmu": "OscillatorMass", "parameters": STIFF_M1},
                       "m2": {"fmu": "OscillatorCoupling", "parameters": STIFF_M2}},
        "connections": [{"from": "m1.x", "to": "m2.x_other"},
                        {"from": "m1.v", "to": "m2.v_other"},
                        {"from": "m2.force", "to": "m1.force"}],
    }, name="stiff_oscillator")


def test_implicit_converges_at_second_order_on_a_stiff_coupling(fmu_dir, run_dir):
    """Every input linear over the step and consistent at its end (trapezoidal on the
    interface): global error O(H^2) against the matrix exponential, where Gauss-Seidel at
    the finest of the steps diverges."""
    steps = [0.02, 0.01, 0.005]
    errors = []
    for h in steps:
        run = simulate(stiff_oscillator(h, "implicit"), run_dir / f"imp{h}")
        assert run.completed, run.error
        assert run.algorithm_stats["halvings"] == 0
        res = run.results
        exact = exact_solution(STIFF_M1, STIFF_M2, res.time)
        errors.append(np.max(np.abs(res["m1.x"] - exact[:, 0])))
    observed = np.log(np.array(errors[:-1]) / errors[1:]) / np.log(2.0)
    assert np.all(np.abs(observed - 2.0) <= 0.3), (errors, observed)
    assert errors[-1] < 0.02                        # [m], of an amplitude of 1 m
    gs = simulate(stiff_oscillator(steps[-1], "gauss-seidel"), run_dir / "gs")
    assert not gs.completed or np.max(np.abs(gs.results["m1.x"])) > 1e3


def test_registry_holds_the_implicit_solve_behind_the_common_interface():
    assert ALGORITHMS["implicit"] is ImplicitInterface
    for cls in ALGORITHMS.values():
        assert isinstance(cls, CouplingAlgorithm), cls
    assert ImplicitInterface.input_order == 1


# -- small Python components behind the Exchange -------------------------------------------
class _Description:
    """What ``System`` and ``Exchange`` read of an FMU: variables with vr, causality, unit."""

    def __init__(self, variables: list[tuple[str, str, str]]):
        self.variables = {name: VariableInfo(name, vr, "Real", causality, unit, "")
                          for vr, (name, causality, unit) in enumerate(variables)}

    def names(self, causality: str) -> list[str]:
        return [n for n, v in self.variables.items() if v.causality == causality]


class _Stub:
    """The calls of ``Component`` the implicit solve makes, on a value array by vr."""

    def __init__(self, n: int):
        self.values = np.zeros(n)

    def get_reals(self, vrs):
        self.refresh()
        return [float(self.values[i]) for i in vrs]

    def set_reals(self, vrs, values):
        self.values[list(vrs)] = values

    def get_state(self):
        return self.values.copy(), self.state()

    def set_state(self, state):
        self.values[:] = state[0]
        self.restore(state[1])

    def free_state(self, state):
        pass

    def batch(self, vrs):
        return RealBatch(vrs)

    def get(self, batch):
        batch.values[:] = self.get_reals(batch.vrs)
        return batch.values

    def put(self, batch):
        self.set_reals(batch.vrs, batch.values)

    def refresh(self):
        pass

    def state(self):
        return None

    def restore(self, state):
        pass


class _Ball(_Stub):
    """m x'' = F - m g: force F [N] in (vr 0, varying linearly over the step from its value
    at the start to the one set), height x [m] (vr 1) and velocity v [m/s] (vr 2) out."""

    def __init__(self, mass: float, gravity: float, x0: float):
        super().__init__(4)                              # vr 3: an input it ignores
        self.m, self.g = mass, gravity
        self.x, self.v, self.f0 = x0, 0.0, None
        self.steps: list[tuple[float, float]] = []       # every doStep (t, h), trials too
        self.refresh()

    def do_step(self, t, h):
        self.steps.append((t, h))
        f1 = self.values[0]
        f0 = f1 if self.f0 is None else self.f0
        self.x += self.v * h + h * h * ((f0 / 3 + f1 / 6) / self.m - self.g / 2)
        self.v += h * ((f0 + f1) / (2 * self.m) - self.g)
        self.f0 = f1

    def refresh(self):
        self.values[1:3] = self.x, self.v

    def state(self):
        return self.x, self.v, self.f0

    def restore(self, state):
        self.x, self.v, self.f0 = state


class _Floor(_Stub):
    """Contact force [N] (vr 1) of the height x [m] (vr 0): ``law(-x)`` for x < 0, else 0;
    and ``level(t)`` [m] (vr 2), a function of time alone (a track's design geometry)."""

    def __init__(self, law, level=None):
        super().__init__(3)
        self.law, self.level, self.t = law, level, 0.0

    def do_step(self, t, h):
        self.t = t + h

    def refresh(self):
        x = self.values[0]
        self.values[1] = self.law(-x) if x < 0 else 0.0
        self.values[2] = self.level(self.t) if self.level is not None else 0.0

    def state(self):
        return self.t

    def restore(self, state):
        self.t = state


BALL_MASS, GRAVITY, DROP = 1000.0, 10.0, 0.0437      # [kg], [m/s^2], [m]: 0.93 m/s at impact
HERTZ = 1e9                                          # [N/m^1.5]: F = HERTZ * depth**1.5


def hertz(depth):
    return HERTZ * depth ** 1.5


def ball_on_floor(law, step: float, n_steps: int, x0: float = DROP, level=None, **solver):
    """Drop the ball from ``x0`` [m] on the floor with the implicit solve (ball first: the
    floor's force is the lagged input, and its ``level(t)`` [m] too when given); heights
    [m] at the communication points and the solver."""
    connections = [Connection("ball", "x", "floor", "x"),
                   Connection("floor", "force", "ball", "force")]
    if level is not None:
        connections.append(Connection("floor", "level", "ball", "level"))
    system = System({"ball": _Description([("force", "input", "N"), ("x", "output", "m"),
                                           ("v", "output", "m/s"), ("level", "input", "m")]),
                     "floor": _Description([("x", "input", "m"), ("force", "output", "N"),
                                            ("level", "output", "m")])},
                    connections=connections)
    exchange = Exchange(system, {"ball": _Ball(BALL_MASS, GRAVITY, x0),
                                 "floor": _Floor(law, level)})
    exchange.read_all()
    exchange.write_all()
    solver = ImplicitInterface(exchange, ["ball", "floor"], system, **solver)
    x = exchange.index("ball", "x")
    heights = [exchange.values[x]]
    for k in range(n_steps):
        solver.step(k * step, step)
        heights.append(exchange.values[x])
    return np.array(heights), solver


def accepted_steps(calls: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """The (t, h) the solve accepted, from a component's doStep calls: the trials of one
    step repeat its (t, h); an accepted step is followed by one that starts at its end, a
    rejected one by its first half."""
    steps = [c for k, c in enumerate(calls) if k == 0 or c != calls[k - 1]]
    return [(t, h) for k, (t, h) in enumerate(steps)
            if k + 1 == len(steps) or abs(steps[k + 1][0] - (t + h)) < 1e-9 * h]


def test_step_halving_where_newton_fails_keeps_the_answer():
    """One Newton iteration a step is too few at H = 1 ms through the Hertzian impact: the
    solve halves those steps, and the run is bit for bit the run that takes the same
    substeps directly with a converging Newton (the rollback restores every state), and
    follows the impact's reference solution.  Both rebuild the whole Jacobian on every
    stall (``broyden_first=False``, ``skip_exogenous=False``), so that it depends on the
    iterate alone, not on what the failed attempts that only the halving run makes saw
    (their rank-one updates, the force they found to change)."""
    h, n = 1e-3, 200                                 # [s]: one bounce
    rebuild = dict(broyden_first=False, skip_exogenous=False)
    heights, solver = ball_on_floor(hertz, h, n, max_iterations=1, **rebuild)
    stats = solver.stats()
    accepted = accepted_steps(solver.exchange.components["ball"].steps)
    assert stats["halvings"] > 0 and stats["steps"] == n
    assert len(accepted) == n + stats["halvings"]   # each halving: two halves for one step
    # the same substeps taken directly with the default Newton: no halving, same answer
    _, direct = ball_on_floor(hertz, h, 0, **rebuild)
    for t, dt in accepted:
        direct.step(t, dt)
    assert direct.stats()["halvings"] == 0
    assert direct.exchange.values[direct.exchange.index("ball", "x")] == heights[-1]
    # against the impact solved to 1e-12 (the ball rebounds elastically)
    ref = bounce_reference(n, h)
    assert heights.min() == pytest.approx(ref.min(), rel=5e-3)   # depth 4.28 mm
    assert np.max(np.abs(heights - ref)) < 0.01 * DROP


def test_a_step_it_cannot_solve_is_a_cosim_error_naming_the_input():
    """The ball resting on a floor that pushes with four times its weight once touched and
    not at all otherwise: with the force F at the step's end, the ball ends at
    x = h**2 (F / (6 m) - g / 2), below the floor (F = 0 is wrong) and above it for
    F = 4 m g (so is that): no consistent force at any step, CosimError after H / 16."""
    with pytest.raises(CosimError) as err:
        ball_on_floor(lambda depth: 4 * BALL_MASS * GRAVITY, 1e-3, 10, x0=0.0)
    msg = str(err.value)
    assert "did not converge" in msg and "16 substeps" in msg and "ball.force" in msg
    assert "t = 0 s" in msg and "\n" not in msg


def adder_loop() -> Scenario:
    """a1.y = a2.y + 1 and a2.y = a1.y + 1: no solution, the interface Jacobian is 0."""
    return Scenario.from_dict({
        "simulation": {"stop_time": 1.0, "step": 0.1, "algorithm": "implicit"},
        "components": {"a1": {"fmu": "Adder", "parameters": {"offset": 1.0}},
                       "a2": {"fmu": "Adder", "parameters": {"offset": 1.0}}},
        "connections": [{"from": "a1.y", "to": "a2.u"}, {"from": "a2.y", "to": "a1.u"}],
    }, name="adder_loop")


def test_a_loop_without_solution_fails_the_run_keeping_its_rows(fmu_dir, run_dir):
    run = simulate(adder_loop(), run_dir)
    assert not run.completed and run.steps == 0
    assert "did not converge" in run.error and "a1.u" in run.error
    assert "singular" in run.error and "\n" not in run.error
    assert run.algorithm_stats["halvings"] == 4
    assert len(run.results) == 1                    # the initial point is kept


def test_an_fmu_failing_in_a_trial_fails_the_run_naming_it(fmu_dir, run_dir):
    sc = stiff_oscillator(0.01, "implicit")
    sc.components[0].parameters["fail_after"] = 0.5
    run = simulate(sc, run_dir)
    assert not run.completed
    assert "m1" in run.error and "t = 0.5" in run.error and "requested failure" in run.error
    res = run.results
    assert res.time[-1] == pytest.approx(0.5) and len(res) == 51
    assert np.all(np.isfinite(res.data))


def test_no_lagged_connection_is_refused_with_the_reason(fmu_dir, run_dir):
    """Stepping m2 after m1 with only m1 -> m2 connections leaves nothing to iterate."""
    sc = stiff_oscillator(0.01, "implicit")
    sc.connections = sc.connections[:2]
    run = simulate(sc, run_dir)
    assert not run.completed and "no connection goes back" in run.error


# -- fewer trials per step (issue 13, item 3) -------------------------------------------------
def test_the_quadratic_predictor_takes_a_quadratic_interface_in_one_trial_a_step():
    """The floor's level, a quadratic of time alone (0.01 + 10 t^2 m; the ball in the air,
    so the force stays 0): from the fourth step on (three accepted values to extrapolate)
    the quadratic predictor hits it to round-off, one trial a step, where the linear one
    misses it by 20 H^2 = 2e-5 m, hundreds of tolerances, and takes two; both accept the
    same level to the tolerance.  The first step: the predictor, one finite difference
    per lagged input, the Newton step."""
    def level(t):
        return 0.01 + 10.0 * t * t                       # [m] of t [s]

    trials, accepted = {}, {}
    for order in (1, 2):
        _, solver = ball_on_floor(lambda depth: 0.0, 1e-3, 40, x0=1.0, level=level,
                                  predictor="polynomial", predictor_order=order)
        trials[order] = solver.step_trials
        ex = solver.exchange
        accepted[order] = ex.values[ex.index("floor", "level")]
    assert trials[2][0] == 1 + 2 + 1
    assert trials[2][3:] == [1] * 37, trials[2]
    assert trials[1][3:] == [2] * 37, trials[1]
    assert accepted[1] == pytest.approx(level(0.04), rel=1e-6)
    assert accepted[2] == pytest.approx(level(0.04), rel=1e-6)


def test_the_autoregressive_predictor_follows_a_vibration_the_quadratic_misses():
    """The floor's level vibrating at 1 rad per step (1 mm at 1000 rad/s about 0.01 m,
    H = 1 ms; the ball in the air): the quadratic extrapolation misses it by about a
    millimetre every step and takes two trials; the autoregressive predictor (the
    default: order 6, fitted to 16 steps) hits it to round-off once its 22 steps are
    accepted and the quadratic's running error lets it depart from it (ar_clip), one
    trial a step from there; with ar_clip = 0 it is the quadratic.  All accept the level
    to the tolerance."""
    def level(t):
        return 0.01 + 1e-3 * np.sin(1000.0 * t)            # [m] of t [s]

    trials, accepted, solvers = {}, {}, {}
    for name, options in (("quadratic", {"predictor": "polynomial"}),
                          ("autoregressive", {}), ("clipped", {"ar_clip": 0.0})):
        _, solver = ball_on_floor(lambda depth: 0.0, 1e-3, 60, x0=1.0, level=level,
                                  **options)
        trials[name], solvers[name] = solver.step_trials, solver
        ex = solver.exchange
        accepted[name] = ex.values[ex.index("floor", "level")]
    assert solvers["autoregressive"].predictor == "autoregressive"
    assert trials["quadratic"][3:] == [2] * 57, trials["quadratic"]
    assert trials["autoregressive"][:22] == trials["quadratic"][:22]
    assert trials["autoregressive"][22:] == [1] * 38, trials["autoregressive"]
    assert trials["clipped"] == trials["quadratic"]
    for name in trials:
        assert accepted[name] == pytest.approx(level(0.06), rel=1e-6)


def test_columns_of_inputs_no_iterate_changes_are_skipped_after_the_first_build():
    """The floor's level, a function of time alone, is found exogenous by the first
    finite-difference build (so is the force, the ball still in the air, until an iterate
    changes it at the impact); the later builds (one Newton iteration a step: the halved
    steps of the impact rebuild the Jacobian) perturb the force alone, and the bounce is
    the same to 1e-9 m."""
    def level(t):
        return 1e-3 * np.sin(50 * t)                     # [m] of t [s]

    heights, solver = ball_on_floor(hertz, 1e-3, 200, level=level, skip_exogenous=True,
                                    max_iterations=1)
    stats = solver.stats()
    assert list(solver.exogenous) == [False, True]
    assert stats["jacobian_builds"] >= 2
    assert stats["jacobian_trials"] == 2 + (stats["jacobian_builds"] - 1)
    reference, full = ball_on_floor(hertz, 1e-3, 200, level=level, skip_exogenous=False,
                                    max_iterations=1)
    assert full.stats()["jacobian_trials"] == 2 * full.stats()["jacobian_builds"]
    assert np.max(np.abs(heights - reference)) < 1e-9


def test_the_residual_criterion_gives_the_old_solves_bounce():
    """The Hertzian bounce with the old solve (linear predictor, every column by finite
    differences, a rebuild on every stall, Broyden's update unscaled) and the default's
    predictor and Jacobian with the residual criterion (the default of 69c5730: quadratic
    predictor, exogenous columns skipped, a scaled rank-one update before a rebuild): the
    same heights to 1e-7 of the drop height (measured 1.3e-9), no more Jacobian builds.
    The trials they save are measured on the bogie and the track by
    ``benchmarks/trials.py``; this single contact needs 1.16 a step with either."""
    old = dict(predictor_order=1, skip_exogenous=False, broyden_first=False,
               scaled_broyden=False, criterion="residual")
    h_old, s_old = ball_on_floor(hertz, 1e-3, 200, **old)
    h_new, s_new = ball_on_floor(hertz, 1e-3, 200, criterion="residual")
    assert s_new.stats()["jacobian_builds"] <= s_old.stats()["jacobian_builds"]
    assert s_new.stats()["halvings"] == s_old.stats()["halvings"] == 0
    assert np.max(np.abs(h_new - h_old)) < 1e-7 * DROP


def bounce_reference(n: int, step: float) -> np.ndarray:
    """Heights [m] of the ball's Hertzian impact at n + 1 points ``step`` [s] apart,
    solved to 1e-12 (the ball rebounds elastically)."""
    t = np.arange(n + 1) * step
    ref = solve_ivp(lambda _, y: [y[1], (hertz(-y[0]) if y[0] < 0 else 0.0) / BALL_MASS
                                  - GRAVITY], (0.0, t[-1]), [DROP, 0.0], t_eval=t,
                    method="DOP853", rtol=1e-12, atol=1e-14, max_step=1e-5)
    return ref.y[0]


def test_the_effect_criterion_keeps_the_bounce_in_fewer_trials():
    """The default (``criterion = "effect"``, effect_rtol 1e-4) against the residual
    criterion on the Hertzian bounce: its largest height error against the reference
    within 1 % of the residual criterion's (measured 9.163e-4 against 9.123e-4 of the drop
    height, the co-simulation's own error at H = 1 ms), in fewer trials (224 against 231),
    some steps accepted linearly implicitly, each within its effect tolerance.  Judging
    the force's effect on the ball's position alone would not hold it: one step's force
    error hardly moves a 1000 kg mass, and such a criterion, fooled at the impact by the
    Jacobian from the flight, gave 65 times the error (5.9e-2); the input corrections are
    judged too (module docstring)."""
    n, h = 200, 1e-3
    ref = bounce_reference(n, h)
    h_res, s_res = ball_on_floor(hertz, h, n, criterion="residual")
    h_eff, s_eff = ball_on_floor(hertz, h, n)
    assert s_eff.criterion == "effect"
    err_res = np.max(np.abs(h_res - ref))
    err_eff = np.max(np.abs(h_eff - ref))
    assert err_res < 1e-3 * DROP
    assert err_eff <= 1.01 * err_res, (err_eff / DROP, err_res / DROP)
    assert s_eff.stats()["trials"] < s_res.stats()["trials"]
    assert s_eff.effects and max(s_eff.effects) <= 1.0
    assert s_eff.stats()["halvings"] == 0


def test_a_linearly_implicit_step_takes_an_exogenous_interface_in_one_trial():
    """The floor's level (0.01 + 10 t^2 m, the ball in the air) with the linear predictor,
    which misses it by 20 H^2 = 2e-5 m: once that is within the effect tolerance
    (effect_rtol 1e-3 times the level, from t = 0.03 s) the step is accepted after its
    first trial, corrected by the Newton step (the level's row of the Jacobian is the
    identity's, so the correction is exact), where the residual criterion steps again:
    two trials a step.  Both accept the level to round-off."""
    def level(t):
        return 0.01 + 10.0 * t * t                       # [m] of t [s]

    trials, accepted = {}, {}
    for criterion in ("residual", "effect"):
        _, solver = ball_on_floor(lambda depth: 0.0, 1e-3, 40, x0=1.0, level=level,
                                  predictor_order=1, criterion=criterion,
                                  effect_rtol=1e-3)
        trials[criterion] = solver.step_trials
        ex = solver.exchange
        accepted[criterion] = ex.values[ex.index("floor", "level")]
    assert trials["residual"][3:] == [2] * 37, trials["residual"]
    assert trials["effect"][31:] == [1] * 9, trials["effect"]
    assert sum(trials["effect"]) < sum(trials["residual"])
    for criterion in trials:
        assert accepted[criterion] == pytest.approx(level(0.04), rel=1e-12)


@pytest.mark.parametrize("option, value", [("predictor_order", 4),
                                           ("criterion", "step"), ("effect_rtol", 0.0),
                                           ("effect_rtol", 1.5), ("predictor", "spline"),
                                           ("ar_order", 2), ("ar_order", 6.0),
                                           ("ar_window", 4), ("ar_ridge", 0.0),
                                           ("ar_clip", -1.0)])
def test_a_bad_option_is_refused_naming_it(option, value):
    with pytest.raises(CosimError) as err:
        ball_on_floor(hertz, 1e-3, 1, **{option: value})
    assert option in str(err.value) and repr(value) in str(err.value)


# -- the compiled kernels of the solve (master/implicit_kernels.py) ------------------------
def _kernel_cases(rng):
    """Arguments of every kernel of ``implicit_kernels`` (a fresh set per call: some update
    their arrays in place), by name."""
    n, m = 7, 5
    w, r, tol = rng.normal(size=n), 1e-3 * rng.normal(size=n), np.full(n, 2e-3)
    values, src, fsrc = rng.normal(size=20), rng.permutation(20)[:n], np.arange(12, 12 + m)
    jac = np.eye(n) * 3.0 + rng.normal(size=(n, n))
    sens, dw = rng.normal(size=(m, n)), 1e-4 * rng.normal(size=n)
    return {
        "within": (r, tol),
        "tolerance": (w, np.abs(rng.normal(size=n)), 1e-6, np.full(n, 1e-9)),
        "scaled_norm": (r, tol),
        "largest_ratio": (r, tol),
        "residual": (w, values, src, fsrc),
        "lagrange": (np.array([1e-3, 0.0, 5e-4]), rng.normal(size=(3, n)),
                     np.array([1, 2, 0]), 1.5e-3),
        "newton_step": (np.linalg.inv(jac), jac, r),
        "broyden": (jac, sens, np.linalg.inv(jac), True, dw, rng.normal(size=n),
                    rng.normal(size=m), np.full(n, 1e-12), True),
        "effect_test": (sens, dw, 1e-4 * rng.normal(size=n), 1e4 * rng.normal(size=m),
                        np.zeros(m), np.ones(m), np.full(n, 1e-2), 1e-4, 1e-6),
        "any_moved": (values, src, values[src] + (np.arange(n) == 3)),
        "cholesky_solve": (jac @ jac.T + np.eye(n), rng.normal(size=n)),
        "linear_prediction": (np.arange(24) * 1e-3, rng.normal(size=(24, n)),
                              np.roll(np.arange(24), 5), 19e-3, 6, 1e-8,
                              np.array([3.0, -3.0, 1.0, 0.0, 0.0, 0.0]), rng.normal(size=n),
                              np.abs(rng.normal(size=n)), 3.0),
        "prediction": (np.arange(24) * 1e-3, rng.normal(size=(24, n)),
                       np.array([21, 22, 23]), np.roll(np.arange(24), 5), 24e-3, 6, 1e-8,
                       np.array([3.0, -3.0, 1.0, 0.0, 0.0, 0.0]),
                       np.abs(rng.normal(size=n)), 3.0),
        "accept": (np.zeros(4), np.zeros((4, n)), 2, 1.5e-3, rng.normal(size=n),
                   np.abs(rng.normal(size=n)), rng.normal(size=n),
                   np.abs(rng.normal(size=n)), 0.9, True),
    }


def _flat(result) -> list[np.ndarray]:
    items = result if isinstance(result, tuple) else (result,)
    return [np.atleast_1d(np.asarray(x, dtype=float)) for x in items]


@pytest.mark.skipif(not __import__("railcosim.master.implicit_kernels",
                                   fromlist=["COMPILED"]).COMPILED,
                    reason="numba not installed or RAILCOSIM_NUMBA=0")
def test_the_compiled_kernels_agree_with_the_plain_functions():
    """Every kernel of the solve, compiled by numba and interpreted, on the same arguments:
    the results and the arrays it updates in place agree to 1e-12 relative."""
    from railcosim.master import implicit_kernels as kernels

    assert set(_kernel_cases(np.random.default_rng(0))) == set(kernels.PLAIN)
    for name in kernels.PLAIN:
        compiled_args = _kernel_cases(np.random.default_rng(1))[name]
        plain_args = _kernel_cases(np.random.default_rng(1))[name]
        compiled = getattr(kernels, name)
        assert compiled is not kernels.PLAIN[name]
        got, want = compiled(*compiled_args), kernels.PLAIN[name](*plain_args)
        for a, b in zip(_flat(got) + [x for x in compiled_args if isinstance(x, np.ndarray)],
                        _flat(want) + [x for x in plain_args if isinstance(x, np.ndarray)]):
            np.testing.assert_allclose(a, b, rtol=1e-12, atol=0, err_msg=name)


def test_linear_prediction_is_exact_on_a_trend_with_damped_vibrations():
    """A quadratic trend plus two damped sinusoids (0.9 and 2.1 rad a step) obeys a
    linear recurrence of order 3 + 2 * 2 = 7: fitted to 16 equally spaced steps with the
    default ridge (1e-8), the prediction of the next value is the signal's to 1e-4 of its
    range (measured 2.5e-5, the ridge's pull: 2e-8 at 1e-16), where the quadratic
    extrapolation misses by more than a tenth of it (13 %); a prediction further from
    the quadratic's than ``clip`` root mean squares is held there, a zero running error
    keeps the quadratic's, and unequal steps (a halved one) give the fallback whole."""
    from railcosim.master import implicit_kernels as kernels

    order, window = 7, 16
    k = np.arange(window + order + 1, dtype=float)
    signal = np.column_stack([
        1.0 + 0.01 * k + 1e-4 * k ** 2 + 0.1 * 0.98 ** k * np.sin(0.9 * k)
        + 0.05 * 0.95 ** k * np.cos(2.1 * k + 0.3),
        0.02 * np.sin(1.3 * k)])
    times = 2.5e-4 * k
    nodes, t_end, want = signal[:-1], times[-1], signal[-1]
    rows = np.arange(window + order)
    prior = np.zeros(order)
    prior[:3] = [3.0, -3.0, 1.0]
    quadratic = 3 * nodes[-1] - 3 * nodes[-2] + nodes[-3]
    span = np.ptp(signal, axis=0)
    assert np.all(np.abs(quadratic - want) > 0.1 * span)
    wide = np.full(2, 1e6)
    got = kernels.linear_prediction(times[:-1], nodes, rows, t_end, order, 1e-8, prior,
                                    quadratic, wide, 3.0)
    assert np.all(np.abs(got - want) < 1e-4 * span), (got - want) / span
    tight = np.array([1e-4, 0.0]) ** 2
    held = kernels.linear_prediction(times[:-1], nodes, rows, t_end, order, 1e-12, prior,
                                     quadratic, tight, 3.0)
    assert held[0] == pytest.approx(quadratic[0] + np.sign(want[0] - quadratic[0]) * 3e-4,
                                    rel=1e-9)
    assert held[1] == quadratic[1]
    uneven = times[:-1].copy()
    uneven[-1] -= 1.25e-4
    assert np.array_equal(kernels.linear_prediction(uneven, nodes, rows, t_end, order, 1e-12,
                                                    prior, quadratic, wide, 3.0), quadratic)


def test_the_kept_inverse_follows_broydens_updates():
    """Newton steps through the inverse carried by Sherman-Morrison over 200 rank-one
    updates of a 30 x 30 Jacobian (refined once against J) equal np.linalg.solve's to
    1e-12 of their size; the update of J itself is the closed form's."""
    from railcosim.master import implicit_kernels as kernels

    rng = np.random.default_rng(2)
    n = 30
    jac = np.eye(n) * 5.0 + rng.normal(size=(n, n))
    inverse, sens = np.linalg.inv(jac), np.zeros((0, n))
    divisor = rng.uniform(0.5, 2.0, size=n) ** 2
    for _ in range(200):
        dw, dr = rng.normal(size=n), rng.normal(size=n)
        expected = jac + np.outer(dr - jac @ dw, dw / divisor) / ((dw / divisor) @ dw)
        status = kernels.broyden(jac, sens, inverse, True, dw, dr, np.zeros(0), divisor,
                                 False)
        assert status == 1
        np.testing.assert_allclose(jac, expected, rtol=1e-13, atol=1e-13)
        r = rng.normal(size=n)
        dw_solve = -np.linalg.solve(jac, r)
        assert np.max(np.abs(kernels.newton_step(inverse, jac, r) - dw_solve)) \
            < 1e-12 * np.max(np.abs(dw_solve))


def test_the_solve_with_the_plain_kernels_takes_the_same_steps(monkeypatch):
    """The Hertzian bounce with the compiled kernels and with every kernel replaced by its
    plain function (the fallback without numba): the same trials, heights equal to 1e-12
    of the drop height."""
    from railcosim.master import implicit_kernels as kernels

    h_fast, s_fast = ball_on_floor(hertz, 1e-3, 200)
    for name, plain in kernels.PLAIN.items():
        monkeypatch.setattr(kernels, name, plain)
    h_plain, s_plain = ball_on_floor(hertz, 1e-3, 200)
    assert s_plain.step_trials == s_fast.step_trials
    assert s_plain.stats() == s_fast.stats()
    assert np.max(np.abs(h_plain - h_fast)) <= 1e-12 * DROP


def test_without_numba_the_kernels_are_the_plain_functions():
    """RAILCOSIM_NUMBA=0 in a fresh process: numba not imported by the kernels, every
    kernel its plain function, and a Newton step through them right."""
    import os
    import subprocess
    import sys

    code = ("import numpy as np\n"
            "from railcosim.master import implicit_kernels as k\n"
            "assert not k.COMPILED and k.numba is None\n"
            "assert all(getattr(k, n) is f for n, f in k.PLAIN.items())\n"
            "J = np.array([[2.0, 1.0], [0.0, 4.0]]); r = np.array([1.0, 2.0])\n"
            "dw = k.newton_step(np.linalg.inv(J), J, r)\n"
            "assert np.allclose(J @ dw, -r, rtol=1e-14, atol=1e-14), dw\n"
            "print('plain')\n")
    env = dict(os.environ, RAILCOSIM_NUMBA="0")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "plain"
