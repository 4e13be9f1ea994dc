"""Yamanaka-Ankersen STM for formopt's TH state (formopt.models.ya_stm)."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from formopt.models.ya_stm import th_time_integral, ya_stm


def th_rhs(f, S, e):
    """Linear TH equations (Sengupta Eq. 14) for a 6 x k block of states."""
    S = S.reshape(6, -1)
    x, y, z, xp, yp, zp = S
    return np.vstack([xp, yp, zp, 2 * yp + 3 * x / (1 + e * np.cos(f)), -2 * xp, -z]).ravel()


def numeric_stm(f0, f, e):
    sol = solve_ivp(th_rhs, (f0, f), np.eye(6).ravel(), method="DOP853", rtol=1e-12, atol=1e-14, args=(e,))
    return sol.y[:, -1].reshape(6, 6)


@pytest.mark.parametrize("e", [0.0, 0.1, 0.5, 0.8])
@pytest.mark.parametrize("f0", [0.0, 1.0, -2.5, 3.0])
@pytest.mark.parametrize("span", [0.7, 2 * np.pi, 6 * np.pi, -4.0])
def test_matches_numerical_integration(e, f0, span):
    P = ya_stm(f0, f0 + span, e)
    Pn = numeric_stm(f0, f0 + span, e)
    assert np.linalg.norm(P - Pn) / np.linalg.norm(Pn) < 1e-9


def hcw_stm(t, n):
    """Dimensional HCW STM (x radial, y along-track, z normal)."""
    s, c = np.sin(n * t), np.cos(n * t)
    return np.array(
        [
            [4 - 3 * c, 0, 0, s / n, 2 * (1 - c) / n, 0],
            [6 * (s - n * t), 1, 0, -2 * (1 - c) / n, (4 * s - 3 * n * t) / n, 0],
            [0, 0, c, 0, 0, s / n],
            [3 * n * s, 0, 0, c, 2 * s, 0],
            [-6 * n * (1 - c), 0, 0, -2 * s, 4 * c - 3, 0],
            [0, 0, -n * s, 0, 0, c],
        ]
    )


@pytest.mark.parametrize("t", [100.0, 2500.0, 17000.0])
def test_e0_is_hcw(t):
    # TH with e = 0: f = n t, positions unscaled, velocities divided by n
    n = 1.1e-3
    D = np.diag([1, 1, 1, 1 / n, 1 / n, 1 / n])
    expected = D @ hcw_stm(t, n) @ np.linalg.inv(D)
    assert np.allclose(ya_stm(0.3, 0.3 + n * t, 0.0), expected, rtol=0, atol=1e-11 * np.abs(expected).max())


@pytest.mark.parametrize("e", [0.0, 0.3, 0.9])
def test_group_property_across_revolutions(e):
    f0, f1, f2 = -0.4, 5.0, 17.0
    assert np.allclose(ya_stm(f0, f0, e), np.eye(6), atol=1e-13)
    P02 = ya_stm(f0, f2, e)
    rel = lambda A, B: np.linalg.norm(A - B) / np.linalg.norm(B)  # noqa: E731
    assert rel(ya_stm(f1, f2, e) @ ya_stm(f0, f1, e), P02) < 1e-12
    # P02 has condition number ~1e9 at e = 0.9, so the round trip is good to ~1e-16 * 1e9
    assert rel(ya_stm(f2, f0, e) @ P02, np.eye(6)) < 1e-6


@pytest.mark.parametrize("k", [1, 3, 5])
def test_continuous_at_apoapsis_crossings(k):
    # H/J must not wrap at f = (2k+1) pi - the STM is continuous there
    e, d = 0.6, 1e-9
    fa = k * np.pi
    assert np.allclose(ya_stm(0.2, fa - d, e), ya_stm(0.2, fa + d, e), atol=1e-6)
    assert th_time_integral(0.0, fa + d, 0.6) > th_time_integral(0.0, fa - d, 0.6)


def test_time_integral_is_mean_motion_time():
    # J(f) - J(f0) = n-bar (t - t0): one revolution is 2 pi / (1 - e^2)^1.5
    for e in (0.0, 0.2, 0.7):
        assert th_time_integral(1.0, 1.0 + 2 * np.pi, e) == pytest.approx(2 * np.pi / (1 - e**2) ** 1.5, rel=1e-13)


def test_rejects_bad_eccentricity():
    with pytest.raises(ValueError, match="eccentricity"):
        ya_stm(0.0, 1.0, 1.0)
