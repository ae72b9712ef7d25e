"""Build railcosim's FMUs with pythonfmu.

Every FMU is a generated four-line script that subclasses
``railcosim.fmus.common.fmu_base.ModelSlave`` with one plain-Python model.  The script and
the packages it needs (``fmus/common`` plus the model's own package) are bundled under a
*unique* top-level package name, ``rcs_<fmu>_<hash>``: all FMUs loaded in one process share
one interpreter and ``sys.modules``, so two FMUs built from different sources must never
share a module name.

An FMU is rebuilt only when one of the sources it bundles (or this file, the pythonfmu
version, or the FMI export layer) changed: the hash of those sources is part of the package
name and is kept beside the FMU in ``<name>.fmu.sha256``.

The FMU's Linux binary is railcosim's own FMI 2.0 export layer (``fmi2_export/``: C plus a
small Python bridge) in place of pythonfmu 0.7.0's: a Python exception is fmi2Error with its
message logged, never fmi2Fatal, and a host needs no libpython preloaded.  It is compiled
once per build folder and source hash with the system C compiler and this interpreter's
headers, and cached in ``<dest>/.fmi2_export/``.  Without a compiler (or off Linux) the FMU
keeps pythonfmu's binary, with a warning.

Usage::

    python build_fmus.py [--dest build/fmus] [--force] [--tests] [NAME ...]
    railcosim build [...]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import shlex
import shutil
import site
import subprocess
import sys
import sysconfig
import tempfile
import time
import warnings
import zipfile
from dataclasses import dataclass
from pathlib import Path

from railcosim import fmus

FMUS_DIR = Path(fmus.__file__).resolve().parent
ROOT = FMUS_DIR.parent


def default_dest() -> Path:
    """``$RAILCOSIM_FMU_DIR`` or ``build/fmus`` below the current folder."""
    return Path(os.environ.get("RAILCOSIM_FMU_DIR", Path.cwd() / "build" / "fmus"))


@dataclass(frozen=True)
class FmuSpec:
    """What goes into one FMU: the model class and the packages of ``fmus`` it needs."""

    name: str
    module: str          # module path inside ``fmus``, e.g. "track.elastic"
    model_class: str     # class name in that module
    packages: tuple[str, ...]   # sub-packages of ``fmus`` its model uses besides ``common``
    #: (every sub-package is bundled all the same: ``bundled_packages``)
    description: str


#: The FMUs of railcosim.  A new vehicle variant is one more line here.
PRODUCT_FMUS: dict[str, FmuSpec] = {s.name: s for s in (
    FmuSpec("RigidTrack", "track.rigid", "RigidTrackModel", ("track",),
            "Rigid track: rails fixed to the ground, design alignment plus irregularity"),
    FmuSpec("ElasticTrack", "track.elastic", "ElasticTrackModel", ("track",),
            "Elastic track of Mazilu 2009 eqs 12-15 under each axle"),
    FmuSpec("Y32Bogie", "bogie.model", "Y32BogieModel", ("bogie",),
            "Y32 bogie of Mazilu 2009 with Hertz tread and flange contact"),
    FmuSpec("CoCoBogie", "bogie.model", "CoCoBogieModel", ("bogie",),
            "Three-axle bogie of the Co-Co locomotive 060-EA (Dumitru et al.)"),
    FmuSpec("Locomotive060EA", "locomotive.model", "Locomotive060EAModel", ("locomotive",),
            "Car body of the Co-Co locomotive 060-EA (Dumitru et al.): secondary suspension, "
            "drawbars, train motion and traction control"),
    FmuSpec("CoachMessouci", "locomotive.model", "CoachMessouciModel", ("locomotive",),
            "Passenger coach body of Messouci on two two-axle bogies, no traction"),
    FmuSpec("WheelLoads", "loads.wheel_loads", "WheelLoadsModel", ("loads",),
            "Constant wheel forces of a vehicle moving at constant speed (a track exciter)"),
)}

#: Small FMUs with closed-form answers, used by the tests of the master.
TEST_FMUS: dict[str, FmuSpec] = {s.name: s for s in (
    FmuSpec("OscillatorMass", "testing.oscillator", "OscillatorMassModel", ("testing",),
            "Mass on a spring to ground, driven by a coupling force (test case)"),
    FmuSpec("OscillatorCoupling", "testing.oscillator", "OscillatorCouplingModel",
            ("testing",), "Second mass with the coupling spring to the first (test case)"),
    FmuSpec("Adder", "testing.adder", "AdderModel", ("testing",),
            "y = u + offset, no state: a link of a direct-feedthrough chain (test case)"),
    FmuSpec("Ramp", "testing.adder", "RampModel", ("testing",),
            "y = slope * t: the source of an adder chain (test case)"),
    FmuSpec("LinearWheelset", "testing.wheelset", "LinearWheelsetModel", ("testing",),
            "Wheelset on lateral and yaw springs with linear creep: the closed-form "
            "critical speed case (test case)"),
)}


#: railcosim's FMI 2.0 export layer: the C library and the Python bridge it compiles in
EXPORT_DIR = Path(__file__).resolve().parent / "fmi2_export"
EXPORT_SOURCE = EXPORT_DIR / "railcosim_fmi2.c"
EXPORT_BRIDGE = EXPORT_DIR / "bridge.py"
EXPORT_PLATFORM = "linux64"


@dataclass(frozen=True)
class ExportBinary:
    """The binary an FMU gets: railcosim's export layer (``command`` compiles it) or, with
    ``command`` None, pythonfmu's own (``why`` says why)."""

    key: str                          # part of every FMU's source hash
    command: tuple[str, ...] | None   # compiler command up to the output file
    header: str = ""                  # the generated header the C source includes
    why: str = ""


def _pythonfmu_binary(why: str) -> ExportBinary:
    import pythonfmu

    return ExportBinary(f"pythonfmu {pythonfmu.__version__}", None, why=why)


def c_compiler() -> list[str] | None:
    """The system C compiler: ``$CC``, the building interpreter's ``CC``, else ``cc``."""
    for candidate in (os.environ.get("CC"), sysconfig.get_config_var("CC"), "cc"):
        words = shlex.split(candidate or "")
        if words and (exe := shutil.which(words[0])):
            return [exe, *words[1:]]
    return None


def _libpython() -> tuple[str, str]:
    """Path and soname of this interpreter's shared libpython ("" for a static build)."""
    version = sysconfig.get_config_var("LDVERSION") or "%d.%d" % sys.version_info[:2]
    soname = sysconfig.get_config_var("INSTSONAME") or f"libpython{version}.so.1.0"
    if not sysconfig.get_config_var("Py_ENABLE_SHARED"):
        return "", soname
    libdir = sysconfig.get_config_var("LIBDIR") or ""
    for name in (soname, sysconfig.get_config_var("LDLIBRARY") or ""):
        if name and os.path.isfile(os.path.join(libdir, name)):
            return os.path.join(libdir, name), soname
    return "", soname


def _c_string(text: str) -> str:
    """``text`` as a C string literal (continued over lines), one source line per line."""
    lines = ['"' + "".join(chr(b) if 32 <= b < 127 and chr(b) not in '"\\?' else f"\\{b:03o}"
                           for b in line.encode()) + '"'
             for line in text.splitlines(keepends=True)]
    return " \\\n    ".join(lines) or '""'


def _generated_header() -> str:
    """What the C source takes from the building interpreter: where its libpython and
    site-packages are (for a host without Python), its version, and the bridge."""
    path, soname = _libpython()
    site_dirs = list(site.getsitepackages())
    try:
        import numpy
        site_dirs.append(str(Path(numpy.__file__).resolve().parent.parent))
    except ImportError:
        pass
    site_dirs = list(dict.fromkeys(d for d in site_dirs if os.path.isdir(d)))
    values = {"RCS_LIBPYTHON": path, "RCS_LIBPYTHON_SONAME": soname,
              "RCS_SITE_DIRS": os.pathsep.join(site_dirs),
              "RCS_BUILD_PYTHON": "%d.%d" % sys.version_info[:2]}
    lines = ["/* generated by railcosim.master.build: do not edit */"]
    lines += [f"#define {k} {json.dumps(v)}" for k, v in values.items()]
    lines.append(f"#define RCS_BRIDGE \\\n    {_c_string(EXPORT_BRIDGE.read_text())}")
    return "\n".join(lines) + "\n"


def export_binary() -> ExportBinary:
    """The binary FMUs built now get (railcosim's export layer wherever it can be compiled;
    the result is kept for the process)."""
    if _EXPORT:
        return _EXPORT[0]
    include = sysconfig.get_paths()["include"]
    cc = c_compiler()
    if not (sys.platform.startswith("linux") and sys.maxsize > 2 ** 32):
        export = _pythonfmu_binary("railcosim's FMI export layer is built for linux64 only")
    elif cc is None:
        export = _pythonfmu_binary("no C compiler found ($CC, sysconfig CC or cc)")
    elif not os.path.isfile(os.path.join(include, "Python.h")):
        export = _pythonfmu_binary(f"no Python.h in {include}")
    else:
        header = _generated_header()
        command = (*cc, "-shared", "-fPIC", "-O2", "-std=gnu11", "-Wall",
                   "-fvisibility=hidden", "-I", include)
        h = hashlib.sha256()
        for part in (EXPORT_SOURCE.read_bytes(), header.encode(), repr(command).encode()):
            h.update(part)
        export = ExportBinary(f"railcosim-fmi2 {h.hexdigest()}", command, header)
    _EXPORT.append(export)
    return export


_EXPORT: list[ExportBinary] = []      # export_binary's result in this process
_WARNED: list[str] = []               # the fallback was announced in this process
_COMPILED: dict[Path, Path] = {}      # library path -> itself, once compiled or found


def compiled_library(export: ExportBinary, dest: Path) -> Path | None:
    """The export layer's library for ``export``, compiled once into ``dest/.fmi2_export``
    (None, with a warning, if the compiler fails)."""
    digest = export.key.split()[-1]
    library = Path(dest) / ".fmi2_export" / f"railcosim_fmi2_{digest[:16]}.so"
    if library in _COMPILED or library.is_file():
        _COMPILED[library] = library
        return library
    library.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="railcosim_fmi2_") as tmp:
        (Path(tmp) / "railcosim_fmi2_generated.h").write_text(export.header)
        partial = Path(tmp) / "railcosim_fmi2.so"
        command = [*export.command, "-I", tmp, str(EXPORT_SOURCE), "-o", str(partial),
                   "-Wl,--no-undefined", "-ldl", "-lpthread"]
        result = subprocess.run(command, capture_output=True, text=True)
        if result.returncode != 0 or not partial.is_file():
            warnings.warn(f"railcosim build: compiling the FMI export layer failed "
                          f"({shlex.join(command)}):\n{result.stderr.strip()}\nthe FMUs get "
                          f"pythonfmu's binary (any Python exception is fmi2Fatal)",
                          RuntimeWarning, stacklevel=3)
            return None
        tmp_library = library.with_suffix(f".{os.getpid()}.tmp")
        shutil.copyfile(partial, tmp_library)
        os.replace(tmp_library, library)
    _COMPILED[library] = library
    return library


def _replace_binary(fmu: Path, model_identifier: str, library: Path) -> None:
    """Put ``library`` into the FMU as its linux64 binary (pythonfmu's is dropped)."""
    arcname = f"binaries/{EXPORT_PLATFORM}/{model_identifier}.so"
    swapped = fmu.with_name(fmu.name + ".swap")
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(swapped, "w") as out:
        for item in src.infolist():
            if item.filename != arcname:
                out.writestr(item, src.read(item.filename))
        out.write(library, arcname, compress_type=zipfile.ZIP_DEFLATED)
    os.replace(swapped, fmu)


def bundled_packages(spec: FmuSpec) -> tuple[str, ...]:
    """The sub-packages of ``fmus`` an FMU bundles: all of them, not only ``common`` and
    ``spec.packages`` (those its model uses), so that every FMU carries the same source tree
    as ``railcosim.fmus``, whose content is the compile cache's key (``fmus/common/kernels.py``):
    the kernels compile once for every FMU and the in-process models, not once per bundle."""
    return tuple(sorted(p.name for p in FMUS_DIR.iterdir()
                        if p.is_dir() and (p / "__init__.py").is_file()))


def source_files(spec: FmuSpec) -> list[Path]:
    """Every file the FMU bundles, in a fixed order."""
    files = []
    for pkg in bundled_packages(spec):
        files += sorted(p for p in (FMUS_DIR / pkg).rglob("*") if p.is_file()
                        and "__pycache__" not in p.parts)
    return [FMUS_DIR / "__init__.py", *files, Path(__file__).resolve()]



def source_hash(spec: FmuSpec, export: ExportBinary | None = None) -> str:
    """Hash of everything an FMU is made of: its sources, this file, the pythonfmu version
    and the binary it gets (``export``, by default the one ``export_binary`` gives)."""
    import pythonfmu

    export = export_binary() if export is None else export
    h = hashlib.sha256()
    h.update(f"pythonfmu {pythonfmu.__version__}\n{spec}\nexport {export.key}\n".encode())
    for f in source_files(spec):
        h.update(str(f.relative_to(ROOT)).encode())
        h.update(f.read_bytes())
    return h.hexdigest()


SCRIPT = '''"""{description}

Generated by railcosim (master/build.py); the model lives in {package}/{module_path}.py.
"""
from {package}.common.fmu_base import ModelSlave
from {package}.{module} import {model_class}


# pythonfmu 0.7.0's binary (the fallback where railcosim's export layer cannot be compiled)
# releases one reference to this module's globals in every fmi2Instantiate; ModelSlave.__init__
# gives one back, and these keep a margin (see fmus/common/fmu_base.py).  Harmless otherwise.
_GLOBALS_MARGIN = [globals()] * 16


class {name}(ModelSlave):
    """{description}"""

    model_class = {model_class}
'''


def is_current(spec: FmuSpec, dest: Path, digest: str | None = None) -> bool:
    """Whether ``dest`` holds an FMU of ``spec`` built from the current sources: its stamp
    ``<name>.fmu.sha256`` holds ``digest`` (default: ``source_hash(spec)``)."""
    dest = Path(dest)
    fmu, stamp = dest / f"{spec.name}.fmu", dest / f"{spec.name}.fmu.sha256"
    digest = source_hash(spec) if digest is None else digest
    return fmu.is_file() and stamp.is_file() and stamp.read_text().strip() == digest


def build_one(spec: FmuSpec, dest: Path, force: bool = False) -> tuple[Path, bool]:
    """Build one FMU into ``dest`` unless an up-to-date one is there.

    Returns the FMU path and whether it was (re)built.
    """
    from pythonfmu import FmuBuilder

    from railcosim.fmus.common.documentation import write_documentation

    dest = Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    fmu = dest / f"{spec.name}.fmu"
    stamp = dest / f"{spec.name}.fmu.sha256"

    def current(digest: str) -> bool:
        return not force and is_current(spec, dest, digest)

    export = export_binary()
    digest = source_hash(spec, export)
    if current(digest):
        return fmu, False
    library = None
    if export.command is not None:
        library = compiled_library(export, dest)
        if library is None:
            export = _pythonfmu_binary("compiling the FMI export layer failed")
            digest = source_hash(spec, export)
            if current(digest):
                return fmu, False
    elif not _WARNED:
        _WARNED.append(export.why)
        warnings.warn(f"railcosim build: {export.why}; the FMUs get pythonfmu's binary "
                      f"(any Python exception is fmi2Fatal, a C host must preload "
                      f"libpython)", RuntimeWarning, stacklevel=2)
    package = f"rcs_{spec.name.lower()}_{digest[:10]}"
    with tempfile.TemporaryDirectory(prefix="railcosim_build_") as tmp:
        stage = Path(tmp)
        pkg_dir = stage / package
        pkg_dir.mkdir()
        (pkg_dir / "__init__.py").write_text(f'"""railcosim sources bundled in {spec.name}."""\n')
        for sub in bundled_packages(spec):
            shutil.copytree(FMUS_DIR / sub, pkg_dir / sub,
                            ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        script = stage / f"{spec.name}.py"
        script.write_text(SCRIPT.format(
            description=spec.description, package=package, module=spec.module,
            module_path=spec.module.replace(".", "/"), model_class=spec.model_class,
            name=spec.name))
        sys.path.insert(0, str(stage))
        # build beside the target and rename: another process (a parallel sweep) may be
        # reading or building the same FMU; it sees the old or the new file, never half
        partial = dest / f".{spec.name}.{os.getpid()}.partial.fmu"
        try:
            docs = write_documentation(spec, stage / "documentation", export).parent
            FmuBuilder.build_FMU(script, dest=partial, project_files=[pkg_dir],
                                 documentation_folder=docs)
            if library is not None:
                _replace_binary(partial, spec.name, library)
            os.replace(partial, fmu)
        finally:
            partial.unlink(missing_ok=True)
            sys.path.remove(str(stage))
            for mod in [m for m in sys.modules if m == package or m.startswith(package + ".")
                        or m == spec.name]:
                del sys.modules[mod]
    tmp_stamp = stamp.with_suffix(f".{os.getpid()}.tmp")
    tmp_stamp.write_text(digest + "\n")
    os.replace(tmp_stamp, stamp)
    return fmu, True


def build(names: list[str] | None = None, dest: Path | None = None, force: bool = False,
          specs: dict[str, FmuSpec] | None = None, log=print, warm: bool = True) -> list[Path]:
    """Build the named FMUs (all product FMUs by default); return their paths.  With
    ``warm``, compile their kernels into the compile cache too (:func:`warm_up`)."""
    specs = PRODUCT_FMUS if specs is None else specs
    dest = default_dest() if dest is None else Path(dest)
    names = list(specs) if not names else names
    unknown = [n for n in names if n not in specs]
    if unknown:
        raise ValueError(f"unknown FMU(s) {', '.join(unknown)}; known: {', '.join(specs)}")
    paths = []
    for name in names:
        path, built = build_one(specs[name], dest, force)
        if log:
            log(f"{'built   ' if built else 'current '} {path}")
        paths.append(path)
    if warm:
        warm_up(paths, log=log)
    return paths


# -- compile-cache warm-up ------------------------------------------------------------------

#: Run by :func:`warm_up` in a fresh interpreter: each FMU (path, bundled package) through
#: fmpy for two steps of 2 ms with its default integrator (RK4) and two with the Rosenbrock-W
#: one (the 060-EA scenarios' ros34pw2: its compiled loop is another kernel), then the
#: compile-cache figures of its kernels as JSON.
WARM_SCRIPT = """
import json, sys
from fmpy import simulate_fmu
stats = {}
for path, package in zip(sys.argv[1::2], sys.argv[2::2]):
    simulate_fmu(path, stop_time=0.004, output_interval=0.002, validate=False)
    simulate_fmu(path, stop_time=0.004, output_interval=0.002, validate=False,
                 start_values={"solver.method": "ros34pw2", "solver.step": 0.002})
    stats[package] = sys.modules[package + ".common.kernels"].cache_stats()
print(json.dumps(stats))
"""


@dataclass(frozen=True)
class Bundle:
    """What the compile cache sees of a built FMU: its bundled package, the stamp of that
    source tree (``kernels.digest_files``) and whether any of its files defines a kernel."""

    package: str
    stamp: str
    has_kernels: bool


def bundle(fmu: Path) -> Bundle:
    """:class:`Bundle` of FMU file ``fmu``, read from its zip (the bundled package is the one
    folder of ``resources/`` that holds ``common/kernels.py``)."""
    from railcosim.fmus.common import kernels

    with zipfile.ZipFile(fmu) as z:
        names = z.namelist()
        packages = {n.split("/")[1] for n in names if n.startswith("resources/")
                    and n.endswith("/common/kernels.py") and n.count("/") == 3}
        if len(packages) != 1:      # an FMU of sources without kernels.py
            return Bundle("", "", False)
        (package,) = packages
        top = f"resources/{package}/"
        files = [(n[len(top):], z.read(n)) for n in names
                 if n.startswith(top) and not n.endswith("/")]
    has_kernels = any(rel.endswith(".py") and not rel.endswith("common/kernels.py")
                      and b"@kernel" in data for rel, data in files)
    return Bundle(package, kernels.digest_files(files), has_kernels)


def warm_marker(fmu: Path, info: Bundle | None = None) -> Path:
    """File in the compile cache that says FMU ``fmu``'s kernels were compiled there."""
    from railcosim.fmus.common import kernels

    info = bundle(fmu) if info is None else info
    return kernels.cache_dir() / info.stamp[:24] / f".warm-{Path(fmu).stem}"


def warm_up(paths: list[Path], log=print) -> dict | None:
    """Compile the kernels of the FMUs ``paths`` into the compile cache
    (``fmus/common/kernels.py``): each FMU not warmed yet runs two steps through fmpy in one
    fresh interpreter, from its own extracted copy, so the cache holds the code compiled
    from exactly its sources (a kernel first called outside those steps compiles, and is
    cached, at its first use).  Skipped for FMUs without kernels, with numba absent or
    ``RAILCOSIM_NUMBA=0``.  A failure only warns: the cache is no part of an FMU's result.
    Cache folders unused for 14 days are deleted first (``kernels.prune_cache``).  Returns
    the cache figures by bundled package (None if nothing was run)."""
    from railcosim.fmus.common import kernels

    if not kernels.COMPILED:
        return None
    kernels.prune_cache()
    todo = []
    for path in paths:
        info = bundle(path)
        if info.has_kernels and not warm_marker(path, info).is_file():
            todo.append((Path(path), info))
    if not todo:
        return None
    args = [str(a) for path, info in todo for a in (path, info.package)]
    wall, cpu = time.perf_counter(), os.times()
    try:
        proc = subprocess.run([sys.executable, "-c", WARM_SCRIPT, *args],
                              capture_output=True, text=True, timeout=1800)
        stats = json.loads(proc.stdout.strip().splitlines()[-1]) if proc.returncode == 0 \
            else None
    except (subprocess.TimeoutExpired, OSError, ValueError, IndexError) as err:
        proc, stats = err, None
    wall = time.perf_counter() - wall
    after = os.times()
    cpu = after.children_user + after.children_system - cpu.children_user - cpu.children_system
    if stats is None:
        detail = getattr(proc, "stderr", None) or str(proc)
        warnings.warn(f"railcosim build: compiling the kernels of "
                      f"{', '.join(p.stem for p, _ in todo)} failed (they compile at first "
                      f"use instead):\n{str(detail).strip()[-2000:]}", RuntimeWarning,
                      stacklevel=2)
        return None
    for path, info in todo:
        marker = warm_marker(path, info)
        try:
            marker.parent.mkdir(parents=True, exist_ok=True)
            marker.write_text(json.dumps(stats.get(info.package)) + "\n")
        except OSError:
            pass
    if log:
        compiled = sum(s["compiled"] for s in stats.values())
        loaded = sum(s["loaded"] for s in stats.values())
        log(f"warmed   the kernels of {len(todo)} FMU(s) in {wall:.1f} s ({cpu:.1f} s CPU; "
            f"{compiled} compiled, {loaded} from the cache) into {kernels.cache_dir()}")
    return stats


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", help="FMUs to build (default: all)")
    parser.add_argument("--dest", type=Path, default=None,
                        help="output folder (default: $RAILCOSIM_FMU_DIR or ./build/fmus)")
    parser.add_argument("--force", action="store_true", help="rebuild even if up to date")
    parser.add_argument("--tests", action="store_true", help="build the test FMUs instead")
    args = parser.parse_args(argv)
    try:
        build(args.names, args.dest, args.force, TEST_FMUS if args.tests else PRODUCT_FMUS)
    except ValueError as err:
        print(f"railcosim build: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
