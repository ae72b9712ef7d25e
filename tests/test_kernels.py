"""The compiled kernels (``fmus/common/kernels.py``, issue 13 item 1): the switch, the compile
cache across FMU extractions, processes and module names, its warm-up by the build, and
interpreted and compiled models agreeing to 1e-12 relative.

Every check that depends on the mode runs in fresh interpreters: ``kernels.COMPILED`` is
fixed when the module is imported (``RAILCOSIM_NUMBA``), and a cache is only worth what a
new process finds in it.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from railcosim.fmus.common import kernels
from railcosim.master import build

numba = pytest.importorskip("numba")

KERNELS_SOURCE = Path(kernels.__file__)


def _env(**extra) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "RAILCOSIM_NUMBA"}
    env.update({k: str(v) for k, v in extra.items()})
    return env


def _python(code: str, *args, env=None, timeout=600) -> str:
    proc = subprocess.run([sys.executable, "-c", code, *map(str, args)], capture_output=True,
                          text=True, env=env, timeout=timeout)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc.stdout


# -- (a) the switch ---------------------------------------------------------------------------

SWITCH = """
import importlib, inspect, json, pkgutil, sys
import railcosim.fmus as fmus
from railcosim.fmus.common import kernels
from railcosim.fmus.common.kernels import kernel

def probe(x):
    return 2.0 * x

k = kernel(probe)
dispatchers, seen = [], set()
for info in pkgutil.walk_packages(fmus.__path__, "railcosim.fmus."):
    module = importlib.import_module(info.name)
    for name, value in vars(module).items():
        if type(value).__module__.startswith("numba") and hasattr(value, "py_func") \\
                and id(value) not in seen:
            seen.add(id(value))
            dispatchers.append((info.name + "." + name, any(value is d for d in kernels.KERNELS)))
print(json.dumps({"compiled": kernels.COMPILED, "plain": k is probe and inspect.isfunction(k),
                  "type": type(k).__module__ + "." + type(k).__name__, "value": k(1.5),
                  "numba_imported": "numba" in sys.modules, "dispatchers": dispatchers}))
"""


def test_railcosim_numba_0_gives_the_plain_functions_and_imports_no_numba():
    out = json.loads(_python(SWITCH, env=_env(RAILCOSIM_NUMBA="0")))
    assert out["compiled"] is False and out["plain"] is True and out["value"] == 3.0
    assert out["dispatchers"] == [], "numba dispatchers although RAILCOSIM_NUMBA=0"
    assert out["numba_imported"] is False


def test_by_default_kernels_are_numba_dispatchers_with_the_content_keyed_cache():
    out = json.loads(_python(SWITCH, env=_env()))
    assert out["compiled"] is True and out["plain"] is False and out["value"] == 3.0
    assert out["type"] == "numba.core.registry.CPUDispatcher"
    # every compiled function of the models was made by kernels.kernel (so it is cached)
    assert [name for name, made in out["dispatchers"] if not made] == []


# -- (b) the cache survives new folders, processes and module names ---------------------------

CALLEE = '''
import numpy as np
from ..common.kernels import kernel


@kernel
def g(x):
    if x[0] > 1e300:
        raise ValueError("g: x[0] too large")
    return np.sqrt(x * x + OFFSET)


OFFSET = 1.0
'''

CALLER = '''
from ..common.kernels import kernel
from .callee import g

SCALE = 2.0


@kernel
def f(x, out):
    y = g(x)
    for i in range(x.size):
        out[i] = SCALE * y[i]
    return out.sum()


@kernel
def twice(fn, x):
    """A kernel taking a kernel (as a compiled integrator takes a right-hand side)."""
    return fn(fn(x)).sum()
'''

#: In a fresh interpreter: for each (folder, package) pair, f + twice(g) of that package's
#: copy, the message of the ValueError its callee raises, and the cache figures of that copy.
LOAD = """
import importlib, json, sys
import numpy as np
rows = []
for folder, package in zip(sys.argv[1::2], sys.argv[2::2]):
    sys.path.insert(0, folder)
    caller = importlib.import_module(package + ".demo.caller")
    value = caller.f(np.arange(3.0), np.empty(3)) + caller.twice(caller.g, np.arange(3.0))
    try:
        caller.f(np.array([1e301]), np.empty(1))
        message = None
    except ValueError as err:
        message = str(err)
    stats = importlib.import_module(package + ".common.kernels").cache_stats()
    rows.append({"value": value, "message": message, **stats})
print(json.dumps(rows))
"""


def _tree(folder: Path, package: str, callee: str = CALLEE) -> list[str]:
    """A source tree like an FMU's bundle: ``package/common/kernels.py`` (this checkout's)
    and ``package/demo/`` with a kernel calling a kernel of another file."""
    root = folder / package
    for sub in ("common", "demo"):
        (root / sub).mkdir(parents=True)
        (root / sub / "__init__.py").write_text("")
    (root / "__init__.py").write_text(f'"""{package}: a bundle of its own"""\n')
    shutil.copyfile(KERNELS_SOURCE, root / "common" / "kernels.py")
    (root / "demo" / "callee.py").write_text(callee)
    (root / "demo" / "caller.py").write_text(CALLER)
    stamp = 1_000_000_000 + 1000 * sum(package.encode())
    for path in root.rglob("*"):
        os.utime(path, (stamp, stamp))      # every copy another mtime
    return [str(folder), package]


def _expected(offset: float) -> float:
    x = np.arange(3.0)
    return 2 * np.sqrt(x ** 2 + offset).sum() + np.sqrt(x ** 2 + 2 * offset).sum()


def _files(cache: Path) -> list[Path]:
    return sorted(p for p in cache.rglob("*") if p.is_file())


def test_a_copy_in_a_new_folder_under_another_name_compiles_nothing(tmp_path):
    cache = tmp_path / "cache"
    env = _env(RAILCOSIM_CACHE_DIR=cache)
    one = _tree(tmp_path / "one", "rcs_demo_1111")
    two = _tree(tmp_path / "two", "rcs_demo_2222")
    expected = _expected(1.0)

    (first,) = json.loads(_python(LOAD, *one, env=env))
    assert first["compiled"] >= 3 and first["loaded"] == 0       # f, its callee g, twice
    assert first["value"] == pytest.approx(expected, rel=1e-15)
    assert first["message"] == "g: x[0] too large"
    files = _files(cache)
    assert any(p.suffix == ".nbc" for p in files)

    (second,) = json.loads(_python(LOAD, *two, env=env))
    assert second["compiled"] == 0 and second["loaded"] >= 1
    assert second["value"] == first["value"] and second["message"] == first["message"]
    assert _files(cache) == files                                  # nothing new written

    both = json.loads(_python(LOAD, *one, *two, env=env))          # both in one process
    assert [r["compiled"] for r in both] == [0, 0]
    assert [r["value"] for r in both] == [first["value"]] * 2


def test_a_change_in_a_callees_file_recompiles_its_callers(tmp_path):
    env = _env(RAILCOSIM_CACHE_DIR=tmp_path / "cache")
    json.loads(_python(LOAD, *_tree(tmp_path / "one", "rcs_demo_1111"), env=env))
    changed = _tree(tmp_path / "two", "rcs_demo_2222", CALLEE.replace("OFFSET = 1.0",
                                                                      "OFFSET = 4.0"))
    (row,) = json.loads(_python(LOAD, *changed, env=env))
    assert row["compiled"] >= 2
    assert row["value"] == pytest.approx(_expected(4.0), rel=1e-15)


def test_a_corrupt_cache_recompiles_and_is_rewritten(tmp_path):
    cache = tmp_path / "cache"
    env = _env(RAILCOSIM_CACHE_DIR=cache)
    one = _tree(tmp_path / "one", "rcs_demo_1111")
    (good,) = json.loads(_python(LOAD, *one, env=env))
    for path in _files(cache):
        path.write_bytes(b"\x80\x04not a pickle")
    (row,) = json.loads(_python(LOAD, *one, env=env))
    assert row["value"] == good["value"] and row["message"] == good["message"]
    assert row["compiled"] >= 1
    (again,) = json.loads(_python(LOAD, *one, env=env))
    assert again["compiled"] == 0 and again["value"] == good["value"]


SIGNATURES = """
import importlib, json, sys
import numpy as np
sys.path.insert(0, sys.argv[1])
callee = importlib.import_module(sys.argv[2] + ".demo.callee")
floats, ints = callee.g(np.array([0.5, 1.5, 2.5])), callee.g(np.array([1, 2, 3]))
stats = importlib.import_module(sys.argv[2] + ".common.kernels").cache_stats()
print(json.dumps({"values": floats.tolist() + ints.tolist(), **stats}))
"""


def test_an_index_pointing_at_another_signatures_data_recompiles(tmp_path):
    """Two processes saving two signatures of one kernel at once can leave the index
    pointing at the other one's data file (numba's index is read, updated and written):
    the data file's own key is checked."""
    cache = tmp_path / "cache"
    env = _env(RAILCOSIM_CACHE_DIR=cache)
    one = _tree(tmp_path / "one", "rcs_demo_1111")
    good = json.loads(_python(SIGNATURES, *one, env=env))
    assert good["compiled"] == 2
    first, second = sorted(p for p in _files(cache) if p.name.startswith("callee.g-"))[:2]
    assert first.suffix == second.suffix == ".nbc"
    a, b = first.read_bytes(), second.read_bytes()
    first.write_bytes(b)
    second.write_bytes(a)
    swapped = json.loads(_python(SIGNATURES, *one, env=env))
    assert swapped["values"] == good["values"] and swapped["compiled"] == 2


def test_an_unusable_cache_folder_still_runs_the_kernels(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    one = _tree(tmp_path / "one", "rcs_demo_1111")
    (row,) = json.loads(_python(LOAD, *one, env=_env(RAILCOSIM_CACHE_DIR=blocker / "x")))
    assert row["value"] == pytest.approx(_expected(1.0), rel=1e-15)
    assert row["message"] == "g: x[0] too large"


#: In a fresh interpreter, every FMU (path, bundled package) through fmpy (each extracted
#: into a new temporary folder), and the cache figures of its kernels.
RUN_FMUS = """
import json, sys
from fmpy import simulate_fmu
stats = {}
for path, package in zip(sys.argv[1::2], sys.argv[2::2]):
    simulate_fmu(path, stop_time=0.004, output_interval=0.002, validate=False)
    stats[package] = sys.modules[package + ".common.kernels"].cache_stats()
print(json.dumps(stats))
"""


def test_after_the_builds_warm_up_a_fresh_fmu_instance_compiles_nothing(fmu_paths):
    paths = [fmu_paths[name] for name in build.PRODUCT_FMUS]
    bundles = {p: build.bundle(p) for p in paths}
    with_kernels = [p for p in paths if bundles[p].has_kernels]
    if not with_kernels:
        pytest.skip("no product FMU defines kernels yet")
    build.warm_up(with_kernels, log=None)        # nothing to do after the fixture's build
    assert all(build.warm_marker(p, bundles[p]).is_file() for p in with_kernels)
    args = [a for p in with_kernels for a in (p, bundles[p].package)]
    stats = json.loads(_python(RUN_FMUS, *args, env=_env()).strip().splitlines()[-1])
    assert {p.stem: stats[bundles[p].package]["compiled"] for p in with_kernels} == \
        {p.stem: 0 for p in with_kernels}
    # each FMU whose kernels the warm-up's steps called (its marker holds its figures)
    # loads them from the cache now
    warmed = {p: json.loads(build.warm_marker(p, bundles[p]).read_text()) for p in with_kernels}
    used = [p for p, m in warmed.items() if m["compiled"] + m["loaded"] > 0]
    assert used, "no FMU called a kernel in two steps"
    assert {p.stem: stats[bundles[p].package]["loaded"] >= 1 for p in used} == \
        {p.stem: True for p in used}


def test_a_product_fmu_extracted_twice_into_an_empty_cache_compiles_once(fmu_paths, tmp_path):
    """The rigid track, the product FMU of fewest kernels (the bogie's first use costs ~27 s
    CPU: benchmarks/instantiation.py; every FMU after the warm-up: the test above)."""
    fmu = fmu_paths["RigidTrack"]
    info = build.bundle(fmu)
    if not info.has_kernels:
        pytest.skip("the track defines no kernels yet")
    cache = tmp_path / "cache"
    env = _env(RAILCOSIM_CACHE_DIR=cache)
    first = json.loads(_python(RUN_FMUS, fmu, info.package, env=env).splitlines()[-1])
    files = _files(cache)
    second = json.loads(_python(RUN_FMUS, fmu, info.package, env=env).splitlines()[-1])
    assert first[info.package]["compiled"] >= 1 and first[info.package]["loaded"] == 0
    assert second[info.package]["compiled"] == 0
    assert second[info.package]["loaded"] >= 1
    assert _files(cache) == files                        # the second wrote nothing


def test_the_warm_up_runs_each_fmu_once_says_how_long_and_marks_it(fmu_paths, tmp_path,
                                                                    monkeypatch):
    monkeypatch.setenv("RAILCOSIM_CACHE_DIR", str(tmp_path / "cache"))
    fmu = fmu_paths["Adder"]             # a small FMU: its bundle holds common/'s kernels
    assert build.bundle(fmu).has_kernels
    lines = []
    stats = build.warm_up([fmu], log=lines.append)
    assert set(stats) == {build.bundle(fmu).package}
    assert len(lines) == 1 and lines[0].startswith("warmed   the kernels of 1 FMU(s) in ")
    assert " s CPU; " in lines[0] and str(tmp_path / "cache") in lines[0]
    marker = build.warm_marker(fmu)
    assert marker.is_file() and marker.is_relative_to(tmp_path / "cache")
    assert build.warm_up([fmu], log=lines.append) is None and len(lines) == 1   # done


def test_the_fmu_stamp_read_from_its_zip_is_the_stamp_its_kernels_compute(fmu_paths,
                                                                           tmp_path):
    import zipfile

    fmu = fmu_paths["Y32Bogie"]
    info = build.bundle(fmu)
    zipfile.ZipFile(fmu).extractall(tmp_path)
    assert kernels.tree_digest(str(tmp_path / "resources" / info.package)) == info.stamp


# -- (c) interpreted and compiled agree -------------------------------------------------------

#: (label, parameters, state values, input values) of each model beside its defaults
VARIANTS: dict[str, list[tuple[str, dict, dict, dict]]] = {
    "RigidTrack": [
        ("defect", {"irregularity.kind": "defect"}, {}, {"vehicle.position": 14.5,
                                                         "vehicle.speed": 30.0}),
        ("random", {"irregularity.kind": "random"}, {}, {"vehicle.position": 123.4,
                                                         "vehicle.speed": 30.0}),
    ],
    "ElasticTrack": [
        ("defect", {"irregularity.kind": "defect"}, {}, {"vehicle.position": 14.5,
                                                         "vehicle.speed": 30.0}),
    ],
    "Y32Bogie": [
        ("flange", {}, "flange", {}),
        ("polach-flange", {"contact.creep_law": "polach"}, "flange", {}),
        ("johnson-vermeulen", {"contact.creep_law": "kalker-johnson-vermeulen"}, {}, {}),
        ("kalker-eq18-spin", {"contact.creep_law": "kalker-eq18",
                              "contact.spin_moment": True}, {}, {}),
        ("table-flange", {"contact.profile": "table",
                          "contact.profile_file": "s1002_uic60_1435.csv"}, "flange", {}),
        ("linearised", {"contact.profile": "linearised"}, {}, {}),
        ("curtius-kniffler", {"contact.friction_law": "curtius-kniffler"}, {}, {}),
    ],
    "CoCoBogie": [
        ("flange", {}, "flange", {}),
    ],
    "Locomotive060EA": [
        ("adhesion", {"traction.mode": "adhesion"}, {"train.speed": 5.0}, {}),
        ("force", {"traction.mode": "force", "traction.distribution": "individual"},
         {"train.speed": 20.0}, {}),
    ],
    "CoachMessouci": [
        ("moving", {}, {"train.speed": 30.0}, {}),
    ],
}

#: perturbation scale by unit (plus 1 % of the value): a few mm, mrad, cm/s, kN
SCALES = {"m": 2e-3, "rad": 2e-3, "m/s": 2e-2, "rad/s": 2e-2, "N": 2e3, "N.m": 2e3,
          "1/m": 2e-4}

EVALUATE = """
import importlib, json, sys
import numpy as np
from railcosim.master import build
from railcosim.fmus.common import kernels

variants, scales, out = json.loads(sys.argv[1]), json.loads(sys.argv[2]), sys.argv[3]
results = {}
for name, spec in build.PRODUCT_FMUS.items():
    cls = getattr(importlib.import_module("railcosim.fmus." + spec.module), spec.model_class)
    for label, params, states, inputs in [["default", {}, {}, {}]] + variants.get(name, []):
        model = cls(params)
        x0, u0 = model.initial_state().astype(float), model.default_inputs().astype(float)
        if states == "flange":            # wheelsets shifted beyond the flange clearance
            shift = model.p["contact.flange_clearance"] + 3e-3
            states = {f"axle{i + 1}.wheelset.y": shift * (-1) ** i
                      for i in range(model.n_wheelsets)}
        for k, v in states.items():
            x0[model.state_index(k)] = v
        for k, v in inputs.items():
            u0[model.input_index(k)] = v
        rng = np.random.default_rng(13)
        def kick(specs, v):
            s = np.array([scales.get(p.unit, 1e-3) for p in specs]) + 1e-2 * np.abs(v)
            return v + s * rng.standard_normal(v.size)
        dx, du = kick(model.state_specs, x0), kick(model.input_specs, u0)
        for point, (x, u) in {"initial": (x0, u0), "state": (dx, u0), "inputs": (x0, du),
                              "both": (dx, du)}.items():
            key = f"{name}/{label}/{point}"
            y = np.asarray(model.outputs(0.01, x.copy(), u.copy()), dtype=float)
            f = np.asarray(model.derivatives(0.01, x.copy(), u.copy()), dtype=float) \\
                if model.n_states else np.zeros(0)
            results[key + "/outputs"] = y
            results[key + "/derivatives"] = f
np.savez(out, **results)
print(json.dumps({**kernels.cache_stats(), "numba": kernels.COMPILED}))
"""


def _evaluate(tmp_path: Path, mode: str) -> tuple[dict, dict]:
    out = tmp_path / f"{mode}.npz"
    env = _env(RAILCOSIM_NUMBA="0") if mode == "interpreted" else _env()
    info = json.loads(_python(EVALUATE, json.dumps(VARIANTS), json.dumps(SCALES), out,
                              env=env).strip().splitlines()[-1])
    with np.load(out) as data:
        return info, {k: data[k] for k in data.files}


def test_interpreted_and_compiled_models_agree_to_1e_12(tmp_path):
    """Every model of the build registry, defaults and variants (flange contact: every
    wheelset shifted 3 mm beyond the flange clearance), at the initial state, a perturbed
    state, perturbed inputs and both: outputs and derivatives of the interpreted and the
    compiled mode agree to 1e-12 relative to the larger of the two values (an exact zero
    against round-off: to 1e-12 of the largest entry of the vector)."""
    plain_info, plain = _evaluate(tmp_path, "interpreted")
    fast_info, fast = _evaluate(tmp_path, "compiled")
    assert plain_info["numba"] is False and fast_info["numba"] is True
    assert plain_info["kernels"] == 0 and fast_info["kernels"] > 0
    assert sorted(plain) == sorted(fast)
    assert len({k.split("/")[0] for k in plain}) == len(build.PRODUCT_FMUS)
    bad = []
    for key in sorted(plain):
        a, b = plain[key], fast[key]
        assert a.shape == b.shape, key
        assert np.isfinite(a).all() and np.isfinite(b).all(), key
        scale = np.maximum(np.maximum(np.abs(a), np.abs(b)),
                           1e-12 * max(np.abs(a).max(initial=0.0), np.abs(b).max(initial=0.0)))
        err = np.abs(a - b) / np.where(scale > 0, scale, 1.0)
        if err.size and err.max() > 1e-12:
            i = int(err.argmax())
            bad.append(f"{key}[{i}]: {a[i]!r} vs {b[i]!r} (rel {err[i]:.1e})")
    assert not bad, "\n".join(bad[:20])
