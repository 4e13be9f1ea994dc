"""The four things a problem can be run through, as library calls: propagate, correct, solve, compare.

The CLI (``formopt propagate | correct | solve | compare``) and the sweep runner
(:mod:`formopt.sweep`) both call these, so a sweep case computes exactly what the matching
command prints. Each returns plain data (numbers, lists, dicts; the propagate/correct calls also
hand back the :class:`~formopt.propagate.Trajectory` objects their figures need).

``run_task(problem, task, options)`` is the one entry point of a sweep case: it returns a
JSON-ready result document whose fields the sweep's ``metrics`` paths point into.
"""
from __future__ import annotations

from typing import Callable, Optional

import numpy as np

from .constants import ConfigError
from .metrics import max_axis_error
from .models import MODEL_NAMES, get_model
from .problem import Problem
from .propagate import Trajectory, propagate
from .verify import th_nominal_drift, trajectory_metrics

TASKS = ("propagate", "correct", "solve", "compare")
PROPAGATE_METHODS = ("auto", "integrate", "analytic", "fast")
CORRECT_METHODS = ("hcw", "vaddi", "ss", "ss2", "th", "sengupta", "energy")
METRIC_KEYS = ("along_track_drift_m_per_orbit", "along_track_drift_m_per_orbit_at_periods", "drift_index_km",
               "drift_index_pct", "sma_difference_m", "drift_index_th_nominal_km", "drift_index_th_nominal_pct")


def model_for(problem: Problem, name: str):
    """The named model, with the problem's LVLH frame rate for truth."""
    if name not in MODEL_NAMES:
        raise ConfigError(f"--model: unknown model {name!r} (known: {', '.join(MODEL_NAMES)})")
    return get_model(name, rate=problem.frame_rate) if name == "truth" else get_model(name)


# --------------------------------------------------------------------------- propagate
def deputy_metrics(tr, problem: Problem, d) -> dict:
    """The propagate task's metrics of one deputy's trajectory (drift, drift index, final state;
    with a th_geometry deputy also the drift index against its TH nominal)."""
    metrics = trajectory_metrics(tr, problem.chief)
    if d.th_params is not None:
        metrics.update(th_nominal_drift(tr, problem.chief, d.rho0_km, d.th_params))
    return metrics


def run_propagate(problem: Problem, model_name: str, orbits: float, samples: int, method: str = "auto",
                  reference: Optional[str] = None, progress: Optional[Callable] = None) -> dict:
    """Propagate every deputy; with ``reference`` (a model name) also the per-axis max error of
    ``model`` against ``reference`` at the same instants (e.g. --model truth --reference hcw:
    the thesis' "model errors from truth" figures). ``method``: auto | integrate | analytic
    (:func:`formopt.propagate.propagate`) or fast (truth only: the compiled Stoermer-Cowell
    propagator of :mod:`formopt.fastprop`, ~1 mm relative accuracy target, 10-30x faster)."""
    if orbits <= 0:
        raise ConfigError(f"--orbits: expected > 0, got {orbits}")
    if samples < 4:
        raise ConfigError(f"--samples: expected an integer >= 4, got {samples}")
    if method not in PROPAGATE_METHODS:
        raise ConfigError(f"--method: expected one of {', '.join(PROPAGATE_METHODS)}, got {method!r}")
    model = model_for(problem, model_name)
    if method == "fast" and model.name != "truth":
        raise ConfigError(f"--method fast: only for the truth model, not {model.name!r}")
    ref_model = model_for(problem, reference) if reference else None
    deps = []
    for k, d in enumerate(problem.deputies):
        if progress:
            progress(f"propagating {d.name} in {model.name} ({k + 1}/{len(problem.deputies)})")
        if method == "fast":
            from .fastprop import propagate_truth

            tr = propagate_truth(problem.chief, d.lvlh, orbits, int(round(orbits * samples)) + 1, rate=problem.frame_rate)
        else:
            tr = propagate(model, problem.chief, d.lvlh, orbits, samples, method=method)
        metrics = deputy_metrics(tr, problem, d)
        entry = {"name": d.name, "traj": tr, "metrics": metrics, "reference_traj": None}
        if ref_model is not None:
            rt = propagate(ref_model, problem.chief, d.lvlh, t_s=tr.t, method="auto")
            metrics["reference_model"] = ref_model.name
            metrics["max_error_vs_reference_km"] = max_axis_error(tr.lvlh, rt.lvlh).tolist()
            entry["reference_traj"] = rt
        deps.append(entry)
    return {"problem": problem.name, "model": model.name, "model_description": model.describe(),
            "orbits": orbits, "samples_per_orbit": samples, "deputies": deps}


def run_propagate_batch(problems: list[Problem], orbits: float, samples: int) -> list[dict]:
    """The fast truth propagation of every deputy of several problems that share one chief,
    body and frame rate (a Monte Carlo over deputy states), in ONE vectorized call
    (:func:`formopt.fastprop.propagate_batch_grid`: the chief integrated once, every deputy with
    the same steps); returns the propagate task's document of each problem."""
    from .fastprop import DEFAULT_TOL_KM, propagate_batch_grid, steps_per_sample

    p0 = problems[0]
    for p in problems[1:]:
        if (p.frame_rate != p0.frame_rate or p.body != p0.body or not np.array_equal(p.chief.r, p0.chief.r)
                or not np.array_equal(p.chief.v, p0.chief.v)):
            raise ValueError("run_propagate_batch: the problems must share the chief, body and frame rate")
    X0 = np.array([d.lvlh for p in problems for d in p.deputies])
    n_samples = int(round(orbits * samples)) + 1
    # each deputy keeps the step count its own propagate_truth call would use, so a case's numbers
    # do not depend on which cases share its batch (resumed sweeps, other batch sizes)
    m = [steps_per_sample(p0.chief, X0[k:k + 1], orbits, n_samples, DEFAULT_TOL_KM, rate=p0.frame_rate) for k in range(len(X0))]
    trajs: dict = {}
    for mk in sorted(set(m)):
        idx = [k for k in range(len(X0)) if m[k] == mk]
        b = propagate_batch_grid(p0.chief, X0[idx], orbits, n_samples, rate=p0.frame_rate, steps=mk)
        for j, k in enumerate(idx):
            trajs[k] = Trajectory(model="truth", t=b.t, lvlh=b.lvlh[j], state=np.hstack([b.eci_chief, b.eci_deputies[j]]),
                                  period=p0.chief.period, frame_rate=p0.frame_rate, method=b.method,
                                  eci_chief=b.eci_chief, eci_deputy=b.eci_deputies[j])
    docs, k = [], 0
    for p in problems:
        deps = []
        for d in p.deputies:
            deps.append({"name": d.name, "metrics": deputy_metrics(trajs[k], p, d)})
            k += 1
        docs.append({"problem": p.name, "model": "truth", "orbits": orbits, "deputies": deps})
    return docs


# --------------------------------------------------------------------------- correct
def coast(problem: Problem, x0, orbits: float):
    """Coast chief and deputy in truth for ``orbits``; return (chief at t_i, deputy LVLH at t_i)."""
    from .elements import Chief

    if orbits <= 0:
        return problem.chief, np.asarray(x0, float)
    tr = propagate(get_model("truth", rate=problem.frame_rate), problem.chief, x0, orbits, 400)
    return Chief.from_eci(problem.body, tr.eci_chief[-1, :3], tr.eci_chief[-1, 3:]), tr.lvlh[-1]


def verify_pair(chief, before, after, model_name: str, orbits: float, rate: str, deputy=None,
                models: Optional[tuple] = None) -> tuple[dict, dict]:
    """Metrics of before/after in truth and in the method's model, and the trajectories; with a
    ``deputy`` given by th_geometry also the drift index against its TH nominal (Sengupta Fig. 3-5, 8)."""
    out, trajs = {}, {}
    for name in dict.fromkeys(models or ("truth", model_name)):
        model = get_model("truth", rate=rate) if name == "truth" else get_model(name)
        res = {}
        for label, x in (("after", after), ("before", before)):
            try:
                tr = propagate(model, chief, x, orbits, 100)
            except RuntimeError as exc:  # the linear/second-order model itself diverges (e.g. th2, large rho0, e)
                if name == "truth":
                    raise
                msg = " ".join(str(exc).split())
                res[label] = {"error": f"{name} propagation failed: {msg[msg.rfind(':', 0, len(msg) - 1) + 1:].strip()[:160]}"}
                continue
            trajs[(name, label)] = tr
            m = trajectory_metrics(tr, chief)
            if deputy is not None and deputy.th_params is not None:
                m.update(th_nominal_drift(tr, chief, deputy.rho0_km, deputy.th_params))
            res[label] = {k: m[k] for k in METRIC_KEYS if k in m}
        out[name] = dict(res["after"], before=res["before"])
    return out, trajs


def run_correct(problem: Problem, method: str, verify_orbits: Optional[float] = None, solve_for: Optional[str] = None,
                at_orbits: float = 0.0, mean_orbit_term: bool = False, progress: Optional[Callable] = None,
                report_verify: bool = True, verify_models: Optional[tuple] = None) -> list[tuple[dict, Optional[dict]]]:
    """Apply ``method`` to every deputy (after ``at_orbits`` of coasting in truth); with
    ``verify_orbits`` propagate before/after in truth and in the method's model (or in
    ``verify_models``, e.g. ("truth",) for a sweep that needs only the truth metrics).

    Returns [(entry, trajectories or None)] per deputy; ``entry`` holds before/after states
    (LVLH km, km/s), ``dv_kms``, ``dv_mps`` (its norm in m/s), ``dv_norm`` (its norm in the
    body's velocity unit: km/s, or normalized units for body: normalized), ``predicted`` and, when
    ``report_verify``, ``verify`` = {model: {metrics after..., before: {...}}}."""
    from .corrections import DERIVED_FOR, CorrectionError, apply

    if method not in CORRECT_METHODS:
        raise ConfigError(f"--method: unknown correction {method!r} (known: {', '.join(CORRECT_METHODS)})")
    if verify_orbits is not None and verify_orbits <= 0:
        raise ConfigError(f"--verify-orbits: expected > 0, got {verify_orbits}")
    if at_orbits < 0:
        raise ConfigError(f"--at-orbits: expected >= 0, got {at_orbits}")
    if solve_for and method != "energy":
        raise ConfigError("--solve-for: only with --method energy")
    model = DERIVED_FOR[method]
    for m in verify_models or ():
        if m not in MODEL_NAMES:
            raise ConfigError(f"verify_models: unknown model {m!r} (known: {', '.join(MODEL_NAMES)})")
    deps = []
    for d in problem.deputies:
        if progress:
            progress(f"correcting {d.name} with {method}")
        chief, x = coast(problem, d.lvlh, at_orbits)
        try:
            c = apply(method, chief, x, solve_for=solve_for, mean_orbit_term=mean_orbit_term, rho0=d.rho0_km)
        except CorrectionError as exc:
            raise ConfigError(f"deputies[{d.name}]: {exc}") from None
        entry = {"name": d.name, "before": c.before, "after": c.after, "dv_kms": c.dv_kms,
                 "dv_mps": float(np.linalg.norm(c.dv_kms) * 1e3), "dv_norm": float(np.linalg.norm(c.dv_kms)),
                 "predicted": c.predicted}
        trajs = None
        if verify_orbits:
            if progress:
                progress(f"verifying {d.name} in truth and {model} over {verify_orbits:g} orbits")
            ver, trajs = verify_pair(chief, c.before, c.after, model, verify_orbits, problem.frame_rate,
                                     d if at_orbits == 0 else None, verify_models)
            if report_verify:
                entry["verify"] = ver
        deps.append((entry, trajs))
    return deps


# --------------------------------------------------------------------------- one entry point
def run_task(problem: Problem, task: str, options: Optional[dict] = None) -> dict:
    """Run ``task`` on ``problem`` with CLI-equivalent ``options``; a JSON-ready document.

    propagate: {model, orbits, samples, method, reference} (defaults: the problem's propagate
    section) -> {deputies: [{name, metrics}]}; correct: {method, verify_orbits, solve_for,
    at_orbits, mean_orbit_term, verify_models} -> {deputies: [entry]} (as ``formopt correct``'s result.json);
    solve / compare: the design section -> :func:`formopt.design.solve_problem`'s document
    (compare adds ``analytical_methods`` and the comparison table ``rows``)."""
    opts = dict(options or {})
    if task == "propagate":
        spec = problem.propagate
        res = run_propagate(problem, opts.pop("model", spec.model), float(opts.pop("orbits", spec.orbits)),
                            int(opts.pop("samples", spec.samples)), opts.pop("method", "integrate"), opts.pop("reference", None))
        _no_more(opts, task)
        return {"problem": res["problem"], "model": res["model"], "orbits": res["orbits"],
                "deputies": [{"name": d["name"], "metrics": d["metrics"]} for d in res["deputies"]]}
    if task == "correct":
        if "method" not in opts:
            raise ConfigError("options.method: missing (the correction to apply)")
        vm = opts.pop("verify_models", None)
        deps = run_correct(problem, opts.pop("method"), opts.pop("verify_orbits", None), opts.pop("solve_for", None),
                           float(opts.pop("at_orbits", 0.0)), bool(opts.pop("mean_orbit_term", False)),
                           verify_models=tuple(vm) if vm else None)
        _no_more(opts, task)
        return {"problem": problem.name, "deputies": [e for e, _ in deps]}
    if task in ("solve", "compare"):
        from .design import compare_problem, solve_problem

        _no_more(opts, task)
        if "design" not in problem.sections:
            raise ConfigError("design: missing (the problem has no design section to solve)")
        if task == "solve":
            return solve_problem(problem)
        cmp = compare_problem(problem)
        doc = dict(cmp["result"])
        doc["comparison"] = {"columns": cmp["columns"], "rows": cmp["rows"]}
        return doc
    raise ConfigError(f"task: expected one of {', '.join(TASKS)}, got {task!r}")


def _no_more(opts: dict, task: str) -> None:
    if opts:
        raise ConfigError(f"options: unknown for task {task}: {', '.join(sorted(opts))}")


__all__ = ["TASKS", "CORRECT_METHODS", "METRIC_KEYS", "model_for", "run_propagate", "coast", "verify_pair", "run_correct",
           "run_task"]
