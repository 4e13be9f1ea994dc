"""Problem type ``reconfiguration``: the minimum-dv impulses that take each deputy onto its
target relative orbit (design.target / design.targets, LVLH at the epoch) by the end of the
horizon, in the design model (formopt.nlp.keeping).

Analytical design beside it: the HCW two-impulse transfer (HCW STM, Ginn after Eq. 4.28) at the
first and last impulse times (free times: the window's ends). Truth check:
|r(H) - r_target(H)| <= position_km, the target relative orbit flown in truth. Lower bound:
formopt.lowerbound.reconfiguration_lower_bound to the target.
"""
from __future__ import annotations

import sys

import numpy as np

from ..nlp.keeping import Requirement
from ..problem import Problem
from . import impulsive
from .results import AlternativeDesign, Impulse

KEYS = set(impulsive.KEYS)
SCHEMA = impulsive.SCHEMA  # the impulsive core's design fields (formopt.schema)
analytical_methods_apply = False  # no single-impulse analytical method: the two-impulse design is the analytical one
default_horizon = impulsive.default_horizon


def parse(c, raw: dict, spec, ctx) -> None:
    impulsive.parse(c, raw, spec, ctx, sys.modules[__name__])


def solve(problem: Problem, spec, progress, options):
    return impulsive.solve(problem, spec, progress, options, sys.modules[__name__])


def parse_requirement(c, raw: dict, spec, ctx) -> None:
    if raw.get("requirement") is not None:
        c.add("design.requirement", "not used by type reconfiguration (the requirement is the target)")
    spec.requirement = Requirement(type="reconfiguration")


def check_targets(c, spec, ctx) -> None:
    missing = [n for n in ctx.names if n not in spec.targets]
    if not spec.targets or missing:
        c.add("design.target", "missing: reconfiguration needs a target relative orbit"
              + (f" for {', '.join(missing)}" if missing and spec.targets else ""))


def analytical(problem: Problem, spec, maps, part, xg, target) -> AlternativeDesign:
    """HCW two-impulse transfer to the target (Ginn after Eq. 4.28): with Phi the HCW STM and
    B = [0; I], Phi(tf - t1) B dv1 + Phi(tf - t2) B dv2 = Phi(tf) (x_target - x0)."""
    from ..models.hcw import hcw_stm

    chief = problem.chief
    T = chief.period
    plan = spec.impulses
    n = chief.n
    if plan.free_times:
        t1, t2 = plan.window_orbits[0] * T, plan.window_orbits[1] * T
    else:
        t1, t2 = plan.times_orbits[0] * T, plan.times_orbits[-1] * T
    tf = spec.horizon_orbits * T
    a = AlternativeDesign(method="hcw two-impulse (HCW STM, Ginn after Eq. 4.28)")
    if plan.count < 2 or abs(t2 - t1) < 1e-9:
        a.extra["note"] = "needs two distinct impulse times"
        return a
    B = np.vstack([np.zeros((3, 3)), np.eye(3)])
    A = np.hstack([hcw_stm(tf - t1, n) @ B, hcw_stm(tf - t2, n) @ B])
    rhs = hcw_stm(tf, n) @ (np.asarray(target) - np.asarray(xg))
    if np.linalg.cond(A) > 1e12:
        a.extra["note"] = "HCW two-impulse system singular for these times"
        return a
    sol = np.linalg.solve(A, rhs).reshape(2, 3)
    a.impulses = [Impulse(t1, sol[0]), Impulse(t2, sol[1])]
    a.total_dv_mps = 1e3 * float(np.sum(np.linalg.norm(sol, axis=1)))
    return a


def check_flight(ctx, res: dict) -> bool:
    """The final state against the target relative orbit flown in truth over the same horizon."""
    ft = ctx.fly_coast(ctx.target)
    fl = ctx.flight
    e_r = float(np.linalg.norm(fl.lvlh[-1, :3] - ft.lvlh[-1, :3]))
    e_v = float(np.linalg.norm(fl.lvlh[-1, 3:] - ft.lvlh[-1, 3:]))
    res["final_position_error_km"] = e_r
    res["final_velocity_error_mps"] = 1e3 * e_v
    return e_r <= ctx.pos_tol


def lower_bound_of(lb, spec, chief, x_from, x_to, tof):
    return lb.reconfiguration_lower_bound(chief, x_from, x_to, tof), "to the target relative orbit"


def bound_target(maps, xg, imps, target) -> np.ndarray:
    return target


def add_extras(problem: Problem, spec, maps, L: float, entry, xg, analytical_design, reference, target, options) -> None:
    entry.target_lvlh = target.tolist()


__all__ = ["KEYS", "default_horizon", "parse", "solve", "analytical", "check_flight"]
