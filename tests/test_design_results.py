"""Typed design results: ``solve_problem(...).to_dict()`` is the result.json document the
pre-package design.py wrote (tests/data/design_documents/*.json, written by commit 4ed67be's
formopt.design.solve_problem on the shipped problems): the same keys everywhere and the same
numbers, timing fields aside. The CLI and formopt.tasks return that same document.

Truth blocks (``truth``, ``min_separation_truth_km``) are the propagation layer's numbers: since
394e8e5 impulsive designs are flown with the fast truth propagator (formopt.flight, error
estimate ~1e-9 km) instead of cvodes, which moved them by at most 4e-5 relative or 6e-7 m/orbit
(measured on these five problems) and names another ``propagation_method`` /
``integration_error_km``. There the numbers are compared to rtol 1e-4 / atol 1e-6 (km, m/orbit,
m/s) and the propagator's name and estimate are not compared; everything the design computes
(the NLP optimum, impulses, dv, iterations, lower bounds, the keys) to rtol 1e-9 / atol 1e-10.

keeping_box_hcw.json was written again on 2026-12-18 (after 0ead35f): the box rows of
ImpulsiveNLP are now scaled by the tolerance, where Ipopt's bound relaxation (1e-8 of
max(1, |bound|)) had let the old optimum sit 3e-5 of the tolerance outside the box; the optimum
moved +1.4e-6 relative (0.0268173897 -> 0.0268174262 m/s, notes/long_keeping.md), the two
smoothing stages take 21 + 20 iterations (were 14 + 13) and the single-impulse alternative,
infeasible either way, now stops at Maximum_Iterations_Exceeded."""
import json
import math
from pathlib import Path

import pytest

from formopt.design import DesignResult, solve_problem
from formopt.io import to_json
from formopt.problem import load_problem

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data" / "design_documents"
TIMING = {"wall_s", "wall_s_total", "build_s", "wall_s_from_given_state", "wall_s_from_warm_start", "t_wall_s"}
PROPAGATOR = {"propagation_method", "integration_error_km"}
TRUTH_KEYS = {"truth", "min_separation_truth_km"}
# added to the truth blocks of flights by issue 12 (formopt.design.truth: the separations flown,
# the box errors per axis): in the new document only
FLOWN_KEYS = {"min_rn_separation_km", "min_separation_km", "max_box_error_km", "box_error_envelope"}


def diff(a, b, path="", rtol=1e-9, atol=1e-10, truth_tol=(1e-4, 1e-6), in_truth=False) -> list:
    """Where two JSON documents differ (keys, types, numbers beyond rtol, or atol for the numerical
    zeros), timing fields skipped; below a truth key the truth tolerances, propagator not compared."""
    out = []
    r, t = (truth_tol if in_truth else (rtol, atol))
    if isinstance(a, dict) and isinstance(b, dict):
        extra = set(a) - set(b)
        if set(a) != set(b) and not (in_truth and extra <= FLOWN_KEYS and set(b) <= set(a)):
            out.append(f"{path}: keys {sorted(set(a) ^ set(b))}")
        for k in set(a) & set(b):
            if k in TIMING or (in_truth and k in PROPAGATOR):
                continue
            out += diff(a[k], b[k], f"{path}.{k}", rtol, atol, truth_tol, in_truth or k in TRUTH_KEYS)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: length {len(a)} vs {len(b)}")
        for i, (x, y) in enumerate(zip(a, b)):
            out += diff(x, y, f"{path}[{i}]", rtol, atol, truth_tol, in_truth)
    elif isinstance(a, bool) or isinstance(b, bool) or not isinstance(a, (int, float)) or not isinstance(b, (int, float)):
        if a != b:
            out.append(f"{path}: {a!r} vs {b!r}")
    elif not math.isclose(a, b, rel_tol=r, abs_tol=t):
        out.append(f"{path}: {a!r} vs {b!r}")
    return out


def test_diff_can_fail():
    old = {"a": 1.0, "b": [1, {"c": "x"}], "wall_s": 1.0}
    assert diff(old, {"a": 1.0, "b": [1, {"c": "x"}], "wall_s": 9.0}) == []
    assert diff(old, {"a": 1.0 + 1e-6, "b": [1, {"c": "x"}], "wall_s": 1.0}) == [".a: 1.0 vs 1.000001"]
    assert diff({"r": 4e-8}, {"r": 4.0001e-8}) == [] and diff({"r": 4e-8}, {"r": 5e-8}) != []
    tr = {"truth": {"d": 1.0, "propagation_method": "cvodes"}}
    assert diff(tr, {"truth": {"d": 1.00001, "propagation_method": "sc10"}}) == []
    assert diff(tr, {"truth": {"d": 1.001, "propagation_method": "sc10"}}) == [".truth.d: 1.0 vs 1.001"]
    assert diff({"x": {"d": 1.0}}, {"x": {"d": 1.00001}}) == [".x.d: 1.0 vs 1.00001"]
    assert diff(old, {"a": 1.0, "b": [1, {"c": "y"}]}) == [": keys ['wall_s']", ".b[1].c: 'x' vs 'y'"]


CASES = [pytest.param("hcw_reconfig_1to2km"), pytest.param("keeping_box_hcw"),
         pytest.param("hcw_joint_swap", marks=pytest.mark.slow), pytest.param("book_example4_2_nlp", marks=pytest.mark.slow),
         pytest.param("ginn_example1_shooting", marks=pytest.mark.slow)]


# design fields whose default changed since the documents were written: the document's value is
# pinned (truth's default warm start became j2_drift_free on 2026-12-18, notes/warm_start.md;
# the stored document was solved from sengupta, its default then)
PINNED = {"ginn_example1_shooting": {"warm_start": "sengupta"}}


@pytest.mark.parametrize("name", CASES)
def test_document_equals_the_pre_package_one(name):
    import yaml

    from formopt.problem import problem_from_mapping

    path = ROOT / "problems" / f"{name}.yaml"
    raw = yaml.safe_load(path.read_text())
    raw["design"].update(PINNED.get(name, {}))
    res = solve_problem(problem_from_mapping(raw, path))
    assert isinstance(res, DesignResult)
    doc = json.loads(to_json(res.to_dict()))
    old = json.loads((DATA / f"{name}.json").read_text())
    assert diff(doc, old) == []
    # it reads like the document (tests and scripts that index the result keep working)
    assert res["deputies"][0]["truth"]["passed"] == old["deputies"][0]["truth"]["passed"]
    assert set(res) == set(old) and res["status"] == old["status"] == "ok"


def _hcw_shooting():
    """sso_leo_shooting solved in hcw over one orbit (fast); in J2 truth its design drifts, so the
    truth check fails: what verify=False must not report."""
    import yaml

    from formopt.problem import problem_from_mapping

    raw = yaml.safe_load((ROOT / "problems" / "sso_leo_shooting.yaml").read_text())
    raw["design"].update(model="hcw", horizon_orbits=1)
    return problem_from_mapping(raw)


def test_compare_warm_start_and_verify_options():
    p = _hcw_shooting()
    full = solve_problem(p).to_dict()
    assert full["status"] == "failed" and any("truth check failed" in f for f in full["failures"])
    assert len(full["warm_start_comparison"]) == len(p.deputies)       # the design says compare (default true)
    fast = solve_problem(p, compare_warm_start=False, verify=False).to_dict()
    assert "warm_start_comparison" not in fast
    assert fast["status"] == "ok" and fast["failures"] == []
    tr = fast["deputies"][0]["truth"]
    assert tr["verified"] is False and tr["passed"] is None
    assert fast["deputies"][0]["analytical"]["truth"]["verified"] is False
    # the same optimum either way: only the truth flight and the second solve are skipped
    assert fast["deputies"][0]["designed_lvlh"] == full["deputies"][0]["designed_lvlh"]
    assert fast["solver"]["iterations"] == full["solver"]["iterations"]


def test_tasks_and_cli_return_the_same_document(tmp_path, capsys):
    from formopt.cli import main
    from formopt.tasks import run_task

    path = ROOT / "problems" / "hcw_reconfig_1to2km.yaml"
    doc = json.loads(to_json(run_task(load_problem(path), "solve")))
    assert main(["solve", str(path), "--out", str(tmp_path / "o"), "--no-plots", "-q"]) == 0
    cli_doc = json.loads((tmp_path / "o" / "result.json").read_text())
    assert diff(cli_doc, doc) == []
    assert diff(doc, json.loads((DATA / "hcw_reconfig_1to2km.json").read_text())) == []
    # the truth block names the propagator the flight used (formopt.nlp.keeping.fly decides it)
    import numpy as np

    from formopt.nlp.keeping import fly

    p, d = load_problem(path), doc["deputies"][0]
    fl = fly("truth", p.chief, d["initial_lvlh"], [(i["t_s"], 1e-3 * np.array(i["dv_mps"])) for i in d["impulses"]],
             doc["horizon_orbits"] * p.chief.period, tail_orbits=2, rate=p.frame_rate)
    assert d["truth"]["propagation_method"] == fl.propagation_method
    assert (d["truth"]["integration_error_km"] is None) == (fl.integration_error_km is None)
    with pytest.raises(Exception, match="options.verify: expected true or false"):
        run_task(load_problem(path), "solve", {"verify": "no"})


def test_list_bodies(capsys):
    from formopt.cli import main
    from formopt.constants import body_catalogue

    assert main(["list", "--bodies"]) == 0
    out = capsys.readouterr().out.splitlines()
    cat = body_catalogue()
    assert len(out) == 1 + len(cat) and "earth_jgm2" in cat
    row = next(r for r in out if r.startswith("earth_jgm2 "))
    assert float(row.split()[1]) == cat["earth_jgm2"].mu == 398600.4418


def test_validate_a_sweep_file_as_a_sweep(tmp_path, capsys):
    from formopt.cli import main

    good = ROOT / "problems" / "sweeps" / "leo_shooting_trade.yaml"
    assert main(["validate", str(good)]) == 0
    assert "ok (sweep" in capsys.readouterr().out
    bad = tmp_path / "bad_sweep.yaml"
    bad.write_text(f"name: bad\nbase: {ROOT / 'problems' / 'ginn_example1.yaml'}\ntask: propagate\n"
                   "grid: {chief.elements.q_km: [1.0, 2.0]}\n")
    assert main(["validate", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "chief.elements.q_km" in err[0], err
