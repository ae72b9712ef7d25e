"""Messouci validation report from Messouci's own linear model as the paper writes it
(``railcosim.analysis.papers.messouci``, its readings ``READINGS``): writes ``docs/messouci.md``,
its plots ``docs/messouci/*.png`` with a CSV beside each, and
``docs/messouci/messouci_summary.json`` (the key figures, for tests to read).

    nice python validation/messouci_report.py [--out docs]    # about 1.6 min CPU, one core
    nice python validation/messouci_report.py --assembled     # + our FMU models (slow)

``--assembled`` adds validation/messouci_vehicle.py's section "Our FMU models beside the
paper's equations" (the same data through our assembled FMU models, and two co-simulated
points) and keeps its results in results/messouci_assembled.json, from which a later run
without the flag writes that section again.

Every figure and statement of Messouci's sections 5-6 that the extracted text gives is
computed on the full vehicle (25 coordinates), with the half vehicle the paper computed
with (reading R20) beside it where it matters.  The figures' curves are not in the
extracted text: only the numbers and trends the text states are compared.

Each figure has a function returning its rows (a list of dicts, SI units).  Each takes an
optional ``assembled`` callable, unused for now: the place for a second column "assembled
model (our FMU models)", ``assembled(vehicle: MessouciVehicle, speeds) -> CriticalSpeeds``
with the same meaning as ``messouci.critical_speeds``.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Callable

import numpy as np
from scipy import optimize

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from railcosim.analysis.papers import messouci as ms  # noqa: E402

P = ms.MESSOUCI_VEHICLE
#: Speed grid of every critical-speed search [m/s]; each bracket refined by Brent's method
#: to XTOL relative.  400 m/s: beyond the paper's range (500 km/h "only indicative", sec. 6).
SPEEDS = np.geomspace(0.01, 400.0, 80)
XTOL = 1e-4
#: C_phi grid of the maps [N m s/rad]: 1e1..1e8, 6 points per decade.
C_PHI = np.logspace(1.0, 8.0, 43)
CONICITIES = (0.1, 0.2, 0.3)      #: Figs 4-5's three gamma_e (reading R17)
FIG2_CONICITIES = np.linspace(0.1, 0.3, 9)
FIG4_KX, FIG5_KX = 5.0e6, ms.FIG5_KX   #: [N/m] per axle box
K0 = P.antiyaw_stiffness           #: 3.6 MN/m, the table's K0_bar
MODELS = ("full", "half")
BAND = 0.15                        #: issue 14: each coordinate of the common point within 15 %
Assembled = Callable[[ms.MessouciVehicle, np.ndarray], ms.CriticalSpeeds] | None


def crit(p: ms.MessouciVehicle, model: str = "full", speeds=SPEEDS) -> ms.CriticalSpeeds:
    return ms.critical_speeds(p, speeds, xtol=XTOL, model=model)


def fnum(v, fmt="{:.3g}"):
    """A speed for the tables: nan = stable at the grid's lowest speed, inf = stable to its
    highest (``messouci_vehicle.speed_text`` on this report's grid)."""
    from messouci_vehicle import speed_text   # validation/ is on sys.path (this folder)

    return speed_text(v, SPEEDS[0], SPEEDS[-1], fmt)


def jnum(v):
    """JSON-safe number: nan and inf as strings."""
    if isinstance(v, (float, np.floating)) and not math.isfinite(v):
        return str(float(v))
    return float(v) if isinstance(v, (float, np.floating, int)) else v


def pct(ours: float, paper: float) -> float:
    return 100.0 * (ours / paper - 1.0)


def speeds_row(r: ms.CriticalSpeeds) -> dict:
    kinds = {c.becomes: c.kind for c in r.crossings}
    return {"first": r.first, "second": r.second, "stable_at_start": r.stable_at_start,
            "crossings": len(r.crossings),
            "second_frequency": next((c.frequency for c in r.crossings
                                      if c.becomes == "unstable" and c.speed == r.second),
                                     math.nan),
            "kinds": kinds}


# ------------------------------------------------------------------------------ Fig. 2 and 6
def fig2(conicities=FIG2_CONICITIES, antiyaw=(0.0, K0), kx=FIG4_KX, models=MODELS,
         assembled: Assembled = None) -> list[dict]:
    """Fig. 2 (and Fig. 6, its two K0_bar): V_c against gamma_e at C_phi = 0.5 MN m s/rad."""
    rows = []
    for k0 in antiyaw:
        for model in models:
            for ge in conicities:
                p = replace(P, conicity=float(ge), c_phi=0.5e6, antiyaw_stiffness=k0,
                            primary_kx=kx)
                rows.append({"antiyaw_stiffness": k0, "primary_kx": kx, "model": model,
                             "conicity": float(ge), **speeds_row(crit(p, model))})
    return rows


# ------------------------------------------------------------------------------ Fig. 3
FIG3_C_PHI1 = (1e3, 1e4, 1e5, 0.5e6)   #: the two values are not printed: four here


def fig3(c_phi1=FIG3_C_PHI1, conicities=FIG2_CONICITIES, antiyaw=(0.0, K0), models=MODELS,
         assembled: Assembled = None) -> list[dict]:
    """Fig. 3: C_phi1 on the leading wheelsets, C_phi2 = 0 on the trailing ones."""
    rows = []
    for k0 in antiyaw:
        for model in models:
            for c1 in c_phi1:
                for ge in conicities:
                    p = replace(P, conicity=float(ge), c_phi=c1, c_phi_trailing=0.0,
                                antiyaw_stiffness=k0)
                    rows.append({"antiyaw_stiffness": k0, "model": model, "c_phi1": c1,
                                 "conicity": float(ge), **speeds_row(crit(p, model))})
    return rows


# ------------------------------------------------------------------------------ Figs 4-5, 7-10
def stability_map(base: ms.MessouciVehicle, conicities=CONICITIES, c_phi=C_PHI,
                  model: str = "full", assembled: Assembled = None) -> dict:
    """First and second critical speeds over C_phi (all wheelsets alike) per gamma_e."""
    out = {}
    for ge in conicities:
        m = ms.stability_map(replace(base, conicity=float(ge)), "c_phi", c_phi, SPEEDS,
                             model=model)
        out[float(ge)] = {"c_phi": m.values, "first": m.first, "second": m.second,
                          "stable_range": np.array([stable_range(r) for r in m.results])}
    return out


def stable_range(r: ms.CriticalSpeeds) -> bool:
    """A stable speed range exists on the grid."""
    return bool(r.stable_at_start or (r.first == r.first and r.second > r.first))


def second_at(base: ms.MessouciVehicle, ge: float, c_phi: float, model: str) -> float:
    return crit(replace(base, conicity=ge, c_phi=c_phi), model).second


def branch_crossings(base: ms.MessouciVehicle, m: dict, model: str = "full") -> list[dict]:
    """Every crossing of two gamma_e's second branches over C_phi (sign change on the map's
    grid, refined by Brent's method on log10 C_phi to 1e-3, i.e. 0.23 % in C_phi)."""
    out = []
    ges = list(m)
    for a in range(len(ges)):
        for b in range(a + 1, len(ges)):
            ga, gb = ges[a], ges[b]
            with np.errstate(invalid="ignore"):     # inf - inf: both stable to 400 m/s
                diff = m[ga]["second"] - m[gb]["second"]
            c = m[ga]["c_phi"]
            for n in range(len(c) - 1):
                d0, d1 = diff[n], diff[n + 1]
                if not (np.isfinite(d0) and np.isfinite(d1)) or (d0 < 0) == (d1 < 0):
                    continue
                def f(x, ga=ga, gb=gb):
                    return (second_at(base, ga, 10 ** x, model)
                            - second_at(base, gb, 10 ** x, model))
                x = optimize.brentq(f, math.log10(c[n]), math.log10(c[n + 1]), xtol=1e-3)
                v = 0.5 * (second_at(base, ga, 10 ** x, model)
                           + second_at(base, gb, 10 ** x, model))
                out.append({"pair": (ga, gb), "c_phi": 10 ** x, "speed": v,
                            "c_phi_pct": pct(10 ** x, ms.PAPER_COMMON_POINT[0]),
                            "speed_pct": pct(v, ms.PAPER_COMMON_POINT[1])})
    return out


def ordering(values: np.ndarray) -> str:
    """How the second critical speed goes with gamma_e 0.1 -> 0.3."""
    if not np.all(np.isfinite(values)):
        return "n/a"
    d = np.diff(values)
    return "falls" if np.all(d < 0) else "rises" if np.all(d > 0) else "mixed"


def orderings(m: dict) -> list[tuple[float, str]]:
    second = np.array([m[g]["second"] for g in m])
    return [(float(c), ordering(second[:, n])) for n, c in enumerate(next(iter(m.values()))
                                                                      ["c_phi"])]


def order_ranges(m: dict) -> list[tuple[float, float, str]]:
    """Runs of the same ordering over the C_phi grid: (from, to, ordering)."""
    runs = []
    for c, o in orderings(m):
        if runs and runs[-1][2] == o:
            runs[-1][1] = c
        else:
            runs.append([c, c, o])
    return [tuple(r) for r in runs]


def closing_c_phi(m: dict) -> dict:
    """Per gamma_e, the largest C_phi of the grid without a stable speed range (the two
    branches have met below it), nan if a stable range exists everywhere."""
    out = {}
    for ge, row in m.items():
        none = row["c_phi"][~row["stable_range"]]
        out[ge] = float(none.max()) if none.size else math.nan
    return out


def stable_area(m: dict) -> dict:
    """Per gamma_e, the stable area of the map in decades of C_phi times m/s (the speed
    range clipped to the grid)."""
    out = {}
    for ge, row in m.items():
        lo = np.where(np.isnan(row["first"]), SPEEDS[0], row["first"])
        hi = np.minimum(row["second"], SPEEDS[-1])
        width = np.where(row["stable_range"], np.maximum(hi - lo, 0.0), 0.0)
        out[ge] = float(np.trapezoid(width, np.log10(row["c_phi"])))
    return out


def first_at(base: ms.MessouciVehicle, c_phis, model="full") -> dict:
    return {float(ge): [crit(replace(base, conicity=ge, c_phi=c), model).first
                        for c in c_phis] for ge in CONICITIES}


# ------------------------------------------------------------------------------ free wheels
def free_wheels(assembled: Assembled = None) -> dict:
    """C_phi = 0 without and with the anti-yaw restraint (sections 5.1 and 5.2.1), and the
    measured reason when the second is unstable: the terms that decide it."""
    out = {}
    cases = {"no_antiyaw": replace(P, c_phi=0.0, antiyaw_stiffness=0.0),
             "antiyaw_kx10": replace(P, c_phi=0.0, primary_kx=10e6)}
    for name, p in cases.items():
        for model in MODELS:
            r = crit(p, model)
            out[f"{name}_{model}"] = {
                **speeds_row(r),
                "abscissa": {v: ms.abscissa(p, v, model) for v in (1.0, 5.0, 30.0, 100.0)}}
    p = cases["antiyaw_kx10"]
    out["explanation"] = explain_free_wheels(p)
    out["sweep"] = {(ge, k0, kx): crit(replace(P, c_phi=0.0, conicity=ge, antiyaw_stiffness=k0,
                                               primary_kx=kx))
                    for ge in FREE_CONICITIES for k0 in (0.0, K0) for kx in FREE_KX}
    out["limit_conicity"] = free_wheel_limit_conicity(replace(p, conicity=0.1))
    return out


FREE_CONICITIES = (0.1, 0.125, 0.15, 0.2, 0.3)   #: gamma_e of the C_phi = 0 sweep [1]
FREE_KX = (5e6, 10e6, 39e6)                       #: K_x of the C_phi = 0 sweep [N/m]


def free_wheel_limit_conicity(p: ms.MessouciVehicle, speed: float = 1.0) -> float:
    """The gamma_e [1] above which the free-wheel vehicle ``p`` (C_phi = 0) diverges: the
    divergence rate grows as V (quasi-static drift), so its sign is found at ``speed``
    [m/s]; Brent's method on gamma_e in 0.1-0.3 to 1e-4."""
    def absc(ge):
        return ms.abscissa(replace(p, conicity=ge), speed)
    if (absc(0.1) < 0) == (absc(0.3) < 0):
        return math.nan
    return float(optimize.brentq(absc, 0.1, 0.3, xtol=1e-4))


def eigen_terms(p: ms.MessouciVehicle, speed: float, drop: tuple[int, int] | None = None,
                scale_11: float = 1.0) -> np.ndarray:
    """Eigenvalues [1/s] of the full vehicle at ``speed`` with one entry of every wheelset's
    k_g (eq 35, in (y, alpha, ...)) removed (``drop``), or k_g(1,1)'s spin part scaled by
    ``scale_11``: which terms make the free-wheel vehicle diverge."""
    m, d, k = ms.matrices(p, speed)
    c = ms.contact(p)
    kw, _ = ms.wheel_matrices(c, p.c_phi, speed)
    spin_11 = -2.0 * c.f23 * c.chi * c.spin_slope
    for kk, i in ((1, 1), (1, 2), (2, 1), (2, 2)):
        w = ms.layout("full").coordinates.index(f"wheelset{kk}{i}.y")
        if drop is not None:
            k[w + drop[0], w + drop[1]] += kw[drop]
        k[w, w] += (1.0 - scale_11) * spin_11      # K = K_s - k_g: remove part of -k_g
    lam = np.linalg.eigvals(ms.state_matrix(m, d, k, ms.POSITIONS))
    return lam[np.argsort(-lam.real)]


def printed_r1_speeds(p: ms.MessouciVehicle) -> tuple[float, float]:
    """(first, second) critical speeds [m/s] of the full vehicle with k_g(1,1)'s spin term
    as printed (gamma0/r0 instead of R1's gamma_e/r0), on SPEEDS, each crossing refined by
    Brent's method to XTOL relative; nan/inf as in ``messouci.CriticalSpeeds``."""
    scale = p.contact_angle / p.conicity

    def absc(v):
        return float(eigen_terms(p, v, None, scale)[0].real)

    values = [absc(v) for v in SPEEDS]
    cross = []
    for lo, hi, a, b in zip(SPEEDS[:-1], SPEEDS[1:], values[:-1], values[1:]):
        if (a < 0) != (b < 0):
            cross.append((optimize.brentq(absc, lo, hi, xtol=XTOL * lo), b < 0))
    first = math.nan
    if values[0] >= 0:
        gained = [v for v, stable in cross if stable]
        if not gained:
            return math.nan, math.nan
        first = gained[0]
    lost = [v for v, stable in cross if not stable and not v < (first if first == first
                                                                 else 0.0)]
    return first, (lost[0] if lost else math.inf)


def explain_free_wheels(p: ms.MessouciVehicle) -> dict:
    """The divergence of the free-wheel vehicle: its eigenvector (all bodies drift
    laterally, the wheelsets slightly yawed), the rate over V, and the largest real part
    with each spin/creep coupling of eq 35 removed in turn."""
    v = 30.0
    m, d, k = ms.matrices(p, v)
    a = ms.state_matrix(m, d, k, ms.POSITIONS)
    w, vec = np.linalg.eig(a)
    n = int(np.argmax(w.real))
    pos = [ms.COORDINATES[j] for j in ms.POSITIONS]
    x = vec[:len(pos), n]
    x = (x / x[pos.index("wheelset11.y")]).real
    c = ms.contact(p)
    per_y = {"spin_lateral_N_per_m": -2.0 * c.f23 * c.chi * c.spin_slope,
             "gravity_lateral_N_per_m": -c.gravity_lateral,
             "spin_yaw_moment_N_per_rad_m": -2.0 * c.f33 * c.spin_slope}
    variants = {
        "as modelled": eigen_terms(p, v),
        "without k_g(2,1), the spin creep's yaw moment -2 C33 s y": eigen_terms(p, v, (1, 0)),
        "without k_g(1,2), the lateral creep force 2 C22 chi alpha": eigen_terms(p, v, (0, 1)),
        "k_g(1,1)'s spin term with gamma0/r0 as printed (not R1)":
            eigen_terms(p, v, None, p.contact_angle / p.conicity),
    }
    net = -per_y["gravity_lateral_N_per_m"] - per_y["spin_lateral_N_per_m"]
    net_printed = (-per_y["gravity_lateral_N_per_m"]
                   - per_y["spin_lateral_N_per_m"] * p.contact_angle / p.conicity)
    printed = {name: printed_r1_speeds(q) for name, q in
               (("antiyaw_kx10", p), ("no_antiyaw", replace(p, antiyaw_stiffness=0.0,
                                                            primary_kx=P.primary_kx)))}
    return {"speed": v, "rate": float(w[n].real), "rate_over_speed": float(w[n].real) / v,
            "printed_net_ratio": net_printed / net, "printed": printed,
            "frequency": float(abs(w[n].imag) / (2 * math.pi)),
            "mode": {nm: float(val) for nm, val in zip(pos, x)},
            "terms_at_unit_y": per_y,
            "variants": {name: float(lam[0].real) for name, lam in variants.items()}}


# ------------------------------------------------------------------------------ sections 5.1-6
#: (section, parameter, paper's statement, base vehicle, variant changes, what "holds" needs)
#: each check: a function of (base result, variant result) -> (holds: bool, measured: str)
def _first_same(r0, r1, rel=0.05):
    f0, f1 = r0.first, r1.first
    if math.isnan(f0) and math.isnan(f1):
        return True
    return bool(np.isfinite(f0) and np.isfinite(f1) and abs(f1 / f0 - 1) <= rel)


def _second_up(r0, r1, rel=0.0):
    return bool(r1.second > r0.second * (1 + rel))


def _second_down(r0, r1, rel=0.0):
    return bool(r1.second < r0.second * (1 - rel))


def _first_down(r0, r1):
    return bool((math.isnan(r1.first) and not math.isnan(r0.first)) or r1.first < r0.first)


F5 = replace(P, antiyaw_stiffness=0.0)      #: section 5.1's vehicle (Figs 4-5: K0_bar = 0)
F52 = P                                     #: section 5.2's (K0_bar = 3.6 MN/m)
CX, CY = 1e5, 1e5                           #: [N s/m] per axle box: "a damper" (not printed)

EFFECTS = [
    ("5.1.1", "C_x 0 -> 1e5 N s/m", "the first critical speed is not affected by C_x",
     replace(F5, c_phi=1e3), {"primary_cx": CX}, lambda a, b: _first_same(a, b, 0.01)),
    ("5.1.1", "C_x 0 -> 1e5 N s/m, K_x = 50 MN/m", "for K_x = 50 MN/m the longitudinal "
     "damping plays no role", replace(F5, primary_kx=50e6, c_phi=1e3), {"primary_cx": CX},
     lambda a, b: _first_same(a, b, 0.01) and abs(b.second / a.second - 1) < 0.05),
    ("5.1.1", "C_x 0 -> 1e5 N s/m, K_x = 1 MN/m", "K_x 0.1-1 MN/m: interesting to complete the "
     "stiffness with a damper, particularly for C_phi < 1e4", replace(F5, primary_kx=1e6,
                                                                   c_phi=1e3),
     {"primary_cx": CX}, lambda a, b: _second_up(a, b, 0.05)),
    ("5.1.1", "C_x 0 -> 1e5 N s/m, K_x = 5 MN/m", "K_x 5-10 MN/m, C_phi < 1600: appreciable "
     "increase of the second critical speed", replace(F5, c_phi=1e3), {"primary_cx": CX},
     lambda a, b: _second_up(a, b, 0.05)),
    ("5.1.1", "C_x 0 -> 1e5 N s/m, K_x = 10 MN/m", "(same statement)",
     replace(F5, primary_kx=10e6, c_phi=1e3), {"primary_cx": CX},
     lambda a, b: _second_up(a, b, 0.05)),
    ("5.1.2", "C_y 0 -> 1e5 N s/m, K_y = 1, K_x = 39 MN/m", "stabilising only for K_y <= 1 MN/m "
     "and K_x > 10 MN/m", replace(F5, primary_ky=1e6, primary_kx=39e6, c_phi=0.5e6),
     {"primary_cy": CY}, lambda a, b: _second_up(a, b, 0.0)),
    ("5.1.2", "C_y 0 -> 1e5 N s/m, K_y = 7.85, K_x = 39 MN/m", "(only: so no stabilising "
     "effect here)", replace(F5, primary_kx=39e6, c_phi=0.5e6), {"primary_cy": CY},
     lambda a, b: not _second_up(a, b, 0.02)),
    ("5.1.2", "C_y 0 -> 1e5 N s/m, K_x = 1 MN/m, C_phi = 500", "for the lowest K_x it helps "
     "for C_phi < 1e3", replace(F5, primary_kx=1e6, c_phi=500.0), {"primary_cy": CY},
     lambda a, b: _second_up(a, b, 0.0)),
    ("5.1.2", "C_y 0 -> 1e5 N s/m", "the first critical speed is unchanged",
     replace(F5, c_phi=1e3), {"primary_cy": CY}, lambda a, b: _first_same(a, b, 0.01)),
    ("5.1.3", "K_y 7.85 -> 20 MN/m", "no change of the first critical speed",
     replace(F5, c_phi=1e3), {"primary_ky": 20e6}, lambda a, b: _first_same(a, b, 0.01)),
    ("5.1.3", "K_y 7.85 -> 20 MN/m", "with high K_y the second instability appears at higher "
     "speeds", replace(F5, c_phi=1e4), {"primary_ky": 20e6}, _second_up),
    ("5.1.4", "K_x 5 -> 20 MN/m", "the first critical speed is somewhat influenced by K_x "
     "('instability moves at slightly speeds with the increase': a word missing, the "
     "direction not checkable); held if it changes by 0.5-20 %", replace(F5, c_phi=1e3),
     {"primary_kx": 20e6},
     lambda a, b: np.isfinite(b.first) and 0.005 <= abs(b.first / a.first - 1) <= 0.2),
    ("5.1.4", "K_x 5 -> 20 MN/m, C_phi = 1e3", "substantial increase of the second critical "
     "speed for C_phi < 1600", replace(F5, c_phi=1e3), {"primary_kx": 20e6},
     lambda a, b: _second_up(a, b, 0.10)),
    ("5.2.1", "K0_bar 0 -> 3.6 MN/m (Fig. 6, C_phi = 0.5 MN m s/rad, gamma_e 0.2)",
     "the anti-yaw restraint substantially increases the second critical speed (held if it "
     "rises; the size is in the figures)", replace(F5, c_phi=0.5e6), {"antiyaw_stiffness": K0},
     _second_up),
    ("5.2.1", "C_x 0 -> 1e5 N s/m, K_x = 10 MN/m, C_phi = 1e3", "(Figs 9-10) the parameter "
     "C_x has no effect on these limits (both within 1 %)", replace(F52, primary_kx=10e6,
                                                                    c_phi=1e3),
     {"primary_cx": CX}, lambda a, b: _first_same(a, b, 0.01)
     and abs(b.second / a.second - 1) <= 0.01),
    ("5.2.1", "C_x 0 -> 1e5 N s/m, K_x = 10 MN/m, C_phi = 1e5", "(same statement)",
     replace(F52, primary_kx=10e6, c_phi=1e5), {"primary_cx": CX},
     lambda a, b: _first_same(a, b, 0.01) and abs(b.second / a.second - 1) <= 0.01),
    ("5.2.2", "K_y_bar 0.173 -> 0.5 MN/m, C_phi = 1e3", "for low C_phi the second critical "
     "speed rises with K_y_bar", replace(F52, c_phi=1e3), {"secondary_ky": 0.5e6}, _second_up),
    ("5.2.2", "K_y_bar 0.173 -> 0.5 MN/m, C_phi = 100", "(same statement)",
     replace(F52, c_phi=100.0), {"secondary_ky": 0.5e6}, _second_up),
    ("5.2.2", "K_y_bar 0.173 -> 0.5 MN/m, C_phi = 1e3", "its effect on the first critical "
     "speed is negligible", replace(F52, c_phi=1e3), {"secondary_ky": 0.5e6},
     lambda a, b: _first_same(a, b, 0.05)),
    ("5.2.3", "C_y_bar 0.035 -> 0.1 MN s/m, C_phi = 0.5e6", "a high C_y_bar increases the "
     "second critical speed", replace(F52, c_phi=0.5e6), {"secondary_cy": 0.1e6}, _second_up),
    ("5.2.3", "C_y_bar 0.035 -> 0.1 MN s/m, C_phi = 1e3", "it does not affect the first "
     "critical speed", replace(F52, c_phi=1e3), {"secondary_cy": 0.1e6},
     lambda a, b: _first_same(a, b, 0.01)),
    ("5.3.1", "body mass 43.2 -> 30 t, K_x = 5 MN/m", "the smaller mass is stabilising",
     replace(F52, c_phi=0.5e6), {"body_mass": 30e3}, _second_up),
    ("5.3.1", "body mass 43.2 -> 30 t, K_x = 39 MN/m", "more pronounced with the highest K_x "
     "(compare the rise with the row above)", replace(F52, c_phi=0.5e6, primary_kx=39e6),
     {"body_mass": 30e3}, _second_up),
    ("5.3.2", "bogie yaw radius Q_z 1.16 -> 0.9 m", "only the radius of inertia about the "
     "vertical axis matters, only for the second critical speed (smaller: more stable)",
     replace(F52, c_phi=0.5e6), {"bogie_rho_z": 0.9}, _second_up),
    ("5.3.2", "bogie mass 3020 -> 2500 kg, Q_z as is", "(only Q_z matters: the mass itself "
     "changes little)", replace(F52, c_phi=0.5e6), {"bogie_mass": 2500.0},
     lambda a, b: abs(b.second / a.second - 1) < 0.02),
    ("5.3.3", "wheelset mass 1500 -> 2000 kg", "heavy wheelsets have an adverse effect",
     replace(F52, c_phi=0.5e6), {"wheelset_mass": 2000.0}, _second_down),
    ("5.3.3", "wheelset yaw radius rho_z 0.73 -> 0.6 m", "the radii of inertia must be "
     "minimised", replace(F52, c_phi=0.5e6), {"wheelset_rho_z": 0.6}, _second_up),
    ("6", "gravitational stiffness x 10, C_phi = 1e3", "a considerable reduction of the first "
     "critical speed", replace(F5, c_phi=1e3), {"gravity_factor": 10.0}, _first_down),
    ("6", "gravitational stiffness x 10, C_phi = 0.5e6", "a positive effect on the second "
     "critical speed, slightly affected", replace(F5, c_phi=0.5e6), {"gravity_factor": 10.0},
     lambda a, b: b.second >= a.second and b.second < 1.1 * a.second),
]


def effects(models=MODELS, assembled: Assembled = None) -> list[dict]:
    """The parameter effects of sections 5.1-5.3 and 6 (gamma_e = 0.2 unless stated)."""
    rows = []
    for section, change, statement, base, delta, check in EFFECTS:
        for model in models:
            r0, r1 = crit(base, model), crit(replace(base, **delta), model)
            rows.append({"section": section, "change": change, "statement": statement,
                         "model": model, "k0": base.antiyaw_stiffness,
                         "c_phi": base.c_phi, "first_base": r0.first, "first": r1.first,
                         "second_base": r0.second, "second": r1.second,
                         "holds": bool(check(r0, r1))})
    return rows


GRAVITY_C_PHI = C_PHI[::2]   #: 3 points per decade [N m s/rad]


def gravity_first_max(models=MODELS, assembled: Assembled = None) -> dict:
    """Section 6: with the gravitational stiffness x 10 "the maximum is about 0.5 m/s": the
    largest first critical speed over the C_phi grid (K_x = 5 MN/m, K0_bar = 0, gamma_e
    0.1-0.3), x 1 beside."""
    out = {}
    for model in models:
        for factor in (1.0, 10.0):
            base = replace(F5, gravity_factor=factor)
            m = stability_map(base, c_phi=GRAVITY_C_PHI, model=model)
            firsts = np.concatenate([row["first"] for row in m.values()])
            finite = firsts[np.isfinite(firsts)]
            out[f"{model}_x{factor:g}"] = {
                "max_first": float(finite.max()) if finite.size else math.nan,
                "c_phi_of_max": float(np.concatenate([row["c_phi"] for row in m.values()])
                                      [np.isfinite(firsts)][np.argmax(finite)])
                if finite.size else math.nan,
                "per_conicity": {ge: float(np.nanmax(row["first"]))
                                 if np.any(np.isfinite(row["first"])) else math.nan
                                 for ge, row in m.items()}}
    return out


# ------------------------------------------------------------------------------ compute
FIRST_C_PHI = (10.0, 30.0, 100.0, 1e3, 1e4, 0.5e6)   #: [N m s/rad] first-branch table
WORN = (1.5e3, 0.3)     #: Fig. 4 text: C_phi = 0.0015 MN m s/rad "with the wheel tread
#:                        completely worn out" (gamma_e 0.3, the largest of the figures)
MAPS = {  # name: (title, K_x [N/m], K0_bar [N/m], conicities, models)
    "fig4": ("Fig. 4: K_x = 5 MN/m, K0_bar = 0", FIG4_KX, 0.0, CONICITIES, MODELS),
    "fig4_k0": ("Fig. 4 conditions with K0_bar = 3.6 MN/m", FIG4_KX, K0, CONICITIES,
                ("full",)),
    "fig5": ("Fig. 5: K_x = 39 MN/m, K0_bar = 0", FIG5_KX, 0.0, CONICITIES, MODELS),
    "fig5_k0": ("Fig. 5 conditions with K0_bar = 3.6 MN/m", FIG5_KX, K0, CONICITIES,
                ("full",)),
    "fig7_8": ("Figs 7-8: K0_bar = 0, K_x = 10 MN/m", 10e6, 0.0, (0.1, 0.2), ("full",)),
    "fig9_10": ("Figs 9-10: K0_bar = 3.6 MN/m, K_x = 10 MN/m", 10e6, K0, (0.1, 0.2),
                ("full",)),
}


def compute() -> dict:
    res = {"fig2": fig2(), "fig3": fig3(), "maps": {}, "crossings": {}}
    for name, (_, kx, k0, ges, models) in MAPS.items():
        base = replace(P, primary_kx=kx, antiyaw_stiffness=k0)
        for model in models:
            m = stability_map(base, ges, model=model)
            res["maps"][(name, model)] = m
            if len(ges) == 3:
                res["crossings"][(name, model)] = branch_crossings(base, m, model)
    res["first"] = {kx: first_at(replace(P, primary_kx=kx, antiyaw_stiffness=0.0), FIRST_C_PHI)
                    for kx in (FIG4_KX, FIG5_KX)}
    worn = replace(P, antiyaw_stiffness=0.0, c_phi=WORN[0], conicity=WORN[1])
    res["worn"] = {model: crit(worn, model) for model in MODELS}
    res["free"] = free_wheels()
    res["effects"] = effects()
    res["gravity"] = gravity_first_max(models=("full",))
    return res


# ------------------------------------------------------------------------------ plots
def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def write_csv(path: Path, header: list[str], rows: list[list]) -> None:
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for r in rows:
            w.writerow([f"{v:.6g}" if isinstance(v, (float, np.floating)) else v for v in r])


def plot_fig2(rows: list[dict], out: Path) -> None:
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for k0, color in ((0.0, "C0"), (K0, "C1")):
        for model, style in (("full", "-"), ("half", "--")):
            sel = [r for r in rows if r["antiyaw_stiffness"] == k0 and r["model"] == model]
            ge = [r["conicity"] for r in sel]
            lab = f"K0_bar = {k0 / 1e6:g} MN/m, {model}"
            axes[0].plot(ge, [r["second"] for r in sel], style, color=color, marker="o",
                         label=lab)
            axes[1].plot(ge, [r["first"] for r in sel], style, color=color, marker="o",
                         label=lab)
    axes[0].set(xlabel="effective conicity gamma_e [1]", ylabel="second critical speed [m/s]",
                title="Fig. 2 / 6: C_phi = 0.5 MN m s/rad, K_x = 5 MN/m")
    axes[1].set(xlabel="effective conicity gamma_e [1]", ylabel="first critical speed [m/s]",
                yscale="log", title=f"first (missing: stable at {SPEEDS[0]:g} m/s)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "fig2.png", dpi=110)
    plt.close(fig)
    write_csv(out / "fig2.csv", ["antiyaw_stiffness_N_per_m", "model", "conicity",
                                 "first_m_per_s", "second_m_per_s", "second_frequency_Hz"],
              [[r["antiyaw_stiffness"], r["model"], r["conicity"], r["first"], r["second"],
                r["second_frequency"]] for r in rows])


def plot_fig3(rows: list[dict], out: Path) -> None:
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for ax, k0 in zip(axes, (0.0, K0)):
        for n, c1 in enumerate(FIG3_C_PHI1):
            for model, style in (("full", "-"), ("half", "--")):
                sel = [r for r in rows if r["antiyaw_stiffness"] == k0 and r["c_phi1"] == c1
                       and r["model"] == model]
                ax.plot([r["conicity"] for r in sel], [r["second"] for r in sel], style,
                        color=f"C{n}", marker="o" if model == "full" else None,
                        label=f"C_phi1 = {c1:g} N m s/rad, {model}")
        ax.set(xlabel="effective conicity gamma_e [1]", yscale="log",
               title=f"Fig. 3: C_phi2 = 0, K0_bar = {k0 / 1e6:g} MN/m, K_x = 5 MN/m")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("second critical speed [m/s]")
    axes[1].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(out / "fig3.png", dpi=110)
    plt.close(fig)
    write_csv(out / "fig3.csv", ["antiyaw_stiffness_N_per_m", "model", "c_phi1_N_m_s_per_rad",
                                 "conicity", "first_m_per_s", "second_m_per_s"],
              [[r["antiyaw_stiffness"], r["model"], r["c_phi1"], r["conicity"], r["first"],
                r["second"]] for r in rows])


def plot_maps(res: dict, names: tuple[str, ...], path: Path) -> None:
    """Stability maps side by side: stable area shaded (full vehicle), first branch dashed,
    second solid; the half vehicle thin dotted."""
    plt = _plt()
    fig, axes = plt.subplots(1, len(names), figsize=(5.5 * len(names), 4.5), sharey=True)
    axes = np.atleast_1d(axes)
    header, cols = ["c_phi_N_m_s_per_rad"], []
    for ax, name in zip(axes, names):
        title, _, _, ges, models = MAPS[name]
        for n, ge in enumerate(ges):
            for model in models:
                row = res["maps"][(name, model)][ge]
                c, first, second = row["c_phi"], row["first"], row["second"]
                lo = np.where(np.isnan(first), SPEEDS[0], first)
                hi = np.minimum(second, SPEEDS[-1])
                lo = np.where(row["stable_range"], lo, np.nan)
                hi = np.where(row["stable_range"], hi, np.nan)
                if model == "full":
                    ax.fill_between(c, lo, hi, where=row["stable_range"], color=f"C{n}",
                                    alpha=0.15, lw=0)
                    ax.plot(c, hi, "-", color=f"C{n}", label=f"gamma_e = {ge:g}: second")
                    ax.plot(c, lo, "--", color=f"C{n}", label=f"gamma_e = {ge:g}: first")
                else:
                    ax.plot(c, hi, ":", color=f"C{n}", lw=1)
                    ax.plot(c, lo, ":", color=f"C{n}", lw=1)
                header += [f"{name}_{model}_ge{ge:g}_first_m_per_s",
                           f"{name}_{model}_ge{ge:g}_second_m_per_s",
                           f"{name}_{model}_ge{ge:g}_stable_range"]
                cols += [first, second, row["stable_range"].astype(int)]
        for cr in res["crossings"].get((name, "full"), []):
            ax.plot(cr["c_phi"], cr["speed"], "kx")
        if name.startswith("fig5"):
            ax.plot(*ms.PAPER_COMMON_POINT, "r*", ms=12, label="stated common point (Fig. 5)")
        ax.set(xscale="log", yscale="log", xlabel="C_phi [N m s/rad]", title=title,
               ylim=(SPEEDS[0], SPEEDS[-1]))
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6, loc="lower left")
    axes[0].set_ylabel("critical speed [m/s] (stable: shaded)")
    fig.tight_layout()
    fig.savefig(path.with_suffix(".png"), dpi=110)
    plt.close(fig)
    c = res["maps"][(names[0], "full")][MAPS[names[0]][3][0]]["c_phi"]
    write_csv(path.with_suffix(".csv"), header, [[c[n]] + [col[n] for col in cols]
                                                 for n in range(len(c))])


# ------------------------------------------------------------------------------ report
def about(ours: float, paper: float, factor: float = 2.0) -> bool:
    """``ours`` within a factor of ``paper`` (a stated 'about' without a tolerance)."""
    return bool(np.isfinite(ours) and paper / factor <= ours <= paper * factor)


def yes(b: bool) -> str:
    return "holds" if b else "**does not hold**"


def speed_cell(r) -> str:
    """first / second of a CriticalSpeeds or row dict, 'unstable everywhere' if none."""
    first, second = (r.first, r.second) if hasattr(r, "first") else (r["first"], r["second"])
    if math.isnan(first) and math.isnan(second):
        return f"unstable at {SPEEDS[0]:g}-{SPEEDS[-1]:g} m/s"
    return f"{fnum(first)} / {fnum(second)}"


def change(a: float, b: float) -> str:
    if not (np.isfinite(a) and np.isfinite(b)):
        return ""
    return f" ({pct(b, a):+.1f} %)"


def changes(r: dict) -> str:
    """' (first x %, second y %)' where both are finite."""
    parts = [f"{k} {pct(r[k], r[k + '_base']):+.1f} %" for k in ("first", "second")
             if np.isfinite(r[k]) and np.isfinite(r[k + "_base"])]
    return f" ({', '.join(parts)})" if parts else ""


def summary(res: dict) -> dict:
    f2 = {f"k0_{k0 / 1e6:g}MN_{model}": {f"{r['conicity']:.3f}": jnum(r["second"])
                                          for r in res["fig2"]
                                          if r["antiyaw_stiffness"] == k0
                                          and r["model"] == model}
          for k0 in (0.0, K0) for model in MODELS}
    falls = {k: bool(np.all(np.diff([float(v) for v in d.values()]) < 0)) for k, d in f2.items()}
    cross = {f"{name}_{model}": [{"pair": list(c["pair"]), "c_phi": c["c_phi"],
                                  "speed": c["speed"], "c_phi_pct": c["c_phi_pct"],
                                  "speed_pct": c["speed_pct"]} for c in v]
             for (name, model), v in res["crossings"].items()}
    fw = res["free"]
    return {
        "grid": {"speeds_m_per_s": [SPEEDS[0], SPEEDS[-1], len(SPEEDS)], "xtol_rel": XTOL,
                 "c_phi_N_m_s_per_rad": [C_PHI[0], C_PHI[-1], len(C_PHI)]},
        "fig2_second_m_per_s": f2, "fig2_second_falls_with_conicity": falls,
        "paper_common_point": list(ms.PAPER_COMMON_POINT), "branch_crossings": cross,
        "first_critical_speed_m_per_s": {
            f"kx_{kx / 1e6:g}MN": {f"{ge:g}": dict(zip([f"{c:g}" for c in FIRST_C_PHI],
                                                       map(jnum, v)))
                                   for ge, v in d.items()} for kx, d in res["first"].items()},
        "closing_c_phi": {f"{name}_{model}": {f"{g:g}": jnum(v) for g, v in
                                              closing_c_phi(m).items()}
                          for (name, model), m in res["maps"].items()},
        "free_wheels": {k: {"stable_range": bool(v["crossings"]),
                            "abscissa_1_per_s": {f"{s:g}": a for s, a in v["abscissa"].items()}}
                        for k, v in fw.items() if k.endswith(MODELS)},
        "free_wheels_stable_range_m_per_s": {
            f"ge{ge:g}_k0_{k0 / 1e6:g}MN_kx_{kx / 1e6:g}MN":
                [jnum(r.first), jnum(r.second)] if stable_range(r) else None
            for (ge, k0, kx), r in fw["sweep"].items()},
        "free_wheels_limit_conicity_k0_kx10": fw["limit_conicity"],
        "free_wheels_explanation": {k: fw["explanation"][k] for k in
                                    ("rate_over_speed", "variants", "terms_at_unit_y")},
        "effects": [{"section": r["section"], "change": r["change"], "model": r["model"],
                     "first_base": jnum(r["first_base"]), "first": jnum(r["first"]),
                     "second_base": jnum(r["second_base"]), "second": jnum(r["second"]),
                     "holds": r["holds"]} for r in res["effects"]],
        "gravity_x10_max_first_m_per_s": jnum(res["gravity"]["full_x10"]["max_first"]),
        "gravity_x1_max_first_m_per_s": jnum(res["gravity"]["full_x1"]["max_first"]),
    }


def markdown(res: dict, runtime: float) -> str:
    L = ["# Messouci: the paper's own linear model against the paper's statements, and our FMU "
         "models beside it", "",
         "Generated by `python validation/messouci_report.py` (do not edit by hand; "
         f"{runtime:.0f} s CPU on one core). Messouci (seed 002), sections 5-6, computed from "
         "Messouci's linear lateral model as the paper writes it "
         "(`railcosim.analysis.papers.messouci`, eqs 1-39 and the parameter table, with the "
         f"readings R1-R{len(ms.READINGS)} listed below): the **full** vehicle (body, two "
         "bogies, four wheelsets with a spin coordinate per wheel: 25 coordinates, 42 "
         "eigenvalues), and where it matters the **half** vehicle the paper computed with "
         "(R20: half body, one bogie, two wheelsets, 22 eigenvalues). Our assembled FMU "
         "models on the same data: the section \"Our FMU models beside the paper's "
         "equations\" at the end (`validation/messouci_vehicle.py`), when this report was "
         "run with `--assembled`.",
         "",
         "The figures' curves are not in the extracted text: only the numbers and trends the "
         "text states are compared, never a number read off a figure caption.", "",
         f"Numerics: every critical speed is a crossing of the imaginary axis on the speed grid "
         f"{SPEEDS[0]:g}-{SPEEDS[-1]:g} m/s ({len(SPEEDS)} geometric points), each bracket "
         f"refined by Brent's method to {XTOL:g} relative (`messouci.critical_speeds`). "
         f"'first' is the speed above which the vehicle becomes stable (a real eigenvalue "
         f"crossing, the paper's branch CB), '< {SPEEDS[0]:g}' when it is stable already at "
         f"the grid's lowest speed; 'second' the next loss of stability (a complex pair, "
         f"branch AB), '> {SPEEDS[-1]:g}' when stable to the grid's end. Maps: C_phi "
         f"{C_PHI[0]:g}-{C_PHI[-1]:g} N m s/rad, {len(C_PHI)} points (6 per decade); branch "
         "crossings refined by Brent's method on log10 C_phi to 1e-3. C_phi is per wheelset "
         "[N m s/rad], K_x, K_y, C_x, C_y per axle box (R16). gamma_e = 0.2 where not said.",
         "",
         "**Our reading of K0_bar in Figs 2-5** (the text does not print it): section 5.1 "
         "(Figs 2-5) is the primary suspension alone and concludes \"the vehicle is "
         "inherently unstable for C_phi equal to zero\", which section 5.2.1 then contrasts with "
         "the anti-yaw restraint (\"a vehicle with free wheels inherently unstable becomes "
         "seemingly stable through stiffness\"): Figs 4-5 are computed with K0_bar = 0, the "
         "table's K0_bar = 3.6 MN/m beside them. Fig. 2 and Fig. 3 are given for both (Fig. 6 "
         "is Fig. 2 with two K0_bar). K_x = 5 MN/m where the text gives none (R17).", ""]

    # -------------------------------------------------------------- summary
    s = res["summary"]
    f5 = res["crossings"][("fig5", "full")]
    near = nearest_crossings(f5)
    L += ["## Summary", "",
          "| statement (Messouci) | paper | ours (full vehicle) | |", "|---|---|---|---|"]
    f2 = s["fig2_second_m_per_s"]["k0_0MN_full"]
    L.append(f"| Fig. 2: Vc falls as gamma_e rises (C_phi = 0.5 MN m s/rad) | trend | "
             f"{f2['0.100']:.1f} -> {f2['0.200']:.1f} -> {f2['0.300']:.1f} m/s at gamma_e "
             f"0.1, 0.2, 0.3 (K0_bar = 0) | "
             f"{yes(all(s['fig2_second_falls_with_conicity'].values()))} |")
    f3r = {(r["antiyaw_stiffness"], r["c_phi1"]): r for r in res["fig3"]
           if r["model"] == "full" and round(r["conicity"], 4) == 0.2}
    L.append("| Fig. 3 (C_phi2 = 0): Vc higher for a smaller C_phi1 | trend | "
             + ", ".join(f"{f3r[(0.0, c)]['second']:.1f}" for c in FIG3_C_PHI1)
             + " m/s at C_phi1 = " + ", ".join(f"{c:g}" for c in FIG3_C_PHI1)
             + " N m s/rad (gamma_e 0.2, K0_bar = 0) | "
             + yes(all(np.diff([f3r[(0.0, c)]["second"] for c in FIG3_C_PHI1]) < 0)) + " |")
    fst = res["first"][FIG4_KX]
    L.append(f"| first critical speed small, Vc ~ 0.5 m/s (Figs 2-3, 6: C_phi = 0.5 MN m s/rad) | "
             f"0.5 m/s | {fnum(fst[0.2][-1])} m/s (gamma_e 0.2, K_x 5 MN/m, K0_bar 0); 0.5 m/s "
             f"is reached at C_phi ~ {c_phi_for_first(res, 0.5):.3g} N m s/rad | "
             f"{yes(about(fst[0.2][-1], 0.5))} (within a factor 2; ours ~ 1/C_phi) |")
    grows = all(v[3] > v[4] > v[-1] or (v[3] > v[4] and math.isnan(v[-1]))
                for v in fst.values())
    L.append(f"| first critical speed 'embarrassing' for C_phi <= 1e3 N m s/rad (Figs 4-5) | "
             f"C_phi <= 1e3 | {fnum(fst[0.1][3])}, {fnum(fst[0.2][3])}, {fnum(fst[0.3][3])} m/s "
             f"at C_phi = 1e3 for gamma_e 0.1, 0.2, 0.3; {fnum(fst[0.2][4])} m/s at 1e4 "
             f"(gamma_e 0.2) | {yes(grows)} (it grows as C_phi falls) |")
    sec5 = {ge: crit(replace(P, primary_kx=FIG5_KX, antiyaw_stiffness=0.0, conicity=ge,
                             c_phi=ms.PAPER_COMMON_POINT[0])).second for ge in CONICITIES}
    L.append("| Fig. 5: Vc = 130 m/s for every gamma_e at C_phi = 5000 N m s/rad | 130 m/s | "
             + ", ".join(f"{v:.1f} m/s ({pct(v, 130.0):+.1f} %)" for v in sec5.values())
             + " for gamma_e 0.1, 0.2, 0.3 | "
             + yes(all(abs(pct(v, 130.0)) <= 100 * BAND for v in sec5.values()))
             + f" (+-15 %: {sum(abs(pct(v, 130.0)) <= 100 * BAND for v in sec5.values())} of 3) |")
    for (ga, gb), c in near.items():
        L.append(f"| Fig. 5 common point of the second branches, pair gamma_e {ga:g}/{gb:g} | "
                 f"{ms.PAPER_COMMON_POINT[0]:g} N m s/rad, {ms.PAPER_COMMON_POINT[1]:g} m/s | "
                 f"{c['c_phi']:.3g} N m s/rad ({c['c_phi_pct']:+.0f} %), {c['speed']:.1f} m/s "
                 f"({c['speed_pct']:+.1f} %) | "
                 f"{yes(abs(c['c_phi_pct']) <= 100 * BAND and abs(c['speed_pct']) <= 100 * BAND)}"
                 " (+-15 %) |")
    runs = order_ranges(res["maps"][("fig5", "full")])
    above = runs[-1][2] == "falls" and runs[-1][0] <= 10 * ms.PAPER_COMMON_POINT[0]
    below = any(o == "rises" and a < ms.PAPER_COMMON_POINT[0] for a, _, o in runs)
    L.append(f"| Fig. 5: above the point Vc falls with gamma_e, below it rises | trend | "
             f"{order_text(res['maps'][('fig5', 'full')])} | {yes(above and below)}"
             + (", with a band of mixed order instead of one point |" if above and below
                else " |"))
    fw = res["free"]
    L.append(f"| free wheels, no anti-yaw restraint: unstable at every speed | unstable | "
             f"unstable at {SPEEDS[0]:g}-{SPEEDS[-1]:g} m/s (a real eigenvalue, "
             f"+{fw['no_antiyaw_full']['abscissa'][30.0]:.3f} 1/s at 30 m/s) | "
             f"{yes(not fw['no_antiyaw_full']['crossings'])} |")
    sw = fw["sweep"]
    r9, r10 = sw[(0.1, K0, 10e6)], sw[(0.2, K0, 10e6)]
    L.append(f"| free wheels with K0_bar = 3.6 MN/m and K_x = 10 MN/m: \"stable even when "
             f"C_phi falls to zero\" (Figs 9-10: gamma_e 0.1, 0.2) | stable | gamma_e 0.1: "
             f"{stable_text(r9)}; gamma_e 0.2: {stable_text(r10)} "
             f"(+{fw['antiyaw_kx10_full']['abscissa'][30.0]:.3f} 1/s at 30 m/s); the limit is "
             f"gamma_e = {fw['limit_conicity']:.3f} | {yes(stable_range(r9))} for Fig. 9, "
             f"{yes(stable_range(r10))} for Fig. 10 (why: below) |")
    g = res["gravity"]
    L.append(f"| gravitational stiffness x 10 lowers the first critical speed, its maximum "
             "about 0.5 m/s | 0.5 m/s | maximum over the Fig. 4 map "
             f"{fnum(g['full_x10']['max_first'])} "
             f"m/s (x 1: {g['full_x1']['max_first']:.0f} m/s) | "
             + yes(not g["full_x10"]["max_first"] > g["full_x1"]["max_first"]) + " (lower); the "
             + "maximum of about 0.5 m/s " + yes(about(g["full_x10"]["max_first"], 0.5))
             + " (within a factor 2) |")
    held = sum(r["holds"] for r in res["effects"] if r["model"] == "full")
    L.append(f"| parameter effects of sections 5.1-5.3, 6 | trends | {held} of "
             f"{sum(r['model'] == 'full' for r in res['effects'])} rows hold | table below |")
    L.append("")

    # -------------------------------------------------------------- Fig. 2
    L += ["## Fig. 2 (and Fig. 6): Vc against gamma_e, C_phi = 0.5 MN m s/rad", "",
          "Paper: \"a great effective conicity has a destabilizing effect\" (Fig. 2); \"the "
          "secondary anti-yaw constraint leads to a substantial increase of the second "
          "critical speed. The first critical speed ... is about 0.5 m/s\" (Fig. 6). K_x = 5 "
          "MN/m, K_y = 7.85 MN/m, C_x = C_y = 0 (R17; the text: \"the longitudinal stiffness is "
          "too high\" for Fig. 2, its value not printed).", "",
          "![Fig. 2](messouci/fig2.png)", "",
          "| gamma_e | K0_bar = 0: first / second [m/s], full | half | K0_bar = 3.6 MN/m: full "
          "| half | second: K0_bar effect (full) |", "|---|---|---|---|---|---|"]
    by = {(r["antiyaw_stiffness"], r["model"], round(r["conicity"], 4)): r for r in res["fig2"]}
    for ge in FIG2_CONICITIES:
        ge = round(float(ge), 4)
        a, b = by[(0.0, "full", ge)], by[(K0, "full", ge)]
        L.append(f"| {ge:g} | {speed_cell(a)} | {speed_cell(by[(0.0, 'half', ge)])} | "
                 f"{speed_cell(b)} | {speed_cell(by[(K0, 'half', ge)])} | "
                 f"{change(a['second'], b['second']).strip(' ()')} |")
    rise = [pct(by[(K0, "full", round(float(g), 4))]["second"],
                by[(0.0, "full", round(float(g), 4))]["second"]) for g in FIG2_CONICITIES]
    top = np.nanmax([r["first"] for r in res["fig2"]])
    L += ["", "The second critical speed falls monotonically with gamma_e in all four columns "
          f"({yes(all(s['fig2_second_falls_with_conicity'].values()))}); the anti-yaw "
          f"restraint raises it by {min(rise):.1f}-{max(rise):.1f} % (\"substantial\": a "
          "judgement the text does not quantify). The first critical speed is at most "
          f"{top:.3g} m/s, not about 0.5 m/s (see the first-branch table under Figs 4-5: ours "
          "goes as 1/C_phi).", ""]

    # -------------------------------------------------------------- Fig. 3
    L += ["## Fig. 3: C_phi1 on the leading wheelsets, C_phi2 = 0", "",
          "Paper: \"the critical speed is becoming higher with the decrease in C_phi1. A "
          "remarkable fact, the curve 1 is increasing with the decrease in C_phi1. In contrast, "
          "the curve 2 and the previous curve in Figure-2 show a decrease in critical speed. "
          "The possibility of constructing a vehicle running faster on an increasingly worn "
          "path is open.\" Read: curve 1 (the smaller C_phi1) rises with gamma_e, curve 2 "
          "falls with it as Fig. 2. The two C_phi1 values are not printed: four here (K_x = 5 "
          "MN/m).", "", "![Fig. 3](messouci/fig3.png)", "",
          "| K0_bar [MN/m] | C_phi1 [N m s/rad] | second at gamma_e 0.1 / 0.2 / 0.3 [m/s] "
          "(full) | half | with gamma_e | first at 0.3 [m/s] |", "|---|---|---|---|---|---|"]
    f3 = {(r["antiyaw_stiffness"], r["model"], r["c_phi1"], round(r["conicity"], 4)): r
          for r in res["fig3"]}
    trend3 = {}
    for k0 in (0.0, K0):
        for c1 in FIG3_C_PHI1:
            vals = [f3[(k0, "full", c1, g)]["second"] for g in (0.1, 0.2, 0.3)]
            half = [f3[(k0, "half", c1, g)]["second"] for g in (0.1, 0.2, 0.3)]
            allv = np.array([f3[(k0, "full", c1, round(float(g), 4))]["second"]
                             for g in FIG2_CONICITIES])
            trend3[(k0, c1)] = ordering(allv)
            L.append(f"| {k0 / 1e6:g} | {c1:g} | {' / '.join(f'{v:.1f}' for v in vals)} | "
                     f"{' / '.join(f'{v:.1f}' for v in half)} | {trend3[(k0, c1)]} "
                     f"(9 points 0.1-0.3) | {fnum(f3[(k0, 'full', c1, 0.3)]['first'])} |")
    big = [[f3[(k0, "full", c1, round(float(g), 4))]["second"] for g in FIG2_CONICITIES]
           for k0 in (0.0, K0) for c1 in FIG3_C_PHI1 if c1 >= 1e4]
    spread3 = [100 * (max(v) / min(v) - 1) for v in big]
    low3 = [x for v in big for x in v]
    rising = [f"C_phi1 = {c1:g} N m s/rad with K0_bar = {k0 / 1e6:g} MN/m"
              for (k0, c1), t in trend3.items() if t == "rises"]
    higher = all(f3[(k0, "full", a, g)]["second"] > f3[(k0, "full", b, g)]["second"]
                 for k0 in (0.0, K0) for a, b in zip(FIG3_C_PHI1[:-1], FIG3_C_PHI1[1:])
                 for g in (0.1, 0.2, 0.3))
    L += ["", f"- The critical speed is higher for a smaller C_phi1: {yes(higher)} at every "
          "gamma_e and both K0_bar.",
          f"- A curve rising with gamma_e (\"curve 1\"): {yes(bool(rising))}"
          f" ({', '.join(rising) or 'none'}; C_phi1 = 1e3 with K0_bar = 0: {trend3[(0.0, 1e3)]}, "
          f"{f3[(0.0, 'full', 1e3, 0.1)]['second']:.1f} -> "
          f"{f3[(0.0, 'full', 1e3, 0.3)]['second']:.1f} m/s from gamma_e 0.1 to 0.3 with a "
          "shallow minimum between).",
          f"- A curve falling with gamma_e (\"curve 2\"): "
          f"{yes(any(t == 'falls' for t in trend3.values()))}: for C_phi1 >= 1e4 the second "
          "critical speed is nearly independent of gamma_e (it varies by at most "
          f"{max(spread3):.1f} % over 0.1-0.3, a shallow minimum), and low ({min(low3):.0f}-"
          f"{max(low3):.0f} m/s: the trailing free wheels). The Fig. 2 curve (C_phi2 = C_phi1) "
          "falls.", ""]

    # -------------------------------------------------------------- Figs 4-5
    L += ["## Figs 4-5: stability maps C_phi against speed, three gamma_e", "",
          "K_x = 5 MN/m (Fig. 4) and 39 MN/m (Fig. 5), C_phi the same on every wheelset, "
          "gamma_e 0.1, 0.2, 0.3 (R17: not printed). Stable area shaded, first branch dashed, "
          "second solid, the half vehicle dotted; x: pairwise crossings of the second branches; "
          "red star: the stated common point. Left K0_bar = 0 (our reading), right 3.6 MN/m.",
          "", "![Fig. 4](messouci/fig4.png)", "", "![Fig. 5](messouci/fig5.png)", "",
          "### First critical speed (branch CB)", "",
          "Paper: \"this first critical speed is small Vc ~ 0.5 m/s\" (in the figures before "
          "Fig. 4, C_phi = 0.5 MN m s/rad); \"the first critical speed becomes embarrassing "
          "for C_phi <= 1e3 N m s/rad\"; \"strong effective conicity and greater damping in "
          "rotation between the wheels have the effect of reducing the area of stability. This "
          "fact result from the increase of the first critical speed\".", "",
          "| K_x [MN/m] | gamma_e | " + " | ".join(f"C_phi = {c:g}" for c in FIRST_C_PHI) + " |",
          "|---|---|" + "---|" * len(FIRST_C_PHI)]
    for kx, d in res["first"].items():
        for ge, v in d.items():
            L.append(f"| {kx / 1e6:g} | {ge:g} | " + " | ".join(fnum(x) for x in v) + " |")
    at1e3 = [v[3] for d in res["first"].values() for v in d.values()]
    half_ms = [c_phi_for_first(res, 0.5, ge) for ge in CONICITIES]
    peaks = [falling_from(row) for row in res["maps"][("fig4", "full")].values()]
    L += ["", "Our first critical speed goes as 1/C_phi (x 10 in C_phi, / 10 in speed) and "
          f"rises with gamma_e, hardly with K_x: it is {min(at1e3):.3g}-{max(at1e3):.3g} m/s "
          "at C_phi = 1e3, where the text says it becomes limiting, and 0.5 m/s at C_phi = "
          + " / ".join(f"{c:.3g}" for c in half_ms) + " N m s/rad (gamma_e 0.1 / 0.2 / 0.3, "
          "Fig. 4), not at 0.5 MN m s/rad. Greater C_phi lowers it here: the text's \"greater "
          "damping ... increase of the first critical speed\" does not hold in this model (the "
          "reduction of the area with C_phi comes from the second branch, which falls "
          "monotonically from C_phi = " + " / ".join(f"{c:.3g}" for c in peaks) + " N m s/rad "
          "upwards in Fig. 4).", ""]
    L += [
          "### Where the stable area closes and its size", "",
          "| map | model | C_phi below which no stable speed exists [N m s/rad], gamma_e 0.1 / "
          "0.2 / 0.3 | stable area [decades x m/s], 0.1 / 0.2 / 0.3 |", "|---|---|---|---|"]
    for (name, model), m in res["maps"].items():
        if len(m) != 3:
            continue
        cl, ar = closing_c_phi(m), stable_area(m)
        L.append(f"| {name} | {model} | " + " / ".join("none" if math.isnan(v) else f"{v:.3g}"
                                                       for v in cl.values())
                 + " | " + " / ".join(f"{v:.0f}" for v in ar.values()) + " |")
    L += ["", "(the closing value is the largest grid C_phi without a stable range: the "
          "branches meet between it and the next grid point). The strong conicity closes "
          "the area sooner (\"curve 3 where the intersection of the two branches arrive "
          "sooner\") and its area is the smallest: both hold.", ""]
    w = res["worn"]
    L += [f"Fig. 4 text: \"the pre-assigned value of C_phi = .0015 MN.m.s.rad-1 preserves the "
          f"stability motion even with the wheel tread completely worn out\": at C_phi = "
          f"{WORN[0]:g} N m s/rad, gamma_e = {WORN[1]:g}, K_x = 5 MN/m, K0_bar = 0 the vehicle "
          f"is stable between {speed_cell(w['full']).replace(' / ', ' and ')} m/s (half: "
          f"{speed_cell(w['half']).replace(' / ', ' and ')}): holds for gamma_e up to 0.3 "
          "(what 'completely worn' means is not stated).", ""]

    L += ["### The common point of the second branches", "",
          "Paper (after Fig. 5): \"C_phi = .005 MN.m.s.rad-1 and Vc = 130 m.s-1 are the "
          "ordinate of a common point relative to the three branches of the second critical "
          "movement ... The critical speed diminishes as gamma_e is increased for C_phi > .005 "
          "MN.m.s.rad-1. If C_phi is lower, the reverse dependence is observed\". Our point: "
          "where the second branches cross; they do not meet in one point, so every pairwise "
          "crossing is listed with its difference from the stated point (issue 14: each "
          "coordinate within +-15 %).", "",
          "| map | model | pair gamma_e | C_phi [N m s/rad] | vs 5000 | Vc [m/s] | vs 130 | "
          "within +-15 % |", "|---|---|---|---|---|---|---|---|"]
    for (name, model), cr in res["crossings"].items():
        if not cr:
            L.append(f"| {name} | {model} | - | no crossing on the grid | | | | |")
        for c in cr:
            ok = abs(c["c_phi_pct"]) <= 100 * BAND and abs(c["speed_pct"]) <= 100 * BAND
            L.append(f"| {name} | {model} | {c['pair'][0]:g}/{c['pair'][1]:g} | "
                     f"{c['c_phi']:.4g} | {c['c_phi_pct']:+.0f} % | {c['speed']:.1f} | "
                     f"{c['speed_pct']:+.1f} % | {'yes' if ok else 'no'} |")
    f4 = res["crossings"][("fig4", "full")]
    L += ["", "At the stated C_phi = 5000 N m s/rad (Fig. 5, K0_bar = 0, full) the second "
          "critical speeds are " + ", ".join(f"{v:.1f} m/s ({pct(v, 130.0):+.1f} %)"
                                             for v in sec5.values())
          + " for gamma_e 0.1, 0.2, 0.3: the speed coordinate of the three branches lies "
          f"within {min(abs(pct(v, 130.0)) for v in sec5.values()):.0f}-"
          f"{max(abs(pct(v, 130.0)) for v in sec5.values()):.0f} % of 130 m/s there, but the "
          "branches nearest the stated point cross pairwise over "
          f"{min(c['c_phi'] for c in near.values()):.3g}-"
          f"{max(c['c_phi'] for c in near.values()):.3g} N m s/rad at "
          f"{min(c['speed'] for c in near.values()):.1f}-"
          f"{max(c['speed'] for c in near.values()):.1f} m/s (other crossings lie at small "
          "C_phi, where the second branch climbs steeply towards the closing point): a band, "
          "not one common point. With K0_bar = 3.6 MN/m (right panel) "
          f"{len(res['crossings'][('fig5_k0', 'full')]) or 'no'} crossing(s) on the grid: the "
          "second branch of gamma_e 0.1 stays above 400 m/s over part of the map. Fig. 4's "
          "branches (K_x = "
          f"5 MN/m) cross at C_phi {min(c['c_phi'] for c in f4):.3g}-"
          f"{max(c['c_phi'] for c in f4):.3g} N m s/rad, {min(c['speed'] for c in f4):.0f}-"
          f"{max(c['speed'] for c in f4):.0f} m/s: the text states the point only for Fig. 5.",
          "",
          "How the second critical speed goes with gamma_e along C_phi (0.1 -> 0.3; 'n/a': "
          "no stable range or above the grid for one of them):", ""]
    for name in ("fig4", "fig5", "fig5_k0"):
        L.append(f"- {name} (full): {order_text(res['maps'][(name, 'full')])}")
    L.append("")

    # -------------------------------------------------------------- free wheels, Figs 7-10
    e = fw["explanation"]
    L += ["## Free wheels (C_phi = 0) and the anti-yaw restraint (Figs 6-10)", "",
          "Paper: \"the free wheels system is unacceptable. The vehicle is inherently unstable "
          "for C_phi equal to zero\" (section 5.1); \"a remarkable result for K_x = 10 MN/m: "
          "the vehicle is stable even when C_phi falls to zero\" (section 5.2.1, Figs 9-10, "
          "K0_bar = 3.6 MN/m); \"the parameter C_x has no effect on these limits\".", "",
          "| case | model | stable speed range | largest real part at 1 / 5 / 30 / 100 m/s "
          "[1/s] |", "|---|---|---|---|"]
    for key, label in (("no_antiyaw", "C_phi = 0, K0_bar = 0, K_x = 5 MN/m"),
                       ("antiyaw_kx10", "C_phi = 0, K0_bar = 3.6 MN/m, K_x = 10 MN/m")):
        for model in MODELS:
            v = fw[f"{key}_{model}"]
            L.append(f"| {label}, gamma_e 0.2 | {model} | "
                     f"{'yes' if v['crossings'] else 'none'} | "
                     + " / ".join(f"{a:+.4f}" for a in v["abscissa"].values()) + " |")
    L += ["", "C_phi = 0 over gamma_e, K0_bar and K_x (full vehicle): the stable speed range "
          "[m/s], 'none' if unstable at every speed of the grid:", "",
          "| gamma_e | " + " | ".join(f"K0_bar = {k0 / 1e6:g}, K_x = {kx / 1e6:g} MN/m"
                                      for k0 in (0.0, K0) for kx in FREE_KX) + " |",
          "|---|" + "---|" * (2 * len(FREE_KX))]
    for ge in FREE_CONICITIES:
        L.append(f"| {ge:g} | " + " | ".join(stable_text(sw[(ge, k0, kx)], short=True)
                                            for k0 in (0.0, K0) for kx in FREE_KX) + " |")
    none0 = not any(stable_range(sw[(ge, 0.0, kx)]) for ge in FREE_CONICITIES for kx in FREE_KX)
    L += ["", "Without the anti-yaw restraint the free wheels are unstable at every speed for "
          f"every gamma_e and K_x here ({yes(none0)}, "
          "section 5.1). With K0_bar = 3.6 MN/m and K_x = 10 MN/m the free-wheel vehicle is "
          f"stable up to the second critical speed for gamma_e below {fw['limit_conicity']:.3f} "
          "(the sign of the divergence rate at 1 m/s, by Brent's method on gamma_e): Fig. 9's "
          "gamma_e = 0.1 has it, Fig. 10's 0.2 does not. The paper's remark, \"gathered from "
          "the curves\" of both, holds for one of the two in our model. "
          "tests/test_messouci_paper.py's strict xfail checks it at gamma_e 0.2 only.", ""]
    t = e["terms_at_unit_y"]
    L += [f"Why the vehicle of Fig. 10 (gamma_e 0.2, K0_bar = 3.6 MN/m, K_x = 10 MN/m, "
          f"C_phi = 0) is unstable here (measured, full vehicle, {e['speed']:g} "
          f"m/s): one real eigenvalue, +{e['rate']:.3f} 1/s = {e['rate_over_speed']:.4f} V, "
          "a slow lateral drift of the whole vehicle (eigenvector, wheelset 11 y = 1: body y "
          f"{e['mode']['body.y']:.2f}, bogies {e['mode']['bogie1.y']:.2f} / "
          f"{e['mode']['bogie2.y']:.2f}, wheelsets {e['mode']['wheelset12.y']:.2f} to "
          f"{e['mode']['wheelset22.y']:.2f}; wheelset yaws "
          f"{min(e['mode'][f'wheelset{k}{i}.yaw'] for k in (1, 2) for i in (1, 2)):.3f}-"
          f"{max(e['mode'][f'wheelset{k}{i}.yaw'] for k in (1, 2) for i in (1, 2)):.3f} "
          "rad per m of y). With free wheels the longitudinal creep forces give no yaw moment "
          "from a lateral displacement (each wheel's spin takes up its rolling-radius "
          "difference), so only the spin creep ties the wheelset's yaw to its lateral "
          "position. Per wheelset "
          "and metre of y, eq 35 gives: the gravitational stiffness W g xi = "
          f"{-t['gravity_lateral_N_per_m'] / 1e6:.2f} MN/m (restoring), the spin creep's "
          f"lateral force -2 C23 chi s = {t['spin_lateral_N_per_m'] / 1e6:.2f} MN/m "
          "(destabilising; s = (gamma_e/r0)(gamma0/r0 - 1/(gamma0 R)) < 0, R1), net "
          f"{(-t['gravity_lateral_N_per_m'] - t['spin_lateral_N_per_m']) / 1e6:.2f} MN/m; "
          "and the spin creep's yaw moment -2 C33 s = "
          f"{t['spin_yaw_moment_N_per_rad_m'] / 1e3:.1f} "
          "kN m per m (k_g(2,1)), which yaws the wheelset so that the lateral creep force "
          "2 C22 chi alpha (k_g(1,2)) pushes it further out. Largest real part at "
          f"{e['speed']:g} m/s with one term changed:", "",
          "| variant | largest real part [1/s] |", "|---|---|"]
    for name, v in e["variants"].items():
        L.append(f"| {name} | {v:+.4f} |")
    L += ["", "Removing either coupling of that loop, or taking eq 35's k_g(1,1) with "
          "gamma0/r0 as printed instead of R1's gamma_e/r0 (which makes the net lateral "
          f"stiffness {e['printed_net_ratio']:.1f} times stiffer), makes the vehicle stable at "
          f"{e['speed']:g} m/s. So the statement turns on R1 and on the small net lateral "
          "stiffness that eq 35 leaves once the spin creep force is read with gamma_e. With "
          "the printed gamma0/r0 the vehicle of Figs 9-10 (K0_bar = 3.6 MN/m, K_x = 10 MN/m, "
          f"C_phi = 0) is stable from {fnum(e['printed']['antiyaw_kx10'][0])} to "
          f"{fnum(e['printed']['antiyaw_kx10'][1])} m/s, but so are the free wheels *without* "
          f"anti-yaw restraint ({fnum(e['printed']['no_antiyaw'][0])} to "
          f"{fnum(e['printed']['no_antiyaw'][1])} m/s), against section 5.1: no reading of "
          "this term satisfies both statements in this model at gamma_e 0.2. The anti-yaw "
          "restraint and K_x = 10 MN/m lower the divergence rate at 30 m/s from "
          f"{fw['no_antiyaw_full']['abscissa'][30.0]:.3f} to "
          f"{fw['antiyaw_kx10_full']['abscissa'][30.0]:.3f} 1/s at gamma_e 0.2 (by stiffening "
          "the yaw that closes the loop) and remove it at the smaller gamma_e, where the spin "
          "creep's yaw moment (C33 and s both grow with gamma_e) is weaker.", "",
          "![Figs 7-10](messouci/fig7_10.png)", "",
          "Figs 7-10's K_x and C_phi range are not printed: K_x = 10 MN/m (the remark), "
          "gamma_e 0.1 and 0.2 as the captions. Second critical speed [m/s] at C_phi = "
          "1e2 / 1e3 / 1e4 / 1e6 N m s/rad (full):", "",
          "| gamma_e | K0_bar = 0 (Figs 7-8) | K0_bar = 3.6 MN/m (Figs 9-10) |", "|---|---|---|"]
    for ge in (0.1, 0.2):
        cells = []
        for name in ("fig7_8", "fig9_10"):
            row = res["maps"][(name, "full")][ge]
            cells.append(" / ".join(fnum(float(np.interp(math.log10(c), np.log10(row["c_phi"]),
                                                         row["second"])))
                                    for c in (1e2, 1e3, 1e4, 1e6)))
        L.append(f"| {ge:g} | {cells[0]} | {cells[1]} |")
    L += ["", "(interpolated on the map's grid in log10 C_phi; '> 400': above the grid). The "
          "anti-yaw restraint raising the second critical speed: see also the effects table "
          "(section 5.2.1 row).", ""]

    # -------------------------------------------------------------- effects
    L += ["## Parameter effects of sections 5.1-5.3 and 6", "",
          "Each row: the paper's statement, the base vehicle (gamma_e = 0.2; section 5.1 rows "
          "with K0_bar = 0, sections 5.2-5.3 with K0_bar = 3.6 MN/m; section 6 with K0_bar = "
          "0), the change, and first / second critical speed [m/s] before -> after. The "
          "damper values the text does not give are C_x = C_y = 1e5 N s/m per axle box. "
          "'Not affected' means within 1 % (5 % for K_y_bar), 'somewhat' 0.5-20 %; otherwise "
          "the direction decides.", "",
          "| section | change | statement (Messouci) | C_phi, K0_bar | full: before -> after | "
          "half: before -> after | |", "|---|---|---|---|---|---|---|"]
    rows = res["effects"]
    for n in range(0, len(rows), len(MODELS)):
        full, half = rows[n], rows[n + 1]
        L.append(f"| {full['section']} | {full['change']} | {full['statement']} | "
                 f"{full['c_phi']:g}, {full['k0'] / 1e6:g} MN/m | "
                 f"{fnum(full['first_base'])} / {fnum(full['second_base'])} -> "
                 f"{fnum(full['first'])} / {fnum(full['second'])}"
                 f"{changes(full)} | "
                 f"{fnum(half['first_base'])} / {fnum(half['second_base'])} -> "
                 f"{fnum(half['first'])} / {fnum(half['second'])} | {yes(full['holds'])}"
                 + ("" if full["holds"] == half["holds"] else f" (half: {yes(half['holds'])})")
                 + " |")
    cy = next(r for r in rows if r["section"] == "5.1.2" and r["model"] == "full"
              and r["change"] == "C_y 0 -> 1e5 N s/m")
    L += ["", f"Section 5.1.2's 'only': C_y also raises the second critical speed by "
          f"{pct(cy['second'], cy['second_base']):+.1f} % at K_x = 5 MN/m, K_y = 7.85 MN/m, "
          f"C_phi = {cy['c_phi']:g} N m s/rad (the row 'the first critical speed is "
          "unchanged'), outside the stated conditions unless K_x = 5 MN/m counts among "
          "\"the lowest values of K_x\"; at K_x = 39 MN/m with K_y = 7.85 MN/m it lowers it.",
          "Section 5.1.4 is printed \"5.1.\" in the extracted text. Section 5.2.4 "
          "(vertical stiffnesses, coupled frequencies 1-1.3 Hz) concerns the vertical group, "
          "decoupled from this lateral model: not checkable here.", ""]
    L += ["## Gravitational stiffness x 10 (section 6)", "",
          "Paper: \"overvaluation of the gravitational rigidity by 10 times leads to a "
          "considerable reduction of the first critical speed. The maximum is about 0.5 m/s. "
          "There is a positive effect on the second critical speed, which is slightly "
          "affected.\" Read: `gravity_factor = 10` (W g xi and W g eps0 gamma0 of eq 35); the "
          "maximum over the Fig. 4 map (K_x = 5 MN/m, K0_bar = 0, gamma_e 0.1-0.3, C_phi "
          f"{GRAVITY_C_PHI[0]:g}-{GRAVITY_C_PHI[-1]:g}, {len(GRAVITY_C_PHI)} points).", "",
          "| gravity | max first critical speed over the map [m/s] | at C_phi [N m s/rad] | per "
          "gamma_e 0.1 / 0.2 / 0.3 |", "|---|---|---|---|"]
    for key, label in (("full_x1", "x 1"), ("full_x10", "x 10")):
        d = g[key]
        L.append(f"| {label} | {fnum(d['max_first'])} | "
                 f"{'-' if math.isnan(d['c_phi_of_max']) else format(d['c_phi_of_max'], '.3g')}"
                 f" | {' / '.join(fnum(v) for v in d['per_conicity'].values())} |")
    L += ["", f"With x 10 the vehicle is stable already at {SPEEDS[0]:g} m/s wherever it is "
          "stable at all: the reduction holds, more than \"to a maximum of about 0.5 m/s\" "
          "(ours: below the grid). The second critical speed rises strongly, not slightly "
          "(effects table, section 6 rows). The larger gravitational stiffness is the restoring "
          "term of the free-wheel explanation above: it outweighs the spin creep's "
          "destabilising lateral force, which is what the first (static) branch is.", ""]

    # -------------------------------------------------------------- readings, not checkable
    L += ["## Readings", "",
          "The readings of the printed equations that `messouci.py` makes (`messouci.READINGS`):",
          ""]
    L += [f"- {r}" for r in ms.READINGS]
    L += ["- (this report) K0_bar = 0 for Figs 4-5 (above); C_x = C_y = 1e5 N s/m as 'a "
          "damper'; Fig. 3's C_phi1 values 1e3-5e5 N m s/rad; Figs 7-10 at K_x = 10 MN/m.", "",
          "## Not checkable from the extracted text", "",
          "- Every curve of Figs 2-10: the extracted text has the captions only; no value is "
          "read off them.",
          "- The 'particular values' of K_x, K_y, C_x, C_y of each figure (R17), the two "
          "C_phi1 of Fig. 3, K0_bar of Figs 2-5 and the C_phi range of Figs 7-10.",
          "- Fig. 2's comparison with the classic vehicle of reference [2] and Fig. 6's \"same "
          "results were obtained in [2]\".",
          "- \"the critical speed is well above the current traffic speeds\" and \"frankly too "
          "high\": no speed given.",
          "- \"K_x >= 5 MN/m and K_y = 7.85 MN/m for a satisfactory dynamic behaviour\", the "
          "curving statements (flange contact, wear, skidding, curving performance): curving "
          "is outside this lateral straight-track model.",
          "- Section 5.2.4 (vertical frequencies) and section 5.3.1's remark on the creep "
          "coefficients falling with the mass (ours do: Kalker's at the load W g / 2).",
          "- Critical speeds above 500 km/h (139 m/s) are \"only indicative\" (section 6): "
          "our second branches above that are the linear model's, not a claim.", ""]
    return "\n".join(L)


def falling_from(row: dict) -> float:
    """The smallest grid C_phi [N m s/rad] from which the second branch falls
    monotonically to the grid's end."""
    second = row["second"]
    n = len(second) - 1
    while n > 0 and np.isfinite(second[n - 1]) and second[n - 1] >= second[n]:
        n -= 1
    return float(row["c_phi"][n])


def stable_text(r: ms.CriticalSpeeds, short: bool = False) -> str:
    """The stable speed range of a CriticalSpeeds [m/s], or that there is none."""
    if not stable_range(r):
        return "none" if short else f"unstable at {SPEEDS[0]:g}-{SPEEDS[-1]:g} m/s"
    lo = f"< {SPEEDS[0]:g}" if r.stable_at_start else f"{r.first:.3g}"
    text = f"{lo} to {fnum(r.second)}"
    return text if short else "stable from " + text + " m/s"


def nearest_crossings(cr: list[dict]) -> dict:
    """Per pair the crossing nearest the stated point in log C_phi."""
    out = {}
    for c in cr:
        d = abs(math.log10(c["c_phi"] / ms.PAPER_COMMON_POINT[0]))
        if c["pair"] not in out or d < out[c["pair"]][0]:
            out[c["pair"]] = (d, c)
    return {k: v[1] for k, v in out.items()}


def order_text(m: dict) -> str:
    return "; ".join(f"{o} for C_phi {a:.3g}-{b:.3g}" for a, b, o in order_ranges(m))


def c_phi_for_first(res: dict, speed: float, conicity: float = 0.2) -> float:
    """C_phi [N m s/rad] at which the first critical speed of Fig. 4 (full vehicle) is
    ``speed`` [m/s] (log interpolation on the map)."""
    row = res["maps"][("fig4", "full")][conicity]
    ok = np.isfinite(row["first"]) & row["stable_range"]
    c, f = np.log10(row["c_phi"][ok]), np.log10(row["first"][ok])
    return float(10 ** np.interp(math.log10(speed), f[::-1], c[::-1]))


#: Where ``--assembled`` keeps validation/messouci_vehicle.py's results, so that a later run
#: without it still writes that section (results/ is not tracked).
ASSEMBLED_JSON = ROOT / "results" / "messouci_assembled.json"


def assembled_section(run: bool, plots: Path, workers: int | None = None) -> str:
    """validation/messouci_vehicle.py's section "Our FMU models beside the paper's
    equations": computed when ``run`` (slow: FMU builds, linearisations on Dask workers, two
    co-simulations; saved to ASSEMBLED_JSON), else from ASSEMBLED_JSON if present."""
    import messouci_vehicle as mv   # validation/ is on sys.path as this script's folder
    if run:
        res = mv.compute(workers, ROOT / "results" / "messouci_cosim",
                         progress=sys.stderr.isatty())
        ASSEMBLED_JSON.parent.mkdir(parents=True, exist_ok=True)
        ASSEMBLED_JSON.write_text(json.dumps(res, default=str, indent=1))
    elif ASSEMBLED_JSON.exists():
        res = json.loads(ASSEMBLED_JSON.read_text())
    else:
        return ("## Our FMU models beside the paper's equations\n\nNot in this run: "
                "`python validation/messouci_report.py --assembled` computes it "
                "(`validation/messouci_vehicle.py`).\n")
    mv.plot_cosim(res, plots / "cosim.png")
    return mv.markdown(res)


def _block(text: str, heading: str) -> str:
    """The markdown of ``text`` from the line ``heading`` to the next heading of its level
    or higher (without it)."""
    lines = text.splitlines()
    start = lines.index(heading)
    level = len(heading) - len(heading.lstrip("#"))
    end = next((k for k in range(start + 1, len(lines))
                if lines[k].startswith("#") and
                len(lines[k]) - len(lines[k].lstrip("#")) <= level), len(lines))
    return "\n".join(lines[start + 1:end]).strip()


def validation_section(report: str) -> str:
    """The Messouci section of docs/validation.md: the summary of docs/messouci.md (the
    paper's equations against the paper's statements), the table of our FMU models beside
    the paper's equations and the co-simulated points, taken from the report just written
    (one source of every number)."""
    out = ["## Messouci: full-vehicle lateral stability with controlled-creep wheelsets", "",
           "Generated by `python validation/messouci_report.py --assembled` (with "
           "`validation/messouci_vehicle.py`); the whole report, every figure's conditions, "
           "plots and the readings are in `docs/messouci.md`. Two steps, as for the other "
           "papers: first the paper's own model (Messouci's linear equations as printed, "
           f"`analysis/papers/messouci.py`, readings R1-R{len(ms.READINGS)}) against what "
           "the paper states; "
           "then our FMU models (`scenarios/messouci_*.toml`) on the same data beside those "
           "equations, our contact terms one by one, and two points of the map by "
           "co-simulation. The figures' curves are not in the extracted text: only stated "
           "numbers and trends are compared, none is read off a figure.", "",
           "### The paper's equations against the paper's statements", "",
           _block(report, "## Summary"), ""]
    out += ["### Each figure's conditions and our curves (the paper's equations)", ""]
    for line in report.splitlines():
        if line.startswith(("## Fig", "## Free wheels")):
            block = _block(report, line)
            paragraphs = [b for b in block.split("\n\n") if b.strip()]
            images = [b for b in paragraphs if b.startswith("![")]
            out += [f"**{line[3:]}.** {paragraphs[0]}", ""] + [i + "\n" for i in images]
    out += ["### Not checkable from the extracted text", "",
            _block(report, "## Not checkable from the extracted text"), ""]
    if "## Our FMU models beside the paper's equations" in report:
        ours = _block(report, "## Our FMU models beside the paper's equations")
        intro = ours[ours.index("The third column adds"):]
        intro = intro[:intro.index("\n\n")]
        table = ours[ours.index("| case |"):]
        table = table[:table.index("\n\n")]
        out += ["### Our FMU models beside the paper's equations", "",
                "Linearised assembled vehicle (CoachMessouci, two Y32Bogie, RigidTrack; every "
                "eigenvalue counted, `analysis/stability_map.py`) against the paper's "
                "equations on the same data ('< v': stable already at the grid's lowest "
                "speed). " + intro, "", table, ""]
        for heading in ("### Our contact terms, one by one",
                        "### Two points of the Fig. 4 map by co-simulation"):
            if heading in ours.splitlines():
                out += [heading, "", _block(ours, heading), ""]
    return "\n".join(out)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs",
                    help="folder of messouci.md and messouci/ (default: docs)")
    ap.add_argument("--assembled", action="store_true",
                    help="also run validation/messouci_vehicle.py on our FMU models (slow); "
                         f"without it that section comes from {ASSEMBLED_JSON.name} if present")
    ap.add_argument("--workers", type=int, default=None,
                    help="Dask workers of --assembled (default: railcosim's)")
    args = ap.parse_args(argv)
    t0 = time.process_time()
    res = compute()
    plots = args.out / "messouci"
    plots.mkdir(parents=True, exist_ok=True)
    plot_fig2(res["fig2"], plots)
    plot_fig3(res["fig3"], plots)
    plot_maps(res, ("fig4", "fig4_k0"), plots / "fig4")
    plot_maps(res, ("fig5", "fig5_k0"), plots / "fig5")
    plot_maps(res, ("fig7_8", "fig9_10"), plots / "fig7_10")
    res["summary"] = summary(res)
    runtime = time.process_time() - t0
    res["summary"]["runtime_s"] = runtime
    (plots / "messouci_summary.json").write_text(json.dumps(res["summary"], indent=1,
                                                            default=jnum) + "\n")
    text = markdown(res, runtime).rstrip() + "\n\n"
    ours = assembled_section(args.assembled, plots, args.workers).rstrip() + "\n"
    text += ours
    (args.out / "messouci.md").write_text(text)
    if args.out == ROOT / "docs":
        from sections import write_section   # validation/ is on sys.path (this folder)

        write_section("seed002", validation_section(text))
    print(f"wrote {args.out / 'messouci.md'} and {plots}/ in {runtime:.0f} s CPU")


if __name__ == "__main__":
    main()
