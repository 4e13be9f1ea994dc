"""Sweeps: case expansion, executors (local pool, Dask LocalCluster), nothing lost (worker death,
interrupt and resume), bad sweep files, and the shape of Sengupta Fig. 8."""
from __future__ import annotations

import copy
import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from formopt.cli import main
from formopt.sweep import SweepError, load_sweep, run_sweep, sweep_from_mapping
from formopt.sweep.runner import TIMING_COLUMNS
from formopt.sweep.spec import get_path, parse_path, set_path
from formopt.sweep.worker import FAULT_ENV

ROOT = Path(__file__).resolve().parent.parent

# a cheap case: Sengupta's TH geometry on a two-body chief, linear TH correction, 1 orbit in truth
BASE = {
    "name": "sweep_base",
    "body": "earth_twobody",
    "chief": {"elements": {"rp_km": 7100.0, "e": 0.1, "i_deg": 45.0, "f_deg": 0.0}},
    "deputies": [{"name": "d", "th_geometry": {"rho0_km": 1.0, "rho1": 0.5, "rho2": 0.1, "rho3": 1.2, "alpha_deg": 0.0, "beta_deg": 0.0}}],
}
SMALL = {
    "name": "small",
    "problem": BASE,
    "grid": {"chief.elements.e": [0.1, 0.3, 0.5], "deputies[0].th_geometry.rho0_km": [1.0, 2.0]},
    "monte_carlo": {"n": 2, "seed": 7, "perturb": {"deputies[0].th_geometry.rho1": {"uniform": [-0.05, 0.05]}}},
    "task": "correct",
    "options": {"method": "sengupta", "verify_orbits": 1, "verify_models": ["truth"]},
    "metrics": {"drift_pct": "deputies[0].verify.truth.drift_index_th_nominal_pct", "dv_mps": "deputies[0].dv_norm_mps"},
}


def write_sweep(tmp_path: Path, d: dict, name="sweep.yaml") -> Path:
    p = tmp_path / name
    p.write_text(yaml.safe_dump(d, sort_keys=False))
    return p


def rows_of(path: Path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def strip_timing(rows):
    return [{k: v for k, v in r.items() if k not in TIMING_COLUMNS} for r in rows]


# --------------------------------------------------------------------------- spec
def test_paths():
    assert parse_path("deputies[0].lvlh.v_kms[1]") == ["deputies", 0, "lvlh", "v_kms", 1]
    d = {"deputies": [{"lvlh": {"v_kms": [1.0, 2.0, 3.0]}}]}
    set_path(d, "deputies[0].lvlh.v_kms[1]", 5.0)
    assert get_path(d, "deputies[0].lvlh.v_kms[1]") == 5.0
    with pytest.raises(SweepError, match="deputies"):
        set_path(d, "deputies[3].lvlh", 1.0)
    with pytest.raises(KeyError, match="no field 'x'"):
        get_path(d, "deputies[0].x")


def test_cases_grid_order_and_monte_carlo_determinism():
    spec = sweep_from_mapping(copy.deepcopy(SMALL))
    cases = spec.cases()
    assert spec.n_cases == len(cases) == 12
    # grid product outer (last axis fastest), draws inner
    assert [c.inputs["chief.elements.e"] for c in cases[:4]] == [0.1, 0.1, 0.1, 0.1]
    assert [c.inputs["deputies[0].th_geometry.rho0_km"] for c in cases[:4]] == [1.0, 1.0, 2.0, 2.0]
    assert [c.inputs["draw"] for c in cases[:4]] == [0, 1, 0, 1]
    # draw j has the same perturbation at every grid point (rng seeded by [seed, j])
    r = {(c.inputs["draw"]): c.inputs["deputies[0].th_geometry.rho1"] for c in cases}
    for c in cases:
        assert c.inputs["deputies[0].th_geometry.rho1"] == r[c.inputs["draw"]]
    u = np.random.default_rng([7, 1]).uniform(-0.05, 0.05)
    assert r[1] == pytest.approx(0.5 + u, abs=1e-15)
    # keys: unique, stable between two loads
    assert len({c.key for c in cases}) == 12
    assert [c.key for c in sweep_from_mapping(copy.deepcopy(SMALL)).cases()] == [c.key for c in cases]
    # rp_km in the base: a = rp / (1 - e) in every case
    from formopt.problem import problem_from_mapping

    p = problem_from_mapping(cases[-1].problem)
    assert p.chief.a == pytest.approx(7100.0 / (1 - 0.5))


@pytest.mark.parametrize("change,field", [
    ({"grid": {"chief.elements.q": [1]}}, None),                    # a new last field is allowed ...
    ({"grid": {"chief.orbit.e": [0.1]}}, "chief.orbit.e"),           # ... a missing parent is not
    ({"task": "fly"}, "task"),
    ({"colour": 1}, "colour"),
    ({"monte_carlo": {"n": 0, "perturb": {"chief.elements.e": {"normal": 0.1}}}}, "monte_carlo.n"),
    ({"monte_carlo": {"n": 3, "perturb": {"chief.elements.e": {"gauss": 0.1}}}}, "monte_carlo.perturb.chief.elements.e"),
    ({"monte_carlo": {"n": 3, "perturb": {"chief.elements.e": {"uniform": [0.2, 0.1]}}}}, "uniform"),
    ({"plots": [{"x": "chief.elements.i_deg", "y": "drift_pct"}]}, "plots[0].x"),
    ({"grid": {"chief.elements.e": []}}, "grid.chief.elements.e"),
    ({"grid": {"chief.elements..e": [0.1]}}, "chief.elements..e"),
])
def test_bad_sweep_files_name_the_field(change, field):
    d = copy.deepcopy(SMALL)
    d.update(change)
    if field is None:  # chief.elements.q is created, and the problem then rejects it per case
        spec = sweep_from_mapping(d)
        assert spec.n_cases == 2
        return
    with pytest.raises(SweepError) as exc:
        sweep_from_mapping(d)
    assert field in str(exc.value)
    assert "\n" not in str(exc.value)


def test_cli_bad_sweep_exit_2(tmp_path, capsys):
    p = tmp_path / "bad.yaml"
    p.write_text("name: x\nbase: nope.yaml\ntask: correct\ngrid: {chief.elements.e: [0.1]}\n")
    assert main(["sweep", str(p), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("formopt: error: base:") and len(err.splitlines()) == 1
    p.write_text("name: x\n  base: [\n")
    assert main(["sweep", str(p)]) == 2
    assert "malformed YAML" in capsys.readouterr().err
    good = write_sweep(tmp_path, SMALL, "good.yaml")
    assert main(["sweep", str(good), "--scheduler", "localhost:8786", "--out", str(tmp_path / "o")]) == 2
    assert "--scheduler: expected 'local' or an address" in capsys.readouterr().err
    assert main(["sweep", str(good), "--workers", "0", "--out", str(tmp_path / "o")]) == 2
    assert "--workers" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


# --------------------------------------------------------------------------- executors
@pytest.fixture(scope="module")
def local_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("local")
    spec = sweep_from_mapping(copy.deepcopy(SMALL))
    summary = run_sweep(spec, out, workers=2, quiet=True)
    return out, summary


def test_local_pool_runs_every_case(local_run):
    out, summary = local_run
    rows = rows_of(out / "cases.csv")
    assert [int(r["case"]) for r in rows] == list(range(12))
    assert all(r["status"] == "ok" and r["attempts"] == "1" for r in rows)
    assert summary["status"] == "ok" and summary["by_status"] == {"ok": 12}
    # the numbers are real: corrected ICs stay near the TH nominal (sub-percent), dv grows with rho0
    drift = np.array([float(r["drift_pct"]) for r in rows])
    assert np.all(drift > 0) and np.all(drift < 0.5)
    dv = {(r["chief.elements.e"], r["deputies[0].th_geometry.rho0_km"], r["draw"]): float(r["dv_mps"]) for r in rows}
    assert dv[("0.1", "2.0", "0")] > 3.5 * dv[("0.1", "1.0", "0")]   # second order in rho0: ~4x
    s = json.loads((out / "summary.json").read_text())
    assert s["metrics"]["drift_pct"]["n"] == 12 and s["figures"]
    for f in s["figures"]:
        assert (out / f).stat().st_size > 10000


def test_dask_local_cluster_gives_identical_cases(local_run, tmp_path):
    pytest.importorskip("dask.distributed")
    out, _ = local_run
    spec = sweep_from_mapping(copy.deepcopy(SMALL))
    summary = run_sweep(spec, tmp_path / "dask", workers=2, scheduler="local", quiet=True, plots=False)
    assert summary["this_run"]["executor"].startswith("Dask LocalCluster")
    a = strip_timing(rows_of(out / "cases.csv"))
    b = strip_timing(rows_of(tmp_path / "dask" / "cases.csv"))
    assert a == b


def test_same_result_with_one_worker(local_run, tmp_path):
    out, _ = local_run
    run_sweep(sweep_from_mapping(copy.deepcopy(SMALL)), tmp_path / "one", workers=1, quiet=True, plots=False)
    assert strip_timing(rows_of(out / "cases.csv")) == strip_timing(rows_of(tmp_path / "one" / "cases.csv"))


# --------------------------------------------------------------------------- nothing lost
def test_worker_death_is_retried_once(local_run, tmp_path, monkeypatch):
    out, _ = local_run
    monkeypatch.setenv(FAULT_ENV, "exit:5")  # case 5's first attempt kills its worker process
    summary = run_sweep(sweep_from_mapping(copy.deepcopy(SMALL)), tmp_path / "k", workers=2, quiet=True, plots=False)
    rows = rows_of(tmp_path / "k" / "cases.csv")
    assert sorted(int(r["case"]) for r in rows) == list(range(12))           # every case exactly once
    r5 = rows[5]
    assert r5["status"] == "ok" and r5["attempts"] == "2" and "worker died (exit code 17)" in r5["retried_after"]
    assert all(r["attempts"] == "1" for r in rows if r["case"] != "5")
    assert summary["status"] == "ok"
    # the retried case computed the same numbers
    assert strip_timing(rows_of(out / "cases.csv"))[5]["drift_pct"] == r5["drift_pct"]


def _cli(args, **kw):
    env = dict(os.environ)
    env.pop(FAULT_ENV, None)
    # SIGINT back to its default in the child: a test run started as a background job of a
    # non-interactive shell inherits SIGINT ignored, and Python then never raises KeyboardInterrupt
    return subprocess.Popen([sys.executable, "-m", "formopt.cli", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=env, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL), **kw)


def _wait_rows(path: Path, n: int, timeout: float = 120.0) -> None:
    t0 = time.time()
    while time.time() - t0 < timeout:
        if path.exists() and len(path.read_text().splitlines()) - 1 >= n:
            return
        time.sleep(0.05)
    raise AssertionError(f"{path}: fewer than {n} rows after {timeout} s")


def _slow_sweep(tmp_path):
    d = copy.deepcopy(SMALL)
    d["options"] = dict(d["options"], verify_orbits=20)   # ~0.4 s per case: time to interrupt (4 orbits took 0.08 s
    # once verification ran on the fast truth propagator)
    return write_sweep(tmp_path, d)


def test_killed_worker_process_mid_sweep(tmp_path):
    """SIGKILL a real worker process while the CLI sweep runs: every case ends once, ok."""
    sweep = _slow_sweep(tmp_path)
    out = tmp_path / "out"
    proc = _cli(["sweep", str(sweep), "--out", str(out), "--workers", "2", "--no-plots"])
    _wait_rows(out / "cases.csv", 2)
    kids = subprocess.run(["pgrep", "-P", str(proc.pid)], capture_output=True, text=True).stdout.split()
    workers = [int(k) for k in kids if "spawn_main" in Path(f"/proc/{k}/cmdline").read_text(errors="ignore")]
    assert workers, kids
    os.kill(workers[0], signal.SIGKILL)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    rows = rows_of(out / "cases.csv")
    assert sorted(int(r["case"]) for r in rows) == list(range(12))
    assert all(r["status"] == "ok" for r in rows)
    assert sum("killed by signal 9" in r["retried_after"] for r in rows) <= 1


def test_interrupt_and_resume(tmp_path):
    sweep = _slow_sweep(tmp_path)
    out = tmp_path / "out"
    proc = _cli(["sweep", str(sweep), "--out", str(out), "--workers", "2", "--no-plots"])
    _wait_rows(out / "cases.csv", 2)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "resume" in err
    first = rows_of(out / "cases.csv")
    assert 2 <= len(first) < 12
    assert all(len(r) == len(first[0]) and r["status"] == "ok" for r in first)   # whole rows only
    assert json.loads((out / "summary.json").read_text())["status"] == "interrupted"
    # resume: finished cases are skipped (their rows are kept as they were), the rest run
    proc = _cli(["sweep", str(sweep), "--out", str(out), "--workers", "2", "--no-plots"])
    so, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    assert f"{len(first)} already done, {12 - len(first)} to run" in so
    rows = rows_of(out / "cases.csv")
    assert sorted(int(r["case"]) for r in rows) == list(range(12))
    again = {r["key"]: r for r in rows}
    for r in first:
        assert again[r["key"]] == r   # same wall_s and worker: not re-run
    # a third run has nothing to do
    proc = _cli(["sweep", str(sweep), "--out", str(out), "--no-plots"])
    so, _ = proc.communicate(timeout=120)
    assert proc.returncode == 0 and "12 already done, 0 to run" in so


def test_torn_last_line_is_cut_on_resume(local_run, tmp_path):
    out, _ = local_run
    import shutil

    d = tmp_path / "torn"
    shutil.copytree(out, d)
    text = (d / "cases.csv").read_text().splitlines(keepends=True)
    (d / "cases.csv").write_text("".join(text[:-3]) + text[-3][: len(text[-3]) // 2])  # header, 9 rows, half a row
    s = run_sweep(sweep_from_mapping(copy.deepcopy(SMALL)), d, workers=1, quiet=True, plots=False)
    assert s["this_run"]["cases_run"] == 3 and s["status"] == "ok"
    assert strip_timing(rows_of(d / "cases.csv")) == strip_timing(rows_of(out / "cases.csv"))


def test_invalid_and_failing_cases_are_recorded(tmp_path, capsys):
    d = copy.deepcopy(SMALL)
    del d["monte_carlo"]
    d["set"] = {"chief.elements": {"a_km": 7200.0, "e": 0.1, "i_deg": 45.0, "f_deg": 0.0}}
    d["grid"] = {"chief.elements.e": [0.05, 0.2]}               # e = 0.2: perigee 5760 km, below the surface
    d["metrics"] = {"dv_mps": "deputies[0].dv_norm_mps", "typo": "deputies[0].verify.truht.drift_index_pct"}
    p = write_sweep(tmp_path, d)
    assert main(["sweep", str(p), "--out", str(tmp_path / "o"), "--workers", "1", "-q"]) == 1
    rows = rows_of(tmp_path / "o" / "cases.csv")
    assert [r["status"] for r in rows] == ["error", "invalid"]
    assert "no field 'truht'" in rows[0]["error"] and rows[0]["dv_mps"] != ""
    assert "below the body surface" in rows[1]["error"] and rows[1]["attempts"] == "2"
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert s["status"] == "some_failed" and s["by_status"] == {"error": 1, "invalid": 1}


# --------------------------------------------------------------------------- Sengupta Fig. 8
def _fig8(tmp_path, es=None, rhos=None):
    spec = load_sweep(ROOT / "problems" / "sweeps" / "sengupta_fig8.yaml")
    if es is not None:
        spec.grid = [("chief.elements.e", es), ("deputies[0].th_geometry.rho0_km", rhos)]
    run_sweep(spec, tmp_path, workers=2, quiet=True, plots=False)
    rows = rows_of(tmp_path / "cases.csv")
    return {(float(r["chief.elements.e"]), float(r["deputies[0].th_geometry.rho0_km"])): r for r in rows}


def _check_fig8(t):
    for (e, rho), r in t.items():
        assert r["status"] == "ok"
        corr, unc = float(r["drift_index_pct"]), float(r["drift_index_uncorrected_pct"])
        if rho <= 30 and e <= 0.6:
            assert corr < 1.0, (e, rho, corr)        # paper: under 1 % up to 30 km for moderate e
        assert corr < unc / 10                       # the correction removes most of the error
    es = sorted({e for e, _ in t})
    rhos = sorted({r for _, r in t})
    for rho in rhos:                                 # rising with e, markedly for e >= 0.8
        col = [float(t[(e, rho)]["drift_index_pct"]) for e in es]
        assert all(b > a for a, b in zip(col, col[1:]))
    for e in es:                                     # and with rho0 (second-order terms)
        row = [float(t[(e, rho)]["drift_index_pct"]) for rho in rhos]
        assert all(b > a for a, b in zip(row, row[1:]))


def test_sengupta_fig8_shape_subset(tmp_path):
    t = _fig8(tmp_path, [0.2, 0.6, 0.9], [10.0, 30.0])
    _check_fig8(t)
    # measured (notes/performance_and_sweeps.md): 0.307 % (e 0.2), 0.510 % (e 0.6), 1.49 % (e 0.9) at 30 km
    assert float(t[(0.9, 30.0)]["drift_index_pct"]) > 1.0
    assert float(t[(0.9, 30.0)]["drift_index_pct"]) > 2.5 * float(t[(0.2, 30.0)]["drift_index_pct"])


@pytest.mark.slow
def test_sengupta_fig8_full(tmp_path):
    t = _fig8(tmp_path)
    assert len(t) == 54
    _check_fig8(t)
    assert float(t[(0.8, 30.0)]["drift_index_pct"]) < 1.0 < float(t[(0.9, 30.0)]["drift_index_pct"])


def test_shipped_monte_carlo_sweep(tmp_path):
    """Book Ex. 4.2 Monte Carlo: every draw gets its optimal single impulse (energy matched after
    it), the numbers equal a direct library call on the same case, and the draws are the seeded ones."""
    from formopt.problem import problem_from_mapping
    from formopt.tasks import run_correct

    spec = load_sweep(ROOT / "problems" / "sweeps" / "book_example4_2_mc.yaml")
    spec.monte_carlo.n = 24
    s = run_sweep(spec, tmp_path, workers=2, quiet=True)
    assert s["status"] == "ok" and s["cases"] == 24
    rows = rows_of(tmp_path / "cases.csv")
    assert all(abs(float(r["energy_mismatch_after"])) < 1e-12 for r in rows)
    case = spec.cases()[7]
    direct = run_correct(problem_from_mapping(case.problem), "energy", at_orbits=1.0)[0][0]
    assert float(rows[7]["dv"]) == pytest.approx(direct["dv_norm_mps"], rel=1e-12)   # 1e-3 normalized unit per "m/s"
    for j in (0, 13):   # draw j: rng([seed, j]) in the order of the perturb entries (x, y, z)
        rng = np.random.default_rng([42, j])
        dx, dy, dz = rng.normal(0.0, 0.001), rng.normal(0.0, 0.001), rng.normal(0.0, 0.01)
        assert float(rows[j]["deputies[0].lvlh.r_km[0]"]) == pytest.approx(-0.011266492712201 + dx, abs=1e-15)
        assert float(rows[j]["deputies[0].lvlh.r_km[1]"]) == pytest.approx(dy, abs=1e-15)
        assert float(rows[j]["deputies[0].lvlh.r_km[2]"]) == pytest.approx(0.1 + dz, abs=1e-15)
    assert set(s["figures"]) == {"dv.png", "dv_vs_r_km_0.png"}


def test_solve_sweep_builds_the_nlp_once_per_worker(tmp_path):
    """Truth shooting over chief inclination: one NLP build serves every case of the worker
    (the chief enters as parameters); each case warm-starts from its analytical (ss) correction
    and removes the drift that correction still has in truth."""
    spec = load_sweep(ROOT / "problems" / "sweeps" / "leo_shooting_trade.yaml")
    spec.grid = [("chief.elements.i_deg", [45.0, 98.2]), ("deputies[0].projected_circular.rho_km", [1.0])]
    s = run_sweep(spec, tmp_path, workers=1, quiet=True, plots=False)
    rows = rows_of(tmp_path / "cases.csv")
    assert s["status"] == "ok" and [r["builds"] for r in rows] == ["1", "0"]
    for r in rows:
        assert abs(float(r["truth_drift_m_per_orbit"])) < 0.01 < abs(float(r["ss_drift_m_per_orbit"]))
    # the analytical correction's residual drift depends on inclination (J2), the optimized one not
    assert float(rows[0]["ss_drift_m_per_orbit"]) != pytest.approx(float(rows[1]["ss_drift_m_per_orbit"]), rel=0.05)


MC_PROP = {
    "name": "mc_prop",
    "base": str(ROOT / "problems" / "ginn_example1.yaml"),
    "set": {"deputies": [{"name": "d1", "lvlh": {"r_km": [0.0, 1.0, 0.0], "v_kms": [0.0, 0.0, 0.0]}}]},
    "monte_carlo": {"n": 30, "seed": 3, "perturb": {"deputies[0].lvlh.v_kms[0]": {"normal": 1e-5},
                                                    "deputies[0].lvlh.v_kms[1]": {"normal": 1e-5}}},
    "task": "propagate",
    "options": {"method": "fast", "orbits": 3, "samples": 40},
    "metrics": {"drift_m_per_orbit": "deputies[0].metrics.along_track_drift_m_per_orbit",
                "x_final_km": "deputies[0].metrics.final_lvlh[0]", "y_final_km": "deputies[0].metrics.final_lvlh[1]"},
}


def test_monte_carlo_propagation_is_batched_and_exact(tmp_path, monkeypatch):
    """method fast: the cases of one chief go to the vectorized batch propagator in chunks; the
    numbers equal one-by-one fast propagations exactly (same steps per deputy) and cvodes to < 1 mm."""
    from formopt.sweep import runner

    spec = sweep_from_mapping(copy.deepcopy(MC_PROP))
    units = runner.submission_units(spec, spec.cases(), None)
    assert len(units) == 1 and len(units[0]["batch"]) == 30
    monkeypatch.setattr(runner, "BATCH_SIZE", 8)
    assert [len(u["batch"]) for u in runner.submission_units(spec, spec.cases(), None)] == [8, 8, 8, 6]
    run_sweep(spec, tmp_path / "b", workers=2, quiet=True, plots=False)
    monkeypatch.setattr(runner, "BATCH_SIZE", 1)
    run_sweep(spec, tmp_path / "s", workers=2, quiet=True, plots=False)
    b, s = strip_timing(rows_of(tmp_path / "b" / "cases.csv")), strip_timing(rows_of(tmp_path / "s" / "cases.csv"))
    assert b == s and all(r["status"] == "ok" for r in b)
    d = copy.deepcopy(MC_PROP)
    d["options"] = dict(d["options"], method="integrate")
    run_sweep(sweep_from_mapping(d), tmp_path / "c", workers=2, quiet=True, plots=False)
    c = rows_of(tmp_path / "c" / "cases.csv")
    for rb, rc in zip(b, c):
        assert abs(float(rb["x_final_km"]) - float(rc["x_final_km"])) < 1e-6
        assert abs(float(rb["y_final_km"]) - float(rc["y_final_km"])) < 1e-6
    # real spread: the along-track drift follows the random velocity errors (tens of m/orbit)
    assert np.std([float(r["drift_m_per_orbit"]) for r in b]) > 10.0


@pytest.mark.parametrize("path", sorted((ROOT / "problems" / "sweeps").glob("*.yaml")), ids=lambda p: p.name)
def test_shipped_sweeps_load(path, capsys):
    spec = load_sweep(path)
    assert spec.n_cases >= 20 and spec.metrics and spec.plots and spec.description
    assert main(["list"]) == 0
    assert f"sweeps/{path.name}" in capsys.readouterr().out


def test_extending_a_grid_reuses_finished_cases(local_run, tmp_path):
    import shutil

    out, _ = local_run
    d = tmp_path / "ext"
    shutil.copytree(out, d)
    ext = copy.deepcopy(SMALL)
    ext["grid"] = {"chief.elements.e": [0.05, 0.1, 0.3, 0.5], "deputies[0].th_geometry.rho0_km": [1.0, 2.0]}
    spec = sweep_from_mapping(ext)
    s = run_sweep(spec, d, workers=1, quiet=True, plots=False)
    assert s["this_run"]["cases_run"] == 4 and s["this_run"]["skipped_finished"] == 12 and s["status"] == "ok"
    rows = rows_of(d / "cases.csv")
    assert [int(r["case"]) for r in rows] == list(range(16))
    for r, c in zip(rows, spec.cases()):     # renumbered: case k is the file's case k
        assert r["key"] == c.key and float(r["chief.elements.e"]) == c.inputs["chief.elements.e"]
    old = {r["key"]: r for r in rows_of(out / "cases.csv")}
    for r in rows[4:]:
        assert r["wall_s"] == old[r["key"]]["wall_s"]   # not re-run


def test_pool_replaces_workers_that_died_idle():
    from formopt.executors import LocalPool
    from formopt.sweep.runner import _payload
    from formopt.sweep.worker import CALL

    spec = sweep_from_mapping(copy.deepcopy(SMALL))
    pool = LocalPool(CALL, 2)
    try:
        for s in pool.slots:
            s["proc"].kill()
            s["proc"].join(5)
        for c in spec.cases()[:3]:
            pool.submit(_payload(spec, c, None, 1))
        got, t0 = [], time.time()
        while pool.running and time.time() - t0 < 60:
            r = pool.next_result(0.5)
            if r:
                got.append(r[1])
        assert sorted(r["index"] for r in got) == [0, 1, 2] and all(r["status"] == "ok" for r in got)
    finally:
        pool.close()


def test_retry_failed_reruns_only_those(tmp_path):
    d = copy.deepcopy(SMALL)
    del d["monte_carlo"]
    d["metrics"] = dict(d["metrics"], typo="deputies[0].nope")
    p = write_sweep(tmp_path, d)
    assert main(["sweep", str(p), "--out", str(tmp_path / "o"), "--workers", "1", "-q", "--no-plots"]) == 1
    d["metrics"].pop("typo")
    p = write_sweep(tmp_path, d)       # a different sweep (columns differ): refused, nothing touched
    assert main(["sweep", str(p), "--out", str(tmp_path / "o"), "-q"]) == 2
    d["metrics"]["typo"] = "deputies[0].dv_norm_mps"   # same columns, fixed path: --retry-failed re-runs the 6 errors
    p = write_sweep(tmp_path, d)
    assert main(["sweep", str(p), "--out", str(tmp_path / "o"), "--workers", "1", "-q", "--no-plots", "--retry-failed"]) == 0
    rows = rows_of(tmp_path / "o" / "cases.csv")
    assert len(rows) == 6 and all(r["status"] == "ok" and r["typo"] == r["dv_mps"] for r in rows)
