"""The torsional phase C as an uncertain input of ``mvds design`` (issue 22 item 2): the
worst phase of each torsional case counts by default; "fixed" keeps the case's own.
References: direct single-design searches at the reported phase, and the fixed-phase run."""

import math

import pytest

from mvds import Drive, TorsionalVibration
from mvds.errors import ParameterError
from mvds.phase import phase_range
from mvds.search import critical_deviation
from mvds.studies import design as ds

#: A case where the phase matters (Fig. 11: 720 deg/s at 2 rad/s).
TV = {"amplitude": "720 deg/s", "frequency": "2 rad/s"}
TOL = "0.05 deg"


def _spec(**search):
    return {"requirement": {"max_critical_deviation": "8 deg"},
            "drive": [{"speed": "120 rpm", "torsional": [TV]}],
            "bounds": {"valve_pressure": ["0.6 MPa", "1.0 MPa"]},
            "search": {"population": 2, "generations": 0, "uncertain_points": 2,
                       "tolerance": TOL, "horizon": "20 s", **search}}


def test_the_worst_phase_counts_and_is_reported():
    res = ds.solve(_spec())
    wc = res.best["worst_case"]
    ph = wc["torsional_phase"]
    assert ph is not None and ph["rule"] == "worst" and ph["screening_points"] == 4
    c = math.radians(ph["worst_phase_deg"])
    assert wc["torsional"]["phase"] == pytest.approx(c)
    d = res.best_design
    # the reported worst case is a direct search at the reported phase ...
    at = Drive.of(4 * math.pi, [TorsionalVibration(math.radians(720), 2.0, c)])
    direct = critical_deviation(d, drive=at, horizon=20.0)
    assert res.best["worst_critical_deviation"] == pytest.approx(direct.critical_deviation,
                                                                 abs=1e-12)
    # ... and no worse than at any phase of an independent scan (beyond its tolerance)
    scan = phase_range(d, Drive.of(4 * math.pi, [TorsionalVibration(math.radians(720), 2.0)]),
                       horizon=20.0, points=12, refine=False)
    assert max(scan["critical_rad"]) <= res.best["worst_critical_deviation"] + math.radians(0.1)
    lo, hi = ph["critical_range_deg"]
    assert hi - lo > 0.05  # the phase matters here: a fixed C = 0 would be robust by luck
    assert any("torsional phase C" in n for n in res.summary()["notes"])


def test_a_fixed_phase_is_the_cases_own_and_never_worse():
    worst = ds.solve(_spec())
    fixed = ds.solve(_spec(torsional_phase="fixed"))
    assert fixed.best["worst_case"]["torsional_phase"] is None
    assert fixed.best["worst_case"]["torsional"]["phase"] == 0.0
    d = fixed.best_design
    direct = critical_deviation(d, drive=Drive.of(4 * math.pi, [
        TorsionalVibration(math.radians(720), 2.0)]), horizon=20.0)
    assert fixed.best["worst_critical_deviation"] == pytest.approx(
        direct.critical_deviation, abs=1e-12)
    # the same candidates: taking the worst phase can only raise the screening worst case
    assert worst.best["screening_worst"] >= fixed.best["screening_worst"] - 1e-12
    assert worst.evaluations == 4 * fixed.evaluations


@pytest.mark.parametrize(("search", "match"), [
    ({"torsional_phase": "best"}, "torsional_phase = 'best' is not allowed"),
    ({"phase_points": 1}, "phase_points = 1 is not allowed"),
    ({"phase_points": 37}, "phase_points = 37 is not allowed"),
])
def test_bad_phase_settings_are_refused(search, match):
    with pytest.raises(ParameterError, match=match):
        ds.DesignSpec.from_mapping(_spec(**search))


def test_closed_form_and_untorsional_cases_take_no_phase():
    spec = ds.DesignSpec.from_mapping(_spec())
    prob = ds._Problem(spec)
    assert len(prob.phases(spec.drive(0, 0))) == 4
    assert prob.phases(Drive.of(4 * math.pi)) is None  # no vibration: no phase
    two = Drive.of(4 * math.pi, [TorsionalVibration(1.0, 2.0), TorsionalVibration(1.0, 3.0)])
    assert prob.phases(two) is None  # two terms: which phase? (mvds.phase.at_phase)
    analytic = ds.DesignSpec.from_mapping({
        "requirement": {"max_critical_deviation": "8 deg", "speeds": ["120 rpm"]},
        "bounds": {"valve_pressure": ["0.6 MPa", "1.0 MPa"]},
        "search": {"model": "alpha_crit"}})
    assert ds._Problem(analytic).phases(Drive.of(4 * math.pi, [TorsionalVibration(1.0, 2.0)])) \
        is None
