"""Optimal single-impulse formation keeping by energy matching (book Eq. 4.39-4.56, 4.62-4.73).

Frame: the chief's LVLH (Euler-Hill) frame, x radial, y along-track, z orbit normal; deputy state
[x, y, z, x-dot, y-dot, z-dot] with rotating-frame velocities; chief given by r0, r0-dot,
theta0-dot (see :mod:`formopt.corrections.energy`). Exact two-body energetics, ideal impulse
(velocity jump, position unchanged). An impulse changes the rotating-frame velocity and the
inertial velocity by the same vector, so the returned LVLH vector is both.

Misprint (book Eq. 4.56): the minimum impulse is |v1 - sqrt(mu (2 a0 - r1) / (a0 r1))|; printed
without the absolute value it is negative whenever the deputy must speed up.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..elements import M_from_f, rv_to_coe
from .energy import deputy_inertial_velocity, deputy_radius


class Impulse(NamedTuple):
    """An impulse: LVLH vector (same units as the velocities given) and its magnitude."""

    dv: np.ndarray
    magnitude: float


class PeriapsisImpulse(NamedTuple):
    """GVE periapsis impulse (book Eq. 4.71): signed tangential dv_theta, magnitude, time to periapsis.

    ``dv_exact`` is the tangential impulse at periapsis that gives exactly a_target (vis-viva),
    for comparison with the first-order (GVE) value.
    """

    dv_theta: float
    magnitude: float
    time_to_periapsis: float
    dv_exact: float


def energy_matching_speed(r1: float, mu: float, a0: float) -> float:
    """Inertial speed sqrt(mu (2 a0 - r1) / (a0 r1)) a body at radius r1 needs for semi-major axis a0.

    Vis-viva; requires r1 <= 2 a0 (else no elliptic orbit with semi-major axis a0 passes through r1):
    raises ValueError naming the cause.
    """
    if r1 > 2.0 * a0:
        raise ValueError(
            f"energy matching infeasible: deputy radius r1 = {r1:.9g} exceeds 2 a0 = {2.0 * a0:.9g} "
            "(no orbit with the chief's semi-major axis passes through this point; book Eq. 4.52 needs r1 <= 2 a0)"
        )
    return float(np.sqrt(mu * (2.0 * a0 - r1) / (a0 * r1)))


def optimal_impulse(x_lvlh, r0: float, rdot0: float, thetadot0: float, mu: float, a0: float) -> Impulse:
    """Minimum-norm impulse that restores energy matching at the current instant (book Eq. 4.55-4.56).

    x_lvlh: deputy LVLH state [x, y, z, x-dot, y-dot, z-dot] just before the impulse (rotating-frame
    velocity); chief r0, r0-dot, theta0-dot, mu, a0. The impulse is parallel to the deputy's
    inertial velocity v (Eq. 4.41-4.43): dv = (-1 + v*/|v|) v with v* from
    :func:`energy_matching_speed`, magnitude |(|v| - v*)| (Eq. 4.56 with its absolute value).
    Raises ValueError if r1 > 2 a0.
    """
    v = deputy_inertial_velocity(x_lvlh, r0, rdot0, thetadot0)
    vn = float(np.linalg.norm(v))
    vstar = energy_matching_speed(deputy_radius(x_lvlh, r0), mu, a0)
    return Impulse(dv=(vstar / vn - 1.0) * v, magnitude=abs(vn - vstar))


def impulse_along(x_lvlh, direction, r0: float, rdot0: float, thetadot0: float, mu: float, a0: float) -> float | None:
    """Smallest signed magnitude m with |v + m u| = v* (energy matching) for a unit direction u.

    Returns None when no impulse along u restores energy matching. Frame and units as
    :func:`optimal_impulse`; used to compare the optimum with other feasible impulses.
    """
    u = np.asarray(direction, float)
    u = u / np.linalg.norm(u)
    v = deputy_inertial_velocity(x_lvlh, r0, rdot0, thetadot0)
    vstar = energy_matching_speed(deputy_radius(x_lvlh, r0), mu, a0)
    b = float(v @ u)
    disc = b**2 - (v @ v - vstar**2)
    if disc < 0.0:
        return None
    roots = (-b - np.sqrt(disc), -b + np.sqrt(disc))
    return float(min(roots, key=abs))


def gve_optimal_impulse(r_eci, v_eci, a_target: float, mu: float) -> PeriapsisImpulse:
    """Optimal semi-major-axis-matching impulse from Gauss' equation (book Eq. 4.62-4.73).

    r_eci, v_eci: deputy inertial position and velocity (km, km/s or normalized); a_target: the
    chief's semi-major axis. The optimum is tangential at the deputy's periapsis (Eq. 4.71):
    dv_theta = h1 (a_target - a1) / (2 a1^2 (1 + e1)), first order in a_target - a1.
    Also returns the time until the deputy's next periapsis (two-body) and the exact vis-viva
    tangential impulse there. Elliptic deputy, e1 > 0.
    """
    el = rv_to_coe(r_eci, v_eci, mu)
    a1, e1 = el.a, el.e
    h1 = np.sqrt(mu * a1 * (1.0 - e1**2))
    dv = h1 * (a_target - a1) / (2.0 * a1**2 * (1.0 + e1))
    n1 = np.sqrt(mu / a1**3)
    M = M_from_f(el.f, e1) % (2.0 * np.pi)
    tp = ((2.0 * np.pi - M) % (2.0 * np.pi)) / n1
    rp = a1 * (1.0 - e1)
    vp = np.sqrt(mu * (2.0 / rp - 1.0 / a1))
    dv_exact = np.sqrt(mu * (2.0 / rp - 1.0 / a_target)) - vp
    return PeriapsisImpulse(float(dv), float(abs(dv)), float(tp), float(dv_exact))
