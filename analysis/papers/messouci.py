"""Messouci's linear lateral model of a coach on controlled-creep wheelsets, as the paper
writes it (Messouci, "Lateral stability of rail vehicles - a comparative study", seed 002,
eqs 1-39 and the table "Notations and parameters for example vehicle").

The vehicle: a car body, two two-axle bogies, four wheelsets whose wheels spin separately,
joined by a torsional damper C_phi (Messouci, section 1.4).  The lateral group of the 38
equations (Messouci, section 4.3) has 25 coordinates:

    body      y_bar, theta_bar, alpha_bar                      (eq 6a)     3
    bogie k   y_k, theta_k, alpha_k          (k = 1 leading)   (eq 6b)     6
    wheelset  y_ki, alpha_ki, phi_ki1, phi_ki2                 (eq 10)    16

(i = 1 leading wheelset of bogie k, j = 1 left wheel; the wheelset roll is psi = Gamma y,
eq 2, and its rise z = xi y^2/2 - eps0 gamma0 alpha^2/2, eq 3, so neither is a
coordinate).  phi_kij is the increment of the wheel's rotation over that of an imaginary
wheel rolling without slipping (table), so every longitudinal creepage is -r0 phi'_kij / V
and the torsional damper sees phi'_ki1 - phi'_ki2 minus the pure-rolling difference
-2 e0 alpha'/r0 - 2 V gamma_e y / r0^2: this is why the stiffness matrix depends on the
speed (Messouci, after eq 41) and why the solid axle (C_phi -> inf) recovers Wickens'
creep terms.  The axes are right-handed, x forward, y to the left, z up (eq 7: the spring
at +d_bar, j = 1, moves by -d_bar alpha along x).

The equations (Messouci, eq 29 with eqs 30-32 moved to the left, eq 41):

    M q'' + D(V) q' + K(V) q = 0,

M from the kinetic energy (eqs 15-18), the suspension parts of K and D from the potential
and dissipative energies through the transfer matrices (eqs 5-14, 20-27), the anti-yaw
torque 2 K0_bar b0_bar^2 (alpha_k - alpha_bar) (eq 1), the gravitational roll terms
(eq 31), the gyroscopic coupling (eq 19) and, per wheelset, the creep, spin, gravitational
and torsional-damper terms of eqs 34-36 (right-hand side Q3 = [k_g] U + [C*] U').  The
paper's wheelset equations use phi_bar = phi_1 - phi_2 (eq 33b): its third row is the
difference of the two wheels' spin equations, its third column multiplies
phi_bar' = phi_1' - phi_2'; the sum phi_1 + phi_2 (longitudinal creep on both wheels alike)
is added here from the same creepages so that each wheel has its own equation.

The creep and spin coefficients C11, C22, C23, C33 of eqs 35-36 are Kalker's (E = 2.1e11
N/m^2, nu = 0.25, Messouci after eq 36), computed at the wheel load W g / 2 (eq 37) on
the contact ellipse of r0, R and R' by ``railcosim.fmus.common.contact`` (the paper gives
no number for them).  R is "function of gamma_e" (table): gamma_e = gamma0 R / (R - R'),
eq 39's approximate form, as ``LinearisedFlangedProfile`` derives it.

Eigenvalues (eqs 42-50): the spin angles phi_kij enter only through their rates (K has zero
columns for them, checked), so the first-order system keeps the 17 other coordinates and
all 25 rates: 42 eigenvalues; the 8 exact zeros of the 50 of eq 49 are the spin angles'
free constants, not modes.  ``critical_speeds`` finds every crossing of the imaginary axis
over a speed grid: the *first* critical speed (a real eigenvalue crossing zero, unstable
below, "statically unstable nonoscillatory", Messouci, Fig. 4 text, branch CB) and the
*second* (a complex pair, "negatively damped, sinusoidal", branch AB).

``model="half"`` gives the reduction the paper computed with (text after eq 40: a half
body, one bogie, two wheelsets; reading R20); ``"full"`` (default) the whole vehicle.

Readings forced by the extracted text (each a departure from, or a choice about, what is
printed) are listed in ``READINGS``.  All quantities SI: kg, m, s, N, rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from functools import lru_cache
from typing import Iterable, NamedTuple, Sequence

import numpy as np
from scipy import linalg, optimize

from railcosim.fmus.common.contact import LinearisedFlangedProfile, messouci_roll_coefficient

from ..stability_map import first_and_second

#: Every reading of the printed equations this module makes (Messouci, eqs 1-39).
READINGS = (
    "R1 eq 35 k_g(1,1): the spin term -2 C23 chi (gamma0/r0)(gamma0/r0 - 1/(gamma0 R)) is read "
    "with gamma_e/r0 as k_g(2,1) has it: (gamma_e/r0)(gamma0/r0 - 1/(gamma0 R)) is "
    "-d(delta/r)/dy of the linearised geometry, the y-slope of the spin creepage, and the "
    "lateral row is chi C23/C33 times the yaw row's spin part everywhere else.",
    "R2 eq 35 k_g(2,2): -2 C33 is read -2 C23 (the yaw moment of the lateral creepage -alpha "
    "through f23; C33 alpha is not a moment, N m^2 instead of N m; k_g(3,2) = 2 C23 gamma0 "
    "is -gamma0 times it, as every other spin entry of row 3).",
    "R3 eq 36 C*(1,2): -2 C33 (chi/V)(1 + e0 gamma0/r0) is read with C23 (a lateral force per "
    "yaw rate, N s; C33/V is N m s).",
    "R4 eq 36 row 3 is printed with two entries for three columns: read (3,1) = -2 C23 chi "
    "gamma0/V, (3,2) = +4 C_phi e0/r0 + 2 C33 (gamma0/V)(1 + e0 gamma0/r0), (3,3) as printed "
    "but R5.  In (3,2) 'e0/gamma0' is e0/r0 (the pure-rolling speed difference of the two "
    "wheels is 2 e0 alpha'/r0; C_phi e0/gamma0 is N m^2 s) and its sign is that of the "
    "C_phi term of k_g(3,1): both come from the same difference -2 e0 alpha'/r0 - 2 V "
    "gamma_e y/r0^2; with the printed sign the solid axle (C_phi -> inf) would have the "
    "negative yaw creep damping -2 C11 e0^2/V.",
    "R5 eq 36 C*(3,3): +C33 gamma0^2/V is read -C33 gamma0^2/V: row 3's spin part is -gamma0 "
    "times row 2's (the spin moment projected on the axle) in (3,1), (3,2), k_g(3,1), "
    "k_g(3,2); with + the spin creepage would feed energy into the wheel spin.",
    "R6 eq 31: the gravitational terms M_bar g h0 and M_k g h0 printed in position (1,2) act "
    "on the roll (position (2,2)): the potential -M g h theta^2/2 of a centre of gravity h "
    "above the roll reference; the body's uses h0_bar (printed h0), as eq 16's -M_bar h0.",
    "R7 eq 16: the garbled lower triangle is read as the symmetric matrix [[M, -M h0_bar, "
    "M s0], [., M(Qx^2 + h0_bar^2), -M s0 h0_bar - F_bar], [., ., M(Qz^2 + s0^2)]] (the "
    "table's Q_bar are eq 16's Omega_bar); the product of inertia F_bar is not given: 0.",
    "R8 eq 12: the lateral row '1 - Gamma' is 1 - h1 Gamma (a length times Gamma; the "
    "primary springs' ends at the primary plane, h1 = 0, H_p blank): 1.  Eq 25's lateral "
    "row 1 - (h + l) Gamma is read with h = h1 (l = 0.0825 m, half the axle diameter 2l).",
    "R9 eqs 24-25 (primary dampers): read at the axle boxes as the springs, [T'_bp] = [T_bp] "
    "with d (printed d_bar) and the lateral a(-1)^(i+1) alpha_k restored, [T'_e] = [T_e] "
    "with R8's lateral row (printed: no a alpha_k term on the bogie side and -a_bar on the "
    "wheelset's, which would make a rigid yaw of bogie and wheelset strain the dampers).",
    "R10 eq 22: the x row's -d_bar(-1)^(i+1) is -d_bar(-1)^(j+1) as in eqs 7, 8, 21.",
    "R11 eq 1: the anti-yaw torque 2 K0_bar b0_bar^2 acts on the bogie's yaw relative to "
    "the body, alpha_k - alpha_bar.",
    "R12 eqs 15, 18: the sum over j applies to the wheel spins (each wheel m rho_y^2 / 2); "
    "y_ki, alpha_ki carry m + m_hat and m rho_z^2 + m_hat d^2 once; m_hat = 250 kg is the "
    "two axle boxes of a wheelset (as eq 37 counts it once per wheelset).",
    "R13 eq 19: the gyroscopic terms of the spinning wheels (V/r0) m rho_y^2 Gamma in total "
    "(two wheels of (1/2)(V/r0) Gamma m rho_y^2), signs from the angular momentum "
    "(m rho_y^2 V/r0 about +y): yaw row +c y', lateral row -c alpha'.",
    "R14 eq 4a: the printed brace {e0 - R gamma0 ; e0 - r0 gamma0} is the fraction "
    "xi = (e0 - R gamma0) / ((R - R')(e0 - r0 gamma0)).",
    "R15 eqs 35-36 use C11, C22, C23, C33 for Kalker's dimensional f11, f22, f23, f33 "
    "(creep and spin coefficients of one wheel, N, N, N m, N m^2); none is given: computed.",
    "R16 table: '4 K_x' etc. are four springs per bogie (one per axle box, eq 13's sum over "
    "i, j): K_x, K_y, K_z are per axle box, K_x_bar etc. per secondary spring; C_z_bar "
    "(printed without the 4) is per damper; the primary vertical damping C_z is not given: 0.",
    "R17 the figures' 'particular values' of K_y, C_x, C_y are not printed: K_y = 7.85 MN/m "
    "(the value the text recommends with K_x = 5 MN/m), C_x = C_y = 0.  Figs 4-5's three "
    "gamma_e are not printed: 0.1, 0.2, 0.3 (the range of Figs 2-3).",
    "R18 the wheelset's longitudinal creep forces also act on the wheelset's x, which "
    "belongs to the other group (eq 28's decoupling): only their moments enter here.",
    "R19 eqs 33-36 give only the difference phi_bar = phi_1 - phi_2; the 25 coordinates of "
    "section 4.3 need each wheel: the sum equation (phi_1 + phi_2) is built from the same "
    "creepages, damping -(C11 r0^2 + C33 gamma0^2)/V and nothing else (the damper torque "
    "and every y, alpha term cancel in the sum); it gives 4 real, decaying eigenvalues.",
    "R20 the half vehicle the paper computed with (text after eq 40, 'two wheel sets, a "
    "bogie and a half body', 11 equations, 22 eigenvalues) is the full model with one bogie, "
    "the body's mass, roll inertia and gravity term halved and its yaw removed (the product "
    "of inertia and s0 go with it; the anti-yaw torque then acts on alpha_k as eq 1 writes "
    "it).  The text gives no more of it ('the development of calculations that we do not "
    "reproduce'); model='half' everywhere, 'full' the default.",
    "R21 K0_bar of Figs 2-5 is not printed.  Section 5.1 (Figs 2-5) studies the primary "
    "suspension and concludes 'the vehicle is inherently unstable for C_phi equal to zero', "
    "which section 5.2.1 contrasts with the anti-yaw restraint ('a vehicle with free wheels "
    "inherently unstable becomes seemingly stable through stiffness'): Figs 4-5 are read "
    "with K0_bar = 0 (tests, docs/messouci.md), the table's 3.6 MN/m beside them; "
    "MESSOUCI_VEHICLE and the scenarios messouci_fig4/5.toml keep the table's value.",

    "R22 phi_kij is the wheel's rotation over that of an imaginary wheel rolling without "
    "slipping (table), Omega = Omega* + phi' with Omega* = (V - s e0 alpha')/(r0 + s gamma_e "
    "y) (s = +1 left, -1 right), but eqs 15-19 give the wheel only (1/2) m rho_y^2 on phi: "
    "the wheel's own equation then lacks I_w Omega*' = -I_w s (e0 alpha''/r0 + V gamma_e "
    "y'/r0^2).  As printed by default; spin_reference_inertia = True adds the two terms "
    "(our FMU models have them: their spin coordinate is absolute).  They matter when a "
    "wheel is free (C_phi small): Fig. 9's free wheels 107 -> 173 m/s (ours 172), not for "
    "the solid axle (docs/messouci.md).",)


@dataclass(frozen=True)
class MessouciVehicle:
    """The example vehicle (Messouci, table "Notations and parameters for example vehicle").

    SI units as each comment says.  The paper calls K_x, K_y, C_x, C_y and C_phi
    "variable"; the defaults are those of Fig. 4 (K_x = 5 MN/m, text of Fig. 4; K_y =
    7.85 MN/m, the value the text recommends with it; C_x = C_y = 0, R17) and C_phi =
    0.5 MN m s/rad (Figs 2 and 6); K0_bar is the table's 3.6 MN/m (Figs 4-5 are read with
    K0_bar = 0, R21: ``replace(MESSOUCI_VEHICLE, antiyaw_stiffness=0.0)``).  Fig. 5 is
    K_x = 39 MN/m; Figs 9-10's remark K_x = 10 MN/m.  ``gravity_factor`` multiplies the
    wheelsets' gravitational stiffnesses (Messouci, section 6: "overvaluation of the
    gravitational rigidity by 10 times").
    """

    body_mass: float = 43200.0                 #: M_bar [kg]
    bogie_mass: float = 3020.0                 #: M (M_k) [kg]
    wheelset_mass: float = 1500.0              #: m [kg]
    axlebox_mass: float = 250.0                #: m_hat [kg], both boxes of a wheelset (R12)
    semi_bogie_distance: float = 18.135 / 2.0  #: A_bar [m] (2 A_bar = 18.135 m)
    secondary_half_spacing_x: float = 1.0      #: a_bar [m] (2 a_bar = 2 m)
    semi_wheelbase: float = 1.5                #: a [m] (2a = 3 m)
    antiyaw_lever: float = 1.3                 #: b0_bar [m]
    primary_half_spacing: float = 1.0          #: d [m] (2d = 2 m); d' ~ d
    secondary_half_spacing_y: float = 1.0      #: d_bar [m] (2 d_bar = 2 m)
    half_gauge: float = 0.75                   #: e0 [m] (2 e0 = 1.5 m)
    gravity: float = 9.81                      #: g [m/s^2]
    body_cg_height: float = 0.880              #: h0_bar [m], G_bar above the secondary plane
    secondary_half_height: float = 0.210       #: h1_bar [m]
    secondary_damper_height: float = 0.0       #: h2_bar [m]
    bogie_cg_height: float = 0.120             #: h0 [m], G_k above the primary plane
    primary_half_height: float = 0.0           #: h1 [m]
    secondary_spring_base: float = 0.467       #: H [m], secondary springs' lower ends
    secondary_damper_base: float = 0.670       #: H1 [m], secondary lateral dampers' lower ends
    axle_radius: float = 0.165 / 2.0           #: l [m] (2l = 0.165 m)
    primary_kx: float = 5.0e6                  #: K_x [N/m] per axle box, "variable" (Fig. 4)
    primary_ky: float = 7.85e6                 #: K_y [N/m] per axle box, "variable" (R17)
    primary_kz: float = 0.975e6                #: K_z [N/m] per axle box
    primary_cx: float = 0.0                    #: C_x [N s/m] per axle box, "variable" (R17)
    primary_cy: float = 0.0                    #: C_y [N s/m] per axle box, "variable" (R17)
    primary_cz: float = 0.0                    #: C_z [N s/m], not given (R16)
    secondary_kx: float = 0.175e6              #: K_x_bar [N/m] per spring (4 per bogie)
    secondary_ky: float = 0.173e6              #: K_y_bar [N/m] per spring
    secondary_kz: float = 0.53e6               #: K_z_bar [N/m] per spring
    secondary_cx: float = 0.0                  #: C_x_bar [N s/m] per damper
    secondary_cy: float = 0.035e6              #: C_y_bar [N s/m] per damper
    secondary_cz: float = 0.015e6              #: C_z_bar [N s/m] per damper
    antiyaw_stiffness: float = 3.6e6           #: K0_bar [N/m], lever stiffness (eq 1)
    c_phi: float = 0.5e6                       #: C_phi [N m s/rad], leading wheelsets (i = 1)
    c_phi_trailing: float | None = None        #: C_phi [N m s/rad], i = 2 (None: = c_phi)
    rail_profile_radius: float = 0.30          #: R' [m]
    rolling_radius: float = 0.45               #: r0 [m]
    body_cg_offset: float = 0.1                #: s0 [m], longitudinal eccentricity of G_bar
    contact_angle: float = 0.025               #: gamma0 [rad]
    conicity: float = 0.2                      #: gamma_e [1] (the figures' abscissa or curve)
    wheelset_rho_x: float = 0.73               #: rho_x [m]
    wheelset_rho_y: float = 0.25               #: rho_y [m] (spin axis)
    wheelset_rho_z: float = 0.73               #: rho_z [m]
    body_rho_x: float = 1.27                   #: Q_x_bar [m]
    body_rho_y: float = 7.50                   #: Q_y_bar [m]
    body_rho_z: float = 7.50                   #: Q_z_bar [m]
    body_product_xz: float = 0.0               #: F_bar [kg m^2], not given (R7)
    bogie_rho_x: float = 0.84                  #: Q_x [m]
    bogie_rho_y: float = 1.16                  #: Q_y [m]
    bogie_rho_z: float = 1.16                  #: Q_z [m]
    gravity_factor: float = 1.0                #: multiplier of k_g's W g xi and W g eps0 gamma0 [1]
    #: add the inertia of the spin coordinates' moving reference (reading R22): False as
    #: the paper writes eqs 15-19
    spin_reference_inertia: bool = False

    def __post_init__(self):
        # every length, mass, stiffness and damping >= 0 and finite; those that divide > 0
        positive = {"body_mass", "bogie_mass", "wheelset_mass", "half_gauge", "gravity",
                    "rolling_radius", "rail_profile_radius", "contact_angle", "conicity",
                    "wheelset_rho_y", "wheelset_rho_z", "body_rho_x", "body_rho_z",
                    "bogie_rho_x", "bogie_rho_z", "semi_wheelbase", "semi_bogie_distance"}
        signed = {"body_product_xz", "body_cg_height", "bogie_cg_height", "body_cg_offset"}
        for f in fields(self):
            value = getattr(self, f.name)
            if (value is None and f.name == "c_phi_trailing") or f.name == "spin_reference_inertia":
                continue
            low = 0.0 if f.name not in signed else -math.inf
            ok = math.isfinite(value) and (value > low if f.name in positive else value >= low)
            if not ok:
                allowed = ("(0, inf)" if f.name in positive else
                           "(-inf, inf)" if f.name in signed else "[0, inf)")
                raise ValueError(f"MessouciVehicle.{f.name} = {value!r}; allowed: {allowed}")
        if self.conicity == math.tan(self.contact_angle):
            raise ValueError(f"MessouciVehicle.conicity = {self.conicity!r} equals tan(gamma0): "
                             "R = inf (a cone, eq 4 undefined); allowed: any other value")

    @property
    def axle_mass(self) -> float:
        """W = M_bar/4 + M/2 + m + m_hat [kg] (Messouci, eq 37); W g is the axle load."""
        return (self.body_mass / 4.0 + self.bogie_mass / 2.0 + self.wheelset_mass
                + self.axlebox_mass)

    def wheelset_c_phi(self, i: int) -> float:
        """C_phi [N m s/rad] of wheelset i of a bogie (1 leading, 2 trailing)."""
        if i == 2 and self.c_phi_trailing is not None:
            return self.c_phi_trailing
        return self.c_phi


#: The parameter table with the Fig. 4 defaults (Messouci, table and Fig. 4 text).
MESSOUCI_VEHICLE = MessouciVehicle()
#: The paper calls these "variable" (table): their defaults are figure values (R17).
VARIABLE = ("primary_kx", "primary_ky", "primary_cx", "primary_cy", "c_phi")
#: Fig. 5 (Messouci, text of Fig. 4): K_x = 39 MN/m.
FIG5_KX = 39.0e6
#: The stated common point of Fig. 5's second branches: C_phi [N m s/rad], Vc [m/s].
PAPER_COMMON_POINT = (0.005e6, 130.0)
#: The stated first critical speed at small C_phi [m/s] (Figs 4, 6, 9-10 text).
PAPER_FIRST_CRITICAL_SPEED = 0.5


class WheelsetContact(NamedTuple):
    """The numbers of eqs 35-36 for one wheelset (SI)."""

    f11: float        #: C11 [N] longitudinal creep coefficient of one wheel (R15)
    f22: float        #: C22 [N] lateral
    f23: float        #: C23 [N m] lateral/spin
    f33: float        #: C33 [N m^2] spin
    chi: float        #: e0 / (e0 - r0 gamma0) [1] (eq 38)
    spin_slope: float  #: (gamma_e/r0)(gamma0/r0 - 1/(gamma0 R)) [1/m^2] (eq 35)
    gravity_lateral: float  #: W g xi [N/m] (eqs 3-4, 35)
    gravity_yaw: float      #: W g eps0 gamma0 [N m/rad] (eqs 3-4, 35)
    gamma0: float     #: [rad]
    conicity: float   #: gamma_e [1]
    half_gauge: float  #: e0 [m]
    rolling_radius: float  #: r0 [m]


def profile(p: MessouciVehicle) -> LinearisedFlangedProfile:
    """The linearised wheel profile of gamma_e, gamma0, R' (R "function of gamma_e")."""
    return LinearisedFlangedProfile(r0=p.rolling_radius, conicity=p.conicity,
                                    contact_angle=p.contact_angle,
                                    rail_transverse_radius=p.rail_profile_radius)


def wheel_profile_radius(p: MessouciVehicle) -> float:
    """R [m] from gamma_e = gamma0 R / (R - R') (eq 39 without its roll factor): positive
    concave (Wickens' sign), -wheel_transverse_radius of the profile."""
    return -profile(p).wheel_transverse_radius


@lru_cache(maxsize=256)
def contact(p: MessouciVehicle) -> WheelsetContact:
    """Creep coefficients and geometry of eqs 2-4, 35-39 at the wheel load W g / 2 (cached
    per vehicle: the exact Hertz ellipse is the costly part of an eigenvalue evaluation)."""
    prof = profile(p)
    load = 0.5 * p.axle_mass * p.gravity
    f11, f22, f23, f33 = (float(v) for v in prof.tread(np.zeros(())).creep_coefficients(load))
    e0, r0, g0, ge = p.half_gauge, p.rolling_radius, p.contact_angle, p.conicity
    big_r = wheel_profile_radius(p)
    rr = p.rail_profile_radius
    xi = (e0 - big_r * g0) / ((big_r - rr) * (e0 - r0 * g0))       # eq 4a (R14)
    eps0 = e0 - (big_r - 2.0 * r0) * g0                               # eq 4b
    w_g = p.axle_mass * p.gravity * p.gravity_factor
    return WheelsetContact(
        f11, f22, f23, f33, chi=e0 / (e0 - r0 * g0),                    # eq 38
        spin_slope=(ge / r0) * (g0 / r0 - 1.0 / (g0 * big_r)),          # eq 35
        gravity_lateral=w_g * xi, gravity_yaw=w_g * eps0 * g0,
        gamma0=g0, conicity=ge, half_gauge=e0, rolling_radius=r0)


def contact_matrices(c: WheelsetContact, c_phi: float, speed: float
                     ) -> tuple[np.ndarray, np.ndarray]:
    """[k_g] and [C*] (Messouci, eqs 35-36) of one wheelset in (y, alpha, phi_bar) [SI].

    Right-hand side of the equations: Q3 = k_g U + C* U' (eq 32); row 3 is the difference of
    the two wheels' spin equations, column 3 multiplies phi_bar' = phi_1' - phi_2'.
    Readings R1-R5 applied.
    """
    v = float(speed)
    f11, f22, f23, f33, chi, s, kgy, kga, g0, ge, e0, r0 = c
    roll = 1.0 + e0 * g0 / r0
    kg = np.array([
        [-2.0 * f23 * chi * s - kgy, 2.0 * f22 * chi, 0.0],                   # R1
        [-2.0 * f33 * s, -2.0 * f23 + kga, 0.0],                              # R2
        # -2 (gamma_e/r0)(-2 V C_phi/r0 + C33/R - C33 gamma0^2/r0) as printed; its C33 part
        # is 2 C33 gamma0 s identically (s = spin_slope), finite also for gamma0 -> 0
        [4.0 * v * ge * c_phi / r0 ** 2 + 2.0 * f33 * g0 * s, 2.0 * f23 * g0, 0.0]])
    cs = np.array([
        [-2.0 * f22 * chi ** 2 / v, -2.0 * f23 * chi * roll / v, f23 * chi * g0 / v],   # R3
        [2.0 * f23 * chi / v, -2.0 * f33 * roll / v, -f11 * e0 * r0 / v + f33 * g0 / v],
        [-2.0 * f23 * chi * g0 / v, 4.0 * c_phi * e0 / r0 + 2.0 * f33 * g0 * roll / v,  # R4
         -2.0 * c_phi - f11 * r0 ** 2 / v - f33 * g0 ** 2 / v]])                        # R5
    return kg, cs


def spin_sum_damping(c: WheelsetContact, speed: float) -> float:
    """Damping [N m s/rad] of phi_1' + phi_2' in the sum of the wheels' spin equations:
    -(C11 r0^2 + C33 gamma0^2)/V on the right-hand side, from the creepages of eq 36 (the
    torsional damper and every y, alpha term cancel in the sum)."""
    return -(c.f11 * c.rolling_radius ** 2 + c.f33 * c.gamma0 ** 2) / float(speed)


def wheel_matrices(c: WheelsetContact, c_phi: float, speed: float
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Right-hand-side stiffness and damping of one wheelset in (y, alpha, phi_1, phi_2):
    eqs 35-36 with phi_bar split into the two wheels' own spin equations."""
    kg, cs = contact_matrices(c, c_phi, speed)
    # q3 = T u, u = (y, alpha, phi1, phi2), phi_bar = phi1 - phi2; rows: y, alpha,
    # wheel 1 = (sum + difference)/2, wheel 2 = (sum - difference)/2
    t = np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0], [0, 0, 1.0, -1.0]])
    half = np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 0.5], [0, 0, -0.5]])
    k4 = half @ kg @ t
    d4 = half @ cs @ t
    # each wheel's equation carries half the sum equation: (sum damping / 2)(phi_1' + phi_2')
    d4[2:, 2:] += 0.5 * spin_sum_damping(c, speed)
    return k4, d4


# --------------------------------------------------------------------------- assembly
#: The two models: "full", the whole vehicle of eqs 5-36 (25 coordinates); "half", the
#: reduction the paper computed with (Messouci, eq 40 and the text after it): "two wheel
#: sets, a bogie and a half body", the body's ends y_bar_1, y_bar_2 decoupled when each
#: bogie carries the suspended half mass of the body; 13 coordinates (half body y, roll;
#: bogie y, roll, yaw; two wheelsets y, yaw, phi_1, phi_2), 11 equations with phi_bar.  Read
#: here (R20) as the full equations with one bogie, the body's mass, roll inertia and
#: gravity halved, its yaw (and with it s0) removed, so that the anti-yaw torque acts on
#: alpha_k itself, as eq 1 writes it.
MODELS = ("full", "half")


class Layout(NamedTuple):
    """Coordinates of one model."""

    bogies: int               #: 2 (full) or 1 (half)
    body_share: float         #: share of the body's mass on the model [1]
    coordinates: tuple[str, ...]
    spins: tuple[int, ...]    #: indices of the wheel spin angles phi_kij
    positions: tuple[int, ...]  #: the other indices


def _bogie(k: int) -> slice:
    return slice(3 + 3 * (k - 1), 6 + 3 * (k - 1))


def _wheelset(k: int, i: int, bogies: int = 2) -> slice:
    start = 3 + 3 * bogies + 4 * (2 * (k - 1) + (i - 1))
    return slice(start, start + 4)


def _wheelsets(bogies: int) -> tuple[tuple[int, int], ...]:
    return tuple((k, i) for k in range(1, bogies + 1) for i in (1, 2))


def layout(model: str = "full") -> Layout:
    """The coordinates of ``model`` ("full" or "half"), in the order of q."""
    if model not in MODELS:
        raise ValueError(f"model = {model!r}; allowed: {MODELS}")
    nb = 2 if model == "full" else 1
    names = (("body.y", "body.roll", "body.yaw")
             + tuple(f"bogie{k}.{n}" for k in range(1, nb + 1) for n in ("y", "roll", "yaw"))
             + tuple(f"wheelset{k}{i}.{n}" for k, i in _wheelsets(nb)
                     for n in ("y", "yaw", "phi1", "phi2")))
    if model == "half":
        names = names[:2] + names[3:]
    shift = 0 if model == "full" else 1
    spins = tuple(_wheelset(k, i, nb).start + n - shift for k, i in _wheelsets(nb)
                  for n in (2, 3))
    return Layout(nb, 1.0 if model == "full" else 0.5, names, spins,
                  tuple(n for n in range(len(names)) if n not in spins))


#: Coordinate names of the full model in the order of q (eq 28 with eq 10's spins per wheel).
COORDINATES = layout("full").coordinates
SIZE = len(COORDINATES)  #: 25, the paper's lateral group (section 4.3)
BODY = slice(0, 3)
SPINS = layout("full").spins
POSITIONS = layout("full").positions


def _sign(n: int) -> float:
    """(-1)^(n+1) [1]."""
    return 1.0 if n % 2 == 1 else -1.0


def _add_element(mat, stiffness, left, left_cols, right, right_cols):
    """mat += B^T diag(stiffness) B with B u = left u[left_cols] - right u[right_cols]."""
    b = np.zeros((3, mat.shape[0]))
    b[:, left_cols] += left
    b[:, right_cols] -= right
    mat += b.T @ np.diag(stiffness) @ b


def _mass_matrix(p: MessouciVehicle, bogies: int, share: float) -> np.ndarray:
    n = 3 + 3 * bogies + 8 * bogies
    m = np.zeros((n, n))
    mb, h, s0 = share * p.body_mass, p.body_cg_height, p.body_cg_offset
    m[BODY, BODY] = [                                                        # eq 16 (R7)
        [mb, -mb * h, mb * s0],
        [-mb * h, mb * (p.body_rho_x ** 2 + h ** 2), -mb * s0 * h - share * p.body_product_xz],
        [mb * s0, -mb * s0 * h - share * p.body_product_xz, mb * (p.body_rho_z ** 2 + s0 ** 2)]]
    mk, h0 = p.bogie_mass, p.bogie_cg_height
    for k in range(1, bogies + 1):                                           # eq 17
        m[_bogie(k), _bogie(k)] = [[mk, -mk * h0, 0.0],
                                   [-mk * h0, mk * (p.bogie_rho_x ** 2 + h0 ** 2), 0.0],
                                   [0.0, 0.0, mk * p.bogie_rho_z ** 2]]
    gam = messouci_roll_coefficient(p.contact_angle, p.half_gauge, p.rolling_radius)
    mw, mh, d = p.wheelset_mass, p.axlebox_mass, p.primary_half_spacing
    wheel = np.diag([mw + mh + (mw * p.wheelset_rho_x ** 2 + mh * d ** 2) * gam ** 2,  # eq 18
                     mw * p.wheelset_rho_z ** 2 + mh * d ** 2,
                     0.5 * mw * p.wheelset_rho_y ** 2, 0.5 * mw * p.wheelset_rho_y ** 2])
    for k, i in _wheelsets(bogies):
        m[_wheelset(k, i, bogies), _wheelset(k, i, bogies)] = wheel
    return m


def _transfer(sj: float, dist: float, height: float, x: float) -> np.ndarray:
    """Rows x, y, z of a spring end's displacement by (y, theta, alpha) of a body or bogie
    (Messouci, eqs 7-8, 11, 21-22, 24): at lateral side sj dist, height, longitudinal x."""
    return np.array([[0.0, 0.0, -dist * sj], [1.0, -height, x], [0.0, dist * sj, 0.0]])


def _transfer_wheelset(sj: float, dist: float, height: float, roll: float) -> np.ndarray:
    """Rows x, y, z of an axle box's displacement by (y, alpha, phi_1, phi_2) of its
    wheelset (Messouci, eqs 12, 25 with R8): roll = Gamma [rad/m] of eq 2."""
    return np.array([[0.0, -dist * sj, 0.0, 0.0], [1.0 - height * roll, 0.0, 0.0, 0.0],
                     [dist * sj * roll, 0.0, 0.0, 0.0]])


@lru_cache(maxsize=256)
def _suspension(p: MessouciVehicle, bogies: int) -> tuple[np.ndarray, np.ndarray]:
    """Suspension stiffness and damping: eqs 1, 5-14, 20-27 (R8-R11, R16), cached per
    vehicle, read-only."""
    n = 3 + 3 * bogies + 8 * bogies
    k_mat = np.zeros((n, n))
    d_mat = np.zeros((n, n))
    gam = messouci_roll_coefficient(p.contact_angle, p.half_gauge, p.rolling_radius)
    bar_d, d = p.secondary_half_spacing_y, p.primary_half_spacing
    ks = (p.secondary_kx, p.secondary_ky, p.secondary_kz)                    # eq 14a
    cs = (p.secondary_cx, p.secondary_cy, p.secondary_cz)                    # eq 27a
    kp = (p.primary_kx, p.primary_ky, p.primary_kz)                          # eq 14b
    cp = (p.primary_cx, p.primary_cy, p.primary_cz)                          # eq 27b
    for k in range(1, bogies + 1):
        for i in (1, 2):
            xs = p.semi_bogie_distance * _sign(k) + p.secondary_half_spacing_x * _sign(i)
            xa = p.secondary_half_spacing_x * _sign(i)
            xb = p.semi_wheelbase * _sign(i)
            w = _wheelset(k, i, bogies)
            for j in (1, 2):
                sj = _sign(j)
                # eqs 5, 7, 8, 13: body minus bogie k at the secondary spring (k, i, j)
                _add_element(k_mat, ks, _transfer(sj, bar_d, p.secondary_half_height, xs), BODY,
                             _transfer(sj, bar_d, p.secondary_spring_base, xa), _bogie(k))
                # eqs 20-22, 26 (R10): the secondary dampers
                _add_element(d_mat, cs, _transfer(sj, bar_d, p.secondary_damper_height, xs),
                             BODY, _transfer(sj, bar_d, p.secondary_damper_base, xa), _bogie(k))
                # eqs 9, 11, 12, 13 (R8): bogie k minus wheelset ki at the axle box (k, i, j)
                frame = _transfer(sj, d, p.primary_half_height, xb)
                _add_element(k_mat, kp, frame, _bogie(k),
                             _transfer_wheelset(sj, d, p.primary_half_height, gam), w)
                # eqs 23-26 (R9): the primary dampers
                _add_element(d_mat, cp, frame, _bogie(k),
                             _transfer_wheelset(sj, d, p.primary_half_height + p.axle_radius,
                                                gam), w)
        # eq 1 (R11): 2 K0_bar b0_bar^2 on alpha_k - alpha_bar
        ky = 2.0 * p.antiyaw_stiffness * p.antiyaw_lever ** 2
        a, b = _bogie(k).start + 2, BODY.start + 2
        k_mat[np.ix_([a, b], [a, b])] += ky * np.array([[1.0, -1.0], [-1.0, 1.0]])
    k_mat.flags.writeable = False
    d_mat.flags.writeable = False
    return k_mat, d_mat


def _reduce(model: str, *mats: np.ndarray) -> tuple[np.ndarray, ...]:
    """The half model drops the body's yaw (index 2): R20."""
    if model == "full":
        return mats
    keep = [n for n in range(mats[0].shape[0]) if n != 2]
    return tuple(a[np.ix_(keep, keep)] for a in mats)


def mass_matrix(p: MessouciVehicle, model: str = "full") -> np.ndarray:
    """[M] (kg and kg m^2) of ``model`` (25 x 25 full, 13 x 13 half): eqs 15-18 (R7, R12)."""
    lay = layout(model)
    return _reduce(model, _mass_matrix(p, lay.bogies, lay.body_share))[0]


def suspension_matrices(p: MessouciVehicle, model: str = "full"
                        ) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness [N/m...] and damping [N s/m...] of the springs, dampers and anti-yaw device
    (eqs 1, 5-14, 20-27), without gravity and contact, in ``model``'s coordinates."""
    k_mat, d_mat = _suspension(p, layout(model).bogies)
    return _reduce(model, k_mat.copy(), d_mat.copy())


def matrices(p: MessouciVehicle, speed: float, model: str = "full"
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M, D(V), K(V) of eq 41 (SI) at ``speed`` V > 0 [m/s], in ``layout(model)`` order."""
    v = _check_speed(speed)
    lay = layout(model)
    nb = lay.bogies
    m = _mass_matrix(p, nb, lay.body_share)
    k_mat, d_mat = (a.copy() for a in _suspension(p, nb))
    # eq 31 (R6): gravity on the body and bogie roll, right-hand side +M g h theta
    k_mat[1, 1] -= lay.body_share * p.body_mass * p.gravity * p.body_cg_height
    for k in range(1, nb + 1):
        r = _bogie(k).start + 1
        k_mat[r, r] -= p.bogie_mass * p.gravity * p.bogie_cg_height
    c = contact(p)
    gam = messouci_roll_coefficient(p.contact_angle, p.half_gauge, p.rolling_radius)
    gyro = v / p.rolling_radius * p.wheelset_mass * p.wheelset_rho_y ** 2 * gam    # eq 19 (R13)
    spin = 0.5 * p.wheelset_mass * p.wheelset_rho_y ** 2        # one wheel's spin inertia
    for k, i in _wheelsets(nb):
        w = _wheelset(k, i, nb)
        kw, dw = wheel_matrices(c, p.wheelset_c_phi(i), v)
        k_mat[w, w] -= kw                                                   # eq 32 moved left
        d_mat[w, w] -= dw
        d_mat[w.start, w.start + 1] -= gyro
        d_mat[w.start + 1, w.start] += gyro
        if p.spin_reference_inertia:                                        # reading R22
            y, alpha = w.start, w.start + 1
            for f, side in ((w.start + 2, 1.0), (w.start + 3, -1.0)):
                m[f, alpha] -= side * spin * p.half_gauge / p.rolling_radius
                d_mat[f, y] -= side * spin * v * p.conicity / p.rolling_radius ** 2
    return _reduce(model, m, d_mat, k_mat)


def _check_speed(speed: float) -> float:
    v = float(speed)
    if not (v > 0.0 and math.isfinite(v)):
        raise ValueError(f"speed = {speed!r} m/s: the creep terms have 1/V; allowed: (0, inf)")
    return v


def state_matrix(m: np.ndarray, d: np.ndarray, k: np.ndarray,
                 positions: Sequence[int]) -> np.ndarray:
    """First-order matrix of M q'' + D q' + K q = 0 (eq 50) with the coordinates not in
    ``positions`` present only through their rates (their K columns must be zero)."""
    n = m.shape[0]
    others = [c for c in range(n) if c not in positions]
    if others and np.any(k[:, others]):
        raise ValueError("a coordinate left out of the positions has stiffness")
    minv_k = linalg.solve(m, k[:, positions])
    minv_d = linalg.solve(m, d)
    npos = len(positions)
    a = np.zeros((npos + n, npos + n))
    a[:npos, npos:][np.arange(npos), list(positions)] = 1.0
    a[npos:, :npos] = -minv_k
    a[npos:, npos:] = -minv_d
    return a


def eigenvalues(p: MessouciVehicle = MESSOUCI_VEHICLE, speed: float = 50.0,
                model: str = "full") -> np.ndarray:
    """The eigenvalues p = alpha + j omega [1/s] of eq 49 at ``speed`` [m/s], sorted by real
    part: 42 of the full model, 22 of the half (the spin angles' exact zeros left out,
    module docstring)."""
    a = state_matrix(*matrices(p, speed, model), layout(model).positions)
    lam = linalg.eigvals(a)
    return lam[np.argsort(-lam.real)]


def abscissa(p: MessouciVehicle, speed: float, model: str = "full") -> float:
    """Largest real part of the eigenvalues [1/s] at ``speed`` [m/s]."""
    return float(eigenvalues(p, speed, model)[0].real)


class Crossing(NamedTuple):
    """One crossing of the imaginary axis as the speed rises."""

    speed: float        #: [m/s]
    becomes: str        #: "stable" or "unstable" above this speed
    frequency: float    #: [Hz] of the crossing eigenvalue (0: a real one)

    @property
    def kind(self) -> str:
        """"static" (a real eigenvalue, Messouci's first critical speed) or "oscillatory"."""
        return "static" if self.frequency == 0.0 else "oscillatory"


class CriticalSpeeds(NamedTuple):
    """Every stability boundary over a speed range (Messouci, Fig. 4 text)."""

    crossings: tuple[Crossing, ...]
    stable_at_start: bool   #: stable at the lowest speed of the grid
    first: float            #: [m/s] first critical speed: unstable below (nan if none)
    second: float           #: [m/s] second: the first loss of stability above ``first``
    #: (above the grid's first speed when stable there); inf when stable to the grid's end


def _frequency_at(p: MessouciVehicle, speed: float, model: str, tol: float = 1e-6) -> float:
    lam = eigenvalues(p, speed, model)[0]
    return 0.0 if abs(lam.imag) <= tol * max(1.0, abs(lam.real)) else abs(lam.imag) / (2 * math.pi)


def critical_speeds(p: MessouciVehicle = MESSOUCI_VEHICLE,
                    speeds: Iterable[float] | None = None, xtol: float = 1e-4,
                    model: str = "full") -> CriticalSpeeds:
    """All crossings of the imaginary axis between the speeds of ``speeds`` [m/s] (a
    rising grid, each bracket refined by Brent's method on the abscissa to ``xtol``
    relative), and the first and second critical speeds as the paper distinguishes them."""
    grid = np.asarray(list(speeds) if speeds is not None
                      else np.geomspace(0.05, 300.0, 80), dtype=float)
    if grid.ndim != 1 or grid.size < 2 or np.any(np.diff(grid) <= 0) or grid[0] <= 0:
        raise ValueError(f"speeds = {grid!r}: a rising grid of at least 2 speeds > 0 m/s")
    values = np.array([abscissa(p, v, model) for v in grid])
    crossings = []
    for lo, hi, a_lo, a_hi in zip(grid[:-1], grid[1:], values[:-1], values[1:]):
        if (a_lo < 0.0) == (a_hi < 0.0):
            continue
        v = optimize.brentq(lambda s: abscissa(p, s, model), lo, hi, xtol=xtol * lo,
                            rtol=1e-10)
        # the crossing eigenvalue: just on the unstable side
        side = v * (1.0 + 2 * xtol) if a_hi >= 0.0 else v * (1.0 - 2 * xtol)
        crossings.append(Crossing(float(v), "unstable" if a_hi >= 0.0 else "stable",
                                  _frequency_at(p, side, model)))
    stable0 = bool(values[0] < 0.0)
    first, second = first_and_second([{"speed_m_s": c.speed, "becomes": c.becomes}
                                      for c in crossings], stable0)
    return CriticalSpeeds(tuple(crossings), stable0, first, second)


class StabilityMap(NamedTuple):
    """Critical speeds over a grid of one parameter (Messouci, Figs 4-10)."""

    name: str
    values: np.ndarray       #: the parameter's values [its SI unit]
    first: np.ndarray        #: [m/s] per value (nan: stable at the grid's first speed)
    second: np.ndarray       #: [m/s] per value (inf: stable to the grid's end)
    results: tuple[CriticalSpeeds, ...]


def stability_map(p: MessouciVehicle, name: str, values: Iterable[float],
                  speeds: Iterable[float] | None = None, model: str = "full"
                  ) -> StabilityMap:
    """``critical_speeds`` for each value of the parameter ``name`` (a MessouciVehicle
    field; "c_phi" sets every wheelset's unless ``c_phi_trailing`` is given)."""
    names = {f.name for f in fields(MessouciVehicle)}
    if name not in names:
        raise ValueError(f"parameter {name!r} is not a MessouciVehicle field; allowed: "
                         f"{sorted(names)}")
    vals = np.asarray(list(values), dtype=float)
    grid = None if speeds is None else np.asarray(list(speeds), dtype=float)
    results = tuple(critical_speeds(replace(p, **{name: float(v)}), grid, model=model)
                    for v in vals)
    return StabilityMap(name, vals, np.array([r.first for r in results]),
                        np.array([r.second for r in results]), results)


# ------------------------------------------------------------- single-wheelset check
def wheelset_on_springs(c: WheelsetContact, mass: float, yaw_inertia: float,
                        spin_inertia: float, lateral_stiffness: float, yaw_stiffness: float,
                        c_phi: float, speed: float
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M, D, K (4 x 4: y, alpha, phi_1, phi_2) of one wheelset of eqs 35-36 on lateral and
    yaw springs to a fixed frame (no gyroscopic term): the Wickens-type case of REFERENCE.md
    section 2 when C_phi -> inf, C23 = C33 = 0, chi = 1 and no gravitational stiffness."""
    kw, dw = wheel_matrices(c, c_phi, speed)
    m = np.diag([mass, yaw_inertia, spin_inertia, spin_inertia])
    k = np.diag([lateral_stiffness, yaw_stiffness, 0.0, 0.0]) - kw
    return m, -dw, k
