"""Speed files (issue 10 item 2): a file defines the shell speed by itself, is echoed in the
JSON, and sets the default horizon; one default speed (120 r/min) everywhere (item 3)."""

import json
import math

import pytest

from mvds.cli import main
from mvds.parameters import Design, Operation, SolverSettings
from mvds.search import DEFAULT_HORIZON, critical_deviation
from mvds.simulation import SpeedProfile, simulate

#: Coarser bisection than the default keeps the test fast; both sides use it.
TOL_DEG = 0.02


@pytest.fixture
def ramp_file(tmp_path):
    f = tmp_path / "ramp.csv"
    f.write_text("time_s,rpm\n0,0\n10,120\n")
    return f


def test_speed_file_alone_equals_the_profile_object(ramp_file, capsys):
    """The trap of issue 10: a 0-120 r/min file must not be added to a default speed."""
    assert main(["critical", "--speed-file", str(ramp_file), "--tolerance", f"{TOL_DEG} deg",
                 "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    prof = SpeedProfile.ramp(0.0, 10.0, 0.0, 4 * math.pi)
    ref = critical_deviation(Design(), 0.0, profile=prof, horizon=10.0 + DEFAULT_HORIZON,
                             tolerance=math.radians(TOL_DEG))
    assert d["critical_deviation_deg"] == pytest.approx(math.degrees(ref.critical_deviation),
                                                        abs=1e-9)
    assert d["horizon_s"] == pytest.approx(10.0 + DEFAULT_HORIZON)
    assert d["speed_rad_s"] == 0.0
    assert d["drive"] == f"speed profile {ramp_file}"  # what drives the shell, in words
    pr = d["speed_profile"]
    assert pr["source"] == str(ramp_file) and pr["points"] == 2
    assert pr["duration_s"] == 10.0
    assert pr["min_rpm"] == pytest.approx(0.0) and pr["max_rpm"] == pytest.approx(120.0)


def test_simulate_speed_file_equals_the_profile_object(ramp_file, capsys):
    assert main(["simulate", "--deviation", "7 deg", "--speed-file", str(ramp_file),
                 "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    prof = SpeedProfile.ramp(0.0, 10.0, 0.0, 4 * math.pi)
    ref = simulate(Design(), Operation(deviation=math.radians(7.0), speed=0.0), profile=prof,
                   solver=SolverSettings(duration=10.0 + SolverSettings().duration),
                   record=False)
    assert d["outcome"] == ref.outcome.kind
    assert d["inputs"]["solver"]["duration"] == pytest.approx(310.0)  # file + default 300 s
    assert d["speed_profile"]["max_rpm"] == pytest.approx(120.0)


def test_speed_offset_adds_a_constant(ramp_file, capsys):
    assert main(["simulate", "--deviation", "7 deg", "--speed-file", str(ramp_file),
                 "--speed-offset", "30 rpm", "--duration", "12 s", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["speed_profile"]["max_rpm"] == pytest.approx(150.0)
    assert d["inputs"]["operation"]["speed"] == pytest.approx(math.pi)


@pytest.mark.parametrize(("cmd", "extra", "fragment"), [
    ("critical", ["--speed", "120 rpm"], "--speed-file defines the shell speed"),
    ("simulate", ["--speed", "120 rpm"], "--speed-file defines the shell speed"),
    ("simulate", ["--set", "speed=120 rpm"], "--speed-file defines the shell speed"),
])
def test_speed_and_speed_file_together_is_an_error(cmd, extra, fragment, ramp_file, capsys):
    assert main([cmd, "--speed-file", str(ramp_file), *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and fragment in err[0]


def test_speed_offset_without_file_is_an_error(capsys):
    assert main(["critical", "--speed-offset", "10 rpm"]) == 2
    assert "--speed-offset is only for --speed-file" in capsys.readouterr().err


def test_one_default_speed_120_rpm(capsys):
    assert main(["simulate", "--deviation", "8 deg", "--duration", "2 s", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["inputs"]["operation"]["speed"] == pytest.approx(4 * math.pi)
    assert d["speed_profile"] is None
    for cmd in ("simulate", "critical", "map", "startup"):
        with pytest.raises(SystemExit):
            main([cmd, "--help"])
        assert '"120 rpm"' in capsys.readouterr().out


def test_simulate_runs_as_the_api_with_its_steering_window(capsys):
    # mvds simulate averages the steering vector (issue 21), so a rotating block is simulated
    # through its laps to the horizon, as simulate(steering="auto") does
    assert main(["simulate", "--deviation", "6.5 deg", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    ref = simulate(Design(), Operation(deviation=math.radians(6.5), speed=4 * math.pi),
                   steering="auto",
                   record=False)
    assert d["outcome"] == ref.outcome.kind == "rotates"
    assert d["inputs"]["solver"]["laps"] == ref.meta["solver"]["laps"] > SolverSettings().laps
    assert d["simulated_time_s"] == pytest.approx(ref.outcome.simulated_time)
    assert d["steering"]["efficiency"] == pytest.approx(ref.steering_vector.efficiency)


def test_simulate_prints_steering_metrics(capsys):
    assert main(["simulate", "--deviation", "8 deg", "--set", "C_d=20 N*mm*s/rad",
                 "--band", "2 deg", "--settle-tolerance", "0.1 deg", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    st = d["steering"]
    assert st["band_deg"] == pytest.approx(2.0)
    assert st["reference"] == "settled angle"
    assert st["first_within_band_s"] <= st["stays_within_band_s"] <= d["stable_time_s"]
    assert d["inputs"]["solver"]["settle_tolerance"] == pytest.approx(math.radians(0.1))
    assert main(["simulate", "--band", "0 deg"]) == 2
