"""Parameters of the bogie model and the named parameter sets of real bogies.

A bogie is a frame (6 DOF) on ``n_wheelsets`` wheelsets, each on primary springs and
dampers at its two axle boxes.  The number of wheelsets is a build-time choice (a class
attribute of the model variant); everything else is a parameter.  Defaults are the Y32
passenger bogie of Mazilu 2009 (section 3); ``COCO_060EA`` holds the three-axle bogie of
the Co-Co locomotive 060-EA of Dumitru et al.

Stiffness and damping values are per wheelset (both axle boxes together), as Mazilu 2009
writes them in eqs 1-11 (e.g. k_psi_x = k_x b^2 with k_x the longitudinal stiffness of
one wheelset's guidance).
"""

from __future__ import annotations

import math

from ..common.creep import CREEP_LAWS
from ..common.criteria import MEAN_LENGTH
from ..common.flange_data import flange_data
from ..common.model import Parameter

_DEG = math.pi / 180.0
#: Flange data of the Y32 defaults: S1002 on UIC 60 1:40 at gauge 1435 mm (read at import)
_FLANGE = flange_data()


def bogie_parameters(n_wheelsets: int, positions: tuple[float, ...]) -> tuple[Parameter, ...]:
    """All parameters of a bogie with ``n_wheelsets`` wheelsets (Y32 defaults)."""
    p = [
        Parameter("speed", 66.22, "m/s", "Running speed V (constant while the bogie runs alone)",
                  low=0.5, high=150.0),
        Parameter("speed.source", "parameter", "1",
                  "Where the running speed comes from: 'parameter' (constant, the parameter "
                  "speed: a bogie running alone) or 'carbody' (the inputs carbody.speed, "
                  "carbody.acceleration and carbody.position of a car body FMU that integrates "
                  "the train's motion; the bogie's coordinates are then measured in the frame "
                  "moving with the car body, whose acceleration puts inertial forces on every "
                  "body of the bogie)", choices=("parameter", "carbody")),
        Parameter("start_position", 0.0, "m",
                  "Track position of the bogie centre at t = 0; with speed.source = 'carbody' "
                  "the offset of the bogie centre ahead of the car body's reference point "
                  "(its position is carbody.position + start_position)",
                  low=-1e6, high=1e6),
        Parameter("initial.lateral", 0.0, "m",
                  "Lateral displacement of the frame and every wheelset at t = 0, at rest (a "
                  "large-amplitude start for limit-cycle studies; 0 = centred)",
                  low=-0.02, high=0.02),
        # frame (Mazilu 2009: suspended mass of the bogie, centre of mass at axle level)
        Parameter("frame.mass", 3680.0, "kg", "Frame mass m", low=1.0, high=1e6),
        Parameter("frame.roll_inertia", 3680.0, "kg.m2", "Frame roll inertia I_x", low=1e-3,
                  high=1e7),
        Parameter("frame.pitch_inertia", 1200.0, "kg.m2", "Frame pitch inertia I_y", low=1e-3,
                  high=1e7),
        Parameter("frame.yaw_inertia", 3800.0, "kg.m2", "Frame yaw inertia I_z", low=1e-3,
                  high=1e7),
        # primary suspension, per wheelset
        Parameter("primary.stiffness_x", 40e6, "N/m",
                  "Longitudinal primary stiffness k_x per wheelset", low=0.0, high=1e10),
        Parameter("primary.stiffness_y", 6e6, "N/m", "Lateral primary stiffness k_y per wheelset",
                  low=0.0, high=1e10),
        Parameter("primary.stiffness_z", 1.25e6, "N/m",
                  "Vertical primary stiffness k_z per wheelset", low=0.0, high=1e10),
        Parameter("primary.damping_x", 27e3, "N.s/m",
                  "Longitudinal primary damping c_x per wheelset", low=0.0, high=1e9),
        Parameter("primary.damping_y", 10.5e3, "N.s/m", "Lateral primary damping c_y per wheelset",
                  low=0.0, high=1e9),
        Parameter("primary.damping_z", 8.4e3, "N.s/m", "Vertical primary damping c_z per wheelset",
                  low=0.0, high=1e9),
        Parameter("primary.half_spacing", 1.0, "m",
                  "Half the lateral distance b between the axle boxes (2b = 2 m)", low=0.1,
                  high=2.0),
        # wheelsets
        Parameter("wheelset.mass", 1310.0, "kg", "Wheelset mass m_0", low=1.0, high=1e5),
        Parameter("wheelset.roll_yaw_inertia", 740.0, "kg.m2",
                  "Wheelset roll and yaw inertia (Mazilu 2009 I_0; see docs for the reading)",
                  low=1e-3, high=1e5),
        Parameter("wheelset.spin_inertia", 210.0, "kg.m2",
                  "Spin inertia of the whole wheelset about its axle (Mazilu 2009 I_0e), shared "
                  "equally by the two wheels", low=1e-3, high=1e5),
        Parameter("axle.torsional_stiffness", 5.5e6, "N.m/rad",
                  "Torsional stiffness between the two wheels: a solid axle "
                  "(GJ/L of a 0.18 m, 1.5 m steel axle); 0 for independently rotating wheels",
                  low=0.0, high=1e10),
        Parameter("axle.torsional_damping", 0.0, "N.m.s/rad",
                  "Torsional damping between the two wheels (the controlled-creep damper "
                  "C_phi of Messouci when the stiffness is 0)", low=0.0, high=1e9),
        Parameter("static.axle_load", 110e3, "N",
                  "Static vertical load 2Q of each wheelset on the rails (dead load carried by "
                  "the frame plus the wheelset's weight)", low=1.0, high=1e7),
        # wheel-rail contact
        Parameter("contact.half_gauge", 0.75, "m",
                  "Half the lateral distance e between the nominal contact points", low=0.3,
                  high=1.5),
        Parameter("contact.rolling_radius", 0.445, "m", "Nominal rolling radius r_0", low=0.1,
                  high=1.5),
        Parameter("contact.profile", "conical", "1",
                  "Wheel-rail geometry: 'conical' (equivalent-conicity tread and a flange), "
                  "'linearised' (Wickens' linearisation: conicity contact.conicity, centred "
                  "contact angle contact.contact_angle, rail radius contact.rail_profile_radius, "
                  "the wheel radius from them; the cone when tan(contact_angle) = conicity) or "
                  "'table' (contact functions from contact.profile_file)",
                  choices=("conical", "linearised", "table")),
        Parameter("contact.profile_file", "", "1",
                  "CSV of tabulated contact functions (used when contact.profile = 'table')"),
        Parameter("contact.conicity", 0.124, "1",
                  "Equivalent conicity gamma_e of the tread (Mazilu 2009: 0.124)", low=0.0,
                  high=1.0),
        # flange: read off the rigid contact of S1002 on UIC 60 1:40 at gauge 1435 mm
        # (common.flange_data, profiles/s1002_uic60_1435_flange.csv)
        Parameter("contact.flange_clearance", _FLANGE.clearance, "m",
                  "Lateral shift of a wheelset from the track centre at which its flange "
                  "touches the rail: where the contact of S1002 on UIC 60 1:40, gauge 1435 "
                  "mm, jumps to the flange (6.61 mm; common.flange_data)", low=1e-4,
                  high=0.05),
        Parameter("contact.flange_angle", _FLANGE.angle, "rad",
                  "Flange contact angle delta_f at that first flange contact of S1002 on UIC "
                  "60 (69.6 deg; the steepest S1002 flank is 70.0 deg; common.flange_data)",
                  low=45.0 * _DEG, high=85.0 * _DEG),
        Parameter("contact.flange_radius_offset", _FLANGE.radius_offset, "m",
                  "Rolling radius at the flange contact minus the centred rolling radius: "
                  "the flange's longitudinal creepage is -offset / r0 (S1002 on UIC 60: 12.0 "
                  "mm, -2.7 %; common.flange_data)", low=0.0, high=0.099),
        Parameter("contact.flange_wheel_transverse_radius", _FLANGE.wheel_transverse_radius,
                  "m", "Wheel cross-section radius at the flange contact, convex positive: "
                  "the S1002 flange root arc, concave, -20.5 mm (common.flange_data)",
                  low=-10.0, high=10.0, nonzero=True),
        Parameter("contact.flange_rail_transverse_radius", _FLANGE.rail_transverse_radius,
                  "m", "Rail cross-section radius at the flange contact, convex positive: the "
                  "UIC 60 gauge corner, 13 mm (common.flange_data)", low=1e-3, high=1.0),
        Parameter("contact.friction", 0.36, "1",
                  "Wheel-rail friction coefficient mu of the creep law when contact.friction_law "
                  "= 'constant'; always the friction of the Nadal limit of the derailment "
                  "indicator", low=0.0, high=1.0),
        Parameter("contact.friction_law", "constant", "1",
                  "Friction coefficient of the creep law: 'constant' (contact.friction) or "
                  "'curtius-kniffler' (contact.adhesion_factor x (0.161 + 7.5/(V_kmh + 44)), "
                  "Dumitru et al. section 4: the adhesion of a driven axle)",
                  choices=("constant", "curtius-kniffler")),
        Parameter("contact.adhesion_factor", 1.0, "1",
                  "Factor on the Curtius-Kniffler adhesion (mu_a(0) / 0.3315; Dumitru et al. "
                  "Table 4 varies mu_a(0) from 0.34 to 0.486)", low=0.0, high=3.0),
        Parameter("contact.creep_reference_speed", 0.1, "m/s",
                  "Smallest speed the creepages are divided by: they stay finite at "
                  "standstill, where the creep force becomes a viscous slip resistance "
                  "(f11 / this speed) up to the friction limit", low=1e-3, high=10.0),
        Parameter("slip.macro_creepage", 0.02, "1",
                  "Mean longitudinal creepage of an axle's two treads above which the axle "
                  "reports macro-slip (the creep force is saturated: the wheelset spins or "
                  "slides)", low=1e-4, high=1.0),
        Parameter("motor.nose_arm", 0.438, "m",
                  "Distance e from the axle to the nose of a nose-suspended traction motor "
                  "(Dumitru et al.: e = 0.438 m, lambda0 = r0/e = 1.427)", low=0.05, high=3.0),
        Parameter("contact.creep_law", "mazilu", "1",
                  "Creep law: 'mazilu-eq18' (Mazilu 2009 eq 18 exactly: one creepage "
                  "coefficient kappa, longitudinal and lateral creepage, no spin), "
                  "'kalker-eq18' (Kalker's f11, f22, f23 with spin, the resultant saturated by "
                  "eq 18's form; old name 'mazilu', the default), 'kalker-johnson-vermeulen' "
                  "(the same saturated by Johnson-Vermeulen, Bettaieb 2012; old name "
                  "'johnson-vermeulen') or 'polach' (Polach 2005, contact.polach_*)",
                  choices=CREEP_LAWS),
        Parameter("contact.creep_factor", 1.0, "1",
                  "Factor on the Kalker creep coefficients (1 = Kalker's theory)", low=0.01,
                  high=2.0),
        Parameter("frame.drawbar_stiffness", 0.0, "N/m",
                  "Longitudinal spring from the frame to a point running at the speed V (the "
                  "pull of a car body on a bogie running alone: it holds the speed against "
                  "the curving resistance); 0 = none", low=0.0, high=1e9),
        Parameter("frame.drawbar_damping", 0.0, "N.s/m",
                  "Longitudinal damper in parallel with frame.drawbar_stiffness", low=0.0,
                  high=1e9),
        Parameter("static.carried_lateral_share", 1.0, "1",
                  "Share of the dead load carried by the frame (everything above the wheelsets "
                  "that makes the static axle loads) that feels the uncompensated lateral "
                  "acceleration of a curve on the frame: 1 for a bogie running alone, 0 when a "
                  "car body FMU supplies those forces (then only the frame's own mass does)",
                  low=0.0, high=1.0),
        Parameter("derailment.y_over_q_length", MEAN_LENGTH, "m",
                  "Length of track over which Y/Q is averaged before the derailment indicator "
                  "compares it with the Nadal limit: the sliding mean over that length of "
                  "track, EN 14363 (2 m; a flange impact over much less track does not climb "
                  "the rail); 0 = instantaneous",
                  low=0.0, high=100.0),
        Parameter("derailment.unload_fraction", 0.01, "1",
                  "A wheel counts as unloaded when its tread normal force falls below this "
                  "fraction of the static wheel load", low=0.0, high=1.0),
        # linearised contact geometry (contact.profile = 'linearised')
        Parameter("contact.contact_angle", 0.025, "rad",
                  "Centred tread contact angle delta0 of the linearised geometry (Messouci: "
                  "gamma0 = 0.025; S1002 on UIC 60 at 1:40 about 0.024); tan(delta0) = "
                  "contact.conicity is the cone",
                  low=1e-4, high=0.5),
        Parameter("contact.rail_profile_radius", 0.3, "m",
                  "Rail head transverse radius R' at the tread contact of the linearised "
                  "geometry (UIC 60 crown 0.3 m; Messouci R' = 0.30 m); the wheel radius R "
                  "follows from conicity = tan(delta0) R / (R - R')", low=0.01, high=10.0),
        # the 3-D contact terms beyond Mazilu 2009 eqs 16-18 (true = included; switched off
        # one by one, they measure how each moves the critical speed: docs/validation.md)
        Parameter("contact.roll_rate_creepage", True, "1",
                  "Include the wheelset roll rate in the lateral creepage, (y' - V psi + r "
                  "phi') / V: the contact point, a rolling radius r below the axle, moves "
                  "laterally at r phi' (false: (y' - V psi) / V, the textbook linear "
                  "creepage)"),
        Parameter("contact.contact_plane_projection", True, "1",
                  "Take the lateral creepage in the contact plane, tilted by the contact "
                  "angle d: the lateral slip times cos d plus the vertical slip (z' + s e phi' "
                  "- z_rail') times s sin d (false: the lateral slip alone, in the track "
                  "plane)"),
        Parameter("contact.lateral_force_load_transfer", True, "1",
                  "Include the moment r Y of each wheel's lateral force Y about the axle (its "
                  "contact point a rolling radius r below it) in the wheelset's roll equation "
                  "(Mazilu 2009 eq 10): the lateral forces transfer load between the wheels "
                  "(false: the roll moment is s e Q alone)"),
        Parameter("contact.spin_moment", False, "1",
                  "Apply Kalker's spin creep moment M = f23 xi_y - f33 phi about each contact "
                  "normal, scaled by the saturation of the creep forces, to the wheelset's "
                  "yaw (its part about the axle, sin d, left out); with the Kalker laws only "
                  "(eq 18 and Polach have no spin). False: no spin moment, as in Mazilu 2009"),
        # creep laws
        Parameter("contact.creepage_coefficient", 0.0, "1",
                  "Creepage coefficient kappa of 'mazilu-eq18' (Mazilu 2009 eq 18, T = kappa v N "
                  "/ sqrt(1 + (kappa v / mu)^2)); 0 = from Kalker's theory at each contact, "
                  "kappa = (f11 + f22) / (2 N)", low=0.0, high=1e4),
        Parameter("contact.polach_k_a", 1.0, "1",
                  "Polach's kA, reduction of Kalker's coefficient in the area of adhesion "
                  "(Polach 2005, Table 1, dry rail: 1.0)", low=0.0, high=1.0),
        Parameter("contact.polach_k_s", 0.4, "1",
                  "Polach's kS, reduction in the area of slip, <= kA (Polach 2005, Table 1, "
                  "dry rail: 0.4)", low=0.0, high=1.0),
        Parameter("contact.polach_mu0", 0.55, "1",
                  "Polach's mu0, friction coefficient at zero slip velocity (Polach 2005, "
                  "Table 1, dry rail: 0.55); 0 = the creep law's friction (contact.friction "
                  "or contact.friction_law)", low=0.0, high=1.0),
        Parameter("contact.polach_friction_ratio", 0.4, "1",
                  "Polach's A = mu_inf / mu0, the friction at infinite slip velocity over mu0, "
                  "mu = mu0 ((1 - A) exp(-B w) + A) (Polach 2005, Table 1, dry rail: 0.4)",
                  low=0.0, high=1.0),
        Parameter("contact.polach_friction_decay", 0.6, "s/m",
                  "Polach's B, the rate of the exponential friction decrease with the slip "
                  "velocity w [m/s] (Polach 2005, Table 1, dry rail: 0.6 s/m)", low=0.0,
                  high=100.0),
    ]
    for i in range(1, n_wheelsets + 1):
        p.append(Parameter(f"axle{i}.x", positions[i - 1], "m",
                           f"Longitudinal position of wheelset {i} from the frame centre "
                           "(leading positive)", low=-10.0, high=10.0))
        p.append(Parameter(f"axle{i}.primary_stiffness_z_factor", 1.0, "1",
                           f"Factor on primary.stiffness_z for wheelset {i} (Dumitru et al.: "
                           "c_a2 = 134e4 against c_a1 = c_a3 = 228e4 N/m)", low=0.0, high=100.0))
        p.append(Parameter(f"axle{i}.torsional_damping_factor", 1.0, "1",
                           f"Factor on axle.torsional_damping for wheelset {i} (Messouci, "
                           "Fig. 3: C_phi1 on the leading wheelset, C_phi2 = 0 on the "
                           "trailing one)", low=0.0, high=1e6))
        p.append(Parameter(f"axle{i}.motor_side", 0, "1",
                           f"Traction motor of wheelset {i}: +1 nose-suspended with its nose "
                           "ahead of the axle, -1 behind it (the nose pushes the frame with "
                           "s T/e and the axle with -s T/e for a drive torque T, Dumitru et al. "
                           "eq 5's lambda0 F0), 0 frame-mounted (the frame takes the reaction "
                           "torque -T)", low=-1, high=1))
    return tuple(p)


#: Y32 of Mazilu 2009: the defaults of ``bogie_parameters`` with 2a = 2.56 m.
Y32_POSITIONS = (1.28, -1.28)

#: Co-Co 060-EA bogie of Dumitru et al. (section 4): bogie 1 of the locomotive.
#: Axle spacings a = 2.25 m (axle 1-2) and b = 2.1 m (axle 2-3), the pivot at the axle
#: centroid, c = (a - b)/3 = 0.05 m ahead of the middle axle (x = 2.20, -0.05, -2.15 m);
#: r0 = 0.625 m; static axle load m_L g / 6 (the paper's 21 000 "daN" read as kgf);
#: primary vertical c_a1 = c_a3 = 228e4, c_a2 = 134e4 N/m; nose-suspended motors
#: (lambda0 = r0/e = 1.427), every nose ahead of its axle (the arrangement that gives
#: Table 1's pattern, docs/dumitru_traction.md).  Bogie 2 is the mirror image
#: (axle{1,2,3}.x = 2.15, 0.05, -2.20, motor_side -1), set in the scenario.  m_b = 24.5 t
#: per bogie: three 2.8 t wheelsets and 16.1 t of frame with the motors' sprung share.
#: The inertias the paper does not give are typical of a three-axle bogie; the adhesion
#: follows Curtius-Kniffler.
COCO_060EA_POSITIONS = (2.20, -0.05, -2.15)
COCO_060EA = {
    "contact.rolling_radius": 0.625,
    "static.axle_load": 126e3 * 9.80665 / 6.0,
    "frame.mass": 16.1e3,
    "frame.roll_inertia": 12.0e3,
    "frame.pitch_inertia": 30.0e3,
    "frame.yaw_inertia": 35.0e3,
    "wheelset.mass": 2.8e3,
    "wheelset.roll_yaw_inertia": 1.5e3,
    "wheelset.spin_inertia": 300.0,
    "primary.stiffness_z": 2.28e6,
    "primary.half_spacing": 1.05,
    "axle2.primary_stiffness_z_factor": 134.0 / 228.0,
    "axle1.motor_side": 1,
    "axle2.motor_side": 1,
    "axle3.motor_side": 1,
    "contact.friction_law": "curtius-kniffler",
    # the tangential contact is a stiff viscous slip resistance f11 / v below this speed: at
    # 2 m/s its time constant (2 x 10^-5 s per m/s for the wheel spin) keeps the FMU's RK4 at
    # 1e-4 s stable from standstill (docs/bogie.md, "Traction")
    "contact.creep_reference_speed": 2.0,
}
