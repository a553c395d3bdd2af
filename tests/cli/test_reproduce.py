"""mvds reproduce --quick: every figure, the numbers table, computed verdicts, offline HTML."""

import math
import re

import pytest

import mvds
from mvds.cli import main
from mvds.report import numbers_table, verdict


@pytest.fixture(scope="module")
def quick_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    assert main(["reproduce", "--quick", "--out", str(out), "--json"]) == 0
    return out


def test_every_figure_is_written(quick_report):
    names = {p.name for p in quick_report.rglob("*.png")}
    for stem in ("fig02_theta_c", "fig03a_resultant_moment", "fig04_alpha_crit_vs_speed",
                 "fig05_sensitivity", "fig07_phase_portrait", "fig11_torsional_surface",
                 "fig13_axial_surface", "fig15_severe_surface", "fig15_mild_heatmap"):
        assert f"{stem}.png" in names
    for fig in ("fig09_lower", "fig09_upper", "fig10_lower", "fig10_upper",
                "fig12_720-720cos18t"):
        assert any((quick_report / fig).glob("*.png"))
    assert len(list(quick_report.glob("fig14_*.png"))) == 3
    # every figure comes with its data
    assert len(list(quick_report.glob("fig14_*.csv"))) == 3
    for fig in ("fig09_lower", "fig10_upper", "fig12_720-720cos18t"):
        assert (quick_report / fig / "trajectory.csv").exists()
    for nc in ("fig11_torsional", "fig13_axial", "fig15_mild"):
        assert (quick_report / f"{nc}.nc").exists()
    assert (quick_report / "theory" / "fig05_sensitivity.csv").exists()


def test_report_table_and_offline_html(quick_report):
    md = (quick_report / "report.md").read_text()
    assert "| alpha_l" not in md  # rows carry descriptive names
    assert "extreme deviation angle alpha_l" in md and "reproduced" in md and "diverges" in md
    readings = md.split("## Both readings where the paper is ambiguous", 1)[1]
    for amb in ("static friction", "damping coefficient unit", "mass moving axially",
                "simulation horizon"):
        assert amb in readings
    html = (quick_report / "report.html").read_text()
    assert "data:image/png;base64," in html
    assert not re.search(r"""(src|href)=["']?(https?:)?//""", html)  # nothing external
    for key in set(re.findall(r"href='#(why-[a-z]+)'", html)):  # every link has its target
        assert f"id='{key}'" in html
    assert "diverges" in html and "Both readings" in html


def test_verdict_is_computed_and_flips():
    assert verdict(5.1, 5.093, 1) == "reproduced"
    assert verdict(5.1, 5.16, 1) == "diverges"
    rows = {r.quantity: r for r in numbers_table(quick=True)}
    assert rows["extreme deviation angle alpha_l"].verdict == "reproduced"
    # a 5 % heavier block lowers alpha_l below the paper's printed 5.1: the verdict flips
    heavy = {r.quantity: r for r in numbers_table(mvds.Design(block_density=7800 * 1.05),
                                                  quick=True)}
    assert heavy["extreme deviation angle alpha_l"].verdict == "diverges"
    assert math.isfinite(float(heavy["extreme deviation angle alpha_l"].mvds.split()[0]))


def test_readings_identify_what_reproduces_the_paper():
    from mvds.report import readings_table

    r = {(x.ambiguity.split(" (")[0], x.reading): x.reproduces_paper for x in readings_table()}
    assert r[("static friction mu_s", "mu_s = mu_d = 0.08")] is True
    assert r[("static friction mu_s", "mu_s = 0.1 (Table 2)")] is False
    assert r[("damping coefficient unit", "C_d = 1 N*mm*s/deg")] is False
    assert r[("mass moving axially against the contact", "whole block, 19.6 kg")] is False
