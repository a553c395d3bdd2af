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
