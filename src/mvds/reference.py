"""scipy reference integrator: the same physics, integrated by ``solve_ivp`` (DOP853) with
terminal events, for tests and benchmarks.

It shares the model with the compiled engine (the right-hand side, shell input and contact
force functions are the same source, called from Python) but not the integrator: slip phases
are integrated by scipy's DOP853 with its dense-output event location; stick phases use the
closed-form shell angle and ``scipy.optimize.brentq`` for the exit time. It implements the
same outcome rules. It is a careful reference, not a fast one.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from . import integrate as K
from .dynamics.contact import fn_value
from .dynamics.excitation import next_breakpoint, shell_accel, shell_angle, shell_speed

__all__ = ["run_scipy"]


def run_scipy(p, s, sh, fn):
    """Reference run: returns (result scalars as in ``integrate.run_kernel``, record n x 7)."""
    t_end = s[K.S_TEND]
    rtol, atol, hmax = s[K.S_RTOL], s[K.S_ATOL], s[K.S_HMAX]
    settle_tol = s[K.S_SETTLE]
    early = s[K.S_EARLY] > 0.5
    stop_decided = s[K.S_STOP_DECIDED] > 0.5
    laps_target = s[K.S_LAPS]
    coulomb = p[K.P_LAW] == K.LAW_COULOMB
    accel = K._accel  # compiled piece, called from Python
    t_need = K._t_need
    capacity = K._capacity
    friction = K._friction_torque
    twopi = 2 * math.pi

    t, th, om = 0.0, float(p[K.P_TH0]), float(p[K.P_OM0])
    th_start = th
    th0 = th
    th_top = math.pi * (2 * math.floor((th + math.pi) / twopi) + 1)
    if th_top <= th:
        th_top += twopi
    rows = []
    st = dict(outcome=K.OUT_OSCILLATES, decided=False, t_dec=math.nan, settled=math.nan,
              stable=math.nan, max_defl=math.nan, laps=0, direction=0.0, early_flag=0.0,
              n_events=0, n_steps=0, n_stick=0, last_amp=math.nan)
    th_min = th_max = th

    stick, sgn = False, 1.0
    if coulomb:
        dw = shell_speed(0.0, sh) - om
        if dw != 0:
            sgn = math.copysign(1.0, dw)
        else:
            tn = t_need(0.0, th, p, sh, fn)
            if abs(tn) <= capacity(0.0, th, p, fn):
                stick = True
            else:
                sgn = math.copysign(1.0, tn)
    osign = 0.0 if om == 0 else math.copysign(1.0, om)
    if osign == 0.0 and not stick:
        osign = math.copysign(1.0, accel(0.0, th, om, sgn, p, sh, fn) or 1.0)
    have_ext, ext_prev, n_turns = False, 0.0, 0
    skip_min = False

    def rec(t, th, om, stk, sgn):
        ws = shell_speed(t, sh)
        tf = t_need(t, th, p, sh, fn) if stk else friction(t, th, om, sgn, p, sh, fn)
        rows.append((t, th, om, ws, fn_value(t, fn), tf, 1.0 if stk else 0.0))

    def decide(kind, t, early_rule=False):
        if not st["decided"]:
            st["decided"] = True
            st["t_dec"] = t
            st["outcome"] = kind
            if early_rule:
                st["early_flag"] = 1.0

    rec(t, th, om, stick, sgn)
    while t < t_end:
        if stick:
            st["n_stick"] += 1
            th_s, phi_s = th, shell_angle(t, sh)

            def theta_at(tt, th_s=th_s, phi_s=phi_s):
                return th_s + shell_angle(tt, sh) - phi_s

            def exit_fun(tt):
                tht = theta_at(tt)
                return abs(t_need(tt, tht, p, sh, fn)) - capacity(tt, tht, p, fn)

            # the lap references th0 / th_top are read late on purpose: a lap moves them
            fns = [exit_fun, lambda tt: (th0 + twopi) - theta_at(tt),  # noqa: B023
                   lambda tt: theta_at(tt) - (th0 - twopi)]  # noqa: B023
            if early:
                fns.append(lambda tt: th_top - theta_at(tt))  # noqa: B023
            left = False
            while t < t_end:
                bp = next_breakpoint(t, sh)
                ws = shell_speed(t, sh)
                dt = hmax if abs(ws) <= 1e-12 else min(hmax, 0.02 / abs(ws))
                dt = min(dt, t_end - t)
                at_bp = bp - t <= dt
                t1 = bp if at_bp else t + dt
                st["n_steps"] += 1
                vals = [f(t1) for f in fns]
                hit = [i for i, v in enumerate(vals) if (v > 0 if i == 0 else v <= 0)]
                if hit:
                    times = []
                    for i in hit:
                        f = fns[i]
                        g = (lambda tt, f=f: -f(tt)) if i == 0 else f
                        ga = g(t)
                        if ga <= 0:
                            times.append((t, i))
                            continue
                        times.append((brentq(g, t, t1, xtol=1e-14, rtol=1e-15), i))
                    te, which = min(times)
                    # step just past the event (as the compiled engine does)
                    te = min(t1, te + 1e-14 * (1 + te))
                    t, th, om = te, theta_at(te), shell_speed(te, sh)
                    st["n_events"] += 1
                    th_min, th_max = min(th_min, th), max(th_max, th)
                    rec(t, th, om, True, sgn)
                    if which in (1, 2):
                        st["laps"] += 1
                        st["direction"] = 1.0 if which == 1 else -1.0
                        th0 += twopi * st["direction"]
                        decide(K.OUT_ROTATES, t)
                        st["outcome"] = K.OUT_ROTATES
                        if st["laps"] >= laps_target:
                            left = True
                            break
                        continue
                    if which == 3:
                        th_top += twopi
                        if not st["decided"]:
                            st["direction"] = 1.0
                        decide(K.OUT_ROTATES, t, True)
                        if stop_decided:
                            left = True
                            break
                        continue
                    tn = t_need(t, th, p, sh, fn)
                    sgn = math.copysign(1.0, tn)
                    stick = False
                    left = True
                    break
                t, th = t1, theta_at(t1)
                om = shell_speed(t - 1e-13 * (1 + t), sh) if at_bp else shell_speed(t, sh)
                th_min, th_max = min(th_min, th), max(th_max, th)
                rec(t, th, om, True, sgn)
                if at_bp:
                    ws_after = shell_speed(t, sh)
                    if abs(ws_after - om) > 1e-9 * (1 + abs(om)):
                        sgn = 1.0 if ws_after > om else -1.0
                        stick = False
                        left = True
                        break
                    om = ws_after
            if st["outcome"] == K.OUT_ROTATES and (st["laps"] >= laps_target or
                                                   (st["decided"] and stop_decided)):
                break
            if not left:
                break
            if osign == 0.0 and om != 0.0:
                osign = math.copysign(1.0, om)
            continue

        # --------------------------- slip: solve_ivp with terminal events ---------------------
        bp = next_breakpoint(t, sh)
        t_stop = min(t_end, bp)
        if skip_min:  # just restarted at a minimum: a short leg without that event
            t_stop = min(t_stop, t + min(hmax / 4, 1e-4))
        sg = sgn

        def rhs(tt, y, sg=sg):
            return (y[1], accel(tt, y[0], y[1], sg, p, sh, fn))

        events = []
        names = []
        if coulomb:
            def ev_rel(tt, y, sg=sg):
                return sg * (shell_speed(tt, sh) - y[1])
            ev_rel.terminal, ev_rel.direction = True, -1
            events.append(ev_rel)
            names.append("rel")

        if coulomb and not skip_min:
            def ev_min(tt, y, sg=sg):  # minimum of the relative velocity (double crossings)
                return -sg * (shell_accel(tt, sh) - accel(tt, y[0], y[1], sg, p, sh, fn))
            ev_min.terminal, ev_min.direction = True, -1
            events.append(ev_min)
            names.append("min")
        skip_min = False
        if osign != 0.0:
            def ev_turn(tt, y, os=osign):
                return os * y[1]
            ev_turn.terminal, ev_turn.direction = True, -1
            events.append(ev_turn)
            names.append("turn")

        def ev_up(tt, y, th0=th0):
            return th0 + twopi - y[0]
        ev_up.terminal, ev_up.direction = True, -1

        def ev_dn(tt, y, th0=th0):
            return y[0] - (th0 - twopi)
        ev_dn.terminal, ev_dn.direction = True, -1
        events += [ev_up, ev_dn]
        names += ["up", "dn"]
        if early:
            def ev_top(tt, y, top=th_top):
                return top - y[0]
            ev_top.terminal, ev_top.direction = True, -1
            events.append(ev_top)
            names.append("top")
        # a first step long enough that an event surface we restart on (relative velocity or
        # omega_E = 0, exactly zero at t) is not re-detected by rounding at t
        first = min(hmax / 4, 1e-5, max(t_stop - t, 1e-12))
        sol = solve_ivp(rhs, (t, t_stop), [th, om], method="DOP853", rtol=rtol, atol=atol,
                        max_step=hmax, events=events, first_step=first, dense_output=coulomb)
        which = next((names[i] for i, te in enumerate(sol.t_events) if te.size), None)
        if which == "min":
            te = float(sol.t[-1])
            if ev_rel(te, sol.y[:, -1]) <= 0:  # crossed zero and back inside a step
                tr = brentq(lambda tt, sol=sol: ev_rel(tt, sol.sol(tt)), float(sol.t[-2]) if
                            ev_rel(float(sol.t[-2]), sol.y[:, -2]) > 0 else t, te, xtol=1e-14)
                keep = sol.t < tr
                y_r = sol.sol(tr)
                sol.t = np.r_[sol.t[keep], tr]
                sol.y = np.c_[sol.y[:, keep], y_r]
                which = "rel"
        st["n_steps"] += int(sol.t.size - 1)
        for k in range(1, sol.t.size):
            rec(sol.t[k], sol.y[0, k], sol.y[1, k], False, sgn)
        th_min = min(th_min, float(sol.y[0].min()))
        th_max = max(th_max, float(sol.y[0].max()))
        t, th, om = float(sol.t[-1]), float(sol.y[0, -1]), float(sol.y[1, -1])
        if osign == 0.0 and om != 0.0:
            osign = math.copysign(1.0, om)
        if sol.status != 1:  # reached t_stop (a breakpoint or the end)
            if t >= t_end:
                break
            if coulomb:
                dw = shell_speed(t, sh) - om
                if dw * sgn < 0:
                    sgn = -sgn
                elif dw == 0:
                    if abs(t_need(t, th, p, sh, fn)) <= capacity(t, th, p, fn):
                        stick = True
            continue
        if which == "min":  # a minimum without a crossing: just restart from there
            skip_min = True
            continue
        st["n_events"] += 1
        if which == "rel":
            om = shell_speed(t, sh)
            tn = t_need(t, th, p, sh, fn)
            if abs(tn) <= capacity(t, th, p, fn):
                stick = True
            else:
                sgn = math.copysign(1.0, tn)
            # nudge past the crossing so the restarted event does not fire at t0
        elif which == "turn":
            n_turns += 1
            if n_turns == 1 and osign > 0:
                st["max_defl"] = th
                if early:
                    decide(K.OUT_OSCILLATES, t, True)
            if have_ext:
                st["last_amp"] = 0.5 * abs(th - ext_prev)
                if st["last_amp"] < settle_tol:
                    st["outcome"] = K.OUT_SETTLES
                    st["settled"] = 0.5 * (th + ext_prev)
                    st["stable"] = t
                    decide(K.OUT_SETTLES, t)
                    break
            ext_prev, have_ext = th, True
            osign = -osign
        elif which in ("up", "dn"):
            st["laps"] += 1
            st["direction"] = 1.0 if which == "up" else -1.0
            th0 += twopi * st["direction"]
            decide(K.OUT_ROTATES, t)
            st["outcome"] = K.OUT_ROTATES
        elif which == "top":
            th_top += twopi
            if not st["decided"]:
                st["direction"] = 1.0
            decide(K.OUT_ROTATES, t, True)
        rec(t, th, om, stick, sgn)
        if st["outcome"] == K.OUT_ROTATES and (st["laps"] >= laps_target or stop_decided):
            break
        if st["decided"] and stop_decided:
            break

    r = np.full(K.N_R, np.nan)
    r[K.R_OUTCOME] = st["outcome"]
    r[K.R_TDECIDED] = st["t_dec"]
    r[K.R_SETTLED] = st["settled"]
    r[K.R_STABLE] = st["stable"]
    r[K.R_MAXDEFL] = st["max_defl"]
    r[K.R_THMIN] = th_min - th_start
    r[K.R_THMAX] = th_max - th_start
    r[K.R_NSTEPS] = st["n_steps"]
    r[K.R_NEVENTS] = st["n_events"]
    r[K.R_DIRECTION] = st["direction"]
    r[K.R_TEND] = t
    r[K.R_LASTAMP] = st["last_amp"]
    r[K.R_NREC] = len(rows)
    r[K.R_OVERFLOW] = 0.0
    r[K.R_NSTICK] = st["n_stick"]
    r[K.R_EARLY] = st["early_flag"]
    return r, np.array(rows, dtype=float).reshape(-1, 7)
