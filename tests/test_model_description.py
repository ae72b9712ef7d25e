"""The model descriptions other tools read (issue 15, item 3).

Every railcosim FMU's modelDescription carries ``min``/``max`` equal to its parameters'
finite ranges, a DefaultExperiment from the model's declared step, output dependencies equal
to the model's declared direct feed-through, the InitialUnknowns FMI 2.0 requires, and a
``documentation/index.html`` naming every variable; ``fmpy.validation.validate_fmu`` has
nothing to say.  The declared feed-through is checked against the equations: each input is
perturbed at several states and parameter sets (flange contact, speed from the car body, an
instantaneous Y/Q, curves, irregularities, six axles, traction, standstill) and no output
outside its declaration may change; every declared dependency must show up at least once,
except for the indicator and largest-of outputs listed in ``SELECTORS``.
"""

from __future__ import annotations

import html
import math
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from railcosim.fmus.common.documentation import model_class_of
from railcosim.fmus.common.fmu_base import DIAGNOSTICS, SOLVER_PARAMETERS
from railcosim.fmus.common.model import Model
from railcosim.master import build

SPECS = {**build.PRODUCT_FMUS, **build.TEST_FMUS}

#: size of the perturbation of an input, by its unit (well above rounding, small enough to
#: keep a contact state: 0.1 mm on a rail)
PERTURBATION = {"m": 1e-4, "m/s": 1e-2, "m/s2": 0.1, "rad": 1e-4, "rad/s": 1e-3, "1/m": 1e-4,
                "N": 1e3, "N.m": 1e3, "1": 1e-2}
#: an output "changes" when it moves by more than this share of its size (at least 1e-3 of
#: its unit): a rounding residue of an exactly cancelling term stays far below (2e-16)
RELATIVE_CHANGE = 1e-12

#: outputs whose declared dependencies cannot all show at a few states: flags (they change
#: only where a threshold is crossed) and the largest of several wheels (it reads only the
#: wheel that is largest).  They are still checked to change only where declared.
SELECTORS = {
    "Y32Bogie": ("derailment", "max_nadal_ratio", "flange_contact", "macro_slip"),
    "CoCoBogie": ("derailment", "max_nadal_ratio", "flange_contact", "macro_slip"),
}


def _model_class(name: str) -> type[Model]:
    return model_class_of(SPECS[name])


@pytest.fixture(scope="module")
def descriptions(fmu_paths):
    return {name: read_model_description(str(fmu_paths[name])) for name in SPECS}


# -- the declarations ------------------------------------------------------------------
@pytest.mark.parametrize("name", SPECS)
def test_every_model_declares_its_feedthrough_and_step(name):
    cls = _model_class(name)
    model = cls()
    assert model.declares_output_dependencies, f"{name} declares no output dependencies"
    deps = model.output_dependencies()
    assert list(deps) == [v.name for v in model.output_specs]
    inputs = [v.name for v in model.input_specs]
    for out, names in deps.items():
        assert list(names) == sorted(set(names), key=inputs.index), out
    assert cls.default_step > 0.0
    assert cls.default_stop_time is None or cls.default_stop_time > cls.default_step
    # each class states its own step, none falls back on Model's
    assert "default_step" in {k for c in cls.__mro__[:-1] if c is not Model for k in vars(c)}


def test_an_undeclared_model_depends_on_every_input_and_a_bad_one_is_refused():
    from railcosim.fmus.common.model import StructureError, Variable

    class Loose(Model):
        role = "test"

        def _build(self):
            self.input_specs = (Variable("u", "1", "in"),)
            self.output_specs = (Variable("y", "1", "out"),)

    assert Loose().output_dependencies() is None
    assert not Loose().declares_output_dependencies

    class Bad(Loose):
        def _declare_output_dependencies(self):
            return {"y": ("w",)}

    with pytest.raises(StructureError, match="'y' is declared to depend on w"):
        Bad().output_dependencies()


# -- the modelDescription ----------------------------------------------------------------
@pytest.mark.parametrize("name", SPECS)
def test_validate_fmu_has_no_message(fmu_paths, name):
    assert validate_fmu(str(fmu_paths[name])) == []


@pytest.mark.parametrize("name", SPECS)
def test_min_max_are_the_parameter_ranges(descriptions, name):
    md = descriptions[name]
    by_name = {v.name: v for v in md.modelVariables}
    specs = (*_model_class(name).parameter_specs(), *SOLVER_PARAMETERS)
    ranged = 0
    for p in specs:
        v = by_name[p.name]
        assert v.causality == "parameter"
        if p.kind not in ("real", "integer"):
            assert v.min is None and v.max is None
            continue
        convert = float if p.kind == "real" else int
        for attr, bound in (("min", p.low), ("max", p.high)):
            text = getattr(v, attr)
            if math.isfinite(bound):
                assert text is not None, f"{name}: {p.name} has no {attr}"
                assert convert(text) == bound, (p.name, attr, text, bound)
                ranged += 1
            else:
                assert text is None, (p.name, attr)
        start = convert(v.start)
        assert start == p.default, (p.name, v.start, p.default)
        assert p.low <= start <= p.high, (p.name, start)
    assert ranged > 0


@pytest.mark.parametrize("name", SPECS)
def test_default_experiment_is_the_models_step(descriptions, name):
    cls = _model_class(name)
    experiment = descriptions[name].defaultExperiment
    assert experiment is not None
    assert float(experiment.startTime) == 0.0
    assert float(experiment.stepSize) == cls.default_step
    stop = experiment.stopTime
    assert (None if stop is None else float(stop)) == cls.default_stop_time


@pytest.mark.parametrize("name", SPECS)
def test_output_dependencies_are_the_declared_ones(descriptions, name):
    md = descriptions[name]
    declared = _model_class(name)().output_dependencies()
    assert [u.variable.name for u in md.outputs] == list(declared)
    for unknown in md.outputs:
        assert unknown.dependencies is not None, unknown.variable.name
        got = [v.name for v in unknown.dependencies]
        assert got == list(declared[unknown.variable.name]), unknown.variable.name
        assert all(v.causality == "input" for v in unknown.dependencies)
    # FMI 2.0 (section 2.2.8): in co-simulation every output with initial="calculated" and
    # every calculatedParameter is an initial unknown (ascending index: the calculated
    # parameters are registered last); ours list no dependencies (they may read every
    # parameter and input)
    calculated = [v.name for v in _model_class(name)().calculated_parameter_specs()]
    assert [u.variable.name for u in md.initialUnknowns] == list(declared) + calculated
    assert all(u.dependencies is None for u in md.initialUnknowns)


@pytest.mark.parametrize("name", SPECS)
def test_documentation_names_every_variable(fmu_paths, descriptions, name):
    with zipfile.ZipFile(fmu_paths[name]) as zf:
        page = zf.read("documentation/index.html").decode("utf-8")
    md = descriptions[name]
    for v in md.modelVariables:
        row = f"<tr><td>{html.escape(v.name)}</td><td>{v.causality}</td>"
        assert row in page, v.name
        if v.unit is not None:
            assert f"<td>{html.escape(v.unit)}</td>" in page.split(row, 1)[1].split("</tr>")[0]
    assert {v.name for v in md.modelVariables} >= {v.name for v in DIAGNOSTICS}
    for text in ("needsExecutionTool", "numpy", "CPython 3.", "Default experiment",
                 f"communication step {md.defaultExperiment.stepSize}"):
        assert text in page, text
    cls = _model_class(name)
    for p in cls.parameter_specs():
        if p.kind == "real" and math.isfinite(p.high):
            assert f"<td>{p.high!r}</td>" in page, p.name


# -- the feed-through against the equations -----------------------------------------------
def _perturbations(model: Model) -> np.ndarray:
    return np.array([PERTURBATION.get(v.unit, 1e-3) for v in model.input_specs])


def _feedthrough(model: Model, t: float, x: np.ndarray, u: np.ndarray) -> dict[str, set[str]]:
    """Per output, the inputs whose perturbation changes it at (t, x, u)."""
    y0 = np.asarray(model.outputs(t, x, u), dtype=float)
    assert np.all(np.isfinite(y0))
    outs = [v.name for v in model.output_specs]
    seen: dict[str, set[str]] = {n: set() for n in outs}
    for j, (spec, du) in enumerate(zip(model.input_specs, _perturbations(model))):
        u1 = u.copy()
        u1[j] += du
        y1 = np.asarray(model.outputs(t, x, u1), dtype=float)
        size = np.maximum(np.maximum(np.abs(y0), np.abs(y1)), 1e-3)
        for k in np.flatnonzero(np.abs(y1 - y0) > RELATIVE_CHANGE * size):
            seen[outs[k]].add(spec.name)
    return seen


def _random_state(model: Model, x: np.ndarray, rng, scale: float = 1.0) -> np.ndarray:
    size = {"m": 1e-3, "rad": 1e-3, "m/s": 1e-2, "rad/s": 1e-2, "1": 0.05}
    noise = np.array([size.get(s.unit, 1e-3) for s in model.state_specs])
    return x + scale * noise * rng.standard_normal(x.size)


def _bogie_cases(name: str, rng):
    cls = _model_class(name)
    clearance = cls().p["contact.flange_clearance"]
    carbody = {"speed.source": "carbody", "contact.friction_law": "curtius-kniffler",
               "derailment.y_over_q_length": 0.0}
    # a tabulated profile: its contact angle changes with the shift (a cone's does not)
    table = {"contact.profile": "table", "contact.profile_file": "s1002_uic60_1435.csv"}
    for params in ({}, carbody, {"initial.lateral": clearance + 1.5e-3},
                   {"initial.lateral": -(clearance + 1.5e-3)},
                   {**carbody, "initial.lateral": clearance + 1.5e-3}, {**carbody, **table}):
        model = cls(params)
        u = model.default_inputs()
        u[model.input_index("carbody.speed")] = 30.0
        u[model.input_index("carbody.acceleration")] = 0.2
        u[model.input_index("carbody.position")] = 5.0
        x0 = model.initial_state()
        yield model, 0.3, x0, u
        curved = u.copy()
        for v in model.input_specs:
            k = model.input_index(v.name)
            if v.name.endswith(".curvature"):
                curved[k] = 1.0 / 600.0
            elif v.name.endswith(".cant"):
                curved[k] = 0.05
            elif v.unit in ("m", "rad") and ".rail" in v.name or "track_roll" in v.name:
                curved[k] = 1e-4 * rng.standard_normal()
            elif v.unit == "m/s" and ".rail" in v.name:
                curved[k] = 1e-3 * rng.standard_normal()
            elif v.unit in ("N", "N.m"):
                curved[k] = 1e3 * rng.standard_normal()
        moved = x0.copy()
        n_q = 2 * model.n_q          # positions and rates; keep the contact loaded
        moved[:n_q] = _random_state(model, x0, rng, 0.2)[:n_q]
        yield model, 0.7, moved, curved


def _track_cases(name: str, rng):
    cls = _model_class(name)
    shaped = {"n_axles": 6, "irregularity.kind": "defect",
              "irregularity.defect_vertical_amplitude": 1e-3, "irregularity.defect_start": 15.0,
              "design.segments": "tangent 10; clothoid 40; arc 1000 radius=1600 cant=0.1"}
    # the design is piecewise linear in s: its rates change with the position only where a
    # piece ends, so the third case puts every axle 0.05 mm before the clothoid's end
    at_kink = {**shaped, **{f"axle{i}.offset": 0.0 for i in range(1, 7)}}
    for params, position in (({}, 26.3), (shaped, 26.3), (at_kink, 50.0 - 5e-5)):
        model = cls(params)
        u = model.default_inputs()
        u[model.input_index("vehicle.speed")] = 66.22
        u[model.input_index("vehicle.position")] = position
        for v in model.input_specs:
            if v.name.endswith("force_vertical"):
                u[model.input_index(v.name)] = -55e3 + 1e3 * rng.standard_normal()
            elif v.name.endswith("force_lateral"):
                u[model.input_index(v.name)] = 3e3 * rng.standard_normal()
        x0 = model.initial_state()
        yield model, 0.3, x0, u
        if model.n_states:
            yield model, 0.3, _random_state(model, x0, rng), u


def _carbody_cases(name: str, rng):
    cls = _model_class(name)
    # traction on, the dampers that read vx and the yaw rate, a train behind the hook (the
    # coach has none: its hook force and resistances are then zero)
    driven = {"traction.mode": "adhesion", "traction.max_force": 2e5,
              "secondary.damping_x": 1e4, "secondary.yaw_damping": 1e4,
              "wagons.mass": 5e5, "wagons.resistance_constant": 1.6e-3,
              "locomotive.resistance_constant": 3e3}
    for params in ({}, driven):
        model = cls(params)
        u = model.default_inputs()
        for v in model.input_specs:
            k = model.input_index(v.name)
            if ".frame." in v.name:
                u[k] = (1e-3 if v.unit in ("m", "rad") else 1e-2) * rng.standard_normal()
            elif v.name.endswith("curvature"):
                u[k] = 1.0 / 300.0
            elif v.name.endswith("cant"):
                u[k] = 0.05
        x0 = model.initial_state()
        speed = model.state_index("train.speed")
        for v_train in (0.0, 20.0):          # standstill (held by the resistances), running
            x = _random_state(model, x0, rng)
            x[model.state_index("train.position")] = x0[model.state_index("train.position")]
            x[speed] = v_train
            yield model, 1.0, x, u
            # each axle the lightest in turn: "equal" distribution reads the lightest one
            for axle in model.io.load_index[0].tolist() + model.io.load_index[1].tolist():
                lighter = u.copy()
                lighter[axle] -= 5e3
                yield model, 1.0, x, lighter


def _test_model_cases(name: str, rng):
    cls = _model_class(name)
    variants = [{}]
    if name == "OscillatorCoupling":
        variants.append({"coupling_damping": 0.5})
    for params in variants:
        model = cls(params)
        u = model.default_inputs() + 0.3
        x0 = model.initial_state()
        yield model, 0.5, x0, u
        if model.n_states:
            yield model, 0.5, _random_state(model, x0, rng), u


def _cases(name: str):
    rng = np.random.default_rng(15)
    role = _model_class(name).role
    return {"bogie": _bogie_cases, "track": _track_cases, "carbody": _carbody_cases}.get(
        role, _test_model_cases)(name, rng)


@pytest.mark.parametrize("name", SPECS)
def test_declared_feedthrough_holds_in_the_equations(name):
    """No output changes with an input it is not declared to depend on, at any case; every
    declared dependency shows at one case at least (``SELECTORS`` aside)."""
    declared = _model_class(name)().output_dependencies()
    shown: dict[str, set[str]] = {n: set() for n in declared}
    undeclared = []
    n_cases = 0
    for model, t, x, u in _cases(name):
        n_cases += 1
        for out, inputs in _feedthrough(model, t, x, u).items():
            extra = inputs - set(declared[out])
            if extra:
                undeclared.append((dict(model.params), out, sorted(extra)))
            shown[out] |= inputs
    assert n_cases >= 1
    assert not undeclared, undeclared[:10]
    skip = set(SELECTORS.get(name, ()))
    never = {out: sorted(set(deps) - shown[out]) for out, deps in declared.items()
             if not any(out == s or out.endswith("." + s) for s in skip)
             and set(deps) - shown[out]}
    assert not never, f"declared but never seen: {dict(list(never.items())[:10])}"


@pytest.mark.parametrize("name", ["Y32Bogie", "CoCoBogie"])
def test_feedthrough_cases_include_flange_contact(name):
    contacts = set()
    for model, t, x, u in _cases(name):
        y = model.outputs(t, x, u)
        for side in ("left", "right"):
            if y[model.output_index(f"axle1.{side}.flange_contact")] == 1.0:
                contacts.add(side)
    assert contacts == {"left", "right"}
