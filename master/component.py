"""One FMU instance as the master sees it: a thin layer over fmpy's ``FMU2Slave``.

It instantiates with logging on and keeps the FMU's messages, maps variable names to value
references, offers one batched get and one batched set of Reals per call, saves and
restores the FMU state, and turns every failed FMI call into a ``ComponentError`` naming
the instance, the time and the FMU's last messages.

The calls of every trial and communication step (``get``/``put`` of a ``RealBatch``,
``do_step``, ``get_state``/``set_state``/``free_state``) go straight to the FMU's C
functions, their argument types declared here, with value references and values in C
arrays allocated once per batch: fmpy's Python wrappers build both arrays and a list on
every call (about 6 us a call, issue 13).
"""

from __future__ import annotations

import atexit
import logging
import shutil
import tempfile
from ctypes import POINTER, byref, c_size_t
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, fmi2Boolean, fmi2CallbackAllocateMemoryTYPE,
                       fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE,
                       fmi2Component, fmi2FMUstate, fmi2Real, fmi2Status, fmi2True,
                       fmi2ValueReference)

from .errors import ComponentError, ScenarioError

log = logging.getLogger("railcosim")
_STATUS = ["OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING"]


@dataclass(frozen=True)
class VariableInfo:
    name: str
    vr: int
    type: str         # "Real", "Integer", "Boolean", "String"
    causality: str
    unit: str
    description: str


class FmuDescription:
    """What the master needs of an FMU's modelDescription (read once, shared by instances)."""

    def __init__(self, path: Path):
        self.path = Path(path)
        if not self.path.is_file():
            raise ScenarioError(f"FMU '{self.path}' does not exist")
        md = read_model_description(str(self.path))
        self.model_description = md
        self.guid = md.guid
        self.model_identifier = md.coSimulation.modelIdentifier
        self.variables: dict[str, VariableInfo] = {}
        for v in md.modelVariables:
            unit = v.unit or (v.declaredType.unit if v.declaredType is not None else None) or ""
            self.variables[v.name] = VariableInfo(v.name, v.valueReference, v.type, v.causality,
                                                  unit, v.description or "")
        self.can_get_set_state = bool(md.coSimulation.canGetAndSetFMUstate)
        self._unzipped: str | None = None

    def names(self, causality: str) -> list[str]:
        return [n for n, v in self.variables.items() if v.causality == causality]

    def unzipped(self) -> str:
        if self._unzipped is None:
            self._unzipped = extract(str(self.path), tempfile.mkdtemp(prefix="railcosim_fmu_"))
        return self._unzipped

    def cleanup(self) -> None:
        if self._unzipped is not None:
            shutil.rmtree(self._unzipped, ignore_errors=True)
            self._unzipped = None


class RealBatch:
    """A fixed set of Real variables of an instance, got or set together again and again:
    their value references and a value buffer as C arrays allocated once; ``values`` is a
    numpy view of the buffer (``Component.get`` fills it, ``Component.put`` sets what it
    holds), in the SI unit of each variable.  ``out``: a C-contiguous float64 array of
    ``len(vrs)`` to be the buffer instead (a slice of the exchange's value table, so that a
    get lands where the coupling reads it, with no copy); the batch keeps it alive."""

    def __init__(self, vrs: list[int], out: np.ndarray | None = None):
        self.vrs = [int(v) for v in vrs]
        self.size = len(self.vrs)
        self.c_size = c_size_t(self.size)
        self.c_vrs = (fmi2ValueReference * self.size)(*self.vrs)
        if out is None:
            self.c_values = (fmi2Real * self.size)()
            self.values = np.ctypeslib.as_array(self.c_values) if self.size else np.zeros(0)
        else:
            if (out.dtype != np.float64 or out.ndim != 1 or out.shape[0] != self.size
                    or not out.flags.c_contiguous or not out.flags.writeable):
                raise ValueError(f"RealBatch: out must be a writeable C-contiguous float64 "
                                 f"array of {self.size} values, not {out.dtype} "
                                 f"{out.shape}")
            self.values = out
            self.c_values = out.ctypes.data_as(POINTER(fmi2Real))


#: the C functions called directly (``Component._bind``): name -> argument types
_DIRECT = {
    "fmi2GetReal": [fmi2Component, POINTER(fmi2ValueReference), c_size_t, POINTER(fmi2Real)],
    "fmi2SetReal": [fmi2Component, POINTER(fmi2ValueReference), c_size_t, POINTER(fmi2Real)],
    "fmi2DoStep": [fmi2Component, fmi2Real, fmi2Real, fmi2Boolean],
    "fmi2GetFMUstate": [fmi2Component, POINTER(fmi2FMUstate)],
    "fmi2SetFMUstate": [fmi2Component, fmi2FMUstate],
    "fmi2FreeFMUstate": [fmi2Component, POINTER(fmi2FMUstate)],
}
#: the worst status a call may return and still count as done (fmpy's rule)
_FMI2_WARNING = 1
_FMI2_FATAL = 4


_DESCRIPTIONS: dict[tuple[str, int, int], FmuDescription] = {}

#: live components by instance name: fmpy's logger proxy is process-wide, so the FMU
#: messages are dispatched to their component by the instance name they carry.
_LIVE: dict[str, "Component"] = {}
_CALLBACKS: list = []


def _dispatch_log(env, instance_name, status, category, message) -> None:
    name = instance_name.decode("utf-8", "replace") if isinstance(instance_name, bytes) \
        else str(instance_name)
    text = message.decode("utf-8", "replace") if isinstance(message, bytes) else str(message)
    comp = _LIVE.get(name)
    if comp is not None:
        comp.on_log(status, text)
    else:
        log.warning("%s: [%s] %s", name, _STATUS[status] if 0 <= status < 6 else status, text)


def _callbacks():
    """The one fmi2CallbackFunctions structure of the process (kept alive here)."""
    if not _CALLBACKS:
        from fmpy import calloc, free

        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(_dispatch_log)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        try:
            from fmpy.logging import addLoggerProxy

            addLoggerProxy(byref(cb))
        except Exception:  # noqa: BLE001 - the proxy only formats printf arguments
            pass
        _CALLBACKS.append(cb)
    return _CALLBACKS[0]


def description_for(path: str | Path) -> FmuDescription:
    """The FmuDescription of an FMU file, extracted once per process and file version.

    Reusing one extraction means each FMU binary is loaded once per process.
    """
    path = Path(path).resolve()
    if not path.is_file():
        raise ScenarioError(f"FMU '{path}' does not exist")
    stat = path.stat()
    key = (str(path), stat.st_mtime_ns, stat.st_size)
    if key not in _DESCRIPTIONS:
        if not _DESCRIPTIONS:
            atexit.register(_remove_extractions)
        _DESCRIPTIONS[key] = FmuDescription(path)
    return _DESCRIPTIONS[key]


def _remove_extractions() -> None:
    """At exit: delete the extracted FMUs (their libraries stay mapped until then)."""
    for d in _DESCRIPTIONS.values():
        d.cleanup()


class Component:
    """A live FMU instance."""

    def __init__(self, name: str, description: FmuDescription):
        self.name = name
        self.description = description
        self.messages: list[str] = []
        self.time = 0.0
        self._fmu: FMU2Slave | None = None
        self._direct: dict = {}
        self._handle = None            # the fmi2Component of the live instance
        self._instantiated = False
        self._fatal = False
        _LIVE[name] = self

    # -- logging -------------------------------------------------------------------------
    def on_log(self, status: int, text: str) -> None:
        label = _STATUS[status] if 0 <= status < len(_STATUS) else str(status)
        self.messages.append(f"[{label}] {text}")
        level = logging.INFO if status == 0 else logging.WARNING if status == 1 else logging.ERROR
        log.log(level, "%s: [%s] %s", self.name, label, text)

    def _call(self, what: str, func, *args):
        try:
            return func(*args)
        except FMICallException as err:
            if getattr(err, "status", None) == 4:
                self._fatal = True
            raise ComponentError(self.name, self.time, what, self.messages or [str(err)]) from None

    def _check(self, what: str, status: int) -> None:
        """A ComponentError for a direct call that returned ``status`` worse than a warning
        (as ``_call`` raises for fmpy's calls)."""
        if status > _FMI2_WARNING:
            if status == _FMI2_FATAL:
                self._fatal = True
            raise ComponentError(self.name, self.time, what,
                                 self.messages or [str(FMICallException(what, status))])

    def _bind(self) -> None:
        """The C functions of ``_DIRECT`` from the FMU's library, argument types declared
        (fresh function objects: fmpy's own keep theirs)."""
        dll = self._fmu.dll
        self._direct = {}
        for name, argtypes in _DIRECT.items():
            func = dll[name]
            func.argtypes, func.restype = argtypes, fmi2Status
            self._direct[name] = func
        # the calls of every trial, bound once (no dict look-up per call)
        self._handle = self._fmu.component
        self._c_get_real = self._direct["fmi2GetReal"]
        self._c_set_real = self._direct["fmi2SetReal"]
        self._c_do_step = self._direct["fmi2DoStep"]
        self._c_get_state = self._direct["fmi2GetFMUstate"]
        self._c_set_state = self._direct["fmi2SetFMUstate"]
        self._c_free_state = self._direct["fmi2FreeFMUstate"]

    # -- life cycle ----------------------------------------------------------------------
    def instantiate(self, start_time: float, stop_time: float | None = None) -> None:
        d = self.description
        self._fmu = FMU2Slave(guid=d.guid, unzipDirectory=d.unzipped(),
                              modelIdentifier=d.model_identifier, instanceName=self.name)
        try:
            self._fmu.instantiate(callbacks=_callbacks(), loggingOn=True)
        except Exception as err:  # noqa: BLE001
            raise ComponentError(self.name, start_time, "fmi2Instantiate",
                                 self.messages or [str(err)]) from None
        self._instantiated = True
        self._bind()
        self.time = start_time
        self._call("fmi2SetupExperiment", self._fmu.setupExperiment, None, start_time, stop_time)
        self._call("fmi2EnterInitializationMode", self._fmu.enterInitializationMode)

    def set_parameters(self, values: dict) -> None:
        for name, value in values.items():
            info = self.description.variables.get(name)
            if info is None or info.causality != "parameter":
                known = ", ".join(sorted(self.description.names("parameter")))
                raise ScenarioError(f"component '{self.name}': '{name}' is not a parameter of "
                                    f"{self.description.model_identifier}; parameters: {known}")
            setter = {"Real": self._fmu.setReal, "Integer": self._fmu.setInteger,
                      "Boolean": self._fmu.setBoolean, "String": self._fmu.setString}[info.type]
            if info.type == "String":
                if not isinstance(value, str):
                    raise ScenarioError(f"component '{self.name}': parameter '{name}' = "
                                        f"{value!r} must be text")
            elif info.type == "Real":
                if isinstance(value, bool) or not isinstance(value, (int, float)):
                    raise ScenarioError(f"component '{self.name}': parameter '{name}' = "
                                        f"{value!r} must be a number [{info.unit}]")
                value = float(value)
            elif info.type == "Integer":
                if isinstance(value, bool) or not isinstance(value, int):
                    raise ScenarioError(f"component '{self.name}': parameter '{name}' = "
                                        f"{value!r} must be a whole number")
            self._call(f"setting parameter '{name}'", setter, [info.vr], [value])

    def exit_initialization(self) -> None:
        self._call("fmi2ExitInitializationMode", self._fmu.exitInitializationMode)

    def do_step(self, t: float, h: float) -> None:
        """fmi2DoStep from ``t`` over ``h`` [s] (noSetFMUStatePriorToCurrentPoint true, as
        fmpy's ``doStep`` passes it)."""
        self.time = t
        status = self._c_do_step(self._handle, t, h, fmi2True)
        if status > _FMI2_WARNING:
            self._check("fmi2DoStep", status)
        self.time = t + h

    def batch(self, vrs: list[int], out: np.ndarray | None = None) -> RealBatch:
        """A ``RealBatch`` of the value references ``vrs`` for repeated ``get``/``put``
        (on the buffer ``out`` if given, see ``RealBatch``)."""
        return RealBatch(vrs, out)

    def get(self, batch: RealBatch) -> np.ndarray:
        """One fmi2GetReal of the batch's variables into its buffer; returns
        ``batch.values`` (overwritten by the next ``get`` of this batch)."""
        if batch.size:
            status = self._c_get_real(self._handle, batch.c_vrs, batch.c_size, batch.c_values)
            if status > _FMI2_WARNING:
                self._check("fmi2GetReal", status)
        return batch.values

    def put(self, batch: RealBatch) -> None:
        """One fmi2SetReal of the batch's variables to the values in ``batch.values``."""
        if batch.size:
            status = self._c_set_real(self._handle, batch.c_vrs, batch.c_size, batch.c_values)
            if status > _FMI2_WARNING:
                self._check("fmi2SetReal", status)

    def get_reals(self, vrs: list[int]) -> list[float]:
        """The Real variables ``vrs`` (one fmi2GetReal through fmpy; for occasional reads,
        ``get`` for repeated ones)."""
        return self._call("fmi2GetReal", self._fmu.getReal, vrs) if vrs else []

    def set_reals(self, vrs: list[int], values) -> None:
        """Set the Real variables ``vrs`` to ``values`` (one fmi2SetReal through fmpy)."""
        if vrs:
            self._call("fmi2SetReal", self._fmu.setReal, vrs, list(values))

    def get_state(self):
        """A new FMU state (fmi2GetFMUstate); ``free_state`` releases it."""
        state = fmi2FMUstate()
        status = self._c_get_state(self._handle, byref(state))
        if status > _FMI2_WARNING:
            self._check("fmi2GetFMUstate", status)
        return state

    def set_state(self, state) -> None:
        status = self._c_set_state(self._handle, state)
        if status > _FMI2_WARNING:
            self._check("fmi2SetFMUstate", status)

    def free_state(self, state) -> None:
        status = self._c_free_state(self._handle, byref(state))
        if status > _FMI2_WARNING:
            self._check("fmi2FreeFMUstate", status)

    def close(self) -> None:
        """Terminate (if possible) and free the instance; never raises."""
        if self._fmu is None:
            return
        fmu, self._fmu = self._fmu, None
        self._handle = None            # a call after this is an fmi2Error, not a crash
        if _LIVE.get(self.name) is self:
            del _LIVE[self.name]
        if self._fatal:
            # After fmi2Fatal no call is allowed; pythonfmu has already destroyed its Python
            # object and would crash in terminate.  The instance is left to the process.
            return
        if self._instantiated:
            try:
                fmu.terminate()
            except Exception:  # noqa: BLE001 - a failed FMU may refuse to terminate
                pass
            try:
                # fmi2FreeInstance only: fmpy's freeInstance also unloads the shared library,
                # and unloading and reloading a pythonfmu binary in one process corrupts the
                # heap of the embedded interpreter.  The library stays loaded (see
                # ``description_for``) and is reused by the next instance.
                fmu.fmi2FreeInstance(fmu.component)
            except Exception:  # noqa: BLE001
                pass

