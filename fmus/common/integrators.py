"""Fixed-step integrators used inside the FMUs: explicit Runge-Kutta and Rosenbrock-W.

Explicit methods (``euler``, ``heun``, ``rk4``) are pure functions advancing
``dx/dt = f(t, x)`` by one step ``h`` (the scipy ``_step_impl`` pattern): the FMU base picks
one by name and calls it ``n`` times per communication step.  Time points are computed as
``t0 + j*h`` by the caller, never accumulated.

Rosenbrock-W methods (``ros2``, ``ros34pw2``) are linearly implicit: every stage solves one
linear system with the matrix ``W = I/(h gamma) - J``, where ``J`` is *any* approximation of
the Jacobian df/dx.  Why this family for the FMUs (issue 13, item 2):

* the stiffness of the railway models is in a few creep-damped modes (wheel spin,
  longitudinal and lateral creep: real eigenvalues of -6.6e3 to -3.4e4 rad/s in flange
  contact and in the locomotive's start-up), far beyond the explicit stability limit of RK4
  (|h lambda| <= 2.79, i.e. h <= 0.08-0.4 ms), while the motion itself is slow enough for a
  step of the communication step (0.5-1 ms).  A linearly implicit method damps those modes
  with one linear solve per stage and no Newton iteration, so the cost per step is fixed
  and every trial of a doStep costs the same -- what a co-simulation master that repeats
  steps needs;
* a *W*-method keeps its order whatever ``J`` is (Hairer & Wanner, Solving ODEs II,
  section IV.7, "W-methods"; Rang & Angermann 2005): the Jacobian can be a finite-difference
  estimate of the damping block only, computed once and reused over many steps, and the
  time derivative df/dt (the inputs' and the irregularity's variation) can be left out --
  only stability depends on how well ``J`` matches the stiff modes;
* both methods here are L-stable for exact ``J`` (stability function -> 0 as h lambda ->
  -inf): the stiff modes are damped in one step, not left ringing as a merely A-stable
  trapezoidal rule would.

``ROS2`` is Verwer, Spee, Blom & Hundsdorfer 1999 (SIAM J Sci Comput 20, 1456), two stages,
order 2 for any ``J``, gamma = 1 + 1/sqrt(2).  ``ROS34PW2`` is Rang & Angermann 2005 (BIT
45, 761, Table 4.2), four stages, order 3 for any ``J``, stiffly accurate, gamma =
0.4358665215.  Both are given in the form of Hairer & Wanner (IV.7.4): alpha_ij, gamma_ij,
b_i, and used in the transformed form (IV.7.25) that needs no product with ``J``::

    (I/(h gamma) - J) U_i = f(t + alpha_i h, x + sum_j a_ij U_j) + sum_j (c_ij / h) U_j
    x_new = x + sum_i m_i U_i

with A = alpha Gamma^-1, C = diag(1/gamma) - Gamma^-1, m = b Gamma^-1.

What the Jacobian leaves out is integrated explicitly.  With ``J`` = 0 a Rosenbrock-W
method is an explicit Runge-Kutta method; on the imaginary axis (an undamped oscillation,
h omega) ROS2's is unstable for every h omega > 0 (|R(0.5i)| = 1.008, |R(i)| = 1.12), while
ROS34PW2's is stable up to |h omega| ~ 1.5 (|R(1.5i)| = 0.998, |R(2i)| = 1.81).  So with
the damping block alone (``solver.jacobian = "damping"``) the stiff oscillations -- a
wheelset's vertical motion on its Hertz springs on a rigid track -- must stay resolved:
the 060-EA start-up at 1 ms runs with ros34pw2 and goes wrong with ros2 (its loads and
tractive force collapse), which the stiffness block (``"mechanical"``) puts right
(``benchmarks/integrators.py``).

The linear solve is a callback ``solve(r) = W^-1 r``; :class:`SecondOrderW` builds it for a
model of positions q and their rates v (``dq/dt = v``, ``dv/dt = a(q, v)``) from the blocks
K = da/dq and C = da/dv of ``J = [[0, I], [K, C]]`` with one LU of the n_v x n_v matrix
``s I - C - K/s`` (s = 1/(h gamma)); :class:`DenseW` from any full ``J``.
:func:`fd_columns` gives the finite-difference columns.

The whole integration of one communication step is one compiled call where the model hands
its derivatives kernel (``Model.derivatives_kernel``: dx/dt = kernel(*arguments, x, u)):
:func:`integrate_explicit` and :func:`integrate_rosenbrock` run the step rules above
(their compiled twins: the same source) over every internal step inside a kernel, the
inputs interpolated there too (``input_history.inputs_at``) and each stage's linear solve
by :func:`w_solve`; the W inverse stays memoised in Python per Jacobian and step length,
and the finite-difference Jacobian stays in Python (measured: 155 us CPU per refresh of
the Y32's damping block, once per 10 ms, shared by every trial: ~8 us per communication
step of 0.5 ms against ~100 us per doStep, too little to compile).  The Python loop over
the step rules with a Python right-hand side is the reference: the compiled loop gives its
numbers bit for bit (tests/test_integrators.py).  What is left of a doStep is outside the
loop: numba's dispatch of the loop costs ~10 us, most of it typing the two kernels passed
as arguments (numba's Python ``typeof`` of a dispatcher, ~5 us each).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Callable

import numpy as np

from .input_history import inputs_at
from .kernels import kernel, numba

Rhs = Callable[[float, np.ndarray], np.ndarray]
Solve = Callable[[np.ndarray], np.ndarray]


def euler_step(f: Rhs, t: float, x: np.ndarray, h: float, *fargs) -> np.ndarray:
    """Explicit Euler, order 1.  ``f(t, x, *fargs)`` is the right-hand side (``fargs``: none
    for a Python callable; a compiled loop hands its model's kernel and arguments)."""
    return x + h * f(t, x, *fargs)


def heun_step(f: Rhs, t: float, x: np.ndarray, h: float, *fargs) -> np.ndarray:
    """Heun (explicit trapezoidal), order 2."""
    k1 = f(t, x, *fargs)
    k2 = f(t + h, x + h * k1, *fargs)
    return x + 0.5 * h * (k1 + k2)


def rk4_step(f: Rhs, t: float, x: np.ndarray, h: float, *fargs) -> np.ndarray:
    """Classical fourth-order Runge-Kutta."""
    k1 = f(t, x, *fargs)
    k2 = f(t + 0.5 * h, x + 0.5 * h * k1, *fargs)
    k3 = f(t + 0.5 * h, x + 0.5 * h * k2, *fargs)
    k4 = f(t + h, x + h * k3, *fargs)
    return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


#: the explicit methods by name
METHODS: dict[str, Callable[[Rhs, float, np.ndarray, float], np.ndarray]] = {
    "rk4": rk4_step,
    "heun": heun_step,
    "euler": euler_step,
}


@dataclass(frozen=True)
class RosenbrockW:
    """A Rosenbrock-W method in the transformed form (module docstring).

    ``a`` and ``c`` are strictly lower triangular (stages x stages), ``m`` the weights of the
    stages, ``times`` the stage times as fractions of the step, ``gamma`` the diagonal,
    ``order`` the order for any approximation of the Jacobian.
    """

    name: str
    gamma: float
    a: np.ndarray
    c: np.ndarray
    m: np.ndarray
    times: np.ndarray
    order: int

    @property
    def stages(self) -> int:
        return len(self.m)

    @classmethod
    def from_hairer_wanner(cls, name: str, alpha, gamma_matrix, b, order: int) -> "RosenbrockW":
        """The transformed coefficients (Hairer & Wanner IV.7.25) of the method given by its
        alpha_ij (strictly lower), gamma_ij (lower, constant diagonal gamma) and b_i."""
        alpha = np.asarray(alpha, dtype=float)
        gam = np.asarray(gamma_matrix, dtype=float)
        g = float(gam[0, 0])
        if not np.allclose(np.diag(gam), g):
            raise ValueError(f"{name}: the diagonal of gamma_ij must be constant")
        inv = np.linalg.inv(gam)
        return cls(name=name, gamma=g, a=np.tril(alpha @ inv, -1),
                   c=np.tril(np.diag(1.0 / np.diag(gam)) - inv, -1),
                   m=np.asarray(b, dtype=float) @ inv, times=alpha.sum(axis=1), order=order)


_G2 = 1.0 + 1.0 / math.sqrt(2.0)
#: Verwer et al. 1999: two stages, order 2, L-stable, a W-method
ROS2 = RosenbrockW.from_hairer_wanner(
    "ros2", alpha=[[0.0, 0.0], [1.0, 0.0]], gamma_matrix=[[_G2, 0.0], [-2.0 * _G2, _G2]],
    b=[0.5, 0.5], order=2)

_G4 = 0.43586652150845900
#: Rang & Angermann 2005, Table 4.2: four stages, order 3 for any J, stiffly accurate, L-stable
ROS34PW2 = RosenbrockW.from_hairer_wanner(
    "ros34pw2",
    alpha=[[0.0, 0.0, 0.0, 0.0],
           [0.87173304301691801, 0.0, 0.0, 0.0],
           [0.84457060015369423, -0.11299064236484185, 0.0, 0.0],
           [0.0, 0.0, 1.0, 0.0]],
    gamma_matrix=[[_G4, 0.0, 0.0, 0.0],
                  [-0.87173304301691801, _G4, 0.0, 0.0],
                  [-0.90338057013044082, 0.054180672388095326, _G4, 0.0],
                  [0.24212380706095346, -1.2232505839045147, 0.54526025533510214, _G4]],
    b=[0.24212380706095346, -1.2232505839045147, 1.54526025533510214, _G4], order=3)

#: the Rosenbrock-W methods by name
ROSENBROCK_METHODS: dict[str, RosenbrockW] = {m.name: m for m in (ROS2, ROS34PW2)}

#: derivative evaluations per step of every method (a Rosenbrock-W method's Jacobian not
#: counted)
RHS_PER_STEP: dict[str, int] = {"rk4": 4, "heun": 2, "euler": 1,
                                **{n: m.stages for n, m in ROSENBROCK_METHODS.items()}}


def rosenbrock_w_step(method: RosenbrockW, f: Rhs, t: float, x: np.ndarray, h: float,
                      solve: Solve) -> np.ndarray:
    """One step ``h`` [s] of the Rosenbrock-W ``method`` from (t, x); ``solve(r)`` returns
    ``(I/(h gamma) - J)^-1 r`` for the step's ``h`` (``DenseW`` or ``SecondOrderW``)."""
    return rosenbrock_w_stages(method.a, method.c, method.m, method.times, f, t, x, h, solve,
                               ())


def rosenbrock_w_stages(a, c, m, times, f, t, x, h, solve, sargs, *fargs):
    """One step ``h`` [s] of the Rosenbrock-W method of transformed coefficients ``a``,
    ``c``, ``m``, ``times`` (:class:`RosenbrockW`) from (t, x), the right-hand side
    ``f(t, x, *fargs)`` and the linear solve ``solve(r, *sargs)`` (a compiled loop hands
    kernels and their arguments; Python callables take none).  The stages are rows of one
    array, so that each stage's state and right-hand side take one product with a row of
    the coefficients."""
    stages = np.empty((m.shape[0], x.shape[0]))
    stages[0] = solve(f(t, x, *fargs), *sargs)
    for i in range(1, m.shape[0]):
        done = stages[:i]
        r = f(t + times[i] * h, x + np.dot(a[i, :i], done), *fargs)
        stages[i] = solve(r + np.dot(c[i, :i] / h, done), *sargs)
    return x + np.dot(m, stages)


@kernel
def w_solve(r, dense, inverse, s, q, v, k, rest):
    """``(s I - J)^-1 r`` from the arguments of ``DenseW`` or ``SecondOrderW``
    (``kernel_arguments``): ``dense``, ``inverse`` @ r; else the second-order solve of
    :class:`SecondOrderW` with ``inverse`` = (s I - C - K/s)^-1, the index arrays ``q``
    (positions), ``v`` (rates), ``rest`` (the states treated explicitly), ``k`` = K (no rows:
    none) and s = 1/(h gamma) [1/s]."""
    if dense:
        return np.dot(inverse, r)
    rq = r[q]
    rhs = r[v]
    if k.shape[0] > 0:
        rhs = rhs + np.dot(k, rq) / s
    uv = np.dot(inverse, rhs)
    out = np.empty(r.shape[0])
    out[v] = uv
    out[q] = (rq + uv) / s
    if rest.shape[0] > 0:
        out[rest] = r[rest] / s
    return out


_NO_INDEX = np.zeros(0, dtype=np.int64)
_NO_MATRIX = np.zeros((0, 0))


class DenseW:
    """``solve(r) = (s I - J)^-1 r`` with s = 1/(h gamma), for a full ``J`` (n x n)."""

    def __init__(self, jacobian: np.ndarray, h: float, gamma: float):
        n = jacobian.shape[0]
        self.inverse = np.linalg.inv(np.eye(n) / (h * gamma) - jacobian)
        #: the arguments of :func:`w_solve` after ``r``
        self.kernel_arguments = (True, self.inverse, 0.0, _NO_INDEX, _NO_INDEX, _NO_MATRIX,
                                 _NO_INDEX)

    def __call__(self, r: np.ndarray) -> np.ndarray:
        return w_solve(np.ascontiguousarray(r, dtype=float), *self.kernel_arguments)


class SecondOrderW:
    """``solve(r) = (s I - J)^-1 r`` (s = 1/(h gamma)) for ``J`` with the structure of a
    mechanical model: rows ``positions`` (dq/dt = v) have 1 in the columns ``rates`` (v,
    the same order) and nothing else; rows ``rates`` (dv/dt = a) hold ``K`` = da/dq in the
    columns ``positions`` and ``C`` = da/dv in the columns ``rates`` (``K`` None: zero);
    every other row and column is zero (those states are treated explicitly).

    With u_q = (r_q + u_v)/s from the position rows, the rate rows give
    ``(s I - C - K/s) u_v = r_v + K r_q / s``: one n_v x n_v matrix per step length, inverted
    here; the solve is the kernel :func:`w_solve`.
    """

    def __init__(self, n: int, positions: np.ndarray, rates: np.ndarray, stiffness,
                 damping: np.ndarray, h: float, gamma: float):
        s = 1.0 / (h * gamma)
        self.s, self.n = s, n
        matrix = s * np.eye(len(rates)) - damping
        if stiffness is not None:
            matrix = matrix - stiffness / s
        self.inverse = np.linalg.inv(matrix)
        rest = np.ones(n, dtype=bool)
        rest[positions] = False
        rest[rates] = False
        k = _NO_MATRIX if stiffness is None else np.ascontiguousarray(stiffness, dtype=float)
        #: the arguments of :func:`w_solve` after ``r``
        self.kernel_arguments = (False, self.inverse, s, _indices(positions), _indices(rates),
                                 k, np.flatnonzero(rest).astype(np.int64))

    def __call__(self, r: np.ndarray) -> np.ndarray:
        return w_solve(np.ascontiguousarray(r, dtype=float), *self.kernel_arguments)


def _indices(indices) -> np.ndarray:
    """``indices`` as a contiguous int64 array (what :func:`w_solve` takes)."""
    return np.ascontiguousarray(indices, dtype=np.int64)


def fd_columns(f: Rhs, t: float, x: np.ndarray, columns: np.ndarray,
               f0: np.ndarray | None = None, rows: np.ndarray | None = None
               ) -> tuple[np.ndarray, int]:
    """Forward-difference columns ``df[rows]/dx[columns]`` at (t, x) (rows None: all), and
    the number of evaluations of ``f`` made.  The increment of state j is
    sqrt(eps) max(|x_j|, 1) in the state's SI unit (m, rad, m/s, rad/s): 1.5e-8 for the
    small positions and rates of a vehicle about its reference motion, far below any
    nonlinearity and far above the round-off of the forces."""
    calls = 0
    if f0 is None:
        f0 = np.asarray(f(t, x), dtype=float)
        calls += 1
    sel = slice(None) if rows is None else rows
    out = np.empty((len(f0) if rows is None else len(rows), len(columns)))
    root_eps = math.sqrt(np.finfo(float).eps)
    for k, j in enumerate(columns):
        xp = x.copy()
        delta = root_eps * max(abs(x[j]), 1.0)
        xp[j] = x[j] + delta
        delta = xp[j] - x[j]            # the increment as represented
        out[:, k] = (np.asarray(f(t, xp), dtype=float)[sel] - f0[sel]) / delta
        calls += 1
    return out, calls


# -- the whole integration over one communication step, compiled -------------------------
#: codes of the explicit methods in :func:`explicit_steps`
EXPLICIT_CODES: dict[str, int] = {"euler": 0, "heun": 1, "rk4": 2}

# the step rules above, compiled (the plain functions stay the Python loop's reference)
_euler_kernel = kernel(euler_step)
_heun_kernel = kernel(heun_step)
_rk4_kernel = kernel(rk4_step)
_rosenbrock_kernel = kernel(rosenbrock_w_stages)


@kernel
def model_rhs(t, x, f, arguments, inputs):
    """dx/dt at (t [s], x) of a model handing its derivatives kernel ``f`` and ``arguments``
    (``Model.derivatives_kernel``: dx/dt = f(*arguments, x, u)), the inputs u evaluated by
    ``input_history.inputs_at(*inputs, t)`` (``InputHistory.kernel_arguments``)."""
    return f(*arguments, x, inputs_at(*inputs, t))


def integrate_explicit(method: str, f, arguments: tuple, inputs: tuple, t: float, dt: float,
                       n: int, x: np.ndarray) -> np.ndarray:
    """The state after ``n`` steps ``dt`` [s] from (t [s], x) of the explicit ``method``
    (a name of :data:`EXPLICIT_CODES`) on the model's derivatives kernel ``f`` with its
    ``arguments`` and the inputs of ``InputHistory.kernel_arguments`` (``inputs``): one
    kernel call, :func:`explicit_steps`."""
    return explicit_steps(EXPLICIT_CODES[method], model_rhs, f, arguments, inputs, float(t),
                          float(dt), int(n), x)


def integrate_rosenbrock(method: RosenbrockW, solve, f, arguments: tuple, inputs: tuple,
                         t: float, dt: float, n: int, x: np.ndarray) -> np.ndarray:
    """:func:`integrate_explicit` for the Rosenbrock-W ``method`` with the linear solve
    ``solve`` for this ``dt`` (``DenseW`` or ``SecondOrderW``): :func:`rosenbrock_steps`."""
    return rosenbrock_steps(model_rhs, w_solve, method.a, method.c, method.m, method.times,
                            solve.kernel_arguments, f, arguments, inputs, float(t), float(dt),
                            int(n), x)


# The right-hand side and the solve reach the loops below as arguments from Python, never
# as values of their global names inside a kernel: numba would make those first-class
# function objects whose addresses are dynamic globals, and the loop could not be cached.
# Handed on from a loop to a step rule, they are numba's first-class function type, which
# numba calls experimental and warns about once per compile: the loops give the Python
# loop's numbers bit for bit (tests/test_integrators.py), so that warning is not printed on
# the host's stderr.
if numba is not None:
    warnings.filterwarnings("ignore", message="First-class function type feature is "
                            "experimental", category=numba.NumbaExperimentalFeatureWarning)
@kernel
def explicit_steps(code, rhs, f, arguments, inputs, t, dt, n, x):
    """``n`` steps ``dt`` [s] from (t [s], x) of the explicit method ``code``
    (:data:`EXPLICIT_CODES`) on ``rhs`` = :func:`model_rhs`: the Python loop of
    ``fmu_base.ModelSlave._advance`` over ``METHODS`` in one call, the same arithmetic (step
    j starts at t + j dt)."""
    for j in range(n):
        tj = t + j * dt
        if code == 2:
            x = _rk4_kernel(rhs, tj, x, dt, f, arguments, inputs)
        elif code == 1:
            x = _heun_kernel(rhs, tj, x, dt, f, arguments, inputs)
        else:
            x = _euler_kernel(rhs, tj, x, dt, f, arguments, inputs)
    return x


@kernel
def rosenbrock_steps(rhs, solve, a, c, m, times, solve_arguments, f, arguments, inputs, t, dt,
                     n, x):
    """``n`` steps ``dt`` [s] from (t [s], x) of the Rosenbrock-W method of coefficients
    ``a``, ``c``, ``m``, ``times`` on ``rhs`` = :func:`model_rhs`, every stage solved by
    ``solve`` = :func:`w_solve` with ``solve_arguments`` (``DenseW``/``SecondOrderW``
    ``.kernel_arguments`` for this ``dt``): the Python loop over :func:`rosenbrock_w_step` in
    one call."""
    for j in range(n):
        x = _rosenbrock_kernel(a, c, m, times, rhs, t + j * dt, x, dt, solve, solve_arguments,
                               f, arguments, inputs)
    return x
