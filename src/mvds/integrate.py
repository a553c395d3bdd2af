"""Time integration of the platform: a compiled event-driven integrator and a scipy reference.

The block (eccentric block + upper plate valve) turns about the tool axis; state (theta,
omega_E), theta unbounded so laps are counted. Torques on it (positive clockwise, the paper's
direction, Section 2.2):

    J omega_E' = T_f - T_E sin(alpha) sin(theta) - C_d omega_E [+ T_B + T_M]

with the plate-valve friction T_f, the eccentric moment of Eq. (1), the viscous damping of
Eq. (32) and, optionally, the bearing (Eq. 3) and mud (Eq. 4) torques (both dragging the block
with the shell; T_M = c_M (omega_shell - omega_E), T_B = mu_B-term |cos theta| sign).

``coulomb`` friction is integrated as a piecewise-smooth system:

* *slip*: T_f = s mu_d r_f F_n(t), s = sign(omega_shell - omega_E) fixed during the phase;
  a smooth 2-state ODE, integrated by Dormand-Prince 5(4) with adaptive steps;
* *stick*: omega_E = omega_shell(t), theta = theta_s + phi(t) - phi(t_s) in closed form; the
  torque needed, T_need = J omega_shell' + T_E sin(alpha) sin(theta) + C_d omega_shell, is
  checked against the static limit mu_s r_f F_n(t) (+ bearing); nothing is integrated.

Switches are events located inside a step by re-stepping from the step start (Illinois
iterations on the step length, each one Dormand-Prince step, so an event is located at the
method's full accuracy): the relative velocity crossing zero (slip -> stick test), the stick
limit being exceeded (stick -> slip, located by Illinois on the closed form), the block
turning (omega_E = 0), laps, and profile knots (steps land on them). Steps are bounded by a
fraction of the shortest forcing period, so double crossings within a step are not missed.

``regularized`` friction (Eq. 31) is integrated as one smooth, stiff ODE by the same method.

r_f = (2/3) r_p is the torque radius of a uniformly loaded disc (Eq. 2: T_p = mu (2/3) r_p F_n
with F_n = P pi r_p^2).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .dynamics.contact import fn_value
from .dynamics.excitation import next_breakpoint, shell_accel, shell_angle, shell_speed
from .dynamics.friction import regularized_mu, smooth_sign

__all__ = ["run_batch", "run_kernel"]

# --- kernel parameter vector p ---------------------------------------------------------------
P_J, P_TE, P_RF, P_MUD, P_MUS, P_CD, P_TB, P_CM, P_LAW, P_WS, P_WD, P_TH0, P_OM0 = range(13)
N_P = 13
# --- settings vector s -----------------------------------------------------------------------
(S_TEND, S_RTOL, S_ATOL, S_HMAX, S_SETTLE, S_EARLY, S_RECORD, S_MAXSTEPS, S_STOP_DECIDED,
 S_LAPS, S_H0) = range(11)
N_S = 11
# --- outcome codes ---------------------------------------------------------------------------
OUT_OSCILLATES, OUT_ROTATES, OUT_SETTLES = 0, 1, 2
# --- result scalars r ------------------------------------------------------------------------
(R_OUTCOME, R_TDECIDED, R_SETTLED, R_STABLE, R_MAXDEFL, R_THMIN, R_THMAX, R_NSTEPS, R_NEVENTS,
 R_DIRECTION, R_TEND, R_LASTAMP, R_NREC, R_OVERFLOW, R_NSTICK, R_EARLY) = range(16)
N_R = 16
LAW_COULOMB, LAW_REGULARIZED = 0, 1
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
def _friction_core(th, om, ws, fnv, sgn, p):
    """Friction torque on the block from its state, the shell speed ws and the contact force
    fnv: valve (+ bearing), Coulomb slip in direction sgn or the regularized law (Eq. 31)."""
    if p[P_LAW] == LAW_REGULARIZED:
        mu = regularized_mu(om - ws, p[P_MUD], p[P_MUS], p[P_WS], p[P_WD])
        return mu * p[P_RF] * fnv + p[P_TB] * abs(math.cos(th)) * smooth_sign(ws - om, p[P_WD])
    return sgn * (p[P_MUD] * p[P_RF] * fnv + p[P_TB] * abs(math.cos(th)))


@njit(cache=True)
def _friction_torque(t, th, om, sgn, p, sh, fn):
    return _friction_core(th, om, shell_speed(t, sh), fn_value(t, fn), sgn, p)


@njit(cache=True)
def _accel(t, th, om, sgn, p, sh, fn):
    """omega_E' in slip (coulomb, direction sgn) or for the regularized law."""
    ws = shell_speed(t, sh)
    tf = _friction_core(th, om, ws, fn_value(t, fn), sgn, p)
    tq = tf - p[P_TE] * math.sin(th) - p[P_CD] * om + p[P_CM] * (ws - om)
    return tq / p[P_J]


@njit(cache=True)
def _dp_step(t, th, om, h, k1, sgn, p, sh, fn):
    """One Dormand-Prince step. Returns th1, om1, error estimates, k7 (= accel at end)."""
    # y = (th, om), f = (om, a)
    a1 = k1
    th2 = th + h * A21 * om
    om2 = om + h * A21 * a1
    a2 = _accel(t + C2 * h, th2, om2, sgn, p, sh, fn)
    th3 = th + h * (A31 * om + A32 * om2)
    om3 = om + h * (A31 * a1 + A32 * a2)
    a3 = _accel(t + C3 * h, th3, om3, sgn, p, sh, fn)
    th4 = th + h * (A41 * om + A42 * om2 + A43 * om3)
    om4 = om + h * (A41 * a1 + A42 * a2 + A43 * a3)
    a4 = _accel(t + C4 * h, th4, om4, sgn, p, sh, fn)
    th5 = th + h * (A51 * om + A52 * om2 + A53 * om3 + A54 * om4)
    om5 = om + h * (A51 * a1 + A52 * a2 + A53 * a3 + A54 * a4)
    a5 = _accel(t + C5 * h, th5, om5, sgn, p, sh, fn)
    th6 = th + h * (A61 * om + A62 * om2 + A63 * om3 + A64 * om4 + A65 * om5)
    om6 = om + h * (A61 * a1 + A62 * a2 + A63 * a3 + A64 * a4 + A65 * a5)
    a6 = _accel(t + h, th6, om6, sgn, p, sh, fn)
    th7 = th + h * (B1 * om + B3 * om3 + B4 * om4 + B5 * om5 + B6 * om6)
    om7 = om + h * (B1 * a1 + B3 * a3 + B4 * a4 + B5 * a5 + B6 * a6)
    a7 = _accel(t + h, th7, om7, sgn, p, sh, fn)
    e_th = h * (E1 * om + E3 * om3 + E4 * om4 + E5 * om5 + E6 * om6 + E7 * om7)
    e_om = h * (E1 * a1 + E3 * a3 + E4 * a4 + E5 * a5 + E6 * a6 + E7 * a7)
    return th7, om7, e_th, e_om, a7


@njit(cache=True)
def _t_need(t, th, p, sh, fn):
    """Torque the friction must transmit to keep the block co-rotating with the shell."""
    ws = shell_speed(t, sh)
    return p[P_J] * shell_accel(t, sh) + p[P_TE] * math.sin(th) + p[P_CD] * ws


@njit(cache=True)
def _capacity(t, th, p, fn):
    return p[P_MUS] * p[P_RF] * fn_value(t, fn) + p[P_TB] * abs(math.cos(th))


@njit(cache=True)
def _events(t, th, om, a, sgn, osign, th0, th_top, p, sh, early):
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
    if p[P_LAW] == LAW_COULOMB:
        g_rel = sgn * (shell_speed(t, sh) - om)
        g_min = -sgn * (shell_accel(t, sh) - a)
    g_turn = osign * om if osign != 0.0 else 1.0
    g_up = th0 + 2.0 * math.pi - th
    g_dn = th - (th0 - 2.0 * math.pi)
    g_top = th_top - th if early else 1.0
    return g_rel, g_turn, g_up, g_dn, g_top, g_min


@njit(cache=True)
def _locate(ev, t, th, om, k1, h, fb, sgn, osign, th0, th_top, p, sh, fn, early):
    """Step length in (0, h] to the first zero of event function ``ev`` (Illinois on the
    step length; every evaluation is one Dormand-Prince step from t, so the event state has
    the method's full accuracy). Returns the end of the final bracket (g <= 0 there)."""
    fa = _events(t, th, om, k1, sgn, osign, th0, th_top, p, sh, early)[ev]
    if fa <= 0.0:
        fa = 1e-300  # starts on the event surface
    a = 0.0
    b = h
    side = 0
    for _ in range(100):
        c = (a * fb - b * fa) / (fb - fa) if fb != fa else 0.5 * (a + b)
        if not (a < c < b):
            c = 0.5 * (a + b)
        thc, omc, _e1, _e2, kc = _dp_step(t, th, om, c, k1, sgn, p, sh, fn)
        fc = _events(t + c, thc, omc, kc, sgn, osign, th0, th_top, p, sh, early)[ev]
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
def _on_lap(t, th, th0, laps, decided, t_decided):
    """A lap completed (either direction): count it, move the reference, decide 'rotates'.
    Returns laps, direction, th0, decided, t_decided."""
    direction = 1.0 if th > th0 else -1.0
    if not decided:
        decided = True
        t_decided = t
    return laps + 1, direction, th0 + 2.0 * math.pi * direction, decided, t_decided


@njit(cache=True)
def _on_top(t, th_top, decided, t_decided, outcome, early_flag, direction):
    """theta passed the next top (constant input): decides 'rotates' early.
    Returns th_top, decided, t_decided, outcome, early_flag, direction."""
    if not decided:
        return th_top + 2.0 * math.pi, True, t, OUT_ROTATES, 1.0, 1.0
    return th_top + 2.0 * math.pi, decided, t_decided, outcome, early_flag, direction


@njit(cache=True)
def _record(buf, i, t, th, om, ws, fnv, tf, stick):
    if i < buf.shape[0]:
        buf[i, 0] = t
        buf[i, 1] = th
        buf[i, 2] = om
        buf[i, 3] = ws
        buf[i, 4] = fnv
        buf[i, 5] = tf
        buf[i, 6] = stick
    return i + 1


@njit(cache=True)
def run_kernel(p, s, sh, fn, buf):
    """Simulate one platform. Returns the result scalars (see R_*); fills ``buf`` (n x 7:
    t, theta, omega_E, omega_shell, F_n, friction torque, stick) when recording."""
    r = np.full(N_R, np.nan)
    t_end = s[S_TEND]
    rtol = s[S_RTOL]
    atol = s[S_ATOL]
    hmax = s[S_HMAX]
    settle_tol = s[S_SETTLE]
    early = s[S_EARLY] > 0.5
    record = s[S_RECORD] > 0.5
    max_steps = int(s[S_MAXSTEPS])
    stop_decided = s[S_STOP_DECIDED] > 0.5
    laps_target = s[S_LAPS]
    coulomb = p[P_LAW] == LAW_COULOMB

    t = 0.0
    th = p[P_TH0]
    om = p[P_OM0]
    th_start = th
    th0 = th  # lap reference
    th_top = math.pi * (2.0 * math.floor((th + math.pi) / (2.0 * math.pi)) + 1.0)
    if th_top <= th:
        th_top += 2.0 * math.pi
    outcome = OUT_OSCILLATES
    decided = False
    t_decided = np.nan
    settled = np.nan
    stable = np.nan
    max_defl = np.nan
    th_min = th
    th_max = th
    last_amp = np.nan
    n_steps = 0
    n_events = 0
    n_stick = 0
    laps = 0
    direction = 0.0
    nrec = 0
    early_flag = 0.0

    # extrema bookkeeping
    have_ext = False
    ext_prev = 0.0
    n_turns = 0

    # initial mode
    ws0 = shell_speed(0.0, sh)
    stick = False
    sgn = 1.0
    if coulomb:
        dw = ws0 - om
        if dw > 0:
            sgn = 1.0
        elif dw < 0:
            sgn = -1.0
        else:
            tn = _t_need(0.0, th, p, sh, fn)
            if abs(tn) <= _capacity(0.0, th, p, fn):
                stick = True
            else:
                sgn = 1.0 if tn > 0 else -1.0
    osign = 0.0 if om == 0.0 else (1.0 if om > 0 else -1.0)

    if record:
        tf0 = _t_need(0.0, th, p, sh, fn) if stick else _friction_torque(0.0, th, om, sgn, p,
                                                                         sh, fn)
        nrec = _record(buf, nrec, 0.0, th, om, ws0, fn_value(0.0, fn), tf0, 1.0 if stick else 0.0)

    h = s[S_H0]
    k1 = _accel(t, th, om, sgn, p, sh, fn)
    at_min = False
    h_resume = 0.0
    while t < t_end and n_steps < max_steps:
        if stick:
            # ---------------- stick: closed form, scan the exit function ----------------
            n_stick += 1
            t_s = t
            th_s = th
            phi_s = shell_angle(t_s, sh)
            exited = False
            at_rest = False
            while t < t_end and n_steps < max_steps:
                bp = next_breakpoint(t, sh)
                ws = shell_speed(t, sh)
                dt = hmax
                if abs(ws) > 1e-12:
                    dt = min(dt, 0.02 / abs(ws))
                dt = min(dt, t_end - t)
                at_bp = bp - t <= dt
                if at_bp:
                    dt = bp - t
                if dt <= 0.0:
                    dt = 1e-12
                t1 = bp if at_bp else t + dt
                th1 = th_s + shell_angle(t1, sh) - phi_s
                x1 = abs(_t_need(t1, th1, p, sh, fn)) - _capacity(t1, th1, p, fn)
                g_up = th0 + 2.0 * math.pi - th1
                g_dn = th1 - (th0 - 2.0 * math.pi)
                g_top = th_top - th1 if early else 1.0
                n_steps += 1
                if x1 > 0.0 or g_up <= 0.0 or g_dn <= 0.0 or g_top <= 0.0:
                    # locate the earliest event by bisection on the closed form
                    a = t
                    b = t1
                    for _ in range(200):
                        m = 0.5 * (a + b)
                        thm = th_s + shell_angle(m, sh) - phi_s
                        xm = abs(_t_need(m, thm, p, sh, fn)) - _capacity(m, thm, p, fn)
                        hit = xm > 0.0 or th0 + 2.0 * math.pi - thm <= 0.0 or \
                            thm - (th0 - 2.0 * math.pi) <= 0.0 or (early and th_top - thm <= 0.0)
                        if hit:
                            b = m
                        else:
                            a = m
                        if b - a <= 1e-14 * (1.0 + abs(b)):
                            break
                    t = b
                    th = th_s + shell_angle(t, sh) - phi_s
                    om = shell_speed(t, sh)
                    n_events += 1
                    th_min = min(th_min, th)
                    th_max = max(th_max, th)
                    if record:
                        nrec = _record(buf, nrec, t, th, om, om, fn_value(t, fn),
                                       _t_need(t, th, p, sh, fn), 1.0)
                    if th0 + 2.0 * math.pi - th <= 0.0 or th - (th0 - 2.0 * math.pi) <= 0.0:
                        laps, direction, th0, decided, t_decided = _on_lap(
                            t, th, th0, laps, decided, t_decided)
                        outcome = OUT_ROTATES
                        if laps >= laps_target:
                            exited = True
                            break
                        continue
                    if early and th_top - th <= 0.0:
                        th_top, decided, t_decided, outcome, early_flag, direction = _on_top(
                            t, th_top, decided, t_decided, outcome, early_flag, direction)
                        if stop_decided:
                            exited = True
                            break
                        continue
                    # stick -> slip
                    tn = _t_need(t, th, p, sh, fn)
                    sgn = 1.0 if tn > 0.0 else -1.0
                    stick = False
                    exited = True
                    break
                t = t1
                th = th1
                # left limit of the shell speed (a profile step at t1 comes after)
                om = shell_speed(t - 1e-13 * (1.0 + t), sh) if at_bp else shell_speed(t, sh)
                th_min = min(th_min, th)
                th_max = max(th_max, th)
                if record:
                    nrec = _record(buf, nrec, t, th, om, om, fn_value(t, fn),
                                   _t_need(t, th, p, sh, fn), 1.0)
                if at_bp:
                    # profile knot: a speed step breaks the stick (the block keeps its speed)
                    ws_after = shell_speed(t, sh)
                    if abs(ws_after - om) > 1e-9 * (1.0 + abs(om)):
                        sgn = 1.0 if ws_after > om else -1.0
                        stick = False
                        exited = True
                        break
                    om = ws_after
                # a shell at rest for good with the block held: settled
                if om == 0.0 and shell_accel(t, sh) == 0.0 and \
                        next_breakpoint(t, sh) == np.inf and shell_speed(t + 1.0, sh) == 0.0:
                    outcome = OUT_SETTLES
                    settled = th
                    stable = t
                    if not decided:
                        decided = True
                        t_decided = t
                    exited = True
                    at_rest = True
                    break
            if outcome == OUT_ROTATES and (laps >= laps_target or (decided and stop_decided)):
                break
            if at_rest:
                break
            if not exited:
                break
            k1 = _accel(t, th, om, sgn, p, sh, fn)
            h_resume = max(h, 1e-6)
            h = H_LEAVE  # leave the event surface with a short step (see H_LEAVE)
            continue

        # ---------------------- slip (or regularized): one adaptive step ----------------------
        bp = next_breakpoint(t, sh)
        h = min(h, hmax, t_end - t)
        to_bp = bp - t <= h
        if to_bp:
            h = bp - t
        if h <= 0.0:
            h = 1e-12
        th1, om1, eth, eom, k7 = _dp_step(t, th, om, h, k1, sgn, p, sh, fn)
        sc_th = atol + rtol * max(abs(th), abs(th1))
        sc_om = atol + rtol * max(abs(om), abs(om1))
        err = math.sqrt(0.5 * ((eth / sc_th) ** 2 + (eom / sc_om) ** 2))
        n_steps += 1
        if err > 1.0:
            h = h * max(0.2, 0.9 * err ** -0.2)
            continue
        # accepted: check events at the step end
        g = _events(t + h, th1, om1, k7, sgn, osign, th0, th_top, p, sh, early)
        g0_min = _events(t, th, om, k1, sgn, osign, th0, th_top, p, sh, early)[5]
        triggered = False
        for ev in range(5):
            if g[ev] <= 0.0:
                triggered = True
        relmin = g0_min > 0.0 and g[5] <= 0.0 and not at_min
        at_min = False
        if triggered or relmin:
            # locate the earliest event
            h_ev = h
            which = -1
            for ev in range(6):
                if ev < 5 and g[ev] > 0.0:
                    continue
                if ev == 5 and not relmin:
                    continue
                b = _locate(ev, t, th, om, k1, h, g[ev], sgn, osign, th0, th_top, p, sh, fn,
                            early)
                if which < 0 or b < h_ev:
                    h_ev = b
                    which = ev
            if which == 5:
                # at the minimum of the relative velocity: crossed zero and back inside the
                # step? Then the first crossing lies before it.
                thm, omm, _e1, _e2, km = _dp_step(t, th, om, h_ev, k1, sgn, p, sh, fn)
                g_rel_m = _events(t + h_ev, thm, omm, km, sgn, osign, th0, th_top, p, sh,
                                  early)[0]
                if g_rel_m <= 0.0:
                    h_ev = _locate(0, t, th, om, k1, h_ev, g_rel_m, sgn, osign, th0, th_top,
                                   p, sh, fn, early)
                    which = 0
            th1, om1, eth, eom, k7 = _dp_step(t, th, om, h_ev, k1, sgn, p, sh, fn)
            t = t + h_ev
            th = th1
            om = om1
            n_events += 1
            th_min = min(th_min, th)
            th_max = max(th_max, th)
            if which == 5:
                n_events -= 1  # not a switch: the step just ended at the minimum
                at_min = True  # do not find the same minimum again from here
            elif which == 0:
                # relative velocity reached zero: stick test
                ws = shell_speed(t, sh)
                om = ws
                tn = _t_need(t, th, p, sh, fn)
                if abs(tn) <= _capacity(t, th, p, fn):
                    stick = True
                else:
                    sgn = 1.0 if tn > 0.0 else -1.0
            elif which == 1:
                # the block turns: an extremum of theta
                n_turns += 1
                if n_turns == 1 and osign > 0.0:
                    max_defl = th
                    if early and not decided:
                        # constant input: turned back below the top, can never rotate
                        # (bounded); 'settles' only once the swing has decayed
                        decided = True
                        t_decided = t
                        early_flag = 1.0
                if have_ext:
                    last_amp = 0.5 * abs(th - ext_prev)
                    if last_amp < settle_tol:
                        outcome = OUT_SETTLES
                        settled = 0.5 * (th + ext_prev)
                        stable = t
                        if not decided:
                            decided = True
                            t_decided = t
                        if record:
                            nrec = _record(buf, nrec, t, th, om, shell_speed(t, sh),
                                           fn_value(t, fn),
                                           _friction_torque(t, th, om, sgn, p, sh, fn), 0.0)
                        break
                ext_prev = th
                have_ext = True
                osign = -osign
            elif which == 2 or which == 3:
                laps, direction, th0, decided, t_decided = _on_lap(
                    t, th, th0, laps, decided, t_decided)
                outcome = OUT_ROTATES
            elif which == 4:
                th_top, decided, t_decided, outcome, early_flag, direction = _on_top(
                    t, th_top, decided, t_decided, outcome, early_flag, direction)
            if record:
                nrec = _record(buf, nrec, t, th, om, shell_speed(t, sh), fn_value(t, fn),
                               _t_need(t, th, p, sh, fn) if stick else
                               _friction_torque(t, th, om, sgn, p, sh, fn),
                               1.0 if stick else 0.0)
            if outcome == OUT_ROTATES and (laps >= laps_target or stop_decided):
                break
            if decided and stop_decided:
                break
            k1 = _accel(t, th, om, sgn, p, sh, fn)
            if osign == 0.0 and om != 0.0:
                osign = 1.0 if om > 0 else -1.0
            if which != 5:
                h_resume = max(h, 1e-6)
                h = H_LEAVE  # leave the event surface with a short step (see H_LEAVE)
            continue
        # no event
        t = bp if to_bp else t + h
        th = th1
        om = om1
        k1 = k7
        th_min = min(th_min, th)
        th_max = max(th_max, th)
        if osign == 0.0 and om != 0.0:
            osign = 1.0 if om > 0 else -1.0
        if record:
            nrec = _record(buf, nrec, t, th, om, shell_speed(t, sh), fn_value(t, fn),
                           _friction_torque(t, th, om, sgn, p, sh, fn), 0.0)
        if to_bp and coulomb:
            # profile knot: a speed step may reverse the relative velocity
            dw = shell_speed(t, sh) - om
            if dw * sgn < 0.0:
                sgn = -sgn
                k1 = _accel(t, th, om, sgn, p, sh, fn)
            elif dw == 0.0:
                tn = _t_need(t, th, p, sh, fn)
                if abs(tn) <= _capacity(t, th, p, fn):
                    stick = True
        h = h * min(5.0, max(0.2, 0.9 * err ** -0.2)) if err > 0 else 5.0 * h
        if h_resume > 0.0:  # back to the step length used before the event
            h = max(h, h_resume)
            h_resume = 0.0

    r[R_OUTCOME] = outcome
    r[R_TDECIDED] = t_decided
    r[R_SETTLED] = settled
    r[R_STABLE] = stable
    r[R_MAXDEFL] = max_defl
    r[R_THMIN] = th_min - th_start
    r[R_THMAX] = th_max - th_start
    r[R_NSTEPS] = n_steps
    r[R_NEVENTS] = n_events
    r[R_DIRECTION] = direction
    r[R_TEND] = t
    r[R_LASTAMP] = last_amp
    r[R_NREC] = nrec
    r[R_OVERFLOW] = 1.0 if nrec > buf.shape[0] else 0.0
    r[R_NSTICK] = n_stick
    r[R_EARLY] = early_flag
    return r


@njit(cache=True, parallel=True)
def run_batch(P, S, sh, fn):
    """Run many parameter sets (rows of P, settings rows of S) without recording, in
    parallel over the rows (numba prange). ``sh`` and ``fn`` are shared."""
    n = P.shape[0]
    out = np.empty((n, N_R))
    dummy = np.empty((0, 7))
    for i in prange(n):
        out[i] = run_kernel(P[i], S[i], sh, fn, dummy)
    return out


@njit(cache=True, parallel=True)
def run_rows(P, S, SH, FN):
    """Like ``run_batch`` but every row has its own shell input and contact force (rows of
    SH and FN, zero-padded: the packed arrays carry their own lengths)."""
    n = P.shape[0]
    out = np.empty((n, N_R))
    dummy = np.empty((0, 7))
    for i in prange(n):
        out[i] = run_kernel(P[i], S[i], SH[i], FN[i], dummy)
    return out
