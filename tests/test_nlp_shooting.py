"""Shooting NLPs (formopt.nlp.shooting) and the symbolic frame maps they use (formopt.nlp.lvlh_sx).

Numbers asserted: the CasADi frame maps equal formopt.frames to 1e-12; Example 4.1's
energy-matching root x(0) = -0.011266493 (ERRATA) comes out of closure shooting in the nonlinear
model; single / multiple / cvodes transcriptions agree; HCW closure gives vy = -2 n x; and in the
J2 truth model the thesis' deputies (HCW ICs drifting 184.68 m/orbit) and a sun-synchronous
1 km PCO keep the secular along-track drift below 5 cm/orbit over 30 orbits.
"""
from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from formopt.constants import load_body
from formopt.design import solve_problem
from formopt.elements import Chief, Elements
from formopt.frames import eci_to_lvlh, lvlh_to_eci, lvlh_to_th, th_to_lvlh
from formopt.metrics import energy_mismatch
from formopt.corrections import apply
from formopt.models import DEFAULT_WARM_START, get_model
from formopt.nlp.lvlh_sx import ModelMaps, eci_to_lvlh_sx, lvlh_to_eci_sx, lvlh_to_th_sx, th_to_lvlh_sx
from formopt.nlp.shooting import ShootingNLP, shooting_solver
from formopt.problem import load_problem
from formopt.truth_check import verify_in_truth

from .conftest import PROBLEMS

X1_ROOT = -0.011266493  # Example 4.1, unrounded root (ERRATA), to the printed digits


def normalized_chief():
    return Chief.from_elements(load_body("normalized"), Elements(1.0, 0.1, np.radians(30.0), 0.0, 0.0, 0.0))


# --------------------------------------------------------------------------- lvlh_sx
@pytest.mark.parametrize("rate", ["exact", "ginn"])
def test_symbolic_eci_lvlh_maps_match_numeric(ginn, rate):
    chief, b = ginn.chief, ginn.body
    rng = np.random.default_rng(1)
    X = ca.SX.sym("X", 12)
    f = ca.Function("f", [X], [eci_to_lvlh_sx(X[0:3], X[3:6], X[6:9], X[9:12], b.mu, b.re, b.j2, rate)])
    x = ca.SX.sym("x", 6)
    C = ca.SX.sym("C", 6)
    rd, vd = lvlh_to_eci_sx(C[0:3], C[3:6], x, b.mu, b.re, b.j2, rate)
    g = ca.Function("g", [C, x], [ca.vertcat(rd, vd)])
    for _ in range(5):
        rc = chief.r + rng.normal(size=3) * 300.0
        vc = chief.v + rng.normal(size=3) * 0.05
        rho = rng.normal(size=6) * np.array([10, 10, 10, 0.01, 0.01, 0.01])
        r2, v2 = lvlh_to_eci(rc, vc, rho, b, rate)
        got = np.array(g(np.concatenate([rc, vc]), rho)).ravel()
        assert np.max(np.abs(got - np.concatenate([r2, v2])) / np.maximum(1.0, np.abs(got))) < 1e-12
        back = np.array(f(np.concatenate([rc, vc, r2, v2]))).ravel()
        ref = eci_to_lvlh(rc, vc, r2, v2, b, rate)
        assert np.max(np.abs(back - ref)) < 1e-12
        assert np.max(np.abs(back - rho)) < 1e-9


def test_symbolic_th_maps_match_numeric():
    e, n, rho0 = 0.3, 1.1e-3, 2.0
    s = ca.SX.sym("s", 6)
    fs = ca.SX.sym("f")
    to_l = ca.Function("a", [s, fs], [th_to_lvlh_sx(s, fs, e, n, rho0)])
    to_t = ca.Function("b", [s, fs], [lvlh_to_th_sx(s, fs, e, n, rho0)])
    rng = np.random.default_rng(2)
    for f in (0.0, 1.3, 4.0, 9.0):
        v = rng.normal(size=6)
        assert np.max(np.abs(np.array(to_l(v, f)).ravel() - th_to_lvlh(v, f, e, n, rho0))) < 1e-12
        assert np.max(np.abs(np.array(to_t(v, f)).ravel() - lvlh_to_th(v, f, e, n, rho0))) < 1e-12


def test_energy_difference_matches_eci_energies():
    chief = normalized_chief()
    maps = ModelMaps(get_model("nonlinear"), chief)
    x = np.array([-0.0102664927, 0.001, 0.11, 0.02, 0.02, 0.0])
    X = maps.to_model(ca.DM(x), 0.0)
    got = float(ca.evalf(maps.energy_difference(X, 0.0)))
    rd, vd = lvlh_to_eci(chief.r, chief.v, x, chief.body)
    ref = energy_mismatch(np.concatenate([chief.r, chief.v])[None], np.concatenate([rd, vd])[None], 1.0)[0]
    assert abs(got - ref) < 1e-14
    assert abs(got - 0.004) < 2e-4  # the book: E1 = -0.496 against E0 = -0.5


# --------------------------------------------------------------------------- Keplerian closure
def test_example_4_1_root_from_closure_shooting():
    """Closure x(T) = x(0) in the nonlinear model with x(0) free recovers the unrounded energy
    root of Example 4.1 (the printed -0.01127 is its rounding)."""
    chief = normalized_chief()
    nlp = ShootingNLP(ModelMaps(get_model("nonlinear"), chief), horizon_orbits=1, free=("x",), length_km=0.1,
                      steps_per_orbit=400)
    out = nlp.solve(np.array([-0.01127, 0.0, 0.1, 0.02, 0.02, 0.0]))
    assert out.solve.success
    assert out.x0_lvlh[0] == pytest.approx(X1_ROOT, abs=5e-10)
    assert out.model_residual["closure_residual_km"] < 1e-9  # the full 6-component closure holds
    _, m = verify_in_truth(chief, out.x0_lvlh, 5)
    assert abs(m["energy_mismatch_km2_s2"]) < 1e-9


def test_transcriptions_agree():
    chief = normalized_chief()
    maps = ModelMaps(get_model("nonlinear"), chief)
    xg = np.array([-0.01127, 0.0, 0.1, 0.02, 0.025, 0.0])
    sols = {}
    for name, kw in {"single": {}, "multiple": {"transcription": "multiple", "nodes_per_orbit": 4},
                     "cvodes": {"integrator": "cvodes"}}.items():
        nlp = ShootingNLP(maps, horizon_orbits=1, free=("vx", "vy", "vz"), length_km=0.1, steps_per_orbit=400, **kw)
        out = nlp.solve(xg)
        assert out.solve.success, name
        sols[name] = out.x0_lvlh
    assert np.max(np.abs(sols["multiple"] - sols["single"])) < 1e-12
    assert np.max(np.abs(sols["cvodes"] - sols["single"])) < 1e-8  # cvodes tol 1e-10 vs RK4 400 steps


def test_hcw_closure_is_the_no_drift_condition():
    chief = Chief.from_elements(load_body("earth_twobody"), Elements(7000.0, 0.0, np.radians(45), 0, 0, 0))
    # RK4 closure error ~ h^4: 4e-8 relative at 100 steps/orbit, 4e-12 at 1000
    nlp = ShootingNLP(ModelMaps(get_model("hcw"), chief), horizon_orbits=1, free=("vy",), length_km=1.0,
                      steps_per_orbit=1000)
    xg = np.array([0.3, 0.1, 0.5, 1e-4, 0.0, 2e-4])
    out = nlp.solve(xg)
    assert out.solve.success
    assert out.x0_lvlh[4] == pytest.approx(-2 * chief.n * 0.3, rel=1e-9)
    assert out.model_residual["closure_residual_km"] < 1e-9


def test_th_model_shooting_closes_in_true_anomaly():
    chief = normalized_chief()
    nlp = ShootingNLP(ModelMaps(get_model("th"), chief), horizon_orbits=2, free=("vy",), length_km=0.01)
    xg = np.array([0.001, 0.0, 0.002, 0.0005, 0.0, 0.0])
    out = nlp.solve(xg)
    assert out.solve.success and out.model_residual["closure_residual_km"] < 1e-10
    # the linear TH periodicity condition (Sengupta Eq. 18) holds at the solution
    from formopt.corrections.th import th_periodicity_residual

    s = lvlh_to_th(out.x0_lvlh, 0.0, 0.1, chief.n, 1.0)
    assert abs(th_periodicity_residual(s, 0.0, 0.1)) < 1e-9


# --------------------------------------------------------------------------- J2 truth
def test_ginn_deputies_truth_shooting_removes_drift():
    problem = load_problem(PROBLEMS / "ginn_example1_shooting.yaml")
    # the thesis' HCW ICs in truth, same estimator (slope of the per-orbit mean of y)
    _, m0 = verify_in_truth(problem.chief, problem.deputies[0].lvlh, 30)
    assert m0["along_track_drift_m_per_orbit"] == pytest.approx(-184.68, abs=0.05)
    doc = solve_problem(problem)
    assert doc["status"] == "ok", doc["failures"]
    assert doc["type"] == "shooting" and doc["model"] == "truth"
    for d in doc["deputies"]:
        assert d["truth"]["verify_orbits"] == 30
        assert abs(d["truth"]["along_track_drift_m_per_orbit"]) < 0.05
        # the analytical warm start (the truth default, j2_drift_free: the mean-element drift-free
        # condition) flown in truth on its own: -0.29 / +0.61 m/orbit for these 10 km deputies (second order
        # in the separation; sengupta, the default before it, left -97.5 / +121.9), still outside
        # the 5 cm/orbit the design meets
        a = d["analytical"]
        assert a["method"] == DEFAULT_WARM_START["truth"] == "j2_drift_free"
        x = apply(a["method"], problem.chief, np.asarray(d["given_lvlh"])).after
        _, ma = verify_in_truth(problem.chief, x, 30)
        assert a["truth"]["along_track_drift_m_per_orbit"] == pytest.approx(ma["along_track_drift_m_per_orbit"], rel=1e-3)
        assert 0.1 < abs(a["truth"]["along_track_drift_m_per_orbit"]) < 1.0
        assert d["truth"]["passed"] and not a["truth"]["passed"]
        assert d["initial_lvlh"][:3] == pytest.approx(d["given_lvlh"][:3], abs=0)  # positions held
    # about -8.6 mm/s along-track for deputy 1 (the HCW ICs carry too much along-track speed)
    dv1 = doc["deputies"][0]["impulses"][0]["dv_mps"]
    assert dv1[1] == pytest.approx(-8.644e-3, abs=2e-6)
    # the document is self-consistent: flying initial_lvlh with its impulses reproduces the design
    from formopt.metrics import along_track_drift
    from formopt.nlp.keeping import fly

    d = doc["deputies"][0]
    imps = [(i["t_s"], np.array(i["dv_mps"]) * 1e-3) for i in d["impulses"]]
    fl = fly("truth", problem.chief, d["initial_lvlh"], imps, 30 * problem.chief.period, tail_orbits=30)
    assert np.max(np.abs(fl.after_last_lvlh - np.array(d["designed_lvlh"]))) < 1e-12
    drift = along_track_drift(fl.tail_t, fl.tail_lvlh[:, 1], problem.chief.period)["mean_y"] * 1e3
    # fly and the truth check both run the fast truth propagator (formopt.flight, formopt.truth_check):
    # the same 30-orbit flight, the same drift (measured 0.0 apart; was 1.3e-4 m/orbit with cvodes flights)
    assert fl.propagation_method.startswith("sc")
    # (to 1e-9 m/orbit: the two start states agree to 1e-12 km, i.e. the flights to ~1e-12 km/orbit)
    assert drift == pytest.approx(d["truth"]["along_track_drift_m_per_orbit"], rel=1e-9, abs=1e-9)
    # one NLP build reused for both deputies and for the cold-start comparison
    assert doc["solver"]["solves"] == 2
    assert len(doc["warm_start_comparison"]) == 2
    assert all(w["iterations_from_given_state"] >= 1 for w in doc["warm_start_comparison"])


def test_sso_leo_truth_shooting_removes_drift():
    problem = load_problem(PROBLEMS / "sso_leo_shooting.yaml")
    el = problem.chief.elements
    assert el.a == pytest.approx(7078.0) and el.e == pytest.approx(0.001) and np.degrees(el.i) == pytest.approx(98.2)
    _, m0 = verify_in_truth(problem.chief, problem.deputies[0].lvlh, 30)
    assert abs(m0["along_track_drift_m_per_orbit"]) > 10.0  # HCW ICs drift (-41.8 m/orbit measured)
    doc = solve_problem(problem)
    assert doc["status"] == "ok", doc["failures"]
    d = doc["deputies"][0]
    assert abs(d["truth"]["along_track_drift_m_per_orbit"]) < 0.05


def test_shooting_solver_is_built_once(ginn):
    maps = ModelMaps(get_model("hcw"), ginn.chief)
    a = shooting_solver(maps, horizon_orbits=1, free=("vy",), length_km=10.0)
    b = shooting_solver(maps, horizon_orbits=1, free=("vy",), length_km=10.0)
    c = shooting_solver(maps, horizon_orbits=2, free=("vy",), length_km=10.0)
    assert a is b and a is not c


def test_square_system_limited_memory_hessian_same_iterates(ginn):
    """vy free with the along-track secular condition: one equation, one unknown. The primal Newton
    step does not involve the Lagrangian's Hessian, so the limited-memory Hessian (the default for
    square systems) gives the exact-Hessian run's iterations and optimum; a non-square system keeps
    the exact Hessian."""
    maps = ModelMaps(get_model("truth"), ginn.chief)
    kw = dict(horizon_orbits=2, free=("vy",), length_km=10.0, steps_per_orbit=100)
    lm = ShootingNLP(maps, **kw)
    ex = ShootingNLP(maps, square_hessian="exact", **kw)
    assert lm.square and lm.hessian == "limited-memory (square system)" and ex.hessian == "exact"
    a, b = lm.solve(ginn.deputies[0].lvlh), ex.solve(ginn.deputies[0].lvlh)
    assert a.solve.success and b.solve.success and a.solve.iterations == b.solve.iterations
    assert np.max(np.abs(a.x0_lvlh - b.x0_lvlh)) < 1e-12
    wide = ShootingNLP(maps, horizon_orbits=2, free=("vx", "vy", "vz"), length_km=10.0, steps_per_orbit=100)
    assert not wide.square and wide.hessian == "exact"


@pytest.mark.slow
def test_truth_multiple_shooting_matches_single(ginn):
    maps = ModelMaps(get_model("truth"), ginn.chief)
    kw = dict(horizon_orbits=2, free=("vx", "vy", "vz"), length_km=10.0, steps_per_orbit=200)
    s = ShootingNLP(maps, **kw).solve(ginn.deputies[0].lvlh)
    m = ShootingNLP(maps, transcription="multiple", nodes_per_orbit=2, **kw).solve(ginn.deputies[0].lvlh)
    assert s.solve.success and m.solve.success
    assert np.max(np.abs(s.x0_lvlh - m.x0_lvlh)) < 1e-11
    _, met = verify_in_truth(ginn.chief, m.x0_lvlh, 30)
    assert abs(met["along_track_drift_m_per_orbit"]) < 0.05


@pytest.mark.slow
def test_joint_shooting_with_separation(ginn):
    """Two deputies jointly; the separation constraint is inactive here (10 km formation, 1 km
    required), so the joint optimum equals the independent ones."""
    maps = ModelMaps(get_model("truth"), ginn.chief)
    kw = dict(horizon_orbits=2, free=("vx", "vy", "vz"), length_km=10.0, steps_per_orbit=200)
    ind = [ShootingNLP(maps, **kw).solve(d.lvlh).x0_lvlh for d in ginn.deputies]
    joint = ShootingNLP(maps, n_deputies=2, min_separation_km=1.0, **kw)
    outs, res, sep = joint.solve_joint([d.lvlh for d in ginn.deputies], ind)
    assert res.success and sep > 1.0
    for o, x in zip(outs, ind):
        assert np.max(np.abs(o.x0_lvlh - x)) < 1e-10


# --------------------------------------------------------------------------- orbit unit (formopt.periods)
def _eccentric_j2_chief():
    """e = 0.2, a = 8875 km, i = 45 deg, perigee epoch, J2 Earth: anomalistic period in truth
    8307.17 s, 13.6 s shorter than the osculating 8320.77 s."""
    return Chief.from_elements(load_body("earth_jgm2"), Elements(8875.0, 0.2, np.radians(45.0), 0.0, 0.0, 0.0))


def test_shooting_orbit_unit_is_anomalistic_for_an_eccentric_j2_chief(ginn):
    from formopt.nlp.shooting import nlp_cp_values, orbit_s
    from formopt.periods import anomalistic_period

    chief = _eccentric_j2_chief()
    maps = ModelMaps(get_model("truth"), chief)
    Ta = anomalistic_period(chief)
    assert chief.period - Ta == pytest.approx(13.604, abs=1e-3)
    assert orbit_s(maps) == Ta
    k = maps.cp_names.index("period")
    assert nlp_cp_values(maps)[k] == Ta and maps.cp_values()[k] == chief.period
    nlp = ShootingNLP(maps, horizon_orbits=2, free=("vy",), steps_per_orbit=20, transcription="multiple", nodes_per_orbit=2)
    assert nlp.parameters([np.zeros(6)])[6 + k] == Ta
    assert nlp.s_nodes[-1] == pytest.approx(2 * Ta, rel=1e-15)
    # the chief part at the multiple-shooting node is the RK4 chief after half an anomalistic period
    from formopt.nlp.shooting import chief_rk4_nodes

    (at_Ta,), (at_T,) = (chief_rk4_nodes(maps, [0.0], [S], [10]) for S in (Ta / 2, chief.period / 2))
    assert np.max(np.abs(nlp._cnodes[1] - at_Ta)) == 0.0 and np.max(np.abs(at_T[:3] - at_Ta[:3])) > 10.0
    # circular / two-body chiefs keep the osculating period
    gm = ModelMaps(get_model("truth"), ginn.chief)
    assert orbit_s(gm) == ginn.chief.period and nlp_cp_values(gm)[k] == ginn.chief.period
    th = ModelMaps(get_model("th", rho0=1.0), chief)
    assert orbit_s(th) == 2 * np.pi


@pytest.mark.slow
def test_truth_shooting_eccentric_j2_chief_drift_free_perigee_to_perigee():
    """The zero-slope design over 2 anomalistic orbits (200 RK4 steps) drifts 1.1 mm/orbit in
    truth between perigee passages over 10 orbits; the osculating windows show -7.6 mm/orbit."""
    from formopt.periods import anomalistic_period
    from formopt.propagate import propagate
    from formopt.truth_check import trajectory_metrics

    chief = _eccentric_j2_chief()
    truth = get_model("truth")
    nlp = ShootingNLP(ModelMaps(truth, chief), horizon_orbits=2, free=("vy",), objective="insertion_dv", steps_per_orbit=200)
    xg = np.array([0.2, 1.0, 0.1, 0.0, -2 * chief.n * 0.2, 0.0])
    out = nlp.solve(xg)
    assert out.solve.success and abs(out.model_residual["along_track_drift_m_per_orbit"]) < 1e-6
    tr = propagate(truth, chief, out.x0_lvlh, 10, 200)
    m = trajectory_metrics(tr, chief)
    assert m["orbit_period_s"] == anomalistic_period(chief)
    assert abs(m["along_track_drift_m_per_orbit"]) < 0.002                       # measured 0.0011
    mo = trajectory_metrics(tr, chief, period=chief.period)
    assert mo["along_track_drift_m_per_orbit"] == pytest.approx(-0.0076, abs=0.0005)  # the pseudo-drift
