"""Axial dynamics of the plate-valve contact: Eqs. (30), (35)-(37).

The housing (lower plate valve) moves axially as D(t) = E sin(F t + G) (Eq. 35, F in rad/s).
An axially free mass m_a (the upper plate valve, by default) is held against it by the static
contact load F_0 = P pi r_p^2 and touches it through the impact function of Eq. (30):

    F_n = k delta^e + STEP(delta, 0, 0, d_max, C_max) d(delta)/dt,   delta = D - z > 0,

with F_n >= 0 (a contact cannot pull). Its equation of motion is m_a z'' = F_n - F_0.

The axial motion does not depend on the block's rotation, so F_n(t) is computed once per
excitation (``compliant``: an L-stable BDF2 integration of the stiff contact, run until periodic,
then tabulated) and read by the rotational kernel by interpolation. ``rigid`` replaces the
contact by a rigid one, z = D, so F_n = F_0 - m_a E F^2 sin(F t + G); it is exact only while
F_n > 0, and mvds refuses it (with a clear error) when the contact would open.

Kernel representation of F_n(t), one float64 array:
``[mode, F0, a, F, G, dt, t_periodic, period, n, values...]``; mode 0 constant F0, mode 1 rigid
``F0 - a sin(F t + G)``, mode 2 table (uniform ``dt``; periodic with ``period`` after
``t_periodic``; linear interpolation), mode 3 Fourier series of the periodic steady state
(``n`` harmonics of F: values ``a0, a_1..a_n, b_1..b_n``). The compliant response is passed as
its Fourier series whenever 64 harmonics or fewer reproduce the computed period to 1e-6 of F0
(a smooth right-hand side keeps the adaptive integrator's steps long); the start-up transient
of the axial motion (a few ms) is then neglected. Otherwise (contact opening, bouncing) the
table is used.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._jit import njit

__all__ = [
    "AxialResponse",
    "axial_response",
    "axial_severity",
    "fn_value",
    "pack_constant",
    "pack_rigid",
    "peak_acceleration",
    "step",
]

MODE_CONSTANT, MODE_RIGID, MODE_TABLE, MODE_FOURIER = 0, 1, 2, 3


@njit(cache=True)
def step(x, x0, h0, x1, h1):
    """The cubic STEP function of Eqs. (30)-(31) (Adams convention), x0 < x1."""
    if x <= x0:
        return h0
    if x >= x1:
        return h1
    d = (x - x0) / (x1 - x0)
    return h0 + (h1 - h0) * d * d * (3.0 - 2.0 * d)


@njit(cache=True)
def _dstep(x, x0, h0, x1, h1):
    if x <= x0 or x >= x1:
        return 0.0
    d = (x - x0) / (x1 - x0)
    return (h1 - h0) * 6.0 * d * (1.0 - d) / (x1 - x0)


@njit(cache=True)
def fn_value(t, fn):
    """Contact normal force F_n(t), N."""
    mode = int(fn[0])
    if mode == MODE_CONSTANT:
        return fn[1]
    if mode == MODE_RIGID:
        return fn[1] - fn[2] * math.sin(fn[3] * t + fn[4])
    if mode == MODE_FOURIER:  # a0 + sum a_h cos(h F t) + b_h sin(h F t), by recurrence
        H = int(fn[8])
        x = fn[3] * t
        c1 = math.cos(x)
        s1 = math.sin(x)
        c = 1.0
        s = 0.0
        f = fn[9]
        for h in range(H):
            c, s = c * c1 - s * s1, s * c1 + c * s1
            f += fn[10 + h] * c + fn[10 + H + h] * s
        return f
    dt = fn[5]
    tp = fn[6]
    period = fn[7]
    n = int(fn[8])
    if t > tp + period:
        t = tp + np.fmod(t - tp, period)
    x = t / dt
    i = int(x)
    if i >= n - 1:
        return fn[9 + n - 1]
    f = x - i
    return fn[9 + i] * (1.0 - f) + fn[10 + i] * f


def pack_constant(f0: float) -> np.ndarray:
    return np.array([MODE_CONSTANT, f0, 0, 0, 0, 0, 0, 0, 0], dtype=np.float64)


def pack_rigid(f0: float, mass: float, amplitude: float, frequency: float,
               phase: float) -> np.ndarray:
    a = mass * amplitude * frequency**2
    if a >= f0:
        raise ValueError(
            f"rigid axial contact would open: m_a E F^2 = {a:.4g} N exceeds the static contact "
            f"force {f0:.4g} N; use the compliant contact model (axial_model='compliant')"
        )
    return np.array([MODE_RIGID, f0, a, frequency, phase, 0, 0, 0, 0], dtype=np.float64)


@njit(cache=True)
def _contact_force(d, dd, k, e, cmax, dmax):
    """Eq. (30) with F_n >= 0, and its partial derivatives (d/d delta, d/d delta')."""
    if d <= 0.0:
        return 0.0, 0.0, 0.0
    c = step(d, 0.0, 0.0, dmax, cmax)
    f = k * d**e + c * dd
    if f <= 0.0:
        return 0.0, 0.0, 0.0
    return f, k * e * d ** (e - 1.0) + _dstep(d, 0.0, 0.0, dmax, cmax) * dd, c


@njit(cache=True)
def _bdf2_axial(f0, m, k, e, cmax, dmax, E, F, G, h, n_steps):
    """Integrate delta'' = D''(t) - (F_n - F0)/m by BDF2 (backward Euler first step).

    Returns arrays delta, delta', F_n, z'' (valve acceleration) at t = i h.
    """
    d = np.empty(n_steps + 1)
    v = np.empty(n_steps + 1)
    fn = np.empty(n_steps + 1)
    acc = np.empty(n_steps + 1)
    d[0] = (f0 / k) ** (1.0 / e)
    v[0] = 0.0  # the valve starts in contact, moving with the housing
    fn[0], _, _ = _contact_force(d[0], v[0], k, e, cmax, dmax)
    acc[0] = (fn[0] - f0) / m
    for i in range(n_steps):
        t1 = (i + 1) * h
        ddot_house = -E * F * F * math.sin(F * t1 + G)
        if i == 0:
            a0, a1, beta = 1.0, 0.0, 1.0  # backward Euler
            rd = d[0]
            rv = v[0]
        else:
            a0, a1, beta = 4.0 / 3.0, -1.0 / 3.0, 2.0 / 3.0
            rd = a0 * d[i] + a1 * d[i - 1]
            rv = a0 * v[i] + a1 * v[i - 1]
        # Newton on y1 = r + beta h f(t1, y1), starting from the last value
        x = d[i]
        y = v[i]
        for _ in range(50):
            f, dfd, dfv = _contact_force(x, y, k, e, cmax, dmax)
            r1 = x - rd - beta * h * y
            r2 = y - rv - beta * h * (ddot_house - (f - f0) / m)
            j11 = 1.0
            j12 = -beta * h
            j21 = beta * h * dfd / m
            j22 = 1.0 + beta * h * dfv / m
            det = j11 * j22 - j12 * j21
            dx = (r1 * j22 - j12 * r2) / det
            dy = (j11 * r2 - j21 * r1) / det
            x -= dx
            y -= dy
            if abs(dx) <= 1e-15 + 1e-12 * abs(x) and abs(dy) <= 1e-15 + 1e-12 * abs(y):
                break
        d[i + 1] = x
        v[i + 1] = y
        fn[i + 1], _, _ = _contact_force(x, y, k, e, cmax, dmax)
        acc[i + 1] = (fn[i + 1] - f0) / m
    return d, v, fn, acc


@dataclass(frozen=True)
class AxialResponse:
    """Axial motion of the valve pair over time (Fig. 14): SI arrays.

    ``housing_acceleration`` is D''(t); ``valve_acceleration`` the upper valve's z''(t);
    ``contact_force`` F_n(t). ``periodic_from`` is the time after which the response repeats
    with ``period``.
    """

    t: np.ndarray
    housing_displacement: np.ndarray
    housing_acceleration: np.ndarray
    valve_acceleration: np.ndarray
    contact_force: np.ndarray
    penetration: np.ndarray
    periodic_from: float
    period: float
    static_force: float
    separated: bool
    periodic: bool = True  # False: the response did not repeat within max_periods (bouncing)

    def packed(self, tol: float = 1e-6, max_harmonics: int = 64) -> np.ndarray:
        """Kernel representation: Fourier series (mode 3) if it fits, else table (mode 2)."""
        dt = float(self.t[1] - self.t[0])
        per = self.contact_force[self.t >= self.periodic_from - 0.5 * dt][:-1]
        if per.size >= 8 and self.period > 0:
            spec = np.fft.rfft(per) / per.size
            for H in (1, 2, 4, 8, 16, 32, max_harmonics):
                H = min(H, spec.size - 1)
                a0 = spec[0].real
                a = 2 * spec[1:H + 1].real
                b = -2 * spec[1:H + 1].imag
                ph = 2 * np.pi * np.arange(per.size) / per.size
                rec = a0 + sum(a[h] * np.cos((h + 1) * ph) + b[h] * np.sin((h + 1) * ph)
                               for h in range(H))
                if np.max(np.abs(rec - per)) <= tol * self.static_force:
                    # series in F t with t = 0 at the start of the periodic window
                    F = 2 * np.pi / self.period
                    shift = F * self.periodic_from
                    hh = np.arange(1, H + 1)
                    a_t = a * np.cos(hh * shift) - b * np.sin(hh * shift)
                    b_t = a * np.sin(hh * shift) + b * np.cos(hh * shift)
                    head = [MODE_FOURIER, self.static_force, 0, F, 0, 0, 0, self.period, H]
                    return np.concatenate([head, [a0], a_t, b_t]).astype(np.float64)
        head = [MODE_TABLE, self.static_force, 0, 0, 0, dt, self.periodic_from, self.period,
                self.t.size]
        return np.concatenate([head, self.contact_force]).astype(np.float64)


def axial_response(static_force: float, mass: float, stiffness: float, exponent: float,
                   max_damping: float, max_penetration: float, amplitude: float,
                   frequency: float, phase: float = 0.0, model: str = "compliant",
                   max_periods: int = 400, tol: float = 1e-7) -> AxialResponse:
    """Contact force F_n(t) under the axial vibration D = E sin(F t + G) (Eqs. 30, 35).

    SI arguments: N, kg, N/m^e, -, N*s/m, m, m, rad/s, rad. Integrates until two consecutive
    periods of F_n agree to ``tol`` (relative), then returns the transient plus one period.
    """
    E, F, G = float(amplitude), float(frequency), float(phase)
    if E == 0.0 or F == 0.0:
        t = np.array([0.0, 1.0])
        z = np.zeros(2)
        d0 = (static_force / stiffness) ** (1.0 / exponent)
        return AxialResponse(t, z, z, z, np.full(2, static_force), np.full(2, d0), 0.0, 1.0,
                             static_force, False)
    period = 2.0 * math.pi / F
    if model == "rigid":
        n = 2000
        t = np.linspace(0.0, period, n + 1)
        D = E * np.sin(F * t + G)
        acc = -E * F * F * np.sin(F * t + G)
        fn = static_force + mass * acc
        d0 = (static_force / stiffness) ** (1.0 / exponent)
        return AxialResponse(t, D, acc, acc, fn, np.full_like(t, d0), 0.0, period,
                             static_force, bool(np.any(fn <= 0)))
    if model != "compliant":
        raise ValueError(f"axial model {model!r} is not allowed: use 'compliant' or 'rigid'")
    d0 = (static_force / stiffness) ** (1.0 / exponent)
    k_lin = stiffness * exponent * d0 ** (exponent - 1.0)
    tau = max(max_damping / k_lin, 1e-7)  # slow contact time constant
    h_max = min(period / 1000.0, tau / 10.0)
    per_steps = math.ceil(period / h_max)
    h = period / per_steps
    n_per = 4
    while True:
        d, _v, fn, acc = _bdf2_axial(static_force, mass, stiffness, exponent, max_damping,
                                     max_penetration, E, F, G, h, n_per * per_steps)
        last = fn[-per_steps - 1:]
        prev = fn[-2 * per_steps - 1:-per_steps]
        converged = bool(np.max(np.abs(last - prev)) <= tol * static_force)
        if converged or n_per >= max_periods:
            break
        n_per *= 2
    t = np.arange(fn.size) * h
    D = E * np.sin(F * t + G)
    house_acc = -E * F * F * np.sin(F * t + G)
    return AxialResponse(t, D, house_acc, acc, fn, d, (n_per - 1) * period, period,
                         static_force, bool(np.any(fn <= 0)), converged)


def peak_acceleration(amplitude: float, frequency: float) -> float:
    """Peak axial acceleration of Eq. (36), E F^2 (m/s^2, with F in rad/s)."""
    return abs(amplitude) * frequency**2


def axial_severity(peak: float, gravity: float = 9.8) -> str:
    """Eq. (37): 'none' (0), 'mild' <= 3 g, 'moderate' <= 8 g, 'severe' > 8 g."""
    if peak <= 0.0:
        return "none"
    if peak <= 3.0 * gravity:
        return "mild"
    if peak <= 8.0 * gravity:
        return "moderate"
    return "severe"
