"""Budgets instead of hidden caps (issue 12): a run that cannot finish within the step or
recording budget is an error naming the budget, never an outcome."""

import math
import subprocess
import sys

import pytest

from mvds import simulation
from mvds.errors import RunError
from mvds.parameters import (
    Design,
    FrictionModel,
    Operation,
    ParameterError,
    SolverSettings,
    TorsionalVibration,
)
from mvds.search import critical_deviation

W = 4 * math.pi
TV = TorsionalVibration(math.radians(720), 18.0)


def test_stiff_damping_is_refused_before_running():
    # C_d = 1e6 N*m*s/rad: decay rate C_d / J = 6.4e7 1/s, stable explicit step ~5e-8 s,
    # 6e9 steps for 300 s -- over the budget by a factor 100
    with pytest.raises(ParameterError, match=r"stiff.*budget of 5e\+07 steps"):
        simulation.simulate(Design(damping=1e6))
    with pytest.raises(ParameterError, match="damping"):
        critical_deviation(Design(damping=1e6), W)


def test_the_stiffness_estimate_is_the_stability_limit():
    # just inside and just outside: steps = duration * (C_d / J) / 3.3 around the budget
    d = Design()
    j = math.pi / 4 * d.block_density * d.block_length * d.block_radius**4  # Eq. (15)
    duration = 10.0
    c_edge = simulation.STEP_BUDGET * 3.3 * j / duration
    simulation.kernel_inputs(d.replace(damping=0.9 * c_edge), Operation(),
                             solver=SolverSettings(duration=duration))
    with pytest.raises(ParameterError, match="stiff"):
        simulation.kernel_inputs(d.replace(damping=1.1 * c_edge), Operation(),
                                 solver=SolverSettings(duration=duration))


def test_the_paper_regularized_law_stays_allowed():
    res = simulation.simulate(Design(), Operation(deviation=math.radians(7.1), speed=12.56),
                              friction=FrictionModel(law="regularized"),
                              solver=SolverSettings(duration=5.0), record=False)
    assert res.outcome.kind in ("oscillates", "settles", "rotates")


def test_an_exhausted_step_budget_is_an_error_not_an_outcome(monkeypatch):
    monkeypatch.setattr(simulation, "STEP_BUDGET", 200)
    with pytest.raises(RunError, match="step budget of 2e\\+02 steps"):
        simulation.simulate(Design(), Operation(deviation=math.radians(6.0), speed=W),
                            torsional=TV, solver=SolverSettings(duration=20.0), record=False)
    with pytest.raises(RunError, match="step budget"):
        critical_deviation(Design(), W, torsional=TV)


def test_the_recording_budget_names_itself(monkeypatch):
    monkeypatch.setattr(simulation, "RECORD_BUDGET", 1000)
    with pytest.raises(RunError, match="budget of 1e\\+03 recorded points"):
        simulation.simulate(Design(), Operation(deviation=math.radians(6.0), speed=W),
                            torsional=TV, solver=SolverSettings(duration=20.0,
                                                                max_points=100))


def test_cli_stiff_damping_is_one_line_exit_2():
    p = subprocess.run([sys.executable, "-m", "mvds.cli", "simulate", "--set",
                        "damping=1e6 N*m*s/rad"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "stiff" in lines[0] and "Traceback" not in p.stderr
