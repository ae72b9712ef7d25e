"""Parameters of the car body model and the named parameter sets of real vehicles.

A car body is a rigid body on two bogies (B = 1 ahead, B = 2 behind) that owns the
secondary suspension, the traction rods, the train's longitudinal motion and the traction
controller.  The number of axles per bogie is a build-time choice (a class attribute of
the model variant); everything else is a parameter.

Two sets, each complete (every parameter named):

* ``LOCOMOTIVE_060EA``: the Co-Co electric locomotive 060-EA of Dumitru et al. (section 4),
  with the readings of ``master/analytic/dumitru_traction.py`` (the paper's "daN" is a
  kilogram-force, 9.80665 N; "G_p = 150000 daN" is 1500 t of wagons).  Values the paper
  does not give are chosen for a 77 t body of a 1960s Co-Co electric locomotive; each is
  marked *chosen* below and in ``docs/locomotive.md``.
* ``COACH_MESSOUCI``: the passenger coach of Messouci (table "Notations and parameters for
  example vehicle"), no traction, no wagons.

Stiffness and damping of the secondary suspension are totals per bogie, shared equally by
its four spring points (Messouci's "4 K_x" etc. are four springs per bogie).
"""

from __future__ import annotations

import math
from typing import Any, Mapping

from ..common.adhesion import ADHESION_LAWS
from ..common.model import Parameter
from ..common.units import GRAVITY

#: One "daN" of Dumitru et al.: a kilogram-force [N] (docs/dumitru_traction.md, Readings).
DAN = GRAVITY
#: One km/h [m/s].
KMH = 1.0 / 3.6

TRACTION_MODES = ("off", "force", "adhesion")
DISTRIBUTIONS = ("equal", "individual")

# ---- Dumitru et al., section 4: the 060-EA ------------------------------------------
_LOCO_MASS = 126e3              # m_L [kg]
_BOGIE_MASS = 24.5e3            # m_b [kg], one bogie with its wheelsets and motors
_GAMMA = 0.135                  # rotating-mass coefficient [1]
_WHEEL_RADIUS = 0.625           # r_0 [m]
_C_C = 320e4                    # c_c [N/m], secondary vertical stiffness of one bogie
_I_C = 1.4e6                    # I_c [kg m2], body pitch inertia
_L = 5.15                       # l [m], half the pivot distance
#: spin inertia of one wheelset in the CoCoBogie FMU (fmus/bogie/parameters.py) [kg m2]
_WHEELSET_SPIN_INERTIA = 300.0
#: body pitch damping ratio chosen for the secondary vertical dampers [1]
_GALLOP_DAMPING_RATIO = 0.05


def _gallop_damping(stiffness: float, half_distance: float, inertia: float,
                    ratio: float) -> float:
    """Vertical damping per bogie [N.s/m], lumped at the pivot, that gives the body pitch
    on rigid bogies the damping ``ratio``: 2 c l^2 = 2 ratio sqrt(2 k l^2 I)."""
    pitch_stiffness = 2.0 * stiffness * half_distance ** 2
    return ratio * math.sqrt(pitch_stiffness * inertia) / half_distance ** 2


#: Static load of one axle of the 060-EA on the rails [N]: m_L g / 6 (21 000 "daN").
STATIC_AXLE_LOAD_060EA = _LOCO_MASS * GRAVITY / 6.0

LOCOMOTIVE_060EA: dict[str, Any] = {
    "start_position": 0.0,
    "initial.speed": 0.0,
    # car body (Dumitru et al., section 4; inertias about x, z chosen)
    "body.mass": _LOCO_MASS - 2.0 * _BOGIE_MASS,
    "body.roll_inertia": 130e3,
    "body.pitch_inertia": _I_C,
    "body.yaw_inertia": 1.4e6,
    "body.cg_height": 2.3,
    "pivot.half_distance": _L,
    "frame.cg_height": _WHEEL_RADIUS,
    "wheel.radius": _WHEEL_RADIUS,
    "hook.height": 1.05,
    # secondary suspension: c_c of the paper lumped at the pivot, the rest chosen
    "secondary.stiffness_x": 1.0e6,
    "secondary.stiffness_y": 1.0e6,
    "secondary.stiffness_z": _C_C,
    "secondary.damping_x": 0.0,
    "secondary.damping_y": 40e3,
    "secondary.damping_z": _gallop_damping(_C_C, _L, _I_C, _GALLOP_DAMPING_RATIO),
    "secondary.half_spacing_x": 0.0,
    "secondary.half_spacing_y": 1.05,
    "secondary.height": 1.1,
    "secondary.yaw_stiffness": 0.0,
    "secondary.yaw_damping": 0.0,
    # traction rods (drawbars): geometry of the paper, stiffness and damping chosen
    "traction_rod.stiffness": 20e6,
    "traction_rod.damping": 20e3,
    "traction_rod.body_height": 0.59,
    "traction_rod.bogie_height": 0.484,
    "traction_rod.body_span": 3.23,
    "traction_rod.bogie_span": 2.0,
    # train (Dumitru et al., section 4)
    "locomotive.resistance_constant": 296.0 * DAN,
    "locomotive.resistance_quadratic": 7.068 * DAN / (10.0 * KMH) ** 2,
    "locomotive.rotating_mass": _GAMMA * _LOCO_MASS
    - 6.0 * _WHEELSET_SPIN_INERTIA / _WHEEL_RADIUS ** 2,
    "wagons.mass": 1500e3,
    "wagons.resistance_constant": 1.6e-3,
    "wagons.resistance_quadratic": 1e-3 / 2700.0 / KMH ** 2,
    "wagons.rotating_mass_coefficient": _GAMMA,
    # traction controller
    "traction.mode": "off",
    "traction.force": 50e3,
    "traction.ramp_time": 0.0,
    "traction.start_time": 0.0,
    "traction.utilisation": 1.0,
    "traction.adhesion_law": "curtius-kniffler",
    "traction.adhesion_factor": 1.0,
    "traction.dynamic_reserve": 0.0,
    "traction.distribution": "equal",
    "traction.max_force": 90e3,
}

# ---- Messouci, "Notations and parameters for example vehicle" ----------------------
_COACH_MASS = 43200.0           # M (body) [kg]
_COACH_WHEEL_RADIUS = 0.45      # r_o [m]
_COACH_PRIMARY_TO_SECONDARY = 0.467   # H [m]: secondary springs' lower ends above the
#                                       primary plane (at axle height)
_COACH_SECONDARY_HALF_HEIGHT = 0.210  # h_1 (body) [m]: half height of the secondary springs
_COACH_SECONDARY_TO_CG = 0.880        # h_0 (body) [m]: body CG above the secondary plane
_COACH_PRIMARY_TO_FRAME_CG = 0.120    # h_0 (bogie) [m]: frame CG above the primary plane
_COACH_SECONDARY_HEIGHT = (_COACH_WHEEL_RADIUS + _COACH_PRIMARY_TO_SECONDARY
                           + _COACH_SECONDARY_HALF_HEIGHT)

#: Static load of one coach axle [N]: W g with Messouci's eq 37, W = M/4 + M_b/2 + m + m'
#: (body, bogie, wheelset, axle box masses 43 200, 3020, 1500, 250 kg).
STATIC_AXLE_LOAD_COACH = (_COACH_MASS / 4.0 + 3020.0 / 2.0 + 1500.0 + 250.0) * GRAVITY

COACH_MESSOUCI: dict[str, Any] = {
    "start_position": 0.0,
    "initial.speed": 66.22,
    "body.mass": _COACH_MASS,
    "body.roll_inertia": _COACH_MASS * 1.27 ** 2,
    "body.pitch_inertia": _COACH_MASS * 7.50 ** 2,
    "body.yaw_inertia": _COACH_MASS * 7.50 ** 2,
    "body.cg_height": _COACH_SECONDARY_HEIGHT + _COACH_SECONDARY_TO_CG,
    "pivot.half_distance": 18.135 / 2.0,
    "frame.cg_height": _COACH_WHEEL_RADIUS + _COACH_PRIMARY_TO_FRAME_CG,
    "wheel.radius": _COACH_WHEEL_RADIUS,
    "hook.height": 1.05,
    "secondary.stiffness_x": 4 * 0.175e6,
    "secondary.stiffness_y": 4 * 0.173e6,
    "secondary.stiffness_z": 4 * 0.53e6,
    "secondary.damping_x": 0.0,
    "secondary.damping_y": 4 * 0.035e6,
    "secondary.damping_z": 4 * 0.015e6,
    "secondary.half_spacing_x": 2.0 / 2.0,
    "secondary.half_spacing_y": 2.0 / 2.0,
    "secondary.height": _COACH_SECONDARY_HEIGHT,
    "secondary.yaw_stiffness": 2.0 * 3.6e6 * 1.3 ** 2,
    "secondary.yaw_damping": 0.0,
    "traction_rod.stiffness": 0.0,
    "traction_rod.damping": 0.0,
    "traction_rod.body_height": 0.59,
    "traction_rod.bogie_height": 0.484,
    "traction_rod.body_span": 3.23,
    "traction_rod.bogie_span": 2.0,
    "locomotive.resistance_constant": 0.0,
    "locomotive.resistance_quadratic": 0.0,
    "locomotive.rotating_mass": 0.0,
    "wagons.mass": 0.0,
    "wagons.resistance_constant": 0.0,
    "wagons.resistance_quadratic": 0.0,
    "wagons.rotating_mass_coefficient": 0.0,
    "traction.mode": "off",
    "traction.force": 0.0,
    "traction.ramp_time": 0.0,
    "traction.start_time": 0.0,
    "traction.utilisation": 1.0,
    "traction.adhesion_law": "curtius-kniffler",
    "traction.adhesion_factor": 1.0,
    "traction.dynamic_reserve": 0.0,
    "traction.distribution": "equal",
    "traction.max_force": 0.0,
}

_D = "Dumitru et al., section 4"
_M = "Messouci, parameter table"

#: name, unit, description, low, high, choices (defaults come from a parameter set)
_SPECS: tuple[tuple, ...] = (
    ("start_position", "m", "Track position of the car body centre at t = 0", -1e6, 1e6),
    ("initial.speed", "m/s", "Running speed V at t = 0 (060-EA: 0, a start from rest as in "
     f"{_D}; coach: 66.22 m/s, the Y32Bogie's default speed; up to 300 m/s for the linear "
     f"stability maps of {_M})", 0.0, 300.0),
    # car body
    ("body.mass", "kg", f"Car body mass without the bogies (060-EA: m_L - 2 m_b = 126 t - "
     f"2 x 24.5 t = 77 t, {_D}; coach: 43.2 t, {_M})", 100.0, 1e6),
    ("body.roll_inertia", "kg.m2", "Car body roll inertia about its centre of gravity "
     "(060-EA: chosen, 130e3 = a 77 t box 3.1 m wide and 3.2 m high; coach: M rho_x^2, "
     f"rho_x = 1.27 m, {_M})", 1.0, 1e9),
    ("body.pitch_inertia", "kg.m2", f"Car body pitch inertia about its centre of gravity "
     f"(060-EA: I_c = 1.4e6, {_D}; coach: M rho_y^2, rho_y = 7.50 m, {_M})", 1.0, 1e9),
    ("body.yaw_inertia", "kg.m2", "Car body yaw inertia about its centre of gravity (060-EA: "
     "chosen, 1.4e6 = I_c, the box's length dominates both; coach: M rho_z^2, rho_z = 7.50 m, "
     f"{_M})", 1.0, 1e9),
    ("body.cg_height", "m", f"Height of the car body's centre of gravity above the rail "
     f"(060-EA: h_c = 2.3 m, {_D}; coach: 2.007 m, the secondary plane plus h_0 = 0.88 m, "
     f"{_M})", 0.3, 5.0),
    ("pivot.half_distance", "m", f"Half the distance l of the bogie pivots: bogie 1 at x = +l, "
     f"bogie 2 at x = -l (060-EA: l = 5.15 m, {_D}; coach: 2A = 18.135 m, {_M})", 0.5, 20.0),
    ("frame.cg_height", "m", "Height of the bogie frames' centre of gravity above the rail, "
     "where the forces sent to the bogies act (060-EA: 0.625 m = r_0, as the CoCoBogie; "
     f"coach: r_0 + h_0 = 0.57 m, {_M})", 0.0, 3.0),
    ("wheel.radius", "m", f"Rolling radius r_0: drive torque = tractive force x r_0 (060-EA: "
     f"0.625 m, {_D}; coach: 0.45 m, {_M})", 0.2, 1.5),
    ("hook.height", "m", f"Height H of the draw hook above the rail (060-EA: 1.05 m, {_D})",
     0.0, 3.0),
    # secondary suspension
    ("secondary.stiffness_x", "N/m", "Longitudinal secondary stiffness per bogie, shared by "
     "its four spring points (060-EA: chosen, flexicoil springs about 0.3 x vertical; "
     f"coach: 4 x 0.175 MN/m, {_M})", 0.0, 1e9),
    ("secondary.stiffness_y", "N/m", "Lateral secondary stiffness per bogie (060-EA: chosen, "
     f"as longitudinal; coach: 4 x 0.173 MN/m, {_M})", 0.0, 1e9),
    ("secondary.stiffness_z", "N/m", f"Vertical secondary stiffness per bogie (060-EA: c_c = "
     f"320e4 N/m, {_D}; coach: 4 x 0.53 MN/m, {_M})", 0.0, 1e9),
    ("secondary.damping_x", "N.s/m", "Longitudinal secondary damping per bogie (060-EA: "
     f"chosen, none; coach: 0, {_M})", 0.0, 1e8),
    ("secondary.damping_y", "N.s/m", "Lateral secondary damping per bogie (060-EA: chosen, "
     f"about 10 % of critical in body sway; coach: 4 x 0.035 MN.s/m, {_M})", 0.0, 1e8),
    ("secondary.damping_z", "N.s/m", "Vertical secondary damping per bogie (060-EA: chosen, "
     "5 % of critical in body pitch on rigid bogies, so the gallop stays clear; coach: "
     f"4 x 0.015 MN.s/m, {_M})", 0.0, 1e8),
    ("secondary.half_spacing_x", "m", "Half the longitudinal distance of a bogie's spring "
     "points: springs at x_B +/- this (060-EA: 0, c_c acts at the pivot as in "
     f"{_D}; coach: 2a = 2 m, {_M})", 0.0, 5.0),
    ("secondary.half_spacing_y", "m", "Half the lateral distance of a bogie's spring points "
     f"(060-EA: chosen, 1.05 m; coach: 2d = 2 m, {_M})", 0.0, 2.0),
    ("secondary.height", "m", "Height of the secondary spring points above the rail, where "
     "their forces act on body and frame (060-EA: chosen, 1.1 m; coach: mid-height of the "
     f"springs, r_0 + H + h_1 = 1.127 m, {_M})", 0.0, 4.0),
    ("secondary.yaw_stiffness", "N.m/rad", "Anti-yaw torsional stiffness on the yaw of the "
     "body relative to each bogie, besides the springs' own (060-EA: chosen, none; coach: "
     f"2 K_0 b_0^2 with K_0 = 3.6 MN/m, b_0 = 1.3 m, {_M})", 0.0, 1e10),
    ("secondary.yaw_damping", "N.m.s/rad", "Anti-yaw damping on the same relative yaw "
     f"(060-EA: chosen, none; coach: 0, {_M} treats the yaw dampers as springs)", 0.0, 1e9),
    # traction rods
    ("traction_rod.stiffness", "N/m", "Axial stiffness of each of the two traction rods "
     "(drawbars) of a bogie; 0 = no rods (060-EA: chosen, steel rod in rubber bushes; "
     "coach: none)", 0.0, 1e10),
    ("traction_rod.damping", "N.s/m", "Axial damping of each traction rod (060-EA: chosen, "
     "rubber bushes, loss factor about 0.04 at the bogies' surge)", 0.0, 1e8),
    ("traction_rod.body_height", "m", f"Height h of the rods' body pins above the rail "
     f"(060-EA: 0.59 m, {_D})", 0.0, 4.0),
    ("traction_rod.bogie_height", "m", f"Height h_1 of the rods' frame pins above the rail "
     f"(060-EA: 0.484 m, {_D})", 0.0, 4.0),
    ("traction_rod.body_span", "m", f"Distance d of a bogie's two body pins, at x_B +/- d/2 "
     f"(060-EA: 3.23 m, {_D})", 0.0, 10.0),
    ("traction_rod.bogie_span", "m", f"Distance d_1 of a bogie's two frame pins, at x_B +/- "
     f"d_1/2 (060-EA: 2 m, {_D})", 0.0, 10.0),
    # train
    ("locomotive.resistance_constant", "N", "Constant part of the vehicle's own running "
     f"resistance R_L (060-EA: 296 daN, {_D}; daN = kgf = 9.80665 N)", 0.0, 1e6),
    ("locomotive.resistance_quadratic", "N.s2/m2", "Quadratic part of R_L, times V^2 "
     f"(060-EA: 7.068 daN per (10 km/h)^2, {_D})", 0.0, 1e3),
    ("locomotive.rotating_mass", "kg", "Equivalent mass of the vehicle's rotating parts "
     "carried as extra longitudinal inertia of the body (060-EA: gamma m_L minus the "
     "wheelsets' spin inertia the bogie FMUs already carry, 0.135 x 126e3 - 6 x 300 / "
     "0.625^2 kg)", 0.0, 1e6),
    ("wagons.mass", "kg", f"Mass of the train behind the hook (060-EA: G_p = 1 500 000 daN, "
     f"{_D}, read with a zero the text lost; coach: none)", 0.0, 1e8),
    ("wagons.resistance_constant", "1", f"Constant part of the wagons' specific resistance "
     f"r_V (060-EA: 1.6 daN per 1000 daN, {_D})", 0.0, 0.1),
    ("wagons.resistance_quadratic", "s2/m2", f"Quadratic part of r_V, times V^2 (060-EA: "
     f"V_kmh^2 / 2700 daN per 1000 daN, {_D})", 0.0, 1e-3),
    ("wagons.rotating_mass_coefficient", "1", f"Rotating-mass coefficient gamma of the "
     f"wagons (060-EA: 0.135, {_D})", 0.0, 1.0),
    # traction controller
    ("traction.mode", "1", "Traction controller: 'off', 'force' (traction.force on every "
     "axle) or 'adhesion' (the largest force each axle can carry)", None, None, TRACTION_MODES),
    ("traction.force", "N", "Tractive force at the rail per axle in 'force' mode (060-EA: "
     f"F_a = 5405 daN at V = 0, {_D}, Table 2)", 0.0, 1e6),
    ("traction.ramp_time", "s", "Time over which every axle's force rises linearly from 0 "
     "after traction.start_time; 0 = a step", 0.0, 1e4),
    ("traction.start_time", "s", "Time at which traction starts", 0.0, 1e6),
    ("traction.utilisation", "1", "Share u of the adhesion limit used in 'adhesion' mode",
     0.0, 1.0),
    ("traction.adhesion_law", "1", "Adhesion coefficient against speed used by the "
     "controller (fmus/common/adhesion.py)", None, None, ADHESION_LAWS),
    ("traction.adhesion_factor", "1", "Factor on the adhesion law (constant law: mu itself)",
     0.0, 2.0),
    ("traction.dynamic_reserve", "1", "Extra unloading k_d of an axle per unit of its force "
     "that the controller holds back, F = u mu Q / (1 + u mu k_d): the dynamic unloading "
     f"a step in force would add ({_D}'s -dQ_ld; `railcosim loadtransfer` computes it for "
     "a scenario); 0 = none", 0.0, 10.0),
    ("traction.distribution", "1", "'equal': every axle gets the force of the lightest axle "
     f"({_D}); 'individual': each axle its own", None, None, DISTRIBUTIONS),
    ("traction.max_force", "N", "Largest tractive force per axle the drive gives (060-EA: "
     "chosen, 90 kN, above every adhesion-limited force of Dumitru et al., Table 4's 7170 "
     "daN = 70.3 kN at mu_a = 0.486 included; coach: no motors)",
     0.0, 1e6),
)


def carbody_parameters(values: Mapping[str, Any]) -> tuple[Parameter, ...]:
    """All parameters of the car body, with defaults from the complete set ``values``."""
    specs = []
    for name, unit, description, low, high, *choices in _SPECS:
        if choices:
            specs.append(Parameter(name, values[name], unit, description,
                                   choices=choices[0]))
        else:
            specs.append(Parameter(name, float(values[name]), unit, description, low, high))
    missing = set(values) - {s.name for s in specs}
    if missing:
        raise KeyError(f"parameter set names unknown parameters {sorted(missing)}")
    return tuple(specs)
