"""explore.py: the design explorer's parsing, export, figures and jobs, without a browser.

The browser itself is driven in tests/browser. Here: the page's messages are the CLI's, the
exported TOML reads back through the CLI's loader to the same design, the block mass is the
closed form of Eq. (15), a saved map opens with hover values, and a job in the worker process
finishes or is cancelled.
"""

import math
import time

import numpy as np
import pytest

import mvds
from mvds import analytic, explore
from mvds.cli import main
from mvds.parameters import Design, load_toml
from mvds.search import critical_deviation


def _cli_line(argv, capsys, prefix="mvds: error: ") -> str:
    capsys.readouterr()
    main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    hits = [e for e in err if e.startswith(prefix)]
    assert len(hits) == 1, err
    return hits[0].removeprefix(prefix)


def test_block_mass_is_the_semicircle_of_eq15():
    d = Design(block_radius=0.045, block_length=0.8, block_density=8000.0)
    # a half cylinder of radius r_E and length l: m = rho l pi r_E^2 / 2
    assert analytic.block_mass(d) == pytest.approx(8000.0 * 0.8 * math.pi * 0.045**2 / 2,
                                                  rel=1e-14)


def test_design_toml_reads_back_through_the_cli_loader(tmp_path):
    d = Design(block_radius=0.045, valve_pressure=1.2e6, valve_friction=0.07,
               valve_static_friction=0.09, damping=2e-3, mud_viscosity=0.025,
               block_density=8123.456789)
    path = tmp_path / "d.toml"
    path.write_text(explore.design_toml(d, deviation=math.radians(7.0), speed=12.56))
    design_map, op_map = load_toml(path)
    back = Design.from_mapping(design_map)
    assert back.to_dict() == pytest.approx(d.to_dict(), rel=1e-13)
    assert mvds.Operation.parse_value("deviation", op_map["deviation"])[1] == pytest.approx(
        math.radians(7.0), rel=1e-13)
    assert mvds.Operation.parse_value("speed", op_map["speed"])[1] == pytest.approx(12.56,
                                                                                    rel=1e-13)


@pytest.mark.parametrize("field,text", [("block_radius", "45"), ("block_radius", "-3 mm"),
                                        ("block_radius", "60 mm"), ("valve_pressure", "1 m"),
                                        ("mu_s", "0.05")])
def test_refused_values_show_the_cli_message(field, text, capsys):
    name = Design.spec(field).name
    design, error, _warns = explore.parse_design({name: text})
    assert design is None
    assert error == _cli_line(["analyze", "--set", f"{field}={text}"], capsys)


def test_out_of_range_values_show_the_range_warning(capsys):
    design, error, warns = explore.parse_design({"valve_radius": "25 mm"})
    assert error is None and design.valve_radius == pytest.approx(0.025)
    assert warns == [_cli_line(["analyze", "--set", "valve_radius=25 mm"], capsys,
                               prefix="mvds: warning: ")]


def test_run_inputs_refused_like_the_cli(capsys):
    with pytest.raises(Exception) as exc:
        explore.parse_run({"torsional_amplitude": "720 deg/s"})
    assert str(exc.value) == _cli_line(["simulate", "--torsional-amplitude", "720 deg/s"],
                                       capsys)
    with pytest.raises(Exception) as exc:
        explore.parse_run({"deviation": "100 deg"})
    assert str(exc.value) == _cli_line(["simulate", "--deviation", "100 deg"], capsys)
    s = explore.parse_run({"deviation": "3 deg", "speed": "120 rpm", "axial_amplitude": "4 mm",
                           "axial_frequency": "50 rad/s", "duration": "5 s"})
    assert s["deviation"] == pytest.approx(math.radians(3.0))
    assert s["speed"] == pytest.approx(4 * math.pi)
    assert (s["axial"].amplitude, s["axial"].frequency) == pytest.approx((0.004, 50.0))
    assert s["solver"].duration == 5.0 and s["torsional"] is None


def test_drill_string_input_is_read_like_the_cli(capsys):
    from mvds.drillstring.term import DrillStringSpeed

    f = "examples/drillstring.toml"
    s = explore.parse_run({"speed": "", "surface_speed": "60 rpm"}, drillstring=f)
    assert isinstance(s["profile"], DrillStringSpeed) and s["speed"] is None
    assert s["profile"].surface_speed == pytest.approx(2 * math.pi)
    with pytest.raises(Exception) as exc:
        explore.parse_run({"speed": ""}, drillstring=f)
    assert str(exc.value) == _cli_line(["simulate", "--drillstring", f], capsys)
    with pytest.raises(Exception, match="clear the shell speed"):
        explore.parse_run({"speed": "120 rpm", "surface_speed": "60 rpm"}, drillstring=f)


def test_cli_explore_refuses_a_bad_port(capsys):
    assert main(["explore", "--port", "0", "--no-browser"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--port 0: must be 1-65535" in err


@pytest.fixture
def explorer():
    ex = explore.Explorer()
    yield ex
    ex.close()


def test_page_shows_eq11_for_the_typed_design(explorer):
    explorer.fields["block_radius"].value = "45 mm"
    ref = math.degrees(analytic.alpha_c(Design(block_radius=0.045)))
    assert f'id="mvds-out-alpha_c" data-si="{analytic.alpha_c(explorer.design)!r}"' in (
        explorer.readout.object)
    assert f">{ref:.4f} deg<" in explorer.readout.object
    explorer.fields["block_radius"].value = "45 cm"  # larger than the shell: refused
    assert "the block must fit inside the shell" in explorer.design_status.object
    assert explorer.design.block_radius == 0.045  # the last valid design stays
    assert f">{ref:.4f} deg<" in explorer.readout.object


def _map_file(tmp_path):
    from mvds.sweep import _dataset

    A = np.radians([0.0, 240.0, 480.0])
    B = np.array([2.0, 10.0])
    crit = np.radians(np.array([7.0, 6.9, 6.5, 6.4, 5.9, np.nan]))
    res = {"critical": crit, "lower": crit - 1e-5, "upper": crit + 1e-5,
           "transitions": np.ones(6), "simulations": np.full(6, 20.0), "horizon": 20.0,
           "tolerance": 1e-4}
    ds = _dataset(res, ("amplitude", "frequency"),
                  [("amplitude", A, "rad/s", "torsional amplitude A (Eq. 33)"),
                   ("frequency", B, "rad/s", "torsional frequency B (Eq. 33)")],
                  {"map": "torsional"})
    path = tmp_path / "m.nc"
    ds.to_netcdf(path, engine="scipy")
    return path, crit


def test_saved_map_opens_with_hover_values(tmp_path):
    path, crit = _map_file(tmp_path)
    explorer = explore.Explorer(data_dir=tmp_path)  # opens files by name from this folder
    try:
        _open_and_check(explorer, path, crit, tmp_path)
    finally:
        explorer.close()


def _open_and_check(explorer, path, crit, tmp_path):
    from bokeh.models import HoverTool

    explorer.map_path.value = str(path)
    explorer.open_map(upload=False)
    fig = explorer.map_pane.object
    assert any(isinstance(t, HoverTool) for t in fig.tools)
    src = fig.renderers[0].data_source.data
    np.testing.assert_allclose(src["z"], np.degrees(crit), rtol=1e-12)  # rad -> deg
    np.testing.assert_allclose(sorted(set(src["x"])), [0.0, 240.0, 480.0])  # deg/s
    assert "mvds-map-ok" in explorer.map_status.object
    explorer.map_file.value = path.read_bytes()  # the same file uploaded
    explorer.map_file.filename = "m.nc"
    explorer.open_map(upload=True)
    np.testing.assert_allclose(explorer.map_pane.object.renderers[0].data_source.data["z"],
                               np.degrees(crit), rtol=1e-12)
    bad = tmp_path / "bad.nc"
    bad.write_text("not netcdf")
    explorer.map_path.value = "bad.nc"  # a name relative to the data folder
    explorer.open_map(upload=False)
    assert "not a NetCDF map in the server&#x27;s data folder" in explorer.map_status.object


def _wait(explorer, done, timeout=180.0):
    deadline = time.monotonic() + timeout
    while not done():
        assert time.monotonic() < deadline, "the job did not finish"
        explorer.poll()
        time.sleep(0.1)


def test_simulation_runs_in_the_worker_and_a_search_cancels(explorer):
    explorer.fields["block_radius"].value = "45 mm"
    explorer.run_inputs["deviation"].value = "3 deg"
    d = explorer.design
    assert analytic.motion_state(d, math.radians(3.0), 4 * math.pi).rotates  # state 1
    explorer.run_simulation()
    assert explorer.sim_run.disabled and not explorer.sim_cancel.disabled
    _wait(explorer, lambda: "simulate" not in explorer.jobs.values())
    assert 'id="mvds-sim-outcome" data-kind="rotates"' in explorer.sim_result.object
    explorer.run_critical()
    proc = explorer.worker.proc
    assert proc.is_alive()
    explorer.cancel("critical")
    assert not proc.is_alive() and explorer.worker.proc is None
    assert "cancelled" in explorer.crit_status.object and not explorer.crit_run.disabled


@pytest.mark.slow
def test_search_on_the_page_is_the_library_search(explorer):
    explorer.run_inputs["speed"].value = "120 rpm"
    explorer.run_critical()
    _wait(explorer, lambda: "critical" not in explorer.jobs.values(), timeout=600.0)
    ref = critical_deviation(Design(), 4 * math.pi)
    assert f"{math.degrees(ref.critical_deviation):.4f} deg" in explorer.crit_result.object
    assert explorer.crit_progress.value == 100


def test_speed_file_upload_is_read_like_speed_file(explorer):
    explorer.speed_file.value = b"time_s,rpm\n0,0\n5,120\n"
    explorer.run_inputs["speed"].value = ""
    s = explorer._run_spec()
    np.testing.assert_allclose(s["profile"].times, [0.0, 5.0])
    np.testing.assert_allclose(s["profile"].speeds, [0.0, 4 * math.pi])  # 120 rpm
    assert s["speed"] == 0.0  # the file gives the whole speed, as with the CLI
    explorer.speed_file.value = b"time_s,furlongs\n0,1\n"
    with pytest.raises(Exception, match="must name its unit"):
        explorer._run_spec()


def test_figures_export_as_png(explorer):
    for key in ("fig02_theta_c", "fig04_alpha_crit_vs_speed", "fig05_sensitivity"):
        assert explore.png_bytes(explorer._figs[key]).read(8) == b"\x89PNG\r\n\x1a\n"


def test_cli_explore_port_in_use_is_one_line():
    import socket
    import subprocess
    import sys

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        res = subprocess.run([sys.executable, "-m", "mvds.cli", "explore", "--no-browser",
                              "--port", str(port)], capture_output=True, text=True, timeout=120)
    assert res.returncode == 2
    assert res.stderr.startswith(f"mvds: error: cannot serve on 127.0.0.1:{port}: ")
    assert res.stderr.count("\n") == 1


def test_the_running_status_says_when_the_engine_compiles(monkeypatch):
    """On a cold numba cache the first simulation compiles the engine (about a minute): the
    page says so while it runs, as the CLI does (issue 22)."""
    from mvds import _jit, _notice, explore

    monkeypatch.setattr(_jit, "cache_is_warm", lambda dispatchers: False)
    assert _notice.engine_cold() is True
    assert "compiling the simulation engine, once per installation" in explore._compiling_note()
    monkeypatch.setattr(_jit, "cache_is_warm", lambda dispatchers: True)
    assert _notice.engine_cold() is False
    monkeypatch.setattr(_jit, "cache_is_warm", lambda dispatchers: None)  # cannot ask
    assert _notice.engine_cold() is False


def test_the_explorer_takes_mu_s_as_a_ratio():
    design, error, _w = explore.parse_design({"valve_friction": "0.12",
                                              "valve_static_friction": "0.1",
                                              "valve_static_friction_ratio": "1.25"})
    assert error is None and design.valve_static_friction == pytest.approx(0.15)
    design, error, _w = explore.parse_design({"valve_static_friction_ratio": "0.5"})
    assert design is None and "within 1 .. 100" in error
    design, error, _w = explore.parse_design({"valve_static_friction_ratio": "  "})
    assert error is None and design.valve_static_friction == pytest.approx(0.1)  # Table 2
