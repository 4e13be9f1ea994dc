"""``hcw`` and ``hcw2``: Hill-Clohessy-Wiltshire and its second-order nonlinear form.

``hcw`` (Ginn Eq. 4.14): x'' - 2n y' - 3n^2 x = u_x, y'' + 2n x' = u_y, z'' + n^2 z = u_z, with the
closed-form STM Phi_h printed after Ginn Eq. 4.28 (:func:`hcw_stm`).
``hcw2`` (Ginn Eq. 4.20): the same plus the quadratic differential gravity
eps [y^2 + z^2 - 2x^2, 2xy, 2xz], eps = 3 mu / (2 r_c^4) (Eq. 4.22).

State (6): the deputy's LVLH state [x, y, z, vx, vy, vz] (km, km/s). Parameters: hcw [n],
hcw2 [n, eps], with n = sqrt(mu / a^3) and r_c = a from the chief's osculating a at epoch.
Assumptions: circular chief, spherical body (no J2), linear (hcw) or quadratic (hcw2)
differential gravity.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from ..elements import Chief
from .base import LVLH_NAMES, Model, make_rhs


def hcw_matrix(n: float) -> np.ndarray:
    """System matrix A_h of the HCW equations (Ginn Eq. 4.14, 4.27)."""
    A = np.zeros((6, 6))
    A[0:3, 3:6] = np.eye(3)
    A[3, 0], A[3, 4] = 3 * n**2, 2 * n
    A[4, 3] = -2 * n
    A[5, 2] = -(n**2)
    return A


def hcw_stm(t, n: float) -> np.ndarray:
    """Closed-form HCW state transition matrix Phi_h(t, 0) (Ginn, after Eq. 4.28).

    ``t`` scalar -> (6, 6); array of N times -> (N, 6, 6).
    """
    t = np.asarray(t, float)
    nt = n * t
    c, s = np.cos(nt), np.sin(nt)
    P = np.zeros(t.shape + (6, 6))
    P[..., 0, 0] = 4 - 3 * c
    P[..., 0, 3] = s / n
    P[..., 0, 4] = 2 * (1 - c) / n
    P[..., 1, 0] = 6 * (s - nt)
    P[..., 1, 1] = 1.0
    P[..., 1, 3] = -2 * (1 - c) / n
    P[..., 1, 4] = (4 * s - 3 * nt) / n
    P[..., 2, 2] = c
    P[..., 2, 5] = s / n
    P[..., 3, 0] = 3 * n * s
    P[..., 3, 3] = c
    P[..., 3, 4] = 2 * s
    P[..., 4, 0] = -6 * n * (1 - c)
    P[..., 4, 3] = -2 * s
    P[..., 4, 4] = 4 * c - 3
    P[..., 5, 2] = -n * s
    P[..., 5, 5] = c
    return P


def lvlh_identity(chief: Chief, x_lvlh) -> np.ndarray:
    return np.asarray(x_lvlh, float).copy()


def lvlh_rows(chief: Chief, s_grid, X) -> np.ndarray:
    return np.atleast_2d(X)[:, :6]


def chief_n(chief: Chief) -> float:
    """The HCW mean motion n (rad/s): the Keplerian mean motion of the chief's osculating a."""
    return chief.n


def chief_eps(chief: Chief) -> float:
    """eps = 3 mu / (2 r_c^4), r_c = a (Ginn Eq. 4.22)."""
    return 1.5 * chief.body.mu / chief.a**4


def _build(order: int) -> Model:
    s = ca.SX.sym("t")
    X = ca.SX.sym("x", 6)
    u = ca.SX.sym("u", 3)
    p = ca.SX.sym("p", 1 if order == 1 else 2)
    n = p[0]
    x, y, z, vx, vy, vz = (X[i] for i in range(6))
    ax = 2 * n * vy + 3 * n**2 * x + u[0]
    ay = -2 * n * vx + u[1]
    az = -(n**2) * z + u[2]
    if order == 2:
        eps = p[1]
        ax += eps * (y**2 + z**2 - 2 * x**2)
        ay += eps * 2 * x * y
        az += eps * 2 * x * z
    dx = ca.vertcat(vx, vy, vz, ax, ay, az)

    if order == 1:
        def params(chief: Chief) -> np.ndarray:
            return np.array([chief_n(chief)])

        def analytic(chief: Chief, x0, t) -> np.ndarray:
            return hcw_stm(np.asarray(t, float), chief_n(chief)) @ np.asarray(x0, float)

        return Model(
            name="hcw",
            title="Hill-Clohessy-Wiltshire (linear, circular chief)",
            independent="t",
            state_names=LVLH_NAMES,
            param_names=("n",),
            rhs=make_rhs("hcw", s, X, u, p, dx),
            params=params,
            initial_state=lvlh_identity,
            to_lvlh=lvlh_rows,
            analytic=analytic,
            equations="Ginn Eq. 4.14, STM after Eq. 4.28",
            assumptions="circular chief (n from the osculating a), no J2, linearised differential gravity",
        )

    def params2(chief: Chief) -> np.ndarray:
        return np.array([chief_n(chief), chief_eps(chief)])

    return Model(
        name="hcw2",
        title="second-order nonlinear HCW (quadratic differential gravity)",
        independent="t",
        state_names=LVLH_NAMES,
        param_names=("n", "eps"),
        rhs=make_rhs("hcw2", s, X, u, p, dx),
        params=params2,
        initial_state=lvlh_identity,
        to_lvlh=lvlh_rows,
        equations="Ginn Eq. 4.20, 4.22",
        assumptions="circular chief (r_c = a), no J2, differential gravity to second order",
    )


def build_hcw() -> Model:
    """The ``hcw`` model: linear HCW about a circular chief (Ginn Eq. 4.14), LVLH state, closed-form STM."""
    return _build(1)


def build_hcw2() -> Model:
    """The ``hcw2`` model: HCW with quadratic differential gravity (Ginn Eq. 4.20, 4.22), LVLH state."""
    return _build(2)
