"""Spec and study files set the friction law: one ``[friction]`` table (``[output.friction]``
in the sensitivity and uncertainty specs), read by one parser (studies.spec.friction_table),
checked like every other table, never ignored."""

import math
import subprocess
import sys

import pytest

from mvds import FrictionModel
from mvds.parameters import ParameterError
from mvds.studies import sensitivity, uncertainty
from mvds.studies.design import DesignSpec
from mvds.studies.spec import friction_table
from mvds.studyfile import study_run

STRIBECK = 'law = "stribeck"\nstribeck_velocity = "50 mm/s"\nviscous_friction = "1e-4 N*m*s/rad"\n'


def test_one_parser_for_the_friction_table():
    fm = friction_table({"law": "stribeck", "v_st": "50 mm/s", "delta_st": 1.5}, "here")
    assert fm.law == "stribeck" and fm.stribeck_velocity == pytest.approx(0.05)
    assert fm.stribeck_exponent == 1.5
    assert friction_table({}, "here").to_dict() == FrictionModel().to_dict()
    with pytest.raises(ParameterError, match=r"^here: law = 'dry' is not allowed"):
        friction_table({"law": "dry"}, "here")
    with pytest.raises(ParameterError, match=r"^here: stribeck_velocity .* does not apply"):
        friction_table({"stribeck_velocity": "5 mm/s"}, "here")
    with pytest.raises(ParameterError, match=r"^here: must be a table"):
        friction_table("stribeck", "here")


def test_study_file_friction(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('[grid]\nspeed = ["60 rpm", "180 rpm"]\n[friction]\n' + STRIBECK)
    run = study_run(f, horizon=5.0)
    assert run.friction.law == "stribeck" and run.friction.viscous_friction == 1e-4
    assert run.settings()["friction"]["stribeck_velocity"] == pytest.approx(0.05)
    with pytest.raises(ParameterError, match="both set the friction law"):
        study_run(f, friction=FrictionModel())
    cli = [sys.executable, "-m", "mvds", "map", "study", "--study", str(f), "--json"]
    res = subprocess.run([*cli, "--friction", "coulomb"], capture_output=True, text=True,
                         timeout=300)
    assert res.returncode == 2 and "both set the friction law" in res.stderr
    assert res.stderr.count("\n") == 1


def test_design_spec_friction(tmp_path):
    f = tmp_path / "d.toml"
    head = ('[requirement]\nmax_critical_deviation = "8 deg"\n[bounds]\n'
            'block_radius = ["38 mm", "42 mm"]\n')
    f.write_text(head + '[search]\nmodel = "simulation"\n[friction]\n' + STRIBECK)
    spec = DesignSpec.from_file(f)
    assert spec.friction.law == "stribeck"
    f.write_text(head + '[search]\nmodel = "alpha_crit"\n[friction]\n' + STRIBECK)
    with pytest.raises(ParameterError, match=r"\[friction\]: model = 'alpha_crit' is the "
                                             "analytic Coulomb model"):
        DesignSpec.from_file(f)


@pytest.mark.parametrize("study", [sensitivity, uncertainty])
def test_output_friction_of_sensitivity_and_uncertainty(tmp_path, study):
    f = tmp_path / "s.toml"
    table = "[ranges]" if study is sensitivity else "[distributions]"
    value = ('["38 mm", "42 mm"]' if study is sensitivity
             else '{ distribution = "uniform", low = "38 mm", high = "42 mm" }')
    f.write_text('[output]\nquantity = "critical_deviation"\nspeed = "60 rpm"\n'
                 f'[output.friction]\n{STRIBECK}{table}\nblock_radius = {value}\n')
    cond = study.load_spec(f)[2]
    assert cond.friction.law == "stribeck" and cond.speed == pytest.approx(2 * math.pi)
    f.write_text('[output]\nquantity = "alpha_c"\n'
                 f'[output.friction]\n{STRIBECK}{table}\nblock_radius = {value}\n')
    with pytest.raises(ParameterError, match="friction is not used by quantity = 'alpha_c'"):
        study.load_spec(f)
