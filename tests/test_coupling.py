"""The default coupling against the monolithic reference on a short run (issue 4, section 2:
docs/coupling.md sets the default scheme and step; peak guiding force within 1 %)."""

from __future__ import annotations

import numpy as np
import pytest

from railcosim.master import load_scenario, simulate
from railcosim.analysis.monolithic import simulate_monolithic
from railcosim.master.scenario import find_scenario


STOP = 0.7  #: [s] through the first flange impacts of the 4.6 mm defect case
#: a case that reaches the flange: under Mazilu 2009's own contact (issue 12) the 2.1 mm
#: defect at 66.22 m/s stays on the tread; the 4.6 mm one of the same scenario family flanges
CASE = "y32_defect_4.6mm"
SIGNALS = ["bogie.axle1.wheelset.lateral", "bogie.axle1.left.guiding_force",
           "bogie.axle1.right.guiding_force"]


def _scenario(step=None):
    sc = load_scenario(find_scenario(CASE))
    sc.simulation.stop_time = STOP
    sc.output.signals = SIGNALS
    sc.output.decimation = 1
    if step is not None:
        sc.simulation.step = step
    return sc


def _peak(res):
    return float(np.max(np.maximum(res[SIGNALS[1]], res[SIGNALS[2]])))


@pytest.fixture(scope="module")
def runs(fmu_dir, tmp_path_factory):
    base = tmp_path_factory.mktemp("coupling")
    cosim = simulate(_scenario(), base / "cosim")
    # the reference sampled ten times finer than the co-simulation's step
    mono = simulate_monolithic(_scenario(_scenario().simulation.step / 10), base / "mono")
    return cosim, mono


@pytest.mark.slow
def test_default_coupling_keeps_the_peak_guiding_force_within_1_percent(runs):
    cosim, mono = runs
    assert cosim.completed and mono.completed
    assert cosim.stop_reason is None, cosim.stop_reason
    peak_ref = _peak(mono.results)
    assert peak_ref > 20e3                       # the run reaches the flange
    assert _peak(cosim.results) == pytest.approx(peak_ref, rel=0.01)


@pytest.mark.slow
def test_default_coupling_follows_the_reference_displacement(runs):
    cosim, mono = runs
    t, y = cosim.results.time, cosim.results[SIGNALS[0]]
    ref = mono.results
    y_ref = np.interp(t, ref.time, ref[SIGNALS[0]])
    # docs/coupling.md: the default's largest lateral error is a few 1e-3 of the peak
    assert np.max(np.abs(y - y_ref)) < 0.01 * np.max(np.abs(ref[SIGNALS[0]]))


@pytest.mark.slow
def test_default_coupling_takes_at_most_1_5_trials_per_step_through_the_flange_impacts(runs):
    """Issue 13, item 3: the implicit solve of the default (track first, the autoregressive
    predictor, H = 0.25 ms) converges in at most 1.5 doSteps per FMU per communication step
    on average through the first flange impacts of the 4.6 mm case (measured 1.35 over these
    0.7 s; 1.44 over 3 s, ``benchmarks/trials.py``)."""
    cosim, _ = runs
    stats = cosim.algorithm_stats
    assert stats["steps"] == round(STOP / _scenario().simulation.step)
    assert stats["trials"] / stats["steps"] <= 1.5, stats
