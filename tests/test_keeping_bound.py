"""The Δv-per-time lower bound of keeping against J2's differential nodal precession
(formopt.keeping_bound): its drift rate against truth, its cost against the linear ROE map and
the end-point bound of formopt.lowerbound, its box allowance."""
import numpy as np
import pytest

from formopt import fastprop
from formopt.keeping_bound import YEAR_S, keeping_rate_lower_bound, mean_node_offset, node_drift_rate
from formopt.lowerbound import lvlh_to_roe
from formopt.problem import load_problem

DAY = 86400.0


@pytest.fixture(scope="module")
def cluster():
    return load_problem("problems/leo_cluster_keeping.yaml")


@pytest.fixture(scope="module")
def flight(cluster):
    """The 1 km deputy whose cross-track motion is an inclination difference (phase 90 deg),
    10 days in truth, 41 samples (chunk engine: no kernel build for this sample count)."""
    ch, d = cluster.chief, cluster.deputies[1]
    return fastprop.propagate_truth(ch, d.lvlh, 10 * DAY / ch.period, 41, engine="chunk")


def test_node_drift_rate_matches_truth(cluster, flight):
    """Eq. (1) against the slope of the mean δi_y of the truth flight (mean elements by the
    first-order Brouwer map): 0.07 % (the rest is O(J2^2) and the deputy's O(J2 rho) mean δa)."""
    ch, d = cluster.chief, cluster.deputies[1]
    s = mean_node_offset(flight.eci_chief, flight.eci_deputy, ch.body)
    slope = np.polyfit(flight.t, s, 1)[0]
    b = keeping_rate_lower_bound(ch, d.lvlh, 30 * DAY)
    assert abs(slope) > 1e-10                         # it drifts: 1.94e-10 per s
    assert b["node_drift_rate_per_s"] == pytest.approx(slope, rel=3e-3)


def test_cross_track_growth_of_the_linear_roe_map(cluster, flight):
    """The relative inclination vector's norm after the flight, from the linear ROE map of the
    propagated LVLH state (formopt.lowerbound, phase-independent as a norm), equals
    sqrt(δi_x^2 + (δi_y + rate T)^2) of the bound's rate to 1 %."""
    ch, d = cluster.chief, cluster.deputies[1]
    n, a = ch.n, ch.a
    T = flight.t[-1]
    r0 = lvlh_to_roe(d.lvlh, n, a, 0.0)
    rf = lvlh_to_roe(flight.lvlh[-1], n, a, n * T)
    rate = keeping_rate_lower_bound(ch, d.lvlh, T)["node_drift_rate_per_s"]
    grown = np.hypot(np.hypot(r0[4], r0[5]), rate * T)   # δi_y starts at 0 for this deputy
    assert abs(r0[5]) < 1e-12
    assert np.linalg.norm(rf[4:]) == pytest.approx(grown, rel=1e-2)
    assert np.linalg.norm(rf[4:]) > 1.5 * np.linalg.norm(r0[4:])   # the amplitude grows 1 -> 1.55 km in 10 days


def test_cost_at_zero_tolerance_is_n_a_times_the_drift(cluster):
    """Near-circular chief, no box allowance: Δv(T) = (h / r_a) |rate| T -> n a |rate| T; the
    1 km / 2 km deputies of the cluster need 3.78 / 7.57 m/s per 30 days (46 / 92 m/s per year),
    the in-plane-only ones (phases 0, 180 deg) below 1 mm/s."""
    ch = cluster.chief
    T = 30 * DAY
    bs = [keeping_rate_lower_bound(ch, d.lvlh, T) for d in cluster.deputies]
    for b in bs:
        assert b["dv_kms"] == pytest.approx(b["gain_kms"] * abs(b["node_drift_rate_per_s"]) * T, rel=1e-12)
        assert b["gain_kms"] == pytest.approx(ch.n * ch.a, rel=2e-3)        # e = 0.001 and mean vs osculating a
        assert b["dv_per_year_mps"] == pytest.approx(b["dv_mps"] * YEAR_S / T, rel=1e-12)
    assert bs[1]["dv_mps"] == pytest.approx(3.78, abs=0.01) and bs[3]["dv_mps"] == pytest.approx(7.57, abs=0.01)
    assert bs[3]["dv_mps"] == pytest.approx(2 * bs[1]["dv_mps"], rel=2e-3)   # linear in δi_x
    assert bs[0]["dv_mps"] < 1e-3 and bs[2]["dv_mps"] < 2e-3


def test_box_allowance_lowers_the_bound_and_can_remove_it(cluster):
    ch, d = cluster.chief, cluster.deputies[1]
    T = 30 * DAY
    b0 = keeping_rate_lower_bound(ch, d.lvlh, T)
    b1 = keeping_rate_lower_bound(ch, d.lvlh, T, {"radial": 0.005, "along_track": 0.03, "cross_track": 0.01})
    b2 = keeping_rate_lower_bound(ch, d.lvlh, T, 10.0)   # a 10 km box: the drift fits in it
    assert 0 < b1["dv_kms"] < b0["dv_kms"] and b2["dv_kms"] == 0.0
    # cross-track allowance 2 tol / r_p of δi_y at the (reduced) rate, Eq. (3)
    r_p = b1["allowance"]["di_y"]
    assert r_p == pytest.approx(2 * 0.01 / (ch.a * (1 - ch.e)), rel=2e-3)
    assert b1["dv_kms"] == pytest.approx(
        b1["gain_kms"] * ((abs(b1["node_drift_rate_per_s"]) - b1["allowance"]["rate_per_s"]) * T - r_p), rel=1e-12)


def test_node_drift_rate_closed_form_circular():
    """e = 0: rate = sin i (3/2) J2 (R/a)^2 n (cos i_c - cos i_d) exactly (first order)."""
    from formopt.constants import load_body

    body = load_body("earth_jgm2")
    a, i_c, i_d = 7078.0, np.radians(98.0), np.radians(98.0) + 1e-4
    n = np.sqrt(body.mu / a**3)
    want = np.sin(i_c) * 1.5 * body.j2 * (body.re / a) ** 2 * n * (np.cos(i_c) - np.cos(i_d))
    assert node_drift_rate(a, 0.0, i_c, 0.0, i_d, body) == pytest.approx(want, rel=1e-12)


def test_bound_report_tolerance_forms_agree(cluster):
    from formopt.keeping_bound import bound_report

    ch, d = cluster.chief, cluster.deputies[1]
    a = bound_report(ch, d.lvlh, 30 * DAY, (0.01, 0.01, 0.01), 0.004)
    b = bound_report(ch, d.lvlh, 30 * DAY, {"radial": 0.01, "along_track": 0.01, "cross_track": 0.01}, 0.004)
    assert a == b and a["ratio"] == pytest.approx(0.004 / (a["dv_mps"] * 1e-3), rel=1e-12)
    assert bound_report(ch, cluster.deputies[0].lvlh, 1 * DAY, 10.0, 0.001)["ratio"] is None   # the box absorbs it


def test_optimized_keeping_is_above_the_bound():
    """The LEO cluster's phase-90 deputy (cross-track motion from an inclination difference) kept
    one day in its 1 % box on the scp engine: every result carries the J2 bound and the optimized
    Δv over the horizon is above it (measured 0.1150 against 0.1003 m/s: 1.147; over 30 days
    3.857 against 3.78 m/s: the bound is tight, out-of-plane burns pay for the node drift)."""
    import yaml

    from formopt.design import solve_problem
    from formopt.problem import problem_from_mapping

    raw = yaml.safe_load(open("problems/leo_cluster_keeping_30d.yaml"))
    raw["deputies"] = [d for d in raw["deputies"] if d["name"] == "pco1km_a90"]
    raw["design"]["horizon_days"] = 1
    doc = solve_problem(problem_from_mapping(raw)).to_dict()
    assert doc["status"] == "ok", doc["failures"]
    dep = doc["deputies"][0]
    lb = dep["dv_per_year_lower_bound"]
    assert lb["variant"] == "j2_node_drift" and lb["dv_mps"] > 0.1          # 0.2 m/s of node drift in a day
    assert 1.0 <= lb["ratio"] < 1.3
    assert lb["ratio"] == pytest.approx(dep["total_dv_mps"] / lb["dv_mps"], rel=1e-12)
