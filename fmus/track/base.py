"""What every track model shares: the axle slots, the irregularity, the output layout.

A concrete track (``RigidTrackModel``, ``ElasticTrackModel``) only supplies the rail
deflection under each axle; this base adds the design geometry (``railcosim.fmus.track.design``:
curvature, cant and their rates; straight and level by default) and the irregularity at each
axle's track position, and lays the outputs out as ``railcosim.fmus.common.wheel_rail`` names them.
The rail positions stay in the track-following frame: the design curves the frame itself.
"""

from __future__ import annotations

import numpy as np

from ..common.model import Model
from ..common.wheel_rail import (MAX_AXLES, axle_parameters, track_outputs, vehicle_inputs,
                                 wheel_force_inputs)
from . import kernels
from .design import design_parameters
from .design import from_parameters as design_from_parameters
from .irregularity import from_parameters, irregularity_parameters


class TrackModel(Model):
    """Base of the track models (no state of its own)."""

    role = "track"
    #: the communication step of Mazilu's Y32 bogie on this track (scenario
    #: y32_defect_2.1mm, the wheel-rail cut: ``docs/coupling.md``) [s]
    default_step = 5e-4

    def _declare_output_dependencies(self):
        """Every slot (all ``MAX_AXLES``: ``n_axles`` is a parameter) reads its track
        position from ``vehicle.position`` (the design geometry and the irregularity at the
        axle) and scales the rates of the geometry by ``vehicle.speed`` (``assemble_outputs``);
        the rails' own motion is the state.  ``ElasticTrackModel`` adds the wheel forces."""
        position, speed = "vehicle.position", "vehicle.speed"
        by_quantity = {
            "position": (position,), "curvature": (position,), "cant": (position,),
            "track_roll": (), "track_roll_rate": (),
            "irregularity_lateral": (position,), "irregularity_vertical": (position,),
            "curvature_rate": (speed, position), "cant_rate": (speed, position),
            "rail_lateral": (position,), "rail_vertical": (position,),
            "rail_lateral_velocity": (speed, position),
            "rail_vertical_velocity": (speed, position),
            "rail_lateral_acceleration": (speed, position),
        }
        return {v.name: by_quantity[v.name.rsplit(".", 1)[1]] for v in self.output_specs}

    @classmethod
    def parameter_specs(cls):
        return axle_parameters() + irregularity_parameters() + design_parameters()

    def _build(self):
        self.n_axles = int(self.p["n_axles"])
        self.offsets = np.array([self.p[f"axle{i}.offset"] for i in range(1, self.n_axles + 1)],
                                dtype=float)
        self.irregularity = from_parameters(self.p)
        self.design = design_from_parameters(self.p)
        #: the geometry arguments of ``kernels.track_outputs``: offsets, irregularity, design
        self.geometry = (self.offsets, *self.irregularity.kernel_data, self.design.pieces)
        self.input_specs = vehicle_inputs() + wheel_force_inputs()
        self.output_specs = track_outputs()

    def wheel_forces(self, u: np.ndarray) -> np.ndarray:
        """Forces of the wheels on the rails of the axles in use, shape (n_axles, 2 sides,
        2 = lateral, vertical) [N]."""
        return u[2:].reshape(MAX_AXLES, 2, 2)[: self.n_axles]

    def axle_positions(self, u: np.ndarray) -> np.ndarray:
        """Track position of each axle in use [m]."""
        return u[1] + self.offsets

    def assemble_outputs(self, u, lateral, vertical, lateral_velocity, vertical_velocity,
                         roll, roll_rate, lateral_acceleration) -> np.ndarray:
        """Output vector from the rail motion under each axle in use.

        ``lateral`` ... ``vertical_velocity`` and ``lateral_acceleration`` have shape
        (n_axles, 2 sides) [m, m/s, m/s2]: the elastic motion of the rail heads; ``roll``,
        ``roll_rate`` shape (n_axles,) [rad, rad/s].  The irregularity, its rate (speed times
        slope) and its lateral acceleration (speed^2 times its curvature, by a central
        difference of the slope over +/- 5 mm) are added here, and the design curvature,
        cant and their rates (speed times d/ds) at each axle: one call of the compiled
        ``kernels.track_outputs``.
        """
        rail = np.stack([lateral, vertical, lateral_velocity, vertical_velocity,
                         lateral_acceleration], axis=-1).astype(float)
        return kernels.track_outputs(np.asarray(u, dtype=float), *self.geometry, rail,
                                     np.asarray(roll, dtype=float),
                                     np.asarray(roll_rate, dtype=float))
