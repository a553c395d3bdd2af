"""engine/rules.py: the outcome rules both integrators share, as contracts on the ledger."""

import math

import numpy as np
import pytest

from mvds import Design, FrictionModel
from mvds.dynamics import contact as C
from mvds.dynamics import excitation as X
from mvds.engine import rules
from mvds.engine.layout import (
    KernelParams,
    KernelSettings,
    OutcomeKind,
    new_ledger,
    new_ring,
    unpack_params,
    unpack_settings,
)

SETTLE = math.radians(0.01)


def _cfg(early=False, stop=False, laps=1.0):
    return unpack_settings(KernelSettings(10.0, 1e-10, 1e-12, 0.05, SETTLE, early, False,
                                          1000, stop, laps, 1e-4).pack())


def _ledger(th=0.0, om=0.0):
    ledger = new_ledger()
    rules.start(ledger[0], th, om)
    return ledger, ledger[0]


SEVEN_DEG = math.radians(7.0)


def _model(deviation=SEVEN_DEG):
    return unpack_params(KernelParams.from_design(Design(), deviation, FrictionModel()).pack())


def test_start_puts_the_top_at_the_next_pi():
    for th, top in ((0.0, math.pi), (3.0, math.pi), (math.pi, 3 * math.pi),
                    (-4.0, -math.pi)):
        _l, led = _ledger(th)
        assert led["th_top"] == pytest.approx(top)
        assert led["th0"] == th and led["outcome"] == OutcomeKind.OSCILLATES


def test_initial_mode_sticks_only_within_the_static_limit():
    m = _model()
    fn = C.pack_constant(452.389)
    # shell faster / slower than the block: slip in its direction
    assert rules.initial_mode(0.0, 0.0, m, X.pack_shell(1.0), fn) == (False, 1.0)
    assert rules.initial_mode(0.0, 2.0, m, X.pack_shell(1.0), fn) == (False, -1.0)
    # co-rotating: held where T_E sin(theta) <= mu_s r_f F_n, else slips back down
    cap = m.mu_static * m.friction_radius * 452.389
    th_hold = 0.5 * math.asin(cap / m.eccentric)
    assert rules.initial_mode(th_hold, 0.0, m, X.pack_shell(0.0), fn)[0]
    stick, sgn = rules.initial_mode(math.pi / 2, 0.0, m, X.pack_shell(0.0), fn)
    assert not stick and sgn == 1.0  # the torque needed (T_E) points forward


def test_turns_give_the_maximum_deflection_then_settle():
    _l, led = _ledger(om=1.0)
    cfg = _cfg(early=True)
    assert not rules.on_turn(led, 1.0, 2.0, cfg)  # first forward turn
    assert led["max_defl"] == 2.0 and led["decided"] and led["early_flag"] == 1.0
    assert led["osign"] == -1.0
    assert not rules.on_turn(led, 2.0, 0.4, cfg)  # half swing 0.8 rad: not settled
    assert led["last_amp"] == pytest.approx(0.8)
    assert rules.on_turn(led, 3.0, 0.4 + 1.5 * SETTLE, cfg)  # half swing below tolerance
    assert led["outcome"] == OutcomeKind.SETTLES
    assert led["settled"] == pytest.approx(0.4 + 0.75 * SETTLE)
    assert led["stable"] == 3.0 and led["t_decided"] == 1.0  # decided at the first turn


def test_laps_and_tops_decide_rotation_once():
    _l, led = _ledger()
    cfg = _cfg(laps=2.0)
    rules.on_top(led, 0.5)
    assert led["outcome"] == OutcomeKind.ROTATES and led["t_decided"] == 0.5
    assert led["th_top"] == pytest.approx(3 * math.pi)
    rules.on_lap(led, 1.0, 2 * math.pi)
    assert led["laps"] == 1 and led["direction"] == 1.0 and led["t_decided"] == 0.5
    assert led["th0"] == pytest.approx(2 * math.pi)
    assert not rules.finished(led, cfg)
    rules.on_lap(led, 2.0, 0.0)  # back below the moved reference: a backward lap
    assert led["direction"] == -1.0 and rules.finished(led, cfg)


def test_finished_when_decided_only_if_asked():
    _l, led = _ledger(om=1.0)
    rules.on_turn(led, 1.0, 2.0, _cfg(early=True))
    assert not rules.finished(led, _cfg(early=True, stop=False))
    assert rules.finished(led, _cfg(early=True, stop=True))


def test_shell_at_rest_for_good_only_after_the_last_knot():
    stop = X.pack_shell(0.0, (), [0.0, 2.0, 4.0], [12.56, 12.56, 0.0])
    assert rules.shell_at_rest_for_good(5.0, 0.0, stop)
    assert not rules.shell_at_rest_for_good(3.0, 0.0, stop)  # still ramping down
    assert not rules.shell_at_rest_for_good(5.0, 0.0, X.pack_shell(1.0))
    restart = X.pack_shell(0.0, (), [0.0, 2.0, 4.0, 6.0], [1.0, 0.0, 0.0, 1.0])
    assert not rules.shell_at_rest_for_good(3.0, 0.0, restart)  # it starts again at 4 s


def test_knot_reversing_the_relative_speed_flips_the_slip():
    m = _model()
    fn = C.pack_constant(452.389)
    step = X.pack_shell(0.0, (), [1.0, 1.0], [3.0, 0.5])  # 3 -> 0.5 rad/s at t = 1 s
    assert rules.on_knot(1.0, 0.2, 1.0, 1.0, m, step, fn) == (False, -1.0, True)
    assert rules.on_knot(1.0, 0.2, 0.1, 1.0, m, step, fn) == (False, 1.0, False)


def test_stick_phase_of_a_stopped_shell_settles_the_block():
    """Shell and block at rest for good, theta held: the stick phase ends the run."""
    m = _model()
    fn = C.pack_constant(452.389)
    sh = X.pack_shell(0.0)
    _ledger_array, led = _ledger(0.2)
    cfg = _cfg()
    out = rules.stick_phase(0.0, 0.2, 0.0, 1.0, led, m, cfg, sh, fn, np.zeros((0, 7)),
                            new_ring())
    assert out[-1] == rules.STOP
    assert led["outcome"] == OutcomeKind.SETTLES and led["settled"] == pytest.approx(0.2)
    assert led["n_stick"] == 1


# ------------------------------------------------- a lap decides; no settling while it varies


def _run(profile, deviation_deg, method, duration, settle_deg=0.01):
    import mvds

    return mvds.simulate(Design(), mvds.Operation(deviation=math.radians(deviation_deg),
                                                  speed=0.0),
                         profile=profile, record=False, method=method,
                         solver=mvds.SolverSettings(duration=duration,
                                                    settle_tolerance=math.radians(settle_deg)))


@pytest.mark.parametrize("method", ["compiled", "scipy"])
def test_a_lap_decides_for_good_though_the_shell_then_stops(method):
    """The shell turns at 120 r/min, the block laps (3 deg is below the critical 6.97 deg),
    then the shell stops for good and holds it: the run rotated (before, the stop's
    'settles' overwrote the lap)."""
    import mvds

    W = 4 * math.pi
    prof = mvds.SpeedProfile(np.array([0.0, 0.5, 12.0, 12.5]), np.array([0.0, W, W, 0.0]))
    res = _run(prof, 3.0, method, 30.0)
    assert res.outcome.kind == "rotates"
    assert res.outcome.theta_range[1] >= 2 * math.pi


@pytest.mark.parametrize("method", ["compiled", pytest.param("scipy", marks=pytest.mark.slow)])
def test_no_settling_while_the_shell_speed_still_changes(method):
    """With a coarse settle tolerance (2 deg) the block at 20 deg and 120 r/min settles at
    64 s; a profile that changes the speed by 1 % at 70 s postpones the rule to its last
    knot (a calm before the input's end is no settled state)."""
    import mvds

    W = 4 * math.pi
    flat = mvds.SpeedProfile(np.array([0.0, 1.0]), np.array([W, W]))
    late = mvds.SpeedProfile(np.array([0.0, 69.9, 70.0]), np.array([W, W, 1.01 * W]))
    a, b = _run(flat, 20.0, method, 120.0, 2.0), _run(late, 20.0, method, 120.0, 2.0)
    assert a.outcome.kind == b.outcome.kind == "settles"
    assert a.outcome.stable_time < 69.9 <= 70.0 <= b.outcome.stable_time
