"""Secondary suspension and traction rods between the car body and its two bogies.

Coordinates (``docs/interfaces.md`` §1, small rotations, from the static equilibrium):
body q_b = [x, y, z, roll, pitch, yaw] about its centre of gravity (0, 0, h_c); frame B
q_B = [x, y, z, roll, pitch, yaw] about its centre of gravity (x_B, 0, h_f), x_1 = +l,
x_2 = -l.  The body's x is zero by definition (the train reference moves with the body),
so it appears only as a row: the longitudinal force on the body.

A point r (from a body's reference point) moves by u = t + theta x r; a force F at r gives
the moment r x F.  Every element is linear in the coordinates of its two ends,

    d = G q,        q = [q_b, q_1, q_2]  (18),

so the whole suspension is K = sum G^T k G and C = sum G^T c G, assembled once, and the
generalised forces (forces at the centres of gravity and moments about them) are
Q = -(K q + C v).  The elements of bogie B:

* four spring points at (x_B +/- a_s, +/- b_s, h_s), each with a quarter of the bogie's
  ``secondary.stiffness_x/_y/_z`` and ``damping_x/_y/_z`` in x, y and z (a_s = 0 puts them
  in one transverse line through the pivot: Dumitru et al. lump c_c there);
* the anti-yaw spring and damper on yaw_body - yaw_B (Messouci's 2 K_0 b_0^2);
* two traction rods (Dumitru et al.'s drawbars), the front one from the body pin
  (x_B + d/2, 0, h) to the frame pin (x_B + d_1/2, 0, h_1), the rear one from
  (x_B - d/2, 0, h) to (x_B - d_1/2, 0, h_1), each a spring and damper on the projection of
  the relative pin displacement on the line of its pins.  Both lines cross the pivot's
  vertical at the virtual traction point z_v = h_1 - (d_1/2)(h - h_1)/((d - d_1)/2): body
  and bogie exchange the rods' resultant through that point, whatever its split.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

DOF = ("x", "y", "z", "roll", "pitch", "yaw")
N_DOF = len(DOF)
#: columns of q: body, frame 1, frame 2
N_Q = 3 * N_DOF


def point_jacobians(points: np.ndarray) -> np.ndarray:
    """d u / d q_rigid of points r (shape (n, 3), from the body's reference point): shape
    (n, 3, 6), u = t + theta x r with theta = (roll, pitch, yaw)."""
    r = np.atleast_2d(np.asarray(points, dtype=float))
    jac = np.zeros((len(r), 3, N_DOF))
    x, y, z = r[:, 0], r[:, 1], r[:, 2]
    jac[:, 0, 0] = jac[:, 1, 1] = jac[:, 2, 2] = 1.0
    jac[:, 0, 4], jac[:, 0, 5] = z, -y          # u_x = t_x + pitch z - yaw y
    jac[:, 1, 3], jac[:, 1, 5] = -z, x          # u_y = t_y - roll z + yaw x
    jac[:, 2, 3], jac[:, 2, 4] = y, -x          # u_z = t_z + roll y - pitch x
    return jac


def virtual_traction_height(params: Mapping[str, Any]) -> float:
    """z_v [m]: height above the rail where the lines of a bogie's two rods cross the
    vertical through its pivot (0.3116 m for the 060-EA, Dumitru et al., section 4)."""
    h, h1 = params["traction_rod.body_height"], params["traction_rod.bogie_height"]
    d, d1 = params["traction_rod.body_span"], params["traction_rod.bogie_span"]
    return h1 - 0.5 * d1 * (h - h1) / (0.5 * (d - d1))


def rods_active(params: Mapping[str, Any]) -> bool:
    return params["traction_rod.stiffness"] > 0.0 or params["traction_rod.damping"] > 0.0


class SecondarySuspension:
    """Stiffness and damping matrices of the body-bogie connection.

    ``stiffness`` and ``damping`` (18 x 18, symmetric) act on q = [body, frame 1, frame 2]
    (each x, y, z, roll, pitch, yaw); ``pivots`` are x_B [m] of bogies 1, 2.
    """

    def __init__(self, params: Mapping[str, Any]):
        p = params
        half = p["pivot.half_distance"]
        self.pivots = np.array([half, -half])
        self.body_cg = np.array([0.0, 0.0, p["body.cg_height"]])
        self.frame_cg = [np.array([xb, 0.0, p["frame.cg_height"]]) for xb in self.pivots]
        k_mat = np.zeros((N_Q, N_Q))
        c_mat = np.zeros((N_Q, N_Q))
        for bogie in range(2):
            for rows, k, c in self._elements(p, bogie):
                k_mat += rows.T @ (k[:, None] * rows)
                c_mat += rows.T @ (c[:, None] * rows)
        self.stiffness = k_mat
        self.damping = c_mat

    def _relative(self, bogie: int, body_points: np.ndarray,
                  frame_points: np.ndarray) -> np.ndarray:
        """(n, 3, 18): displacement of the frame points minus that of the body points."""
        n = len(body_points)
        out = np.zeros((n, 3, N_Q))
        out[:, :, :N_DOF] = -point_jacobians(body_points - self.body_cg)
        col = N_DOF * (1 + bogie)
        out[:, :, col:col + N_DOF] = point_jacobians(frame_points - self.frame_cg[bogie])
        return out

    def _elements(self, p: Mapping[str, Any], bogie: int):
        """(rows (m, 18), stiffness (m), damping (m)) of each element of ``bogie``."""
        xb = self.pivots[bogie]
        a_s, b_s, h_s = (p["secondary.half_spacing_x"], p["secondary.half_spacing_y"],
                         p["secondary.height"])
        points = np.array([[xb + sx * a_s, sy * b_s, h_s]
                           for sx in (1.0, -1.0) for sy in (1.0, -1.0)])
        springs = self._relative(bogie, points, points).reshape(-1, N_Q)
        k3 = np.array([p["secondary.stiffness_x"], p["secondary.stiffness_y"],
                       p["secondary.stiffness_z"]]) / len(points)
        c3 = np.array([p["secondary.damping_x"], p["secondary.damping_y"],
                       p["secondary.damping_z"]]) / len(points)
        yield springs, np.tile(k3, len(points)), np.tile(c3, len(points))

        yaw = np.zeros((1, N_Q))
        yaw[0, DOF.index("yaw")] = 1.0
        yaw[0, N_DOF * (1 + bogie) + DOF.index("yaw")] = -1.0
        yield yaw, np.array([p["secondary.yaw_stiffness"]]), np.array([p["secondary.yaw_damping"]])

        if rods_active(p):
            h, h1 = p["traction_rod.body_height"], p["traction_rod.bogie_height"]
            d, d1 = p["traction_rod.body_span"], p["traction_rod.bogie_span"]
            body_pins = np.array([[xb + 0.5 * d, 0.0, h], [xb - 0.5 * d, 0.0, h]])
            frame_pins = np.array([[xb + 0.5 * d1, 0.0, h1], [xb - 0.5 * d1, 0.0, h1]])
            lines = frame_pins - body_pins
            lines /= np.linalg.norm(lines, axis=1)[:, None]
            rel = self._relative(bogie, body_pins, frame_pins)
            rods = np.einsum("nk,nkq->nq", lines, rel)      # extension of each rod
            yield (rods, np.full(2, p["traction_rod.stiffness"]),
                   np.full(2, p["traction_rod.damping"]))
