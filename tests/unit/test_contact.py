"""dynamics/contact.py: the axial contact (Eqs. 30, 35-37), rigid and compliant."""

import math

import numpy as np
import pytest

from mvds import Design
from mvds.dynamics import contact as C
from mvds.parameters import (
    AxialVibration,
    ContactModel,
    Operation,
    ParameterError,
    SolverSettings,
)
from mvds.simulation import simulate

#: Energy drift allowed over 100 swings without friction or damping (issue 3: 1e-8).
ENERGY_RTOL = 1e-8
#: Tight solver for conservation checks.
TIGHT = dict(rtol=1e-12, atol=1e-14)


def op(deg, speed=12.56):
    return Operation(deviation=math.radians(deg), speed=speed)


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


def test_axial_severity_classes():
    # Section 4.3: (4 mm, 50) ~ 1 g mild, (8 mm, 80) ~ 5 g moderate, (10 mm, 100) ~ 10 g severe
    g = 9.8
    for (E, F), (cls, level) in {(0.004, 50): ("mild", 1), (0.008, 80): ("moderate", 5),
                                 (0.010, 100): ("severe", 10)}.items():
        ax = AxialVibration(E, F, 0.0)
        assert ax.severity(g) == cls
        assert round(ax.peak_acceleration / g) == level
