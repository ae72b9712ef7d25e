"""The car body's compiled kernels (fmus/locomotive, issue 13 item 1): the derivatives and
outputs of both car bodies (Locomotive060EA, CoachMessouci), compiled with numba and
interpreted (``RAILCOSIM_NUMBA=0``, a subprocess), agree to 1e-12 and stay within 1e-10 of
the values of the code before the kernels (``tests/data/make_carbody_reference.py``: every
traction mode and distribution, the ramp, the force limit, standstill held and pulled,
running, curves), each relative to the scale of the quantity over a case's points."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from railcosim.fmus.common.kernels import COMPILED
from railcosim.fmus.locomotive import interface, model, traction, train

DATA = Path(__file__).parent / "data"
GENERATOR = DATA / "make_carbody_reference.py"


def _generator():
    spec = importlib.util.spec_from_file_location("make_carbody_reference", GENERATOR)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


GEN = _generator()
CASES = [(stem, case) for stem, (_, cases) in GEN.MODELS.items() for case in cases]
QUANTITIES = ("dx", "y", "hold")


def _reference(stem: str) -> np.lib.npyio.NpzFile:
    return np.load(DATA / f"carbody_reference_{stem}.npz")


def _evaluate(stem: str, case: str, ref) -> dict[str, np.ndarray]:
    class_name, cases = GEN.MODELS[stem]
    points = {k: ref[f"{case}/{k}"] for k in ("t", "x", "u")}
    return GEN.evaluate(GEN.model(class_name, cases[case]), points)


def _assert_close(new: np.ndarray, ref: np.ndarray, rtol: float, what: str) -> None:
    """|new - ref| <= rtol x the largest |ref| of the same quantity over the points (exact
    where that is 0)."""
    scale = np.max(np.abs(ref), axis=0)
    err = np.abs(new - ref)
    bad = err > rtol * scale
    assert not bad.any(), (f"{what}: {bad.sum()} values off, worst relative "
                           f"{np.max(err / np.where(scale > 0, scale, 1.0)):.3g}")


@pytest.mark.parametrize("stem, case", CASES)
def test_against_reference(stem, case):
    """Within 1e-10 of the interpreted numpy code before the kernels (commit ab6884b)."""
    ref = _reference(stem)
    new = _evaluate(stem, case, ref)
    for q in QUANTITIES:
        _assert_close(new[q], ref[f"{case}/{q}"], 1e-10, f"{stem}/{case}/{q}")


def test_reference_points_reach_every_branch():
    """The points hold the train at rest, pull it away and run it; they meet the force
    limit and the ramp's start; without this the comparisons could miss a branch."""
    ref = _reference("locomotive")
    m = model.Locomotive060EAModel()
    speed, axle = m.state_index("train.speed"), m.output_index("traction.axle_force")
    dv = ref["adhesion_equal/dx"][:, speed]
    assert dv[0] == 0.0 and dv[1] == 0.0 and dv[2] > 0.0 and np.any(dv < 0.0)
    assert np.any(ref["adhesion_constant_limited/y"][:, axle] == 40e3)
    assert np.any(ref["adhesion_individual/y"][4:, axle] == 0.0)       # before the start
    assert np.any(ref["force_ramp/y"][:, axle] == 50e3)


@pytest.mark.skipif(not COMPILED, reason="numba absent or RAILCOSIM_NUMBA=0")
def test_compiled_matches_interpreted(tmp_path):
    """Compiled (this process) and interpreted (a subprocess with RAILCOSIM_NUMBA=0) agree
    to 1e-12 on every case."""
    env = {**os.environ, "RAILCOSIM_NUMBA": "0"}
    script = ("import runpy, sys\n"
              "from railcosim.fmus.common.kernels import COMPILED\n"
              "assert not COMPILED, 'RAILCOSIM_NUMBA=0 left the kernels compiled'\n"
              f"sys.argv = ['gen', {str(tmp_path)!r}, '--points', {str(DATA)!r}]\n"
              f"runpy.run_path({str(GENERATOR)!r}, run_name='__main__')\n")
    run = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True,
                         text=True)
    assert run.returncode == 0, run.stderr
    for stem, case in CASES:
        interpreted = np.load(tmp_path / f"carbody_reference_{stem}.npz")
        compiled = _evaluate(stem, case, _reference(stem))
        for q in QUANTITIES:
            _assert_close(compiled[q], interpreted[f"{case}/{q}"], 1e-12,
                          f"{stem}/{case}/{q}")


@pytest.mark.skipif(not COMPILED, reason="numba absent or RAILCOSIM_NUMBA=0")
def test_hot_path_is_compiled(monkeypatch):
    """One derivative and one outputs evaluation are each one call of a numba kernel, and
    the kernels the public classes call are compiled too."""
    for fn in (model.carbody_derivatives, model.carbody_outputs, model.body_equations,
               model.generalised_forces, train.train_motion, train.running_resistance,
               traction.tractive_forces, traction.ramp_share, interface.sum_axle_loads,
               interface.write_outputs):
        assert hasattr(fn, "py_func"), fn
    calls = []
    for name in ("carbody_derivatives", "carbody_outputs"):
        kernel = getattr(model, name)
        monkeypatch.setattr(model, name,
                            lambda *a, _k=kernel, _n=name: calls.append(_n) or _k(*a))
    m = model.Locomotive060EAModel(GEN.STARTUP)
    x, u = m.initial_state(), m.default_inputs()
    x[m.state_index("train.speed")] = 5.0
    dx = m.derivatives(0.5, x, u)
    m.outputs(0.5, x, u)
    assert calls == ["carbody_derivatives", "carbody_outputs"]
    monkeypatch.undo()
    kernel, arguments = m.derivatives_kernel       # for a compiled integrator
    assert kernel is model.carbody_derivatives
    np.testing.assert_array_equal(kernel(*arguments, x, u), dx)
