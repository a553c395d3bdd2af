"""The dynamics engine: conservation laws, first integrals, closed forms, the two friction
laws, the two contact models, compiled vs scipy reference, convergence."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

import mvds
from mvds import Design, analytic
from mvds.dynamics import contact as C
from mvds.dynamics import excitation as X
from mvds.parameters import (
    AxialVibration,
    ContactModel,
    FrictionModel,
    Operation,
    ParameterError,
    SolverSettings,
    TorsionalVibration,
)
from mvds.simulation import SpeedProfile, simulate, simulate_many

#: Energy drift allowed over 100 swings without friction or damping (issue 3: 1e-8).
ENERGY_RTOL = 1e-8
#: Tight solver for conservation checks.
TIGHT = dict(rtol=1e-12, atol=1e-14)


def op(deg, speed=12.56):
    return Operation(deviation=math.radians(deg), speed=speed)


def test_energy_is_conserved_without_friction_and_damping():
    with pytest.warns(mvds.RangeWarning):  # mu_p = 0 is outside Table 1
        d = Design(valve_friction=0.0, valve_static_friction=0.0, damping=0.0)
    res = simulate(d, op(8.0), initial_angle=math.radians(60),
                   solver=SolverSettings(duration=150.0, **TIGHT))
    tr = res.trajectory
    swings = np.count_nonzero(np.diff(np.sign(tr.omega)) != 0)
    assert swings >= 100
    e0 = tr.energy[0]
    assert np.max(np.abs(tr.energy - e0)) / e0 < ENERGY_RTOL
    assert res.outcome.kind == "oscillates"


def test_dynamic_friction_stays_on_the_first_integral_of_eq28():
    d = Design(damping=0.0)
    a = math.radians(8.0)
    res = simulate(d, op(8.0, speed=50.0), solver=SolverSettings(duration=20.0, **TIGHT))
    tr = res.trajectory
    A = analytic.friction_rate(d)
    B = analytic.gravity_rate(d, a)
    resid = 0.5 * tr.omega**2 - (A * tr.theta + B * np.cos(tr.theta) - B)
    assert np.all(tr.omega < 50.0)  # always slipping forward
    assert np.max(np.abs(resid)) / (A * math.pi) < 1e-9
    assert res.outcome.max_deflection == pytest.approx(mvds.max_deflection(d, a), abs=1e-9)


def test_settled_angle_is_the_lower_critical_deflection_angle():
    d = Design(damping=0.02)  # settles within seconds
    for deg in (7.5, 9.0):
        res = simulate(d, op(deg), solver=SolverSettings(duration=120.0))
        o = res.outcome
        assert o.kind == "settles"
        assert o.settled_angle == pytest.approx(mvds.theta_c(d, math.radians(deg)),
                                                abs=SolverSettings().settle_tolerance)
        assert 0 < o.stable_time < 120.0


@pytest.mark.parametrize(("speed", "stiction"), [(12.56, False), (3.14, False), (3.14, True)])
def test_ideal_platform_flips_at_the_analytic_critical_angle(speed, stiction):
    """No damping: the simulated threshold is the kinetic-energy theorem's (Eqs. 11, 21)."""
    d = Design(damping=0.0) if stiction else Design(damping=0.0, valve_static_friction=0.08)
    ac = mvds.alpha_crit(d, speed, stiction=stiction)
    delta = math.radians(1e-4)
    fast = SolverSettings(stop_when_decided=True)
    below = simulate(d, Operation(deviation=ac - delta, speed=speed), solver=fast).outcome
    above = simulate(d, Operation(deviation=ac + delta, speed=speed), solver=fast).outcome
    assert below.rotates and not above.rotates


def test_regularized_and_coulomb_agree_for_table2():
    d = Design()
    for speed, deg in ((12.56, 6.90), (12.56, 7.10), (3.14, 6.70), (3.14, 6.90)):
        outs = [simulate(d, op(deg, speed), friction=FrictionModel(law=law),
                         solver=SolverSettings(stop_when_decided=True)).outcome
                for law in ("coulomb", "regularized")]
        assert outs[0].rotates == outs[1].rotates, (speed, deg)
    # settled angle at 120 r/min
    settled = [simulate(Design(damping=0.02), op(8.0), friction=FrictionModel(law=law),
                        solver=SolverSettings(duration=60.0)).outcome.settled_angle
               for law in ("coulomb", "regularized")]
    assert settled[0] == pytest.approx(settled[1], abs=1e-6)


def test_results_converge_as_tolerances_tighten():
    d = Design()
    vals = []
    for rtol in (1e-6, 1e-8, 1e-10, 1e-12):
        o = simulate(d, op(7.1), solver=SolverSettings(rtol=rtol, atol=rtol * 1e-2,
                                                       stop_when_decided=True)).outcome
        vals.append(o.max_deflection)
    errs = np.abs(np.array(vals[:-1]) - vals[-1])
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 1e-8


CASES = {
    "constant": dict(operation=op(7.1)),
    "low_speed": dict(operation=op(6.9, 3.14)),
    "torsional": dict(operation=op(6.5, 4 * math.pi),
                      torsional=TorsionalVibration(4 * math.pi, 18.0, 0.0)),
    "axial": dict(operation=op(7.05), axial=AxialVibration(0.010, 100.0, 0.0)),
    "coupled": dict(operation=op(6.5, 4 * math.pi),
                    torsional=TorsionalVibration(4 * math.pi, 18.0, 0.0),
                    axial=AxialVibration(0.008, 80.0, 0.0)),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_compiled_and_scipy_agree(case):
    kw = dict(CASES[case])
    solver = SolverSettings(duration=8.0)
    a = simulate(solver=solver, **kw).outcome
    b = simulate(solver=solver, method="scipy", **kw).outcome
    assert a.kind == b.kind
    assert a.max_deflection == pytest.approx(b.max_deflection, abs=1e-7)
    assert a.theta_range[0] == pytest.approx(b.theta_range[0], abs=1e-6)
    assert a.theta_range[1] == pytest.approx(b.theta_range[1], abs=1e-6)
    assert a.n_stick_phases == b.n_stick_phases


def test_rigid_and_compliant_contact_agree_at_high_stiffness():
    d = Design()
    ax = AxialVibration(0.010, 100.0, 0.0)
    f0 = d.valve_pressure * math.pi * d.valve_radius**2
    cm = ContactModel()
    resp = C.axial_response(f0, cm.axial_mass, cm.stiffness * 100, cm.exponent, cm.max_damping,
                            cm.max_penetration, ax.amplitude, ax.frequency)
    rigid = f0 - cm.axial_mass * ax.amplitude * ax.frequency**2 * np.sin(ax.frequency * resp.t)
    late = resp.t > resp.periodic_from
    # stiffer contact -> closer to rigid (the residual is the damper's phase lag)
    resp1 = C.axial_response(f0, cm.axial_mass, cm.stiffness, cm.exponent, cm.max_damping,
                             cm.max_penetration, ax.amplitude, ax.frequency)
    rigid1 = f0 - cm.axial_mass * ax.amplitude * ax.frequency**2 * np.sin(ax.frequency * resp1.t)
    late1 = resp1.t > resp1.periodic_from
    err100 = np.max(np.abs(resp.contact_force[late] - rigid[late]))
    err1 = np.max(np.abs(resp1.contact_force[late1] - rigid1[late1]))
    assert err100 < err1 < 0.01 * f0
    o_c = simulate(d, op(7.05), axial=ax, solver=SolverSettings(duration=5.0)).outcome
    o_r = simulate(d, op(7.05), axial=ax, contact=ContactModel(model="rigid"),
                   solver=SolverSettings(duration=5.0)).outcome
    assert o_c.max_deflection == pytest.approx(o_r.max_deflection, abs=1e-4)


def test_contact_force_fluctuates_about_the_static_load():
    """Section 4.2 / Fig. 14: F_n oscillates about P pi r_p^2 (the paper's ~454 N)."""
    d = Design()
    f0 = d.valve_pressure * math.pi * d.valve_radius**2
    assert f0 == pytest.approx(452.4, abs=0.05)
    cm = ContactModel()
    resp = C.axial_response(f0, cm.axial_mass, cm.stiffness, cm.exponent, cm.max_damping,
                            cm.max_penetration, 0.010, 100.0)
    late = resp.contact_force[resp.t > resp.periodic_from]
    assert late.mean() == pytest.approx(f0, rel=1e-6)
    amp = 0.5 * (late.max() - late.min())
    assert amp == pytest.approx(cm.axial_mass * 0.010 * 100.0**2, rel=0.01)
    assert not resp.separated and resp.periodic


def test_heavy_axial_mass_opens_the_contact_and_rigid_refuses():
    with pytest.raises(ParameterError, match="rigid axial contact would open"):
        simulate(Design(), op(7.1), axial=AxialVibration(0.010, 100.0, 0.0),
                 contact=ContactModel(model="rigid", axial_mass=20.0))
    cm = ContactModel(axial_mass=20.0)
    f0 = 452.389
    resp = C.axial_response(f0, cm.axial_mass, cm.stiffness, cm.exponent, cm.max_damping,
                            cm.max_penetration, 0.010, 100.0, max_periods=16)
    assert resp.separated and np.min(resp.contact_force) == 0.0


def test_severity_classes():
    # Section 4.3: (4 mm, 50) ~ 1 g mild, (8 mm, 80) ~ 5 g moderate, (10 mm, 100) ~ 10 g severe
    g = 9.8
    for (E, F), (cls, level) in {(0.004, 50): ("mild", 1), (0.008, 80): ("moderate", 5),
                                 (0.010, 100): ("severe", 10)}.items():
        ax = AxialVibration(E, F, 0.0)
        assert ax.severity(g) == cls
        assert round(ax.peak_acceleration / g) == level
    w = 4 * math.pi
    assert TorsionalVibration(0.2 * w, 10, 0).severity(w) == "mild"
    assert TorsionalVibration(0.5 * w, 10, 0).severity(w) == "moderate"
    assert TorsionalVibration(1.0 * w, 10, 0).severity(w) == "severe"


def test_shell_inputs_closed_forms():
    sh = X.pack_shell(2.0, [(1.5, 3.0, 0.4)], [1.0, 2.0, 2.0, 4.0], [0.0, 3.0, 1.0, 1.0])
    for t in (0.3, 1.5, 2.5, 5.0):
        assert X.shell_angle(t, sh) == pytest.approx(
            quad(lambda u: X.shell_speed(u, sh), 0, t, points=[1.0, 2.0, 4.0],
                 epsabs=1e-13, epsrel=1e-13)[0], abs=1e-10)
        h = 1e-6
        if abs(t - 2.0) > 1e-3:
            num = (X.shell_speed(t + h, sh) - X.shell_speed(t - h, sh)) / (2 * h)
            assert X.shell_accel(t, sh) == pytest.approx(num, rel=1e-6, abs=1e-6)
    assert X.next_breakpoint(1.5, sh) == 2.0
    assert X.shell_speed(2.0, sh) == pytest.approx(2.0 - 1.5 * math.cos(6.4) + 1.0)  # after step
    assert X.is_constant(X.pack_shell(3.0))
    assert not X.is_constant(sh)


def test_speed_profile_csv(tmp_path):
    f = tmp_path / "speed.csv"
    f.write_text("time_s,rpm\n0,0\n5,120\n30,120\n")
    prof = SpeedProfile.from_csv(f)
    assert prof.speeds[-1] == pytest.approx(4 * math.pi)
    bad = tmp_path / "bad.csv"
    bad.write_text("time_s,speed\n0,0\n")
    with pytest.raises(ParameterError, match="must name its unit"):
        SpeedProfile.from_csv(bad)
    bad.write_text("time_s,rpm\n0,x\n")
    with pytest.raises(ParameterError, match="two numbers"):
        SpeedProfile.from_csv(bad)
    with pytest.raises(ParameterError, match="non-decreasing"):
        SpeedProfile(np.array([0.0, 2.0, 1.0]), np.zeros(3))


def test_start_up_ramp_keeps_the_low_speed_advantage():
    """A slow start (below omega_c) then a ramp to 120 r/min: at a deviation between
    alpha_c' (30 r/min) and alpha_c the block settles during the slow phase and stays."""
    d = Design(valve_static_friction=0.08, damping=2e-4)
    a = 6.9  # rotates if started directly at 120 r/min (alpha_c = 7.04 deg)
    direct = simulate(d, op(a, 12.56), solver=SolverSettings(stop_when_decided=True)).outcome
    assert direct.rotates
    assert math.degrees(mvds.alpha_crit(d, 3.14)) < a  # but not at 30 r/min
    prof = SpeedProfile(np.array([0.0, 20.0, 30.0]), np.array([3.14, 3.14, 12.56]))
    staged = simulate(d, op(a, 0.0), profile=prof, solver=SolverSettings(duration=60.0))
    assert not staged.outcome.rotates
    assert staged.outcome.theta_range[1] < math.pi - mvds.theta_c(d, math.radians(a))
    tr = staged.trajectory
    assert tr.omega_shell[-1] == pytest.approx(12.56)


def test_trajectory_exports_and_metadata():
    res = simulate(solver=SolverSettings(stop_when_decided=True))
    ds = res.trajectory.to_xarray()
    assert ds.theta.attrs["units"] == "rad" and ds.t.attrs["units"] == "s"
    df = res.trajectory.to_dataframe()
    assert list(df.columns)[:3] == ["theta", "omega", "omega_shell"]
    d = res.to_dict()
    assert d["inputs"]["friction"]["law"] == "coulomb"
    assert d["outcome"] in ("rotates", "settles", "oscillates")


def test_simulate_many_matches_single_runs():
    d = Design()
    devs = np.radians([6.8, 6.95, 7.1, 7.3])
    batch = simulate_many(d, devs, 12.56)
    for a, code in zip(devs, batch["outcome"], strict=True):
        single = simulate(d, Operation(deviation=a, speed=12.56),
                          solver=SolverSettings(stop_when_decided=True), record=False).outcome
        assert (code == 1) == single.rotates


def test_bad_inputs_are_clear_errors():
    with pytest.raises(ParameterError, match="law"):
        FrictionModel(law="viscous")
    with pytest.raises(ParameterError, match="v_d > v_s"):
        FrictionModel(stiction_velocity=3e-5, dynamic_velocity=2e-5)
    with pytest.raises(ParameterError, match="method"):
        simulate(method="euler")
    with pytest.raises(ParameterError, match="initial_angle"):
        simulate(initial_angle=math.nan)
    with pytest.raises(ParameterError, match="scalar design"):
        simulate(mvds.presets.table1_sample(2))
