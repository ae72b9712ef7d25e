"""Adhesion coefficient of the wheel-rail contact against running speed.

Shared by the bogie (the friction coefficient of its creep law) and the car body (the
traction controller's estimate of the adhesion it may use), so both see the same number.

* ``"constant"``: mu = factor.
* ``"curtius-kniffler"``: Curtius and Kniffler's adhesion for dry rails, as Dumitru et al.
  use it (section 4, Table 2),

      mu_a(V) = factor (0.161 + 7.5 / (V_kmh + 44)),      V_kmh = 3.6 V [km/h],

  0.3315 at standstill with factor = 1.  The factor scales the whole curve (Dumitru et
  al. Table 4 varies mu_a at V = 0 from 0.34 to 0.486: factor = mu_a(0) / 0.3315).

The speed is the magnitude of the running speed [m/s]; the coefficient is finite at
standstill.
"""

from __future__ import annotations

from .kernels import kernel
from .model import ParameterError

#: Allowed values of an adhesion-law string parameter.
ADHESION_LAWS = ("constant", "curtius-kniffler")

#: Curtius-Kniffler at standstill, 0.161 + 7.5 / 44 [1].
CURTIUS_KNIFFLER_STANDSTILL = 0.161 + 7.5 / 44.0


@kernel
def curtius_kniffler(speed: float) -> float:
    """Curtius-Kniffler adhesion coefficient [1] at ``speed`` [m/s] (Dumitru et al.); a
    compiled kernel (the bogie's friction law calls it from its own)."""
    return 0.161 + 7.5 / (3.6 * abs(speed) + 44.0)


def adhesion_coefficient(speed: float, law: str, factor: float) -> float:
    """Adhesion (friction) coefficient [1] at ``speed`` [m/s] under ``law`` (module
    docstring) scaled by ``factor`` [1]."""
    if law == "constant":
        return factor
    if law == "curtius-kniffler":
        return factor * curtius_kniffler(speed)
    raise ParameterError(f"adhesion law {law!r} is unknown; allowed: "
                         + ", ".join(repr(k) for k in ADHESION_LAWS))
