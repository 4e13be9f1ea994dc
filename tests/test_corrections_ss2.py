"""Second-order correction of bounded MHCW ICs (Ginn Sec. 5.2, Example 6, App. D; ERRATA).

Frame LVLH of the mean reference orbit; km, s, rad. Thesis chief r_c = 8000 km, i = 35 deg, JGM-2.
Drift measure: least-squares slope of the 5 per-orbit means of y (exact quadrature), m/orbit.
"""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from formopt.corrections.ss2 import (
    _particular_coeffs, ss2_alpha2_beta2, ss2_correction, ss2_drift_rate, ss2_eps, ss2_particular,
    ss2_offset_acceleration, ss2_perturbation, ss2_solution, ss2_ydot_p0, ss2_ydot_p0_example6,
)
from formopt.corrections.vaddi import vaddi_perturbation, vaddi_ydot_p0
from formopt.models.ss_solution import ss_bounded_ics, ss_constants, ss_drift_free_ics, ss_j2_periodic, ss_matrix

MU, RE, J2 = 398600.4418, 6378.137, 1.082626925638815e-3
RC, INC = 8000.0, np.radians(35.0)
C = ss_constants(MU, RE, J2, RC, INC)
N, T, EPS = C.n, 2 * np.pi / C.n, ss2_eps(MU, RC)
# Table 4.1 positions; HCW cross-track velocity (Example 5 keeps it)
POS = {"deputy1": np.array([5.0, 0.0, 10.0, 0.0, 0.0, 0.0]),
       "deputy2": np.array([0.0, -10.0, 0.0, 0.0, 0.0, -10.0 * N])}
OTHER = np.array([1.3, 2.0, -3.0, 0.0, 0.0, 4e-3])


def _rhs_527(theta0, j2_forcing=True, eps=EPS):
    """Ginn Eq. 5.27 (forcing as in 5.21 with theta = theta0 + k t), + quadrature of y."""
    g, a, wz2 = 2 * N * C.c, 3 + 5 * C.s, (1 + 3 * C.s) * N * N
    on = 1.0 if j2_forcing else 0.0

    def f(t, u):
        x, y, z, xd, yd, zd, _ = u
        th = theta0 + C.k * t
        return [xd, yd, zd,
                g * yd + a * N * N * x + on * C.Fx * np.cos(2 * th) + eps * (y * y + z * z - 2 * x * x),
                -g * xd + on * C.Fy * np.sin(2 * th) + 2 * eps * x * y,
                -wz2 * z + 2 * eps * x * z, y]
    return f


def _drift(f, x0, norb=5):
    ts = np.arange(norb + 1) * T
    sol = solve_ivp(f, (0, norb * T), np.r_[x0, 0.0], method="DOP853", rtol=1e-12, atol=1e-12, t_eval=ts)
    return 1e3 * np.polyfit(np.arange(norb), np.diff(sol.y[6]) / T, 1)[0]


def test_alpha2_beta2_are_the_2k_amplitudes_of_corrected_523_524():
    a2, b2 = ss2_alpha2_beta2(C)
    assert (a2, b2) == (pytest.approx(C.alpha2, rel=1e-15), pytest.approx(C.beta2, rel=1e-15))
    n, s, k, A, S, c = N, C.s, C.k, C.A_J2, C.sin2i, C.c
    D = 4 * k**2 - n**2 + n**2 * s
    assert a2 == pytest.approx(-A * (3 * k - 2 * n * c) * S / (4 * k * D), rel=1e-13)  # Eq. 5.23 cos 2kt
    assert b2 == pytest.approx(-A * (5 * n**2 * s + 4 * k**2 + 3 * n**2 - 6 * n * k * c) * S / (8 * k**2 * D), rel=1e-12)
    assert a2 == pytest.approx(0.4522, abs=1e-4) and b2 == pytest.approx(0.2260, abs=1e-4)  # km


def test_requires_bounded_mhcw_ics_without_j2_term():
    hcw = np.array([5.0, 0.0, 10.0, 0.0, -10 * N, 0.0])  # HCW ICs: MHCW drift 2 s n x per orbit
    with pytest.raises(ValueError, match="ss_bounded_ics"):
        ss2_ydot_p0(hcw, C)
    with pytest.raises(ValueError, match="ss_bounded_ics"):
        ss2_ydot_p0(ss_bounded_ics(hcw, C, 0.0, include_j2_term=True), C)
    ss2_ydot_p0(ss_bounded_ics(hcw, C, 0.0), C)  # accepted


@pytest.mark.parametrize("theta0", [0.0, 0.7])
@pytest.mark.parametrize("inc", [True, False])
def test_averaging_equals_harmonic_balance(theta0, inc):
    """Two independent exact routes to Y_p,t = 0: averaging (ss2_ydot_p0) and the particular
    solution's ICs (zero drift of q + Phi (x_p0 - q0) needs ydot_p0 = q_ydot(0) + 2nc q_x(0))."""
    offs = [ss_drift_free_ics(x, C) for x in (OTHER, np.array([0.4, -3.0, 1.0, 2e-4, 0.0, -1e-3]))]
    for xb in [ss_bounded_ics(x, C, theta0) for x in (POS["deputy1"], POS["deputy2"], OTHER)] + offs:
        q0 = ss2_particular(0.0, xb, C, theta0, inc)
        v = ss2_ydot_p0(xb, C, theta0, inc)
        assert q0[4] + 2 * N * C.c * q0[0] == pytest.approx(v, rel=1e-11)


@pytest.mark.parametrize("theta0", [0.0, 0.7])
@pytest.mark.parametrize("inc", [True, False])
@pytest.mark.parametrize("name", ["deputy1", "other", "offset"])
def test_perturbation_vs_integration_of_5_32(theta0, inc, name):
    x = POS["deputy1"] if name == "deputy1" else OTHER
    # offset: bounded but not centred (xdot kept, y_off = 2 km): resonant parts at w cancel
    xb = ss_drift_free_ics(OTHER, C) if name == "offset" else ss_bounded_ics(x, C, theta0)
    ref0 = xb + (ss_j2_periodic(0.0, C, theta0) if inc else 0.0)
    A = ss_matrix(N, C.s)

    def f(t, u):
        xp, xh = u[:6], u[6:]
        X, Y, Z = xh[:3]
        th = theta0 + C.k * t
        dxh = A @ xh + (np.array([0, 0, 0, C.Fx * np.cos(2 * th), C.Fy * np.sin(2 * th), 0]) if inc else 0.0)
        return np.r_[A @ xp + np.array([0, 0, 0, Y * Y + Z * Z - 2 * X * X, 2 * X * Y, 2 * X * Z]), dxh]
    ts = np.linspace(0, 5 * T, 101)
    an = ss2_perturbation(ts, xb, C, theta0, inc)
    sc = abs(an[0, 4]) / N
    atol = np.r_[np.full(3, 1e-14 * sc), np.full(3, 1e-14 * sc * N), np.full(3, 1e-14), np.full(3, 1e-14 * N)]
    sol = solve_ivp(f, (0, 5 * T), np.r_[an[0], ref0], method="DOP853", rtol=1e-13, atol=atol, t_eval=ts)
    num = sol.y[:6].T
    for sl in (slice(0, 3), slice(3, 6)):
        assert np.abs(an[:, sl] - num[:, sl]).max() < 2e-8 * np.abs(num[:, sl]).max()
    # the same closed form from zero ICs also matches (its secular rate is (5s+3)/(s-1)(-ydot_p0))
    z0 = ss2_perturbation(ts, xb, C, theta0, inc, np.zeros(6))
    sol0 = solve_ivp(f, (0, 5 * T), np.r_[np.zeros(6), ref0], method="DOP853", rtol=1e-13, atol=atol, t_eval=ts)
    assert np.abs(z0[:, :3] - sol0.y[:3].T).max() < 2e-8 * np.abs(sol0.y[:3]).max()


def _example6_printed(xt, C):
    """Example 6 exactly as printed (4 a2 b2, 11 n^2 s, z^2 in the last term)."""
    x, y, z, _, _, zd = xt
    n, s, k = C.n, C.s, C.k
    c = np.sqrt(1 + s)
    a2, b2 = C.alpha2, C.beta2
    D = 4 * k**2 - n**2 + n**2 * s
    q = n * (5 * s + 3)
    return (a2**2 * c * (12 * k**2 + 9 * n**2 + 23 * n**2 * s) / (q * D) - c * b2**2 / q
            - 4 * a2 * b2 * (-12 * k**2 - n**2 + n**2 * s) / (4 * k * D) + c * x**2 / q
            - a2 * c * (8 * k**2 + 10 * n**2 + 11 * n**2 * s) * x / (q * D) - 4 * b2 * k * x / D
            - (11 * s + 5) * y**2 / (4 * c * q) - c * z**2 / q - c * z**2 / (n**2 * q * (3 * s + 1)))


def _d25_printed_beta2_term(xt, C):
    """The beta_2 x_h0 term of D.25 as printed (with 1/n), solved for ydot_p0 like the others."""
    D = 4 * C.k**2 - N**2 + N**2 * C.s
    return -4 * C.beta2 * C.k * xt[0] / (N * D)


@pytest.mark.parametrize("name", ["deputy1", "deputy2", "other"])
def test_example6_corrected_matches_and_printed_does_not(name, capsys):
    xb = ss_bounded_ics(POS.get(name, OTHER), C, 0.0)
    xt = xb + ss_j2_periodic(0.0, C, 0.0)  # Ginn's parametrisation: total initial position
    v = ss2_ydot_p0(xb, C, 0.0, include_j2_terms=True)
    assert ss2_ydot_p0_example6(xt, C) == pytest.approx(v, rel=1e-12)
    # Ginn's x_h0 is the total position: evaluated at the mean position it is wrong by > 1 %
    assert abs(ss2_ydot_p0_example6(xb, C) / v - 1) > 0.005 or xb[0] == 0.0
    pr = _example6_printed(xt, C)
    d25 = v - (-4 * C.beta2 * C.k * xt[0] / (4 * C.k**2 - N**2 + N**2 * C.s)) + _d25_printed_beta2_term(xt, C)
    with capsys.disabled():
        print(f"\n[ss2 Example 6 {name}] ydot_p0 (per eps) exact {v:.6e}, corrected Ex. 6 "
              f"{ss2_ydot_p0_example6(xt, C):.6e}, printed Ex. 6 {pr:.3e}, printed D.25 {d25:.3e}")
    if name == "deputy1":  # z0 = 10 km makes the printed last term absurd (z^2 / n^3)
        assert abs(pr / v) > 1e3
        assert abs(d25 / v - 1) > 1.0  # spurious 1/n on beta_2 x_h0
    if name == "other":
        assert abs(pr / v - 1) > 0.05


@pytest.mark.parametrize("x", [POS["deputy1"], POS["deputy2"], OTHER])
def test_j2_zero_limit_is_vaddi(x):
    C0 = ss_constants(MU, RE, 0.0, RC, INC)
    xb = ss_bounded_ics(x, C0, 0.3)
    v_hcw = vaddi_ydot_p0(xb, C0.n)
    for inc in (True, False):
        assert ss2_ydot_p0(xb, C0, 0.3, inc) == pytest.approx(v_hcw, rel=1e-13)
    ts = np.linspace(0, 3 * T, 31)
    ref = vaddi_perturbation(ts, xb, C0.n)
    assert np.abs(ss2_perturbation(ts, xb, C0, 0.3) - ref).max() < 1e-12 * np.abs(ref).max()


@pytest.mark.parametrize("theta0", [0.0, 0.7])
@pytest.mark.parametrize("name", ["deputy1", "deputy2"])
def test_drift_in_eq_5_27(theta0, name, capsys):
    xb = ss_bounded_ics(POS[name], C, theta0)
    out = []
    for inc in (True, False):
        cr = ss2_correction(xb, C, theta0, MU, RC, include_j2_terms=inc)
        f = _rhs_527(theta0, j2_forcing=inc)
        ref0 = cr.ics_mean_orbit - (cr.ics - xb)
        d_unc, d_cor = _drift(f, ref0), _drift(f, cr.ics_mean_orbit)
        pred = 1e3 * T * ss2_drift_rate(xb, C, MU, RC, theta0, 0.0, inc)
        out.append((inc, d_unc, pred, d_cor))
        assert np.allclose(cr.ics - xb, [0, 0, 0, 0, EPS * cr.ydot_p0, 0], rtol=0, atol=1e-18)
        assert abs(d_unc) > 50.0
        assert d_unc == pytest.approx(pred, rel=0.01)  # O(eps) prediction of the uncorrected drift
        assert abs(d_cor) < 0.005 * abs(d_unc)
    # the J2 periodic terms matter in the mean-orbit model: the J2-free value leaves a drift
    cr0 = ss2_correction(xb, C, theta0, MU, RC, include_j2_terms=False)
    cr1 = ss2_correction(xb, C, theta0, MU, RC, include_j2_terms=True)
    d_cross = _drift(_rhs_527(theta0), cr1.ics_mean_orbit - cr1.ics + cr0.ics)
    with capsys.disabled():
        for inc, du, pr_, dc in out:
            model = "Eq. 5.27" if inc else "Eq. 5.27 w/o J2 forcing"
            print(f"\n[ss2 {model} {name} theta0={theta0}] drift m/orbit: bounded MHCW ICs {du:+.3f} "
                  f"(O(eps) prediction {pr_:+.3f}), corrected {dc:+.5f} ({100 * abs(dc / du):.3f} %)")
        print(f"[ss2 Eq. 5.27 {name} theta0={theta0}] with the include_j2_terms=False value: {d_cross:+.3f} m/orbit")
    assert abs(d_cross) > 10 * abs(out[0][3])


@pytest.mark.parametrize("name", ["deputy1", "deputy2"])
def test_predictor_vs_eq_5_27(name):
    theta0 = 0.7
    xb = ss_bounded_ics(POS[name], C, theta0)
    cr = ss2_correction(xb, C, theta0, MU, RC)
    ts = np.linspace(0, 5 * T, 201)
    sol = solve_ivp(_rhs_527(theta0), (0, 5 * T), np.r_[cr.ics_mean_orbit, 0.0], method="DOP853",
                    rtol=1e-12, atol=1e-13, t_eval=ts)
    num = sol.y[:3].T
    pred = ss2_solution(ts, xb, C, theta0, MU, RC)
    assert np.allclose(pred[0], cr.ics_mean_orbit, rtol=0, atol=1e-12)
    e_pred = np.abs(pred[:, :3] - num).max()
    e_mhcw = np.abs(ss2_solution(ts, xb, C, theta0, 0.0, RC)[:, :3] - num).max()  # mu = 0: eps = 0
    assert e_mhcw > 0.005
    assert e_pred < 0.1 * e_mhcw


def test_app_d_harmonic_coefficients():
    """Ginn App. D coefficients of the non-secular harmonics (theta0 = 0, Ginn's total-position
    parametrisation x = x_h0 + alpha_2) against the exact harmonic balance: D.7, D.8, D.10, D.11,
    D.19-D.22, D.24 check out; D.9 (X_p,c4k) has 2 n alpha_2 beta_2 sqrt(1+s) for n alpha_2 beta_2 sqrt(1+s)."""
    n, s, k, a2, b2 = N, C.s, C.k, C.alpha2, C.beta2
    c, w, wz = np.sqrt(1 + s), N * np.sqrt(1 - s), N * np.sqrt(1 + 3 * s)
    xb = ss_bounded_ics(OTHER, C, 0.0)
    X0, Y0, Z0, _, _, ZD0 = xb + ss_j2_periodic(0.0, C, 0.0)
    co = _particular_coeffs(xb, C, 0.0, True)

    def coef(freq, j):  # (cos, sin) coefficient of component j at frequency freq
        (v,) = [(X, Y, Z)[j] for f, X, Y, Z in co if abs(f - freq) < 1e-9 * n]
        return 2 * v.real, -2 * v.imag
    D16 = 16 * k**2 - n**2 + n**2 * s
    ginn = {
        "D.8": (coef(2 * w, 0)[0], -(4 * (1 + s) * (X0 - a2) ** 2 + (s - 1) * Y0**2) / (12 * n**2 * (s - 1) * (1 + s))),
        "D.11": (coef(2 * w, 0)[1], Y0 * (X0 - a2) / (3 * n**2 * np.sqrt(1 - s) * np.sqrt(1 + s))),
        "D.7": (coef(2 * wz, 0)[0], (-(n**2) * (1 + 3 * s) * Z0**2 + ZD0**2) / (2 * n**4 * (1 + 3 * s) * (3 + 13 * s))),
        "D.10": (coef(2 * wz, 0)[1], -Z0 * ZD0 / (n**3 * np.sqrt(1 + 3 * s) * (3 + 13 * s))),
        "D.19": (coef(2 * w, 1)[0], (X0 - a2) * Y0 / (6 * n**2 * (s - 1))),
        "D.20": (coef(2 * w, 1)[1], (4 * (1 + s) * (X0 - a2) ** 2 + (s - 1) * Y0**2) / (24 * n**2 * (1 - s) ** 1.5 * c)),
        "D.21": (coef(2 * wz, 1)[0], -c * Z0 * ZD0 / (n**3 * (1 + 3 * s) * (3 + 13 * s))),
        "D.22": (coef(2 * wz, 1)[1], c * (n**2 * (1 + 3 * s) * Z0**2 - ZD0**2) / (2 * n**4 * (1 + 3 * s) ** 1.5 * (3 + 13 * s))),
        # D.23 sin kt cos 3kt + D.24 sin 2kt = (D.23 / 2) sin 4kt, and D.23 = 2 D.24
        "D.24": (coef(4 * k, 1)[1], -(4 * k * n * (1 + s) * (2 * a2**2 + b2**2) + a2 * b2 * c * (16 * k**2 + 3 * n**2 + 5 * n**2 * s))
                 / (16 * k**2 * c * D16)),
        "D.9 corrected": (coef(4 * k, 0)[0], (k * (2 * a2**2 + b2**2) + n * a2 * b2 * c) / (2 * k * D16)),
    }
    for name, (ours, printed) in ginn.items():
        assert ours == pytest.approx(printed, rel=1e-12), name
    d9_printed = (k * (2 * a2**2 + b2**2) + 2 * n * a2 * b2 * c) / (2 * k * D16)
    assert abs(d9_printed / coef(4 * k, 0)[0] - 1) > 0.1


def _hcw_general(x, n):
    """Averaged second-order drift-free ydot_p0 (per eps) of any bounded HCW state (derived in
    formopt/corrections/ss2.py): (x0^2 - z0^2 - 2 y0^2)/(3n) + 2 y0 xdot0/(3n^2) - (xdot0^2 + zdot0^2)/(3n^3)."""
    x0, y0, z0, xd, _, zd = x
    return (x0**2 - z0**2 - 2 * y0**2) / (3 * n) + 2 * y0 * xd / (3 * n**2) - (xd**2 + zd**2) / (3 * n**3)


def _errata_general(x, n):
    """shared/ERRATA.md "general check": (4 x0^2 - 5 y0^2 - 4 z0^2)/(12 n) - zdot0^2/(3 n^3)."""
    x0, y0, z0, _, _, zd = x
    return (4 * x0**2 - 5 * y0**2 - 4 * z0**2) / (12 * n) - zd**2 / (3 * n**3)


def test_general_bounded_hcw_state_with_along_track_offset():
    """J2 = 0: ss2_ydot_p0 for bounded states with along-track offsets equals the closed form;
    ERRATA's general check holds only for centred states (xdot0 = n y0 / 2); a pure offset y0
    gives eps ydot_p0 = -n y0^2 / r_c (the term the check misses)."""
    C0 = ss_constants(MU, RE, 0.0, RC, INC)
    n, eps = C0.n, ss2_eps(MU, RC)
    rng = np.random.default_rng(7)
    for _ in range(6):
        x = np.r_[rng.uniform(-3, 3, 3), rng.uniform(-3, 3) * n, 0.0, rng.uniform(-3, 3) * n]
        xb = ss_drift_free_ics(x, C0)
        assert ss2_ydot_p0(xb, C0) == pytest.approx(_hcw_general(xb, n), rel=1e-12)
        xc = xb.copy()
        xc[3] = n * xc[1] / 2  # centred
        assert ss2_ydot_p0(xc, C0) == pytest.approx(_errata_general(xc, n), rel=1e-12)
    pure = np.array([0.0, 2.0, 0.0, 0.0, 0.0, 0.0])
    assert eps * ss2_ydot_p0(pure, C0) == pytest.approx(-n * 2.0**2 / RC, rel=1e-12)
    assert abs(_errata_general(pure, n) / ss2_ydot_p0(pure, C0) - 1) > 0.3  # ERRATA misses it


@pytest.mark.parametrize("j2", [0.0, J2])
def test_offset_state_in_eq_5_27_without_forcing(j2, capsys):
    """Relative ss2 (Eq. 5.27 without its J2 forcing), bounded state with a 2 km along-track
    offset and out-of-plane motion: the correction removes the O(eps) drift; what is left is the
    predicted O(eps^2) growth (q/2) F_y T^2 N of the truncated model, F_y = ss2_offset_acceleration."""
    Cj = ss_constants(MU, RE, j2, RC, INC)
    n, s, c = Cj.n, Cj.s, Cj.c
    xb = ss_drift_free_ics(np.array([1.0, 2.0, -1.5, 0.0, 0.0, 1.0e-3]), Cj)
    cr = ss2_correction(xb, Cj, 0.0, MU, RC, include_j2_terms=False)

    def f(t, u):
        x, y, z, xd, yd, zd, _ = u
        return [xd, yd, zd, 2 * n * c * yd + (3 + 5 * s) * n * n * x + EPS * (y * y + z * z - 2 * x * x),
                -2 * n * c * xd + 2 * EPS * x * y, -(1 + 3 * s) * n * n * z + 2 * EPS * x * z, y]
    F = ss2_offset_acceleration(xb, Cj, MU, RC, 0.0, include_j2_terms=False)
    q = (5 * s + 3) / (s - 1)
    d0 = _drift(f, xb)
    pred0 = 1e3 * T * ss2_drift_rate(xb, Cj, MU, RC, 0.0, 0.0, include_j2_terms=False)
    for N in (5, 10):
        d = _drift(f, cr.ics, N)
        growth = 1e3 * 0.5 * q * F * T**2 * N
        with capsys.disabled():
            print(f"\n[ss2 offset J2={j2:g} N={N}] drift m/orbit: bounded ss state {d0:+.4f} (O(eps) {pred0:+.4f}), "
                  f"corrected {d:+.5f}, predicted O(eps^2) growth {growth:+.5f}")
        assert abs(d - growth) < 0.005 * abs(d0)
    assert d0 == pytest.approx(pred0, rel=0.01)
