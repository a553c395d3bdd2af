"""Benchmark: the compiled dynamics engine against the scipy solve_ivp reference.

Same cases, same tolerances (rtol 1e-10, atol 1e-12), same outcome rules, in one run. Each
case simulates a set of deviations around the critical angle, as a bisection search does
(stop as soon as the outcome is decided; vibration cases run their full horizon). Prints
simulations per second for each engine and the ratio, the geometric mean of the ratios, and
the time of one Table 2 constant-speed simulation to a decided outcome.

    python benchmarks/bench_dynamics.py [N_PER_CASE]
"""

import math
import sys
import time

import numba
import numpy as np

from mvds import Design
from mvds.engine import kernel
from mvds.engine.layout import OutcomeKind, result_column
from mvds.parameters import AxialVibration, Operation, SolverSettings, TorsionalVibration
from mvds.presets import PAPER_HIGH_SPEED, PAPER_LOW_SPEED, SPEED_120_RPM
from mvds.simulation import kernel_inputs, simulate

W = SPEED_120_RPM  # 120 r/min
CASES = {
    "constant (120 r/min)": dict(speed=PAPER_HIGH_SPEED, devs=(6.8, 7.3), duration=300.0),
    "low speed (30 r/min)": dict(speed=PAPER_LOW_SPEED, devs=(6.5, 7.0), duration=300.0),
    "torsional 720-720cos18t": dict(speed=W, devs=(5.5, 7.0), duration=10.0,
                                    torsional=TorsionalVibration(W, 18.0, 0.0)),
    "axial E=10 mm F=100": dict(speed=PAPER_HIGH_SPEED, devs=(6.9, 7.2), duration=10.0,
                                axial=AxialVibration(0.010, 100.0, 0.0)),
    "coupled 720cos18t + 8 mm/80": dict(speed=W, devs=(5.5, 7.0), duration=10.0,
                                        torsional=TorsionalVibration(W, 18.0, 0.0),
                                        axial=AxialVibration(0.008, 80.0, 0.0)),
}


def _inputs(case, a_deg):
    solver = SolverSettings(stop_when_decided=True, duration=case["duration"])
    return kernel_inputs(Design(), Operation(deviation=math.radians(a_deg), speed=case["speed"]),
                         case.get("torsional"), case.get("axial"), solver=solver, record=False)


def main(n=20):
    design = Design()
    numba.set_num_threads(1)
    ratios = []
    # load the compiled pieces the scipy reference calls (numba cache) before timing it
    simulate(design, Operation(), solver=SolverSettings(duration=0.01), record=False,
             method="scipy")
    print(f"dynamics benchmark: {n} deviations per case, rtol 1e-10, single thread")
    print(f"{'case':30s} {'compiled sims/s':>16s} {'scipy sims/s':>13s} {'speed-up':>9s}"
          f" {'agree':>6s}")
    for name, case in CASES.items():
        devs = np.linspace(*case["devs"], n)
        kin = [_inputs(case, a) for a in devs]
        P = np.array([k[0] for k in kin])
        S = np.array([k[1] for k in kin])
        sh, fn = kin[0][2], kin[0][3]
        kernel.run_batch(P[:1], S[:1], sh, fn)  # compile / load cache
        reps = max(1, int(2000 / n)) if case["duration"] > 100 else max(1, int(200 / n))
        t0 = time.perf_counter()
        for _ in range(reps):
            out = kernel.run_batch(P, S, sh, fn)
        t_c = (time.perf_counter() - t0) / (reps * n)
        # scipy reference, through the same public API
        solver = SolverSettings(stop_when_decided=True, duration=case["duration"])
        sub = devs[:: max(1, n // 5)]
        t0 = time.perf_counter()
        ref = [simulate(design, Operation(deviation=math.radians(a), speed=case["speed"]),
                        torsional=case.get("torsional"), axial=case.get("axial"),
                        solver=solver, record=False, method="scipy").outcome for a in sub]
        t_s = (time.perf_counter() - t0) / sub.size
        idx = [int(np.argmin(np.abs(devs - a))) for a in sub]
        codes = result_column(out, "outcome")
        agree = all(OutcomeKind(codes[i]).label == o.kind for i, o in zip(idx, ref, strict=True))
        ratios.append(t_s / t_c)
        print(f"{name:30s} {1 / t_c:16,.0f} {1 / t_s:13,.1f} {t_s / t_c:8.0f}x {agree!s:>6s}")
    gm = math.exp(np.mean(np.log(ratios)))
    print(f"geometric-mean speed-up {gm:.0f}x (lowest {min(ratios):.0f}x)")

    # one Table 2 constant-speed simulation to a decided outcome
    p, s, sh, fn, _ = _inputs(CASES["constant (120 r/min)"], 7.04)
    buf = np.zeros((0, 7))
    kernel.run_kernel(p, s, sh, fn, buf)
    reps = 2000
    t0 = time.perf_counter()
    for _ in range(reps):
        kernel.run_kernel(p, s, sh, fn, buf)
    t_k = (time.perf_counter() - t0) / reps
    op = Operation(deviation=math.radians(7.04), speed=PAPER_HIGH_SPEED)
    fast = SolverSettings(stop_when_decided=True)
    simulate(design, op, solver=fast, record=False)
    t0 = time.perf_counter()
    for _ in range(200):
        simulate(design, op, solver=fast, record=False)
    t_api = (time.perf_counter() - t0) / 200
    print(f"Table 2, 7.04 deg, 120 r/min, to a decided outcome: kernel {t_k * 1e3:.3f} ms, "
          f"mvds.simulate() {t_api * 1e3:.3f} ms (incl. input validation and result objects)")
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    P = np.repeat(p[None, :], 4000, axis=0)
    S = np.repeat(s[None, :], 4000, axis=0)
    kernel.run_batch(P, S, sh, fn)
    t0 = time.perf_counter()
    kernel.run_batch(P, S, sh, fn)
    t_b = time.perf_counter() - t0
    print(f"batch of 4000 on {numba.config.NUMBA_NUM_THREADS} threads: "
          f"{4000 / t_b:,.0f} sims/s")


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:2]))
