"""Elastic track under each axle (Mazilu 2009, eqs 12-15).

Under axle i the track is three rigid pieces moving with the axle: the left and right
rails, each laterally on the sleeper (``rail.lateral_stiffness`` k_r, damping c_r), and
the sleeper, laterally on the ballast (k_sy, c_sy) and, carrying both rails, vertically
(k_sz, c_sz) and in roll (k_sz e^2, c_sz e^2).  Coordinates per axle, measured from the
static equilibrium under the reference wheel forces (the 2Q and Q tg(gamma) terms of
Mazilu 2009, eqs 12 and 14)::

    q = [y_rail_left, y_rail_right, y_sleeper, z_sleeper, roll_sleeper]   [m, m, m, m, rad]

    M q'' + C q' + K q = f,
    f = [F_yL - Y0,  F_yR + Y0,  0,  F_zL + F_zR + 2 Q0,  e (F_zL - F_zR)]

with F the forces of the wheels on the rails (track frame: y left, z up, so a wheel load
is F_z = -Q), Q0 = ``static.wheel_load`` and Y0 = ``static.rail_lateral_force``, the
outward lateral force of each wheel on its rail at rest (Mazilu's Q0 tan g0, g0 the
contact angle; the default 0 is his eq 12 with g0 = 0).  The rail heads are at
z_sleeper +/- e*roll (left +).

Preloads derived, not typed: the vehicle's model computes Q0 and Y0 from its own contact
model at the centred static state and publishes them as calculated parameters of the same
names (``railcosim.fmus.bogie.model.BogieModel``); the master binds them to this track
when the system is set up (``railcosim.master.system.parameter_bindings``) unless the
scenario sets them, so the centred vehicle starts the track in equilibrium under every
creep law and profile.
"""

from __future__ import annotations

import numpy as np

from ..common.kernels import kernel
from ..common.model import Parameter, StateGroup, Variable
from ..common.wheel_rail import MAX_AXLES, SIDES
from .base import TrackModel
from .kernels import elastic_derivatives, elastic_outputs

#: Mazilu 2009, section 3 (track under each axle of the Y32 bogie)
TRACK_PARAMETERS = (
    Parameter("rail.mass", 60.0, "kg", "Rail mass m_r moving with each wheel (Mazilu 2009)",
              low=1e-3, high=1e5),
    Parameter("rail.lateral_stiffness", 70e6, "N/m", "Rail-sleeper lateral stiffness k_r",
              low=0.0, high=1e11),
    Parameter("rail.lateral_damping", 100e3, "N.s/m", "Rail-sleeper lateral damping c_r",
              low=0.0, high=1e9),
    Parameter("sleeper.mass", 240.0, "kg", "Sleeper mass m_s", low=1e-3, high=1e5),
    Parameter("sleeper.roll_inertia", 135.0, "kg.m2", "Sleeper roll inertia I_s",
              low=1e-3, high=1e5),
    Parameter("sleeper.lateral_stiffness", 70e6, "N/m", "Sleeper-ballast lateral stiffness k_sy",
              low=0.0, high=1e11),
    Parameter("sleeper.lateral_damping", 300e3, "N.s/m", "Sleeper-ballast lateral damping c_sy",
              low=0.0, high=1e9),
    Parameter("sleeper.vertical_stiffness", 65e6, "N/m",
              "Sleeper-ballast vertical stiffness k_sz (both rails together)", low=0.0, high=1e11),
    Parameter("sleeper.vertical_damping", 140e3, "N.s/m", "Sleeper-ballast vertical damping c_sz",
              low=0.0, high=1e9),
    Parameter("half_gauge", 0.75, "m",
              "Half the lateral distance e between the wheel-rail contact points", low=0.3,
              high=1.5),
    Parameter("static.wheel_load", 55e3, "N",
              "Reference wheel load Q0 whose static deflection is the origin of the track "
              "coordinates (Mazilu 2009 eq 14: 2Q = 110 kN); bound from the vehicle's "
              "calculated parameter of this name unless set", low=0.0, high=1e6),
    Parameter("static.rail_lateral_force", 0.0, "N",
              "Reference outward lateral force Y0 of each wheel on its rail whose static "
              "deflection is the origin of the track coordinates (Mazilu 2009 eq 12: "
              "Q0 tan g0; 0 is g0 = 0); bound from the vehicle's calculated parameter of "
              "this name unless set", low=-1e6, high=1e6),
)

DOF = ("rail_left.lateral", "rail_right.lateral", "sleeper.lateral", "sleeper.vertical",
       "sleeper.roll")
DOF_UNITS = ("m", "m", "m", "m", "rad")


class ElasticTrackModel(TrackModel):
    name = "ElasticTrack"
    description = ("Elastic track of Mazilu 2009 eqs 12-15 under each axle: two rails "
                   "laterally, the sleeper laterally, vertically and in roll")

    @classmethod
    def parameter_specs(cls):
        return TrackModel.parameter_specs() + TRACK_PARAMETERS

    def _build(self):
        super()._build()
        n = self.n_axles
        self.mass, self.damping, self.stiffness = self.matrices()
        self._inv_mass = 1.0 / np.diag(self.mass)
        pos = [Variable(f"axle{i}.{d}", un, f"{d.replace('_', ' ')} deflection under axle {i}")
               for i in range(1, n + 1) for d, un in zip(DOF, DOF_UNITS)]
        vel = [Variable(f"axle{i}.{d}_rate", un + "/s", f"rate of {d.replace('_', ' ')} under "
                        f"axle {i}") for i in range(1, n + 1) for d, un in zip(DOF, DOF_UNITS)]
        self.state_specs = tuple(pos + vel)
        q0, y0 = self.p["static.wheel_load"], self.p["static.rail_lateral_force"]
        self._preload = np.array([-y0, y0, 0.0, 2.0 * q0, 0.0])
        #: the constants of the compiled ``kernels.elastic_derivatives`` and ``elastic_outputs``
        self._equations = (np.ascontiguousarray(self.stiffness),
                           np.ascontiguousarray(self.damping), self._inv_mass, self._preload,
                           float(self.p["half_gauge"]))

    def _declare_state_groups(self) -> tuple[StateGroup, ...]:
        """The deflections under every axle (``DOF`` per axle) and their rates."""
        n = len(DOF) * self.n_axles
        return (StateGroup("track", "position", slice(0, n)),
                StateGroup("track.rates", "velocity", slice(n, 2 * n), "track"))

    def _declare_coordinate_masses(self) -> dict[str, np.ndarray]:
        """Under every axle the diagonal of the mass matrix of :meth:`matrices` (Mazilu
        2009, eqs 12-15): m_r, m_r, m_s, m_s + 2 m_r [kg] and I_s + 2 m_r e^2 [kg.m2]."""
        return {"track": np.tile(np.diag(self.mass), self.n_axles)}

    def _declare_output_dependencies(self):
        """The track's, plus the rail head's lateral acceleration on the lateral force of
        its own wheel (the rail row of M q'' = f - C q' - K q couples no other force)."""
        deps = dict(super()._declare_output_dependencies())
        for i in range(1, MAX_AXLES + 1):
            for side in SIDES:
                name = f"axle{i}.{side}.rail_lateral_acceleration"
                deps[name] = deps[name] + (f"axle{i}.{side}.force_lateral",)
        return deps

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Mass, damping and stiffness matrices of the track under one axle (Mazilu 2009,
        eqs 12-15), in the order of ``DOF``; units kg, N.s/m, N/m (kg.m2, N.m.s/rad,
        N.m/rad for the roll row)."""
        p = self.p
        mr, ms, i_s = p["rail.mass"], p["sleeper.mass"], p["sleeper.roll_inertia"]
        e = p["half_gauge"]
        mass = np.diag([mr, mr, ms, ms + 2 * mr, i_s + 2 * mr * e**2])

        def lateral_vertical(kr, ksy, ksz):
            return np.array([
                [kr, 0.0, -kr, 0.0, 0.0],
                [0.0, kr, -kr, 0.0, 0.0],
                [-kr, -kr, ksy + 2 * kr, 0.0, 0.0],
                [0.0, 0.0, 0.0, ksz, 0.0],
                [0.0, 0.0, 0.0, 0.0, ksz * e**2],
            ])

        stiffness = lateral_vertical(p["rail.lateral_stiffness"], p["sleeper.lateral_stiffness"],
                                     p["sleeper.vertical_stiffness"])
        damping = lateral_vertical(p["rail.lateral_damping"], p["sleeper.lateral_damping"],
                                   p["sleeper.vertical_damping"])
        return mass, damping, stiffness

    @property
    def derivatives_kernel(self):
        """(kernel, arguments) with dx/dt = kernel(*arguments, x, u): :func:`elastic_rates`
        and the track's constants, for a compiled integrator that evaluates the track inside
        its own loop (the derivatives do not depend on time t)."""
        return elastic_rates, self._equations

    def derivatives(self, t, x, u):
        """The rates, then q'' = M^-1 (f - C q' - K q) under every axle: one call of the
        compiled ``kernels.elastic_derivatives``."""
        return elastic_derivatives(np.asarray(x, dtype=float), np.asarray(u, dtype=float),
                                   *self._equations)

    def outputs(self, t, x, u):
        """Rail heads (lateral: the rails; vertical: the sleeper's z +/- e roll, left +),
        their velocities and lateral accelerations, plus the geometry of the track
        (``TrackModel.assemble_outputs``): one call of the compiled
        ``kernels.elastic_outputs``."""
        return elastic_outputs(np.asarray(x, dtype=float), np.asarray(u, dtype=float),
                               *self._equations, *self.geometry)


@kernel
def elastic_rates(stiffness, damping, inv_mass, preload, e, x, u):
    """``kernels.elastic_derivatives`` in the form ``kernel(*arguments, x, u)`` of the models'
    ``derivatives_kernel`` (arguments: ``ElasticTrackModel._equations``)."""
    return elastic_derivatives(x, u, stiffness, damping, inv_mass, preload, e)
