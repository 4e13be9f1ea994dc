"""Sweeps resumed after the sweep file changed (a changed grid is refused, naming the field; an
extended grid reuses every finished case), sweep files recognised and checked as sweeps
(is_sweep_mapping, validate_sweep_file), and the sweep progress off a terminal."""
from __future__ import annotations

import copy
import csv
import json
from pathlib import Path

import pytest
import yaml

from formopt.cli import main
from formopt.sweep import SweepError, run_sweep, sweep_from_mapping
from formopt.sweep.runner import DEFINITION_FILE
from formopt.sweep.spec import describe_change, describe_sweep, is_sweep_mapping, validate_sweep_file

ROOT = Path(__file__).resolve().parent.parent

BASE = {
    "name": "sweep_base",
    "body": "earth_twobody",
    "chief": {"elements": {"rp_km": 7100.0, "e": 0.1, "i_deg": 45.0, "f_deg": 0.0}},
    "deputies": [{"name": "d", "th_geometry": {"rho0_km": 1.0, "rho1": 0.5, "rho2": 0.1, "rho3": 1.2, "alpha_deg": 0.0, "beta_deg": 0.0}}],
}
# cheap cases: the linear TH correction, no verification flight
QUICK = {
    "name": "quick",
    "problem": BASE,
    "grid": {"chief.elements.e": [0.1, 0.3], "deputies[0].th_geometry.rho0_km": [1.0, 2.0]},
    "task": "correct",
    "options": {"method": "th"},
    "metrics": {"dv_mps": "deputies[0].dv_norm_mps"},
}


def rows_of(path: Path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def write_sweep(tmp_path: Path, d: dict, name="sweep.yaml") -> Path:
    p = tmp_path / name
    p.write_text(yaml.safe_dump(d, sort_keys=False))
    return p


def changed(**kw) -> dict:
    d = copy.deepcopy(QUICK)
    for k, v in kw.items():
        d[k] = v
    return d


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("quick") / "out"
    summary = run_sweep(sweep_from_mapping(copy.deepcopy(QUICK)), out, workers=1, quiet=True, plots=False)
    assert summary["status"] == "ok" and summary["cases"] == 4
    return out


def _copy(src: Path, dst: Path) -> Path:
    import shutil

    shutil.copytree(src, dst)
    return dst


@pytest.mark.parametrize("change, message", [
    (dict(grid={"chief.elements.e": [0.1, 0.4], "deputies[0].th_geometry.rho0_km": [1.0, 2.0]}),
     "holds 2 finished cases this sweep no longer has (grid.chief.elements.e changed: [0.1, 0.3] -> [0.1, 0.4])"),
    (dict(grid={"chief.elements.e": [0.1, 0.3], "deputies[0].th_geometry.rho0_km": [2.0]}),
     "holds 2 finished cases this sweep no longer has (grid.deputies[0].th_geometry.rho0_km changed: [1.0, 2.0] -> [2.0])"),
    (dict(options={"method": "sengupta"}),
     "holds 4 finished cases this sweep no longer has (options.method changed: 'th' -> 'sengupta')"),
    (dict(set={"chief.elements.i_deg": 50.0}),
     "(set.chief.elements.i_deg changed: '(absent)' -> 50.0)"),
    (dict(problem=dict(BASE, body="earth_jgm2")),
     "(base problem: body changed: 'earth_twobody' -> 'earth_jgm2')"),
])
def test_a_changed_sweep_is_refused_naming_the_field(quick_run, tmp_path, change, message):
    d = _copy(quick_run, tmp_path / "o")
    before = {p.name: p.read_bytes() for p in d.iterdir()}
    spec = sweep_from_mapping(changed(**change))
    with pytest.raises(SweepError) as err:
        run_sweep(spec, d, workers=1, quiet=True, plots=False)
    text = str(err.value)
    assert message in text and "\n" not in text
    assert text.endswith("write to another folder, or delete its cases.csv to start again")
    assert {p.name: p.read_bytes() for p in d.iterdir()} == before          # nothing touched


def test_extending_the_grid_still_resumes_and_numbers_stay_unique(quick_run, tmp_path):
    d = _copy(quick_run, tmp_path / "o")
    old = {r["key"]: r for r in rows_of(d / "cases.csv")}
    ext = changed(grid={"chief.elements.e": [0.05, 0.1, 0.3], "deputies[0].th_geometry.rho0_km": [1.0, 2.0]})
    spec = sweep_from_mapping(ext)
    s = run_sweep(spec, d, workers=1, quiet=True, plots=False)
    assert s["this_run"]["cases_run"] == 2 and s["this_run"]["skipped_finished"] == 4 and s["status"] == "ok"
    rows = rows_of(d / "cases.csv")
    assert [int(r["case"]) for r in rows] == list(range(6))                # one row per case number
    assert [r["key"] for r in rows] == [c.key for c in spec.cases()]
    for r in rows[2:]:
        assert r["wall_s"] == old[r["key"]]["wall_s"]                     # reused, not re-run
    assert json.loads((d / DEFINITION_FILE).read_text())["grid"]["chief.elements.e"] == [0.05, 0.1, 0.3]
    # the definition stored is the extended one: removing 0.05 again is a change against it
    with pytest.raises(SweepError, match=r"grid\.chief\.elements\.e changed: \[0\.05, 0\.1, 0\.3\] -> \[0\.1, 0\.3\]"):
        run_sweep(sweep_from_mapping(copy.deepcopy(QUICK)), d, workers=1, quiet=True, plots=False)


def test_a_folder_without_the_definition_is_still_refused(quick_run, tmp_path):
    d = _copy(quick_run, tmp_path / "o")
    (d / DEFINITION_FILE).unlink()                     # a folder written before sweep.json existed
    spec = sweep_from_mapping(changed(options={"method": "sengupta"}))
    with pytest.raises(SweepError, match=r"holds 4 finished cases this sweep no longer has \(the task, options, set, "
                                         r"grid, Monte Carlo or base problem changed\)"):
        run_sweep(spec, d, workers=1, quiet=True, plots=False)


def test_cli_changed_grid_exit_2_one_line(quick_run, tmp_path, capsys):
    d = _copy(quick_run, tmp_path / "o")
    p = write_sweep(tmp_path, changed(grid={"chief.elements.e": [0.2], "deputies[0].th_geometry.rho0_km": [1.0, 2.0]}))
    assert main(["sweep", str(p), "--out", str(d), "-q"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "grid.chief.elements.e changed: [0.1, 0.3] -> [0.2]" in err[0]
    assert len(rows_of(d / "cases.csv")) == 4


def test_describe_change_names_extensions_only_when_nothing_else_changed():
    a = sweep_from_mapping(copy.deepcopy(QUICK)).definition()
    mc = dict(QUICK, monte_carlo={"n": 2, "seed": 1, "perturb": {"deputies[0].th_geometry.rho1": {"normal": 0.01}}})
    b = sweep_from_mapping(mc).definition()
    c = sweep_from_mapping(dict(mc, monte_carlo=dict(mc["monte_carlo"], n=5))).definition()
    assert describe_change(b, c) == "monte_carlo.n changed: 2 -> 5"
    d = sweep_from_mapping(dict(mc, monte_carlo=dict(mc["monte_carlo"], seed=2))).definition()
    assert describe_change(b, d) == "monte_carlo.seed changed: 1 -> 2"
    assert describe_change(a, a) == "the cases changed"
    assert describe_change(None, a).startswith("the task, options")


def test_sweep_progress_off_a_terminal_has_counts_and_no_carriage_returns(tmp_path, capsys, monkeypatch):
    from formopt import progress

    monkeypatch.setattr(progress, "PLAIN_INTERVAL_S", 0.0)   # a line per case (default: one per 30 s)
    d = copy.deepcopy(QUICK)
    d["grid"] = {"chief.elements.e": [0.1, 0.2, 0.3]}
    run_sweep(sweep_from_mapping(d), tmp_path / "o", workers=1, quiet=False, plots=False, say=lambda s: None)
    err = capsys.readouterr().err
    assert "\r" not in err
    lines = err.splitlines()
    assert [ln.split(" [")[0] for ln in lines] == [f"sweep quick: {k}/3 cases, 0 failed" for k in (1, 2, 3)]
    assert lines[-1].endswith(" cases/s]") or lines[-1].endswith(" s/cases]")
    # resumed with nothing to do: no bar at all
    run_sweep(sweep_from_mapping(d), tmp_path / "o", workers=1, quiet=False, plots=False, say=lambda s: None)
    assert capsys.readouterr().err == ""


# --------------------------------------------------------------------------- sweep files in `formopt validate`
def test_is_sweep_mapping():
    assert is_sweep_mapping(QUICK)
    assert is_sweep_mapping({"name": "x", "base": "p.yaml"}) and is_sweep_mapping({"task": "solve"})
    assert not is_sweep_mapping(BASE)
    assert not is_sweep_mapping(dict(BASE, task="correct"))     # a problem with a stray field stays a problem
    assert not is_sweep_mapping({"name": "x"}) and not is_sweep_mapping([1, 2]) and not is_sweep_mapping(None)
    for p in sorted((ROOT / "problems" / "sweeps").glob("*.yaml")):
        assert is_sweep_mapping(yaml.safe_load(p.read_text())), p
    for p in sorted((ROOT / "problems").glob("*.yaml")):
        assert not is_sweep_mapping(yaml.safe_load(p.read_text())), p


@pytest.mark.parametrize("path", sorted((ROOT / "problems" / "sweeps").glob("*.yaml")), ids=lambda p: p.name)
def test_shipped_sweeps_validate(path):
    from formopt.sweep import load_sweep

    assert validate_sweep_file(path) == []
    line = describe_sweep(load_sweep(path))
    assert line.startswith("sweep ") and " cases (" in line and "\n" not in line


def test_validate_sweep_file_finds_bad_grid_values_and_bad_files(tmp_path):
    d = copy.deepcopy(QUICK)
    d["set"] = {"chief.elements": {"a_km": 7200.0, "e": 0.1, "i_deg": 45.0, "f_deg": 0.0}}
    d["grid"] = {"chief.elements.e": [0.05, 0.2, 0.1, 1.5], "deputies[0].th_geometry.rho0_km": [1.0, -2.0]}
    errs = validate_sweep_file(write_sweep(tmp_path, d))
    assert len(errs) == 3, errs
    assert errs[0].startswith("grid.chief.elements.e[1] = 0.2: ") and "surface" in errs[0]    # perigee 5760 km
    assert errs[1].startswith("grid.chief.elements.e[3] = 1.5: ") and "chief.elements.e" in errs[1]
    assert errs[2].startswith("grid.deputies[0].th_geometry.rho0_km[1] = -2.0: ") and "rho0_km" in errs[2]
    assert all("\n" not in e for e in errs)
    bad = dict(QUICK, task="fly")
    assert validate_sweep_file(write_sweep(tmp_path, bad, "bad.yaml")) == [
        "task: expected one of propagate, correct, solve, compare, got 'fly'"]
    (tmp_path / "broken.yaml").write_text("name: x\n  base: [\n")
    errs = validate_sweep_file(tmp_path / "broken.yaml")
    assert len(errs) == 1 and "malformed YAML" in errs[0]


@pytest.mark.parametrize("options, message", [
    ({"method": "th", "mean_orbit_term": True}, "options.mean_orbit_term: only with method ss (gives ss_mean), not 'th'"),
    ({"method": "th", "solve_for": "vy"}, "options.solve_for: only with method energy, not 'th'"),
])
def test_correction_options_that_the_method_would_refuse_are_refused_before_any_case(options, message):
    with pytest.raises(SweepError) as err:
        sweep_from_mapping(changed(options=options))
    assert str(err.value) == message
    sweep_from_mapping(changed(options={"method": "ss", "mean_orbit_term": True}))        # allowed
    sweep_from_mapping(changed(options={"method": "energy", "solve_for": "vy"}))
