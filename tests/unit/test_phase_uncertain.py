"""The torsional phase as an uncertain input of ``mvds uncertainty`` (issue 22 item 2):
uniform over [0, 2 pi) by default, sampled with the design inputs; "fixed" keeps the term's
own. Reference: single searches at each sample's design and phase."""

import math

import numpy as np
import pytest

from mvds import Design, Drive, TorsionalVibration
from mvds.errors import ParameterError
from mvds.search import critical_deviation
from mvds.studies.evaluate import Conditions, evaluate
from mvds.studies.uncertainty import Distribution, uncertainty

TV = TorsionalVibration(math.radians(720), 2.0)  # where the phase matters (Fig. 11)
COND = Conditions(drive=Drive.of(4 * math.pi, [TV]), tolerance=math.radians(0.02))


def test_evaluate_runs_each_design_at_its_phase():
    phases = np.array([0.0, math.radians(19.3), math.radians(270.0)])
    ev = evaluate("critical_deviation", Design(), {"valve_friction": np.full(3, 0.08)},
                  COND, phases=phases)
    for c, v in zip(phases, ev.values, strict=True):
        ref = critical_deviation(Design(), drive=Drive.of(4 * math.pi, [
            TorsionalVibration(TV.amplitude, TV.frequency, float(c))]),
            tolerance=math.radians(0.02)).critical_deviation
        assert v == pytest.approx(ref, abs=1e-12)
    assert len(set(np.round(ev.values, 9))) == 3  # the phase changes the answer here


def test_uncertainty_samples_the_phase_by_default():
    dist = {"valve_friction": Distribution("uniform", {"low": 0.07, "high": 0.09})}
    res = uncertainty(dist, "critical_deviation", conditions=COND, samples=16, replicates=2,
                      seed=3)
    assert res.phases is not None and res.phases.shape == (16,)
    assert np.all((res.phases >= 0) & (res.phases < 2 * math.pi))
    assert res.search["torsional_phase"].startswith("uniform")
    fixed = uncertainty(dist, "critical_deviation", conditions=COND, samples=16,
                        replicates=2, seed=3, torsional_phase="fixed")
    assert fixed.phases is None and fixed.search["torsional_phase"].startswith("fixed")
    # the same design samples, another phase: other values
    assert not np.allclose(res.values, fixed.values)
    with pytest.raises(ParameterError, match="torsional_phase"):
        uncertainty(dist, "critical_deviation", conditions=COND, samples=16, replicates=2,
                    torsional_phase="worst")


def test_sensitivity_takes_the_phase_as_one_more_input_by_default():
    from mvds.studies.sensitivity import sensitivity

    ranges = {"valve_friction": (0.07, 0.09)}
    res = sensitivity(ranges, "critical_deviation", conditions=COND, method="morris",
                      samples=2, seed=1)
    assert res.names == ["valve_friction", "torsional_phase"]
    assert res.evaluations == 2 * 3  # Morris: N (D + 1), the phase one of the D
    assert res.bounds[1].tolist() == [0.0, 2 * math.pi]
    assert res.search["torsional_phase"].startswith("an input")
    assert "torsional_phase" in res.indices
    # each design ran at its sampled phase: check one against a single search
    k = int(np.argmax(res.inputs[:, 1]))
    c, mu = float(res.inputs[k, 1]), float(res.inputs[k, 0])
    ref = critical_deviation(Design(valve_friction=mu), drive=Drive.of(4 * math.pi, [
        TorsionalVibration(TV.amplitude, TV.frequency, c)]),
        tolerance=math.radians(0.02)).critical_deviation
    assert res.values[k] == pytest.approx(ref, abs=1e-12)
    fixed = sensitivity(ranges, "critical_deviation", conditions=COND, method="morris",
                        samples=2, seed=1, torsional_phase="fixed")
    assert fixed.names == ["valve_friction"] and fixed.evaluations == 2 * 2
    assert fixed.search["torsional_phase"].startswith("fixed")
    # a closed form has no phase: nothing is added
    analytic = sensitivity(ranges, "alpha_c", method="morris", samples=2, seed=1)
    assert analytic.names == ["valve_friction"]
    with pytest.raises(ParameterError, match="torsional_phase"):
        sensitivity(ranges, "critical_deviation", conditions=COND, method="morris",
                    samples=2, torsional_phase="worst")


def test_the_sensitivity_spec_names_its_phase_rule(tmp_path, capsys):
    from mvds.cli import main

    f = tmp_path / "s.toml"
    f.write_text('[output]\nquantity = "critical_deviation"\nspeed = "120 rpm"\n'
                 'torsional_phase = "sideways"\n[[output.torsional]]\namplitude = "720 deg/s"'
                 '\nfrequency = "2 rad/s"\n[ranges]\nvalve_friction = ["0.07", "0.09"]\n')
    assert main(["sensitivity", "--spec", str(f), "--method", "morris", "--samples", "2"]) == 2
    err = capsys.readouterr().err
    assert "torsional_phase = 'sideways' is not allowed" in err and "Traceback" not in err
