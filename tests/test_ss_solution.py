"""Checks of formopt.models.ss_solution against Ginn (2006) Ch. 5 / App. C and the ERRATA.

Frame LVLH (mean reference orbit), units km, s, rad. Thesis chief: r_c = 8000 km, i = 35 deg.
"""
import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from formopt.models.ss_solution import (
    ss_bounded_ics, ss_constants, ss_drift_free_ics, ss_forced, ss_j2_periodic, ss_matrix, ss_secular_terms,
    ss_solution, ss_stm,
)

MU, RE, J2 = 398600.4418, 6378.137, 1.082626925638815e-3
RC, INC = 8000.0, np.radians(35.0)
X_D1 = np.array([5.0, 0.0, 10.0, 0.0, -8.8233665e-3, 0.0])
X_D2 = np.array([0.0, -10.0, 0.0, -4.4116833e-3, 0.0, -8.8233665e-3])


@pytest.fixture(scope="module")
def C():
    return ss_constants(MU, RE, J2, RC, INC)


def _rhs_521(C, theta0):
    A = ss_matrix(C.n, C.s)

    def f(t, x):
        th = theta0 + C.k * t
        return A @ x + np.array([0, 0, 0, C.Fx * np.cos(2 * th), C.Fy * np.sin(2 * th), 0.0])
    return f


def test_constants_and_k_correction(C):
    # Eq. 5.22 corrected: k - n c = (3/2) n J2 (Re/r_c)^2 cos^2 i (a rate); printed form is not.
    assert C.k - C.n * C.c == pytest.approx(1.5 * C.n * J2 * (RE / RC) ** 2 * np.cos(INC) ** 2, rel=1e-12)
    k_printed = C.n * C.c + 3 * np.sqrt(MU * J2 * RE**2) * np.cos(INC) ** 2 / (2 * RC**3.5)
    assert abs(k_printed - C.n * C.c) / (C.k - C.n * C.c) < 0.01  # printed J2 shift ~ 200x too small
    assert C.s == pytest.approx(5.2284e-4, rel=1e-4)
    assert C.A_J2 == pytest.approx(-3 * C.n**2 * J2 * RE**2 / RC, rel=1e-15)


def test_x_forcing_is_cos2kt_exactly():
    # Ginn 5.21: -3 n^2 J2 Re^2/r_c (1/2 - 3/2 sin^2 i sin^2 kt - (1 + 3 cos 2i)/8) == (3/4) A sin^2 i cos 2kt
    i, kt, A = sp.symbols("i kt A", real=True)
    printed = A * (sp.Rational(1, 2) - sp.Rational(3, 2) * sp.sin(i) ** 2 * sp.sin(kt) ** 2
                   - (1 + 3 * sp.cos(2 * i)) / 8)
    assert sp.simplify(sp.expand_trig(printed - sp.Rational(3, 4) * A * sp.sin(i) ** 2 * sp.cos(2 * kt))) == 0


@pytest.mark.parametrize("norbits", [0.013, 0.37, 1.0, 3.3, 5.0])
def test_stm_equals_expm(C, norbits):
    t = norbits * 2 * np.pi / C.n
    E = expm(ss_matrix(C.n, C.s) * t)
    P = ss_stm(t, C.n, C.s)
    # dimensionless form (velocities in units of n km) so every entry is compared at its own scale
    S = np.diag([1, 1, 1, C.n, C.n, C.n])
    Pd, Ed = np.linalg.solve(S, P @ S), np.linalg.solve(S, E @ S)
    assert np.abs(Pd - Ed).max() <= 1e-12 * np.abs(Ed).max()
    assert np.abs(P - E).max() <= 1e-12 * np.abs(E).max()


def test_stm_vectorised_and_group_property(C):
    ts = np.linspace(0, 20000, 7)
    P = ss_stm(ts, C.n, C.s)
    assert P.shape == (7, 6, 6)
    assert np.allclose(P[3], ss_stm(ts[3], C.n, C.s), rtol=0, atol=0)
    t1, t2 = 1234.5, 6543.2
    lhs = ss_stm(t1 + t2, C.n, C.s)
    assert np.abs(lhs - ss_stm(t1, C.n, C.s) @ ss_stm(t2, C.n, C.s)).max() < 1e-12 * np.abs(lhs).max()


def _hcw_stm_printed(n, t):
    """Phi_h exactly as printed after Ginn Eq. 4.28."""
    c, s_ = np.cos(n * t), np.sin(n * t)
    return np.array([
        [4 - 3 * c, 0, 0, s_ / n, 2 / n * (1 - c), 0],
        [6 * (s_ - n * t), 1, 0, -2 / n * (1 - c), (4 * s_ - 3 * n * t) / n, 0],
        [0, 0, c, 0, 0, s_ / n],
        [3 * n * s_, 0, 0, c, 2 * s_, 0],
        [-6 * n * (1 - c), 0, 0, -2 * s_, 4 * c - 3, 0],
        [0, 0, -n * s_, 0, 0, c],
    ])


@pytest.mark.parametrize("t", [10.0, 3000.0, 7121.0, 35000.0])
def test_stm_s0_is_hcw(C, t):
    P = ss_stm(t, C.n, 0.0)
    H = _hcw_stm_printed(C.n, t)
    assert np.abs(P - H).max() <= 1e-13 * np.abs(H).max()


def test_app_c_printed_misprints(C):
    """App. C: A(6,3) sign and Phi_2,5 as printed are wrong; ours match expm."""
    n, s, t = C.n, C.s, 5000.0
    A_printed = ss_matrix(n, s)
    A_printed[5, 2] = +(3 * C.c**2 - 2) / C.c**2 * (n * C.c) ** 2  # printed +beta^2 n0^2
    z_printed = expm(A_printed * 10 * 2 * np.pi / n)[2, 2]
    assert abs(z_printed) > 1e20  # exponential growth of z: not an oscillator
    w = n * np.sqrt(1 - s)
    with np.errstate(invalid="ignore"):
        phi25_printed = -((5 * s + 3) * np.sqrt(1 - s) * t - 4 * (s + 1) * np.sin(w * t)) / (n * np.power(s - 1, 1.5))
    assert np.isnan(phi25_printed)  # (s-1)^{3/2} of a negative number
    # even with (1-s)^{3/2}, the printed "sqrt(1-s) t" (no n) is wrong by orders of magnitude
    phi25_half = -((5 * s + 3) * np.sqrt(1 - s) * t - 4 * (s + 1) * np.sin(w * t)) / (n * (1 - s) ** 1.5)
    assert abs(phi25_half - expm(ss_matrix(n, s) * t)[1, 4]) > 100.0
    phi25_fixed = -((5 * s + 3) * w * t - 4 * (s + 1) * np.sin(w * t)) / (n * (1 - s) ** 1.5)
    assert phi25_fixed == pytest.approx(expm(ss_matrix(n, s) * t)[1, 4], rel=1e-12)
    assert ss_stm(t, n, s)[1, 4] == pytest.approx(phi25_fixed, rel=1e-13)


@pytest.mark.parametrize("x0", [X_D1, X_D2], ids=["deputy1", "deputy2"])
@pytest.mark.parametrize("theta0", [0.0, 0.7])
def test_solution_equals_numerical_integration(C, x0, theta0):
    T = 2 * np.pi / C.n
    ts = np.linspace(0, 5 * T, 401)
    sol = solve_ivp(_rhs_521(C, theta0), (0, 5 * T), x0, method="DOP853", rtol=1e-12, atol=1e-14, t_eval=ts)
    an = ss_solution(ts, x0, C, theta0)
    num = sol.y.T
    assert np.abs(an[:, :3] - num[:, :3]).max() <= 1e-9 * np.abs(num[:, :3]).max()
    assert np.abs(an[:, 3:] - num[:, 3:]).max() <= 1e-9 * np.abs(num[:, 3:]).max()
    # the forcing really matters at this level (it is not a trivially small term)
    hom = (ss_stm(ts, C.n, C.s) @ x0)
    assert np.abs(hom - num)[:, :3].max() > 1.0


def test_forced_zero_ics_and_scalar(C):
    assert np.allclose(ss_forced(0.0, C, 0.3), 0.0, atol=1e-15)
    f = ss_forced(np.array([0.0, 500.0]), C, 0.3)
    assert f.shape == (2, 6) and np.allclose(f[1], ss_forced(500.0, C, 0.3), rtol=0, atol=0)
    p = ss_j2_periodic(np.linspace(0, 1e4, 50), C, 0.3)
    # p is a particular solution: finite-difference check of Eq. 5.21 via the STM identity
    assert np.allclose(ss_solution(1e4, p[0], C, 0.3), ss_j2_periodic(1e4, C, 0.3), rtol=0, atol=1e-11)


# ---- printed vs corrected Eq. 5.23 / 5.24 ------------------------------------------------
def _ginn_523_524(C, x0v, corrected):
    t = sp.Symbol("t", real=True)
    n, s, k, A, S = (sp.Float(v, 30) for v in (C.n, C.s, C.k, C.A_J2, C.sin2i))
    x0, y0, _, xd0, yd0, _ = (sp.Float(v, 30) for v in x0v)
    c = sp.sqrt(1 + s)
    w = n * sp.sqrt(1 - s)
    D = 4 * k**2 - n**2 + n**2 * s
    P = A * (3 * k - 2 * n * c) * S / (4 * k * D)
    x = ((5 * s + 3) / (s - 1) * x0 + 2 * c / (n * (s - 1)) * yd0 + P) * sp.cos(w * t) - P * sp.cos(2 * k * t) \
        + xd0 / w * sp.sin(w * t) - 4 * (1 + s) / (s - 1) * x0 - 2 * c / (n * (s - 1)) * yd0
    ysin = 2 * (5 * s + 3) * c / (1 - s) ** sp.Rational(3, 2) * x0 + 4 * (1 + s) / (n * (1 - s) ** sp.Rational(3, 2)) * yd0 \
        + A * (2 * n * s - 3 * k * c + 2 * n) * S / (2 * k * sp.sqrt(1 - s) * D)
    ysec = 2 * n * (5 * s + 3) * c / (s - 1) * xd0 + (5 * s + 3) / (s - 1) * yd0 + A * S / (4 * k)
    if corrected:
        x += c * A * S / (2 * k * n * (1 - s)) * (1 - sp.cos(w * t))
        ysin += (1 + s) * A * S / (k * n * (1 - s) ** sp.Rational(3, 2))
        ysec = (5 * s + 3) / (s - 1) * (yd0 + 2 * n * c * x0 + A * S / (4 * k))
    y = ysin * sp.sin(w * t) - A * (5 * n**2 * s + 4 * k**2 + 3 * n**2 - 6 * n * k * c) * S / (8 * k**2 * D) * sp.sin(2 * k * t) \
        - 2 * c / (n * (s - 1)) * xd0 * sp.cos(w * t) + ysec * t + 2 * c / (n * (s - 1)) * xd0 + y0
    res_x = sp.diff(x, t, 2) - 2 * n * c * sp.diff(y, t) - (5 * c**2 - 2) * n**2 * x - sp.Rational(3, 4) * A * S * sp.cos(2 * k * t)
    res_y = sp.diff(y, t, 2) + 2 * n * c * sp.diff(x, t) - A * S / 2 * sp.sin(2 * k * t)
    f = sp.lambdify(t, [x, y, sp.diff(x, t), sp.diff(y, t), res_x, res_y], "numpy")
    return lambda tt: np.array([np.broadcast_to(v, np.shape(tt)) for v in f(tt)], dtype=float)


@pytest.mark.parametrize("x0", [X_D1, X_D2], ids=["deputy1", "deputy2"])
def test_printed_523_524_fail_and_corrected_match(C, x0):
    T = 2 * np.pi / C.n
    ts = np.linspace(0, 5 * T, 301)
    scale = abs(C.Fx)
    printed = _ginn_523_524(C, x0, corrected=False)(ts)
    fixed = _ginn_523_524(C, x0, corrected=True)(ts)
    # printed: ODE residual of the order of the forcing itself, and ydot(0) wrong
    assert np.abs(printed[4]).max() > 0.2 * scale or np.abs(printed[5]).max() > 0.2 * scale
    assert abs(printed[3][0] - x0[4]) > 1e-5  # km/s; the corrected form gives 1e-15
    # corrected: satisfies the ODE, the ICs, and equals ss_solution
    assert np.abs(fixed[4]).max() < 1e-9 * scale and np.abs(fixed[5]).max() < 1e-9 * scale
    assert fixed[2][0] == pytest.approx(x0[3], abs=1e-15) and fixed[3][0] == pytest.approx(x0[4], abs=1e-15)
    an = ss_solution(ts, x0, C, 0.0)
    assert np.abs(an[:, 0] - fixed[0]).max() < 1e-10 * 10
    assert np.abs(an[:, 1] - fixed[1]).max() < 1e-10 * 10
    # and the printed solution is off by kilometres after 5 orbits
    assert np.abs(an[:, 1] - printed[1]).max() > 1.0


@pytest.mark.parametrize("theta0", [0.0, 0.7])
def test_bounded_ics_zero_secular_terms(C, theta0):
    T = 2 * np.pi / C.n
    for x0 in (X_D1, X_D2):
        xb = ss_bounded_ics(x0, C, theta0)  # default: no mean-orbit J2 term
        assert np.array_equal(xb[[0, 1, 2, 5]], x0[[0, 1, 2, 5]])
        hom = ss_secular_terms(xb, C, theta0, include_forcing=False)
        assert abs(hom.drift_rate) < 1e-18 and abs(hom.x_off) < 1e-14 and abs(hom.y_off) < 1e-14
        full = ss_secular_terms(xb, C, theta0, include_forcing=True)
        xj = ss_bounded_ics(x0, C, theta0, include_j2_term=True)
        fj = ss_secular_terms(xj, C, theta0, include_forcing=True)
        assert abs(fj.drift_rate) < 1e-17 and abs(fj.x_off) < 1e-13 and abs(fj.y_off) < 1e-13
        # without the J2 term, Eq. 5.21 drifts ~25.6 km/orbit (theta0 = 0): ERRATA's 25.7 km
        if theta0 == 0.0:
            assert full.drift_rate * T == pytest.approx(25.616, abs=0.01)
            # Example 5 J2 term, corrected form 3 n^2 J2 Re^2 (1 - cos 2i)/(8 k r_c)
            term = 3 * C.n**2 * J2 * RE**2 * (1 - np.cos(2 * INC)) / (8 * C.k * RC)
            assert xj[4] - xb[4] == pytest.approx(term, rel=1e-12)
            # printed term (n, not n^2) leaves a drift of km per orbit in Eq. 5.21
            xp = xb.copy()
            xp[4] += 3 * C.n * J2 * RE**2 * (1 - np.cos(2 * INC)) / (8 * C.k * RC)
            assert abs(ss_secular_terms(xp, C, 0.0).drift_rate * T) > 20.0
        # identity: bounded-with-J2 = periodic J2 part + homogeneous bounded through the rest
        p0 = ss_j2_periodic(0.0, C, theta0)
        shifted = x0.copy()
        shifted[:2] -= p0[:2]
        assert np.allclose(xj, ss_bounded_ics(shifted, C, theta0) + p0, rtol=0, atol=1e-15)


@pytest.mark.parametrize("theta0", [0.0, 0.7])
def test_secular_terms_match_solution(C, theta0):
    """drift_rate, x_off, y_off are the t-coefficient and constants of ss_solution."""
    T = 2 * np.pi / C.n
    x0 = X_D1 + np.array([0.3, -0.2, 0, 1e-4, 2e-4, 0])
    sec = ss_secular_terms(x0, C, theta0)
    ts = np.linspace(0, 400 * T, 40001)  # long window: the incommensurate terms average out
    sol = ss_solution(ts, x0, C, theta0)
    resid_y = sol[:, 1] - sec.drift_rate * ts - sec.y_off
    resid_x = sol[:, 0] - sec.x_off
    amp = 12.0
    assert abs(np.polyfit(ts / T, resid_y, 1)[0]) < 1e-3 * amp  # no residual trend (km/orbit)
    assert abs(resid_y.mean()) < 2e-2 * amp and abs(resid_x.mean()) < 1e-2 * amp
    # versus a wrong offset by 0.5 km the mean check would fail
    assert abs(resid_x.mean() + 0.5) > 0.4


def test_drift_free_ics_of_the_relative_model(C):
    """ss correction: only ydot changes (ydot = -2 n c x); the homogeneous solution (model ss)
    has no secular term, and keeps the along-track offset y0 - 2nc xdot0 / w^2."""
    T = 2 * np.pi / C.n
    x0 = np.array([0.8, 1.0, -1.5, 2e-4, 0.0, 5e-4])
    xb = ss_drift_free_ics(x0, C)
    assert np.array_equal(np.delete(xb, 4), np.delete(x0, 4))
    assert xb[4] == pytest.approx(-2 * C.n * np.sqrt(1 + C.s) * x0[0], rel=1e-15)
    sec = ss_secular_terms(xb, C, include_forcing=False)
    assert sec.drift_rate == 0.0 and sec.x_off == 0.0
    assert sec.y_off == pytest.approx(x0[1] - 2 * C.n * C.c * x0[3] / C.w_xy**2, rel=1e-14)
    from formopt.metrics import along_track_drift

    ts = np.linspace(0, 20 * T, 4001)
    y = (ss_stm(ts, C.n, C.s) @ xb)[:, 1]
    assert abs(along_track_drift(ts, y, T)["mean_y"]) < 1e-5  # km/orbit (mean of y per orbit)
    y_hcw = (ss_stm(ts, C.n, C.s) @ np.r_[x0[:4], -2 * C.n * x0[0], x0[5]])[:, 1]  # HCW bound drifts in MHCW
    assert abs(along_track_drift(ts, y_hcw, T)["mean_y"]) > 1e-3
