"""Cases and reference values of the car body kernels (tests/test_locomotive_kernels.py).

Generated once from the commit before the car body kernels (ab6884b, interpreted numpy
code)::

    git worktree add /tmp/wt ab6884b     # its own venv with railcosim installed
    /tmp/wt/.venv/bin/python tests/data/make_carbody_reference.py tests/data

and kept in ``tests/data/carbody_reference_locomotive.npz`` (Locomotive060EA) and
``tests/data/carbody_reference_coach.npz`` (CoachMessouci): per case the sample points
(t [s], x, u) and the derivatives, outputs and ``holding_force`` [N] there.  With
``--points DIR`` the script reads the points from DIR's files instead of drawing them and
evaluates them with whatever ``railcosim`` the interpreter imports (the test runs it so with
``RAILCOSIM_NUMBA=0`` for the interpreted kernels).  Only public API is used, so the same
script runs on the old and the new code.

Cases: every traction mode ('off', 'force', 'adhesion'), both distributions, both adhesion
laws, the ramp (before its start, on it, after it) and a step, the force limit biting, the
traction rods on and off, the coach (four axles, anti-yaw stiffness, no wagons: R(0) = 0).
Points: standstill (held at rest, and pulled past the resistance R(0) by the external
force), the speed clamped at 0 from a slightly negative state, running with the body and
frames displaced, the wheel loads spread, a curve with cant.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

#: the 060-EA start-up's controller (scenarios/startup_060EA.toml)
STARTUP = {"traction.mode": "adhesion", "traction.distribution": "equal",
           "traction.ramp_time": 1.0, "traction.dynamic_reserve": 0.1827}

#: file stem -> (model class name, {case name: parameters})
MODELS = {
    "locomotive": ("Locomotive060EAModel", {
        "adhesion_equal": STARTUP,
        "adhesion_individual": {**STARTUP, "traction.distribution": "individual",
                                "traction.utilisation": 0.8, "traction.adhesion_factor": 1.3,
                                "traction.start_time": 0.5, "traction.ramp_time": 2.0},
        "adhesion_constant_limited": {**STARTUP, "traction.adhesion_law": "constant",
                                      "traction.adhesion_factor": 0.45,
                                      "traction.max_force": 40e3},
        "force_ramp": {"traction.mode": "force", "traction.force": 50e3,
                       "traction.ramp_time": 1.0, "traction.start_time": 0.2},
        "force_step": {"traction.mode": "force", "traction.force": 30e3},
        "off": {},
        "adhesion_rods_off": {**STARTUP, "traction_rod.stiffness": 0.0,
                              "traction_rod.damping": 0.0, "secondary.damping_x": 20e3},
    }),
    "coach": ("CoachMessouciModel", {
        "off": {},
        "force": {"traction.mode": "force", "traction.force": 10e3,
                  "traction.max_force": 20e3, "traction.ramp_time": 0.5},
        "adhesion_individual": {"traction.mode": "adhesion",
                                "traction.distribution": "individual",
                                "traction.max_force": 60e3, "traction.dynamic_reserve": 0.2},
    }),
}
#: times [s] of the running points: before a delayed start, on the ramps, after them
TIMES = (0.1, 0.35, 0.9, 1.7, 4.0)


def model(class_name: str, params: dict):
    from railcosim.fmus.locomotive import model as carbody
    return getattr(carbody, class_name)(params)


def draw_points(m, seed: int) -> dict[str, np.ndarray]:
    """Sample points (t, x, u) of model ``m``: arrays ``t`` (k), ``x`` (k, n_x), ``u``
    (k, n_u)."""
    rng = np.random.default_rng(seed)
    x0, u0 = m.initial_state(), m.default_inputs()
    names = [v.name for v in m.input_specs]
    speed = m.state_index("train.speed")
    ext = names.index("train.external_force")
    loads = [k for k, n in enumerate(names) if n.endswith(".vertical_load")]
    frames = [k for k, n in enumerate(names) if ".frame." in n]
    curves = [k for k, n in enumerate(names) if n.endswith(".curvature")]
    cants = [k for k, n in enumerate(names) if n.endswith(".cant")]
    r0 = m.train.standstill_resistance
    ts, xs, us = [], [], []

    def add(t, x, u):
        ts.append(t)
        xs.append(x)
        us.append(u)

    rest = x0.copy()
    rest[speed] = 0.0
    add(0.0, rest, u0.copy())                                   # static, at rest
    held = u0.copy()
    held[ext] = 0.5 * r0 + 100.0                                # held at rest
    add(0.5, rest, held)
    pulled = u0.copy()
    pulled[ext] = r0 + 5e3                                      # pulled past R(0)
    add(1.2, rest, pulled)
    backwards = x0.copy()
    backwards[speed] = -0.01                                    # clamped at V = 0
    add(2.0, backwards, u0.copy())
    for k, t in enumerate(TIMES):
        x = x0.copy()
        x[:speed - 1] = rng.normal(scale=1e-3, size=speed - 1)
        x[speed - 1] = 100.0 * rng.random()
        x[speed] = (2.0 + 30.0 * rng.random()) if k % 2 else 0.3
        u = u0.copy()
        u[frames] += rng.normal(scale=1e-3, size=len(frames))
        u[loads] *= 1.0 + 0.1 * rng.normal(size=len(loads))
        if k >= 2:
            u[curves] = rng.normal(scale=1.0 / 600.0, size=len(curves))
            u[cants] = rng.normal(scale=0.08, size=len(cants))
        u[ext] = rng.normal(scale=2e3)
        add(t, x, u)
    return {"t": np.array(ts), "x": np.array(xs), "u": np.array(us)}


def evaluate(m, points: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Derivatives, outputs and holding force of ``m`` at ``points`` (``draw_points``)."""
    dx, y, hold = [], [], []
    for t, x, u in zip(points["t"], points["x"], points["u"], strict=True):
        dx.append(np.asarray(m.derivatives(float(t), x.copy(), u.copy()), dtype=float))
        y.append(np.asarray(m.outputs(float(t), x.copy(), u.copy()), dtype=float))
        hold.append(float(m.holding_force(x.copy(), u.copy())))
    return {"dx": np.array(dx), "y": np.array(y), "hold": np.array(hold)}


def generate(folder: Path, points_from: Path | None = None) -> list[Path]:
    """Write one ``carbody_reference_<stem>.npz`` per model into ``folder``: points drawn
    afresh, or read from ``points_from``'s files of the same names."""
    written = []
    for seed, (stem, (class_name, cases)) in enumerate(MODELS.items()):
        name = f"carbody_reference_{stem}.npz"
        given = np.load(points_from / name) if points_from else None
        arrays = {}
        for j, (case, params) in enumerate(cases.items()):
            m = model(class_name, params)
            if given is not None:
                pts = {k: given[f"{case}/{k}"] for k in ("t", "x", "u")}
            else:
                pts = draw_points(m, 100 * seed + j)
            for k, v in {**pts, **evaluate(m, pts)}.items():
                arrays[f"{case}/{k}"] = v
        path = Path(folder) / name
        np.savez(path, **arrays)
        written.append(path)
    return written


def main(argv: list[str]) -> int:
    if len(argv) not in (1, 3) or (len(argv) == 3 and argv[1] != "--points"):
        print(__doc__)
        print("usage: make_carbody_reference.py OUT_DIR [--points DIR]", file=sys.stderr)
        return 2
    points = Path(argv[2]) if len(argv) == 3 else None
    for path in generate(Path(argv[0]), points):
        print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
