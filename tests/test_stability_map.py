"""Stability maps (railcosim.analysis.stability_map, `railcosim stability --map`): the
Wickens-type wheelset against its closed form, a failed value kept as a failure, the
structural-zero and neutral rules, the parameter resolution and the command's errors.

Every map here runs in this process (``workers=0``, no Dask cluster to start)."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from railcosim.analysis import stability_map as sm
from railcosim.analysis.papers import wickens
from railcosim.cli import main
from railcosim.master import load_scenario
from railcosim.master.errors import ScenarioError

ROOT = Path(__file__).resolve().parent.parent
WHEELSET = ROOT / "scenarios" / "wheelset_wickens.toml"
Y32 = ROOT / "scenarios" / "y32_defect_2.1mm.toml"
VEHICLE = ROOT / "scenarios" / "bettaieb_vehicle_R300.toml"
SPEEDS = [10.0 + 10.0 * k for k in range(15)]  # [m/s] 10 ... 150


def closed_form(sc, **changes) -> float:
    p = {k: v for k, v in sc.component("wheelset").parameters.items()
         if k not in ("speed", "y0")}
    return wickens.critical_speed(**{**p, **changes})


@pytest.mark.parametrize("parameter, values", [("yaw_stiffness", [1e6, 2e6, 5e6]),
                                               ("wheelset.conicity", [0.05, 0.2, 0.4])])
def test_wheelset_map_against_the_closed_form(parameter, values):
    sc = load_scenario(WHEELSET)
    m = sm.stability_map(sc, parameter, values, SPEEDS, "wheelset", "speed", workers=0,
                         progress=False)
    assert not m.failures and len(m.columns) == 3
    name = parameter.rpartition(".")[2]
    for c in m.columns:
        vc = closed_form(sc, **{name: c["value"]})
        assert SPEEDS[0] < vc < SPEEDS[-1]
        # stable at 10 m/s: no first critical speed; one oscillatory loss of stability
        assert c["stable_at_lowest"] and math.isnan(c["first_critical_speed_m_s"])
        [x] = c["crossings"]
        assert (x["becomes"], x["kind"]) == ("unstable", "oscillatory")
        # the refinement's tolerance (xtol + rtol V); the finite-difference Jacobian of the
        # linear model adds about 1e-5 m/s at most (measured: <= 6.4e-6 m/s)
        tol = sm.SPEED_XTOL + sm.SPEED_RTOL * vc
        assert abs(c["second_critical_speed_m_s"] - vc) <= tol
        assert x["frequency_Hz"] == pytest.approx(
            wickens.critical_frequency(**{**{k: v for k, v in sc.component("wheelset")
                                             .parameters.items() if k not in ("speed", "y0")},
                                          name: c["value"]}), rel=1e-3)
        # the grid agrees: unstable exactly above the crossing
        assert c["n_unstable"] == [int(v > vc) * 2 for v in SPEEDS]


def test_a_failed_value_is_reported_and_the_others_come_back(tmp_path):
    sc = load_scenario(WHEELSET)
    # conicity 2 is outside its range [0, 1]: the model refuses it in the job
    m = sm.stability_map(sc, "conicity", [0.1, 2.0, 0.3], SPEEDS, "wheelset", "speed",
                         workers=0, progress=False, check=False)
    assert [c["value"] for c in m.columns] == [0.1, 0.3]
    [f] = m.failures
    assert f["value"] == 2.0 and "conicity" in f["error"] and "2.0" in f["error"]
    files = sm.write(m, tmp_path)
    data = json.loads((tmp_path / "stability_map.json").read_text())
    assert data["failures"][0]["value"] == 2.0
    assert [c["value"] for c in data["columns"]] == [0.1, 0.3]
    assert all(p.stat().st_size > 0 for p in files)
    # without check=False the value is refused before anything runs, naming the range
    with pytest.raises(ScenarioError, match=r"wheelset.conicity = 2 is outside the allowed "
                                            r"range \[0, 1\]"):
        sm.stability_map(sc, "conicity", [0.1, 2.0], SPEEDS, "wheelset", workers=0)


def test_structural_zeros_are_removed_and_near_zeros_are_neutral():
    # states: 0 position s (nothing depends on it), 1 its speed u (only ds/dt = u depends
    # on it: a zero column once s is gone), 2-3 a damped oscillator (lambda = -1 +- 19.97j),
    # 4-7 two spin angles and their rates joined by a torsional spring and damper: their
    # common spin is a free motion (a double zero with one eigenvector, a Jordan chain), no
    # column of it is zero; 8-9 an undamped oscillator (lambda = +-10j, neutral)
    jac = np.zeros((10, 10))
    jac[0, 1] = 1.0                        # ds/dt = u
    jac[1, 2] = 0.3                        # du/dt depends on the oscillator, not on s, u
    jac[2, 3] = 1.0
    jac[3, 2], jac[3, 3] = -400.0, -2.0
    jac[4, 6] = jac[5, 7] = 1.0            # phi_i' = omega_i
    k, c = 50.0, 3.0                       # omega_1' = -k (phi_1 - phi_2) - c (...)'
    jac[6, 4:8] = [-k, k, -c, c]
    jac[7, 4:8] = [k, -k, c, -c]
    jac[8, 9], jac[9, 8] = 1.0, -100.0
    # rule 1: the zero columns, iteratively
    kept, removed = sm.structural_zeros(jac)
    assert list(removed) == [0, 1] and list(kept) == list(range(2, 10))
    s = sm.spectrum(jac)
    # rule 2: the common spin's null vector and its chain vector
    assert s.null_directions == 2
    differential = np.roots([1.0, 2 * c, 2 * k])          # the spins' differential mode
    expected = np.sort_complex(np.concatenate([[-1 + 19.975j, -1 - 19.975j], differential,
                                               [10j, -10j]]))
    assert np.sort_complex(s.eigenvalues) == pytest.approx(expected, abs=1e-3)
    # rule 3: the undamped pair is neutral, the system stable
    assert s.tolerance == pytest.approx(sm.NEUTRAL_REL * abs(-1 + 19.975j), rel=1e-3)
    assert int(s.neutral.sum()) == 2 and s.stable and s.abscissa == 0.0
    assert s.sign_function < 0.0
    assert s.frequency == pytest.approx(np.sqrt(399.0) / (2 * np.pi))
    # the finite-difference Jacobian's rounding: 1e-13 damping of the pair is still neutral,
    # and a 1e-13 perturbation of the spin chain (2e-15 of its entry, eigenvalues +-2e-7
    # without rule 2; the structural nulls of real finite-difference Jacobians measured at
    # <= 1.4e-17 of the norm) too ...
    noisy = jac.copy()
    noisy[9, 9] = 1e-13
    noisy[6, 4] += 1e-13
    assert np.max(np.linalg.eigvals(noisy).real) > 1e-7 > sm.spectrum(noisy).tolerance
    assert sm.spectrum(noisy).stable
    # ... while a 1e-11 one (2e-13 of the entry, above NULL_REL) is a slow mode and counts:
    # the Messouci coach's physical drift modes sit at 2e-14 of the norm at 0.02 m/s
    noisy[6, 4] += 1e-11
    assert sm.spectrum(noisy).null_directions == 0 and not sm.spectrum(noisy).stable
    # ... but a real part above tau is unstable, and counts
    unstable = jac.copy()
    unstable[9, 9] = 2e-3
    u = sm.spectrum(unstable)
    assert not u.stable and u.n_unstable == 2 and u.sign_function > 0.0
    assert u.abscissa == pytest.approx(1e-3)
    # a slow unstable real mode beside a stiff one (the Messouci coach at 0.1 m/s: +9e-4
    # 1/s beside 9e5 1/s) is not swallowed by the neutral band
    stiff = np.diag([-9e5, 9e-4, -1e-4])
    assert sm.spectrum(stiff).n_unstable == 1
    # without the rules: four zero eigenvalues (s, u and the spin chain)
    assert np.sum(np.abs(np.linalg.eigvals(jac)) < 1e-6) == 4


def test_first_and_second_critical_speeds_as_messouci_defines_them():
    up, down = ({"speed_m_s": v, "becomes": b} for v, b in ((0.5, "stable"), (130.0,
                                                                               "unstable")))
    assert sm.first_and_second([up, down], stable_at_lowest=False) == (0.5, 130.0)
    assert sm.first_and_second([up], stable_at_lowest=False) == (0.5, math.inf)
    first, second = sm.first_and_second([down], stable_at_lowest=True)
    assert math.isnan(first) and second == 130.0
    assert all(math.isnan(v) for v in sm.first_and_second([], stable_at_lowest=False))


def test_the_map_parameter_is_resolved_on_components():
    vehicle = load_scenario(VEHICLE)
    assert sm.resolve_parameter(vehicle, "primary.stiffness_x") == [
        ("bogie1", "primary.stiffness_x"), ("bogie2", "primary.stiffness_x")]
    assert sm.resolve_parameter(vehicle, "bogie2.primary.stiffness_x") == [
        ("bogie2", "primary.stiffness_x")]
    with pytest.raises(ScenarioError, match="'track' .* has no parameter 'primary.stiffness_x'"):
        sm.resolve_parameter(vehicle, "track.primary.stiffness_x")
    with pytest.raises(ScenarioError, match=r"no component has a parameter 'stiffnes' "
                                            r"\(components: body \(CoachMessouci\), bogie1"):
        sm.resolve_parameter(vehicle, "stiffnes")


def test_grid_spec_and_scale():
    name, values, scale = sm.parse_map("axle.torsional_damping=1e2:1e6:5")
    assert name == "axle.torsional_damping" and scale == "log"
    assert values == pytest.approx([1e2, 1e3, 1e4, 1e5, 1e6])
    assert sm.parse_map("conicity=0.1:0.3:3") == ("conicity", pytest.approx([0.1, 0.2, 0.3]),
                                                  "linear")
    assert sm.parse_map("k=1:1000:2", "linear")[2] == "linear"


def test_cli_writes_the_map_table_and_files(tmp_path, capsys):
    code = main(["stability", str(WHEELSET), "--component", "wheelset", "--speeds",
                 "10:150:10", "--map", "conicity=0.1:0.3:3", "--workers", "0",
                 "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert code == 0
    sc = load_scenario(WHEELSET)
    for g in (0.1, 0.2, 0.3):
        assert f"{closed_form(sc, conicity=g):12.3f}" in out
    header = (tmp_path / "stability_map.csv").read_text().splitlines()[0]
    assert header == ("conicity [1],speed [m/s],spectral abscissa [1/s],"
                      "unstable eigenvalues [1],least damped frequency [Hz]")
    assert len((tmp_path / "stability_map.csv").read_text().splitlines()) == 1 + 3 * 15
    assert (tmp_path / "stability_map.png").stat().st_size > 0


@pytest.mark.parametrize("args, message", [
    (["--map", "conicity0.1:0.3:3"], "--map 'conicity0.1:0.3:3': expected PARAMETER=a:b:n"),
    (["--map", "conicity=0.1:0.3:1"], "n = 1, at least 2 values"),
    (["--map", "conicity=0.3:0.1:3"], "must be above the start"),
    (["--map", "conicty=0.1:0.3:3"], "no component has a parameter 'conicty'"),
    (["--map", "conicity=0.5:1.5:3"], "wheelset.conicity = 1.5 is outside the allowed range"),
    (["--map", "conicity=0:1:3", "--map-scale", "log"], "a log grid needs a > 0"),
    (["--map", "conicity=0.1:0.3:3", "--vary", "conicity=0.2"], "--map and --vary"),
])
def test_cli_bad_map_is_one_line_and_exit_2(tmp_path, capsys, args, message):
    code = main(["stability", str(WHEELSET), "--component", "wheelset", "--workers", "0",
                 "--out", str(tmp_path), *args])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert message in err and "\n" not in err and "Traceback" not in err


def test_dask_workers_give_the_in_process_map():
    # one local Dask worker process (a few seconds to start): the same numbers as workers=0
    sc = load_scenario(WHEELSET)
    args = (sc, "conicity", [0.1, 0.3], SPEEDS, "wheelset", "speed")
    here = sm.stability_map(*args, workers=0, progress=False)
    dask = sm.stability_map(*args, workers=1, progress=False)
    assert not dask.failures
    for a, b in zip(here.columns, dask.columns):
        assert a["crossings"] == b["crossings"] and a["n_unstable"] == b["n_unstable"]


def test_slow_drift_modes_of_the_coach_are_not_null_directions():
    """Messouci's coach (K_x = 39 MN/m per axle box, gamma_e 0.1, C_phi = 5 kN m s/rad,
    K0_bar = 0) at 0.02 m/s: its two lateral drift modes are real, positive and slow (the
    paper's static instability, +2.3e-5 and +6.3e-5 1/s, singular values down to 2e-14 of
    the balanced matrix's norm): they stay in the spectrum (rule 2 takes only what is below
    NULL_REL), so the speed is unstable, as the paper's equations have it."""
    from dataclasses import replace

    from railcosim.analysis.papers import messouci as ms
    from railcosim.analysis.papers import messouci_assembled as ma

    p = replace(ms.MESSOUCI_VEHICLE, conicity=0.1, c_phi=5e3, primary_kx=ms.FIG5_KX,
                antiyaw_stiffness=0.0)
    s, _ = sm.assembled_spectrum(ma.scenario(p), {"body": {"initial.speed": 0.02}})
    real = np.sort(s.eigenvalues[s.eigenvalues.imag == 0.0].real)[::-1]
    assert s.null_directions == 0 and s.n_unstable == 2
    assert real[:2] == pytest.approx([6.28e-5, 2.31e-5], rel=0.05)
    assert not ms.critical_speeds(p, [0.015, 0.025]).stable_at_start
