"""Implicit interface solve with state rollback, for stiff couplings such as the wheel-rail
contact cut between a bogie FMU and a track FMU.

Gauss-Seidel in ``order`` is exact but for one thing: the first components step with the
values of their *lagged* inputs (those fed by components later in the order) from the
start of the step.  This scheme makes those values consistent at the end of the step:

1. save the state of every component (``fmi2GetFMUstate``);
2. guess the lagged inputs at t + H: by default (``predictor = "autoregressive"``) the
   least-squares linear prediction of each from its last ``ar_window`` accepted values,
   kept within ``ar_clip`` running RMS errors of the polynomial extrapolation (below);
   with ``predictor = "polynomial"`` the polynomial of degree ``predictor_order`` (2 by
   default; 1 before issue 13) through the last accepted values, extrapolated;
3. trial step: restore the states (not before the first trial: the components are at
   them), set every input once (the lagged ones to the guess), step every component in
   order with all inputs varying linearly over the step (``coupling.input_order = 1`` and
   every input stamped at t + H), read the connected outputs; the residual is guess - the
   outputs that feed the lagged inputs;
4. Newton update of the guess with a Jacobian of the residual, kept up to date by Broyden's
   rank-one updates (``scaled_broyden``: in variables scaled by their tolerances) and
   rebuilt by finite differences when the iteration stalls (a contact opening or closing
   changes it abruptly; ``broyden_first``: only when it stalls a second time in the step,
   the first stall gets a rank-one update).  A build perturbs only the lagged inputs some
   iterate can change (``skip_exogenous``: the track's curvature and cant, functions of
   time alone, get the identity's column).  Repeat 3-4 until the residual is below
   tolerance (``criterion = "residual"``, or ``"correction"``: the next Newton step is);
   the last trial is the accepted step, stepped again only if a Jacobian build came after
   it.  ``criterion = "effect"`` judges the remaining residual by its effect instead and
   may accept a linearly implicit step (see below);
5. where Newton does not converge (a jump in tabulated contact functions, a singular
   Jacobian), restore the states and take the step as two half steps, down to H / 16.

With the forces of a wheel depending mostly on its own rail, the Jacobian is close to block
diagonal, and one or two Newton iterations per step suffice once it is known (see
``docs/interfaces.md`` for the measured iteration counts).  What each option saves on the
Y32 bogie over the elastic track, tread and flange contact, is measured by
``benchmarks/trials.py``: 3.04 -> 2.35 (residual criterion) -> 1.95 (effect criterion)
trials per step on 0.6 s of the default scenario at H = 0.5 ms, the bogie stepped first,
the quadratic predictor, 4.21 -> 3.31 -> 2.53 on the
4.6 mm defect with its flange contact, 4.48 -> 3.17 (residual -> effect) over 3 s of it
(the flange limit cycle); the peak guiding force, the RMS differences of the guiding force
and lateral displacement histories to the monolithic reference unchanged within 0.1 %.
What stays: after the predictor the wheel forces miss by 1.4-4 N (median) on the tread and
180 N in flange contact, 30-4000 N at the 75th percentile (the rail's vibration on the
Hertz springs, faster than a quadratic in H = 0.5 ms follows), so most steps of the defect
need one Newton step; a looser effect_rtol does not change that (1e-2: 1.9-2.0 trials a
step on the tread), since every linearly implicit step leaves its states inconsistent by
the accepted error, which excites that vibration and makes the next prediction miss by
about twice the tolerance, whatever it is, and the accuracy goes (peak +0.44 % at 1e-2,
+3.3 % at 3e-2 on the 4.6 mm case).  The bogie publishing its contact linearised in the
rail's state and the track applying the forces at its own rail motion (commit 5080c54,
reverted) takes 1.70 / 2.10 trials a step, but breaks action and reaction within the step
and doubles the lateral drift from the monolithic over 3 s of flange contact
(``docs/coupling.md``).

The predictor and the stepping order (issue 13, item 3).  The interface signals of the
bogie on the elastic track carry the rail's vibration on the Hertz springs: the vertical
wheel forces ring at about 490 Hz (0.77 rad per step at H = 0.25 ms, 1.5 at 0.5 ms), the
lateral ones up to the step's Nyquist frequency (spectra of 0.1-0.6 s of the 2.1 mm case at
0.5 ms; the monolithic reference's guiding force has 50-57 % of the co-simulation's
amplitude above 400 Hz: the vibration is physical, the coupling's residuals add to it).  A
polynomial extrapolation does not follow a sinusoid that turns by a radian a step; a
linear recurrence does: a trend of degree d plus n damped sinusoids obeys
x_k = sum_j a_j x_(k-j) exactly for order >= d + 1 + 2 n.  The autoregressive predictor
fits a_1..a_p (``ar_order`` = 6) per lagged input to its last ``ar_window`` = 16 steps by
least squares (``implicit_kernels.linear_prediction``: the values scaled by their largest
magnitude, the coefficients pulled towards the polynomial's on equal steps by a ridge of
``ar_ridge`` = 1e-8), and keeps each prediction within ``ar_clip`` = 3 running RMS errors
of the polynomial's (``PREDICTOR_MEMORY``: about the last ten steps), so that a fit gone
wild at a contact opening or closing costs no more than the polynomial would; without
that clip such misses stall Newton and cost 6-14 Jacobian builds on 0.6 s of flange
contact.  It needs ar_window + ar_order accepted steps of equal length; before them, after
a halved step and for inputs the polynomial follows exactly (curvature, cant) it is the
polynomial.  With the track stepped first (``order = ["track", "bogie"]``), the lagged
inputs are the bogie's 10 wheel forces and speed instead of the track's 22 rail states,
which a step's residual moves less (0.6 s, H = 0.5 ms, quadratic predictor: 1.95 -> 1.76
trials per step on the 2.1 mm defect, 2.53 -> 2.09 on the 4.6 mm one, 3 s of it 3.20 ->
2.44, one Jacobian build instead of 1-93, the peak and the RMS differences to the
monolithic unchanged within 0.3 %).  Trials per step at the default H = 0.25 ms, track
first, quadratic -> autoregressive: 1.253 -> 1.065 (2.1 mm, 0.6 s), 1.532 -> 1.328
(4.6 mm, 0.6 s), 1.752 -> 1.440 (4.6 mm, 3 s); at 0.5 ms 1.76 -> 1.54 and 2.09 -> 1.91
(``benchmarks/trials.py``).

The ``effect`` criterion (after the interface-Jacobian co-simulation of Sadjina et al.
2017: a step corrected through the coupling Jacobian instead of being stepped again).  The
builds and rank-one updates also give G, the sensitivity of the forward outputs (those
feeding components later in the order: the bogie's wheel forces on the track) to the lagged
inputs.  After a trial at w with residual r and the Newton correction dw = -J^-1 r, the
linear model says what stepping again at w + dw would change: every component's inputs,
the lagged ones by dw and the forward ones by G dw, and the lagged sources' outputs by
r + dw.  Where each of the three is within its tolerance computed with ``effect_rtol``
instead of ``rtol`` (forces: effect_rtol times the larger of |F| and its largest value so
far plus effect_rtol times 1e4 N), and the Jacobian's last Newton step converged, the step
is accepted without another trial: the states are the trial's, the interface values w + dw
and F + G dw.  effect_rtol is 1e-4 by default: 6.5 N on a 55 kN wheel load, 1e-5 m/s of
rail velocity; 1e-3 costs 0.4 % more RMS guiding-force error in the 4.6 mm case.  All
three are needed: one step's force error on a mass hardly shows in its position output (a
ball on a Hertzian floor, tests/test_implicit.py), so the input corrections are judged,
not the outputs alone.

The per-trial vector work (the residual, the tolerances and within-tolerance tests, the
predictor's Lagrange extrapolation, Broyden's update, the effect criterion's tests) runs in
compiled kernels (``railcosim.master.implicit_kernels``: numba, or the same functions
interpreted with ``RAILCOSIM_NUMBA=0``), and the Newton step goes through a kept inverse of
the Jacobian that Broyden's update carries along by Sherman-Morrison (refined once against
J, recomputed from J at every build, every ``INVERSE_REFRESH`` updates and where the
update is ill-conditioned) instead of an LU solve per iteration: master + FMI per trial
77.9 -> 52.3 us CPU on the default scenario (``benchmarks/master_overhead.py --stop 0.3
--repeat 3``, medians of 3 rounds, old and new alternately; 83-87 -> 53-55 us in loaded
windows), the solve's own share of it (``--breakdown``) 58 -> 31 us, the trials and the
peak guiding force of 0.6 s of the 2.1 mm and 4.6 mm cases unchanged (results.csv within
6e-10 of each signal's largest value).  Interpreted (``RAILCOSIM_NUMBA=0``) the kernels
cost what the numpy code did (88-94 against 87-90 us per trial).

``ImplicitInterface`` is a ``railcosim.master.algorithms.CouplingAlgorithm`` (registered
there as "implicit"); it reaches the FMUs through the ``Exchange`` alone.  A step it cannot
solve even in H / 2**max_halvings raises CosimError naming the worst lagged input.
"""

from __future__ import annotations

import math

import numpy as np

from . import implicit_kernels as kernels
from .exchange import Exchange
from .errors import CosimError
from .system import System


#: typical magnitudes by unit: the absolute tolerance of a lagged input is rtol times this
TYPICAL = {"m": 1e-3, "m/s": 0.1, "rad": 1e-3, "rad/s": 0.1, "N": 1e4, "N.m": 1e4, "1/m": 1e-3}


class ImplicitInterface:
    """Implicit Gauss-Seidel with state rollback (see the module docstring).

    ``rtol`` [1]: the tolerance of a lagged input is rtol times the larger of its value
    and its largest value so far, plus rtol times ``TYPICAL`` of its unit; at most
    ``max_iterations`` Newton steps per trial step, ``max_halvings`` halvings.
    ``effect_rtol`` [1]: the relative tolerance of the ``effect`` criterion's linearly
    implicit acceptance (module docstring).  The solve before issue 13's item 3 is
    ``predictor_order=1, skip_exogenous=False, broyden_first=False, scaled_broyden=False``.
    """

    name = "implicit"
    #: every input varies linearly over the step (the lagged ones towards the iterate)
    input_order = 1
    #: a Newton step that leaves more than this fraction of the scaled residual norm stalls
    stall_ratio = 0.5

    def __init__(self, exchange: Exchange, order: list[str], system: System,
                 rtol: float = 1e-6, max_iterations: int = 8, max_halvings: int = 4,
                 predictor_order: int = 2, skip_exogenous: bool = True,
                 broyden_first: bool = True, criterion: str = "effect",
                 scaled_broyden: bool = True, effect_rtol: float = 1e-4,
                 predictor: str = "autoregressive", ar_order: int = 6, ar_window: int = 16,
                 ar_ridge: float = 1e-8, ar_clip: float = 3.0):
        if predictor_order not in (0, 1, 2, 3):
            raise CosimError(f"implicit: predictor_order = {predictor_order!r} must be 0, 1, "
                             "2 or 3 (degree of the extrapolation of the lagged inputs)")
        if predictor not in ("polynomial", "autoregressive"):
            raise CosimError(f"implicit: predictor = {predictor!r} must be 'polynomial' or "
                             "'autoregressive'")
        if isinstance(ar_order, bool) or not isinstance(ar_order, int) \
                or not predictor_order + 1 <= ar_order <= 16:
            raise CosimError(f"implicit: ar_order = {ar_order!r} must be an integer from "
                             f"predictor_order + 1 = {predictor_order + 1} to 16 (terms of "
                             "the autoregressive predictor)")
        if isinstance(ar_window, bool) or not isinstance(ar_window, int) \
                or not ar_order <= ar_window <= 256:
            raise CosimError(f"implicit: ar_window = {ar_window!r} must be an integer from "
                             f"ar_order = {ar_order} to 256 (steps the predictor is fitted to)")
        if not 0 < ar_ridge < 1:
            raise CosimError(f"implicit: ar_ridge = {ar_ridge!r} must be in (0, 1) (pull of "
                             "the predictor's coefficients towards the polynomial's)")
        if not 0 <= ar_clip < 1e3:
            raise CosimError(f"implicit: ar_clip = {ar_clip!r} must be in [0, 1000) (the "
                             "largest departure from the polynomial prediction, in its "
                             "running RMS errors)")
        self.exchange, self.order = exchange, order
        self.rtol, self.max_iterations, self.max_halvings = rtol, max_iterations, max_halvings
        self.predictor_order = predictor_order
        if criterion not in ("residual", "correction", "effect"):
            raise CosimError(f"implicit: criterion = {criterion!r} must be 'residual', "
                             "'correction' or 'effect'")
        if not 0 < effect_rtol < 1:
            raise CosimError(f"implicit: effect_rtol = {effect_rtol!r} must be in (0, 1) "
                             "(relative tolerance of the forward outputs)")
        self.effect_rtol = effect_rtol
        self._effect = criterion == "effect"
        self.skip_exogenous, self.broyden_first = skip_exogenous, broyden_first
        self.criterion, self.scaled_broyden = criterion, scaled_broyden
        self._trusted = False          # the Jacobian's last Newton step converged
        rank = {n: k for k, n in enumerate(order)}
        lagged = [c for c in system.connections if rank[c.source] >= rank[c.target]]
        if not lagged:
            raise CosimError("implicit: no connection goes back against the stepping order; "
                             "plain Gauss-Seidel is already exact")
        self.lagged = lagged
        # where each lagged input is set, and where its source value sits in the value table
        self._targets = sorted({c.target for c in lagged}, key=rank.get)
        self._src = np.array([exchange.index(c.source, c.output) for c in lagged], dtype=int)
        # per target: the lagged inputs' positions in its input buffer, and in the iterate
        self._dst: dict[str, tuple[slice | np.ndarray, np.ndarray | None]] = {}
        for comp in self._targets:
            idx = [k for k, c in enumerate(lagged) if c.target == comp]
            pos = [exchange.input_position(comp, lagged[k].input) for k in idx]
            every = idx == list(range(len(lagged)))      # all of them, in order
            run = pos == list(range(pos[0], pos[0] + len(pos)))    # contiguous in the buffer
            self._dst[comp] = (slice(pos[0], pos[0] + len(pos)) if run
                               else np.array(pos, dtype=int),
                               None if every else np.array(idx, dtype=int))
        # per component in order: its Component and where the iterate goes (or None)
        self._plan = [(n, exchange.components[n], self._dst.get(n)) for n in order]
        self.n = len(lagged)
        units = [system.variable(c.target, c.input).unit for c in lagged]
        self._atol = np.array([rtol * TYPICAL.get(u, 1.0) for u in units])
        # v of Broyden's update is dw over this (master/implicit_kernels.broyden)
        self._divisor = self._atol ** 2 if scaled_broyden else np.ones(self.n)
        # the forward outputs (feeding components later in the order: the bogie's forces on
        # the track), their sensitivity to the lagged inputs (``effect`` criterion) and the
        # tolerance of the change the remaining residual would cause in them
        fwd = sorted({(c.source, c.output) for c in system.connections
                      if rank[c.source] < rank[c.target]})
        self._fsrc = np.array([exchange.index(s, o) for s, o in fwd], dtype=int)
        self._fatol = np.array([effect_rtol * TYPICAL.get(system.variable(s, o).unit, 1.0)
                                for s, o in fwd])
        self._fscale = np.zeros(len(fwd))
        self._forward = np.zeros(len(fwd))     # their values at the last trial
        #: d(forward outputs)/d(lagged inputs), by the same builds and rank-one updates
        self.effect_jacobian = np.zeros((len(fwd), self.n))
        #: per step accepted by the ``effect`` criterion: the largest change of a forward
        #: output the accepted correction would cause, in effect tolerances
        self.effects: list[float] = []
        self.jacobian: np.ndarray | None = None
        #: J^-1, kept through Broyden's updates by Sherman-Morrison (None: computed again
        #: from the Jacobian at the next Newton step); updates since it was computed
        self._inverse: np.ndarray | None = None
        self._inverse_updates = 0
        self._singular = False
        self._jacobian_step = 0.0
        self.halvings = 0
        self._scale = np.zeros(self.n)
        # the last accepted lagged inputs and their times [s], a ring: the next accepted
        # goes to row ``self._head``; ``self._kept`` rows are valid; ``self._rows[head][m]``
        # the last m rows' positions, oldest first (the order the predictor sums them in)
        # the autoregressive predictor (``predictor``): fitted to the last ar_window steps,
        # its coefficients pulled towards the polynomial's on equal steps (lag 1 first:
        # (-1)**k C(d + 1, k + 1)), within ar_clip running RMS errors of the polynomial's
        self.predictor = predictor
        self.ar_order, self.ar_window = ar_order, ar_window
        self.ar_ridge, self.ar_clip = ar_ridge, ar_clip
        self._ar_rows = ar_window + ar_order if predictor == "autoregressive" else 0
        d = predictor_order
        self._prior = np.zeros(ar_order)
        self._prior[:d + 1] = [(-1) ** k * math.comb(d + 1, k + 1) for k in range(d + 1)]
        self._poly: np.ndarray | None = None        # the polynomial's last prediction
        #: per lagged input, the running mean of the polynomial predictor's squared error
        self.polynomial_mean_square = np.zeros(self.n)
        keep = max(2, predictor_order + 1, self._ar_rows)
        self._history_t = np.zeros(keep)
        self._history_w = np.zeros((keep, self.n))
        self._head = self._kept = 0
        self._rows = [[np.array([(head - m + i) % keep for i in range(m)], dtype=np.int64)
                       for m in range(keep + 1)] for head in range(keep)]
        #: lagged inputs whose source output no iterate has changed in a finite-difference
        #: build (curvature, cant: functions of time alone); their columns are skipped
        self.exogenous = np.zeros(self.n, dtype=bool)
        self._exo = np.zeros(0, dtype=int)      # np.flatnonzero(self.exogenous)
        self._src_exo = self._src[self._exo]     # their sources in the value table
        self.trials = 0
        self.jacobian_builds = 0
        self.jacobian_trials = 0
        self.steps = 0
        #: per accepted macro step: its trials; per converged solve: the predictor's error,
        #: the largest |accepted - predicted| over the lagged inputs in tolerances
        self.step_trials: list[int] = []
        self.step_times: list[float] = []          # their start times [s]
        self.predictor_errors: list[float] = []

    @staticmethod
    def step_end_inputs(system: System, order: list[str]) -> dict[str, list[str]]:
        """Every input carries its value at t + H (the lagged ones as the iterated guess)."""
        return {n: ["*"] for n in order}

    def stats(self) -> dict[str, int]:
        """Accepted macro steps, trial steps (each one doStep of every component), finite-
        difference Jacobian builds, the trials they cost and step halvings so far."""
        return {"steps": self.steps, "trials": self.trials,
                "jacobian_builds": self.jacobian_builds,
                "jacobian_trials": self.jacobian_trials, "halvings": self.halvings}

    # -- one macro step --------------------------------------------------------------------
    def step(self, t: float, h: float) -> None:
        before = self.trials
        self._advance(t, h, 0)
        self.steps += 1
        self.step_trials.append(self.trials - before)
        self.step_times.append(t)

    def _advance(self, t: float, h: float, depth: int) -> None:
        """Take the step [t, t + h]; where Newton does not converge (a jump in the contact
        functions, say), take it again as two half steps, down to h / 2**max_halvings."""
        comps = self.exchange.components
        states = {n: comps[n].get_state() for n in self.order}
        values = self.exchange.values.copy()
        try:
            converged, w, r = self._solve(states, t, h)
            if not converged:
                if depth >= self.max_halvings:
                    worst = int(np.argmax(np.abs(r) / self._tol(w)))
                    c = self.lagged[worst]
                    why = ("; its Jacobian is singular: no unique solution (an algebraic "
                           "loop of gain 1?)" if self._singular else "")
                    raise CosimError(
                        f"implicit: the interface did not converge in the step from "
                        f"t = {t:.6g} s, even in {2**depth} substeps (worst: "
                        f"{c.target}.{c.input}, residual {r[worst]:.3g}){why}")
                for n in self.order:
                    comps[n].set_state(states[n])
                self.exchange.values[:] = values
                self.halvings += 1
        finally:
            for n, st in states.items():
                comps[n].free_state(st)
        if not converged:
            self._advance(t, h / 2, depth + 1)
            self._advance(t + h / 2, h / 2, depth + 1)
            return
        head, keep = self._head, self._history_t.size
        poly = self._poly
        kernels.accept(self._history_t, self._history_w, head, t + h, w, self._scale,
                       w if poly is None else poly, self.polynomial_mean_square,
                       PREDICTOR_MEMORY, bool(self._ar_rows) and poly is not None)
        self._head = (head + 1) % keep
        self._kept = min(self._kept + 1, keep)

    def _solve(self, states, t: float, h: float) -> tuple[bool, np.ndarray, np.ndarray]:
        """Newton on the lagged inputs at t + h; the components end at the last trial.  A
        singular Jacobian ends the iteration unconverged (``_singular`` set).  The first
        trial starts from the states just saved, so it restores nothing; the tolerance and
        the scaled residual norm of an iterate are computed once.  A Jacobian build leaves
        the components at its last perturbed trial: the iterate is stepped again only if it
        is accepted as it is (``at_w``)."""
        self._singular = False
        w = predicted = self._predict(t + h)
        r = self._trial(states, t, h, w, restore=False)
        at_w = True
        watch = self.skip_exogenous and self._exo.size > 0
        if watch:                      # the exogenous sources' values of this step
            fixed = self.exchange.values[self._src_exo]
        effect = self.criterion == "effect"
        if self.jacobian is None or self._jacobian_step != h:
            w, r, at_w = self._rebuild(states, t, h, w, r, effect)
        f = self._forward             # a new array at every trial: no copy needed
        tol = self._tol(w)
        err = None                     # the scaled norm |r / tol| once it is needed
        stalls = 0
        converged = False
        for it in range(self.max_iterations + 1):
            if kernels.within(r, tol):
                converged = True
                break
            try:
                dw = self._newton_step(r)
            except np.linalg.LinAlgError:
                self._singular = True
                return False, w, r
            if self.criterion == "correction" and self._trusted and kernels.within(dw, tol):
                converged = True       # the iterate is within tolerance of the solution
                break
            if effect and self._trusted and at_w:
                df, largest = self._effect_test(dw, r, f, tol)
                if largest >= 0:
                    # a linearly implicit step: the states of this trial, the interface
                    # values corrected by the Newton step (the outputs by its effect)
                    self.effects.append(largest)
                    w = w + dw
                    self.exchange.values[self._src] = w
                    self.exchange.values[self._fsrc] = f + df
                    self._fscale = np.maximum(self._fscale, np.abs(f))
                    converged = True
                    break
            if it == self.max_iterations:
                break
            w_new = w + dw
            r_new = self._trial(states, t, h, w_new)
            f_new = self._forward
            at_w = True
            if watch:
                n_exo = self._exo.size
                watch = self._unmark_changed(fixed)
                if watch and self._exo.size != n_exo:
                    fixed = self.exchange.values[self._src_exo]
            tol_new = self._tol(w_new)
            if kernels.within(r_new, tol_new):
                self._broyden(dw, r_new - r, f_new - f)
                self._trusted = True
                w, r, tol = w_new, r_new, tol_new
                converged = True
                break
            err_new = kernels.scaled_norm(r_new, tol_new)
            if err is None:
                err = kernels.scaled_norm(r, tol)
            if err_new > self.stall_ratio * err:
                # stalled: the Jacobian changed (contact opened or closed): a rank-one
                # update first where ``broyden_first``, else (or stalled again) rebuild it
                stalls += 1
                if self.broyden_first and stalls == 1:
                    self._broyden(dw, r_new - r, f_new - f)
                    self._trusted = False
                else:
                    w_new, r_new, at_w = self._rebuild(states, t, h, w_new, r_new, effect)
                    f_new = self._forward
                    tol_new = self._tol(w_new)
                    err_new = None
            else:
                self._broyden(dw, r_new - r, f_new - f)
                self._trusted = True
            w, r, tol, err, f = w_new, r_new, tol_new, err_new, f_new
        if converged:
            if not at_w:
                r = self._trial(states, t, h, w)
            self.predictor_errors.append(float(kernels.largest_ratio(w - predicted, tol)))
        return converged, w, r

    def _trial(self, states, t: float, h: float, w: np.ndarray,
               restore: bool = True) -> np.ndarray:
        """Restore (unless ``restore`` is False: the components are at the saved states),
        step every component in order with the lagged inputs at ``w``; return the residual
        w - (their sources' outputs at t + H).  One set per component: its input buffer
        from the value table, the lagged inputs overwritten with ``w``."""
        ex = self.exchange
        self.trials += 1
        for n, comp, dst in self._plan:
            if restore:
                comp.set_state(states[n])
            u = ex.inputs(n)
            if dst is not None:
                pos, idx = dst
                u[pos] = w if idx is None else w[idx]
            ex.send(n)
            comp.do_step(t, h)
            ex.read(n)
        r, self._forward = kernels.residual(w, ex.values, self._src, self._fsrc)
        return r

    def _predict(self, t_end: float) -> np.ndarray:
        """Lagged inputs at ``t_end`` [s], extrapolated in time by the polynomial of degree
        ``predictor_order`` (or less while fewer steps are accepted) through the last
        accepted values (Lagrange's form, any step sizes); with the autoregressive
        ``predictor``, once ar_window + ar_order steps are accepted, by least-squares linear
        prediction instead (``implicit_kernels.linear_prediction``), within ar_clip running
        RMS errors of the polynomial's."""
        if not self._kept:
            self._poly = None
            return self.exchange.values[self._src].copy()
        rows = self._rows[self._head]
        ar = (rows[self._ar_rows] if self._ar_rows and self._kept >= self._ar_rows
              else _NO_ROWS)
        w, self._poly = kernels.prediction(
            self._history_t, self._history_w, rows[min(self.predictor_order + 1, self._kept)],
            ar, t_end, self.ar_order, self.ar_ridge, self._prior,
            self.polynomial_mean_square, self.ar_clip)
        return w

    def _tol(self, w: np.ndarray) -> np.ndarray:
        """The tolerances of the lagged inputs at ``w`` (the class docstring's rtol rule)."""
        return kernels.tolerance(w, self._scale, self.rtol, self._atol)

    def _newton_step(self, r: np.ndarray) -> np.ndarray:
        """The Newton correction -J^-1 r through the kept inverse (computed from the
        Jacobian where there is none, and every ``INVERSE_REFRESH`` rank-one updates, so
        that its drift stays bounded); np.linalg.LinAlgError where J is singular."""
        if self._inverse is None or self._inverse_updates >= INVERSE_REFRESH:
            self._inverse = None           # stays None where inv raises (J singular)
            self._inverse = np.linalg.inv(self.jacobian)
            self._inverse_updates = 0
        return kernels.newton_step(self._inverse, self.jacobian, r)

    def _effect_test(self, dw: np.ndarray, r: np.ndarray, f: np.ndarray,
                     tol: np.ndarray) -> tuple[np.ndarray, float]:
        """The ``effect`` criterion's tests of the correction ``dw`` after a trial with
        residual ``r``, forward outputs ``f`` and tolerances ``tol``: the forward outputs'
        change df = G dw within effect_rtol max(|f|, their largest so far) + effect_rtol
        TYPICAL, and dw and r + dw within tol * effect_rtol / rtol.  Returns df and, where
        all three hold, the largest |df| over its tolerance, else -1."""
        df, largest = kernels.effect_test(self.effect_jacobian, dw, r, f, self._fscale,
                                          self._fatol, tol, self.effect_rtol, self.rtol)
        return df, float(largest)

    def _rebuild(self, states, t, h, w, r, effect: bool):
        """Build the Jacobian at ``w``; return the iterate, its residual and whether the
        components are at it.  With the ``effect`` criterion the iterate becomes the last
        perturbed trial's (as good a Newton iterate as ``w``, and the components are at
        it, so a linearly implicit step may start from it without stepping again)."""
        last = self._build_jacobian(states, t, h, w, r)
        if effect and last is not None:
            return last[0], last[1], True
        return w, r, False

    def _build_jacobian(self, states, t, h, w, r):
        """Finite-difference Jacobian of the residual at ``w`` (residual ``r``, the
        components just stepped with it), one trial per lagged input; the components end at
        the last perturbed trial.  With ``skip_exogenous``, the lagged inputs whose source
        outputs no perturbation of the first build changed (``exogenous``: functions of
        time alone, such as the track's curvature and cant) get no trial in later builds:
        their rows are those of the identity, so Newton sets them to their sources' values
        whatever their columns hold, and their columns are taken as the identity's.  A
        later build that sees such an output change marks it endogenous again."""
        ex = self.exchange
        y0 = ex.values[self._src].copy()
        f0 = self._forward.copy()
        last = None
        changed = np.zeros(self.n, dtype=bool)
        skip = self.exogenous if (self.skip_exogenous and self.jacobian is not None) else None
        jac = np.eye(self.n) if skip is not None else np.zeros((self.n, self.n))
        for k in range(self.n):
            if skip is not None and skip[k]:
                continue
            dk = 1e-6 * max(abs(w[k]), self._scale[k]) + 1e3 * self._atol[k]
            wk = w.copy()
            wk[k] += dk
            rk = self._trial(states, t, h, wk)
            jac[:, k] = (rk - r) / dk
            self.effect_jacobian[:, k] = (self._forward - f0) / dk
            changed |= ex.values[self._src] != y0
            self.jacobian_trials += 1
            last = (wk, rk)
        self.exogenous = ~changed if skip is None else self.exogenous & ~changed
        self._exo = np.flatnonzero(self.exogenous)
        self._src_exo = self._src[self._exo]
        self.jacobian = jac
        self._inverse = None
        self._jacobian_step = h
        self.jacobian_builds += 1
        self._trusted = True
        return last

    def _unmark_changed(self, fixed: np.ndarray) -> None:
        """Mark endogenous again the exogenous lagged inputs whose sources' values differ
        from ``fixed`` (their values at the first trial of this step): an iterate changed
        them (a contact that was open in the first build, say)."""
        exo = self._exo
        if kernels.any_moved(self.exchange.values, self._src_exo, fixed):
            moved = self.exchange.values[self._src_exo] != fixed
            self.exogenous[exo[moved]] = False
            self._exo = exo = np.flatnonzero(self.exogenous)
            self._src_exo = self._src[exo]
        return exo.size > 0

    def _broyden(self, dw: np.ndarray, dr: np.ndarray, df: np.ndarray) -> None:
        """Broyden's rank-one update J += (dr - J dw) v^T / (v^T dw), in place: v = dw (the
        least change of J in the Frobenius norm), or with ``scaled_broyden`` v = dw / a**2
        with a the absolute tolerances (the least change of J measured in tolerances, so
        that the velocities' large numbers do not make the update one of them alone); the
        effect criterion's G the same way, and the kept inverse by Sherman-Morrison
        (``implicit_kernels.broyden``; dropped where that is ill-conditioned)."""
        inverse = self._inverse
        status = kernels.broyden(self.jacobian, self.effect_jacobian,
                                 self.jacobian if inverse is None else inverse,
                                 inverse is not None, dw, dr, df, self._divisor, self._effect)
        if status == 2:
            self._inverse = None
        elif status == 1:
            self._inverse_updates += 1


#: Broyden updates of the kept inverse after which it is computed again from the Jacobian
INVERSE_REFRESH = 64
#: no rows: the autoregressive predictor not (yet) in use
_NO_ROWS = np.zeros(0, dtype=np.int64)
#: weight of the past in the polynomial predictor's running squared error (about the last
#: ten steps count)
PREDICTOR_MEMORY = 0.9
