"""mvds startup: JSON contract, files, bad input (one line, status 2)."""

import json

import pytest

from mvds.cli import main


def test_startup_json_contract_and_files(tmp_path, capsys):
    out = tmp_path / "st"
    assert main(["startup", "--ramp-time", "0 s", "--ramp-time", "3 s", "--tolerance",
                 "0.02 deg", "--out", str(out), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["breakaway_acceleration_rad_s2"] > 0
    assert [r["ramp_time_s"] for r in d["ramps"]] == [0.0, 3.0]
    best = min(r["critical_deviation_deg"] for r in d["ramps"])
    assert d["recommended"]["critical_deviation_deg"] <= best
    assert d["speed_rpm"] == pytest.approx(120.0)  # the one default speed
    assert (out / "startup.csv").exists() and (out / "startup.png").exists()


def test_startup_dwell_in_json(capsys):
    assert main(["startup", "--ramp-time", "2 s", "--dwell-speed", "20 rpm", "--dwell-time",
                 "2 s", "--tolerance", "0.02 deg", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["dwell"]["dwell_time_s"] == 2.0
    assert d["dwell"]["ramps"][0]["critical_deviation_deg"] is not None


@pytest.mark.parametrize(("argv", "match"), [
    (["--ramp-time", "5"], "--ramp-time"),
    (["--dwell-speed", "20 rpm"], "--dwell-time"),
    (["--static-friction-range", "0.05", "0.1"], "valve_static_friction"),
    (["--ramp-time", "-1 s"], "ramp_time"),
])
def test_startup_bad_input(argv, match, capsys):
    assert main(["startup", *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and match in err


def test_surface_speed_is_the_speed_as_in_the_other_commands():
    from mvds.cli import _parser

    for flag in ("--speed", "--surface-speed"):
        assert _parser().parse_args(["startup", flag, "60 rpm"]).speed == "60 rpm"
