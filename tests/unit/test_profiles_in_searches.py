"""Speed profiles and initial angles in every search (issue 10 item 2): the batched map
search, the resumable map payload, study files and the single search agree."""

import math

import numpy as np
import pytest

from mvds.cli import main
from mvds.parameters import Design, ParameterError
from mvds.search import DEFAULT_HORIZON, critical_deviation
from mvds.simulation import SpeedProfile
from mvds.sweep import MapRun, _task, search_many, study_run

W = 4 * math.pi
TOL = math.radians(0.005)  # the searches' bisection tolerance
RAMP = SpeedProfile.ramp(0.0, 10.0, 0.0, W)  # from rest to 120 r/min in 10 s


def test_batched_search_with_a_profile_and_an_initial_angle_equals_the_single_search():
    pts = [{"profile": RAMP}, {"profile": RAMP, "initial_angle": math.radians(20.0)}]
    res = search_many(Design(), 0.0, pts)
    # the default horizon covers the profile plus the settling time
    assert res["horizon"] == pytest.approx(RAMP.duration + DEFAULT_HORIZON)
    for pt, crit in zip(pts, res["critical"], strict=True):
        one = critical_deviation(Design(), 0.0, profile=RAMP,
                                 initial_angle=pt.get("initial_angle", 0.0))
        assert one.horizon == pytest.approx(RAMP.duration + DEFAULT_HORIZON)
        assert abs(crit - one.critical_deviation) <= TOL
    # the start matters: releasing the block at 20 deg changes the answer
    assert abs(res["critical"][0] - res["critical"][1]) > 2 * TOL


def test_map_payload_round_trip_keeps_profile_and_initial_angle():
    pts = [{"profile": RAMP, "initial_angle": math.radians(20.0)}]
    run = MapRun("t", ("i",), [("i", np.arange(1), "1", "index")], pts, Design(), 0.0)
    out = _task(run.payload(), 0, 1)  # what a worker process computes from plain data
    ref = search_many(Design(), 0.0, pts)
    assert out["critical"][0] == ref["critical"][0]


def test_study_start_table(tmp_path):
    (tmp_path / "ramp.csv").write_text("time_s,rpm\n0,0\n10,120\n")
    f = tmp_path / "s.toml"
    f.write_text('[grid]\nblock_radius = ["40 mm"]\n[start]\nspeed_file = "ramp.csv"\n'
                 'initial_angle = "20 deg"\n')
    ds = study_run(f).run(workers=0)
    one = critical_deviation(Design(), 0.0, profile=RAMP, initial_angle=math.radians(20.0))
    assert abs(float(ds.critical_deviation.values[0]) - one.critical_deviation) <= TOL
    for body, words in [('[operation]\nspeed = "120 rpm"\n[start]\nspeed_file = "ramp.csv"\n',
                         "defines the shell speed by itself"),
                        ('[start]\ncolour = 1\n', "unknown key"),
                        ('[start]\ninitial_angle = "1000 deg"\n', r"within \+-360 deg")]:
        f.write_text('[grid]\nblock_radius = ["40 mm"]\n' + body)
        with pytest.raises(ParameterError, match=words):
            study_run(f)


def test_critical_cli_initial_angle(capsys):
    assert main(["critical", "--initial-angle", "20 deg", "--tolerance", "0.05 deg",
                 "--json"]) == 0
    assert '"initial_angle_deg": 20.0' in capsys.readouterr().out
    assert main(["critical", "--initial-angle", "400 deg"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--initial-angle" in err[0]
