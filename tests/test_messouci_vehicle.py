"""Messouci's coach assembled from our FMU models (scenarios/messouci_*.toml): the
parameter table mapped onto the FMUs, each wheelset's own C_phi, and the linear stability of
the assembled vehicle beside Messouci's equations (analysis/papers/messouci.py) on the same
data.  Seconds: one Jacobian of the 92-state vehicle costs about 0.15 s."""

from dataclasses import replace

import numpy as np
import pytest
from scipy.optimize import brentq

from railcosim.analysis.modes import ModeNamer
from railcosim.analysis.monolithic import Assembly
from railcosim.analysis.papers import messouci as ms
from railcosim.master.scenario import Scenario, find_scenario

P = ms.MESSOUCI_VEHICLE


@pytest.fixture(scope="module")
def fig4():
    return Scenario.from_file(find_scenario("messouci_fig4"))


def _assembly(scenario, speed, **bogie):
    over = {"body": {"initial.speed": speed}}
    for b in ("bogie1", "bogie2"):
        over[b] = dict(bogie)
    return Assembly.from_scenario(scenario, over)


def _abscissa(scenario, speed, **bogie):
    lam = np.linalg.eigvals(_assembly(scenario, speed, **bogie).jacobian())
    return lam[np.abs(lam) > 1e-9].real.max()


def test_the_table_on_the_fmus(fig4):
    """Frame inertias M Q^2, wheelset m + m_hat and m rho^2 + m_hat d^2, spin m rho_y^2,
    primary springs per wheelset = 2 per axle box, axle load W g of eq 37, C_phi on a
    torsional damper alone, the 3 m wheelbase and 18.135 m pivot distance."""
    asm = Assembly.from_scenario(fig4)
    b = asm.model("bogie1").p
    assert b["frame.mass"] == P.bogie_mass
    assert b["frame.roll_inertia"] == pytest.approx(P.bogie_mass * P.bogie_rho_x ** 2)
    assert b["frame.yaw_inertia"] == pytest.approx(P.bogie_mass * P.bogie_rho_z ** 2)
    assert b["wheelset.mass"] == P.wheelset_mass + P.axlebox_mass
    assert b["wheelset.roll_yaw_inertia"] == pytest.approx(
        P.wheelset_mass * P.wheelset_rho_z ** 2 + P.axlebox_mass * P.primary_half_spacing ** 2)
    assert b["wheelset.spin_inertia"] == pytest.approx(P.wheelset_mass * P.wheelset_rho_y ** 2)
    assert (b["primary.stiffness_x"], b["primary.stiffness_y"], b["primary.stiffness_z"]) == \
        pytest.approx((2 * P.primary_kx, 2 * P.primary_ky, 2 * P.primary_kz))
    assert b["static.axle_load"] == pytest.approx(P.axle_mass * 9.80665, rel=1e-6)
    assert (b["axle.torsional_stiffness"], b["axle.torsional_damping"]) == (0.0, P.c_phi)
    assert b["axle1.x"] - b["axle2.x"] == pytest.approx(2 * P.semi_wheelbase)
    assert (b["contact.contact_angle"], b["contact.rail_profile_radius"],
            b["contact.rolling_radius"]) == (P.contact_angle, P.rail_profile_radius,
                                              P.rolling_radius)
    body = asm.model("body").p
    assert body["pivot.half_distance"] == pytest.approx(P.semi_bogie_distance)
    assert body["secondary.yaw_stiffness"] == pytest.approx(
        2 * P.antiyaw_stiffness * P.antiyaw_lever ** 2)
    # R "function of gamma_e": the bogie's linearised profile and the paper module agree
    ours = asm.model("bogie1").contact.summary()
    paper = replace(P, conicity=b["contact.conicity"])
    assert -ours["wheel_transverse_radius"] == pytest.approx(ms.wheel_profile_radius(paper),
                                                             rel=1e-12)
    # Kalker's coefficients of eqs 35-36 at W g / 2 (the paper module's g = 9.81 m/s^2)
    c = ms.contact(paper)
    for name in ("f11", "f22", "f23", "f33"):
        assert ours[name] == pytest.approx(getattr(c, name), rel=2e-3), name


def test_each_wheelset_has_its_own_c_phi(fig4):
    """axle{i}.torsional_damping_factor: C_phi1 on the leading wheelset, C_phi2 = 0 on the
    trailing one (Messouci, Fig. 3); the damper couples the two wheels' spins only there."""
    asm = _assembly(fig4, 50.0, **{"axle2.torsional_damping_factor": 0.0})
    m = asm.model("bogie1")
    assert m.joined_axles == (True, False) and not m.solid_axles
    jac = asm.jacobian()
    spin = asm.states("bogie1", m.states_of_kind("spin_rate"))
    # axle 1 left <- axle 1 right: - C_phi / (I_s / 2); axle 2: nothing but zero
    left1, right1, left2, right2 = spin
    assert jac[left1, right1] == pytest.approx(P.c_phi / (0.5 * P.wheelset_mass *
                                                          P.wheelset_rho_y ** 2), rel=1e-5)
    assert jac[left2, right2] == pytest.approx(0.0, abs=1e-6)


def test_second_critical_speed_beside_the_papers_equations(fig4):
    """Fig. 4 data, C_phi = 0.5 MN m s/rad, gamma_e = 0.2: the assembled FMU models and
    Messouci's equations on the same data lose stability within 3 % of each other
    (measured 70.71 against 71.00 m/s)."""
    ours = brentq(lambda v: _abscissa(fig4, v), 50.0, 100.0, xtol=0.05)
    paper = ms.critical_speeds(replace(P, conicity=0.2), np.geomspace(1.0, 299.0, 40)).second
    assert ours == pytest.approx(paper, rel=0.03)


def test_first_critical_speed_is_static(fig4):
    """Small C_phi (5 kN m s/rad): unstable at low speed by a real eigenvalue (Messouci's
    first, static, critical speed), stable above it, as the paper's equations say."""
    slow, fast = (_abscissa(fig4, v, **{"axle.torsional_damping": 5e3}) for v in (0.5, 5.0))
    assert slow > 0.0 > fast
    lam = np.linalg.eigvals(_assembly(fig4, 0.5, **{"axle.torsional_damping": 5e3}).jacobian())
    worst = lam[np.argmax(lam.real)]
    assert worst.imag == 0.0


def test_free_wheels_without_anti_yaw_restraint_are_unstable(fig4):
    """C_phi = 0 and no anti-yaw restraint: unstable at every speed of the grid."""
    sc = fig4
    for v in (1.0, 20.0, 60.0, 120.0):
        over = {"body": {"initial.speed": v, "secondary.yaw_stiffness": 0.0}}
        for b in ("bogie1", "bogie2"):
            over[b] = {"axle.torsional_damping": 0.0}
        lam = np.linalg.eigvals(Assembly.from_scenario(sc, over).jacobian())
        assert lam[np.abs(lam) > 1e-9].real.max() > 0.0, v


def test_hunting_mode_is_named_by_its_body(fig4):
    """Above the critical speed the unstable pair belongs to a bogie (frame or wheelset),
    below it the least damped lateral mode of 0.67 Hz is the car body's."""
    asm = _assembly(fig4, 100.0)
    lam, vec = np.linalg.eig(asm.jacobian())
    namer = ModeNamer(asm)
    k = int(np.argmax(lam.real))
    assert lam[k].real > 0.0 and namer.describe(vec[:, k]).body.startswith("bogie")
    body = [namer.describe(vec[:, j]) for j in range(lam.size)
            if 0.5 < lam[j].imag / (2 * np.pi) < 0.8]
    assert body and body[0].body == "car body" and body[0].coordinate == "body.body.y"


@pytest.mark.slow
@pytest.mark.parametrize("case, stop", [("inside", 2.5), ("outside", 1.3)])
def test_cosimulation_agrees_with_the_map(fmu_dir, run_dir, case, stop):
    """Two points of the Fig. 4 map by co-simulation of the FMUs (car body, two bogies,
    rigid track; every wheelset 1 mm off centre): 90 % of the linear critical speed decays,
    110 % grows, on the tread (no flange contact), at the rate of the linear hunting mode:
    measured -1.54 against -1.53 1/s inside and +1.27 against +1.49 1/s outside (the
    creep and the contact angle are no longer linear at 3-4 mm)."""
    from railcosim.analysis.papers import messouci_assembled as ma

    r = ma.cosimulate_point(f"messouci_fig4_{case}", stop, run_dir)
    assert r["completed"], r["error"]
    linear = r["linear_real_1_s"]
    assert np.sign(linear) == (1 if case == "outside" else -1)
    for bogie, b in r["bogies"].items():
        assert b["peaks"] >= 10
        assert b["rate_1_s"] == pytest.approx(linear, rel=0.25), (bogie, b, linear)
        assert b["flange_force_max_N"] == 0.0


def test_paper_data_map_onto_the_scenario(fig4):
    """messouci_assembled.overrides of the paper's table (Fig. 4 values) are the values the
    scenario and the car body's defaults already hold: one mapping, two spellings."""
    from railcosim.analysis.papers import messouci_assembled as ma

    asm = Assembly.from_scenario(fig4)
    for comp, values in ma.overrides(P).items():
        held = asm.model(comp).p
        for name, value in values.items():
            assert held[name] == pytest.approx(value, rel=1e-6), (comp, name)
    with pytest.raises(Exception, match="gravity_factor = 10.0"):
        ma.overrides(replace(P, gravity_factor=10.0))


def test_free_wheels_match_the_papers_equations_with_their_spin_inertia():
    """Fig. 9's free wheels (C_phi = 0, K0_bar = 3.6 MN/m, K_x = 10 MN/m, gamma_e 0.1): our
    assembled models lose stability within 3 % of the paper's equations with reading R22's
    spin inertia (measured 172.3 against 173.2 m/s), 60 % above the equations as printed
    (107 m/s): the term the printed eqs 15-19 leave out is what separates the models."""
    from railcosim.analysis.papers import messouci_assembled as ma

    p = replace(P, c_phi=0.0, primary_kx=10e6, conicity=0.1)
    ours = ma.critical_speeds(p, [20.0, 60.0, 100.0, 140.0, 180.0, 220.0])
    grid = np.geomspace(20.0, 300.0, 40)
    r22 = ms.critical_speeds(replace(p, spin_reference_inertia=True), grid).second
    printed = ms.critical_speeds(p, grid).second
    assert ours["stable_at_lowest"]
    assert ours["second_critical_speed_m_s"] == pytest.approx(r22, rel=0.03)
    assert ours["second_critical_speed_m_s"] > 1.4 * printed


FIG5_C_PHI = (3e3, 5e3, 1.2e4)    # N m s/rad: a coarse grid around the stated point
FIG5_CONICITIES = (0.1, 0.2, 0.3)


@pytest.fixture(scope="module")
def fig5_branches():
    """Our second critical speeds [m/s] of Fig. 5 (K_x = 39 MN/m per axle box, K0_bar = 0,
    reading R21) on the coarse grid, {gamma_e: [per C_phi]}, and the paper's equations with
    R22 on the same grid."""
    from railcosim.analysis.papers import messouci_assembled as ma

    base = replace(P, primary_kx=ms.FIG5_KX, antiyaw_stiffness=0.0)
    speeds = [60.0, 100.0, 130.0, 160.0, 200.0, 260.0]
    ours, r22 = {}, {}
    for ge in FIG5_CONICITIES:
        m = ma.stability_map(replace(base, conicity=ge), "c_phi", FIG5_C_PHI, speeds)
        ours[ge] = [c["second_critical_speed_m_s"] for c in m.columns]
        r22[ge] = [ms.critical_speeds(replace(base, conicity=ge, c_phi=c,
                                              spin_reference_inertia=True),
                                      np.geomspace(60.0, 300.0, 30)).second
                   for c in FIG5_C_PHI]
    return ours, r22


@pytest.mark.slow
def test_fig5_branches_on_a_coarse_grid_match_the_papers_equations(fig5_branches):
    """The second branches of Fig. 5 near the stated common point: ours within 5 % of the
    paper's equations with R22 at every grid point (measured 157-167 m/s at 5000 N m s/rad
    against 162-173)."""
    ours, r22 = fig5_branches
    for ge in FIG5_CONICITIES:
        np.testing.assert_allclose(ours[ge], r22[ge], rtol=0.05, err_msg=f"gamma_e {ge}")


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason=(
    "measured on our FMU models (coarse grid C_phi 3e3 / 5e3 / 1.2e4 N m s/rad): at the "
    "stated C_phi = 5000 the three second branches are at 157, 167, 167 m/s for gamma_e 0.1, "
    "0.2, 0.3 (+21 to +28 % of 130 m/s); the paper's equations give 143, 151, 149 as printed "
    "and 162, 173, 172 with R22: no common point at (5000 N m s/rad, 130 m/s) within the "
    "+-15 % in either model (docs/messouci.md).  Not tuned."))
def test_fig5_common_point_on_a_coarse_grid(fig5_branches):
    """Messouci, after Fig. 5: "C_phi = .005 MN.m.s.rad-1 and Vc = 130 m.s-1 are the
    ordinate of a common point relative to the three branches": on our models each branch
    within +-15 % of 130 m/s at 5000 N m s/rad."""
    ours, _ = fig5_branches
    at = FIG5_C_PHI.index(ms.PAPER_COMMON_POINT[0])
    np.testing.assert_allclose([ours[ge][at] for ge in FIG5_CONICITIES],
                               ms.PAPER_COMMON_POINT[1], rtol=0.15)


def test_lateral_group_is_decoupled_as_eq_28_has_it(fig4):
    """With each wheelset's spins as half sum and half difference, the lateral group (25
    positions: y, roll, yaw of body, frames and wheelsets, the 4 spin differences) and the
    vertical and longitudinal group decouple at the centred state (Messouci, eq 28):
    measured cross blocks ~1e-15 absolute."""
    from railcosim.analysis.papers import messouci_assembled as ma

    asm = _assembly(fig4, 60.0)
    g = ma.lateral_group(asm, asm.jacobian())
    positions = [q for q, k in zip(g["names"], g["lateral"]) if k and not q.endswith(
        ("rate", ".vy"))]
    assert len(positions) == 25 and sum(q.endswith("spin_difference") for q in positions) == 4
    assert g["cross_rel"] < 1e-12
