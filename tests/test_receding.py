"""Receding-horizon keeping (formopt.design.receding, formopt.design.closed_loop): the error
draws against their distributions, the statistics against hand values, the zero-error closed loop
against the one-plan optimum (issue: within 5 %; measured 3e-6), runs reproducible alone, in
worker processes and from the result file (formopt verify: bit for bit)."""
from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest

from formopt.design import solve_problem
from formopt.design.closed_loop import (Errors, box_statistics, executed_impulse, navigation_estimate, run_deputy,
                                        run_rng)
from formopt.design.receding import deputy_curves, summarize_runs
from formopt.design.spec import parse_design
from formopt.problem import load_problem, problem_from_mapping
from formopt.refly import verify_result

ROOT = Path(__file__).resolve().parent.parent
SHIPPED = ROOT / "problems" / "tandemx_helix_receding.yaml"
TANDEMX = Errors(maneuver_magnitude_pct=1.0, maneuver_pointing_deg=1.0, nav_position_m=1.0, nav_velocity_mmps=1.0)


def _problem(horizon_orbits=None, errors=None, runs=None, plan=None, execute=None, mode="receding"):
    """The shipped helix problem with its receding block edited (horizon in orbits)."""
    p = load_problem(SHIPPED)
    raw = copy.deepcopy(p.raw)
    d = raw["design"]
    if horizon_orbits is not None:
        d.pop("horizon_days")
        d["horizon_orbits"] = horizon_orbits
    rc = d["receding"]
    if errors is not None:
        rc["errors"] = errors
    if runs is not None:
        rc["runs"] = runs
    if plan is not None:
        rc["plan_orbits"] = plan
    if execute is not None:
        rc["execute_orbits"] = execute
    if mode != "receding":
        d.pop("mode")
        d.pop("receding")
    return problem_from_mapping(raw, p.source)


# ----------------------------------------------------------------------------- error draws
def test_executed_impulse_follows_the_error_model():
    """Magnitude: 1 + N(0, 0.01); pointing: a 2-D transverse Gaussian of 1 deg per axis, so the
    tilt angle is Rayleigh (mean sigma sqrt(pi / 2) = 1.2533 deg); 5000 draws."""
    rng = np.random.default_rng(7)
    dv = np.array([1e-6, -2e-6, 0.5e-6])
    n0 = np.linalg.norm(dv)
    out = np.array([executed_impulse(dv, rng, TANDEMX) for _ in range(5000)])
    ratio = np.linalg.norm(out, axis=1) / n0
    assert abs(ratio.mean() - 1.0) < 6e-4                      # sigma of the mean 1.4e-4
    assert abs(ratio.std() - 0.01) < 5e-4                      # sigma of the std 1e-4
    tilt = np.degrees(np.arccos(np.clip(out @ dv / (np.linalg.norm(out, axis=1) * n0), -1, 1)))
    assert abs(tilt.mean() - math.sqrt(math.pi / 2)) < 0.04    # sigma of the mean 0.0093 deg
    assert abs(np.sqrt(np.mean(tilt ** 2)) - math.sqrt(2.0)) < 0.04   # sigma 0.01 deg
    # no errors: the commanded impulse; a zero impulse stays zero
    assert np.array_equal(executed_impulse(dv, rng, Errors()), dv)
    assert np.array_equal(executed_impulse(np.zeros(3), rng, TANDEMX), np.zeros(3))


def test_navigation_estimate_per_axis_sigmas():
    rng = np.random.default_rng(3)
    x = np.array([0.1, -0.6, 0.4, 1e-4, 0.0, -2e-4])
    est = np.array([navigation_estimate(x, rng, TANDEMX) for _ in range(5000)]) - x
    assert np.allclose(est[:, :3].std(axis=0), 1e-3, rtol=0.04)    # 1 m in km (sigma of the std 1 %)
    assert np.allclose(est[:, 3:].std(axis=0), 1e-6, rtol=0.04)    # 1 mm/s in km/s
    assert np.all(np.abs(est.mean(axis=0)) < np.array([6e-5] * 3 + [6e-8] * 3))


def test_run_streams_are_independent_of_order():
    """Run r of deputy d draws from default_rng([seed, r, d]): the same numbers alone or after others."""
    a = run_rng(5, 3, 0).standard_normal(4)
    b = run_rng(5, 3, 0).standard_normal(4)
    c = run_rng(5, 4, 0).standard_normal(4)
    assert np.array_equal(a, b) and not np.allclose(a, c)


# ----------------------------------------------------------------------------- statistics
def test_box_statistics_by_hand():
    dev = np.array([[0.003, 0.0, 0.0], [-0.006, 0.02, 0.001], [0.0, -0.04, 0.0], [0.0, 0.0, 0.0]])
    st = box_statistics(dev, (0.005, 0.03, 0.005))
    assert st["box_error_km"]["radial"]["rms"] == pytest.approx(math.sqrt((0.003 ** 2 + 0.006 ** 2) / 4), rel=1e-15)
    assert st["box_error_km"]["along_track"]["max"] == 0.04
    assert st["box_exceedance_fraction"] == 0.5       # samples 2 (radial) and 3 (along-track)
    assert box_statistics(dev, 0.03)["box_exceedance_fraction"] == 0.25   # the 3-D distance: sample 3 only


def test_summarize_runs_pools_samples_and_takes_percentiles():
    def run(dv, rms, mx, n):
        return {"status": "ok", "total_dv_mps": dv, "samples": n, "box_exceedance_fraction": 0.1,
                "box_error_km": {a: {"rms": rms, "max": mx} for a in ("radial", "along_track", "cross_track")}}

    runs = [run(1.0, 0.001, 0.004, 100), run(3.0, 0.002, 0.006, 300), {"status": "failed", "total_dv_mps": None}]
    st = summarize_runs(runs, days=2.0)
    assert st["runs_ok"] == 2
    assert st["total_dv_mps"] == 2.0
    assert st["dv_per_day_mps"]["mean"] == 1.0 and st["dv_per_day_mps"]["p95"] == pytest.approx(0.5 + 0.95)
    assert st["box_error_km"]["radial"]["rms"] == pytest.approx(math.sqrt((100 * 1e-6 + 300 * 4e-6) / 400))
    assert st["box_error_km"]["radial"]["max"] == 0.006
    assert st["dv_per_year_mps"] == 365.25


# ----------------------------------------------------------------------------- the closed loop
@pytest.fixture(scope="module")
def six_orbits():
    """Zero errors, 6 orbits, plan 3 / execute 1: the closed loop and the one plan (scp engine)."""
    rh = solve_problem(_problem(horizon_orbits=6, errors={}, runs=5))
    one = solve_problem(_problem(horizon_orbits=6, mode="plan"))
    return rh, one


def test_zero_errors_reproduce_the_one_plan(six_orbits):
    """The issue asks within 5 %; the closed loop replans with the same flow and schedule, so the
    receding plans agree with the one plan to the SCP tolerance: measured 1.0000028."""
    rh, one = six_orbits
    doc = rh.to_dict()
    assert doc["status"] == "ok" and one.to_dict()["status"] == "ok"
    d = doc["deputies"][0]
    assert doc["receding"]["runs_flown"] == 1 and "one flown" in doc["receding"]["note"]   # runs: 5, all identical
    ratio = d["total_dv_mps"] / one.to_dict()["deputies"][0]["total_dv_mps"]
    assert abs(ratio - 1.0) < 1e-4, ratio
    assert d["truth"]["passed"] is True
    assert d["runs"][0]["cycles"] == 6 and d["runs"][0]["cycles_not_converged"] == 0
    # the box held in truth as the one plan's did: both ride the radial edge (5.0194 vs 5.0198 m at
    # 100 samples/orbit of a box kept at 20 samples/orbit); the along-track errors differ (23.6 vs
    # 21.0 m of 30) since the minimum-dv distribution over the impulses is not unique
    mx = one.to_dict()["deputies"][0]["truth"]["max_box_error_km"]
    tol = d["tolerance_km"]
    for a in ("radial", "along_track", "cross_track"):
        assert d["box_error_km"][a]["max"] <= tol[a] + 5e-5 and mx[a] <= tol[a] + 5e-5
    assert d["box_error_km"]["radial"]["max"] == pytest.approx(mx["radial"], abs=1e-6)
    assert d["truth"]["min_rn_separation_km"] > 0.15


def test_zero_error_result_verifies_bit_for_bit(six_orbits):
    import json

    import jsonschema

    from formopt.io import to_json
    from formopt.report.result_schema import SCHEMAS

    doc = json.loads(to_json(six_orbits[0].to_dict()))
    jsonschema.validate(doc, SCHEMAS["solve"])
    v = verify_result(doc)
    assert v.agree and v.max_rel_diff == 0.0
    assert len(v.deputies[0].figures) > 20
    jsonschema.validate(json.loads(to_json(v.to_dict())), SCHEMAS["verify"])


@pytest.fixture(scope="module")
def with_errors():
    """TanDEM-X-like errors, 4 orbits, two runs in this process (workers=1)."""
    p = _problem(horizon_orbits=4, runs=2, plan=2)
    return p, solve_problem(p, workers=1).to_dict()


def test_errors_cost_dv_and_spread_the_box(with_errors):
    _, doc = with_errors
    d = doc["deputies"][0]
    assert doc["status"] == "ok", doc["failures"]
    assert len(d["runs"]) == 2 and all(r["status"] == "ok" for r in d["runs"])
    zero = solve_problem(_problem(horizon_orbits=4, errors={}, plan=2)).to_dict()["deputies"][0]
    assert d["dv_per_day_mps"]["mean"] > 3 * zero["dv_per_day_mps"]["mean"]
    assert d["box_error_km"]["along_track"]["rms"] > zero["box_error_km"]["along_track"]["rms"]
    assert d["runs"][0]["total_dv_mps"] != d["runs"][1]["total_dv_mps"]
    # executed impulses differ from the commanded ones by the drawn errors, not wholesale
    assert d["runs"][0]["total_dv_mps"] == pytest.approx(d["runs"][0]["commanded_dv_mps"], rel=0.05)
    assert d["dv_per_year_lower_bound"]["ratio"] is None or d["dv_per_year_lower_bound"]["ratio"] >= 1.0


def test_a_run_alone_equals_the_same_run_in_the_monte_carlo(with_errors):
    p, doc = with_errors
    spec = parse_design(p.sections["design"], p)
    alone = run_deputy(p, spec, 0, 1, deputy_curves(p, spec)[0][1])
    stored = doc["deputies"][0]["runs"][1]
    assert alone["total_dv_mps"] == stored["total_dv_mps"]
    assert alone["box_error_km"] == stored["box_error_km"]
    assert alone["impulses"] == stored["impulses"]


def test_runs_on_worker_processes_equal_the_in_process_runs(with_errors):
    p, doc = with_errors
    pooled = solve_problem(p, workers=2).to_dict()
    assert "local process pool" in pooled["receding"]["executor"]
    for a, b in zip(doc["deputies"][0]["runs"], pooled["deputies"][0]["runs"]):
        assert a["total_dv_mps"] == b["total_dv_mps"] and a["final_lvlh"] == b["final_lvlh"]


def test_error_result_verifies_and_a_tampered_run_does_not(with_errors):
    _, doc = with_errors
    assert verify_result(doc).agree
    bad = copy.deepcopy(doc)
    bad["deputies"][0]["runs"][1]["impulses"][3]["dv_mps"][0] += 1e-3   # 1 mm/s on one executed impulse
    v = verify_result(bad)
    assert not v.agree
    worst = max(v.deputies[0].figures, key=lambda f: f.rel_diff or 0.0)
    assert worst.name.startswith("runs[1].") and worst.rel_diff > 1e-4


def test_a_planner_that_fails_gives_a_failed_result_with_one_line(tmp_path, monkeypatch, capfd):
    """Every plan raising (as a Clarabel numerical failure would): status failed, one failure line
    naming the deputy, the count and the first run's time, the numbers null, exit code 1."""
    import json

    import yaml

    import formopt.nlp.keeping_scp as ks
    from formopt.cli import main

    def boom(self, *a, **k):
        raise RuntimeError("Clarabel: numerical error")

    monkeypatch.setattr(ks.KeepingSCP, "solve", boom)
    raw = copy.deepcopy(_problem(horizon_orbits=3, runs=3, plan=2).raw)
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(raw))
    rc = main(["solve", str(path), "--workers", "1", "--out", str(tmp_path / "out"), "--no-plots", "-q"])
    err = capfd.readouterr().err
    assert rc == 1 and "Traceback" not in err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "3 of 3 receding run(s) failed; run 0: planner at t = 0 orbits" in lines[0]
    doc = json.loads((tmp_path / "out" / "result.json").read_text())
    d = doc["deputies"][0]
    assert doc["status"] == "failed" and doc["total_dv_mps"] is None and d["dv_per_day_mps"]["mean"] is None
    assert d["truth"]["failed"] is True and "Clarabel" in d["truth"]["error"]
