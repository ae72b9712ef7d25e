"""Every product FMU in a fresh interpreter: instantiate, initialise, step, terminate, free,
and the process exits cleanly (issue 13 asks for it: a compiled experiment printed
"corrupted double-linked list" at interpreter exit; pythonfmu runs the model inside the
host's interpreter, so a bad teardown shows only when that process ends).

Both modes of the kernels (``fmus/common/kernels.py``): compiled (numba, the default) and
interpreted (``RAILCOSIM_NUMBA=0``), with fmpy as the host (a Python process) and with a C
host without Python (``tests/data/fmi_host.c``: railcosim's export layer starts the
interpreter in it; it instantiates twice, unloads and reloads the libraries, and exits).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
from fmpy import extract, read_model_description

from railcosim.fmus.common import kernels
from railcosim.master import build

#: the C host of tests/test_fmi_export.py (no Python in it)

SCRIPT = """
import json, sys
from fmpy import simulate_fmu
res = simulate_fmu(sys.argv[1], stop_time=0.004, output_interval=0.002, validate=False)
found = [m for n, m in sys.modules.items() if n.startswith("rcs_")
         and n.endswith(".common.kernels")]
print(json.dumps({"rows": len(res), "numba": [m.COMPILED for m in found],
                  "stats": [m.cache_stats() for m in found]}))
"""

BAD = ("corrupted", "double free", "Segmentation fault", "Fatal Python error", "free():")

MODES = {"compiled": {}, "interpreted": {"RAILCOSIM_NUMBA": "0"}}


def _env(mode: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "RAILCOSIM_NUMBA"}
    env.update(MODES[mode])
    return env


def _skip_without_numba(mode: str) -> None:
    if mode == "compiled" and not kernels.COMPILED:
        pytest.skip("numba is not installed or RAILCOSIM_NUMBA=0 in this environment")


@pytest.mark.parametrize("mode", list(MODES))
@pytest.mark.parametrize("name", list(build.PRODUCT_FMUS))
def test_fmu_runs_and_the_process_exits_cleanly(fmu_dir, name, mode):
    _skip_without_numba(mode)
    proc = subprocess.run([sys.executable, "-c", SCRIPT, str(fmu_dir / f"{name}.fmu")],
                          capture_output=True, text=True, timeout=300, env=_env(mode))
    assert proc.returncode == 0, (proc.returncode, proc.stderr[-2000:])
    assert not any(b in proc.stderr for b in BAD), proc.stderr[-2000:]
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert out["rows"] >= 2
    assert out["numba"] == [mode == "compiled"]      # the FMU's own kernels, in that mode
    if mode == "interpreted":
        assert out["stats"][0]["kernels"] == 0


def test_a_c_host_runs_every_fmu_with_compiled_kernels_and_exits_cleanly(fmu_paths,
                                                                          tmp_path, c_host):
    _skip_without_numba("compiled")
    exe = c_host
    names = list(build.PRODUCT_FMUS)
    # no Python for the host: no preload, no PYTHONPATH/PYTHONHOME
    env = {k: v for k, v in _env("compiled").items()
           if k not in ("LD_PRELOAD", "PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    for group in (names[i:i + 4] for i in range(0, len(names), 4)):    # 4 FMUs per host
        lines = []
        for name in group:
            md = read_model_description(str(fmu_paths[name]))
            folder = extract(str(fmu_paths[name]), str(tmp_path / name))
            lines.append(f"fmu {folder} {md.coSimulation.modelIdentifier} {md.guid}")
        config = tmp_path / f"host_{group[0]}.cfg"
        config.write_text("\n".join(lines) + "\n")
        proc = subprocess.run([str(exe), str(config), "10", "0.001"], cwd=tmp_path, env=env,
                              capture_output=True, text=True, timeout=300)
        assert proc.returncode == 0, (group, proc.stderr[-2000:])
        assert not any(b in proc.stderr for b in BAD), proc.stderr[-2000:]
        assert proc.stdout.splitlines()[-1] == "done", proc.stdout
