"""``mvds design`` with [[drive]] cases: each case one whole operating condition (issue 19,
issue 22 item 3), and the cases whose shell reverses reported."""

from __future__ import annotations

import math

import pytest

from mvds.errors import ParameterError
from mvds.studies.design import DesignSpec, solve

BASE = {
    "requirement": {"max_critical_deviation": "9 deg"},
    "bounds": {"block_radius": ["30 mm", "46 mm"]},
    "search": {"model": "alpha_crit", "population": 3, "generations": 2, "seed": 1},
}


def _spec(**tables):
    return DesignSpec.from_mapping({**BASE, **tables}, "test")


def test_constant_drives_are_the_speeds_of_the_classic_spec():
    classic = _spec(requirement={"max_critical_deviation": "9 deg",
                                 "speeds": ["60 rpm", "120 rpm"]})
    drives = _spec(drive=[{"speed": "60 rpm"}, {"speed": "120 rpm"}])
    assert math.isnan(drives.speeds[0]) and len(drives.cases) == 2
    assert [drives.drive(0, c).speed for c in range(2)] == pytest.approx(
        [2 * math.pi, 4 * math.pi])
    a, b = solve(classic, verify=False), solve(drives, verify=False)
    assert a.best["design"] == b.best["design"]
    assert a.best["worst_critical_deviation"] == b.best["worst_critical_deviation"]
    assert b.best["worst_case"]["speed_rad_s"] == a.best["worst_case"]["speed_rad_s"]
    assert b.best["worst_case"]["case"].startswith("drive ")
    assert b.summary()["requirement"]["speeds_rpm"] == pytest.approx([60.0, 120.0])


def test_drive_cases_exclude_the_classic_tables_and_need_the_simulation_for_vibration():
    tors = [{"amplitude": "720 deg/s", "frequency": "18 rad/s"}]
    with pytest.raises(ParameterError, match=r"drop torsional"):
        _spec(drive=[{"speed": "60 rpm"}], torsional=tors)
    with pytest.raises(ParameterError, match=r"drop \[requirement\] speeds"):
        _spec(drive=[{"speed": "60 rpm"}],
              requirement={"max_critical_deviation": "9 deg", "speeds": ["60 rpm"]})
    with pytest.raises(ParameterError, match="needs model"):
        _spec(drive=[{"speed": "120 rpm", "torsional": tors}])
    with pytest.raises(ParameterError, match=r"\[\[drive\]\] 2.*speed"):
        _spec(drive=[{"speed": "60 rpm"}, {"speed": "-5 rpm"}])


def test_a_shell_that_reverses_is_reported():
    tors = [{"amplitude": "720 deg/s", "frequency": "18 rad/s"}]  # 120 r/min of swing
    sim = {**BASE["search"], "model": "simulation"}
    low = _spec(requirement={"max_critical_deviation": "9 deg", "speeds": ["60 rpm", "120 rpm"]},
                torsional=tors, search=sim)
    rev = low.reversing_cases()
    assert len(rev) == 1 and "torsional 1 at 60 r/min" in rev[0] and "-60 r/min" in rev[0]
    ok = _spec(drive=[{"speed": "120 rpm", "torsional": tors}], search=sim)
    assert ok.reversing_cases() == []


@pytest.mark.slow
def test_design_over_a_vibration_case_and_a_drill_string(tmp_path):
    import shutil

    shutil.copy("examples/drillstring.toml", tmp_path / "drillstring.toml")
    shutil.copy("examples/design_drives.toml", tmp_path / "spec.toml")
    res = solve(tmp_path / "spec.toml")
    wc = res.best["worst_case"]
    assert wc["case_index"] in (0, 1) and wc["drive"] is not None
    # the reported worst case is that drive's critical angle, re-simulated
    from mvds.search import critical_deviation

    d = res.spec.drives[wc["case_index"]]
    ref = critical_deviation(res.best_design, drive=d,
                             horizon=res.spec.search.horizon if d.vibrating else None)
    assert res.best["worst_critical_deviation"] == pytest.approx(ref.critical_deviation,
                                                                 abs=1e-12)
