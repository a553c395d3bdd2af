"""The compiled event-driven integrator of the platform (numba).

``coulomb`` friction is integrated as a piecewise-smooth system:

* *slip*: T_f = s mu_d r_f F_n(t), s = sign(omega_shell - omega_E) fixed during the phase;
  a smooth 2-state ODE (:func:`mvds.engine.model.accel`), integrated by Dormand-Prince 5(4)
  with adaptive steps (:func:`slip_step`);
* *stick*: omega_E = omega_shell(t), theta = theta_s + phi(t) - phi(t_s) in closed form
  (:func:`mvds.engine.rules.stick_phase`, shared with the scipy reference); nothing is
  integrated.

Switches are events located inside a step by re-stepping from the step start (Illinois
iterations on the step length, each one Dormand-Prince step, so an event is located at the
method's full accuracy): the relative velocity crossing zero (slip -> stick test), the block
turning (omega_E = 0), laps, the top, and the minimum of the relative velocity (a double
crossing inside one step). Steps land on profile knots. Steps are bounded by a fraction of
the shortest forcing period. What an event *means* is decided by the shared outcome rules
(:func:`mvds.engine.rules.on_event`).

``regularized`` friction (Eq. 31) is integrated as one smooth, stiff ODE by the same method.

Inputs and outputs are the packed arrays of :mod:`mvds.engine.layout`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..dynamics.excitation import shell_accel, shell_speed
from . import rules
from .layout import N_R, Law, new_ledger, new_ring, pack_result, unpack_params, unpack_settings
from .model import accel
from .rules import EV_MIN, EV_REL, on_event, record_state

__all__ = ["run_batch", "run_kernel", "run_rows", "slip_step"]

#: First step after an event, s. The state then sits on the event surface (g = 0); a short
#: step moves it clearly off (g grows like its derivative times 1e-7 s, far above rounding)
#: before a full step is tried, so a second crossing within that step is located from a
#: proper bracket instead of collapsing onto the starting point.
H_LEAVE = 1e-7

# Dormand-Prince 5(4) tableau
A21 = 1 / 5
A31, A32 = 3 / 40, 9 / 40
A41, A42, A43 = 44 / 45, -56 / 15, 32 / 9
A51, A52, A53, A54 = 19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729
A61, A62, A63, A64, A65 = 9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656
B1, B3, B4, B5, B6 = 35 / 384, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84
E1, E3, E4, E5, E6, E7 = (71 / 57600, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525,
                          -1 / 40)
C2, C3, C4, C5 = 1 / 5, 3 / 10, 4 / 5, 8 / 9


@njit(cache=True)
def _dp_step(t, th, om, h, k1, sgn, m, sh, fn):
    """One Dormand-Prince step. Returns th1, om1, error estimates, k7 (= accel at end)."""
    # y = (th, om), f = (om, a)
    a1 = k1
    th2 = th + h * A21 * om
    om2 = om + h * A21 * a1
    a2 = accel(t + C2 * h, th2, om2, sgn, m, sh, fn)
    th3 = th + h * (A31 * om + A32 * om2)
    om3 = om + h * (A31 * a1 + A32 * a2)
    a3 = accel(t + C3 * h, th3, om3, sgn, m, sh, fn)
    th4 = th + h * (A41 * om + A42 * om2 + A43 * om3)
    om4 = om + h * (A41 * a1 + A42 * a2 + A43 * a3)
    a4 = accel(t + C4 * h, th4, om4, sgn, m, sh, fn)
    th5 = th + h * (A51 * om + A52 * om2 + A53 * om3 + A54 * om4)
    om5 = om + h * (A51 * a1 + A52 * a2 + A53 * a3 + A54 * a4)
    a5 = accel(t + C5 * h, th5, om5, sgn, m, sh, fn)
    th6 = th + h * (A61 * om + A62 * om2 + A63 * om3 + A64 * om4 + A65 * om5)
    om6 = om + h * (A61 * a1 + A62 * a2 + A63 * a3 + A64 * a4 + A65 * a5)
    a6 = accel(t + h, th6, om6, sgn, m, sh, fn)
    th7 = th + h * (B1 * om + B3 * om3 + B4 * om4 + B5 * om5 + B6 * om6)
    om7 = om + h * (B1 * a1 + B3 * a3 + B4 * a4 + B5 * a5 + B6 * a6)
    a7 = accel(t + h, th7, om7, sgn, m, sh, fn)
    e_th = h * (E1 * om + E3 * om3 + E4 * om4 + E5 * om5 + E6 * om6 + E7 * om7)
    e_om = h * (E1 * a1 + E3 * a3 + E4 * a4 + E5 * a5 + E6 * a6 + E7 * a7)
    return th7, om7, e_th, e_om, a7


@njit(cache=True)
def _events(t, th, om, a, sgn, led, m, sh):
    """Event functions, positive before the event: (0) relative velocity, (1) turn,
    (2) lap forward, (3) lap backward, (4) top, (5) minimum of the relative velocity.

    (5) is -s (omega_shell' - omega_E'): it turns non-positive where s (omega_shell -
    omega_E) has a local minimum. Between two zero crossings of the relative velocity lies
    such a minimum (Rolle), so a double crossing inside one step is caught there even when
    the step's end points show no sign change (the failure of plain end-point tests,
    scipy #9228). ``a`` is omega_E' at (t, th, om).
    """
    g_rel = 1.0
    g_min = 1.0
    if m.law == Law.COULOMB:
        g_rel = sgn * (shell_speed(t, sh) - om)
        g_min = -sgn * (shell_accel(t, sh) - a)
    g_turn = led.osign * om if led.osign != 0.0 else 1.0
    g_up = led.th0 + 2.0 * math.pi - th
    g_dn = th - (led.th0 - 2.0 * math.pi)
    g_top = led.th_top - th if led.top_rule else 1.0
    return g_rel, g_turn, g_up, g_dn, g_top, g_min


@njit(cache=True)
def _g_min(t, a, sgn, m, sh):
    """Event function (5) of :func:`_events` alone (the step start needs only it)."""
    if m.law == Law.COULOMB:
        return -sgn * (shell_accel(t, sh) - a)
    return 1.0


@njit(cache=True)
def _locate(ev, t, th, om, k1, h, fb, sgn, led, m, sh, fn):
    """Step length in (0, h] to the first zero of event function ``ev`` (Illinois on the
    step length; every evaluation is one Dormand-Prince step from t, so the event state has
    the method's full accuracy). Returns the end of the final bracket (g <= 0 there)."""
    fa = _events(t, th, om, k1, sgn, led, m, sh)[ev]
    if fa <= 0.0:
        fa = 1e-300  # starts on the event surface
    a = 0.0
    b = h
    side = 0
    for _ in range(100):
        c = (a * fb - b * fa) / (fb - fa) if fb != fa else 0.5 * (a + b)
        if not (a < c < b):
            c = 0.5 * (a + b)
        thc, omc, _e1, _e2, kc = _dp_step(t, th, om, c, k1, sgn, m, sh, fn)
        fc = _events(t + c, thc, omc, kc, sgn, led, m, sh)[ev]
        if fc <= 0.0:
            b = c
            fb = fc
            if side == -1:
                fa *= 0.5
            side = -1
        else:
            a = c
            fa = fc
            if side == 1:
                fb *= 0.5
            side = 1
        if b - a <= 1e-13 * (1.0 + t) or fb == 0.0:
            break
    return b


@njit(cache=True)
def _first_event(t, th, om, k1, h, g, relmin, sgn, led, m, sh, fn):
    """The earliest event inside an accepted step of length h whose end values are ``g``.
    Returns (step length to it, its index). At a minimum of the relative velocity that lies
    below zero the relative velocity crossed zero and back: the first crossing is returned."""
    h_ev = h
    which = -1
    for ev in range(6):
        if ev < EV_MIN and g[ev] > 0.0:
            continue
        if ev == EV_MIN and not relmin:
            continue
        b = _locate(ev, t, th, om, k1, h, g[ev], sgn, led, m, sh, fn)
        if which < 0 or b < h_ev:
            h_ev = b
            which = ev
    if which == EV_MIN:
        thm, omm, _e1, _e2, km = _dp_step(t, th, om, h_ev, k1, sgn, m, sh, fn)
        g_rel_m = _events(t + h_ev, thm, omm, km, sgn, led, m, sh)[EV_REL]
        if g_rel_m <= 0.0:
            h_ev = _locate(EV_REL, t, th, om, k1, h_ev, g_rel_m, sgn, led, m, sh, fn)
            which = EV_REL
    return h_ev, which


@njit(cache=True)
def _step_error(th, om, th1, om1, eth, eom, cfg):
    sc_th = cfg.atol + cfg.rtol * max(abs(th), abs(th1))
    sc_om = cfg.atol + cfg.rtol * max(abs(om), abs(om1))
    return math.sqrt(0.5 * ((eth / sc_th) ** 2 + (eom / sc_om) ** 2))


@njit(cache=True)
def _event_step(t, th, om, k1, h, h_resume, g, relmin, sgn, led, m, cfg, sh, fn, buf, ring):
    """An accepted step of length h with an event inside: step to the earliest event and
    apply the rules there. Returns the state tuple of :func:`slip_step`."""
    h_ev, which = _first_event(t, th, om, k1, h, g, relmin, sgn, led, m, sh, fn)
    th, om, _e1, _e2, _k = _dp_step(t, th, om, h_ev, k1, sgn, m, sh, fn)
    t = t + h_ev
    rules.on_step(led, t, th, om)
    om, stick, sgn, stop = on_event(which, t, th, om, sgn, led, m, cfg, sh, fn, buf)
    rules.at_section(led, ring, t, th, om, stick, sgn, cfg)
    stop = stop or rules.finished(led, cfg)
    if stop:
        return t, th, om, k1, h, h_resume, False, stick, sgn, True
    k1 = accel(t, th, om, sgn, m, sh, fn)
    rules.arm_turn(led, om)
    if which == EV_MIN:
        return t, th, om, k1, h, h_resume, True, stick, sgn, False
    # leave the event surface with a short step (see H_LEAVE)
    return t, th, om, k1, H_LEAVE, max(h, 1e-6), False, stick, sgn, False


@njit(cache=True)
def slip_step(t, th, om, k1, h, h_resume, at_min, sgn, led, m, cfg, sh, fn, buf, ring):
    """One adaptive Dormand-Prince step in slip (or of the regularised ODE), with event
    location and the rules at the event or at a profile knot.

    Parameters
    ----------
    t, th, om : float
        Time (s), theta (rad), omega_E (rad/s) at the step start.
    k1 : float
        omega_E' there, rad/s^2.
    h, h_resume : float
        Step length to try, and to return to after an event (0: none), s.
    at_min : bool
        The state sits at a minimum of the relative velocity (not looked for again).
    sgn : float
        Slip direction, sign(omega_shell - omega_E) (Coulomb friction).
    led, m, cfg
        Ledger, parameters and settings of the run (:mod:`mvds.engine.layout`).
    sh, fn, buf : ndarray
        Packed shell input, contact force, recording buffer.
    ring : ndarray, shape (3, SECTION_RING)
        Section samples (:func:`mvds.engine.layout.new_ring`).

    Returns
    -------
    t, th, om, k1, h, h_resume : float
        New state and acceleration, next step length, length to resume after an event.
    at_min, stick : bool
        Ended at a minimum of the relative velocity; the block now sticks.
    sgn : float
    stop : bool
    """
    bp = rules.next_mark(t, sh, led)
    knot = rules.next_breakpoint(t, sh) == bp
    h = min(h, cfg.max_step, cfg.t_end - t)
    to_bp = bp - t <= h
    if to_bp:
        h = bp - t
    if h <= 0.0:
        h = 1e-12
    th1, om1, eth, eom, k7 = _dp_step(t, th, om, h, k1, sgn, m, sh, fn)
    err = _step_error(th, om, th1, om1, eth, eom, cfg)
    led.n_steps += 1
    if err > 1.0:  # rejected
        return t, th, om, k1, h * max(0.2, 0.9 * err ** -0.2), h_resume, at_min, False, sgn, \
            False
    g = _events(t + h, th1, om1, k7, sgn, led, m, sh)
    g0_min = _g_min(t, k1, sgn, m, sh)
    triggered = False
    for ev in range(EV_MIN):
        if g[ev] <= 0.0:
            triggered = True
    relmin = g0_min > 0.0 and g[EV_MIN] <= 0.0 and not at_min
    if triggered or relmin:
        return _event_step(t, th, om, k1, h, h_resume, g, relmin, sgn, led, m, cfg, sh, fn,
                           buf, ring)
    t = bp if to_bp else t + h
    th = th1
    om = om1
    k1 = k7
    rules.on_step(led, t, th, om)
    rules.arm_turn(led, om)
    if cfg.record:
        record_state(buf, led, t, th, om, False, sgn, m, sh, fn)
    stick = False
    if to_bp and knot and m.law == Law.COULOMB:
        stick, sgn, flipped = rules.on_knot(t, th, om, sgn, m, sh, fn)
        if flipped:
            k1 = accel(t, th, om, sgn, m, sh, fn)
    stop = False
    if to_bp:
        rules.at_section(led, ring, t, th, om, stick, sgn, cfg)
        stop = rules.finished(led, cfg)
    h = h * min(5.0, max(0.2, 0.9 * err ** -0.2)) if err > 0 else 5.0 * h
    if h_resume > 0.0:  # back to the step length used before the event
        h = max(h, h_resume)
        h_resume = 0.0
    return t, th, om, k1, h, h_resume, False, stick, sgn, stop


@njit(cache=True)
def run_kernel(p, s, sh, fn, buf):
    """Simulate one platform.

    Parameters
    ----------
    p, s : ndarray
        Packed parameters and settings (:mod:`mvds.engine.layout`).
    sh, fn : ndarray
        Packed shell input (:func:`mvds.dynamics.excitation.pack_shell`) and contact force
        (:mod:`mvds.dynamics.contact`).
    buf : ndarray, shape (n, 7)
        Recording buffer (see :data:`mvds.engine.layout.RECORD_COLUMNS`), filled when the
        settings ask to record; rows beyond its length are counted, not written.

    Returns
    -------
    ndarray, shape (18,)
        The result vector (read it with :meth:`mvds.engine.layout.KernelResult.from_row`).
    """
    m = unpack_params(p)
    cfg = unpack_settings(s)
    ledger = new_ledger()
    led = ledger[0]
    ring = new_ring()
    t = 0.0
    th = m.theta0
    om = m.omega0
    rules.start(led, th, om)
    stick, sgn = rules.initial_mode(th, om, m, sh, fn)
    rules.start_section(led, ring, th, om, stick, sgn, cfg)
    rules.arm_rules(led, t, th, om, m, cfg, sh, fn)
    if cfg.record:
        record_state(buf, led, 0.0, th, om, stick, sgn, m, sh, fn)
    h = cfg.first_step
    k1 = accel(t, th, om, sgn, m, sh, fn)
    at_min = False
    h_resume = 0.0
    while t < cfg.t_end and led.n_steps < cfg.max_steps:
        if stick:
            t, th, om, stick, sgn, status = rules.stick_phase(t, th, om, sgn, led, m, cfg, sh,
                                                              fn, buf, ring)
            if status == rules.STOP:
                break
            k1 = accel(t, th, om, sgn, m, sh, fn)
            h_resume = max(h, 1e-6)
            h = H_LEAVE  # leave the event surface with a short step (see H_LEAVE)
            continue
        t, th, om, k1, h, h_resume, at_min, stick, sgn, stop = slip_step(
            t, th, om, k1, h, h_resume, at_min, sgn, led, m, cfg, sh, fn, buf, ring)
        if stop:
            break
    return pack_result(led, t, buf.shape[0])


@njit(cache=True, parallel=True, nogil=True)
def run_batch(P, S, sh, fn):
    """Run many parameter sets (rows of ``P``, settings rows ``S``) without recording, in
    parallel over the rows (numba ``prange``); ``sh`` and ``fn`` are shared.

    Parameters
    ----------
    P : ndarray, shape (n, 13)
        Parameter rows.
    S : ndarray, shape (n, 12)
        Settings rows.
    sh, fn : ndarray
        Packed shell input and contact force, shared by all rows.

    Returns
    -------
    ndarray, shape (n, 18)
        Result rows.
    """
    n = P.shape[0]
    out = np.empty((n, N_R))
    dummy = np.empty((0, 7))
    for i in prange(n):
        out[i] = run_kernel(P[i], S[i], sh, fn, dummy)
    return out


@njit(cache=True, parallel=True, nogil=True)
def run_rows(P, S, SH, FN):
    """Like :func:`run_batch` but every row has its own shell input and contact force.

    Parameters
    ----------
    P, S : ndarray
        Parameter and settings rows.
    SH, FN : ndarray
        Rows of packed shell inputs and contact forces, zero-padded (the packed arrays carry
        their own lengths; see :func:`mvds.simulation.pad_rows`).

    Returns
    -------
    ndarray, shape (n, 18)
        Result rows.
    """
    n = P.shape[0]
    out = np.empty((n, N_R))
    dummy = np.empty((0, 7))
    for i in prange(n):
        out[i] = run_kernel(P[i], S[i], SH[i], FN[i], dummy)
    return out
