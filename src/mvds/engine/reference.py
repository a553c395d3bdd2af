"""scipy reference integrator: the same model and the same outcome rules, integrated by
``solve_ivp`` (DOP853) with terminal events, for tests and benchmarks.

What it shares with the compiled engine: the right-hand side (:mod:`mvds.engine.model`),
the shell input and contact force, and every decision (:mod:`mvds.engine.rules`: initial
mode, turn arming, the stick test at zero relative velocity, turns and settling, laps, the
top, profile knots, when to stop, and the closed-form stick phase, which integrates nothing).
What it does not share: the integration of slip phases, which is scipy's DOP853 with its
dense-output event location, and the guard against double crossings of the relative velocity
inside a step (an event at the minimum of the relative velocity, then a root search on the
dense output). So the parity tests check the integration, not a second copy of the rules.
It is a careful reference, not a fast one.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from .._jit import njit
from ..dynamics.excitation import shell_accel, shell_speed
from . import rules
from .layout import new_ledger, new_ring, pack_result, unpack_params, unpack_settings
from .model import accel

__all__ = ["run_scipy"]

_NAMES = {"rel": rules.EV_REL, "turn": rules.EV_TURN, "up": rules.EV_UP, "dn": rules.EV_DOWN,
          "top": rules.EV_TOP}


@njit(cache=True)
def _accel_p(t, th, om, sgn, p, sh, fn):
    """:func:`mvds.engine.model.accel` on the packed vector (fast to call from Python)."""
    return accel(t, th, om, sgn, unpack_params(p), sh, fn)


@njit(cache=True)
def _record_leg(buf, ledger, ts, ths, oms, sgn, p, sh, fn):
    """Record the points of a slip leg after its start and track the range of theta."""
    led = ledger[0]
    m = unpack_params(p)
    for k in range(1, ts.size):
        rules.record_state(buf, led, ts[k], ths[k], oms[k], False, sgn, m, sh, fn)
        rules.on_step(led, ts[k], ths[k], oms[k])


class _Recorder:
    """A growing recording buffer for the shared (compiled) rules, which write rows at the
    ledger's ``nrec``."""

    def __init__(self, led, cap=4096):
        self.led = led
        self.buf = np.zeros((cap, 7))

    def room(self, n):
        need = int(self.led["nrec"]) + n
        if need > self.buf.shape[0]:
            grown = np.zeros((max(need, 2 * self.buf.shape[0]), 7))
            grown[:self.buf.shape[0]] = self.buf
            self.buf = grown
        return self.buf

    def rows(self):
        return self.buf[:int(self.led["nrec"])].copy()


def _stick(t, th, om, sgn, ledger, m, cfg, sh, fn, rec, ring):
    """The shared stick phase, rerun with a larger buffer if it wanted more rows."""
    led = ledger[0]
    saved = ledger.copy()
    saved_ring = ring.copy()
    while True:
        buf = rec.room(64)
        out = rules.stick_phase(t, th, om, sgn, led, m, cfg, sh, fn, buf, ring)
        if led["nrec"] <= buf.shape[0]:
            return out
        need = int(led["nrec"]) - int(saved[0]["nrec"])
        ledger[:] = saved
        ring[:] = saved_ring
        rec.room(need + 16)


def _event_functions(sgn, led, m, p, sh, fn, skip_min):
    """Terminal event functions of one slip leg (positive before the event)."""
    twopi = 2 * math.pi
    modes = m.modes
    th0, th_top, osign = float(led["th0"]), float(led["th_top"]), float(led["osign"])
    named = []
    if modes:
        named.append(("rel", lambda tt, y: sgn * (shell_speed(tt, sh) - y[1])))
        if not skip_min:  # minimum of the relative velocity (double crossings)
            named.append(("min", lambda tt, y: -sgn * (shell_accel(tt, sh)
                                                       - _accel_p(tt, y[0], y[1], sgn, p, sh,
                                                                  fn))))
    if osign != 0.0:
        named.append(("turn", lambda tt, y: osign * y[1]))
    named.append(("up", lambda tt, y: th0 + twopi - y[0]))
    named.append(("dn", lambda tt, y: y[0] - (th0 - twopi)))
    if led["top_rule"]:
        named.append(("top", lambda tt, y: th_top - y[0]))
    for _name, f in named:
        f.terminal, f.direction = True, -1
    return named


def _first_crossing(sol, ev_rel, t):
    """The relative velocity crossed zero and back inside the last step: the first crossing,
    by a root search on the dense output. Trims ``sol`` to it."""
    t_prev = float(sol.t[-2]) if ev_rel(float(sol.t[-2]), sol.y[:, -2]) > 0 else t
    tr = brentq(lambda tt: ev_rel(tt, sol.sol(tt)), t_prev, float(sol.t[-1]), xtol=1e-14)
    keep = sol.t < tr
    sol.t = np.r_[sol.t[keep], tr]
    sol.y = np.c_[sol.y[:, keep], sol.sol(tr)]


def _slip_leg(t, th, om, sgn, skip_min, ledger, m, p, cfg, sh, fn, rec, ring):
    """Integrate one slip leg to the first event, a knot or the end; apply the rules.
    Returns t, th, om, stick, sgn, skip_min, stop."""
    led = ledger[0]
    bp = rules.next_mark(t, sh, led)
    knot = rules.next_breakpoint(t, sh) == bp
    t_stop = min(cfg.t_end, bp)
    if skip_min or led["osign"] == 0.0:
        # a short leg: past a minimum without that event, or until the turn event is armed
        # (as the kernel arms it after its first step)
        t_stop = min(t_stop, t + min(cfg.max_step / 4, 1e-4))
    named = _event_functions(sgn, led, m, p, sh, fn, skip_min)
    # a first step long enough that an event surface we restart on (relative velocity or
    # omega_E = 0, exactly zero at t) is not re-detected by rounding at t
    if t_stop <= t:  # a leg starting on a section time (a stick phase ended on it): sample
        rules.at_section(led, ring, t, th, om, False, sgn, cfg)
        return t, th, om, False, sgn, skip_min, t >= cfg.t_end or rules.finished(led, cfg)
    first = min(cfg.max_step / 4, 1e-5, t_stop - t)
    sol = solve_ivp(lambda tt, y: (y[1], _accel_p(tt, y[0], y[1], sgn, p, sh, fn)), (t, t_stop),
                    [th, om], method="DOP853", rtol=cfg.rtol, atol=cfg.atol,
                    max_step=cfg.max_step, events=[f for _n, f in named], first_step=first,
                    dense_output=m.modes)
    which = next((named[i][0] for i, te in enumerate(sol.t_events) if te.size), None)
    if which == "min" and named[0][1](float(sol.t[-1]), sol.y[:, -1]) <= 0:
        _first_crossing(sol, named[0][1], t)
        which = "rel"
    led["n_steps"] += int(sol.t.size - 1)
    _record_leg(rec.room(sol.t.size), ledger, np.ascontiguousarray(sol.t),
                np.ascontiguousarray(sol.y[0]), np.ascontiguousarray(sol.y[1]), sgn, p, sh, fn)
    t, th, om = float(sol.t[-1]), float(sol.y[0, -1]), float(sol.y[1, -1])
    rules.arm_turn(led, om)
    if sol.status != 1:  # reached t_stop: a knot, the end, or the end of a short leg
        if t >= cfg.t_end:
            return t, th, om, False, sgn, False, True
        stick = False
        if t == bp and knot and m.modes:
            stick, sgn, _flipped = rules.on_knot(t, th, om, sgn, m, sh, fn)
        if t >= led["t_sec"]:
            rules.on_section(led, ring, t, th, om, stick, sgn, cfg)
            if rules.finished(led, cfg):
                return t, th, om, stick, sgn, False, True
        return t, th, om, stick, sgn, False, False
    if which == "min":  # a minimum without a crossing: restart from there without it
        return t, th, om, False, sgn, True, False
    om, stick, sgn, stop = rules.on_event(_NAMES[which], t, th, om, sgn, led, m, cfg, sh, fn,
                                          rec.room(1))
    rules.at_section(led, ring, t, th, om, stick, sgn, cfg)
    return t, th, om, stick, sgn, False, stop or rules.finished(led, cfg)


def run_scipy(p, s, sh, fn):
    """Reference run on the packed inputs of the compiled kernel.

    Parameters
    ----------
    p, s : ndarray
        Packed parameters and settings (:mod:`mvds.engine.layout`).
    sh, fn : ndarray
        Packed shell input and contact force.

    Returns
    -------
    r : ndarray, shape (N_R,)
        Result vector, as :func:`mvds.engine.kernel.run_kernel` returns it.
    rows : ndarray, shape (n, N_REC)
        The recorded trajectory (always recorded; see
        :data:`mvds.engine.layout.RECORD_COLUMNS`).
    """
    p = np.ascontiguousarray(p, dtype=np.float64)
    m = unpack_params(p)
    cfg = unpack_settings(s)._replace(record=True)
    ledger = new_ledger()
    led = ledger[0]
    rec = _Recorder(led)
    ring = new_ring()
    t, th, om = 0.0, float(m.theta0), float(m.omega0)
    rules.start(led, th, om)
    rules.start_steering(led, 0.0, th, om, cfg)
    stick, sgn = rules.initial_mode(th, om, m, sh, fn)
    rules.start_section(led, ring, th, om, stick, sgn, cfg)
    rules.arm_rules(led, t, th, om, m, cfg, sh, fn)
    rules.record_state(rec.room(1), led, t, th, om, stick, sgn, m, sh, fn)
    skip_min = False
    while t < cfg.t_end:
        if stick:
            t, th, om, stick, sgn, status = _stick(t, th, om, sgn, ledger, m, cfg, sh, fn, rec,
                                                  ring)
            if status == rules.STOP:
                break
            continue
        t, th, om, stick, sgn, skip_min, stop = _slip_leg(t, th, om, sgn, skip_min, ledger, m,
                                                          p, cfg, sh, fn, rec, ring)
        if stop:
            break
    return pack_result(led, t, int(led["nrec"])), rec.rows()

