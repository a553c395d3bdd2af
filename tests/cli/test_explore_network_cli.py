"""``mvds explore`` on a network (issue 23, item 6): the command line refuses unsafe or
invalid server options with one line and status 2, and a running explorer refuses hostile
requests (a foreign ``Host`` header, a foreign websocket ``Origin``), starts no worker process
for any number of page loads, and shows a busy page past its session cap.

The server runs in a subprocess on 127.0.0.1 and a free port, as in the browser test; the
busy page is checked in headless Chromium when it is installed.
"""

from __future__ import annotations

import contextlib
import http.client
import os
import pathlib
import socket
import subprocess
import sys
import time

import pytest

from mvds.cli import main

REPO = pathlib.Path(__file__).resolve().parents[2]
WAIT = 90.0
#: The running explorer's --idle-timeout, s: long enough for the page steps between inputs.
IDLE = 30.0


def _refused(argv, capsys) -> str:
    capsys.readouterr()
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("mvds: error: "), err
    return err.strip().removeprefix("mvds: error: ")


@pytest.mark.parametrize("argv,text", [
    (["--host", "0.0.0.0"], "--host 0.0.0.0: not a loopback address (127.0.0.0/8, ::1, "
                            "localhost): other machines could use the explorer; add --public "
                            "to serve it on the network"),
    (["--host", "::"], "--host ::: not a loopback address"),
    (["--host", "192.168.1.20"], "--host 192.168.1.20: not a loopback address"),
    (["--host", "example.org"], "--host example.org: not a loopback address"),
    (["--host", " "], "--host : empty; give an address to bind"),
    (["--port", "0"], "--port 0: must be 1-65535"),
    (["--max-sessions", "0"], "--max-sessions 0: must be 1-1000"),
    (["--max-sessions", "two"], "argument --max-sessions: 'two' is not an integer"),
    (["--max-sessions", "1_0"], "argument --max-sessions: '1_0' is not an integer"),
    (["--port", "5e3"], "argument --port: '5e3' is not an integer"),
    (["--max-workers", "0x2"], "argument --max-workers: '0x2' is not an integer"),
    (["--max-workers", "100"], "--max-workers 100: must be 1-64"),
    (["--idle-timeout", "0 s"], "--idle-timeout 0 s: must be at least 1 s"),
    (["--idle-timeout", "30"], "--idle-timeout: '30' has no unit"),
    (["--idle-timeout", "5 mm"], "--idle-timeout"),
    (["--data-dir", "/nonexistent/maps"], "--data-dir /nonexistent/maps: not an existing "
                                          "folder"),
    (["--host", "0.0.0.0", "--public", "--max-workers", "0"], "--max-workers 0: must be"),
])
def test_unsafe_or_invalid_server_options_exit_2(argv, text, capsys):
    assert _refused(["explore", "--no-browser", *argv], capsys).startswith(text)


def test_a_file_is_not_a_data_dir(tmp_path, capsys):
    f = tmp_path / "maps.nc"
    f.write_text("x")
    assert _refused(["explore", "--no-browser", "--data-dir", str(f)], capsys) == (
        f"--data-dir {f}: not an existing folder")


# ------------------------------------------------------------------ a running explorer


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _request(port, path="/", headers=None, method="GET"):
    """(status, body) of one request to the server with exactly these headers."""
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    try:
        conn.putrequest(method, path, skip_host=True, skip_accept_encoding=True)
        for k, v in (headers or {}).items():
            conn.putheader(k, v)
        conn.endheaders()
        resp = conn.getresponse()
        return resp.status, resp.read().decode("utf-8", "replace")
    finally:
        conn.close()


def _workers(pid) -> list[int]:
    """The worker processes (multiprocessing spawn children) of process ``pid``."""
    out = []
    for entry in pathlib.Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            cmd = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode()
        except OSError:
            continue
        ppid = int(stat.rsplit(")", 1)[1].split()[1])
        if ppid == pid and "spawn_main" in cmd:
            out.append(int(entry.name))
    return out


@pytest.fixture(scope="module")
def explorer_server(tmp_path_factory):
    data = tmp_path_factory.mktemp("data")
    port = _free_port()
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(REPO / "src"), env.get("PYTHONPATH", "")])
    proc = subprocess.Popen([sys.executable, "-m", "mvds.cli", "explore", "--no-browser",
                             "--port", str(port), "--max-sessions", "1", "--max-workers", "1",
                             "--idle-timeout", f"{IDLE:g} s", "--data-dir", str(data)],
                            stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, env=env)
    host = {"Host": f"127.0.0.1:{port}"}
    deadline = time.monotonic() + WAIT
    while True:  # a static file: the page itself would open a session
        try:
            if _request(port, "/static/js/bokeh.min.js", host)[0] == 200:
                break
        except OSError:
            pass
        if proc.poll() is not None or time.monotonic() > deadline:
            proc.kill()
            pytest.fail(f"mvds explore did not serve on port {port}:\n{proc.communicate()[0]}")
        time.sleep(0.3)
    yield proc, port
    proc.terminate()
    try:
        out = proc.communicate(timeout=30)[0]
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate(timeout=5)
        pytest.fail("mvds explore did not stop on SIGTERM")
    assert "Traceback" not in out, out


@pytest.mark.slow
def test_hostile_requests_to_a_running_explorer(explorer_server):
    proc, port = explorer_server
    ok = {"Host": f"127.0.0.1:{port}"}
    # DNS rebinding: a foreign name that resolves here; every path, the websocket too
    for headers, path in (({"Host": "evil.example"}, "/"),
                          ({"Host": f"evil.example:{port}"}, "/"),
                          ({"Host": f"evil.example:{port}"}, "/static/js/bokeh.min.js"),
                          ({"Host": f"127.0.0.1.evil.example:{port}"}, "/"),
                          ({"Host": f"evil.example:{port}", "Upgrade": "websocket",
                            "Connection": "Upgrade", "Sec-WebSocket-Version": "13",
                            "Sec-WebSocket-Key": "dGhlIHNhbXBsZSBub25jZQ=="}, "/ws"),
                          ({}, "/")):  # no Host at all (HTTP/1.1: Tornado says 400)
        status, body = _request(port, path, headers)
        assert status == (403 if headers else 400), (headers, status)
        assert "Bokeh" not in body and "session" not in body  # no page, no session made
    # a foreign page's script opening the websocket: Bokeh's origin check
    status, _body = _request(port, "/ws", {**ok, "Origin": "http://evil.example",
                                           "Upgrade": "websocket", "Connection": "Upgrade",
                                           "Sec-WebSocket-Version": "13",
                                           "Sec-WebSocket-Key": "dGhlIHNhbXBsZSBub25jZQ=="})
    assert status == 403
    # a flood of page loads: each a page, none a worker process (200 MB each before)
    for _ in range(25):
        status, body = _request(port, "/", ok)
        assert status == 200 and "mvds explore" in body
    assert _request(port, "/", {"Host": f"localhost:{port}"})[0] == 200
    assert _workers(proc.pid) == []
    assert proc.poll() is None
    _busy_page_in_a_browser(port)
    assert len(_workers(proc.pid)) <= 1  # --max-workers 1


@contextlib.contextmanager
def _chromium():
    import tempfile

    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    with tempfile.TemporaryDirectory(prefix="mvds-chromium-") as root:
        opts = webdriver.ChromeOptions()
        opts.binary_location = "/usr/bin/chromium"
        for flag in ("--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
                     "--disable-background-networking", "--disable-component-update",
                     "--disable-sync", "--disable-dev-shm-usage", f"--user-data-dir={root}",
                     "--window-size=1400,1000"):
            opts.add_argument(flag)
        driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)
        try:
            yield driver
        finally:
            driver.quit()


def _busy_page_in_a_browser(port):
    """With ``--max-sessions 1``: a second browser tab gets the busy page, the first the
    explorer, whose map tab refuses a path out of the data folder with the one message; once
    unused for the idle timeout the first session ends and a new tab gets an explorer."""
    if not (os.path.exists("/usr/bin/chromium") and os.path.exists("/usr/bin/chromedriver")):
        return  # the browser test (tests/browser) says whether Chromium is required
    pytest.importorskip("selenium")
    from tests.browser.test_explore_browser import _click, _tab, _type, _wait_text

    with _chromium() as d:
        d.get(f"http://127.0.0.1:{port}/")
        _wait_text(d, "#mvds-out-alpha_c", lambda t: "deg" in t)
        d.switch_to.new_window("tab")
        d.get(f"http://127.0.0.1:{port}/")
        busy = _wait_text(d, "#mvds-busy", lambda t: "busy" in t)
        assert "--max-sessions 1" in busy
        d.close()
        d.switch_to.window(d.window_handles[0])
        _tab(d, "Map")
        for text in ("/etc/shadow", "../../etc/passwd", "missing.nc"):
            _type(d, "map-path", text)
            _click(d, ".mvds-map-open")
            _wait_text(d, "#mvds-map-error", lambda t, s=text: f"map path '{s}': not a NetCDF "
                       "map in the server's data folder" in t)
        ended = _wait_text(d, "#mvds-idle-ended", lambda t: "reload" in t, timeout=WAIT + IDLE)
        assert f"after {IDLE / 60:g} min without use" in ended
        d.switch_to.new_window("tab")  # its place under the cap is free again
        d.get(f"http://127.0.0.1:{port}/")
        _wait_text(d, "#mvds-out-alpha_c", lambda t: "deg" in t)
