"""Which body a mode of an assembled model belongs to (``railcosim stability`` names the
modes it tabulates by it).

An eigenvector v of the assembled Jacobian (states of every component one after the other,
``railcosim.analysis.monolithic.Assembly``) is split over the bodies of the vehicle: the car
body (``body.*`` states of a car body model), each bogie's frame (``frame.*``), each wheelset
(``axle{i}.wheelset.*`` with its two wheels' spins ``axle{i}.left.spin``,
``axle{i}.right.spin``: Messouci's wheelset coordinates, eq 10) and the track.  Only the
position-like states count (kinds ``position``, ``spin`` and ``travel``: a mode's velocities
are lambda times its positions).
Angles [rad] are weighted by ``ANGLE_LENGTH`` [m], so that a yaw of 1 mrad counts as a
displacement of 1 mm at that lever, and a wheel's spin angle by its rolling radius
(``contact.rolling_radius`` of its model): the distance its tread turns, so that a wheelset
that moves along the track and rolls with it counts its displacement once, not 1/r0 times;
the share of a body is its sum of |v_i|^2 over the total.
The mode belongs to the body with the largest share; its dominant coordinate is the state
with the largest weighted amplitude.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

#: Lever [m] that turns an angle [rad] into a displacement for the shares (module docstring).
ANGLE_LENGTH = 1.0
#: State kinds that are positions (their rates are lambda times them in a mode).
POSITION_KINDS = ("position", "spin", "travel")

_AXLE = re.compile(r"^(axle\d+)\.(wheelset|left|right)\.")


@dataclass(frozen=True)
class ModeShape:
    """The body a mode belongs to and its dominant coordinate."""

    body: str        #: e.g. "car body", "bogie1 frame", "bogie1 axle2 wheelset"
    coordinate: str  #: component.state of the largest weighted amplitude, e.g. "body.body.yaw"
    share: float     #: the body's share of the weighted |v|^2 [1]


def body_of(component: str, state: str) -> str:
    """The body a state belongs to: ``"car body"`` for a car body's ``body.*``, ``"<component>
    frame"``, ``"<component> axle<i> wheelset"`` (its wheels' spins included), else
    ``"<component>"`` (a track, a lone wheelset)."""
    if state.startswith("body."):
        return "car body"
    if state.startswith("train."):
        return "train"
    if state.startswith("frame."):
        return f"{component} frame"
    m = _AXLE.match(state)
    if m:
        return f"{component} {m.group(1)} wheelset"
    return component


class ModeNamer:
    """Names the modes of one assembly (the state layout is fixed per assembly)."""

    def __init__(self, asm):
        index, weight, bodies, labels = [], [], [], []
        for name, model in zip(asm.names, asm.models):
            if not model.n_states:
                continue
            own = model.states_of_kind(*POSITION_KINDS)
            spin = set(model.states_of_kind("spin").tolist())
            radius = float(getattr(model, "p", {}).get("contact.rolling_radius", ANGLE_LENGTH))
            specs = model.state_specs
            for i, j in zip(own, asm.states(name, own)):
                spec = specs[int(i)]
                index.append(int(j))
                weight.append(radius if int(i) in spin else
                              ANGLE_LENGTH if spec.unit == "rad" else 1.0)
                bodies.append(body_of(name, spec.name))
                labels.append(f"{name}.{spec.name}")
        self.index = np.array(index, dtype=int)
        self.weight = np.array(weight)
        self.labels = labels
        self.bodies = sorted(set(bodies), key=bodies.index)
        self._member = np.array([self.bodies.index(b) for b in bodies], dtype=int)

    def describe(self, vector: np.ndarray) -> ModeShape:
        """The ``ModeShape`` of one eigenvector (the full assembled state)."""
        amp = np.abs(np.asarray(vector)[self.index]) * self.weight
        energy = amp ** 2
        total = energy.sum()
        if not total > 0.0:
            return ModeShape("none", "", 0.0)
        shares = np.bincount(self._member, weights=energy, minlength=len(self.bodies)) / total
        k = int(np.argmax(shares))
        return ModeShape(self.bodies[k], self.labels[int(np.argmax(amp))], float(shares[k]))
