"""Benchmark: global sensitivity and uncertainty propagation (issue 9 targets).

Prints, in one run, each study's time next to a reference computed in the same run, and the
ratio:

1. Sobol indices of alpha_c over 6 parameters with 2^14 base samples (target < 2 s), against
   a loop of single-design ``mvds.alpha_c`` calls over a subset (extrapolated to all
   N (D + 2) evaluations);
2. uncertainty of alpha_c with 2^20 (~10^6) samples (target < 2 s), against the same loop;
3. 1,000 simulated critical angles under the paper's strongest torsional vibration (target
   < 60 s), against a loop of single-design ``mvds.search.critical_deviation`` over a subset
   (extrapolated).

    python benchmarks/bench_uq.py [--quick]
"""

import math
import sys
import time

import numpy as np

import mvds
from mvds.parameters import Design, TorsionalVibration
from mvds.presets import TABLE1_RANGES
from mvds.search import critical_deviation
from mvds.studies import Conditions
from mvds.studies.sensitivity import sensitivity
from mvds.studies.uncertainty import Distribution, uncertainty

W = 4 * math.pi
TV = TorsionalVibration(math.radians(720.0), 18.0, 0.0)
BAND = {"block_density": (7.7e3, 7.9e3), "block_length": (0.999, 1.001),
        "block_radius": (0.0399, 0.0401), "valve_friction": (0.07, 0.09),
        "valve_pressure": (0.95e6, 1.05e6), "valve_radius": (0.01195, 0.01205)}


def _loop_alpha_c(inputs: dict, n: int) -> float:
    """Seconds per design of a Python loop of scalar alpha_c (Eq. 11) calls."""
    names = list(inputs)
    t0 = time.perf_counter()
    for i in range(n):
        mvds.alpha_c(Design(**{k: float(inputs[k][i]) for k in names}))
    return (time.perf_counter() - t0) / n


def bench_sobol():
    sensitivity({"block_radius": (0.036, 0.044)}, samples=64)  # warm SALib imports
    for label, ranges, policy in (("tolerance band, alpha_c", BAND, "refuse"),
                                  ("Table 1, extend (+ indicator)", dict(TABLE1_RANGES),
                                   "extend")):
        t0 = time.perf_counter()
        res = sensitivity(ranges, samples=2 ** 14, seed=0, nan_policy=policy)
        t = time.perf_counter() - t0
        inputs = {n: res.inputs[:, i] for i, n in enumerate(res.names)}
        per = _loop_alpha_c(inputs, 2000)
        ref = per * res.evaluations
        tm = res.timings
        print(f"sobol  6 params, N = 2^14 ({res.evaluations} evaluations), {label}: "
              f"{t:.2f} s (target < 2 s; SALib sampling {tm['sample']:.2f} s, mvds evaluation "
              f"{tm['evaluate']:.3f} s, SALib analysis with {res.resamples} bootstrap "
              f"resamples {tm['analyse']:.2f} s); loop of scalar alpha_c: "
              f"{per * 1e6:.0f} us/design -> {ref:.1f} s extrapolated; ratio {ref / t:.0f}x")


def bench_uncertainty():
    d = {"valve_friction": Distribution("uniform", {"low": 0.06, "high": 0.10}),
         "block_radius": Distribution("normal", {"mean": 0.040, "std": 0.0003}),
         "valve_pressure": Distribution("lognormal", {"median": 1e6, "sigma": 0.05})}
    uncertainty(d, samples=1024)  # warm
    for sampler, n in (("sobol", 2 ** 20), ("random", 10 ** 6)):
        t0 = time.perf_counter()
        res = uncertainty(d, samples=n, sampler=sampler, threshold=math.radians(7.0))
        t = time.perf_counter() - t0
        per = _loop_alpha_c(res.inputs, 2000)
        ref = per * n
        print(f"uncertainty alpha_c, {n} samples ({sampler}, 3 inputs): {t:.2f} s "
              f"(target < 2 s); loop of scalar alpha_c: {ref:.1f} s extrapolated; ratio "
              f"{ref / t:.0f}x")


def bench_simulated(n: int, subset: int):
    d = {"valve_friction": Distribution("uniform", {"low": 0.06, "high": 0.10})}
    cond = Conditions(speed=W, torsional=TV)
    uncertainty(d, "critical_deviation", conditions=cond, samples=16, sampler="random",
                replicates=2)  # warm the compiled kernels
    t0 = time.perf_counter()
    res = uncertainty(d, "critical_deviation", conditions=cond, samples=n, sampler="random",
                      replicates=8)
    t = time.perf_counter() - t0
    mu = res.inputs["valve_friction"][:subset]
    t1 = time.perf_counter()
    one = [critical_deviation(Design(valve_friction=float(m)), W, torsional=TV)
           for m in mu]
    per = (time.perf_counter() - t1) / subset
    diff = max(abs(a.critical_deviation - b) for a, b in zip(one, res.values[:subset],
                                                             strict=True))
    print(f"simulated critical_deviation under 720 deg/s x 18 rad/s, {n} designs: {t:.1f} s "
          f"(target < 60 s), {res.simulations} simulations; loop of critical_deviation over "
          f"{subset}: {per:.3f} s/design -> {per * n:.1f} s extrapolated; ratio "
          f"{per * n / t:.2f}x; max |difference| on the subset "
          f"{math.degrees(diff):.4f} deg")


def main():
    quick = "--quick" in sys.argv
    print(f"mvds {mvds.__version__}, numpy {np.__version__}")
    bench_sobol()
    bench_uncertainty()
    bench_simulated(200 if quick else 1000, 10 if quick else 20)


if __name__ == "__main__":
    main()
