"""The design's figures and notes say what they show (issue 22): front.png plots the screened
candidates (the analytic lower bound) when nothing simulated meets an infeasible spec, the
verification figure's axes are the uncertain parameters in their units, and the notes explain
the screened rows and the requirement's margin."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pytest

from mvds.studies import design as D

INFEASIBLE = {
    "requirement": {"max_critical_deviation": "0.5 deg", "speeds": ["120 rpm"]},
    "uncertain": {"valve_friction": [0.06, 0.1], "block_density": ["7.5 g/cm^3", "8 g/cm^3"]},
    "bounds": {"block_radius": ["30 mm", "46 mm"]},
    "fixed": {"valve_static_friction": 0.12},
    "objective": {"minimize": "block_mass"},
    "search": {**{k: v for k, v in D.QUICK.items() if k != "tolerance"},
               "tolerance": "0.05 deg"},
}


@pytest.fixture(scope="module")
def infeasible():
    return D.solve(D.DesignSpec.from_mapping(INFEASIBLE))


def test_front_of_an_infeasible_spec_shows_the_screened_candidates(infeasible):
    assert not infeasible.meets_spec
    assert infeasible.table["screened"].any()
    ax = D.plot_front(infeasible)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any(lab.startswith("screened, not simulated") for lab in labels)
    n_points = sum(len(c.get_offsets()) for c in ax.collections)
    assert n_points == len(infeasible.table)  # every candidate is drawn
    plt.close(ax.figure)
    notes = " ".join(infeasible.notes())
    assert "screened out by the analytic bound" in notes
    assert "plus the search tolerance (0.05 deg" in notes


def test_verification_axes_are_the_uncertain_parameters_in_their_units(infeasible):
    ax = D.plot_uncertain(infeasible, points=3)
    labels = [a.get_xlabel() for a in ax.child_axes]
    assert labels == ["valve_friction", "block_density (kg/m^3)"]
    ax.figure.canvas.draw()
    ticks = [float(t.get_text().replace("\u2212", "-")) for t in
             ax.child_axes[1].get_xticklabels() if t.get_text()]
    assert min(ticks) <= 7600.0 and max(ticks) >= 7900.0  # the range itself, not 0-1
    plt.close(ax.figure)
