"""Typed results of the API (issue 13): PropagationResult / CorrectionResult / DesignResult read like
their result.json, give tables (to_dataframe) whose numbers are the document's, and fly their
designed state (trajectory) to the numbers of an independent propagation; units in the names
(Δv m/s), Δv printed in mm/s below 1 m/s, one compare document shape, show per design type."""
import json
import sys
from pathlib import Path

import numpy as np
import pytest

from formopt import api
from formopt.cli import main
from formopt.corrections import apply
from formopt.design.format import compare_columns, residual_key
from formopt.fastprop import propagate_truth
from formopt.models.hcw import hcw_stm
from formopt.problem import load_problem
from formopt.report.result_schema import SCHEMAS
from formopt.results import SCHEMA_VERSION, MissingExtraError, dv_text
from formopt.tasks import CorrectionResult, PropagationResult, run_task

jsonschema = pytest.importorskip("jsonschema")
ROOT = Path(__file__).resolve().parent.parent
PROBLEMS = ROOT / "problems"


def chief():
    return api.Chief.from_elements(a_km=7078.0, e=0.001, i_deg=98.2)


def problem(**kw):
    return api.Problem(chief=chief(), deputies=[api.Deputy.projected_circular(rho_km=1.0, name="a"),
                                                api.Deputy.projected_circular(rho_km=2.0, alpha_deg=30.0, name="b")],
                       name="results_api", **kw)


@pytest.fixture(scope="module")
def reconfig():
    return api.solve(PROBLEMS / "hcw_reconfig_1to2km.yaml")


# --------------------------------------------------------------------------- formatting
def test_dv_text_mm_per_s_below_one_m_per_s():
    assert dv_text(0.43e-3) == "0.43 mm/s"
    assert dv_text(12.3e-3) == "12.3 mm/s"
    assert dv_text(1.234) == "1.234 m/s"
    assert dv_text(0.999) == "999 mm/s" and dv_text(1.0) == "1 m/s"
    assert dv_text(-2.5e-3) == "-2.5 mm/s"
    assert dv_text(None) == "-" and dv_text(float("nan")) == "nan"
    assert dv_text([0.43e-3, -12.3e-3, 0.0]) == "[0.43, -12.3, 0] mm/s"     # one unit, chosen by the largest
    assert dv_text([0.43e-3, 2.0, 0.0]) == "[0.00043, 2, 0] m/s"


# --------------------------------------------------------------------------- units
def test_correction_dv_in_mps():
    p = load_problem(PROBLEMS / "ginn_example1.yaml")
    c = apply("ss", p.chief, p.deputies[0].lvlh)
    np.testing.assert_array_equal(c.dv_mps, 1e3 * (c.after[3:] - c.before[3:]))
    assert c.dv_norm_mps == pytest.approx(float(np.linalg.norm(c.dv_mps)), rel=1e-15)
    assert c.predicted["dv_norm_mps"] == c.dv_norm_mps and "dv_mps" not in c.predicted


def test_correct_document_units_and_schema():
    p = problem()
    res = api.correct(p, "ss", verify_orbits=2, verify_models=["truth"])
    assert isinstance(res, CorrectionResult)
    doc = res.to_dict()
    jsonschema.validate(json.loads(json.dumps(doc)), SCHEMAS["correct"])
    assert doc["schema_version"] == SCHEMA_VERSION == "2" and doc["model_derived_for"] == "ss"
    for e, d in zip(doc["deputies"], p.parsed.deputies):
        c = apply("ss", p.parsed.chief, d.lvlh)
        assert e["dv_mps"] == c.dv_mps.tolist() and e["dv_norm_mps"] == c.dv_norm_mps
        assert "dv_kms" not in e and "dv_norm" not in e
    # the document of run_task (sweeps) is the same document
    assert res == run_task(p.parsed, "correct", {"method": "ss", "verify_orbits": 2, "verify_models": ["truth"]})
    # schema 1 keys are refused by the schema
    old = json.loads(json.dumps(doc))
    old["deputies"][0]["dv_kms"] = [0.0, 0.0, 0.0]
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(old, SCHEMAS["correct"])


# --------------------------------------------------------------------------- tables
def test_correction_dataframe_equals_the_document():
    res = api.correct(problem(), "sengupta", verify_orbits=2, verify_models=["truth"])
    df = res.to_dataframe()
    assert list(df["deputy"]) == ["a", "b"]
    for k, e in enumerate(res["deputies"]):
        assert df["dv_norm_mps"][k] == e["dv_norm_mps"]
        assert [df[f"dv_{ax}_mps"][k] for ax in "xyz"] == e["dv_mps"]
        assert df["truth_drift_after_m_per_orbit"][k] == e["verify"]["truth"]["along_track_drift_m_per_orbit"]
        assert df["truth_drift_before_m_per_orbit"][k] == e["verify"]["truth"]["before"]["along_track_drift_m_per_orbit"]


def test_design_tables_equal_the_document(reconfig):
    doc = reconfig.to_dict()
    dep = reconfig.to_dataframe()              # default: one row per deputy
    assert list(dep["deputy"]) == [d["name"] for d in doc["deputies"]]
    assert dep["total_dv_mps"][0] == doc["deputies"][0]["total_dv_mps"]
    assert dep["final_position_error_km"][0] == doc["deputies"][0]["truth"]["requirement_residual"]["final_position_error_km"]
    imp = reconfig.to_dataframe("impulses")
    assert len(imp) == len(doc["deputies"][0]["impulses"]) == 2
    assert [imp["dv_y_mps"][k] for k in range(2)] == [i["dv_mps"][1] for i in doc["deputies"][0]["impulses"]]
    assert imp["dv_norm_mps"].sum() == pytest.approx(doc["total_dv_mps"], rel=1e-12)
    st = reconfig.to_dataframe("strategies")   # solve: warm start and optimized (compare adds every method)
    assert list(st["design"]) == ["warm start", "optimized"]
    assert st["total_dv_mps"][1] == doc["deputies"][0]["total_dv_mps"]
    with pytest.raises(Exception, match="^table: expected one of deputies, strategies, impulses"):
        reconfig.table("nope")


def test_dataframe_without_pandas_is_one_line(reconfig, monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)     # import pandas now raises ImportError
    with pytest.raises(MissingExtraError) as exc:
        reconfig.to_dataframe()
    assert str(exc.value) == "pandas is not installed: pip install formopt[pandas]"
    assert reconfig.table()[0]["total_dv_mps"] == reconfig["deputies"][0]["total_dv_mps"]   # the rows need no pandas


# --------------------------------------------------------------------------- trajectories
def test_reconfiguration_trajectory_in_hcw_equals_the_stm(reconfig):
    """initial state + the optimized impulses flown in hcw (cvodes) == the HCW STM chain (Ginn after Eq. 4.28)."""
    d = reconfig["deputies"][0]
    t, r, v = reconfig.trajectory(model="hcw")
    T = reconfig.chief_obj.period
    n = 2 * np.pi / T
    x, t_prev = np.asarray(d["initial_lvlh"], float), 0.0
    for i in d["impulses"]:
        x = hcw_stm(i["t_s"] - t_prev, n) @ x + np.concatenate([np.zeros(3), 1e-3 * np.asarray(i["dv_mps"])])
        t_prev = i["t_s"]
    x = hcw_stm(reconfig["horizon_orbits"] * T - t_prev, n) @ x
    assert t[0] == 0.0 and t[-1] == pytest.approx(reconfig["horizon_orbits"] * T, rel=1e-12)
    assert r.shape == v.shape == (len(t), 3)
    np.testing.assert_allclose(np.concatenate([r[-1], v[-1]]), x, rtol=0, atol=1e-8)
    # it ends on the target relative orbit (target_lvlh: that orbit at the epoch, flown with the same STM)
    target_end = hcw_stm(reconfig["horizon_orbits"] * T, n) @ np.asarray(d["target_lvlh"], float)
    np.testing.assert_allclose(np.concatenate([r[-1], v[-1]]), target_end, rtol=0, atol=1e-6)


def test_propagation_result_trajectory_and_table():
    p = problem(propagate={"model": "truth", "orbits": 2, "samples": 50})
    res = api.propagate(p, method="fast")
    assert isinstance(res, PropagationResult)
    jsonschema.validate(json.loads(json.dumps(res.to_dict(), default=lambda a: np.asarray(a).tolist())), SCHEMAS["propagate"])
    t, r, v = res.trajectory("b")
    ref = propagate_truth(p.parsed.chief, p.parsed.deputies[1].lvlh, orbits=2, samples=101)   # independent: fastprop itself
    np.testing.assert_allclose(t, ref.t, rtol=1e-14)
    np.testing.assert_allclose(np.hstack([r, v])[-1], ref.lvlh[-1], rtol=0, atol=1e-9)
    np.testing.assert_allclose(np.hstack([r, v]), res["deputies"][1]["lvlh"], rtol=0, atol=1e-9)
    df = res.to_dataframe()
    assert df["along_track_drift_m_per_orbit"][1] == res["deputies"][1]["metrics"]["along_track_drift_m_per_orbit"]
    assert df["final_y_km"][0] == res["deputies"][0]["metrics"]["final_lvlh"][1]
    with pytest.raises(Exception, match="^deputy: the result has 2 deputies"):
        res.trajectory()
    with pytest.raises(Exception, match="^orbits: expected a number"):
        res.trajectory("a", orbits=-1)


def test_api_documents_are_the_cli_result_json(tmp_path):
    """api.propagate / api.correct give the very document `formopt propagate | correct --out` writes."""
    from formopt.io import to_json

    path = PROBLEMS / "ginn_example1.yaml"
    assert main(["propagate", str(path), "--orbits", "2", "--out", str(tmp_path / "p"), "--no-plots", "-q"]) == 0
    cli = json.loads((tmp_path / "p" / "result.json").read_text())
    assert json.loads(to_json(api.propagate(path, orbits=2).to_dict())) == cli
    assert main(["correct", str(path), "--method", "ss2", "--verify-orbits", "2", "--out", str(tmp_path / "c"), "--no-plots",
                 "-q"]) == 0
    cli = json.loads((tmp_path / "c" / "result.json").read_text())
    assert json.loads(to_json(api.correct(path, "ss2", verify_orbits=2).to_dict())) == cli


def test_correction_trajectory_flies_the_corrected_state():
    p = problem()
    res = api.correct(p, "ss", verify_orbits=2, verify_models=["truth"])
    t, r, v = res.trajectory("a", orbits=2)
    ref = propagate_truth(p.parsed.chief, np.asarray(res["deputies"][0]["after"]), orbits=2, samples=201)
    np.testing.assert_allclose(np.concatenate([r[-1], v[-1]]), ref.lvlh[-1], rtol=0, atol=1e-9)
    assert t[-1] == pytest.approx(2 * p.parsed.chief.period, rel=1e-12)


def test_shooting_trajectory_ends_at_the_stored_truth_state():
    p = api.Problem(chief=chief(), deputies=[api.Deputy.projected_circular(rho_km=1.0, name="a")], name="shoot",
                    design=api.Shooting(model="truth", horizon_orbits=2, free=["vy"], warm_start="ss", verify_orbits=3,
                                        compare_warm_start=False))
    res = api.solve(p)
    assert res.status == "ok", res.failures
    t, r, v = res.trajectory()
    tr = res["deputies"][0]["truth"]
    assert t[-1] == pytest.approx(3 * p.parsed.chief.period, rel=1e-12)
    np.testing.assert_allclose(np.concatenate([r[-1], v[-1]]), tr["final_lvlh"], rtol=0, atol=1e-9)
    # the first sample: the designed state (through ECI and back: round-off only)
    np.testing.assert_allclose(np.concatenate([r[0], v[0]]), res["deputies"][0]["designed_lvlh"], rtol=1e-13, atol=1e-15)


# --------------------------------------------------------------------------- compare: one document shape
def test_compare_document_is_the_solve_document_plus_the_comparison(tmp_path, capsys):
    assert main(["compare", str(PROBLEMS / "hcw_reconfig_1to2km.yaml"), "--out", str(tmp_path / "c"), "--no-plots", "-q"]) == 0
    doc = json.loads((tmp_path / "c" / "result.json").read_text())
    assert "result" not in doc and doc["type"] == "reconfiguration" and doc["schema_version"] == "2"
    jsonschema.validate(doc, SCHEMAS["compare"])
    jsonschema.validate(doc, SCHEMAS["solve"])
    cols = doc["comparison"]["columns"]
    assert cols == compare_columns(doc) and residual_key(doc) == "final_position_error_km" in cols
    k = cols.index("final_position_error_km")
    opt = [r for r in doc["comparison"]["rows"] if r[1] == "optimized"][0]
    assert opt[k] == doc["deputies"][0]["truth"]["requirement_residual"]["final_position_error_km"]
    assert all(not isinstance(r[k], str) for r in doc["comparison"]["rows"])   # numbers only; text in 'note'
    # formopt verify reads it as a solve result
    assert main(["verify", str(tmp_path / "c" / "result.json"), "-q"]) == 0
    capsys.readouterr()


def test_cli_prints_dv_in_mm_per_s(tmp_path, capsys):
    assert main(["correct", str(PROBLEMS / "ginn_example1.yaml"), "--method", "ss"]) == 0
    out = capsys.readouterr().out
    p = load_problem(PROBLEMS / "ginn_example1.yaml")
    c = apply("ss", p.chief, p.deputies[0].lvlh)
    assert c.dv_norm_mps < 1.0 and f"|dv| = {c.dv_norm_mps * 1e3:.4g} mm/s" in out and "km/s" not in out


# --------------------------------------------------------------------------- show
def test_show_prints_the_fields_of_the_design_type(capsys):
    import yaml

    assert main(["show", str(PROBLEMS / "keeping_box_hcw.yaml")]) == 0
    d = yaml.safe_load(capsys.readouterr().out)["design"]
    assert d["type"] == "keeping" and {"impulses", "requirement", "horizon_orbits", "model"} <= set(d)
    assert not {"free", "closure", "secular", "objective", "nodes_per_orbit", "verify_orbits"} & set(d)
    assert main(["show", str(PROBLEMS / "ginn_example1_shooting.yaml")]) == 0
    d = yaml.safe_load(capsys.readouterr().out)["design"]
    assert d["type"] == "shooting" and "free" in d and not {"impulses", "requirement", "max_dv_mps"} & set(d)


def test_deputies_table_flattens_per_axis_residuals():
    """Numbers only in a table: a per-axis residual (a mapping) becomes one column per axis, a
    list (a sampled envelope) stays out."""
    from formopt.design.results import DeputyResult, DesignResult, Impulse, TruthResult

    tr = TruthResult(kind="flight", passed=True, tolerances={}, along_track_drift_m_per_orbit=0.5,
                     requirement_residual={"along_track_drift_m_per_orbit": 0.5, "box_max_error_km": 0.02,
                                           "max_box_error_km": {"x": 0.01, "y": 0.02, "z": 0.005}, "envelope": [1.0, 2.0]})
    dep = DeputyResult(name="d", initial_lvlh=[0.0] * 6, impulses=[Impulse(0.0, np.array([0.0, 1e-6, 0.0]))],
                       total_dv_mps=1e-3, solver={"status": "Solve_Succeeded", "iterations": 3}, truth=tr)
    res = DesignResult(problem="p", type="keeping", model="hcw", horizon_orbits=2.0, verify_orbits=None, length_scale_km=1.0,
                       body="earth", chief={}, deputies=[dep])
    row = res.table()[0]
    assert row["box_max_error_km"] == 0.02 and row["max_box_error_km.y"] == 0.02 and row["max_box_error_km.z"] == 0.005
    assert "envelope" not in row and "max_box_error_km" not in row
    assert res.table("impulses")[0]["dv_y_mps"] == pytest.approx(1e-3, rel=1e-12)
    with pytest.raises(ValueError, match="no chief"):
        res.trajectory()
