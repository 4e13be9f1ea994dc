"""``nonlinear``: full differential gravity about an eccentric Keplerian chief (Ginn Eq. 3.14-3.15;
book Eq. 4.14-4.19).

State (10): [x, y, z, vx, vy, vz, r_c, rdot_c, theta_c, thetadot_c]: the deputy's LVLH state
(km, km/s, rotating-frame derivatives) and the chief's radius, radial rate, argument of latitude
and its rate. Parameters: [mu]. Control u: LVLH acceleration of the deputy (book Eq. 4.17-4.19).
Assumptions: spherical body (no J2), chief on a Keplerian orbit of any eccentricity, no
linearisation.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from ..elements import Chief, rotation_eci_to_perifocal
from .base import LVLH_NAMES, Model, make_rhs

STATE = LVLH_NAMES + ("r_c", "rdot_c", "theta_c", "thetadot_c")


def build() -> Model:
    """The ``nonlinear`` model (Ginn Eq. 3.14-3.15; book Eq. 4.14-4.19): the 10-element state and
    the [mu] parameter of the module docstring."""
    s = ca.SX.sym("t")
    X = ca.SX.sym("x", 10)
    u = ca.SX.sym("u", 3)
    p = ca.SX.sym("p", 1)
    mu = p[0]
    x, y, z, vx, vy, vz, r, rd, th, thd = (X[i] for i in range(10))
    R3 = ((r + x) ** 2 + y**2 + z**2) ** 1.5
    thdd = -2 * rd * thd / r
    ax = 2 * thd * vy + thdd * y + thd**2 * x - mu * (r + x) / R3 + mu / r**2 + u[0]
    ay = -2 * thd * vx - thdd * x + thd**2 * y - mu * y / R3 + u[1]
    az = -mu * z / R3 + u[2]
    rdd = r * thd**2 - mu / r**2
    dx = ca.vertcat(vx, vy, vz, ax, ay, az, rd, rdd, thd, thdd)

    def params(chief: Chief) -> np.ndarray:
        return np.array([chief.body.mu])

    def initial_state(chief: Chief, x_lvlh) -> np.ndarray:
        r = chief.r_norm
        el = chief.elements
        return np.concatenate([np.asarray(x_lvlh, float), [r, chief.r @ chief.v / r, el.u, chief.h / r**2]])

    def to_lvlh(chief: Chief, s_grid, Xs) -> np.ndarray:
        return np.atleast_2d(Xs)[:, :6]

    def eci(chief: Chief, s_grid, Xs):
        """Chief rebuilt in its fixed (Keplerian) orbit plane, deputy through the LVLH map."""
        Xs = np.atleast_2d(Xs)
        el = chief.elements
        Q = rotation_eci_to_perifocal(el.i, el.raan, 0.0).T  # node frame -> ECI
        r, rdot, th, thd = Xs[:, 6], Xs[:, 7], Xs[:, 8], Xs[:, 9]
        c, s = np.cos(th), np.sin(th)
        zero = np.zeros_like(r)
        rc = np.stack([r * c, r * s, zero], axis=1) @ Q.T
        vc = np.stack([rdot * c - r * thd * s, rdot * s + r * thd * c, zero], axis=1) @ Q.T
        # the node-frame basis (e_r, e_theta, e_h) is the LVLH frame of this Keplerian chief
        e_r = np.stack([c, s, zero], axis=1) @ Q.T
        e_t = np.stack([-s, c, zero], axis=1) @ Q.T
        e_h = np.tile(Q[:, 2], (len(r), 1))
        rho = Xs[:, 0:1] * e_r + Xs[:, 1:2] * e_t + Xs[:, 2:3] * e_h
        w = thd[:, None] * e_h
        vrel = Xs[:, 3:4] * e_r + Xs[:, 4:5] * e_t + Xs[:, 5:6] * e_h + np.cross(w, rho)
        return np.hstack([rc, vc]), np.hstack([rc + rho, vc + vrel])

    return Model(
        name="nonlinear",
        title="nonlinear relative motion, eccentric Keplerian chief",
        independent="t",
        state_names=STATE,
        param_names=("mu",),
        rhs=make_rhs("nonlinear", s, X, u, p, dx),
        params=params,
        initial_state=initial_state,
        to_lvlh=to_lvlh,
        eci=eci,
        equations="Ginn Eq. 3.14-3.15; book Eq. 4.14-4.19",
        assumptions="spherical body (no J2); chief Keplerian of any eccentricity; full nonlinear differential gravity",
        keplerian=True,
        circular_chief=False,
        layout="lvlh+chief_polar",
        chief_part=("r_c", "rdot_c", "theta_c", "thetadot_c"),
        chief_part_at=6,
    )
