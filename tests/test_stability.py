"""Linear stability (railcosim.analysis.stability, `railcosim stability`): the closed-form
wheelset case and the Y32 bogie of Mazilu 2009."""

from pathlib import Path

import pytest

from railcosim.master import load_scenario
from railcosim.analysis.papers import wickens
from railcosim.cli import main
from railcosim.analysis.stability import analyse, parse_range

ROOT = Path(__file__).resolve().parent.parent
WHEELSET = ROOT / "scenarios" / "wheelset_wickens.toml"
Y32 = ROOT / "scenarios" / "y32_defect_2.1mm.toml"

WORKED_EXAMPLE = dict(mass=1813.0, yaw_inertia=1120.0, lateral_stiffness=1e6,
                      yaw_stiffness=2e6, f11=10e6, f22=9e6, half_gauge=0.75, conicity=0.2,
                      rolling_radius=0.46)


def test_closed_form_worked_example():
    # REFERENCE.md section 2: the worked example gives 44.98 m/s
    assert wickens.critical_speed(**WORKED_EXAMPLE) == pytest.approx(44.98, abs=0.005)


def test_stable_at_every_speed_when_the_denominator_is_not_positive():
    assert wickens.critical_speed(**{**WORKED_EXAMPLE, "conicity": 0.0}) == float("inf")


@pytest.mark.parametrize("changes", [{}, {"conicity": 0.1}, {"yaw_stiffness": 5e6},
                                     {"f11": 6e6, "f22": 5e6}])
def test_eigenvalue_analysis_matches_the_closed_form(changes):
    sc = load_scenario(WHEELSET)
    sc.component("wheelset").parameters.update(changes)
    result = analyse(sc, parse_range("10:150:10"), component="wheelset")
    data = {**WORKED_EXAMPLE, **changes}
    assert result.critical_speed == pytest.approx(wickens.critical_speed(**data), rel=0.01)
    assert result.critical_frequency == pytest.approx(wickens.critical_frequency(**data),
                                                      rel=0.01)


def test_y32_on_the_elastic_track_against_mazilu():
    # issue 4 acceptance (gamma_e = 0.124): 69.6 m/s +- 10 %, about 5 Hz +- 15 %
    result = analyse(load_scenario(Y32), parse_range("50:90:5"))
    assert result.critical_speed == pytest.approx(69.6, rel=0.10)
    assert result.critical_frequency == pytest.approx(5.0, rel=0.15)
    # the least damped mode is stable below and unstable above
    first = {m.speed: m for m in result.modes if m.rank == 1}
    assert first[50.0].damping_ratio > 0.0 > first[90.0].damping_ratio


def test_cli_writes_the_table_plot_and_summary(tmp_path, capsys):
    code = main(["stability", str(WHEELSET), "--component", "wheelset", "--speeds",
                 "20:80:10", "--vary", "conicity=0.1", "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert code == 0
    assert "linear critical speed 44.97" in out
    assert "conicity = 0.1: critical speed 63.8" in out
    for name in ("stability.csv", "stability.json", "stability.png"):
        assert (tmp_path / name).stat().st_size > 0
    header = (tmp_path / "stability.csv").read_text().splitlines()[0]
    assert header == ("speed [m/s],mode rank [1],real part [1/s],frequency [Hz],"
                      "damping ratio [1],body [-],dominant coordinate [-]")


@pytest.mark.parametrize("args, message", [
    (["--speeds", "80:20:5"], "speeds '80:20:5'"),
    (["--component", "bogie"], "component 'bogie' is not in the scenario"),
    (["--component", "wheelset", "--vary", "conicity"], "--vary 'conicity'"),
    (["--component", "wheelset", "--parameter", "velocity"], "no parameter 'velocity'"),
])
def test_cli_bad_input_is_one_line_and_exit_2(tmp_path, capsys, args, message):
    code = main(["stability", str(WHEELSET), "--out", str(tmp_path), *args])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert message in err and "\n" not in err
