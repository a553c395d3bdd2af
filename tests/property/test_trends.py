"""Invariants of the analytic model over the Table 1 design space (hypothesis)."""

import math
import warnings

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import mvds
from mvds import Design, analytic, presets

R = presets.TABLE1_RANGES


def _in_range(name):
    lo, hi = R[name]
    return st.floats(lo, hi, allow_nan=False)


designs = st.builds(
    lambda rho, l, rE, mu, P, rp: Design(block_density=rho, block_length=l, block_radius=rE,
                                         valve_friction=mu, valve_static_friction=mu * 1.25,
                                         valve_pressure=P, valve_radius=rp),
    _in_range("block_density"), _in_range("block_length"), _in_range("block_radius"),
    _in_range("valve_friction"), _in_range("valve_pressure"), _in_range("valve_radius"),
)

#: Fig. 5: alpha_c rises with mu_p, P, r_p and falls with rho, l, r_E.
TRENDS = {"valve_friction": +1, "valve_pressure": +1, "valve_radius": +1,
          "block_density": -1, "block_length": -1, "block_radius": -1}


@settings(max_examples=200, deadline=None)
@given(designs, st.sampled_from(sorted(TRENDS)), st.floats(1.001, 1.2))
def test_fig5_trends(d, name, factor):
    base = mvds.alpha_c(d)
    assume(math.isfinite(base))
    change = {name: getattr(d, name) * factor}
    if name == "valve_friction":
        change["valve_static_friction"] = change[name] * 1.25
    if name == "block_radius":  # keep the block inside the shell (r_S does not enter alpha_c)
        change["shell_inner_radius"] = 1.3 * change[name]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mvds.RangeWarning)
        moved = mvds.alpha_c(d.replace(**change))
    assume(math.isfinite(moved))
    assert np.sign(moved - base) == TRENDS[name]


@settings(max_examples=200, deadline=None)
@given(designs, st.floats(0.0, 1.0))
def test_alpha_l_le_alpha_c_prime_le_alpha_c(d, frac):
    oc = mvds.omega_c(d)
    assume(math.isfinite(oc))
    a_p = mvds.alpha_c_prime(d, frac * oc)
    assert mvds.alpha_l(d) - 1e-12 <= a_p <= mvds.alpha_c(d) + 1e-12


@settings(max_examples=100, deadline=None)
@given(designs, st.floats(0.0, 20.0), st.floats(0.0, 20.0))
def test_alpha_crit_non_decreasing_in_speed(d, s1, s2):
    lo, hi = sorted((s1, s2))
    a1, a2 = mvds.alpha_crit(d, lo), mvds.alpha_crit(d, hi)
    assume(math.isfinite(a1) and math.isfinite(a2))
    assert a1 <= a2 + 1e-13


@settings(max_examples=100, deadline=None)
@given(designs)
def test_theta_c_tends_to_90_deg_at_alpha_l(d):
    al = mvds.alpha_l(d)
    assume(math.isfinite(al) and al < 1.2)
    eps = np.array([1e-2, 1e-3, 1e-4, 1e-6, 1e-8])
    th = np.degrees(mvds.theta_c(d, al + eps))
    assert np.all(np.diff(th) > 0)  # monotonically closer to 90 deg
    assert np.all(th < 90.0)
    # asymptotically sin(theta_C) = 1 - eps cot(alpha_l): (pi/2 - theta_C)^2 / (2 eps) -> cot
    gap = np.radians(90.0 - th[-1])
    assert gap**2 / (2 * eps[-1]) == pytest.approx(1 / math.tan(al), rel=1e-2)


@settings(max_examples=100, deadline=None)
@given(designs, st.floats(0.0, 15.0))
def test_stiction_never_lowers_the_critical_angle(d, speed):
    a0, a1 = mvds.alpha_crit(d, speed), mvds.alpha_crit(d, speed, stiction=True)
    assume(math.isfinite(a0) and math.isfinite(a1))
    assert a1 >= a0 - 1e-12


@settings(max_examples=100, deadline=None)
@given(designs, st.floats(0.0, 1.0))
def test_settles_above_and_rotates_below_alpha_crit(d, speed_frac):
    speed = 12.56 * speed_frac
    ac = mvds.alpha_crit(d, speed)
    assume(math.isfinite(ac) and ac < 1.5)
    assert analytic.energy_margin(d, ac * (1 - 1e-6), speed) > 0
    assert analytic.energy_margin(d, ac * (1 + 1e-6), speed) < 0
