"""Maps of the critical deviation angle over vibration (or other) parameters (Sec. 4).

Every grid point needs a search (:mod:`mvds.search`); here all points of a grid are searched
*together*: each bisection round is one compiled, parallel call over all points still
bracketing (numba ``prange``), so a 37 x 17 torsional map is a few dozen calls, not
thousands of Python-level simulations.

Results are ``xarray.Dataset`` objects: dims named after the swept parameters, coordinates
with units, attrs with every parameter, the solver settings and the mvds version.
"""

from __future__ import annotations

import math

import numpy as np

from . import analytic, integrate
from .parameters import (
    AxialVibration,
    Design,
    Operation,
    ParameterError,
    SolverSettings,
    TorsionalVibration,
)
from .search import DEFAULT_HORIZON, DEFAULT_TOLERANCE
from .simulation import kernel_inputs

__all__ = ["PAPER_AXIAL_GRID", "PAPER_TORSIONAL_GRID", "axial_map", "search_many",
           "torsional_map"]

#: Fig. 11: A 0-720 deg/s, B 2-18 rad/s (the paper's ranges; 37 x 17 points).
PAPER_TORSIONAL_GRID = {"amplitude": np.radians(np.arange(0.0, 721.0, 20.0)),
                        "frequency": np.arange(2.0, 18.01, 1.0)}
#: Fig. 13: E 0-10 mm, F 10-100 rad/s.
PAPER_AXIAL_GRID = {"amplitude": np.arange(0.0, 10.01, 1.0) * 1e-3,
                    "frequency": np.arange(10.0, 100.1, 10.0)}


def _pad(rows):
    width = max(r.size for r in rows)
    out = np.zeros((len(rows), width))
    for i, r in enumerate(rows):
        out[i, :r.size] = r
    return out


def search_many(design: Design, speed: float, points: list[dict], *, friction=None,
                contact=None, horizon: float | None = None,
                tolerance: float = DEFAULT_TOLERANCE, scan: int = 5) -> dict:
    """Critical deviation angle at many excitation points at once.

    ``points`` is a list of dicts with optional ``torsional`` / ``axial`` entries
    (TorsionalVibration / AxialVibration). Returns arrays (rad): ``lower`` (rotates), ``upper``
    (does not), ``critical`` (midpoint), ``transitions`` (sign changes in the coarse scan; 1 is
    monotonic) and ``simulations`` per point.
    """
    n = len(points)
    if n == 0:
        raise ParameterError("search_many needs at least one point")
    vibrating = any(pt.get("torsional") is not None or pt.get("axial") is not None
                    for pt in points)
    horizon = (DEFAULT_HORIZON if vibrating else 300.0) if horizon is None else float(horizon)
    solver = SolverSettings(duration=horizon, stop_when_decided=True)
    base = [kernel_inputs(design, Operation(deviation=0.1, speed=speed), pt.get("torsional"),
                          pt.get("axial"), None, friction, contact, solver, record=False)
            for pt in points]
    P0 = np.array([b[0] for b in base])
    S = np.array([b[1] for b in base])
    SH = _pad([b[2] for b in base])
    FN = _pad([b[3] for b in base])
    te_unit = analytic.eccentric_moment(design, math.pi / 2, math.pi / 2)
    sims = np.zeros(n, dtype=int)

    def rotates(devs, rows):
        P = P0[rows].copy()
        P[:, integrate.P_TE] = te_unit * np.sin(devs)
        out = integrate.run_rows(P, S[rows], SH[rows], FN[rows])
        np.add.at(sims, rows, 1)
        return out[:, integrate.R_OUTCOME] == integrate.OUT_ROTATES

    al = analytic.alpha_l(design)
    guess = max(analytic.alpha_crit(design, speed),
                analytic.alpha_crit(design, speed, stiction=True))
    lo0 = 0.5 * al if math.isfinite(al) else math.radians(1.0)
    hi0 = min(1.2 * guess, math.pi / 2) if math.isfinite(guess) else math.pi / 2
    lo = np.full(n, lo0)
    hi = np.full(n, hi0)
    all_rows = np.arange(n)
    for _ in range(8):  # widen the top until nothing rotates there
        r = rotates(hi, all_rows)
        if not r.any():
            break
        hi = np.where(r, np.minimum(math.pi / 2, hi + 0.5 * (hi - lo)), hi)
    r_lo = rotates(lo, all_rows)
    lo = np.where(r_lo, lo, 1e-6)
    # coarse scan: count transitions, keep the highest rotating -> not rotating bracket
    frac = np.linspace(0.0, 1.0, int(scan))
    grid = lo[:, None] + (hi - lo)[:, None] * frac[None, :]
    rows = np.repeat(all_rows, frac.size)
    rot = rotates(grid.ravel(), rows).reshape(n, frac.size)
    transitions = np.count_nonzero(rot[:, 1:] != rot[:, :-1], axis=1)
    down = rot[:, :-1] & ~rot[:, 1:]
    has = down.any(axis=1)
    k = np.where(has, frac.size - 2 - np.argmax(down[:, ::-1], axis=1), 0)
    lo = np.where(has, grid[all_rows, k], np.nan)
    hi = np.where(has, grid[all_rows, k + 1], np.nan)
    active = has & (hi - lo > tolerance)
    while active.any():
        idx = np.flatnonzero(active)
        mid = 0.5 * (lo[idx] + hi[idx])
        r = rotates(mid, idx)
        lo[idx] = np.where(r, mid, lo[idx])
        hi[idx] = np.where(r, hi[idx], mid)
        active = has & (hi - lo > tolerance)
    return {"lower": lo, "upper": hi, "critical": 0.5 * (lo + hi), "transitions": transitions,
            "simulations": sims, "horizon": horizon, "tolerance": tolerance}


def _dataset(res, dims, coords, attrs):
    import xarray as xr

    from . import __version__

    shape = tuple(len(c[1]) for c in coords)
    data = {
        "critical_deviation": (dims, res["critical"].reshape(shape),
                               {"units": "rad", "long_name": "critical deviation angle"}),
        "lower": (dims, res["lower"].reshape(shape),
                  {"units": "rad", "long_name": "largest deviation found to rotate"}),
        "upper": (dims, res["upper"].reshape(shape),
                  {"units": "rad", "long_name": "smallest deviation found not to rotate"}),
        "transitions": (dims, res["transitions"].reshape(shape),
                        {"units": "1", "long_name": "outcome changes in the coarse scan "
                                                    "(1: monotonic)"}),
        "simulations": (dims, res["simulations"].reshape(shape), {"units": "1"}),
    }
    ds = xr.Dataset(data, coords={name: (name, vals, {"units": u, "long_name": ln})
                                  for name, vals, u, ln in coords})
    ds.attrs.update({"mvds_version": __version__, "horizon_s": res["horizon"],
                     "tolerance_rad": res["tolerance"], **attrs})
    return ds


def _design_attrs(design, speed, friction, contact):
    import json

    return {"design": json.dumps(design.to_dict()), "speed_rad_s": float(speed),
            "friction": json.dumps(None if friction is None else friction.to_dict()),
            "contact": json.dumps(None if contact is None else contact.to_dict())}


def torsional_map(design: Design | None = None, speed: float = 4 * math.pi,
                  amplitudes=None, frequencies=None, phase: float = 0.0, axial=None,
                  friction=None, contact=None, horizon=None,
                  tolerance: float = DEFAULT_TOLERANCE, scan: int = 5):
    """Fig. 11 (and Fig. 15 with ``axial``): critical deviation angle over torsional
    amplitude A (rad/s) x frequency B (rad/s) at mean speed ``speed`` (rad/s)."""
    design = Design() if design is None else design
    A = PAPER_TORSIONAL_GRID["amplitude"] if amplitudes is None else np.asarray(amplitudes)
    B = PAPER_TORSIONAL_GRID["frequency"] if frequencies is None else np.asarray(frequencies)
    pts = [{"torsional": TorsionalVibration(float(a), float(b), phase), "axial": axial}
           for a in A for b in B]
    res = search_many(design, speed, pts, friction=friction, contact=contact, horizon=horizon,
                      tolerance=tolerance, scan=scan)
    attrs = _design_attrs(design, speed, friction, contact)
    attrs["torsional_phase_rad"] = phase
    attrs["axial"] = "none" if axial is None else str(axial.to_dict())
    return _dataset(res, ("amplitude", "frequency"),
                    [("amplitude", A, "rad/s", "torsional amplitude A (Eq. 33)"),
                     ("frequency", B, "rad/s", "torsional frequency B (Eq. 33)")], attrs)


def axial_map(design: Design | None = None, speed: float = 4 * math.pi, amplitudes=None,
              frequencies=None, phase: float = 0.0, friction=None, contact=None,
              horizon=None, tolerance: float = DEFAULT_TOLERANCE, scan: int = 5):
    """Fig. 13: critical deviation angle over axial amplitude E (m) x frequency F (rad/s)."""
    design = Design() if design is None else design
    E = PAPER_AXIAL_GRID["amplitude"] if amplitudes is None else np.asarray(amplitudes)
    F = PAPER_AXIAL_GRID["frequency"] if frequencies is None else np.asarray(frequencies)
    pts = [{"axial": AxialVibration(float(e), float(f), phase)} for e in E for f in F]
    res = search_many(design, speed, pts, friction=friction, contact=contact, horizon=horizon,
                      tolerance=tolerance, scan=scan)
    attrs = _design_attrs(design, speed, friction, contact)
    attrs["axial_phase_rad"] = phase
    return _dataset(res, ("amplitude", "frequency"),
                    [("amplitude", E, "m", "axial amplitude E (Eq. 35)"),
                     ("frequency", F, "rad/s", "axial frequency F (Eq. 35)")], attrs)
