"""Rules that join design fields (mu_s >= mu_p) are checked after a spec's values are merged,
not each value against Table 2's other fields (issue 22 item 1)."""

from __future__ import annotations

import pytest

from mvds.cli import main
from mvds.errors import ParameterError
from mvds.studies.design import DesignSpec

DESIGN = {
    "requirement": {"max_critical_deviation": "9 deg"},
    "bounds": {"block_radius": ["30 mm", "46 mm"]},
    "search": {"model": "alpha_crit"},
}


def test_design_spec_takes_a_friction_range_above_table2_with_its_static_friction():
    sp = DesignSpec.from_mapping({**DESIGN, "uncertain": {"valve_friction": [0.06, 0.12]},
                                  "fixed": {"valve_static_friction": 0.13}}, "spec")
    assert sp.uncertain["valve_friction"] == (0.06, 0.12)
    with pytest.raises(ParameterError, match=r"at a corner of the ranges.*valve_static_friction"):
        DesignSpec.from_mapping({**DESIGN, "uncertain": {"valve_friction": [0.06, 0.12]}},
                                "spec")
    with pytest.raises(ParameterError, match="valve_friction"):  # its own bound still holds
        DesignSpec.from_mapping({**DESIGN, "uncertain": {"valve_friction": [-0.1, 0.05]}},
                                "spec")


def test_sensitivity_checks_the_ranges_on_the_merged_design(tmp_path, capsys):
    f = tmp_path / "s.toml"
    f.write_text('[output]\nquantity = "alpha_c"\n[ranges]\nvalve_friction = [0.05, 0.12]\n'
                 'block_radius = ["39 mm", "41 mm"]\n')
    assert main(["sensitivity", "--spec", str(f), "--samples", "64", "--json",
                 "--set", "valve_static_friction=0.15"]) == 0
    capsys.readouterr()
    assert main(["sensitivity", "--spec", str(f), "--samples", "64", "--json"]) == 2
    err = capsys.readouterr().err
    assert "[ranges]: at a corner of the ranges" in err and err.count("\n") == 1


def test_uncertainty_takes_a_friction_distribution_above_table2_with_its_static_friction(
        tmp_path, capsys):
    f = tmp_path / "u.toml"
    f.write_text('[output]\nquantity = "alpha_c"\n[distributions]\n'
                 'valve_friction = { distribution = "uniform", low = 0.05, high = 0.12 }\n')
    assert main(["uncertainty", "--spec", str(f), "--samples", "64", "--json",
                 "--set", "mu_s=0.15"]) == 0
    capsys.readouterr()
    assert main(["uncertainty", "--spec", str(f), "--samples", "64", "--json"]) == 2
    assert "valve_static_friction" in capsys.readouterr().err
