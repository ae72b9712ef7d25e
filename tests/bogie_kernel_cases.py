"""Cases of the bogie kernel tests (``tests/test_bogie_kernels.py``) and the generator of
their reference values.

Every case is a bogie class, a parameter set and a point (t [s], x, u) chosen to reach one
branch of the equations: each profile (cone, linearised, the two tables) with each creep
law, tread-only and in flange contact; a curve (curvature and cant), the car body's speed
and acceleration, drive torques through nose-suspended and frame-mounted motors, the spin
moment, the 3-D terms switched off, a fixed creepage coefficient, Polach with the creep
law's friction, the Curtius-Kniffler friction law, independent wheels.

Reference values: ``tests/data/bogie_reference.npz`` holds, per case, the point and the
derivatives and outputs of the implementation before the compiled kernels (commit ab6884b).
To regenerate them from a checkout of that (or any) commit::

    git worktree add /tmp/wt-ref ab6884b
    cd /tmp/wt-ref && python3 -m venv .venv && .venv/bin/pip install -q -e .
    .venv/bin/python /work/main/tests/bogie_kernel_cases.py \
        /work/main/tests/data/bogie_reference.npz

(the script imports ``railcosim`` from the interpreter that runs it, so the values are those
of the checkout installed in that interpreter).
"""

from __future__ import annotations

import sys

import numpy as np

PROFILES = {
    "cone": {"contact.profile": "conical"},
    "linearised": {"contact.profile": "linearised"},
    "table-s1002": {"contact.profile": "table", "contact.profile_file": "s1002_uic60_1435.csv"},
    "table-cone": {"contact.profile": "table", "contact.profile_file": "conical_0124.csv"},
}
LAWS = ("kalker-eq18", "kalker-johnson-vermeulen", "mazilu-eq18", "polach")

#: name -> (class name, parameters, point kind, options)
CASES: dict[str, tuple[str, dict, str, dict]] = {}
for _prof, _pp in PROFILES.items():
    for _law in LAWS:
        for _kind in ("tread", "flange"):
            CASES[f"y32-{_prof}-{_law}-{_kind}"] = ("Y32BogieModel",
                                                    {**_pp, "contact.creep_law": _law},
                                                    _kind, {})
CASES.update({
    "y32-curve-flange": ("Y32BogieModel", {}, "flange", {"curve": True}),
    "y32-table-curve": ("Y32BogieModel", PROFILES["table-s1002"], "tread", {"curve": True}),
    "y32-carbody-curve": ("Y32BogieModel", {"speed.source": "carbody"}, "flange",
                          {"curve": True, "carbody": True}),
    "y32-spin-moment": ("Y32BogieModel", {"contact.spin_moment": True}, "flange", {}),
    "y32-spin-moment-jv": ("Y32BogieModel", {"contact.spin_moment": True,
                                             "contact.creep_law": "johnson-vermeulen"},
                           "flange", {"curve": True}),
    "y32-terms-off": ("Y32BogieModel", {"contact.roll_rate_creepage": False,
                                        "contact.contact_plane_projection": False,
                                        "contact.lateral_force_load_transfer": False},
                      "flange", {}),
    "y32-eq18-kappa": ("Y32BogieModel", {"contact.creep_law": "mazilu-eq18",
                                         "contact.creepage_coefficient": 0.2}, "flange", {}),
    "y32-polach-mu0-curtius": ("Y32BogieModel", {"contact.creep_law": "polach",
                                                 "contact.polach_mu0": 0.0,
                                                 "contact.friction_law": "curtius-kniffler"},
                               "flange", {}),
    "y32-independent-wheels": ("Y32BogieModel", {"axle.torsional_stiffness": 0.0,
                                                 "contact.creep_factor": 0.7}, "flange",
                               {"torques": True}),
    "y32-linearised-cone": ("Y32BogieModel", {"contact.profile": "linearised",
                                              "contact.conicity": float(np.tan(0.025))},
                            "tread", {}),
    "y32-slow": ("Y32BogieModel", {"speed": 0.5, "contact.creep_reference_speed": 1.0},
                 "flange", {}),
    "coco-default": ("CoCoBogieModel", {}, "flange", {"torques": True}),
    "coco-carbody": ("CoCoBogieModel", {"speed.source": "carbody", "axle2.motor_side": 0},
                     "tread", {"torques": True, "carbody": True, "curve": True}),
    "coco-table": ("CoCoBogieModel", PROFILES["table-s1002"], "flange", {"torques": True}),
})


def model_classes():
    from railcosim.fmus.bogie import model
    return {"Y32BogieModel": model.Y32BogieModel, "CoCoBogieModel": model.CoCoBogieModel}


def build(name: str):
    """The model of case ``name``."""
    cls, params, _, _ = CASES[name]
    return model_classes()[cls](dict(params))


def point(name: str, model):
    """A reproducible (t, x, u) of case ``name`` for ``model`` (seeded by the case name)."""
    _, _, kind, options = CASES[name]
    rng = np.random.default_rng(sum(map(ord, name)))
    x = model.initial_state()
    nq = model.n_q
    x[:nq] += rng.normal(0.0, 2e-4, nq)
    x[nq:] += rng.normal(0.0, 2e-2, nq)
    if kind == "flange":
        # the first wheelset into its left flange by 1.5 mm, the frame half way
        clearance = model.p["contact.flange_clearance"]
        x[model.state_index("axle1.wheelset.y")] += clearance + 1.5e-3
        x[model.state_index("frame.y")] += 0.5 * clearance
    u = model.default_inputs().astype(float)
    names = [v.name for v in model.input_specs]
    for i, n in enumerate(names):
        if n.endswith(("rail_lateral", "rail_vertical")):
            u[i] += rng.normal(0.0, 1e-4)
        elif n.endswith("_velocity"):
            u[i] += rng.normal(0.0, 1e-2)
        elif n.endswith("track_roll"):
            u[i] += rng.normal(0.0, 1e-4)
        elif n.startswith("frame.force") or n.startswith("frame.moment"):
            u[i] += rng.normal(0.0, 1e3)
    if options.get("curve"):
        for i, n in enumerate(names):
            if n.endswith(".curvature"):
                u[i] = 1.0 / 600.0 + rng.normal(0.0, 1e-5)
            elif n.endswith(".cant"):
                u[i] = 0.1 + rng.normal(0.0, 1e-3)
    if options.get("carbody"):
        u[names.index("carbody.speed")] = 27.5
        u[names.index("carbody.acceleration")] = 0.4
        u[names.index("carbody.position")] = 12.0
    if options.get("torques"):
        for i, n in enumerate(names):
            if n.endswith("drive_torque"):
                u[i] = rng.normal(2e4, 5e3)
    return 0.0125, x, u


def evaluate(names=None) -> dict[str, np.ndarray]:
    """Per case ``name``: ``name/x``, ``name/u``, ``name/t``, ``name/derivatives`` and
    ``name/outputs`` of the installed implementation."""
    out = {}
    for name in names or CASES:
        model = build(name)
        t, x, u = point(name, model)
        out[f"{name}/t"] = np.array(t)
        out[f"{name}/x"] = x
        out[f"{name}/u"] = u
        out[f"{name}/derivatives"] = np.array(model.derivatives(t, x, u), dtype=float)
        # a fresh model, so the outputs do not reuse the derivatives' point or vice versa
        out[f"{name}/outputs"] = np.array(build(name).outputs(t, x, u), dtype=float)
    return out


if __name__ == "__main__":
    np.savez_compressed(sys.argv[1], **evaluate())
    print(f"wrote {len(CASES)} cases to {sys.argv[1]}")
