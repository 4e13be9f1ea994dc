"""Hostile inputs through every command: never a traceback, one line on stderr, the right exit code.

Bad input -> exit code 2, one line naming the field (a few for a multi-error ``validate``), nothing
written to ``--out``; a run that fails (a diverging model, an integrator error) -> exit code 1, one
line naming the model, the deputy and the time, the affected numbers null with the reason in
result.json. The commands run in-process (``formopt.cli.main``; ``capfd`` sees what C libraries
write to file descriptor 2 as well), a few through a subprocess with a generous timeout.
"""
from __future__ import annotations

import copy
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from formopt import cli
from formopt.cli import main
from formopt.constants import MAX_ORBITS, MAX_SAMPLES_PER_ORBIT, MAX_SWEEP_CASES, MAX_YAML_DEPTH

ROOT = Path(__file__).resolve().parent.parent
RUNS = ROOT / "tests" / "bad_problems" / "runs"

BASE = {
    "name": "hostile_base",
    "chief": {"elements": {"a_km": 7078.0, "e": 0.001, "i_deg": 98.2, "raan_deg": 0.0, "argp_deg": 0.0, "f_deg": 0.0}},
    "deputies": [{"name": "d1", "lvlh": {"r_km": [0.5, 0.0, 1.0], "v_kms": [0.0, -0.00106, 0.0]}}],
    "propagate": {"model": "hcw", "orbits": 1, "samples": 20},
    "design": {"type": "shooting", "model": "hcw", "horizon_orbits": 1},
}
COMMANDS = ("validate", "show", "propagate", "correct", "solve", "compare")


def _argv(command: str, path, *extra) -> list:
    argv = [command, str(path), *extra]
    if command == "correct" and "--method" not in extra:
        argv += ["--method", "hcw"]
    return argv


def _call(argv) -> int:
    try:
        return main([str(a) for a in argv])
    except SystemExit as exc:  # argparse
        return exc.code if isinstance(exc.code, int) else 1


def check(capfd, argv, code: int, max_lines: int = 1, out_dir: Path | None = None, field: str | None = None) -> str:
    """Run argv; assert the exit code, 1..max_lines short lines on stderr, no traceback, no internal
    error, nothing in out_dir; return stderr."""
    rc = _call(argv)
    out, err = capfd.readouterr()
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert "Traceback" not in out + err, (argv, err[-2000:])
    assert "internal error" not in err, (argv, err)
    assert rc == code, (argv, rc, err)
    assert 1 <= len(lines) <= max_lines, (argv, lines)
    assert all(len(ln) <= 420 for ln in lines), (argv, [len(ln) for ln in lines])
    if field is not None:
        assert field in err, (argv, field, err)
    if out_dir is not None:
        assert not out_dir.exists() or (out_dir.is_dir() and not any(out_dir.iterdir())), (argv, list(out_dir.iterdir()))
    return err


def write(tmp_path: Path, name: str, data) -> Path:
    p = tmp_path / name
    if isinstance(data, bytes):
        p.write_bytes(data)
    elif isinstance(data, str):
        p.write_text(data)
    else:
        p.write_text(yaml.safe_dump(data, sort_keys=False))
    return p


def variant(edit) -> dict:
    d = copy.deepcopy(BASE)
    edit(d)
    return d


def _set(path: str, value):
    """An edit that sets BASE[path] (dotted keys, [k] indices) to value."""
    import re

    parts = [int(p) if p.isdigit() else p for p in re.findall(r"[^.\[\]]+", path)]

    def edit(d):
        for p in parts[:-1]:
            d = d[p]
        d[parts[-1]] = value
    return edit


NAN, INF = float("nan"), float("inf")

RECEDING = {"type": "keeping", "model": "truth", "horizon_orbits": 4, "impulses": {"every_orbits": 0.5},
             "requirement": {"type": "box", "reference": "nominal",
                             "tolerance_km": {"radial": 0.005, "along_track": 0.03, "cross_track": 0.005}},
             "mode": "receding", "receding": {"plan_orbits": 2, "execute_orbits": 1}}
RECEDING_BAD = [  # (id, design fields over RECEDING, the field the message must name)
    ("missing", {"receding": None}, "design.receding"),
    ("not_a_mapping", {"receding": [2, 1]}, "design.receding"),
    ("mode_bogus", {"mode": "mpc"}, "design.mode"),
    ("without_mode", {"mode": "plan"}, "design.receding"),
    ("execute_gt_plan", {"receding": {"plan_orbits": 2, "execute_orbits": 3}}, "design.receding.execute_orbits"),
    ("plan_one_interval", {"receding": {"plan_orbits": 0.75, "execute_orbits": 0.5}}, "design.receding.plan_orbits"),
    ("plan_missing", {"receding": {"execute_orbits": 1}}, "design.receding.plan_orbits"),
    ("execute_nan", {"receding": {"plan_orbits": 2, "execute_orbits": NAN}}, "design.receding.execute_orbits"),
    ("runs_zero", {"receding": {"plan_orbits": 2, "execute_orbits": 1, "runs": 0}}, "design.receding.runs"),
    ("runs_huge", {"receding": {"plan_orbits": 2, "execute_orbits": 1, "runs": 10 ** 9}}, "design.receding.runs"),
    ("seed_float", {"receding": {"plan_orbits": 2, "execute_orbits": 1, "seed": 1.5}}, "design.receding.seed"),
    ("error_negative", {"receding": {"plan_orbits": 2, "execute_orbits": 1, "errors": {"nav_position_m": -1}}},
     "design.receding.errors.nav_position_m"),
    ("error_unknown", {"receding": {"plan_orbits": 2, "execute_orbits": 1, "errors": {"nav_pos_m": 1}}},
     "design.receding.errors.nav_pos_m"),
    ("error_magnitude_100", {"receding": {"plan_orbits": 2, "execute_orbits": 1, "errors": {"maneuver_magnitude_pct": 100}}},
     "design.receding.errors.maneuver_magnitude_pct"),
    ("unknown_key", {"receding": {"plan_orbits": 2, "execute_orbits": 1, "horizon": 3}}, "design.receding.horizon"),
    ("cost_zero", {"receding": {"plan_orbits": 2, "execute_orbits": 1, "violation_cost_mps_per_m": 0}},
     "design.receding.violation_cost_mps_per_m"),
    ("no_drift", {"requirement": {"type": "no_drift"}}, "design.requirement.type"),
    ("free_times", {"impulses": {"count": 2, "free_times": True}, "requirement": {
        "type": "box", "tolerance_km": 0.01, "from_orbits": 2}}, "design.impulses"),
]

# (id, edit of BASE, the field the message must name)
BAD_VALUES = [
    ("lvlh_r_nan", _set("deputies.0.lvlh.r_km", [NAN, 0.0, 1.0]), "deputies[0].lvlh.r_km[0]"),
    ("lvlh_v_inf", _set("deputies.0.lvlh.v_kms", [0.0, INF, 0.0]), "deputies[0].lvlh.v_kms[1]"),
    ("a_inf", _set("chief.elements.a_km", INF), "chief.elements.a_km"),
    ("a_huge_int", _set("chief.elements.a_km", 10 ** 400), "chief.elements.a_km"),
    ("e_nan", _set("chief.elements.e", NAN), "chief.elements.e"),
    ("f_nan", _set("chief.elements.f_deg", NAN), "chief.elements.f_deg"),
    ("j2_nan", _set("body", {"mu_km3_s2": 398600.4418, "re_km": 6378.137, "j2": NAN}), "body.j2"),
    ("mu_zero", _set("body", {"mu_km3_s2": 0.0, "re_km": 6378.137, "j2": 0.001}), "body.mu_km3_s2"),
    ("mu_inf", _set("body", {"mu_km3_s2": INF, "re_km": 6378.137, "j2": 0.001}), "body.mu_km3_s2"),
    ("body_unknown", _set("body", "mars_gmm3"), "body"),
    ("body_list", _set("body", [1, 2]), "body"),
    ("chief_r_zero", _set("chief", {"eci": {"r_km": [0.0, 0.0, 0.0], "v_kms": [0.0, 7.5, 0.0]}}), "chief.eci.r_km"),
    ("chief_v_zero", _set("chief", {"eci": {"r_km": [7000.0, 0.0, 0.0], "v_kms": [0.0, 0.0, 0.0]}}), "chief.eci"),
    ("chief_eci_nan", _set("chief", {"eci": {"r_km": [7000.0, NAN, 0.0], "v_kms": [0.0, 7.5, 0.0]}}), "chief.eci.r_km[1]"),
    ("hcw_A_inf", _set("deputies.0", {"name": "d1", "hcw_geometry": {"A_km": INF, "alpha_deg": 0, "B_km": 1, "beta_deg": 0}}),
     "deputies[0].hcw_geometry.A_km"),
    ("th_state_nan", _set("deputies.0", {"name": "d1", "th_state": {"rho0_km": 1.0, "state": [0.1, 0, NAN, 0, -0.2, 0]}}),
     "deputies[0].th_state.state[2]"),
    ("deputy_name_list", _set("deputies.0.name", ["a"]), "deputies[0].name"),
    ("frame_rate_list", _set("frame_rate", ["exact"]), "frame_rate"),
    ("propagate_model_map", _set("propagate.model", {"a": 1}), "propagate.model"),
    ("propagate_orbits_nan", _set("propagate.orbits", NAN), "propagate.orbits"),
    ("propagate_orbits_huge", _set("propagate.orbits", 1e9), "propagate.orbits"),
    ("propagate_samples_huge", _set("propagate.samples", 100_000_000), "propagate.samples"),
    ("warm_start_bogus", _set("design.warm_start", "bogus"), "design.warm_start"),
    ("design_model_bogus", _set("design.model", "hill3"), "design.model"),
    ("design_model_list", _set("design.model", ["hcw"]), "design.model"),
    ("design_solver_bogus", _set("design.solver", "solver_nope"), "solver"),
    ("design_horizon_nan", _set("design.horizon_orbits", NAN), "design.horizon_orbits"),
    ("design_horizon_huge", _set("design.horizon_orbits", 100000), "design.horizon_orbits"),
    ("design_steps_huge", _set("design.steps_per_orbit", 10 ** 7), "design.steps_per_orbit"),
    ("design_weights_nan", _set("design.weights", [1, 1, 1, 1, NAN, 1]), "design.weights"),
    ("design_verify_inf", _set("design.verify_orbits", INF), "design.verify_orbits"),
    ("times_orbits_nan", _set("design", {"type": "keeping", "model": "hcw", "horizon_orbits": 1,
                                         "impulses": {"count": 2, "times_orbits": [NAN, 0.75]},
                                         "requirement": {"type": "no_drift"}}), "design.impulses.times_orbits"),
    ("impulses_count_huge", _set("design", {"type": "keeping", "model": "hcw", "horizon_orbits": 1,
                                            "impulses": {"count": 10 ** 6, "free_times": True},
                                            "requirement": {"type": "no_drift"}}), "design.impulses.count"),
    *[(f"receding_{k}", _set("design", {**RECEDING, **v}), f) for k, v, f in RECEDING_BAD],
    ("too_many_deputies", _set("deputies", [{"name": f"d{k}", "lvlh": {"r_km": [0.5, 0, 1], "v_kms": [0, 0, 0]}}
                                            for k in range(5)]), "MAX_DEPUTIES"),  # with MAX_DEPUTIES patched to 4
]


@pytest.mark.parametrize("case", BAD_VALUES, ids=[c[0] for c in BAD_VALUES])
def test_bad_values_refused_by_validate_with_the_field(capfd, tmp_path, monkeypatch, case):
    _, edit, field = case
    monkeypatch.setattr("formopt.problem.MAX_DEPUTIES", 4)
    p = write(tmp_path, "bad.yaml", variant(edit))
    check(capfd, ["validate", p], 2, max_lines=21, field=field)


@pytest.mark.parametrize("command", COMMANDS[1:])
@pytest.mark.parametrize("case", [c for c in BAD_VALUES if c[0] in (
    "lvlh_r_nan", "j2_nan", "chief_r_zero", "warm_start_bogus", "times_orbits_nan", "design_horizon_huge",
    "propagate_samples_huge", "a_huge_int")], ids=lambda c: c[0])
def test_bad_values_refused_by_every_command_before_any_work(capfd, tmp_path, command, case):
    _, edit, field = case
    p = write(tmp_path, "bad.yaml", variant(edit))
    out = tmp_path / "out"
    extra = ["--out", out] if command not in ("validate", "show") else []
    err = check(capfd, _argv(command, p, *extra), 2, out_dir=out)
    assert field.split("[")[0].split(".")[0] in err


def test_validate_lists_several_errors_each_with_its_field(capfd, tmp_path):
    d = variant(_set("chief.elements.e", NAN))
    d["deputies"][0]["lvlh"]["r_km"] = [0, INF, 0]
    d["propagate"]["samples"] = 2
    err = check(capfd, ["validate", write(tmp_path, "bad.yaml", d)], 2, max_lines=21)
    for field in ("chief.elements.e", "propagate.samples"):
        assert field in err


def test_validate_output_is_bounded_for_many_errors(capfd, tmp_path):
    d = variant(_set("deputies", [{"name": f"d{k}", "lvlh": {"r_km": [NAN, 0, 1], "v_kms": [0, 0, 0]}} for k in range(200)]))
    err = check(capfd, ["validate", write(tmp_path, "bad.yaml", d)], 2, max_lines=21)
    assert "more errors" in err.splitlines()[-1]


# --------------------------------------------------------------------------- files
DEEP = "a: " + "[" * (MAX_YAML_DEPTH + 500) + "]" * (MAX_YAML_DEPTH + 500) + "\n"
BOMB = "a: &a [x, x, x, x, x, x, x, x, x, x]\n" + "".join(
    f"{chr(98 + i)}: &{chr(98 + i)} [" + ", ".join([f"*{chr(97 + i)}"] * 10) + "]\n" for i in range(9))
BAD_FILES = [
    ("binary", bytes(range(256)) * 4, "binary"),
    ("not_utf8", b"name: caf\xe9\n", "UTF-8"),
    ("deep", DEEP, "MAX_YAML_DEPTH"),
    ("alias_bomb", BOMB, "MAX_YAML_NODES"),
    ("recursive_alias", "name: &x [1, *x]\n", "recursive alias"),
    ("duplicate_chief", yaml.safe_dump(BASE, sort_keys=False) + "chief: {elements: {a_km: 8000}}\n", "chief: duplicate key"),
    ("duplicate_nested", "name: x\nchief: {elements: {a_km: 7078.0, a_km: 7100.0, e: 0, i_deg: 1, f_deg: 0}}\n",
     "chief.elements.a_km: duplicate key"),
    ("malformed", "name: x\nchief: {elements: {a_km: 7078.0\n", "malformed YAML"),
    ("python_tag", "name: !!python/object/apply:os.system [ls]\n", "malformed YAML"),
    ("empty", "", "expected a mapping"),
    ("scalar", "42\n", "expected a mapping"),
    ("too_large", "# " + "x" * 1_100_000 + "\n", "MAX_FILE_BYTES"),
]


@pytest.mark.parametrize("command", COMMANDS)
@pytest.mark.parametrize("case", BAD_FILES, ids=[c[0] for c in BAD_FILES])
def test_bad_files_through_every_command(capfd, tmp_path, command, case):
    _, content, what = case
    p = write(tmp_path, "bad.yaml", content)
    out = tmp_path / "out"
    extra = ["--out", out] if command not in ("validate", "show") else []
    err = check(capfd, _argv(command, p, *extra), 2, out_dir=out)
    assert what in err


@pytest.mark.parametrize("command", COMMANDS)
def test_missing_file_and_folder(capfd, tmp_path, command):
    check(capfd, _argv(command, tmp_path / "nope.yaml"), 2, field="no such")
    check(capfd, _argv(command, tmp_path), 2, field="folder")


@pytest.mark.parametrize("command", COMMANDS)
def test_unreadable_file(capfd, tmp_path, monkeypatch, command):
    p = write(tmp_path, "p.yaml", BASE)
    os.chmod(p, 0)
    if os.access(p, os.R_OK):  # root reads anyway: emulate the refusal
        import formopt.io as fio

        def denied(*a, **k):
            raise PermissionError(13, "Permission denied", str(a[0]))
        monkeypatch.setattr(fio, "open", denied, raising=False)
    check(capfd, _argv(command, p), 2, field="permission denied")


def test_alias_bomb_refused_fast_in_a_subprocess(tmp_path):
    p = write(tmp_path, "bomb.yaml", BOMB)
    for command in ("validate", "show"):
        r = subprocess.run([sys.executable, "-m", "formopt.cli", command, str(p)], capture_output=True, text=True, timeout=60)
        assert r.returncode == 2 and "Traceback" not in r.stderr and len(r.stderr.splitlines()) == 1, r.stderr
        assert len(r.stderr) < 400


# --------------------------------------------------------------------------- flags
FLAG_CASES = [
    ("propagate", ["--orbits", "nan"], "--orbits"),
    ("propagate", ["--orbits", "inf"], "--orbits"),
    ("propagate", ["--orbits", "-1"], "--orbits"),
    ("propagate", ["--orbits", "1e9"], "--orbits"),
    ("propagate", ["--orbits", str(MAX_ORBITS * 2)], "--orbits"),
    ("propagate", ["--orbits", "500", "--samples", "10000"], "MAX_SAMPLES_TOTAL"),
    ("propagate", ["--samples", "100000000"], "--samples"),
    ("propagate", ["--samples", str(MAX_SAMPLES_PER_ORBIT + 1)], "--samples"),
    ("propagate", ["--samples", "2"], "--samples"),
    ("propagate", ["--samples", "abc"], "--samples"),
    ("propagate", ["--model", "hill3"], "--model"),
    ("propagate", ["--reference", "hill3"], "--reference"),
    ("propagate", ["--method", "euler"], "--method"),
    ("propagate", ["--model", "hcw", "--method", "fast"], "--method fast"),
    ("propagate", ["--model", "nonlinear", "--method", "analytic"], "--method analytic"),
    ("correct", ["--method", "hcw", "--verify-orbits", "nan"], "--verify-orbits"),
    ("correct", ["--method", "hcw", "--verify-orbits", "inf"], "--verify-orbits"),
    ("correct", ["--method", "hcw", "--verify-orbits", "1e9"], "--verify-orbits"),
    ("correct", ["--method", "hcw", "--verify-orbits", "-2"], "--verify-orbits"),
    ("correct", ["--method", "hcw", "--at-orbits", "nan"], "--at-orbits"),
    ("correct", ["--method", "bogus"], "--method"),
    ("correct", [], "--method"),
    ("correct", ["--method", "hcw", "--solve-for", "vy"], "--solve-for"),
    ("correct", ["--method", "energy", "--solve-for", "q"], "--solve-for"),
    ("solve", ["--bogus-flag"], "--bogus-flag"),
    ("solve", ["--workers", "0"], "--workers"),
    ("solve", ["--workers", "x"], "--workers"),
]


@pytest.mark.parametrize("case", FLAG_CASES, ids=[f"{c[0]}{' '.join(c[1])}" for c in FLAG_CASES])
def test_bad_flags_refused_before_any_work(capfd, tmp_path, case):
    command, flags, field = case
    p = write(tmp_path, "p.yaml", BASE)
    out = tmp_path / "out"
    argv = [command, p, *flags, "--out", out] if command != "solve" else [command, p, *flags]
    check(capfd, argv, 2, out_dir=out, field=field)


@pytest.mark.parametrize("argv", [[], ["bogus"], ["list", "extra"], ["validate"], ["sweep"], ["propagate", "--orbits", "1"]])
def test_bad_command_lines_are_one_line(capfd, argv):
    check(capfd, argv, 2)


# --------------------------------------------------------------------------- --out
@pytest.mark.parametrize("command", ("propagate", "correct", "solve", "compare"))
def test_out_checked_before_the_run(capfd, tmp_path, monkeypatch, command):
    p = write(tmp_path, "p.yaml", BASE)
    f = tmp_path / "a_file"
    f.write_text("keep me")
    check(capfd, _argv(command, p, "--out", f), 2, field="not a folder")
    check(capfd, _argv(command, p, "--out", f / "sub"), 2, field="is a file")
    assert f.read_text() == "keep me"
    ro = tmp_path / "ro"
    ro.mkdir()
    os.chmod(ro, 0o555)
    import formopt.io as fio

    if os.access(ro, os.W_OK):  # root writes anyway: emulate a read-only folder
        monkeypatch.setattr(fio.os, "access", lambda path, mode: False)
    check(capfd, _argv(command, p, "--out", ro / "out"), 2, field="not writable")
    monkeypatch.undo()
    os.chmod(ro, 0o755)
    assert not any(ro.iterdir())


# --------------------------------------------------------------------------- sweeps
def _sweep(tmp_path, **fields) -> Path:
    write(tmp_path, "base.yaml", BASE)
    raw = {"name": "hostile", "base": "base.yaml", "task": "propagate", "options": {"model": "hcw", "orbits": 1, "samples": 20},
           "grid": {"chief.elements.e": [0.001, 0.002]}}
    raw.update(fields)
    raw = {k: v for k, v in raw.items() if v is not None}
    return write(tmp_path, "sweep.yaml", raw)


BAD_SWEEPS = [
    ("grid_64_axes", {"grid": {f"deputies[0].lvlh.r_km[{k % 3}]" if k < 3 else f"set_{k}": [1.0, 2.0] for k in range(64)}},
     "grid"),
    ("grid_huge", {"grid": {"chief.elements.e": [0.001] * 2000, "chief.elements.i_deg": [1.0] * 2000}}, "MAX_SWEEP_CASES"),
    ("grid_nan", {"grid": {"chief.elements.e": [0.001, NAN]}}, "grid.chief.elements.e[1]"),
    ("set_inf", {"set": {"chief.elements.i_deg": INF}}, "set.chief.elements.i_deg"),
    ("plot_x_list", {"plots": [{"x": ["chief.elements.e"], "y": "drift_m_per_orbit"}]}, "plots[0].x"),
    ("plot_hline_nan", {"plots": [{"x": "chief.elements.e", "y": "drift_m_per_orbit", "hline": NAN}]}, "plots[0].hline"),
    ("options_method_bogus", {"task": "correct", "options": {"method": "bogus"}}, "options.method"),
    ("options_orbits_nan", {"options": {"orbits": NAN}}, "options"),
    ("options_samples_huge", {"options": {"samples": 10 ** 9}}, "options.samples"),
    ("options_unknown", {"options": {"colour": "red"}}, "options.colour"),
    ("mc_n_huge", {"grid": None, "monte_carlo": {"n": 10 ** 9, "perturb": {"deputies[0].lvlh.r_km[0]": {"normal": 0.001}}}},
     "monte_carlo.n"),
    ("mc_sd_nan", {"grid": None, "monte_carlo": {"n": 2, "perturb": {"deputies[0].lvlh.r_km[0]": {"normal": NAN}}}},
     "monte_carlo.perturb"),
    ("name_escapes", {"name": "../../evil"}, "name"),
    ("task_list", {"task": ["propagate"]}, "task"),
    ("base_missing", {"base": "nope.yaml"}, "base"),
    ("base_not_string", {"base": [1]}, "base"),
]


@pytest.mark.parametrize("case", BAD_SWEEPS, ids=[c[0] for c in BAD_SWEEPS])
def test_bad_sweeps_refused_before_any_case(capfd, tmp_path, case):
    _, fields, field = case
    p = _sweep(tmp_path, **fields)
    out = tmp_path / "sout"
    check(capfd, ["sweep", p, "--out", out, "--workers", "1"], 2, out_dir=out, field=field)


@pytest.mark.parametrize("case", BAD_FILES[:6], ids=[c[0] for c in BAD_FILES[:6]])
def test_bad_sweep_files(capfd, tmp_path, case):
    _, content, what = case
    p = write(tmp_path, "sweep.yaml", content)
    out = tmp_path / "sout"
    assert what in check(capfd, ["sweep", p, "--out", out], 2, out_dir=out)


@pytest.mark.parametrize("flags", [["--workers", "0"], ["--workers", "100000"], ["--workers", "x"]])
def test_bad_sweep_flags(capfd, tmp_path, flags):
    p = _sweep(tmp_path)
    check(capfd, ["sweep", p, *flags, "--out", tmp_path / "sout"], 2, out_dir=tmp_path / "sout", field="--workers")


def test_sweep_out_is_a_file(capfd, tmp_path):
    p = _sweep(tmp_path)
    f = tmp_path / "f"
    f.write_text("x")
    check(capfd, ["sweep", p, "--out", f], 2, field="not a folder")


def test_sweep_whose_every_case_is_invalid_says_so_on_stderr(capfd, tmp_path):
    p = _sweep(tmp_path, grid={"chief.elements.e": [1.5, 2.0]})
    err = check(capfd, ["sweep", p, "--out", tmp_path / "sout", "--workers", "1", "--no-plots"], 1)
    assert "2 of 2 cases did not end ok" in err and "invalid 2" in err


# --------------------------------------------------------------------------- run failures: reported, not raised
def test_diverging_model_in_propagate_is_reported_with_the_time_it_failed(capfd, tmp_path):
    """th2 (quadratic TH model) blows up for a 1000 km formation about an e = 0.45 chief at f = 200 deg:
    one line naming model, deputy and time, null metrics with the reason, exit code 1. The reported
    time is checked: integrating to just before it succeeds, to just after it fails."""
    import numpy as np

    from formopt.problem import load_problem
    from formopt.report.result_schema import SCHEMAS
    from formopt.tasks import IntegrationFailure, guarded_propagate, model_for

    out = tmp_path / "out"
    err = check(capfd, ["propagate", RUNS / "run_sengupta_e045_f200.yaml", "--model", "th2", "--orbits", "2",
                        "--samples", "50", "--out", out, "--no-plots"], 1, field="model th2, deputy d1: integration failed at t = ")
    assert "(orbit " in err and "CV_" in err
    doc = json.loads((out / "result.json").read_text())
    m = doc["deputies"][0]["metrics"]
    assert doc["status"] == "failed" and doc["deputies"][0]["lvlh"] is None and doc["failures"]
    assert m["along_track_drift_m_per_orbit"] is None and m["failed"] is True and m["reason"].startswith("CV_")
    t_fail = m["failed_at_t_s"]
    assert 0.5 < m["failed_at_orbit"] < 2.0
    jsonschema = pytest.importorskip("jsonschema")
    jsonschema.validate(doc, SCHEMAS["propagate"])
    p = load_problem(RUNS / "run_sengupta_e045_f200.yaml")
    assert t_fail == pytest.approx(m["failed_at_orbit"] * p.chief.period)
    model = model_for(p, "th2")
    x0 = p.deputies[0].lvlh
    tr = guarded_propagate(model, p.chief, x0, t_s=np.linspace(0.0, 0.97 * t_fail, 60), deputy="d1")  # no failure before it
    assert np.all(np.isfinite(tr.lvlh))
    with pytest.raises(IntegrationFailure) as info:
        guarded_propagate(model, p.chief, x0, t_s=np.linspace(0.0, 1.03 * t_fail, 60), deputy="d1")
    assert info.value.t_s == pytest.approx(t_fail, rel=0.03)


def test_diverging_model_in_correct_verify_is_reported(capfd, tmp_path):
    out = tmp_path / "out"
    err = check(capfd, ["correct", RUNS / "run_sengupta_e045_f200.yaml", "--method", "sengupta", "--verify-orbits", "2",
                        "--out", out, "--no-plots"], 1, field="model th2, deputy d1")
    assert "integration failed at t = " in err
    doc = json.loads((out / "result.json").read_text())
    ver = doc["deputies"][0]["verify"]
    assert doc["status"] == "failed" and doc["failures"]
    assert ver["truth"]["along_track_drift_m_per_orbit"] is not None  # truth itself flew
    th2 = ver["th2"]
    assert any(e.get("failed") and e["along_track_drift_m_per_orbit"] is None for e in (th2, th2["before"]))


def test_integrator_exception_anywhere_is_reported(capfd, tmp_path, monkeypatch):
    """Any integrator RuntimeError (here: injected) becomes the one-line report, exit code 1."""
    import formopt.tasks as tasks

    def boom(*a, **k):
        raise RuntimeError('Error in Function::call for \'I\' [CvodesInterface]: CVode returned "CV_TOO_MUCH_WORK".')
    monkeypatch.setattr(tasks, "propagate", boom)
    p = write(tmp_path, "p.yaml", BASE)
    err = check(capfd, ["propagate", p, "--model", "hcw"], 1, field="model hcw, deputy d1: integration failed")
    assert "CV_TOO_MUCH_WORK" in err
    err = check(capfd, ["correct", p, "--method", "hcw", "--verify-orbits", "1"], 1, field="integration failed")
    assert "deputy d1" in err


def test_internal_error_guard(capfd, tmp_path, monkeypatch):
    monkeypatch.setattr(cli, "cmd_validate", lambda args: 1 / 0)
    p = write(tmp_path, "p.yaml", BASE)
    rc = _call(["validate", p])
    _, err = capfd.readouterr()
    assert rc == 1 and err.count("\n") == 1 and "internal error: ZeroDivisionError" in err and "Traceback" not in err


def test_list_and_valid_inputs_still_work(capfd, tmp_path):
    assert _call(["list"]) == 0
    p = write(tmp_path, "p.yaml", BASE)
    assert _call(["validate", p]) == 0
    assert _call(["propagate", p, "--orbits", "1", "--samples", "20", "-q"]) == 0
    out, err = capfd.readouterr()
    assert "Traceback" not in out + err and err == ""


def test_a_few_through_a_subprocess(tmp_path):
    p = write(tmp_path, "p.yaml", BASE)
    b = write(tmp_path, "b.yaml", bytes(range(256)))
    for argv, code in ((["propagate", p, "--orbits", "nan"], 2), (["show", b], 2)):
        r = subprocess.run([sys.executable, "-m", "formopt.cli", *map(str, argv)], capture_output=True, text=True, timeout=120)
        assert r.returncode == code and "Traceback" not in r.stdout + r.stderr, (argv, r.stderr)
        assert len(r.stderr.splitlines()) == 1, (argv, r.stderr)


def test_max_sweep_cases_constant_is_the_spec_limit():
    from formopt.sweep import spec

    assert spec.MAX_CASES == MAX_SWEEP_CASES


def test_truth_verification_failure_in_solve_is_reported(capfd, tmp_path, monkeypatch):
    """An integrator error while flying the design in truth: the check fails with the reason, numbers
    null, one line, exit code 1 (never raised)."""
    import formopt.design.truth as design  # where the truth checks call verify_in_truth

    def boom(*a, **k):
        raise RuntimeError('CVode returned "CV_CONV_FAILURE". At t = 0.5')
    monkeypatch.setattr(design, "verify_in_truth", boom)
    p = write(tmp_path, "p.yaml", BASE)
    out = tmp_path / "out"
    err = check(capfd, ["solve", p, "--out", out, "--no-plots"], 1, field="truth check (shooting): integration failed")
    assert "CV_CONV_FAILURE" in err
    doc = json.loads((out / "result.json").read_text())
    t = doc["deputies"][0]["truth"]
    assert doc["status"] == "failed" and t["passed"] is False and t["failed"] is True
    assert t["along_track_drift_m_per_orbit"] is None and t["requirement_residual"] is None


@pytest.mark.parametrize("solver", ["/dev/zero", "SOLVER_BIN.yaml", "x" * 300])
def test_solver_config_read_bounded(capfd, tmp_path, solver):
    if solver == "SOLVER_BIN.yaml":
        solver = str(write(tmp_path, "solver_bin.yaml", bytes(range(256))))
    p = write(tmp_path, "p.yaml", variant(_set("design.solver", solver)))
    check(capfd, ["validate", p], 2, max_lines=21, field="solver")


@pytest.mark.parametrize("command", ("validate", "propagate", "sweep"))
def test_unusable_paths(capfd, tmp_path, command):
    long = str(tmp_path / ("y" * 3000))
    check(capfd, [command, long], 2, field="File name too long")
    if command != "validate":
        p = _sweep(tmp_path) if command == "sweep" else write(tmp_path, "p.yaml", BASE)
        check(capfd, [command, p, "--out", long], 2, field="--out")
        check(capfd, [command, p, "--out", ""], 2, field="--out: empty path")
