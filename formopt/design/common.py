"""What every problem type shares: the NLP maps of a model, the scale L, the truth-check
tolerances, the analytical warm start, the result's header, the separation check.

Model capabilities are read from the model: a model that takes the LVLH frame rate as a
build option (``model.extra["rate"]``, the truth model) is built with the problem's rate.
"""
from __future__ import annotations

import math
from typing import Optional

import numpy as np

from ..elements import Chief
from ..models import get_model
from ..nlp.ipopt import build_count
from ..nlp.lvlh_sx import ModelMaps
from ..periods import orbit_definition, orbit_period
from ..problem import Problem
from .results import DesignResult


def maps_for(problem: Problem, model_name: str) -> ModelMaps:
    """The NLP maps of ``model_name`` about the problem's chief (with the problem's LVLH frame
    rate when the model takes one)."""
    model = get_model(model_name)
    takes_rate = "rate" in model.extra
    if takes_rate:
        model = get_model(model_name, rate=problem.frame_rate)
    return ModelMaps(model, problem.chief, problem.frame_rate if takes_rate else None)


def formation_length(problem: Problem, spec) -> float:
    """Scale L (km): design.length_km, else the largest deputy / target position norm."""
    if spec.length_km:
        return spec.length_km
    vals = [float(np.linalg.norm(d.lvlh[:3])) for d in problem.deputies]
    vals += [float(np.linalg.norm(t[:3])) for t in spec.targets.values()]
    L = max(vals) if vals else 0.0
    return L if L > 0 else 1e-3 * problem.chief.a


def deputy_length(spec, lvlh, L: float) -> float:
    """One deputy's scale (km) for the long-keeping engine: design.length_km, else its distance
    from the chief (at least 1e-3 of the formation scale L)."""
    return L if spec.length_km else max(float(np.linalg.norm(np.asarray(lvlh, float)[:3])), 1e-3 * L)


def tolerances(spec, L: float) -> tuple[float, float]:
    """(drift m/orbit, position km) of the truth check: the design's, else 0.1 L[km] m/orbit and 1e-3 L."""
    drift = spec.truth_check.drift_m_per_orbit or 0.1 * L
    pos = spec.truth_check.position_km or 1e-3 * L
    return drift, pos


def built(nlp, builds_before: int) -> float:
    """Build time this call paid: the NLP's whole construction (transcription + nlpsol) if it was built now, 0 if a cached build
    (same model and shape, any chief) was reused."""
    return float(getattr(nlp, "build_s", nlp.solver.build_s)) if build_count() > builds_before else 0.0


def say(progress, msg: str) -> None:
    if progress is not None:
        progress(msg)


def warm_state(method: Optional[str], chief: Chief, x0) -> tuple[np.ndarray, np.ndarray, str]:
    """(state after the analytical correction, its LVLH impulse km/s, name of what was used).

    Calls ``formopt.corrections.apply(method, chief, x0)``; if that is not available or fails,
    falls back to the HCW no-drift correction vy = -2 n x (and says so in the name)."""
    x0 = np.asarray(x0, float)
    if method is None:
        return x0.copy(), np.zeros(3), "none"
    reason = ""
    try:
        from ..corrections import apply as corr_apply

        res = corr_apply(method, chief, x0)
        after = np.asarray(res.after, float).reshape(6)
        dv = np.asarray(getattr(res, "dv_kms", after[3:] - x0[3:]), float).reshape(3)
        return after, dv, method
    except ImportError:
        reason = "formopt.corrections.apply not available"
    except Exception as exc:  # an unknown method name or a method that does not apply here
        reason = f"{method}: {type(exc).__name__}: {exc}"
    out = x0.copy()
    out[4] = -2.0 * chief.n * x0[0]
    return out, out[3:] - x0[3:], f"hcw_no_drift (fallback; {reason})"


def deputy_periapsis_times(chief: Chief, x_lvlh, rate: str, t_min: float, t_max: float) -> list:
    """Times (s from the epoch) of the deputy's two-body periapsis passages inside [t_min, t_max],
    from its osculating elements at the epoch."""
    from ..elements import M_from_f, rv_to_coe
    from ..frames import lvlh_to_eci

    mu = chief.body.mu
    rd, vd = lvlh_to_eci(chief.r, chief.v, x_lvlh, chief.body, rate)
    el = rv_to_coe(rd, vd, mu)
    if el.e <= 0.0:
        return []
    n1 = math.sqrt(mu / el.a**3)
    M = M_from_f(el.f, el.e) % (2 * math.pi)
    t = -M / n1  # last periapsis at or before the epoch
    P = 2 * math.pi / n1
    k = math.ceil((t_min - t) / P - 1e-12)
    out = []
    tk = t + k * P
    while tk <= t_max + 1e-9:
        out.append(tk)
        tk += P
    return out


def new_result(problem: Problem, spec, L: float) -> DesignResult:
    """The result's header: problem, type, model, horizon, scale, body and chief (with the orbit
    unit of every per-orbit number: formopt.periods)."""
    has_j2 = get_model(spec.model).has_j2
    chief = problem.chief
    return DesignResult(problem=problem.name, type=spec.type, model=spec.model, horizon_orbits=spec.horizon_orbits,
                        verify_orbits=spec.verify_orbits, length_scale_km=L, body=problem.body.name,
                        chief={"a_km": chief.a, "e": chief.e, "period_s": chief.period,
                               "orbit_period_s": orbit_period(chief, has_j2), "orbit_definition": orbit_definition(chief, has_j2)}
                        ).describe(problem, spec)  # self-contained: body constants, chief state, frame rate, requirement


def check_separation(res: DesignResult, spec, joint: bool) -> None:
    """Minimum truth separation between the deputies (reported whenever there are several;
    a failure when a joint solve required min_separation_km and truth dips below it)."""
    if len(res.deputies) < 2:
        return
    sep = truth_separation([d.truth.positions for d in res.deputies])
    res.min_separation_truth_km = sep
    if joint and spec.min_separation_km and sep is not None and sep < spec.min_separation_km * (1 - 1e-3):
        res.failures.append(f"truth separation {sep:.6g} km < min_separation_km {spec.min_separation_km:g}")


def truth_separation(pos: list) -> Optional[float]:
    """Smallest distance (km) between any two of the trajectories [(t, r (N, 3))] (interpolated
    onto the first's times where the samples differ); None if one is missing."""
    if any(p is None for p in pos):
        return None
    best = np.inf
    for i in range(len(pos)):
        for j in range(i + 1, len(pos)):
            ti, ri = pos[i]
            tj, rj = pos[j]
            if len(ti) != len(tj) or np.max(np.abs(ti - tj)) > 1e-6:
                rj = np.column_stack([np.interp(ti, tj, rj[:, k]) for k in range(3)])
            best = min(best, float(np.min(np.linalg.norm(ri - rj, axis=1))))
    return best


def note_failures(res: DesignResult, name: str, solve, truth, solver: str = "Ipopt") -> None:
    """A failed solver run (named ``solver``) or truth check of deputy ``name`` goes into
    ``res.failures``."""
    if not solve.success:
        res.failures.append(f"{name}: {solver} {solve.status}")
    if truth.kind != "skipped" and not truth.passed:
        res.failures.append(f"{name}: " + (truth.error if truth.failed else
                                           f"truth check failed ({truth.requirement_residual})"))


__all__ = ["maps_for", "formation_length", "deputy_length", "tolerances", "built", "say", "warm_state", "deputy_periapsis_times",
           "new_result", "check_separation", "truth_separation", "note_failures"]
