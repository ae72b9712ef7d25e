"""Stability maps: every stability boundary along speed over a grid of one parameter
(``railcosim stability SCENARIO --map P=a:b:n --speeds ...``; Messouci, Figs 2-10).

For each value of the map parameter (one Dask job per value, ``railcosim.master.parallel``)
the scenario's models are assembled and linearised at every speed of the grid as
``railcosim.analysis.stability`` does (``Assembly.from_scenario(...).jacobian()``), and the
eigenvalues of the Jacobian decide stability.  Unlike ``stability.analyse`` (oscillatory
modes above 1 Hz only: hunting), here **every** eigenvalue counts: Messouci's first critical
speed is a real eigenvalue crossing zero ("statically unstable nonoscillatory", Messouci,
Fig. 4 text).

The structural zeros of an assembled model, and the neutral rule
---------------------------------------------------------------------
An assembled vehicle has states that nothing depends on (its position along the track,
the wheels' spin angles, the train's travel), combinations of states that nothing depends
on (a common spin of all wheels whose angles enter only through their differences) and
free rigid-body motions (a car body free along the track, a common spin: a position and
its rate, a double zero eigenvalue with one eigenvector).  Their eigenvalues are zero
whatever the speed; they are not modes and must not decide stability, but the
finite-difference Jacobian's rounding (relative ~1e-15 to 1e-11) moves a defective double
zero to +-sqrt(rounding), ~1e-5 1/s on the Y32 bogie: a spurious "unstable" real
eigenvalue.  Three rules, applied in this order to each Jacobian J:

1. **Zero columns removed.**  A state whose column of J is numerically zero
   (max_i |J_ik| <= ``ZERO_COLUMN_REL`` x max_ij |J_ij|) influences no derivative: ordering
   it last makes J block-triangular, [[A, 0], [r, 0]], whose spectrum is that of A and one
   exact zero.  Its row and column are removed, and the test is repeated on the reduced
   matrix until no column is zero (the velocity of a free position has a column that is
   zero once the position is gone).  The remaining spectrum is exact, not an
   approximation; the removed states are reported by name.
2. **Null directions deflated.**  The same for a combination of states: the remaining
   matrix is first balanced (T^-1 A T, T diagonal, LAPACK's gebal through
   ``scipy.linalg.matrix_balance``: the same eigenvalues, rows and columns of comparable
   norms, so that a slow mode's singular value is not dwarfed by the stiff contact's
   10^6 1/s), then its right null space N (singular values <= ``NULL_REL`` x its
   2-norm) is removed by the orthogonal compression P^T A P onto its complement P (in
   the basis [N P], A is [[0, *], [0, P^T A P]]: block-triangular again, the spectrum
   exact), repeated until none is left, so that a whole Jordan chain of a free motion
   goes (its null vector first, then the vector that A maps onto it).  Reported as a
   number of directions.  Measured on the balanced matrices: structural null directions
   at 1.4e-17 to 7e-20 of the norm (the Y32's common wheel spin at 5-90 m/s, the Messouci
   coach's train speed), the slow real modes of the coach (its lateral drift, the
   paper's static instability, growing as V) down to 2.0e-14 at 0.02 m/s, the ratio going
   as V^2: ``NULL_REL`` = 1e-15 lies between, down to about 0.01 m/s.  (At 1e-12 the
   deflation took the coach's unstable drift modes themselves below 0.03 m/s, a
   spurious stable strip at the lowest speeds.)
3. **Neutral eigenvalues.**  Of the remaining eigenvalues, those with
   |Re lambda| <= tau = ``NEUTRAL_REL`` x max |lambda| (tau relative to the spectrum's
   scale, which the finite-difference Jacobian's rounding follows) are *neutral*: a zero
   the first two rules do not see, an undamped pair.  A neutral eigenvalue is neither
   stable nor unstable: it does not make the system unstable.  tau must stay far below
   the slowest genuine modes, and max |lambda| is the stiff contact's (~1e6 1/s on the
   Messouci coach at 0.05 m/s, growing as 1/V), while the slow real modes shrink with V
   (3e-4 1/s there): measured, zeros left by rules 1-2 come out at <= 2e-17 x max |lambda|
   (Y32 bogie, Messouci coach), the coach's slowest modes at 1.6e-10 x max |lambda| at
   0.05 m/s (about 6e-12 at 0.01 m/s, the ratio going as V^2): ``NEUTRAL_REL`` = 1e-12 lies
   between.  (At 1e-9 the neutral band swallowed the coach's unstable real eigenvalue,
   +9e-4 1/s at 0.1 m/s, and made a spurious stable strip at the grid's lowest speeds.)

A speed is **unstable** when at least one eigenvalue has Re lambda > tau, else stable.
Its *spectral abscissa* is the largest Re lambda of the remaining eigenvalues, a neutral one
counting as 0 [1/s]; the *least damped frequency* is |Im lambda| / (2 pi) [Hz] of the
non-neutral eigenvalue with the largest real part.

Crossings and critical speeds
-----------------------------
Between two grid speeds whose stability differs, the boundary is refined by Brent's method
(``scipy.optimize.brentq``) on s(V) = max Re lambda - tau, continuous in V and positive
exactly when the speed is unstable; the result lies within ``xtol + rtol |V|`` (defaults
``SPEED_XTOL`` = 1e-4 m/s and ``SPEED_RTOL`` = 1e-6) of the speed where s changes sign,
which is where the crossing eigenvalue's real part is tau, not 0: a shift of
tau / (d Re lambda / dV), negligible beside the tolerance (tau ~ 3e-10 1/s on the wheelset
of ``scenarios/wheelset_wickens.toml``, 2e-6 1/s on the Messouci coach at 0.05 m/s).  A
crossing's *kind* is that of the eigenvalue with the largest real part just on its
unstable side (at the refined speed moved by twice the tolerance): **static** for a real
eigenvalue (|Im lambda| <= tau), else **oscillatory** with its frequency [Hz].  Two
crossings between the same two grid speeds (stable - unstable - stable) are not seen: the
speed grid decides the resolution.

Per value, as Messouci distinguishes them (``railcosim.analysis.papers.messouci
.critical_speeds``): the **first critical speed** is the lowest speed at which an
unstable start becomes stable (nan when stable at the grid's lowest speed, or unstable
at every speed); the **second critical speed** is the first loss of stability above it
(above the lowest speed when stable there; inf when stable to the grid's end; nan when
unstable at every speed).

The map parameter
-----------------
``P`` sets P on every component whose model has a parameter P (``axle.torsional_damping``
on both bogies of a vehicle); ``component.P`` (the text before the first dot is a
component's name) on that component only.  The speed is one parameter of one component
(``wheelset.speed``, a vehicle's ``body.initial.speed``), as for ``stability.analyse``.
A value that fails (the model refuses it, a singular assembly...) is kept as a reported
failure with its error text; the other values come back.

``workers = 0`` computes the values one after the other in this process, with the same
progress bar and the same failure handling (tests, small maps: no Dask cluster to start).
"""

from __future__ import annotations

import csv
import json
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from railcosim.master.errors import ScenarioError
from railcosim.master.scenario import Scenario

from .monolithic import Assembly, model_class

#: [1] a Jacobian column below this x max |J_ij| is a structural zero (rule 1)
ZERO_COLUMN_REL = 1e-12
#: [1] a singular value of the balanced matrix below this x its 2-norm is a null direction
#: (rule 2)
NULL_REL = 1e-15
NEUTRAL_REL = 1e-12  #: [1] |Re lambda| below this x max |lambda| is neutral (rule 3)
SPEED_XTOL = 1e-4  #: [m/s] absolute tolerance of a refined crossing
SPEED_RTOL = 1e-6  #: [1] relative tolerance of a refined crossing
LOG_RATIO = 100.0  #: [1] a grid a:b:n with a > 0 and b / a >= this is log-spaced by default


# ------------------------------------------------------------------------- the spectrum
@dataclass
class Spectrum:
    """The eigenvalues of one Jacobian after the structural zeros are removed."""

    eigenvalues: np.ndarray  #: [1/s] of the reduced Jacobian
    kept: np.ndarray  #: indices of the states kept
    removed: np.ndarray  #: indices of the structural zeros removed (rule 1)
    tolerance: float  #: [1/s] tau: |Re lambda| <= tau is neutral (rule 3)
    null_directions: int = 0  #: null directions deflated besides the zero columns (rule 2)

    @property
    def neutral(self) -> np.ndarray:
        return np.abs(self.eigenvalues.real) <= self.tolerance

    @property
    def n_unstable(self) -> int:
        """Eigenvalues with Re lambda > tau [1]."""
        return int(np.sum(self.eigenvalues.real > self.tolerance))

    @property
    def stable(self) -> bool:
        return self.n_unstable == 0

    @property
    def abscissa(self) -> float:
        """Largest Re lambda [1/s], a neutral eigenvalue counting as 0 (-inf if none)."""
        if self.eigenvalues.size == 0:
            return -math.inf
        return float(np.max(np.where(self.neutral, 0.0, self.eigenvalues.real)))

    def dominant(self) -> complex | None:
        """The non-neutral eigenvalue with the largest real part (None if every one is
        neutral)."""
        lam = self.eigenvalues[~self.neutral]
        return complex(lam[np.argmax(lam.real)]) if lam.size else None

    @property
    def sign_function(self) -> float:
        """s = max Re lambda - tau [1/s]: positive exactly when unstable, continuous in the
        eigenvalues (what the crossings are refined on)."""
        if self.eigenvalues.size == 0:
            return -self.tolerance
        return float(np.max(self.eigenvalues.real)) - self.tolerance

    @property
    def frequency(self) -> float:
        """|Im lambda| / (2 pi) [Hz] of :meth:`dominant` (nan if none)."""
        lam = self.dominant()
        return math.nan if lam is None else abs(lam.imag) / (2.0 * math.pi)


def structural_zeros(jac: np.ndarray, zero_rel: float = ZERO_COLUMN_REL
                     ) -> tuple[np.ndarray, np.ndarray]:
    """(kept, removed) state indices: the columns of ``jac`` that are numerically zero
    (max |column| <= ``zero_rel`` x max |J_ij|) removed with their rows, repeatedly, until
    none is (module docstring, rule 1)."""
    jac = np.asarray(jac, dtype=float)
    kept = np.arange(jac.shape[0])
    scale = float(np.max(np.abs(jac))) if jac.size else 0.0
    limit = zero_rel * scale
    while kept.size:
        sub = jac[np.ix_(kept, kept)]
        zero = np.max(np.abs(sub), axis=0) <= limit
        if not zero.any():
            break
        kept = kept[~zero]
    removed = np.setdiff1d(np.arange(jac.shape[0]), kept)
    return kept, removed


def null_deflation(a: np.ndarray, limit: float) -> tuple[np.ndarray, int]:
    """(B, k): ``a`` compressed onto the orthogonal complement of its numerical null space
    (singular values <= ``limit``), repeatedly until B has none, and the number k of
    directions removed (module docstring, rule 2).  With N an orthonormal basis of the null
    space and P of its complement, [N P]^T a [N P] = [[0, *], [0, P^T a P]]: the spectrum
    of ``a`` is k zeros and that of B."""
    k = 0
    while a.size:
        _, sv, vt = np.linalg.svd(a)
        null = sv <= limit
        if not null.any():
            break
        keep = vt[~null].T
        a = keep.T @ a @ keep
        k += int(null.sum())
    return a, k


def spectrum(jac: np.ndarray, zero_rel: float = ZERO_COLUMN_REL,
             neutral_rel: float = NEUTRAL_REL, null_rel: float = NULL_REL) -> Spectrum:
    """The eigenvalues of ``jac`` without its structural zeros, and the neutral tolerance
    tau (module docstring, rules 1 to 3)."""
    jac = np.asarray(jac, dtype=float)
    kept, removed = structural_zeros(jac, zero_rel)
    reduced = jac[np.ix_(kept, kept)]
    if reduced.size:
        from scipy.linalg import matrix_balance

        reduced, _ = matrix_balance(reduced, permute=False)   # T^-1 A T, T diagonal
    limit = null_rel * (float(np.linalg.norm(reduced, 2)) if reduced.size else 0.0)
    reduced, k = null_deflation(reduced, limit)
    lam = np.linalg.eigvals(reduced) if reduced.size else np.zeros(0, dtype=complex)
    tau = neutral_rel * float(np.max(np.abs(lam))) if lam.size else 0.0
    return Spectrum(lam, kept, removed, tau, k)


# ---------------------------------------------------------------------- the parameters
def _specs(scenario: Scenario, component: str) -> dict:
    return {s.name: s for s in model_class(scenario.component(component).fmu)
            .parameter_specs()}


def _components(scenario: Scenario) -> str:
    return ", ".join(f"{c.name} ({c.fmu})" for c in scenario.components)


def resolve_parameter(scenario: Scenario, name: str) -> list[tuple[str, str]]:
    """The (component, parameter) pairs the map parameter ``name`` sets (module
    docstring); ScenarioError naming it and listing the components if none."""
    names = [c.name for c in scenario.components]
    head, dot, rest = name.partition(".")
    if dot and head in names:
        if rest not in _specs(scenario, head):
            raise ScenarioError(f"stability map: component '{head}' "
                                f"({scenario.component(head).fmu}) has no parameter '{rest}'")
        return [(head, rest)]
    targets = [(c, name) for c in names if name in _specs(scenario, c)]
    if not targets:
        raise ScenarioError(f"stability map: no component has a parameter '{name}' "
                            f"(components: {_components(scenario)}); name one as "
                            "COMPONENT.PARAMETER or a parameter of their models")
    return targets


def check_values(scenario: Scenario, targets: list[tuple[str, str]], values) -> None:
    """ScenarioError naming the component, parameter, value and range if a value of the
    grid is outside a target parameter's range."""
    from railcosim.fmus.common.model import ParameterError

    for comp, par in targets:
        spec = _specs(scenario, comp)[par]
        for v in values:
            try:
                spec.check(float(v))
            except ParameterError:
                raise ScenarioError(f"stability map: {comp}.{par} = {v:g} is outside the "
                                    f"allowed range {spec.allowed()}") from None


def parse_map(text: str, scale: str | None = None) -> tuple[str, list[float], str]:
    """``"conicity=0.1:0.3:5"`` -> ("conicity", 5 values from 0.1 to 0.3, "linear").

    ``scale`` "log" or "linear"; None: log when a > 0 and b / a >= ``LOG_RATIO``."""
    name, eq, grid = text.partition("=")
    parts = grid.split(":")
    try:
        if not eq or not name.strip() or len(parts) != 3:
            raise ValueError
        a, b = float(parts[0]), float(parts[1])
        n = int(parts[2])
        if not (math.isfinite(a) and math.isfinite(b)):
            raise ValueError
    except ValueError:
        raise ScenarioError(f"--map '{text}': expected PARAMETER=a:b:n (n values from a to "
                            "b)") from None
    if n < 2:
        raise ScenarioError(f"--map '{text}': n = {n}, at least 2 values are needed")
    if not b > a:
        raise ScenarioError(f"--map '{text}': the end b = {b:g} must be above the start "
                            f"a = {a:g}")
    if scale is None:
        scale = "log" if a > 0.0 and b / a >= LOG_RATIO else "linear"
    if scale not in ("log", "linear"):
        raise ScenarioError(f"--map-scale '{scale}': expected log or linear")
    if scale == "log":
        if a <= 0.0:
            raise ScenarioError(f"--map '{text}': a log grid needs a > 0, got a = {a:g}")
        values = np.geomspace(a, b, n)
    else:
        values = np.linspace(a, b, n)
    return name.strip(), [float(v) for v in values], scale


# ------------------------------------------------------------------- one value's column
def _state_names(asm: Assembly) -> list[str]:
    return [f"{n}.{v.name}" for n, m in zip(asm.names, asm.models) for v in m.state_specs]


def assembled_spectrum(scenario: Scenario, overrides: dict) -> tuple[Spectrum, list[str]]:
    """The spectrum of the scenario's assembled Jacobian with ``overrides`` ({component:
    {parameter: value}}), and the assembled state names."""
    asm = Assembly.from_scenario(scenario, overrides)
    return spectrum(asm.jacobian()), _state_names(asm)


def map_column(scenario: Scenario, targets: list[tuple[str, str]], value: float,
               speeds: list[float], speed_component: str, speed_parameter: str,
               xtol: float = SPEED_XTOL, rtol: float = SPEED_RTOL) -> dict:
    """One value of the map (a worker's job): the stability at every speed, every
    crossing refined, the first and second critical speeds (module docstring).

    Per crossing: the refined speed, what the system ``becomes`` above it, its kind and
    frequency [Hz] and the eigenvalue's real part at ``side_speed_m_s`` (its unstable side)
    it was read at, the grid bracket.  Per speed of the grid: the spectral abscissa
    [1/s], the unstable eigenvalues, the least damped frequency [Hz], tau [1/s], the neutral
    and removed states' numbers; ``removed_states``: the states removed at any grid speed
    (rule 1); ``evaluations``: Jacobians computed; ``wall_s`` [s]."""
    from scipy.optimize import brentq

    t0 = time.perf_counter()
    base: dict = {}
    for comp, par in targets:
        base.setdefault(comp, {})[par] = float(value)
    evaluations = 0
    names: list[str] = []

    def at(v: float) -> Spectrum:
        nonlocal evaluations
        evaluations += 1
        over = {k: dict(d) for k, d in base.items()}
        over.setdefault(speed_component, {})[speed_parameter] = float(v)
        spec, state_names = assembled_spectrum(scenario, over)
        names[:] = names or state_names
        return spec

    column = [at(v) for v in speeds]
    crossings = []
    for k in range(1, len(speeds)):
        lo, hi = speeds[k - 1], speeds[k]
        if column[k - 1].stable == column[k].stable:
            continue
        vc = float(brentq(lambda v: at(v).sign_function, lo, hi, xtol=xtol, rtol=rtol))
        becomes = "stable" if column[k].stable else "unstable"
        step = 2.0 * (xtol + rtol * abs(vc))
        side = min(vc + step, hi) if becomes == "unstable" else max(vc - step, lo)
        lam = at(side).dominant()
        static = lam is None or abs(lam.imag) <= column[k].tolerance
        crossings.append({"speed_m_s": vc, "becomes": becomes,
                          "kind": "static" if static else "oscillatory",
                          "frequency_Hz": 0.0 if static else abs(lam.imag) / (2 * math.pi),
                          "side_speed_m_s": side,
                          "side_real_part_1_s": None if lam is None else lam.real,
                          "bracket_m_s": [lo, hi]})
    first, second = first_and_second(crossings, column[0].stable)
    return {"value": float(value), "stable_at_lowest": column[0].stable,
            "first_critical_speed_m_s": first, "second_critical_speed_m_s": second,
            "crossings": crossings,
            "abscissa_1_s": [s.abscissa for s in column],
            "n_unstable": [s.n_unstable for s in column],
            "frequency_Hz": [s.frequency for s in column],
            "neutral_tolerance_1_s": [s.tolerance for s in column],
            "n_neutral": [int(np.sum(s.neutral)) for s in column],
            "n_removed": [int(s.removed.size) for s in column],
            "n_null_directions": [s.null_directions for s in column],
            "removed_states": [names[i] for i in sorted(set().union(*(s.removed.tolist()
                                                                   for s in column)))],
            "evaluations": evaluations, "wall_s": time.perf_counter() - t0}


def first_and_second(crossings: list[dict], stable_at_lowest: bool) -> tuple[float, float]:
    """First and second critical speeds [m/s] from the crossings in rising speed (module
    docstring; Messouci's distinction as ``papers.messouci.critical_speeds`` makes it)."""
    start = -math.inf
    first = math.nan
    if not stable_at_lowest:
        gained = [c["speed_m_s"] for c in crossings if c["becomes"] == "stable"]
        if not gained:
            return math.nan, math.nan
        first = start = gained[0]
    lost = [c["speed_m_s"] for c in crossings if c["becomes"] == "unstable"
            and c["speed_m_s"] > start]
    return first, (lost[0] if lost else math.inf)


# ---------------------------------------------------------------------------- the map
@dataclass
class StabilityMap:
    scenario: str
    parameter: str  #: the map parameter as given
    targets: list  #: [(component, parameter)] it sets
    scale: str  #: "log" or "linear"
    values: list[float]
    speeds: list[float]  #: [m/s]
    speed_component: str
    speed_parameter: str
    columns: list[dict]  #: per value that succeeded (``map_column``)
    failures: list[dict] = field(default_factory=list)  #: {"value", "error"}
    xtol_m_s: float = SPEED_XTOL
    rtol: float = SPEED_RTOL
    wall_s: float = 0.0
    unit: str = "1"  #: SI unit of the map parameter

    def column(self, value: float) -> dict | None:
        """The column of ``value`` (equal to 1e-12 relative), None if absent or failed."""
        return next((c for c in self.columns
                     if math.isclose(c["value"], value, rel_tol=1e-12)), None)


def stability_map(scenario: Scenario, parameter: str, values, speeds,
                  speed_component: str = "bogie", speed_parameter: str = "speed",
                  scale: str | None = None, workers: int | None = None,
                  scheduler: str | None = None, progress: bool = True,
                  xtol: float = SPEED_XTOL, rtol: float = SPEED_RTOL,
                  check: bool = True) -> StabilityMap:
    """The map of ``parameter`` over ``values`` against ``speeds`` [m/s] (module
    docstring).  ``scale`` ("log", "linear") is how ``values`` are spaced, for the plot
    (None: log when values[0] > 0 and values[-1] / values[0] >= ``LOG_RATIO``).
    ``workers = 0``: in this process; else Dask (``run_parallel``: a local
    cluster of ``workers`` processes, or the cluster at ``scheduler``).  ``check``: refuse
    values outside the parameter's range before anything runs (ScenarioError)."""
    t0 = time.perf_counter()
    speeds = [float(v) for v in speeds]
    values = [float(v) for v in values]
    if len(speeds) < 2 or any(b <= a for a, b in zip(speeds, speeds[1:])):
        raise ScenarioError(f"stability map: speeds must be at least two increasing values, "
                            f"got {speeds}")
    names = [c.name for c in scenario.components]
    if speed_component not in names:
        raise ScenarioError(f"stability map: component '{speed_component}' is not in the "
                            f"scenario (components: {', '.join(names)})")
    if speed_parameter not in _specs(scenario, speed_component):
        raise ScenarioError(f"stability map: '{speed_component}' has no parameter "
                            f"'{speed_parameter}'")
    if scale is None:
        scale = "log" if values[0] > 0.0 and values[-1] / values[0] >= LOG_RATIO else "linear"
    targets = resolve_parameter(scenario, parameter)
    if (speed_component, speed_parameter) in targets:
        raise ScenarioError(f"stability map: '{parameter}' is the speed parameter; map "
                            "another parameter against speed")
    if check:
        check_values(scenario, targets, values)
    jobs = {v: {"scenario": scenario, "targets": targets, "value": v, "speeds": speeds,
                "speed_component": speed_component, "speed_parameter": speed_parameter,
                "xtol": xtol, "rtol": rtol} for v in values}
    description = f"stability map: {parameter}"
    if workers == 0:
        results = _run_here(jobs, description, progress)
    else:
        from railcosim.master.parallel import run_parallel

        results = run_parallel(map_column, jobs, scheduler=scheduler, workers=workers,
                               description=description, progress=progress)
    columns, failures = [], []
    for v in values:
        r = results[v]
        if isinstance(r, Exception):
            failures.append({"value": v, "error": f"{type(r).__name__}: {r}"})
        else:
            columns.append(r)
    units = {_specs(scenario, c)[p].unit or "1" for c, p in targets}
    return StabilityMap(scenario.name, parameter, targets, scale, values, speeds,
                        speed_component, speed_parameter, columns, failures, xtol, rtol,
                        time.perf_counter() - t0, " or ".join(sorted(units)))


def _run_here(jobs: dict, description: str, progress: bool) -> dict:
    """``map_column`` of every job in this process (``workers = 0``), a failure kept as
    its exception as ``run_parallel`` keeps it."""
    from tqdm import tqdm

    out = {}
    for key, kwargs in tqdm(jobs.items(), desc=description, unit="run", disable=not progress):
        try:
            out[key] = map_column(**kwargs)
        except Exception as exc:  # noqa: BLE001 - a failed value is reported, not fatal
            out[key] = exc
    return out


# ------------------------------------------------------------------------------ output
def _number(x: float):
    """JSON has no inf or nan: inf as the string "inf", nan as null."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return None
    if isinstance(x, float) and math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return x


def _clean(obj):
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    return _number(obj) if isinstance(obj, float) else obj


def write(m: StabilityMap, out_dir: Path, plots: bool = True) -> list[Path]:
    """``stability_map.csv`` (one row per value and speed), ``stability_map.json`` (the
    map, per value the critical speeds and crossings, the failures; inf written "inf", nan
    null) and, with ``plots``, ``stability_map.png``."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    files = [out_dir / "stability_map.csv", out_dir / "stability_map.json"]
    with open(files[0], "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([f"{m.parameter} [{m.unit}]", "speed [m/s]", "spectral abscissa [1/s]",
                    "unstable eigenvalues [1]", "least damped frequency [Hz]"])
        for c in m.columns:
            for v, a, n, f in zip(m.speeds, c["abscissa_1_s"], c["n_unstable"],
                                  c["frequency_Hz"]):
                w.writerow([f"{c['value']:.9g}", f"{v:.9g}", f"{a:.9g}", n, f"{f:.9g}"])
    summary = asdict(m)
    summary["rules"] = {"zero_column_rel": ZERO_COLUMN_REL, "null_rel": NULL_REL,
                        "neutral_rel": NEUTRAL_REL,
                        "crossing_tolerance": "|V - V*| <= xtol_m_s + rtol |V*|"}
    files[1].write_text(json.dumps(_clean(summary), indent=1) + "\n")
    if plots:
        files.append(plot(m, out_dir / "stability_map.png"))
    return files


def _edges(values: list[float], log: bool) -> np.ndarray:
    v = np.log(values) if log else np.asarray(values)
    mid = 0.5 * (v[1:] + v[:-1])
    edges = np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])
    return np.exp(edges) if log else edges


def stable_intervals(c: dict, speeds: list[float]) -> list[tuple[float, float]]:
    """The speed intervals [m/s] of the grid's range where value ``c`` is stable."""
    out, lo = [], speeds[0] if c["stable_at_lowest"] else None
    for x in c["crossings"]:
        if x["becomes"] == "stable":
            lo = x["speed_m_s"]
        elif lo is not None:
            out.append((lo, x["speed_m_s"]))
            lo = None
    if lo is not None:
        out.append((lo, speeds[-1]))
    return out


def plot(m: StabilityMap, path: Path, title: str | None = None, ax=None) -> Path:
    """The stable area shaded in the (parameter, speed) plane (exact along speed, each
    value's column as wide as half-way to its neighbours), the first and second critical
    speeds drawn, every crossing marked by its kind, failed values as dotted lines; log x
    axis when the grid is log-spaced."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(7.5, 4.8))
    log = m.scale == "log"
    edges = _edges(m.values, log)
    label = "stable"     # on the first patch only: a later ax.legend() still shows it
    for k, v in enumerate(m.values):
        c = m.column(v)
        for lo, hi in stable_intervals(c, m.speeds) if c is not None else ():
            ax.add_patch(Rectangle((edges[k], lo), edges[k + 1] - edges[k], hi - lo,
                                   color="C2", alpha=0.25, lw=0, label=label))
            label = None
    vals = [c["value"] for c in m.columns]
    first = [c["first_critical_speed_m_s"] for c in m.columns]
    second = [c["second_critical_speed_m_s"] for c in m.columns]
    if any(math.isfinite(f) for f in first):
        ax.plot(vals, first, "s-", color="C0", ms=4, label="first critical speed (stable above)")
    if any(math.isfinite(s) for s in second):
        ax.plot(vals, [s if math.isfinite(s) else np.nan for s in second], "o-", color="C3",
                ms=4, label="second critical speed (unstable above)")
    for kind, marker in (("static", "^"), ("oscillatory", ".")):
        pts = [(c["value"], x["speed_m_s"]) for c in m.columns for x in c["crossings"]
               if x["kind"] == kind]
        if pts:
            ax.plot(*zip(*pts), marker, color="k", ms=4, ls="none",
                    label=f"every crossing: {kind}")
    for f in m.failures:
        ax.axvline(f["value"], color="k", ls=":", lw=1)
    if m.failures:
        ax.plot([], [], "k:", label=f"failed ({len(m.failures)})")
    ax.legend(fontsize=7)
    if log:
        ax.set_xscale("log")
    ax.set_xlim(edges[0], edges[-1])
    ax.set_ylim(m.speeds[0], m.speeds[-1])
    ax.set_xlabel(f"{m.parameter} [{m.unit}]")
    ax.set_ylabel("speed [m/s]")
    ax.set_title(title or f"{m.scenario}: stability map ({m.speed_component}."
                          f"{m.speed_parameter} against {m.parameter})", fontsize=9)
    ax.grid(alpha=0.3)
    if own:
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
    return path
