"""Steering metrics from the recorded trajectory (issue 10 item 4)."""

import math

import numpy as np
import pytest

from mvds.parameters import Design, Operation
from mvds.results import Trajectory
from mvds.simulation import simulate


def _traj(t, theta):
    z = np.zeros_like(t)
    return Trajectory(t=t, theta=theta, omega=z, omega_shell=z, contact_force=z,
                      friction_torque=z, stick=z.astype(bool), energy=z)


def test_band_times_of_an_exponential_decay_match_the_closed_form():
    # theta = ref + A exp(-t / tau): enters (and stays in) the band at tau ln(A / band)
    ref, amp, tau, band = 0.7, 0.5, 3.0, math.radians(1.0)
    t = np.linspace(0.0, 30.0, 30001)
    first, stays = _traj(t, ref + amp * np.exp(-t / tau)).band_times(ref, band)
    exact = tau * math.log(amp / band)
    # linear interpolation on a 1 ms grid: error ~ (dt)^2 * curvature, far below 1e-5 s
    assert first == pytest.approx(exact, abs=1e-5)
    assert stays == pytest.approx(exact, abs=1e-5)


def test_band_times_of_a_damped_oscillation_by_brute_force():
    ref, band = 0.3, 0.05
    t = np.linspace(0.0, 20.0, 200001)
    theta = ref + 0.4 * np.exp(-t / 4.0) * np.cos(2 * math.pi * t / 1.5)
    first, stays = _traj(t, theta).band_times(ref, band)
    inside = np.abs(theta - ref) <= band
    # brute force on the 0.1 ms samples
    assert first == pytest.approx(t[np.argmax(inside)], abs=2e-4)
    assert stays == pytest.approx(t[np.flatnonzero(~inside)[-1] + 1], abs=2e-4)
    assert first < stays


def test_band_times_undefined_cases():
    t = np.linspace(0.0, 1.0, 11)
    assert all(math.isnan(v) for v in _traj(t, np.ones_like(t)).band_times(0.0, 0.1))
    first, stays = _traj(t, np.r_[np.zeros(5), np.ones(6)]).band_times(0.0, 0.1)
    assert first == 0.0 and math.isnan(stays)  # inside at first, outside at the end
    with pytest.raises(ValueError, match="band"):
        _traj(t, t).band_times(0.0, 0.0)


def test_simulated_block_stays_in_band_of_eq5_angle():
    d = Design(damping=0.02)  # 20 N*mm*s/rad: settles within a minute
    res = simulate(d, Operation(deviation=math.radians(8.0), speed=4 * math.pi))
    assert res.outcome.kind == "settles"
    st = res.steering(math.radians(1.0))
    assert st["reference"] == "settled angle"
    tr = res.trajectory
    after = tr.t > st["stays_within_band_s"] + 1e-9
    assert np.all(np.abs(tr.theta[after] - res.outcome.settled_angle) <= math.radians(1.0))
    assert 0 < st["first_within_band_s"] <= st["stays_within_band_s"] < res.outcome.stable_time
    # a tighter band is reached later
    assert res.steering(math.radians(0.1))["stays_within_band_s"] > st["stays_within_band_s"]


def test_rotating_block_has_no_steering_reference():
    res = simulate(Design(), Operation(deviation=math.radians(6.0), speed=4 * math.pi))
    assert res.outcome.rotates
    assert res.steering()["reference"] is None
