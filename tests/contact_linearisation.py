"""How the outputs of a vehicle's contact linearisation (``docs/interfaces.md``: per wheel
``axleN.SIDE.contact.*``, ``railcosim.fmus.bogie.kernels.contact_linearisation``) compare
between two evaluations: they are forward differences of the wheel forces of step h
(``LINEARISATION_STEPS``), so they carry the forces' round-off over h; two evaluations whose
forces agree to ``rtol`` have derivatives that agree to rtol * max|F| / h + rtol * |dF|.
The other outputs compare as they did before the linearisation existed."""

from __future__ import annotations

import re

import numpy as np

from railcosim.fmus.bogie.kernels import LINEARISATION_STEPS

RAILS = ("rail_lateral", "rail_vertical", "rail_lateral_velocity", "rail_vertical_velocity")
_LINEARISATION = re.compile(r"axle\d+\.(left|right)\.contact\.")
_DERIVATIVE = re.compile(r"axle\d+\.(left|right)\.contact\.force_\w+?_per_(\w+)")
_FORCE = re.compile(r"axle\d+\.(left|right)\.force_(lateral|vertical)")


def plain_outputs(specs) -> list[int]:
    """Positions of the outputs that are not the contact linearisation's."""
    return [k for k, v in enumerate(specs) if not _LINEARISATION.match(v.name)]


def derivative_disagreement(specs, a: np.ndarray, b: np.ndarray, rtol: float) -> float:
    """The largest |a - b| of the linearisation's derivatives (last axis of ``a``, ``b``:
    the output vectors) over rtol * max|F| / h + rtol * |b|; 0 without them."""
    forces = [k for k, v in enumerate(specs) if _FORCE.fullmatch(v.name)]
    if not forces:
        return 0.0
    f_max = float(np.max(np.abs(b[..., forces])))
    steps = dict(zip(RAILS, LINEARISATION_STEPS))
    worst = 0.0
    for k, v in enumerate(specs):
        m = _DERIVATIVE.fullmatch(v.name)
        if m:
            allowed = rtol * f_max / steps[m.group(2)] + rtol * np.abs(b[..., k])
            diff = np.abs(a[..., k] - b[..., k])
            # no force and no derivative (a wheel off its rail): they must agree exactly
            ratio = np.where(allowed > 0, diff / np.where(allowed > 0, allowed, 1.0),
                             np.where(diff > 0, np.inf, 0.0))
            worst = max(worst, float(np.max(ratio)))
    return worst
