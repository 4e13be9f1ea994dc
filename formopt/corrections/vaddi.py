"""Second-order (quadratic differential gravity) correction of HCW initial conditions.

Vaddi, Vadali & Alfriend (2003) as presented in Ginn (2006) Sec. 4.4-4.6, Eq. 4.20-4.32, with the
corrections of ``shared/ERRATA.md`` (verified in ``tests/test_corrections_vaddi.py``).
Frame LVLH/Hill of a circular chief (x radial, y along-track, z orbit normal); km, s, rad.
Pure numpy.

Model (Ginn Eq. 4.20/4.23) with eps = 3 mu / (2 r_c^4) (Eq. 4.22, units 1/(km s^2)):

    x'' - 2n y' - 3n^2 x = eps (y^2 + z^2 - 2x^2),  y'' + 2n x' = 2 eps x y,  z'' + n^2 z = 2 eps x z.

With x = x_h + eps x_p (Eq. 4.21), x_h a bounded HCW solution (Eq. 4.15 with x_off = 0, any
along-track offset y_off: leader-follower formations included) and x_p obeying Eq. 4.25 *without*
eps on the right-hand side:

    x_p'' - 2n y_p' - 3n^2 x_p = y_h^2 + z_h^2 - 2x_h^2,  y_p'' + 2n x_p' = 2 x_h y_h,
    z_p'' + n^2 z_p = 2 x_h z_h.

Averaged secular drift (derivation in notes/corrections_consistency.md). With h = y_p' + 2n x_p,
h' = u_y and x_p'' + n^2 x_p = 2n h + u_x, so <y_p'> = -3 <h> - 2 <u_x> / n for bounded x_p. For
x_h = (A cos phi, -2A sin phi + y_off, B cos psi), phi = nt + alpha, psi = nt + beta:
<u_x> = A^2 + y_off^2 + B^2/2, and F = int_0^t u_y has <F> = -(A^2 cos 2alpha + 2 A y_off sin alpha)/n
(the y_off forcing at frequency n, 2 y_off (2x, y_c) terms, cancels in x_p: no resonance). The
drift-free ydot_p(0) (x_p0 = 0) is therefore

    ydot_p0 = (A^2 cos 2alpha + 2 A y_off sin alpha)/n - (2/(3n)) (A^2 + y_off^2 + B^2/2)
            = (n^2 x0^2 - xdot0^2 + 2n xdot0 y0 - 2n^2 y0^2 - n^2 z0^2 - zdot0^2) / (3 n^3)

(in the state; y_off = y0 - 2 xdot0/n). For y_off = 0 (y0 = 2 xdot0/n) it reduces to the ERRATA
"general check" (4 x0^2 - 5 y0^2 - 4 z0^2)/(12 n) - zdot0^2/(3 n^3), which is wrong for y_off != 0
(it misses -2 y_off^2/(3n) - 2 xdot0 y_off/n^2 + ...); for a pure leader-follower state (A = B = 0)
the correction is eps ydot_p0 = -n y_off^2 / r_c, the along-track velocity that puts the deputy on
the chief's circle (x = -y_off^2/(2 r_c) at second order).

Closed form of x_p (derived with sympy by undetermined coefficients, checked against the
convolution Eq. 4.28 and against integration of Eq. 4.25): a periodic particular solution of
Eq. 4.25 is the quadratic map of the instantaneous bounded HCW state x_h(t) = [x, y, z, xd, yd, zd]

    q_x = -(2 xd^2/n^2 - 5 xd y/n + 4 y^2 + 4 z^2) / (12 n^2)
    q_y = -(x y + 2 z zd / n) / (6 n^2)
    q_z = 2 x z / (3 n^2) + 2 y zd / (3 n^3)

(for y_off = 0, xd = n y / 2, q_x = -(y^2 + 2 z^2)/(6 n^2) as before), so x_p(t) = q(t) +
Phi_h(t) (x_p(0) - q(0)). Its along-track secular rate is -3 (ydot_p0 + 2n x_p0) + 3 (qdot_y(0) +
2n q_x(0)); it vanishes for x_p0 = 0 and the ydot_p0 above (= (A^2/n)(cos 2 alpha - 2) for a
projected-circular orbit; Ginn's Eq. 4.32 prints half of it).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..models.hcw import hcw_stm

__all__ = [
    "vaddi_eps",
    "vaddi_ydot_p0",
    "vaddi_ydot_p0_centred",
    "hcw_offsets",
    "VaddiCorrection",
    "vaddi_correction",
    "vaddi_drift_rate",
    "vaddi_particular",
    "vaddi_perturbation",
    "vaddi_solution",
    "vaddi_second_order_acceleration",
    "vaddi_predicted_drift",
]

_BOUNDED_RTOL = 1e-3


def vaddi_eps(mu: float, r_c: float) -> float:
    """Perturbation parameter eps = 3 mu / (2 r_c^4) (Ginn Eq. 4.22), 1/(km s^2); not dimensionless."""
    return 1.5 * mu / r_c**4


def _as_state(geom_or_x0, n: float) -> np.ndarray:
    """(6,) LVLH state from an array or an HCWGeometry-like object (A_km, alpha_rad, ...)."""
    if hasattr(geom_or_x0, "A_km"):
        g = geom_or_x0
        A, a, B, b = g.A_km, g.alpha_rad, g.B_km, g.beta_rad
        xo, yo = getattr(g, "x_off_km", 0.0), getattr(g, "y_off_km", 0.0)
        return np.array([A * np.cos(a) + xo, -2 * A * np.sin(a) + yo, B * np.cos(b),
                         -A * n * np.sin(a), -2 * A * n * np.cos(a) - 1.5 * n * xo, -B * n * np.sin(b)])
    x0 = np.asarray(geom_or_x0, dtype=float)
    if x0.shape != (6,):
        raise ValueError(f"expected a (6,) LVLH state or an HCWGeometry, got shape {x0.shape}")
    return x0


def hcw_offsets(x0, n: float) -> tuple[float, float]:
    """(x_off, y_off) of an LVLH state in the HCW solution (Ginn Eq. 4.15): x_off = 4x + 2 ydot/n,
    y_off = y - 2 xdot/n (km)."""
    x, y, _, xd, yd, _ = np.asarray(x0, dtype=float)
    return float(4.0 * x + 2.0 * yd / n), float(y - 2.0 * xd / n)


def _check_bounded(x0: np.ndarray, n: float) -> None:
    """Raise if x0 is not a bounded HCW state (x_off = 0 to _BOUNDED_RTOL of its size); any y_off."""
    x_off, y_off = hcw_offsets(x0, n)
    scale = max(np.linalg.norm(x0[:3]), np.linalg.norm(x0[3:]) / n, 1e-300)
    if abs(x_off) > _BOUNDED_RTOL * scale:
        raise ValueError(
            f"x_h0 is not a bounded HCW state (x_off = {x_off:.3e} km, needs ydot = -2 n x); "
            "the second-order correction assumes Eq. 4.15 with x_off = 0 "
            "(use formopt.corrections.hcw.hcw_no_drift first)")


def vaddi_ydot_p0(x_h0, n: float, check: bool = True) -> float:
    """Drift-cancelling ydot_p(0) (km^2 s, scaling x = x_h + eps x_p) for a bounded HCW state.

    ydot_p0 = (n^2 x0^2 - xdot0^2 + 2n xdot0 y0 - 2n^2 y0^2 - n^2 z0^2 - zdot0^2) / (3 n^3)
            = (A^2 cos 2a + 2 A y_off sin a)/n - (2/(3n)) (A^2 + y_off^2 + B^2/2)
    (averaged Eq. 4.25, module doc; Ginn Eq. 4.32 generalised to y_off != 0 and corrected: for a
    projected-circular orbit Ginn prints half of it). Assumes x_p0 = 0 and a bounded HCW state
    x_h0 (Eq. 4.15, x_off = 0, any y_off), LVLH km & km/s.
    """
    x0 = _as_state(x_h0, n)
    if check:
        _check_bounded(x0, n)
    x, y, z, xd, _, zd = x0
    n2 = n * n
    return float((n2 * x * x - xd * xd + 2.0 * n * xd * y - 2.0 * n2 * y * y - n2 * z * z - zd * zd) / (3.0 * n2 * n))


def vaddi_ydot_p0_centred(x_h0, n: float) -> float:
    """ERRATA's "general check" (4 x0^2 - 5 y0^2 - 4 z0^2)/(12 n) - zdot0^2/(3 n^3): right only for
    y_off = 0 (kept to show the misprint for leader-follower states; not used by the correction)."""
    x, y, z, _, _, zd = _as_state(x_h0, n)
    return float((4.0 * x * x - 5.0 * y * y - 4.0 * z * z) / (12.0 * n) - zd * zd / (3.0 * n**3))


class VaddiCorrection(NamedTuple):
    """ics: corrected LVLH ICs x_h0 + eps x_p0 (km, km/s); x_p0: perturbed initial state per unit
    eps (only ydot nonzero; positions km^2 s^2, velocities km^2 s); eps: 3 mu / (2 r_c^4) (1/(km s^2))."""

    ics: np.ndarray
    x_p0: np.ndarray
    eps: float


def vaddi_correction(x_h0, n: float, mu: float, r_c: float, check: bool = True) -> VaddiCorrection:
    """Second-order-gravity correction of bounded HCW ICs (Ginn Eq. 4.31-4.32, corrected).

    x_h0: bounded HCW state (x_off = 0, any y_off; LVLH, km, km/s) or an HCWGeometry; n (rad/s), mu
    (km^3/s^2), r_c chief radius (km). Returns x_p0 = [0, 0, 0, 0, ydot_p0, 0] (see
    :func:`vaddi_ydot_p0`) and ics = x_h0 + eps x_p0, which removes the along-track secular drift
    of Eq. 4.20 at O(eps) (and of the full nonlinear circular Eq. 4.4 up to O(rho^3/r_c^3)). For
    y_off != 0 the truncated Eq. 4.20 keeps an O(eps^2) along-track acceleration
    (:func:`vaddi_second_order_acceleration`; Eq. 4.4 does not: notes/corrections_consistency.md).
    """
    x0 = _as_state(x_h0, n)
    eps = vaddi_eps(mu, r_c)
    xp0 = np.zeros(6)
    xp0[4] = vaddi_ydot_p0(x0, n, check=check)
    return VaddiCorrection(ics=x0 + eps * xp0, x_p0=xp0, eps=eps)


def vaddi_drift_rate(x_h0, n: float, mu: float, r_c: float, ydot_p0: float = 0.0) -> float:
    """O(eps) along-track secular rate (km/s) of Eq. 4.20 from x_h0 + eps [0,0,0,0,ydot_p0,0].

    = -3 eps (ydot_p0 - vaddi_ydot_p0(x_h0)) (HCW STM secular term -3 t ydot, Ginn Eq. 4.28);
    ydot_p0 = 0 gives the drift of the uncorrected HCW ICs (about -88 m/orbit for deputy 1).
    """
    return float(-3.0 * vaddi_eps(mu, r_c) * (ydot_p0 - vaddi_ydot_p0(x_h0, n)))


def vaddi_particular(xh, n: float) -> np.ndarray:
    """Periodic particular solution q of Eq. 4.25 as a function of the HCW state (..., 6) -> (..., 6).

    q_x = -(2 xd^2/n^2 - 5 xd y/n + 4y^2 + 4z^2)/(12n^2), q_y = -(x y + 2 z zd/n)/(6n^2),
    q_z = 2xz/(3n^2) + 2 y zd/(3n^3) and their time derivatives along the HCW flow. q(x_h(t))
    solves Eq. 4.25 when x_h(t) is a bounded HCW solution (x_off = 0, any y_off; checked
    symbolically in the tests). LVLH; units per
    unit eps: km^2 s^2 (positions), km^2 s (velocities). Seed: Ginn Eq. 4.25, 4.28-4.31 (corrected).
    """
    xh = np.asarray(xh, dtype=float)
    x, y, z, xd, yd, zd = (xh[..., j] for j in range(6))
    n2 = n * n
    out = np.empty(xh.shape)
    out[..., 0] = -(2.0 * xd * xd / n2 - 5.0 * xd * y / n + 4.0 * y * y + 4.0 * z * z) / (12.0 * n2)
    out[..., 1] = -(x * y + 2.0 * z * zd / n) / (6.0 * n2)
    out[..., 2] = 2.0 * x * z / (3.0 * n2) + 2.0 * y * zd / (3.0 * n2 * n)
    # derivatives, using zdd = -n^2 z of the HCW flow
    # xdd = 3n^2 x + 2n yd (HCW; = -n^2 x on the bounded motion)
    xdd = 3.0 * n2 * x + 2.0 * n * yd
    out[..., 3] = -(4.0 * xd * xdd / n2 - 5.0 * (xdd * y + xd * yd) / n + 8.0 * y * yd + 8.0 * z * zd) / (12.0 * n2)
    out[..., 4] = -(xd * y + x * yd + 2.0 * zd * zd / n - 2.0 * n * z * z) / (6.0 * n2)
    out[..., 5] = 2.0 * (xd * z + x * zd) / (3.0 * n2) + 2.0 * (yd * zd - n2 * y * z) / (3.0 * n2 * n)
    return out


def vaddi_perturbation(t, x_h0, n: float, x_p0=None) -> np.ndarray:
    """x_p(t) of Eq. 4.25 (no eps on the right), LVLH, per unit eps: (N,6) or (6,) for scalar t.

    x_p(t) = q(x_h(t)) + Phi_h(t) (x_p0 - q(x_h0)), q = :func:`vaddi_particular`, x_h(t) =
    Phi_h(t) x_h0. x_p0 defaults to the drift-free [0,0,0,0,ydot_p0,0]. For the projected-circular
    case with x_p0 = 0 this is twice Ginn's printed Eq. 4.29-4.30 (convolution part) and Eq. 4.31
    with the constant 6 restored (ERRATA). x_h0: bounded HCW state (any y_off) or HCWGeometry.
    """
    x0 = _as_state(x_h0, n)
    if x_p0 is None:
        x_p0 = np.zeros(6)
        x_p0[4] = vaddi_ydot_p0(x0, n)
    x_p0 = np.asarray(x_p0, dtype=float)
    t_arr = np.asarray(t, dtype=float)
    P = hcw_stm(t_arr, n)
    xh = P @ x0
    return vaddi_particular(xh, n) + P @ (x_p0 - vaddi_particular(x0, n))


def vaddi_solution(t, geom_or_x0, n: float, eps: float, x_p0=None) -> np.ndarray:
    """Second-order analytical predictor x_h(t) + eps x_p(t) of Eq. 4.20 (Ginn Eq. 4.21, 4.28-4.31).

    LVLH of a circular chief, km & km/s; t (s) scalar or (N,). geom_or_x0: the bounded
    HCW motion (HCWGeometry or (6,) state); eps = 3 mu / (2 r_c^4). x_p0 defaults to the
    drift-free correction, so the predictor starts at :func:`vaddi_correction`'s ICs.
    """
    x0 = _as_state(geom_or_x0, n)
    t_arr = np.asarray(t, dtype=float)
    return hcw_stm(t_arr, n) @ x0 + eps * vaddi_perturbation(t_arr, x0, n, x_p0)


def vaddi_second_order_acceleration(x_h0, n: float, eps: float, samples: int = 32) -> float:
    """O(eps^2) along-track secular acceleration (km/s^2) of Eq. 4.20 from the corrected ICs.

    The drift-free x_p(t) is periodic, but the second-order forcing of Eq. 4.20,
    u_y2 = 2 eps^2 (x_h y_p + x_p y_h), has a nonzero mean when y_off != 0 (mainly
    2 eps^2 <x_p> y_off with <x_p> = -<u_x>/(3 n^2), the deputy's mean radial offset
    -y_off^2/(2 r_c)): a constant along-track force, so y accelerates at -3 <u_y2>
    (HCW response, Ginn Eq. 4.28 with Phi_h's -3t column). The truncated model has no
    leader-follower equilibrium; the full nonlinear model (Ginn Eq. 4.4) has one and does not show
    this (its third-order terms cancel it). <.> by the trapezoid rule over one period of x_h, exact
    for these trigonometric polynomials (degree <= 3 in nt) with samples >= 8.
    """
    x0 = _as_state(x_h0, n)
    t = np.arange(samples) * (2.0 * np.pi / n) / samples
    xh = hcw_stm(t, n) @ x0
    xp = vaddi_perturbation(t, x0, n)
    uy2 = 2.0 * (xh[:, 0] * xp[:, 1] + xp[:, 0] * xh[:, 1])
    return float(-3.0 * eps * eps * np.mean(uy2))


def vaddi_predicted_drift(x_before, n: float, mu: float, r_c: float, orbits: float | None = None) -> dict:
    """What an hcw2 propagation (formopt.metrics.along_track_drift, "mean_y" estimator) should show,
    km per orbit, for the ICs x_before and for the vaddi-corrected ICs (HCW bounding, then ydot_p0).

    before: the HCW rate -(3/2) n x_off (Eq. 4.15) plus the O(eps) rate of the bounded part
    (:func:`vaddi_drift_rate`); after: 0 at O(eps). With ``orbits`` N both add a T^2 N / 2, the
    least-squares slope of the per-orbit means of a t^2 / 2 over N orbits, a the O(eps^2)
    acceleration of the corrected motion (:func:`vaddi_second_order_acceleration`; nonzero for
    y_off != 0). Not included: O(eps^2) constant-rate terms (|error| ~ (rho/r_c) |before|, e.g.
    0.25 m of 88 m for Ginn's deputy 1 in hcw2) and, for an unbounded x_before (x_off != 0), the
    quadratic gravity along its growing y. Keys: before_km_per_orbit, after_km_per_orbit,
    acceleration_km_per_orbit2 (a T^2).
    """
    x = np.asarray(x_before, dtype=float)
    T = 2.0 * np.pi / n
    xb = x.copy()
    xb[4] = -2.0 * n * x[0]  # hcw_no_drift: x_off = 0
    eps = vaddi_eps(mu, r_c)
    acc = vaddi_second_order_acceleration(xb, n, eps) * T * T
    growth = 0.0 if orbits is None else 0.5 * acc * float(orbits)
    before = (-1.5 * n * hcw_offsets(x, n)[0] + vaddi_drift_rate(xb, n, mu, r_c)) * T + growth
    return {"before_km_per_orbit": float(before), "after_km_per_orbit": float(growth),
            "acceleration_km_per_orbit2": float(acc)}
