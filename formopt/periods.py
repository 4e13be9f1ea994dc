"""The unit of "one orbit": the chief's anomalistic period in truth (J2, eccentric) or its
osculating Keplerian period at the epoch.

Under J2 an eccentric chief is not periodic, and its osculating period at the epoch is not the
time between its perigee passages: the osculating semi-major axis carries the J2 short-period
terms of the epoch's position (heo_pair, e = 0.8, a = 42520.9 km, i = 28 deg: osculating
period 87259.93 s; perigee to perigee in truth 87259.38 s with the epoch at apogee, 86862.90 s
with the epoch at perigee, 397 s less). Per-orbit windows cut at multiples of the osculating
period then slide against the motion (the fast perigee passage moves through the windows) and
the per-orbit means show a pseudo-drift. So:

- :func:`anomalistic_period` (chief): the mean time between the chief's perigee passages as
  flown in the truth dynamics (two-body + J2, the chief alone): a cvodes integration of the
  chief (rtol = atol = 1e-12) over ``ANOMALISTIC_INTERVALS + 1`` osculating periods, the
  passages bracketed where r.v changes sign from - to + on the samples and refined by Newton's
  method on g(t) = r.v (g' = v.v + r.a) with short integrations from the bracketing sample; the
  mean interval (t_last - t_first) / (passages - 1). Cached per chief (state and body).
- :func:`secular_anomalistic_period`: the first-order secular J2 theory 2 pi / n_bar,
  n_bar = n [1 + 3/4 J2 (Re/p)^2 sqrt(1 - e^2) (3 cos^2 i - 1)] (Brouwer 1959; e.g. Vallado,
  Fundamentals of Astrodynamics, Eq. 9-41; not in the seeds), with the osculating elements at
  the epoch standing in for the mean ones. It differs from the truth passages by the J2
  short-period terms of the epoch's osculating elements (measured in tests/test_periods.py,
  secular minus truth: heo_pair -9.33 s from an apogee epoch, +387.15 s from a perigee epoch,
  +13.27 s at f = 90 deg, i.e. up to 4.5e-3 of the period; a LEO chief with e = 0.05, +1.44 s
  from perigee, -0.98 s at f = 90 deg).

Cost (2-core VM, shared): heo_pair 40-60 ms per chief (the 4-orbit cvodes run 26-35 ms, 8-10
Newton steps of 0.6-0.9 ms), a LEO e = 0.01 chief 12 ms, plus 16 ms once per process to build
the two integrators; cached calls 30 us.
- :func:`orbit_period` (chief, has_j2): the unit of "one orbit" for spans and every per-orbit
  metric: the anomalistic period when the model has J2 (and the body's J2 is not zero) and the
  chief's osculating eccentricity is at least ``PERIGEE_E_MIN``; else the osculating Keplerian
  period at the epoch (Chief.period), so circular and two-body cases keep their numbers exactly.

Threshold (measured, LEO a (1 - e) = 7000 km, i = 45 deg, 6 orbits in truth): e = 0.0005: the
r.v sign changes are irregular (11-12 "passages" in 6 orbits, intervals spread over 4100 s:
the J2 short-period oscillation of the osculating eccentricity, ~1e-3 here, is larger than e);
e = 0.001: regular, intervals within 0.3 s, but the mean depends on the epoch's argument of
latitude by 2 s; e = 0.01: intervals within 0.014 s; e = 0.1: 0.001 s. PERIGEE_E_MIN = 0.01 (ten
times the short-period eccentricity oscillation of a LEO chief), so e = 0.001 LEO chiefs
(sso_leo_shooting, leo_cluster_keeping) keep the osculating period.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from .cache import register
from .elements import TWO_PI, Chief

PERIGEE_E_MIN = 0.01
"""Smallest osculating chief eccentricity for which 'one orbit' is perigee to perigee (module doc)."""

ANOMALISTIC_INTERVALS = 3
"""Perigee-to-perigee intervals averaged by :func:`anomalistic_period`."""

CHIEF_RTOL = 1e-12
SAMPLES_PER_ORBIT = 64

DEF_ANOMALISTIC = "anomalistic (perigee to perigee in truth)"
DEF_OSCULATING = "osculating Keplerian at epoch"

_INTEGRATORS = register("chief")  # bounded LRU (formopt.cache)
_CACHE: dict = {}


# --------------------------------------------------------------------------- pure formulas
def j2_secular_mean_motion(n: float, e: float, i: float, p: float, re: float, j2: float) -> float:
    """First-order secular rate of the mean anomaly under J2 (rad/s):
    n_bar = n [1 + 3/4 J2 (Re/p)^2 sqrt(1 - e^2) (3 cos^2 i - 1)] (Brouwer 1959; Vallado Eq. 9-41)."""
    return float(n * (1.0 + 0.75 * j2 * (re / p) ** 2 * np.sqrt(1.0 - e**2) * (3.0 * np.cos(i) ** 2 - 1.0)))


def secular_anomalistic_period(chief: Chief) -> float:
    """2 pi / n_bar of :func:`j2_secular_mean_motion` with the osculating elements at the epoch
    as the mean elements (s)."""
    el, b = chief.elements, chief.body
    return TWO_PI / j2_secular_mean_motion(chief.n, el.e, el.i, el.p, b.re, b.j2)


def uses_anomalistic(chief: Chief, has_j2: bool) -> bool:
    """True if 'one orbit' of this chief in a model with/without J2 is its anomalistic period."""
    return bool(has_j2) and chief.body.j2 != 0.0 and chief.e >= PERIGEE_E_MIN


def orbit_definition(chief: Chief, has_j2: bool) -> str:
    """Name of the unit :func:`orbit_period` returns."""
    return DEF_ANOMALISTIC if uses_anomalistic(chief, has_j2) else DEF_OSCULATING


def orbit_period(chief: Chief, has_j2: bool) -> float:
    """The unit of 'one orbit' (s): :func:`anomalistic_period` for a J2 model and a chief with
    e >= PERIGEE_E_MIN, else the osculating Keplerian period at the epoch (Chief.period)."""
    return anomalistic_period(chief) if uses_anomalistic(chief, has_j2) else chief.period


def describe_period(chief: Chief, has_j2: bool, period: float) -> str:
    """Definition of a caller's orbit unit: the anomalistic or osculating period when it is one of
    them (to 1e-12 relative), else 'given by the caller'."""
    if abs(period - chief.period) <= 1e-12 * chief.period:
        return DEF_OSCULATING
    if uses_anomalistic(chief, has_j2) and abs(period - anomalistic_period(chief)) <= 1e-12 * period:
        return DEF_ANOMALISTIC
    return "given by the caller"


def model_has_j2(name: str) -> bool:
    """Whether the model ``name`` (formopt.models) has J2 dynamics (truth, ss, ss2)."""
    from .models import get_model

    return bool(get_model(name).has_j2)


# --------------------------------------------------------------------------- truth chief
def _chief_integrator(n_out: int) -> ca.Function:
    """cvodes integrator of the chief alone, two-body + J2 (Ginn Eq. 3.30-3.31 / book Eq. 4.97),
    on tau in [0, 1] with the span S as a parameter: p = [mu, Re, J2, S]; n_out uniform outputs."""
    fn = _INTEGRATORS.get(n_out)
    if fn is None:
        x = ca.SX.sym("x", 6)
        p = ca.SX.sym("p", 4)
        ode = p[3] * ca.vertcat(x[3:], _accel_sx(x[:3], p[0], p[1], p[2]))
        opts = {"abstol": CHIEF_RTOL, "reltol": CHIEF_RTOL, "max_num_steps": 500000, "linear_multistep_method": "adams"}
        fn = ca.integrator(f"chief_j2_{n_out}", "cvodes", {"x": x, "p": p, "ode": ode}, 0.0,
                           list(np.linspace(0.0, 1.0, n_out)[1:]), opts)
        _INTEGRATORS[n_out] = fn
    return fn


def _accel_sx(r, mu, re, j2):
    rn2 = ca.dot(r, r)
    rn = ca.sqrt(rn2)
    k = -1.5 * mu * j2 * re**2 / rn**5
    z2 = r[2] ** 2 / rn2
    return -mu * r / rn**3 + k * ca.vertcat(r[0] * (1 - 5 * z2), r[1] * (1 - 5 * z2), r[2] * (3 - 5 * z2))


def _accel(r: np.ndarray, mu: float, re: float, j2: float) -> np.ndarray:
    """Two-body + J2 acceleration (km/s^2), numpy (the same expression as :func:`_accel_sx`)."""
    rn2 = float(r @ r)
    rn = np.sqrt(rn2)
    k = -1.5 * mu * j2 * re**2 / rn**5
    z2 = r[2] ** 2 / rn2
    return -mu * r / rn**3 + k * np.array([r[0] * (1 - 5 * z2), r[1] * (1 - 5 * z2), r[2] * (3 - 5 * z2)])


def radial_rate_function(X: np.ndarray, mu: float, re: float, j2: float) -> tuple[float, float]:
    """g = r.v (zero at a perigee or apogee; - to + at a perigee) and dg/dt = v.v + r.a."""
    r, v = X[:3], X[3:]
    return float(r @ v), float(v @ v + r @ _accel(r, mu, re, j2))


def fly_chief(chief: Chief, t_end: float, n_out: int) -> tuple[np.ndarray, np.ndarray]:
    """(t (n_out,), X (n_out, 6)): the chief alone in two-body + J2 from the epoch to t_end."""
    b = chief.body
    X0 = np.concatenate([chief.r, chief.v])
    xf = np.array(_chief_integrator(n_out)(x0=X0, p=[b.mu, b.re, b.j2, t_end])["xf"]).T
    return np.linspace(0.0, t_end, n_out), np.vstack([X0, xf])


def perigee_passages(chief: Chief, orbits: float = ANOMALISTIC_INTERVALS + 1.05,
                     samples_per_orbit: int = SAMPLES_PER_ORBIT, tol_s: float = 1e-6) -> np.ndarray:
    """Times (s from the epoch) of the chief's perigee passages in two-body + J2 within
    ``orbits`` osculating periods: where r.v goes from < 0 to >= 0 between samples, refined by
    Newton's method on r.v from the bracketing sample (module docstring); an epoch at perigee
    (|r.v| <= 1e-10 |r||v|, r.v increasing) counts as a passage at t = 0 (refined the same way)."""
    b = chief.body
    t, X = fly_chief(chief, orbits * chief.period, int(np.ceil(orbits * samples_per_orbit)) + 1)
    g = np.einsum("ij,ij->i", X[:, :3], X[:, 3:])
    out = []
    step_fn = _chief_integrator(2)
    pp = [b.mu, b.re, b.j2]
    ks = list(np.where((g[:-1] < 0.0) & (g[1:] >= 0.0))[0])
    g_0, d_0 = radial_rate_function(X[0], *pp)
    at_epoch = abs(g_0) <= 1e-10 * np.linalg.norm(X[0, :3]) * np.linalg.norm(X[0, 3:]) and d_0 > 0.0
    if at_epoch and (not ks or ks[0] != 0):
        ks.insert(0, 0)   # epoch at perigee: r.v = 0 to round-off, whatever its sign
    for k in ks:
        g0, d0 = radial_rate_function(X[k], *pp)
        g1, d1 = radial_rate_function(X[k + 1], *pp)
        h = t[k + 1] - t[k]
        dt = 0.0 if (k == 0 and at_epoch) else _hermite_root(g0, d0, g1, d1, h)
        for _ in range(30):
            Xe = np.array(step_fn(x0=X[k], p=pp + [dt])["xf"]).ravel() if dt != 0.0 else X[k]
            ge, de = radial_rate_function(Xe, *pp)
            step = -ge / de
            dt += step
            if abs(step) < tol_s:
                break
        out.append(t[k] + dt)
    return np.array(out)


def _hermite_root(g0: float, d0: float, g1: float, d1: float, h: float) -> float:
    """Root in [0, h] of the cubic Hermite interpolant of g (g0 < 0 <= g1), by bisection: the
    start of the Newton refinement."""
    def H(s):
        u = s / h
        return ((2 * u**3 - 3 * u**2 + 1) * g0 + (u**3 - 2 * u**2 + u) * h * d0
                + (-2 * u**3 + 3 * u**2) * g1 + (u**3 - u**2) * h * d1)
    lo, hi = 0.0, h
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if H(mid) < 0.0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _key(chief: Chief) -> tuple:
    b = chief.body
    return (tuple(np.asarray(chief.r, float)), tuple(np.asarray(chief.v, float)), b.mu, b.re, b.j2)


def anomalistic_period(chief: Chief) -> float:
    """Mean perigee-to-perigee time of the chief in two-body + J2 (s), over
    ANOMALISTIC_INTERVALS intervals; cached per chief. ValueError for a chief whose perigee
    is not defined (e = 0) or without enough passages (r.v never changes sign)."""
    key = _key(chief)
    if key in _CACHE:
        return _CACHE[key]
    if chief.e <= 0.0:
        raise ValueError("anomalistic period: the chief is circular (no perigee)")
    tp = perigee_passages(chief)
    if len(tp) < 2:
        raise ValueError(f"anomalistic period: {len(tp)} perigee passages found in "
                         f"{ANOMALISTIC_INTERVALS + 1.05:g} orbits (e = {chief.e:.3g})")
    T = float((tp[-1] - tp[0]) / (len(tp) - 1))
    if len(_CACHE) > 1024:
        _CACHE.pop(next(iter(_CACHE)))
    _CACHE[key] = T
    return T


__all__ = ["PERIGEE_E_MIN", "DEF_ANOMALISTIC", "DEF_OSCULATING", "anomalistic_period", "orbit_period",
           "orbit_definition", "describe_period", "uses_anomalistic", "secular_anomalistic_period", "j2_secular_mean_motion",
           "perigee_passages", "fly_chief", "model_has_j2"]
