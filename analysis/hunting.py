"""Hunting figures of a run and the one test of what a run did: limit cycle, decay or
derailment, and the one bisection on a defect amplitude between decay and growth.

The figures are those Mazilu 2009 reports for the Y32 bogie (Figs 7-12): the leading
wheelset's lateral amplitude and frequency once the motion has settled, how long each
flange contact lasts, the peak flange and guiding forces, the tread force drop during the
bi-contact, and whether the bogie derailed.

**Outcome of a run** (:func:`classify`; ``railcosim hopf``, the run summaries and
``validation/seed001.py`` all use it): ``"derails"`` if the bogie's derailment indicator
was set at any recorded time; else ``"cycle"`` if the leading wheelset's lateral amplitude
(half peak-to-peak) over the last ``window`` seconds is at least :data:`CYCLE_GROWTH`
= 0.98 times that over the window before, with ``window`` = :data:`CYCLE_WINDOW` = 1 s;
else ``"decays"``.  A settled flange cycle gives 1.00 and a growing motion more; 0.98 per
second is a decay time constant of 50 s, longer than any run, so a motion that still loses
2 % of its amplitude per second is a decay, however slow (near the fold of the cycle
branch a run from a large amplitude decays at about 0.9 per second).  1 s holds four to
five hunting periods at 4-5 Hz, enough for the peak-to-peak amplitude not to depend on
where the window starts.  A run with no motion at all (zero amplitude) decays.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from railcosim.master.recorder import Results

CYCLE_GROWTH = 0.98  #: [1] amplitude ratio of the last two windows that counts as a cycle
CYCLE_WINDOW = 1.0  #: [s] length of each of the two windows of :func:`classify`
OUTCOMES = ("cycle", "decays", "derails")  #: what :func:`classify` returns


def oscillation(time: np.ndarray, y: np.ndarray, window: float) -> dict:
    """Amplitude [half peak-to-peak, unit of y] and frequency [Hz] of ``y`` over the last
    ``window`` seconds, and the growth of the amplitude against the window before it."""
    if len(time) < 3 or time[-1] - time[0] < 2 * window:
        window = (time[-1] - time[0]) / 2
    last = time >= time[-1] - window
    prev = (time >= time[-1] - 2 * window) & ~last
    amp = 0.5 * float(np.ptp(y[last])) if last.any() else 0.0
    amp_prev = 0.5 * float(np.ptp(y[prev])) if prev.any() else 0.0
    yl = y[last] - np.mean(y[last]) if last.any() else y
    tl = time[last] if last.any() else time
    up = np.nonzero((yl[:-1] < 0) & (yl[1:] >= 0))[0]
    if len(up) >= 2:
        # linear interpolation of the upward zero crossings
        tc = tl[up] - yl[up] * (tl[up + 1] - tl[up]) / (yl[up + 1] - yl[up])
        freq = float((len(tc) - 1) / (tc[-1] - tc[0]))
    else:
        freq = 0.0
    return {"amplitude": amp, "frequency_Hz": freq,
            "growth": amp / amp_prev if amp_prev > 0 else float("inf")}


def envelope_rate(time: np.ndarray, y: np.ndarray, start: float = 0.0,
                  stop: float = np.inf) -> tuple[float, int]:
    """Exponential growth rate [1/s] of the peaks of |y| between ``start`` and ``stop`` [s]
    (least squares on ln|y| at the local maxima of |y|), comparable with the real part of
    the eigenvalue of the mode that dominates the motion; and the number of peaks used."""
    m = (time >= start) & (time <= stop)
    t, a = time[m], np.abs(y[m])
    k = np.nonzero((a[1:-1] > a[:-2]) & (a[1:-1] >= a[2:]) & (a[1:-1] > 0.0))[0] + 1
    if k.size < 3:
        return float("nan"), int(k.size)
    return float(np.polyfit(t[k], np.log(a[k]), 1)[0]), int(k.size)


def contact_episodes(time: np.ndarray, flag: np.ndarray) -> list[float]:
    """Durations [s] of the intervals where ``flag`` > 0.5 (complete ones only)."""
    on = flag > 0.5
    starts = np.nonzero(~on[:-1] & on[1:])[0] + 1
    ends = np.nonzero(on[:-1] & ~on[1:])[0] + 1
    durations = []
    for s in starts:
        later = ends[ends > s]
        if len(later):
            durations.append(float(time[later[0]] - time[s]))
    return durations


def classify(res: Results, component: str = "bogie", window: float = CYCLE_WINDOW) -> str:
    """What the run did (module docstring): ``"derails"``, ``"cycle"`` or ``"decays"``, from
    the recorded ``{component}.axle1.wheelset.lateral`` [m] and ``{component}.derailment``
    (if recorded) over the windows of ``window`` [s] (shorter runs: half the run each)."""
    name = f"{component}.derailment"
    if name in res and len(res.time) and bool(np.any(res[name] > 0.5)):
        return "derails"
    lateral = f"{component}.axle1.wheelset.lateral"
    if lateral not in res:
        raise KeyError(f"classify: the run did not record '{lateral}', the signal the outcome "
                       "is read from")
    if len(res.time) < 3:
        raise ValueError(f"classify: {len(res.time)} recorded samples, at least 3 needed")
    osc = oscillation(res.time, res[lateral], window)
    if osc["amplitude"] == 0.0:
        return "decays"
    return "cycle" if osc["growth"] >= CYCLE_GROWTH else "decays"


def grows(outcome: str) -> bool:
    """The motion does not die out: the outcome is a cycle or a derailment."""
    return outcome in ("cycle", "derails")


def defect_threshold(run: Callable[[float], dict], low: float, high: float,
                     tolerance: float) -> dict:
    """Bisection on a defect amplitude [m] between decay (at ``low``) and growth, a cycle
    or a derailment (at ``high``), to ``tolerance`` [m].

    ``run(amplitude)`` runs the case and returns a dict with at least ``"outcome"`` (one of
    :data:`OUTCOMES`, from :func:`classify`).  Both ends run first; if ``low`` grows or
    ``high`` does not, there is no threshold in the range and the answer says which
    (``note``).  Returns ``runs`` (amplitude -> what ``run`` returned, every run made, in
    increasing amplitude) and, with a threshold, ``threshold_low_m`` and ``threshold_high_m``
    (the bracket, ``high - low <= tolerance``) and ``above_outcome`` (the outcome at
    ``threshold_high_m``)."""
    if not 0.0 <= low < high:
        raise ValueError(f"defect_threshold: the range {low:g} ... {high:g} m must have "
                         "0 <= low < high")
    if not tolerance > 0.0:
        raise ValueError(f"defect_threshold: tolerance = {tolerance:g} m must be > 0")
    runs = {a: run(a) for a in (low, high)}
    if grows(runs[low]["outcome"]) or not grows(runs[high]["outcome"]):
        note = ("every defect in the range grows" if grows(runs[low]["outcome"]) else
                "no defect in the range grows")
        return {"runs": dict(sorted(runs.items())), "note": note}
    while high - low > tolerance:
        mid = 0.5 * (low + high)
        runs[mid] = run(mid)
        low, high = (low, mid) if grows(runs[mid]["outcome"]) else (mid, high)
    return {"runs": dict(sorted(runs.items())), "threshold_low_m": low,
            "threshold_high_m": high, "above_outcome": runs[high]["outcome"]}


def hunting_summary(res: Results, component: str = "bogie", window: float = 0.6) -> dict:
    """Hunting figures of the leading wheelset of ``component`` (empty if not recorded):
    amplitude, frequency and growth over windows of ``window`` [s], and the run's
    ``outcome`` by :func:`classify` (its own windows of :data:`CYCLE_WINDOW`)."""
    pre = f"{component}.axle1"
    if f"{pre}.wheelset.lateral" not in res:
        return {}
    t = res.time
    osc = oscillation(t, res[f"{pre}.wheelset.lateral"], window)
    out = {"leading_lateral_amplitude_m": osc["amplitude"],
           "leading_frequency_Hz": osc["frequency_Hz"],
           "amplitude_growth_last_window": osc["growth"],
           "window_s": window}
    if len(t) >= 3:
        out["outcome"] = classify(res, component)
    sides = [s for s in ("left", "right") if f"{pre}.{s}.guiding_force" in res]
    if sides:
        out["peak_guiding_force_N"] = max(float(np.max(res[f"{pre}.{s}.guiding_force"]))
                                          for s in sides)
    if all(f"{pre}.{s}.y_over_q" in res for s in sides) and sides:
        out["peak_y_over_q"] = max(float(np.max(res[f"{pre}.{s}.y_over_q"])) for s in sides)
    flange = [s for s in sides if f"{pre}.{s}.flange_normal_force" in res]
    if flange:
        out["peak_flange_normal_force_N"] = max(
            float(np.max(res[f"{pre}.{s}.flange_normal_force"])) for s in flange)
    durations = []
    drops = []
    contacts = 0
    for s in sides:
        if f"{pre}.{s}.flange_contact" in res:
            flag = res[f"{pre}.{s}.flange_contact"]
            durations += contact_episodes(t, flag)
            on = flag > 0.5
            contacts += int(on[0]) + int(np.count_nonzero(~on[:-1] & on[1:]))
            tread = f"{pre}.{s}.tread_normal_force"
            if tread in res and np.any(flag > 0.5):
                drops.append(float(np.min(res[tread][flag > 0.5])))
    out["flange_contacts"] = contacts
    out["mean_flange_contact_time_s"] = float(np.mean(durations)) if durations else 0.0
    if drops:
        out["min_tread_normal_force_in_flange_contact_N"] = min(drops)
    if f"{component}.derailment" in res:
        out["derailed"] = bool(np.any(res[f"{component}.derailment"] > 0.5))
    return out
