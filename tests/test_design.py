"""The ``design:`` section (formopt.design): validation with field-named errors, the result
document contract, analytical-vs-optimized comparison, warm-start fallback, failure reporting."""
from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from formopt.constants import ConfigError
from formopt.design import compare_problem, parse_design, solve_problem, warm_state
from formopt.io import to_json
from formopt.problem import load_problem, problem_from_mapping

from .conftest import PROBLEMS

SHIPPED = ["book_example4_2_nlp", "book_example4_2_free_time", "hcw_reconfig_1to2km", "ginn_example1_shooting",
           "sso_leo_shooting", "keeping_truth_10orbits", "keeping_box_hcw", "hcw_joint_swap"]


def _raw(name):
    return yaml.safe_load((PROBLEMS / f"{name}.yaml").read_text())


def _errors(raw):
    with pytest.raises(ConfigError) as ei:
        parse_design(raw["design"], problem_from_mapping(raw))
    return getattr(ei.value, "errors", [str(ei.value)])


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_design_sections_validate(name):
    p = load_problem(PROBLEMS / f"{name}.yaml")
    spec = parse_design(p.sections["design"], p)
    assert spec.type in ("shooting", "keeping", "reconfiguration")


def test_every_type_is_shipped():
    types = {yaml.safe_load((PROBLEMS / f"{n}.yaml").read_text())["design"]["type"] for n in SHIPPED}
    assert types == {"shooting", "keeping", "reconfiguration"}


@pytest.mark.parametrize("mutate, message", [
    (lambda d: d["impulses"].update(count=0), "design.impulses.count: expected an integer >= 1, got 0"),
    (lambda d: d.update(type="keep"), "design.type: expected one of shooting, keeping, reconfiguration, got 'keep'"),
    (lambda d: d.update(model="cw"), "design.model: expected one of"),
    (lambda d: d["impulses"].update(times_orbits=[0.5, 2.0]), "design.impulses.times_orbits: expected 1 numbers"),
    (lambda d: d["impulses"].update(times_orbits=[3.0]), "design.impulses.times_orbits: expected times inside [0, horizon_orbits = 1]"),
    (lambda d: d["impulses"].update(free_times=True), "design.impulses: give either times_orbits or free_times: true, not both"),
    (lambda d: d["requirement"].update(type="bounded"), "design.requirement.type: expected one of energy_match, no_drift, box"),
    (lambda d: d.update(model="ss"), "design.requirement.type: energy_match needs a Keplerian model"),
    (lambda d: d.pop("horizon_orbits"), "design.horizon_orbits: missing"),
    (lambda d: d.update(solver="solver_nope"), "design.solver: unknown solver config 'solver_nope'"),
    (lambda d: d.update(max_dv_mps=-1), "design.max_dv_mps: expected a number > 0, got -1"),
    (lambda d: d.update(free=["vy"]), "design.free: only used by type shooting, not keeping"),
    (lambda d: d.update(colour="red"), "design.colour: unknown field"),
    (lambda d: d.update(truth_check={"drift_m_per_orbit": 0}), "design.truth_check.drift_m_per_orbit: expected a number > 0"),
    (lambda d: d.update(joint=True), "design.joint: needs at least two deputies"),
    (lambda d: d.update(epigraph="cone"), "design.epigraph: expected one of sqrt, square"),
])
def test_keeping_errors_name_the_field(mutate, message):
    raw = _raw("book_example4_2_nlp")
    mutate(raw["design"])
    errs = _errors(raw)
    assert any(e.startswith(message) for e in errs), errs


@pytest.mark.parametrize("mutate, message", [
    (lambda d: d.update(free=["vq"]), "design.free: expected a non-empty list of distinct components"),
    (lambda d: d.update(free=[]), "design.free: expected a non-empty list"),
    (lambda d: d.update(horizon_orbits=1), "design.horizon_orbits: J2 models need >= 2 orbits"),
    (lambda d: d.update(horizon_orbits=2.5), "design.horizon_orbits: shooting needs a whole number of orbits"),
    (lambda d: d.update(objective="insertion_dv", free=["x", "vy"]), "design.free: objective insertion_dv changes velocities only"),
    (lambda d: d.update(transcription="multiple", integrator="cvodes"), "design.integrator: cvodes is offered with single shooting only"),
    (lambda d: d.update(weights=[1, 1, 1]), "design.weights: expected 6 positive numbers"),
    (lambda d: d.update(secular=["along_track", "wobble"]), "design.secular: expected a non-empty list from"),
    (lambda d: d.update(closure="full"), "design.closure: full closure (6 equations) needs all six components"),
    (lambda d: d.update(impulses={"count": 1, "times_orbits": [0]}), "design.impulses: not used by type shooting"),
    (lambda d: d.update(nodes_per_orbit=3), "design.nodes_per_orbit: must divide steps_per_orbit (200), got 3"),
])
def test_shooting_errors_name_the_field(mutate, message):
    raw = _raw("ginn_example1_shooting")
    mutate(raw["design"])
    errs = _errors(raw)
    assert any(e.startswith(message) for e in errs), errs


def test_reconfiguration_needs_targets_per_deputy():
    raw = _raw("hcw_joint_swap")
    del raw["design"]["targets"]["deputyB"]
    assert any(e.startswith("design.target: missing: reconfiguration needs a target relative orbit for deputyB") for e in _errors(raw))
    raw = _raw("hcw_joint_swap")
    raw["design"]["target"] = raw["design"].pop("targets")["deputyA"]
    assert any(e.startswith("design.target: the problem has 2 deputies") for e in _errors(raw))
    raw = _raw("hcw_reconfig_1to2km")
    raw["design"]["target"]["lvlh"]["r_km"] = [1.0, 2.0]
    assert any(e.startswith("design.target.lvlh.r_km: expected 3 numbers") for e in _errors(raw))


def test_box_with_free_times_needs_from_orbits():
    raw = _raw("keeping_box_hcw")
    raw["design"]["impulses"] = {"count": 2, "free_times": True}
    assert any(e.startswith("design.requirement.from_orbits: missing") for e in _errors(raw))
    raw["design"]["requirement"]["from_orbits"] = 0.5
    raw["design"]["impulses"]["window_orbits"] = [0.0, 1.0]
    assert any(e.startswith("design.requirement.from_orbits: the impulse window must end by from_orbits") for e in _errors(raw))


def test_all_errors_are_listed_at_once():
    raw = _raw("book_example4_2_nlp")
    raw["design"]["impulses"]["count"] = 0
    raw["design"]["max_dv_mps"] = "fast"
    errs = _errors(raw)
    assert len(errs) >= 2


def test_warm_state_falls_back_to_hcw_for_unknown_methods(ginn):
    x = ginn.deputies[0].lvlh.copy()
    x[4] += 1e-3
    after, dv, used = warm_state("no_such_method", ginn.chief, x)
    assert used.startswith("hcw_no_drift (fallback;")
    assert after[4] == pytest.approx(-2 * ginn.chief.n * x[0])
    assert dv == pytest.approx(after[3:] - x[3:])
    after2, _, used2 = warm_state("hcw", ginn.chief, x)
    assert used2 == "hcw" and after2 == pytest.approx(after)
    same, dv0, none = warm_state(None, ginn.chief, x)
    assert none == "none" and np.all(same == x) and np.all(dv0 == 0)


def test_result_document_contract_and_json():
    doc = solve_problem(load_problem(PROBLEMS / "hcw_reconfig_1to2km.yaml"))
    for key in ("type", "model", "status", "deputies", "analytical", "solver", "lower_bound"):
        assert key in doc
    assert doc["status"] == "ok" and doc["type"] == "reconfiguration" and doc["model"] == "hcw"
    d = doc["deputies"][0]
    for key in ("name", "initial_lvlh", "impulses", "total_dv_mps", "truth"):
        assert key in d
    assert len(d["initial_lvlh"]) == 6 and len(d["impulses"]) == 2
    assert set(d["impulses"][0]) >= {"t_s", "dv_mps"} and len(d["impulses"][0]["dv_mps"]) == 3
    assert set(d["truth"]) >= {"along_track_drift_m_per_orbit", "requirement_residual"}
    assert set(doc["analytical"]) >= {"method", "total_dv_mps", "truth"}
    assert set(doc["solver"]) >= {"status", "iterations", "wall_s"}
    assert doc["lower_bound"]["available"] and "valid" in doc["lower_bound"]["variant"]
    assert doc["total_dv_mps"] == pytest.approx(d["total_dv_mps"])
    back = json.loads(to_json(doc))
    assert back["deputies"][0]["total_dv_mps"] == pytest.approx(d["total_dv_mps"])


def test_compare_table_has_analytical_and_optimized_rows():
    cmp = compare_problem(load_problem(PROBLEMS / "keeping_box_hcw.yaml"))
    designs = [r[1] for r in cmp["rows"]]
    from formopt.corrections import METHODS

    assert designs == ["analytical"] * len(METHODS) + ["warm start", "single impulse", "optimized"]
    assert [r[2] for r in cmp["rows"][: len(METHODS)]] == list(METHODS)
    opt = cmp["rows"][-1]
    assert opt[cmp["columns"].index("truth_passed")] is True
    assert "analytical" in cmp["text"] and "optimized" in cmp["text"]
    assert cmp["status"] == "ok"


def test_failed_truth_check_gives_failed_status():
    """HCW-periodic ICs are not drift-free in J2 truth: a shooting design in hcw verified in truth
    with a 5 cm/orbit tolerance fails the truth check (and says why)."""
    raw = _raw("sso_leo_shooting")
    raw["design"].update(model="hcw", horizon_orbits=1)
    doc = solve_problem(problem_from_mapping(raw))
    assert doc["solver"]["success"]
    assert doc["status"] == "failed"
    assert any("truth check failed" in f for f in doc["failures"])
    assert abs(doc["deputies"][0]["truth"]["along_track_drift_m_per_orbit"]) > 10.0


def test_missing_design_section_is_a_config_error(ginn):
    with pytest.raises(ConfigError, match="design: missing"):
        solve_problem(ginn)
