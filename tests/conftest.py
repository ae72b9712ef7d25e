"""Shared fixtures: every FMU (product and test) built once per test session."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

from railcosim.master import build


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory) -> Path:
    """A folder with every product and test FMU, built from the current sources."""
    dest = tmp_path_factory.mktemp("fmus")
    build.build(None, dest, log=None)
    build.build(None, dest, specs=build.TEST_FMUS, log=None)
    os.environ["RAILCOSIM_FMU_DIR"] = str(dest)
    return dest


@pytest.fixture(scope="session")
def fmu_paths(fmu_dir) -> dict[str, Path]:
    """Path of each built FMU by name."""
    return {p.stem: p for p in fmu_dir.glob("*.fmu")}


@pytest.fixture
def run_dir(tmp_path) -> Path:
    out = tmp_path / "out"
    out.mkdir()
    return out


@pytest.fixture(scope="session")
def c_host(tmp_path_factory) -> Path:
    """The C host without Python (tests/data/fmi_host.c), compiled once; skips where there is
    no C compiler or the FMUs carry pythonfmu's binary instead of railcosim's export layer."""
    cc = build.c_compiler()
    if cc is None:
        pytest.skip("no C compiler ($CC, sysconfig CC or cc) to build the C host")
    if build.export_binary().command is None:
        pytest.skip("the FMUs carry pythonfmu's binary (railcosim's export layer not built)")
    exe = tmp_path_factory.mktemp("c_host") / "fmi_host"
    source = Path(__file__).resolve().parent / "data" / "fmi_host.c"
    subprocess.run([*cc, "-O1", "-Wall", "-o", str(exe), str(source), "-ldl"],
                   check=True, capture_output=True, text=True)
    return exe
