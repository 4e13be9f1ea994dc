"""Closed-form state transition matrix of the linear Tschauner-Hempel (TH) equations.

This is the Yamanaka-Ankersen STM (Yamanaka & Ankersen, JGCD 25(1), 2002, 60-66) written for
formopt's TH state s = [x, y, z, x', y', z'] (x radial, y along-track, z orbit normal;
nondimensional, rho = varrho (1 + e cos f) / rho0, ' = d/df; Sengupta Eq. 10-11, 14).

Derivation (so the frame mapping is explicit, not copied from YA's x-along / z-down axes):
the in-plane fundamental solutions are Sengupta's Eq. 16 columns c1, c2, c4 and, instead of the
c3 column (which degenerates into -c1 at e = 0: det L = e), the combination
[(1 - e^2) c3 + c1] / e. Writing H(f) of Sengupta Eq. 17 through the mean anomaly,

    H(f) = [ sin f (2 + e cos f) / (2 rho^2) - (3 e / 2) J ] / (1 - e^2),
    J(f) = int df / rho^2 = M(f) / (1 - e^2)^(3/2)   (rho = 1 + e cos f),

that combination is x = 2 - 3 e rho sin f J, y = -3 rho^2 J: YA's "2 - 3 e s J" solution, regular
at e = 0 (there it is the HCW drift mode x = 2, y = -3 f). J is YA's k^2 (t - t0); only its
increment matters (shifting J adds a multiple of the c2 and c4 solutions), so the STM uses
J = [M(f) - M(f0)] / (1 - e^2)^(3/2) with M continuous in f (no wrapping): the STM is valid over
any number of revolutions and for f < f0.
"""
from __future__ import annotations

import numpy as np

from ..elements import M_from_f


def th_time_integral(f0: float, f: float, e: float) -> float:
    """J(f) - J(f0) = int_{f0}^{f} df / (1 + e cos f)^2 = n-bar (t - t0), continuous in f.

    Units: nondimensional (rad). Two-body Keplerian chief, 0 <= e < 1. Equals YA's
    k^2 (t - t0); computed from the continuous mean anomaly (Sengupta Eq. 37), so it keeps growing
    across revolutions.
    """
    return (M_from_f(f, e) - M_from_f(f0, e)) / (1.0 - e**2) ** 1.5


def th_fundamental(f: float, e: float, J: float) -> np.ndarray:
    """Fundamental matrix Psi(f) (6x6) of the linear TH equations (Sengupta Eq. 14) in the TH state.

    Rows: [x, y, z, x', y', z'] (x radial, y along-track, z normal; nondimensional, ' = d/df).
    Columns: (1) x = rho cos f, y = -(1 + rho) sin f   [Sengupta Eq. 16 c1]
             (2) x = rho sin f, y =  (1 + rho) cos f   [c2]
             (3) x = 2 - 3 e rho sin f J, y = -3 rho^2 J  (regular replacement of c3)
             (4) y = 1 [c4];  (5) z = cos f [c5];  (6) z = sin f [c6]
    with rho = 1 + e cos f and J = int df / rho^2 measured from any fixed origin.
    """
    c, s = np.cos(f), np.sin(f)
    c2, s2 = np.cos(2.0 * f), np.sin(2.0 * f)
    rho = 1.0 + e * c
    P = np.zeros((6, 6))
    # column 1
    P[0, 0] = rho * c
    P[1, 0] = -(1.0 + rho) * s
    P[3, 0] = -(s + e * s2)
    P[4, 0] = -(2.0 * c + e * c2)
    # column 2
    P[0, 1] = rho * s
    P[1, 1] = (1.0 + rho) * c
    P[3, 1] = c + e * c2
    P[4, 1] = -(2.0 * s + e * s2)
    # column 3 (secular / drift)
    P[0, 2] = 2.0 - 3.0 * e * rho * s * J
    P[1, 2] = -3.0 * rho**2 * J
    P[3, 2] = -3.0 * e * ((c + e * c2) * J + s / rho)
    P[4, 2] = -3.0 + 6.0 * e * rho * s * J
    # column 4
    P[1, 3] = 1.0
    # out of plane
    P[2, 4], P[5, 4] = c, -s
    P[2, 5], P[5, 5] = s, c
    return P


def ya_stm(f0: float, f: float, e: float) -> np.ndarray:
    """Yamanaka-Ankersen STM Phi(f, f0) (6x6) with s(f) = Phi(f, f0) s(f0).

    Frame/units: formopt TH state [x, y, z, x', y', z'] (LVLH axes: x radial, y along-track,
    z normal; nondimensional positions rho = varrho (1 + e cos f) / rho0, derivatives w.r.t.
    true anomaly f, rad). Assumptions: linearized relative motion (Sengupta Eq. 14) about a
    Keplerian chief, 0 <= e < 1. Valid for any f, f0 (several revolutions, backwards too).
    e = 0 gives the HCW STM in the scaling t -> f = n t, velocities divided by n.
    """
    if not 0.0 <= e < 1.0:
        raise ValueError(f"ya_stm: eccentricity must satisfy 0 <= e < 1, got {e}")
    J = th_time_integral(f0, f, e)
    return th_fundamental(f, e, J) @ np.linalg.inv(th_fundamental(f0, e, 0.0))
