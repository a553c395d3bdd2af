"""Nothing a user types ends in a traceback, a hang or a silent wrong answer (issue 12).

A property-based fuzz of the CLI (hypothesis strategies over option values, units and file
contents, run in-process through ``mvds.cli.main``): every invalid input exits 2 with exactly
one line on stderr, and no input shows a traceback. Then one test per rule that an input is
refused, not ignored, or read correctly (reference values computed by hand).
"""

import contextlib
import io
import json
import math
import os
import pathlib
import string

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mvds.cli import main

#: The example drill string (absolute: the tests may run from anywhere).
STRING = str(pathlib.Path(__file__).resolve().parents[2] / "examples" / "drillstring.toml")
STUDY = pathlib.Path(STRING).with_name("drillstring_study.toml")

FAST = settings(max_examples=25, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow])
SLOW = settings(max_examples=400, deadline=None,
                suppress_health_check=[HealthCheck.too_slow])


def run(argv):
    """(status, stdout, stderr) of one in-process CLI run."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main(argv)
        except SystemExit as exc:  # only --help/--version may exit this way
            rc = exc.code
    return rc, out.getvalue(), err.getvalue()


def assert_refused(argv):
    rc, _out, err = run(argv)
    lines = [ln for ln in err.splitlines() if ln.strip() and "warning:" not in ln]
    assert "Traceback" not in err, (argv, err)
    assert rc == 2, (argv, rc, err)
    assert len(lines) == 1 and lines[0].startswith("mvds: error: "), (argv, err)
    return lines[0]


# ------------------------------------------------------------------ strategies
UNITS = {"length": "mm", "angle": "deg", "speed": "rpm", "time": "s", "ang_freq": "rad/s",
         "mass": "kg"}
num = st.floats(min_value=1e-3, max_value=1e3, allow_nan=False).map(lambda x: f"{x:.6g}")
word = st.text(alphabet=string.ascii_letters, min_size=1, max_size=8)


@st.composite
def garbage_quantity(draw, unit):
    """Text that is never one finite number followed by ``unit``'s dimension."""
    n = draw(num)
    return draw(st.sampled_from([
        f"{n}/0 {unit}", f"10**{draw(st.integers(300, 5000))} {unit}", f"nan {unit}",
        f"inf {unit}", f"-inf {unit}", f"1e{draw(st.integers(309, 999))} {unit}", unit,
        f"{draw(word)} {unit}", f"{n},{draw(st.integers(0, 99))} {unit}", f"[{n}] {unit}",
        f"{n} {n} {unit}", f"({n} {unit}", f"{n} {unit} + 1", f"{n} {unit}**2",
        f"{n} kg*m^5", "", "   ", f"{n}", f"{n} {draw(word)}zz",
        f"1e-{draw(st.integers(330, 999))} {unit}",
    ]))


def negative(unit):
    return num.map(lambda n: f"-{n} {unit}")


# option -> strategy of invalid values, per subcommand (cheap: refused before any run)
SIM = ["--duration", "2 s"]
CASES = {
    "analyze": {"--deviation": st.one_of(garbage_quantity("deg"),
                                         num.map(lambda n: f"{90 + float(n)} deg")),
                "--speed": st.one_of(garbage_quantity("rpm"), negative("rpm"),
                                     num.map(lambda n: f"{n} Hz"),
                                     num.map(lambda n: f"{1e4 * (1 + float(n))} rpm"))},
    "simulate": {"--duration": st.one_of(garbage_quantity("s"), negative("s"),
                                         st.just("0 s"), st.just("1e5 s")),
                 "--axial-mass": st.one_of(garbage_quantity("kg"), negative("kg"),
                                           st.just("0 kg"))},
    "critical": {"--tolerance": st.one_of(garbage_quantity("deg"), negative("deg"),
                                          st.just("0 deg"),
                                          num.map(lambda n: f"{1 + float(n)} deg"))},
    "map torsional": {"--tolerance": st.one_of(garbage_quantity("deg"), negative("deg"),
                                               st.just("0 deg")),
                      "--duration": st.one_of(garbage_quantity("s"), negative("s"),
                                              st.just("0 s"))},
}


def _argv(cmd, opt, value):
    argv = [*cmd.split(), opt, value]
    if cmd == "simulate" and opt != "--duration":
        argv += SIM
    if cmd.startswith("map"):
        argv += ["--quick", "--workers", "0"]
    return argv


option_cases = st.sampled_from([(c, o) for c, opts in CASES.items() for o in opts]).flatmap(
    lambda co: CASES[co[0]][co[1]].map(lambda v: _argv(co[0], co[1], v)))

frequency_text = st.one_of(num.map(lambda n: f"{n} 1/s"), num.map(lambda n: f"{n} /s"),
                           num.map(lambda n: f"{n} s^-1"), garbage_quantity("rad/s"),
                           num.map(lambda n: f"{1000 * (1 + float(n))} rad/s"),  # > MAX
                           num.map(lambda n: f"{160 * (1 + float(n))} Hz"))

toml_value = st.one_of(
    st.sampled_from(['"40 mm"', '"1/0 mm"', '"nan mm"', "0.08", "-1", '"5 deg"', "true", "[1]",
                     '"10**400 mm"', '"45 rpm"']),
    st.text(max_size=10).map(json.dumps))
toml_key = st.sampled_from(["r_E", "block_radius", "mu_p", "valve_friction", "colour", "alpha",
                            "deviation", "speed", "omega", "P", "l"])


def _check_invalid(argv):
    assert_refused(argv)


# ------------------------------------------------------------------ the fuzz


@FAST
@given(option_cases)
def test_fuzz_invalid_option_values_fast(argv):
    _check_invalid(argv)


@pytest.mark.slow
@SLOW
@given(option_cases)
def test_fuzz_invalid_option_values_many(argv):
    _check_invalid(argv)


def _frequency(value):
    for cmd in (["simulate", *SIM], ["critical", "--duration", "2 s"]):
        _check_invalid([*cmd, "--torsional-amplitude", "720 deg/s", "--torsional-frequency",
                        value])


@FAST
@given(frequency_text)
def test_fuzz_angular_frequency_text_fast(value):
    _frequency(value)


def _config(tmp_path_factory, body, cmd):
    d = tmp_path_factory.mktemp("cfg")
    f = d / "c.toml"
    if isinstance(body, bytes):
        f.write_bytes(body)
    else:
        f.write_text(body)
    rc, _out, err = run([*cmd, "--config", str(f)])
    assert "Traceback" not in err
    lines = [ln for ln in err.splitlines() if ln.strip() and "warning:" not in ln]
    assert rc in (0, 2), (body, rc, err)
    if rc == 2:
        assert len(lines) == 1, (body, err)
    return rc


@st.composite
def config_bodies(draw):
    kind = draw(st.sampled_from(["toml", "bytes", "text"]))
    if kind == "bytes":
        return draw(st.binary(max_size=40))
    if kind == "text":
        return draw(st.text(max_size=40))
    pairs = draw(st.lists(st.tuples(toml_key, toml_value), min_size=1, max_size=4))
    table = draw(st.sampled_from(["", "[design]\n", "[operation]\n", "[valves]\n"]))
    return table + "".join(f"{k} = {v}\n" for k, v in pairs)


@FAST
@given(config_bodies())
def test_fuzz_config_file_contents_never_traceback(tmp_path_factory, body):
    _config(tmp_path_factory, body, ["analyze", "--json"])


@pytest.mark.slow
@SLOW
@given(config_bodies())
def test_fuzz_config_file_contents_many(tmp_path_factory, body):
    _config(tmp_path_factory, body, ["analyze", "--json"])


@st.composite
def speed_files(draw):
    head = draw(st.sampled_from(["time_s,rpm", "time_ms,krpm", "time,speed", "t,rpm",
                                 "time_s,Hz", "time_s,furlong", "time_s", "time_s,rpm,x", ""]))
    rows = draw(st.lists(st.tuples(st.floats(allow_nan=True, allow_infinity=True, width=32),
                                   st.floats(allow_nan=True, allow_infinity=True, width=32)),
                         max_size=4))
    return head + "\n" + "".join(f"{a!r},{b!r}\n" for a, b in rows)


@FAST
@given(speed_files())
def test_fuzz_speed_file_contents_never_traceback(tmp_path_factory, body):
    f = tmp_path_factory.mktemp("spd") / "s.csv"
    f.write_text(body)
    rc, _out, err = run(["simulate", "--speed-file", str(f), "--duration", "0.2 s", "--json"])
    assert "Traceback" not in err
    assert rc in (0, 2), (body, err)
    if rc == 2:
        assert len([ln for ln in err.splitlines() if "warning:" not in ln]) == 1, err


# ------------------------------------------------------------------ one rule each


def test_files_that_are_not_readable_text(tmp_path):
    (tmp_path / "nonutf8.toml").write_bytes(b'block_radius = "40 mm"\n\xff\n')
    assert "does not exist" in assert_refused(["analyze", "--config", str(tmp_path / "no")])
    assert "not a regular file" in assert_refused(["analyze", "--config", str(tmp_path)])
    assert "not UTF-8" in assert_refused(["analyze", "--config",
                                          str(tmp_path / "nonutf8.toml")])
    assert "empty path" in assert_refused(["analyze", "--config", ""])
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)  # reading it would block for ever
    assert "not a regular file" in assert_refused(["analyze", "--config", str(fifo)])


def test_output_folders(tmp_path):
    f = tmp_path / "afile"
    f.write_text("x")
    for cmd in (["plot", "theory"], ["simulate", *SIM], ["reproduce", "--quick"],
                ["map", "torsional", "--quick", "--workers", "0"]):
        assert "existing file" in assert_refused([*cmd, "--out", str(f)])
        assert "empty path" in assert_refused([*cmd, "--out", ""])
        assert "cannot be created" in assert_refused([*cmd, "--out", str(f / "sub")])


@pytest.mark.parametrize("argv, words", [
    (["critical", "--set", "deviation=5 deg"], "deviation does not apply to 'mvds critical'"),
    (["map", "torsional", "--set", "alpha=5 deg"], "alpha does not apply to 'mvds map'"),
    (["plot", "theory", "--set", "speed=120 rpm"], "speed does not apply to 'mvds plot'"),
    (["reproduce", "--set", "deviation=5 deg"], "does not apply to 'mvds reproduce'"),
    (["map", "torsional", "--resume"], "--resume needs --out"),
    (["analyze", "--set", "r_E=40 mm", "--set", "block_radius=41 mm"], "given twice"),
    (["analyze", "--deviation", "5 deg", "--set", "alpha=6 deg"], "given twice"),
    (["map", "torsional", "--study", "x.toml"], "only for 'mvds map study'"),
    (["map", "torsional", "--chunk", "0"], "--chunk 0"),
    (["map", "torsional", "--chunk", "3_2"], "--chunk: '3_2' is not an integer"),
    (["map", "study", "--study", str(STUDY), "--speed", "80 rpm"],
     "--speed does not apply to 'mvds map study'"),
    (["map", "study", "--study", str(STUDY), "--quick"],
     "--quick does not apply to 'mvds map study'"),
    (["map", "study", "--study", str(STUDY), "--duration", "70 s"],
     "horizon = 70 s is not allowed: the drill string's speed is simulated for 60"),
    (["drillstring", "--surface-speed=-60 rpm"],
     "--surface-speed = -60 r/min is not allowed: must be > 0"),
    (["critical", "--drillstring", STRING, "--surface-speed", "60"],
     "--surface-speed: '60' has no unit"),
    (["critical", "--drillstring", STRING, "--surface-speed", "60 rpm",
      "--duration", "100 s"], "duration = 100 s is not allowed: the drill string's speed is "
                              "simulated for 80"),
    (["well", "--formation-tendency", "1 deg/30 m", "--tool-build", "3 deg/30 m",
      "--drillstring", STRING, "--surface-speed", "60 rpm",
      "--steering-window", "2 s"], "shorter than one stick-slip cycle of the drill string"),
    (["map", "torsional", "--workers", "-1"], "--workers: -1 is not allowed"),
    (["simulate", "--torsional-amplitude", "720 deg/s"], "--torsional-frequency is required"),
])
def test_options_that_do_not_apply_are_refused(argv, words):
    assert words in assert_refused(argv)


def test_config_alias_and_name_twice_and_operation_in_wrong_subcommand(tmp_path):
    f = tmp_path / "dup.toml"
    f.write_text('[operation]\nalpha = "5 deg"\ndeviation = "6 deg"\n')
    assert "deviation given twice" in assert_refused(["analyze", "--config", str(f)])
    f.write_text('[operation]\ndeviation = "6 deg"\n')
    assert "does not apply to 'mvds critical'" in assert_refused(["critical", "--config",
                                                                  str(f)])
    # --set overrides the config file (not a duplicate)
    f.write_text('r_E = "40 mm"\n')
    rc, out, _err = run(["analyze", "--json", "--config", str(f), "--set",
                         "block_radius=41 mm"])
    assert rc == 0 and json.loads(out)["design"]["block_radius"] == pytest.approx(0.041)


def test_torsional_frequency_in_inverse_seconds_is_refused_and_hz_is_converted():
    msg = assert_refused(["simulate", *SIM, "--torsional-amplitude", "720 deg/s",
                          "--torsional-frequency", "18 1/s"])
    assert "rad/s" in msg and "Hz" in msg
    rc, out, _ = run(["simulate", "--json", "--duration", "0.5 s", "--torsional-amplitude",
                      "720 deg/s", "--torsional-frequency", "2 Hz"])
    assert rc == 0
    assert json.loads(out)["inputs"]["torsional"][0]["frequency"] == pytest.approx(4 * math.pi)


def test_speed_file_headers_are_read_through_the_unit_parser(tmp_path):
    f = tmp_path / "s.csv"
    # 0.1 krpm = 100 r/min = 100 * 2 pi / 60 rad/s; 1500 ms = 1.5 s
    f.write_text("time_ms,krpm\n0,0.1\n1500,0.12\n")
    rc, out, _ = run(["simulate", "--json", "--duration", "0.5 s", "--speed-file", str(f)])
    assert rc == 0
    prof = json.loads(out)["inputs"]["profile"]
    assert prof["times"] == pytest.approx([0.0, 1.5])
    assert prof["speeds"] == pytest.approx([100 * 2 * math.pi / 60, 120 * 2 * math.pi / 60])
    for body, words in [("time_s,rpm\n0,-100\n", "must be >= 0"),
                        ("time_s,rpm\n0,1e300\n", "10000 r/min"),
                        ("time_s,Hz\n0,2\n", "must name its unit"),
                        ("time,rpm\n0,2\n", "must name its unit"),
                        ("time_s,rpm\n0,nan\n", "not finite")]:
        f.write_text(body)
        assert words in assert_refused(["simulate", *SIM, "--speed-file", str(f)])


def test_simulate_text_names_the_speed_file(tmp_path):
    f = tmp_path / "s.csv"
    f.write_text("time_s,rpm\n0,0\n1,120\n")
    rc, out, _ = run(["simulate", "--duration", "0.5 s", "--speed-file", str(f)])
    assert rc == 0
    assert "shell speed 0 rad/s" not in out and f"shell speed from {f}" in out
    assert "12.57 rad/s" in out  # the file's top speed, 120 r/min


def _study(tmp_path, body):
    f = tmp_path / "study.toml"
    f.write_text(body)
    return ["map", "study", "--study", str(f), "--workers", "0", "--duration", "2 s"]


@pytest.mark.parametrize("body, words", [
    ('[grid]\nr_E = { start = "38 mm", stop = "42 mm", num = 2.7 }\n', "num = 2.7"),
    ('[grid]\nr_E = ["40 mm"]\n[operation]\ndeviation = "5 deg"\n',
     "'deviation' does not apply to a study"),
    ('[grid]\nr_E = ["40 mm", "41 mm"]\n[torsional]\namplitude = "720 deg/s"\n',
     "give the torsional frequency"),
    ('[grid]\nr_E = ["40 mm"]\nblock_radius = ["41 mm"]\n', "given twice"),
    ('[grid]\nr_E = ["40 mm"]\n[design]\nblock_radius = "41 mm"\n', "both swept"),
    ('[grid]\nr_E = { start = "38 mm", stop = "42 mm", num = 100000000 }\n', "100000 points"),
    ('[grid]\nspeed = ["-5 rpm"]\n', "speed = -0.523599 rad/s (-5 rpm) is not allowed"),
    ('[grid]\nr_E = ["40 mm"]\n[torsional]\namplitude = "720 deg/s"\nfrequency = "18 1/s"\n',
     "ambiguous"),
])
def test_study_rules(tmp_path, body, words):
    assert words in assert_refused(_study(tmp_path, body))


def test_map_with_no_critical_angle_says_so_with_valid_json(tmp_path):
    """At zero shell speed the block never rotates: no critical angle anywhere. The summary
    counts the NaN points, writes null (valid JSON) and exits non-zero."""
    argv = _study(tmp_path, '[grid]\nspeed = ["0 rpm"]\nr_E = ["40 mm", "41 mm"]\n')
    rc, out, err = run([*argv, "--json"])
    assert rc == 3
    summary = json.loads(out, parse_constant=lambda c: pytest.fail(f"{c} in JSON"))
    assert summary["points"] == 2 and summary["points_without_critical_angle"] == 2
    assert summary["critical_deviation_deg_min"] is None
    assert len(err.strip().splitlines()) == 1 and "none of the 2 points" in err


grid_value = st.one_of(
    st.sampled_from(['["40 mm"]', '["1/0 mm"]', '["nan mm"]', '[]', '"40 mm"', "[1, 2]",
                     '{ start = "38 mm", stop = "42 mm", num = 2.5 }',
                     '{ start = "38 mm", stop = "42 mm", num = -1 }',
                     '{ start = "38 mm", stop = "42 mm", num = "2" }',
                     '{ start = "38 mm", num = 2 }', '["-5 rpm"]', '["1e9 rpm"]']),
    st.text(max_size=8).map(lambda t: f"[{json.dumps(t)}]"))
study_table = st.sampled_from(['[operation]\ndeviation = "5 deg"\n',
                               '[torsional]\namplitude = "720 deg/s"\n',
                               '[torsional]\nfrequency = "18 1/s"\namplitude = "1 rad/s"\n',
                               '[axial]\namplitude = "nan mm"\nfrequency = "50 rad/s"\n',
                               '[design]\nr_E = "40 mm"\nblock_radius = "41 mm"\n',
                               '[colour]\nx = 1\n', 'grid = 3\n', ""])


@st.composite
def invalid_studies(draw):
    """Study files with at least one broken rule (so nothing is computed)."""
    keys = draw(st.lists(st.sampled_from(["r_E", "block_radius", "speed", "alpha", "colour",
                                          "mu_p", "P"]), min_size=0, max_size=3))
    body = "[grid]\n" + "".join(f"{k} = {draw(grid_value)}\n" for k in keys)
    broken = draw(study_table.filter(bool))
    return (broken + body) if broken.startswith("grid") else (body + broken)


@FAST
@given(invalid_studies())
def test_fuzz_invalid_study_files(tmp_path_factory, body):
    f = tmp_path_factory.mktemp("study") / "s.toml"
    f.write_text(body)
    assert_refused(["map", "study", "--study", str(f), "--workers", "0", "--duration", "1 s"])


@pytest.mark.slow
@SLOW
@given(invalid_studies())
def test_fuzz_invalid_study_files_many(tmp_path_factory, body):
    test_fuzz_invalid_study_files.hypothesis.inner_test(tmp_path_factory, body)


# ------------------------------------------------------------------ the explorer's form fields
# (issue 23): what is typed into the page goes through the CLI's parsers and is refused with
# their errors, never a traceback; a map path opens only a file inside the data folder.

field_text = st.one_of(st.text(max_size=30), num.map(lambda n: f"{n} mm"),
                       st.sampled_from(["45", "1/0 mm", "nan deg", "1e400 rpm", "-3 deg",
                                        "120 1/s", "  ", "7 deg 3", "\x00", "١٢ mm"]))


def _explorer_errors():
    from mvds.errors import CLIError, MvdsError
    from mvds.units import UnitError

    return (MvdsError, CLIError, UnitError)


@FAST
@given(st.sampled_from(["block_radius", "valve_pressure", "valve_friction", "damping",
                        "valve_static_friction", "valve_static_friction_ratio",
                        "block_density"]), field_text)
def test_fuzz_explorer_design_fields(field, text):
    from mvds import explore

    design, error, _warns = explore.parse_design({field: text})
    assert (design is None) == (error is not None)
    assert error is None or error.strip()


@FAST
@given(st.sampled_from(["deviation", "speed", "torsional_amplitude", "torsional_frequency",
                        "torsional_phase", "axial_amplitude", "axial_frequency",
                        "axial_phase", "duration", "surface_speed"]), field_text,
       st.sampled_from(["coulomb", "stribeck", "karnopp", "nonsense"]))
def test_fuzz_explorer_run_fields(field, text, friction):
    from mvds import explore

    try:
        explore.parse_run({field: text, "friction": friction})
    except _explorer_errors() as exc:
        assert str(exc).strip()


_DATA = {}


def _data_dir(tmp_path_factory):
    if "dir" not in _DATA:
        root = tmp_path_factory.mktemp("explorer_maps")
        (root / "data" / "sub").mkdir(parents=True)
        (root / "data" / "sub" / "m.nc").write_text("x")
        (root / "outside.nc").write_text("x")
        (root / "data" / "out.nc").symlink_to(root / "outside.nc")
        _DATA["dir"] = root / "data"
    return _DATA["dir"]


@FAST
@given(st.one_of(st.text(max_size=40), st.lists(st.sampled_from(
    ["..", ".", "sub", "m.nc", "out.nc", "outside.nc", "", "/", "~", "etc", "passwd"]),
    max_size=6).map("/".join)))
def test_fuzz_explorer_map_path(tmp_path_factory, text):
    from mvds import explore
    from mvds.parameters import ParameterError

    data = _data_dir(tmp_path_factory)
    try:
        path = explore.open_map_path(text, data)
    except ParameterError as exc:
        assert str(exc) == explore.MAP_PATH_REFUSED.format(text=text.strip())
    else:
        assert path.is_relative_to(data.resolve()) and path.is_file()
        assert path == (data / "sub" / "m.nc").resolve()


def _a_valid_timeout(text):
    from mvds import units

    try:
        return units.parse(text, "s", "t") >= 1.0  # would start a server
    except Exception:
        return False


@FAST
@given(st.one_of(
    st.ip_addresses(v=4).map(str).filter(lambda h: not h.startswith("127.")).map(
        lambda h: ["--host", h]),
    st.integers(-10**6, 0).map(lambda n: ["--max-sessions", str(n)]),
    st.integers(65, 10**6).map(lambda n: ["--max-workers", str(n)]),
    st.floats(-1e3, 0.999).map(lambda t: ["--idle-timeout", f"{t:.3g} s"]),
    field_text.filter(lambda t: not _a_valid_timeout(t)).map(lambda t: ["--idle-timeout",
                                                                         t])))
def test_fuzz_explorer_server_options(argv):
    assert_refused(["explore", "--no-browser", *argv])


@pytest.mark.parametrize(("argv", "start"), [
    (["critical", "--tolerance", "x deg"], "mvds: error: --tolerance: cannot read 'x deg'"),
    (["critical", "--tolerance", "5 deg"], "mvds: error: --tolerance: tolerance = "),
    (["map", "torsional", "--quick", "--tolerance", "5 mm"],
     "mvds: error: --tolerance: '5 mm' has dimension"),
])
def test_a_search_option_is_named_once(argv, start):
    line = assert_refused(argv)
    assert line.startswith(start) and line.count("tolerance:") == 1, line


def test_the_ratio_example_is_a_ratio():
    line = assert_refused(["analyze", "--set", "mu_s/mu_d=1.2 mm"])
    assert "e.g. '1.25'" in line


def test_a_design_horizon_past_its_drill_string_is_refused_before_any_work(tmp_path):
    import shutil

    shutil.copy(STRING, tmp_path / "drillstring.toml")
    spec = pathlib.Path(STRING).with_name("design_drives.toml").read_text()
    f = tmp_path / "d.toml"
    f.write_text(spec + '\n[search]\nhorizon = "60 s"\n')
    line = assert_refused(["design", "--spec", str(f), "--quick"])
    assert "[search] / [[drive]] 2: horizon = 60 s is not allowed" in line
