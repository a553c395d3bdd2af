"""The compiled kernel against the scipy reference (engine/reference.py).

Both run the same outcome rules (engine/rules.py) and differ only in how slip phases are
integrated (Dormand-Prince 5(4) with Illinois event location, against scipy's DOP853 with
dense-output events), so agreement here checks the integration. Reference values that do not
come from either integrator are computed in closed form.
"""

import math
import warnings

import numpy as np
import pytest
from scipy.optimize import brentq

from mvds import Design
from mvds.engine import kernel, rules
from mvds.engine.layout import new_ledger, new_ring, unpack_params, unpack_settings
from mvds.parameters import (
    AxialVibration,
    Operation,
    RangeWarning,
    SolverSettings,
    TorsionalVibration,
)
from mvds.simulation import SpeedProfile, kernel_inputs, simulate


def op(deg, speed=12.56):
    return Operation(deviation=math.radians(deg), speed=speed)


def both(**kw):
    """Outcome and trajectory of the compiled kernel and of the scipy reference."""
    return (simulate(**kw), simulate(method="scipy", **kw))


CASES = {
    "constant": dict(operation=op(7.1)),
    "low_speed": dict(operation=op(6.9, 3.14)),
    "torsional": dict(operation=op(6.5, 4 * math.pi),
                      torsional=TorsionalVibration(4 * math.pi, 18.0, 0.0)),
    "axial": dict(operation=op(7.05), axial=AxialVibration(0.010, 100.0, 0.0)),
    "coupled": dict(operation=op(6.5, 4 * math.pi),
                    torsional=TorsionalVibration(4 * math.pi, 18.0, 0.0),
                    axial=AxialVibration(0.008, 80.0, 0.0)),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_compiled_and_scipy_agree(case):
    kw = dict(CASES[case])
    solver = SolverSettings(duration=8.0)
    a = simulate(solver=solver, **kw).outcome
    b = simulate(solver=solver, method="scipy", **kw).outcome
    assert a.kind == b.kind
    assert a.max_deflection == pytest.approx(b.max_deflection, abs=1e-7)
    assert a.theta_range[0] == pytest.approx(b.theta_range[0], abs=1e-6)
    assert a.theta_range[1] == pytest.approx(b.theta_range[1], abs=1e-6)
    assert a.n_stick_phases == b.n_stick_phases


def test_speed_profile_start_up_agrees():
    """A start-up: 30 r/min for 20 s, then a ramp to 120 r/min (profile knots, stick phases
    broken by the ramp)."""
    prof = SpeedProfile(np.array([0.0, 20.0, 30.0]), np.array([3.14, 3.14, 12.56]))
    a, b = both(design=Design(valve_static_friction=0.08, damping=2e-4), operation=op(6.9, 0.0),
                profile=prof, solver=SolverSettings(duration=40.0))
    assert a.outcome.kind == b.outcome.kind
    assert a.outcome.max_deflection == pytest.approx(b.outcome.max_deflection, abs=1e-7)
    assert a.outcome.theta_range[1] == pytest.approx(b.outcome.theta_range[1], abs=1e-6)
    assert a.outcome.n_stick_phases == b.outcome.n_stick_phases
    # both follow the profile: the shell speed at the end is the ramp's last value
    assert a.trajectory.omega_shell[-1] == pytest.approx(12.56)
    assert b.trajectory.omega_shell[-1] == pytest.approx(12.56)


def test_shell_that_stops_settles_in_both():
    """The shell runs at 120 r/min, ramps to rest (2-4 s) and stays there: the block ends
    held by static friction. Both integrators settle it (the "shell at rest for good" rule)
    at the same angle, and that angle is one static friction can hold against Eq. (1)."""
    d = Design()
    prof = SpeedProfile(np.array([0.0, 2.0, 4.0]), np.array([12.56, 12.56, 0.0]))
    a, b = both(design=d, operation=op(7.5, 0.0), profile=prof,
                solver=SolverSettings(duration=60.0))
    assert a.outcome.kind == b.outcome.kind == "settles"
    assert a.outcome.settled_angle == pytest.approx(b.outcome.settled_angle,
                                                    abs=math.radians(1e-6))
    assert a.outcome.n_stick_phases == b.outcome.n_stick_phases
    # held: |T_E sin theta| <= mu_s r_f F_n (Eqs. 1, 2 with mu_s)
    te = (2 / 3 * d.block_density * d.gravity * d.block_length * d.block_radius**3
          * math.sin(math.radians(7.5)))
    cap = d.valve_static_friction * (2 / 3 * d.valve_radius) * (
        d.valve_pressure * math.pi * d.valve_radius**2)
    for o in (a.outcome, b.outcome):
        assert abs(te * math.sin(o.settled_angle)) <= cap
        assert 4.0 <= o.stable_time < 60.0


# --- a crafted double crossing of the relative velocity inside one step ------------------
#: No eccentric moment (vertical well), no damping, tiny friction: in slip the block's speed
#: is linear in time, omega_E = omega_0 + a t with a = mu_d r_f F_n / J (Eq. 2), and the shell
#: speed omega_T = w0 - A cos(B t + C) (Eq. 33) dips below it for about 4 ms around t_m.
W0, A, B, T_MIN = 5.0, 1.0, 2.0, 0.5
C = 2 * math.pi - B * T_MIN  # the shell speed is lowest at t = T_MIN
EPS = 1e-5  # how far the dip goes below the block's speed, rad/s


def _crafted():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RangeWarning)
        d = Design(valve_friction=1e-4, valve_static_friction=1e-4, damping=0.0)
    J = math.pi / 4 * d.block_density * d.block_length * d.block_radius**4  # Eq. (15)
    tp = d.valve_friction * (2 / 3 * d.valve_radius) * d.valve_pressure * math.pi \
        * d.valve_radius**2
    acc = tp / J
    om0 = W0 - A + EPS - acc * T_MIN

    def rel(t):
        return W0 - A * math.cos(B * t + C) - (om0 + acc * t)

    t_first = brentq(rel, 0.0, T_MIN, xtol=1e-15)
    return d, om0, acc, rel, t_first


def test_double_crossing_is_found_inside_one_step():
    """A step over the whole dip has positive relative velocity at both ends; the event at
    the minimum of the relative velocity finds the first crossing anyway."""
    d, om0, acc, rel, t_first = _crafted()
    t0, h = T_MIN - 0.02, 0.04
    assert rel(t0) > 0 and rel(t0 + h) > 0 and rel(T_MIN) < 0  # invisible at the ends
    p, s, sh, fn, _ = kernel_inputs(d, Operation(deviation=0.0, speed=W0),
                                    TorsionalVibration(A, B, C), record=False,
                                    initial_speed=om0)
    m, cfg = unpack_params(p), unpack_settings(s)
    ledger = new_ledger()
    led = ledger[0]
    om_t0 = om0 + acc * t0  # omega_E(t0): linear in t in this slip phase
    rules.start(led, 0.0, om_t0)
    k1 = kernel.accel(t0, 0.0, om_t0, 1.0, m, sh, fn)
    out = kernel.slip_step(t0, 0.0, om_t0, k1, h, 0.0, False, 1.0, led, m,
                           cfg._replace(max_step=1.0), sh, fn, np.zeros((0, 7)), new_ring())
    t_event, stick = out[0], out[7]
    assert t_event == pytest.approx(t_first, abs=1e-9)
    assert stick  # the torque needed there is within the static limit
    assert led["n_events"] == 1


def test_double_crossing_agrees_with_scipy():
    d, om0, _acc, _rel, t_first = _crafted()
    kw = dict(design=d, operation=Operation(deviation=0.0, speed=W0),
              torsional=TorsionalVibration(A, B, C), initial_speed=om0,
              solver=SolverSettings(duration=0.6, max_step=0.05))
    for res in both(**kw):
        tr = res.trajectory
        first_stick = tr.t[np.argmax(tr.stick)]
        assert tr.stick.any()
        assert first_stick == pytest.approx(t_first, abs=1e-8)


def test_a_shell_that_reverses_inside_a_stick_phase_turns_the_block_there():
    """The shell (23.96 rad/s of torsion on 22.32 rad/s) turns backwards while the block is
    stuck to it: theta peaks inside the stick phase, where omega_shell = 0. Both integrators
    take that turning point (the first forward turn, the maximum deflection) from the shared
    stick phase; it is the first maximum of the recorded trajectory, exactly. (Before, the
    kernel took the stick exit, 2.2838 rad, and the reference a later turn, 2.1831 rad.)"""
    d = Design(block_density=10023.27087391917, block_length=1.0014309387424687,
               block_radius=0.025149819392341198, valve_radius=0.01624532384856759,
               valve_pressure=1456206.6733476082, valve_friction=0.0540820068279977,
               valve_static_friction=0.0540820068279977, damping=0.0)
    op = Operation(deviation=1.0608277391713756, speed=22.32280118148027)
    tv = TorsionalVibration(23.96172382720715, 1.913958783508087, 4.974480562096404)
    solver = SolverSettings(duration=10.0)
    ker = simulate(d, op, torsional=tv, solver=solver)
    ref = simulate(d, op, torsional=tv, solver=solver, method="scipy", record=False)
    tr = ker.trajectory
    k = int(np.flatnonzero(np.diff(tr.theta) < -1e-9)[0])  # the first maximum recorded
    assert tr.stick[k] and abs(tr.omega_shell[k]) < 1e-9
    assert ker.outcome.max_deflection == tr.theta[k]
    assert ref.outcome.max_deflection == pytest.approx(ker.outcome.max_deflection, abs=1e-7)
    assert ref.outcome.kind == ker.outcome.kind
