"""Rigid track: rails fixed to the ground.

Rail position = design alignment (straight and level until curves exist) + irregularity.
The wheel forces are accepted and ignored: the rails do not deflect.
"""

from __future__ import annotations

import numpy as np

from .base import TrackModel
from .kernels import track_outputs


class RigidTrackModel(TrackModel):
    name = "RigidTrack"
    description = ("Rigid track: rails fixed to the ground at the design alignment plus the "
                   "irregularity; same interface as ElasticTrack")

    def _build(self):
        super()._build()
        # the rails' own motion: none (shapes of ``kernels.track_outputs``)
        self._still = (np.zeros((self.n_axles, 2, 5)), np.zeros(self.n_axles),
                       np.zeros(self.n_axles))

    def outputs(self, t, x, u):
        """The design geometry and the irregularity at the axles: one call of the compiled
        ``kernels.track_outputs`` with the rails at rest."""
        return track_outputs(np.asarray(u, dtype=float), *self.geometry, *self._still)
