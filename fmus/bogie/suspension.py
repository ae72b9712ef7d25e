"""Primary suspension of a bogie as constant stiffness and damping matrices.

Each wheelset is held at its two axle boxes (y = +/-b, at axle height) by springs and
dampers in x, y and z (half of the per-wheelset values of Mazilu 2009 at each box).  With
small rotations the deflection of a box is linear in the coordinates,

    d = J_w q_w - J_f q_f,

so the whole suspension is ``K = sum J^T k J`` and ``C = sum J^T c J`` over the boxes,
assembled once.  This reproduces the suspension terms of Mazilu 2009 eqs 1-11 (for
instance k_psi_x = k_x b^2 and k_psi_y = k_y a^2 in eq 5) for any number of wheelsets.

Coordinates: frame q_f = [x, y, z, roll, pitch, yaw]; wheelset i q_w = [x, y, z, roll, yaw]
(the wheel spins do not enter the suspension).
"""

from __future__ import annotations

import numpy as np

FRAME_DOF = ("x", "y", "z", "roll", "pitch", "yaw")
WHEELSET_DOF = ("x", "y", "z", "roll", "yaw")


def box_jacobians(x_axle: float, side: float, b: float) -> tuple[np.ndarray, np.ndarray]:
    """Box displacement [dx, dy, dz] per unit frame and wheelset coordinate.

    ``side`` is +1 (left box at y = +b) or -1 (right box); ``x_axle`` [m] the wheelset's
    position ahead of the frame centre.  Rotations: roll about x lifts the left side, pitch
    about y lowers the front, yaw about z turns the front left.
    """
    yb = side * b
    j_frame = np.array([
        [1.0, 0.0, 0.0, 0.0, 0.0, -yb],        # x: yaw moves the left box back
        [0.0, 1.0, 0.0, 0.0, 0.0, x_axle],     # y: yaw moves the front box left
        [0.0, 0.0, 1.0, yb, -x_axle, 0.0],     # z: roll lifts the left box, pitch lowers the front
    ])
    j_wheelset = np.array([
        [1.0, 0.0, 0.0, 0.0, -yb],
        [0.0, 1.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, yb, 0.0],
    ])
    return j_frame, j_wheelset


def primary_matrices(x_axles, b: float, stiffness, damping) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness and damping matrices [N/m, N.s/m and moment equivalents] of the primary
    suspension over q = [frame (6), wheelset 1 (5), wheelset 2 (5), ...].

    ``stiffness`` and ``damping`` are the (x, y, z) values per wheelset, one triple for all
    wheelsets or one per wheelset (shape (n_wheelsets, 3))."""
    n_ws = len(x_axles)
    n = len(FRAME_DOF) + len(WHEELSET_DOF) * n_ws
    k_mat = np.zeros((n, n))
    c_mat = np.zeros((n, n))
    stiffness = np.broadcast_to(np.asarray(stiffness, dtype=float), (n_ws, 3))
    damping = np.broadcast_to(np.asarray(damping, dtype=float), (n_ws, 3))
    for i, x_axle in enumerate(x_axles):
        k_box = np.diag(stiffness[i]) / 2.0
        c_box = np.diag(damping[i]) / 2.0
        for side in (1.0, -1.0):
            j_frame, j_wheelset = box_jacobians(x_axle, side, b)
            jac = np.zeros((3, n))
            jac[:, :6] = -j_frame
            start = 6 + 5 * i
            jac[:, start:start + 5] = j_wheelset
            k_mat += jac.T @ k_box @ jac
            c_mat += jac.T @ c_box @ jac
    return k_mat, c_mat
