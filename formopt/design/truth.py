"""Truth checks: a design flown again in the truth model (two-body + J2, the problem's LVLH frame
rate) and held against its requirement.

Shooting: |secular along-track drift| (formopt.truth_check: slope of the per-orbit mean of y over
``verify_orbits``) <= drift_m_per_orbit, and for Keplerian models the truth closure
|r(NT) - r(0)| <= position_km. Impulsive designs (keeping, reconfiguration) are flown with
their impulses over the horizon (formopt.nlp.keeping.fly); the drift over the whole
orbits after the last impulse (at least 2) is measured and the problem type's module judges
its requirement (``check_flight``). Defaults scale with the formation size L:
drift_m_per_orbit = 0.1 L[km] m/orbit, position_km = 1e-3 L. A flight that fails (integrator
error, divergence) is a failed check, reported and never raised.
"""
from __future__ import annotations

import math
from typing import Callable

import numpy as np

from ..io import failure_reason, native_stderr
from ..metrics import along_track_drift, energy_mismatch
from ..nlp.keeping import fly
from ..problem import Problem
from ..truth_check import verify_in_truth
from .common import tolerances
from .results import TruthResult


def unverified() -> TruthResult:
    """The truth block of a run asked not to verify (``solve_problem(..., verify=False)``):
    ``verified`` false, ``passed`` null, no residuals."""
    return TruthResult(kind="skipped", passed=None, tolerances={}, requirement_residual={})


def failed_truth(spec, L: float, what: str, exc: BaseException) -> TruthResult:
    """The truth check of a design whose flight in truth failed: the numbers null, ``passed``
    false, and the one-line reason."""
    drift_tol, pos_tol = tolerances(spec, L)
    t = getattr(exc, "t_s", None)
    msg = f"truth check ({what}): integration failed" + (f" at t = {t:.6g} s" if t is not None else "") + f": {failure_reason(exc)}"
    return TruthResult(kind="failed", passed=False, tolerances={"drift_m_per_orbit": drift_tol, "position_km": pos_tol},
                       error=msg)


def guarded(check: Callable[..., TruthResult], spec, L: float, what: str, *args, **kw) -> TruthResult:
    """Run a truth check with cvodes' console output kept off the terminal; a failure becomes a
    failed check (reported, never raised)."""
    try:
        with native_stderr([]):
            out = check(*args, **kw)
    except (RuntimeError, ArithmeticError, ValueError) as exc:
        return failed_truth(spec, L, what, exc)
    if out.final_lvlh is not None and not np.all(np.isfinite(out.final_lvlh)):
        out = failed_truth(spec, L, what, RuntimeError("the state became non-finite (diverged)"))
    return out


def truth_shooting(problem: Problem, spec, x0, keplerian: bool, L: float) -> TruthResult:
    """Shooting: the designed state re-propagated in truth over ``verify_orbits``."""
    return guarded(_shooting_run, spec, L, "shooting", problem, spec, x0, keplerian, L)


def _shooting_run(problem: Problem, spec, x0, keplerian: bool, L: float) -> TruthResult:
    drift_tol, pos_tol = tolerances(spec, L)
    orbits = spec.verify_orbits or max(10.0, spec.horizon_orbits)
    traj, m = verify_in_truth(problem.chief, x0, orbits, samples_per_orbit=100, rate=problem.frame_rate)
    drift = m["along_track_drift_m_per_orbit"]
    resid = {"along_track_drift_m_per_orbit": drift}
    ok = bool(np.isfinite(drift) and abs(drift) <= drift_tol)
    if keplerian:
        k = int(round(spec.horizon_orbits * 100))
        clo = float(np.linalg.norm(traj.lvlh[k, :3] - np.asarray(x0)[:3]))
        resid["closure_residual_km"] = clo
        ok = ok and clo <= pos_tol
    return TruthResult(kind="shooting", passed=ok, along_track_drift_m_per_orbit=drift, verify_orbits=orbits,
                       requirement_residual=resid,
                       tolerances={"drift_m_per_orbit": drift_tol, "position_km": pos_tol if keplerian else None},
                       final_lvlh=traj.lvlh[-1].tolist(), propagation_method=traj.method,
                       integration_error_km=m.get("integration_error_km"), positions=(traj.t, traj.lvlh[:, :3]))


def truth_flight(problem: Problem, spec, xg, impulses, L: float, check_flight, reference=None, target=None,
                 as_stored: bool = True) -> TruthResult:
    """Impulsive designs: fly impulses [(t_s, dv_kms)] in truth over the horizon; ``check_flight``
    (the problem type's) evaluates the requirement there.

    The impulses are flown as the result document stores them (dv in m/s, read back as 1e-3 x
    the stored value by ``formopt verify``): 1e-3 (1e3 dv) differs from dv in the last bit for
    some dv, and over a 30-day flight with hundreds of impulses those bits moved the re-flown
    figures by up to 3e-8 and the round-off-level integration error estimate by 1e-3 (measured,
    leo_cluster_keeping_30d), so the flight and its re-flight now take the same numbers.
    ``as_stored=False``: the impulses are already the document's (formopt verify)."""
    stored = [(float(t), 1e-3 * (1e3 * np.asarray(dv, float)) if as_stored else np.asarray(dv, float)) for t, dv in impulses]
    return guarded(_flight_run, spec, L, spec.type, problem, spec, xg, stored, L, check_flight, reference, target)


def _flight_run(problem: Problem, spec, xg, impulses, L: float, check_flight, reference, target) -> TruthResult:
    chief = problem.chief
    T = chief.period
    H = spec.horizon_orbits
    drift_tol, pos_tol = tolerances(spec, L)
    t_last = max([t for t, _ in impulses], default=0.0)
    tail = max(2, int(math.floor(H - t_last / T + 1e-9)))
    fl = fly("truth", chief, xg, impulses, H * T, tail_orbits=tail, rate=problem.frame_rate)
    dr = along_track_drift(fl.tail_t - fl.tail_t[0], fl.tail_lvlh[:, 1], fl.tail_period, fl.tail_lvlh[:, 4])["mean_y"] * 1e3
    res = {"along_track_drift_m_per_orbit": dr}
    Xa = fl.after_last_X
    res["energy_mismatch_after_last_km2_s2"] = float(energy_mismatch(Xa[None, :6], Xa[None, 6:], chief.body.mu)[0])
    ctx = FlightContext(problem=problem, spec=spec, flight=fl, impulses=impulses, t_last=t_last, drift_m_per_orbit=dr,
                        drift_tol=drift_tol, pos_tol=pos_tol, reference=reference, target=target)
    ok = check_flight(ctx, res)
    flown = flown_separations(fl.lvlh[:, :3])
    if "max_box_error_km" in res:
        flown["max_box_error_km"] = dict(res["max_box_error_km"])
    if "box_error_envelope" in res:
        flown["box_error_envelope"] = res.pop("box_error_envelope")
    d_rn = getattr(spec, "min_rn_separation_km", None)
    if d_rn:
        res["min_rn_separation_km"] = flown["min_rn_separation_km"]
        ok = bool(ok) and flown["min_rn_separation_km"] >= d_rn - pos_tol
    # the flight names its propagator and error estimate (formopt.flight: the fast truth propagator with
    # its estimate; cvodes arc by arc: none)
    return TruthResult(kind="flight", passed=bool(ok), along_track_drift_m_per_orbit=dr, drift_window_orbits=tail,
                       requirement_residual=res, propagation_method=getattr(fl, "propagation_method", "cvodes"),
                       integration_error_km=getattr(fl, "integration_error_km", None),
                       tolerances={"drift_m_per_orbit": drift_tol, "position_km": pos_tol},
                       final_lvlh=fl.lvlh[-1].tolist(), positions=(fl.t, fl.lvlh[:, :3]), flown=flown)


def flown_separations(r: np.ndarray) -> dict:
    """Smallest distances from the chief over flown LVLH positions r (N, 3): in the radial /
    cross-track plane, hypot(x, z) (passive safety: the e/i-vector separation), and in 3-D."""
    r = np.asarray(r, float)
    return {"min_rn_separation_km": float(np.min(np.hypot(r[:, 0], r[:, 2]))),
            "min_separation_km": float(np.min(np.linalg.norm(r, axis=1)))}


class FlightContext:
    """What a problem type's ``check_flight(ctx, residual) -> passed`` sees: the truth flight of
    the design and the numbers around it; ``fly_coast(x0)`` flies a state without impulses over
    the same horizon (a target or reference orbit)."""

    def __init__(self, *, problem, spec, flight, impulses, t_last, drift_m_per_orbit, drift_tol, pos_tol, reference, target):
        self.problem, self.spec, self.flight, self.impulses = problem, spec, flight, impulses
        self.t_last, self.drift_m_per_orbit, self.drift_tol, self.pos_tol = t_last, drift_m_per_orbit, drift_tol, pos_tol
        self.reference, self.target = reference, target

    def fly_coast(self, x0, samples_per_orbit: int = 100):
        chief = self.problem.chief
        zero = [(t, np.zeros(3)) for t, _ in self.impulses]
        return fly("truth", chief, x0, zero, self.spec.horizon_orbits * chief.period, tail_orbits=2,
                   samples_per_orbit=samples_per_orbit, rate=self.problem.frame_rate)

    def reference_positions(self, t):
        """The box reference at the flight's times t: a curve (callable t -> (N, 3)) evaluated, or
        a coasting LVLH state flown in truth with the same impulse schedule (zero impulses)."""
        if callable(self.reference):
            return np.asarray(self.reference(np.asarray(t, float)), float)
        fr = self.fly_coast(self.reference)
        if len(fr.t) == len(t) and np.max(np.abs(fr.t - t)) < 1e-6:
            return fr.lvlh[:, :3]
        return np.column_stack([np.interp(t, fr.t, fr.lvlh[:, k]) for k in range(3)])


__all__ = ["unverified", "failed_truth", "guarded", "truth_shooting", "truth_flight", "FlightContext", "flown_separations"]
