"""Clean shutdown (issue 12): no pool worker outlives the map process, whatever kills it;
Dask failures are one line saying what to do."""

import pathlib
import signal
import subprocess
import sys
import time

import numpy as np
import psutil
import pytest

from mvds import sweep
from mvds.cli import main
from mvds.errors import RunError

EXE = pathlib.Path(sys.executable).with_name("mvds")


def _workers(proc: psutil.Process):
    """The multiprocessing children of ``proc`` (pool workers and the resource tracker)."""
    try:
        kids = proc.children(recursive=True)
    except psutil.NoSuchProcess:
        return []
    out = []
    for k in kids:
        try:
            if "multiprocessing" in " ".join(k.cmdline()):
                out.append(k)
        except psutil.Error:
            pass
    return out


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM, signal.SIGINT])
def test_no_worker_outlives_the_parent(tmp_path, sig):
    cmd = [str(EXE), "map", "torsional", "--out", str(tmp_path / "run"), "--chunk", "1",
           "--workers", "2", "--duration", "60 s", "--json"]
    parent = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                              start_new_session=True)
    p = psutil.Process(parent.pid)
    workers = []
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and sum(
            "spawn_main" in " ".join(w.cmdline()) for w in workers) < 2:
        time.sleep(0.5)
        workers = _workers(p)
    assert sum("spawn_main" in " ".join(w.cmdline()) for w in workers) == 2, "no pool"
    time.sleep(3.0)  # workers inside the compiled search
    parent.send_signal(sig)
    parent.wait(timeout=60)
    _gone, alive = psutil.wait_procs(workers, timeout=30)
    for w in alive:  # clean up before failing
        w.kill()
    assert not alive, f"{len(alive)} worker(s) left after {sig.name}"
    err = parent.stderr.read().decode()
    assert "Traceback" not in err
    if sig != signal.SIGINT:  # the default action: at once, even inside compiled code
        assert parent.returncode == -sig
    if sig == signal.SIGINT:
        assert parent.returncode == 130 and "interrupted" in err


def test_worker_init_exits_when_the_parent_is_gone():
    """The start-up hook of a pool worker refuses to run under a dead parent pid."""
    code = ("import mvds.sweep as s, os; s._worker_init(os.getppid() + 999999); "
            "print('survived')")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 1 and "survived" not in res.stdout


def _tiny():
    return sweep.torsional_run(amplitudes=np.radians([0.0]), frequencies=np.array([2.0]),
                               horizon=2.0)


def test_unreachable_scheduler_is_one_line_with_advice(capsys):
    with pytest.raises(RunError, match=r"cannot reach the Dask scheduler .* without --scheduler"):
        _tiny().run(scheduler="tcp://127.0.0.1:9", connect_timeout=1.0)
    assert main(["map", "torsional", "--quick", "--scheduler", "not an address"]) == 2
    err = capsys.readouterr().err  # refused before any work: not an address at all
    assert len(err.strip().splitlines()) == 1 and "is not a scheduler address" in err


def _local_cluster(**kw):
    """A LocalCluster; distributed gives its IO-loop thread 10 s to start and fails with a
    bare AssertionError when a loaded machine starts it later, so try again."""
    from distributed import LocalCluster

    for attempt in range(3):
        try:
            return LocalCluster(**kw)
        except AssertionError:
            if attempt == 2:
                raise
    raise AssertionError("unreachable")


def test_scheduler_without_workers_times_out_with_advice():
    with _local_cluster(n_workers=0, processes=False, dashboard_address=":0") as cluster:
        with pytest.raises(RunError, match=r"no worker joined the Dask scheduler .* within 1 s"):
            _tiny().run(scheduler=cluster.scheduler_address, worker_timeout=1.0)


@pytest.mark.slow
def test_lost_scheduler_is_one_line_and_a_local_resume_finishes(tmp_path):
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    addr = f"tcp://127.0.0.1:{port}"
    dask = pathlib.Path(sys.executable).with_name("dask")
    sched = subprocess.Popen([str(dask), "scheduler", "--host", "127.0.0.1", "--port",
                              str(port), "--no-dashboard"], stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL, start_new_session=True)
    worker = subprocess.Popen([str(dask), "worker", addr, "--nthreads", "1", "--nworkers",
                               "1", "--no-dashboard"], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, start_new_session=True)
    out = tmp_path / "run"
    # the full grid in chunks of 2 (315 tasks on one worker thread): the quick grid could
    # finish on the cluster between two polls, before the scheduler is killed
    cmd = [str(EXE), "map", "torsional", "--out", str(out), "--chunk", "2",
           "--duration", "20 s", "--json"]
    try:
        run = subprocess.Popen([*cmd, "--scheduler", addr], stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE, start_new_session=True)
        flags = out / "fig11_torsional.zarr" / "done" / "c"
        deadline = time.monotonic() + 180
        while time.monotonic() < deadline and not (flags.is_dir() and any(flags.iterdir())):
            time.sleep(0.05)
        assert flags.is_dir() and any(flags.iterdir()), "no chunk finished on the cluster"
        sched.kill()
        run.wait(timeout=180)
        err = run.stderr.read().decode()
        assert run.returncode == 2, err
        lines = err.strip().splitlines()
        assert len(lines) == 1 and "lost the Dask scheduler" in lines[0], err
        assert "--resume" in lines[0]
    finally:
        for proc in (sched, worker):
            proc.kill()
            proc.wait()
    res = subprocess.run([*cmd, "--resume", "--workers", "0"], capture_output=True,
                         text=True, timeout=600)
    assert res.returncode == 0, res.stderr
