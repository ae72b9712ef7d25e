"""Track irregularities: alignment (lateral) and level (vertical) of both rails together.

Lateral shifts both rails along +y (LEFT of the running direction), vertical along +z (UP);
positions ``x`` along the track in metres, zero outside each irregularity's section.  Kinds:
the local sinusoidal defect and the random irregularity of Mazilu 2009 (eq. 20), or a CSV
table.  :func:`irregularity_parameters` lists the ``irregularity.*`` parameters of a track
model; :func:`from_parameters` builds the irregularity they describe.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from ..common.model import Parameter, ParameterError
from ..common.tables import TableError, read_table
from .kernels import IRR_DEFECT, IRR_NONE, IRR_RANDOM, IRR_TABLE, irregularity_into

_DIRECTIONS = ("lateral", "vertical")


def irregularity_parameters() -> tuple[Parameter, ...]:
    """Every parameter a track model exposes for its irregularity (names ``irregularity.*``)."""
    P = Parameter
    return (
        P("irregularity.kind", "none", "1", "Track irregularity: 'none'; 'defect', local "
          "sinusoidal defect (Mazilu 2009); 'random', random irregularity of spectrum "
          "A/(B+Omega)^3 (Mazilu 2009, eq. 20); 'csv', table read from irregularity.file",
          choices=("none", "defect", "random", "csv")),
        P("irregularity.defect_lateral_amplitude", 2.1e-3, "m", "Amplitude of the local "
          "alignment defect, +y to the left (Mazilu 2009: 1.9, 2.0 and 2.1 mm)", -0.05, 0.05),
        P("irregularity.defect_vertical_amplitude", 0.0, "m", "Amplitude of the local "
          "level defect, +z up (not in Mazilu 2009)", -0.05, 0.05),
        P("irregularity.defect_wavelength", 18.0, "m", "Wavelength of the local defect "
          "(Mazilu 2009: 18 m)", 0.5, 1000.0),
        P("irregularity.defect_start", 10.0, "m", "Track position where the local defect "
          "begins", -1e6, 1e6),
        P("irregularity.defect_periods", 1, "1", "Number of full sine periods of the local "
          "defect (Mazilu 2009: one, 'a length equal to the wavelength')", 1, 100),
        P("irregularity.random_seed", 1, "1", "Seed of the random phases of the random "
          "irregularity (numpy default_rng)", 0, 2**31 - 1),
        P("irregularity.random_lateral_rms", 1.38e-3, "m", "R.m.s. of the random alignment "
          "over its section (Mazilu 2009: 1.38 mm, track quality QN2)", 0.0, 0.05),
        P("irregularity.random_vertical_rms", 0.0, "m", "R.m.s. of the random level "
          "irregularity over its section (0: none)", 0.0, 0.05),
        P("irregularity.random_wavelength_min", 10.0, "m", "Shortest wavelength of the "
          "random irregularity (Mazilu 2009: 10 m)", 0.5, 1000.0),
        P("irregularity.random_wavelength_max", 82.0, "m", "Longest wavelength of the "
          "random irregularity (Mazilu 2009: 82 m)", 0.5, 5000.0),
        P("irregularity.random_length", 600.0, "m", "Length of the section with random "
          "irregularity (Mazilu 2009: 600 m); its harmonics are the spectral lines", 1.0, 1e6),
        P("irregularity.random_start", 0.0, "m", "Track position where the random "
          "irregularity section begins", -1e6, 1e6),
        P("irregularity.random_spectrum_b", 0.1, "rad/m", "Constant B of the spectrum "
          "A/(B+Omega)^3 (Mazilu 2009, eq. 20). Mazilu gives no value: 0.1 rad/m is our "
          "choice; B only shapes the spectrum, A is set by the target r.m.s.", 0.0, 100.0),
        P("irregularity.random_taper", 10.0, "m", "Length of the raised-cosine fade-in and "
          "fade-out inside both ends of the random section (0: none)", 0.0, 1000.0),
        P("irregularity.file", "", "1", "Path of the CSV table (header line, then position "
          "[m], lateral [m], vertical [m]) for irregularity.kind 'csv'"),
    )


_SPECS = {p.name: p for p in irregularity_parameters()}


def _check(name: str, value: Any) -> Any:
    """``value`` checked against the range of parameter ``irregularity.<name>``."""
    return _SPECS["irregularity." + name].check(value)


def _fail(name: str, value: Any, problem: str, allowed: str) -> ParameterError:
    """One-line ParameterError naming parameter ``irregularity.<name>`` and its value."""
    return ParameterError(
        f"parameter 'irregularity.{name}' = {value!r} {problem}; allowed: {allowed}")


class Irregularity:
    """Base class of the irregularities: each subclass packs its constants into the arrays
    of the compiled kernel ``kernels.irregularity_into`` (``kernel_data``), which maps 1-D
    ``x`` to a (4, n) array."""

    kind = IRR_NONE
    _par = np.zeros(0)
    _lines = np.zeros((9, 0))
    _table = np.zeros((0, 5))

    @property
    def kernel_data(self) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
        """``kind, par, lines, table``: the arguments of ``kernels.irregularity_into`` that
        describe this irregularity (see ``railcosim.fmus.track.kernels``)."""
        return self.kind, self._par, self._lines, self._table

    def evaluate(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Irregularity at track positions ``x``.

        Parameters
        ----------
        x : array_like
            Track positions [m].

        Returns
        -------
        lateral, vertical, lateral_slope, vertical_slope : ndarray
            Arrays of the shape of ``x``: lateral shift of both rails along +y [m],
            vertical shift along +z [m] and their derivatives d/dx [1].
        """
        x = np.asarray(x, dtype=float)
        flat = np.ascontiguousarray(x.reshape(-1))
        out = np.empty((4, flat.size))
        irregularity_into(*self.kernel_data, flat, out)
        out = out.reshape((4,) + x.shape)
        return out[0], out[1], out[2], out[3]


class NoIrregularity(Irregularity):
    """A perfect track: all four outputs are zero [m, m, 1, 1]."""


class LocalDefect(Irregularity):
    """Local sinusoidal defect of Mazilu 2009, section 3 (numerical application).

    ``y(x) = A sin(2 pi (x - start) / wavelength)`` for
    ``start <= x <= start + periods * wavelength``, zero elsewhere, with ``A`` the lateral
    or the vertical amplitude.  Mazilu's defect has "a length equal to the wavelength";
    we read it as whole sine periods, so the rail leaves and returns to its line without
    a step (the value is continuous, the slope jumps at both ends; at an end the slope is
    the one inside the defect).

    Parameters
    ----------
    lateral_amplitude, vertical_amplitude : float
        Amplitudes A along +y (left) and +z (up) [m]; Mazilu 2009: lateral 1.9 to 2.1 mm.
    wavelength : float
        Wavelength of the sine [m] (Mazilu 2009: 18 m).
    start : float
        Track position where the defect begins [m].
    periods : int
        Number of full sine periods [1] (Mazilu 2009: 1).
    """

    def __init__(self, lateral_amplitude, vertical_amplitude, wavelength, start, periods=1):
        self.amplitude = np.array([_check("defect_lateral_amplitude", lateral_amplitude),
                                   _check("defect_vertical_amplitude", vertical_amplitude)])
        self.wavelength = _check("defect_wavelength", wavelength)
        self.start = _check("defect_start", start)
        self.periods = _check("defect_periods", periods)
        self.end = self.start + self.periods * self.wavelength
        self.kind = IRR_DEFECT
        self._par = np.array([self.amplitude[0], self.amplitude[1], self.wavelength,
                              self.start, self.end], dtype=float)


class RandomIrregularity(Irregularity):
    """Random irregularity of spectrum ``S(Omega) = A / (B + Omega)^3`` (Mazilu 2009, eq. 20).

    Over the section ``start <= x <= start + length``::

        y(x) = w(x) * sum_k a_k cos(Omega_k (x - start) + phi_k),

    with ``Omega_k = 2 pi k / length`` for every k whose wavelength ``2 pi / Omega_k`` lies in
    ``[wavelength_min, wavelength_max]``, ``a_k = sqrt(2 S(Omega_k) dOmega)``,
    ``dOmega = 2 pi / length``, and phases ``phi_k`` uniform in (-pi, pi) (Mazilu 2009) from
    ``numpy.random.default_rng(seed)``, independent for lateral and vertical.  The lines
    are harmonics of the section, so the r.m.s. of the sum over the section is exactly
    ``sqrt(sum a_k^2 / 2)``; ``A`` is set so that it equals the target r.m.s.  ``w`` is a
    raised cosine rising from 0 to 1 over ``taper`` metres inside each end (1 if taper is
    0), so the profile starts and ends at zero without a jump.  Zero outside the section.
    The sum is evaluated directly; the slope is its exact derivative.

    Parameters
    ----------
    seed : int
        Seed of the random phases [1].
    lateral_rms, vertical_rms : float
        Target r.m.s. of the untapered sum along +y and +z [m] (0: none).
    wavelength_min, wavelength_max : float
        Wavelength band [m] (Mazilu 2009: 10 to 82 m).
    length : float
        Length of the section [m] (Mazilu 2009: 600 m).
    start : float
        Track position where the section begins [m].
    spectrum_b : float
        Constant B of the spectrum [rad/m] (our choice; Mazilu 2009 gives no value).
    taper : float
        Length of the raised-cosine fade at each end [m], ``2 * taper < length``.
    """

    def __init__(self, seed, lateral_rms, vertical_rms, wavelength_min, wavelength_max,
                 length, start, spectrum_b, taper):
        seed = _check("random_seed", seed)
        rms = (_check("random_lateral_rms", lateral_rms),
               _check("random_vertical_rms", vertical_rms))
        self.wavelength_min = _check("random_wavelength_min", wavelength_min)
        self.wavelength_max = _check("random_wavelength_max", wavelength_max)
        self.length = _check("random_length", length)
        self.start = _check("random_start", start)
        self.spectrum_b = _check("random_spectrum_b", spectrum_b)
        self.taper = _check("random_taper", taper)
        if self.wavelength_min >= self.wavelength_max:
            raise _fail("random_wavelength_min", self.wavelength_min,
                        f"is not below irregularity.random_wavelength_max = "
                        f"{self.wavelength_max!r} m", f"[0.5, {self.wavelength_max:g}) m")
        if 2.0 * self.taper >= self.length:
            raise _fail("random_taper", self.taper, f"is not below half of "
                        f"irregularity.random_length = {self.length!r} m",
                        f"[0, {self.length / 2:g}) m")
        k_lo = math.ceil(self.length / self.wavelength_max - 1e-9)
        k_hi = math.floor(self.length / self.wavelength_min + 1e-9)
        if k_hi < max(k_lo, 1):
            raise _fail("random_length", self.length, f"has no harmonic length/k (k = 1, 2, "
                        f"...) in the wavelength band [{self.wavelength_min:g}, "
                        f"{self.wavelength_max:g}] m", "a length with some length/k in the "
                        "band, e.g. a length inside it or a multiple of one")
        self.d_omega = 2.0 * np.pi / self.length
        omega = self.d_omega * np.arange(max(k_lo, 1), k_hi + 1)
        shape = 1.0 / (self.spectrum_b + omega) ** 3
        # rms^2 = sum a_k^2 / 2 = A * sum shape_k * dOmega
        self._a = dict(zip(_DIRECTIONS, np.square(rms) / (shape.sum() * self.d_omega),
                           strict=True))
        rng = np.random.default_rng(seed)
        phases = {d: rng.uniform(-np.pi, np.pi, omega.size) for d in _DIRECTIONS}
        self.components = {d: (omega, np.sqrt(2.0 * self._a[d] * shape * self.d_omega),
                               phases[d]) for d in _DIRECTIONS}
        # y = cos(theta) @ cos_coef + sin(theta) @ sin_coef, theta = omega (x - start);
        # columns: lateral, vertical, lateral slope, vertical slope.
        amp = np.stack([self.components[d][1] for d in _DIRECTIONS], axis=1)
        phi = np.stack([phases[d] for d in _DIRECTIONS], axis=1)
        w = omega[:, None]
        cos_coef = np.hstack([amp * np.cos(phi), -amp * w * np.sin(phi)])
        sin_coef = np.hstack([-amp * np.sin(phi), -amp * w * np.cos(phi)])
        self.kind = IRR_RANDOM
        self._par = np.array([self.start, self.length, self.taper], dtype=float)
        self._lines = np.ascontiguousarray(np.hstack([w, cos_coef, sin_coef]).T)

    def psd(self, omega: np.ndarray, direction: str = "lateral") -> np.ndarray:
        """Target one-sided PSD ``A / (B + Omega)^3`` (Mazilu 2009, eq. 20) [m^2/(rad/m)].

        Zero outside the band ``2 pi / wavelength_max <= omega <= 2 pi / wavelength_min``;
        ``omega`` are wavenumbers [rad/m], ``direction`` is "lateral" or "vertical".
        """
        omega = np.asarray(omega, dtype=float)
        band = (omega >= 2 * np.pi / self.wavelength_max) & \
            (omega <= 2 * np.pi / self.wavelength_min)
        with np.errstate(divide="ignore", invalid="ignore"):
            s = self._a[direction] / (self.spectrum_b + np.abs(omega)) ** 3
        return np.where(band, s, 0.0)


class TabulatedIrregularity(Irregularity):
    """Irregularity read from a CSV table, interpolated linearly.

    The file has one header line, then rows ``position [m], lateral [m], vertical [m]``
    with strictly increasing positions (blank lines are ignored).  Between rows the profile
    is linear and the slope is that of the segment (at a row, the segment after it); outside
    the table's range everything is zero (end the table on zeros to avoid a step).

    Parameters
    ----------
    path : str or path-like
        Path of the CSV file.  Any problem raises ParameterError naming
        ``irregularity.file``, the path and what is wrong.
    """

    def __init__(self, path):
        self.path = str(path)
        if not self.path:
            raise _fail("file", self.path, "is empty", "the path of a CSV file for "
                        "irregularity.kind 'csv'")
        try:
            table = read_table(self.path, 3, "position, lateral, vertical [m]")
        except TableError as err:
            raise _fail("file", self.path, str(err), "a CSV of rows position, lateral, "
                        "vertical [m] after a header line") from None
        self.position = table[:, 0]
        self.values = table[:, 1:].T  # (2, n): lateral, vertical [m]
        slopes = np.diff(self.values, axis=1) / np.diff(self.position)
        self.kind = IRR_TABLE
        self._table = np.ascontiguousarray(np.column_stack(
            [self.position, self.values.T, np.vstack([slopes.T, np.zeros((1, 2))])]))


def from_parameters(p: Mapping[str, Any]) -> Irregularity:
    """Build the irregularity described by the ``irregularity.*`` parameters.

    ``p`` maps parameter names to values (the model's parameters; other names are ignored,
    missing ``irregularity.*`` ones take their defaults).  Returns a NoIrregularity,
    LocalDefect, RandomIrregularity or TabulatedIrregularity according to
    ``irregularity.kind``; a value out of range or inconsistent with another raises a
    one-line ParameterError naming the parameter, its value and what is allowed.
    """
    v = {name[len("irregularity."):]: spec.check(p.get(name, spec.default))
         for name, spec in _SPECS.items()}

    def args(prefix):  # constructor arguments are the parameter names without the prefix
        return {k[len(prefix):]: value for k, value in v.items() if k.startswith(prefix)}

    if v["kind"] == "defect":
        return LocalDefect(**args("defect_"))
    if v["kind"] == "random":
        return RandomIrregularity(**args("random_"))
    if v["kind"] == "csv":
        return TabulatedIrregularity(v["file"])
    return NoIrregularity()
