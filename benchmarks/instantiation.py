"""What it costs to start an FMU in a fresh process: first use (an empty compile cache) against
a cached start, and the interpreted kernels beside them (issue 13 item 1).

    python benchmarks/instantiation.py [FMU ...] [--repeat 3] [--fmu-dir DIR]

For each FMU (default: Y32Bogie), built from the current sources into ``--fmu-dir`` (default:
a temporary folder; the build's own warm-up is not run), each round starts three fresh
interpreters, one per mode, in turn (the machine is shared: modes alternate within a round):

* ``cold``: compiled kernels, ``RAILCOSIM_CACHE_DIR`` an empty temporary folder (numba
  compiles every kernel the FMU calls and saves it there);
* ``cached``: compiled kernels, ``RAILCOSIM_CACHE_DIR`` a folder filled by one run before
  the rounds (what every instance finds after ``railcosim build``);
* ``interpreted``: ``RAILCOSIM_NUMBA=0`` (numba not imported).

Each interpreter extracts the FMU (fmpy, into a new temporary folder), and times with
``time.process_time`` (CPU) and ``time.perf_counter`` (wall): ``import`` (fmpy, numpy),
``instantiate`` (fmi2Instantiate: the bundled model package imported, numba with it, the
kernels decorated), ``initialise`` (setup, enter and exit initialisation mode: the model
built and its initial outputs computed, the first kernel calls), ``first step`` (one
fmi2DoStep of the default step: the derivative kernels' first calls) and ``total`` (the
four).  ``process`` is the whole child process from the parent (wall; CPU from
``os.times`` of the children, interpreter start-up and exit included).  Medians over the
rounds; the compile-cache figures (kernels made, signatures loaded and compiled) of the
last round are printed too.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from railcosim.master import build

CHILD = """
import time
t0, w0 = time.process_time(), time.perf_counter()
import json, sys
import numpy
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
marks = {"import": (time.process_time() - t0, time.perf_counter() - w0)}
def mark(name, c, w):
    marks[name] = (time.process_time() - c, time.perf_counter() - w)
    return time.process_time(), time.perf_counter()

path, package = sys.argv[1], sys.argv[2]
c, w = time.process_time(), time.perf_counter()
md = read_model_description(path)
folder = extract(path)
fmu = FMU2Slave(guid=md.guid, unzipDirectory=folder,
                modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bench")
fmu.instantiate()
c, w = mark("instantiate", c, w)
fmu.setupExperiment(startTime=0.0)
fmu.enterInitializationMode()
fmu.exitInitializationMode()
c, w = mark("initialise", c, w)
step = md.defaultExperiment.stepSize if md.defaultExperiment else None
fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=float(step or 1e-3))
c, w = mark("first step", c, w)
marks["total"] = tuple(sum(marks[k][i] for k in ("import", "instantiate", "initialise",
                                                 "first step")) for i in (0, 1))
stats = sys.modules[package + ".common.kernels"].cache_stats()
fmu.terminate()
fmu.freeInstance()
print(json.dumps({"marks": marks, "stats": stats}))
"""

PHASES = ("import", "instantiate", "initialise", "first step", "total")


def run_child(fmu: Path, package: str, env: dict[str, str]) -> dict:
    """One fresh interpreter: its phases' (CPU, wall) [s], the whole process's, the cache
    figures."""
    before, wall = os.times(), time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", CHILD, str(fmu), package], env=env,
                          capture_output=True, text=True, timeout=1800)
    wall = time.perf_counter() - wall
    after = os.times()
    if proc.returncode != 0:
        raise RuntimeError(f"{fmu.name}: the child failed:\n{proc.stderr[-3000:]}")
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    cpu = (after.children_user + after.children_system
           - before.children_user - before.children_system)
    out["marks"]["process"] = (cpu, wall)
    return out


def environment(mode: str, cache: Path) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("RAILCOSIM_NUMBA",
                                                            "RAILCOSIM_CACHE_DIR")}
    if mode == "interpreted":
        env["RAILCOSIM_NUMBA"] = "0"
    else:
        env["RAILCOSIM_CACHE_DIR"] = str(cache)
    return env


def measure(fmu: Path, repeat: int, work: Path) -> dict[str, dict]:
    """Median (CPU, wall) per phase and mode over ``repeat`` rounds, and the last figures."""
    package = build.bundle(fmu).package
    warm = work / "cached"
    run_child(fmu, package, environment("cached", warm))          # fills the cached folder
    samples: dict[str, list[dict]] = {"cold": [], "cached": [], "interpreted": []}
    for r in range(repeat):
        for mode in samples:
            cache = Path(tempfile.mkdtemp(prefix=f"cold{r}_", dir=work)) if mode == "cold" \
                else warm
            samples[mode].append(run_child(fmu, package, environment(mode, cache)))
    result = {}
    for mode, runs in samples.items():
        result[mode] = {
            "median": {ph: tuple(statistics.median(s["marks"][ph][i] for s in runs)
                                 for i in (0, 1)) for ph in (*PHASES, "process")},
            "stats": runs[-1]["stats"]}
    return result


def report(name: str, result: dict[str, dict], repeat: int) -> str:
    cols = ("import", "instantiate", "initialise", "first step", "total", "process")
    lines = [f"{name}: fresh-process start, medians of {repeat} (CPU s / wall s)",
             f"  {'mode':<12}" + "".join(f"{c:>19}" for c in cols) + "   kernels"]
    for mode, r in result.items():
        m, st = r["median"], r["stats"]
        lines.append(f"  {mode:<12}" + "".join(f"{m[c][0]:>9.3f} /{m[c][1]:>7.3f}"
                                               for c in cols)
                     + f"   {st['kernels']} made, {st['loaded']} loaded, "
                       f"{st['compiled']} compiled")
    cold, cached, plain = (result[m]["median"]["total"][0] for m in result)
    lines.append(f"  first use costs {cold - cached:.2f} s CPU more than a cached start "
                 f"(x{cold / cached:.1f}); a cached start {cached - plain:+.2f} s CPU against "
                 f"the interpreted one")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", default=["Y32Bogie"], help="FMUs (default Y32Bogie)")
    parser.add_argument("--repeat", type=int, default=3, help="rounds (median; default 3)")
    parser.add_argument("--fmu-dir", type=Path, default=None,
                        help="where the FMUs are built (default: a temporary folder)")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="railcosim_instantiation_") as tmp:
        work = Path(tmp)
        dest = args.fmu_dir or work / "fmus"
        paths = build.build(args.names, dest, log=None, warm=False)
        for name, path in zip(args.names, paths):
            print(report(name, measure(path, args.repeat, work), args.repeat), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
