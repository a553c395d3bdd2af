"""matplotlib figures. Compute, then plot: data functions return pandas DataFrames (also
written as CSV), ``plot_*`` functions take the data and ``ax=None`` and return the Axes.

Theory figures of the paper (Section 2): Fig. 2 (theta_C vs deviation), Fig. 3A (resultant
moment), Fig. 4 (critical deviation angle vs angular velocity), Fig. 5 (one-at-a-time
sensitivity over Table 1), Fig. 7 (phase portraits of Eq. 28).
"""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pandas as pd

from . import analytic, presets

__all__ = [
    "fig2_data",
    "fig3a_data",
    "fig4_data",
    "fig5_data",
    "fig7_data",
    "plot_fig2",
    "plot_fig3a",
    "plot_fig4",
    "plot_fig5",
    "plot_fig7",
    "plot_phase_portrait",
    "theory_figures",
]

#: Labels of the Table 1 parameters in Fig. 5.
_FIG5_LABELS = {
    "valve_friction": r"$\mu_p$",
    "valve_pressure": r"$P$",
    "valve_radius": r"$r_p$",
    "block_density": r"$\rho$",
    "block_length": r"$l$",
    "block_radius": r"$r_E$",
}

_FIG3A_LABELS = {
    "below_alpha_l": r"$<\alpha_l$, state 1",
    "alpha_l": r"$=\alpha_l$, state 2",
    "between": r"$\alpha_l<\alpha<\alpha_c$, state 3",
    "alpha_c": r"$=\alpha_c$, state 4",
    "above_alpha_c": r"$>\alpha_c$, state 5",
}

#: Deviation angles of the Fig. 7 phase portraits (deg): three above the paper's alpha_c.
FIG7_DEVIATIONS_DEG = (7.5, 8.5, 10.0)


def _axes(ax):
    if ax is None:
        import matplotlib

        matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt

        _fig, ax = plt.subplots(figsize=(6.4, 4.4), layout="constrained")
    return ax


def fig2_data(design, max_deviation_deg: float = 10.0, n: int = 401) -> pd.DataFrame:
    """Fig. 2: lower/upper critical deflection angle vs deviation (Eq. 5), deg."""
    al = math.degrees(analytic.alpha_l(design))
    alpha = np.union1d(np.linspace(0.0, max_deviation_deg, n), [al] if math.isfinite(al) else [])
    ang = analytic.critical_deflection_angles(design, np.radians(alpha))
    return pd.DataFrame({"deviation_deg": alpha, "theta_c_deg": np.degrees(ang.lower),
                         "theta_c_upper_deg": np.degrees(ang.upper)})


def plot_fig2(data: pd.DataFrame, ax=None):
    ax = _axes(ax)
    ax.plot(data.deviation_deg, data.theta_c_deg, "b-", label=r"lower $\theta_C$ (stable)")
    ax.plot(data.deviation_deg, data.theta_c_upper_deg, "r--", label=r"upper $\pi-\theta_C$")
    ax.set_xlabel(r"well deviation angle $\alpha$ (deg)")
    ax.set_ylabel(r"critical deflection angle $\theta_C$ (deg)")
    ax.set_title("Fig. 2: critical deflection angle vs deviation (Eq. 5)")
    ax.legend()
    ax.grid(alpha=0.3)
    return ax


def _fig3a_deviations(design) -> dict[str, float]:
    al = analytic.alpha_l(design)
    ac = analytic.alpha_c(design)
    out = {"below_alpha_l": 0.8 * al, "alpha_l": al, "between": 0.5 * (al + ac), "alpha_c": ac,
           "above_alpha_c": ac + 0.5 * (ac - al)}
    return {k: v for k, v in out.items() if math.isfinite(v)}


def fig3a_data(design, n: int = 361) -> pd.DataFrame:
    """Fig. 3A: resultant moment T_E - T_p (N*m) vs deflection angle for five deviations."""
    theta = np.linspace(0.0, math.pi, n)
    cols = {"theta_deg": np.degrees(theta)}
    for label, a in _fig3a_deviations(design).items():
        cols[f"M_{label}_{math.degrees(a):.3f}deg_N_m"] = (
            analytic.resultant_moment(design, a, theta))
    return pd.DataFrame(cols)


def plot_fig3a(data: pd.DataFrame, ax=None):
    ax = _axes(ax)
    colors = ["k", "r", "b", "g", "purple"]
    for c, col in zip(colors, [c for c in data.columns if c.startswith("M_")], strict=False):
        key, deg = col[2:-9].rsplit("_", 1)
        label = f"α = {float(deg):.2f}° ({_FIG3A_LABELS.get(key, key)})"
        ax.plot(data.theta_deg, data[col], color=c, label=label)
    ax.axhline(0.0, color="grey", ls="--", lw=1)
    ax.set_xlabel(r"deflection angle $\theta$ (deg)")
    ax.set_ylabel(r"resultant moment $T_E - T_p$ (N·m)")
    ax.set_title("Fig. 3A: resultant moment (positive: the block decelerates)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return ax


def fig4_data(design, max_speed: float = 12.56, n: int = 400) -> pd.DataFrame:
    """Fig. 4: critical deviation angle vs shell angular velocity (Eqs. 21 and 11), deg."""
    oc = analytic.omega_c(design)
    w = np.union1d(np.linspace(0.0, max_speed, n), [oc] if math.isfinite(oc) else [])
    return pd.DataFrame({
        "speed_rad_s": w,
        "alpha_c_prime_deg": np.degrees(analytic.alpha_c_prime(design, w)),
        "alpha_crit_deg": np.degrees(analytic.alpha_crit(design, w)),
        "alpha_crit_stiction_deg": np.degrees(analytic.alpha_crit(design, w, stiction=True)),
        "alpha_l_deg": math.degrees(analytic.alpha_l(design)),
        "alpha_c_deg": math.degrees(analytic.alpha_c(design)),
    })


def plot_fig4(data: pd.DataFrame, ax=None):
    ax = _axes(ax)
    ax.plot(data.speed_rad_s, data.alpha_crit_deg, "b-", lw=2,
            label=r"critical deviation angle ($\alpha_c'$ below $\omega_c$, $\alpha_c$ above)")
    below = data.alpha_c_prime_deg.where(data.alpha_c_prime_deg <= data.alpha_c_deg + 1e-9)
    ax.plot(data.speed_rad_s, data.alpha_c_prime_deg.where(below.isna()), "b:", lw=1,
            label=r"Eq. (21) continued above $\omega_c$ (not physical)")
    ax.plot(data.speed_rad_s, data.alpha_crit_stiction_deg, "m-.", lw=1,
            label=r"with static friction $\mu_s$ (mvds extension)")
    ax.axhline(data.alpha_l_deg.iloc[0], color="grey", ls="--", lw=1, label=r"$\alpha_l$")
    ax.axhline(data.alpha_c_deg.iloc[0], color="k", ls="--", lw=1, label=r"$\alpha_c$")
    top = float(np.nanmax(data.alpha_crit_stiction_deg.to_numpy(dtype=float), initial=0.0))
    ax.set_ylim(0.9 * data.alpha_l_deg.iloc[0], 1.1 * max(data.alpha_c_deg.iloc[0], top))
    ax.set_xlabel(r"shell angular velocity $\omega$ (rad/s)")
    ax.set_ylabel(r"critical deviation angle (deg)")
    ax.set_title("Fig. 4: critical deviation angle vs angular velocity")
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(alpha=0.3)
    return ax


def fig5_data(design, n: int = 101) -> pd.DataFrame:
    """Fig. 5: alpha_c (Eq. 11) as each Table 1 parameter sweeps its range, the others at the
    design's values (one at a time). NaN where Eq. (11) has no solution."""
    rows = []
    for name in _FIG5_LABELS:
        lo, hi = presets.TABLE1_RANGES[name]
        vals = np.linspace(lo, hi, n)
        change = {name: vals}
        if name == "valve_friction":  # keep mu_s >= mu_p
            change["valve_static_friction"] = np.maximum(design.valve_static_friction, vals)
        d = design.replace(**change)
        ac = np.degrees(analytic.alpha_c(d))
        rows.append(pd.DataFrame({"parameter": name, "value_si": vals,
                                  "normalized": (vals - lo) / (hi - lo), "alpha_c_deg": ac}))
    return pd.concat(rows, ignore_index=True)


def plot_fig5(data: pd.DataFrame, ax=None):
    ax = _axes(ax)
    for name, grp in data.groupby("parameter", sort=False):
        ax.plot(grp.normalized, grp.alpha_c_deg, "--", label=_FIG5_LABELS.get(name, name))
    ax.set_xlabel("position in the Table 1 range (0 = min, 1 = max)")
    ax.set_ylabel(r"critical deviation angle $\alpha_c$ (deg)")
    ax.set_title("Fig. 5: one-at-a-time sensitivity of alpha_c (Eq. 11)")
    ax.legend(ncol=2)
    ax.grid(alpha=0.3)
    return ax


def fig7_data(design, deviations_deg=FIG7_DEVIATIONS_DEG, n: int = 721) -> pd.DataFrame:
    """Fig. 7: closed phase trajectories of Eq. (28) for deviations above alpha_c."""
    rows = []
    for a in deviations_deg:
        pp = analytic.phase_portrait(design, math.radians(a), n=n)
        rows.append(pd.DataFrame({
            "deviation_deg": a, "theta_deg": np.degrees(pp.theta), "omega_rad_s": pp.omega,
            "theta_c_deg": math.degrees(pp.theta_c), "theta_max_deg": math.degrees(pp.theta_max),
            "closed": pp.closed}))
    return pd.concat(rows, ignore_index=True)


def plot_fig7(data: pd.DataFrame, ax=None):
    ax = _axes(ax)
    for (a, grp), c in zip(data.groupby("deviation_deg"), ["r", "g", "b", "m", "c"],
                           strict=False):
        th = grp.theta_deg.to_numpy()
        om = grp.omega_rad_s.to_numpy()
        ax.plot(np.r_[th, th[::-1]], np.r_[om, -om[::-1]], color=c, label=f"α = {a:g}°")
        ax.axvline(grp.theta_c_deg.iloc[0], color=c, ls="--", lw=0.8)
    ax.axhline(0.0, color="k", ls="--", lw=0.8)
    ax.set_xlabel(r"deflection angle $\theta$ (deg)")
    ax.set_ylabel(r"angular velocity $\omega_E$ (rad/s)")
    ax.set_title("Fig. 7: phase portrait of the block (Eq. 28); dashed: theta_C")
    ax.legend()
    ax.grid(alpha=0.3)
    return ax


def plot_phase_portrait(pp, ax=None, **kwargs):
    """Plot one :class:`mvds.analytic.PhasePortrait` (both branches)."""
    ax = _axes(ax)
    th = np.degrees(pp.theta)
    label = kwargs.pop("label", f"α = {math.degrees(pp.deviation):.3g}°")
    (line,) = ax.plot(th, pp.omega, label=label, **kwargs)
    ax.plot(th, -pp.omega, color=line.get_color())
    if math.isfinite(pp.theta_c):
        ax.axvline(math.degrees(pp.theta_c), color=line.get_color(), ls="--", lw=0.8)
    ax.set_xlabel(r"deflection angle $\theta$ (deg)")
    ax.set_ylabel(r"angular velocity $\omega_E$ (rad/s)")
    return ax


_THEORY = {
    "fig02_theta_c": (fig2_data, plot_fig2),
    "fig03a_resultant_moment": (fig3a_data, plot_fig3a),
    "fig04_alpha_crit_vs_speed": (fig4_data, plot_fig4),
    "fig05_sensitivity": (fig5_data, plot_fig5),
    "fig07_phase_portrait": (fig7_data, plot_fig7),
}


def theory_figures(design, out) -> list[pathlib.Path]:
    """Write Figs. 2, 3A, 4, 5, 7 as PNG plus the CSV of each plotted dataset into ``out``."""
    import warnings

    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    from .parameters import RangeWarning

    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for stem, (data_fn, plot_fn) in _THEORY.items():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RangeWarning)  # Fig. 5 sweeps Table 1 exactly
            data = data_fn(design)
        csv = out / f"{stem}.csv"
        data.to_csv(csv, index=False)
        ax = plot_fn(data)
        png = out / f"{stem}.png"
        ax.figure.savefig(png, dpi=130)
        plt.close(ax.figure)
        written += [png, csv]
    return written
