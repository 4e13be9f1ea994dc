"""Second-order correction of Sengupta, Sharma, Vadali (formopt.corrections.sengupta).

Every printed formula used is checked here against an independent route: the defining integrals
and ODEs (appendix), numerical integration of Eq. 15 (secular-free Delta), two-body ECI
integration (drift index Eq. 50, analytical solution, Fig. 7 semi-major axes).
"""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from formopt.corrections import sengupta as sg
from formopt.corrections.th import th_correct, th_parameters, th_periodic_state
from formopt.elements import Elements, M_from_f, coe_to_rv, f_from_M, semi_major_axis
from formopt.frames import eci_to_lvlh_batch, lvlh_to_eci, lvlh_to_th, th_to_lvlh

MU = 398600.4418
PARAMS = [(0.8, 0.3, 1.1, 0.4, -0.9), (1.3, -0.4, 0.2, 2.6, 1.2), (0.5, 0.1, 1.2, 0.0, 0.0)]
F_I, E_EX = np.radians(105.0), 0.3


def forcing(params, f, e):
    """x_p, y_p, z_p, rho and the right-hand sides of Sengupta Eq. 15."""
    xp, yp, zp = th_periodic_state(params, f, e)[:3]
    rho = 1 + e * np.cos(f)
    return xp, yp, zp, rho


def Q(params, f, e):
    """int x_p y_p / rho df, the zero-mean antiderivative (= q1' / 3)."""
    return sg.q1_prime(params, f, e) / 3


def d1(fun, f, h=1e-5):
    return (fun(f + h) - fun(f - h)) / (2 * h)


def d2(fun, f, h=1e-4):
    return (fun(f + h) - 2 * fun(f) + fun(f - h)) / h**2


# --------------------------------------------------------------------------- appendix
@pytest.mark.parametrize("p", PARAMS)
@pytest.mark.parametrize("e", [0.1, 0.45, 0.85])
def test_appendix_L_matches_its_definition(p, e):
    # Eq. 28: L' = (3/2)(y^2 + z^2 - 2 x^2) sin f - (3/e) (rho^2)' Q  (the x_p y_p rho terms cancel)
    L0, Lc, Ls = sg.L_coefficients(p, e)
    k = np.arange(1, 6)
    L = lambda f: L0 + np.sum(Lc * np.cos(k * f) + Ls * np.sin(k * f))  # noqa: E731
    for f in (0.3, 1.7, 4.0):
        xp, yp, zp, rho = forcing(p, f, e)
        rhs = 1.5 * (yp**2 + zp**2 - 2 * xp**2) * np.sin(f) + (3 / e) * 2 * rho * e * np.sin(f) * Q(p, f, e)
        assert d1(L, f) == pytest.approx(rhs, abs=1e-7)


@pytest.mark.parametrize("p", PARAMS)
@pytest.mark.parametrize("e", [0.0, 0.45, 0.85])
def test_q1_is_the_double_integral(p, e):
    for f in (0.3, 1.7, 4.0):
        xp, yp, _, rho = forcing(p, f, e)
        assert d2(lambda u: sg.q1(p, u, e), f) == pytest.approx(3 * xp * yp / rho, abs=1e-6)
        assert d1(lambda u: sg.q1(p, u, e), f) == pytest.approx(sg.q1_prime(p, f, e), abs=1e-8)


@pytest.mark.parametrize("p", PARAMS)
@pytest.mark.parametrize("e", [0.1, 0.45, 0.85])
def test_p1_and_b3_solve_the_x1_equation(p, e):
    # with the H(f) terms cancelled by b3, X = p1 - b3 cos f / rho solves
    # X'' + (4 - 3/rho) X = (3/2)(y^2 + z^2 - 2x^2)/rho + 6 Q   (Eq. 15 with y1' = -2 x1 + 3 Q)
    b3 = sg.b3(p, e)
    X = lambda f: sg.p1(p, f, e) - b3 * np.cos(f) / (1 + e * np.cos(f))  # noqa: E731
    for f in (0.3, 1.7, 4.0):
        xp, yp, zp, rho = forcing(p, f, e)
        lhs = d2(X, f) + (4 - 3 / rho) * X(f)
        assert lhs == pytest.approx(1.5 * (yp**2 + zp**2 - 2 * xp**2) / rho + 6 * Q(p, f, e), rel=1e-6, abs=1e-6)
        assert d1(lambda u: sg.p1(p, u, e), f) == pytest.approx(sg.p1_prime(p, f, e), abs=1e-8)


@pytest.mark.parametrize("p", PARAMS)
@pytest.mark.parametrize("e", [0.1, 0.45, 0.85])
def test_q2_derivative(p, e):
    b3 = sg.b3(p, e)
    for f in (0.3, 1.7, 4.0):
        expected = -2 * sg.p1(p, f, e) + 2 * b3 * np.cos(f) / (1 + e * np.cos(f))
        assert sg.q2_prime(p, f, e) == pytest.approx(expected, abs=1e-12)
        assert d1(lambda u: sg.q2(p, u, e), f) == pytest.approx(expected, abs=1e-7)


@pytest.mark.parametrize("p", PARAMS)
@pytest.mark.parametrize("e", [0.05, 0.3, 0.9])
def test_b3_eq29_equals_eq30_with_plus_Lc5(p, e):
    assert sg.b3_eq29(p, e) == pytest.approx(sg.b3(p, e), rel=1e-12)
    # the printed minus sign on the L_c5 term breaks the equality whenever L_c5 != 0
    _, Lc, _ = sg.L_coefficients(p, e)
    printed = sg.b3_eq29(p, e) - 2 / (3 * e**4) * (32 - 80 * e**2 + 50 * e**4 - 5 * e**6) * Lc[4] / e
    if abs(Lc[4]) > 1e-6:
        assert abs(printed - sg.b3(p, e)) > 1e-3


def secular_content(k, e, cut=1e-2):
    """Coefficient kappa_k with FP int_0^{2 pi} cos kf / phi^2 df = kappa_k (H(2 pi) - H(0)), phi = sin f (1 + e cos f).

    Hadamard finite part: the double poles at 0 and pi are removed with 1/(2(1 -+ cos f)), whose
    antiderivatives are periodic; the rest is smooth and even about both poles (no 1/f terms).
    This is the total secular content (H(f) and explicit f terms) of the appendix integrals.
    """
    from scipy.integrate import quad

    A0, Ap = 1 / (1 + e) ** 2, np.cos(k * np.pi) / (1 - e) ** 2
    reg = lambda f: (  # noqa: E731
        np.cos(k * f) / (np.sin(f) * (1 + e * np.cos(f))) ** 2 - A0 / (2 * (1 - np.cos(f))) - Ap / (2 * (1 + np.cos(f)))
    )
    inner = quad(reg, cut, np.pi - cut, epsabs=1e-11, epsrel=1e-11, limit=400)[0]
    # [0, cut] and [pi - cut, pi]: reg is even about each pole, reg = r0 + r2 u^2 + O(u^4)
    end = lambda r1, r2: cut * (r1 - 2 / 9 * (r2 - r1))  # noqa: E731
    total = 2 * (inner + end(reg(cut), reg(2 * cut)) + end(reg(np.pi - cut), reg(np.pi - 2 * cut)))
    return total / (-((1 - e**2) ** -2.5) * 3 * e * np.pi)


@pytest.mark.parametrize("e", [0.3, 0.6])
def test_eq29_coefficients_by_finite_part_integrals(e):
    # H(f) coefficients of int cos kf / phi^2 in Eq. 29; for k = 4, 5 the integrals also carry explicit
    # f terms (appendix), which cancel in L because L_c5 = (e/4) L_c4: only kappa_4 + (e/4) kappa_5 is
    # fixed, and it agrees with Eq. 29 only with the plus sign on the L_c5 term
    printed = [2 * e, -2 / 3 * (2 + e**2), 2 / (3 * e) * (2 + e**2), -2 * (2 - e**2), -2 / (3 * e**3) * (8 - 24 * e**2 + 13 * e**4)]
    c5 = 2 / (3 * e**4) * (32 - 80 * e**2 + 50 * e**4 - 5 * e**6)  # with the corrected + sign
    kap = [secular_content(k, e) for k in range(6)]
    assert np.allclose(kap[:4], printed[:4], atol=1e-6)
    assert kap[4] + e / 4 * kap[5] == pytest.approx(printed[4] + e / 4 * c5, abs=1e-6)
    assert abs(kap[4] + e / 4 * kap[5] - (printed[4] - e / 4 * c5)) > 1.0
    for p in PARAMS:
        _, Lc, _ = sg.L_coefficients(p, e)
        assert Lc[4] == pytest.approx(e / 4 * Lc[3], abs=1e-15)


def test_C3_E3_and_D3_F3_cancel():
    for p in PARAMS:
        c = sg.second_order_coefficients(p, 0.4)
        assert c["C"][2] == pytest.approx(-c["E"][2]) and c["D"][3] == pytest.approx(-c["F"][2])


# --------------------------------------------------------------------------- second-order solution
def residual_eq15(x1, y1, z1, p, f, e):
    xp, yp, zp, rho = forcing(p, f, e)
    r_a = d2(x1, f) - 2 * d1(y1, f) - 3 * x1(f) / rho - 1.5 * (yp**2 + zp**2 - 2 * xp**2) / rho
    r_b = d2(y1, f) + 2 * d1(x1, f) - 3 * xp * yp / rho
    r_c = d2(z1, f) + z1(f) - 3 * xp * zp / rho
    return np.array([r_a, r_b, r_c])


@pytest.mark.parametrize("p", PARAMS)
@pytest.mark.parametrize("e", [0.0, 0.4, 0.8])
def test_eq43_46_26_solve_eq15(p, e):
    comp = lambda i: (lambda f: sg.first_order_solution(p, f, e)[i])  # noqa: E731
    for f in (0.3, 1.7, 4.0):
        assert np.abs(residual_eq15(comp(0), comp(1), comp(2), p, f, e)).max() < 2e-6
        s1 = sg.first_order_solution(p, f, e)
        assert np.allclose(s1[3:], [d1(comp(i), f) for i in range(3)], atol=1e-8)


def test_eq46_first_line_needs_G3_sin3f():
    # Eq. 46 line 1 as printed (G3 cos 3f) does not solve Eq. 15; with G3 sin 3f it equals the closed form
    p, e = PARAMS[0], 0.4
    c = sg.second_order_coefficients(p, e)
    C, D, E, F, G = c["C"], c["D"], c["E"], c["F"], c["G"]
    b1, b2 = (C[0] + E[0]) / 2, -(D[1] + F[0]) / 2
    N1, N2, N3 = -C[0] / 2, -C[1], -1.5 * C[2]

    def line1(f, trig):
        return (
            e * b1 / 2 + (b1 + N1) * np.cos(f) + (b2 + G[0]) * np.sin(f) + (e * b1 / 2 + N2) * np.cos(2 * f)
            + (e * b2 / 2 + G[1]) * np.sin(2 * f) + N3 * np.cos(3 * f) + G[2] * trig(3 * f)
        )

    y1 = lambda f: sg.first_order_solution(p, f, e)[1]  # noqa: E731
    z1 = lambda f: sg.first_order_solution(p, f, e)[2]  # noqa: E731
    for f in (0.3, 1.7):
        assert line1(f, np.sin) == pytest.approx(sg.first_order_solution(p, f, e)[0], abs=1e-12)
        assert np.abs(residual_eq15(lambda u: line1(u, np.sin), y1, z1, p, f, e)).max() < 2e-6
        assert np.abs(residual_eq15(lambda u: line1(u, np.cos), y1, z1, p, f, e)).max() > 1e-2


# --------------------------------------------------------------------------- Delta (Eq. 34, 40)
def eq15_rhs(f, S, p, e):
    x, y, xd, yd = S
    xp, yp, zp, rho = forcing(p, f, e)
    return [xd, yd, 2 * yd + 3 * x / rho + 1.5 * (yp**2 + zp**2 - 2 * xp**2) / rho, -2 * xd + 3 * xp * yp / rho]


def numerical_delta(p, f_i, e):
    """y1'(f_i) that makes the solution of Eq. 15 from (0, 0, 0, y1') periodic (least squares)."""

    def one_rev(S0):
        sol = solve_ivp(eq15_rhs, (f_i, f_i + 2 * np.pi), S0, method="DOP853", rtol=1e-12, atol=1e-13, args=(p, e))
        return sol.y[:, -1] - np.asarray(S0)

    g = one_rev([0.0, 0.0, 0.0, 0.0])
    v = one_rev([0.0, 0.0, 0.0, 1.0]) - g
    D = -(v @ g) / (v @ v)
    return D, np.linalg.norm(g + D * v) / np.linalg.norm(g)


def example_params():
    s1, _ = th_correct(th_periodic_state((1.0, 0.0, 1.0, np.pi / 6, np.pi / 6), 0.0, 0.0), F_I, E_EX)
    return th_parameters(s1, F_I, E_EX)


def test_sengupta_example_delta():
    p = example_params()
    assert round(sg.delta(p, F_I, E_EX), 3) == -2.386  # the paper's y'_1
    assert round(sg.delta(p, F_I, E_EX, form="printed"), 3) == -2.058  # Eq. 34 as printed
    D, res = numerical_delta(p, F_I, E_EX)
    assert res < 1e-9  # the forced secular part lies along the drift direction: one y1' removes it
    assert D == pytest.approx(sg.delta(p, F_I, E_EX), abs=1e-9)


@pytest.mark.parametrize(
    "p,f_i,e", [(PARAMS[0], 2.2, 0.1), (PARAMS[1], -0.9, 0.55), (PARAMS[2], 4.0, 0.8), (PARAMS[0], 0.5, 0.02)]
)
def test_delta_zeroes_the_secular_drift_of_eq15(p, f_i, e):
    D, res = numerical_delta(p, f_i, e)
    assert res < 1e-8
    assert sg.delta(p, f_i, e) == pytest.approx(D, abs=1e-8 * max(1.0, abs(D)))
    assert abs(sg.delta(p, f_i, e, form="printed") - D) > 1e-3


@pytest.mark.parametrize("e", [0.0, 0.1, 0.5, 0.9])
@pytest.mark.parametrize("p", PARAMS)
def test_eq40_equals_eq34_at_apsides(p, e):
    assert sg.delta_apsis(p, e) == pytest.approx(sg.delta(p, 0.0, e), rel=1e-12, abs=1e-13)
    assert sg.delta_apsis(p, e, apoapsis=True) == pytest.approx(sg.delta(p, np.pi, e), rel=1e-12, abs=1e-13)
    # both forms of Eq. 34 agree there
    assert sg.delta(p, np.pi, e, form="printed") == pytest.approx(sg.delta(p, np.pi, e), rel=1e-12)
    D, _ = numerical_delta(p, 0.0, e)
    assert sg.delta_apsis(p, e) == pytest.approx(D, abs=1e-8 * max(1.0, abs(D)))


def test_e0_delta_is_regular_and_matches_energy():
    # e = 0 limit: Delta = q1'(f_i) - (2 rho1^2 + 2 rho2^2 + rho3^2)/2; e.g. a pure along-track offset
    # (rho2 only) needs y-dot = -n y0^2 / a, which is exactly the vis-viva energy match
    p = (0.0, 1.0, 0.0, 0.0, 0.0)
    assert sg.delta(p, 0.3, 0.0) == pytest.approx(-1.0)
    for q in PARAMS:
        S = 2 * q[0] ** 2 + 2 * q[1] ** 2 + q[2] ** 2
        assert sg.delta(q, 0.7, 0.0) == pytest.approx(sg.q1_prime(q, 0.7, 0.0) - S / 2, abs=1e-14)
        assert sg.delta(q, 0.7, 1e-9) == pytest.approx(sg.delta(q, 0.7, 0.0), abs=1e-7)


# --------------------------------------------------------------------------- dimensional checks
def chief_state(a, e, f):
    return coe_to_rv(Elements(a, e, np.radians(30.0), np.radians(20.0), np.radians(40.0), f), MU)


def a_difference(rc, vc, x_lvlh):
    rd, vd = lvlh_to_eci(rc, vc, x_lvlh)
    return semi_major_axis(rd, vd, MU) - semi_major_axis(rc, vc, MU)


@pytest.mark.parametrize("form,expected_power", [("corrected", 3.0), ("printed", 2.0)])
def test_semimajor_axis_matched_to_second_order_at_arbitrary_epoch(form, expected_power):
    # Delta a of the corrected ICs is O(eps^2 rho0) ~ rho0^3; an uncancelled O(eps) error gives rho0^2
    a, e = 9000.0, E_EX
    n = np.sqrt(MU / a**3)
    rc, vc = chief_state(a, e, F_I)
    s0 = th_periodic_state((1.0, 0.0, 1.0, np.pi / 6, np.pi / 6), 0.0, 0.0)
    da = []
    for rho0 in (2.0, 4.0):
        x = th_to_lvlh(s0, F_I, e, n, rho0)
        da.append(a_difference(rc, vc, sg.sengupta_correct_lvlh(x, F_I, e, a, MU, rho0, form=form)))
    assert np.log2(da[1] / da[0]) == pytest.approx(expected_power, abs=0.1)


@pytest.mark.parametrize("rho0", [1.0, 10.0, 37.0])
def test_lvlh_wrapper_independent_of_rho0(rho0):
    a, e, f_i = 8000.0, 0.35, 2.0
    x = np.array([1.0, -3.0, 2.0, 1e-3, 2e-3, -5e-4])
    ref = sg.sengupta_correct_lvlh(x, f_i, e, a, MU, 1.0)
    out = sg.sengupta_correct_lvlh(x, f_i, e, a, MU, rho0)
    assert np.allclose(out, ref, rtol=1e-12, atol=1e-16)
    assert np.allclose(out[[0, 1, 2, 5]], x[[0, 1, 2, 5]], rtol=1e-14, atol=0)
    lin = sg.th_correct_lvlh(x, f_i, e, a, MU, rho0)
    assert out[3] == pytest.approx(lin[3], rel=1e-13) and abs(out[4] - lin[4]) > 1e-7


def test_correct_is_eq35():
    p = example_params()
    s0 = th_periodic_state((1.0, 0.0, 1.0, np.pi / 6, np.pi / 6), 0.0, 0.0)
    eps = 1e-3
    s1, _ = th_correct(s0, F_I, E_EX)
    out = sg.sengupta_correct(s0, F_I, E_EX, eps)
    assert np.allclose(out - s1, [0, 0, 0, 0, eps * sg.delta(p, F_I, E_EX), 0], atol=1e-15)


def twobody_pair(t, X):
    r1, r2 = X[0:3], X[6:9]
    return np.concatenate([X[3:6], -MU * r1 / np.linalg.norm(r1) ** 3, X[9:12], -MU * r2 / np.linalg.norm(r2) ** 3])


def propagate_pair(rc, vc, x_lvlh, T, t_eval):
    rd, vd = lvlh_to_eci(rc, vc, x_lvlh)
    sol = solve_ivp(
        twobody_pair, (0.0, T), np.concatenate([rc, vc, rd, vd]), method="DOP853", rtol=1e-12, atol=1e-12, t_eval=t_eval
    )
    return sol.y


def true_anomaly(M, e):
    """Vectorised Kepler solve (Newton from E = pi, which converges for every M and e < 1), wrapped f."""
    M = np.mod(M, 2 * np.pi)
    E = np.full_like(M, np.pi)
    for _ in range(40):
        E -= (E - e * np.sin(E) - M) / (1 - e * np.cos(E))
    return 2 * np.arctan2(np.sqrt(1 + e) * np.sin(E / 2), np.sqrt(1 - e) * np.cos(E / 2))


def test_true_anomaly_helper():
    M = np.linspace(-3.0, 40.0, 301)
    for e in (0.05, 0.8):
        f = true_anomaly(M, e)
        ref = np.array([f_from_M(m, e) for m in M])
        assert np.allclose(np.cos(f), np.cos(ref), atol=1e-13) and np.allclose(np.sin(f), np.sin(ref), atol=1e-13)


def drift_index(e, params, n_orbits, corrected, rho0=10.0, rp=7100.0, per_orbit=2000):
    """Sengupta Eq. 50 at the final time, % of rho0: delta = sqrt((1/t) int (|rho| - |rho_p|)^2 dt).

    Chief at periapsis (f_i = 0), a = rp / (1 - e); two-body ECI integration of chief and deputy;
    rho = |relative position|, rho_p = |Eq. 21| made dimensional (varrho = rho0 rho / (1 + e cos f)).
    Time integral by the trapezoid rule on a uniform grid of per_orbit points per orbit.
    """
    a = rp / (1 - e)
    n = np.sqrt(MU / a**3)
    rc, vc = chief_state(a, e, 0.0)
    x = th_to_lvlh(th_periodic_state(params, 0.0, e), 0.0, e, n, rho0)
    if corrected:
        x = sg.sengupta_correct_lvlh(x, 0.0, e, a, MU, rho0)
    T = n_orbits * 2 * np.pi / n
    t = np.linspace(0.0, T, n_orbits * per_orbit + 1)
    Y = propagate_pair(rc, vc, x, T, t)
    rho = np.linalg.norm(Y[6:9] - Y[0:3], axis=0)
    f = true_anomaly(n * t, e)
    rho_p = rho0 * np.linalg.norm(th_periodic_state(params, f, e)[:3], axis=0) / (1 + e * np.cos(f))
    d2 = (rho - rho_p) ** 2
    integral = np.sum(0.5 * (d2[1:] + d2[:-1]) * np.diff(t))
    return 100.0 * np.sqrt(integral / T) / rho0


# measured (see notes/sengupta_book_corrections.md): uncorrected 66.53 / corrected 0.106 (e = 0.05),
# 9.70 / 0.102 (e = 0.2), 106.0 / 0.295 (e = 0.8). Paper: 80 / 0.2, 12 / 0.3, divergent / 2.
@pytest.mark.parametrize(
    "e,params,n_orbits,unc_range,corr_max",
    [
        (0.05, (1.0, 0.0, 0.5, 0.0, 0.0), 20, (50.0, 90.0), 0.2),
        (0.2, (0.5, 0.1, 1.2, 0.0, 0.0), 5, (7.0, 15.0), 0.2),
        (0.8, (0.5, 0.1, 1.2, 0.0, 0.0), 5, (80.0, 150.0), 0.5),
    ],
)
def test_drift_study(e, params, n_orbits, unc_range, corr_max):
    unc = drift_index(e, params, n_orbits, corrected=False)
    corr = drift_index(e, params, n_orbits, corrected=True)
    assert unc_range[0] < unc < unc_range[1]
    assert corr < corr_max
    assert corr < unc / 30.0


def test_fig7_semimajor_axis_difference():
    # chief a = 40000 km, rho0 = 10 km, f_i = 0: corrected ICs match a to sub-mm for e <= 0.9,
    # uncorrected (Eq. 21) ICs miss by metres to kilometres (165 m at e = 0.7)
    a, rho0, p = 40000.0, 10.0, (0.5, 0.1, 1.2, 0.0, 0.0)
    n = np.sqrt(MU / a**3)
    for e in (0.0, 0.3, 0.5, 0.7, 0.9):
        rc, vc = chief_state(a, e, 0.0)
        x = th_to_lvlh(th_periodic_state(p, 0.0, e), 0.0, e, n, rho0)
        unc = a_difference(rc, vc, x)
        corr = a_difference(rc, vc, sg.sengupta_correct_lvlh(x, 0.0, e, a, MU, rho0))
        assert abs(corr) < 1e-6  # km: below a millimetre
        assert abs(unc) > 5e-3 and abs(unc) > 1e3 * abs(corr)
        if e == 0.7:
            assert 0.1 < unc < 0.3  # hundreds of metres


def test_fig6_second_order_solution_accuracy():
    # e = 0.4, a = 12000 km, rho0 = 20 km, f_i = 30 deg; Eq. 21 + eps (Eq. 46, 43, 26) started from its
    # own state: paper reports < 100 m after 5 orbits; measured 2.1 m (first-order Eq. 21: 18.5 km)
    e, a, rho0, f_i = 0.4, 12000.0, 20.0, np.radians(30.0)
    p = (0.4782, 0.1729, 0.9165, -0.5236, -0.5136)
    n, eps = np.sqrt(MU / a**3), sg.eps_parameter(rho0, a, e)
    rc, vc = chief_state(a, e, f_i)
    x0 = th_to_lvlh(sg.sengupta_solution(p, f_i, e, eps), f_i, e, n, rho0)
    T = 5 * 2 * np.pi / n
    t = np.linspace(0.0, T, 2001)
    Y = propagate_pair(rc, vc, x0, T, t)
    rel = eci_to_lvlh_batch(Y[:6].T, Y[6:].T)
    M0 = M_from_f(f_i, e)
    f = np.array([f_from_M(M0 + n * tt, e) for tt in t])
    pred = np.array([th_to_lvlh(sg.sengupta_solution(p, ff, e, eps), ff, e, n, rho0) for ff in f])
    err = np.linalg.norm(rel[:, :3] - pred[:, :3], axis=1)
    assert err.max() < 0.005  # km
    # and the TH state of the propagated motion agrees at the end
    s_end = lvlh_to_th(rel[-1], f[-1], e, n, rho0)
    assert np.allclose(s_end[:3], sg.sengupta_solution(p, f[-1], e, eps)[:3], atol=5e-4)


def test_e0_correction_matches_exact_energy_root():
    # circular chief: the Sengupta y-dot correction equals the exact energy-matching y-dot to O(eps^2),
    # including along-track offsets (rho2): for x0 = 0, y0 = 10 km it is -n y0^2 / a
    from formopt.corrections.energy import circular_chief, energy_match_roots

    a = 7000.0
    n = np.sqrt(MU / a**3)
    ch = circular_chief(a, MU)
    for p in [(0.0, 1.0, 0.0, 0.0, 0.0), *PARAMS]:
        x = th_to_lvlh(th_periodic_state(p, 0.3, 0.0), 0.3, 0.0, n, 10.0)
        roots = energy_match_roots(x, "vy", *ch)
        exact = roots[np.argmin(np.abs(roots - x[4]))] - x[4]
        corr = sg.sengupta_correct_lvlh(x, 0.3, 0.0, a, MU, 10.0)[4] - x[4]
        assert corr == pytest.approx(exact, rel=3e-3)
    assert sg.sengupta_correct_lvlh(np.array([0, 10.0, 0, 0, 0, 0]), 0.0, 0.0, a, MU, 10.0)[4] == pytest.approx(
        -n * 100.0 / a, rel=1e-12
    )
