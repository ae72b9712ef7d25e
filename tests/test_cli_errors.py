"""The command and the API never show a traceback (issue 15, item 5).

Every refusal is one line on stderr with the exit status documented in railcosim/cli.py
(0 done, 1 failed part-way or an internal error, 2 refused before anything runs, 130
Ctrl-C); a CLI override, a scenario file and the Python API refuse a bad setting with the
same message (one check, railcosim.master.scenario.check_settings).  The runs use the
small test FMUs (the oscillator halves, the ramp) and a few steps; two use the default
scenario's Y32 bogie for ten steps.
"""

from __future__ import annotations

import errno
import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from railcosim.master import Results, Scenario, ScenarioError, simulate
from railcosim.master.run import output_folder
from railcosim.master.scenario import SettingsError, SimulationSettings, check_settings

OSCILLATOR = """
[simulation]
stop_time = {stop}
step = {step}
[components.m1]
fmu = "OscillatorMass"
[components.m2]
fmu = "OscillatorCoupling"
[[connections]]
from = "m2.force"
to = "m1.force"
[[connections]]
from = "m1.x"
to = "m2.x_other"
"""


def oscillator(folder: Path, stop=0.1, step=0.01, name="osc.toml") -> Path:
    path = folder / name
    path.write_text(OSCILLATOR.format(stop=stop, step=step))
    return path


def oscillator_data(stop=0.1, step=0.01) -> dict:
    import tomllib

    return tomllib.loads(OSCILLATOR.format(stop=stop, step=step))


def railcosim(*args, cwd=None, env=None, timeout=120):
    return subprocess.run([sys.executable, "-m", "railcosim", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd,
                          env={**os.environ, **(env or {})}, timeout=timeout)


def refusal(r) -> str:
    """The one line a refused command printed (asserting it is one line, no traceback)."""
    assert "Traceback" not in r.stderr, r.stderr
    line = r.stderr.strip()
    assert line and "\n" not in line, r.stderr
    return line


# -- one check for the file, the API and the CLI overrides ---------------------------------

BAD_SETTINGS = [
    # (key, value, option text, words of the message)
    ("step", 0.0, "0", ["step = 0.0", "> 0"]),
    ("step", -1e-4, "-1e-4", ["step = -0.0001", "> 0"]),
    ("step", math.nan, "nan", ["step = nan", "finite"]),
    ("stop_time", math.inf, "inf", ["stop_time = inf", "finite"]),
    ("stop_time", -1.0, "-1", ["stop_time = -1.0", "greater than start_time"]),
    ("step", 0.003, "0.003", ["whole number of steps of 0.003 s"]),
    ("step", 1.0, "1", ["step = 1 s is longer than the run"]),
    ("step", 1e-300, "1e-300", ["more than 1e+09"]),
]


@pytest.mark.parametrize("key, value, text, words", BAD_SETTINGS)
def test_a_bad_setting_is_refused_alike_in_the_file_the_api_and_the_cli(
        fmu_dir, tmp_path, key, value, text, words):
    # the scenario file (TOML writes inf and nan as such)
    data = oscillator_data()
    data["simulation"][key] = value
    with pytest.raises(SettingsError) as from_file:
        Scenario.from_dict(data)
    message = str(from_file.value)
    assert f"[simulation] {key}" in message or "[simulation] stop_time - start_time" in message
    for w in words:
        assert w in message
    assert key in from_file.value.keys
    # the API: a Scenario changed in code, and a settings override
    scenario = Scenario.from_dict(oscillator_data())
    setattr(scenario.simulation, key, value)
    with pytest.raises(ScenarioError) as changed:
        simulate(scenario, tmp_path / "api")
    assert str(changed.value) == message
    settings = SimulationSettings(stop_time=0.1, step=0.01)
    setattr(settings, key, value)
    with pytest.raises(ScenarioError) as override:
        simulate(Scenario.from_dict(oscillator_data()), tmp_path / "api", settings=settings)
    assert str(override.value) == message
    assert not (tmp_path / "api" / "results.csv").exists()
    # the CLI override names its option, then the same message
    option = {"step": "--step", "stop_time": "--stop-time"}[key]
    r = railcosim("run", oscillator(tmp_path), option, text, "--out", tmp_path / "cli")
    assert r.returncode == 2
    line = refusal(r)
    assert line.startswith(f"railcosim run: {option} ") and line.endswith(message), line


def test_check_settings_refuses_what_is_no_number():
    for key, value in (("step", "1e-3"), ("stop_time", None), ("start_time", True),
                       ("solver_step", 0.0)):
        s = SimulationSettings(stop_time=1.0, step=0.1)
        setattr(s, key, value)
        with pytest.raises(SettingsError, match=rf"\[simulation\] {key} = {value!r}"):
            check_settings(s)


def test_a_bad_output_setting_changed_in_code_is_refused(fmu_dir, tmp_path):
    scenario = Scenario.from_dict(oscillator_data())
    scenario.output.decimation = 0
    with pytest.raises(SettingsError, match=r"\[output\] decimation = 0 must be a whole"):
        simulate(scenario, tmp_path)


def test_argument_errors_are_one_line(tmp_path):
    r = railcosim("run", "--coupling-order", "3")
    assert r.returncode == 2
    assert "--coupling-order" in refusal(r) and "invalid choice" in r.stderr
    r = railcosim("run", "--step")
    assert r.returncode == 2 and "expected one argument" in refusal(r)
    # the analysis commands' numbers are finite ones
    for command, option in (("stability", "--max-frequency"), ("curving", "--radius"),
                            ("hopf", "--window")):
        r = railcosim(command, option, "nan")
        assert r.returncode == 2
        assert f"argument {option}: invalid finite value: 'nan'" in refusal(r)


# -- the output folder ---------------------------------------------------------------------

@pytest.mark.parametrize("where", ["under a file", "a file", "/proc", "/sys"])
def test_an_unwritable_output_folder_is_refused_before_anything_is_built(tmp_path, where):
    (tmp_path / "file").write_text("")
    out = {"under a file": tmp_path / "file" / "out", "a file": tmp_path / "file",
           "/proc": Path("/proc/railcosim_out"), "/sys": Path("/sys/railcosim_out")}[where]
    fmus = tmp_path / "fmus"    # empty: had the command built or run anything, FMUs were here
    r = railcosim("--fmu-dir", fmus, "run", oscillator(tmp_path), "--out", out)
    assert r.returncode == 2
    line = refusal(r)
    assert f"output folder '{out}'" in line
    assert not fmus.exists() or not list(fmus.iterdir())


def test_a_read_only_output_folder_is_one_line(tmp_path, monkeypatch):
    # a read-only mount answers EROFS to creating a file; mounting one needs privileges a
    # test does not have, so the file creation is made to answer it
    def read_only(*args, **kwargs):
        raise OSError(errno.EROFS, os.strerror(errno.EROFS))

    monkeypatch.setattr(tempfile, "TemporaryFile", read_only)
    with pytest.raises(ScenarioError) as err:
        output_folder(tmp_path / "ro")
    assert str(err.value) == (f"output folder '{tmp_path / 'ro'}' is not writable: "
                              "Read-only file system")


# -- nothing to couple ---------------------------------------------------------------------

def test_several_components_without_connections_is_exit_2(fmu_dir, tmp_path):
    sc = tmp_path / "loose.toml"
    sc.write_text(OSCILLATOR.format(stop=0.1, step=0.01).split("[[connections]]")[0]
                  .replace("[simulation]", "connections = []\n[simulation]"))
    r = railcosim("run", sc, "--out", tmp_path / "o")
    assert r.returncode == 2
    line = refusal(r)
    assert "nothing to couple" in line and "m1, m2" in line
    assert not (tmp_path / "o" / "results.csv").exists()


def test_a_component_no_connection_names_is_exit_2(fmu_dir, tmp_path):
    sc = oscillator(tmp_path)
    sc.write_text(sc.read_text() + '[components.ramp]\nfmu = "Ramp"\n')
    r = railcosim("run", sc, "--out", tmp_path / "o")
    assert r.returncode == 2
    assert "nothing couples component 'ramp'" in refusal(r)


def test_one_component_alone_is_a_run(fmu_dir, tmp_path):
    sc = tmp_path / "ramp.toml"
    sc.write_text('[simulation]\nstop_time = 0.1\nstep = 0.01\n[components.r]\nfmu = "Ramp"\n'
                  "[components.r.parameters]\nslope = 2.0\n")
    r = railcosim("run", sc, "--out", tmp_path / "o", "--no-plots")
    assert r.returncode == 0, r.stderr
    last = (tmp_path / "o" / "results.csv").read_text().splitlines()[-1].split(",")
    assert float(last[0]) == pytest.approx(0.1) and float(last[1]) == pytest.approx(0.2)


# -- Ctrl-C --------------------------------------------------------------------------------

def test_ctrl_c_during_the_steps_is_exit_130_with_the_results_kept(fmu_dir, tmp_path):
    out = tmp_path / "o"
    # 100 s of 1 ms steps: minutes of wall time, so the run is surely still stepping
    sc = oscillator(tmp_path, stop=100.0, step=0.001)
    # a shell's background job ignores SIGINT and a child inherits that: restore it
    proc = subprocess.Popen(
        [sys.executable, "-m", "railcosim", "run", str(sc), "--out", str(out), "--no-plots"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        lines = []
        while not any(" 0 % (t = 0 s" in line for line in lines):   # the steps have begun
            line = proc.stderr.readline()
            assert line, "".join(lines)
            lines.append(line)
        time.sleep(0.5)
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr and "FATAL" not in stderr and "failed" not in stderr
    last = stderr.strip().splitlines()[-1]
    assert last.startswith("railcosim run: interrupted at t = ") and \
        last.endswith(f" s; results kept in {out}"), last
    t = float(last.split("t = ")[1].split(" s;")[0])
    assert 0 < t < 100
    rows = (out / "results.csv").read_text().splitlines()
    assert float(rows[-1].split(",")[0]) == pytest.approx(t)   # every step up to the stop
    assert len(rows) == 1 + round(t / 0.001) + 1
    summary = json.loads((out / "summary.json").read_text())
    assert not summary["completed"] and summary["stop_reason"].startswith("interrupted")


def test_ctrl_c_through_the_api_keeps_the_csv_and_raises_keyboard_interrupt(fmu_dir, tmp_path,
                                                                            monkeypatch):
    from railcosim.master.run import RunInterrupted

    # under a shell's background job SIGINT is ignored, which the run respects: pretend not
    previous = signal.getsignal(signal.SIGINT)
    if previous is not signal.default_int_handler:
        monkeypatch.setattr(signal, "getsignal", lambda s: signal.default_int_handler)

    def ctrl_c(fraction):   # the user presses Ctrl-C a third of the way
        if fraction >= 1 / 3:
            os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(KeyboardInterrupt) as err:
        simulate(Scenario.from_dict(oscillator_data(stop=0.3, step=0.01)), tmp_path,
                 progress=ctrl_c)
    assert isinstance(err.value, RunInterrupted)
    run = err.value.result
    assert run.interrupted and not run.completed and run.steps == 10
    assert run.stop_reason == "interrupted at t = 0.1 s"
    assert len(run.results.time) == 11 and run.results.time[-1] == pytest.approx(0.1)
    monkeypatch.undo()
    assert signal.getsignal(signal.SIGINT) is previous   # the handler was put back


# -- internal errors -----------------------------------------------------------------------

BUG = """
import sys
import railcosim.master.run as run
from railcosim import cli

def broken(*args, **kwargs):
    return {}["a bug"]

run.simulate = broken
sys.exit(cli.main(sys.argv[1:]))
"""


@pytest.mark.parametrize("verbose", [False, True])
def test_an_internal_error_is_one_line_with_the_traceback_behind_v(fmu_dir, tmp_path,
                                                                   verbose):
    args = ["-v"] if verbose else []
    r = subprocess.run([sys.executable, "-c", BUG, *args, "run", str(oscillator(tmp_path)),
                        "--out", str(tmp_path / "o")], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 1
    last = r.stderr.strip().splitlines()[-1]
    assert last.startswith("railcosim run: internal error: KeyError: 'a bug'")
    if verbose:
        assert "Traceback" in r.stderr and "in broken" in r.stderr
    else:
        assert refusal(r) == last and last.endswith("(run with -v for the traceback)")


# -- extends -------------------------------------------------------------------------------

RIGID = """
extends = "y32_defect_2.1mm.toml"   # the default scenario, found among the packaged ones
[simulation]
stop_time = 0.005                   # twenty steps of the default's 0.25 ms
[components.track]
replace = true                      # nothing of the elastic track is inherited
fmu = "RigidTrack"
[components.track.parameters]
n_axles = 2
"axle1.offset" = 1.28
"axle2.offset" = -1.28
"irregularity.kind" = "defect"
"irregularity.defect_lateral_amplitude" = 2.1e-3
"""


def test_extends_swaps_the_track_of_the_default_scenario(fmu_dir, tmp_path):
    path = tmp_path / "rigid.toml"
    path.write_text(RIGID)
    scenario = Scenario.from_file(path)
    default = Scenario.from_file("y32_defect_2.1mm")
    assert [c.name for c in scenario.components] == [c.name for c in default.components]
    track = scenario.component("track")
    # nothing of the elastic track's static state is typed (it is bound from the bogie)
    assert track.fmu == "RigidTrack" and not any(k.startswith("static.")
                                                 for k in track.parameters)
    assert track.parameters["axle2.offset"] == -1.28
    assert scenario.component("bogie") == default.component("bogie")
    assert scenario.simulation.algorithm == "implicit"   # the rest inherited
    r = railcosim("run", path, "--out", tmp_path / "o", "--no-plots")
    assert r.returncode == 0, r.stderr
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["completed"]
    assert summary["steps"] == round(0.005 / default.simulation.step) == 20
    # a rigid track: the rail is where the irregularity puts it (no rail deflection)
    rows = Results.from_csv(tmp_path / "o" / "results.csv")
    assert list(rows["track.axle1.left.rail_lateral"]) == \
        list(rows["track.axle1.irregularity_lateral"])


def test_extends_removes_an_inherited_parameter(tmp_path):
    path = tmp_path / "rm.toml"
    path.write_text('extends = "y32_defect_2.1mm"\n[components.track]\nfmu = "RigidTrack"\n'
                    'remove_parameters = ["irregularity.defect_start"]\n')
    track = Scenario.from_file(path).component("track")
    assert track.fmu == "RigidTrack" and "irregularity.defect_start" not in track.parameters
    assert track.parameters["irregularity.defect_wavelength"] == 18.0   # the others kept


def test_the_extends_examples_of_the_scenario_docstring_load(fmu_dir, tmp_path):
    from railcosim.master import load_system, scenario

    text = scenario.__doc__.split("What a file that ``extends`` another changes, and how::")[1]
    examples = [text.split("or, for a whole new")[0],
                text.split("is kept)::")[1].split("``replace`` and")[0]]
    for k, example in enumerate(examples):
        path = tmp_path / f"example{k}.toml"
        path.write_text("\n".join(line[4:] for line in example.splitlines()))
        loaded = Scenario.from_file(path)
        assert loaded.component("track").fmu == "RigidTrack"
        assert "irregularity.defect_start" not in loaded.component("track").parameters
        load_system(loaded)   # every parameter one the FMUs have


@pytest.mark.parametrize("text, words", [
    ('extends = "y32_defect_2.1mm"\n[components.track]\nremove_parameters = ["nope"]\n',
     ["remove_parameters: nope is not a parameter it inherits", "irregularity.defect_start"]),
    ('extends = "y32_defect_2.1mm"\n[components.truck]\nreplace = true\nfmu = "RigidTrack"\n',
     ["no component 'truck' to replace", "bogie, track"]),
    ('[simulation]\nstop_time = 1.0\nstep = 0.1\n[components.r]\nfmu = "Ramp"\n'
     'replace = true\n', ["replace: only a scenario that extends another"]),
    ('extends = "y32_defect_2.1mm"\n[components.track]\nreplace = "yes"\n',
     ["replace = 'yes' must be true or false"]),
])
def test_a_bad_extends_directive_is_one_line(tmp_path, text, words):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    r = railcosim("run", path, "--out", tmp_path / "o")
    assert r.returncode == 2
    line = refusal(r)
    assert "bad.toml" in line
    for w in words:
        assert w in line


# -- progress on a stderr that is no terminal ----------------------------------------------

def test_builds_and_run_progress_are_lines_on_stderr(tmp_path):
    sc = tmp_path / "ramp.toml"
    sc.write_text('[simulation]\nstop_time = 1.0\nstep = 0.01\n[components.r]\nfmu = "Ramp"\n')
    fmus = tmp_path / "fmus"   # empty: the Ramp FMU is built first
    r = railcosim("--fmu-dir", fmus, "run", sc, "--out", tmp_path / "o", "--no-plots")
    assert r.returncode == 0, r.stderr
    lines = r.stderr.splitlines()   # (a machine without a C compiler adds a warning)
    build = lines.index(f"building Ramp.fmu into {fmus} ...")
    assert lines[build + 1].startswith("built Ramp.fmu in ")
    progress = [line for line in lines if line.startswith("ramp: ")]
    assert [int(line.split(":")[1].split("%")[0]) for line in progress] == \
        list(range(0, 101, 5))
    assert lines.index(progress[0]) > build + 1
    assert lines[-1].startswith("ramp: 100 % (t = 1 s of 1 s, ")


def test_validate_says_it_builds_first(fmu_dir):
    r = railcosim("validate")
    assert r.returncode == 0, r.stderr
    assert r.stderr.splitlines()[0] == (f"railcosim validate: first building the FMUs missing "
                                        f"or out of date in {fmu_dir}")
