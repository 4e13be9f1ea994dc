"""Optimal single-impulse formation keeping (formopt.corrections.impulse; book Eq. 4.39-4.73, Example 4.2)."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from formopt.corrections.energy import (
    chief_polar_state,
    deputy_inertial_velocity,
    deputy_radius,
    energy_match_roots,
    energy_mismatch,
)
from formopt.corrections.impulse import (
    energy_matching_speed,
    gve_optimal_impulse,
    impulse_along,
    optimal_impulse,
)
from formopt.elements import rv_to_coe

CH = chief_polar_state(1.0, 0.1, 0.0, 1.0)  # Example 4.1 chief, a0 = mu = 1
NOMINAL = [0.0, 0.0, 0.1, 0.02, 0.02, 0.0]  # Eq. 4.38, x from Example 4.1
ERRORS = np.array([0.001, 0.001, 0.01, 0.0, 0.0, 0.0])  # Eq. 4.57


def relative_rhs(t, S, mu=1.0):
    """Book Eq. 4.14-4.16 with the chief's r0, theta0 equations (2.5, 2.6); normalized time derivatives."""
    x, y, z, xd, yd, zd, r, rd, th, thd = S
    thdd = -2 * rd * thd / r
    R3 = ((r + x) ** 2 + y**2 + z**2) ** 1.5
    return [
        xd, yd, zd,
        2 * thd * yd + thdd * y + thd**2 * x - mu * (r + x) / R3 + mu / r**2,
        -2 * thd * xd - thdd * x + thd**2 * y - mu * y / R3,
        -mu * z / R3,
        rd, r * thd**2 - mu / r**2, thd, thdd,
    ]  # fmt: skip


def propagate(x0, T):
    S0 = [*x0, CH.r0, CH.rdot0, 0.0, CH.thetadot0]
    sol = solve_ivp(relative_rhs, (0.0, T), S0, method="DOP853", rtol=1e-13, atol=1e-15, dense_output=True)
    return sol


def example42_state(x_root):
    x0 = np.array(NOMINAL)
    x0[0] = x_root
    S = propagate(x0 + ERRORS, 2 * np.pi).y[:, -1]  # "t_i = 1": one chief period = 2 pi
    return S


@pytest.fixture(scope="module")
def ex42():
    root = energy_match_roots(NOMINAL, "x", *CH)[-1]  # -0.011266493..., unrounded
    return example42_state(root)


def test_example42_state(ex42):
    S = ex42
    # Eq. 4.58 to the printed digits (x is printed truncated: -0.01537479 -> -0.015374)
    printed = ["-0.015374", "-0.084596", "0.109547", "0.00994", "0.021792", "0.011765"]
    for got, want in zip(S[:6], printed):
        ulp = 10.0 ** -len(want.split(".")[1])
        assert abs(got - float(want)) < ulp
    assert S[6] == pytest.approx(0.9, abs=1e-12) and S[9] == pytest.approx(1.22838, abs=1e-5)
    v = deputy_inertial_velocity(S[:6], S[6], S[7], S[9])
    assert v == pytest.approx([0.11386, 1.10845, 0.01177], abs=1e-5)  # Eq. 4.59
    assert deputy_radius(S[:6], S[6]) == pytest.approx(0.89538, abs=1e-5)


def test_example42_impulse(ex42):
    S = ex42
    imp = optimal_impulse(S[:6], S[6], S[7], S[9], 1.0, 1.0)
    assert imp.dv == pytest.approx([-0.00037144, -0.00361606, -0.00003838], abs=1e-8)  # Eq. 4.60
    assert round(imp.magnitude, 7) == 0.0036353  # Eq. 4.61
    assert np.linalg.norm(imp.dv) == pytest.approx(imp.magnitude, rel=1e-12)
    after = S[:6].copy()
    after[3:] += imp.dv
    assert energy_mismatch(after, S[6], S[7], S[9], 1.0, 1.0) == pytest.approx(0.0, abs=1e-14)
    # before: E1 = -0.496 (printed), the impulse lowers it by 0.004
    x0 = np.array(NOMINAL)
    x0[0] = energy_match_roots(NOMINAL, "x", *CH)[-1]
    assert round(energy_mismatch(x0 + ERRORS, *CH) - 0.5, 3) == -0.496


def test_example42_with_rounded_root():
    # ERRATA: the printed figures need the unrounded root; -0.01127 gives 0.0036271
    S = example42_state(-0.01127)
    assert round(optimal_impulse(S[:6], S[6], S[7], S[9], 1.0, 1.0).magnitude, 7) == 0.0036271


def test_motion_is_periodic_after_the_impulse(ex42):
    S = ex42
    imp = optimal_impulse(S[:6], S[6], S[7], S[9], 1.0, 1.0)
    x = S[:6].copy()
    x[3:] += imp.dv
    # the chief is at periapsis again at t = 2 pi: restart there and fly one more period
    one = propagate(x, 2 * np.pi).y[:6, -1]
    assert np.allclose(one, x, atol=1e-10)
    S_free = propagate(S[:6], 2 * np.pi).y[:6, -1]
    assert np.linalg.norm(S_free[:3] - S[:3]) > 0.05  # without it the deputy keeps drifting


def test_optimum_beats_1000_random_feasible_impulses(ex42):
    S = ex42
    args = (S[6], S[7], S[9], 1.0, 1.0)
    best = optimal_impulse(S[:6], *args).magnitude
    rng = np.random.default_rng(42)
    n_feasible = 0
    for u in rng.normal(size=(1000, 3)):
        m = impulse_along(S[:6], u, *args)
        if m is None:
            continue
        n_feasible += 1
        x = S[:6].copy()
        x[3:] += m * u / np.linalg.norm(u)
        assert energy_mismatch(x, *args) == pytest.approx(0.0, abs=1e-12)
        assert abs(m) >= best * (1 - 1e-12)
    assert n_feasible > 900


def test_eq456_magnitude_is_absolute():
    # a deputy that must speed up: v1 < v*, printed Eq. 4.56 would be negative
    x = np.array(NOMINAL)
    x[0] = energy_match_roots(NOMINAL, "x", *CH)[-1]
    x[4] -= 0.01
    v = deputy_inertial_velocity(x, CH.r0, CH.rdot0, CH.thetadot0)
    vstar = energy_matching_speed(deputy_radius(x, CH.r0), 1.0, 1.0)
    assert np.linalg.norm(v) - vstar < 0
    imp = optimal_impulse(x, *CH)
    assert imp.magnitude == pytest.approx(vstar - np.linalg.norm(v)) and imp.magnitude > 0
    x[3:] += imp.dv
    assert energy_mismatch(x, *CH) == pytest.approx(0.0, abs=1e-14)


def test_infeasible_radius_raises():
    x = np.array([1.2, 0.0, 0.0, 0.0, 0.0, 0.0])  # r1 = 2.1 > 2 a0
    with pytest.raises(ValueError, match="r1 .* exceeds 2 a0"):
        optimal_impulse(x, *CH)


def eci_of(S):
    """Normalized deputy ECI state: chief in its orbit plane at angle theta0 (periapsis on the X axis)."""
    th = S[8]
    C = np.array([[np.cos(th), -np.sin(th), 0.0], [np.sin(th), np.cos(th), 0.0], [0.0, 0.0, 1.0]])
    r = C @ np.array([S[6] + S[0], S[1], S[2]])
    v = C @ deputy_inertial_velocity(S[:6], S[6], S[7], S[9])
    return r, v


def test_gve_periapsis_impulse_is_cheaper(ex42):
    r, v = eci_of(ex42)
    g = gve_optimal_impulse(r, v, 1.0, 1.0)
    now = optimal_impulse(ex42[:6], ex42[6], ex42[7], ex42[9], 1.0, 1.0).magnitude
    assert g.magnitude < now and abs(g.dv_exact) < now
    assert g.dv_theta < 0  # the deputy's a is too large: brake
    # first-order GVE value vs exact vis-viva at periapsis: agree to O(da^2)
    assert g.dv_theta == pytest.approx(g.dv_exact, rel=2e-2)
    # coast to periapsis and apply the exact impulse: a becomes a0
    el = rv_to_coe(r, v, 1.0)
    assert 0 < g.time_to_periapsis < 2 * np.pi * el.a**1.5
    sol = solve_ivp(
        lambda t, X: [*X[3:], *(-X[:3] / np.linalg.norm(X[:3]) ** 3)],
        (0.0, g.time_to_periapsis), np.concatenate([r, v]), method="DOP853", rtol=1e-13, atol=1e-15,
    )  # fmt: skip
    rp, vp = sol.y[:3, -1], sol.y[3:, -1]
    assert abs(rp @ vp) < 1e-9  # at an apsis
    assert np.linalg.norm(rp) == pytest.approx(el.a * (1 - el.e), rel=1e-10)  # the periapsis
    vp2 = vp * (1 + g.dv_exact / np.linalg.norm(vp))
    assert rv_to_coe(rp, vp2, 1.0).a == pytest.approx(1.0, rel=1e-10)
