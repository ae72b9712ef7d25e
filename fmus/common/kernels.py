"""Compiled kernels from the same Python source: numba's ``njit`` when numba is installed and
enabled, else the plain Python function.

One equation set serves the FMUs, the monolithic reference and the linearisation
(``docs/architecture.md``): the hot functions of the models are written once, in the subset of
Python and numpy that numba compiles, and decorated with :func:`kernel`.  With numba absent,
or ``RAILCOSIM_NUMBA=0`` in the environment, the very same functions run interpreted.

This first version only switches; the compile cache that survives the fresh folder every FMU
is extracted to is added separately (issue 13).
"""

from __future__ import annotations

import os

try:  # numba is optional: without it every kernel runs interpreted
    import numba
except ImportError:  # pragma: no cover - exercised where numba is not installed
    numba = None

#: False where the kernels run interpreted (numba missing, or RAILCOSIM_NUMBA=0/off/false/no).
COMPILED = numba is not None and os.environ.get("RAILCOSIM_NUMBA", "1").strip().lower() \
    not in ("0", "off", "false", "no")


def kernel(function=None, **options):
    """Decorate a numba-compatible function: compiled (``numba.njit(cache=True, **options)``)
    when :data:`COMPILED`, else returned unchanged.  Usable bare (``@kernel``) or with
    options (``@kernel(inline="always")``)."""
    def wrap(fn):
        if not COMPILED:
            return fn
        return numba.njit(cache=True, **options)(fn)
    return wrap if function is None else wrap(function)
