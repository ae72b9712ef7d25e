"""Wheel-rail forces of every wheel of a bogie, from the wheelset and rail motion.

Per wheel (side s = +1 left, -1 right) and per contact point (tread, flange):

* geometry from the profile (``railcosim.fmus.common.contact``) at the wheel's shift towards its
  flange, s (y_wheelset - y_rail); the contact angle includes the rail roll (Mazilu 2009,
  eqs 16-17: gamma +/- phi_s);
* tread: Hertz normal force on the penetration of the wheel into the rail,
  delta = (z_rail - z_contact) cos(delta), z_contact = z + s e roll - drop (the profile's
  contact drop, r - r0 on a cone: ``railcosim.fmus.common.contact``);
  flange: Hertz normal force on the lateral overlap past the flange clearance, normal to
  the flange face, delta_f = (shift - clearance) sin(delta_f).  The two are separate points,
  so the bi-contact (tread unloading while the flange is loaded) appears by itself;
* creepages from the wheelset kinematics relative to the rail, in the contact plane,
  xi_x = (V (1 - s e k) + x' - s e yaw' - r (V/r0 + beta'))/V,
  xi_y = ((y' - V yaw + r roll' - y_rail') cos d + s (z' + s e roll' - z_rail') sin d)/V,
  spin = ((yaw' + V k) cos d - s (V/r0 + beta') sin d)/V,
  with k the design curvature at the axle (0 on straight track): the wheel on the inside of
  a curve rolls the shorter rail (Dumitru et al., eq 5: the e/R term) and the track frame
  yaws at V k (yaw is measured from the local track direction);
* Kalker coefficients from the Hertz ellipse; the creep law ``contact.creep_law``
  (``railcosim.fmus.common.creep``): Kalker with spin saturated by Mazilu 2009 eq 18's form
  (``"mazilu"``, the default, or ``"kalker-eq18"``) or by Johnson-Vermeulen (Bettaieb 2012),
  Mazilu 2009 eq 18 exactly (one creepage coefficient, no spin: ``"mazilu-eq18"``) or
  Polach 2005 (``"polach"``);
* the force of the rail on the wheel, track frame: X = Tx, Y = -s N sin d + Ty cos d,
  Z = N cos d + s Ty sin d; the wheel's force on the rail is the opposite.  On the wheelset:
  the forces, the roll moment s e Z + r Y and the yaw moment -s e X (Mazilu 2009 eqs 10-11).

Terms
-----
Mazilu 2009 writes the contact forces (eqs 16-17: the normal force along the contact normal
at gamma +/- phi_s, the creep force in the contact plane) and one creep law without spin
(eq 18), but not the creepages ("determined mainly by the kinematics of the axle").  Our
contact has, beyond the textbook linear creepages xi_y = (y' - V psi) / V,
xi_x = (V - r omega - s e psi') / V, four 3-D terms, each of which can be switched off:

* spin creepage and Kalker's f23: the creep law (``contact.creep_law = "mazilu-eq18"`` has
  none, and one coefficient kappa for f11 and f22);
* the roll rate r phi' in the lateral creepage (``contact.roll_rate_creepage``);
* the contact-plane projection of the lateral creepage, cos d and the vertical slip times
  s sin d (``contact.contact_plane_projection``; off: the lateral slip alone);
* the load transfer by the moment r Y of the lateral forces about the axle in the roll
  equation (``contact.lateral_force_load_transfer``; Mazilu 2009 eq 10 writes it, its linear
  model (eq 19) is not written out).

Shared with Mazilu 2009 and not switchable: the normal force's lateral component -s N sin d
and the creep force's vertical one (eqs 16-17), the rail roll in the contact angle, the
gyroscopic coupling Is (V/r0) of roll and yaw (eqs 10-11, ``model.py``).  Kalker's spin
moment (f23 xi_y - f33 xi_sp about the contact normal) is ours only, an option
(``contact.spin_moment``, off by default as in Mazilu 2009), with the Kalker laws: on the
default scenario it moves the linear critical speed by +0.04 m/s (cone, kalker-eq18) and
+0.12 m/s (linearised).  The gravitational stiffness is the profile's: the cone has none
(its contact angle does not turn with the shift), the linearised profile
W / ((R - R') cos^3 delta0) (``railcosim.fmus.common.contact``).

Layout (the hot path of the bogie FMU: one compiled kernel)
-----------------------------------------------------------
The equations above are ``kernels.contact_wheels`` (compiled with numba where available,
the same function interpreted otherwise): a loop over the wheels and over their two contact
points, tread and flange.  A flange out of contact has zero overlap, hence zero normal force
and zero creep coefficients, and adds nothing to its wheel's forces.  This class packs the
parameters into the kernel's constant arrays once (``kernel_arguments``) and keeps the
public API.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..common.contact import (HERTZ_TABLE, KALKER_TABLE, ConicalFlangedProfile,
                              LinearisedFlangedProfile, TabulatedProfile)
from ..common.criteria import nadal_limit
from ..common.creep import KALKER_SATURATIONS, LAW_CODES, PolachParameters, canonical_law
from .kernels import (CI_FIELDS, CR_FIELDS, DIAG_ROWS, N_RAIL_ROWS, N_WHEEL_ROWS,
                      PROFILE_CODES, RESULT_ROWS, contact_evaluate, contact_wheels, pack)

#: Rows of the ``wheels`` array of :meth:`WheelRailContact.evaluate`: the wheelset's
#: coordinates and rates at each wheel, then the wheel's spin rate perturbation beta'.
WHEEL_ROWS = ("x", "y", "z", "roll", "yaw", "x_rate", "y_rate", "z_rate", "roll_rate",
              "yaw_rate", "spin_rate")
#: Rows of the ``rails`` array of :meth:`WheelRailContact.evaluate`: the rail under each wheel.
RAIL_ROWS = ("lateral", "vertical", "lateral_velocity", "vertical_velocity", "roll")
assert (len(WHEEL_ROWS), len(RAIL_ROWS)) == (N_WHEEL_ROWS, N_RAIL_ROWS)


@dataclass
class ContactResult:
    """The contact's forces and diagnostics, per wheel (ws1 L, ws1 R, ws2 L, ...), of
    :meth:`WheelRailContact.evaluate` (the bogie's outputs compute the same rows inside
    ``kernels.bogie_outputs``)."""

    wheelset_forces: np.ndarray    # (n_wheels, 5): x, y, z forces [N], roll, yaw moments [N.m]
    spin_torque: np.ndarray        # [N.m] about the axle on each wheel
    rail_force_lateral: np.ndarray  # [N] of the wheel on its rail
    rail_force_vertical: np.ndarray
    tread_normal: np.ndarray
    flange_normal: np.ndarray
    guiding: np.ndarray
    vertical_load: np.ndarray
    y_over_q: np.ndarray
    nadal_ratio: np.ndarray
    flange_contact: np.ndarray
    xi_x: np.ndarray
    xi_y: np.ndarray
    xi_sp: np.ndarray
    rolling_radius: np.ndarray
    unloaded: bool                 # a tread normal force below the unloading limit
    #: the (len(kernels.RESULT_ROWS), n_wheels) array of ``contact_evaluate`` whose rows the
    #: per-wheel fields above are (views)
    rows: np.ndarray | None = None


class WheelRailContact:
    """Contact of the 2 * ``n_wheelsets`` wheels of a bogie (parameters ``contact.*``)."""

    def __init__(self, p: dict, n_wheelsets: int):
        self.r0 = p["contact.rolling_radius"]
        self.e = p["contact.half_gauge"]
        self.mu = p["contact.friction"]
        self.v_min = p["contact.creep_reference_speed"]
        self.law = p["contact.creep_law"]
        self.profile_name = p["contact.profile"]
        self.polach = PolachParameters(
            p["contact.polach_k_a"], p["contact.polach_k_s"], p["contact.polach_mu0"],
            p["contact.polach_friction_ratio"], p["contact.polach_friction_decay"])
        self.kappa = p["contact.creepage_coefficient"]
        self.creep_factor = p["contact.creep_factor"]
        # the 3-D terms beyond Mazilu 2009 eqs 16-18 (module docstring, "Terms")
        self.roll_rate_creepage = bool(p["contact.roll_rate_creepage"])
        self.contact_plane_projection = bool(p["contact.contact_plane_projection"])
        self.lateral_force_load_transfer = bool(p["contact.lateral_force_load_transfer"])
        # Kalker's spin moment: only where the law has spin (the Kalker laws)
        self.spin_moment = (bool(p["contact.spin_moment"])
                            and canonical_law(self.law) in KALKER_SATURATIONS)
        self.axle_load = p["static.axle_load"]
        self.side = np.tile([1.0, -1.0], n_wheelsets)
        if p["contact.profile"] == "conical":
            self.profile = ConicalFlangedProfile(
                r0=self.r0, conicity=p["contact.conicity"],
                **self.flange_arguments(p))
        elif p["contact.profile"] == "linearised":
            self.profile = LinearisedFlangedProfile(
                r0=self.r0, conicity=p["contact.conicity"],
                contact_angle=p["contact.contact_angle"],
                rail_transverse_radius=p["contact.rail_profile_radius"],
                **self.flange_arguments(p))
        else:
            self.profile = TabulatedProfile(p["contact.profile_file"],
                                            **self.flange_arguments(p))
            # a table defines its own nominal rolling radius (its radius at zero shift): the
            # penetration is measured from it
            self.r0 = self.profile.r0
        flange = self.profile.flange
        self.nadal = nadal_limit(flange.angle, self.mu)
        self.unloaded = p["derailment.unload_fraction"] * self.axle_load / 2.0
        self.kernel_arguments = self._kernel_arguments(p["contact.profile"])
        n = self.side.size
        self._forces = np.empty((5, n))          # work arrays of the kernel
        self._spin_torque = np.empty(n)
        self._diag = np.empty((len(DIAG_ROWS), n))

    def _kernel_arguments(self, profile_name: str) -> tuple:
        """The packed constants (ci, cr, tables) of ``kernels.contact_wheels`` (its
        ``contact_layout``)."""
        prof = self.profile
        flange = prof.flange
        # the creep factor is folded into the Kalker coefficients (fields 5-8)
        factor = np.array([1.0] * 5 + [self.creep_factor] * 4)
        flange_data = factor * np.array(flange.contact, dtype=float)
        code = PROFILE_CODES[profile_name]
        has_drop = False
        cr = dict.fromkeys(CR_FIELDS, 0.0)
        cr.update(r0=self.r0, half_gauge=self.e, v_min=self.v_min, kappa=self.kappa,
                  sin_flange=np.sin(flange.angle), flange_clearance=flange.clearance,
                  flange_radius=flange.rolling_radius, flange_angle=flange.angle,
                  creep_factor=self.creep_factor)
        table = (np.zeros(1), np.zeros((1, 1)), np.zeros((1, 1)))
        if code == 2:
            tread_data = np.zeros(9)
            table = prof.kernel_table
            has_drop = prof.has_drop
            cr["drop_at_zero"] = prof.drop_at_zero
        else:
            centred = prof.tread(np.zeros(1))
            tread_data = factor * np.array([float(v[0]) for v in centred.contact])
            cr.update(conicity=prof.conicity, tread_angle=prof.contact_angle)
            if code == 1:
                low, high = prof.shift_range
                cr.update(angle_slope=prof.contact_angle_slope, shift_low=low,
                          shift_high=high, tan_tread_angle=math.tan(prof.contact_angle))
        ci = [LAW_CODES[canonical_law(self.law)], code, self.roll_rate_creepage,
              self.contact_plane_projection, self.lateral_force_load_transfer,
              self.spin_moment, has_drop, self.side.size, table[0].size, table[1].shape[0],
              HERTZ_TABLE[0].size, KALKER_TABLE[0].size]
        assert len(ci) == len(CI_FIELDS)
        return (pack(ci, dtype=np.int64),
                pack([cr[k] for k in CR_FIELDS], self.side, flange_data, tread_data,
                     np.array(self.polach, dtype=float)),
                pack(*table, *HERTZ_TABLE, *KALKER_TABLE))

    @staticmethod
    def flange_arguments(p: dict) -> dict:
        """The profile classes' flange arguments from the parameters ``contact.flange_*``."""
        return {name: p[f"contact.{name}"] for name in (
            "flange_clearance", "flange_angle", "flange_radius_offset",
            "flange_wheel_transverse_radius", "flange_rail_transverse_radius")}

    def static_penetration(self) -> float:
        """Vertical penetration [m] of a centred wheel carrying half the axle load."""
        tread = self.profile.tread(np.zeros(1))
        angle = float(tread.contact_angle[0])
        normal = self.axle_load / 2.0 / np.cos(angle)
        return float(tread.contact.approach(normal)[0]) / np.cos(angle)

    def summary(self) -> dict:
        """The contact at the centred position, for ``railcosim info`` and run summaries.

        Returns a dict: ``profile`` and ``creep_law`` (the parameter values, and
        ``creep_law_canonical`` with an old name resolved), the profile's centred geometry
        (``railcosim.fmus.common.contact.CentredGeometry``: ``equivalent_conicity`` [1],
        ``contact_angle`` [rad], ``contact_angle_slope`` [rad/m],
        ``gravitational_stiffness`` [N/m] of one wheelset at ``static.axle_load``,
        ``roll_coefficient`` [rad/m]), ``wheel_transverse_radius`` R [m] of a linearised
        profile (None otherwise), and at the static wheel load N = W / (2 cos delta0):
        ``normal_force`` [N], the tread ellipse ``semi_axes`` (a, b) [m], Kalker's
        ``f11``, ``f22`` [N], ``f23`` [N.m], ``f33`` [N.m^2] (times contact.creep_factor)
        and ``kappa`` [1], the creepage coefficient of Mazilu 2009 eq 18 that
        ``"mazilu-eq18"`` uses (contact.creepage_coefficient, or (f11 + f22) / (2 N)).
        """
        geometry = self.profile.centred_geometry(self.axle_load, self.e)
        tread = self.profile.tread(np.zeros(1))
        normal = self.axle_load / 2.0 / np.cos(tread.contact_angle)
        f = [float(v[0]) * self.creep_factor for v in tread.creep_coefficients(normal)]
        a, b = (float(v[0]) for v in tread.contact.semi_axes(normal))
        kappa = self.kappa if self.kappa > 0.0 else 0.5 * (f[0] + f[1]) / float(normal[0])
        return {"profile": self.profile_name, "creep_law": self.law,
                "creep_law_canonical": canonical_law(self.law), **geometry._asdict(),
                "wheel_transverse_radius": getattr(self.profile, "wheel_transverse_radius",
                                                   None),
                "normal_force": float(normal[0]), "semi_axes": (a, b),
                "f11": f[0], "f22": f[1], "f23": f[2], "f33": f[3], "kappa": kappa}

    def wheel_loads(self, wheels: np.ndarray, rails: np.ndarray, speed: float,
                    curvature: np.ndarray | None = None,
                    mu: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """What the equations of motion need: per wheel, the (5, n_wheels) forces and moments
        on its wheelset (rows x, y, z [N], roll, yaw [N.m]) and the spin torque [N.m].

        ``wheels`` (11, n_wheels) has the rows ``WHEEL_ROWS``, ``rails`` (5, n_wheels) the
        rows ``RAIL_ROWS``; ``speed`` [m/s] is the running speed V; ``curvature`` [1/m] the
        design curvature at each wheel (None: straight track); ``mu`` the friction
        coefficient of the creep law (None: contact.friction).
        """
        self._run(wheels, rails, speed, curvature, mu)
        return self._forces.copy(), self._spin_torque.copy()

    def _run(self, wheels, rails, speed, curvature, mu) -> None:
        """The kernel into the work arrays."""
        n = self.side.size
        k = np.zeros(n) if curvature is None else np.asarray(curvature, dtype=float)
        contact_wheels(np.ascontiguousarray(wheels, dtype=float),
                       np.ascontiguousarray(rails, dtype=float), float(speed), k,
                       self.mu if mu is None else float(mu), *self.kernel_arguments,
                       self._forces, self._spin_torque, self._diag)

    def evaluate(self, wheels: np.ndarray, rails: np.ndarray, speed: float,
                 curvature: np.ndarray | None = None, mu: float | None = None) -> ContactResult:
        """Forces and diagnostics of every wheel (arguments as for :meth:`wheel_loads`): one
        call of ``kernels.contact_evaluate``, whose rows the result's fields are."""
        n = self.side.size
        out = np.empty((len(RESULT_ROWS), n))
        k = np.zeros(n) if curvature is None else np.asarray(curvature, dtype=float)
        unloaded = contact_evaluate(np.ascontiguousarray(wheels, dtype=float),
                                    np.ascontiguousarray(rails, dtype=float), float(speed), k,
                                    self.mu if mu is None else float(mu),
                                    *self.kernel_arguments, self.nadal, self.unloaded, out)
        (_, _, _, _, _, spin_torque, rail_lateral, rail_vertical, n_t, n_f, guiding,
         load, y_over_q, nadal_ratio, flange_contact, xi_x, xi_y, xi_sp, r_t) = out
        return ContactResult(out[:5].T, spin_torque, rail_lateral, rail_vertical, n_t, n_f,
                             guiding, load, y_over_q, nadal_ratio, flange_contact, xi_x, xi_y,
                             xi_sp, r_t, bool(unloaded), rows=out)
