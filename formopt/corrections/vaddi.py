"""Second-order (quadratic differential gravity) correction of HCW initial conditions.

Vaddi, Vadali & Alfriend (2003) as presented in Ginn (2006) Sec. 4.4-4.6, Eq. 4.20-4.32, with the
corrections of ``shared/ERRATA.md`` (verified in ``tests/test_corrections_vaddi.py``).
Frame LVLH/Hill of a circular chief (x radial, y along-track, z orbit normal); km, s, rad.
Pure numpy.

Model (Ginn Eq. 4.20/4.23) with eps = 3 mu / (2 r_c^4) (Eq. 4.22, units 1/(km s^2)):

    x'' - 2n y' - 3n^2 x = eps (y^2 + z^2 - 2x^2),  y'' + 2n x' = 2 eps x y,  z'' + n^2 z = 2 eps x z.

With x = x_h + eps x_p (Eq. 4.21), x_h a bounded, centred HCW solution (Eq. 4.15 with
x_off = y_off = 0) and x_p obeying Eq. 4.25 *without* eps on the right-hand side:

    x_p'' - 2n y_p' - 3n^2 x_p = y_h^2 + z_h^2 - 2x_h^2,  y_p'' + 2n x_p' = 2 x_h y_h,
    z_p'' + n^2 z_p = 2 x_h z_h.

Closed form used here (derived with sympy from the convolution Eq. 4.28 and re-derived by
undetermined coefficients): a periodic particular solution of Eq. 4.25 is the quadratic map of
the instantaneous HCW state x_h(t) = [x, y, z, xd, yd, zd]

    q_x = -(y^2 + 2 z^2) / (6 n^2)
    q_y = -(x y + 2 z zd / n) / (6 n^2)
    q_z = 2 x z / (3 n^2) + 2 y zd / (3 n^3)

so x_p(t) = q(t) + Phi_h(t) (x_p(0) - q(0)). Its along-track secular rate is
-3 (ydot_p0 + 2n x_p0) + 3 (qdot_y(0) + 2n q_x(0)); it vanishes for x_p0 = 0 and

    ydot_p0 = (4 x0^2 - 5 y0^2 - 4 z0^2) / (12 n) - zdot0^2 / (3 n^3)

(= (A^2/n)(cos 2 alpha - 2) for a projected-circular orbit; Ginn's Eq. 4.32 prints half of it).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..models.hcw import hcw_stm

__all__ = [
    "vaddi_eps",
    "vaddi_ydot_p0",
    "VaddiCorrection",
    "vaddi_correction",
    "vaddi_drift_rate",
    "vaddi_particular",
    "vaddi_perturbation",
    "vaddi_solution",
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


def _check_centred_bounded(x0: np.ndarray, n: float) -> None:
    """Raise if x0 is not a centred bounded HCW state (x_off = y_off = 0 to _BOUNDED_RTOL)."""
    x, y, z, xd, yd, zd = x0
    x_off = 4.0 * x + 2.0 * yd / n
    y_off = y - 2.0 * xd / n
    scale = max(np.linalg.norm(x0[:3]), np.linalg.norm(x0[3:]) / n, 1e-300)
    if abs(x_off) > _BOUNDED_RTOL * scale or abs(y_off) > _BOUNDED_RTOL * scale:
        raise ValueError(
            f"x_h0 is not a centred bounded HCW state (x_off = {x_off:.3e} km, y_off = {y_off:.3e} km); "
            "the second-order correction assumes Eq. 4.15 with x_off = y_off = 0 "
            "(use formopt.corrections.hcw.hcw_ics / hcw_no_drift first)")


def vaddi_ydot_p0(x_h0, n: float, check: bool = True) -> float:
    """Drift-cancelling ydot_p(0) (km^2 s, scaling x = x_h + eps x_p) for a bounded HCW state.

    ydot_p0 = (4 x0^2 - 5 y0^2 - 4 z0^2) / (12 n) - zdot0^2 / (3 n^3)   (ERRATA; Ginn Eq. 4.32
    corrected: it prints half of this for the projected-circular case). Assumes x_p0 = 0 and a
    centred bounded HCW state x_h0 (Eq. 4.15, x_off = y_off = 0), LVLH km & km/s.
    """
    x0 = _as_state(x_h0, n)
    if check:
        _check_centred_bounded(x0, n)
    x, y, z, _, _, zd = x0
    return float((4.0 * x * x - 5.0 * y * y - 4.0 * z * z) / (12.0 * n) - zd * zd / (3.0 * n**3))


class VaddiCorrection(NamedTuple):
    """ics: corrected LVLH ICs x_h0 + eps x_p0 (km, km/s); x_p0: perturbed initial state per unit
    eps (only ydot nonzero; positions km^2 s^2, velocities km^2 s); eps: 3 mu / (2 r_c^4) (1/(km s^2))."""

    ics: np.ndarray
    x_p0: np.ndarray
    eps: float


def vaddi_correction(x_h0, n: float, mu: float, r_c: float, check: bool = True) -> VaddiCorrection:
    """Second-order-gravity correction of bounded HCW ICs (Ginn Eq. 4.31-4.32, corrected).

    x_h0: centred bounded HCW state (LVLH, km, km/s) or an HCWGeometry; n (rad/s), mu
    (km^3/s^2), r_c chief radius (km). Returns x_p0 = [0, 0, 0, 0, ydot_p0, 0] (see
    :func:`vaddi_ydot_p0`) and ics = x_h0 + eps x_p0, which removes the along-track secular drift
    of Eq. 4.20 at O(eps) (and of the full nonlinear circular Eq. 4.4 up to O(rho^3/r_c^3)).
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

    q_x = -(y^2 + 2z^2)/(6n^2), q_y = -(x y + 2 z zd/n)/(6n^2), q_z = 2xz/(3n^2) + 2 y zd/(3n^3)
    and their time derivatives along the HCW flow (zdd = -n^2 z). q(x_h(t)) solves Eq. 4.25 when
    x_h(t) is a centred bounded HCW solution (checked symbolically in the tests). LVLH; units per
    unit eps: km^2 s^2 (positions), km^2 s (velocities). Seed: Ginn Eq. 4.25, 4.28-4.31 (corrected).
    """
    xh = np.asarray(xh, dtype=float)
    x, y, z, xd, yd, zd = (xh[..., j] for j in range(6))
    n2 = n * n
    out = np.empty(xh.shape)
    out[..., 0] = -(y * y + 2.0 * z * z) / (6.0 * n2)
    out[..., 1] = -(x * y + 2.0 * z * zd / n) / (6.0 * n2)
    out[..., 2] = 2.0 * x * z / (3.0 * n2) + 2.0 * y * zd / (3.0 * n2 * n)
    # derivatives, using zdd = -n^2 z of the HCW flow
    out[..., 3] = -(y * yd + 2.0 * z * zd) / (3.0 * n2)
    out[..., 4] = -(xd * y + x * yd + 2.0 * zd * zd / n - 2.0 * n * z * z) / (6.0 * n2)
    out[..., 5] = 2.0 * (xd * z + x * zd) / (3.0 * n2) + 2.0 * (yd * zd - n2 * y * z) / (3.0 * n2 * n)
    return out


def vaddi_perturbation(t, x_h0, n: float, x_p0=None) -> np.ndarray:
    """x_p(t) of Eq. 4.25 (no eps on the right), LVLH, per unit eps: (N,6) or (6,) for scalar t.

    x_p(t) = q(x_h(t)) + Phi_h(t) (x_p0 - q(x_h0)), q = :func:`vaddi_particular`, x_h(t) =
    Phi_h(t) x_h0. x_p0 defaults to the drift-free [0,0,0,0,ydot_p0,0]. For the projected-circular
    case with x_p0 = 0 this is twice Ginn's printed Eq. 4.29-4.30 (convolution part) and Eq. 4.31
    with the constant 6 restored (ERRATA). x_h0: centred bounded HCW state or HCWGeometry.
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

    LVLH of a circular chief, km & km/s; t (s) scalar or (N,). geom_or_x0: the centred bounded
    HCW motion (HCWGeometry or (6,) state); eps = 3 mu / (2 r_c^4). x_p0 defaults to the
    drift-free correction, so the predictor starts at :func:`vaddi_correction`'s ICs.
    """
    x0 = _as_state(geom_or_x0, n)
    t_arr = np.asarray(t, dtype=float)
    return hcw_stm(t_arr, n) @ x0 + eps * vaddi_perturbation(t_arr, x0, n, x_p0)
