"""The Python half of the fast Real get and set of railcosim's FMI export layer.

railcosim's FMI 2.0 layer (master/fmi2_export/railcosim_fmi2.c) asks a slave, once for each
set of value references a host gets or sets repeatedly (at its second call, while the layer
still holds it among the 16 sets it keeps per instance), for a *fast access*:
``slave._rcs_real_access(setting, vrs)`` returns ``(call, address, n)`` or None.  ``call``
takes no argument; ``address`` is that of ``n`` float64 [SI unit of each variable] that the
answer keeps alive.  A get (``fmi2GetReal``) is then ``call()``, which fills the doubles with
the values of ``vrs`` in order, and one copy of them to the host's array; a set
(``fmi2SetReal``) of finite values one copy from the host's array and ``call()``, which
stores them.  Per call that is one Python call and one vectorised numpy copy (an
indexed read or write of the input and output arrays), instead of a Python list, a float and a
getter or setter per variable (pythonfmu's ``Fmi2Slave.get_real``/``set_real``): issue 13,
"lean FMI traffic".

What the fast access serves, with the meaning of ``ModelSlave.get_real``/``set_real``:

* a get of inputs and outputs (any order, repeats allowed): the outputs are brought up to
  date first (``ModelSlave._current_outputs``: lazily, after a set or in Initialization
  Mode), as every ``get_real`` does;
* a set of inputs (each at most once): stored in the input array, the outputs marked stale.
  A set with a value that is not finite never comes here: the C layer sends it to
  ``ModelSlave.set_real``, which refuses it with its messages and changes nothing.

Anything else (parameters, calculated parameters, the diagnostics locals, an unknown
reference, a repeated input in a set) answers None and stays on pythonfmu's general path,
as does everything under pythonfmu's own binary (the build's fallback without a C
compiler), which never asks.  ``RAILCOSIM_FMI_FAST=0`` in the environment (read when a set
of references is first seen) answers None for all, to compare the two paths.
"""

from __future__ import annotations

import os

import numpy as np

#: environment variable: "0" keeps every Real get and set on the general path
DISABLE_ENV = "RAILCOSIM_FMI_FAST"


class FastRealAccess:
    """Mixin of ``ModelSlave``: the fast access of its inputs (``_u``, value references in
    ``_input_of``) and outputs (``_y``, in the order of ``_proto.output_specs``)."""

    def _rcs_real_access(self, setting: bool, vrs: tuple[int, ...]):
        """``(call, address, n)`` for a fast get (``setting`` false) or set of the Reals
        ``vrs``, or None where the general path must serve them (module docstring)."""
        if os.environ.get(DISABLE_ENV, "1").strip() == "0":
            return None
        sources = self._rcs_sources()
        try:
            where = [sources[int(vr)] for vr in vrs]
        except KeyError:
            return None
        buffer = np.zeros(len(where))
        address = buffer.__array_interface__["data"][0]
        if setting:
            if any(kind != "u" for kind, _ in where) or len(set(where)) < len(where):
                return None
            call = _setter(self, buffer, np.array([i for _, i in where], dtype=np.intp))
        else:
            call = _getter(self, buffer, where)
        return call, address, len(where)

    def _rcs_sources(self) -> dict[int, tuple[str, int]]:
        """value reference -> ("u", input index) or ("y", output index), made once."""
        sources = self.__dict__.get("_rcs_source_map")
        if sources is None:
            vr_of = {var.name: vr for vr, var in self.vars.items()}
            sources = {vr: ("u", i) for vr, i in self._input_of.items()}
            for i, spec in enumerate(self._proto.output_specs):
                sources[vr_of[spec.name]] = ("y", i)
            self._rcs_source_map = sources
        return sources


def _getter(slave, buffer: np.ndarray, where: list[tuple[str, int]]):
    """The call that fills ``buffer`` with the variables ``where`` of ``slave``."""
    current = slave._current_outputs

    def part(kind):
        """(positions in ``buffer``, indices in the array) of the variables of ``kind``"""
        pos = [p for p, (k, _) in enumerate(where) if k == kind]
        return np.array(pos, dtype=np.intp), np.array([where[p][1] for p in pos],
                                                      dtype=np.intp)
    (ypos, yidx), (upos, uidx) = part("y"), part("u")
    if len(yidx) == len(where):
        def get_outputs():
            current()
            buffer[:] = slave._y[yidx]
        return get_outputs
    if len(uidx) == len(where):
        def get_inputs():
            current()
            buffer[:] = slave._u[uidx]
        return get_inputs

    def get_both():
        current()
        buffer[ypos] = slave._y[yidx]
        buffer[upos] = slave._u[uidx]
    return get_both


def _setter(slave, buffer: np.ndarray, index: np.ndarray):
    """The call that stores ``buffer`` in the inputs ``index`` of ``slave``."""
    def put():
        slave._u[index] = buffer
        slave._dirty = True
    return put
