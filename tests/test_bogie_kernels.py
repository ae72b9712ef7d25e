"""The bogie's compiled kernels (``fmus/bogie/kernels.py``, issue 13): the same numbers as the
same functions interpreted (RAILCOSIM_NUMBA=0, in a subprocess) and as the implementation
before the kernels (``tests/data/bogie_reference.npz``, ``tests/bogie_kernel_cases.py``
says how it was made), on every case of ``bogie_kernel_cases.CASES`` (each profile x
creep law, tread and flange contact, curves, the car body's speed, motors, spin moment, the
3-D terms off, the friction law).

Agreement is measured two ways on the derivative and the output vector of each case:
per vector, max|a - b| / max|b|; and per element, |a - b| / max(|b|, floor) with the
absolute floor 1e-9 times the vector's largest element: an element that much smaller than
the largest is a sum of terms of that size cancelled to it (a small acceleration of a body
under large balanced forces), whose round-off is relative to the terms, not to the sum.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import bogie_kernel_cases as cases
from railcosim.fmus.common import kernels
from railcosim.fmus.common.contact import (HERTZ_TABLE, KALKER_TABLE, contact_data,
                                           point_contact_data)
from railcosim.fmus.common.creep import (LAW_CODES, PolachParameters, creep_force, creep_law)

REFERENCE = Path(__file__).parent / "data" / "bogie_reference.npz"
FLOOR = 1e-9


def _disagreement(a, b):
    """(per vector, per element) relative disagreement of a with b (module docstring)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    scale = max(np.max(np.abs(b)), 1e-300)
    diff = np.abs(a - b)
    return diff.max() / scale, np.max(diff / np.maximum(np.abs(b), FLOOR * scale))


#: cases run through a sequence of accepted points (``_sequence``)
SEQUENCES = ("y32-curve-flange", "y32-slow", "coco-table")


def _sequence(name, t, x, u, n=30, dt=5e-4) -> np.ndarray:
    """The outputs at ``n`` accepted points ``dt`` [s] apart from (t, x, u), the state
    oscillating about x (every coordinate by up to 0.2 mm or mrad, every rate by up to
    0.02 m/s or rad/s: Y/Q varies and the sliding mean's buffer fills, 2 m of track at
    66 m/s being 60 points), each point's outputs then ``end_step`` as an FMU's doStep
    does; every other point's ``end_step`` without its outputs first (the kernel away
    from the outputs' point)."""
    model = cases.build(name)
    rng = np.random.default_rng(5)
    nq = model.n_q
    dx = np.concatenate((rng.normal(0.0, 2e-4, nq), rng.normal(0.0, 2e-2, nq)))
    rows = []
    for k in range(n + 1):
        tk = float(t) + k * dt
        xk = x + np.sin(0.7 * k) * dx
        if k % 2 and k < n:
            model.end_step(tk, xk, u)
        else:
            rows.append(model.outputs(tk, xk, u))
            model.end_step(tk, xk, u)
    return np.array(rows)


def _evaluate_at(points) -> dict[str, np.ndarray]:
    """Derivatives and outputs of every case at the stored points (fresh models each), and
    the outputs of the ``SEQUENCES`` cases along their sequences."""
    out = {}
    for name in cases.CASES:
        t, x, u = (points[f"{name}/{k}"] for k in ("t", "x", "u"))
        out[f"{name}/derivatives"] = cases.build(name).derivatives(float(t), x, u)
        out[f"{name}/outputs"] = cases.build(name).outputs(float(t), x, u)
        if name in SEQUENCES:
            out[f"{name}/sequence"] = _sequence(name, t, x, u)
    return out


@pytest.fixture(scope="module")
def reference():
    return dict(np.load(REFERENCE))


@pytest.fixture(scope="module")
def here(reference):
    return _evaluate_at(reference)


def test_the_cases_have_their_reference():
    stored = {k.rsplit("/", 1)[0] for k in np.load(REFERENCE).files}
    assert stored == set(cases.CASES)


def test_kernels_agree_with_the_implementation_before_them(reference, here):
    worst = {}
    for name in cases.CASES:
        for kind in ("derivatives", "outputs"):
            key = f"{name}/{kind}"
            worst[key] = _disagreement(here[key], reference[key])
    bad = {k: v for k, v in worst.items() if max(v) > 1e-10}
    assert not bad, bad


@pytest.mark.skipif(not kernels.COMPILED, reason="numba absent or disabled: nothing compiled")
def test_compiled_and_interpreted_agree(tmp_path, reference, here):
    """The interpreted mode in a subprocess with RAILCOSIM_NUMBA=0 at the same points."""
    out = tmp_path / "interpreted.npz"
    script = (f"import sys; sys.path.insert(0, {str(Path(__file__).parent)!r})\n"
              "import numpy as np, test_bogie_kernels as t\n"
              "from railcosim.fmus.common import kernels\n"
              "assert not kernels.COMPILED\n"
              f"np.savez({str(out)!r}, **t._evaluate_at(np.load({str(REFERENCE)!r})))\n")
    env = {**os.environ, "RAILCOSIM_NUMBA": "0"}
    subprocess.run([sys.executable, "-c", script], check=True, env=env, cwd=tmp_path)
    interpreted = np.load(out)
    assert all(np.isfinite(v).all() for v in here.values())   # NaN would compare as agreeing
    worst = {k: _disagreement(here[k], interpreted[k]) for k in here}
    bad = {k: v for k, v in worst.items() if max(v) > 1e-12}
    assert not bad, json.dumps({k: list(v) for k, v in bad.items()})
    # the kernels did run compiled here (a dispatcher, not the plain function)
    from railcosim.fmus.bogie import kernels as bogie_kernels
    assert hasattr(bogie_kernels.bogie_rates, "signatures")


def test_the_array_creep_laws_are_the_point_law_at_every_point():
    """``creep_law``'s array function (broadcasting, any shape) against ``creep_force``
    (the one source of the laws, called point by point) for every law, over creepages from
    linear to saturated, zero and negative loads, and the two Polach mu0 choices."""
    rng = np.random.default_rng(7)
    n = 400
    f11, f22 = rng.uniform(1e6, 1e7, (2, n))
    f23 = rng.uniform(-1e4, 1e4, n)
    xi_x, xi_y = rng.normal(0.0, 1e-2, (2, n)) * rng.choice([1e-6, 1e-3, 1.0], (2, n))
    phi = rng.normal(0.0, 0.5, n)
    normal = rng.uniform(-1e4, 1e5, n)
    normal[:5] = 0.0
    xi_x[5:10] = xi_y[5:10] = 0.0
    mu, speed = 0.33, 27.0
    for law, code in LAW_CODES.items():
        for polach in (PolachParameters(1.0, 0.4, 0.55, 0.4, 0.6),
                       PolachParameters(0.9, 0.3, 0.0, 0.35, 0.5)):
            for kappa in (0.0, 0.21):
                fx, fy = creep_law(law, kappa, polach)(f11, f22, f23, xi_x, xi_y, phi,
                                                        normal, mu, speed)
                point = np.array([creep_force(code, *args, mu, speed, kappa,
                                              np.array(polach, dtype=float))
                                  for args in zip(f11, f22, f23, xi_x, xi_y, phi, normal)])
                np.testing.assert_array_equal(point[:, 0], fx)
                np.testing.assert_array_equal(point[:, 1], fy)
                friction = max(mu, polach.mu0) if law == "polach" else mu   # Polach: his mu0
                assert np.all(np.hypot(fx, fy)
                              <= friction * np.maximum(normal, 0.0) * (1 + 1e-12))
                # a scalar in, numpy scalars out; a (2, n) shape kept
                one = creep_law(law, kappa, polach)(f11[20], f22[20], f23[20], xi_x[20],
                                                    xi_y[20], phi[20], normal[20], mu, speed)
                assert np.shape(one[0]) == () and one[0] == fx[20]
                two = creep_law(law, kappa, polach)(f11[:8].reshape(2, 4), f22[:4], 0.0,
                                                    xi_x[:4], xi_y[:4], phi[:4], normal[:4],
                                                    mu, speed)
                assert two[1].shape == (2, 4)


def test_contact_data_is_the_point_contact_data_at_every_point():
    """``contact_data`` (table path, arrays) against ``point_contact_data`` (the kernels'
    one point) over curvature sums from round to slender ellipses both ways, the Kalker
    asymptotes included, and the exact path within the table's 1e-6."""
    A = np.geomspace(0.01, 500.0, 60)
    B = np.geomspace(500.0, 0.01, 60)
    vector = np.array(contact_data(A, B))
    point = np.array([point_contact_data(a, b, HERTZ_TABLE, KALKER_TABLE)
                      for a, b in zip(A, B)]).T
    np.testing.assert_array_equal(point, vector)
    np.testing.assert_allclose(np.array(contact_data(A, B, exact=True)), vector, rtol=2e-6)


def test_one_kernel_call_per_derivative(monkeypatch):
    """``derivatives`` is one call of ``kernels.bogie_rates`` (the contact inside it), and
    ``derivatives_kernel`` hands a compiled integrator the same right-hand side."""
    from railcosim.fmus.bogie import model as bogie_model
    calls = []
    rates = bogie_model.bogie_rates
    monkeypatch.setattr(bogie_model, "bogie_rates", lambda *a: calls.append(1) or rates(*a))
    for name in ("y32-carbody-curve", "coco-default"):
        m = cases.build(name)
        t, x, u = cases.point(name, m)
        calls.clear()
        dx = m.derivatives(t, x, u)
        assert len(calls) == 1
        kernel, arguments = m.derivatives_kernel
        np.testing.assert_array_equal(kernel(*arguments, x, u), dx)


def test_outputs_are_one_kernel_call_and_end_step_reuses_them(monkeypatch):
    """``outputs`` is one call of ``kernels.bogie_outputs`` (no contact evaluated beside
    it); ``end_step`` at the outputs' point evaluates nothing, elsewhere one
    ``kernels.bogie_end_step`` (Y/Q, the distance and the sliding mean's update); either
    way the sliding mean gets the same sample (the outputs after it bitwise equal)."""
    from railcosim.fmus.bogie import contact_forces
    from railcosim.fmus.bogie import model as bogie_model
    counts = {"bogie_outputs": 0, "bogie_rates": 0, "bogie_end_step": 0}
    for fname in counts:
        original = getattr(bogie_model, fname)

        def counted(*a, _f=original, _n=fname):
            counts[_n] += 1
            return _f(*a)
        monkeypatch.setattr(bogie_model, fname, counted)

    def refused(*a, **k):
        raise AssertionError("the contact evaluated beside the outputs kernel")
    monkeypatch.setattr(contact_forces.WheelRailContact, "evaluate", refused)
    for name in ("y32-curve-flange", "coco-default"):
        a, b = cases.build(name), cases.build(name)
        t, x, u = cases.point(name, a)
        for k in range(5):
            tk = t + 1e-3 * k
            for key in counts:
                counts[key] = 0
            a.outputs(tk, x, u)
            a.end_step(tk, x, u)
            assert counts == {"bogie_outputs": 1, "bogie_rates": 0, "bogie_end_step": 0}
            b.end_step(tk, x, u)                 # its last outputs were 0.5 ms earlier
            assert counts["bogie_end_step"] == 1 and counts["bogie_outputs"] == 1
            ya, yb = a.outputs(tk + 5e-4, x, u), b.outputs(tk + 5e-4, x, u)
            np.testing.assert_array_equal(ya, yb)
            # the derivatives at the outputs' point are the outputs' rates, not evaluated
            dx = b.derivatives(tk + 5e-4, x, u)
            assert counts["bogie_rates"] == 0
            np.testing.assert_array_equal(dx, cases.build(name).derivatives(tk + 5e-4, x, u))


def test_a_saved_discrete_state_is_not_changed_by_later_steps():
    """The sliding mean's buffer is shared with the saved state, not copied: later steps
    must leave the saved arrays as they were, and restoring the state (also through
    pickle, as an FMU's serialised state) gives the outputs of then, bitwise."""
    import copy
    import pickle
    name = "y32-curve-flange"
    m = cases.build(name)
    t, x, u = cases.point(name, m)
    for k in range(40):
        m.outputs(t + 5e-4 * k, x, u)
        m.end_step(t + 5e-4 * k, x, u)
    saved = m.discrete_state()
    frozen = copy.deepcopy(saved)
    blob = pickle.dumps(saved)
    then = m.outputs(t + 0.02, x, u)
    for k in range(40, 100):
        m.outputs(t + 5e-4 * k, x, u)
        m.end_step(t + 5e-4 * k, x, u)
    for key, value in frozen["y_over_q_mean"].items():
        np.testing.assert_array_equal(saved["y_over_q_mean"][key], value)
    assert not np.array_equal(m.outputs(t + 0.02, x, u), then)   # the mean moved on
    for state in (saved, pickle.loads(blob)):
        m.set_discrete_state(state)
        np.testing.assert_array_equal(m.outputs(t + 0.02, x, u), then)
        m.end_step(t + 0.02, x, u)                # and the restored state goes on alike
        m.set_discrete_state(state)
        np.testing.assert_array_equal(m.outputs(t + 0.02, x, u), then)
