"""Compiled NLP derivatives (``compile:`` of a solver config, formopt.nlp.ipopt / formopt.jit):
the same iterations and optimum as the uncompiled default solver, on disk under
FORMOPT_CACHE_DIR, loaded by a later build, and the uncompiled solver when compiling is off.

Numbers asserted: shooting in HCW (Ginn Example 1 chief and deputy 1, free vx, vy, vz, exact
Hessian) and, marked slow, the shipped truth problem's NLP (problems/ginn_example1_shooting.yaml:
2 orbits x 200 RK4 steps): iterations equal, optimum equal to 1e-10 relative.
"""
from __future__ import annotations

import time

import numpy as np
import pytest

from formopt import jit
from formopt.design.common import maps_for
from formopt.nlp import ipopt
from formopt.nlp.shooting import ShootingNLP
from formopt.problem import load_problem

from .conftest import PROBLEMS

needs_cc = pytest.mark.skipif(jit.find_compiler() is None, reason="no C compiler")
KW = dict(horizon_orbits=1, free=("vx", "vy", "vz"), objective="geometry", steps_per_orbit=20)


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("FORMOPT_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("FORMOPT_JIT", raising=False)
    return tmp_path


def _config(compile_mode):
    cfg = ipopt.load_solver_config("solver_ipopt_compiled" if compile_mode else "solver_ipopt")
    cfg.expand = False
    cfg.derivatives = "casadi"  # this file is about CasADi's own derivatives compiled (formopt.nlp.taylor: test_taylor.py)
    if compile_mode:
        cfg.compile = compile_mode
    return cfg


def _nlp(monkeypatch, problem, model, compile_mode, **kw):
    import formopt.nlp.shooting as S

    cfg = _config(compile_mode)
    monkeypatch.setattr(S, "load_solver_config", lambda name: cfg)
    maps = maps_for(problem, model)
    L = max(float(np.linalg.norm(d.lvlh[:3])) for d in problem.deputies)
    return ShootingNLP(maps, length_km=L, **{**KW, **kw})


def _solve(nlp, problem):
    outs = [nlp.solve(d.lvlh) for d in problem.deputies]
    return [o.solve.iterations for o in outs], np.array([o.x0_lvlh for o in outs]), [o.solve.success for o in outs]


def _same(a, b):
    assert a[0] == b[0] and all(a[2]) and all(b[2])
    assert np.max(np.abs(a[1] - b[1]) / np.maximum(np.abs(b[1]), 1e-300)) < 1e-10


def test_config_compile_field_is_checked(tmp_path):
    assert ipopt.load_solver_config("solver_ipopt").compile is False
    assert ipopt.load_solver_config("solver_ipopt_compiled").compile == "background"
    bad = tmp_path / "solver_bad.yaml"
    bad.write_text("name: bad\ncompile: sometimes\n")
    with pytest.raises(ipopt.ConfigError, match="compile: expected false, background or blocking"):
        ipopt.load_solver_config(str(bad))


@needs_cc
def test_compiled_derivatives_same_iterates_and_reused_from_disk(ginn, cache_dir, monkeypatch):
    ref = _solve(_nlp(monkeypatch, ginn, "hcw", False), ginn)
    first = _nlp(monkeypatch, ginn, "hcw", "blocking")
    assert first.solver.compiled == "compiled now"
    libs = [p.name for p in cache_dir.iterdir()]
    assert len(libs) == 1 and jit.is_own_file(libs[0]) and libs[0].startswith("shoot_hcw_nlp_")
    _same(_solve(first, ginn), ref)
    again = _nlp(monkeypatch, ginn, "hcw", "blocking")  # a new build of the same structure: loads it
    assert again.solver.compiled == "loaded"
    _same(_solve(again, ginn), ref)
    assert jit.disk_info(cache_dir)["libraries"] == 1
    monkeypatch.setenv("FORMOPT_JIT", "0")  # compiling off: the uncompiled solver, same numbers
    off = _nlp(monkeypatch, ginn, "hcw", "blocking")
    assert off.solver.compiled == "no"
    _same(_solve(off, ginn), ref)


@needs_cc
def test_background_compile_serves_the_next_build(ginn, cache_dir, monkeypatch):
    kw = dict(steps_per_orbit=30)  # another structure than the test above
    ref = _solve(_nlp(monkeypatch, ginn, "hcw", False, **kw), ginn)
    first = _nlp(monkeypatch, ginn, "hcw", "background", **kw)
    assert first.solver.compiled == "compiling in background"
    _same(_solve(first, ginn), ref)  # the uncompiled solver meanwhile
    second = _nlp(monkeypatch, ginn, "hcw", "background", **kw)  # the compile is under way: not twice
    assert second.solver.compiled == "compiling in background"
    assert len([p for p in cache_dir.iterdir() if p.name.endswith("_pending.fn")]) == 1
    t0 = time.time()
    while any(p.name.endswith("_pending.fn") for p in cache_dir.iterdir()) and time.time() - t0 < 120:
        time.sleep(0.2)
    later = _nlp(monkeypatch, ginn, "hcw", "background", **kw)
    assert later.solver.compiled == "loaded"
    _same(_solve(later, ginn), ref)
    assert [p.name for p in cache_dir.iterdir() if not jit.is_own_file(p.name)] == []


@needs_cc
@pytest.mark.slow
def test_truth_shooting_compiled_same_optimum_and_iterations(cache_dir, monkeypatch):
    """problems/ginn_example1_shooting.yaml's NLP (truth, 2 orbits x 200 steps; gcc ~20-40 s)."""
    prob = load_problem(PROBLEMS / "ginn_example1_shooting.yaml")
    kw = dict(horizon_orbits=2, steps_per_orbit=200, secular=("along_track",))
    ref = _solve(_nlp(monkeypatch, prob, "truth", False, **kw), prob)
    comp = _nlp(monkeypatch, prob, "truth", "blocking", **kw)
    assert comp.solver.compiled == "compiled now"
    got = _solve(comp, prob)
    _same(got, ref)
    assert got[0] == [2, 2]
