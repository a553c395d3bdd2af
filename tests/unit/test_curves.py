"""curves.py: the data behind the figures, against the equations they plot."""

import math

import numpy as np
import pytest

import mvds
from mvds import curves
from mvds.parameters import Operation, SolverSettings


def test_fig2_is_eq5(paper):
    df = curves.fig2_data(paper, n=41)
    ok = df.deviation_deg > math.degrees(mvds.alpha_l(paper)) + 1e-9
    k = math.sin(mvds.alpha_l(paper))  # Eq. (6): sin(alpha_l) = k
    lower = np.degrees(np.arcsin(k / np.sin(np.radians(df.deviation_deg[ok]))))
    assert np.allclose(df.theta_c_deg[ok], lower, atol=1e-9)
    assert np.allclose(df.theta_c_upper_deg[ok], 180.0 - lower, atol=1e-9)
    assert df.theta_c_deg[~ok & (df.deviation_deg < 5.0)].isna().all()


def test_axial_severity_lines_are_eq36_levels():
    F = np.array([10.0, 50.0, 100.0])
    lines = curves.axial_severity_lines(F, gravity=9.8)
    for level, E in lines.items():
        assert np.allclose(E * F**2, level * 9.8)  # peak acceleration E F^2 (Eq. 36)
    assert sorted(lines) == [3.0, 8.0]  # the mild | moderate | severe limits of Eq. (37)


def test_first_swing_end_covers_the_first_lap():
    res = mvds.simulate(operation=Operation(deviation=math.radians(6.8)),
                        solver=SolverSettings(laps=1.0))  # runs to the end of the first lap
    assert res.outcome.rotates
    end = curves.first_swing_end(res)
    tr = res.trajectory
    assert tr.theta[end - 1] >= tr.theta[0] + 2 * math.pi - 1e-9
    assert end == pytest.approx(np.searchsorted(tr.theta, tr.theta[0] + 2 * math.pi) + 1)


def test_fig5_marker_lies_on_every_curve():
    import numpy as np

    from mvds import curves
    from mvds.parameters import Design

    d = Design(block_radius=0.044, valve_pressure=1.2e6)
    data, marker = curves.fig5_data(d), curves.fig5_marker(d)
    for row in marker.itertuples():
        grp = data[data.parameter == row.parameter]
        on_curve = np.interp(row.normalized, grp.normalized, grp.alpha_c_deg)
        assert abs(on_curve - row.alpha_c_deg) < 0.05  # linear interpolation on a 101-grid


def test_titles_name_the_design_speed_and_friction():
    import json
    import math

    import xarray as xr

    from mvds import curves, plotting
    from mvds.parameters import Design

    assert curves.design_caption(Design().to_dict()) == "Table 2 platform"
    cap = curves.design_caption(Design(block_radius=0.045, valve_friction=0.09).to_dict())
    assert "r_E = 45 mm" in cap and "mu_p = 0.09" in cap
    ds = xr.Dataset(attrs={"design": json.dumps(Design(valve_friction=0.09).to_dict()),
                           "friction": json.dumps({"law": "coulomb"}),
                           "speed_rad_s": 4 * math.pi})
    line = plotting.map_context(ds)
    assert "120 r/min" in line and "mu_p = 0.09" in line and "coulomb" in line
