"""Uncertainty propagation (mvds.studies.uncertainty) against exact distributions.

With one uncertain input and alpha_c monotone in it, the q-quantile of alpha_c is alpha_c at
the input's q-quantile (or (1 - q)-quantile when decreasing), and P(alpha_c < t) is the input's
CDF at the inverse point. alpha_c is computed here from the reduced Eq. (11),
sin(alpha_c) = k / sin(theta*) with k of Eq. (6) and theta* solved by brentq in this file,
and checked against the paper's 7.03 deg.
"""

import math

import numpy as np
import pytest
from scipy import stats
from scipy.integrate import quad
from scipy.optimize import brentq

from mvds.parameters import Design, ParameterError
from mvds.studies.uncertainty import Distribution, uncertainty

THETA_STAR = brentq(lambda t: math.sin(t) * (math.pi - t) - 1 - math.cos(t), 0.1, 1.5,
                    xtol=1e-15)
D = Design()


def alpha_c_deg(mu=D.valve_friction, r_e=D.block_radius):
    k = (math.pi * mu * D.valve_pressure * D.valve_radius ** 3
         / (D.block_density * D.gravity * D.block_length * r_e ** 3))
    s = k / math.sin(THETA_STAR)
    return math.degrees(math.asin(s)) if s <= 1 else math.inf


def test_reference_is_the_paper():
    # Sec. 2.2 prints alpha_c = 7.03 deg, cut to two decimals (docs/theory.md, Sec. 3)
    assert math.floor(alpha_c_deg() * 100) / 100 == 7.03


def _close(est, se, exact, atol):
    """Estimate within 4 standard errors and within an absolute bound of the exact value."""
    assert abs(est - exact) <= 4 * se + 1e-12, (est, se, exact)
    assert abs(est - exact) <= atol, (est, exact)


def test_friction_uniform_quantiles_mean_and_probability_are_exact():
    lo, hi = 0.06, 0.10
    res = uncertainty({"valve_friction": Distribution("uniform", {"low": lo, "high": hi})},
                      samples=2 ** 14, seed=0, threshold=math.radians(7.0))
    s = res.summary()
    for q in ("0.05", "0.5", "0.95"):
        exact = alpha_c_deg(mu=lo + float(q) * (hi - lo))  # increasing in mu_p
        _close(s["quantiles_deg"][q], s["quantiles_se_deg"][q], exact, 2e-3)
    mean = quad(lambda m: alpha_c_deg(mu=m), lo, hi)[0] / (hi - lo)
    _close(s["mean_deg"], s["mean_se_deg"], mean, 1e-4)
    sq = quad(lambda m: (alpha_c_deg(mu=m) - mean) ** 2, lo, hi)[0] / (hi - lo)
    _close(s["std_deg"], s["std_se_deg"], math.sqrt(sq), 1e-3)
    # P(alpha_c < 7 deg) = P(mu < mu_7), sin(alpha_c) proportional to mu
    mu7 = D.valve_friction * math.sin(math.radians(7.0)) / math.sin(math.radians(alpha_c_deg()))
    _close(s["probability_below"], s["probability_below_se"], (mu7 - lo) / (hi - lo), 1e-3)
    assert s["samples"] == 2 ** 14 and s["no_solution_fraction"] == 0.0
    assert s["mean_ci_deg"][0] < s["mean_deg"] < s["mean_ci_deg"][1]


@pytest.mark.parametrize("sampler", ["random", "lhs"])
def test_normal_radius_quantiles_decreasing_input(sampler):
    m, sd = 0.040, 0.0003
    res = uncertainty({"r_E": Distribution("normal", {"mean": m, "std": sd})},
                      samples=2 ** 14, seed=5, sampler=sampler)
    s = res.summary()
    for q in ("0.05", "0.5", "0.95"):
        r_q = stats.norm.ppf(1.0 - float(q), m, sd)  # alpha_c decreases with r_E
        _close(s["quantiles_deg"][q], s["quantiles_se_deg"][q], alpha_c_deg(r_e=r_q), 0.01)


def test_designs_without_a_solution_are_counted_and_ranked_above_every_angle():
    lo, hi = 0.010, 0.030
    res = uncertainty({"block_radius": Distribution("uniform", {"low": lo, "high": hi})},
                      samples=2 ** 14, seed=1, threshold=math.radians(30.0))
    s = res.summary()
    # no solution where k > sin(theta*): r_E below r_crit
    r_crit = brentq(lambda r: alpha_c_deg(r_e=r) - 90.0 if alpha_c_deg(r_e=r) < 90 else 1.0,
                    lo, hi, xtol=1e-12)
    frac = (r_crit - lo) / (hi - lo)
    assert abs(s["no_solution_fraction"] - frac) < 2e-3
    assert s["no_solution"] == int(np.count_nonzero(~np.isfinite(res.values)))
    # quantiles: the designs without a solution rank above every angle (alpha_c decreases
    # with r_E, so the lowest angles come from the largest radii)
    q05 = alpha_c_deg(r_e=hi - 0.05 * (hi - lo))
    assert abs(s["quantiles_deg"]["0.05"] - q05) < 0.05
    assert s["quantiles_deg"]["0.95"] is None  # falls among the no-solution designs (frac > 5 %)
    # P(alpha_c < 30 deg) counts only designs that have a solution below 30 deg
    r30 = brentq(lambda r: alpha_c_deg(r_e=r) - 30.0, r_crit, hi)
    assert abs(s["probability_below"] - (hi - r30) / (hi - lo)) < 3e-3
    # mean: conditional on a solution
    mean = quad(lambda r: alpha_c_deg(r_e=r), r_crit, hi)[0] / (hi - r_crit)
    assert abs(s["mean_deg"] - mean) < 0.05


def test_reproducible_with_a_seed():
    d = {"valve_friction": Distribution("triangular", {"low": 0.06, "mode": 0.07, "high": 0.1})}
    a = uncertainty(d, samples=256, seed=11)
    b = uncertainty(d, samples=256, seed=11)
    c = uncertainty(d, samples=256, seed=12)
    assert np.array_equal(a.values, b.values) and a.summary()["quantiles_deg"] == \
        b.summary()["quantiles_deg"]
    assert not np.array_equal(a.values, c.values)


def test_distributions_follow_scipy_and_respect_bounds():
    u = np.array([0.01, 0.5, 0.99])
    tn = Distribution("truncnorm", {"mean": 0.08, "std": 0.05, "low": 0.07, "high": 0.09})
    x = tn.ppf(u)
    assert np.all((x >= 0.07) & (x <= 0.09))
    ln = Distribution("lognormal", {"median": 1e6, "sigma": 0.1})
    assert ln.ppf(0.5) == pytest.approx(1e6, rel=1e-12)
    assert ln.ppf(stats.norm.cdf(1.0)) == pytest.approx(1e6 * math.exp(0.1), rel=1e-10)
    tri = Distribution("triangular", {"low": 1.0, "mode": 1.0, "high": 2.0})
    assert tri.ppf(0.25) == pytest.approx(2.0 - math.sqrt(0.75), rel=1e-12)  # CDF 1-(2-x)^2


def test_to_xarray_and_convergence():
    res = uncertainty({"valve_friction": Distribution("uniform", {"low": 0.06, "high": 0.1})},
                      samples=1024, seed=0, threshold=math.radians(7.0))
    ds = res.to_xarray()
    assert ds.sizes["sample"] == 1024 and "valve_friction" in ds
    assert np.all(np.diff(ds.n.values) > 0) and ds.n.values[-1] == 1024
    assert ds.attrs["quantity"] == "alpha_c"
    # the standard error of the mean falls as samples grow
    se = ds.convergence_mean_se.values
    assert se[-1] < se[0]


def test_bad_input_is_refused_with_the_reason():
    u = {"valve_friction": Distribution("uniform", {"low": 0.06, "high": 0.1})}
    with pytest.raises(ParameterError, match="power of two"):
        uncertainty(u, samples=1000)
    with pytest.raises(ParameterError, match="std"):
        Distribution("normal", {"mean": 0.04, "std": 0.0})
    with pytest.raises(ParameterError, match="low"):
        Distribution("uniform", {"low": 0.1, "high": 0.06})
    with pytest.raises(ParameterError, match="mode"):
        Distribution("triangular", {"low": 0.06, "mode": 0.2, "high": 0.1})
    with pytest.raises(ParameterError, match="distribution"):
        Distribution("weibull", {"low": 0.0})
    with pytest.raises(ParameterError, match="truncnorm"):  # a normal tail below 0 m
        uncertainty({"block_radius": Distribution("normal", {"mean": 0.04, "std": 0.02})},
                    samples=1024)
    with pytest.raises(ParameterError, match="threshold"):
        uncertainty(u, samples=256, threshold=math.radians(95.0))
    with pytest.raises(ParameterError, match="replicates"):
        uncertainty(u, samples=256, replicates=1)
