"""Plate-valve friction laws (numba).

``coulomb`` (default) is exact Coulomb friction with stiction; it lives in the integrator as
two modes (slip with mu_d, stick while the torque needed stays within the static limit), so
here it only needs the sign convention. ``regularized`` is the paper's Eq. (31): a continuous
friction coefficient of the sliding velocity v of the upper plate valve relative to the lower
one (v > 0: the block turns faster than the shell), built from the cubic STEP function:

* abs(v) >= v_d: mu = -sign(v) mu_d
* v_s <= abs(v) < v_d: mu = -sign(v) STEP(abs(v), v_s, mu_s, v_d, mu_d)
* abs(v) < v_s: mu = STEP(v, -v_s, mu_s, v_s, -mu_s)

The printed Eq. (31) writes the middle branch as STEP(abs(v), v_d, mu_d, v_s, mu_s) over
"v_s < abs(v) < v_d", i.e. the same cubic written from its other end; with v_s < v_d (Table 2:
0.01 and 0.02 mm/s) mvds writes it with increasing abscissae, as the Adams STEP requires.
Velocities here are angular (rad/s): v / r_eff, with the effective radius chosen by the caller.

``stribeck``: stick and slip modes as Coulomb, but in slip the coefficient falls with the
sliding speed v from mu_s at rest to mu_d (the Stribeck curve; Armstrong-Helouvry, Dupont and
Canudas de Wit 1994, Eq. 4): mu(v) = mu_d + (mu_s - mu_d) exp(-(abs(v) / v_S)^delta). The
viscous film drag c_v v of the same law is added by the caller (it is a torque, not a
coefficient). The registry of the laws is :mod:`mvds.dynamics.laws`.
"""

from __future__ import annotations

import math

from .._jit import njit
from .contact import step

__all__ = ["regularized_mu", "smooth_sign", "stribeck_mu"]


@njit(cache=True)
def regularized_mu(dw, mu_d, mu_s, ws, wd):
    """Signed friction coefficient of Eq. (31) at relative angular velocity dw (block minus
    shell, rad/s); ws, wd are the transition velocities v_s / r_eff, v_d / r_eff (rad/s)."""
    a = abs(dw)
    if a >= wd:
        return -mu_d if dw > 0 else mu_d
    if a >= ws:
        m = step(a, ws, mu_s, wd, mu_d)
        return -m if dw > 0 else m
    return step(dw, -ws, mu_s, ws, -mu_s)


@njit(cache=True)
def smooth_sign(x, width):
    """sign(x) smoothed by the cubic STEP over [-width, width] (bearing friction in the
    regularized law)."""
    return step(x, -width, -1.0, width, 1.0)


@njit(cache=True)
def stribeck_mu(dw, mu_d, mu_s, w_s, delta):
    """Magnitude of the Stribeck friction coefficient at relative angular speed dw (rad/s;
    its sign does not matter): mu_d + (mu_s - mu_d) exp(-(abs(dw) / w_s)^delta), with
    w_s = v_S / r_eff the Stribeck speed in rad/s (docs/theory.md, section 9)."""
    return mu_d + (mu_s - mu_d) * math.exp(-((abs(dw) / w_s) ** delta))
