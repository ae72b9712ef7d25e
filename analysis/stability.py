"""Linear stability of a scenario's assembled models: eigenvalues against speed and the
linear critical speed (``railcosim stability``).

The models of the scenario are assembled into one ODE
(``railcosim.analysis.monolithic.Assembly``, the connections applied algebraically) and
linearised about their centred equilibrium on perfect track by central finite differences
on the same derivatives the FMUs integrate; the contact is linearised at its nominal
point.  At each speed the eigenvalues lambda of
the Jacobian give per oscillatory mode

    frequency f = |Im lambda| / (2 pi) [Hz],    damping ratio zeta = -Re lambda / |lambda| [1],

and the linear critical speed is where the least damped oscillatory mode crosses
Re lambda = 0 (Brent's method between the grid speeds that bracket the first crossing).
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from railcosim.master.errors import ScenarioError
from .monolithic import Assembly
from railcosim.master.scenario import Scenario

MIN_FREQUENCY = 1.0  #: [Hz] slower modes (drift, filters) are not hunting modes
#: [Hz] modes tabulated and plotted: the vehicle's (hunting, frame); the track's and the
#: contact's modes (hundreds of Hz) count for the critical speed but are not listed
MAX_FREQUENCY = 30.0


@dataclass
class Mode:
    speed: float  #: [m/s]
    rank: int  #: 1 = least damped
    real: float  #: [1/s]
    frequency: float  #: [Hz]
    damping_ratio: float  #: [1]
    body: str = ""  #: the body the mode belongs to (``railcosim.analysis.modes``)
    coordinate: str = ""  #: its dominant coordinate (component.state)


@dataclass
class StabilityResult:
    component: str
    parameter: str
    modes: list[Mode]
    critical_speed: float | None  #: [m/s], None when no crossing in the range
    critical_frequency: float | None  #: [Hz]
    variations: list[dict] = field(default_factory=list)

    @property
    def critical_wavelength(self) -> float | None:
        """Wavelength [m] of the hunting motion at the critical speed, V / f."""
        if self.critical_speed is None or not self.critical_frequency:
            return None
        return self.critical_speed / self.critical_frequency


def oscillatory_modes(jac: np.ndarray, min_frequency: float = MIN_FREQUENCY,
                      vectors: bool = False):
    """Eigenvalues with Im > 2 pi min_frequency (one of each conjugate pair), the least
    damped (smallest damping ratio) first; with ``vectors``, (eigenvalues, eigenvectors as
    columns in the same order)."""
    if vectors:
        lam, vec = np.linalg.eig(jac)
    else:
        lam, vec = np.linalg.eigvals(jac), None
    keep = lam.imag > 2.0 * np.pi * min_frequency
    lam = lam[keep]
    order = np.argsort(-lam.real / np.abs(lam))
    if vectors:
        return lam[order], vec[:, keep][:, order]
    return lam[order]


class _Linearisation:
    """The Jacobian at the equilibrium as a function of one parameter of one component."""

    def __init__(self, scenario: Scenario, component: str, parameter: str,
                 overrides: dict | None = None):
        names = [c.name for c in scenario.components]
        if component not in names:
            raise ScenarioError(f"stability: component '{component}' is not in the scenario "
                                f"(components: {', '.join(names)})")
        self.scenario, self.component, self.parameter = scenario, component, parameter
        self.overrides = overrides or {}
        self.least_damped(self._start_value())      # fails early on a bad parameter

    def _start_value(self) -> float:
        comp = self.scenario.component(self.component)
        if self.parameter in comp.parameters:
            return float(comp.parameters[self.parameter])
        from .monolithic import model_class
        specs = {s.name: s for s in model_class(comp.fmu).parameter_specs()}
        if self.parameter not in specs:
            raise ScenarioError(f"stability: '{self.component}' has no parameter "
                                f"'{self.parameter}'")
        return float(specs[self.parameter].default)

    def assembly(self, value: float) -> Assembly:
        over = {k: dict(v) for k, v in self.overrides.items()}
        over.setdefault(self.component, {})[self.parameter] = float(value)
        return Assembly.from_scenario(self.scenario, over)

    def modes(self, value: float) -> np.ndarray:
        return oscillatory_modes(self.assembly(value).jacobian())

    def named_modes(self, value: float) -> tuple[np.ndarray, list]:
        """The oscillatory modes (as ``modes``) and the ``ModeShape`` of each: the body it
        belongs to (``railcosim.analysis.modes``)."""
        from .modes import ModeNamer

        asm = self.assembly(value)
        lam, vec = oscillatory_modes(asm.jacobian(), vectors=True)
        namer = ModeNamer(asm)
        return lam, [namer.describe(vec[:, k]) for k in range(lam.size)]

    def least_damped(self, value: float) -> complex:
        lam = self.modes(value)
        if lam.size == 0:
            raise ScenarioError(f"stability: no oscillatory mode above {MIN_FREQUENCY:g} Hz "
                                f"at {self.parameter} = {value:g}")
        return complex(lam[0])


def critical_point(lin: _Linearisation, speeds, reals=None) -> tuple[float | None, float | None]:
    """First crossing of Re lambda = 0 of the least damped mode on the grid, refined."""
    from scipy.optimize import brentq

    reals = reals if reals is not None else [lin.least_damped(v).real for v in speeds]
    for k in range(1, len(reals)):
        if reals[k - 1] < 0.0 <= reals[k]:
            vc = brentq(lambda v: lin.least_damped(v).real, speeds[k - 1], speeds[k],
                        xtol=1e-4)
            return vc, abs(lin.least_damped(vc).imag) / (2.0 * math.pi)
    return None, None


def critical_speed(scenario: Scenario, speeds, component: str = "bogie",
                   parameter: str = "speed") -> tuple[float, float]:
    """Linear critical speed [m/s] and its frequency [Hz] on the grid ``speeds`` (refined);
    ScenarioError when the least damped mode does not cross in the range."""
    speeds = [float(v) for v in speeds]
    vc, fc = critical_point(_Linearisation(scenario, component, parameter), speeds)
    if vc is None:
        raise ScenarioError(f"no linear critical speed between {speeds[0]:g} and "
                            f"{speeds[-1]:g} m/s")
    return vc, fc


def analyse(scenario: Scenario, speeds, component: str = "bogie", parameter: str = "speed",
            n_modes: int = 4, variations: dict[str, list[float]] | None = None,
            progress=None, max_frequency: float = MAX_FREQUENCY) -> StabilityResult:
    """Eigenvalues on the speed grid, the critical speed, and the critical speed with each
    parameter of ``variations`` ({"contact.conicity": [0.1, 0.15], ...}) set in turn.

    The ``n_modes`` least damped modes between MIN_FREQUENCY and ``max_frequency`` [Hz]
    are tabulated at each speed; the critical speed is found on every oscillatory mode."""
    speeds = [float(v) for v in speeds]
    if len(speeds) < 2 or any(b <= a for a, b in zip(speeds, speeds[1:])):
        raise ScenarioError(f"stability: speeds must be at least two increasing values, "
                            f"got {speeds}")
    lin = _Linearisation(scenario, component, parameter)
    modes, reals = [], []
    for j, v in enumerate(speeds):
        lam, shapes = lin.named_modes(v)
        reals.append(float(lam[0].real) if lam.size else -math.inf)
        listed = [(m, sh) for m, sh in zip(lam, shapes) if m.imag < 2.0 * math.pi * max_frequency]
        for rank, (mode, shape) in enumerate(listed[:n_modes], start=1):
            modes.append(Mode(v, rank, float(mode.real), float(mode.imag / (2 * math.pi)),
                              float(-mode.real / abs(mode)), shape.body, shape.coordinate))
        if progress:
            progress((j + 1) / len(speeds))
    vc, fc = critical_point(lin, speeds, reals)
    result = StabilityResult(component, parameter, modes, vc, fc)
    for name, values in (variations or {}).items():
        for value in values:
            vlin = _Linearisation(scenario, component, parameter, {component: {name: value}})
            v, f = critical_point(vlin, speeds)
            result.variations.append({"parameter": name, "value": value,
                                      "critical_speed_m_s": v, "frequency_Hz": f})
    return result


def write(result: StabilityResult, out_dir: Path, title: str, plots: bool = True) -> list[Path]:
    """``stability.csv`` (every mode), ``stability.json`` (critical speed, variations) and,
    with ``plots``, ``stability.png`` (damping ratio and frequency against speed)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    files = [out_dir / "stability.csv", out_dir / "stability.json"]
    with open(files[0], "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["speed [m/s]", "mode rank [1]", "real part [1/s]", "frequency [Hz]",
                    "damping ratio [1]", "body [-]", "dominant coordinate [-]"])
        for m in result.modes:
            w.writerow([f"{m.speed:.6g}", m.rank, f"{m.real:.9g}", f"{m.frequency:.9g}",
                        f"{m.damping_ratio:.9g}", m.body, m.coordinate])
    summary = {"title": title, "component": result.component, "parameter": result.parameter,
               "critical_speed_m_s": result.critical_speed,
               "critical_frequency_Hz": result.critical_frequency,
               "critical_wavelength_m": result.critical_wavelength,
               "variations": result.variations}
    files[1].write_text(json.dumps(summary, indent=2) + "\n")
    if plots:
        files.append(_plot(result, out_dir / "stability.png", title))
    return files


def _plot(result: StabilityResult, path: Path, title: str) -> Path:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7.5, 7), sharex=True)
    ranks = sorted({m.rank for m in result.modes})
    for r in ranks:
        ms = [m for m in result.modes if m.rank == r]
        a1.plot([m.speed for m in ms], [m.damping_ratio for m in ms], "o-", ms=3,
                label=f"rank {r}" + (" (least damped)" if r == 1 else ""))
        a2.plot([m.speed for m in ms], [m.frequency for m in ms], "o-", ms=3)
    a1.axhline(0.0, color="k", lw=0.8)
    if result.critical_speed is not None:
        for ax in (a1, a2):
            ax.axvline(result.critical_speed, color="r", ls="--", lw=0.8)
        a1.set_title(f"{title}\nlinear critical speed {result.critical_speed:.2f} m/s at "
                     f"{result.critical_frequency:.2f} Hz", fontsize=9)
    else:
        a1.set_title(f"{title}\nno critical speed in the range", fontsize=9)
    a1.set_ylabel("damping ratio [1]")
    a2.set_ylabel("frequency [Hz]")
    a2.set_xlabel("speed [m/s]")
    a1.legend(fontsize=7)
    for ax in (a1, a2):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def parse_range(text: str) -> list[float]:
    """``"40:90:2.5"`` (start:stop:step, stop included) or ``"40,50,60"`` [m/s]."""
    try:
        if ":" in text:
            a, b, h = (float(v) for v in text.split(":"))
            if h <= 0 or b <= a:
                raise ValueError
            n = int(math.floor((b - a) / h + 1e-9))
            return [a + k * h for k in range(n + 1)]
        return [float(v) for v in text.split(",")]
    except ValueError:
        raise ScenarioError(f"speeds '{text}': expected start:stop:step with stop > start "
                            "and step > 0, or a comma-separated list") from None


def parse_variation(text: str) -> tuple[str, list[float]]:
    """``"contact.conicity=0.1,0.15"`` -> ("contact.conicity", [0.1, 0.15])."""
    name, _, values = text.partition("=")
    try:
        vals = [float(v) for v in values.split(",")]
    except ValueError:
        vals = []
    if not name or not vals:
        raise ScenarioError(f"--vary '{text}': expected PARAMETER=value,value,...")
    return name.strip(), vals
