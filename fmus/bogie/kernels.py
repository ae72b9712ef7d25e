"""The bogie's hot path as compiled kernels (issue 13): the wheel-rail contact of every wheel
and the accelerations of every coordinate in one call.

These are the equations of ``contact_forces`` (the module docstring there: geometry,
normal forces, creepages, creep laws, the forces on the wheelset) and of ``model`` (the
wheelset and frame equations of Mazilu 2009, eqs 1-11, with the primary suspension's linear
matrix, the gyroscopic, curve, car-body and motor terms), written once in the subset of
Python and numpy that numba compiles (``common.kernels.kernel``): plain floats, float and
integer arrays, tuples of arrays; the law and the profile are small integer codes.  With
numba absent or ``RAILCOSIM_NUMBA=0`` the same functions run interpreted.

The constants are packed once when the model is built into a few flat arrays (a numba call
costs about 60 ns per array argument to dispatch, and far more per tuple: the arguments
are kept few and flat), which :func:`contact_layout` and :func:`model_layout` slice into
their views inside the kernels (``WheelRailContact.kernel_arguments``,
``BogieModel._kernel_constants``):

* ``ci`` (int64): :data:`CI_FIELDS`; ``cr`` (float64): :data:`CR_FIELDS`, then ``side``
  (+1 left, -1 right per wheel), ``flange`` and ``tread`` (the nine fields of
  ``ContactData`` with ``contact.creep_factor`` folded into the Kalker coefficients; the
  tread's only used by the profiles of constant contact data), ``polach`` (kA, kS, mu0, A,
  B); ``tables``: (shifts, rows, slopes) of a tabulated profile (a one-node dummy for the
  others), ``contact.HERTZ_TABLE`` and ``contact.KALKER_TABLE``;
* ``mi``, ``mr``: the model's codes, input and state positions, matrices; ``work``: the
  contact's arguments and results and the running point, left there for ``outputs``.

Per wheel (ws1 L, ws1 R, ws2 L, ...) ``diag`` holds the rows :data:`DIAG_ROWS`.

The outputs (``BogieModel.outputs``, evaluated after every doStep of the FMU) are one call
too, :func:`bogie_outputs`: the rates, the diagnostics of the contact they just evaluated
(:func:`contact_diagnostics`, the rows :data:`RESULT_ROWS`), the sliding mean of Y/Q with
the present point as its newest sample (``criteria.sliding_mean_with`` on the buffer of
``criteria.SlidingMean``), the derailment flag, the traction rows (:func:`traction_rows`)
and the output vector by one gather; its own constants are ``oi`` (the gather, the spin
and x positions) and ``orr`` (:data:`OR_FIELDS`).  ``end_step`` reuses the Y/Q and the
position of the outputs at its point, or evaluates them and updates the sliding mean with
:func:`bogie_end_step`; :func:`bogie_forces` gives the wheel forces the track reads from the
rates alone (the monolithic right-hand side).
"""

from __future__ import annotations

import math

import numpy as np

from ..common.adhesion import curtius_kniffler
from ..common.contact import point_contact_data, table_interval
from ..common.creep import creep_force
from ..common.criteria import sliding_mean_with, sliding_update
from ..common.kernels import kernel
from ..common.units import GRAVITY

#: Fields of the integer contact constants ``ci``: the codes and switches, the number of
#: wheels and the sizes of the tables (nodes of the tabulated profile and its number of
#: value rows, nodes of the Hertz and of the Kalker table).
CI_FIELDS = ("law", "profile", "roll_rate_creepage", "contact_plane_projection",
             "lateral_force_load_transfer", "spin_moment", "has_drop", "n_wheels",
             "table_nodes", "table_rows", "hertz_nodes", "kalker_nodes")
#: Profile codes of ``ci[1]``.
PROFILE_CODES = {"conical": 0, "linearised": 1, "table": 2}
#: Fields of the float contact constants ``cr`` [SI].
CR_FIELDS = ("r0", "half_gauge", "v_min", "kappa", "sin_flange", "flange_clearance",
             "flange_radius", "flange_angle", "conicity", "tread_angle", "angle_slope",
             "shift_low", "shift_high", "tan_tread_angle", "drop_at_zero", "creep_factor")
N_CR = len(CR_FIELDS)
#: Rows of the wheel kinematics and of the rails of :func:`contact_wheels`
#: (``contact_forces.WHEEL_ROWS``, ``RAIL_ROWS``).
N_WHEEL_ROWS, N_RAIL_ROWS = 11, 5
#: Rows of the per-wheel diagnostics: tread and flange normal forces [N], the tread's
#: creepages xi_x, xi_y [1], spin [1/m] and rolling radius [m].
DIAG_ROWS = ("tread_normal", "flange_normal", "xi_x", "xi_y", "xi_sp", "rolling_radius")
#: Fields of the integer model constants ``mi``.
MI_FIELDS = ("n_wheelsets", "n_q", "carbody", "friction_law", "carbody_start",
             "frame_start", "drive_start")
#: Fields of the float model constants ``mr`` [SI].
MR_FIELDS = ("speed", "start_position", "gyro_per_speed", "frame_lateral_mass",
             "wheelset_mass", "axle_load", "friction", "adhesion_factor")
N_MI, N_MR = len(MI_FIELDS), len(MR_FIELDS)
#: Friction law codes of ``mi[3]`` (``contact.friction_law``).
FRICTION_CODES = {"constant": 0, "curtius-kniffler": 1}


@kernel
def friction(speed, law, mu, factor):
    """Friction coefficient [1] of the creep law at ``speed`` [m/s]: ``mu`` (law 0,
    constant) or ``factor`` times Curtius-Kniffler's adhesion (law 1; ``common.adhesion``)."""
    if law == 0:
        return mu
    return factor * curtius_kniffler(speed)


@kernel
def motion(t, u, mi, mr):
    """Running speed V [m/s], acceleration [m/s2] and track position of the bogie centre [m]
    at time ``t`` [s]: the constant speed, or the car body's inputs."""
    if mi[2]:
        c = mi[4]
        return u[c], u[c + 1], u[c + 2] + mr[1]
    return mr[0], 0.0, mr[1] + mr[0] * t


def pack(*arrays, dtype=float) -> np.ndarray:
    """One flat array of ``arrays`` (raveled, in order): the layouts below slice it."""
    return np.concatenate([np.ravel(np.asarray(a, dtype=dtype)) for a in arrays])


@kernel
def table_views(tables, o, rows, n):
    """One table packed in ``tables`` from position ``o``: its n abscissae, its values
    (rows, n) and the slopes of its segments (rows, n - 1), and the position after it."""
    x = tables[o:o + n]
    o += n
    values = tables[o:o + rows * n].reshape((rows, n))
    o += rows * n
    slopes = tables[o:o + rows * (n - 1)].reshape((rows, n - 1))
    return x, values, slopes, o + rows * (n - 1)


@kernel
def contact_layout(ci, cr, tables):
    """Views of the packed contact constants: (side, flange, tread, polach) from ``cr``
    after its :data:`CR_FIELDS`, and the ten table arrays from ``tables``: the tabulated
    profile's (shifts, values (rows, n), slopes (rows, n - 1)), ``contact.HERTZ_TABLE``
    and ``contact.KALKER_TABLE`` (``WheelRailContact.kernel_arguments`` packs them)."""
    nwh, nt, rows, nh, nk = ci[7], ci[8], ci[9], ci[10], ci[11]
    o = N_CR
    side = cr[o:o + nwh]
    o += nwh
    flange = cr[o:o + 9]
    tread = cr[o + 9:o + 18]
    polach = cr[o + 18:o + 23]
    tab_x, tab_f, tab_s, o = table_views(tables, 0, rows, nt)
    hx, hf, hs, o = table_views(tables, o, 3, nh)
    kx, kf, ks, o = table_views(tables, o, 4, nk)
    scales = tables[o:o + 6].reshape((3, 2))
    return side, flange, tread, polach, (tab_x, tab_f, tab_s, hx, hf, hs, kx, kf, ks, scales)


@kernel
def model_layout(mi, mr, work):
    """Views of the packed model constants and work array (``BogieModel._kernel_constants``
    packs them): index = (iwheels (11, n_wheels): x positions of the contact kinematics;
    rail (5, n_wheels), curvature, cant (n_w), drive per wheel: u positions; ws_lat,
    ws_roll, ws_yaw: x positions) from ``mi`` after :data:`MI_FIELDS`; arrays =
    (equilibrium, mass, linear (n_q, 2 n_q), motor (n_q, n_w), inertial, x_axles) from
    ``mr`` after :data:`MR_FIELDS`; work = (wheels (11, n_wheels), rails (5, n_wheels),
    curvature per wheel, forces (5, n_wheels), spin torques, diag (len(DIAG_ROWS),
    n_wheels), (speed, position, friction))."""
    nw, nq = mi[0], mi[1]
    nwh = 2 * nw
    o = N_MI
    iwheels = mi[o:o + N_WHEEL_ROWS * nwh].reshape((N_WHEEL_ROWS, nwh))
    o += N_WHEEL_ROWS * nwh
    irail = mi[o:o + N_RAIL_ROWS * nwh].reshape((N_RAIL_ROWS, nwh))
    o += N_RAIL_ROWS * nwh
    icurv = mi[o:o + nw]
    icant = mi[o + nw:o + 2 * nw]
    idrive = mi[o + 2 * nw:o + 2 * nw + nwh]
    o += 2 * nw + nwh
    ws_lat = mi[o:o + nw]
    ws_roll = mi[o + nw:o + 2 * nw]
    ws_yaw = mi[o + 2 * nw:o + 3 * nw]
    o = N_MR
    equilibrium = mr[o:o + 2 * nq]
    o += 2 * nq
    mass = mr[o:o + nq]
    o += nq
    linear = mr[o:o + 2 * nq * nq].reshape((nq, 2 * nq))
    o += 2 * nq * nq
    motor = mr[o:o + nq * nw].reshape((nq, nw))
    o += nq * nw
    inertial = mr[o:o + nq]
    x_axles = mr[o + nq:o + nq + nw]
    o = 0
    wheels = work[o:o + N_WHEEL_ROWS * nwh].reshape((N_WHEEL_ROWS, nwh))
    o += N_WHEEL_ROWS * nwh
    rails = work[o:o + N_RAIL_ROWS * nwh].reshape((N_RAIL_ROWS, nwh))
    o += N_RAIL_ROWS * nwh
    k_wheel = work[o:o + nwh]
    o += nwh
    forces = work[o:o + 5 * nwh].reshape((5, nwh))
    o += 5 * nwh
    spin_torque = work[o:o + nwh]
    o += nwh
    diag = work[o:o + len(DIAG_ROWS) * nwh].reshape((len(DIAG_ROWS), nwh))
    o += len(DIAG_ROWS) * nwh
    point = work[o:o + 3]
    return ((iwheels, irail, icurv, icant, idrive, ws_lat, ws_roll, ws_yaw),
            (equilibrium, mass, linear, motor, inertial, x_axles),
            (wheels, rails, k_wheel, forces, spin_torque, diag, point))


def work_size(n_wheels: int) -> int:
    """Length of the work array of :func:`model_layout` for ``n_wheels`` wheels."""
    return (N_WHEEL_ROWS + N_RAIL_ROWS + 1 + 5 + 1 + len(DIAG_ROWS)) * n_wheels + 3


@kernel
def _tread(shift, ci, cr, tread, tables):
    """Rolling radius [m], contact angle [rad], contact drop [m] and the nine contact data
    (creep factor folded in) of the tread at ``shift`` [m] (``common.contact`` profiles)."""
    profile = ci[1]
    r0 = cr[0]
    if profile == 0:                                  # cone
        drop = cr[8] * shift
        return (r0 + drop, cr[9], drop, tread[0], tread[1], tread[2], tread[3], tread[4],
                tread[5], tread[6], tread[7], tread[8])
    if profile == 1:                                  # Wickens' linearisation
        u = min(max(shift, cr[11]), cr[12])
        k = cr[10]
        d0 = cr[9]
        if k == 0.0:
            angle = d0
            drop = cr[13] * u
        else:
            half = 0.5 * k * u
            angle = d0 + k * u
            drop = -np.log1p(-2.0 * np.sin(d0 + half) * np.sin(half) / math.cos(d0)) / k
        return (r0 + cr[8] * u, angle, drop, tread[0], tread[1], tread[2], tread[3],
                tread[4], tread[5], tread[6], tread[7], tread[8])
    xp, fp, slope = tables[0], tables[1], tables[2]   # tabulated contact functions
    i, x = table_interval(xp, shift)
    dx = x - xp[i]
    radius = fp[0, i] + slope[0, i] * dx
    angle = fp[1, i] + slope[1, i] * dx
    wheel_curv = fp[2, i] + slope[2, i] * dx
    rail_curv = fp[3, i] + slope[3, i] * dx
    if ci[6]:
        drop = fp[4, i] + slope[4, i] * dx - cr[14]
    else:
        drop = radius - r0
    A = 0.5 * np.cos(angle) / radius
    B = 0.5 * (wheel_curv + rail_curv)
    d = point_contact_data(A, B, (tables[3], tables[4], tables[5]),
                           (tables[6], tables[7], tables[8], tables[9]))
    f = cr[15]                                         # contact.creep_factor
    return (radius, angle, drop, d[0], d[1], d[2], d[3], d[4], f * d[5], f * d[6],
            f * d[7], f * d[8])


@kernel
def contact_wheels(wheels, rails, speed, curvature, mu, ci, cr, tables, forces, spin_torque,
                   diag):
    """Forces of every wheel on its wheelset, ``forces`` (5, n_wheels): x, y, z [N], roll,
    yaw [N.m], and its ``spin_torque`` [N.m] about the axle, filled in place; ``diag``
    (len(DIAG_ROWS), n_wheels) too.

    ``wheels`` (11, n_wheels) has the rows ``contact_forces.WHEEL_ROWS``, ``rails``
    (5, n_wheels) the rows ``RAIL_ROWS``; ``speed`` [m/s] the running speed V;
    ``curvature`` [1/m] the design curvature at each wheel; ``mu`` [1] the friction
    coefficient; ``ci``, ``cr``, ``tables`` the packed constants (:func:`contact_layout`).
    Both contact points of a wheel, tread (0) and flange (1), as ``contact_forces``
    describes them."""
    side, flange, tread, polach, tabs = contact_layout(ci, cr, tables)
    law, roll_rate, projection = ci[0], ci[2], ci[3]
    transfer, spin_moment = ci[4], ci[5]
    r0, e, v_min, kappa = cr[0], cr[1], cr[2], cr[3]
    sin_flange, clearance, r_flange, a_flange = cr[4], cr[5], cr[6], cr[7]
    v_ref = max(abs(speed), v_min)
    omega0 = speed / r0
    for w in range(side.shape[0]):
        s = side[w]
        se = s * e
        y, z, roll, yaw = wheels[1, w], wheels[2, w], wheels[3, w], wheels[4, w]
        vx, vy, vz, vroll, vyaw = wheels[5, w], wheels[6, w], wheels[7, w], wheels[8, w], \
            wheels[9, w]
        omega = omega0 + wheels[10, w]
        rail_y, rail_z, rail_vy, rail_vz, rail_roll = rails[0, w], rails[1, w], rails[2, w], \
            rails[3, w], rails[4, w]
        shift = s * (y - rail_y)
        geo = _tread(shift, ci, cr, tread, tabs)
        r_t, drop = geo[0], geo[2]
        vx_base = speed + vx - se * vyaw
        k = curvature[w]
        if k != 0.0:
            track_yaw_rate = speed * k                     # V k
            vx_base = vx_base - se * track_yaw_rate         # V (1 - s e k)
            vyaw = vyaw + track_yaw_rate
        v_lat0 = vy - speed * yaw - rail_vy
        v_vert = vz + se * vroll - rail_vz
        sum_tx = 0.0
        sum_fy = 0.0
        sum_fz = 0.0
        sum_rx = 0.0
        sum_ry = 0.0
        spin_yaw0 = 0.0
        spin_yaw1 = 0.0
        approach_base = 0.0
        for p in range(2):
            if p == 0:
                radius, angle = r_t, geo[1]
                hc, f11r, f22r, f23r, f33r = geo[5], geo[8], geo[9], geo[10], geo[11]
                z_contact = z + se * roll - drop
                approach_base = rail_z - z_contact
            else:
                approach = (shift - clearance) * sin_flange
                if approach <= 0.0:
                    # a flange out of contact: zero normal force, zero creep coefficients,
                    # hence exactly zero forces (adding them changes no sum): skipped
                    diag[1, w] = 0.0
                    continue
                radius, angle = r_flange, a_flange
                hc, f11r, f22r, f23r, f33r = flange[2], flange[5], flange[6], flange[7], \
                    flange[8]
            d = angle + s * rail_roll
            cos_d, sin_d = np.cos(d), np.sin(d)
            s_sin_d = s * sin_d
            if p == 0:
                approach = approach_base * cos_d
            pen = max(approach, 0.0)
            normal = hc * pen * np.sqrt(pen)
            xi_x = (vx_base - radius * omega) / v_ref
            v_lat = v_lat0
            if roll_rate:
                v_lat = v_lat + radius * vroll
            if projection:
                xi_y = (v_lat * cos_d + v_vert * s_sin_d) / v_ref
            else:
                xi_y = v_lat / v_ref
            xi_sp = (vyaw * cos_d - omega * s_sin_d) / v_ref
            sc = np.cbrt(max(normal, 0.0) / 1.0)      # ContactData.creep_coefficients
            s2 = sc * sc
            f11, f22, f23, f33 = f11r * s2, f22r * s2, f23r * s2 * sc, f33r * s2 * s2
            tx, ty = creep_force(law, f11, f22, f23, xi_x, xi_y, xi_sp, normal, mu, v_ref,
                                 kappa, polach)
            fy = ty * cos_d - normal * s_sin_d
            fz = normal * cos_d + ty * s_sin_d
            if spin_moment:
                # Kalker's spin moment, scaled by the saturation (contact_forces)
                linear = np.hypot(f11 * xi_x, f22 * xi_y + f23 * xi_sp)
                saturated = np.hypot(tx, ty)
                ratio = saturated / linear if linear > 0.0 else 1.0
                spin_yaw = ratio * (f23 * xi_y - f33 * xi_sp) * cos_d
                if p == 0:
                    spin_yaw0 = spin_yaw
                else:
                    spin_yaw1 = spin_yaw
            if p == 0:
                sum_tx, sum_fy, sum_fz = tx, fy, fz
                sum_rx, sum_ry = radius * tx, radius * fy
                diag[0, w] = normal
                diag[2, w] = xi_x
                diag[3, w] = xi_y
                diag[4, w] = xi_sp
                diag[5, w] = r_t
            else:
                sum_tx, sum_fy, sum_fz = sum_tx + tx, sum_fy + fy, sum_fz + fz
                sum_rx, sum_ry = sum_rx + radius * tx, sum_ry + radius * fy
                diag[1, w] = normal
        spin_torque[w] = -sum_rx
        forces[0, w] = sum_tx
        forces[1, w] = sum_fy
        forces[2, w] = sum_fz
        moment = se * sum_fz
        if transfer:
            moment = moment + sum_ry
        forces[3, w] = moment
        yaw_moment = -se * sum_tx
        if spin_moment:
            yaw_moment = yaw_moment + spin_yaw0 + spin_yaw1
        forces[4, w] = yaw_moment


@kernel
def bogie_rates(t, x, u, mi, mr, ci, cr, tables, work):
    """Time derivative [velocities, accelerations] of the bogie's state ``x`` at time ``t``
    [s] with inputs ``u``: every term of ``model.BogieModel`` in one call.

    ``mi``, ``mr`` are the packed model constants, ``ci``, ``cr``, ``tables`` the contact's
    and ``work`` the work array (:func:`model_layout`): the contact's arguments and results
    (wheels, rails, curvature per wheel, forces, spin torques, diag of
    :func:`contact_wheels`) and (speed [m/s], position [m], friction [1]) are left there."""
    index, arrays, scratch = model_layout(mi, mr, work)
    iwheels, irail, icurv, icant, idrive, ws_lat, ws_roll, ws_yaw = index
    equilibrium, mass, linear, motor, inertial, x_axles = arrays
    wheels, rails, k_wheel, forces, spin_torque, diag, point = scratch
    nw, nq, carbody = mi[0], mi[1], mi[2]
    frame_start, drive_start = mi[5], mi[6]
    nwh = 2 * nw
    speed, accel, position = motion(t, u, mi, mr)
    mu = friction(speed, mi[3], mr[6], mr[7])
    point[0], point[1], point[2] = speed, position, mu
    for r in range(iwheels.shape[0]):
        for w in range(nwh):
            wheels[r, w] = x[iwheels[r, w]]
    for r in range(irail.shape[0]):
        for w in range(nwh):
            rails[r, w] = u[irail[r, w]]
    curved = False
    for i in range(nw):
        if u[icurv[i]] != 0.0 or u[icant[i]] != 0.0:
            curved = True
    for w in range(nwh):
        k_wheel[w] = u[icurv[w // 2]] if curved else 0.0
    contact_wheels(wheels, rails, speed, k_wheel, mu, ci, cr, tables, forces, spin_torque,
                   diag)
    # generalised forces: frame loads; per wheelset the sum over its two wheels of x, y, z,
    # roll, yaw minus the static load; the wheels' spin torques and drives
    gen = np.empty(nq)
    for d in range(6):
        gen[d] = u[frame_start + d]
    for i in range(nw):
        for d in range(5):
            total = forces[d, 2 * i] + forces[d, 2 * i + 1]
            gen[6 + 5 * i + d] = total - mr[5] if d == 2 else total
    spin0 = 6 + 5 * nw
    for w in range(nwh):
        gen[spin0 + w] = spin_torque[w] + u[idrive[w]] / 2.0
    driven = False
    for i in range(nw):
        if u[drive_start + i] != 0.0:
            driven = True
    if driven:
        for r in range(nq):
            total = 0.0
            for i in range(nw):
                total += motor[r, i] * u[drive_start + i]
            gen[r] += total
    gyro = mr[2] * speed
    if carbody and accel != 0.0:
        for r in range(nq):
            gen[r] += inertial[r] * accel
    q = np.empty(2 * nq)
    for r in range(2 * nq):
        q[r] = x[r] - equilibrium[r]
    if curved:
        a_sum = 0.0
        for i in range(nw):
            kappa, cant = u[icurv[i]], u[icant[i]]
            q[ws_lat[i]] += 0.5 * kappa * x_axles[i] ** 2    # local track vs frame's
            q[ws_yaw[i]] += kappa * x_axles[i]
            a_nc = speed ** 2 * kappa * np.cos(cant) + GRAVITY * np.sin(cant)
            a_sum += a_nc
            gen[ws_lat[i]] -= mr[4] * a_nc
            gen[ws_roll[i]] += gyro * speed * kappa
        gen[1] -= mr[3] * (a_sum / nw)
    rates = np.empty(2 * nq)
    for r in range(nq):
        total = 0.0
        for c in range(2 * nq):
            total += linear[r, c] * q[c]
        rates[r] = x[nq + r]
        rates[nq + r] = total + gen[r] / mass[r]
    if carbody:
        # gyroscopic coupling at the car body's speed (eqs 9, 11 of Mazilu 2009)
        for i in range(nw):
            roll, yaw = ws_roll[i], ws_yaw[i]
            rates[nq + roll] += gyro * x[nq + yaw] / mass[roll]
            rates[nq + yaw] -= gyro * x[nq + roll] / mass[yaw]
    return rates


@kernel
def bogie_derivatives(mi, mr, ci, cr, tables, work, x, u):
    """:func:`bogie_rates` in the form ``kernel(*arguments, x, u)`` of the models'
    ``derivatives_kernel`` (for a compiled integrator): the rates do not depend on the time
    (it only moves the position a bogie running alone leaves in ``work``, taken at t = 0)."""
    return bogie_rates(0.0, x, u, mi, mr, ci, cr, tables, work)


#: Rows of :func:`contact_evaluate`'s result per wheel: the five generalised forces on the
#: wheelset, the spin torque, then the fields of ``contact_forces.ContactResult`` after them.
RESULT_ROWS = ("force_x", "force_y", "force_z", "moment_roll", "moment_yaw", "spin_torque",
               "rail_force_lateral", "rail_force_vertical", "tread_normal", "flange_normal",
               "guiding", "vertical_load", "y_over_q", "nadal_ratio", "flange_contact",
               "xi_x", "xi_y", "xi_sp", "rolling_radius")
#: The row of Y/Q in :data:`RESULT_ROWS`.
Y_OVER_Q_ROW = RESULT_ROWS.index("y_over_q")
#: The head of the source vector of :func:`bogie_outputs`' gather: speed, position, the
#: derailment flag, the largest Nadal ratio, the friction coefficient; the result rows of
#: every wheel follow, then every wheel's sliding mean of Y/Q
#: (``interface.BogieInterface._output_gather``).
SOURCE_FIELDS = 5


@kernel
def contact_diagnostics(forces, spin_torque, diag, side, nadal, unloaded, out):
    """The rows :data:`RESULT_ROWS` of every wheel into ``out`` (len(RESULT_ROWS),
    n_wheels) from :func:`contact_wheels`' ``forces``, ``spin_torque`` and ``diag``: the
    generalised forces and spin torque, the rail forces (the opposite of the wheel's), the
    guiding force Y = -s F_y (outwards, ``side`` s = +1 left, -1 right), the vertical load
    Q, Y / max(Q, 1 N), Y/Q over the Nadal limit ``nadal``, the flange contact flag, the
    tread's creepages and rolling radius (``contact_forces.WheelRailContact.evaluate``).
    Returns True when a tread normal force is below ``unloaded`` [N] (a wheel unloaded)."""
    any_unloaded = False
    for w in range(out.shape[1]):
        for r in range(5):
            out[r, w] = forces[r, w]
        out[5, w] = spin_torque[w]
        if diag[0, w] < unloaded:
            any_unloaded = True
        fy, fz = forces[1, w], forces[2, w]
        out[6, w] = -fy
        out[7, w] = -fz
        out[8, w] = diag[0, w]
        out[9, w] = diag[1, w]
        guiding = -side[w] * fy
        out[10, w] = guiding
        out[11, w] = fz
        y_over_q = guiding / max(fz, 1.0)
        out[12, w] = y_over_q
        out[13, w] = y_over_q / nadal
        out[14, w] = 1.0 if diag[1, w] > 0.0 else 0.0
        for r in range(4):
            out[15 + r, w] = diag[2 + r, w]
    return any_unloaded


@kernel
def contact_evaluate(wheels, rails, speed, curvature, mu, ci, cr, tables, nadal, unloaded,
                     out):
    """:func:`contact_wheels` and :func:`contact_diagnostics` of every wheel into ``out``
    (len(RESULT_ROWS), n_wheels); True when a wheel is unloaded (its tread normal force
    below ``unloaded`` [N])."""
    nwh = out.shape[1]
    forces = np.empty((5, nwh))
    spin_torque = np.empty(nwh)
    diag = np.empty((len(DIAG_ROWS), nwh))
    contact_wheels(wheels, rails, speed, curvature, mu, ci, cr, tables, forces, spin_torque,
                   diag)
    return contact_diagnostics(forces, spin_torque, diag, cr[N_CR:N_CR + nwh], nadal,
                               unloaded, out)


@kernel
def traction_rows(x, n_q, spin_index, x_index, result, mu, r0, macro_creepage):
    """Per wheelset (columns) the rows of ``interface.AXLE_TRACTION_OUTPUTS``: tractive
    force [N] (both wheels' longitudinal force), slip velocity [m/s] (r0 times the mean spin
    rate of the two wheels minus the wheelset's forward speed), creepage [1] (minus the
    mean of the two treads' xi_x), adhesion used [1] (|tractive| / max(mu Q, 1 N), Q the
    two wheels' load), macro-slip flag [1]; from the state ``x``, the positions
    ``spin_index`` (per wheel) and ``x_index`` (per wheelset) of the spin angles and the
    wheelsets' x among the n_q positions, and :func:`contact_evaluate`'s ``result``."""
    nw = x_index.shape[0]
    rows = np.empty((5, nw))
    for i in range(nw):
        a, b = 2 * i, 2 * i + 1
        tractive = result[0, a] + result[0, b]
        spin_rate = (x[n_q + spin_index[a]] + x[n_q + spin_index[b]]) / 2.0
        creepage = -((result[15, a] + result[15, b]) / 2.0)
        load = result[11, a] + result[11, b]
        rows[0, i] = tractive
        rows[1, i] = r0 * spin_rate - x[n_q + x_index[i]]
        rows[2, i] = creepage
        rows[3, i] = abs(tractive) / max(mu * load, 1.0)
        rows[4, i] = 1.0 if abs(creepage) > macro_creepage else 0.0
    return rows


#: Fields of the float output constants ``orr`` of :func:`bogie_outputs` [SI].
OR_FIELDS = ("nadal", "unloaded", "r0", "macro_creepage", "mean_length")


@kernel
def bogie_outputs(t, x, u, mi, mr, ci, cr, tables, work, oi, orr, mean_s, mean_a, mean_v,
                  mean_first, mean_position, result, y, with_mean):
    """Every output of the bogie at (t [s], x, u) into ``y``, in one call; returns the
    rates [velocities, accelerations] of :func:`bogie_rates` (computed on the way).
    Without ``with_mean`` the sliding mean of Y/Q is not evaluated (its copy of the buffer
    is most of what the outputs cost beyond the rates): the means read 0, the largest Nadal
    ratio 0 and the derailment flag the unloaded wheel's alone, for a caller that reads
    none of those outputs (``BogieModel.selected_outputs``).

    The contact of :func:`bogie_rates` (left in ``work``) gives the diagnostics of every
    wheel (:func:`contact_diagnostics` into ``result``, (len(RESULT_ROWS), n_wheels), kept
    there for ``end_step``); the sliding mean of Y/Q (``criteria.sliding_mean_with``) has
    the buffer (``mean_s``, ``mean_a``, ``mean_v``, ``mean_first``) and the present Y/Q as
    its newest sample, at the track distance run: the newest sample's plus |position -
    ``mean_position``| (the position [m] of the newest sample; 0 before any); the
    derailment flag (a wheel unloaded, or a mean over the Nadal limit), the largest Nadal
    ratio of the means, the traction rows (:func:`traction_rows`).  ``oi`` (int64) holds
    the output gather (len(y)) into the source vector of ``interface.BogieInterface.
    output_gather`` (its docstring), then the spin positions per wheel and the wheelsets'
    x positions; ``orr`` the :data:`OR_FIELDS`."""
    rates = bogie_rates(t, x, u, mi, mr, ci, cr, tables, work)
    _, arrays, scratch = model_layout(mi, mr, work)
    equilibrium = arrays[0]
    forces, spin_torque, diag, point = scratch[3], scratch[4], scratch[5], scratch[6]
    nw, nq = mi[0], mi[1]
    nwh = 2 * nw
    speed, position, mu = point[0], point[1], point[2]
    nadal = orr[0]
    unloaded = contact_diagnostics(forces, spin_torque, diag, cr[N_CR:N_CR + nwh], nadal,
                                   orr[1], result)
    # the sliding mean of Y/Q with the present point as its newest sample (not accepted)
    mean = np.zeros(nwh)
    if with_mean:
        n = mean_s.shape[0]
        distance = mean_s[n - 1] + abs(position - mean_position) if n else 0.0
        sliding_mean_with(mean_s, mean_a, mean_v, mean_first, orr[4], distance,
                          result[Y_OVER_Q_ROW], mean)
    ratio = mean / nadal
    derailed = unloaded
    for w in range(nwh):
        if ratio[w] > 1.0:
            derailed = True
    n_out = y.shape[0]
    traction = traction_rows(x, nq, oi[n_out:n_out + nwh], oi[n_out + nwh:n_out + nwh + nw],
                             result, mu, orr[2], orr[3])
    # the source vector of the gather: head, result rows, means, q and v, accelerations,
    # traction rows
    n_rows = result.shape[0]
    source = np.empty(SOURCE_FIELDS + (n_rows + 1) * nwh + 3 * nq + traction.size)
    source[0] = speed
    source[1] = position
    source[2] = 1.0 if derailed else 0.0
    source[3] = np.max(ratio)
    source[4] = mu
    o = SOURCE_FIELDS
    for r in range(n_rows):
        for w in range(nwh):
            source[o] = result[r, w]
            o += 1
    for w in range(nwh):
        source[o] = mean[w]
        o += 1
    for r in range(2 * nq):        # q from the equilibrium (zero on the velocities) and v
        source[o] = x[r] - equilibrium[r]
        o += 1
    for r in range(nq):
        source[o] = rates[nq + r]
        o += 1
    for r in range(traction.shape[0]):
        for i in range(nw):
            source[o] = traction[r, i]
            o += 1
    for k in range(n_out):
        y[k] = source[oi[k]]
    return rates


#: Rows of :data:`RESULT_ROWS` that :func:`bogie_forces` gives without the diagnostics:
#: the generalised forces and moments, the spin torque and the rail forces.
FORCE_ROWS = 8


@kernel
def bogie_forces(t, x, u, mi, mr, ci, cr, tables, work, sources, y):
    """The outputs whose gather sources (``oi`` of :func:`bogie_outputs`) are ``sources``
    into ``y``, where each is the speed (0), the position (1), the friction (4) or one of
    the first
    :data:`FORCE_ROWS` result rows of a wheel (the wheel forces and moments, the spin
    torque, the rail forces: the track's inputs), from :func:`bogie_rates` alone, without
    the diagnostics, the sliding mean and the traction rows: the same numbers as
    :func:`bogie_outputs`.  Returns the rates."""
    rates = bogie_rates(t, x, u, mi, mr, ci, cr, tables, work)
    _, _, scratch = model_layout(mi, mr, work)
    forces, spin_torque, point = scratch[3], scratch[4], scratch[6]
    nwh = 2 * mi[0]
    for k in range(sources.shape[0]):
        src = sources[k]
        if src < SOURCE_FIELDS:     # the speed, the position (2 and 3 are never asked)
            y[k] = point[2] if src == 4 else point[src]
            continue
        r, w = (src - SOURCE_FIELDS) // nwh, (src - SOURCE_FIELDS) % nwh
        if r < 5:
            y[k] = forces[r, w]
        elif r == 5:
            y[k] = spin_torque[w]
        elif r == 6:
            y[k] = -forces[1, w]
        else:
            y[k] = -forces[2, w]
    return rates


@kernel
def bogie_end_step(t, x, u, mi, mr, ci, cr, tables, work, out, s, a, v, s_first, length,
                   newest_position):
    """``BogieModel.end_step`` at a point the outputs were not evaluated at, in one call:
    every wheel's Y/Q into ``out`` (:func:`bogie_y_over_q`), the track distance run there
    (that of the sliding mean's newest sample plus |position - ``newest_position``| [m];
    0 for the first sample, ``s`` empty) and the sliding mean's
    buffer (s, a, v, s_first) after that sample (``criteria.sliding_update``, averaging
    ``length`` [m]).  Returns (the bogie centre's track position [m], s, a, v, s_first)."""
    position = bogie_y_over_q(t, x, u, mi, mr, ci, cr, tables, work, out)
    n = s.shape[0]
    distance = s[n - 1] + abs(position - newest_position) if n else 0.0
    s2, a2, v2, first = sliding_update(s, a, v, s_first, length, distance, out)
    return position, s2, a2, v2, first


@kernel
def bogie_y_over_q(t, x, u, mi, mr, ci, cr, tables, work, out):
    """Every wheel's Y/Q at (t [s], x, u) into ``out`` (n_wheels): :func:`bogie_rates`,
    then the guiding force over the vertical load as :func:`contact_diagnostics` computes
    it; returns the track position [m] of the bogie centre (``end_step`` at a point the
    outputs were not evaluated at)."""
    bogie_rates(t, x, u, mi, mr, ci, cr, tables, work)
    _, _, scratch = model_layout(mi, mr, work)
    forces, point = scratch[3], scratch[6]
    side = cr[N_CR:N_CR + out.shape[0]]
    for w in range(out.shape[0]):
        guiding = -side[w] * forces[1, w]
        out[w] = guiding / max(forces[2, w], 1.0)
    return point[1]
