"""Classical orbital elements <-> ECI state, anomalies and Kepler's equation, and the Chief.

All functions are pure and numeric (numpy); units km, km/s, rad. Elements are osculating
Keplerian elements (a, e, i, raan, argp, f) for 0 <= e < 1. References: Battin (1999) Sec. 4,
Sengupta et al. Eq. 17 (anomaly relations) and Eq. 37 (Kepler's equation).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .constants import Body, ConfigError

TWO_PI = 2.0 * np.pi


# --------------------------------------------------------------------------- anomalies
def kepler_E(M: float, e: float, tol: float = 1e-15, maxiter: int = 60) -> float:
    """Solve Kepler's equation M = E - e sin E for E (Sengupta Eq. 37), 0 <= e < 1.

    Works on M reduced to (-pi, pi] and adds the whole revolutions back, so E is continuous in M.
    Newton-Raphson from Danby's start E0 = M + 0.85 e sign(sin M), safeguarded by a bracket
    [-pi, pi] (bisection whenever a Newton step leaves it): converges for every M and e < 1.
    """
    if not 0.0 <= e < 1.0:
        raise ValueError(f"eccentricity must satisfy 0 <= e < 1, got {e}")
    k = np.round(M / TWO_PI)
    Mw = M - TWO_PI * k
    if e == 0.0:
        return float(M)
    lo, hi = -np.pi, np.pi
    E = Mw + 0.85 * e * np.sign(np.sin(Mw)) if Mw != 0.0 else 0.0
    for _ in range(maxiter):
        g = E - e * np.sin(E) - Mw
        if g > 0:
            hi = min(hi, E)
        else:
            lo = max(lo, E)
        dE = -g / (1.0 - e * np.cos(E))
        En = E + dE
        if not lo <= En <= hi:
            En = 0.5 * (lo + hi)
        if abs(En - E) < tol * max(1.0, abs(E)):
            E = En
            break
        E = En
    return float(E + TWO_PI * k)


def E_from_f(f: float, e: float) -> float:
    """Eccentric anomaly from true anomaly, continuous in f (whole revolutions carried over)."""
    k = np.round(f / TWO_PI)
    fw = f - TWO_PI * k
    E = 2.0 * np.arctan2(np.sqrt(1.0 - e) * np.sin(fw / 2.0), np.sqrt(1.0 + e) * np.cos(fw / 2.0))
    return float(E + TWO_PI * k)


def f_from_E(E: float, e: float) -> float:
    """True anomaly from eccentric anomaly, continuous in E."""
    k = np.round(E / TWO_PI)
    Ew = E - TWO_PI * k
    f = 2.0 * np.arctan2(np.sqrt(1.0 + e) * np.sin(Ew / 2.0), np.sqrt(1.0 - e) * np.cos(Ew / 2.0))
    return float(f + TWO_PI * k)


def M_from_E(E: float, e: float) -> float:
    """Mean anomaly M = E - e sin E (rad) from the eccentric anomaly E (rad) and eccentricity e
    (Kepler's equation, Sengupta Eq. 37); continuous in E."""
    return float(E - e * np.sin(E))


def f_from_M(M: float, e: float) -> float:
    """True anomaly from mean anomaly; continuous in M."""
    return f_from_E(kepler_E(M, e), e)


def M_from_f(f: float, e: float) -> float:
    """Mean anomaly from true anomaly; continuous in f."""
    return M_from_E(E_from_f(f, e), e)


def time_since_periapsis(f: float, e: float, n: float) -> float:
    """t - t_p for true anomaly f (continuous, Sengupta Eq. 37)."""
    return M_from_f(f, e) / n


# --------------------------------------------------------------------------- elements
@dataclass(frozen=True)
class Elements:
    """Osculating classical elements; angles in rad, a in km."""

    a: float
    e: float
    i: float
    raan: float
    argp: float
    f: float

    @property
    def p(self) -> float:
        """Semi-latus rectum p = a (1 - e^2) (km)."""
        return self.a * (1.0 - self.e**2)

    @property
    def u(self) -> float:
        """Argument of latitude theta = argp + f."""
        return self.argp + self.f


def rotation_eci_to_perifocal(i: float, raan: float, argp: float) -> np.ndarray:
    """3-1-3 DCM [ON] of Ginn Eq. 3.2 with theta replaced by argp (ECI -> perifocal)."""
    cO, sO, ci, si, cw, sw = np.cos(raan), np.sin(raan), np.cos(i), np.sin(i), np.cos(argp), np.sin(argp)
    return np.array(
        [
            [cO * cw - sO * sw * ci, sO * cw + cO * sw * ci, sw * si],
            [-cO * sw - sO * cw * ci, -sO * sw + cO * cw * ci, cw * si],
            [sO * si, -cO * si, ci],
        ]
    )


def coe_to_rv(el: Elements, mu: float) -> tuple[np.ndarray, np.ndarray]:
    """Elements -> ECI position (km) and velocity (km/s)."""
    if not 0.0 <= el.e < 1.0:
        raise ValueError(f"eccentricity must satisfy 0 <= e < 1, got {el.e}")
    p = el.p
    r = p / (1.0 + el.e * np.cos(el.f))
    r_pf = np.array([r * np.cos(el.f), r * np.sin(el.f), 0.0])
    v_pf = np.sqrt(mu / p) * np.array([-np.sin(el.f), el.e + np.cos(el.f), 0.0])
    Q = rotation_eci_to_perifocal(el.i, el.raan, el.argp).T
    return Q @ r_pf, Q @ v_pf


def rv_to_coe(r: np.ndarray, v: np.ndarray, mu: float) -> Elements:
    """ECI state -> osculating elements (elliptic). Singular angles are set by convention:
    e = 0 puts periapsis at the node (argp = 0, f = argument of latitude); i = 0 puts the node
    on the X axis (raan = 0)."""
    r = np.asarray(r, float)
    v = np.asarray(v, float)
    rn = np.linalg.norm(r)
    h = np.cross(r, v)
    hn = np.linalg.norm(h)
    energy = 0.5 * v @ v - mu / rn
    if energy >= 0.0:
        raise ValueError("state is not elliptic (specific energy >= 0)")
    a = -mu / (2.0 * energy)
    evec = np.cross(v, h) / mu - r / rn
    e = float(np.linalg.norm(evec))
    i = float(np.arccos(np.clip(h[2] / hn, -1.0, 1.0)))
    nvec = np.array([-h[1], h[0], 0.0])
    nn = np.linalg.norm(nvec)
    eps = 1e-11
    if nn > eps * hn:
        raan = float(np.arctan2(nvec[1], nvec[0]) % TWO_PI)
        nhat = nvec / nn
    else:
        raan = 0.0
        nhat = np.array([1.0, 0.0, 0.0])
    what = np.cross(h / hn, nhat)
    u = float(np.arctan2(r @ what, r @ nhat))  # argument of latitude
    if e > eps:
        argp = float(np.arctan2(evec @ what, evec @ nhat))
        f = float(np.arctan2(np.cross(evec, r) @ h / hn, evec @ r))
    else:
        e, argp, f = 0.0, 0.0, u
    return Elements(a=a, e=e, i=i, raan=raan % TWO_PI, argp=argp % TWO_PI, f=f % TWO_PI)


def orbital_energy(r: np.ndarray, v: np.ndarray, mu: float) -> float:
    """Keplerian specific energy v^2/2 - mu/r (book Eq. 4.34-4.35)."""
    return 0.5 * float(np.dot(v, v)) - mu / float(np.linalg.norm(r))


def semi_major_axis(r: np.ndarray, v: np.ndarray, mu: float) -> float:
    """Osculating (two-body) semi-major axis from vis-viva."""
    return -mu / (2.0 * orbital_energy(r, v, mu))


# --------------------------------------------------------------------------- chief
@dataclass(frozen=True)
class Chief:
    """The chief (reference) spacecraft at the problem's epoch.

    Holds the body and the osculating ECI state at epoch; every model derives its parameters
    from here (mean motion n = sqrt(mu/a^3) of the osculating a, reference radius r_c = a for
    circular-chief models, eccentricity and true anomaly for Tschauner-Hempel models).
    """

    body: Body
    r: np.ndarray
    v: np.ndarray

    @staticmethod
    def from_elements(body: Body, el: Elements) -> "Chief":
        """The chief of a body (:class:`formopt.constants.Body`) at osculating elements ``el``
        (km, rad) at the epoch."""
        r, v = coe_to_rv(el, body.mu)
        return Chief(body, r, v)

    @staticmethod
    def from_eci(body: Body, r, v) -> "Chief":
        """The chief of a body at the ECI state r [3] (km), v [3] (km/s) at the epoch (copied)."""
        return Chief(body, np.asarray(r, float).copy(), np.asarray(v, float).copy())

    @cached_property
    def elements(self) -> Elements:
        """Osculating classical elements at the epoch (km, rad; computed once)."""
        return rv_to_coe(self.r, self.v, self.body.mu)

    @property
    def a(self) -> float:
        """Osculating semi-major axis at the epoch (km)."""
        return self.elements.a

    @property
    def e(self) -> float:
        """Osculating eccentricity at the epoch."""
        return self.elements.e

    @property
    def n(self) -> float:
        """Keplerian mean motion of the osculating semi-major axis (rad/s)."""
        return float(np.sqrt(self.body.mu / self.a**3))

    @property
    def period(self) -> float:
        """Osculating Keplerian period at epoch (s). One 'orbit' of spans and per-orbit metrics is
        :func:`formopt.periods.orbit_period`: this period, except for a chief with e >= 0.01 in a
        J2 model, whose orbit is its anomalistic period (perigee to perigee in truth)."""
        return TWO_PI / self.n

    @property
    def r_norm(self) -> float:
        """Distance |r| from the body's centre at the epoch (km)."""
        return float(np.linalg.norm(self.r))

    @property
    def h(self) -> float:
        """Specific angular momentum |r x v| at the epoch (km^2/s)."""
        return float(np.linalg.norm(np.cross(self.r, self.v)))

    @property
    def energy(self) -> float:
        """Specific two-body orbital energy v^2/2 - mu/|r| at the epoch (km^2/s^2; no J2 term)."""
        return orbital_energy(self.r, self.v, self.body.mu)

    def validate(self, where: str = "chief") -> None:
        """Raise ConfigError for an orbit formopt cannot use (e >= 1, perigee below surface)."""
        if self.energy >= 0:
            raise ConfigError(f"{where}: orbit is not elliptic (e >= 1: speed at or above escape)")
        el = self.elements
        rp = el.a * (1.0 - el.e)
        if rp <= self.body.re:
            raise ConfigError(
                f"{where}: perigee radius {rp:.3f} km is below the body surface (re = {self.body.re} km)"
            )
