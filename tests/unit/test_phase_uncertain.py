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
