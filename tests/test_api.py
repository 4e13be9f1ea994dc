"""formopt.api: typed problem objects over the YAML mapping (one validation path, exact round
trip), deputies[].offset, inline solver options, the calls, and the issue-13 mission study."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from formopt import api
from formopt.constants import ConfigError
from formopt.design import parse_design
from formopt.frames import eci_to_lvlh
from formopt.io import load_yaml
from formopt.nlp.ipopt import load_solver_config, split_solver_name
from formopt.problem import ProblemError, load_problem, problem_from_mapping
from formopt.tasks import run_task

ROOT = Path(__file__).resolve().parent.parent
FORMOPT = Path(sys.executable).parent / "formopt"


def chief():
    return api.Chief.from_elements(a_km=7078.0, e=0.001, i_deg=98.2)


def small_problem(design=None, **kw):
    return api.Problem(chief=chief(), deputies=[api.Deputy.projected_circular(rho_km=1.0, name="pco1km")], design=design,
                       name="api_small", **kw)


# ------------------------------------------------------------------ objects <-> YAML
@pytest.mark.parametrize("path", sorted((ROOT / "problems").glob("*.yaml")), ids=lambda p: p.stem)
def test_shipped_problem_files_round_trip_exactly(path):
    p = api.Problem.from_yaml(path)
    assert p.to_mapping() == load_yaml(path, "problem file")
    assert api.Problem.from_mapping(yaml.safe_load(p.to_yaml())) == p
    ref = load_problem(path)
    np.testing.assert_array_equal(np.array([d.lvlh for d in p.parsed.deputies]), np.array([d.lvlh for d in ref.deputies]))


def test_objects_round_trip_through_yaml_text(tmp_path):
    deps = [api.Deputy.projected_circular(rho_km=0.5, name="a"), api.Deputy.general_circular(rho_km=1, alpha_deg=10, name="b"),
            api.Deputy.hcw(A_km=1, alpha_deg=0, B_km=2, beta_deg=0, name="c"),
            api.Deputy.th(rho0_km=1, rho1=1, rho3=1, name="d"), api.Deputy.th_state(rho0_km=1, state=[0.1, 0, 0, 0, -0.2, 0], name="e"),
            api.Deputy.lvlh(r_km=np.array([0.1, 0.0, 0.0]), v_kms=[0.0, -1e-4, 0.0], name="f").offset(dv_mps=[0, 0.01, 0]),
            api.Deputy.eci(r_km=[7078.1, 0, 0], v_kms=[0, 1.0, 7.4], name="g")]
    c = api.Chief.from_eci(r_km=[7078.0, 0.0, 0.0], v_kms=[0.0, 1.0, 7.43],
                           body={"name": "e", "mu_km3_s2": 398600.4418, "re_km": 6378.137, "j2": 1.08263e-3})
    p = api.Problem(chief=c, deputies=deps, name="all", description="every form", frame_rate="ginn",
                    propagate={"model": "hcw", "orbits": 1.5, "samples": 10},
                    design=api.Shooting(model="hcw", horizon_orbits=1, free=["vy"], truth_check={"drift_m_per_orbit": 0.1}))
    path = tmp_path / "all.yaml"
    p.to_yaml(path)
    q = api.Problem.from_yaml(path)
    assert q == p and q.to_mapping() == p.to_mapping()
    assert [d.name for d in q.parsed.deputies] == list("abcdefg")
    assert isinstance(q.design, api.Shooting) and q.design.fields["free"] == ["vy"]
    assert q.parsed.frame_rate == "ginn" and q.parsed.propagate.orbits == 1.5


def test_objects_build_the_same_problem_as_the_yaml_file():
    p = api.Problem(chief=chief(), deputies=[api.Deputy.lvlh(r_km=[0.5, 0.0, 1.0], v_kms=[0.0, -0.0010602372302363635, 0.0],
                                                             name="pco1km")],
                    design=api.Shooting(model="truth", horizon_orbits=2, free=["vx", "vy", "vz"], steps_per_orbit=200,
                                        verify_orbits=30, truth_check={"drift_m_per_orbit": 0.05}), name="sso_leo_shooting")
    ref = load_problem(ROOT / "problems" / "sso_leo_shooting.yaml")
    np.testing.assert_array_equal(p.parsed.chief.r, ref.chief.r)
    np.testing.assert_array_equal(p.parsed.deputies[0].lvlh, ref.deputies[0].lvlh)
    assert p.parsed.sections["design"] == ref.sections["design"]


# ------------------------------------------------------------------ offset
def test_offset_adds_to_the_lvlh_state_of_any_form():
    nominal = api.Deputy.projected_circular(rho_km=1.0, name="n")
    moved = nominal.offset(dr_km=[0.010, 0.0, 0.0], dv_mps=[0.0, 0.01, 0.0]).named("m")
    twice = moved.offset(dr_km=[0.0, 0.002, 0.0]).named("t")
    p = api.Problem(chief=chief(), deputies=[nominal, moved, twice], name="off")
    x0, x1, x2 = (d.lvlh for d in p.parsed.deputies)
    np.testing.assert_allclose(x1 - x0, [0.010, 0, 0, 0, 1e-5, 0], rtol=0, atol=1e-17)
    np.testing.assert_allclose(x2 - x0, [0.010, 0.002, 0, 0, 1e-5, 0], rtol=0, atol=1e-17)
    assert nominal.to_mapping() == {"name": "n", "projected_circular": {"rho_km": 1.0}}  # immutable
    # an ECI deputy: the offset is in LVLH, its ECI state follows
    c = p.parsed.chief
    e = api.Deputy.eci(r_km=(c.r + [0.3, 0.1, 0.0]).tolist(), v_kms=c.v.tolist(), name="e")
    q = api.Problem(chief=chief(), deputies=[e, e.offset(dr_km=[0.0, 0.0, 0.005], dv_mps=[0.002, 0, 0]).named("e2")], name="off2")
    a, b = q.parsed.deputies
    np.testing.assert_allclose(b.lvlh - a.lvlh, [0, 0, 0.005, 2e-6, 0, 0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(eci_to_lvlh(c.r, c.v, b.r_km, b.v_kms, c.body, "exact"), b.lvlh, rtol=0, atol=1e-12)


def test_offset_in_yaml_is_checked_by_the_problem_parser():
    base = small_problem().to_mapping()
    for off, msg in [({"dr_km": [1, 2]}, "deputies[0].offset.dr_km: expected 3 numbers, got 2"),
                     ({"dv_mps": [0, "x", 0]}, "deputies[0].offset.dv_mps: expected 3 numbers"),
                     ({"dr": [0, 0, 0]}, "deputies[0].offset.dr: unknown field"),
                     ({}, "deputies[0].offset: give dr_km and/or dv_mps"),
                     ([0, 0, 0], "deputies[0].offset: expected a mapping")]:
        raw = json.loads(json.dumps(base))
        raw["deputies"][0]["offset"] = off
        with pytest.raises(ProblemError) as e1:
            problem_from_mapping(raw)
        assert str(e1.value).startswith(msg), str(e1.value)
        with pytest.raises(api.InputError) as e2:
            api.Problem.from_mapping(raw)
        assert str(e2.value).startswith(msg)
    with pytest.raises(api.InputError, match=r"^dr_km: expected 3 numbers"):
        api.Deputy.projected_circular(rho_km=1).offset(dr_km=[1, 2])


# ------------------------------------------------------------------ errors
@pytest.mark.parametrize("make, start", [
    (lambda: api.Chief.from_elements(a_km=7078, e=1.5, i_deg=98), "chief.elements.e: expected < 1"),
    (lambda: api.Chief.from_elements(e=0.1, i_deg=98), "chief.elements: give exactly one of a_km or rp_km"),
    (lambda: api.Chief.from_eci(r_km=[1, 2], v_kms=[0, 7, 0]), "chief.eci.r_km: expected 3 numbers"),
    (lambda: small_problem().replace(deputies=[api.Deputy.projected_circular(rho_km=-1)]),
     "deputies[0].projected_circular.rho_km: expected >= 0"),
    (lambda: small_problem().replace(deputies=[api.Deputy.hcw(A_km=1)]), "deputies[0].hcw_geometry.alpha_deg: missing"),
    (lambda: small_problem(api.Shooting(free=["vq"])), "design.free"),
    (lambda: small_problem(api.Keeping(horizon_orbits=2)), "design."),
    (lambda: api.Shooting(horizon=2), "horizon: unknown Shooting field"),
    (lambda: api.Problem(chief=None, deputies=[]), "chief: expected a formopt.api.Chief"),
    (lambda: api.propagate(small_problem(), orbits=-1), "orbits: expected"),
    (lambda: api.propagate(small_problem(), model="nope"), "model: unknown model"),
    (lambda: api.correct(small_problem(), "SS"), "method: unknown correction"),
    (lambda: api.correct(small_problem()), "method: missing"),
    (lambda: api.solve(small_problem()), "problem: no design section"),
    (lambda: api.solve(small_problem(api.Shooting(model="hcw")), solver={"max_itr": 3}), "solver.max_itr: unknown Ipopt option"),
    (lambda: api.solve(small_problem(api.Shooting(model="hcw")), solver="solver_nope"), "solver: unknown solver config"),
    (lambda: api.solve(small_problem(api.Shooting(model="hcw")), compare_warm_start="yes"), "compare_warm_start: expected"),
    (lambda: api.solve(42), "problem: expected a formopt.api.Problem"),
    (lambda: api.sweep({"name": "s", "problem": small_problem(), "grid": {"nope.x": [1]}}, "/nonexistent/x"), "task: expected one of"),
    (lambda: api.sweep({"name": "s", "problem": small_problem(), "task": "propagate", "grid": {"nope.x": [1]}}, "/nonexistent/x"),
     "nope.x: the base problem has no field"),
    (lambda: api.sweep("no_such_sweep.yaml", "out"), "no_such_sweep.yaml: no such sweep file"),
    (lambda: api.sweep("x.yaml", "out", workers=0), "workers: expected an integer >= 1"),
])
def test_bad_input_raises_input_error_naming_the_field_or_argument(make, start):
    with pytest.raises(api.InputError) as exc:
        make()
    assert isinstance(exc.value, ConfigError)
    msg = str(exc.value)
    assert msg.startswith(start), msg
    assert "--" not in msg.split(":")[0] and "Traceback" not in msg


# ------------------------------------------------------------------ inline solver options
def test_inline_solver_options_override_the_named_config(tmp_path):
    p = small_problem(api.Shooting(model="hcw", solver={"name": "solver_ipopt", "options": {"max_iter": 7, "tol": 1e-9}}))
    spec = parse_design(p.parsed.sections["design"], p.parsed)
    assert split_solver_name(spec.solver) == ("solver_ipopt", {"max_iter": 7, "tol": 1e-9})
    base, cfg = load_solver_config("solver_ipopt"), load_solver_config(spec.solver)
    assert cfg.ipopt == {**base.ipopt, "max_iter": 7, "tol": 1e-9} and cfg.expand == base.expand
    assert load_solver_config({"name": "solver_ipopt", "options": {"max_iter": 7, "tol": 1e-9}}).ipopt == cfg.ipopt
    assert parse_design({"type": "shooting", "model": "hcw", "solver": "solver_ipopt"}, p.parsed).solver == "solver_ipopt"
    for solver, start in [({"name": "solver_ipopt", "options": {"mu_strategy": "bogus"}}, "design.solver.options.mu_strategy: invalid"),
                          ({"options": {"max_iter": "x"}}, "design.solver.options.max_iter: wrong type"),
                          ({"options": {"tol": [1]}}, "design.solver.options.tol: expected a number or a string"),
                          ({"options": [1]}, "design.solver.options: expected a mapping"),
                          ({"name": "solver_nope"}, "design.solver.name: unknown solver config"),
                          ({"nam": "solver_ipopt"}, "design.solver.nam: unknown field")]:
        with pytest.raises(ProblemError) as exc:
            parse_design({"type": "shooting", "model": "hcw", "solver": solver}, p.parsed)
        assert str(exc.value).startswith(start), str(exc.value)


def test_solver_options_reach_ipopt():
    p = small_problem(api.Shooting(model="ss", horizon_orbits=2, warm_start="none", verify_orbits=2))
    full = api.solve(p, verify=False)
    capped = api.solve(p, solver={"max_iter": 0}, verify=False)
    assert full.solver["success"] and full.solver["iterations"] >= 1 and full.status == "ok"
    assert not capped.solver["success"] and capped.solver["iterations"] == 0 and capped.status == "failed"
    assert capped.solver["status"] == "Maximum_Iterations_Exceeded"
    assert capped.solver["name"] == 'solver_ipopt+{"max_iter":0}'


def test_relative_solver_path_is_read_from_the_problem_folder(tmp_path, monkeypatch):
    folder = tmp_path / "mission"
    folder.mkdir()
    (folder / "my_solver.yaml").write_text("name: mine\nipopt: {max_iter: 11, tol: 1.0e-9}\n")
    small_problem(api.Shooting(model="hcw", solver="my_solver.yaml"), source=folder / "p.yaml").to_yaml(folder / "p.yaml")
    monkeypatch.chdir(tmp_path)  # not the problem's folder
    p = api.Problem.from_yaml(folder / "p.yaml")
    spec = parse_design(p.parsed.sections["design"], p.parsed)
    assert Path(spec.solver) == (folder / "my_solver.yaml").resolve()
    assert load_solver_config(spec.solver).ipopt["max_iter"] == 11
    raw = load_yaml(folder / "p.yaml")  # a sweep worker passes the base problem's path as a str
    assert parse_design(raw["design"], problem_from_mapping(raw, str(folder / "p.yaml"))).solver == spec.solver
    with pytest.raises(api.InputError, match=r"^design.solver: unknown solver config"):
        api.Problem.from_mapping(load_yaml(folder / "p.yaml"))  # no file: read from the current directory


# ------------------------------------------------------------------ calls
def test_calls_give_the_task_documents():
    p = small_problem(propagate={"model": "hcw", "orbits": 2, "samples": 20})
    assert api.propagate(p) == run_task(p.parsed, "propagate")
    doc = api.propagate(p, model="ss", orbits=1.0, samples=10)
    assert doc["model"] == "ss" and doc["orbits"] == 1.0 and doc["status"] == "ok"
    c = api.correct(p, "ss", verify_orbits=2)
    ref = run_task(p.parsed, "correct", {"method": "ss", "verify_orbits": 2})
    assert c["deputies"][0]["dv_mps"] == ref["deputies"][0]["dv_mps"]
    assert c["deputies"][0]["verify"]["truth"]["along_track_drift_m_per_orbit"] == \
        ref["deputies"][0]["verify"]["truth"]["along_track_drift_m_per_orbit"]


def test_api_and_yaml_cli_path_agree_fast(tmp_path):
    """One fast end-to-end run: objects -> api.solve, and to_yaml() -> `formopt solve FILE --out DIR`
    in a fresh process, agree to 1e-9 relative."""
    sys.path.insert(0, str(ROOT / "examples"))
    try:
        import api_mission_study as study
    finally:
        sys.path.pop(0)
    d = api.Deputy.projected_circular(rho_km=1.0, name="pco1km").offset(dr_km=[0.01, 0, 0], dv_mps=[0, 0.01, 0])
    p = api.Problem(chief=chief(), deputies=[d], name="api_fast",
                    design=api.Shooting(model="truth", horizon_orbits=2, warm_start="ss", verify_orbits=3,
                                        solver={"name": "solver_ipopt", "options": {"max_iter": 200}}))
    res = api.solve(p)
    assert res.status == "ok", res.failures
    path = tmp_path / "p.yaml"
    p.to_yaml(path)
    run = subprocess.run([str(FORMOPT), "solve", str(path), "--out", str(tmp_path / "out"), "--no-plots", "-q"],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    cli = json.loads((tmp_path / "out" / "result.json").read_text())
    a, b = study.key_numbers(res.to_dict()), study.key_numbers(cli)
    assert len(a) == 4 and a["pco1km.total_dv_mps"] > 1e-5
    assert study.max_relative_difference(a, b) <= 1e-9
    assert cli["deputies"][0]["initial_lvlh"] == res.to_dict()["deputies"][0]["initial_lvlh"]


def test_mission_study_example_runs(tmp_path):
    """examples/api_mission_study.py end to end (~25 s, in the default run: issue 13's script): corrections, truth shooting, keeping with an
    injection error, table, size sweep and plot, and the YAML + CLI path to 1e-9."""
    run = subprocess.run([sys.executable, str(ROOT / "examples" / "api_mission_study.py"), str(tmp_path), "--sizes", "0.2", "5"],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    rows = json.loads((tmp_path / "table.json").read_text())
    assert [r["deputy"] for r in rows] == ["pco0.5km", "pco1km", "pco2km", "pco1km_injected"]
    for r in rows[:3]:  # the truth design removes the drift the analytical corrections leave
        assert abs(r["drift_opt_m_per_orbit"]) < 0.05 < abs(r["drift_ss_m_per_orbit"])
        assert r["dv_opt_mps"] > 0 and r["dv_sengupta_mps"] > 0
    assert abs(rows[3]["drift_opt_m_per_orbit"]) < 0.05
    assert (tmp_path / "size_sweep.png").stat().st_size > 1000
    assert "max relative difference" in run.stdout and "(ok)" in run.stdout
