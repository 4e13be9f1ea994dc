"""Build once, solve many: the shooting and impulsive NLPs take the chief (and the formation
scale L) as parameters, so one build serves every chief of the same structure.

Checked here: one cached solver object serves several chiefs (different e, a, i, true anomaly
at epoch) and gives the optimum of a fresh build for each chief (to 1e-9 relative); the cache
grows by one entry, not one per chief; the library entry point solve_problem reuses the build
across chiefs and still starts from the analytical correction; structurally different chiefs
(truth with J2 = 0) get their own build.
"""
from __future__ import annotations

import numpy as np
import pytest
import yaml

from formopt.constants import load_body
from formopt.design import solve_problem
from formopt.elements import Chief, Elements
from formopt.models import get_model
from formopt.nlp import ipopt
from formopt.nlp.keeping import ImpulsePlan, ImpulsiveNLP, Requirement, impulsive_solver
from formopt.nlp.lvlh_sx import ModelMaps
from formopt.nlp.shooting import ShootingNLP, shooting_solver
from formopt.problem import problem_from_mapping

from .conftest import PROBLEMS

REL = 1e-9


def _chief(body, a, e, i_deg, f_deg=0.0, raan_deg=0.0, argp_deg=0.0):
    return Chief.from_elements(load_body(body), Elements(a, e, np.radians(i_deg), np.radians(raan_deg),
                                                         np.radians(argp_deg), np.radians(f_deg)))


def _maps(model, chief):
    return ModelMaps(get_model(model), chief)


def _rel(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


def _pco(chief, rho=1.0):
    """A projected-circular relative orbit with HCW velocities (drifts in J2 / eccentric models)."""
    n = chief.n
    return np.array([0.5 * rho, 0.0, rho, 0.0, -rho * n, 0.0])


# --------------------------------------------------------------------------- chief parameters
def test_chief_parameter_layout_and_numeric_default():
    chief = _chief("earth_jgm2", 7078.0, 0.01, 98.2, f_deg=20.0)
    maps = _maps("truth", chief)
    cp = maps.cp_values()
    assert maps.ncp == len(maps.cp_names) == cp.size == 3 + 6 + 8
    assert maps.cp_names[:3] == ("p_mu", "p_re", "p_j2") and maps.cp_names[-8:][:4] == ("mu", "a", "e", "n")
    assert cp[3:9] == pytest.approx(np.concatenate([chief.r, chief.v]), rel=0, abs=0)
    # symbolic methods evaluated with the numeric parameters equal the default (numeric) path
    import casadi as ca

    x = np.array([0.3, -0.2, 0.5, 1e-4, -2e-4, 3e-5])
    X_num = np.array(maps.to_model(ca.DM(x), 0.0)).ravel()
    f = ca.Function("f", [maps.cp_sym], [maps.to_model(ca.DM(x), 0.0, par=maps.cp_sym)])
    assert np.max(np.abs(np.array(f(cp)).ravel() - X_num)) == 0.0
    # another chief's values through the same symbolic expression
    other = _chief("earth_jgm2", 7400.0, 0.05, 45.0)
    X_other = np.array(_maps("truth", other).to_model(ca.DM(x), 0.0)).ravel()
    assert np.max(np.abs(np.array(f(maps.cp_values(other))).ravel() - X_other)) < 1e-12 * 7400
    th = _maps("th", _chief("earth_twobody", 7000.0, 0.2, 30.0, f_deg=40.0))
    assert th.chief_values(None).s0 == pytest.approx(np.radians(40.0))


# --------------------------------------------------------------------------- shooting
SHOOT_CASES = {
    # truth, J2 secular drift removal; chiefs differ in e, a, i
    "truth": (dict(horizon_orbits=2, free=("vx", "vy", "vz"), steps_per_orbit=30),
              [("earth_jgm2", 7078.0, 0.001, 98.2, 0.0), ("earth_jgm2", 7078.0, 0.05, 98.2, 0.0),
               ("earth_jgm2", 7600.0, 0.001, 98.2, 0.0), ("earth_jgm2", 7078.0, 0.001, 45.0, 30.0)]),
    # Tschauner-Hempel closure in true anomaly: e, f0 enter dt/ds and the TH <-> LVLH maps
    "th": (dict(horizon_orbits=1, free=("vy",), steps_per_orbit=100),
           [("earth_twobody", 7000.0, 0.1, 30.0, 0.0), ("earth_twobody", 8000.0, 0.3, 50.0, 40.0)]),
    # nonlinear multiple shooting: the chief's part at the nodes is a parameter
    "nonlinear": (dict(horizon_orbits=1, free=("vx", "vy", "vz"), steps_per_orbit=100, transcription="multiple",
                       nodes_per_orbit=4),
                  [("normalized", 1.0, 0.1, 30.0, 0.0), ("normalized", 1.3, 0.25, 60.0, 10.0)]),
}


@pytest.mark.parametrize("model", list(SHOOT_CASES))
def test_one_shooting_build_serves_many_chiefs(model):
    kw, chiefs = SHOOT_CASES[model]
    chiefs = [_chief(*c) for c in chiefs]
    L = 1.0 if model != "nonlinear" else 0.1
    n0, b0 = ipopt.cache_size(), ipopt.build_count()
    shared = None
    got = []
    for ch in chiefs:
        nlp = shooting_solver(_maps(model, ch), length_km=L, **kw)
        shared = shared or nlp
        assert nlp is shared and nlp.maps.chief is ch
        xg = _pco(ch, L)
        got.append(nlp.solve(xg, xg))
    assert ipopt.cache_size() - n0 <= 1          # one entry, not one per chief
    assert ipopt.build_count() - b0 <= 1         # (0 if an earlier test built the same structure)
    b1 = ipopt.build_count()
    for ch, out in zip(chiefs, got):
        fresh = ShootingNLP(_maps(model, ch), length_km=L, **kw).solve(_pco(ch, L))
        assert out.solve.success and fresh.solve.success
        assert _rel(out.x0_lvlh - _pco(ch, L), fresh.x0_lvlh - _pco(ch, L)) < REL
        assert out.solve.iterations == fresh.solve.iterations
        for k, v in fresh.model_residual.items():
            assert out.model_residual[k] == pytest.approx(v, rel=1e-6, abs=1e-12), k
    assert ipopt.build_count() - b1 == len(chiefs)  # the fresh builds, for comparison
    # the optimum really depends on the chief (the parameters are used)
    dvs = [o.x0_lvlh - _pco(ch, L) for ch, o in zip(chiefs, got)]
    assert _rel(dvs[0], dvs[1]) > 1e-3


def test_shooting_scale_is_a_parameter():
    """A different formation size L (the deputy's geometry) reuses the build: same optimum."""
    ch = _chief("earth_twobody", 7000.0, 0.1, 30.0)
    kw = SHOOT_CASES["th"][0]
    a = shooting_solver(_maps("th", ch), length_km=1.0, **kw)
    b = shooting_solver(_maps("th", ch), length_km=3.0, **kw)
    assert a is b and b.L == 3.0
    xg = _pco(ch, 3.0)
    out = b.solve(xg)
    fresh = ShootingNLP(_maps("th", ch), length_km=3.0, **kw).solve(xg)
    assert _rel(out.x0_lvlh - xg, fresh.x0_lvlh - xg) < REL


def test_structure_changes_get_their_own_build():
    """J2 = 0 in truth is structural (closure instead of secular terms): another cache entry;
    binding a built NLP to an incompatible chief is refused."""
    kw = dict(horizon_orbits=2, free=("vx", "vy", "vz"), steps_per_orbit=30)
    j2 = shooting_solver(_maps("truth", _chief("earth_jgm2", 7078.0, 0.001, 98.2)), length_km=1.0, **kw)
    kep = shooting_solver(_maps("truth", _chief("earth_twobody", 7078.0, 0.001, 98.2)), length_km=1.0, **kw)
    assert j2 is not kep and not j2.keplerian and kep.keplerian
    with pytest.raises(ValueError, match="cannot serve"):
        j2.bind(_maps("truth", _chief("earth_twobody", 7000.0, 0.0, 10.0)))


# --------------------------------------------------------------------------- impulsive
IMP_CASES = {
    # truth keeping, two impulses, multiple shooting (the chief at the impulses is a parameter)
    "truth_keeping": ("truth", dict(kind="keeping", horizon_orbits=3.0, plan=ImpulsePlan(2, [0.0, 0.5]),
                                    requirement=Requirement("no_drift", drift_orbits=2), steps_per_orbit=20,
                                    transcription="multiple"),
                      [("earth_jgm2", 8000.0, 0.001, 35.0), ("earth_jgm2", 8000.0, 0.04, 35.0),
                       ("earth_jgm2", 7200.0, 0.001, 70.0)]),
    # energy matching (book Eq. 4.37): the chief's energy scale n^2 a L is parametric
    "nonlinear_energy": ("nonlinear", dict(kind="keeping", horizon_orbits=1.0, plan=ImpulsePlan(1, [1.0]),
                                           requirement=Requirement("energy_match"), steps_per_orbit=200),
                         [("normalized", 1.0, 0.1, 30.0), ("normalized", 1.2, 0.2, 50.0)]),
    # TH reconfiguration: the impulse times are in chief orbits (true anomaly grid from f0)
    "th_reconfiguration": ("th", dict(kind="reconfiguration", horizon_orbits=1.0, plan=ImpulsePlan(2, [0.1, 0.7]),
                                      requirement=Requirement("reconfiguration"), steps_per_orbit=200),
                           [("earth_twobody", 7000.0, 0.05, 45.0, 0.0), ("earth_twobody", 7500.0, 0.2, 45.0, 30.0)]),
    # HCW box keeping with free times: tolerance and time scaling through L and the period
    "hcw_box_free": ("hcw", dict(kind="keeping", horizon_orbits=2.0, plan=ImpulsePlan(2, None, True, (0.0, 1.0)),
                                 requirement=Requirement("box", tolerance_km=0.02, samples_per_orbit=10, from_orbits=1.0),
                                 steps_per_orbit=60, max_dv_kms=5e-4),
                     [("earth_twobody", 7000.0, 0.0, 45.0), ("earth_twobody", 7800.0, 0.0, 45.0)]),
}


def _imp_args(name, ch):
    n = ch.n
    x0 = np.array([0.52, 0.0, 1.0, 0.0, -n * 1.01, 0.0])
    guess = np.zeros((2, 3)) if name != "nonlinear_energy" else np.zeros((1, 3))
    if name == "nonlinear_energy":
        x0 = np.array([-0.0102664927, 0.001, 0.11, 0.02, 0.02, 0.0]) * ch.a
    kw = {}
    if name == "th_reconfiguration":
        kw["targets"] = [np.array([0.3, -0.4, 0.8, 1e-4, -0.6 * n, 2e-4])]
    if name == "hcw_box_free":
        kw["references"] = [np.array([0.5, 0.0, 1.0, 0.0, -n, 0.0])]
        kw["times_guess"] = [[0.2, 0.7]]
    if name == "truth_keeping":
        guess = np.array([[0.0, 1e-5, 0.0], [0.0, 0.0, 0.0]])
    return x0, guess, kw


@pytest.mark.parametrize("name", list(IMP_CASES))
def test_one_impulsive_build_serves_many_chiefs(name):
    model, kw, chiefs = IMP_CASES[name]
    chiefs = [_chief(*c) for c in chiefs]
    L = 1.0 if model != "nonlinear" else 0.1
    n0, b0 = ipopt.cache_size(), ipopt.build_count()
    shared, got = None, []
    for ch in chiefs:
        nlp = impulsive_solver(_maps(model, ch), length_km=L, **kw)
        shared = shared or nlp
        assert nlp is shared
        x0, guess, extra = _imp_args(name, ch)
        outs, res, _ = nlp.solve([x0], [guess], **extra)
        got.append((outs[0], res))
    assert ipopt.cache_size() - n0 <= 1 and ipopt.build_count() - b0 <= 1
    for ch, (out, res) in zip(chiefs, got):
        x0, guess, extra = _imp_args(name, ch)
        fo, fres, _ = ImpulsiveNLP(_maps(model, ch), length_km=L, **kw).solve([x0], [guess], **extra)
        assert res.success and fres.success, (res.status, fres.status)
        assert _rel(out.dv_kms, fo[0].dv_kms) < REL
        assert _rel(out.times_s, fo[0].times_s) < REL
        assert out.total_dv_kms == pytest.approx(fo[0].total_dv_kms, rel=REL)
        assert res.iterations == fres.iterations
    assert _rel(got[0][0].dv_kms, got[1][0].dv_kms) > 1e-3


# --------------------------------------------------------------------------- library entry point
def _sso(a=7078.0, e=0.001, i=98.2, rho=1.0):
    raw = yaml.safe_load((PROBLEMS / "sso_leo_shooting.yaml").read_text())
    raw["chief"]["elements"].update(a_km=a, e=e, i_deg=i)
    ch = Chief.from_elements(load_body(raw["body"]), Elements(a, e, np.radians(i), 0.0, 0.0, 0.0))
    raw["deputies"][0]["lvlh"] = {"r_km": [0.5 * rho, 0.0, rho], "v_kms": [0.0, -rho * ch.n, 0.0]}
    raw["design"]["verify_orbits"] = 10
    return problem_from_mapping(raw)


def test_solve_problem_reuses_the_build_across_chiefs():
    """The library entry point over a small sweep (e, a, i and the formation size changed): one
    build; every case starts from the analytical correction (the truth default, DEFAULT_WARM) and
    passes in truth."""
    from formopt.design import DEFAULT_WARM

    ws = DEFAULT_WARM["truth"]
    docs = [solve_problem(_sso())]
    b0, n0 = ipopt.build_count(), ipopt.cache_size()
    for kw in (dict(e=0.02), dict(a=7400.0), dict(i=60.0), dict(rho=2.5)):
        docs.append(solve_problem(_sso(**kw)))
    assert ipopt.build_count() == b0 and ipopt.cache_size() == n0  # no build after the first case
    for doc in docs:
        assert doc["status"] == "ok", doc["failures"]
        assert doc["warm_start_used"] == [ws]
        w = doc["warm_start_comparison"][0]
        assert w["warm_start"] == ws and w["iterations_from_warm_start"] >= 1
        assert doc["deputies"][0]["analytical"]["method"] == ws
        assert abs(doc["deputies"][0]["truth"]["along_track_drift_m_per_orbit"]) < 0.05
    assert len({round(d["total_dv_mps"], 9) for d in docs}) == len(docs)  # the chief matters
    # the shared NLP starts from the analytical correction of the bound chief (not the given state)
    from formopt.design import maps_for, parse_design, warm_state

    p = _sso(e=0.02)
    spec = parse_design(p.sections["design"], p)
    maps = maps_for(p, "truth")
    nlp = shooting_solver(maps, horizon_orbits=int(spec.horizon_orbits), free=tuple(spec.free), objective=spec.objective,
                          transcription=spec.transcription, integrator=spec.integrator,
                          steps_per_orbit=spec.steps_per_orbit, nodes_per_orbit=spec.nodes_per_orbit,
                          weights=spec.weights, secular=tuple(spec.secular), length_km=1.0, solver=spec.solver,
                          closure=spec.closure)  # the call of design.shooting.solve
    assert ipopt.build_count() == b0
    xg = p.deputies[0].lvlh
    xa, _, used = warm_state(spec.warm_start, p.chief, xg)
    assert used == ws
    z0 = nlp.initial_guess(xg, xa)
    assert np.max(np.abs(z0)) > 0
    assert z0 == pytest.approx((xa - xg)[3:] / (1.0 * p.chief.n), rel=1e-12)


def test_print_level_is_an_option_with_its_own_build(monkeypatch, capfd):
    """Ipopt's verbosity is set by formopt.nlp.ipopt.set_print_level (what `formopt solve -v` calls),
    the environment variable only as the process default; a verbose solver is a separate build."""
    monkeypatch.delenv(ipopt.PRINT_LEVEL_ENV, raising=False)
    x = ipopt.ca.MX.sym("x")
    try:
        assert ipopt.print_level() is None
        monkeypatch.setenv(ipopt.PRINT_LEVEL_ENV, "3")
        assert ipopt.print_level() == 3
        ipopt.set_print_level(5)
        assert ipopt.print_level() == 5   # the call wins over the environment
        quiet_key = ipopt.cached_solver(("verbosity-test",), lambda: ipopt.NLPSolver(x, (x - 1) ** 2, None))
        res = quiet_key.solve([0.0])
        assert res.success and abs(res.x[0] - 1) < 1e-8
        assert "Ipopt" in capfd.readouterr().out   # print_level 5 prints Ipopt's log
        ipopt.set_print_level(0)
        again = ipopt.cached_solver(("verbosity-test",), lambda: ipopt.NLPSolver(x, (x - 1) ** 2, None))
        assert again is not quiet_key     # another level, another build
        again.solve([0.0])
        assert "Ipopt" not in capfd.readouterr().out
    finally:
        ipopt.set_print_level(None)
