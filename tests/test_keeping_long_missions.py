"""The shipped long-keeping problems solved and flown in truth with the optimized impulses,
judged from the result's own numbers (slow: minutes each; measured values in
notes/long_keeping.md)."""
from __future__ import annotations

import pytest

from formopt.design import solve_problem
from formopt.problem import load_problem

pytestmark = pytest.mark.slow
AXES = ("radial", "along_track", "cross_track")


def _solve(name):
    d = solve_problem(load_problem(f"problems/{name}.yaml")).to_dict()
    assert d["status"] == "ok", d["failures"]
    return d


def _inside_box(dep):
    tr = dep["truth"]
    assert tr["passed"] is True
    tol = dep["tolerance_km"]
    for a in AXES:
        assert tr["max_box_error_km"][a] <= tol[a] + tr["tolerances"]["position_km"], a
    assert dep["solver"]["max_defect_km"] < 1e-9


def test_tandemx_helix_kept_90_days():
    d = _solve("tandemx_helix_90d")
    assert d["horizon_orbits"] * d["chief"]["period_s"] == pytest.approx(90 * 86400)
    dep = d["deputies"][0]
    _inside_box(dep)
    assert len(dep["impulses"]) == 2732
    assert dep["truth"]["min_rn_separation_km"] >= 0.150
    assert dep["dv_per_year_mps"] == pytest.approx(5.4698, rel=2e-3)
    assert dep["lower_bound"]["dv_mps"] <= dep["total_dv_mps"]


def test_leo_cluster_kept_30_days_in_one_percent_boxes():
    d = _solve("leo_cluster_keeping_30d")
    sizes = {"pco0.5km_a0": 0.5, "pco1km_a90": 1.0, "pco1.5km_a180": 1.5, "pco2km_a270": 2.0}
    for dep in d["deputies"]:
        _inside_box(dep)
        tol = dep["tolerance_km"]["radial"]
        assert tol == pytest.approx(0.01 * sizes[dep["name"]] * 1.118034, rel=1e-3)  # 1 % of max |r| = 1.118 rho
        # box samples = the truth flight's samples: inside the box in truth (measured: to 6e-6 of it)
        assert max(dep["truth"]["max_box_error_km"][a] for a in AXES) <= tol * (1 + 1e-4)
        assert dep["lower_bound"]["dv_mps"] <= dep["total_dv_mps"]
    dv = {dep["name"]: dep["total_dv_mps"] for dep in d["deputies"]}
    assert dv == pytest.approx({"pco0.5km_a0": 0.2148, "pco1km_a90": 3.8567, "pco1.5km_a180": 0.6441, "pco2km_a270": 7.7147},
                               rel=1e-3)


def test_heo_pair_kept_30_days_radial_oscillation_bounded():
    d = _solve("heo_pair_keeping_30d")
    dep = d["deputies"][0]
    _inside_box(dep)
    uncontrolled = dep["analytical"]["truth"]["max_box_error_km"]["radial"]
    assert dep["truth"]["max_box_error_km"]["radial"] <= 0.5 + dep["truth"]["tolerances"]["position_km"] < uncontrolled
