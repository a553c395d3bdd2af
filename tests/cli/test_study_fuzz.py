"""The study commands refuse every bad input in one line, exit 2, before any work (issue 23
item 7): a property-based fuzz of ``design``, ``sensitivity``, ``uncertainty`` and ``startup``
over their options and of the spec files over random mutations of a valid spec (bad values
and units, unknown keys and tables, deep nesting, broken syntax, swapped ranges, bytes that
are not UTF-8, over-long values). Every generated input is invalid by construction; nothing
may be announced (stdout stays empty) and no traceback shown.
"""

import json

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.cli.test_robustness import run

FAST = settings(max_examples=40, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow,
                                       HealthCheck.function_scoped_fixture])
SLOW = settings(max_examples=400, deadline=None,
                suppress_health_check=[HealthCheck.too_slow,
                                       HealthCheck.function_scoped_fixture])


def refused_before_work(argv):
    """The input is refused: exit 2, one ``mvds: error:`` line, nothing announced."""
    rc, out, err = run(argv)
    lines = [ln for ln in err.splitlines() if ln.strip() and "warning:" not in ln]
    assert "Traceback" not in err, (argv, err)
    assert rc == 2, (argv, rc, out, err)
    assert len(lines) == 1 and lines[0].startswith("mvds: error: "), (argv, err)
    assert out == "", (argv, out)  # refused before the announcement: no work started
    return lines[0]


# ------------------------------------------------------------------ valid skeletons
SKELETONS = {
    "sensitivity": {"output": {"quantity": '"alpha_c"'},
                    "ranges": {"valve_friction": "[0.06, 0.10]",
                               "block_radius": '["36 mm", "44 mm"]'}},
    "uncertainty": {"output": {"quantity": '"alpha_c"', "threshold": '"7 deg"'},
                    "distributions": {"valve_friction": '{ distribution = "uniform", '
                                                        'low = 0.06, high = 0.10 }'}},
    "design": {"requirement": {"max_critical_deviation": '"6 deg"',
                               "speeds": '["120 rpm"]'},
               "bounds": {"block_radius": '["30 mm", "46 mm"]'},
               "search": {"model": '"alpha_crit"', "population": "4"},
               "uncertain": {"valve_friction": "[0.06, 0.10]"},
               "fixed": {"valve_static_friction": "0.12"},
               "constraints": {"max_block_mass": '"40 kg"'},
               "objective": {"minimize": '"block_mass"'}},
}
#: Values that no key of the skeletons accepts.
BAD_VALUES = ['"1/0 mm"', '"nan deg"', '"inf"', "[]", "{}", "true", '"1e400 deg"', "-1",
              '"-5 rpm"', json.dumps("9" * 300), '"10**400 mm"', '"40 furlong"', '""',
              '"12 mm mm"', "[[1, 2], [3]]", '{ distribution = "cauchy" }', '"0x10 mm"']


def _render(tables: dict) -> str:
    return "".join(f"[{t}]\n" + "".join(f"{k} = {v}\n" for k, v in kv.items()) + "\n"
                   for t, kv in tables.items())


@st.composite
def bad_specs(draw, command):
    """A valid spec of ``command`` with one mutation that breaks it (as text or bytes)."""
    tables = {t: dict(kv) for t, kv in SKELETONS[command].items()}
    kind = draw(st.sampled_from(["value", "key", "table", "deep", "deep_table", "syntax",
                                 "swap", "bytes", "long", "duplicate"]))
    t = draw(st.sampled_from(sorted(tables)))
    k = draw(st.sampled_from(sorted(tables[t])))
    if kind == "value":
        tables[t][k] = draw(st.sampled_from(BAD_VALUES))  # also where a name is wanted
    elif kind == "key":
        tables[t][draw(st.sampled_from(["colour", "radius", "speeed", "max_critical"]))] = "1"
    elif kind == "table":
        tables[draw(st.sampled_from(["colour", "Output", "range", "searchh"]))] = {"x": "1"}
    elif kind == "deep":
        depth = draw(st.integers(40, 2000))
        tables[t][k] = "[" * depth + "1" + "]" * depth
    elif kind == "deep_table":
        depth = draw(st.integers(40, 400))
        return _render(tables) + "[" + ".".join(["a"] * depth) + "]\nx = 1\n"
    elif kind == "syntax":
        return _render(tables) + draw(st.sampled_from(["= = =\n", 'x = "open\n', "[t\n",
                                                       "x = 1 2\n", "[[]]\n"]))
    elif kind == "swap":
        if command == "uncertainty":
            tables["distributions"]["valve_friction"] = ('{ distribution = "uniform", '
                                                         'low = 0.10, high = 0.06 }')
        elif command == "sensitivity":
            tables["ranges"]["block_radius"] = '["44 mm", "36 mm"]'
        else:
            tables["bounds"]["block_radius"] = '["46 mm", "30 mm"]'
    elif kind == "bytes":
        return _render(tables).encode() + draw(st.binary(min_size=1, max_size=8).map(
            lambda b: b"\xff" + b))
    elif kind == "long":
        tables[t][k] = json.dumps("1" * draw(st.integers(201, 5000)) + " mm")
    else:
        return _render(tables) + f"[{t}]\n{k} = 1\n"
    return _render(tables)


def _spec_file(tmp_path_factory, body):
    f = tmp_path_factory.mktemp("spec") / "s.toml"
    (f.write_bytes if isinstance(body, bytes) else f.write_text)(body)
    return str(f)


def _check_spec(tmp_path_factory, command, body):
    refused_before_work([command, "--spec", _spec_file(tmp_path_factory, body)])


@pytest.mark.parametrize("command", sorted(SKELETONS))
def test_the_skeletons_are_valid(tmp_path_factory, command):
    """The fuzz breaks valid specs: the unbroken ones run (small, closed forms)."""
    extra = {"sensitivity": ["--samples", "8"], "uncertainty": ["--samples", "32"],
             "design": []}[command]
    rc, _out, err = run([command, "--spec",
                         _spec_file(tmp_path_factory, _render(SKELETONS[command])),
                         *extra, "--json"])
    assert rc == 0, err


@FAST
@given(st.sampled_from(sorted(SKELETONS)).flatmap(
    lambda c: bad_specs(c).map(lambda b: (c, b))))
def test_fuzz_bad_spec_files(tmp_path_factory, case):
    _check_spec(tmp_path_factory, *case)


@pytest.mark.slow
@SLOW
@given(st.sampled_from(sorted(SKELETONS)).flatmap(
    lambda c: bad_specs(c).map(lambda b: (c, b))))
def test_fuzz_bad_spec_files_many(tmp_path_factory, case):
    _check_spec(tmp_path_factory, *case)


# ------------------------------------------------------------------ options
GARBAGE_INT = ["x", "-1", "1.5", "1e3", "", "0x10", "9" * 400, "nan", "2**70", "1_0"]
OPTIONS = {
    "sensitivity": {"--samples": [*GARBAGE_INT, "0", "1", "3", "1024000000"],
                    "--seed": ["x", "-1", "1.5", "2" * 30],
                    "--workers": ["x", "-1", "100000"],
                    "--resamples": ["x", "5", "1000000000", "-1"],
                    "--max-evaluations": ["x", "0", "-1", "1e9"],
                    "--method": ["foo", ""], "--nan-policy": ["keep", ""],
                    "--scheduler": ["", "garbage", "tcp://"],
                    "--set": ["r_E", "r_E=", "colour=1", "r_E=40", "r_E=1/0 mm",
                              "r_E=40 mm"]},  # r_E is in the spec's [ranges]: ignored
    "uncertainty": {"--samples": [*GARBAGE_INT, "0", "1", "2", "1000", "17179869184"],
                    "--replicates": ["x", "1", "-1", "0", "1e3", "1073741824"],
                    "--sampler": ["foo", ""], "--seed": ["x", "-1"],
                    "--workers": ["x", "-1", "100000"],
                    "--max-evaluations": ["x", "0", "-1"],
                    "--set": ["mu_p=0.08", "valve_friction=0.07"]},  # in [distributions]
    "design": {"--workers": ["x", "-1", "100000"], "--scheduler": ["", "garbage"]},
    "startup": {"--ramp-time": ["x", "-1 s", "1 m", "nan s", "1e9 s", ""],
                "--static-friction-points": ["x", "-1", "1e9", "1000000000"],
                "--static-friction-range": ["0.2", "x"],
                "--tolerance": ["x", "0 deg", "5 deg", "-1 deg"],
                "--settling-time": ["x", "-1 s", "0 s", "1e9 s"]},
}
SPECS = {"sensitivity": "examples/sensitivity_tolerance.toml",
         "uncertainty": "examples/uncertainty_friction.toml",
         "design": "examples/design_spec.toml"}


def _option_argv(command, option, value):
    argv = [command]
    if command in SPECS:
        argv += ["--spec", SPECS[command]]
    if option == "--static-friction-range":
        return [*argv, option, value, "0.1"]
    if command == "design" and option == "--workers":
        return [*argv, option, value]
    return [*argv, option, value]


option_cases = st.sampled_from([(c, o) for c, opts in OPTIONS.items() for o in opts]).flatmap(
    lambda co: st.sampled_from(OPTIONS[co[0]][co[1]]).map(
        lambda v: _option_argv(co[0], co[1], v)))


@FAST
@given(option_cases)
def test_fuzz_bad_study_options(argv):
    refused_before_work(argv)


@pytest.mark.slow
@settings(max_examples=300, deadline=None)
@given(option_cases)
def test_fuzz_bad_study_options_many(argv):
    refused_before_work(argv)


def test_every_bad_option_value_is_refused_before_work():
    """Not a sample: every listed (command, option, value), each refused before any work."""
    n = 0
    for command, opts in OPTIONS.items():
        for option, values in opts.items():
            for v in values:
                refused_before_work(_option_argv(command, option, v))
                n += 1
    assert n >= 95  # the count reported in the closing note
