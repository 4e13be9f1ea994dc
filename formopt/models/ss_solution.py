"""Closed-form solution of the Schweighart-Sedwick J2-modified HCW (MHCW) equations.

Pure numpy (no CasADi). Frame: LVLH/Hill (x radial, y along-track, z orbit normal); units km, s,
rad. The forced solution (Eq. 5.21 with its J2 forcing, :func:`ss_solution`, model ``ss_mean``) is
written in the frame of the *mean* circular reference orbit; the homogeneous STM (:func:`ss_stm`,
model ``ss``) is the motion relative to the real J2 chief (the forcing, common to chief and
deputy, cancels in the difference). Seed: Ginn (2006) Sec. 5.1, Eq. 5.13, 5.19,
5.21-5.25, Appendix C, with the corrections of ``shared/ERRATA.md`` (each one verified in
``tests/test_ss_solution.py``):

    x'' - 2nc y' - (5c^2 - 2) n^2 x = (3/4) A_J2 sin^2 i cos 2 theta(t)       (Eq. 5.21)
    y'' + 2nc x'                    = (1/2) A_J2 sin^2 i sin 2 theta(t)
    z'' + (3c^2 - 2) n^2 z          = 0

    s = 3 J2 Re^2 (1 + 3 cos 2i) / (8 r_c^2)                                    (Eq. 5.13)
    c = sqrt(1 + s)                                                              (Eq. 5.19)
    k = n c + 3 sqrt(mu) J2 Re^2 cos^2 i / (2 r_c^(7/2))                         (Eq. 5.22, corrected)
    A_J2 = -3 n^2 J2 Re^2 / r_c,   theta(t) = theta0 + k t.

Ginn's x forcing -3 n^2 J2 (Re^2/r_c)(1/2 - (3/2) sin^2 i sin^2 kt - (1 + 3 cos 2i)/8) equals
(3/4) A_J2 sin^2 i cos 2kt exactly (zero mean). Ginn has theta0 = 0 (chief at the ascending
node at t = 0); here theta0 is the chief's argument of latitude at epoch.

Useful identities (a = 3 + 5s, g = 2 n c, w = n sqrt(1 - s), w_z = n sqrt(1 + 3s)):
g^2 - a n^2 = w^2 (in-plane frequency), 1 - g^2/w^2 = (5s + 3)/(s - 1).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

__all__ = [
    "SSConstants",
    "ss_constants",
    "ss_matrix",
    "ss_stm",
    "ss_j2_periodic",
    "ss_forced",
    "ss_solution",
    "ss_bounded_ics",
    "ss_drift_free_ics",
    "SSSecular",
    "ss_secular_terms",
]


@dataclass(frozen=True)
class SSConstants:
    """Constants of the MHCW model for one circular chief (Ginn Eq. 5.13, 5.19, 5.22, 5.21).

    Units: km, s, rad. ``i`` is the chief inclination (rad), ``r_c`` the reference radius (km).
    Derived: n = sqrt(mu / r_c^3) (rad/s), s (-), c = sqrt(1 + s) (-), k (rad/s, corrected
    Eq. 5.22), A_J2 = -3 n^2 J2 Re^2 / r_c (km/s^2).
    """

    mu: float
    re: float
    j2: float
    r_c: float
    i: float
    n: float
    s: float
    c: float
    k: float
    A_J2: float

    @property
    def sin2i(self) -> float:
        """sin^2 i (-)."""
        return float(np.sin(self.i) ** 2)

    @property
    def w_xy(self) -> float:
        """In-plane homogeneous frequency n sqrt(1 - s) (rad/s)."""
        return float(self.n * np.sqrt(1.0 - self.s))

    @property
    def w_z(self) -> float:
        """Cross-track homogeneous frequency n sqrt(1 + 3s) (rad/s)."""
        return float(self.n * np.sqrt(1.0 + 3.0 * self.s))

    @property
    def Fx(self) -> float:
        """Radial forcing amplitude (3/4) A_J2 sin^2 i of cos 2 theta (km/s^2), Eq. 5.21."""
        return 0.75 * self.A_J2 * self.sin2i

    @property
    def Fy(self) -> float:
        """Along-track forcing amplitude (1/2) A_J2 sin^2 i of sin 2 theta (km/s^2), Eq. 5.21."""
        return 0.5 * self.A_J2 * self.sin2i

    @property
    def alpha2(self) -> float:
        """cos 2 theta amplitude of x in the periodic particular solution of Eq. 5.21 (km).

        alpha_2 = (Fx - 2nc Fy / (2k)) / (w^2 - 4k^2)
                = -(1/4) A_J2 sin^2 i (3k - 2nc) / (k (4k^2 - n^2 + n^2 s)),
        the cos 2kt coefficient of (corrected) Eq. 5.23; used undefined in Ginn App. D.
        """
        g = 2.0 * self.n * self.c
        om = 2.0 * self.k
        return (self.Fx - g * self.Fy / om) / (self.w_xy**2 - om**2)

    @property
    def beta2(self) -> float:
        """sin 2 theta amplitude of y in the periodic particular solution of Eq. 5.21 (km).

        beta_2 = -(Fy + 2nc 2k alpha_2) / (2k)^2, the sin 2kt coefficient of Eq. 5.24.
        """
        g = 2.0 * self.n * self.c
        om = 2.0 * self.k
        return -(self.Fy + g * om * self.alpha2) / om**2


def ss_constants(mu: float, re: float, j2: float, r_c: float, i: float) -> SSConstants:
    """MHCW constants for a circular chief of radius ``r_c`` (km) and inclination ``i`` (rad).

    Seed: Ginn Eq. 5.13 (s), 5.19 (c), 5.22 with the ERRATA correction
    k = n c + 3 sqrt(mu) J2 Re^2 cos^2 i / (2 r_c^(7/2)) (the printed sqrt(mu J2 Re^2) is not
    a rate), A_J2 below Eq. 5.25. Units: mu km^3/s^2, re km, j2 (-).
    """
    n = float(np.sqrt(mu / r_c**3))
    s = 3.0 * j2 * re**2 * (1.0 + 3.0 * np.cos(2.0 * i)) / (8.0 * r_c**2)
    c = float(np.sqrt(1.0 + s))
    k = n * c + 3.0 * np.sqrt(mu) * j2 * re**2 * np.cos(i) ** 2 / (2.0 * r_c**3.5)
    A = -3.0 * n**2 * j2 * re**2 / r_c
    return SSConstants(mu=float(mu), re=float(re), j2=float(j2), r_c=float(r_c), i=float(i),
                       n=n, s=float(s), c=c, k=float(k), A_J2=float(A))


def ss_matrix(n: float, s: float) -> np.ndarray:
    """(6,6) system matrix of the homogeneous MHCW equations, LVLH, state [r (km), v (km/s)].

    Ginn App. C.1 corrected: the (6,3) entry is -beta^2 n0^2 = -(1 + 3s) n^2 (printed with a
    + sign, which would make z grow exponentially); alpha^2 n0^2 = (3 + 5s) n^2, n0 = n c.
    """
    c = np.sqrt(1.0 + s)
    A = np.zeros((6, 6))
    A[0:3, 3:6] = np.eye(3)
    A[3, 0] = (3.0 + 5.0 * s) * n**2
    A[3, 4] = 2.0 * n * c
    A[4, 3] = -2.0 * n * c
    A[5, 2] = -(1.0 + 3.0 * s) * n**2
    return A


def ss_stm(t, n: float, s: float) -> np.ndarray:
    """Closed-form homogeneous MHCW state transition matrix Phi(t, 0), LVLH, km & km/s.

    Seed: Ginn App. C.4, re-derived (see notes/ginn_corrections.md for the printed misprints:
    Phi_2,5 has (s - 1)^{3/2} for (1 - s)^{3/2} and "sqrt(1-s) t" for "n sqrt(1-s) t"; Phi_4,4,
    Phi_5,1 and Phi_6,3 are missing, Phi_4,5 printed twice). With w = n sqrt(1 - s),
    g = 2 n sqrt(1 + s), a = 3 + 5s, w_z = n sqrt(1 + 3s), q = (5s + 3)/(s - 1):

        Phi11 = q cos wt + g^2/w^2       Phi14 = sin(wt)/w      Phi15 = g (1 - cos wt)/w^2
        Phi21 = g q (t - sin(wt)/w)      Phi22 = 1              Phi24 = -g (1 - cos wt)/w^2
        Phi25 = q t + g^2 sin(wt)/w^3    Phi33 = cos w_z t      Phi36 = sin(w_z t)/w_z
        Phi41 = -q w sin wt              Phi44 = cos wt         Phi45 = g sin(wt)/w
        Phi51 = g q (1 - cos wt)         Phi54 = -g sin(wt)/w   Phi55 = q + (g^2/w^2) cos wt
        Phi63 = -w_z sin w_z t           Phi66 = cos w_z t

    ``t`` scalar -> (6,6); array of shape (N,) -> (N,6,6). s = 0 gives the HCW STM printed
    after Ginn Eq. 4.28. Valid for -1/3 < s < 1.
    """
    t_arr = np.asarray(t, dtype=float)
    tt = np.atleast_1d(t_arr)
    w = n * np.sqrt(1.0 - s)
    g = 2.0 * n * np.sqrt(1.0 + s)
    wz = n * np.sqrt(1.0 + 3.0 * s)
    q = (5.0 * s + 3.0) / (s - 1.0)
    G = g**2 / w**2
    cw, sw = np.cos(w * tt), np.sin(w * tt)
    cz, sz = np.cos(wz * tt), np.sin(wz * tt)
    P = np.zeros(tt.shape + (6, 6))
    P[:, 0, 0] = q * cw + G
    P[:, 0, 3] = sw / w
    P[:, 0, 4] = g * (1.0 - cw) / w**2
    P[:, 1, 0] = g * q * (tt - sw / w)
    P[:, 1, 1] = 1.0
    P[:, 1, 3] = -g * (1.0 - cw) / w**2
    P[:, 1, 4] = q * tt + G * sw / w
    P[:, 2, 2] = cz
    P[:, 2, 5] = sz / wz
    P[:, 3, 0] = -q * w * sw
    P[:, 3, 3] = cw
    P[:, 3, 4] = g * sw / w
    P[:, 4, 0] = g * q * (1.0 - cw)
    P[:, 4, 3] = -g * sw / w
    P[:, 4, 4] = q + G * cw
    P[:, 5, 2] = -wz * sz
    P[:, 5, 5] = cz
    return P[0] if t_arr.ndim == 0 else P


def ss_j2_periodic(t, consts: SSConstants, theta0: float = 0.0) -> np.ndarray:
    """Periodic particular solution of Eq. 5.21: [a2 cos 2th, b2 sin 2th, 0, -2k a2 sin 2th, 2k b2 cos 2th, 0].

    theta = theta0 + k t; a2 = consts.alpha2, b2 = consts.beta2 (km). LVLH of the mean reference
    orbit, km & km/s. This is the motion of a point that stays on the *mean* bounded orbit while
    the J2 forcing acts: it is the part of Ginn's Eq. 5.23-5.24 at frequency 2k.
    ``t`` scalar -> (6,); (N,) -> (N,6).
    """
    t_arr = np.asarray(t, dtype=float)
    tt = np.atleast_1d(t_arr)
    th2 = 2.0 * (theta0 + consts.k * tt)
    a2, b2, om = consts.alpha2, consts.beta2, 2.0 * consts.k
    out = np.zeros(tt.shape + (6,))
    out[:, 0] = a2 * np.cos(th2)
    out[:, 1] = b2 * np.sin(th2)
    out[:, 3] = -om * a2 * np.sin(th2)
    out[:, 4] = om * b2 * np.cos(th2)
    return out[0] if t_arr.ndim == 0 else out


def ss_forced(t, consts: SSConstants, theta0: float = 0.0) -> np.ndarray:
    """Particular response of Eq. 5.21 from zero initial conditions, LVLH, km & km/s.

    Exact: x_f(t) = p(t) - Phi(t) p(0), with p = :func:`ss_j2_periodic` (a particular solution)
    and Phi = :func:`ss_stm`. Written out for x (theta0 = 0) it is the J2 part of the corrected
    Ginn Eq. 5.23, including the term c A_J2 sin^2 i / (2 k n (1 - s)) (1 - cos(n sqrt(1-s) t))
    missing from the print; the y part is that of Eq. 5.24 with the corrected secular rate
    (5s + 3)/(s - 1) A_J2 sin^2 i cos(2 theta0) / (4k) and the added
    (1 + s) A_J2 sin^2 i / (k n (1 - s)^{3/2}) sin(n sqrt(1-s) t). z_f = 0 (Eq. 5.25).
    ``t`` scalar -> (6,); (N,) -> (N,6). Full solution: ss_stm(t) @ x0 + ss_forced(t).
    """
    p0 = ss_j2_periodic(0.0, consts, theta0)
    t_arr = np.asarray(t, dtype=float)
    out = ss_j2_periodic(t_arr, consts, theta0) - ss_stm(t_arr, consts.n, consts.s) @ p0
    return out


def ss_solution(t_array, x0, consts: SSConstants, theta0: float = 0.0) -> np.ndarray:
    """MHCW (Eq. 5.21) state at times ``t_array`` (s) from x0 = [r (km), v (km/s)] at t = 0.

    Returns (N,6) (or (6,) for scalar t): Phi(t) x0 + ss_forced(t). LVLH of the mean reference
    orbit whose argument of latitude is theta0 + k t. Seed: corrected Ginn Eq. 5.23-5.25.
    """
    x0 = np.asarray(x0, dtype=float)
    t_arr = np.asarray(t_array, dtype=float)
    return ss_stm(t_arr, consts.n, consts.s) @ x0 + ss_forced(t_arr, consts, theta0)


class SSSecular(NamedTuple):
    """Non-periodic terms of an MHCW solution (LVLH, km, km/s).

    drift_rate: coefficient of t in y(t) (km/s); x_off: constant term of x(t) (km);
    y_off: constant term of y(t) (km).
    """

    drift_rate: float
    x_off: float
    y_off: float


def ss_secular_terms(x0, consts: SSConstants, theta0: float = 0.0,
                     include_forcing: bool = True) -> SSSecular:
    """Secular along-track rate and x / y offsets of the MHCW solution from x0 (t = 0).

    From the STM (and, if ``include_forcing``, the J2 forcing of Eq. 5.21), with g = 2nc,
    w = n sqrt(1 - s), h = ydot0 + g x0 + [Fy cos 2theta0 / (2k)]:
        drift_rate = (5s + 3)/(s - 1) h      (corrected Ginn Eq. 5.24 secular coefficient)
        x_off      = g h / w^2
        y_off      = y0 - g xdot0 / w^2 [+ forced constant, zero for theta0 = 0].
    ``include_forcing=False`` gives the terms of the homogeneous solution only.
    """
    x0 = np.asarray(x0, dtype=float)
    n, s, k = consts.n, consts.s, consts.k
    g = 2.0 * n * consts.c
    w2 = consts.w_xy**2
    q = (5.0 * s + 3.0) / (s - 1.0)
    h = x0[4] + g * x0[0]
    y_off = x0[1] - g * x0[3] / w2
    if include_forcing:
        h += consts.Fy * np.cos(2.0 * theta0) / (2.0 * k)
        # ss_forced = p(t) - Phi(t) p(0) with p of zero mean: its constant parts are those of
        # -Phi(t) p(0); p0[4] + g p0[0] = -Fy cos(2 theta0) / (2k) gives the h term above.
        p0 = ss_j2_periodic(0.0, consts, theta0)
        y_off -= p0[1] - g * p0[3] / w2
    return SSSecular(drift_rate=float(q * h), x_off=float(g * h / w2), y_off=float(y_off))


def ss_bounded_ics(x0, consts: SSConstants, theta0: float = 0.0,
                   include_j2_term: bool = False) -> np.ndarray:
    """Bounded MHCW initial state through the positions (and zdot) of ``x0`` (Ginn Example 5).

    LVLH, km & km/s. Keeps x0[0:3] and x0[5]; sets, with g = 2 n sqrt(1 + s), w = n sqrt(1 - s):

    * ``include_j2_term=False`` (default): xdot0 = y0 n (1 - s) / (2 sqrt(1 + s)) and
      ydot0 = -2 n sqrt(1 + s) x0: the *homogeneous* MHCW motion is bounded and centred
      (zero drift, zero x and y offset) in the relative model ``ss``; it is NOT bounded in
      Eq. 5.21 / 5.27 (models ss_mean / ss2_mean), whose J2 forcing is measured from the mean
      reference orbit. (The ``ss`` correction changes only ydot: :func:`ss_drift_free_ics`.)
    * ``include_j2_term=True``: the full Eq. 5.21 solution (forcing included) is bounded and
      centred. At theta0 = 0 this is Example 5 with the corrected mean-orbit term,
      ydot0 = -2 n sqrt(1 + s) x0 + 3 n^2 J2 Re^2 (1 - cos 2i) / (8 k r_c); for a general
      theta0 it is p(0) + [homogeneous bounded state through x0 - p(0)], p = ss_j2_periodic
      (equivalently ydot0 = -g x0 - Fy cos 2theta0 / (2k), xdot0 = (y0 - b2 sin 2theta0) w^2/g
      - 2k a2 sin 2theta0). Use it only in the mean-orbit models ss_mean, ss2_mean (Eq. 5.21,
      5.27): against a real J2 chief it drifts about 25.7 km per orbit for the thesis chief (ERRATA).
    """
    x0 = np.asarray(x0, dtype=float)
    n, s = consts.n, consts.s
    c = np.sqrt(1.0 + s)
    out = x0.copy()
    p0 = ss_j2_periodic(0.0, consts, theta0) if include_j2_term else np.zeros(6)
    xm, ym = x0[0] - p0[0], x0[1] - p0[1]
    out[3] = ym * n * (1.0 - s) / (2.0 * c) + p0[3]
    out[4] = -2.0 * n * c * xm + p0[4]
    return out


def ss_drift_free_ics(x0, consts: SSConstants) -> np.ndarray:
    """Drift-free state of the relative (homogeneous) MHCW model ``ss`` with one impulse along y.

    The homogeneous solution's secular along-track rate is (5s + 3)/(s - 1) h with
    h = ydot0 + 2 n c x0 (corrected Ginn Eq. 5.24 without the forcing, :func:`ss_secular_terms`
    with include_forcing=False); it is the only secular term, so the minimum-norm impulse that
    removes it is dv = -h e_y: ydot0 = -2 n sqrt(1 + s) x0, every other component kept (an
    along-track offset y_off = y0 - 2nc xdot0 / w^2 remains, bounded). LVLH km, km/s.
    """
    out = np.asarray(x0, dtype=float).copy()
    out[4] = -2.0 * consts.n * consts.c * out[0]
    return out
