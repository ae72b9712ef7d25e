"""The Messouci report's own computations (validation/messouci_report.py) on small grids:
the branch-crossing search behind the common-point table, Fig. 3's stated trend and the
measured explanation of the free-wheel divergence.  Seconds; the paper's other statements
are tests/test_messouci_paper.py's.
"""

import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "validation"))

import messouci_report as rep  # noqa: E402

from railcosim.analysis.papers import messouci as ms  # noqa: E402


def test_branch_crossing_is_where_the_second_branches_meet():
    """Fig. 5's vehicle (K_x = 39 MN/m, K0_bar = 0), gamma_e 0.1 and 0.3 on a 3-point
    C_phi grid: one crossing between the grid points that bracket it, both second critical
    speeds equal there (the report's 'our point' of the common-point table)."""
    base = replace(ms.MESSOUCI_VEHICLE, primary_kx=ms.FIG5_KX, antiyaw_stiffness=0.0)
    grid = np.logspace(3.5, 4.5, 3)          # 3.2e3, 1e4, 3.2e4 N m s/rad
    m = rep.stability_map(base, (0.1, 0.3), grid)
    (c,) = rep.branch_crossings(base, m)
    assert c["pair"] == (0.1, 0.3)
    assert grid[0] < c["c_phi"] < grid[-1]
    a, b = (rep.second_at(base, ge, c["c_phi"], "full") for ge in (0.1, 0.3))
    assert a == pytest.approx(b, rel=2e-3)
    assert c["speed"] == pytest.approx(0.5 * (a + b))
    assert c["speed_pct"] == pytest.approx(100 * (c["speed"] / 130.0 - 1))


def test_fig3_smaller_leading_damper_higher_critical_speed():
    """Fig. 3 (C_phi2 = 0): "the critical speed is becoming higher with the decrease in
    C_phi1" (gamma_e 0.2, K0_bar = 0, C_phi1 1e3 and 1e5 N m s/rad)."""
    rows = rep.fig3(c_phi1=(1e3, 1e5), conicities=(0.2,), antiyaw=(0.0,), models=("full",))
    assert [r["c_phi1"] for r in rows] == [1e3, 1e5]
    assert rows[0]["second"] > 2.0 * rows[1]["second"]


def test_free_wheel_divergence_is_the_spin_creep_loop():
    """The report's explanation of the K0_bar + K_x = 10 MN/m free-wheel divergence: one
    real eigenvalue growing with V; removing eq 35's k_g(2,1) (spin creep yaw moment) or
    k_g(1,2) (lateral creep force from yaw) makes the vehicle stable, and eigen_terms
    without a change is the model's own spectrum."""
    p = replace(ms.MESSOUCI_VEHICLE, c_phi=0.0, primary_kx=10e6)
    np.testing.assert_allclose(rep.eigen_terms(p, 30.0), ms.eigenvalues(p, 30.0),
                               rtol=1e-8, atol=1e-8)
    e = rep.explain_free_wheels(p)
    assert e["frequency"] == 0.0 and e["rate"] > 0.0
    variants = list(e["variants"].values())
    assert variants[0] == pytest.approx(e["rate"])
    assert all(v < 0.0 for v in variants[1:])


def test_fig9_free_wheels_with_antiyaw_stable_below_the_limit_conicity():
    """Section 5.2.1 (Figs 9-10, K0_bar = 3.6 MN/m, K_x = 10 MN/m): "the vehicle is stable
    even when C_phi falls to zero" holds at Fig. 9's gamma_e = 0.1 (stable from the lowest
    speed to a second critical speed); the report's limit conicity separates it from Fig.
    10's gamma_e = 0.2 (tests/test_messouci_paper.py's strict xfail)."""
    p = replace(ms.MESSOUCI_VEHICLE, c_phi=0.0, primary_kx=10e6, conicity=0.1)
    r = rep.crit(p)
    assert r.stable_at_start and 50.0 < r.second < np.inf
    limit = rep.free_wheel_limit_conicity(p)
    assert 0.1 < limit < 0.2
    assert ms.abscissa(replace(p, conicity=limit - 0.005), 1.0) < 0.0
    assert ms.abscissa(replace(p, conicity=limit + 0.005), 1.0) > 0.0
