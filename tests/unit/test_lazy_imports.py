"""Start-up cost (issue 11 item 4): the closed-form paths do not load the compiled engine."""

import subprocess
import sys

HEAVY = ("numba", "mvds.engine.kernel", "mvds.simulation", "mvds.search", "xarray",
         "matplotlib")


def _loaded_after(code):
    probe = (f"import sys\n{code}\n"
             f"print('LOADED:' + ','.join(m for m in {HEAVY!r} if m in sys.modules))")
    res = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 0, res.stderr
    return res.stdout.strip().splitlines()[-1].removeprefix("LOADED:")


def test_mvds_analyze_does_not_load_the_engine():
    assert _loaded_after("from mvds.cli import main\nassert main(['analyze']) == 0") == ""


def test_import_mvds_is_lazy_and_simulate_still_works():
    assert _loaded_after("import mvds") == ""
    loaded = _loaded_after("import mvds\nassert callable(mvds.simulate)")
    assert "mvds.simulation" in loaded.split(",")
