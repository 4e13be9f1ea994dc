"""``ss`` and ``ss2``: Schweighart-Sedwick J2-modified HCW (MHCW) and its perturbed form.

``ss`` (Ginn Eq. 5.21 with 5.13, 5.19, 5.22 corrected, see ERRATA):
    x'' - 2nc y' - (5c^2 - 2) n^2 x = (3/4) A_J2 sin^2 i cos 2 theta(t)
    y'' + 2nc x'                    = (1/2) A_J2 sin^2 i sin 2 theta(t)
    z'' + (3c^2 - 2) n^2 z          = 0
with s = 3 J2 Re^2 (1 + 3 cos 2i) / (8 r_c^2), c = sqrt(1 + s),
k = n c + 3 sqrt(mu) J2 Re^2 cos^2 i / (2 r_c^(7/2)), A_J2 = -3 n^2 J2 Re^2 / r_c and
theta(t) = theta_0 + k t the chief's argument of latitude (theta_0 = 0 in the thesis: the chief
starts at the node). The x forcing is Ginn's -3 n^2 J2 (Re^2/r_c)(1/2 - (3/2) sin^2 i sin^2 kt
- (1 + 3 cos 2i)/8) rewritten exactly. Closed-form solution: STM + forced response of
:mod:`formopt.models.ss_solution` (Ginn Eq. 5.23-5.25, App. C, corrected).
``ss2`` (Ginn Eq. 5.27): ``ss`` plus eps [y^2 + z^2 - 2x^2, 2xy, 2xz], eps = 3 mu / (2 r_c^4).

State (6): the deputy's LVLH state. Parameters: [n, s, k, A_J2, sin^2 i, theta_0] (+ eps).
Assumptions: circular chief of radius r_c = a, J2 linearised and averaged over one orbit
(the frame rotates at the mean rate n c; orbit-normal precession neglected), linear (ss) or
quadratic (ss2) differential gravity.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from ..elements import Chief
from .base import LVLH_NAMES, Model, make_rhs
from .hcw import _lvlh_identity, _lvlh_rows, chief_eps


def ss_parameters(chief: Chief) -> dict:
    """n, s, c, k, A_J2, sin^2 i, theta_0 and eps for a chief (r_c = a, i osculating at epoch)."""
    b = chief.body
    el = chief.elements
    rc = el.a
    n = np.sqrt(b.mu / rc**3)
    s = 3.0 * b.j2 * b.re**2 * (1.0 + 3.0 * np.cos(2 * el.i)) / (8.0 * rc**2)  # Eq. 5.13
    c = np.sqrt(1.0 + s)  # Eq. 5.19
    k = n * c + 3.0 * np.sqrt(b.mu) * b.j2 * b.re**2 * np.cos(el.i) ** 2 / (2.0 * rc**3.5)  # Eq. 5.22 (corrected)
    A_J2 = -3.0 * n**2 * b.j2 * b.re**2 / rc
    return dict(n=n, s=s, c=c, k=k, A_J2=A_J2, sin2i=np.sin(el.i) ** 2, theta0=el.u, eps=chief_eps(chief), r_c=rc, i=el.i)


def _build(order: int) -> Model:
    t = ca.SX.sym("t")
    X = ca.SX.sym("x", 6)
    u = ca.SX.sym("u", 3)
    p = ca.SX.sym("p", 6 if order == 1 else 7)
    n, s, k, AJ2, sin2i, th0 = (p[i] for i in range(6))
    c = ca.sqrt(1 + s)
    x, y, z, vx, vy, vz = (X[i] for i in range(6))
    th = th0 + k * t
    ax = 2 * n * c * vy + (5 * c**2 - 2) * n**2 * x + 0.75 * AJ2 * sin2i * ca.cos(2 * th) + u[0]
    ay = -2 * n * c * vx + 0.5 * AJ2 * sin2i * ca.sin(2 * th) + u[1]
    az = -(3 * c**2 - 2) * n**2 * z + u[2]
    if order == 2:
        eps = p[6]
        ax += eps * (y**2 + z**2 - 2 * x**2)
        ay += eps * 2 * x * y
        az += eps * 2 * x * z
    dx = ca.vertcat(vx, vy, vz, ax, ay, az)
    names = ("n", "s", "k", "A_J2", "sin2_i", "theta0") + (("eps",) if order == 2 else ())

    def params(chief: Chief) -> np.ndarray:
        d = ss_parameters(chief)
        vals = [d["n"], d["s"], d["k"], d["A_J2"], d["sin2i"], d["theta0"]]
        if order == 2:
            vals.append(d["eps"])
        return np.array(vals)

    analytic = None
    if order == 1:
        def analytic(chief: Chief, x0, tt) -> np.ndarray:
            from .ss_solution import ss_constants, ss_solution

            b = chief.body
            el = chief.elements
            consts = ss_constants(b.mu, b.re, b.j2, el.a, el.i)
            return ss_solution(np.asarray(tt, float), np.asarray(x0, float), consts, el.u)

    return Model(
        name="ss" if order == 1 else "ss2",
        title="Schweighart-Sedwick J2-modified HCW" + ("" if order == 1 else " with quadratic differential gravity"),
        independent="t",
        state_names=LVLH_NAMES,
        param_names=names,
        rhs=make_rhs("ss" if order == 1 else "ss2", t, X, u, p, dx),
        params=params,
        initial_state=_lvlh_identity,
        to_lvlh=_lvlh_rows,
        analytic=analytic,
        equations="Ginn Eq. 5.13, 5.19, 5.21-5.25, App. C" if order == 1 else "Ginn Eq. 5.27, 5.29",
        assumptions="circular chief (r_c = a), J2 linearised and orbit-averaged, mean frame rate n c, "
        + ("linear differential gravity" if order == 1 else "quadratic differential gravity"),
        has_j2=True,
    )


def build_ss() -> Model:
    return _build(1)


def build_ss2() -> Model:
    return _build(2)
