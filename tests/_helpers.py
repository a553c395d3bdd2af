"""Test helpers and named tolerances."""

import math

#: Root-finder agreement: brentq (xtol ~1e-15) vs the reduced closed forms, rad.
ROOT_ATOL = 1e-11


def deg(x):
    return math.degrees(x)
