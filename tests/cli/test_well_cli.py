"""``mvds well`` and the steering report of ``mvds simulate`` (issue 21): the command against
the library on the same inputs, its outputs, and one line with exit 2 for bad input."""

import json
import math

import numpy as np
import pytest

from mvds import Design, Drive
from mvds.cli import main
from mvds.well import WellPlan, drill, steering_curve

FAST = ["--max-inclination", "9 deg", "--inclination-step", "0.5 deg", "--duration", "120 s",
        "--depth", "1500 m"]


def test_well_command_is_the_library(capsys, tmp_path):
    out = tmp_path / "w"
    assert main(["well", "--formation-tendency", "1 deg/30 m", "--tool-build", "deg/10m",
                 *FAST, "--json", "--out", str(out)]) == 0
    d = json.loads(capsys.readouterr().out)
    c = steering_curve(Design(), Drive.of(4 * math.pi), np.radians(np.arange(0, 9.01, 0.5)),
                       duration=120.0)
    ref = drill(c, WellPlan(math.radians(1) / 30, math.radians(1) / 10, depth=1500.0)).summary()
    for k in ("equilibrium_inclination_deg", "inclination_at_td_deg", "max_inclination_deg",
              "lateral_drift_m", "tvd_at_td_m"):
        assert d[k] == pytest.approx(ref[k], rel=1e-12), k
    assert d["steering"]["jumps"][0]["inclination_deg"] == pytest.approx(6.97, abs=0.01)
    assert d["plan"]["tool_build_deg_per_30m"] == pytest.approx(3.0)
    names = {p.rsplit("/", 1)[-1] for p in d["files"]}
    assert names == {"survey.csv", "well.nc", "inclination.png", "plan_view.png",
                     "steering_curve.png", "summary.json"}
    head = (out / "survey.csv").read_text().splitlines()[0]
    assert head == "md_m,inclination_deg,azimuth_deg,tvd_m,north_m,east_m,dls_deg_per_30m"
    import xarray as xr

    with xr.open_dataset(out / "well.nc") as ds:
        units = {v: ds[v].attrs.get("units") for v in [*ds.data_vars, *ds.coords]}
    assert units["md_m"] == units["tvd_m"] == units["north_m"] == "m"
    assert units["inclination_deg"] == units["azimuth_deg"] == "deg"
    assert units["dls_deg_per_30m"] == "deg/(30 m)" and units["inclination"] == "rad"
    assert d["balance_points_deg"][0] == pytest.approx(d["equilibrium_inclination_deg"])


def test_well_text_report(capsys):
    assert main(["well", "--formation-tendency", "1 deg/30 m", "--tool-build", "3 deg/30 m",
                 *FAST]) == 0
    text = capsys.readouterr().out
    assert "steering jumps at 6.97" in text
    assert "equilibrium inclination: 6.97" in text
    assert "lateral drift" in text
    # a shell at rest: the block holds on the low side, the well stays vertical (I* = 0)
    assert main(["well", "--formation-tendency", "1 deg/30 m", "--tool-build", "3 deg/30 m",
                 "--speed", "0 rpm", *FAST]) == 0
    assert "equilibrium inclination: 0.000 deg" in capsys.readouterr().out


def test_the_grid_keeps_its_step(capsys):
    assert main(["well", "--formation-tendency", "1 deg/30 m", "--tool-build", "3 deg/30 m",
                 "--max-inclination", "8 deg", "--inclination-step", "3 deg", "--duration",
                 "60 s", "--depth", "300 m", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    grid = [round(a, 9) for a in d["steering"]["inclination_deg"]]
    assert {0.0, 3.0, 6.0, 8.0} <= set(grid)


@pytest.mark.parametrize("argv", [
    [],  # the rates are required
    ["--formation-tendency", "1 deg/30 m"],
    ["--formation-tendency", "2 Hz", "--tool-build", "3 deg/30 m"],
    ["--formation-tendency", "3 deg", "--tool-build", "3 deg/30 m"],
    ["--formation-tendency", "1 deg/30 m", "--tool-build", "0 deg/30 m"],
    ["--formation-tendency", "-1 deg/30 m", "--tool-build", "3 deg/30 m"],
    ["--formation-tendency", "1 deg/30 m", "--tool-build", "3 deg/30 m", "--depth", "0 m"],
    ["--formation-tendency", "1 deg/30 m", "--tool-build", "3 deg/30 m", "--depth", "1e9 m"],
    ["--formation-tendency", "1 deg/30 m", "--tool-build", "3 deg/30 m", "--step", "1 um"],
    ["--formation-tendency", "1 deg/30 m", "--tool-build", "3 deg/30 m",
     "--kickoff-depth", "4000 m"],
    ["--formation-tendency", "1 deg/30 m", "--tool-build", "3 deg/30 m",
     "--max-inclination", "100 deg"],
    ["--formation-tendency", "1 deg/30 m", "--tool-build", "3 deg/30 m",
     "--inclination-step", "1e-6 deg"],
    ["--formation-tendency", "1 deg/30 m", "--tool-build", "3 deg/30 m",
     "--torsional-amplitude", "360 deg/s", "--torsional-frequency", "6 rad/s",
     "--steering-window", "0.1 s"],
    ["--formation-tendency", "1 deg/30 m", "--tool-build", "3 deg/30 m", "--workers", "-1"],
    ["--formation-tendency", "1 deg/30 m", "--tool-build", "3 deg/30 m",
     "--deviation", "3 deg"],
    ["--formation-tendency", "1 deg/30 m", "--tool-build", "3 deg/30 m",
     "--duration", "1e-9 s"],
    ["--formation-tendency", "/30 m", "--tool-build", "3 deg/30 m"],
    ["--formation-tendency", "1 deg/30 m", "--tool-build", "3 deg/30 m",
     "--formation-azimuth", "1e300 deg"],
])
def test_bad_well_input_is_one_line_and_exit_2(argv, capsys, tmp_path):
    out = tmp_path / "never"
    with pytest.raises(SystemExit) as exc:
        code = main(["well", *argv, "--out", str(out)])
        raise SystemExit(code)
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("mvds: error:"), err
    assert not out.exists()


def test_simulate_reports_the_steering_vector(capsys, tmp_path):
    assert main(["simulate", "--json", "--out", str(tmp_path / "s")]) == 0
    d = json.loads(capsys.readouterr().out)
    st = d["steering"]
    th = math.radians(d["settled_angle_deg"])
    assert st["efficiency"] == pytest.approx(math.cos(th), abs=2e-4)
    assert st["walk"] == pytest.approx(math.sin(th), abs=2e-4)
    assert st["window_s"] == pytest.approx(150.0)
    assert any(p.endswith("steering.png") for p in d["files"])
    assert main(["simulate", "--deviation", "5 deg", "--steering-window", "40 s"]) == 0
    text = capsys.readouterr().out
    assert "steering over the last 40 s: efficiency" in text
    assert main(["simulate", "--steering-window", "400 s"]) == 2


def test_a_run_too_short_for_a_window_reports_no_steering(capsys):
    argv = ["simulate", "--duration", "0.5 s", "--torsional-amplitude", "720 deg/s",
            "--torsional-frequency", "2 Hz"]
    assert main([*argv, "--json"]) == 0
    st = json.loads(capsys.readouterr().out)["steering"]
    assert "efficiency" not in st and "too short for a window" in st["note"]
    assert main([*argv, "--steering-window", "0.2 s"]) == 2  # asked for: refused
    assert "shorter than one forcing period" in capsys.readouterr().err
