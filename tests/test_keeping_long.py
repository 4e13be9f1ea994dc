"""The long-horizon keeping engine (formopt.nlp.keeping_scp): the same optimum as the full
keeping NLP (formopt.nlp.keeping.ImpulsiveNLP) on the shipped 10-orbit keeping problems, to 1e-6
relative (measured: 1e-9), and its own convergence criteria."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from formopt.design import impulsive
from formopt.design import keeping as kind
from formopt.design.common import formation_length, maps_for
from formopt.design.spec import parse_design
from formopt.nlp.keeping import impulsive_solver
from formopt.nlp.keeping_scp import Box, KeepingSCP
from formopt.problem import load_problem


def _both(name, tolerance=None):
    """(ImpulsiveNLP outcome, SCP outcome) of a shipped keeping problem (optionally with another
    box tolerance: a number or three per-axis numbers)."""
    p = load_problem(f"problems/{name}.yaml")
    spec = parse_design(p.sections["design"], p)
    if tolerance is not None:
        spec = replace(spec, requirement=replace(spec.requirement, tolerance_km=tolerance))
    maps = maps_for(p, spec.model)
    L = formation_length(p, spec)
    nlp = impulsive_solver(maps, **impulsive.solver_options(spec, L))
    d = p.deputies[0]
    a = kind.analytical(p, spec, maps, nlp.parts[0], d.lvlh, spec.targets.get(d.name))
    g, _ = impulsive.impulse_guess(spec.impulses, [(i.t_s, i.dv_kms) for i in a.impulses], p.chief.period)
    outs, run, _ = nlp.solve([d.lvlh], [g], [None], [a.reference], [None])
    assert run.success
    req = spec.requirement
    box = term = None
    if req.type == "box":
        box = Box(req.tolerance_km, req.samples_per_orbit,
                  req.from_orbits if req.from_orbits is not None else max(spec.impulses.times_orbits))
    elif req.type == "no_drift":
        term = ("no_drift", nlp.parts[0].drift_orbits())
    scp = KeepingSCP(maps, spec.horizon_orbits, spec.impulses.times_orbits, box=box, terminal=term,
                     steps_per_orbit=spec.nlp_steps_per_orbit, length_km=L)
    ref = scp.coast_reference(a.reference) if box is not None else None
    r = scp.solve(d.lvlh, g, ref_positions=ref)
    return outs[0], r


def test_scp_equals_full_nlp_truth_no_drift():
    """keeping_truth_10orbits (J2 truth, no drift after two impulses): same optimum, same impulses."""
    o, r = _both("keeping_truth_10orbits")
    assert r.success and r.max_defect_km < 1e-9
    assert abs(r.total_dv_kms - o.total_dv_kms) <= 1e-6 * o.total_dv_kms
    assert np.max(np.abs(r.dv_kms - o.dv_kms)) <= 1e-6 * o.total_dv_kms
    assert abs(r.terminal_residual) < 1e-9  # km per orbit: the linearized drift constraint holds in the model
    assert 2 <= r.iterations <= 6


def test_scp_equals_full_nlp_hcw_box_sphere():
    """keeping_box_hcw (a scalar tolerance: the 3-D distance, a convex quadratic row)."""
    o, r = _both("keeping_box_hcw")
    assert r.success
    assert abs(r.total_dv_kms - o.total_dv_kms) <= 1e-6 * o.total_dv_kms
    err = np.linalg.norm(r.sample_r_km - r.reference_r_km, axis=1)
    assert err.max() <= 0.015 * (1 + 1e-6) and err.max() >= 0.015 * (1 - 1e-4)  # active, not slack


def test_scp_equals_full_nlp_hcw_box_per_axis():
    """The same problem with a per-axis box (radial 5 m, along-track 20 m, cross-track 5 m):
    linear rows in both formulations; the per-axis optimum differs from the sphere's."""
    tol = (0.005, 0.020, 0.005)
    o, r = _both("keeping_box_hcw", tolerance=tol)
    assert r.success
    assert abs(r.total_dv_kms - o.total_dv_kms) <= 1e-6 * o.total_dv_kms
    dev = np.abs(r.sample_r_km - r.reference_r_km)
    assert np.all(dev <= np.array(tol) * (1 + 1e-6))
    assert np.max(dev / np.array(tol)) >= 1 - 1e-4  # some axis is active
    _, rs = _both("keeping_box_hcw")
    assert abs(r.total_dv_kms - rs.total_dv_kms) > 1e-3 * rs.total_dv_kms


def test_scp_rejects_bad_times():
    p = load_problem("problems/keeping_box_hcw.yaml")
    maps = maps_for(p, "hcw")
    with pytest.raises(ValueError, match="increasing"):
        KeepingSCP(maps, 3.0, [0.5, 0.5])
