"""Reference values of the track models and the input history (tests/test_track_kernels.py).

Generated once from the commit before the track kernels (ab6884b, interpreted numpy code)::

    git worktree add /tmp/wt ab6884b     # its own venv with railcosim installed
    /tmp/wt/.venv/bin/python tests/data/make_track_reference.py tests/data

and kept in ``tests/data/track_reference_models.npz`` and
``tests/data/track_reference_history.npz``.  The test imports this file for the cases and
evaluates them with the code under test: every derivative, output and interpolated input
must stay within 1e-10 of these (relative to the scale of each quantity).

Cases: the elastic (Mazilu 2009, eqs 12-15) and the rigid track under 2 to 6 axles, with
the local defect, the random irregularity (tapered, lateral and vertical), a CSV table or
none, on a straight track or a design of tangents, clothoids and canted arcs; sample states
and inputs place the axles inside, outside and at the ends of the irregularity and the
curves.  Only public API is used, so the same script runs on the old and the new code.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

#: CSV irregularity table: position [m], lateral [m], vertical [m]
CSV_TABLE = "position,lateral,vertical\n0,0,0\n5,0.001,-0.0005\n7.5,0.0015,0.0002\n" \
            "12,-0.0008,0.0007\n20,0,0\n"
DESIGN = "tangent 12; clothoid 15 cant=0.05; arc 40 radius=-800 cant=0.05; " \
         "clothoid 20; tangent 30"

#: name -> (model class name, parameters); "{csv}" is replaced by the CSV path
CASES = {
    "elastic_defect": ("ElasticTrackModel", {
        "n_axles": 2, "axle1.offset": 1.28, "axle2.offset": -1.28,
        "irregularity.kind": "defect", "irregularity.defect_lateral_amplitude": 2.1e-3,
        "irregularity.defect_vertical_amplitude": -0.7e-3, "irregularity.defect_start": 10.0,
        "irregularity.defect_wavelength": 18.0, "irregularity.defect_periods": 2,
        "static.wheel_load": 56e3, "static.rail_lateral_force": 1.3e3}),
    "elastic_random_design": ("ElasticTrackModel", {
        "n_axles": 4, "axle1.offset": 8.5, "axle2.offset": 6.0, "axle3.offset": -6.0,
        "axle4.offset": -8.5, "irregularity.kind": "random",
        "irregularity.random_vertical_rms": 0.6e-3, "irregularity.random_length": 120.0,
        "irregularity.random_start": 2.0, "irregularity.random_taper": 8.0,
        "irregularity.random_seed": 7, "design.segments": DESIGN,
        "rail.mass": 55.0, "rail.lateral_stiffness": 80e6, "sleeper.vertical_damping": 150e3,
        "half_gauge": 0.7175}),
    "elastic_csv_6": ("ElasticTrackModel", {
        "n_axles": 6, **{f"axle{i}.offset": 5.0 - 2.0 * i for i in range(1, 7)},
        "irregularity.kind": "csv", "irregularity.file": "{csv}", "design.segments": DESIGN}),
    "elastic_none": ("ElasticTrackModel", {"n_axles": 3, "axle3.offset": 0.3}),
    "rigid_defect": ("RigidTrackModel", {
        "n_axles": 2, "irregularity.kind": "defect", "irregularity.defect_start": 3.0,
        "irregularity.defect_vertical_amplitude": 1e-3}),
    "rigid_random_design": ("RigidTrackModel", {
        "n_axles": 3, "axle3.offset": 0.0, "irregularity.kind": "random",
        "irregularity.random_length": 90.0, "irregularity.random_taper": 5.0,
        "irregularity.random_wavelength_max": 40.0, "design.segments": DESIGN}),
    "rigid_csv": ("RigidTrackModel", {"n_axles": 2, "irregularity.kind": "csv",
                                      "irregularity.file": "{csv}"}),
    "rigid_none": ("RigidTrackModel", {"n_axles": 1}),
}

N_SAMPLES = 12
#: track positions [m] of the vehicle reference point at the samples: before, at the ends
#: of and inside the irregularities and the design pieces
POSITIONS = np.array([-30.0, 0.0, 3.0, 7.5, 10.0, 12.0, 27.0, 46.0, 64.9, 92.0, 108.0, 300.0])


def write_csv(folder) -> str:
    path = Path(folder) / "irregularity.csv"
    path.write_text(CSV_TABLE)
    return str(path)


def build(name: str, csv_path: str):
    """The model of case ``name``."""
    from railcosim.fmus.track.elastic import ElasticTrackModel
    from railcosim.fmus.track.rigid import RigidTrackModel
    cls_name, params = CASES[name]
    cls = {"ElasticTrackModel": ElasticTrackModel, "RigidTrackModel": RigidTrackModel}[cls_name]
    params = {k: (csv_path if v == "{csv}" else v) for k, v in params.items()}
    return cls(params)


def samples(model, seed: int):
    """(N_SAMPLES, n_states) states and (N_SAMPLES, n_inputs) inputs, deterministic."""
    rng = np.random.default_rng(seed)
    n_x, n_u = model.n_states, len(model.input_specs)
    x = np.zeros((N_SAMPLES, n_x))
    if n_x:
        half = n_x // 2
        x[:, :half] = rng.normal(0.0, 1e-3, (N_SAMPLES, half))      # deflections [m, rad]
        x[:, half:] = rng.normal(0.0, 0.05, (N_SAMPLES, n_x - half))  # rates [m/s, rad/s]
    u = np.zeros((N_SAMPLES, n_u))
    u[:, 0] = rng.uniform(5.0, 70.0, N_SAMPLES)                     # speed [m/s]
    u[:, 1] = POSITIONS
    forces = u[:, 2:].reshape(N_SAMPLES, -1, 2, 2)
    forces[..., 0] = rng.normal(0.0, 8e3, forces.shape[:-1])        # lateral [N]
    forces[..., 1] = -rng.uniform(40e3, 70e3, forces.shape[:-1])    # vertical [N]
    return x, u


def evaluate(name: str, csv_path: str) -> dict[str, np.ndarray]:
    """Derivatives (elastic only) and outputs of case ``name`` at its samples, plus the
    irregularity and the design geometry at a line of positions."""
    model = build(name, csv_path)
    x, u = samples(model, seed=sum(map(ord, name)))
    out = {"x": x, "u": u,
           "outputs": np.array([model.outputs(0.1 * k, x[k], u[k]) for k in range(N_SAMPLES)])}
    if model.n_states:
        out["derivatives"] = np.array([model.derivatives(0.1 * k, x[k], u[k])
                                       for k in range(N_SAMPLES)])
    s = np.linspace(-5.0, 140.0, 2901)
    out["irregularity"] = np.array(model.irregularity.evaluate(s))
    out["design"] = np.array(model.design.evaluate(s) + model.design.gauge_widening(s))
    return out


# -- input history --------------------------------------------------------------------------

N_INPUTS = 5
MASKS = {"none": np.zeros(N_INPUTS, bool), "all": np.ones(N_INPUTS, bool),
         "mixed": np.array([True, False, False, True, False])}


def history_script(order: int, mask: str):
    """Evaluations of an InputHistory over steps of 1 ms, one redone (a restore) and a
    state saved and restored; returns the (n, N_INPUTS) values in order."""
    from railcosim.fmus.common.input_history import InputHistory
    rng = np.random.default_rng(10 * order + len(mask))
    hist = InputHistory(N_INPUTS, MASKS[mask], order)
    h, t = 1e-3, 0.0
    hist.seed(t, rng.normal(size=N_INPUTS))
    values, saved = [], None
    for k in range(7):
        u = rng.normal(size=N_INPUTS)
        if k == 3:
            saved = hist.get_state()
        hist.begin_step(t, h, u)
        for frac in (0.0, 0.25, 0.5, 1.0):
            values.append(np.array(hist.evaluate(t + frac * h, u), dtype=float))
        if k == 4:                          # redo the step from the saved state
            hist.set_state(saved)
            t -= h
            hist.begin_step(t, h, u * 0.5)
            values.append(np.array(hist.evaluate(t + 0.3 * h, u * 0.5), dtype=float))
            hist.begin_step(t, 0.5 * h, u)  # the same stamp again, a shorter step
            values.append(np.array(hist.evaluate(t + 0.2 * h, u), dtype=float))
        t += h
    return np.array(values)


def history_reference() -> dict[str, np.ndarray]:
    return {f"order{order}_{mask}": history_script(order, mask)
            for order in (0, 1, 2) for mask in MASKS}


def main(folder: str) -> None:
    import tempfile
    folder = Path(folder)
    with tempfile.TemporaryDirectory() as tmp:
        csv_path = write_csv(tmp)
        arrays = {}
        for name in CASES:
            for key, value in evaluate(name, csv_path).items():
                arrays[f"{name}.{key}"] = value
    np.savez_compressed(folder / "track_reference_models.npz", **arrays)
    np.savez_compressed(folder / "track_reference_history.npz", **history_reference())
    print(f"wrote {folder / 'track_reference_models.npz'} and "
          f"{folder / 'track_reference_history.npz'}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else str(Path(__file__).parent))
