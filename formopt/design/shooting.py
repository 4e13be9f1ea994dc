"""Problem type ``shooting``: initial conditions whose relative orbit closes (Keplerian models:
periodicity) or has no secular drift (J2 models: the secular along-track, radial
and cross-track terms zeroed over ``horizon_orbits``), by single or multiple shooting in the
design model (formopt.nlp.shooting); one insertion impulse at t = 0 (the velocity change).

Fields: free, objective, weights, secular, closure, integrator, nodes_per_orbit,
verify_orbits, compare_warm_start (docs/schema.md).
"""
from __future__ import annotations

import numpy as np

from ..constants import MAX_ORBITS, MAX_STEPS_PER_ORBIT
from ..fields import F
from ..io import short
from ..nlp.ipopt import build_count
from ..nlp.shooting import FREE_NAMES, SECULAR_TERMS, shooting_solver
from ..problem import Problem, finite_float
from .common import (built, check_separation, formation_length, maps_for, new_result, note_failures, say, warm_state)
from .results import AlternativeDesign, DeputyResult, DesignResult, Impulse, solver_summary
from .truth import truth_shooting, unverified

# Sweep workers on a grid start each case from the previous case's optimum (issue 11 item 3):
# the Ipopt guess is this case's analytical state plus the neighbour's residual correction
# (its optimum minus its analytical state), scaled by the ratio of the formation lengths.
# Measured on the 25 x 40 leo_shooting_trade grid (290 cases in one worker): Ipopt iterations
# 2.20 -> 1.23 per case, solve 57.5 -> 46.8 ms. The optimum is the same to the solver's
# tolerance (not bit for bit: a case's numbers then depend on the case before it).
_NEIGHBOUR = {"on": False, "last": {}}


def warm_from_neighbours(on: bool) -> None:
    """Switch the neighbour warm start of this process on or off (the sweep worker of a grid
    sweep switches it on; off forgets the stored optima)."""
    _NEIGHBOUR["on"] = bool(on)
    if not on:
        _NEIGHBOUR["last"].clear()


def _guess(nlp, k: int, analytical: np.ndarray, L: float) -> tuple[np.ndarray, bool]:
    """The Ipopt guess for deputy k: the analytical state, plus the residual of the previous
    solve of the same NLP (same structure, same deputy slot) scaled to this formation length."""
    prev = _NEIGHBOUR["last"].get((id(nlp), k)) if _NEIGHBOUR["on"] else None
    if prev is None:
        return analytical, False
    p_analytical, p_optimum, p_L = prev
    return analytical + (p_optimum - p_analytical) * (L / p_L), True


def _remember(nlp, k: int, analytical: np.ndarray, optimum: np.ndarray, L: float, ok: bool) -> None:
    if _NEIGHBOUR["on"]:
        if ok and np.all(np.isfinite(optimum)):
            _NEIGHBOUR["last"][(id(nlp), k)] = (analytical.copy(), optimum.copy(), L)
        else:   # a failed case is no neighbour to start from
            _NEIGHBOUR["last"].pop((id(nlp), k), None)


KEYS = {"free", "objective", "weights", "secular", "closure", "integrator", "nodes_per_orbit", "verify_orbits",
        "compare_warm_start"}

# the schema rows of this type's own design fields (formopt.schema, docs/schema.md)
SCHEMA: tuple = (
    F("design.free", "-", "[vx, vy, vz]", "list from x, y, z, vx, vy, vz", "shooting: components of the initial state to change"),
    F("design.objective", "-", "geometry", "geometry | insertion_dv", "shooting objective"),
    F("design.weights", "-", "1 (scaled)", "[6] positive numbers", "shooting geometry-objective weights"),
    F("design.secular", "-", "[along_track]", "list from along_track, radial, cross_track", "J2 shooting: secular terms zeroed"),
    F("design.closure", "-", "along_track", "along_track | full", "Keplerian shooting closure"),
    F("design.integrator", "-", "rk4", "rk4 | cvodes", "single-shooting integrator"),
    F("design.nodes_per_orbit", "-", "1", "integer dividing steps_per_orbit", "multiple shooting nodes"),
    F("design.verify_orbits", "chief orbits", "max(10, horizon)", f">= 2, <= {MAX_ORBITS:g}", "shooting: truth re-propagation span"),
    F("design.compare_warm_start", "-", "true", "bool", "shooting: also solve from the given (uncorrected) state"),
)
analytical_methods_apply = True


def default_horizon(keplerian: bool) -> float:
    """One orbit closes a Keplerian relative orbit; a J2 drift slope needs two."""
    return 1.0 if keplerian else 2.0


def parse(c, raw: dict, spec, ctx) -> None:
    P = "design"
    keplerian = ctx.keplerian
    for k in ("impulses", "requirement", "max_dv_mps", "epigraph"):
        if k in raw:
            c.add(f"{P}.{k}", "not used by type shooting (keeping / reconfiguration only)")
    if spec.horizon_orbits != int(spec.horizon_orbits):
        c.add(f"{P}.horizon_orbits", f"shooting needs a whole number of orbits, got {spec.horizon_orbits:g}")
    elif not keplerian and spec.horizon_orbits < 2:
        c.add(f"{P}.horizon_orbits", f"J2 models need >= 2 orbits (slope of per-orbit means), got {spec.horizon_orbits:g}")
    free = raw.get("free", list(spec.free))
    if (not isinstance(free, list) or not free or any(not isinstance(f, str) or f not in FREE_NAMES for f in free)
            or len(set(free)) != len(free)):
        c.add(f"{P}.free", f"expected a non-empty list of distinct components from {', '.join(FREE_NAMES)}, got {short(free)}")
        free = ["vy"]
    spec.free = tuple(free)
    spec.objective = c.choice(raw, "objective", P, ("geometry", "insertion_dv"), "geometry")
    if spec.objective == "insertion_dv" and any(f in ("x", "y", "z") for f in spec.free):
        c.add(f"{P}.free", f"objective insertion_dv changes velocities only, got position components in {list(spec.free)}")
    if "weights" in raw:
        w = raw["weights"]
        if not isinstance(w, list) or len(w) != 6 or any(finite_float(a) is None or a <= 0 for a in w):
            c.add(f"{P}.weights", f"expected 6 positive numbers (finite; x, y, z, vx, vy, vz), got {short(w)}")
        else:
            spec.weights = tuple(float(a) for a in w)
    sec = raw.get("secular", list(spec.secular))
    if (not isinstance(sec, list) or not sec or any(not isinstance(s, str) or s not in SECULAR_TERMS for s in sec)
            or len(set(sec)) != len(sec)):
        c.add(f"{P}.secular", f"expected a non-empty list from {', '.join(SECULAR_TERMS)}, got {short(sec)}")
    else:
        spec.secular = tuple(sec)
        if not keplerian and len(sec) > len(spec.free):
            c.add(f"{P}.secular", f"{len(sec)} secular constraints need at least as many free components, got {len(spec.free)}")
    spec.closure = c.choice(raw, "closure", P, ("along_track", "full"), "along_track")
    if spec.closure == "full" and len(spec.free) < 6:
        c.add(f"{P}.closure", "full closure (6 equations) needs all six components in design.free")
    spec.integrator = c.choice(raw, "integrator", P, ("rk4", "cvodes"), "rk4")
    if spec.integrator == "cvodes" and spec.transcription != "single":
        c.add(f"{P}.integrator", "cvodes is offered with single shooting only")
    spec.nodes_per_orbit = c.integer(raw, "nodes_per_orbit", P, lo=1, default=1, hi=MAX_STEPS_PER_ORBIT)
    spo = spec.nlp_steps_per_orbit
    if spo % spec.nodes_per_orbit:
        c.add(f"{P}.nodes_per_orbit", f"must divide steps_per_orbit ({spo}), got {spec.nodes_per_orbit}")
    spec.verify_orbits = c.number(raw, "verify_orbits", P, lo=2.0, hi=MAX_ORBITS, default=max(10.0, spec.horizon_orbits))
    spec.compare_warm_start = c.boolean(raw, "compare_warm_start", P, True)
    for k in ("target", "targets"):
        if k in raw:
            c.add(f"{P}.{k}", "not used by type shooting")


def solver_options(spec, L: float) -> dict:
    """The keyword arguments of :func:`formopt.nlp.shooting.shooting_solver` for this design."""
    return dict(horizon_orbits=int(spec.horizon_orbits), free=tuple(spec.free), objective=spec.objective,
                transcription=spec.transcription, integrator=spec.integrator, steps_per_orbit=spec.steps_per_orbit,
                nodes_per_orbit=spec.nodes_per_orbit, weights=spec.weights, secular=tuple(spec.secular),
                length_km=L, solver=spec.solver, closure=spec.closure)


def solve(problem: Problem, spec, progress, options) -> DesignResult:
    """Solve every deputy (then jointly, with ``joint``), verify in truth, and (unless joint or
    ``options.compare_warm_start`` is False) solve again from the given state to measure what the
    warm start saves."""
    maps = maps_for(problem, spec.model)
    keplerian = maps.keplerian
    L = formation_length(problem, spec)
    res = new_result(problem, spec, L)
    chief = problem.chief
    kw = solver_options(spec, L)
    joint = spec.joint and len(problem.deputies) > 1
    say(progress, f"building shooting NLP ({spec.model}, {spec.transcription} shooting, {int(spec.horizon_orbits)} orbits)")
    b0 = build_count()
    nlp = shooting_solver(maps, **kw)
    res.formulation = nlp.formulation
    res.build_s = built(nlp, b0)
    warms = [warm_state(spec.warm_start, chief, d.lvlh) for d in problem.deputies]
    res.warm_start = spec.warm_start or "none"
    res.warm_start_used = sorted({w[2] for w in warms})
    runs, results, from_neighbour = [], [], False
    for k, (d, w) in enumerate(zip(problem.deputies, warms)):
        say(progress, f"solving {d.name}" + (" (independently, to warm-start the joint solve)" if joint else ""))
        guess, used_neighbour = _guess(nlp, k, w[0], L)
        out = nlp.solve(d.lvlh, guess)
        _remember(nlp, k, w[0], out.x0_lvlh, L, out.solve.success)
        from_neighbour |= used_neighbour
        runs.append(out.solve)
        results.append((d, out, out.solve))
    if from_neighbour:
        res.warm_start_used = [f"{u}+neighbour" for u in res.warm_start_used]
    if joint:
        res.independent = {"total_dv_mps": [1e3 * float(np.linalg.norm(o.x0_lvlh[3:] - d.lvlh[3:])) for d, o, _ in results],
                           "status": [o.solve.status for _, o, _ in results]}
        say(progress, f"building the joint NLP ({len(problem.deputies)} deputies, min separation {spec.min_separation_km} km)")
        b0 = build_count()
        jnlp = shooting_solver(maps, **kw, n_deputies=len(problem.deputies), min_separation_km=spec.min_separation_km,
                               separation_samples_per_orbit=spec.separation_samples_per_orbit)
        res.build_s += built(jnlp, b0)
        outs, jres, sep = jnlp.solve_joint([d.lvlh for d in problem.deputies], [o.x0_lvlh for _, o, _ in results])
        runs = [jres]
        results = list(zip(problem.deputies, outs, [jres] * len(outs)))
        res.min_separation_model_km = sep
        res.joint = True
    compare = spec.compare_warm_start if options.compare_warm_start is None else bool(options.compare_warm_start)
    ws_cmp = []
    for (d, out, run), w in zip(results, warms):
        x0 = out.x0_lvlh
        dv = x0[3:] - d.lvlh[3:]
        # initial_lvlh is the state at t = 0 before the impulses (as for keeping): the optimized
        # position with the given velocity; the insertion impulse at t = 0 gives designed_lvlh
        say(progress, f"verifying {d.name} in truth")
        truth = truth_shooting(problem, spec, x0, keplerian, L) if options.verify else unverified()
        entry = DeputyResult(name=d.name, given_lvlh=d.lvlh.tolist(), initial_lvlh=np.concatenate([x0[:3], d.lvlh[3:]]).tolist(),
                             designed_lvlh=x0.tolist(), position_change_km=(x0[:3] - d.lvlh[:3]).tolist(),
                             impulses=[Impulse(0.0, dv)] if np.any(dv != 0) else [],
                             total_dv_mps=1e3 * float(np.linalg.norm(dv)), model_residual=out.model_residual,
                             solver=run.as_dict(), truth=truth)
        note_failures(res, d.name, run, truth)
        # the analytical design beside it
        xa, _, used = w
        entry.analytical = AlternativeDesign(
            method=used, designed_lvlh=xa.tolist(), impulses=[Impulse(0.0, xa[3:] - d.lvlh[3:])],
            total_dv_mps=1e3 * float(np.linalg.norm(xa[3:] - d.lvlh[3:])),
            truth=truth_shooting(problem, spec, xa, keplerian, L) if options.verify else unverified())
        if compare and not joint:
            cold = nlp.solve(d.lvlh, None)
            ws_cmp.append({"name": d.name, "iterations_from_given_state": cold.solve.iterations,
                           "status_from_given_state": cold.solve.status,
                           "iterations_from_warm_start": run.iterations, "warm_start": used,
                           "wall_s_from_given_state": cold.solve.wall_s, "wall_s_from_warm_start": run.wall_s})
        res.deputies.append(entry)
    if ws_cmp:
        res.warm_start_comparison = ws_cmp
    check_separation(res, spec, joint)
    res.solver = solver_summary(spec.solver, runs)
    return res


__all__ = ["KEYS", "default_horizon", "parse", "solve", "solver_options", "warm_from_neighbours"]
