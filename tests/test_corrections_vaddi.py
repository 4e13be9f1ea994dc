"""Second-order HCW correction (Ginn Eq. 4.20-4.32, ERRATA). LVLH, km, s, rad.

Drift measure used throughout: the mean of y over each chief orbit (exact, from a quadrature
state integrated with the ODE), then the least-squares slope of those 5 means, in m/orbit.
"""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from formopt.corrections.hcw import HCWGeometry, hcw_ics, projected_circular
from formopt.corrections.vaddi import (
    vaddi_correction, vaddi_drift_rate, vaddi_eps, vaddi_particular, vaddi_perturbation, vaddi_solution,
    vaddi_predicted_drift, vaddi_ydot_p0, vaddi_ydot_p0_centred,
)

MU, RC = 398600.4418, 8000.0
N = np.sqrt(MU / RC**3)
T = 2 * np.pi / N
EPS = vaddi_eps(MU, RC)


def _rhs_44(t, s):
    """Ginn Eq. 4.4: circular chief, full nonlinear differential gravity (+ quadrature of y)."""
    x, y, z, xd, yd, zd, _ = s
    R = np.sqrt((RC + x) ** 2 + y * y + z * z)
    m = MU / R**3
    return [xd, yd, zd, 2 * N * yd + N * N * x - m * (RC + x) + MU / RC**2,
            -2 * N * xd + N * N * y - m * y, -m * z, y]


def _rhs_420(t, s):
    """Ginn Eq. 4.20: HCW + quadratic differential gravity (+ quadrature of y)."""
    x, y, z, xd, yd, zd, _ = s
    return [xd, yd, zd, 2 * N * yd + 3 * N * N * x + EPS * (y * y + z * z - 2 * x * x),
            -2 * N * xd + 2 * EPS * x * y, -N * N * z + 2 * EPS * x * z, y]


def _drift_m_per_orbit(rhs, x0, norb=5):
    ts = np.arange(norb + 1) * T
    sol = solve_ivp(rhs, (0, norb * T), np.r_[x0, 0.0], method="DOP853", rtol=1e-12, atol=1e-12, t_eval=ts)
    means = np.diff(sol.y[6]) / T
    return 1e3 * np.polyfit(np.arange(norb), means, 1)[0]


def _ydot_p0_printed_432(rho, alpha, n):
    """Ginn Eq. 4.32 as printed: -(rho^2/(48n))(12 + 6 cos 2 alpha'), alpha' = alpha + pi/2."""
    return -(rho**2 / (48 * n)) * (12 + 6 * np.cos(2 * (alpha + np.pi / 2)))


def test_general_formula_projected_circular_and_printed_half():
    for alpha in (0.0, np.pi / 2, 0.4, -2.2):
        x0 = projected_circular(10.0, alpha, N)
        A = 5.0
        v = vaddi_ydot_p0(x0, N)
        assert v == pytest.approx((A**2 / N) * (np.cos(2 * alpha) - 2), rel=1e-13)
        assert v == pytest.approx(-(10.0**2 / (24 * N)) * (12 + 6 * np.cos(2 * (alpha + np.pi / 2))), rel=1e-13)
        assert _ydot_p0_printed_432(10.0, alpha, N) == pytest.approx(0.5 * v, rel=1e-13)


def test_rejects_unbounded_state():
    x0 = projected_circular(10.0, 0.0, N)
    x0[4] *= 1.01  # x_off = 0.1 km
    with pytest.raises(ValueError, match="not a bounded HCW state"):
        vaddi_ydot_p0(x0, N)
    x1 = projected_circular(10.0, 0.0, N)
    x1[1] += 3.0  # along-track offset: accepted
    assert np.isfinite(vaddi_ydot_p0(x1, N))


def _rhs_425(xh0):
    """Eq. 4.25 (no eps on the right) for x_p, driven by the HCW solution through xh0."""
    def f(t, s):
        xp = s[:6]
        xh = s[6:]
        x, y, z = xh[:3]
        u = [y * y + z * z - 2 * x * x, 2 * x * y, 2 * x * z]
        d = [xp[3], xp[4], xp[5], 2 * N * xp[4] + 3 * N * N * xp[0] + u[0], -2 * N * xp[3] + u[1], -N * N * xp[2] + u[2]]
        dh = [xh[3], xh[4], xh[5], 2 * N * xh[4] + 3 * N * N * xh[0], -2 * N * xh[3], -N * N * xh[2]]
        return d + dh
    return f


GEOMS = [HCWGeometry(5.0, 0.0, 10.0, 0.0), HCWGeometry(5.0, np.pi / 2, 10.0, np.pi / 2),
         HCWGeometry(3.0, 0.8, 1.7, -2.4), HCWGeometry(1.0, -1.1, 6.0, 0.3)]
# bounded states with along-track offsets (leader-follower; y_off = 0 is the centred case above)
OFFSET_GEOMS = [HCWGeometry(0.0, 0.0, 0.0, 0.0, y_off_km=10.0), HCWGeometry(2.0, 0.7, 1.0, -0.4, y_off_km=-8.0),
                HCWGeometry(0.5, -2.0, 3.0, 1.2, y_off_km=4.0), HCWGeometry(3.0, np.pi / 2, 0.0, 0.0, y_off_km=5.0)]


@pytest.mark.parametrize("geom", GEOMS + OFFSET_GEOMS)
def test_perturbation_closed_form_vs_integration_of_4_25(geom):
    xh0 = hcw_ics(geom, N)
    ts = np.linspace(0, 5 * T, 201)
    for xp0 in (np.zeros(6), None):
        an = vaddi_perturbation(ts, xh0, N, xp0)
        start = an[0]
        scale = abs(vaddi_ydot_p0(xh0, N)) / N
        atol = np.r_[np.full(3, 1e-13 * scale), np.full(3, 1e-13 * scale * N), np.full(3, 1e-13), np.full(3, 1e-13 * N)]
        sol = solve_ivp(_rhs_425(xh0), (0, 5 * T), np.r_[start, xh0], method="DOP853",
                        rtol=1e-13, atol=atol, t_eval=ts)
        num = sol.y[:6].T
        for sl in (slice(0, 3), slice(3, 6)):
            assert np.abs(an[:, sl] - num[:, sl]).max() < 1e-9 * np.abs(num[:, sl]).max()
    # drift-free x_p0: y_p has no secular term; zero x_p0: secular rate (4.28) = 3 * ydot_p0
    yp = vaddi_perturbation(ts, xh0, N)[:, 1]
    y0 = vaddi_perturbation(ts, xh0, N, np.zeros(6))[:, 1]
    v = vaddi_ydot_p0(xh0, N)
    k = np.arange(0, 201, 40)  # whole periods
    assert np.allclose(np.diff(yp[k]), 0.0, atol=1e-9 * abs(v) * T)
    assert np.allclose(np.diff(y0[k]), 3 * v * T, rtol=1e-10)


def _corrected_4_29_4_31(t, A, alpha, n, printed=False):
    """Ginn Eq. 4.29-4.31 convolution parts (x_p0 = 0), projected-circular, alpha' = alpha + pi/2.

    printed=False: ERRATA form (factor 2, and the constant 6 in z_p); True: as printed.
    """
    ap, r = alpha + np.pi / 2, 2 * A
    K = (r / n) ** 2 / (48 if printed else 24)
    nt = n * t
    x = K * (18 + 12 * np.cos(2 * ap)) + K * (2 * np.cos(2 * nt + 2 * ap) - 5 * np.cos(nt - 2 * ap)
                                             - 9 * np.cos(nt + 2 * ap) - 18 * np.cos(nt))
    y = -nt * K * (36 + 18 * np.cos(2 * ap)) - K * (5 * np.sin(2 * nt + 2 * ap) + 3 * np.sin(2 * ap)
                                                   - 18 * np.sin(nt + 2 * ap) - 10 * np.sin(nt - 2 * ap) - 36 * np.sin(nt))
    Kz = (r / n) ** 2 / (24 if printed else 12)
    z = Kz * ((0 if printed else 6) + 2 * np.cos(2 * nt + 2 * ap) - 6 * np.cos(nt) + np.cos(nt - 2 * ap) - 3 * np.cos(nt + 2 * ap))
    return np.stack([x, y, z], axis=-1)


@pytest.mark.parametrize("alpha", [0.0, np.pi / 2, 1.1])
def test_eq_4_29_4_31_corrected_vs_printed(alpha):
    ts = np.linspace(0, 3 * T, 97)
    xh0 = projected_circular(10.0, alpha, N)
    ours = vaddi_perturbation(ts, xh0, N, np.zeros(6))[:, :3]
    scale = np.abs(ours).max()
    assert np.abs(ours - _corrected_4_29_4_31(ts, 5.0, alpha, N)).max() < 1e-12 * scale
    pr = _corrected_4_29_4_31(ts, 5.0, alpha, N, printed=True)
    assert np.abs(ours[:, :2] - 2 * pr[:, :2]).max() < 1e-12 * scale  # printed x, y: half
    assert np.abs(ours[:, 2] - pr[:, 2]).max() > 0.3 * np.abs(ours[:, 2]).max()  # printed z wrong
    # the particular map q is a genuine (periodic) solution: q(x_h(T)) == q(x_h(0))
    q0 = vaddi_particular(xh0, N)
    assert np.abs(vaddi_perturbation(T, xh0, N, q0) - q0).max() < 1e-10 * np.abs(q0).max()


@pytest.mark.parametrize("alpha,label", [(0.0, "deputy1"), (np.pi / 2, "deputy2")])
def test_drift_in_full_nonlinear_eq_4_4(alpha, label, capsys):
    x0 = projected_circular(10.0, alpha, N)
    d_hcw = _drift_m_per_orbit(_rhs_44, x0)
    corr = vaddi_correction(x0, N, MU, RC)
    d_cor = _drift_m_per_orbit(_rhs_44, corr.ics)
    xp = x0.copy()
    xp[4] += EPS * _ydot_p0_printed_432(10.0, alpha, N)
    d_pr = _drift_m_per_orbit(_rhs_44, xp)
    with capsys.disabled():
        print(f"\n[vaddi Eq. 4.4 {label}] drift m/orbit: HCW ICs {d_hcw:+.4f}, corrected {d_cor:+.6f} "
              f"({100 * abs(d_cor / d_hcw):.3f} %), printed Eq. 4.32 {d_pr:+.4f} ({100 * d_pr / d_hcw:.1f} %)")
    assert abs(d_hcw) > 50.0
    assert d_hcw == pytest.approx(1e3 * T * vaddi_drift_rate(x0, N, MU, RC), rel=0.01)  # O(eps) prediction
    assert abs(d_cor) < 0.01 * abs(d_hcw)
    assert 0.4 < d_pr / d_hcw < 0.6
    assert np.allclose(corr.ics - x0, [0, 0, 0, 0, EPS * corr.x_p0[4], 0], rtol=0, atol=1e-18)


def _predictor_errors(geom):
    xh0 = hcw_ics(geom, N)
    ics = vaddi_correction(xh0, N, MU, RC).ics
    ts = np.linspace(0, 5 * T, 201)
    sol = solve_ivp(_rhs_420, (0, 5 * T), np.r_[ics, 0.0], method="DOP853", rtol=1e-12, atol=1e-13, t_eval=ts)
    num = sol.y[:3].T
    e_pred = np.abs(vaddi_solution(ts, geom, N, EPS)[:, :3] - num).max()
    e_hcw = np.abs(vaddi_solution(ts, geom, N, 0.0)[:, :3] - num).max()
    return e_hcw, e_pred


@pytest.mark.parametrize("geom", GEOMS[:3])
def test_predictor_vs_integration_of_eq_4_20(geom, capsys):
    """x_h + eps x_p follows Eq. 4.20 to O(eps^2): error ~ rho^3 (HCW's ~ rho^2), max over 5 orbits."""
    xh0 = hcw_ics(geom, N)
    assert np.allclose(vaddi_solution(0.0, geom, N, EPS), vaddi_correction(xh0, N, MU, RC).ics, rtol=0, atol=1e-15)
    e_hcw, e_pred = _predictor_errors(geom)
    half = HCWGeometry(geom.A_km / 2, geom.alpha_rad, geom.B_km / 2, geom.beta_rad)
    h_hcw, h_pred = _predictor_errors(half)
    with capsys.disabled():
        print(f"\n[vaddi predictor A={geom.A_km}, B={geom.B_km}] max |pos err| over 5 orbits vs Eq. 4.20: "
              f"HCW {1e3 * e_hcw:.3f} m, x_h + eps x_p {1e3 * e_pred:.4f} m; half size: {1e3 * h_hcw:.3f} / {1e3 * h_pred:.5f} m")
    assert e_hcw > 0.003  # second-order effect: metres
    assert e_pred < 0.1 * e_hcw
    assert 0.22 < h_hcw / e_hcw < 0.28  # O(rho^2): the eps x_p term
    assert 0.10 < h_pred / e_pred < 0.15  # O(rho^3): what is left is O(eps^2)
    ts = np.linspace(0, T, 11)
    assert np.allclose(vaddi_solution(ts, geom, N, 0.0), vaddi_solution(ts, xh0, N, 0.0), rtol=0, atol=1e-14)


def test_particular_map_solves_eq_4_25_symbolically():
    """q(x_h(t)) satisfies Eq. 4.25 identically for the general bounded HCW motion (any y_off)."""
    import sympy as sp
    t, n = sp.symbols("t n", positive=True)
    A, B, a, b, d = sp.symbols("A B alpha beta d", real=True)
    x, y, z = A * sp.cos(n * t + a), -2 * A * sp.sin(n * t + a) + d, B * sp.cos(n * t + b)
    xd, zd = sp.diff(x, t), sp.diff(z, t)
    qx = -(2 * xd**2 / n**2 - 5 * xd * y / n + 4 * y**2 + 4 * z**2) / (12 * n**2)
    qy = -(x * y + 2 * z * zd / n) / (6 * n**2)
    qz = 2 * x * z / (3 * n**2) + 2 * y * zd / (3 * n**3)
    r1 = sp.diff(qx, t, 2) - 2 * n * sp.diff(qy, t) - 3 * n**2 * qx - (y**2 + z**2 - 2 * x**2)
    r2 = sp.diff(qy, t, 2) + 2 * n * sp.diff(qx, t) - 2 * x * y
    r3 = sp.diff(qz, t, 2) + n**2 * qz - 2 * x * z
    for r in (r1, r2, r3):
        assert sp.simplify(sp.expand_trig(sp.expand(r))) == 0
    # the numerical map is this q (and its derivative along the flow)
    vals = {A: 1.3, B: 0.7, a: 0.4, b: -1.9, d: 2.5, n: N, t: 123.0}
    st = [float(sp.N(v.subs(vals))) for v in (x, y, z, xd, sp.diff(y, t), zd)]
    num = vaddi_particular(np.array(st), N)
    for k, q in enumerate((qx, qy, qz)):
        assert num[k] == pytest.approx(float(sp.N(q.subs(vals))), rel=1e-12)
        assert num[k + 3] == pytest.approx(float(sp.N(sp.diff(q, t).subs(vals))), rel=1e-10)


def test_general_ydot_p0_geometry_form_and_errata_misprint():
    """ydot_p0 = (A^2 cos 2a + 2 A y_off sin a)/n - (2/(3n))(A^2 + y_off^2 + B^2/2) (averaged Eq. 4.25);
    ERRATA's "general check" formula equals it only for y_off = 0; a pure leader-follower state
    gets eps ydot_p0 = -n y_off^2 / r_c."""
    for g in GEOMS + OFFSET_GEOMS:
        x0 = hcw_ics(g, N)
        A, al, B, d = g.A_km, g.alpha_rad, g.B_km, g.y_off_km
        ref = (A * A * np.cos(2 * al) + 2 * A * d * np.sin(al)) / N - 2 * (A * A + d * d + 0.5 * B * B) / (3 * N)
        assert vaddi_ydot_p0(x0, N) == pytest.approx(ref, rel=1e-12)
        if d == 0.0:
            assert vaddi_ydot_p0_centred(x0, N) == pytest.approx(ref, rel=1e-12)
        else:
            assert abs(vaddi_ydot_p0_centred(x0, N) - ref) > 0.05 * abs(ref)
    lf = hcw_ics(HCWGeometry(0.0, 0.0, 0.0, 0.0, y_off_km=10.0), N)
    assert EPS * vaddi_ydot_p0(lf, N) == pytest.approx(-N * 10.0**2 / RC, rel=1e-12)


@pytest.mark.parametrize("geom", OFFSET_GEOMS)
def test_offset_states_drift_in_eq_4_4_and_eq_4_20(geom, capsys):
    """Leader-follower (y_off != 0): the general ydot_p0 removes the second-order drift in the full
    nonlinear circular Eq. 4.4 (the centred-only formula does not). In the truncated Eq. 4.20 the
    corrected motion keeps the O(eps^2) along-track acceleration of vaddi_second_order_acceleration
    (no leader-follower equilibrium there); both Eq. 4.20 drifts equal vaddi_predicted_drift."""
    x0 = hcw_ics(geom, N)
    corr = vaddi_correction(x0, N, MU, RC)
    bad = x0.copy()
    bad[4] += EPS * vaddi_ydot_p0_centred(x0, N)
    pred = vaddi_predicted_drift(x0, N, MU, RC, orbits=5)
    out = {}
    for rhs in (_rhs_44, _rhs_420):
        out[rhs.__name__] = d0, d1, d_bad = (_drift_m_per_orbit(rhs, x0), _drift_m_per_orbit(rhs, corr.ics),
                                             _drift_m_per_orbit(rhs, bad))
        with capsys.disabled():
            print(f"\n[vaddi offset A={geom.A_km} B={geom.B_km} y_off={geom.y_off_km}] {rhs.__name__}: HCW ICs {d0:+.4f}, "
                  f"corrected {d1:+.6f}, centred-only formula {d_bad:+.4f} m/orbit")
    d0, d1, d_bad = out["_rhs_44"]
    assert d0 == pytest.approx(1e3 * T * vaddi_drift_rate(x0, N, MU, RC), rel=0.01)  # O(eps) prediction
    assert abs(d1) <= 0.01 * abs(d0) + 0.05
    assert abs(d_bad) > 0.05 * abs(d0)
    d0, d1, _ = out["_rhs_420"]
    assert 1e3 * pred["before_km_per_orbit"] == pytest.approx(d0, abs=0.01 * abs(d0) + 0.05)
    assert 1e3 * pred["after_km_per_orbit"] == pytest.approx(d1, abs=0.01 * abs(d0) + 0.05)


@pytest.mark.slow
def test_secular_term_of_convolution_4_28_sympy():
    """Collect the t-coefficient of y_p from Eq. 4.28 (x_p0 = 0) symbolically: it is
    (A^2 (3 cos 2 alpha - 2) - B^2)/n, so the drift-free ydot_p0 is a third of it (~20 s)."""
    import sympy as sp
    t, tau, n = sp.symbols("t tau n", positive=True)
    A, B, a, b = sp.symbols("A B alpha beta", real=True)
    c, s = sp.cos(n * (t - tau)), sp.sin(n * (t - tau))
    xh, yh, zh = A * sp.cos(n * tau + a), -2 * A * sp.sin(n * tau + a), B * sp.cos(n * tau + b)
    e = -2 / n * (1 - c) * (yh**2 + zh**2 - 2 * xh**2) + (4 * s - 3 * n * (t - tau)) / n * (2 * xh * yh)
    Y = sp.expand(sp.simplify(sp.integrate(sp.expand(sp.expand_trig(sp.expand(e))), (tau, 0, t))))
    sec = sp.expand_trig(Y).coeff(t, 1).subs({sp.sin(n * t): 0, sp.cos(n * t): 0})
    assert sp.simplify(sec - (A**2 * (3 * sp.cos(2 * a) - 2) - B**2) / n) == 0
    v = sp.simplify(sec / 3)  # -3 ydot_p0 + sec = 0
    x0, y0, z0, zd0 = A * sp.cos(a), -2 * A * sp.sin(a), B * sp.cos(b), -B * n * sp.sin(b)
    errata = (4 * x0**2 - 5 * y0**2 - 4 * z0**2) / (12 * n) - zd0**2 / (3 * n**3)
    assert sp.simplify(sp.expand_trig(v - errata)) == 0
