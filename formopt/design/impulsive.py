"""The core shared by the impulsive problem types (keeping, reconfiguration): the impulse plan
and targets of the design section, the NLP of formopt.nlp.keeping (``impulsive_solver``), the
warm start from the type's analytical design, the joint solve, the truth flight and the
optimality gap against formopt.lowerbound.

A type module hands itself in as ``kind`` and provides ``parse_requirement(c, raw, spec, ctx)``,
``check_targets(c, spec, ctx)``, ``analytical(problem, spec, maps, part, xg, target)``
(an :class:`AlternativeDesign`), ``check_flight(ctx, residual) -> passed``,
``lower_bound_of(lb, chief, x_from, x_to, tof) -> (bound, what)``, ``bound_target(maps, xg,
impulses, target)`` and ``add_extras(problem, spec, maps, L, entry, xg, analytical, reference,
target, options)``.
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from ..constants import MAX_IMPULSES, MAX_SCP_IMPULSES
from ..fields import STATE, F
from ..io import short
from ..nlp.ipopt import build_count
from ..nlp.keeping import ImpulsePlan, impulsive_solver
from ..problem import Problem, finite_float
from .common import built, check_separation, formation_length, maps_for, new_result, note_failures, say
from .results import DeputyResult, DesignResult, Impulse, solver_summary
from .spec import lvlh_block
from .truth import truth_flight, unverified

KEYS = {"impulses", "target", "targets", "max_dv_mps", "epigraph"}

# the schema rows of the impulsive core's design fields (keeping and reconfiguration include them)
SCHEMA: tuple = (
    F("design.impulses", "-", "(required for keeping / reconfiguration)", "mapping", "impulse plan"),
    F("design.impulses.count", "-", "(required)", f"integer in [1, {MAX_IMPULSES}]", "number of impulses"),
    F("design.impulses.times_orbits", "chief orbits", "-", "[count] non-decreasing numbers in [0, horizon]", "fixed times"),
    F("design.impulses.free_times", "-", "false", "bool", "times are decision variables"),
    F("design.impulses.window_orbits", "chief orbits", "[0, horizon]", "[t_min, t_max]", "free-time window"),
    F("design.impulses.min_gap_orbits", "chief orbits", "0", ">= 0", "minimum spacing of free times"),
    F("design.impulses.every_orbits", "chief orbits", "-", "> 0 (fractions allowed: 0.5 = two phases per orbit); not "
      "with count / times_orbits / free_times", "periodic schedule: impulses at offset, offset + every, ... < horizon"),
    F("design.impulses.offset_orbits", "chief orbits", "0", ">= 0, < horizon", "time of the first periodic impulse"),
    F("design.impulses.unit", "-", "osculating", "osculating | draconitic",
      "orbit of every_orbits / offset_orbits: the osculating period at the epoch, or the chief's mean "
      "argument-of-latitude period in J2 truth (burns that keep their argument of latitude over the mission)"),
    F("design.target", "-", "-", "mapping", "reconfiguration / box: target relative orbit at the epoch (one deputy)"),
    F("design.target.lvlh", "-", "-", "mapping", "LVLH state"),
    F("design.target.lvlh.r_km", "km", "(required)", STATE, "position"),
    F("design.target.lvlh.v_kms", "km/s", "(required)", STATE, "velocity"),
    F("design.targets", "-", "-", "mapping deputy name -> {lvlh}", "per-deputy targets"),
    F("design.targets.<name>.lvlh", "-", "-", "mapping", "LVLH state"),
    F("design.targets.<name>.lvlh.r_km", "km", "(required)", STATE, "position"),
    F("design.targets.<name>.lvlh.v_kms", "km/s", "(required)", STATE, "velocity"),
    F("design.max_dv_mps", "m/s", "none", "> 0", "per-impulse bound"),
    F("design.epigraph", "-", "sqrt", "sqrt | square", "smooth form of the impulse norms"),
)
SHOOTING_ONLY = ("free", "objective", "weights", "secular", "closure", "integrator", "nodes_per_orbit", "compare_warm_start")


def default_horizon(keplerian: bool) -> None:
    """Keeping and reconfiguration windows have no default: ``horizon_orbits`` is required."""
    return None


# =========================================================================== parse
def parse(c, raw: dict, spec, ctx, kind) -> None:
    """The impulse plan, the type's requirement (``kind.parse_requirement``), targets, dv bound."""
    P = "design"
    for k in SHOOTING_ONLY:
        if k in raw:
            c.add(f"{P}.{k}", f"only used by type shooting, not {spec.type}")
    spec.impulses = _parse_plan(c, raw, spec.horizon_orbits, ctx.problem.chief if ctx.problem is not None else None)
    kind.parse_requirement(c, raw, spec, ctx)
    _parse_targets(c, raw, spec, ctx.names)
    kind.check_targets(c, spec, ctx)
    spec.max_dv_mps = c.number(raw, "max_dv_mps", P, lo=0.0, lo_open=True)
    spec.epigraph = c.choice(raw, "epigraph", P, ("sqrt", "square"), "sqrt")
    if "verify_orbits" in raw:
        c.add(f"{P}.verify_orbits", "only used by type shooting (keeping / reconfiguration verify the horizon)")


def _parse_plan(c, raw: dict, H: float, chief=None) -> Optional[ImpulsePlan]:
    P = "design"
    imp = raw.get("impulses")
    if imp is None:
        c.add(f"{P}.impulses", "missing ({count, times_orbits: [...]} or {count, free_times: true})")
        return None
    if not isinstance(imp, dict):
        c.add(f"{P}.impulses", f"expected a mapping, got {type(imp).__name__}")
        return None
    Q = f"{P}.impulses"
    c.unknown(imp, {"count", "times_orbits", "free_times", "window_orbits", "min_gap_orbits", "every_orbits", "offset_orbits",
                    "unit"}, Q)
    if "every_orbits" in imp or "offset_orbits" in imp or "unit" in imp:
        return _parse_periodic(c, imp, Q, H, chief)
    if "count" not in imp:
        c.add(f"{Q}.count", "missing")
    count = c.integer(imp, "count", Q, lo=1, hi=MAX_IMPULSES)
    free = c.boolean(imp, "free_times", Q, False)
    times = imp.get("times_orbits")
    if count is None:
        return None
    if free and times is not None:
        c.add(Q, "give either times_orbits or free_times: true, not both")
    elif not free and times is None:
        c.add(f"{Q}.times_orbits", "missing (or set free_times: true)")
    elif not free:
        if not isinstance(times, list) or len(times) != count or any(finite_float(t) is None for t in times):
            c.add(f"{Q}.times_orbits", f"expected {count} numbers (finite, one per impulse), got {short(times)}")
        elif any(t < 0 or t > H for t in times):
            c.add(f"{Q}.times_orbits", f"expected times inside [0, horizon_orbits = {H:g}], got {short(times)}")
        elif any(b < a for a, b in zip(times, times[1:])):
            c.add(f"{Q}.times_orbits", f"expected non-decreasing times, got {short(times)}")
        elif len(set(times)) != len(times):
            c.add(f"{Q}.times_orbits", f"two impulses at the same time, got {short(times)} (merge them)")
        else:
            return ImpulsePlan(count=count, times_orbits=[float(t) for t in times])
    else:
        win = imp.get("window_orbits", [0.0, H])
        if (not isinstance(win, list) or len(win) != 2 or any(finite_float(t) is None for t in win)
                or not 0 <= win[0] < win[1] <= H):
            c.add(f"{Q}.window_orbits", f"expected [t_min, t_max] with 0 <= t_min < t_max <= {H:g}, got {short(win)}")
            win = [0.0, H]
        gap = c.number(imp, "min_gap_orbits", Q, lo=0.0, default=0.0)
        if gap * (count - 1) > win[1] - win[0]:
            c.add(f"{Q}.min_gap_orbits", f"{count} impulses {gap:g} orbits apart do not fit the window {win}")
        return ImpulsePlan(count=count, free_times=True, window_orbits=(float(win[0]), float(win[1])), min_gap_orbits=gap)
    return None


def periodic_times(every: float, offset: float, H: float) -> list:
    """Impulse times (orbits) of a periodic schedule: offset, offset + every, ... strictly
    before the horizon H (an impulse at the end of the horizon changes nothing it keeps)."""
    n = int(np.floor((H - offset) / every - 1e-9)) + 1
    return [offset + k * every for k in range(max(n, 0)) if offset + k * every < H - 1e-9]


def _parse_periodic(c, imp: dict, Q: str, H: float, chief=None) -> Optional[ImpulsePlan]:
    """``{every_orbits: k, offset_orbits: o, unit}``: impulses at o, o + k, o + 2k, ... < horizon
    (k > 0, fractions allowed: 0.5 = two manoeuvre phases per orbit). ``unit: osculating`` (the
    default): k and o in the chief's osculating periods at the epoch, formopt's orbit; ``unit:
    draconitic``: in the chief's mean argument-of-latitude periods in J2 truth (the burns keep
    their argument of latitude over the mission instead of sliding by 1 - T_drac / T per orbit:
    12 deg in 3 days for the 7078 km SSO chief), converted to osculating orbits here."""
    for k in ("count", "times_orbits", "free_times", "window_orbits", "min_gap_orbits"):
        if k in imp:
            c.add(f"{Q}.{k}", "not with every_orbits (a periodic schedule: its count follows from the horizon)")
    if "every_orbits" not in imp:
        c.add(f"{Q}.every_orbits", "missing (offset_orbits needs every_orbits)")
        return None
    every = c.number(imp, "every_orbits", Q, lo=0.0, lo_open=True)
    offset = c.number(imp, "offset_orbits", Q, lo=0.0, default=0.0)
    unit = c.choice(imp, "unit", Q, ("osculating", "draconitic"), "osculating")
    if every is None or offset is None or unit is None:
        return None
    every_given = every
    if unit == "draconitic" and chief is not None:
        from ..flight import chief_latitude_rate

        ratio = 2.0 * np.pi / chief_latitude_rate(chief, H * chief.period) / chief.period
        every, offset = every * ratio, offset * ratio
    if offset >= H:
        c.add(f"{Q}.offset_orbits", f"expected < horizon_orbits = {H:g}, got {offset:g}")
        return None
    n_est = (H - offset) / every
    if n_est > MAX_SCP_IMPULSES:
        c.add(f"{Q}.every_orbits", f"{n_est:.6g} impulses over the horizon: at most {MAX_SCP_IMPULSES} (MAX_SCP_IMPULSES)")
        return None
    times = periodic_times(every, offset, H)
    return ImpulsePlan(count=len(times), times_orbits=times, every_orbits=float(every), offset_orbits=float(offset),
                       unit=unit, every_given=float(every_given))


def _parse_targets(c, raw: dict, spec, names: list) -> None:
    P = "design"
    if "target" in raw and "targets" in raw:
        c.add(f"{P}.target", "give target (one deputy) or targets (per deputy), not both")
    if "target" in raw:
        t = lvlh_block(c, raw["target"], f"{P}.target")
        if t is not None:
            if len(names) > 1:
                c.add(f"{P}.target", f"the problem has {len(names)} deputies: give design.targets: {{name: {{lvlh: ...}}}}")
            else:
                spec.targets = {names[0] if names else "deputy1": t}
    if "targets" in raw:
        tt = raw["targets"]
        if not isinstance(tt, dict):
            c.add(f"{P}.targets", "expected a mapping deputy name -> {lvlh: {r_km, v_kms}}")
        else:
            for k, v in tt.items():
                if names and k not in names:
                    c.add(f"{P}.targets.{k}", f"no deputy named {k!r} (deputies: {', '.join(names)})")
                    continue
                t = lvlh_block(c, v, f"{P}.targets.{k}")
                if t is not None:
                    spec.targets[k] = t


# =========================================================================== solve
def solver_options(spec, L: float) -> dict:
    """The keyword arguments of :func:`formopt.nlp.keeping.impulsive_solver` for this design."""
    return dict(kind=spec.type, horizon_orbits=spec.horizon_orbits, plan=spec.impulses, requirement=spec.requirement,
                steps_per_orbit=spec.steps_per_orbit, length_km=L, transcription=spec.transcription,
                max_dv_kms=(spec.max_dv_mps * 1e-3 if spec.max_dv_mps else None), solver=spec.solver,
                epigraph=spec.epigraph)


def solve(problem: Problem, spec, progress, options, kind) -> DesignResult:
    """Warm-start every deputy from the type's analytical design, solve (then jointly, with
    ``joint``), fly the optimum in truth, add the type's extras and the optimality gap."""
    maps = maps_for(problem, spec.model)
    chief = problem.chief
    L = formation_length(problem, spec)
    res = new_result(problem, spec, L)
    plan = spec.impulses
    H = spec.horizon_orbits
    T = chief.period
    joint = spec.joint and len(problem.deputies) > 1
    kw = solver_options(spec, L)
    say(progress, f"building {spec.type} NLP ({spec.model}, {plan.count} impulse(s), {H:g} orbits)")
    b0 = build_count()
    nlp = impulsive_solver(maps, **kw)
    res.formulation = nlp.formulation
    res.build_s = built(nlp, b0)
    part = nlp.parts[0]
    # analytical designs and warm starts, per deputy
    analyticals, guesses, tguess, refs, tgts = [], [], [], [], []
    for d in problem.deputies:
        a = kind.analytical(problem, spec, maps, part, d.lvlh, spec.targets.get(d.name))
        analyticals.append(a)
        g, tg = impulse_guess(plan, [(i.t_s, i.dv_kms) for i in a.impulses], T)
        guesses.append(g)
        tguess.append(tg)
        refs.append(a.reference)
        tgts.append(spec.targets.get(d.name))
    res.warm_start = spec.warm_start or "none"
    res.warm_start_used = sorted({a.method for a in analyticals})
    runs, results = [], []
    for i, d in enumerate(problem.deputies):
        say(progress, f"solving {d.name}" + (" (independently, to warm-start the joint solve)" if joint else ""))
        outs, run, _ = nlp.solve([d.lvlh], [guesses[i]], [tgts[i]], [refs[i]], [tguess[i]])
        runs.append(run)
        results.append((d, outs[0]))
    if joint:
        res.independent = {"total_dv_mps": [1e3 * o.total_dv_kms for _, o in results],
                           "status": [o.solve.status for _, o in results]}
        say(progress, f"building the joint NLP ({len(problem.deputies)} deputies, min separation {spec.min_separation_km} km)")
        b0 = build_count()
        jnlp = impulsive_solver(maps, **kw, n_deputies=len(problem.deputies), min_separation_km=spec.min_separation_km,
                                separation_samples_per_orbit=spec.separation_samples_per_orbit)
        res.build_s += built(jnlp, b0)
        jg = [o.dv_kms for _, o in results]
        jt = [list(o.times_s / T) if plan.free_times else None for _, o in results]
        outs, run, sep = jnlp.solve([d.lvlh for d in problem.deputies], jg, tgts, refs, jt)
        runs = [run]
        results = list(zip(problem.deputies, outs))
        res.min_separation_model_km = sep
        res.joint = True
    for i, (d, out) in enumerate(results):
        run = out.solve
        imps = [(float(t), dv) for t, dv in zip(out.times_s, out.dv_kms)]
        say(progress, f"verifying {d.name} in truth")
        truth = (truth_flight(problem, spec, d.lvlh, imps, L, kind.check_flight, reference=refs[i], target=tgts[i])
                 if options.verify else unverified())
        entry = DeputyResult(name=d.name, initial_lvlh=d.lvlh.tolist(), impulses=[Impulse(t, dv, t / T) for t, dv in imps],
                             total_dv_mps=1e3 * out.total_dv_kms, solver=run.as_dict(), truth=truth)
        note_failures(res, d.name, run, truth)
        a = analyticals[i]
        if a.impulses and options.verify:
            a.truth = truth_flight(problem, spec, d.lvlh, [(p.t_s, p.dv_kms) for p in a.impulses], L, kind.check_flight,
                                   reference=refs[i], target=tgts[i])
        entry.analytical = a
        kind.add_extras(problem, spec, maps, L, entry, d.lvlh, a, refs[i], tgts[i], options)
        x_to = kind.bound_target(maps, d.lvlh, imps, tgts[i])
        entry.lower_bound = lower_bound(problem, spec, kind, d.lvlh, x_to, out.total_dv_kms)
        res.deputies.append(entry)
    check_separation(res, spec, joint)
    res.solver = solver_summary(spec.solver, runs)
    return res


def impulse_guess(plan: ImpulsePlan, imps, T: float):
    """Warm start (dv (K, 3), times in orbits or None) from analytical impulses [(t_s, dv)]:
    each analytical impulse goes to the nearest slot (fixed times) or takes a slot's time
    (free times; the others spread uniformly over the window)."""
    K = plan.count
    g = np.zeros((K, 3))
    if not plan.free_times:
        for t, dv in imps:
            k = int(np.argmin(np.abs(np.array(plan.times_orbits) * T - t)))
            g[k] += dv
        return g, None
    lo, hi = plan.window_orbits
    tg = list(lo + (hi - lo) * (np.arange(K) + 0.5) / K)
    used = set()
    for t, dv in imps:
        to = min(max(t / T, lo), hi)
        free = [k for k in range(K) if k not in used]
        if not free:
            break
        k = min(free, key=lambda j: abs(tg[j] - to))
        used.add(k)
        tg[k], g[k] = to, dv
    order = np.argsort(tg, kind="stable")
    return g[order], [float(tg[k]) for k in order]


def lower_bound(problem: Problem, spec, kind, x_from, x_to, dv_opt_kms: float) -> Optional[dict]:
    """Optimality gap against formopt.lowerbound (near-circular chief), or None if unavailable;
    the type's ``lower_bound_of`` picks the bound."""
    try:
        from .. import lowerbound as lb
    except ImportError:
        return None
    chief = problem.chief
    if chief.e > 0.01:
        return {"available": False, "reason": f"chief e = {chief.e:.3g} > 0.01: the bound assumes a near-circular chief"}
    import warnings

    tof = spec.horizon_orbits * chief.period
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            b, what = kind.lower_bound_of(lb, spec, chief, x_from, x_to, tof)
    except Exception as exc:
        return {"available": False, "reason": f"{type(exc).__name__}: {exc}"}
    dv_lb = float(b["dv_kms"])
    ratio = dv_opt_kms / dv_lb if dv_lb > 0 else float("inf")
    return {"available": True, "variant": b.get("variant"), "dv_mps": 1e3 * dv_lb, "ratio": ratio,
            "label": f"{ratio:.3f} x LB({b.get('variant')})", "bound": what,
            "model_note": "Keplerian near-circular linear (HCW) bound; J2 and nonlinearity are not in it"}


__all__ = ["KEYS", "default_horizon", "parse", "solve", "solver_options", "impulse_guess", "lower_bound"]
