"""The first torsional mode of a string in closed form (docs/theory.md, section 22.3).

For the perturbation about a steady rotation, the top drive at prescribed speed is a node
(omega = 0), the bit off bottom is a free end carrying its lumped inertia I_B. In a uniform
section theta(x) = P cos(k x) + Q sin(k x), k = Omega / c, tau = -G J theta'. For one uniform
pipe the frequency equation is beta tan(beta) = I_string / I_B with beta = Omega L / c
(I_B = 0: beta = pi / 2, the period 4 L / c). For several sections the transfer matrices of
the sections give the same equation exactly: :func:`first_mode_period`.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

__all__ = ["first_mode_period", "uniform_first_mode_period"]


def uniform_first_mode_period(length: float, wave_speed: float, inertia_ratio: float) -> float:
    """First-mode period of a uniform pipe, top fixed, lumped inertia at the free end, s.

    Parameters
    ----------
    length : float
        L, m.
    wave_speed : float
        c, m/s.
    inertia_ratio : float
        I_string / I_B (inf: no lumped inertia).

    Returns
    -------
    float
        2 pi L / (c beta), beta the first root of beta tan(beta) = inertia_ratio in (0, pi/2].
    """
    if math.isinf(inertia_ratio):
        beta = math.pi / 2
    else:
        beta = brentq(lambda b: b * math.tan(b) - inertia_ratio, 1e-12, math.pi / 2 - 1e-15,
                      xtol=1e-15)
    return 2.0 * math.pi * length / (wave_speed * beta)


def _end_residual(omega: float, sections, end_inertia: float) -> float:
    """tau(L) - (-I_B Omega^2 theta(L))... the end condition of the mode at frequency omega,
    propagated down from theta(0) = 0, tau(0) = 1 (normalised)."""
    theta, tau = 0.0, 1.0
    for s in sections:
        k = omega / s.wave_speed
        gj = s.shear_modulus * s.polar_moment
        c, sn = math.cos(k * s.length), math.sin(k * s.length)
        # theta'' + k^2 theta = 0, tau = -G J theta'
        theta, tau = theta * c - tau * sn / (gj * k), theta * gj * k * sn + tau * c
    # I_B theta_tt = tau(L): -I_B Omega^2 theta = tau
    return tau + end_inertia * omega ** 2 * theta


def first_mode_period(sections, end_inertia: float = 0.0) -> float:
    """First torsional mode period of piecewise-uniform sections, s (exact).

    Parameters
    ----------
    sections : sequence of Section
        From the surface down.
    end_inertia : float
        Lumped inertia at the bit, kg*m^2.

    Returns
    -------
    float
        2 pi / Omega_1.
    """
    travel = sum(s.length / s.wave_speed for s in sections)
    hi = 2.0 * math.pi / (4.0 * travel) * 4.0  # the first mode lies below 4x the pipe's
    grid = np.linspace(hi * 1e-4, hi, 4001)
    vals = [_end_residual(w, sections, end_inertia) for w in grid]
    for a, b, fa, fb in zip(grid[:-1], grid[1:], vals[:-1], vals[1:], strict=True):
        if fa == 0.0:
            return 2.0 * math.pi / a
        if fa * fb < 0.0:
            w = brentq(_end_residual, a, b, args=(sections, end_inertia), xtol=1e-14)
            return 2.0 * math.pi / w
    raise RuntimeError("no torsional mode found below four times the quarter-wave frequency")
