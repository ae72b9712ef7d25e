"""Input extrapolation and interpolation over a communication step.

pythonfmu FMUs cannot receive input derivatives (``fmi2SetRealInputDerivatives``
answers with an error), so higher-order coupling is realised inside the FMU: it keeps
the input values set at the last communication points and fits a polynomial of degree
``order`` (0, 1 or 2) through them.

An input's value set before ``doStep(t, h)`` belongs either to ``t`` (Jacobi, or a
Gauss-Seidel input coming from a component stepped later: the polynomial
*extrapolates*) or to ``t + h`` (a Gauss-Seidel input from a component already stepped:
the polynomial *interpolates*).  The master tells the FMU which inputs are of the second
kind (parameter ``coupling.step_end_inputs``).
"""

from __future__ import annotations

import numpy as np

from .kernels import kernel

#: ``InputHistory`` evaluation modes: every input stamped at the step start, every input
#: stamped at the step end, or a mix (``step_end`` per input)
_START, _END, _MIXED = 0, 1, 2


class InputHistory:
    """Last values of the inputs with their time stamps, and the polynomial through them.

    The points are kept in preallocated arrays (oldest first, at most ``order + 1`` of each
    kind) and the polynomial is evaluated by the compiled kernel ``lagrange_inputs``.

    Parameters
    ----------
    n_inputs : int
        Number of inputs.
    step_end : array of bool
        ``True`` for inputs whose value set before ``doStep(t, h)`` belongs to ``t + h``.
    order : int
        Polynomial degree 0, 1 or 2.
    """

    def __init__(self, n_inputs: int, step_end: np.ndarray, order: int):
        self.order = int(order)
        self.step_end = np.asarray(step_end, dtype=bool).reshape(n_inputs)
        self._mode = (_END if self.step_end.all() else
                      _MIXED if self.step_end.any() else _START)
        keep = self.order + 1
        # row 0: the start points (stamp t), row 1: the end points (stamp t + h)
        self._stamps = np.zeros((2, keep))
        self._values = np.zeros((2, keep, n_inputs))
        self._counts = np.zeros(2, dtype=np.int64)

    @property
    def start_points(self) -> list[tuple[float, np.ndarray]]:
        """(stamp [s], values) of the inputs at the starts of the last steps, oldest first."""
        return self._points(0)

    @property
    def end_points(self) -> list[tuple[float, np.ndarray]]:
        """(stamp [s], values) of the step-end inputs of the last steps, oldest first."""
        return self._points(1)

    def _points(self, row: int) -> list[tuple[float, np.ndarray]]:
        return [(float(self._stamps[row, j]), self._values[row, j].copy())
                for j in range(self._counts[row])]

    def seed(self, t0: float, u0: np.ndarray) -> None:
        """Record the inputs at initialisation: the first point of step-end inputs."""
        self._counts[:] = 0
        self._push(1, t0, u0)

    def begin_step(self, t: float, h: float, u: np.ndarray) -> None:
        """Record the inputs set before ``doStep(t, h)``."""
        self._push(0, t, u)
        self._push(1, t + h, u)

    def _push(self, row: int, stamp: float, u: np.ndarray) -> None:
        """Append a point, the oldest dropped beyond ``order + 1``; a repeated stamp (a step
        redone after a state restore) replaces the old value (:func:`push_point`)."""
        self._counts[row] = push_point(self._stamps[row], self._values[row],
                                       int(self._counts[row]), self.order, float(stamp),
                                       np.ascontiguousarray(u, dtype=float))

    def kernel_arguments(self, u_now: np.ndarray) -> tuple:
        """The arguments of :func:`inputs_at` before ``tau``: ``inputs_at(*arguments, tau)``
        is ``evaluate(tau, u_now)``, for a compiled integrator that evaluates the inputs
        inside its own loop (the arrays are this history's own, not copies)."""
        return (self.order, self._mode, self.step_end, self._stamps, self._values,
                self._counts, np.ascontiguousarray(u_now, dtype=float))

    def evaluate(self, tau: float, u_now: np.ndarray) -> np.ndarray:
        """Input vector at time ``tau`` [s] within the current step."""
        if self.order == 0:
            return u_now
        return lagrange_inputs(self._mode, self.step_end, self._stamps, self._values,
                               self._counts, float(tau))

    # state save/restore -------------------------------------------------------------
    def get_state(self) -> tuple:
        """The points as copies of the history's arrays (stamps [s], values, counts): saved
        with every FMU state, so three array copies (about 0.6 us) rather than lists of
        points (about 2.8 us)."""
        return self._stamps.copy(), self._values.copy(), self._counts.copy()

    def set_state(self, state: tuple) -> None:
        """Restore :meth:`get_state`'s arrays in place (also accepted: the older form, the
        (start points, end points) lists of (stamp, values))."""
        if len(state) == 3:
            stamps, values, counts = state
            self._stamps[...] = stamps
            self._values[...] = values
            self._counts[...] = counts
            return
        for row, points in enumerate(state):
            points = points[-(self.order + 1):]
            self._counts[row] = len(points)
            for j, (s, v) in enumerate(points):
                self._stamps[row, j] = float(s)
                self._values[row, j] = np.asarray(v, dtype=float)


@kernel
def push_point(stamps, values, count, order, stamp, u):
    """Append the point (``stamp`` [s], ``u``) to the first ``count`` points of ``stamps``,
    ``values`` (oldest first), in place: of the points with another stamp the last ``order``
    are kept, moved to the front in their order, and the new point follows them.  Returns
    the new count (at most ``order + 1``)."""
    others = 0
    for j in range(count):
        if stamps[j] != stamp:
            others += 1
    skip = others - order if others > order else 0
    m = 0
    seen = 0
    for j in range(count):
        if stamps[j] != stamp:
            if seen >= skip:            # m <= j: moving forward overwrites nothing kept
                stamps[m] = stamps[j]
                values[m, :] = values[j, :]
                m += 1
            seen += 1
    stamps[m] = stamp
    values[m, :] = u
    return m + 1


@kernel
def lagrange(stamps, values, count, tau):
    """Polynomial through the first ``count`` points (``stamps`` [s], rows of ``values``)
    evaluated at ``tau`` [s]: sum_j values_j prod_{m != j} (tau - s_m) / (s_j - s_m)."""
    if count == 1:
        return values[0].copy()
    result = np.zeros(values.shape[1])
    for j in range(count):
        w = 1.0
        for m in range(count):
            if m != j:
                w *= (tau - stamps[m]) / (stamps[j] - stamps[m])
        result = result + w * values[j]
    return result


@kernel
def lagrange_inputs(mode, step_end, stamps, values, counts, tau):
    """The inputs at ``tau`` [s]: the polynomial through the start points (row 0 of
    ``stamps``, ``values``, ``counts``), through the end points (row 1), or per input
    (``step_end``) the one or the other (``mode``: ``_START``, ``_END``, ``_MIXED``)."""
    if mode == _END:                       # the implicit solve: every input stamped t + H
        return lagrange(stamps[1], values[1], counts[1], tau)
    out = lagrange(stamps[0], values[0], counts[0], tau)
    if mode == _MIXED:
        out = np.where(step_end, lagrange(stamps[1], values[1], counts[1], tau), out)
    return out


@kernel
def inputs_at(order, mode, step_end, stamps, values, counts, u_now, tau):
    """``InputHistory.evaluate(tau, u_now)`` from the history's arrays
    (``InputHistory.kernel_arguments``): the inputs set, ``u_now``, when the polynomial is of
    degree ``order`` 0, else :func:`lagrange_inputs` at ``tau`` [s]."""
    if order == 0:
        return u_now
    return lagrange_inputs(mode, step_end, stamps, values, counts, tau)
