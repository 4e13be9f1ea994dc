"""keeping_truth_10orbits with one impulse per orbit (``impulses: {every_orbits: 1}``, issue 11) on
the scp engine: it converges (in 3 iterations; it cycled with period 3 before the subproblem's
proximal term covered the node corrections, notes/long_keeping.md) to the optimum of the same
ten fixed times.

What the optimum should equal: the ten times are 0, 1, ..., 9 orbits, all at the same orbital
phase; the shipped two-impulse schedule (0, 0.5) puts its whole Δv at 0.5 orbit (0.0537858 m/s:
half an orbit later in phase the J2 short-period terms make the drift correction cheaper), a time
not in the per-orbit schedule, so the per-orbit optimum is NOT bounded by it (it is 0.29 %
higher). It is bounded by the optimum of any subset of its own times (a single impulse at 0:
0.0539445287; at 0 and 9: 0.0539445176 m/s), and it equals the full NLP's with the same ten
fixed times (engine full_nlp: 0.0539445178 m/s, 61 Ipopt iterations, 195 s; the slow test).
The minimum is extremely flat in how the Δv is shared among the ten impulses (the full NLP puts
52.1 + 1.3 + 0.5 mm/s on the first three, the scp engine 45.2 mm/s on the first and 8.7 on the
last, the distribution that moves the trajectory least: totals equal to 2.8e-7), so the
impulses themselves are not compared."""
from __future__ import annotations

import numpy as np
import pytest
import yaml

from formopt.design import solve_problem
from formopt.design.common import maps_for
from formopt.design.spec import parse_design
from formopt.nlp.keeping_scp import KeepingSCP
from formopt.problem import load_problem, problem_from_mapping

FULL_NLP_SAME_TIMES_MPS = 0.0539445178  # engine full_nlp, times 0..9 (measured 2026-12-18)
TWO_IMPULSE_MPS = 0.0537858              # the shipped schedule (0, 0.5), either engine


def _per_orbit(engine="auto"):
    raw = yaml.safe_load(open("problems/keeping_truth_10orbits.yaml").read())
    if engine == "full_nlp":
        raw["design"]["impulses"] = {"count": 10, "times_orbits": [float(k) for k in range(10)]}
    else:
        raw["design"]["impulses"] = {"every_orbits": 1}
    raw["design"]["engine"] = engine
    return solve_problem(problem_from_mapping(raw)).to_dict()


@pytest.fixture(scope="module")
def scp_doc():
    return _per_orbit()


def test_per_orbit_no_drift_converges_on_the_scp_engine(scp_doc):
    d = scp_doc
    dep = d["deputies"][0]
    assert d["status"] == "ok", d["failures"]
    assert dep["solver"]["engine"] == "scp" and dep["solver"]["status"] == "Solve_Succeeded"
    assert dep["solver"]["max_defect_km"] < 1e-9
    assert len(dep["impulses"]) == 10
    assert abs(d["total_dv_mps"] - FULL_NLP_SAME_TIMES_MPS) <= 1e-6 * FULL_NLP_SAME_TIMES_MPS
    assert d["total_dv_mps"] > 1.002 * TWO_IMPULSE_MPS  # 0.5 orbit is not among the ten times
    assert dep["truth"]["passed"] is True


def test_per_orbit_optimum_below_its_sub_schedules(scp_doc):
    """The ten-impulse optimum is at most that of the sub-schedule (0, 9) (to the 1e-6 the
    engine converges the Δv to)."""
    p = load_problem("problems/keeping_truth_10orbits.yaml")
    spec = parse_design(p.sections["design"], p)
    maps = maps_for(p, spec.model)
    d = p.deputies[0]
    Ld = float(np.linalg.norm(d.lvlh[:3]))
    scp = KeepingSCP(maps, 10.0, [0.0, 9.0], terminal=("no_drift", 2), steps_per_orbit=200, length_km=Ld)
    g = np.array([[0.0, -4.52120864e-05, 0.0], [0.0, 0.0, 0.0]])
    r = scp.solve(d.lvlh, g)
    assert r.success
    assert 1e-3 * scp_doc["total_dv_mps"] <= r.total_dv_kms * (1 + 1e-6)
    assert abs(1e3 * r.total_dv_kms - FULL_NLP_SAME_TIMES_MPS) <= 1e-6 * FULL_NLP_SAME_TIMES_MPS


@pytest.mark.slow
def test_full_nlp_same_ten_times_same_optimum(scp_doc):
    """The second formulation: the full keeping NLP with the same ten fixed times (~200 s)."""
    f = _per_orbit("full_nlp")
    assert f["status"] == "ok", f["failures"]
    assert abs(f["total_dv_mps"] - scp_doc["total_dv_mps"]) <= 1e-6 * f["total_dv_mps"]
