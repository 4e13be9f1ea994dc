"""``th`` and ``th2``: Tschauner-Hempel equations in the chief's true anomaly.

State (6): the nondimensional TH state [x, y, z, x', y', z'] of Sengupta Eq. 10-11:
rho = varrho (1 + e cos f) / rho0, ' = d/df, f the chief's true anomaly (the independent
variable). ``th`` (Sengupta Eq. 14): x'' - 2y' - 3x / (1 + e cos f) = u_x, y'' + 2x' = u_y,
z'' + z = u_z. ``th2`` (Eq. 12 to O(eps), Eq. 15) adds
eps (3/2) (1 + e cos f)^-1 [y^2 + z^2 - 2x^2, 2xy, 2xz], eps = rho0 / (a (1 - e^2)) (Eq. 9).
A dimensional LVLH control acceleration u enters as u / (rho0 n-bar^2 (1 + e cos f)^3).
Parameters: th [e, u_scale], th2 [e, eps, u_scale], u_scale = 1 / (rho0 n-bar^2).

The scale rho0 (km) is a free choice; dimensional results do not depend on it (the map is
exact; eps scales with it). Default 1 km. Closed-form solution of ``th``: the Yamanaka-Ankersen
STM (:mod:`formopt.models.ya_stm`; Yamanaka & Ankersen, JGCD 25(1), 2002).
Assumptions: spherical body (no J2), Keplerian chief of any eccentricity 0 <= e < 1, linear
(th) or quadratic (th2) differential gravity.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from ..elements import Chief
from ..frames import lvlh_to_th, th_nbar, th_to_lvlh
from .base import Model, make_rhs

STATE = ("x_nd", "y_nd", "z_nd", "xp_nd", "yp_nd", "zp_nd")


def _build(order: int, rho0: float = 1.0) -> Model:
    f = ca.SX.sym("f")
    X = ca.SX.sym("x", 6)
    u = ca.SX.sym("u", 3)
    p = ca.SX.sym("p", 2 if order == 1 else 3)
    e = p[0]
    uscale = p[-1]
    kf = 1 + e * ca.cos(f)
    x, y, z, xp, yp, zp = (X[i] for i in range(6))
    ug = u * uscale / kf**3
    axx = 2 * yp + 3 * x / kf + ug[0]
    ayy = -2 * xp + ug[1]
    azz = -z + ug[2]
    if order == 2:
        eps = p[1]
        axx += eps * 1.5 / kf * (y**2 + z**2 - 2 * x**2)
        ayy += eps * 1.5 / kf * (2 * x * y)
        azz += eps * 1.5 / kf * (2 * x * z)
    dx = ca.vertcat(xp, yp, zp, axx, ayy, azz)

    def params(chief: Chief) -> np.ndarray:
        el = chief.elements
        nb = th_nbar(chief.n, el.e)
        us = 1.0 / (rho0 * nb**2)
        if order == 1:
            return np.array([el.e, us])
        return np.array([el.e, rho0 / (el.a * (1 - el.e**2)), us])

    def initial_state(chief: Chief, x_lvlh) -> np.ndarray:
        el = chief.elements
        return lvlh_to_th(x_lvlh, el.f, el.e, chief.n, rho0)

    def to_lvlh(chief: Chief, f_grid, Xs) -> np.ndarray:
        el = chief.elements
        Xs = np.atleast_2d(Xs)
        return th_to_lvlh(Xs, np.atleast_1d(f_grid), el.e, chief.n, rho0)

    analytic = None
    if order == 1:
        def analytic(chief: Chief, x0_lvlh, f_grid) -> np.ndarray:
            from .ya_stm import ya_stm

            el = chief.elements
            s0 = lvlh_to_th(x0_lvlh, el.f, el.e, chief.n, rho0)
            S = np.array([ya_stm(el.f, fk, el.e) @ s0 for fk in np.atleast_1d(f_grid)])
            return to_lvlh(chief, f_grid, S)

    return Model(
        name="th" if order == 1 else "th2",
        title="Tschauner-Hempel (true anomaly)" + ("" if order == 1 else " with quadratic differential gravity"),
        independent="f",
        state_names=STATE,
        param_names=("e", "u_scale") if order == 1 else ("e", "eps", "u_scale"),
        rhs=make_rhs("th" if order == 1 else "th2", f, X, u, p, dx),
        params=params,
        initial_state=initial_state,
        to_lvlh=to_lvlh,
        analytic=analytic,
        equations="Sengupta Eq. 9-12, 14" + ("" if order == 1 else ", 15"),
        assumptions="Keplerian chief of any eccentricity, no J2, "
        + ("linear" if order == 1 else "quadratic") + f" differential gravity; rho0 = {rho0:g} km",
        circular_chief=False,
        layout="th",
        extra={"rho0": rho0},
    )


def build_th(rho0: float = 1.0) -> Model:
    """The ``th`` model: linear Tschauner-Hempel in true anomaly (Sengupta Eq. 9-12, 14), states
    normalised by ``rho0`` (km)."""
    return _build(1, rho0)


def build_th2(rho0: float = 1.0) -> Model:
    """The ``th2`` model: Tschauner-Hempel with quadratic differential gravity (Sengupta Eq. 12, 15),
    states normalised by ``rho0`` (km)."""
    return _build(2, rho0)
