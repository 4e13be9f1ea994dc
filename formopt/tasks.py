"""The four things a problem can be run through, as library calls: propagate, correct, solve, compare.

The CLI (``formopt propagate | correct | solve | compare``) and the sweep runner
(:mod:`formopt.sweep`) both call these, so a sweep case computes exactly what the matching
command prints. Each returns plain data (numbers, lists, dicts; the propagate/correct calls also
hand back the :class:`~formopt.propagate.Trajectory` objects their figures need).

``run_task(problem, task, options)`` is the one entry point of a sweep case: it returns a
JSON-ready result document whose fields the sweep's ``metrics`` paths point into.
:func:`propagate_document` and :func:`correct_document` build the propagate / correct
documents (``formopt propagate | correct``'s result.json: one builder for the CLI, run_task and
the API); :class:`PropagationResult` and :class:`CorrectionResult` are their typed results
(read-only Mappings over the document with ``to_dict()``, ``table()`` / ``to_dataframe()`` and
``trajectory()``, :mod:`formopt.results`, :mod:`formopt.design.tables`).

Correct document (schema_version 2): {"schema_version", "problem", "method", "equations",
"model_derived_for", "units", "at_orbits", "verify_orbits", "lvlh_frame_rate", "status",
"failures", "deputies": [{"name", "before", "after" (LVLH km, km/s), "dv_mps" (3, LVLH, m/s),
"dv_norm_mps", "predicted", ["verify"], ["failures"]}]}.
"""
from __future__ import annotations

import math
import re
from typing import Callable, Optional

import numpy as np

from .constants import MAX_ORBITS, MAX_SAMPLES_PER_ORBIT, MAX_SAMPLES_TOTAL, ConfigError
from .results import SCHEMA_VERSION, ResultDocument, pick_deputy, scalar
from .io import failure_reason, native_stderr, one_line, short  # noqa: F401 (re-exported: cli)
from .metrics import max_axis_error
from .models import MODEL_NAMES, get_model
from .problem import Problem
from .propagate import Trajectory, propagate
from .truth_check import th_nominal_drift, trajectory_metrics

TASKS = ("propagate", "correct", "solve", "compare")
PROPAGATE_METHODS = ("auto", "integrate", "cvodes", "analytic", "fast")



def _correct_methods() -> tuple:
    from .corrections import METHODS

    return tuple(METHODS)


CORRECT_METHODS = _correct_methods()  # = formopt.corrections.METHODS (never a second list)
METRIC_KEYS = ("along_track_drift_m_per_orbit", "along_track_drift_m_per_orbit_at_periods", "drift_index_km",
               "drift_index_pct", "sma_difference_m", "drift_index_th_nominal_km", "drift_index_th_nominal_pct",
               "orbit_period_s", "orbit_definition", "propagation_method", "integration_error_km")


# --------------------------------------------------------------------------- failures (reported, not raised)
class IntegrationFailure(RuntimeError):
    """A model that diverged or an integrator that failed for one deputy: ``model``, ``deputy``,
    the time of the failure ``t_s`` (s from the epoch; None if unknown), ``orbit`` (t / T) and
    ``reason`` (e.g. CV_TOO_MUCH_WORK). str() is the one-line message the CLI prints."""

    def __init__(self, model: str, deputy: str, t_s: Optional[float], period: float, reason: str):
        self.model, self.deputy, self.t_s, self.reason = model, deputy, t_s, one_line(reason, 160)
        self.orbit = None if t_s is None or not period else t_s / period
        when = "" if t_s is None else f" at t = {t_s:.6g} s (orbit {self.orbit:.3g})"
        super().__init__(f"model {model}, deputy {deputy}: integration failed{when}: {self.reason}")

    def as_dict(self) -> dict:
        """The failure as the document fields of the affected deputy (``failed``, ``error``,
        ``failed_at_t_s`` in s, ``failed_at_orbit``, ``reason``, ``model``, ``deputy``)."""
        return {"failed": True, "error": str(self), "model": self.model, "deputy": self.deputy,
                "failed_at_t_s": self.t_s, "failed_at_orbit": self.orbit, "reason": self.reason}


_AT_T = re.compile(r"[Aa]t t\s*=\s*([-+0-9.eE]+)")


def _failure_time(model, chief, orbits: Optional[float], samples: int, t_s, native: str) -> Optional[float]:
    """Time (s from the epoch) of an integrator failure from cvodes' own message ("At t = tau"):
    the integrators run in the scaled time tau in [0, 1] over the span (formopt.propagate)."""
    hits = _AT_T.findall(native or "")
    if not hits:
        return None
    try:
        tau = float(hits[-1])
    except ValueError:
        return None
    if not (0.0 <= tau <= 1.0 + 1e-9):
        return None
    try:
        if t_s is not None:
            t = np.asarray(t_s, float)
            if getattr(model, "independent", "t") == "t":
                return float(t[0] + tau * (t[-1] - t[0]))
            from .propagate import times_grid

            _, f = times_grid(model, chief, t)
            return float(np.interp(f[0] + tau * (f[-1] - f[0]), f, t))
        from .propagate import sample_grid

        t, f, _ = sample_grid(model, chief, orbits, samples)
        if f is None:
            return float(t[0] + tau * (t[-1] - t[0]))
        return float(np.interp(f[0] + tau * (f[-1] - f[0]), f, t))
    except Exception:  # the grid helpers belong to formopt.propagate: an estimate is enough
        return float(tau * (orbits or 0.0) * chief.period) if orbits else None


def check_trajectory(tr, model_name: str, deputy: str, period: float) -> None:
    """Raise IntegrationFailure if the trajectory has a non-finite sample (a model that diverged)."""
    bad = ~np.all(np.isfinite(np.asarray(tr.lvlh, float)), axis=1)
    if np.any(bad):
        k = int(np.argmax(bad))
        raise IntegrationFailure(model_name, deputy, float(tr.t[k]), period, "the state became non-finite (diverged)")


def guarded_propagate(model, chief, x0, orbits: Optional[float] = None, samples: int = 200, *, deputy: str = "?",
                      method: Optional[str] = None, t_s=None, period: Optional[float] = None):
    """:func:`formopt.propagate.propagate`, with an integrator failure or a diverging model turned
    into :class:`IntegrationFailure` (model, deputy, time, cause) and cvodes' console output kept
    off the terminal. ``method`` None: the model's default (truth: the compiled propagator with
    error control; other models: cvodes)."""
    native: list = []
    kw = {} if method is None else {"method": method}
    T = chief.period if period is None else period
    try:
        with native_stderr(native):
            if t_s is not None:
                tr = propagate(model, chief, x0, t_s=t_s, **kw)
            else:
                tr = propagate(model, chief, x0, orbits, samples, **kw)
    except (RuntimeError, ArithmeticError, ValueError) as exc:
        if isinstance(exc, IntegrationFailure):
            raise
        t = _failure_time(model, chief, orbits, samples, t_s, "".join(native))
        raise IntegrationFailure(model.name, deputy, t, T, failure_reason(exc)) from None
    check_trajectory(tr, model.name, deputy, T)
    return tr


def check_orbits_samples(orbits, samples, flag_orbits: str = "--orbits", flag_samples: str = "--samples") -> tuple[float, int]:
    """(orbits, samples) checked against the documented limits (formopt.constants) or ConfigError."""
    if isinstance(orbits, bool) or not isinstance(orbits, (int, float)) or not math.isfinite(float(orbits)) or not 0 < orbits <= MAX_ORBITS:
        raise ConfigError(f"{flag_orbits}: expected a number in (0, {MAX_ORBITS:g}] (MAX_ORBITS), got {short(orbits)}")
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or not 4 <= samples <= MAX_SAMPLES_PER_ORBIT:
        raise ConfigError(f"{flag_samples}: expected an integer in [4, {MAX_SAMPLES_PER_ORBIT}] (MAX_SAMPLES_PER_ORBIT), "
                          f"got {short(samples)}")
    if orbits * samples > MAX_SAMPLES_TOTAL:
        raise ConfigError(f"{flag_orbits} x {flag_samples} = {orbits * samples:.6g} samples: at most {MAX_SAMPLES_TOTAL} "
                          "(MAX_SAMPLES_TOTAL)")
    return float(orbits), int(samples)


def failed_metrics(fail: IntegrationFailure) -> dict:
    """The metrics of a deputy whose propagation failed: every number null, with the reason."""
    out = {k: None for k in METRIC_KEYS}
    out.update(final_lvlh=None, lvlh_frame_rate=None)
    out.update(fail.as_dict())
    return out


SOLVE_FOR = ("x", "y", "z", "vx", "vy", "vz")


class TaskFailure(RuntimeError):
    """A run that failed for a reason other than bad input (one-line message): exit code 1."""


def _finite(v) -> Optional[float]:
    from .problem import finite_float

    return finite_float(v)


def model_with_rate(name: str, rate: str):
    """The named model, built with the LVLH frame rate ``rate`` when it takes one (its declared
    build option ``extra["rate"]``: the truth model)."""
    model = get_model(name)
    return get_model(name, rate=rate) if "rate" in model.extra else model


def model_for(problem: Problem, name: str, flag: str = "--model"):
    """The named model, with the problem's LVLH frame rate when it takes one (truth)."""
    if not isinstance(name, str) or name not in MODEL_NAMES:
        raise ConfigError(f"{flag}: unknown model {short(name)} (known: {', '.join(MODEL_NAMES)})")
    return model_with_rate(name, problem.frame_rate)


# --------------------------------------------------------------------------- propagate
def deputy_metrics(tr, problem: Problem, d) -> dict:
    """The propagate task's metrics of one deputy's trajectory (drift, drift index, final state;
    with a th_geometry deputy also the drift index against its TH nominal)."""
    metrics = trajectory_metrics(tr, problem.chief)
    if d.th_params is not None:
        metrics.update(th_nominal_drift(tr, problem.chief, d.rho0_km, d.th_params))
    return metrics


def run_propagate(problem: Problem, model_name: str, orbits: float, samples: int, method: Optional[str] = None,
                  reference: Optional[str] = None, progress: Optional[Callable] = None) -> dict:
    """Propagate every deputy; with ``reference`` (a model name) also the per-axis max error of
    ``model`` against ``reference`` at the same instants (e.g. --model truth --reference hcw:
    the thesis' "model errors from truth" figures). ``method``: None (the model's default: truth =
    the compiled Stoermer-Cowell propagator of :mod:`formopt.fastprop` with error control, other
    models cvodes), auto | integrate / cvodes | analytic | fast (truth only: the default's method)
    (:func:`formopt.propagate.propagate`)."""
    orbits, samples = check_orbits_samples(orbits, samples)
    if method is not None and (not isinstance(method, str) or method not in PROPAGATE_METHODS):
        raise ConfigError(f"--method: expected one of {', '.join(PROPAGATE_METHODS)}, got {short(method)}")
    model = model_for(problem, model_name)
    if method == "fast" and not model.fast_propagation:
        raise ConfigError(f"--method fast: only for the truth model, not {model.name!r}")
    if method == "analytic" and getattr(model, "analytic", None) is None:
        raise ConfigError(f"--method analytic: model {model.name!r} has no closed-form solution")
    ref_model = model_for(problem, reference, "--reference") if reference is not None else None
    deps = []
    failures = []
    for k, d in enumerate(problem.deputies):
        if progress:
            progress(f"propagating {d.name} in {model.name} ({k + 1}/{len(problem.deputies)})")
        entry = {"name": d.name, "traj": None, "metrics": None, "reference_traj": None}
        try:
            tr = guarded_propagate(model, problem.chief, d.lvlh, orbits, samples, deputy=d.name, method=method)
        except IntegrationFailure as fail:
            entry["metrics"] = failed_metrics(fail)
            failures.append(fail)
            deps.append(entry)
            continue
        metrics = deputy_metrics(tr, problem, d)
        entry.update(traj=tr, metrics=metrics)
        if ref_model is not None:
            metrics["reference_model"] = ref_model.name
            try:
                rt = guarded_propagate(ref_model, problem.chief, d.lvlh, t_s=tr.t, method="auto", deputy=d.name)
                metrics["max_error_vs_reference_km"] = max_axis_error(tr.lvlh, rt.lvlh).tolist()
                entry["reference_traj"] = rt
            except IntegrationFailure as fail:
                metrics["max_error_vs_reference_km"] = None
                metrics["reference_failed"] = fail.as_dict()
                failures.append(fail)
        deps.append(entry)
    return {"problem": problem.name, "model": model.name, "model_description": model.describe(),
            "orbits": orbits, "samples_per_orbit": samples, "deputies": deps,
            "status": "failed" if failures else "ok", "failures": [str(f) for f in failures]}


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
def coast(problem: Problem, x0, orbits: float, deputy: str = "?"):
    """Coast chief and deputy in truth for ``orbits``; return (chief at t_i, deputy LVLH at t_i)."""
    from .elements import Chief

    if orbits <= 0:
        return problem.chief, np.asarray(x0, float)
    tr = guarded_propagate(get_model("truth", rate=problem.frame_rate), problem.chief, x0, orbits, 400, deputy=deputy)
    return Chief.from_eci(problem.body, tr.eci_chief[-1, :3], tr.eci_chief[-1, 3:]), tr.lvlh[-1]


def verify_pair(chief, before, after, model_name: str, orbits: float, rate: str, deputy=None,
                models: Optional[tuple] = None, deputy_name: str = "?") -> tuple[dict, dict]:
    """Metrics of before/after in truth and in the method's model, and the trajectories; with a
    ``deputy`` given by th_geometry also the drift index against its TH nominal (Sengupta Fig. 3-5, 8)."""
    out, trajs = {}, {}
    dname = getattr(deputy, "name", None) or deputy_name
    for name in dict.fromkeys(models or ("truth", model_name)):
        model = model_with_rate(name, rate)
        res = {}
        for label, x in (("after", after), ("before", before)):
            try:
                tr = guarded_propagate(model, chief, x, orbits, 100, deputy=f"{dname} ({label})")
            except IntegrationFailure as fail:  # e.g. ss2 / th2 diverging for a large formation, or truth failing
                res[label] = failed_metrics(fail)
                for k in ("final_lvlh", "lvlh_frame_rate"):
                    res[label].pop(k, None)
                continue
            trajs[(name, label)] = tr
            m = trajectory_metrics(tr, chief)
            if deputy is not None and deputy.th_params is not None:
                m.update(th_nominal_drift(tr, chief, deputy.rho0_km, deputy.th_params))
            res[label] = {k: m.get(k) for k in METRIC_KEYS}
        out[name] = dict(res["after"], before=res["before"])
    return out, trajs


def verify_failures(ver: dict) -> list[str]:
    """The one-line messages of the failed propagations in a verify_pair document."""
    out = []
    for m in ver.values():
        for e in (m, m.get("before") or {}):
            if e.get("failed"):
                out.append(e["error"])
    return out


def run_correct(problem: Problem, method: str, verify_orbits: Optional[float] = None, solve_for: Optional[str] = None,
                at_orbits: float = 0.0, mean_orbit_term: bool = False, progress: Optional[Callable] = None,
                report_verify: bool = True, verify_models: Optional[tuple] = None) -> list[tuple[dict, Optional[dict]]]:
    """Apply ``method`` to every deputy (after ``at_orbits`` of coasting in truth); with
    ``verify_orbits`` propagate before/after in truth and in the method's model (or in
    ``verify_models``, e.g. ("truth",) for a sweep that needs only the truth metrics).

    Returns [(entry, trajectories or None)] per deputy; ``entry`` holds before/after states
    (LVLH km, km/s), ``dv_mps`` (the impulse, LVLH, m/s: 1e-3 of the body's distance unit per
    its time unit), ``dv_norm_mps`` (its norm), ``predicted`` and, when ``report_verify``,
    ``verify`` = {model: {metrics after..., before: {...}}} and
    ``predicted.drift_after_over_verify_m_per_orbit`` (the prediction over that span)."""
    from .corrections import DERIVED_FOR, CorrectionError, apply

    if not isinstance(method, str) or method not in CORRECT_METHODS:
        raise ConfigError(f"--method: unknown correction {short(method)} (known: {', '.join(CORRECT_METHODS)})")
    if verify_orbits is not None:
        if _finite(verify_orbits) is None or not 0 < verify_orbits <= MAX_ORBITS:
            raise ConfigError(f"--verify-orbits: expected a number in (0, {MAX_ORBITS:g}] (MAX_ORBITS), got {short(verify_orbits)}")
        verify_orbits = float(verify_orbits)
    if _finite(at_orbits) is None or not 0 <= at_orbits <= MAX_ORBITS:
        raise ConfigError(f"--at-orbits: expected a number in [0, {MAX_ORBITS:g}] (MAX_ORBITS), got {short(at_orbits)}")
    at_orbits = float(at_orbits)
    if solve_for is not None and (not isinstance(solve_for, str) or solve_for not in SOLVE_FOR):
        raise ConfigError(f"--solve-for: expected one of {', '.join(SOLVE_FOR)}, got {short(solve_for)}")
    if solve_for and method != "energy":
        raise ConfigError("--solve-for: only with --method energy")
    if mean_orbit_term and method != "ss":
        raise ConfigError("--mean-orbit-term: only with --method ss")
    model = DERIVED_FOR["ss_mean" if (method == "ss" and mean_orbit_term) else method]
    if verify_models is not None and (not isinstance(verify_models, (list, tuple)) or not verify_models):
        raise ConfigError(f"verify_models: expected a non-empty list of model names, got {short(verify_models)}")
    for m in verify_models or ():
        if not isinstance(m, str) or m not in MODEL_NAMES:
            raise ConfigError(f"verify_models: unknown model {short(m)} (known: {', '.join(MODEL_NAMES)})")
    deps = []
    for d in problem.deputies:
        if progress:
            progress(f"correcting {d.name} with {method}")
        chief, x = coast(problem, d.lvlh, at_orbits, d.name)
        try:
            with np.errstate(all="raise"):
                c = apply(method, chief, x, solve_for=solve_for, mean_orbit_term=mean_orbit_term, rho0=d.rho0_km)
        except CorrectionError as exc:
            raise ConfigError(one_line(f"deputies[{d.name}]: {exc}")) from None
        except (ArithmeticError, ValueError, np.linalg.LinAlgError) as exc:
            raise TaskFailure(f"method {method}, deputy {d.name}: the correction failed "
                              f"({one_line(exc, 100) or type(exc).__name__})") from None
        if not (np.all(np.isfinite(c.after)) and np.all(np.isfinite(c.dv_kms))):
            raise TaskFailure(f"method {method}, deputy {d.name}: the corrected state is not finite")
        entry = {"name": d.name, "before": np.asarray(c.before, float).tolist(), "after": np.asarray(c.after, float).tolist(),
                 "dv_mps": c.dv_mps.tolist(), "dv_norm_mps": c.dv_norm_mps, "predicted": c.predicted,
                 "roe": mean_roe_block(chief, c.before, c.after, problem.frame_rate)}
        trajs = None
        if verify_orbits:
            if progress:
                progress(f"verifying {d.name} in truth and {model} over {verify_orbits:g} orbits")
            ver, trajs = verify_pair(chief, c.before, c.after, model, verify_orbits, problem.frame_rate,
                                     d if at_orbits == 0 else None, verify_models, deputy_name=d.name)
            if report_verify:
                entry["verify"] = ver
                if "drift_after_m_per_orbit" in c.predicted:  # + the model's own O(eps^2) acceleration over the span
                    c.predicted["drift_after_over_verify_m_per_orbit"] = (
                        c.predicted["drift_after_m_per_orbit"]
                        + c.predicted.get("drift_growth_m_per_orbit_per_orbit", 0.0) * verify_orbits)
                fails = verify_failures(ver)
                if fails:
                    entry["failures"] = fails
        deps.append((entry, trajs))
    return deps


def mean_roe_block(chief, before, after, rate: str) -> dict:
    """D'Amico's relative orbital elements of the MEAN elements (formopt.roe, first-order Brouwer
    map) before and after a correction: {before, after: {da, dlambda, dex, dey, dix, diy
    (dimensionless) and the same x a_c in km (*_km), de_km, di_km}}; {"error": reason} where the
    elements are singular (equatorial chief, e >= 1)."""
    from .roe import roe_dict, roe_from_lvlh

    try:
        with np.errstate(all="raise"):
            return {k: roe_dict(roe_from_lvlh(chief, x, mean=True, rate=rate), chief.a)
                    for k, x in (("before", before), ("after", after))}
    except (ArithmeticError, ValueError, np.linalg.LinAlgError) as exc:
        return {"error": one_line(f"mean ROE not defined here ({exc})", 120)}


# --------------------------------------------------------------------------- documents and typed results
PROPAGATE_UNITS = {"t_s": "s", "lvlh": "km, km/s (chief LVLH: x radial, y along-track, z normal)",
                   "drift": "m/orbit", "dv_mps": "m/s"}


def propagate_document(res: dict) -> dict:
    """``formopt propagate``'s result.json from :func:`run_propagate`'s output: the sample times
    ``t_s`` and each deputy's ``lvlh`` samples (numpy arrays; null for a failed deputy), its
    metrics, the model, span and frame rate."""
    ok = [d for d in res["deputies"] if d["traj"] is not None]
    tr0 = ok[0]["traj"] if ok else None
    return {"schema_version": SCHEMA_VERSION, "problem": res["problem"], "model": res["model"],
            "model_description": res["model_description"], "orbits": res["orbits"],
            "samples_per_orbit": res["samples_per_orbit"], "units": dict(PROPAGATE_UNITS),
            "lvlh_frame_rate": tr0.frame_rate if tr0 is not None else None, "t_s": tr0.t if tr0 is not None else None,
            "status": res["status"], "failures": res["failures"],
            "deputies": [{"name": d["name"], "lvlh": d["traj"].lvlh if d["traj"] is not None else None, "metrics": d["metrics"],
                          **({"f_rad": d["traj"].f} if d["traj"] is not None and d["traj"].f is not None else {})}
                         for d in res["deputies"]]}


def correct_document(problem: Problem, method: str, deps: list, *, at_orbits: float = 0.0,
                     verify_orbits: Optional[float] = None, mean_orbit_term: bool = False) -> dict:
    """``formopt correct``'s result.json from :func:`run_correct`'s output (module docstring)."""
    from .corrections import DERIVED_FOR, EQUATIONS

    entries = [e for e, _ in deps]
    fails = [f for e in entries for f in e.get("failures", [])]
    return {"schema_version": SCHEMA_VERSION, "problem": problem.name, "method": method, "equations": EQUATIONS[method],
            "model_derived_for": DERIVED_FOR["ss_mean" if (method == "ss" and mean_orbit_term) else method],
            "units": {"lvlh": "km, km/s at the problem's epoch (or after at_orbits of coasting in truth)", "dv_mps": "m/s",
                      "drift": "m/orbit"},
            "at_orbits": float(at_orbits), "verify_orbits": verify_orbits, "lvlh_frame_rate": problem.frame_rate,
            "status": "failed" if fails else "ok", "failures": fails, "deputies": entries}


class PropagationResult(ResultDocument):
    """The typed result of a propagation (``formopt.api.propagate``): reads like the document
    (:func:`propagate_document`; ``to_dict()`` is ``formopt propagate``'s result.json), tables
    ("deputies": one row of metrics per deputy) and :meth:`trajectory`."""

    TABLES = {"deputies": "deputies_table"}

    def __init__(self, doc: dict, problem: Problem):
        super().__init__(doc)
        self.problem = problem

    def deputies_table(self) -> list:
        """The "deputies" table: the scalar metrics of each deputy, its final LVLH state (and the
        per-axis max error against the reference model)."""
        rows = []
        for d in self._doc["deputies"]:
            m = d["metrics"] or {}
            row = {"deputy": d["name"], **{k: scalar(m.get(k)) for k in METRIC_KEYS}}
            fin = m.get("final_lvlh")
            for i, k in enumerate(("x_km", "y_km", "z_km", "vx_kms", "vy_kms", "vz_kms")):
                row[f"final_{k}"] = None if fin is None else float(fin[i])
            if "max_error_vs_reference_km" in m:
                err = m["max_error_vs_reference_km"]
                for i, ax in enumerate("xyz"):
                    row[f"max_error_{ax}_km"] = None if err is None else float(err[i])
            row["failed"] = bool(m.get("failed", False))
            rows.append(row)
        return rows

    def trajectory(self, deputy=None, *, model: Optional[str] = None, orbits: Optional[float] = None,
                   samples_per_orbit: Optional[int] = None):
        """The deputy's state at the epoch flown in ``model`` (default: the document's model) over
        ``orbits`` (default: the document's span): LvlhTrajectory (t_s, r_km (n, 3), v_kms (n, 3))."""
        from .design.tables import fly_lvlh

        k = pick_deputy(self.deputy_names(), deputy)
        p = self.problem
        return fly_lvlh(p.chief, p.deputies[k].lvlh, model=model or self._doc["model"],
                        orbits=self._doc["orbits"] if orbits is None else orbits, rate=p.frame_rate,
                        samples_per_orbit=samples_per_orbit or self._doc["samples_per_orbit"])


class CorrectionResult(ResultDocument):
    """The typed result of an analytical correction (``formopt.api.correct``): reads like the
    document (:func:`correct_document`; ``to_dict()`` is ``formopt correct``'s result.json),
    tables ("deputies": Δv and predicted / verified drift per deputy) and :meth:`trajectory`."""

    TABLES = {"deputies": "deputies_table"}

    def __init__(self, doc: dict, problem: Problem):
        super().__init__(doc)
        self.problem = problem

    def deputies_table(self) -> list:
        """The "deputies" table: Δv (LVLH components and norm, m/s), the predicted drift and the
        drift before / after in every verification model (m/orbit)."""
        rows = []
        for e in self._doc["deputies"]:
            dv = e["dv_mps"]
            p = e.get("predicted") or {}
            row = {"deputy": e["name"], "dv_x_mps": float(dv[0]), "dv_y_mps": float(dv[1]), "dv_z_mps": float(dv[2]),
                   "dv_norm_mps": float(e["dv_norm_mps"]),
                   "predicted_drift_before_m_per_orbit": scalar(p.get("drift_before_m_per_orbit")),
                   "predicted_drift_after_m_per_orbit": scalar(p.get("drift_after_m_per_orbit"))}
            for model, m in (e.get("verify") or {}).items():
                row[f"{model}_drift_before_m_per_orbit"] = scalar((m.get("before") or {}).get("along_track_drift_m_per_orbit"))
                row[f"{model}_drift_after_m_per_orbit"] = scalar(m.get("along_track_drift_m_per_orbit"))
                row[f"{model}_drift_index_after_pct"] = scalar(m.get("drift_index_pct"))
            rows.append(row)
        return rows

    def trajectory(self, deputy=None, *, model: str = "truth", orbits: Optional[float] = None, samples_per_orbit: int = 100):
        """The corrected state (``after``) flown in ``model`` over ``orbits`` (default: the
        document's verify_orbits, else 5) from the instant of the correction (after at_orbits of
        coasting in truth: times from the epoch): LvlhTrajectory (t_s, r_km, v_kms)."""
        from .design.tables import fly_lvlh

        k = pick_deputy(self.deputy_names(), deputy)
        p, at = self.problem, float(self._doc.get("at_orbits") or 0.0)
        chief = coast(p, p.deputies[k].lvlh, at, p.deputies[k].name)[0] if at > 0 else p.chief
        span = orbits if orbits is not None else (self._doc.get("verify_orbits") or 5.0)
        return fly_lvlh(chief, self._doc["deputies"][k]["after"], model=model, orbits=span, rate=p.frame_rate,
                        samples_per_orbit=samples_per_orbit, t0_s=at * p.chief.period)


# --------------------------------------------------------------------------- one entry point
def run_task(problem: Problem, task: str, options: Optional[dict] = None) -> dict:
    """Run ``task`` on ``problem`` with CLI-equivalent ``options``; a JSON-ready document.

    propagate: {model, orbits, samples, method, reference} (defaults: the problem's propagate
    section) -> :func:`propagate_document` (``formopt propagate``'s result.json); correct: {method,
    verify_orbits, solve_for, at_orbits, mean_orbit_term, verify_models} -> :func:`correct_document`
    (``formopt correct``'s result.json);
    solve / compare: the design section -> :func:`formopt.design.solve_problem`'s document
    (``result.to_dict()``: the result.json of ``formopt solve``; solve options
    ``compare_warm_start`` (true / false; default: as the design says) and ``verify`` (default
    true); compare adds ``analytical_methods`` and ``comparison`` = {columns, rows})."""
    opts = dict(options or {})
    if task == "propagate":
        spec = problem.propagate
        orbits, samples = check_orbits_samples(opts.pop("orbits", spec.orbits), opts.pop("samples", spec.samples),
                                               "options.orbits", "options.samples")
        # method None: the model's own default, as `formopt propagate` (truth: the compiled propagator with error control)
        model, method, ref = opts.pop("model", spec.model), opts.pop("method", None), opts.pop("reference", None)
        _no_more(opts, task)
        return propagate_document(run_propagate(problem, model, orbits, samples, method, ref))
    if task == "correct":
        if "method" not in opts:
            raise ConfigError("options.method: missing (the correction to apply)")
        vm = opts.pop("verify_models", None)
        if vm is not None and not isinstance(vm, (list, tuple)):
            raise ConfigError(f"options.verify_models: expected a list of model names, got {short(vm)}")
        mot = opts.pop("mean_orbit_term", False)
        if not isinstance(mot, bool):
            raise ConfigError(f"options.mean_orbit_term: expected true or false, got {short(mot)}")
        method, vo, sf, at = opts.pop("method"), opts.pop("verify_orbits", None), opts.pop("solve_for", None), opts.pop("at_orbits", 0.0)
        _no_more(opts, task)
        deps = run_correct(problem, method, vo, sf, at, mot, verify_models=tuple(vm) if vm else None)
        return correct_document(problem, method, deps, at_orbits=at, verify_orbits=vo, mean_orbit_term=mot)
    if task in ("solve", "compare"):
        from .design import compare_problem, solve_problem

        kw = {}
        for key in ("compare_warm_start", "verify"):
            if key in opts:
                v = opts.pop(key)
                if not isinstance(v, bool) and not (key == "compare_warm_start" and v is None):
                    raise ConfigError(f"options.{key}: expected true or false, got {short(v)}")
                kw[key] = v
        if "workers" in opts:
            v = opts.pop("workers")
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ConfigError(f"options.workers: expected a positive integer, got {short(v)}")
            kw["workers"] = v
        if "scheduler" in opts:
            v = opts.pop("scheduler")
            if not isinstance(v, str) or not v:
                raise ConfigError(f"options.scheduler: expected 'local' or tcp://HOST:PORT, got {short(v)}")
            kw["scheduler"] = v
        _no_more(opts, task)
        if "design" not in problem.sections:
            raise ConfigError("design: missing (the problem has no design section to solve)")
        if task == "solve":
            return solve_problem(problem, **kw).to_dict()
        if kw:
            raise ConfigError(f"options: {', '.join(sorted(kw))}: for task solve only (compare verifies everything)")
        return compare_problem(problem)["result"].to_dict()
    raise ConfigError(f"task: expected one of {', '.join(TASKS)}, got {short(task)}")


def _no_more(opts: dict, task: str) -> None:
    if opts:
        raise ConfigError(one_line(f"options: unknown for task {task}: {', '.join(sorted(str(k) for k in opts))}"))


__all__ = ["TASKS", "CORRECT_METHODS", "METRIC_KEYS", "IntegrationFailure", "TaskFailure", "guarded_propagate",
           "native_stderr", "check_orbits_samples", "model_for", "run_propagate", "coast", "verify_pair", "run_correct",
           "run_task", "propagate_document", "correct_document", "PropagationResult", "CorrectionResult"]
