"""railcosim's own FMI 2.0 export layer (master/fmi2_export): refusals a host survives and a
clean foreign host.

pythonfmu 0.7.0's binary turns any Python exception into fmi2Fatal and a C host that frees
its instances aborts at exit; these tests hold our layer to: fmi2Error with the message
logged, the instance still usable, no libpython needed in the host, one libpython in a
Python host, free + instantiate again, unload + reload, and a clean exit.
"""

from __future__ import annotations

import ctypes
import math
import os
import shutil
import subprocess
import zipfile
from pathlib import Path

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)

from railcosim.master import build

FMI2_ERROR, FMI2_FATAL = 3, 4


class Host:
    """One FMU instance driven by fmpy, with its log kept."""

    def __init__(self, path: Path, unzip_dir: Path, name: str = "inst"):
        self.md = read_model_description(str(path))
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.messages: list[tuple[int, str, str]] = []
        self._logger = fmi2CallbackLoggerTYPE(self._log)
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = self._logger
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(_calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(_free)
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=str(unzip_dir),
                             modelIdentifier=self.md.coSimulation.modelIdentifier,
                             instanceName=name)

    def _log(self, env, name, status, category, message):
        self.messages.append((status, (category or b"").decode(), message.decode()))

    def start(self):
        self.fmu.instantiate(callbacks=self._callbacks)
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        return self

    def vr(self, name: str) -> int:
        return self.vars[name].valueReference

    def free(self):
        """fmi2FreeInstance only (the library stays loaded, as in master/component.py)."""
        self.fmu.fmi2FreeInstance(self.fmu.component)

    def errors(self) -> list[str]:
        return [m for s, c, m in self.messages if s == FMI2_ERROR and c == "logStatusError"]


_libc = ctypes.CDLL(None)
_libc.calloc.restype = ctypes.c_void_p
_libc.calloc.argtypes = [ctypes.c_size_t, ctypes.c_size_t]
_libc.free.argtypes = [ctypes.c_void_p]


def _calloc(n, size):
    return _libc.calloc(n, size)


def _free(ptr):
    _libc.free(ptr)


@pytest.fixture(scope="module")
def unzipped(fmu_paths, tmp_path_factory):
    """Each FMU unpacked once for this module."""
    root = tmp_path_factory.mktemp("unzipped")
    return {name: Path(extract(str(p), str(root / name))) for name, p in fmu_paths.items()}


def _ranged_real_parameter(host: Host) -> str:
    for v in host.md.modelVariables:
        if v.causality == "parameter" and v.type == "Real" and "allowed: [" in v.description:
            return v.name
    raise AssertionError("no ranged Real parameter")


# -- (a) refusals a host survives ---------------------------------------------------------
@pytest.mark.parametrize("name", sorted(build.PRODUCT_FMUS))
def test_bad_parameter_is_fmi2_error_with_its_name_and_the_instance_survives(
        name, fmu_paths, unzipped):
    host = Host(fmu_paths[name], unzipped[name]).start()
    pname = _ranged_real_parameter(host)
    host.fmu.setReal([host.vr(pname)], [math.nan])
    with pytest.raises(FMICallException) as refused:
        host.fmu.exitInitializationMode()
    assert refused.value.status == FMI2_ERROR
    assert not [m for m in host.messages if m[0] == FMI2_FATAL]
    assert any(f"'{pname}'" in m and "nan" in m for m in host.errors()), host.messages
    assert host.fmu.fmi2Terminate(host.fmu.component) == 0
    host.free()
    # and the same library takes a new, good instance after the refused one
    host.messages.clear()
    host.start()
    host.fmu.exitInitializationMode()
    host.fmu.doStep(0.0, 1e-3)
    host.fmu.terminate()
    host.free()
    assert not host.errors()


def test_negative_mass_is_refused_with_its_range(fmu_paths, unzipped):
    host = Host(fmu_paths["ElasticTrack"], unzipped["ElasticTrack"]).start()
    host.fmu.setReal([host.vr("rail.mass")], [-1.0])
    with pytest.raises(FMICallException) as refused:
        host.fmu.exitInitializationMode()
    assert refused.value.status == FMI2_ERROR
    assert host.errors()[0] == ("parameter 'rail.mass' = -1.0 is outside the allowed range "
                                "[0.001, 100000] kg")
    assert "fmi2ExitInitializationMode refused (ParameterError" in host.errors()[1]
    assert host.fmu.fmi2Terminate(host.fmu.component) == 0
    host.free()


def test_python_exception_in_a_callback_is_fmi2_error_and_the_instance_goes_on(
        fmu_paths, unzipped):
    host = Host(fmu_paths["ElasticTrack"], unzipped["ElasticTrack"]).start()
    host.fmu.exitInitializationMode()
    out = host.vr("axle1.left.rail_lateral")
    # an unknown value reference: a KeyError inside the slave's get_real
    with pytest.raises(FMICallException) as refused:
        host.fmu.getReal([out, 999999])
    assert refused.value.status == FMI2_ERROR
    assert any("fmi2GetReal failed: KeyError: 999999" in m for m in host.errors())
    # a type mismatch: a Real read as an Integer
    with pytest.raises(FMICallException) as refused:
        host.fmu.getInteger([out])
    assert refused.value.status == FMI2_ERROR
    assert any("fmi2GetInteger failed: TypeError" in m for m in host.errors())
    host.fmu.doStep(0.0, 1e-3)
    assert math.isfinite(host.fmu.getReal([out])[0])
    assert host.fmu.fmi2Terminate(host.fmu.component) == 0
    host.free()


def test_every_value_type_goes_through_and_the_references_are_read_each_call(
        fmu_paths, unzipped):
    host = Host(fmu_paths["RigidTrack"], unzipped["RigidTrack"]).start()
    kind, n_axles = host.vr("irregularity.kind"), host.vr("n_axles")
    offsets = [host.vr("axle1.offset"), host.vr("axle2.offset")]
    host.fmu.setString([kind], ["defect"])
    host.fmu.setInteger([n_axles], [2])
    host.fmu.setReal(offsets, [2.5, -2.5])
    assert host.fmu.getString([kind]) == [b"defect"]
    assert host.fmu.getInteger([n_axles]) == [2]
    # the same number of references, other references: never a stale answer
    assert host.fmu.getReal(offsets[:1]) == [2.5]
    assert host.fmu.getReal(offsets[1:]) == [-2.5]
    assert host.fmu.getReal(offsets[::-1]) == [-2.5, 2.5]
    with pytest.raises(FMICallException) as refused:
        host.fmu.getBoolean([n_axles])       # an Integer read as a Boolean
    assert refused.value.status == FMI2_ERROR
    assert any("fmi2GetBoolean failed: TypeError" in m for m in host.errors())
    host.fmu.exitInitializationMode()
    host.fmu.terminate()
    host.free()


def test_instances_step_from_several_threads(fmu_paths, unzipped):
    """Each call takes the GIL itself: two instances stepped at once from two threads give
    what one instance gives alone."""
    import threading

    def run(host, out):
        host.start()
        host.fmu.exitInitializationMode()
        for k in range(50):
            host.fmu.setReal([host.vr("vehicle.position"), host.vr("axle1.left.force_lateral")],
                             [k * 0.01, 5e3 * math.sin(k / 5)])
            host.fmu.doStep(k * 1e-3, 1e-3)
        out.append(host.fmu.getReal([host.vr("axle1.left.rail_lateral")])[0])
        host.fmu.terminate()
        host.free()

    alone: list[float] = []
    run(Host(fmu_paths["ElasticTrack"], unzipped["ElasticTrack"], "alone"), alone)
    together: list[float] = []
    threads = [threading.Thread(target=run, args=(
        Host(fmu_paths["ElasticTrack"], unzipped["ElasticTrack"], f"t{i}"), together))
        for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert alone[0] != 0.0 and together == alone * 2


def test_functions_these_fmus_do_not_provide_return_fmi2_error_with_a_reason(
        fmu_paths, unzipped):
    host = Host(fmu_paths["Adder"], unzipped["Adder"]).start()
    host.fmu.exitInitializationMode()
    dll, c = host.fmu.dll, host.fmu.component
    vr = (ctypes.c_uint * 1)(0)
    real = (ctypes.c_double * 1)(0.0)
    order = (ctypes.c_int * 1)(1)
    calls = {
        "fmi2CancelStep": (c,),
        "fmi2GetDirectionalDerivative": (c, vr, ctypes.c_size_t(1), vr, ctypes.c_size_t(1),
                                         real, real),
        "fmi2SetRealInputDerivatives": (c, vr, ctypes.c_size_t(1), order, real),
        "fmi2GetRealOutputDerivatives": (c, vr, ctypes.c_size_t(1), order, real),
    }
    for function, args in calls.items():
        getattr(dll, function).restype = ctypes.c_int
        assert getattr(dll, function)(*args) == FMI2_ERROR, function
        assert host.errors()[-1].startswith(f"{function}: "), host.messages
    host.fmu.doStep(0.0, 0.25)
    last = ctypes.c_double(-1.0)
    dll.fmi2GetRealStatus.restype = ctypes.c_int
    assert dll.fmi2GetRealStatus(c, 2, ctypes.byref(last)) == 0     # fmi2LastSuccessfulTime
    assert last.value == 0.25
    host.fmu.terminate()
    host.free()


def test_fmpy_simulate_fmu_loads_and_unloads_the_library_again_and_again(fmu_paths):
    """fmpy.simulate_fmu unpacks, loads, frees and unloads the binary on every call (which
    corrupted pythonfmu 0.7.0's embedded interpreter); three runs give one answer."""
    import fmpy

    finals = {tuple(fmpy.simulate_fmu(str(fmu_paths["Ramp"]), stop_time=0.5,
                                      output_interval=0.1)[-1]) for _ in range(3)}
    assert len(finals) == 1 and finals.pop()[0] == pytest.approx(0.5)


def test_serialised_state_round_trips_through_the_layer(fmu_paths, unzipped):
    host = Host(fmu_paths["ElasticTrack"], unzipped["ElasticTrack"]).start()
    host.fmu.exitInitializationMode()
    outs = [v.valueReference for v in host.md.modelVariables if v.causality == "output"]
    host.fmu.setReal([host.vr("axle1.left.force_lateral")], [5e3])
    host.fmu.doStep(0.0, 1e-3)
    state = host.fmu.getFMUstate()
    blob = host.fmu.serializeFMUstate(state)
    host.fmu.freeFMUstate(state)
    host.fmu.doStep(1e-3, 1e-3)
    first = host.fmu.getReal(outs)
    restored = host.fmu.deSerializeFMUstate(blob)
    host.fmu.setFMUstate(restored)
    host.fmu.freeFMUstate(restored)
    host.fmu.doStep(1e-3, 1e-3)
    assert host.fmu.getReal(outs) == first
    host.fmu.terminate()
    host.free()


# -- the fast Real get and set (fmus/common/fmi_access.py) -----------------------------------
def _drive(host: Host) -> list:
    """A scripted exchange with the bogie: sets of its inputs (a changing lateral force,
    a state saved and restored, a NaN refused), gets of outputs, inputs, both mixed and
    with repeats, and of a diagnostics local (always the general path); every answer.
    Each set of references comes more than once (the fast access serves it from the
    second time on), the NaN in the set of all inputs."""
    names = [v.name for v in host.md.modelVariables]
    inputs = [host.vr(n) for n in names if host.vars[n].causality == "input"]
    outputs = [host.vr(n) for n in names if host.vars[n].causality == "output"]
    force = inputs[2]
    calls = host.vr("diagnostics.rhs_calls")
    mixed = [outputs[3], inputs[1], outputs[3], inputs[0], outputs[-1]]
    host.fmu.exitInitializationMode()
    answers = [host.fmu.getReal(outputs), host.fmu.getReal(inputs)]
    base = host.fmu.getReal(inputs)
    state = None
    for k in range(4):
        values = [v + 1e-4 * (k + 1) * (j % 3) for j, v in enumerate(base)]
        host.fmu.setReal(inputs, values)
        answers.append(host.fmu.getReal(outputs[:5]))     # fed through: evaluated lazily
        host.fmu.setReal([force], [1e3 * k])
        if k == 2:
            state = host.fmu.getFMUstate()
        host.fmu.doStep(k * 5e-4, 5e-4)
        answers += [host.fmu.getReal(outputs), host.fmu.getReal(mixed),
                    host.fmu.getReal(outputs[::-1] + [calls])[:-1]]
    with pytest.raises(FMICallException):                # refused whole: nothing set
        host.fmu.setReal(inputs, [0.5, math.nan] + base[2:])
    answers.append(host.fmu.getReal(inputs))
    host.fmu.setFMUstate(state)
    host.fmu.freeFMUstate(state)
    host.fmu.doStep(2 * 5e-4, 5e-4)
    answers.append(host.fmu.getReal(outputs))
    return answers


def _bogie_slaves(host: Host) -> list:
    """The Python slaves of the bogie FMU that live in this process (its class's name)."""
    import gc

    return [o for o in gc.get_objects()
            if type(o).__name__ == host.md.coSimulation.modelIdentifier]


def test_fast_real_get_and_set_agree_bit_for_bit_with_the_general_path(fmu_paths, unzipped,
                                                                      monkeypatch):
    """Two bogie instances driven alike (``_drive``), the second with RAILCOSIM_FMI_FAST=0
    (every Real get and set through pythonfmu's get_real/set_real): the same answers bit for
    bit, the same refusal of the NaN with its message, and only the first used the fast
    access.  After fmi2Reset the fast access serves the new slave, not the old one."""
    if build.export_binary().command is None:
        pytest.skip("railcosim's FMI export layer is not built here")
    monkeypatch.delenv("RAILCOSIM_FMI_FAST", raising=False)
    fast = Host(fmu_paths["Y32Bogie"], unzipped["Y32Bogie"], name="fast").start()
    answers = _drive(fast)
    fast_slaves = [o for o in _bogie_slaves(fast) if "_rcs_source_map" in vars(o)]
    monkeypatch.setenv("RAILCOSIM_FMI_FAST", "0")
    slow = Host(fmu_paths["Y32Bogie"], unzipped["Y32Bogie"], name="slow").start()
    assert _drive(slow) == answers
    assert len(fast_slaves) == 1                 # the fast one made the map, the slow none
    assert [o for o in _bogie_slaves(slow) if "_rcs_source_map" in vars(o)] == fast_slaves
    second = [v.name for v in fast.md.modelVariables if v.causality == "input"][1]
    for host in (fast, slow):
        refused = [m for m in host.errors() if "is not finite" in m]
        assert len(refused) == 1 and refused[0].startswith(
            f"input '{second}' = nan is not finite; fmi2SetReal refused it and set no value "
            f"(the input keeps"), host.errors()
    monkeypatch.delenv("RAILCOSIM_FMI_FAST")
    outputs = [v.valueReference for v in fast.md.modelVariables if v.causality == "output"]
    before = fast.fmu.getReal(outputs)           # after four steps and a restore
    fast.fmu.reset()                             # a new slave at its start values
    fast.fmu.setupExperiment(startTime=0.0)
    fast.fmu.enterInitializationMode()
    fast.fmu.exitInitializationMode()
    assert fast.fmu.getReal(outputs) == answers[0] != before
    for host in (fast, slow):
        host.fmu.terminate()
        host.free()


# -- the binary and its build ---------------------------------------------------------------
def _linux_binary(fmu: Path) -> bytes:
    with zipfile.ZipFile(fmu) as z:
        return z.read(f"binaries/linux64/{fmu.stem}.so")


def test_fmus_carry_railcosims_binary_compiled_once(fmu_dir, fmu_paths):
    export = build.export_binary()
    if export.command is None:
        pytest.skip(f"railcosim's FMI export layer is not built here: {export.why}")
    libraries = list((fmu_dir / ".fmi2_export").glob("*.so"))
    assert len(libraries) == 1, libraries      # twelve FMUs, one compilation
    for name, path in fmu_paths.items():
        assert _linux_binary(path) == libraries[0].read_bytes(), name


def test_the_library_needs_no_libpython_and_a_python_host_keeps_one(fmu_dir, fmu_paths,
                                                                     unzipped):
    if build.export_binary().command is None:
        pytest.skip("railcosim's FMI export layer is not built here")
    library = next((fmu_dir / ".fmi2_export").glob("*.so"))
    readelf = shutil.which("readelf")
    if readelf:
        dynamic = subprocess.run([readelf, "-d", str(library)], capture_output=True,
                                 text=True, check=True).stdout
        needed = [line for line in dynamic.splitlines() if "(NEEDED)" in line]
        assert needed and not [line for line in needed if "libpython" in line], needed
    host = Host(fmu_paths["Ramp"], unzipped["Ramp"]).start()
    maps = Path("/proc/self/maps").read_text().splitlines()
    libpythons = {line.split()[-1] for line in maps if "libpython3" in line}
    assert len(libpythons) <= 1, libpythons
    host.fmu.exitInitializationMode()
    host.fmu.terminate()
    host.free()


def test_the_c_source_is_part_of_every_fmus_hash(tmp_path, monkeypatch):
    if build.export_binary().command is None:
        pytest.skip("railcosim's FMI export layer is not built here")
    spec = build.TEST_FMUS["Adder"]
    before = build.source_hash(spec)
    changed = tmp_path / "railcosim_fmi2.c"
    changed.write_text(build.EXPORT_SOURCE.read_text() + "/* changed */\n")
    monkeypatch.setattr(build, "EXPORT_SOURCE", changed)
    monkeypatch.setattr(build, "_EXPORT", [])
    assert build.source_hash(spec) != before


def test_without_a_compiler_the_fmu_keeps_pythonfmus_binary_with_a_warning(tmp_path,
                                                                           monkeypatch):
    import pythonfmu

    monkeypatch.setattr(build, "c_compiler", lambda: None)
    monkeypatch.setattr(build, "_EXPORT", [])
    monkeypatch.setattr(build, "_WARNED", [])
    with pytest.warns(RuntimeWarning, match="no C compiler found"):
        (path,) = build.build(["Adder"], tmp_path, specs=build.TEST_FMUS, log=None)
    theirs = Path(pythonfmu.__file__).parent / "resources/binaries/linux64"
    assert _linux_binary(path) == next(theirs.glob("*.so")).read_bytes()
    assert not (tmp_path / ".fmi2_export").exists()


# -- (b) a foreign host: a C master with no Python in it ---------------------------------------
def _host_config(unzipped, bogie: Host, track: Host) -> tuple[str, list, list, list]:
    """The C host's configuration and the same system as Python lists: parameters,
    connections (every bogie output that is a track input and back) and watched Reals."""
    params = [(0, "real", bogie.vr("speed"), 66.22),
              (1, "integer", track.vr("n_axles"), 2),
              (1, "string", track.vr("irregularity.kind"), "defect"),
              (1, "real", track.vr("irregularity.defect_start"), 1.0)]
    links = []
    for a, b, (src, dst) in ((0, 1, (bogie, track)), (1, 0, (track, bogie))):
        for n, v in src.vars.items():
            w = dst.vars.get(n)
            if v.causality == "output" and w is not None and w.causality == "input":
                links.append((a, v.valueReference, b, w.valueReference))
    watches = [(0, bogie.vr("axle1.left.tread_normal_force")),
               (0, bogie.vr("axle1.wheelset.lateral")),
               (1, track.vr("axle1.left.rail_lateral"))]
    lines = [f"fmu {unzipped['Y32Bogie']} Y32Bogie {bogie.md.guid}",
             f"fmu {unzipped['RigidTrack']} RigidTrack {track.md.guid}"]
    lines += [f"{kind} {i} {vr} {value!r}" if kind == "real" else f"{kind} {i} {vr} {value}"
              for i, kind, vr, value in params]
    lines += [f"connect {a} {va} {b} {vb}" for a, va, b, vb in links]
    lines += [f"watch {i} {vr}" for i, vr in watches]
    lines.append(f"bad 1 {track.vr(_ranged_real_parameter(track))} nan")
    return "\n".join(lines) + "\n", params, links, watches


def _reference_run(hosts, params, links, watches, steps, h) -> list[float]:
    """The C host's Jacobi run, with fmpy in this process."""
    for host in hosts:
        host.start()
    for i, kind, vr, value in params:
        setter = {"real": hosts[i].fmu.setReal, "integer": hosts[i].fmu.setInteger,
                  "string": hosts[i].fmu.setString}[kind]
        setter([vr], [value])
    for host in hosts:
        host.fmu.exitInitializationMode()
    for step in range(steps):
        values = [hosts[a].fmu.getReal([va])[0] for a, va, _, _ in links]
        for (_, _, b, vb), value in zip(links, values):
            hosts[b].fmu.setReal([vb], [value])
        for host in hosts:
            host.fmu.doStep(step * h, h)
    result = [hosts[i].fmu.getReal([vr])[0] for i, vr in watches]
    for host in hosts:
        host.fmu.terminate()
        host.free()
    return result


def test_a_c_host_without_python_runs_frees_reinstantiates_reloads_and_exits_cleanly(
        fmu_paths, unzipped, tmp_path, c_host):
    exe = c_host
    bogie = Host(fmu_paths["Y32Bogie"], unzipped["Y32Bogie"], "bogie")
    track = Host(fmu_paths["RigidTrack"], unzipped["RigidTrack"], "track")
    config, params, links, watches = _host_config(unzipped, bogie, track)
    (tmp_path / "host.cfg").write_text(config)
    steps, h = 300, 5e-4
    # no Python for the host: no preload, no PYTHONPATH/PYTHONHOME, an empty folder
    env = {k: v for k, v in os.environ.items()
           if k not in ("LD_PRELOAD", "PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    proc = subprocess.run([str(exe), "host.cfg", str(steps), repr(h)], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=300)
    print(proc.stdout, proc.stderr)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    bad = _ranged_real_parameter(track)
    assert lines[0] == f"refused: RigidTrack vr {track.vr(bad)} = nan with fmi2Error"
    assert f"parameter '{bad}' = nan" in proc.stderr
    assert lines[-1] == "done"
    runs = {int(line.split()[1].rstrip(":")): [float(x) for x in line.split("=")[-1].split()]
            for line in lines if line.startswith("run ")}
    assert sorted(runs) == [1, 2, 3]
    assert runs[1] == runs[2]                     # a fresh instance after the freed one
    assert len(links) >= 2 and all(map(math.isfinite, runs[1]))
    tread, wheelset, rail = runs[1]
    assert 40e3 < tread < 70e3                    # the wheel stands on the rail (~ 54 kN)
    assert 1e-4 < abs(rail) < 3e-3                # the 2.1 mm defect moves the rail ...
    assert 1e-5 < abs(wheelset) < 3e-3            # ... and the wheelset follows it
    reference = _reference_run([bogie, track], params, links, watches, steps, h)
    assert runs[1] == reference                   # the C host and fmpy agree bit for bit
