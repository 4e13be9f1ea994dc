"""Energy matching (1:1 period commensurability) of a deputy with its chief: book Eq. 4.30-4.37, 4.79.

Frame: the chief's LVLH (Euler-Hill) frame, x radial, y along-track, z orbit normal; the deputy
state is [x, y, z, x-dot, y-dot, z-dot] with rotating-frame velocities. Chief: Keplerian, described
at the instant by its radius r0, radial rate r0-dot and angular rate theta0-dot (Eq. 4.22, 4.33).
Any consistent units (km, km/s, km^3/s^2; or the book's normalized a0 = mu = 1). Exact two-body
(no linearization): equal energies <=> equal semi-major axes <=> periodic relative motion.

Misprints (book Eq. 4.34 and 4.36): the kinetic term is (1/2)(vx^2 + vy^2 + vz^2) and the distance
is sqrt((r0 + x)^2 + y^2 + z^2); Eq. 4.37 is right. Checked by matching the osculating semi-major
axes from the ECI states (tests/test_corrections_energy.py).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.polynomial import polynomial as npoly

COMPONENTS = ("x", "y", "z", "vx", "vy", "vz")


class ChiefPolar(NamedTuple):
    """Chief at one instant: radius r0, radial rate rdot0, angular rate thetadot0, mu, a0."""

    r0: float
    rdot0: float
    thetadot0: float
    mu: float
    a0: float


def chief_polar_state(a0: float, e0: float, f0: float, mu: float) -> ChiefPolar:
    """Chief radius, radial rate and angular rate from its elements (book Eq. 4.5, 4.22, 4.33).

    r0 = a0 (1 - e0^2) / (1 + e0 cos f0), r0-dot = e0 sin f0 sqrt(mu / p0),
    theta0-dot = sqrt(mu p0) / r0^2. Units of a0 and mu (km, km^3/s^2 -> km/s, rad/s).
    """
    p0 = a0 * (1.0 - e0**2)
    r0 = p0 / (1.0 + e0 * np.cos(f0))
    return ChiefPolar(r0, e0 * np.sin(f0) * np.sqrt(mu / p0), np.sqrt(mu * p0) / r0**2, mu, a0)


def circular_chief(a0: float, mu: float) -> ChiefPolar:
    """Circular chief (book Sec. 4.5): r0 = a0, r0-dot = 0, theta0-dot = n0 = sqrt(mu / a0^3)."""
    return ChiefPolar(a0, 0.0, np.sqrt(mu / a0**3), mu, a0)


def deputy_inertial_velocity(x_lvlh, r0: float, rdot0: float, thetadot0: float) -> np.ndarray:
    """Deputy inertial velocity in LVLH components (book Eq. 4.31, 4.41-4.43).

    v = [x-dot - theta0-dot y + r0-dot, y-dot + theta0-dot (x + r0), z-dot]; x_lvlh is the deputy's
    LVLH state [x, y, z, x-dot, y-dot, z-dot] (rotating-frame velocity).
    """
    x = np.asarray(x_lvlh, float)
    return np.array([x[3] - thetadot0 * x[1] + rdot0, x[4] + thetadot0 * (x[0] + r0), x[5]])


def deputy_radius(x_lvlh, r0: float) -> float:
    """Deputy distance from the primary, sqrt((r0 + x)^2 + y^2 + z^2) (book Eq. 4.44)."""
    x = np.asarray(x_lvlh, float)
    return float(np.sqrt((r0 + x[0]) ** 2 + x[1] ** 2 + x[2] ** 2))


def energy_mismatch(x_lvlh, r0: float, rdot0: float, thetadot0: float, mu: float, a0: float) -> float:
    """E_deputy - E_chief (book Eq. 4.36, with its errata), specific energy.

    E_deputy = |v|^2 / 2 - mu / sqrt((r0 + x)^2 + y^2 + z^2) with v of Eq. 4.31;
    E_chief = -mu / (2 a0) (Eq. 4.35). Zero iff the deputy's semi-major axis equals a0.
    """
    v = deputy_inertial_velocity(x_lvlh, r0, rdot0, thetadot0)
    return float(0.5 * v @ v - mu / deputy_radius(x_lvlh, r0) + mu / (2.0 * a0))


def circular_energy_mismatch(x_lvlh, a0: float, mu: float) -> float:
    """E_deputy - E_chief for a circular chief (book Eq. 4.79 / 4.81-4.83; normalized: a0 = mu = 1)."""
    return energy_mismatch(x_lvlh, *circular_chief(a0, mu))


def _component_index(solve_for: str) -> int:
    if solve_for not in COMPONENTS:
        raise ValueError(f"solve_for: expected one of {COMPONENTS}, got {solve_for!r}")
    return COMPONENTS.index(solve_for)


def _affine_parts(x_lvlh, k: int, chief: ChiefPolar):
    """Velocity and position vectors as affine functions a + b q of component k (value q)."""
    x0 = np.array(x_lvlh, float)
    x0[k] = 0.0
    x1 = x0.copy()
    x1[k] = 1.0
    r0, rd, td = chief.r0, chief.rdot0, chief.thetadot0
    v0, v1 = (deputy_inertial_velocity(s, r0, rd, td) for s in (x0, x1))
    p0 = x0[:3] + np.array([r0, 0.0, 0.0])
    p1 = x1[:3] + np.array([r0, 0.0, 0.0])
    return (v0, v1 - v0), (p0, p1 - p0)


def _square_poly(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Coefficients (lowest first) of |a + b q|^2."""
    return np.array([a @ a, 2.0 * a @ b, b @ b])


def energy_match_polynomial(x_lvlh, solve_for: str, r0: float, rdot0: float, thetadot0: float, mu: float, a0: float) -> np.ndarray:
    """Polynomial whose roots contain the energy-matching values of one state component.

    Position component q (x, y or z): the squared form of Eq. 4.37,
    (|v(q)|^2 + mu / a0)^2 ((r0 + x)^2 + y^2 + z^2) - 4 mu^2 = 0 (sixth order for x and y, the
    book's Example 4.1 scaling). Velocity component: |v(q)|^2 - 2 mu / r1 + mu / a0 = 0 (quadratic).
    Returns numpy coefficients highest power first (np.roots order), trailing zero powers trimmed.
    """
    k = _component_index(solve_for)
    chief = ChiefPolar(r0, rdot0, thetadot0, mu, a0)
    (va, vb), (pa, pb) = _affine_parts(x_lvlh, k, chief)
    K = _square_poly(va, vb)
    if k >= 3:
        r1 = float(np.linalg.norm(pa))
        c = npoly.polyadd(K, [mu / a0 - 2.0 * mu / r1])
    else:
        A = K + np.array([mu / a0, 0.0, 0.0])
        c = npoly.polysub(npoly.polymul(npoly.polymul(A, A), _square_poly(pa, pb)), [4.0 * mu**2])
    c = npoly.polytrim(np.asarray(c, float), tol=0.0)
    return c[::-1]


def _mismatch_and_slope(q: float, x_lvlh, k: int, chief: ChiefPolar) -> tuple[float, float]:
    (va, vb), (pa, pb) = _affine_parts(x_lvlh, k, chief)
    v, p = va + vb * q, pa + pb * q
    R = np.linalg.norm(p)
    g = 0.5 * v @ v - chief.mu / R + chief.mu / (2.0 * chief.a0)
    dg = v @ vb + chief.mu * (p @ pb) / R**3
    return float(g), float(dg)


def energy_match_roots(
    x_lvlh, solve_for: str, r0: float, rdot0: float, thetadot0: float, mu: float, a0: float, rtol: float = 1e-12
) -> np.ndarray:
    """All real values of one LVLH state component that make E_deputy = E_chief (book Eq. 4.37).

    x_lvlh: deputy LVLH state [x, y, z, x-dot, y-dot, z-dot]; the entry named by ``solve_for``
    ('x', 'y', 'z', 'vx', 'vy', 'vz'; 'vx' is x-dot, the rotating-frame rate) is the unknown, the
    others are kept. Chief: r0, r0-dot, theta0-dot (elliptic or circular, see
    :func:`chief_polar_state`), mu, a0. Method: roots of :func:`energy_match_polynomial` (numpy),
    real ones polished by Newton on the unsquared Eq. 4.37 and kept only if they satisfy it to
    ``rtol`` * mu / a0 (squaring adds roots with |v|^2 + mu/a0 = -2 mu / r1, which are dropped).
    Returns the sorted roots (possibly empty).
    """
    k = _component_index(solve_for)
    chief = ChiefPolar(r0, rdot0, thetadot0, mu, a0)
    coeffs = energy_match_polynomial(x_lvlh, solve_for, *chief)
    scale_e = mu / a0
    out: list[float] = []
    for z in np.roots(coeffs):
        if abs(z.imag) > 1e-6 * max(1.0, abs(z.real)):
            continue
        q = float(z.real)
        for _ in range(50):
            g, dg = _mismatch_and_slope(q, x_lvlh, k, chief)
            if dg == 0.0:
                break
            step = g / dg
            q -= step
            if abs(step) <= 1e-15 * max(1.0, abs(q)):
                break
        g, _ = _mismatch_and_slope(q, x_lvlh, k, chief)
        if abs(g) <= rtol * scale_e and not any(abs(q - o) <= 1e-10 * max(1.0, abs(q)) for o in out):
            out.append(q)
    return np.array(sorted(out))
