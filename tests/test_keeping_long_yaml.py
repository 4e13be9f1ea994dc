"""Long-horizon keeping from YAML: horizon_days, periodic impulse schedules, the per-axis box
about a named reference, passive safety, the engine choice and its limits, and a short helix
solved and flown in truth (the 90-day and 30-day problems are slow tests in
test_keeping_long_missions.py)."""
from __future__ import annotations

import copy

import numpy as np
import pytest
import yaml

from formopt.design import solve_problem
from formopt.design.spec import parse_design
from formopt.problem import ProblemError, load_problem, problem_from_mapping

HELIX = yaml.safe_load(open("problems/tandemx_helix_90d.yaml"))


def helix(**design):
    raw = copy.deepcopy(HELIX)
    raw["design"].update(design)
    return raw


def spec_of(raw):
    p = problem_from_mapping(raw)
    return p, parse_design(p.sections["design"], p)


def errors_of(raw) -> str:
    with pytest.raises(ProblemError) as e:
        spec_of(raw)
    return str(e.value)


def test_horizon_days_and_periodic_schedule():
    p, s = spec_of(helix())
    T = p.chief.period
    assert s.horizon_orbits == pytest.approx(90 * 86400 / T, rel=1e-12)
    assert s.engine == "scp"
    t = np.array(s.impulses.times_orbits)
    assert t[0] == 0.0 and np.allclose(np.diff(t), 0.5) and t[-1] < s.horizon_orbits
    assert s.impulses.count == len(t) == int(np.floor(s.horizon_orbits / 0.5 - 1e-9)) + 1 == 2732
    assert s.requirement.tolerance_km == (0.005, 0.030, 0.005)
    assert s.requirement.reference == "nominal" and s.min_rn_separation_km == 0.150
    _, s2 = spec_of(helix(impulses={"every_orbits": 0.25, "offset_orbits": 0.1}))
    assert s2.impulses.times_orbits[:3] == pytest.approx([0.1, 0.35, 0.6])
    assert s2.requirement.from_orbits == pytest.approx(0.1)  # the box holds from the first impulse


def test_draconitic_schedule_keeps_the_argument_of_latitude():
    from formopt.flight import chief_latitude_rate

    p, s = spec_of(helix(impulses={"every_orbits": 0.5, "offset_orbits": 0.25, "unit": "draconitic"}))
    T = p.chief.period
    w = chief_latitude_rate(p.chief, s.horizon_orbits * T)
    t = np.array(s.impulses.times_orbits) * T
    np.testing.assert_allclose(np.diff(t), np.pi / w, rtol=1e-12)
    assert t[0] == pytest.approx(0.5 * np.pi / w, rel=1e-12)
    assert abs(np.pi / w - 0.5 * T) > 1.0  # s: not the osculating half period
    assert "single orbital phase" in errors_of(helix(impulses={"every_orbits": 1, "unit": "draconitic"}))


def test_one_phase_per_orbit_with_a_per_axis_box_is_refused_with_the_reason():
    msg = errors_of(helix(impulses={"every_orbits": 1}))
    assert "design.requirement.tolerance_km" in msg and "single orbital phase" in msg and "J2" in msg
    raw = helix(impulses={"every_orbits": 1})
    raw["design"]["requirement"]["tolerance_km"] = 0.01  # a scalar box (3-D distance) is allowed
    _, s = spec_of(raw)
    assert s.impulses.every_orbits == 1.0


def test_bad_long_keeping_inputs_name_their_field():
    assert "give horizon_orbits or horizon_days" in errors_of(helix(horizon_orbits=10))
    raw = helix()
    raw["design"]["requirement"]["tolerance_km"] = {"radial": 0.005, "along_track": 0.03}
    assert "design.requirement.tolerance_km.cross_track: missing" in errors_of(raw)
    assert "design.impulses.count: not with every_orbits" in errors_of(helix(impulses={"every_orbits": 0.5, "count": 3}))
    assert "design.impulses.every_orbits: expected a number > 0" in errors_of(helix(impulses={"every_orbits": 0}))
    assert "design.engine" in errors_of(helix(engine="full_nlp"))  # safety and nominal need scp
    raw = helix(engine="full_nlp", safety=None)
    del raw["design"]["safety"]
    raw["design"]["requirement"]["reference"] = "given"
    assert "MAX_HORIZON_ORBITS" in errors_of(raw)
    assert "horizon_days" in errors_of(helix(horizon_days=400))  # 5866 orbits > MAX_SCP_HORIZON_ORBITS
    sh = yaml.safe_load(open("problems/sso_leo_shooting.yaml"))
    sh["design"]["horizon_days"] = 1
    sh["design"].pop("horizon_orbits", None)
    assert "design.horizon_days: only used by type keeping" in errors_of(sh)


def test_engine_auto_keeps_the_shipped_short_problems_on_the_full_nlp():
    for name in ("keeping_truth_10orbits", "keeping_box_hcw"):
        p = load_problem(f"problems/{name}.yaml")
        assert parse_design(p.sections["design"], p).engine == "full_nlp"
    p = load_problem("problems/keeping_box_hcw.yaml")
    raw = copy.deepcopy(p.sections["design"])
    raw["engine"] = "scp"
    assert parse_design(raw, p).engine == "scp"


def _short_helix(days=0.5, **design):
    raw = helix(horizon_days=days, **design)
    return solve_problem(problem_from_mapping(raw)).to_dict()


def test_short_helix_kept_and_flown_in_truth(tmp_path):
    d = _short_helix()
    assert d["status"] == "ok", d["failures"]
    dep = d["deputies"][0]
    tr = dep["truth"]
    tol = dep["tolerance_km"]
    pos_tol = tr["tolerances"]["position_km"]
    assert tr["passed"] is True and tr["propagation_method"].startswith("sc10")
    for a in ("radial", "along_track", "cross_track"):
        assert tr["max_box_error_km"][a] <= tol[a] + pos_tol
    assert tr["max_box_error_km"]["radial"] >= 0.5 * tol["radial"]  # the box is what costs dv, not slack
    assert tr["min_rn_separation_km"] >= 0.150 and tr["min_separation_km"] >= tr["min_rn_separation_km"]
    H_s = d["horizon_orbits"] * d["chief"]["period_s"]
    assert dep["dv_per_year_mps"] == pytest.approx(dep["total_dv_mps"] * 365.25 * 86400 / H_s, rel=1e-12)
    ref = dep["reference_lvlh"]
    assert len(ref["t_s"]) >= 20 * d["horizon_orbits"] and ref["t_s"][0] == 0 and ref["t_s"][-1] == pytest.approx(H_s)
    assert np.shape(ref["r_km"]) == (len(ref["t_s"]), 3)
    assert ref["kind"] == "nominal" and ref["rate_rad_s"] > 0
    from formopt.design.references import reference_curve_from_document

    curve = reference_curve_from_document(dep, problem_from_mapping(helix()).chief)  # what formopt verify needs
    np.testing.assert_allclose(curve(np.array(ref["t_s"])), np.array(ref["r_km"]), rtol=0, atol=1e-12)
    assert abs(ref["rate_rad_s"] / problem_from_mapping(helix()).chief.n - 1) > 1e-4  # not the osculating n
    t_imp = [i["t_s"] for i in dep["impulses"]]
    assert np.allclose(np.diff(t_imp), 0.5 * d["chief"]["period_s"])
    assert dep["solver"]["engine"] == "scp" and dep["solver"]["max_defect_km"] < 1e-9
    lb = dep["lower_bound"]
    assert lb["available"] and lb["dv_mps"] <= dep["total_dv_mps"] * (1 + 1e-9)
    env = tr["box_error_envelope"]
    assert len(env["t_orbits"]) == int(np.ceil(d["horizon_orbits"] - 1e-9))
    for a in ("radial", "along_track", "cross_track"):
        assert max(env[f"{a}_km"]) == pytest.approx(tr["max_box_error_km"][a], rel=1e-12)
    from formopt.report import plots

    figs = plots.keeping_figures(d, "helix")
    assert set(figs) == {"box_errors.png", "dv_timeline.png"}
    for name, write in figs.items():
        write(tmp_path / name)
        assert (tmp_path / name).stat().st_size > 10_000


def test_safety_constraint_binds_and_holds_in_truth():
    """Ask 320 m radial / cross-track distance from a helix whose nominal minimum is 300 m
    (inside a 100 m box): the optimum moves off the nominal, costs more, and truth keeps it."""
    req = {"type": "box", "reference": "nominal", "samples_per_orbit": 20,
           "tolerance_km": {"radial": 0.1, "along_track": 0.1, "cross_track": 0.1}}
    free = _short_helix(days=0.25, requirement=req, safety={"min_rn_separation_km": 0.001})
    safe = _short_helix(days=0.25, requirement=req, safety={"min_rn_separation_km": 0.320})
    f, s = free["deputies"][0], safe["deputies"][0]
    assert f["truth"]["min_rn_separation_km"] < 0.310
    assert s["truth"]["passed"] and s["truth"]["min_rn_separation_km"] >= 0.320 - s["truth"]["tolerances"]["position_km"]
    assert s["total_dv_mps"] > f["total_dv_mps"] * 1.05
