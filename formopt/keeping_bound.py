"""Δv per unit time below which no keeping strategy holds a box against J2's secular drift.

What drifts. To first order in J2 the mean elements of chief and deputy have constant secular
rates (:func:`formopt.meanelements.secular_rates`, Brouwer 1959). Of the relative orbital
elements (D'Amico's quasi-nonsingular set, :mod:`formopt.roe`) the inclination vector's second
component δi_y = sin(i_c) δΩ drifts at

    d(δi_y)/dt = sin(i_c) (Ω̇(a_c, e_d, i_d) - Ω̇(a_c, e_c, i_c))                        (1)

(the differential nodal precession; d(δi_x)/dt = 0 since i̇ = 0 at first order). The deputy's
mean a is taken equal to the chief's: a box bounds the along-track position, so over a long
horizon the mean δa must average to the O(J2 ρ) value that stops the along-track drift, whose
effect on (1) is O(J2²). The other secular changes can be absorbed without a recurring cost
(an along-track drift by a constant δa offset; the relative eccentricity vector's rotation by
the reference curve's frequency), so the bound counts (1) only: it is a lower bound, not the
optimum.

What it costs. An impulse changes δi_y by r sin(u) Δv_n / h (Gauss' equations for i and Ω,
Schaub & Junkins Eq. 12.x / Vallado Eq. 9-24: Δi = r cos u Δv_n / h, ΔΩ = r sin u Δv_n /
(h sin i)), so |Δ(δi_y)| <= (r_a / h) ||Δv|| with r_a = a (1 + e) and h = n a² η: in-plane
impulses do not move δi to first order. A box of cross-track tolerance tol_n around a reference
with fixed δi lets δi_y wander by at most tol_n / r_p each way (z = r (δi_x sin u - δi_y cos u)
to first order, r >= r_p = a (1 - e)), and lets δi_x, e and a move the rate (1) by at most

    |∂ρ̇/∂i_d| tol_n / r_p + |∂ρ̇/∂e_d| tol_r / a + |∂ρ̇/∂a_d| tol_r                         (2)

(radial box: |δe| <= tol_r / a, |δa| <= tol_r to first order). Over a horizon T, with
ρ̇_min = max(0, |ρ̇| - (2)):

    Δv(T) >= (h / r_a) max(0, ρ̇_min T - 2 tol_n / r_p)                                     (3)

and per unit time the asymptote (h / r_a) |ρ̇| (``dv_per_year_mps`` at zero tolerance).
First order in J2 and in the separation; short-period J2 terms (O(J2 ρ), millimetres to
decimetres for km formations) are neglected in the allowance.

Checked in tests/test_keeping_bound.py against truth (the mean δi_y slope of a propagated
pair), against the end-point reconfiguration bound of :func:`formopt.lowerbound.keeping_lower_bound`
applied to the same drift, and against optimized keeping plans.
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from .elements import Chief
from .frames import lvlh_to_eci
from .meanelements import A, I, Q1, Q2, RAAN, mean_from_rv, secular_rates, wrap_pi

YEAR_S = 365.25 * 86400.0
VARIANT = "j2_node_drift"


def _mean_aei(x_mean) -> tuple[float, float, float]:
    return float(x_mean[A]), float(np.hypot(x_mean[Q1], x_mean[Q2])), float(x_mean[I])


def node_drift_rate(a_c: float, e_c: float, i_c: float, e_d: float, i_d: float, body) -> float:
    """Secular rate (1/s) of δi_y = sin(i_c) δΩ for mean chief (a_c, e_c, i_c) and a deputy with
    mean (a_c, e_d, i_d): Eq. (1) of this module (first-order J2 nodal precession)."""
    return float(np.sin(i_c) * (secular_rates(a_c, e_d, i_d, body)[0] - secular_rates(a_c, e_c, i_c, body)[0]))


def _rate_sensitivities(a_c, e_c, i_c, e_d, i_d, body) -> tuple[float, float, float]:
    """(∂ρ̇/∂i_d, ∂ρ̇/∂e_d, ∂ρ̇/∂a_d) of Eq. (1), central differences (ρ̇ is smooth in each)."""
    def rate(a_d, e, i):
        return float(np.sin(i_c) * (secular_rates(a_d, e, i, body)[0] - secular_rates(a_c, e_c, i_c, body)[0]))

    hi, he, ha = 1e-6, 1e-6, 1e-3
    d_i = (rate(a_c, e_d, i_d + hi) - rate(a_c, e_d, i_d - hi)) / (2 * hi)
    e_lo = max(e_d - he, 0.0)
    d_e = (rate(a_c, e_d + he, i_d) - rate(a_c, e_lo, i_d)) / (e_d + he - e_lo)
    d_a = (rate(a_c + ha, e_d, i_d) - rate(a_c - ha, e_d, i_d)) / (2 * ha)
    return d_i, d_e, d_a


def _tolerances(tol_km) -> tuple[float, float]:
    """(radial, cross-track) tolerance in km from a number (all axes), a per-axis mapping or
    [radial, along-track, cross-track]."""
    if tol_km is None:
        return 0.0, 0.0
    if isinstance(tol_km, dict):
        return float(tol_km.get("radial", 0.0)), float(tol_km.get("cross_track", 0.0))
    if np.ndim(tol_km) == 1:
        return float(tol_km[0]), float(tol_km[2])
    t = float(tol_km)
    return t, t


def keeping_rate_lower_bound(chief: Chief, x_lvlh, horizon_s: float, tolerance_km=None,
                             rate: str = "exact", x_mean_deputy: Optional[np.ndarray] = None) -> dict:
    """Lower bound on the total Δv that keeps the deputy at ``x_lvlh`` (LVLH at the epoch, km,
    km/s; frame ``rate`` as in :mod:`formopt.frames`) inside a box of ``tolerance_km`` (a number,
    {radial, along_track, cross_track} or [radial, along-track, cross-track], km) around a
    reference with its initial relative inclination vector, for ``horizon_s`` seconds, against J2's differential nodal precession
    (Eq. (3) of this module). ``x_mean_deputy``: the deputy's mean nonsingular elements if known
    (default: from its osculating state by :func:`formopt.meanelements.mean_from_rv`).

    Returns {"dv_kms", "dv_mps" (Eq. 3 over the horizon), "dv_per_year_mps" (the asymptote at
    zero tolerance), "dv_per_year_in_box_mps" (Eq. 3's rate with the allowance (2)),
    "node_drift_rate_per_s" (Eq. 1), "allowance" {rate_per_s, di_y}, "gain_kms" (h / r_a),
    "variant": "j2_node_drift", "horizon_s"}."""
    body = chief.body
    if not horizon_s > 0:
        raise ValueError(f"horizon_s must be > 0, got {horizon_s!r}")
    mc = mean_from_rv(chief.r, chief.v, body)
    if x_mean_deputy is None:
        rd, vd = lvlh_to_eci(chief.r, chief.v, np.asarray(x_lvlh, float), body, rate)
        x_mean_deputy = mean_from_rv(rd, vd, body)
    a, e_c, i_c = _mean_aei(mc)
    _, e_d, i_d = _mean_aei(x_mean_deputy)
    rho_dot = node_drift_rate(a, e_c, i_c, e_d, i_d, body)
    tol_r, tol_n = _tolerances(tolerance_km)
    n = np.sqrt(body.mu / a**3)
    eta = np.sqrt(1.0 - e_c * e_c)
    gain = n * a * eta / (1.0 + e_c)         # h / r_a (km/s per unit of δi_y)
    r_p = a * (1.0 - e_c)
    d_i, d_e, d_a = _rate_sensitivities(a, e_c, i_c, e_d, i_d, body)
    rate_allow = abs(d_i) * tol_n / r_p + abs(d_e) * tol_r / a + abs(d_a) * tol_r   # Eq. (2)
    rate_min = max(0.0, abs(rho_dot) - rate_allow)
    di_allow = 2.0 * tol_n / r_p
    dv = gain * max(0.0, rate_min * float(horizon_s) - di_allow)                     # Eq. (3)
    return {"dv_kms": dv, "dv_mps": 1e3 * dv, "dv_per_year_mps": 1e3 * gain * abs(rho_dot) * YEAR_S,
            "dv_per_year_in_box_mps": 1e3 * gain * rate_min * YEAR_S, "node_drift_rate_per_s": rho_dot,
            "allowance": {"rate_per_s": rate_allow, "di_y": di_allow}, "gain_kms": gain,
            "variant": VARIANT, "horizon_s": float(horizon_s)}


def bound_report(chief: Chief, x_ref_lvlh, horizon_s: float, tolerance_km, dv_opt_kms: float, rate: str = "exact") -> dict:
    """The result.json block of a keeping design: the bound of :func:`keeping_rate_lower_bound`
    for the reference state ``x_ref_lvlh`` (the box's reference at the epoch) and the box
    ``tolerance_km`` (a number, a mapping or [radial, along-track, cross-track] km), with the
    optimized total ``dv_opt_kms`` over the same horizon against it. Keys: dv_per_year_mps (the
    asymptote), dv_per_year_in_box_mps, dv_mps (over the horizon), ratio (optimized / bound over the
    horizon; None when the bound is 0: the box absorbs the drift), node_drift_rate_per_s, variant."""
    b = keeping_rate_lower_bound(chief, x_ref_lvlh, horizon_s, tolerance_km, rate)
    ratio = float(dv_opt_kms) / b["dv_kms"] if b["dv_kms"] > 0 else None
    return {"dv_per_year_mps": float(b["dv_per_year_mps"]), "dv_per_year_in_box_mps": float(b["dv_per_year_in_box_mps"]),
            "dv_mps": float(b["dv_mps"]), "ratio": ratio, "node_drift_rate_per_s": float(b["node_drift_rate_per_s"]),
            "variant": VARIANT}


def mean_node_offset(chief_eci: np.ndarray, deputy_eci: np.ndarray, body) -> np.ndarray:
    """δi_y = sin(i_c) (Ω_d - Ω_c) of MEAN elements along a trajectory: ``chief_eci`` and
    ``deputy_eci`` (N, 6) ECI states (km, km/s); returns (N,) (dimensionless). The evidence for
    Eq. (1): its slope."""
    out = np.empty(len(chief_eci))
    for k, (c, d) in enumerate(zip(chief_eci, deputy_eci)):
        mc = mean_from_rv(c[:3], c[3:], body)
        md = mean_from_rv(d[:3], d[3:], body)
        out[k] = np.sin(mc[I]) * wrap_pi(md[RAAN] - mc[RAAN])
    return out


__all__ = ["keeping_rate_lower_bound", "bound_report", "node_drift_rate", "mean_node_offset", "YEAR_S", "VARIANT"]
