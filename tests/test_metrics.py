import numpy as np

from formopt.metrics import along_track_drift, drift_index, periodic_reference, sma_difference


def test_drift_index_limit_of_eq51():
    """Sengupta Eq. 51: rho_p = A sin wt, rho = (A + e1) sin((w + e2) t + e3) -> delta ->
    sqrt(A^2 + e1^2/2 + A e1) as t -> infinity (frequency/phase error)."""
    A, w, e1, e2, e3 = 2.0, 1.0, 0.3, 0.05, 0.2
    t = np.linspace(0, 20000, 2_000_001)
    d = drift_index(t, (A + e1) * np.sin((w + e2) * t + e3), A * np.sin(w * t))
    assert abs(d[-1] - np.sqrt(A**2 + e1**2 / 2 + A * e1)) < 5e-3


def test_drift_index_of_a_linear_drift():
    t = np.linspace(0, 100, 10001)
    d = drift_index(t, 1.0 + 0.01 * t, np.ones_like(t))  # |rho - rho_p| = 0.01 t -> delta = 0.01 t / sqrt(3)
    assert abs(d[-1] - 1.0 / np.sqrt(3)) < 1e-6


def test_along_track_drift_estimators():
    T = 100.0
    t = np.linspace(0, 10 * T, 10 * 64 + 1)
    k = t / T
    y = 3.0 + 0.25 * k + 2.0 * np.sin(2 * np.pi * k + 0.4)
    d = along_track_drift(t, y, T)
    assert abs(d["mean_y"] - 0.25) < 1e-6 and abs(d["y_at_periods"] - 0.25) < 1e-9 and d["orbits"] == 10
    # a growing oscillation biases the at-periods estimator, not the mean-y one
    y2 = 0.25 * k + (1 + 0.1 * k) * np.cos(2 * np.pi * k)
    d2 = along_track_drift(t, y2, T)
    assert abs(d2["mean_y"] - 0.25) < 1e-3 and abs(d2["y_at_periods"] - 0.35) < 1e-9


def test_periodic_reference_reproduces_a_periodic_orbit():
    T = 2 * np.pi
    t = np.linspace(0, 3 * T, 3 * 200 + 1)
    X = np.stack([np.cos(t), -2 * np.sin(t), 2 * np.cos(t), -np.sin(t), -2 * np.cos(t), -2 * np.sin(t)], axis=1)
    ref = periodic_reference(t, X, T)
    assert np.abs(ref - X).max() < 1e-6


def test_sma_difference_sign():
    mu = 398600.4418
    Xc = np.array([[7000.0, 0, 0, 0, np.sqrt(mu / 7000.0), 0]])
    Xd = Xc.copy()
    Xd[0, 4] += 1e-3
    assert sma_difference(Xc, Xd, mu)[0] > 0
