"""The well a platform drills (mvds.well; docs/theory.md, section 23).

References: closed forms (the formation's push alone: dI/ds = F cos I, I = gd(F s); the
steady state of a constant steering vector, Eq. W4 solved by hand), the curvature vector
checked by hand on the high and right sides, a second position integration (RK4 of the
direction against minimum curvature), wellpathpy's minimum curvature as an oracle (optional),
a brute-force search of Eq. (W4) on the curve, and the critical-angle search for the jump.
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from mvds import Design, Drive
from mvds.errors import ParameterError
from mvds.search import critical_deviation
from mvds.units import UnitError, parse_rate
from mvds.well import curve as C
from mvds.well import model as M

R = math.radians
PER30 = R(1.0) / 30.0  # 1 deg/30 m in rad/m


def const_curve(e, w, top=90.0):
    inc = np.radians([0.0, top])
    return C.SteeringCurve(inc, np.array([e, e]), np.array([w, w]), np.zeros(2, int), (),
                           300.0, 150.0)


def test_formation_push_alone_follows_the_closed_form():
    F = PER30
    res = M.drill(const_curve(0.0, 0.0), M.WellPlan(F, 1e-12, depth=1500.0))
    s = res.path["md"]
    exact = 2 * np.arctan(np.tanh(F * s / 2))  # dI/ds = F cos I, I(0) = 0
    np.testing.assert_allclose(res.path["inclination"], exact, atol=1e-12)
    assert np.all(res.path["azimuth"][1:] == 0.0)  # toward the up-dip azimuth (north)
    assert res.survey["east_m"].abs().max() < 1e-9


def test_no_push_drills_a_straight_vertical_well():
    res = M.drill(const_curve(0.7, 0.7), M.WellPlan(0.0, 3 * PER30, depth=2000.0))
    s = res.summary()
    assert s["max_inclination_deg"] == 0.0 and s["lateral_drift_m"] == 0.0
    assert s["tvd_at_td_m"] == pytest.approx(2000.0)
    assert s["equilibrium_inclination_deg"] == 0.0


@pytest.mark.parametrize("rotation", ["clockwise", "counterclockwise"])
def test_correction_points_to_the_low_side_and_walks_against_the_rotation(rotation):
    # at I = 10 deg, A = 0 (north): h = (cos I, 0, -sin I), r = (0, 1, 0) (east, the right side
    # looking down); the block at theta from the low side in the shell's sense pushes the bit
    # toward it: -(e h + sigma w r)
    e, w, B = 0.6, 0.8, 3 * PER30
    plan = M.WellPlan(0.0, B, rotation=rotation)
    inc = R(10.0)
    t = (math.sin(inc), 0.0, math.cos(inc))
    k = M._rate(t, plan, np.radians([0.0, 90.0]), np.array([e, e]), np.array([w, w]))
    h = np.array([math.cos(inc), 0.0, -math.sin(inc)])
    r = np.array([0.0, 1.0, 0.0])
    sigma = 1.0 if rotation == "clockwise" else -1.0
    assert np.dot(k, h) == pytest.approx(-B * e)  # inclination drops at B e
    assert np.dot(k, r) == pytest.approx(-sigma * B * w)
    assert np.dot(k, t) == pytest.approx(0.0, abs=1e-15)
    # clockwise shell: the walk turns the well to the left (west when heading north)
    assert (k[1] < 0) == (rotation == "clockwise")


@pytest.mark.parametrize("rotation", ["clockwise", "counterclockwise"])
def test_constant_steering_reaches_the_hand_solved_steady_state(rotation):
    # Eq. (W4) with constant s: cos I* = B e / (F sqrt(1 - (B w / F)^2)), and
    # sin(A* - A_f) = -sigma B w / F
    B, F, e, w = 10 * PER30, 7 * PER30, 0.5, 0.3
    plan = M.WellPlan(F, B, depth=8000.0, formation_azimuth=R(30.0), rotation=rotation)
    res = M.drill(const_curve(e, w), plan)
    i_star = math.acos(B * e / (F * math.sqrt(1 - (B * w / F) ** 2)))
    sigma = 1.0 if rotation == "clockwise" else -1.0
    phi = math.asin(-sigma * B * w / F)
    assert res.equilibrium == pytest.approx(i_star, abs=1e-9)  # no jump: exact on the curve
    assert res.path["inclination"][-1] == pytest.approx(i_star, abs=1e-6)
    assert res.path["azimuth"][-1] == pytest.approx((R(30.0) + phi) % (2 * math.pi), abs=1e-6)


def test_pendulum_alone_never_lifts_a_vertical_well_and_drops_an_inclined_one():
    plan = M.WellPlan(0.0, 1e-12, pendulum=2 * PER30, depth=500.0)
    res = M.drill(const_curve(0.0, 0.0), plan)
    assert res.path["inclination"].max() == 0.0
    t = (math.sin(R(5)), 0.0, math.cos(R(5)))
    k = M._rate(t, plan, np.radians([0.0, 90.0]), np.zeros(2), np.zeros(2))
    h = np.array([math.cos(R(5)), 0.0, -math.sin(R(5))])
    assert np.dot(k, h) == pytest.approx(-2 * PER30 * math.sin(R(5)))


def test_minimum_curvature_agrees_with_the_integrated_path():
    B, F = 10 * PER30, 7 * PER30
    res = M.drill(const_curve(0.5, 0.3), M.WellPlan(F, B, depth=3000.0, survey_interval=10.0))
    p, sv = res.path, res.survey
    idx = np.searchsorted(p["md"], sv["md_m"].to_numpy())
    for a, b in (("north", "north_m"), ("east", "east_m"), ("tvd", "tvd_m")):
        np.testing.assert_allclose(sv[b].to_numpy(), p[a][idx], atol=0.02)


def test_minimum_curvature_against_wellpathpy():
    wp = pytest.importorskip("wellpathpy.mincurve")
    rng = np.random.default_rng(3)
    md = np.r_[0.0, np.cumsum(rng.uniform(5.0, 40.0, 60))]
    inc = np.r_[0.0, np.cumsum(rng.uniform(0.0, 0.05, 60))]
    azi = np.r_[0.0, np.mod(np.cumsum(rng.normal(0.0, 0.2, 60)), 2 * math.pi)]
    mine = M.minimum_curvature(md, inc, azi)
    tvd, n, e, dls = wp.minimum_curvature(md, np.degrees(inc), np.degrees(azi))
    np.testing.assert_allclose(mine["tvd"], tvd, atol=1e-9)
    np.testing.assert_allclose(mine["north"], n, atol=1e-9)
    np.testing.assert_allclose(mine["east"], e, atol=1e-9)
    np.testing.assert_allclose(np.degrees(mine["dls"]) * 30, dls, atol=1e-9)


def _table2_curve():
    grid = np.radians(np.arange(0.0, 10.01, 0.5))
    return C.steering_curve(Design(), Drive.of(4 * math.pi), grid, duration=300.0)


@pytest.fixture(scope="module")
def table2():
    return _table2_curve()


def test_curve_jumps_at_the_critical_deviation_angle(table2):
    assert len(table2.jumps) == 1
    j = table2.jumps[0]
    crit = critical_deviation(Design(), 4 * math.pi)
    assert math.degrees(j["inclination"]) == pytest.approx(math.degrees(crit.critical_deviation),
                                                           abs=0.01)
    assert math.hypot(*j["below"]) < 0.05 and math.hypot(*j["above"]) > 0.99
    assert j["width"] <= C.JUMP_TOLERANCE


def test_equilibrium_against_a_direct_search_of_the_curve(table2):
    B = 3 * PER30
    for F in (0.5 * PER30, 1.0 * PER30, 2.0 * PER30):
        plan = M.WellPlan(F, B)
        i_eq = M.equilibrium(table2, plan)
        fine = np.linspace(0.0, table2.inclination[-1], 200_001)
        e, w = table2.at(fine)
        g = M.balance(fine, e, w, plan)
        assert i_eq == pytest.approx(fine[np.argmax(g >= 0)], abs=1e-4)
        # the small-angle form |s(I*)| B = F lands on the same jump
        first = fine[np.argmax(np.hypot(e, w) * B >= F)]
        assert i_eq == pytest.approx(first, abs=1e-4)


def test_the_well_parks_at_the_critical_angle(table2):
    jump = table2.jumps[0]["inclination"]
    F, B = PER30, 3 * PER30
    res = M.drill(table2, M.WellPlan(F, B, depth=3000.0, step=0.25))
    s = res.summary()
    assert s["inclination_at_td_deg"] == pytest.approx(math.degrees(jump), abs=0.01)
    assert s["max_inclination_deg"] < math.degrees(jump) + 0.01
    assert s["equilibrium_inclination_deg"] == pytest.approx(math.degrees(jump), abs=1e-3)
    # sliding along the jump (Filippov): the tool's mean is s = l s_above + (1 - l) s_below
    # with both balances, F cos I cos(phi) = B e and F sin(phi) = -B w, holding
    (ea, wa), (eb, wb) = table2.jumps[0]["above"], table2.jumps[0]["below"]

    def mix(lam):
        return lam * ea + (1 - lam) * eb, lam * wa + (1 - lam) * wb

    lam = brentq(lambda lam: (B * mix(lam)[0] / (F * math.cos(jump))) ** 2
                 + (B * mix(lam)[1] / F) ** 2 - 1, 0.0, 1.0)
    e, w = mix(lam)
    phi = math.atan2(-B * w / F, B * e / (F * math.cos(jump)))
    assert s["azimuth_at_td_deg"] == pytest.approx(360 + math.degrees(phi), abs=0.05)
    assert 300.0 < s["lateral_drift_m"] < 400.0


def test_every_stable_balance_point_against_a_direct_scan():
    """A curve whose steering rises, falls and rises again (as under a drill string's
    stick-slip) balances the push at two inclinations; the first is the equilibrium."""
    inc = np.radians([0.0, 2.0, 4.0, 6.0, 8.0, 10.0])
    e = np.array([0.1, 0.5, 0.1, 0.1, 0.9, 0.9])
    curve = C.SteeringCurve(inc, e, np.zeros(6), np.zeros(6, int), (), 300.0, 150.0)
    plan = M.WellPlan(PER30, 3 * PER30)  # balances where e(I) B = F cos I, e about 1/3
    pts = M.balance_points(curve, plan)
    fine = np.linspace(0.0, inc[-1], 400_001)
    g = M.balance(fine, *curve.at(fine), plan)
    ups = fine[1:][(g[1:] >= 0) & (g[:-1] < 0)]
    assert len(pts) == len(ups) == 2
    np.testing.assert_allclose(pts, ups, atol=1e-4)
    assert M.equilibrium(curve, plan) == pts[0]
    assert M.balance_points(curve, M.WellPlan(0.0, 3 * PER30)) == [0.0]
    assert M.balance_points(curve, M.WellPlan(4 * PER30, 3 * PER30)) == []


def test_a_push_beyond_the_tool_has_no_equilibrium(table2):
    res = M.drill(table2, M.WellPlan(4 * PER30, 3 * PER30, depth=1500.0))
    s = res.summary()
    assert s["equilibrium_inclination_deg"] is None
    assert s["equilibrium"] == "none: the tool cannot hold the well"
    assert s["beyond_curve"]  # it went past the curve's 10 deg


@pytest.mark.parametrize(("text", "per30"), [("1 deg/30 m", 1.0), ("deg/30m", 1.0),
                                             ("3 deg/100 ft", 3 * 30 / 30.48),
                                             ("0.5 deg/(10 m)", 1.5)])
def test_rates_read_as_drillers_write_them(text, per30):
    assert math.degrees(parse_rate(text, "x")) * 30 == pytest.approx(per30)


@pytest.mark.parametrize("text", ["2 Hz", "3 deg", "1 deg/0 m", "1 deg/-3 m", "abc",
                                  "1 deg/30 s", "nan deg/30 m"])
def test_rates_that_are_not_an_angle_per_length_are_refused(text):
    with pytest.raises(UnitError, match="x: "):
        parse_rate(text, "x")


@pytest.mark.parametrize(("kw", "match"), [
    ({"tool_build": 0.0}, "tool_build"), ({"formation_tendency": -1e-3}, "formation_tendency"),
    ({"formation_tendency": math.inf}, "formation_tendency"), ({"depth": 0.0}, "depth"),
    ({"depth": 1e6}, "depth"), ({"kickoff_depth": 5000.0}, "kickoff_depth"),
    ({"step": 0.0}, "step"), ({"step": 1e-4}, "step"), ({"survey_interval": 0.5}, "survey"),
    ({"rotation": "left"}, "rotation"), ({"pendulum": R(90) / 30}, "pendulum")])
def test_bad_plans_are_refused_naming_the_field(kw, match):
    base = {"formation_tendency": PER30, "tool_build": 3 * PER30}
    with pytest.raises(ParameterError, match=match):
        M.WellPlan(**{**base, **kw})


def test_curve_refuses_bad_grids():
    for grid in ([R(1.0)], [R(2.0), R(1.0)], [R(-1.0), R(1.0)], [R(1.0), R(91.0)],
                 [0.0, math.nan]):
        with pytest.raises(ParameterError, match="inclinations"):
            C.steering_curve(Design(), Drive.of(4 * math.pi), np.array(grid))


def test_push_alone_positions_follow_the_closed_form():
    # I = gd(F s): north = ln(cosh(F s)) / F, TVD = gd(F s) / F
    F = 2 * PER30
    res = M.drill(const_curve(0.0, 0.0), M.WellPlan(F, 1e-12, depth=1200.0, step=2.0))
    s = res.path["md"]
    np.testing.assert_allclose(res.path["north"], np.log(np.cosh(F * s)) / F, atol=1e-9)
    np.testing.assert_allclose(res.path["tvd"], 2 * np.arctan(np.tanh(F * s / 2)) / F,
                               atol=1e-9)
    sv = res.survey
    md = sv["md_m"].to_numpy()
    # minimum curvature takes arcs of constant curvature between stations 30 m apart; the
    # curvature F cos I varies along them: 1e-4 of the distance
    np.testing.assert_allclose(sv["north_m"], np.log(np.cosh(F * md)) / F, rtol=2e-4,
                               atol=1e-9)


def test_a_steep_continuous_stretch_is_not_a_jump():
    grid = np.radians([0.0, 6.5, 7.0, 7.5, 10.0])
    c = C.steering_curve(Design(), Drive.of(4 * math.pi), grid)
    assert len(c.jumps) == 1
    assert math.degrees(c.jumps[0]["inclination"]) == pytest.approx(6.974, abs=0.005)


def test_a_coarse_step_warns_of_the_chatter():
    with pytest.warns(UserWarning, match="chatters by about"):
        M.drill(const_curve(0.5, 0.0), M.WellPlan(PER30, 3 * PER30, depth=600.0, step=50.0))


def test_default_survey_interval_follows_the_step_and_the_depth():
    assert M.WellPlan(PER30, PER30).survey_interval == 30.0
    assert M.WellPlan(PER30, PER30, depth=10.0).survey_interval == 10.0
    assert M.WellPlan(PER30, PER30, step=50.0).survey_interval == 50.0
    with pytest.raises(ParameterError, match="formation_azimuth"):
        M.WellPlan(PER30, PER30, formation_azimuth=1e300)
