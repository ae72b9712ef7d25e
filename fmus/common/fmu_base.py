"""One pythonfmu base class that turns any railcosim ``Model`` into a co-simulation FMU.

The wrapper is thin: it registers every parameter, input and output of the model with
its unit and description, integrates the model over each communication step with a
fixed-step solver (``solver.method``, ``solver.step``: explicit RK4, or a linearly
implicit Rosenbrock-W method for the stiff creep modes with its Jacobian's form and refresh
interval ``solver.jacobian``, ``solver.jacobian_interval``, see ``integrators``), realises
higher-order coupling by extrapolating or interpolating its own inputs
(``coupling.input_order``, ``coupling.step_end_inputs``, see ``input_history``), writes a
modelDescription that ``fmpy.validation.validate_fmu`` accepts, and saves/restores/serialises
its whole integrator state (the Rosenbrock-W Jacobian and its time stamp included).

The modelDescription states what the model declares: ``min``/``max`` of every numeric
parameter with a finite bound (``Parameter.low``, ``high``; the start values are the
defaults, within them), a ``<DefaultExperiment>`` (startTime 0, stepSize
``Model.default_step``, stopTime ``Model.default_stop_time`` where the model has one), the
``dependencies`` of every output on the inputs it feeds through directly
(``Model.output_dependencies``; ``""`` for an output of the state alone) and the
``<InitialUnknowns>`` FMI 2.0 requires (every output, initial="calculated", with no
dependencies listed: in Initialization Mode they may depend on every parameter and input).

Errors.  railcosim's FMI export layer (master/fmi2_export) maps a Python exception escaping
a callback to fmi2Error with its message logged and keeps the instance for fmi2Terminate and
fmi2FreeInstance; pythonfmu 0.7.0's own binary (the build's fallback without a C compiler)
makes every such exception fmi2Fatal.  What each bad value meets:

* a bad parameter is logged with status fmi2Error, naming the parameter, its value and
  its allowed range, and ``fmi2ExitInitializationMode`` then fails (fmi2Error); so does a
  parameter set whose initial state or outputs are not finite (the message names the state
  or output and the parameters that differ from their defaults);
* a non-finite input (NaN, +inf, -inf) is refused where it is set: ``fmi2SetReal`` logs
  "input 'name' = nan is not finite ..." with status fmi2Error and fails (InputError,
  fmi2Error), and that call changes no value, so the instance keeps the inputs it had.  The
  check is in the set, not at the next step, so that the host learns which call and which
  variable were wrong, and no non-finite value ever reaches the model (an output with
  direct feed-through is evaluated at the next fmi2GetReal, before any step);
* an exception or a non-finite state or output inside a step (a finite but extreme input,
  -1e30 N, can overflow the integrator) is logged with status fmi2Error, naming the cause
  and the inputs that changed since the last good communication point (largest magnitude
  first), and ``fmi2DoStep`` returns fmi2Discard; the state stays at the last good
  communication point and no NaN reaches an output;
* outputs that cannot be evaluated at a communication point (fmi2GetReal after an extreme
  input) keep their last finite values, with a warning logged naming the output.

Every evaluation of the model runs under ``numpy.errstate(all="ignore")``: overflow and
invalid operations are caught by the finiteness checks above and reported through the FMI
logger, never as numpy warnings on the host's stderr.
"""

from __future__ import annotations

import math
import os
import pickle
import sys
import time
from typing import Any
from xml.etree.ElementTree import Element, SubElement

import numpy as np
from pythonfmu import Fmi2Slave
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Causality, Fmi2Initial, Fmi2Status, Fmi2Variability
from pythonfmu.variables import Boolean, Integer, Real, String

from .fmi_access import FastRealAccess
from .input_history import InputHistory
from .integrators import (METHODS, RHS_PER_STEP, ROSENBROCK_METHODS, DenseW, SecondOrderW,
                          fd_columns, integrate_explicit, integrate_rosenbrock,
                          rosenbrock_w_step)
from .model import Model, Parameter, ParameterError, Variable
from .units import UNITS, check_unit


#: [s] two communication points closer than this are the same instant (the round-off of
#: t differs between hosts: libcosim counts whole nanoseconds)
TIME_TOLERANCE = 1e-9


class InputError(ValueError):
    """A value refused by fmi2SetReal (a non-finite input); the message names it."""


#: Parameters every FMU has in addition to its model's.
SOLVER_PARAMETERS = (
    Parameter("solver.method", "rk4", "1",
              "Fixed-step integrator inside the FMU: explicit rk4, heun, euler, or the "
              "linearly implicit Rosenbrock-W ros2 (Verwer et al. 1999, order 2) and "
              "ros34pw2 (Rang & Angermann 2005, order 3), which damp the stiff creep modes "
              "at a step of the communication step (integrators module docstring)",
              choices=(*METHODS, *ROSENBROCK_METHODS)),
    Parameter("solver.step", 1e-4, "s",
              "Largest internal integration step; each communication step is split into "
              "equal steps no longer than this", low=1e-8, high=1.0),
    Parameter("solver.jacobian", "damping", "1",
              "Jacobian of a Rosenbrock-W method, by forward differences at the start of a "
              "communication step: 'damping' d(acceleration)/d(rate) only (one column per "
              "rate state), 'mechanical' also d(acceleration)/d(position) (one column per "
              "state), 'full' every row and column (a dense solve)",
              choices=("damping", "mechanical", "full")),
    Parameter("solver.jacobian_interval", 0.01, "s",
              "Simulated time between refreshes of a Rosenbrock-W method's Jacobian, taken "
              "at the accepted state and the inputs of the last good communication point "
              "(the same for every trial of a step); 0 refreshes it at every communication "
              "point.  The peak guiding force of y32_defect_4.6mm (ros34pw2, 0.5 ms) is the "
              "same to 1e-5 from 0 to 0.2 s (benchmarks/integrators.py)", low=0.0, high=1e3),
    Parameter("coupling.input_order", 0, "1",
              "Degree of the polynomial through the inputs of the last communication "
              "points used over a step: 0 hold, 1 linear, 2 quadratic", low=0, high=2),
    Parameter("coupling.step_end_inputs", "", "1",
              "Comma-separated inputs whose value set before doStep(t, h) belongs to "
              "t + h (Gauss-Seidel inputs from components stepped earlier); '*' for all"),
)

#: Variables every FMU has for benchmarks (causality local): name, unit, description
DIAGNOSTICS = (
    Variable("diagnostics.model_time", "s", "Wall-clock time spent integrating the model "
             "since instantiation (for benchmarks)"),
    Variable("diagnostics.rhs_calls", "1", "Number of evaluations of the model's derivatives "
             "since instantiation (for benchmarks)"),
)

_SOLVER_NAMES = frozenset(p.name for p in SOLVER_PARAMETERS)
_FMI_TYPES = {"real": Real, "integer": Integer, "boolean": Boolean, "string": String}


class ModelSlave(FastRealAccess, Fmi2Slave):
    """Co-simulation FMU around ``model_class`` (set by each concrete FMU)."""

    model_class: type[Model] = Model
    author = "railcosim"
    license = "MIT"
    version = "0.1.0"

    def __init__(self, **kwargs):
        _compensate_module_dict_reference(type(self))
        super().__init__(**kwargs)
        proto = self.model_class()
        self.description = proto.description
        self.default_experiment = DefaultExperiment(
            start_time=0.0, stop_time=self.model_class.default_stop_time,
            step_size=self.model_class.default_step)
        self._proto = proto
        self._pspecs: dict[str, Parameter] = {}
        self._pvals: dict[str, Any] = {}
        self._units: dict[int, str] = {}
        for spec in (*self.model_class.parameter_specs(), *SOLVER_PARAMETERS):
            self._register_parameter(spec)

        self._u = proto.default_inputs()
        self._u_good = self._u.copy()    # the inputs of the last good communication point
        self._y = np.zeros(len(proto.output_specs))
        self._input_of: dict[int, int] = {}   # value reference -> input index
        for i, v in enumerate(proto.input_specs):
            var = self._register_real(v.name, v.unit, v.description, Fmi2Causality.input,
                                      getter=_item_getter(self, "_u", i),
                                      setter=_item_setter(self, "_u", i), start=v.start)
            self._input_of[var.value_reference] = i
        for i, v in enumerate(proto.output_specs):
            self._register_real(v.name, v.unit, v.description, Fmi2Causality.output,
                                getter=_output_getter(self, i), initial=Fmi2Initial.calculated)
        self._model_time = 0.0
        self._rhs_calls = 0.0
        for spec, attr in zip(DIAGNOSTICS, ("_model_time", "_rhs_calls")):
            var = Real(spec.name, causality=Fmi2Causality.local,
                       variability=Fmi2Variability.continuous, description=spec.description,
                       getter=lambda a=attr: getattr(self, a))
            self.register_variable(var)
            self._units[var.value_reference] = spec.unit
        self._calculated_key = None
        self._calculated: dict[str, float] = {}
        for v in proto.calculated_parameter_specs():
            self._register_calculated(v)
        self._model: Model | None = None
        self._x = np.zeros(0)
        self._t = 0.0
        self._dirty = True
        self._history: InputHistory | None = None
        self._begun = False            # the model's discrete state has its start point

    # -- registration ------------------------------------------------------------------
    def _set_parameter(self, name: str, value) -> None:
        """Set one parameter's value: a new dict, never the old one changed in place, so
        that an FMU state holds the parameters by reference (``_get_fmu_state``)."""
        self._pvals = {**self._pvals, name: value}

    def _register_parameter(self, spec: Parameter) -> None:
        self._pspecs[spec.name] = spec
        self._pvals[spec.name] = spec.default
        cls = _FMI_TYPES[spec.kind]
        desc = f"{spec.description}; allowed: {spec.allowed()}" \
            if spec.kind != "string" or spec.choices else spec.description
        var = cls(spec.name, causality=Fmi2Causality.parameter,
                  variability=Fmi2Variability.fixed, initial=Fmi2Initial.exact,
                  description=desc,
                  getter=lambda n=spec.name: self._pvals[n],
                  setter=lambda v, n=spec.name: self._set_parameter(n, v))
        self.register_variable(var)
        if spec.kind in ("real", "integer"):
            self._units[var.value_reference] = check_unit(spec.unit, spec.name)

    def _register_calculated(self, spec: Variable) -> None:
        """A calculatedParameter of the model (``Model.calculated_parameters``): variability
        fixed, initial calculated, readable in Initialization Mode from the parameters set
        so far (and listed in ``<InitialUnknowns>``)."""
        var = Real(spec.name, causality=Fmi2Causality.calculatedParameter,
                   variability=Fmi2Variability.fixed, initial=Fmi2Initial.calculated,
                   description=spec.description,
                   getter=lambda n=spec.name: self._calculated_value(n))
        self.register_variable(var)
        self._units[var.value_reference] = check_unit(spec.unit, spec.name)

    def _calculated_value(self, name: str) -> float:
        """The calculated parameter ``name`` [SI] of the model built from the parameters
        set so far (computed once per parameter set; NaN when they do not build a model:
        fmi2ExitInitializationMode reports why)."""
        key = tuple(sorted(self._pvals.items()))
        if key != self._calculated_key:
            try:
                with np.errstate(all="ignore"):
                    model = self.model_class({n: self._pspecs[n].check(v)
                                              for n, v in self._pvals.items()
                                              if n not in _SOLVER_NAMES})
                    self._calculated = model.calculated_parameters()
            except Exception as err:  # noqa: BLE001 - reported, the value is NaN
                self.log(f"calculated parameter '{name}' not evaluated "
                         f"({type(err).__name__}: {err})", Fmi2Status.warning)
                self._calculated = {}
            self._calculated_key = key
        return self._calculated.get(name, math.nan)

    def _register_real(self, name, unit, description, causality, getter, setter=None,
                       start=None, initial=None) -> Real:
        var = Real(name, causality=causality, variability=Fmi2Variability.continuous,
                   description=description, getter=getter, setter=setter, initial=initial)
        if start is not None:
            var.start = start
        self.register_variable(var)
        self._units[var.value_reference] = check_unit(unit, name)
        return var

    # -- FMI callbacks -----------------------------------------------------------------
    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._t = float(start_time)

    def exit_initialization_mode(self):
        try:
            values = {n: self._pspecs[n].check(v) for n, v in self._pvals.items()}
            model_params = {n: v for n, v in values.items() if n not in _SOLVER_NAMES}
            with np.errstate(all="ignore"):
                model = self.model_class(model_params)
                x0 = np.asarray(model.initial_state(), dtype=float)
                y0 = np.asarray(model.outputs(self._t, x0, self._u), dtype=float)
            self._check_initial(model, x0, y0, values)
            step_end = self._parse_step_end(values["coupling.step_end_inputs"], model)
        except ParameterError as err:
            self.log(str(err), Fmi2Status.error)
            raise
        self._pvals = {**self._pvals, **values}      # a new dict (``_set_parameter``)
        self._model = model
        self._step_rule = METHODS.get(values["solver.method"])
        # the whole integration of a doStep in one kernel call where the model hands its
        # derivatives kernel; RAILCOSIM_COMPILED_LOOP=0 keeps the Python loop (the reference)
        self._compiled_loop = os.environ.get("RAILCOSIM_COMPILED_LOOP", "1").strip().lower() \
            not in ("0", "off", "false", "no")
        self._rosenbrock = ROSENBROCK_METHODS.get(values["solver.method"])
        self._jac_kind = values["solver.jacobian"]
        self._jac_interval = values["solver.jacobian_interval"]
        self._rate_pairs = model.rate_pairs()
        self._jac = None            # (stamp t [s], damping, stiffness, full) or None
        self._jac_memo = None       # (key, Jacobian): the last one computed, for every trial
        self._w_memo = None         # (Jacobian, dt, solve) of the last step length
        self._max_step = values["solver.step"]
        self._x = x0
        self._history = InputHistory(len(self._u), step_end, values["coupling.input_order"])
        self._history.seed(self._t, self._u)
        self._u_good = self._u.copy()
        self._y = y0
        self._dirty = False
        self._begun = False

    def _check_initial(self, model: Model, x0: np.ndarray, y0: np.ndarray,
                       values: dict[str, Any]) -> None:
        """ParameterError if the parameters, each within its range, give a non-finite initial
        state or output (naming it, the parameters that differ from their defaults and the
        inputs set in Initialization Mode)."""
        for what, vec, specs in (("initial state", x0, model.state_specs),
                                 ("initial output", y0, model.output_specs)):
            bad = ~np.isfinite(vec)
            if bad.any():
                changed = [f"'{n}' = {v!r}" for n, v in values.items()
                           if v != self._pspecs[n].default]
                raise ParameterError(
                    f"{what} '{specs[int(np.argmax(bad))].name}' = {float(vec[bad][0])!r} is not "
                    f"finite with these parameters (those set: "
                    f"{', '.join(changed) or 'none, all defaults'}); "
                    + self._changed_inputs(model.default_inputs(), "from their start values"))

    def do_step(self, current_time, step_size):
        if self._model is None:
            self.log("doStep called before a successful initialisation", Fmi2Status.error)
            return False
        start = time.perf_counter()
        # the first step adds its start point to the discrete state before integrating; a
        # failure then undoes it (later steps touch it only after every check)
        first = None if self._begun else self._model.discrete_state()
        try:
            with np.errstate(all="ignore"):   # non-finite results are caught and reported
                failure = self._advance(float(current_time), float(step_size))
        except Exception as err:  # noqa: BLE001 - any model failure becomes an FMI error
            failure = f"{type(err).__name__} in the step from t = {current_time:.9g} s: {err}"
        finally:
            self._model_time += time.perf_counter() - start
        if failure is None:
            return True
        if first is not None:
            self._model.set_discrete_state(first)
            self._begun = False
        self.log(f"{failure}; {self._changed_inputs()}", Fmi2Status.error)
        return False

    def set_real(self, vrs, values):
        if not all(map(math.isfinite, values)):
            self._refuse_non_finite_inputs(vrs, values)
        super().set_real(vrs, values)
        self._dirty = True

    def _refuse_non_finite_inputs(self, vrs, values) -> None:
        """InputError (each input logged with status fmi2Error) if ``values`` set a
        non-finite value to an input; nothing of the call is set then.  A non-finite
        parameter is set and refused, with its range, by fmi2ExitInitializationMode."""
        specs = self._proto.input_specs
        bad = [(self._input_of[vr], v) for vr, v in zip(vrs, values)
               if not math.isfinite(v) and vr in self._input_of]
        if not bad:
            return
        messages = [f"input '{specs[i].name}' = {float(v)!r} is not finite; fmi2SetReal "
                    f"refused it and set no value (the input keeps {float(self._u[i])!r} "
                    f"{specs[i].unit})" for i, v in bad]
        for msg in messages:
            self.log(msg, Fmi2Status.error)
        raise InputError(messages[0])

    def get_real(self, vrs):
        self._current_outputs()
        return super().get_real(vrs)

    def _current_outputs(self) -> None:
        """Bring the outputs up to date before a read (also fmi_access's fast get)."""
        if self._model is None:
            self._provisional_outputs()
        elif self._dirty:
            self._refresh_outputs()

    def log(self, msg, status=Fmi2Status.ok, category=None, debug=None):
        # the host's logger treats the message as a printf format
        super().log(str(msg).replace("%", "%%"), status, category)

    # -- integration -------------------------------------------------------------------
    def _advance(self, t: float, h: float) -> str | None:
        """Integrate over [t, t + h]; None when done, else why not (the state kept).  The
        model's discrete state advances at the accepted end point (``Model.end_step``; at the
        first step the start point comes first, as the outputs at the start showed it);
        the end point after every check, so a failed step never reaches it.

        A model that hands its derivatives kernel (``derivatives_kernel``: dx/dt =
        kernel(*arguments, x, u)) is integrated over the whole step in one kernel call
        (``integrators.integrate_explicit``, ``integrate_rosenbrock``: the step rules and the
        input interpolation inside, the same arithmetic as the Python loop, which stays for
        the other models and with ``RAILCOSIM_COMPILED_LOOP=0``)."""
        model, hist = self._model, self._history
        u_now = self._u.copy()
        hist.begin_step(t, h, u_now)
        if not self._begun:
            model.end_step(t, self._x, hist.evaluate(t, u_now))
        n = max(1, math.ceil(h / self._max_step - 1e-9))
        dt = h / n
        x = self._x
        if model.n_states:
            def rhs(tau, xx):
                return model.derivatives(tau, xx, hist.evaluate(tau, u_now))
            handed = getattr(model, "derivatives_kernel", None) if self._compiled_loop else None
            method = self._rosenbrock
            if handed is not None:         # the whole loop in one kernel call
                f, arguments = handed
                inputs = hist.kernel_arguments(u_now)
                if method is None:
                    x = integrate_explicit(self._pvals["solver.method"], f, arguments, inputs,
                                           t, dt, n, x)
                else:
                    x = integrate_rosenbrock(method, self._w_solve(t, dt), f, arguments,
                                             inputs, t, dt, n, x)
            elif method is None:
                step = self._step_rule
                for j in range(n):
                    x = step(rhs, t + j * dt, x, dt)
            else:
                solve = self._w_solve(t, dt)
                for j in range(n):
                    x = rosenbrock_w_step(method, rhs, t + j * dt, x, dt, solve)
            self._rhs_calls += n * RHS_PER_STEP[self._pvals["solver.method"]]
            bad = ~np.isfinite(x)
            if bad.any():
                name = model.state_specs[int(np.argmax(bad))].name
                return (f"state '{name}' became non-finite in the step from t = {t:.9g} s "
                        f"(h = {h:g} s); state kept at t = {t:.9g} s")
        t_end = t + h
        u_end = hist.evaluate(t_end, u_now)
        y = np.asarray(model.outputs(t_end, x, u_end), dtype=float)
        if not np.all(np.isfinite(y)):
            name = model.output_specs[int(np.argmax(~np.isfinite(y)))].name
            return (f"output '{name}' became non-finite at t = {t_end:.9g} s; state kept "
                    f"at t = {t:.9g} s")
        model.end_step(t_end, x, u_end)
        self._begun = True
        self._x, self._t, self._y = x, t_end, y
        self._u_good = u_now
        self._dirty = False
        return None

    def _w_solve(self, t: float, dt: float):
        """The linear solve ``(I/(dt gamma) - J)^-1`` of the Rosenbrock-W method for the
        step from ``t`` [s] with internal steps ``dt`` [s].

        The Jacobian J is refreshed when ``solver.jacobian_interval`` has passed since the
        stamp of the one held (which the FMU state saves): by forward differences of the
        derivatives at the accepted state and the inputs of the last good communication
        point, quantities that every trial of the step shares, so that a step repeated from
        a restored state with the same inputs is bit for bit the first.  The last one
        computed is remembered by that point (time, state and inputs, bitwise), so the
        trials after the first do not pay for it again.  Times within ``TIME_TOLERANCE`` of
        the refresh time count as reached: hosts differ in the round-off of t (libcosim counts
        whole nanoseconds), and a refresh must not move by a step with it."""
        jac = self._jac
        if jac is None or not t < jac[0] + self._jac_interval - TIME_TOLERANCE:
            key = (t, self._x.tobytes(), self._u_good.tobytes(), self._jac_kind)
            memo = self._jac_memo
            if memo is not None and memo[0] == key:
                jac = memo[1]
            else:
                jac = self._jacobian(t, self._x, self._u_good.copy())
                self._jac_memo = (key, jac)
            self._jac = jac
        memo = self._w_memo
        if memo is not None and memo[0] is jac and memo[1] == dt:
            return memo[2]
        gamma = self._rosenbrock.gamma
        if jac[3] is not None:
            solve = DenseW(jac[3], dt, gamma)
        else:
            coords, rates = self._rate_pairs
            solve = SecondOrderW(len(self._x), coords, rates, jac[2], jac[1], dt, gamma)
        self._w_memo = (jac, dt, solve)
        return solve

    def _jacobian(self, t: float, x: np.ndarray, u: np.ndarray) -> tuple:
        """(t, damping C = da/dv, stiffness K = da/dq or None, full J or None) at (t [s],
        x, u) by forward differences (``integrators.fd_columns``), per ``solver.jacobian``."""
        model = self._model

        def f(tau, xx):
            return model.derivatives(tau, xx, u)
        coords, rates = self._rate_pairs
        kind = self._jac_kind
        if kind == "full":
            full, calls = fd_columns(f, t, x, np.arange(len(x)))
            self._rhs_calls += calls
            return (t, None, None, full)
        columns = rates if kind == "damping" else np.concatenate([coords, rates])
        block, calls = fd_columns(f, t, x, columns, rows=rates)
        self._rhs_calls += calls
        if kind == "damping":
            return (t, block, None, None)
        return (t, block[:, len(coords):], block[:, :len(coords)], None)

    def _changed_inputs(self, reference: np.ndarray | None = None,
                        since: str = "since the last good communication point",
                        most: int = 3) -> str:
        """The inputs that differ from ``reference`` (those of the last good communication
        point), the largest in magnitude first (the likely cause of a failed step), as
        message text."""
        reference = self._u_good if reference is None else reference
        changed = np.flatnonzero(self._u != reference)
        if not changed.size:
            return f"no input changed {since}"
        specs = self._proto.input_specs
        order = sorted(changed, key=lambda i: -abs(self._u[i]))
        named = ", ".join(f"'{specs[i].name}' = {float(self._u[i])!r} {specs[i].unit}"
                          for i in order[:most])
        more = f" and {len(order) - most} more" if len(order) > most else ""
        return f"inputs changed {since} (largest first): {named}{more}"

    def _provisional_outputs(self) -> None:
        """Outputs in initialisation mode, from the initial state of the parameters set so
        far (bad parameters are reported by fmi2ExitInitializationMode, not here)."""
        try:
            with np.errstate(all="ignore"):
                model = self.model_class({n: self._pspecs[n].check(v)
                                          for n, v in self._pvals.items()
                                          if n not in _SOLVER_NAMES})
                y = np.asarray(model.outputs(self._t, model.initial_state(), self._u),
                               dtype=float)
        except Exception:  # noqa: BLE001
            return
        if np.all(np.isfinite(y)):
            self._y = y

    def _refresh_outputs(self) -> None:
        """The outputs at the current point and inputs; where they cannot be evaluated
        (an extreme input) the last finite ones are kept, with a warning logged."""
        self._dirty = False
        try:
            with np.errstate(all="ignore"):
                y = np.asarray(self._model.outputs(self._t, self._x, self._u), dtype=float)
        except Exception as err:  # noqa: BLE001 - reported, the outputs kept
            self.log(f"outputs at t = {self._t:.9g} s not evaluated ({type(err).__name__}: "
                     f"{err}); the last finite outputs kept; {self._changed_inputs()}",
                     Fmi2Status.warning)
            return
        bad = ~np.isfinite(y)
        if bad.any():
            name = self._model.output_specs[int(np.argmax(bad))].name
            self.log(f"output '{name}' at t = {self._t:.9g} s is not finite; the last "
                     f"finite outputs kept; {self._changed_inputs()}", Fmi2Status.warning)
            return
        self._y = y

    @staticmethod
    def _parse_step_end(text: str, model: Model) -> np.ndarray:
        mask = np.zeros(len(model.input_specs), dtype=bool)
        text = text.strip()
        if text == "*":
            mask[:] = True
        elif text:
            for name in (s.strip() for s in text.split(",")):
                if name not in model._input_index:
                    raise ParameterError(
                        f"parameter 'coupling.step_end_inputs' names '{name}', which is not "
                        f"an input of {model.name}")
                mask[model.input_index(name)] = True
        return mask

    # -- FMU state -----------------------------------------------------------------------
    def _get_fmu_state(self) -> tuple:
        """The whole state as one tuple (``_set_fmu_state`` reads it by position: a tuple
        is built and read faster than a dict, on every step of an implicit solve): the
        parameters, inputs, outputs, continuous state, time [s], outputs-stale flag, inputs
        of the last good point, input history, the model's discrete state, whether it has
        its start point, the Rosenbrock-W Jacobian.  The arrays are copies: ``_u`` is set
        in place by fmi2SetReal; the parameters' dict is shared, for it is never changed in
        place (``_set_parameter``: a state restores the parameters it was saved with without
        copying ~100 entries on every step of an implicit solve)."""
        return (self._pvals, self._u.copy(), self._y.copy(), self._x.copy(), self._t,
                self._dirty, self._u_good.copy(),
                None if self._history is None else self._history.get_state(),
                None if self._model is None else self._model.discrete_state(),
                self._begun, getattr(self, "_jac", None))

    def _set_fmu_state(self, state: tuple) -> None:
        """Restore a state of ``_get_fmu_state`` (its arrays copied again: the state may be
        restored once more; the parameters' dict shared, never changed in place)."""
        pvals, u, y, x, t, dirty, u_good, history, discrete, begun, jac = state
        self._pvals = pvals
        self._u, self._y, self._x, self._u_good = u.copy(), y.copy(), x.copy(), u_good.copy()
        self._t, self._dirty = t, dirty
        # the diagnostics counters keep counting across a restore: they measure work done
        if self._history is not None and history is not None:
            self._history.set_state(history)
        if self._model is not None:
            self._model.set_discrete_state(discrete)
        self._begun = begun
        self._jac = jac

    @staticmethod
    def _fmu_state_to_bytes(state: dict) -> bytes:
        return pickle.dumps(state, protocol=pickle.HIGHEST_PROTOCOL)

    @staticmethod
    def _fmu_state_from_bytes(data: bytes) -> dict:
        return pickle.loads(data)

    # -- modelDescription ----------------------------------------------------------------
    def to_xml(self, model_options: dict[str, str] | None = None) -> Element:
        options = {"canGetAndSetFMUstate": True, "canSerializeFMUstate": True,
                   "canHandleVariableCommunicationStepSize": True,
                   "needsExecutionTool": True}
        options.update(model_options or {})
        root = super().to_xml(options)
        variables = root.find("ModelVariables").findall("ScalarVariable")
        used = set()
        for sv in variables:
            vr = int(sv.get("valueReference"))
            unit = self._units.get(vr)
            typ = sv[0]
            if unit is not None and typ.tag in ("Real",):
                typ.set("unit", unit)
                used.add(unit)
            spec = self._pspecs.get(sv.get("name"))
            if spec is not None and sv.get("causality") == "parameter":
                _set_range(typ, spec)
        _insert_unit_definitions(root, sorted(used))
        structure = root.find("ModelStructure")
        outputs = structure.find("Outputs")
        if outputs is not None:
            self._write_dependencies(outputs, variables)
        unknowns = [] if outputs is None else [int(u.get("index"))
                                                for u in outputs.findall("Unknown")]
        # FMI 2.0: the outputs and the calculatedParameters, ascending index
        unknowns += [k for k, sv in enumerate(variables, start=1)
                     if sv.get("causality") == "calculatedParameter"]
        if unknowns:
            initial = SubElement(structure, "InitialUnknowns")
            for index in sorted(unknowns):
                SubElement(initial, "Unknown", attrib={"index": str(index)})
        return root

    def _write_dependencies(self, outputs: Element, variables: list[Element]) -> None:
        """``dependencies`` of every output: the indices (1-based, ascending) of the
        inputs it feeds through, from ``Model.output_dependencies`` (left out, FMI's "every
        input", for a model that declares none)."""
        deps = self._proto.output_dependencies()
        if deps is None:
            return
        index = {sv.get("name"): k for k, sv in enumerate(variables, start=1)}
        for unknown in outputs.findall("Unknown"):
            name = variables[int(unknown.get("index")) - 1].get("name")
            unknown.set("dependencies", " ".join(str(i) for i in
                                                 sorted(index[n] for n in deps[name])))


#: References that balance pythonfmu 0.7.0's extra Py_DECREF of the FMU script's module dict
_MODULE_DICT_REFERENCES: list = []


def _compensate_module_dict_reference(cls) -> None:
    """Keep the FMU script's module dict alive across instantiations.

    pythonfmu 0.7.0's ``findClass`` (PySlaveInstance.cpp) releases the borrowed reference
    that ``PyModule_GetDict`` returns, once per ``fmi2Instantiate``.  A script whose module
    dict has few other holders is freed after a few instances and the next
    ``fmi2Instantiate`` crashes the host.  One extra reference per instance balances it.
    """
    module = sys.modules.get(cls.__module__)
    if module is not None:
        _MODULE_DICT_REFERENCES.append(module.__dict__)


def _set_range(typ: Element, spec: Parameter) -> None:
    """``min``/``max`` of a Real or Integer parameter's type element from its finite
    bounds, and its start written exactly (pythonfmu writes 16 digits; the shortest
    round-trip text keeps it the default and within the bounds)."""
    if spec.kind not in ("real", "integer"):
        return
    text = repr if spec.kind == "real" else (lambda v: str(int(v)))
    convert = float if spec.kind == "real" else int
    for attr, bound in (("min", spec.low), ("max", spec.high)):
        if math.isfinite(bound):
            typ.set(attr, text(convert(bound)))
    if typ.get("start") is not None:
        typ.set("start", text(convert(spec.default)))


def _insert_unit_definitions(root: Element, units: list[str]) -> None:
    if not units:
        return
    defs = Element("UnitDefinitions")
    for unit in units:
        node = SubElement(defs, "Unit", attrib={"name": unit})
        exps = UNITS[unit]
        if exps:
            SubElement(node, "BaseUnit", attrib={k: str(v) for k, v in exps.items()})
    # FMI 2.0 element order: CoSimulation, UnitDefinitions, TypeDefinitions, LogCategories...
    index = list(root).index(root.find("CoSimulation")) + 1
    root.insert(index, defs)


def _item_getter(obj, attr, i):
    return lambda: getattr(obj, attr)[i]


def _item_setter(obj, attr, i):
    def setter(value):
        getattr(obj, attr)[i] = value
    return setter


def _output_getter(obj, i):
    return lambda: obj._y[i]
