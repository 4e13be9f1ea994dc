"""Tschauner-Hempel (TH) periodicity at an arbitrary epoch (Sengupta, Sharma, Vadali, Eq. 16-22).

State: formopt's nondimensional TH state s = [x, y, z, x', y', z'] (x radial, y along-track,
z orbit normal; rho = varrho (1 + e cos f) / rho0, ' = d/df, f the chief's true anomaly), see
:func:`formopt.frames.lvlh_to_th`. Model: linear TH equations (Sengupta Eq. 14) about a
Keplerian chief, 0 <= e < 1. Row/column indices below are Sengupta's, 1-based
(rows x, y, z, x', y', z'; columns c1..c6).

Checked here (see tests/test_corrections_th.py): det L = e (so L is singular at e = 0, where the
c3 column becomes -c1), l1, l2, l3 of Eq. 18 are the c3 row of L^-1 times det L, and Eq. 20 is
the minimum-norm correction (Sengupta's example f_i = 105 deg, e = 0.3 gives x' = 0.762,
y' = -1.331).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..elements import E_from_f
from ..frames import lvlh_to_th, th_to_lvlh

TWO_PI = 2.0 * np.pi


class THParams(NamedTuple):
    """Periodic TH relative-orbit parameters of Sengupta Eq. 21-22 (nondimensional, angles rad)."""

    rho1: float
    rho2: float
    rho3: float
    alpha: float
    beta: float


def eccentric_anomaly_continuous(f: float, e: float) -> float:
    """Eccentric anomaly E(f) continuous in f (same revolution count as f), rad."""
    k = np.floor((f + np.pi) / TWO_PI)
    return E_from_f(f - TWO_PI * k, e) + TWO_PI * k


def th_H(f: float, e: float) -> float:
    """Carter's integral H(f) = int_0^f cos f / (1 + e cos f)^3 df (Sengupta Eq. 17).

    Evaluated in the eccentric anomaly, continuous in f across revolutions (its secular part
    -(3e/2) E (1 - e^2)^(-5/2) keeps growing), H(0) = 0. Nondimensional, 0 <= e < 1.
    """
    E = eccentric_anomaly_continuous(f, e)
    return -((1.0 - e**2) ** -2.5) * (1.5 * e * E - (1.0 + e**2) * np.sin(E) + 0.25 * e * np.sin(2.0 * E))


def th_L(f: float, e: float) -> np.ndarray:
    """Matrix L(f) of Sengupta Eq. 16 (6x6): s(f) = L(f) c, c = [c1..c6] the integration constants.

    Rows [x, y, z, x', y', z'] of the TH state (nondimensional, ' = d/df); H(f) from Eq. 17,
    continuous in f. det L = e: singular at e = 0 (the c3 column equals -c1 there).
    """
    c, s = np.cos(f), np.sin(f)
    c2, s2 = np.cos(2.0 * f), np.sin(2.0 * f)
    rho = 1.0 + e * c
    H = th_H(f, e)
    L = np.zeros((6, 6))
    L[0, :3] = [c * rho, s * rho, 2.0 * e * s * rho * H - c / rho]
    L[1, :4] = [-s * (2.0 + e * c), c * (2.0 + e * c), 2.0 * rho**2 * H, 1.0]
    L[2, 4:] = [c, s]
    L[3, :3] = [-(s + e * s2), c + e * c2, 2.0 * e * (c + e * c2) * H + (s + e * s2) / rho**2]
    L[4, :3] = [-(2.0 * c + e * c2), -(2.0 * s + e * s2), -2.0 * (e * (2.0 * s + e * s2) * H - c / rho)]
    L[5, 4:] = [-s, c]
    return L


def th_l_coefficients(f_i: float, e: float) -> tuple[float, float, float]:
    """(l1, l2, l3) of Sengupta Eq. 18 at epoch true anomaly f_i (nondimensional).

    l1 = e^2 + 3 e cos f_i + 2, l2 = e sin f_i (1 + e cos f_i), l3 = (1 + e cos f_i)^2;
    c3 = 0 (no secular growth of Eq. 14) iff l1 x + l2 x' + l3 y' = 0.
    """
    c, s = np.cos(f_i), np.sin(f_i)
    return e**2 + 3.0 * e * c + 2.0, e * s * (1.0 + e * c), (1.0 + e * c) ** 2


def th_periodicity_residual(s, f_i: float, e: float) -> float:
    """Left side of Sengupta Eq. 18, l1 x + l2 x' + l3 y', for the TH state s at f_i.

    Zero iff the linear TH motion from s is periodic (c3 = 0). Nondimensional TH state
    [x, y, z, x', y', z'].
    """
    s = np.asarray(s, float)
    l1, l2, l3 = th_l_coefficients(f_i, e)
    return l1 * s[0] + l2 * s[3] + l3 * s[4]


def th_correct(s, f_i: float, e: float) -> tuple[np.ndarray, np.ndarray]:
    """Minimum-norm in-plane velocity correction for TH periodicity (Sengupta Eq. 19-20).

    Input/output: TH state [x, y, z, x', y', z'] at true anomaly f_i (nondimensional).
    Returns (s_corrected, [dx', dy']) with (dx', dy') the minimum 2-norm change of (x', y')
    that satisfies Eq. 18. Linear TH model, Keplerian chief.
    """
    s = np.asarray(s, float)
    _, l2, l3 = th_l_coefficients(f_i, e)
    r = th_periodicity_residual(s, f_i, e)
    d = -r / (l2**2 + l3**2) * np.array([l2, l3])
    out = s.copy()
    out[3:5] += d
    return out, d


def th_constants(s, f_i: float, e: float) -> np.ndarray:
    """Integration constants c = [c1..c6] of Sengupta Eq. 16 for the TH state s at f_i.

    Solves L(f_i) c = s (Eq. 16). At e = 0 L is singular (det L = e); there column 3 is
    replaced by the HCW drift mode (x, y, x', y') = (2, -3 f, 0, -3), so c1, c2, c4, c5, c6
    are the HCW periodic constants and c3 is the drift-mode coefficient (zero iff periodic).
    """
    s = np.asarray(s, float)
    L = th_L(f_i, e)
    if e == 0.0:
        L[:, 2] = [2.0, -3.0 * f_i, 0.0, 0.0, -3.0, 0.0]
    return np.linalg.solve(L, s)


def th_parameters(s, f_i: float, e: float) -> THParams:
    """Relative-orbit parameters (rho1, rho2, rho3, alpha, beta) of Sengupta Eq. 22 from s at f_i.

    rho1 = |(c1, c2)|, rho2 = c4, rho3 = |(c5, c6)|, alpha = atan2(c1, c2), beta = atan2(c5, c6)
    (the quadrant-safe reading of Eq. 22b). Meaningful for a periodic state (c3 = 0, e.g. after
    :func:`th_correct`); for other states it gives the c1, c2, c4 part and drops c3.
    Nondimensional TH state and parameters, angles in rad.
    """
    c = th_constants(s, f_i, e)
    return THParams(
        rho1=float(np.hypot(c[0], c[1])),
        rho2=float(c[3]),
        rho3=float(np.hypot(c[4], c[5])),
        alpha=float(np.arctan2(c[0], c[1])),
        beta=float(np.arctan2(c[4], c[5])),
    )


def th_periodic_state(params, f: float, e: float) -> np.ndarray:
    """Periodic TH solution of Sengupta Eq. 21 and its f-derivative at true anomaly f.

    x = rho1 sin(f + alpha)(1 + e cos f), y = rho1 cos(f + alpha)(2 + e cos f) + rho2,
    z = rho3 sin(f + beta). Returns the TH state [x, y, z, x', y', z'] (nondimensional, ' = d/df).
    ``params`` is a :class:`THParams` or a (rho1, rho2, rho3, alpha, beta) sequence.
    """
    r1, r2, r3, al, be = params
    c, s = np.cos(f), np.sin(f)
    sa, ca = np.sin(f + al), np.cos(f + al)
    rho = 1.0 + e * c
    return np.array(
        [
            r1 * sa * rho,
            r1 * ca * (1.0 + rho) + r2,
            r3 * np.sin(f + be),
            r1 * (ca * rho - e * sa * s),
            r1 * (-sa * (1.0 + rho) - e * ca * s),
            r3 * np.cos(f + be),
        ]
    )


def th_correct_lvlh(x_lvlh, f_i: float, e: float, a: float, mu: float, rho0: float = 1.0) -> np.ndarray:
    """Dimensional wrapper of :func:`th_correct` (Sengupta Eq. 20 with Eq. 10-11 and 36).

    x_lvlh: deputy LVLH state [x, y, z, vx, vy, vz] (km, km/s; x radial, y along-track, z normal;
    rotating-frame velocities) at the chief's true anomaly f_i; chief semi-major axis a (km),
    eccentricity e, mu (km^3/s^2), n = sqrt(mu / a^3). Returns the corrected LVLH state. The
    correction is linear, so the result does not depend on the scale rho0 (km).
    """
    n = np.sqrt(mu / a**3)
    s = lvlh_to_th(x_lvlh, f_i, e, n, rho0)
    s_c, _ = th_correct(s, f_i, e)
    return th_to_lvlh(s_c, f_i, e, n, rho0)


def th_drift_per_orbit(x_lvlh, f_i: float, e: float, n: float) -> float:
    """Secular along-track drift (km per chief orbit) of the linear TH motion (Sengupta Eq. 14, 16)
    from the dimensional LVLH state x_lvlh (km, km/s) at true anomaly f_i: the growth per orbit of
    the time mean of y, the quantity formopt.metrics.along_track_drift ("mean_y") measures.

    In y = varrho_y only the c3 column of L grows: L_23 = 2 (1 + e cos f)^2 H(f), and Carter's H
    (Eq. 17) gains dH = -3 pi e (1 - e^2)^(-5/2) per revolution, so y(f + 2 pi) - y(f) =
    2 rho0 c3 dH (1 + e cos f); its time mean over an orbit (dt = df / (n-bar (1 + e cos f)^2),
    n-bar = n (1 - e^2)^(-3/2)) is (1 - e^2) times that amplitude:
    drift = -6 pi e c3 rho0 (1 - e^2)^(-3/2). At e = 0 (drift mode y = -3 f c3) it is -6 pi c3 rho0.
    Zero after :func:`th_correct` (c3 = 0). n: chief mean motion (rad/s).
    """
    s = lvlh_to_th(x_lvlh, f_i, e, n, 1.0)
    c3 = th_constants(s, f_i, e)[2]
    if e == 0.0:
        return float(-6.0 * np.pi * c3)
    return float(-6.0 * np.pi * e * c3 * (1.0 - e**2) ** -1.5)
