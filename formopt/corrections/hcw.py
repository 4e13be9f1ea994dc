"""HCW bounded relative orbits: geometry <-> initial conditions (Ginn 2006, Eq. 4.15, Table 4.1).

Frame LVLH/Hill of a circular chief (x radial, y along-track, z orbit normal); units km, s, rad.
General HCW solution (Ginn Eq. 4.15), with phase nt measured from t = 0:

    x(t) = A cos(nt + alpha) + x_off
    y(t) = -2A sin(nt + alpha) - (3/2) n x_off t + y_off
    z(t) = B cos(nt + beta)

Bounded motion needs x_off = 0 (equivalently ydot = -2 n x). Pure numpy.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

__all__ = [
    "HCWGeometry",
    "hcw_ics",
    "hcw_geometry",
    "projected_circular",
    "general_circular",
    "hcw_drift_rate",
    "NoDrift",
    "hcw_no_drift",
]


@dataclass(frozen=True)
class HCWGeometry:
    """Integration constants of Ginn Eq. 4.15 (km, rad): in-plane amplitude A and phase alpha,
    cross-track amplitude B and phase beta, radial offset x_off and along-track offset y_off."""

    A_km: float
    alpha_rad: float
    B_km: float
    beta_rad: float
    x_off_km: float = 0.0
    y_off_km: float = 0.0


def hcw_ics(geom: HCWGeometry, n: float) -> np.ndarray:
    """LVLH state [x, y, z, xdot, ydot, zdot] (km, km/s) at t = 0 of Ginn Eq. 4.15 and its derivative.

    n: chief mean motion (rad/s). x = A cos a + x_off, y = -2A sin a + y_off, z = B cos b,
    xdot = -A n sin a, ydot = -2 A n cos a - (3/2) n x_off, zdot = -B n sin b.
    """
    A, a, B, b = geom.A_km, geom.alpha_rad, geom.B_km, geom.beta_rad
    xo, yo = geom.x_off_km, geom.y_off_km
    return np.array([
        A * np.cos(a) + xo,
        -2.0 * A * np.sin(a) + yo,
        B * np.cos(b),
        -A * n * np.sin(a),
        -2.0 * A * n * np.cos(a) - 1.5 * n * xo,
        -B * n * np.sin(b),
    ])


def hcw_geometry(x0, n: float) -> HCWGeometry:
    """Inverse of :func:`hcw_ics` for any LVLH state x0 (km, km/s) at t = 0 (Ginn Eq. 4.15).

    x_off = 4x + 2 ydot/n, A cos alpha = x - x_off, A sin alpha = -xdot/n,
    y_off = y - 2 xdot/n, B cos beta = z, B sin beta = -zdot/n (A, B >= 0, angles in (-pi, pi]).
    """
    x, y, z, xd, yd, zd = np.asarray(x0, dtype=float)
    x_off = 4.0 * x + 2.0 * yd / n
    ac, as_ = x - x_off, -xd / n
    bc, bs = z, -zd / n
    return HCWGeometry(A_km=float(np.hypot(ac, as_)), alpha_rad=float(np.arctan2(as_, ac)),
                       B_km=float(np.hypot(bc, bs)), beta_rad=float(np.arctan2(bs, bc)),
                       x_off_km=float(x_off), y_off_km=float(y - 2.0 * xd / n))


def projected_circular(rho_km: float, alpha_rad: float, n: float) -> np.ndarray:
    """ICs of a projected-circular orbit (circle of radius rho in the y-z plane), LVLH km, km/s.

    Ginn Example 3: B = 2A, beta = alpha, A = rho / 2, no offsets. ``hcw_geometry`` of the
    result returns the geometry. rho = 10 km, alpha = 0 / pi/2 are the thesis' deputies 1 / 2.
    """
    return hcw_ics(HCWGeometry(0.5 * rho_km, alpha_rad, rho_km, alpha_rad), n)


def general_circular(rho_km: float, alpha_rad: float, n: float) -> np.ndarray:
    """ICs of a general-circular orbit (|rho(t)| = rho in 3-D), LVLH km, km/s.

    A = rho / 2, B = sqrt(3) rho / 2, beta = alpha, no offsets: x^2 + y^2 + z^2
    = A^2 cos^2 + 4 A^2 sin^2 + 3 A^2 cos^2 = rho^2 (HCW, Eq. 4.15).
    """
    return hcw_ics(HCWGeometry(0.5 * rho_km, alpha_rad, 0.5 * np.sqrt(3.0) * rho_km, alpha_rad), n)


def hcw_drift_rate(x0, n: float) -> float:
    """Along-track secular rate of the HCW solution from x0: -(3/2) n x_off (km/s), Eq. 4.15.

    Equals -3 (ydot + 2 n x) with x_off = 4x + 2 ydot / n.
    """
    x0 = np.asarray(x0, dtype=float)
    return float(-1.5 * n * (4.0 * x0[0] + 2.0 * x0[4] / n))


class NoDrift(NamedTuple):
    """Result of :func:`hcw_no_drift`: the drift-free state (km, km/s), the along-track
    impulse magnitude dv_km_s (km/s, >= 0) and the impulse vector dv_vec_km_s (LVLH, km/s)."""

    state: np.ndarray
    dv_km_s: float
    dv_vec_km_s: np.ndarray


def hcw_no_drift(x0, n: float) -> NoDrift:
    """Set ydot = -2 n x so that x_off = 0 (no HCW along-track drift, Ginn Eq. 4.15).

    Position, xdot and zdot are kept; the change is one along-track impulse
    dv = (-2 n x) - ydot (km/s, LVLH y). Assumes the HCW model (circular chief, no J2).
    """
    x0 = np.asarray(x0, dtype=float)
    out = x0.copy()
    out[4] = -2.0 * n * x0[0]
    dv = out[4] - x0[4]
    return NoDrift(state=out, dv_km_s=float(abs(dv)), dv_vec_km_s=np.array([0.0, dv, 0.0]))
