"""``formopt verify`` of long-keeping results (the scp engine, formopt.design.keeping.solve_scp):
a short TanDEM-X-like helix (1 day, impulses every 0.5 orbit, per-axis box 5 / 30 / 5 m about
the nominal helix, passive safety 150 m) is solved, written as result.json and flown again in
truth from the file alone: the nominal reference from ``reference_lvlh`` (its rate and curve
parameters), the per-axis tolerance the design used (``deputies[].tolerance_km``), the
passive-safety bound, every box error (per axis, per orbit) reproduced bit for bit; a tampered
box error exits 1. A coasting reference with a size-fraction box (``analytical.reference_lvlh``,
per-deputy tolerance: the header's is [0, 0, 0]) too. The 30- and 90-day shipped problems are
slow cases of tests/test_refly.py::test_shipped_results_reproduced."""
from __future__ import annotations

import copy
import json
from pathlib import Path

import jsonschema
import numpy as np
import pytest
import yaml

from formopt.cli import main
from formopt.constants import ConfigError, MAX_ORBITS
from formopt.design import solve_problem
from formopt.design.spec import parse_design
from formopt.design.tables import flight_span
from formopt.io import to_json
from formopt.problem import problem_from_mapping
from formopt.refly import safety_bound, verify_result
from formopt.report.result_schema import SCHEMAS

ROOT = Path(__file__).resolve().parent.parent
HELIX = yaml.safe_load((ROOT / "problems" / "tandemx_helix_90d.yaml").read_text())
AXES = ("radial", "along_track", "cross_track")
HELIX_VX = -0.00033103372378578364  # the helix deputy's radial velocity (km/s)
D_RN = HELIX["design"]["safety"]["min_rn_separation_km"]  # 0.150 km


def _helix(days: float, **design) -> dict:
    raw = copy.deepcopy(HELIX)
    raw["design"].update(horizon_days=days, **design)
    return raw


def _solve(raw: dict):
    p = problem_from_mapping(raw)
    res = solve_problem(p).describe(p, parse_design(p.sections["design"], p))
    doc = json.loads(to_json(res.to_dict()))
    jsonschema.validate(doc, SCHEMAS["solve"])
    return res, doc


def _with_bound(doc: dict) -> dict:
    """The document as it is to be written (the lead's problem_header change: the safety bound
    the truth check judged, requirement.min_rn_separation_km); a no-op once it is written."""
    doc = copy.deepcopy(doc)
    if safety_bound(doc) is None:
        doc["requirement"]["min_rn_separation_km"] = D_RN
    return doc


def _write(doc: dict, path: Path) -> str:
    path.write_text(to_json(doc))
    return str(path)


@pytest.fixture(scope="module")
def helix_day():
    res, doc = _solve(_helix(1.0))
    assert doc["status"] == "ok" and doc["deputies"][0]["truth"]["passed"] is True
    return res, doc


def test_helix_day_reproduced_from_the_file(helix_day, tmp_path, capsys):
    _, doc = helix_day
    dep = doc["deputies"][0]
    assert dep["reference_lvlh"]["kind"] == "nominal" and "reference_lvlh" not in dep["analytical"]
    assert dep["tolerance_km"] == {"radial": 0.005, "along_track": 0.030, "cross_track": 0.005}
    path = _write(_with_bound(doc), tmp_path / "result.json")
    out = tmp_path / "v"
    assert main(["verify", path, "--out", str(out), "-q"]) == 0
    v = json.loads((out / "verify.json").read_text())
    jsonschema.validate(v, SCHEMAS["verify"])
    assert v["agree"] is True and v["max_rel_diff"] <= 1e-6
    d = v["deputies"][0]
    assert d["passed"] == {"stored": True, "recomputed": True}
    f = d["figures"]
    tr = dep["truth"]
    for a in AXES:   # the per-axis box errors, in the residual and in the flight's block
        for name in (f"requirement_residual.max_box_error_km.{a}", f"max_box_error_km.{a}"):
            assert f[name]["stored"] == tr["max_box_error_km"][a] and f[name]["rel_diff"] <= 1e-6
        assert f[f"box_error_envelope.{a}_km"]["rel_diff"] <= 1e-6
        assert f[f"requirement_residual.tolerance_km.{a}"]["recomputed"] == dep["tolerance_km"][a]
    for name in ("requirement_residual.min_rn_separation_km", "min_rn_separation_km", "min_separation_km",
                 "requirement_residual.box_max_error_km", "reference_lvlh.r_km", "final_lvlh", "integration_error_km"):
        assert f[name]["rel_diff"] <= 1e-6, name
    assert f["min_rn_separation_km"]["stored"] == tr["min_rn_separation_km"] >= D_RN
    # the nominal curve's samples (459 x 3 numbers) are written as their size and norm
    assert f["reference_lvlh.r_km"]["stored"]["n"] == 3 * len(dep["reference_lvlh"]["t_s"])
    capsys.readouterr()


def test_tampered_box_error_exits_1(helix_day, tmp_path, capsys):
    _, doc = helix_day
    good = _with_bound(doc)
    for where in ("truth", "residual"):
        bad = copy.deepcopy(good)
        tr = bad["deputies"][0]["truth"]
        blk = tr if where == "truth" else tr["requirement_residual"]
        blk["max_box_error_km"]["radial"] *= 1 + 1e-5
        assert main(["verify", _write(bad, tmp_path / f"{where}.json")]) == 1
        cap = capsys.readouterr()
        assert "DIFFERS" in cap.out and "formopt: failed:" in cap.err and "Traceback" not in cap.err
    # a change of the reference's stored rate flies against another curve: every box figure moves
    bad = copy.deepcopy(good)
    bad["deputies"][0]["reference_lvlh"]["rate_rad_s"] *= 1 + 1e-6
    r = verify_result(bad)
    assert not r.agree
    fig = {x.name: x for x in r.deputies[0].figures}
    assert fig["reference_lvlh.r_km"].rel_diff > 1e-6 and fig["max_box_error_km.along_track"].rel_diff > 1e-6
    # below the tolerance it still agrees
    ok = copy.deepcopy(good)
    ok["deputies"][0]["truth"]["max_box_error_km"]["radial"] *= 1 + 1e-8
    assert main(["verify", _write(ok, tmp_path / "small.json"), "-q"]) == 0


def test_safety_bound_is_judged_and_must_be_stored(helix_day, tmp_path, capsys):
    _, doc = helix_day
    good = _with_bound(doc)
    # without the bound the verdict cannot be judged: exit 2 naming the field
    bare = copy.deepcopy(good)
    bare["requirement"].pop("min_rn_separation_km", None)
    bare.pop("design", None)
    assert main(["verify", _write(bare, tmp_path / "bare.json"), "-q"]) == 2
    err = capsys.readouterr().err
    assert "requirement.min_rn_separation_km: missing" in err and err.count("\n") == 1
    # the bound is what the verdict is judged against: one above the flown distance fails now
    flown = good["deputies"][0]["truth"]["min_rn_separation_km"]
    hi = copy.deepcopy(good)
    hi["requirement"]["min_rn_separation_km"] = flown + 0.01
    r = verify_result(hi)
    assert r.deputies[0].passed_stored is True and r.deputies[0].passed_recomputed is False and not r.agree
    # design.safety is read as well
    alt = copy.deepcopy(bare)
    alt["design"] = {"safety": {"min_rn_separation_km": D_RN}}
    assert verify_result(alt).agree


def test_trajectory_is_the_flight_the_truth_check_judged(helix_day):
    res, doc = helix_day
    from formopt.design.references import reference_curve_from_document
    from formopt.refly import chief_from_document

    dep = doc["deputies"][0]
    tr = res.trajectory()
    H_s = doc["horizon_orbits"] * doc["chief"]["period_s"]
    assert tr.t_s[0] == 0.0 and tr.t_s[-1] >= H_s
    chief, _ = chief_from_document(doc)
    curve = reference_curve_from_document(dep, chief)
    sel = tr.t_s <= H_s * (1 + 1e-12)
    dev = np.max(np.abs(tr.r_km[sel] - curve(tr.t_s[sel])), axis=0)
    for k, a in enumerate(AXES):
        assert dev[k] == pytest.approx(dep["truth"]["max_box_error_km"][a], rel=1e-6)


def test_long_flight_span():
    assert flight_span(1366.3, 100, True) == (1366.3, 100)    # 90 days of the helix' LEO
    with pytest.raises(ConfigError, match="^orbits: expected a number in"):
        flight_span(1366.3, 100, False)                        # a propagation keeps MAX_ORBITS
    with pytest.raises(ConfigError, match="^orbits: expected"):
        flight_span(2500.0, 100, True)
    with pytest.raises(ConfigError, match="MAX_SAMPLES_TOTAL"):
        flight_span(1900.0, 2000, True)
    assert flight_span(MAX_ORBITS, 100, False) == (MAX_ORBITS, 100)


def test_coasting_reference_with_a_size_fraction_box(tmp_path):
    """A target 5 m along-track from the deputy, coasting in truth, kept in a box of 2 % of the
    deputy's size (14.5 m per axis)."""
    tgt = {"r_km": [0.0, -0.605, 0.4], "v_kms": [HELIX_VX, 0.0, 0.0]}
    raw = _helix(0.5, requirement={"type": "box", "reference": "target", "size_fraction": 0.02, "samples_per_orbit": 20},
                 target={"lvlh": tgt})
    raw["design"].pop("safety")
    _, doc = _solve(raw)
    dep = doc["deputies"][0]
    assert doc["requirement"]["tolerance_km"] == [0.0, 0.0, 0.0]     # per deputy: in deputies[].tolerance_km
    assert dep["reference_lvlh"]["kind"] == "target"
    assert dep["analytical"]["reference_lvlh"] == tgt["r_km"] + tgt["v_kms"]
    tol = dep["tolerance_km"]
    assert tol["radial"] == tol["along_track"] == tol["cross_track"] > 0.01
    tr = dep["truth"]
    assert tr["passed"] is True and tr["max_box_error_km"]["along_track"] > 0.004   # the 5 m offset, flown
    r = verify_result(_write(doc, tmp_path / "r.json"))
    assert r.agree and r.max_rel_diff <= 1e-6
    names = {f.name for f in r.deputies[0].figures}
    assert "reference_lvlh.r_km" not in names and "max_box_error_km.radial" in names
    # judged against the header's [0, 0, 0] instead, the verdict would flip: the per-deputy tolerance is used
    bad = copy.deepcopy(doc)
    del bad["deputies"][0]["tolerance_km"]
    assert verify_result(bad).deputies[0].passed_recomputed is False
