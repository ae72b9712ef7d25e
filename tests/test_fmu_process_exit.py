"""Every product FMU in a fresh interpreter: instantiate, initialise, step, terminate, free,
and the process exits cleanly (issue 13 asks for it: a compiled experiment printed
"corrupted double-linked list" at interpreter exit; pythonfmu runs the model inside the
host's interpreter, so a bad teardown shows only when that process ends)."""

from __future__ import annotations

import subprocess
import sys

import pytest

from railcosim.master import build

SCRIPT = """
import sys
from fmpy import simulate_fmu
res = simulate_fmu(sys.argv[1], stop_time=0.004, output_interval=0.002, validate=False)
print(len(res))
"""

BAD = ("corrupted", "double free", "Segmentation fault", "Fatal Python error", "free():")


@pytest.mark.parametrize("name", list(build.PRODUCT_FMUS))
def test_fmu_runs_and_the_process_exits_cleanly(fmu_dir, name):
    proc = subprocess.run([sys.executable, "-c", SCRIPT, str(fmu_dir / f"{name}.fmu")],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, (proc.returncode, proc.stderr[-2000:])
    assert not any(b in proc.stderr for b in BAD), proc.stderr[-2000:]
    assert int(proc.stdout.split()[-1]) >= 2
