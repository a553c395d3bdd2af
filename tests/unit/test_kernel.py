"""The compiled engine against physics: conservation laws, first integrals, closed forms,
the two friction laws, convergence."""

import math

import numpy as np
import pytest

import mvds
from mvds import Design, analytic
from mvds.parameters import (
    FrictionModel,
    Operation,
    SolverSettings,
)
from mvds.simulation import simulate

#: Energy drift allowed over 100 swings without friction or damping (issue 3: 1e-8).
ENERGY_RTOL = 1e-8
#: Tight solver for conservation checks.
TIGHT = dict(rtol=1e-12, atol=1e-14)


def op(deg, speed=12.56):
    return Operation(deviation=math.radians(deg), speed=speed)


def test_energy_is_conserved_without_friction_and_damping():
    with pytest.warns(mvds.RangeWarning):  # mu_p = 0 is outside Table 1
        d = Design(valve_friction=0.0, valve_static_friction=0.0, damping=0.0)
    res = simulate(d, op(8.0), initial_angle=math.radians(60),
                   solver=SolverSettings(duration=150.0, **TIGHT))
    tr = res.trajectory
    swings = np.count_nonzero(np.diff(np.sign(tr.omega)) != 0)
    assert swings >= 100
    e0 = tr.energy[0]
    assert np.max(np.abs(tr.energy - e0)) / e0 < ENERGY_RTOL
    assert res.outcome.kind == "oscillates"


def test_dynamic_friction_stays_on_the_first_integral_of_eq28():
    d = Design(damping=0.0)
    a = math.radians(8.0)
    res = simulate(d, op(8.0, speed=50.0), solver=SolverSettings(duration=20.0, **TIGHT))
    tr = res.trajectory
    A = analytic.friction_rate(d)
    B = analytic.gravity_rate(d, a)
    resid = 0.5 * tr.omega**2 - (A * tr.theta + B * np.cos(tr.theta) - B)
    assert np.all(tr.omega < 50.0)  # always slipping forward
    assert np.max(np.abs(resid)) / (A * math.pi) < 1e-9
    assert res.outcome.max_deflection == pytest.approx(mvds.max_deflection(d, a), abs=1e-9)


def test_settled_angle_is_the_lower_critical_deflection_angle():
    d = Design(damping=0.02)  # settles within seconds
    for deg in (7.5, 9.0):
        res = simulate(d, op(deg), solver=SolverSettings(duration=120.0))
        o = res.outcome
        assert o.kind == "settles"
        assert o.settled_angle == pytest.approx(mvds.theta_c(d, math.radians(deg)),
                                                abs=SolverSettings().settle_tolerance)
        assert 0 < o.stable_time < 120.0


@pytest.mark.parametrize(("speed", "stiction"), [(12.56, False), (3.14, False), (3.14, True)])
def test_ideal_platform_flips_at_the_analytic_critical_angle(speed, stiction):
    """No damping: the simulated threshold is the kinetic-energy theorem's (Eqs. 11, 21)."""
    d = Design(damping=0.0) if stiction else Design(damping=0.0, valve_static_friction=0.08)
    ac = mvds.alpha_crit(d, speed, stiction=stiction)
    delta = math.radians(1e-4)
    fast = SolverSettings(stop_when_decided=True)
    below = simulate(d, Operation(deviation=ac - delta, speed=speed), solver=fast).outcome
    above = simulate(d, Operation(deviation=ac + delta, speed=speed), solver=fast).outcome
    assert below.rotates and not above.rotates


def test_regularized_and_coulomb_agree_for_table2():
    d = Design()
    for speed, deg in ((12.56, 6.90), (12.56, 7.10), (3.14, 6.70), (3.14, 6.90)):
        outs = [simulate(d, op(deg, speed), friction=FrictionModel(law=law),
                         solver=SolverSettings(stop_when_decided=True)).outcome
                for law in ("coulomb", "regularized")]
        assert outs[0].rotates == outs[1].rotates, (speed, deg)
    # settled angle at 120 r/min
    settled = [simulate(Design(damping=0.02), op(8.0), friction=FrictionModel(law=law),
                        solver=SolverSettings(duration=60.0)).outcome.settled_angle
               for law in ("coulomb", "regularized")]
    assert settled[0] == pytest.approx(settled[1], abs=1e-6)


def test_results_converge_as_tolerances_tighten():
    d = Design()
    vals = []
    for rtol in (1e-6, 1e-8, 1e-10, 1e-12):
        o = simulate(d, op(7.1), solver=SolverSettings(rtol=rtol, atol=rtol * 1e-2,
                                                       stop_when_decided=True)).outcome
        vals.append(o.max_deflection)
    errs = np.abs(np.array(vals[:-1]) - vals[-1])
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 1e-8


# --------------------------------------------------------------- event location (issue 11)


def _slip_case(theta=0.3, omega=2.0):
    """A Table 2 block in forward slip at 120 r/min: packed parameters, shell and contact."""
    from mvds.dynamics import contact, excitation
    from mvds.engine.layout import KernelParams

    d = Design()
    p = KernelParams.from_design(d, math.radians(20.0), FrictionModel()).pack()
    sh = excitation.pack_shell(4 * math.pi, [])
    fn = contact.pack_constant(analytic.valve_contact_force(d))
    return p, sh, fn, theta, omega


def _accepted_step(K, th, om, k1, m, sh, fn, rtol=1e-10, atol=1e-12):
    """The longest step (halving from 0.1 s) the kernel's error control would accept."""
    h = 0.1
    while True:
        th1, om1, e_th, e_om, k7, st = K._dp_full(0.0, th, om, h, k1, 1.0, m, sh, fn)
        sc_th = atol + rtol * max(abs(th), abs(th1))
        sc_om = atol + rtol * max(abs(om), abs(om1))
        if math.sqrt(0.5 * ((e_th / sc_th) ** 2 + (e_om / sc_om) ** 2)) <= 1.0:
            return h, th1, om1, k7, st, sc_th, sc_om
        h *= 0.5


def test_the_dense_output_matches_real_steps_inside_the_step():
    """The quartic interpolant (Dormand-Prince dense output) against independent
    Dormand-Prince steps of length x h from the same start, on a step the error control
    accepts: equal at x = 1 (to rounding), within 10 step tolerances inside."""
    from mvds.engine import kernel as K
    from mvds.engine.layout import unpack_params
    from mvds.engine.model import accel

    p, sh, fn, th, om = _slip_case()
    m = unpack_params(p)
    k1 = accel(0.0, th, om, 1.0, m, sh, fn)
    h, th1, om1, _k7, st, sc_th, sc_om = _accepted_step(K, th, om, k1, m, sh, fn)
    assert K._dense(1.0, th, om, h, k1, st) == pytest.approx((th1, om1), rel=1e-14)
    for x in (0.1, 0.37, 0.5, 0.83):
        thx, omx, *_ = K._dp_step(0.0, th, om, x * h, k1, 1.0, m, sh, fn)
        dth, dom = K._dense(x, th, om, h, k1, st)
        assert abs(dth - thx) < 10 * sc_th and abs(dom - omx) < 10 * sc_om


@pytest.mark.parametrize("seed", range(4))
def test_newton_event_location_agrees_with_illinois_from_the_whole_step(seed):
    """The block turning (omega_E = 0) inside an accepted step: the interpolant-seeded
    Newton polish and Illinois iterations from the whole step (two methods) find the same
    time, to the 1e-13 s tolerance, with g <= 0 at the returned state."""
    from mvds.engine import kernel as K
    from mvds.engine import rules
    from mvds.engine.layout import new_ledger, unpack_params
    from mvds.engine.model import accel

    rng = np.random.default_rng(seed)
    p, sh, fn, th, _om = _slip_case(theta=rng.uniform(1.0, 2.0))
    m = unpack_params(p)
    k1 = accel(0.0, th, 0.0, 1.0, m, sh, fn)
    assert k1 < 0.0  # the eccentric torque beats the friction: a forward swing turns
    h, *_ = _accepted_step(K, th, 1.0, k1, m, sh, fn)
    om = -k1 * rng.uniform(0.2, 0.8) * h  # turns inside a step of about that length
    k1 = accel(0.0, th, om, 1.0, m, sh, fn)
    h, th1, om1, k7, st, _s1, _s2 = _accepted_step(K, th, om, k1, m, sh, fn)
    while om1 > 0.0:  # lengthen to a step with the turn inside
        h *= 1.2
        th1, om1, _e1, _e2, k7, st = K._dp_full(0.0, th, om, h, k1, 1.0, m, sh, fn)
    ledger = new_ledger()
    ledger["osign"] = 1.0
    ledger["th0"] = th
    ledger["th_top"] = math.pi
    led = ledger[0]
    fb = K._event_value(rules.EV_TURN, h, th1, om1, k7, 1.0, led, m, sh)
    x = K._dense_root(rules.EV_TURN, 0.0, th, om, k1, h, st, om, 1.0, fb, 1.0, led, m, sh,
                      fn)
    end = (th1, om1, k7)
    b_newton, _th, om_n, _k = K._polish(rules.EV_TURN, 0.0, th, om, k1, x * h, om, h, fb,
                                        end, 1.0, led, m, sh, fn)
    b_ill, _th2, om_i, _k2 = K._locate(rules.EV_TURN, 0.0, th, om, k1, 0.0, om, h, fb, end,
                                       1.0, led, m, sh, fn)
    assert om_n <= 0.0 and om_i <= 0.0
    assert abs(b_newton - b_ill) <= 2e-13
    assert 0.0 < b_ill < h
