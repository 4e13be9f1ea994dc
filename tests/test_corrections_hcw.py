"""HCW bounded-orbit geometry (Ginn Eq. 4.15, Table 4.1, Example 4). LVLH, km, s, rad."""
import numpy as np
import pytest
from scipy.linalg import expm

from formopt.corrections.hcw import (
    HCWGeometry, general_circular, hcw_drift_rate, hcw_geometry, hcw_ics, hcw_no_drift,
    projected_circular,
)

RC = 8000.0
MU_THESIS = 398601.2  # implied by the thesis' printed digits (ERRATA)
MU = 398600.4418


def _hcw_A(n):
    A = np.zeros((6, 6))
    A[:3, 3:] = np.eye(3)
    A[3, 0], A[3, 4], A[4, 3], A[5, 2] = 3 * n**2, 2 * n, -2 * n, -(n**2)
    return A


def test_table_4_1_deputies():
    n = np.sqrt(MU_THESIS / RC**3)
    d1 = hcw_ics(HCWGeometry(5.0, 0.0, 10.0, 0.0), n)
    d2 = hcw_ics(HCWGeometry(5.0, np.pi / 2, 10.0, np.pi / 2), n)
    assert np.allclose(d1, [5, 0, 10, 0, -10 * n, 0], rtol=0, atol=1e-15)
    assert np.allclose(d2, [0, -10, 0, -5 * n, 0, -10 * n], rtol=0, atol=1e-14)
    # Example 4 printed digits (8 significant figures)
    assert round(d1[4], 10) == -8.8233665e-3
    assert round(d2[3], 10) == -4.4116833e-3
    assert round(d2[5], 10) == -8.8233665e-3
    # with the JGM-2 mu the 8th digit differs: the thesis used mu = 398601.2
    n2 = np.sqrt(MU / RC**3)
    assert round(-10 * n2, 10) != -8.8233665e-3
    # projected-circular helper gives the same deputies
    assert np.allclose(projected_circular(10.0, 0.0, n), d1, rtol=0, atol=1e-15)
    assert np.allclose(projected_circular(10.0, np.pi / 2, n), d2, rtol=0, atol=1e-14)


@pytest.mark.parametrize("geom", [
    HCWGeometry(5.0, 0.0, 10.0, 0.0),
    HCWGeometry(5.0, np.pi / 2, 10.0, np.pi / 2),
    HCWGeometry(3.2, -2.1, 0.7, 1.3, x_off_km=0.4, y_off_km=-2.5),
    HCWGeometry(1.0, 3.0, 4.0, -0.2, x_off_km=-0.01, y_off_km=7.0),
])
def test_round_trip(geom):
    n = np.sqrt(MU / RC**3)
    x0 = hcw_ics(geom, n)
    g = hcw_geometry(x0, n)
    for f in ("A_km", "B_km", "x_off_km", "y_off_km", "alpha_rad", "beta_rad"):
        assert getattr(g, f) == pytest.approx(getattr(geom, f), abs=1e-12), f
    assert np.allclose(hcw_ics(g, n), x0, rtol=0, atol=1e-14)


def test_ics_follow_eq_4_15_in_time():
    """Propagating hcw_ics with the HCW STM reproduces Eq. 4.15 (incl. the x_off drift)."""
    n = np.sqrt(MU / RC**3)
    geom = HCWGeometry(3.2, -2.1, 0.7, 1.3, x_off_km=0.4, y_off_km=-2.5)
    x0 = hcw_ics(geom, n)
    for t in (100.0, 5000.0, 30000.0):
        xt = expm(_hcw_A(n) * t) @ x0
        ph, pb = n * t + geom.alpha_rad, n * t + geom.beta_rad
        ref = [geom.A_km * np.cos(ph) + geom.x_off_km,
               -2 * geom.A_km * np.sin(ph) - 1.5 * n * geom.x_off_km * t + geom.y_off_km,
               geom.B_km * np.cos(pb)]
        assert np.allclose(xt[:3], ref, rtol=0, atol=1e-9)
        assert xt[1] - x0[1] == pytest.approx(
            hcw_drift_rate(x0, n) * t - 2 * geom.A_km * (np.sin(ph) - np.sin(geom.alpha_rad)), abs=1e-9)


def test_circular_shapes():
    n = np.sqrt(MU / RC**3)
    ts = np.linspace(0, 2 * np.pi / n, 50)
    for alpha in (0.0, 0.9, -2.0):
        x0 = projected_circular(4.0, alpha, n)
        xs = np.array([expm(_hcw_A(n) * t) @ x0 for t in ts])
        assert np.allclose(np.hypot(xs[:, 1], xs[:, 2]), 4.0, atol=1e-9)
        assert np.ptp(np.linalg.norm(xs[:, :3], axis=1)) > 0.4  # not circular in 3-D (range sqrt(20) - 4)
        x0 = general_circular(4.0, alpha, n)
        xs = np.array([expm(_hcw_A(n) * t) @ x0 for t in ts])
        assert np.allclose(np.linalg.norm(xs[:, :3], axis=1), 4.0, atol=1e-9)
        g = hcw_geometry(x0, n)
        assert g.B_km == pytest.approx(np.sqrt(3) * g.A_km, rel=1e-12)


def test_drift_rate_and_no_drift():
    n = np.sqrt(MU / RC**3)
    x0 = np.array([5.0, 0.0, 10.0, 0.0, -9.0e-3, 0.0])
    x_off = 4 * 5.0 + 2 * (-9.0e-3) / n
    assert hcw_drift_rate(x0, n) == pytest.approx(-1.5 * n * x_off, rel=1e-14)
    res = hcw_no_drift(x0, n)
    assert res.state[4] == pytest.approx(-2 * n * 5.0, rel=1e-15)
    assert hcw_drift_rate(res.state, n) == pytest.approx(0.0, abs=1e-18)
    assert res.dv_km_s == pytest.approx(abs(-2 * n * 5.0 + 9.0e-3), rel=1e-14)
    assert np.allclose(res.dv_vec_km_s, [0, res.state[4] - x0[4], 0], rtol=0, atol=0)
    assert np.array_equal(res.state[[0, 1, 2, 3, 5]], x0[[0, 1, 2, 3, 5]])
    # the drift per orbit follows: y(T) - y(0) = drift * T exactly
    T = 2 * np.pi / n
    assert (expm(_hcw_A(n) * T) @ x0)[1] - x0[1] == pytest.approx(hcw_drift_rate(x0, n) * T, rel=1e-9)
