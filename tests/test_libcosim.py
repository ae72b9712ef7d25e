"""Our master against libcosim: the same system, the same scheme, the same numbers.

Both run Jacobi with zero-order hold (libcosim's fixed-step algorithm) with the same
step, parameters and connections, so they call the same FMU functions with the same
values and must agree to rounding: 1e-6 of each signal's largest magnitude.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from railcosim.master import CosimError, Scenario, ScenarioError, load_scenario, simulate
from railcosim.master.libcosim import simulate_libcosim

ROOT = Path(__file__).resolve().parent.parent
RTOL = 1e-6

pytest.importorskip("libcosimpy")


def oscillator(m1: dict | None = None, m2: dict | None = None) -> Scenario:
    """Two-mass oscillator, kc = 2 N/m, H = 0.01 s, 2 s, RK4 at 1e-3 s inside each FMU;
    ``m1``, ``m2``: more parameters of each mass."""
    return Scenario.from_dict({
        "simulation": {"stop_time": 2.0, "step": 0.01, "algorithm": "jacobi",
                       "coupling_order": 0, "solver_step": 1e-3},
        "components": {
            "m1": {"fmu": "OscillatorMass",
                   "parameters": {"mass": 1.0, "stiffness": 1.0, "x0": 1.0, **(m1 or {})}},
            "m2": {"fmu": "OscillatorCoupling",
                   "parameters": {"mass": 1.0, "stiffness": 1.0, "x0": 0.0,
                                  "coupling_stiffness": 2.0, **(m2 or {})}},
        },
        "connections": [{"from": "m1.x", "to": "m2.x_other"},
                        {"from": "m1.v", "to": "m2.v_other"},
                        {"from": "m2.force", "to": "m1.force"}],
    }, name="oscillator")


def oscillator_euler() -> Scenario:
    """The oscillator with explicit Euler inside both FMUs: its result depends on
    ``solver.step`` far above 1e-6 (RK4's does not), so it shows the step reaches libcosim."""
    euler = {"solver.method": "euler"}
    return oscillator(euler, euler)


def default_short() -> Scenario:
    """scenarios/track_moving_loads.toml (ElasticTrack + WheelLoads) cut to 0.2 s."""
    scenario = load_scenario(ROOT / "scenarios" / "track_moving_loads.toml")
    scenario.simulation.stop_time = 0.2
    return scenario


#: Signals of the default scenario that are constant by construction: the two rails of an
#: axle deflect alike under equal vertical loads (no roll), and the wheel forces are constant.
CONSTANT = {"default": {"track.axle1.track_roll", "loads.axle1.left.force_vertical",
                        "loads.axle1.left.force_lateral"}}


def bogie_on_track() -> Scenario:
    """The Y32 bogie FMU on the elastic track FMU over the 2.1 mm defect, placed so the
    leading wheelset meets it at once; Jacobi at 1e-5 s (explicit coupling of the contact
    needs tens of microseconds), 0.03 s."""
    scenario = load_scenario(ROOT / "scenarios" / "y32_defect_2.1mm.toml")
    sim = scenario.simulation
    sim.algorithm, sim.order, sim.step, sim.solver_step, sim.stop_time = \
        "jacobi", None, 1e-5, 1e-5, 0.03
    sim.stop_when = []
    scenario.component("track").parameters["irregularity.defect_start"] = 0.5
    scenario.output.decimation = 1
    scenario.output.signals = ["bogie.axle1.wheelset.lateral", "bogie.axle1.left.guiding_force",
                               "bogie.axle1.right.tread_normal_force",
                               "track.axle1.left.rail_lateral", "track.axle1.right.rail_vertical"]
    return scenario


def locomotive() -> Scenario:
    """The 060-EA car body FMU with its two bogie FMUs on the six-axle rigid track
    (scenarios/loco_060EA_traction_step.toml): the traction step at 0.1 s, cut to 0.3 s."""
    scenario = load_scenario(ROOT / "scenarios" / "loco_060EA_traction_step.toml")
    scenario.simulation.stop_time = 0.3
    scenario.output.decimation = 1
    scenario.output.signals = ["loco.body.pitch", "loco.hook.force",
                               "loco.bogie1.frame.force_longitudinal",
                               "bogie1.axle1.left.vertical_load", "bogie1.frame.x",
                               "bogie2.axle3.tractive_force"]
    return scenario


def locomotive_on_grid() -> Scenario:
    """The locomotive case with the Rosenbrock-W Jacobian refreshed every 10 ms, on the
    1 ms communication grid: the FMU takes times within fmu_base.TIME_TOLERANCE as reached,
    so libcosim's whole nanoseconds and our master's t refresh at the same step."""
    scenario = locomotive()
    rosenbrock = [c for c in scenario.components if c.parameters.get("solver.method") == "ros34pw2"]
    assert len(rosenbrock) == 3             # the car body and both bogies
    for comp in rosenbrock:
        comp.parameters["solver.jacobian_interval"] = 0.01
    return scenario


@pytest.mark.parametrize("case, make", [("oscillator", oscillator),
                                        ("locomotive", locomotive),
                                        ("locomotive_on_grid", locomotive_on_grid),
                                        ("oscillator_euler", oscillator_euler),
                                        ("default", default_short),
                                        ("bogie", bogie_on_track)])
def test_libcosim_gives_our_results(fmu_dir, run_dir, case, make):
    scenario = make()
    run = simulate(scenario, run_dir)
    assert run.completed, run.error
    ours = run.results
    names = ours.names[1:]
    theirs = simulate_libcosim(scenario, signals=names)
    assert sorted(theirs.values) == sorted(names)

    t_ours = np.round(ours.time * 1e9).astype(np.int64)     # ns, as libcosim counts time
    t_theirs = np.round(theirs.time * 1e9).astype(np.int64)
    common, i_ours, i_theirs = np.intersect1d(t_ours, t_theirs, return_indices=True)
    n_points = run.steps + 1
    assert len(common) == len(t_ours) == len(t_theirs) == n_points, \
        f"{case}: {len(common)} common time points of {len(t_ours)} and {len(t_theirs)}"

    for name in names:
        a, b = ours[name][i_ours], theirs.values[name][i_theirs]
        scale = np.max(np.abs(a))
        diff = np.max(np.abs(a - b))
        assert diff <= RTOL * scale, \
            f"{case}: {name}: max |ours - libcosim| = {diff:.3e} > {RTOL:g} * {scale:.3e}"
        if name not in CONSTANT.get(case, ()):
            assert np.ptp(a) > 0 and np.ptp(b) > 0, f"{case}: {name} is constant"


def test_libcosim_refuses_other_schemes(fmu_dir):
    scenario = oscillator()
    scenario.simulation.algorithm = "gauss-seidel"
    with pytest.raises(ScenarioError, match="algorithm = 'gauss-seidel'"):
        simulate_libcosim(scenario)


def test_libcosim_failure_is_one_line_cosim_error(fmu_dir):
    with pytest.raises(CosimError) as info:
        simulate_libcosim(oscillator({"fail_after": 0.5}))
    assert "\n" not in str(info.value)
    assert "libcosim failed in the step from t = 0.5" in str(info.value)
