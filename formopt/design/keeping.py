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

from ..fields import F
from ..constants import MAX_HORIZON_ORBITS, MAX_IMPULSES, MAX_NLP_STEPS, MAX_STEPS_PER_ORBIT
from ..models import MODEL_NAMES, get_model
from ..nlp.keeping import ImpulsePlan, Requirement, impulsive_solver
from ..io import short
from ..problem import Problem
from . import impulsive
from . import closed_loop
from .closed_loop import parse_receding
from .common import deputy_periapsis_times, warm_state
from .references import AXES, REFERENCE_SAMPLES_PER_ORBIT, box_error_envelope, deputy_reference, scp_flow, size_of
from .results import AlternativeDesign, Impulse
from .truth import truth_flight, unverified

KEYS = impulsive.KEYS | {"requirement", "engine", "safety", "mode", "receding"}

# the schema rows of keeping's design fields: the impulsive core's, its own, then the receding mode's
SCHEMA: tuple = impulsive.SCHEMA + (
    F("design.engine", "-", "auto", "auto | full_nlp | scp",
      "keeping: full_nlp = RK4 inside one Ipopt NLP (formopt.nlp.keeping; free times, joint deputies); scp = "
      "sequential linearization, cost linear in the horizon (formopt.nlp.keeping_scp); auto = scp for a periodic "
      "schedule, a horizon > 20 orbits, design.safety, reference nominal or size_fraction, else full_nlp"),
    F("design.safety", "-", "none", "mapping", "keeping (scp): passive safety"),
    F("design.safety.min_rn_separation_km", "km", "(required)", "> 0",
      "minimum distance from the chief in the radial / cross-track plane at every box sample (e/i-vector "
      "separation; linearized about each iterate, checked again in truth)"),
    F("design.mode", "-", "plan", "plan | receding",
      "keeping: plan = one plan over the horizon; receding = plan over receding.plan_orbits, execute "
      "receding.execute_orbits in truth with execution errors, navigate, replan, to the horizon (formopt.design.receding)"),
    F("design.requirement", "-", "(required for keeping)", "mapping", "keeping requirement"),
    F("design.requirement.type", "-", "(required)", "energy_match | no_drift | box", "requirement type"),
    F("design.requirement.tolerance_km", "km", "(required for box, or size_fraction)",
      "> 0, or a mapping {radial, along_track, cross_track}",
      "box half-size: a number bounds the 3-D distance |r - r_ref|, the mapping each LVLH axis. A per-axis box "
      "needs at least two manoeuvre phases per orbit: an impulse leaves the radial and cross-track position at its "
      "own phase one orbit later unchanged, and J2 moves the radial position ~1 m per orbit in LEO (refused with "
      "every_orbits a whole number); two phases half an orbit apart leave the cross-track position at those phases "
      "unchanged too (sin(n T/2) = 0): put them away from the nodes when J2 drifts the node (an inclination "
      "difference near polar orbits)"),
    F("design.requirement.tolerance_km.radial", "km", "(required)", "> 0", "radial (x) half-size"),
    F("design.requirement.tolerance_km.along_track", "km", "(required)", "> 0", "along-track (y) half-size"),
    F("design.requirement.tolerance_km.cross_track", "km", "(required)", "> 0", "cross-track (z) half-size"),
    F("design.requirement.size_fraction", "-", "-", "(0, 1], not with tolerance_km (scp engine)",
      "per-axis half-size = this fraction of each deputy's size (largest |r_ref| over the reference's first orbit)"),
    F("design.requirement.reference", "-", "target if given, else the given state corrected by the warm start",
      "nominal | given | target",
      "box reference: nominal = the deputy's geometry as its periodic curve (HCW-given deputies: the periodic part "
      "of Ginn Eq. 4.15 through the given state at the chief's mean argument-of-latitude rate in truth; th_geometry: "
      "the periodic TH orbit at the chief's anomalistic mean motion); given / target = that state coasting"),
    F("design.requirement.samples_per_orbit", "per orbit", "20", "integer >= 1", "box sampling"),
    F("design.requirement.from_orbits", "chief orbits", "last impulse (every_orbits: the first)", "0..horizon",
      "box holds from this time"),
    F("design.requirement.drift_orbits", "chief orbits", "2", "integer >= 2", "no_drift: orbits of the drift estimate"),
) + closed_loop.SCHEMA
REQUIREMENTS = ("energy_match", "no_drift", "box")
REFERENCES = ("nominal", "given", "target")
ENGINES = ("auto", "full_nlp", "scp")
LONG_ORBITS = 20.0  # engine auto: horizons beyond this many orbits go to the scp engine
analytical_methods_apply = True
default_horizon = impulsive.default_horizon


def parse(c, raw: dict, spec, ctx) -> None:
    impulsive.parse(c, raw, spec, ctx, sys.modules[__name__])
    _parse_safety(c, raw, spec)
    _choose_engine(c, raw, spec)
    parse_receding(c, raw, spec)
    if spec.mode == "receding" and spec.engine != "scp" and spec.engine_given == "full_nlp":
        c.add("design.engine", "mode receding plans with the scp engine (engine: scp or auto)")
    if spec.mode == "receding":
        spec.engine = "scp"


def _parse_safety(c, raw: dict, spec) -> None:
    """``design.safety: {min_rn_separation_km: d}`` (passive safety: radial / cross-track distance)."""
    if "safety" not in raw:
        return
    sf = raw["safety"]
    if not isinstance(sf, dict):
        c.add("design.safety", f"expected a mapping {{min_rn_separation_km}}, got {short(sf)}")
        return
    c.unknown(sf, {"min_rn_separation_km"}, "design.safety")
    if "min_rn_separation_km" not in sf:
        c.add("design.safety.min_rn_separation_km", "missing (km)")
    spec.min_rn_separation_km = c.number(sf, "min_rn_separation_km", "design.safety", lo=0.0, lo_open=True)


def _choose_engine(c, raw: dict, spec) -> None:
    """``design.engine``: full_nlp (formopt.nlp.keeping: RK4 inside Ipopt, exact Hessian; free
    times, joint deputies), scp (formopt.nlp.keeping_scp: sequential linearization, cost linear
    in the horizon) or auto: scp for a periodic schedule, a horizon beyond LONG_ORBITS orbits, a
    safety bound, a nominal reference or a size-fraction tolerance; full_nlp otherwise (the
    shipped 10-orbit problems: both engines give the same optimum there, tests/test_keeping_long.py)."""
    P = "design"
    eng = c.choice(raw, "engine", P, ENGINES, "auto")
    spec.engine_given = eng
    plan, req = spec.impulses, spec.requirement
    if plan is None or req is None:
        return
    needs_scp = [why for cond, why in [
        (plan.every_orbits is not None, "a periodic schedule (impulses.every_orbits)"),
        (spec.horizon_orbits > LONG_ORBITS, f"a horizon beyond {LONG_ORBITS:g} orbits"),
        (spec.min_rn_separation_km is not None, "design.safety"),
        (req.reference == "nominal", "requirement.reference nominal"),
        (req.size_fraction is not None, "requirement.size_fraction")] if cond]
    scp_blockers = [why for cond, why in [(plan.free_times, "free impulse times"),
                                          (spec.joint, "joint deputies"),
                                          (req.type == "energy_match", "requirement energy_match")] if cond]
    if eng == "auto":
        eng = "scp" if needs_scp and not scp_blockers else "full_nlp"
    if eng == "scp" and scp_blockers:
        c.add(f"{P}.engine", f"the scp engine takes fixed impulse times and one deputy at a time: not {', '.join(scp_blockers)}")
    if eng == "full_nlp":
        full_only = [w for w in needs_scp if not w.startswith("a horizon") and not w.startswith("a periodic")]
        if full_only:
            c.add(f"{P}.engine", f"{', '.join(full_only)} need the scp engine (engine: scp or auto)")
        if spec.horizon_orbits > MAX_HORIZON_ORBITS:
            c.add(f"{P}.horizon_orbits", f"{spec.horizon_orbits:.6g} orbits: the full NLP takes at most {MAX_HORIZON_ORBITS:g} "
                                         f"(MAX_HORIZON_ORBITS; engine scp takes longer horizons)")
        if spec.horizon_orbits * spec.nlp_steps_per_orbit > MAX_NLP_STEPS:
            c.add(f"{P}.horizon_orbits", f"horizon_orbits x steps_per_orbit = {spec.horizon_orbits * spec.nlp_steps_per_orbit:.6g} "
                                         f"steps: the full NLP takes at most {MAX_NLP_STEPS} (MAX_NLP_STEPS; engine scp takes more)")
        if plan.count > MAX_IMPULSES:
            c.add(f"{P}.impulses", f"{plan.count} impulses: the full NLP takes at most {MAX_IMPULSES} (MAX_IMPULSES; engine scp "
                                   f"takes more)")
    spec.engine = eng


def solve(problem: Problem, spec, progress, options):
    if spec.engine == "scp":
        return solve_scp(problem, spec, progress, options)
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
    c.unknown(req, {"type", "tolerance_km", "samples_per_orbit", "from_orbits", "drift_orbits", "reference", "size_fraction"}, Q)
    rt = req.get("type")
    if not isinstance(rt, str) or rt not in REQUIREMENTS:
        c.add(f"{Q}.type", "missing" if rt is None else f"expected one of {', '.join(REQUIREMENTS)}, got {short(rt)}")
        return
    r = Requirement(type=rt)
    if rt == "energy_match" and not ctx.keplerian:
        c.add(f"{Q}.type", f"energy_match needs a Keplerian model ({_keplerian_models()}, or truth with a J2 = 0 "
                           f"body), got model {spec.model}")
    if rt != "box":
        for k in ("tolerance_km", "reference", "size_fraction", "samples_per_orbit", "from_orbits"):
            if k in req:
                c.add(f"{Q}.{k}", f"only used by type box, not {rt}")
    if rt == "box":
        _parse_tolerance(c, req, Q, r)
        r.samples_per_orbit = c.integer(req, "samples_per_orbit", Q, lo=1, default=20, hi=MAX_STEPS_PER_ORBIT)
        r.from_orbits = c.number(req, "from_orbits", Q, lo=0.0, hi=H)
        r.reference = c.choice(req, "reference", Q, REFERENCES, None)
        if r.reference == "target" and not isinstance(raw.get("target", raw.get("targets")), dict):
            c.add(f"{Q}.reference", "target needs design.target (or design.targets per deputy)")
        plan = spec.impulses
        per_axis = r.size_fraction is not None or np.ndim(r.tolerance_km) == 1
        if plan is not None and plan.every_orbits is not None:
            k_given = plan.every_given if plan.every_given is not None else plan.every_orbits
            if per_axis and abs(k_given - round(k_given)) < 1e-9:
                c.add(f"{Q}.tolerance_km", f"a per-axis box cannot be kept with impulses at a single orbital phase "
                                           f"(every_orbits = {k_given:g}): an impulse does not change the radial "
                                           f"and cross-track position at its own phase one orbit later, and J2 moves the "
                                           f"radial position about a metre per orbit in LEO; use two phases per orbit "
                                           f"(every_orbits: 0.5) or a scalar tolerance_km (3-D distance)")
            if r.from_orbits is None:
                r.from_orbits = plan.offset_orbits
            elif r.from_orbits < plan.offset_orbits:
                c.add(f"{Q}.from_orbits", f"expected >= the first impulse time offset_orbits = {plan.offset_orbits:g}, "
                                         f"got {r.from_orbits:g}")
        elif plan is not None and plan.free_times:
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


def _parse_tolerance(c, req: dict, Q: str, r: Requirement) -> None:
    """``tolerance_km``: a number (the 3-D distance |r - r_ref|) or {radial, along_track,
    cross_track} (per axis, km); or ``size_fraction`` (per axis, that fraction of each deputy's
    size: the largest |r_ref| over the reference's first orbit)."""
    if "size_fraction" in req:
        if "tolerance_km" in req:
            c.add(f"{Q}.size_fraction", "give tolerance_km or size_fraction, not both")
        r.size_fraction = c.number(req, "size_fraction", Q, lo=0.0, lo_open=True, hi=1.0)
        r.tolerance_km = (0.0, 0.0, 0.0)  # per deputy, set at solve time
        return
    if "tolerance_km" not in req:
        c.add(f"{Q}.tolerance_km", "missing (box half-size, km: a number or {radial, along_track, cross_track})")
        r.tolerance_km = 1.0
        return
    tol = req["tolerance_km"]
    if isinstance(tol, dict):
        c.unknown(tol, set(AXES), f"{Q}.tolerance_km")
        vals = []
        for a in AXES:
            if a not in tol:
                c.add(f"{Q}.tolerance_km.{a}", "missing (km)")
            vals.append(c.number(tol, a, f"{Q}.tolerance_km", lo=0.0, lo_open=True, default=1.0))
        r.tolerance_km = tuple(float(v) for v in vals)
    else:
        r.tolerance_km = c.number(req, "tolerance_km", Q, lo=0.0, lo_open=True, default=1.0)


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
        fl = ctx.flight
        ref = ctx.reference_positions(fl.t)
        sel = fl.t >= t_keep - 1e-6
        dev = fl.lvlh[sel, :3] - ref[sel]
        err = np.linalg.norm(dev, axis=1)
        axis_max = np.max(np.abs(dev), axis=0)
        res["box_max_error_km"] = float(err.max())
        res["max_box_error_km"] = {a: float(v) for a, v in zip(AXES, axis_max)}
        res["box_error_envelope"] = box_error_envelope(fl.t[sel], dev, T)
        if np.ndim(req.tolerance_km) == 1:
            tol = np.asarray(req.tolerance_km, float)
            res["tolerance_km"] = {a: float(v) for a, v in zip(AXES, tol)}
            return bool(np.all(axis_max <= tol + ctx.pos_tol))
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


def solve_scp(problem: Problem, spec, progress, options):
    """Keeping on the long-horizon engine (formopt.nlp.keeping_scp), one deputy at a time; the
    plan flown in truth (formopt.flight.fly) is what the truth block reports."""
    import time
    from dataclasses import replace

    from ..nlp.keeping_scp import Box, KeepingSCP
    from .common import check_separation, deputy_length, formation_length, maps_for, new_result, note_failures, say
    from .results import DeputyResult, solver_summary

    maps = maps_for(problem, spec.model)
    chief = problem.chief
    T = chief.period
    L = formation_length(problem, spec)
    res = new_result(problem, spec, L)
    plan, req = spec.impulses, spec.requirement
    H = spec.horizon_orbits
    spo = spec.nlp_steps_per_orbit
    runs = []
    res.warm_start = spec.warm_start or "none"
    used = set()
    build = 0.0
    for d in problem.deputies:
        tgt = spec.targets.get(d.name)
        a = analytical(problem, spec, maps, None, d.lvlh, tgt)
        used.add(a.method)
        ref = deputy_reference(problem, spec, d, a, tgt) if req.type == "box" else None
        if ref is not None and ref.kind == "nominal":  # its truth check flies against the curve (reference_lvlh)
            a.reference = None
            a.extra["reference_is"] = "the nominal curve (deputies[].reference_lvlh)"
        t0 = time.perf_counter()
        box = term = None
        if req.type == "box":
            box = Box(req.tolerance_km, req.samples_per_orbit,
                      req.from_orbits if req.from_orbits is not None else max(plan.times_orbits))
        elif req.type == "no_drift":
            last = max(plan.times_orbits)
            term = ("no_drift", req.drift_orbits or max(2, int(np.floor(H - last + 1e-9))))
        Ld = deputy_length(spec, d.lvlh, L)
        scp = KeepingSCP(maps, H, plan.times_orbits, box=box, terminal=term, steps_per_orbit=spo, length_km=Ld,
                         min_rn_km=spec.min_rn_separation_km,
                         max_dv_kms=(spec.max_dv_mps * 1e-3 if spec.max_dv_mps else None), flow=scp_flow(spec, maps))
        subsolver = scp.subsolver
        ref_pos = ref.model_positions(scp) if ref is not None else None
        req_d = req
        if req.type == "box" and req.size_fraction is not None:
            size = size_of(ref_pos, scp.sample_times_s(), T)
            tol = (req.size_fraction * size,) * 3
            scp.box = replace(box, tol_km=tol)
            req_d = replace(req, tolerance_km=tol)
        build += time.perf_counter() - t0 + scp.build_s
        g, _ = impulsive.impulse_guess(plan, [(i.t_s, i.dv_kms) for i in a.impulses], T)
        say(progress, f"solving {d.name} (scp engine: {plan.count} impulses over {H:.6g} orbits)")
        out = scp.solve(d.lvlh, g, ref_positions=ref_pos, progress=progress,
                        node_guess=ref.node_states(scp) if ref is not None else None)
        runs.append(out)
        imps = [(float(t), dv) for t, dv in zip(out.times_s, out.dv_kms)]
        spec_d = replace(spec, requirement=req_d)
        say(progress, f"verifying {d.name} in truth")
        tref = ref.for_truth() if ref is not None else None
        truth = (truth_flight(problem, spec_d, d.lvlh, imps, L, check_flight, reference=tref, target=tgt)
                 if options.verify else unverified())
        entry = DeputyResult(name=d.name, initial_lvlh=d.lvlh.tolist(), impulses=[Impulse(t, dv, t / T) for t, dv in imps],
                             total_dv_mps=1e3 * out.total_dv_kms, solver=out.as_dict(), truth=truth)
        note_failures(res, d.name, out, truth, solver="scp engine")
        if a.impulses and options.verify:
            a.truth = truth_flight(problem, spec_d, d.lvlh, [(p.t_s, p.dv_kms) for p in a.impulses], L, check_flight,
                                   reference=tref, target=tgt)
        entry.analytical = a
        x_to = bound_target(maps, d.lvlh, imps, tgt)
        entry.lower_bound = impulsive.lower_bound(problem, spec, sys.modules[__name__], d.lvlh, x_to, out.total_dv_kms)
        entry.keeping = keeping_block(problem, spec, out, ref, req_d, H, T)
        if not maps.keplerian:   # J2's differential nodal drift: the Δv per time no keeping can beat
            from ..keeping_bound import bound_report

            x_ref = np.asarray(tgt if (req.reference == "target" and tgt is not None) else d.lvlh, float)
            entry.keeping["dv_per_year_lower_bound"] = bound_report(
                chief, x_ref, H * T, req_d.tolerance_km if req.type == "box" else None, out.total_dv_kms, problem.frame_rate)
        res.deputies.append(entry)
    res.warm_start_used = sorted(used)
    res.build_s = build
    res.formulation = formulation_text(spec)
    check_separation(res, spec, False)
    res.solver = solver_summary(f"scp ({subsolver} subproblems)", runs)
    return res


def formulation_text(spec) -> str:
    req, plan = spec.requirement, spec.impulses
    if req.type == "box":
        tol = req.tolerance_km
        t = (f"{req.size_fraction:g} of the deputy's size per axis" if req.size_fraction is not None else
             ("per axis (" + ", ".join(f"{v:g}" for v in tol) + ") km" if np.ndim(tol) == 1 else f"{tol:g} km (3-D)"))
        what = f"box {t} about the {req.reference or 'default'} reference at {req.samples_per_orbit} samples/orbit"
    else:
        what = "zero along-track drift after the last impulse"
    sched = (f"every {plan.every_orbits:g} orbits from {plan.offset_orbits:g}" if plan.every_orbits is not None else
             f"at {plan.count} fixed times")
    safe = (f"; radial/cross-track distance >= {spec.min_rn_separation_km:g} km at the samples"
            if spec.min_rn_separation_km else "")
    return (f"minimum total dv, {plan.count} impulses {sched}, {what}{safe}: sequential linearization of the flow "
            f"(formopt.nlp.keeping_scp), SOCP subproblems")


def keeping_block(problem: Problem, spec, out, ref, req, H: float, T: float) -> dict:
    """The long-keeping fields of a deputy in result.json: dv_per_year_mps, the reference curve
    (reference_lvlh, REFERENCE_SAMPLES_PER_ORBIT samples per orbit over the whole horizon), the
    engine's convergence, the model's minimum radial / cross-track distance."""
    from .truth import FlightContext

    years = H * T / (365.25 * 86400.0)
    blk = {"dv_per_year_mps": 1e3 * out.total_dv_kms / years, "engine": "scp",
           "scp": {"iterations": out.iterations, "max_defect_km": out.max_defect_km, "success": out.success,
                   "min_rn_separation_model_km": out.min_rn_model_km}}
    if ref is not None:
        n = int(np.ceil(REFERENCE_SAMPLES_PER_ORBIT * H)) + 1
        t = np.linspace(0.0, H * T, n)
        if ref.curve is not None:
            r = ref.curve(t)
        else:
            ctx = FlightContext(problem=problem, spec=spec, flight=None, impulses=[(float(x), None) for x in out.times_s],
                                t_last=0.0, drift_m_per_orbit=0.0, drift_tol=0.0, pos_tol=0.0, reference=ref.state,
                                target=None)
            fr = ctx.fly_coast(ref.state, samples_per_orbit=REFERENCE_SAMPLES_PER_ORBIT)
            t = fr.t
            r = fr.lvlh[:, :3]
        blk["reference_lvlh"] = {"t_s": [float(x) for x in t], "r_km": np.asarray(r, float).tolist(), "kind": ref.kind,
                                 **{k: v for k, v in ref.info.items()}}
        tol = req.tolerance_km
        blk["tolerance_km"] = ({a: float(v) for a, v in zip(AXES, tol)} if np.ndim(tol) == 1 else float(tol))
    return blk
