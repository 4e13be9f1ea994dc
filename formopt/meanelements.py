"""First-order J2 mean <-> osculating elements in a nonsingular set, and the mean secular rates.

Element set (Gim & Alfriend 2003, JGCD 26(6) 956-971, Sec. II; nonsingular for e -> 0):
``x = (a, theta, i, q1, q2, raan)`` with theta = argp + f the *true* argument of latitude,
q1 = e cos(argp), q2 = e sin(argp). The *mean* argument of latitude lambda = M + argp (D'Amico's
u) follows from (theta, q1, q2) by Kepler's equation (:func:`lambda_from_theta`). Units km, rad.
Singular only at i = 0 (raan undefined) and e >= 1. No critical-inclination singularity: only
the SHORT-PERIOD terms are used (see below).

Map (Brouwer 1959 first-order theory, J2 only, as written in the nonsingular set by Gim &
Alfriend 2003, Appendix, the short-period parts "sp1" and "sp2" of D_J2; equivalently Schaub &
Junkins, Analytical Mechanics of Space Systems, App. F, for e > 0):

    x_osc = x_mean + gamma (sp1(x_mean) + sp2(x_mean)),   gamma = -J2 Re^2          (GA Eq. A)

- sp1 carries the terms in (a/r)^3 - eta^-3 and the equation of the centre theta - lambda
  (zero mean over the mean anomaly); sp2 the terms in 2 theta (and 1..5 theta for e > 0).
- The long-period terms of Brouwer's theory (GA's "lp" part, the 1 / (1 - 5 cos^2 i) factors)
  are NOT applied: they are O(J2 e^2) in lambda and raan, O(J2 e) in q1, q2, i, vary with the
  perigee's rotation (weeks), and change the secular rates only at O(J2^2). "Mean" here is
  therefore Brouwer's mean-plus-long-period (Kozai's) set: what the J2-invariance conditions
  and the ROE need, valid at every inclination.
- osculating -> mean (:func:`osc_to_mean`) inverts the same map exactly by fixed-point
  iteration x_mean = x_osc - gamma sp(x_mean) (contraction of O(J2), 1e-14 in 5-8 steps), so
  osc -> mean -> osc is the identity to round-off and mean -> osc -> mean too; the map itself
  is first order: it differs from the true mean theory by O(J2^2) (measured in
  tests/test_meanelements.py: the mean a equals the orbit average of the osculating a of truth
  to a few metres, i.e. J2^2 a).

Secular rates (first order, Brouwer 1959; Vallado Eq. 9-41; Schaub & Alfriend 2001, Celest.
Mech. 79, Eq. 8-10), p = a eta^2, n = sqrt(mu / a^3) of the MEAN a:

    raan_dot  = -3/2 J2 (Re/p)^2 n cos i
    argp_dot  =  3/4 J2 (Re/p)^2 n (5 cos^2 i - 1)
    M_dot     =  n (1 + 3/4 J2 (Re/p)^2 eta (3 cos^2 i - 1))
    lambda_dot = M_dot + argp_dot   (also the mean rate of theta)
"""
from __future__ import annotations

import numpy as np

from .constants import Body
from .elements import Elements, M_from_f, f_from_M, TWO_PI

NAMES = ("a", "theta", "i", "q1", "q2", "raan")
A, TH, I, Q1, Q2, RAAN = range(6)


# --------------------------------------------------------------------------- element sets
def nonsingular_from_coe(el: Elements) -> np.ndarray:
    """Classical (a, e, i, raan, argp, f) -> (a, theta, i, q1, q2, raan) (GA Sec. II)."""
    return np.array([el.a, el.argp + el.f, el.i, el.e * np.cos(el.argp), el.e * np.sin(el.argp), el.raan])


def coe_from_nonsingular(x) -> Elements:
    """(a, theta, i, q1, q2, raan) -> classical elements (argp = 0 when e = 0)."""
    a, th, i, q1, q2, raan = (float(v) for v in x)
    e = float(np.hypot(q1, q2))
    argp = float(np.arctan2(q2, q1)) if e > 0 else 0.0
    return Elements(a=a, e=e, i=i, raan=raan, argp=argp, f=th - argp)


def nonsingular_from_rv(r, v, mu: float) -> np.ndarray:
    """ECI state -> osculating (a, theta, i, q1, q2, raan), computed without argp and f (so it
    stays well conditioned for e -> 0): q1, q2 are the eccentricity vector's components along
    the node line and the in-plane normal to it; theta the angle of r from the node."""
    r = np.asarray(r, float)
    v = np.asarray(v, float)
    rn = np.linalg.norm(r)
    h = np.cross(r, v)
    hn = np.linalg.norm(h)
    w = h / hn
    a = 1.0 / (2.0 / rn - v @ v / mu)
    i = float(np.arccos(np.clip(w[2], -1.0, 1.0)))
    nvec = np.array([-h[1], h[0], 0.0])
    nn = np.linalg.norm(nvec)
    if nn > 1e-12 * hn:
        nhat = nvec / nn
        raan = float(np.arctan2(nhat[1], nhat[0]))
    else:
        nhat, raan = np.array([1.0, 0.0, 0.0]), 0.0
    what = np.cross(w, nhat)
    evec = np.cross(v, h) / mu - r / rn
    theta = float(np.arctan2(r @ what, r @ nhat))
    return np.array([a, theta, i, float(evec @ nhat), float(evec @ what), raan])


def rv_from_nonsingular(x, mu: float) -> tuple[np.ndarray, np.ndarray]:
    """(a, theta, i, q1, q2, raan) -> ECI r (km), v (km/s): r = p / (1 + q1 cos theta + q2 sin theta),
    v_r = sqrt(mu/p) (q1 sin theta - q2 cos theta), v_t = sqrt(mu/p) (1 + q1 cos theta + q2 sin theta)."""
    a, th, i, q1, q2, raan = (float(v) for v in x)
    p = a * (1.0 - q1 * q1 - q2 * q2)
    cth, sth = np.cos(th), np.sin(th)
    rn = p / (1.0 + q1 * cth + q2 * sth)
    cO, sO, ci, si = np.cos(raan), np.sin(raan), np.cos(i), np.sin(i)
    nhat = np.array([cO, sO, 0.0])
    what = np.array([-ci * sO, ci * cO, si])
    rhat = cth * nhat + sth * what
    that = -sth * nhat + cth * what
    k = np.sqrt(mu / p)
    return rn * rhat, k * (q1 * sth - q2 * cth) * rhat + k * (1.0 + q1 * cth + q2 * sth) * that


def lambda_from_theta(theta: float, q1: float, q2: float) -> float:
    """Mean argument of latitude lambda = M + argp from the true one (Kepler's equation; GA's
    theta2lam); continuous in theta, = theta for e = 0."""
    e = float(np.hypot(q1, q2))
    if e == 0.0:
        return float(theta)
    w = float(np.arctan2(q2, q1))
    return M_from_f(theta - w, e) + w


def theta_from_lambda(lam: float, q1: float, q2: float) -> float:
    """Inverse of :func:`lambda_from_theta`."""
    e = float(np.hypot(q1, q2))
    if e == 0.0:
        return float(lam)
    w = float(np.arctan2(q2, q1))
    return f_from_M(lam - w, e) + w


# --------------------------------------------------------------------------- short-period terms
def _common(x):
    a, th, i, q1, q2, _ = (float(v) for v in x)
    eta2 = 1.0 - q1 * q1 - q2 * q2
    eta = np.sqrt(eta2)
    ci, si = np.cos(i), np.sin(i)
    cth, sth = np.cos(th), np.sin(th)
    eps2 = q1 * cth + q2 * sth          # e cos f
    eps3 = q1 * sth - q2 * cth          # e sin f
    lam = lambda_from_theta(th, q1, q2)
    return a, th, i, q1, q2, eta, ci, si, cth, sth, eps2, eps3, th - lam


def short_period_1(x) -> np.ndarray:
    """GA Appendix, first short-period part (a_sp1, theta_sp1, i_sp1 = 0, q1_sp1, q2_sp1, raan_sp1),
    to be multiplied by gamma = -J2 Re^2; terms in (a/r)^3 - eta^-3 and theta - lambda.
    Also returns lambda_sp1 as a 7th entry."""
    a, th, i, q1, q2, eta, ci, si, cth, sth, e2, e3, thl = _common(x)
    c2 = ci * ci
    a2e4 = a * a * eta**4
    k = (1.0 - 3.0 * c2) / (4.0 * a2e4 * (1.0 + eta))
    m = 3.0 * (1.0 - 5.0 * c2) / (4.0 * a2e4)
    lam = e3 * k * ((1 + e2) ** 2 + (1 + e2) + eta * eta) + m * (thl + e3)
    da = (1.0 - 3.0 * c2) / (2.0 * a * eta**6) * ((1 + e2) ** 3 - eta**3)
    dth = lam - e3 * k * ((1 + e2) ** 2 + eta * (1 + eta))
    dq1 = -q2 * m * (thl + e3) + k * (((1 + e2) ** 2 + eta * eta) * (q1 + (1 + eta) * cth)
                                     + (1 + e2) * ((1 + eta) * cth + q1 * (eta - e2)))
    dq2 = q1 * m * (thl + e3) + k * (((1 + e2) ** 2 + eta * eta) * (q2 + (1 + eta) * sth)
                                    + (1 + e2) * ((1 + eta) * sth + q2 * (eta - e2)))
    dO = 3.0 * ci / (2.0 * a2e4) * (thl + e3)
    return np.array([da, dth, 0.0, dq1, dq2, dO, lam])


def short_period_2(x) -> np.ndarray:
    """GA Appendix, second short-period part (terms in k theta, k = 1..5), to be multiplied by
    gamma = -J2 Re^2; 7th entry lambda_sp2."""
    a, th, i, q1, q2, eta, ci, si, cth, sth, e2, e3, _ = _common(x)
    c2, s2 = ci * ci, si * si
    s2i = np.sin(2 * i)
    s2t, c2t = np.sin(2 * th), np.cos(2 * th)
    s3t, c3t = np.sin(3 * th), np.cos(3 * th)
    s4t, c4t = np.sin(4 * th), np.cos(4 * th)
    s5t, c5t = np.sin(5 * th), np.cos(5 * th)
    a2 = a * a
    e4 = eta**4
    B = 3 * (q1 * sth + q2 * cth) + 3 * s2t + (q1 * s3t - q2 * c3t)   # recurring bracket
    lam = (-(3 * e3 * s2 * c2t / (4 * a2 * e4 * (1 + eta))) * (1 + e2) * (2 + e2)
           - (s2 / (8 * a2 * eta**2 * (1 + eta))) * (3 * (q1 * sth + q2 * cth) + (q1 * s3t - q2 * c3t))
           - ((3 - 5 * c2) / (8 * a2 * e4)) * B)
    da = -(3 * s2 / (2 * a * eta**6)) * (1 + e2) ** 3 * c2t
    dth = lam - (s2 / (32 * a2 * e4 * (1 + eta))) * (
        36 * q1 * q2 - 4 * (3 * eta**2 + 5 * eta - 1) * (q1 * sth + q2 * cth) + 12 * e2 * q1 * q2
        - 32 * (1 + eta) * s2t - (eta**2 + 12 * eta + 39) * (q1 * s3t - q2 * c3t) + 36 * q1 * q2 * c4t
        - 18 * (q1**2 - q2**2) * s4t + 3 * q2 * (3 * q1**2 - q2**2) * c5t - 3 * q1 * (q1**2 - 3 * q2**2) * s5t)
    di = -(s2i / (8 * a2 * e4)) * (3 * (q1 * cth - q2 * sth) + 3 * c2t + (q1 * c3t + q2 * s3t))
    dq1 = ((q2 * (3 - 5 * c2) / (8 * a2 * e4)) * B
           + (s2 / (8 * a2 * e4)) * (3 * (eta**2 - q1**2) * cth + 3 * q1 * q2 * sth - (eta**2 + 3 * q1**2) * c3t
                                     - 3 * q1 * q2 * s3t)
           - (3 * s2 * c2t / (16 * a2 * e4)) * (10 * q1 + (8 + 3 * q1**2 + q2**2) * cth + 2 * q1 * q2 * sth
                                               + 6 * (q1 * c2t + q2 * s2t) + (q1**2 - q2**2) * c3t + 2 * q1 * q2 * s3t))
    dq2 = (-(q1 * (3 - 5 * c2) / (8 * a2 * e4)) * B
           - (s2 / (8 * a2 * e4)) * (3 * (eta**2 - q2**2) * sth + 3 * q1 * q2 * cth + (eta**2 + 3 * q2**2) * s3t
                                     + 3 * q1 * q2 * c3t)
           - (3 * s2 * c2t / (16 * a2 * e4)) * (10 * q2 + (8 + q1**2 + 3 * q2**2) * sth + 2 * q1 * q2 * cth
                                               + 6 * (q1 * s2t - q2 * c2t) + (q1**2 - q2**2) * s3t - 2 * q1 * q2 * c3t))
    dO = -(ci / (4 * a2 * e4)) * B
    return np.array([da, dth, di, dq1, dq2, dO, lam])


def short_period(x, body: Body) -> np.ndarray:
    """Osculating minus mean (a, theta, i, q1, q2, raan) at the MEAN elements ``x`` (GA Eq. A:
    gamma (sp1 + sp2), gamma = -J2 Re^2), first order in J2."""
    return (-body.j2 * body.re**2) * (short_period_1(x) + short_period_2(x))[:6]


def mean_to_osc(x_mean, body: Body) -> np.ndarray:
    """Mean -> osculating nonsingular elements (first-order Brouwer short-period terms)."""
    x = np.asarray(x_mean, float)
    return x + short_period(x, body)


def osc_to_mean(x_osc, body: Body, tol: float = 1e-14, maxiter: int = 30) -> np.ndarray:
    """Osculating -> mean: the exact inverse of :func:`mean_to_osc` (fixed point
    x_mean = x_osc - sp(x_mean), from x_mean = x_osc; relative tolerance ``tol``)."""
    xo = np.asarray(x_osc, float)
    xm = xo.copy()
    scale = np.array([xo[0], 1.0, 1.0, 1.0, 1.0, 1.0])
    for _ in range(maxiter):
        new = xo - short_period(xm, body)
        if np.max(np.abs(new - xm) / scale) < tol:
            return new
        xm = new
    return xm


def mean_from_rv(r, v, body: Body) -> np.ndarray:
    """ECI state -> mean (a, theta, i, q1, q2, raan)."""
    return osc_to_mean(nonsingular_from_rv(r, v, body.mu), body)


def rv_from_mean(x_mean, body: Body) -> tuple[np.ndarray, np.ndarray]:
    """Mean (a, theta, i, q1, q2, raan) -> ECI state of the osculating orbit."""
    return rv_from_nonsingular(mean_to_osc(x_mean, body), body.mu)


# --------------------------------------------------------------------------- secular rates
def secular_rates(a: float, e: float, i: float, body: Body) -> tuple[float, float, float]:
    """(raan_dot, argp_dot, M_dot) in rad/s for MEAN a, e, i: first-order J2 (Brouwer 1959;
    Vallado Eq. 9-41; Schaub & Alfriend 2001 Eq. 8-10)."""
    n = np.sqrt(body.mu / a**3)
    eta = np.sqrt(1.0 - e * e)
    k = 0.75 * body.j2 * (body.re / (a * eta * eta)) ** 2 * n
    c2 = np.cos(i) ** 2
    return float(-2.0 * k * np.cos(i)), float(k * (5.0 * c2 - 1.0)), float(n + k * eta * (3.0 * c2 - 1.0))


def rates_of(x_mean, body: Body) -> dict:
    """Secular rates of mean nonsingular elements: raan_dot, argp_dot, M_dot and
    lambda_dot = M_dot + argp_dot (the mean rate of theta and of lambda), rad/s."""
    a, _, i, q1, q2, _ = (float(v) for v in x_mean)
    dO, dw, dM = secular_rates(a, float(np.hypot(q1, q2)), i, body)
    return {"raan_dot": dO, "argp_dot": dw, "M_dot": dM, "lambda_dot": dM + dw}


def wrap_pi(x):
    """Angle(s) to (-pi, pi]."""
    return (np.asarray(x, float) + np.pi) % TWO_PI - np.pi


__all__ = ["NAMES", "nonsingular_from_coe", "coe_from_nonsingular", "nonsingular_from_rv", "rv_from_nonsingular",
           "lambda_from_theta", "theta_from_lambda", "short_period_1", "short_period_2", "short_period", "mean_to_osc",
           "osc_to_mean", "mean_from_rv", "rv_from_mean", "secular_rates", "rates_of", "wrap_pi"]
