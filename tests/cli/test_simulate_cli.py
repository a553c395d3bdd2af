"""mvds simulate: JSON contract, files written, bad input."""

import json
import math

import pytest
import xarray as xr

import mvds
from mvds.cli import main


def test_simulate_json_contract(capsys):
    assert main(["simulate", "--deviation", "6.9 deg", "--speed", "120 rpm", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    for key in ("outcome", "settled_angle_deg", "stable_time_s", "max_deflection_deg"):
        assert key in d
    assert d["outcome"] == "rotates"
    assert d["settled_angle_deg"] is None


def test_simulate_settles_and_writes_files(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["simulate", "--deviation", "8 deg", "--speed", "120 rpm",
                 "--set", "C_d=20 N*mm*s/rad", "--duration", "60 s", "--out", str(out),
                 "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["outcome"] == "settles"
    eq5 = math.degrees(mvds.theta_c(mvds.Design(), math.radians(8.0)))  # 39.63 deg
    assert d["settled_angle_deg"] == pytest.approx(eq5, abs=0.01)
    assert (out / "response_time_phase.png").exists()
    assert (out / "speeds.png").exists()
    ds = xr.open_dataset(out / "trajectory.nc", engine="scipy")
    assert ds.theta.attrs["units"] == "rad"
    assert ds.sizes["t"] > 100


def test_simulate_axial_writes_fig14(tmp_path, capsys):
    out = tmp_path / "ax"
    assert main(["simulate", "--deviation", "7.1 deg", "--axial-amplitude", "10 mm",
                 "--axial-frequency", "100 rad/s", "--duration", "3 s", "--out", str(out),
                 "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["inputs"]["severity"] == "severe"
    assert (out / "axial.png").exists()


def test_simulate_torsional_in_hz_and_speed_file(tmp_path, capsys):
    f = tmp_path / "speed.csv"
    f.write_text("time_s,rpm\n0,30\n10,30\n12,120\n")
    assert main(["simulate", "--deviation", "6.9 deg", "--speed-file", str(f),
                 "--duration", "15 s", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["inputs"]["profile"]["times"] == [0.0, 10.0, 12.0]
    assert main(["simulate", "--torsional-amplitude", "720 deg/s", "--torsional-frequency",
                 "2 Hz", "--duration", "2 s", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["inputs"]["torsional"][0]["frequency"] == pytest.approx(4 * 3.141592653589793)


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["--torsional-amplitude", "720 deg/s"], "--torsional-frequency is required"),
        (["--axial-amplitude", "10 kg", "--axial-frequency", "100 rad/s"], "amplitude"),
        (["--friction", "viscous"], "invalid choice"),
        (["--duration", "-1 s"], "duration"),
        (["--speed-file", "missing.csv"], "does not exist"),
        (["--axial-amplitude", "10 mm", "--axial-frequency", "100 rad/s", "--contact",
          "rigid", "--axial-mass", "20 kg"], "rigid axial contact would open"),
    ],
)
def test_simulate_bad_input(args, fragment, capsys):
    assert main(["simulate", *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and fragment in err[0]


def test_critical_json_contract(capsys):
    assert main(["critical", "--speed", "120 rpm", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    for key in ("critical_deviation_deg", "lower_deg", "upper_deg", "settled_angle_deg",
                "simulations", "horizon_s"):
        assert key in d
    assert d["lower_deg"] < d["critical_deviation_deg"] < d["upper_deg"]
    assert d["upper_deg"] - d["lower_deg"] <= 0.005


def test_map_quick_writes_dataset_and_figures(tmp_path, capsys):
    assert main(["map", "torsional", "--quick", "--out", str(tmp_path), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["points"] == 10 * 5
    ds = xr.open_dataset(tmp_path / "fig11_torsional.nc", engine="scipy")
    assert ds.critical_deviation.attrs["units"] == "rad"
    assert (tmp_path / "fig11_torsional_surface.png").exists()
    assert (tmp_path / "fig11_torsional_heatmap.png").exists()


def test_map_coupled_and_speed_quick(tmp_path, capsys):
    assert main(["map", "coupled", "--quick", "--workers", "0", "--out", str(tmp_path),
                 "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["points"] == 4 * 10 * 5
    for level in ("mild", "moderate", "severe"):
        assert f"fig15_{level}_max_abs_difference_deg" in d
        assert (tmp_path / f"fig15_{level}_difference.png").exists()
    assert main(["map", "speed", "--quick", "--workers", "0", "--out", str(tmp_path),
                 "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    ds = xr.open_dataset(tmp_path / "fig04_speed_simulated.nc", engine="scipy")
    # the damped simulation never needs a larger deviation than the undamped theory
    # (with stiction); at high speed it sits just below alpha_c
    assert (ds.upper <= ds.analytic_stiction + 1e-9).all()
    assert float(ds.critical_deviation[-1]) == pytest.approx(float(ds.analytic[-1]),
                                                             abs=math.radians(0.1))
