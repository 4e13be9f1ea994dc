"""Exact NLP derivatives from compiled forward sensitivities (formopt.nlp.taylor).

Numbers asserted, each against something formopt.nlp.taylor did not compute:
- the kernel chain's LVLH samples and quadratures equal the segment maps' (formopt.nlp.segments,
  CasADi's virtual machine) to round-off, for every state layout (lvlh, th in true anomaly,
  lvlh + chief polar, the ECI pair);
- grad_f, jac_g and hess_lag handed to Ipopt equal the ones CasADi derives from the segment
  transcription of the same shooting NLP to 1e-10 relative (truth and th);
- the shooting NLP solved both ways takes the same Ipopt iterations to the same optimum (1e-12
  of the decision scales L and n L): one deputy (truth, 3 free), closure ``full`` (6 free, exact Hessian) and a joint NLP
  of two deputies with separation constraints.
"""
from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from formopt import jit
from formopt.design.common import maps_for
from formopt.nlp import ipopt, segments, taylor
from formopt.nlp.shooting import ShootingNLP

needs_cc = pytest.mark.skipif(not taylor.available(), reason="no C compiler (or FORMOPT_JIT=0)")


def _config(derivatives):
    cfg = ipopt.load_solver_config("solver_ipopt")
    cfg.expand = False
    cfg.derivatives = derivatives
    return cfg


def _nlp(monkeypatch, maps, derivatives, **kw):
    import formopt.nlp.shooting as S

    cfg = _config(derivatives)
    monkeypatch.setattr(S, "load_solver_config", lambda name: cfg)
    return ShootingNLP(maps, **kw)


@needs_cc
@pytest.mark.parametrize("model", ["hcw", "th", "nonlinear", "truth"])
def test_kernel_chain_equals_segment_maps(ginn, model):
    maps = maps_for(ginn, model)
    cp = maps.cp_sym
    c = maps.chief_values(cp)
    z = ca.MX.sym("z", 2)
    xg = ca.MX.sym("xg", 6)
    x0_of = lambda zz: maps.to_model(xg + ca.vertcat(0, 0, 0, zz[0] * 1e-3, zz[1] * 1e-3, 0), c.s0, par=cp)
    spo, N = 40, 3
    _, Lc, Qc = segments.chain(maps, spo // 2, 2 * N)(x0_of(z), c.p, cp, c.s0, c.Ts / 2)
    L0, Q0, _, _ = taylor.sampled(maps, x0_of, z, z, cp, c.p, c.s0, c.Ts / spo, N * spo,
                                  [spo // 2 * (k + 1) for k in range(2 * N)], 0)
    args = [np.array([0.3, -0.2]), ginn.deputies[0].lvlh, maps.cp_values()]
    ref = ca.Function("ref", [z, xg, cp], [Lc, Qc])(*args)
    got = ca.Function("got", [z, xg, cp], [L0, Q0])(*args)
    for a, b in zip(ref, got):
        a, b = np.array(a), np.array(b)
        assert np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(a))


@needs_cc
@pytest.mark.parametrize("model", ["truth", "th"])
def test_derivatives_equal_casadi(ginn, model, monkeypatch):
    maps = maps_for(ginn, model)
    kw = dict(horizon_orbits=2, free=("vx", "vy", "vz"), steps_per_orbit=60, length_km=10.0)
    ref = _nlp(monkeypatch, maps, "casadi", **kw)
    tay = _nlp(monkeypatch, maps, "taylor", **kw)
    assert ref.derivatives == "casadi" and tay.derivatives == "taylor"
    assert tay.solver.compiled == "taylor kernels"
    p = ref.parameters([ginn.deputies[0].lvlh])
    rng = np.random.default_rng(4)
    for _ in range(3):
        _same_oracles(ref, tay, rng.normal(size=3) * 0.3, p, rng, 1e-10, ("nlp_grad_f", "nlp_jac_g", "nlp_hess_l"))


def _same_oracles(ref, tay, x, p, rng, rtol: float, names=("nlp_g", "nlp_grad_f", "nlp_jac_g", "nlp_hess_l")):
    """The two NLPs' oracle Functions (nlpsol's) give the same outputs at x to rtol of their largest
    entry (the Hessian with objective factor 0.7 and random multipliers)."""
    lam = rng.normal(size=ref.solver.ng)
    for name in names:
        extra = [0.7, lam] if name == "nlp_hess_l" else []
        a = ref.solver.solver.get_function(name)(x, p, *extra)
        b = tay.solver.solver.get_function(name)(x, p, *extra)
        a = a if isinstance(a, (list, tuple)) else [a]
        b = b if isinstance(b, (list, tuple)) else [b]
        for u, v in zip(a, b):
            u, v = np.array(ca.densify(u)), np.array(ca.densify(v))
            assert u.shape == v.shape
            assert np.max(np.abs(u - v)) <= rtol * max(np.max(np.abs(u)), 1e-300), (name, np.max(np.abs(u - v)))


def _same_solutions(ref, tay, states):
    a = ref.solve_joint(states, [None] * len(states))
    b = tay.solve_joint(states, [None] * len(states))
    assert a[1].success and b[1].success
    assert a[1].iterations == b[1].iterations
    for oa, ob in zip(a[0], b[0]):  # in the NLP's units (positions / L, velocities / (n L))
        dev = np.max(np.abs(oa.x0_lvlh - ob.x0_lvlh) / ref.sc)
        print(f"max scaled difference of the optima: {dev:.2e}")
        assert dev < 1e-12
    return a, b


@needs_cc
def test_truth_shooting_same_iterates(ginn, monkeypatch):
    maps = maps_for(ginn, "truth")
    kw = dict(horizon_orbits=2, free=("vx", "vy", "vz"), steps_per_orbit=200, length_km=10.0)
    ref = _nlp(monkeypatch, maps, "casadi", **kw)
    tay = _nlp(monkeypatch, maps, "auto", **kw)
    assert tay.derivatives == "taylor"
    for d in ginn.deputies:
        _same_solutions(ref, tay, [d.lvlh])


@needs_cc
def test_closure_full_and_joint_same_iterates(ginn, monkeypatch):
    maps = maps_for(ginn, "hcw")
    kw = dict(horizon_orbits=1, free=("x", "y", "z", "vx", "vy", "vz"), closure="full", steps_per_orbit=40,
              length_km=10.0)
    _same_solutions(_nlp(monkeypatch, maps, "casadi", **kw), _nlp(monkeypatch, maps, "taylor", **kw),
                    [ginn.deputies[0].lvlh])
    maps = maps_for(ginn, "truth")
    kw = dict(horizon_orbits=2, free=("vy", "vz"), steps_per_orbit=100, length_km=10.0, n_deputies=2,
              min_separation_km=0.5, separation_samples_per_orbit=10)
    ref = _nlp(monkeypatch, maps, "casadi", **kw)
    tay = _nlp(monkeypatch, maps, "taylor", **kw)
    assert tay.n_sep == ref.n_sep > 0
    _same_solutions(ref, tay, [d.lvlh for d in ginn.deputies])


def test_falls_back_without_compiling(ginn, monkeypatch):
    monkeypatch.setenv("FORMOPT_JIT", "0")
    nlp = _nlp(monkeypatch, maps_for(ginn, "hcw"), "auto", horizon_orbits=1, free=("vy",), steps_per_orbit=20)
    assert nlp.derivatives == "casadi" and nlp.solver.compiled == "no"
    with pytest.raises(ValueError, match="derivatives: taylor needs single-shooting"):
        _nlp(monkeypatch, maps_for(ginn, "hcw"), "taylor", horizon_orbits=1, free=("vy",), steps_per_orbit=20,
             transcription="multiple", nodes_per_orbit=2)


def test_config_field_checked(tmp_path):
    assert ipopt.load_solver_config("solver_ipopt").derivatives == "auto"
    bad = tmp_path / "solver_bad.yaml"
    bad.write_text("name: bad\nderivatives: finite_differences\n")
    with pytest.raises(ipopt.ConfigError, match="derivatives: expected one of auto, casadi, taylor"):
        ipopt.load_solver_config(str(bad))


@needs_cc
def test_kernels_loaded_from_disk_by_a_later_process(ginn, tmp_path, monkeypatch):
    monkeypatch.setenv("FORMOPT_CACHE_DIR", str(tmp_path))
    maps = maps_for(ginn, "hcw")
    taylor._CACHE.clear()
    jit._LOADED.clear()
    _nlp(monkeypatch, maps, "taylor", horizon_orbits=1, free=("vx", "vy"), steps_per_orbit=20)
    libs = sorted(p.name for p in tmp_path.iterdir())
    assert len(libs) == 3 and all(n.startswith("taylor") and jit.is_own_file(n) for n in libs)  # orders 0, 1, 2
    stamps = {p.name: p.stat().st_mtime_ns for p in tmp_path.iterdir()}
    taylor._CACHE.clear()
    jit._LOADED.clear()
    _nlp(monkeypatch, maps, "taylor", horizon_orbits=1, free=("vx", "vy"), steps_per_orbit=20)
    assert sorted(p.name for p in tmp_path.iterdir()) == libs  # found by name: nothing rebuilt
    assert all(tmp_path.joinpath(n).stat().st_size > 0 for n in stamps)


# --------------------------------------------------------------------------- impulsive NLPs (keeping, reconfiguration)
def _impulsive(monkeypatch, maps, derivatives, **kw):
    import formopt.nlp.keeping as K

    cfg = _config(derivatives)
    monkeypatch.setattr(K, "load_solver_config", lambda name: cfg)
    return K.ImpulsiveNLP(maps, **kw)


def _impulsive_cases(ginn):
    from formopt.nlp.keeping import ImpulsePlan, Requirement

    d0, d1 = (np.asarray(d.lvlh, float) for d in ginn.deputies)
    two = ImpulsePlan(count=2, times_orbits=[0.0, 0.5])
    return {
        "no_drift truth": ("truth", dict(kind="keeping", horizon_orbits=3, plan=two, requirement=Requirement("no_drift", drift_orbits=2),
                                         steps_per_orbit=40), [d0], None, None),
        "box nonlinear": ("nonlinear", dict(kind="keeping", horizon_orbits=2, plan=ImpulsePlan(count=1, times_orbits=[0.25]),
                                            requirement=Requirement("box", tolerance_km=(0.05, 0.2, 0.05), samples_per_orbit=8),
                                            steps_per_orbit=40), [d0], None, [d0 * 1.01]),
        "energy nonlinear": ("nonlinear", dict(kind="keeping", horizon_orbits=1, plan=two, requirement=Requirement("energy_match"),
                                               steps_per_orbit=40), [d0], None, None),
        "reconfiguration truth": ("truth", dict(kind="reconfiguration", horizon_orbits=1, plan=two,
                                                requirement=Requirement("no_drift"), steps_per_orbit=40), [d0], [d1], None),
        "joint separation hcw": ("hcw", dict(kind="reconfiguration", horizon_orbits=1, plan=ImpulsePlan(count=2, times_orbits=[0.0, 0.6]),
                                             requirement=Requirement("no_drift"), steps_per_orbit=40, n_deputies=2,
                                             min_separation_km=0.5, separation_samples_per_orbit=10),
                                 [d0, d1], [d1, d0], None),
    }


@needs_cc
@pytest.mark.parametrize("case", ["no_drift truth", "box nonlinear", "energy nonlinear", "reconfiguration truth",
                                  "joint separation hcw"])
def test_impulsive_derivatives_equal_casadi(ginn, monkeypatch, case):
    model, kw, given, targets, refs = _impulsive_cases(ginn)[case]
    maps = maps_for(ginn, model)
    ref = _impulsive(monkeypatch, maps, "casadi", length_km=10.0, **kw)
    tay = _impulsive(monkeypatch, maps, "taylor", length_km=10.0, **kw)
    assert ref.derivatives == "casadi" and tay.derivatives == "taylor" and ref.n_sep == tay.n_sep
    n = len(ref.parts)
    pv0 = np.concatenate([p.parameters(given[i], (targets or [None] * n)[i], (refs or [None] * n)[i])
                          for i, p in enumerate(ref.parts)])
    p = ref._pv(pv0, 1e-6)
    rng = np.random.default_rng(7)
    nx = int(ref._x.numel())
    for _ in range(2):
        _same_oracles(ref, tay, rng.normal(size=nx) * 0.5, p, rng, 1e-9)


@needs_cc
def test_keeping_truth_same_optimum(ginn, monkeypatch):
    """problems/keeping_truth_10orbits.yaml's NLP (2 impulses, no drift over 2 orbits, 200 steps per
    orbit): the same total Δv both ways (Ipopt tol 1e-10 on a smoothed epigraph)."""
    from formopt.nlp.keeping import ImpulsePlan, Requirement

    maps = maps_for(ginn, "truth")
    x0 = np.array([5.02, 0.0, 10.0, 0.0, -0.00881341416, 0.0])
    kw = dict(kind="keeping", horizon_orbits=10, plan=ImpulsePlan(count=2, times_orbits=[0.0, 0.5]),
              requirement=Requirement("no_drift", drift_orbits=2), steps_per_orbit=200, length_km=11.18)
    out = [_impulsive(monkeypatch, maps, d, **kw).solve([x0], [np.zeros((2, 3))]) for d in ("casadi", "taylor")]
    (oa,), ra, _ = out[0]
    (ob,), rb, _ = out[1]
    assert ra.success and rb.success
    print(f"total dv {oa.total_dv_kms * 1e6:.9f} / {ob.total_dv_kms * 1e6:.9f} mm/s, iterations {ra.iterations} / {rb.iterations}")
    assert abs(ob.total_dv_kms / oa.total_dv_kms - 1) < 1e-8
    assert np.max(np.abs(ob.dv_kms - oa.dv_kms)) < 1e-8 * oa.total_dv_kms
