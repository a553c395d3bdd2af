"""The paper reproduced by one command: figures, a numbers table with computed verdicts, and
a self-contained HTML report (``mvds reproduce``).

Every value in the table is computed here; the paper's values are its printed numbers. The
verdict is computed: *reproduced* when mvds agrees with the paper at the paper's printed
precision (half a unit of its last digit, or the qualitative statement holds), *diverges*
otherwise, with a link to the theory manual section that explains why.
"""

from __future__ import annotations

import base64
import math
import pathlib
import time
from dataclasses import dataclass

import numpy as np

from . import analytic, plotting, sweep
from .parameters import AxialVibration, Design, Operation, SolverSettings, TorsionalVibration
from .presets import PAPER_HIGH_SPEED, PAPER_LOW_SPEED, SPEED_120_RPM
from .search import critical_deviation
from .simulation import simulate

__all__ = ["Row", "numbers_table", "reproduce", "verdict"]

W = SPEED_120_RPM  # 120 r/min as in Section 4
HIGH, LOW = PAPER_HIGH_SPEED, PAPER_LOW_SPEED  # Section 3's 12.56 and 3.14 rad/s


@dataclass(frozen=True)
class Row:
    """One quantitative statement of the paper next to mvds's value.

    Parameters
    ----------
    section : str
        Section of the paper.
    quantity : str
        What is compared.
    paper : str
        The paper's printed value.
    mvds : str
        mvds's value.
    difference : str
        mvds minus paper.
    verdict : str
        reproduced or diverges.
    explanation : str
        Key into :data:`EXPLANATIONS` when it diverges.
    """

    section: str
    quantity: str
    paper: str
    mvds: str
    difference: str
    verdict: str
    explanation: str = ""


#: Why a statement diverges: (title, explanation, theory-manual section). Rows link here.
EXPLANATIONS = {
    "rounding": (
        "The paper rounds its angles, then evaluates theta_C and omega_c at the rounded angle",
        "mvds computes the exact roots. alpha_c = 7.0371 deg lies inside the paper's own "
        "simulation bracket 7.02/7.04; the printed 7.03 is its two-decimal truncation, and "
        "theta_C(7.03 deg) = 46.50 deg, Eq. (16) at (7.03 deg, 46.50 deg) = 3.755 -> 3.76 rad/s, "
        "theta_C(6.59 deg) = 50.68 -> 50.7 deg reproduce every printed value. The exact "
        "theta_C at alpha_c is 46.44 deg for every design.",
        "docs/theory.md, section 3 'How the paper's numbers arise'"),
    "damping": (
        "Viscous damping lowers the simulated critical angle",
        "With Table 2's C_d = 1.0 read as 1 N*mm*s/rad (mvds default) the first swing loses "
        "energy and the block stops at 6.974 deg: 7.02 deg no longer rotates. The paper's "
        "7.02/7.04 bracket holds for C_d <= 0.25 N*mm*s/rad (see the readings table).",
        "docs/theory.md, section 10 'Damping coefficient unit'"),
    "stiction": (
        "Table 2's static friction mu_s = 0.1 > mu_d changes the low-speed behaviour",
        "At 30 r/min static friction carries the co-rotating block past theta_C: the critical "
        "angle rises to 6.75 deg (simulated; 6.795 deg undamped) and up to ~9 deg the block "
        "stays in a stick-slip limit cycle instead of settling. With mu_s = mu_d the paper's "
        "6.58/6.60 bracket and the settling near 50.7 deg are reproduced (readings table).",
        "docs/theory.md, sections 4 and 15"),
    "axial": (
        "Axial vibration: the effect depends on the mass that moves axially",
        "With the upper plate valve (0.165 kg) moving, the friction torque fluctuates by "
        "+-3.6 % and averages out: no change at 1e-4 deg. The paper's 454 N is P pi r_p^2 = "
        "452.4 N plus that part's weight; mvds keeps the static force at P pi r_p^2 so that "
        "Eq. (2) holds (`include_weight` adds it). If the whole block moved, the contact "
        "would open and the critical angle would fall by 1.2 deg (readings table).",
        "docs/theory.md, section 11"),
}


def verdict(paper: float, value: float, decimals: int) -> str:
    """'reproduced' if abs(value - paper) <= half a unit of the paper's last printed digit.

    Parameters
    ----------
    paper : float
        The paper's printed value.
    value : float
        mvds's value.
    decimals : int
        Decimals the paper prints.
    """
    if not math.isfinite(value):
        return "diverges"
    return "reproduced" if abs(value - paper) <= 0.5 * 10.0**-decimals + 1e-12 else "diverges"


def _num(sec, qty, paper, value, decimals, unit, why=""):
    v = verdict(paper, value, decimals)
    return Row(sec, qty, f"{paper:.{decimals}f} {unit}", f"{value:.{decimals + 2}f} {unit}",
               f"{value - paper:+.{decimals + 2}f}", v, why if v == "diverges" else "")


def _claim(sec, qty, paper, ok: bool, shown: str, why=""):
    return Row(sec, qty, paper, shown, "", "reproduced" if ok else "diverges",
               "" if ok else why)


def numbers_table(design: Design | None = None, quick: bool = False, maps=None) -> list[Row]:
    """Every quantitative statement of the paper, computed (see module docstring).

    Parameters
    ----------
    design : Design, optional
        The platform (default: Table 2).
    quick : bool
        Coarse map grids.
    maps : dict, optional
        Maps already computed by :func:`reproduce` (``torsional``, ``axial``, ``coupled``).
    """
    d = Design() if design is None else design
    deg = math.degrees
    rows = []
    why_round = "rounding"
    al, ac = analytic.alpha_l(d), analytic.alpha_c(d)
    rows.append(_num("2.2", "extreme deviation angle alpha_l", 5.1, deg(al), 1, "deg"))
    rows.append(_num("2.2/3.2", "critical deviation angle alpha_c (Eq. 11)", 7.03, deg(ac), 2,
                     "deg", why_round))
    th = analytic.theta_c(d, ac)
    rows.append(_num("3.2", "theta_C at alpha_c", 46.5, deg(th), 1, "deg", why_round))
    rows.append(_num("3.2", "upper theta_C at alpha_c", 133.5, 180 - deg(th), 1, "deg",
                     why_round))
    rows.append(_num("2.2/3.2", "critical angular velocity omega_c (Eq. 16)", 3.76,
                     analytic.omega_c(d), 2, "rad/s", why_round))
    rows.append(_num("2.2", "critical speed n_c (Eq. 17)", 36, analytic.n_c(d), 0, "r/min"))
    acp = analytic.alpha_c_prime(d, LOW)
    rows.append(_num("3.2", "alpha_c' at 3.14 rad/s (Eq. 21)", 6.59, deg(acp), 2, "deg",
                     why_round))
    thp = analytic.theta_c(d, acp)
    rows.append(_num("3.2", "theta_C at alpha_c'", 50.7, deg(thp), 1, "deg", why_round))
    rows.append(_num("3.2", "upper theta_C at alpha_c'", 129.3, 180 - deg(thp), 1, "deg",
                     why_round))
    # Section 3.2: the simulated bounds
    fast = SolverSettings(stop_when_decided=True)
    why_damp = "damping"
    why_stick = "stiction"
    for speed, lo, hi in ((HIGH, 7.02, 7.04), (LOW, 6.58, 6.60)):
        o_lo = simulate(d, Operation(deviation=math.radians(lo), speed=speed), solver=fast,
                        record=False).outcome
        o_hi = simulate(d, Operation(deviation=math.radians(hi), speed=speed), solver=fast,
                        record=False).outcome
        rows.append(_claim("3.2", f"{lo} deg at {speed} rad/s rotates", "rotates",
                           o_lo.rotates, o_lo.kind, why_damp))
        rows.append(_claim("3.2", f"{hi} deg at {speed} rad/s does not rotate", "settles",
                           not o_hi.rotates, o_hi.kind,
                           why_stick if speed < 5 else why_damp))
    for speed, a, paper in ((HIGH, 7.04, 46.5), (LOW, 6.60, 50.7)):
        res = simulate(d, Operation(deviation=math.radians(a), speed=speed),
                       solver=SolverSettings(duration=400.0), record=False).outcome
        val = deg(res.settled_angle) if res.kind == "settles" else math.nan
        row = _num("3.2", f"settled angle at {a} deg, {speed} rad/s", paper, val, 1, "deg",
                   why_round if speed > 5 else why_stick)
        if not math.isfinite(val):
            row = Row(row.section, row.quantity, row.paper, f"does not settle ({res.kind})",
                      "", "diverges", why_stick)
        rows.append(row)
    # Section 4.1: torsional
    base = critical_deviation(d, W)
    tol = base.tolerance
    ds = maps["torsional"] if maps else sweep.torsional_run(d, W, *_tors_grid(quick)).run()
    c = ds.critical_deviation
    calm = c.where((c.amplitude < math.radians(500)) & (c.frequency < 8), drop=True)
    change = np.abs(calm.values - base.critical_deviation)
    rows.append(_claim("4.1", "no effect for A < 500 deg/s and B < 8", "= alpha_c",
                       bool(np.all(change <= tol)),
                       f"max change {deg(float(np.nanmax(change))):.4f} deg"))
    rows.append(_claim("4.1", "range between alpha_l and alpha_c", "5.1 .. 7.03 deg",
                       bool(np.all(c.values >= al) and np.all(c.values <= base.upper + tol)),
                       f"{deg(float(c.min())):.3f} .. {deg(float(c.max())):.3f} deg"))
    for name, (A, B), test, paper in (
        ("720 - 320 cos 10t", (320, 10.0), lambda x: abs(x - base.critical_deviation) <= tol,
         "no effect"),
        ("720 - 720 cos 18t", (720, 18.0), lambda x: x - al < math.radians(0.1),
         "approaches alpha_l"),
        ("720 - 670 cos 2t", (670, 2.0), lambda x: al < x < base.lower, "slightly reduced"),
    ):
        r = critical_deviation(d, W, torsional=TorsionalVibration(W * A / 720, B, 0.0))
        rows.append(_claim("4.1", f"case {name}", paper, bool(test(r.critical_deviation)),
                           f"{deg(r.critical_deviation):.4f} deg"))
    # Section 4.2: axial
    dsa = maps["axial"] if maps else sweep.axial_run(d, W, *_axial_grid(quick)).run()
    ca = dsa.critical_deviation.values
    rows.append(_claim("4.2", "axial: always >= alpha_c", ">= alpha_c",
                       bool(np.all(ca >= base.lower)), f"min {deg(float(np.min(ca))):.4f} deg "
                       f"(no vibration {deg(base.critical_deviation):.4f})"))
    rows.append(_num("4.2", "axial: size of the effect", 0.03,
                     deg(float(np.max(ca) - np.min(ca))), 2, "deg",
                     "axial"))
    f0 = analytic.valve_contact_force(d)
    rows.append(_num("4.2", "contact force without vibration", 454, f0, 0, "N",
                     "axial"))
    # Section 4.3: coupled
    if maps and "coupled" in maps:
        diff = maps["coupled"]
        rows.append(_claim("4.3", "coupled: additional axial effect at most 0.2 deg",
                           "<= 0.2 deg", bool(diff <= math.radians(0.2) + tol),
                           f"{deg(diff):.4f} deg"))
    return rows


@dataclass(frozen=True)
class Reading:
    """One reading of an ambiguity of the paper and what it gives."""

    ambiguity: str
    reading: str
    quantity: str
    value: str
    reproduces_paper: bool
    note: str = ""

    def __post_init__(self):
        object.__setattr__(self, "reproduces_paper", bool(self.reproduces_paper))


def readings_table(design: Design | None = None) -> list[Reading]:
    """Both (or more) readings where the paper is ambiguous, side by side, computed."""
    from .parameters import ContactModel

    d = Design() if design is None else design
    deg = math.degrees
    out = []

    def crit(dz, speed, **kw):
        return critical_deviation(dz, speed, **kw)

    # stiction: Table 2's mu_s = 0.1 against mu_s = mu_d
    for label, dz in (("mu_s = 0.1 (Table 2)", d),
                      ("mu_s = mu_d = 0.08", d.replace(valve_static_friction=d.valve_friction))):
        c = crit(dz, LOW)
        res = simulate(dz, Operation(deviation=math.radians(6.60), speed=LOW),
                       solver=SolverSettings(duration=300.0), record=False).outcome
        ok = c.lower < math.radians(6.60) and res.kind == "settles"
        out.append(Reading("static friction mu_s (Sec. 3.2, 30 r/min)", label,
                           "critical angle at 3.14 rad/s; 6.60 deg after 300 s",
                           f"{deg(c.critical_deviation):.4f} deg; {res.kind}"
                           + (f" at {deg(res.settled_angle):.2f} deg" if res.kind == "settles"
                              else ""), ok,
                           "paper: 6.58 rotates, 6.60 settles at 50.7 deg"))
    # damping unit
    for label, cd in (("C_d = 1 N*mm*s/rad (mvds default)", 1e-3),
                      ("C_d = 0.1 N*mm*s/rad", 1e-4),
                      ("C_d = 1 N*mm*s/deg", 1e-3 * 180 / math.pi), ("no damping", 0.0)):
        c = crit(d.replace(damping=cd), HIGH)
        ok = c.lower < math.radians(7.04) and c.upper > math.radians(7.02)
        out.append(Reading("damping coefficient unit (Eq. 32, Table 2 C_d = 1.0)", label,
                           "critical angle at 12.56 rad/s", f"{deg(c.critical_deviation):.4f} deg",
                           ok, "paper: between 7.02 (rotates) and 7.04 (settles)"))
    # axial moving mass
    base = crit(d, W)
    for label, m in (("upper plate valve, 0.165 kg (mvds default)", 0.165),
                     ("whole block, 19.6 kg", float(0.5 * math.pi * d.block_radius**2
                                                    * d.block_length * d.block_density))):
        c = crit(d, W, axial=AxialVibration(0.010, 100.0, 0.0),
                 contact=ContactModel(axial_mass=m))
        delta = c.critical_deviation - base.critical_deviation
        ok = delta >= -base.tolerance and delta <= math.radians(0.2)
        out.append(Reading("mass moving axially against the contact (Sec. 4.2)", label,
                           "critical angle change under severe axial vibration (10 mm, 100)",
                           f"{deg(delta):+.4f} deg", ok,
                           "paper: always above alpha_c, by at most 0.03 deg"))
    # horizon
    tv = TorsionalVibration(W, 18.0, 0.0)
    for h in (5.0, 20.0, 40.0):
        c = crit(d, W, torsional=tv, horizon=h)
        ok = analytic.alpha_l(d) <= c.critical_deviation
        out.append(Reading("simulation horizon under vibration (never stated)", f"{h:g} s",
                           "critical angle, 720 - 720 cos 18t",
                           f"{deg(c.critical_deviation):.4f} deg", ok,
                           "paper: between alpha_l and alpha_c, close to alpha_l"))
    return out


#: What each ambiguity means for a designer (shown under the readings table).
IMPLICATIONS = {
    "static friction": "At low rotary speed the gap between static and dynamic plate-valve "
    "friction decides whether the platform settles at all: with mu_s > mu_d a stick-slip "
    "limit cycle can keep it swinging. Specify and measure mu_s, not only mu_d.",
    "damping coefficient unit": "Any viscous loss in the first swing makes the platform more "
    "sensitive (lower critical angle) but slower to settle; the order of magnitude of C_d "
    "matters, so measure it in the unit of the model.",
    "mass moving axially": "If the plate-valve contact can open under axial vibration (a heavy "
    "axially free part), friction is lost for part of every cycle and the critical angle "
    "falls by about a degree: keep the axially free mass small against P pi r_p^2 / (E F^2).",
    "simulation horizon": "Under vibration a short simulated horizon makes a design look more "
    "sensitive than it is; state the horizon with every simulated critical angle.",
}


def _readings_md(rows) -> str:
    head = ("| ambiguity | reading | quantity | mvds | consistent with the paper |\n"
            "|---|---|---|---|---|\n")
    return head + "".join(f"| {r.ambiguity} | {r.reading} | {r.quantity} | {r.value} | "
                          f"{'yes' if r.reproduces_paper else 'no'} ({r.note}) |\n"
                          for r in rows)


def _tors_grid(quick):
    g = sweep.paper_grid("torsional", quick)
    return g["amplitude"], g["frequency"]


def _axial_grid(quick):
    g = sweep.paper_grid("axial", quick)
    return g["amplitude"], g["frequency"]


def _table_md(rows) -> str:
    head = ("| § | quantity | paper | mvds | difference | verdict | why |\n"
            "|---|---|---|---|---|---|---|\n")
    body = "".join(
        f"| {r.section} | {r.quantity} | {r.paper} | {r.mvds} | {r.difference} | "
        f"{r.verdict} | {f'[{r.explanation}](#why-{r.explanation})' if r.explanation else ''} |\n"
        for r in rows)
    return head + body


def _html(md_sections, figures, readings=()) -> str:
    """Self-contained HTML: tables as HTML, figures embedded as base64 PNG."""
    import html

    parts = ["<!DOCTYPE html><html><head><meta charset='utf-8'><title>mvds reproduction"
             "</title><style>body{font-family:sans-serif;max-width:1100px;margin:auto}"
             "table{border-collapse:collapse}td,th{border:1px solid #999;padding:3px 6px}"
             ".diverges{color:#b00}.reproduced{color:#070}</style></head><body>"]
    for title, rows, text in md_sections:
        parts.append(f"<h2>{html.escape(title)}</h2>")
        if text:
            parts.append(f"<p>{html.escape(text)}</p>")
        if rows:
            parts.append("<table><tr><th>§</th><th>quantity</th><th>paper</th><th>mvds</th>"
                         "<th>difference</th><th>verdict</th><th>why</th></tr>")
            for r in rows:
                parts.append(
                    f"<tr><td>{r.section}</td><td>{html.escape(r.quantity)}</td>"
                    f"<td>{html.escape(r.paper)}</td><td>{html.escape(r.mvds)}</td>"
                    f"<td>{r.difference}</td><td class='{r.verdict}'>{r.verdict}</td>"
                    + (f"<td><a href='#why-{r.explanation}'>{r.explanation}</a></td></tr>"
                       if r.explanation else "<td></td></tr>"))
            parts.append("</table>")
    if readings:
        parts.append("<h2>Both readings where the paper is ambiguous</h2><table><tr>"
                     "<th>ambiguity</th><th>reading</th><th>quantity</th><th>mvds</th>"
                     "<th>consistent with the paper</th></tr>")
        for r in readings:
            ok = "reproduced" if r.reproduces_paper else "diverges"
            parts.append(f"<tr><td>{html.escape(r.ambiguity)}</td><td>{html.escape(r.reading)}"
                         f"</td><td>{html.escape(r.quantity)}</td><td>{html.escape(r.value)}"
                         f"</td><td class='{ok}'>{'yes' if r.reproduces_paper else 'no'} "
                         f"({html.escape(r.note)})</td></tr>")
        parts.append("</table><h3>For a designer</h3><ul>")
        parts += [f"<li><b>{html.escape(k)}</b>: {html.escape(v)}</li>"
                  for k, v in IMPLICATIONS.items()]
        parts.append("</ul>")
    parts.append("<h2>Why statements diverge</h2>")
    for k, (t, txt, ref) in EXPLANATIONS.items():
        parts.append(f"<h3 id='why-{k}'>{html.escape(t)}</h3><p>{html.escape(txt)} "
                     f"(mvds theory manual: {html.escape(ref)})</p>")
    parts.append("<h2>Figures</h2>")
    for png in figures:
        data = base64.b64encode(pathlib.Path(png).read_bytes()).decode()
        parts.append(f"<h3>{html.escape(pathlib.Path(png).stem)}</h3>"
                     f"<img alt='{html.escape(pathlib.Path(png).stem)}' "
                     f"src='data:image/png;base64,{data}' style='max-width:100%'>")
    parts.append("</body></html>")
    return "\n".join(parts)


def reproduce(out, design: Design | None = None, quick: bool = False, progress=print) -> dict:
    """Regenerate the paper's figures and numbers into ``out``; returns a summary dict.

    Parameters
    ----------
    out : str or pathlib.Path
        Output folder (created if needed).
    design : Design, optional
        The platform (default: Table 2).
    quick : bool
        Coarse map grids, shorter responses.
    progress : callable
        Called with a message before each stage.
    """
    from .dynamics import contact as C
    from .parameters import ContactModel

    t0 = time.perf_counter()
    d = Design() if design is None else design
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    figs = []
    progress("theory figures (Figs. 2, 3A, 4, 5, 7)")
    figs += [p for p in plotting.theory_figures(d, out / "theory") if p.suffix == ".png"]
    progress("responses at the paper's bounds (Figs. 9, 10)")
    for fig, speed, a in (("fig09_lower", HIGH, 7.02), ("fig09_upper", HIGH, 7.04),
                          ("fig10_lower", LOW, 6.58), ("fig10_upper", LOW, 6.60)):
        res = simulate(d, Operation(deviation=math.radians(a), speed=speed),
                       solver=SolverSettings(duration=60.0 if quick else 300.0, laps=3.0))
        figs += plotting.simulation_figures(res, out / fig)
        res.trajectory.to_dataframe().to_csv(out / fig / "trajectory.csv")
    progress("torsional cases (Fig. 12)")
    for name, (A, B) in {"fig12_720-720cos18t": (720, 18.0), "fig12_720-670cos2t": (670, 2.0),
                         "fig12_720-320cos10t": (320, 10.0)}.items():
        tv = TorsionalVibration(W * A / 720, B, 0.0)
        r = critical_deviation(d, W, torsional=tv)
        res = simulate(d, Operation(deviation=r.upper, speed=W), torsional=tv,
                       solver=SolverSettings(duration=10.0))
        figs += plotting.simulation_figures(res, out / name)
        res.trajectory.to_dataframe().to_csv(out / name / "trajectory.csv")
    progress("axial responses (Fig. 14)")
    cm = ContactModel()
    f0 = analytic.valve_contact_force(d)
    for E, F in ((0.004, 50.0), (0.008, 80.0), (0.010, 100.0)):
        resp = C.axial_response(f0, cm.axial_mass, cm.stiffness, cm.exponent, cm.max_damping,
                                cm.max_penetration, E, F)
        axes = plotting.plot_axial(resp)
        p = out / f"fig14_E{E * 1e3:g}mm_F{F:g}.png"
        axes[0].figure.savefig(p, dpi=110)
        figs.append(p)
        import pandas as pd

        pd.DataFrame({"t_s": resp.t, "housing_acceleration_m_s2": resp.housing_acceleration,
                      "valve_acceleration_m_s2": resp.valve_acceleration,
                      "contact_force_N": resp.contact_force}).to_csv(p.with_suffix(".csv"),
                                                                      index=False)
    maps = {}
    progress("Fig. 11 map")
    maps["torsional"] = sweep.torsional_run(d, W, *_tors_grid(quick)).run()
    maps["torsional"].to_netcdf(out / "fig11_torsional.nc", engine="scipy")
    figs += plotting.map_figures(maps["torsional"], out, "fig11_torsional", "Fig. 11",
                                 severity="torsional", speed=W)
    progress("Fig. 13 map")
    maps["axial"] = sweep.axial_run(d, W, *_axial_grid(quick)).run()
    maps["axial"].to_netcdf(out / "fig13_axial.nc", engine="scipy")
    figs += plotting.map_figures(maps["axial"], out, "fig13_axial", "Fig. 13", severity="axial")
    progress("Fig. 15 maps")
    worst = 0.0
    for level, (E, F) in sweep.PAPER_AXIAL_LEVELS.items():
        ds = sweep.torsional_run(d, W, *_tors_grid(quick), axial=AxialVibration(E, F, 0.0)).run()
        sweep.coupled_difference(ds, maps["torsional"])
        ds.to_netcdf(out / f"fig15_{level}.nc", engine="scipy")
        figs += plotting.map_figures(ds, out, f"fig15_{level}", f"Fig. 15 ({level} axial)",
                                     severity="torsional", speed=W)
        worst = max(worst, float(np.nanmax(np.abs(ds.difference.values))))
    maps["coupled"] = worst
    progress("numbers table")
    rows = numbers_table(d, quick=quick, maps=maps)
    progress("readings of the paper's ambiguities")
    readings = readings_table(d)
    elapsed = time.perf_counter() - t0
    n_rep = sum(r.verdict == "reproduced" for r in rows)
    md = ["# mvds: the paper reproduced\n",
          "Chai L, Sun Q, Liu B, Tang F (2024). Front. Energy Res. 12:1426840.\n",
          f"Run {'--quick ' if quick else ''}in {elapsed:.1f} s; {n_rep} of {len(rows)} "
          "statements reproduced at the paper's printed precision.\n",
          "## Numbers\n", _table_md(rows),
          "\n## Why statements diverge\n",
          *[f'<a id="why-{k}"></a>\n### {t}\n\n{txt} (mvds theory manual: {ref})\n'
            for k, (t, txt, ref) in EXPLANATIONS.items()],
          "\n## Both readings where the paper is ambiguous\n", _readings_md(readings),
          "\nFor a designer:\n",
          *[f"- **{k}**: {v}\n" for k, v in IMPLICATIONS.items()],
          "\n## Figures\n", *[f"![{p.stem}]({p.relative_to(out)})\n" for p in figs]]
    (out / "report.md").write_text("\n".join(md))
    (out / "report.html").write_text(_html(
        [("Numbers", rows, f"Run in {elapsed:.1f} s; {n_rep} of {len(rows)} reproduced.")],
        figs, readings))
    return {"elapsed_s": elapsed, "rows": rows, "readings": readings,
            "figures": [str(p) for p in figs], "reproduced": n_rep, "statements": len(rows)}
