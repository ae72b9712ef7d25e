"""Running-safety and track-loading criteria: the one home of each, for the models (the bogie
FMU's derailment indicator) and for the analysis (run summaries, curving, validation).

Plain numpy and math, no FMI: the models import it (the build bundles ``fmus/common`` into
every FMU), and so does ``railcosim.analysis``.  All quantities SI.  The online mean's
arithmetic is compiled kernels (``common.kernels``: :func:`sliding_update`,
:func:`window_mean`, :func:`sliding_mean_with`), which the bogie's outputs kernel calls
too; interpreted they are the same functions.

* :func:`nadal_limit`: the flange-climb limit of Y/Q (Nadal 1908).
* :func:`prudhomme_limit`: the lateral force an axle may put on a ballasted track
  (Prud'homme 1967; EN 14363's (Sigma Y2m)lim).
* The 2 m mean: :data:`MEAN_LENGTH` and EN 14363's trailing sliding mean over the last
  ``MEAN_LENGTH`` of track distance (Y/Q and Sigma Y "over 2 m"), one arithmetic in two
  forms: :class:`SlidingMean`, fed sample by sample as a run advances (the bogie FMU's
  ``y_over_q_mean`` and its derailment indicator), and :func:`sliding_mean`, over a whole
  record afterwards (the run summaries, the track-loading report).  Both give the same
  numbers for the same samples.
"""

from __future__ import annotations

import numpy as np

from .kernels import kernel

#: [m] length of track over which EN 14363 averages Y/Q and Sigma Y ("2 m mean")
MEAN_LENGTH = 2.0
#: [N] constant term of Prud'homme's limit (10 kN)
PRUDHOMME_CONSTANT = 10.0e3
#: [1] Prud'homme's alpha for locomotives and passenger vehicles (EN 14363)
PRUDHOMME_ALPHA = 1.0
#: [1] EN 14363's alpha for freight wagons
PRUDHOMME_ALPHA_FREIGHT = 0.85


def nadal_limit(flange_angle, mu):
    """Nadal's limit of the wheel's Y/Q, (tan d - mu) / (1 + mu tan d) [1] (Nadal 1908,
    the equilibrium of a wheel climbing on its flange, friction against the climb).

    Parameters
    ----------
    flange_angle : array_like
        Flange contact angle d [rad].
    mu : array_like
        Friction coefficient at the flange [1].
    """
    t = np.tan(flange_angle)
    return (t - mu) / (1.0 + mu * t)


def prudhomme_limit(axle_load, alpha=PRUDHOMME_ALPHA):
    """Prud'homme's limit of an axle's lateral force on the track [N]:
    (Sigma Y)lim = alpha (10 kN + 2 Q0 / 3), 2 Q0 the axle load.

    Prud'homme 1967 (SNCF tests on ballasted track): above it, repeated lateral forces shift
    the track panel in the ballast.  EN 14363 takes it for the 2 m mean of Sigma Y with
    alpha = 1 for locomotives and passenger vehicles and alpha = 0.85
    (:data:`PRUDHOMME_ALPHA_FREIGHT`) for freight wagons.

    Parameters
    ----------
    axle_load : array_like
        2 Q0, the vertical load of the axle on the track [N] (twice the wheel load Q0).
    alpha : array_like
        The vehicle's factor [1] (see above).
    """
    return alpha * (PRUDHOMME_CONSTANT + np.asarray(axle_load, dtype=float) / 3.0)


def _area_increments(s_prev, v_prev, s, v):
    """Trapezoidal areas [unit of v . m] between consecutive samples (s_prev, v_prev) and
    (s, v): 0.5 (v_prev + v) (s - s_prev), per signal."""
    return 0.5 * (v_prev + v) * (s - s_prev)


def _window_means(s_samples, a_samples, v_samples, s_now, a_now, v_now, s_first, length):
    """The trailing means at the points ``s_now`` [m] (1-D) of the signals ``v_samples`` whose
    cumulative trapezoidal areas are ``a_samples`` (first axis: the samples at the
    non-decreasing distances ``s_samples``, which include every point of ``s_now``):
    (A(s) - A(s0)) / (s - s0) with s0 = max(s - length, s_first), A(s0) the exact integral of
    the signal taken linear between the two samples that bracket s0 (the trapezoidal rule's
    signal); the value ``v_now`` itself where no distance lies behind (s0 = s).

    The one arithmetic of :class:`SlidingMean` and :func:`sliding_mean`: the start reads
    only the two samples bracketing s0, so a buffer that keeps the last sample at or before
    s0 gives the result of the whole record to the bit.
    """
    start = np.maximum(s_now - length, s_first)
    j = np.clip(np.searchsorted(s_samples, start, side="right") - 1, 0,
                max(len(s_samples) - 2, 0))
    if len(s_samples) > 1:
        s0, s1 = s_samples[j], s_samples[j + 1]
        gap = s1 - s0
        w = np.where(gap > 0.0, (start - s0) / np.where(gap > 0.0, gap, 1.0), 0.0)
        a0, v0 = a_samples[j], v_samples[j]
        shape = w.shape + (1,) * (a0.ndim - 1)
        w, d = w.reshape(shape), (start - s0).reshape(shape)
        # integral from s0 to the start of the linear signal v0 + w (v1 - v0)
        a_start = a0 + d * (v0 + 0.5 * w * (v_samples[j + 1] - v0))
    else:
        a_start = a_samples[j]
    span = s_now - start
    span = span.reshape(span.shape + (1,) * (a_now.ndim - span.ndim))
    ok = span > 0.0
    return np.where(ok, (a_now - a_start) / np.where(ok, span, 1.0), v_now)


def _check_length(length, who):
    if not length >= 0.0 or not np.isfinite(length):
        raise ValueError(f"{who}: length = {length:g} m must be finite and >= 0")
    return float(length)


@kernel
def sliding_appended(s, a, v, s_first, distance, values):
    """The buffer (s (n,), a (n, m), v (n, m), s_first) of :class:`SlidingMean` with the
    sample (``distance`` [m], ``values`` (m,)) added, as new arrays (the buffer's are not
    written): the first sample starts the area at zero and sets s_first; a sample at the
    newest distance (standstill) replaces the newest values and adds no area; a later one
    adds the trapezoid 0.5 (v_newest + values) (distance - s_newest) (``_area_increments``).
    The distance must not be behind the newest (the caller checks)."""
    n, m = a.shape
    if n == 0:
        s2 = np.empty(1)
        s2[0] = distance
        v2 = np.empty((1, m))
        for k in range(m):
            v2[0, k] = values[k]
        return s2, np.zeros((1, m)), v2, distance
    last = s[n - 1]
    if distance == last:                       # standstill: no area, the value replaced
        v2 = v.copy()
        for k in range(m):
            v2[n - 1, k] = values[k]
        return s, a, v2, s_first
    s2 = np.empty(n + 1)
    a2 = np.empty((n + 1, m))
    v2 = np.empty((n + 1, m))
    s2[:n] = s
    a2[:n] = a
    v2[:n] = v
    s2[n] = distance
    for k in range(m):
        a2[n, k] = a[n - 1, k] + 0.5 * (v[n - 1, k] + values[k]) * (distance - last)
        v2[n, k] = values[k]
    return s2, a2, v2, s_first


@kernel
def window_mean(s, a, v, s_first, length, out):
    """The trailing mean over ``length`` [m] at the newest sample of the (non-empty) buffer
    (s, a, v, s_first) into ``out`` (m,): ``_window_means`` at one point written out with
    scalars (the same operations in the same order, so the same bits)."""
    n, m = a.shape
    s_now = s[n - 1]
    start = max(s_now - length, s_first)
    span = s_now - start
    if length == 0.0 or not span > 0.0:
        for k in range(m):
            out[k] = v[n - 1, k]
        return
    # the last sample at or before the start (searchsorted right, minus one), within
    # 0 ... n - 2
    j = 0
    while j < n - 2 and s[j + 1] <= start:
        j += 1
    if n > 1:
        s0 = s[j]
        gap = s[j + 1] - s0
        w = (start - s0) / gap if gap > 0.0 else 0.0
        for k in range(m):
            v0 = v[j, k]
            a_start = a[j, k] + (start - s0) * (v0 + 0.5 * w * (v[j + 1, k] - v0))
            out[k] = (a[n - 1, k] - a_start) / span
    else:
        for k in range(m):
            out[k] = (a[n - 1, k] - a[j, k]) / span


@kernel
def sliding_mean_with(s, a, v, s_first, length, distance, values, out):
    """The mean at the sample (``distance`` [m], ``values``) added to the buffer (s, a, v,
    s_first), into ``out``, the buffer unchanged (:meth:`SlidingMean.mean_with`)."""
    s2, a2, v2, first = sliding_appended(s, a, v, s_first, distance, values)
    window_mean(s2, a2, v2, first, length, out)


@kernel
def sliding_update(s, a, v, s_first, length, distance, values):
    """The buffer (s, a, v, s_first) after adding the sample and dropping the samples no
    window reaches any more: it keeps the last one at or before the newest distance minus
    ``length`` (for the interpolation at the window's start) and those after it."""
    s2, a2, v2, first = sliding_appended(s, a, v, s_first, distance, values)
    n = s2.shape[0]
    edge = s2[n - 1] - length
    keep = 0
    while keep < n - 1 and s2[keep + 1] <= edge:
        keep += 1
    return s2[keep:], a2[keep:], v2[keep:], first


class SlidingMean:
    """EN 14363's trailing sliding mean over ``length`` [m] of track of ``n_signals`` signals,
    fed as a run advances: :meth:`update` with the distance run [m] and the signals after each
    accepted step, :meth:`mean` the mean over the last ``length`` at the newest sample.

    The mean is the trapezoidal integral of the signals over the distance (the signal linear
    between samples, also where the window starts between two), from
    max(s - length, s_first) to s, divided by that distance: over the first ``length`` of the
    run it is the mean over the distance run so far; where no distance has been run yet
    (standstill from the start) it is the newest value itself; ``length`` 0 gives the newest
    values (instantaneous).  A plateau lasting exactly ``length`` reads 100 % of its height
    at its end.

    Memory stays bounded however long the run: a buffer of (distance, cumulative area,
    values) samples keeps those in the window plus the last one at or before its start (for the
    interpolation there); a sample at the same distance as the newest (standstill) replaces
    its value instead of adding a sample.  :func:`sliding_mean` is the same arithmetic over
    a whole record (``_window_means``).

    The arithmetic is the compiled kernels :func:`sliding_update` and :func:`window_mean`
    (issue 13: the bogie FMU updates its mean after every step and saves it with every FMU
    state).  The buffer's arrays are never written in place: every update makes new ones, so
    :meth:`get_state` hands them out and :meth:`set_state` takes them without copying (a
    saved state is never changed by the mean that saved it; whoever holds one must not
    write into its arrays either).  :attr:`buffer` is (s, a, v, s_first), for a kernel that
    evaluates the mean itself (the bogie's outputs).

    Parameters
    ----------
    length : float
        Averaging length [m], >= 0 (EN 14363: :data:`MEAN_LENGTH` = 2 m).
    n_signals : int
        Number of signals averaged together (e.g. one Y/Q per wheel).
    """

    def __init__(self, length: float = MEAN_LENGTH, n_signals: int = 1):
        self.length = _check_length(length, "SlidingMean")
        self.n_signals = int(n_signals)
        #: (distances of the samples kept [m] (n,), cumulative areas at them (n, m), the
        #: values at them (n, m), distance of the first sample [m])
        self.buffer = (np.zeros(0), np.zeros((0, self.n_signals)),
                       np.zeros((0, self.n_signals)), 0.0)

    def __len__(self) -> int:
        """Number of samples kept in the buffer."""
        return len(self.buffer[0])

    def _values(self, values) -> np.ndarray:
        v = np.asarray(values, dtype=float)
        if v.shape != (self.n_signals,) or not v.flags.c_contiguous:
            v = np.ascontiguousarray(v.reshape(self.n_signals))
        return v

    def update(self, distance: float, values) -> None:
        """Add the sample of the signals ``values`` at the distance run ``distance`` [m]
        (non-decreasing; ValueError otherwise) and drop the samples no window reaches now."""
        s, a, v, s_first = self.buffer
        distance = self._checked(distance)
        self.buffer = sliding_update(s, a, v, s_first, self.length, distance,
                                     self._values(values))

    def _checked(self, distance: float) -> float:
        """``distance`` [m] as a float; ValueError if it is behind the newest sample's."""
        s = self.buffer[0]
        distance = float(distance)
        if len(s) and distance < s[-1]:
            raise ValueError(f"SlidingMean: distance = {distance!r} m is behind the last "
                             f"sample's {float(s[-1])!r} m; the distance run must be "
                             "non-decreasing")
        return distance

    def mean(self) -> np.ndarray:
        """The sliding mean of each signal at the newest sample (zeros before any)."""
        out = np.zeros(self.n_signals)
        if len(self.buffer[0]):
            window_mean(*self.buffer, self.length, out)
        return out

    def mean_with(self, distance: float, values) -> np.ndarray:
        """The sliding mean that :meth:`update` with this sample, then :meth:`mean`, would
        give (to the bit), leaving the buffer as it is: the mean at a point not yet
        accepted (an FMU's outputs between steps)."""
        s, a, v, s_first = self.buffer
        distance = self._checked(distance)
        out = np.empty(self.n_signals)
        sliding_mean_with(s, a, v, s_first, self.length, distance, self._values(values), out)
        return out

    @property
    def distance(self) -> float:
        """Distance [m] of the newest sample (0 before any)."""
        s = self.buffer[0]
        return float(s[-1]) if len(s) else 0.0

    def get_state(self) -> dict:
        """The buffer as plain arrays, ``s``, ``a``, ``v`` and the float ``s_first``
        (shared, not copied: never written in place, class docstring); ``set_state``
        restores it exactly."""
        s, a, v, s_first = self.buffer
        return {"s": s, "a": a, "v": v, "s_first": s_first}

    def set_state(self, state: dict) -> None:
        """Restore a buffer saved by :meth:`get_state` (its arrays taken as they are when
        they are float arrays of the buffer's shapes, else converted)."""
        s, a, v = state["s"], state["a"], state["v"]
        m = self.n_signals
        try:      # get_state's arrays (also through pickle): taken as they are
            fast = (s.dtype.char == a.dtype.char == v.dtype.char == "d"
                    and a.shape == v.shape == (s.shape[0], m) and s.ndim == 1
                    and s.flags.c_contiguous and a.flags.c_contiguous
                    and v.flags.c_contiguous)
        except AttributeError:
            fast = False
        if not fast:
            s = np.array(s, dtype=float).reshape(-1)
            a = np.array(a, dtype=float).reshape(-1, m)
            v = np.array(v, dtype=float).reshape(-1, m)
        self.buffer = (s, a, v, float(state["s_first"]))


def sliding_mean(distance, values, length=MEAN_LENGTH):
    """The mean of ``values`` over the trailing ``length`` [m] of track at each sample
    (trapezoidal in the distance): EN 14363's sliding mean, e.g. the "2 m mean" of Y/Q, over
    a whole record; the arithmetic of :class:`SlidingMean` (the same numbers for the same
    samples).

    Over the first ``length`` of the record the mean is over the distance run so far; where
    the record has not moved yet (no distance) it is the value itself.

    Parameters
    ----------
    distance : array_like
        Track distance [m] run at each sample, non-decreasing (e.g. the integral of the
        speed over time).
    values : array_like
        The signal at the same samples (any unit; the mean has it too), shape (n,) or
        (n, m) for m signals.
    length : float
        Averaging length [m], >= 0; 0 gives the values themselves.
    """
    s = np.asarray(distance, dtype=float)
    v = np.asarray(values, dtype=float)
    if s.ndim != 1 or v.ndim not in (1, 2) or v.shape[0] != s.shape[0]:
        raise ValueError(f"sliding_mean: distance {s.shape} must be one-dimensional and values "
                         f"{v.shape} of the same length (one column per signal)")
    length = _check_length(length, "sliding_mean")
    if np.any(np.diff(s) < 0.0):
        raise ValueError("sliding_mean: distance must be non-decreasing")
    if len(s) < 2 or length == 0.0:
        return v.copy()
    col = s if v.ndim == 1 else s[:, None]          # distances against the values' rows
    area = np.concatenate((np.zeros((1,) + v.shape[1:]),
                           np.cumsum(_area_increments(col[:-1], v[:-1], col[1:], v[1:]), axis=0)))
    return _window_means(s, area, v, s, area, v, s[0], length)
