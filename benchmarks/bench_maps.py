"""Benchmark: the Fig. 11 map at the paper's ranges (A every 20 deg/s: 37 values; B every
1 rad/s: 17 values; tolerance 0.005 deg; horizon 20 s).

Prints, in one run: the map time in this process (numba threads) and on a local process pool
with 1 and 2 workers (scaling), peak memory of a quarter and of the full grid, and the ratio
against the same searches done by looping the scipy reference on a subsample of points; then
issue 11's targets, met or not: map compute <= 2 s, >= 5x faster than a plain numba bisection
over the same points (11 simulations from the analytic bracket, every run the full 20 s
horizon, no early decision, one thread) with the same answers within 0.01 deg, and memory
flat in the grid size.

    python benchmarks/bench_maps.py
"""

import math
import resource
import subprocess
import sys
import time

import numpy as np

import mvds
from mvds import batch, sweep
from mvds.parameters import Operation, SolverSettings, TorsionalVibration
from mvds.presets import SPEED_120_RPM
from mvds.search import DEFAULT_TOLERANCE

W = SPEED_120_RPM  # 120 r/min


def _timed(run, reps=1, **kw):
    """Best wall time of ``reps`` runs of the map (this machine's timings vary run to run by
    up to 1.5x), and its dataset."""
    best = math.inf
    for _ in range(reps):
        t0 = time.perf_counter()
        ds = run.run(**kw)
        best = min(best, time.perf_counter() - t0)
    return best, ds


def _scipy_search(a, b, tol=DEFAULT_TOLERANCE, horizon=20.0):
    """Bisection with the scipy reference, same bracket rule as the compiled search."""
    d = mvds.Design()
    tv = TorsionalVibration(a, b, 0.0)
    solver = SolverSettings(duration=horizon, stop_when_decided=True)

    def rot(x):
        return simulate_ref(d, Operation(deviation=x, speed=W), tv, solver)

    lo, hi = 0.5 * mvds.alpha_l(d), 1.2 * mvds.alpha_crit(d, W, stiction=True)
    n = 0
    grid = np.linspace(lo, hi, 5)
    r = [rot(x) for x in grid]
    n += 5
    k = max(i for i in range(4) if r[i] and not r[i + 1])
    lo, hi = grid[k], grid[k + 1]
    while hi - lo > tol:
        m = 0.5 * (lo + hi)
        n += 1
        if rot(m):
            lo = m
        else:
            hi = m
    return 0.5 * (lo + hi), n


def simulate_ref(d, op, tv, solver):
    return mvds.simulate(d, op, torsional=tv, solver=solver, record=False,
                         method="scipy").outcome.rotates


def _plain_bisection(run, steps=11, horizon=20.0):
    """Plain numba bisection over the map's points: ``steps`` simulations per point from
    the analytic bracket (0.5 alpha_l, 1.2 alpha_crit), every run the full horizon (no
    early decision, no stop when decided), one numba thread. Returns critical angles (rad)
    shaped like the map, and the time."""
    import numba

    from mvds.engine.kernel import run_rows
    from mvds.engine.layout import OutcomeKind, result_column
    from mvds.search import initial_bracket

    solver = SolverSettings(duration=horizon, stop_when_decided=False, periodic_decision=False,
                            energy_seal=False)
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        t0 = time.perf_counter()
        spd, designs, inputs = batch._point_rows(run.design, run.speed, run.points,
                                                 run.friction, run.contact, solver)
        lo, hi = (np.array(b) for b in zip(*[initial_bracket(dz, float(w))
                                              for dz, w in zip(designs, spd, strict=True)],
                                            strict=True))
        for _ in range(steps):
            mid = 0.5 * (lo + hi)
            rot = result_column(run_rows(*inputs.at(mid)), "outcome") == OutcomeKind.ROTATES
            lo, hi = np.where(rot, mid, lo), np.where(rot, hi, mid)
        elapsed = time.perf_counter() - t0
    finally:
        numba.set_num_threads(threads)
    return 0.5 * (lo + hi), elapsed


def _met(ok):
    return "met" if ok else "NOT met"


def _memory(fraction):
    code = (
        "import resource, numpy as np, math; from mvds import sweep\n"
        f"A = np.radians(np.arange(0.0, 721.0, 20.0))[: max(1, int(37 * {fraction}))]\n"
        "sweep.torsional_run(amplitudes=A).run(workers=0)\n"
        "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    return int(out.stdout.split()[-1]) / 1024


def _cli_wall():
    """Wall time of ``mvds map torsional`` (start, compute, NetCDF, CSV, figures) in a fresh
    process, and the compute time it reports."""
    import json
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        out = subprocess.run([sys.executable, "-m", "mvds", "map", "torsional", "--out", tmp,
                              "--json"], capture_output=True, text=True, check=True)
        wall = time.perf_counter() - t0
    return wall, float(json.loads(out.stdout)["elapsed_s"])


def main():
    run = sweep.torsional_run()
    n = len(run.points)
    sweep.torsional_run(amplitudes=[0.0], frequencies=[2.0]).run(workers=0)  # warm caches
    t0, ds = _timed(run, reps=3, workers=0)
    t1, ds1 = _timed(run, workers=1)
    t2, ds2 = _timed(run, workers=2)
    same = all(np.array_equal(ds[v].values, ds1[v].values) and
               np.array_equal(ds[v].values, ds2[v].values) for v in sweep._MAP_VARS)
    sims = int(ds.simulations.sum())
    print(f"Fig. 11 map: {n} points (37 x 17), {sims} simulations, tolerance 0.005 deg, "
          f"horizon 20 s; results identical across executors: {same}")
    print(f"  in-process (numba threads)  {t0:6.2f} s  {sims / t0:9,.0f} sims/s")
    print(f"  process pool, 1 worker      {t1:6.2f} s")
    print(f"  process pool, 2 workers     {t2:6.2f} s  scaling 1 -> 2 workers: {t1 / t2:.2f}x")
    m_q, m_f = _memory(0.25), _memory(1.0)
    print(f"  peak memory: quarter grid {m_q:.0f} MiB, full grid {m_f:.0f} MiB "
          f"(ratio {m_f / m_q:.2f} for 4x the points)")
    sub = [(math.radians(720.0), 18.0), (math.radians(680.0), 2.0), (math.radians(320.0), 10.0)]
    t_start = time.perf_counter()
    agree = []
    for a, b in sub:
        c, _k = _scipy_search(a, b)
        i = int(np.argmin(np.abs(ds.amplitude.values - a)))
        j = int(np.argmin(np.abs(ds.frequency.values - b)))
        agree.append(abs(c - float(ds.critical_deviation[i, j])) <= math.radians(0.005))
    t_ref = (time.perf_counter() - t_start) / len(sub)
    print(f"  scipy reference loop: {t_ref:.2f} s per point on {len(sub)} points -> "
          f"{t_ref * n:.0f} s for the map; mvds {t0:.2f} s: ratio {t_ref * n / t0:,.0f}x "
          f"(points agree within the tolerance: {all(agree)})")
    print(f"  mvds map torsional peak rss this process: "
          f"{resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MiB")
    (plain, t_plain), (_p, t_plain2) = _plain_bisection(run), _plain_bisection(run)
    t_plain = min(t_plain, t_plain2)  # the best of two, as the map's time is the best of 3
    crit = ds.critical_deviation.values.ravel()
    diff = np.degrees(np.abs(plain - crit))
    ok = np.isfinite(diff)
    worst = float(diff[ok].max()) if ok.any() else math.nan
    print(f"  plain numba bisection (11 sims, full 20 s, 1 thread): {t_plain:.2f} s for "
          f"{plain.size} points; largest difference to the map {worst:.4f} deg "
          f"({int(np.sum(diff[ok] > 0.01))} points beyond 0.01 deg)")
    wall, compute = min(_cli_wall(), _cli_wall())  # the run with the smaller wall time
    print(f"  mvds map torsional from the shell: wall {wall:.2f} s, compute {compute:.2f} s "
          f"(start, NetCDF, CSV and figures {wall - compute:.2f} s)")
    print("issue 11 targets:")
    print(f"  Fig. 11 map compute {t0:.2f} s <= 2 s: {_met(t0 <= 2.0)}")
    print(f"  vs plain numba bisection {t_plain / t0:.1f}x >= 5x: {_met(t_plain / t0 >= 5.0)}")
    print(f"  same answers within 0.01 deg: {_met(ok.all() and worst <= 0.01)}")
    print(f"  CLI wall within about 1 s of compute ({wall - compute:.2f} s): "
          f"{_met(wall - compute <= 1.0)}")
    print(f"  memory flat in grid size (full / quarter {m_f / m_q:.2f} <= 1.2): "
          f"{_met(m_f / m_q <= 1.2)}")


if __name__ == "__main__":
    main()
