"""Impulsive keeping and reconfiguration NLPs (formopt.nlp.keeping), through the shipped problems.

Numbers asserted: book Example 4.2 (Δv = 0.0036353, impulse of Eq. 4.60) equals the closed form
of Eq. 4.55-4.56 to 1e-6; with a free impulse time the optimum is at the deputy's periapsis (GVE
Eq. 4.71-4.73) with a lower Δv; HCW two-impulse reconfiguration equals the 6x6 STM solution to
1e-9; truth keeping over 10 orbits is verified in truth and never above the single-impulse
strategy for the same requirement; the lower bound is below every optimum.
"""
from __future__ import annotations

import numpy as np
import pytest

from formopt.constants import load_body
from formopt.corrections.impulse import optimal_impulse
from formopt.design import deputy_periapsis_times, solve_problem
from formopt.elements import Chief, Elements
from formopt.models import get_model
from formopt.models.hcw import hcw_stm
from formopt.nlp.keeping import ImpulsePlan, ImpulsiveNLP, Requirement, fly
from formopt.nlp.lvlh_sx import ModelMaps
from formopt.problem import load_problem

from .conftest import PROBLEMS

EQ_4_60 = np.array([-0.00037144, -0.00361606, -0.00003838])


def _impulses_kms(dep):
    return np.array([i["dv_mps"] for i in dep["impulses"]]) * 1e-3


# --------------------------------------------------------------------------- book Example 4.2
@pytest.fixture(scope="module")
def example42():
    return solve_problem(load_problem(PROBLEMS / "book_example4_2_nlp.yaml"))


def test_example_4_2_fixed_time_equals_closed_form(example42):
    doc = example42
    assert doc["status"] == "ok", doc["failures"]
    d = doc["deputies"][0]
    assert d["impulses"][0]["t_s"] == pytest.approx(2 * np.pi)  # "t_i = 1": one chief period (ERRATA)
    dv = _impulses_kms(d)[0]
    total = d["total_dv_mps"] * 1e-3
    assert total == pytest.approx(0.0036353, abs=5e-8)             # Eq. 4.61 to its printed digits
    assert np.max(np.abs(dv - EQ_4_60)) < 5e-9                       # Eq. 4.60 to its printed digits
    # closed form (Eq. 4.55) at the same instant, from the nonlinear model's state at t = T
    problem = load_problem(PROBLEMS / "book_example4_2_nlp.yaml")
    fl = fly("nonlinear", problem.chief, problem.deputies[0].lvlh, [], 2 * np.pi, tail_orbits=1, samples_per_orbit=400)
    x_T = fl.lvlh[-1]
    r0, r0d, th0d = fl.X[-1, 6], fl.X[-1, 7], fl.X[-1, 9]
    closed = optimal_impulse(x_T, r0, r0d, th0d, 1.0, 1.0).dv
    assert np.linalg.norm(dv - closed) / np.linalg.norm(closed) < 1e-6
    # Eq. 4.56 (signed form, ERRATA): |v1| - v* equals the magnitude
    v1 = np.array([x_T[3] - th0d * x_T[1] + r0d, x_T[4] + th0d * (x_T[0] + r0), x_T[5]])
    r1 = np.sqrt((r0 + x_T[0]) ** 2 + x_T[1] ** 2 + x_T[2] ** 2)
    assert abs(np.linalg.norm(v1) - np.sqrt((2 - r1) / r1)) == pytest.approx(total, rel=1e-6)
    # the state before the impulse is the book's (4.59): r1 = 0.89538, v_y = 1.10845 (printed truncated)
    assert r1 == pytest.approx(0.89538, abs=1e-5) and v1[1] == pytest.approx(1.10845, abs=1e-5)
    # the energy matches after the impulse, in the truth model too (two-body, mu = 1)
    assert abs(d["truth"]["requirement_residual"]["energy_mismatch_after_last_km2_s2"]) < 1e-10
    assert abs(d["truth"]["along_track_drift_m_per_orbit"]) < 1e-4  # 1e-7 a0 per orbit
    # the analytical design beside it is the same impulse
    assert d["analytical"]["total_dv_mps"] == pytest.approx(d["total_dv_mps"], rel=1e-6)


def test_example_4_2_free_time_moves_to_the_deputy_periapsis(example42):
    problem = load_problem(PROBLEMS / "book_example4_2_free_time.yaml")
    doc = solve_problem(problem)
    assert doc["status"] == "ok", doc["failures"]
    d = doc["deputies"][0]
    t_opt = d["impulses"][0]["t_s"]
    tp = deputy_periapsis_times(problem.chief, problem.deputies[0].lvlh, "exact", 0.0, 2 * np.pi)
    assert len(tp) == 1 and t_opt == pytest.approx(tp[0], abs=1e-6)        # at the deputy's periapsis
    assert t_opt / (2 * np.pi) == pytest.approx(0.98952, abs=1e-5)
    fixed = example42["deputies"][0]["total_dv_mps"]
    assert d["total_dv_mps"] < fixed - 1e-3                                  # 3.63418 < 3.63529 (1e-3 a0 units)
    # tangential at periapsis in the deputy's frame (Eq. 4.71-4.73): exact vis-viva value there,
    # and the first-order GVE value within 1 %
    gve = d["analytical"]["gve_periapsis"]
    assert d["total_dv_mps"] == pytest.approx(gve["dv_exact_at_periapsis_mps"], rel=1e-6)
    assert d["total_dv_mps"] == pytest.approx(gve["dv_gve_mps"], rel=1e-2)
    assert gve["time_to_periapsis_s"] == pytest.approx(t_opt, abs=1e-6)


# --------------------------------------------------------------------------- HCW reconfiguration
def _hcw_two_impulse(x0, xt, t1, t2, tf, n):
    B = np.vstack([np.zeros((3, 3)), np.eye(3)])
    A = np.hstack([hcw_stm(tf - t1, n) @ B, hcw_stm(tf - t2, n) @ B])
    return np.linalg.solve(A, hcw_stm(tf, n) @ (xt - x0)).reshape(2, 3)


def test_hcw_reconfiguration_equals_stm_solution():
    problem = load_problem(PROBLEMS / "hcw_reconfig_1to2km.yaml")
    doc = solve_problem(problem)
    assert doc["status"] == "ok", doc["failures"]
    d = doc["deputies"][0]
    chief = problem.chief
    T = chief.period
    closed = _hcw_two_impulse(problem.deputies[0].lvlh, np.array(d["target_lvlh"]), 0.0, 0.75 * T, 0.75 * T, chief.n)
    dv = _impulses_kms(d)
    assert np.max(np.abs(dv - closed)) / np.max(np.abs(closed)) < 1e-9
    assert d["total_dv_mps"] == pytest.approx(1e3 * np.sum(np.linalg.norm(closed, axis=1)), rel=1e-9)
    # in two-body truth the HCW design misses by the linearization error (3.2 m measured)
    assert 1e-4 < d["truth"]["requirement_residual"]["final_position_error_km"] < 0.01
    lb = d["lower_bound"]
    assert lb["available"] and lb["variant"] == "valid" and lb["ratio"] >= 1.0


def test_hcw_reconfiguration_other_times_and_free_times():
    chief = Chief.from_elements(load_body("earth_twobody"), Elements(7000.0, 0.0, np.radians(45), 0, 0, 0))
    n, T = chief.n, chief.period
    maps = ModelMaps(get_model("hcw"), chief)
    x0 = np.array([0.5, 0.0, 1.0, 0.0, -n, 0.0])
    a = np.radians(30)
    xt = np.array([np.cos(a), -2 * np.sin(a), 2 * np.cos(a), -n * np.sin(a), -2 * n * np.cos(a), -2 * n * np.sin(a)])
    nlp = ImpulsiveNLP(maps, "reconfiguration", 1.0, ImpulsePlan(2, [0.1, 0.7]), Requirement("reconfiguration"),
                       steps_per_orbit=1000, length_km=2.0)
    outs, res, _ = nlp.solve([x0], [np.zeros((2, 3))], targets=[xt])
    closed = _hcw_two_impulse(x0, xt, 0.1 * T, 0.7 * T, T, n)
    assert res.success and np.max(np.abs(outs[0].dv_kms - closed)) / np.max(np.abs(closed)) < 1e-9
    fixed_total = outs[0].total_dv_kms
    # three impulses at free times over the same orbit can only do better, and stay above the bound
    free = ImpulsiveNLP(maps, "reconfiguration", 1.0, ImpulsePlan(3, None, True, (0.0, 1.0)), Requirement("reconfiguration"),
                        steps_per_orbit=200, length_km=2.0)
    guess = np.vstack([closed[0], np.zeros(3), closed[1]])
    fo, fres, _ = free.solve([x0], [guess], targets=[xt], times_guess=[[0.1, 0.4, 0.7]])
    assert fres.success
    assert fo[0].total_dv_kms < fixed_total
    assert np.all(np.diff(fo[0].times_s) >= -1e-6) and fo[0].times_s[0] >= -1e-6 and fo[0].times_s[-1] <= T + 1e-6
    from formopt.lowerbound import reconfiguration_lower_bound

    lb = reconfiguration_lower_bound(chief, x0, xt, T)["dv_kms"]
    assert fo[0].total_dv_kms >= lb * (1 - 1e-6)


# --------------------------------------------------------------------------- keeping in truth
def test_truth_keeping_verified_and_not_above_single_impulse():
    problem = load_problem(PROBLEMS / "keeping_truth_10orbits.yaml")
    doc = solve_problem(problem)
    assert doc["status"] == "ok", doc["failures"]
    d = doc["deputies"][0]
    # verified in truth over the 9.5 orbits after the last impulse
    assert d["truth"]["passed"] and abs(d["truth"]["along_track_drift_m_per_orbit"]) < 0.05
    assert d["truth"]["drift_window_orbits"] == 9
    single = d["single_impulse"]
    assert single["solver"]["success"] and single["truth"]["passed"]
    assert d["total_dv_mps"] <= single["total_dv_mps"] * (1 + 1e-9)
    # the analytical HCW correction at t = 0 does not meet the requirement in truth (J2 drift),
    # so it is not a feasible comparison: report, don't compare
    an = d["analytical"]
    assert not an["truth"]["passed"] and abs(an["truth"]["along_track_drift_m_per_orbit"]) > 100
    assert d["lower_bound"]["available"] and d["lower_bound"]["variant"] == "valid"


def test_box_keeping_hcw():
    doc = solve_problem(load_problem(PROBLEMS / "keeping_box_hcw.yaml"))
    assert doc["status"] == "ok", doc["failures"]
    d = doc["deputies"][0]
    tol = 0.015
    assert d["truth"]["requirement_residual"]["box_max_error_km"] <= tol + 1e-3
    # one impulse cannot hold a 15 m box from a 10 m radial error (the best it can do is 20 m);
    # the analytical HCW correction misses it too
    assert d["analytical"]["truth"]["requirement_residual"]["box_max_error_km"] > tol + 2e-3
    assert not d["single_impulse"]["truth"]["passed"]
    assert len(d["impulses"]) == 2 and all(i["dv_norm_mps"] > 1e-4 for i in d["impulses"])


def test_joint_reconfiguration_keeps_separation():
    doc = solve_problem(load_problem(PROBLEMS / "hcw_joint_swap.yaml"))
    assert doc["status"] == "ok", doc["failures"]
    assert doc["joint"] and doc["min_separation_model_km"] >= 0.6 - 1e-6
    assert doc["min_separation_truth_km"] >= 0.6 * (1 - 1e-3)
    tot = sum(d["total_dv_mps"] for d in doc["deputies"])
    assert tot >= sum(doc["independent"]["total_dv_mps"]) * (1 - 1e-9)   # the constraint costs Δv
    assert tot <= sum(doc["independent"]["total_dv_mps"]) * 1.01


def test_max_dv_bound_is_respected():
    chief = Chief.from_elements(load_body("earth_twobody"), Elements(7000.0, 0.0, np.radians(45), 0, 0, 0))
    n = chief.n
    maps = ModelMaps(get_model("hcw"), chief)
    x0 = np.array([0.5, 0.0, 1.0, 0.0, -n, 0.0])
    xt = 2 * x0
    cap = 1.3e-3  # km/s per impulse (uncapped: 1.489, 1.235, 0.614, 0 m/s; 0.9 m/s is infeasible)
    free = ImpulsiveNLP(maps, "reconfiguration", 1.5, ImpulsePlan(4, [0.0, 0.4, 0.9, 1.5]), Requirement("reconfiguration"),
                        steps_per_orbit=200, length_km=2.0, max_dv_kms=cap)
    out, res, _ = free.solve([x0], [np.zeros((4, 3))], targets=[xt])
    assert res.success
    assert np.all(np.linalg.norm(out[0].dv_kms, axis=1) <= cap * (1 + 1e-6))


def test_ipopt_failure_is_reported_as_failed(tmp_path):
    cfg = tmp_path / "solver_tiny.yaml"
    cfg.write_text("name: solver_tiny\nexpand: true\nipopt: {max_iter: 1, print_level: 0}\n")
    import yaml
    from formopt.problem import problem_from_mapping

    raw = yaml.safe_load((PROBLEMS / "keeping_box_hcw.yaml").read_text())
    raw["design"]["solver"] = str(cfg)
    doc = solve_problem(problem_from_mapping(raw))
    assert doc["status"] == "failed"
    assert doc["solver"]["success"] is False and doc["solver"]["status"] == "Maximum_Iterations_Exceeded"
    assert any("Ipopt" in f for f in doc["failures"])
    assert len(doc["deputies"][0]["impulses"]) == 2  # the non-converged design is kept


@pytest.mark.slow
def test_truth_keeping_free_times():
    """Two impulses at free times over the first orbit: not above the fixed-time design."""
    import yaml
    from formopt.problem import problem_from_mapping

    raw = yaml.safe_load((PROBLEMS / "keeping_truth_10orbits.yaml").read_text())
    fixed = solve_problem(problem_from_mapping(raw))
    raw["design"]["impulses"] = {"count": 2, "free_times": True, "window_orbits": [0.0, 1.0]}
    doc = solve_problem(problem_from_mapping(raw))
    assert doc["status"] == "ok", doc["failures"]
    assert doc["deputies"][0]["total_dv_mps"] <= fixed["deputies"][0]["total_dv_mps"] * (1 + 1e-6)


def test_multiple_shooting_and_th_model_agree_with_hcw_closed_form():
    """The same reconfiguration with LVLH nodes at the impulses (multiple shooting), and in the TH
    model about a circular chief (true anomaly = n t, impulses mapped into the TH velocity scaling)."""
    chief = Chief.from_elements(load_body("earth_twobody"), Elements(7000.0, 0.0, np.radians(45), 0, 0, 0))
    n, T = chief.n, chief.period
    x0 = np.array([0.5, 0.0, 1.0, 0.0, -n, 0.0])
    xt = np.array([0.3, -0.4, 0.8, 1e-4, -0.6 * n, 2e-4])
    closed = _hcw_two_impulse(x0, xt, 0.1 * T, 0.7 * T, T, n)
    for model, tr in (("hcw", "multiple"), ("th", "single")):
        nlp = ImpulsiveNLP(ModelMaps(get_model(model), chief), "reconfiguration", 1.0, ImpulsePlan(2, [0.1, 0.7]),
                           Requirement("reconfiguration"), steps_per_orbit=1000, length_km=1.0, transcription=tr)
        outs, res, _ = nlp.solve([x0], [np.zeros((2, 3))], targets=[xt])
        assert res.success, (model, tr)
        assert np.max(np.abs(outs[0].dv_kms - closed)) / np.max(np.abs(closed)) < 1e-9, (model, tr)
        assert outs[0].times_s == pytest.approx([0.1 * T, 0.7 * T], rel=1e-12)


# --------------------------------------------------------------------------- orbit unit (formopt.periods)
def _eccentric_j2_chief():
    """e = 0.2, a = 8875 km, i = 45 deg, perigee epoch, J2 Earth (anomalistic 8307.17 s in truth,
    osculating 8320.77 s)."""
    return Chief.from_elements(load_body("earth_jgm2"), Elements(8875.0, 0.2, np.radians(45.0), 0.0, 0.0, 0.0))


def test_no_drift_window_and_truth_tail_use_the_anomalistic_period():
    from formopt.periods import anomalistic_period

    chief = _eccentric_j2_chief()
    Ta = anomalistic_period(chief)
    maps = ModelMaps(get_model("truth"), chief)
    nlp = ImpulsiveNLP(maps, "keeping", 1.0, ImpulsePlan(count=1, times_orbits=[0.5]),
                       Requirement(type="no_drift", drift_orbits=2), steps_per_orbit=20)
    part = nlp.parts[0]
    assert part.Td == Ta and part.Ts == chief.period            # drift windows vs impulse times / horizon
    assert nlp._p_chief[maps.ncp + 1] == Ta and nlp._p_chief[maps.ncp] == part.L
    assert nlp._p_chief[maps.cp_names.index("period")] == chief.period
    xg = np.array([0.2, 1.0, 0.1, 0.0, -2 * chief.n * 0.2, 0.0])
    fl = fly("truth", chief, xg, [(0.5 * chief.period, np.zeros(3))], chief.period, tail_orbits=2, samples_per_orbit=50)
    assert fl.tail_period == Ta and fl.tail_t[-1] - fl.tail_t[0] == pytest.approx(2 * Ta, rel=1e-14)
    circ = Chief.from_elements(load_body("earth_jgm2"), Elements(7000.0, 0.0, np.radians(45.0), 0.0, 0.0, 0.0))
    fc = fly("truth", circ, xg, [], circ.period, tail_orbits=2, samples_per_orbit=50)
    assert fc.tail_period == circ.period


@pytest.mark.slow
def test_truth_no_drift_keeping_eccentric_j2_chief():
    """One impulse at half an orbit, zero slope of the per-orbit mean of y over the 2 anomalistic
    orbits that follow (200 RK4 steps): in truth, perigee to perigee, the tail drifts 1.4 mm/orbit
    over 10 orbits (16 mm/orbit in windows of the osculating period)."""
    from formopt.metrics import along_track_drift

    chief = _eccentric_j2_chief()
    maps = ModelMaps(get_model("truth"), chief)
    nlp = ImpulsiveNLP(maps, "keeping", 1.0, ImpulsePlan(count=1, times_orbits=[0.5]),
                       Requirement(type="no_drift", drift_orbits=2), steps_per_orbit=200)
    xg = np.array([0.2, 1.0, 0.1, 0.0, -2 * chief.n * 0.2, 0.0])
    (out,), res, _ = nlp.solve([xg], [np.zeros((1, 3))])
    assert res.success
    fl = fly("truth", chief, xg, [(out.times_s[0], out.dv_kms[0])], chief.period, tail_orbits=10, samples_per_orbit=200)
    d = along_track_drift(fl.tail_t - fl.tail_t[0], fl.tail_lvlh[:, 1], fl.tail_period, fl.tail_lvlh[:, 4])
    assert d["orbits"] == 10 and abs(d["mean_y"] * 1e3) < 0.002                  # measured -0.0014 m/orbit
    # windows of the osculating period slide against the perigee passages: a pseudo-drift
    do = along_track_drift(fl.tail_t - fl.tail_t[0], fl.tail_lvlh[:, 1], chief.period, fl.tail_lvlh[:, 4])
    assert do["orbits"] == 9 and do["mean_y"] * 1e3 == pytest.approx(-0.0162, abs=0.001)
