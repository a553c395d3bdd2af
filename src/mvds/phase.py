"""The critical deviation angle over the torsional phase C of Eq. (33) (issue 22 item 2).

The paper fixes C = 0. Under omega - A cos(B t + C) the phase decides where in the vibration
cycle the block starts from rest, and the critical angle moves with it (a designer found
2.35-2.83 deg over C under 120 - 110 cos(1.9 t) r/min). :func:`phase_range` evaluates the
critical angle at ``points`` phases over one cycle in one batched search
(:func:`mvds.batch.search_many`) and refines the worst one by bounded maximisation
(:func:`scipy.optimize.minimize_scalar`), so a robust number is the worst phase's.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .errors import ParameterError

__all__ = ["at_phase", "check_span", "phase_range"]

#: Phases sampled over one cycle by default.
DEFAULT_POINTS = 12
#: Absolute tolerance of the refinement of the worst phase, rad (1 deg).
PHASE_XTOL = math.radians(1.0)


def at_phase(drive, c):
    """``drive`` with the phase C of its one torsional term (Eq. 33) set to ``c``, rad; None
    when it has not exactly one torsional term with an amplitude (the phase does not matter,
    or is ambiguous, there).

    Parameters
    ----------
    drive : Drive
        The operating condition.
    c : float
        The phase, rad.

    Returns
    -------
    Drive or None
    """
    from .drive import Drive
    from .parameters import TorsionalVibration

    ks = [k for k, t in enumerate(drive.shell)
          if isinstance(t, TorsionalVibration) and t.amplitude > 0]
    if len(ks) != 1:
        return None
    shell = list(drive.shell)
    shell[ks[0]] = dataclasses.replace(shell[ks[0]], phase=float(c))
    return Drive(tuple(shell), drive.axial)


def phase_range(design, drive, *, friction=None, contact=None, horizon=None,
                tolerance=None, points: int = DEFAULT_POINTS, refine: bool = True,
                span: tuple[float, float] | None = None) -> dict:
    """Critical deviation angle over the phase C of the drive's torsional term.

    Parameters
    ----------
    design : Design
        Scalar design.
    drive : Drive
        The operating condition; it must hold exactly one torsional term (Eq. 33), whose
        phase is varied (its own phase is ignored).
    friction, contact : optional
        Models of the simulation.
    horizon : float or None
        Simulated time of each run, s (default: the search's under vibration).
    tolerance : float, optional
        Bisection tolerance on the deviation, rad (default: the search's).
    points : int
        Phases over [0, 2 pi) (>= 4).
    refine : bool
        Refine the worst sampled phase by bounded maximisation between its neighbours.
    span : (float, float), optional
        The phases to search, [low, high] rad, ends included, high - low at most 2 pi
        (default: one whole cycle, [0, 2 pi)); the refinement stays inside.

    Returns
    -------
    dict
        ``phases_rad`` and ``critical_rad`` (the samples, NaN where no critical angle),
        ``worst_phase_rad``, ``worst_critical_rad`` (the largest found, refined),
        ``best_phase_rad``, ``best_critical_rad`` (the smallest sampled), ``simulations``,
        ``worst_drive`` (the drive at the worst phase), ``span_rad`` (the phases searched).
    """
    from .batch import search_many
    from .parameters import TorsionalVibration
    from .search import DEFAULT_TOLERANCE

    tors = [t for t in drive.shell if isinstance(t, TorsionalVibration)]
    if len(tors) != 1 or tors[0].amplitude == 0:
        raise ParameterError("the torsional phase range needs exactly one torsional term "
                             "with an amplitude (Eq. 33)")
    if isinstance(points, bool) or not isinstance(points, int) or not 4 <= points <= 360:
        raise ParameterError(f"points = {points!r} is not allowed: an integer in 4..360")
    tol = DEFAULT_TOLERANCE if tolerance is None else tolerance
    lo, hi, cycle = _span(span)

    def with_phase(c):
        return at_phase(drive, c)

    count = [0]

    def angles(cs):
        r = search_many(design, drive.speed, [{"drive": with_phase(c)} for c in cs],
                        friction=friction, contact=contact, horizon=horizon, tolerance=tol)
        count[0] += int(np.sum(r["simulations"]))
        return np.asarray(r["critical"], dtype=float)

    phases = np.linspace(lo, hi, points, endpoint=not cycle)
    crit = angles(phases)
    if np.all(np.isnan(crit)):
        raise ParameterError("no critical deviation angle at any torsional phase (the block "
                             "rotates at every deviation up to 90 deg)")
    i = int(np.nanargmax(crit))
    worst_c, worst_v = float(phases[i]), float(crit[i])
    if refine:
        from scipy.optimize import minimize_scalar

        step = (hi - lo) / (points if cycle else points - 1)
        seen = {}

        def neg(c):
            if c not in seen:
                v = angles([c])[0]
                seen[c] = -v if math.isfinite(v) else math.inf
            return seen[c]

        a, b = worst_c - step, worst_c + step
        if not cycle:  # a part of the cycle: the refinement stays inside it
            a, b = max(a, lo), min(b, hi)
        minimize_scalar(neg, bounds=(a, b), method="bounded",
                        options={"xatol": min(PHASE_XTOL, (b - a) / 4)})
        c, v = min(seen.items(), key=lambda kv: kv[1])
        if -v > worst_v:
            worst_c, worst_v = float(c % (2 * math.pi) if cycle else c), float(-v)
    j = int(np.nanargmin(crit))
    return {"phases_rad": phases, "critical_rad": crit, "worst_phase_rad": worst_c,
            "worst_critical_rad": worst_v, "best_phase_rad": float(phases[j]),
            "best_critical_rad": float(crit[j]), "simulations": count[0],
            "worst_drive": with_phase(worst_c), "span_rad": np.array([lo, hi])}


def check_span(span, name: str = "span") -> tuple[float, float]:
    """A span of phases [low, high], rad, checked: finite, low < high, at most 2 pi apart.

    Parameters
    ----------
    span : (float, float)
        The phases, rad.
    name : str
        What it came from, for the message.

    Returns
    -------
    (float, float)
    """
    lo, hi = (float(v) for v in span)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi
            and hi - lo <= 2 * math.pi + 1e-12):
        raise ParameterError(f"{name} = {math.degrees(lo):g}..{math.degrees(hi):g} deg is not "
                             "allowed: need low < high, at most 360 deg apart")
    return lo, hi


def _span(span):
    """(low, high, whole cycle) of ``phase_range``'s ``span``, checked."""
    if span is None:
        return 0.0, 2 * math.pi, True
    lo, hi = check_span(span)
    if hi - lo >= 2 * math.pi - 1e-12:
        return lo, lo + 2 * math.pi, True
    return lo, hi, False
