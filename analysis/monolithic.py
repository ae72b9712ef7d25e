"""The same models as the FMUs, assembled into one ODE: linearisation and reference runs.

A scenario's components are instantiated as their plain-Python models (no FMU, no
pythonfmu): the model class of a railcosim FMU is found from ``railcosim.master.build``.  The
connections are applied algebraically: within one right-hand-side evaluation the models'
outputs are computed in an order found from their declared direct feed-through
(``Model.output_dependencies``), each evaluation only where it settles outputs another model
reads, so that every chain of direct feedthrough settles (as the master's initial exchange
does) with the fewest evaluations (on the default scenario bogie, track, bogie); an
evaluation at inputs not settled yet asks a model only for the settled outputs read from it
(``Model.selected_outputs``: the bogie's speed and position for the track, without its
contact, 1.3 us against 7 us for every output; at its final inputs the wheel forces the
track reads with its derivatives, from its rates alone, ``Model.outputs_and_derivatives``);
an algebraic loop falls back to as many
rounds over the scenario's order as there are components.  The evaluation order is the
scenario's stepping order unless another one settles every output in fewer evaluations
(``Assembly.evaluation_order``: the default scenario steps the track first for its
co-simulation, its right-hand side evaluates bogie, track, bogie).  The order is made once into
fixed programs of evaluations and index copies (``_LeanPlan``), each run as one
straight-line Python function, so that a right-hand side costs the models' calls and
little else: on the default scenario 16.6 us, of which the models' calls 12.6 (bogie
outputs 7.1, its speed and position 1.3, its derivatives from the same rates 0.5, track
outputs 2.3 and derivatives 1.4) and the assembly's own work (input copies, links, the
concatenation) 4; before issue 13's item 5 it was 25.9 us, the bogie's outputs twice and
7.7 us of the assembly's (CPU, medians, ``benchmarks/monolithic_rtf.py``).  The result is
one state vector, one ``rhs(t, x)`` and the equilibrium ``x0``; its linearisation is
``railcosim.analysis.stability``.

The reference run (:func:`simulate_monolithic`, ``railcosim run --monolithic``) solves it
with DOP853 at rtol 1e-6, atol 1e-8 (until issue 13: rtol 1e-8, atol 1e-10, still
selectable): the peak guiding force of both Y32 defect cases within 5e-5 % of the 1e-8
solution and every recorded signal within 3.1e-5 of its range for 0.50-0.59 of the
right-hand sides; the implicit methods lose to their Jacobians (the table in its docstring).

The parameter bindings are the master's (``railcosim.master.system.parameter_bindings``):
a parameter of a model that a connected model computes (``Model.calculated_parameters``,
e.g. the bogie's static wheel forces for the elastic track's preload) and the scenario
does not set takes that model's value, when the assembly is built and whenever
:meth:`Assembly.set_parameters` rebuilds a model.
"""

from __future__ import annotations

import importlib
import itertools
import operator
from dataclasses import dataclass, field
from typing import Callable, Union

import numpy as np

from railcosim.fmus.common.model import Model
from railcosim.master import build
from railcosim.master.errors import ScenarioError
from railcosim.master.algorithms import SOLVER_PARAMETER_NAMES
from railcosim.master.scenario import Scenario
from railcosim.master.system import ParameterBinding, parameter_bindings


def model_class(fmu: str):
    """The plain-Python model class behind a railcosim FMU name."""
    specs = {**build.PRODUCT_FMUS, **build.TEST_FMUS}
    if fmu not in specs:
        raise ScenarioError(f"monolithic: '{fmu}' is not a railcosim FMU; only railcosim "
                            "models can be assembled")
    spec = specs[fmu]
    return getattr(importlib.import_module(f"railcosim.fmus.{spec.module}"), spec.model_class)


#: communication points whose states the reference run's loop copies into contiguous rows
#: at a time (a column of the solution is strided: every model would copy its slice)
CHUNK = 1024

#: the models of an assembly up to which :meth:`Assembly.evaluation_order` tries every order
ORDER_SEARCH_MAX = 6

#: what drives an input: a value, or a function of the model's state and inputs
Drive = Union[float, Callable[[np.ndarray, np.ndarray], float]]


def components_with_role(scenario: Scenario, role: str) -> list[str]:
    """Names of the scenario's components whose model declares ``role`` (a key of
    ``railcosim.fmus.common.model.ROLES``: "carbody", "bogie", "track", ...), in the
    scenario's order."""
    from railcosim.fmus.common.model import ROLES

    if role not in ROLES:
        raise ScenarioError(f"role '{role}' is not one of {', '.join(ROLES)}")
    return [c.name for c in scenario.components if model_class(c.fmu).role == role]


@dataclass
class Assembly:
    """Models of a scenario joined into one ODE ``dx/dt = rhs(t, x)``.

    An analysis may drive an unconnected input that a model lists in its
    ``analysis_inputs`` (:meth:`drive`): a steady-state solver's unknown pull on the train,
    for instance.  Nothing is driven unless asked.
    """

    names: list[str]
    models: list
    slices: list[slice]
    links: list[tuple[int, np.ndarray, int, np.ndarray]]  # (target, input idx, source, output idx)
    order: list[int]
    #: driven inputs: model index -> [(input index, value or function of (x, u))]
    driven: dict = field(default_factory=dict)
    #: the parameters each model is given (component -> name -> value), before bindings
    explicit: dict = field(default_factory=dict)
    #: the scenario's connections (``ConnectionSpec``), for the parameter bindings
    connections: list = field(default_factory=list)
    #: right-hand sides evaluated (:meth:`rhs`, those of :meth:`jacobian` included)
    rhs_calls: int = field(default=0, init=False, repr=False, compare=False)

    @classmethod
    def from_scenario(cls, scenario: Scenario, overrides: dict | None = None) -> "Assembly":
        overrides = overrides or {}
        names, models, explicit = [], [], {}
        for comp in scenario.components:
            params = {k: v for k, v in comp.parameters.items()
                      if k not in SOLVER_PARAMETER_NAMES}
            params.update(overrides.get(comp.name, {}))
            names.append(comp.name)
            explicit[comp.name] = params
            models.append(model_class(comp.fmu)(params))
        slices, start = [], 0
        for m in models:
            slices.append(slice(start, start + m.n_states))
            start += m.n_states
        index = {n: i for i, n in enumerate(names)}
        pairs: dict[tuple[int, int], list[tuple[int, int]]] = {}
        for conn in scenario.connections:
            src, dst = conn.source.partition(".")[0], conn.target.partition(".")[0]
            s, d = index[src], index[dst]
            found = conn.pairs([v.name for v in models[s].output_specs],
                               [v.name for v in models[d].input_specs])
            pairs.setdefault((d, s), []).extend(
                (models[d].input_index(i), models[s].output_index(o)) for o, i in found)
        links = [(d, np.array([a for a, _ in p]), s, np.array([b for _, b in p]))
                 for (d, s), p in pairs.items()]
        order = [index[n] for n in (scenario.simulation.order or names)]
        asm = cls(names, models, slices, links, order, explicit=explicit,
                  connections=list(scenario.connections))
        asm._bind(set(names))
        asm.order = asm.evaluation_order()
        return asm

    def evaluation_order(self) -> list[int]:
        """The order whose :meth:`_plan` settles every output a connection reads in the
        fewest evaluations: the current one (the scenario's stepping order) unless another
        permutation needs fewer (tried for up to ``ORDER_SEARCH_MAX`` models; an algebraic
        loop keeps the current order, whose rounds it falls back to).  The stepping order
        is the co-simulation's choice (the default scenario steps the track first); the
        right-hand side is the same in any order that settles every input, only its cost
        differs (bogie, track, bogie: three evaluations, where track first needs four)."""
        given = list(self.order)
        if len(given) > ORDER_SEARCH_MAX:
            return given
        best, fewest = given, None
        for candidate in itertools.permutations(given):
            self.order = list(candidate)
            plan = self._plan()
            if plan is not None and (fewest is None or len(plan[1]) < fewest):
                best, fewest = list(candidate), len(plan[1])
        self.order = given
        return best

    @property
    def bindings(self) -> list[ParameterBinding]:
        """The parameter bindings of the assembly: the master's rule
        (``railcosim.master.system.parameter_bindings``) on the models' calculated
        parameters and parameters, the parameters given to each model explicit."""
        return parameter_bindings(
            self.connections,
            {n: [v.name for v in m.calculated_parameter_specs()]
             for n, m in zip(self.names, self.models)},
            {n: [p.name for p in m.parameter_specs()] for n, m in zip(self.names, self.models)},
            self.explicit)

    def bound_parameters(self, component: str) -> dict[str, float]:
        """The parameters of ``component`` bound to another model's calculated parameters
        (name -> value, SI), as its model is built."""
        return {b.parameter: self.model(b.source).calculated_parameters()[b.calculated]
                for b in self.bindings if b.target == component}

    def _bind(self, changed: set[str]) -> None:
        """Rebuild the targets of the bindings whose source is in ``changed`` with their
        bound values (and their own targets after them, as long as values change)."""
        for _ in range(len(self.models)):
            targets = {b.target for b in self.bindings if b.source in changed}
            changed = set()
            for name in targets:
                i = self.index(name)
                params = {**self.explicit[name], **self.bound_parameters(name)}
                if all(self.models[i].p[k] == v for k, v in params.items()):
                    continue
                self.models[i] = self._rebuilt(name, params)
                changed.add(name)
            if not changed:
                return

    def _rebuilt(self, component: str, params: dict):
        """``component``'s model with ``params``; ScenarioError if its state layout moves."""
        i = self.index(component)
        new = type(self.models[i])(params)
        if new.n_states != self.models[i].n_states:
            raise ScenarioError(f"monolithic: new parameters of '{component}' change its "
                                f"number of states ({self.models[i].n_states} -> "
                                f"{new.n_states})")
        return new

    @property
    def n_states(self) -> int:
        return self.slices[-1].stop if self.slices else 0

    def index(self, component: str) -> int:
        """Position of ``component`` among the assembled models (ScenarioError if absent)."""
        if component not in self.names:
            raise ScenarioError(f"monolithic: component '{component}' is not in the "
                                f"assembly (components: {', '.join(self.names)})")
        return self.names.index(component)

    def model(self, component: str):
        """The model of ``component``."""
        return self.models[self.index(component)]

    def states(self, component: str, indices=None) -> np.ndarray:
        """Indices in the assembled state of ``component``'s states ``indices`` (indices in
        its own state vector; default: all of them)."""
        sl = self.slices[self.index(component)]
        own = np.arange(sl.stop - sl.start) if indices is None else np.asarray(indices)
        return sl.start + own

    def set_parameters(self, component: str, params: dict) -> None:
        """Rebuild ``component``'s model with the parameter values ``params`` (its state
        layout must stay: the same number of states), plus its bound parameters that
        ``params`` does not set; the models bound to its calculated parameters are rebuilt
        with the new values."""
        i = self.index(component)
        # the FMU's solver parameters (a scenario's component parameters carry them) are not
        # the model's, as in from_scenario
        params = {k: v for k, v in params.items() if k not in SOLVER_PARAMETER_NAMES}
        self.explicit[component] = params
        self.models[i] = self._rebuilt(component, {**params, **self.bound_parameters(component)})
        self._bind({component})

    def drive(self, component: str, name: str, value: Drive) -> None:
        """Drive the input ``name`` of ``component`` with ``value``: a number, or a function
        ``value(x, u)`` of the model's own state and inputs (connections applied) evaluated
        every time the model is, so that its result is the input the model sees.  ``name``
        must be one of the model's ``analysis_inputs`` and not connected."""
        i = self.index(component)
        model = self.models[i]
        allowed = tuple(model.analysis_inputs)
        if name not in allowed:
            raise ScenarioError(f"monolithic: input '{name}' of '{component}' is not one an "
                                "analysis may drive; allowed: "
                                f"{', '.join(allowed) if allowed else 'none'}")
        k = model.input_index(name)
        if any(d == i and k in ia for d, ia, _, _ in self.links):
            raise ScenarioError(f"monolithic: input '{component}.{name}' is connected; "
                                "only an unconnected input can be driven")
        old = self.driven.get(i, [])
        entries = [e for e in old if e[0] != k]
        if len(entries) == len(old):   # newly driven: the evaluation programs change
            self._driven_version = self.__dict__.get("_driven_version", 0) + 1
        self.driven[i] = entries + [(k, value)]

    def initial_state(self) -> np.ndarray:
        return np.concatenate([m.initial_state() for m in self.models])

    def inputs_outputs(self, t: float, x: np.ndarray):
        """Inputs and outputs of every model at (t, x), connections applied (and driven
        inputs, :meth:`drive`): every model's outputs evaluated at its settled inputs.

        The models are evaluated in the order of :meth:`_plan`, from the models' declared
        direct feed-through (``Model.output_dependencies``): an evaluation is made only when
        it settles outputs another model needs (outputs whose inputs are all settled), and
        each model's last evaluation is at its settled inputs.  With an algebraic loop (no
        such order) the connections are applied in as many rounds as there are models."""
        lean = self._lean() if self.__dict__.get("_memo") is None else None
        if lean is not None:
            return lean.run_full(self.models, self.driven, t, x)
        return self._settle(t, x, full=True)

    def end_step(self, t: float, x: np.ndarray) -> None:
        """Advance the models' discrete states to the accepted point (t [s], x): each
        model's ``Model.end_step`` at its settled inputs, for the models that have one
        (those without are left alone, and so are the evaluations only their inputs need)."""
        lean = self._lean() if self.__dict__.get("_memo") is None else None
        if lean is not None:
            us, _ = lean.run_step(self.models, self.driven, t, x)
            for i in lean.stepping:
                self.models[i].end_step(t, x[self.slices[i]], us[i])
            return
        us, _ = self._settle(t, x, full=False)
        for m, sl, u in zip(self.models, self.slices, us):
            m.end_step(t, x[sl], u)

    def rhs(self, t: float, x: np.ndarray) -> np.ndarray:
        """dx/dt at (t [s], x): every model's derivatives at its settled inputs."""
        self.rhs_calls += 1
        lean = self._lean() if self.__dict__.get("_memo") is None else None
        if lean is not None:
            return lean.run_rhs(self.models, self.driven, t, x)
        us, _ = self._settle(t, x, full=False)
        derivatives = self._derivatives
        return np.concatenate([derivatives(i, t, x[sl], u)
                               for i, (sl, u) in enumerate(zip(self.slices, us))])

    def frozen_rhs(self) -> Callable[[float, np.ndarray], np.ndarray]:
        """:meth:`rhs` as a function of (t [s], x) that skips its check, on every call, that
        the models, their order, the links and the driven inputs are still those its
        evaluation program was made from: for a solver's run, in which none of them
        changes (about 0.5 us less per call on the default scenario).  Its calls count in
        ``rhs_calls``; with an algebraic loop (no lean program) it is :meth:`rhs`."""
        lean = self._lean() if self.__dict__.get("_memo") is None else None
        if lean is None:
            return self.rhs
        run, models, driven = lean.run_rhs, self.models, self.driven

        def rhs(t, x):
            self.rhs_calls += 1
            return run(models, driven, t, x)
        return rhs

    def frozen_end_step(self) -> Callable[[float, np.ndarray], None]:
        """:meth:`end_step` as a function of (t [s], x) without its per-call check (as
        :meth:`frozen_rhs`), for the reference run's loop over the communication points,
        in which nothing of the assembly changes; with an algebraic loop it is
        :meth:`end_step`."""
        lean = self._lean() if self.__dict__.get("_memo") is None else None
        if lean is None:
            return self.end_step
        run, models, driven, slices = lean.run_step, self.models, self.driven, self.slices
        stepping = [(models[i], slices[i], i) for i in lean.stepping]

        def end_step(t, x):
            us, _ = run(models, driven, t, x)
            for model, sl, i in stepping:
                model.end_step(t, x[sl], us[i])
        return end_step

    # -- the evaluation order ------------------------------------------------------------
    def _structure_key(self) -> tuple:
        return (tuple(map(id, self.models)), tuple(self.order), len(self.links),
                tuple((i, tuple(k for k, _ in e)) for i, e in sorted(self.driven.items())))

    def _plan(self):
        """The evaluation order of the models' outputs, cached until a model, the order or a
        driven input changes: ``(incoming, steps, finals)`` with ``incoming[i]`` the links
        into model i (input indices, source model, output indices; in the order of
        ``links``), ``steps`` the evaluations (model, mask of its inputs settled at that
        point) that settle every output a connection reads, ``finals`` the evaluations to
        add so that every model's last one is at settled inputs; None for an algebraic loop.

        An input is settled when it is not connected (its default), when the outputs that
        feed it are settled, or, driven, when every connected input of its model is; an
        output when every input it depends on directly is.  Its value is then final: the
        models' outputs are functions of (t, x, u) alone, a settled output of the inputs it
        depends on."""
        key = self._structure_key()
        cached = self.__dict__.get("_plan_cache")
        if cached is not None and cached[0] == key:
            return cached[1]
        n = len(self.models)
        incoming = [[(ia, s, ib) for d, ia, s, ib in self.links if d == i] for i in range(n)]
        deps, needed, valid = [], [], []
        for m in self.models:
            n_out = len(m.output_specs)
            deps.append(_feedthrough(m))
            needed.append(np.zeros(n_out, dtype=bool))
            valid.append(np.zeros(n_out, dtype=bool))
        for _, _, s, ib in self.links:
            needed[s][ib] = True

        def settled_inputs(i):
            ok = np.ones(deps[i].shape[1], dtype=bool)
            for ia, s, ib in incoming[i]:
                ok[ia] &= valid[s][ib]
            linked = all(bool(ok[ia].all()) for ia, _, _ in incoming[i])
            for k, _ in self.driven.get(i, ()):
                ok[k] = linked
            return ok

        steps = []
        while any((nd & ~v).any() for nd, v in zip(needed, valid)):
            progress = False
            for i in self.order:
                if not (needed[i] & ~valid[i]).any():
                    continue
                ok = settled_inputs(i)
                can = ~(deps[i] & ~ok).any(axis=1)
                if (can & needed[i] & ~valid[i]).any():
                    steps.append((i, ok))
                    valid[i] |= can
                    progress = True
            if not progress:
                plan = None
                break
        else:
            last = {i: bool(ok.all()) for i, ok in steps}
            finals = [(i, np.ones(deps[i].shape[1], dtype=bool)) for i in self.order
                      if not last.get(i, False)]
            plan = (incoming, steps, finals)
        # the models held with the plan: their ids in the key stay theirs while it is cached
        self._plan_cache = (key, plan, tuple(self.models))
        self._defaults = [m.default_inputs() for m in self.models]
        return plan

    def _lean(self) -> "_LeanPlan | None":
        """The evaluation order of :meth:`_plan` as fixed programs (right-hand side, every
        output settled, the discrete states' inputs settled), kept while the models, the
        order, the links and which inputs are driven stay those it was made from (checked by
        identity and equality, no key built per call; the driven values are read when the
        programs run); None for an algebraic loop."""
        lean = self.__dict__.get("_lean_cache")
        models = self.models
        if (lean is not None and lean.links is self.links and lean.n_links == len(self.links)
                and lean.order == self.order and len(lean.models) == len(models)
                and all(map(operator.is_, lean.models, models))
                and lean.driven_key == (self.__dict__.get("_driven_version", 0),
                                        len(self.driven))):
            return lean.plan
        plan = self._plan()
        lean = _LeanPlan(self, plan)
        self._lean_cache = lean
        return lean.plan

    def _apply(self, i: int, x_i: np.ndarray, u: np.ndarray, ys: list, incoming) -> None:
        """Model i's inputs ``u`` from the outputs ``ys`` evaluated so far, driven inputs
        after them."""
        for ia, s, ib in incoming:
            if ys[s] is not None:
                u[ia] = ys[s][ib]
        _drive(self.driven.get(i, ()), x_i, u)

    def _settle(self, t: float, x: np.ndarray, full: bool):
        """Inputs of every model at (t, x), connections applied, and the outputs: every
        model's at its settled inputs (``full``), or only those the connections read (the
        others may be left from an evaluation at unsettled inputs, or None)."""
        plan = self._plan()
        if plan is None:
            return self._settle_rounds(t, x)
        incoming, steps, finals = plan
        n = len(self.models)
        us = [u.copy() for u in self._defaults]
        ys: list = [None] * n
        used: list = [None] * n
        for slot, (i, ok) in enumerate(steps + finals if full else steps):
            x_i = x[self.slices[i]]
            self._apply(i, x_i, us[i], ys, incoming[i])
            if used[i] is None or not np.array_equal(used[i], us[i]):
                ys[i], fresh = self._outputs(slot, i, t, x_i, us[i], ok)
                # outputs reused from another evaluation hold only the settled ones
                used[i] = us[i].copy() if fresh else None
        if not full:
            for i in self.order:
                self._apply(i, x[self.slices[i]], us[i], ys, incoming[i])
        return us, ys

    def _settle_rounds(self, t: float, x: np.ndarray):
        """The connections applied in as many rounds as models (an algebraic loop: no
        evaluation order settles every input); a model whose inputs have not changed since
        its last evaluation in this call is not evaluated again."""
        n = len(self.models)
        us = [m.default_inputs() for m in self.models]
        ys: list = [None] * n
        used: list = [None] * n
        incoming = [[(ia, s, ib) for d, ia, s, ib in self.links if d == i] for i in range(n)]
        for _ in range(n):
            for i in self.order:
                xi = x[self.slices[i]]
                self._apply(i, xi, us[i], ys, incoming[i])
                if used[i] is None or not np.array_equal(used[i], us[i]):
                    ys[i] = self.models[i].outputs(t, xi, us[i])
                    used[i] = us[i].copy()
        return us, ys

    # -- evaluations, remembered within a Jacobian -----------------------------------------
    def _outputs(self, slot: int, i: int, t: float, x_i: np.ndarray, u: np.ndarray,
                 settled: np.ndarray):
        """Model i's outputs at (t, x_i, u) and True, at evaluation ``slot`` of the plan;
        within :meth:`jacobian` the last evaluation at this slot with the same t, x_i and
        settled inputs ``u[settled]`` is reused instead (its outputs that depend on settled
        inputs alone are the same numbers), and False."""
        memo = self.__dict__.get("_memo")
        if memo is None:
            return self.models[i].outputs(t, x_i, u), True
        key = (t, x_i.tobytes(), u[settled].tobytes())
        hit = memo.get(("y", slot))
        if hit is not None and hit[0] == key:
            return hit[1], False
        y = self.models[i].outputs(t, x_i, u)
        memo[("y", slot)] = (key, y)
        return y, True

    def _derivatives(self, i: int, t: float, x_i: np.ndarray, u: np.ndarray):
        """Model i's derivatives at (t, x_i, u); within :meth:`jacobian` the last evaluation
        with the same (t, x_i, u) is reused."""
        memo = self.__dict__.get("_memo")
        if memo is None:
            return self.models[i].derivatives(t, x_i, u)
        key = (t, x_i.tobytes(), u.tobytes())
        hit = memo.get(("dx", i))
        if hit is not None and hit[0] == key:
            return hit[1]
        dx = self.models[i].derivatives(t, x_i, u)
        memo[("dx", i)] = (key, dx)
        return dx

    def jacobian(self, x: np.ndarray | None = None, t: float = 0.0,
                 rel: float = 1e-7, floor: float = 1e-8) -> np.ndarray:
        """Central finite-difference Jacobian of ``rhs`` at ``x`` (default: the equilibrium).

        A column perturbs one model's state: the evaluations of the other models whose
        state and (settled) inputs it leaves as they were are reused from the column before
        (the same numbers; no discrete state advances within the Jacobian)."""
        x = self.initial_state() if x is None else np.asarray(x, dtype=float)
        n = len(x)
        jac = np.zeros((n, n))
        self._memo = {}
        try:
            for k in range(n):
                h = rel * max(abs(x[k]), 1.0) if abs(x[k]) > 1e-3 else floor
                xp, xm = x.copy(), x.copy()
                xp[k] += h
                xm[k] -= h
                jac[:, k] = (self.rhs(t, xp) - self.rhs(t, xm)) / (2 * h)
        finally:
            self._memo = None
        return jac


class _LeanPlan:
    """:meth:`Assembly._plan` compiled into programs of operations ``(model, its state
    slice, links to apply before, has it driven inputs?, evaluate its outputs: True, False
    or the output indices to select)``: ``rhs_program``
    (the plan's steps, then the links into every model from evaluations made after its
    last), ``full_program`` (steps and finals) and ``step_program`` (the steps the inputs of
    the models with a discrete state, ``stepping``, need: :func:`_needed`).  A link is
    applied only when its source has been evaluated since it was last applied to that
    target (the same numbers as applying every link at every step: the outputs of an
    evaluation do not change).  An evaluation followed by links into its own model (at
    inputs not settled yet) of a model with its own ``Model.selected_outputs`` selects the
    settled outputs read from it, and so does every evaluation in the right-hand side's and
    the discrete states' programs (:meth:`_program`'s ``select_last``).
    ``plan`` is the plan, or None for an algebraic loop; the rest is what it was made
    from."""

    def __init__(self, asm: Assembly, plan):
        self.models, self.order = tuple(asm.models), list(asm.order)
        self.links, self.n_links = asm.links, len(asm.links)
        self.driven_key = (asm.__dict__.get("_driven_version", 0), len(asm.driven))
        self.driven_models = {i for i, e in asm.driven.items() if e}
        self.plan = None if plan is None else self
        if plan is None:
            return
        incoming, steps, finals = plan
        self.defaults = [m.default_inputs() for m in asm.models]
        self.slices = list(asm.slices)
        self.states = [(i, sl) for i, sl in enumerate(asm.slices) if sl.stop > sl.start]
        self.deps = [_feedthrough(m) for m in asm.models]
        self.rhs_program = self._program(asm, incoming, steps, asm.order, select_last=True)
        self.full_program = self._program(asm, incoming, steps + finals, [])
        # the models with a discrete state (their own end_step) and the evaluations their
        # settled inputs need
        self.stepping = [i for i, m in enumerate(asm.models)
                         if type(m).end_step is not Model.end_step]
        self.step_program = self._program(
            asm, incoming, [steps[q] for q in _needed(incoming, [i for i, _ in steps],
                                                      self.stepping)],
            self.stepping, select_last=True)
        self.run_rhs = self._compiled(self.rhs_program, rhs=True)
        self.run_full = self._compiled(self.full_program, rhs=False)
        self.run_step = self._compiled(self.step_program, rhs=False)

    def _compiled(self, program: tuple, rhs: bool):
        """``program`` as one Python function of (models, driven inputs, t, x) in straight
        lines (no loop over its operations: about 3 us less per right-hand side on the
        default scenario than interpreting it), looking the models' methods up at every
        call.  It returns the models' derivatives, concatenated (``rhs``; those of the models
        with states, at the inputs the program leaves), or the inputs of every model (fresh
        arrays) and the outputs evaluated (None for a model not evaluated; only those
        selected when its last evaluation selects, which ``full_program``'s never do)."""
        n = len(self.defaults)
        with_states = [i for i, _ in self.states]
        used = sorted({i for i, *_ in program} | set(with_states if rhs else range(n)))
        names: dict = {"concatenate": np.concatenate, "empty": np.empty, "drive": _drive}
        lines = ["def run(models, driven, t, x):"]
        for i in used:
            names[f"D{i}"], names[f"S{i}"] = self.defaults[i], self.slices[i]
            lines.append(f"    m{i} = models[{i}]; x{i} = x[S{i}]; u{i} = D{i}.copy()")
        evaluated = set()
        # in a right-hand side, a model whose last entry evaluates selected outputs at its
        # final inputs and that gives them with its derivatives from one evaluation
        # (its own Model.outputs_and_derivatives) is asked for both at once
        last = {i: k for k, (i, *_) in enumerate(program)}
        both = {i for i, k in last.items() if rhs and i in with_states
                and program[k][4] is not True and program[k][4] is not False
                and type(self.models[i]).outputs_and_derivatives
                is not Model.outputs_and_derivatives}
        for k, (i, _, links, driven, evaluate) in enumerate(program):
            for j, (ia, s, ib) in enumerate(links):
                names[f"A{k}_{j}"], names[f"B{k}_{j}"] = ia, ib
                lines.append(f"    u{i}[A{k}_{j}] = y{s}[B{k}_{j}]")
            if driven:
                lines.append(f"    drive(driven[{i}], x{i}, u{i})")
            if evaluate is True:
                lines.append(f"    y{i} = m{i}.outputs(t, x{i}, u{i})")
            elif evaluate is not False:     # the outputs read from it (:meth:`_program`)
                names[f"P{k}"] = evaluate
                if i in both and k == last[i]:
                    lines.append(f"    y{i}, dx{i} = m{i}.outputs_and_derivatives("
                                 f"t, x{i}, u{i}, P{k})")
                else:
                    lines.append(f"    y{i} = m{i}.selected_outputs(t, x{i}, u{i}, P{k})")
            if evaluate is not False:
                evaluated.add(i)
        if rhs:
            parts = "".join(f"dx{i}, " if i in both else f"m{i}.derivatives(t, x{i}, u{i}), "
                            for i in with_states)
            lines.append(f"    return concatenate(({parts}))" if parts else "    return empty(0)")
        else:
            lines.append("    return [" + ", ".join(f"u{i}" for i in range(n)) + "], ["
                         + ", ".join(f"y{i}" if i in evaluated else "None" for i in range(n))
                         + "]")
        exec(compile("\n".join(lines), "<monolithic program>", "exec"), names)
        return names["run"]

    def _program(self, asm: Assembly, incoming, evaluations: list, tail: list[int],
                 select_last: bool = False):
        """The program of ``evaluations`` ((model, mask of its inputs settled there), in
        order), then the links into the models of ``tail``.  With ``select_last`` (a program
        whose outputs no one reads but its links: the right-hand side's, the discrete
        states'), a model's last evaluation also asks only for the outputs read from it
        where the model has its own ``Model.selected_outputs`` (the bogie's wheel forces
        for the track, without the sliding mean of Y/Q that no link reads)."""
        settled = [~(self.deps[i] & ~ok).any(axis=1) for i, ok in evaluations]
        evaluations = [i for i, _ in evaluations]
        evaluated: dict[int, int] = {}          # model -> position of its latest evaluation
        applied: dict[tuple[int, int], int] = {}  # (target, link) -> source's position then
        entries = []                            # (model, [(ia, source position, ib)], evaluate?)

        def links_into(i):
            out = []
            for no, (ia, s, ib) in enumerate(incoming[i]):
                if s in evaluated and applied.get((i, no)) != evaluated[s]:
                    applied[(i, no)] = evaluated[s]
                    out.append((ia, evaluated[s], ib))
            return out

        for pos, i in enumerate(evaluations):
            entries.append((i, links_into(i), True))
            evaluated[i] = pos
        for i in tail:
            links = links_into(i)
            if links or i in self.driven_models:
                entries.append((i, links, False))
        # an evaluation followed by links into its own model is at inputs not settled yet:
        # of a model that computes some outputs alone (its own Model.selected_outputs) only
        # the settled outputs read from it are asked for (its unsettled ones, which no
        # settled value depends on, are not passed on: their inputs keep their defaults
        # until a later evaluation's), and the links read their positions in them
        partial = [bool(evaluate) and type(asm.models[i]).selected_outputs
                   is not Model.selected_outputs
                   and (select_last
                        or any(j == i and later for j, later, _ in entries[pos + 1:]))
                   for pos, (i, _, evaluate) in enumerate(entries)]
        for k, (i, links, evaluate) in enumerate(entries):
            kept = []
            for ia, q, ib in links:
                if partial[q]:
                    ok = settled[q][ib]
                    ia, ib = np.asarray(ia)[ok], np.asarray(ib)[ok]
                if len(ia):
                    kept.append((ia, q, ib))
            entries[k] = (i, kept, evaluate)
        read: dict[int, set] = {}
        for _, links, _ in entries:
            for _, q, ib in links:
                read.setdefault(q, set()).update(np.asarray(ib).tolist())
        modes = [np.array(sorted(read.get(pos, ())), dtype=np.intp) if partial[pos]
                 else evaluate for pos, (_, _, evaluate) in enumerate(entries)]
        program = []
        for (i, links, _), mode in zip(entries, modes):
            ops = []
            for ia, q, ib in links:
                if partial[q]:
                    ib = np.searchsorted(modes[q], ib)
                ops.append((_selector(ia), evaluations[q], _selector(ib)))
            if mode is not False or ops or i in self.driven_models:
                program.append((i, asm.slices[i], tuple(ops), i in self.driven_models, mode))
        return tuple(program)


def _feedthrough(model) -> np.ndarray:
    """(outputs, inputs) bool matrix of ``model``'s declared direct feed-through
    (``Model.output_dependencies``; every output on every input when it declares none)."""
    n_in, n_out = len(model.input_specs), len(model.output_specs)
    declared = model.output_dependencies()
    if declared is None:
        return np.ones((n_out, n_in), dtype=bool)
    dep = np.zeros((n_out, n_in), dtype=bool)
    for o, v in enumerate(model.output_specs):
        dep[o, [model.input_index(name) for name in declared[v.name]]] = True
    return dep


def _drive(entries, x_i: np.ndarray, u: np.ndarray) -> None:
    """The driven inputs ``entries`` ((input index, value or function of (x_i, u)), in
    order: :meth:`Assembly.drive`) of one model into its inputs ``u``."""
    for k, value in entries:
        u[k] = value(x_i, u) if callable(value) else value


def _needed(incoming, evaluations: list[int], targets: list[int]) -> list[int]:
    """The positions in ``evaluations`` (model indices), in order, of the evaluations that
    the inputs of ``targets`` after the last one depend on: each target's sources' last
    evaluations, and recursively the last evaluations before each of those of its own
    sources.  Run alone they give these inputs the same values as the whole list."""
    def last_before(s: int, p: int):
        return next((q for q in range(p - 1, -1, -1) if evaluations[q] == s), None)

    todo = [last_before(s, len(evaluations)) for d in targets for _, s, _ in incoming[d]]
    keep: set[int] = set()
    while todo:
        q = todo.pop()
        if q is None or q in keep:
            continue
        keep.add(q)
        todo.extend(last_before(s, q) for _, s, _ in incoming[evaluations[q]])
    return sorted(keep)


def _selector(index: np.ndarray):
    """A slice for consecutive indices (cheaper to apply), else the index array."""
    index = np.asarray(index, dtype=np.intp)
    if len(index) and np.array_equal(index, np.arange(index[0], index[0] + len(index))):
        return slice(int(index[0]), int(index[0]) + len(index))
    return index


#: scipy solvers the monolithic run accepts (solve_ivp names)
METHODS = ("DOP853", "Radau", "BDF", "LSODA", "RK45")
#: the implicit ones, which take a Jacobian
IMPLICIT_METHODS = ("Radau", "BDF", "LSODA")
#: Jacobians of the implicit methods: the assembly's central differences
#: (:meth:`Assembly.jacobian`) or scipy's own forward differences
JACOBIANS = ("assembly", "scipy")
#: the reference's solver and tolerances (relative [1], absolute in the states' SI units):
#: why, in :func:`simulate_monolithic`'s docstring
DEFAULT_METHOD, DEFAULT_RTOL, DEFAULT_ATOL = "DOP853", 1e-6, 1e-8


def simulate_monolithic(scenario: Scenario, output_dir, rtol: float = DEFAULT_RTOL,
                        atol: float = DEFAULT_ATOL, method: str = DEFAULT_METHOD,
                        jacobian: str = "assembly", max_step: float = np.inf):
    """Solve the assembled ODE with a scipy solver (``method``, one of ``METHODS``) at
    tolerances ``rtol`` [1] and ``atol`` (in the states' SI units) and write the same results
    file as ``railcosim.master.run.simulate`` (same columns, same communication points, same
    decimation).

    The default is DOP853 (explicit, 8th order) at rtol 1e-6, atol 1e-8; until issue 13 it
    was the same at rtol 1e-8, atol 1e-10 (``rtol=1e-8, atol=1e-10``, or ``railcosim run
    --monolithic --rtol 1e-8``, still gives it).  Measured over 0 to 0.86 s, through the
    first flange impact, recording every signal of the scenario every 0.1 ms
    (``python benchmarks/monolithic_solvers.py``; rhs: the right-hand sides per simulated
    second, the Jacobians' included; peak: the leading wheelset's peak guiding force against
    DOP853 at 1e-8; signals: the largest deviation of a recorded signal from it, relative to
    that signal's largest magnitude):

    ====================  ===============================  ===============================
    run (atol = rtol/100)  y32_defect_2.1mm                 y32_defect_4.6mm
    ====================  ===============================  ===============================
    ..                     rhs/s    peak [%]    signals     rhs/s    peak [%]    signals
    DOP853 1e-8            36553    (10.398 kN)             53043    (68.123 kN)
    DOP853 1e-7            26371    -3.1e-6     2.2e-6      40907    +1.7e-6     4.3e-6
    DOP853 1e-6            18348    -4.5e-5     3.1e-5      31457    -3.0e-6     2.4e-5
    DOP853 1e-5            13450    -1.8e-4     1.3e-3      22544    +6.8e-5     2.8e-4
    DOP853 1e-4            11437    +0.23       1.6e-2      16635    -0.070      4.4e-3
    RK45 1e-6              16788    +8.7e-6     2.2e-5      28516    -1.0e-4     5.5e-5
    LSODA 1e-6 (1)         57614    -6.1e-6     6.8e-6     108888    -1.2e-5     1.1e-4
    BDF 1e-6               49158    +2.2e-5     2.7e-5      42164    -9.3e-4     1.2e-4
    BDF 1e-6 (2)           31688    +1.6e-5     2.9e-5      32423    -6.1e-4     1.2e-4
    Radau 1e-6             41591    +4.9e-6     1.9e-6      89313    -3.7e-6     1.9e-6
    Radau 1e-5             26456    +4.9e-5     1.1e-5      66613    -3.0e-5     2.6e-5
    ====================  ===============================  ===============================

    The implicit methods with the assembly's Jacobian unless (2): scipy's forward
    differences; (1) with steps <= 0.5 ms.  Of their right-hand sides most are the
    Jacobians' (BDF 1e-6 on the 2.1 mm case: 13158 per s for the solver and 258 Jacobians
    of 120 each in the 0.86 s; Radau 1e-5: 8316 and 130): scipy rebuilt them 128-650 times in the
    0.86 s, and in flange contact (4.6 mm) even the solver's own count is above DOP853's
    (Radau 1e-6 47731 rhs/s, BDF 23048).  The stiff modes (-6.6k to -33k rad/s in flange
    contact) set the explicit methods' steps only below rtol ~1e-5 (the count levels off
    at 11k-17k rhs/s); above, the accuracy does.  rtol 1e-6 keeps the peak guiding force
    within 5e-5 % of the 1e-8 solution (the target: 0.01 %) and every signal within 3.1e-5
    of its range, for half (2.1 mm) and 0.59 (4.6 mm) of its right-hand sides; 1e-5 still
    holds the peak but not the signals (1.3e-3).  On the default scenario
    (``python benchmarks/monolithic_rtf.py --stop 0.3`` and ``--stop 3.0``, the compiled
    kernels of 01c2ea2, against ``--rtol 1e-8 --atol 1e-10`` alternately, CPU, medians of
    3): 0 to 0.3 s 7721 -> 4349 right-hand sides, real-time factor 1.02 -> 1.62; the whole
    3 s 101795 -> 49625, 0.78 -> 1.42 (about 42 us per right-hand side: the bogie's outputs
    twice, 2 x 7 us, the track's and the derivatives 4, the assembly's own work about 5,
    scipy's DOP853 about 11, the recording 7).  Since issue 13's item 5 (the bogie's first
    evaluation its speed and position alone, the programs as straight-line functions, the
    solver's right-hand side without the per-call check; the same 49625 right-hand sides
    and results, byte for byte) the 3 s take 1.40-1.48 s of CPU on a quiet machine against
    1.93-2.04 s for 233cef1 (alternately, ``--stop 3 --repeat 3``): real-time factor
    2.03-2.15 (1.66-1.88 with the other core busy), about 28 us per right-hand side: the
    models' calls 12.6, the assembly's own work 4, scipy's DOP853 (its stages, step control
    and dense output) about 8, the recording at the 6000 communication points (the
    discrete states' inputs, the outputs of every other one) about 3.  Fewer right-hand
    sides would need other results: a fifth of the steps at rtol 1e-6 are set by the track's
    rail velocities at atol 1e-8; atol 1e-7 on those ten states alone (a per-state atol given
    to ``solve_ivp`` directly, not an option here) takes 39092 instead of 49625 over the 3 s
    with the peak guiding force -6.6e-4 % from the 1e-8 solution (now -4.7e-5 %) and the
    leading wheelset's guiding forces, lateral position and Y/Q means within 4.5e-4 of their
    ranges (now 5.2e-5); over the 0.86 s of the table 12608
    instead of 15881 (-6.8e-4 %, 2.0e-4) and, 4.6 mm, 21548 instead of 26147 (+7e-7 %,
    2.9e-5).  atol 1e-7 on every state: 37370, +1.2e-3 %, 8.5e-4.

    ``method = "Radau"``, ``"BDF"`` or ``"LSODA"`` are there for stiffer models (LSODA with
    ``max_step``: started at the scenario's equilibrium, it otherwise steps over the
    defect); they take ``jacobian``: ``"assembly"``, the central differences of
    :meth:`Assembly.jacobian` (the evaluations of the models a column leaves alone reused),
    or ``"scipy"``, scipy's forward differences.  ``max_step`` [s] bounds the solver's
    steps.

    Returns a ``RunResult``; its ``algorithm_stats`` hold the solver's right-hand sides
    (``rhs_calls``), its Jacobians (``jacobians``), LU decompositions (``lu_decompositions``)
    and every right-hand side evaluated, the Jacobians' included (``rhs_total``).  Stop
    conditions are checked on the recorded points: the results end at the first point where
    one holds.  The models' discrete states (``Model.end_step``, e.g. the bogie's sliding
    mean of Y/Q over track) advance at every communication point, recorded or not, as in
    the FMUs, so that both give the same means.
    """
    import time as _time
    from pathlib import Path

    from scipy.integrate import BDF, DOP853, LSODA, RK45, Radau

    SOLVERS = {"DOP853": DOP853, "Radau": Radau, "BDF": BDF, "LSODA": LSODA, "RK45": RK45}

    from railcosim.master.recorder import CsvRecorder
    from railcosim.master.run import RunResult
    from railcosim.master.scenario import COMPARISONS, check_settings, parse_condition

    s = scenario.simulation
    check_settings(s)
    if method not in METHODS:
        raise ScenarioError(f"monolithic: method '{method}' is not one of "
                            f"{', '.join(METHODS)}")
    if not (rtol > 0.0 and atol >= 0.0):
        raise ScenarioError(f"monolithic: rtol {rtol!r} must be > 0 and atol {atol!r} >= 0")
    if not max_step > 0.0:
        raise ScenarioError(f"monolithic: max_step {max_step!r} s is not > 0")
    if jacobian not in JACOBIANS:
        raise ScenarioError(f"monolithic: jacobian '{jacobian}' is not one of "
                            f"{', '.join(JACOBIANS)}")
    asm = Assembly.from_scenario(scenario)
    index = {n: i for i, n in enumerate(asm.names)}
    if scenario.output.signals is None:
        signals = [(n, v.name) for n, m in zip(asm.names, asm.models) for v in m.output_specs]
    else:
        signals = [tuple(ref.split(".", 1)) for ref in scenario.output.signals]
    units = [asm.models[index[c]].output_specs[asm.models[index[c]].output_index(v)].unit
             for c, v in signals]
    # per model: the positions of its recorded signals in a row and their output indices
    picks = []
    for i, m in enumerate(asm.models):
        pos = [k for k, (c, _) in enumerate(signals) if index[c] == i]
        if pos:
            picks.append((i, np.array(pos), np.array([m.output_index(signals[k][1])
                                                      for k in pos])))
    n_steps = int(round((s.stop_time - s.start_time) / s.step))
    every = scenario.output.decimation
    recorded = set(range(0, n_steps + 1, every)) | {n_steps}
    # every communication point (the discrete states advance at each); the last one is the
    # stop time (no rounding past it)
    t_eval = np.minimum(s.start_time + np.arange(n_steps + 1) * s.step, s.stop_time)
    out_dir = Path(output_dir)
    wall0 = _time.perf_counter()
    x0 = asm.initial_state()
    options = {}
    if method in IMPLICIT_METHODS and jacobian == "assembly":
        options["jac"] = lambda t, y: asm.jacobian(y, t)
    # the solver stepped here rather than by solve_ivp (the same steps and, at every
    # communication point, the same dense output, so the same numbers): each step's
    # points are recorded as it is taken, so that memory stays flat however long the run,
    # and a stop condition ends the integration itself
    solver = SOLVERS[method](asm.frozen_rhs(), float(s.start_time), x0, float(s.stop_time),
                             vectorized=False, rtol=rtol, atol=atol, max_step=max_step,
                             **options)
    stops = [(f"{c}.{v} {op} {val:g}", index[c], asm.models[index[c]].output_index(v),
              COMPARISONS[op], val) for c, v, op, val in map(parse_condition, s.stop_when)]
    recorder = CsvRecorder(out_dir / "results.csv", [f"{c}.{v}" for c, v in signals], units)
    stop_reason, status, message = None, None, ""
    row = np.empty(len(signals))
    advance = asm.frozen_end_step()
    j, done, solver_cpu = 0, None, 0.0       # the next point, the last one done [s]
    try:
        while status is None and stop_reason is None:
            c0 = _time.process_time()
            message = solver.step()
            status = {"failed": -1, "finished": 0}.get(solver.status)
            # the points up to the step's end, as solve_ivp takes them (t_eval <= t)
            times = t_eval[j:j if status == -1 else
                           int(np.searchsorted(t_eval, solver.t, side="right"))]
            if times.size:
                states = np.ascontiguousarray(solver.dense_output()(times).T)
            solver_cpu += _time.process_time() - c0
            for k, t in enumerate(times):
                x = states[k]
                done = t
                if j + k not in recorded:   # the discrete states need their models' inputs
                    advance(t, x)
                    continue
                us, ys = asm.inputs_outputs(t, x)
                for m, sl, u in zip(asm.models, asm.slices, us):
                    m.end_step(t, x[sl], u)
                for i, pos, idx in picks:
                    row[pos] = ys[i][idx]
                recorder.record(t, row)
                for text, i, k_out, op, val in stops:
                    if op(ys[i][k_out], val):
                        stop_reason = f"stopped at t = {t:.6g} s: {text}"
                if stop_reason:
                    break
            j += times.size
    finally:
        recorder.close()
    wall = _time.perf_counter() - wall0
    done = 0.0 if done is None else float(done) - s.start_time
    success = status != -1
    error = None if success else f"monolithic: {method} failed: {message}"
    bound = {f"{b.target}.{b.parameter}": {
        "value": asm.model(b.source).calculated_parameters()[b.calculated],
        "unit": next(v.unit for v in asm.model(b.source).calculated_parameter_specs()
                     if v.name == b.calculated),
        "source": f"{b.source}.{b.calculated}"} for b in asm.bindings}
    stats = {"rhs_calls": int(solver.nfev), "jacobians": int(solver.njev),
             "lu_decompositions": int(solver.nlu), "rhs_total": asm.rhs_calls,
             "method": method, "rtol": rtol, "atol": atol, "max_step": max_step,
             "solver_cpu_s": solver_cpu}
    return RunResult(out_dir / "results.csv", success, error, int(round(done / s.step)),
                     done, wall, s, {}, stop_reason, stats, bound_parameters=bound)
