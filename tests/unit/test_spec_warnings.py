"""A spec file warns once per field that reaches outside the paper's Table 1 ranges, where
it is read, and the search that follows adds no more warnings (issue 22: range warnings
were printed 3-9 times per design run, then not at all)."""

import warnings

from mvds.parameters import RangeWarning
from mvds.studies import design as D

SPEC = {
    "requirement": {"max_critical_deviation": "3 deg", "speeds": ["120 rpm"]},
    "uncertain": {"valve_friction": [0.05, 0.12]},
    "bounds": {"block_radius": ["30 mm", "46 mm"], "valve_pressure": ["0.5 MPa", "3 MPa"]},
    "fixed": {"valve_static_friction": 0.15, "block_length": "1.6 m"},
    "search": {"model": "alpha_crit_stiction", "population": 2, "generations": 1,
               "uncertain_points": 2},
}


def _range_warnings(fn):
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        out = fn()
    return out, [str(w.message) for w in got if issubclass(w.category, RangeWarning)]


def test_each_field_beyond_table1_warns_once_at_reading():
    sp, msgs = _range_warnings(lambda: D.DesignSpec.from_mapping(SPEC))
    assert len(msgs) == 3, msgs
    assert any("[uncertain]: valve_friction = 0.05 .. 0.12 reaches outside" in m
               and m.endswith("[0.05, 0.1]") for m in msgs)
    assert any("[bounds]: valve_pressure = 0.5 .. 3 MPa" in m for m in msgs)
    assert any("[fixed]: block_length = 1600 mm" in m for m in msgs)
    _res, again = _range_warnings(lambda: D.solve(sp))
    assert again == []


def test_ranges_inside_table1_do_not_warn():
    inside = {**SPEC, "uncertain": {"valve_friction": [0.06, 0.1]},
              "bounds": {"block_radius": ["30 mm", "46 mm"]}, "fixed": {}}
    _sp, msgs = _range_warnings(lambda: D.DesignSpec.from_mapping(inside))
    assert msgs == []


def test_the_cli_prints_warnings_of_accepted_input_and_only_the_error_of_refused(
        tmp_path, capsys):
    from mvds.cli import main

    f = tmp_path / "s.toml"
    f.write_text('[output]\nquantity = "alpha_c"\n[ranges]\nvalve_friction = [0.05, 0.12]\n')
    assert main(["sensitivity", "--spec", str(f), "--samples", "64", "--json",
                 "--set", "valve_static_friction=0.15"]) == 0
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.startswith("mvds:")]
    assert len(err) == 1 and err[0].startswith("mvds: warning:") and "Table 1" in err[0]
    assert main(["sensitivity", "--spec", str(f), "--samples", "64", "--json"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("mvds: error:")


def test_a_design_with_out_warns_of_its_ranges_once(tmp_path, capsys):
    """The figures of --out (the verification curves over the uncertain range) run designs
    past Table 1 again; the spec warned once when it was read (issue 22: 3-9 times)."""
    from mvds.cli import main

    f = tmp_path / "d.toml"
    f.write_text('[requirement]\nmax_critical_deviation = "6 deg"\n[uncertain]\n'
                 'valve_friction = [0.05, 0.12]\n[bounds]\nblock_radius = ["30 mm", "46 mm"]\n'
                 '[fixed]\nvalve_static_friction_ratio = 1.25\n[search]\nmodel = "alpha_crit"\n')
    assert main(["design", "--spec", str(f), "--out", str(tmp_path / "o")]) == 0
    err = capsys.readouterr().err
    assert err.count("warning:") == 1 and "valve_friction = 0.05 .. 0.12" in err, err


def test_startup_prints_each_warning_once(tmp_path, capsys):
    """Every search of a start-up study builds the design again (issue 22: the same range
    warning 4 times); the CLI prints each distinct warning once per command."""
    from mvds.cli import main

    cfg = tmp_path / "d.toml"
    cfg.write_text("[design]\nvalve_friction = 0.12\nvalve_static_friction = 0.15\n")
    assert main(["startup", "--config", str(cfg), "--ramp-time", "0 s", "--ramp-time", "2 s",
                 "--static-friction-range", "0.12", "0.15", "--static-friction-points", "2",
                 "--json"]) == 0
    err = capsys.readouterr().err
    assert err.count("valve_friction = 0.12 is outside") == 1, err
