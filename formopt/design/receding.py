"""Receding-horizon keeping (``design.mode: receding``): plan, execute with errors, navigate, replan.

The keeping problem of :mod:`formopt.design.keeping` (requirement ``box``, a fixed or periodic
impulse schedule) is not solved once over the horizon: a spacecraft cannot fly a 90-day plan open
loop, its manoeuvres are executed with errors and its state is known to its navigation error.
One *run* of the closed loop, per deputy (``design.receding``):

1. at t_k (t_0 = 0) plan over ``plan_orbits`` with the long-keeping engine
   (:class:`formopt.nlp.keeping_scp.KeepingSCP`, truth flow), from the *estimated* LVLH state,
   about the chief's truth state at t_k, with the impulses of the design's schedule that fall in
   [t_k, t_k + plan) and the box about the same reference curve as the one-NLP plan (the
   reference is a function of absolute time; a coasting reference is flown once in truth and
   interpolated, formopt.design.closed_loop.reference_curve). The box is soft (an exact L1 penalty of
   ``violation_cost_mps_per_m`` of Δv per metre of violation per sample, default 1 m/s per m,
   Box.soft_per_km): after errors the estimate
   may start outside it, and the plan then returns as fast as the penalty is worth;
2. execute the plan's impulses in [t_k, t_k + ``execute_orbits``) in truth with the drawn
   execution errors (closed_loop.executed_impulse);
3. the true state at t_k+1 is what truth gives; the estimate is it plus the drawn navigation
   error (closed_loop.navigation_estimate); replan (the previous plan is the next warm start).

Errors and flights: :mod:`formopt.design.closed_loop` (one run).

``runs`` Monte Carlo runs go to the sweep executors (formopt.executors: a local process
pool by default, Dask with a scheduler); with all errors zero every run is the same and one is
flown. Reported per deputy: ``total_dv_mps`` (mean over runs of the executed Δv),
``dv_per_day_mps`` {mean, p95}, ``dv_per_year_mps`` (the mean), ``box_error_km`` per axis
{rms (over every flown sample of every run), max (over the runs), p95 (of the runs' maxima)},
``box_exceedance_fraction`` (of the flown samples outside the box), and ``runs`` (one entry
each: executed impulses, Δv, per-axis rms / max, the per-orbit error envelope, cycle counts).
``truth.passed``: every run flown to the horizon (a plan that did not converge in its SCP
iterations is still executed, as an operator would, and counted in ``cycles_not_converged``),
and with zero errors also the box and the passive-safety bound held in truth (max error <=
tolerance + truth_check.position_km): with errors, staying in the box is a distribution, not a
check.
"""
from __future__ import annotations

import time
from typing import Optional

import numpy as np

from ..problem import Problem
from .closed_loop import AXES, RecedingSpec, box_of, run_deputy
from .references import deputy_reference, reference_curve

CALL = "formopt.design.receding:run_payload"   # the Monte Carlo case function (formopt.executors)


def summarize_runs(runs: list, days: float) -> dict:
    """The deputy's distribution over its runs (module docstring). Runs that failed are left out
    of the statistics (and named in the failures)."""
    ok = [r for r in runs if r.get("status") == "ok"]
    if not ok:
        return {"total_dv_mps": None, "dv_per_day_mps": {"mean": None, "p95": None}, "dv_per_year_mps": None,
                "box_error_km": None, "box_exceedance_fraction": None, "runs_ok": 0}
    dv = np.array([r["total_dv_mps"] for r in ok])
    per_day = dv / days
    box = {}
    for a in AXES:
        n = np.array([r["samples"] for r in ok], float)
        ms = np.array([r["box_error_km"][a]["rms"] ** 2 for r in ok])
        mx = np.array([r["box_error_km"][a]["max"] for r in ok])
        box[a] = {"rms": float(np.sqrt(np.sum(ms * n) / np.sum(n))), "max": float(mx.max()),
                  "p95": float(np.percentile(mx, 95))}
    frac = np.array([r["box_exceedance_fraction"] for r in ok])
    n = np.array([r["samples"] for r in ok], float)
    return {"total_dv_mps": float(dv.mean()), "dv_per_day_mps": {"mean": float(per_day.mean()),
                                                                 "p95": float(np.percentile(per_day, 95))},
            "dv_per_year_mps": float(per_day.mean() * 365.25), "box_error_km": box,
            "box_exceedance_fraction": float(np.sum(frac * n) / np.sum(n)), "runs_ok": len(ok)}


def judge(deputy: str, stats: dict, runs: list, tol, pos_tol: float, zero_errors: bool, min_rn: Optional[float]) -> list:
    """The failures of a deputy's receding result (module docstring: failed runs; with zero
    errors also the box and the passive-safety bound in truth); [] = passed."""
    failed = [r for r in runs if r.get("status") != "ok"]
    bad = []
    if failed:   # one line however many runs failed: the count and the first reason
        r = failed[0]
        bad.append(f"{deputy}: {len(failed)} of {len(runs)} receding run(s) failed; run {r['run']}: {r.get('error') or 'failed'}")
    ok = [r for r in runs if r.get("status") == "ok"]
    if not ok:
        return bad or [f"{deputy}: no receding run flown"]
    if zero_errors:
        if isinstance(tol, dict):
            mx = np.array([stats["box_error_km"][a]["max"] for a in AXES])
            if np.any(mx > np.array([tol[a] for a in AXES]) + pos_tol):
                bad.append(f"{deputy}: with zero errors the box was not held in truth (max error per axis "
                           + ", ".join(f"{1e3 * v:.4g} m" for v in mx) + ")")
        else:
            worst = max(float(np.max(np.linalg.norm(np.column_stack([r["box_error_envelope"][f"{a}_km"] for a in AXES]), axis=1)))
                        for r in ok if r.get("box_error_envelope"))
            if worst > float(tol) + pos_tol:   # (the envelope's per-axis maxima: an upper bound of the 3-D error)
                bad.append(f"{deputy}: with zero errors the box was not held in truth (max error {1e3 * worst:.4g} m)")
        rn = min(r["min_rn_separation_km"] for r in ok if r.get("min_rn_separation_km") is not None)
        if min_rn and rn < min_rn - pos_tol:
            bad.append(f"{deputy}: radial/cross-track distance {rn:.6g} km < min_rn_separation_km {min_rn:g}")
    return bad


# =========================================================================== the Monte Carlo and the result
def deputy_curves(problem: Problem, spec) -> list:
    """Per deputy (its Reference, its curve in absolute time): requirement.reference, or the warm
    start's corrected state (formopt.design.keeping.analytical), as the one plan keeps to."""
    from .common import maps_for
    from .keeping import analytical

    maps0 = maps_for(problem, spec.model)
    out = []
    for d in problem.deputies:
        tgt = spec.targets.get(d.name)
        ref = deputy_reference(problem, spec, d, analytical(problem, spec, maps0, None, d.lvlh, tgt), tgt)
        out.append((ref, reference_curve(problem, ref, spec.horizon_orbits * problem.chief.period)))
    return out


def run_payload(payload: dict) -> dict:
    """One Monte Carlo case on an executor (formopt.executors; CALL): run ``run`` of every deputy
    of the problem mapping; returns {index, key, status, runs: [run dicts per deputy]}, or an
    "error" record with the one-line reason (a problem that no longer parses, a crash)."""
    from ..problem import problem_from_mapping
    from .spec import parse_design

    try:
        problem = problem_from_mapping(payload["problem"], payload.get("base_source"))
        spec = parse_design(problem.sections.get("design"), problem)
        curves = [c for _, c in deputy_curves(problem, spec)]
        runs = [run_deputy(problem, spec, i, int(payload["run"]), curves[i]) for i in range(len(problem.deputies))]
    except Exception as exc:  # noqa: BLE001 - a run must never take the pool down
        return {"index": payload["index"], "key": payload["key"], "status": "error",
                "error": f"{type(exc).__name__}: {' '.join(str(exc).split())}"[:500]}
    return {"index": payload["index"], "key": payload["key"], "status": "ok", "runs": runs}


def _all_runs(problem: Problem, spec, progress, options, curves) -> tuple[list, str]:
    """[[run dict per deputy] per run], where they ran: in this process for one run (or workers=1),
    else on the sweep executor of options.workers / options.scheduler."""
    from .common import say

    rs: RecedingSpec = spec.receding
    n = 1 if rs.errors.zero else rs.runs
    workers = getattr(options, "workers", None)
    scheduler = getattr(options, "scheduler", None)
    if n == 1 or (workers == 1 and not scheduler):
        out = []
        for r in range(n):
            out.append([run_deputy(problem, spec, i, r, curve=curves[i], progress=progress) for i in range(len(problem.deputies))])
            say(progress, f"run {r + 1} of {n} done")
        return out, "this process"
    from ..executors import make_executor

    ex = make_executor(CALL, workers, scheduler)
    where = ex.description
    say(progress, f"{n} Monte Carlo runs on {where}")
    results: dict = {}
    src = str(problem.source) if problem.source is not None else None
    try:
        for r in range(n):
            ex.submit({"index": r, "key": f"run{r}", "problem": problem.raw, "base_source": src, "run": r})
        while len(results) < n:
            got = ex.next_result(0.5)
            if got is None:
                continue
            payload, rec = got
            r = payload["run"]
            if rec.get("status") != "ok" or "runs" not in rec:
                err = rec.get("error") or "worker failed"
                results[r] = [{"run": r, "deputy": d.name, "status": "failed", "error": err, "total_dv_mps": None,
                               "samples": 0} for d in problem.deputies]
            else:
                results[r] = rec["runs"]
            say(progress, f"run {len(results)} of {n} done")
    finally:
        ex.close(cancel=len(results) < n)
    return [results[r] for r in range(n)], where


def solve(problem: Problem, spec, progress, options):
    """``design.mode: receding`` (module docstring): the runs, their distribution per deputy and
    the result document (a keeping document: per deputy the first run's executed impulses, the
    mean Δv, the receding statistics and every run)."""
    from .common import formation_length, maps_for, new_result, say, tolerances
    from .references import REFERENCE_SAMPLES_PER_ORBIT as REF_SPO
    from .results import DeputyResult, Impulse, TruthResult

    t0 = time.perf_counter()
    chief = problem.chief
    T = chief.period
    H = spec.horizon_orbits
    L = formation_length(problem, spec)
    res = new_result(problem, spec, L)
    res.warm_start = "none"
    maps0 = maps_for(problem, spec.model)
    pairs = deputy_curves(problem, spec)
    refs, curves = [p[0] for p in pairs], [p[1] for p in pairs]
    runs, where = _all_runs(problem, spec, progress, options, curves)
    days = H * T / 86400.0
    _, pos_tol = tolerances(spec, L)
    rs: RecedingSpec = spec.receding
    for i, (d, ref, curve) in enumerate(zip(problem.deputies, refs, curves)):
        mine = [rr[i] for rr in runs]
        st = summarize_runs(mine, days)
        first = mine[0]
        failed = [r for r in mine if r.get("status") != "ok"]
        tol = first.get("tolerance_km")
        box = st["box_error_km"]
        bad = judge(d.name, st, mine, tol, pos_tol, rs.errors.zero, spec.min_rn_separation_km)
        res.failures += bad
        passed = not bad
        ok = [r for r in mine if r.get("status") == "ok"]
        flown = {}
        if ok:
            flown = {"max_box_error_km": {a: box[a]["max"] for a in AXES},
                     "min_rn_separation_km": float(min(r["min_rn_separation_km"] for r in ok)),
                     "min_separation_km": float(min(r["min_separation_km"] for r in ok)),
                     "box_error_envelope": ok[0].get("box_error_envelope")}
        truth = (TruthResult(kind="flight", passed=passed, tolerances={"position_km": pos_tol},
                             requirement_residual={"max_box_error_km": flown.get("max_box_error_km"), "tolerance_km": tol,
                                                   "box_exceedance_fraction": st["box_exceedance_fraction"]},
                             propagation_method="sc10 arcs (formopt.flight.coast_rows)", flown=flown)
                 if ok else TruthResult(kind="failed", passed=False, tolerances={"position_km": pos_tol},
                                        error=first.get("error") or "every run failed"))
        imps = [Impulse(float(p["t_s"]), 1e-3 * np.asarray(p["dv_mps"], float), float(p["t_s"]) / T)
                for p in first.get("impulses", [])]
        solver = {"status": "Solve_Succeeded" if not failed else "Receding_Run_Failed", "success": not failed,
                  "engine": "scp", "mode": "receding", "iterations": int(sum(r.get("scp_iterations", 0) for r in mine)),
                  "cycles": int(sum(r.get("cycles", 0) for r in mine)),
                  "cycles_not_converged": int(sum(r.get("cycles_not_converged", 0) for r in mine)),
                  "wall_s": float(sum(r.get("wall_s", 0.0) for r in mine))}
        entry = DeputyResult(name=d.name, initial_lvlh=d.lvlh.tolist(), impulses=imps,
                             total_dv_mps=st["total_dv_mps"] if st["total_dv_mps"] is not None else float("nan"),
                             solver=solver, truth=truth)
        n_ref = int(np.ceil(REF_SPO * H)) + 1
        t_ref = np.linspace(0.0, H * T, n_ref)
        blk = {"engine": "scp", "mode": "receding", "dv_per_year_mps": st["dv_per_year_mps"],
               "dv_per_day_mps": st["dv_per_day_mps"], "box_error_km": st["box_error_km"],
               "box_exceedance_fraction": st["box_exceedance_fraction"], "tolerance_km": tol,
               "reference_lvlh": {"t_s": t_ref.tolist(), "r_km": np.asarray(curve(t_ref), float).tolist(), "kind": ref.kind,
                                  **ref.info, **({"coast_lvlh": np.asarray(ref.state, float).tolist()}
                                                 if ref.curve is None else {})},
               "box_from_s": float(box_of(spec, curve, T)[1]),
               "runs": mine}
        if not maps0.keplerian and st["total_dv_mps"] is not None:
            from ..keeping_bound import bound_report

            tgt = spec.targets.get(d.name)
            req = spec.requirement
            x_ref = np.asarray(tgt if (req.reference == "target" and tgt is not None) else d.lvlh, float)
            tl = tuple(tol[a] for a in AXES) if isinstance(tol, dict) else tol
            blk["dv_per_year_lower_bound"] = bound_report(chief, x_ref, H * T, tl, 1e-3 * st["total_dv_mps"],
                                                          problem.frame_rate)
        entry.keeping = blk
        res.deputies.append(entry)
    res.receding = {**rs.as_dict(), "runs_flown": len(runs), "executor": where,
                    "note": ("all errors zero: every run is the same, one flown" if rs.errors.zero and rs.runs > 1 else "")}
    res.formulation = (f"receding horizon: plan {rs.plan_orbits:g} orbits, execute {rs.execute_orbits:g}, replan "
                       f"from the estimated state to the horizon; each plan: minimum total dv over the schedule's "
                       f"impulses in the window (formopt.nlp.keeping_scp, SOCP subproblems); {len(runs)} run(s)")
    res.solver = {"name": "scp (receding horizon)", "status": "Solve_Succeeded" if not res.failures else "failed",
                  "success": not res.failures, "iterations": int(sum(x.solver["iterations"] for x in res.deputies)),
                  "wall_s": float(sum(x.solver["wall_s"] for x in res.deputies)), "solves": int(sum(x.solver["cycles"] for x in res.deputies)),
                  "runs": []}
    res.build_s = 0.0
    say(progress, f"receding horizon: {len(runs)} run(s) in {time.perf_counter() - t0:.1f} s")
    return res


__all__ = ["CALL", "summarize_runs", "judge", "deputy_curves", "run_payload", "solve"]
