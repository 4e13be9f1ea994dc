"""D'Amico's quasi-nonsingular relative orbital elements (ROE) from chief and deputy elements.

Definition (D'Amico 2010, PhD thesis TU Delft, Eq. 2.2; D'Amico & Montenbruck 2006, JGCD 29(3),
Eq. 1-3), with u = M + argp the MEAN argument of latitude (lambda of :mod:`formopt.meanelements`)
and the chief's (subscript c) inclination:

    da  = (a_d - a_c) / a_c
    dl  = (u_d - u_c) + (raan_d - raan_c) cos i_c          (relative mean longitude)
    dex = e_d cos w_d - e_c cos w_c,   dey = e_d sin w_d - e_c sin w_c
    dix = i_d - i_c,                    diy = (raan_d - raan_c) sin i_c

Dimensionless, in the order ``ROE_NAMES`` (the same as :mod:`formopt.lowerbound`, whose linear
near-circular map lvlh_to_roe_matrix gives these numbers to first order in rho / a and e; checked
in tests/test_roe.py); ``a_c`` times them is the "km" form (:func:`roe_dict` gives both).
Either osculating (``mean=False``) or first-order J2 mean elements (``mean=True``,
:func:`formopt.meanelements.osc_to_mean`) of both spacecraft; the mean ROE are the ones whose
secular J2 motion is simple (D'Amico 2010 Eq. 2.24 / Koenig et al. 2017): dl drifts by
-3/2 n da plus J2 terms, de rotates with the perigee rate, diy drifts with the node rate
difference.
"""
from __future__ import annotations

import numpy as np

from .constants import Body
from .elements import Chief
from .frames import lvlh_to_eci
from .meanelements import lambda_from_theta, nonsingular_from_rv, osc_to_mean, wrap_pi

ROE_NAMES = ("da", "dlambda", "dex", "dey", "dix", "diy")


def roe_from_nonsingular(xc, xd) -> np.ndarray:
    """ROE (dimensionless, ROE_NAMES order) from chief and deputy (a, theta, i, q1, q2, raan)
    (both osculating or both mean): D'Amico 2010 Eq. 2.2."""
    ac, thc, ic, q1c, q2c, Oc = (float(v) for v in xc)
    ad, thd, idp, q1d, q2d, Od = (float(v) for v in xd)
    du = float(wrap_pi(lambda_from_theta(thd, q1d, q2d) - lambda_from_theta(thc, q1c, q2c)))
    dO = float(wrap_pi(Od - Oc))
    return np.array([(ad - ac) / ac, du + dO * np.cos(ic), q1d - q1c, q2d - q2c, idp - ic, dO * np.sin(ic)])


def pair_elements(chief: Chief, x_lvlh, mean: bool = True, rate: str = "exact") -> tuple[np.ndarray, np.ndarray]:
    """(chief, deputy) nonsingular elements, osculating or mean, of an LVLH state (km, km/s)
    about the chief at its epoch (formopt.frames.lvlh_to_eci with the frame rate ``rate``)."""
    b: Body = chief.body
    rd, vd = lvlh_to_eci(chief.r, chief.v, np.asarray(x_lvlh, float), b, rate)
    xc = nonsingular_from_rv(chief.r, chief.v, b.mu)
    xd = nonsingular_from_rv(rd, vd, b.mu)
    if mean:
        xc, xd = osc_to_mean(xc, b), osc_to_mean(xd, b)
    return xc, xd


def roe_from_lvlh(chief: Chief, x_lvlh, mean: bool = True, rate: str = "exact") -> np.ndarray:
    """ROE (dimensionless) of a deputy LVLH state about the chief: mean (default) or osculating."""
    return roe_from_nonsingular(*pair_elements(chief, x_lvlh, mean, rate))


def roe_dict(roe, a_km: float) -> dict:
    """The ROE as a plain dict: dimensionless values and the same times a_c in km (``*_km``)."""
    r = np.asarray(roe, float)
    out = {k: float(v) for k, v in zip(ROE_NAMES, r)}
    out.update({f"{k}_km": float(v * a_km) for k, v in zip(ROE_NAMES, r)})
    out["de_km"] = float(np.hypot(r[2], r[3]) * a_km)
    out["di_km"] = float(np.hypot(r[4], r[5]) * a_km)
    return out


__all__ = ["ROE_NAMES", "roe_from_nonsingular", "pair_elements", "roe_from_lvlh", "roe_dict"]
