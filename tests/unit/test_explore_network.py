"""The explorer on a network (issue 23, item 6), without a server: the checks of the server
options, the addresses it names and accepts in the ``Host`` header, the map tab's path rule
(files only under ``--data-dir``, one message for every refusal), the caps on sessions and
worker processes, the lazy worker and the reaping of idle sessions.

The running server (hostile requests, the process count) is tested in
tests/cli/test_explore_network_cli.py.
"""

import html
import ipaddress
import math
import os
import time

import pytest

from mvds import explore
from mvds.parameters import ParameterError


@pytest.fixture
def settings(monkeypatch):
    """The server settings, restored after the test."""
    s = explore._SETTINGS
    for name in ("max_sessions", "max_workers", "idle_timeout", "data_dir"):
        monkeypatch.setattr(s, name, getattr(s, name))
    return s


# ------------------------------------------------------------------ options and addresses


@pytest.mark.parametrize("host", ["127.0.0.1", "127.8.9.10", "::1", "[::1]", "localhost",
                                  "LocalHost"])
def test_loopback_addresses_need_no_flag(host):
    assert explore.is_loopback(host)
    assert explore.check_options(host=host)["host"] == host


@pytest.mark.parametrize("host", ["0.0.0.0", "::", "192.168.1.7", "10.0.0.1", "fd00::2",
                                  "example.org", "localhost.evil.example", "128.0.0.1"])
def test_a_network_address_needs_public(host):
    assert not explore.is_loopback(host)
    with pytest.raises(ParameterError) as exc:
        explore.check_options(host=host)
    assert str(exc.value) == (f"host = {host!r} is not allowed: not a loopback address "
                              "(127.0.0.0/8, ::1, localhost): other machines could use the "
                              "explorer; add public to serve it on the network")
    assert explore.check_options(host=host, public=True)["public"] is True


@pytest.mark.parametrize("kw,text", [
    ({"port": 0}, "port = 0 is not allowed: must be 1-65535"),
    ({"port": 70000}, "port = 70000 is not allowed: must be 1-65535"),
    ({"max_sessions": 0}, "max_sessions = 0 is not allowed: must be 1-1000"),
    ({"max_workers": 65}, "max_workers = 65 is not allowed: must be 1-64"),
    ({"max_workers": 1.5}, "max_workers = 1.5 is not allowed: must be a whole number 1-64"),
    ({"max_sessions": True}, "max_sessions = True is not allowed: must be a whole number"),
    ({"idle_timeout": 0.5}, "idle_timeout = 0.5 is not allowed: must be at least 1 s"),
    ({"idle_timeout": "-3 min"}, "idle_timeout = '-3 min' is not allowed: must be at least"),
    ({"idle_timeout": "30"}, "idle_timeout: '30' has no unit"),
    ({"host": "  "}, "host = '' is not allowed: empty"),
])
def test_server_options_are_checked(kw, text):
    from mvds.errors import MvdsError

    with pytest.raises(MvdsError) as exc:
        explore.check_options(**kw)
    assert str(exc.value).startswith(text)
    assert "\n" not in str(exc.value)


def test_checked_options_are_converted(tmp_path):
    out = explore.check_options(idle_timeout="2 h", data_dir=str(tmp_path / "." / ""))
    assert out["idle_timeout"] == 7200.0 and out["data_dir"] == tmp_path.resolve()
    assert explore.check_options(idle_timeout=90)["idle_timeout"] == 90.0
    with pytest.raises(ParameterError, match=r"data_dir = '.*nope' is not allowed: not an "
                                             r"existing folder"):
        explore.check_options(data_dir=tmp_path / "nope")
    (tmp_path / "f").write_text("x")
    with pytest.raises(ParameterError, match="not an existing folder"):
        explore.check_options(data_dir=tmp_path / "f")


def test_the_cli_defaults_are_the_documented_ones():
    from mvds.cli import _parser

    args = _parser().parse_args(["explore"])
    assert (args.host, args.public, args.data_dir) == ("127.0.0.1", False, None)
    assert args.max_sessions == explore.MAX_SESSIONS == 8
    assert args.max_workers == explore.MAX_WORKERS == 2
    assert explore.check_options(idle_timeout=args.idle_timeout)["idle_timeout"] == (
        explore.IDLE_TIMEOUT) == 1800.0


def test_reachable_addresses_of_every_interface():
    v4 = explore.reachable_addresses("0.0.0.0")
    assert v4[-1] == "127.0.0.1" and len(v4) == len(set(v4))
    assert all(ipaddress.ip_address(a).version == 4 for a in v4)
    assert not any(explore.is_loopback(a) for a in v4[:-1])
    v6 = explore.reachable_addresses("::")
    assert v6[-1] == "::1" and all(ipaddress.ip_address(a).version == 6 for a in v6)
    assert explore.reachable_addresses("10.1.2.3") == ["10.1.2.3"]
    assert explore.reachable_addresses("localhost") == ["localhost"]


def test_allowed_hosts_are_the_served_addresses_only():
    loop = explore.allowed_hosts("127.0.0.1", 5006, ["127.0.0.1"])
    assert loop == ["127.0.0.1:5006", "localhost:5006"]
    six = explore.allowed_hosts("::1", 5006, ["::1"])
    assert six == ["[::1]:5006", "localhost:5006"]
    assert explore.allowed_hosts("localhost", 5006, ["localhost"]) == [
        "localhost:5006", "127.0.0.1:5006", "[::1]:5006"]
    lan = explore.allowed_hosts("10.1.2.3", 8080, ["10.1.2.3"])
    assert lan == ["10.1.2.3:8080"]  # no localhost: the server does not answer there
    every = explore.allowed_hosts("0.0.0.0", 5006, ["10.1.2.3", "127.0.0.1"])
    assert {"10.1.2.3:5006", "127.0.0.1:5006", "localhost:5006"} <= set(every)
    assert not any(h.startswith(("0.0.0.0", "evil")) for h in every)
    assert explore.allowed_hosts("127.0.0.1", 80, ["127.0.0.1"]) == [
        "127.0.0.1:80", "localhost:80", "127.0.0.1", "localhost"]


# ------------------------------------------------------------------ the map path rule


def _tree(tmp_path):
    data = tmp_path / "data"
    (data / "sub").mkdir(parents=True)
    (data / "sub" / "m.nc").write_text("inside")
    secret = tmp_path / "secret.nc"
    secret.write_text("outside")
    (data / "link_out.nc").symlink_to(secret)
    (data / "link_in.nc").symlink_to(data / "sub" / "m.nc")
    return data, secret


def test_map_paths_open_only_under_the_data_dir(tmp_path):
    data, secret = _tree(tmp_path)
    inside = (data / "sub" / "m.nc").resolve()
    assert explore.open_map_path("sub/m.nc", data) == inside
    assert explore.open_map_path(str(inside), data) == inside  # absolute, inside
    assert explore.open_map_path("sub/../sub/m.nc", data) == inside
    assert explore.open_map_path("link_in.nc", data) == inside
    for text in ("../secret.nc", str(secret), "link_out.nc", "sub/../../secret.nc",
                 "/etc/passwd", "/etc/shadow", "missing.nc", "sub", ".", "", "  ",
                 "~/x.nc", "a\x00b", "sub/m.nc/x"):
        with pytest.raises(ParameterError) as exc:
            explore.open_map_path(text, data)
        assert str(exc.value) == explore.MAP_PATH_REFUSED.format(text=text.strip()), text


def test_without_a_data_dir_no_path_opens(tmp_path):
    data, _secret = _tree(tmp_path)
    for text in ("sub/m.nc", str(data / "sub" / "m.nc"), "/etc/passwd", ""):
        with pytest.raises(ParameterError) as exc:
            explore.open_map_path(text, None)
        assert str(exc.value) == explore.MAP_PATH_OFF


def _status(ex, text):
    ex.map_path.value = text
    ex.open_map(upload=False)
    return ex.map_status.object


def test_the_page_tells_every_refused_path_the_same(tmp_path, settings):
    data, _secret = _tree(tmp_path)
    (data / "not_netcdf.nc").write_text("not netcdf")
    unreadable = data / "unreadable.nc"
    unreadable.write_text("x")
    unreadable.chmod(0)
    ex = explore.Explorer(data_dir=data)
    try:
        shown = {text: _status(ex, text) for text in (
            "/etc/shadow", "/etc/passwd", "/nonexistent/x.nc", "../secret.nc", "link_out.nc",
            "missing.nc", "not_netcdf.nc", "unreadable.nc", "sub")}
    finally:
        ex.close()
        unreadable.chmod(0o600)
    for text, status in shown.items():  # the same words but for the echoed input
        refused = explore.MAP_PATH_REFUSED.format(text=text)
        assert status == f'<span id="mvds-map-error">error: {html.escape(refused)}</span>'
    settings.data_dir = None  # the server's default: no --data-dir
    ex = explore.Explorer()
    try:
        assert "(off: no --data-dir)" in ex.map_path.placeholder
        for text in ("/etc/shadow", str(data / "sub" / "m.nc")):
            assert html.escape(explore.MAP_PATH_OFF) in _status(ex, text)
    finally:
        ex.close()


# ------------------------------------------------------------------ sessions and workers


def test_the_worker_starts_at_the_first_computation_not_on_page_load(settings):
    ex = explore.open_session()
    try:
        assert ex is not None and ex.worker.proc is None  # the page alone: no process
        ex.update_design()
        assert ex.worker.proc is None
    finally:
        explore._release(ex)
    assert ex not in explore._LIVE


def test_the_session_cap(settings):
    settings.max_sessions = 2
    before = len(explore._LIVE)
    opened = [explore.open_session() for _ in range(2 - before)]
    try:
        assert all(opened) and len(explore._LIVE) == 2
        assert explore.open_session() is None  # past the cap: the busy page
        explore._release(opened.pop())
        again = explore.open_session()
        assert again is not None
        opened.append(again)
    finally:
        for ex in opened:
            explore._release(ex)


def _until(test, timeout=180.0):
    deadline = time.monotonic() + timeout
    while not test():
        assert time.monotonic() < deadline, "the worker did not answer"
        time.sleep(0.05)


def test_the_worker_cap_reclaims_idle_workers_and_refuses_busy(settings):
    settings.max_workers = 1
    a, b = explore._Worker(), explore._Worker()
    try:
        job = a.submit("no such job")  # answered with an error: a job that is quick
        assert a.pending == {job}
        with pytest.raises(explore.WorkersBusy, match=r"all 1 worker process of this server "
                                                      r"is computing .*--max-workers 1"):
            b.submit("no such job")
        assert b.proc is None
        answers = []
        _until(lambda: answers.extend(a.poll()) or not a.pending)
        assert answers[0][:2] == ("error", job) and "unknown job" in answers[0][2]
        first = a.proc
        b.submit("no such job")  # a is idle now: its process is ended for b's
        assert a.proc is None and not first.is_alive() and b.alive()
        assert sum(w.alive() for w in explore._WORKERS) == 1
    finally:
        a.stop()
        b.stop()


def test_a_busy_worker_cap_is_said_on_the_page(settings, monkeypatch):
    ex = explore.Explorer()

    def busy(*_a, **_k):
        raise explore.WorkersBusy("all 2 worker processes of this server are computing")

    monkeypatch.setattr(ex.worker, "submit", busy)
    try:
        ex.run_inputs["deviation"].value = "3 deg"
        ex.run_simulation()
        assert 'id="mvds-sim-busy"' in ex.sim_status.object
        assert not ex.jobs and not ex.sim_run.disabled  # nothing is left running
        ex.run_critical()
        assert 'id="mvds-crit-busy"' in ex.crit_status.object and not ex.crit_run.disabled
    finally:
        ex.close()


def test_idle_sessions_are_reaped(settings):
    settings.idle_timeout = 60.0
    ex = explore.open_session()
    try:
        now = time.monotonic()
        assert not explore.reap_idle(ex, now)  # just used
        ex.fields["block_radius"].value = "45 mm"  # any input counts as use
        assert now - 1 <= ex.last_active
        ex.jobs[1] = "simulate"  # a computation that runs is use
        assert not explore.reap_idle(ex, ex.last_active + 3600)
        ex.jobs.clear()
        assert not explore.reap_idle(ex, ex.last_active + 59)
        assert explore.reap_idle(ex, ex.last_active + 61)
        assert ex not in explore._LIVE and ex.worker.proc is None
        assert "mvds-idle-ended" in ex.page.objects[0].object
        assert "after 1 min without use" in ex.page.objects[0].object
        assert not explore.reap_idle(ex, math.inf)  # once
    finally:
        explore._release(ex)


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads a file of mode 000")
def test_an_unreadable_file_is_refused_as_any_other(tmp_path):
    f = tmp_path / "m.nc"
    f.write_text("x")
    f.chmod(0)
    ex = explore.Explorer(data_dir=tmp_path)
    try:
        assert html.escape(explore.MAP_PATH_REFUSED.format(text="m.nc")) in _status(ex, "m.nc")
    finally:
        ex.close()
        f.chmod(0o600)
