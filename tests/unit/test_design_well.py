"""Well-level requirements in ``mvds design`` (issue 21 item 4): max_inclination and
max_lateral_drift with a [well] table; the search's bound on the critical angle, and the well
check on the best design against the well drilled directly (mvds.well)."""

import copy
import math
import pathlib

import numpy as np
import pytest

from mvds import Drive
from mvds.errors import ParameterError
from mvds.studies import design as D
from mvds.well import WellPlan, drill, steering_curve

EXAMPLE = pathlib.Path(__file__).resolve().parents[2] / "examples" / "design_well.toml"
BASE = {
    "requirement": {"max_inclination": "4 deg", "max_lateral_drift": "150 m",
                    "speeds": ["120 rpm"]},
    "well": {"formation_tendency": "1 deg/30 m", "tool_build": "3 deg/30 m",
             "depth": "3000 m", "curve_top": "8 deg", "curve_step": "0.5 deg"},
    "uncertain": {"valve_friction": [0.06, 0.10]},
    "bounds": {"block_radius": ["30 mm", "46 mm"], "valve_pressure": ["0.5 MPa", "1.5 MPa"]},
    "fixed": {"valve_static_friction": 0.12},
    "search": {"population": 2, "generations": 1, "uncertain_points": 2,
               "tolerance": "0.05 deg"},
}


def _spec(**changes):
    data = copy.deepcopy(BASE)
    for table, tab in changes.items():
        if tab is None:
            data.pop(table, None)
        else:
            data[table] = tab
    return D.DesignSpec.from_mapping(data)


def test_the_search_bound_is_the_tightest_well_bound():
    sp = _spec()
    drift_bound = math.asin(150.0 / 3000.0)
    assert sp.max_critical_deviation == pytest.approx(drift_bound)
    assert sp.critical_requirement is None
    assert sp.well_requirements["max_inclination"] == pytest.approx(math.radians(4.0))
    sp = _spec(requirement={"max_critical_deviation": "2 deg", "max_inclination": "4 deg"})
    assert sp.max_critical_deviation == pytest.approx(math.radians(2.0))
    sp = _spec(requirement={"max_inclination": "2.5 deg"}, well={
        **BASE["well"], "kickoff_depth": "1000 m"})
    assert sp.max_critical_deviation == pytest.approx(math.radians(2.5))
    assert sp.well.kickoff_depth == 1000.0
    assert sp.curve == (pytest.approx(math.radians(8.0)), pytest.approx(math.radians(0.5)))


@pytest.mark.parametrize(("changes", "match"), [
    ({"well": None}, r"needs a \[well\] table"),
    ({"requirement": {"speeds": ["120 rpm"]}, "well": None}, "needs max_critical_deviation"),
    ({"requirement": {"speeds": ["120 rpm"]}}, "a well needs a requirement"),
    ({"requirement": {"max_inclination": "0 deg"}}, "max_inclination"),
    ({"requirement": {"max_lateral_drift": "-3 m"}}, "max_lateral_drift"),
    ({"requirement": {"max_lateral_drift": "3 deg"}}, "max_lateral_drift"),
    ({"well": {"tool_build": "3 deg/30 m"}}, "needs formation_tendency"),
    ({"well": {**BASE["well"], "tool_build": "2 Hz"}}, "tool_build"),
    ({"well": {**BASE["well"], "bogus": 1}}, "unknown key"),
    ({"well": {**BASE["well"], "curve_step": "9 deg"}}, "curve_step"),
    ({"well": {**BASE["well"], "depth": "0 m"}}, "depth"),
    ({"requirement": {"max_critical_deviation": "3 deg"}}, "a well needs a requirement"),
])
def test_bad_well_specs_are_one_line(changes, match):
    with pytest.raises(ParameterError, match=match) as exc:
        _spec(**changes)
    assert "\n" not in str(exc.value)


def test_well_check_is_the_well_of_the_best_design():
    res = D.solve(_spec())
    w = res.best["well"]
    assert len(w["cases"]) == 1 and len(res.wells) == 1
    grid = np.linspace(0.0, math.radians(8.0), 17)
    c = steering_curve(res.best_design, Drive.of(4 * math.pi), grid)
    ref = drill(c, WellPlan(math.radians(1) / 30, math.radians(3) / 30, depth=3000.0)).summary()
    row = w["cases"][0]
    assert row["max_inclination_deg"] == pytest.approx(ref["max_inclination_deg"], rel=1e-12)
    assert row["lateral_drift_m"] == pytest.approx(ref["lateral_drift_m"], rel=1e-12)
    assert row["max_lateral_drift_m"] == pytest.approx(ref["max_lateral_drift_m"], rel=1e-12)
    # the well parks at the worst critical angle the search kept below its bound
    assert row["equilibrium_inclination_deg"] == pytest.approx(
        math.degrees(res.best["worst_critical_deviation"]), abs=0.02)
    req = {r["name"]: r for r in w["requirements"]}
    assert req["max_lateral_drift"]["value"] == pytest.approx(ref["max_lateral_drift_m"])
    assert req["max_lateral_drift"]["met"] == (ref["max_lateral_drift_m"] <= 150.0)
    assert res.meets_spec == (res.best["worst_critical_deviation"]
                              <= res.spec.max_critical_deviation and w["met"])
    s = res.summary()
    assert s["best"]["well"]["worst_case"] == "no vibration at 120 r/min"
    assert s["requirement"]["max_lateral_drift_m"] == 150.0


def test_example_spec_reads():
    sp = D.DesignSpec.from_file(EXAMPLE)
    assert sp.well is not None and set(sp.well_requirements) == {"max_inclination",
                                                                  "max_lateral_drift"}
