"""Solve a problem's ``design:`` section: parse it, hand it to its problem type (the registry),
verify in truth; compare the optimized design with every analytical correction.

``solve_problem(problem, progress=None, *, compare_warm_start=None, verify=True)`` returns a
:class:`~formopt.design.results.DesignResult` (``to_dict()``: result.json). A run's ``status``
is "ok" only when every Ipopt solve succeeded and every truth check passed, else "failed"
(with the reasons in ``failures``). ``compare_problem`` adds the analytical-vs-optimized table.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from ..io import failure_reason, native_stderr
from ..problem import Problem
from ..truth_check import verify_in_truth
from .common import say
from .format import compare_columns, compare_heading, compare_rows, table
from .registry import problem_type, solver_of
from .results import DesignResult
from .spec import DesignSpec, parse_design


@dataclass(frozen=True)
class SolveOptions:
    """How much of a design run to do. ``compare_warm_start``: None = as the design section says
    (shooting: also solve from the given state), False = skip that second solve, True = do it;
    ``verify``: fly the designs in truth (False: the truth blocks say ``verified: false`` and no
    check can fail the run); ``workers`` / ``scheduler``: where the Monte Carlo runs of a
    receding-horizon keeping design go (formopt.executors.make_executor: local processes,
    default the number of cores; a Dask scheduler address or "local")."""

    compare_warm_start: Optional[bool] = None
    verify: bool = True
    workers: Optional[int] = None
    scheduler: Optional[str] = None


def solve_problem(problem: Problem, progress: Optional[Callable[[str], None]] = None, *,
                  compare_warm_start: Optional[bool] = None, verify: bool = True, workers: Optional[int] = None,
                  scheduler: Optional[str] = None) -> DesignResult:
    """Solve the problem's ``design:`` section and verify it in truth; returns the typed result.

    Never raises for a solver failure or a failed truth check: those give ``status: failed``
    (with ``failures``). Raises ConfigError for a malformed design section."""
    spec = parse_design(problem.sections.get("design"), problem)
    t_start = time.perf_counter()
    res = solver_of(spec).solve(problem, spec, progress,
                                        SolveOptions(compare_warm_start, bool(verify), workers, scheduler))
    res.wall_s_total = time.perf_counter() - t_start
    return res


def compare_problem(problem: Problem, progress: Optional[Callable[[str], None]] = None) -> dict:
    """Solve the problem and tabulate the analytical design against the optimized one:
    Δv, truth drift, the headline requirement residual (a number named by its key), Ipopt
    iterations, optimality gap. Returns {"problem", "type", "model", "status", "columns",
    "rows", "text", "result"} ("result": the :class:`DesignResult`, with ``analytical_methods``
    and ``comparison`` = {columns, rows}: ``result.to_dict()`` is ``formopt compare``'s
    result.json, the solve document plus those two keys)."""
    res = solve_problem(problem, progress)
    spec = parse_design(problem.sections.get("design"), problem)
    res.analytical_methods = analytical_methods(problem, spec, progress)
    doc = res.to_dict()
    cols, rows = compare_columns(doc), compare_rows(doc, res.analytical_methods)
    res.comparison = {"columns": cols, "rows": rows}
    return {"problem": doc["problem"], "type": doc["type"], "model": doc["model"], "status": doc["status"],
            "columns": list(cols), "rows": rows, "text": compare_heading(doc) + "\n" + table(cols, rows), "result": res}


def analytical_methods(problem: Problem, spec: DesignSpec, progress=None) -> dict:
    """Every analytical correction that applies, as one impulse at the epoch (formopt.corrections):
    its Δv and the secular along-track drift in truth over the verification span (shooting) or
    the horizon (keeping). Problem types without a single-impulse analytical method
    (reconfiguration: its analytical design is the model's two-impulse solution, reported as
    "analytical") give {}. Methods that cannot be applied to a deputy's state (e.g. vaddi on an
    uncentred state) are listed with the reason."""
    from ..corrections import METHODS, CorrectionError, apply

    if not problem_type(spec.type).analytical_methods_apply:
        return {}
    orbits = max(2.0, float(spec.verify_orbits or spec.horizon_orbits))
    out: dict = {}
    for d in problem.deputies:
        rows = []
        for m in METHODS:
            say(progress, f"analytical {m} for {d.name} in truth over {orbits:g} orbits")
            try:
                c = apply(m, problem.chief, d.lvlh)
            except (CorrectionError, ValueError, ArithmeticError, np.linalg.LinAlgError) as exc:
                rows.append({"method": m, "total_dv_mps": None, "truth_drift_m_per_orbit": None, "note": f"n/a: {exc}"[:60]})
                continue
            try:
                with native_stderr([]):
                    _, met = verify_in_truth(problem.chief, c.after, orbits, 60, rate=problem.frame_rate)
            except (RuntimeError, ArithmeticError) as exc:  # reported in the row, never raised
                rows.append({"method": m, "total_dv_mps": c.dv_norm_mps, "truth_drift_m_per_orbit": None,
                             "note": f"truth integration failed: {failure_reason(exc)}"[:60]})
                continue
            rows.append({"method": m, "total_dv_mps": c.dv_norm_mps,
                         "truth_drift_m_per_orbit": met["along_track_drift_m_per_orbit"], "note": f"1 impulse at t=0, {orbits:g} orbits"})
        out[d.name] = rows
    return out


__all__ = ["SolveOptions", "solve_problem", "compare_problem", "analytical_methods"]
