"""Co-simulation algorithms behind one interface, their registry, and the coupling
parameters they give every FMU.

``CouplingAlgorithm`` is what the execution (``railcosim.master.execution``) needs of an
algorithm: built from the ``Exchange`` plan, the stepping ``order`` and the ``System``,
it takes one communication step [t, t + H] with ``step(t, h)``, tells beforehand which
inputs of each component carry values of t + H (``step_end_inputs``, set in the FMUs as
``coupling.step_end_inputs``) and reports its work with ``stats()``.  An algorithm only
sequences ``Component`` calls through the ``Exchange``: per step and per component, one
batched get of the outputs it must provide and one batched set of the inputs it receives.

* Jacobi: all inputs are set to the outputs of time t, then every component steps; then
  all outputs are read.  A change crosses one connection per step.
* Gauss-Seidel: components step one after the other in ``order``; each first receives the
  newest outputs (of time t + H from those already stepped) and its outputs are read right
  after its step.  A change crosses a whole chain in order in one step.
* implicit: Gauss-Seidel with the lagged inputs iterated to their values at t + H, with
  state rollback (``railcosim.master.implicit.ImplicitInterface``).

``ALGORITHMS`` maps the ``[simulation] algorithm`` names to the classes.
"""

from __future__ import annotations

from typing import ClassVar, Protocol, runtime_checkable

from .errors import ScenarioError
from .exchange import Exchange
from .implicit import ImplicitInterface
from .scenario import SimulationSettings
from .system import System


@runtime_checkable
class CouplingAlgorithm(Protocol):
    """The interface of a co-simulation algorithm (see the module docstring)."""

    #: the ``[simulation] algorithm`` name
    name: ClassVar[str]
    #: degree of the input polynomial the algorithm imposes on every FMU
    #: (``coupling.input_order``), or None for the scenario's ``coupling_order``
    input_order: ClassVar[int | None]

    def __init__(self, exchange: Exchange, order: list[str], system: System) -> None: ...

    def step(self, t: float, h: float) -> None:
        """Advance every component from ``t`` to ``t + h`` [s], setting every connected
        input before its doStep; the exchange's value table then holds the outputs at
        t + h, and the components the accepted step with no input set after it (so an
        observer's ``Probe`` reads outputs consistent with that step).  Raises CosimError
        when the step fails."""

    @staticmethod
    def step_end_inputs(system: System, order: list[str]) -> dict[str, list[str]]:
        """Per component, the inputs whose value set before doStep(t, H) belongs to t + H
        (``"*"``: all of them)."""

    def stats(self) -> dict[str, int]:
        """Counts of the work done so far: ``steps``, ``trials``, ``jacobian_builds``,
        ``halvings`` where the algorithm keeps them (the explicit schemes do one doStep per
        component per step and report nothing)."""


class _Explicit:
    """What Jacobi and Gauss-Seidel share: no iteration, no counts."""

    input_order = None

    def __init__(self, exchange: Exchange, order: list[str], system: System):
        self.exchange, self.order = exchange, order

    def stats(self) -> dict[str, int]:
        return {}


class Jacobi(_Explicit):
    name = "jacobi"

    def step(self, t: float, h: float) -> None:
        ex = self.exchange
        ex.write_all()
        for n in self.order:
            ex.components[n].do_step(t, h)
        ex.read_all()

    @staticmethod
    def step_end_inputs(system: System, order: list[str]) -> dict[str, list[str]]:
        """Inputs whose value set before doStep(t, H) belongs to t + H: none."""
        return {n: [] for n in order}


class GaussSeidel(_Explicit):
    name = "gauss-seidel"

    def step(self, t: float, h: float) -> None:
        ex = self.exchange
        for n in self.order:
            ex.write(n)
            ex.components[n].do_step(t, h)
            ex.read(n)

    @staticmethod
    def step_end_inputs(system: System, order: list[str]) -> dict[str, list[str]]:
        """Inputs fed by a component stepped earlier in ``order`` carry values of t + H."""
        rank = {n: k for k, n in enumerate(order)}
        return {n: [c.input for c in system.inputs_of(n) if rank[c.source] < rank[n]]
                for n in order}


#: the algorithms by ``[simulation] algorithm`` name
ALGORITHMS: dict[str, type[CouplingAlgorithm]] = {
    cls.name: cls for cls in (Jacobi, GaussSeidel, ImplicitInterface)}
ALGORITHM_NAMES = tuple(ALGORITHMS)


def algorithm_class(name: str) -> type[CouplingAlgorithm]:
    """The class of the algorithm called ``name`` (one of ``ALGORITHM_NAMES``)."""
    try:
        return ALGORITHMS[name]
    except KeyError:
        raise ScenarioError(f"[simulation] algorithm = {name!r} must be one of "
                            f"{', '.join(ALGORITHM_NAMES)}") from None


#: parameters every railcosim FMU has that belong to its integrator and to the coupling,
#: not to its model (``railcosim.fmus.common.fmu_base.SOLVER_PARAMETERS``)
SOLVER_PARAMETER_NAMES = frozenset(("solver.method", "solver.step", "coupling.input_order",
                                     "coupling.step_end_inputs", "solver.jacobian",
                                     "solver.jacobian_interval"))


def coupling_parameters(system: System, name: str, s: SimulationSettings,
                        step_end: list[str]) -> dict:
    """The component's own parameters plus the coupling settings the algorithm needs:
    ``coupling.input_order`` (the algorithm's own, else ``s.coupling_order``),
    ``coupling.step_end_inputs`` (``step_end``, from the algorithm's ``step_end_inputs``)
    and ``solver.step`` = ``s.solver_step`` [s]; a parameter the scenario gives wins."""
    params = dict(system.parameters.get(name, {}))
    variables = system.fmus[name].variables
    own_order = algorithm_class(s.algorithm).input_order
    input_order = s.coupling_order if own_order is None else own_order
    if "coupling.input_order" in variables:
        params.setdefault("coupling.input_order", input_order)
        params.setdefault("coupling.step_end_inputs", ",".join(step_end))
    elif input_order:
        raise ScenarioError(f"component '{name}' cannot extrapolate its inputs (no parameter "
                            "'coupling.input_order'); use coupling_order = 0")
    if s.solver_step is not None and "solver.step" in variables:
        params.setdefault("solver.step", s.solver_step)
    return params
