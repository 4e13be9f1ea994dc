"""A sweep's solve case solves once unless the sweep asks for the warm/cold comparison."""
from __future__ import annotations

from pathlib import Path

import pytest

from formopt.problem import load_problem
from formopt.sweep.spec import SweepError, _check_options
from formopt.sweep.worker import case_options
from formopt.tasks import run_task

ROOT = Path(__file__).resolve().parent.parent


def test_case_options_default_to_one_solve():
    assert case_options("solve", {}) == {"compare_warm_start": False, "workers": 1}
    assert case_options("solve", {"compare_warm_start": True}) == {"compare_warm_start": True, "workers": 1}
    assert case_options("propagate", {"orbits": 2}) == {"orbits": 2}


def test_sweep_checks_the_option():
    _check_options("solve", {"compare_warm_start": True})
    with pytest.raises(SweepError, match="options.compare_warm_start: expected true or false"):
        _check_options("solve", {"compare_warm_start": "yes"})


def test_one_solve_per_deputy_same_optimum():
    prob = load_problem(ROOT / "problems/ginn_example1_shooting.yaml")
    both = run_task(prob, "solve", {})
    once = run_task(prob, "solve", case_options("solve", {}))
    assert [c["iterations_from_given_state"] > 0 for c in both["warm_start_comparison"]] == [True] * len(prob.deputies)
    assert "warm_start_comparison" not in once  # the cold-start solve was not made
    assert once["total_dv_mps"] == pytest.approx(both["total_dv_mps"], rel=1e-12)


def test_expand_auto_follows_many_solves():
    from formopt.nlp import ipopt

    cfg = ipopt.load_solver_config("solver_ipopt")
    assert cfg.expand == "auto" and ipopt.load_solver_config("solver_ipopt_expanded").expand is True
    try:
        assert ipopt.resolve_expand("auto") is False
        ipopt.expect_many_solves(True)
        assert ipopt.resolve_expand("auto") is True and ipopt.resolve_expand(False) is False
    finally:
        ipopt.expect_many_solves(False)
    cfg.ipopt["max_iter"] = 1  # a copy: the cached config is untouched
    assert ipopt.load_solver_config("solver_ipopt").ipopt["max_iter"] == 500


def test_large_sweeps_mark_their_payloads():
    from formopt.sweep.runner import submission_units
    from formopt.sweep.spec import load_sweep

    spec = load_sweep(ROOT / "problems/sweeps/leo_shooting_trade.yaml")
    cases = spec.cases()[:3]
    assert all(u["many_solves"] for u in submission_units(spec, cases, None, many_solves=True))
    assert not any(u["many_solves"] for u in submission_units(spec, cases, None))


def test_neighbour_option_checked_and_kept_from_the_task():
    _check_options("solve", {"warm_start_from_neighbours": False})
    with pytest.raises(SweepError, match="options.warm_start_from_neighbours: expected true or false"):
        _check_options("solve", {"warm_start_from_neighbours": 1})
    assert case_options("solve", {"warm_start_from_neighbours": True}) == {"compare_warm_start": False, "workers": 1}


def test_neighbour_warm_start_same_optimum_fewer_iterations():
    """Two neighbouring grid cases (formation size 1.0 -> 1.1 km, SSO truth shooting): started
    from the first case's optimum (its residual over the ss state, scaled by the size ratio) the
    second converges in fewer Ipopt iterations to the same optimum (solver tolerance)."""
    from formopt.design import shooting as design_shooting
    from formopt.problem import problem_from_mapping
    from formopt.sweep.runner import neighbour_warm_start
    from formopt.sweep.spec import sweep_from_mapping

    import yaml

    base = yaml.safe_load((ROOT / "problems/sso_leo_shooting.yaml").read_text())

    def case(rho):
        raw = dict(base)
        raw["deputies"] = [{"name": "pco", "projected_circular": {"rho_km": rho, "alpha_deg": 0.0}}]
        raw["design"] = dict(raw["design"], warm_start="ss", verify_orbits=2)
        return problem_from_mapping(raw)

    opts = case_options("solve", {})
    try:
        design_shooting.warm_from_neighbours(True)
        run_task(case(1.0), "solve", opts)
        near = run_task(case(1.1), "solve", opts)
    finally:
        design_shooting.warm_from_neighbours(False)
    cold = run_task(case(1.1), "solve", opts)
    assert near["warm_start_used"] == ["ss+neighbour"] and cold["warm_start_used"] == ["ss"]
    assert near["solver"]["iterations"] < cold["solver"]["iterations"]
    assert near["total_dv_mps"] == pytest.approx(cold["total_dv_mps"], rel=1e-6)
    drift = [d["truth"]["along_track_drift_m_per_orbit"] for d in (near["deputies"][0], cold["deputies"][0])]
    assert abs(drift[0] - drift[1]) < 1e-4
    grid = sweep_from_mapping({"name": "nb", "base": str(ROOT / "problems/sso_leo_shooting.yaml"), "task": "solve",
                               "grid": {"deputies[0].lvlh.r_km[0]": [0.5, 0.6]}})
    assert neighbour_warm_start(grid)
    assert not neighbour_warm_start(sweep_from_mapping({"name": "nb", "base": str(ROOT / "problems/sso_leo_shooting.yaml"),
                                                         "task": "solve", "options": {"warm_start_from_neighbours": False},
                                                         "grid": {"deputies[0].lvlh.r_km[0]": [0.5, 0.6]}}))


def test_chunks_keep_grid_order_and_unpack():
    from formopt.sweep.runner import _unpack, chunked

    units = [{"index": i, "key": f"k{i}"} for i in range(10)]
    assert chunked(units, 0) == units and chunked(units, 10) == units   # no grouping asked / needed
    ch = chunked(units, 3)
    assert [[p["index"] for p in c["chunk"]] for c in ch] == [[0, 1, 2, 3], [4, 5, 6, 7], [8, 9]]
    recs = {"index": 0, "key": ch[0]["key"], "chunk": [{"index": i, "status": "ok"} for i in range(4)]}
    assert [(p["index"], r["index"]) for p, r in _unpack(ch[0], recs)] == [(i, i) for i in range(4)]
    lost = _unpack(ch[1], {"index": 4, "key": ch[1]["key"], "status": "error", "error": "KilledWorker"})
    assert [(p["key"], r["key"], r["status"]) for p, r in lost] == [(f"k{i}", f"k{i}", "error") for i in range(4, 8)]


def test_chunked_sweep_same_cases_as_one_per_task(tmp_path, monkeypatch):
    """A solve sweep submitted in chunks (as on Dask) writes the same numbers as one case per task."""
    import csv

    from formopt.executors import LocalPool
    from formopt.sweep import run_sweep
    from formopt.sweep.spec import load_sweep

    spec = load_sweep(ROOT / "problems/sweeps/leo_shooting_trade.yaml")
    spec.grid = [(k, v[:2]) for k, v in spec.grid]
    run_sweep(spec, tmp_path / "single", workers=1, quiet=True, plots=False)
    monkeypatch.setattr(LocalPool, "chunk_target", 2, raising=False)
    run_sweep(spec, tmp_path / "chunks",
              workers=1, quiet=True, plots=False)
    rows = [list(csv.DictReader((tmp_path / d / "cases.csv").open())) for d in ("single", "chunks")]
    assert len(rows[0]) == len(rows[1]) == 4 and all(r["status"] == "ok" for r in rows[1])
    for a, b in zip(*rows):
        assert a["key"] == b["key"] and float(a["dv_mps"]) == float(b["dv_mps"])
