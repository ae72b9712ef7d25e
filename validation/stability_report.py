"""Linear stability report: regenerates ``docs/stability.md`` and ``docs/stability/*.png``.

    python validation/stability_report.py          # about 3.5 min on the development machine

* The Y32 bogie of Mazilu 2009 with the seed 001 scenario's contact (``SEED001``: eq 18 on
  the linearised S1002/UIC 60 geometry, our 3-D creepage terms on) on the elastic and on a
  rigid track: eigenvalues against speed (the damping ratio and frequency of the least
  damped modes, Mazilu's Fig 6) and the linear critical speed, beside the paper's 69.6 m/s
  and about 5 Hz.
* How the critical speed and frequency move with the creep coefficients
  (``contact.creep_factor``) and the conicity (``contact.conicity``) on that contact, the
  elastic track's static preload matched to the bogie in every variant.
* Our eigenvalue analysis of the Dumitru et al. bogie data (on the bogie's default contact,
  ``BOGIE_DEFAULT``: the cone with Kalker's spin creep), beside the analytic hunting
  model of ``railcosim.analysis.papers.dumitru_hunting`` (``docs/dumitru_hunting.md``).
* Two stability maps (``railcosim.analysis.stability_map``, every eigenvalue, every
  boundary along speed): the seed 001 Y32 over the conicity, and the Dumitru et al. bogie
  over its primary lateral stiffness k_y between the printed value and the one of the
  stated k_y*, beside the analytic model's critical speed.
* Our contact term by term against Mazilu 2009's: from the paper's model (eq 18 without
  spin, the linearised profile, none of our 3-D terms) through the seed 001 scenario (the
  3-D terms added) and spin creep to the bogie's default parameters (the cone), one term at
  a time, the linear critical speed after each on the rigid and the elastic track
  (``contact_terms``); also written as the ``contact_terms`` section of
  ``docs/validation.md``.

Every configuration is stated in full here (``PAPER_MODEL``, ``SEED001``,
``BOGIE_DEFAULT``), none taken from what the scenario file happens to set; ``main`` checks
that ``SEED001`` is what the scenario sets and ``BOGIE_DEFAULT`` what the bogie defaults to,
so the labels stay true.

Everything is computed by ``railcosim.analysis.stability`` on the same model equations the FMUs run.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from railcosim.master import load_scenario  # noqa: E402
from railcosim.master.errors import ScenarioError  # noqa: E402
from railcosim.analysis import stability_map as sm  # noqa: E402
from railcosim.analysis.papers import dumitru_hunting  # noqa: E402
from railcosim.fmus.bogie.model import Y32BogieModel  # noqa: E402
from railcosim.analysis.stability import (analyse, critical_speed, parse_range,  # noqa: E402
                                          write)
from validation.sections import write_section  # noqa: E402
from validation.seed001 import apply, kalker_f11, rigid_track  # noqa: E402

BASE = ROOT / "scenarios" / "y32_defect_2.1mm.toml"
DOC = ROOT / "docs" / "stability.md"
PLOTS = ROOT / "docs" / "stability"
SPEEDS = parse_range("30:100:2.5")
CREEP = (0.5, 0.7, 1.0, 1.3)
CONICITY = (0.05, 0.10, 0.124, 0.15, 0.20)
PAPER_VC, PAPER_F = 69.6, 5.0

#: The 3-D contact terms of ours beyond Mazilu 2009 eqs 16-18 that a parameter switches off
#: (``railcosim.fmus.bogie.contact_forces``, "Terms"); spin is the creep law's.
TERM_SWITCHES = {
    "contact.roll_rate_creepage": "the roll rate r phi' in the lateral creepage",
    "contact.contact_plane_projection": "the contact-plane projection of the lateral "
                                        "creepage (cos d, and the vertical slip times sin d)",
    "contact.lateral_force_load_transfer": "the load transfer by the moment r Y of the "
                                           "lateral forces (roll equation)",
}
#: The linearised geometry of the seed 001 scenarios: the paper's equivalent conicity 0.124,
#: the centred contact angle delta0 [rad] of S1002 on UIC 60 1:40 at 1435 mm, UIC 60's
#: crown radius R' [m]; its contact angle turns with the shift as a real profile's does (a
#: gravitational stiffness)
LINEARISED = {"contact.profile": "linearised", "contact.conicity": 0.124,
              "contact.contact_angle": 0.0243, "contact.rail_profile_radius": 0.3}
#: the pure cone of the same conicity (the bogie's default profile: no gravitational stiffness)
CONE = {"contact.profile": "conical", "contact.conicity": 0.124,
        "contact.rail_profile_radius": 0.3}
ALL_TERMS = {k: True for k in TERM_SWITCHES}
NO_TERMS = {k: False for k in TERM_SWITCHES}
#: Mazilu 2009's contact in our model: eq 18 exactly (no spin, one creepage coefficient kappa
#: = (f11 + f22) / (2 N) from Kalker) on the linearised geometry, none of our 3-D terms
PAPER_MODEL = {"contact.creep_law": "mazilu-eq18", **LINEARISED, **NO_TERMS}
#: the seed 001 scenarios' contact (scenarios/y32_defect_2.1mm.toml): the paper's model with
#: our three 3-D terms
SEED001 = {**PAPER_MODEL, **ALL_TERMS}
#: the Y32Bogie FMU's own defaults: the cone, Kalker's f11, f22, f23 with spin saturated by
#: eq 18's form, every 3-D term
BOGIE_DEFAULT = {"contact.creep_law": "kalker-eq18", **CONE, **ALL_TERMS}
#: creep laws with spin of the term-by-term table (the first is the bogie's default)
SPIN_LAWS = ("kalker-eq18", "polach")
TERM_SPEEDS = parse_range("40:100:2.5")
#: the conicity map of the seed 001 Y32: values (a, b, n) and speeds [m/s]
MAP_CONICITY = (0.05, 0.4, 8)
MAP_SPEEDS = parse_range("20:130:5")
#: the Dumitru et al. map: n values of k_y (log) from the stated k_y*'s to the printed one
DUMITRU_MAP_N = 8
DUMITRU_SPEEDS = parse_range("2:150:4")
MAP_WORKERS = 2  #: Dask worker processes of the maps


def y32(overrides: dict | None = None, on_rigid: bool = False):
    sc = load_scenario(BASE)
    if overrides:
        apply(sc, {"bogie": overrides})
    return rigid_track(sc) if on_rigid else sc


def dumitru_overrides(b) -> dict:
    """Our bogie parameters for the Dumitru et al. data (docs/dumitru_hunting.md): stiffness
    per wheelset = 2 x per axle box, no lateral and longitudinal damping (the paper has
    none)."""
    return {"wheelset.mass": b.wheelset_mass, "wheelset.roll_yaw_inertia": b.yaw_inertia,
            "static.axle_load": 2.0 * b.wheel_load, "contact.half_gauge": b.half_gauge,
            "contact.rolling_radius": b.rolling_radius, "contact.conicity": b.conicity,
            "primary.half_spacing": b.box_half_spacing,
            "axle1.x": b.semi_wheelbase, "axle2.x": -b.semi_wheelbase,
            "primary.stiffness_x": 2.0 * b.stiffness_x, "primary.damping_x": 0.0,
            "primary.damping_y": 0.0}


def check_labels() -> None:
    """``SEED001`` is what the seed 001 scenario sets and ``BOGIE_DEFAULT`` what the bogie
    defaults to (the table's labels say so); a ScenarioError names the first that is not."""
    own = load_scenario(BASE).component("bogie").parameters
    defaults = Y32BogieModel({}).parameter_values()
    for name, config, actual in (("the seed 001 scenario", SEED001, {**defaults, **own}),
                                 ("the bogie's default parameters", BOGIE_DEFAULT, defaults)):
        for key, value in config.items():
            got = actual.get(key)
            if key == "contact.creep_law":
                got = Y32BogieModel({key: got}).contact.summary()["creep_law_canonical"]
            if got != value:
                raise ScenarioError(f"{key} = {got!r} in {name} ({BASE.name}), not the "
                                    f"{value!r} validation/stability_report.py labels it with")


def main() -> None:
    check_labels()
    PLOTS.mkdir(parents=True, exist_ok=True)
    elastic = analyse(y32(SEED001), SPEEDS, n_modes=4)
    write(elastic, PLOTS, "Y32 (Mazilu 2009) on the elastic track, the seed 001 contact "
                          "(eq 18 on the linearised profile): cf. Mazilu's Fig 6")
    (PLOTS / "stability.png").replace(PLOTS / "y32_elastic.png")
    (PLOTS / "stability.csv").replace(PLOTS / "y32_elastic.csv")
    (PLOTS / "stability.json").unlink()
    on_rigid = analyse(y32(SEED001, on_rigid=True), SPEEDS, n_modes=1)
    variants = []
    for f in CREEP:
        r = analyse(y32({**SEED001, "contact.creep_factor": f}), SPEEDS, n_modes=1)
        variants.append(("contact.creep_factor", f, r))
    for g in CONICITY:
        r = analyse(y32({**SEED001, "contact.conicity": g}), SPEEDS, n_modes=1)
        variants.append(("contact.conicity", g, r))
    plot_variants(variants)
    dumitru = dumitru_rows()
    maps = {"conicity": conicity_map(variants), "dumitru": dumitru_map()}
    terms = contact_terms()
    write_doc(elastic, on_rigid, variants, dumitru, terms, maps)
    print(f"wrote {DOC}")
    write_section("contact_terms", "\n".join(terms_section(terms)))
    print("wrote the contact_terms section of docs/validation.md")


def linear_point(overrides: dict, on_rigid: bool) -> tuple[float | None, float | None]:
    """Linear critical speed [m/s] and frequency [Hz] of the Y32 with these bogie
    overrides (None, None: no crossing in TERM_SPEEDS)."""
    try:
        return critical_speed(y32(overrides, on_rigid), TERM_SPEEDS)
    except ScenarioError:
        return None, None


def both_tracks(overrides: dict) -> dict:
    """``linear_point`` on the rigid and on the elastic track."""
    return {"rigid": linear_point(overrides, True), "elastic": linear_point(overrides, False)}


def _angle(config: dict) -> float:
    """Centred contact angle delta0 [rad] of a contact configuration."""
    return Y32BogieModel(config).contact.summary()["contact_angle"]


def term_steps(spin_law: str) -> list[tuple[str, dict]]:
    """From Mazilu 2009's model to the bogie's default parameters, one term at a time:
    (label, the overrides the step adds).  After the 3-D terms it is the seed 001 scenario
    (``SEED001``); after the cone with ``kalker-eq18`` the bogie's defaults
    (``BOGIE_DEFAULT``)."""
    g = LINEARISED
    names = list(TERM_SWITCHES.items())
    steps = [("Mazilu 2009's model: eq 18 (`mazilu-eq18`: no spin, one kappa), linearised "
              f"profile (gamma_e {g['contact.conicity']:g}, delta0 "
              f"{g['contact.contact_angle']:g} rad, R' {g['contact.rail_profile_radius']:g} "
              "m), none of our 3-D terms", dict(PAPER_MODEL))]
    steps += [(f"+ {text}", {name: True}) for name, text in names[:-1]]
    name, text = names[-1]
    steps += [(f"+ {text}: **the seed 001 scenario** (`{BASE.name}`)", {name: True}),
              ("+ spin creep, the columns' law (`kalker-eq18`: Kalker's f11, f22, f23 "
               "saturated by eq 18's form; `polach`: Polach 2005)",
               {"contact.creep_law": spin_law}),
              (f"+ the cone for the linearised profile (no gravitational stiffness, delta0 "
               f"{_angle(LINEARISED):.4f} -> {_angle(CONE):.4f} rad, the Hertz ellipse of a "
               f"cone on the {CONE['contact.rail_profile_radius']:g} m crown)"
               + f"; in the `{SPIN_LAWS[0]}` columns **the bogie's default parameters**",
               dict(CONE))]
    return steps


def contact_terms() -> dict:
    """The linear critical speeds of the term-by-term tables (``terms_section``)."""
    chains, done = {}, {}
    for law in SPIN_LAWS:
        over, rows = {}, []
        for label, add in term_steps(law):
            over.update(add)
            key = tuple(sorted(over.items()))
            if key not in done:         # the steps before spin are the same for every law
                done[key] = both_tracks(over)
            rows.append((label, done[key]))
        chains[law] = rows
    if chains[SPIN_LAWS[0]][len(TERM_SWITCHES)][1] != done[tuple(sorted(SEED001.items()))]:
        raise AssertionError("the seed 001 row of the term table is not SEED001")
    # each term alone: added to the paper's model, removed from the seed 001 scenario (the
    # 3-D terms) and from the bogie's defaults, rigid and elastic track
    paper_with = {"kalker-eq18": {"contact.creep_law": "kalker-eq18"},
                  "polach": {"contact.creep_law": "polach"},
                  **{k: {k: True} for k in TERM_SWITCHES},
                  "three": dict(ALL_TERMS), "conical": dict(CONE)}
    seed_without = {**{k: {k: False} for k in TERM_SWITCHES}, "three": dict(NO_TERMS)}
    default_without = {"kalker-eq18": {"contact.creep_law": "mazilu-eq18"},
                       **{k: {k: False} for k in TERM_SWITCHES},
                       "three": dict(NO_TERMS), "conical": dict(LINEARISED)}
    alone = []
    for key, add in paper_with.items():
        alone.append({
            "term": key, "paper_with": both_tracks({**PAPER_MODEL, **add}),
            "seed_without": (both_tracks({**SEED001, **seed_without[key]})
                             if key in seed_without else None),
            "default_without": (both_tracks({**BOGIE_DEFAULT, **default_without[key]})
                                if key in default_without else None)})
    profiles = {"linearised": Y32BogieModel(LINEARISED).contact.summary(),
                "conical": Y32BogieModel(CONE).contact.summary()}
    law0 = SPIN_LAWS[0]
    return {"chains": chains, "alone": alone, "profiles": profiles,
            "paper": chains[law0][0][1], "seed001": done[tuple(sorted(SEED001.items()))],
            "seed001_spin": {law: chains[law][len(TERM_SWITCHES) + 1][1]
                             for law in SPIN_LAWS},
            "default": chains[law0][-1][1],
            "cone_eq18": linear_point({"contact.creep_law": "mazilu-eq18", **CONE,
                                       **ALL_TERMS}, False),
            "cone_eq18_rigid": linear_point({"contact.creep_law": "mazilu-eq18", **CONE,
                                             **ALL_TERMS}, True),
            "cone_eq18_rigid_no_terms": linear_point(
                {"contact.creep_law": "mazilu-eq18", **CONE, **NO_TERMS}, True),
            # Kalker's spin moment (an option, off by default), elastic track: (off, on)
            "spin_moment": {
                name: tuple(linear_point({**base, "contact.spin_moment": on}, False)[0]
                            for on in (False, True))
                for name, base in (("default", BOGIE_DEFAULT),
                                   ("linearised", {**SEED001,
                                                   "contact.creep_law": "kalker-eq18"}))}}


def _speed(v):
    return "none in 40-100" if v is None else f"{v:.2f}"


def _freq(f):
    return "" if f is None else f"{f:.2f}"


def _versus_paper(v):
    return "" if v is None else pct(v, PAPER_VC)


def _change(v, ref):
    return "" if v is None or ref is None else f"{v - ref:+.2f}"


def _row(label: str, point: tuple, track: str) -> str:
    v, f = point     # the paper's figure is the elastic track's: no comparison on the rigid
    versus = _versus_paper(v) if track == "elastic" else ""
    return f"| {label}, {track} track | {_speed(v)} | {_freq(f)} | {versus} |"


def _pair_change(pair: tuple) -> str:
    """Signed change [m/s] from the first speed of ``pair`` to the second ("" if missing)."""
    off, on = pair
    return "" if off is None or on is None else f"{on - off:+.2f}"


def terms_section(t: dict) -> list[str]:
    """Markdown of the term-by-term comparison (docs/validation.md and docs/stability.md)."""
    g = LINEARISED
    geometry = (f"gamma_e {g['contact.conicity']:g}, delta0 {g['contact.contact_angle']:g} "
                f"rad, R' {g['contact.rail_profile_radius']:g} m")
    seed, default, paper = t["seed001"], t["default"], t["paper"]
    lines = [
        "## Mazilu 2009: our contact term by term",
        "",
        "Regenerated by `python validation/stability_report.py` (also in "
        "`docs/stability.md`). Linear critical speeds of the Y32 "
        f"(`scenarios/{BASE.name}` with every contact parameter set as each row says, "
        "`railcosim.analysis.stability`, the elastic track's static preload matched to the "
        "bogie in every variant). Mazilu 2009 writes the contact forces (eqs 16-17) and a "
        "creep law without spin (eq 18), not the creepages; its linear model (eq 19) is not "
        "written out. The seed 001 scenarios run the paper's creep law (`contact.creep_law "
        "= \"mazilu-eq18\"`) on the linearised geometry of a real profile pair "
        f"(`contact.profile = \"linearised\"`, {geometry}: S1002 on UIC 60's centred contact "
        "angle and crown), and keep three 3-D terms of our contact "
        "(`fmus/bogie/contact_forces.py`, \"Terms\") beyond the paper's, which a parameter "
        "switches off: "
        + "; ".join(f"{text} (`{name}`)" for name, text in TERM_SWITCHES.items())
        + ". Of these the paper's nonlinear model writes the last, r (Y_i1 + Y_i2) in the "
        "roll equation (eq 10); whether its linear model keeps it is not said. The bogie "
        "FMU's own defaults differ further: spin creep with Kalker's separate f11, f22 and "
        "f23 (`contact.creep_law = \"kalker-eq18\"`, or Polach 2005 with `polach`) and a pure "
        "cone (`contact.profile = \"conical\"`), whose contact angle does not turn with the "
        "shift (dY/dy = 0: no gravitational stiffness), where the paper's S78 profile and "
        "the linearised one have W / ((R - R') cos^3 delta0). Both models have the normal "
        "force's lateral component and the creep force's vertical one (eqs 16-17), the rail "
        "roll in the contact angle and the gyroscopic coupling (eqs 10-11); ours replaces "
        "the paper's rigid contact constraint by stiff Hertz springs (not switchable; its "
        "modes are at hundreds of Hz); Kalker's spin moment (f23 xi_y - f33 phi) is ours "
        "only, as an option off by default (`contact.spin_moment`: "
        f"{_pair_change(t['spin_moment']['default'])} m/s on the bogie's defaults, "
        f"{_pair_change(t['spin_moment']['linearised'])} m/s with kalker-eq18 on the seed 001 "
        "geometry, elastic track; `docs/bogie.md`).",
        "",
        f"| | linear critical speed [m/s] | frequency [Hz] | against Mazilu's {PAPER_VC} m/s |",
        "|---|---|---|---|",
        f"| Mazilu 2009 (elastic track) | {PAPER_VC} | about {PAPER_F:g} | |",
        _row("the paper's model in ours (`mazilu-eq18`, linearised, no 3-D term)",
             paper["elastic"], "elastic"),
        _row("**the seed 001 scenario** (`mazilu-eq18`, linearised, every 3-D term)",
             seed["elastic"], "elastic"),
        _row("the seed 001 scenario", seed["rigid"], "rigid"),
    ]
    for law in SPIN_LAWS:
        lines.append(_row(f"the seed 001 geometry and 3-D terms with `{law}` (spin creep)",
                          t["seed001_spin"][law]["elastic"], "elastic"))
    lines += [
        _row("the paper's creep law on the cone (`mazilu-eq18`, cone, every 3-D term)",
             t["cone_eq18"], "elastic"),
        _row("**the bogie's default parameters** (`kalker-eq18`, cone, every 3-D term)",
             default["elastic"], "elastic"),
        _row("the bogie's default parameters", default["rigid"], "rigid"),
        "",
        "From the paper's model to the bogie's default parameters, one term added at a time "
        "(each row keeps the terms above it; the change is from the row above, on the same "
        "track): first our three 3-D terms (which make the seed 001 scenario), then spin "
        "creep, then the cone. The spin step differs between the column groups: Kalker's "
        "coefficients saturated by eq 18's form (`kalker-eq18`, the bogie's default; its "
        "last row is the bogie's default parameters) or Polach 2005 (`polach`).",
        "",
        "| step | " + " | ".join(
            f"`{law}`: rigid [m/s] | [Hz] | change | elastic [m/s] | [Hz] | change"
            for law in SPIN_LAWS) + " |",
        "|---|" + "---|---|---|---|---|---|" * len(SPIN_LAWS),
    ]
    chains = [t["chains"][law] for law in SPIN_LAWS]
    for k, (label, _) in enumerate(chains[0]):
        cells = []
        for rows in chains:
            point = rows[k][1]
            for track in ("rigid", "elastic"):
                v, f = point[track]
                prev = rows[k - 1][1][track][0] if k else None
                cells.append(f"{_speed(v)} | {_freq(f)} | {_change(v, prev)}")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    names = {"kalker-eq18": "spin creep, Kalker's f11, f22, f23 (`kalker-eq18`)",
             "polach": "spin creep, Polach 2005 (`polach`)",
             **{k: f"{text} (`{k}`)" for k, text in TERM_SWITCHES.items()},
             "three": "the three 3-D terms together",
             "conical": "the cone instead of the linearised profile (no gravitational "
                        f"stiffness, delta0 {_angle(CONE):.4f} rad, its Hertz ellipse)"}
    cr, ce = t["cone_eq18_rigid"][0], t["cone_eq18_rigid_no_terms"][0]
    lines += [
        "",
        "Each term alone: its change of the critical speed [m/s] added to the paper's model "
        f"(rigid track {_speed(paper['rigid'][0])} m/s, elastic "
        f"{_speed(paper['elastic'][0])} m/s), removed from the seed 001 scenario (rigid "
        f"{_speed(seed['rigid'][0])} m/s, elastic {_speed(seed['elastic'][0])} m/s; it has "
        "no spin creep and no cone) and removed from the bogie's default parameters (rigid "
        f"{_speed(default['rigid'][0])} m/s, elastic {_speed(default['elastic'][0])} m/s; "
        "spin creep removed means `mazilu-eq18`, the cone removed the linearised profile "
        f"of {geometry}). The terms do not add up: they interact, most with the creep law "
        "and the profile. With the paper's creep law on the cone the three 3-D terms "
        f"together change the rigid-track critical speed by {_change(cr, ce)} m/s "
        f"({_speed(ce)} -> {_speed(cr)} m/s).",
        "",
        "| term | added to the paper's model: rigid | elastic | removed from the seed 001 "
        "scenario: rigid | elastic | removed from the bogie's defaults: rigid | elastic |",
        "|---|---|---|---|---|---|---|",
    ]
    for a in t["alone"]:
        cells = []
        for key, ref in (("paper_with", paper), ("seed_without", seed),
                         ("default_without", default)):
            for track in ("rigid", "elastic"):
                point = a[key]
                cells.append("" if point is None
                             else _change(point[track][0], ref[track][0]))
        lines.append(f"| {names[a['term']]} | " + " | ".join(cells) + " |")
    lin, cone = t["profiles"]["linearised"], t["profiles"]["conical"]
    lines += [
        "",
        "The profile step changes more than the gravitational stiffness: the contact angle "
        "(the static spin creepage sin(delta0) / r0 grows with it) and the Hertz ellipse, "
        "hence Kalker's coefficients and eq 18's kappa (the linearised profile's concave "
        "wheel conforms to the rail crown: a wider ellipse, larger f11 and f22). At the "
        "static wheel load:",
        "",
        "| profile | delta0 [rad] | gravitational stiffness [MN/m] | semi-axes a, b [mm] | "
        "f11 [MN] | f22 [MN] | f23 [kN m] | kappa of eq 18 [1] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, s in ((f"linearised ({geometry}; the seed 001 scenario)", lin),
                    (f"cone (conicity {CONE['contact.conicity']:g} on the "
                     f"{CONE['contact.rail_profile_radius']:g} m crown; the "
                     "bogie's default)", cone)):
        a, b = s["semi_axes"]
        lines.append(f"| {name} | {s['contact_angle']:.4f} | "
                     f"{s['gravitational_stiffness'] / 1e6:.3f} | {1e3 * a:.2f}, {1e3 * b:.2f}"
                     f" | {s['f11'] / 1e6:.2f} | {s['f22'] / 1e6:.2f} | {s['f23'] / 1e3:.2f} | "
                     f"{s['kappa']:.1f} |")
    lines.append("")
    return lines


def stated_stiffness_y(b) -> float:
    """k_y per axle box [N/m] whose condensed k_y* is the stated 1.481 MN/m."""
    kxb2 = b.stiffness_x * b.box_half_spacing ** 2
    a2 = b.semi_wheelbase ** 2
    return b.equivalent_stiffness * kxb2 / (kxb2 - b.equivalent_stiffness * a2)


def dumitru_scenario(b):
    """The Dumitru et al. bogie on the rigid track, the bogie's default contact, Kalker's
    creep (the overrides of ``dumitru_rows``' Kalker-creep cases)."""
    sc = rigid_track(load_scenario(BASE))
    sc.component("bogie").parameters.update({**BOGIE_DEFAULT, **dumitru_overrides(b)})
    return sc


def conicity_map(variants) -> dict:
    """The seed 001 Y32 (elastic track) mapped over ``contact.conicity`` against speed,
    beside the critical speeds of the conicity variants (least damped mode above 1 Hz)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    a, b, n = MAP_CONICITY
    m = sm.stability_map(y32(SEED001), "bogie.contact.conicity", np.linspace(a, b, n),
                         MAP_SPEEDS, "bogie", "speed", scale="linear", workers=MAP_WORKERS,
                         progress=False)
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    sm.plot(m, None, "Y32 on the elastic track, the seed 001 contact: stability map over "
                     "the conicity (every eigenvalue)", ax=ax)
    vs = [(v, r.critical_speed) for name, v, r in variants
          if name == "contact.conicity" and r.critical_speed is not None]
    ax.plot(*zip(*vs), "x", color="C1", ms=8, label="conicity variants (table above)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(PLOTS / "y32_conicity_map.png", dpi=110)
    plt.close(fig)
    return {"map": m, "variants": vs}


def dumitru_map() -> dict:
    """The Dumitru et al. bogie (rigid track, Kalker creep) mapped over its lateral primary
    stiffness per wheelset, 2 k_y, from the stated k_y*'s k_y to the printed k_y (log),
    beside the analytic model's lowest critical speed with the same k_y."""
    import dataclasses

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    b = dumitru_hunting.DumitruBogie()
    lo, hi = 2.0 * stated_stiffness_y(b), 2.0 * b.stiffness_y
    values = np.geomspace(lo, hi, DUMITRU_MAP_N)
    m = sm.stability_map(dumitru_scenario(b), "bogie.primary.stiffness_y", values,
                         DUMITRU_SPEEDS, "bogie", "speed", scale="log",
                         workers=MAP_WORKERS, progress=False)
    f11 = kalker_f11(dumitru_overrides(b))
    analytic = []
    for k2 in np.geomspace(lo, hi, 40):
        d = dataclasses.replace(b, stiffness_y=0.5 * k2, creep_ratio=f11 / b.wheel_load)
        d = dataclasses.replace(d, equivalent_stiffness=d.equivalent_stiffness_formula())
        analytic.append((k2, dumitru_hunting.lowest_critical_speed(d)[0]))
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    sm.plot(m, None, "Dumitru et al. bogie, rigid track, Kalker creep: stability map over "
                     "k_y (every eigenvalue)", ax=ax)
    ax.plot(*zip(*analytic), "--", color="k", lw=1,
            label="analytic model (kept reading), same k_y and f11")
    ax.set_xlabel("primary.stiffness_y: 2 k_y per wheelset [N/m]")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(PLOTS / "dumitru_stiffness_map.png", dpi=110)
    plt.close(fig)
    return {"map": m, "analytic": analytic}


def dumitru_rows() -> list[dict]:
    """Our critical speed for the Dumitru data beside the analytic model with the same
    k_y* and creep coefficient (the kept sign reading)."""
    import dataclasses

    b = dumitru_hunting.DumitruBogie()
    ky_stated = stated_stiffness_y(b)
    speeds = DUMITRU_SPEEDS
    f11 = kalker_f11(dumitru_overrides(b))
    out = []
    for label, ky, chi_creep, frame in (
            ("k_y printed (k_y* 5.44 MN/m), Kalker creep", b.stiffness_y, False, None),
            ("k_y printed, f11 = chi Q", b.stiffness_y, True, None),
            ("stated k_y* (1.481 MN/m), Kalker creep", ky_stated, False, None),
            ("stated k_y*, f11 = chi Q", ky_stated, True, None),
            ("stated k_y*, f11 = chi Q, 20 kg frame", ky_stated, True, 20.0)):
        over = {"primary.stiffness_y": 2.0 * ky}
        if chi_creep:
            over["contact.creep_factor"] = b.creep_coefficient / f11
        if frame:
            over.update({"frame.mass": frame, "frame.roll_inertia": frame,
                         "frame.pitch_inertia": frame, "frame.yaw_inertia": frame})
        sc = dumitru_scenario(b)
        sc.component("bogie").parameters.update(over)
        ours = analyse(sc, speeds, n_modes=1)
        analytic = dataclasses.replace(
            b, stiffness_y=ky, equivalent_stiffness=b.equivalent_stiffness_formula()
            if ky == b.stiffness_y else b.equivalent_stiffness,
            creep_ratio=b.creep_ratio if chi_creep else f11 / b.wheel_load)
        vc, omega = dumitru_hunting.lowest_critical_speed(analytic)
        out.append({"case": label, "ours_vc": ours.critical_speed,
                    "ours_f": ours.critical_frequency, "analytic_vc": vc,
                    "analytic_omega": omega})
    return out


def plot_variants(variants) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, name, label in ((axes[0], "contact.creep_factor", "creep factor on Kalker [1]"),
                            (axes[1], "contact.conicity", "conicity [1]")):
        vs = [(v, r) for n, v, r in variants if n == name and r.critical_speed]
        ax.plot([v for v, _ in vs], [r.critical_speed for _, r in vs], "o-",
                label="ours (mazilu-eq18, linearised)")
        ax.set_xlabel(label)
        ax.set_ylabel("linear critical speed [m/s]")
        ax.axhline(PAPER_VC, color="k", ls="--", lw=0.8, label="Mazilu 2009 (gamma_e 0.124)")
        ax2 = ax.twinx()
        ax2.plot([v for v, _ in vs], [r.critical_frequency for _, r in vs], "s:", color="C1")
        ax2.set_ylabel("frequency at the critical speed [Hz]", color="C1")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("Y32 on the elastic track, the seed 001 contact (eq 18 on the linearised "
                 "profile): linear critical speed against the creep coefficients and the "
                 "conicity", fontsize=9)
    fig.tight_layout()
    fig.savefig(PLOTS / "y32_sensitivity.png", dpi=110)
    plt.close(fig)


def pct(ours, paper):
    return f"{100 * (ours / paper - 1):+.1f} %"


def _contact(config: dict) -> str:
    """A contact configuration in words (its creep law, profile and 3-D terms)."""
    law = config["contact.creep_law"]
    if config["contact.profile"] == "linearised":
        profile = (f"the linearised profile (gamma_e {config['contact.conicity']:g}, delta0 "
                   f"{config['contact.contact_angle']:g} rad, R' "
                   f"{config['contact.rail_profile_radius']:g} m)")
    else:
        profile = f"the cone (conicity {config['contact.conicity']:g})"
    on = [k for k in TERM_SWITCHES if config[k]]
    terms = ("every 3-D term" if len(on) == len(TERM_SWITCHES)
             else "no 3-D term" if not on else ", ".join(f"`{k}`" for k in on))
    return f"`{law}` on {profile}, {terms}"


def _within(value, ref, tol) -> str:
    return "holds" if value is not None and abs(value / ref - 1) <= tol else "does not hold"


def _sensitivity_prose(variants) -> str:
    """What the variants show, read off the measured speeds."""
    def speeds(name):
        return [(v, r.critical_speed) for n, v, r in variants
                if n == name and r.critical_speed is not None]
    out = []
    con = speeds("contact.conicity")
    diffs = np.diff([vc for _, vc in con])
    if len(con) > 1 and (np.all(diffs < 0) or np.all(diffs > 0)):
        out.append(f"The critical speed {'falls' if diffs[0] < 0 else 'rises'} monotonically "
                   f"with the conicity ({con[0][1]:.2f} m/s at {con[0][0]:g}, "
                   f"{con[-1][1]:.2f} m/s at {con[-1][0]:g}).")
    elif con:
        out.append("The critical speed is not monotonic in the conicity over these values.")
    cre = speeds("contact.creep_factor")
    if cre:
        best = max(cre, key=lambda x: x[1])
        where = ("at the largest factor tried" if best[0] == cre[-1][0] else
                 "at the smallest factor tried" if best[0] == cre[0][0] else
                 "inside the range tried")
        out.append(f"Of the creep factors tried the critical speed is highest at "
                   f"{best[0]:g} ({best[1]:.2f} m/s), {where}.")
    return " ".join(out)


def _crossings(c: dict) -> str:
    """A map column's crossings in words."""
    return "; ".join(f"{x['speed_m_s']:.2f} m/s {x['becomes']} ({x['kind']}"
                     + (f", {x['frequency_Hz']:.2f} Hz)" if x["kind"] == "oscillatory"
                        else ")") for x in c["crossings"]) or "none"


def _map_cost(m) -> str:
    evals = sum(c["evaluations"] for c in m.columns)
    failed = (f"; {len(m.failures)} value(s) failed: "
              + "; ".join(f"{f['value']:g}: {f['error']}" for f in m.failures)
              if m.failures else "; no value failed")
    return (f"{len(m.values)} values x {len(m.speeds)} speeds ({m.speeds[0]:g}-"
            f"{m.speeds[-1]:g} m/s), {evals} Jacobians in all with the refinements (each "
            f"crossing to {m.xtol_m_s:g} m/s + {m.rtol:g} V) on {MAP_WORKERS} Dask "
            f"workers{failed}")


def _map_table(m, label: str, fmt: str) -> list[str]:
    lines = [f"| {label} | first critical speed [m/s] | second critical speed [m/s] | "
             "every crossing |", "|---|---|---|---|"]
    for c in m.columns:
        first, second = c["first_critical_speed_m_s"], c["second_critical_speed_m_s"]
        first = "none" if np.isnan(first) else f"{first:.2f}"
        second = f"{second:.2f}" if np.isfinite(second) else (
            f"stable to {m.speeds[-1]:g}" if second > 0 else "none")
        lines.append(f"| {c['value']:{fmt}} | {first} | {second} | {_crossings(c)} |")
    return lines


def conicity_map_section(cm: dict) -> list[str]:
    m = cm["map"]
    common = [(v, vc, m.column(v)) for v, vc in cm["variants"] if m.column(v) is not None]
    diffs = [abs(c["second_critical_speed_m_s"] - vc) for v, vc, c in common
             if np.isfinite(c["second_critical_speed_m_s"])]
    single = all(len(c["crossings"]) == 1 and c["crossings"][0]["kind"] == "oscillatory"
                 and c["stable_at_lowest"] for c in m.columns)
    prose = ("At every conicity the bogie is stable from the lowest speed to one loss of "
             "stability, oscillatory (the hunting mode), and nothing regains stability "
             "below the grid's end: no static boundary, no second branch."
             if single else
             "Not every conicity has a single oscillatory loss of stability (table).")
    if diffs:
        prose += (f" At the conicities the table above has too ("
                  f"{', '.join(f'{v:g}' for v, _, _ in common)}) the map's boundary and the "
                  f"table's critical speed differ by at most {max(diffs):.1e} m/s.")
    lines = [
        "### The conicity as a stability map",
        "",
        f"`railcosim stability scenarios/{BASE.name} --map bogie.contact.conicity="
        f"{MAP_CONICITY[0]:g}:{MAP_CONICITY[1]:g}:{MAP_CONICITY[2]} --speeds "
        f"{MAP_SPEEDS[0]:g}:{MAP_SPEEDS[-1]:g}:{MAP_SPEEDS[1] - MAP_SPEEDS[0]:g}` on the "
        "same contact (`analysis/stability_map.py`): unlike the table above it counts every "
        "eigenvalue (not only the oscillatory modes above 1 Hz; states nothing depends on "
        "and free motions such as a common wheel spin removed exactly, eigenvalues within "
        f"{sm.NEUTRAL_REL:g} of the spectrum's scale of the imaginary axis neutral) and finds "
        "every boundary along speed, with Messouci's names: the first critical speed is "
        "where an unstable start becomes stable (none when stable at the lowest speed), "
        f"the second the first loss of stability above it; {_map_cost(m)}.",
        "",
        *_map_table(m, "conicity [1]", ".3g"),
        "",
        prose,
        "",
        "![y32_conicity_map](stability/y32_conicity_map.png)",
        "",
    ]
    return lines


def dumitru_map_section(dm: dict, dumitru: list[dict]) -> list[str]:
    m = dm["map"]
    b = dumitru_hunting.DumitruBogie()
    lines = [
        "### The lateral primary stiffness as a stability map",
        "",
        "The Kalker-creep cases of the table above differ only in k_y: the printed "
        f"{b.stiffness_y / 1e6:g} MN/m per axle box and the {stated_stiffness_y(b) / 1e6:.3f} "
        f"MN/m whose condensed k_y* is the stated {b.equivalent_stiffness / 1e6:.3f} MN/m. "
        "Between the two (log-spaced, our `primary.stiffness_y` is per wheelset, 2 k_y), "
        f"rigid track, every eigenvalue: {_map_cost(m)}. The analytic model's lowest "
        "critical speed with the same k_y (its k_y* from the formula) and f11 is the dashed "
        "line.",
        "",
    ]
    lines += _map_table(m, "2 k_y [N/m]", ".4g")
    ours = [c["second_critical_speed_m_s"] for c in m.columns]
    ana = dm["analytic"]
    rows = {d["case"]: d["ours_vc"] for d in dumitru}
    ends = (rows.get("stated k_y* (1.481 MN/m), Kalker creep"),
            rows.get("k_y printed (k_y* 5.44 MN/m), Kalker creep"))
    same = all(e is not None and abs(e - o) <= 2 * (m.xtol_m_s + m.rtol * o)
               for e, o in zip(ends, (ours[0], ours[-1])))
    level = all(abs(v[-1] / v[-2] - 1) < 0.01 for v in (ours, [a for _, a in ana]))
    lines += ["", ("Its ends are the table's two Kalker-creep rows (the same to the "
                   "refinement's tolerance). " if same else
                   "Its ends differ from the table's two Kalker-creep rows (check). ")
              + f"Ours rises from {ours[0]:.2f} to {ours[-1]:.2f} m/s over the range, the "
              f"analytic model's from {ana[0][1]:.2f} to {ana[-1][1]:.2f} m/s: ours is "
              f"{100 * (ours[0] / ana[0][1] - 1):+.0f} % at the stated k_y*'s k_y and "
              f"{100 * (ours[-1] / ana[-1][1] - 1):+.0f} % at the printed k_y"
              + ("; both level off as k_y grows (less than 1 % between the last two values: "
                 "k_y* tends to k_x b^2 / a^2)." if level else "."), "",
              "![dumitru_stiffness_map](stability/dumitru_stiffness_map.png)", ""]
    return lines


def write_doc(elastic, on_rigid, variants, dumitru, terms, maps) -> None:
    e, r = elastic, on_rigid
    lines = [
        "# Linear stability",
        "",
        "Regenerated by `python validation/stability_report.py`; the same analysis runs on "
        "any scenario with `railcosim stability SCENARIO` (`analysis/stability.py`). The "
        "assembled models (bogie + track, the FMUs' own equations, no FMU) are linearised "
        "by central finite differences about the centred equilibrium on perfect track, the "
        "contact at its nominal point; the eigenvalues give the frequency and damping ratio "
        "of every mode, and the critical speed is where the least damped one crosses the "
        "imaginary axis (Brent's method between grid speeds). The method is checked on a "
        "single wheelset with linear creep against its closed-form critical speed "
        "(`tests/test_stability.py`: 44.978 m/s for REFERENCE.md's worked example, four "
        "parameter sets within 1 %).",
        "",
        "## Y32 bogie, the seed 001 scenario (Mazilu 2009's contact)",
        "",
        f"`scenarios/{BASE.name}` with its contact stated in full: {_contact(SEED001)}. "
        "The bogie's default parameters (" + _contact(BOGIE_DEFAULT) + ") and every step "
        "between them and the paper's model are in the last section.",
        "",
        "| quantity | Mazilu 2009 | railcosim | difference |",
        "|---|---|---|---|",
        f"| linear critical speed, elastic track | {PAPER_VC} m/s | {e.critical_speed:.2f} m/s"
        f" | {pct(e.critical_speed, PAPER_VC)} |",
        f"| frequency there | about {PAPER_F:g} Hz | {e.critical_frequency:.2f} Hz | "
        f"{pct(e.critical_frequency, PAPER_F)} |",
        f"| wavelength there | 12.5-14.3 m | {e.critical_wavelength:.1f} m | |",
        f"| linear critical speed, rigid track | | {r.critical_speed:.2f} m/s at "
        f"{r.critical_frequency:.2f} Hz | |",
        "",
        f"Acceptance (issue 12): {PAPER_VC} m/s ± 5 % "
        f"{_within(e.critical_speed, PAPER_VC, 0.05)}, {PAPER_F:g} Hz ± 15 % "
        f"{_within(e.critical_frequency, PAPER_F, 0.15)}. Where the gap to the paper comes "
        "from, term by term of the contact, is the last section (also in "
        "`docs/validation.md`).",
        "",
        "![y32_elastic](stability/y32_elastic.png)",
        "",
        "## How the critical speed moves with the creep coefficients and the conicity",
        "",
        f"Elastic track, the seed 001 scenario's contact ({_contact(SEED001)}) with one "
        "parameter changed; the conicity changed with delta0 and R' kept (the wheel's "
        "transverse radius follows), the track's static preload matched to the bogie in "
        "every variant.",
        "",
        "| parameter | value | linear critical speed [m/s] | frequency [Hz] |",
        "|---|---|---|---|",
    ]
    for name, value, res in variants:
        vc = "none in 30-100" if res.critical_speed is None else f"{res.critical_speed:.2f}"
        fr = "" if res.critical_frequency is None else f"{res.critical_frequency:.2f}"
        lines.append(f"| `{name}` | {value:g} | {vc} | {fr} |")
    lines += [
        "",
        _sensitivity_prose(variants),
        "",
        "![y32_sensitivity](stability/y32_sensitivity.png)",
        "",
        *conicity_map_section(maps["conicity"]),
        "## The Dumitru et al. bogie: our eigenvalues beside the analytic hunting model",
        "",
        "Rigid track, the Dumitru et al. data as overrides (`docs/dumitru_hunting.md` lists "
        "them) on the bogie's default contact (" + _contact(BOGIE_DEFAULT) + ", "
        "not the seed 001 one: the analytic model has a cone too), everything the paper "
        "does not give at our Y32 defaults; the analytic column is the kept reading of eqs "
        "16-25 with the same k_y* and creep coefficient.",
        "",
        "| case | ours: critical speed [m/s] | ours: frequency [Hz] | analytic: critical "
        "speed [m/s] | analytic: omega [rad/s] (Hz) |",
        "|---|---|---|---|---|",
    ]
    for d in dumitru:
        ov = "none" if d["ours_vc"] is None else f"{d['ours_vc']:.2f}"
        of = "" if d["ours_f"] is None else f"{d['ours_f']:.2f}"
        lines.append(f"| {d['case']} | {ov} | {of} | {d['analytic_vc']:.2f} | "
                     f"{d['analytic_omega']:.2f} ({d['analytic_omega'] / (2 * np.pi):.2f}) |")
    lines += [
        "",
        "Our model keeps the frame's mass (the analytic one neglects it), spin creep, "
        "f22 != f11 and the gyroscopic terms; like the analytic model it has no "
        "gravitational stiffness (a cone's contact angle does not turn with the shift). With "
        "a 20 kg frame (close to the paper's massless one) the frequencies agree best.",
        "",
    ]
    lines += dumitru_map_section(maps["dumitru"], dumitru)
    lines += terms_section(terms)
    DOC.write_text("\n".join(lines))


if __name__ == "__main__":
    main()
