"""Schweighart-Sedwick J2-modified HCW (MHCW) models: relative (``ss``, ``ss2``) and about the
mean circular reference orbit (``ss_mean``, ``ss2_mean``, Ginn's forced form).

Ginn's Eq. 5.21 / 5.27 describe a point's motion in the LVLH frame of a *mean circular reference
orbit*: the J2 forcing (3/4) A_J2 sin^2 i cos 2theta, (1/2) A_J2 sin^2 i sin 2theta acts on every
point, the chief included (a chief started at the origin leaves it, by km: the forced response has
amplitude alpha_2 ~ 0.5-2 km in LEO). A deputy about a *real* J2-perturbed chief is the deputy's
forced motion minus the chief's own forced motion; Eq. 5.21 is linear, so the forcing cancels and
the relative motion obeys the homogeneous MHCW equations. That is ``ss``:

``ss`` (relative; Ginn Eq. 5.21 with the forcing cancelled by the chief's own forced motion):
    x'' - 2nc y' - (5c^2 - 2) n^2 x = u_x
    y'' + 2nc x'                    = u_y
    z'' + (3c^2 - 2) n^2 z          = u_z
``ss2`` (relative; Ginn Eq. 5.27 without its J2 forcing): ``ss`` plus the quadratic differential
    gravity eps [y^2 + z^2 - 2x^2, 2xy, 2xz], eps = 3 mu / (2 r_c^4) (Eq. 5.29 = Eq. 4.22).
    A deputy at the origin stays there in both.
``ss_mean`` (Ginn Eq. 5.21 as printed, with 5.13, 5.19, 5.22 corrected, see ERRATA): ``ss`` plus
    [(3/4) A_J2 sin^2 i cos 2theta(t), (1/2) A_J2 sin^2 i sin 2theta(t), 0] (the x forcing is
    Ginn's -3 n^2 J2 (Re^2/r_c)(1/2 - (3/2) sin^2 i sin^2 kt - (1 + 3 cos 2i)/8) rewritten exactly);
``ss2_mean`` (Ginn Eq. 5.27): ``ss_mean`` plus the quadratic terms of ``ss2``.

s = 3 J2 Re^2 (1 + 3 cos 2i) / (8 r_c^2) (Eq. 5.13), c = sqrt(1 + s) (Eq. 5.19),
k = n c + 3 sqrt(mu) J2 Re^2 cos^2 i / (2 r_c^(7/2)) (Eq. 5.22, corrected), A_J2 = -3 n^2 J2 Re^2 / r_c,
theta(t) = theta_0 + k t the chief's argument of latitude (theta_0 = 0 in the thesis).
Closed forms (:mod:`formopt.models.ss_solution`): ``ss`` = the homogeneous STM (App. C, corrected),
``ss_mean`` = STM + forced response (Eq. 5.23-5.25, corrected).

State (6): the deputy's LVLH state. Parameters: ss [n, s], ss2 [n, s, eps],
ss_mean [n, s, k, A_J2, sin^2 i, theta_0], ss2_mean (+ eps).
Assumptions: circular chief of radius r_c = a, J2 linearised and averaged over one orbit
(the frame rotates at the mean rate n c; orbit-normal precession neglected), linear (ss, ss_mean)
or quadratic (ss2, ss2_mean) differential gravity.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from ..elements import Chief
from .base import LVLH_NAMES, Model, make_rhs
from .hcw import lvlh_identity, lvlh_rows, chief_eps

SS_MODELS = ("ss", "ss2", "ss_mean", "ss2_mean")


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


def mhcw_accel(n, s, x, vx, vy, z):
    """Homogeneous MHCW acceleration (Ginn Eq. 5.21 without forcing; (5c^2 - 2) = 3 + 5s, (3c^2 - 2) = 1 + 3s)."""
    c = ca.sqrt(1 + s) if isinstance(s, (ca.SX, ca.MX)) else np.sqrt(1 + s)
    return (2 * n * c * vy + (5 * c**2 - 2) * n**2 * x, -2 * n * c * vx, -(3 * c**2 - 2) * n**2 * z)


def quadratic_gravity(eps, x, y, z):
    """Second-order differential gravity eps [y^2 + z^2 - 2x^2, 2xy, 2xz] (Ginn Eq. 4.20, 5.27)."""
    return (eps * (y**2 + z**2 - 2 * x**2), eps * 2 * x * y, eps * 2 * x * z)


def mean_orbit_j2_forcing(AJ2, sin2i, theta):
    """J2 forcing of Eq. 5.21 about the mean reference orbit: [(3/4) A_J2 sin^2 i cos 2theta, (1/2) A_J2 sin^2 i sin 2theta, 0]."""
    cos, sin = (ca.cos, ca.sin) if isinstance(theta, (ca.SX, ca.MX)) else (np.cos, np.sin)
    return (0.75 * AJ2 * sin2i * cos(2 * theta), 0.5 * AJ2 * sin2i * sin(2 * theta), 0.0)


_TITLES = {
    "ss": "Schweighart-Sedwick J2-modified HCW relative to the J2 chief (homogeneous MHCW)",
    "ss2": "Schweighart-Sedwick MHCW relative to the J2 chief, with quadratic differential gravity",
    "ss_mean": "Schweighart-Sedwick forced MHCW about the mean circular reference orbit (Ginn Eq. 5.21)",
    "ss2_mean": "perturbed forced MHCW about the mean circular reference orbit (Ginn Eq. 5.27)",
}
_EQUATIONS = {
    "ss": "Ginn Eq. 5.13, 5.19, 5.21 (forcing cancelled by the chief's own motion), App. C",
    "ss2": "Ginn Eq. 5.27 without the J2 forcing, 5.29",
    "ss_mean": "Ginn Eq. 5.13, 5.19, 5.21-5.25, App. C",
    "ss2_mean": "Ginn Eq. 5.27, 5.29",
}


def _build(name: str) -> Model:
    order = 2 if name.startswith("ss2") else 1
    mean = name.endswith("_mean")
    t = ca.SX.sym("t")
    X = ca.SX.sym("x", 6)
    u = ca.SX.sym("u", 3)
    names = ("n", "s") + (("k", "A_J2", "sin2_i", "theta0") if mean else ()) + (("eps",) if order == 2 else ())
    p = ca.SX.sym("p", len(names))
    P = {nm: p[i] for i, nm in enumerate(names)}
    x, y, z, vx, vy, vz = (X[i] for i in range(6))
    acc = list(mhcw_accel(P["n"], P["s"], x, vx, vy, z))
    if mean:
        f = mean_orbit_j2_forcing(P["A_J2"], P["sin2_i"], P["theta0"] + P["k"] * t)
        acc = [a + fi for a, fi in zip(acc, f)]
    if order == 2:
        acc = [a + q for a, q in zip(acc, quadratic_gravity(P["eps"], x, y, z))]
    dx = ca.vertcat(vx, vy, vz, acc[0] + u[0], acc[1] + u[1], acc[2] + u[2])

    def params(chief: Chief) -> np.ndarray:
        d = ss_parameters(chief)
        key = {"sin2_i": "sin2i"}
        return np.array([d[key.get(nm, nm)] for nm in names], float)

    def _analytic(chief: Chief, x0, tt) -> np.ndarray:
        from .ss_solution import ss_constants, ss_solution, ss_stm

        b = chief.body
        el = chief.elements
        consts = ss_constants(b.mu, b.re, b.j2, el.a, el.i)
        tt = np.asarray(tt, float)
        if mean:
            return ss_solution(tt, np.asarray(x0, float), consts, el.u)  # Eq. 5.23-5.25 (corrected)
        return ss_stm(tt, consts.n, consts.s) @ np.asarray(x0, float)  # App. C STM (corrected)

    analytic = _analytic if order == 1 else None

    frame = ("LVLH of the mean circular reference orbit (the J2 forcing also moves the chief)" if mean
             else "LVLH of the J2-perturbed chief (a deputy at the origin stays there)")
    return Model(
        name=name,
        title=_TITLES[name],
        independent="t",
        state_names=LVLH_NAMES,
        param_names=names,
        rhs=make_rhs(name, t, X, u, p, dx),
        params=params,
        initial_state=lvlh_identity,
        to_lvlh=lvlh_rows,
        analytic=analytic,
        equations=_EQUATIONS[name],
        assumptions="circular chief (r_c = a), J2 linearised and orbit-averaged, mean frame rate n c, "
        + ("linear differential gravity" if order == 1 else "quadratic differential gravity") + "; " + frame,
        has_j2=True,
        keplerian=False,
        relative_to_chief=not mean,
    )


def build(name: str) -> Model:
    """The Schweighart-Sedwick model ``name`` (one of SS_MODELS: ss, ss2, ss_mean, ss2_mean); KeyError otherwise."""
    if name not in SS_MODELS:
        raise KeyError(name)
    return _build(name)


def build_ss() -> Model:
    """The ``ss`` model: linear MHCW relative to the real J2 chief (Ginn Eq. 5.13, 5.19, 5.21 unforced)."""
    return _build("ss")


def build_ss2() -> Model:
    """The ``ss2`` model: ``ss`` with quadratic differential gravity (Ginn Eq. 5.27 without the J2 forcing)."""
    return _build("ss2")


def build_ss_mean() -> Model:
    """The ``ss_mean`` model: Ginn's forced Eq. 5.21, motion about the MEAN circular reference orbit."""
    return _build("ss_mean")


def build_ss2_mean() -> Model:
    """The ``ss2_mean`` model: Ginn's forced Eq. 5.27 about the mean circular reference orbit."""
    return _build("ss2_mean")
