"""Bounds on what mvds reads (issue 23 item 1): files over MAX_FILE_BYTES, TOML nested past
MAX_TOML_DEPTH, CSV fields past the csv module's limit, numbers float() reads but a person
would not write ("1_20"), and values past units.MAX_LENGTH; each one line, exit 2."""

import pytest

from mvds.cli import main
from mvds.errors import ParameterError
from mvds.files import MAX_FILE_BYTES, MAX_TOML_DEPTH, _nesting, load_toml_file


def _refused(argv, capsys, fragment):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("mvds: error:") and fragment in err[0], err


def test_a_file_over_the_bound_is_refused_without_reading_it_whole(tmp_path, capsys):
    f = tmp_path / "big.toml"
    with f.open("wb") as out:
        out.truncate(MAX_FILE_BYTES + 1)  # sparse: 10 MiB + 1 of zeros
    _refused(["design", "--spec", str(f)], capsys, "larger than 10 MiB")
    _refused(["analyze", "--config", str(f)], capsys, "larger than 10 MiB")


def test_toml_nested_past_the_bound_is_refused(tmp_path, capsys):
    f = tmp_path / "deep.toml"
    f.write_text("x = " + "[" * 600 + "]" * 600 + "\n")
    with pytest.raises(ParameterError, match=f"600 deep; at most {MAX_TOML_DEPTH}"):
        load_toml_file(f, "spec file")
    for cmd in (["design", "--spec"], ["sensitivity", "--spec"], ["uncertainty", "--spec"],
                ["map", "study", "--study"], ["analyze", "--config"],
                ["drillstring", "--config"]):
        _refused([*cmd, str(f)], capsys, "deep")


def test_the_nesting_scan_skips_strings_and_comments():
    assert _nesting('a = [[1, 2], {b = "x[[[["}]  # [[[[[\n[t]\n[[u]]\nx = 1\n') == 2
    assert _nesting("a = 'x[[[['\nb = [1]\n") == 1


def test_speed_file_fields_are_plain_numbers_and_bounded(tmp_path, capsys):
    f = tmp_path / "s.csv"
    f.write_text("time_s,rpm\n0,1_20\n10,120\n")
    _refused(["critical", "--speed-file", str(f)], capsys, "line 2: expected two plain decimal")
    f.write_text('time_s,rpm\n0,"' + "1" * 200_000 + '"\n')
    _refused(["critical", "--speed-file", str(f)], capsys, "not a CSV of two columns")


def test_a_huge_value_on_the_command_line_is_refused_at_once(capsys):
    _refused(["analyze", "--set", "block_radius=" + "4" * 1_000_000 + " mm"], capsys,
             "characters is not allowed")
    _refused(["well", "--formation-tendency", "1" * 5000 + " deg/30 m", "--tool-build",
              "3 deg/30 m"], capsys, "characters is not allowed")


@pytest.mark.parametrize(("argv", "fragment"), [
    (["sensitivity", "--spec", "examples/sensitivity_table1.toml", "--seed", "-1"],
     "--seed: -1 is not allowed"),
    (["uncertainty", "--spec", "examples/uncertainty_friction.toml", "--seed", "2e3"],
     "--seed: '2e3' is not an integer"),
    (["design", "--spec", "examples/design_spec.toml", "--workers", "100000"],
     "--workers: 100000 is not allowed"),
    (["design", "--spec", "examples/design_spec.toml", "--scheduler", "garbage"],
     "--scheduler: 'garbage' is not a scheduler address"),
    (["map", "torsional", "--quick", "--scheduler", "tcp://host"], "not a scheduler address"),
    (["well", "--formation-tendency", "1 deg/30 m", "--tool-build", "3 deg/30 m",
      "--workers", "-2"], "--workers: -2 is not allowed"),
    (["startup", "--static-friction-points", "5"], "needs --static-friction-range"),
])
def test_executor_and_sampler_options_are_checked_before_any_work(argv, fragment, capsys):
    _refused(argv, capsys, fragment)


def test_an_analytic_design_refuses_workers(tmp_path, capsys):
    f = tmp_path / "a.toml"
    f.write_text('[requirement]\nmax_critical_deviation = "3 deg"\n[bounds]\n'
                 'block_radius = ["30 mm", "46 mm"]\n[search]\nmodel = "alpha_crit"\n')
    _refused(["design", "--spec", str(f), "--workers", "2"], capsys, "is analytic")
    assert main(["design", "--spec", str(f), "--json"]) == 0


@pytest.mark.parametrize(("argv", "fragment"), [
    (["sensitivity", "--spec", "examples/sensitivity_table1.toml", "--samples", str(2**30)],
     "8,589,934,592 evaluations of alpha_c asked (N = 1,073,741,824 x 8), over the budget"),
    (["sensitivity", "--spec", "examples/sensitivity_table1.toml", "--method", "morris",
      "--samples", str(2**40)], "over the budget of 16,777,216"),
    (["uncertainty", "--spec", "examples/uncertainty_friction.toml", "--samples", str(2**34)],
     "17,179,869,184 evaluations"),
    (["uncertainty", "--spec", "examples/uncertainty_friction_simulated.toml", "--samples",
      str(2**20)], "searches of critical_deviation asked, over the budget of 100,000"),
    (["sensitivity", "--spec", "examples/sensitivity_table1.toml", "--samples", "64",
      "--resamples", str(10**9)], "10 .. 10,000"),
    (["sensitivity", "--spec", "examples/sensitivity_table1.toml", "--samples", "64",
      "--max-evaluations", "10"], "over the budget of 10"),
])
def test_study_budgets_are_checked_before_anything_starts(argv, fragment, capsys):
    assert main(argv) == 2
    captured = capsys.readouterr()
    err = captured.err.strip().splitlines()
    assert len(err) == 1 and fragment in err[0], err
    assert captured.out == ""  # not even the announcement


def test_a_raised_budget_runs():
    from mvds.studies.sensitivity import sensitivity

    with pytest.raises(ParameterError, match="over the budget of 100"):
        sensitivity({"block_radius": (0.036, 0.044)}, samples=64, max_evaluations=100)
    res = sensitivity({"block_radius": (0.036, 0.044)}, samples=64, max_evaluations=192)
    assert res.evaluations == 192


@pytest.mark.parametrize("cmd", [["design", "--spec", "examples/design_spec.toml", "--quick"],
                                 ["sensitivity", "--spec", "examples/sensitivity_table1.toml",
                                  "--samples", "64"],
                                 ["uncertainty", "--spec", "examples/uncertainty_friction.toml",
                                  "--samples", "64"],
                                 ["startup"]])
def test_out_is_checked_before_the_study(cmd, tmp_path, capsys):
    f = tmp_path / "a_file"
    f.write_text("")
    _refused([*cmd, "--out", str(f)], capsys, "is an existing file")
    _refused([*cmd, "--out", ""], capsys, "an empty path is not allowed")


@pytest.mark.parametrize(("search", "fragment"), [
    ({"horizon": "1e9 s"}, "<= 10000 s"), ({"population": 10**9}, "2 .. 100"),
    ({"uncertain_points": 10**6}, "2 .. 17"), ({"generations": 5000}, "0 .. 1,000")])
def test_design_search_settings_are_bounded(search, fragment):
    from mvds.studies import design as D

    with pytest.raises(ParameterError, match=fragment):
        D.DesignSpec.from_mapping({"requirement": {"max_critical_deviation": "3 deg"},
                                   "bounds": {"block_radius": ["30 mm", "46 mm"]},
                                   "search": search})


def test_startup_plans_are_bounded(capsys):
    _refused(["startup", "--static-friction-range", "0.1", "0.12",
              "--static-friction-points", str(10**9)], capsys, "2 .. 100")
    argv = ["startup"]
    for i in range(150):
        argv += ["--ramp-time", f"{i + 1} s"]
    _refused(argv, capsys, "150 ramp times is not allowed: at most 100")


def test_a_design_over_its_search_budget_is_refused_before_anything_starts(tmp_path, capsys):
    """The upper estimate of the design's searches (population x generations x uncertain
    points x speed/case/phase runs) against the budget, before --out is made."""
    from mvds.studies.design import DesignSpec, work_estimate

    f = tmp_path / "big.toml"
    f.write_text('[requirement]\nmax_critical_deviation = "3 deg"\n[[torsional]]\n'
                 'amplitude = "720 deg/s"\nfrequency = "18 rad/s"\n[uncertain]\n'
                 'valve_friction = [0.06, 0.10]\nvalve_pressure = ["0.5 MPa", "1 MPa"]\n'
                 'block_density = ["7000 kg/m^3", "8000 kg/m^3"]\n[bounds]\n'
                 'block_radius = ["30 mm", "46 mm"]\n[search]\nuncertain_points = 17\n'
                 'population = 10\ngenerations = 20\n')
    n, how = work_estimate(DesignSpec.from_file(f))
    # by hand: 10 x 1 candidates, 23 batches, 17^3 points, 1 + 4 phases (no vibration + the
    # torsional case at 4 phases)
    assert n == 10 * 23 * 17**3 * 5 and "uncertain points 4913" in how
    out = tmp_path / "out"
    assert main(["design", "--spec", str(f), "--out", str(out)]) == 2
    cap = capsys.readouterr()
    err = cap.err.strip().splitlines()
    assert len(err) == 1 and "over the budget of 100,000" in err[0], err
    assert cap.out == "" and not out.exists()
    assert main(["design", "--spec", str(f), "--max-evaluations", "10"]) == 2
    assert "over the budget of 10" in capsys.readouterr().err
