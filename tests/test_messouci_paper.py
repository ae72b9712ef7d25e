"""Messouci's linear full-vehicle model as the paper writes it (railcosim.analysis.papers.messouci).

Pure numpy/scipy, seconds.  The paper's stated results are checked as stated (Messouci,
section 5); where one does not come out the test is a strict xfail with the measured numbers.
"""

from dataclasses import replace

import numpy as np
import pytest
from scipy import optimize

from railcosim.analysis.papers import messouci as ms
from railcosim.analysis.papers import wickens

P = ms.MESSOUCI_VEHICLE
SPEEDS = np.geomspace(0.02, 400.0, 60)   # m/s: the paper's range (critical speeds beyond
#                                          500 km/h "only indicative", section 6)


def test_parameter_table():
    """The table's values in SI, and the load of eq 37 (14 060 kg, as REFERENCE.md 1.4)."""
    assert (P.body_mass, P.bogie_mass, P.wheelset_mass, P.axlebox_mass) == (43200, 3020, 1500, 250)
    assert 2 * P.semi_bogie_distance == pytest.approx(18.135)
    assert (2 * P.semi_wheelbase, P.antiyaw_lever, P.antiyaw_stiffness) == (3.0, 1.3, 3.6e6)
    assert (P.contact_angle, P.rail_profile_radius, P.rolling_radius) == (0.025, 0.30, 0.45)
    assert P.axle_mass == pytest.approx(14060.0)
    assert set(ms.VARIABLE) <= {f for f in P.__dataclass_fields__}
    assert (P.primary_kx, P.c_phi) == (5.0e6, 0.5e6)


def test_wheel_radius_from_conicity():
    """R from gamma_e = gamma0 R / (R - R') (eq 39 without its roll factor)."""
    for ge in (0.1, 0.2, 0.3):
        r = ms.wheel_profile_radius(replace(P, conicity=ge))
        assert np.tan(0.025) * r / (r - 0.30) == pytest.approx(ge, rel=1e-12)


def test_sizes_and_symmetric_mass():
    """25 coordinates (3 + 2 x 3 + 4 x 4, section 4.3), M symmetric positive definite, the
    spin angles without stiffness, 42 eigenvalues (50 less the spin angles' 8 zeros)."""
    m, d, k = ms.matrices(P, 50.0)
    assert ms.SIZE == 25 and m.shape == d.shape == k.shape == (25, 25)
    np.testing.assert_array_equal(m, m.T)
    assert np.all(np.linalg.eigvalsh(m) > 0.0)
    assert not np.any(k[:, list(ms.SPINS)])
    assert ms.eigenvalues(P, 50.0).shape == (42,)
    # the springs and dampers of eqs 13 and 26 are energies: symmetric, positive semidefinite
    for mat in ms.suspension_matrices(P):
        np.testing.assert_allclose(mat, mat.T, atol=1e-6 * np.abs(mat).max())
        assert np.linalg.eigvalsh(mat).min() > -1e-9 * np.abs(mat).max()


def test_half_vehicle_sizes():
    """The paper's half vehicle (text after eq 40): 13 coordinates (11 equations with
    phi_bar), M symmetric, 22 eigenvalues; the half body carries M_bar / 2 and no yaw."""
    lay = ms.layout("half")
    m, d, k = ms.matrices(P, 50.0, "half")
    assert len(lay.coordinates) == 13 and m.shape == (13, 13) and "body.yaw" not in lay.coordinates
    np.testing.assert_array_equal(m, m.T)
    assert m[0, 0] == pytest.approx(P.body_mass / 2)
    assert not np.any(k[:, list(lay.spins)])
    assert ms.eigenvalues(P, 50.0, "half").shape == (22,)
    with pytest.raises(ValueError, match="'quarter'"):
        ms.layout("quarter")


def test_eliminated_spin_angles_are_the_zero_eigenvalues():
    """The 50-state matrix of eq 50 has the 42 eigenvalues plus 8 zeros."""
    m, d, k = ms.matrices(P, 30.0)
    full = np.sort_complex(np.linalg.eigvals(ms.state_matrix(m, d, k, range(25))))
    small = full[np.argsort(np.abs(full))[:8]]
    assert np.all(np.abs(small) < 1e-6)
    rest = np.sort_complex(full[np.argsort(np.abs(full))[8:]])
    np.testing.assert_allclose(rest, np.sort_complex(ms.eigenvalues(P, 30.0)), rtol=1e-7,
                               atol=1e-7)


def test_solid_axle_limit_is_wickens():
    """C_phi -> inf with C23 = C33 = 0, chi = 1, no gravity: the wheelset of eqs 35-36 on
    springs has the critical speed of the closed form (REFERENCE.md section 2: 44.98 m/s)."""
    m, i, ky, kp, f11, f22, e0, g, r0 = 1813.0, 1120.0, 1e6, 2e6, 10e6, 9e6, 0.75, 0.2, 0.46
    c = ms.WheelsetContact(f11, f22, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.025, g, e0, r0)

    def absc(v, c_phi):
        mm, dd, kk = ms.wheelset_on_springs(c, m, i, 50.0, ky, kp, c_phi, v)
        return np.linalg.eigvals(ms.state_matrix(mm, dd, kk, [0, 1])).real.max()

    expected = wickens.critical_speed(m, i, ky, kp, f11, f22, e0, g, r0)
    assert expected == pytest.approx(44.98, abs=0.01)
    vc = optimize.brentq(lambda v: absc(v, 1e10), 20.0, 80.0, xtol=1e-9)
    assert vc == pytest.approx(expected, rel=1e-5)
    # a finite damper is not the solid axle
    assert optimize.brentq(lambda v: absc(v, 1e6), 20.0, 80.0) > expected * 1.002


def test_free_wheels_without_antiyaw_unstable_everywhere():
    """C_phi = 0, K0_bar = 0: "the vehicle is inherently unstable for C_phi equal to zero"
    (section 5.1): unstable at every speed of 0.02-400 m/s, no crossing."""
    r = ms.critical_speeds(replace(P, c_phi=0.0, antiyaw_stiffness=0.0), SPEEDS)
    assert not r.stable_at_start and r.crossings == ()
    assert all(ms.abscissa(replace(P, c_phi=0.0, antiyaw_stiffness=0.0), v) > 0.0
               for v in (0.1, 5.0, 50.0, 150.0))


def _free_wheels_kx10(conicity: float) -> ms.CriticalSpeeds:
    return ms.critical_speeds(replace(P, c_phi=0.0, primary_kx=10e6, conicity=conicity), SPEEDS)


def test_free_wheels_with_antiyaw_and_kx10_stable_fig9():
    """K0_bar = 3.6 MN/m, K_x = 10 MN/m: "the vehicle is stable even when C_phi falls to zero"
    (section 5.2.1): at Fig. 9's gamma_e = 0.1 a stable speed range exists at C_phi = 0
    (measured: stable from below 0.02 m/s to 107 m/s)."""
    r = _free_wheels_kx10(0.1)
    assert r.stable_at_start and 50.0 < r.second < np.inf


@pytest.mark.xfail(strict=True, reason=(
    "measured: at Fig. 10's gamma_e = 0.2, K0_bar = 3.6 MN/m, K_x = 10 MN/m, C_phi = 0 is "
    "unstable at every speed of 0.02-400 m/s, no crossing; a real eigenvalue, the whole "
    "vehicle drifting laterally, at +0.0384, +0.228, +0.714 1/s at 5, 30, 100 m/s (about "
    "0.0077 V); stable only below gamma_e = 0.143 (docs/messouci.md derives the spin-creep "
    "loop of eq 35 behind it).  Reading R1 decides it: with k_g(1,1)'s gamma0/r0 as printed "
    "the vehicle is stable up to 176 m/s here but then free wheels without anti-yaw "
    "restraint are stable up to 363 m/s, against section 5.1's statement (test above).  "
    "The half vehicle (model='half') is unstable too.  Not tuned."))
def test_free_wheels_with_antiyaw_and_kx10_stable_fig10():
    """As above at Fig. 10's gamma_e = 0.2."""
    r = _free_wheels_kx10(0.2)
    assert r.crossings and r.second > (r.first if r.first == r.first else SPEEDS[0])


def test_first_critical_speed_is_static_and_second_oscillatory():
    """Fig. 4 text: below the first critical speed a real eigenvalue (non-oscillatory
    divergence), above the second a complex pair."""
    r = ms.critical_speeds(replace(P, c_phi=1e4), SPEEDS)
    assert r.first < r.second < np.inf
    kinds = {c.becomes: c.kind for c in r.crossings}
    assert kinds == {"stable": "static", "unstable": "oscillatory"}


def test_fig2_trend_vc_falls_with_conicity():
    """Fig. 2 (C_phi = 0.5 MN m s/rad): "a great effective conicity has a destabilizing
    effect": the second critical speed falls from gamma_e = 0.1 to 0.2 to 0.3."""
    m = ms.stability_map(P, "conicity", [0.1, 0.2, 0.3], SPEEDS)
    assert np.all(np.isfinite(m.second)) and np.all(np.diff(m.second) < 0.0)


FIG5 = replace(P, primary_kx=ms.FIG5_KX, antiyaw_stiffness=0.0)   # K0_bar = 0: reading R21
FIG5_SPEEDS = np.geomspace(60.0, 400.0, 20)


def _fig5_second(c_phi):
    return np.array([ms.critical_speeds(replace(FIG5, conicity=ge, c_phi=c_phi),
                                        FIG5_SPEEDS).second for ge in (0.1, 0.2, 0.3)])


def test_fig5_trend_either_side_of_the_common_point():
    """Fig. 5 text (K_x = 39 MN/m): above the common point "the critical speed diminishes as
    gamma_e is increased", below it "the reverse dependence is observed" (gamma_e 0.1, 0.2,
    0.3 at C_phi = 1e3 and 5e4 N m s/rad, K0_bar = 0)."""
    assert np.all(np.diff(_fig5_second(1e3)) > 0.0)
    assert np.all(np.diff(_fig5_second(5e4)) < 0.0)


@pytest.mark.xfail(strict=True, reason=(
    "measured (K_x = 39 MN/m, K0_bar = 0, gamma_e 0.1/0.2/0.3): at C_phi = 5e3 N m s/rad the "
    "second critical speeds are 142.9, 151.2, 149.1 m/s (the 0.2 one +16.3 % of 130); the "
    "branches cross pairwise at (15.8e3 N m s/rad, 136.2 m/s) for 0.1/0.2, (3.09e3, 158.9) "
    "for 0.2/0.3, (8.15e3, 139.5) for 0.1/0.3: no single common point.  Not tuned."))
def test_fig5_common_point():
    """Fig. 5 text: "C_phi = .005 MN.m.s.rad-1 and Vc = 130 m.s-1 are the ordinate of a common
    point relative to the three branches": each within +/-15 % of 130 m/s at 5e3 N m s/rad."""
    np.testing.assert_allclose(_fig5_second(ms.PAPER_COMMON_POINT[0]),
                               ms.PAPER_COMMON_POINT[1], rtol=0.15)


def test_cx_section_5_1_1():
    """Section 5.1.1: "the first critical speed is not affected by the parameter Cx"; for K_x
    of 0.1-1 MN/m "it is interesting to complete the stiffness with a damper and particularly
    for C_phi < 1e4" (K_x = 1 MN/m, C_phi = 1e3 N m s/rad, K0_bar = 0, C_x 0 and 1e5 N s/m)."""
    base = replace(P, primary_kx=1e6, antiyaw_stiffness=0.0, c_phi=1e3)
    grid = np.geomspace(1.0, 400.0, 30)
    r0, r1 = (ms.critical_speeds(replace(base, primary_cx=cx), grid) for cx in (0.0, 1e5))
    assert r1.first == pytest.approx(r0.first, rel=1e-6)
    assert r1.second > 1.3 * r0.second


def test_gravity_times_ten_lowers_first_critical_speed():
    """Section 6: a gravitational stiffness x 10 "leads to a considerable reduction of the
    first critical speed" (C_phi = 1e3 N m s/rad, K0_bar = 0: 10.9 m/s at x 1)."""
    base = replace(P, antiyaw_stiffness=0.0, c_phi=1e3)
    grid = np.geomspace(0.01, 100.0, 30)
    one = ms.critical_speeds(base, grid)
    ten = ms.critical_speeds(replace(base, gravity_factor=10.0), grid)
    assert one.first > 5.0
    assert ten.stable_at_start or ten.first < 0.1 * one.first


def test_stability_map_is_critical_speeds_per_value():
    """A map row is the critical speeds of the vehicle with that value."""
    m = ms.stability_map(P, "c_phi", [1e4, 1e6], SPEEDS)
    one = ms.critical_speeds(replace(P, c_phi=1e4), SPEEDS)
    assert (m.first[0], m.second[0]) == (one.first, one.second)
    assert m.results[1].crossings == ms.critical_speeds(replace(P, c_phi=1e6), SPEEDS).crossings


def test_parameter_errors_name_the_field():
    with pytest.raises(ValueError, match=r"MessouciVehicle.c_phi = -1.0; allowed: \[0, inf\)"):
        replace(P, c_phi=-1.0)
    with pytest.raises(ValueError, match="MessouciVehicle.conicity"):
        replace(P, conicity=float("nan"))
    with pytest.raises(ValueError, match="speed = 0"):
        ms.matrices(P, 0.0)


def test_stability_map_rejects_unknown_parameter():
    with pytest.raises(ValueError, match="'c_psi'"):
        ms.stability_map(P, "c_psi", [1.0], SPEEDS)


def test_spin_reference_inertia_reading_r22():
    """Reading R22: the inertia of the spin coordinates' moving reference, I_w s (e0 alpha''/r0
    + V gamma_e y'/r0^2), which eqs 15-19 leave out.  Off by default (the paper as printed);
    on, it hardly moves the nearly solid axle (C_phi = 0.5 MN m s/rad: within 0.1 %) and
    raises Fig. 9's free-wheel second critical speed by more than half (measured 107 ->
    173 m/s, our FMU models 172: docs/messouci.md)."""
    assert not P.spin_reference_inertia
    grid = np.geomspace(20.0, 400.0, 30)
    solid = [ms.critical_speeds(replace(P, spin_reference_inertia=r), grid).second
             for r in (False, True)]
    assert solid[1] == pytest.approx(solid[0], rel=1e-3)
    free = replace(P, c_phi=0.0, primary_kx=10e6, conicity=0.1)
    printed, r22 = (ms.critical_speeds(replace(free, spin_reference_inertia=r), grid).second
                    for r in (False, True))
    assert r22 > 1.5 * printed
    m = ms.matrices(replace(free, spin_reference_inertia=True), 50.0)[0]
    spin = ms.SPINS[0]
    assert m[spin, spin - 1] == pytest.approx(-0.5 * P.wheelset_mass * P.wheelset_rho_y ** 2
                                              * P.half_gauge / P.rolling_radius)
