"""Flying a design: a deputy propagated with impulsive velocity changes, in truth or another model.

``fly(model_name, chief, x0_lvlh, impulses, t_end_s, tail_orbits, samples_per_orbit, rate)``
returns a :class:`Flight` (the samples, the state after the last impulse and a uniform "tail"
over whole orbits after it for drift estimates). What the keeping / reconfiguration truth
checks, the solve figures and the tests fly.

Truth (two-body + J2, Ginn Eq. 3.5 + 3.20, 3.27-3.28): the compiled order-10 Stoermer-Cowell
propagator of :mod:`formopt.fastprop` in its relative form, on its fixed-chunk kernels
(:func:`formopt.fastprop.run_uniform`): every coast arc between impulses is a restart of the
multistep scheme from the state at the impulse (the chief's ECI state and the deputy's offset
from it, the offset velocity changed by C^T dv, C the chief's LVLH axes at the impulse: Ginn
Eq. 3.1 / 3.3), with the arc's own step h = arc / ((n - 1) m), n its samples and m steps per
sample for the whole flight. The kernels do not depend on the sample count, the arc lengths or
the impulse schedule: one compiled set per process serves every flight.

Error control (step doubling, as :func:`formopt.fastprop.propagate_truth`): the whole flight is
flown again at twice the step (every arc with (n - 1) m / 2 steps; m is chosen so that this is
an integer on every arc), and the fine flight's error is estimated as max |fine - coarse| /
(2^8 - 1) over the common samples plus the round-off bound of
:func:`formopt.fastprop.roundoff_bound_km`; m is raised until the estimate is below a tenth of
``tol_km`` (at most ``MAX_REFINE`` times). ``Flight.integration_error_km`` is that estimate (the
larger of the flight's and the tail's), ``Flight.propagation_method`` "sc10-compiled".

Other time-domain models (hcw, nonlinear, ss, ...), or truth with ``method="cvodes"``: cvodes
(:func:`formopt.propagate.integrate`) arc by arc, as before (no estimate, method "cvodes").
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Optional

import numpy as np

from . import fastprop
from .elements import Chief
from .frames import RATES, eci_to_lvlh_batch, lvlh_dcm
from .periods import orbit_period

DEFAULT_TOL_KM = fastprop.DEFAULT_TOL_KM
METHODS = ("auto", "fast", "cvodes")
_STEPS = {}      # exact flight inputs -> steps per sample the error control settled on (bounded)
_STEPS_MAX = 256


@dataclass
class Flight:
    """A deputy flown with impulses in a model: samples and the state after the last impulse."""

    t: np.ndarray              # (N,) s
    lvlh: np.ndarray           # (N, 6)
    X: np.ndarray              # (N, nx) model states (truth: chief ECI, deputy ECI)
    t_last: float              # time of the last impulse (0 if none)
    after_last_lvlh: np.ndarray
    after_last_X: np.ndarray
    tail_t: np.ndarray         # uniform samples from t_last (whole orbits) for drift estimates
    tail_lvlh: np.ndarray
    tail_X: np.ndarray
    tail_period: float = 0.0   # s: the orbit unit of the tail (orbit_period of the chief and model)
    integration_error_km: Optional[float] = None  # estimated max relative-position error (truth, fast)
    propagation_method: str = "cvodes"            # "sc10-compiled" / "sc10" (fast truth) or "cvodes"
    steps_per_sample: Optional[int] = None        # fast truth: steps per sample interval


def arc_samples(t0: float, t1: float, samples_per_orbit: int, period: float) -> int:
    """Samples of a coast arc [t0, t1] (both ends): max(3, ceil(spo (t1 - t0) / T) + 1)."""
    return max(3, int(math.ceil(samples_per_orbit * (t1 - t0) / period)) + 1)


def schedule(impulses, t_end_s: float, samples_per_orbit: int, period: float):
    """(arcs, impulses sorted): arcs [(t0, t1, n, dv after or None)] of the flight up to t_end_s;
    an impulse closes the arc before it (arcs shorter than 1e-9 s are skipped, as before)."""
    imps = sorted([(float(t), np.asarray(dv, float)) for t, dv in impulses], key=lambda a: a[0])
    arcs, t_prev = [], 0.0
    for t, dv in imps:
        arcs.append((t_prev, t, arc_samples(t_prev, t, samples_per_orbit, period) if t > t_prev + 1e-9 else 0, dv))
        t_prev = t
    if t_end_s > t_prev + 1e-9:
        arcs.append((t_prev, float(t_end_s), arc_samples(t_prev, t_end_s, samples_per_orbit, period), None))
    return arcs, imps


def _even_steps(m: int, ns: Sequence[int]) -> int:
    """Smallest m' >= m with (n - 1) m' even on every arc (so the coarse flight halves each arc)."""
    return m + 1 if (m % 2 and any((n - 1) % 2 for n in ns)) else m


def apply_lvlh_dv(x: np.ndarray, dv: np.ndarray) -> np.ndarray:
    """[chief, offset] after an impulse dv (LVLH components at the chief's axes now): the offset
    velocity changes by C^T dv (the position is unchanged)."""
    out = x.copy()
    out[9:12] += lvlh_dcm(x[0:3], x[3:6]).T @ dv
    return out


def _fly_arcs(chief: Chief, x0: np.ndarray, arcs, m: int, coarse: bool, use_jit):
    """Fly [chief, offset] x0 along the arcs with m steps per sample (coarse: twice the step).
    Returns [(rows (n, 12) or None, state after the arc's impulse)], the method."""
    b = chief.body
    x, out, method = x0, [], ""
    for t0, t1, n, dv in arcs:
        rows = None
        if n:
            steps = (n - 1) * m
            every = m
            if coarse:
                steps //= 2
                every = m // 2 if m % 2 == 0 else m
            rows, method = fastprop.run_uniform(x, (b.mu, b.re, b.j2), (t1 - t0) / steps, steps, every, use_jit=use_jit)
            if not np.all(np.isfinite(rows)):
                bad = int(np.argmax(~np.all(np.isfinite(rows), axis=1)))
                tb = t0 + (t1 - t0) * bad / (len(rows) - 1)
                raise RuntimeError(f"truth propagation became non-finite at t = {tb:.6g} s "
                                   f"(orbit {tb / chief.period:.3g})")
            x = rows[-1]
        if dv is not None:
            x = apply_lvlh_dv(x, dv)
        out.append((rows, x))
    return out, method


def _flight_error(chief: Chief, fine, coarse, m: int, rate: str) -> float:
    """max over arcs of the Richardson estimate on the samples the fine and coarse flights share."""
    worst = 0.0
    stride = 1 if m % 2 == 0 else 2
    for (fr, _), (cr, _) in zip(fine, coarse):
        if fr is None:
            continue
        f = _lvlh_rows(chief, fr[::stride], rate)
        c = _lvlh_rows(chief, cr, rate)
        worst = max(worst, fastprop.richardson_error_km(f, c))
    return worst


def _lvlh_rows(chief: Chief, rows: np.ndarray, rate: str) -> np.ndarray:
    return eci_to_lvlh_batch(rows[:, :6], rows[:, :6] + rows[:, 6:], chief.body, rate)


def _initial_steps(chief: Chief, x0_lvlh, arcs, span_s: float, tol_km: float, rate: str) -> int:
    """Steps per sample from :func:`formopt.fastprop.steps_per_orbit` over the whole span."""
    orbits = span_s / chief.period
    e = fastprop._chief_frame(chief, rate)[4]
    n_orb = fastprop.steps_per_orbit(e, orbits, fastprop.formation_scale(chief, np.asarray(x0_lvlh, float), orbits, rate),
                                     tol_km)
    m = 1
    for t0, t1, n, _ in arcs:
        if n:
            m = max(m, int(math.ceil(n_orb * (t1 - t0) / chief.period / (n - 1))))
    return m


def _fly_truth(chief: Chief, x0_lvlh, arcs, tail_arc, tol_km: float, rate: str, use_jit, steps: Optional[int]):
    """Fine flight + tail (rows per arc), error estimate, method, m."""
    x0 = np.asarray(x0_lvlh, float)
    d, dv = fastprop._lvlh_offsets(chief, x0[None, :], rate)
    X0 = np.concatenate([chief.r, chief.v, d[0], dv[0]])
    ns = [n for _, _, n, _ in arcs if n] + [tail_arc[2]]
    span = max(arcs[-1][1] if arcs else 0.0, tail_arc[1])
    key = (chief.r.tobytes(), chief.v.tobytes(), chief.body, x0.tobytes(), repr(arcs), repr(tail_arc), float(tol_km), rate)
    if steps is not None:
        m = int(steps)
        if m < 1:
            raise ValueError(f"steps must be >= 1, got {steps}")
    else:
        m = _STEPS.get(key) or _initial_steps(chief, x0, arcs + [tail_arc], span, tol_km, rate)
    m = _even_steps(m, ns)
    target = fastprop.TARGET_FRACTION * tol_km
    for it in range(fastprop.MAX_REFINE + 1):
        fine, method = _fly_arcs(chief, X0, arcs, m, False, use_jit)
        i_last = max([i for i, a in enumerate(arcs) if a[3] is not None], default=-1)
        x_tail0 = fine[i_last][1] if i_last >= 0 else X0
        tail, method = _fly_arcs(chief, x_tail0, [tail_arc], m, False, use_jit)
        coarse, _ = _fly_arcs(chief, X0, arcs, m, True, use_jit)
        ci = coarse[i_last][1] if i_last >= 0 else X0
        ctail, _ = _fly_arcs(chief, ci, [tail_arc], m, True, use_jit)
        total_steps = sum((n - 1) * m for n in ns)
        err = max(_flight_error(chief, fine, coarse, m, rate), _flight_error(chief, tail, ctail, m, rate))
        err += fastprop.roundoff_bound_km(chief, span / chief.period, total_steps)
        if steps is not None or err <= target or it == fastprop.MAX_REFINE:
            break
        grow = max(1.25, 1.1 * (err / target) ** (1.0 / fastprop.EST_ORDER))
        m = _even_steps(int(math.ceil(m * grow)), ns)
    if steps is None:
        if len(_STEPS) >= _STEPS_MAX:
            _STEPS.pop(next(iter(_STEPS)))
        _STEPS[key] = m
    return fine, tail[0][0], x_tail0, err, method, m


def lvlh_offset(rc, vc, x_lvlh, body, rate: str = "exact") -> np.ndarray:
    """The deputy's ECI offset from the chief [d (3), d-dot (3)] of an LVLH state (Ginn Eq. 3.1,
    3.3 inverted: d = C^T rho, d-dot = C^T (rho-dot + w x rho)), without forming the deputy's
    ECI state (no cancellation against the chief's 7000 km)."""
    from .frames import lvlh_rate

    x = np.asarray(x_lvlh, float)
    C = lvlh_dcm(np.asarray(rc, float), np.asarray(vc, float))
    w = lvlh_rate(np.asarray(rc, float), np.asarray(vc, float), body, rate)
    return np.concatenate([C.T @ x[:3], C.T @ (x[3:] + np.cross(w, x[:3]))])


def coast_rows(x12: np.ndarray, body, span_s: float, intervals: int, m: int, use_jit=None) -> np.ndarray:
    """[chief ECI, offset] rows (intervals + 1, 12) of one coast arc of ``span_s`` seconds from x12,
    sampled at ``intervals`` equal intervals of m steps each: the arc map of a truth flight
    (:func:`fly`: the same kernels, restart and step h = span / (intervals m))."""
    rows, _ = fastprop.run_uniform(np.asarray(x12, float), (body.mu, body.re, body.j2), span_s / (intervals * m),
                                   intervals * m, m, use_jit=use_jit)
    return rows


def initial_steps_per_sample(chief: Chief, x0_lvlh, impulses, t_end_s: float, samples_per_orbit: int = 100,
                             tol_km: float = DEFAULT_TOL_KM, rate: str = "exact", tail_orbits: int = 2) -> int:
    """Steps per sample interval the error control of :func:`fly` starts from for this flight
    (fastprop.steps_per_orbit over the whole span, made even)."""
    T = chief.period
    arcs, imps = schedule(impulses, t_end_s, samples_per_orbit, T)
    t_last = imps[-1][0] if imps else 0.0
    Tt = orbit_period(chief, True)
    tail_arc = (t_last, t_last + tail_orbits * Tt, int(tail_orbits) * samples_per_orbit + 1, None)
    span = max(arcs[-1][1] if arcs else 0.0, tail_arc[1])
    m = _initial_steps(chief, np.asarray(x0_lvlh, float), arcs + [tail_arc], span, tol_km, rate)
    return _even_steps(m, [n for _, _, n, _ in arcs if n] + [tail_arc[2]])


def fly(model_name: str, chief: Chief, x0_lvlh, impulses: Sequence[tuple[float, np.ndarray]], t_end_s: float,
        tail_orbits: int = 2, samples_per_orbit: int = 100, rate: str = "exact", tol_km: float = DEFAULT_TOL_KM,
        method: str = "auto", use_jit: bool | None = None, steps: Optional[int] = None) -> Flight:
    """Propagate a deputy with impulses [(t_s, dv_kms LVLH), ...] in a time-domain model (truth by
    default) to t_end_s and over ``tail_orbits`` whole orbits after the last impulse (the window of
    the drift estimate; its orbit is :func:`formopt.periods.orbit_period` of the chief and model,
    ``Flight.tail_period``: perigee to perigee in truth for an eccentric J2 chief). LVLH impulses
    are rotated to ECI with the chief's LVLH axes at the impulse.

    Samples: each coast arc [t_prev, t] has max(3, ceil(spo (t - t_prev) / T) + 1) uniform
    samples, the impulse time twice (before and after it); the tail tail_orbits * spo + 1.

    Truth: the fast propagator with error control (module docstring; ``tol_km`` the target,
    ``steps`` steps per sample instead of the control's choice, still estimated);
    ``method="cvodes"`` flies truth with cvodes instead. Other models: cvodes."""
    from .models import get_model

    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if rate not in RATES:
        raise ValueError(f"rate must be one of {RATES}, got {rate!r}")
    model = get_model(model_name, rate=rate)  # (models without a rate option ignore it)
    if model.independent != "t":
        raise ValueError("fly() integrates time-domain models")
    if method == "fast" and not model.fast_propagation:
        raise ValueError(f"method 'fast' is for the truth model only, not {model_name!r}")
    x0 = np.asarray(x0_lvlh, float)
    if x0.shape != (6,) or not np.all(np.isfinite(x0)):
        raise ValueError("x0_lvlh must be 6 finite numbers")
    if not (np.isfinite(t_end_s) and int(tail_orbits) == tail_orbits and tail_orbits >= 1 and samples_per_orbit >= 2):
        raise ValueError("t_end_s must be finite, tail_orbits an integer >= 1, samples_per_orbit >= 2")
    T = chief.period
    arcs, imps = schedule(impulses, t_end_s, samples_per_orbit, T)
    if not model.fast_propagation or method == "cvodes":
        return _fly_cvodes(model, chief, x0, imps, t_end_s, tail_orbits, samples_per_orbit, rate)
    t_last = imps[-1][0] if imps else 0.0
    Tt = orbit_period(chief, model.has_j2)
    n_tail = int(tail_orbits) * samples_per_orbit + 1
    tail_arc = (t_last, t_last + tail_orbits * Tt, n_tail, None)
    fine, tail_rows, x_after, err, meth, m = _fly_truth(chief, x0, arcs, tail_arc, tol_km, rate, use_jit, steps)
    d, dv = fastprop._lvlh_offsets(chief, x0[None, :], rate)
    X0 = np.concatenate([chief.r, chief.v, d[0], dv[0]])
    ts, rows = [np.array([0.0])], [X0[None, :]]
    for (t0, t1, n, dvi), (r, x_after_arc) in zip(arcs, fine):
        if r is not None:
            ts.append(np.linspace(t0, t1, n)[1:])
            rows.append(r[1:])
        if dvi is not None:
            ts.append(np.array([t1]))
            rows.append(x_after_arc[None, :])
    t_all = np.concatenate(ts)
    R = np.vstack(rows)
    X_all = np.hstack([R[:, :6], R[:, :6] + R[:, 6:]])        # model states: chief ECI, deputy ECI
    tail_X = np.hstack([tail_rows[:, :6], tail_rows[:, :6] + tail_rows[:, 6:]])
    xa = np.concatenate([x_after[:6], x_after[:6] + x_after[6:]])
    tail_t = np.linspace(t_last, t_last + tail_orbits * Tt, n_tail)
    body = chief.body
    return Flight(t=t_all, lvlh=eci_to_lvlh_batch(X_all[:, :6], X_all[:, 6:], body, rate), X=X_all, t_last=t_last,
                  after_last_lvlh=eci_to_lvlh_batch(xa[None, :6], xa[None, 6:], body, rate)[0], after_last_X=xa,
                  tail_t=tail_t, tail_lvlh=eci_to_lvlh_batch(tail_X[:, :6], tail_X[:, 6:], body, rate), tail_X=tail_X,
                  tail_period=Tt, integration_error_km=float(err), propagation_method=meth, steps_per_sample=m)


def _fly_cvodes(model, chief: Chief, x0, imps, t_end_s: float, tail_orbits: int, samples_per_orbit: int,
                rate: str) -> Flight:
    """The arc-by-arc cvodes flight (formopt.propagate.integrate), any time-domain model."""
    import casadi as ca

    from .nlp.lvlh_sx import ModelMaps
    from .nlp.shooting import numeric
    from .propagate import integrate

    maps = ModelMaps(model, chief, rate)
    T = chief.period
    X = numeric(maps.to_model(ca.DM(np.asarray(x0, float)), 0.0))
    ts, Xs = [np.array([0.0])], [X[None, :]]
    t_prev = 0.0
    for t, dv in imps:
        if t > t_prev + 1e-9:
            n = arc_samples(t_prev, t, samples_per_orbit, T)
            seg = integrate(model, chief, X, t_prev, t, n)
            ts.append(np.linspace(t_prev, t, n)[1:])
            Xs.append(seg[1:])
            X = seg[-1]
        X = numeric(maps.apply_dv(ca.DM(X), ca.DM(dv), t))
        ts.append(np.array([t]))
        Xs.append(X[None, :])
        t_prev = t
    t_last, X_last = t_prev, X.copy()
    if t_end_s > t_prev + 1e-9:
        n = arc_samples(t_prev, t_end_s, samples_per_orbit, T)
        seg = integrate(model, chief, X, t_prev, t_end_s, n)
        ts.append(np.linspace(t_prev, t_end_s, n)[1:])
        Xs.append(seg[1:])
    t_all = np.concatenate(ts)
    X_all = np.vstack(Xs)
    L_all = model.to_lvlh(chief, t_all, X_all)
    n_tail = tail_orbits * samples_per_orbit + 1
    Tt = orbit_period(chief, model.has_j2)
    tail = integrate(model, chief, X_last, t_last, t_last + tail_orbits * Tt, n_tail)
    tail_t = np.linspace(t_last, t_last + tail_orbits * Tt, n_tail)
    return Flight(t=t_all, lvlh=L_all, X=X_all, t_last=t_last, after_last_lvlh=model.to_lvlh(chief, [t_last], X_last[None])[0],
                  after_last_X=X_last, tail_t=tail_t, tail_lvlh=model.to_lvlh(chief, tail_t, tail), tail_X=tail,
                  tail_period=Tt, integration_error_km=None, propagation_method="cvodes")


# --------------------------------------------------------------------------- the draconitic orbit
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
    T = chief.period
    span = max(10.0 * T, T * np.ceil(span_s / T - 1e-9))
    fl = fly("truth", chief, np.zeros(6), [], span, tail_orbits=1, samples_per_orbit=samples_per_orbit)
    return mean_rate(fl.t, argument_of_latitude(fl.X[:, 0:3], fl.X[:, 3:6]))

__all__ = ["argument_of_latitude", "mean_rate", "chief_latitude_rate", "Flight", "fly", "schedule", "arc_samples", "METHODS", "lvlh_offset", "coast_rows", "initial_steps_per_sample"]
