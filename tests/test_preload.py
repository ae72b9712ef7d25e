"""Preloads derived, not typed (issue 12, item 5): the elastic track's static state comes
from the bogie's contact model at the centred position, bound when the system is set up.

The bogie publishes its static wheel forces on the rails as calculated parameters
(``static.rail_lateral_force``, ``static.wheel_load``); ``railcosim.master.system.
parameter_bindings`` binds them to the track's parameters of the same names, in the FMI run
(master/execution.py) and in the assembled models (analysis/monolithic.py).

Tolerance of "in equilibrium": every derivative of the assembled state at the centred
initial state below 1e-6 in its SI unit (accelerations [m/s2, rad/s2], velocities [m/s,
rad/s], the running means' rates [1/s]).  The typed-in preload of the old scenario
(``static.contact_angle`` = 0.0238565 rad, an outward 55 kN tan(0.0238565) = 1312.4 N) leaves
the rails of the spin-free law mazilu-eq18 (6820 N) with 5508 N / 60 kg = 92 m/s2.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from railcosim.analysis.monolithic import Assembly
from railcosim.fmus.bogie.model import Y32BogieModel
from railcosim.master import load_scenario, simulate
from railcosim.master.algorithms import SOLVER_PARAMETER_NAMES
from railcosim.master.errors import ScenarioError
from railcosim.master.scenario import ConnectionSpec
from railcosim.master.system import ParameterBinding, parameter_bindings

TOLERANCE = 1e-6          #: every derivative at the centred state [SI units]
OLD_TYPED_ANGLE = 0.0238565   #: the scenario's former static.contact_angle [rad]
LAWS = ("mazilu-eq18", "kalker-eq18", "polach")
PROFILES = ("conical", "linearised")


def centred_scenario():
    """The default scenario without its defect: the centred bogie on the elastic track."""
    sc = load_scenario("y32_defect_2.1mm")
    sc.component("track").parameters["irregularity.defect_lateral_amplitude"] = 0.0
    return sc


def bogie(law: str, profile: str) -> dict:
    return {"contact.creep_law": law, "contact.profile": profile}


@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("law", LAWS)
def test_the_bound_preload_puts_the_centred_system_in_equilibrium(law, profile):
    asm = Assembly.from_scenario(centred_scenario(), {"bogie": bogie(law, profile)})
    forces = asm.model("bogie").calculated_parameters()
    track = asm.model("track")
    assert track.p["static.rail_lateral_force"] == forces["static.rail_lateral_force"]
    assert track.p["static.wheel_load"] == forces["static.wheel_load"]
    d = asm.rhs(0.0, asm.initial_state())
    worst = int(np.argmax(np.abs(d)))
    assert abs(d[worst]) < TOLERANCE, (law, profile, worst, d[worst])


def test_the_static_forces_are_those_of_the_contact_at_rest():
    """Hand values (docs/bogie.md): the cone without spin pushes each rail by Q tan(delta)
    = 55 kN tan(0.1237) = 6820 N; with Kalker's spin 1312.4 N (the value typed before);
    every wheel carries the static wheel load 55 kN."""
    spin_free = Y32BogieModel(bogie("mazilu-eq18", "conical"))
    delta = spin_free.contact.profile.tread(np.zeros(1)).contact_angle[0]
    got = spin_free.calculated_parameters()
    assert got["static.rail_lateral_force"] == pytest.approx(55e3 * math.tan(delta), rel=1e-9)
    assert got["static.wheel_load"] == pytest.approx(55e3, rel=1e-12)
    kalker = Y32BogieModel(bogie("kalker-eq18", "conical")).calculated_parameters()
    assert kalker["static.rail_lateral_force"] == pytest.approx(
        55e3 * math.tan(OLD_TYPED_ANGLE), abs=0.01)


def test_the_old_typed_preload_is_off_equilibrium_under_mazilu_eq18():
    sc = centred_scenario()
    sc.component("track").parameters["static.rail_lateral_force"] = 55e3 * math.tan(
        OLD_TYPED_ANGLE)
    asm = Assembly.from_scenario(sc, {"bogie": bogie("mazilu-eq18", "conical")})
    assert asm.model("track").p["static.rail_lateral_force"] == pytest.approx(1312.36, abs=0.01)
    d = asm.rhs(0.0, asm.initial_state())
    track = asm.model("track")
    rail = asm.states("track", [track.state_index("axle1.rail_left.lateral_rate")])
    # (6820 - 1312.4) N on the 60 kg rail
    assert d[rail][0] == pytest.approx((6820.0 - 1312.36) / 60.0, rel=1e-3)
    assert np.abs(d).max() > 1e3 * TOLERANCE


def test_an_explicit_track_value_wins_over_the_binding():
    sc = centred_scenario()
    sc.component("track").parameters["static.rail_lateral_force"] = 1000.0
    asm = Assembly.from_scenario(sc)
    assert asm.model("track").p["static.rail_lateral_force"] == 1000.0
    assert asm.model("track").p["static.wheel_load"] == pytest.approx(55e3)   # still bound
    assert [str(b) for b in asm.bindings] == ["track.static.wheel_load = "
                                              "bogie.static.wheel_load"]


def test_set_parameters_rebinds_the_track():
    params = dict(centred_scenario().component("bogie").parameters)
    asm = Assembly.from_scenario(centred_scenario(),
                                 {"bogie": bogie("kalker-eq18", "conical")})
    before = asm.model("track").p["static.rail_lateral_force"]
    asm.set_parameters("bogie", {**params, **bogie("mazilu-eq18", "conical")})
    after = asm.model("track").p["static.rail_lateral_force"]
    assert before == pytest.approx(1312.355, abs=1e-3) and after == pytest.approx(6820.0)
    assert np.abs(asm.rhs(0.0, asm.initial_state())).max() < TOLERANCE
    # the track rebuilt with an explicit value keeps it; without, it is bound again
    track = dict(centred_scenario().component("track").parameters)
    asm.set_parameters("track", {**track, "static.rail_lateral_force": 5.0})
    assert asm.model("track").p["static.rail_lateral_force"] == 5.0
    asm.set_parameters("track", track)
    assert asm.model("track").p["static.rail_lateral_force"] == pytest.approx(6820.0)


def test_the_binding_rule():
    """Same names, renamed as the connection renames outputs, explicit values left alone,
    a variable connection binds nothing, two sources for one parameter refused."""
    calc = {"a": ["static.x", "static.y"], "b": ["static.x"]}
    params = {"t": ["static.x", "static.y", "axle3.static.x"]}
    plain = [ConnectionSpec("a", "t")]
    assert parameter_bindings(plain, calc, params, {"t": {}}) == [
        ParameterBinding("a", "static.x", "t", "static.x"),
        ParameterBinding("a", "static.y", "t", "static.y")]
    assert parameter_bindings(plain, calc, params, {"t": {"static.x": 1.0}}) == [
        ParameterBinding("a", "static.y", "t", "static.y")]
    renamed = [ConnectionSpec("a", "t", {"static.": "axle3.static."})]
    assert parameter_bindings(renamed, calc, params, {}) == [
        ParameterBinding("a", "static.x", "t", "axle3.static.x")]
    assert parameter_bindings([ConnectionSpec("a.out", "t.in")], calc, params, {}) == []
    with pytest.raises(ScenarioError, match="t.static.x is bound twice"):
        parameter_bindings([ConnectionSpec("a", "t"), ConnectionSpec("b", "t")], calc,
                           params, {})


@pytest.mark.parametrize("law", ["kalker-eq18", "mazilu-eq18"])
def test_the_fmi_run_binds_the_same_value_and_starts_at_rest(fmu_dir, tmp_path, law):
    """100 steps (50 ms) of the co-simulation without defect: the bound value is the plain
    model's, and the rails do not move (below 1e-9 m)."""
    sc = centred_scenario()
    sc.component("bogie").parameters["contact.creep_law"] = law
    sc.simulation.stop_time = 0.05
    sc.simulation.stop_when = []
    sc.output.signals = ["track.axle1.left.rail_lateral", "track.axle1.right.rail_lateral",
                         "track.axle2.left.rail_lateral", "track.axle1.left.rail_vertical"]
    run = simulate(sc, tmp_path)
    assert run.completed, run.error
    # the component's parameters less the FMU's solver ones (not the model's)
    model_params = {k: v for k, v in sc.component("bogie").parameters.items()
                    if k not in SOLVER_PARAMETER_NAMES}
    want = Y32BogieModel(model_params).calculated_parameters()
    bound = run.bound_parameters
    assert set(bound) == {"track.static.rail_lateral_force", "track.static.wheel_load"}
    for name, value in want.items():
        assert bound[f"track.{name}"]["value"] == pytest.approx(value, rel=1e-12)
        assert bound[f"track.{name}"]["source"] == f"bogie.{name}"
    res = run.results
    for sig in sc.output.signals:
        assert np.abs(res[sig]).max() < 1e-9, sig


def test_an_explicit_track_value_wins_in_the_fmi_run(fmu_dir, tmp_path):
    sc = centred_scenario()
    sc.component("track").parameters["static.rail_lateral_force"] = 1000.0
    sc.simulation.stop_time = 0.005
    sc.simulation.stop_when = []
    sc.output.signals = ["track.axle1.left.rail_lateral"]
    run = simulate(sc, tmp_path)
    assert list(run.bound_parameters) == ["track.static.wheel_load"]
    # the 312.4 N the track is not preloaded against pushes the left rail outwards (+y)
    assert run.results["track.axle1.left.rail_lateral"][-1] > 1e-9


def test_the_bogie_fmu_declares_its_calculated_parameters(fmu_paths):
    from fmpy import read_model_description

    md = read_model_description(str(fmu_paths["Y32Bogie"]))
    calc = {v.name: v for v in md.modelVariables if v.causality == "calculatedParameter"}
    assert set(calc) == {"static.rail_lateral_force", "static.wheel_load"}
    for v in calc.values():
        assert (v.variability, v.initial, v.unit) == ("fixed", "calculated", "N")
    initial = {u.variable.name for u in md.initialUnknowns}
    assert set(calc) <= initial
