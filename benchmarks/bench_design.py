"""Benchmark: `mvds design` on the issue's example (examples/design_spec.toml: 5 free
variables, 1 uncertain range, 1 speed, 1 torsional case + the no-vibration case).

Prints, in one run: the time, evaluations and simulations of the search, the design found,
its verified worst case and mass; a reference at a larger budget in the same process (a
Sobol quasi-random search over the same box, 512 points, the constraint-feasible ones
simulated at the same screening points of the uncertain range and the same cases), and a
brute-force check around the optimum (every free variable moved by +-1 % of its range,
feasible neighbours only), with the ratios. Target (issue 8): < 60 s, within 3 % of the
optimum.

    python benchmarks/bench_design.py
"""

import math
import pathlib
import time

import numpy as np
from scipy.stats import qmc

from mvds import analytic
from mvds.parameters import TorsionalVibration
from mvds.search import critical_deviation
from mvds.studies import Conditions, evaluate
from mvds.studies.design import DesignSpec, solve

SPEC = pathlib.Path(__file__).resolve().parents[1] / "examples" / "design_spec.toml"


def worst_of(spec, X, names, tol):
    """Worst simulated critical angle (rad) of each row of X over mu_p at 3 Chebyshev-Lobatto
    points (the ends and the middle) and every case, batched with evaluate()."""
    mus = np.linspace(*spec.uncertain["valve_friction"], 3)
    n = X.shape[0]
    ch = {k: np.repeat(X[:, i], mus.size) for i, k in enumerate(names)}
    ch["valve_friction"] = np.tile(mus, n)
    worst = np.full(n, -np.inf)
    sims = 0
    for _label, tors, ax in spec.cases:
        e = evaluate("critical_deviation", spec.base, ch,
                     Conditions(speed=spec.speeds[0], torsional=tors, axial=ax,
                                tolerance=spec.search.tolerance))
        sims += e.simulations
        v = np.where(np.isfinite(e.values), e.values, math.pi / 2).reshape(n, mus.size)
        worst = np.maximum(worst, v.max(axis=1))
    return worst, sims


def feasible(spec, X, names):
    d = spec.base.replace(**{k: X[:, i] for i, k in enumerate(names)})
    q = analytic.derived_quantities(d)
    ok = np.ones(X.shape[0], bool)
    for kind, qty, limit in spec.constraints:
        ok &= (q[qty] <= limit) if kind == "max" else (q[qty] >= limit)
    return ok


def main():
    spec = DesignSpec.from_file(SPEC)
    names = list(spec.bounds)
    lo = np.array([spec.bounds[k][0] for k in names])
    hi = np.array([spec.bounds[k][1] for k in names])
    critical_deviation(spec.base, 4 * math.pi)  # compile outside the timings
    t0 = time.perf_counter()
    res = solve(spec)
    t_design = time.perf_counter() - t0
    b = res.best
    found = b["worst_critical_deviation"]
    print(f"design: {t_design:.1f} s, {res.evaluations} evaluations, {res.simulations} "
          f"simulations, {len(res.table)} candidates; meets_spec {res.meets_spec}")
    print("  design found: " + ", ".join(f"{k} = {v:.6g}" for k, v in b["design"].items()))
    print(f"  worst case {math.degrees(found):.4f} deg (verified) at {b['worst_case']['case']}, "
          f"valve_friction {b['worst_case']['uncertain']['valve_friction']:.4g}; "
          f"mass {b['block_mass']:.3f} kg")

    # reference 1: Sobol search at a larger budget, same screening
    t0 = time.perf_counter()
    X = lo + qmc.Sobol(d=len(names), seed=7).random(512) * (hi - lo)
    X = X[feasible(spec, X, names)]
    w, sims = worst_of(spec, X, names, spec.search.tolerance)
    i = int(np.argmin(w))
    ref_x = X[i]
    ref_d = spec.base.replace(**dict(zip(names, ref_x, strict=True)), valve_friction=0.10)
    ref = max(critical_deviation(ref_d, spec.speeds[0]).critical_deviation,
              critical_deviation(ref_d, spec.speeds[0], torsional=TorsionalVibration(
                  math.radians(720), 18.0)).critical_deviation)
    t_ref = time.perf_counter() - t0
    print(f"reference (Sobol, 512 points, {X.shape[0]} feasible, {sims} simulations): "
          f"{t_ref:.1f} s, best worst case {math.degrees(ref):.4f} deg (verified at mu_p 0.10)")

    # reference 2: brute force around the optimum (+-1 % of each range)
    x0 = np.array([b["design"][k] for k in names])
    nb = []
    for j in range(len(names)):
        for s in (-1, 1):
            v = x0.copy()
            v[j] = np.clip(v[j] + s * 0.01 * (hi[j] - lo[j]), lo[j], hi[j])
            nb.append(v)
    nb = np.unique(np.array(nb), axis=0)
    nb = nb[feasible(spec, nb, names)]
    wn, _ = worst_of(spec, nb, names, spec.search.tolerance) if nb.size else (np.array([]), 0)
    w0, _ = worst_of(spec, x0[None, :], names, spec.search.tolerance)
    best_nb = float(wn.min()) if wn.size else math.inf
    print(f"around the optimum: {nb.shape[0]} feasible neighbours, best "
          f"{math.degrees(best_nb):.4f} deg vs the design's {math.degrees(w0[0]):.4f} deg "
          f"(same screening); ratio neighbour/design {best_nb / w0[0]:.4f}")
    print(f"BENCH design: {t_design:.1f} s (target < 60 s), found/reference "
          f"{found / ref:.4f} (target <= 1.03), reference time/design time "
          f"{t_ref / t_design:.2f}")


if __name__ == "__main__":
    main()
