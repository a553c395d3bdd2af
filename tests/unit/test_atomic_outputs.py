"""Atomic outputs (issue 23 item 3): every file mvds writes goes to a temporary name in its
folder and is renamed into place when complete, so an interrupted write never leaves a
truncated file under a final name."""

import pathlib
import random
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from mvds import files


def test_a_failed_write_leaves_nothing_under_the_final_name(tmp_path, monkeypatch):
    ds = xr.Dataset({"a": ("x", np.arange(1000.0))})
    final = tmp_path / "out.nc"

    def half_then_fail(self, path, **kw):  # a write interrupted half way
        pathlib.Path(path).write_bytes(b"CDF\x01" + b"\0" * 100)
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", half_then_fail)
    with pytest.raises(OSError):
        files.save_netcdf(ds, final)
    assert list(tmp_path.iterdir()) == []  # neither the final name nor the temporary one


def test_a_complete_write_replaces_the_old_file_in_one_step(tmp_path):
    final = tmp_path / "t.csv"
    final.write_text("old\n")
    files.save_csv(pd.DataFrame({"a": [1, 2]}), final, index=False)
    assert final.read_text() == "a\n1\n2\n"
    files.save_text(tmp_path / "s.json", "{}")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.json", "t.csv"]


@pytest.mark.slow
def test_kill_9_during_a_study_never_leaves_a_truncated_output(tmp_path):
    """mvds map --quick and mvds sensitivity, killed at random times (most in the write
    phase): every file under a final name is complete (opens and has its data)."""
    exe = pathlib.Path(sys.executable).with_name("mvds")
    rng = random.Random(5)
    spec = tmp_path / "s.toml"
    spec.write_text('[output]\nquantity = "alpha_c"\n[ranges]\nblock_radius = ["30 mm", '
                    '"46 mm"]\nvalve_friction = [0.06, 0.1]\n')
    runs = {"map": ["map", "axial", "--quick"],
            "sens": ["sensitivity", "--spec", str(spec), "--samples", "4096"]}
    # how long each takes to the end, then kill inside its last 40 %
    full = {}
    for k, argv in runs.items():
        t0 = time.monotonic()
        subprocess.run([str(exe), *argv, "--out", str(tmp_path / f"full_{k}")], check=True,
                       capture_output=True)
        full[k] = time.monotonic() - t0
    checked = 0
    for trial in range(12):
        k = rng.choice(sorted(runs))
        out = tmp_path / f"{k}_{trial}"
        p = subprocess.Popen([str(exe), *runs[k], "--out", str(out)],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(full[k] * rng.uniform(0.6, 1.0))
        p.send_signal(signal.SIGKILL)
        p.wait()
        for f in out.glob("*") if out.exists() else []:
            if f.name.startswith("."):
                continue  # a temporary name: what a kill may leave
            if f.suffix == ".nc":
                with xr.open_dataset(f, engine="scipy") as ds:
                    assert ds.data_vars, f
                checked += 1
            elif f.suffix == ".csv":
                assert len(pd.read_csv(f)) > 0, f
                checked += 1
            elif f.suffix == ".png":
                assert f.read_bytes()[-8:-4] == b"IEND", f  # the PNG's end chunk
                checked += 1
    assert checked > 0  # some kills came after files were written
