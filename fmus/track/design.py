"""Track design geometry: tangents, clothoid transitions and circular arcs with cant.

The design is a function of the track coordinate s [m] (arc length along the centre line,
the x of the track-following frame of ``docs/interfaces.md``).  It gives, at any s:

* the curvature kappa [1/m], positive when the track curves to the LEFT (+y), so an arc of
  signed radius R has kappa = 1/R;
* the cant angle phi [rad], positive when the LEFT rail is higher (a roll of the track
  about +x by the right-hand rule);
* their derivatives d kappa/ds [1/m2] and d phi/ds [rad/m] (times the speed, the rates);
* the gauge widening w [m] (a design value of this module only: the wheel-rail interface
  has no slot for it, so the track FMUs do not output it).

Rail positions stay in the track-following frame: the design geometry moves the frame,
not the rails in it, and the irregularity adds on top as before.

Two ways to give it (track parameters ``design.segments`` and ``design.file``):

``design.segments``
    ``"tangent 50; clothoid 60; arc 200 radius=1600 cant=0.1; clothoid 60; tangent 100"``:
    segments separated by ``;``, each a kind, its length [m] and ``key=value`` options,
    from s = 0 in order:

    ``tangent L [cant=H | cant_angle=A] [widening=W]``
        curvature 0, constant cant (0 unless given) and widening (0 unless given);
    ``arc L radius=R [cant=H | cant_angle=A] [widening=W]``
        circular curve, curvature 1/R (R signed: + curving left, ``|R| >= 1 m``), constant
        cant and widening (0 unless given);
    ``clothoid L [radius=R] [cant=H | cant_angle=A] [widening=W]``
        transition: curvature, cant and widening vary linearly from the end values of the
        previous segment (0 before the first) to the values of the next one; an option
        given on the clothoid sets its END value instead (needed where the next segment is
        another clothoid or there is none; ``radius=inf`` is a straight end), and must agree
        with the next segment's value if both are given.  Where there is no next tangent
        or arc, the end curvature and cant must be given (the widening then stays at its
        start value unless given).

    ``cant=H`` is the superelevation [m] of one rail over the other across the reference
    distance of 1.5 m (phi = asin(H / 1.5); H in [-0.3, 0.3] m, + left rail higher);
    ``cant_angle=A`` gives the angle [rad] directly (A in [-0.2, 0.2] rad).  ``widening`` is
    in [0, 0.05] m.  Segments are counted from 1 in error messages.

``design.file``
    a CSV table (one header line, then rows ``s [m], curvature [1/m], cant [rad]``, an
    optional fourth column gauge widening [m]) interpolated linearly, strictly increasing s.

Outside the design (s < 0, or beyond the last segment or row) the values at the nearer end
continue, with zero derivatives.  At a joint the derivatives are those of the segment that
starts there.  Empty ``design.segments`` and ``design.file``: straight, level track.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from ..common.model import Parameter, ParameterError
from ..common.tables import TableError, read_table
from .kernels import design_into

#: lateral distance across which the superelevation ``cant=H`` is measured [m]
CANT_REFERENCE = 1.5
CANT_HEIGHT_MAX = 0.3      # [m]
CANT_ANGLE_MAX = 0.2       # [rad]
WIDENING_MAX = 0.05        # [m]
RADIUS_MIN = 1.0           # [m]
LENGTH_MAX = 1e6           # [m]

KINDS = ("tangent", "clothoid", "arc")
_OPTIONS = {"tangent": ("cant", "cant_angle", "widening"),
            "arc": ("radius", "cant", "cant_angle", "widening"),
            "clothoid": ("radius", "cant", "cant_angle", "widening")}
#: the quantities of a design, in the order of the value arrays
QUANTITIES = ("curvature", "cant", "widening")


def design_parameters() -> tuple[Parameter, ...]:
    """The ``design.*`` parameters of a track model."""
    return (
        Parameter("design.segments", "", "1",
                  "Track design geometry from s = 0 as segments separated by ';': "
                  "'tangent L', 'clothoid L', 'arc L radius=R', lengths L [m], R [m] signed "
                  "(+: curving left); options cant=H superelevation [m] across 1.5 m (+: left "
                  "rail higher; or cant_angle=A [rad]) and widening=W gauge widening [m]; "
                  "clothoids ramp curvature, cant and widening linearly between their "
                  "neighbours. Example: 'tangent 50; clothoid 60; arc 200 radius=1600 "
                  "cant=0.1; clothoid 60; tangent 100'. Empty: straight, level track"),
        Parameter("design.file", "", "1",
                  "Path of a CSV table of the design geometry instead of design.segments: "
                  "header line, then rows s [m], curvature [1/m] (+: left), cant [rad] (+: "
                  "left rail higher)[, gauge widening [m]], interpolated linearly. Empty: "
                  "none"),
    )


class TrackDesign:
    """Piecewise-linear design quantities along s (see the module docstring).

    Parameters
    ----------
    start : array_like, shape (n,)
        Track position where each piece begins [m], increasing, pieces contiguous.
    length : array_like, shape (n,)
        Length of each piece [m], positive.
    value_start, value_end : array_like, shape (3, n)
        Curvature [1/m], cant [rad] and gauge widening [m] at the start and at the end of
        each piece; linear in between.
    """

    def __init__(self, start, length, value_start, value_end):
        self.start = np.asarray(start, dtype=float).reshape(-1)
        self.length = np.asarray(length, dtype=float).reshape(-1)
        self.value_start = np.asarray(value_start, dtype=float).reshape(3, -1)
        self.value_end = np.asarray(value_end, dtype=float).reshape(3, -1)
        if self.start.size:
            self._slope = (self.value_end - self.value_start) / self.length
            self.end = float(self.start[-1] + self.length[-1])
        else:
            self._slope = np.zeros((3, 0))
            self.end = 0.0
        #: the pieces packed for the compiled kernel ``kernels.design_into``: one row each,
        #: ``kernels.PIECE_COLUMNS``
        self.pieces = np.ascontiguousarray(np.column_stack(
            [self.start, self.length, self.value_start.T, self._slope.T]).reshape(-1, 8))

    @classmethod
    def straight(cls) -> "TrackDesign":
        """Straight, level track without widening: everything zero."""
        return cls(np.zeros(0), np.zeros(0), np.zeros((3, 0)), np.zeros((3, 0)))

    @property
    def is_straight(self) -> bool:
        return not self.start.size or not (np.any(self.value_start) or np.any(self.value_end))

    # -- evaluation ---------------------------------------------------------------------
    def _values(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Values and d/ds of the three quantities at ``s``, each of shape (3,) + s.shape."""
        s = np.asarray(s, dtype=float)
        flat = np.ascontiguousarray(s.reshape(-1))
        value, slope = np.empty((3, flat.size)), np.empty((3, flat.size))
        design_into(self.pieces, flat, value, slope)
        return value.reshape((3,) + s.shape), slope.reshape((3,) + s.shape)

    def evaluate(self, s) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Design geometry at track positions ``s`` [m] (any shape).

        Returns
        -------
        curvature, cant, curvature_slope, cant_slope : ndarray
            Arrays of the shape of ``s``: curvature [1/m] (+: curving left), cant angle
            [rad] (+: left rail higher), d curvature/ds [1/m2] and d cant/ds [rad/m].
            Multiplied by the speed [m/s], the slopes are the rates [1/(m s)], [rad/s].
        """
        value, slope = self._values(s)
        return value[0], value[1], slope[0], slope[1]

    def gauge_widening(self, s) -> tuple[np.ndarray, np.ndarray]:
        """Gauge widening [m] and its d/ds [1] at track positions ``s`` [m].

        A design value only: the wheel-rail interface has no slot for it.
        """
        value, slope = self._values(s)
        return value[2], slope[2]

    # -- construction -------------------------------------------------------------------
    @classmethod
    def from_segments(cls, text: str, parameter: str = "design.segments") -> "TrackDesign":
        """Parse the segment list of ``design.segments`` (see the module docstring).

        Any problem raises a one-line ParameterError naming ``parameter``, the segment
        (counted from 1) and its text, the offending value and what is allowed.
        """
        parts = [p.strip() for p in text.split(";")]
        if parts and not parts[-1]:
            parts.pop()  # a trailing ';' is harmless
        if not any(parts):
            return cls.straight()
        segs = [_parse_segment(part, number, parameter)
                for number, part in enumerate(parts, start=1)]
        n = len(segs)
        start = np.zeros(n)
        length = np.array([seg["length"] for seg in segs])
        start[1:] = np.cumsum(length)[:-1]
        v0 = np.zeros((3, n))
        v1 = np.zeros((3, n))
        # constant segments first, then the clothoids from their neighbours
        for k, seg in enumerate(segs):
            if seg["kind"] != "clothoid":
                v0[:, k] = v1[:, k] = [seg.get(q, 0.0) for q in QUANTITIES]
        for k, seg in enumerate(segs):
            if seg["kind"] != "clothoid":
                continue
            v0[:, k] = v1[:, k - 1] if k > 0 else 0.0  # filled in order: clothoid chains
            nxt = segs[k + 1] if k + 1 < n else None
            for j, q in enumerate(QUANTITIES):
                given = seg.get(q)
                if nxt is not None and nxt["kind"] != "clothoid":
                    target = nxt.get(q, 0.0)
                    if given is not None and not math.isclose(given, target, rel_tol=1e-9,
                                                               abs_tol=1e-12):
                        raise _fail(parameter, seg, f"its end {_describe(q, given)} differs "
                                    f"from the {_describe(q, target)} of segment "
                                    f"{seg['number'] + 1} ({nxt['text']!r})",
                                    "leave the option out (the clothoid takes the next "
                                    "segment's value) or give the same value")
                    v1[j, k] = target
                elif given is not None:
                    v1[j, k] = given
                elif q == "widening":  # secondary: without a target it stays as it starts
                    v1[j, k] = v0[j, k]
                else:
                    where = ("it is the last segment" if nxt is None else
                             f"the next segment {seg['number'] + 1} is a clothoid too")
                    raise _fail(parameter, seg, f"cannot interpolate its {q}: {where}",
                                f"a clothoid between two tangents or arcs, or its end "
                                f"value given as {_OPTION_OF[q]}=")
        return cls(start, length, v0, v1)

    @classmethod
    def from_table(cls, path: str, parameter: str = "design.file") -> "TrackDesign":
        """Read a CSV table ``s, curvature, cant[, widening]`` (see the module docstring)."""
        try:
            table = read_table(path, (3, 4), "s [m], curvature [1/m], cant [rad][, gauge "
                                             "widening [m]]")
        except TableError as err:
            raise ParameterError(f"parameter '{parameter}' = {path!r} {err}; allowed: a CSV "
                                 "of rows s [m], curvature [1/m], cant [rad][, gauge "
                                 "widening [m]] after a header line") from None
        values = np.zeros((3, table.shape[0]))
        values[:table.shape[1] - 1] = table[:, 1:].T
        limits = {1: (-1.0 / RADIUS_MIN, 1.0 / RADIUS_MIN, "1/m"),
                  2: (-CANT_ANGLE_MAX, CANT_ANGLE_MAX, "rad"),
                  3: (0.0, WIDENING_MAX, "m")}
        for col in range(1, table.shape[1]):
            lo, hi, unit = limits[col]
            bad = np.flatnonzero((table[:, col] < lo) | (table[:, col] > hi))
            if bad.size:
                q = QUANTITIES[col - 1]
                raise ParameterError(
                    f"parameter '{parameter}' = {path!r}: data row {bad[0] + 1} has {q} "
                    f"{float(table[bad[0], col])!r} {unit}; allowed: [{lo:g}, {hi:g}] {unit}")
        s = table[:, 0]
        return cls(s[:-1], np.diff(s), values[:, :-1], values[:, 1:])


_OPTION_OF = {"curvature": "radius", "cant": "cant", "widening": "widening"}


def _describe(quantity: str, value: float) -> str:
    if quantity == "curvature":
        return f"curvature {value!r} 1/m" + (f" (radius {1.0 / value:g} m)" if value else "")
    if quantity == "cant":
        return f"cant angle {value!r} rad"
    return f"gauge widening {value!r} m"


def _fail(parameter: str, seg: Mapping[str, Any], problem: str, allowed: str) -> ParameterError:
    return ParameterError(f"parameter '{parameter}', segment {seg['number']} "
                          f"{seg['text']!r}: {problem}; allowed: {allowed}")


def _parse_segment(text: str, number: int, parameter: str) -> dict[str, Any]:
    """One segment as a dict: kind, length, number, text and the quantities it gives."""
    seg: dict[str, Any] = {"number": number, "text": text}
    words = text.split()
    if not words:
        raise _fail(parameter, seg, "is empty", "'tangent L', 'clothoid L' or 'arc L "
                    "radius=R' with options, separated by ';'")
    kind = words[0].lower()
    if kind not in KINDS:
        raise _fail(parameter, seg, f"kind {words[0]!r} is unknown", "one of "
                    + ", ".join(repr(k) for k in KINDS))
    seg["kind"] = kind
    if len(words) < 2 or "=" in words[1]:
        raise _fail(parameter, seg, "has no length", f"'{kind} L' with the length L in "
                    f"(0, {LENGTH_MAX:g}] m")
    seg["length"] = _number(parameter, seg, "length", words[1], 0.0, LENGTH_MAX, "m",
                            low_open=True)
    options: dict[str, str] = {}
    for word in words[2:]:
        key, sep, value = word.partition("=")
        key = key.lower()
        if not sep or key not in _OPTIONS[kind]:
            raise _fail(parameter, seg, f"option {word!r} is not understood",
                        f"options of {kind}: " + ", ".join(f"{o}=..." for o in _OPTIONS[kind]))
        if key in options:
            raise _fail(parameter, seg, f"option {key!r} is given twice", "each option once")
        options[key] = value
    if "cant" in options and "cant_angle" in options:
        raise _fail(parameter, seg, "gives both cant= and cant_angle=",
                    "one of them: cant=H [m] or cant_angle=A [rad]")
    if "radius" in options:
        radius = _number(parameter, seg, "radius", options["radius"], -math.inf, math.inf,
                         "m")
        if abs(radius) < RADIUS_MIN:
            raise _fail(parameter, seg, f"radius = {radius!r} m is not allowed",
                        f"|radius| >= {RADIUS_MIN:g} m, signed (+: curving left), or inf "
                        "for a straight clothoid end")
        seg["curvature"] = 0.0 if math.isinf(radius) else 1.0 / radius
        if kind == "arc" and seg["curvature"] == 0.0:
            raise _fail(parameter, seg, f"radius = {radius!r} m is not allowed for an arc",
                        f"a finite |radius| >= {RADIUS_MIN:g} m (use a tangent for straight "
                        "track)")
    elif kind == "arc":
        raise _fail(parameter, seg, "has no radius", f"'arc L radius=R', |R| >= "
                    f"{RADIUS_MIN:g} m signed (+: curving left)")
    if "cant" in options:
        height = _number(parameter, seg, "cant", options["cant"], -CANT_HEIGHT_MAX,
                         CANT_HEIGHT_MAX, "m (superelevation across 1.5 m)")
        seg["cant"] = math.asin(height / CANT_REFERENCE)
    if "cant_angle" in options:
        seg["cant"] = _number(parameter, seg, "cant_angle", options["cant_angle"],
                              -CANT_ANGLE_MAX, CANT_ANGLE_MAX, "rad")
    if "widening" in options:
        seg["widening"] = _number(parameter, seg, "widening", options["widening"], 0.0,
                                  WIDENING_MAX, "m")
    return seg


def _number(parameter, seg, name, text, low, high, unit, low_open=False) -> float:
    """``text`` as a float in [low, high] (or (low, high]), else ParameterError."""
    span = f"{'(' if low_open else '['}{low:g}, {high:g}] {unit}"
    try:
        value = float(text)
    except ValueError:
        raise _fail(parameter, seg, f"{name} = {text!r} is not a number",
                    span) from None
    if math.isnan(value) or value > high or value < low or (low_open and value <= low) \
            or (math.isinf(value) and name != "radius"):
        raise _fail(parameter, seg, f"{name} = {value!r} is outside the allowed range", span)
    return value


def from_parameters(p: Mapping[str, Any]) -> TrackDesign:
    """The design given by the ``design.*`` parameters (missing ones: empty, straight)."""
    segments = str(p.get("design.segments", "") or "")
    path = str(p.get("design.file", "") or "")
    if segments.strip() and path:
        raise ParameterError(f"parameter 'design.file' = {path!r} is given together with "
                             f"'design.segments' = {segments!r}; allowed: one of them (the "
                             "other empty)")
    if path:
        return TrackDesign.from_table(path)
    return TrackDesign.from_segments(segments)
