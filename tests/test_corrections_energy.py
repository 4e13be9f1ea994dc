"""Energy matching (formopt.corrections.energy; book Eq. 4.30-4.37, Example 4.1, Eq. 4.79, Example 4.3)."""
import numpy as np
import pytest

from formopt.corrections.energy import (
    chief_polar_state,
    circular_chief,
    circular_energy_mismatch,
    deputy_inertial_velocity,
    energy_match_polynomial,
    energy_match_roots,
    energy_mismatch,
)
from formopt.elements import Elements, coe_to_rv, semi_major_axis
from formopt.frames import lvlh_to_eci

EX41 = [0.0, 0.0, 0.1, 0.02, 0.02, 0.0]  # x unknown; y, z, x', y', z' of Eq. 4.38
CH41 = chief_polar_state(1.0, 0.1, 0.0, 1.0)  # a0 = mu = 1, e0 = 0.1, f0 = 0


def normalized_a(x_lvlh, chief):
    """Osculating a of the deputy: chief at the LVLH origin with LVLH = inertial axes (instantaneous)."""
    r = np.array([chief.r0 + x_lvlh[0], x_lvlh[1], x_lvlh[2]])
    v = deputy_inertial_velocity(x_lvlh, chief.r0, chief.rdot0, chief.thetadot0)
    return semi_major_axis(r, v, chief.mu)


def test_example41_chief():
    assert CH41.r0 == pytest.approx(0.9) and CH41.rdot0 == 0.0
    assert round(CH41.thetadot0, 5) == 1.22838


def test_example41_polynomial_as_printed():
    c = energy_match_polynomial(EX41, "x", *CH41)
    printed = [2.2768, 12.4431, 31.3762, 45.46062, 39.5905, 19.5344, 0.2151]
    assert len(c) == 7
    for got, want in zip(c, printed):
        digits = len(str(want).split(".")[1])
        assert round(got, digits) == pytest.approx(want, abs=1.01 * 10**-digits)


def test_example41_roots():
    roots = energy_match_roots(EX41, "x", *CH41)
    assert len(roots) == 2
    assert round(roots[1], 5) == -0.01127 and round(roots[0], 4) == -1.8059
    assert roots[1] == pytest.approx(-0.011266493, abs=1e-9)
    for q in roots:
        x = np.array(EX41)
        x[0] = q
        assert energy_mismatch(x, *CH41) == pytest.approx(0.0, abs=1e-14)
        assert normalized_a(x, CH41) == pytest.approx(1.0, rel=1e-9)


def test_squaring_roots_are_dropped():
    # the squared polynomial has extra real roots only if |v|^2 + mu/a0 < 0 there, which cannot hold;
    # every returned root satisfies the unsquared Eq. 4.37, and no real polynomial root is lost
    c = energy_match_polynomial(EX41, "x", *CH41)
    real = [z.real for z in np.roots(c) if abs(z.imag) < 1e-9]
    assert len(real) == len(energy_match_roots(EX41, "x", *CH41))


def test_printed_eq434_kinetic_term_is_wrong():
    # ERRATA: printed E = (1/2) vx^2 + vy^2 + vz^2 - mu / sqrt((r0+x)^2 + vz^2 + z^2); at the true root the
    # right form gives a0 exactly and the printed one does not
    x = np.array(EX41)
    x[0] = energy_match_roots(EX41, "x", *CH41)[1]
    v = deputy_inertial_velocity(x, CH41.r0, CH41.rdot0, CH41.thetadot0)
    printed = 0.5 * v[0] ** 2 + v[1] ** 2 + v[2] ** 2 - 1.0 / np.sqrt((CH41.r0 + x[0]) ** 2 + v[2] ** 2 + x[2] ** 2)
    assert abs(printed + 0.5) > 0.1
    assert energy_mismatch(x, *CH41) == pytest.approx(0.0, abs=1e-14)


@pytest.mark.parametrize("comp,idx", [("y", 1), ("z", 2), ("vx", 3), ("vy", 4), ("vz", 5)])
def test_other_components(comp, idx):
    x = np.array(EX41)
    x[0] = energy_match_roots(EX41, "x", *CH41)[1]  # a matched state: its own value is a root
    roots = energy_match_roots(x, comp, *CH41)
    assert np.min(np.abs(roots - x[idx])) < 1e-9
    for q in roots:
        xx = x.copy()
        xx[idx] = q
        assert energy_mismatch(xx, *CH41) == pytest.approx(0.0, abs=1e-13)
    order = len(energy_match_polynomial(x, comp, *CH41)) - 1
    assert order == {"y": 6, "z": 2, "vx": 2, "vy": 2, "vz": 2}[comp]


def test_unknown_component_is_named():
    with pytest.raises(ValueError, match="solve_for"):
        energy_match_roots(EX41, "w", *CH41)


@pytest.mark.parametrize("f0", [0.0, 1.0, 2.5, 4.0])
def test_elliptic_chief_dimensional_against_eci(f0):
    # r0, r0-dot, theta0-dot of Eq. 4.5/4.22/4.33 at any anomaly: the root matches a in ECI (two-body)
    mu, a0, e0 = 398600.4418, 9000.0, 0.3
    ch = chief_polar_state(a0, e0, f0, mu)
    rc, vc = coe_to_rv(Elements(a0, e0, 0.7, 0.3, 1.1, f0), mu)
    assert np.linalg.norm(rc) == pytest.approx(ch.r0, rel=1e-14)
    x = np.array([0.0, 2.0, -1.5, 1e-3, -2e-3, 1.5e-3])
    for comp, idx in (("x", 0), ("vy", 4)):
        q = energy_match_roots(x, comp, *ch)
        q = q[np.argmin(np.abs(q))]  # the physical one near the chief
        xx = x.copy()
        xx[idx] = q
        rd, vd = lvlh_to_eci(rc, vc, xx)
        assert semi_major_axis(rd, vd, mu) == pytest.approx(a0, rel=1e-12)
        assert energy_mismatch(xx, *ch) == pytest.approx(0.0, abs=1e-12)


def test_example43_circular_chief():
    ch = circular_chief(1.0, 1.0)
    x = np.array([-0.005019, 0.01, 0.01, 0.01, 0.01, 0.0])
    # the printed ICs satisfy Eq. 4.79 only to ~5e-5
    assert circular_energy_mismatch(x, 1.0, 1.0) == pytest.approx(5.06e-5, abs=1e-7)
    roots = energy_match_roots(x, "x", *ch)
    near = roots[np.argmin(np.abs(roots))]
    assert round(near, 7) == -0.0050441
    # -0.005019 is what one gets leaving z out of the distance
    xz = x.copy()
    xz[2] = 0.0  # z enters Eq. 4.79 only through the distance
    rz = energy_match_roots(xz, "x", *ch)
    assert round(rz[np.argmin(np.abs(rz))], 6) == -0.005019
