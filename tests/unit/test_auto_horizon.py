"""horizon="auto" / --duration auto (issue 11 item 2): runs until decided under a periodic
input, capped at AUTO_HORIZON; the result says how it was decided."""

import math

import pytest

from mvds import Design, TorsionalVibration
from mvds.cli import main
from mvds.parameters import ParameterError
from mvds.search import AUTO_HORIZON, critical_deviation
from mvds.simulation import SpeedProfile

W = 4 * math.pi
TV18 = TorsionalVibration(math.radians(720), 18.0)
TOL = math.radians(0.02)


def test_auto_equals_a_long_fixed_horizon_on_720_720cos18t():
    """The issue's horizon dependence (4.34 deg at 2 s, 5.04 at 5 s, 5.117 from 20 s): the
    auto answer is the long-horizon one, within the bracket width."""
    auto = critical_deviation(Design(), W, torsional=TV18, horizon="auto", tolerance=TOL)
    long = critical_deviation(Design(), W, torsional=TV18, horizon=AUTO_HORIZON,
                              tolerance=TOL)
    assert auto.horizon_rule == "auto" and long.horizon_rule == "fixed"
    assert auto.horizon == AUTO_HORIZON
    assert abs(auto.critical_deviation - long.critical_deviation) <= TOL
    assert math.degrees(auto.critical_deviation) == pytest.approx(5.117, abs=0.02)
    assert auto.section_decided > 0  # the non-rotating runs ended on a periodic orbit
    assert auto.to_dict()["horizon_rule"] == "auto"


def test_auto_refuses_a_non_periodic_input():
    prof = SpeedProfile.ramp(0.0, 1.0, 0.0, W)
    with pytest.raises(ParameterError, match="periodic"):
        critical_deviation(Design(), 0.0, profile=prof, horizon="auto")
    incommensurate = [TorsionalVibration(1.0, 2.0), TorsionalVibration(1.0, 2.0 * math.sqrt(2))]
    with pytest.raises(ParameterError, match="periodic"):
        critical_deviation(Design(), W, torsional=incommensurate, horizon="auto")
    with pytest.raises(ParameterError, match="auto"):
        critical_deviation(Design(), W, torsional=TV18, horizon="forever")


def test_cli_duration_auto(capsys):
    rc = main(["critical", "--speed", "720 deg/s", "--torsional-amplitude", "720 deg/s",
               "--torsional-frequency", "18 rad/s", "--duration", "auto",
               "--tolerance", "0.05 deg"])
    out = capsys.readouterr().out
    assert rc == 0
    assert f"horizon auto (until decided, at most {AUTO_HORIZON:g} s)" in out
    assert "periodic orbit at the stroboscopic section" in out
    # simulate has no "auto": one line, status 2
    rc = main(["simulate", "--duration", "auto"])
    err = capsys.readouterr().err
    assert rc == 2 and len(err.strip().splitlines()) == 1 and "duration" in err
