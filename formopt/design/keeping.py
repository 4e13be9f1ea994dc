"""Problem type ``keeping``: the minimum-dv impulses (fixed or free times) over the horizon that
meet a keeping requirement in the design model (formopt.nlp.keeping):

- ``energy_match``: the deputy's Keplerian energy equals the chief's after the last impulse
  (book Eq. 4.34-4.37; Keplerian models only);
- ``no_drift``: no secular along-track drift over ``drift_orbits`` after the last impulse;
- ``box``: |r - r_ref| <= tolerance_km from ``from_orbits`` on, r_ref the reference relative
  orbit (design.target, else the given state corrected by the warm start).

Analytical design beside it: the energy-matching impulse (book Eq. 4.55; at the deputy's
periapsis with free times, GVE Eq. 4.71-4.73), else the warm start's correction at t = 0.
Truth check: |drift| <= drift_m_per_orbit (energy_match / no_drift); box: max |r - r_ref| after
t_keep, r_ref flown in truth, <= tolerance_km + position_km.
"""
from __future__ import annotations

import sys

import numpy as np

from ..constants import MAX_HORIZON_ORBITS, MAX_STEPS_PER_ORBIT
from ..models import MODEL_NAMES, get_model
from ..nlp.keeping import ImpulsePlan, Requirement, impulsive_solver
from ..io import short
from ..problem import Problem
from . import impulsive
from .common import deputy_periapsis_times, warm_state
from .results import AlternativeDesign, Impulse
from .truth import truth_flight

KEYS = impulsive.KEYS | {"requirement"}
REQUIREMENTS = ("energy_match", "no_drift", "box")
analytical_methods_apply = True
default_horizon = impulsive.default_horizon


def parse(c, raw: dict, spec, ctx) -> None:
    impulsive.parse(c, raw, spec, ctx, sys.modules[__name__])


def solve(problem: Problem, spec, progress, options):
    return impulsive.solve(problem, spec, progress, options, sys.modules[__name__])


def _keplerian_models() -> str:
    return ", ".join(m for m in MODEL_NAMES if get_model(m).keplerian)


def parse_requirement(c, raw: dict, spec, ctx) -> None:
    P = "design"
    H = spec.horizon_orbits
    req = raw.get("requirement")
    if req is None:
        c.add(f"{P}.requirement", "missing ({type: energy_match | no_drift | box})")
        return
    if not isinstance(req, dict):
        c.add(f"{P}.requirement", f"expected a mapping, got {type(req).__name__}")
        return
    Q = f"{P}.requirement"
    c.unknown(req, {"type", "tolerance_km", "samples_per_orbit", "from_orbits", "drift_orbits"}, Q)
    rt = req.get("type")
    if not isinstance(rt, str) or rt not in REQUIREMENTS:
        c.add(f"{Q}.type", "missing" if rt is None else f"expected one of {', '.join(REQUIREMENTS)}, got {short(rt)}")
        return
    r = Requirement(type=rt)
    if rt == "energy_match" and not ctx.keplerian:
        c.add(f"{Q}.type", f"energy_match needs a Keplerian model ({_keplerian_models()}, or truth with a J2 = 0 "
                           f"body), got model {spec.model}")
    if rt == "box":
        if "tolerance_km" not in req:
            c.add(f"{Q}.tolerance_km", "missing (box half-size, km)")
        r.tolerance_km = c.number(req, "tolerance_km", Q, lo=0.0, lo_open=True, default=1.0)
        r.samples_per_orbit = c.integer(req, "samples_per_orbit", Q, lo=1, default=20, hi=MAX_STEPS_PER_ORBIT)
        r.from_orbits = c.number(req, "from_orbits", Q, lo=0.0, hi=H)
        plan = spec.impulses
        if plan is not None and plan.free_times:
            if r.from_orbits is None:
                c.add(f"{Q}.from_orbits", "missing: box with free impulse times needs the time from which the box holds")
            elif r.from_orbits < plan.window_orbits[1]:
                c.add(f"{Q}.from_orbits", f"the impulse window must end by from_orbits ({r.from_orbits:g}); "
                                         f"set impulses.window_orbits accordingly")
        elif plan is not None and r.from_orbits is not None and r.from_orbits < max(plan.times_orbits):
            c.add(f"{Q}.from_orbits", f"expected >= the last impulse time {max(plan.times_orbits):g}, got {r.from_orbits:g}")
        keep_from = r.from_orbits if r.from_orbits is not None else (max(plan.times_orbits) if plan and plan.times_orbits else 0.0)
        if keep_from >= H:
            c.add(f"{Q}.from_orbits", "the box must hold over part of the horizon (keep time < horizon_orbits)")
    if rt == "no_drift":
        r.drift_orbits = c.integer(req, "drift_orbits", Q, lo=2, default=2, hi=int(MAX_HORIZON_ORBITS))
    spec.requirement = r


def check_targets(c, spec, ctx) -> None:
    """Keeping needs no target (box: an optional reference)."""


def analytical(problem: Problem, spec, maps, part, xg, target) -> AlternativeDesign:
    """The analytical design for the same requirement (see the module docstring)."""
    chief = problem.chief
    req = spec.requirement
    if req.type == "energy_match":
        return _energy_match(problem, spec, maps, part, xg)
    # no_drift / box: the analytical correction at t = 0
    after, dv, used = warm_state(spec.warm_start or "hcw", chief, xg)
    a = AlternativeDesign(method=used, impulses=[Impulse(0.0, dv)], total_dv_mps=1e3 * float(np.linalg.norm(dv)))
    if req.type == "box":
        a.reference = np.asarray(target if target is not None else after, float)
        a.extra["reference_is"] = "design.target" if target is not None else f"the given state corrected by {used}"
    return a


def _chief_polar_numeric(maps, X, s) -> tuple[float, float, float]:
    """Chief radius, radial rate and orbital rate (r0, r0dot, th0dot; book Eq. 4.34-4.35) at s."""
    import casadi as ca

    vals = maps.chief_polar(ca.DM(X), s)
    return tuple(float(ca.evalf(ca.DM(v)) if not isinstance(v, float) else v) for v in vals)


def _energy_match(problem: Problem, spec, maps, part, xg) -> AlternativeDesign:
    from ..corrections.impulse import optimal_impulse

    chief = problem.chief
    T = chief.period
    plan = spec.impulses
    # book Eq. 4.55 at the first fixed impulse time; with free times at the deputy's first
    # periapsis in the window (the GVE optimum, book Eq. 4.71-4.73; two-body, from its
    # osculating elements), else at the window start
    method = "energy-matching impulse (book Eq. 4.55)"
    sa = part.s0 + (plan.window_orbits[0] if plan.free_times else plan.times_orbits[0]) * part.Ts
    if plan.free_times:
        tp = deputy_periapsis_times(chief, xg, problem.frame_rate, plan.window_orbits[0] * T, plan.window_orbits[1] * T)
        if tp:
            sa = maps.s_of_t(tp[0])
            method = "energy-matching impulse (book Eq. 4.55) at the deputy's periapsis (GVE, Eq. 4.71-4.73)"
    Xm = part._model_state_full(xg, sa)
    X = np.array(part._lvlh(Xm, sa)).ravel()
    r0, r0d, th0d = _chief_polar_numeric(maps, Xm, sa)
    dv = optimal_impulse(X, r0, r0d, th0d, chief.body.mu, chief.a).dv
    a = AlternativeDesign(method=method, impulses=[Impulse(maps.t_of_s(sa), dv)], total_dv_mps=1e3 * float(np.linalg.norm(dv)))
    if plan.free_times:
        try:
            from ..corrections.impulse import gve_optimal_impulse
            from ..frames import lvlh_to_eci

            rd, vd = lvlh_to_eci(chief.r, chief.v, xg, chief.body, problem.frame_rate)
            gp = gve_optimal_impulse(rd, vd, chief.a, chief.body.mu)
            a.extra["gve_periapsis"] = {"time_to_periapsis_s": gp.time_to_periapsis, "dv_gve_mps": 1e3 * gp.magnitude,
                                        "dv_exact_at_periapsis_mps": 1e3 * abs(gp.dv_exact),
                                        "equations": "book Eq. 4.71-4.73 (first order) and vis-viva at periapsis"}
        except Exception as exc:  # the corrections module is owned elsewhere
            a.extra["gve_periapsis"] = {"available": False, "reason": str(exc)}
    return a


def check_flight(ctx, res: dict) -> bool:
    """The keeping requirement in truth (module docstring); fills ``res``."""
    req = ctx.spec.requirement
    if req.type == "box":
        T = ctx.problem.chief.period
        t_keep = (req.from_orbits if req.from_orbits is not None else ctx.t_last / T) * T
        fr = ctx.fly_coast(ctx.reference)
        fl = ctx.flight
        sel = fl.t >= t_keep - 1e-6
        err = np.linalg.norm(fl.lvlh[sel, :3] - fr.lvlh[sel, :3], axis=1)
        res["box_max_error_km"] = float(err.max())
        res["tolerance_km"] = req.tolerance_km
        return float(err.max()) <= req.tolerance_km + ctx.pos_tol
    dr = ctx.drift_m_per_orbit
    return bool(np.isfinite(dr) and abs(dr) <= ctx.drift_tol)


def lower_bound_of(lb, spec, chief, x_from, x_to, tof):
    if spec.requirement.type in ("no_drift", "energy_match") and hasattr(lb, "keeping_lower_bound"):
        return (lb.keeping_lower_bound(chief, x_from, tof, target="no_drift"),
                "keeping: delta a -> 0 (Keplerian no-drift) within the horizon")
    return (lb.reconfiguration_lower_bound(chief, x_from, x_to, tof),
            "to the optimized post-maneuver relative orbit (a bound for that orbit, not for the box)")


def bound_target(maps, xg, imps, target) -> np.ndarray:
    """The post-maneuver relative orbit referred back to the epoch with the HCW STM (for the
    lower bound of a keeping design: the orbit the design ends on)."""
    from ..models.hcw import hcw_stm

    n = maps.n
    x = np.asarray(xg, float).copy()
    # linear (HCW) model of the maneuvers: x_end(epoch-referred) = x0 + sum Phi(-t_k) B dv_k
    for t, dv in imps:
        x = x + hcw_stm(-t, n) @ np.concatenate([np.zeros(3), dv])
    return x


def add_extras(problem: Problem, spec, maps, L: float, entry, xg, analytical_design, reference, target, options) -> None:
    """no_drift / box: the single impulse at t = 0 solved in the model beside the K-impulse optimum
    (unless the plan is that single impulse already)."""
    plan, req = spec.impulses, spec.requirement
    if req.type in ("no_drift", "box") and not (plan.count == 1 and not plan.free_times and plan.times_orbits[0] == 0.0):
        entry.single_impulse = single_impulse(problem, spec, maps, L, xg, analytical_design, reference, options)


def single_impulse(problem: Problem, spec, maps, L: float, xg, analytical_design, reference, options) -> AlternativeDesign:
    """Minimum-norm single impulse at t = 0 for the same requirement, solved in the model (the
    exact version of the analytical one-impulse correction; the K-impulse optimum can never
    be above it when its impulse times include t = 0)."""
    from dataclasses import replace

    req = spec.requirement
    plan = ImpulsePlan(count=1, times_orbits=[0.0])
    r = Requirement(type=req.type, tolerance_km=req.tolerance_km, samples_per_orbit=req.samples_per_orbit,
                    from_orbits=(req.from_orbits if req.from_orbits is not None else
                                 (max(spec.impulses.times_orbits) if spec.impulses.times_orbits else spec.impulses.window_orbits[1]))
                    if req.type == "box" else None,
                    drift_orbits=req.drift_orbits)
    nlp = impulsive_solver(maps, kind="keeping", horizon_orbits=spec.horizon_orbits, plan=plan, requirement=r,
                           steps_per_orbit=spec.steps_per_orbit, length_km=L, transcription="single",
                           max_dv_kms=None, solver=spec.solver, epigraph=spec.epigraph)
    g = (np.asarray(analytical_design.impulses[0].dv_kms, float)[None, :] if analytical_design.impulses else np.zeros((1, 3)))
    outs, run, _ = nlp.solve([xg], [g], None, [reference], None)
    o = outs[0]
    imps = [(0.0, o.dv_kms[0])]
    sp = replace(spec, requirement=r, impulses=plan)
    a = AlternativeDesign(method="one impulse at t = 0, minimum norm, solved in the design model for the same requirement",
                          impulses=[Impulse(0.0, o.dv_kms[0])], total_dv_mps=1e3 * o.total_dv_kms, solver=run.as_dict())
    if options.verify:
        a.truth = truth_flight(problem, sp, xg, imps, L, check_flight, reference=reference)
    return a


__all__ = ["KEYS", "REQUIREMENTS", "default_horizon", "parse", "solve", "analytical", "check_flight", "single_impulse"]


# =========================================================================== nominal reference curves
def argument_of_latitude(r: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Osculating argument of latitude u (rad, unwrapped) of ECI states r, v (N, 3): the angle
    from the ascending node n = z x h to r in the orbit plane (Vallado Eq. 2-85)."""
    h = np.cross(r, v)
    hn = h / np.linalg.norm(h, axis=1)[:, None]
    node = np.cross(np.array([0.0, 0.0, 1.0])[None, :], hn)
    nn = np.linalg.norm(node, axis=1)
    node = node / np.where(nn > 1e-12, nn, 1.0)[:, None]
    cosu = np.sum(node * r, axis=1)
    sinu = np.sum(np.cross(node, r) * hn, axis=1)
    return np.unwrap(np.arctan2(sinu, cosu))


def mean_rate(t: np.ndarray, angle: np.ndarray) -> float:
    """Least-squares slope d(angle)/dt (rad/s) of an unwrapped angle sampled at t."""
    A = np.vstack([t - t.mean(), np.ones_like(t)]).T
    return float(np.linalg.lstsq(A, angle, rcond=None)[0][0])


def chief_latitude_rate(chief, span_s: float, samples_per_orbit: int = 20) -> float:
    """The chief's mean argument-of-latitude rate (rad/s, 2 pi / the draconitic period) in J2
    truth: the least-squares slope of its unwrapped osculating u over [0, span_s] (whole orbits,
    at least 10), flown with formopt.flight.fly (the deputy at the chief)."""
    from ..flight import fly

    T = chief.period
    span = max(10.0 * T, T * np.ceil(span_s / T - 1e-9))
    fl = fly("truth", chief, np.zeros(6), [], span, tail_orbits=1, samples_per_orbit=samples_per_orbit)
    return mean_rate(fl.t, argument_of_latitude(fl.X[:, 0:3], fl.X[:, 3:6]))


def hcw_periodic_curve(x0, n: float, omega: float, t) -> np.ndarray:
    """Positions (N, 3) of the periodic HCW relative orbit through the LVLH state x0 (Ginn Eq.
    4.15 with the geometry of its inverse, formopt.corrections.hcw.hcw_geometry, at the chief
    mean motion n), run at the angular rate ``omega`` instead of n, without the drift term:
    x = A cos(omega t + alpha), y = -2 A sin(omega t + alpha) + y_off, z = B cos(omega t + beta)."""
    from ..corrections.hcw import hcw_geometry

    g = hcw_geometry(np.asarray(x0, float), n)
    t = np.asarray(t, float)
    a = omega * t + g.alpha_rad
    b = omega * t + g.beta_rad
    return np.column_stack([g.A_km * np.cos(a), -2.0 * g.A_km * np.sin(a) + g.y_off_km, g.B_km * np.cos(b)])


def th_periodic_curve(th_params, rho0: float, chief, n_anom: float, t) -> np.ndarray:
    """Positions (N, 3) of the periodic Tschauner-Hempel relative orbit of ``th_params`` (rho1,
    rho2, rho3, alpha, beta; Sengupta Eq. 16-22 via formopt.corrections.th.th_periodic_state,
    LVLH by formopt.frames.th_to_lvlh) at the chief true anomaly f(t) of a Kepler orbit whose
    mean anomaly advances at ``n_anom`` (the anomalistic mean motion in J2 truth)."""
    from ..corrections.th import th_periodic_state
    from ..elements import M_from_f, f_from_M
    from ..frames import th_to_lvlh

    el = chief.elements
    M0 = M_from_f(el.f, el.e)
    out = []
    for tk in np.asarray(t, float):
        f = f_from_M(M0 + n_anom * tk, el.e)
        s = th_periodic_state(tuple(th_params), f, el.e)
        out.append(th_to_lvlh(s, f, el.e, chief.n, rho0)[:3])
    return np.array(out).reshape(-1, 3)
