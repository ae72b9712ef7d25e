"""Quasi-static curving: our full model beside the papers' analytic models (regenerates
``docs/curving.md`` and ``docs/curving/*.png``).

    python validation/curving_report.py          # about 3 min on the development machine

* Dumitru et al., R = 1600 m example: the paper's numbers, its eqs 10-15 evaluated by
  ``master.analytic.dumitru_curving``, and ``railcosim curving`` (``master.curving``) on
  our bogie model with the example's data, with Kalker's creep coefficients and with the
  paper's linear ones (f = chi Q).
* Bettaieb 2012, one bogie (its M(5,5)) against the curve radius 100-500 m at 60 km/h with
  the 0.07 rad cant: ``master.analytic.bettaieb_curving`` beside our model with the Table 3
  data.

Our model is the one the FMUs run, on a rigid track (``scenarios/y32_curve_1600m.toml``
with the data overridden), solved for the steady state from its own equations.
"""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path


ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from fmus.common.units import GRAVITY  # noqa: E402
from master import load_scenario  # noqa: E402
from master.analytic import bettaieb_curving as bt  # noqa: E402
from master.analytic import dumitru_curving as dc  # noqa: E402
from master.curving import solve  # noqa: E402
from validation.seed001 import kalker_f11  # noqa: E402

SCENARIO = ROOT / "scenarios" / "y32_curve_1600m.toml"
DOC = ROOT / "docs" / "curving.md"
PLOTS = ROOT / "docs" / "curving"
RADII = (100.0, 150.0, 200.0, 300.0, 500.0)
DUMITRU_SPEED = 10.0  #: [m/s]: the example is quasi-static without centrifugal terms


def dumitru_overrides(p: dc.CurvingBogie, creep: str) -> dict:
    """Our bogie with the example's data; ``creep`` "kalker" or "chi" (f11 = chi Q)."""
    over = {"wheelset.mass": 2000.0, "static.axle_load": 2.0 * p.wheel_load,
            "contact.half_gauge": p.half_gauge, "contact.rolling_radius": p.rolling_radius,
            "contact.conicity": p.conicity, "primary.half_spacing": p.box_half_spacing,
            "axle1.x": p.semi_wheelbase, "axle2.x": -p.semi_wheelbase,
            "primary.stiffness_x": 2.0 * p.stiffness_x,
            "primary.stiffness_y": 2.0 * p.stiffness_y}
    if creep == "chi":
        over["contact.creep_factor"] = p.f_x / kalker_f11(over)
    return over


def bettaieb_overrides(v: bt.Vehicle) -> dict:
    """Our bogie with Bettaieb 2012's Table 3 data (per-box stiffnesses doubled to per
    wheelset; the dead load W of eq 2 as the axle load)."""
    return {"wheelset.mass": v.wheelset_mass, "frame.mass": v.bogie_mass,
            "static.axle_load": v.axle_load, "contact.half_gauge": v.half_gauge,
            "contact.rolling_radius": v.rolling_radius, "contact.conicity": v.conicity,
            "contact.flange_clearance": v.play, "contact.friction": v.mu,
            "contact.creep_law": "johnson-vermeulen", "primary.half_spacing": v.d,
            "axle1.x": v.semi_wheelbase, "axle2.x": -v.semi_wheelbase,
            "primary.stiffness_x": 2.0 * v.kx, "primary.stiffness_y": 2.0 * v.ky}


def ours(radius: float, cant: float, speed: float, over: dict):
    """Our quasi-static state in a LEFT curve, returned as outward-positive numbers."""
    r = solve(load_scenario(SCENARIO), radius, cant, speed, overrides=over)
    w1, w2 = r.wheelsets
    return {"y1": -w1.lateral_m, "y2": -w2.lateral_m, "alpha1": -w1.angle_of_attack_rad,
            "alpha2": -w2.angle_of_attack_rad,
            "flange1": w1.right["flange_normal_force"],
            "Y1_outer": w1.right["guiding_force"], "converged": r.converged,
            "residual": r.residual}


def main() -> None:
    PLOTS.mkdir(parents=True, exist_ok=True)
    p = dc.BOGIE
    ex = dc.example(1600.0, p)
    dum = {c: ours(1600.0, 0.0, DUMITRU_SPEED, dumitru_overrides(p, c))
           for c in ("kalker", "chi")}
    v0 = bt.VEHICLE
    ana = bt.sweep("radius", RADII, v0, flange=True)
    our = [ours(r, -v0.cant, v0.speed, bettaieb_overrides(replace(v0, radius=r)))
           for r in RADII]
    plot_bettaieb(ana, our)
    write_doc(ex, dum, ana, our)
    print(f"wrote {DOC}")


def plot_bettaieb(ana, our) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    axes[0].plot(RADII, 1e3 * ana["y11"], "o--", label="Bettaieb M(5,5), leading")
    axes[0].plot(RADII, [1e3 * o["y1"] for o in our], "o-", label="railcosim, leading")
    axes[0].plot(RADII, [1e3 * o["y2"] for o in our], "s-", label="railcosim, trailing")
    axes[0].set_ylabel("lateral displacement, outwards [mm]")
    axes[1].plot(RADII, 1e3 * ana["alpha11"], "o--", label="Bettaieb M(5,5)")
    axes[1].plot(RADII, [1e3 * o["alpha1"] for o in our], "o-", label="railcosim")
    axes[1].set_ylabel("leading angle of attack [mrad]")
    axes[2].plot(RADII, ana["F11"] / 1e3, "o--", label="Bettaieb F11")
    axes[2].plot(RADII, [o["flange1"] / 1e3 for o in our], "o-",
                 label="railcosim flange normal force")
    axes[2].plot(RADII, [o["Y1_outer"] / 1e3 for o in our], "s-",
                 label="railcosim guiding force Y")
    axes[2].set_ylabel("leading outer wheel [kN]")
    for ax in axes:
        ax.set_xlabel("curve radius Rc [m]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("Bettaieb 2012 Table 3 bogie at 60 km/h, cant 0.07 rad (cf. its Figs 6, 7, 9)",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(PLOTS / "bettaieb_radius.png", dpi=110)
    plt.close(fig)


def _pct(a, b):
    return f"{100 * (a / b - 1):+.0f} %" if b else ""


def write_doc(ex, dum, ana, our) -> None:
    paper, mine = dc.PAPER, ex["paper_abc"]
    lines = [
        "# Quasi-static curving: our model beside the papers",
        "",
        "Regenerated by `python validation/curving_report.py`. *railcosim* is `railcosim "
        "curving` (`master/curving.py`): the steady state of our bogie model (the FMU's "
        "equations: Hertz contact on a cone, Kalker creep saturated, flange, primary "
        "suspension) on a rigid track, solved from its own equations; the analytic columns "
        "are `master/analytic/` (`docs/curving_analytic.md`). Lateral displacements and "
        "angles are given outwards-positive.",
        "",
        "## Dumitru et al., R = 1600 m",
        "",
        f"Our model at {DUMITRU_SPEED:g} m/s without cant (the example has no centrifugal "
        "term), the example's data as overrides (per-box stiffness doubled to per "
        "wheelset); everything the example does not give at our Y32 defaults.",
        "",
        "| quantity | paper | eqs 10-15 with the paper's A, C | railcosim, Kalker creep | "
        "railcosim, f = chi Q |",
        "|---|---|---|---|---|",
    ]
    for key, name, scale, unit in (("yc1", "y1", 1e3, "mm"), ("yc2", "y2", 1e3, "mm"),
                                   ("alpha1", "alpha1", 1e3, "mrad")):
        pv = paper[key] * scale
        mv = mine[key] * scale
        k, c = dum["kalker"][name] * scale, dum["chi"][name] * scale
        if key == "alpha1":
            pv, mv = -pv, -mv          # the paper's alpha1 < 0 is towards the outer rail
        lines.append(f"| {key} [{unit}] | {pv:.3f} | {mv:.3f} | {k:.3f} ({_pct(k, pv)}) | "
                     f"{c:.3f} ({_pct(c, pv)}) |")
    lines.append(f"| alpha2 [mrad] | {1e3 * paper['alpha1']:.3f} (= -alpha1) | "
                 f"{-1e3 * mine['alpha2']:.3f} | {1e3 * dum['kalker']['alpha2']:.3f} | "
                 f"{1e3 * dum['chi']['alpha2']:.3f} |")
    lines += [
        "",
        "Our leading wheelset runs "
        f"{_pct(dum['kalker']['y1'], paper['yc1'])} (Kalker) and "
        f"{_pct(dum['chi']['y1'], paper['yc1'])} (f = chi Q) from the paper's 7.06 mm, its "
        f"angle of attack {_pct(dum['kalker']['alpha1'], -paper['alpha1'])} and "
        f"{_pct(dum['chi']['alpha1'], -paper['alpha1'])}: outside the 15 % the issue asks "
        "for the displacement. The analytic model has linear creep, no spin creep, no "
        "gravitational stiffness and a massless frame, and its two wheelsets yaw by the "
        "same angle either way (alpha2 = -alpha1); ours keeps the cone's contact angle "
        "(arctan 0.15) with its gravitational stiffness and spin creep, and the frame. "
        "Stronger creep (Kalker's is 2.3 times chi Q) steers with less lateral "
        "displacement, which is the direction of the change between our two columns.",
        "",
        "## Bettaieb 2012, one bogie (M(5,5)) against the radius",
        "",
        "60 km/h, cant 0.07 rad (outer rail up), Table 3 data; both models with "
        "Johnson-Vermeulen saturation, mu = 0.3 and the flange at the 10 mm play. "
        "Uncompensated acceleration V^2/Rc - g 0.07 (Bettaieb's eq 2; ours with cos and sin "
        "of the cant).",
        "",
        "| Rc [m] | y11 M(5,5) [mm] | y11 railcosim [mm] | y12 railcosim [mm] | alpha11 "
        "M(5,5) [mrad] | alpha11 railcosim [mrad] | F11 M(5,5) [kN] | flange N railcosim "
        "[kN] | Y outer railcosim [kN] | a_nc [m/s2] |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for k, r in enumerate(RADII):
        o = our[k]
        a_nc = bt.VEHICLE.speed ** 2 / r - GRAVITY * bt.VEHICLE.cant
        lines.append(
            f"| {r:g} | {1e3 * ana['y11'][k]:.2f} | {1e3 * o['y1']:.2f} | {1e3 * o['y2']:.2f} "
            f"| {1e3 * ana['alpha11'][k]:.2f} | {1e3 * o['alpha1']:.2f} | "
            f"{ana['F11'][k] / 1e3:.1f} | {o['flange1'] / 1e3:.1f} | {o['Y1_outer'] / 1e3:.1f}"
            f" | {a_nc:.3f} |")
    lines += [
        "",
        "Both put the leading wheelset on its flange in the sharp curves (the analytic "
        "model at 100 and 150 m, ours up to 200 m) and agree on its displacement within "
        "15 % at every radius; the leading angle of attack differs by a factor 1.6 to 8, "
        "ours the smaller, and the flange forces by up to 17 % where both are in contact. "
        "The differences come from what the analytic model leaves out or reads "
        "differently (`docs/curving_analytic.md`): its "
        "wheelset is a cone of 0.025 rad with an equivalent conicity of 0.2 in the "
        "kinematics (ours is a cone of conicity 0.2 throughout, so its contact angle and "
        "gravitational stiffness are eight times larger), a lateral flange 'force' at a "
        "rigid play (ours is a Hertz contact at 70 deg, whose normal force is the larger "
        "number and whose lateral guiding force Y the comparable one), and no spin creep.",
        "",
        "![bettaieb_radius](curving/bettaieb_radius.png)",
        "",
    ]
    DOC.write_text("\n".join(lines))


if __name__ == "__main__":
    main()
