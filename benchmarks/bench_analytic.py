"""Benchmark: the vectorised analytic model over 1e6 random Table 1 designs.

Times alpha_c (Eq. 11) and alpha_crit (Eqs. 11/21, random shell speeds 0-12.56 rad/s) on
N = 1e6 designs, and in the same run a reference: scipy's brentq on Eq. (11) / Eq. (21) as
printed, one design at a time, on a subsample; prints designs per second and the ratio.

    python benchmarks/bench_analytic.py [N] [N_REF]
"""

import math
import sys
import time
import warnings

import numpy as np
from scipy.optimize import brentq

import mvds
from mvds import analytic


def _timeit(fn, repeat=3):
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _scalar(d, i):
    return mvds.Design(**{s.name: float(np.broadcast_to(getattr(d, s.name), d.shape)[i])
                          for s in mvds.Design.SPECS})


def main(n=1_000_000, n_ref=2000):
    warnings.simplefilter("ignore", mvds.RangeWarning)
    d = mvds.table1_sample(n, seed=1)
    speed = np.random.default_rng(2).uniform(0.0, 12.56, n)

    t_ac, ac = _timeit(lambda: mvds.alpha_c(d))
    t_acrit, acrit = _timeit(lambda: mvds.alpha_crit(d, speed))
    t_st, _ = _timeit(lambda: mvds.alpha_crit(d, speed, stiction=True), repeat=1)

    # reference: brentq per design on the printed equations
    refs = [_scalar(d, i) for i in range(n_ref)]
    t0 = time.perf_counter()
    ref_ac = []
    for di in refs:
        lo, hi = mvds.alpha_l(di), math.pi / 2
        f = lambda a, di=di: analytic.eq11_residual(di, a)  # noqa: E731
        ok = math.isfinite(lo) and f(hi) < 0
        ref_ac.append(brentq(f, lo + 1e-14, hi, xtol=1e-14) if ok else math.nan)
    t_ref_ac = (time.perf_counter() - t0) / n_ref

    t0 = time.perf_counter()
    ref_acrit = []
    for i, di in enumerate(refs):
        s = speed[i]
        oc = mvds.omega_c(di)
        if math.isfinite(oc) and s >= oc:
            ref_acrit.append(ref_ac[i])
            continue
        lo = mvds.alpha_l(di)
        f = lambda a, di=di, s=s: analytic.eq21_residual(di, a, s)  # noqa: E731
        ok = math.isfinite(lo) and f(math.pi / 2) < 0 and f(lo + 1e-12) > 0
        ref_acrit.append(brentq(f, lo + 1e-12, math.pi / 2, xtol=1e-14) if ok else math.nan)
    t_ref_acrit = (time.perf_counter() - t0) / n_ref

    err_ac = np.nanmax(np.abs(np.array(ref_ac) - ac[:n_ref]))
    err_acrit = np.nanmax(np.abs(np.array(ref_acrit) - acrit[:n_ref]))
    nan_frac = np.isnan(ac).mean()
    print(f"analytic benchmark: N = {n:,} random Table 1 designs "
          f"({100 * nan_frac:.1f} % have no alpha_c: Eq. 11 unsolvable)")
    print(f"  alpha_c     vectorised {t_ac:8.3f} s  {n / t_ac:12,.0f} designs/s | "
          f"brentq loop {1 / t_ref_ac:9,.0f} designs/s | speed-up {t_ref_ac * n / t_ac:8.0f}x"
          f" | max |diff| {err_ac:.1e} rad")
    print(f"  alpha_crit  vectorised {t_acrit:8.3f} s  {n / t_acrit:12,.0f} designs/s | "
          f"brentq loop {1 / t_ref_acrit:9,.0f} designs/s | speed-up "
          f"{t_ref_acrit * n / t_acrit:8.0f}x | max |diff| {err_acrit:.1e} rad")
    print(f"  alpha_crit (stiction, Chandrupatla bracketing) {t_st:8.3f} s  "
          f"{n / t_st:12,.0f} designs/s")


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:3]))
