"""Results that re-fly themselves: ``formopt verify RESULT.json`` / ``formopt.refly.verify_result``.

A solve result is written as result.json (through JSON, as the CLI writes it), the problem is
thrown away, and the result is flown again in truth from the file alone: every stored truth
figure (drift, requirement residuals, final state, error estimate, minimum separation) must be
reproduced to 1e-6 relative (measured: 0, bit for bit, also in a fresh process). A tampered
result exits 1, a file that is not a result exits 2 naming the field.

The results here are made self-contained with ``DesignResult.describe(problem, spec)`` (the
header formopt.design.common.new_result is to attach to every result; until it does,
test_solve_documents_are_self_contained is an expected failure)."""
import json
import subprocess
import sys
from pathlib import Path

import jsonschema
import pytest
import yaml

from formopt.cli import main
from formopt.design import solve_problem
from formopt.design.spec import parse_design
from formopt.io import to_json
from formopt.problem import load_problem, problem_from_mapping
from formopt.refly import ResultFileError, body_from_document, chief_from_document, rel_diff, verify_result
from formopt.report.result_schema import SCHEMAS

ROOT = Path(__file__).resolve().parent.parent
PROBLEMS = ROOT / "problems"
MARS_INLINE = {"mu_km3_s2": 42828.37, "re_km": 3396.19, "j2": 1.96045e-3}  # an inline body: no name, no config file


def _solved(problem, tmp_path: Path, name: str = "result.json") -> Path:
    """Solve, make the result self-contained, write it as the CLI does (to_json); the problem object is not kept."""
    spec = parse_design(problem.sections["design"], problem)
    doc = json.loads(to_json(solve_problem(problem).describe(problem, spec).to_dict()))
    jsonschema.validate(doc, SCHEMAS["solve"])
    path = tmp_path / name
    path.write_text(to_json(doc))
    return path


def _shipped(name: str):
    return load_problem(PROBLEMS / f"{name}.yaml")


def _check_reproduced(path: Path, tmp_path: Path) -> dict:
    out = tmp_path / "v"
    assert main(["verify", str(path), "--out", str(out), "-q"]) == 0
    v = json.loads((out / "verify.json").read_text())
    jsonschema.validate(v, SCHEMAS["verify"])
    doc = json.loads(path.read_text())
    assert v["agree"] is True and v["max_rel_diff"] <= 1e-6
    assert len(v["deputies"]) == len(doc["deputies"])
    for d, stored in zip(v["deputies"], doc["deputies"]):
        if d["kind"] == "receding":   # every run re-flown: its figures, and the distribution over the runs
            assert d["passed"]["stored"] == d["passed"]["recomputed"] == stored["truth"]["passed"]
            assert all(f"runs[{j}].final_lvlh" in d["figures"] for j in range(len(stored["runs"])))
            assert d["figures"]["dv_per_day_mps.mean"]["rel_diff"] == 0.0
            continue
        f = d["figures"]["along_track_drift_m_per_orbit"]
        assert f["stored"] == stored["truth"]["along_track_drift_m_per_orbit"]
        assert f["rel_diff"] <= 1e-6 and d["passed"]["stored"] == d["passed"]["recomputed"] == stored["truth"]["passed"]
        assert "final_lvlh" in d["figures"]
    return v


# --------------------------------------------------------------------------- the document
def test_document_is_self_contained(tmp_path):
    p = _shipped("hcw_reconfig_1to2km")
    doc = json.loads(_solved(p, tmp_path).read_text())
    assert doc["schema_version"] == "2" and doc["frame_rate"] == p.frame_rate
    assert doc["body_constants"] == {"name": p.body.name, "mu_km3_s2": p.body.mu, "re_km": p.body.re, "j2": p.body.j2}
    chief, rate = chief_from_document(doc)
    assert rate == p.frame_rate
    assert chief.r.tolist() == p.chief.r.tolist() and chief.v.tolist() == p.chief.v.tolist()   # bit for bit
    assert chief.body == p.chief.body
    assert doc["chief"]["elements"]["a_km"] == pytest.approx(7000.0, rel=1e-12)
    assert doc["requirement"]["type"] == "reconfiguration"
    # the old keys are all still there
    assert {"problem", "type", "model", "body", "chief", "deputies", "units", "horizon_orbits"} <= set(doc)
    assert {"a_km", "e", "period_s", "orbit_period_s", "orbit_definition"} <= set(doc["chief"])


def test_solve_documents_are_self_contained():
    doc = solve_problem(_shipped("hcw_reconfig_1to2km")).to_dict()
    assert {"body_constants", "frame_rate"} <= set(doc) and "r_eci_km" in doc["chief"]


def test_rel_diff_can_fail():
    assert rel_diff(1.0, 1.0) == 0.0 and rel_diff(0.0, 0.0) == 0.0
    assert rel_diff(1.0, 1.0 + 2e-6) == pytest.approx(2e-6, rel=1e-5)
    assert rel_diff([3.0, 4.0], [3.0, 4.0 + 5e-6]) == pytest.approx(1e-6, rel=1e-5)
    assert rel_diff(None, 1.0) is None and rel_diff([1.0], [1.0, 2.0]) is None and rel_diff(float("nan"), 1.0) is None


# --------------------------------------------------------------------------- re-flying
def test_reconfiguration_reproduced_and_tampering_detected(tmp_path, capsys):
    path = _solved(_shipped("hcw_reconfig_1to2km"), tmp_path)
    v = _check_reproduced(path, tmp_path)
    assert "requirement_residual.final_position_error_km" in v["deputies"][0]["figures"]
    capsys.readouterr()
    doc = json.loads(path.read_text())
    tr = doc["deputies"][0]["truth"]
    # a change below the tolerance still agrees; one above it exits 1
    tr["along_track_drift_m_per_orbit"] *= 1 + 1e-8
    (tmp_path / "small.json").write_text(to_json(doc))
    assert main(["verify", str(tmp_path / "small.json"), "-q"]) == 0
    tr["along_track_drift_m_per_orbit"] *= 1 + 1e-5
    (tmp_path / "tampered.json").write_text(to_json(doc))
    assert main(["verify", str(tmp_path / "tampered.json")]) == 1
    cap = capsys.readouterr()
    assert "DIFFERS" in cap.out and "formopt: failed:" in cap.err and "Traceback" not in cap.err
    # a tampered impulse: the flight itself changes
    doc = json.loads(path.read_text())
    doc["deputies"][0]["impulses"][0]["dv_mps"][1] += 1e-3
    (tmp_path / "imp.json").write_text(to_json(doc))
    assert main(["verify", str(tmp_path / "imp.json"), "-q"]) == 1


def test_inline_body_reproduced(tmp_path):
    raw = yaml.safe_load((PROBLEMS / "hcw_reconfig_1to2km.yaml").read_text())
    raw["body"] = dict(MARS_INLINE)
    p = problem_from_mapping(raw)
    path = _solved(p, tmp_path)
    doc = json.loads(path.read_text())
    assert doc["body"] == "inline" and body_from_document(doc).mu == MARS_INLINE["mu_km3_s2"]
    _check_reproduced(path, tmp_path)
    # the body constants are what it is flown with: another J2 flies another flight
    doc["body_constants"]["j2"] *= 1.01
    assert not verify_result(doc).agree


def test_shooting_reproduced_in_a_fresh_process(tmp_path):
    path = _solved(_shipped("ginn_example1_shooting"), tmp_path)
    out = tmp_path / "fresh"
    r = subprocess.run([sys.executable, "-m", "formopt.cli", "verify", str(path), "--out", str(out)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    v = json.loads((out / "verify.json").read_text())
    assert v["agree"] and v["max_rel_diff"] <= 1e-6
    assert "min_separation_truth_km" in v["figures"] and "stored" in r.stdout and "now" in r.stdout
    # another span flies another trajectory: the figures differ (exit 1), --orbits is honoured
    res = verify_result(path, orbits=12)
    assert res.orbits == 12.0 and not res.agree
    assert res.deputies[0].figures[0].rel_diff > 1e-6
    # a compare document wraps the solve document under "result"
    cmp = {"problem": "x", "type": "shooting", "model": "truth", "status": "ok", "columns": [], "rows": [],
           "result": json.loads(path.read_text())}
    assert verify_result(cmp).agree


# --------------------------------------------------------------------------- bad files
def test_bad_files_exit_2_naming_the_field(tmp_path, capsys):
    path = _solved(_shipped("hcw_reconfig_1to2km"), tmp_path)
    good = json.loads(path.read_text())

    def run(doc, name):
        f = tmp_path / name
        f.write_text(doc if isinstance(doc, str) else json.dumps(doc))
        rc = main(["verify", str(f), "-q"])
        return rc, capsys.readouterr().err

    cases = [({"a": 1}, "type: missing"), ([1, 2], "expected a JSON object"), ("{not json", "not JSON"),
             ({k: v for k, v in good.items() if k != "body_constants"}, "body_constants: missing"),
             (dict(good, chief={k: v for k, v in good["chief"].items() if k != "r_eci_km"}), "chief.r_eci_km: missing"),
             (dict(good, type="propagate"), "type: expected a solve result"),
             (dict(good, frame_rate="fast"), "frame_rate: expected one of"),
             (dict(good, body_constants=dict(good["body_constants"], mu_km3_s2=-1)), "body_constants.mu_km3_s2"),
             (dict(good, deputies=[dict(good["deputies"][0], initial_lvlh=[1, 2])]), "deputies[0].initial_lvlh: expected 6"),
             (dict(good, deputies=[dict(good["deputies"][0], truth={"verified": False, "along_track_drift_m_per_orbit": None,
                                                                     "requirement_residual": {}, "passed": None})]),
              "deputies[0].truth: the result was solved without verification")]
    for i, (doc, msg) in enumerate(cases):
        rc, err = run(doc, f"bad{i}.json")
        assert rc == 2 and msg in err and err.count("\n") == 1 and "Traceback" not in err, (msg, err)
    assert main(["verify", str(tmp_path / "missing.json"), "-q"]) == 2
    assert main(["verify", str(path), "--orbits", "5", "-q"]) == 2       # impulsive: flown over its horizon
    assert "--orbits: applies to shooting results" in capsys.readouterr().err
    with pytest.raises(ResultFileError, match="^orbits: applies"):      # the API names the argument
        verify_result(path, orbits=5)


def test_the_module_name_is_free_for_the_api():
    import importlib.util

    assert importlib.util.find_spec("formopt.verify") is None          # renamed: formopt.truth_check
    assert importlib.util.find_spec("formopt.truth_check") is not None


# --------------------------------------------------------------------------- every shipped solve problem (slow)
@pytest.mark.slow
@pytest.mark.parametrize("name", ["keeping_truth_10orbits", "keeping_box_hcw", "hcw_joint_swap", "book_example4_2_nlp",
                                  "book_example4_2_free_time", "sso_leo_shooting", "leo_cluster_keeping", "heo_pair",
                                  "leo_cluster_keeping_30d", "heo_pair_keeping_30d", "tandemx_helix_90d",
                                  "tandemx_helix_receding"])
def test_shipped_results_reproduced(name, tmp_path):
    """Every shipped solve problem (with ginn_example1_shooting and hcw_reconfig_1to2km above)."""
    _check_reproduced(_solved(_shipped(name), tmp_path), tmp_path)


@pytest.mark.slow
def test_inline_body_ginn_rate_shooting_reproduced(tmp_path):
    raw = yaml.safe_load((PROBLEMS / "ginn_example1_shooting.yaml").read_text())
    raw["body"] = {"name": "earth_inline", "mu_km3_s2": 398600.4418, "re_km": 6378.137, "j2": 1.08262668e-3}
    raw["frame_rate"] = "ginn"
    path = _solved(problem_from_mapping(raw), tmp_path)
    doc = json.loads(path.read_text())
    assert doc["frame_rate"] == "ginn" and doc["body_constants"]["name"] == "earth_inline"
    _check_reproduced(path, tmp_path)


def test_cli_solve_then_verify(tmp_path):
    """The CLI path end to end: formopt solve --out, then formopt verify of its result.json (and of compare's)."""
    prob = str(PROBLEMS / "hcw_reconfig_1to2km.yaml")
    for cmd in ("solve", "compare"):
        assert main([cmd, prob, "--out", str(tmp_path / cmd), "--no-plots", "-q"]) == 0
        assert main(["verify", str(tmp_path / cmd / "result.json"), "--out", str(tmp_path / cmd), "-q"]) == 0
        assert json.loads((tmp_path / cmd / "verify.json").read_text())["agree"] is True
