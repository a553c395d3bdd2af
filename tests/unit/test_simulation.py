"""simulation.py: the public API around the engine (profiles, exports, batches, errors)."""

import math

import numpy as np
import pytest

import mvds
from mvds import Design
from mvds.parameters import (
    FrictionModel,
    Operation,
    ParameterError,
    SolverSettings,
)
from mvds.simulation import SpeedProfile, simulate, simulate_many


def op(deg, speed=12.56):
    return Operation(deviation=math.radians(deg), speed=speed)


def test_start_up_ramp_keeps_the_low_speed_advantage():
    """A slow start (below omega_c) then a ramp to 120 r/min: at a deviation between
    alpha_c' (30 r/min) and alpha_c the block settles during the slow phase and stays."""
    d = Design(valve_static_friction=0.08, damping=2e-4)
    a = 6.9  # rotates if started directly at 120 r/min (alpha_c = 7.04 deg)
    direct = simulate(d, op(a, 12.56), solver=SolverSettings(stop_when_decided=True)).outcome
    assert direct.rotates
    assert math.degrees(mvds.alpha_crit(d, 3.14)) < a  # but not at 30 r/min
    prof = SpeedProfile(np.array([0.0, 20.0, 30.0]), np.array([3.14, 3.14, 12.56]))
    staged = simulate(d, op(a, 0.0), profile=prof, solver=SolverSettings(duration=60.0))
    assert not staged.outcome.rotates
    assert staged.outcome.theta_range[1] < math.pi - mvds.theta_c(d, math.radians(a))
    tr = staged.trajectory
    assert tr.omega_shell[-1] == pytest.approx(12.56)


def test_trajectory_exports_and_metadata():
    res = simulate(solver=SolverSettings(stop_when_decided=True))
    ds = res.trajectory.to_xarray()
    assert ds.theta.attrs["units"] == "rad" and ds.t.attrs["units"] == "s"
    df = res.trajectory.to_dataframe()
    assert list(df.columns)[:3] == ["theta", "omega", "omega_shell"]
    d = res.to_dict()
    assert d["inputs"]["friction"]["law"] == "coulomb"
    assert d["outcome"] in ("rotates", "settles", "oscillates")


def test_simulate_many_matches_single_runs():
    d = Design()
    devs = np.radians([6.8, 6.95, 7.1, 7.3])
    batch = simulate_many(d, devs, 12.56)
    for a, code in zip(devs, batch["outcome"], strict=True):
        single = simulate(d, Operation(deviation=a, speed=12.56),
                          solver=SolverSettings(stop_when_decided=True), record=False).outcome
        assert (code == 1) == single.rotates


def test_bad_inputs_are_clear_errors():
    with pytest.raises(ParameterError, match="law"):
        FrictionModel(law="viscous")
    with pytest.raises(ParameterError, match="v_d > v_s"):
        FrictionModel(stiction_velocity=3e-5, dynamic_velocity=2e-5)
    with pytest.raises(ParameterError, match="method"):
        simulate(method="euler")
    with pytest.raises(ParameterError, match="initial_angle"):
        simulate(initial_angle=math.nan)
    with pytest.raises(ParameterError, match="scalar design"):
        simulate(mvds.table1_sample(2))
