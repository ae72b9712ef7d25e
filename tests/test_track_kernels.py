"""The track models and the input history as compiled kernels (issue 13, item 1).

``railcosim.fmus.track.kernels`` and ``railcosim.fmus.common.input_history`` are written once
and compiled with numba, or run interpreted with ``RAILCOSIM_NUMBA=0``.  Checked here:

* both modes agree to 1e-12 on the derivatives and outputs of every track model (elastic,
  Mazilu 2009 eqs 12-15, and rigid; local defect, random irregularity, CSV table or none;
  straight or with tangents, clothoids and canted arcs; 1 to 6 axles) and on the input
  history at orders 0, 1 and 2;
* both stay within 1e-10 of the values the numpy code before the kernels gave
  (``tests/data/make_track_reference.py`` generated them from commit ab6884b).

"Relative" is relative to the scale of each quantity (its largest magnitude over the
samples): the elastic track's accelerations are differences of forces of 1e4-1e5 N, so a
quantity near zero carries the round-off of its terms, not of itself.  A quantity that is
zero throughout (an axle slot not in use, a perfect track) must be exactly zero.
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from railcosim.fmus.common import input_history
from railcosim.fmus.common.kernels import COMPILED
from railcosim.fmus.track import kernels

DATA = Path(__file__).parent / "data"
_spec = importlib.util.spec_from_file_location("make_track_reference",
                                               DATA / "make_track_reference.py")
reference = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(reference)


def assert_close(actual: np.ndarray, expected: np.ndarray, rtol: float, what: str) -> None:
    """|actual - expected| <= rtol * the scale of the quantity: along the first axis for the
    (samples, quantity) arrays, along the last for (quantity, positions)."""
    actual, expected = np.asarray(actual), np.asarray(expected)
    assert actual.shape == expected.shape, what
    axis = 0 if what.endswith(("outputs", "derivatives", "x", "u")) else -1
    scale = np.abs(expected).max(axis=axis, keepdims=True) if expected.size else 0.0
    err = np.abs(actual - expected)
    worst = float((err / np.where(scale > 0, scale, 1.0)).max()) if err.size else 0.0
    assert np.all(err <= rtol * scale), f"{what}: largest relative difference {worst:.3g}"


def all_values(csv_folder) -> dict[str, np.ndarray]:
    """Every case's derivatives, outputs, irregularity and design, and the history runs."""
    csv_path = reference.write_csv(csv_folder)
    out = {f"{name}.{key}": value for name in reference.CASES
           for key, value in reference.evaluate(name, csv_path).items()}
    out.update({f"history.{k}": v for k, v in reference.history_reference().items()})
    return out


@pytest.mark.parametrize("case", sorted(reference.CASES))
def test_track_models_match_the_values_before_the_kernels(case, tmp_path):
    stored = np.load(DATA / "track_reference_models.npz")
    new = reference.evaluate(case, reference.write_csv(tmp_path))
    keys = {k.split(".", 1)[1] for k in stored.files if k.startswith(case + ".")}
    assert keys == set(new) and {"outputs", "irregularity", "design"} <= keys
    for key in sorted(keys):
        assert_close(new[key], stored[f"{case}.{key}"], 1e-10, f"{case}.{key}")
    # the cases do exercise what they name: a nonzero irregularity and design where given
    irregular = reference.CASES[case][1].get("irregularity.kind", "none") != "none"
    assert bool(np.any(new["irregularity"])) == irregular
    assert bool(np.any(new["design"][:2])) == ("design.segments" in reference.CASES[case][1])


@pytest.mark.parametrize("order", [0, 1, 2])
def test_input_history_matches_the_values_before_the_kernels(order):
    stored = np.load(DATA / "track_reference_history.npz")
    for mask in reference.MASKS:
        key = f"order{order}_{mask}"
        assert_close(reference.history_script(order, mask), stored[key], 1e-10, key)


def test_input_history_state_round_trip_restores_the_points():
    hist = input_history.InputHistory(3, np.array([True, False, True]), 2)
    hist.seed(0.0, np.array([1.0, 2.0, 3.0]))
    for k in range(4):
        hist.begin_step(1e-3 * k, 1e-3, np.array([k, -k, 2.0 * k]))
    state = hist.get_state()
    before = hist.evaluate(3.5e-3, np.zeros(3))
    points = hist.start_points
    assert [s for s, _ in points] == pytest.approx([1e-3, 2e-3, 3e-3])
    hist.begin_step(4e-3, 1e-3, np.array([9.0, 9.0, 9.0]))
    assert not np.allclose(hist.evaluate(3.5e-3, np.zeros(3)), before)
    hist.set_state(state)
    np.testing.assert_array_equal(hist.evaluate(3.5e-3, np.zeros(3)), before)
    for (s0, v0), (s1, v1) in zip(points, hist.start_points, strict=True):
        assert s0 == s1
        np.testing.assert_array_equal(v0, v1)
    # the saved arrays are copies: later steps do not change a saved state
    hist.begin_step(5e-3, 1e-3, np.array([7.0, 7.0, 7.0]))
    hist.set_state(state)
    np.testing.assert_array_equal(hist.evaluate(3.5e-3, np.zeros(3)), before)
    # the older form, lists of points, is still accepted
    hist.begin_step(6e-3, 1e-3, np.array([5.0, 5.0, 5.0]))
    hist.set_state((points, hist.end_points))
    assert [s for s, _ in hist.start_points] == pytest.approx([1e-3, 2e-3, 3e-3])


_INTERPRETED = """
import sys, importlib.util
import numpy as np
from railcosim.fmus.common.kernels import COMPILED
from railcosim.fmus.track import kernels
assert not COMPILED and not hasattr(kernels.track_outputs, "py_func")
spec = importlib.util.spec_from_file_location("t", sys.argv[1])
module = importlib.util.module_from_spec(spec)
spec.loader.exec_module(module)
np.savez(sys.argv[2], **module.all_values(sys.argv[3]))
"""


@pytest.mark.skipif(not COMPILED, reason="numba is not installed or RAILCOSIM_NUMBA=0")
def test_compiled_and_interpreted_kernels_agree(tmp_path):
    for fn in (kernels.track_outputs, kernels.elastic_derivatives, kernels.elastic_outputs,
               kernels.irregularity_into, kernels.design_into, input_history.lagrange_inputs):
        assert hasattr(fn, "py_func"), f"{fn} is not compiled"
    target = tmp_path / "interpreted.npz"
    env = dict(os.environ, RAILCOSIM_NUMBA="0")
    (tmp_path / "csv_interpreted").mkdir()
    subprocess.run([sys.executable, "-c", _INTERPRETED, __file__, str(target),
                    str(tmp_path / "csv_interpreted")], env=env, check=True, timeout=600)
    interpreted = np.load(target)
    compiled = all_values(tmp_path)
    assert set(interpreted.files) == set(compiled)
    for key in sorted(compiled):
        assert_close(compiled[key], interpreted[key], 1e-12, key)


_COUNT_CALLS = """
import json
import numpy as np
from railcosim.fmus.track import elastic, kernels, rigid
counts = {}
def counted(module, name):
    fn = getattr(module, name)
    def wrapper(*args):
        counts[name] = counts.get(name, 0) + 1
        return fn(*args)
    setattr(module, name, wrapper)
for name in ("irregularity_into", "design_into", "track_outputs", "elastic_accelerations"):
    counted(kernels, name)
for module, name in ((elastic, "elastic_derivatives"), (elastic, "elastic_outputs"),
                     (rigid, "track_outputs")):
    counted(module, name)
params = {"irregularity.kind": "defect", "design.segments": "arc 50 radius=900"}
track = elastic.ElasticTrackModel(dict(params, n_axles=4))
x, u = np.full(track.n_states, 1e-4), np.full(len(track.input_specs), 20.0)
result = {}
for label, call in (("elastic.derivatives", lambda: track.derivatives(0.0, x, u)),
                    ("elastic.outputs", lambda: track.outputs(0.0, x, u)),
                    ("rigid.outputs", lambda: rigid.RigidTrackModel(params).outputs(0.0, x, u))):
    counts.clear()
    call()
    result[label] = dict(counts)
print(json.dumps(result))
"""


def test_one_kernel_call_and_one_irregularity_pass_per_model_call():
    """Interpreted, where the kernels' calls of one another can be counted: derivatives
    and outputs are one call of the kernels each, the outputs evaluate the irregularity in
    one pass (the axles and +/- 5 mm around them) and the design once."""
    env = dict(os.environ, RAILCOSIM_NUMBA="0")
    r = subprocess.run([sys.executable, "-c", _COUNT_CALLS], env=env, check=True,
                       capture_output=True, text=True, timeout=300)
    counts = json.loads(r.stdout.strip().splitlines()[-1])
    assert counts["elastic.derivatives"] == {"elastic_derivatives": 1,
                                             "elastic_accelerations": 1}
    assert counts["elastic.outputs"] == {"elastic_outputs": 1, "elastic_accelerations": 1,
                                         "track_outputs": 1, "irregularity_into": 1,
                                         "design_into": 1}
    assert counts["rigid.outputs"] == {"track_outputs": 1, "irregularity_into": 1,
                                       "design_into": 1}
