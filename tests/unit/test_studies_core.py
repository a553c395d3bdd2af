"""The shared parts of the design tools: spec parsing and the vectorised evaluation."""

import math

import numpy as np
import pytest

from mvds import analytic
from mvds.parameters import Design, ParameterError, TorsionalVibration
from mvds.search import critical_deviation
from mvds.studies import Conditions, evaluate
from mvds.studies import spec as sp

TOL = math.radians(0.005)  # the search's bisection tolerance


def test_analytic_quantities_match_the_scalar_model():
    radii = np.array([0.036, 0.040, 0.044])
    e = evaluate("alpha_c", changes={"block_radius": radii})
    ref = [analytic.alpha_c(Design(block_radius=r)) for r in radii]
    np.testing.assert_allclose(e.values, ref, rtol=1e-14)
    e = evaluate("alpha_crit", changes={"block_radius": radii}, conditions=Conditions(speed=3.14))
    ref = [analytic.alpha_crit(Design(block_radius=r), 3.14) for r in radii]
    np.testing.assert_allclose(e.values, ref, rtol=1e-14)
    assert e.simulations == 0


def test_no_solution_is_nan_and_flagged():
    # r_E = 15 mm: k > sin(theta*) = 0.7254, Eq. (11) has no root
    e = evaluate("alpha_c", changes={"block_radius": [0.015, 0.040]})
    assert e.no_solution.tolist() == [True, False]


def test_simulated_equals_the_single_search():
    cond = Conditions(speed=4 * math.pi, torsional=TorsionalVibration(math.radians(720), 18.0))
    e = evaluate("critical_deviation", changes={"block_radius": [0.036, 0.044]},
                 conditions=cond)
    assert e.simulations > 0 and e.transitions.tolist() == [1, 1]
    for r, v in zip([0.036, 0.044], e.values, strict=True):
        one = critical_deviation(Design(block_radius=r), speed=4 * math.pi,
                                 torsional=cond.torsional)
        assert abs(v - one.critical_deviation) <= TOL


def test_bad_inputs_are_parameter_errors():
    with pytest.raises(ParameterError, match="quantity"):
        evaluate("alpha_x")
    with pytest.raises(ParameterError, match="block_radius"):
        evaluate("alpha_c", changes={"block_radius": [-0.01]})
    with pytest.raises(ParameterError, match="tolerance"):
        Conditions(tolerance=0.0)
    with pytest.raises(ParameterError, match="valve_radius has 2 values"):
        evaluate("alpha_c", changes={"block_radius": [0.03, 0.04, 0.05],
                                     "valve_radius": [0.01, 0.02]})


def test_spec_helpers(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('[bounds]\nr_E = ["30 mm", "46 mm"]\n[[torsional]]\namplitude = "720 deg/s"\n'
                 'frequency = "18 rad/s"\n')
    data, where = sp.load(f, {"bounds": "free variables", "torsional": "vibration"})
    name, lo, hi = sp.design_range("r_E", data["bounds"]["r_E"], where)
    assert (name, lo, hi) == ("block_radius", pytest.approx(0.030), pytest.approx(0.046))
    tors, axial = sp.vibration_cases(data, where)
    assert tors[0].amplitude == pytest.approx(4 * math.pi) and axial == []
    with pytest.raises(ParameterError, match="low must be below high"):
        sp.design_range("r_E", ["46 mm", "30 mm"], where)
    with pytest.raises(ParameterError, match="unknown design parameter"):
        sp.design_value("radius", "4 mm", where)
    with pytest.raises(ParameterError, match="needs frequency"):
        sp.vibration_cases({"torsional": [{"amplitude": "720 deg/s"}]}, where)
    with pytest.raises(ParameterError, match="unknown table"):
        sp.load(f, {"bounds": "free variables"})
    (tmp_path / "d").mkdir()
    with pytest.raises(ParameterError, match="not a regular file"):
        sp.load(tmp_path / "d", {})
