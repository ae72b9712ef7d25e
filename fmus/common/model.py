"""Plain-Python submodel interface shared by every railcosim component.

A submodel is a first-order ODE with inputs and outputs::

    dx/dt = derivatives(t, x, u)
    y     = outputs(t, x, u)

described by four tuples of specifications: ``parameter_specs``, ``state_specs``,
``input_specs`` and ``output_specs``.  Nothing here imports FMI: the same object is
integrated inside an FMU (``railcosim.fmus.common.fmu_base``), assembled with others into one
monolithic ODE and linearised for eigenvalue analysis.  Where it needs one, a model also
has a discrete state advanced at the end of each accepted step (``end_step``,
``discrete_state``, ``set_discrete_state``; e.g. the buffer of a sliding mean over track),
which shapes outputs only.

Every model also declares its structure publicly, for an analysis that works on the
assembled equations (steady states, linearisations) without knowing a model's internals:

* ``role`` (class attribute): what the model is in a vehicle-track system, one of
  ``ROLES``;
* ``state_groups()``: named slices of the state vector, each of a kind of ``STATE_KINDS``
  (positions, their velocities, wheel spin angles and rates, the train's travel and speed),
  covering every state exactly once;
* ``analysis_inputs`` (class attribute): the inputs a steady-state or linear analysis may
  drive (left unconnected in a co-simulation), e.g. ``"train.external_force"``;
* ``coordinate_masses()``: per state, the mass [kg] or inertia [kg.m2] of the coordinate
  that state is the position or spin angle of (0 for every other state), declared by
  ``_declare_coordinate_masses`` from the model's own parameters: the diagonal of the
  mass matrix, so that 0.5 v^T M v is the kinetic energy of the motion relative to the
  model's reference frame (v the rates of the positions, ``rates_of``).

The base class checks the role, state groups and analysis inputs when a model is built,
the coordinate masses when they are first read.

Two more declarations serve a foreign FMI host (``ModelSlave`` writes them into the
modelDescription):

* ``output_dependencies()``: for every output the inputs it depends on directly (its
  direct feed-through), declared by ``_declare_output_dependencies``; an output computed
  from the state (and time) alone depends on none.  A host's Gauss-Seidel ordering and
  algebraic-loop detection read it from ``<ModelStructure><Outputs>``;
* ``default_step`` and ``default_stop_time`` (class attributes): the communication step
  the model is meant to be coupled with and the length of its natural experiment (the
  FMU's ``<DefaultExperiment>``).

and one more serves the system a model is part of:

* ``calculated_parameters()``: quantities the model computes from its parameters alone
  when it is set up (name -> value, SI), declared by ``_declare_calculated_parameters``
  (``Variable`` specifications, fixed for every parameter value), e.g. the static wheel
  forces of a bogie on its rails.  The FMU publishes them as FMI 2.0 calculatedParameters
  (variability fixed, initial calculated: readable in Initialization Mode once the
  parameters are set); the master binds each to the parameter of the same name of a
  component the model is connected to (``railcosim.master.system.parameter_bindings``).

All quantities are SI; every specification carries its unit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np


class ParameterError(ValueError):
    """A parameter value outside its allowed range or set of choices."""


class StructureError(TypeError):
    """A model's declared structure (role, state groups, analysis inputs) is inconsistent."""


#: what a model is in a vehicle-track system (``Model.role``)
ROLES = {
    "carbody": "a car body on its bogies: secondary suspension, the train's motion",
    "bogie": "a bogie frame on its wheelsets, with the wheel-rail contact",
    "track": "the rails under the axles of a vehicle",
    "exciter": "prescribed forces or motion that drive another model",
    "test": "a test model of the co-simulation machinery or a closed-form case",
}

#: kinds of state groups (``StateGroup.kind``) and what a steady state makes of them
STATE_KINDS = {
    "position": "generalised coordinates [m, rad]; at rest in a steady state",
    "velocity": "the rates of a position group (``rate_of``); zero in a steady state, their "
                "derivatives are accelerations",
    "spin": "wheel spin angles about the axle on top of the nominal rolling [rad], per axle "
            "the left then the right wheel; in a steady state they grow at constant rates",
    "spin_rate": "the rates of a spin group (``rate_of``) [rad/s]; constant in a steady state",
    "travel": "the train's position along the track [m]; grows at the speed",
    "speed": "the train's running speed (rate of a travel group) [m/s]; held in a steady state",
}
#: kinds that are the rates of another group, and the kind of that group
RATE_KINDS = {"velocity": "position", "spin_rate": "spin", "speed": "travel"}


@dataclass(frozen=True)
class StateGroup:
    """Consecutive states of a model that are of one kind.

    Parameters
    ----------
    name : str
        Name of the group, e.g. ``"frame"``, ``"frame.rates"``, ``"wheel.spin"``.
    kind : str
        One of ``STATE_KINDS``.
    states : slice
        The group's states, a slice of the model's state vector (step 1).
    rate_of : str
        For a kind of ``RATE_KINDS``: the group whose rates these are, state by state
        (same size; ``""`` otherwise).
    """

    name: str
    kind: str
    states: slice
    rate_of: str = ""

    @property
    def indices(self) -> np.ndarray:
        """Indices of the group's states in the model's state vector."""
        return np.arange(self.states.start, self.states.stop)

    @property
    def size(self) -> int:
        return self.states.stop - self.states.start


@dataclass(frozen=True)
class Parameter:
    """One model parameter.

    Parameters
    ----------
    name : str
        Structured name, e.g. ``"rail.mass"`` or ``"axle3.offset"``.
    default : float | int | bool | str
        Default value; its Python type fixes the FMI type (Real, Integer, Boolean, String).
    unit : str
        SI unit (``"1"`` for dimensionless).
    description : str
        What the parameter means, with the paper it comes from.
    low, high : float
        Closed allowed range of a numeric parameter.
    choices : tuple of str
        Allowed values of a string parameter (empty: any string).
    nonzero : bool
        Zero is excluded from the range (a radius of curvature of either sign).
    """

    name: str
    default: Any
    unit: str
    description: str
    low: float = -math.inf
    high: float = math.inf
    choices: tuple[str, ...] = ()
    nonzero: bool = False

    @property
    def kind(self) -> str:
        """``"real"``, ``"integer"``, ``"boolean"`` or ``"string"``."""
        if isinstance(self.default, bool):
            return "boolean"
        if isinstance(self.default, int):
            return "integer"
        if isinstance(self.default, str):
            return "string"
        return "real"

    def allowed(self) -> str:
        """The allowed range or choices as text, for error messages."""
        if self.kind == "string":
            if not self.choices:
                return "any text"
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.kind == "boolean":
            return "true or false"
        return f"[{self.low:g}, {self.high:g}] {self.unit}" + (", nonzero" if self.nonzero else "")

    def check(self, value: Any) -> Any:
        """Return ``value`` converted to the parameter's type, or raise ParameterError."""
        kind = self.kind
        try:
            if kind == "real":
                v = float(value)
                if isinstance(value, bool):
                    raise TypeError
            elif kind == "integer":
                if isinstance(value, bool) or float(value) != int(value):
                    raise TypeError
                v = int(value)
            elif kind == "boolean":
                if not isinstance(value, (bool, np.bool_, int)) or int(value) not in (0, 1):
                    raise TypeError
                v = bool(value)
            else:
                if not isinstance(value, str):
                    raise TypeError
                v = value
        except (TypeError, ValueError):
            raise ParameterError(
                f"parameter '{self.name}' = {value!r} is not a {kind} value; "
                f"allowed: {self.allowed()}"
            ) from None
        if kind in ("real", "integer"):
            if (not math.isfinite(v) or v < self.low or v > self.high
                    or (self.nonzero and v == 0)):
                raise ParameterError(
                    f"parameter '{self.name}' = {v!r} is outside the allowed range "
                    f"{self.allowed()}"
                )
        if kind == "string" and self.choices and v not in self.choices:
            raise ParameterError(
                f"parameter '{self.name}' = {v!r} is not allowed; allowed: {self.allowed()}"
            )
        return v


@dataclass(frozen=True)
class Variable:
    """A state, input or output of a model.

    ``start`` is the value an input takes before anything is connected to it and the
    initial value of a state when the model does not compute one.
    """

    name: str
    unit: str
    description: str
    start: float = 0.0


@dataclass
class Model:
    """Base class of every submodel.

    Subclasses set ``parameter_specs`` (a function of the structural options given to the
    constructor, such as the number of axles) and implement ``_build`` to create
    ``state_specs``, ``input_specs``, ``output_specs`` and any precomputed constants,
    plus ``derivatives`` and ``outputs``.  They declare their structure (module docstring):
    the class attributes ``role`` and ``analysis_inputs``, and, for a model with states,
    ``_declare_state_groups``; the constructor checks it (StructureError) and
    ``state_groups``, ``state_group``, ``states_of_kind``, ``rates_of`` and
    ``state_index`` read it.  A model with positions declares their masses in
    ``_declare_coordinate_masses`` (read by ``coordinate_masses``).

    Parameters
    ----------
    params : mapping
        Parameter values by name; missing ones take their defaults.  Every value is
        checked against its range (ParameterError names the offending parameter).
    """

    params: Mapping[str, Any] = field(default_factory=dict)

    #: Model name used for FMUs and messages.
    name = "Model"
    #: One-line description.
    description = ""
    #: What the model is, a key of ``ROLES`` (every concrete model sets it).
    role = ""
    #: Names of the inputs a steady-state or linear analysis may drive (unconnected inputs
    #: it sets itself, e.g. ``"train.external_force"``); each must be an input.
    analysis_inputs = ()
    #: Communication step H [s] the model is meant to be coupled with: the stepSize of the
    #: FMU's DefaultExperiment (a scenario sets its own).  Each model class states where
    #: its value comes from.
    default_step = 1e-3
    #: Simulated time [s] of the model's natural experiment (the stopTime of the FMU's
    #: DefaultExperiment), or None when it has none (a component that runs as long as the
    #: system it is part of).
    default_stop_time: float | None = None

    def __post_init__(self) -> None:
        specs = self.parameter_specs()
        by_name = {p.name: p for p in specs}
        unknown = sorted(set(self.params) - set(by_name))
        if unknown:
            raise ParameterError(
                f"{self.name}: unknown parameter(s) {', '.join(unknown)}"
            )
        values = {}
        for p in specs:
            values[p.name] = p.check(self.params.get(p.name, p.default))
        self.p: dict[str, Any] = values
        self.state_specs: tuple[Variable, ...] = ()
        self.input_specs: tuple[Variable, ...] = ()
        self.output_specs: tuple[Variable, ...] = ()
        self._build()
        self._input_index = {v.name: i for i, v in enumerate(self.input_specs)}
        self._output_index = {v.name: i for i, v in enumerate(self.output_specs)}
        self._state_index = {v.name: i for i, v in enumerate(self.state_specs)}
        self._groups = self._checked_structure()

    # -- to be provided by subclasses -------------------------------------------------
    @classmethod
    def parameter_specs(cls) -> tuple[Parameter, ...]:
        """All parameters of the model, with defaults, units and ranges."""
        return ()

    def _build(self) -> None:
        """Set ``state_specs``, ``input_specs``, ``output_specs`` from ``self.p``."""

    def _declare_state_groups(self) -> Sequence[StateGroup]:
        """The state groups (called once, after ``_build``; a model with states must
        declare them).  Read them with :meth:`state_groups`."""
        return ()

    def _declare_coordinate_masses(self) -> Mapping[str, Sequence[float]]:
        """For every state group of kind ``"position"`` or ``"spin"``, by its name, the mass
        [kg] or inertia [kg.m2] of each of its coordinates, in the group's order (read them
        with :meth:`coordinate_masses`).  A model with such groups must declare every one of
        them; the default (nothing) suits a model without positions."""
        return {}

    def _declare_output_dependencies(self) -> Mapping[str, Sequence[str]] | None:
        """The direct feed-through of the model (read it with
        :meth:`output_dependencies`): for each output that depends directly on inputs, the
        names of those inputs; an output not named depends on none (only on the state and
        time).

        The declaration must hold for every value of the parameters: the FMU's
        modelDescription is written once, for whatever parameter values a host sets, so a
        dependency that only some parameter values bring (a speed taken from an input) is
        declared.  ``None`` (the default) declares nothing,
        which means that every output may depend on every input (FMI's meaning of an
        output without ``dependencies``); every railcosim model declares its own.
        """
        return None

    def _declare_calculated_parameters(self) -> Sequence[Variable]:
        """The calculated parameters of the model (read them with
        :meth:`calculated_parameters`): name, SI unit and description of each quantity
        computed from the parameters alone, the same names for every parameter value (the
        FMU's modelDescription is written once).  The default declares none."""
        return ()

    def _calculated_values(self) -> Mapping[str, float]:
        """The values of the declared calculated parameters by name [SI units], computed
        from ``self.p`` (and what ``_build`` made of it)."""
        return {}

    def calculated_parameter_specs(self) -> tuple[Variable, ...]:
        """The calculated parameters the model declares (``_declare_calculated_parameters``):
        quantities computed once from the parameters when the model is set up, published by
        the FMU as FMI calculatedParameters."""
        return tuple(self._declare_calculated_parameters())

    def calculated_parameters(self) -> dict[str, float]:
        """Name -> value [SI, the unit of its spec] of every calculated parameter, in the
        order of :meth:`calculated_parameter_specs`; StructureError if the values computed do
        not match the declaration or are not finite."""
        specs = self.calculated_parameter_specs()
        values = dict(self._calculated_values())
        who = f"{type(self).__name__} ({self.name})"
        if set(values) != {v.name for v in specs}:
            raise StructureError(f"{who}: calculated parameters computed "
                                 f"{sorted(values)} but declared {[v.name for v in specs]}")
        out = {}
        for v in specs:
            value = float(values[v.name])
            if not math.isfinite(value):
                raise StructureError(f"{who}: calculated parameter '{v.name}' = {value!r} "
                                     f"{v.unit} is not finite")
            out[v.name] = value
        return out

    def initial_state(self) -> np.ndarray:
        """Initial state vector (default: the ``start`` of each state)."""
        return np.array([s.start for s in self.state_specs], dtype=float)

    def derivatives(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Time derivative of the state, dx/dt, at time ``t`` [s]."""
        return np.zeros(0)

    def outputs(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Output vector at time ``t`` [s]."""
        raise NotImplementedError

    def selected_outputs(self, t: float, x: np.ndarray, u: np.ndarray,
                         indices: np.ndarray) -> np.ndarray:
        """The outputs at positions ``indices`` (an integer array into ``output_specs``) at
        time ``t`` [s], state ``x`` and inputs ``u``, in that order, each in its spec's SI
        unit: the same numbers as ``outputs(t, x, u)[indices]``, which this default computes.
        A model overrides it where some outputs cost far less alone (the bogie's running
        speed [m/s] and track position [m] come from the time and the car body's inputs,
        without its contact).  The monolithic right-hand side
        (``railcosim.analysis.monolithic``) asks for it at an evaluation whose inputs are
        not settled yet, for the outputs another model reads from it."""
        return self.outputs(t, x, u)[indices]

    def outputs_and_derivatives(self, t: float, x: np.ndarray, u: np.ndarray,
                                indices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(selected_outputs(t, x, u, indices), derivatives(t, x, u))``, the same numbers:
        what the monolithic right-hand side asks of a model whose last evaluation is at its
        final inputs.  A model overrides it where one evaluation gives both (the bogie's
        contact serves its wheel forces and its accelerations)."""
        return self.selected_outputs(t, x, u, indices), self.derivatives(t, x, u)

    # -- discrete state ------------------------------------------------------------------
    def end_step(self, t: float, x: np.ndarray, u: np.ndarray) -> None:
        """Advance the model's discrete state (e.g. the buffer of a sliding mean over track,
        ``criteria.SlidingMean``) to the accepted point (t [s], x, u): called once at the
        start point, before the first step, and then at the end of every accepted step (by
        the FMU after each successful doStep, by the monolithic reference at each
        communication point).  The discrete state may shape the outputs, never the
        derivatives, so that a solver of the continuous states alone gets them right.  The
        default has no discrete state and does nothing."""

    def discrete_state(self) -> Any:
        """A copy of the discrete state (plain arrays; None for a model without one): what
        the FMU's get-FMU-state saves, so that a rolled-back step leaves nothing behind."""
        return None

    def set_discrete_state(self, state: Any) -> None:
        """Restore a discrete state saved by :meth:`discrete_state`."""

    # -- structure -----------------------------------------------------------------------
    def _checked_structure(self) -> tuple[StateGroup, ...]:
        """The declared role, state groups and analysis inputs, or StructureError."""
        who = f"{type(self).__name__} ({self.name})"
        if self.role not in ROLES:
            raise StructureError(f"{who}: role = {self.role!r}; allowed: "
                                 + ", ".join(ROLES))
        groups = tuple(self._declare_state_groups())
        by_name: dict[str, StateGroup] = {}
        owner = np.full(self.n_states, -1)
        for k, g in enumerate(groups):
            if g.name in by_name:
                raise StructureError(f"{who}: state group '{g.name}' declared twice")
            by_name[g.name] = g
            if g.kind not in STATE_KINDS:
                raise StructureError(f"{who}: state group '{g.name}' has kind {g.kind!r}; "
                                     "allowed: " + ", ".join(STATE_KINDS))
            start, stop, step = g.states.start, g.states.stop, g.states.step
            if (start is None or stop is None or step not in (None, 1)
                    or not 0 <= start < stop <= self.n_states):
                raise StructureError(f"{who}: state group '{g.name}' = {g.states!r}; allowed: "
                                     f"a non-empty slice of the {self.n_states} states, step 1")
            taken = owner[start:stop]
            if (taken >= 0).any():
                other = groups[int(taken[taken >= 0][0])].name
                raise StructureError(f"{who}: state group '{g.name}' overlaps '{other}'")
            owner[start:stop] = k
        if (owner < 0).any():
            missing = [self.state_specs[i].name for i in np.flatnonzero(owner < 0)]
            raise StructureError(f"{who}: states in no state group: " + ", ".join(missing))
        for g in groups:
            wanted = RATE_KINDS.get(g.kind)
            if wanted is None:
                if g.rate_of:
                    raise StructureError(f"{who}: state group '{g.name}' of kind '{g.kind}' "
                                         f"cannot be the rate of '{g.rate_of}'")
                continue
            base = by_name.get(g.rate_of)
            if base is None or base.kind != wanted or base.size != g.size:
                raise StructureError(f"{who}: state group '{g.name}' ({g.kind}) must name in "
                                     f"rate_of a '{wanted}' group of {g.size} states; got "
                                     f"{g.rate_of!r}")
        inputs = set(self._input_index)
        for name in self.analysis_inputs:
            if name not in inputs:
                raise StructureError(f"{who}: analysis input '{name}' is not an input")
        return groups

    def state_groups(self) -> tuple[StateGroup, ...]:
        """The model's state groups: named slices of its state vector, each of a kind of
        ``STATE_KINDS``, together covering every state exactly once."""
        return self._groups

    def state_group(self, name: str) -> StateGroup:
        """The state group called ``name`` (KeyError naming the groups if none)."""
        for g in self._groups:
            if g.name == name:
                return g
        raise KeyError(f"{self.name}: no state group '{name}'; groups: "
                       + ", ".join(g.name for g in self._groups))

    def states_of_kind(self, *kinds: str) -> np.ndarray:
        """Indices (ascending) of the states in the groups of the given ``kinds``."""
        for kind in kinds:
            if kind not in STATE_KINDS:
                raise KeyError(f"state kind {kind!r}; allowed: " + ", ".join(STATE_KINDS))
        parts = [g.indices for g in self._groups if g.kind in kinds]
        return np.sort(np.concatenate(parts)) if parts else np.zeros(0, dtype=int)

    def rate_pairs(self) -> tuple[np.ndarray, np.ndarray]:
        """(coordinates, rates): the indices of every state that has a rate group
        (positions, spin angles, the train's travel) and, in the same order, of its rate
        (velocities, spin rates, the speed), so that d x[coordinates]/dt = x[rates].  A
        linearly implicit integrator (``integrators.SecondOrderW``) treats the
        accelerations' dependence on these implicitly: the creep-damped stiff modes of
        wheel spin and creep live in d(acceleration)/d(rate).  Empty for a model without
        rate groups."""
        coords, rates = [], []
        for g in self._groups:
            if g.rate_of:
                coords.append(self.state_group(g.rate_of).indices)
                rates.append(g.indices)
        if not rates:
            return np.zeros(0, dtype=int), np.zeros(0, dtype=int)
        return np.concatenate(coords), np.concatenate(rates)

    def rates_of(self, indices: np.ndarray) -> np.ndarray:
        """Indices of the rates of the states ``indices`` (each in a group that has a rate
        group: a position, a spin angle or the train's travel)."""
        where = {}
        for g in self._groups:
            if g.rate_of:
                base = self.state_group(g.rate_of)
                where[base.name] = g.states.start - base.states.start
        out = []
        for i in np.atleast_1d(indices):
            g = next(g for g in self._groups if g.states.start <= i < g.states.stop)
            if g.name not in where:
                raise KeyError(f"{self.name}: state {self.state_specs[i].name} (group "
                               f"'{g.name}') has no rate group")
            out.append(int(i) + where[g.name])
        return np.array(out, dtype=int)

    # -- inertia -------------------------------------------------------------------------
    #: the state kinds that are coordinates with a mass or inertia of their own
    INERTIAL_KINDS = ("position", "spin")

    def coordinate_masses(self) -> np.ndarray:
        """Per state (in the order of ``state_specs``), the mass [kg] or inertia [kg.m2] of
        the coordinate the state is the position or spin angle of (groups of a kind of
        ``INERTIAL_KINDS``), 0 for every other state (rates, the train's travel and speed).
        It is the diagonal M of the model's mass matrix, so that with v the
        rates of the positions (v[k] = x[rates_of(k)] at a position k, 0 elsewhere) the
        kinetic energy of the motion relative to the model's reference frame is
        0.5 v^T diag(M) v [J].  A copy; StructureError if the declaration
        (``_declare_coordinate_masses``) misses a position or spin group, names another
        group or gives a group the wrong number of values, or a value that is not finite
        and >= 0.
        """
        if "_coordinate_masses" not in self.__dict__:
            self._coordinate_masses = self._checked_coordinate_masses()
        return self._coordinate_masses.copy()

    def _checked_coordinate_masses(self) -> np.ndarray:
        who = f"{type(self).__name__} ({self.name})"
        declared = dict(self._declare_coordinate_masses())
        out = np.zeros(self.n_states)
        for g in self._groups:
            if g.kind not in self.INERTIAL_KINDS:
                if g.name in declared:
                    raise StructureError(f"{who}: coordinate masses declared for state group "
                                         f"'{g.name}' of kind '{g.kind}'; allowed: groups of "
                                         "kind " + ", ".join(self.INERTIAL_KINDS))
                continue
            if g.name not in declared:
                raise StructureError(f"{who}: no coordinate masses declared for state group "
                                     f"'{g.name}' ({g.kind})")
            values = np.asarray(declared.pop(g.name), dtype=float)
            if values.shape != (g.size,):
                raise StructureError(f"{who}: coordinate masses of state group '{g.name}' "
                                     f"have shape {values.shape}; allowed: ({g.size},)")
            bad = ~(np.isfinite(values) & (values >= 0.0))
            if bad.any():
                k = int(np.flatnonzero(bad)[0])
                raise StructureError(f"{who}: coordinate mass of state "
                                     f"'{self.state_specs[g.states.start + k].name}' = "
                                     f"{float(values[k])!r}; allowed: finite and >= 0 kg or kg.m2")
            out[g.states] = values
        if declared:
            raise StructureError(f"{who}: coordinate masses declared for "
                                 f"{', '.join(sorted(declared))}, which are not state groups")
        return out

    # -- direct feed-through -------------------------------------------------------------
    @property
    def declares_output_dependencies(self) -> bool:
        """True when the model declares its direct feed-through
        (``_declare_output_dependencies`` does not return None)."""
        return self.output_dependencies() is not None

    def output_dependencies(self) -> dict[str, tuple[str, ...]] | None:
        """For every output (in the order of ``output_specs``) the inputs it depends on
        directly, in the order of ``input_specs`` (empty: it depends on the state and time
        only), valid for every value of the parameters; None when the model declares
        nothing (every output may then depend on every input).

        StructureError if the declaration names an unknown output or input.
        """
        if "_dependencies" not in self.__dict__:
            self._dependencies = self._checked_dependencies()
        deps = self._dependencies
        return None if deps is None else dict(deps)

    def _checked_dependencies(self) -> dict[str, tuple[str, ...]] | None:
        declared = self._declare_output_dependencies()
        if declared is None:
            return None
        who = f"{type(self).__name__} ({self.name})"
        unknown = sorted(set(declared) - set(self._output_index))
        if unknown:
            raise StructureError(f"{who}: output dependencies declared for "
                                 f"{', '.join(unknown)}, which are not outputs")
        deps = {}
        for v in self.output_specs:
            names_in = set(declared.get(v.name, ()))
            bad = sorted(names_in - set(self._input_index))
            if bad:
                raise StructureError(f"{who}: output '{v.name}' is declared to depend on "
                                     f"{', '.join(bad)}, which are not inputs")
            deps[v.name] = tuple(sorted(names_in, key=self._input_index.__getitem__))
        return deps

    # -- conveniences -------------------------------------------------------------------
    @property
    def n_states(self) -> int:
        return len(self.state_specs)

    def parameter_values(self) -> dict[str, Any]:
        """The model's parameter values by name (a copy): the defaults overridden by the
        values it was built with, each checked and converted to its type, in the units of
        its ``Parameter``.  For a calculator that takes a model's whole parameter set (the
        planar one of Dumitru et al.); an analysis of the model's equations reads its
        public quantities and structure instead."""
        return dict(self.p)

    def input_index(self, name: str) -> int:
        return self._input_index[name]

    def output_index(self, name: str) -> int:
        return self._output_index[name]

    def state_index(self, name: str) -> int:
        """Index of the state called ``name`` in the state vector."""
        return self._state_index[name]

    def default_inputs(self) -> np.ndarray:
        return np.array([v.start for v in self.input_specs], dtype=float)


def names(specs: Sequence[Variable | Parameter]) -> list[str]:
    """Names of a sequence of specifications."""
    return [s.name for s in specs]
