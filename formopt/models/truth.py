"""``truth``: chief and deputy each in ECI, two-body + J2 (Ginn Eq. 3.20, 3.27-3.28; book Eq. 4.93).

State (12): [r_c (3), v_c (3), r_d (3), v_d (3)] in ECI, km and km/s. Parameters: [mu, Re, J2].
Control u: the deputy's thrust acceleration in the chief's LVLH frame (km/s^2), rotated to ECI
with the chief's instantaneous LVLH axes. The relative motion is read in the chief's LVLH frame
through :func:`formopt.frames.eci_to_lvlh_batch` with the frame rate named by ``rate``
("exact" by default: includes the J2 roll of the orbit plane; "ginn": Ginn Eq. 3.33).
Integrating chief and deputy in one call with one step sequence makes their integration errors
cancel in the relative state.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from ..elements import Chief
from ..frames import eci_to_lvlh_batch, lvlh_to_eci
from .base import Model, make_rhs

STATE = ("rc_x", "rc_y", "rc_z", "vc_x", "vc_y", "vc_z", "rd_x", "rd_y", "rd_z", "vd_x", "vd_y", "vd_z")
PARAMS = ("mu", "re", "j2")


def gravity_sx(r, mu, re, j2):
    """Two-body + J2 acceleration (Ginn Eq. 3.20 added to Eq. 3.5) as a CasADi expression."""
    r2 = ca.dot(r, r)
    rn = ca.sqrt(r2)
    z2 = 5 * r[2] ** 2 / r2
    k = -1.5 * mu * j2 * re**2 / rn**5
    aj2 = k * ca.vertcat(r[0] * (1 - z2), r[1] * (1 - z2), r[2] * (3 - z2))
    return -mu * r / rn**3 + aj2


def lvlh_axes_sx(rc, vc):
    """The chief's LVLH axes (columns x radial, y along-track, z orbit normal) in ECI, C^T, from its
    ECI position rc and velocity vc (CasADi expressions; Ginn Eq. 3.1, 3.3)."""
    xh = rc / ca.norm_2(rc)
    h = ca.cross(rc, vc)
    zh = h / ca.norm_2(h)
    yh = ca.cross(zh, xh)
    return ca.horzcat(xh, yh, zh)  # columns: LVLH axes in ECI (C^T)


def build(rate: str = "exact") -> Model:
    """The ``truth`` model: chief and deputy in ECI, two-body + J2 (state and parameters as in the
    module docstring); LVLH read with the frame rate ``rate`` (``exact`` or ``ginn``)."""
    s = ca.SX.sym("t")
    x = ca.SX.sym("x", 12)
    u = ca.SX.sym("u", 3)
    p = ca.SX.sym("p", 3)
    mu, re, j2 = p[0], p[1], p[2]
    rc, vc, rd, vd = x[0:3], x[3:6], x[6:9], x[9:12]
    CT = lvlh_axes_sx(rc, vc)
    dx = ca.vertcat(vc, gravity_sx(rc, mu, re, j2), vd, gravity_sx(rd, mu, re, j2) + CT @ u)

    def params(chief: Chief) -> np.ndarray:
        b = chief.body
        return np.array([b.mu, b.re, b.j2])

    def initial_state(chief: Chief, x_lvlh) -> np.ndarray:
        rd0, vd0 = lvlh_to_eci(chief.r, chief.v, x_lvlh, chief.body, rate)
        return np.concatenate([chief.r, chief.v, rd0, vd0])

    def to_lvlh(chief: Chief, s_grid, X) -> np.ndarray:
        X = np.atleast_2d(X)
        return eci_to_lvlh_batch(X[:, :6], X[:, 6:], chief.body, rate)

    def eci(chief: Chief, s_grid, X):
        X = np.atleast_2d(X)
        return X[:, :6], X[:, 6:]

    return Model(
        name="truth",
        title="ECI two-body + J2, chief and deputy (truth model)",
        independent="t",
        state_names=STATE,
        param_names=PARAMS,
        rhs=make_rhs("truth", s, x, u, p, dx),
        params=params,
        initial_state=initial_state,
        to_lvlh=to_lvlh,
        eci=eci,
        equations="Ginn Eq. 3.20, 3.27-3.33; book Eq. 4.93, 4.96-4.98",
        assumptions=f"full nonlinear two-body + J2 for both spacecraft, any chief orbit; LVLH rate '{rate}'",
        has_j2=True,
        keplerian=False,
        circular_chief=False,
        layout="eci_pair",
        chief_part=("rc_x", "rc_y", "rc_z", "vc_x", "vc_y", "vc_z"),
        chief_part_at=0,
        fast_propagation=True,
        extra={"rate": rate},
    )
