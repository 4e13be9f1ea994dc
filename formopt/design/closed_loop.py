"""One closed-loop run of receding-horizon keeping (formopt.design.receding): plan with the
long-keeping engine from the estimated state, execute the first part of the plan in truth with
execution errors, navigate, replan, to the horizon; and the same run flown again from its stored
numbers (``formopt verify``).

Errors (all 1-sigma, Gaussian, independent; :class:`Errors`): ``maneuver_magnitude_pct``: |Δv|
scaled by 1 + N(0, pct / 100); ``maneuver_pointing_deg``: the direction tilted by a 2-D Gaussian
transverse deviation of that sigma per transverse axis (the tilt angle is Rayleigh distributed,
mean 1.25 sigma); ``nav_position_m`` / ``nav_velocity_mmps``: per LVLH axis on the estimated
relative position / velocity, drawn at every replanning (t = 0 included). Run r of deputy d
draws from ``numpy.random.default_rng([seed, r, d])``: a run is reproducible alone.

Flights: each executed window [t_k, t_k+1] is flown with the truth flight's arc map
(formopt.flight.coast_rows, the compiled order-10 propagator) at the steps per sample of that
cycle's plan (KeepingSCP.m_truth: the plan's own flow), restarted at every impulse and window;
the windows and their steps are stored with the run, so a re-flight is bit for bit the same.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from ..io import short
from ..fields import F
from ..problem import Problem
from .references import AXES, Reference, box_error_envelope, scp_flow, size_of

ERROR_KEYS = ("maneuver_magnitude_pct", "maneuver_pointing_deg", "nav_position_m", "nav_velocity_mmps")
SOFT_PER_KM = 1.0      # default violation cost: km/s of Δv per km of box violation (1 m/s per m), above the box multipliers
FLY_SAMPLES_PER_ORBIT = 100
MAX_RUNS = 10000
KEYS = {"plan_orbits", "execute_orbits", "runs", "seed", "errors", "violation_cost_mps_per_m"}   # design.receding

# the schema rows of design.receding (keeping's mode receding; keeping.SCHEMA includes them)
SCHEMA: tuple = (
    F("design.receding", "-", "(required with mode receding)", "mapping", "keeping, mode receding: the closed loop and its "
      "Monte Carlo runs (on the sweep executors: `formopt solve --workers N`, `--scheduler`)"),
    F("design.receding.plan_orbits", "chief orbits", "(required)", ">= 2 impulse intervals of a periodic schedule",
      "length of each plan (the scp engine over the schedule's impulses in the window)"),
    F("design.receding.execute_orbits", "chief orbits", "(required)", "> 0, <= plan_orbits",
      "part of each plan executed before replanning"),
    F("design.receding.runs", "-", "1", "integer in [1, 10000]", "Monte Carlo runs (one when every error is zero)"),
    F("design.receding.seed", "-", "0", "integer >= 0", "run r of deputy d draws from numpy default_rng([seed, r, d])"),
    F("design.receding.violation_cost_mps_per_m", "m/s per m", "1", "> 0",
      "the soft box: Δv a plan may spend per metre of box violation per sample (an exact penalty above the box "
      "multipliers: with zero errors the plans are the hard box's)"),
    F("design.receding.errors", "-", "all 0", "mapping", "1-sigma Gaussian errors (formopt.design.closed_loop)"),
    F("design.receding.errors.maneuver_magnitude_pct", "%", "0", ">= 0, < 100", "|dv| scaled by 1 + N(0, pct/100)"),
    F("design.receding.errors.maneuver_pointing_deg", "deg", "0", ">= 0, <= 90",
      "dv direction tilted by a 2-D Gaussian of this sigma per transverse axis"),
    F("design.receding.errors.nav_position_m", "m", "0", ">= 0",
      "estimated LVLH position error per axis, drawn at every replanning"),
    F("design.receding.errors.nav_velocity_mmps", "mm/s", "0", ">= 0",
      "estimated LVLH velocity error per axis, drawn at every replanning"),
)
MODES = ("plan", "receding")                                         # design.mode

@dataclass(frozen=True)
class Errors:
    """Execution and navigation errors, 1-sigma (module docstring)."""

    maneuver_magnitude_pct: float = 0.0
    maneuver_pointing_deg: float = 0.0
    nav_position_m: float = 0.0
    nav_velocity_mmps: float = 0.0

    @property
    def zero(self) -> bool:
        return all(getattr(self, k) == 0.0 for k in ERROR_KEYS)

    def as_dict(self) -> dict:
        return {k: float(getattr(self, k)) for k in ERROR_KEYS}


@dataclass(frozen=True)
class RecedingSpec:
    """``design.receding``: plan / execute windows (chief orbits), Monte Carlo runs, seed, errors."""

    plan_orbits: float
    execute_orbits: float
    runs: int = 1
    seed: int = 0
    errors: Errors = field(default_factory=Errors)
    violation_cost_mps_per_m: float = SOFT_PER_KM   # the soft box's weight (m/s per m = km/s per km)

    def as_dict(self) -> dict:
        return {"plan_orbits": self.plan_orbits, "execute_orbits": self.execute_orbits, "runs": self.runs,
                "seed": self.seed, "errors": self.errors.as_dict(), "violation_cost_mps_per_m": self.violation_cost_mps_per_m}

# =========================================================================== parse
def parse_receding(c, raw: dict, spec) -> None:
    """``design.mode`` and ``design.receding`` into spec.mode / spec.receding."""
    P = "design"
    spec.mode = c.choice(raw, "mode", P, MODES, "plan")
    if spec.mode != "receding":
        if "receding" in raw:
            c.add(f"{P}.receding", "only used with design.mode: receding")
        return
    rc = raw.get("receding")
    Q = f"{P}.receding"
    if rc is None:
        c.add(Q, "missing ({plan_orbits, execute_orbits, runs, seed, errors}) for mode receding")
        return
    if not isinstance(rc, dict):
        c.add(Q, f"expected a mapping, got {short(rc)}")
        return
    c.unknown(rc, KEYS, Q)
    for k in ("plan_orbits", "execute_orbits"):
        if k not in rc:
            c.add(f"{Q}.{k}", "missing (chief orbits)")
    H = spec.horizon_orbits
    plan = c.number(rc, "plan_orbits", Q, lo=0.0, lo_open=True)
    exe = c.number(rc, "execute_orbits", Q, lo=0.0, lo_open=True)
    runs = c.integer(rc, "runs", Q, lo=1, hi=MAX_RUNS, default=1)
    seed = c.integer(rc, "seed", Q, lo=0, default=0)
    cost = c.number(rc, "violation_cost_mps_per_m", Q, lo=0.0, lo_open=True, default=SOFT_PER_KM)
    errs = {}
    eb = rc.get("errors", {})
    if not isinstance(eb, dict):
        c.add(f"{Q}.errors", f"expected a mapping {{{', '.join(ERROR_KEYS)}}}, got {short(eb)}")
        eb = {}
    c.unknown(eb, set(ERROR_KEYS), f"{Q}.errors")
    for k in ERROR_KEYS:
        v = c.number(eb, k, f"{Q}.errors", lo=0.0, default=0.0)
        errs[k] = 0.0 if v is None else float(v)
    if plan is None or exe is None:
        return
    if exe > plan:
        c.add(f"{Q}.execute_orbits", f"expected <= plan_orbits = {plan:g}, got {exe:g}")
    if exe > H:
        c.add(f"{Q}.execute_orbits", f"expected <= the horizon ({H:.6g} orbits), got {exe:g}")
    if errs["maneuver_magnitude_pct"] >= 100.0:
        c.add(f"{Q}.errors.maneuver_magnitude_pct", f"expected < 100 (a 1-sigma percentage), got {errs['maneuver_magnitude_pct']:g}")
    if errs["maneuver_pointing_deg"] > 90.0:
        c.add(f"{Q}.errors.maneuver_pointing_deg", f"expected <= 90 (a 1-sigma angle), got {errs['maneuver_pointing_deg']:g}")
    req, imp = spec.requirement, spec.impulses
    if req is not None and req.type != "box":
        c.add(f"{P}.requirement.type", f"mode receding keeps a box (requirement type box), not {req.type}")
    if imp is not None:
        if imp.free_times:
            c.add(f"{P}.impulses", "mode receding needs fixed impulse times (a periodic schedule or times_orbits)")
        elif imp.every_orbits is not None and plan < 2 * imp.every_orbits - 1e-9:
            c.add(f"{Q}.plan_orbits", f"expected >= two impulse intervals (2 x every_orbits = {2 * imp.every_orbits:.6g}) so "
                                     f"that every plan can correct all three axes, got {plan:g}")
    if spec.joint:
        c.add(f"{P}.joint", "mode receding plans one deputy at a time")
    spec.receding = RecedingSpec(plan_orbits=float(plan), execute_orbits=float(exe), runs=int(runs or 1),
                                 seed=int(seed or 0), errors=Errors(**errs),
                                 violation_cost_mps_per_m=float(cost if cost is not None else SOFT_PER_KM))


# =========================================================================== errors (pure)
def executed_impulse(dv: np.ndarray, rng: np.random.Generator, errors: Errors) -> np.ndarray:
    """The impulse the thruster gives for a commanded LVLH ``dv`` (module docstring: magnitude
    scaled by 1 + N(0, pct/100), direction tilted by a 2-D transverse Gaussian of sigma
    ``maneuver_pointing_deg`` per axis). Draws three normals whatever the errors (so a run's
    later draws do not depend on which errors are zero)."""
    g = rng.standard_normal(3)
    dv = np.asarray(dv, float)
    n = float(np.linalg.norm(dv))
    if n == 0.0:
        return dv.copy()
    u = dv / n
    a = np.array([1.0, 0.0, 0.0]) if abs(u[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(u, a)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(u, e1)
    s = math.radians(errors.maneuver_pointing_deg)
    w = u + s * (g[1] * e1 + g[2] * e2)
    w /= np.linalg.norm(w)
    return n * (1.0 + 1e-2 * errors.maneuver_magnitude_pct * g[0]) * w


def navigation_estimate(x_lvlh: np.ndarray, rng: np.random.Generator, errors: Errors) -> np.ndarray:
    """The estimated LVLH state: the true one plus N(0, nav_position_m) per position axis and
    N(0, nav_velocity_mmps) per velocity axis (km, km/s)."""
    g = rng.standard_normal(6)
    return np.asarray(x_lvlh, float) + np.concatenate([1e-3 * errors.nav_position_m * g[:3],
                                                       1e-6 * errors.nav_velocity_mmps * g[3:]])


def run_rng(seed: int, run: int, deputy: int) -> np.random.Generator:
    return np.random.default_rng([int(seed), int(run), int(deputy)])


# =========================================================================== statistics (pure)
def box_statistics(dev: np.ndarray, tol) -> dict:
    """Per axis rms and max |dev| (km) of one flight's deviations from the reference (N, 3), and
    the fraction of samples outside the box (per-axis tolerance, or the 3-D distance)."""
    dev = np.asarray(dev, float)
    out = {a: {"rms": float(np.sqrt(np.mean(dev[:, i] ** 2))), "max": float(np.max(np.abs(dev[:, i])))}
           for i, a in enumerate(AXES)}
    if np.ndim(tol) == 1:
        outside = np.any(np.abs(dev) > np.asarray(tol, float)[None, :], axis=1)
    else:
        outside = np.linalg.norm(dev, axis=1) > float(tol)
    return {"box_error_km": out, "box_exceedance_fraction": float(np.mean(outside))}


def box_of(spec, curve, period: float) -> tuple:
    """(tolerance (km: a number or three per axis), time the box holds from (s)) of the design:
    requirement.tolerance_km, or size_fraction of the reference's largest |r| over its first
    orbit; requirement.from_orbits, else the schedule's first impulse."""
    req, plan = spec.requirement, spec.impulses
    t_from = (req.from_orbits if req.from_orbits is not None else
              (plan.offset_orbits if plan.every_orbits is not None else min(plan.times_orbits))) * period
    tol = req.tolerance_km
    if req.size_fraction is not None:
        t = np.linspace(0.0, period, 201)
        tol = (req.size_fraction * size_of(curve(t), t, period),) * 3
    return tol, t_from


# =========================================================================== one run
def _shifted_chief(problem: Problem, c6: np.ndarray):
    from ..elements import Chief

    return Chief.from_eci(problem.body, c6[:3], c6[3:6])


def fly_window(problem: Problem, c6, x_lvlh, imps_rel, span_s: float, m: int):
    """Truth flight of the LVLH state x_lvlh about the chief state c6 over [0, span_s] with the
    executed impulses [(t_rel, dv_kms LVLH)] (the truth flight's arc map, formopt.flight.coast_rows,
    m steps per sample); returns (t (N,), lvlh (N, 6), chief (6,) at the end, deputy LVLH at the end)."""
    from ..flight import apply_lvlh_dv, arc_samples, coast_rows, lvlh_offset
    from ..frames import eci_to_lvlh_batch

    body, rate = problem.body, problem.frame_rate
    T = problem.chief.period
    x12 = np.concatenate([c6, lvlh_offset(c6[:3], c6[3:], x_lvlh, body, rate)])
    ts, rows = [np.array([0.0])], [x12[None, :]]
    t_prev = 0.0
    events = sorted(imps_rel, key=lambda a: a[0]) + [(span_s, None)]
    for t_ev, dv in events:
        if t_ev > t_prev + 1e-9:
            n = arc_samples(t_prev, t_ev, FLY_SAMPLES_PER_ORBIT, T) - 1
            r = coast_rows(x12, body, t_ev - t_prev, n, m)
            ts.append(np.linspace(t_prev, t_ev, n + 1)[1:])
            rows.append(r[1:])
            x12 = r[-1].copy()
            t_prev = t_ev
        if dv is not None:
            x12 = apply_lvlh_dv(x12, np.asarray(dv, float))
            ts.append(np.array([t_ev]))
            rows.append(x12[None, :])
    t = np.concatenate(ts)
    R = np.vstack(rows)
    lv = eci_to_lvlh_batch(R[:, :6], R[:, :6] + R[:, 6:], body, rate)
    return t, lv, x12[:6].copy(), lv[-1].copy()


def run_deputy(problem: Problem, spec, deputy_index: int, run: int, curve, progress=None) -> dict:
    """One closed-loop run of one deputy (module docstring) about its box reference ``curve``
    (t_s -> LVLH positions in absolute time, formopt.design.references.reference_curve): the
    executed impulses, Δv, box statistics and per-orbit envelope, cycle counts. Never raises for
    a planner or integrator failure: the run's ``status`` is "failed" with ``error`` (the
    numbers of what was flown before it stay)."""
    from ..nlp.keeping_scp import Box, KeepingSCP
    from .common import deputy_length, formation_length, maps_for, say

    t_run = time.perf_counter()
    rs: RecedingSpec = spec.receding
    errs = rs.errors
    rng = run_rng(rs.seed, run, deputy_index)
    d = problem.deputies[deputy_index]
    chief0 = problem.chief
    T0 = chief0.period
    H = spec.horizon_orbits
    t_end = H * T0
    req, plan = spec.requirement, spec.impulses
    L = formation_length(problem, spec)
    Ld = deputy_length(spec, d.lvlh, L)
    tol, t_from = box_of(spec, curve, T0)
    sched = np.asarray(plan.times_orbits, float) * T0
    c6 = np.concatenate([chief0.r, chief0.v])
    x_true = np.asarray(d.lvlh, float).copy()
    x_est = navigation_estimate(x_true, rng, errs)
    t_k = 0.0
    flown_t, flown_r, windows = [], [], []
    executed, commanded = [], []
    cycles = []        # (plan converged, SCP iterations) per cycle
    prev = {}          # absolute impulse time -> last commanded dv (warm start)
    status, error = "ok", ""
    while t_k < t_end - 1e-6:
        te = min(t_k + rs.plan_orbits * T0, t_end)
        tx = min(t_k + rs.execute_orbits * T0, t_end)
        if t_end - tx < 1e-6 * T0:
            tx = t_end
        ck = _shifted_chief(problem, c6)
        Tk = ck.period
        in_plan = sched[(sched >= t_k - 1e-6) & (sched < te - 1e-6)]
        if len(in_plan) == 0:   # nothing to plan: coast to the next execution end
            out_dv, m_steps = [], None
        else:
            pk = replace(problem, chief=ck)
            maps = maps_for(pk, spec.model)
            rel = (in_plan - t_k) / Tk
            box = Box(tol, req.samples_per_orbit, max(0.0, (t_from - t_k) / Tk), soft_per_km=rs.violation_cost_mps_per_m)
            scp = KeepingSCP(maps, (te - t_k) / Tk, rel, box=box, steps_per_orbit=spec.nlp_steps_per_orbit, length_km=Ld,
                             min_rn_km=spec.min_rn_separation_km,
                             max_dv_kms=(spec.max_dv_mps * 1e-3 if spec.max_dv_mps else None), flow=scp_flow(spec, maps))
            shifted = (lambda tk: (lambda tt: curve(np.asarray(tt, float) + tk)))(t_k)
            g = np.array([prev.get(round(float(t), 3), np.zeros(3)) for t in in_plan])
            ref_pos = shifted(scp.sample_times_s())
            try:
                out = scp.solve(x_est, g, ref_positions=ref_pos, node_guess=Reference("nominal", curve=shifted).node_states(scp))
            except (RuntimeError, ArithmeticError, ValueError, np.linalg.LinAlgError) as exc:
                status, error = "failed", f"planner at t = {t_k / T0:.4g} orbits: {type(exc).__name__}: {exc}"[:300]
                break
            cycles.append((bool(out.success), int(out.iterations)))
            if not np.all(np.isfinite(out.dv_kms)):
                status, error = "failed", f"planner at t = {t_k / T0:.4g} orbits: {out.status} (non-finite plan)"
                break
            for t, dv in zip(in_plan, out.dv_kms):
                prev[round(float(t), 3)] = np.asarray(dv, float)
            out_dv = [(float(t), np.asarray(dv, float)) for t, dv in zip(in_plan, out.dv_kms) if t < tx - 1e-6]
            m_steps = scp.m_truth if scp.flow == "truth" else None
        if m_steps is None:
            from ..flight import initial_steps_per_sample

            m_steps = initial_steps_per_sample(ck, x_true, [], tx - t_k, FLY_SAMPLES_PER_ORBIT, rate=problem.frame_rate)
        ex = []
        for t, dv in out_dv:
            dve = executed_impulse(dv, rng, errs)
            commanded.append((t, dv))
            executed.append((t, dve))
            ex.append((t - t_k, dve))
        try:
            t_w, lv, c6, x_true = fly_window(problem, c6, x_true, ex, tx - t_k, m_steps)
        except (RuntimeError, ArithmeticError, ValueError) as exc:
            status, error = "failed", f"truth flight at t = {t_k / T0:.4g} orbits: {type(exc).__name__}: {exc}"[:300]
            break
        if not np.all(np.isfinite(lv)):
            status, error = "failed", f"truth flight at t = {t_k / T0:.4g} orbits: non-finite state"
            break
        flown_t.append(t_w[:-1] + t_k)
        flown_r.append(lv[:-1, :3])
        windows.append([float(t_k), float(tx), int(m_steps)])
        x_est = navigation_estimate(x_true, rng, errs)
        t_k = tx
        say(progress, f"run {run}: {t_k / T0:.4g} of {H:.6g} orbits, executed Δv {1e3 * sum(np.linalg.norm(v) for _, v in executed):.6g} m/s")
    out = {"run": int(run), "deputy": d.name, "status": status, "error": error,
           "total_dv_mps": 1e3 * float(sum(np.linalg.norm(v) for _, v in executed)),
           "commanded_dv_mps": 1e3 * float(sum(np.linalg.norm(v) for _, v in commanded)),
           "impulses": [{"t_s": float(tt), "dv_mps": (1e3 * np.asarray(v)).tolist()} for tt, v in executed],
           "windows": windows, "cycles": len(cycles), "cycles_not_converged": int(sum(not ok for ok, _ in cycles)),
           "scp_iterations": int(sum(n for _, n in cycles)), "flown_until_s": float(t_k)}
    out.update(flight_statistics(flown_t, flown_r, x_true, t_k, curve, t_from, tol, T0))
    out["wall_s"] = time.perf_counter() - t_run
    return out




def flight_statistics(flown_t: list, flown_r: list, x_end, t_end: float, curve, t_from: float, tol, period: float) -> dict:
    """A run's figures from its flown windows (times, LVLH positions per window, the state at
    the end): box statistics (:func:`box_statistics`) over the samples from t_from on, the
    per-orbit envelope, the smallest radial / cross-track and 3-D distances, the final state."""
    t = np.concatenate(flown_t + [np.array([t_end])]) if flown_t else np.zeros(0)
    r = np.vstack(flown_r + [np.asarray(x_end, float)[None, :3]]) if flown_r else np.zeros((0, 3))
    sel = t >= t_from - 1e-6
    out = {"samples": int(sel.sum()), "final_lvlh": np.asarray(x_end, float).tolist()}
    if sel.any():
        dev = r[sel] - curve(t[sel])
        out.update(box_statistics(dev, tol))
        out["box_error_envelope"] = box_error_envelope(t[sel], dev, period)
        out["min_rn_separation_km"] = float(np.hypot(r[:, 0], r[:, 2]).min())
        out["min_separation_km"] = float(np.linalg.norm(r, axis=1).min())
    else:
        out.update({"box_error_km": None, "box_exceedance_fraction": None})
    out["tolerance_km"] = {a: float(v) for a, v in zip(AXES, tol)} if np.ndim(tol) == 1 else float(tol)
    return out


def refly_run(problem, x0_lvlh, run: dict, curve, t_from: float, tol) -> dict:
    """A stored run flown again in truth from its own numbers: the executed impulses over the
    same windows [t_k, t_k+1] with the same steps per sample (bit for bit the solve's flights);
    returns :func:`flight_statistics` and the executed Δv (formopt verify)."""
    chief = problem.chief
    c6 = np.concatenate([chief.r, chief.v])
    x = np.asarray(x0_lvlh, float).copy()
    imps = [(float(p["t_s"]), 1e-3 * np.asarray(p["dv_mps"], float)) for p in run.get("impulses", [])]
    flown_t, flown_r = [], []
    t_k = 0.0
    for t_a, t_b, m in run["windows"]:
        ex = [(t - t_a, dv) for t, dv in imps if t_a - 1e-9 <= t < t_b - 1e-6]
        t_w, lv, c6, x = fly_window(problem, c6, x, ex, t_b - t_a, int(m))
        flown_t.append(t_w[:-1] + t_a)
        flown_r.append(lv[:-1, :3])
        t_k = t_b
    out = {"total_dv_mps": 1e3 * float(sum(np.linalg.norm(dv) for _, dv in imps))}
    out.update(flight_statistics(flown_t, flown_r, x, t_k, curve, t_from, tol, chief.period))
    return out




__all__ = ["Errors", "RecedingSpec", "ERROR_KEYS", "KEYS", "MODES", "SOFT_PER_KM", "parse_receding", "executed_impulse", "navigation_estimate", "run_rng",
           "box_statistics", "box_of", "fly_window", "run_deputy",
           "flight_statistics", "refly_run"]
