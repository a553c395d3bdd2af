"""Shell-speed inputs: constant, torsional vibration (Eq. 33), piecewise-linear profiles
(ramps, steps, measured time series), and sums of these.

The kernel representation is one float64 array (``pack_shell``), read by the numba functions
``shell_speed``, ``shell_accel``, ``shell_angle`` and ``next_breakpoint``. The shell angle has a
closed form for every input, so a block sticking to the shell needs no integration.

Layout: ``[omega0, m, (A, B, C) * m, n, t_1..t_n, w_1..w_n, cum_1..cum_n]`` where the torsional
terms are ``-A cos(B t + C)`` (Eq. 33, B in rad/s) and the knots ``(t_i, w_i)`` define a
piecewise-linear speed added to ``omega0`` (held constant before the first and after the last
knot; a repeated knot time is a step). ``cum_i`` is the integral of the piecewise-linear part
from 0 to ``t_i``.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import njit

__all__ = [
    "final_mean_speed",
    "is_constant",
    "min_period",
    "next_breakpoint",
    "pack_shell",
    "periodic_frequencies",
    "shell_accel",
    "shell_angle",
    "shell_rates",
    "shell_speed",
    "speed_floor",
    "torsional_severity",
]


def pack_shell(omega0: float = 0.0, cos_terms=(), knots_t=(), knots_w=()) -> np.ndarray:
    """Pack a shell-speed input for the kernels (SI: rad/s, s, rad)."""
    cos_terms = np.asarray(cos_terms, dtype=float).reshape(-1, 3)
    kt = np.asarray(knots_t, dtype=float).ravel()
    kw = np.asarray(knots_w, dtype=float).ravel()
    if kt.shape != kw.shape:
        raise ValueError("knots_t and knots_w must have the same length")
    if kt.size and np.any(np.diff(kt) < 0):
        raise ValueError("speed profile times must be non-decreasing")
    if kt.size and kt[0] < 0:
        raise ValueError(f"speed profile starts at t = {kt[0]:g} s; times must be >= 0")
    cum = np.zeros_like(kt)
    if kt.size:
        cum[0] = kw[0] * kt[0]
        cum[1:] = cum[0] + np.cumsum(0.5 * (kw[1:] + kw[:-1]) * np.diff(kt))
    return np.concatenate([[omega0, cos_terms.shape[0]], cos_terms.ravel(), [kt.size], kt, kw,
                           cum]).astype(np.float64)


def periodic_frequencies(sh: np.ndarray):
    """Angular frequencies B (rad/s) of the torsional terms with an amplitude, or None if the
    input has a speed profile (not periodic). The packed form of
    :meth:`mvds.drive.Drive.shell_frequencies`.

    Parameters
    ----------
    sh : ndarray
        Packed shell input (:func:`pack_shell`).
    """
    m = int(sh[1])
    if int(sh[2 + 3 * m]) != 0:
        return None
    return tuple(abs(float(sh[3 + 3 * i])) for i in range(m) if sh[2 + 3 * i] != 0.0)


def speed_floor(sh: np.ndarray) -> float:
    """A lower bound of the shell speed omega_shell(t) over all t >= 0, rad/s: omega_0 minus
    the torsional amplitudes (Eq. 33) plus the lowest profile speed (the profile holds its end
    values outside its knots).

    Parameters
    ----------
    sh : ndarray
        Packed shell input (:func:`pack_shell`).
    """
    m = int(sh[1])
    w = float(sh[0]) - sum(abs(float(sh[2 + 3 * i])) for i in range(m))
    o = 2 + 3 * m
    n = int(sh[o])
    if n:
        w += float(np.min(sh[o + 1 + n:o + 1 + 2 * n]))
    return w


@njit(cache=True)
def _pwl_offset(sh):
    m = int(sh[1])
    return 2 + 3 * m


@njit(cache=True)
def _pwl_index(t, sh):
    """(n, base, j): knots count, base offset, and j with t_{j-1} <= t < t_j."""
    o = _pwl_offset(sh)
    n = int(sh[o])
    if n == 0:
        return 0, o + 1, 0
    base = o + 1
    # np.searchsorted(knots, t, side="right") by bisection (NaN sorts last, as there): numpy's
    # compiles 1 s (issue 22)
    lo = 0
    hi = n
    while lo < hi:
        mid = (lo + hi) // 2
        if sh[base + mid] <= t or t != t:
            lo = mid + 1
        else:
            hi = mid
    return n, base, lo


@njit(cache=True)
def shell_rates(t, sh):
    """Shell angular velocity omega_shell(t) (rad/s, Eq. 33 plus profile) and its time
    derivative (rad/s^2, the right derivative at a knot), in one pass over the input (the
    integrator needs both at every step end)."""
    w = sh[0]
    a = 0.0
    m = int(sh[1])
    for i in range(m):
        A = sh[2 + 3 * i]
        B = sh[3 + 3 * i]
        x = B * t + sh[4 + 3 * i]
        w -= A * math.cos(x)
        a += A * B * math.sin(x)
    n, base, j = _pwl_index(t, sh)
    if n > 0:
        kt = sh[base:base + n]
        kw = sh[base + n:base + 2 * n]
        if j == 0:
            w += kw[0]
        elif j == n:
            w += kw[n - 1]
        else:
            w += kw[j - 1] + (kw[j] - kw[j - 1]) * (t - kt[j - 1]) / (kt[j] - kt[j - 1])
            a += (kw[j] - kw[j - 1]) / (kt[j] - kt[j - 1])
    return w, a


@njit(cache=True)
def shell_speed(t, sh):
    """Shell angular velocity omega_shell(t), rad/s (Eq. 33 plus profile)."""
    return shell_rates(t, sh)[0]


@njit(cache=True)
def shell_accel(t, sh):
    """d omega_shell / dt, rad/s^2 (right derivative at a knot)."""
    return shell_rates(t, sh)[1]


@njit(cache=True)
def shell_angle(t, sh):
    """Shell angle phi(t) = integral_0^t omega_shell, rad (closed form)."""
    p = sh[0] * t
    m = int(sh[1])
    for i in range(m):
        A = sh[2 + 3 * i]
        B = sh[3 + 3 * i]
        C = sh[4 + 3 * i]
        if B != 0.0:
            p -= A / B * (math.sin(B * t + C) - math.sin(C))
        else:
            p -= A * math.cos(C) * t
    n, base, j = _pwl_index(t, sh)
    if n > 0:
        kt = sh[base:base + n]
        kw = sh[base + n:base + 2 * n]
        cum = sh[base + 2 * n:base + 3 * n]
        if j == 0:
            p += kw[0] * t
        elif j == n:
            p += cum[n - 1] + kw[n - 1] * (t - kt[n - 1])
        else:
            dt = t - kt[j - 1]
            slope = (kw[j] - kw[j - 1]) / (kt[j] - kt[j - 1])
            p += cum[j - 1] + kw[j - 1] * dt + 0.5 * slope * dt * dt
    return p


@njit(cache=True)
def next_breakpoint(t, sh):
    """First profile knot time strictly after t (inf if none): steps must land on it."""
    n, base, j = _pwl_index(t, sh)
    if n == 0 or j >= n:
        return np.inf
    return sh[base + j]


@njit(cache=True)
def final_mean_speed(sh):
    """Mean shell speed after the last profile knot, rad/s: omega_0 plus the profile's last
    speed (the torsional terms have zero mean)."""
    o = _pwl_offset(sh)
    n = int(sh[o])
    return sh[0] + (sh[o + n + n] if n > 0 else 0.0)


@njit(cache=True)
def last_knot_time(sh):
    """Time of the last profile knot, s (0 without a profile): from then on the profile's
    part of the shell speed is constant."""
    o = _pwl_offset(sh)
    n = int(sh[o])
    return sh[o + n] if n > 0 else 0.0


@njit(cache=True)
def min_period(sh):
    """Shortest torsional period 2 pi / B among the cosine terms (inf if none)."""
    m = int(sh[1])
    p = np.inf
    for i in range(m):
        B = abs(sh[3 + 3 * i])
        if B > 0 and sh[2 + 3 * i] != 0.0:
            p = min(p, 2.0 * math.pi / B)
    return p


def is_constant(sh: np.ndarray) -> bool:
    """True if the packed input is a constant speed (no vibration, no profile)."""
    m = int(sh[1])
    amps = sh[2:2 + 3 * m:3] if m else np.zeros(0)
    return bool(np.all(amps == 0.0) and int(sh[2 + 3 * m]) == 0)


def torsional_severity(amplitude: float, speed: float) -> str:
    """Eq. (34): 'mild' abs(A) < 30 % of abs(omega), 'moderate' 30-70 %, 'severe' above 70 %.

    The boundaries themselves (printed as strict on both sides) are given to the milder
    class. The paper's Omega_0 in the middle row is read as omega.
    """
    a, w = abs(amplitude), abs(speed)
    if a <= 0.3 * w:
        return "mild"
    if a <= 0.7 * w:
        return "moderate"
    return "severe"
