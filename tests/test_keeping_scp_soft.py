"""The soft box of the long-horizon keeping engine (formopt.nlp.keeping_scp.Box.soft_per_km): an
exact L1 penalty on the box violation, for a start outside the box (a receding-horizon planner's
estimated state after execution and navigation errors).

One cheap problem: HCW about keeping_box_hcw's 7000 km chief, 3 orbits, six impulses (every half
orbit), 40 box samples per orbit about the coasting target orbit."""
from __future__ import annotations

import numpy as np
import pytest

from formopt.design.common import maps_for
from formopt.nlp.keeping_scp import Box, KeepingSCP
from formopt.problem import load_problem

TIMES = [0.0, 0.5, 1.0, 1.5, 2.0, 2.5]
X_TARGET = np.array([0.5, 0.0, 1.0, 0.0, -0.001078007612872506, 0.0])
X_GIVEN = np.array([0.51, 0.0, 1.0, 0.0, -0.00107300761287251, 0.0])  # keeping_box_hcw's deputy
TOL = (0.005, 0.020, 0.005)


@pytest.fixture(scope="module")
def maps():
    return maps_for(load_problem("problems/keeping_box_hcw.yaml"), "hcw")


def _solve(maps, x0, tol=TOL, soft=None, from_orbits=0.0, subsolver="clarabel"):
    scp = KeepingSCP(maps, 3.0, TIMES, box=Box(tol, 40, from_orbits, soft), steps_per_orbit=200, length_km=1.0,
                     subsolver=subsolver)
    ref = scp.coast_reference(X_TARGET)
    r = scp.solve(x0, ref_positions=ref)
    return scp, r


@pytest.mark.parametrize("tol", [TOL, 0.015], ids=["per_axis", "sphere"])
def test_soft_box_feasible_equals_hard(maps, tol):
    """A feasible problem (the deputy inside the box from 0.5 orbits on): a weight of 1 km/s per km
    (above the box multipliers) gives the hard box's optimum (measured: 1e-12 relative), no
    violation; the hard box's own violation is zero too."""
    _, hard = _solve(maps, X_GIVEN, tol, None, 0.5)
    _, soft = _solve(maps, X_GIVEN, tol, 1.0, 0.5)
    assert hard.success and soft.success
    assert abs(soft.total_dv_kms - hard.total_dv_kms) <= 1e-6 * hard.total_dv_kms
    assert np.max(np.abs(soft.dv_kms - hard.dv_kms)) <= 1e-6 * hard.total_dv_kms
    assert hard.max_box_violation_km < 1e-9 and soft.max_box_violation_km < 1e-9
    assert soft.as_dict()["max_box_violation_km"] == soft.max_box_violation_km


def test_soft_box_start_outside(maps):
    """Start 2 tolerances outside the per-axis box (radial 15 m off, tolerance 5 m), box from
    t = 0: the hard box's first subproblem is infeasible; the soft one converges, the violation
    is at the start (the given state, 10 m) and decreases over the first samples, and every
    sample from the second impulse (0.5 orbit) on is inside the box."""
    x0 = X_TARGET + np.array([3 * TOL[0], 0, 0, 0, 0, 0])
    _, hard = _solve(maps, x0, soft=None)
    assert not hard.success and hard.status.startswith("subproblem")
    scp, soft = _solve(maps, x0, soft=1.0)
    assert soft.success and soft.max_defect_km < 1e-9
    v = scp.box_violation(soft.sample_r_km, soft.reference_r_km, per_sample=True)
    t = scp.sample_orbits
    assert soft.max_box_violation_km == pytest.approx(2 * TOL[0], rel=1e-9)  # the given state itself
    assert v[0] == pytest.approx(2 * TOL[0], rel=1e-9)
    assert v[0] > v[1] > v[2] > v[3] > v[4] > 1e-4  # measured 7.70, 5.34, 2.97, 0.65 m
    assert np.all(v[t >= 0.5 - 1e-9] < 1e-9)
    assert 1e3 * soft.total_dv_kms == pytest.approx(0.0468654, rel=1e-4)


def test_soft_box_weight_trades_violation_for_dv(maps):
    """A lower weight (1e-4 km/s per km) accepts more violation for less Δv (measured: total
    violation 35.5 vs 26.8 m over the samples, Δv 0.03396 vs 0.04687 m/s)."""
    x0 = X_TARGET + np.array([3 * TOL[0], 0, 0, 0, 0, 0])
    scp, high = _solve(maps, x0, soft=1.0)
    _, low = _solve(maps, x0, soft=1e-4)
    assert high.success and low.success
    vh = scp.box_violation(high.sample_r_km, high.reference_r_km, per_sample=True)
    vl = scp.box_violation(low.sample_r_km, low.reference_r_km, per_sample=True)
    assert vl.sum() > vh.sum() + 1e-3
    assert low.total_dv_kms < 0.9 * high.total_dv_kms


def test_soft_box_ipopt_equals_clarabel(maps):
    """The soft per-axis box in the Ipopt fallback (slack columns with lower bounds, the same
    rows): the start outside the box gives Clarabel's optimum (measured: 2e-7 relative)."""
    x0 = X_TARGET + np.array([3 * TOL[0], 0, 0, 0, 0, 0])
    _, c = _solve(maps, x0, soft=1.0)
    _, i = _solve(maps, x0, soft=1.0, subsolver="ipopt")
    assert c.success and i.success
    assert abs(i.total_dv_kms - c.total_dv_kms) <= 1e-5 * c.total_dv_kms


def test_soft_sphere_start_outside(maps):
    """The sphere's soft cone (|p - ref| <= tol + s_j, Clarabel): a start 3 cm off (tolerance
    1.5 cm) converges; the hard sphere's first subproblem is infeasible."""
    x0 = X_TARGET + np.array([0.03, 0, 0, 0, 0, 0])
    _, hard = _solve(maps, x0, 0.015, None)
    assert not hard.success
    scp, c = _solve(maps, x0, 0.015, 1.0)
    assert c.success
    assert c.max_box_violation_km == pytest.approx(0.015, rel=1e-9)  # the given state
    v = scp.box_violation(c.sample_r_km, c.reference_r_km, per_sample=True)
    assert np.all(v[scp.sample_orbits >= 1.0 - 1e-9] < 1e-9)


@pytest.mark.parametrize("w", [0.0, -1.0, float("nan"), "1", True])
def test_soft_weight_checked(w):
    with pytest.raises(ValueError, match="soft_per_km"):
        Box(0.01, 20, 0.0, w)
