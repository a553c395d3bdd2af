"""The design explorer (``mvds explore``) driven in a real, headless Chromium (issue 14).

The server runs in a subprocess on 127.0.0.1 and a free port; Debian's ``chromium`` and
``chromium-driver`` are driven through Selenium (nothing is downloaded at run time). The test
types a design change like a person, reads alpha_c off the page and compares it with
:func:`mvds.analytic.alpha_c` at the printed precision, checks that refused and out-of-range
values show the CLI's messages, runs a simulation whose outcome the closed-form motion state
predicts, exports the design as TOML and reads it back with ``mvds analyze --config``.

Skipped when Chromium is absent, unless ``CI`` is set: then it must run. A screenshot is
written to the test's tmp folder; with ``MVDS_UPDATE_SCREENSHOT=1`` also to docs/explorer.png.
"""

from __future__ import annotations

import json
import math
import os
import pathlib
import re
import shutil
import socket
import subprocess
import sys
import time
import urllib.request

import pytest

import mvds
from mvds import analytic
from mvds.parameters import Design

CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"
REPO = pathlib.Path(__file__).resolve().parents[2]
#: Longest wait for one thing to appear on the page, s (the machine may be loaded).
WAIT = 90.0


def _require_browser():
    have = os.path.exists(CHROMIUM) and os.path.exists(CHROMEDRIVER)
    try:
        import selenium  # noqa: F401
    except ImportError:
        have = False
    if not have:
        if os.environ.get("CI"):
            pytest.fail("CI is set but the browser test cannot run: needs /usr/bin/chromium, "
                        "/usr/bin/chromedriver (apt-get install chromium chromium-driver) and "
                        "selenium (the test extra)")
        pytest.skip("headless Chromium not installed (apt-get install chromium "
                    "chromium-driver) and CI unset")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _warm_engine():
    """Compile the simulation engine into numba's on-disk cache before the explorer starts,
    so that its worker process loads it instead of compiling it while the page waits (on a
    fresh clone the first compilation takes about a minute, more on a loaded machine, and the
    page's waits would measure the compiler, not the explorer)."""
    from mvds.search import critical_deviation
    from mvds.simulation import simulate

    simulate(Design(), mvds.Operation(), record=False)
    critical_deviation(Design(), 12.56, horizon=1.0)


@pytest.fixture(scope="module")
def server():
    _require_browser()
    _warm_engine()
    port = _free_port()
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(REPO / "src"), env.get("PYTHONPATH", "")])
    proc = subprocess.Popen([sys.executable, "-m", "mvds.cli", "explore", "--no-browser",
                             "--port", str(port)], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, env=env)
    url = f"http://127.0.0.1:{port}/"
    deadline = time.monotonic() + WAIT
    while True:  # poll a static file: a GET of the page itself would open a session
        try:
            with urllib.request.urlopen(url + "static/js/bokeh.min.js", timeout=5) as r:
                if r.status == 200:
                    break
        except OSError:
            pass
        if proc.poll() is not None or time.monotonic() > deadline:
            proc.kill()
            out = proc.communicate()[0]
            pytest.fail(f"mvds explore did not serve {url}:\n{out}")
        time.sleep(0.3)
    yield url
    proc.terminate()  # the server ends its worker processes on SIGTERM
    try:
        proc.wait(30)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(5)
        pytest.fail("mvds explore did not stop on SIGTERM")


@pytest.fixture(scope="module")
def browser(server, tmp_path_factory):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    root = tmp_path_factory.mktemp("chromium")
    downloads = root / "downloads"
    downloads.mkdir()
    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for flag in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--disable-dev-shm-usage",
                 f"--user-data-dir={root / 'profile'}", "--window-size=1400,1000"):
        opts.add_argument(flag)
    opts.add_experimental_option("prefs", {"download.default_directory": str(downloads),
                                           "download.prompt_for_download": False})
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)
    driver.execute_cdp_cmd("Page.setDownloadBehavior",
                           {"behavior": "allow", "downloadPath": str(downloads)})
    driver.downloads = downloads
    yield driver
    driver.quit()


# Panel renders each component in a shadow root: find elements by id/class through them all.
_DEEP = """
function deep(sel, root) {
  root = root || document;
  let hit = root.querySelector(sel);
  if (hit) return hit;
  for (const el of root.querySelectorAll('*')) {
    if (el.shadowRoot) { hit = deep(sel, el.shadowRoot); if (hit) return hit; }
  }
  return null;
}
"""


def _find(driver, selector, inner=None, timeout=WAIT):
    """The element matching ``selector`` (then ``inner`` in its shadow root), waiting for it."""
    script = _DEEP + """
    const host = deep(arguments[0]);
    if (!host || !arguments[1]) return host;
    return (host.shadowRoot || host).querySelector(arguments[1]);
    """
    deadline = time.monotonic() + timeout
    while True:
        el = driver.execute_script(script, selector, inner)
        if el is not None:
            return el
        if time.monotonic() > deadline:
            raise AssertionError(f"no element {selector} {inner or ''} on the page")
        time.sleep(0.2)


def _click(driver, selector, timeout=WAIT):
    """Click the button in ``selector`` once it is enabled; the page may re-render it between
    finding and clicking (a stale element), or not yet have applied the server's "enabled"
    (on a loaded machine the click then lands on its group: intercepted), so it is found and
    clicked again until the deadline."""
    from selenium.common.exceptions import (
        ElementClickInterceptedException,
        StaleElementReferenceException,
    )

    deadline = time.monotonic() + timeout
    while True:
        try:
            button = _find(driver, selector, "button", timeout)
            if button.get_attribute("disabled") is None:
                button.click()
                return
        except (StaleElementReferenceException, ElementClickInterceptedException):
            pass
        if time.monotonic() > deadline:
            raise AssertionError(f"{selector}: no enabled button to click within {timeout} s")
        time.sleep(0.2)


def _wait_text(driver, selector, test, timeout=WAIT):
    """Wait until the text of ``selector`` passes ``test``; return it."""
    deadline = time.monotonic() + timeout
    text = None
    while time.monotonic() < deadline:
        text = driver.execute_script(_DEEP + "const e = deep(arguments[0]); "
                                     "return e ? e.textContent : null;", selector)
        if text is not None and test(text):
            return text
        time.sleep(0.2)
    raise AssertionError(f"{selector}: text {text!r} did not reach the expected state")


def _type(driver, key, text):
    """Select the input's text and type over it, then Enter (one change event, as a person)."""
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.keys import Keys

    box = _find(driver, f".mvds-in-{key}", "input")
    driver.execute_script("arguments[0].focus(); arguments[0].select();", box)
    ActionChains(driver).send_keys(text, Keys.ENTER).perform()  # to the focused input
    assert box.get_attribute("value") == text


def _clear(driver, key):
    """Empty the input (select, delete, Enter: one change event)."""
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.keys import Keys

    box = _find(driver, f".mvds-in-{key}", "input")
    driver.execute_script("arguments[0].focus(); arguments[0].select();", box)
    ActionChains(driver).send_keys(Keys.BACKSPACE, Keys.ENTER).perform()
    assert box.get_attribute("value") == ""


def _tab(driver, label):
    tabs = driver.execute_script(
        _DEEP + "const t = deep('.mvds-tabs'); return Array.from("
        "(t.shadowRoot || t).querySelectorAll('.bk-tab'));")
    hit = [t for t in tabs if t.text.strip() == label]
    assert hit, f"no tab {label!r} among {[t.text for t in tabs]}"
    hit[0].click()


def _cli_error(argv, capsys) -> str:
    """The one-line message ``mvds`` prints for ``argv`` (without the 'mvds: ' prefix)."""
    from mvds.cli import main

    capsys.readouterr()
    assert main(argv) == 2
    line = capsys.readouterr().err.strip()
    assert "\n" not in line
    return line.removeprefix("mvds: ")


def _deg(text) -> float:
    m = re.fullmatch(r"\s*(-?\d+\.\d+) deg\s*", text)
    assert m, f"not an angle in deg: {text!r}"
    return float(m.group(1))


def test_explorer_in_a_real_browser(browser, server, tmp_path, capsys):
    try:
        _drive(browser, server, tmp_path, capsys)
    except BaseException:
        browser.save_screenshot(str(tmp_path / "failure.png"))  # what the page showed
        print(f"screenshot of the failure: {tmp_path / 'failure.png'}")
        raise


def _drive(d, server, tmp_path, capsys):
    d.get(server)
    initial = _wait_text(d, "#mvds-out-alpha_c", lambda t: "deg" in t)
    assert _deg(initial) == pytest.approx(math.degrees(mvds.alpha_c(Design())), abs=0.5e-4)

    # 1. a design change typed like the CLI: alpha_c on the page is Eq. (11) for that design
    _type(d, "block_radius", "45 mm")
    shown = _wait_text(d, "#mvds-out-alpha_c", lambda t: t != initial)
    design = Design(block_radius=0.045)
    expected = math.degrees(analytic.alpha_c(design))
    assert _deg(shown) == pytest.approx(expected, abs=0.5e-4)  # printed with 4 decimals
    mass = _wait_text(d, "#mvds-out-mass", lambda t: "kg" in t)
    # Eq. (15) by hand: a semicircle of radius r_E and length l, m = rho l pi r_E^2 / 2
    assert float(mass.split()[0]) == pytest.approx(7800 * 1.0 * math.pi * 0.045**2 / 2,
                                                   abs=0.5e-4)

    # 2. a refused value shows the CLI's message; an out-of-range one the RangeWarning
    cli = _cli_error(["analyze", "--set", "block_radius=45"], capsys)
    assert cli == "error: block_radius: '45' has no unit; write it with one, e.g. '40 mm'"
    _type(d, "block_radius", "45")
    _wait_text(d, "#mvds-design-error", lambda t: t.strip() == cli)
    _type(d, "block_radius", "45 mm")
    _wait_text(d, "#mvds-design-ok", lambda t: "OK" in t)
    _type(d, "valve_radius", "25 mm")
    warn = _wait_text(d, ".mvds-range-warning", lambda t: "Table 1" in t)
    assert "valve_radius = 25 mm is outside the paper's Table 1 range [10, 20] mm" in warn
    _type(d, "valve_radius", "12 mm")
    _wait_text(d, "#mvds-design-ok", lambda t: "OK" in t)

    # 3. a simulation below alpha_l: the closed form (Fig. 3, state 1) says the block rotates
    deviation = math.radians(3.0)
    assert deviation < analytic.alpha_l(design)
    assert analytic.motion_state(design, deviation, 12.56).rotates
    _tab(d, "Simulate")
    _type(d, "deviation", "3 deg")  # at the default speed, 120 rpm
    _click(d, ".mvds-sim-run")
    outcome = _find(d, "#mvds-sim-outcome")
    assert outcome.get_attribute("data-kind") == "rotates"
    _wait_text(d, "#mvds-sim-done", lambda t: "done" in t)
    d.save_screenshot(str(tmp_path / "explorer_simulate.png"))

    # 4. a critical-angle search runs in the background, shows progress and can be cancelled.
    # It must last: the shell speed of a drill string on a 1 m grid (the string's run alone
    # takes seconds, and its 25,000-knot speed profile slows every search run), uploaded as
    # a file with its surface speed; the shell speed box is cleared (the string gives it).
    # (A search under the paper's vibration is decided in half a second by the early rules:
    # the Cancel button was sometimes disabled again before the click.)
    fine = tmp_path / "fine_string.toml"
    fine.write_text((REPO / "examples" / "drillstring.toml").read_text().replace(
        'cell_length = "10 m"', 'cell_length = "1 m"'))
    _find(d, ".mvds-in-string-file", "input").send_keys(str(fine))
    _clear(d, "speed")
    _type(d, "surface_speed", "60 rpm")
    _tab(d, "Critical angle")
    _click(d, ".mvds-crit-run")
    _wait_text(d, "#mvds-crit-running", lambda t: "simulations" in t or "bracketing" in t)
    assert _find(d, ".mvds-crit-run", "button").get_attribute("disabled") is not None
    _click(d, ".mvds-crit-cancel")
    _wait_text(d, "#mvds-crit-cancelled", lambda t: "cancelled" in t)
    assert _find(d, ".mvds-crit-run", "button").get_attribute("disabled") is None
    _tab(d, "Simulate")
    _type(d, "speed", "120 rpm")  # the operating point the export below reads

    # 5. export the design as TOML and read it back with the CLI
    _tab(d, "Design")
    for old in d.downloads.glob("*"):
        old.unlink()
    _click(d, ".mvds-export-toml")
    deadline = time.monotonic() + WAIT
    toml = d.downloads / "design.toml"
    while not toml.exists() and time.monotonic() < deadline:
        time.sleep(0.2)
    assert toml.exists(), f"no design.toml downloaded: {list(d.downloads.iterdir())}"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(REPO / "src"),
                                                       os.environ.get("PYTHONPATH", "")]))
    run = subprocess.run([sys.executable, "-m", "mvds.cli", "analyze", "--config", str(toml),
                          "--json"], capture_output=True, text=True, env=env, timeout=120)
    assert run.returncode == 0, run.stderr
    back = json.loads(run.stdout)
    assert back["design"]["block_radius"] == pytest.approx(0.045, rel=1e-12)
    assert back["design"] == pytest.approx(design.to_dict(), rel=1e-12)
    assert back["alpha_c_deg"] == pytest.approx(_deg(shown), abs=0.5e-4)
    assert back["deviation_deg"] == pytest.approx(3.0, rel=1e-12)
    assert back["motion_state_number"] == 1

    _wait_text(d, "#mvds-out-alpha_c", lambda t: t == shown)
    d.set_window_size(1400, 1250)
    time.sleep(1.0)  # let the page lay out at the new size
    shot = tmp_path / "explorer.png"
    d.save_screenshot(str(shot))
    assert shot.stat().st_size > 10_000
    if os.environ.get("MVDS_UPDATE_SCREENSHOT"):
        _small_png(shot, REPO / "docs" / "explorer.png")


def _small_png(src, dst):
    """A palette PNG of the screenshot for the README (a few hundred kB at most)."""
    from PIL import Image

    with Image.open(src) as im:
        im.convert("RGB").quantize(colors=256).save(dst, optimize=True)
    shutil.copystat(src, dst)
