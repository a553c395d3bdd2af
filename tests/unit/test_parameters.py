"""parameters.py: validation at construction, aliases, text input, Table 1 warnings."""

import math
import warnings

import numpy as np
import pytest

from mvds import Design, Operation, ParameterError, RangeWarning, presets
from mvds.parameters import load_toml, table1_sample
from mvds.parameters import paper as paper_design


def test_default_is_table2(paper):
    assert paper.block_density == pytest.approx(7800.0)
    assert paper.block_length == 1.0
    assert paper.block_radius == 0.040
    assert paper.valve_radius == 0.012
    assert paper.valve_pressure == 1e6
    assert paper.valve_friction == 0.08
    assert paper.valve_static_friction == 0.1
    assert paper.gravity == 9.8
    assert paper_design() == paper


@pytest.mark.parametrize(
    ("field", "value", "fragment"),
    [
        ("block_radius", -0.01, "block_radius = -0.01 m"),
        ("block_radius", 0.0, "must be > 0"),
        ("block_length", math.nan, "finite"),
        ("valve_pressure", math.inf, "finite"),
        ("valve_friction", -0.1, "must be >= 0"),
        ("gravity", 0.0, "gravity"),
        ("damping", -1.0, "damping"),
        ("block_radius", 0.051, "fit inside the shell"),
        ("valve_static_friction", 0.05, "valve_static_friction >= valve_friction"),
        ("block_radius", "40 mm", "from_mapping"),
    ],
)
def test_non_physical_values_are_errors(field, value, fragment):
    with pytest.raises(ParameterError, match=fragment):
        Design(**{field: value})


def test_error_names_unit_and_display_unit():
    with pytest.raises(ParameterError) as exc:
        Design(block_radius=-0.001)
    assert "(-1 mm)" in str(exc.value)


def test_operation_bounds():
    with pytest.raises(ParameterError, match="deviation"):
        Operation(deviation=-0.1)
    with pytest.raises(ParameterError, match=r"<= 1\.5708"):
        Operation(deviation=2.0)
    with pytest.raises(ParameterError, match="speed"):
        Operation(speed=-1.0)


def test_from_mapping_accepts_names_and_symbols():
    d = Design.from_mapping({"r_E": "45 mm", "mu_p": 0.06, "P": "1.2 MPa",
                             "rho": "7.8e-6 kg/mm^3", "mu_s": 0.07})
    assert d.block_radius == pytest.approx(0.045)
    assert d.valve_pressure == pytest.approx(1.2e6)
    assert d.block_density == pytest.approx(7800.0)
    assert d.valve_friction == 0.06 and d.valve_static_friction == 0.07
    assert Design.from_mapping({"mu_d": 0.07}).valve_friction == 0.07  # Table 2's symbol


def test_from_mapping_refuses_twice_unknown_and_dimension():
    with pytest.raises(ParameterError, match="given twice"):
        Design.from_mapping({"r_E": "45 mm", "block_radius": "46 mm"})
    with pytest.raises(ParameterError, match="unknown Design parameter 'r_x'"):
        Design.from_mapping({"r_x": "45 mm"})
    with pytest.raises(ParameterError, match=r"block_radius: '40 kg'"):
        Design.from_mapping({"r_E": "40 kg"})


def test_outside_table1_is_a_warning_not_an_error():
    with pytest.warns(RangeWarning, match=r"block_length = 2000 mm is outside"):
        d = Design(block_length=2.0)
    assert d.block_length == 2.0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Design()  # the paper's platform is inside every range


def test_arrays_are_validated_elementwise_and_frozen():
    d = Design(block_radius=np.array([0.03, 0.04]))
    assert d.shape == (2,)
    with pytest.raises(ValueError):
        d.block_radius[0] = 1.0
    with pytest.raises(ParameterError, match=r"block_radius = -0\.01"):
        Design(block_radius=np.array([0.03, -0.01]))
    with pytest.raises(ParameterError, match="incompatible shapes"):
        Design(block_radius=np.array([0.03, 0.04]), block_length=np.array([1.0, 1.1, 1.2]))


def test_replace_refuses_aliases_and_unknown(paper):
    assert paper.replace(block_radius=0.045).block_radius == 0.045
    with pytest.raises(ParameterError, match="alias"):
        paper.replace(r_E=0.045)
    with pytest.raises(ParameterError, match="unknown"):
        paper.replace(nope=1)


def test_load_toml_flat_and_sections(tmp_path):
    f = tmp_path / "d.toml"
    f.write_text('r_E = "45 mm"\n[operation]\ndeviation = "7.1 deg"\n[design]\nmu_p = 0.07\n')
    design, op = load_toml(f)
    assert design == {"r_E": "45 mm", "mu_p": 0.07}
    assert op == {"deviation": "7.1 deg"}
    bad = tmp_path / "bad.toml"
    bad.write_text('[valves]\nmu_p = 0.07\n')
    with pytest.raises(ParameterError, match=r"unknown table \[valves\]"):
        load_toml(bad)
    bad.write_text('radius = "4 mm"\n')
    with pytest.raises(ParameterError, match="unknown parameter 'radius'"):
        load_toml(bad)
    bad.write_text('radius = \n')
    with pytest.raises(ParameterError, match="not valid TOML"):
        load_toml(bad)
    with pytest.raises(ParameterError, match="does not exist"):
        load_toml(tmp_path / "missing.toml")


def test_table1_sample_is_inside_ranges():
    d = table1_sample(1000, seed=3)
    for name, (lo, hi) in presets.TABLE1_RANGES.items():
        v = getattr(d, name)
        assert v.shape == (1000,) and v.min() >= lo and v.max() <= hi
    assert np.all(d.valve_static_friction >= d.valve_friction)
