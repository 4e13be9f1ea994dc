"""TH periodicity at arbitrary epoch (formopt.corrections.th; Sengupta Eq. 16-22)."""
import numpy as np
import pytest

from formopt.corrections.th import (
    THParams,
    th_constants,
    th_correct,
    th_correct_lvlh,
    th_H,
    th_l_coefficients,
    th_L,
    th_parameters,
    th_periodic_state,
    th_periodicity_residual,
)
from formopt.frames import lvlh_to_th
from formopt.models.ya_stm import ya_stm

# Sengupta's example: HCW ICs (e = 0, rho1 = rho3 = 1, rho2 = 0, alpha = beta = 30 deg) used at f_i = 105 deg, e = 0.3
F_I, E_EX = np.radians(105.0), 0.3
S_EX = th_periodic_state((1.0, 0.0, 1.0, np.pi / 6, np.pi / 6), 0.0, 0.0)


def test_example_state_is_the_printed_one():
    assert np.allclose(S_EX, [0.5, 1.732, 0.5, 0.866, -1.0, 0.866], atol=5e-4)


@pytest.mark.parametrize("s0", [S_EX, np.array([0.5, 1.732, 0.5, 0.866, -1.0, 0.866])])
def test_sengupta_example_correction(s0):
    s1, d = th_correct(s0, F_I, E_EX)
    assert round(s1[3], 3) == 0.762 and round(s1[4], 3) == -1.331
    assert np.allclose(d, s1[3:5] - s0[3:5])
    assert abs(th_periodicity_residual(s1, F_I, E_EX)) < 1e-14
    assert np.array_equal(s1[[0, 1, 2, 5]], s0[[0, 1, 2, 5]])


def test_l_coefficients_closed_form_equals_L_entries():
    for e, f in [(0.3, 1.8), (0.7, -2.0), (0.05, 4.0)]:
        L = th_L(f, e)
        l1 = L[4, 1] * L[3, 0] - L[4, 0] * L[3, 1]
        l2 = L[0, 1] * L[4, 0] - L[0, 0] * L[4, 1]
        l3 = L[3, 1] * L[0, 0] - L[3, 0] * L[0, 1]
        assert np.allclose((l1, l2, l3), th_l_coefficients(f, e), rtol=1e-13)


@pytest.mark.parametrize("e", [0.05, 0.3, 0.8])
def test_det_L_is_e_and_periodicity_row(e):
    # ERRATA: det L-tilde = e, not 1 (text after Sengupta Eq. 33); L = L-tilde (+) the z block (det 1)
    for f in (0.0, 1.3, 2 * np.pi + 2.5):
        L = th_L(f, e)
        assert np.linalg.det(L) == pytest.approx(e, rel=1e-10)
        Lt = L[np.ix_([0, 1, 3, 4], [0, 1, 2, 3])]
        assert np.linalg.det(Lt) == pytest.approx(e, rel=1e-10)
        # c3 row of L^-1 is (l1, 0, 0, l2, l3, 0) / e: c3 = 0 <=> Eq. 18
        l1, l2, l3 = th_l_coefficients(f, e)
        assert np.allclose(np.linalg.inv(L)[2], np.array([l1, 0, 0, l2, l3, 0]) / e, atol=1e-10)


@pytest.mark.parametrize("e", [0.1, 0.5, 0.8])
def test_L_is_a_fundamental_matrix(e):
    # columns of Eq. 16 solve Eq. 14: L(f) L(f0)^-1 is the STM, also over several revolutions
    f0 = 0.7
    for f in (2.0, 0.7 + 2 * np.pi, 15.0):
        P = th_L(f, e) @ np.linalg.inv(th_L(f0, e))
        Y = ya_stm(f0, f, e)
        assert np.linalg.norm(P - Y) / np.linalg.norm(Y) < 1e-10


def test_H_is_the_integral_and_continuous():
    from scipy.integrate import quad

    e = 0.4
    for f in (1.0, 3.0, 7.0, -2.0):
        val, _ = quad(lambda u: np.cos(u) / (1 + e * np.cos(u)) ** 3, 0.0, f, epsabs=1e-13, limit=200)
        assert th_H(f, e) == pytest.approx(val, abs=1e-11)
    assert th_H(np.pi - 1e-12, e) == pytest.approx(th_H(np.pi + 1e-12, e), abs=1e-9)


def test_minimum_norm():
    # Eq. 20 is the smallest (dx', dy') that meets Eq. 18: every other feasible change is larger
    rng = np.random.default_rng(3)
    s1, d = th_correct(S_EX, F_I, E_EX)
    _, l2, l3 = th_l_coefficients(F_I, E_EX)
    for _ in range(200):
        t = rng.normal()
        other = d + t * np.array([-l3, l2])  # same constraint value
        assert np.linalg.norm(other) >= np.linalg.norm(d) - 1e-15


@pytest.mark.parametrize("e", [0.0, 0.2, 0.6, 0.9])
@pytest.mark.parametrize("f_i", [0.0, 1.1, np.pi, 4.0])
def test_corrected_state_is_periodic(e, f_i):
    s0 = np.array([0.3, -0.7, 0.4, 0.2, 0.5, -0.1])
    s1, _ = th_correct(s0, f_i, e)
    assert np.allclose(ya_stm(f_i, f_i + 2 * np.pi, e) @ s1, s1, atol=1e-9)
    assert np.allclose(ya_stm(f_i, f_i + 6 * np.pi, e) @ s1, s1, atol=1e-8)
    # the uncorrected one drifts
    assert np.linalg.norm(ya_stm(f_i, f_i + 2 * np.pi, e) @ s0 - s0) > 0.1


@pytest.mark.parametrize("e", [0.0, 0.25, 0.7])
@pytest.mark.parametrize("f_i", [0.0, 2.0, -1.0, 8.0])
def test_parameters_round_trip(e, f_i):
    p = THParams(0.8, -0.3, 1.2, 2.5, -1.0)
    s = th_periodic_state(p, f_i, e)
    assert abs(th_periodicity_residual(s, f_i, e)) < 1e-13
    assert np.allclose(th_parameters(s, f_i, e), p, atol=1e-12)
    assert abs(th_constants(s, f_i, e)[2]) < 1e-12


@pytest.mark.parametrize("e", [0.0, 0.4])
def test_periodic_state_derivative_and_dynamics(e):
    p = (0.8, -0.3, 1.2, 2.5, -1.0)
    h = 1e-6
    for f in (0.3, 2.0, 5.0):
        s = th_periodic_state(p, f, e)
        fd = (th_periodic_state(p, f + h, e) - th_periodic_state(p, f - h, e)) / (2 * h)
        assert np.allclose(s[3:], fd[:3], atol=1e-9)
        # Eq. 21 solves Eq. 14: propagating with the STM reproduces it
        assert np.allclose(ya_stm(f, f + 2.2, e) @ s, th_periodic_state(p, f + 2.2, e), atol=1e-11)


def test_e0_reduces_to_hcw():
    # l1 x + l2 x' + l3 y' = 2 x + y': the HCW condition y-dot = -2 n x
    assert th_l_coefficients(0.7, 0.0) == (2.0, 0.0, 1.0)
    L = th_L(0.7, 0.0)
    assert np.allclose(L[:, 2], -L[:, 0])  # the c3 column degenerates (det L = e = 0)
    # the other columns are the HCW periodic modes (rho1, alpha) / rho2 / (rho3, beta) in f = n t
    f = 0.7
    assert np.allclose(L[:, 0], [np.cos(f), -2 * np.sin(f), 0, -np.sin(f), -2 * np.cos(f), 0])
    assert np.allclose(L[:, 1], [np.sin(f), 2 * np.cos(f), 0, np.cos(f), -2 * np.sin(f), 0])
    assert np.allclose(L[:, 3], [0, 1, 0, 0, 0, 0])
    # Eq. 21 at e = 0 is the HCW bounded solution x = rho1 sin, y = 2 rho1 cos + rho2, z = rho3 sin
    p = (0.9, 0.2, 0.5, 0.3, 1.0)
    s = th_periodic_state(p, f, 0.0)
    assert np.allclose(s[:3], [0.9 * np.sin(f + 0.3), 1.8 * np.cos(f + 0.3) + 0.2, 0.5 * np.sin(f + 1.0)])
    # a drifting HCW state: c3 is the coefficient of the drift mode (x, y) = (2, -3 f)
    drift = np.array([2.0, -3 * f, 0.0, 0.0, -3.0, 0.0])
    assert th_constants(s + 0.1 * drift, f, 0.0)[2] == pytest.approx(0.1)


@pytest.mark.parametrize("rho0", [1.0, 10.0, 37.0])
def test_lvlh_wrapper_independent_of_rho0(rho0):
    mu, a, e, f_i = 398600.4418, 9000.0, 0.2, 1.9
    x = np.array([1.0, -3.0, 2.0, 1e-3, 2e-3, -5e-4])
    ref = th_correct_lvlh(x, f_i, e, a, mu, 1.0)
    out = th_correct_lvlh(x, f_i, e, a, mu, rho0)
    assert np.allclose(out, ref, rtol=1e-13, atol=1e-16)
    assert np.allclose(out[:3], x[:3], rtol=1e-14, atol=0)
    n = np.sqrt(mu / a**3)
    assert abs(th_periodicity_residual(lvlh_to_th(out, f_i, e, n, rho0), f_i, e)) < 1e-12
