"""sweep.py: maps equal point-by-point searches; the paper's qualitative Fig. 11 claims."""

import math

import numpy as np
import pytest

import mvds
from mvds import sweep
from mvds.parameters import TorsionalVibration
from mvds.search import critical_deviation

W = 4 * math.pi


def test_map_points_equal_individual_searches():
    A = np.radians([320.0, 720.0])
    B = np.array([2.0, 18.0])
    ds = sweep.torsional_map(amplitudes=A, frequencies=B)
    for i, a in enumerate(A):
        for j, b in enumerate(B):
            one = critical_deviation(mvds.Design(), W, torsional=TorsionalVibration(a, b, 0.0),
                                     scan=5)
            lo, hi = float(ds.lower[i, j]), float(ds.upper[i, j])
            assert lo < one.upper and one.lower < hi  # the two brackets overlap
            assert abs(float(ds.critical_deviation[i, j]) - one.critical_deviation) \
                <= ds.attrs["tolerance_rad"]


def test_fig11_qualitative_claims():
    """Sec. 4.1: no effect for A < 500 deg/s and B < 8; between alpha_l and alpha_c; the
    strongest reduction at A = 720 deg/s, B = 18; a slight one at A > 650, B < 3."""
    d = mvds.Design()
    A = np.radians([0.0, 200.0, 480.0, 680.0, 720.0])
    B = np.array([2.0, 6.0, 18.0])
    ds = sweep.torsional_map(d, W, A, B)
    c = ds.critical_deviation.values
    plain = critical_deviation(d, W)
    tol = ds.attrs["tolerance_rad"]
    assert np.allclose(c[:3, :2], plain.critical_deviation, atol=tol)
    assert np.all(c >= mvds.alpha_l(d)) and np.all(c <= plain.upper + tol)
    assert c[4, 2] == c.min() and c[4, 2] - mvds.alpha_l(d) < math.radians(0.1)
    assert c[3, 0] < plain.lower and c[3, 0] > c[3, 2]
    assert ds.amplitude.attrs["units"] == "rad/s" and "mvds_version" in ds.attrs
    assert np.all(ds.transitions.values >= 1)


def test_axial_map_stays_at_alpha_c():
    ds = sweep.axial_map(amplitudes=np.array([0.0, 0.010]), frequencies=np.array([10.0, 100.0]))
    c = np.degrees(ds.critical_deviation.values)
    assert np.ptp(c) < 0.01


def test_search_many_needs_points():
    with pytest.raises(mvds.ParameterError):
        sweep.search_many(mvds.Design(), W, [])


def test_study_file_grid_matches_single_searches(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('[grid]\nr_E = ["38 mm", "42 mm"]\nspeed = ["30 rpm", "120 rpm"]\n'
                 '[design]\nC_d = "0 N*m*s/rad"\nmu_s = 0.08\n')
    ds = sweep.study_run(f).run(workers=0)
    assert ds.critical_deviation.dims == ("block_radius", "speed")
    for i, r in enumerate([0.038, 0.042]):
        for j, w in enumerate([math.pi, 4 * math.pi]):
            d = mvds.Design(block_radius=r, damping=0.0, valve_static_friction=0.08)
            ref = mvds.alpha_crit(d, w)  # ideal platform: the closed form
            assert float(ds.lower[i, j]) < ref < float(ds.upper[i, j])


@pytest.mark.parametrize(
    ("text", "fragment"),
    [('[grid]\nradius = ["1 mm"]\n', "unknown grid parameter"),
     ('[grid]\ndeviation = ["7 deg"]\n', "only the speed"),
     ('[grid]\nr_E = { start = "30 mm" }\n', "start, stop and num"),
     ('[grid]\nr_E = ["60 mm"]\n', "fit inside the shell"),
     ('[other]\nx = 1\n', "unknown table"),
     ('x = \n', "not valid TOML")],
)
def test_study_file_errors(tmp_path, text, fragment):
    f = tmp_path / "s.toml"
    f.write_text(text)
    with pytest.raises(mvds.ParameterError, match=fragment):
        sweep.study_run(f)
